"""The LAMMPS SPH plugin (pair sph/wendland and friends) against theory, with real LAMMPS runs.

Sizes are CI sizes (each run a few seconds on 2 cores); scripts/verify_sph.py repeats the flow
cases at 20/40/80 particles across for the observed order. Each check states its tolerance and
why. Units are any consistent set (rho0 = 1, H = 1).
"""

import numpy as np
import pytest
from scipy import integrate

from solver_adapters.lammps import plugin, sph_verify
from solver_adapters.lammps.sph_cases import SPHFluid, channel, kernel_table, lattice, particles, pipe, run_input

pytestmark = [pytest.mark.solver, pytest.mark.lammps]


@pytest.fixture(scope="module", autouse=True)
def built_plugin():
    return plugin.build()


def full_build_log(build_dir):
    """The compiler output of build_dir's last build if it compiled every source of today's
    plugin (a fresh build directory, as in CI), else None."""
    log, stamp = build_dir / plugin.LOG_NAME, build_dir / plugin.STAMP_NAME
    if not (log.exists() and stamp.exists() and stamp.read_text().strip() == plugin.sources_hash()):
        return None
    text = log.read_text()
    sources = sorted(plugin.SOURCE_DIR.glob("*.cpp"))
    return text if all(f"dir/{s.name}.o" in text for s in sources) else None


def test_plugin_builds_warning_free_and_only_when_sources_change(built_plugin, tmp_path):
    """A clean build against the wheel's CMake package passes -Wall -Wextra without a warning, and a
    second build() with unchanged sources does not recompile. The module's build is judged when it
    compiled every source of today's plugin; otherwise a clean build into tmp_path is made."""
    build_dir = built_plugin.parent
    log = full_build_log(build_dir)
    if log is None:
        build_dir = tmp_path
        plugin.build(force=True, build_dir=build_dir)
        log = full_build_log(build_dir)
        assert log is not None, (build_dir / plugin.LOG_NAME).read_text()[-3000:]
    assert "-Wall -Wextra" in (build_dir / "CMakeFiles/sphwendlandplugin.dir/flags.make").read_text()
    assert "warning:" not in log and "error:" not in log, log[-3000:]
    library = plugin.plugin_path(build_dir)
    built = library.stat().st_mtime_ns
    assert plugin.build(build_dir=build_dir) == library and library.stat().st_mtime_ns == built


def wendland(r, h, dim):
    """Eq. 11 written independently of the C++: W and dW/dr."""
    q = np.asarray(r) / h
    alpha = 7 / (4 * np.pi * h**2) if dim == 2 else 21 / (16 * np.pi * h**3)
    inside = q < 2
    w = np.where(inside, alpha * (1 - q / 2) ** 4 * (2 * q + 1), 0.0)
    dw = np.where(inside, -5 * alpha * q * (1 - q / 2) ** 3 / h, 0.0)
    return w, dw


def read_table(path):
    rows = [line.split() for line in path.read_text().splitlines()]
    rows = [r for r in rows if len(r) == 4 and r[0].isdigit()]
    return np.array([[float(v) for v in r[1:]] for r in rows])


# --------------------------------------------------------------------------- kernel


@pytest.mark.parametrize("dim", [2, 3])
def test_kernel_normalisation_by_quadrature(dim, tmp_path):
    """The C++ kernel (pair_write) integrates to 1: Romberg on 2^10 + 1 points is exact for the
    degree-7 piecewise polynomial r^(dim-1) W(r), so 1e-10 leaves only round-off."""
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.1, mu=0.1)
    n = 2**10
    run_input(kernel_table(fluid, dim, n), tmp_path)
    r, w, minus_dw = read_table(tmp_path / "kernel.table").T
    h = fluid.h(dim)
    dr = 2 * h / n
    assert r[0] == pytest.approx(dr, rel=1e-12) and len(r) == n
    shell = 2 * np.pi * r if dim == 2 else 4 * np.pi * r**2
    integral = integrate.romb(np.concatenate([[0.0], shell * w]), dx=dr)
    assert abs(integral - 1.0) < 1e-10, f"dim {dim}: integral of W = {integral!r}, allowed 1e-10"
    # the C++ values are eq. 11 itself, not only normalised
    w_ref, dw_ref = wendland(r, h, dim)
    assert np.max(np.abs(w - w_ref)) < 1e-13 * w_ref.max()
    assert np.max(np.abs(-minus_dw - dw_ref)) < 1e-13 * np.abs(dw_ref).max()


def test_pressure_pair_force_is_antisymmetric_and_exact(tmp_path):
    """Two particles at unequal density: the pair force is equal and opposite (grad_a W_ab =
    -grad_b W_ba) and equals -m^2 (P_a + P_b)/(rho_a rho_b) dW/dr along r_ab, to round-off."""
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.1, mu=0.0, diffusion="none")
    h = fluid.h(3)
    a, b = np.array([0.0, 0.0, 0.0]), np.array([0.11, 0.07, -0.05])
    rhos = (1.003, 0.998)
    out = run_input(particles(fluid, 3, [a, b], rhos, box=2.0), tmp_path)
    f = np.stack([out["fx"], out["fy"], out["fz"]], axis=1)
    assert np.max(np.abs(f[0] + f[1])) < 1e-15 * np.abs(f[0]).max()
    B = fluid.c0**2 * fluid.rho0 / 7
    p = [B * ((r / fluid.rho0) ** 7 - 1) for r in rhos]
    m = fluid.rho0 * fluid.dp**3
    rab = a - b
    _, dw = wendland(np.linalg.norm(rab), h, 3)
    expected = -m * m * (p[0] + p[1]) / (rhos[0] * rhos[1]) * dw * rab / np.linalg.norm(rab)
    assert np.allclose(f[0], expected, rtol=1e-12, atol=0), (f[0], expected)
    assert np.allclose(out["pressure"], p, rtol=1e-13)


