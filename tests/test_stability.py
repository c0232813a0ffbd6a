"""The stability map (SPEC section 6, `snakemake stability`): points are config data, the step
setting dt_factor reaches every time-stepped solver, and the smoke subset's deliberately unstable
points really end `unstable` with their reason (real runs, through the workflow's own rule)."""

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

from analysis.stability import COLUMNS, grid_columns, stability_figure, stability_rows, write_stability_table
from pipebench.config import builtin_config, stability_config, stability_points
from pipebench.scene import build_scene
from pipebench.status import OK, UNSTABLE
from solver_adapters import ADAPTERS

from conftest import ROOT

TIME_STEPPED = ("sph", "cfd_dem", "sph_dem")
# the cheapest smoke points that still cover every solver and hold each deliberately unstable one
CHEAP = ("openfoam_n04", "sph_dt2", "cfd_dem_e4k", "sph_dem_dt3")


def snakemake(tmp_path, *args, preset="smoke"):
    # targets first: --config takes every word after it
    done = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "2", "--directory",
                           str(tmp_path), "--snakefile", str(ROOT / "Snakefile"), *args,
                           "--config", f"preset={preset}"], capture_output=True, text=True, cwd=tmp_path)
    return done.returncode, done.stdout + done.stderr


def test_smoke_points_cover_every_solver_and_one_unstable_per_time_stepped_solver(config):
    points = stability_points(config, "smoke")
    assert {p["solver"] for p in points.values()} == set(ADAPTERS)
    for solver in TIME_STEPPED:
        assert any(p["solver"] == solver and p.get("expect") == UNSTABLE for p in points.values()), solver
    assert {p["solver"] for n, p in points.items() if n in CHEAP} == set(ADAPTERS)


def test_dt_factor_multiplies_the_bounds_step(config):
    from solver_adapters.dpmfoam.case_files import fluid_dt
    from solver_adapters.lammps.pipe import pipe_numbers

    cfg, solver, name, level = stability_config(config, "sph_dt2", "smoke")
    p = pipe_numbers(build_scene(cfg, name, solver, level))
    assert p.dt == pytest.approx(2.0 * min(p.dt_bounds.values()))
    cfg, solver, name, level = stability_config(config, "cfd_dem_dt1", "smoke")
    settings = build_scene(cfg, name, solver, level).settings
    assert fluid_dt(dict(settings, dt_factor=1.5)) == pytest.approx(1.5 * settings["dt"])


def test_point_case_and_settings(config):
    cfg, solver, name, level = stability_config(config, "cfd_dem_e4k", "smoke")
    scene = build_scene(cfg, name, solver, level)
    assert scene.settings["contact_E"] == 4.0e3 and scene.settings["max_chunks"] == 1
    assert cfg["cases"][name]["solvers"] == ["cfd_dem"] and "figure" not in cfg["cases"][name]
    assert scene.U == config["cases"]["cs30_re7800"]["U"]
    cfg, *_ = stability_config(config, "sph_re108000", "default")
    assert cfg["cases"]["sph_re108000"]["U"] == pytest.approx(2.7)


def test_points_run_serial_whatever_ranks_the_preset_sets(config):
    """The stability rule books one core: a preset's regime setting ranks does not reach a point."""
    cfg = dict(config, presets=dict(config["presets"]))
    cfg["presets"]["smoke"] = dict(cfg["presets"]["smoke"], sph={
        regime: dict(settings, ranks=2) for regime, settings in config["presets"]["smoke"]["sph"].items()})
    point = next(n for n, p in stability_points(cfg, "smoke").items() if p["solver"] == "sph")
    out, solver, name, level = stability_config(cfg, point, "smoke")
    assert "ranks" not in build_scene(out, name, solver, level).settings


