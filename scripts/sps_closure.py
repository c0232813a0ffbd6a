#!/usr/bin/env python3
"""The SPS closure study (issue 15): one turbulent SPH case at one level with the regime's SPS
length (`sps_length`: smagorinsky, the paper's LES length C_s dp, or nikuradse, the pipe mixing
length of a RANS closure), wall damping (`sps_damping`: none or van_driest), wall function
(`wall_function`: none, spalding or spalding_layer, the first layer only) and form (`sps_form`:
stress or viscosity), against the DNS profile and Colebrook.

`sps_closure.py --preset default --case turb_re4500 --level L0 --settings smagorinsky:van_driest
nikuradse:van_driest` runs each LENGTH:DAMPING through pipebench.pipeline.run_case into
results/studies/sps_closure/{preset}/{case}/{level}/{LENGTH}_{DAMPING}/result.nc (a run already
there is read, not rerun) and writes results/tables/sps_closure.csv: per setting the status, wall
time, the RMS of the binned profile against the DNS profile over U (rms_error_measured) and its
parts in the core (r < 0.7 R) and the wall layer (r > 0.9 R), the friction factor 8 tau_w / rho U^2
from the drive's wall stress and its error against Colebrook (analysis.summary.result_row).
"""

from __future__ import annotations

import argparse
import copy
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from analysis.summary import binned_measured, result_row  # noqa: E402
from pipebench.binning import r_signed  # noqa: E402
from pipebench.config import builtin_config, regime_of, validate_config  # noqa: E402
from pipebench.pipeline import run_case  # noqa: E402
from pipebench.result import read_result  # noqa: E402
from pipebench.runner import check_name  # noqa: E402
from pipebench.tables import write_csv_atomic  # noqa: E402

COLUMNS = ["case", "level", "sps_length", "sps_damping", "wall_function", "sps_form", "axial_spacings", "status", "reason", "wall_s", "n_steps", "rms_error",
           "rms_error_measured", "rms_measured_core", "rms_measured_wall_layer", "friction_factor",
           "friction_factor_colebrook", "friction_error"]
CORE, WALL = 0.7, 0.9  # r/R bounds of the core and the wall layer


def bands(path):
    """RMS over U of the binned profile against the DNS profile in the core and the wall layer."""
    ds = read_result(path)
    measured = binned_measured(ds.attrs)
    if measured is None or "u_liquid" not in ds:
        return {}
    d = (ds["u_liquid"].values - measured[1]) / ds.attrs["U_target"]
    r = np.abs(r_signed(ds.attrs["R"]))
    use = np.isfinite(d)
    return {"rms_measured_core": float(np.sqrt(np.mean(d[use & (r < CORE)] ** 2))),
            "rms_measured_wall_layer": float(np.sqrt(np.mean(d[use & (r > WALL)] ** 2)))}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--preset", default="default")
    ap.add_argument("--case", default="turb_re4500")
    ap.add_argument("--level", default="L0")
    ap.add_argument("--settings", nargs="+", default=["smagorinsky:van_driest", "nikuradse:van_driest"],
                    help="LENGTH:DAMPING[:WALL_FUNCTION[:FORM]] settings (FORM: stress or viscosity, regime setting sps_form)")
    ap.add_argument("--axial-spacings", type=int, default=None,
                    help="the periodic section's length in particle spacings (regime setting axial_spacings; "
                         "the preset's, default 12, when left out)")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "studies" / "sps_closure")
    ap.add_argument("--table", type=Path, default=ROOT / "results" / "tables" / "sps_closure.csv")
    args = ap.parse_args(argv)
    check_name(args.preset, "preset"), check_name(args.case, "case"), check_name(args.level, "level")
    base = validate_config(builtin_config())
    base["preset"] = args.preset
    regime = regime_of(base["cases"][args.case]["family"])
    rows = []
    for setting in args.settings:
        parts = setting.split(":")
        if not 2 <= len(parts) <= 4:
            ap.error(f"--settings {setting!r}: use LENGTH:DAMPING[:WALL_FUNCTION[:FORM]]")
        length, damping, wall, form = parts + ["none", "stress"][len(parts) - 2:]
        config = copy.deepcopy(base)
        config["presets"][args.preset]["sph"][regime].update(sps_length=length, sps_damping=damping,
                                                             wall_function=wall, sps_form=form)
        if args.axial_spacings is not None:
            config["presets"][args.preset]["sph"][regime]["axial_spacings"] = args.axial_spacings
        config = validate_config(config)  # a setting outside the schema's enums is refused before any run
        for value, field in ((length, "sps_length"), (damping, "sps_damping"), (wall, "wall_function"), (form, "sps_form")):
            check_name(value, field)
        label = f"{length}_{damping}" + ("" if wall == "none" else f"_{wall}") + ("" if form == "stress" else f"_{form}")
        label += "" if args.axial_spacings is None else f"_ax{args.axial_spacings}"
        target = args.out / args.preset / args.case / args.level / label / "result.nc"
        if not target.exists():
            run_case(config, "sph", args.case, args.level, target, target.with_suffix(".log"))
        row, _ = result_row("fig10", config, target)
        row = row | bands(target)
        axial = config["presets"][args.preset]["sph"][regime].get("axial_spacings", 12)
        rows.append({"sps_length": length, "sps_damping": damping, "wall_function": wall, "sps_form": form, "axial_spacings": axial} |
                    {k: row.get(k, "") for k in COLUMNS if k not in ("sps_length", "sps_damping", "wall_function", "sps_form", "axial_spacings")})
        print({k: rows[-1][k] for k in ("sps_length", "sps_damping", "wall_function", "sps_form", "axial_spacings", "status", "wall_s", "rms_error_measured",
                                        "rms_measured_core", "rms_measured_wall_layer", "friction_error")},
              flush=True)
    write_csv_atomic(rows, args.table, COLUMNS)
    print(f"wrote {args.table}")


if __name__ == "__main__":
    main()