@pytest.mark.parametrize("diffusion", ["fourtakas", "molteni"])
def test_hydrostatic_density_is_a_fixed_point_of_fourtakas_diffusion(diffusion, tmp_path):
    """Particles at rest whose densities follow the Tait EOS under an oblique gravity vector
    (P = P0 + rho0 g.x): the Fourtakas term (eq. 12-13) leaves them unchanged, drho = 0 to
    1e-6 of the density-difference scale rho0 c0/dp max|rho - mean| (measured 2e-10; Molteni-Colagrossi
    diffusion gives 3e-2 on the same particles)."""
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.1, mu=0.0, diffusion=diffusion, gravity=(3.0, -4.0, 2.0))
    rng = np.random.default_rng(7)
    points = rng.uniform(-0.15, 0.15, size=(6, 3))
    B = fluid.c0**2 * fluid.rho0 / 7
    pressure = 1.0 + fluid.rho0 * points @ np.array(fluid.gravity)
    rhos = fluid.rho0 * (1 + pressure / B) ** (1 / 7)
    out = run_input(particles(fluid, 3, points, rhos, box=2.0), tmp_path)
    scale = fluid.rho0 * fluid.c0 / fluid.dp * np.abs(rhos - rhos.mean()).max()
    if diffusion == "fourtakas":
        assert np.abs(out["drho"]).max() < 1e-6 * scale, out["drho"]
    else:
        assert np.abs(out["drho"]).max() > 1e-3 * scale, out["drho"]


def lattice_sum(h, dim, n=6):
    g = np.arange(-n, n + 1)
    pts = np.array(np.meshgrid(*([g] * dim))).reshape(dim, -1).T
    return wendland(np.linalg.norm(pts, axis=1), h, dim)[0].sum()


@pytest.mark.parametrize("dim,coefh", [(3, 1.0), (3, 1.2), (2, 1.0), (2, 1.6)])
def test_shepard_sum_on_a_lattice(dim, coefh, tmp_path):
    """Sum_b V_b W_ab on a periodic lattice equals the lattice sum of eq. 11 (1e-12) and is within
    1e-3 of 1 where the kernel spans enough spacings. At coefh = 1.0 (SPEC default) the lattice
    quadrature itself misses by 1.8e-3 (3D) and 6.3e-3 (2D): a property of the kernel on a
    lattice, asserted here at its exact value so a change is noticed."""
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=1.0, mu=0.1, coefh=coefh)
    out = run_input(lattice(fluid, dim, 8 if dim == 3 else 12), tmp_path)
    exact = lattice_sum(fluid.h(dim), dim)
    assert np.max(np.abs(out["shepard"] - exact)) < 1e-12
    expected_gap = {(3, 1.0): 1.78e-3, (2, 1.0): 6.35e-3}
    gap = abs(out["shepard"].mean() - 1)
    if (dim, coefh) in expected_gap:
        assert gap == pytest.approx(expected_gap[(dim, coefh)], rel=0.01)
    else:
        assert gap < 1e-3, f"dim {dim} coefh {coefh}: |Shepard - 1| = {gap:.2e}, allowed 1e-3"


# --------------------------------------------------------------------------- walls


@pytest.mark.parametrize("wall", ["dbc", "mdbc"])
def test_hydrostatic_tank_stays_at_rest(wall, tmp_path):
    """2D tank, 20 dp deep, c0 = 10 sqrt(gH), 20 acoustic crossing times H/c0: at rest within
    1 % of sqrt(gH), pressure extrapolated to the bottom within 2 % of the column's weight per
    width (rho g H, rho the mean density). Runs with atom_style hybrid sph sphere (per-atom mass
    matching the initial hydrostatic density). Measured: 0.2 % / 1.3 % (mDBC), 0.04 % / 1.8 %
    (DBC)."""
    r = sph_verify.hydrostatic_tank(20, wall, tmp_path)
    assert r["max_speed"] < 0.01, f"{wall}: max |v|/sqrt(gH) = {r['max_speed']:.4f}"
    assert abs(r["p_bottom_ratio"] - 1) < 0.02, f"{wall}: bottom pressure / (rho g H) = {r['p_bottom_ratio']:.4f}"


def test_poiseuille_mdbc_no_slip(tmp_path):
    """40 across: RMS error <= 2 % of u_max, slip <= 2 %. The error does not fall with resolution
    at fixed coefh: eq. 17's 0.01 h^2 regulariser and the lattice second moment make the
    discrete Laplacian 0.980 of the exact one in 2D (1.7 % RMS here, see verify_sph.py)."""
    r = sph_verify.poiseuille(40, "mdbc", tmp_path)
    assert r["rms_error"] <= 0.02, f"mDBC Poiseuille RMS error {r['rms_error']:.4f} of u_max, allowed 0.02"
    assert r["slip"] <= 0.02, f"mDBC wall slip {r['slip']:.4f} of u_max, allowed 0.02"


def test_pipe_poiseuille_mdbc_with_radial_ghost_nodes(tmp_path):
    """3D pipe, R = 8 dp, mDBC ghost nodes mirrored radially across r = R (the scene's normals,
    as the pipe adapter will give them): RMS error <= 3 % of u_max and slip <= 2.5 % on the
    lattice's staircase wall (measured 2.4 % / 2.0 %; 1.2 % / 0.5 % at R = 12 dp in
    verify_sph.py; DBC: 20 % / 20 %)."""
    r = sph_verify.pipe_poiseuille(8, "mdbc", tmp_path, viscous_times=0.5)
    assert r["rms_error"] <= 0.03, f"pipe mDBC RMS error {r['rms_error']:.4f} of u_max, allowed 0.03"
    assert r["slip"] <= 0.025, f"pipe mDBC slip {r['slip']:.4f} of u_max, allowed 0.025"


