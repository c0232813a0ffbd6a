"""Render a particle-laden Scene into a DPMFoam (OpenFOAM v1912) case: the four-way coupled
CFD-DEM of paper section 3.1.

Geometry: the 3D O-grid of solver_adapters.openfoam.mesh with cyclic ends (parcels cross cyclic
patches; they fail on wedge patches). The section is `section_length_R` radii long and its cells
are sized from the ladder resolution N (radial cells axis to wall of the wedge-equivalent mesh),
axially `axial_cell_dp` particle diameters; the cell-to-particle size ratios are recorded.

Particles: the YADE packing of the section at the case's C_s (solver_adapters.yade.packing),
1 parcel = 1 particle, injected at t = 0 with the bulk velocity.

Forces (paper eq. 7): sphereDrag (the isolated-sphere drag of Fluent's spherical law, the
paper's drag; no voidage correction, as the paper), pressureGradient, virtualMass (Cvm 0.5),
SaffmanMeiLiftForce (shear lift; the paper's Magnus lift of particle spin has no v1912 model),
gravity (with buoyancy), Hertz pair and wall contact with the paper's E, nu, e (alpha =
sqrt(5) beta(e), verified in the DEM issue) and friction 0.4. Turbulent cases add
stochasticDispersionRAS (the DRW analogue) and k-omega SST; laminar cases have neither.

Driving: DPMFoam ignores fvOptions, so the flow is driven by a jump of the kinematic pressure
on the cyclic pair; chunks.py corrects the jump between restart chunks.

Coupling: the particle momentum source enters the liquid explicitly: with v1912's semiImplicit
source the laden section runs away from its flux (measured in the README), and the particle
response time, rho_s d_p^2 / (18 mu), is longer than the 1 ms step, which an explicit source needs.
"""

from __future__ import annotations

import dataclasses
import math
import shutil
from pathlib import Path

import numpy as np
from foamlib import FoamFile

from references import laminar, paper_tables, turbulent
from references.hertz import zeta_for_restitution
from solver_adapters.openfoam import turbulence
from solver_adapters.openfoam.dem_contact import collision_model, write_positions
from solver_adapters.openfoam.foamdict import header, write_dict, write_field
from solver_adapters.openfoam.mesh import CORE_CORNER_RADIUS, ogrid_cells, write_ogrid_block_mesh
from solver_adapters.openfoam.render import viscosity_bounds

PHASE = "liquid"
_TABLE2 = paper_tables()["table2"]
CONTACT = {"E": _TABLE2["youngs_modulus_kPa"]["cfd_dem"] * 1e3, "nu": _TABLE2["poisson_ratio"]["cfd_dem"],
           "e": _TABLE2["restitution"]["cfd_dem"], "mu": _TABLE2["friction"]["cfd_dem"]}
VIRTUAL_MASS_COEFF = 0.5
COLLISION_STEPS = 12  # collisionResolutionSteps: DEM subcycles per estimated collision time
ALPHA_MAX = 0.9  # DPMFoam clips the particle fraction of a cell at this (alpha_c >= 0.1)


def contact_of(scene):
    """The contact properties: Table 2's, with E and e from settings `contact_E`, `contact_e`
    where given (the stability map's DEM sweep)."""
    s = scene.settings
    return dict(CONTACT, **{k: float(s[f"contact_{k}"]) for k in ("E", "e") if f"contact_{k}" in s})


def fluid_dt(settings):
    """The fluid step, s: setting `dt` times `dt_factor` (default 1; the stability map's step
    multiple)."""
    return float(settings.get("dt", 1e-3)) * float(settings.get("dt_factor", 1.0))


def field(name):
    return f"{name}.{PHASE}"


