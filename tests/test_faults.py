"""Faults with the real solvers at tiny size: a solver killed mid-run, a diverging run and a run
past its budget each end as a result.nc with its status word and reason, the solver log kept and
no temporary file left; a killed workflow resumes without recomputing its finished runs, leaves
no solver running, and a bad configfile loses no result; SIGTERM, SIGINT or SIGKILL to the
workflow ends its jobs and solvers at once; a full disk (a small tmpfs) leaves no result and no partial file
and the earlier files whole; a damaged result.nc is named with what is wrong by every reader."""

import contextlib
import errno
import json
import os
import re
import shutil
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import psutil
import pytest
import xarray as xr
import yaml

from conftest import ROOT
from pipebench import status
from pipebench.pipeline import run_case
from pipebench.result import UnreadableResult, read_result, write_atomic
from pipebench.tables import atomic_file, write_csv_atomic
from solver_adapters import openfoam

pytestmark = pytest.mark.solver


def case_processes(case_dir, match):
    """Live processes whose working directory is case_dir and whose command line matches."""
    found = []
    for proc in psutil.process_iter(["cwd", "cmdline"]):
        try:
            if proc.info["cwd"] == str(case_dir) and match(proc.info["cmdline"] or []):
                found.append(proc)
        except psutil.Error:
            pass
    return found


def wait_for(condition, timeout_s, what):
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        value = condition()
        if value:
            return value
        time.sleep(0.1)
    raise AssertionError(f"{what} did not happen within {timeout_s} s")


def in_background(config, solver, case, level, out):
    """run_case in a thread, as a workflow job runs it; returns the thread."""
    thread = threading.Thread(target=run_case, args=(config, solver, case, level, out), daemon=True)
    thread.start()
    return thread


def recorded(out, word, reason, logs):
    """The result at out says `word` with `reason` in its reason; its logs sit beside it; no
    temporary file is left anywhere under the run's folder."""
    ds = read_result(out)
    assert ds.attrs["status"] == word, ds.attrs["reason"]
    assert re.search(reason, ds.attrs["reason"]), ds.attrs["reason"]
    assert ds.sizes["section"] == 40
    for name in logs:
        assert (out.parent / name).stat().st_size > 0, name
    assert not [p for p in out.parent.rglob("*") if p.name.endswith(".part")]
    return ds


def is_app(name):
    return lambda argv: bool(argv) and os.path.basename(argv[0]) == name


def is_driver(argv):
    return "solver_adapters.lammps.drive" in argv


# ---------------------------------------------------------------- OpenFOAM


@pytest.mark.openfoam
def test_openfoam_solver_killed_mid_run_is_failed(config, tmp_path):
    out = tmp_path / "result.nc"
    job = in_background(config, "openfoam", "bingham_ty7", "L2", out)  # thousands of iterations
    case = tmp_path / "case"
    solver = wait_for(lambda: case_processes(case, is_app("simpleFoam")), 60, "simpleFoam start")[0]
    wait_for(lambda: (case / "log.simpleFoam").exists() and "Time = 20\n" in (case / "log.simpleFoam").read_text(),
             30, "20 iterations")
    os.kill(solver.pid, signal.SIGKILL)
    job.join(60)
    assert not job.is_alive()
    recorded(out, status.FAILED, "simpleFoam killed by SIGKILL", ["log.blockMesh", "log.simpleFoam"])


def diverging(relax_u):
    """openfoam.render with SIMPLE (not SIMPLEC) and U under-relaxed by relax_u: a setting that
    OpenFOAM accepts and that diverges (1.0) or overflows at once (1.9)."""
    real_render = openfoam.render

    def render(scene, case_dir):
        case = real_render(scene, case_dir)
        path = case / "system" / "fvSolution"
        text = path.read_text().replace("consistent yes;", "consistent no;")
        text, n = re.subn(r"(equations\s*\{\s*U )[^;]+;", rf"\g<1>{relax_u};", text)
        assert n == 1 and "consistent no;" in text
        path.write_text(text)
        return case

    return render


