#!/usr/bin/env python3
"""The SPH scheme probe (`make sph-probe`): how far a scheme drifts from the laminar answer.

Each point is the default preset's SPH pipe (Newtonian water, 4 dp section, mDBC walls, 0.1 dp
start jitter) with U set so that U dp/nu takes the asked value at the asked D/dp, started from
the analytical profile with the analytical drive held fixed (no flux controller), and run for
FRACTION R^2/nu. A scheme that holds the profile stays near its discretisation error; one whose
particle disorder carries momentum drifts within this time (the full runs take 1-3 R^2/nu to
reach their steady state). Per point: RMS of the binned profile's deviation from the analytical
one over U (mean of the last three snapshots), the cross-stream velocity RMS v'/U, the flux
over U at the end, the largest density variation over the run (EDAC: |p|/(rho0 c0^2)), steps
and wall time. Points run one per child process, so a crash is a row, not the end of the sweep.

  .venv/bin/python scripts/sph_probe.py --scheme paper edac edac:bql=false --re-dp 2 10 25 50 --d-dp 20

A scheme is a name with optional regime settings after a colon (`edac:bql=false,background=0`),
so that variants of one scheme sit in one table.
"""

from __future__ import annotations

import argparse
import csv
import json
import math
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pipebench.config import builtin_config, validate_config  # noqa: E402
from pipebench.scene import PIPE_DIAMETER, build_scene  # noqa: E402

NU_WATER = 1.0e-6
SNAPSHOTS = 12
COLUMNS = ["scheme", "d_dp", "u_dp_nu", "Re", "fraction", "status", "rms_error", "cross_velocity_rms",
           "flux_ratio", "density_variation_max", "n_particles", "n_steps", "dt", "wall_s", "reason"]


def probe_scene(scheme, d_dp, u_dp_nu, extra=None):
    cfg = validate_config(builtin_config())
    cfg["preset"] = "default"
    lam = cfg["presets"]["default"]["sph"]["laminar"]
    lam.update({"ladder": [d_dp], "scheme": scheme, **(extra or {})})
    U = u_dp_nu * NU_WATER * d_dp / PIPE_DIAMETER
    cfg["cases"]["probe"] = {"family": "laminar_newtonian", "fluid": {"rho": 1000.0, "mu": 1.0e-3},
                             "U": U, "solvers": ["sph"]}
    return build_scene(cfg, "probe", "sph", "L0")


def parse_variant(label):
    """'edac:bql=false,background=0' -> ('edac', {'bql': False, 'background': 0})."""
    name, _, rest = label.partition(":")
    return name, {k: json.loads(v) for k, v in (kv.split("=", 1) for kv in rest.split(",") if kv)}


def run_point(label, d_dp, u_dp_nu, fraction, extra=None):
    """One probe point in this process; returns its row."""
    from lammps import lammps

    from analysis.binning import bin_lagrangian
    from solver_adapters.lammps.drive import Checks, World, snapshot
    from solver_adapters.lammps.render import render

    scheme, settings = parse_variant(label)
    scene = probe_scene(scheme, d_dp, u_dp_nu, {**(extra or {}), **settings})
    row = {"scheme": label, "d_dp": d_dp, "u_dp_nu": u_dp_nu, "Re": scene.U * PIPE_DIAMETER / NU_WATER,
           "fraction": fraction, "status": "ok", "reason": ""}
    with tempfile.TemporaryDirectory() as tmp:
        case = render(scene, Path(tmp) / "case")
        ctl = json.loads((case / "control.json").read_text())
        os.chdir(case)
        lmp = lammps(cmdargs=["-log", "none", "-screen", "none", "-nocite"])
        lmp.file("in.lmp")
        lmp.command("run 0")
        steps = max(SNAPSHOTS, int(round(fraction * ctl["t_dev"] / ctl["dt"])))
        chunk = max(1, steps // SNAPSHOTS)
        world = World(lmp, time.perf_counter())
        first = snapshot(world, ctl)
        checks = Checks(ctl)
        checks.ke_ref = first["ke"]
        ref = np.asarray(ctl["reference_binned"])
        start, done, errors, drho = time.perf_counter(), 0, [], first["drho"]
        snap = first
        try:
            while done < steps:
                lmp.command(f"run {chunk} pre no post no")
                done += chunk
                snap = snapshot(world, ctl)
                drho = max(drho, snap["drho"])
                reason = checks(snap, len(first["u"]))
                if reason:
                    row.update(status="unstable", reason=reason)
                    break
                prof = bin_lagrangian(snap["y"], snap["z"], snap["u"], ctl["R"])[0]
                errors.append(prof - ref)
        except Exception as exc:  # LAMMPS errors arrive as Python exceptions
            row.update(status="unstable", reason=" ".join(str(exc).split())[:200])
        wall = time.perf_counter() - start
        lmp.close()
    last = np.nanmean(np.asarray(errors[-3:]), axis=0) if errors else np.full(1, np.nan)
    row.update({
        "rms_error": float(np.sqrt(np.nanmean(last**2))) / scene.U,
        "cross_velocity_rms": snap["v_cross"] / scene.U, "flux_ratio": float(np.mean(snap["u"])) / scene.U,
        "density_variation_max": drho, "n_particles": ctl["n_fluid"] + ctl["n_wall"], "n_steps": done,
        "dt": ctl["dt"], "wall_s": wall})
    return row


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scheme", nargs="+", default=["paper", "edac"])
    ap.add_argument("--re-dp", nargs="+", type=float, default=[2, 10, 25, 50], help="U dp/nu values")
    ap.add_argument("--d-dp", nargs="+", type=int, default=[20])
    ap.add_argument("--fraction", type=float, default=0.2, help="simulated time in R^2/nu")
    ap.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                    help="extra regime setting (JSON value), e.g. --set start_jitter=0")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "tables" / "sph_probe.csv")
    ap.add_argument("--plot", nargs="+", type=Path, metavar="CSV",
                    help="draw the accuracy map of these probe tables (merged into --out) and stop")
    ap.add_argument("--one", help=argparse.SUPPRESS)
    a = ap.parse_args(argv)
    if a.plot:
        rows = [r for path in a.plot for r in csv.DictReader(open(path))]
        write_rows(rows, a.out)
        plot(rows, a.out.with_suffix(".png"))
        print(f"wrote {a.out} and {a.out.with_suffix('.png')}")
        return
    extra = {k: json.loads(v) for k, v in (s.split("=", 1) for s in a.set)}
    if a.one:
        scheme, d_dp, u = a.one.rsplit(";", 2)
        print("ROW " + json.dumps(run_point(scheme, int(d_dp), float(u), a.fraction, extra)))
        return
    from solver_adapters.lammps.run import lammps_env

    env = dict(os.environ, **lammps_env(), PYTHONPATH=str(ROOT))
    rows = []
    for d_dp in a.d_dp:
        for u in a.re_dp:
            for scheme in a.scheme:
                cmd = [sys.executable, __file__, "--one", f"{scheme};{d_dp};{u}", "--fraction", str(a.fraction)]
                cmd += [x for s in a.set for x in ("--set", s)]
                done = subprocess.run(cmd, capture_output=True, text=True, env=env)
                found = [ln[4:] for ln in done.stdout.splitlines() if ln.startswith("ROW ")]
                row = json.loads(found[0]) if found else {
                    "scheme": scheme, "d_dp": d_dp, "u_dp_nu": u, "fraction": a.fraction, "status": "failed",
                    "reason": " ".join((done.stderr or "")[-300:].split())}
                rows.append(row)
                print(", ".join(f"{k} {fmt(row.get(k))}" for k in COLUMNS if k in row), flush=True)
    write_rows(rows, a.out)
    print(f"wrote {a.out}")


