"""Error against cost: per family, every solver's ladder as RMS error vs core-seconds (log-log).

Each (solver, case) ladder is one line through its ok, current levels; every run is a marker in
its status's shape (a stale run hollow), a run without an error (not ok) sits on the bottom
edge at its cost. The finest level carries its GCI band where the convergence table gives one
(Celik 2008 on the wall shear stress over the three finest levels, analysis.convergence), drawn
as error +- GCI_fine. The paper's cost (Table 3, 12 CPU cores) is a vertical line: the paper
gives no error. Particle-laden runs have no public reference profile: their error is the flux
error |U_m/U - 1|, as on the report's first page.
"""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.transforms as mtransforms  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from pipebench.config import FIGURE_FAMILIES  # noqa: E402
from pipebench.status import OK  # noqa: E402
from pipebench.tables import as_float, level_index  # noqa: E402

from .convergence import convergence_rows  # noqa: E402
from .cost import paper_rows  # noqa: E402
from .figures import STATUS_MARKERS, _save_atomic, figure_table  # noqa: E402
from .summary import PARTICLE_FAMILIES, method_label  # noqa: E402

COLUMNS = ["source", "family", "case", "solver", "scheme", "level", "resolution", "n_elements",
           "cores", "wall_s", "core_s", "error", "error_kind", "status", "stale", "gci_fine21",
           "gci_flag", "gci_levels", "reason"]
FAMILIES = sorted(set(FIGURE_FAMILIES.values()))
GCI_SCALAR = "wall_shear_stress"  # the scalar of the convergence tables (workflows/analysis.smk)


def measured_rows(config, results):
    """(error-cost rows, figure-table rows) of result paths; the figure-table rows are what the
    per-run caption lines read (reports.paper_vs.caption_rst)."""
    table, datasets = figure_table("error_cost", config, results, [])
    gci = {(g["solver"], g["scheme"], g["case"]): g for g in
           convergence_rows(datasets, [r["rms_error"] for r in table], scalar=GCI_SCALAR)}
    rows = []
    for r in table:
        particle = r["family"] in PARTICLE_FAMILIES
        error = abs(as_float(r.get("flow_rate_error"))) if particle else as_float(r["rms_error"])
        g = gci.get((r["solver"], r.get("scheme", ""), r["case"]), {})
        finest = r["status"] == OK and g.get("finest_level") == r["level"]
        wall, cores = as_float(r["wall_s"]), as_float(r["cores"])
        rows.append({
            "source": "measured", "family": r["family"], "case": r["case"], "solver": r["solver"],
            "scheme": r.get("scheme", ""), "level": r["level"], "resolution": r["resolution"],
            "n_elements": r["n_elements"], "cores": r["cores"], "wall_s": wall,
            "core_s": wall * cores, "error": error, "error_kind": "flux" if particle else "rms",
            "status": r["status"], "stale": r["stale"],
            "gci_fine21": as_float(g.get("gci_fine21")) if finest else math.nan,
            "gci_flag": g.get("gci_flag", "") if finest else "",
            "gci_levels": g.get("gci_levels", "") if finest else "",
            "reason": r["reason"]})
    return rows, table


def paper_points(config, families):
    """The paper's CPU cost (Table 3, 12 cores) of the families its two rows belong to."""
    out = []
    for p in paper_rows():
        case = config["cases"].get(p["case"])
        if p["note"] != "cpu_h" or case is None or case["family"] not in families:
            continue
        wall = 3600.0 * p["wall_h"]
        out.append({"source": "paper", "family": case["family"], "case": p["case"],
                    "solver": p["method"], "n_elements": p["elements"], "cores": p["cores"],
                    "wall_s": wall, "core_s": wall * p["cores"], "error": math.nan,
                    "status": "reported",
                    "reason": f"paper Table 3 ({p['hardware']}); the paper gives no error"})
    return out


def error_cost_rows(config, results, families):
    measured, _ = measured_rows(config, results)
    return ([r for r in measured if r["family"] in families]
            + paper_points(config, families))


def _marker_style(row, colour):
    hollow = bool(row["stale"])
    return {"marker": STATUS_MARKERS.get(row["status"], "o"), "ls": "none", "ms": 5,
            "color": colour if row["status"] == OK else "red",
            "mfc": "none" if hollow else (colour if row["status"] == OK else "red")}


