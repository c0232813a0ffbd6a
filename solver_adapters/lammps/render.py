"""Render an SPH pipe Scene into a LAMMPS case: `pipe.data` (particles, initial velocities),
`in.lmp` (styles, walls, drive; no `run`: the driver runs it in monitored chunks) and
`control.json` (the numbers the driver and the reader need).

The input holds only what the scene needs: `plugin load` and the sph/wendland styles, `sps yes`
only for turbulent scenes, `viscosity hbp` only for non-Newtonian ones, gravity only when
applied; no granular styles. Every value in it is a number formatted by `sph_cases.num` or a
keyword from a fixed set; the case name never enters the input.

The fluid starts from the reference profile (analytical laminar, or the 1/7 power law when
turbulent) at rho0: the steady state of the SPH equations does not depend on where it starts,
and starting near it leaves only the discretisation's own deviation to develop over R^2/nu.
"""

from __future__ import annotations

import json
import math
import shutil
from pathlib import Path

import numpy as np

from pipebench.binning import bin_profile

from .pipe import (box_half_width, jitter_fluid, lattice, particle_reynolds, pipe_numbers,
                   reference_profile, wall_layer_types)
from .plugin import plugin_path
from .sph_cases import num

DATA_NAME, INPUT_NAME, CONTROL_NAME = "pipe.data", "in.lmp", "control.json"
START_JITTER = 0.1  # dp, enough to leave the lattice from the first step (README, "Off-lattice start")
# sampling until the profile's standard error is below SAMPLE_SE_TARGET U or below
# SAMPLE_SE_FRACTION of the sampled profile's RMS error against the reference (so that the
# error is measured to 10 % of itself), at most MAX_SAMPLE_WINDOWS steady windows
SAMPLE_SE_TARGET, SAMPLE_SE_FRACTION, MAX_SAMPLE_WINDOWS = 2.5e-3, 0.1, 10


def render(scene, case_dir):
    """Write a complete case for scene into case_dir (emptied first); returns case_dir."""
    if scene.particles is not None:
        raise NotImplementedError("particle-laden SPH scenes (SPH-DEM) are a later issue")
    case_dir = Path(case_dir)
    if case_dir.exists():
        shutil.rmtree(case_dir)
    case_dir.mkdir(parents=True)
    p = pipe_numbers(scene)
    pos, types = lattice(p, scene.settings.get("wall_layout", "cubic"))
    types = wall_layer_types(p, pos, types)
    pos = jitter_fluid(p, pos, types, start_jitter(scene), int(scene.settings.get("start_seed", 1)))
    write_data(case_dir / DATA_NAME, p, pos, types, initial_velocity(scene, p, pos, types))
    (case_dir / INPUT_NAME).write_text(input_text(p, int(types.max()) - 1))
    (case_dir / CONTROL_NAME).write_text(json.dumps(control(scene, p, types), indent=1))
    return case_dir


def start_jitter(scene):
    """Standard deviation of the start's random fluid displacement, in dp (preset key
    `start_jitter`; 0 gives the perfect lattice)."""
    return float(scene.settings.get("start_jitter", START_JITTER))


def initial_velocity(scene, p, pos, types):
    xi = np.hypot(pos[:, 1], pos[:, 2]) / p.R
    return np.where(types == 1, reference_profile(scene, np.minimum(xi, 1.0)), 0.0)


def write_data(path, p, pos, types, u):
    """LAMMPS data file, atom_style sph: id type rho esph cv x y z; Velocities id vx vy vz.
    Type 1 is the fluid, types 2 .. max the wall layers."""
    half = box_half_width(p)
    n_types = int(types.max())
    head = [f"LAMMPS data file: SPH pipe section, {len(types)} particles", "",
            f"{len(types)} atoms", f"{n_types} atom types", "",
            f"0 {num(p.length)} xlo xhi", f"{num(-half)} {num(half)} ylo yhi",
            f"{num(-half)} {num(half)} zlo zhi", "", "Masses", ""]
    head += [f"{t} {num(p.rho0 * p.dp ** 3)}" for t in range(1, n_types + 1)] + ["", "Atoms # sph", ""]
    ids = np.arange(1, len(types) + 1)
    atoms = [f"{i} {t} {p.rho0!r} 0 0 {x!r} {y!r} {z!r}" for i, t, (x, y, z) in zip(ids, types, pos.tolist())]
    vel = [f"{i} {v!r} 0 0" for i, v in zip(ids, u.tolist())]
    Path(path).write_text("\n".join(head + atoms + ["", "Velocities", ""] + vel) + "\n")


