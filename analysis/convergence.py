"""Observed order of convergence and the Grid Convergence Index (SPEC section 6).

Two flavours:
- `gci_three_level`: Celik et al. 2008 (J. Fluids Eng. 130, 078001), steps 1-5, on a scalar
  from the three finest levels, with non-uniform refinement ratios (fixed-point iteration for p
  with the q(p) term) and F_s = 1.25. No reference solution is needed.
- `error_order`: the order of the error against a known reference, the slope of log(err) vs
  log(h) (two levels: the pair; more: a least-squares fit).

Neither raises on bad data: oscillatory, divergent or indeterminate ladders come back with a
`flag` and NaN where a number would be meaningless, so a convergence table always gets its row.
`convergence_rows` turns result Datasets into rows of results/tables/convergence_<solver>.csv.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy.optimize import brentq

FS = 1.25  # Celik's safety factor for three or more grids
P_MAX = 50.0  # upper end of the root bracket for p; beyond it the ladder says nothing useful
FLAGS = ("monotonic", "oscillatory", "divergent", "grid_independent", "indeterminate", "no_order",
         "insufficient")


@dataclass(frozen=True)
class GCIResult:
    """Celik's step 3-5 numbers; e_a21, e_ext21 and gci_fine21 are fractions (not %)."""

    p: float
    phi_ext21: float
    e_a21: float
    e_ext21: float
    gci_fine21: float
    r21: float
    r32: float
    flag: str
    reason: str = ""

    def as_dict(self):
        return asdict(self)


def representative_h(n_cells, volume=1.0, dim=3):
    """Celik step 1: h = (volume / N)^(1/dim), the mean cell size."""
    return (volume / float(n_cells)) ** (1.0 / dim)


def _apparent_order(e21, e32, r21, r32):
    """Celik eq. (3)-(5): p = |ln|e32/e21| + q(p)| / ln r21, q(p) = ln((r21^p - s)/(r32^p - s)).

    Fixed-point iteration first, as Celik does. The modulus can hide a spurious root (a ladder
    whose changes do not shrink fast enough for any p > 0), so the root must also satisfy the
    equation without it; otherwise brentq looks for a true root on a bracket. NaN if none.
    """
    s = math.copysign(1.0, e32 / e21)
    ln_ratio = math.log(abs(e32 / e21))

    def signed(p):  # p ln r21 - (ln|e32/e21| + q(p)); zero at a true root
        return p * math.log(r21) - ln_ratio - math.log((r21**p - s) / (r32**p - s))

    p = abs(ln_ratio) / math.log(r21)  # q = 0 start: exact when r21 == r32
    try:
        for _ in range(500):
            p_new = abs(ln_ratio + math.log((r21**p - s) / (r32**p - s))) / math.log(r21)
            if abs(p_new - p) < 1e-13 * max(1.0, p):
                break
            p = p_new
        if p_new > 0 and abs(signed(p_new)) < 1e-9 * max(1.0, p_new):
            return p_new
    except (ValueError, ZeroDivisionError, OverflowError):
        pass  # r^p - s hit zero or overflowed; the bracketed root below copes
    return _bracketed_root(signed)


def _bracketed_root(f):
    grid = np.geomspace(1e-4, P_MAX, 400)
    prev_p, prev_f = None, None
    for p in grid:
        try:
            fp = f(p)
        except (ValueError, ZeroDivisionError, OverflowError):
            prev_p = None
            continue
        if fp == 0:
            return float(p)
        if prev_p is not None and prev_f * fp < 0:
            return float(brentq(f, prev_p, p, xtol=1e-15, rtol=1e-14))
        prev_p, prev_f = p, fp
    return math.nan


