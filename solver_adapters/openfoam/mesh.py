"""blockMesh dictionaries for the pipe section (x axial, cyclic inlet/outlet make it periodic).

Wedge: one block with its inner edge collapsed onto the x axis (the axisymmetric pipe), radial
cells from the axis to the wall, `axial_cells` cells along x, one cell across the wedge angle.

O-grid (3D, `mesh: ogrid`): a square core block and four ring blocks out to the wall, for flows
that are not axisymmetric or carry Lagrangian parcels (which cannot cross wedge patches). For a
ladder resolution N (radial cells axis to wall on the wedge) the core has n_t x n_t cells and each
ring n_r radial cells, chosen so cell sizes match the wedge's R/N (`ogrid_cells`).
"""

from __future__ import annotations

import math

from .foamdict import write_dict


def wedge_vertices(R, L, half_angle):
    c, s = R * math.cos(half_angle), R * math.sin(half_angle)
    return [[0, 0, 0], [L, 0, 0], [L, c, -s], [0, c, -s], [L, c, s], [0, c, s]]


def write_wedge_block_mesh(path, scene):
    R, L = scene.geometry.R, scene.geometry.length
    half = math.radians(scene.settings.get("wedge_angle_deg", 1.0) / 2)
    n_r, n_x = scene.resolution, int(scene.settings.get("axial_cells", 1))
    grading = radial_grading(scene)
    write_dict(path, {
        "scale": 1,
        "vertices": wedge_vertices(R, L, half),
        "blocks": ["hex", [0, 1, 2, 3, 0, 1, 4, 5], [n_x, n_r, 1], "simpleGrading", [1, grading, 1]],
        "edges": ["arc", 3, 5, [0, R, 0], "arc", 2, 4, [L, R, 0]],
        "boundary": [
            ("pipe_wall", {"type": "wall", "faces": [[3, 5, 4, 2]]}),
            ("front", {"type": "wedge", "faces": [[0, 1, 4, 5]]}),
            ("back", {"type": "wedge", "faces": [[0, 3, 2, 1]]}),
            ("inlet", {"type": "cyclic", "neighbourPatch": "outlet", "transform": "translational",
                       "separationVector": [L, 0, 0], "faces": [[0, 5, 3, 0]]}),
            ("outlet", {"type": "cyclic", "neighbourPatch": "inlet", "transform": "translational",
                        "separationVector": [-L, 0, 0], "faces": [[1, 2, 4, 1]]}),
        ],
        "mergePatchPairs": [],
    })


CORE_CORNER_RADIUS = 0.55  # core square corners at 0.55 R: near-orthogonal cells at the corners


def radial_grading(scene, n_cells=None, span=None):
    """blockMesh expansion ratio (wall cell over axis-side cell) of the radial cells.

    `wall_grading` (axis-side over wall cell size) packs cells at the wall for models integrated
    to it (laminar, k-omega SST, the low-Re models). Standard k-epsilon wall functions want the first cell centre
    in the log layer instead, so a k-epsilon mesh sizes its wall cell for the first-cell y+
    `y_plus_kepsilon` (default 30, u_tau from Colebrook) and refines only the rest."""
    if scene.turbulence is not None and scene.turbulence.model == "kEpsilon":
        return kepsilon_grading(scene, n_cells or scene.resolution, span or scene.geometry.R)
    if scene.turbulence is not None:
        return wall_resolved_grading(scene, n_cells or scene.resolution, span or scene.geometry.R)
    if scene.plug_radius and span is None:
        return plug_edge_grading(scene.plug_radius, n_cells or scene.resolution,
                                 scene.settings.get("sheared_layer_share", SHEARED_LAYER_SHARE))
    return 1.0 / scene.settings.get("wall_grading", 1.0)


SHEARED_LAYER_SHARE = 0.6  # default: plugs up to 0.4 R keep uniform cells
PLUG_MARGIN = 0.2  # fine cells start this share of the sheared layer inside the plug
MAX_GROWTH = 1.2  # largest size ratio of neighbouring cells in the graded plug