def test_poiseuille_dbc_slips_more_than_mdbc(tmp_path):
    """DBC, shown for comparison at 20 across: its gap of about half a spacing at the wall gives
    a slip (12 % of u_max) that mDBC removes (0.4 %)."""
    dbc = sph_verify.poiseuille(20, "dbc", tmp_path / "dbc")
    mdbc = sph_verify.poiseuille(20, "mdbc", tmp_path / "mdbc")
    assert dbc["slip"] > 5 * mdbc["slip"] and dbc["rms_error"] > mdbc["rms_error"], (dbc, mdbc)


# --------------------------------------------------------------------------- rheology


def test_hbp_simple_shear_stress(tmp_path):
    """Couette flow between mDBC walls at gamma_dot = 2, m gamma_dot = 200 >> 1: the measured
    shear rate, the particles' mu_eff gamma_dot, and the shear force per length on the moving
    wall each match U/H and tau_y + K gamma_dot^n within 2 %."""
    r = sph_verify.hbp_simple_shear(20, tmp_path)
    for key in ("rate_ratio", "particle_stress_ratio", "wall_stress_ratio"):
        assert abs(r[key] - 1) < 0.02, f"HBP simple shear {key} = {r[key]:.4f}, allowed 1 +- 0.02"


def test_sps_stress_adds_the_eddy_viscosity(tmp_path):
    """Couette flow with SPS (C_s raised to 2 so the eddy viscosity matters): the wall shear
    stress rises by rho nu_t gamma_dot, nu_t = (C_s dp)^2 |S| (eq. 18), within 10 %. Measured
    0.92: wall particles carry no SPS stress, so the stress jump at the wall is taken up over the
    kernel support and part of it misses the wall. The laminar part alone is 0.979, the 0.980
    of eq. 17's discrete operator on a 2D lattice at coefh 1 (see the Poiseuille test)."""
    r = sph_verify.sps_couette(20, 2.0, tmp_path)
    assert abs(r["eddy_stress_ratio"] - 1) < 0.10, f"SPS stress rise / rho nu_t rate = {r['eddy_stress_ratio']:.4f}"
    assert abs(r["laminar_stress_ratio"] - 1) < 0.03, f"laminar wall stress ratio {r['laminar_stress_ratio']:.4f}"


def test_sps_viscosity_form_puts_rho_nu_t_into_the_particle_viscosity(tmp_path):
    """sps_form viscosity in a damped SPS pipe: each fluid particle's mu_eff (compute column 3) is
    mu0 + rho nu_t, nu_t the dumped l^2 |S| (up to 0.6 % of mu0 here), to round-off, while its
    wall-pair viscosity (fix pair wall_viscosity) stays mu0; with the stress form mu_eff is mu0."""
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.25, mu=0.1, sps=True)
    rows = {}
    for form in ("stress", "viscosity"):
        text = damped_pipe(fluid, f"sps_form {form} " + VAN_DRIEST).replace(
            "write_dump all custom nut.dump id type y z c_out[4] c_out[6]",
            "fix wp all pair 1 sph/wendland wall_viscosity 0\nrun 0\n"
            "write_dump all custom nut.dump id type y z c_out[4] c_out[6] c_out[3] c_out[1] f_wp", 1)
        run_input(text, tmp_path / form)
        lines = (tmp_path / form / "nut.dump").read_text().splitlines()
        start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
        rows[form] = np.loadtxt(lines[start:], ndmin=2)
    _, types, _, _, rate, nut, mu_eff, rho, mu_wall = rows["viscosity"].T
    f = types == 1
    assert np.all(nut[f] > 0) and nut[f].max() > 5e-3 * 0.1, nut[f].max()
    assert np.max(np.abs(mu_eff[f] / (0.1 + rho[f] * nut[f]) - 1)) < 1e-12
    assert np.all(mu_wall[f] == 0.1)  # walls carry no eddy viscosity: a fluid-wall pair takes mu0
    assert np.all(rows["stress"][f, 6] == 0.1)


VAN_DRIEST = "sps_damping van_driest 26.0 12.5 wall_cylinder x 0 0 1.0"


def damped_pipe(fluid, damping):
    """A tiny SPS pipe (R = 4 dp = 1, nu = 0.1) after one step (the strain rate is of the
    integrator's velocity), with the per-atom SPS eddy viscosity (column 6 of compute
    sph/wendland/atom) dumped beside the shear rate."""
    text = pipe(fluid, 4, 4, 1, body_force=1.0)
    assert "sps yes" in text
    text = text.replace("sps yes", f"sps yes {damping}", 1)
    return text + "write_dump all custom nut.dump id type y z c_out[4] c_out[6] modify sort id format float %.17g\n"


