"""The run driver: LAMMPS through its Python module, in chunks, checked after every chunk.

Run as `python -m solver_adapters.lammps.drive CASE_DIR BUDGET_S` in a child process (run.py
starts it with `<venv>/lib` on LD_LIBRARY_PATH, which the LAMMPS module needs, and kills it if
it outlives its budget), so a crash inside LAMMPS can never take the workflow down. On N MPI
ranks (`mpiexec -n N`, regime setting `ranks`) every rank runs this driver (World).

Chunks are a tenth of the steady-state window, but at most CHUNK_WALL_S of wall time (the
first, FIRST_CHUNK steps, measures the speed), so the budget holds to a few seconds. After
every chunk the fluid particles are checked:
NaN/Inf in position, velocity or density; density variation max |rho - rho0|/rho0 > 1 %
(paper criterion); kinetic energy above `ke_blowup_factor` times the reference profile's;
a fluid particle beyond R + dp (through the wall) or lost. A tripped check ends the run as
`unstable` with its reason.

Steady state: the window means of the flux, the drive and the binned profile (analysis.binning,
40 sections) over the last STEADY_WINDOWS windows (never the first, which holds the start) show
no trend beyond `steady_tolerance` per window plus their own statistical scatter, and the flux
is within FLUX_TOLERANCE of U (window_steady). Then windows are sampled, each of them tested
again (a failed test discards the samples), until the sampled profile's standard error is below
the larger of `sample_se_target` U and `sample_se_fraction` of its RMS error against the
reference, or `max_sample_windows` are sampled: up to MAX_SNAPSHOTS
evenly spaced snapshots of the fluid particles (y, z, u) per window are kept for the reader,
which bins them like PEPT samples. When the budget ends first: `over_budget`, and the samples
of the last window are kept so that the reader can still report how far the profile got.

Writes `outcome.json` (status, reason, steps, times, density variation, flux) and
`samples.npz`, and one line per chunk to `monitor.jsonl`.
"""

from __future__ import annotations

import ctypes
import json
import math
import os
import sys
import time
import warnings
from pathlib import Path

import numpy as np

from pipebench.binning import bin_lagrangian
from pipebench.tables import atomic_file

RESERVE_S = 2.0  # kept from the budget for writing the samples


class FluxController:
    """a = a0 + (a0/U) (kp e + integral(e) dt / T_i), e = U - flux: PI control of a plant
    whose slowest mode has time constant T (control_time), T dU/dt = (U/a0) a - U. With kp =
    2k - 1 and T_i = T/k^2 the closed loop is critically damped with both poles at -k/T; k = 2
    settles twice as fast as the plant alone (a constrained flux also leaves the profile's
    faster shape modes as the slowest transient) while a chunk (0.12 T) stays well inside the
    loop's time scale."""

    K = 2.0

    def __init__(self, ctl):
        self.a0, self.U, self.T = ctl["drive"], ctl["U"], ctl["control_time"]
        self.integral = 0.0

    def __call__(self, flux, elapsed):
        e = self.U - flux
        self.integral += e * elapsed
        kp, ti = 2 * self.K - 1, self.T / self.K**2
        return self.a0 * (1 + (kp * e + self.integral / ti) / self.U)


class Checks:
    def __init__(self, ctl):
        self.ctl = ctl
        self.ke_ref = None

    def __call__(self, snap, n_expected):
        c = self.ctl
        if len(snap["u"]) != n_expected:
            return f"particles lost: {n_expected - len(snap['u'])} fluid particles left the box"
        for name in ("y", "z", "u", "v", "w", "rho"):
            if not np.all(np.isfinite(snap[name])):
                return f"NaN or Inf in {name}"
        if snap["drho"] > c["density_limit"]:
            return (f"density variation {snap['drho']:.4f} above {c['density_limit']:.2f} "
                    "(paper criterion)")
        if snap["ke"] > c["ke_blowup_factor"] * self.ke_ref:
            return f"kinetic energy blow-up: {snap['ke'] / self.ke_ref:.3g} times the reference profile's"
        r_max = float(np.hypot(snap["y"], snap["z"]).max())
        if r_max > c["R"] + c["dp"]:
            return f"a fluid particle left the pipe: r = {r_max / c['R']:.4f} R (limit R + dp)"
        if c.get("coupled"):
            if not snap["sphere_finite"]:
                return "NaN or Inf in a sphere's position or velocity"
            if snap["n_spheres"] != c["n_spheres"] or snap["spheres_out"]:
                return f"spheres lost: {c['n_spheres'] - snap['n_spheres'] + snap['spheres_out']} left the pipe"
            if snap["overlap"] > c["overlap_limit"]:
                return f"sphere overlap {snap['overlap']:.3g} d_p above {c['overlap_limit']:g} d_p"
        return ""


