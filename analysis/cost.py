"""Table 3: the paper's cost beside the harness's measured cost and its cost model.

The cost model fits wall = a * (elements * steps)^b over a solver's ladder (cost proportional to
elements x steps when b = 1) and extrapolates to the paper's element count, holding the steps per
element scaling of the ladder. It is a model, labelled as such in the table.
"""

from __future__ import annotations

import numpy as np

from pipebench.provenance import stale_reason
from pipebench.result import read_result
from references import paper_tables

from .summary import write_csv_atomic

COLUMNS = ["source", "method", "flow", "level", "elements", "steps", "wall_h", "cores",
           "hardware", "status", "stale", "note"]
PAPER_METHOD = {"openfoam": "cfd_dem", "sph": "sph_dem", "cfd_dem": "cfd_dem", "sph_dem": "sph_dem"}
# the paper's single-phase rows are its CFD and SPH runs, filed under the coupled methods' names
SINGLE_PHASE_LABEL = {"cfd_dem": "cfd", "sph_dem": "sph"}


def paper_rows():
    t3 = paper_tables()["table3"]
    rows = []
    for flow in ("single_phase", "particle_laden"):
        for method, v in t3[flow].items():
            for kind in ("cpu_h", "cpu_gpu_h"):
                label = SINGLE_PHASE_LABEL[method] if flow == "single_phase" else method
                rows.append({"source": "paper", "method": label, "flow": flow,
                             "elements": v["elements"], "wall_h": v[kind], "cores": 12,
                             "hardware": t3["hardware"] if kind == "cpu_gpu_h" else "12 CPU cores",
                             "status": "reported", "note": kind})
    return rows


def measured_rows(results, flow, config):
    rows = []
    for path in results:
        a = read_result(path).attrs
        rows.append({"source": "measured", "method": a["solver"], "flow": flow, "level": a["level"],
                     "elements": a["n_elements"], "steps": a["n_steps"],
                     "wall_h": a["wall_s"] / 3600, "cores": a["cores"], "hardware": "this machine",
                     "status": a["status"], "stale": stale_reason(config, a),
                     "note": f"case {a['case']}, {a.get('mesh', '')}"})
    return rows


def model_row(measured, flow):
    """Extrapolate wall time to the paper's element count; None with fewer than two ok levels
    (a stale run, made with other settings than today's, does not count)."""
    ok = [r for r in measured
          if r["status"] == "ok" and not r["stale"] and r["elements"] and r["steps"]]
    if len(ok) < 2:
        return None
    method = ok[0]["method"]
    target = paper_tables()["table3"][flow][PAPER_METHOD[method]]["elements"]
    n = np.log([r["elements"] for r in ok])
    work = np.log([r["elements"] * r["steps"] for r in ok])
    wall = np.log([r["wall_h"] for r in ok])
    b_steps = np.polyfit(n, work, 1)  # log(elements*steps) against log(elements)
    b_wall = np.polyfit(work, wall, 1)
    predicted = float(np.exp(np.polyval(b_wall, np.polyval(b_steps, np.log(target)))))
    return {"source": "cost model", "method": method, "flow": flow, "elements": target,
            "wall_h": predicted, "cores": ok[0]["cores"], "hardware": "this machine",
            "status": "extrapolated",
            "note": f"fit over {len(ok)} levels: wall ~ (elements*steps)^{b_wall[0]:.2f}, "
                    f"elements*steps ~ elements^{b_steps[0]:.2f}"}


def make_table3(single_phase_results, out_csv, config):
    measured = measured_rows(single_phase_results, "single_phase", config)
    rows = paper_rows() + measured
    # one cost model per solver: OpenFOAM and SPH ladders must not share a fit
    for method in sorted({r["method"] for r in measured}):
        model = model_row([r for r in measured if r["method"] == method], "single_phase")
        if model:
            rows.append(model)
    for method in ("cfd_dem", "sph_dem"):
        rows.append({"source": "measured", "method": method, "flow": "particle_laden",
                     "status": "not_available", "note": "coupled solvers not implemented yet (issue 7)"})
    write_csv_atomic(rows, out_csv, COLUMNS)
    return rows
