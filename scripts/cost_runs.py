#!/usr/bin/env python3
"""Short real runs for the campaign planner's cost model (pipebench/plan.py), one at a time.

`cost_runs.py --preset paper --budget 90 sph:newt_re100:L3 ...` runs each (solver, case, level)
of the preset through pipebench.pipeline.run_case with its budget_s replaced by --budget, into
results/costs/{preset}/{solver}/{case}/{level}/result.nc. A run that ends over_budget still
records its steps, elements and loop time, which is what the per-step cost needs; step counts
come from runs that end ok. Harvest the rows with `python -m pipebench.cost_archive`.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pipebench.config import builtin_config, regime_of, validate_config  # noqa: E402
from pipebench.pipeline import run_case  # noqa: E402
from pipebench.runner import check_name  # noqa: E402


def parse_target(text):
    parts = text.split(":")
    if len(parts) != 3:
        raise SystemExit(f"target {text!r}: expected solver:case:level, e.g. sph:newt_re100:L3")
    return tuple(check_name(p, w) for p, w in zip(parts, ("solver", "case", "level")))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="default")
    ap.add_argument("--budget", type=float, help="budget_s of every run (default: the preset's)")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "costs")
    ap.add_argument("targets", nargs="+", type=parse_target)
    args = ap.parse_args(argv)
    config = validate_config(builtin_config())
    config["preset"] = args.preset
    for solver, case, level in args.targets:
        if case not in config["cases"]:
            raise SystemExit(f"case {case!r} is not in the case matrix")
        block = config["presets"][args.preset][solver][regime_of(config["cases"][case]["family"])]
        if args.budget is not None:
            if not 1 <= args.budget <= 86400:
                raise SystemExit(f"--budget {args.budget} is out of range: must be 1-86400 s")
            block["budget_s"] = args.budget
        out = args.out / args.preset / solver / case / level / "result.nc"
        ds = run_case(config, solver, case, level, out)
        print(f"{solver} {case} {level}: {ds.attrs['status']}, {ds.attrs['n_steps']} steps, "
              f"{ds.attrs['n_elements']} elements, {ds.attrs['wall_s']:.1f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
