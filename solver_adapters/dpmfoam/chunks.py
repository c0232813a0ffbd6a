"""Run a DPMFoam case in restart chunks: a flux controller on the pressure jump, then a
sampling window.

DPMFoam ignores fvOptions and v1912 has no flux-controlled jump condition (coded conditions
need compiling), so the controller lives here. Each chunk of `chunk_s` writes six times; the
mixture bulk velocity U_m = (sum alpha_c u_c V + sum V_p u_p) / sum V at the 2nd, 4th and 6th
write gives, by Aitken's delta-squared, the value it is relaxing to (the last write when they do
not relax geometrically), and the jump is scaled by (U / U_pred)^(m/2), the factor capped to
[2/3, 3/2], m = n for the laminar power law (tau_w ~ U^n) and 1.75 turbulent (Blasius).

Steady: the chunk's mean U_m within half of `flux_tolerance` of U, the predicted U_m and the
change over the chunk within `flux_tolerance`, and the mean particle height moved
less than 2 % of R (laminar sedimentation, v_s ~ 5e-4 m/s, takes R / v_s ~ 40 s: the height
history is recorded). Then a sampling window of `window_s` runs at the final jump, writing the
parcels every `sample_every` steps and averaging the liquid velocity (fieldAverage). The budget
stops the controller early (and shortens the window) rather than kill a run with no samples.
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
from solver_adapters.openfoam.dem_contact import read_parcels
from solver_adapters.openfoam.run import _fatal_excerpt, _version, run_utility

from . import case_files as rd

WRITES_PER_CHUNK = 6  # the predictor takes every second write: three equally spaced points
SETTLE_FRACTION = 0.02  # steady: mean particle height moved less than this times R in a chunk
MAX_RATIO = 0.95  # slower relaxation than this over a third of a chunk: too noisy to extrapolate
SUBCYCLES = re.compile(r"(\d+) move-collide subCycles")


@dataclass
class CfdDemRun(RunRecord):
    jumps: list = field(default_factory=list)        # kinematic jump per chunk, m2/s2
    U_chunk: list = field(default_factory=list)      # last measured U_m per chunk, m/s
    U_predicted: list = field(default_factory=list)  # controller's predicted U_m per chunk
    y_mean: list = field(default_factory=list)       # mean particle height per chunk, m
    stop_reason: str = ""                            # why the controller stopped unsteady
    steady: bool = False
    t_window: tuple = (math.nan, math.nan)
    dt: float = math.nan
    max_subcycles: int = 0
    n_injected: int = 0
    layout: dict = field(default_factory=dict)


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


def predicted_limit(series):
    """The value a geometrically relaxing series tends to (Aitken on three equally spaced
    points: the 2nd, 4th and 6th write of a chunk), else its last value."""
    if len(series) < 5:
        return series[-1]
    a, b, c = series[-5], series[-3], series[-1]
    d1, d2 = b - a, c - b
    if d1 == 0 or d2 == 0 or d2 / d1 <= 0 or d2 / d1 >= MAX_RATIO:
        return c
    return c - d2 * d2 / (d2 - d1)


GAIN = 0.5  # half the correction per chunk: the full one overshot by 6 % in the turbulent runs


def next_jump(jump, predicted, U, exponent):
    """(U / U_pred)^(GAIN m) times the jump, the factor kept within [2/3, 3/2]. The turbulent
    section answers a jump change over about 1 s, three chunks, so the full correction
    overshot (Re 7800: U_m to 1.06 U, window -2.2 %); a secant on (jump, U_pred) pairs chased
    the chunk-to-chunk noise (it doubled the jump while U_m moved 0.1 %)."""
    factor = (U / max(predicted, 1e-3 * U)) ** (GAIN * exponent)
    return jump * min(max(factor, 2.0 / 3.0), 1.5)


def jump_exponent(scene):
    return 1.75 if scene.turbulence is not None else scene.rheology.n


def run(scene, case_dir, budget_s):
    """blockMesh, cell geometry, warm-started fields, controller chunks, sampling window."""
    case_dir = Path(case_dir)
    start = time.perf_counter()
    s = scene.settings
    out = CfdDemRun(logs=["log.blockMesh", "log.DPMFoam"], dt=float(s.get("dt", 1e-3)))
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
    d_p, U = scene.particles.d_p, scene.U
    chunk_steps = max(WRITES_PER_CHUNK, round(s.get("chunk_s", 0.2) / out.dt / WRITES_PER_CHUNK)
                      * WRITES_PER_CHUNK)
    tol, t = s.get("flux_tolerance", 0.02), 0.0
    y_prev = None
    window_steps = max(1, round(s.get("window_s", 0.5) / out.dt))
    every = int(s.get("sample_every", 10))
    window_steps = max(every, window_steps // every * every)
    step_s = math.nan  # measured wall time per fluid step
    out.stop_reason = f"max_chunks ({int(s.get('max_chunks', 10))}) reached"
    for _ in range(int(s.get("max_chunks", 10))):
        # keep what the sampling window needs: a run out of budget still samples and says so
        if math.isfinite(step_s) and left() < 1.2 * step_s * (chunk_steps + window_steps):
            out.stop_reason = f"budget_s ({budget_s:g} s) would not hold another chunk"
            break
        out.jumps.append(jump)
        began, steps_before = time.perf_counter(), out.n_steps
        ok, msg = _chunk(case_dir, out, t, chunk_steps, chunk_steps // WRITES_PER_CHUNK, left())
        step_s = (time.perf_counter() - began) / max(1, out.n_steps - steps_before)
        if not ok:
            return _end(out, msg, start, "timeout" if "budget" in msg else "failed")
        written = time_dirs(case_dir, after=t + 0.5 * out.dt)
        samples = [mixture_velocity(p, V, d_p) for _, p in written]
        t = written[-1][0]
        series = [u for u, _, _ in samples]
        y_now = np.mean([y for _, y, _ in samples])
        if not all(math.isfinite(u) for u in series):
            return _end(out, "NaN in the mixture velocity", start, "unstable")
        predicted = predicted_limit(series)
        out.U_chunk.append(series[-1])
        out.U_predicted.append(predicted)
        out.y_mean.append(float(y_now))
        settled = y_prev is not None and abs(y_now - y_prev) < SETTLE_FRACTION * scene.geometry.R
        y_prev = y_now
        _keep_latest(case_dir)
        # the chunk mean within half the tolerance leaves the window room to wander (measured,
        # C_s 0.3 CMC: U_m swings +-3 % from chunk to chunk; last value within the whole band:
        # steady at -1.9 %, -3.3 % over the window)
        chunk_mean = float(np.mean(series))
        drift = abs(series[-1] - series[0]) / U  # a trend inside the chunk is not steady yet
        if abs(chunk_mean / U - 1) < 0.5 * tol and abs(predicted / U - 1) < tol \
                and drift < tol and settled:
            out.steady, out.stop_reason = True, ""
            break
        jump = next_jump(jump, predicted, U, jump_exponent(scene))
        rd.write_jump(time_dirs(case_dir)[-1][1] / "p", jump)
    if not out.jumps:
        return _end(out, "budget_s too small for one chunk", start, "over_budget")
    out.jumps.append(jump)
    if math.isfinite(step_s) and left() < 1.3 * step_s * window_steps:
        # a short window with samples beats a full one killed by the budget (no profiles)
        window_steps = max(every, int(left() / (1.3 * step_s)) // every * every)
    out.t_window = (t, t + window_steps * out.dt)
    ok, msg = _chunk(case_dir, out, t, window_steps, every, left(), sampling=True)
    if not ok:
        return _end(out, msg, start, "timeout" if "budget" in msg else "failed")
    out.status = "ok"
    return _end(out, "", start, "ok")


def _chunk(case_dir, out, t, steps, write_every, budget_s, sampling=False):
    if budget_s <= 0:
        return False, "no budget left for the next chunk"
    rd.write_control(case_dir, out.dt, t, t + steps * out.dt, write_every, sampling)
    log = Path(case_dir) / "log.DPMFoam"
    mark = log.stat().st_size if log.exists() else 0
    ok, msg = run_utility(["DPMFoam"], case_dir, budget_s)
    text = log.read_text(errors="replace")
    if out.solver_version == "unknown":
        out.solver_version = _version(log)
    new = text[mark:]
    out.n_steps += new.count("\nTime = ")
    out.max_subcycles = max([out.max_subcycles] + [int(n) for n in SUBCYCLES.findall(new)])
    if not out.n_injected:
        m = re.search(r"parcels added\s*=\s*(\d+)", new)
        out.n_injected = int(m.group(1)) if m else 0
    if ok and ("FOAM FATAL" in new or "sigFpe" in new):
        return False, "DPMFoam reported a fatal error: " + _fatal_excerpt(log)
    return ok, msg


def _keep_latest(case_dir):
    """Controller chunks need only the latest time to restart from."""
    dirs = time_dirs(case_dir, after=0.0)
    for _, p in dirs[:-1]:
        shutil.rmtree(p)


def _end(out, reason, start, status):
    out.status, out.reason = status, reason
    out.wall_s = time.perf_counter() - start
    return out