@pytest.mark.openfoam
@pytest.mark.parametrize("relax_u, reason", [
    ("1.0", r"diverged: a velocity of .* over 100 U"),  # grows without bound, never a NaN
    ("1.9", r"simpleFoam diverged: floating-point exception"),  # trapped by FOAM_SIGFPE
])
def test_openfoam_divergence_is_unstable(config, tmp_path, monkeypatch, relax_u, reason):
    monkeypatch.setattr(openfoam, "render", diverging(relax_u))
    out = tmp_path / "result.nc"
    ds = run_case(config, "openfoam", "newt_re20", "L0", out)
    recorded(out, status.UNSTABLE, reason, ["log.simpleFoam"])
    # caught as it blows up (the log is read between polls, so a fast machine gets a few hundred
    # iterations further), not at max_iterations (20 000)
    assert ds.attrs["n_steps"] < 2000


@pytest.mark.openfoam
def test_openfoam_over_budget_keeps_its_log(config, tmp_path):
    config["presets"]["smoke"]["openfoam"]["laminar"].update(budget_s=1.5, max_iterations=10**7)
    out = tmp_path / "result.nc"
    ds = run_case(config, "openfoam", "bingham_ty7", "L2", out)
    recorded(out, status.OVER_BUDGET, "no steady state within the budget of 1.5 s", ["log.simpleFoam"])
    assert ds.attrs["n_steps"] > 0
    assert not case_processes(tmp_path / "case", is_app("simpleFoam"))


# ---------------------------------------------------------------- SPH (LAMMPS)

SPH_LOGS = ["log.driver", "log.lammps", "monitor.jsonl"]


@pytest.mark.lammps
def test_sph_driver_killed_mid_run_is_failed(config, tmp_path):
    out = tmp_path / "result.nc"
    job = in_background(config, "sph", "newt_re20", "L0", out)
    case = (tmp_path / "case").resolve()
    driver = wait_for(lambda: case_processes(case, is_driver), 60, "the LAMMPS driver start")[0]
    wait_for(lambda: (case / "monitor.jsonl").exists() and (case / "monitor.jsonl").read_text().count("\n") >= 2,
             60, "two chunks")
    os.kill(driver.pid, signal.SIGKILL)
    job.join(60)
    assert not job.is_alive()
    recorded(out, status.FAILED, "driver killed by SIGKILL without an outcome", SPH_LOGS)
    assert not (case / "outcome.json").exists()


@pytest.mark.lammps
def test_sph_divergence_is_unstable(config, tmp_path):
    # five times the step its stability bounds allow: schema-valid, and it blows up
    config["presets"]["smoke"]["sph"]["laminar"]["dt_factor"] = 5.0
    out = tmp_path / "result.nc"
    ds = run_case(config, "sph", "newt_re20", "L0", out)
    # the checks after a chunk, or LAMMPS itself when particles leave the box within one
    recorded(out, status.UNSTABLE, r"NaN or Inf|density variation|particles lost|kinetic energy|Lost atoms",
             ["log.driver", "log.lammps"])
    assert ds.attrs["dt_factor"] == 5.0


@pytest.mark.lammps
def test_sph_over_budget_keeps_its_log(config, tmp_path):
    config["presets"]["smoke"]["sph"]["laminar"]["budget_s"] = 5
    out = tmp_path / "result.nc"
    run_case(config, "sph", "newt_re20", "L0", out)
    recorded(out, status.OVER_BUDGET, "budget of 5 s ended", SPH_LOGS)


# ---------------------------------------------------------------- a full disk


@contextlib.contextmanager
def tmpfs(folder):
    """A 4 MiB tmpfs mounted on folder (root only; skips otherwise), unmounted afterwards."""
    folder.mkdir(parents=True, exist_ok=True)
    mounted = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=4m", "tmpfs", str(folder)],
                             capture_output=True, text=True)
    if mounted.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs to fill (needs root): {mounted.stderr.strip()}")
    try:
        yield folder
    finally:
        subprocess.run(["umount", "--lazy", str(folder)], check=True)


@pytest.fixture
def small_disk(tmp_path):
    with tmpfs(tmp_path / "disk") as disk:
        yield disk


