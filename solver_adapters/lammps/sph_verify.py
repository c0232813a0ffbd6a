"""Verification cases of the sph/wendland plugin: each runs a scene and returns its measures.

Shared by tests/test_sph_plugin.py (CI sizes) and scripts/verify_sph.py (full sizes). All cases
use rho0 = 1 and a unit length (channel width, tank depth); results are dimensionless.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from solver_adapters.lammps.sph_cases import (SPHFluid, channel, pipe, run_input, standing_wave, tank,
                                              timestep)


def poiseuille(n_across: int, wall: str, workdir: Path, viscous_times: float = 0.5) -> dict:
    """2D channel H = 1, u_max = 1, nu = 0.625 h c0 (acoustic and viscous time steps equal),
    started from the analytical parabola and run for viscous_times H^2/nu.

    Returns rms_error and slip (fit of a parabola to the particles, at the walls), both relative
    to u_max, and the run's steps and wall time.
    """
    H, dp, c0 = 1.0, 1.0 / n_across, 10.0
    nu = 0.625 * SPHFluid(rho0=1.0, c0=c0, dp=dp).h(2) * c0
    fluid = SPHFluid(rho0=1.0, c0=c0, dp=dp, mu=nu, wall=wall)
    g = 8 * nu / H**2
    steps = math.ceil(viscous_times * H**2 / nu / timestep(fluid, 2, 1.0))
    out = run_input(channel(fluid, n_across, 6, steps, body_force=g, init="parabola"), workdir)
    f = out["type"] == 1
    y, u = out["y"][f], out["vx"][f]
    exact = g / (2 * nu) * y * (H - y)
    fit = np.polyfit(y, u, 2)
    return {"rms_error": float(np.sqrt(np.mean((u - exact) ** 2))),
            "max_error": float(np.abs(u - exact).max()),
            "slip": float(max(abs(np.polyval(fit, 0.0)), abs(np.polyval(fit, H)))),
            "steps": steps, "wall_s": out["wall_s"]}


def pipe_poiseuille(n_radius: int, wall: str, workdir: Path, viscous_times: float = 0.3,
                    jitter: float = 0.0, **scheme) -> dict:
    """3D pipe R = 1, u_max = 1, nu = 0.625 h c0, mDBC or DBC walls with radial ghost-node
    vectors, started from the parabola and run for viscous_times R^2/nu. Returns rms_error and
    slip (parabola in r^2 fitted to the particles, at r = R) relative to u_max, and the fluid's
    cross-stream velocity RMS over u_max. jitter: the start's displacement from the lattice in dp
    (sph_cases.pipe); scheme: further SPHFluid fields (scheme, integrator, ...)."""
    R, dp, c0 = 1.0, 1.0 / n_radius, 10.0
    nu = 0.625 * SPHFluid(rho0=1.0, c0=c0, dp=dp).h(3) * c0
    fluid = SPHFluid(rho0=1.0, c0=c0, dp=dp, mu=nu, wall=wall, **scheme)
    g = 4 * nu / R**2
    steps = math.ceil(viscous_times * R**2 / nu / timestep(fluid, 3, 1.0))
    out = run_input(pipe(fluid, n_radius, 4, steps, g, jitter), workdir)
    f = out["type"] == 1
    r2 = out["y"][f] ** 2 + out["z"][f] ** 2
    u = out["vx"][f]
    exact = g / (4 * nu) * (R**2 - r2)
    fit = np.polyfit(r2, u, 1)
    return {"rms_error": float(np.sqrt(np.mean((u - exact) ** 2))),
            "slip": float(abs(np.polyval(fit, R**2))), "n_fluid": int(f.sum()),
            "cross_rms": float(np.sqrt(np.mean(out["vy"][f] ** 2 + out["vz"][f] ** 2))),
            "steps": steps, "wall_s": out["wall_s"]}


def hydrostatic_tank(n: int, wall: str, workdir: Path, crossings: float = 20.0) -> dict:
    """2D tank, depth H = n dp = width, c0 = 10 sqrt(gH), run for `crossings` H/c0.

    Particle masses match the initial hydrostatic density (atom_style hybrid sph sphere), so the
    start is in equilibrium up to the discretisation. Returns max_speed relative to sqrt(gH) and
    p_bottom_ratio: the fluid pressure extrapolated linearly to the bottom, over the weight per
    width of the column.
    """
    H, g = 1.0, 1.0
    fluid = SPHFluid(rho0=1.0, c0=10 * math.sqrt(g * H), dp=H / n, mu=0.01, wall=wall,
                     atom_style="hybrid sph sphere")
    steps = math.ceil(crossings * H / fluid.c0 / timestep(fluid, 2, 0.0, g))
    out = run_input(tank(fluid, n, n, steps, g), workdir)
    f = out["type"] == 1
    speed = float(np.hypot(out["vx"][f], out["vy"][f]).max())
    # the fit stays clear of the side walls and the free surface
    x, y, p = out["x"][f], out["y"][f], out["pressure"][f]
    sel = (y < 0.5 * H) & (x > 3 * fluid.dp) & (x < H - 3 * fluid.dp)
    p_bottom = float(np.polyval(np.polyfit(y[sel], p[sel], 1), 0.0))
    B = fluid.c0**2 * fluid.rho0 / 7
    rows = (np.arange(n) + 0.5) * fluid.dp
    weight = g * fluid.dp * float(np.sum(fluid.rho0 * (1 + fluid.rho0 * g * (H - rows) / B) ** (1 / 7)))
    return {"max_speed": speed / math.sqrt(g * H), "p_bottom_ratio": p_bottom / weight,
            "p_bottom_over_rho0_gH": p_bottom / (fluid.rho0 * g * H), "steps": steps,
            "wall_s": out["wall_s"]}


def hbp_simple_shear(n: int, workdir: Path) -> dict:
    """Couette flow between mDBC walls, H = 1, top wall at U = 2 (gamma_dot = 2, m gamma_dot =
    200): HBP K = 0.1, n = 0.5, tau_y = 0.5, m = 100. Returns the measured shear rate, the
    particles' mu_eff * rate and the shear force per length on the moving wall, each over its
    exact value."""
    H, U = 1.0, 2.0
    K, n_index, tau_y, m = 0.1, 0.5, 0.5, 100.0
    fluid = SPHFluid(rho0=1.0, c0=10 * U, dp=H / n, hbp=(K, n_index, tau_y, m, 1.0))
    steps = math.ceil(1.0 / timestep(fluid, 2, U))
    out = run_input(channel(fluid, n, 6, steps, wall_speed=U, init="linear"), workdir)
    rate = U / H
    tau = tau_y + K * rate**n_index
    bulk = (out["type"] == 1) & (out["y"] > 3 * fluid.dp) & (out["y"] < H - 3 * fluid.dp)
    top = (out["type"] == 2) & (out["y"] > H)
    return {"rate_ratio": float(out["shear_rate"][bulk].mean() / rate),
            "particle_stress_ratio": float((out["mu_eff"][bulk] * out["shear_rate"][bulk]).mean() / tau),
            "wall_stress_ratio": float(-out["fx"][top].sum() / (6 * fluid.dp) / tau),
            "steps": steps, "wall_s": out["wall_s"]}


def sps_couette(n: int, cs: float, workdir: Path) -> dict:
    """Newtonian Couette flow (mu = 0.01, U/H = 2) with the SPS stress on, C_s raised to cs so
    that the eddy viscosity (C_s dp)^2 gamma_dot is comparable with mu, and the same flow without
    SPS. Returns the rise of the shear stress on the moving wall over rho nu_t gamma_dot."""
    H, U, mu = 1.0, 2.0, 0.01
    stress = {}
    for sps in (False, True):
        fluid = SPHFluid(rho0=1.0, c0=10 * U, dp=H / n, mu=mu, sps=sps)
        text = channel(fluid, n, 6, math.ceil(1.0 / timestep(fluid, 2, U)), wall_speed=U, init="linear")
        text = text.replace("sps yes", f"sps yes sps_cs {float(cs)!r}")
        out = run_input(text, Path(workdir) / ("sps" if sps else "laminar"))
        top = (out["type"] == 2) & (out["y"] > H)
        stress[sps] = -out["fx"][top].sum() / (6 * fluid.dp)
    nu_t = (cs * H / n) ** 2 * (U / H)
    return {"eddy_stress_ratio": float((stress[True] - stress[False]) / (1.0 * nu_t * U / H)),
            "laminar_stress_ratio": float(stress[False] / (mu * U / H))}


def bingham_plug(n: int, workdir: Path) -> dict:
    """Body-force-driven Bingham channel H = 1, rho g = 1, K = 0.1, tau_y = 0.2 (plug half width
    0.2), m = 100, viscosity cap 20 K, started from the Bingham profile, run for t = 1.

    The yield surface is where the linear shear-rate profile of the sheared layer extrapolates
    to zero. Returns plug_half_width, its exact value, dp, the sheared-layer slope ratio and
    the log text (which records the cap)."""
    H, g = 1.0, 1.0
    K, tau_y, m = 0.1, 0.2, 100.0
    fluid = SPHFluid(rho0=1.0, c0=5.0, dp=H / n, hbp=(K, 1.0, tau_y, m, 20 * K))
    steps = math.ceil(1.0 / timestep(fluid, 2, 0.45))
    out = run_input(channel(fluid, n, 4, steps, body_force=g, init="bingham"), workdir)
    f = out["type"] == 1
    row = np.round(np.abs(out["y"][f] - H / 2) / fluid.dp - 0.5)
    rate = out["shear_rate"][f]
    prof = np.array([[(k + 0.5) * fluid.dp, rate[row == k].mean()] for k in np.unique(row)])
    sheared = (prof[:, 1] > 0.25 * prof[:, 1].max()) & (prof[:, 0] < H / 2 - 1.5 * fluid.dp)
    slope, icpt = np.polyfit(prof[sheared, 0], prof[sheared, 1], 1)
    return {"plug_half_width": float(-icpt / slope), "exact": tau_y / g, "dp": fluid.dp,
            "slope_ratio": float(slope * K / g), "log": out["log"], "steps": steps,
            "wall_s": out["wall_s"]}


def observed_order(n_across, errors) -> float:
    """p in error ~ dp^p: least-squares slope of log(error) against log(dp) = -log(n_across)."""
    return float(-np.polyfit(np.log(np.asarray(n_across, float)), np.log(errors), 1)[0])


def standing_wave_decay(fluid: SPHFluid, workdir: Path, n_long: int = 40, periods: float = 3.0) -> dict:
    """Inviscid acoustic standing wave (2D periodic, wavelength L = n_long dp, u = 1e-3 c0 sin kx)
    against the linear theory of the scheme in use. A sound wave with a diffusion kappa on its
    density (WCSPH: the Molteni-Colagrossi / Fourtakas term, kappa = delta h c0) or on its
    pressure (EDAC, kappa = nu_e = edac_alpha h c0 / 8) decays at gamma = kappa k^2 / 2. The
    integrator's half-step density update lags the pressure of the force by dt/2, a delayed
    restoring force that grows the wave at omega^2 dt / 4; the predicted update has no lag to
    leading order. The transport velocity's background-pressure term cancels for a wave much
    longer than h. Returns the fitted decay rate and angular frequency with their predictions
    (omega = c0 k), steps and wall time."""
    from scipy.optimize import curve_fit

    if fluid.mu != 0.0 or fluid.hbp:
        raise ValueError("the standing wave is inviscid: mu = 0, no hbp")
    k, c0 = 2 * math.pi / (n_long * fluid.dp), fluid.c0
    h = fluid.h(2)
    kappa = fluid.edac[0] * h * c0 / 8 if fluid.scheme == "edac" else (
        0.0 if fluid.diffusion == "none" else fluid.delta * h * c0)
    dt = timestep(fluid, 2, 1e-3 * c0)
    lag = (c0 * k) ** 2 * dt / 4 if fluid.integrator == "half" else 0.0
    steps = math.ceil(periods * 2 * math.pi / (c0 * k) / dt)
    out = run_input(standing_wave(fluid, n_long, 1e-3 * c0, steps, every=2), workdir)
    rows = [ln.split() for ln in out["log"].splitlines()]
    data = np.array([[float(r[1]), float(r[2])] for r in rows
                     if len(r) == 3 and r[0].isdigit()])
    t, a = data[:, 0], data[:, 1] / (1e-3 * c0)

    def model(t, g, w, phi):
        return np.exp(-g * t) * np.cos(w * t + phi) / np.cos(phi)

    (g, w, phi), _ = curve_fit(model, t, a, p0=(kappa * k * k / 2 - lag, c0 * k, 0.0))
    return {"decay": float(g), "decay_theory": kappa * k * k / 2 - lag, "diffusion_decay": kappa * k * k / 2, "omega": float(w), "omega_theory": c0 * k,
            "steps": steps, "wall_s": out["wall_s"]}
