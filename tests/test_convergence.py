"""Observed order and GCI (Celik et al. 2008) on ladders with known answers."""

import math

import numpy as np
import pytest

from analysis.convergence import (cell_size, convergence_rows, error_order, gci_three_level,
                                  representative_h)
from pipebench.result import REQUIRED_ATTRS, make_result


def test_celik_table1_worked_example():
    # Celik et al. 2008, Table 1, first column: N = 18000, 8000, 4500 cells of a 2-D grid,
    # phi = 6.063, 5.972, 5.863; they report r21 = 1.5, r32 = 1.333, p = 1.53,
    # phi_ext21 = 6.1685, e_a21 = 1.5 %, e_ext21 = 1.7 %, GCI_fine21 = 2.2 %.
    h = [representative_h(n, dim=2) for n in (18000, 8000, 4500)]
    g = gci_three_level([6.063, 5.972, 5.863], h)
    assert g.flag == "monotonic"
    assert g.r21 == pytest.approx(1.5) and g.r32 == pytest.approx(4 / 3)
    assert round(g.p, 2) == 1.53
    assert round(g.phi_ext21, 4) == 6.1685
    assert round(100 * g.e_a21, 1) == 1.5
    assert round(100 * g.e_ext21, 1) == 1.7
    assert round(100 * g.gci_fine21, 1) == 2.2


@pytest.mark.parametrize("p, h1, r21, r32", [
    (1.0, 0.01, 2.0, 1.1),    # strongly non-uniform: |e21| > |e32| yet converging
    (2.0, 0.01, 1.3, 1.7),
    (0.7, 0.1, 1.5, 1.5),     # uniform r: q(p) = 0
    (3.3, 0.01, 1.25, 2.1),
])
def test_synthetic_ladder_recovers_order_and_exact_value(p, h1, r21, r32):
    # phi = phi_exact + C h^p exactly, so Richardson extrapolation must return phi_exact
    h = np.array([h1, h1 * r21, h1 * r21 * r32])
    phi = 3.0 + 0.7 * h**p
    g = gci_three_level(phi[::-1], h[::-1])  # order of the input must not matter
    assert g.flag == "monotonic"
    assert g.p == pytest.approx(p, rel=1e-8)
    assert g.phi_ext21 == pytest.approx(3.0, rel=1e-12)
    assert g.e_ext21 == pytest.approx(abs(phi[0] - 3.0) / 3.0, rel=1e-6)
    assert g.gci_fine21 == pytest.approx(1.25 * g.e_a21 / (r21**p - 1), rel=1e-12)


def test_oscillatory_ladder_is_flagged_not_raised():
    g = gci_three_level([1.0, 1.1, 0.95], [1, 2, 4])
    assert g.flag == "oscillatory" and "oscillatory" in g.reason
    assert math.isfinite(g.p)  # Celik computes p with s = -1; the flag says how to read it


@pytest.mark.parametrize("phi, flag", [
    ([1.0, 1.1, 1.15], "divergent"),      # changes grow with refinement
    ([1.0, 1.0, 1.0], "grid_independent"),
    ([1.0, 1.0, 1.2], "indeterminate"),
    ([1.0, math.nan, 1.2], "insufficient"),
])
def test_non_convergent_ladders_are_flagged(phi, flag):
    g = gci_three_level(phi, [1, 2, 4])
    assert g.flag == flag
    if flag != "grid_independent":
        assert math.isnan(g.gci_fine21)


def test_error_order_two_levels_and_least_squares():
    two = error_order([0.2, 0.1], [0.04, 0.01])
    assert two.flag == "converging" and two.p_fit == pytest.approx(2.0)
    h = np.array([0.4, 0.2, 0.1, 0.05])
    noisy = 0.3 * h**1.5 * np.array([1.02, 0.98, 1.01, 0.99])
    many = error_order(h, noisy)
    assert many.n_levels == 4 and many.p_fit == pytest.approx(1.5, abs=0.05)
    assert error_order([0.1], [0.01]).flag == "insufficient"
    assert error_order([0.2, 0.1], [0.01, 0.02]).flag == "not_converging"


def _run(case, level, resolution, u_scale, status="ok", solver="openfoam"):
    attrs = {k: "" for k in REQUIRED_ATTRS}
    attrs.update(solver=solver, case=case, family="laminar_newtonian", level=level,
                 status=status, resolution=resolution, n_elements=2 * resolution,
                 wall_s=float(resolution), R=0.02)
    u = np.full(40, u_scale)
    return make_result(attrs, u_liquid=u, u_liquid_std=0 * u)


def test_convergence_rows_use_three_finest_ok_levels():
    res = [4, 8, 12, 16]
    u = [0.2 - 0.05 * (4 / n) ** 2 for n in res]  # u_centre = 0.2 - C h^2, h = 1/resolution
    runs = [_run("re100", f"L{i}", n, ui) for i, (n, ui) in enumerate(zip(res, u))]
    runs.append(_run("re100", "L4", 24, math.nan, status="over_budget"))
    errs = [0.1 * (4 / n) ** 2 for n in res] + [math.nan]
    (row,) = convergence_rows(runs, errs)
    assert row["n_levels"] == 4 and row["levels"] == "L0;L1;L2;L3"
    assert row["gci_levels"] == "L1;L2;L3" and row["finest_level"] == "L3"
    assert row["p"] == pytest.approx(2.0) and row["scalar_ext"] == pytest.approx(0.2)
    assert row["order_of_error"] == pytest.approx(2.0) and row["gci_flag"] == "monotonic"
    assert row["finest_wall_s"] == 16.0 and "L4: over_budget" in row["reason"]
    assert cell_size(runs[0]) == pytest.approx(0.25)


def test_convergence_rows_two_level_case_has_order_but_no_gci():
    runs = [_run("re20", "L0", 8, 0.19), _run("re20", "L1", 16, 0.1975)]
    (row,) = convergence_rows(runs, [0.02, 0.005])
    assert row["order_of_error"] == pytest.approx(2.0)
    assert row["gci_flag"] == "insufficient" and math.isnan(row["gci_fine21"])


def test_tables_are_written_per_solver(tmp_path):
    from analysis.convergence import write_convergence_tables

    runs = [_run("re100", f"L{i}", n, 0.2 - 0.05 / n**2, solver=s)
            for s in ("openfoam", "sph") for i, n in enumerate((4, 8, 16))]
    paths = write_convergence_tables(runs, [0.1, 0.03, 0.01] * 2, tmp_path)
    assert [p.name for p in paths] == ["convergence_openfoam.csv", "convergence_sph.csv"]
    lines = paths[1].read_text().splitlines()
    assert lines[0].startswith("solver,scheme,family,case,n_levels") and lines[1].startswith("sph,")


def test_case_without_ok_runs_still_gets_a_row():
    runs = [_run("re20", "L0", 8, math.nan, status="failed"),
            _run("re20", "L1", 16, math.nan, status="unstable")]
    (row,) = convergence_rows(runs, [math.nan, math.nan])
    assert row["n_levels"] == 0 and row["gci_flag"] == "insufficient"
    assert row["order_flag"] == "insufficient" and "L1: unstable" in row["reason"]
