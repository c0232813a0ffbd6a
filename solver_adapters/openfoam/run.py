"""Run an OpenFOAM case: blockMesh, the solver (monitored), then cell centres and volumes.

The solver log and the velocity probes are watched while it runs (a monitor of
pipebench.runner.run_logged). meanVelocityForce holds the
flow rate at U exactly, adjusting the driving pressure gradient (the wall shear stress) to do
so; steady state is declared on that gradient and on the axial velocity at probes across the
radius (the profile), not on residuals (the p residual stalls at round-off on the wedge).

SIMPLE converges geometrically in its last stage, so the change over a window understates the
distance still to go by 1/(1 - rho), rho the ratio of the last two window changes. Each series
is converged when that extrapolated remaining change is below `tol` (relative to the gradient,
or to U for the probes); the estimate is recorded as `iteration_error`. On convergence the
monitor sets `stopAt writeNow` in controlDict, which OpenFOAM honours at the next iteration.
"""

from __future__ import annotations

import math
import os
import re
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

from pipebench.runner import RunRecord, exit_words, run_logged
from pipebench.status import OVER_BUDGET

from .foamdict import write_dict

FOAM_ENV = {"WM_PROJECT_DIR": "/usr/share/openfoam", "FOAM_SIGFPE": "1"}
GRADIENT = re.compile(r"uncorrected Ubar = ([^,]+), pressure gradient = ([^\s,]+)")
PROBE_UX = re.compile(r"\(\s*([^\s()]+)\s+[^\s()]+\s+[^\s()]+\s*\)")
PROBE_FILE = Path("postProcessing") / "probes" / "0" / "U"
VERSION = re.compile(r"^Build\s*:\s*(\S+)|^Version:\s*(\S+)", re.M)
FATAL = re.compile(r"FOAM FATAL|Foam::sigFpe::sigHandler")
SIGFPE = "Foam::sigFpe::sigHandler"  # FOAM_SIGFPE traps the first NaN or overflow: a divergence
# a bulk velocity before the force's correction, or a probe velocity, this many times U is a
# blow-up: SIMPLE can diverge to huge finite values without ever producing a NaN
BLOWUP = 100.0


@dataclass
class FoamRun(RunRecord):
    converged: bool = False
    gradient: list = field(default_factory=list)
    iteration_error: float = math.inf
    cores: int = 1  # MPI ranks x threads (simpleFoam runs one thread per rank)


def run_utility(argv, case_dir, budget_s, ranks=1):
    """A short OpenFOAM utility, on `ranks` MPI ranks if > 1; returns (ok, message)."""
    app = argv[0]
    argv = mpi_launcher(ranks) + argv if ranks > 1 else argv
    outcome = run_logged(argv, case_dir, Path(case_dir) / f"log.{app}", budget_s, FOAM_ENV)
    if outcome.timed_out:
        return False, f"{app} exceeded its budget of {budget_s:.0f} s"
    if outcome.returncode != 0:
        return False, f"{app} {exit_words(outcome.returncode)}: " + _fatal_excerpt(outcome.log)
    return True, ""


def _fatal_excerpt(log_path):
    text = Path(log_path).read_text(errors="replace")
    i = text.find("FOAM FATAL")
    return " ".join(text[i:i + 300].split()) if i >= 0 else " ".join(text[-300:].split())


def remaining_change(series, window):
    """Extrapolated |x_inf - x_last| of a geometrically converging series, or inf when the
    last two windows do not show convergence (too short, growing or oscillating changes)."""
    if len(series) < 2 * window + 1:
        return math.inf
    last = abs(series[-1] - series[-1 - window])
    previous = abs(series[-1 - window] - series[-1 - 2 * window])
    if last == 0.0:
        return 0.0
    if previous == 0.0 or last >= previous:
        return math.inf
    rho = last / previous
    return last * rho / (1 - rho)


