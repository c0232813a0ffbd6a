#!/usr/bin/env python3
"""Benchmark of pair_style sph/wendland against LAMMPS' own SPH styles (`make bench-sph`).

One periodic 3D cubic lattice (default 40^3 = 64 000 particles, small random velocities), the
same cutoff 2h = 2 sqrt(3) dp (coefh 1) for every style, so every style sees the same pairs:
  - sph/wendland Newtonian (Fourtakas diffusion with the hydrostatic correction for a gravity
    of 0.01, Lo-Shao viscosity), the same with Molteni-Colagrossi diffusion, and HBP (+ the
    velocity-gradient pass), with fix sph/wendland/integrate; and Newtonian `scheme edac` (the
    default preset's scheme: summation density, average pressure, transport velocity, mean
    pressure held at zero, predicted integrator), and Newtonian `scheme deltaplus` (the WCSPH
    passes plus the shifting velocity and its ALE terms, predicted integrator)
  - sph/taitwater/morris with fix sph (LAMMPS SPH package)
  - RHEO: pair rheo with rho/damp, fix rheo quintic, constant viscosity, tait/water pressure
Prints pairs_per_s (unique pairs within the cutoff times steps over loop time, Newtonian
sph/wendland), the ratios per pair interaction (equal pair counts, so ratios of step times),
mpi2_speedup (Newtonian sph/wendland, 2 ranks vs 1) and omp2_speedup, omp2_speedup_edac (1 rank
x 2 OpenMP threads, pair keyword threads 2, vs 1 x 1; Newtonian and edac). Loop times include
neighbour builds and communication. Headline numbers use the loop's CPU time per rank and thread
(LAMMPS' "% CPU use", which counts every thread of a rank, times the loop wall time over the
threads) of the fastest of the interleaved repeats, because the development machine's 2 cores
are shared; wall and Pair-section times are printed beside.
"""

from __future__ import annotations

import argparse
import math
import re
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from pipebench.runner import run_logged  # noqa: E402
from solver_adapters.lammps import plugin  # noqa: E402
from solver_adapters.lammps.run import lammps_env  # noqa: E402
from solver_adapters.lammps.sph_cases import venv_bin  # noqa: E402

CUT = 2 * math.sqrt(3.0)  # 2h at coefh 1, dp 1
SKIN = 0.3


def lattice_lines(n: int, atom_style: str) -> list[str]:
    # RHEO requires newton off, which must precede the box
    newton = ["newton off"] if atom_style == "rheo" else []
    return ["units lj", f"atom_style {atom_style}", "boundary p p p", "comm_modify vel yes"] + newton + [
            "lattice sc 1.0", f"region box block 0 {n} 0 {n} 0 {n}", "create_box 1 box",
            "create_atoms 1 box", "mass * 1.0",
            "variable vx atom 0.01*normal(0,1,4711)", "variable vy atom 0.01*normal(0,1,4712)",
            "variable vz atom 0.01*normal(0,1,4713)", "velocity all set v_vx v_vy v_vz",
            f"neighbor {SKIN} bin", "neigh_modify every 10 delay 0 check yes", "timestep 0.005"]


def wendland_input(n: int, steps: int, hbp: bool, diffusion: str = "fourtakas", edac: bool = False,
                   library: Path | None = None, deltaplus: bool = False, threads: int = 1) -> str:
    visc = "viscosity hbp 0.1 0.8 0.05 10.0 5.0" if hbp else "viscosity newtonian 0.1"
    scheme = " scheme edac background 8.0 bql yes mean_pressure zero" if edac else ""
    if deltaplus:  # shift scale: about the largest of the lattice's random velocities
        scheme = " scheme deltaplus shift_velocity 0.03"
    if threads != 1:
        scheme += f" threads {int(threads)}"
    return "\n".join([f"plugin load {library or plugin.plugin_path()}"] + lattice_lines(n, "sph") + [
        "set group all sph/rho 1.0",
        f"pair_style sph/wendland rho0 1.0 c0 10.0 dp 1.0 coefh 1.0 delta 0.1 diffusion {diffusion} "
        f"gravity 0.0 0.0 -0.01 {visc}{scheme}",
        "pair_coeff * *", "fix integrate all sph/wendland/integrate" + (" predict" if edac or deltaplus else ""),
        f"run {steps}"]) + "\n"


def taitwater_input(n: int, steps: int) -> str:
    return "\n".join(lattice_lines(n, "sph") + [
        "set group all sph/rho 1.0", "pair_style sph/taitwater/morris",
        f"pair_coeff * * 1.0 10.0 0.1 {CUT}", "fix integrate all sph", f"run {steps}"]) + "\n"


