"""Where can I trust SPH? The accuracy map of the SPH pipe runs (issue 15).

Every SPH run of Figs 6-10 (every scheme) is a point: RMS error of the binned profile over U
(laminar: against the analytical profile; turbulent: against the DNS/Superpipe profile where
../shared/reference-data has one at its Re, else against the run's own stored reference) at its
particle Reynolds number U dp/nu and its D/dp. Per (scheme, case) the summary judges the finest
ok level against the case's bar and, where it misses, says at which D/dp the ladder's observed
order would reach the bar and what that run would cost: no silent misses.

The cost at a predicted D/dp scales the finest ok run's core-seconds by (N*/N)^k: the particles of
the 4-spacing section grow as (D/dp)^2 and the steps as D/dp under the acoustic bound or
(D/dp)^2 under the viscous one (k = 3 or 4, from the run's dt_limit). It is a model, labelled so.
"""

from __future__ import annotations

import math
import statistics

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.ticker import NullFormatter, ScalarFormatter  # noqa: E402

from pipebench.status import OK  # noqa: E402
from pipebench.tables import as_float  # noqa: E402

from .figures import STATUS_MARKERS, _save_atomic, figure_table  # noqa: E402
from .summary import is_turbulent, method_label  # noqa: E402

# The bars of issue 15's done-when: RMS / U at the finest level; 5 % for the cases whose
# particle-scale shear is largest, 3 % for every other laminar case, 10 % turbulent against DNS.
LAMINAR_BAR = 0.03
WIDER_BAR_CASES = {"newt_re1000": 0.05, "pl_n06": 0.05, "pl_n08": 0.05, "hb_n06": 0.05}
TURBULENT_BAR = 0.10
# the predicted D/dp is reported up to this factor beyond the finest run; further is "out of reach"
MAX_EXTRAPOLATION = 4.0

RUN_COLUMNS = ["scheme", "case", "family", "turbulent", "level", "d_dp", "u_dp_nu", "status", "stale",
               "error", "error_reference", "bar", "cross_velocity_rms", "density_variation_max",
               "wall_s", "cores", "core_s", "dt_limit", "reason"]
SUMMARY_COLUMNS = ["scheme", "case", "family", "turbulent", "u_dp_nu_finest", "bar", "levels", "ok_levels",
                   "finest_ok_d_dp", "finest_ok_error", "verdict", "order", "order_source",
                   "predicted_d_dp", "predicted_core_s", "cost_exponent", "note"]


def bar_for(case, turbulent):
    if turbulent:
        return TURBULENT_BAR
    return WIDER_BAR_CASES.get(case, LAMINAR_BAR)


def run_rows(config, results):
    """One row per SPH result path (any scheme)."""
    table, datasets = figure_table("sph_accuracy", config, list(results), [])
    rows = []
    for r, ds in zip(table, datasets):
        a = ds.attrs
        turbulent = is_turbulent(a)
        measured = as_float(r.get("rms_error_measured"))
        if turbulent and math.isfinite(measured):
            error, reference = measured, r.get("measured_reference", "measured")
        else:
            error, reference = as_float(r["rms_error"]), a.get("reference", "")
        wall, cores = as_float(r["wall_s"]), as_float(r["cores"])
        rows.append({
            "scheme": a.get("scheme", ""), "case": r["case"], "family": r["family"],
            "turbulent": int(turbulent), "level": r["level"], "d_dp": int(as_float(r["resolution"])),
            "u_dp_nu": as_float(a.get("particle_reynolds")), "status": r["status"], "stale": r["stale"],
            "error": error, "error_reference": reference, "bar": bar_for(r["case"], turbulent),
            "cross_velocity_rms": as_float(r.get("cross_velocity_rms")),
            "density_variation_max": as_float(r.get("density_variation_max")),
            "wall_s": wall, "cores": cores, "core_s": wall * cores, "dt_limit": a.get("dt_limit", ""),
            "reason": r["reason"]})
    return rows


