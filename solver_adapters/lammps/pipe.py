"""The SPH pipe scene: numbers only (lattice, sound speed, viscosity cap, drive, time step).

A 3D axially periodic section along x, `axial_spacings` particle spacings long (the laminar
presets 4 dp, just over one kernel support 2h = 3.46 dp plus the skin: a fully developed
laminar flow is axially invariant, and the answer at D/dp 10 is the one of 12 dp to round-off;
turbulent scenes keep the default 12 dp, 3.5 supports, for their axial structures), fluid particles on a simple cubic lattice inside R, wall
particles on the same lattice in the ring R < r <= R + nw dp with nw = ceil(2h/dp) layers, so
that a fluid particle touching the wall has its whole support filled. Walls are mDBC with the
ghost node mirrored radially across r = R.

The flow is driven by a body force along x that starts at the analytical driving gradient,
a0 = 2 tau_w / (rho R) (tau_w the laminar or Colebrook wall shear stress at U), and is then
corrected by a PI controller on the measured flux, the particles' area mean (drive.py), like
OpenFOAM's meanVelocityForce: the profile's shape is compared at the right flux, and the
converged drive over a0 measures the wall shear stress. The remaining flux error is reported (`flow_rate_error`).

Gravity: a single-phase incompressible flow feels gravity across the pipe only as a hydrostatic
pressure, which leaves the velocity unchanged; in WCSPH the hydrostatic density step would
need c0 >= 10 sqrt(g D) = 6.3 m/s to stay under 1 % density variation, 600 times the c0 the
Re 20 case needs (and as many more steps). Single-phase scenes therefore run without gravity
unless the preset sets `gravity: true` (then -y, SPEC, with the Fourtakas hydrostatic term and
c0 raised to 10 sqrt(g D)).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from references import laminar, turbulent

COEFH = 1.0  # h = coefh sqrt(3) dp (references/paper_tables.yaml)
PAPANASTASIOU_M = 10.0  # s, the paper's regularisation of the yield stress (eq. 16)
CAP_SPAN = 1000.0  # the viscosity cap is the apparent viscosity at gamma_w / CAP_SPAN
MACH_FACTOR = 10.0  # c0 >= 10 U_max: density variation ~ (U/c0)^2 < 1 %
# Where the viscous (or body-force) bound sets dt, c0 is raised until the acoustic bound is
# STIFF_MARGIN above it, at most STIFF_MAX times the Mach value: a stiffer fluid costs no steps
# there, and the density change under the viscous stresses falls as 1/c0^2 (README, "Time
# step": yield-stress fluids otherwise pass the 1 % density criterion)
STIFF_MAX, STIFF_MARGIN = 10.0, 1.02
# stability coefficients, the same as sph_cases.timestep (tested to agree)
CFL, VISCOUS, BODY = 0.2, 0.125, 0.25
DEFAULT_AXIAL_SPACINGS = 12
# the SPH schemes the plugin offers: `paper` (WCSPH, Tait EOS with Fourtakas density
# diffusion, as Yang et al. 2024) and `edac` (entropically damped artificial compressibility
# with a transport velocity, Ramachandran & Puri 2019; plugin/pair_sph_wendland_edac.cpp) and
# `deltaplus` (the paper's WCSPH with the delta+-SPH shifting velocity and its ALE terms, Sun et
# al. 2017, 2019; plugin/pair_sph_wendland_deltaplus.cpp)
SCHEMES = ("paper", "edac", "deltaplus")


@dataclass(frozen=True)
class PipeNumbers:
    dp: float
    h: float
    R: float
    length: float
    n_axial: int
    n_wall_layers: int
    rho0: float
    c0: float
    c0_mach: float  # MACH_FACTOR times the largest velocity scale, before stiffening
    u_max: float
    mu: float | None  # Newtonian dynamic viscosity, or None with hbp
    hbp: tuple | None  # (K, n, tau_y, m, mu_cap)
    drive: float  # body acceleration along x, m/s2
    gravity: tuple | None  # (gx, gy, gz) when applied
    sps: bool
    dt: float
    dt_bounds: dict
    t_dev: float  # development time scale, s (laminar R^2/nu_w, turbulent R/u_tau)
    scheme: str = "paper"
    # edac only: pressure-diffusion factor (nu_e = alpha h c0 / 8), background pressure over
    # rho0 c0^2 of the transport velocity (0: none), the average-pressure correction
    edac: tuple = ()
    # deltaplus only: shifting scale over 2h u_max, cap over u_max, form of the ALE terms,
    # whether the fluid's mean density rate is removed
    deltaplus: tuple = ()
    integrator: str = "half"
    # SPS only: van Driest damping (A+, u_tau) of the Smagorinsky length at the wall, or ()
    sps_damping: tuple = ()
    # SPS only: the length of nu_SPS = l^2 |S|, smagorinsky (C_s dp, the paper's) or nikuradse
    sps_length: str = "smagorinsky"
    # SPS only: how nu_SPS enters momentum, stress (the SPS tensor, the paper's) or viscosity
    # (rho nu_SPS added to the particle's viscosity in the laminar term)
    sps_form: str = "stress"
    # SPS only: Spalding's wall function for the fluid's wall pairs, or None
    wall_function: WallFunction | None = None
    threads: int = 1  # OpenMP threads per rank in the pair passes (pair keyword threads)

    @property
    def dt_limit(self):
        return min(self.dt_bounds, key=self.dt_bounds.get)

    @property
    def mu_max(self):
        return self.hbp[4] if self.hbp else self.mu


def reference_profile(scene, xi):
    """Analytical (laminar) or 1/7-power-law (turbulent) u(xi), the initial state."""
    if scene.turbulence is not None:
        return turbulent.seventh_power_profile(np.asarray(xi), scene.U)
    return laminar.laminar_profile(np.asarray(xi), scene.rheology, scene.U, scene.geometry.R)


def wall_shear_rate(scene):
    r = scene.rheology
    return ((scene.wall_shear_stress - r.tau_y) / r.K) ** (1 / r.n)


def hbp_viscosity(rheology, rate, m=PAPANASTASIOU_M):
    """Eq. 16 without cap, Pa s."""
    return rheology.K * rate ** (rheology.n - 1) + rheology.tau_y * (1 - math.exp(-m * rate)) / rate


def viscosity_cap(scene):
    """The largest effective viscosity the run allows, Pa s. For n >= 1 eq. 16 is bounded at
    low shear by its gamma -> 0 limit tau_y m (+ K when n = 1), and grows with the shear rate
    for n > 1: the cap is the larger of that limit and eq. 16 at CAP_SPAN gamma_w. For n < 1 the
    power-law term is unbounded as gamma -> 0: eq. 16 at gamma_w / CAP_SPAN (the plug plateau)."""
    r, g, m = scene.rheology, wall_shear_rate(scene), papanastasiou_m(scene)
    if r.n < 1:
        return hbp_viscosity(r, g / CAP_SPAN, m)
    return max(r.tau_y * m + (r.K if r.n == 1 else 0.0), hbp_viscosity(r, g * CAP_SPAN, m))


def papanastasiou_m(scene):
    """m of eq. 16, s: the paper's 10, or regime setting `papanastasiou_m` (stability map)."""
    return float(scene.settings.get("papanastasiou_m", PAPANASTASIOU_M))


