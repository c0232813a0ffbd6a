"""SPH schemes as part of a run's identity: a regime's further `schemes` run as `sph@scheme`,
with their own settings, path, hash and rows; adding one leaves the regime's own runs current."""

import csv
import json
import os
import subprocess
import sys

import pytest
import yaml

from pipebench import campaign
from pipebench.config import builtin_config, regime_settings, run_keys, validate_config
from pipebench.provenance import stale_reason
from pipebench.result import base_attrs, make_result, read_result, write_atomic
from pipebench.scene import build_scene

from pathlib import Path

from conftest import ROOT


def smoke_config(**paper):
    cfg = builtin_config()
    cfg["preset"] = "smoke"
    cfg["presets"]["smoke"]["sph"]["laminar"]["schemes"]["paper"].update(paper)
    return validate_config(cfg)


def test_a_further_scheme_is_its_own_run_with_its_own_settings():
    cfg = smoke_config()
    assert run_keys(cfg, "sph", "laminar_newtonian") == ["sph", "sph@paper"]
    assert run_keys(cfg, "sph", "turbulent_newtonian") == ["sph"]
    assert run_keys(cfg, "openfoam", "laminar_newtonian") == ["openfoam"]
    own, paper = (build_scene(cfg, "newt_re20", key, "L0") for key in ("sph", "sph@paper"))
    assert (own.solver, own.scheme, own.run_key) == ("sph", "edac", "sph")
    assert (paper.solver, paper.scheme, paper.run_key) == ("sph", "paper", "sph@paper")
    assert paper.settings["budget_s"] == 20 and paper.settings["cases"] == ["newt_re20"]
    assert paper.settings["axial_spacings"] == own.settings["axial_spacings"] == 4
    assert "schemes" not in own.settings and "schemes" not in paper.settings
    assert paper.config_hash != own.config_hash
    with pytest.raises(KeyError, match="beyond the ladder"):
        build_scene(cfg, "newt_re20", "sph@paper", "L1")  # its ladder is [10]
    assert regime_settings(cfg, "sph@edac", "laminar_newtonian") is None
    # adding a scheme leaves the regime's own runs current: their hash has no `schemes`
    bare = builtin_config()
    bare["preset"] = "smoke"
    del bare["presets"]["smoke"]["sph"]["laminar"]["schemes"]
    assert build_scene(bare, "newt_re20", "sph", "L0").config_hash == own.config_hash
    assert build_scene(cfg, "newt_re20", "openfoam", "L0").scheme == ""


def test_provenance_judges_each_scheme_against_its_own_settings():
    cfg = smoke_config()
    paper = base_attrs(build_scene(cfg, "newt_re20", "sph@paper", "L0"))
    own = base_attrs(build_scene(cfg, "newt_re20", "sph", "L0"))
    assert (paper["scheme"], paper["run_key"]) == ("paper", "sph@paper")
    assert stale_reason(cfg, paper) == "" and stale_reason(cfg, own) == ""
    changed = smoke_config(axial_spacings=5)
    assert stale_reason(changed, paper) == "changed settings.axial_spacings: 4 -> 5"
    assert stale_reason(changed, own) == ""
    # a result written before run keys ran the regime's own scheme
    legacy = {k: v for k, v in own.items() if k != "run_key"}
    assert stale_reason(cfg, legacy) == ""
    gone = builtin_config()
    gone["preset"] = "smoke"
    del gone["presets"]["smoke"]["sph"]["laminar"]["schemes"]
    assert "no longer in the preset" in stale_reason(gone, paper)


def test_campaign_archives_and_restores_each_scheme_and_the_sph_dem_archive(tmp_path):
    cfg = smoke_config()
    results, store = tmp_path / "results", tmp_path / "campaign"
    for key in ("sph", "sph@paper"):
        ds = make_result(dict(base_attrs(build_scene(cfg, "newt_re20", key, "L0")),
                              status="failed", reason="written by the test: no solver run"))
        write_atomic(ds, results / "runs" / "smoke" / key / "newt_re20" / "L0" / "result.nc")
    manifests = campaign.archive("smoke", results, store)
    assert sorted((m["solver"], m["scheme"], m["run_key"]) for m in manifests) == [
        ("sph", "edac", "sph"), ("sph", "paper", "sph@paper")]
    index = list(csv.DictReader(open(store / "smoke" / "index.csv")))
    assert sorted(r["scheme"] for r in index) == ["edac", "paper"]
    fresh = tmp_path / "fresh"
    restored, kept, stale = campaign.restore("smoke", cfg, fresh, store)
    assert sorted(restored) == ["sph/newt_re20/L0", "sph@paper/newt_re20/L0"] and not stale
    back = read_result(fresh / "runs" / "smoke" / "sph@paper" / "newt_re20" / "L0" / "result.nc")
    assert back.attrs["scheme"] == "paper"
    _, _, stale = campaign.restore("smoke", smoke_config(axial_spacings=5), tmp_path / "other", store)
    assert stale == [("sph@paper/newt_re20/L0", "changed settings.axial_spacings: 4 -> 5")]
    # the repository's archive restores whole, its SPH-DEM runs among them, but for runs made
    # under settings that changed since, each listed with the field that changed
    restored, _, stale = campaign.restore("default", campaign.workflow_config("default"),
                                          tmp_path / "default", ROOT / "campaign")
    assert any(r.startswith("sph_dem/") for r in restored)
    assert all(reason.startswith(("changed settings.", "changed method.")) for _, reason in stale), stale
    assert len(restored) + len(stale) == len(campaign.run_dirs(ROOT / "campaign" / "default"))


