#!/usr/bin/env python3
"""The SPS wall damping study (issue 15): one turbulent SPH case at one level with the regime's
`sps_damping` none and van_driest, against the DNS profile and Colebrook.

`sps_damping.py --preset default --case turb_re4500 --level L0` runs each setting through
pipebench.pipeline.run_case into results/studies/sps_damping/{preset}/{case}/{level}/{setting}/
result.nc (a run already there is read, not rerun) and writes results/tables/sps_damping.csv:
per setting the status, wall time, the RMS of the binned profile against the DNS profile over U
(rms_error_measured), the friction factor 8 tau_w / rho U^2 from the drive's wall stress and its
error against Colebrook (analysis.summary.result_row).
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.summary import result_row  # noqa: E402
from pipebench.config import builtin_config, regime_of, validate_config  # noqa: E402
from pipebench.pipeline import run_case  # noqa: E402
from pipebench.runner import check_name  # noqa: E402
from pipebench.tables import write_csv_atomic  # noqa: E402

COLUMNS = ["case", "level", "sps_damping", "status", "reason", "wall_s", "n_steps", "rms_error",
           "rms_error_measured", "friction_factor", "friction_factor_colebrook", "friction_error"]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="default")
    ap.add_argument("--case", default="turb_re4500")
    ap.add_argument("--level", default="L0")
    ap.add_argument("--settings", nargs="+", default=["none", "van_driest"])
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "studies" / "sps_damping")
    ap.add_argument("--table", type=Path, default=ROOT / "results" / "tables" / "sps_damping.csv")
    args = ap.parse_args(argv)
    check_name(args.preset, "preset"), check_name(args.case, "case"), check_name(args.level, "level")
    base = validate_config(builtin_config())
    base["preset"] = args.preset
    regime = regime_of(base["cases"][args.case]["family"])
    rows = []
    for setting in args.settings:
        config = copy.deepcopy(base)
        config["presets"][args.preset]["sph"][regime]["sps_damping"] = setting
        config = validate_config(config)  # a setting outside the schema's enum is refused before any run
        check_name(setting, "sps_damping")
        target = args.out / args.preset / args.case / args.level / setting / "result.nc"
        if not target.exists():
            run_case(config, "sph", args.case, args.level, target, target.with_suffix(".log"))
        row, _ = result_row("fig10", config, target)
        rows.append({"sps_damping": setting} | {k: row.get(k, "") for k in COLUMNS if k != "sps_damping"})
        print({k: rows[-1][k] for k in ("sps_damping", "status", "wall_s", "rms_error_measured", "friction_error")},
              flush=True)
    write_csv_atomic(rows, args.table, COLUMNS)
    print(f"wrote {args.table}")


if __name__ == "__main__":
    main()