def stability_bounds(h, c0, u_max, nu_max, accel):
    """The time-step bounds, s: acoustic CFL, viscous, body force (sph_cases.timestep)."""
    bounds = {"acoustic": CFL * h / (c0 + u_max)}
    if nu_max > 0:
        bounds["viscous"] = VISCOUS * h * h / nu_max
    if accel > 0:
        bounds["body_force"] = BODY * math.sqrt(h / accel)
    return bounds


def stiffened_sound_speed(h, c0_mach, u_max, nu_max, accel):
    """c0, m/s: c0_mach, or where another bound is tighter than the acoustic one at c0_mach, the
    c0 whose acoustic bound is STIFF_MARGIN times that bound, at most STIFF_MAX c0_mach."""
    others = [b for k, b in stability_bounds(h, c0_mach, u_max, nu_max, accel).items() if k != "acoustic"]
    tightest = min(others, default=math.inf)
    free = CFL * h / (STIFF_MARGIN * tightest) - u_max
    return min(max(c0_mach, free), STIFF_MAX * c0_mach)


def pipe_numbers(scene):
    R, rho = scene.geometry.R, scene.rheology.rho
    dp = 2 * R / scene.resolution
    h = coefh_of(scene) * math.sqrt(3) * dp
    n_axial = max(1, round(scene.geometry.length / dp))
    u_max = float(reference_profile(scene, 0.0))
    g_on = bool(scene.settings.get("gravity", False))
    g = math.sqrt(sum(c * c for c in scene.gravity)) if g_on else 0.0
    c0_mach = MACH_FACTOR * max(u_max, math.sqrt(g * 2 * R))
    if scene.rheology.kind == "newtonian":
        mu, hbp = scene.rheology.K, None
    else:
        r = scene.rheology
        mu, hbp = None, (r.K, r.n, r.tau_y, papanastasiou_m(scene), viscosity_cap(scene))
    drive = 2 * scene.wall_shear_stress / (rho * R)
    nu_max, accel = (hbp[4] if hbp else mu) / rho + mixing_viscosity_bound(scene), math.hypot(drive, g)
    c0 = stiffened_sound_speed(h, c0_mach, u_max, nu_max, accel)
    bounds = stability_bounds(h, c0, u_max, nu_max, accel)
    return PipeNumbers(
        dp=dp, h=h, R=R, length=n_axial * dp, n_axial=n_axial,
        n_wall_layers=math.ceil(2 * h / dp), rho0=rho, c0=c0, c0_mach=c0_mach, u_max=u_max, mu=mu, hbp=hbp,
        drive=drive, gravity=tuple(scene.gravity) if g_on else None,
        sps=scene.turbulence is not None, dt=dt_factor(scene) * min(bounds.values()), dt_bounds=bounds,
        t_dev=development_time(scene), scheme=scheme_of(scene), edac=edac_settings(scene),
        deltaplus=deltaplus_settings(scene), integrator=integrator_of(scene), sps_damping=sps_damping_of(scene),
        sps_length=sps_length_of(scene), sps_form=sps_form_of(scene), wall_function=wall_function_of(scene, dp), threads=threads_of(scene))


