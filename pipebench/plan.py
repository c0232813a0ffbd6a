"""Campaign planner (`make plan PRESET=paper [CORES=N NODES=M]`): predicted core-hours and wall time
per solver (the workflow's `run` jobs) and in total, with their uncertainty, from a cost model in two separate parts.

CPU time of a run = c + steps x (a + b x elements), one core:
- per-step cost (a + b x elements, c the start-up CPU): linear least squares on relative
  residuals over the archived runs that record the CPU time of their stepping loop
  (pipebench/measured_costs.csv, harvested by pipebench.cost_archive), per solver and regime;
  CPU time, not wall time, because the archive's machine is shared and loaded (wall time there
  is stretched by up to 3x). a is the per-step overhead that dominates OpenFOAM's small wedges.
- steps, from the physics and the stopping rule. SPH: the drive's windows are 0.1 t_dev long
  (t_dev = R^2/nu_w laminar, R/u_tau turbulent) and it passes its steady test after the start
  window and STEADY_WINDOWS more at the earliest, then samples at least one: steps = (0.6 +
  e/resolution^2) t_dev/dt, e the fitted excess of noisier coarse levels (window noise^2 falls
  as the particles per section, resolution^2). OpenFOAM (steady SIMPLE): steps = A res^2 + B per
  case, viscous diffusion across the radius at SIMPLE's cell-sized pseudo-time step plus a
  resolution-free part (A ~ 0 for Newtonian cases, which converge in a near-fixed count).
Each run is capped at its preset's budget_s (it ends over_budget there) and at max_iterations.
Uncertainty: the relative RMS residuals of the two fits combined per run; within a rule the
runs' errors are taken as fully correlated (one model), across rules as independent.
Validation: every part refitted without the finest level of each archived ladder predicts that
level (held out): steps, the per-step cost, and the run's CPU time where a run has both.
CFD-DEM has no model yet (no archived CFD-DEM run): its runs count at their budget, a bound.
"""

from __future__ import annotations

import argparse
import csv
import math
import sys
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import lsq_linear

ROOT = Path(__file__).resolve().parent.parent
ARCHIVE = Path(__file__).with_name("measured_costs.csv")
# the plan's rows: the jobs of the workflow's rule `run`, per solver
RULES = {"openfoam": "run openfoam", "sph": "run sph", "cfd_dem": "run cfd_dem"}
TOLERANCE = 0.25  # held-out level predicted within 25 %
STEADY_WINDOW = 0.1  # the drive's window over t_dev (render.py's steady_window default)
# the paper's Table 3 methods, by the names its single-phase rows stand for (analysis/cost.py)
PAPER_LABEL = {("single_phase", "cfd_dem"): "CFD", ("single_phase", "sph_dem"): "SPH",
               ("particle_laden", "cfd_dem"): "CFD-DEM", ("particle_laden", "sph_dem"): "SPH-DEM"}


def sph_floor():
    """Steps over t_dev/dt of the shortest SPH run: the start window, STEADY_WINDOWS tested
    windows and one sampled window."""
    from solver_adapters.lammps.drive import STEADY_WINDOWS
    return (1 + STEADY_WINDOWS + 1) * STEADY_WINDOW


def regime(row):
    return "turbulent" if row["family"] == "turbulent_newtonian" else "laminar"


def load_archive(path=ARCHIVE):
    """ok and over_budget rows (both have real steps and times; only ok rows feed the step
    models). Repeated runs of a level (another source) are kept: they differ (SIMPLE counts
    by up to 10 % between two runs of one config hash) and both are measurements."""
    with open(path) as fh:
        rows = list(csv.DictReader(line for line in fh if not line.startswith("#")))
    out = []
    for r in rows:
        if r["status"] not in ("ok", "over_budget"):
            continue
        for key in ("resolution", "elements", "particles", "steps", "cores"):
            r[key] = int(r[key])
        for key in ("wall_s", "loop_cpu_s", "physics_steps"):
            r[key] = float(r[key]) if r[key] else math.nan
        out.append(r)
    return out


