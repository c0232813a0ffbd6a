"""Run a DPMFoam case in restart chunks under a flux controller on the pressure jump: the
constant-flow-rate driving of pipe DNS (and of OpenFOAM's meanVelocityForce), done between
chunks because DPMFoam ignores fvOptions and v1912 has no flux-controlled jump condition (coded
conditions need compiling).

Each chunk of `chunk_s` writes six times (the sampling chunks every `sample_every` steps); the
mixture bulk velocity U_m = (sum alpha_c u_c V + sum V_p u_p) / sum V at each write gives the
chunk's mean and, by least squares, its rate of change. The section's momentum balance,
L dU_m/dt = J - F, then says which friction F held the chunk; F scaled to the target,
F (U / U_mean)^m (m = n laminar, tau_w ~ U^n; 1.75 turbulent, Blasius), is the jump that holds
U, and the next jump moves half way to it (all the way when the step is over 10 %;
capped to [1/2, 2] of the last). The friction
term is what the earlier ratio-only controllers lacked: at a fixed jump a turbulent C_s 0.3
section slows for seconds while its friction still grows (README, "Driving").

Developed: over the last STEADY_CHUNKS chunks the mean U_m within half of `flux_tolerance` of U
and every chunk mean within it, the jumps within m times the tolerance of each other; and the
mean particle height's trend over the last `settle_window_s` below `settle_rate` R per second
(laminar sedimentation: the Stokes speed, 8e-4 m/s = 0.04 R/s in the CMC, levels off only as
the bed forms, after some 25-40 s; smoke does not wait for it, default does). Then the sampling window
runs in chunks under the same controller, writing the parcels and the liquid every
`sample_every` steps; the mean jump over the window is the result's driving pressure. The
budget stops the controller early (and shortens the window) rather than kill a run with no
samples.
"""

from __future__ import annotations

import math
import re
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from foamlib import FoamCase

from pipebench.runner import RunRecord
from pipebench.status import OVER_BUDGET
from solver_adapters.openfoam.dem_contact import read_parcels
from solver_adapters.openfoam.run import SIGFPE, _fatal_excerpt, _version, run_utility

from . import case_files as rd

WRITES_PER_CHUNK = 6  # points for the chunk's mean and slope
STEADY_CHUNKS = 3  # chunks the flux part of the developed test looks back over
GAIN = 0.5  # share of the way to the balance jump per chunk: the chunk means carry the
# section's own +-1.5 % swings (C_s 0.3 CMC at a fixed jump), which a full step would chase
FULL_STEP = 0.25  # corrections larger than this share are far above those swings: taken whole
SUBCYCLES = re.compile(r"(\d+) move-collide subCycles")
COURANT = re.compile(r"Courant Number mean: \S+ max: (\S+)")


@dataclass
class CfdDemRun(RunRecord):
    jumps: list = field(default_factory=list)        # kinematic jump per chunk, m2/s2
    U_chunk: list = field(default_factory=list)      # mean U_m per chunk, m/s
    friction: list = field(default_factory=list)     # balance friction J - L dU_m/dt per chunk
    y_mean: list = field(default_factory=list)       # mean particle height per chunk, m
    t_chunk: list = field(default_factory=list)      # simulated time at each chunk's end, s
    stop_reason: str = ""                            # why the controller stopped unsteady
    steady: bool = False
    t_window: tuple = (math.nan, math.nan)
    window_jumps: list = field(default_factory=list)  # jump per sampling chunk
    window_U_m: list = field(default_factory=list)   # U_m at every write of the window, m/s
    dt: float = math.nan
    max_subcycles: int = 0
    courant_max: float = 0.0  # largest fluid Courant number DPMFoam printed (the step's bound)
    n_injected: int = 0


def time_dirs(case_dir, after=-1.0):
    out = []
    for p in Path(case_dir).iterdir():
        try:
            t = float(p.name)
        except ValueError:
            continue
        if t > after and p.is_dir():
            out.append((t, p))
    return sorted(out)


def cell_geometry(case_dir):
    """Cell centres (n, 3) and volumes (n,) written at time 0."""
    zero = FoamCase(case_dir)[0]
    C = np.asarray(zero["C"].internal_field, dtype=float)
    V = np.asarray(zero["V"].internal_field, dtype=float)
    return C, V


def mixture_velocity(time_dir, V, d_p):
    """(U_m, mean particle height y, parcel count) at one written time."""
    case = FoamCase(time_dir.parent)
    t = case[time_dir.name]
    U = np.asarray(t[rd.field("U")].internal_field, dtype=float)
    alpha = np.asarray(t[rd.field("alpha")].internal_field, dtype=float)
    _, X, Up = read_parcels(time_dir)
    Vp = math.pi * d_p**3 / 6
    Um = (np.sum(alpha * U[:, 0] * V) + Vp * np.sum(Up[:, 0])) / np.sum(V)
    return float(Um), float(X[:, 1].mean()), len(X)


