"""Figure targets: profiles beside their references, and error against wall time.

One panel per case (binned profile of every run against the reference curve, the reference binned
the same way as markers) and a last panel with RMS error vs wall time. Cases whose solvers do not
exist yet say so in the figure and in the table; nothing is drawn for them.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib
import matplotlib.ticker

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pipebench.result import read_result  # noqa: E402
from pipebench.tables import atomic_file  # noqa: E402
from pipebench.status import FAILED, OK, OVER_BUDGET, UNSTABLE  # noqa: E402

from .methods import pair_notes  # noqa: E402
from .summary import (PARTICLE_FAMILIES, binned_measured, is_turbulent, method_label,  # noqa: E402
                      pending_row, result_row, write_csv_atomic)

STALE_TAG = " [STALE: other settings than today's]"
STATUS_MARKERS = {OK: "o", FAILED: "x", UNSTABLE: "X", OVER_BUDGET: "D"}


def figure_table(figure, config, results, pending):
    """Rows for every result path and every pending (case, solver, status, why)."""
    rows, datasets = [], []
    for path in results:
        row, ds = result_row(figure, config, path)
        rows.append(row)
        datasets.append(ds)
    rows += [pending_row(figure, config, c, s, status, why) for c, s, status, why in pending]
    return rows, datasets


def _save_atomic(fig, path):
    """fig as path (its format from the suffix) through pipebench's atomic writer."""
    with atomic_file(path) as tmp:
        fig.savefig(tmp, format=Path(path).suffix[1:], dpi=110, bbox_inches="tight")


def _profile_panel(ax, config, case, runs):
    data = [ds for _, ds in runs if ds.attrs["solver"] == "pept"]
    runs = [(row, ds) for row, ds in runs if ds.attrs["solver"] != "pept"]
    if not runs:
        ax.set_title(f"{case}: PEPT data only (no solver run to reference)", fontsize=8)
        return
    first = runs[0][1]  # the reference stored with the run when it was written
    a, U, r = first.attrs, first.attrs["U_target"], first["r_signed"].values
    turbulent = is_turbulent(a)
    if "u_reference" in first:
        ref_name = a["reference"]
        ax.plot(first["xi"].values, first[f"curve_{ref_name}"].values / U, "k-", lw=1, label=ref_name)
        ax.plot(r, first["u_reference"].values / U, "k+", ms=5, label=f"{ref_name}, binned")
        for name in first.data_vars:
            if name.startswith("curve_") and name != f"curve_{ref_name}":
                ax.plot(first["xi"].values, first[name].values / U, "k:", lw=1, label=name[6:])
    measured = binned_measured(a) if turbulent else None
    if measured is not None:
        ax.plot(r, measured[1] / U, "bs", ms=3, mfc="none", label=measured[0])
    levels = sorted({ds.attrs["level"] for _, ds in runs})
    for row, ds in runs:
        if ds.attrs["status"] != "ok":
            continue
        shade = 0.3 + 0.7 * (levels.index(ds.attrs["level"]) + 1) / len(levels)
        label = (f"{method_label(row['solver'], row['scheme'])} {ds.attrs['level']} (N={row['resolution']}): "
                 f"rms {100 * row['rms_error']:.2f} %")
        if turbulent:
            label += f", f/f_Colebrook-1 {100 * row['friction_error']:+.1f} %"
        label += STALE_TAG if row.get("stale") else ""
        ax.plot(r, ds["u_liquid"].values / U, "-o", ms=2, lw=1, alpha=shade, label=label)
    for ds in data:
        if "u_liquid" in ds:
            ax.plot(r, ds["u_liquid"].values / U, "ks", ms=3, mfc="none",
                    label=f"PEPT (user data, {ds.attrs.get('n_tracers_liquid', '?')} tracers)")
    failed = [row for row, ds in runs if ds.attrs["status"] != "ok"]
    for k, row in enumerate(failed):  # one line each, stacked upwards
        ax.text(0.02, 0.02 + 0.05 * k, f"{method_label(row['solver'], row['scheme'])} {row['level']}: {row['status']}",
                transform=ax.transAxes, fontsize=6, color="red")
    model = f", {a['turbulence']}" if turbulent else ""
    ax.set_title(f"{case}: Re = {a['Re']:.4g}{model}", fontsize=8)
    ax.set_xlabel("r/R (signed)", fontsize=7)
    ax.set_ylabel("u/U", fontsize=7)
    ax.tick_params(labelsize=6)
    ax.legend(fontsize=4.5, loc="lower center", framealpha=0.6)  # profiles leave it empty


