"""SPH-DEM adapter (solver `sph_dem`): the SPH pipe section of solver `sph` with the case's
spheres as LAMMPS granular atoms, coupled by the plugin's `fix sph/dem/couple` (unresolved,
locally averaged, Anderson-Jackson model A with the Di Felice drag: Yang et al. 2024 eq. 19-24;
solver_adapters/lammps/README.md, "SPH-DEM").

render: the YADE packing of the case's C_s with the same seed as `cfd_dem` (the workflow's
`packing` output both runs take, so both methods start from the same spheres wherever the fluid
section, a whole number of fluid spacings, is as long as cfd_dem's); the
fluid lattice, wall layers and start profile of solver `sph`; each fluid particle carries the
superficial mass eps rho0 dp^3 of its start porosity (the plugin's formula), so the start is at
P = 0; the spheres start at the reference profile's velocity at their radius.

The physics each scene holds: the pipe wall for the spheres (`fix wall/gran/region` on the
cylinder r = R, the contact law of `dem_contact`) and for the porosity (the fix's
`wall_correction`, `mirror` by default, about the same cylinder); the flux-controlled body
force on the fluid (the mean pressure gradient G = rho_f a) and V_p G on each sphere; gravity on
the spheres less
their buoyancy, and none on the fluid, whose hydrostatic pressure would only balance that
buoyancy (an exact split for a constant-density fluid, and it keeps the WCSPH density variation
below 1 % without raising c0 to 10 sqrt(g D)); for the paper scheme the fluid's mean true density
held at rho0 (1 + hold_volume) (fix sph/wendland/integrate hold_volume), which the closed
section's continuity alone lets creep.

The time step is the smallest of the SPH bounds, the drag relaxation 0.1 tau_p and the Hertz
contact time at the largest reference velocity over `contact_steps` (12 by default, DPMFoam's
collision resolution in `cfd_dem`). Only the paper's WCSPH is coupled (the plugin refuses EDAC).
"""

from __future__ import annotations

import json
import math
import shutil
from dataclasses import replace
from pathlib import Path

import numpy as np

from pipebench.binning import bin_lagrangian, concentration_profile
from pipebench.result import key_numbers, make_result
from solver_adapters.yade.packing import packing_for

from .read import read as read_fluid
from .run import run as run_driver
from .granular import contact_law
from .pipe import (CFL, STIFF_MARGIN, STIFF_MAX, jitter_fluid, lattice, pipe_numbers, reference_profile,
                   wall_layer_types)
from .render import (CONTROL_NAME, DATA_NAME, INPUT_NAME, box_half_width, control, fluid_motion_lines,
                     neighbor_lines, pair_style, run_lines, setup_lines, start_jitter)
from .sph_cases import num
from .sph_dem_cases import Coupled, correction, porosity
from .sph_dem_cases import timestep as coupled_bounds

HC_DP = 1.5  # coupling smoothing length over d_p (README, "SPH-DEM pipe adapter": the averaging length)
SELF_CORRECTION = "suspension"  # the fix's correction of the averaged fluid velocity (README, hindered settling)
# the fix's porosity kernel at the pipe wall: `mirror` holds C_s 30 % at hc 1.5 d_p, where `none`
# and `renormalise` let fluid cross the wall (README, "SPH-DEM pipe adapter": why a fluid particle
# crosses the wall)
WALL_CORRECTION = "mirror"
WALL_CORRECTIONS = ("none", "renormalise", "mirror")
CONTACT_STEPS = 12
# the paper's Table 2 contact (references/paper_tables.yaml), the one `cfd_dem` uses
CONTACT = {"E": 4.0e5, "nu": 0.5, "e": 0.75, "mu": 0.4}
CS_TOLERANCE = 0.01
# the developed test's particle-height trend, as cfd_dem's (dpmfoam/chunks.py developed)
SETTLE_RATE, SETTLE_WINDOW_S = 0.07, 0.9


