"""Campaign archive and restore on real smoke-size OpenFOAM runs: a restored campaign leaves
Snakemake no run job, and a case whose U changed is stale, listed and not restored; a restored
particle-laden run gets its packing back, so that its unrestored sibling reruns nothing else."""

import json
import shutil
import subprocess
import sys

import pytest
import yaml

from conftest import ROOT

pytestmark = pytest.mark.solver

CASES = {"arch_a": 0.00125, "arch_b": 0.001}


def write_cases(path, regime=None, **U):
    """Laminar water cases for OpenFOAM on a two-level smoke ladder (8 and 16 cells: seconds);
    regime: more settings of the smoke preset's OpenFOAM laminar regime."""
    path.write_text(yaml.safe_dump({"cases": {name: {
        "family": "laminar_newtonian", "fluid": {"rho": 1000, "mu": 1.0e-3}, "U": u,
        "solvers": ["openfoam"]} for name, u in U.items()},
        "presets": {"smoke": {"openfoam": {"laminar": {"ladder": [8, 16], **(regime or {})}}}}}))
    return path


def snakemake(tmp_path, configfile, *args, targets=("custom",)):
    done = subprocess.run([sys.executable, "-m", "snakemake", *targets, "--configfile",
                           str(configfile), "--config", "preset=smoke", "--cores", "2",
                           "--snakefile", str(ROOT / "Snakefile"), "--directory", str(tmp_path),
                           *args], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout + done.stderr


def campaign(tmp_path, *args):
    done = subprocess.run([sys.executable, "-m", "pipebench.campaign", *args],
                          capture_output=True, text=True, cwd=tmp_path,
                          env={"PYTHONPATH": str(ROOT), "PATH": "/usr/bin:/bin"})
    assert done.returncode == 0, done.stderr[-3000:]
    return done.stdout


def run_jobs(dry_run_output):
    """The (case, level) of every solver run job a dry run lists."""
    return sorted(line.split("/")[4:6] for line in dry_run_output.splitlines()
                  if line.strip().startswith("output: results/runs/"))


def test_archive_restore_round_trip_and_stale_case(tmp_path):
    same = write_cases(tmp_path / "cases.yaml", **CASES)
    # the run jobs only: the archive keeps runs, and the tables are rebuilt after a restore anyway
    snakemake(tmp_path, same, targets=[f"results/runs/smoke/openfoam/{case}/{level}/result.nc"
                                       for case in CASES for level in ("L0", "L1")])
    out = campaign(tmp_path, "archive", "--preset", "smoke")
    assert out.startswith("archived 4 runs of preset 'smoke'")
    run = tmp_path / "campaign" / "smoke" / "openfoam" / "arch_a" / "L1"
    manifest = json.loads((run / "manifest.json").read_text())
    assert manifest["status"] == "ok" and len(manifest["config_hash"]) == 16
    assert manifest["wall_s"] > 0 and manifest["git_commit"] and manifest["date"]
    assert (run / "logs" / "log.simpleFoam.tail").stat().st_size > 0
    assert not (run / "case").exists()
    assert len((tmp_path / "campaign" / "smoke" / "index.csv").read_text().splitlines()) == 5
    # a raised budget and a third level change no answer: Snakemake, which holds the runs'
    # records, reruns none of them, and none is stale
    roomier = write_cases(tmp_path / "roomier.yaml", {"budget_s": 500, "ladder": [8, 16, 32]}, **CASES)
    assert [job for job in run_jobs(snakemake(tmp_path, roomier, "--dry-run")) if job[1] != "L2"] == []
    assert campaign(tmp_path, "stale", "--preset", "smoke", "--configfile", str(roomier)).startswith("0 stale")

    # a fresh machine: no results, no Snakemake records
    shutil.rmtree(tmp_path / "results")
    shutil.rmtree(tmp_path / ".snakemake")
    out = campaign(tmp_path, "restore", "--preset", "smoke", "--configfile", str(same))
    assert "restored 4 runs" in out and "0 stale" in out
    dry = snakemake(tmp_path, same, "--dry-run")
    assert run_jobs(dry) == [] and "rule figure:" in dry  # tables rebuild, no solver runs

    # one case's U changed: its archived runs are stale, the other case's restore
    shutil.rmtree(tmp_path / "results")
    changed = write_cases(tmp_path / "changed.yaml", arch_a=0.0015, arch_b=CASES["arch_b"])
    out = campaign(tmp_path, "restore", "--preset", "smoke", "--configfile", str(changed))
    assert "restored 2 runs" in out and "2 stale" in out
    assert "stale openfoam/arch_a/L0: changed case.U: 0.00125 -> 0.0015" in out
    assert run_jobs(snakemake(tmp_path, changed, "--dry-run")) == [
        ["arch_a", "L0"], ["arch_a", "L1"]]

    # restored under the old U, then judged under the new one: `stale` lists arch_a's runs and,
    # with --delete, removes them, so that the workflow runs them again
    campaign(tmp_path, "restore", "--preset", "smoke", "--configfile", str(same))
    assert run_jobs(snakemake(tmp_path, changed, "--dry-run")) == []  # restored: no record to rerun by
    out = campaign(tmp_path, "stale", "--preset", "smoke", "--configfile", str(changed), "--delete")
    assert out.startswith("2 stale results") and "stale openfoam/arch_a/L1: changed case.U" in out
    assert run_jobs(snakemake(tmp_path, changed, "--dry-run")) == [["arch_a", "L0"], ["arch_a", "L1"]]


def test_stability_point_round_trip_and_a_changed_point_is_stale(tmp_path):
    target = "results/runs/smoke/stability/openfoam/openfoam_n04/L0/result.nc"

    def snake(*args):
        done = subprocess.run([sys.executable, "-m", "snakemake", target, "--config", "preset=smoke",
                               "--cores", "1", "--snakefile", str(ROOT / "Snakefile"),
                               "--directory", str(tmp_path), *args],
                              capture_output=True, text=True, cwd=tmp_path)
        assert done.returncode == 0, done.stderr[-3000:]
        return done.stdout + done.stderr

    snake()
    out = campaign(tmp_path, "archive", "--preset", "smoke")
    assert out.startswith("archived 1 runs")
    kept = tmp_path / "campaign" / "smoke" / "stability" / "openfoam" / "openfoam_n04" / "L0"
    assert json.loads((kept / "manifest.json").read_text())["path"] == "stability/openfoam/openfoam_n04/L0"
    index = (tmp_path / "campaign" / "smoke" / "index.csv").read_text().splitlines()
    assert len(index) == 2 and index[1].startswith("stability/openfoam/openfoam_n04/L0,")

    shutil.rmtree(tmp_path / "results")
    shutil.rmtree(tmp_path / ".snakemake")
    assert "restored 1 runs" in campaign(tmp_path, "restore", "--preset", "smoke")
    assert "Nothing to be done" in snake("--dry-run")  # no stability_run job

    # the point's value changed in a configfile: judged against the point's own config, stale
    shutil.rmtree(tmp_path / "results")
    changed = tmp_path / "changed.yaml"
    changed.write_text(yaml.safe_dump({"stability": {"smoke": {"points": {"openfoam_n04": {
        "solver": "openfoam", "case": "pl_n06", "parameter": "n", "value": 0.45}}}}}))
    out = campaign(tmp_path, "restore", "--preset", "smoke", "--configfile", str(changed))
    assert "restored 0 runs" in out and "1 stale" in out
    assert "stale stability/openfoam/openfoam_n04/L0: changed case" in out and "0.45" in out


@pytest.mark.slow  # a YADE packing and a dry run (10 s of CPU) for `make restore`, which CI never runs
@pytest.mark.yade
def test_a_restored_particle_run_gets_its_packing_and_is_not_rerun(tmp_path, config):
    """The cfd_dem run of cs10_cmc restored, its sph_dem sibling not: the workflow makes the
    sibling's packing only if it is missing, which would rerun the restored run sharing it."""
    import numpy as np

    from pipebench.pipeline import run_inputs
    from pipebench.result import make_result, base_attrs, write_atomic
    from pipebench.scene import build_scene
    from solver_adapters.yade.packing import load_packing

    run = tmp_path / "results" / "runs" / "smoke" / "cfd_dem" / "cs10_cmc" / "L0"
    write_atomic(make_result(dict(base_attrs(build_scene(config, "cs10_cmc", "cfd_dem", "L0")),
                                  status="ok")), run / "result.nc")
    out = campaign(tmp_path, "archive", "--preset", "smoke")
    assert out.startswith("archived 1 runs")
    shutil.rmtree(tmp_path / "results")
    # an archive without the run's packing: restore makes it (YADE, the run's seed)
    out = campaign(tmp_path, "restore", "--preset", "smoke")
    assert "restored 1 runs" in out
    packing = tmp_path / run_inputs(config, "cfd_dem", "cs10_cmc", "L0")["packing"]
    assert run_inputs(config, "sph_dem", "cs10_cmc", "L0")["packing"] == str(packing.relative_to(tmp_path))
    made = load_packing(packing)
    assert made.attrs["status"] == "ok" and made.sizes["particle"] == 75

    targets = [f"results/runs/smoke/{s}/cs10_cmc/L0/result.nc" for s in ("cfd_dem", "sph_dem")]
    done = subprocess.run([sys.executable, "-m", "snakemake", *targets, "-n", "--config", "preset=smoke",
                           "--cores", "1", "--snakefile", str(ROOT / "Snakefile"), "--directory",
                           str(tmp_path)], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    jobs = [line.split(": ", 1)[1] for line in (done.stdout + done.stderr).splitlines()
            if line.startswith("    output: ")]
    assert jobs == [targets[1]]  # the sph_dem run only: no packing job, no rerun of cfd_dem

    # a run that keeps its packing has it archived, and restored as it was
    (run / "packing").mkdir(parents=True)
    shutil.copyfile(packing, run / "packing" / "packing.nc")
    campaign(tmp_path, "archive", "--preset", "smoke")
    shutil.rmtree(tmp_path / "results")
    assert "restored 1 runs" in campaign(tmp_path, "restore", "--preset", "smoke")
    assert packing.read_bytes() == (tmp_path / "campaign" / "smoke" / "cfd_dem" / "cs10_cmc" / "L0"
                                    / "packing.nc").read_bytes()
    assert np.array_equal(load_packing(packing)["x"].values, made["x"].values)


def test_a_rerun_replaces_the_archived_run_and_none_of_its_old_logs_stay(tmp_path):
    """The second archive of one run path keeps only the new run's files: a log the new run
    does not have (and the rule log) are gone, the result is the new one. No solver runs."""
    from pipebench.campaign import archive, workflow_config
    from pipebench.result import base_attrs, make_result, read_result, write_atomic
    from pipebench.scene import build_scene

    scene = build_scene(workflow_config("default"), "newt_re20", "sph", "L0")
    run = tmp_path / "results" / "runs" / "default" / "sph" / "newt_re20" / "L0"
    for wall_s, log in ((11.0, "log.old"), (22.0, "log.new")):
        shutil.rmtree(run, ignore_errors=True)
        run.mkdir(parents=True)
        (run / log).write_text(f"{log}\n")
        write_atomic(make_result(dict(base_attrs(scene), status="ok", reason="", wall_s=wall_s)),
                     run / "result.nc")
        rule_log = tmp_path / "results" / "logs" / "runs" / "default" / "sph" / "newt_re20" / "L0.log"
        if log == "log.old":
            rule_log.parent.mkdir(parents=True)
            rule_log.write_text("old rule log\n")
        else:
            rule_log.unlink()
        archive("default", tmp_path / "results", tmp_path / "campaign")
    kept = tmp_path / "campaign" / "default" / "sph" / "newt_re20" / "L0"
    assert sorted(p.name for p in (kept / "logs").iterdir()) == ["log.new.tail"]
    assert not (kept / "run.log").exists()
    assert read_result(kept / "result.nc").attrs["wall_s"] == 22.0


def test_archiving_a_restored_run_again_keeps_its_archived_logs_and_date(tmp_path):
    """archive, restore on a fresh results/, archive again: the restored run is left as archived
    (its log tail, date and commit stay; the restore has no log of its own), and is counted as
    unchanged. No solver runs."""
    from pipebench.campaign import archive, restore, workflow_config
    from pipebench.result import base_attrs, make_result, write_atomic
    from pipebench.scene import build_scene

    config = workflow_config("default")
    scene = build_scene(config, "newt_re20", "sph", "L0")
    run = tmp_path / "results" / "runs" / "default" / "sph" / "newt_re20" / "L0"
    run.mkdir(parents=True)
    (run / "log.lammps").write_text("the solver's log\n")
    write_atomic(make_result(dict(base_attrs(scene), status="ok", reason="", wall_s=5.0)), run / "result.nc")
    archive("default", tmp_path / "results", tmp_path / "campaign")
    kept = tmp_path / "campaign" / "default" / "sph" / "newt_re20" / "L0"
    before = {p.relative_to(kept): p.read_bytes() for p in kept.rglob("*") if p.is_file()}
    assert (kept / "logs" / "log.lammps.tail").exists()

    shutil.rmtree(tmp_path / "results")
    restored, _, stale = restore("default", config, tmp_path / "results", tmp_path / "campaign")
    assert restored == ["sph/newt_re20/L0"] and stale == []
    unchanged = []
    assert archive("default", tmp_path / "results", tmp_path / "campaign", unchanged=unchanged) == []
    assert unchanged == ["sph/newt_re20/L0"]
    after = {p.relative_to(kept): p.read_bytes() for p in kept.rglob("*") if p.is_file()}
    assert after == before


def test_archiving_an_archived_run_again_at_a_later_commit_changes_nothing(tmp_path, monkeypatch):
    """archive twice from the same results/, the second time at another commit: the run is
    counted as unchanged and no archived file changes (no manifest churn). No solver runs."""
    import pipebench.campaign as campaign
    from pipebench.result import base_attrs, make_result, write_atomic
    from pipebench.scene import build_scene

    scene = build_scene(campaign.workflow_config("default"), "newt_re20", "sph", "L0")
    run = tmp_path / "results" / "runs" / "default" / "sph" / "newt_re20" / "L0"
    run.mkdir(parents=True)
    (run / "log.lammps").write_text("the solver's log\n")
    write_atomic(make_result(dict(base_attrs(scene), status="ok", reason="", wall_s=5.0)), run / "result.nc")
    assert len(campaign.archive("default", tmp_path / "results", tmp_path / "campaign")) == 1
    kept = tmp_path / "campaign" / "default"
    before = {p.relative_to(kept): p.read_bytes() for p in kept.rglob("*") if p.is_file()}
    monkeypatch.setattr(campaign, "git_commit", lambda: "a-later-commit")
    unchanged = []
    assert campaign.archive("default", tmp_path / "results", tmp_path / "campaign", unchanged=unchanged) == []
    assert unchanged == ["sph/newt_re20/L0"]
    assert {p.relative_to(kept): p.read_bytes() for p in kept.rglob("*") if p.is_file()} == before