def write_rows(rows, path):
    from pipebench.tables import write_csv_atomic

    write_csv_atomic(rows, path, COLUMNS)


def plot(rows, png):
    """The accuracy map: RMS error over U against U dp/nu, one line per scheme and D/dp; an
    unstable point is a red cross at the top."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(9, 3.6))
    keys = sorted({(r["scheme"], int(float(r["d_dp"]))) for r in rows})
    failed = []
    for scheme, d in keys:
        pts = sorted(((float(r["u_dp_nu"]), r) for r in rows
                      if r["scheme"] == scheme and int(float(r["d_dp"])) == d), key=lambda t: t[0])
        ok = [(u, float(r["rms_error"]), float(r["cross_velocity_rms"])) for u, r in pts if r["status"] == "ok"]
        style = {"edac": "-o", "deltaplus": ":^"}.get(scheme.split(":")[0], "--s")
        if ok:
            line = ax.plot([p[0] for p in ok], [100 * p[1] for p in ok], style, ms=4, label=f"{scheme}, D/dp {d}")[0]
            bx.plot([p[0] for p in ok], [100 * p[2] for p in ok], style, ms=4, color=line.get_color())
        for u, r in pts:
            if r["status"] != "ok":
                ax.plot([u], [40], "rx", ms=7)
                failed.append(f"{scheme}, D/dp {d}, U dp/nu {u:g}: {r['status']}")
    if failed:  # listed in the corner: several variants may fail at one point
        ax.text(0.02, 0.98, "\n".join(failed), transform=ax.transAxes, va="top", fontsize=5, color="red")
    ax.axhline(3, color="grey", lw=0.5)
    ax.axhline(5, color="grey", lw=0.5, ls=":")
    from matplotlib.ticker import NullFormatter, ScalarFormatter

    ticks = sorted({float(r["u_dp_nu"]) for r in rows})
    for a_, label in ((ax, "RMS error / U, %"), (bx, "cross-stream velocity RMS / U, %")):
        a_.set_xscale("log")
        a_.set_xticks(ticks)
        a_.xaxis.set_major_formatter(ScalarFormatter())
        a_.xaxis.set_minor_formatter(NullFormatter())
        a_.set_xlabel("U dp / nu", fontsize=8)
        a_.set_ylabel(label, fontsize=8)
        a_.tick_params(labelsize=7)
    ax.set_yscale("log")
    bx.set_yscale("log")
    ax.legend(fontsize=6, loc="lower right")
    fig.suptitle("SPH probe: laminar pipe from the analytical profile, fixed analytical drive, "
                 "0.03-0.2 R^2/nu (table: fraction)", fontsize=8)
    fig.tight_layout()
    fig.savefig(png, dpi=110)


def fmt(v):
    if isinstance(v, float):
        return f"{v:.4g}" if math.isfinite(v) else "nan"
    return str(v)


if __name__ == "__main__":
    main()