def relative_lsq(columns, target):
    """Non-negative coefficients x of target ~ columns @ x on relative residuals; the fitted
    x and the relative RMS residual (over n - p degrees of freedom where n > p)."""
    M = np.column_stack(columns) / target[:, None]
    fit = lsq_linear(M, np.ones(len(target)), bounds=(0, np.inf))
    res = M @ fit.x - 1
    dof = max(len(target) - len(fit.x), 1)
    return fit.x, float(np.sqrt(np.sum(res ** 2) / dof))


@dataclass
class StepCost:
    """CPU s of a run = c + steps (a + b elements), with the fit's relative RMS residual."""
    c: float
    a: float
    b: float
    spread: float
    n: int

    def cpu(self, elements, steps):
        return self.c + steps * (self.a + self.b * elements)


def fit_step_cost(rows):
    rows = [r for r in rows if not math.isnan(r["loop_cpu_s"])]
    if len(rows) < 3:
        raise ValueError(f"{len(rows)} archived runs with a loop CPU time; the per-step cost needs 3")
    steps = np.array([r["steps"] for r in rows], float)
    elements = np.array([r["elements"] for r in rows], float)
    cpu = np.array([r["loop_cpu_s"] for r in rows])
    (c, a, b), spread = relative_lsq([np.ones_like(steps), steps, steps * elements], cpu)
    return StepCost(float(c), float(a), float(b), spread, len(rows))


def fit_costs(rows):
    """Per-step costs per (solver, regime), turbulence adding transport equations, and pooled
    per solver (key (solver, None)) for a regime with fewer than 3 runs."""
    groups = defaultdict(list)
    for r in rows:
        if r["solver"] in ("openfoam", "sph"):
            groups[(r["solver"], regime(r))].append(r)
            groups[(r["solver"], None)].append(r)
    costs = {}
    for key, group in groups.items():
        try:
            costs[key] = fit_step_cost(group)
        except ValueError:
            pass
    return costs


def step_cost_for(costs, solver, reg):
    """The regime's fit, else the solver's pooled one."""
    return costs.get((solver, reg)) or costs[(solver, None)]


@dataclass
class OpenfoamSteps:
    """SIMPLE iterations = A res^2 + B per archived case; cases without a ladder of their own
    take the median A and B of their family, else of their regime."""
    per_case: dict
    by_family: dict
    by_regime: dict
    spread: float

    def steps(self, case, family, reg, resolution):
        A, B = self.per_case.get(case) or self.by_family.get(family) or self.by_regime[reg]
        return A * resolution ** 2 + B


def fit_openfoam_steps(rows):
    ok = [r for r in rows if r["solver"] == "openfoam" and r["status"] == "ok"]
    ladders = defaultdict(list)
    for r in ok:
        ladders[(r["case"], r["family"])].append(r)
    per_case, residuals, family, reg = {}, [], defaultdict(list), defaultdict(list)
    for (case, fam), ladder in ladders.items():
        if len({r["resolution"] for r in ladder}) < 2:
            continue
        res = np.array([r["resolution"] for r in ladder], float)
        steps = np.array([r["steps"] for r in ladder], float)
        (A, B), spread = relative_lsq([res ** 2, np.ones_like(res)], steps)
        per_case[case] = (A, B)
        residuals += [spread] * max(len(ladder) - 2, 0)
        family[fam].append((A, B))
        reg[regime(ladder[0])].append((A, B))

    def median(pairs):
        return {k: tuple(np.median(np.array(v), axis=0)) for k, v in pairs.items()}

    spread = float(np.sqrt(np.mean(np.square(residuals)))) if residuals else math.nan
    return OpenfoamSteps(per_case, median(family), median(reg), spread)


@dataclass
class SphSteps:
    """SPH steps = (floor + excess / res^2) t_dev/dt."""
    floor: float
    excess: float
    spread: float

    def steps(self, resolution, physics_steps):
        return (self.floor + self.excess / resolution ** 2) * physics_steps


def fit_sph_steps(rows):
    ok = [r for r in rows if r["solver"] == "sph" and r["status"] == "ok" and r["physics_steps"] > 0]
    floor = sph_floor()
    ratio = np.array([r["steps"] / r["physics_steps"] for r in ok])
    res = np.array([r["resolution"] for r in ok], float)
    # (floor + excess / res^2) / ratio - 1 -> least squares, excess >= 0
    fit = lsq_linear((1 / res ** 2 / ratio)[:, None], 1 - floor / ratio, bounds=(0, np.inf))
    excess = float(fit.x[0])
    pred = floor + excess / res ** 2
    spread = float(np.sqrt(np.sum((pred / ratio - 1) ** 2) / max(len(ok) - 1, 1)))
    return SphSteps(floor, float(excess), spread)


