#!/usr/bin/env python3
"""The SPH smoothing-length study (issue 15): single-phase SPH cases at one level with the
kernel's h = coefh sqrt(3) dp at several coefh, and what each does to the profile error against
the case's exact profile, its particle noise and its cost.

`sph_coefh.py --preset default --level L0 --cases newt_re20 newt_re100 --coefh 0.8 1.0` runs each
(case, coefh) through pipebench.pipeline.run_case with the regime's `coefh` replaced, into
results/studies/sph_coefh/{preset}/{case}/{level}/coefh{c}/result.nc (a run already there is
read, not rerun), and writes results/tables/sph_coefh.csv: per run the status, reason, wall
time, steps, time step, particle Reynolds number, density variation, cross-stream velocity, the
RMS error over the 40 sections against the exact profile over U (analysis.errors, the figures'
measure) and the same over the rings within 0.2 R of the wall and over the core inside them
(analysis.methods.band_rms).
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.errors import profile_errors  # noqa: E402
from analysis.methods import band_rms  # noqa: E402
from pipebench.config import builtin_config, regime_of, validate_config  # noqa: E402
from pipebench.pipeline import run_case  # noqa: E402
from pipebench.result import read_result  # noqa: E402
from pipebench.runner import check_name  # noqa: E402
from pipebench.tables import write_csv_atomic  # noqa: E402

ATTRS = ["status", "reason", "wall_s", "n_steps", "dt", "particle_reynolds", "density_variation_max",
         "cross_velocity_rms"]
COLUMNS = ["case", "level", "coefh"] + ATTRS + ["rms_error", "rms_core", "rms_wall_layer"]
WALL_LAYER_R = 0.2  # the layer within 0.2 R of the wall: one d_p of the particle-laden cases


def row(ds, case, level, coefh):
    a = ds.attrs
    out = {"case": case, "level": level, "coefh": coefh, **{k: a.get(k, "") for k in ATTRS}}
    if a["status"] == "ok" and "u_reference" in ds:
        u, ref, U = ds["u_liquid"].values, ds["u_reference"].values, a["U_target"]
        out["rms_error"] = profile_errors(u, ref, U)["rms_error"]
        bands = band_rms(u, ref, U, "u", a["R"], WALL_LAYER_R * a["R"])
        out["rms_core"], out["rms_wall_layer"] = bands["rms_u_core"], bands["rms_u_wall_layer"]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="default")
    ap.add_argument("--level", default="L0")
    ap.add_argument("--cases", nargs="+", default=["newt_re20", "newt_re100", "pl_n12", "hb_n12", "bingham_ty3"])
    ap.add_argument("--coefh", type=float, nargs="+", default=[0.8, 1.0])
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "studies" / "sph_coefh")
    ap.add_argument("--table", type=Path, default=ROOT / "results" / "tables" / "sph_coefh.csv")
    ap.add_argument("--only-table", action="store_true", help="read the runs that exist, run none")
    args = ap.parse_args(argv)
    check_name(args.preset, "preset"), check_name(args.level, "level")
    base = validate_config(builtin_config())
    base["preset"] = args.preset
    rows = []
    for case in args.cases:
        check_name(case, "case")
        regime = regime_of(base["cases"][case]["family"])
        for coefh in args.coefh:
            config = copy.deepcopy(base)
            config["presets"][args.preset]["sph"][regime]["coefh"] = coefh
            config = validate_config(config)  # coefh out of its schema range is refused here, before any run
            target = args.out / args.preset / case / args.level / f"coefh{coefh:g}" / "result.nc"
            if not target.exists():
                if args.only_table:
                    continue
                run_case(config, "sph", case, args.level, target, target.with_suffix(".log"))
            rows.append(row(read_result(target), case, args.level, coefh))
            print({k: rows[-1].get(k) for k in ("case", "coefh", "status", "wall_s", "n_steps", "rms_error",
                                                 "rms_core", "rms_wall_layer")}, flush=True)
            write_csv_atomic(rows, args.table, COLUMNS)
    print(f"wrote {args.table}")


if __name__ == "__main__":
    main()
