"""The one subprocess runner: a solver as a subprocess with a wall-time budget, a kept log, a
timing and an optional monitor, for every adapter (run_logged).

Commands are argument lists, never shell strings, so no user text reaches a shell.
"""

from __future__ import annotations

import contextlib
import ctypes
import os
import re
import shutil
import signal
import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

SAFE_NAME = re.compile(r"^[A-Za-z0-9_.+-]+$")
SETPRIV = shutil.which("setpriv", path="/usr/bin:/bin")  # util-linux, on every Debian
PR_SET_PDEATHSIG = 1  # linux/prctl.h


@dataclass
class RunOutcome:
    """What run_logged saw: the exit status (negative: the signal that ended it), the wall time,
    whether the budget ended it (the status word over_budget), the log, and, where a monitor
    ended it, the monitor's reason with the number of times the monitor looked."""
    returncode: int
    wall_s: float
    timed_out: bool
    log: Path
    stopped: str = ""
    polls: int = 0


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


def die_with_parent():
    """Have the kernel SIGKILL this process when its parent dies (prctl PR_SET_PDEATHSIG), as
    dying_with_parent does for a solver: a workflow job process then ends with the shell that
    Snakemake spawned it from, and its solver with it, instead of running on as an orphan."""
    parent = os.getppid()
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), "prctl(PR_SET_PDEATHSIG) failed")
    if os.getppid() != parent:  # the parent died before the request took hold
        os.kill(os.getpid(), signal.SIGKILL)


def parent_of(pid):
    """The parent PID of pid (from /proc/PID/stat), None where pid is gone."""
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return None


def die_with_workflow(poll_s=0.2):
    """die_with_parent, and a watchdog on the workflow above the parent: a `run:` job process's
    parent is the shell that Snakemake spawned it from, and the kernel has no death signal for
    a grandparent, so a thread looks every poll_s whether the shell still has its first parent;
    once Snakemake is gone (SIGKILL, which no handler sees) this process SIGKILLs itself, its
    solvers die with it (dying_with_parent) and the shell ends with its only child."""
    die_with_parent()
    shell = os.getppid()
    workflow = parent_of(shell)

    def watch():
        while parent_of(shell) == workflow:
            time.sleep(poll_s)
        os.kill(os.getpid(), signal.SIGKILL)

    threading.Thread(target=watch, name="workflow-watchdog", daemon=True).start()


def kill_children_on(signums=(signal.SIGTERM, signal.SIGINT)):
    """On each of signums, SIGKILL this process's children, then run the handler that was there:
    Snakemake's own stop (no new jobs; SIGTERM otherwise waits for the running ones, SIGINT
    raises KeyboardInterrupt) then finds its jobs ended instead of waiting up to their budget."""
    import psutil  # Snakemake's own dependency: this runs only inside a workflow

    def install(signum, previous):
        def handler(num, frame):
            for child in psutil.Process().children():
                try:
                    child.kill()
                except psutil.NoSuchProcess:
                    pass
            if callable(previous):
                previous(num, frame)
            elif previous != signal.SIG_IGN:
                signal.signal(num, signal.SIG_DFL)
                os.kill(os.getpid(), num)
        signal.signal(signum, handler)

    for signum in signums:
        install(signum, signal.getsignal(signum))


def exit_words(returncode):
    """'exited 1', or 'killed by SIGKILL' for a process ended by a signal."""
    if returncode < 0:
        try:
            return f"killed by {signal.Signals(-returncode).name}"
        except ValueError:
            return f"killed by signal {-returncode}"
    return f"exited {returncode}"


def environment(overlay=None):
    """os.environ with overlay laid over it; a None value removes that variable."""
    env = dict(os.environ)
    for name, value in (overlay or {}).items():
        if value is None:
            env.pop(name, None)
        else:
            env[name] = value
    return env


def run_logged(argv, cwd, log_path, budget_s, env=None, *, monitor=None, poll_s=0.2, append=True):
    """Run argv in cwd, stdout+stderr to log_path, and return its RunOutcome.

    The process runs in a session of its own and dies with this one (dying_with_parent); at
    budget_s of wall time its whole process group is SIGKILLed. env is an overlay on this
    process's environment (environment()). append=True adds to the log after a `$ argv` line
    (several commands share one log); append=False starts the log afresh with the command's
    output alone (a log that a monitor parses). monitor(pid), where given, is called right after
    the start and then every poll_s while the process runs: a non-empty string it returns is the
    reason to end the run now (the group is SIGKILLed, the reason is the outcome's `stopped`); it
    may act on the run otherwise (OpenFOAM's monitor asks the solver to write and stop). However
    this call ends, the process group does not outlive it.
    """
    if not isinstance(argv, (list, tuple)) or not argv or not all(isinstance(a, str) for a in argv):
        raise TypeError(f"argv must be a non-empty list of strings, not {argv!r}")
    log_path = Path(log_path)
    log_path.parent.mkdir(parents=True, exist_ok=True)
    budget_s = max(budget_s, 0.1)
    stopped, polls, timed_out, rc = "", 0, False, None
    start = time.perf_counter()
    with open(log_path, "a" if append else "w") as log:
        if append:
            log.write(f"$ {' '.join(argv)}\n")
            log.flush()
        proc = subprocess.Popen(dying_with_parent(argv), cwd=cwd, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, env=environment(env), start_new_session=True)
        try:
            while rc is None:
                if monitor is not None:
                    polls += 1
                    stopped = monitor(proc.pid) or ""
                    if stopped:
                        break
                left = budget_s - (time.perf_counter() - start)
                if left <= 0:
                    timed_out = True
                    break
                try:
                    rc = proc.wait(timeout=min(left, poll_s) if monitor is not None else left)
                except subprocess.TimeoutExpired:
                    pass
        finally:
            if rc is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                rc = proc.wait()
    return RunOutcome(rc, time.perf_counter() - start, timed_out, log_path, stopped, polls)