def coefh_of(scene):
    """h over sqrt(3) dp (regime setting `coefh`, default the paper's 1): the kernel's smoothing
    error on the curved profile scales as h^2, its particle noise falls with the neighbours."""
    return float(scene.settings.get("coefh", COEFH))


def dt_factor(scene):
    """The step over the tightest bound (regime setting `dt_factor`, default 1): the stability map
    runs it at 0.5-2 to show where instability starts."""
    return float(scene.settings.get("dt_factor", 1.0))


def setting_choice(scene, key, default, allowed):
    """Regime setting key (default when unset), refused naming case, field and the allowed values
    when it is not one of them."""
    value = scene.settings.get(key, default)
    if value not in allowed:
        raise ValueError(f"case {scene.case!r}: field {key!r} = {value!r} is not one of {', '.join(allowed)}")
    return value


def integrator_of(scene):
    """The density/pressure update (regime setting `integrator`, default by scheme)."""
    return setting_choice(scene, "integrator", DEFAULT_INTEGRATOR[scheme_of(scene)], INTEGRATORS)


# background 8 rho0 c0^2, not Adami's 1: a stronger transport velocity keeps the particles more
# ordered, up to an edge where its shift overshoots, and 8 keeps a factor 4 from that edge; the
# average-pressure correction changes nothing once the mean pressure is held at zero and costs
# a pair pass (lammps README, "SPH schemes")
MAX_THREADS = 64  # the plugin's limit on pair_style sph/wendland threads
EDAC_DEFAULTS = {"edac_alpha": 0.5, "background": 8.0, "bql": False}
# fix sph/wendland/integrate's update of the density (paper) or pressure (edac): `half` lags the
# force's pressure by dt/2, which amplifies sound at omega^2 dt/4 and which the paper's density
# diffusion (delta 0.1 at CFL 0.2) just outweighs; EDAC's pressure diffusion does not, so it
# takes `predict` (lammps README, "Standing wave")
INTEGRATORS = ("half", "predict")
DEFAULT_INTEGRATOR = {"paper": "half", "edac": "predict", "deltaplus": "predict"}
# Sun et al. 2019's shifting velocity 2h u_max sum [..] grad W V, capped at u_max / 2, with the
# ALE terms as the convective change of a fixed-mass particle, and the mean density held (the
# shift otherwise drifts it upwards at a steady rate; lammps README, "SPH schemes")
DELTAPLUS_DEFAULTS = {"shift_factor": 1.0, "shift_cap": 0.5, "shift_ale": "gradient", "mean_density": "zero"}
SHIFT_ALE_FORMS = ("gradient", "conservative", "none")
MEAN_DENSITY = ("zero", "free")


