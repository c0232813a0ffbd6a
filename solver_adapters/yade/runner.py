"""Run a YADE scene script under Debian's python3.11 as a subprocess, with no listening socket.

The venv cannot import yade (its compiled modules need Debian's python3 packages), so each scene
is a script in this directory taking one JSON parameter file and writing one JSON result file.
While it runs, a watchdog (a monitor of pipebench.runner.run_logged) reads the process's socket
inodes (/proc/PID/fd) and the kernel's TCP tables (/proc/net/tcp, tcp6): a LISTEN entry owned by
the scene kills it and fails the run.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from pipebench.runner import check_name, run_logged
from pipebench.status import OVER_BUDGET

YADE_PYTHON = "/usr/bin/python3.11"
SCENE_DIR = Path(__file__).resolve().parent
SCENES = {"packing": "yade_packing.py", "contact": "yade_contact.py"}
TCP_LISTEN = "0A"


def process_tree(pid):
    """pid and all its descendants (from /proc/*/stat), as a set of ints."""
    children = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            stat = (entry / "stat").read_text()
        except OSError:
            continue
        ppid = int(stat.rsplit(")", 1)[1].split()[1])
        children.setdefault(ppid, []).append(int(entry.name))
    tree, todo = set(), [pid]
    while todo:
        p = todo.pop()
        tree.add(p)
        todo.extend(children.get(p, []))
    return tree


def socket_inodes(pids):
    inodes = set()
    for pid in pids:
        fd_dir = Path(f"/proc/{pid}/fd")
        try:
            for fd in fd_dir.iterdir():
                try:
                    target = os.readlink(fd)
                except OSError:
                    continue
                if target.startswith("socket:["):
                    inodes.add(int(target[8:-1]))
        except OSError:
            continue
    return inodes


def listening_tcp():
    """{inode: 'proto:port'} for every TCP socket in LISTEN state on this machine."""
    found = {}
    for proto in ("tcp", "tcp6"):
        try:
            lines = Path(f"/proc/net/{proto}").read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            cols = line.split()
            if len(cols) > 9 and cols[3] == TCP_LISTEN:
                found[int(cols[9])] = f"{proto}:{int(cols[1].rsplit(':', 1)[1], 16)}"
    return found


def listeners_of(pid):
    """Listening TCP sockets owned by pid or its children, as 'proto:port' strings."""
    inodes = socket_inodes(process_tree(pid))
    return sorted(port for inode, port in listening_tcp().items() if inode in inodes)


def run_argv(argv, work_dir, log_path, budget_s, poll_s=0.05):
    """Run argv with the socket watchdog; returns a record dict (returncode, wall_s, timed_out,
    listening, socket_polls)."""
    # Debian's python3.11 must not see the venv; yade.config reads HOME, which a bare job lacks
    env = {name: None for name in os.environ if name.startswith(("PYTHON", "VIRTUAL_ENV"))}
    env.update(OMP_NUM_THREADS="1", PATH="/usr/bin:/bin", HOME=os.environ.get("HOME", str(work_dir)))
    listening = []

    def watch(pid):
        listening.extend(listeners_of(pid))
        return f"listening socket {listening}" if listening else None

    done = run_logged(argv, work_dir, log_path, budget_s, env, monitor=watch, poll_s=poll_s)
    return {"returncode": done.returncode, "wall_s": done.wall_s, "timed_out": done.timed_out,
            "listening": listening, "socket_polls": done.polls}


def yade_version():
    return "2023.02a (Debian yade-double, imported as a module)"


def write_scene(scene, params, work_dir):
    """Write scene's ('packing' | 'contact') parameter file into work_dir (created); the
    render step of the YADE room."""
    check_name(scene, "YADE scene")
    if scene not in SCENES:
        raise ValueError(f"unknown YADE scene {scene!r}: one of {sorted(SCENES)}")
    work_dir = Path(work_dir).resolve()  # the scene runs with work_dir as its cwd
    work_dir.mkdir(parents=True, exist_ok=True)
    result_path = work_dir / f"{scene}_result.json"
    result_path.unlink(missing_ok=True)
    params = dict(params, result_path=str(result_path))
    (work_dir / f"{scene}_params.json").write_text(json.dumps(params, indent=1))
    return work_dir


def run_written(scene, work_dir, budget_s):
    """Run the scene written by write_scene in work_dir. Returns its record: status (ok | failed
    | over_budget), reason, wall_s, listening, socket_polls, solver_version."""
    check_name(scene, "YADE scene")
    work_dir = Path(work_dir).resolve()
    argv = [YADE_PYTHON, "-s", "-E", str(SCENE_DIR / SCENES[scene]), str(work_dir / f"{scene}_params.json")]
    record = run_argv(argv, work_dir, work_dir / f"{scene}.log", budget_s)
    record.update(status="ok", reason="", solver_version=yade_version())
    if record["listening"]:
        record.update(status="failed", reason=f"listening socket {record['listening']}: killed")
    elif record["timed_out"]:
        record.update(status=OVER_BUDGET, reason=f"wall time over {budget_s} s")
    elif record["returncode"] != 0 or not (work_dir / f"{scene}_result.json").exists():
        tail = (work_dir / f"{scene}.log").read_text().strip().splitlines()[-3:]
        record.update(status="failed", reason=f"rc {record['returncode']}: {' | '.join(tail)}")
    return record


def scene_result(scene, work_dir, record):
    """The scene's JSON output of an ok run, None otherwise."""
    if record["status"] != "ok":
        return None
    return json.loads((Path(work_dir).resolve() / f"{scene}_result.json").read_text())


def run_scene(scene, params, work_dir, budget_s):
    """write_scene, run_written and scene_result in one: (record, result)."""
    work_dir = write_scene(scene, params, work_dir)
    record = run_written(scene, work_dir, budget_s)
    return record, scene_result(scene, work_dir, record)
