"""CFD-DEM adapter (DPMFoam, OpenFOAM v1912 from Debian): render a particle-laden Scene with
its YADE packing, run the flux-controlled chunks and the sampling window, read the profiles."""

from pathlib import Path

from solver_adapters.yade.packing import make_packing

from . import case_files, chunks, profiles

PACKING_BUDGET_S = 300


def render(scene, case_dir):
    """The packing at the case's C_s (YADE, seeded), then the DPMFoam case around it."""
    case_dir = Path(case_dir)
    p, g = scene.particles, scene.geometry
    if p is None:
        raise ValueError(f"case {scene.case!r}: cfd_dem needs a particle-laden case")
    work = case_dir.parent / "packing"
    packing = make_packing(p.C_s, g.R, g.length, p.d_p, int(scene.settings.get("packing_seed", 1)),
                           work / "packing.nc", rho_s=p.rho_s, budget_s=PACKING_BUDGET_S,
                           work_dir=work / "yade")
    if packing.attrs["status"] != "ok":
        raise RuntimeError(f"YADE packing failed: {packing.attrs['reason']}")
    return case_files.render(scene, case_dir, packing)


def run(scene, case_dir, budget_s):
    out = chunks.run(scene, case_dir, budget_s)
    out.layout = case_files.cell_layout(scene)
    return out


def read(scene, case_dir, run):
    return profiles.read(scene, case_dir, run)


__all__ = ["render", "run", "read"]