class Monitor:
    """Steady-state and blow-up checks on the solver log and probe file, read incrementally."""

    def __init__(self, window, tol, U, probe_path=None):
        self.window, self.tol, self.U = window, tol, U
        self.gradient, self.probes = [], []  # probes: one list per probe (axial velocity)
        self.ubar = []  # the bulk velocity before the force's correction
        self.iteration_error = math.inf
        self._log = _Tail()
        self._probe = _Tail()
        self.probe_path = probe_path

    def feed(self, log_path):
        lines = self._log.read(log_path)
        # meanVelocityForce prints the gradient twice per iteration; the second is final
        for m in GRADIENT.finditer(lines):
            self.ubar.append(float(m.group(1)))
            self.gradient.append(float(m.group(2)))
        if self.probe_path is not None and Path(self.probe_path).exists():
            for line in self._probe.read(self.probe_path).splitlines():
                if line and not line.startswith("#"):
                    values = [float(v) for v in PROBE_UX.findall(line)]
                    self.probes = self.probes or [[] for _ in values]
                    for column, value in zip(self.probes, values):
                        column.append(value)
        return lines

    def verdict(self):
        g = self.gradient[1::2]
        if any(not math.isfinite(x) for x in g[-self.window:]) or any(
                not math.isfinite(column[-1]) for column in self.probes if column):
            return "unstable", "NaN or Inf in the pressure gradient or the velocity probes"
        fastest = max([abs(x) for x in self.ubar[-2:]] + [abs(c[-1]) for c in self.probes if c], default=0.0)
        if fastest > BLOWUP * self.U:
            return "unstable", (f"diverged: a velocity of {fastest:.3g} m/s, over {BLOWUP:.0f} U, in the "
                                "bulk velocity or the probes")
        scale = max(abs(g[-1]), 1e-300) if g else 1.0
        errors = [remaining_change(g, self.window) / scale]
        errors += [remaining_change(column, self.window) / self.U for column in self.probes]
        self.iteration_error = max(errors)
        return ("ok", "") if self.iteration_error < self.tol else (None, "")


class _Tail:
    """Whole lines appended to a file since the last read."""

    def __init__(self):
        self._pos = 0

    def read(self, path):
        with open(path, errors="replace") as fh:
            fh.seek(self._pos)
            chunk = fh.read()
        cut = chunk.rfind("\n") + 1
        self._pos += len(chunk[:cut].encode(errors="replace"))
        return chunk[:cut]


def request_write_now(case_dir):
    """Edit a copy of controlDict and rename it into place: the solver rereads the file while
    it runs and must never see it half written."""
    path = Path(case_dir) / "system" / "controlDict"
    tmp = path.with_name(".controlDict.next")
    shutil.copy2(path, tmp)
    write_dict(tmp, {"stopAt": "writeNow"})
    os.replace(tmp, path)


def mpi_launcher(ranks):
    """Open MPI's mpirun (the MPI the apt OpenFOAM links) for `ranks` ranks on this node, the
    OpenFOAM environment passed to every rank. SLURM's allocation is not read (the executor's
    job step strips the SLURM_* variables it needs; the rule books the ranks on one node), and
    ranks are not pinned, so that runs sharing a node do not pin onto the same cores."""
    argv = ["mpirun", "-np", str(int(ranks)), "--oversubscribe", "--bind-to", "none",
            "--mca", "ras", "^slurm", "--mca", "plm", "^slurm", "--mca", "mpi_yield_when_idle", "1"]
    argv += [opt for name in FOAM_ENV for opt in ("-x", name)]
    return argv + (["--allow-run-as-root"] if os.geteuid() == 0 else [])