def cell_layout(scene):
    """Cells and their sizes over d_p: {n_t, n_r, n_x, core, ring_radial, ring_tangential_wall,
    axial} (sizes as multiples of d_p), and the radius over R of the wall's face centres: the
    wall is 4 n_t flat faces between nodes on the circle, so a sphere in contact sits up to
    R (1 - cos(pi / 4 n_t)) further in than against the true cylinder."""
    R, d = scene.geometry.R, scene.particles.d_p
    n_t, n_r = ogrid_cells(scene.resolution)
    L = scene.geometry.length
    n_x = max(1, round(L / (scene.settings.get("axial_cell_dp", 2.0) * d)))
    return {"n_t": n_t, "n_r": n_r, "n_x": n_x,
            "core_over_dp": math.sqrt(2) * CORE_CORNER_RADIUS * R / n_t / d,
            "ring_radial_over_dp": (1 - CORE_CORNER_RADIUS) * R / n_r / d,
            "ring_tangential_wall_over_dp": 0.5 * math.pi * R / n_t / d,
            "axial_over_dp": L / n_x / d,
            "wall_face_radius_over_R": math.cos(math.pi / (4 * n_t))}


def render(scene, case_dir, packing):
    """Write the DPMFoam case for scene with the parcels of packing (neutral packing Dataset)."""
    if scene.particles is None:
        raise ValueError(f"case {scene.case!r}: cfd_dem needs a particle-laden case")
    case_dir = Path(case_dir)
    if case_dir.exists():
        shutil.rmtree(case_dir)
    for sub in ("system", "constant", "0"):
        (case_dir / sub).mkdir(parents=True)
    layout = cell_layout(scene)
    mesh_scene = dataclasses.replace(scene, settings=dict(scene.settings, axial_cells=layout["n_x"]))
    write_ogrid_block_mesh(case_dir / "system" / "blockMeshDict", mesh_scene)
    dt = fluid_dt(scene.settings)
    write_control(case_dir, dt, 0.0, dt, 1)  # replaced per chunk by run.py
    write_schemes(case_dir, scene)
    write_solution(case_dir, scene)
    write_transport(case_dir, scene)
    write_turbulence(case_dir, scene)
    write_dict(case_dir / "constant" / "g", {
        "FoamFile": header("uniformDimensionedVectorField", "g"),
        "dimensions": FoamFile.DimensionSet(length=1, time=-2), "value": list(scene.gravity)})
    L = scene.geometry.length
    pts = np.column_stack([packing["x"].values % L, packing["y"].values, packing["z"].values])
    write_positions(case_dir / "constant" / "kinematicCloudPositions", pts)
    write_cloud(case_dir, scene)
    (case_dir / "case.foam").touch()
    return layout


def write_control(case_dir, dt, start, end, write_every):
    """controlDict of one chunk (no function objects: the reader averages the written fields,
    which a restart per sampling chunk would reset in fieldAverage)."""
    entries = {
        "application": "DPMFoam", "startFrom": "latestTime", "startTime": 0, "stopAt": "endTime",
        "endTime": end, "deltaT": dt, "writeControl": "timeStep", "writeInterval": write_every,
        "purgeWrite": 0, "writeFormat": "ascii", "writePrecision": 10,
        "writeCompression": False, "timeFormat": "general", "timePrecision": 10,
        "runTimeModifiable": False, "adjustTimeStep": False,
    }
    write_dict(Path(case_dir) / "system" / "controlDict", entries)


def write_schemes(case_dir, scene):
    div = {"default": ("Gauss", "linear"),
           f"div(alphaPhi.{PHASE},U.{PHASE})": ("Gauss", "linearUpwind", "unlimited"),
           f"div(((alpha.{PHASE}*nuEff.{PHASE})*dev2(T(grad(U.{PHASE})))))": ("Gauss", "linear")}
    if scene.turbulence is not None:
        for name in turbulence.transported(scene):
            div[f"div(alphaPhi.{PHASE},{field(name)})"] = ("bounded", "Gauss", "upwind")
    write_dict(Path(case_dir) / "system" / "fvSchemes", {
        "ddtSchemes": {"default": "Euler"}, "gradSchemes": {"default": ("Gauss", "linear")},
        "divSchemes": div, "laplacianSchemes": {"default": ("Gauss", "linear", "corrected")},
        "interpolationSchemes": {"default": "linear"}, "snGradSchemes": {"default": "corrected"},
        "wallDist": {"method": "meshWave"},
    })


