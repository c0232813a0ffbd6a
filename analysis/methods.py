"""Coupled methods against each other on the particle-laden cases (Figs 11-13): for every pair of
coupled solvers (cfd_dem, sph_dem, sph_dem@scheme) of a case, the RMS over the 40 sections of the
difference of their liquid and particle velocities over U and of their c/C_s, each half apart and
together, beside each method's gravity asymmetry (lower and upper mean c/C_s).

Each method is its finest `ok` level; a method without one gives a row with the status and
reason of its finest run (or of its absence), never a gap. Both results must lie on the one
binning of pipebench.binning (their r_signed is checked against it), so no profile is re-binned.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from pipebench.binning import N_RINGS, N_SECTIONS, r_signed, wall_layer_sections
from pipebench.config import level_index, split_run_key
from pipebench.provenance import stale_reason
from pipebench.result import key_numbers, read_result
from pipebench.status import LEGACY, NOT_RUN, OK

from .summary import PARTICLE_FAMILIES

COUPLED_SOLVERS = ("cfd_dem", "sph_dem")
# the bar (issue 16): laminar liquid profiles of two methods within 5 % of U RMS
LAMINAR_LIQUID_RMS_BAR = 0.05
LAMINAR_FAMILY = "particle_laden_laminar"
PROFILES = ("u_liquid", "u_particle", "c_over_cs")
HALVES = {"lower": slice(0, N_RINGS), "upper": slice(N_RINGS, N_SECTIONS)}

VELOCITIES = ("u_liquid", "u_particle")
# the velocity RMS also split into the rings within one d_p of the wall and the core inside them
BANDS = ("_core", "_wall_layer")
RMS_COLUMNS = ([f"rms_{p}{h}" for p in PROFILES for h in ("", "_lower", "_upper")]
               + [f"rms_{p}{b}" for p in VELOCITIES for b in BANDS])
SIDE_COLUMNS = ["level", "resolution", "status", "wall_s", "cores", "c_over_cs_lower_mean",
                "c_over_cs_upper_mean", "c_over_cs_asymmetry", "c_over_cs_wall_layer_lower",
                "c_over_cs_wall_layer_upper", "particle_y_mean_over_R", "simulated_time_s", "stale"]
COLUMNS = (["figure", "family", "case", "method_a", "method_b", "scheme_a", "scheme_b", "status",
            "verdict", "liquid_rms_bar", "U"] + RMS_COLUMNS
           + [f"n_sections_{p}" for p in PROFILES]
           + [f"{c}_{s}" for c in SIDE_COLUMNS for s in ("a", "b")] + ["reason"])


def is_coupled(key):
    return split_run_key(key)[0] in COUPLED_SOLVERS


def method_order(key):
    """CFD-DEM first (the reference of every pair), then SPH-DEM, then its further schemes."""
    solver, scheme = split_run_key(key)
    return (COUPLED_SOLVERS.index(solver) if solver in COUPLED_SOLVERS else len(COUPLED_SOLVERS),
            scheme or "", key)


def method_pairs(keys):
    """(a, b) for every pair of methods, b the one earlier in method_order: a is judged against b."""
    keys = sorted(keys, key=method_order)
    return [(keys[j], keys[i]) for i in range(len(keys)) for j in range(i + 1, len(keys))]


def method_key(attrs):
    """A result's run key: its run_key attribute, or its solver for one written before run keys."""
    return attrs.get("run_key") or attrs["solver"]


def check_binning(ds_a, ds_b, name_a, name_b):
    """Raise ValueError unless both results lie on pipebench's 40 sections of the same pipe."""
    for ds, name in ((ds_a, name_a), (ds_b, name_b)):
        R = ds.attrs.get("R", math.nan)
        if ds.sizes.get("section") != N_SECTIONS or not np.allclose(
                ds["r_signed"].values, r_signed(R), rtol=0, atol=1e-12):
            raise ValueError(f"{name}: not on pipebench's {N_SECTIONS}-section binning of R = {R} "
                             "(r_signed differs from pipebench.binning.r_signed): no comparison")
    if ds_a.attrs["R"] != ds_b.attrs["R"]:
        raise ValueError(f"{name_a} (R = {ds_a.attrs['R']}) and {name_b} (R = {ds_b.attrs['R']}) "
                         "are sections of different pipes: no comparison")


