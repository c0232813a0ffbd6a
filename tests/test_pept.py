"""PEPT ingestion on synthetic trajectories drawn from a known field and a known concentration.

The synthetic tracers move along x at the laminar parabola u(r) = 2U(1 - (r/R)^2), take a slow
Metropolis random walk across the pipe (a move out of the pipe is refused: the wall reflects), and
are located with Gaussian noise at a rate that falls by 60 % towards the top of the pipe, as a
PEPT camera's sensitivity does; so counting locations instead of weighting them by residence time
would be wrong by ~50 %. The walk's per-step target density is c(y) * rate(y), which makes the
density in time exactly the concentration c(y) we ask for.
"""

import math

import numpy as np
import pandas as pd
import pytest

from analysis import pept
from pipebench.binning import bin_profile, concentration_profile
from pipebench.result import REQUIRED_ATTRS, read_result, write_atomic

R, U, L = 0.02, 0.1, 0.1  # pipe radius (m), bulk velocity (m/s), periodic section (m)


def u_exact(xi):
    return 2 * U * (1 - xi**2)


def _starts(n, rng, lower_share, stratified):
    """Area-uniform start points in each half, lower_share of them below the centreline.

    stratified: each of the 40 sections gets exactly its share (uniform within it), so the data
    carry the target concentration up to what the walk does in the run.
    """
    if not stratified:
        q = rng.random((n, 3))
        r, side = R * np.sqrt(q[:, 0]), np.where(q[:, 2] < lower_share, -1, 1)
        theta = side * np.pi * q[:, 1]
    else:
        per = {-1: round(n * lower_share / 20), 1: round(n * (1 - lower_share) / 20)}
        rings = np.concatenate([np.repeat(np.arange(20), m) for m in per.values()])
        side = np.concatenate([np.full(20 * m, s) for s, m in per.items()])
        r = R * np.sqrt((rings + rng.random(rings.size)) / 20)
        theta = side * np.pi * rng.random(rings.size)
    return np.c_[r * np.sin(theta), r * np.cos(theta)]


def synthetic(n, duration, rng, *, lower_share=0.5, stratified=False, dt0=2e-3, step=5e-5,
              noise=1e-4, phase="liquid", first_id=0, wrap=True):
    """(trajectory table, x wrapped into [0, L) if wrap; truth: noise-free x, y, z, hold times)."""
    dens = np.array([2 * (1 - lower_share), 2 * lower_share])  # c/C_s above, below y = 0
    rate = lambda y: 1.0 / (1.0 + 0.6 * y / R)  # noqa: E731  relative location rate
    pos = _starts(n, rng, lower_share, stratified)
    n = len(pos)
    t, x = np.zeros(n), rng.random(n) * L
    rows = []
    for _ in range(int(duration / (0.3 * dt0)) + 2):
        dt = dt0 / rate(pos[:, 0]) * rng.uniform(0.8, 1.2, n)
        rows.append((t, x, pos[:, 0], pos[:, 1], dt))
        x = x + u_exact(np.hypot(*pos.T) / R) * dt
        t = t + dt
        prop = pos + rng.normal(0.0, step, pos.shape)
        target = lambda p: dens[(p[:, 0] < 0).astype(int)] * rate(p[:, 0])  # noqa: E731
        accept = (np.hypot(*prop.T) < R) & (rng.random(n) < target(prop) / target(pos))
        pos = np.where(accept[:, None], prop, pos)
    T, X, Y, Z, H = (np.array(c) for c in zip(*rows))
    keep = T < duration
    ids = np.broadcast_to(np.arange(first_id, first_id + n), T.shape)[keep]
    k = keep.sum()
    df = pd.DataFrame({"tracer_id": ids, "t": T[keep], "x": X[keep] + rng.normal(0, noise, k),
                       "y": Y[keep] + rng.normal(0, noise, k),
                       "z": Z[keep] + rng.normal(0, noise, k), "phase": phase})
    truth = pd.DataFrame({"x": X[keep], "y": Y[keep], "z": Z[keep], "hold": H[keep]})
    if wrap:
        df["x"] = np.mod(df["x"], L)
    return df, truth


def expected_c(lower_share):
    return np.r_[np.full(20, 2 * lower_share), np.full(20, 2 * (1 - lower_share))]


@pytest.fixture(scope="module")
def mixed():
    """Liquid tracers (random starts: the standard error is a real one) and particle tracers
    stratified with 3/4 of their time below the centreline, in one periodic data set."""
    rng = np.random.default_rng(11)
    liquid, _ = synthetic(3000, 0.3, rng)
    particle, truth = synthetic(12000, 0.12, rng, lower_share=0.75, stratified=True, step=1e-6,
                                noise=2e-5, phase="particle", first_id=100_000)
    ds = pept.trajectories_to_result(pd.concat([liquid, particle]), R, L, periodic=True,
                                     window=0.05, wall_tolerance=0.05, U_target=U)
    return ds, particle, truth


