"""Small LAMMPS SPH scenes for verification and benchmarking of the sph/wendland plugin.

Each scene function returns the text of a LAMMPS input that loads the plugin explicitly, builds
particles on a lattice (fluid type 1, wall type 2), runs, and writes `final.dump` (sorted by id:
id type x y z vx vy vz rho pressure mu_eff shear_rate shepard). Every value written into an input
is a number formatted here or a keyword checked against a fixed set, never free text.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np

from pipebench.runner import run_logged
from solver_adapters.lammps.plugin import plugin_path
from solver_adapters.lammps.run import lammps_env

DUMP_COLUMNS = ("id", "type", "x", "y", "z", "vx", "vy", "vz", "fx", "fy", "fz",
                "rho", "pressure", "mu_eff", "shear_rate", "shepard", "drho")
DIFFUSIONS = ("none", "molteni", "fourtakas")
WALLS = ("dbc", "mdbc")
ATOM_STYLES = ("sph", "hybrid sph sphere")
SCHEMES = ("wcsph", "edac", "deltaplus")
SHIFT_ALE_FORMS = ("gradient", "conservative", "none")
INTEGRATORS = ("half", "predict")


@dataclass(frozen=True)
class SPHFluid:
    """Fluid and numerical parameters of one run (SI or any consistent units)."""

    rho0: float
    c0: float
    dp: float
    mu: float = 0.0                        # Newtonian dynamic viscosity, ignored when hbp is set
    hbp: tuple[float, ...] | None = None   # (K, n, tau_y, m, mu_max)
    coefh: float = 1.0
    delta: float = 0.1
    diffusion: str = "fourtakas"
    wall: str = "mdbc"
    sps: bool = False
    gravity: tuple[float, float, float] = (0.0, 0.0, 0.0)
    atom_style: str = "sph"
    scheme: str = "wcsph"
    # edac_alpha, background, bql, mean pressure held at zero (closed or periodic domains)
    edac: tuple[float, float, bool, bool] = (0.5, 1.0, True, True)
    # deltaplus: shift_velocity (the flow's largest velocity), shift_factor, shift_cap, shift_ale
    deltaplus: tuple[float, float, float, str] = (1.0, 1.0, 0.5, "gradient")
    integrator: str = "half"  # fix sph/wendland/integrate: half-step or predicted density
    threads: int = 1  # OpenMP threads of the pair passes (pair keyword `threads`, 1: not written)

    def h(self, dim: int) -> float:
        return self.coefh * math.sqrt(dim) * self.dp

    def mu_max(self) -> float:
        return self.hbp[4] if self.hbp else self.mu


def num(value: float) -> str:
    """A finite number as LAMMPS input text."""
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"non-finite value {value!r} in a LAMMPS input")
    return repr(value)


def pair_style(fluid: SPHFluid, wall_types: int = 1) -> str:
    if fluid.diffusion not in DIFFUSIONS or fluid.wall not in WALLS or fluid.scheme not in SCHEMES:
        raise ValueError(f"diffusion {fluid.diffusion!r} / wall {fluid.wall!r} / scheme {fluid.scheme!r} "
                         f"not in {DIFFUSIONS} / {WALLS} / {SCHEMES}")
    visc = ("viscosity hbp " + " ".join(num(v) for v in fluid.hbp) if fluid.hbp
            else f"viscosity newtonian {num(fluid.mu)}")
    g = " ".join(num(v) for v in fluid.gravity)
    return (f"pair_style sph/wendland rho0 {num(fluid.rho0)} c0 {num(fluid.c0)} dp {num(fluid.dp)} "
            f"coefh {num(fluid.coefh)} delta {num(fluid.delta)} diffusion {fluid.diffusion} "
            f"gravity {g} {visc} sps {'yes' if fluid.sps else 'no'} shear_rate yes shepard yes "
            f"wall {fluid.wall} " + " ".join(f"wall_type {t}" for t in range(2, 2 + int(wall_types)))
            + scheme_keywords(fluid) + (f" threads {int(fluid.threads)}" if fluid.threads != 1 else ""))


def scheme_keywords(fluid: SPHFluid) -> str:
    """The scheme edac or deltaplus keywords, or nothing for the paper's WCSPH (inputs unchanged
    there)."""
    if fluid.scheme == "deltaplus":
        u, factor, cap, ale = fluid.deltaplus
        if ale not in SHIFT_ALE_FORMS:
            raise ValueError(f"shift_ale {ale!r} not in {SHIFT_ALE_FORMS}")
        return (f" scheme deltaplus shift_velocity {num(u)} shift_factor {num(factor)} shift_cap {num(cap)}"
                f" shift_ale {ale}")
    if fluid.scheme != "edac":
        return ""
    alpha, background, bql, zero_mean = fluid.edac
    return (f" scheme edac edac_alpha {num(alpha)} background {num(background)} bql {'yes' if bql else 'no'}"
            f" mean_pressure {'zero' if zero_mean else 'free'}")


def timestep(fluid: SPHFluid, dim: int, u_max: float = 0.0, g: float = 0.0) -> float:
    """CFL 0.2 on sound speed plus flow speed, 0.125 h^2/nu_max, 0.25 sqrt(h/g)."""
    h = fluid.h(dim)
    bounds = [0.2 * h / (fluid.c0 + u_max)]
    if fluid.mu_max() > 0:
        bounds.append(0.125 * h * h * fluid.rho0 / fluid.mu_max())
    if g > 0:
        bounds.append(0.25 * math.sqrt(h / g))
    return min(bounds)


def _header(fluid: SPHFluid, dim: int, boundary: str, box: tuple[float, ...],
            wall_types: int = 1) -> list[str]:
    if fluid.atom_style not in ATOM_STYLES or boundary not in ("p f p", "f f p", "p p p", "p f f"):
        raise ValueError(f"atom style {fluid.atom_style!r} or boundary {boundary!r} not supported")
    lib = str(plugin_path())
    if any(c.isspace() or c in "\"'$#&" for c in lib):
        raise ValueError(f"plugin path {lib!r} must not contain blanks, quotes or $#&")
    dp = fluid.dp
    zlo, zhi = (-0.5 * dp, 0.5 * dp) if dim == 2 else box[4:6]
    lines = [f"plugin load {lib}", "units si", f"dimension {dim}", f"atom_style {fluid.atom_style}",
             f"boundary {boundary}", "atom_modify map array", "comm_modify vel yes",
             f"lattice {'sq' if dim == 2 else 'sc'} {num(dp)} origin 0.5 0.5 {'0.0' if dim == 2 else '0.5'}",
             f"region box block {' '.join(num(v) for v in box[:4])} {num(zlo)} {num(zhi)} units box",
             f"create_box {1 + int(wall_types)} box"]
    return lines


def _particles(fluid: SPHFluid, dim: int, rho_expr: str, wall_types: int = 1) -> list[str]:
    m = fluid.rho0 * fluid.dp ** dim
    lines = ["group fluid type 1", f"group wall type 2:{1 + int(wall_types)}",
             f"mass * {num(m)}",
             f"variable rhoinit atom {rho_expr}", "set group all sph/rho v_rhoinit",
             "fix mdbc all property/atom d_mdbc_gx d_mdbc_gy d_mdbc_gz ghost yes"]
    if fluid.atom_style != "sph":
        # hybrid with sphere: per-atom mass, consistent with the initial density (a
        # compressed particle carries more mass), which removes the start-up mismatch
        # between particle density and m / dp^dim under hydrostatic pressure
        lines += [f"variable minit atom v_rhoinit*{num(fluid.dp ** dim)}", "set group all mass v_minit",
                  f"set group all diameter {num(fluid.dp)}"]
    return lines


def _run(fluid: SPHFluid, integrate: bool = True, wall_types: int = 1) -> list[str]:
    """Pair style, neighbour settings and the integrators (DBC walls: density only)."""
    lines = [pair_style(fluid, wall_types), "pair_coeff * *",
             f"neighbor {num(0.2 * fluid.dp)} bin",
             # mDBC wall-fluid pairs reach 2h beyond the ghost node: long lists for walls
             "neigh_modify every 1 delay 0 check yes one 10000 page 200000"]
    if integrate:
        if fluid.integrator not in INTEGRATORS:
            raise ValueError(f"integrator {fluid.integrator!r} not in {INTEGRATORS}")
        lines.append("fix integrate fluid sph/wendland/integrate" + (" predict" if fluid.integrator == "predict" else ""))
        if fluid.wall == "dbc":
            lines.append("fix integrate_walls wall sph/wendland/integrate density_only")
    return lines


FINAL_DUMP = ("write_dump all custom final.dump id type x y z vx vy vz fx fy fz "
              + " ".join(f"c_out[{k}]" for k in range(1, 6)) + " c_drho modify sort id format float %.17g")


def _finish(dim: int, dt: float, steps: int, thermo: int) -> list[str]:
    lines = [] if dim == 3 else ["fix twod all enforce2d"]
    return lines + [f"timestep {num(dt)}", "compute out all sph/wendland/atom",
                    "compute drho all property/atom drho",
                    "compute vmax fluid reduce max vx vy", "thermo_style custom step time c_vmax[1] c_vmax[2]",
                    f"thermo {int(thermo)}", f"run {int(steps)}", FINAL_DUMP]


def channel(fluid: SPHFluid, n_across: int, n_long: int, steps: int, body_force: float = 0.0,
            wall_speed: float = 0.0, init: str = "rest", dt: float | None = None) -> str:
    """2D channel 0 < y < H = n_across dp, periodic in x, enough wall layers to fill 2h.

    body_force (acceleration along x) drives Poiseuille flow; wall_speed moves the top wall
    along x (Couette / simple shear). init: "rest", "parabola" (Newtonian Poiseuille profile),
    "bingham" (Bingham plug profile for hbp (K, 1, tau_y, ...)) or "linear" (Couette).
    """
    dp, dim = fluid.dp, 2
    nw = math.ceil(2 * fluid.h(dim) / dp)
    H, L = n_across * dp, n_long * dp
    lines = _header(fluid, dim, "p f p", (0.0, L, -(nw + 1) * dp, H + (nw + 1) * dp))
    lines += [f"variable H equal {num(H)}",
              f"region fluid block 0 {num(L)} 0 {num(H)} INF INF units box",
              f"region wall_bottom block 0 {num(L)} {num(-nw * dp)} 0 INF INF units box",
              f"region wall_top block 0 {num(L)} {num(H)} {num(H + nw * dp)} INF INF units box",
              "create_atoms 1 region fluid", "create_atoms 2 region wall_bottom",
              "create_atoms 2 region wall_top", "group top region wall_top"]
    lines += _particles(fluid, dim, num(fluid.rho0))
    # mDBC ghost node: mirror of the wall particle across the wall line y = 0 or y = H
    lines += ["variable gy atom (y<0)*(-2*y)+(y>v_H)*(2*(v_H-y))", "set group wall d_mdbc_gy v_gy"]
    u_expr = _initial_velocity(fluid, init, H, body_force, wall_speed)
    if u_expr:
        lines += [f"variable u0 atom {u_expr}", "velocity fluid set v_u0 0 0 units box"]
    lines += _run(fluid)
    if body_force:
        lines.append(f"fix drive fluid gravity {num(body_force)} vector 1 0 0")
    if wall_speed:
        lines += [f"velocity top set {num(wall_speed)} 0 0 units box",
                  f"fix slide top move linear {num(wall_speed)} 0 0 units box"]
    nu = fluid.mu_max() / fluid.rho0
    u_est = max(abs(wall_speed), body_force * H * H / (8 * nu) if nu > 0 else 0.0)
    dt = dt or timestep(fluid, dim, u_est)
    return "\n".join(lines + _finish(dim, dt, steps, max(1, steps // 10))) + "\n"


def standing_wave(fluid: SPHFluid, n_long: int, amplitude: float, steps: int, every: int) -> str:
    """2D periodic box n_long x 4 dp at rest density, u = amplitude sin(2 pi x / L) at the start,
    no walls; the log's thermo column c_amp is the mode's amplitude (2/N) sum u sin(2 pi x / L)."""
    dp, dim = fluid.dp, 2
    L = n_long * dp
    lines = _header(fluid, dim, "p p p", (0.0, L, 0.0, 4 * dp))
    lines += ["create_atoms 1 box"] + _particles(fluid, dim, num(fluid.rho0))
    k = 2 * math.pi / L
    lines += [f"variable u0 atom {num(amplitude)}*sin({num(k)}*x)", "velocity fluid set v_u0 0 0 units box"]
    lines += _run(fluid)
    lines += ["fix twod all enforce2d", f"timestep {num(timestep(fluid, dim, amplitude))}",
              f"variable mode atom vx*sin({num(k)}*x)", "compute proj fluid reduce ave v_mode",
              "variable amp equal 2*c_proj", "thermo_style custom step time v_amp", "thermo_modify format float %.12g",
              "compute out all sph/wendland/atom", "compute drho all property/atom drho",
              f"thermo {int(every)}", f"run {int(steps)}", FINAL_DUMP]
    return "\n".join(lines) + "\n"


def _initial_velocity(fluid: SPHFluid, init: str, H: float, body_force: float, wall_speed: float) -> str:
    """LAMMPS atom-variable expression (numbers only) for the initial u(y), or ""."""
    if init == "rest":
        return ""
    if init == "linear":
        return f"{num(wall_speed)}*y/v_H"
    if init == "parabola":
        return f"{num(body_force * fluid.rho0 / (2 * fluid.mu))}*y*(v_H-y)"
    if init == "bingham":
        K, _, tau_y = fluid.hbp[:3]
        half, yp, rg = H / 2, tau_y / (fluid.rho0 * body_force), fluid.rho0 * body_force
        u_plug = (rg * (half ** 2 - yp ** 2) / 2 - tau_y * (half - yp)) / K
        s = f"abs(y-{num(half)})"
        sheared = f"({num(rg / (2 * K))}*({num(half ** 2)}-{s}^2)-{num(tau_y / K)}*({num(half)}-{s}))"
        return f"({s}>{num(yp)})*{sheared}+({s}<={num(yp)})*{num(u_plug)}"
    raise ValueError(f"init {init!r} is not rest, linear, parabola or bingham")


def pipe(fluid: SPHFluid, n_radius: int, n_long: int, steps: int, body_force: float,
         jitter: float = 0.0) -> str:
    """3D pipe of radius R = n_radius dp along x, periodic in x, driven by body_force along x.

    Lattice particles with r < R are fluid, R <= r < R + 2h walls; each wall particle's mDBC
    ghost node is its mirror image across the cylinder r = R along the radial direction.
    Starts from the Newtonian Poiseuille profile; jitter > 0 displaces each fluid particle from
    the lattice by up to jitter dp along each axis (uniform, fixed seed).
    """
    dp, dim = fluid.dp, 3
    R, L = n_radius * dp, n_long * dp
    outer = R + 2 * fluid.h(dim)    # a wall 2h thick fills every fluid particle's kernel
    half = outer + dp
    # one atom type per wall layer one dp deep: a layer's wall-fluid cutoff is 2h plus its own
    # ghost-node distance, which halves the neighbour lists of a single wall type
    layers = math.ceil(2 * fluid.h(dim) / dp)
    lines = _header(fluid, dim, "p f f", (0.0, L, -half, half, -half, half), wall_types=layers)
    lines += [f"variable R equal {num(R)}",
              f"region fluid cylinder x 0 0 {num(R)} INF INF units box",
              "create_atoms 1 region fluid"]
    for k in range(layers):
        r_in, r_out = R + k * dp, min(R + (k + 1) * dp, outer)
        lines += [f"region out{k} cylinder x 0 0 {num(r_out)} INF INF units box",
                  f"region in{k} cylinder x 0 0 {num(r_in)} INF INF side out units box",
                  f"region layer{k} intersect 2 out{k} in{k}",
                  f"create_atoms {2 + k} region layer{k}"]
    lines += _particles(fluid, dim, num(fluid.rho0), wall_types=layers)
    lines += ["variable r atom sqrt(y*y+z*z)",
              "variable gy atom -2*(v_r-v_R)*y/v_r", "variable gz atom -2*(v_r-v_R)*z/v_r",
              "set group wall d_mdbc_gy v_gy", "set group wall d_mdbc_gz v_gz"]
    nu = fluid.mu / fluid.rho0
    lines += [f"variable u0 atom {num(body_force / (4 * nu))}*(v_R*v_R-y*y-z*z)",
              "velocity fluid set v_u0 0 0 units box"]
    if jitter > 0:
        j = num(jitter * dp)
        lines.append(f"displace_atoms fluid random {j} {j} {j} 4711 units box")
    lines += _run(fluid, wall_types=layers)
    lines.append(f"fix drive fluid gravity {num(body_force)} vector 1 0 0")
    dt = timestep(fluid, dim, body_force * R * R / (4 * nu))
    return "\n".join(lines + _finish(dim, dt, steps, max(1, steps // 10))) + "\n"


def tank(fluid: SPHFluid, n_wide: int, n_deep: int, steps: int, g: float) -> str:
    """2D tank of water at rest under gravity -y: width n_wide dp, depth n_deep dp."""
    dp, dim = fluid.dp, 2
    nw = math.ceil(2 * fluid.h(dim) / dp)
    W, H = n_wide * dp, n_deep * dp
    top = H + 4 * dp
    lines = _header(fluid, dim, "f f p", (-(nw + 1) * dp, W + (nw + 1) * dp, -(nw + 1) * dp, top + dp))
    lines += [f"variable W equal {num(W)}",
              f"region fluid block 0 {num(W)} 0 {num(H)} INF INF units box",
              f"region wall_left block {num(-nw * dp)} 0 {num(-nw * dp)} {num(top)} INF INF units box",
              f"region wall_right block {num(W)} {num(W + nw * dp)} {num(-nw * dp)} {num(top)} INF INF units box",
              f"region wall_bottom block 0 {num(W)} {num(-nw * dp)} 0 INF INF units box",
              "create_atoms 1 region fluid", "create_atoms 2 region wall_left",
              "create_atoms 2 region wall_right", "create_atoms 2 region wall_bottom"]
    B = fluid.c0 ** 2 * fluid.rho0 / 7.0
    # hydrostatic start, the Tait EOS inverted: rho = rho0 (1 + rho0 g depth / B)^(1/7)
    rho_expr = f"{num(fluid.rho0)}*(1+{num(fluid.rho0 * g / B)}*(({num(H)}-y)>0)*({num(H)}-y))^(1/7)"
    lines += _particles(fluid, dim, rho_expr)
    lines += ["variable gx atom (x<0)*(-2*x)+(x>v_W)*(2*(v_W-x))", "variable gy atom (y<0)*(-2*y)",
              "set group wall d_mdbc_gx v_gx", "set group wall d_mdbc_gy v_gy"]
    fluid_g = replace(fluid, gravity=(0.0, -g, 0.0))
    lines += _run(fluid_g)
    lines.append(f"fix gravity fluid gravity {num(g)} vector 0 -1 0")
    dt = timestep(fluid, dim, 0.0, g)
    return "\n".join(lines + _finish(dim, dt, steps, max(1, steps // 10))) + "\n"


def lattice(fluid: SPHFluid, dim: int, n: int) -> str:
    """Periodic lattice of n^dim fluid particles at rest, evaluated once (run 0)."""
    L = n * fluid.dp
    lines = _header(fluid, dim, "p p p", (0.0, L, 0.0, L, 0.0, L))
    lines += ["create_atoms 1 box"]
    lines += _particles(fluid, dim, num(fluid.rho0))
    lines += _run(fluid, integrate=False)
    return "\n".join(lines + _finish(dim, 1e-9, 0, 1)) + "\n"


def kernel_table(fluid: SPHFluid, dim: int, npoints: int) -> str:
    """A lattice input that also writes the C++ kernel with pair_write to kernel.table:
    energy column W(r), force column -dW/dr, at r = 2h k / npoints, k = 1..npoints."""
    outer = 2 * fluid.h(dim)
    return lattice(fluid, dim, 6) + (f"pair_write 1 1 {int(npoints)} r {num(outer / npoints)} {num(outer)} "
                                     "kernel.table KERNEL\n")


def particles(fluid: SPHFluid, dim: int, points, rhos, box: float) -> str:
    """Fluid particles at given points and densities in a periodic box of side box (run 0)."""
    lines = _header(fluid, dim, "p p p", (-box / 2, box / 2, -box / 2, box / 2, -box / 2, box / 2))
    for p in points:
        z = 0.0 if dim == 2 else p[2]
        lines.append(f"create_atoms 1 single {num(p[0])} {num(p[1])} {num(z)} units box")
    lines += _particles(fluid, dim, num(fluid.rho0))
    lines += [f"set atom {k + 1} sph/rho {num(r)}" for k, r in enumerate(rhos)]
    lines += _run(fluid, integrate=False)
    return "\n".join(lines + _finish(dim, 1e-9, 0, 1)) + "\n"


def venv_bin(name: str) -> Path:
    return Path(sys.prefix) / "bin" / name


def run_input(text: str, workdir: Path, nprocs: int = 1, budget_s: float = 300.0, reader=None) -> dict:
    """Run an input with the wheel's lmp (under mpiexec for nprocs > 1) and read final.dump.

    Returns the dump columns as arrays (`reader`, default read_dump) plus `wall_s` and `log`.
    """
    workdir = Path(workdir)
    workdir.mkdir(parents=True, exist_ok=True)
    (workdir / "in.lmp").write_text(text)
    argv = [str(venv_bin("lmp")), "-in", "in.lmp", "-log", "log.lammps", "-screen", "none"]
    if nprocs > 1:
        argv = [str(venv_bin("mpiexec")), "-n", str(int(nprocs))] + argv
    env = lammps_env()  # an overlay on this process's environment
    outcome = run_logged(argv, workdir, workdir / "run.log", budget_s, env=env)
    log = (workdir / "log.lammps").read_text() if (workdir / "log.lammps").exists() else ""
    if outcome.returncode != 0 or outcome.timed_out:
        tail = (workdir / "run.log").read_text()[-3000:] + log[-3000:]
        raise RuntimeError(f"LAMMPS failed (rc {outcome.returncode}, timed out {outcome.timed_out}):\n{tail}")
    return (reader or read_dump)(workdir / "final.dump") | {"wall_s": outcome.wall_s, "log": log}


def read_dump(path: Path) -> dict:
    lines = Path(path).read_text().splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    data = np.loadtxt(lines[start:], ndmin=2)
    return {name: data[:, k] for k, name in enumerate(DUMP_COLUMNS)}