def edac_settings(scene):
    """(edac_alpha, background, bql) of an edac scene from its regime settings, else ()."""
    if scheme_of(scene) != "edac":
        return ()
    s = {k: scene.settings.get(k, v) for k, v in EDAC_DEFAULTS.items()}
    return (float(s["edac_alpha"]), float(s["background"]), bool(s["bql"]))


def deltaplus_settings(scene):
    """(shift_factor, shift_cap, shift_ale, mean_density) of a deltaplus scene from its regime
    settings, else ()."""
    if scheme_of(scene) != "deltaplus":
        return ()
    s = {k: scene.settings.get(k, v) for k, v in DELTAPLUS_DEFAULTS.items()}
    for key, top in (("shift_factor", 10.0), ("shift_cap", 1.0)):
        value = s[key]
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 < value <= top:
            raise ValueError(f"case {scene.case!r}: field {key!r} = {value!r} is not a number in (0, {top:g}]")
    for key, allowed in (("shift_ale", SHIFT_ALE_FORMS), ("mean_density", MEAN_DENSITY)):
        if s[key] not in allowed:
            raise ValueError(f"case {scene.case!r}: field {key!r} = {s[key]!r} is not one of {', '.join(allowed)}")
    return (float(s["shift_factor"]), float(s["shift_cap"]), s["shift_ale"], s["mean_density"])


# van Driest's A+ of the damped Smagorinsky length l = C_s dp (1 - exp(-y+/A+))
VAN_DRIEST_A_PLUS = 26.0
SPS_DAMPING = ("none", "van_driest")


def sps_damping_of(scene):
    """(A+, u_tau) of a turbulent scene with regime setting `sps_damping: van_driest`, else ().
    u_tau is the correlation's sqrt(tau_w / rho) at the case's Re: fixed before the run, so the
    damping does not follow the flux controller's transient drive."""
    value = setting_choice(scene, "sps_damping", "none", SPS_DAMPING)
    if value == "none" or scene.turbulence is None:
        return ()
    return (VAN_DRIEST_A_PLUS, scene.friction_velocity)


SPS_LENGTHS = ("smagorinsky", "nikuradse")
# the bound's eddy viscosity over u_tau R: three times the largest of Nikuradse's mixing length
# on the log law (about 0.07 at y = R/2), for the particle noise in the SPH strain rate
MIXING_NU_BOUND = 0.2


def sps_length_of(scene):
    """The SPS length of a turbulent scene (regime setting `sps_length`): `smagorinsky`, the
    paper's C_s dp, or `nikuradse`, the pipe mixing length R (0.14 - 0.08 xi^2 - 0.06 xi^4) of a
    RANS closure (lammps README, SPS)."""
    value = setting_choice(scene, "sps_length", "smagorinsky", SPS_LENGTHS)
    return value if scene.turbulence is not None else "smagorinsky"


SPS_FORMS = ("stress", "viscosity")


