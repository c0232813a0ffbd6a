"""YADE contact verification: impact cases -> one YADE process -> table rows (verification/dem/contact.py)."""

from __future__ import annotations

import math
import time

from verification.dem import contact as dc
from references import hertz
from solver_adapters.yade.runner import run_scene

CODE = "yade"
GAP_STEPS = 3            # start this many steps before touching
WALL_RADIUS_OVER_D = 1000  # the flat wall as a fixed sphere: R* = R (1 - 5e-4)


def normal_damping_ratio(e):
    """YADE's betan for restitution e. YADE clips the Hertz dashpot at zero force; its en input
    maps e to a damping close to the clipped model's exact zeta for e <= 0.9 but not above (en =
    0.99 gives e = 0.979). betan sets the dashpot directly: cn = 2 betan sqrt(m* k_tangent) with
    k_tangent = 3/2 k delta^(1/2), i.e. zeta = 2 sqrt(3/2) betan; zeta is the clipped model's."""
    return hertz.zeta_for_restitution(e, clip=True) / (2.0 * math.sqrt(1.5))


def scene_params(case):
    dt, _ = dc.auto_dt(case)
    ref = dc.reference(case, clip=True)
    return {"E": case["E"], "nu": case["nu"], "betan": normal_damping_ratio(case["e"]),
            "mu": case["mu"], "d": case["d"],
            "rho": case["rho"], "v": case["v"], "wall": case["scene"] == "wall",
            "v_t": case.get("v_t", 0.0), "wall_radius_over_d": WALL_RADIUS_OVER_D, "dt": dt, "gap_steps": GAP_STEPS,
            "t_end": (GAP_STEPS + 5) * dt + 2.0 * ref["tc_elastic"]}


def run_impacts(cases, work_dir, budget_s=600):
    """Rows for every case; a failed YADE process gives failed rows with its reason."""
    params = [scene_params(c) for c in cases]
    start = time.perf_counter()
    record, result = run_scene("contact", {"impacts": params}, work_dir, budget_s)
    if result is None:
        return dc.failed_rows(CODE, cases, record["reason"], record["wall_s"], record["status"]), record
    rows = []
    for case, p, out in zip(cases, params, result["impacts"]):
        e, tc, omax, status = dc.measure(out["t"], out["overlap"], out["v_rel"], case["d"])
        rows.append(dc.row(CODE, case, e, tc, omax, p["dt"], out["wall_s"], status))
    record["total_wall_s"] = time.perf_counter() - start
    return rows, record


def run_oblique(cases, work_dir, budget_s=600):
    """Oblique wall impacts: rows of verification.dem.contact.OBLIQUE_COLUMNS."""
    params = [scene_params(c) for c in cases]
    record, result = run_scene("contact", {"impacts": params}, work_dir, budget_s)
    if result is None:
        return [dc.oblique_row(CODE, c, math.nan, math.nan, record["wall_s"],
                               f"{record['status']}: {record['reason']}") for c in cases]
    rows = []
    for case, out in zip(cases, result["impacts"]):
        ov = out["overlap"]
        status = "ok" if ov[-1] < 0 < max(ov) else "failed: contact not closed"
        rows.append(dc.oblique_row(CODE, case, out["vt_out"], out["spin_out"], out["wall_s"],
                                   status))
    return rows