def gci_three_level(phi, h):
    """Celik's procedure on three values phi of one scalar at cell sizes h (any order).

    phi, h: three numbers each; the finest (smallest h) is grid 1. Returns a GCIResult with flag
    monotonic (0 < e21/e32 < 1), oscillatory (e32/e21 < 0: p and GCI still computed, as Celik
    does, but to be read with care), divergent (changes grow with refinement: no p, no GCI),
    grid_independent (all three equal), indeterminate (only one pair equal) or no_order (no
    root for p).
    """
    phi, h = np.asarray(phi, dtype=float), np.asarray(h, dtype=float)
    if phi.shape != (3,) or h.shape != (3,) or not np.all(np.isfinite(phi)) or np.any(h <= 0):
        return _empty("insufficient", "need three finite values at positive cell sizes")
    order = np.argsort(h)
    # plain floats: an overflowing r**p then raises instead of warning
    (phi1, phi2, phi3), (h1, h2, h3) = map(float, phi[order]), map(float, h[order])
    if not (h1 < h2 < h3):
        return _empty("insufficient", "cell sizes must be distinct")
    r21, r32 = h2 / h1, h3 / h2
    e21, e32 = phi2 - phi1, phi3 - phi2
    e_a21 = _rel(phi1 - phi2, phi1)
    tiny = 1e-14 * max(abs(phi1), abs(phi2), abs(phi3), 1e-300)
    if abs(e21) <= tiny and abs(e32) <= tiny:
        return GCIResult(math.nan, phi1, 0.0, 0.0, 0.0, r21, r32, "grid_independent",
                         "the three levels agree to round-off")
    if abs(e21) <= tiny or abs(e32) <= tiny:
        return GCIResult(math.nan, math.nan, e_a21, math.nan, math.nan, r21, r32, "indeterminate",
                         f"one pair is identical (e21 = {e21:.3g}, e32 = {e32:.3g}): p undefined")
    p = _apparent_order(e21, e32, r21, r32)
    if not math.isfinite(p) and e32 / e21 > 0:
        # for uniform r this is |e21| >= |e32|: the changes do not shrink with refinement
        return GCIResult(math.nan, math.nan, e_a21, math.nan, math.nan, r21, r32, "divergent",
                         f"no p > 0 fits e21 = {e21:.3g}, e32 = {e32:.3g} at r21 = {r21:.3g}, "
                         f"r32 = {r32:.3g}: changes do not shrink with refinement")
    if not math.isfinite(p):
        return GCIResult(math.nan, math.nan, e_a21, math.nan, math.nan, r21, r32, "no_order",
                         "oscillatory with an amplitude that does not shrink fast enough "
                         "under refinement: no p > 0")
    rp = r21**p
    phi_ext = (rp * phi1 - phi2) / (rp - 1.0)  # Celik eq. (6)
    flag = "oscillatory" if e32 / e21 < 0 else "monotonic"
    reason = "e32/e21 < 0: oscillatory convergence" if flag == "oscillatory" else ""
    return GCIResult(p, phi_ext, e_a21, _rel(phi_ext - phi1, phi_ext), FS * e_a21 / (rp - 1.0),
                     r21, r32, flag, reason)


def _rel(diff, ref):
    return abs(diff / ref) if ref != 0 else math.nan


def _empty(flag, reason):
    nan = math.nan
    return GCIResult(nan, nan, nan, nan, nan, nan, nan, flag, reason)


@dataclass(frozen=True)
class ErrorOrder:
    """Order of the error against a reference: p_fit over all levels, p_fine over the finest pair."""

    p_fit: float
    p_fine: float
    n_levels: int
    flag: str  # converging | not_converging | insufficient
    reason: str = ""


def error_order(h, err):
    """Observed order from errors err (against a reference) at cell sizes h.

    Levels with a non-finite or zero error are dropped (log undefined); two levels give the pair
    slope, more give the least-squares slope of log|err| against log h.
    """
    h, err = np.asarray(h, dtype=float), np.abs(np.asarray(err, dtype=float))
    ok = np.isfinite(h) & np.isfinite(err) & (h > 0) & (err > 0)
    h, err = h[ok], err[ok]
    if np.unique(h).size < 2:
        return ErrorOrder(math.nan, math.nan, int(h.size), "insufficient",
                          "need errors at two or more distinct cell sizes")
    order = np.argsort(h)
    lh, le = np.log(h[order]), np.log(err[order])
    p_fine = float((le[1] - le[0]) / (lh[1] - lh[0]))
    p_fit = float(np.polyfit(lh, le, 1)[0]) if h.size > 2 else p_fine
    if p_fit <= 0:
        return ErrorOrder(p_fit, p_fine, int(h.size), "not_converging",
                          "error does not fall with refinement")
    return ErrorOrder(p_fit, p_fine, int(h.size), "converging")


def cell_size(ds):
    """Relative cell size of a run: 1/resolution (radial cells, or D/d_p for SPH), the quantity
    every ladder refines; 1/n_elements^(1/3) where a run has no resolution."""
    res = ds.attrs.get("resolution", "")
    try:
        if float(res) > 0:
            return 1.0 / float(res)
    except (TypeError, ValueError):
        pass
    n = float(ds.attrs.get("n_elements", 0) or 0)
    return representative_h(n) if n > 0 else math.nan


