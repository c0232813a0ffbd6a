"""Table 3: the paper's cost beside the harness's measured cost and its cost model.

Measured rows: every run of the paper's Table 3 cases (single phase: Re 100, section 5.1.1;
particle laden: C_s 30 vol%, section 5.3.1) for every solver with a result, and a row saying
"no result yet" for a solver the case lists that has none. Cost model, per solver: with two or
more ok, current levels a fit of wall = a * (elements * steps)^b over the ladder, holding the
ladder's steps-per-element scaling, extrapolated to the paper's element count; with one, the
cost per element-step of that run times the paper's elements and steps (the run's simulated
time at the paper's time step where Table 2 gives one). Both are models, labelled as such.
"""

from __future__ import annotations

import math

import numpy as np

from pipebench.provenance import stale_reason
from pipebench.result import read_result
from pipebench.status import LEGACY, OK
from pipebench.tables import as_float
from references import paper_tables

from .summary import PARTICLE_FAMILIES, key_scheme, write_csv_atomic

COLUMNS = ["source", "method", "scheme", "flow", "case", "level", "elements", "dem_particles", "steps",
           "wall_h", "cores", "hardware", "status", "stale", "note"]
PAPER_METHOD = {"openfoam": "cfd_dem", "sph": "sph_dem", "cfd_dem": "cfd_dem", "sph_dem": "sph_dem"}
# the paper's single-phase rows are its CFD and SPH runs, filed under the coupled methods' names
SINGLE_PHASE_LABEL = {"cfd_dem": "cfd", "sph_dem": "sph"}
# the cases of the paper's Table 3 rows (its section 5.4): Re 100 and the laminar C_s 30 vol%
TABLE3_CASES = {"single_phase": "newt_re100", "particle_laden": "cs30_cmc"}
# what n_elements counts per solver; DEM spheres are the separate dem_particles column
ELEMENTS = {"openfoam": "cells", "cfd_dem": "fluid cells", "sph": "fluid SPH particles",
            "sph_dem": "fluid SPH particles"}
# solvers whose steps are iterations to a steady state, not time steps (no simulated time)
STEADY = {"openfoam": "SIMPLE iterations"}


def flow_of(family):
    return "particle_laden" if family in PARTICLE_FAMILIES else "single_phase"


def paper_rows():
    t3 = paper_tables()["table3"]
    rows = []
    for flow in ("single_phase", "particle_laden"):
        for method, v in t3[flow].items():
            for kind in ("cpu_h", "cpu_gpu_h"):
                label = SINGLE_PHASE_LABEL[method] if flow == "single_phase" else method
                # the paper's SPH is its WCSPH: the harness's scheme `paper`
                scheme = "paper" if method == "sph_dem" else ""
                rows.append({"source": "paper", "method": label, "scheme": scheme, "flow": flow,
                             "case": TABLE3_CASES[flow],
                             "elements": v["elements"], "wall_h": v[kind], "cores": 12,
                             "hardware": t3["hardware"] if kind == "cpu_gpu_h" else "12 CPU cores",
                             "status": "reported", "note": kind})
    return rows


def measured_rows(results, config):
    rows = []
    for path in results:
        a = read_result(path).attrs
        solver = a["solver"]
        steady = solver in STEADY
        sim = a["n_steps"] * a["dt"] if _finite(a.get("dt")) and not steady else math.nan
        note = f"elements = {ELEMENTS.get(solver, 'elements')}"
        if steady:
            note += f"; steps = {STEADY[solver]}"
        if "n_particles" in a:
            note += f" ({a['n_particles']} DEM particles not counted)"
        if math.isfinite(sim):
            note += f"; dt {a['dt']:.3g} s, simulated {sim:.3g} s"
        if a.get("mesh"):
            note += f"; mesh {a['mesh']}"
        if a["status"] != OK and a.get("reason"):
            note += f"; {a['reason']}"
        rows.append({"source": "measured", "method": solver, "scheme": a.get("scheme", ""),
                     "flow": flow_of(a["family"]),
                     "case": a["case"], "level": a["level"], "elements": a["n_elements"],
                     "dem_particles": a.get("n_particles", ""), "steps": a["n_steps"],
                     "dt": a.get("dt", math.nan), "wall_h": a["wall_s"] / 3600,
                     "cores": a["cores"], "hardware": "this machine",
                     "status": LEGACY.get(a["status"], a["status"]),
                     "stale": stale_reason(config, a), "note": note})
    return rows


