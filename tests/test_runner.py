"""pipebench.runner.run_logged with real processes of a second or two: the monitor ending a run
early, the budget killing the whole process group, the environment overlay and the log."""

import os
import sys
import time
from pathlib import Path

import pytest

from pipebench.runner import run_logged
from verification.dem.contact import run_verdict

# prints a counter every 50 ms for 10 s
COUNTER = "import time\nfor i in range(200):\n    print(f'step {i}', flush=True)\n    time.sleep(0.05)"


def gone(pid, within_s=3.0):
    """Whether pid has ended (no such process, or a zombie awaiting its reaper) within within_s."""
    end = time.monotonic() + within_s
    while time.monotonic() < end:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
        except (OSError, IndexError):
            return True
        if state == "Z":
            return True
        time.sleep(0.05)
    return False


def test_the_monitor_ends_a_run_early(tmp_path):
    log = tmp_path / "log.counter"
    seen = []

    def watch(pid):
        seen.append(pid)
        return "step 5 reached" if "step 5\n" in log.read_text() else None

    done = run_logged([sys.executable, "-c", COUNTER], tmp_path, log, budget_s=30, monitor=watch,
                      poll_s=0.05, append=False)
    assert done.stopped == "step 5 reached" and not done.timed_out
    assert done.returncode == -9  # SIGKILL to its group
    assert done.wall_s < 5 and done.polls == len(seen) >= 2
    text = log.read_text()
    assert text.startswith("step 0\n") and "step 199" not in text  # append=False: output alone
    assert gone(seen[0])


def test_the_budget_kills_the_whole_process_group(tmp_path):
    pid_file = tmp_path / "grandchild.pid"
    # a child that starts a grandchild and waits: both must end at the budget
    code = ("import subprocess, sys, time; g = subprocess.Popen(['sleep', '30']); "
            f"open({str(pid_file)!r}, 'w').write(str(g.pid)); print('started', flush=True); time.sleep(30)")
    log = tmp_path / "log.sleep"
    log.write_text("earlier\n")
    done = run_logged([sys.executable, "-c", code], tmp_path, log, budget_s=1.5)
    assert done.timed_out and done.stopped == "" and done.polls == 0
    assert done.returncode == -9 and 1.4 < done.wall_s < 4
    grandchild = int(pid_file.read_text())
    assert gone(grandchild), "the grandchild outlived the budget's group kill"
    assert log.read_text().splitlines()[:2] == ["earlier", f"$ {sys.executable} -c {code}"]
    # a contact scene's row names the status word and the budget
    assert run_verdict(done, "sleep", 1.5) == ("over_budget", "sleep ran past its wall-time budget of 1.5 s")


def test_a_run_within_budget_keeps_its_exit_status_and_the_env_overlay(tmp_path, monkeypatch):
    monkeypatch.setenv("PIPEBENCH_DROP_ME", "1")
    log = tmp_path / "log.env"
    done = run_logged(["/usr/bin/env"], tmp_path, log, budget_s=10,
                      env={"PIPEBENCH_ADDED": "yes", "PIPEBENCH_DROP_ME": None})
    assert done.returncode == 0 and not done.timed_out and done.wall_s < 5
    lines = log.read_text().splitlines()
    assert "PIPEBENCH_ADDED=yes" in lines and not any(ln.startswith("PIPEBENCH_DROP_ME=") for ln in lines)
    assert f"PATH={os.environ['PATH']}" in lines
    failed = run_logged([sys.executable, "-c", "raise SystemExit(3)"], tmp_path, log, budget_s=10)
    assert failed.returncode == 3 and not failed.timed_out
    assert run_verdict(failed, "python", 10) == ("failed", "python rc 3")
    assert run_verdict(done, "env", 10) == ("ok", "")


def test_a_monitor_that_raises_leaves_no_process(tmp_path):
    seen = []

    def broken(pid):
        seen.append(pid)
        raise RuntimeError("monitor bug")

    with pytest.raises(RuntimeError, match="monitor bug"):
        run_logged(["sleep", "30"], tmp_path, tmp_path / "log", budget_s=30, monitor=broken)
    assert gone(seen[0])


def test_argv_must_be_a_list_of_strings(tmp_path):
    with pytest.raises(TypeError, match="non-empty list of strings"):
        run_logged("sleep 1", tmp_path, tmp_path / "log", budget_s=1)
