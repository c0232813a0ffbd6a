"""Read an OpenFOAM run back into the normalized result Dataset.

The wedge gives u at cell centres r_j. The radial profile is reconstructed piecewise linearly in
xi^2 through the centres and the no-slip wall (u = 0 at xi = 1), linearly extrapolated to the
axis (u is even in r, so smooth in xi^2), then evaluated on the analysis quadrature and binned
like any Eulerian field (analysis.binning).
"""

from __future__ import annotations

import numpy as np
from foamlib import FoamCase

from analysis.binning import bin_eulerian, section_quadrature
from pipebench.result import base_attrs, make_result

from .render import viscosity_bounds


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


def evaluate_profile(xi2_nodes, u_nodes, xi2):
    u = np.interp(xi2, xi2_nodes, u_nodes)
    below = xi2 < xi2_nodes[0]
    if below.any() and len(xi2_nodes) > 1:
        slope = (u_nodes[1] - u_nodes[0]) / (xi2_nodes[1] - xi2_nodes[0])
        u[below] = u_nodes[0] + slope * (xi2[below] - xi2_nodes[0])
    return u


def read(scene, case_dir, run):
    """Normalized Dataset of a finished (or failed) run."""
    attrs = base_attrs(scene)
    attrs.update({
        "status": run.status, "reason": run.reason, "wall_s": run.wall_s, "cores": 1,
        "n_steps": run.n_steps, "dt": 1.0,
        "dt_limit": "steady SIMPLE: one pseudo-time step per iteration",
        "solver_version": run.solver_version, "converged": int(run.converged),
        "mesh": "axisymmetric wedge, cyclic ends",
    })
    if scene.rheology.kind != "newtonian":
        attrs["nu_min"], attrs["nu_max"] = viscosity_bounds(scene)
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
    nodes, u_nodes = radial_profile(C, U, R)
    y, z, w, sec = section_quadrature(R)
    u = evaluate_profile(nodes, u_nodes, (y**2 + z**2) / R**2)
    mean, std = bin_eulerian(u, w, sec)
    return make_result(attrs, u_liquid=mean, u_liquid_std=std)
