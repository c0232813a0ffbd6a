"""RAS content of a turbulent case: model dictionary, transported fields, inlet-free estimates.

Lien-Leschziner (the default below Re 10000) and the other low-Re k-epsilon models damp the eddy
viscosity towards the wall themselves: k = nut = 0 at the wall, zero-gradient epsilon, first
cell in the viscous sublayer (mesh.wall_resolved_grading puts it at y+ <= 1).
k-omega SST uses `nutUSpaldingWallFunction`, which follows Spalding's single wall law from the
viscous sublayer to the log layer; omegaWallFunction blends the sublayer and log-layer values.
Its f still depends on the wall-cell y+ inside the sublayer (README), so its meshes get the same
y+ <= 1 sizing.
k-epsilon (standard high-Re model) uses the standard wall functions (nutkWallFunction,
epsilonWallFunction), which assume the first cell in the log layer (y+ > 11); the result records
the first-cell y+ so a run outside that range is visible.

Initial fields: turbulence intensity 5 % of U and mixing length 0.07 D (the usual pipe estimate);
they only set the start of the pseudo-time march, the converged state does not depend on them.
"""

from __future__ import annotations

import math

C_MU = 0.09
INTENSITY = 0.05
MIXING_LENGTH_OVER_D = 0.07

# the low-Re k-epsilon models share their wall values (tried at Re 4000-4500, README)
LOW_RE_KE = ("LaunderSharmaKE", "LamBremhorstKE", "LienLeschziner")
SPALDING = {"k": "kqRWallFunction", "omega": "omegaWallFunction", "nut": "nutUSpaldingWallFunction"}
WALL = {
    "kOmegaSST": SPALDING,
    "kEpsilon": {"k": "kqRWallFunction", "epsilon": "epsilonWallFunction",
                 "nut": "nutkWallFunction"},
    "kOmega": SPALDING,
    **{m: {"k": ("fixedValue", 1e-14), "epsilon": "zeroGradient", "nut": ("fixedValue", 0.0)}
       for m in LOW_RE_KE},
    "SpalartAllmaras": {"nuTilda": ("fixedValue", 0.0), "nut": "nutUSpaldingWallFunction"},
}
WALL_TREATMENT = {
    "kOmegaSST": "Spalding wall law (nutUSpaldingWallFunction), valid at any first-cell y+",
    "kEpsilon": "standard log-law wall functions (nutkWallFunction), first cell meant at y+ > 11",
    "kOmega": "Spalding wall law (nutUSpaldingWallFunction), valid at any first-cell y+",
    **{m: "low-Re damping to the wall (k = nut = 0 there), y+ < 1" for m in LOW_RE_KE},
    "SpalartAllmaras": "integrated to the wall (nuTilda = 0), Spalding wall law for nut",
}
DIMENSIONS = {"k": (2, -2), "omega": (0, -1), "epsilon": (2, -3), "nut": (2, -1),
              "nuTilda": (2, -1)}


def transported(scene):
    """The model's transported turbulence fields (k and omega or epsilon)."""
    return [name for name in WALL[scene.turbulence.model] if name != "nut"]


def initial_values(scene):
    D = 2 * scene.geometry.R
    k = 1.5 * (INTENSITY * scene.U) ** 2
    length = MIXING_LENGTH_OVER_D * D
    return {
        "k": k,
        "omega": math.sqrt(k) / (C_MU**0.25 * length),
        "epsilon": C_MU**0.75 * k**1.5 / length,
        "nut": 0.0,
        "nuTilda": math.sqrt(k) * length,  # the usual estimate sqrt(3/2) I U l
    }


def properties(scene):
    return {"simulationType": "RAS",
            "RAS": {"RASModel": scene.turbulence.model, "turbulence": True, "printCoeffs": False}}


def field_entries(scene):
    """{name: (dimensions (length, time), internal value, wall type, wall value)} of the model."""
    values = initial_values(scene)
    out = {}
    for name, wall in WALL[scene.turbulence.model].items():
        kind, value = wall if isinstance(wall, tuple) else (wall, values[name])
        out[name] = (DIMENSIONS[name], values[name], kind, value)
    return out

