"""OpenFOAM DPMFoam (v1912): head-on impact scenes against Hertz theory, and packing ->
kinematicCloudPositions.

Contact law: pairSpringSliderDashpot / wallSpringSliderDashpot, F = k delta^b + alpha sqrt(m* k)
delta^(1/4) d(delta)/dt with k = 4/3 E* sqrt(R*), b = 1.5 (Hertz). alpha is the zeta of
references/hertz.py, so alpha = zeta_for_restitution(e) = sqrt(5) beta(e), beta = -ln e /
sqrt(ln^2 e + pi^2): the same dashpot YADE and LAMMPS build from e, exact for e when the contact
ends at zero overlap (DPMFoam does not clip the attractive end either). OpenFOAM has no e input.

The scene is a small all-wall box (Lagrangian parcels fail on wedge patches) filled with a fluid
that exerts no force: no particle forces, `coupled false`, gravity zero. The fluid time step is
the DEM step, so the collision is not subcycled (collisionResolutionSteps 1, see
resolution_steps), and the parcels are written every few steps: positions and velocities, from which
the overlap history is rebuilt and judged like the other codes.
"""

from __future__ import annotations

import math
import re
import shutil
from pathlib import Path

import numpy as np
from foamlib import FoamFile

from verification.dem import contact as dc
from pipebench.runner import run_logged
from references import hertz

from .foamdict import header, write_dict, write_field
from .run import FOAM_ENV

CODE = "openfoam"
GAP_STEPS = 3
WRITES_PER_CONTACT = 150  # output spacing: the overlap zero crossings are interpolated
NUMBER = r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)"
VECTOR = re.compile(r"\(\s*" + NUMBER + r"\s+" + NUMBER + r"\s+" + NUMBER + r"\s*\)")
SUBCYCLES = re.compile(r"(\d+) move-collide subCycles")
PARCELS = re.compile(r"Current number of parcels\s*=\s*(\d+)")


def write_box_mesh(case_dir, lo, hi, cells):
    """One hex block from lo to hi, every face a wall patch `walls`."""
    (x0, y0, z0), (x1, y1, z1) = lo, hi
    write_dict(Path(case_dir) / "system" / "blockMeshDict", {
        "scale": 1,
        "vertices": [[x0, y0, z0], [x1, y0, z0], [x1, y1, z0], [x0, y1, z0],
                     [x0, y0, z1], [x1, y0, z1], [x1, y1, z1], [x0, y1, z1]],
        "blocks": ["hex", [0, 1, 2, 3, 4, 5, 6, 7], list(cells), "simpleGrading", [1, 1, 1]],
        "edges": [],
        "boundary": [("walls", {"type": "wall", "faces": [
            [0, 4, 7, 3], [1, 2, 6, 5], [0, 1, 5, 4], [3, 7, 6, 2], [0, 3, 2, 1], [4, 5, 6, 7]]})],
        "mergePatchPairs": [],
    })


