#!/usr/bin/env python3
"""Why a fluid particle crosses the pipe wall in SPH-DEM (issue 16): one particle-laden case run
by the ordinary driver in short chunks, with the outermost fluid particles' state logged after
every chunk.

`sph_dem_wall_diag.py --case cs30_cmc --hc 1.5 [--wall-correction none] [--chunk 50]` renders
the case of the default preset at L0 into results/studies/sph_dem_wall_diag/.../case and runs it
for at most --budget seconds; each line of diag.jsonl holds, for the --top fluid particles of
largest r: atom id, r/R, porosity, true density deviation, radial velocity over U, and the radial
accelerations (over g) of the coupling reaction and of the rest (pair + body forces), read from
fix sph/dem/couple's per-atom output, the number of spheres within 2 hc of each and its
direction against gravity; and the fluid's cross-stream velocity, the fluid particles beyond R and
the porosity within hc of the wall.
"""

from __future__ import annotations

import argparse
import copy
import json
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


def wall_state(world, ctl, top, log):
    """The snapshot's extra record: the outermost fluid particles and what pushes them."""
    types = world.gather("type", dtype=0)
    ids = world.gather("id", dtype=0)
    x, v, f = world.gather("x", 3), world.gather("v", 3), world.gather("f", 3)
    couple = world.gather("f_couple", 3)
    eps, rho, m = world.gather("d_sph_eps"), world.gather("rho"), world.gather("rmass")
    fl, so = types == 1, types == ctl["solid_type"]
    r = np.hypot(x[:, 1], x[:, 2])
    n_hat = np.c_[np.zeros(len(r)), x[:, 1], x[:, 2]] / np.maximum(r, 1e-300)[:, None]
    g = 9.81
    idx = np.flatnonzero(fl)[np.argsort(r[fl])[-top:][::-1]]
    xs = x[so]
    rows = []
    for i in idx:
        d = xs - x[i]
        d[:, 0] -= ctl["length"] * np.round(d[:, 0] / ctl["length"])
        a_c = float(np.dot(couple[i], n_hat[i])) / m[i] / g
        a_all = float(np.dot(f[i], n_hat[i])) / m[i] / g
        rows.append({"id": int(ids[i]), "r": round(float(r[i]) / ctl["R"], 5), "eps": round(float(eps[i]), 4),
                     "drho": float(rho[i] / (eps[i] * ctl["rho0"]) - 1),
                     "vr": round(float(np.dot(v[i], n_hat[i])) / ctl["U"], 4),
                     "a_couple": round(a_c, 3), "a_rest": round(a_all - a_c, 3),
                     "spheres_2hc": int(np.sum(np.linalg.norm(d, axis=1) < 2 * ctl["hc"])),
                     # the cosine of its direction from the axis against gravity (1: the top)
                     "up": round(-float(np.dot(n_hat[i, 1:], ctl["down"])), 3) if ctl.get("down") else None})
    near = fl & (r > ctl["R"] - ctl["hc"])
    log.write(json.dumps({"v_cross": float(np.sqrt(np.mean(v[fl, 1] ** 2 + v[fl, 2] ** 2))) / ctl["U"],
                          "beyond_R": int(np.sum(r[fl] > ctl["R"])), "eps_wall_mean": float(np.mean(eps[near])), "eps_wall_min": float(np.min(eps[near])),
                          "eps_fluid_mean": float(np.mean(eps[fl])), "outer": rows}) + "\n")
    log.flush()


def main(argv=None):
    reexec_with_lammps_env()
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="cs30_cmc")
    ap.add_argument("--hc", type=float, default=1.5)
    ap.add_argument("--wall-correction", default=None)
    ap.add_argument("--chunk", type=int, default=50)
    ap.add_argument("--freeze-spheres", action="store_true",
                    help="leave the spheres out of the time integration (a fixed bed: eps changes only "
                         "as the fluid moves through it)")
    ap.add_argument("--eos-offset", type=float, default=0.0,
                    help="run the pair's equation of state about rho0 / (1 + this): a uniform positive "
                         "start pressure B((1 + this)^7 - 1), a background pressure without a code change")
    ap.add_argument("--top", type=int, default=5)
    ap.add_argument("--budget", type=float, default=300.0)
    ap.add_argument("--out", type=Path, default=ROOT / "results" / "studies" / "sph_dem_wall_diag")
    args = ap.parse_args(argv)
    check_name(args.case, "case")
    config = validate_config(builtin_config())
    config["preset"] = "default"
    regime = regime_of(config["cases"][args.case]["family"])
    config = copy.deepcopy(config)
    settings = config["presets"]["default"]["sph_dem"][regime]
    settings["coupling_hc_dp"] = args.hc
    if args.wall_correction is not None:
        settings["wall_correction"] = args.wall_correction
    config = validate_config(config)
    tag = (f"{args.case}_hc{args.hc:g}_{args.wall_correction or 'preset'}" + ("_frozen" if args.freeze_spheres else "")
           + (f"_eos{args.eos_offset:g}" if args.eos_offset else ""))
    case = sph_dem.render(build_scene(config, args.case, "sph_dem", "L0"), args.out / tag / "case")
    if args.eos_offset:
        text = (case / "in.lmp").read_text()
        rho0 = ctl_rho0 = float(json.loads((case / "control.json").read_text())["rho0"])
        old = f"sph/wendland rho0 {rho0!r} "
        if old not in text:
            raise SystemExit(f"no {old!r} in the input")
        (case / "in.lmp").write_text(text.replace(old, f"sph/wendland rho0 {ctl_rho0 / (1 + args.eos_offset)!r} "))
    if args.freeze_spheres:
        text = (case / "in.lmp").read_text()
        (case / "in.lmp").write_text(text.replace("fix move solid nve/sphere\n", "velocity solid set 0 0 0\n"))
    ctl = json.loads((case / "control.json").read_text())
    log = open(case / "diag.jsonl", "w")
    out = drive_with_hook(case, args.budget, args.chunk, lambda world, c: wall_state(world, ctl, args.top, log))
    print(out["status"], out["reason"], out["n_steps"], f"{out['wall_s']:.0f} s")


if __name__ == "__main__":
    main()