def test_van_driest_damps_the_sps_length_at_the_wall_only(tmp_path):
    """nu_t = (C_s dp)^2 (1 - exp(-y+/A+))^2 |S| per fluid particle, y = R - r and y+ = y u_tau / nu
    (A+ 26, u_tau 12.5, so y+ runs 5-100), to round-off; without the keyword the factor is 1 and
    wall particles carry none."""
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.25, mu=0.1, sps=True)
    rows = {}
    for name, damping in (("none", ""), ("van_driest", VAN_DRIEST)):
        run_input(damped_pipe(fluid, damping), tmp_path / name)
        lines = (tmp_path / name / "nut.dump").read_text().splitlines()
        start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
        rows[name] = np.loadtxt(lines[start:], ndmin=2)
    _, types, y, z, rate, nut = rows["van_driest"].T
    fluid_rows = types == 1
    base = 0.12**2 * fluid.dp**2 * rate[fluid_rows]
    assert np.all(rate[fluid_rows] > 0)
    factor = nut[fluid_rows] / base
    expected = np.expm1(-(1.0 - np.hypot(y, z)[fluid_rows]) * 12.5 / 0.1 / 26.0)**2
    assert np.max(np.abs(factor - expected)) < 1e-12, np.max(np.abs(factor - expected))
    assert factor.min() < 0.5 < 0.9 < factor.max(), (factor.min(), factor.max())
    assert np.all(nut[~fluid_rows] == 0.0)
    undamped = rows["none"].T
    assert np.max(np.abs(undamped[5][fluid_rows] / (0.12**2 * fluid.dp**2 * undamped[4][fluid_rows]) - 1)) < 1e-12


def test_nikuradse_length_is_the_pipe_mixing_length_with_its_damping(tmp_path):
    """sps_length nikuradse: nu_t = l^2 |S| with l = R (0.14 - 0.08 xi^2 - 0.06 xi^4), xi = r/R,
    times van Driest's factor where sps_damping is given, to round-off; walls carry none."""
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.25, mu=0.1, sps=True)
    cases = {"mixing": "sps_length nikuradse wall_cylinder x 0 0 1.0",
             "damped": "sps_length nikuradse " + VAN_DRIEST}
    for name, words in cases.items():
        run_input(damped_pipe(fluid, words), tmp_path / name)
        lines = (tmp_path / name / "nut.dump").read_text().splitlines()
        start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
        _, types, y, z, rate, nut = np.loadtxt(lines[start:], ndmin=2).T
        f = types == 1
        xi2 = np.minimum(np.hypot(y, z), 1.0) ** 2
        length = 0.14 - 0.08 * xi2 - 0.06 * xi2**2
        if name == "damped":
            length = length * -np.expm1(-(1.0 - np.sqrt(xi2)) * 12.5 / 0.1 / 26.0)
        assert np.all(rate[f] > 0)
        assert np.max(np.abs(nut[f] / (length[f] ** 2 * rate[f]) - 1)) < 1e-12
        assert np.all(nut[~f] == 0.0)


def spalding_u_plus(re, kappa=0.41, b=5.2):
    """u+ of Spalding's law at y+ u+ = re (= u y / nu)."""
    from scipy.optimize import brentq

    def y_plus(u):
        k = kappa * u
        return u + np.exp(-kappa * b) * (np.expm1(k) - k - k * k / 2 - k**3 / 6)
    return brentq(lambda u: u * y_plus(u) - re, 1e-9, np.sqrt(re) + 1.0, xtol=1e-14)


def test_spalding_wall_function_sets_the_wall_pair_viscosity(tmp_path):
    """wall_function spalding: in a plug at 40 (u y / nu 50-150 over the first two layers) each
    fluid particle's wall-pair viscosity is mu max(1, y+/u+), y+ u+ = u y / nu with Spalding's u+,
    to 1e-3 (it is computed from the integrator's velocity estimate, not the dumped one); with
    `wall_reach 0.25` (one spacing) only the first layer's, the rest keep mu exactly; it raises
    the wall drag on the plug against the same run without it."""
    fluid = SPHFluid(rho0=1.0, c0=100.0, dp=0.25, mu=0.1, sps=True)
    words = "wall_function spalding 0.41 5.2 wall_cylinder x 0 0 1.0"
    rows = {}
    for name, extra in (("none", ""), ("spalding", words), ("layer", words + " wall_reach 0.25")):
        text = damped_pipe(fluid, extra).replace("velocity fluid set v_u0 0 0 units box",
                                                 "velocity fluid set 40 0 0 units box", 1)
        fix = "fix wf all pair 1 sph/wendland wall_viscosity 0\n" if extra else ""
        column = " f_wf" if extra else " vx"
        text = text.replace("write_dump all custom nut.dump id type y z c_out[4] c_out[6]",
                            fix + "run 0\nwrite_dump all custom nut.dump id type y z vx" + column, 1)
        run_input(text, tmp_path / name)
        lines = (tmp_path / name / "nut.dump").read_text().splitlines()
        start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
        rows[name] = np.loadtxt(lines[start:], ndmin=2)
    for name, reach, most in (("spalding", np.inf, 1.5), ("layer", 0.25, 1.05)):
        _, types, y, z, vx, muw = rows[name].T
        f = types == 1
        wall_y = 1.0 - np.hypot(y, z)[f]
        re = vx[f] * wall_y / 0.1
        expected = np.array([max(1.0, r / spalding_u_plus(r) ** 2) if r > 25 and w <= reach else 1.0
                             for r, w in zip(re, wall_y)])
        assert re.max() > 100 and expected.max() > most, (name, re.max(), expected.max())
        assert np.max(np.abs(muw[f] / 0.1 / expected - 1)) < 1e-3, (name, np.max(np.abs(muw[f] / 0.1 / expected - 1)))
        beyond = wall_y > reach
        assert np.isinf(reach) or (beyond.sum() > 10 and np.all(muw[f][beyond] == 0.1)), name
        # the same plug, one step on: the outer layer is slowed more with the wall function
        outer = f & (np.hypot(y, z) > 0.8)
        assert np.mean(rows[name][outer, 4]) < np.mean(rows["none"][outer, 4]), name


