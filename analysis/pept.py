"""PEPT (or any tracer) trajectories -> the normalized result Dataset (paper section 2.3, SPEC 5).

A chain of small steps, each data in and data out, so the same sections and the same binning
serve experiment and simulation:

    read_trajectories -> validate_trajectories -> select_region -> split_segments
    -> regression_velocities -> section_velocity / section_concentration -> trajectories_to_result

Input: one row per tracer location, columns tracer_id, t (s), x, y, z (m) and optionally phase
(liquid | particle). x is axial (flow direction), y points up (gravity along -y), z is horizontal,
and y = z = 0 is the pipe axis. Velocities come from a linear regression of position on time over
a sliding window per tracer (Bakalis et al. 2003, as in the paper); c/C_s is the residence time
per equal-volume cell over the ergodic time t_E (Guida et al. 2010).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import xarray as xr

from pipebench.result import git_commit, make_result, write_atomic

from pipebench.binning import N_SECTIONS, bin_lagrangian, concentration_profile, section_index

REQUIRED_COLUMNS = ("tracer_id", "t", "x", "y", "z")
PHASES = ("liquid", "particle")
VERSION = "pipebench-pept 1"
MIN_POINTS = 5  # fewest locations a regression window may hold


class TrajectoryError(ValueError):
    """Bad trajectory input; the message names the field and what is allowed."""


def read_trajectories(path):
    """A DataFrame from CSV (.csv, .txt) or netCDF (.nc); each column one variable over samples.

    HDF5 (.h5, .hdf5) is read through netCDF4, which opens netCDF-4-compatible HDF5 files only;
    arbitrary HDF5 would need h5py, which this environment does not have.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix in (".csv", ".txt"):
        return pd.read_csv(path)
    if suffix in (".nc", ".h5", ".hdf5"):
        try:
            with xr.open_dataset(path, engine="netcdf4") as ds:
                return ds.to_dataframe().reset_index()  # index columns are harmless extras
        except OSError as err:
            raise TrajectoryError(f"{path}: cannot be read as netCDF ({err}); plain HDF5 needs "
                                  "h5py, which is not installed: write CSV or netCDF") from err
    raise TrajectoryError(f"{path}: unknown format {suffix!r}; allowed: .csv, .txt, .nc "
                          "(.h5/.hdf5 only if netCDF-4 compatible)")


def validate_trajectories(df, R, wall_tolerance=0.0, default_phase="liquid"):
    """Checked copy sorted by (tracer_id, t), with a `phase` column; raises TrajectoryError.

    wall_tolerance: fraction of R by which a location may lie beyond the wall (PEPT location
    noise); such samples are kept but fall outside every section. Further out is an error, since
    it means wrong units, a wrong axis or a wrong R.
    """
    if not R > 0:
        raise TrajectoryError(f"R = {R!r} is out of range: must be > 0 (m)")
    missing = [c for c in REQUIRED_COLUMNS if c not in df.columns]
    if missing:
        raise TrajectoryError(f"missing column(s) {missing}; required: {list(REQUIRED_COLUMNS)}"
                              " (+ optional 'phase')")
    out = df.copy()
    n = len(out)
    if n == 0:
        raise TrajectoryError("no samples: the trajectory table is empty")
    for col in ("t", "x", "y", "z"):
        values = pd.to_numeric(out[col], errors="coerce").to_numpy(dtype=float)
        bad = ~np.isfinite(values)
        if bad.any():
            raise TrajectoryError(f"column {col!r}: {bad.sum()} of {n} samples are not finite "
                                  "numbers")
        out[col] = values
    if out["tracer_id"].isna().any():
        raise TrajectoryError(f"column 'tracer_id': {out['tracer_id'].isna().sum()} of {n} "
                              "samples have no id")
    _check_radius(out, R, wall_tolerance)
    _check_phase(out, default_phase)
    out = out.sort_values(["tracer_id", "t"], kind="stable").reset_index(drop=True)
    repeated = out.duplicated(["tracer_id", "t"])
    if repeated.any():
        raise TrajectoryError(f"column 't': {repeated.sum()} of {n} samples repeat a time "
                              "already given for the same tracer")
    return out


def _check_radius(df, R, wall_tolerance):
    r = np.hypot(df["y"].to_numpy(), df["z"].to_numpy())
    limit = R * (1.0 + wall_tolerance)
    outside = r > limit
    if outside.any():
        hint = (" (positions must be in metres about the pipe axis)" if r.max() > 10 * R else
                " (location noise? allow it with wall_tolerance)" if r.max() < 1.2 * R else "")
        raise TrajectoryError(
            f"columns 'y', 'z': {outside.sum()} of {len(df)} samples lie outside the pipe "
            f"(r > R = {R:g} m, wall tolerance {wall_tolerance:g} R; largest r = {r.max():.4g} m)"
            f"{hint}")


