"""What the SPH-DEM diagnostic scripts (sph_dem_wall_diag.py, sph_dem_creep.py) share: running
the ordinary driver in fixed chunks with a record written after each snapshot."""

from __future__ import annotations

import os
import sys

from solver_adapters.lammps import drive
from solver_adapters.lammps.run import lammps_env


def reexec_with_lammps_env():
    """The LAMMPS module needs the venv's lib at load time: run this script again with the
    driver's environment where it is missing (it starts no other program)."""
    env = lammps_env()
    if env["LD_LIBRARY_PATH"].split(":")[0] not in os.environ.get("LD_LIBRARY_PATH", "").split(":"):
        os.execve(sys.executable, [sys.executable, *sys.argv], dict(os.environ, **env))


def drive_with_hook(case, budget_s, chunk, hook):
    """drive.drive on the rendered case in chunks of `chunk` steps, hook(world, ctl) called after
    every snapshot; returns the driver's outcome."""
    base_snapshot = drive.snapshot

    def snapshot(world, ctl):
        snap = base_snapshot(world, ctl)
        hook(world, ctl)
        return snap

    drive.snapshot = snapshot
    drive.next_chunk = lambda ctl, steps_per_s, remaining_s: chunk
    os.chdir(case)
    return drive.drive(case, budget_s)
