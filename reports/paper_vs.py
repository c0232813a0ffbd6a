"""The report's first page, "Paper vs PipeBench", and the per-run lines of the figure captions.

Both are reStructuredText that the Snakemake report renders (workflows/report/workflow.rst and
the figure captions include them); the comparison also goes to a CSV. Rows come from the figure
tables (analysis.summary columns), the paper's verdicts from references/paper_tables.yaml.
"""

from __future__ import annotations

import csv
import math

from pipebench.tables import as_float as _float
from pipebench.tables import level_index as _level_index
from references import paper_tables

COLUMNS = ["figure", "method", "solver", "scheme", "paper_result", "cases", "status", "rms_error",
           "flow_rate_error", "wall_s", "cores", "resolution", "verdict", "note"]
PARTICLE = ("particle_laden_laminar", "particle_laden_turbulent")
# verdict -> rst role (a span class the first page colours)
VERDICT_ROLES = {"agrees": "v-good", "deviates": "v-warn", "disagrees": "v-bad",
                 "not ok": "v-bad", "stale": "v-stale", "not judged": "v-info",
                 "not available": "v-none", "not run": "v-none"}
STYLE = """.. raw:: html

   <style>
   .v-good {background:#c8e6c9;} .v-warn {background:#ffe0b2;} .v-bad {background:#ffcdd2;}
   .v-stale {background:#e1bee7;} .v-info {background:#bbdefb;} .v-none {background:#eeeeee;}
   .v-good, .v-warn, .v-bad, .v-stale, .v-info, .v-none {padding:0 0.3em; border-radius:3px;}
   /* the landing page's text column is narrow and vertically centred: let the table start at
      the top and use the width */
   .prose {max-width:none !important;} .h-screen.items-center {align-items:flex-start !important;}
   </style>

""" + "".join(f".. role:: {role}\n" for role in sorted(set(VERDICT_ROLES.values()))) + "\n"


def finest_runs(rows):
    """The finest level run of each case (the ladder's last rung that ran)."""
    best = {}
    for row in rows:
        if _level_index(row) >= _level_index(best.get(row["case"], {"level": ""})):
            best[row["case"]] = row
    return list(best.values())


def verdict(runs, particle, limits):
    """(verdict, note) of a method on a figure from the finest run of each of its cases."""
    if not runs:
        return "not run", "no run of this method in the figure table"
    statuses = {r["status"] for r in runs}
    if statuses <= {"not_available", "not_run"}:
        return statuses.pop().replace("_", " "), runs[0].get("reason", "")
    if any(r.get("stale") for r in runs):
        return "stale", "; ".join(f"{r['case']} {r['level']}: {r['stale']}" for r in runs
                                  if r.get("stale"))
    bad = [r for r in runs if r["status"] != "ok"]
    if bad:
        return "not ok", "; ".join(f"{r['case']} {r['level']}: {r['status']}" for r in bad)
    if particle:
        return "not judged", "PEPT data of the paper are not public: flux error shown"
    worst = max(_float(r["rms_error"]) for r in runs)
    if worst <= limits["agrees"]:
        return "agrees", f"worst case RMS error {100 * worst:.2f} % <= {100 * limits['agrees']:g} %"
    if worst <= limits["deviates"]:
        return "deviates", f"worst case RMS error {100 * worst:.2f} % <= {100 * limits['deviates']:g} %"
    return "disagrees", f"worst case RMS error {100 * worst:.2f} %"


def comparison_rows(tables):
    """One row per (figure, method of the paper, scheme) from {figure: figure table CSV path}:
    each SPH scheme that ran is judged on its own runs."""
    paper = paper_tables()["paper_results"]
    rows = []
    for figure, path in sorted(tables.items()):
        table = list(csv.DictReader(open(path)))
        for solver, entry in paper[figure].items():
            mine = [r for r in table if r["solver"] == solver]
            for scheme in sorted({r.get("scheme", "") for r in mine}) or [""]:
                rows.append(_comparison_row(figure, solver, scheme, entry, paper,
                                            [r for r in mine if r.get("scheme", "") == scheme]))
    return rows