def test_sampled_wall_function_gives_every_wall_pair_one_stress(tmp_path):
    """wall_function spalding with `wall_sample Y1 Y2` (Schumann's model): one stress tau = rho0
    u_tau^2, u_tau from Spalding's law at the mean speed and distance of the fluid between Y1 and
    Y2 from the wall, and each fluid particle's wall-pair viscosity tau y / max(u, U_m / 10) at its
    own distance y and speed u (to 3e-3: the velocity estimate, which the sheared start's large
    viscous accelerations move by up to 0.1 % from the dumped velocity), so that its
    wall pairs carry tau (about muw u / y) whatever its speed; with `wall_reach` only within it.
    A sheared start, u = 60 (1 - r^2) within r^2 0.85 and 0.5 beyond, rho0 = 2: the band (0.3-0.6
    from the wall) sits at u y / nu about 200, the slow particles next to the wall take the floor;
    2 MPI ranks give the serial viscosities."""
    fluid = SPHFluid(rho0=2.0, c0=100.0, dp=0.25, mu=0.1, sps=True)
    nu = 0.1 / 2.0
    words = "wall_function spalding 0.41 5.2 wall_sample 0.3 0.6 wall_cylinder x 0 0 1.0"
    rows = {}
    for name, extra, ranks in (("sampled", words, 1), ("reach", words + " wall_reach 0.25", 1),
                               ("two_ranks", words, 2)):
        text = damped_pipe(fluid, extra).replace(
            "velocity fluid set v_u0 0 0 units box",
            "variable ush atom (y*y+z*z<=0.85)*60*(1-y*y-z*z)+(y*y+z*z>0.85)*0.5\n"
            "velocity fluid set v_ush 0 0 units box", 1)
        text = text.replace("write_dump all custom nut.dump id type y z c_out[4] c_out[6]",
                            "fix wf all pair 1 sph/wendland wall_viscosity 0\nrun 0\n"
                            "write_dump all custom nut.dump id type y z vx f_wf", 1)
        run_input(text, tmp_path / name, nprocs=ranks)
        lines = (tmp_path / name / "nut.dump").read_text().splitlines()
        start = next(i for i, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
        rows[name] = np.loadtxt(lines[start:], ndmin=2)
    for name, reach in (("sampled", np.inf), ("reach", 0.25)):
        _, types, y, z, vx, muw = rows[name].T
        f = types == 1
        wall_y, u = 1.0 - np.hypot(y, z)[f], vx[f]
        band = (wall_y >= 0.3) & (wall_y <= 0.6)
        um, ym = u[band].mean(), wall_y[band].mean()
        assert band.sum() > 10 and um * ym / nu > 100, (band.sum(), um * ym / nu)
        tau = 2.0 * (um / spalding_u_plus(um * ym / nu)) ** 2
        near = (wall_y > 0) & (wall_y <= reach)
        floor = near & (u < 0.1 * um)
        expected = np.where(near, tau * wall_y / np.maximum(u, 0.1 * um), 0.1)
        assert near.sum() > 10 and floor.sum() >= 1, (near.sum(), floor.sum())
        assert np.max(np.abs(muw[f] / expected - 1)) < 3e-3, (name, np.max(np.abs(muw[f] / expected - 1)))
        # each wall pair's stress muw u / y is tau, except where the floor holds it below
        stress = muw[f][near] * u[near] / wall_y[near]
        assert np.allclose(stress[~floor[near]], tau, rtol=3e-3) and np.all(stress[floor[near]] < tau)
        assert np.isinf(reach) or np.all(muw[f][wall_y > reach] == 0.1), name
    # the band's sums are over all ranks: two ranks give the serial viscosities to round-off
    assert np.allclose(rows["two_ranks"][:, 5], rows["sampled"][:, 5], rtol=1e-12, atol=0)


@pytest.mark.parametrize("damping,message", [
    (VAN_DRIEST.replace("26.0", "0"), "sps_damping van_driest needs A+ > 0, got 0"),
    (VAN_DRIEST.replace("12.5", "-1"), "sps_damping van_driest needs u_tau > 0, got -1"),
    (VAN_DRIEST.replace("wall_cylinder x", "wall_cylinder q"), "wall_cylinder axis must be x, y or z, got q"),
    (VAN_DRIEST.replace(" 1.0", " 0"), "wall_cylinder needs a radius > 0, got 0"),
    (VAN_DRIEST.split(" wall_cylinder")[0], "sps_damping van_driest needs wall_cylinder x|y|z C1 C2 R"),
    ("sps_damping smagorinsky", "sps_damping smagorinsky: use none or van_driest"),
    ("sps_length nikuradse", "sps_length nikuradse needs wall_cylinder x|y|z C1 C2 R"),
    ("sps_length prandtl wall_cylinder x 0 0 1.0", "sps_length prandtl: use smagorinsky or nikuradse"),
    ("wall_function spalding 0.41 5.2", "wall_function spalding needs wall_cylinder x|y|z C1 C2 R"),
    ("wall_function spalding 0 5.2 wall_cylinder x 0 0 1.0", "needs 0 < kappa <= 1, got 0"),
    ("wall_function spalding 0.41 -1 wall_cylinder x 0 0 1.0", "needs 0 <= B <= 20, got -1"),
    ("wall_function log wall_cylinder x 0 0 1.0", "wall_function log: use none or spalding"),
    ("wall_function spalding 0.41 5.2 wall_reach 0 wall_cylinder x 0 0 1.0", "needs wall_reach > 0, got 0"),
    ("wall_reach 0.25", "wall_reach needs wall_function spalding"),
    ("wall_function spalding 0.41 5.2 wall_sample 0.5 0.25 wall_cylinder x 0 0 1.0", "needs wall_sample 0 <= Y1 < Y2, got 0.5 0.25"),
    ("wall_sample 0.25 0.5", "wall_sample needs wall_function spalding"),
    ("sps_form tensor", "sps_form tensor: use stress or viscosity"),
])
def test_sps_keywords_bad_input_is_a_lammps_error_naming_the_keyword(damping, message, tmp_path):
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.25, mu=0.1, sps=True)
    with pytest.raises(RuntimeError) as err:
        run_input(damped_pipe(fluid, damping), tmp_path)
    assert message in str(err.value)


