#!/usr/bin/env python3
"""The SPH-DEM averaging length study (issue 16): one particle-laden case at one level with the
coupling kernel's hc = 1, 1.5 and 2 d_p, and what each does to c/C_s in the outer sections and to
the liquid profile.

`sph_dem_hc.py --preset default --case cs30_cmc --level L0 --hc 1.0 1.5 2.0` runs each hc through
pipebench.pipeline.run_case with the regime's `coupling_hc_dp` replaced, into
results/studies/sph_dem_hc/{preset}/{case}/{level}/hc{hc}/result.nc (a run already there is
read, not rerun), and writes results/tables/sph_dem_hc.csv: per hc the status, reason, wall
time, the area-weighted c/C_s, its outermost section below and above the axis, the lower and
upper half means, and the RMS over sections of the liquid and particle velocities against the
`--against` run (a CFD-DEM result.nc of the same case), over U. `--wall-correction renormalise`
(or `mirror`) runs the coupling with the wall-corrected porosity kernel into hc{hc}_renormalise.
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.methods import check_binning, profile_rms  # noqa: E402
from pipebench.config import builtin_config, regime_of, validate_config  # noqa: E402
from pipebench.pipeline import run_case  # noqa: E402
from pipebench.result import read_result  # noqa: E402
from pipebench.runner import check_name  # noqa: E402
from pipebench.tables import write_csv_atomic  # noqa: E402

COLUMNS = ["case", "level", "hc_dp", "wall_correction", "status", "reason", "wall_s", "n_steps", "c_over_cs_area_mean",
           "c_over_cs_bottom", "c_over_cs_top", "c_over_cs_lower_mean", "c_over_cs_upper_mean",
           "u_liquid_rms_vs", "u_particle_rms_vs", "against"]


def rms_against(ds, ref, name, U):
    """RMS over the sections both hold of (ds - ref)[name] / U (analysis.methods' measure, on
    the binning both share); NaN without a reference or the profile."""
    if ref is None or name not in ds or name not in ref:
        return float("nan")
    check_binning(ds, ref, "run", "reference")
    return profile_rms(ds[name].values, ref[name].values, U, name)[f"rms_{name}"]


def row(ds, case, level, hc, wall, ref, against):
    a = ds.attrs
    U = float(a.get("U_target", np.nan))
    out = {"case": case, "level": level, "hc_dp": hc, "wall_correction": wall, "status": a["status"], "reason": a.get("reason", ""),
           "wall_s": a.get("wall_s"), "n_steps": a.get("n_steps")}
    for key in COLUMNS[8:13]:
        out[key] = a.get(key, float("nan"))
    out["u_liquid_rms_vs"] = rms_against(ds, ref, "u_liquid", U)
    out["u_particle_rms_vs"] = rms_against(ds, ref, "u_particle", U)
    out["against"] = against
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="default")
    ap.add_argument("--case", default="cs30_cmc")
    ap.add_argument("--level", default="L0")
    ap.add_argument("--hc", type=float, nargs="+", default=[1.0, 1.5, 2.0])
    ap.add_argument("--wall-correction", default="none", choices=["none", "renormalise", "mirror"],
                    help="the coupling's porosity kernel at the wall (the runs go into hc{hc}_{this})")
    ap.add_argument("--against", type=Path, help="a CFD-DEM result.nc of the same case")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "studies" / "sph_dem_hc")
    ap.add_argument("--table", type=Path, default=ROOT / "results" / "tables" / "sph_dem_hc.csv")
    ap.add_argument("--only-table", action="store_true", help="read the runs that exist, run none")
    args = ap.parse_args(argv)
    check_name(args.preset, "preset"), check_name(args.case, "case"), check_name(args.level, "level")
    base = validate_config(builtin_config())
    base["preset"] = args.preset
    regime = regime_of(base["cases"][args.case]["family"])
    ref = read_result(args.against) if args.against else None
    rows = []
    for hc in args.hc:
        config = copy.deepcopy(base)
        config["presets"][args.preset]["sph_dem"][regime]["coupling_hc_dp"] = hc
        config["presets"][args.preset]["sph_dem"][regime]["wall_correction"] = args.wall_correction
        config = validate_config(config)  # hc out of its schema range is refused here, before any run
        tag = f"hc{hc:g}" if args.wall_correction == "none" else f"hc{hc:g}_{args.wall_correction}"
        target = args.out / args.preset / args.case / args.level / tag / "result.nc"
        if not target.exists():
            if args.only_table:
                continue
            run_case(config, "sph_dem", args.case, args.level, target, target.with_suffix(".log"))
        rows.append(row(read_result(target), args.case, args.level, hc, args.wall_correction, ref,
                        str(args.against or "")))
        print({k: rows[-1][k] for k in ("hc_dp", "status", "wall_s", "c_over_cs_bottom", "c_over_cs_top",
                                         "u_liquid_rms_vs")}, flush=True)
    write_csv_atomic(rows, args.table, COLUMNS)
    print(f"wrote {args.table}")


if __name__ == "__main__":
    main()