def chunk_fit(times, values):
    """Mean and least-squares slope (per second) of a chunk's U_m series."""
    t, u = np.asarray(times, dtype=float), np.asarray(values, dtype=float)
    slope = float(np.polyfit(t - t.mean(), u, 1)[0]) if len(t) > 1 else 0.0
    return float(u.mean()), slope


def next_jump(jump, U_mean, slope, U, L, exponent):
    """(next jump, friction F): F = J - L dU_m/dt held the chunk, F (U / U_mean)^m holds U; the
    next jump goes GAIN of the way there (all of it when that is more than FULL_STEP of J), kept
    within [1/2, 2] of this one."""
    friction = max(jump - L * slope, 1e-3 * jump)
    target = friction * (U / max(U_mean, 1e-3 * U)) ** exponent
    gain = 1.0 if abs(target / jump - 1) > FULL_STEP else GAIN
    new = jump + gain * (target - jump)
    return min(max(new, 0.5 * jump), 2.0 * jump), friction


def developed(run, U, tol, exponent, R, settle_rate=0.07, settle_window=0.9):
    """The developed test (module docstring): flux and jump over the last STEADY_CHUNKS
    chunks, the particle height over the last `settle_window` seconds."""
    k = STEADY_CHUNKS
    if len(run.U_chunk) < k:
        return False
    means, jumps = run.U_chunk[-k:], run.jumps[-k:]
    flux = abs(np.mean(means) / U - 1) < 0.5 * tol and all(abs(m / U - 1) < tol for m in means)
    jump = max(jumps) / min(jumps) - 1 < exponent * tol
    return flux and jump and settled(run.t_chunk, run.y_mean, R, settle_rate, settle_window)


def settled(times, heights, R, rate, window):
    """The mean particle height's trend over the last `window` seconds (least squares, at
    least three chunks) below `rate` R per second, or within two standard errors of it: the
    turbulent sections' chunk means scatter by about 0.02 R. False before the run has lasted
    `window` seconds (a slow sedimentation is never judged on a shorter stretch)."""
    t = np.asarray(times, dtype=float)
    if len(t) < 3 or t[-1] < window - 1e-9:
        return False
    keep = t >= t[-1] - window - 1e-9
    keep[-3:] = True
    t, y = t[keep], np.asarray(heights, dtype=float)[keep]
    slope, intercept = np.polyfit(t, y, 1)
    res = y - (slope * t + intercept)
    stderr = math.sqrt(np.sum(res**2) / max(len(t) - 2, 1) / np.sum((t - t.mean()) ** 2))
    return abs(slope) < rate * R + 2 * stderr


def jump_exponent(scene):
    return 1.75 if scene.turbulence is not None else scene.rheology.n


