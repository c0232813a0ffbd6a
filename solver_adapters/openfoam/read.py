"""Read an OpenFOAM run back into the normalized result Dataset.

The wedge gives u at cell centres r_j. The radial profile is reconstructed piecewise linearly in
xi^2 through the centres and the no-slip wall (u = 0 at xi = 1), linearly extrapolated to the
axis (u is even in r, so smooth in xi^2); in turbulent runs the wall cell follows the wall law
the wall functions assume there instead of a line. The profile is evaluated on the analysis
quadrature and binned like any Eulerian field (analysis.binning). The O-grid makes no axisymmetry assumption: the
axially averaged cell values and the no-slip wall are interpolated linearly over the cross
section (Delaunay triangles) onto the same quadrature.

Turbulent runs also record the Darcy friction factor from the driving gradient beside Blasius,
Colebrook and Prandtl-Karman, the friction velocity and the first-cell y+.
"""

from __future__ import annotations

import numpy as np
from foamlib import FoamCase
from scipy.interpolate import LinearNDInterpolator, NearestNDInterpolator

from pipebench.binning import bin_eulerian, section_quadrature
from pipebench.result import base_attrs, make_result
from references.turbulent import friction_factor, reichardt

from . import turbulence
from .mesh import mesh_kind
from .render import plateau_span, viscosity_bounds, yield_regularisation

WALL_POINTS = 720
REGULARISATION = {
    "plateau": "HerschelBulkley, nu capped at nu0 = nu(gamma_w / plateau_span)",
    "papanastasiou": "strainRateFunction table of tau_y (1 - exp(-m gamma)) + K gamma^n, "
                     "m = plateau_span / gamma_w",
}
MESH_DESCRIPTION = {"wedge": "axisymmetric 1-degree wedge, cyclic ends",
                    "ogrid": "3D O-grid (core block + 4 ring blocks), cyclic ends"}


def latest_fields(case_dir):
    time_dir = FoamCase(case_dir)[-1]
    C = np.asarray(time_dir["C"].internal_field, dtype=float)
    U = np.asarray(time_dir["U"].internal_field, dtype=float)
    V = np.asarray(time_dir["V"].internal_field, dtype=float)
    return C, U, V


def radial_profile(C, U, R):
    """(xi^2 nodes, u nodes): axial velocity averaged over cells at the same radius, plus wall."""
    xi2 = (C[:, 1] ** 2 + C[:, 2] ** 2) / R**2
    key = np.round(xi2, 10)
    nodes, inverse = np.unique(key, return_inverse=True)
    u = np.bincount(inverse, U[:, 0]) / np.bincount(inverse)
    return np.append(nodes, 1.0), np.append(u, 0.0)


def evaluate_profile(xi2_nodes, u_nodes, xi2, R_plus=None):
    """u at xi2 from the nodes (the last node is the wall). With R_plus = R u_tau / nu (wall
    functions), u between the outermost cell centre and the wall follows the wall law the model
    assumes there, u_c reichardt(y+)/reichardt(y_c+), instead of a straight line."""
    u = np.interp(xi2, xi2_nodes, u_nodes)
    if R_plus is not None and len(xi2_nodes) > 1:
        y_c = 1.0 - np.sqrt(xi2_nodes[-2])
        y = 1.0 - np.sqrt(np.clip(xi2, 0.0, 1.0))
        near = y < y_c
        u[near] = u_nodes[-2] * reichardt(y[near] * R_plus) / reichardt(y_c * R_plus)
    below = xi2 < xi2_nodes[0]
    if below.any() and len(xi2_nodes) > 1:
        slope = (u_nodes[1] - u_nodes[0]) / (xi2_nodes[1] - xi2_nodes[0])
        u[below] = u_nodes[0] + slope * (xi2[below] - xi2_nodes[0])
    return u


