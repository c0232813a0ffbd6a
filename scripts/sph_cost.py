#!/usr/bin/env python3
"""Estimated cost of every SPH pipe run of a preset (`make sph-cost`), before running anything.

Per (case, level): particles (the scene's lattice), dt and its limiting bound, the estimated
steps to the end of the sampling window, STEADY_FACTOR x t_dev/dt, and the wall time at
US_PER_PARTICLE_STEP (one rank), both per regime. A run whose estimate exceeds the preset's
budget_s is marked over_budget: that is what it will most likely record.

SPH-DEM runs (solver `sph_dem`) end when the spheres have settled, which no formula here
predicts: their steps are the archived run's simulated time over today's step (the contact bound,
the same at every fluid resolution), and their wall time that run's per fluid particle and step
(the spheres' contacts and coupling differ between cases: 6-12 us), the run of the same level
where there is one, else the case's finest. A case with no archived run gets a lower bound, one
`settle_window_s` of steps at the archived runs' median, marked `>=`, and counts at its budget in
the total.

`--check` calibrates instead: for every ok run archived under campaign/{preset}/sph it prints the
measured steps over t_dev/dt and wall time per particle and step beside the constants, and the
medians per regime, which is where the constants come from (the 2-core development machine under
its usual load; a faster or idle core divides the times).
"""

from __future__ import annotations

import argparse
import math
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pipebench.config import builtin_config, regime_settings, run_keys, validate_config  # noqa: E402
from pipebench.scene import build_scene  # noqa: E402
from solver_adapters.lammps.pipe import lattice, pipe_numbers  # noqa: E402

FIGURES = ("fig06", "fig07", "fig08", "fig09", "fig10")
# steps to the end of sampling over t_dev/dt, from the analytical start off the lattice with the
# PI flux controller: laminar at least 0.6 (the start window, 4 for the steady test, 1 sampled),
# then as many windows as the standard error needs; turbulent runs settle from the correlation's
# drive. Medians of the default campaign's ok runs (`--check`): laminar 0.61-1.96, turbulent
# 0.76-4.9
STEADY_FACTOR = {"laminar": 0.76, "turbulent": 2.75}
# run wall time per particle (fluid and wall) and step, one rank, development machine under its
# usual load, setup, chunk checks and sampling included; medians as above: laminar 1.4-7.0 us,
# turbulent (mixing length, wall function) 5.1-9.5 us
US_PER_PARTICLE_STEP = {"laminar": 3.0, "turbulent": 5.7}


def regime(scene):
    return "turbulent" if scene.turbulence is not None else "laminar"


def estimate(scene):
    p, kind = pipe_numbers(scene), regime(scene)
    n = len(lattice(p, scene.settings.get("wall_layout", "cubic"))[1])
    steps = STEADY_FACTOR[kind] * p.t_dev / p.dt
    per_step = US_PER_PARTICLE_STEP[kind] * 1e-6 * n
    return {"particles": n, "dt": p.dt, "dt_limit": p.dt_limit, "dev_steps": p.t_dev / p.dt, "steps": steps,
            "seconds": steps * per_step}


def sph_dem_archive(preset):
    """{(case, level): (simulated seconds, us per fluid particle-step)} of the archived ok sph_dem
    runs, from campaign/{preset}/sph_dem."""
    from pipebench.result import read_result

    cfg = validate_config(builtin_config())
    cfg["preset"] = preset
    found = {}
    for path in sorted((ROOT / "campaign" / preset / "sph_dem").glob("*/L*/result.nc")):
        a = read_result(path).attrs
        case, level = path.parts[-3], path.parts[-2]
        if a["status"] != "ok" or case not in cfg["cases"]:
            continue
        n = sph_dem_estimate(build_scene(cfg, case, "sph_dem", level), {})["particles"]
        found[(case, level)] = (float(a["n_steps"]) * float(a["dt"]),
                                float(a["wall_s"]) / float(a["n_steps"]) / n * 1e6)
    return found


def sph_dem_estimate(scene, archived):
    """Fluid particles, dt and its bound, steps (or their lower bound) and seconds of an sph_dem
    run; archived: sph_dem_archive's {(case, level): (simulated seconds, us per particle-step)}."""
    from solver_adapters.lammps.sph_dem import SETTLE_WINDOW_S, numbers

    p, _ = numbers(scene)
    n = len(lattice(p, scene.settings.get("wall_layout", "cubic"))[1])
    bound = min(p.dt_bounds, key=p.dt_bounds.get)
    own = sorted(level for case, level in archived if case == scene.case)
    known = bool(own)
    if known:
        simulated, us = archived[(scene.case, scene.level if scene.level in own else own[-1])]
    else:
        simulated = float(scene.settings.get("settle_window_s", SETTLE_WINDOW_S))
        us = statistics.median(u for _, u in archived.values()) if archived else float("nan")
    steps = simulated / p.dt
    return {"particles": n, "dt": p.dt, "dt_limit": bound, "steps": steps, "lower_bound": not known,
            "seconds": steps * us * 1e-6 * n}


