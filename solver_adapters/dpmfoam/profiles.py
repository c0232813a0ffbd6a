"""Read a DPMFoam CFD-DEM run into the normalized result Dataset (SPEC section 5).

Over the sampling window: the liquid velocity is the mean of U.liquid over the window's writes
(every `sample_every` steps), interpolated over the cross section and area-averaged per section like the
single-phase O-grid runs; the particle velocity is the mean axial velocity of the parcel samples
per section (bin_lagrangian); c/C_s is the occupancy of the parcel centres on equal-volume
cells (concentration_profile), the same code the PEPT chain uses. Upper and lower halves are
kept apart by the sections themselves.

Checks (issue 7 item 6), each recorded as check_* = "ok" or "failed: ...": parcel count
conserved at every sample, mean C_s (parcel volume over the section volume pi R^2 L) within 1 %
of the target, largest pair or wall overlap below `max_overlap_dp` d_p, and alpha_c within
[1 - alphaMax, 1] with the clipped share of cells recorded. A failed check makes the run
`failed` with the check named in `reason`.
"""

from __future__ import annotations

import math

import numpy as np
import xarray as xr
from foamlib import FoamCase

from pipebench.binning import (bin_eulerian, bin_lagrangian, concentration_profile,
                              section_quadrature)
from pipebench.result import base_attrs, key_numbers, make_result
from solver_adapters.openfoam.dem_contact import read_parcels
from solver_adapters.openfoam.read import cross_section_profile
from solver_adapters.yade.packing import max_pair_overlap

from . import case_files as rd
from .chunks import cell_geometry, time_dirs

CS_TOLERANCE = 0.01
WINDOW_FRACTIONS = (0.25, 0.5)  # profiles over the first part of the window against the whole


def samples(case_dir, t0, t1):
    """Parcel samples in the window (t0, t1]: list of (t, ids, X, U)."""
    out = []
    for t, path in time_dirs(case_dir, after=t0 + 1e-12):
        if t <= t1 + 1e-12 and (path / "lagrangian" / "kinematicCloud" / "U").exists():
            out.append((t, *read_parcels(path)))
    return out


def particle_profiles(sample_list, R, L, d_p):
    """(u_particle mean, std, c/C_s) of pooled parcel samples."""
    X = np.concatenate([s[2] for s in sample_list])
    U = np.concatenate([s[3] for s in sample_list])
    mean, std, _ = bin_lagrangian(X[:, 1], X[:, 2], U[:, 0], R)
    n_axial = max(1, round(L / (2 * d_p)))
    c = concentration_profile(X[:, 0], X[:, 1], X[:, 2], R, L, n_axial)
    return mean, std, c


def max_overlap(sample_list, R, L, d_p):
    """Largest pair (periodic along x) and wall overlap over the samples, fractions of d_p."""
    pair = wall = 0.0
    for _, _, X, _ in sample_list:
        ds = xr.Dataset({k: ("particle", X[:, i]) for i, k in enumerate("xyz")},
                        attrs={"L": L})
        ds["d"] = ("particle", np.full(len(X), d_p))
        pair = max(pair, max_pair_overlap(ds))
        wall = max(wall, float(np.max(np.hypot(X[:, 1], X[:, 2]) + d_p / 2 - R)) / d_p)
    return pair, max(wall, 0.0)


def alpha_range(case_dir, times):
    """(min, max, clipped share) of alpha_c over the written times."""
    lo, hi, clipped, n = math.inf, -math.inf, 0, 0
    floor = 1 - rd.ALPHA_MAX
    case = FoamCase(case_dir)
    for t in times:
        a = np.asarray(case[t][rd.field("alpha")].internal_field, dtype=float)
        lo, hi = min(lo, a.min()), max(hi, a.max())
        clipped += int(np.sum(a <= floor * (1 + 1e-6)))
        n += a.size
    return lo, hi, clipped / max(n, 1)


def liquid_profile(case_dir, C, R, times):
    """Section means (and spreads) of U.liquid averaged over the written times."""
    case = FoamCase(case_dir)
    U = np.mean([np.asarray(case[t][rd.field("U")].internal_field, dtype=float) for t in times],
                axis=0)
    y, z, w, sec = section_quadrature(R)
    return bin_eulerian(cross_section_profile(C, U, R, y, z), w, sec)


