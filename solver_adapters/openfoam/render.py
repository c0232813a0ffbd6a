"""Render a Scene into an OpenFOAM v1912 case directory (dictionaries written by foamlib).

Single-phase scenes get simpleFoam on an axisymmetric wedge (or the 3D O-grid) with cyclic
(periodic) ends, driven to the bulk velocity U by the `meanVelocityForce` fvOption. A laminar
case holds no k/epsilon/omega/nut files and its turbulenceProperties says only `laminar`;
a turbulent case holds exactly the fields of its RAS model (turbulence.py).

Convection uses upwind interpolation: the fully developed solution does not vary along x and
has no radial velocity, so every convective flux difference vanishes at convergence whatever
the scheme (the answer is unchanged), while upwinding keeps the SIMPLE matrix diagonally
dominant, which converges in about a tenth of the iterations (README, "Case").
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np

from . import turbulence
from .foamdict import write_dict, write_field
from .mesh import SHEARED_LAYER_SHARE, mesh_kind, write_block_mesh


def render(scene, case_dir):
    """Write a complete, runnable case for scene into case_dir (emptied first)."""
    case_dir = Path(case_dir)
    if scene.particles is not None:
        raise NotImplementedError("particle-laden OpenFOAM scenes (DPMFoam) are issue 7")
    if case_dir.exists():
        shutil.rmtree(case_dir)
    for sub in ("system", "constant", "0"):
        (case_dir / sub).mkdir(parents=True)
    write_block_mesh(case_dir / "system" / "blockMeshDict", scene)
    write_control_dict(case_dir, scene)
    write_schemes(case_dir, scene)
    write_solution(case_dir, scene)
    write_transport(case_dir, scene)
    write_turbulence(case_dir, scene)
    write_fv_options(case_dir, scene)
    write_fields(case_dir, scene)
    if scene.settings.get("ranks", 1) > 1:
        write_decomposition(case_dir, scene.settings["ranks"])
    (case_dir / "case.foam").touch()
    return case_dir


def write_decomposition(case_dir, ranks):
    """PT-Scotch decomposition into `ranks` subdomains; the controlDict loads its library."""
    write_dict(case_dir / "system" / "decomposeParDict",
               {"numberOfSubdomains": int(ranks), "method": "ptscotch"})
    write_dict(case_dir / "system" / "controlDict", {"libs": ["libptscotchDecomp.so"]})


def write_control_dict(case_dir, scene):
    iterations = int(scene.settings.get("max_iterations", 20000))
    write_dict(case_dir / "system" / "controlDict", {
        "application": "simpleFoam", "startFrom": "latestTime", "startTime": 0,
        "stopAt": "endTime", "endTime": iterations, "deltaT": 1,
        "writeControl": "timeStep", "writeInterval": iterations, "purgeWrite": 0,
        "writeFormat": "ascii", "writePrecision": 12, "writeCompression": False,
        "timeFormat": "general", "timePrecision": 8,
        # the run monitor ends a converged run by setting stopAt writeNow
        "runTimeModifiable": True,
        "OptimisationSwitches": {"fileModificationSkew": 0},
        "functions": {"probes": probes(scene)},
    })


PROBE_RADII = (0.001, 0.5, 0.9)  # xi; the run monitor watches the profile converge here


def probes(scene):
    L, R = scene.geometry.length, scene.geometry.R
    return {"type": "probes", "libs": ["libsampling.so"], "fields": ["U"],
            "writeControl": "timeStep", "writeInterval": 1,
            "probeLocations": [[L / 2, xi * R, 0.0] for xi in PROBE_RADII]}


def write_schemes(case_dir, scene):
    upwind = ("bounded", "Gauss", "upwind")
    div = {"default": "none", "div(phi,U)": upwind,
           "div((nuEff*dev2(T(grad(U)))))": ("Gauss", "linear")}
    if scene.turbulence is not None:
        div.update({f"div(phi,{name})": upwind for name in turbulence.transported(scene)})
    write_dict(case_dir / "system" / "fvSchemes", {
        "ddtSchemes": {"default": "steadyState"},
        "gradSchemes": {"default": ("Gauss", "linear")},
        "divSchemes": div,
        "laplacianSchemes": {"default": ("Gauss", "linear", "corrected")},
        "interpolationSchemes": {"default": "linear"},
        "snGradSchemes": {"default": "corrected"},
        "wallDist": {"method": "meshWave"},
    })


def write_solution(case_dir, scene):
    smooth = {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-12,
              "relTol": 0.01}
    solvers = {"p": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-12, "relTol": 0.01},
               "U": smooth}
    # SIMPLEC tolerates little under-relaxation; the turbulent source terms need more
    relax = {"U": scene.settings.get("relax_U", 0.95 if scene.turbulence is None else 0.9)}
    if scene.turbulence is not None:
        for name in turbulence.transported(scene):
            solvers[name] = smooth
            relax[name] = scene.settings.get("relax_turbulence", 0.7)
    write_dict(case_dir / "system" / "fvSolution", {
        "solvers": solvers,
        "SIMPLE": {"nNonOrthogonalCorrectors": 0, "consistent": True, "pRefCell": 0, "pRefValue": 0.0,
                   "residualControl": {"p": 1e-9, "U": 1e-10}},
        "relaxationFactors": {"equations": relax, "fields": {"p": 1.0}},
    })


def write_transport(case_dir, scene):
    """Kinematic rheology (OpenFOAM's incompressible models divide stresses by rho).

    Generalised-Newtonian viscosities are unbounded where the shear rate vanishes (the axis);
    the bounds come from viscosity_bounds and are recorded in the result.
    """
    rheology, path = scene.rheology, case_dir / "constant" / "transportProperties"
    rho = rheology.rho
    if rheology.kind == "newtonian":
        write_dict(path, {"transportModel": "Newtonian", "nu": rheology.K / rho})
        return
    nu_min, nu_max = viscosity_bounds(scene)
    if rheology.kind == "power_law":
        write_dict(path, {"transportModel": "powerLaw", "powerLawCoeffs": {
            "k": rheology.K / rho, "n": rheology.n, "nuMin": nu_min, "nuMax": nu_max}})
    elif yield_regularisation(scene) == "papanastasiou":
        write_dict(path, {"transportModel": "strainRateFunction", "strainRateFunctionCoeffs": {
            "function": ("table", papanastasiou_table(scene))}})
    else:  # bingham and herschel_bulkley: nu = min(nu0, (tau0 + k gamma^n) / gamma)
        write_dict(path, {"transportModel": "HerschelBulkley", "HerschelBulkleyCoeffs": {
            "k": rheology.K / rho, "n": rheology.n, "tau0": rheology.tau_y / rho, "nu0": nu_max}})


def yield_regularisation(scene):
    """"plateau" (OpenFOAM's HerschelBulkley, nu capped at nu0) or "papanastasiou".

    With the plateau, SIMPLE's Picard update of the viscosity contracts like tau_y / tau in
    the cell just outside the plug, i.e. 1 - (tau_w - tau_y) / (tau_y span) for Bingham: large
    plugs (tau_y near tau_w) need more than 50 000 iterations at 80 cells (Bingham r_p 0.6 and
    0.8 R, HB n 1.6 r_p 0.8 R, measured). Papanastasiou's smooth stress,
    tau_y (1 - exp(-m gamma)), with the same plug creep (m = span / gamma_w) contracts far
    faster there (HB n 1.6 r_p 0.8 R: 29 500 iterations, RMS 0.37 % of U). For small plugs the
    plateau is kept: it is the more accurate of the two at equal span (Bingham tau_y 7 Pa:
    0.10 % against 0.18 % of U), so `auto` (the default) switches where the mesh starts
    grading to the plug edge, r_p > (1 - sheared_layer_share) R."""
    choice = scene.settings.get("yield_regularisation", "auto")
    if choice != "auto":
        return choice
    return "papanastasiou" if scene.plug_radius > 1.0 - sheared_layer_share(scene) else "plateau"


def sheared_layer_share(scene):
    return scene.settings.get("sheared_layer_share", SHEARED_LAYER_SHARE)


def papanastasiou_table(scene, points=600):
    """(gamma, nu) pairs, log-spaced from 1e-8 to 1e3 gamma_w (strainRateFunction interpolates
    linearly and clamps outside), of tau = tau_y (1 - exp(-m gamma)) + K gamma^n,
    m = plateau_span / gamma_w."""
    r = scene.rheology
    g_w = wall_shear_rate(scene)
    m = plateau_span(scene) / g_w
    g = g_w * np.logspace(-8, 3, points)
    nu = (r.tau_y * -np.expm1(-m * g) + r.K * g**r.n) / g / r.rho
    return [[float(a), float(b)] for a, b in zip(g, nu)]


def viscosity_bounds(scene, span=None):
    """(nu_min, nu_max), m2/s: the apparent viscosity over shear rates from gamma_w/span to
    span*gamma_w, gamma_w the analytical wall shear rate; for yield-stress fluids nu_max is the
    plug plateau nu0 at gamma_w/span (span from plateau_span)."""
    r = scene.rheology
    if r.tau_y and span is None and yield_regularisation(scene) == "papanastasiou":
        nu = [row[1] for row in papanastasiou_table(scene)]
        return min(nu), max(nu)
    span = span or (plateau_span(scene) if r.tau_y else 1e3)
    gamma_w = wall_shear_rate(scene)
    nu = lambda g: (r.tau_y + r.K * g**r.n) / g / r.rho  # noqa: E731
    values = (nu(gamma_w / span), nu(gamma_w * span))
    return min(values), max(values)


def wall_shear_rate(scene):
    """gamma_w (1/s) of the analytical laminar flow: tau_w = tau_y + K gamma_w^n."""
    r = scene.rheology
    return ((scene.wall_shear_stress - r.tau_y) / r.K) ** (1 / r.n)


def plateau_span(scene):
    """gamma_w over the plateau shear rate of the regularised yield-stress model.

    The plateau nu0 lets the plug creep at about gamma_w/span, which moves the plug by
    du ~ tau_w r_p^2 gamma_w / (2 R tau_y span). The span is the smallest that keeps du/U below
    `plug_creep_tolerance` (default 0.5 %), within [100, `max_plateau_span`]: OpenFOAM's
    Picard update of the viscosity converges about span times slower near the yield surface,
    so a needlessly stiff plateau only costs time (measured in the README)."""
    r, R = scene.rheology, scene.geometry.R
    tau_w = scene.wall_shear_stress
    r_p = R * r.tau_y / tau_w
    creep = tau_w * r_p**2 * wall_shear_rate(scene) / (2 * R * r.tau_y * scene.U)
    tol = scene.settings.get("plug_creep_tolerance", 0.005)
    return float(min(max(creep / tol, 100.0), scene.settings.get("max_plateau_span", 1000.0)))


def write_turbulence(case_dir, scene):
    entries = {"simulationType": "laminar"} if scene.turbulence is None else turbulence.properties(scene)
    write_dict(case_dir / "constant" / "turbulenceProperties", entries)


def write_fv_options(case_dir, scene):
    write_dict(case_dir / "constant" / "fvOptions", {"momentumSource": {
        "type": "meanVelocityForce", "active": True, "selectionMode": "all",
        "fields": ["U"], "Ubar": [scene.U, 0, 0], "relaxation": 1.0,
    }})


def periodic_patches(scene):
    """Boundary conditions shared by every field on the non-wall patches."""
    patches = {"inlet": {"type": "cyclic"}, "outlet": {"type": "cyclic"}}
    if mesh_kind(scene) == "wedge":
        patches.update({"front": {"type": "wedge"}, "back": {"type": "wedge"}})
    return patches


def write_fields(case_dir, scene):
    others = periodic_patches(scene)
    write_field(case_dir, "U", "volVectorField", (1, -1), [scene.U, 0.0, 0.0],
                {"pipe_wall": {"type": "noSlip"}, **others})
    write_field(case_dir, "p", "volScalarField", (2, -2), 0.0,
                {"pipe_wall": {"type": "zeroGradient"}, **others})
    if scene.turbulence is None:
        return
    for name, (dims, value, wall, wall_value) in turbulence.field_entries(scene).items():
        write_field(case_dir, name, "volScalarField", dims, value,
                    {"pipe_wall": {"type": wall, "value": wall_value}, **others})