def write_solution(case_dir, scene):
    smooth = {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-8,
              "relTol": 0}
    pcg = {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-8, "relTol": 0}
    solvers = {"p": dict(pcg, relTol=0.01), "pFinal": pcg, f"{field('U')}": smooth,
               f"{field('U')}Final": smooth}
    if scene.turbulence is not None:
        for name in turbulence.transported(scene):
            solvers[field(name)] = smooth
            solvers[field(name) + "Final"] = smooth
    write_dict(Path(case_dir) / "system" / "fvSolution", {
        "solvers": solvers,
        "PIMPLE": {"nOuterCorrectors": 1, "nCorrectors": 2, "momentumPredictor": True,
                   "nNonOrthogonalCorrectors": 0, "pRefCell": 0, "pRefValue": 0},
        "relaxationFactors": {},
    })


def write_transport(case_dir, scene):
    """Kinematic rheology of the continuous phase; DPMFoam's singlePhaseTransportModel takes
    the same viscosity models as simpleFoam (powerLaw for the CMC, bounded like the single-phase
    runs)."""
    r = scene.rheology
    entries = {"continuousPhase": PHASE, f"rho.{PHASE}": r.rho}
    if r.kind == "newtonian":
        entries.update({"transportModel": "Newtonian", "nu": r.K / r.rho})
    elif r.kind == "power_law":
        nu_min, nu_max = viscosity_bounds(scene)
        entries.update({"transportModel": "powerLaw", "powerLawCoeffs": {
            "k": r.K / r.rho, "n": r.n, "nuMin": nu_min, "nuMax": nu_max}})
    else:
        raise ValueError(f"case {scene.case!r}: cfd_dem takes newtonian or power_law liquids, "
                         f"not {r.kind}")
    write_dict(Path(case_dir) / "constant" / "transportProperties", entries)


def write_turbulence(case_dir, scene):
    entries = ({"simulationType": "laminar"} if scene.turbulence is None
               else turbulence.properties(scene))
    write_dict(Path(case_dir) / "constant" / f"turbulenceProperties.{PHASE}", entries)


def initial_velocity(scene, C):
    """Axial liquid velocity at cell centres C: the single-phase developed profile at U (power
    law, or the 1/7 law when turbulent), so the first chunk starts near the developed flow."""
    xi = np.clip(np.hypot(C[:, 1], C[:, 2]) / scene.geometry.R, 0.0, 1.0)
    if scene.turbulence is not None:
        u = turbulent.seventh_power_profile(xi, scene.U)
    else:
        u = laminar.laminar_profile(xi, scene.rheology, scene.U, scene.geometry.R)
    return np.column_stack([u, np.zeros_like(u), np.zeros_like(u)])


def write_fields(case_dir, scene, C, jump):
    """0/ fields: velocity from initial_velocity, p with the fixedJump pair, turbulence fields."""
    case_dir = Path(case_dir)
    periodic = {"inlet": {"type": "cyclic"}, "outlet": {"type": "cyclic"}}
    write_field(case_dir, field("U"), "volVectorField", (1, -1), initial_velocity(scene, C),
                {"pipe_wall": {"type": "noSlip"}, **periodic})
    write_jump(case_dir / "0" / "p", jump, new=True)
    if scene.turbulence is None:
        return
    for name, (dims, value, wall, wall_value) in turbulence.field_entries(scene).items():
        if name == "nut":
            wall = "nutkWallFunction"  # first cells sit at y+ ~ 20: the log-law wall function
        write_field(case_dir, field(name), "volScalarField", dims, value,
                    {"pipe_wall": {"type": wall, "value": wall_value}, **periodic})