def fill(disk, leave=0):
    """Write a filler file until the file system says ENOSPC, then free `leave` bytes of it."""
    fd = os.open(disk / "filler", os.O_WRONLY | os.O_CREAT | os.O_APPEND)
    try:
        while True:
            os.write(fd, bytes(1 << 12))
    except OSError as exc:
        assert exc.errno == errno.ENOSPC, exc
    finally:
        os.close(fd)
    if leave:
        os.truncate(disk / "filler", os.path.getsize(disk / "filler") - leave)


def snapshot(folder):
    """{relative path: bytes} of every file under folder but the filler."""
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*"))
            if p.is_file() and p.name != "filler"}


def no_space_for(path):
    """pytest.raises for an OSError ENOSPC whose message names path."""
    return pytest.raises(OSError, match=rf"\[Errno {errno.ENOSPC}\] No space left on device: '{re.escape(str(path))}'")


def test_full_disk_keeps_the_earlier_files_whole(small_disk, earlier_run):
    """Each atomic writer on a full disk: an error naming the file and ENOSPC, the earlier file
    byte for byte, no temporary file. netCDF said "Permission denied" of the temporary file, the
    CSV and JSON writers named no file, a figure left its temporary file."""
    import matplotlib.pyplot as plt

    from analysis.figures import _save_atomic

    result, table, outcome = small_disk / "result.nc", small_disk / "table.csv", small_disk / "outcome.json"
    figure = small_disk / "fig06.png"
    ds = read_result(earlier_run / "result.nc")
    write_atomic(ds, result)
    fig, ax = plt.subplots()
    ax.plot(ds.r_signed, ds.u_liquid)
    _save_atomic(fig, figure)
    write_csv_atomic([{"case": "newt_re20", "rms_error": 0.01}], table, ["case", "rms_error"])
    with atomic_file(outcome) as tmp:
        open(tmp, "w").write(json.dumps({"status": "ok"}))
    before = snapshot(small_disk)
    fill(small_disk)
    with no_space_for(result):
        write_atomic(ds.assign(u_liquid_std=ds.u_liquid * 2), result)
    with no_space_for(table):
        write_csv_atomic([{"case": "newt_re20", "rms_error": 0.02}] * 20000, table, ["case", "rms_error"])
    with no_space_for(outcome), atomic_file(outcome) as tmp, open(tmp, "w") as fh:
        fh.write(json.dumps({"status": "ok", "samples": list(range(10**5))}))
    ax.set_title("redrawn")
    with no_space_for(figure):
        _save_atomic(fig, figure)
    plt.close(fig)
    assert snapshot(small_disk) == before
    assert read_result(result).attrs["status"] == "ok"


@pytest.fixture(scope="module")
def earlier_run(tmp_path_factory):
    """A finished smoke OpenFOAM run's folder without its case: result.nc and logs (1.5 s)."""
    from pipebench.config import builtin_config, validate_config

    config = dict(validate_config(builtin_config()), preset="smoke")
    folder = tmp_path_factory.mktemp("earlier")
    assert run_case(config, "openfoam", "newt_re20", "L1", folder / "result.nc").attrs["status"] == status.OK
    shutil.rmtree(folder / "case")
    return folder


def filling_before_the_write(disk, monkeypatch):
    """The run as it is, then the disk fills (another writer) just before result.nc is written."""
    import pipebench.pipeline as pipeline

    real = pipeline.with_reference

    def with_reference(ds, scene):
        fill(disk)
        return real(ds, scene)

    monkeypatch.setattr(pipeline, "with_reference", with_reference)


