"""Off-screen pyvista pictures of one run's scene, made from that run's own case files.

Kinds (`KINDS`): the OpenFOAM wedge and O-grid meshes (the boundary patches with their cell
edges), the SPH pipe section (fluid and each mDBC wall layer coloured by atom type, from the
LAMMPS data file and the groups of in.lmp), and the CFD-DEM and SPH-DEM packings in their
sections (the YADE packing the run started from, inside the O-grid wall or the SPH wall layers).
A run restored from the campaign archive keeps no case files: its picture says so instead of
drawing a scene that was not read.
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from pipebench.tables import atomic_file

KINDS = ("openfoam_wedge", "openfoam_ogrid", "sph_pipe", "cfd_dem", "sph_dem")
WINDOW = (1400, 640)
# LAMMPS data-file columns of the position, per atom style the adapters write
POSITION_COLUMNS = {"sph": slice(5, 8), "sphere": slice(4, 7), "hybrid": slice(2, 5)}


class MissingCaseFiles(Exception):
    """The run directory lacks the files a picture is drawn from."""


def _pyvista():
    import pyvista as pv

    pv.OFF_SCREEN = True
    return pv


def lammps_atoms(data_file):
    """(types, positions) of the Atoms section of a LAMMPS data file the adapters write."""
    lines = Path(data_file).read_text().splitlines()
    start = next((i for i, ln in enumerate(lines) if ln.startswith("Atoms")), None)
    if start is None:
        raise MissingCaseFiles(f"{data_file}: no Atoms section")
    style = lines[start].partition("#")[2].strip() or "atomic"
    if style not in POSITION_COLUMNS:
        raise MissingCaseFiles(f"{data_file}: atom style {style!r} not drawn "
                               f"(known: {sorted(POSITION_COLUMNS)})")
    rows = []
    for ln in lines[start + 1:]:
        if not ln.strip():
            if rows:
                break
            continue
        if ln[0].isalpha():
            break
        rows.append(ln.split())
    table = np.array(rows, dtype=float)
    return table[:, 1].astype(int), table[:, POSITION_COLUMNS[style]]


def lammps_groups(input_file):
    """{group name: set of atom types} from the `group NAME type A[:B] ...` lines of in.lmp."""
    groups = {}
    for ln in Path(input_file).read_text().splitlines():
        m = re.match(r"group\s+(\w+)\s+type\s+(.+)$", ln.strip())
        if not m:
            continue
        types = set()
        for token in m.group(2).split():
            lo, _, hi = token.partition(":")
            types.update(range(int(lo), int(hi or lo) + 1))
        groups[m.group(1)] = types
    return groups


def _type_labels(types, groups):
    """A label per atom type: 'fluid', 'solid (DEM)', 'wall layer k' (k from 1, outward)."""
    wall = sorted(groups.get("wall", ()))
    labels = {}
    for t in np.unique(types):
        if t in groups.get("fluid", ()):
            labels[t] = "fluid"
        elif t in groups.get("solid", ()):
            labels[t] = "DEM sphere"
        elif t in wall:
            labels[t] = f"wall layer {wall.index(t) + 1}"
        else:
            labels[t] = f"type {t}"
    return labels


def _foam_patches(pv, case_dir):
    """Boundary patches of an OpenFOAM case's polyMesh, {name: PolyData}, read through a scratch
    directory of links so that nothing is written into the run's case."""
    case_dir = Path(case_dir)
    if not (case_dir / "constant" / "polyMesh" / "owner").exists():
        raise MissingCaseFiles(f"{case_dir}: no constant/polyMesh")
    with tempfile.TemporaryDirectory() as tmp:
        for sub in ("constant", "system"):
            os.symlink(case_dir / sub, Path(tmp) / sub)
        (Path(tmp) / "case.foam").touch()
        reader = pv.OpenFOAMReader(str(Path(tmp) / "case.foam"))
        reader.disable_all_cell_arrays()
        reader.disable_all_point_arrays()
        reader.enable_all_patch_arrays()
        mesh = reader.read()
    boundary = mesh["boundary"]
    return {name: boundary[name].extract_surface(algorithm="dataset_surface") for name in boundary.keys()
            if boundary[name] is not None and boundary[name].n_cells}


def _packing(run_dir):
    import xarray as xr

    path = Path(run_dir) / "packing" / "packing.nc"
    if not path.exists():
        raise MissingCaseFiles(f"{path} missing")
    with xr.open_dataset(path) as p:
        L = float(p.attrs["L"])
        centres = np.column_stack([p["x"].values % L, p["y"].values, p["z"].values])
        return centres, p["d"].values.copy(), dict(p.attrs)


