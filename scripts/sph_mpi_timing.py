#!/usr/bin/env python3
"""Wall time of SPH pipe runs on 1 and 2 MPI ranks, through the workflow's run_case.

Each run takes the same `max_steps` (so both do the same work whatever the machine's load),
serial and 2-rank runs interleaved, `--repeats` times; prints per case and rank count the
fastest run's wall time (start-up included), the driver's set-up and its steps per second,
and the 2-rank speed-up of the whole run and of the stepping.

    .venv/bin/python scripts/sph_mpi_timing.py [--steps 300] [--repeats 2]
"""

from __future__ import annotations

import argparse
import copy
import json
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from pipebench.config import builtin_config, regime_of  # noqa: E402
from pipebench.pipeline import run_case  # noqa: E402

# (label, preset, case, level): the smoke size and the default preset's finest laminar level
CASES = [("small: smoke newt_re20 L0 (D/dp 10)", "smoke", "newt_re20", "L0"),
         ("default: newt_re100 L3 (D/dp 30)", "default", "newt_re100", "L3")]


def timed(preset, case, level, ranks, steps, workdir):
    cfg = builtin_config()
    cfg["preset"] = preset
    family = cfg["cases"][case]["family"]
    settings = cfg["presets"][preset]["sph"][regime_of(family)]
    settings.update(ranks=ranks, max_steps=steps, budget_s=3600)
    out = Path(workdir) / f"{preset}_{case}_{level}_{ranks}" / "result.nc"
    ds = run_case(copy.deepcopy(cfg), "sph", case, level, out)
    outcome = json.loads((out.parent / "case" / "outcome.json").read_text())
    if ds.attrs["n_steps"] != steps:
        raise RuntimeError(f"{case} {level} on {ranks} ranks: {ds.attrs['status']}: {ds.attrs['reason']}")
    return {"wall_s": float(ds.attrs["wall_s"]), "setup_s": outcome["setup_s"],
            "steps_per_s": outcome["steps_per_s"], "particles": int(ds.attrs["n_elements"])}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=300)
    ap.add_argument("--repeats", type=int, default=2)
    args = ap.parse_args(argv)
    print("case | fluid particles | ranks | wall s | set-up s | steps/s | speed-up (run, stepping)")
    with tempfile.TemporaryDirectory() as tmp:
        for label, preset, case, level in CASES:
            best = {}
            for repeat in range(args.repeats):
                for ranks in (1, 2):
                    t = timed(preset, case, level, ranks, args.steps, Path(tmp) / str(repeat))
                    if ranks not in best or t["wall_s"] < best[ranks]["wall_s"]:
                        best[ranks] = t
            for ranks in (1, 2):
                t = best[ranks]
                speedup = "" if ranks == 1 else (f"{best[1]['wall_s'] / t['wall_s']:.2f}, "
                                                 f"{t['steps_per_s'] / best[1]['steps_per_s']:.2f}")
                print(f"{label} | {t['particles']} | {ranks} | {t['wall_s']:.1f} | {t['setup_s']:.1f} | "
                      f"{t['steps_per_s']:.1f} | {speedup}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
