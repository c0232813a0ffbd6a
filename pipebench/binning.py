"""The paper's binning (section 2.3, SPEC section 5), identical for every source.

The cross-section is split into 40 semi-annular sections of equal area: ring edges
r_i = R sqrt(i/20), i = 0..20, each ring split at the horizontal diameter into an upper half
(y > 0) and a lower half (y < 0, gravity side). Sections are ordered from the bottom wall to the
top wall, so index 0 is the outer lower ring and index 39 the outer upper ring.

Lagrangian samples (particles, tracers, SPH particles, PEPT locations) are counted into sections;
Eulerian fields are evaluated on a fixed quadrature of each section and area-averaged, so a
solver's field and an analytical profile are binned the same way.
"""

from __future__ import annotations

import numpy as np

N_RINGS = 20
N_SECTIONS = 2 * N_RINGS


def ring_edges(R, n_rings=N_RINGS):
    """Radii (m) bounding n_rings equal-area rings: R sqrt(i/n_rings)."""
    return R * np.sqrt(np.arange(n_rings + 1) / n_rings)


def section_centroid_radius(R, n_rings=N_RINGS):
    """Area-weighted mean radius of each ring, (2/3)(b^3-a^3)/(b^2-a^2), in m."""
    e = ring_edges(R, n_rings)
    a, b = e[:-1], e[1:]
    return 2.0 / 3.0 * (b**3 - a**3) / (b**2 - a**2)


def r_signed(R, n_rings=N_RINGS):
    """Signed centroid radius over R per section, bottom wall (-) to top wall (+)."""
    rc = section_centroid_radius(R, n_rings) / R
    return np.concatenate([-rc[::-1], rc])


def wall_layer_sections(R, depth, n_rings=N_RINGS):
    """(lower, upper) section indices of the rings that lie wholly within `depth` (m) of the wall:
    inner edge r >= R - depth. The rings are of equal area, so the plain mean of a profile over
    them is its area mean over that layer."""
    inner = ring_edges(R, n_rings)[:-1]
    rings = np.flatnonzero(inner >= R - depth - 1e-12 * R)
    return n_rings - 1 - rings, n_rings + rings


def section_index(y, z, R, n_rings=N_RINGS):
    """Section (0..2 n_rings - 1) of points at cross-section coordinates y (up), z; -1 outside.

    Points exactly on the horizontal diameter (y = 0) go to the upper half.
    """
    y, z = np.asarray(y, dtype=float), np.asarray(z, dtype=float)
    ring = np.floor(n_rings * (y**2 + z**2) / R**2).astype(int)
    outside = ring >= n_rings
    ring = np.clip(ring, 0, n_rings - 1)
    index = np.where(y >= 0, n_rings + ring, n_rings - 1 - ring)
    return np.where(outside, -1, index)


def bin_lagrangian(y, z, u, R, n_rings=N_RINGS, weights=None):
    """Mean, standard deviation and count of samples u per section (NaN where empty).

    weights (e.g. time-step lengths of PEPT locations) default to 1 for every sample.
    """
    u = np.asarray(u, dtype=float)
    w = np.ones_like(u) if weights is None else np.asarray(weights, dtype=float)
    idx = section_index(y, z, R, n_rings)
    keep = idx >= 0
    n = 2 * n_rings
    sw = np.bincount(idx[keep], w[keep], minlength=n)
    swu = np.bincount(idx[keep], w[keep] * u[keep], minlength=n)
    swuu = np.bincount(idx[keep], w[keep] * u[keep] ** 2, minlength=n)
    count = np.bincount(idx[keep], minlength=n)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = swu / sw
        var = np.maximum(swuu / sw - mean**2, 0.0)
    mean[count == 0] = np.nan
    var[count == 0] = np.nan
    return mean, np.sqrt(var), count