def _spheres(pv, centres, diameters, resolution=16):
    cloud = pv.PolyData(np.asarray(centres, float))
    cloud["diameter"] = np.asarray(diameters, float)
    ball = pv.Sphere(radius=0.5, theta_resolution=resolution, phi_resolution=resolution * 3 // 4)
    return cloud.glyph(scale="diameter", geom=ball, orient=False)


def _two_views(pv, title, views):
    """A two-panel plotter: the title over the left panel, each panel named by its view."""
    plotter = pv.Plotter(off_screen=True, shape=(1, 2), window_size=WINDOW, border=False)
    plotter.set_background("white")
    for col, view in enumerate(views):
        plotter.subplot(0, col)
        text = f"{title}\n{view}" if col == 0 else view
        plotter.add_text(text, position="upper_left", font_size=10, color="black")
    return plotter


def _finish_panel(plotter, along_axis, face):
    """The camera of a panel: along the flow axis x, or oblique with the legend."""
    if along_axis:
        plotter.view_yz()
    else:
        plotter.view_isometric()
        plotter.add_legend(bcolor="white", size=(0.22, 0.22), face=face)
    plotter.reset_camera()


PALETTE = ["#1f77b4", "#d62728", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#7f7f7f"]


def _axial_stretch(surfaces):
    """Display factor for the flow axis x: a wedge a few cells long is drawn at most 4 times
    longer across than along (the title says so); an O-grid section is left as it is."""
    bounds = np.array([s.bounds for s in surfaces])
    length = bounds[:, 1].max() - bounds[:, 0].min()
    across = max(bounds[:, 3].max() - bounds[:, 2].min(), bounds[:, 5].max() - bounds[:, 4].min())
    return max(1.0, across / (4.0 * length)) if length > 0 else 1.0


def draw_openfoam(pv, run_dir, out, title):
    patches = _foam_patches(pv, Path(run_dir) / "case")
    wedge = {"front", "back"} <= set(patches)
    stretch = _axial_stretch(patches.values())
    if stretch > 1.0:
        title += f" (axial length drawn x{stretch:.0f})"
    views = ("wedge face-on" if wedge else "along the axis", "oblique")
    plotter = _two_views(pv, title, views)
    for col, view in enumerate(views):
        plotter.subplot(0, col)
        for i, (name, surf) in enumerate(sorted(patches.items())):
            plotter.add_mesh(surf, color=PALETTE[i % len(PALETTE)], show_edges=True,
                             edge_color="black", line_width=0.5, label=name)
        plotter.set_scale(xscale=stretch)
        if col == 0:
            # the wedge face-on with its radius across the picture, an O-grid along its axis
            plotter.view_vector((0, 0, -1), viewup=(1, 0, 0)) if wedge else plotter.view_yz()
        else:
            plotter.view_isometric()
            plotter.add_legend(bcolor="white", size=(0.22, 0.22), face="rectangle")
        plotter.reset_camera()
    return _save(plotter, out)


def draw_lammps(pv, run_dir, out, title, with_packing=False):
    case = Path(run_dir) / "case"
    data, inp = case / "pipe.data", case / "in.lmp"
    if not inp.exists():
        inp = Path(run_dir) / "in.lmp"
    if not data.exists() or not inp.exists():
        raise MissingCaseFiles(f"{case}: no pipe.data / in.lmp")
    types, pos = lammps_atoms(data)
    labels = _type_labels(types, lammps_groups(inp))
    fluid = [t for t in labels if labels[t] == "fluid"]
    spacing = _spacing(pos[types == (fluid[0] if fluid else min(labels))])
    plotter = _two_views(pv, title, ("one axial layer, along the axis", "oblique, lower wall half"))
    for col, view in enumerate(("section", "oblique")):
        plotter.subplot(0, col)
        for i, t in enumerate(sorted(labels)):
            if labels[t] == "DEM sphere":
                continue
            keep = types == t
            if view == "section":
                keep &= pos[:, 0] < pos[keep, 0].min() + 0.99 * spacing  # its first layer
            elif labels[t] != "fluid":
                keep &= pos[:, 2] < 0  # the lower half of the wall, to see the fluid inside
            if not keep.any():
                continue
            # each particle a sphere 0.8 spacings across
            see_through = with_packing and labels[t] == "fluid" and view != "section"
            plotter.add_mesh(_spheres(pv, pos[keep], np.full(keep.sum(), 0.8 * spacing), 8),
                             color=PALETTE[i % len(PALETTE)], label=labels[t],
                             opacity=0.25 if see_through else 1.0)
        if with_packing:
            centres, d, _ = _packing(run_dir)
            if view == "section":
                near = centres[:, 0] < pos[:, 0].min() + 0.99 * spacing + d.max() / 2
                centres, d = centres[near], d[near]  # the spheres the layer cuts
            plotter.add_mesh(_spheres(pv, centres, d), color="#bcbd22", label="DEM sphere",
                             smooth_shading=True, opacity=0.6 if view == "section" else 1.0)
        _finish_panel(plotter, along_axis=view == "section", face="circle")
    return _save(plotter, out)


def draw_cfd_dem(pv, run_dir, out, title):
    patches = _foam_patches(pv, Path(run_dir) / "case")
    centres, d, _ = _packing(run_dir)
    plotter = _two_views(pv, title, ("along the axis: the O-grid cells of a cross-section",
                                     "oblique, lower wall half"))
    ends = [name for name in patches if "wall" not in name]
    for col in (0, 1):
        plotter.subplot(0, col)
        for name in ends[:1]:  # one end face shows the cross-section's cells
            plotter.add_mesh(patches[name], style="wireframe", color="black", line_width=0.6,
                             label=f"{name} (cells)")
        if col == 1:
            for i, name in enumerate(n for n in sorted(patches) if "wall" in n):
                lower = patches[name].clip(normal="z", origin=(0, 0, 0), invert=True)
                plotter.add_mesh(lower, color=PALETTE[(i + 1) % len(PALETTE)], show_edges=True,
                                 edge_color="black", line_width=0.4, label=name)
        plotter.add_mesh(_spheres(pv, centres, d), color="#bcbd22", label="DEM sphere",
                         smooth_shading=True)
        _finish_panel(plotter, along_axis=col == 0, face="rectangle")
    return _save(plotter, out)


def _spacing(points):
    """The particle spacing: the median nearest-neighbour distance (a jittered lattice too)."""
    from scipy.spatial import cKDTree

    if len(points) < 2:
        return 1.0
    dist, _ = cKDTree(points).query(points, k=2)
    return float(np.median(dist[:, 1]))


def _extent(points):
    return float(np.ptp(points[:, 1:], axis=0).max())


def _save(plotter, out):
    from PIL import Image

    try:
        image = plotter.screenshot(None, return_img=True)
    finally:
        plotter.close()
    with atomic_file(out) as tmp:
        Image.fromarray(image).save(tmp, format="PNG")
    return Path(out)


def _placeholder(out, title, why):
    """The picture of a run whose case files are not here: the reason, drawn as text."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(WINDOW[0] / 100, WINDOW[1] / 200))
    ax.axis("off")
    ax.text(0.5, 0.6, title, ha="center", va="center", fontsize=12)
    ax.text(0.5, 0.3, f"no picture: {why}", ha="center", va="center", fontsize=10, wrap=True)
    with atomic_file(out) as tmp:
        fig.savefig(tmp, dpi=100, format="png")
    plt.close(fig)
    return Path(out)


def draw(kind, run_dir, out, title):
    """Draw `kind` from the run directory (the one holding result.nc); returns (path, drawn),
    drawn False where the case files are missing and the picture states why."""
    if kind not in KINDS:
        raise ValueError(f"picture kind {kind!r}: allowed {', '.join(KINDS)}")
    pv = _pyvista()
    try:
        if kind.startswith("openfoam"):
            return draw_openfoam(pv, run_dir, out, title), True
        if kind == "cfd_dem":
            return draw_cfd_dem(pv, run_dir, out, title), True
        return draw_lammps(pv, run_dir, out, title, with_packing=kind == "sph_dem"), True
    except MissingCaseFiles as err:
        return _placeholder(out, title, f"the run's case files are not here ({err}); "
                                        "a run restored from the campaign archive keeps none"), False


def draw_apart(kind, run_dir, out, title, timeout_s=300):
    """`draw` in a process of its own (VTK is not safe in a Snakemake job thread, and a crash
    there must not take the workflow down); returns (path, drawn, why). A picture that could
    not be drawn is a placeholder stating why."""
    root = Path(__file__).resolve().parent.parent
    argv = [sys.executable, "-m", "reports.pictures", kind, str(Path(run_dir).resolve()),
            str(Path(out).resolve()), title]
    try:
        done = subprocess.run(argv, cwd=root, capture_output=True, text=True, timeout=timeout_s)
        last = (done.stdout.strip().splitlines() or [""])[-1]
        if done.returncode == 0 and last in ("drawn", "placeholder"):
            return Path(out), last == "drawn", ""
        lines = [ln for ln in done.stderr.splitlines() if ln.strip() and "WARN" not in ln]
        why = f"drawing failed (exit {done.returncode}): {lines[-1][:200] if lines else ''}"
    except subprocess.TimeoutExpired:
        why = f"drawing took longer than {timeout_s} s"
    return _placeholder(out, title, why), False, why


def main(argv=None):
    """python -m reports.pictures KIND RUN_DIR OUT TITLE: prints drawn or placeholder."""
    kind, run_dir, out, title = (argv or sys.argv[1:])[:4]
    _, drawn = draw(kind, run_dir, out, title)
    print("drawn" if drawn else "placeholder")
    return 0


if __name__ == "__main__":
    sys.exit(main())