@pytest.mark.openfoam
@pytest.mark.parametrize("when", ["before the run", "during the solver run", "as the result is written"])
def test_run_on_a_full_disk_writes_no_result(config, small_disk, earlier_run, monkeypatch, when):
    """A full disk is no property of the run: run_case writes no result.nc (a rerun redoes the
    run), leaves no temporary or half-written file, raises an error naming the run and ENOSPC,
    and the runs already there stay whole. Before, a disk full before the run left an empty
    error.log and an OSError naming no file; one full at the end said "Permission denied"; one
    that filled during the solver run left a half-copied log.blockMesh beside the result."""
    runs = small_disk / "runs" / "smoke" / "openfoam" / "newt_re20"
    shutil.copytree(earlier_run, runs / "L1")
    before = snapshot(small_disk)
    out = runs / "L0" / "result.nc"
    if when == "before the run":
        fill(small_disk)
    elif when == "during the solver run":  # room for the mesh, not for simpleFoam's log
        fill(small_disk, leave=300_000)
    else:
        filling_before_the_write(small_disk, monkeypatch)
    with pytest.raises(OSError, match=r"run openfoam newt_re20 L0: no space left on device in .*L0 .*"
                                      r"no result written, rerun it when there is room"):
        run_case(config, "openfoam", "newt_re20", "L0", out, small_disk / "logs" / "L0.log")
    beside = [p for p in out.parent.iterdir() if p.name != "case"]
    assert all(p.name.startswith("log.") for p in beside), beside  # no result, error.log or .part
    for log in beside:  # each kept log whole, or absent
        assert log.read_bytes() == (out.parent / "case" / log.name).read_bytes(), log.name
    assert not (small_disk / "logs" / "L0.log").exists()
    assert {k: v for k, v in snapshot(small_disk).items() if not k.startswith("runs/smoke/openfoam/newt_re20/L0/")} == before


@pytest.mark.slow  # 23 s: two workflow starts and one OpenFOAM run
@pytest.mark.openfoam
def test_workflow_on_a_full_disk_fails_the_job_and_its_rerun_redoes_it(tmp_path, earlier_run):
    runs = tmp_path / "results" / "runs" / "smoke" / "openfoam" / "newt_re20"
    target = "results/runs/smoke/openfoam/newt_re20/L0/result.nc"
    with tmpfs(tmp_path / "results") as results:
        shutil.copytree(earlier_run, runs / "L1")
        before = snapshot(results)
        fill(results)
        full = snakemake(tmp_path, [target])
        log = full.communicate(timeout=120)[0]
        assert full.returncode != 0, log[-3000:]
        assert "run openfoam newt_re20 L0: no space left on device" in log, log[-3000:]
        assert not (tmp_path / target).exists()
        assert {k: v for k, v in snapshot(results).items() if "/L0" not in k and "logs/" not in k} == before
        (results / "filler").unlink()
        rerun = snakemake(tmp_path, [target])
        log = rerun.communicate(timeout=120)[0]
        assert rerun.returncode == 0, log[-3000:]
        assert read_result(tmp_path / target).attrs["status"] == status.OK


# ---------------------------------------------------------------- a corrupted result