def ladders_of(rows, solver, min_levels):
    """(case, preset) -> rows of a ladder of `solver` with at least min_levels levels."""
    out = defaultdict(list)
    for r in rows:
        if r["solver"] == solver:
            out[(r["case"], r["preset"])].append(r)
    return {k: v for k, v in out.items() if len({r["resolution"] for r in v}) >= min_levels}


def finest_rows(rows, solver, min_levels, status=None):
    """The finest level of every ladder of `solver` (with `status` if given)."""
    keep = [r for r in rows if status is None or r["status"] == status]
    out = []
    for ladder in ladders_of(keep, solver, min_levels).values():
        finest = max(r["resolution"] for r in ladder)
        out += [r for r in ladder if r["resolution"] == finest]
    return out


def predicted_steps(rows, r):
    """Steps of row r from the step model refitted without r's level."""
    train = [t for t in rows if t is not r]
    if r["solver"] == "openfoam":
        train = [t for t in train if not (t["case"] == r["case"] and t["resolution"] >= r["resolution"])]
        model = fit_openfoam_steps(train)
        return model.steps(r["case"], r["family"], regime(r), r["resolution"])
    train = [t for t in train if t["resolution"] < r["resolution"]]
    return fit_sph_steps(train).steps(r["resolution"], r["physics_steps"])


def held_out(rows, solver):
    """Refit without the finest level of each ladder and predict it: steps (ok ladders), the
    CPU time at the measured steps (the per-step cost), and the CPU time at the predicted
    steps where the run has both. Each check: dict with kind, case, resolution, predicted,
    measured, error."""
    out = []
    # a case's own SIMPLE ladder keeps two levels to refit A and B on; the SPH step model is
    # pooled over cases, so every run at its finest archived resolution is held out
    if solver == "openfoam":
        stepping = finest_rows(rows, solver, 3, status="ok")
    else:
        stepping = [r for r in rows if r["solver"] == solver and r["status"] == "ok" and r["physics_steps"] > 0]
        stepping = [r for r in stepping if r["resolution"] == max(t["resolution"] for t in stepping)]
    for r in stepping:
        p = predicted_steps(rows, r)
        out.append({"kind": "steps", "case": r["case"], "preset": r["preset"], "resolution": r["resolution"],
                    "predicted": p, "measured": float(r["steps"])})
    stepped = {(h["case"], h["preset"], h["resolution"]) for h in out}
    held = finest_rows([r for r in rows if not math.isnan(r["loop_cpu_s"])], solver, 2)
    held_ids = {id(r) for r in held}
    costs = fit_costs([r for r in rows if id(r) not in held_ids])
    for r in held if (solver, None) in costs else []:  # too few runs left to refit on: no check
        cost = step_cost_for(costs, solver, regime(r))
        out.append({"kind": "cost", "case": r["case"], "preset": r["preset"], "resolution": r["resolution"],
                    "predicted": cost.cpu(r["elements"], r["steps"]), "measured": r["loop_cpu_s"]})
        if (r["case"], r["preset"], r["resolution"]) in stepped:
            steps = predicted_steps(rows, r)
            out.append({"kind": "cpu", "case": r["case"], "preset": r["preset"], "resolution": r["resolution"],
                        "predicted": cost.cpu(r["elements"], steps), "measured": r["loop_cpu_s"]})
    for h in out:
        h["error"] = h["predicted"] / h["measured"] - 1
    return out


def held_out_summary(checks):
    """Per kind: the sum of predicted over the sum of measured, minus 1 (what a plan totals)."""
    out = {}
    for kind in ("steps", "cost", "cpu"):
        mine = [h for h in checks if h["kind"] == kind]
        if mine:
            out[kind] = sum(h["predicted"] for h in mine) / sum(h["measured"] for h in mine) - 1
    return out


def openfoam_elements(scene):
    from solver_adapters.openfoam.mesh import mesh_kind, ogrid_cells
    axial = int(scene.settings.get("axial_cells", 1))
    if mesh_kind(scene) == "ogrid":
        n_t, n_r = ogrid_cells(scene.resolution)
        return axial * (n_t * n_t + 4 * n_t * n_r)
    return axial * scene.resolution