def _usable(row):
    return row["status"] == OK and not row["stale"] and math.isfinite(row["error"]) and row["error"] > 0


def observed_order(ladder):
    """Order p of error ~ (D/dp)^-p from the two finest usable levels, or None."""
    ok = sorted((r for r in ladder if _usable(r)), key=lambda r: r["d_dp"])
    if len(ok) < 2 or ok[-1]["d_dp"] == ok[-2]["d_dp"]:
        return None
    return math.log(ok[-2]["error"] / ok[-1]["error"]) / math.log(ok[-1]["d_dp"] / ok[-2]["d_dp"])


def cost_exponent(dt_limit):
    return 4 if dt_limit == "viscous" else 3


def summary_rows(rows):
    """Per (scheme, case): the finest ok level's verdict and, for a miss, the D/dp and cost at
    which the ladder's order reaches the bar."""
    keys = sorted({(r["scheme"], r["case"]) for r in rows})
    ladders = {k: [r for r in rows if (r["scheme"], r["case"]) == k] for k in keys}
    orders = {k: observed_order(v) for k, v in ladders.items()}
    out = []
    for key in keys:
        ladder = sorted(ladders[key], key=lambda r: r["d_dp"])
        first = ladder[0]
        ok = [r for r in ladder if _usable(r)]
        row = {"scheme": key[0], "case": key[1], "family": first["family"], "turbulent": first["turbulent"],
               "u_dp_nu_finest": ladder[-1]["u_dp_nu"], "bar": first["bar"],
               "levels": " ".join(f"{r['level']}(D/dp {r['d_dp']}: {r['status']}{', stale' if r['stale'] else ''})"
                                  for r in ladder),
               "ok_levels": len(ok), "finest_ok_d_dp": "", "finest_ok_error": math.nan, "verdict": "",
               "order": math.nan, "order_source": "", "predicted_d_dp": "", "predicted_core_s": math.nan,
               "cost_exponent": "", "note": ""}
        if not ok:
            last = ladder[-1]
            row.update(verdict="no ok level",
                       note=f"finest run {last['level']} (D/dp {last['d_dp']}): {last['status']}"
                            + (f", {last['reason']}" if last["reason"] else "")
                            + (f", stale: {last['stale']}" if last["stale"] else ""))
            out.append(row)
            continue
        fine = ok[-1]
        row.update(finest_ok_d_dp=fine["d_dp"], finest_ok_error=fine["error"])
        if fine["error"] <= fine["bar"]:
            row["verdict"] = "pass"
            out.append(row)
            continue
        row["verdict"] = "miss"
        p, source = orders[key], "observed (two finest ok levels)"
        if p is None:
            others = [v for k, v in orders.items() if k[0] == key[0] and v is not None and v > 0]
            if others:
                p, source = statistics.median(others), f"assumed: median of the scheme's {len(others)} other ladders"
        row["order_source"] = source if p is not None else "none: one ok level and no other ladder"
        if p is None:
            row["note"] = "one ok level: no order to extrapolate with"
        elif p <= 0:
            row.update(order=p, note=f"the error does not fall with D/dp (order {p:.2f}): refining alone does not reach the bar")
        else:
            target = fine["d_dp"] * (fine["error"] / fine["bar"]) ** (1.0 / p)
            k = cost_exponent(fine["dt_limit"])
            row.update(order=p, cost_exponent=k)
            if target > MAX_EXTRAPOLATION * fine["d_dp"]:
                row["note"] = (f"out of reach: order {p:.2f} needs D/dp {target:.0f}, more than "
                               f"{MAX_EXTRAPOLATION:g}x the finest run")
            else:
                row.update(predicted_d_dp=int(math.ceil(target)),
                           predicted_core_s=fine["core_s"] * (target / fine["d_dp"]) ** k,
                           note=f"model: core-s of D/dp {fine['d_dp']} x (D/dp ratio)^{k} ({fine['dt_limit']} bound)")
        out.append(row)
    return out


