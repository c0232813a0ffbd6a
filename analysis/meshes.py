"""Wedge against O-grid: the same case on both OpenFOAM meshes, level by level."""

from __future__ import annotations

import math

import numpy as np

from .summary import result_row


def mesh_agreement_rows(config, pair_levels, run_path):
    """One row per (pair, level) of {(wedge case, O-grid case): [levels]}: each mesh's error
    against the reference, their difference (RMS over the 40 sections, relative to U) and, when
    turbulent, their friction factors."""
    rows = []
    for (wedge, ogrid), levels in pair_levels.items():
        for level in levels:
            (rw, dw), (ro, do) = (result_row("mesh", config, run_path("openfoam", c, level))
                                  for c in (wedge, ogrid))
            both_ok = rw["status"] == ro["status"] == "ok"
            diff = (dw["u_liquid"].values - do["u_liquid"].values) / dw.attrs["U_target"]
            rows.append({
                "wedge_case": wedge, "ogrid_case": ogrid, "level": level,
                "resolution": rw["resolution"], "wedge_cells": rw["n_elements"],
                "ogrid_cells": ro["n_elements"], "wedge_status": rw["status"],
                "ogrid_status": ro["status"], "wedge_rms_error": rw["rms_error"],
                "ogrid_rms_error": ro["rms_error"],
                "rms_difference": float(np.sqrt(np.mean(diff**2))) if both_ok else math.nan,
                "wedge_friction_factor": dw.attrs.get("friction_factor", math.nan),
                "ogrid_friction_factor": do.attrs.get("friction_factor", math.nan),
                "wedge_wall_s": rw["wall_s"], "ogrid_wall_s": ro["wall_s"],
                "stale": "; ".join(f"{r['case']}: {r['stale']}" for r in (rw, ro) if r["stale"]),
            })
    return rows