def check(cfg, preset):
    """Print the measured steps over t_dev/dt and us per particle-step of every archived ok SPH
    run of the preset, and return their medians per regime: {regime: (factor, us, runs)}."""
    from pipebench.result import read_result

    found = {"laminar": ([], []), "turbulent": ([], [])}
    print(f"preset {preset}: case level steps/(t_dev/dt) us/(particle step)")
    for path in sorted((ROOT / "campaign" / preset / "sph").glob("*/L*/result.nc")):
        a = read_result(path).attrs
        case, level = path.parts[-3], path.parts[-2]
        if a["status"] != "ok" or case not in cfg["cases"]:
            continue
        sc = build_scene(cfg, case, "sph", level)
        e = estimate(sc)
        factor, us = float(a["n_steps"]) / e["dev_steps"], float(a["wall_s"]) / float(a["n_steps"]) / e["particles"] * 1e6
        found[regime(sc)][0].append(factor)
        found[regime(sc)][1].append(us)
        print(f"  {case:14s} {level} {factor:6.2f} {us:6.2f}")
    medians = {}
    for name, (factors, uss) in found.items():
        if factors:
            medians[name] = (statistics.median(factors), statistics.median(uss), len(factors))
            print(f"{name}: {len(factors)} runs, steps/(t_dev/dt) median {medians[name][0]:.2f} "
                  f"({min(factors):.2f}-{max(factors):.2f}; constant {STEADY_FACTOR[name]}), us per particle-step "
                  f"median {medians[name][1]:.2f} ({min(uss):.2f}-{max(uss):.2f}; constant "
                  f"{US_PER_PARTICLE_STEP[name]})")
    return medians


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="default")
    ap.add_argument("--check", action="store_true", help="measured against the constants, from campaign/{preset}")
    args = ap.parse_args()
    cfg = validate_config(builtin_config())
    cfg["preset"] = args.preset
    if args.check:
        check(cfg, args.preset)
        return 0
    total = 0.0
    print(f"preset {args.preset}: case run_key level D/dp particles dt(bound) steps est_s budget_s -> expected")
    for name, case in cfg["cases"].items():
        if case.get("figure") not in FIGURES or "sph" not in case.get("solvers", []):
            continue
        for key in run_keys(cfg, "sph", case["family"]):  # sph, then sph@scheme per further scheme
            settings = regime_settings(cfg, key, case["family"])
            if name not in settings.get("cases", [name]):
                continue
            for k in range(len(settings["ladder"])):
                sc = build_scene(cfg, name, key, f"L{k}")
                e, budget = estimate(sc), sc.settings["budget_s"]
                fits = e["seconds"] <= budget
                total += min(e["seconds"], budget)
                print(f"  {name:14s} {key:9s} L{k} {sc.resolution:3d} {e['particles']:6d} {e['dt']:.3g} ({e['dt_limit']}) "
                      f"{e['steps']:9.0f} {e['seconds']:9.0f} {budget:6.0f} -> {'ok' if fits else 'over_budget'}")
    archived = sph_dem_archive(args.preset)
    for name, case in cfg["cases"].items():
        settings = regime_settings(cfg, "sph_dem", case["family"])
        if "sph_dem" not in case.get("solvers", []) or settings is None or name not in settings.get("cases", [name]):
            continue
        for k in range(len(settings["ladder"])):
            sc = build_scene(cfg, name, "sph_dem", f"L{k}")
            e, budget = sph_dem_estimate(sc, archived), sc.settings["budget_s"]
            fits = e["seconds"] <= budget
            total += min(e["seconds"], budget) if not e["lower_bound"] else budget
            mark = ">=" if e["lower_bound"] else "  "
            verdict = "unknown" if e["lower_bound"] and (fits or math.isnan(e["seconds"])) else "ok" if fits else "over_budget"
            print(f"  {name:14s} {'sph_dem':9s} L{k} {sc.resolution:3d} {e['particles']:6d} {e['dt']:.3g} ({e['dt_limit']}) "
                  f"{mark}{e['steps']:7.0f} {mark}{e['seconds']:7.0f} {budget:6.0f} -> "
                  f"{verdict}")
    print(f"total, each run capped at its budget (an SPH-DEM run without an archived one of its case "
          f"counts at its budget): {total / 3600:.1f} CPU hours")
    return 0


if __name__ == "__main__":
    sys.exit(main())
