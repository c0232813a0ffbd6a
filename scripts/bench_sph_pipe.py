#!/usr/bin/env python3
"""Cost of the SPH pipe scene, A/B in one run (`make bench-sph-pipe`).

The same rendered pipe scene (newt_re20 of the default preset, a 12 dp section, fixed number of
steps from the analytical start) in these variants, each timed by LAMMPS' loop CPU time (fastest of the
interleaved repeats, because the development machine's cores are shared):
  one_type_full      all wall layers one atom type, the plugin's full lists (the old scene)
  layer_types_full   each wall layer one dp deep its own type (cutoff 2h + its own |g|max)
  layer_types_compact  + the plugin's compact lists (pairs within 2h + skin, ghost nodes
                     within 2h + skin), filtered once per neighbour build
  default            + `neighbor ... multi` (per-type stencils; the adapter's input now)
  default_4dp        the default with the 4 dp section the laminar presets now use (a third of
                     the particles; the laminar answer is the same, see the README)
The first four are meant to compute the same thing: their final fluid velocities are compared
(max difference printed; the passes see the same pairs in the same order).
`neigh_modify exclude group wall wall` was measured too and is not kept: the exclusion test per
candidate pair cost more (24.2 -> 31.7 ms per step at D/dp 10) than the wall-wall pairs it
drops. Prints per variant the CPU ms per step and the ratio to one_type_full.
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from bench_sph import timed_run  # noqa: E402
from pipebench.config import builtin_config, validate_config  # noqa: E402
from pipebench.scene import build_scene  # noqa: E402
from solver_adapters.lammps import plugin  # noqa: E402
from solver_adapters.lammps.render import DATA_NAME, INPUT_NAME, render, write_data, initial_velocity  # noqa: E402
from solver_adapters.lammps.pipe import lattice, pipe_numbers  # noqa: E402

MULTI = (" multi\n", " bin\n")


def scene(level, axial_spacings=12):
    cfg = validate_config(builtin_config())
    cfg["preset"] = "default"
    cfg["presets"]["default"]["sph"]["laminar"]["axial_spacings"] = axial_spacings
    return build_scene(cfg, "newt_re20", "sph", level)


def one_wall_type(case_dir, sc):
    """Rewrite the rendered case with every wall particle type 2 (the old scene)."""
    p = pipe_numbers(sc)
    pos, types = lattice(p)
    write_data(case_dir / DATA_NAME, p, pos, types, initial_velocity(sc, p, pos, types))
    text = (case_dir / INPUT_NAME).read_text()
    n = p.n_wall_layers
    old = " ".join(f"wall_type {t}" for t in range(2, 2 + n))
    assert old in text and f"group wall type 2:{1 + n}" in text
    return text.replace(old, "wall_type 2").replace(f"group wall type 2:{1 + n}", "group wall type 2")


def variant_inputs(tmp, level, steps):
    """{name: (case_dir, input text)} for every variant."""
    out = {}
    finish = f"run {steps}\nwrite_dump fluid custom final.dump id vx vy vz modify sort id\n"
    for name in ("one_type_full", "layer_types_full", "layer_types_compact", "default", "default_4dp"):
        sc = scene(level, 4 if name == "default_4dp" else 12)
        case_dir = render(sc, Path(tmp) / f"{level}_{name}")
        text = one_wall_type(case_dir, sc) if name == "one_type_full" else (case_dir / INPUT_NAME).read_text()
        if name in ("one_type_full", "layer_types_full", "layer_types_compact"):
            assert MULTI[0] in text
            text = text.replace(*MULTI)
        if name.endswith("_full"):
            lines = text.split("\n")
            k = next(i for i, line in enumerate(lines) if line.startswith("pair_style sph/wendland"))
            lines[k] += " lists full"
            text = "\n".join(lines)
        out[name] = (case_dir, text + finish)
    return out


def final_velocity(case_dir):
    rows = np.loadtxt(case_dir / "final.dump", skiprows=9)
    return rows[:, 1:4]


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--levels", default="L0,L2", help="default-preset ladder levels (L0 = D/dp 10)")
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--repeat", type=int, default=2, help="interleaved runs per variant; the fastest counts")
    args = ap.parse_args()
    plugin.build()
    with tempfile.TemporaryDirectory(prefix="bench_sph_pipe_") as tmp:
        for level in args.levels.split(","):
            inputs = variant_inputs(tmp, level, args.steps)
            runs = {}
            for rep in range(args.repeat):
                for name, (case_dir, text) in inputs.items():
                    run = timed_run(text, case_dir)
                    if name not in runs or run["cpu_s"] < runs[name]["cpu_s"]:
                        runs[name] = run
            sc = scene(level)
            print(f"newt_re20 D/dp {sc.resolution}, {args.steps} steps, fastest of {args.repeat}")
            base = runs["one_type_full"]["cpu_s"]
            for name, run in runs.items():
                print(f"  {name:20s} loop wall {run['loop_s']:7.2f} s  cpu {run['cpu_s']:7.2f} s  "
                      f"{run['cpu_s'] / run['steps'] * 1e3:7.2f} cpu-ms/step  speedup_vs_one_type_full "
                      f"{base / run['cpu_s']:.2f}")
            ref = final_velocity(inputs["one_type_full"][0])
            for name in ("layer_types_full", "layer_types_compact", "default"):
                diff = np.abs(final_velocity(inputs[name][0]) - ref).max() / sc.U
                print(f"  max |v - v(one_type_full)| / U after {args.steps} steps, {name}: {diff:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
