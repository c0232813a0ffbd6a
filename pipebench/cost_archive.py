"""Harvest cost rows for the campaign planner from real runs' result.nc files.

`python -m pipebench.cost_archive DIR ... [--append]` finds every `{preset}/{solver}/{case}/{level}/result.nc`
under the given directories (results/runs/, campaign/, results/costs/ of scripts/cost_runs.py)
and prints one CSV row per run in pipebench/measured_costs.csv's columns, or appends the rows
that the archive lacks (same solver, case, level, preset and source). Per run: resolution,
elements (OpenFOAM cells; SPH fluid + wall particles, which all enter the neighbour loops;
CFD-DEM fluid cells, its DEM spheres in `particles`), steps, wall time, and the CPU time of the
solver's stepping loop where the run records it: OpenFOAM's last `ExecutionTime` in
log.simpleFoam (or the archived logs/log.simpleFoam.tail), SPH's `loop_cpu_s`. SPH rows also get
physics_steps = t_dev/dt, the development time over the run's time step.
"""

from __future__ import annotations

import argparse
import csv
import re
import sys
from pathlib import Path

import numpy as np

ARCHIVE = Path(__file__).with_name("measured_costs.csv")
COLUMNS = ["solver", "case", "family", "preset", "level", "resolution", "elements", "particles",
           "steps", "physics_steps", "wall_s", "loop_cpu_s", "cores", "status", "source"]
KEY = ("solver", "case", "preset", "level", "source")
EXECUTION_TIME = re.compile(r"^ExecutionTime = ([0-9.eE+-]+) s", re.MULTILINE)
PRESETS = ("smoke", "default", "paper")


def openfoam_cpu(run_dir):
    """simpleFoam's own CPU time (its last ExecutionTime), or None without a log."""
    for log in (run_dir / "log.simpleFoam", run_dir / "logs" / "log.simpleFoam.tail"):
        if log.exists():
            times = EXECUTION_TIME.findall(log.read_text(errors="replace"))
            if times:
                return float(times[-1])
    return None


def physics_steps(attrs, preset):
    """t_dev/dt of the run's scene (SPH), from today's case matrix."""
    from pipebench.config import builtin_config, validate_config
    from pipebench.scene import build_scene
    from solver_adapters.lammps.pipe import development_time

    config = validate_config(builtin_config())
    config["preset"] = preset
    scene = build_scene(config, attrs["case"], "sph", attrs["level"])
    return development_time(scene) / float(attrs["dt"])


def row_of(path):
    """The archive row of one result.nc, or None when it is no ladder run of a known preset
    (a stability point runs a named variant of a case with its own settings: no ladder cost)."""
    from pipebench.result import read_result

    path = Path(path)
    parts = path.parts
    preset = next((p for p in reversed(parts[:-4]) if p in PRESETS), None)
    if preset is None or len(parts) < 5 or "stability" in parts[parts.index(preset):]:
        return None
    a = read_result(path).attrs
    solver = a["solver"]
    cpu = None
    if solver == "openfoam":
        cpu = openfoam_cpu(path.parent)
    elif solver in ("sph", "sph_dem") and np.isfinite(a.get("loop_cpu_s", np.nan)):
        cpu = float(a["loop_cpu_s"])
    elements = int(a["n_elements"]) + (int(a.get("n_wall_particles", 0)) if solver in ("sph", "sph_dem") else 0)
    phys = physics_steps(a, preset) if solver == "sph" and int(a["n_steps"]) > 0 else None
    return {"solver": solver, "case": a["case"], "family": a["family"], "preset": preset,
            "level": a["level"], "resolution": int(a["resolution"]), "elements": elements,
            "particles": int(a.get("n_particles", 0)), "steps": int(a["n_steps"]),
            "physics_steps": "" if phys is None else f"{phys:.0f}", "wall_s": f"{float(a['wall_s']):.3f}",
            "loop_cpu_s": "" if cpu is None else f"{cpu:.3f}", "cores": int(a["cores"]),
            "status": a["status"], "source": f"result.nc {a.get('git_commit', '?')}"}


def harvest(dirs):
    """Rows of every result.nc under dirs; an unreadable one is named on stderr and left out."""
    from pipebench.result import UnreadableResult

    rows = []
    for d in dirs:
        for path in sorted(Path(d).rglob("result.nc")):
            try:
                row = row_of(path)
            except UnreadableResult as exc:
                print(f"left out: {exc}", file=sys.stderr)
                continue
            if row is not None and row["steps"] > 0:
                rows.append(row)
    return rows


def append_new(rows, archive=ARCHIVE):
    """Append the rows the archive lacks (by KEY); returns how many."""
    with open(archive) as fh:
        have = {tuple(r[k] for k in KEY) for r in csv.DictReader(line for line in fh if not line.startswith("#"))}
    new = [r for r in rows if tuple(str(r[k]) for k in KEY) not in have]
    with open(archive, "a", newline="") as fh:
        csv.DictWriter(fh, COLUMNS, lineterminator="\n").writerows(new)
    return len(new)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("dirs", nargs="+", type=Path)
    ap.add_argument("--append", action="store_true", help=f"append new rows to {ARCHIVE.name}")
    args = ap.parse_args(argv)
    missing = [str(d) for d in args.dirs if not d.is_dir()]
    if missing:
        raise SystemExit(f"not a directory: {', '.join(missing)}")
    rows = harvest(args.dirs)
    if args.append:
        print(f"{append_new(rows)} new rows appended to {ARCHIVE} ({len(rows)} harvested)")
    else:
        writer = csv.DictWriter(sys.stdout, COLUMNS, lineterminator="\n")
        writer.writeheader()
        writer.writerows(rows)
    return 0


if __name__ == "__main__":
    sys.exit(main())