def draw(rows, summary, png):
    """Left: error against U dp/nu, coloured by D/dp, one marker shape per status, schemes
    apart (filled: edac, hollow: others). Right: each (scheme, case) ladder against D/dp with
    its bar; a miss's predicted D/dp is a grey star on the bar."""
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    sizes = sorted({r["d_dp"] for r in rows})
    cmap = plt.get_cmap("viridis")
    colour = {d: cmap(i / max(1, len(sizes) - 1)) for i, d in enumerate(sizes)}
    for r in rows:
        if not math.isfinite(r["u_dp_nu"]):
            continue
        ok = _usable(r)
        y = 100 * r["error"] if ok else 60.0
        filled = r["scheme"] == "edac"
        c = colour[r["d_dp"]] if ok else "red"
        ax.plot(r["u_dp_nu"], y, STATUS_MARKERS.get(r["status"], "o"), ms=5, color=c,
                mfc=c if filled and not r["stale"] else "none")
    for d in sizes:
        ax.plot([], [], "o", color=colour[d], label=f"D/dp {d}")
    ax.plot([], [], "o", color="k", mfc="none", label="not edac (hollow) / stale")
    ax.plot([], [], "X", color="red", label="not ok (at the top)")
    for b, ls in ((LAMINAR_BAR, "-"), (0.05, ":"), (TURBULENT_BAR, "--")):
        ax.axhline(100 * b, color="grey", lw=0.6, ls=ls)
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("U dp / nu (wall viscosity)", fontsize=8)
    ax.set_ylabel("RMS error / U, %", fontsize=8)
    ax.legend(fontsize=6)
    ax.tick_params(labelsize=7)
    keys = sorted({(r["scheme"], r["case"]) for r in rows})
    lines = plt.get_cmap("tab20")
    for i, key in enumerate(keys):
        ladder = sorted((r for r in rows if (r["scheme"], r["case"]) == key and _usable(r)), key=lambda r: r["d_dp"])
        if not ladder:
            continue
        c = lines(i % 20)
        bx.plot([r["d_dp"] for r in ladder], [100 * r["error"] for r in ladder],
                "-o" if key[0] == "edac" else "--s", ms=3, lw=1, color=c, label=f"{method_label('sph', key[0])} {key[1]}")
        s = next(s for s in summary if (s["scheme"], s["case"]) == key)
        if s["predicted_d_dp"] != "":
            bx.plot(s["predicted_d_dp"], 100 * s["bar"], "*", ms=8, color=c, mec="grey")
    bx.axhline(100 * LAMINAR_BAR, color="grey", lw=0.6)
    bx.axhline(5.0, color="grey", lw=0.6, ls=":")
    bx.set_xscale("log")
    bx.set_yscale("log")
    bx.set_xlabel("D / dp", fontsize=8)
    bx.set_ylabel("RMS error / U, %", fontsize=8)
    bx.tick_params(labelsize=7)
    bx.legend(fontsize=5, ncol=2)
    for a_ in (ax, bx):
        for axis in (a_.xaxis, a_.yaxis):
            axis.set_major_formatter(ScalarFormatter())
            axis.set_minor_formatter(NullFormatter())
    passed = sum(s["verdict"] == "pass" for s in summary)
    fig.suptitle(f"SPH accuracy map: {len(rows)} runs; finest ok level within its bar for {passed} of "
                 f"{len(summary)} (scheme, case) ladders (bars 3 % / 5 % laminar, 10 % turbulent)", fontsize=9)
    fig.tight_layout()
    _save_atomic(fig, png)
    plt.close(fig)


def make_accuracy(config, results, run_csv, summary_csv, png):
    from pipebench.tables import write_csv_atomic

    rows = run_rows(config, results)
    summary = summary_rows(rows)
    write_csv_atomic(rows, run_csv, RUN_COLUMNS)
    write_csv_atomic(summary, summary_csv, SUMMARY_COLUMNS)
    draw(rows, summary, png)
    return rows, summary
