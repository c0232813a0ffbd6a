"""Run wrapper: a solver as a subprocess with a wall-time budget, a kept log and a timing.

Commands are argument lists, never shell strings, so no user text reaches a shell.
"""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
import time
from dataclasses import dataclass, field
from pathlib import Path

SAFE_NAME = re.compile(r"^[A-Za-z0-9_.+-]+$")
SETPRIV = shutil.which("setpriv", path="/usr/bin:/bin")  # util-linux, on every Debian


@dataclass
class RunOutcome:
    returncode: int
    wall_s: float
    timed_out: bool
    log: Path


@dataclass
class RunRecord:
    """What an adapter's `run` returns to its `read`: the fields every solver records."""
    status: str = "failed"
    reason: str = ""
    wall_s: float = 0.0
    n_steps: int = 0
    solver_version: str = "unknown"
    logs: list = field(default_factory=list)


def check_name(value, what):
    """Refuse anything but plain names where a name ends up in a command or a solver input."""
    if not isinstance(value, str) or not SAFE_NAME.match(value):
        raise ValueError(f"{what} {value!r} is not allowed: must match {SAFE_NAME.pattern}")
    return value


def dying_with_parent(argv):
    """argv run through `setpriv --pdeathsig KILL`, so that the solver, which runs in its own
    session for the budget's group kill, is killed when the job that started it dies (a killed
    workflow leaves no orphan solver writing into a case that its rerun renders anew)."""
    return [SETPRIV, "--pdeathsig", "KILL", "--", *argv] if SETPRIV else list(argv)


def exit_words(returncode):
    """'exited 1', or 'killed by SIGKILL' for a process ended by a signal."""
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exited {returncode}"


def run_logged(argv, cwd, log_path, budget_s, env=None):
    """Run argv in cwd, stdout+stderr appended to log_path; kill the process group at budget_s."""
    if not argv or not all(isinstance(a, str) for a in argv):
        raise TypeError("argv must be a non-empty list of strings")
    log_path = Path(log_path)
    log_path.parent.mkdir(parents=True, exist_ok=True)
    full_env = dict(os.environ, **(env or {}))
    start = time.perf_counter()
    with open(log_path, "a") as log:
        log.write(f"$ {' '.join(argv)}\n")
        log.flush()
        proc = subprocess.Popen(dying_with_parent(argv), cwd=cwd, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, env=full_env, start_new_session=True)
        try:
            rc = proc.wait(timeout=max(budget_s, 0.1))
            timed_out = False
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            rc = proc.wait()
            timed_out = True
    return RunOutcome(rc, time.perf_counter() - start, timed_out, log_path)