@pytest.mark.parametrize("words,message", [
    (VAN_DRIEST, "sps_damping van_driest needs sps yes"),
    ("sps_length nikuradse wall_cylinder x 0 0 1.0", "sps_length nikuradse needs sps yes"),
    ("wall_function spalding 0.41 5.2 wall_cylinder x 0 0 1.0", "wall_function spalding needs sps yes"),
    ("sps_form viscosity", "sps_form viscosity needs sps yes"),
])
def test_sps_keywords_need_sps(words, message, tmp_path):
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.25, mu=0.1, sps=True)
    with pytest.raises(RuntimeError) as err:
        run_input(damped_pipe(fluid, words).replace("sps yes", "sps no", 1), tmp_path)
    assert message in str(err.value)


def test_bingham_channel_plug_width(tmp_path):
    """Bingham channel at 20 across: the yield surface lies at tau_y/(rho g) from the centre
    within one particle spacing, the sheared layer's shear-rate slope is rho g/K within 5 %, and
    the viscosity cap is recorded in the log."""
    r = sph_verify.bingham_plug(20, tmp_path)
    assert "viscosity cap 2" in r["log"]
    err = abs(r["plug_half_width"] - r["exact"])
    assert err < r["dp"], f"plug half width {r['plug_half_width']:.4f} vs {r['exact']}, allowed dp = {r['dp']}"
    assert abs(r["slope_ratio"] - 1) < 0.05, f"sheared-layer slope ratio {r['slope_ratio']:.4f}"


# --------------------------------------------------------------------------- parallel


def assert_two_ranks_agree(serial, parallel, keys, layout=("1 by 2 by 1 MPI processor grid",)):
    """The parallel run ran in its layout (the 1 x 2 rank split, or the log lines of threads) and
    every field in keys agrees with the serial run to 1e-8 relative."""
    for line in layout:
        assert line in parallel["log"], line
    for key in keys:
        scale = np.abs(serial[key]).max()
        diff = np.abs(serial[key] - parallel[key]).max()
        assert diff <= 1e-8 * scale, f"{key}: serial vs {layout} differ by {diff:.2e} (scale {scale:.2e})"


def test_two_mpi_ranks_reproduce_serial(tmp_path):
    """HBP + SPS + mDBC channel, 200 steps, split across the channel (1 x 2 ranks): ghost
    exchange of wall density, no-slip velocity, viscosity and SPS stress is complete when the
    two runs agree to 1e-8 relative (they agree to round-off, about 1e-15)."""
    fluid = SPHFluid(rho0=1.0, c0=5.0, dp=0.05, hbp=(0.1, 0.8, 0.2, 100.0, 2.0), sps=True)
    text = channel(fluid, 20, 8, 200, body_force=1.0)
    serial = run_input(text, tmp_path / "np1")
    parallel = run_input(text, tmp_path / "np2", nprocs=2)
    assert_two_ranks_agree(serial, parallel, ("x", "y", "vx", "vy", "rho", "pressure", "mu_eff", "shear_rate"))
    assert np.abs(serial["vx"]).max() > 0.01  # the flow did develop


def test_two_mpi_ranks_reproduce_serial_edac(tmp_path):
    """scheme edac (summation density, mDBC wall pressure, average pressure, transport velocity,
    mean pressure held at zero) with HBP on the predicted integrator: the same 1 x 2 split agrees
    with the serial run to 1e-8 relative, so every ghost exchange the scheme adds is complete."""
    fluid = SPHFluid(rho0=1.0, c0=5.0, dp=0.05, hbp=(0.1, 0.8, 0.2, 100.0, 2.0), scheme="edac",
                     integrator="predict")
    text = channel(fluid, 20, 8, 200, body_force=1.0)
    assert "scheme edac" in text and "sph/wendland/integrate predict" in text
    serial = run_input(text, tmp_path / "np1")
    parallel = run_input(text, tmp_path / "np2", nprocs=2)
    assert_two_ranks_agree(serial, parallel, ("x", "y", "vx", "vy", "rho", "pressure", "mu_eff"))
    f = serial["type"] == 1
    assert np.abs(serial["vx"]).max() > 0.01 and np.abs(serial["pressure"][f]).max() > 0
    assert abs(serial["pressure"][f].mean()) < 1e-9 * np.abs(serial["pressure"][f]).max()  # held at zero


