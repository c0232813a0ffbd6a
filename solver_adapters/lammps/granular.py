"""LAMMPS GRANULAR: head-on impact scenes against Hertz theory, and packing -> data file.

Contact law (pair_style granular, LAMMPS 2025.7.22 from PyPI): `hertz/material E e nu` with
`damping coeff_restitution` (LAMMPS turns e into the damping of the Hertz dashpot with the Tsuji
mapping, eta_n = sqrt(5) beta(e) sqrt(m* k) delta^(1/4); references/hertz.py shows this mapping
is exact when the contact ends at zero overlap, which is what LAMMPS does: the force is not clipped
without `limit_damping`), `tangential mindlin NULL 0 mu` (k_t from E and nu, no tangential dashpot). The wall is
`fix wall/gran` with the same law and material, a flat plane: R* = R, m* = m.

Input files are built from numbers only (floats through repr); no user text reaches LAMMPS.
"""

from __future__ import annotations

import math
import shutil
import sys
from pathlib import Path

import numpy as np

from verification.dem import contact as dc
from pipebench.runner import run_logged

CODE = "lammps"
# No tangential dashpot: with LAMMPS' x_gamma_t = 1 a strongly damped oblique impact gets far
# less tangential impulse than mu |F_n| allows (e = 0.1: 0.46 of m v_n instead of 1.37)
X_GAMMA_T = 0.0
GAP_STEPS = 3


def lmp_executable():
    """The venv's lmp (PyPI lammps wheel), next to the running python."""
    exe = Path(sys.executable).with_name("lmp")
    return str(exe) if exe.exists() else (shutil.which("lmp") or "lmp")


def _num(x):
    value = float(x)
    if not math.isfinite(value):
        raise ValueError(f"non-finite number {x!r} in a LAMMPS input")
    return repr(value)


def contact_law(case):
    """The granular model words shared by pair_coeff and fix wall/gran."""
    return (f"hertz/material {_num(case['E'])} {_num(case['e'])} {_num(case['nu'])} "
            f"tangential mindlin NULL {_num(X_GAMMA_T)} {_num(case['mu'])} "
            "damping coeff_restitution")


def render_impact(case, dt, t_end, case_dir):
    """Write in.impact for one impact; the history goes to traj.txt (t, overlap, v_rel)."""
    case_dir = Path(case_dir)
    case_dir.mkdir(parents=True, exist_ok=True)
    d, v = case["d"], case["v"]
    r = d / 2
    gap = GAP_STEPS * v * dt
    box = 4 * d
    y_hi = box + case.get("v_t", 0.0) * t_end  # room for the tangential travel of an oblique impact
    lines = [
        "units si", "atom_style sphere", "atom_modify map array", "dimension 3",
        "boundary f f f", "newton off", "comm_modify vel yes",
        f"region box block {_num(-box)} {_num(box)} {_num(-box)} {_num(y_hi)} {_num(-box)} {_num(box)} units box",
        "create_box 1 box",
    ]
    law = contact_law(case)
    if case["scene"] == "wall":
        lines += [f"create_atoms 1 single {_num(-(r + gap))} 0 0 units box",
                  f"set atom * diameter {_num(d)} density {_num(case['rho'])}",
                  f"set atom 1 vx {_num(v)} vy {_num(case.get('v_t', 0.0))}",
                  "pair_style granular", f"pair_coeff * * {law}",
                  f"fix wall all wall/gran granular {law} xplane NULL 0.0",
                  f"variable ov equal {_num(r)}+x[1]", "variable vr equal vx[1]"]
    else:
        lines += [f"create_atoms 1 single {_num(-(r + gap / 2))} 0 0 units box",
                  f"create_atoms 1 single {_num(r + gap / 2)} 0 0 units box",
                  f"set atom * diameter {_num(d)} density {_num(case['rho'])}",
                  f"set atom 1 vx {_num(v / 2)}", f"set atom 2 vx {_num(-v / 2)}",
                  "pair_style granular", f"pair_coeff * * {law}",
                  f"variable ov equal {_num(d)}-(x[2]-x[1])", "variable vr equal vx[1]-vx[2]"]
    n_steps = int(math.ceil(t_end / dt))
    lines += [
        f"neighbor {_num(0.25 * d)} bin",
        "fix integrate all nve/sphere",
        f"timestep {_num(dt)}",
        'fix hist all print 1 "$(time:%.12e) $(v_ov:%.12e) $(v_vr:%.12e)" file traj.txt screen no',
        "thermo 0",
        f"run {n_steps}",
        # the rebound of an oblique impact: tangential velocity and spin omega R (friction
        # turns +y slip into -z spin for a contact on the +x side)
        "write_dump all custom rebound.txt id vy omegaz modify format float %.12e",
    ]
    (case_dir / "in.impact").write_text("\n".join(lines) + "\n")
    return n_steps