def draw(ax, rows):
    measured = [r for r in rows if r["source"] == "measured"]
    keys = sorted({(r["solver"], r["scheme"], r["case"]) for r in measured})
    colours = plt.get_cmap("tab10" if len(keys) <= 10 else "tab20")
    edge = mtransforms.blended_transform_factory(ax.transData, ax.transAxes)
    undrawn = []
    for i, key in enumerate(keys):
        colour = colours(i % colours.N)
        runs = sorted((r for r in measured if (r["solver"], r["scheme"], r["case"]) == key),
                      key=level_index)
        line = [r for r in runs if r["status"] == OK and not r["stale"]
                and math.isfinite(r["error"]) and r["error"] > 0 and r["core_s"] > 0]
        ax.plot([r["core_s"] for r in line], [r["error"] for r in line], "-", color=colour,
                lw=1, label=f"{method_label(key[0], key[1])} {key[2]} ({', '.join(r['level'] for r in runs)})")
        for r in runs:
            style = _marker_style(r, colour)
            if not (math.isfinite(r["core_s"]) and r["core_s"] > 0):
                undrawn.append(f"{method_label(r['solver'], r['scheme'])} {r['case']} {r['level']}: {r['status']}, no wall time")
            elif math.isfinite(r["error"]) and r["error"] > 0:
                ax.plot(r["core_s"], r["error"], **style)
            else:  # no error (not ok): on the bottom edge at its cost, with its status
                ax.plot(r["core_s"], 0.03, transform=edge, clip_on=False, **style)
                ax.text(r["core_s"], 0.06, f"{method_label(r['solver'], r['scheme'])} {r['case']} {r['level']} {r['status']}",
                        transform=edge,
                        fontsize=5, color="red", rotation=90, ha="center", va="bottom")
            g = r["gci_fine21"]
            if math.isfinite(g) and math.isfinite(r["error"]) and r["error"] > 0:
                low = min(g, 0.9 * r["error"])  # log axis: the band's foot stays above zero
                ax.errorbar(r["core_s"], r["error"], yerr=[[low], [g]], color=colour, lw=4,
                            alpha=0.3, capsize=0)
                ax.annotate(f"GCI {100 * g:.2g} %", (r["core_s"], r["error"] + g), fontsize=5,
                            color=colour, xytext=(3, 0), textcoords="offset points")
    for p in (r for r in rows if r["source"] == "paper"):
        ax.axvline(p["core_s"], color="0.35", ls="--", lw=0.8)
        ax.annotate(f"paper {p['solver']} {p['case']}: {p['wall_s'] / 3600:g} h x {p['cores']} "
                    "cores (no error given)", (p["core_s"], 0.97), xycoords=edge,
                    xytext=(-2, 0), textcoords="offset points", rotation=90, fontsize=5,
                    ha="right", va="top", color="0.25")
    return undrawn


def legend_handles(rows):
    statuses = sorted({r["status"] for r in rows if r["source"] == "measured"})
    handles = [Line2D([], [], **_marker_style({"status": s, "stale": ""}, "k"), label=s)
               for s in statuses]
    if any(r["stale"] for r in rows if r["source"] == "measured"):
        handles.append(Line2D([], [], **_marker_style({"status": OK, "stale": "x"}, "k"),
                              label="stale (other settings than today's)"))
    return handles


def make_cost_figure(family, config, results, png):
    """Draw results/figures/cost_{family}.png; returns (error-cost rows, figure-table rows)."""
    measured, table = measured_rows(config, results)
    rows = [r for r in measured if r["family"] == family] + paper_points(config, [family])
    fig, ax = plt.subplots(figsize=(7.5, 5), layout="constrained")
    ax.set_xscale("log")
    ax.set_yscale("log")
    undrawn = draw(ax, rows)
    particle = family in PARTICLE_FAMILIES
    ax.set_xlabel("cost: wall time x cores (core-seconds)", fontsize=8)
    ax.set_ylabel("flux error |U_m/U - 1|" if particle else "RMS error of u / U (finest: +- GCI)",
                  fontsize=8)
    ax.tick_params(labelsize=7, which="both")
    lines = ax.get_legend_handles_labels()[0]
    if lines or rows:
        ax.legend(handles=lines + legend_handles(rows), fontsize=5.5, loc="upper left",
                  bbox_to_anchor=(1.01, 1.0))
    notes = [f"STALE {method_label(r['solver'], r.get('scheme', ''))} {r['case']} {r['level']}: {r['stale']}"
             for r in rows if r["source"] == "measured" and r["stale"]] + undrawn
    if not any(r["source"] == "measured" for r in rows):
        notes.append("no run of this family has a result yet")
    fig.suptitle("\n".join([f"cost_{family}: error against cost"] + notes), fontsize=8)
    _save_atomic(fig, png)
    plt.close(fig)
    return rows, [t for t in table if t["family"] == family]