@dataclass
class Model:
    costs: dict
    openfoam_steps: OpenfoamSteps
    sph_steps: SphSteps

    def cpu(self, solver, reg, elements, steps):
        return step_cost_for(self.costs, solver, reg).cpu(elements, steps)

    def spread(self, solver, reg):
        cost = step_cost_for(self.costs, solver, reg).spread
        steps = self.openfoam_steps.spread if solver == "openfoam" else self.sph_steps.spread
        return math.hypot(cost, steps)


def fit_model(rows):
    return Model(fit_costs(rows), fit_openfoam_steps(rows), fit_sph_steps(rows))


def planned_runs(config, model):
    """Every figure run of the preset: rule, case, level, cores, predicted run time run_s (the CPU
    time of one core, i.e. the wall time on a dedicated core), its relative uncertainty (0 where
    capped at the budget) and a note."""
    sys.path.insert(0, str(ROOT / "scripts"))
    from sph_cost import estimate

    from pipebench.config import levels, run_keys
    from pipebench.scene import build_scene

    runs = []
    for name, case in config["cases"].items():
        if "figure" not in case:
            continue
        reg = "turbulent" if case["family"] == "turbulent_newtonian" else "laminar"
        for key in (k for s in case["solvers"] for k in run_keys(config, s, case["family"])):
            for level in levels(config, key, case["family"]):
                scene = build_scene(config, name, key, level)
                solver = scene.solver
                if name not in scene.settings.get("cases", [name]):
                    continue
                budget = scene.settings["budget_s"]
                cores = scene.settings.get("ranks", 1)
                if solver == "openfoam":
                    steps = min(model.openfoam_steps.steps(name, case["family"], reg, scene.resolution),
                                scene.settings.get("max_iterations", math.inf))
                    cpu = model.cpu(solver, reg, openfoam_elements(scene), steps)
                    note = "model"  # no MPI gain assumed: ranks x the serial time
                elif solver == "sph":
                    e = estimate(scene)
                    steps = model.sph_steps.steps(scene.resolution, e["dev_steps"])
                    cpu, note = model.cpu(solver, reg, e["particles"], steps), "model"
                elif solver == "cfd_dem":
                    cpu, note = budget, "no model: budget"
                else:
                    continue
                spread = model.spread(solver, reg) if note == "model" else 0.0
                if cpu > budget:
                    cpu, spread, note = budget, 0.0, note + ", capped at budget"
                runs.append({"rule": RULES[solver], "case": name, "level": level, "cores": cores,
                             "run_s": cpu, "spread": spread, "note": note})
    return runs


def summarise(runs, cores):
    """Per solver row: core-hours with their uncertainty and wall hours on `cores` cores (list
    scheduling by core-hours, never shorter than the longest run)."""
    table = {}
    for r in runs:
        t = table.setdefault(r["rule"], {"runs": 0, "core_h": 0.0, "sigma_h": 0.0, "longest_h": 0.0,
                                         "capped": 0})
        t["runs"] += 1
        t["core_h"] += r["run_s"] * r["cores"] / 3600
        t["sigma_h"] += r["spread"] * r["run_s"] * r["cores"] / 3600  # one model: correlated
        t["longest_h"] = max(t["longest_h"], r["run_s"] / 3600)
        t["capped"] += "budget" in r["note"]
    for t in table.values():
        t["wall_h"] = max(t["core_h"] / cores, t["longest_h"])
    return table


def print_model(model):
    for (solver, reg), c in sorted(model.costs.items(), key=str):
        if reg is None:
            continue
        print(f"  per-step cost {solver} {reg}: CPU = {c.c:.2f} s + steps x ({1e3 * c.a:.3g} ms + "
              f"{1e6 * c.b:.3g} us x elements) ({c.n} runs, spread {100 * c.spread:.0f} %)")
    s = model.sph_steps
    print(f"  steps sph: ({s.floor:.2f} + {s.excess:.1f}/res^2) t_dev/dt (spread {100 * s.spread:.0f} %); "
          f"openfoam: A res^2 + B per case, {len(model.openfoam_steps.per_case)} cases "
          f"(spread {100 * model.openfoam_steps.spread:.0f} %)")


