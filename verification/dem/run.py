"""One DEM code's impact sweep, run through its adapter into its tables, and the paths and
settings the workflow's dem rules take from the config."""

from __future__ import annotations

import math
from pathlib import Path

from pipebench.tables import write_csv_atomic

from .contact import (CODES, COLUMNS, OBLIQUE_COLUMNS, failed_rows, oblique_cases, oblique_row,
                      sweep_cases)


def _adapter(code):
    if code == "yade":
        from solver_adapters.yade import contact as mod
    elif code == "lammps":
        from solver_adapters.lammps import granular as mod
    elif code == "openfoam":
        from solver_adapters.openfoam import dem_contact as mod
    else:
        raise ValueError(f"unknown DEM code {code!r}: one of {CODES}")
    return mod


def run_code(code, sweep, work_dir, out_csv, oblique_csv=None, budget_s=600, log_path=None):
    """Run every impact of the sweep in one code and write its rows (a crash of the adapter
    becomes failed rows, never an exception); oblique impacts go to oblique_csv."""
    cases = sweep_cases(sweep)
    mod = _adapter(code)
    try:
        rows = mod.run_impacts(cases, work_dir, budget_s)
        rows = rows[0] if isinstance(rows, tuple) else rows  # YADE also returns its record
    except (OSError, RuntimeError, ValueError) as err:
        rows = failed_rows(code, cases, f"{type(err).__name__}: {err}")
    write_csv_atomic(rows, out_csv, columns=COLUMNS)
    if oblique_csv:
        obl = oblique_cases(sweep)
        try:
            orows = mod.run_oblique(obl, work_dir, budget_s)
        except (OSError, RuntimeError, ValueError) as err:
            orows = [oblique_row(code, c, math.nan, math.nan, math.nan,
                                 f"failed: {type(err).__name__}: {err}") for c in obl]
        write_csv_atomic(orows, oblique_csv, columns=OBLIQUE_COLUMNS)
    else:
        orows = []
    if log_path:
        write_summary(log_path, code, rows, orows)
    return rows


def dem_settings(config):
    """The `dem:` settings of the config's preset (default when the preset has none)."""
    return config["dem"].get(config["preset"], config["dem"]["default"])


def code_tables(config, kind):
    """Per-code tables the dem_contact target combines; kind 'contact' or 'oblique'."""
    return [f"results/dem/{kind}/{code}.csv" for code in dem_settings(config)["contact"]["codes"]]


def packing_paths(config):
    p = dem_settings(config)["packings"]
    return [f"results/packings/{config['preset']}/cs{round(100 * cs):02d}_seed{seed}.nc"
            for cs in p["C_s"] for seed in p["seeds"]]


def write_summary(log_path, code, rows, oblique_rows):
    """One line per table for the rule's log: how many rows, how many not ok."""
    lines = []
    for name, rs in (("contact", rows), ("oblique", oblique_rows)):
        bad = [r for r in rs if r["status"] != "ok"]
        lines.append(f"{code} {name}: {len(rs)} rows, {len(bad)} not ok")
        lines += [f"  {r['status']}" for r in bad[:20]]
    Path(log_path).parent.mkdir(parents=True, exist_ok=True)
    Path(log_path).write_text("\n".join(lines) + "\n")
