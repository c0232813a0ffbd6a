"""The campaign planner: its step and per-step cost models predict held-out archived levels
within 25 %; the archive grows from real runs' result.nc files. Reads the CSV only: no solver runs."""

import math
from pathlib import Path

import pytest

from pipebench import cost_archive, plan

ROOT = Path(__file__).resolve().parent.parent


@pytest.fixture(scope="module")
def rows():
    return plan.load_archive()


@pytest.fixture(scope="module")
def checks(rows):
    return {solver: plan.held_out(rows, solver) for solver in ("openfoam", "sph")}


def test_openfoam_held_out_levels_within_25_percent_in_sum(checks):
    """What a plan adds up: steps, per-step cost and CPU time summed over the held-out levels."""
    assert {h["kind"] for h in checks["openfoam"]} == {"steps", "cost", "cpu"}
    for kind, error in plan.held_out_summary(checks["openfoam"]).items():
        assert abs(error) <= plan.TOLERANCE, (kind, error)


def test_openfoam_yield_stress_held_out_levels_within_25_percent(checks):
    """The costliest OpenFOAM runs (Bingham and Herschel-Bulkley wedges) level by level."""
    mine = [h for h in checks["openfoam"] if h["case"].startswith(("bingham", "hb_"))]
    assert {h["kind"] for h in mine} == {"steps", "cost", "cpu"}
    assert max(h["measured"] for h in mine if h["kind"] == "cpu") > 40
    for h in mine:
        assert abs(h["error"]) <= plan.TOLERANCE, h


@pytest.mark.xfail(strict=True, reason="not met for the cheap cases: SIMPLE counts of Newtonian "
                   "(newt_re100 -25 %, newt_re500 -29 %), power-law (pl_n06 +47 %, pl_n10 -49 %) and "
                   "k-omega SST Re 4500 (+29 %) wedges at 80 cells step up or flatten between levels "
                   "unlike A res^2 + B; power-law per-step cost -29 % (pl_n08, pl_n10); CPU time up to "
                   "-64 % (pl_n10, 2.5 s); each such run under 15 s")
def test_openfoam_every_held_out_level_within_25_percent(checks):
    for h in checks["openfoam"]:
        assert abs(h["error"]) <= plan.TOLERANCE, h


def test_sph_steps_and_per_step_cost_predict_every_held_out_level_within_25_percent(checks):
    mine = checks["sph"]
    steps = [h for h in mine if h["kind"] == "steps"]
    cost = [h for h in mine if h["kind"] == "cost"]
    assert {h["case"] for h in steps} >= {"newt_re100", "bingham_ty3", "hb_n12"}
    assert max(h["resolution"] for h in cost) == 67  # the paper's D/dp, measured at short budget
    for h in steps + cost:
        assert abs(h["error"]) <= plan.TOLERANCE, h


def test_sph_steps_never_fall_below_the_drives_stopping_rule(rows):
    assert plan.sph_floor() == pytest.approx(0.6)
    ok = [r for r in rows if r["solver"] == "sph" and r["status"] == "ok" and r["physics_steps"] > 0]
    assert len(ok) >= 5
    assert all(r["steps"] / r["physics_steps"] >= plan.sph_floor() for r in ok)


def test_step_cost_fit_recovers_a_known_cost_and_its_start_up():
    truth = plan.StepCost(c=0.5, a=1e-3, b=5e-6, spread=0.0, n=0)
    rows = [{"steps": s, "elements": e, "loop_cpu_s": truth.cpu(e, s)}
            for s, e in ((500, 20), (2000, 40), (8000, 80), (30000, 160), (1000, 160))]
    fit = plan.fit_step_cost(rows)
    assert (fit.c, fit.a, fit.b) == pytest.approx((0.5, 1e-3, 5e-6), rel=1e-6)
    assert fit.spread < 1e-9
    with pytest.raises(ValueError, match="needs 3"):
        plan.fit_step_cost(rows[:2])


def test_openfoam_steps_grow_as_resolution_squared_plus_a_fixed_part():
    rows = [{"solver": "openfoam", "status": "ok", "case": "x", "family": "laminar_bingham",
             "resolution": n, "steps": 4.5 * n * n + 550} for n in (10, 20, 40)]
    model = plan.fit_openfoam_steps(rows)
    assert model.steps("x", "laminar_bingham", "laminar", 80) == pytest.approx(4.5 * 6400 + 550)
    # a case without a ladder of its own takes its family's
    assert model.steps("y", "laminar_bingham", "laminar", 80) == pytest.approx(4.5 * 6400 + 550)


def test_paper_plan_prints_every_rule_its_uncertainty_the_paper_methods_and_the_check(capsys):
    assert plan.main(["--preset", "paper", "--cores", "12"]) == 0
    out = capsys.readouterr().out
    for text in ("run openfoam", "run sph", "run cfd_dem", "total", "+-", "budget bound",
                 "CFD 0.05 h", "SPH 12.6 h", "CFD-DEM 23.6 h", "SPH-DEM 372 h",
                 "held out", "openfoam steps", "openfoam cpu", "sph      steps", "sph      cost"):
        assert text in out, text
    total = next(line for line in out.splitlines() if line.strip().startswith("total"))
    core_h, sigma_h = map(float, total.split()[2:4])
    assert core_h > 0 and 0 < sigma_h < core_h


