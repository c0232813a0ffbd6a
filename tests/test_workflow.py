"""The Snakemake path end to end: a case added by --configfile runs like a built-in one."""

import csv
import shutil
import subprocess
import sys

import pytest
import yaml

from conftest import ROOT

pytestmark = pytest.mark.solver

SPH_BUDGET_S = 12


def run_custom(tmp_path, name, U, *config):
    """`snakemake custom` in tmp_path for one laminar water case listing openfoam and sph."""
    extra = tmp_path / "extra.yaml"
    # the SPH budget is cut to what the assertions need: a few sampled steps, not a steady state
    extra.write_text(yaml.safe_dump({"cases": {name: {
        "family": "laminar_newtonian", "fluid": {"rho": 1000, "mu": 1.0e-3},
        "U": U, "solvers": ["openfoam", "sph"]}},
        "presets": {"smoke": {"sph": {"laminar": {"budget_s": SPH_BUDGET_S}}}}}))
    done = subprocess.run([sys.executable, "-m", "snakemake", "custom", "--configfile", str(extra),
                           "--config", "preset=smoke", *config, "--cores", "2", "--snakefile",
                           str(ROOT / "Snakefile"), "--directory", str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]


def test_custom_case_from_configfile_runs_through_the_same_path(tmp_path):
    run_custom(tmp_path, "water_re50", 0.00125)
    rows = list(csv.DictReader(open(tmp_path / "results" / "tables" / "custom.csv")))
    of = [r for r in rows if r["solver"] == "openfoam"]
    assert [r["level"] for r in of] == ["L0", "L1", "L2"]
    assert all(r["status"] == "ok" for r in of)
    errors = [float(r["rms_error"]) for r in of]
    assert errors[0] > errors[1] > errors[2] and errors[2] < 0.005
    # SPH runs through the same path; at the smoke budget (30 s) it may end over_budget
    sph = [r for r in rows if r["solver"] == "sph"]
    assert [r["level"] for r in sph] == ["L0", "L1"]
    assert all(r["status"] in ("ok", "over_budget") for r in sph), sph
    # the table reports each SPH run's step, compressibility and particle-scale shear
    assert [float(r["particle_reynolds"]) for r in sph] == pytest.approx([50 / 10, 50 / 15], rel=1e-4)
    assert all(r["dt_limit"] == "acoustic" and 0 < float(r["density_variation_max"]) < 0.01 for r in sph)
    assert all(0 < float(r["cross_velocity_rms"]) < 0.3 for r in sph)
    assert all(r["particle_reynolds"] == "" for r in of)
    assert (tmp_path / "results" / "figures" / "custom.png").stat().st_size > 1000
    # the added case gets its order of convergence and GCI like the built-in families
    conv = {r["solver"]: r for r in csv.DictReader(open(tmp_path / "results" / "tables" / "convergence_custom.csv"))}
    assert conv["openfoam"]["case"] == "water_re50" and conv["openfoam"]["n_levels"] == "3"
    assert float(conv["openfoam"]["order_of_error"]) > 1.0


def test_solvers_to_run_leaves_the_others_as_not_run_rows(tmp_path):
    run_custom(tmp_path, "water_re40", 0.001, "solvers_to_run=[openfoam]")
    rows = list(csv.DictReader(open(tmp_path / "results" / "tables" / "custom.csv")))
    assert {r["status"] for r in rows if r["solver"] == "openfoam"} == {"ok"}
    sph = [r for r in rows if r["solver"] == "sph"]
    assert len(sph) == 1 and sph[0]["status"] == "not_run" and "solvers_to_run" in sph[0]["reason"]
    assert (tmp_path / "results" / "runs" / "smoke" / "openfoam").is_dir()
    assert not (tmp_path / "results" / "runs" / "smoke" / "sph").exists()
    # archived_only builds from the runs present alone: the SPH runs stay unrun, each a not_run
    # row naming the command, and the OpenFOAM rows are the same runs
    for made in ("tables", "figures"):
        shutil.rmtree(tmp_path / "results" / made)
    run_custom(tmp_path, "water_re40", 0.001, "archived_only=True")
    again = list(csv.DictReader(open(tmp_path / "results" / "tables" / "custom.csv")))
    assert [r for r in again if r["solver"] == "openfoam"] == [r for r in rows if r["solver"] == "openfoam"]
    (sph,) = [r for r in again if r["solver"] == "sph"]
    assert sph["status"] == "not_run" and "archived_only" in sph["reason"]
    assert "snakemake results/runs/smoke/sph/water_re40/L0/result.nc" in sph["reason"]
    assert not (tmp_path / "results" / "runs" / "smoke" / "sph").exists()