def plug_edge_grading(r_p, n, share):
    """blockMesh grading of n radial cells (axis to wall, lengths over R) for a yield-stress
    flow with plug radius r_p: all the shear is in the layer r_p..1, so its cells are at most
    (1 - r_p) / (share n), as fine relative to the layer as a uniform mesh is for a plug of
    1 - share. Uniform cells from PLUG_MARGIN of the layer inside the plug to the wall, plug
    cells growing by at most MAX_GROWTH towards the axis. Uniform (1.0) when uniform cells
    already meet the size (r_p <= 1 - share) or the coarse level cannot grade smoothly."""
    target = (1.0 - r_p) / (share * n)
    if target * n >= 1.0 - 1e-9:
        return 1.0
    r_s = r_p - PLUG_MARGIN * (1.0 - r_p)
    for n_fine in range(math.ceil((1.0 - r_s) / target), 0, -1):
        fine = (1.0 - r_s) / n_fine
        n_core = n - n_fine
        growth = _core_growth(r_s, fine, n_core)
        if growth is not None and growth <= MAX_GROWTH:
            break
    else:
        return 1.0
    return [[r_s, n_core / n, growth ** -(n_core - 1)], [1.0 - r_s, n_fine / n, 1.0]]


def _core_growth(length, last, n):
    """Ratio q of n cells filling length whose cell at the far end is `last` and each nearer
    cell q times larger (q >= 1); None when n cells of size last already overfill it."""
    if n < 1 or n * last > length:
        return None
    lo, hi = 1.0, 2.0
    while last * (hi**n - 1) / (hi - 1) < length:
        hi *= 2
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        total = n * last if mid == 1.0 else last * (mid**n - 1) / (mid - 1)
        lo, hi = (mid, hi) if total < length else (lo, mid)
    return 0.5 * (lo + hi)


def wall_cell_for(scene, y_plus):
    """Height (m) of a wall cell whose centre sits at y_plus (u_tau from Colebrook)."""
    nu = scene.rheology.K / scene.rheology.rho
    return 2 * y_plus * nu / scene.friction_velocity


WALL_GROWTHS = (1.2, 1.3, 1.4, 1.5)  # tried in turn until the ladder's coarsest level fits


def wall_resolved_grading(scene, n, span):
    """Models integrated to the wall (k-omega SST, Lien-Leschziner and the other low-Re models):
    the wall cell centre must sit in the viscous sublayer on every ladder level, or f jumps where a level puts it in the buffer layer
    (Re 108000, wall_grading 10: y+ 16, 8, 4 and f +2.9, +8.1, +0.8 %). The `wall_grading`
    ratio is kept where it already gives the first centre y+ <= `y_plus_resolved` (default 1);
    otherwise the wall cell is sized for that y+ with uniform interior cells and a geometric
    transition (growth 1.2, or up to 1.5 where n is too small for 1.2)."""
    ratio = scene.settings.get("wall_grading", 1.0)
    coarsest = scene.settings.get("ladder", [scene.resolution])[0]
    y_plus = scene.settings.get("y_plus_resolved", 1.0) * coarsest / scene.resolution
    wall_cell = wall_cell_for(scene, y_plus)
    if geometric_wall_cell(span, n, ratio) <= wall_cell:
        return 1.0 / ratio
    for growth in WALL_GROWTHS:
        grading = transition_grading(wall_cell, n, span, growth)
        if grading is not None:
            return grading
    return 1.0 / ratio


def geometric_wall_cell(span, n, ratio):
    """Wall cell of n cells over span graded geometrically, first (axis) over last = ratio."""
    if ratio == 1.0:
        return span / n
    q = ratio ** (-1.0 / (n - 1))  # each cell q times its axis-side neighbour
    return span * (q - 1) / (q**n - 1) * q ** (n - 1)


def kepsilon_grading(scene, n, span, growth=1.2):
    """blockMesh grading of n radial cells over span whose wall cell is 2 y1, y1 = y+ nu / u_tau:
    uniform interior cells as large as fit, then cells growing by at most `growth` to the wall
    cell (a multi-grading list). Uniform when uniform cells already put the first centre at or
    above the target y+, or when the wall cell would fill a quarter of the span."""
    wall_cell = wall_cell_for(scene, scene.settings.get("y_plus_kepsilon", 30.0))
    if wall_cell <= span / n or wall_cell >= span / 4:
        return 1.0  # below Re ~5000 the log layer starts beyond a quarter radius: no sizing
    return transition_grading(wall_cell, n, span, growth)


