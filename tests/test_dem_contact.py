"""DEM contact verification: measurement, automatic dt, LAMMPS granular and DPMFoam impacts."""

import math

import numpy as np
import pytest

from verification.dem import contact as dc
from verification.dem.run import _adapter
from references import hertz


def test_measure_interpolates_the_contact_and_restitution():
    t = np.linspace(0.0, 1.0, 101)
    overlap = np.where((t > 0.205) & (t < 0.705), np.sin(np.pi * (t - 0.205) / 0.5), -0.01)
    v = np.where(t < 0.5, 1.0, -0.8)
    e, tc, omax, status = dc.measure(t, overlap, v, d=10.0)
    assert status == "ok"
    assert e == pytest.approx(0.8)
    assert tc == pytest.approx(0.5, abs=0.01)
    assert omax == pytest.approx(0.1, rel=1e-3)


def test_measure_reports_failures_as_status():
    t = np.linspace(0, 1, 11)
    assert dc.measure(t, np.full(11, -1.0), np.ones(11), 1.0)[3].startswith("failed: the bodies")
    nan = np.full(11, np.nan)
    assert dc.measure(t, nan, nan, 1.0)[3].startswith("failed: NaN")
    assert "overlap" in dc.measure(t, np.linspace(-0.1, 0.5, 11), np.ones(11), 1.0)[3]


def test_auto_dt_resolves_stiff_and_damped_contacts():
    soft = dc.impact_case("pair", 4.0e5, 0.75, 0.5)
    stiff = dc.impact_case("pair", 1.0e9, 0.75, 0.5)
    damped = dc.impact_case("pair", 4.0e5, 0.1, 0.5)
    for case in (soft, stiff, damped):
        dt, bound = dc.auto_dt(case)
        assert dt <= dc.TC_FRACTION * dc.reference(case)["tc_elastic"] * 1.000001
        assert "t_c" in bound
    assert dc.auto_dt(stiff)[0] < dc.auto_dt(soft)[0] / 20   # (1e9 / 4e5)^(2/5) = 22.9
    assert dc.auto_dt(damped)[0] == pytest.approx(dc.auto_dt(soft)[0] / 5.287, rel=1e-3)


def test_sweep_cases_cover_the_issue_ranges():
    sweep = {"scenes": ["pair", "wall"], "E": [4.0e5, 1.0e9], "e": [0.1, 0.99], "v": [0.01, 1.0]}
    cases = dc.sweep_cases(sweep)
    assert len(cases) == 2 * 6  # the paper point, then one parameter at a time (4e5 repeats it)
    assert {c["E"] for c in cases} == {4.0e5, 1.0e9}
    assert min(c["v"] for c in cases) == 0.01 and max(c["e"] for c in cases) == 0.99


CASES = [dc.impact_case("pair", 4.0e5, 0.75, 0.5), dc.impact_case("wall", 4.0e5, 0.75, 0.5),
         dc.impact_case("pair", 4.0e5, 1.0, 1.0), dc.impact_case("wall", 1.0e9, 0.1, 0.01)]


def _check(rows):
    assert len(rows) == len(CASES)
    for r in rows:
        assert r["status"] == "ok", r
        assert r["e_measured"] == pytest.approx(r["e_target"], rel=dc.TOLERANCES["e_rel"]), r
        assert r["tc_measured"] == pytest.approx(r["tc_theory"], rel=dc.TOLERANCES["tc_rel"]), r
        assert 0 < r["overlap_max_over_dp"] < 0.1
    elastic = rows[2]
    m, R, E = hertz.pair_properties(0.004, 1014.0, 4.0e5, 0.5)
    assert elastic["tc_measured"] == pytest.approx(hertz.contact_time_elastic(m, R, E, 1.0),
                                                   rel=dc.TOLERANCES["tc_rel"])


@pytest.mark.solver
@pytest.mark.lammps
def test_lammps_granular_impacts_match_hertz(tmp_path):
    from solver_adapters.lammps.granular import run_impacts

    _check(run_impacts(CASES, tmp_path))


@pytest.mark.solver
@pytest.mark.openfoam
def test_dpmfoam_impacts_match_hertz(tmp_path):
    from solver_adapters.openfoam.dem_contact import run_impacts

    rows = run_impacts(CASES, tmp_path)
    _check(rows)
    assert all(r["dt"] <= dc.auto_dt(c)[0] for r, c in zip(rows, CASES))


@pytest.mark.solver
@pytest.mark.lammps
def test_a_failed_lammps_run_becomes_a_row(tmp_path, monkeypatch):
    from solver_adapters.lammps import granular

    monkeypatch.setattr(granular, "lmp_executable", lambda: "/bin/false")
    rows = granular.run_impacts(CASES[:1], tmp_path)
    assert rows[0]["status"].startswith("failed: lmp rc")
    assert math.isnan(rows[0]["e_measured"]) and list(rows[0]) == dc.COLUMNS


OBLIQUE = [dc.oblique_case(4.0e5, 0.75, 0.1), dc.oblique_case(1.0e9, 0.75, 1.0, vt_over_vn=8.0)]


def _angular_balance(r):
    """A wall force at the contact point changes omega R by 2.5 times the change of v_t (YADE
    puts the contact point mid-overlap and is 1 % short in spin at the paper point)."""
    assert r["spin_measured"] == pytest.approx(2.5 * (r["v_t"] - r["vt_out_measured"]),
                                               abs=dc.OBLIQUE_TOLERANCE * r["v_t"])


@pytest.mark.solver
@pytest.mark.parametrize("code", [pytest.param("lammps", marks=pytest.mark.lammps),
                                  pytest.param("yade", marks=pytest.mark.yade)])
def test_oblique_sliding_rebound(code, tmp_path):
    rows = _adapter(code).run_oblique(OBLIQUE, tmp_path)
    for r in rows:
        assert r["status"] == "ok", r
        _angular_balance(r)
        for got, want in ((r["vt_out_measured"], r["vt_out_theory"]),
                          (r["spin_measured"], r["spin_theory"])):
            assert abs(got - want) <= dc.OBLIQUE_TOLERANCE * r["v_t"], r


@pytest.mark.solver
@pytest.mark.openfoam
def test_dpmfoam_oblique_friction_is_recorded(tmp_path):
    """DPMFoam's wallSpringSliderDashpot resets the tangential spring after each slip step and
    adds its dashpot outside the Coulomb cap: the tangential impulse is 1.54 times the sliding
    value at e = 0.75 (the table records it; here the measurement itself is checked)."""
    from solver_adapters.openfoam.dem_contact import run_oblique

    r = run_oblique(OBLIQUE[:1], tmp_path)[0]
    assert r["status"] == "ok", r
    _angular_balance(r)
    ratio = (r["v_t"] - r["vt_out_measured"]) / (r["v_t"] - r["vt_out_theory"])
    assert ratio == pytest.approx(1.54, abs=0.05)