def _pept_markers(ax_u, ax_c, ds):
    """User PEPT profiles (analysis.pept) as black markers: same sections, same binning."""
    r, U = ds["r_signed"].values, ds.attrs.get("U_target", math.nan)
    if not (isinstance(U, float) and math.isfinite(U) and U > 0):
        U = 1.0  # the data came without a target velocity: drawn in m/s
    for name, marker in (("u_liquid", "k^"), ("u_particle", "kv")):
        if name in ds and np.isfinite(ds[name].values).any():
            ax_u.plot(r, ds[name].values / U, marker, ms=3, mfc="none",
                      label=f"PEPT {name[2:]} (user data)")
    if "c_over_cs" in ds:
        ax_c.plot(r, ds["c_over_cs"].values, "kD", ms=3, mfc="none", label="PEPT (user data)")


def _particle_panels(ax_u, ax_c, case, runs):
    """Liquid and particle velocity over U, and c/C_s, against signed r/R: the lower half
    (gravity side, r < 0) and the upper half are separate sections, never averaged together."""
    for row, ds in runs:
        a = ds.attrs
        r = ds["r_signed"].values
        tag = f"{method_label(a['solver'], a.get('scheme', ''))} {a['level']}" + (STALE_TAG if row.get("stale") else "")
        if a["status"] != "ok":
            why = str(a["reason"])[:90]
            for ax in (ax_u, ax_c):
                ax.text(0.02, 0.02, f"{tag}: {a['status']}: {why}", transform=ax.transAxes,
                        fontsize=5, color="red", wrap=True)
        if a["solver"] == "pept":
            _pept_markers(ax_u, ax_c, ds)
            continue
        if "u_particle" not in ds:
            continue
        style = "-" if a["status"] == "ok" else ":"
        U = a["U_target"]
        ax_u.plot(r, ds["u_liquid"].values / U, style + "o", ms=2, lw=1,
                  label=f"{tag} liquid (U_m/U - 1 = {100 * (a['U_measured'] / U - 1):+.1f} %)")
        ax_u.plot(r, ds["u_particle"].values / U, style + "s", ms=2, lw=1, mfc="none",
                  label=f"{tag} particles, {a.get('n_particles', '?')} parcels")
        ax_c.plot(r, ds["c_over_cs"].values, style + "o", ms=2, lw=1,
                  label=f"{tag}: lower {a.get('c_over_cs_lower_mean', math.nan):.2f}, "
                        f"upper {a.get('c_over_cs_upper_mean', math.nan):.2f}, "
                        f"{a['wall_s']:.0f} s")
    notes = pair_notes([ds for _, ds in runs])  # the numbers of results/tables/particle_methods*.csv
    if notes:  # headroom above the profiles for the box
        ax_u.set_ylim(top=ax_u.get_ylim()[1] * (1.08 + 0.06 * len(notes)))
        ax_u.text(0.02, 0.98, "\n".join(notes), transform=ax_u.transAxes, fontsize=4.5, va="top",
                  bbox={"boxstyle": "round", "fc": "white", "ec": "0.6", "alpha": 0.8})
    for ax, ylabel, what in ((ax_u, "u/U", "velocity"), (ax_c, "c/C_s", "concentration")):
        ax.axvline(0.0, color="0.7", lw=0.5)
        ax.set_title(f"{case}: {what} (r < 0: lower half, gravity side)", fontsize=8)
        ax.set_xlabel("r/R (signed)", fontsize=7)
        ax.set_ylabel(ylabel, fontsize=7)
        ax.tick_params(labelsize=6)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=4.5, loc="lower center", framealpha=0.6)