def pending_rows(pending, config):
    """A row per (case, solver, status, why) the workflow could not read a result for: the
    solver has no adapter yet (not_available) or solvers_to_run left it out (not_run)."""
    return [{"source": "measured", "method": solver, "scheme": scheme, "case": case,
             "status": status, "flow": flow_of(config["cases"][case]["family"]),
             "note": f"no result yet: {why}"}
            for case, key, status, why in pending
            for solver, scheme in [key_scheme(config, case, key)]]


def _finite(value):
    return math.isfinite(as_float(value))


def model_target(flow, method):
    """The element count of the paper's row the model stands beside (Table 3 "mesh/numerical
    particles": cells for CFD, SPH particles for SPH)."""
    return paper_tables()["table3"][flow][PAPER_METHOD[method]]["elements"]


def model_row(measured, flow):
    """The cost model of one solver's measured rows (a stale run, made with other settings than
    today's, does not count): a ladder fit, a single-run element-step model, or a row saying why
    there is none."""
    method, scheme = measured[0]["method"], measured[0]["scheme"]
    ok = [r for r in measured
          if r["status"] == OK and not r["stale"] and r["elements"] and r["steps"]]
    target = model_target(flow, method)
    row = {"source": "cost model", "method": method, "scheme": scheme, "flow": flow,
           "case": measured[0]["case"],
           "elements": target, "hardware": "this machine"}
    if not ok:
        why = ", ".join(f"{r['level']} {r['status']}" + (" stale" if r["stale"] else "")
                        for r in measured)
        return dict(row, status="no_model", note=f"no ok, current run to model from: {why}")
    row["cores"] = ok[0]["cores"]
    if len(ok) == 1:
        return dict(row, **_single_run_model(ok[0], flow, target))
    n = np.log([r["elements"] for r in ok])
    work = np.log([r["elements"] * r["steps"] for r in ok])
    wall = np.log([r["wall_h"] for r in ok])
    b_steps = np.polyfit(n, work, 1)  # log(elements*steps) against log(elements)
    b_wall = np.polyfit(work, wall, 1)
    predicted = float(np.exp(np.polyval(b_wall, np.polyval(b_steps, np.log(target)))))
    return dict(row, wall_h=predicted, status="extrapolated",
                steps=float(np.exp(np.polyval(b_steps, np.log(target)))) / target,
                note=f"model: fit over {len(ok)} levels: wall ~ (elements*steps)^{b_wall[0]:.2f}, "
                     f"elements*steps ~ elements^{b_steps[0]:.2f}")


def _single_run_model(run, flow, target):
    """wall = (wall per element-step of the one ok run) * elements * steps at the paper's size.
    Steps: the run's simulated time at the paper's liquid time step (Table 2, coupled runs),
    else the run's own step count; the paper gives no simulated time."""
    per = run["wall_h"] / (run["elements"] * run["steps"])
    paper_dt = paper_tables()["table2"]["liquid_time_step_s"].get(run["method"])
    if flow == "particle_laden" and paper_dt and _finite(run.get("dt")):
        steps = run["steps"] * run["dt"] / paper_dt
        how = (f"steps = its simulated {run['steps'] * run['dt']:.3g} s at the paper's dt "
               f"{paper_dt:g} s (the paper gives no simulated time)")
    else:
        steps = run["steps"]
        how = "steps as measured (the paper gives no step count)"
    return {"steps": steps, "wall_h": per * target * steps, "status": "extrapolated",
            "note": f"model: one ok level ({run['level']}), no fit possible: wall ~ elements x "
                    f"steps at {per * 3.6e9:.3g} us per element-step; {how}"}


def make_table3(results, out_csv, config, pending=()):
    """Table 3 from the result paths of its cases (both flows) and the pending (case, solver,
    status, why) of solvers without a result."""
    measured = measured_rows(results, config)
    rows = paper_rows() + measured
    # one cost model per solver, scheme and flow: no two methods' ladders share a fit
    for key in sorted({(r["flow"], r["method"], r["scheme"]) for r in measured}):
        rows.append(model_row([r for r in measured
                               if (r["flow"], r["method"], r["scheme"]) == key], key[0]))
    rows += pending_rows(pending, config)
    write_csv_atomic(rows, out_csv, COLUMNS)
    return rows
