"""CFD-DEM adapter (DPMFoam, OpenFOAM v1912 from Debian): render a particle-laden Scene around
its YADE packing (the workflow's `packing` output, shared with sph_dem), run the flux-controlled
chunks and the sampling window, read the profiles."""

from solver_adapters.yade.packing import packing_for

from . import case_files, chunks, profiles


def packing_length(scene):
    """The section length the packing fills: the scene's own."""
    return scene.geometry.length


def render(scene, case_dir):
    """The DPMFoam case around the run's packing (solver_adapters.yade.packing.packing_for)."""
    if scene.particles is None:
        raise ValueError(f"case {scene.case!r}: cfd_dem needs a particle-laden case")
    return case_files.render(scene, case_dir, packing_for(scene, case_dir, packing_length(scene)))


def run(scene, case_dir, budget_s):
    return chunks.run(scene, case_dir, budget_s)


def read(scene, case_dir, run):
    return profiles.read(scene, case_dir, run)


__all__ = ["render", "run", "read"]
