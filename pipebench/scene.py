"""Scene: one case at one ladder level for one solver, stating only the physics it needs.

A Scene is what an adapter renders. It carries no solver syntax; derived quantities the
references need (wall shear stress, plug radius, Reynolds numbers with their definitions) are
computed here once.
"""

from __future__ import annotations

import math

from dataclasses import dataclass, field
from typing import Optional

from references import laminar, turbulent
from .config import (config_hash, config_settings, level_index, regime_of, regime_settings,
                     scheme_of, split_run_key)
from .physics import GRAVITY, PIPE_DIAMETER, LAMINAR_KINDS, Reynolds, Rheology, developed_flow, reynolds_numbers, rheology_of  # noqa: F401


@dataclass(frozen=True)
class Turbulence:
    model: str  # LienLeschziner | kOmegaSST | kEpsilon | kOmega | LaunderSharmaKE | ...


@dataclass(frozen=True)
class Particles:
    d_p: float
    rho_s: float
    C_s: float


@dataclass(frozen=True)
class Geometry:
    R: float
    length: float  # axial length of the periodic section, m


@dataclass(frozen=True)
class Scene:
    case: str
    family: str
    solver: str
    level: str
    resolution: int
    settings: dict
    rheology: Rheology
    U: float
    geometry: Geometry
    gravity: tuple = GRAVITY
    turbulence: Optional[Turbulence] = None
    particles: Optional[Particles] = None
    config_hash: str = ""
    config_settings: str = ""  # JSON of the hashed (case, settings, resolution[, method])
    reynolds: dict = field(default_factory=dict)
    scheme: str = ""  # the SPH scheme (sph, sph_dem); '' for solvers without one
    run_key: str = ""  # the run's path component: solver, or solver@scheme for a further scheme
    # workflow outputs the run starts from, not hashed (their own paths say what they hold):
    # {'packing': path} for a particle-laden run (rule `packing`, pipebench.pipeline.run_inputs)
    inputs: dict = field(default_factory=dict)

    def __post_init__(self):
        if not self.run_key:
            object.__setattr__(self, "run_key", self.solver)

    @property
    def wall_shear_stress(self):
        """tau_w (Pa) of the fully developed flow at U: laminar theory, or the Colebrook
        friction factor (smooth pipe) when turbulent."""
        r = self.rheology
        if self.turbulence is not None:
            f = turbulent.friction_factor(self.reynolds["Re"].value, "colebrook")
            return f * r.rho * self.U**2 / 8
        return laminar.hb_wall_shear_stress(self.U, self.geometry.R, r.K, r.n, r.tau_y)

    @property
    def friction_velocity(self):
        """u_tau = sqrt(tau_w / rho), m/s, of wall_shear_stress."""
        return math.sqrt(self.wall_shear_stress / self.rheology.rho)

    @property
    def plug_radius(self):
        """r_p/R = tau_y/tau_w (0 without yield stress)."""
        return self.rheology.tau_y / self.wall_shear_stress if self.rheology.tau_y else 0.0


LOW_RE_MODEL = "LienLeschziner"


def turbulence_of(case, Re):
    """The case's RAS model. None when laminar. Single phase above Re 10000: k-epsilon, as the
    paper; below, the low-Re k-epsilon of Lien & Leschziner instead of the paper's k-omega SST:
    SST's friction factor runs well above Colebrook at Re 4000-4500 and keeps rising as the
    wall cell shrinks, while Lien-Leschziner stays close (solver_adapters/openfoam/README.md). SST stays selectable (`turbulence_model`).
    Particle-laden (CFD-DEM): k-omega SST, the paper's model; its cells are about d_p, so the
    wall cell sits at y+ ~ 20, where a low-Re model does not belong."""
    family = case["family"]
    if family == "particle_laden_turbulent":
        return Turbulence(case.get("turbulence_model", "kOmegaSST"))
    if family != "turbulent_newtonian":
        return None
    return Turbulence(case.get("turbulence_model", LOW_RE_MODEL if Re < 10000 else "kEpsilon"))