def _comparison_row(figure, solver, scheme, entry, paper, mine):
    """The comparison of one (solver, scheme) on a figure from its rows of the figure table."""
    runs = finest_runs(mine)
    particle = bool(runs) and runs[0]["family"] in PARTICLE
    word, note = verdict(runs, particle, paper["verdict_rms_error"])
    ran = [r for r in mine if r["wall_s"] not in ("", None)]
    counts = {}
    for r in runs:
        counts[r["status"]] = counts.get(r["status"], 0) + 1
    rms = [_float(r["rms_error"]) for r in runs]
    flux = [abs(_float(r.get("flow_rate_error"))) for r in runs]
    return {
        "figure": figure, "method": entry["method"], "solver": solver, "scheme": scheme,
        "paper_result": entry["result"], "cases": len(runs),
        "status": ", ".join(f"{n} {s}" for s, n in sorted(counts.items())),
        "rms_error": max((e for e in rms if math.isfinite(e)), default=math.nan),
        "flow_rate_error": max((e for e in flux if math.isfinite(e)), default=math.nan),
        "wall_s": sum(_float(r["wall_s"]) for r in ran) if ran else math.nan,
        "cores": max((int(_float(r["cores"])) for r in ran), default=""),
        "resolution": "/".join(sorted({f"{r['level']} ({r['resolution']})" for r in runs
                                       if r["level"]})),
        "verdict": word, "note": note,
    }


def _pct(value):
    return "" if not math.isfinite(value) else f"{100 * value:.2f} %"


def _cell(text):
    return str(text).replace("\n", " ").replace("|", "/") or "\u2014"  # a bare "-" is a bullet


def list_table(header, body, title=""):
    """An rst list-table (cells as plain text; roles allowed)."""
    lines = [f".. list-table:: {title}".rstrip(), "   :header-rows: 1", ""]
    for row in [header] + body:
        lines.append("   * - " + _cell(row[0]))
        lines += [f"     - {_cell(c)}" for c in row[1:]]
    return "\n".join(lines) + "\n"


def comparison_rst(rows):
    header = ["figure", "method", "paper", "PipeBench error (finest level, worst case)",
              "status", "wall time (all levels)", "cores", "resolution", "verdict"]
    body = []
    for r in rows:
        error = (f"RMS {_pct(r['rms_error'])}" if math.isfinite(r["rms_error"]) else
                 f"flux {_pct(r['flow_rate_error'])}" if math.isfinite(r["flow_rate_error"]) else "")
        wall = f"{r['wall_s']:.0f} s" if math.isfinite(r["wall_s"]) else ""
        role = VERDICT_ROLES[r["verdict"]]
        method = f"{r['method']} ({r['scheme']})" if r.get("scheme") else r["method"]
        body.append([r["figure"], method, r["paper_result"], error, r["status"], wall,
                     r["cores"], r["resolution"], f":{role}:`{r['verdict']}` {r['note']}"])
    return STYLE + list_table(header, body)


def case_parameters(case):
    """Fluid, U and particles of a case entry in one line."""
    fluid = ", ".join(f"{k} {v}" for k, v in case["fluid"].items())
    text = f"{fluid}; U {case['U']} m/s"
    if "particles" in case:
        text += "; " + ", ".join(f"{k} {v}" for k, v in case["particles"].items())
    return text


def caption_rst(rows, config):
    """Per-run lines of a figure caption: case parameters, solver, level, error, wall time,
    status (and stale, where the run's settings are not today's)."""
    header = ["case", "parameters", "solver", "level (resolution)", "error", "wall time",
              "cores", "status"]
    body = []
    for r in rows:
        if r.get("level") in ("", "data"):
            continue  # pending solvers and PEPT data: named in the figure, not runs
        case = config["cases"].get(r["case"])
        rms, flux = _float(r.get("rms_error")), _float(r.get("flow_rate_error"))
        error = (f"RMS {_pct(rms)}" if math.isfinite(rms) else
                 f"flux {_pct(abs(flux))}" if math.isfinite(flux) else "")
        status = r["status"] + (f" (STALE: {r['stale']})" if r.get("stale") else "")
        wall = _float(r.get("wall_s"))
        solver = f"{r['solver']} ({r['scheme']})" if r.get("scheme") else r["solver"]
        body.append([r["case"], case_parameters(case) if case else "", solver,
                     f"{r['level']} ({r['resolution']})", error,
                     f"{wall:.1f} s" if math.isfinite(wall) else "", r.get("cores", ""), status])
    if not body:
        return "No run of this figure has a result yet.\n"
    return list_table(header, body, "Runs")