def run_solver(case_dir, app, budget_s, U, window=200, tol=1e-5, ranks=1, case_budget_s=None):
    """Run app in case_dir under the monitor (on `ranks` MPI ranks if > 1); returns FoamRun.
    case_budget_s, the whole run's budget of which budget_s is what is left, names it in the reason."""
    case_dir = Path(case_dir)
    log_path = case_dir / f"log.{app}"
    out = FoamRun(logs=[log_path.name])
    monitor = Monitor(window, tol, U, case_dir / PROBE_FILE)

    def watch(pid):
        """A blow-up ends the run; a steady state asks the solver to write and stop."""
        if FATAL.search(monitor.feed(log_path)):
            out.reason = "solver reported a fatal error: " + _fatal_excerpt(log_path)
        verdict, reason = monitor.verdict()
        if verdict == "unstable":
            return reason
        if verdict == "ok" and not out.converged:
            request_write_now(case_dir)
            out.converged = True
        return None

    argv = mpi_launcher(ranks) + [app, "-parallel"] if ranks > 1 else [app]
    done = run_logged(argv, case_dir, log_path, budget_s, FOAM_ENV, monitor=watch, append=False)
    if done.stopped:
        out.status, out.reason = "unstable", done.stopped
    elif done.timed_out:
        out.status, out.reason = OVER_BUDGET, f"no steady state within the budget of {case_budget_s or budget_s:g} s"
    monitor.feed(log_path)
    out.wall_s = done.wall_s
    out.gradient = monitor.gradient[1::2]
    out.n_steps = len(out.gradient)
    out.iteration_error = monitor.iteration_error
    out.solver_version = _version(log_path)
    if out.status in ("unstable", OVER_BUDGET):
        return out
    if done.returncode != 0 and SIGFPE in Path(log_path).read_text(errors="replace"):
        out.status = "unstable"
        out.reason = f"{app} diverged: floating-point exception (NaN or overflow) after {out.n_steps} iterations"
    elif done.returncode != 0:
        out.status = "failed"
        out.reason = out.reason or f"{app} {exit_words(done.returncode)}: " + _fatal_excerpt(log_path)
    elif not out.converged:
        verdict, reason = monitor.verdict()
        out.converged = verdict == "ok"
        if verdict == "unstable":
            out.status, out.reason = "unstable", reason
            return out
        out.status = "ok" if out.converged else "over_budget"
        out.reason = "" if out.converged else (
            f"no steady state after {out.n_steps} iterations (max_iterations reached): "
            f"pressure gradient or profile still changing (estimated iteration error "
            f"{out.iteration_error:.2g})")
    else:
        out.status = "ok"
    return out


def _version(log_path):
    text = Path(log_path).read_text(errors="replace")[:4000]
    m = VERSION.search(text)
    return "OpenFOAM " + (m.group(1) or m.group(2)) if m else "unknown"


def run(scene, case_dir, budget_s):
    """blockMesh, solver, then cell centres and volumes for the reader. With settings `ranks`
    > 1 the mesh is decomposed by PT-Scotch in parallel (redistributePar: the apt package's
    serial scotchDecomp, which decomposePar loads, is a stub) and the last time reconstructed."""
    start = time.perf_counter()
    ranks = scene.settings.get("ranks", 1)
    before = [(["blockMesh"], 1)]
    after = [["postProcess", "-funcs", "(writeCellCentres writeCellVolumes)", "-latestTime"]]
    if ranks > 1:
        before.append((["redistributePar", "-decompose", "-parallel"], ranks))
        after.insert(0, ["reconstructPar", "-latestTime"])
    logs = [f"log.{argv[0]}" for argv, _ in before]
    for argv, n in before:
        ok, message = run_utility(argv, case_dir, budget_s, n)
        if not ok:
            return FoamRun(reason=message, wall_s=time.perf_counter() - start, logs=logs)
    result = run_solver(case_dir, "simpleFoam", budget_s - (time.perf_counter() - start), scene.U,
                        tol=scene.settings.get("iteration_tolerance", 1e-5), ranks=ranks,
                        case_budget_s=budget_s)
    for argv in after if result.status == "ok" else []:
        ok, message = run_utility(argv, case_dir, 120)
        if not ok:
            result.status, result.reason = "failed", message
            break
    result.wall_s = time.perf_counter() - start
    result.logs = logs + result.logs + [f"log.{argv[0]}" for argv in after]
    result.cores = ranks
    return result