def write_positions(path, points):
    """A kinematicCloudPositions file: Cartesian parcel positions, one vector each."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    if not np.all(np.isfinite(points)):
        raise ValueError("non-finite parcel position")
    body = "\n".join(f"({float(x)!r} {float(y)!r} {float(z)!r})" for x, y, z in points)
    Path(path).write_text(
        "FoamFile\n{\n    version 2.0;\n    format ascii;\n    class vectorField;\n"
        f"    object {Path(path).name};\n}}\n\n{len(points)}\n(\n{body}\n)\n")


def write_common(case_dir, dt, end_time, write_every):
    case_dir = Path(case_dir)
    write_dict(case_dir / "system" / "controlDict", {
        "application": "DPMFoam", "startFrom": "startTime", "startTime": 0, "stopAt": "endTime",
        "endTime": end_time, "deltaT": dt, "writeControl": "timeStep",
        "writeInterval": write_every, "purgeWrite": 0, "writeFormat": "ascii",
        "writePrecision": 15, "writeCompression": False, "timeFormat": "general",
        "timePrecision": 15, "runTimeModifiable": False,
    })
    write_dict(case_dir / "system" / "fvSchemes", {
        "ddtSchemes": {"default": "Euler"}, "gradSchemes": {"default": ("Gauss", "linear")},
        "divSchemes": {"default": "none",
                       "div(alphaPhi.air,U.air)": ("Gauss", "linear"),
                       "div(((alpha.air*nuEff.air)*dev2(T(grad(U.air)))))": ("Gauss", "linear")},
        "laplacianSchemes": {"default": ("Gauss", "linear", "corrected")},
        "interpolationSchemes": {"default": "linear"}, "snGradSchemes": {"default": "corrected"},
    })
    solver = {"solver": "smoothSolver", "smoother": "symGaussSeidel", "tolerance": 1e-8,
              "relTol": 0}
    write_dict(case_dir / "system" / "fvSolution", {
        "solvers": {"p": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-8, "relTol": 0},
                    "pFinal": {"solver": "PCG", "preconditioner": "DIC", "tolerance": 1e-8,
                               "relTol": 0},
                    "U.air": solver, "U.airFinal": solver},
        "PIMPLE": {"nOuterCorrectors": 1, "nCorrectors": 1, "momentumPredictor": False,
                   "nNonOrthogonalCorrectors": 0, "pRefCell": 0, "pRefValue": 0},
        "relaxationFactors": {},
    })
    write_dict(case_dir / "constant" / "g", {
        "FoamFile": header("uniformDimensionedVectorField", "g"),
        "dimensions": FoamFile.DimensionSet(length=1, time=-2), "value": [0.0, 0.0, 0.0]})
    write_dict(case_dir / "constant" / "transportProperties", {
        "continuousPhase": "air", "rho.air": 1.0, "transportModel": "Newtonian", "nu": 1e-5})
    write_dict(case_dir / "constant" / "turbulenceProperties.air", {"simulationType": "laminar"})
    write_field(case_dir, "U.air", "volVectorField", (1, -1), [0.0, 0.0, 0.0],
                {"walls": {"type": "noSlip"}})
    write_field(case_dir, "p", "volScalarField", (2, -2), 0.0, {"walls": {"type": "zeroGradient"}})


def injection(positions_file, d, U0):
    return {"type": "manualInjection", "massTotal": 0, "parcelBasisType": "fixed",
            "nParticle": 1, "SOI": 0, "positionsFile": f'"{positions_file}"', "U0": list(U0),
            "sizeDistribution": {"type": "fixedValue", "fixedValueDistribution": {"value": d}}}


def collision_model(case, zeta, resolution_steps):
    common = {"useEquivalentSize": False, "alpha": zeta, "b": 1.5, "mu": case["mu"],
              "cohesionEnergyDensity": 0, "collisionResolutionSteps": resolution_steps}
    return {
        "maxInteractionDistance": case["d"], "writeReferredParticleCloud": False,
        "pairModel": "pairSpringSliderDashpot", "pairSpringSliderDashpotCoeffs": common,
        "wallModel": "wallSpringSliderDashpot",
        "wallSpringSliderDashpotCoeffs": dict(common, youngsModulus=case["E"],
                                              poissonsRatio=case["nu"]),
        "U": "U.air",
    }


def write_cloud(case_dir, d, rho, E, nu, injections, collision=None):
    sub = {
        "particleForces": {}, "injectionModels": injections, "dispersionModel": "none",
        "patchInteractionModel": "standardWallInteraction",
        "standardWallInteractionCoeffs": {"type": "rebound", "e": 1, "mu": 0},
        "heatTransferModel": "none", "surfaceFilmModel": "none",
        "stochasticCollisionModel": "none", "radiation": False,
        "collisionModel": "pairCollision" if collision else "none",
    }
    if collision:
        sub["pairCollisionCoeffs"] = collision
    write_dict(Path(case_dir) / "constant" / "kinematicCloudProperties", {
        "solution": {"active": True, "coupled": False, "transient": True,
                     "cellValueSourceCorrection": False,
                     "interpolationSchemes": {"rho.air": "cell", "U.air": "cellPoint",
                                              "mu.air": "cell"},
                     "integrationSchemes": {"U": "Euler"},
                     "sourceTerms": {"schemes": {"U": ("semiImplicit", 1)}}},
        "constantProperties": {"parcelTypeId": 1, "rhoMin": 1e-15, "minParcelMass": 1e-15,
                               "rho0": rho, "youngsModulus": E, "poissonsRatio": nu,
                               "constantVolume": False, "alphaMax": 0.99},
        "subModels": sub, "cloudFunctions": {},
    })


def resolution_steps(case, dt):
    """collisionResolutionSteps = 1: DPMFoam then subcycles the collision only when its own
    collision-time estimate is shorter than the fluid step, never here (dt is 1 % of t_c), so
    the DEM step is dt. With more steps DPMFoam subcycled 3-4 times, and its wall model grows
    the tangential overlap by the full fluid step in every subcycle (USlip * mesh deltaT),
    which cut the sliding tangential impulse at e = 1 from 0.69 to 0.56 of mu x normal impulse."""
    return 1


def initial_gap(case, dt, write_every):
    """Surface gap at t = 0: GAP_STEPS written intervals before touching."""
    return GAP_STEPS * write_every * case["v"] * dt


def render_impact(case, dt, t_end, case_dir):
    """Write a DPMFoam case for one head-on impact; returns the write interval in steps."""
    case_dir = Path(case_dir)
    if case_dir.exists():
        shutil.rmtree(case_dir)
    for sub in ("system", "constant", "0"):
        (case_dir / sub).mkdir(parents=True)
    d, v = case["d"], case["v"]
    r = d / 2
    ref = dc.reference(case)
    write_every = max(1, int(ref["tc"] / WRITES_PER_CONTACT / dt))
    gap = initial_gap(case, dt, write_every)
    t_end += gap / v
    n_steps = int(math.ceil(t_end / dt / write_every)) * write_every
    if case["scene"] == "wall":
        # room along y for the tangential travel of an oblique impact (the box walls are walls)
        y_hi = max(d, case.get("v_t", 0.0) * n_steps * dt + 2 * d)
        write_box_mesh(case_dir, (-4 * d, -d, -d), (0.0, y_hi, d),
                       (4, max(2, math.ceil((y_hi + d) / d)), 2))
        injections = {"mover": injection("positionsA", d, (v, case.get("v_t", 0.0), 0))}
        write_positions(case_dir / "constant" / "positionsA", [[-(r + gap), 0.0, 0.0]])
    else:
        write_box_mesh(case_dir, (-3 * d, -d, -d), (3 * d, d, d), (6, 2, 2))
        injections = {"left": injection("positionsA", d, (v / 2, 0, 0)),
                      "right": injection("positionsB", d, (-v / 2, 0, 0))}
        write_positions(case_dir / "constant" / "positionsA", [[-(r + gap / 2), 0.0, 0.0]])
        write_positions(case_dir / "constant" / "positionsB", [[r + gap / 2, 0.0, 0.0]])
    write_common(case_dir, dt, n_steps * dt, write_every)
    write_cloud(case_dir, d, case["rho"], case["E"], case["nu"], injections,
                collision_model(case, ref["zeta"], resolution_steps(case, dt)))
    return write_every


def _read_list(path):
    """A Lagrangian field file (ascii list of scalars or vectors) as a float array."""
    text = Path(path).read_text()
    body = text[text.index("(", text.index("}") if "FoamFile" in text else 0):]
    nums = re.findall(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?", body.replace("(", " ").replace(")", " "))
    return np.array([float(x) for x in nums])


def read_parcels(time_dir):
    """(ids, positions (n, 3), U (n, 3)) of the kinematicCloud at one time directory."""
    cloud = Path(time_dir) / "lagrangian" / "kinematicCloud"
    U = _read_list(cloud / "U").reshape(-1, 3)
    n = U.shape[0]
    # v1912 writes Cartesian `positions` rows "(x y z) celli" (`coordinates` is barycentric)
    text = (cloud / "positions").read_text()
    rows = VECTOR.findall(text[text.index("}"):])
    X = np.array(rows, dtype=float).reshape(-1, 3)
    if X.shape[0] != n:
        raise RuntimeError(f"{cloud}: {X.shape[0]} positions for {n} velocities")
    ids = _read_list(cloud / "origId").astype(int) if (cloud / "origId").exists() else np.arange(n)
    return ids, X, U


def read_history(case, case_dir, gap):
    """(t, overlap, v_rel) from the initial state and every written time; the pair is ordered
    by x."""
    times, ov, vr = [0.0], [-gap], [case["v"]]
    r = case["d"] / 2
    for tdir in sorted((p for p in Path(case_dir).iterdir() if _is_time(p.name)),
                       key=lambda p: float(p.name)):
        if not (tdir / "lagrangian" / "kinematicCloud" / "U").exists():
            continue
        _, X, U = read_parcels(tdir)
        order = np.argsort(X[:, 0])
        X, U = X[order], U[order]
        times.append(float(tdir.name))
        if case["scene"] == "wall":
            ov.append(r + X[0, 0])
            vr.append(U[0, 0])
        else:
            ov.append(case["d"] - (X[1, 0] - X[0, 0]))
            vr.append(U[0, 0] - U[1, 0])
    return np.array(times), np.array(ov), np.array(vr)


def _is_time(name):
    try:
        return float(name) > 0
    except ValueError:
        return False


def run_case(case_dir, budget_s):
    log = Path(case_dir) / "log.run"
    out = run_logged(["blockMesh"], case_dir, log, budget_s, FOAM_ENV)
    if out.returncode == 0 and not out.timed_out:
        out2 = run_logged(["DPMFoam"], case_dir, log, budget_s, FOAM_ENV)
        out2.wall_s += out.wall_s
        return out2
    return out


def _render_and_run(case, case_dir, budget_s):
    """One impact case, long enough for the approach and two elastic contact times:
    (dt, write_every, outcome)."""
    dt, _ = dc.auto_dt(case)
    write_every = render_impact(case, dt, (GAP_STEPS + 5) * dt + 2.0 * dc.reference(case)["tc_elastic"],
                                case_dir)
    return dt, write_every, run_case(case_dir, budget_s)


def run_impacts(cases, work_dir, budget_s=600):
    rows, work_dir = [], Path(work_dir)
    for i, case in enumerate(cases):
        case_dir = work_dir / f"impact_{i:03d}"
        dt, write_every, outcome = _render_and_run(case, case_dir, budget_s)
        word, why = dc.run_verdict(outcome, "DPMFoam", budget_s)
        if word != "ok":
            rows.append(dc.failed_rows(CODE, [case], why, outcome.wall_s, word)[0])
            continue
        try:
            history = read_history(case, case_dir, initial_gap(case, dt, write_every))
        except (RuntimeError, ValueError, IndexError) as err:
            rows.append(dc.failed_rows(CODE, [case], f"unreadable output: {err}",
                                       outcome.wall_s)[0])
            continue
        e, tc, omax, status = dc.measure(*history, case["d"])
        # DPMFoam subcycles the collision when its own collision-time estimate asks for it:
        # the DEM step is the fluid step over the largest subcycle count in the log
        subcycles = [int(n) for n in SUBCYCLES.findall((case_dir / "log.run").read_text())]
        dem_dt = dt / max(subcycles or [1])
        rows.append(dc.row(CODE, case, e, tc, omax, dem_dt, outcome.wall_s, status))
    return rows


def run_oblique(cases, work_dir, budget_s=600):
    """Oblique wall impacts: rows of verification.dem.contact.OBLIQUE_COLUMNS. The spin comes from
    the parcel's angularMomentum L: omega = L / (m d^2 / 10)."""
    rows, work_dir = [], Path(work_dir)
    for i, case in enumerate(cases):
        case_dir = work_dir / f"oblique_{i:03d}"
        dt, write_every, outcome = _render_and_run(case, case_dir, budget_s)
        vt = spin = math.nan
        word, why = dc.run_verdict(outcome, "DPMFoam", budget_s)
        status = f"{word}: {why}" if why else word
        if status == "ok":
            try:
                _, ov, _ = read_history(case, case_dir, initial_gap(case, dt, write_every))
                last = max((p for p in case_dir.iterdir() if _is_time(p.name)),
                           key=lambda p: float(p.name))
                cloud = last / "lagrangian" / "kinematicCloud"
                U = _read_list(cloud / "U").reshape(-1, 3)
                L = _read_list(cloud / "angularMomentum").reshape(-1, 3)
                inertia = hertz.sphere_mass(case["d"], case["rho"]) * case["d"] ** 2 / 10
                vt, spin = float(U[0, 1]), -float(L[0, 2]) / inertia * case["d"] / 2
                if not ov[-1] < 0 < ov.max():
                    status = "failed: contact not closed within the recorded time"
            except (OSError, ValueError, IndexError) as err:
                status = f"failed: unreadable output: {err}"
        rows.append(dc.oblique_row(CODE, case, vt, spin, outcome.wall_s, status))
    return rows


