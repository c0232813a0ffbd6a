"""Scene pictures (reports/pictures.py) from real rendered case files: the SPH pipe's data file and
groups, an OpenFOAM wedge meshed by blockMesh, the SPH-DEM packing; a run without case files gets
a picture that says so."""

import numpy as np
import pytest
from PIL import Image

from pipebench.scene import build_scene
from reports import pictures
from solver_adapters import dpmfoam as cfd_dem
from solver_adapters import openfoam
from solver_adapters.openfoam.run import run_utility
from solver_adapters.lammps import render as sph_render  # the render function
from solver_adapters.lammps import sph_dem


def _coloured_fraction(png):
    """Share of pixels that are neither white nor grey (something coloured was drawn)."""
    rgb = np.asarray(Image.open(png).convert("RGB"), dtype=int)
    return float(np.mean(rgb.max(axis=2) - rgb.min(axis=2) > 40))


def test_sph_pipe_atoms_and_layers_are_read_from_the_case(config, tmp_path):
    scene = build_scene(config, "newt_re20", "sph", "L0")
    case = sph_render(scene, tmp_path / "run" / "case")
    data = (case / "pipe.data").read_text()
    n_atoms = int(next(ln for ln in data.splitlines() if ln.endswith(" atoms")).split()[0])
    types, pos = pictures.lammps_atoms(case / "pipe.data")
    assert len(types) == n_atoms and pos.shape == (n_atoms, 3)
    # the fluid sits inside the pipe radius, the wall layers outside it
    labels = pictures._type_labels(types, pictures.lammps_groups(case / "in.lmp"))
    r = np.hypot(pos[:, 1], pos[:, 2])
    fluid = np.isin(types, [t for t, name in labels.items() if name == "fluid"])
    R = scene.geometry.R
    assert fluid.any() and r[fluid].max() < R and r[~fluid].min() > R
    assert sum(name.startswith("wall layer") for name in labels.values()) >= 2
    out, drawn = pictures.draw("sph_pipe", tmp_path / "run", tmp_path / "sph.png", "sph newt_re20 L0")
    assert drawn and _coloured_fraction(out) > 0.05


@pytest.mark.solver
@pytest.mark.openfoam
def test_openfoam_wedge_mesh_is_drawn_from_its_poly_mesh(config, tmp_path):
    scene = build_scene(config, "newt_re20", "openfoam", "L0")
    case = openfoam.render(scene, tmp_path / "run" / "case")
    ok, why = run_utility(["blockMesh"], case, 60)
    assert ok, why
    pv = pictures._pyvista()
    patches = pictures._foam_patches(pv, case)
    assert {"front", "back", "pipe_wall"} <= set(patches)
    # the front patch holds one face of every cell of the one-cell-thick wedge
    note = (case / "constant" / "polyMesh" / "owner").read_text()
    n_cells = int(note.split("nCells:")[1].split()[0])
    assert patches["front"].n_cells == n_cells > 1
    before = sorted(p.name for p in case.iterdir())
    out, drawn = pictures.draw("openfoam_wedge", tmp_path / "run", tmp_path / "wedge.png", "wedge")
    assert drawn and _coloured_fraction(out) > 0.02
    assert sorted(p.name for p in case.iterdir()) == before  # nothing written into the case


@pytest.mark.slow  # make smoke draws it from its run; the browser test sees it
@pytest.mark.solver
@pytest.mark.yade
def test_sph_dem_picture_draws_the_packing_the_run_starts_from(config, tmp_path):
    scene = build_scene(config, "cs10_cmc", "sph_dem", "L0")
    sph_dem.render(scene, tmp_path / "run" / "case")
    centres, d, attrs = pictures._packing(tmp_path / "run")
    assert len(centres) > 10 and np.allclose(d, scene.particles.d_p)
    assert centres[:, 0].min() >= 0 and centres[:, 0].max() <= attrs["L"]
    out, drawn = pictures.draw("sph_dem", tmp_path / "run", tmp_path / "sd.png", "sph_dem")
    assert drawn and _coloured_fraction(out) > 0.05


def test_a_run_without_case_files_gets_a_picture_saying_so(tmp_path):
    (tmp_path / "run").mkdir()
    out, drawn = pictures.draw("cfd_dem", tmp_path / "run", tmp_path / "x.png", "restored run")
    assert not drawn and out.exists() and Image.open(out).size[0] > 100
    with pytest.raises(ValueError, match="allowed openfoam_wedge"):
        pictures.draw("mesh", tmp_path / "run", tmp_path / "y.png", "")


@pytest.mark.slow  # make smoke draws it from its run; the browser test sees it
@pytest.mark.solver
@pytest.mark.openfoam
@pytest.mark.yade
def test_cfd_dem_picture_draws_the_packing_inside_the_o_grid(config, tmp_path):
    scene = build_scene(config, "cs10_cmc", "cfd_dem", "L0")
    case = tmp_path / "run" / "case"
    cfd_dem.render(scene, case)
    ok, why = run_utility(["blockMesh"], case, 60)
    assert ok, why
    patches = pictures._foam_patches(pictures._pyvista(), case)
    assert not {"front", "back"} & set(patches)  # an O-grid, no wedge faces
    centres, _, _ = pictures._packing(tmp_path / "run")
    r = np.hypot(centres[:, 1], centres[:, 2])
    assert r.max() < scene.geometry.R
    out, drawn = pictures.draw("cfd_dem", tmp_path / "run", tmp_path / "cd.png", "cfd_dem")
    assert drawn and _coloured_fraction(out) > 0.05


def test_a_picture_drawn_apart_from_a_worker_thread(config, tmp_path):
    """The rule draws in a process of its own: from a thread (as a Snakemake job runs), the
    picture is drawn, and a drawing that fails leaves a placeholder with the reason."""
    import threading

    scene = build_scene(config, "newt_re20", "sph", "L0")
    sph_render(scene, tmp_path / "run" / "case")
    got = {}
    worker = threading.Thread(target=lambda: got.update(ok=pictures.draw_apart(
        "sph_pipe", tmp_path / "run", tmp_path / "a.png", "thread")))
    worker.start()
    worker.join()
    out, drawn, why = got["ok"]
    assert drawn and not why and _coloured_fraction(out) > 0.05
    (tmp_path / "run" / "case" / "pipe.data").write_text("Atoms # sph\n\n1 1 x\n")
    out, drawn, why = pictures.draw_apart("sph_pipe", tmp_path / "run", tmp_path / "b.png", "bad")
    assert not drawn and "drawing failed" in why and out.exists()
