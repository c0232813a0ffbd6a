"""The paper's binning and the error metrics on synthetic data with known answers."""

import numpy as np
import pytest

from pipebench import binning
from analysis.errors import profile_errors

R = 0.02


def test_sections_have_equal_area_and_order():
    e = binning.ring_edges(R)
    areas = np.diff(np.pi * e**2)
    np.testing.assert_allclose(areas, np.pi * R**2 / 20, rtol=1e-12)
    r = binning.r_signed(R)
    assert r.shape == (40,) and np.all(np.diff(r) > 0) and r[0] < -0.98 and r[-1] > 0.98


def test_section_index_known_points():
    y = np.array([0.001, -0.001, 0.0199, -0.0199, 0.03, 0.0])
    z = np.zeros_like(y)
    idx = binning.section_index(y, z, R)
    assert list(idx) == [20, 19, 39, 0, -1, 20]


def test_quadrature_weights_sum_to_section_areas():
    y, z, w, s = binning.section_quadrature(R)
    area = np.bincount(s, w, minlength=40)
    np.testing.assert_allclose(area, np.pi * R**2 / 40, rtol=1e-12)
    assert np.all((y > 0) == (s >= 20))


def test_bin_profile_of_quadratic_matches_exact_section_means():
    def u(xi):
        return 2 * (1 - xi**2)

    mean, std = binning.bin_profile(u, R)
    e = binning.ring_edges(R) / R
    a, b = e[:-1], e[1:]
    exact = 2 * (1 - (a**2 + b**2) / 2)  # area mean of xi^2 over a ring is (a^2+b^2)/2
    np.testing.assert_allclose(mean[20:], exact, rtol=1e-12)
    np.testing.assert_allclose(mean[:20], exact[::-1], rtol=1e-12)
    assert np.all(std > 0)


def test_bin_lagrangian_uniform_samples_recover_profile():
    rng = np.random.default_rng(1)
    n = 400_000
    r = R * np.sqrt(rng.random(n))
    t = rng.random(n) * 2 * np.pi
    y, z = r * np.sin(t), r * np.cos(t)
    u = 2 * (1 - (r / R) ** 2) + rng.normal(0, 0.1, n)
    mean, std, count = binning.bin_lagrangian(y, z, u, R)
    ref, _ = binning.bin_profile(lambda xi: 2 * (1 - xi**2), R)
    assert np.abs(mean - ref).max() < 0.01
    assert count.sum() == n and abs(count.min() / count.mean() - 1) < 0.05
    assert np.all(std > 0.1)  # noise plus the spread of the profile inside a section


def test_bin_lagrangian_empty_sections_are_nan():
    mean, std, count = binning.bin_lagrangian([0.001], [0.0], [1.0], R)
    assert count[20] == 1 and mean[20] == 1.0 and np.isnan(mean[0]) and np.isnan(std[0])


def test_occupancy_uniform_is_one_and_concentrated_is_not():
    rng = np.random.default_rng(2)
    n = 200_000
    r = R * np.sqrt(rng.random(n))
    t = rng.random(n) * 2 * np.pi
    x = rng.random(n) * 0.1
    grid = binning.occupancy_grid(x, r * np.sin(t), r * np.cos(t), R, 0.1, 4)
    assert grid.shape == (4, 40) and abs(grid.mean() - 1) < 1e-12
    assert np.abs(grid - 1).max() < 0.1
    settled = binning.concentration_profile(x, -np.abs(r * np.sin(t)), r * np.cos(t), R, 0.1, 4)
    assert settled[:20].mean() == pytest.approx(2.0, rel=1e-9) and settled[20:].max() == 0


def test_occupancy_weights_are_residence_times():
    # one location held 3 s near the bottom wall, one held 1 s near the top: Δt/t_E per section
    y, z = np.array([-0.0199, 0.0199]), np.zeros(2)
    c = binning.concentration_profile(np.zeros(2), y, z, R, 0.1, 1, weights=[3.0, 1.0])
    assert c[0] == pytest.approx(40 * 3 / 4) and c[39] == pytest.approx(40 * 1 / 4)
    assert c.mean() == pytest.approx(1.0)


def test_eulerian_rejects_nan():
    y, z, w, s = binning.section_quadrature(R)
    with pytest.raises(ValueError, match="non-finite"):
        binning.bin_eulerian(np.full(w.shape, np.nan), w, s)


def test_profile_errors_known_values():
    ref = np.ones(40)
    sim = ref.copy()
    sim[0] += 0.2
    sim[39] -= 0.2
    e = profile_errors(sim, ref, 2.0)
    assert e["max_error"] == pytest.approx(0.1)
    assert e["wall_error"] == pytest.approx(0.1)
    assert e["rms_error"] == pytest.approx(np.sqrt(2 * 0.01 / 40))
    sim[5] = np.nan
    assert profile_errors(sim, ref, 2.0)["n_sections"] == 39
