"""Solver rooms: each subpackage is an adapter of pipebench.adapter's protocol, three
module-level verbs.

render(scene, case_dir)            -> writes the solver input (case directory / input script)
run(scene, case_dir, budget_s)     -> runs it as logged, timed subprocesses; returns a run record
                                      (status, reason, wall_s, n_steps, solver_version, logs)
read(scene, case_dir, run)         -> one normalized xarray Dataset (pipebench.result; the YADE
                                      room's is a packing, solver_adapters.yade.packing)

ADAPTERS maps every solver a case may list (the config schema's `solvers` enum) to its room;
ROOMS adds the YADE packings, which the particle-laden rooms take as their input (rule
`packing`). A particle-laden scene's `inputs['packing']` names the packing file it starts from.
"""

from importlib import import_module

from pipebench.adapter import checked

ADAPTERS = {"openfoam": "solver_adapters.openfoam", "sph": "solver_adapters.lammps",
            "cfd_dem": "solver_adapters.dpmfoam", "sph_dem": "solver_adapters.lammps.sph_dem"}
ROOMS = dict(ADAPTERS, yade="solver_adapters.yade")
PENDING = {}


def available(solver):
    return solver in ADAPTERS


def adapter(solver):
    """The room of a solver (or `yade`), checked against the protocol."""
    if solver not in ROOMS:
        raise NotImplementedError(f"solver {solver!r} is not implemented yet: {PENDING.get(solver, '')}")
    return checked(import_module(ROOMS[solver]))