class World:
    """The MPI ranks of one run. Every rank runs this driver and issues the same LAMMPS
    commands, so every decision must come out the same on all of them: the snapshots are
    gathered (the same arrays on every rank, in atom ID order, serial or not), and the one
    rank-dependent input, the wall clock, is agreed on as its maximum over the ranks; rank 0
    writes the files."""

    # MPICH's handles (its mpi.h): the venv's libmpi is the MPI that LAMMPS loaded
    COMM_WORLD, DOUBLE, MAX = 0x44000000, 0x4C00080B, 0x58000001

    def __init__(self, lmp, start):
        self.lmp, self.start = lmp, start
        self.rank, self.size = lmp.extract_setting("world_rank"), lmp.extract_setting("world_size")
        self.mpi = ctypes.CDLL(str(Path(sys.prefix) / "lib" / "libmpi.so.12")) if self.size > 1 else None

    def elapsed(self):
        """Wall seconds since the start, the largest over the ranks."""
        mine = ctypes.c_double(time.perf_counter() - self.start)
        if self.mpi is None:
            return mine.value
        agreed = ctypes.c_double()
        rc = self.mpi.MPI_Allreduce(ctypes.byref(mine), ctypes.byref(agreed), 1, self.DOUBLE, self.MAX,
                                    self.COMM_WORLD)
        if rc != 0:
            raise RuntimeError(f"MPI_Allreduce of the wall clock failed with code {rc}")
        return agreed.value

    def gather(self, name, count=1, dtype=1):
        """A per-atom quantity of all atoms, by atom ID (count columns; dtype 0 int, 1 double)."""
        data = np.ctypeslib.as_array(self.lmp.gather(name, dtype, count)).copy()
        return data.reshape(-1, count) if count > 1 else data

    def open(self, path, mode="w"):
        """path on rank 0, nowhere on the others."""
        return open(path if self.rank == 0 else os.devnull, mode)


def snapshot(world, ctl):
    """Fluid particles' cross-section position, velocity, density and the check numbers; for
    SPH-DEM (ctl `coupled`) also the spheres' positions and axial velocities, the largest sphere
    overlap, the coupling's porosity range, and the mixture flux."""
    types = world.gather("type", dtype=0)
    f = types == 1
    x = world.gather("x", 3)
    v = world.gather("v", 3)
    rho = world.gather("rho")[f]
    coupled = bool(ctl.get("coupled"))
    eps = world.gather("d_sph_eps")[f] if coupled else 1.0
    if ctl.get("scheme") == "edac":
        # EDAC's density is a summation over the particles; its compressibility is the pressure
        # over rho0 c0^2 (it starts at 0), the density change a Tait fluid would need for it
        p = world.gather("esph")[f]
        dev = p / (ctl["rho0"] * ctl["c0"] ** 2)
    else:
        dev = rho / (eps * ctl["rho0"]) - 1  # the true density (SPH-DEM: rho is eps rho)
    xf, vf = x[f], v[f]
    with np.errstate(invalid="ignore"):
        worst = int(np.argmax(np.abs(dev)))  # a NaN wins argmax; the checks report it by name
        ke = float(0.5 * np.sum(vf * vf))  # per unit particle mass
        # cross-stream velocity of an axial laminar flow is all particle disorder
        v_cross = float(np.sqrt(np.mean(vf[:, 1] ** 2 + vf[:, 2] ** 2)))
    profile = bin_lagrangian(xf[:, 1], xf[:, 2], vf[:, 0], ctl["R"])[0]
    snap = {"y": xf[:, 1], "z": xf[:, 2], "u": vf[:, 0], "v": vf[:, 1], "w": vf[:, 2], "rho": rho,
            "drho": float(abs(dev[worst])), "drho_rms": float(np.sqrt(np.mean(dev**2))),
            "drho_mean": float(np.mean(dev)),
            # where the largest density deviation sits (r/R), to tell a wall layer from the bulk
            "r_drho": float(np.hypot(xf[worst, 1], xf[worst, 2])) / ctl["R"], "ke": ke, "v_cross": v_cross,
            "profile": profile, "flux": profile_flux(xf[:, 1], xf[:, 2], vf[:, 0], ctl["R"]),
            "flux_particles": float(np.mean(vf[:, 0]))}
    if coupled:
        snap.update(sphere_snapshot(world, ctl, types, x, v, f, eps, rho))
    return snap