def coupled_of(scene, p):
    """The coupling numbers of a scene: fluid spacing and viscosity cap from the SPH pipe."""
    s, q = scene.settings, scene.particles
    mu = p.mu_max if p.hbp else p.mu
    return Coupled(rho_f=p.rho0, mu=mu, dp=p.dp, c0=p.c0, d=q.d_p, rho_s=q.rho_s,
                   hc=float(s.get("coupling_hc_dp", HC_DP)) * q.d_p, g=math.hypot(*scene.gravity),
                   self_correction=str(s.get("self_correction", SELF_CORRECTION)),
                   E=CONTACT["E"], nu_p=CONTACT["nu"], e=CONTACT["e"], mu_fric=CONTACT["mu"])


def wall_correction_of(scene):
    """The preset's `wall_correction` (one of WALL_CORRECTIONS), checked: it goes into the input."""
    value = scene.settings.get("wall_correction", WALL_CORRECTION)
    if value not in WALL_CORRECTIONS:
        raise ValueError(f"case {scene.case!r}: field 'wall_correction' = {value!r}: must be one of "
                         f"{', '.join(WALL_CORRECTIONS)}")
    return value


def numbers(scene):
    """(PipeNumbers with the coupled step and bounds, Coupled)."""
    if scene.particles is None:
        raise ValueError(f"case {scene.case!r}: sph_dem needs a particle-laden case")
    p = pipe_numbers(scene)
    if p.scheme not in ("paper", "edac"):
        raise ValueError(f"case {scene.case!r}: field 'scheme' = {p.scheme!r}: sph_dem couples the "
                         "paper's WCSPH or EDAC (the delta+ ALE terms have no porosity form)")
    wall_correction_of(scene)
    c = coupled_of(scene, p)
    _, extra = coupled_bounds(c, p.u_max)
    steps = float(scene.settings.get("contact_steps", CONTACT_STEPS))
    extra["contact"] = extra["contact"] * 20 / steps
    extra.pop("acoustic"), extra.pop("viscous")  # the pipe's own (stiffened c0, viscosity cap)
    # where the drag or contact bound sets the step, the fluid is stiffened for free as in
    # pipe.stiffened_sound_speed: the porosity's motion then moves the density 1/c0^2 less
    others = min(v for k, v in dict(p.dt_bounds, **extra).items() if k != "acoustic")
    c0 = min(max(p.c0, CFL * p.h / (STIFF_MARGIN * others) - p.u_max), STIFF_MAX * p.c0_mach)
    bounds = dict(p.dt_bounds, **extra, acoustic=CFL * p.h / (c0 + p.u_max))
    factor = float(scene.settings.get("dt_factor", 1.0))
    edac = p.edac
    if edac and "background" not in scene.settings:
        # EDAC's transport velocity drives the particles to equal volumes m/rho, while the
        # porosity needs fewer fluid particles where the spheres are (rho = eps rho0); at the
        # stiffened c0 its background pressure (8 rho0 c0^2) breaks the coupled pipe (lammps README)
        edac = (edac[0], 0.0, edac[2])
    return (replace(p, c0=c0, dt=factor * min(bounds.values()), dt_bounds=bounds, edac=edac),
            replace(c, c0=c0))


def packing_length(scene):
    """The section length the packing fills: the fluid section's, a whole number of spacings
    (the scene's own wherever that is whole, so cfd_dem's packing)."""
    return pipe_numbers(scene).length


def render(scene, case_dir):
    """The case around the run's packing (solver_adapters.yade.packing.packing_for): the one
    cfd_dem takes for the same case and seed."""
    p, _ = numbers(scene)
    packing = packing_for(scene, case_dir, packing_length(scene))
    spheres = np.c_[packing["x"].values % p.length, packing["y"].values, packing["z"].values]
    return render_spheres(scene, case_dir, spheres, packing["d"].values,
                          float(packing.attrs["C_s_measured"]))


