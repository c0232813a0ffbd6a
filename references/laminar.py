"""Analytical fully developed laminar pipe profiles (SPEC section 3).

Notation: xi = r/R, tau_w = R(-dp/dx)/2 the wall shear stress (Pa), phi = tau_y/tau_w the plug
radius over R, U = Q/(pi R^2) the bulk velocity (m/s). Herschel-Bulkley tau = tau_y + K*gamma^n
covers Bingham (n = 1), power law (tau_y = 0) and Newtonian (tau_y = 0, n = 1, K = mu).
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import brentq


def newtonian_profile(xi, U):
    """u(xi) for a Newtonian fluid: 2U(1 - xi^2)."""
    xi = np.asarray(xi, dtype=float)
    return 2.0 * U * (1.0 - xi**2)


def power_law_profile(xi, U, n):
    """u(xi) for tau = K gamma^n: U (3n+1)/(n+1) (1 - xi^((n+1)/n)); K does not enter."""
    xi = np.abs(np.asarray(xi, dtype=float))
    return U * (3 * n + 1) / (n + 1) * (1.0 - xi ** ((n + 1) / n))


def hb_bulk_velocity(tau_w, R, K, n, tau_y):
    """Bulk velocity U (m/s) of a Herschel-Bulkley fluid at wall shear stress tau_w (Pa)."""
    if tau_w <= tau_y:
        return 0.0
    phi = tau_y / tau_w
    bracket = (1 - phi) ** 2 / (3 * n + 1) + 2 * phi * (1 - phi) / (2 * n + 1) + phi**2 / (n + 1)
    return n * R * (tau_w / K) ** (1 / n) * (1 - phi) ** ((n + 1) / n) * bracket


def hb_wall_shear_stress(U, R, K, n, tau_y):
    """Wall shear stress tau_w (Pa) that drives bulk velocity U: root of hb_bulk_velocity = U."""
    if U <= 0:
        raise ValueError(f"U = {U} must be > 0")
    lower = tau_y * (1 + 1e-12) + 1e-300
    upper = max(2 * tau_y, K * (8 * U / (2 * R)) ** n + tau_y, 1e-12)
    while hb_bulk_velocity(upper, R, K, n, tau_y) < U:
        upper *= 2
    return brentq(lambda t: hb_bulk_velocity(t, R, K, n, tau_y) - U, lower, upper,
                  xtol=1e-14, rtol=1e-14, maxiter=500)


def hb_profile(xi, R, K, n, tau_y, tau_w):
    """u(xi) (m/s) of a Herschel-Bulkley fluid at wall shear stress tau_w; flat in the plug."""
    xi = np.abs(np.asarray(xi, dtype=float))
    phi = tau_y / tau_w
    a = (n + 1) / n
    stress = np.maximum(tau_w * np.maximum(xi, phi) - tau_y, 0.0)
    return n / (n + 1) * (R / tau_w) * K ** (-1 / n) * ((tau_w - tau_y) ** a - stress**a)


def bingham_bulk_velocity(tau_w, R, K, tau_y):
    """Buckingham-Reiner bulk velocity (m/s); K is the plastic viscosity (Pa s)."""
    phi = tau_y / tau_w
    return tau_w * R / (4 * K) * (1 - 4 * phi / 3 + phi**4 / 3)


def power_law_wall_shear_stress(U, D, K, n):
    """tau_w = K ((3n+1)/(4n))^n (8U/D)^n (Pa)."""
    return K * ((3 * n + 1) / (4 * n)) ** n * (8 * U / D) ** n


def laminar_profile(xi, rheology, U, R):
    """u(xi) for any laminar rheology; see pipebench.scene.Rheology."""
    if rheology.kind == "newtonian":
        return newtonian_profile(xi, U)
    if rheology.kind == "power_law":
        return power_law_profile(xi, U, rheology.n)
    tau_w = hb_wall_shear_stress(U, R, rheology.K, rheology.n, rheology.tau_y)
    return hb_profile(xi, R, rheology.K, rheology.n, rheology.tau_y, tau_w)