def _check_phase(df, default_phase):
    if default_phase not in PHASES:
        raise TrajectoryError(f"default_phase = {default_phase!r}: allowed {list(PHASES)}")
    if "phase" not in df.columns:
        df["phase"] = default_phase
        return
    df["phase"] = df["phase"].astype(str).str.strip().str.lower()
    wrong = sorted(set(df["phase"]) - set(PHASES))
    if wrong:
        count = (~df["phase"].isin(PHASES)).sum()
        raise TrajectoryError(f"column 'phase': {count} of {len(df)} samples have values "
                              f"{wrong[:5]}; allowed: {list(PHASES)}")


def select_region(df, length, x0=0.0, periodic=False):
    """Axial region [x0, x0 + length) of the measurement.

    periodic (a simulation's periodic section): every sample is kept and x is unwrapped per
    tracer, so a tracer crossing the periodic boundary keeps a straight x(t) for the regression;
    `x_region` is x wrapped into [0, length). Otherwise (a PEPT field of view) samples outside the
    region are dropped; a tracer that leaves and comes back shows as a time gap.
    """
    if not length > 0:
        raise TrajectoryError(f"length = {length!r} is out of range: must be > 0 (m)")
    out = df.copy()
    if periodic:
        x = out["x"].to_numpy()
        step = np.diff(x, prepend=x[0])
        new_tracer = out["tracer_id"].ne(out["tracer_id"].shift()).to_numpy()
        jumps = np.where(new_tracer, 0.0, np.round(step / length))  # a wrap jumps by ~ +-length
        out["x"] = x - length * np.cumsum(jumps)
        out["x_region"] = np.mod(x - x0, length)
        return out
    inside = (out["x"] >= x0) & (out["x"] < x0 + length)
    if not inside.any():
        raise TrajectoryError(f"column 'x': none of {len(out)} samples lie in the region "
                              f"[{x0:g}, {x0 + length:g}) m")
    out = out[inside].reset_index(drop=True)
    out["x_region"] = out["x"] - x0
    return out


def sampling_interval(df):
    """Median time between consecutive locations of one tracer (s)."""
    same = df["tracer_id"].eq(df["tracer_id"].shift()).to_numpy()
    dt = np.diff(df["t"].to_numpy(), prepend=np.nan)[same]
    if dt.size == 0:
        raise TrajectoryError("column 't': no tracer has two locations; velocities need more")
    return float(np.median(dt))


def split_segments(df, max_gap):
    """Add `segment`: a global id per uninterrupted stretch of one tracer.

    A gap longer than max_gap (s) means the tracer left the field of view or was lost; no
    regression window may straddle it.
    """
    out = df.copy()
    t = out["t"].to_numpy()
    new_tracer = out["tracer_id"].ne(out["tracer_id"].shift()).to_numpy()
    gap = np.diff(t, prepend=-np.inf) > max_gap
    out["segment"] = np.cumsum(new_tracer | gap) - 1
    return out


def residence_times(t, segment):
    """Time each location stands for (s): half the interval to each neighbour in its segment.

    PEPT locations are not equally spaced (the location rate depends on where the tracer sits in
    the detector), so counting samples would bias the occupancy; a lone sample stands for none.
    """
    t = np.asarray(t, dtype=float)
    seg = np.asarray(segment)
    dt = np.diff(t)
    same = seg[1:] == seg[:-1]
    half = np.where(same, 0.5 * dt, 0.0)
    w = np.zeros_like(t)
    w[1:] += half
    w[:-1] += half
    return w