def corrupt(path, kind):
    """Damage the result file at path as a lost write, a stray copy or a wrong file would."""
    data = path.read_bytes()
    path.write_bytes({"truncated": data[:len(data) // 2], "empty": b"", "garbage": b"not netCDF " * 200,
                      "not a result": b""}[kind])
    if kind == "not a result":  # a netCDF file, but of something else
        xr.Dataset({"u_liquid": ("x", np.zeros(3))}, attrs={"status": "ok"}).to_netcdf(path)


@pytest.mark.parametrize("kind, what", [
    ("truncated", r"unreadable result, a truncated or damaged netCDF file of \d+ bytes"),
    ("empty", "unreadable result, an empty file"),
    ("garbage", "unreadable result, not a netCDF file"),
    ("not a result", r"not a result of the contract \(pipebench.result\): lacks attributes \['solver'"),
], ids=["truncated", "empty", "garbage", "not-a-result"])
def test_corrupted_result_is_named_with_what_is_wrong(config, tmp_path, earlier_run, kind, what):
    """A figure or table rule stops at a damaged result.nc with one error naming the file, what
    is wrong and the fix (was: netCDF's "[Errno -101] NetCDF: HDF error" from deep in xarray):
    a table drawn without the run would hide it, and Snakemake reruns no run whose file exists."""
    from analysis.figures import figure_table

    path = tmp_path / "results" / "runs" / "smoke" / "openfoam" / "newt_re20" / "L1" / "result.nc"
    path.parent.mkdir(parents=True)
    shutil.copy(earlier_run / "result.nc", path)
    assert figure_table("fig06", config, [path], [])[0][0]["status"] == status.OK
    corrupt(path, kind)
    for read in (lambda: read_result(path), lambda: figure_table("fig06", config, [path], [])):
        with pytest.raises(UnreadableResult, match=rf"^{re.escape(str(path))}: {what}.*; delete it and rerun its run$"):
            read()


def test_campaign_leaves_out_a_corrupted_result(config, tmp_path, earlier_run, capsys):
    """archive leaves a damaged run out, lists it and keeps its earlier archived copy; restore
    lists a damaged archived run as stale and restores over a damaged present one; the cost
    harvest leaves it out and names it (each raised netCDF's HDF error and stopped whole)."""
    from pipebench import campaign, cost_archive

    runs, store = tmp_path / "results" / "runs" / "smoke" / "openfoam" / "newt_re20", tmp_path / "campaign"
    for level in ("L0", "L1"):
        shutil.copytree(earlier_run, runs / level)
    corrupt(runs / "L0" / "result.nc", "truncated")
    kept = store / "smoke" / "openfoam" / "newt_re20" / "L0" / "result.nc"  # an earlier sitting's
    kept.parent.mkdir(parents=True)
    kept.write_bytes(b"archived before")
    unreadable = []
    manifests = campaign.archive("smoke", tmp_path / "results", store, unreadable)
    assert [m["path"] for m in manifests] == ["openfoam/newt_re20/L1"]
    assert [rel for rel, _ in unreadable] == ["openfoam/newt_re20/L0"]
    assert "a truncated or damaged netCDF file" in unreadable[0][1]
    assert kept.read_bytes() == b"archived before"
    assert [r["level"] for r in cost_archive.harvest([tmp_path / "results" / "runs"])] == ["L1"]
    assert f"left out: {runs / 'L0' / 'result.nc'}: unreadable result" in capsys.readouterr().err

    fresh = tmp_path / "fresh"
    present = fresh / "runs" / "smoke" / "openfoam" / "newt_re20" / "L1" / "result.nc"
    present.parent.mkdir(parents=True)
    present.write_bytes(b"garbage")
    restored, already, stale = campaign.restore("smoke", config, fresh, store)
    assert restored == ["openfoam/newt_re20/L1"] and already == []
    assert present.read_bytes() == (earlier_run / "result.nc").read_bytes()
    assert [rel for rel, _ in stale] == ["openfoam/newt_re20/L0"]
    assert f"{kept}: unreadable result, not a netCDF file" in stale[0][1]


# ---------------------------------------------------------------- the workflow

FAST, KILLED = "newt_re20/L0", "bingham_ty7/L2"


def snakemake(workdir, targets, *extra, **popen):
    argv = [sys.executable, "-m", "snakemake", *targets, "--config", "preset=smoke", "--cores", "1",
            "--snakefile", str(ROOT / "Snakefile"), "--directory", str(workdir), *extra]
    return subprocess.Popen(argv, cwd=workdir, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True, **popen)


def bad_configfile(tmp_path):
    """A configfile that redefines a built-in case with a refused value (mu < 0): accepted, it
    would change that case's finished run and rerun it."""
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"cases": {"newt_re20": {
        "family": "laminar_newtonian", "fluid": {"rho": 1000, "mu": -1.0e-3}, "U": 0.0005,
        "solvers": ["openfoam"]}}}))
    return bad


@pytest.mark.openfoam
def test_bad_configfile_loses_no_result(config, tmp_path):
    finished = tmp_path / "results" / "runs" / "smoke" / "openfoam" / "newt_re20" / "L0" / "result.nc"
    run_case(config, "openfoam", "newt_re20", "L0", finished)
    before = (finished.stat().st_mtime_ns, finished.read_bytes())
    target = str(finished.relative_to(tmp_path))
    refused = snakemake(tmp_path, [target], "--configfile", str(bad_configfile(tmp_path)))
    log = refused.communicate(timeout=120)[0]
    assert refused.returncode != 0, log[-3000:]
    assert "case 'newt_re20': field 'fluid.mu' = -0.001 is out of range" in log, log[-3000:]
    assert (finished.stat().st_mtime_ns, finished.read_bytes()) == before
    assert sorted(p.name for p in finished.parent.iterdir()) == sorted(
        ["case", "result.nc", "log.blockMesh", "log.simpleFoam", "log.postProcess"])