# make smoke runs both schemes of newt_re20 (checked by the smoke_outputs test below)
@pytest.mark.slow
@pytest.mark.solver
def test_two_schemes_of_one_case_run_to_two_places_and_both_rows(tmp_path):
    """Real SPH runs through `snakemake custom`: the regime's edac and the paper's WCSPH of one
    case (D/dp 10, 6 s budgets), each under its own path, each a row and a caption line; a
    further scheme runs a --configfile case only where its `cases` name it."""
    extra = tmp_path / "extra.yaml"
    extra.write_text(yaml.safe_dump({
        "cases": {"two_schemes": {"family": "laminar_newtonian", "fluid": {"rho": 1000, "mu": 1.0e-3},
                                  "U": 0.0005, "solvers": ["sph"]}},
        "presets": {"smoke": {"sph": {"laminar": {"ladder": [10], "budget_s": 6, "schemes": {
            "paper": {"ladder": [10], "budget_s": 6, "cases": ["two_schemes"]}}}}}}}))
    done = subprocess.run([sys.executable, "-m", "snakemake", "custom", "--configfile", str(extra),
                           "--config", "preset=smoke", "--cores", "2", "--snakefile",
                           str(ROOT / "Snakefile"), "--directory", str(tmp_path)],
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    runs = tmp_path / "results" / "runs" / "smoke"
    for key, scheme in (("sph", "edac"), ("sph@paper", "paper")):
        a = read_result(runs / key / "two_schemes" / "L0" / "result.nc").attrs
        assert (a["solver"], a["scheme"], a["run_key"]) == ("sph", scheme, key)
        assert a["status"] in ("ok", "over_budget") and a["n_steps"] > 0, a["reason"]
        control = json.loads((runs / key / "two_schemes" / "L0" / "case" / "control.json").read_text())
        assert control["scheme"] == scheme  # the solver input ran the scheme the path names
    tables = tmp_path / "results" / "tables"
    rows = list(csv.DictReader(open(tables / "custom.csv")))
    assert sorted((r["solver"], r["scheme"], r["level"], r["stale"]) for r in rows) == [
        ("sph", "edac", "L0", ""), ("sph", "paper", "L0", "")]
    conv = list(csv.DictReader(open(tables / "convergence_custom.csv")))
    # convergence per scheme: one ladder each, never both schemes on one
    assert sorted((r["solver"], r["scheme"], r["case"]) for r in conv) == [
        ("sph", "edac", "two_schemes"), ("sph", "paper", "two_schemes")]
    caption = (tmp_path / "results" / "report" / "captions" / "custom.rst").read_text()
    assert "sph (edac)" in caption and "sph (paper)" in caption


RESULTS = Path(os.environ.get("PIPEBENCH_RESULTS", ROOT / "results"))  # where make smoke wrote


@pytest.mark.smoke_outputs
def test_make_smoke_ran_both_schemes_of_newt_re20_into_fig06():
    """The smoke preset runs newt_re20 at D/dp 10 with edac (solver sph) and the paper's WCSPH
    (sph@paper): two result paths, each with its scheme, and two Fig 6 rows (make test runs this
    after make smoke)."""
    table = RESULTS / "tables" / "fig06.csv"
    if not table.exists():
        if os.environ.get("PIPEBENCH_REQUIRE_REPORT"):
            pytest.fail(f"{table} is missing: make smoke did not write it")
        pytest.skip("no smoke Fig 6 table: run make smoke first")
    for key, scheme in (("sph", "edac"), ("sph@paper", "paper")):
        a = read_result(RESULTS / "runs" / "smoke" / key / "newt_re20" / "L0" / "result.nc").attrs
        assert (a["solver"], a["scheme"], a["run_key"]) == ("sph", scheme, key)
        assert a["status"] in ("ok", "over_budget") and a["n_steps"] > 0, a["reason"]
    with open(table) as fh:
        rows = [r for r in csv.DictReader(fh)
                if (r["case"], r["solver"], r["level"]) == ("newt_re20", "sph", "L0")]
    assert sorted(r["scheme"] for r in rows) == ["edac", "paper"]
