"""The SPH accuracy map (analysis.accuracy): the verdict and extrapolation rules on hand-made
ladders, and the map built from the repository's archived SPH runs. No solver runs."""

import csv
import math

import pytest

from analysis.accuracy import (LAMINAR_BAR, SUMMARY_COLUMNS, TURBULENT_BAR, bar_for, make_accuracy,
                               summary_rows)
from pipebench.campaign import workflow_config

from conftest import ROOT


def run(case, d_dp, error, scheme="edac", status="ok", stale="", core_s=100.0, dt_limit="acoustic", bar=LAMINAR_BAR):
    return {"scheme": scheme, "case": case, "family": "laminar_newtonian", "turbulent": 0, "level": f"L{d_dp}",
            "d_dp": d_dp, "u_dp_nu": 100.0 / d_dp, "status": status, "stale": stale, "error": error, "bar": bar,
            "core_s": core_s, "dt_limit": dt_limit, "reason": "" if status == "ok" else "lost atoms"}


def by_case(summary):
    return {(s["scheme"], s["case"]): s for s in summary}


def test_bars_follow_the_issue():
    assert bar_for("newt_re500", False) == 0.03 and bar_for("newt_re1000", False) == 0.05
    assert bar_for("hb_n06", False) == 0.05 and bar_for("turb_re4500", True) == TURBULENT_BAR


def test_pass_miss_prediction_and_cost_model():
    rows = [run("a", 10, 0.02), run("a", 20, 0.01),                    # passes at 20
            run("b", 10, 0.08, core_s=10.0), run("b", 20, 0.04, core_s=80.0),  # order 1: D/dp 27
            run("c", 10, 0.06, dt_limit="viscous", core_s=50.0)]             # one level: a's and b's order
    s = by_case(summary_rows(rows))
    assert s["edac", "a"]["verdict"] == "pass" and s["edac", "a"]["finest_ok_d_dp"] == 20
    b = s["edac", "b"]
    assert b["verdict"] == "miss" and b["order"] == pytest.approx(1.0)
    assert b["predicted_d_dp"] == math.ceil(20 * 0.04 / 0.03)
    assert b["predicted_core_s"] == pytest.approx(80.0 * (20 * 0.04 / 0.03 / 20) ** 3)
    c = s["edac", "c"]
    assert c["order"] == pytest.approx(1.0) and "assumed" in c["order_source"] and c["cost_exponent"] == 4
    assert c["predicted_core_s"] == pytest.approx(50.0 * (0.06 / 0.03) ** 4)


def test_misses_are_never_silent():
    rows = [run("rising", 10, 0.04), run("rising", 20, 0.05),          # error rises with D/dp
            run("far", 10, 0.30), run("far", 20, 0.25),                 # order 0.26: out of reach
            run("lone", 10, 0.06, scheme="paper"),                      # no other paper ladder
            run("broken", 10, math.nan, status="unstable"),
            run("old", 10, 0.01, stale="changed U")]
    s = by_case(summary_rows(rows))
    assert "does not fall" in s["edac", "rising"]["note"] and s["edac", "rising"]["predicted_d_dp"] == ""
    assert s["edac", "far"]["note"].startswith("out of reach")
    assert s["paper", "lone"]["verdict"] == "miss" and "no order" in s["paper", "lone"]["note"]
    assert s["edac", "broken"]["verdict"] == "no ok level" and "lost atoms" in s["edac", "broken"]["note"]
    assert s["edac", "old"]["verdict"] == "no ok level" and "stale" in s["edac", "old"]["note"]
    assert all(r["verdict"] in ("pass", "miss", "no ok level") for r in s.values())
    assert all(r["note"] for r in s.values() if r["verdict"] != "pass")


def test_map_of_the_archived_default_runs(tmp_path):
    results = sorted(str(p) for p in (ROOT / "campaign" / "default").glob("sph*/*/L*/result.nc")
                     if p.parts[-4].split("@")[0] == "sph")
    assert len(results) >= 10
    rows, summary = make_accuracy(workflow_config("default"), results, tmp_path / "runs.csv",
                                  tmp_path / "summary.csv", tmp_path / "map.png")
    assert (tmp_path / "map.png").stat().st_size > 20_000
    assert len(rows) == len(results) and {r["scheme"] for r in rows} >= {"edac", "paper"}
    table = list(csv.DictReader(open(tmp_path / "summary.csv")))
    assert list(table[0]) == SUMMARY_COLUMNS and len(table) == len(summary)
    laminar = [r for r in rows if not r["turbulent"] and r["status"] == "ok" and not r["stale"]]
    assert all(0 < r["error"] < 0.5 and r["u_dp_nu"] > 0 for r in laminar)
    paper_re20 = by_case(summary)["paper", "newt_re20"]
    assert paper_re20["verdict"] == "pass" and paper_re20["finest_ok_d_dp"] == 20


def test_sph_friction_factor_from_its_stored_wall_stress():
    """An SPH run stores the drive's wall shear stress, not a friction factor: the table derives
    8 tau_w/(rho U^2) with rho from the case it was written with, and Colebrook at its Re."""
    import json

    from analysis.summary import friction_from_wall_stress
    from references.turbulent import friction_factor

    attrs = {"wall_shear_stress": 1.2846, "U_target": 0.42323, "Re": 4500.0,
             "config_settings": json.dumps([{"fluid": {"mu": 0.0043, "rho": 1143}}, {}, 10])}
    f = friction_from_wall_stress(attrs)
    assert f["friction_factor"] == pytest.approx(8 * 1.2846 / (1143 * 0.42323**2))
    assert f["friction_factor_colebrook"] == pytest.approx(friction_factor(4500.0, "colebrook"))
    assert 0.035 < f["friction_factor_colebrook"] < 0.042
    assert friction_from_wall_stress({"U_target": 1.0, "Re": 1e4}) == {}
