"""Radial gradings of the wedge (no solver): plug-edge cells for yield-stress flows, y+-aware
wall cells for ladders of wall-integrated RAS models (SST, Lien-Leschziner)."""

import math

import numpy as np
import pytest

from pipebench.scene import build_scene
from solver_adapters.openfoam.mesh import MAX_GROWTH, plug_edge_grading, radial_grading


def cell_sizes(grading, n, span=1.0):
    """Cell sizes axis to wall of blockMesh's (multi-)grading of n cells over span."""
    segments = [[1.0, 1.0, grading]] if not isinstance(grading, list) else grading
    sizes = []
    for length, cells, expansion in segments:
        m = round(cells * n)
        assert m == pytest.approx(cells * n, abs=1e-9)  # whole cells per segment
        q = expansion ** (1 / (m - 1)) if m > 1 else 1.0
        h = q ** np.arange(m)
        sizes.extend(h / h.sum() * length * span)
    return np.array(sizes)


@pytest.mark.parametrize("r_p", [0.1, 0.3, 0.4])
def test_plugs_up_to_04R_keep_uniform_cells(r_p):
    # the listed Fig 8/9 cases (r_p 0.30-0.40 R) keep their meshes and answers
    assert all(plug_edge_grading(r_p, n, 0.6) == 1.0 for n in (10, 20, 40, 80))


@pytest.mark.parametrize("r_p, n", [(0.6, 80), (0.8, 80), (0.8, 40), (0.8, 10)])
def test_plug_edge_cells_resolve_the_sheared_layer(r_p, n):
    h = cell_sizes(plug_edge_grading(r_p, n, 0.6), n)
    assert len(h) == n and h.sum() == pytest.approx(1.0)
    assert max(np.maximum(h[1:] / h[:-1], h[:-1] / h[1:])) <= MAX_GROWTH + 1e-9
    edges = np.cumsum(h)
    sheared = h[edges > r_p]
    assert sheared.max() < 1.0 / n  # finer than uniform wherever the fluid shears
    if n == 80:  # as many cells across R - r_p as a uniform mesh gives a plug of 0.4 R
        assert sheared.max() <= (1 - r_p) / (0.6 * n) * (1 + 1e-9)


def _wall_y_plus(scene):
    h = cell_sizes(radial_grading(scene), scene.resolution, scene.geometry.R)
    nu = scene.rheology.K / scene.rheology.rho
    return h[-1] / 2 * math.sqrt(scene.wall_shear_stress / scene.rheology.rho) / nu


def test_sst_ladder_puts_the_wall_cell_in_the_sublayer(config):
    config["preset"] = "default"
    y = [_wall_y_plus(build_scene(config, "turb_re108000_sst", "openfoam", L)) for L in ("L0", "L1", "L2")]
    # wall_grading 10 alone gave y+ 16, 8, 4 (buffer layer, f +2.9, +8.1, +0.8 %)
    assert y == pytest.approx([1.0, 0.5, 0.25], rel=1e-6)


def test_sst_ladder_keeps_wall_grading_where_it_is_fine_enough(config):
    config["preset"] = "default"
    for level in ("L0", "L1", "L2"):  # Re 4500: y+ 0.98, 0.49, 0.25 with wall_grading 10 alone
        assert radial_grading(build_scene(config, "turb_re4500", "openfoam", level)) == pytest.approx(0.1)
