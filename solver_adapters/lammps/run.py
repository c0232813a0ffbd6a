"""Run a rendered SPH pipe case: the chunked driver (drive.py) in a child process.

The driver stops itself at the budget (`over_budget`); this wrapper also kills it a little
after the budget in case LAMMPS hangs inside a chunk, and turns a crash of the child into a
`failed` record with the log's tail. With regime setting `ranks` > 1 the driver runs on that
many MPI ranks under the venv's MPICH `mpiexec` (the MPI the LAMMPS wheel links), one thread
each. Hydra's proxy and ranks run in sessions of their own, out of reach of the kill of the
launcher's process group; the proxy ends its ranks when it loses the killed launcher
(tests/test_lammps_mpi.py checks that none is left).
"""

from __future__ import annotations

import json
import os
import sys
from dataclasses import dataclass, field
from pathlib import Path

from pipebench.runner import RunRecord, exit_words, run_logged

GRACE_S = 60.0  # beyond the budget, for a chunk in progress and writing the samples
LOG_NAMES = ["log.driver", "log.lammps", "monitor.jsonl", "in.lmp", "control.json", "outcome.json"]


@dataclass
class SPHRun(RunRecord):
    outcome: dict = field(default_factory=dict)
    logs: list = field(default_factory=lambda: list(LOG_NAMES))


def lammps_env():
    """The LAMMPS Python module loads liblammps from <venv>/lib; one OpenMP thread for LAMMPS
    itself (the SPH pair passes take theirs from the pair keyword threads). Waiting threads sleep
    (OMP_WAIT_POLICY passive unless set) rather than spin: runs share the node's cores with other
    jobs, and a thread spinning at the end of a pass holds a core its descheduled partner needs."""
    lib = Path(sys.prefix) / "lib"
    return {"LD_LIBRARY_PATH": f"{lib}:{os.environ.get('LD_LIBRARY_PATH', '')}", "OMP_NUM_THREADS": "1",
            "OMP_WAIT_POLICY": os.environ.get("OMP_WAIT_POLICY", "passive")}


def mpi_launcher(ranks):
    """The venv's MPICH mpiexec for `ranks` ranks on this node: the fork launcher, so that it
    never hands the ranks to srun inside a SLURM job (the rule books them on one node), and
    no binding, so that runs sharing a node do not pin onto the same cores."""
    return [str(Path(sys.prefix) / "bin" / "mpiexec"), "-launcher", "fork", "-bind-to", "none",
            "-n", str(int(ranks))]


def driver_command(case_dir, budget_s, ranks=1):
    """(argv, env) of the driver for a rendered case on `ranks` MPI ranks."""
    argv = [sys.executable, "-m", "solver_adapters.lammps.drive", str(Path(case_dir).resolve()), repr(float(budget_s))]
    root = Path(__file__).resolve().parents[2]
    env = dict(lammps_env(), PYTHONPATH=f"{root}:{os.environ.get('PYTHONPATH', '')}")
    return (mpi_launcher(ranks) + argv if ranks > 1 else argv), env


def run(scene, case_dir, budget_s):
    case_dir = Path(case_dir)
    ranks = int(scene.settings.get("ranks", 1))
    argv, env = driver_command(case_dir, budget_s, ranks)
    done = run_logged(argv, case_dir, case_dir / "log.driver", budget_s + GRACE_S, env=env)
    result = SPHRun(wall_s=done.wall_s)
    path = case_dir / "outcome.json"
    if done.timed_out:
        result.status, result.reason = "over_budget", f"driver killed {GRACE_S:.0f} s after the budget of {budget_s:.0f} s"
        return result
    if not path.exists():
        tail = " ".join((case_dir / "log.driver").read_text(errors="replace")[-600:].split())
        result.reason = f"driver {exit_words(done.returncode)} without an outcome: {tail}"
        return result
    out = json.loads(path.read_text())
    result.outcome = out
    result.status, result.reason, result.n_steps = out["status"], out["reason"], out["n_steps"]
    result.solver_version = f"LAMMPS {out.get('lammps_version', 'unknown')} + sph/wendland plugin"
    return result
