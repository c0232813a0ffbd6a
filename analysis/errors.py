"""Profile error metrics (SPEC section 6), all relative to the bulk velocity U."""

from __future__ import annotations

import numpy as np


def profile_errors(u_sim, u_ref, U):
    """RMS, near-wall and maximum of (u_sim - u_ref)/U over the sections.

    Near-wall is the RMS over the outer ring pair (first and last section). Sections where
    either profile is NaN (no samples) are left out; `n_sections` says how many were used.
    """
    d = (np.asarray(u_sim, dtype=float) - np.asarray(u_ref, dtype=float)) / U
    ok = np.isfinite(d)
    if not ok.any():
        return {"rms_error": np.nan, "wall_error": np.nan, "max_error": np.nan, "n_sections": 0}
    wall = d[[0, -1]]
    wall = wall[np.isfinite(wall)]
    return {
        "rms_error": float(np.sqrt(np.mean(d[ok] ** 2))),
        "wall_error": float(np.sqrt(np.mean(wall**2))) if wall.size else np.nan,
        "max_error": float(np.max(np.abs(d[ok]))),
        "n_sections": int(ok.sum()),
    }