def profile_flux(y, z, u, R):
    """Bulk velocity of the particles' axial velocities u at (y, z): the area mean of u over the
    disc, integral_0^1 u d(r^2/R^2) by the trapezoid rule over the particles sorted by r^2, with
    the no-slip u = 0 at r = R (and u held flat from the innermost particle to the axis).

    The particles' plain mean is not the flux: in a laminar pipe they stay near the lattice's
    radii, so it weighs each radius by its share of lattice points instead of its area (the
    exact profile's plain mean at the lattice's particles is 0.984 U at D/dp 10, 1.026 U at 15),
    which showed as a uniform offset of the whole profile against the exact one at the same U. The equal-area
    sections' mean is no better at D/dp 10: lattice radii leave some sections empty."""
    s = np.minimum((y * y + z * z) / (R * R), 1.0)
    order = np.argsort(s)
    s = np.concatenate([[0.0], s[order], [1.0]])
    v = np.concatenate([[u[order[0]]], u[order], [0.0]])
    return float(np.sum(0.5 * (v[1:] + v[:-1]) * np.diff(s)))


def sphere_snapshot(world, ctl, types, x, v, f, eps, rho):
    """The spheres' part of an SPH-DEM snapshot; the flux is the mixture's, liquid volume
    m eps / rho plus sphere volume, over the section's volume."""
    lmp = world.lmp
    s = types == ctl["solid_type"]
    mass = world.gather("rmass")
    radius = world.gather("radius")[s]
    xs, vs = x[s], v[s]
    vol_f = mass[f] * eps / rho
    vol_s = 4.0 / 3.0 * np.pi * radius**3
    R, L = ctl["R"], ctl["length"]
    flux = (np.sum(vol_f * v[f, 0]) + np.sum(vol_s * vs[:, 0])) / (np.pi * R * R * L)
    r = np.hypot(xs[:, 1], xs[:, 2])
    wall = float(np.max(r + radius - R, initial=0.0)) / ctl["d_p"]
    d = xs[:, None, :] - xs[None, :, :]
    d[..., 0] -= L * np.round(d[..., 0] / L)
    gap = np.linalg.norm(d, axis=-1) - (radius[:, None] + radius[None, :])
    np.fill_diagonal(gap, np.inf)
    pair = float(max(-gap.min(), 0.0)) / ctl["d_p"] if len(xs) > 1 else 0.0
    fix = [lmp.extract_fix("couple", 0, 1, k) for k in (0, 1, 2, 7)]
    snap = {"sx": np.mod(xs[:, 0], L), "sy": xs[:, 1], "sz": xs[:, 2], "su": vs[:, 0], "flux": float(flux),
            "n_spheres": int(s.sum()), "spheres_out": int(np.sum(r > R)),
            "sphere_finite": bool(np.all(np.isfinite(xs)) and np.all(np.isfinite(vs))),
            "overlap": max(pair, wall), "eps_min": fix[0], "eps_max": fix[1], "eps_clamped": fix[2],
            "uncorrected": fix[3]}
    if ctl.get("scheme") != "edac":  # EDAC's density is a summation, not evolved
        # the fluid's superficial volumes, which fill the closed section: their sum is fixed
        snap["fluid_volume"] = float(np.sum(mass[f] / rho))
    return snap


# The steady test looks at the last STEADY_WINDOWS window means, per quantity (flux, drive,
# each of the 40 sections), in two ways: a least-squares line through them (its slope is the
# change per window, the scatter about it the noise), and the last window against the mean of
# the ones before (the noise from their own scatter), which a jump into the last window (a
# lattice break-up) fails even where it inflates the line's scatter. Chunks inside a window
# are too close to be independent (README, "Run, checks and the steady test"), so the windows
# are the batches: 2 degrees of freedom per quantity, pooled over the sections for the profile.
STEADY_WINDOWS = 4
# steady: the change exceeds the tolerance (over U, over a0 for the drive) by at most Z times
# its standard error; for the profile the RMS over the sections of that excess against the
# RMS standard error. Noise alone passes the profile tests with near certainty (RMS of 40
# normal draws: 1 +- 0.11 sigma), each scalar test 19 times in 20 (4.3: the 95 % point of t
# with 2 degrees of freedom); a straight trend without noise must be below the tolerance per
# window, as in the plain test.
PROFILE_Z, SCALAR_Z = 2.0, 4.3
# and the flux must be at its target: with 2 degrees of freedom a controller still catching up
# (a curved approach) can pass as scatter (README, "Known limits")
FLUX_TOLERANCE = 0.01
_T = np.arange(STEADY_WINDOWS) - (STEADY_WINDOWS - 1) / 2  # centred window index