@pytest.mark.slow
@pytest.mark.openfoam
def test_killed_workflow_resumes_without_recomputing(tmp_path):
    runs = tmp_path / "results" / "runs" / "smoke" / "openfoam"
    targets = [f"results/runs/smoke/openfoam/{run}/result.nc" for run in (FAST, KILLED)]
    # the fast run first (one core, prioritized), then killed while the slow one runs
    first = snakemake(tmp_path, targets, "--prioritize", targets[0], start_new_session=True)
    case = runs / KILLED / "case"
    wait_for(lambda: case_processes(case, is_app("simpleFoam")), 120, "the second run's solver")
    os.killpg(first.pid, signal.SIGKILL)  # the whole workflow, as a lost terminal or node does
    first.wait(30)
    finished = runs / FAST / "result.nc"
    assert read_result(finished).attrs["status"] == status.OK
    before = (finished.stat().st_mtime_ns, finished.read_bytes())
    # the solvers die with their job: nothing keeps writing into the case the rerun renders anew
    wait_for(lambda: not case_processes(case, is_app("simpleFoam")), 10, "the orphaned solver's end")
    assert not (runs / KILLED / "result.nc").exists()

    # Snakemake's lock outlives a killed workflow: --unlock, as its message says, then rerun
    unlock = snakemake(tmp_path, targets, "--unlock")
    assert unlock.wait(120) == 0, unlock.communicate()[0][-2000:]
    second = snakemake(tmp_path, targets)
    log = second.communicate(timeout=300)[0]
    assert second.returncode == 0, log[-3000:]
    assert (finished.stat().st_mtime_ns, finished.read_bytes()) == before
    assert "case=bingham_ty7" in log and "case=newt_re20" not in log, log[-3000:]
    assert read_result(runs / KILLED / "result.nc").attrs["status"] in status.RUN_STATUSES


def naming(folder):
    """Live processes whose command line names folder (the workflow's job processes and solvers)."""
    found = []
    for proc in psutil.process_iter(["cmdline"]):
        try:
            if str(folder) in " ".join(proc.info["cmdline"] or []) and proc.status() != psutil.STATUS_ZOMBIE:
                found.append(proc)
        except psutil.Error:
            pass
    return found


def alive(pid):
    try:
        return psutil.Process(pid).status() != psutil.STATUS_ZOMBIE
    except psutil.NoSuchProcess:
        return False


@pytest.mark.lammps
@pytest.mark.parametrize("signum, to_group", [
    (signal.SIGTERM, False),  # kill PID: Snakemake alone waited for the running job to finish
    (signal.SIGINT, True),  # Ctrl-C: the same wait, in Snakemake and in the job process
    (signal.SIGKILL, False),  # no handler runs: the job shell and the job under it were left
    pytest.param(signal.SIGTERM, True, marks=pytest.mark.slow),  # left the job and its driver
    pytest.param(signal.SIGINT, False, marks=pytest.mark.slow),
], ids=["SIGTERM-snakemake", "SIGINT-group", "SIGKILL-snakemake", "SIGTERM-group", "SIGINT-snakemake"])
def test_stopped_workflow_leaves_no_job_or_solver(tmp_path, signum, to_group):
    target = "results/runs/smoke/sph/newt_re20/L0/result.nc"
    flow = snakemake(tmp_path, [target], start_new_session=True)
    case = (tmp_path / target).parent / "case"
    try:
        wait_for(lambda: case_processes(case, is_driver), 60, "the SPH driver start")
        # by PID: the job's shell, the job process (snakemake --mode subprocess) and the driver
        below = {p.pid: " ".join(p.cmdline()) for p in psutil.Process(flow.pid).children(recursive=True)}
        assert [any(word in line for line in below.values())
                for word in ("/bin/sh -c", "--mode 'subprocess'", "solver_adapters.lammps.drive")] == [True] * 3, below
        os.killpg(flow.pid, signum) if to_group else flow.send_signal(signum)
        stopped = time.monotonic()
        log = flow.communicate(timeout=10)[0]
        wait_for(lambda: not [pid for pid in below if alive(pid)], 5, "the end of every job process and solver")
        assert not naming(tmp_path)
    finally:
        for proc in naming(tmp_path):
            proc.kill()
    assert time.monotonic() - stopped < 5
    assert flow.returncode != 0, log[-3000:]
    assert not (tmp_path / target).exists()
    assert not list((tmp_path / target).parent.glob("*.part"))


