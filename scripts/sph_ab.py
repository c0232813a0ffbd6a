#!/usr/bin/env python3
"""A/B of two builds of the sph/wendland plugin: the same answer, and the cost per style.

`answer LIB_A LIB_B`: each style of `make bench-sph` (Newtonian, HBP, edac, deltaplus; one rank
and `threads 2`) on its 30^3 lattice for 40 steps, and the pipe scene newt_re20 at D/dp 10 with
mDBC walls (edac, deltaplus, the paper's WCSPH and, on the same scene, the bingham_ty3 HBP fluid)
for 200 steps, each with both libraries; prints max |v_A - v_B| over the largest |v_A| (lattice)
or over U (pipe), and max |x_A - x_B| / dp, and fails where either exceeds --tol.
`time LIB_A LIB_B`: the bench's 40^3 lattice per style, the libraries interleaved, the fastest of
--repeat by the loop's CPU time (bench_sph.timed_run); prints CPU ms per step and B's speedup.
"""

from __future__ import annotations

import argparse
import re
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "scripts"))

from bench_sph import timed_run, wendland_input  # noqa: E402
from pipebench.config import builtin_config, validate_config  # noqa: E402
from pipebench.scene import build_scene  # noqa: E402
from solver_adapters.lammps.render import INPUT_NAME, render  # noqa: E402

STYLES = {
    "newtonian": {},
    "hbp": {"hbp": True},
    "edac": {"edac": True},
    "deltaplus": {"deltaplus": True},
    "newtonian_omp2": {"threads": 2},
    "hbp_omp2": {"hbp": True, "threads": 2},
    "edac_omp2": {"edac": True, "threads": 2},
    "deltaplus_omp2": {"deltaplus": True, "threads": 2},
    "deltaplus_strong": {"deltaplus": True},
    "deltaplus_strong_conservative": {"deltaplus": True},
    "deltaplus_strong_conservative_omp2": {"deltaplus": True, "threads": 2},
}
# a shift scale 33 times the bench's, so that the shifting velocity and its ALE terms leave
# differences above the positions' and velocities' round-off
STRONG = {"deltaplus_strong": " shift_velocity 1.0", "deltaplus_strong_conservative": " shift_velocity 1.0 shift_ale conservative"}
PIPE = {"edac": ("newt_re20", "edac"), "deltaplus": ("newt_re20", "deltaplus"),
        "paper": ("newt_re20", "paper"), "hbp_paper": ("bingham_ty3", "paper")}
DUMP = "write_dump {group} custom final.dump id x y z vx vy vz modify sort id\n"


def lattice_input(style: str, n: int, steps: int, lib: Path) -> str:
    kw = dict(STYLES[style])
    text = wendland_input(n, steps, kw.pop("hbp", False), library=lib, **kw)
    strong = STRONG.get(style.removesuffix("_omp2"))
    return text.replace(" shift_velocity 0.03", strong) if strong else text


def threads_of(style: str) -> int:
    return STYLES[style].get("threads", 1)


def pipe_input(case: str, scheme: str, steps: int, lib: Path, workdir: Path) -> tuple[Path, str, float]:
    cfg = validate_config(builtin_config())
    cfg["preset"] = "default"
    cfg["presets"]["default"]["sph"]["laminar"]["scheme"] = scheme
    sc = build_scene(cfg, case, "sph", "L0")
    case_dir = render(sc, workdir)
    lines = (case_dir / INPUT_NAME).read_text().split("\n")
    k = next(i for i, line in enumerate(lines) if line.startswith("plugin load "))
    lines[k] = f"plugin load {lib}"
    assert scheme == "paper" or any(f"scheme {scheme}" in line for line in lines), f"{case}: no scheme {scheme}"
    return case_dir, "\n".join(lines) + f"\nrun {steps}\n" + DUMP.format(group="fluid"), sc.U


def final_state(workdir: Path) -> np.ndarray:
    """Positions (columns 0-2) and velocities (3-5) of the final dump, by atom id."""
    return np.loadtxt(workdir / "final.dump", skiprows=9)[:, 1:7]