def trend(means):
    """Slope per window and its standard error from a least-squares line through the window
    means (axis 0; NaN where a section was empty)."""
    m = np.asarray(means, dtype=float)
    t = _T.reshape((-1,) + (1,) * (m.ndim - 1))
    slope = np.sum(t * (m - m.mean(axis=0)), axis=0) / np.sum(_T**2)
    resid = m - m.mean(axis=0) - slope * t
    se = np.sqrt(np.sum(resid**2, axis=0) / (len(m) - 2) / np.sum(_T**2))
    return slope, se


def last_jump(means):
    """The last window mean minus the mean of the ones before, and its standard error from
    their scatter."""
    m = np.asarray(means, dtype=float)
    before = m[:-1]
    k = len(before)
    return m[-1] - before.mean(axis=0), before.std(axis=0, ddof=1) * math.sqrt(1 + 1 / k)


def window_change(windows, U, a0):
    """Largest slope per window of the flux and of the binned profile (over U) and of the
    drive (over a0) over the last STEADY_WINDOWS windows; inf with fewer windows."""
    if len(windows) < STEADY_WINDOWS:
        return math.inf
    last = windows[-STEADY_WINDOWS:]
    change = []
    for key, scale in (("flux", U), ("profile", U), ("drive", a0)):
        slope = np.abs(trend([w[key] for w in last])[0])
        slope = slope[np.isfinite(slope)] if np.ndim(slope) else slope
        change.append(float(np.max(slope)) / scale if np.size(slope) else math.inf)
    return max(change)


def window_steady(windows, U, a0, tolerance):
    """True when the last window's flux is within FLUX_TOLERANCE of U and the last
    STEADY_WINDOWS window means show no trend and no jump into the last window beyond the
    tolerance plus their own statistical scatter (PROFILE_Z, SCALAR_Z)."""
    if len(windows) < STEADY_WINDOWS:
        return False
    last = windows[-STEADY_WINDOWS:]
    if abs(last[-1]["flux"] - U) > FLUX_TOLERANCE * U:
        return False
    for test in (trend, last_jump):
        for key, scale in (("flux", U), ("drive", a0)):
            change, se = test([w[key] for w in last])
            if max(abs(change) - tolerance * scale, 0.0) > SCALAR_Z * se:
                return False
        change, se = test([w["profile"] for w in last])
        ok = np.isfinite(change)
        if not ok.any():
            return False
        excess = np.maximum(np.abs(change[ok]) - tolerance * U, 0.0)
        if np.sqrt(np.mean(excess**2)) > PROFILE_Z * np.sqrt(np.mean(se[ok] ** 2)):
            return False
    return True


def profile_noise(windows):
    """Standard deviation of one window's mean profile, per section, from the successive
    differences of the window means (von Neumann; the windows are steady here, so a trend
    does not inflate it)."""
    m = np.asarray([w["profile"] for w in windows], dtype=float)
    return np.sqrt(section_mean(np.diff(m, axis=0) ** 2) / 2)


def section_mean(rows):
    """Mean over the rows (axis 0) per section, NaN and silent where a section never held a
    particle."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.nanmean(np.asarray(rows, dtype=float), axis=0)


def sampling_se(steady, n_sampled, U):
    """RMS and largest over the sampled sections of the sampled profile's standard error over
    U: one window's noise (profile_noise over the steady windows) over sqrt(windows sampled)."""
    se = profile_noise(steady) / math.sqrt(max(n_sampled, 1))
    se = se[np.isfinite(se)]
    if not se.size:
        return math.nan, math.nan
    return float(np.sqrt(np.mean(se**2))) / U, float(se.max()) / U


CHUNK_WALL_S = 5.0  # a chunk's wall time at most, so the budget is kept to a few seconds
FIRST_CHUNK = 10  # steps of the first chunk, which measures the speed
MAX_SNAPSHOTS = 10  # per window, kept for the reader