def test_default_sweep_is_listed_by_a_dry_run(tmp_path):
    rc, out = snakemake(tmp_path, "stability", "-n", preset="default")
    assert rc == 0, out[-3000:]
    for name, point in stability_points(builtin_config(), "default").items():
        assert f"results/runs/default/stability/{point['solver']}/{name}/L0/result.nc" in out, name
    assert not (tmp_path / "results").exists()


def check_stability_table(table):
    """What the smoke subset's table must hold: every solver, a reason for every non-ok row, a
    bound for every run, and each deliberately unstable point unstable for its reason."""
    assert list(table[0]) == COLUMNS
    assert {r["solver"] for r in table} == set(ADAPTERS)
    for r in table:
        assert r["status"] == OK or r["reason"], r
        assert r["limiting_bound"], r
    unstable = {r["point"]: r for r in table if r["expected"] == UNSTABLE}
    assert set(unstable) == {"sph_dt2", "cfd_dem_e4k", "sph_dem_dt3"}
    assert all(r["status"] == UNSTABLE for r in unstable.values()), unstable
    assert "density variation" in unstable["sph_dt2"]["reason"]
    assert float(unstable["sph_dt2"]["dt"]) == pytest.approx(2 * float(unstable["sph_dt2"]["dt_limit"]), rel=1e-5)
    assert "density variation" in unstable["sph_dem_dt3"]["reason"]
    assert float(unstable["sph_dem_dt3"]["dt"]) == pytest.approx(3 * float(unstable["sph_dem_dt3"]["dt_limit"]), rel=1e-5)
    assert "overlap" in unstable["cfd_dem_e4k"]["reason"]
    assert float(unstable["cfd_dem_e4k"]["overlap_max_over_dp"]) > 0.05


RESULTS = Path(os.environ.get("PIPEBENCH_RESULTS", ROOT / "results"))  # where smoke wrote


@pytest.mark.smoke_outputs
def test_smoke_stability_map_of_make_smoke():
    """The table `make smoke` wrote (make test runs this after it)."""
    path = RESULTS / "tables" / "stability.csv"
    if not path.exists():
        if os.environ.get("PIPEBENCH_REQUIRE_REPORT"):
            pytest.fail(f"{path} is missing: make smoke did not write it")
        pytest.skip("no smoke stability table: run make smoke first")
    with open(path) as fh:
        check_stability_table(list(csv.DictReader(fh)))
    assert (RESULTS / "figures" / "stability.png").stat().st_size > 0


# the same points through the workflow's rule in a scratch directory (make smoke covers it in CI)
@pytest.mark.slow
@pytest.mark.solver
@pytest.mark.lammps
@pytest.mark.yade
def test_smoke_subset_runs_and_the_unstable_points_end_unstable(tmp_path, config):
    points = stability_points(config, "smoke")
    paths = {n: f"results/runs/smoke/stability/{points[n]['solver']}/{n}/L0/result.nc" for n in CHEAP}
    rc, out = snakemake(tmp_path, *paths.values())
    assert rc == 0, out[-3000:]
    rows = stability_rows(config, "smoke", {n: tmp_path / p for n, p in paths.items()})
    write_stability_table(rows, tmp_path / "stability.csv")
    stability_figure(rows, tmp_path / "stability.png")
    with open(tmp_path / "stability.csv") as fh:
        check_stability_table(list(csv.DictReader(fh)))
    assert (tmp_path / "stability.png").stat().st_size > 0


def test_the_map_orders_each_parameters_values_ascending():
    rows = [{"parameter": "dt_factor", "value": v} for v in (1.5, 2.0, 0.5, 1.0)]
    rows += [{"parameter": "hbp_m", "value": 100}, {"parameter": "dt_factor", "value": 1.5},
             {"parameter": "hbp_m", "value": 10}]
    assert grid_columns(rows) == ["dt_factor = 0.5", "dt_factor = 1", "dt_factor = 1.5", "dt_factor = 2",
                                  "hbp_m = 10", "hbp_m = 100"]