def test_velocity_profile_recovered_within_sampling_error(mixed):
    ds = mixed[0]
    ref, _ = bin_profile(u_exact, R)  # the field binned exactly as every Eulerian field is
    for phase in ("liquid", "particle"):
        d = ds[f"u_{phase}"].values - ref
        sem = ds[f"u_{phase}_sem"].values
        z = d / sem
        assert np.all(np.abs(z) < 4), f"{phase}: worst section {np.argmax(np.abs(z))}, z = {z}"
        assert np.sqrt(np.mean(d**2)) / U < 0.005
    z_liquid = (ds["u_liquid"].values - ref) / ds["u_liquid_sem"].values
    # an honest standard error: the errors scatter like it says (random starts, so iid visits)
    assert 0.6 < np.sqrt(np.mean(z_liquid**2)) < 1.6
    assert ds.attrs["U_measured"] == pytest.approx(U, rel=0.005)


def test_stratified_concentration_recovered_within_5_percent(mixed):
    ds, particle, truth = mixed
    c = ds["c_over_cs"].values
    assert np.abs(c / expected_c(0.75) - 1).max() < 0.05
    assert c.mean() == pytest.approx(1.0, abs=1e-9)  # equal-volume cells: mean c/C_s is 1
    realised = concentration_profile(truth.x, truth.y, truth.z, R, L, 10, weights=truth.hold)
    assert np.abs(c / realised - 1).max() < 0.04  # what this finite data set really holds
    counted = concentration_profile(particle.x, particle.y, particle.z, R, L, 10)
    assert np.abs(counted / expected_c(0.75) - 1).max() > 0.2  # why residence times matter


def test_uniform_concentration_recovered_within_5_percent():
    rng = np.random.default_rng(5)
    df, _ = synthetic(12000, 0.12, rng, stratified=True, step=1e-6, noise=2e-5, phase="particle")
    ds = pept.trajectories_to_result(df, R, L, periodic=True, window=0.05, wall_tolerance=0.05)
    assert np.abs(ds["c_over_cs"].values - 1).max() < 0.05
    assert np.all(np.isnan(ds["u_liquid"].values)) and math.isnan(ds.attrs["U_measured"])


def test_field_of_view_entering_leaving_and_returning():
    # absolute x and a 5 cm field of view: tracers enter and leave it; the ids of half of them
    # come back 5 s later on other streamlines, a gap that must split the track and must not
    # count as residence time
    rng = np.random.default_rng(3)
    df, _ = synthetic(1500, 0.3, rng, noise=5e-5, wrap=False)
    again = df["tracer_id"] >= 750
    df.loc[again, "tracer_id"] -= 750
    df.loc[again, "t"] += 5.0
    x0, fov = 0.05, 0.05
    ds = pept.trajectories_to_result(df, R, fov, x0=x0, window=0.05, wall_tolerance=0.05)
    ref, _ = bin_profile(u_exact, R)
    d = ds["u_liquid"].values - ref
    assert np.all(np.isfinite(d)) and np.sqrt(np.mean(d**2)) / U < 0.01
    inside = df[(df["x"] >= x0) & (df["x"] < x0 + fov)]
    passes = inside.groupby(["tracer_id", inside["t"] > 2.5])["t"]
    used = passes.size() >= pept.MIN_POINTS  # a pass clipping the field may be too short
    assert ds.attrs["n_segments"] == used.sum() and used.sum() > 1000
    span = (passes.max() - passes.min())[used].sum()
    assert ds.attrs["observation_time_s"] == pytest.approx(span, rel=0.005)


def test_periodic_wrap_is_unwrapped_before_regression():
    t = np.arange(0, 1, 0.002)
    df = pd.DataFrame({"tracer_id": 1, "t": t, "x": np.mod(0.15 * t, 0.02), "y": 0.0, "z": 0.0})
    vel = pept.regression_velocities(
        pept.split_segments(pept.select_region(pept.validate_trajectories(df, R), 0.02,
                                               periodic=True), 0.01), 0.02)
    np.testing.assert_allclose(vel["u"], 0.15, rtol=1e-9)


def test_residence_times_do_not_bridge_gaps():
    w = pept.residence_times([0.0, 1.0, 2.0, 10.0, 11.0], [0, 0, 0, 1, 1])
    np.testing.assert_allclose(w, [0.5, 1.0, 0.5, 0.5, 0.5])


def _small():
    t = np.arange(0, 0.2, 0.002)
    return pd.DataFrame({"tracer_id": np.repeat([1, 2], t.size), "t": np.tile(t, 2),
                         "x": np.tile(0.1 * t, 2), "y": np.repeat([0.005, -0.012], t.size),
                         "z": 0.001, "phase": "liquid"})