def spacing(text: str) -> float:
    return float(re.search(r"pair_style sph/wendland .*\bdp ([0-9.eE+-]+)", text).group(1))


def answer(args, libs, tmp: Path) -> int:
    worst = 0.0
    for style in [s for s in STYLES if args.only in s]:
        v = []
        for tag, lib in zip("AB", libs):
            text = lattice_input(style, args.n, args.steps, lib) + DUMP.format(group="all")
            timed_run(text, tmp / f"{style}_{tag}", threads=threads_of(style))
            v.append(final_state(tmp / f"{style}_{tag}"))
        diff = np.abs(v[1][:, 3:] - v[0][:, 3:]).max() / np.linalg.norm(v[0][:, 3:], axis=1).max()
        dx = np.abs(v[1][:, :3] - v[0][:, :3]).max() / spacing(text)
        worst = max(worst, diff, dx)
        print(f"lattice {style:16s} {args.n ** 3} particles {args.steps} steps: max |dv|/v_max {diff:.3g}  "
              f"max |dx|/dp {dx:.3g}")
    for name, (case, scheme) in [kv for kv in PIPE.items() if args.only in kv[0]]:
        v = []
        for tag, lib in zip("AB", libs):
            case_dir, text, U = pipe_input(case, scheme, args.pipe_steps, lib, tmp / f"pipe_{name}_{tag}")
            timed_run(text, case_dir)
            v.append(final_state(case_dir))
        diff = np.abs(v[1][:, 3:] - v[0][:, 3:]).max() / U
        dx = np.abs(v[1][:, :3] - v[0][:, :3]).max() / spacing(text)
        worst = max(worst, diff, dx)
        print(f"pipe {case:11s} {scheme:9s} D/dp 10 mDBC {args.pipe_steps} steps: max |dv|/U {diff:.3g}  "
              f"max |dx|/dp {dx:.3g}")
    print(f"worst {worst:.3g} (tolerance {args.tol:g})")
    return 0 if worst <= args.tol else 1


def timing(args, libs, tmp: Path) -> int:
    styles = args.styles.split(",")
    best: dict[tuple[str, int], float] = {}
    for rep in range(args.repeat):
        for style in styles:
            for k, lib in enumerate(libs):
                run = timed_run(lattice_input(style, 40, 50, lib), tmp / f"{style}_{k}_{rep}",
                                threads=threads_of(style))
                ms = run["cpu_s"] / run["steps"] * 1e3
                key = (style, k)
                best[key] = min(best.get(key, ms), ms)
    for style in styles:
        a, b = best[(style, 0)], best[(style, 1)]
        print(f"{style:16s} A {a:8.2f} cpu-ms/step  B {b:8.2f} cpu-ms/step  speedup B/A {a / b:.3f}")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mode", choices=("answer", "time"))
    ap.add_argument("lib_a", type=Path)
    ap.add_argument("lib_b", type=Path)
    ap.add_argument("--n", type=int, default=30, help="answer: lattice edge")
    ap.add_argument("--steps", type=int, default=40, help="answer: lattice steps")
    ap.add_argument("--pipe-steps", type=int, default=200)
    ap.add_argument("--only", default="", help="answer: only the lattice styles and pipe schemes naming this")
    ap.add_argument("--tol", type=float, default=1.0e-12, help="answer: largest accepted difference")
    ap.add_argument("--styles", default="newtonian,hbp,edac,deltaplus", help="time: comma-separated")
    ap.add_argument("--repeat", type=int, default=2, help="time: interleaved runs; the fastest counts")
    args = ap.parse_args()
    libs = [args.lib_a.resolve(), args.lib_b.resolve()]
    with tempfile.TemporaryDirectory(prefix="sph_ab_") as tmp:
        return (answer if args.mode == "answer" else timing)(args, libs, Path(tmp))


if __name__ == "__main__":
    sys.exit(main())
