#!/usr/bin/env python3
"""Estimated cost of every SPH pipe run of a preset (`make sph-cost`), before running anything.

Per (case, level): particles (the scene's lattice), dt and its limiting bound, the estimated
steps to the end of the sampling window, STEADY_FACTOR x t_dev/dt, and the wall time at
US_PER_PARTICLE_STEP (one rank). Both constants are measured (solver_adapters/lammps/README.md,
"Measured"), on the 2-core development machine under its usual load; a faster or idle core
divides the times. A run whose estimate exceeds the preset's budget_s is marked over_budget:
that is what it will most likely record.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pipebench.config import builtin_config, regime_settings, run_keys, validate_config  # noqa: E402
from pipebench.scene import build_scene  # noqa: E402
from solver_adapters.lammps.pipe import lattice, pipe_numbers  # noqa: E402

FIGURES = ("fig06", "fig07", "fig08", "fig09", "fig10")
# steps to the end of sampling over t_dev/dt, from the analytical start off the lattice with
# the PI flux controller: at least 0.6 (the start window, 4 for the steady test, 1 sampled), then as many
# windows as the standard error needs; measured 0.61-1.17 (README, "Off-lattice start"), so 1.0
STEADY_FACTOR = 1.0
# run wall time per particle and step, one rank, development machine under its usual load
# (setup, chunk checks and sampling included): measured 5.8-9.8 us, Newtonian and HBP alike
US_PER_PARTICLE_STEP = 8.0


def estimate(scene):
    p = pipe_numbers(scene)
    n = len(lattice(p, scene.settings.get("wall_layout", "cubic"))[1])
    steps = STEADY_FACTOR * p.t_dev / p.dt
    per_step = US_PER_PARTICLE_STEP * 1e-6 * n
    return {"particles": n, "dt": p.dt, "dt_limit": p.dt_limit, "steps": steps, "seconds": steps * per_step}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="default")
    args = ap.parse_args()
    cfg = validate_config(builtin_config())
    cfg["preset"] = args.preset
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
    print(f"total, each run capped at its budget: {total / 3600:.1f} CPU hours")
    return 0


if __name__ == "__main__":
    sys.exit(main())
