"""Campaign planner (`make plan PRESET=paper [CORES=N NODES=M]`): predicted core-hours and wall
time per rule and in total, from a cost model fitted above the start-up cost.

Model, per solver, on archived measured runs (pipebench/measured_costs.csv, one core each):
wall = t0 + k * steps * elements^q, least squares on relative residuals, so t0 is the start-up
cost and k elements^q the cost of one step (q = 1: a time per element-step; q < 1 where per-step
overheads still weigh, as on the OpenFOAM wedges of a few hundred cells). Steps: SPH from the
physics, the development time over the time step (scripts/sph_cost.py, t_dev/dt) times the
measured ratio of steps to it; OpenFOAM (steady SIMPLE) as resolution^2, viscous diffusion over a
cell-sized pseudo-time step, from the finest archived level of the yield-stress ladders, the
costliest OpenFOAM runs. Each run is capped at its preset's budget_s (it ends over_budget there)
and at max_iterations.
Validation: the model refitted without the finest archived level predicts that level (held out).
CFD-DEM has no model yet: its runs are counted at their budget, as an upper bound.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

ROOT = Path(__file__).resolve().parent.parent
ARCHIVE = Path(__file__).with_name("measured_costs.csv")
RULES = {"openfoam": "openfoam_run", "sph": "lammps_run", "cfd_dem": "dpmfoam_run"}
TOLERANCE = 0.25  # held-out level predicted within 25 %


def load_archive(path=ARCHIVE):
    with open(path) as fh:
        rows = [r for r in csv.DictReader(line for line in fh if not line.startswith("#"))]
    for r in rows:
        for key in ("resolution", "elements", "steps"):
            r[key] = int(r[key])
        r["wall_s"], r["physics_steps"] = float(r["wall_s"]), float(r["physics_steps"] or "nan")
    return [r for r in rows if r["status"] == "ok"]


@dataclass
class Rate:
    """wall = t0 + k * steps * elements^q: the start-up cost t0 and the cost of a step, a power
    of the elements (q < 1 where per-step overheads weigh, as on OpenFOAM's small meshes); with
    the relative RMS residual of the fit."""
    t0: float
    k: float
    q: float
    spread: float

    def wall(self, elements, steps):
        return self.t0 + self.k * steps * float(elements) ** self.q


def fit_rate(rows):
    """Least squares on relative residuals (every run weighs alike), t0 >= 0, 0 <= q <= 2."""
    steps = np.array([r["steps"] for r in rows], float)
    elements = np.array([r["elements"] for r in rows], float)
    wall = np.array([r["wall_s"] for r in rows])

    def residual(p):
        return (p[0] + np.exp(p[1]) * steps * elements ** p[2]) / wall - 1

    k0 = np.log(np.median(wall / (steps * elements)))
    fit = least_squares(residual, [0.0, k0, 1.0], bounds=([0.0, -50.0, 0.0], [np.inf, 50.0, 2.0]))
    t0, log_k, q = fit.x
    return Rate(float(t0), float(np.exp(log_k)), float(q), float(np.sqrt(np.mean(fit.fun ** 2))))


def openfoam_steps(rows, resolution, case=None):
    """SIMPLE iterations at `resolution`: viscous diffusion across the radius over SIMPLE's
    cell-sized pseudo-time step, so they grow as resolution^2 from the finest archived level of
    the case (of the archived yield-stress cases, geometric mean, for other cases)."""
    mine = [r for r in rows if r["case"] == case] or rows
    finest = max(r["resolution"] for r in mine)
    ref = math.exp(np.mean([math.log(r["steps"]) for r in mine if r["resolution"] == finest]))
    return ref * (resolution / finest) ** 2


def sph_steps_ratio(rows):
    """Measured steps over the physics estimate t_dev/dt (geometric mean)."""
    return math.exp(np.mean([math.log(r["steps"] / r["physics_steps"]) for r in rows]))


def held_out(rows, solver):
    """Refit without the finest archived level of `solver`; predicted and measured wall there."""
    mine = [r for r in rows if r["solver"] == solver]
    finest = max(r["resolution"] for r in mine)
    train = [r for r in mine if r["resolution"] < finest]
    rate = fit_rate(train)
    out = []
    for r in (r for r in mine if r["resolution"] == finest):
        steps = (openfoam_steps(train, finest, r["case"]) if solver == "openfoam"
                 else sph_steps_ratio(train) * r["physics_steps"])
        predicted = rate.wall(r["elements"], steps)
        out.append({"case": r["case"], "resolution": finest, "predicted_s": predicted,
                    "measured_s": r["wall_s"], "error": predicted / r["wall_s"] - 1})
    return out


def openfoam_elements(scene):
    from solver_adapters.openfoam.mesh import mesh_kind, ogrid_cells
    axial = int(scene.settings.get("axial_cells", 1))
    if mesh_kind(scene) == "ogrid":
        n_t, n_r = ogrid_cells(scene.resolution)
        return axial * (n_t * n_t + 4 * n_t * n_r)
    return axial * scene.resolution


def planned_runs(config):
    """(rule, case, level, cores, predicted wall s, note) of every figure run of the preset."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from pipebench.config import levels, run_keys
    from pipebench.scene import build_scene
    from sph_cost import estimate

    rows = load_archive()
    rates = {s: fit_rate([r for r in rows if r["solver"] == s]) for s in ("openfoam", "sph")}
    of_rows = [r for r in rows if r["solver"] == "openfoam"]
    ratio = sph_steps_ratio([r for r in rows if r["solver"] == "sph"])
    runs = []
    for name, case in config["cases"].items():
        if "figure" not in case:
            continue
        for key in (k for s in case["solvers"] for k in run_keys(config, s, case["family"])):
            for level in levels(config, key, case["family"]):
                scene = build_scene(config, name, key, level)
                solver = scene.solver
                if name not in scene.settings.get("cases", [name]):
                    continue
                budget = scene.settings["budget_s"]
                cores = scene.settings.get("ranks", 1)
                if solver == "openfoam":
                    steps = min(openfoam_steps(of_rows, scene.resolution, name),
                                scene.settings.get("max_iterations", math.inf))
                    wall = rates[solver].wall(openfoam_elements(scene), steps)  # no MPI gain assumed
                    note = "model"
                elif solver == "sph":
                    e = estimate(scene)
                    wall, note = rates[solver].wall(e["particles"], ratio * e["steps"]), "model"
                elif solver == "cfd_dem":
                    wall, note = budget, "no model: budget"
                else:
                    continue
                if wall > budget:
                    wall, note = budget, note + ", capped at budget"
                runs.append({"rule": RULES[solver], "case": name, "level": level, "cores": cores,
                             "wall_s": wall, "note": note})
    return runs, rates


def summarise(runs, rates, cores):
    """Per rule and in total: core-hours and wall hours on `cores` cores (list scheduling by
    core-hours, never shorter than the longest run)."""
    table = {}
    for r in runs:
        t = table.setdefault(r["rule"], {"runs": 0, "core_h": 0.0, "longest_h": 0.0, "capped": 0})
        t["runs"] += 1
        t["core_h"] += r["wall_s"] * r["cores"] / 3600
        t["longest_h"] = max(t["longest_h"], r["wall_s"] / 3600)
        t["capped"] += "budget" in r["note"]
    for rule, t in table.items():
        solver = next(s for s, name in RULES.items() if name == rule)
        t["spread"] = rates[solver].spread if solver in rates else math.nan
        t["wall_h"] = max(t["core_h"] / cores, t["longest_h"])
    return table


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper")
    ap.add_argument("--cores", type=int, default=2, help="cores per node")
    ap.add_argument("--nodes", type=int, default=1)
    args = ap.parse_args(argv)
    sys.path.insert(0, str(ROOT))
    from pipebench.config import builtin_config, validate_config

    config = validate_config(builtin_config())
    config["preset"] = args.preset
    cores = args.cores * args.nodes
    runs, rates = planned_runs(config)
    table = summarise(runs, rates, cores)
    print(f"preset {args.preset} on {cores} cores ({args.nodes} node(s) x {args.cores}); "
          "times of the development machine's cores")
    for solver, rate in rates.items():
        print(f"  model {solver}: wall = {rate.t0:.2f} s + {rate.k:.3g} s x steps x elements^"
              f"{rate.q:.2f} (fit spread {100 * rate.spread:.0f} %)")
    print(f"  {'rule':14s} {'runs':>5s} {'core-h':>10s} {'wall-h':>9s} {'longest-h':>10s} "
          f"{'at budget':>9s}  uncertainty")
    total_core, total_wall = 0.0, 0.0
    for rule, t in sorted(table.items()):
        unc = "budget bound" if math.isnan(t["spread"]) else f"+-{100 * t['spread']:.0f} % (fit)"
        print(f"  {rule:14s} {t['runs']:5d} {t['core_h']:10.2f} {t['wall_h']:9.2f} "
              f"{t['longest_h']:10.2f} {t['capped']:9d}  {unc}")
        total_core += t["core_h"]
    total_wall = max(total_core / cores, max(t["longest_h"] for t in table.values()))
    print(f"  {'total':14s} {len(runs):5d} {total_core:10.2f} {total_wall:9.2f}")
    rows = load_archive()
    for solver in ("openfoam", "sph"):
        for h in held_out(rows, solver):
            within = abs(h["error"]) <= TOLERANCE
            print(f"  held out {solver} {h['case']} at {h['resolution']}: predicted "
                  f"{h['predicted_s']:.1f} s, measured {h['measured_s']:.1f} s "
                  f"({100 * h['error']:+.0f} %{'' if within else ', beyond 25 %'})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