def sps_form_of(scene):
    """How a turbulent scene's nu_SPS enters momentum (regime setting `sps_form`): `stress`, the
    SPS stress tensor of the paper's eq. 17-18, or `viscosity`, rho nu_SPS added to each
    particle's viscosity in the laminar term's pair form (lammps README, SPS)."""
    value = setting_choice(scene, "sps_form", "stress", SPS_FORMS)
    return value if scene.turbulence is not None else "stress"


WALL_FUNCTIONS = ("none", "spalding", "spalding_layer", "spalding_sampled")
WALL_SAMPLE_DP = (1.0, 2.0)  # spalding_sampled's band from the wall, in spacings


@dataclass(frozen=True)
class WallFunction:
    """Spalding's law of the wall (kappa, B) for the wall pairs of the fluid particles within
    `reach` of the wall (pair keywords wall_function spalding kappa B, wall_reach reach)."""

    kappa: float = 0.41
    B: float = 5.2
    reach: float = math.inf  # from the wall, m; inf: every fluid particle
    # (Y1, Y2) from the wall, m: one stress from the law at this band's mean speed and distance
    # (pair keyword wall_sample, Schumann's model), or () for each particle's own
    sample: tuple = ()


def wall_function_of(scene, dp):
    """The WallFunction of a turbulent scene with regime setting `wall_function: spalding`, or
    with `spalding_layer` the first layer's only (fluid within one spacing dp of the wall), or
    with `spalding_sampled` one stress from the band `wall_sample_dp` (in spacings), else None:
    those fluid particles' viscosity in their wall pairs becomes mu y+/u+, or the sampled stress's
    tau y/u (lammps README, SPS)."""
    value = setting_choice(scene, "wall_function", "none", WALL_FUNCTIONS)
    if value == "none" or scene.turbulence is None:
        return None
    if scene.rheology.kind != "newtonian":
        raise ValueError(f"case {scene.case!r}: field 'wall_function' = {value!r} needs a Newtonian fluid")
    if value == "spalding_sampled":
        lo, hi = (float(v) for v in scene.settings.get("wall_sample_dp", WALL_SAMPLE_DP))
        if not hi > lo:
            raise ValueError(f"case {scene.case!r}: field 'wall_sample_dp' = {[lo, hi]!r}: needs Y1 < Y2")
        return WallFunction(sample=(lo * dp, hi * dp))
    return WallFunction(reach=dp) if value == "spalding_layer" else WallFunction()


def mixing_viscosity_bound(scene):
    """An upper bound of the mixing length's eddy viscosity, m2/s (0 for the Smagorinsky length,
    whose (C_s dp)^2 |S| stays below the laminar viscosity's bound)."""
    if sps_length_of(scene) != "nikuradse":
        return 0.0
    return MIXING_NU_BOUND * scene.friction_velocity * scene.geometry.R


def threads_of(scene):
    """OpenMP threads per MPI rank (regime setting `threads`, default 1: the serial pair passes)."""
    value = scene.settings.get("threads", 1)
    if isinstance(value, bool) or not isinstance(value, int) or not 1 <= value <= MAX_THREADS:
        raise ValueError(f"case {scene.case!r}: field 'threads' = {value!r} is not an integer in 1-{MAX_THREADS}")
    return value


def scheme_of(scene):
    """The scene's SPH scheme (regime setting `scheme`, default `paper`)."""
    return setting_choice(scene, "scheme", "paper", SCHEMES)


def particle_reynolds(scene):
    """U dp / nu_w (nu_w the apparent wall viscosity), i.e. Re / (D/dp) for a Newtonian fluid.
    Off the lattice the particles' disorder velocity carries momentum across the pipe like an
    eddy viscosity, whose share grows with this number (README, "Measured: the paper's WCSPH")."""
    dp = 2 * scene.geometry.R / scene.resolution
    nu_w = scene.wall_shear_stress / wall_shear_rate(scene) / scene.rheology.rho
    return scene.U * dp / nu_w