def render_spheres(scene, case_dir, spheres, d, packing_C_s=None):
    """The case for given sphere centres (n, 3) and diameters in the scene's pipe section."""
    case_dir = Path(case_dir)
    p, c = numbers(scene)
    q = scene.particles
    if case_dir.exists():
        shutil.rmtree(case_dir)
    case_dir.mkdir(parents=True)
    spheres, d = np.asarray(spheres, dtype=float).reshape(-1, 3), np.asarray(d, dtype=float)
    pos, types = lattice(p, scene.settings.get("wall_layout", "cubic"))
    types = wall_layer_types(p, pos, types)
    pos = jitter_fluid(p, pos, types, start_jitter(scene), int(scene.settings.get("start_seed", 1)))
    fluid = types == 1
    eps = np.ones(len(types))
    # periodic along x only: no sphere image across the wall
    wall = wall_correction_of(scene)
    eps[fluid] = porosity(pos[fluid], spheres, d, c.hc, box=(p.length, 1e30, 1e30), eps_min=c.eps_min,
                          cylinder_R=None if wall == "none" else p.R, wall=wall)
    n_wall_types = int(types.max()) - 1
    solid_type = n_wall_types + 2
    xi = np.minimum(np.hypot(pos[:, 1], pos[:, 2]) / p.R, 1.0)
    u = np.where(fluid, reference_profile(scene, xi), 0.0)
    u_s = reference_profile(scene, np.minimum(np.hypot(spheres[:, 1], spheres[:, 2]) / p.R, 1.0))
    write_data(case_dir / DATA_NAME, p, pos, types, eps, u, spheres, d, q.rho_s, u_s, solid_type)
    (case_dir / INPUT_NAME).write_text(input_text(scene, p, c, n_wall_types, solid_type))
    ctl = control(scene, p, types)
    vol = math.pi / 6 * np.sum(d**3) / (math.pi * p.R**2 * p.length)
    ctl.update({"coupled": True, "solid_type": solid_type, "n_spheres": int(len(d)), "d_p": q.d_p,
                "C_s": q.C_s, "rho_s": q.rho_s, "hc": c.hc,
                "packing_C_s": float(vol if packing_C_s is None else packing_C_s),
                "eps_start_min": float(eps[fluid].min()), "eps_start_mean": float(eps[fluid].mean()),
                "fluid_mass": float(np.sum(eps[fluid]) * p.rho0 * p.dp**3),
                "overlap_limit": float(scene.settings.get("max_overlap_dp", 0.05)), "eps_floor": c.eps_min,
                "self_correction": c.self_correction, "wall_correction": wall, "down": down_of(scene),
                "settle_rate": float(scene.settings.get("settle_rate", SETTLE_RATE)),
                "settle_window_s": float(scene.settings.get("settle_window_s", SETTLE_WINDOW_S))})
    (case_dir / CONTROL_NAME).write_text(json.dumps(ctl, indent=1))
    return case_dir


# the paper scheme's held mean true density over rho0, minus 1 (regime setting `hold_volume`): a
# background pressure of about rho0 c0^2 times it (lammps README, "SPH-DEM pipe adapter"); it is
# hashed with every sph_dem run as pipebench.scene.METHOD['sph_dem']: change both together
HOLD_VOLUME = 5.0e-4


def hold_volume_of(scene):
    """The regime's `hold_volume` offset, None where the preset sets it false (the free drift)."""
    value = scene.settings.get("hold_volume", HOLD_VOLUME)
    return None if value is False else float(value)


def down_of(scene):
    """Unit vector of gravity across the pipe (y, z) or None: the particle height is measured
    against it."""
    g = np.asarray(scene.gravity, dtype=float)[1:]
    n = float(np.linalg.norm(g))
    return (g / n).tolist() if n > 0 else None


def write_data(path, p, pos, types, eps, u, spheres, d, rho_s, u_s, solid_type):
    """Data file, atom_style hybrid sph sphere: id type x y z rho esph cv diameter density. A
    fluid or wall particle is a point sphere (diameter 0: `density` is its mass), the fluid's the
    superficial eps rho0 dp^3 at the superficial density eps rho0."""
    half = box_half_width(p)
    n = len(types) + len(d)
    head = [f"LAMMPS data file: SPH-DEM pipe section, {n} atoms", "", f"{n} atoms",
            f"{solid_type} atom types", "", f"0 {num(p.length)} xlo xhi", f"{num(-half)} {num(half)} ylo yhi",
            f"{num(-half)} {num(half)} zlo zhi", "", "Atoms # hybrid", ""]
    m = eps * p.rho0 * p.dp**3
    rho = eps * p.rho0
    atoms = [f"{i} {t} {x!r} {y!r} {z!r} {r!r} 0 0 0 {mi!r}"
             for i, t, (x, y, z), r, mi in zip(range(1, len(types) + 1), types.tolist(), pos.tolist(),
                                               rho.tolist(), m.tolist())]
    first = len(types) + 1
    atoms += [f"{i} {solid_type} {x!r} {y!r} {z!r} {p.rho0!r} 0 0 {di!r} {rho_s!r}"
              for i, (x, y, z), di in zip(range(first, n + 1), spheres.tolist(), d.tolist())]
    # hybrid with sphere: vx vy vz and the angular velocity wx wy wz
    vel = [f"{i} {v!r} 0 0 0 0 0" for i, v in enumerate(u.tolist(), start=1)]
    vel += [f"{i} {v!r} 0 0 0 0 0" for i, v in zip(range(first, n + 1), u_s.tolist())]
    Path(path).write_text("\n".join(head + atoms + ["", "Velocities", ""] + vel) + "\n")


