"""The stability map (SPEC section 6): one row per stability point from its result.nc, and a grid
of parameter value x solver coloured by verdict with the limiting bound in each cell.

A point is config data (`stability:` per preset, pipebench.config.stability_config); its run is
an ordinary result. The growth indicator is the number each solver's own checks judge: SPH the
largest density variation (and the kinetic energy over the start's), CFD-DEM the largest particle
overlap over d_p (and the fluid Courant number), OpenFOAM's steady SIMPLE the extrapolated
remaining change of its iterations (`iteration_error`; infinite when the change stalls).
"""

from __future__ import annotations

import math

from pipebench.config import stability_config, stability_points
from pipebench.provenance import stale_reason
from pipebench.result import read_result
from pipebench.status import FAILED, NOT_AVAILABLE, NOT_RUN, OK, OVER_BUDGET, UNSTABLE
from pipebench.tables import atomic_file, write_csv_atomic

COLUMNS = ["solver", "scheme", "parameter", "value", "case", "point", "level", "resolution",
           "status", "expected", "reason", "limiting_bound", "dt", "dt_limit", "dt_factor",
           "wall_s", "n_steps", "indicator", "indicator_value", "density_variation_max",
           "ke_ratio_max", "overlap_max_over_dp", "courant_max", "iteration_error", "stale"]
# the solver's growth indicator: (column, attribute) in order of preference
INDICATORS = {"sph": [("density_variation_max", "density_variation_run_max")],
              "sph_dem": [("density_variation_max", "density_variation_run_max"), ("overlap_max_over_dp", None)],
              "cfd_dem": [("overlap_max_over_dp", None), ("courant_max", "courant_max")],
              "openfoam": [("iteration_error", "iteration_error")]}
SCHEMES = {"openfoam": "SIMPLE (steady)", "cfd_dem": "DPMFoam"}
COLOURS = {OK: "#4daf4a", OVER_BUDGET: "#ffd92f", UNSTABLE: "#e41a1c", FAILED: "#984ea3",
           NOT_RUN: "#d9d9d9", NOT_AVAILABLE: "#d9d9d9"}


def _num(attrs, name):
    try:
        value = float(attrs.get(name, math.nan))
    except (TypeError, ValueError):
        return math.nan
    return value


def bound_of(solver, attrs):
    """(limiting bound in words, the bound's step in s): the step the run would take at
    dt_factor 1. OpenFOAM's SIMPLE has no time step."""
    factor = _num(attrs, "dt_factor")
    factor = factor if math.isfinite(factor) and factor > 0 else 1.0
    if solver in ("sph", "sph_dem"):
        name = str(attrs.get("dt_limit", ""))
        return name, _num(attrs, f"dt_{name}") if name else math.nan
    if solver == "cfd_dem":
        co = _num(attrs, "courant_max")
        words = "fluid dt" + (f" (Co {co / factor:.2g} at 1x)" if math.isfinite(co) and co > 0 else "")
        return words, _num(attrs, "dt") / factor
    return "steady (no step)", math.nan


def point_row(config, preset, name, path, pending=""):
    """The table row of stability point `name`; pending (not_run | not_available) when its
    solver does not run here, then without a result."""
    point = stability_points(config, preset)[name]
    solver = point["solver"]
    row = {"solver": solver, "parameter": point["parameter"], "value": point["value"],
           "case": point["case"], "point": name, "level": point.get("level", "L0"),
           "expected": point.get("expect", ""), "scheme": SCHEMES.get(solver, "")}
    if pending:
        return dict(row, status=pending[0], reason=pending[1])
    attrs = read_result(path).attrs
    cfg = stability_config(config, name, preset)[0]
    bound, bound_dt = bound_of(solver, attrs)
    # cfd_dem records pair and wall overlap apart, sph_dem the larger of the two
    overlaps = [_num(attrs, k) for k in ("max_overlap_pair_over_dp", "max_overlap_wall_over_dp", "overlap_max_over_dp")]
    ov = max((v for v in overlaps if math.isfinite(v)), default=math.nan)
    row.update({
        "scheme": attrs.get("scheme") or row["scheme"], "resolution": attrs.get("resolution", ""),
        "status": attrs["status"], "reason": attrs.get("reason", ""), "limiting_bound": bound,
        "dt": _num(attrs, "dt") if solver != "openfoam" else math.nan, "dt_limit": bound_dt,
        "dt_factor": _num(attrs, "dt_factor"), "wall_s": _num(attrs, "wall_s"),
        "n_steps": attrs.get("n_steps", ""),
        "density_variation_max": _num(attrs, "density_variation_run_max"),
        "ke_ratio_max": _num(attrs, "ke_ratio_max"), "overlap_max_over_dp": ov,
        "courant_max": _num(attrs, "courant_max"), "iteration_error": _num(attrs, "iteration_error"),
        "stale": stale_reason(cfg, attrs),
    })
    for column, _ in INDICATORS.get(solver, []):
        if math.isfinite(row[column]):
            row["indicator"], row["indicator_value"] = column, row[column]
            break
    if row["status"] != OK and not row["reason"]:
        row["reason"] = f"{row['status']} without a reason recorded"
    return row