# ---------------------------------------------------------------- CFD-DEM (DPMFoam)


def tiny_cfd_dem(config, **changes):
    """test_cfd_dem's tiny laminar run (two 60-step chunks, a 30-step window) with changes."""
    config["presets"]["smoke"]["cfd_dem"]["particle_laden"].update(
        dict(chunk_s=0.06, max_chunks=2, window_s=0.03, sample_every=5), **changes)


@pytest.mark.slow  # its YADE packing costs 15 s; the over-budget run below stays in make test
@pytest.mark.openfoam
@pytest.mark.yade
def test_cfd_dem_solver_killed_mid_run_is_failed(config, tmp_path):
    tiny_cfd_dem(config)
    out = tmp_path / "result.nc"
    job = in_background(config, "cfd_dem", "cs10_cmc", "L0", out)
    case = tmp_path / "case"
    solver = wait_for(lambda: case_processes(case, is_app("DPMFoam")), 120, "DPMFoam start")[0]
    os.kill(solver.pid, signal.SIGKILL)
    job.join(60)
    assert not job.is_alive()
    recorded(out, status.FAILED, "DPMFoam killed by SIGKILL", ["log.blockMesh", "log.DPMFoam"])


@pytest.mark.openfoam
@pytest.mark.yade
def test_cfd_dem_over_budget_keeps_its_log(config, tmp_path):
    tiny_cfd_dem(config, chunk_s=5.0, budget_s=4)  # the budget ends inside the first chunk (5 000 steps)
    out = tmp_path / "result.nc"
    run_case(config, "cfd_dem", "cs10_cmc", "L0", out)
    # a killed chunk was `failed` while its message lacked the word the loop looks for
    recorded(out, status.OVER_BUDGET, "DPMFoam exceeded its budget", ["log.blockMesh", "log.DPMFoam"])
    assert not case_processes(tmp_path / "case", is_app("DPMFoam"))


@pytest.mark.slow  # 20 s: YADE packing and three DPMFoam chunks
@pytest.mark.openfoam
@pytest.mark.yade
def test_cfd_dem_window_off_the_write_steps_is_still_sampled(config, tmp_path):
    """sample_every 7 against 60-step chunks: DPMFoam writes at multiples of 7 steps from t = 0,
    so the window's last chunk after a write would hold none; the run raised IndexError and lost
    its window. Now the window ends at its last write."""
    tiny_cfd_dem(config, sample_every=7)
    out = tmp_path / "result.nc"
    ds = run_case(config, "cfd_dem", "cs10_cmc", "L0", out)
    a = ds.attrs
    assert a["status"] in status.RUN_STATUSES and "Error" not in a["reason"], a["reason"]
    assert a["n_samples"] == 4 and a["window_s_sampled"] == pytest.approx(0.027)
    assert a["n_steps"] == 2 * 60 + 28


@pytest.mark.slow  # 15 s: YADE packing and one DPMFoam chunk
@pytest.mark.openfoam
@pytest.mark.yade
def test_cfd_dem_floating_point_exception_is_unstable(config, tmp_path, monkeypatch):
    """A liquid density of 0 in the rendered case: DPMFoam accepts it and FOAM_SIGFPE traps the
    division at the first step, as it traps the NaN of a diverging run (was `failed`)."""
    import solver_adapters.dpmfoam as dpmfoam

    real_render = dpmfoam.render

    def render(scene, case_dir):
        rendered = real_render(scene, case_dir)
        path = case_dir / "constant" / "transportProperties"
        text, n = re.subn(r"rho\.liquid [^;]+;", "rho.liquid 0;", path.read_text())
        assert n == 1
        path.write_text(text)
        return rendered

    monkeypatch.setattr(dpmfoam, "render", render)
    tiny_cfd_dem(config)
    out = tmp_path / "result.nc"
    run_case(config, "cfd_dem", "cs10_cmc", "L0", out)
    recorded(out, status.UNSTABLE, "DPMFoam diverged: floating-point exception", ["log.DPMFoam"])