# Choices inside a solver's adapter that change its answer and that no config field names: they
# are hashed with the config, so that a result from before such a change is stale, by name
# (`method.flux`), instead of restored as if today's code had made it. Add a key, never edit one
# silently; solvers without an entry keep the three-part hash.
METHOD = {
    # the flux the SPH flow-rate controller holds: the particles' area mean (drive.profile_flux),
    # not their number mean, which weighs lattice radii by their point count
    "sph": {"flux": "area_mean"},
    # the paper scheme's fluid holds its mean true density in the closed section at rho0 (1 + 5e-4)
    # (solver_adapters/lammps/sph_dem.HOLD_VOLUME, the regime setting hold_volume's default)
    "sph_dem": {"fluid_volume": "held 5e-4"},
}


# Settings that say which runs exist and how one is carried out, not what it computes: the
# budget, the MPI ranks (equal within round-off; OpenFOAM's are the case field openfoam_ranks), the
# ladder beyond its coarsest level (a level's resolution is hashed on its own; OpenFOAM grades its
# wall cell from the coarsest) and the regime's case list. A change to them leaves existing results
# current (pipebench.provenance) and reruns no job (the run rules' params), except that a run its
# budget cut short is stale once the budget is raised. They stay in config_hash, so that hashes
# archived before this rule still match.
RUN_ONLY = ("budget_s", "ranks", "cases")
RUN_ONLY_CASE = ("openfoam_ranks",)


def answer_settings(settings):
    """The regime settings without RUN_ONLY and with the ladder's coarsest level only: what a
    run's answer depends on."""
    out = {k: v for k, v in settings.items() if k not in RUN_ONLY}
    if "ladder" in out:
        out["ladder"] = list(out["ladder"][:1])
    return out


def answer_case(case):
    """The case entry without RUN_ONLY_CASE."""
    return {k: v for k, v in case.items() if k not in RUN_ONLY_CASE}


def answer_parts(parts):
    """config_settings' list (case, settings, resolution[, method]) with answer_case and
    answer_settings applied."""
    return [answer_case(parts[0]), answer_settings(parts[1]), *parts[2:]]


def build_scene(config, case_name, key, level):
    """Scene for case_name at ladder level (L0 coarsest) under the config's preset; key is a
    solver or a run key solver@scheme (pipebench.config.split_run_key)."""
    case = config["cases"][case_name]
    solver, _ = split_run_key(key)
    settings = regime_settings(config, key, case["family"])
    if settings is None:
        raise KeyError(f"preset {config.get('preset')!r} has no {regime_of(case['family'])} "
                       f"settings for solver {key!r}")
    ladder = settings["ladder"]
    index = level_index(level)
    if index >= len(ladder):
        raise KeyError(f"level {level} is beyond the ladder {ladder} of solver {solver!r}")
    rheology, _, reynolds = developed_flow(case)
    settings = dict(settings, **({"mesh": case["mesh"]} if "mesh" in case else {}))
    if solver == "openfoam" and case.get("openfoam_ranks", 1) > 1:
        settings["ranks"] = case["openfoam_ranks"]
    R = PIPE_DIAMETER / 2
    particles = case.get("particles")
    hashed = (case, settings, ladder[index]) + ((METHOD[solver],) if solver in METHOD else ())
    return Scene(
        case=case_name, family=case["family"], solver=solver, level=level,
        resolution=ladder[index], settings=dict(settings), rheology=rheology, U=case["U"],
        geometry=Geometry(R=R, length=section_length(settings, R, ladder[index], solver)),
        turbulence=turbulence_of(case, reynolds["Re"].value),
        particles=Particles(**particles) if particles else None,
        config_hash=config_hash(*hashed), config_settings=config_settings(*hashed),
        reynolds=reynolds, scheme=scheme_of(settings, solver), run_key=key,
    )


def section_length(settings, R, resolution, solver=""):
    """Axial length of the periodic section, m. Fully developed single-phase flow does not vary
    along x, so the section is `axial_cells` cells of the radial size R/resolution long; SPH
    (resolution D/dp) takes `axial_spacings` particle spacings (default 12, 3.5 kernel
    supports; the laminar presets set 4, solver_adapters/lammps/pipe.py); CFD-DEM takes
    `section_length_R` radii (default 1; SPH-DEM rounds it to whole fluid spacings), since the particles, not the cells, set the length a
    periodic section needs."""
    if solver == "sph":
        return settings.get("axial_spacings", 12) * 2 * R / resolution
    if solver in ("cfd_dem", "sph_dem"):
        return settings.get("section_length_R", 1.0) * R
    return settings.get("axial_cells", 1) * R / resolution