def development_time(scene):
    """Time scale of the slowest transient, s: R^2 / nu_w laminar (nu_w the apparent wall
    viscosity), R / u_tau turbulent."""
    R, rho = scene.geometry.R, scene.rheology.rho
    if scene.turbulence is not None:
        return R / math.sqrt(scene.wall_shear_stress / rho)
    nu_w = scene.wall_shear_stress / wall_shear_rate(scene) / rho
    return R * R / nu_w


def lattice(numbers, wall_layout="cubic"):
    """Particle positions (n, 3) and types (1 fluid, 2 wall). Fluid on the cubic lattice, cell
    centres at (k + 1/2) dp, so no particle sits on the axis or on r = R. Walls on the same
    lattice (`cubic`, a staircase cylinder) or on rings at R + (j + 1/2) dp with
    round(2 pi r / dp) particles each (`rings`, a smooth cylinder; same axial planes)."""
    p = numbers
    outer = p.R + p.n_wall_layers * p.dp
    k = math.ceil(outer / p.dp)
    yz = (np.arange(-k, k) + 0.5) * p.dp
    x = (np.arange(p.n_axial) + 0.5) * p.dp
    X, Y, Z = np.meshgrid(x, yz, yz, indexing="ij")
    pos = np.c_[X.ravel(), Y.ravel(), Z.ravel()]
    r = np.hypot(pos[:, 1], pos[:, 2])
    keep = (r < p.R) if wall_layout == "rings" else (r <= outer)
    pos, r = pos[keep], r[keep]
    types = np.where(r < p.R, 1, 2)
    if wall_layout == "rings":
        ring = [np.c_[np.full(n, rr), 2 * np.pi * (np.arange(n) + 0.5) / n]
                for rr in p.R + (np.arange(p.n_wall_layers) + 0.5) * p.dp
                for n in [round(2 * np.pi * rr / p.dp)]]
        rt = np.vstack(ring)
        walls = np.vstack([np.c_[np.full(len(rt), xi), rt[:, 0] * np.sin(rt[:, 1]), rt[:, 0] * np.cos(rt[:, 1])]
                           for xi in x])
        pos, types = np.vstack([pos, walls]), np.append(types, np.full(len(walls), 2))
    return pos, types


def wall_layer_types(numbers, pos, types):
    """Types with each wall layer one dp deep as its own type 2, 3, ...: the plugin gives each
    wall type the wall-fluid cutoff 2h + its own longest ghost vector (2 x its depth), instead of
    the deepest layer's 2h + 7.7 dp for every wall particle."""
    depth = np.hypot(pos[:, 1], pos[:, 2]) - numbers.R
    layer = np.clip(np.floor(depth / numbers.dp), 0, numbers.n_wall_layers - 1).astype(int)
    return np.where(types == 1, 1, 2 + layer)


def box_half_width(numbers):
    """Half width of the box across the pipe: the wall ring plus one spacing."""
    return (math.ceil(numbers.R / numbers.dp + numbers.n_wall_layers) + 1) * numbers.dp


def jitter_fluid(numbers, pos, types, amplitude, seed):
    """Fluid positions displaced by a seeded normal offset of standard deviation amplitude dp
    per component, so the run starts off the perfect lattice (README, "Off-lattice start": a
    sheared lattice is a transient, and a steady test passed on it samples the lattice, not the
    long-run SPH state). A particle whose offset would put it at r >= R is
    drawn again (up to 20 times, then left at its lattice site); x wraps in the periodic
    section. Wall particles stay on their lattice."""
    if amplitude <= 0:
        return pos
    rng = np.random.default_rng(seed)
    pos = pos.copy()
    todo = np.flatnonzero(types == 1)
    base = pos[todo].copy()
    for _ in range(20):
        trial = base + rng.normal(0.0, amplitude * numbers.dp, base.shape)
        inside = np.hypot(trial[:, 1], trial[:, 2]) < numbers.R
        pos[todo[inside]] = trial[inside]
        todo, base = todo[~inside], base[~inside]
        if todo.size == 0:
            break
    pos[:, 0] = np.mod(pos[:, 0], numbers.length)
    return pos