def rheo_input(n: int, steps: int) -> str:
    return "\n".join(lattice_lines(n, "rheo") + [
        "set group all rheo/rho 1.0", "set group all rheo/status 0",
        f"pair_style rheo {CUT} rho/damp 0.1", "pair_coeff * *",
        f"fix rheo all rheo {CUT} quintic 0", "fix visc all rheo/viscosity * constant 0.1",
        "fix pressure all rheo/pressure * tait/water", f"run {steps}"]) + "\n"


def timed_run(text: str, workdir: Path, nprocs: int = 1, threads: int = 1) -> dict:
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.lmp").write_text(text)
    argv = [str(venv_bin("lmp")), "-in", "in.lmp", "-log", "log.lammps", "-screen", "none"]
    if nprocs > 1:
        argv = [str(venv_bin("mpiexec")), "-n", str(nprocs)] + argv
    env = lammps_env()  # the pipe adapter's: one thread for LAMMPS itself, passive OpenMP waits
    outcome = run_logged(argv, workdir, workdir / "run.log", 1800, env=env)
    log = (workdir / "log.lammps").read_text()
    if outcome.returncode != 0:
        raise RuntimeError(f"LAMMPS failed in {workdir}:\n{log[-3000:]}")
    loop = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", log)[-1]
    pair = re.findall(r"^Pair\s*\|\s*[0-9.eE+-]+\s*\|\s*([0-9.eE+-]+)", log, re.M)[-1]
    cpu = re.findall(r"([0-9.]+)% CPU use with", log)[-1]
    # CPU time of the loop per rank and thread (LAMMPS' "% CPU use" counts every thread of a
    # rank): on cores shared with other jobs it does not count time spent descheduled, which
    # wall time does
    return {"loop_s": float(loop[0]), "steps": int(loop[2]), "pair_s": float(pair),
            "cpu_s": float(loop[0]) * float(cpu) / 100.0 / threads}


def pairs_on_lattice(n: int) -> int:
    """Unique pairs within CUT on a periodic n^3 simple cubic lattice of spacing 1."""
    k = math.ceil(CUT)
    g = np.arange(-k, k + 1)
    offsets = np.array(np.meshgrid(g, g, g)).reshape(3, -1).T
    r = np.linalg.norm(offsets, axis=1)
    per_atom = int(np.count_nonzero((r > 0) & (r < CUT)))
    return n**3 * per_atom // 2