def pair_style(p, n_wall_types=1, porosity=False):
    """The sph/wendland pair style of this scene, with only the keywords it needs (`porosity
    yes` for SPH-DEM scenes, whose rho is the superficial density)."""
    visc = ("viscosity hbp " + " ".join(num(v) for v in p.hbp)) if p.hbp else f"viscosity newtonian {num(p.mu)}"
    # EDAC evolves the pressure itself: no density diffusion to configure
    pressure = "diffusion fourtakas delta 0.1"
    if p.scheme == "edac":
        alpha, background, bql = p.edac
        # a closed periodic pipe: the pressure level is arbitrary, so its mean is held at zero
        # (`pinned` in SPH-DEM's pair_style hybrid, which reads the word zero as a pair style)
        pressure = (f"scheme edac edac_alpha {num(alpha)} background {num(background)} "
                    f"bql {'yes' if bql else 'no'} mean_pressure {'pinned' if porosity else 'zero'}")
    elif p.scheme == "deltaplus":
        factor, cap, ale, mean = p.deltaplus
        pressure += (f" scheme deltaplus shift_velocity {num(p.u_max)} shift_factor {num(factor)} "
                     f"shift_cap {num(cap)} shift_ale {ale} mean_density {mean}")
    words = [f"pair_style sph/wendland rho0 {num(p.rho0)} c0 {num(p.c0)} dp {num(p.dp)}",
             f"coefh {num(p.h / (3 ** 0.5 * p.dp))} {pressure}", visc,
             "wall mdbc " + " ".join(f"wall_type {t}" for t in range(2, 2 + n_wall_types))]
    if p.gravity is not None:
        words.append("gravity " + " ".join(num(g) for g in p.gravity))
    if p.sps:
        words.append("sps yes")
        if p.sps_length != "smagorinsky":
            words.append(f"sps_length {p.sps_length}")
        if p.sps_form != "stress":
            words.append(f"sps_form {p.sps_form}")
        if p.sps_damping:
            a_plus, u_tau = p.sps_damping
            words.append(f"sps_damping van_driest {num(a_plus)} {num(u_tau)}")
        wf = p.wall_function
        if wf:
            words.append(f"wall_function spalding {num(wf.kappa)} {num(wf.B)}")
            if math.isfinite(wf.reach):
                words.append(f"wall_reach {num(wf.reach)}")
            if wf.sample:
                words.append(f"wall_sample {num(wf.sample[0])} {num(wf.sample[1])}")
        if p.sps_damping or p.sps_length != "smagorinsky" or p.wall_function:
            words.append(f"wall_cylinder x 0 0 {num(p.R)}")
    if porosity:
        words.append("porosity yes")
    if p.threads > 1:
        words.append(f"threads {int(p.threads)}")
    return " ".join(words)


def plugin_line():
    lib = str(plugin_path())
    if not plugin_path().exists():  # built by `make setup`, not here: parallel jobs would race
        raise FileNotFoundError(f"SPH plugin {lib} is not built: run `make setup` (or make sph-plugin)")
    if any(c.isspace() or c in "\"'$#&" for c in lib):
        raise ValueError(f"plugin path {lib!r} must not contain blanks, quotes or $#&")
    return f"plugin load {lib}"


def setup_lines(p, n_wall_types, atom_style="sph"):
    """Plugin, box, particles and the mDBC ghost-node vectors."""
    return [
        plugin_line(), "units si", "dimension 3", f"atom_style {atom_style}", "boundary p f f",
        "atom_modify map array", "comm_modify vel yes",  # wall ghosts' velocities enter mDBC
        f"read_data {DATA_NAME}", "group fluid type 1", f"group wall type 2:{1 + n_wall_types}",
        # mDBC ghost node: the wall particle mirrored radially across r = R
        "fix mdbc all property/atom d_mdbc_gx d_mdbc_gy d_mdbc_gz ghost yes",
        f"variable R equal {num(p.R)}", "variable rw atom sqrt(y*y+z*z)",
        "variable gy atom 2*(v_R-v_rw)*y/v_rw", "variable gz atom 2*(v_R-v_rw)*z/v_rw",
        "set group wall d_mdbc_gy v_gy", "set group wall d_mdbc_gz v_gz",
    ]