def checks(scene, run, sample_list, C_s_measured, overlap, alpha):
    s = scene.settings
    counts = sorted({len(x[1]) for x in sample_list})
    out = {"check_count": "ok" if counts == [run.n_injected] else
           f"failed: parcel counts {counts} for {run.n_injected} injected",
           "check_C_s": "ok" if abs(C_s_measured / scene.particles.C_s - 1) <= CS_TOLERANCE else
           f"failed: mean C_s {C_s_measured:.4f} for {scene.particles.C_s}"}
    limit = s.get("max_overlap_dp", 0.05)
    worst = max(overlap)
    out["check_overlap"] = "ok" if worst < limit else \
        f"failed: overlap {worst:.3g} d_p above {limit}"
    lo, hi, _ = alpha
    out["check_alpha"] = "ok" if (lo >= (1 - rd.ALPHA_MAX) * (1 - 1e-6) and hi <= 1 + 1e-9) \
        else f"failed: alpha_c in [{lo:.3g}, {hi:.3g}]"
    return out


def window_convergence(sample_list, R, L, d_p, c_full, up_full):
    """RMS change of c/C_s and u_p/U between a leading part of the window and the whole."""
    out = {}
    for f in WINDOW_FRACTIONS:
        part = sample_list[:max(1, int(len(sample_list) * f))]
        up, _, c = particle_profiles(part, R, L, d_p)
        key = f"{int(f * 100)}"
        out[f"window_{key}_rms_dc"] = float(np.sqrt(np.nanmean((c - c_full) ** 2)))
        out[f"window_{key}_rms_dup"] = float(np.sqrt(np.nanmean((up - up_full) ** 2)))
    return out