class Windows:
    """Chunks grouped into windows of at least window_steps steps. Per window the mean flux,
    binned profile and drive over its chunks, and up to MAX_SNAPSHOTS evenly spaced chunks
    (particle snapshots) for the reader."""

    def __init__(self, ctl):
        self.ctl, self.done, self.chunks, self.steps = ctl, [], [], 0

    def add(self, steps, flux, snap, a):
        """Add a chunk; True when it completes a window."""
        self.chunks.append({"flux": flux, "profile": snap["profile"], "snap": snap, "drive": a,
                            "height": sphere_height(snap, self.ctl)})
        self.steps += steps
        if self.steps < self.ctl["window_steps"]:
            return False
        self.done.append(window_summary(self.chunks))
        self.chunks, self.steps = [], 0
        return True

    def partial(self):
        """The unfinished window's chunks, evenly thinned (an over_budget run without one)."""
        return thin(self.chunks)


def thin(chunks):
    keep = np.unique(np.linspace(0, len(chunks) - 1, min(MAX_SNAPSHOTS, len(chunks))).round().astype(int))
    return [chunks[k] for k in keep] if chunks else []


def sphere_height(snap, ctl):
    """SPH-DEM: the spheres' mean height against gravity across the pipe, over R (NaN without
    spheres or gravity)."""
    down = ctl.get("down")
    if not ctl.get("coupled") or down is None or not len(snap.get("sy", ())):
        return math.nan
    return -float(np.mean(snap["sy"] * down[0] + snap["sz"] * down[1])) / ctl["R"]


def settle_trend(windows, ctl):
    """The least-squares trend of the window mean sphere height, R per s, over the windows of the
    last settle_window_s (at least two, the first window excluded); NaN until the windows after
    the first span settle_window_s, so that a slow sedimentation is never judged on a shorter
    stretch than the setting names."""
    span = ctl["window_steps"] * ctl["dt"]
    n = max(2, math.ceil(ctl["settle_window_s"] / span - 1e-9))
    h = np.array([w["height"] for w in windows[1:]][-n:])
    if len(h) < n or not np.all(np.isfinite(h)):
        return math.nan
    return float(np.polyfit(np.arange(len(h)) * span, h, 1)[0])


def window_summary(chunks):
    w = {key: float(np.mean([c[key] for c in chunks])) for key in ("flux", "drive", "height")}
    w["profile"] = section_mean([c["profile"] for c in chunks])
    w["kept"] = thin(chunks)
    return w