# the kernel's speed goals, per core, each judged on ratios measured side by side in this run; the
# EDAC scheme (the default preset's) is held to the same particle-step rate
GOALS = {"ratio_vs_sph_taitwater_morris": 1.5, "ratio_vs_sph_taitwater_morris_hbp": 1.0,
         "particle_steps_per_s": 1.5e6, "particle_steps_per_s_edac": 1.5e6}


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=40, help="lattice edge (particles = n^3)")
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--rheo-steps", type=int, default=20, help="RHEO is about 10x slower")
    ap.add_argument("--repeat", type=int, default=2,
                    help="runs per style, interleaved; the fastest counts (the cores are shared)")
    ap.add_argument("--plugin", type=Path, default=None,
                    help="a built plugin library to bench instead of this checkout's (an older build, A/B)")
    args = ap.parse_args()
    lib = args.plugin.resolve() if args.plugin else plugin.build()
    pairs = pairs_on_lattice(args.n)
    inputs = {
        "wendland_newtonian": (wendland_input(args.n, args.steps, False, library=lib), 1),
        "wendland_newtonian_molteni": (wendland_input(args.n, args.steps, False, "molteni", library=lib), 1),
        "wendland_hbp": (wendland_input(args.n, args.steps, True, library=lib), 1),
        "wendland_edac": (wendland_input(args.n, args.steps, False, edac=True, library=lib), 1),
        "wendland_deltaplus": (wendland_input(args.n, args.steps, False, library=lib, deltaplus=True), 1),
        "sph_taitwater_morris": (taitwater_input(args.n, args.steps), 1),
        "rheo": (rheo_input(args.n, args.rheo_steps), 1),
        "wendland_newtonian_np2": (wendland_input(args.n, args.steps, False, library=lib), 2),
        "wendland_newtonian_omp2": (wendland_input(args.n, args.steps, False, library=lib, threads=2), 1),
        "wendland_edac_omp2": (wendland_input(args.n, args.steps, False, edac=True, library=lib, threads=2), 1),
    }
    runs: dict[str, dict] = {}
    with tempfile.TemporaryDirectory(prefix="bench_sph_") as tmp:
        for rep in range(args.repeat):
            for name, (text, nprocs) in inputs.items():
                run = timed_run(text, Path(tmp) / f"{name}_{rep}", nprocs, 2 if name.endswith("_omp2") else 1)
                if name not in runs or run["cpu_s"] < runs[name]["cpu_s"]:
                    runs[name] = run
    # headline numbers from CPU time per step (see timed_run); wall times are printed beside
    per_step = {k: v["cpu_s"] / v["steps"] for k, v in runs.items()}
    print(f"particles {args.n ** 3}  unique_pairs {pairs}  cutoff {CUT:.4f} dp  steps {args.steps} "
          f"(RHEO {args.rheo_steps})  fastest of {args.repeat}")
    for name, run in runs.items():
        print(f"  {name:24s} loop wall {run['loop_s']:8.3f} s  cpu {run['cpu_s']:8.3f} s  pair wall "
              f"{run['pair_s']:8.3f} s  {per_step[name] * 1e3:8.2f} cpu-ms/step  "
              f"{pairs / per_step[name]:.4g} pairs/s")
    base = per_step["wendland_newtonian"]
    print(f"pairs_per_s {pairs / base:.4g}")
    print(f"pairs_per_s_hbp {pairs / per_step['wendland_hbp']:.4g}")
    print(f"ratio_vs_sph_taitwater_morris {per_step['sph_taitwater_morris'] / base:.3f}")
    print(f"ratio_vs_sph_taitwater_morris_hbp {per_step['sph_taitwater_morris'] / per_step['wendland_hbp']:.3f}")
    print(f"ratio_vs_rheo {per_step['rheo'] / base:.3f}")
    print(f"ratio_vs_rheo_hbp {per_step['rheo'] / per_step['wendland_hbp']:.3f}")
    print(f"ratio_vs_sph_taitwater_morris_molteni "
          f"{per_step['sph_taitwater_morris'] / per_step['wendland_newtonian_molteni']:.3f}")
    print(f"mpi2_speedup {base / per_step['wendland_newtonian_np2']:.3f}")
    # 1 rank x 2 OpenMP threads (pair keyword threads 2) against 1 x 1, the paper scheme and edac
    print(f"omp2_speedup {base / per_step['wendland_newtonian_omp2']:.3f}")
    print(f"omp2_speedup_edac {per_step['wendland_edac'] / per_step['wendland_edac_omp2']:.3f}")
    wall = {k: v["loop_s"] / v["steps"] for k, v in runs.items()}
    print(f"wall-clock, same runs: ratio_vs_sph_taitwater_morris "
          f"{wall['sph_taitwater_morris'] / wall['wendland_newtonian']:.3f} ratio_vs_rheo "
          f"{wall['rheo'] / wall['wendland_newtonian']:.3f} mpi2_speedup "
          f"{wall['wendland_newtonian'] / wall['wendland_newtonian_np2']:.3f} omp2_speedup "
          f"{wall['wendland_newtonian'] / wall['wendland_newtonian_omp2']:.3f} omp2_speedup_edac "
          f"{wall['wendland_edac'] / wall['wendland_edac_omp2']:.3f}")
    print(f"particle_steps_per_s {args.n ** 3 / base:.4g}")
    # both schemes step at the same acoustic bound, so the cost per simulated R^2/nu is in the
    # same ratio as the cost per step
    print(f"particle_steps_per_s_edac {args.n ** 3 / per_step['wendland_edac']:.4g}")
    print(f"edac_cost_per_step_vs_paper {per_step['wendland_edac'] / base:.3f} (same dt: the same ratio per R^2/nu)")
    print(f"particle_steps_per_s_deltaplus {args.n ** 3 / per_step['wendland_deltaplus']:.4g}")
    print(f"deltaplus_cost_per_step_vs_paper {per_step['wendland_deltaplus'] / base:.3f} (same dt)")
    tait = per_step["sph_taitwater_morris"]
    values = {"ratio_vs_sph_taitwater_morris": tait / base,
              "ratio_vs_sph_taitwater_morris_hbp": tait / per_step["wendland_hbp"],
              "particle_steps_per_s": args.n ** 3 / base,
              "particle_steps_per_s_edac": args.n ** 3 / per_step["wendland_edac"]}
    for name, goal in GOALS.items():
        print(f"goal {name}: {values[name]:.4g} (>= {goal:.4g}) {'met' if values[name] >= goal else 'missed'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