def read(scene, case_dir, run):
    attrs = base_attrs(scene)
    p, R, L = scene.particles, scene.geometry.R, scene.geometry.length
    attrs.update({
        "status": run.status, "reason": run.reason, "wall_s": run.wall_s, "cores": 1,
        "n_steps": run.n_steps, "dt": run.dt, "solver_version": run.solver_version,
        "dt_limit": "fixed fluid step `dt` (paper 1e-3 s, CFL < 0.3 at these U); DPMFoam "
                    f"subcycles collisions ({rd.COLLISION_STEPS} steps per estimated collision "
                    f"time), up to {run.max_subcycles} subcycles per step",
        "courant_max": run.courant_max,
        "mesh": "3D O-grid (core block + 4 ring blocks), cyclic ends",
        "drag": "sphereDrag (isolated sphere, Schiller-Naumann form: Fluent's spherical law)",
        "forces": "sphereDrag, pressureGradient, virtualMass (Cvm 0.5), SaffmanMeiLiftForce, "
                  "gravity+buoyancy, pairSpringSliderDashpot/wallSpringSliderDashpot (Hertz)",
        "dispersion": "stochasticDispersionRAS" if scene.turbulence is not None else "none",
        "contact": "E {E:g} Pa, nu {nu}, e {e}, mu {mu}".format(**rd.contact_of(scene)),
        "n_particles": run.n_injected, "d_p": p.d_p, "rho_s": p.rho_s, "C_s_target": p.C_s,
        "steady": int(run.steady), "chunks": len(run.U_chunk),
        "jump_history": ", ".join(f"{j:.5g}" for j in run.jumps),
        "U_chunk_history": ", ".join(f"{u:.5g}" for u in run.U_chunk),
        "y_mean_history_over_R": ", ".join(f"{y / scene.geometry.R:.4f}" for y in run.y_mean),
        "friction_history": ", ".join(f"{f:.5g}" for f in run.friction),
        "jump_final": run.jumps[-1] if run.jumps else np.nan,
        # the driving pressure is the window's mean jump (constant flow rate driving)
        "jump_window_mean": float(np.mean(run.window_jumps)) if run.window_jumps else np.nan,
        "jump_window_spread": (float(np.ptp(run.window_jumps) / np.mean(run.window_jumps))
                               if run.window_jumps else np.nan),
        "pressure_gradient": (float(np.mean(run.window_jumps)) * scene.rheology.rho / L)
        if run.window_jumps else np.nan,
        "window_start": run.t_window[0], "window_end": run.t_window[1],
        # shorter than the preset's window_s when the budget cut it
        "window_s_sampled": run.t_window[1] - run.t_window[0],
    })
    attrs.update({f"cells_{k}": v for k, v in rd.cell_layout(scene).items()})
    if scene.rheology.kind == "power_law":
        from solver_adapters.openfoam.render import viscosity_bounds
        attrs["nu_min"], attrs["nu_max"] = viscosity_bounds(scene)
    if run.status != "ok":
        return make_result(attrs)
    C, V = cell_geometry(case_dir)
    attrs["n_elements"] = len(V)
    t0, t1 = run.t_window
    window = samples(case_dir, t0, t1)
    if not window:
        attrs.update(status="failed", reason="no parcel samples in the sampling window")
        return make_result(attrs)
    attrs["U_measured"] = float(np.mean(run.window_U_m))  # measured by the loop at every write
    attrs["flux_error"] = attrs["U_measured"] / scene.U - 1
    attrs["n_samples"] = len(window)
    u_l, u_l_std = liquid_profile(case_dir, C, R, [f"{t:g}" for t, *_ in window])
    u_p, u_p_std, c = particle_profiles(window, R, L, p.d_p)
    n_mean = np.mean([len(s[1]) for s in window])
    Vp = math.pi * p.d_p**3 / 6
    attrs["C_s_measured"] = n_mean * Vp / (math.pi * R**2 * L)
    attrs["C_s_mesh"] = 1 - float(np.mean([
        np.sum(np.asarray(FoamCase(case_dir)[f"{t:g}"][rd.field("alpha")].internal_field) * V)
        for t, *_ in window])) / np.sum(V)
    attrs["mesh_volume_over_pipe"] = float(np.sum(V) / (math.pi * R**2 * L))
    overlap = max_overlap(window, R, L, p.d_p)
    attrs["max_overlap_pair_over_dp"], attrs["max_overlap_wall_over_dp"] = overlap
    alpha = alpha_range(case_dir, [f"{t:g}" for t, *_ in window])
    attrs["alpha_c_min"], attrs["alpha_c_max"], attrs["alpha_c_clipped_share"] = alpha
    attrs["c_over_cs_area_mean"] = float(np.mean(c))  # equal-area sections
    attrs["particle_y_mean_over_R"] = float(np.mean(np.concatenate([s[2][:, 1] for s in window])) / R)
    attrs.update(key_numbers(u_l, "u_liquid"))
    attrs.update(key_numbers(u_p, "u_particle"))
    attrs.update(key_numbers(c, "c_over_cs"))
    attrs.update(window_convergence(window, R, L, p.d_p, c, u_p))
    found = checks(scene, run, window, attrs["C_s_measured"], overlap, alpha)
    attrs.update(found)
    if not run.steady:
        found["check_steady"] = (f"failed: no steady state after {len(run.U_chunk)} chunks, "
                                 f"{run.stop_reason} (last chunk U_m {run.U_chunk[-1]:.4g} m/s, "
                                 f"jump {run.jumps[-1]:.4g} m2/s2)")
        attrs["check_steady"] = found["check_steady"]
    if abs(attrs["flux_error"]) > scene.settings.get("flux_tolerance", 0.02):
        found["check_flux"] = f"failed: flux error {attrs['flux_error']:+.3%} over the window"
        attrs["check_flux"] = found["check_flux"]
    failed = [f"{k[6:]}: {v[8:]}" for k, v in found.items() if v != "ok"]
    if failed:
        # unsteady only: the run was cut by its budget or chunk count, not broken
        only_time = set(k for k, v in found.items() if v != "ok") <= {"check_steady", "check_flux"}
        attrs["status"] = "over_budget" if only_time and not run.steady else "failed"
        if found["check_overlap"] != "ok":  # overlap past its limit: a DEM instability (SPEC 6)
            attrs["status"] = "unstable"
        attrs["reason"] = "; ".join(failed)
    return make_result(attrs, u_liquid=u_l, u_liquid_std=u_l_std, u_particle=u_p,
                       u_particle_std=u_p_std, c_over_cs=c)