def stability_rows(config, preset, paths, pending=None):
    """Rows in the config's point order: paths {point: result.nc}, pending {point: (status,
    why)} for points whose solver does not run here."""
    pending = pending or {}
    return [point_row(config, preset, name, paths.get(name), pending.get(name, ""))
            for name in stability_points(config, preset) if name in paths or name in pending]


def _label(row):
    value = row["value"]
    text = f"{value:g}" if isinstance(value, (int, float)) else str(value)
    return f"{row['parameter']} = {text}"


def grid_columns(rows):
    """The map's column labels: parameters in the order they first appear, each one's values
    ascending (the config lists a sweep in any order)."""
    first = {}
    for k, r in enumerate(rows):
        first.setdefault(r["parameter"], k)
    ordered = sorted(rows, key=lambda r: (first[r["parameter"]], _sort_value(r["value"])))
    return list(dict.fromkeys(_label(r) for r in ordered))


def _sort_value(value):
    """Numbers by value, before any word value (a parameter's values are all one or the other)."""
    return (0, float(value), "") if isinstance(value, (int, float)) else (1, 0.0, str(value))


def _cell_text(row):
    bound = row.get("limiting_bound") or row["status"]
    lines = [row["status"], bound]
    if math.isfinite(_num(row, "indicator_value")):
        lines.append(f"{row['indicator'].split('_max')[0]} {row['indicator_value']:.2g}")
    return "\n".join(lines)


def stability_figure(rows, png, svg=None):
    """Grid: columns the (parameter = value) of the points, rows solver and base case; each cell
    coloured by the run's status, with the limiting bound and the growth indicator in it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Patch

    columns = grid_columns(rows)
    lines = list(dict.fromkeys(f"{r['solver']}\n{r['case']}" for r in rows))
    fig, ax = plt.subplots(figsize=(max(6.0, 1.5 * len(columns) + 2), max(2.5, 1.0 * len(lines) + 1.5)))
    for r in rows:
        x, y = columns.index(_label(r)), lines.index(f"{r['solver']}\n{r['case']}")
        ax.add_patch(plt.Rectangle((x - 0.48, y - 0.45), 0.96, 0.9,
                                   color=COLOURS.get(r["status"], "#bbbbbb")))
        ax.text(x, y, _cell_text(r), ha="center", va="center", fontsize=7)
    ax.set_xlim(-0.5, len(columns) - 0.5)
    ax.set_ylim(len(lines) - 0.5, -0.5)
    ax.set_xticks(range(len(columns)), columns, rotation=30, ha="right", fontsize=8)
    ax.set_yticks(range(len(lines)), lines, fontsize=8)
    ax.set_title("Stability map: verdict, limiting time-step bound and growth indicator per point")
    used = list(dict.fromkeys(r["status"] for r in rows))
    ax.legend(handles=[Patch(color=COLOURS.get(s, "#bbbbbb"), label=s) for s in used],
              loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    fig.tight_layout()
    for path in [png] + ([svg] if svg else []):
        with atomic_file(path) as tmp:
            fig.savefig(tmp, dpi=120, format=str(path).rsplit(".", 1)[-1])
    plt.close(fig)


def write_stability_table(rows, path):
    write_csv_atomic(rows, path, columns=COLUMNS)


def stability_caption(rows):
    """Per-point lines of the caption: solver, base case and parameter, level, status with its
    reason, limiting bound, dt over its bound, indicator, wall time."""
    from reports.paper_vs import list_table

    header = ["point", "solver", "case, parameter", "level (resolution)", "status", "reason",
              "limiting bound", "dt / bound", "indicator", "wall time"]
    body = []
    for r in rows:
        dt, bound, wall = _num(r, "dt"), _num(r, "dt_limit"), _num(r, "wall_s")
        value = _num(r, "indicator_value")
        body.append([r["point"], r["solver"], f"{r['case']}, {_label(r)}",
                     f"{r['level']} ({r.get('resolution', '')})", r["status"], r.get("reason", ""),
                     r.get("limiting_bound", ""), f"{dt / bound:.3g}" if math.isfinite(dt / bound) else "",
                     f"{r['indicator']} {value:.3g}" if math.isfinite(value) else "",
                     f"{wall:.1f} s" if math.isfinite(wall) else ""])
    if not body:
        return "No stability point has a result yet.\n"
    return list_table(header, body, "Stability points")


def unexpected(rows):
    """Points whose verdict is not the one they were meant to reach (`expect`)."""
    return [r for r in rows if r.get("expected") and r["status"] != r["expected"]]