def transition_grading(wall_cell, n, span, growth):
    """Multi-grading of n cells over span: uniform interior cells as large as fit, then cells
    changing by at most `growth` per cell to wall_cell; None when that needs all n cells."""
    # interior cell size: too small at lo, too large at hi (span / n when cells grow to the wall)
    lo, hi = 0.0, span / n if wall_cell > span / n else span
    for _ in range(100):
        mid = 0.5 * (lo + hi)
        layout = _transition(mid, wall_cell, n, growth)
        if layout is not None and layout[2] <= span:
            lo = mid
        else:
            hi = mid
    layout = _transition(lo, wall_cell, n, growth)
    if layout is None or layout[2] < span * (1 - 1e-6):
        return None  # n cells cannot fill the span at this growth
    m, ratio, total = layout
    interior = (n - m) * lo
    return [[interior / span, (n - m) / n, 1.0], [1.0 - interior / span, m / n, ratio ** (m - 1)]]


def _transition(interior, wall_cell, n, growth):
    """(m, per-cell ratio, total length) of n cells: n - m of size interior, then m cells
    growing geometrically to wall_cell; None when that needs all n cells."""
    if interior <= 0:
        return None
    m = max(1, math.ceil(abs(math.log(wall_cell / interior)) / math.log(growth)))
    if m >= n:
        return None
    ratio = (wall_cell / interior) ** (1.0 / m)
    transition = interior * ratio * (ratio**m - 1) / (ratio - 1)
    return m, ratio, (n - m) * interior + transition


def mesh_kind(scene):
    return scene.settings.get("mesh", "wedge")


def write_block_mesh(path, scene):
    if mesh_kind(scene) == "ogrid":
        write_ogrid_block_mesh(path, scene)
    else:
        write_wedge_block_mesh(path, scene)


def ogrid_cells(N):
    """(n_t, n_r): core cells per side and ring cells radially for wedge resolution N."""
    side = math.sqrt(2) * CORE_CORNER_RADIUS  # core side over R
    return max(4, round(side * N)), max(3, round((1 - CORE_CORNER_RADIUS) * N))


def ogrid_vertices(R, L):
    ring = []
    for radius in (CORE_CORNER_RADIUS * R, R):
        for k in range(4):
            a = math.radians(45 + 90 * k)
            ring.append([radius * math.cos(a), radius * math.sin(a)])
    return [[x, y, z] for x in (0.0, L) for y, z in ring]


def write_ogrid_block_mesh(path, scene):
    R, L = scene.geometry.R, scene.geometry.length
    n_t, n_r = ogrid_cells(scene.resolution)
    n_x = int(scene.settings.get("axial_cells", 1))
    grading = radial_grading(scene, n_r, (1 - CORE_CORNER_RADIUS) * R)
    core, outer = [0, 1, 2, 3], [4, 5, 6, 7]
    blocks = ["hex", core + [v + 8 for v in core], [n_t, n_t, n_x], "simpleGrading", [1, 1, 1]]
    edges, wall, inlet, outlet = [], [], [core], [[v + 8 for v in core]]
    for k in range(4):
        c0, c1, o0, o1 = core[k], core[(k + 1) % 4], outer[k], outer[(k + 1) % 4]
        face = [c0, o0, o1, c1]
        blocks += ["hex", face + [v + 8 for v in face], [n_r, n_t, n_x], "simpleGrading",
                   [grading, 1, 1]]
        a = math.radians(90 + 90 * k)
        for x, shift in ((0.0, 0), (L, 8)):
            edges += ["arc", o0 + shift, o1 + shift, [x, R * math.cos(a), R * math.sin(a)]]
        wall.append([o0, o1, o1 + 8, o0 + 8])
        inlet.append(face)
        outlet.append([v + 8 for v in face])
    write_dict(path, {
        "scale": 1, "vertices": ogrid_vertices(R, L), "blocks": blocks, "edges": edges,
        "boundary": [
            ("pipe_wall", {"type": "wall", "faces": wall}),
            ("inlet", {"type": "cyclic", "neighbourPatch": "outlet", "transform": "translational",
                       "separationVector": [L, 0, 0], "faces": inlet}),
            ("outlet", {"type": "cyclic", "neighbourPatch": "inlet", "transform": "translational",
                        "separationVector": [-L, 0, 0], "faces": outlet}),
        ],
        "mergePatchPairs": [],
    })