def regression_velocities(df, window, min_points=MIN_POINTS, chunk=200_000):
    """Velocity of every location: least-squares slope of x, y, z on t over a centred window.

    window: full window length (s); the window holds the locations of the same segment within
    +-window/2 (one-sided where the tracer enters or leaves). The location assigned to the
    velocity is the window's mean position, which also averages out location noise. Rows whose
    window holds fewer than min_points locations are dropped. Adds u, v, w (m/s), y_fit, z_fit
    (m), n_window and dt_weight (s, residence_times).
    """
    if not window > 0:
        raise TrajectoryError(f"window = {window!r} is out of range: must be > 0 (s)")
    t = df["t"].to_numpy()
    seg = df["segment"].to_numpy()
    lo, hi = _window_bounds(t, seg, window)
    counts = hi - lo
    cols = {c: df[c].to_numpy() for c in ("x", "y", "z")}
    fit = {k: np.full(len(df), np.nan) for k in ("u", "v", "w", "y_fit", "z_fit")}
    k_max = int(counts.max())
    rows = max(1, chunk // max(k_max, 1))
    for start in range(0, len(df), rows):
        sl = slice(start, min(start + rows, len(df)))
        _fit_chunk(t, cols, lo[sl], hi[sl], k_max, fit, sl)
    out = df.copy()
    for k, v in fit.items():
        out[k] = v
    out["n_window"] = counts
    out["dt_weight"] = residence_times(t, seg)
    return out[counts >= min_points].reset_index(drop=True)


def _window_bounds(t, seg, window):
    """Index range [lo, hi) of each sample's window, never crossing a segment boundary."""
    lo = np.empty(len(t), dtype=np.int64)
    hi = np.empty(len(t), dtype=np.int64)
    starts = np.flatnonzero(np.diff(seg, prepend=seg[0] - 1))
    ends = np.append(starts[1:], len(t))
    for a, b in zip(starts, ends):
        ts = t[a:b]
        lo[a:b] = a + np.searchsorted(ts, ts - 0.5 * window, side="left")
        hi[a:b] = a + np.searchsorted(ts, ts + 0.5 * window, side="right")
    return lo, hi


def _fit_chunk(t, cols, lo, hi, k_max, fit, sl):
    # pad every window to k_max locations and mask; centring each window on its own mean time
    # keeps the slope exact however large t is (no cancellation in sums of t^2)
    idx = lo[:, None] + np.arange(k_max)[None, :]
    mask = idx < hi[:, None]
    idx = np.where(mask, idx, lo[:, None])
    n = mask.sum(axis=1)
    tw = np.where(mask, t[idx], 0.0)
    dtc = np.where(mask, tw - (tw.sum(axis=1) / n)[:, None], 0.0)
    stt = (dtc**2).sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        for name, vel in (("x", "u"), ("y", "v"), ("z", "w")):
            p = np.where(mask, cols[name][idx], 0.0)
            fit[vel][sl] = (dtc * p).sum(axis=1) / stt
            if name != "x":
                fit[f"{name}_fit"][sl] = p.sum(axis=1) / n


def section_velocity(vel, R):
    """Per section: residence-time-weighted mean and std of u, sample count, standard error.

    The standard error treats each (segment, section) pair as one independent sample: the
    overlapping windows of one pass are nearly identical, and a tracer drifting along a section
    boundary flickers in and out, so its repeated visits are not independent either. It is the
    cluster (ratio-estimator) standard error of the weighted mean.
    """
    y, z, u, w = (vel[c].to_numpy() for c in ("y_fit", "z_fit", "u", "dt_weight"))
    mean, std, count = bin_lagrangian(y, z, u, R, weights=w)
    sec = section_index(y, z, R)
    keep = sec >= 0
    key = vel["segment"].to_numpy()[keep] * N_SECTIONS + sec[keep]
    cluster_key, cluster = np.unique(key, return_inverse=True)
    W = np.bincount(cluster, w[keep])
    Wu = np.bincount(cluster, w[keep] * u[keep])
    visit_sec = cluster_key % N_SECTIONS
    dev = Wu - W * mean[visit_sec]  # W_c (m_c - m)
    n_clusters = np.bincount(visit_sec, minlength=N_SECTIONS)
    ss = np.bincount(visit_sec, dev**2, minlength=N_SECTIONS)
    sw = np.bincount(visit_sec, W, minlength=N_SECTIONS)
    with np.errstate(invalid="ignore", divide="ignore"):
        sem = np.sqrt(ss * n_clusters / np.maximum(n_clusters - 1, 1)) / sw
    sem[n_clusters < 2] = np.nan
    return mean, std, count, sem


def section_concentration(vel, R, length, n_axial=10):
    """c/C_s per section from residence-time occupancy on n_axial x 40 equal-volume cells."""
    return concentration_profile(vel["x_region"].to_numpy(), vel["y_fit"].to_numpy(),
                                 vel["z_fit"].to_numpy(), R, length, n_axial,
                                 weights=vel["dt_weight"].to_numpy())


def trajectories_to_result(df, R, length, *, x0=0.0, periodic=False, window=None, max_gap=None,
                           wall_tolerance=0.0, n_axial=10, default_phase="liquid", case="pept",
                           family="", U_target=math.nan, source=""):
    """The whole chain on a DataFrame; returns a result Dataset with solver 'pept'.

    window (s) defaults to 10 median sampling intervals, max_gap (s) to 5; set max_gap above the
    longest ordinary interval, since a split drops that gap's residence time. Liquid tracers give
    u_liquid, particle tracers u_particle and c_over_cs; u_*_sem are the standard errors of the
    section means (section_velocity) and n_* the locations per section.
    """
    checked = validate_trajectories(df, R, wall_tolerance, default_phase)
    region = select_region(checked, length, x0, periodic)
    dt = sampling_interval(region)
    window = 10 * dt if window is None else window
    max_gap = 5 * dt if max_gap is None else max_gap
    vel = regression_velocities(split_segments(region, max_gap), window)
    if vel.empty:
        raise TrajectoryError(f"window = {window:g} s holds fewer than {MIN_POINTS} locations "
                              "everywhere: lengthen it")
    profiles, extra = {}, {}
    for phase in PHASES:
        part = vel[vel["phase"] == phase]
        if part.empty:
            continue
        mean, std, count, sem = section_velocity(part, R)
        profiles[f"u_{phase}"], profiles[f"u_{phase}_std"] = mean, std
        extra[f"u_{phase}_sem"] = (sem, "m/s", f"standard error of the section mean {phase} "
                                   "velocity (visits as independent samples)")
        extra[f"n_{phase}"] = (count, "1", f"{phase} locations with a velocity per section")
        if phase == "particle":
            profiles["c_over_cs"] = section_concentration(part, R, length, n_axial)
    attrs = _result_attrs(vel, R, length, case, family, U_target, profiles, source)
    attrs.update(window_s=window, max_gap_s=max_gap, x0=x0, periodic=int(periodic),
                 wall_tolerance=wall_tolerance, n_axial=n_axial, dt=dt,
                 n_samples_in=len(df), n_segments=int(vel["segment"].nunique()))
    ds = make_result(attrs, **profiles)
    for name, (values, units, long_name) in extra.items():
        ds[name] = ("section", values, {"units": units, "long_name": long_name})
    return ds


def _result_attrs(vel, R, length, case, family, U_target, profiles, source):
    u = profiles.get("u_liquid")
    # equal-area sections: the bulk velocity is the plain mean, defined only if all are mapped
    U_measured = float(np.mean(u)) if u is not None and np.all(np.isfinite(u)) else math.nan
    tracers = {p: int(vel.loc[vel["phase"] == p, "tracer_id"].nunique()) for p in PHASES}
    return {
        "solver": "pept", "solver_version": VERSION, "case": case, "family": family,
        "level": "data", "resolution": "", "status": "ok", "reason": "", "wall_s": math.nan,
        "cores": 1, "n_elements": len(vel), "n_steps": 0,
        "dt_limit": "median sampling interval", "U_target": U_target, "U_measured": U_measured,
        "git_commit": git_commit(), "config_hash": source_hash(source),
        "config_settings": json.dumps({"source": str(source)}), "R": R,
        "section_length": length, "source": str(source), "n_tracers_liquid": tracers["liquid"],
        "n_tracers_particle": tracers["particle"],
        "observation_time_s": float(vel["dt_weight"].sum()),
    }


def source_hash(source):
    """First 12 hex digits of the input file's SHA-256 (identifies the data set); '' if none."""
    path = Path(source) if source else None
    if path is None or not path.is_file():
        return ""
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()[:12]


def ingest(path, R, length, **options):
    """Read a trajectory file and return its result Dataset (options: trajectories_to_result)."""
    return trajectories_to_result(read_trajectories(path), R, length, source=str(path), **options)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m analysis.pept", description=__doc__.split("\n")[0])
    ap.add_argument("trajectories", help="CSV or netCDF with tracer_id, t, x, y, z [, phase]")
    ap.add_argument("-o", "--output", required=True, help="result .nc to write")
    ap.add_argument("--R", type=float, required=True, help="pipe radius (m)")
    ap.add_argument("--length", type=float, required=True,
                    help="axial length of the field of view or periodic section (m)")
    ap.add_argument("--x0", type=float, default=0.0, help="axial start of the region (m)")
    ap.add_argument("--periodic", action="store_true", help="x is periodic with --length")
    ap.add_argument("--window", type=float, help="regression window (s); default 10 intervals")
    ap.add_argument("--max-gap", type=float, help="gap that splits a track (s); default 5 intervals")
    ap.add_argument("--wall-tolerance", type=float, default=0.0, help="fraction of R")
    ap.add_argument("--phase", default="liquid", choices=PHASES, help="phase if no column")
    ap.add_argument("--case", default="pept")
    ap.add_argument("--family", default="")
    ap.add_argument("--U", type=float, default=math.nan, help="target bulk velocity (m/s)")
    a = ap.parse_args(argv)
    try:
        ds = ingest(a.trajectories, a.R, a.length, x0=a.x0, periodic=a.periodic, window=a.window,
                    max_gap=a.max_gap, wall_tolerance=a.wall_tolerance, default_phase=a.phase,
                    case=a.case, family=a.family, U_target=a.U)
    except TrajectoryError as err:
        raise SystemExit(f"error: {err}") from err
    write_atomic(ds, a.output)
    print(f"{a.output}: {ds.attrs['n_elements']} locations, U_measured = "
          f"{ds.attrs['U_measured']:.4g} m/s")


if __name__ == "__main__":
    main()