def read_history(case_dir):
    data = np.loadtxt(Path(case_dir) / "traj.txt", comments="#", ndmin=2)
    return data[:, 0], data[:, 1], data[:, 2]


def lammps_version(log_path):
    try:
        first = Path(log_path).read_text().splitlines()[0]
    except (OSError, IndexError):
        return "unknown"
    return first.strip()


def _render_and_run(case, case_dir, budget_s):
    """One impact scene, long enough for the approach and two elastic contact times: (dt, outcome)."""
    dt, _ = dc.auto_dt(case)
    render_impact(case, dt, (GAP_STEPS + 5) * dt + 2.0 * dc.reference(case)["tc_elastic"], case_dir)
    outcome = run_logged([lmp_executable(), "-in", "in.impact", "-log", "log.lammps",
                          "-screen", "none"], case_dir, case_dir / "run.log", budget_s)
    return dt, outcome


def run_impacts(cases, work_dir, budget_s=600):
    """One LAMMPS run per impact; rows for every case (failed runs give failed rows)."""
    rows, work_dir = [], Path(work_dir)
    for i, case in enumerate(cases):
        case_dir = work_dir / f"impact_{i:03d}"
        dt, outcome = _render_and_run(case, case_dir, budget_s)
        word, why = dc.run_verdict(outcome, "lmp", budget_s)
        if word != "ok":
            rows.append(dc.failed_rows(CODE, [case], why, outcome.wall_s, word)[0])
            continue
        e, tc, omax, status = dc.measure(*read_history(case_dir), case["d"])
        rows.append(dc.row(CODE, case, e, tc, omax, dt, outcome.wall_s, status))
    return rows


def run_oblique(cases, work_dir, budget_s=600):
    """Oblique wall impacts: rows of verification.dem.contact.OBLIQUE_COLUMNS."""
    rows, work_dir = [], Path(work_dir)
    for i, case in enumerate(cases):
        case_dir = work_dir / f"oblique_{i:03d}"
        _, outcome = _render_and_run(case, case_dir, budget_s)
        vt = spin = math.nan
        word, why = dc.run_verdict(outcome, "lmp", budget_s)
        status = f"{word}: {why}" if why else word
        if status == "ok":
            final = np.loadtxt(case_dir / "rebound.txt", skiprows=9, ndmin=2)
            vt, spin = float(final[0, 1]), -float(final[0, 2]) * case["d"] / 2
            t, ov, _ = read_history(case_dir)
            if not (ov[-1] < 0 < ov.max()):
                status = "failed: contact not closed within the recorded time"
        rows.append(dc.oblique_row(CODE, case, vt, spin, outcome.wall_s, status))
    return rows


def write_packing_data(packing, path):
    """LAMMPS data file (atom_style sphere: id type diameter density x y z) of a neutral packing
    (solver_adapters.yade.packing): box periodic along x over [0, L), the pipe axis at y = z = 0."""
    R, L = float(packing.attrs["R"]), float(packing.attrs["L"])
    d = packing["d"].values
    rho = float(packing.attrs["rho_s"])
    margin = R + float(d.max())
    lines = ["PipeBench packing (solver_adapters/yade neutral format)", "",
             f"{d.size} atoms", "1 atom types", "",
             f"0.0 {_num(L)} xlo xhi", f"{_num(-margin)} {_num(margin)} ylo yhi",
             f"{_num(-margin)} {_num(margin)} zlo zhi", "", "Atoms # sphere", ""]
    for i, (x, y, z, di) in enumerate(zip(packing["x"].values, packing["y"].values,
                                          packing["z"].values, d), start=1):
        lines.append(f"{i} 1 {_num(di)} {_num(rho)} {_num(x % L)} {_num(y)} {_num(z)}")
    Path(path).write_text("\n".join(lines) + "\n")
    return path


def load_packing(packing, case_dir, budget_s=60):
    """Read the packing into LAMMPS (read_data) and return (n_atoms, total_mass) as LAMMPS reports
    them, to prove the data file loads."""
    case_dir = Path(case_dir)
    case_dir.mkdir(parents=True, exist_ok=True)
    write_packing_data(packing, case_dir / "packing.data")
    lines = ["units si", "atom_style sphere", "boundary p f f", "read_data packing.data",
             "variable n equal count(all)", "variable m equal mass(all)",
             'print "PACKING $(v_n:%.0f) $(v_m:%.12e)"']
    (case_dir / "in.load").write_text("\n".join(lines) + "\n")
    outcome = run_logged([lmp_executable(), "-in", "in.load", "-log", "log.lammps", "-screen",
                          "none"], case_dir, case_dir / "run.log", budget_s)
    if outcome.returncode != 0:
        raise RuntimeError(f"LAMMPS could not read the packing: see {case_dir / 'log.lammps'}")
    for line in (case_dir / "log.lammps").read_text().splitlines():
        if line.startswith("PACKING "):
            _, n, m = line.split()
            return int(n), float(m)
    raise RuntimeError("LAMMPS printed no PACKING line")