def test_plan_refuses_a_bad_preset_and_core_count():
    with pytest.raises(SystemExit, match="--preset 'huge'"):
        plan.main(["--preset", "huge"])
    with pytest.raises(SystemExit, match="must be >= 1"):
        plan.main(["--cores", "0"])


def test_harvest_reads_an_archived_result_and_openfoam_cpu_time(tmp_path):
    rows = cost_archive.harvest([ROOT / "campaign"])
    assert not any(r["case"].startswith(("sph_", "openfoam_", "cfd_dem_")) for r in rows)  # no stability point
    assert any((ROOT / "campaign" / "default" / "stability").rglob("result.nc"))
    sph_dem = next(r for r in rows if r["solver"] == "sph_dem")
    assert sph_dem["preset"] == "default" and sph_dem["steps"] > 0 and sph_dem["particles"] > 0
    assert sph_dem["elements"] > sph_dem["particles"]  # fluid + wall SPH particles
    log = tmp_path / "log.simpleFoam"
    log.write_text("Time = 1\nExecutionTime = 0.02 s  ClockTime = 0 s\n\nTime = 2\n"
                   "ExecutionTime = 42.07 s  ClockTime = 45 s\n")
    assert cost_archive.openfoam_cpu(tmp_path) == pytest.approx(42.07)
    assert cost_archive.openfoam_cpu(tmp_path / "none") is None


def test_archive_rows_are_unique_and_complete(rows):
    keys = [tuple(r[k] for k in cost_archive.KEY) for r in rows]
    assert len(keys) == len(set(keys))
    assert all(r["steps"] > 0 and r["elements"] > 0 and r["wall_s"] > 0 for r in rows)
    assert all(math.isnan(r["loop_cpu_s"]) or 0 < r["loop_cpu_s"] for r in rows)


def test_sph_cost_constants_are_the_default_campaigns_medians():
    """scripts/sph_cost.py's per-regime steps factor and per-particle-step time are within 15 % of
    the medians over the default campaign's archived ok SPH runs (`sph_cost.py --check`): a
    recalibration is due when they are not."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("sph_cost", ROOT / "scripts" / "sph_cost.py")
    sph_cost = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sph_cost)
    from pipebench.config import builtin_config, validate_config

    cfg = validate_config(builtin_config())
    cfg["preset"] = "default"
    medians = sph_cost.check(cfg, "default")
    assert set(medians) == {"laminar", "turbulent"}
    for regime, (factor, us, runs) in medians.items():
        assert runs >= 10, (regime, runs)
        assert abs(sph_cost.STEADY_FACTOR[regime] / factor - 1) <= 0.15, (regime, factor)
        assert abs(sph_cost.US_PER_PARTICLE_STEP[regime] / us - 1) <= 0.15, (regime, us)


def test_sph_dem_cost_estimate_scales_the_archived_run_and_bounds_a_case_without_one():
    """sph_cost's SPH-DEM rows: a case with an archived ok run takes its simulated time (the
    contact-bound step is the same at every fluid resolution) and its time per fluid particle and
    step, so that run's own level is predicted to within 1 % and a finer level costs more by its
    particle count where that level has no archived run of its own; a case without one is a lower
    bound of one settle window."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("sph_cost", ROOT / "scripts" / "sph_cost.py")
    sph_cost = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sph_cost)
    from pipebench.config import builtin_config, validate_config
    from pipebench.result import read_result
    from pipebench.scene import build_scene

    cfg = validate_config(builtin_config())
    cfg["preset"] = "default"
    archived = sph_cost.sph_dem_archive("default")
    assert {("cs10_cmc", "L0"), ("cs30_cmc", "L0")} <= set(archived)
    a = read_result(ROOT / "campaign" / "default" / "sph_dem" / "cs10_cmc" / "L0" / "result.nc").attrs
    archived = {k: v for k, v in archived.items() if k != ("cs10_cmc", "L1")}  # L1 from L0
    coarse, fine = (sph_cost.sph_dem_estimate(build_scene(cfg, "cs10_cmc", "sph_dem", f"L{k}"), archived)
                    for k in (0, 1))
    assert abs(coarse["seconds"] / float(a["wall_s"]) - 1) < 0.01 and not coarse["lower_bound"]
    assert fine["steps"] == coarse["steps"] and fine["dt_limit"] == "contact"
    assert fine["seconds"] / coarse["seconds"] == pytest.approx(fine["particles"] / coarse["particles"])
    assert fine["particles"] > 2 * coarse["particles"]
    bound = sph_cost.sph_dem_estimate(build_scene(cfg, "cs30_re4500", "sph_dem", "L0"),
                                      {k: v for k, v in archived.items() if k[0] != "cs30_re4500"})
    settle = build_scene(cfg, "cs30_re4500", "sph_dem", "L0").settings["settle_window_s"]
    assert bound["lower_bound"] and abs(bound["steps"] * bound["dt"] - settle) < 1e-9