def load_packing(packing, case_dir, budget_s=120):
    """Inject a neutral packing (solver_adapters.yade.packing) into DPMFoam for one step in an
    all-wall box around the pipe section; returns the parcel count DPMFoam reports."""
    case_dir = Path(case_dir)
    if case_dir.exists():
        shutil.rmtree(case_dir)
    for sub in ("system", "constant", "0"):
        (case_dir / sub).mkdir(parents=True)
    R, L = float(packing.attrs["R"]), float(packing.attrs["L"])
    d = float(packing["d"].values.max())
    pts = np.column_stack([packing["x"].values % L, packing["y"].values, packing["z"].values])
    write_positions(case_dir / "constant" / "kinematicCloudPositions", pts)
    h = R + d  # box around the pipe; cells about d_p
    write_box_mesh(case_dir, (0.0, -h, -h), (L, h, h),
                   (max(1, round(L / d)), max(1, round(2 * h / d)), max(1, round(2 * h / d))))
    write_common(case_dir, 1e-6, 1e-6, 1)
    write_cloud(case_dir, d, float(packing.attrs["rho_s"]), 4.0e5, 0.5,
                {"packing": injection("kinematicCloudPositions", d, (0, 0, 0))})
    outcome = run_case(case_dir, budget_s)
    if outcome.returncode != 0 or outcome.timed_out:
        raise RuntimeError(f"DPMFoam could not load the packing: see {case_dir / 'log.run'}")
    counts = PARCELS.findall((case_dir / "log.run").read_text())
    if not counts:
        raise RuntimeError("DPMFoam reported no parcel count")
    return int(counts[-1])
