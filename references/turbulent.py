"""Turbulent pipe references: mean profiles and Darcy friction factors (SPEC section 3).

Constants (stated, change here): von Karman kappa = 0.41 and B = 5.2 for the log law and
Reichardt's composite profile (Reichardt 1951 uses kappa = 0.41, C = 7.8); friction factors come
from the `fluids` package (Blasius; Colebrook with eD = 0, i.e. hydraulically smooth).
"""

from __future__ import annotations

import numpy as np
from fluids.friction import Blasius, Colebrook, Prandtl_von_Karman_Nikuradse

KAPPA = 0.41
B_LOG = 5.2


def seventh_power_profile(xi, U):
    """u = U_c (1 - xi)^(1/7) with U/U_c = 49/60 (valid for about 4500 < Re < 20000)."""
    xi = np.clip(np.abs(np.asarray(xi, dtype=float)), 0.0, 1.0)
    return U * 60.0 / 49.0 * (1.0 - xi) ** (1.0 / 7.0)


def friction_factor(Re, method="colebrook"):
    """Darcy friction factor of a smooth pipe at Reynolds number Re."""
    methods = {
        "blasius": lambda: Blasius(Re),
        "colebrook": lambda: Colebrook(Re, 0.0),
        "prandtl_karman": lambda: Prandtl_von_Karman_Nikuradse(Re),
    }
    if method not in methods:
        raise ValueError(f"friction factor method {method!r}: allowed {sorted(methods)}")
    return float(methods[method]())


def friction_velocity(U, Re, method="colebrook"):
    """u_tau = U sqrt(f/8) (m/s)."""
    return U * np.sqrt(friction_factor(Re, method) / 8.0)


def log_law(y_plus):
    """u+ = ln(y+)/kappa + B (outside the viscous sublayer)."""
    return np.log(np.asarray(y_plus, dtype=float)) / KAPPA + B_LOG


def reichardt(y_plus):
    """Reichardt's composite wall profile u+(y+), valid from the wall to the log layer."""
    y = np.asarray(y_plus, dtype=float)
    return (np.log(1 + KAPPA * y) / KAPPA
            + 7.8 * (1 - np.exp(-y / 11.0) - y / 11.0 * np.exp(-y / 3.0)))


def composite_profile(xi, U, Re, method="colebrook"):
    """u(xi) from Reichardt's profile with u_tau from the friction factor; nu = U D / Re."""
    xi = np.clip(np.abs(np.asarray(xi, dtype=float)), 0.0, 1.0)
    u_tau = friction_velocity(U, Re, method)
    # y+ = (1 - xi) R u_tau / nu with R/nu = Re / (2U)
    y_plus = (1.0 - xi) * u_tau * Re / (2.0 * U)
    return u_tau * reichardt(y_plus)