def print_held_out(rows, every):
    """Per solver and kind: levels within 25 %, the error of the sum, the misses by name; with
    `every`, one line per held-out level."""
    print("  held out (refitted without the finest level of each ladder; CPU s of the stepping loop):")
    for solver in ("openfoam", "sph"):
        checks = held_out(rows, solver)
        summary = held_out_summary(checks)
        for kind, total in summary.items():
            mine = [h for h in checks if h["kind"] == kind]
            misses = [h for h in mine if abs(h["error"]) > TOLERANCE]
            print(f"    {solver:8s} {kind:5s} {len(mine) - len(misses)}/{len(mine)} levels within 25 %, "
                  f"sum {100 * total:+.0f} %, worst {100 * max((h['error'] for h in mine), key=abs):+.0f} %"
                  + ("; beyond: " + ", ".join(f"{h['case']} res {h['resolution']} {100 * h['error']:+.0f} %"
                                              for h in misses) if misses else ""))
        for h in checks if every else []:
            unit = "" if h["kind"] == "steps" else " s"
            print(f"      {h['kind']:5s} {h['case']:18s} {h['preset']:7s} res {h['resolution']:3d}: "
                  f"predicted {h['predicted']:9.1f}{unit}, measured {h['measured']:9.1f}{unit} "
                  f"({100 * h['error']:+.0f} %)")


def print_paper_rows():
    from references import paper_tables
    t3 = paper_tables()["table3"]
    parts = [f"{PAPER_LABEL[(flow, m)]} {v['cpu_h']:g} h ({v['elements']} elements)"
             for flow in ("single_phase", "particle_laden") for m, v in t3[flow].items()]
    print("  paper Table 3 (12 CPU cores, one Table 3 case each): " + "; ".join(parts))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="paper")
    ap.add_argument("--cores", type=int, default=2, help="cores per node")
    ap.add_argument("--nodes", type=int, default=1)
    ap.add_argument("--held-out", action="store_true", help="print every held-out level")
    args = ap.parse_args(argv)
    if args.cores < 1 or args.nodes < 1:
        raise SystemExit(f"--cores {args.cores} --nodes {args.nodes}: both must be >= 1")
    sys.path.insert(0, str(ROOT))
    from pipebench.config import builtin_config, validate_config

    config = validate_config(builtin_config())
    if args.preset not in config["presets"]:
        raise SystemExit(f"--preset {args.preset!r}: must be one of {', '.join(config['presets'])}")
    config["preset"] = args.preset
    cores = args.cores * args.nodes
    rows = load_archive()
    model = fit_model(rows)
    runs = planned_runs(config, model)
    table = summarise(runs, cores)
    print(f"preset {args.preset} on {cores} cores ({args.nodes} node(s) x {args.cores}); CPU time of the "
          "development machine's cores")
    print_model(model)
    print(f"  {'rule':14s} {'runs':>5s} {'core-h':>10s} {'+-':>8s} {'wall-h':>9s} {'longest-h':>10s} {'at budget':>9s}")
    total_core, total_var = 0.0, 0.0
    for rule, t in sorted(table.items()):
        note = "  (budget bound, no model)" if rule == RULES["cfd_dem"] else ""
        print(f"  {rule:14s} {t['runs']:5d} {t['core_h']:10.2f} {t['sigma_h']:8.2f} {t['wall_h']:9.2f} "
              f"{t['longest_h']:10.2f} {t['capped']:9d}{note}")
        total_core += t["core_h"]
        total_var += t["sigma_h"] ** 2  # rules: independent models
    total_wall = max(total_core / cores, max(t["longest_h"] for t in table.values()))
    print(f"  {'total':14s} {len(runs):5d} {total_core:10.2f} {math.sqrt(total_var):8.2f} {total_wall:9.2f}")
    print("  costliest modelled runs: " + "; ".join(
        f"{r['rule']} {r['case']} {r['level']} {r['run_s'] * r['cores'] / 3600:.1f} core-h"
        f"{' (budget)' if 'budget' in r['note'] else ''}"
        for r in sorted((r for r in runs if r["note"].startswith("model")),
                        key=lambda r: -r["run_s"] * r["cores"])[:4]))
    print_paper_rows()
    print_held_out(rows, args.held_out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