def _flux_panel(ax, rows):
    """Particle-laden runs have no analytical profile: their flux error against run time, every
    run drawn with its status marker (a run that is not ok is shown, not hidden)."""
    for row in rows:
        err = row.get("flow_rate_error", math.nan)
        if isinstance(err, float) and math.isfinite(err) and row.get("wall_s", "") != "":
            ax.semilogx(row["wall_s"], 100 * abs(err), STATUS_MARKERS.get(row["status"], "o"),
                        label=f"{row['solver']} {row['case']} {row['level']}: {row['status']}")
    ax.axhline(2.0, color="0.6", lw=0.5, ls="--")
    ax.set_xlabel("wall time (s)", fontsize=7)
    ax.set_ylabel("|U_m/U - 1| (%)", fontsize=7)
    ax.set_title("flux error against run time (2 % line)", fontsize=8)
    ax.tick_params(labelsize=6, which="both")
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=5)


def _cost_panel(ax, rows):
    # one line per (solver, scheme, case): schemes never share a ladder
    ok = [r for r in rows if r["status"] == "ok"]
    for solver, scheme in sorted({(r["solver"], r.get("scheme", "")) for r in ok}):
        for case in sorted({r["case"] for r in rows}):
            pts = [(r["wall_s"], r["rms_error"]) for r in ok if r["case"] == case and
                   (r["solver"], r.get("scheme", "")) == (solver, scheme)]
            if pts:
                pts.sort()
                ax.loglog(*zip(*pts), "-o", ms=3, label=f"{method_label(solver, scheme)} {case}")
    ax.set_xlabel("wall time (s)", fontsize=7)
    ax.set_ylabel("RMS error / U", fontsize=7)
    ax.set_title("error against run time", fontsize=8)
    ax.tick_params(labelsize=6, which="both")
    ax.xaxis.set_minor_formatter(matplotlib.ticker.NullFormatter())
    if ax.get_legend_handles_labels()[0]:
        ax.legend(fontsize=5)


def pept_runs(figure, paths):
    """(row, Dataset) of user PEPT results (analysis.pept): drawn as data, not as a solver."""
    out = []
    for path in paths:
        ds = read_result(path)
        a = ds.attrs
        out.append(({"figure": figure, "family": a.get("family", ""), "case": a["case"],
                     "solver": "pept", "level": "data", "status": a["status"],
                     "n_elements": a.get("n_elements", ""), "wall_s": math.nan,
                     "rms_error": math.nan, "reason": f"user data {path}"}, ds))
    return out


def make_figure(figure, config, cases, results, pending, png, svg, csv_path, pept=()):
    """Draw figure (png + svg) and write its table; returns the rows. pept: result files of
    user PEPT data (analysis.pept), overlaid on the panels of their case."""
    rows, datasets = figure_table(figure, config, results, pending)
    for row, ds in pept_runs(figure, pept):
        rows.append(row)
        datasets.append(ds)
    runs_by_case = {c: [(r, d) for r, d in zip(rows, datasets) if r["case"] == c] for c in cases}
    drawn = [c for c in cases if runs_by_case[c]]
    particles = bool(cases) and config["cases"][cases[0]]["family"] in PARTICLE_FAMILIES
    n = (2 if particles else 1) * len(drawn) + 1
    ncol = 2 if particles else min(n, 3)
    fig, axes = plt.subplots(math.ceil(n / ncol), ncol, figsize=(4.2 * ncol, 3.6 * math.ceil(n / ncol)),
                             squeeze=False, layout="constrained")
    flat = list(axes.ravel())
    for k, case in enumerate(drawn):
        if particles:
            _particle_panels(flat[2 * k], flat[2 * k + 1], case, runs_by_case[case])
        else:
            _profile_panel(flat[k], config, case, runs_by_case[case])
    (_flux_panel if particles else _cost_panel)(flat[n - 1], rows)
    for ax in flat[n:]:
        ax.axis("off")
    notes = sorted({f"{s}: {why}" for _, s, _, why in pending})
    notes += [f"STALE {method_label(r['solver'], r.get('scheme', ''))} {r['case']} {r['level']}: {r['stale']}"
              for r in rows if r.get("stale")]
    title = f"{figure}: " + ", ".join(cases)
    if notes:
        title += "\n" + "\n".join(notes)
    fig.suptitle(title, fontsize=8)
    _save_atomic(fig, png)
    _save_atomic(fig, svg)
    plt.close(fig)
    write_csv_atomic(rows, csv_path)
    return rows
