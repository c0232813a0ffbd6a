"""LAMMPS adapter (SPH plugin, granular): not implemented yet, see issues 4 and 5.

It is not registered in solver_adapters.ADAPTERS, so figure targets list its cases as
`not_available` instead of running anything.
"""
