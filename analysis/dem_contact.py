"""DEM contact verification tables: the per-code tables combined, judged and drawn (the impact
model is verification.dem.contact, the runs verification.dem.run)."""

from __future__ import annotations

from pipebench.tables import write_csv_atomic
from verification.dem.contact import (CLIPPED_CODES, CODES, COLUMNS, OBLIQUE_TOLERANCE, TOLERANCES,  # noqa: F401
                                      verdicts)


def combine(csvs, out_csv, columns=COLUMNS):
    import pandas as pd

    table = pd.concat([pd.read_csv(p, keep_default_na=True) for p in csvs], ignore_index=True)
    table["status"] = table["status"].fillna("")
    write_csv_atomic(table.to_dict("records"), out_csv, columns=columns)
    return table


def oblique_verdicts(table):
    """Add the tangential-impulse ratio (measured / code's sliding theory) and the verdict."""
    out = table.copy()
    jt_th = out["v_t"] - out["vt_out_theory"]
    out["impulse_ratio"] = (out["v_t"] - out["vt_out_measured"]) / jt_th
    worst = pd_max_abs(out["vt_out_measured"] - out["vt_out_theory"],
                       out["spin_measured"] - out["spin_theory"]) / out["v_t"]
    out["within_tolerance"] = (out["status"] == "ok") & (worst <= OBLIQUE_TOLERANCE)
    return out


def pd_max_abs(a, b):
    return a.abs().where(a.abs() >= b.abs(), b.abs())


def contact_figure(table, png, svg, oblique=None):
    """Panels: restitution error against e_target, t_c error against E, max overlap against
    impact speed (one colour per code, marker per scene), and for oblique impacts the tangential
    impulse over the code's sliding-regime value."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from analysis.figures import _save_atomic

    t = verdicts(table)
    ok = t[t["status"] == "ok"]
    colours = {"yade": "tab:blue", "lammps": "tab:orange", "openfoam": "tab:green"}
    markers = {"pair": "o", "wall": "s"}
    n_panels = 4 if oblique is not None and len(oblique) else 3
    fig, axes = plt.subplots(1, n_panels, figsize=(4.7 * n_panels, 4.2))
    for (code, scene), g in ok.groupby(["code", "scene"]):
        kw = dict(color=colours.get(code, "k"), marker=markers.get(scene, "x"), ls="none",
                  alpha=0.7, label=f"{code} {scene}")
        axes[0].plot(g["e_target"], 100 * g["e_error"], **kw)
        axes[1].plot(g["E"], 100 * g["tc_error"], **kw)
        axes[2].plot(g["v_impact"], g["overlap_max_over_dp"], **kw)
    for ax, tol in ((axes[0], TOLERANCES["e_rel"]), (axes[1], TOLERANCES["tc_rel"])):
        ax.axhspan(-100 * tol, 100 * tol, color="0.9", zorder=0)
    axes[0].set(xlabel="target restitution e", ylabel="e error (%)")
    axes[1].set(xscale="log", xlabel="Young's modulus E (Pa)", ylabel="t_c error vs Hertz (%)")
    axes[2].set(xscale="log", yscale="log", xlabel="impact speed (m/s)",
                ylabel="max overlap / d_p")
    failed = t[t["status"] != "ok"]
    n_out = int((~t["within_tolerance"]).sum())
    if n_panels == 4:
        o = oblique_verdicts(oblique)
        for code, g in o[o["status"] == "ok"].groupby("code"):
            axes[3].plot(g["v_t"] / g["v_n"] * (1 + 0.03 * CODES.index(code)), g["impulse_ratio"],
                         color=colours.get(code, "k"), marker="^", ls="none", alpha=0.7,
                         label=code)
        axes[3].axhline(1.0, color="k", lw=0.8)
        axes[3].set(xlabel="v_t / v_n (sliding regime)",
                    ylabel="tangential impulse / mu x normal impulse")
        axes[3].legend(fontsize=7)
        n_out_obl = int((~o["within_tolerance"]).sum())
        axes[3].set_title(f"oblique, mu = 0.4: {n_out_obl} of {len(o)} outside 1 % of v_t",
                          fontsize=9)
    fig.suptitle(f"DEM head-on impacts vs Hertz: {len(t)} runs, {len(failed)} failed, "
                 f"{n_out} outside the tolerance (grey bands)")
    axes[2].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    _save_atomic(fig, png)
    _save_atomic(fig, svg)
    plt.close(fig)