@pytest.mark.parametrize("change, message", [
    (lambda d: d.drop(columns="z"), r"missing column\(s\) \['z'\]"),
    (lambda d: d.assign(y=d["y"].where(d.index != 3, 0.025)),
     r"columns 'y', 'z': 1 of 200 samples lie outside the pipe \(r > R = 0.02 m"),
    (lambda d: d.assign(y=d["y"] * 1000), "in metres"),
    (lambda d: d.assign(t=d["t"].where(d.index != 5, np.nan)),
     "column 't': 1 of 200 samples are not finite"),
    (lambda d: d.assign(phase="gas"), r"column 'phase': 200 of 200 samples have values \['gas'\]"),
    (lambda d: pd.concat([d, d.iloc[:2]]), "column 't': 2 of 202 samples repeat a time"),
    (lambda d: d.assign(x=d["x"] + 5), r"column 'x': none of 200 samples lie in the region"),
])
def test_bad_input_names_field_and_range(change, message):
    with pytest.raises(pept.TrajectoryError, match=message):
        pept.trajectories_to_result(change(_small()), R, 0.1)


def test_bad_parameters_and_formats(tmp_path):
    with pytest.raises(pept.TrajectoryError, match=r"R = -1 is out of range: must be > 0"):
        pept.trajectories_to_result(_small(), -1, 0.1)
    with pytest.raises(pept.TrajectoryError, match="window = 0 is out of range"):
        pept.trajectories_to_result(_small(), R, 0.1, window=0)
    (tmp_path / "a.xlsx").write_text("x")
    with pytest.raises(pept.TrajectoryError, match="unknown format '.xlsx'"):
        pept.read_trajectories(tmp_path / "a.xlsx")
    (tmp_path / "a.h5").write_bytes(b"\x89HDF not really")
    with pytest.raises(pept.TrajectoryError, match="h5py"):
        pept.read_trajectories(tmp_path / "a.h5")


def test_ingest_csv_netcdf_and_cli(tmp_path):
    df = _small()
    df.to_csv(tmp_path / "tracks.csv", index=False)
    df.to_xarray().to_netcdf(tmp_path / "tracks.nc")
    a = pept.ingest(tmp_path / "tracks.csv", R, 0.1, case="demo", family="laminar_newtonian")
    b = pept.ingest(tmp_path / "tracks.nc", R, 0.1, case="demo", family="laminar_newtonian")
    np.testing.assert_allclose(a["u_liquid"].values, b["u_liquid"].values, equal_nan=True)
    assert set(REQUIRED_ATTRS) <= set(a.attrs) and a.attrs["solver"] == "pept"
    assert a.attrs["status"] == "ok" and len(a.attrs["config_hash"]) == 12
    assert np.nanmax(np.abs(a["u_liquid"].values - 0.1)) < 1e-9
    out = tmp_path / "result.nc"
    pept.main([str(tmp_path / "tracks.csv"), "-o", str(out), "--R", "0.02", "--length", "0.1",
               "--case", "demo"])
    ds = read_result(out)
    assert ds.attrs["solver"] == "pept" and ds.attrs["case"] == "demo"
    assert "u_liquid_sem" in ds and ds["u_liquid"].count() == 2
    with pytest.raises(SystemExit, match="error: missing column"):
        df.drop(columns="t").to_csv(tmp_path / "bad.csv", index=False)
        pept.main([str(tmp_path / "bad.csv"), "-o", str(out), "--R", "0.02", "--length", "0.1"])


def test_pept_result_is_overlaid_in_its_figure(config, tmp_path):
    """A user PEPT result (config `pept`) is drawn in the case's Fig 11 panels and listed in the
    figure table as data, beside the solvers of the case."""
    from analysis.figures import make_figure

    rng = np.random.default_rng(5)
    particle, _ = synthetic(2000, 0.05, rng, lower_share=0.75, stratified=True, step=1e-6,
                            noise=2e-5, phase="particle")
    ds = pept.trajectories_to_result(particle, R, L, periodic=True, window=0.02,
                                     wall_tolerance=0.05, case="cs10_cmc", U_target=0.056)
    path = tmp_path / "pept_cs10.nc"
    write_atomic(ds, path)
    out = tmp_path / "fig"
    rows = make_figure("fig11", config, ["cs10_cmc", "cs30_cmc"], [], [], out / "f.png",
                       out / "f.svg", out / "f.csv", pept=[path])
    data = [r for r in rows if r["solver"] == "pept"]
    assert len(data) == 1 and data[0]["case"] == "cs10_cmc" and data[0]["status"] == "ok"
    assert (out / "f.png").stat().st_size > 1000
    assert "pept" in (out / "f.csv").read_text()


def test_pept_config_must_name_a_case(config):
    from pipebench.config import ConfigError, validate_config

    config["pept"] = {"no_such_case": "data/p.nc"}
    with pytest.raises(ConfigError, match="pept names 'no_such_case'"):
        validate_config(config)