def cross_section_profile(C, U, R, y, z):
    """u at quadrature points (y, z): axial layers averaged, linear over the cross section."""
    key = np.round(C[:, 1:3] / R, 9)
    points, inverse = np.unique(key, axis=0, return_inverse=True)
    inverse = inverse.ravel()
    u = np.bincount(inverse, U[:, 0]) / np.bincount(inverse)
    a = np.linspace(0, 2 * np.pi, WALL_POINTS, endpoint=False)
    points = np.vstack([points, np.c_[np.cos(a), np.sin(a)]])
    u = np.append(u, np.zeros(WALL_POINTS))
    target = np.c_[y, z] / R
    out = LinearNDInterpolator(points, u)(target)
    outside = ~np.isfinite(out)  # slivers between the wall polygon and the circle
    out[outside] = NearestNDInterpolator(points, u)(target[outside])
    return out


def turbulence_attrs(scene, G, C):
    """Friction factor, its correlations, u_tau and first-cell y+ of a turbulent run."""
    rho, U, R = scene.rheology.rho, scene.U, scene.geometry.R
    tau_w = G * rho * R / 2
    Re = scene.reynolds["Re"].value
    u_tau = np.sqrt(abs(tau_w) / rho)
    y1 = R - np.sqrt(C[:, 1] ** 2 + C[:, 2] ** 2).max()
    attrs = {"friction_factor": 8 * tau_w / (rho * U**2), "u_tau": u_tau,
             "y_plus_first_cell": y1 * u_tau * rho / scene.rheology.K,
             "wall_treatment": turbulence.WALL_TREATMENT[scene.turbulence.model]}
    for method in ("blasius", "colebrook", "prandtl_karman"):
        attrs[f"friction_factor_{method}"] = friction_factor(Re, method)
    return attrs


def read(scene, case_dir, run):
    """Normalized Dataset of a finished (or failed) run."""
    attrs = base_attrs(scene)
    attrs.update({
        "status": run.status, "reason": run.reason, "wall_s": run.wall_s,
        "cores": getattr(run, "cores", 1),
        "n_steps": run.n_steps, "dt": 1.0,
        "dt_limit": "steady SIMPLE: one pseudo-time step per iteration",
        "solver_version": run.solver_version, "converged": int(run.converged),
        "iteration_error": getattr(run, "iteration_error", np.nan),
        "mesh": MESH_DESCRIPTION[mesh_kind(scene)],
    })
    if scene.rheology.kind != "newtonian":
        attrs["nu_min"], attrs["nu_max"] = viscosity_bounds(scene)
    if scene.rheology.tau_y:
        attrs["plateau_span"] = plateau_span(scene)
        attrs["yield_regularisation"] = REGULARISATION[yield_regularisation(scene)]
    if run.gradient:
        G = run.gradient[-1]  # kinematic, m/s2
        attrs["pressure_gradient"] = G * scene.rheology.rho
        attrs["wall_shear_stress"] = G * scene.rheology.rho * scene.geometry.R / 2
    if run.status != "ok":
        return make_result(attrs)
    R = scene.geometry.R
    C, U, V = latest_fields(case_dir)
    attrs["n_elements"] = len(V)
    attrs["U_measured"] = float(np.sum(U[:, 0] * V) / np.sum(V))
    if scene.turbulence is not None and run.gradient:
        attrs.update(turbulence_attrs(scene, run.gradient[-1], C))
    y, z, w, sec = section_quadrature(R)
    if mesh_kind(scene) == "ogrid":
        u = cross_section_profile(C, U, R, y, z)
    else:
        nodes, u_nodes = radial_profile(C, U, R)
        R_plus = None
        if scene.turbulence is not None and "u_tau" in attrs:
            R_plus = attrs["u_tau"] * R * scene.rheology.rho / scene.rheology.K
        u = evaluate_profile(nodes, u_nodes, (y**2 + z**2) / R**2, R_plus)
    mean, std = bin_eulerian(u, w, sec)
    return make_result(attrs, u_liquid=mean, u_liquid_std=std)
