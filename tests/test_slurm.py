"""The SLURM profile against a real one-node SLURM cluster (scripts/local-slurm.sh): every job
goes through sbatch and shows in sacct, the results equal a local run's, no daemon is left."""

import os
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest
import yaml

from conftest import ROOT
from pipebench.result import read_result

pytestmark = [pytest.mark.slurm, pytest.mark.solver]

SCRIPT = ROOT / "scripts" / "local-slurm.sh"
DAEMONS = ("munged", "mariadbd", "slurmdbd", "slurmctld", "slurmd")
# a serial wedge and a 2-rank O-grid run (one MPI job) at the smoke preset, compared with a
# local run; one SPH run, which ends on its wall-time budget (cut from 30 to 10 s here, to keep
# the test's share of CI small), so its steps vary with the machine and only its result is checked
TARGETS = ["results/runs/smoke/openfoam/newt_re20/L0/result.nc",
           "results/runs/smoke/openfoam/newt_re100_ogrid/L0/result.nc"]
SPH_TARGET = "results/runs/smoke/sph/newt_re20/L0/result.nc"
SPH_BUDGET = {"presets": {"smoke": {"sph": {"laminar": {"budget_s": 10}}}}}


def _alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


def _listening_pids():
    out = subprocess.run(["ss", "-ltnpH"], capture_output=True, text=True, check=True).stdout
    return {int(p) for p in re.findall(r"pid=(\d+),", out)}


@pytest.fixture(scope="module")
def cluster(tmp_path_factory):
    if os.geteuid() != 0 and shutil.which("slurmctld") is None:
        pytest.skip("SLURM is not installed and installing it needs root (scripts/local-slurm.sh)")
    state = tmp_path_factory.mktemp("slurm")
    started = subprocess.run([str(SCRIPT), "start", str(state)], capture_output=True, text=True)
    pids = {n: int((state / "run" / f"{n}.pid").read_text()) for n in DAEMONS
            if (state / "run" / f"{n}.pid").exists()}
    try:
        assert started.returncode == 0, started.stderr[-3000:]
        assert set(pids) == set(DAEMONS)
        env = dict(os.environ, SLURM_CONF=str(state / "slurm.conf"),
                   PATH=f"{state / 'bin'}{os.pathsep}{os.environ['PATH']}")
        yield env
    finally:
        stopped = subprocess.run([str(SCRIPT), "stop", str(state)], capture_output=True, text=True)
        assert stopped.returncode == 0, stopped.stderr
        left = {n: p for n, p in pids.items() if _alive(p)}
        assert not left, f"daemons still running after stop: {left}"
        assert not set(pids.values()) & _listening_pids()


def snakemake(workdir, targets, *args, env=None):
    done = subprocess.run([sys.executable, "-m", "snakemake", *targets, "--config", "preset=smoke",
                           "--snakefile", str(ROOT / "Snakefile"), "--directory", str(workdir),
                           *args], capture_output=True, text=True, cwd=workdir, env=env)
    assert done.returncode == 0, done.stderr[-4000:]
    return done.stderr


def test_slurm_profile_runs_every_job_through_sbatch(cluster, tmp_path):
    remote, local = tmp_path / "slurm", tmp_path / "local"
    remote.mkdir(), local.mkdir()
    (remote / "sph_budget.yaml").write_text(yaml.safe_dump(SPH_BUDGET))
    # only the first status check is brought forward (the profile's default waits 40 s)
    log = snakemake(remote, TARGETS + [SPH_TARGET], "--configfile", "sph_budget.yaml",
                    "--profile", str(ROOT / "workflows" / "profiles" / "slurm"),
                    "--slurm-init-seconds-before-status-checks", "1", env=cluster)
    submitted = re.findall(r"submitted with SLURM jobid (\d+)", log)
    assert len(submitted) == len(TARGETS) + 1, log[-3000:]
    acct = subprocess.run(["sacct", "-X", "-n", "-P", "-o", "JobID,State,AllocCPUS", "-j",
                           ",".join(submitted)], capture_output=True, text=True, env=cluster, check=True)
    rows = [line.split("|") for line in acct.stdout.split()]
    assert sorted(r[0] for r in rows) == sorted(submitted)
    assert {r[1] for r in rows} == {"COMPLETED"}
    assert sorted(int(r[2]) for r in rows) == [1, 1, 2]  # the MPI run booked its two ranks
    sph = read_result(remote / SPH_TARGET)
    assert sph.attrs["status"] in ("ok", "over_budget"), sph.attrs["reason"]
    # a 10 s budget samples a few snapshots of the unfinished window: most sections hold a particle
    assert sph.attrs["n_steps"] > 0 and np.isfinite(sph["u_liquid"].values).sum() >= 30
    snakemake(local, TARGETS, "--cores", "2")
    for target in TARGETS:
        on_slurm, here = read_result(remote / target), read_result(local / target)
        assert on_slurm.attrs["status"] == here.attrs["status"] == "ok", on_slurm.attrs["reason"]
        assert on_slurm.attrs["cores"] == here.attrs["cores"]
        assert on_slurm.attrs["n_elements"] == here.attrs["n_elements"]
        # runs stop at an extrapolated remaining change of 1e-5 U, polled while SIMPLE runs
        U = here.attrs["U_target"]
        assert np.abs(on_slurm["u_liquid"].values - here["u_liquid"].values).max() < 1e-5 * U
    assert read_result(remote / TARGETS[1]).attrs["cores"] == 2