def input_text(scene, p, c, n_wall_types, solid_type):
    law = contact_law(CONTACT)
    g = np.asarray(scene.gravity, dtype=float)
    g_s = c.g * (1 - c.rho_f / c.rho_s)
    lines = setup_lines(p, n_wall_types, atom_style="hybrid sph sphere")
    lines += [f"group solid type {solid_type}",
              "fix eps all property/atom d_sph_eps ghost yes", "set group all d_sph_eps 1.0",
              # EDAC's averaged pressure equation: the rate of eps along each fluid particle
              *(["fix deps all property/atom d_sph_deps"] if p.scheme == "edac" else []),
              f"pair_style hybrid {pair_style(p, n_wall_types, porosity=True)[len('pair_style '):]} granular",
              "pair_coeff * * sph/wendland", f"pair_coeff {solid_type} {solid_type} granular {law}",
              f"pair_coeff 1*{solid_type - 1} {solid_type} none",
              # ghosts within 2 hc + skin of every sphere and fluid particle
              f"comm_modify vel yes cutoff {num(2 * c.hc + 0.2 * p.dp)}"]
    lines += neighbor_lines(p, style="bin")
    wall = wall_correction_of(scene)
    # the fluid domain for the porosity kernel: the pipe, axis x through the section's centre
    cylinder = f" wall_cylinder x 0 0 {num(p.R)}" if wall != "none" else ""
    lines += [f"fix couple all sph/dem/couple fluid fluid solid solid hc {num(c.hc)} rho_f {num(c.rho_f)} "
              f"eps_min {num(c.eps_min)} self_correction {correction(c)} wall_correction {wall}{cylinder}"]
    lines += fluid_motion_lines(p, hold_volume=hold_volume_of(scene) if p.scheme != "edac" else None)
    lines += ["fix move solid nve/sphere",
              f"region pipe cylinder x 0 0 {num(p.R)} INF INF side in units box",
              f"fix pipe_wall solid wall/gran/region granular {law} region pipe",
              # the mean pressure gradient rho_f a on the sphere's volume
              f"variable sdrive equal v_drive*{num(c.rho_f / c.rho_s)}",
              "fix solid_drive solid gravity v_sdrive vector 1 0 0"]
    if g_s != 0.0:
        lines.append(f"fix solid_weight solid gravity {num(g_s)} vector " + " ".join(num(v) for v in g / np.linalg.norm(g)))
    lines += run_lines(p)
    return "\n".join(lines) + "\n"


def run(scene, case_dir, budget_s):
    return run_driver(scene, case_dir, budget_s)


