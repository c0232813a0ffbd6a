"""YADE with the real solver at tiny size: no listening socket, packings, head-on impacts."""

import math
import sys

import numpy as np
import pytest

from verification.dem import contact as dc
from references import hertz
from solver_adapters.yade import packing as pk
from solver_adapters.yade.runner import run_argv

pytestmark = [pytest.mark.solver, pytest.mark.yade]

SMOKE = {"R": 0.02, "L": 0.02, "d_p": 0.004}  # smoke section: L = R


def test_watchdog_sees_a_listening_socket(tmp_path):
    """Positive control: a child that listens (loopback, ephemeral port) is seen and killed."""
    code = ("import socket, time; s = socket.socket(); s.bind(('127.0.0.1', 0)); s.listen(); "
            "time.sleep(20)")
    rec = run_argv([sys.executable, "-c", code], tmp_path, tmp_path / "log", budget_s=15)
    assert rec["listening"] and rec["listening"][0].startswith("tcp:")
    assert rec["wall_s"] < 10


def test_yade_scene_runs_with_no_listening_socket(tmp_path):
    out = tmp_path / "pk.nc"
    ds = pk.make_packing(0.10, seed=3, out_path=out, **SMOKE)
    assert ds.attrs["status"] == "ok", ds.attrs["reason"]
    # the watchdog looked throughout the run and saw no socket: it turns one into status failed
    # with reason "listening socket ..." (positive control above)
    assert ds.attrs["socket_polls"] >= 5 and ds.attrs["reason"] == ""


@pytest.fixture(scope="module")
def packings(tmp_path_factory):
    base = tmp_path_factory.mktemp("packings")
    a = pk.make_packing(0.30, seed=11, out_path=base / "a.nc", **SMOKE)
    b = pk.make_packing(0.30, seed=11, out_path=base / "b.nc", **SMOKE)
    c = pk.make_packing(0.30, seed=12, out_path=base / "c.nc", **SMOKE)
    return a, b, c


def test_packing_hits_target_fraction_without_overlap(packings):
    ds = packings[0]
    assert ds.attrs["status"] == "ok", ds.attrs["reason"]
    assert ds.sizes["particle"] == 225
    assert ds.attrs["C_s_measured"] == pytest.approx(0.30, rel=0.01)
    assert pk.max_pair_overlap(ds) < 1e-3           # measured here, from the positions
    assert pk.containment_error(ds) < 0.01           # facet wall circumscribes R by 0.1 %
    assert np.all((ds["x"] >= 0) & (ds["x"] < SMOKE["L"]))
    assert ds.attrs["wall_s"] < 30


def test_packing_is_reproducible_from_the_seed(packings):
    a, b, c = packings
    assert np.array_equal(a["x"].values, b["x"].values)
    assert np.array_equal(a["y"].values, b["y"].values)
    assert not np.allclose(a["x"].values, c["x"].values)


def test_same_packing_loads_in_lammps_and_openfoam(packings, tmp_path):
    from solver_adapters.lammps.granular import load_packing as lammps_load
    from solver_adapters.openfoam.dem_contact import load_packing as openfoam_load

    ds = packings[0]
    n, mass = lammps_load(ds, tmp_path / "lammps")
    assert n == ds.sizes["particle"]
    assert mass == pytest.approx(n * 1014.0 * math.pi / 6 * 0.004**3, rel=1e-9)
    assert openfoam_load(ds, tmp_path / "openfoam") == ds.sizes["particle"]


def test_yade_impacts_match_hertz(tmp_path):
    from solver_adapters.yade.contact import run_impacts

    cases = [dc.impact_case("pair", 4.0e5, 0.75, 0.5), dc.impact_case("wall", 4.0e5, 0.75, 0.5),
             dc.impact_case("pair", 4.0e5, 1.0, 1.0), dc.impact_case("wall", 4.0e5, 1.0, 0.01),
             dc.impact_case("pair", 1.0e9, 0.99, 1.0), dc.impact_case("wall", 4.0e5, 0.1, 0.1)]
    rows, record = run_impacts(cases, tmp_path)
    assert record["listening"] == [] and record["socket_polls"] >= 1
    for r in rows:
        assert r["status"] == "ok", r
        assert r["e_measured"] == pytest.approx(r["e_target"], rel=dc.TOLERANCES["e_rel"]), r
        assert r["tc_measured"] == pytest.approx(r["tc_theory"], rel=dc.TOLERANCES["tc_rel"]), r
        assert r["overlap_max_over_dp"] < 0.1
    # the elastic limit against the closed form, not the table's own reference
    m, R, E = dc.effective(cases[2])
    assert rows[2]["tc_measured"] == pytest.approx(hertz.contact_time_elastic(m, R, E, 1.0),
                                                   rel=dc.TOLERANCES["tc_rel"])
