"""Rows of a figure table: one per (case, solver, level), errors against the binned reference."""

from __future__ import annotations

import csv
import math
import os
import tempfile
from pathlib import Path

from pipebench.result import read_result
from pipebench.scene import build_scene
from references.profiles import reference_profile

from .binning import bin_profile
from .errors import profile_errors

COLUMNS = ["figure", "family", "case", "solver", "level", "resolution", "n_elements", "wall_s",
           "cores", "status", "rms_error", "wall_error", "max_error", "reason"]


def binned_reference(config, case, solver, level):
    scene = build_scene(config, case, solver, level)
    name, profile = reference_profile(scene)
    mean, _ = bin_profile(profile, scene.geometry.R)
    return scene, name, profile, mean


def result_row(figure, config, path):
    """Table row of one result.nc; errors are NaN unless the run is ok."""
    ds = read_result(path)
    a = ds.attrs
    row = {"figure": figure, "family": a["family"], "case": a["case"], "solver": a["solver"],
           "level": a["level"], "resolution": a.get("resolution", ""),
           "n_elements": a["n_elements"], "wall_s": a["wall_s"], "cores": a["cores"],
           "status": a["status"], "reason": a["reason"]}
    errors = {"rms_error": math.nan, "wall_error": math.nan, "max_error": math.nan}
    if a["status"] == "ok":
        _, _, _, ref = binned_reference(config, a["case"], a["solver"], a["level"])
        errors = profile_errors(ds["u_liquid"].values, ref, a["U_target"])
    row.update({k: errors[k] for k in ("rms_error", "wall_error", "max_error")})
    return row, ds


def pending_row(figure, config, case, solver, why):
    return {"figure": figure, "family": config["cases"][case]["family"], "case": case,
            "solver": solver, "level": "", "resolution": "", "n_elements": "", "wall_s": "",
            "cores": "", "status": "not_available", "rms_error": "", "wall_error": "",
            "max_error": "", "reason": f"solver {solver!r} not implemented yet: {why}"}


def write_csv_atomic(rows, path, columns=COLUMNS):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".part")
    with os.fdopen(fd, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=columns, extrasaction="ignore")
        writer.writeheader()
        for row in rows:
            writer.writerow({k: _fmt(row.get(k, "")) for k in columns})
    os.chmod(tmp, 0o644)
    os.replace(tmp, path)


def _fmt(value):
    if isinstance(value, float):
        return "" if math.isnan(value) else f"{value:.6g}"
    return value