def write_jump(path, jump, new=False):
    """p (kinematic, m2/s2) with the driving jump across the cyclic pair, written in place.
    uniformJump (a constant Function1) rather than fixedJump, whose `jump` is a field entry
    foamlib will not write."""
    boundary = {
        "pipe_wall": {"type": "fixedFluxPressure", "value": 0.0},
        "inlet": {"type": "uniformJump", "patchType": "cyclic",
                  "jumpTable": ("constant", -float(jump)), "value": 0.0},
        "outlet": {"type": "uniformJump", "patchType": "cyclic", "value": 0.0},
    }
    if new:
        write_dict(path, {"FoamFile": header("volScalarField", "p"),
                          "dimensions": FoamFile.DimensionSet(length=2, time=-2),
                          "internalField": 0.0, "boundaryField": boundary})
        return
    f = FoamFile(path)
    with f:
        f["boundaryField"]["inlet"]["jumpTable"] = ("constant", -float(jump))


def particle_forces(scene):
    U = field("U")
    return {"sphereDrag": {}, "gravity": {}, "pressureGradient": {"U": U},
            "virtualMass": {"U": U, "Cvm": VIRTUAL_MASS_COEFF},
            "SaffmanMeiLiftForce": {"U": U}}


def write_cloud(case_dir, scene):
    p = scene.particles
    contact = dict(contact_of(scene), d=p.d_p)
    collision = collision_model(contact, zeta_for_restitution(contact["e"]), COLLISION_STEPS)
    collision["U"] = field("U")
    sub = {
        "particleForces": particle_forces(scene),
        "injectionModels": {"packing": {
            "type": "manualInjection", "massTotal": 0, "parcelBasisType": "fixed",
            "nParticle": 1, "SOI": 0, "positionsFile": '"kinematicCloudPositions"',
            "U0": [scene.U, 0.0, 0.0],
            "sizeDistribution": {"type": "fixedValue",
                                 "fixedValueDistribution": {"value": p.d_p}}}},
        "dispersionModel": "none" if scene.turbulence is None else "stochasticDispersionRAS",
        # the pair/wall contact model handles the wall; this only bounces strays
        "patchInteractionModel": "standardWallInteraction",
        "standardWallInteractionCoeffs": {"type": "rebound", "e": contact["e"], "mu": 0},
        "heatTransferModel": "none", "surfaceFilmModel": "none",
        "stochasticCollisionModel": "none", "radiation": False,
        "collisionModel": "pairCollision", "pairCollisionCoeffs": collision,
    }
    interp = {f"rho.{PHASE}": "cell", field("U"): "cellPoint", f"mu.{PHASE}": "cell",
              "curlUcDt": "cell", "DUcDt": "cell"}
    if scene.turbulence is not None:
        interp.update({field("k"): "cell", field("epsilon"): "cell", field("omega"): "cell"})
    write_dict(Path(case_dir) / "constant" / "kinematicCloudProperties", {
        "solution": {"active": True, "coupled": True, "transient": True,
                     "cellValueSourceCorrection": False,
                     "interpolationSchemes": interp,
                     "integrationSchemes": {"U": "Euler"},
                     # explicit: with semiImplicit the laden section ran away (module notes)
                     "sourceTerms": {"schemes": {"U": ("explicit", 1)}}},
        "constantProperties": {"parcelTypeId": 1, "rhoMin": 1e-15, "minParcelMass": 1e-15,
                               "rho0": p.rho_s, "youngsModulus": contact["E"],
                               "poissonsRatio": CONTACT["nu"], "constantVolume": False,
                               "alphaMax": ALPHA_MAX},
        "subModels": sub, "cloudFunctions": {},
    })


def initial_jump(scene):
    """First guess of the kinematic pressure jump (m2/s2) over the section: the one that drives
    the liquid alone at U, 2 tau_w L / (R rho), tau_w from laminar theory or Colebrook."""
    return 2 * scene.wall_shear_stress * scene.geometry.length / (scene.geometry.R * scene.rheology.rho)
