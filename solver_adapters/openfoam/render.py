"""Render a Scene into an OpenFOAM v1912 case directory (dictionaries written by foamlib).

Single-phase laminar scenes get simpleFoam on an axisymmetric wedge with cyclic (periodic)
ends, driven to the bulk velocity U by the `meanVelocityForce` fvOption. A laminar case holds
no k/epsilon/omega/nut files and its turbulenceProperties says only `laminar`.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from foamlib import FoamFile

from .foamdict import write_dict
from .mesh import write_wedge_block_mesh

def render(scene, case_dir):
    """Write a complete, runnable case for scene into case_dir (emptied first)."""
    case_dir = Path(case_dir)
    if scene.particles is not None:
        raise NotImplementedError("particle-laden OpenFOAM scenes (DPMFoam) are issue 7")
    if scene.turbulence is not None:  # k-omega SST / k-epsilon wedge and O-grid: issue 3
        raise NotImplementedError("turbulent RANS OpenFOAM scenes are issue 3")
    if case_dir.exists():
        shutil.rmtree(case_dir)
    for sub in ("system", "constant", "0"):
        (case_dir / sub).mkdir(parents=True)
    write_wedge_block_mesh(case_dir / "system" / "blockMeshDict", scene)
    write_control_dict(case_dir, scene)
    write_schemes(case_dir)
    write_solution(case_dir, scene)
    write_transport(case_dir, scene)
    write_turbulence(case_dir, scene)
    write_fv_options(case_dir, scene)
    write_fields(case_dir, scene)
    (case_dir / "case.foam").touch()
    return case_dir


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
    })


def write_schemes(case_dir):
    write_dict(case_dir / "system" / "fvSchemes", {
        "ddtSchemes": {"default": "steadyState"},
        "gradSchemes": {"default": ("Gauss", "linear")},
        # fully developed flow has no net convection; linear keeps second order
        "divSchemes": {"default": "none", "div(phi,U)": ("bounded", "Gauss", "linear"),
                       "div((nuEff*dev2(T(grad(U)))))": ("Gauss", "linear")},
        "laplacianSchemes": {"default": ("Gauss", "linear", "corrected")},
        "interpolationSchemes": {"default": "linear"},
        "snGradSchemes": {"default": "corrected"},
    })


def write_solution(case_dir, scene):
    write_dict(case_dir / "system" / "fvSolution", {
        "solvers": {
            "p": {"solver": "GAMG", "smoother": "GaussSeidel", "tolerance": 1e-12, "relTol": 0.01},
            "U": {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-12,
                  "relTol": 0.01},
        },
        "SIMPLE": {"nNonOrthogonalCorrectors": 0, "consistent": True, "pRefCell": 0, "pRefValue": 0.0,
                   "residualControl": {"p": 1e-9, "U": 1e-10}},
        "relaxationFactors": {"equations": {"U": 0.95}, "fields": {"p": 1.0}},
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
    else:  # bingham and herschel_bulkley: nu = min(nu0, (tau0 + k gamma^n) / gamma)
        write_dict(path, {"transportModel": "HerschelBulkley", "HerschelBulkleyCoeffs": {
            "k": rheology.K / rho, "n": rheology.n, "tau0": rheology.tau_y / rho, "nu0": nu_max}})


def viscosity_bounds(scene, span=1e3):
    """(nu_min, nu_max), m2/s: the apparent viscosity over shear rates from gamma_w/span to
    span*gamma_w, gamma_w the analytical wall shear rate; for yield-stress fluids nu_max is the
    plug plateau nu0 at gamma_w/span."""
    r = scene.rheology
    gamma_w = ((scene.wall_shear_stress - r.tau_y) / r.K) ** (1 / r.n)
    nu = lambda g: (r.tau_y + r.K * g**r.n) / g / r.rho  # noqa: E731
    values = (nu(gamma_w / span), nu(gamma_w * span))
    return min(values), max(values)


def write_turbulence(case_dir, scene):
    write_dict(case_dir / "constant" / "turbulenceProperties", {"simulationType": "laminar"})


def write_fv_options(case_dir, scene):
    write_dict(case_dir / "constant" / "fvOptions", {"momentumSource": {
        "type": "meanVelocityForce", "active": True, "selectionMode": "all",
        "fields": ["U"], "Ubar": [scene.U, 0, 0], "relaxation": 1.0,
    }})


def write_fields(case_dir, scene):
    wedge = {"front": {"type": "wedge"}, "back": {"type": "wedge"},
             "inlet": {"type": "cyclic"}, "outlet": {"type": "cyclic"}}
    write_dict(case_dir / "0" / "U", {
        "FoamFile": {"version": 2.0, "format": "ascii", "class": "volVectorField", "object": "U"},
        "dimensions": FoamFile.DimensionSet(length=1, time=-1),
        "internalField": [scene.U, 0.0, 0.0],
        "boundaryField": {"pipe_wall": {"type": "noSlip"}, **wedge},
    })
    write_dict(case_dir / "0" / "p", {
        "FoamFile": {"version": 2.0, "format": "ascii", "class": "volScalarField", "object": "p"},
        "dimensions": FoamFile.DimensionSet(length=2, time=-2),
        "internalField": 0.0,
        "boundaryField": {"pipe_wall": {"type": "zeroGradient"}, **wedge},
    })

