"""The campaign planner: its cost model predicts a held-out archived level within 25 %."""

import pytest

from pipebench import plan


@pytest.mark.xfail(strict=True, reason="not met yet: refitted on 10-40 cells the model predicts the "
                   "80-cell level 33-58 % high (start-up and per-step scaling are not separated "
                   "by three small levels); strict, so it fails once the goal is reached")
def test_openfoam_model_predicts_the_held_out_finest_level():
    rows = plan.load_archive()
    checks = plan.held_out(rows, "openfoam")
    assert len(checks) >= 2  # every case archived at the finest level
    for h in checks:
        assert abs(h["error"]) <= plan.TOLERANCE, h


def test_held_out_check_reports_each_case_at_the_finest_level():
    checks = plan.held_out(plan.load_archive(), "openfoam")
    assert {h["case"] for h in checks} == {"bingham_ty3", "hb_n12"}
    assert all(h["resolution"] == 80 and h["predicted_s"] > 0 for h in checks)


def test_fit_separates_start_up_from_the_element_step_cost():
    rate = plan.fit_rate([r for r in plan.load_archive() if r["solver"] == "openfoam"])
    assert 0 <= rate.t0 < 1.5 and rate.k > 0  # start-up below the 1.4-1.8 s of the coarsest runs
    assert rate.wall(100, 0) == pytest.approx(rate.t0)
    assert rate.spread < 0.25


def test_paper_plan_prints_every_rule_and_the_held_out_check(capsys):
    assert plan.main(["--preset", "paper", "--cores", "12"]) == 0
    out = capsys.readouterr().out
    for rule in ("openfoam_run", "lammps_run", "dpmfoam_run", "total", "held out openfoam"):
        assert rule in out