def next_chunk(ctl, steps_per_s, remaining_s):
    """Steps of the next chunk: a tenth of the window (chunks_per_window), at most CHUNK_WALL_S
    of wall time and what the budget has left."""
    if not math.isfinite(steps_per_s):
        return FIRST_CHUNK
    fit = int(steps_per_s * min(CHUNK_WALL_S, max(remaining_s, 0.0)))
    return max(1, min(ctl["window_steps"] // ctl["chunks_per_window"], fit))


def drive(case_dir, budget_s):
    from lammps import lammps

    case_dir = Path(case_dir)
    ctl = json.loads((case_dir / "control.json").read_text())
    start = time.perf_counter()
    out = {"status": "failed", "reason": "", "n_steps": 0, "density_variation_run_max": 0.0,
           "steady": False, "steady_change": math.inf, "setup_s": math.nan, "steps_per_s": math.nan,
           "steady_step": None, "sampled_windows": 0, "sampling_restarts": 0}
    lmp = lammps(cmdargs=["-log", "log.lammps", "-screen", "none", "-nocite"])
    world = World(lmp, start)
    out["ranks"] = world.size
    windows, sampled = Windows(ctl), []
    with world.open(case_dir / "monitor.jsonl") as monitor:
        try:
            chunk_loop(world, ctl, out, windows, sampled, monitor, budget_s)
        except Exception as exc:  # LAMMPS errors arrive as Python exceptions
            text = " ".join(str(exc).split())
            out["status"] = "unstable" if "Lost atoms" in text or "Out of range" in text else "failed"
            out["reason"] = f"LAMMPS: {text[:300]}"
    out.update({"wall_s": world.elapsed(), "lammps_version": lmp.version()})
    lmp.close()
    if world.rank != 0:
        lmp.finalize()
        return out
    # the sampled windows; else the last complete window; else the unfinished one
    chosen = sampled or windows.done[-1:]
    kept = [c for w in chosen for c in w["kept"]] if chosen else windows.partial()
    out["sampled_windows"] = len(sampled)
    if not sampled:
        out["sampling_se"] = out["sampling_se_max"] = math.nan
    out["drive_mean"] = float(np.mean([w["drive"] for w in chosen] if chosen else [c["drive"] for c in kept])) \
        if kept else math.nan
    write_samples(case_dir, [c["snap"] for c in kept], out)
    # whole or absent: run.py reads a driver killed while writing as one without an outcome
    with atomic_file(case_dir / "outcome.json") as tmp:
        Path(tmp).write_text(json.dumps(out, indent=1))
    lmp.finalize()
    return out


def chunk_loop(world, ctl, out, windows, sampled, monitor, budget_s):
    """Chunks until unstable, sampled (ok) or out of budget; fills out and sampled (the steady
    windows sampled so far)."""
    lmp = world.lmp
    lmp.file("in.lmp")
    lmp.command("run 0")
    first = snapshot(world, ctl)
    checks, controller = Checks(ctl), FluxController(ctl)
    n_fluid, checks.ke_ref = len(first["u"]), first["ke"]
    out["setup_s"] = loop_start = world.elapsed()
    # CPU time of the loop (rank 0's) beside its wall time: the cost model reads it (a loaded core
    # stretches wall)
    loop_cpu_start, a = time.process_time(), ctl["drive"]
    max_steps = ctl.get("max_steps") or math.inf
    while True:
        remaining = budget_s - RESERVE_S - world.elapsed()
        if remaining <= 0 or out["n_steps"] >= max_steps:
            head = f"budget of {budget_s:.0f} s ended " if remaining <= 0 else f"max_steps {max_steps} reached "
            out["status"], out["reason"] = "over_budget", budget_reason(ctl, out, sampled, head)
            return
        chunk = min(next_chunk(ctl, out["steps_per_s"], remaining), max_steps - out["n_steps"])
        lmp.command(f"run {chunk} pre no post no")
        out["n_steps"] += chunk
        out["steps_per_s"] = out["n_steps"] / (world.elapsed() - loop_start)
        out["loop_cpu_s"] = time.process_time() - loop_cpu_start
        snap = snapshot(world, ctl)
        out["density_variation_run_max"] = max(out["density_variation_run_max"], snap["drho"])
        out["ke_ratio_max"] = max(out.get("ke_ratio_max", 0.0), snap["ke"] / checks.ke_ref)
        # the mean density creeps up through the fluid-wall continuity term (README, "Time
        # step"): the latest mean says how far it got
        out["density_mean_drift"] = snap["drho_mean"]
        flux = snap["flux"]
        if ctl.get("coupled"):
            out["overlap_max_over_dp"] = max(out.get("overlap_max_over_dp", 0.0), snap["overlap"])
            out["eps_min"] = min(out.get("eps_min", 1.0), snap["eps_min"])
            out["eps_max"] = max(out.get("eps_max", 0.0), snap["eps_max"])
            out["eps_clamped"] = max(out.get("eps_clamped", 0.0), snap["eps_clamped"])
            # spheres whose slip the self-induced velocity correction could not correct
            out["self_uncorrected_max"] = max(out.get("self_uncorrected_max", 0.0), snap["uncorrected"])
            if "fluid_volume" in snap:
                out["fluid_volume_drift"] = snap["fluid_volume"] / first["fluid_volume"] - 1
        line = {"step": out["n_steps"], "flux": flux, "drive": a, "drho": snap["drho"], "drho_rms": snap["drho_rms"],
                "drho_mean": snap["drho_mean"], "r_drho": snap["r_drho"], "v_cross": snap["v_cross"] / ctl["U"],
                "ke": snap["ke"], "wall_s": world.elapsed()}
        if "fluid_volume_drift" in out:
            line["volume_drift"] = out["fluid_volume_drift"]
        monitor.write(json.dumps(line) + "\n")
        monitor.flush()
        reason = checks(snap, n_fluid)
        if reason:
            out["status"], out["reason"] = "unstable", reason
            return
        complete = windows.add(chunk, flux, snap, a)
        a = controller(flux, chunk * ctl["dt"])
        lmp.command(f"variable drive equal {a!r}")
        if complete and window_done(ctl, out, windows, sampled, monitor):
            return


def window_done(ctl, out, windows, sampled, monitor):
    """Steady test on a completed window; True when sampling is done (status ok). A window
    that fails the test while sampling discards the samples: a run never reports ok from
    windows that include a transient."""
    # the first window holds the start (reference profile, first controller steps): never
    # part of a steady test
    tested = windows.done[1:]
    out["steady_change"] = window_change(tested, ctl["U"], ctl["drive"])
    steady = window_steady(tested, ctl["U"], ctl["drive"], ctl["steady_tolerance"])
    if ctl.get("coupled") and ctl.get("down") is not None:
        # developed as cfd_dem: the particle height no longer trends (the liquid settles first)
        trend_now = settle_trend(windows.done, ctl)
        out["settle_trend_R_per_s"] = trend_now
        out["settled"] = bool(abs(trend_now) <= ctl["settle_rate"])
        steady = steady and out["settled"]
    w = windows.done[-1]
    noise = profile_noise(windows.done[-STEADY_WINDOWS:])
    noise = noise[np.isfinite(noise)]
    monitor.write(json.dumps({"window": len(windows.done), "step": out["n_steps"], "change": out["steady_change"],
                              "steady": steady, "sampling": out["steady"], "flux": w["flux"], "drive": w["drive"],
                              "height": None if math.isnan(w["height"]) else w["height"],
                              "settle_trend": None if math.isnan(out.get("settle_trend_R_per_s", math.nan))
                              else out["settle_trend_R_per_s"],
                              "profile_noise": float(np.sqrt(np.mean(noise**2))) / ctl["U"] if noise.size else None})
                  + "\n")
    if not out["steady"]:
        if steady:
            out["steady"], out["steady_step"] = True, out["n_steps"]
        return False
    if not steady:
        sampled.clear()
        out["steady"], out["steady_step"] = False, None
        out["sampling_restarts"] += 1
        return False
    sampled.append(w)
    se, out["sampling_se_max"] = sampling_se(windows.done[-(STEADY_WINDOWS + len(sampled)):], len(sampled), ctl["U"])
    out["sampling_se"] = se
    target = max(ctl["sample_se_target"], ctl["sample_se_fraction"] * sampled_error(ctl, sampled))
    out["sampling_se_goal"], most = target, ctl["max_sample_windows"]
    if se <= target or len(sampled) >= most:
        out["status"] = "ok"
        if se > target:
            out["reason"] = (f"sampling standard error {se:.2g} U above the target {target:.2g} U "
                             f"after {len(sampled)} windows")
        return True
    return False


def sampled_error(ctl, sampled):
    """RMS over the sampled sections of the sampled mean profile's difference from the
    reference, over U (what the reader will report)."""
    d = section_mean([w["profile"] for w in sampled]) - np.asarray(ctl["reference_binned"])
    d = d[np.isfinite(d)]
    return float(np.sqrt(np.mean(d**2))) / ctl["U"] if d.size else 0.0


def budget_reason(ctl, out, sampled, head):
    if out["steady"]:
        return head + f"while sampling ({len(sampled)} steady windows, standard error target not reached)"
    return head + (f"before steady state (window change {out['steady_change']:.2g}, tolerance "
                   f"{ctl['steady_tolerance']:.2g} plus noise) after {out['n_steps']} steps")


def write_samples(case_dir, samples, out):
    """The snapshots' (y, z, u) for the reader. density_variation_max is over the sampled
    snapshots, or over the whole run when nothing was sampled; cross_velocity_rms (the
    particles' disorder velocity, m/s) over the sampled snapshots."""
    out["density_variation_max"] = out["density_variation_run_max"]
    if samples:
        out["density_variation_max"] = max(s["drho"] for s in samples)
        out["cross_velocity_rms"] = float(np.sqrt(np.mean([s["v_cross"] ** 2 for s in samples])))
        out["U_measured"] = float(np.mean([s["flux"] for s in samples]))
        out["U_particles"] = float(np.mean([s["flux_particles"] for s in samples]))
    keys = ("y", "z", "u") + (("sx", "sy", "sz", "su") if samples and "sx" in samples[0] else ())
    arrays = {k: np.concatenate([s[k] for s in samples]) if samples else np.zeros(0) for k in keys}
    np.savez(case_dir / "samples.npz", snapshots=len(samples), **arrays)


if __name__ == "__main__":
    drive(sys.argv[1], float(sys.argv[2]))