def read(scene, case_dir, run):
    """The fluid's result of solver `sph` plus the spheres: u_particle and c/C_s on the 40
    sections (pooled sphere samples), the checks of `cfd_dem` as attributes."""
    case_dir = Path(case_dir)
    ds = read_fluid(scene, case_dir, run)
    ctl = json.loads((case_dir / CONTROL_NAME).read_text())
    attrs = dict(ds.attrs)
    q, R, L = scene.particles, scene.geometry.R, ctl["length"]
    out = run.outcome
    attrs.update({
        "n_particles": ctl["n_spheres"], "d_p": q.d_p, "rho_s": q.rho_s, "C_s_target": q.C_s,
        "coupling": f"fix sph/dem/couple: unresolved, locally averaged (Anderson-Jackson model A), "
                    f"Di Felice drag, V_p(-grad P + div tau), hc {ctl['hc'] / q.d_p:g} d_p, "
                    f"self_correction {ctl.get('self_correction', 'own')}, "
                    f"wall_correction {ctl.get('wall_correction', 'none')}",
        "contact": "E {E:g} Pa, nu {nu}, e {e}, mu {mu} (Hertz-Mindlin, coeff_restitution)".format(**CONTACT),
        "mesh": attrs.get("mesh", "") + f", {ctl['n_spheres']} spheres",
        "eps_start_min": ctl["eps_start_min"], "eps_start_mean": ctl["eps_start_mean"],
        "C_s_packing": ctl["packing_C_s"],
    })
    for key in ("eps_min", "eps_max", "eps_clamped", "overlap_max_over_dp", "spheres_lost", "self_uncorrected_max",
                "settle_trend_R_per_s", "settled", "fluid_volume_drift"):
        if key in out:
            attrs[key] = out[key]
    profiles = {"u_liquid": ds["u_liquid"].values, "u_liquid_std": ds["u_liquid_std"].values}
    samples = case_dir / "samples.npz"
    s = np.load(samples) if samples.exists() else None
    if s is None or "sx" not in s or s["sx"].size == 0:
        return make_result(attrs, **profiles)
    u_p, u_p_std, _ = bin_lagrangian(s["sy"], s["sz"], s["su"], R)
    n_axial = max(1, round(L / (2 * q.d_p)))
    c = concentration_profile(s["sx"], s["sy"], s["sz"], R, L, n_axial)
    profiles.update(u_particle=u_p, u_particle_std=u_p_std, c_over_cs=c)
    attrs["c_over_cs_area_mean"] = float(np.mean(c))
    attrs["particle_y_mean_over_R"] = float(np.mean(s["sy"])) / R
    n_snap = int(s["snapshots"]) if "snapshots" in s else 1
    attrs["C_s_measured"] = len(s["sx"]) / n_snap * math.pi * q.d_p**3 / 6 / (math.pi * R**2 * L)
    for name in ("u_liquid", "u_particle", "c_over_cs"):
        attrs.update(key_numbers(profiles[name], name))
    found = checks(scene, ctl, out, attrs)
    attrs.update(found)
    failed = [f"{k[6:]}: {v[8:]}" for k, v in found.items() if v != "ok"]
    if failed and attrs["status"] == "ok":
        attrs["status"] = "failed"
        attrs["reason"] = "; ".join(failed)
    elif failed:
        attrs["reason"] = "; ".join([attrs["reason"]] + failed) if attrs["reason"] else "; ".join(failed)
    return make_result(attrs, **profiles)


def checks(scene, ctl, out, attrs):
    """cfd_dem's checks: sphere count, C_s, overlap, porosity range (and the flux, for ok runs)."""
    s, q = scene.settings, scene.particles
    found = {"check_count": "ok" if not out.get("spheres_lost") else
             f"failed: {out['spheres_lost']} of {ctl['n_spheres']} spheres left the pipe",
             "check_C_s": "ok" if abs(attrs["C_s_measured"] / q.C_s - 1) <= CS_TOLERANCE else
             f"failed: mean C_s {attrs['C_s_measured']:.4f} for {q.C_s}"}
    limit = s.get("max_overlap_dp", 0.05)
    worst = out.get("overlap_max_over_dp", 0.0)
    found["check_overlap"] = "ok" if worst < limit else f"failed: overlap {worst:.3g} d_p above {limit}"
    clamped = out.get("eps_clamped", 0)
    found["check_porosity"] = "ok" if not clamped else \
        f"failed: porosity clamped at {ctl['eps_floor']} at {clamped:g} fluid particles"
    if attrs["status"] == "ok" and np.isfinite(attrs.get("flow_rate_error", np.nan)):
        tol = s.get("flux_tolerance", 0.02)
        if abs(attrs["flow_rate_error"]) > tol:
            found["check_flux"] = f"failed: flux error {attrs['flow_rate_error']:+.3%} above {tol:.0%}"
    return found


__all__ = ["render", "run", "read"]
