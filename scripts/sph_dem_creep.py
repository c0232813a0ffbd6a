#!/usr/bin/env python3
"""Where the paper scheme's mean density creep in SPH-DEM comes from (issue 16): one
particle-laden case run by the ordinary driver, the fluid's volume budget logged after every
chunk.

In the closed periodic section the fluid particles fill the pipe, so their superficial volumes
V_i = m_i / rho_i (rho the superficial density eps rho_true) sum to a fixed volume; the mean true
density then follows from the porosity each particle sees against the one its mass was set from
(m_i = eps_i0 rho0 dp^3): with a uniform true density k rho0, k = sum (m_i / rho0 eps_i) / sum V_i.
Each line of creep.jsonl holds the measured mean true density deviation, the superficial volume
drift sum V_i / sum V_i(0) - 1, that prediction k - 1, and the solid volume the fluid sees,
sum (1 - eps_i) V_i over the spheres' volume.

`sph_dem_creep.py --case cs10_cmc [--bed] [--hc 2] [--steps 8000]` renders the case of the default
preset at L0 into results/studies/sph_dem_creep/.../case; `--bed` starts the spheres as a settled
layer against the bottom of the section (a cubic lattice at 1.02 d_p, the lowest sites), so that
a creep the ordinary start shows after about 9 s shows from the first second.
"""

from __future__ import annotations

import argparse
import copy
import json
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pipebench.config import builtin_config, regime_of, validate_config  # noqa: E402
from pipebench.runner import check_name  # noqa: E402
from pipebench.scene import build_scene  # noqa: E402
from solver_adapters.lammps import sph_dem  # noqa: E402
from scripts.lammps_diag import drive_with_hook, reexec_with_lammps_env  # noqa: E402
from solver_adapters.yade.packing import packing_for  # noqa: E402


def bed_of(p, down, n, d):
    """n sphere centres of diameter d on a cubic lattice at 1.02 d (along the periodic x, the
    nearest whole fraction of the length), the n lowest sites that keep a sphere inside the wall."""
    a = 1.02 * d
    nx = int(p.length // a)  # periodic along x: no pair closer than a across the boundary
    xs = (np.arange(nx) + 0.5) * p.length / nx
    ys = np.arange(-p.R, p.R, a)
    g = np.array([[x, y, z] for x in xs for y in ys for z in ys])
    g = g[np.hypot(g[:, 1], g[:, 2]) <= p.R - a / 2]
    height = -(g[:, 1:] @ np.asarray(down))
    return g[np.argsort(height)[:n]]


def budget(world, ctl, start):
    """The fluid's volume budget (see the module docstring)."""
    types = world.gather("type", dtype=0)
    fl = types == 1
    eps, rho, m = world.gather("d_sph_eps")[fl], world.gather("rho")[fl], world.gather("rmass")[fl]
    rho0 = ctl["rho0"]
    vol = m / rho
    solid = float(np.sum((1 - eps) * vol))
    row = {"drho_mean": float(np.mean(rho / (eps * rho0)) - 1),
           "drho_std": float(np.std(rho / (eps * rho0))),
           "volume": float(np.sum(vol)), "predicted": float(np.sum(m / (rho0 * eps))),
           "solid_seen": solid, "eps_mean": float(np.mean(eps))}
    if start:
        row["volume_drift"] = row["volume"] / start["volume"] - 1
        row["k_pred"] = row["predicted"] / row["volume"] - 1
        row["solid_seen_over_Vs"] = solid / ctl["V_s"]
    return row


def main(argv=None):
    reexec_with_lammps_env()
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="cs10_cmc")
    ap.add_argument("--hc", type=float, default=None, help="coupling length over d_p (default: the preset's)")
    ap.add_argument("--wall-correction", default=None)
    ap.add_argument("--bed", action="store_true")
    ap.add_argument("--chunk", type=int, default=200)
    ap.add_argument("--steps", type=int, default=8000)
    ap.add_argument("--budget", type=float, default=1800.0)
    ap.add_argument("--freeze-spheres", action="store_true",
                    help="leave the spheres out of the time integration (a fixed bed)")
    ap.add_argument("--no-diffusion", action="store_true", help="run the fluid without density diffusion")
    ap.add_argument("--hold-volume", default=None,
                    help="regime setting hold_volume: the held mean true density over rho0 minus 1, or 'free'")
    ap.add_argument("--tag", default="")
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "studies" / "sph_dem_creep")
    args = ap.parse_args(argv)
    check_name(args.case, "case")
    check_name(args.tag or "x", "tag")
    config = copy.deepcopy(validate_config(builtin_config()))
    config["preset"] = "default"
    regime = regime_of(config["cases"][args.case]["family"])
    settings = config["presets"]["default"]["sph_dem"][regime]
    if args.hc is not None:
        settings["coupling_hc_dp"] = args.hc
    if args.wall_correction is not None:
        settings["wall_correction"] = args.wall_correction
    if args.hold_volume is not None:
        settings["hold_volume"] = False if args.hold_volume == "free" else float(args.hold_volume)
    settings["max_steps"] = args.steps
    config = validate_config(config)
    scene = build_scene(config, args.case, "sph_dem", "L0")
    tag = f"{args.case}_hc{settings['coupling_hc_dp']:g}_{settings.get('wall_correction', 'preset')}" + (
        "_bed" if args.bed else "") + ("_frozen" if args.freeze_spheres else "") + (
        "_nodiff" if args.no_diffusion else "") + (f"_hold{args.hold_volume}" if args.hold_volume else "") + (f"_{args.tag}" if args.tag else "")
    case_dir = args.out / tag / "case"
    p, _ = sph_dem.numbers(scene)
    packing = packing_for(scene, args.out / tag, sph_dem.packing_length(scene))
    spheres = np.c_[packing["x"].values % p.length, packing["y"].values, packing["z"].values]
    d = packing["d"].values
    if args.bed:
        spheres = bed_of(p, sph_dem.down_of(scene), len(d), float(d.max()))
    case = sph_dem.render_spheres(scene, case_dir, spheres, d)
    text = (case / "in.lmp").read_text()
    edits = {"freeze_spheres": ("fix move solid nve/sphere\n", "velocity solid set 0 0 0\n"),
             "no_diffusion": (" diffusion fourtakas delta 0.1 ", " diffusion none ")}
    for name, (old, new) in edits.items():
        if getattr(args, name):
            if old not in text:
                raise SystemExit(f"--{name.replace('_', '-')}: no {old!r} in the input")
            text = text.replace(old, new)
    (case / "in.lmp").write_text(text)
    ctl = json.loads((case / "control.json").read_text())
    ctl["V_s"] = float(math.pi / 6 * np.sum(d**3))
    log = open(case / "creep.jsonl", "w")
    state = {}

    def record(world, c):
        row = budget(world, ctl, state.get("start"))
        state.setdefault("start", row)
        log.write(json.dumps(row) + "\n")
        log.flush()

    out = drive_with_hook(case, args.budget, args.chunk, record)
    print(out["status"], out["reason"], out["n_steps"], f"{out['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