@pytest.mark.parametrize("form", ["stress", "viscosity"])
def test_two_mpi_ranks_reproduce_serial_wall_function(form, tmp_path):
    """EDAC + SPS with the Nikuradse length and Spalding's wall function, a pipe plug at 40 (u y /
    nu up to 150) split across the pipe, with the SPS stress or the eddy viscosity (sps_form): the
    wall-pair and eddy viscosities reach the ghosts, so the 2-rank run agrees with the serial one
    to 1e-8 relative."""
    fluid = SPHFluid(rho0=1.0, c0=100.0, dp=0.25, mu=0.1, sps=True, scheme="edac", integrator="predict")
    text = pipe(fluid, 4, 8, 40, body_force=1.0).replace("velocity fluid set v_u0 0 0 units box",
                                                         "velocity fluid set 40 0 0 units box", 1)
    text = text.replace("sps yes", f"sps yes sps_form {form} sps_length nikuradse wall_function spalding 0.41 5.2 "
                        "wall_cylinder x 0 0 1.0", 1)
    assert "wall_function spalding" in text and "scheme edac" in text
    serial = run_input(text, tmp_path / "np1")
    parallel = run_input(text, tmp_path / "np2", nprocs=2)
    assert_two_ranks_agree(serial, parallel, ("x", "y", "z", "vx", "vy", "vz", "pressure"), layout=("by 2",))
    f = serial["type"] == 1
    assert serial["vx"][f].min() < 39.0  # the wall slowed the plug's outer layer


def test_two_mpi_ranks_reproduce_serial_deltaplus(tmp_path):
    """scheme deltaplus (shifting sums back to their owners, shifting velocities out to ghosts,
    ALE terms, the mean density rate removed) with HBP, started 0.1 dp off the lattice: the 1 x 2
    split agrees with the serial run to 1e-8 relative, and the fluid's mean density stays at its
    start to 1e-9."""
    fluid = SPHFluid(rho0=1.0, c0=5.0, dp=0.05, hbp=(0.1, 0.8, 0.2, 100.0, 2.0), scheme="deltaplus",
                     integrator="predict")
    text = channel(fluid, 20, 8, 200, body_force=1.0).replace("shift_ale gradient", "shift_ale gradient mean_density zero")
    text = text.replace("\nrun ", "\ndisplace_atoms fluid random 0.005 0.005 0.0 4711 units box\nrun ", 1)
    assert "mean_density zero" in text and "displace_atoms" in text
    serial = run_input(text, tmp_path / "np1")
    parallel = run_input(text, tmp_path / "np2", nprocs=2)
    assert_two_ranks_agree(serial, parallel, ("x", "y", "vx", "vy", "rho", "pressure", "mu_eff"))
    f = serial["type"] == 1
    assert np.abs(serial["vx"]).max() > 0.01
    assert abs(serial["rho"][f].mean() - 1.0) < 1e-9, serial["rho"][f].mean()


# one thread against two (pair keyword threads 2): the per-thread sums of every threaded pass are
# complete when the runs agree to round-off; 2 ranks x 2 threads is the layout threads are for
THREAD_CASES = {
    "paper_hbp_sps": (SPHFluid(rho0=1.0, c0=5.0, dp=0.05, hbp=(0.1, 0.8, 0.2, 100.0, 2.0), sps=True),
                      lambda f: channel(f, 20, 8, 200, body_force=1.0), 1),
    "paper_newtonian": (SPHFluid(rho0=1.0, c0=5.0, dp=0.05, mu=0.05),
                        lambda f: channel(f, 20, 8, 200, body_force=1.0), 1),
    "edac_hbp": (SPHFluid(rho0=1.0, c0=5.0, dp=0.05, hbp=(0.1, 0.8, 0.2, 100.0, 2.0), scheme="edac",
                          integrator="predict"), lambda f: channel(f, 20, 8, 200, body_force=1.0), 1),
    "edac_pipe_mdbc": (SPHFluid(rho0=1.0, c0=10.0, dp=0.2, mu=0.05, scheme="edac", integrator="predict"),
                       lambda f: pipe(f, 5, 4, 40, body_force=2.0), 1),
    "edac_hbp_2ranks": (SPHFluid(rho0=1.0, c0=5.0, dp=0.05, hbp=(0.1, 0.8, 0.2, 100.0, 2.0), scheme="edac",
                                 integrator="predict"), lambda f: channel(f, 20, 8, 100, body_force=1.0), 2),
}


@pytest.mark.parametrize("name", sorted(THREAD_CASES))
def test_two_threads_reproduce_one(name, tmp_path):
    """paper WCSPH (Newtonian; HBP + SPS), EDAC with HBP, the EDAC pipe with mDBC walls and EDAC
    on 2 ranks x 2 threads agree with one thread on one rank to 1e-8 relative (measured: about
    1e-15, the pressure rate's 1e-12 relative where its scale is near zero)."""
    fluid, scene, ranks = THREAD_CASES[name]
    serial = run_input(scene(fluid), tmp_path / "t1")
    threaded = run_input(scene(SPHFluid(**{**fluid.__dict__, "threads": 2})), tmp_path / "t2", nprocs=ranks)
    layout = ("threads 2",) + (("1 by 2 by 1 MPI processor grid",) if ranks > 1 else ())
    assert "threads 1" in serial["log"]
    assert_two_ranks_agree(serial, threaded, ("x", "y", "vx", "vy", "rho", "pressure", "mu_eff", "shear_rate"),
                           layout)
    assert np.abs(serial["vx"]).max() > 0.01  # the flow did develop


@pytest.mark.parametrize("value", ["0", "65", "two"])
def test_threads_bad_value_is_a_lammps_error_naming_the_keyword(value, tmp_path):
    text = channel(SPHFluid(rho0=1.0, c0=5.0, dp=0.05, mu=0.05), 20, 2, 1)
    with pytest.raises(RuntimeError) as err:
        run_input(text.replace(" wall mdbc", f" threads {value} wall mdbc", 1), tmp_path)
    message = "Expected integer parameter instead of 'two'" if value == "two" else (
        f"Illegal pair_style sph/wendland threads {value}: use 1 to 64")
    assert message in str(err.value)


