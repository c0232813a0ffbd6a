"""Solver adapters: each subpackage offers the same three verbs.

render(scene, case_dir)            -> writes the solver input (case directory / input script)
run(scene, case_dir, budget_s)     -> runs it as logged, timed subprocesses; returns a run record
                                      (status, reason, wall_s, n_steps, solver_version, logs)
read(scene, case_dir, outcome)     -> one normalized xarray Dataset (pipebench.result)
"""

from importlib import import_module

ADAPTERS = {"openfoam": "solver_adapters.openfoam", "sph": "solver_adapters.lammps",
            "cfd_dem": "solver_adapters.dpmfoam", "sph_dem": "solver_adapters.lammps.sph_dem"}
PENDING = {}


def available(solver):
    return solver in ADAPTERS


def adapter(solver):
    if solver not in ADAPTERS:
        raise NotImplementedError(f"solver {solver!r} is not implemented yet: {PENDING.get(solver, '')}")
    return import_module(ADAPTERS[solver])