# multi: per-type stencils, so the fluid-fluid pairs (2h) are not searched with the deepest wall
# layer's 2h + |g|max (cost: scripts/bench_sph_pipe.py, README "Cost")
def neighbor_lines(p, style="multi"):
    return [f"neighbor {num(0.2 * p.dp)} {style}", "neigh_modify every 1 delay 0 check yes one 10000 page 200000"]


def fluid_motion_lines(p, hold_volume=None):
    """The fluid's integrator and the flux-controlled drive (the driver sets v_drive);
    hold_volume D: the integrator holds the fluid's mean true density at rho0 (1 + D) (a closed
    section, WCSPH)."""
    lines = ["fix integrate fluid sph/wendland/integrate" + (" predict" if p.integrator == "predict" else "")
             + ("" if hold_volume is None else f" hold_volume {num(hold_volume)}"),
             f"variable drive equal {num(p.drive)}", "fix drive fluid gravity v_drive vector 1 0 0"]
    if p.gravity is not None:
        g = sum(c * c for c in p.gravity) ** 0.5
        lines.append(f"fix gravity fluid gravity {num(g)} vector " + " ".join(num(c / g) for c in p.gravity))
    return lines


def run_lines(p):
    return [f"timestep {num(p.dt)}", "thermo_style custom step time ke", "thermo_modify norm no flush yes",
            "thermo 1000"]


def input_text(p, n_wall_types=1):
    lines = (setup_lines(p, n_wall_types) + [pair_style(p, n_wall_types), "pair_coeff * *"]
             + neighbor_lines(p) + fluid_motion_lines(p) + run_lines(p))
    return "\n".join(lines) + "\n"


def control(scene, p, types):
    """What the driver and the reader need, as plain numbers."""
    s = scene.settings
    window = float(s.get("steady_window", 0.1)) * p.t_dev
    window_steps = max(50, int(round(window / p.dt)))
    return {
        "scheme": p.scheme, "integrator": p.integrator, "dt": p.dt, "dt_limit": p.dt_limit, "dt_bounds": p.dt_bounds, "c0": p.c0, "c0_mach": p.c0_mach,
        "coefh": p.h / (3 ** 0.5 * p.dp), "dp": p.dp, "h": p.h, "R": p.R, "length": p.length,
        "U": scene.U, "u_max": p.u_max, "rho0": p.rho0, "drive": p.drive, "t_dev": p.t_dev,
        "mu_max": p.mu_max, "hbp": list(p.hbp) if p.hbp else None, "sps": p.sps,
        "sps_damping": list(p.sps_damping) or None, "sps_length": p.sps_length,
        "sps_form": p.sps_form,
        "wall_function": {"kappa": wf.kappa, "B": wf.B, "reach": wf.reach if math.isfinite(wf.reach) else None,
                          "sample": list(wf.sample) or None}
        if (wf := p.wall_function) else None,
        "gravity": list(p.gravity) if p.gravity else None,
        "n_fluid": int((types == 1).sum()), "n_wall": int((types >= 2).sum()),
        "n_wall_layers": p.n_wall_layers, "n_axial": p.n_axial,
        # ten chunks a window: the reader's MAX_SNAPSHOTS (10) snapshots per window
        "window_steps": window_steps, "chunks_per_window": 10,
        # flux controller: plant time constant of the slowest mode, R^2/(5.78 nu) laminar
        "control_time": p.t_dev / (5.78 if scene.turbulence is None else 1.0),
        "steady_tolerance": float(s.get("steady_tolerance", 2e-3)),
        "sample_se_target": float(s.get("sample_se_target", SAMPLE_SE_TARGET)),
        "max_sample_windows": int(s.get("max_sample_windows", MAX_SAMPLE_WINDOWS)),
        "max_steps": int(s["max_steps"]) if "max_steps" in s else None,
        "sample_se_fraction": SAMPLE_SE_FRACTION,
        # the reference profile binned like the samples, for SAMPLE_SE_FRACTION only
        "reference_binned": bin_profile(lambda xi: reference_profile(scene, xi), p.R)[0].tolist(),
        "start_jitter": start_jitter(scene), "start_seed": int(s.get("start_seed", 1)),
        "density_limit": 0.01, "ke_blowup_factor": 4.0,
        "particle_reynolds": particle_reynolds(scene),
    }
