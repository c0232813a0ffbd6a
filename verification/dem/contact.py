"""DEM contact verification: impact cases, their Hertz references, automatic time steps, and the
measurement of restitution, contact duration and overlap from a recorded impact history.

Every code's adapter turns an impact into the same three arrays (time, overlap, relative normal
velocity); `measure` judges them all the same way. The table has one row per code x scene x
parameter set with the columns of COLUMNS.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from pipebench.status import FAILED, OK, OVER_BUDGET
from references import hertz

COLUMNS = ["code", "scene", "E", "e_target", "v_impact", "e_measured", "tc_theory", "tc_measured",
           "overlap_max_over_dp", "dt", "wall_s", "status"]
SCENES = ("pair", "wall")
CODES = ("yade", "lammps", "openfoam")
# Stated time-step fractions (SPEC section 6): dt = min(TC_FRACTION t_c / max(1, zeta/ZETA_REF),
# RAYLEIGH_FRACTION t_R). The dashpot term is integrated to first order in dt by the codes
# (velocity at the half step): at e = 0.1 (zeta = 1.32) t_c/100 costs 1.7 % in e in LAMMPS,
# t_c/530 costs 0.3 %, so strongly damped contacts get a proportionally smaller step.
TC_FRACTION = 0.01
ZETA_REF = 0.25
RAYLEIGH_FRACTION = 0.2
# A run whose overlap exceeds this fraction of d_p is not a Hertz contact any more
OVERLAP_LIMIT = 0.2
# Judging rules of issue 6, with the reason for each tolerance
TOLERANCES = {
    "e_rel": 0.01,   # restitution within 1 % of the target
    "tc_rel": 0.03,  # contact duration within 3 % of Hertz (elastic limit; damped model otherwise)
}
# Codes whose Hertz dashpot is cut at zero force instead of turning attractive at the end of a
# contact (YADE's Law2_ScGeom_MindlinPhys_Mindlin): their reference is the clipped equation
CLIPPED_CODES = {"yade"}
PAPER_MATERIAL = {"E": 4.0e5, "nu": 0.5, "e": 0.75, "mu": 0.4, "d": 0.004, "rho": 1014.0}


def impact_case(scene, E, e, v, **over):
    """One impact: scene 'pair' (two equal spheres, relative speed v) or 'wall' (sphere on a flat
    wall of the same material at speed v); other material values from the paper (Table 2)."""
    if scene not in SCENES:
        raise ValueError(f"scene {scene!r} is not one of {SCENES}")
    case = dict(PAPER_MATERIAL, scene=scene, E=float(E), e=float(e), v=float(v))
    case.update(over)
    return case


def sweep_cases(sweep):
    """Impact cases from a config sweep {scenes, E, e, v, full_grid}: the paper point, then each
    value of one parameter at a time with the others at the paper value (or the full grid)."""
    base = {"E": PAPER_MATERIAL["E"], "e": PAPER_MATERIAL["e"], "v": 0.5}
    combos = []
    if sweep.get("full_grid"):
        combos = list(itertools.product(sweep["E"], sweep["e"], sweep["v"]))
    else:
        combos.append((base["E"], base["e"], base["v"]))
        combos += [(E, base["e"], base["v"]) for E in sweep["E"]]
        combos += [(base["E"], e, base["v"]) for e in sweep["e"]]
        combos += [(base["E"], base["e"], v) for v in sweep["v"]]
    seen, cases = set(), []
    for scene in sweep["scenes"]:
        for E, e, v in combos:
            key = (scene, float(E), float(e), float(v))
            if key not in seen:
                seen.add(key)
                cases.append(impact_case(scene, E, e, v))
    return cases


def effective(case):
    """(m*, R*, E*) of the case."""
    return hertz.pair_properties(case["d"], case["rho"], case["E"], case["nu"],
                                 wall=case["scene"] == "wall")


def reference(case, clip=False):
    """Hertz reference: t_c and delta_max of the damped model (zeta exact for e; clip: the force
    cut at zero, YADE's law), the elastic t_c, and zeta."""
    m, R, E = effective(case)
    zeta = hertz.zeta_for_restitution(case["e"], clip=clip)
    tc, dmax = hertz.damped_contact(m, R, E, case["v"], zeta, clip=clip)
    return {"tc": tc, "overlap_max": dmax, "zeta": zeta,
            "tc_elastic": hertz.contact_time_elastic(m, R, E, case["v"])}


def auto_dt(case):
    """(dt, limiting bound): a stated fraction of the Hertz contact time at the impact speed
    (smaller for strong damping) or of the Rayleigh time, whichever is smaller."""
    m, R, E = effective(case)
    tc = hertz.contact_time_elastic(m, R, E, case["v"])
    tr = hertz.rayleigh_time(case["d"], case["rho"], case["E"], case["nu"])
    damping = max(1.0, hertz.zeta_for_restitution(case["e"]) / ZETA_REF)
    dt_contact = TC_FRACTION * tc / damping
    if dt_contact <= RAYLEIGH_FRACTION * tr:
        bound = f"{TC_FRACTION} t_c(Hertz)" + (f" / {damping:.3g}" if damping > 1 else "")
        return dt_contact, bound
    return RAYLEIGH_FRACTION * tr, f"{RAYLEIGH_FRACTION} t_Rayleigh"


def _crossing(t0, t1, y0, y1):
    """Time where the straight line through (t0, y0), (t1, y1) crosses zero."""
    return t0 + (t1 - t0) * y0 / (y0 - y1)


def measure(t, overlap, v_rel, d):
    """(e, t_c, overlap_max / d, status) from an impact history: overlap (m, > 0 in contact) and
    the relative normal approach velocity (m/s) at times t (s). The contact start and end are the
    linearly interpolated zero crossings of the overlap; e = -v_after / v_before."""
    t, overlap, v_rel = (np.asarray(a, dtype=float) for a in (t, overlap, v_rel))
    if not (np.all(np.isfinite(overlap)) and np.all(np.isfinite(v_rel))):
        return math.nan, math.nan, math.nan, "failed: NaN in the impact history"
    inside = np.nonzero(overlap > 0)[0]
    if inside.size == 0:
        return math.nan, math.nan, 0.0, "failed: the bodies never touched"
    first, last = inside[0], inside[-1]
    omax = float(overlap.max()) / d
    if omax > OVERLAP_LIMIT:
        return math.nan, math.nan, omax, f"failed: overlap {omax:.3g} d_p over {OVERLAP_LIMIT} d_p"
    if last == overlap.size - 1 or first == 0:
        return math.nan, math.nan, omax, "failed: contact not closed within the recorded time"
    t_in = _crossing(t[first - 1], t[first], overlap[first - 1], overlap[first])
    t_out = _crossing(t[last], t[last + 1], overlap[last], overlap[last + 1])
    e = -float(v_rel[-1]) / float(v_rel[0])
    return e, t_out - t_in, omax, "ok"


def row(code, case, e, tc, omax, dt, wall_s, status):
    ref = reference(case, clip=code in CLIPPED_CODES)
    return {"code": code, "scene": case["scene"], "E": case["E"], "e_target": case["e"],
            "v_impact": case["v"], "e_measured": e, "tc_theory": ref["tc"], "tc_measured": tc,
            "overlap_max_over_dp": omax, "dt": dt, "wall_s": wall_s, "status": status}


def failed_rows(code, cases, reason, wall_s=math.nan, status=FAILED):
    """Rows without a measurement, their status `status: reason` (failed or over_budget)."""
    return [row(code, c, math.nan, math.nan, math.nan, auto_dt(c)[0], wall_s, f"{status}: {reason}")
            for c in cases]


def run_verdict(outcome, app, budget_s):
    """(status word, reason) of one solver run (a pipebench.runner.RunOutcome) of a contact scene:
    ok, over_budget naming the budget, or failed with the exit code."""
    if outcome.timed_out:
        return OVER_BUDGET, f"{app} ran past its wall-time budget of {budget_s:g} s"
    if outcome.returncode != 0:
        return FAILED, f"{app} rc {outcome.returncode}"
    return OK, ""


def verdicts(table):
    """Add e_error, tc_error (relative) and within_tolerance to a DataFrame of rows."""
    out = table.copy()
    out["e_error"] = (out["e_measured"] - out["e_target"]) / out["e_target"]
    out["tc_error"] = (out["tc_measured"] - out["tc_theory"]) / out["tc_theory"]
    out["within_tolerance"] = ((out["status"] == "ok")
                               & (out["e_error"].abs() <= TOLERANCES["e_rel"])
                               & (out["tc_error"].abs() <= TOLERANCES["tc_rel"]))
    return out


def oblique_cases(sweep):
    """Oblique wall impacts from the sweep's `oblique` entry {E, e, v_n, vt_over_vn} (full grid)."""
    spec = sweep.get("oblique") or {}
    return [oblique_case(E, e, vn, r) for E, e, vn, r in itertools.product(
        spec.get("E", []), spec.get("e", []), spec.get("v_n", []), spec.get("vt_over_vn", []))]


# --- oblique impacts on a wall with friction: the sliding-regime result ----------------------

OBLIQUE_COLUMNS = ["code", "E", "e_target", "mu", "v_n", "v_t", "vt_out_measured",
                   "vt_out_theory", "spin_measured", "spin_theory", "wall_s", "status"]
# rebound tangential velocity and spin omega R within this fraction of the incoming v_t
OBLIQUE_TOLERANCE = 0.01


def oblique_case(E, e, v_n, vt_over_vn=4.0):
    """A sphere hitting the wall at normal speed v_n with tangential speed vt_over_vn v_n (the
    default 4 is past the sticking limit 3.5 mu (1 + e) = 2.45 at the paper's mu and e)."""
    return impact_case("wall", E, e, v_n, v_t=vt_over_vn * v_n)


# Which normal force each code's Coulomb limit multiplies by mu while sliding (read in the
# sources): YADE the total force, never attractive (clipped law); DPMFoam |F_n| including the
# attractive tail; LAMMPS (tangential damping off, x_gamma_t = 0) likewise |F_n|.
FRICTION_ON = {"yade": ("total", True), "openfoam": ("abs", False), "lammps": ("abs", False)}


def oblique_theory(case, code):
    """(v_t', omega' R) of the sliding regime for the code's friction rule."""
    friction_on, clip = FRICTION_ON[code]
    zeta = hertz.zeta_for_restitution(case["e"], clip=clip)
    return hertz.oblique_rebound(case["e"], case["mu"], case["v"], case["v_t"], zeta, clip,
                                 friction_on)


def oblique_row(code, case, vt_out, spin, wall_s, status):
    vt_th, spin_th = oblique_theory(case, code)
    return {"code": code, "E": case["E"], "e_target": case["e"], "mu": case["mu"],
            "v_n": case["v"], "v_t": case["v_t"], "vt_out_measured": vt_out,
            "vt_out_theory": vt_th, "spin_measured": spin, "spin_theory": spin_th,
            "wall_s": wall_s, "status": status}