STANDING_WAVE_CASES = {
    "paper_half": SPHFluid(rho0=1.0, c0=1.0, dp=1.0),
    "paper_predict": SPHFluid(rho0=1.0, c0=1.0, dp=1.0, integrator="predict"),
    "no_diffusion_half": SPHFluid(rho0=1.0, c0=1.0, dp=1.0, diffusion="none"),
    "edac_half": SPHFluid(rho0=1.0, c0=1.0, dp=1.0, scheme="edac"),
    "edac_predict": SPHFluid(rho0=1.0, c0=1.0, dp=1.0, scheme="edac", integrator="predict"),
    # the shift velocity's scale: the wave's velocity amplitude 1e-3 c0
    "deltaplus_predict": SPHFluid(rho0=1.0, c0=1.0, dp=1.0, scheme="deltaplus", integrator="predict",
                                  deltaplus=(1e-3, 1.0, 0.5, "gradient")),
}


@pytest.mark.parametrize("name", sorted(STANDING_WAVE_CASES))
def test_standing_wave_decays_as_the_linear_theory_of_its_integrator(name, tmp_path):
    """An inviscid standing sound wave (L = 40 dp, three periods) decays at kappa k^2/2 minus the
    half-step update's omega^2 dt/4 growth: within 10 % of the larger of the two (the paper's
    delta 0.1 at CFL 0.2 nearly cancels them, so its net decay is near zero), and the frequency
    within 3 % of c0 k. Measured: every case within 4 % (lammps README, Standing wave)."""
    r = sph_verify.standing_wave_decay(STANDING_WAVE_CASES[name], tmp_path)
    scale = max(r["diffusion_decay"], abs(r["diffusion_decay"] - r["decay_theory"]))
    assert abs(r["decay"] - r["decay_theory"]) <= 0.1 * scale, r
    assert abs(r["omega"] / r["omega_theory"] - 1) < 0.03, r


def test_deltaplus_shift_removes_the_start_disorder_and_keeps_the_pipe_profile(tmp_path):
    """The R = 8 dp pipe started 0.1 dp off the lattice, 0.3 R^2/nu: with scheme deltaplus the
    cross-stream velocity RMS ends below half the paper WCSPH's (measured 1.4e-4 against 5.3e-4
    of u_max; with shift_factor 1e-4 deltaplus gives WCSPH's to 4 digits), and the profile keeps
    the mDBC pipe's bounds, RMS error <= 3 % and slip <= 2.5 % of u_max (measured 2.2 / 2.0 %)."""
    paper = sph_verify.pipe_poiseuille(8, "mdbc", tmp_path / "paper", jitter=0.1)
    plus = sph_verify.pipe_poiseuille(8, "mdbc", tmp_path / "plus", jitter=0.1, scheme="deltaplus",
                                      integrator="predict")
    assert plus["cross_rms"] < 0.5 * paper["cross_rms"], (plus, paper)
    assert plus["rms_error"] <= 0.03 and plus["slip"] <= 0.025, plus


@pytest.mark.parametrize("change,message", [
    ((" shift_velocity 1.0", ""), "scheme deltaplus needs shift_velocity > 0"),
    (("shift_ale gradient", "shift_ale eulerian"), "shift_ale eulerian: use gradient, conservative or none"),
    (("shift_cap 0.5", "shift_cap 0"), "needs shift_cap > 0, got 0"),
    (("scheme deltaplus", "scheme deltaplus porosity yes"), "porosity yes is coupled to scheme wcsph or edac"),
])
def test_deltaplus_bad_input_is_a_lammps_error_naming_the_keyword(change, message, tmp_path):
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.25, mu=0.1, scheme="deltaplus", integrator="predict")
    text = pipe(fluid, 4, 4, 1, body_force=1.0)
    assert change[0] in text
    with pytest.raises(RuntimeError) as err:
        run_input(text.replace(change[0], change[1], 1), tmp_path)
    assert message in str(err.value)


def test_compact_lists_match_the_full_lists(tmp_path):
    """The compact lists (pairs within 2h + skin, ghost nodes within 2h + skin, filtered once per
    neighbour build) hold every pair the passes use: a pipe with mDBC walls in one type per
    layer, 150 steps from the parabola with several neighbour builds, gives the `lists full`
    answer to round-off (measured: identical)."""
    fluid = SPHFluid(rho0=1.0, c0=10.0, dp=0.2, mu=0.05, wall="mdbc")
    text = pipe(fluid, 5, 4, 150, body_force=2.0)
    full = text.replace("wall mdbc", "lists full wall mdbc", 1)
    assert full != text
    a = run_input(text, tmp_path / "compact")
    b = run_input(full, tmp_path / "full")
    assert int(a["log"].split("Neighbor list builds = ")[-1].split()[0]) >= 3
    for key in ("x", "vx", "vy", "rho", "mu_eff"):
        scale = np.abs(b[key]).max()
        assert np.abs(a[key] - b[key]).max() <= 1e-12 * scale, key
    assert np.abs(a["vx"]).max() > 0.1  # the flow moved


def test_hybrid_sph_sphere_matches_sph(tmp_path):
    """atom_style hybrid sph sphere (per-atom mass) gives the plain sph run's answer."""
    fluid = SPHFluid(rho0=1.0, c0=5.0, dp=0.05, hbp=(0.1, 0.8, 0.2, 100.0, 2.0))
    a = run_input(channel(fluid, 20, 4, 100, body_force=1.0), tmp_path / "sph")
    hybrid = SPHFluid(**{**fluid.__dict__, "atom_style": "hybrid sph sphere"})
    b = run_input(channel(hybrid, 20, 4, 100, body_force=1.0), tmp_path / "hybrid")
    assert np.abs(a["vx"] - b["vx"]).max() <= 1e-12 * np.abs(a["vx"]).max()