def scalar_of(ds, name):
    """A run's GCI scalar: an attribute (wall_shear_stress, U_measured, ...) or `u_centre`, the
    mean axial liquid velocity of the innermost ring pair (sections 19 and 20), in m/s."""
    if name == "u_centre":
        u = ds["u_liquid"].values
        return float(np.mean(u[[len(u) // 2 - 1, len(u) // 2]]))
    value = ds.attrs.get(name, math.nan)
    try:
        return float(value)
    except (TypeError, ValueError):
        return math.nan


CONVERGENCE_COLUMNS = [
    "solver", "scheme", "family", "case", "n_levels", "levels", "resolutions", "finest_level",
    "finest_rms_error", "finest_wall_s", "order_of_error", "order_of_error_fine", "order_flag",
    "gci_scalar", "gci_levels", "scalar_fine", "scalar_ext", "p", "e_a21", "e_ext21",
    "gci_fine21", "gci_flag", "stale", "reason",
]


def convergence_rows(datasets, errors=None, scalar="u_centre"):
    """One row per (solver, scheme, case) from result Datasets; only status 'ok' runs are used.

    errors: the RMS profile error (analysis.errors.profile_errors, as in the figure tables) of
    each dataset, same order; None reads an `rms_error` attribute where a run carries one.
    The order of the error uses every ok level; the GCI uses the three finest (SPEC section 6).
    """
    errors = [ds.attrs.get("rms_error", math.nan) for ds in datasets] if errors is None else errors
    if len(errors) != len(datasets):
        raise ValueError(f"{len(errors)} errors for {len(datasets)} datasets")
    groups = {}
    for ds, err in zip(datasets, errors):
        key = (ds.attrs["solver"], ds.attrs.get("scheme", ""), ds.attrs["case"])
        groups.setdefault(key, []).append((ds, float(err) if err not in ("", None) else math.nan))
    return [_case_row(runs, scalar) for _, runs in sorted(groups.items())]


def _case_row(runs, scalar):
    a0 = runs[0][0].attrs
    row = {"solver": a0["solver"], "scheme": a0.get("scheme", ""), "family": a0["family"], "case": a0["case"],
           "gci_scalar": scalar}
    ok = sorted(((cell_size(ds), ds, err) for ds, err in runs if ds.attrs["status"] == "ok"),
                key=lambda t: -t[0])  # coarse to fine, like the ladders L0, L1, ...
    skipped = [f"{ds.attrs['level']}: {ds.attrs['status']}" for ds, _ in runs
               if ds.attrs["status"] != "ok"]
    row["stale"] = "; ".join(f"{ds.attrs['level']}: {ds.attrs['stale']}" for ds, _ in runs
                             if ds.attrs.get("stale"))
    row.update(n_levels=len(ok), levels=";".join(str(d.attrs["level"]) for _, d, _ in ok),
               resolutions=";".join(str(d.attrs.get("resolution", "")) for _, d, _ in ok))
    if ok:
        _, fine, fine_err = ok[-1]
        row.update(finest_level=fine.attrs["level"], finest_rms_error=fine_err,
                   finest_wall_s=float(fine.attrs["wall_s"]))
    eo = error_order([h for h, _, _ in ok], [e for _, _, e in ok])
    row.update(order_of_error=eo.p_fit, order_of_error_fine=eo.p_fine, order_flag=eo.flag)
    last3 = ok[-3:]
    g = gci_three_level([scalar_of(d, scalar) for _, d, _ in last3], [h for h, _, _ in last3])
    row.update(gci_levels=";".join(str(d.attrs["level"]) for _, d, _ in last3),
               scalar_fine=scalar_of(ok[-1][1], scalar) if ok else math.nan,
               scalar_ext=g.phi_ext21, p=g.p, e_a21=g.e_a21, e_ext21=g.e_ext21,
               gci_fine21=g.gci_fine21, gci_flag=g.flag)
    notes = [n for n in (eo.reason, g.reason) if n] + (["not ok: " + ", ".join(skipped)]
                                                       if skipped else [])
    row["reason"] = "; ".join(notes)
    return row


def write_convergence_table(rows, path):
    """One convergence CSV, written atomically like the figure tables."""
    from .summary import write_csv_atomic  # summary pulls in the scene model; import when needed

    write_csv_atomic(rows, path, columns=CONVERGENCE_COLUMNS)


def write_convergence_tables(datasets, errors, folder, scalar="u_centre"):
    """results/tables/convergence_<solver>.csv for every solver among datasets; returns paths.

    datasets, errors: as figure_table gives them (its rows[i]["rms_error"] for datasets[i]).
    """
    rows = convergence_rows(datasets, errors, scalar)
    paths = []
    for solver in sorted({r["solver"] for r in rows}):
        path = Path(folder) / f"convergence_{solver}.csv"
        write_convergence_table([r for r in rows if r["solver"] == solver], path)
        paths.append(path)
    return paths
