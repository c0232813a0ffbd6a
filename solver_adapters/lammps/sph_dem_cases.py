"""SPH-DEM scenes: SPH fluid particles and LAMMPS granular spheres coupled by the plugin's
`fix sph/dem/couple` (unresolved, locally averaged; solver_adapters/lammps/README.md).

`box` is the periodic verification scene (no walls): a fluid lattice, spheres at given points,
gravity on the spheres (less the buoyancy, which the fluid's hydrostatic pressure would give) and
an opposite body force on the fluid that carries the spheres' buoyant weight, so that the total
external force is zero and the box does not accelerate. The fluid particles carry the superficial
mass eps rho0 dp^3 of their start porosity (`porosity`, the same formula as the plugin), so the
start is at rest with P = 0. Every value in an input is a number formatted by `num` or a keyword
from a fixed set.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import integrate, interpolate, optimize

from solver_adapters.lammps.granular import contact_law
from solver_adapters.lammps.plugin import plugin_path
from solver_adapters.lammps.sph_cases import num, run_input

W3D = 21.0 / (16.0 * math.pi)
SERIES_NAME, DATA_NAME = "series.txt", "box.data"
# dump columns of the final state
DUMP_COLUMNS = ("id", "type", "x", "y", "z", "vx", "vy", "vz", "eps", "mass", "fcx", "fcy", "fcz", "esph", "rho")


@dataclass(frozen=True)
class Coupled:
    """Fluid, spheres and coupling of one scene (SI units)."""

    rho_f: float
    mu: float
    dp: float            # fluid particle spacing
    c0: float
    d: float             # sphere diameter
    rho_s: float
    hc: float            # coupling smoothing length (support 2 hc)
    g: float = 9.81      # along -z
    E: float = 4.0e5
    nu_p: float = 0.5
    e: float = 0.75
    mu_fric: float = 0.4
    self_correction: str = "suspension"     # the fix's suspension | own | no
    eps_min: float = 0.2

    @property
    def h(self) -> float:
        return math.sqrt(3.0) * self.dp

    @property
    def volume(self) -> float:
        return math.pi / 6.0 * self.d**3


def kernel(r, hc):
    """Wendland C2 in 3D with support 2 hc (the plugin's coupling kernel)."""
    q = np.asarray(r, dtype=float) / hc
    u = np.clip(1.0 - 0.5 * q, 0.0, None)
    return W3D / hc**3 * u**4 * (2.0 * q + 1.0)


def porosity(points, spheres, diameters, hc, box=None, eps_min=0.2, cylinder_R=None, wall="renormalise"):
    """eps = 1 - sum_p V_p W(r, hc) at points (minimum image in a periodic box of sides `box`),
    clamped at eps_min as the plugin does; with `cylinder_R` the plugin's `wall_correction` about
    the x axis: `renormalise` divides the sum by the kernel's part inside r < R, `mirror` adds
    each sphere within 2 hc inside the wall again at the radially mirrored distance 2 R - r
    beyond it, with its volume times (2 R - r) / r."""
    points = np.asarray(points, dtype=float)
    spheres = np.asarray(spheres, dtype=float).reshape(-1, 3)
    volumes = math.pi / 6.0 * np.broadcast_to(np.atleast_1d(diameters), len(spheres)) ** 3
    if cylinder_R is not None and wall == "mirror":
        r = np.hypot(spheres[:, 1], spheres[:, 2])
        near = (r > cylinder_R - 2.0 * hc) & (r < cylinder_R)
        k = (2.0 * cylinder_R - r[near]) / r[near]
        images = spheres[near] * np.c_[np.ones(len(k)), k, k]
        spheres, volumes = np.vstack([spheres, images]), np.r_[volumes, volumes[near] * k]
    solid = np.zeros(len(points))
    for s, v in zip(spheres, volumes):
        dx = points - s
        if box is not None:
            dx -= np.asarray(box) * np.round(dx / np.asarray(box))
        solid += v * kernel(np.linalg.norm(dx, axis=1), hc)
    if cylinder_R is not None and wall == "renormalise":
        solid /= kernel_inside_cylinder(np.hypot(points[:, 1], points[:, 2]), cylinder_R, hc)
    return np.maximum(1.0 - solid, eps_min)


def kernel_inside_cylinder(rho, R, hc):
    """The part of the coupling kernel's volume inside the cylinder of radius R, for kernels
    centred at distance rho from its axis (1 where the support 2 hc lies inside; a point beyond
    the wall gets the wall's value, as the plugin)."""
    rho = np.minimum(np.asarray(rho, dtype=float), R)
    spline = _inside_table(float(R), float(hc))
    return np.where(rho <= R - 2.0 * hc, 1.0, spline(np.maximum(rho, R - 2.0 * hc)))


@functools.lru_cache(maxsize=8)
def _inside_table(R, hc, n_table=128, n_quad=1000):
    """kernel_inside_cylinder as a cubic spline in rho from R - 2 hc to R. Independent of the
    plugin's quadrature: the kernel's spherical shells (midpoint rule), each shell's part inside
    from the mean over its axial angle of the inside fraction of the circle of radius
    r sin(theta) about the point (the fraction's square-root edges limit the rule to about 1e-5
    at n_quad 1000)."""
    table_rho = np.linspace(R - 2.0 * hc, R, n_table)
    r = (np.arange(n_quad) + 0.5) * 2.0 * hc / n_quad
    mu = (np.arange(n_quad) + 0.5) / n_quad                     # |cos theta| about the axis
    s = r[:, None] * np.sqrt(1.0 - mu[None, :] ** 2)
    shell = kernel(r, hc) * 4.0 * math.pi * r**2
    frac = np.empty(n_table)
    for k, q in enumerate(table_rho):
        c = (R * R - q * q - s * s) / (2.0 * q * s)
        frac[k] = np.sum(shell * (1.0 - np.arccos(np.clip(c, -1.0, 1.0)) / math.pi).mean(axis=1))
    return interpolate.CubicSpline(table_rho, frac / np.sum(shell))  # the rule's own normalisation


def timestep(c: Coupled, u_max: float, contacts: bool = True, drag_fraction: float = 0.1) -> tuple[float, dict]:
    """The smallest of the SPH bounds (acoustic CFL 0.2, viscous 0.125 h^2/nu), the drag
    relaxation drag_fraction tau_p (tau_p = (rho_s + rho_f/2) d^2 / (18 mu); the explicit drag is
    stable below 2 tau_p) and, where spheres can touch, 1/20 of the Hertz contact time at u_max
    (Johnson 1985); returns (dt, bounds)."""
    m = c.rho_s * c.volume
    m_star, r_star = m / 2, c.d / 4
    e_star = c.E / (2 * (1 - c.nu_p**2))
    v = max(u_max, 1e-3)
    t_hertz = 2.868 * (m_star**2 / (r_star * e_star**2 * v)) ** 0.2
    bounds = {"acoustic": 0.2 * c.h / (c.c0 + u_max),
              "viscous": 0.125 * c.h**2 * c.rho_f / c.mu,
              "drag": drag_fraction * (c.rho_s + 0.5 * c.rho_f) * c.d**2 / (18 * c.mu)}
    if contacts:
        bounds["contact"] = t_hertz / 20
    return min(bounds.values()), bounds


def write_box_points(c: Coupled, L, fluid_jitter=0.0, seed=1):
    """The fluid lattice of the box (n = L/dp per side, jittered by fluid_jitter dp), in id order."""
    n = int(round(L / c.dp))
    if abs(n * c.dp - L) > 1e-9 * L:
        raise ValueError(f"box side {L} is not a multiple of the fluid spacing {c.dp}")
    g = (np.arange(n) + 0.5) * c.dp
    pts = np.stack(np.meshgrid(g, g, g, indexing="ij"), axis=-1).reshape(-1, 3)
    if fluid_jitter:
        pts = (pts + np.random.default_rng(seed).normal(0, fluid_jitter * c.dp, pts.shape)) % L
    return pts


def write_box_data(path, c: Coupled, L, spheres, fluid_jitter=0.0, seed=1, true_density=None, pressure=None):
    """Data file, atom_style hybrid sph sphere: id type x y z rho esph cv diameter density.
    Type 1 the fluid lattice (n = L/dp per side), type 2 the spheres. Returns (n_fluid, eps).
    true_density(points) -> rho/rho_f per fluid particle sets a start density field (the
    superficial density eps rho it is written as); default 1. pressure(points): the start esph
    (EDAC's pressure); default 0."""
    pts = write_box_points(c, L, fluid_jitter, seed)
    spheres = np.asarray(spheres, dtype=float).reshape(-1, 3)
    eps = porosity(pts, spheres, [c.d] * len(spheres), c.hc, box=(L, L, L), eps_min=c.eps_min)
    m = eps * c.rho_f * c.dp**3
    rho = eps * c.rho_f * (1.0 if true_density is None else np.asarray(true_density(pts), dtype=float))
    rho = np.broadcast_to(rho, eps.shape)
    esph = np.broadcast_to(0.0 if pressure is None else np.asarray(pressure(pts), dtype=float), eps.shape)
    lines = ["LAMMPS data file: SPH-DEM periodic box", "",
             f"{len(pts) + len(spheres)} atoms", "2 atom types", "",
             f"0 {num(L)} xlo xhi", f"0 {num(L)} ylo yhi", f"0 {num(L)} zlo zhi", "",
             "Atoms # hybrid", ""]
    # a fluid particle is a point sphere: diameter 0 makes `density` its mass
    for i, (p, r, e, mi) in enumerate(zip(pts.tolist(), rho.tolist(), esph.tolist(), m.tolist()), start=1):
        lines.append(f"{i} 1 {p[0]!r} {p[1]!r} {p[2]!r} {r!r} {e!r} 0 0 {mi!r}")
    for k, p in enumerate(spheres.tolist(), start=len(pts) + 1):
        lines.append(f"{k} 2 {p[0]!r} {p[1]!r} {p[2]!r} {c.rho_f!r} 0 0 {c.d!r} {c.rho_s!r}")
    Path(path).write_text("\n".join(lines) + "\n")
    return len(pts), eps


def coupling_lines(c: Coupled, fluid_pair: str, solid_type: int, n_types: int) -> list[str]:
    """pair_style hybrid (sph/wendland among fluid and walls, granular among spheres), the
    porosity property and the coupling fix, which must precede every force-adding fix."""
    law = contact_law({"E": c.E, "e": c.e, "nu": c.nu_p, "mu": c.mu_fric})
    others = f"1*{solid_type - 1}" if solid_type > 2 else "1"
    return [f"pair_style hybrid {fluid_pair} granular",
            "pair_coeff * * sph/wendland", f"pair_coeff {solid_type} {solid_type} granular {law}",
            f"pair_coeff {others} {solid_type} none",
            # ghosts within 2 hc + skin of every sphere and fluid particle
            f"comm_modify vel yes cutoff {num(2.0 * c.hc + 0.3 * c.dp)}",
            f"neighbor {num(0.3 * c.dp)} bin", "neigh_modify every 1 delay 0 check yes one 10000 page 200000",
            f"fix couple all sph/dem/couple fluid fluid solid solid hc {num(c.hc)} rho_f {num(c.rho_f)} "
            f"eps_min {num(c.eps_min)} self_correction {correction(c)}"]


def correction(c: Coupled) -> str:
    if c.self_correction not in ("suspension", "own", "no"):
        raise ValueError(f"Coupled.self_correction must be suspension, own or no, got {c.self_correction!r}")
    return c.self_correction


def box(c: Coupled, L, spheres, steps, every=50, gravity=True, fluid_velocity=None, solid_velocity=None,
        fluid_jitter=0.0, seed=1, workdir: Path | None = None, mixture_buoyancy=False, dt=None,
        u_max=None, true_density=None, scheme="paper", pressure=None, bql=True, hold_volume=None) -> str:
    """A periodic box input (the data file is written into workdir); series.txt gets, every
    `every` steps: step, time, mean sphere velocity (x y z), mass-weighted mean fluid velocity
    (x y z), total momentum (x y z), sum of m|v|, min eps, max eps, clamped, the largest slip, the
    spheres the self-correction left uncorrected.

    `mixture_buoyancy` puts the mean mixture pressure gradient of a settling suspension, (1 - eps)
    (rho_s - rho_f) g, which a periodic box cannot hold, on the spheres as V_p times it (their
    weight times eps), the balance that Di Felice's drag and Richardson-Zaki refer to. `dt`
    overrides `timestep` at u_max (default 0.1 c0); true_density: write_box_data's start field.
    scheme `edac` runs the EDAC pair (its pressure, `pressure(points)`, the start field; 0 by
    default) with the porosity rate d_sph_deps; bql False leaves out its average-pressure
    correction, which is not antisymmetric (the pair then conserves momentum to round-off).
    hold_volume D: the paper scheme's integrator holds the fluid's mean true density at rho0 (1 + D).
    The final dump holds each atom's coupling force (the fix's per-atom output) as fcx fcy fcz,
    esph (EDAC's pressure) and rho (the superficial density eps rho)."""
    lib = str(plugin_path())
    if any(ch.isspace() or ch in "\"'$#&" for ch in lib):
        raise ValueError(f"plugin path {lib!r} must not contain blanks, quotes or $#&")
    Path(workdir).mkdir(parents=True, exist_ok=True)
    n_fluid, eps = write_box_data(Path(workdir) / DATA_NAME, c, L, spheres, fluid_jitter, seed, true_density,
                                  pressure)
    n_s = len(np.asarray(spheres).reshape(-1, 3))
    if dt is None:
        dt, _ = timestep(c, 0.1 * c.c0 if u_max is None else u_max, contacts=n_s > 1)
    if scheme not in ("paper", "edac"):
        raise ValueError(f"box scheme must be paper or edac, got {scheme!r}")
    pressure_words = (f"scheme edac bql {'yes' if bql else 'no'} mean_pressure pinned" if scheme == "edac"
                      else "delta 0.1 diffusion fourtakas")
    fluid_pair = (f"sph/wendland rho0 {num(c.rho_f)} c0 {num(c.c0)} dp {num(c.dp)} coefh 1.0 "
                  f"{pressure_words} viscosity newtonian {num(c.mu)} porosity yes")
    lines = [f"plugin load {lib}", "units si", "dimension 3", "atom_style hybrid sph sphere",
             "boundary p p p", "atom_modify map array", f"read_data {DATA_NAME}",
             "group fluid type 1", "group solid type 2",
             "fix eps all property/atom d_sph_eps ghost yes", "set group all d_sph_eps 1.0"]
    if scheme == "edac":
        lines += ["fix deps all property/atom d_sph_deps"]
    lines += coupling_lines(c, fluid_pair, 2, 2)
    if fluid_velocity is not None:
        lines += [f"velocity fluid create {num(fluid_velocity)} {int(seed)} mom yes dist gaussian"]
    if solid_velocity is not None:
        lines += [f"velocity solid create {num(solid_velocity)} {int(seed) + 1} mom yes dist gaussian"]
    if hold_volume is not None and scheme != "paper":
        raise ValueError("hold_volume is the paper scheme's (EDAC's density is a summation)")
    lines += ["fix integrate fluid sph/wendland/integrate" + (" predict" if scheme == "edac" else "")
              + ("" if hold_volume is None else f" hold_volume {num(hold_volume)}"), "fix move solid nve/sphere"]
    if gravity:
        # buoyant weight on the spheres; the fluid carries the opposite total force
        share = 1.0 - n_s * c.volume / L**3 if mixture_buoyancy else 1.0
        g_s = share * c.g * (1.0 - c.rho_f / c.rho_s)
        weight = share * n_s * (c.rho_s - c.rho_f) * c.volume * c.g
        m_fluid = float(np.sum(eps) * c.rho_f * c.dp**3)
        lines += [f"fix weight solid gravity {num(g_s)} vector 0 0 -1",
                  f"fix carry fluid gravity {num(weight / m_fluid)} vector 0 0 1"]
    lines += [
        "compute vs solid reduce ave vx vy vz",
        "variable px atom mass*vx", "variable py atom mass*vy", "variable pz atom mass*vz",
        "variable pa atom mass*sqrt(vx*vx+vy*vy+vz*vz)", "variable ma atom mass",
        "compute pf fluid reduce sum v_px v_py v_pz", "compute mf fluid reduce sum v_ma",
        "compute ptot all reduce sum v_px v_py v_pz v_pa",
        "variable t equal time",
        *(f"variable vs{k} equal c_vs[{i}]" for i, k in enumerate("xyz", start=1)),
        *(f"variable uf{k} equal c_pf[{i}]/c_mf" for i, k in enumerate("xyz", start=1)),
        *(f"variable p{i} equal c_ptot[{i}]" for i in range(1, 5)),
        *(f"variable f{i} equal f_couple[{i}]" for i in (1, 2, 3, 7, 8)),
        f"timestep {num(dt)}",
        "thermo_style custom step time c_vs[3] f_couple[1] f_couple[7]", "thermo_modify flush yes",
        f"thermo {max(1, int(steps) // 10)}",
        f"fix series all print {int(every)} \"$(step) ${{t}} ${{vsx}} ${{vsy}} ${{vsz}} ${{ufx}} ${{ufy}} "
        f"${{ufz}} ${{p1}} ${{p2}} ${{p3}} ${{p4}} ${{f1}} ${{f2}} ${{f3}} ${{f7}} ${{f8}}\" file {SERIES_NAME} screen no",
        "compute epsa all property/atom d_sph_eps", "compute esph all property/atom esph",
        "compute rhoa all property/atom rho",
        f"run {int(steps)}",
        "write_dump all custom final.dump id type x y z vx vy vz c_epsa mass f_couple[1] f_couple[2] f_couple[3] c_esph "
        "c_rhoa modify sort id format float %.17g",
    ]
    return "\n".join(lines) + "\n"


def read_series(path) -> dict:
    names = ("step", "t", "vsx", "vsy", "vsz", "ufx", "ufy", "ufz", "px", "py", "pz", "pabs",
             "eps_min", "eps_max", "clamped", "slip_max", "uncorrected")
    data = np.loadtxt(path, ndmin=2, comments="#")
    return {k: data[:, i] for i, k in enumerate(names)}


def read_final(path) -> dict:
    lines = Path(path).read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    data = np.loadtxt(lines[start:], ndmin=2)
    return {k: data[:, i] for i, k in enumerate(DUMP_COLUMNS)}


def run_box(text: str, workdir: Path, nprocs: int = 1, budget_s: float = 300.0) -> dict:
    """Run a `box` input; returns the final dump columns, `series` (read_series, None for a run of
    no steps), wall_s and log."""
    out = run_input(text, workdir, nprocs=nprocs, budget_s=budget_s, reader=read_final)
    series = Path(workdir) / SERIES_NAME
    return out | {"series": read_series(series) if series.exists() and series.stat().st_size else None}


# --------------------------------------------------------------------------- references


def difelice_drag(slip, eps, d, rho, mu):
    """|f_d| of Di Felice (1994) at slip speed |w| (Yang et al. 2024 eq. 21-24, u_sup = eps w)."""
    us = eps * slip
    re = max(rho * d * us / mu, 1e-300)
    chi = 3.7 - 0.65 * math.exp(-0.5 * (1.5 - math.log10(re)) ** 2)
    root = 0.63 * math.sqrt(us) + 4.8 * math.sqrt(mu / (rho * d))
    return math.pi / 8 * d * d * rho * root**2 * eps ** (-chi) * eps * slip


def terminal_velocity(c: Coupled, eps: float = 1.0) -> float:
    """Slip at which the Di Felice drag carries the buoyant weight."""
    weight = (c.rho_s - c.rho_f) * c.volume * c.g
    return optimize.brentq(lambda u: difelice_drag(u, eps, c.d, c.rho_f, c.mu) - weight, 1e-12, 1e3,
                           xtol=1e-15, rtol=1e-13)


def viscosity_for(re_p: float, d: float, rho_f: float, rho_s: float, g: float = 9.81) -> float:
    """The viscosity at which a lone sphere settles (Di Felice) at Re_p = rho_f U d / mu."""
    weight = (rho_s - rho_f) * math.pi / 6 * d**3 * g

    def excess(log_mu):
        mu = math.exp(log_mu)
        return difelice_drag(re_p * mu / (rho_f * d), 1.0, d, rho_f, mu) - weight

    return math.exp(optimize.brentq(excess, math.log(1e-8), math.log(1e4), xtol=1e-14))


def hasimoto(phi: float) -> float:
    """Hasimoto (1959) Stokes settling factor of a simple cubic array at solid fraction phi."""
    return 1.0 - 1.7601 * phi ** (1 / 3) + phi


def kernel_transform(k):
    """Fourier transform of the unit-hc kernel, int W1(r) sin(kr)/(kr) 4 pi r^2 dr."""
    r = np.linspace(0.0, 2.0, 2001)
    k = np.atleast_1d(np.asarray(k, dtype=float))
    return integrate.simpson(kernel(r, 1.0) * np.sinc(np.outer(k, r) / np.pi) * 4 * np.pi * r**2, x=r, axis=-1)


def oseen_angular(k, re_h):
    """int_{-1}^{1} (1 - c^2) / (k^2 + c^2 Re_h^2) dc by quadrature (the plugin uses its closed form)."""
    c = np.linspace(-1.0, 1.0, 2001)
    k = np.atleast_1d(np.asarray(k, dtype=float))[:, None]
    return integrate.simpson((1 - c**2) / (k**2 + (c * re_h) ** 2), x=c, axis=-1)


@functools.cache
def _log_k_grid():
    k = np.exp(np.linspace(math.log(1e-8), math.log(100.0), 4001))
    return k, kernel_transform(k) ** 2 * k**3


def self_interaction() -> float:
    """kappa = int int W(x) W(y) / |x - y| dx dy at hc = 1, in Fourier space (2/pi) int What^2 dk."""
    k, w2k3 = _log_k_grid()
    return float(2 / math.pi * integrate.simpson(w2k3 / k**2, x=np.log(k)))


@functools.lru_cache(maxsize=4096)
def oseen_factor(re_h: float) -> float:
    """phi(Re_h): the W-weighted mean Oseen disturbance of a force spread as W(y, hc) in a stream
    at Re_h = U hc / nu over its Stokes value, by quadrature independent of the plugin's."""
    k, w2 = _log_k_grid()
    t = np.log(k)
    return float(integrate.simpson(w2 * oseen_angular(k, re_h), x=t) / integrate.simpson(w2 * 4 / (3 * k**2), x=t))


def py_structure(q, eta: float):
    """Percus-Yevick hard-sphere structure factor at q = k d and volume fraction eta, from the
    direct correlation c(x) = -l1 - 6 eta l2 x - (eta/2) l1 x^3 (x = r/d < 1) by quadrature
    (the plugin uses the closed form of the same integral)."""
    l1 = (1 + 2 * eta) ** 2 / (1 - eta) ** 4
    l2 = -((1 + eta / 2) ** 2) / (1 - eta) ** 4
    x = np.linspace(0.0, 1.0, 801)
    c = -l1 - 6 * eta * l2 * x - 0.5 * eta * l1 * x**3
    q = np.atleast_1d(np.asarray(q, dtype=float))
    nc = 24 * eta * integrate.simpson(c * x**2 * np.sinc(np.outer(q, x) / np.pi), x=x, axis=-1)
    return 1.0 / (1.0 - nc)


def suspension_factor(solid: float, d_over_hc: float, re_h: float = 0.0) -> float:
    """u_S / u0: the mean disturbance of a sphere and its Percus-Yevick neighbours at solid
    fraction `solid` over the lone sphere's Stokes one (the fix's `suspension`), by quadrature
    independent of the plugin's."""
    k, w2 = _log_k_grid()
    t = np.log(k)
    g = oseen_angular(k, re_h) if re_h > 0 else 4 / (3 * k**2)
    return float(integrate.simpson(w2 * py_structure(k * d_over_hc, solid) * g, x=t)
                 / integrate.simpson(w2 * 4 / (3 * k**2), x=t))


def kernel_second_moment() -> float:
    """int r^2 W1 dV of the unit-hc kernel (W * W has twice it)."""
    return float(integrate.quad(lambda r: r**4 * 4 * math.pi * kernel(r, 1.0), 0.0, 2.0, epsabs=1e-14)[0])


def periodic_oseen_settling(c: Coupled, L: float, n_max: int = 24) -> float:
    """Settling speed, relative to the mean fluid, of one sphere per periodic box of side L in the
    model's linear theory: the Di Felice terminal slip plus the Oseen lattice sum of the other
    images' disturbance (sum over k = 2 pi n / L != 0 of What(k hc)^2 (1 - k_z^2/k^2) mu k^2 /
    (mu^2 k^4 + rho^2 U^2 k_z^2) / L^3 minus its free-space integral, which the self correction
    removes). In the Stokes limit this is Hasimoto's 1 - 1.7601 phi^(1/3)."""
    u_t = terminal_velocity(c)
    weight = (c.rho_s - c.rho_f) * c.volume * c.g
    n = np.arange(-n_max, n_max + 1)
    kx, ky, kz = np.meshgrid(n, n, n, indexing="ij")
    kv = 2 * math.pi / L * np.stack([kx.ravel(), ky.ravel(), kz.ravel()])
    k2 = np.sum(kv**2, axis=0)
    keep = k2 > 0
    kv, k2 = kv[:, keep], k2[keep]
    kk = np.sqrt(k2)
    wk = np.interp(kk * c.hc, *_transform_table())

    def mobility_excess(u):
        re_h = c.rho_f * u * c.hc / c.mu
        lattice = np.sum(wk**2 * (1 - kv[2] ** 2 / k2) * c.mu * k2
                         / (c.mu**2 * k2**2 + (c.rho_f * u * kv[2]) ** 2)) / L**3
        free = self_interaction() * oseen_factor(re_h) / (6 * math.pi * c.mu * c.hc)
        return lattice - free

    return optimize.brentq(lambda u: u - u_t - mobility_excess(u) * weight, 0.2 * u_t, 2 * u_t, xtol=1e-12 * u_t)


@functools.cache
def _transform_table():
    k = np.linspace(0.0, 60.0, 6001)
    return k, kernel_transform(k)


def random_spheres(n: int, d: float, L: float, seed: int = 1, attempts: int = 200000,
                   disc_R: float | None = None) -> np.ndarray:
    """n non-overlapping sphere centres (gap >= 1e-3 d, minimum image) in a periodic cube of side L
    by random sequential addition; raises if the attempts run out (RSA jams near 38 %). With
    `disc_R` the centres lie in the cylinder of that radius along x through the box's centre."""
    rng = np.random.default_rng(seed)
    pts = np.empty((0, 3))
    for _ in range(attempts):
        if len(pts) == n:
            return pts
        p = rng.uniform(0.0, L, 3)
        if disc_R is not None and math.hypot(p[1] - L / 2, p[2] - L / 2) >= disc_R:
            continue
        dx = pts - p
        dx -= L * np.round(dx / L)
        if not len(pts) or np.min(np.sum(dx * dx, axis=1)) >= (1.001 * d) ** 2:
            pts = np.vstack([pts, p])
    raise ValueError(f"random_spheres: {n} spheres of d {d} do not fit a box of {L} in {attempts} attempts")


def richardson_zaki_n(re_p: float) -> float:
    """Richardson & Zaki (1954) exponent for d/D -> 0 (the data Di Felice's chi was fitted to)."""
    if re_p < 0.2:
        return 4.65
    if re_p < 1.0:
        return 4.35 * re_p**-0.03
    if re_p < 500.0:
        return 4.45 * re_p**-0.1
    return 2.39


def garside_n(re_p: float) -> float:
    """Garside & Al-Dibouni (1977): (5.1 - n) / (n - 2.7) = 0.1 Re_p^0.9."""
    a = 0.1 * re_p**0.9
    return (5.1 + 2.7 * a) / (1.0 + a)