def section_quadrature(R, n_rings=N_RINGS, n_r=6, n_theta=24):
    """Quadrature points (y, z) and area weights (m2) per section for Eulerian averaging.

    Gauss-Legendre in r (exact for polynomial u(r) of degree 2 n_r - 2 with the r dr weight) and
    the midpoint rule in theta within each half; returns y, z, weight, section arrays.
    """
    edges = ring_edges(R, n_rings)
    x, wx = np.polynomial.legendre.leggauss(n_r)
    a, b = edges[:-1, None], edges[1:, None]
    r = 0.5 * (b - a) * x + 0.5 * (b + a)  # (ring, n_r)
    wr = 0.5 * (b - a) * wx * r  # r dr
    dtheta = np.pi / n_theta
    theta_up = (np.arange(n_theta) + 0.5) * dtheta  # 0..pi: y = r sin(theta) > 0
    ys, zs, ws, ss = [], [], [], []
    for half, thetas in (("up", theta_up), ("down", -theta_up)):
        rr, tt = r[:, :, None], thetas[None, None, :]
        y = rr * np.sin(tt) * np.ones_like(tt)
        z = rr * np.cos(tt) * np.ones_like(tt)
        w = wr[:, :, None] * dtheta * np.ones_like(tt)
        ring = np.arange(n_rings)[:, None, None] * np.ones_like(y, dtype=int)
        sec = n_rings + ring if half == "up" else n_rings - 1 - ring
        ys.append(y.ravel()), zs.append(z.ravel()), ws.append(w.ravel()), ss.append(sec.ravel())
    return (np.concatenate(ys), np.concatenate(zs), np.concatenate(ws), np.concatenate(ss))


def bin_eulerian(values, weights, sections, n_sections=N_SECTIONS):
    """Area-weighted mean and spatial standard deviation of a field per section.

    values are the field at the points of section_quadrature; NaN values are an error, since a
    field that could not be evaluated must not silently shrink a section.
    """
    values = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(values)):
        raise ValueError("Eulerian field has non-finite values at quadrature points")
    sw = np.bincount(sections, weights, minlength=n_sections)
    mean = np.bincount(sections, weights * values, minlength=n_sections) / sw
    var = np.bincount(sections, weights * values**2, minlength=n_sections) / sw - mean**2
    return mean, np.sqrt(np.maximum(var, 0.0))


def bin_profile(profile, R, n_rings=N_RINGS):
    """Bin an axisymmetric profile u(xi) (callable) exactly like an Eulerian field."""
    y, z, w, s = section_quadrature(R, n_rings)
    xi = np.sqrt(y**2 + z**2) / R
    return bin_eulerian(profile(xi), w, s, 2 * n_rings)


def occupancy_grid(x, y, z, R, length, n_axial, n_rings=N_RINGS, weights=None):
    """c/C_s on a grid of equal-volume cells (n_axial slices x 40 sections), Guida et al. 2010.

    Each sample (a particle or tracer location at one instant) adds its residence time Δt
    (weights; 1 each, i.e. equally spaced in time, by default) to its cell; with
    t_E = t_total / N_cells the occupancy Δt/t_E = N_cells * Δt_cell / t_total equals c/C_s.
    x is wrapped into the periodic section [0, length).
    """
    sec = section_index(y, z, R, n_rings)
    keep = sec >= 0
    w = np.ones(sec.shape) if weights is None else np.asarray(weights, dtype=float)
    ax = np.floor(np.mod(np.asarray(x, dtype=float)[keep], length) / length * n_axial)
    ax = np.clip(ax.astype(int), 0, n_axial - 1)
    n_cells = n_axial * 2 * n_rings
    dt_cell = np.bincount(ax * 2 * n_rings + sec[keep], w[keep], minlength=n_cells)
    t_total = w[keep].sum()
    return (n_cells * dt_cell / (t_total if t_total > 0 else 1.0)).reshape(n_axial, 2 * n_rings)


def concentration_profile(x, y, z, R, length, n_axial, n_rings=N_RINGS, weights=None):
    """c/C_s per section: the occupancy grid averaged over its axial slices."""
    return occupancy_grid(x, y, z, R, length, n_axial, n_rings, weights).mean(axis=0)