def _rms(d):
    return float(np.sqrt(np.mean(d**2))) if d.size else math.nan


def profile_rms(a, b, scale=1.0, name=""):
    """RMS over sections of (a - b)/scale: together, lower half, upper half, and the number of
    sections counted. A section counts where both values are finite; for c/C_s also where at
    least one method has particles there (the outer rings no particle centre reaches are 0 in
    both and would only dilute the RMS)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    use = np.isfinite(a) & np.isfinite(b)
    if name == "c_over_cs":
        use &= (a != 0) | (b != 0)
    d = (a - b) / scale
    out = {f"rms_{name}": _rms(d[use]), f"n_sections_{name}": int(use.sum())}
    for half, part in HALVES.items():
        out[f"rms_{name}_{half}"] = _rms(d[part][use[part]])
    return out


def band_rms(a, b, scale, name, R, d_p):
    """RMS of (a - b)/scale over the rings within d_p of the wall (both halves) and over the core
    inside them, sections where both values are finite: which part of the pipe a difference
    comes from (the wall layer holds the spheres in contact and each method's wall treatment)."""
    d = (np.asarray(a, dtype=float) - np.asarray(b, dtype=float)) / scale
    wall = np.zeros(N_SECTIONS, dtype=bool)
    wall[np.concatenate(wall_layer_sections(R, d_p))] = True
    use = np.isfinite(d)
    return {f"rms_{name}_core": _rms(d[use & ~wall]), f"rms_{name}_wall_layer": _rms(d[use & wall])}


def pair_numbers(ds_a, ds_b, U, name_a="a", name_b="b"):
    """The RMS columns of two results on the same binning; velocities over U, c/C_s as it is."""
    check_binning(ds_a, ds_b, name_a, name_b)
    out = {}
    d_p = ds_a.attrs.get("d_p", ds_b.attrs.get("d_p"))
    for name in PROFILES:
        if name in ds_a and name in ds_b:
            scale = 1.0 if name == "c_over_cs" else U
            out.update(profile_rms(ds_a[name].values, ds_b[name].values, scale, name))
            if name in VELOCITIES and d_p is not None:
                out.update(band_rms(ds_a[name].values, ds_b[name].values, scale, name,
                                    ds_a.attrs["R"], d_p))
    return out


def asymmetry(ds):
    """Lower and upper mean c/C_s (pipebench.result.key_numbers, every source alike) and their
    ratio lower/upper, the gravity asymmetry."""
    if "c_over_cs" not in ds:
        return {}
    k = key_numbers(ds["c_over_cs"].values, "c_over_cs")
    lower, upper = k["c_over_cs_lower_mean"], k["c_over_cs_upper_mean"]
    return {"c_over_cs_lower_mean": lower, "c_over_cs_upper_mean": upper,
            "c_over_cs_asymmetry": lower / upper if upper else math.nan}


def wall_layer(ds):
    """Mean c/C_s of each half over the rings within one d_p of the wall (the layer of spheres in
    contact with it), the mean sphere height over R, and the simulated time: the numbers that say
    whether two methods' concentrations are compared at the same stage of the sedimentation.
    The layer is a d_p deep, not the outermost occupied section, because where the contact puts
    the centres depends on the wall's shape (the O-grid's flat faces hold them further in)."""
    a = ds.attrs
    out = {"particle_y_mean_over_R": a.get("particle_y_mean_over_R", math.nan),
           "simulated_time_s": a.get("simulated_time", a.get("n_steps", math.nan) * a.get("dt", math.nan))}
    if "c_over_cs" in ds and "d_p" in a:
        c = ds["c_over_cs"].values
        for half, idx in zip(("lower", "upper"), wall_layer_sections(a["R"], a["d_p"])):
            out[f"c_over_cs_wall_layer_{half}"] = float(np.mean(c[idx])) if idx.size else math.nan
    return out


def _side(key, status, reason, **found):
    """One method of a pair as pair_row reads it; ds is its Dataset where it is ok."""
    side = {"method": key, "scheme": "", "level": "", "resolution": "", "wall_s": "", "cores": "",
            "stale": "", "ds": None, "status": status, "reason": reason}
    return dict(side, **found)


def choose_run(config, key, runs, pending=None):
    """The method of one run key on a case: its finest ok level, else its finest run with that
    run's status and reason, else the pending (status, why) or `not_run` naming the missing
    files. runs: [(level, path)] of its ladder."""
    if pending is not None:
        return _side(key, pending[0], str(pending[1]))
    tried, missing, finer = [], [], []
    for level, path in sorted(runs, key=lambda lp: level_index(lp[0]), reverse=True):
        if not Path(path).exists():
            missing.append(str(path))
            finer.append(f"finer {level}: no result")
            continue
        ds = read_result(path)
        a = ds.attrs
        here = _side(key, LEGACY.get(a["status"], a["status"]), str(a["reason"]),
                     scheme=a.get("scheme", ""), level=a["level"],
                     resolution=a.get("resolution", ""), wall_s=a["wall_s"], cores=a["cores"],
                     stale=stale_reason(config, a))
        if here["status"] == OK:
            return dict(here, ds=ds, reason="; ".join(finer))
        tried.append(here)
        finer.append(f"finer {level} {here['status']}: {here['reason']}")
    if tried:
        return tried[0]
    return _side(key, NOT_RUN, "no result: " + (", ".join(missing) or "no level listed"))


def _verdict(family, not_ok, rms_liquid, stale):
    if not_ok:
        return "not judged: " + ", ".join(f"{s['method']} {s['status']}" for s in not_ok)
    if family != LAMINAR_FAMILY:
        return "no bar (turbulent)"
    if not math.isfinite(rms_liquid):
        return "not judged: no section in common"
    word = "pass" if rms_liquid <= LAMINAR_LIQUID_RMS_BAR else "fail"
    return word + (" (stale run: other settings than today's)" if stale else "")


def pair_row(config, case, a, b):
    """One table row: method a against method b (choose_run dicts) on one case."""
    c = config["cases"][case]
    row = {"figure": c.get("figure", ""), "family": c["family"], "case": case, "U": c["U"],
           "method_a": a["method"], "method_b": b["method"], "scheme_a": a["scheme"],
           "scheme_b": b["scheme"],
           "liquid_rms_bar": LAMINAR_LIQUID_RMS_BAR if c["family"] == LAMINAR_FAMILY else ""}
    for side, tag in ((a, "a"), (b, "b")):
        row.update({f"{k}_{tag}": side[k] for k in SIDE_COLUMNS if k in side})
        if side["ds"] is not None:
            row.update({f"{k}_{tag}": v for k, v in asymmetry(side["ds"]).items()})
            row.update({f"{k}_{tag}": v for k, v in wall_layer(side["ds"]).items()})
    not_ok = [s for s in (a, b) if s["status"] != OK]
    row["status"] = not_ok[0]["status"] if not_ok else OK
    row["reason"] = " | ".join(f"{s['method']} {s['level'] or '-'} {s['status']}: {s['reason']}"
                               for s in (a, b) if s["reason"])
    if not not_ok:
        row.update(pair_numbers(a["ds"], b["ds"], c["U"], f"{case} {a['method']} {a['level']}",
                                f"{case} {b['method']} {b['level']}"))
    row["verdict"] = _verdict(c["family"], not_ok, row.get("rms_u_liquid", math.nan),
                              row.get("stale_a") or row.get("stale_b"))
    return row


def particle_method_rows(config, cases, results, pending=()):
    """Rows of results/tables/particle_methods*.csv for the particle-laden cases among cases.

    results: result paths laid out as .../{run key}/{case}/{level}/result.nc (only coupled run
    keys are read); pending: (case, run key, status, why) of methods that have no run here
    (workflows/common.smk case_pending). A case with one coupled method gives one row saying so.
    """
    found, waiting = {}, {}
    for path in results:
        key, case, level = Path(path).parts[-4:-1]
        if is_coupled(key):
            found.setdefault((case, key), []).append((level, path))
    for case, key, status, why in pending:
        if is_coupled(key):
            waiting[(case, key)] = (status, why)
    rows = []
    for case in cases:
        if config["cases"][case]["family"] not in PARTICLE_FAMILIES:
            continue
        keys = {k for cs, k in list(found) + list(waiting) if cs == case}
        sides = {k: choose_run(config, k, found.get((case, k), []), waiting.get((case, k)))
                 for k in keys}
        pairs = method_pairs(keys)
        if not pairs:
            alone = sides[min(keys, key=method_order)] if keys else _side("", NOT_RUN, "")
            second = _side("(none)", NOT_RUN, "the case has no second coupled method")
            rows.append(pair_row(config, case, second, alone))
            continue
        rows += [pair_row(config, case, sides[ka], sides[kb]) for ka, kb in pairs]
    return rows


def finest_ok(datasets):
    """{run key: Dataset} of the finest ok level of each coupled method among datasets."""
    best = {}
    for ds in datasets:
        a = ds.attrs
        key = method_key(a)
        if not is_coupled(key) or LEGACY.get(a["status"], a["status"]) != OK:
            continue
        if key not in best or level_index(a["level"]) > level_index(best[key].attrs["level"]):
            best[key] = ds
    return best


def pair_notes(datasets):
    """One line per pair of coupled methods among datasets (finest ok levels), for a figure:
    the liquid and particle RMS difference in % of U and each method's lower/upper c/C_s."""
    best = finest_ok(datasets)
    lines = []
    for ka, kb in method_pairs(best):
        a, b = best[ka], best[kb]
        n = pair_numbers(a, b, a.attrs["U_target"], ka, kb)
        ra, rb = asymmetry(a), asymmetry(b)
        wa, wb = wall_layer(a), wall_layer(b)
        lines.append(
            f"{ka} {a.attrs['level']} vs {kb} {b.attrs['level']}: liquid RMS "
            f"{100 * n['rms_u_liquid']:.1f} % U (lower {100 * n['rms_u_liquid_lower']:.1f}, upper "
            f"{100 * n['rms_u_liquid_upper']:.1f}; core {100 * n.get('rms_u_liquid_core', math.nan):.1f}, "
            f"wall layer {100 * n.get('rms_u_liquid_wall_layer', math.nan):.1f}), "
            f"particles {100 * n['rms_u_particle']:.1f} % U\n"
            f"c/C_s RMS {n['rms_c_over_cs']:.2f}; lower/upper c/C_s {ka} "
            f"{ra['c_over_cs_asymmetry']:.2f}, {kb} {rb['c_over_cs_asymmetry']:.2f}\n"
            f"wall layer c/C_s {ka} {wa.get('c_over_cs_wall_layer_lower', math.nan):.2f} / "
            f"{wa.get('c_over_cs_wall_layer_upper', math.nan):.2f} at {wa['simulated_time_s']:.1f} s, "
            f"{kb} {wb.get('c_over_cs_wall_layer_lower', math.nan):.2f} / "
            f"{wb.get('c_over_cs_wall_layer_upper', math.nan):.2f} at {wb['simulated_time_s']:.1f} s")
    return lines