def run(scene, case_dir, budget_s):
    """blockMesh, cell geometry, warm-started fields, controller chunks, sampling window."""
    case_dir = Path(case_dir)
    start = time.perf_counter()
    s = scene.settings
    out = CfdDemRun(logs=["log.blockMesh", "log.DPMFoam"], dt=rd.fluid_dt(s))
    left = lambda: budget_s - (time.perf_counter() - start)  # noqa: E731
    ok, msg = run_utility(["blockMesh"], case_dir, left())
    if ok:
        ok, msg = run_utility(["postProcess", "-funcs", "(writeCellCentres writeCellVolumes)",
                           "-time", "0"], case_dir, left())
    if not ok:
        out.reason, out.wall_s = msg, time.perf_counter() - start
        return out
    C, V = cell_geometry(case_dir)
    jump = rd.initial_jump(scene)
    rd.write_fields(case_dir, scene, C, jump)
    loop = _Loop(scene, case_dir, out, V, left)
    chunk_steps = max(WRITES_PER_CHUNK, round(s.get("chunk_s", 0.2) / out.dt / WRITES_PER_CHUNK)
                      * WRITES_PER_CHUNK)
    every = int(s.get("sample_every", 10))
    window_steps = max(every, round(s.get("window_s", 0.5) / out.dt) // every * every)
    window_chunk = max(every, min(window_steps, round(chunk_steps / every) * every))
    out.stop_reason = f"max_chunks ({int(s.get('max_chunks', 10))}) reached"
    for _ in range(int(s.get("max_chunks", 10))):
        # keep what the sampling window needs: a run out of budget still samples and says so
        if not loop.affords(chunk_steps + window_steps):
            out.stop_reason = f"budget_s ({budget_s:g} s) would not hold another chunk"
            break
        out.jumps.append(jump)
        ok, msg, jump = loop.chunk(jump, chunk_steps, chunk_steps // WRITES_PER_CHUNK)
        if not ok:
            return _end(out, msg, start, OVER_BUDGET if "budget" in msg else "failed")
        if msg:
            return _end(out, msg, start, "unstable")
        _keep_latest(case_dir)
        if developed(out, scene.U, s.get("flux_tolerance", 0.02), jump_exponent(scene),
                     scene.geometry.R, s.get("settle_rate", 0.07), s.get("settle_window_s", 0.9)):
            out.steady, out.stop_reason = True, ""
            break
    if not out.jumps:
        return _end(out, "budget_s too small for one chunk", start, "over_budget")
    if not loop.affords(window_steps, margin=1.3):
        # a short window with samples beats a full one killed by the budget (no profiles)
        window_steps = max(every, int(left() / (1.3 * loop.step_s)) // every * every)
    ok, msg, jump = _sample_window(loop, jump, window_steps, window_chunk, every)
    if not ok:
        return _end(out, msg, start, OVER_BUDGET if "budget" in msg else "failed")
    if msg:
        return _end(out, msg, start, "unstable")
    out.jumps.append(jump)
    return _end(out, "", start, "ok")


def _sample_window(loop, jump, window_steps, window_chunk, every):
    """The sampling window in chunks of window_chunk steps, the controller still on."""
    out = loop.out
    out.t_window = (loop.t, loop.t + window_steps * out.dt)
    while loop.t < out.t_window[1] - 0.5 * out.dt:
        steps = min(window_chunk, round((out.t_window[1] - loop.t) / out.dt))
        if steps < every:
            # DPMFoam writes at multiples of `every` time steps from t = 0, so a chunk shorter
            # than that after a write writes nothing: the window ends at the last write
            out.t_window = (out.t_window[0], loop.t)
            break
        out.window_jumps.append(jump)
        ok, msg, jump = loop.chunk(jump, steps, every, sampling=True)
        if not ok or msg:
            return ok, msg, jump
    return True, "", jump


class _Loop:
    """One controller chunk after another: run, measure U_m at each write, next jump."""

    def __init__(self, scene, case_dir, out, V, left):
        self.scene, self.case_dir, self.out, self.V, self.left = scene, case_dir, out, V, left
        self.t, self.step_s = 0.0, math.nan  # simulated time, measured wall s per fluid step

    def affords(self, steps, margin=1.2):
        return not math.isfinite(self.step_s) or self.left() >= margin * self.step_s * steps

    def chunk(self, jump, steps, write_every, sampling=False):
        """(ok, message, next jump): ok False when DPMFoam failed, a message with ok True when
        the mixture velocity is not finite."""
        out, scene = self.out, self.scene
        began, steps_before = time.perf_counter(), out.n_steps
        ok, msg, diverged = _chunk(self.case_dir, out, self.t, steps, write_every, self.left())
        self.step_s = (time.perf_counter() - began) / max(1, out.n_steps - steps_before)
        if diverged:
            return True, msg, jump
        if not ok:
            return ok, msg, jump
        written = time_dirs(self.case_dir, after=self.t + 0.5 * out.dt)
        if not written:
            return False, f"DPMFoam wrote no time in {steps} steps from t = {self.t:g} s (writes every {write_every})", jump
        samples = [(t, *mixture_velocity(p, self.V, scene.particles.d_p)) for t, p in written]
        self.t = written[-1][0]
        if not all(math.isfinite(u) for _, u, _, _ in samples):
            return True, "NaN in the mixture velocity", jump
        mean, slope = chunk_fit([x[0] for x in samples], [x[1] for x in samples])
        new, friction = next_jump(jump, mean, slope, scene.U, scene.geometry.length,
                                  jump_exponent(scene))
        if sampling:
            out.window_U_m.extend(x[1] for x in samples)
        else:
            out.U_chunk.append(mean)
            out.friction.append(friction)
            out.y_mean.append(float(np.mean([x[2] for x in samples])))
            out.t_chunk.append(self.t)
        rd.write_jump(written[-1][1] / "p", new)
        return True, "", new


def _chunk(case_dir, out, t, steps, write_every, budget_s):
    """(ok, message, diverged): diverged when FOAM_SIGFPE trapped a NaN or an overflow."""
    if budget_s <= 0:
        return False, "no budget left for the next chunk", False
    rd.write_control(case_dir, out.dt, t, t + steps * out.dt, write_every)
    log = Path(case_dir) / "log.DPMFoam"
    mark = log.stat().st_size if log.exists() else 0
    ok, msg = run_utility(["DPMFoam"], case_dir, budget_s)
    text = log.read_text(errors="replace")
    if out.solver_version == "unknown":
        out.solver_version = _version(log)
    new = text[mark:]
    out.n_steps += new.count("\nTime = ")
    out.max_subcycles = max([out.max_subcycles] + [int(n) for n in SUBCYCLES.findall(new)])
    out.courant_max = max([out.courant_max] + [float(c) for c in COURANT.findall(new)])
    if not out.n_injected:
        m = re.search(r"parcels added\s*=\s*(\d+)", new)
        out.n_injected = int(m.group(1)) if m else 0
    if SIGFPE in new:
        return False, f"DPMFoam diverged: floating-point exception (NaN or overflow) after t = {t:g} s", True
    if ok and "FOAM FATAL" in new:
        return False, "DPMFoam reported a fatal error: " + _fatal_excerpt(log), False
    return ok, msg, False


def _keep_latest(case_dir):
    """Controller chunks need only the latest time to restart from."""
    dirs = time_dirs(case_dir, after=0.0)
    for _, p in dirs[:-1]:
        shutil.rmtree(p)


def _end(out, reason, start, status):
    out.status, out.reason = status, reason
    out.wall_s = time.perf_counter() - start
    return out
