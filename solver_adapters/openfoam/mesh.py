"""blockMesh dictionaries for the pipe section.

Wedge: one block with its inner edge collapsed onto the x axis (the axisymmetric pipe), radial
cells from the axis to the wall, `axial_cells` cells along x, one cell across the wedge angle;
cyclic inlet/outlet make the section periodic.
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
    # expansion ratio first/last radial cell; > 1 packs cells towards the wall
    grading = 1.0 / scene.settings.get("wall_grading", 1.0)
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
