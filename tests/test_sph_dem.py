"""fix sph/dem/couple (SPH-DEM, unresolved) against theory, with real LAMMPS runs in the periodic
box of sph_dem_cases. CI sizes (a few seconds each on 2 cores); the larger boxes and the
references behind the tolerances are in solver_adapters/lammps/README.md ("SPH-DEM coupling:
verification"). SI units: d = 4 mm spheres, rho_f 1000, rho_s 1500, fluid spacing d/2, hc 1.5 d.
"""

import functools
import re

import numpy as np
import pytest

from solver_adapters.lammps import plugin
from solver_adapters.lammps.sph_dem_cases import (Coupled, box, difelice_drag, garside_n, hasimoto, kernel, kernel_transform,
                                                  kernel_inside_cylinder, oseen_factor, periodic_oseen_settling, porosity, random_spheres,
                                                  richardson_zaki_n, run_box, self_interaction, suspension_factor,
                                                  terminal_velocity, timestep, viscosity_for)

pytestmark = [pytest.mark.solver, pytest.mark.lammps]

D, RHO_F, RHO_S = 0.004, 1000.0, 1500.0


@pytest.fixture(scope="module", autouse=True)
def built_plugin():
    return plugin.build()


def scene(re_p, c0_over_u=10.0, **kw):
    """The box fluid and spheres at the viscosity that makes a lone sphere settle at Re_p."""
    mu = viscosity_for(re_p, D, RHO_F, RHO_S)
    u = terminal_velocity(Coupled(rho_f=RHO_F, mu=mu, dp=D / 2, c0=1.0, d=D, rho_s=RHO_S, hc=1.5 * D))
    return Coupled(rho_f=RHO_F, mu=mu, dp=D / 2, c0=max(c0_over_u * u, 0.05), d=D, rho_s=RHO_S, hc=1.5 * D, **kw), u


def log_line(log):
    return next(line for line in log.splitlines() if line.startswith("sph/dem/couple:"))


# --------------------------------------------------------------------------- the Oseen factor


def test_oseen_table_matches_independent_quadrature(tmp_path):
    """The plugin's Fourier-space kappa equals its radial one (the Stokes limit of the Oseen
    integral, g -> 4/(3 k^2)) and this module's independent quadrature, and its phi(Re_h) table
    matches scipy quadrature of the angular integral to 1e-6 (the table's log interpolation)."""
    c, _ = scene(0.1)
    L = 8 * D
    out = run_box(box(c, L, [[L / 2] * 3], 0, workdir=tmp_path), tmp_path)
    words = log_line(out["log"]).split()
    kappa, kappa_fourier = float(words[words.index("kappa") + 1]), float(words[words.index("kappa_fourier") + 1])
    assert abs(kappa_fourier / kappa - 1) < 1e-7 and abs(self_interaction() / kappa - 1) < 1e-7
    phis = [float(v) for v in words[-4:]]
    for re_h, phi in zip((0.1, 1.0, 10.0, 100.0), phis):
        assert abs(phi - oseen_factor(re_h)) < 1e-6 * max(phi, 0.1), f"phi({re_h}) {phi} vs {oseen_factor(re_h)}"
    assert 1 > phis[0] > phis[1] > phis[2] > phis[3] > 0


def test_suspension_table_matches_independent_quadrature(tmp_path):
    """The plugin's `suspension` factor u_S / u0 (Percus-Yevick S(k) in its closed form inside the
    Oseen integral) equals this module's quadrature of the PY direct correlation at solid 0.1 and
    0.3, Re_h 1e-3 and 1, to 1e-5; it falls with the solid fraction and with Re_h, and its Stokes
    value is near S(0) = (1 - phi)^4 / (1 + 2 phi)^2 (the neighbours' disturbance is long-wave)."""
    c, _ = scene(0.1, self_correction="suspension")
    L = 8 * D
    spheres = random_spheres(20, D, L, seed=3)
    log = run_box(box(c, L, spheres, 0, workdir=tmp_path), tmp_path)["log"]
    line = next(x for x in log.splitlines() if x.startswith("sph/dem/couple: suspension"))
    words = line.split()
    d_hc = float(words[words.index("d/hc") + 1])
    assert abs(d_hc - D / c.hc) < 1e-9
    at = [i for i, w in enumerate(words) if w == "0.3"][0] + 1
    stokes = [float(words[at]), float(words[at + 1])]
    re1 = [float(words[-2]), float(words[-1])]
    for solid, s0, s1 in zip((0.1, 0.3), stokes, re1):
        ref0, ref1 = suspension_factor(solid, d_hc, 1e-3), suspension_factor(solid, d_hc, 1.0)
        assert abs(s0 / ref0 - 1) < 1e-5 and abs(s1 / ref1 - 1) < 1e-5, (solid, s0, ref0, s1, ref1)
        assert s1 < s0 < 1
        assert abs(s0 / ((1 - solid) ** 4 / (1 + 2 * solid) ** 2) - 1) < 0.1
    assert stokes[1] < stokes[0]


# --------------------------------------------------------------------------- (1) single sphere

# Re_p: (c0 / U, duration in viscous times (2 hc)^2 / nu, allowed drift of the last quarter); at
# Re_p 10 the wake of the periodic image settles over about a viscous time, so the CI run stops
# at 0.6 of it, 2 % short of the steady speed (README)
SETTLING = {0.1: (10.0, 2.0, 0.01), 1.0: (3.0, 2.0, 0.01), 10.0: (3.0, 0.6, 0.02)}


# Re_p 10 needs about one viscous time of the periodic wake (33 s): not in `make test`
@pytest.mark.parametrize("re_p", [pytest.param(r, marks=pytest.mark.slow) if r >= 10 else r for r in sorted(SETTLING)])
def test_single_sphere_terminal_velocity(re_p, tmp_path):
    """One sphere per periodic box of 8 d settles at the model's linear-theory speed (Di Felice
    slip plus the Oseen lattice sum of its images, periodic_oseen_settling; Hasimoto's factor in
    the Stokes limit) within 5 %, in a steady state (the last quarter drifts < 1 %, 2 % at Re_p 10)."""
    c0_over_u, viscous_times, steady = SETTLING[re_p]
    c, u_t = scene(re_p, c0_over_u)
    L = 8 * D
    dt, _ = timestep(c, u_t, contacts=False, drag_fraction=0.5)
    steps = int(viscous_times * (2 * c.hc) ** 2 * c.rho_f / c.mu / dt)
    text = box(c, L, [[L / 2] * 3], steps, every=max(1, steps // 40), dt=dt, workdir=tmp_path)
    s = run_box(text, tmp_path)["series"]
    last = slice(3 * len(s["t"]) // 4, None)
    v = -np.mean(s["vsz"][last] - s["ufz"][last])    # relative to the mean fluid
    drift = abs(s["vsz"][-1] / s["vsz"][last][0] - 1)
    ref = periodic_oseen_settling(c, L)
    assert drift < steady, f"Re_p {re_p}: not steady, last quarter drifts {drift:.3%}"
    assert abs(v / ref - 1) < 0.05, (f"Re_p {re_p}: v {v:.5g} vs linear theory {ref:.5g} ({v / ref - 1:+.2%}); "
                                    f"U_DF {u_t:.5g}, Hasimoto x U_DF {hasimoto(c.volume / L**3) * u_t:.5g}")
    if re_p < 0.5:    # Stokes: Hasimoto applies
        assert abs(v / (hasimoto(c.volume / L**3) * u_t) - 1) < 0.05


# --------------------------------------------------------------------------- (2) hindered settling


@functools.cache
def hindered(cs, correction, workdir, scheme="paper"):
    """Random non-overlapping spheres at solid fraction cs in a periodic box of 6 d at Re_p 0.1,
    with the mixture pressure gradient on them: the mean settling speed in the zero-volume-flux
    frame, eps |u_f - u_s| over the second half of 0.3 viscous times, over Richardson-Zaki's
    U_t eps^n (n 4.65), and the series."""
    c, u_t = scene(0.1, self_correction=correction)
    L = 6 * D
    n = int(round(cs * L**3 / c.volume))
    spheres = random_spheres(n, D, L, seed=7)
    dt, _ = timestep(c, u_t, contacts=True, drag_fraction=0.5)
    steps = int(0.3 * (2 * c.hc) ** 2 * c.rho_f / c.mu / dt)
    text = box(c, L, spheres, steps, every=max(1, steps // 20), dt=dt, workdir=workdir, mixture_buoyancy=True,
               scheme=scheme)
    s = run_box(text, workdir)["series"]
    eps = 1 - n * c.volume / L**3
    last = slice(len(s["t"]) // 2, None)
    v = eps * -np.mean(s["vsz"][last] - s["ufz"][last])
    return v / (u_t * eps ** richardson_zaki_n(0.1)), u_t * eps ** garside_n(0.1) / (u_t * eps ** richardson_zaki_n(0.1)), s


@pytest.fixture(scope="module")
def hindered_dir(tmp_path_factory):
    return tmp_path_factory.mktemp("hindered")


@pytest.mark.parametrize("cs, scheme", [(0.1, "paper"), (0.3, "paper"),
                                        pytest.param(0.3, "edac", marks=pytest.mark.slow)])
def test_hindered_settling_richardson_zaki(cs, scheme, hindered_dir):
    """With `self_correction suspension` the mean settling speed in the zero-volume-flux frame is
    Richardson & Zaki's U_t eps^n (n 4.65 at Re_p 0.1) within 10 %, and steady: its last two
    samples differ by less than 1 %."""
    ratio, garside, s = hindered(cs, "suspension", hindered_dir / f"suspension{cs}{scheme}", scheme)
    assert abs(ratio - 1) < 0.10, f"C_s {cs} {scheme}: eps|u_f - u_s| / Richardson-Zaki {ratio:.4f} (Garside {garside:.4f})"
    last = -(s["vsz"][-2:] - s["ufz"][-2:])
    assert abs(last[1] / last[0] - 1) < 0.01, f"C_s {cs}: not steady, {last}"
    assert np.all(s["uncorrected"] == 0)


@pytest.mark.slow
@pytest.mark.parametrize("cs", [0.1, 0.3])
def test_own_correction_counts_the_neighbours_hindrance_twice(cs, hindered_dir):
    """The reason for `suspension`: with `own` alone the spheres settle well below Richardson-Zaki,
    as the linear theory says, 1 - (1 - u_S/u0) M(0) beta (M(0) beta the own correction's gain
    from Di Felice's Stokes drag at the box's voidage): the fluid resolves the neighbours'
    drag, which the voidage term of the drag counts again (README: measured 0.71 and 0.22, theory
    0.76 and 0.20)."""
    own, _, _ = hindered(cs, "own", hindered_dir / f"own{cs}")
    c, u_t = scene(0.1)
    eps = 1 - cs
    slip = u_t * eps ** (richardson_zaki_n(0.1) - 1)    # Richardson-Zaki's slip, eps w = U_t eps^n
    beta = difelice_drag(slip, eps, D, RHO_F, c.mu) / slip
    m_beta = self_interaction() / (6 * np.pi * c.mu * c.hc) * beta
    theory = 1 - (1 - suspension_factor(cs, D / c.hc)) * m_beta
    assert own < 0.8 and abs(own - theory) < 0.07, f"C_s {cs}: own {own:.4f}, theory {theory:.4f}"


# --------------------------------------------------------------------------- (3) momentum


@pytest.mark.parametrize("scheme", ["paper", "edac"])
def test_momentum_conserved_without_gravity(scheme, tmp_path):
    """No gravity, random fluid and sphere velocities, 10 % solids: the total momentum of fluid
    plus spheres stays at its start (zero) to 1e-10 of sum m|v| over 1000 steps (EDAC without
    its average-pressure correction, which is not antisymmetric)."""
    c, u_t = scene(1.0)
    L = 6 * D
    spheres = random_spheres(int(round(0.1 * L**3 / c.volume)), D, L, seed=3)
    dt, _ = timestep(c, 5 * u_t, contacts=True)
    text = box(c, L, spheres, 1000, every=100, gravity=False, fluid_velocity=0.3 * u_t, solid_velocity=u_t,
               dt=dt, workdir=tmp_path, scheme=scheme, bql=False)
    out = run_box(text, tmp_path)
    s = out["series"]
    p = np.sqrt(s["px"] ** 2 + s["py"] ** 2 + s["pz"] ** 2)
    assert s["step"][-1] == 1000 and np.all(s["pabs"] > 0)
    assert np.max(p / s["pabs"]) < 1e-10, f"|P| / sum m|v| up to {np.max(p / s['pabs']):.2e}"
    assert abs(s["pabs"][-1] / s["pabs"][0] - 1) > 1e-3    # the coupling did exchange momentum
    if scheme == "edac":    # mean_pressure pinned holds the fluid's mean, the spheres left out
        p_fluid = out["esph"][out["type"] == 1]
        assert np.max(np.abs(p_fluid)) > 0 and abs(np.mean(p_fluid)) < 1e-9 * np.max(np.abs(p_fluid))


# --------------------------------------------------------------------------- the fluid's volume


def mean_true_density(out):
    """The fluid's mass over its true volume sum m eps / rho."""
    f = out["type"] == 1
    m, eps, rho = out["mass"][f], out["eps"][f], out["rho"][f]
    return float(np.sum(m) / np.sum(m * eps / rho))


def test_hold_volume_holds_the_fluids_mean_true_density(tmp_path):
    """Spheres settling through the paper scheme's fluid in a periodic box (closed): its mean true
    density (mass over sum m eps / rho) drifts from rho0 by itself, and `hold_volume D` holds it at
    rho0 (1 + D) to round-off; the density differences, which drive the flow, stay the free run's."""
    c, u_t = scene(1.0)
    L = 6 * D
    spheres = random_spheres(int(round(0.1 * L**3 / c.volume)), D, L, seed=3)
    runs = {}
    for hold in (None, 0.0, 1e-3):
        work = tmp_path / f"hold{hold}"
        runs[hold] = run_box(box(c, L, spheres, 600, every=100, workdir=work, hold_volume=hold), work)
    drift = {hold: mean_true_density(out) / (c.rho_f * (1 + (hold or 0.0))) - 1 for hold, out in runs.items()}
    assert abs(drift[None]) > 1e-8, f"the free run's drift {drift[None]:.2e} is no test of the hold"
    assert abs(drift[0.0]) < 1e-12 and abs(drift[1e-3]) < 1e-12, drift

    def spread(out):
        f = out["type"] == 1
        true = out["rho"][f] / out["eps"][f]
        return float(np.std(true) / np.mean(true))

    assert spread(runs[None]) > 0
    for hold in (0.0, 1e-3):
        assert abs(spread(runs[hold]) / spread(runs[None]) - 1) < 0.2, (hold, spread(runs[hold]), spread(runs[None]))


# --------------------------------------------------------------------------- the fluid stress on a sphere


@pytest.mark.parametrize("scheme", ["paper", "edac"])
def test_pressure_gradient_force_is_the_true_gradient(scheme, tmp_path):
    """Fluid at rest with a pressure wave p = A sin(k x) through random spheres at 20 % (no
    self-correction, so no slip and no drag): at step 0 each sphere's coupling force is V_p times
    the Shepard mean, over the fluid particles within 2 hc (weights V_b W), of -dp/dx smoothed by
    the pair kernel, within 2 % (EDAC 3 %) in the least-squares slope over the spheres. The pair's force on a fluid particle is its
    geometric volume times -grad p, so the force density is that force over m/rho, with no eps
    (which would read the gradient 1/eps, about 25 % too large here)."""
    c, _ = scene(1.0, self_correction="no")
    L = 24 * c.dp
    spheres = random_spheres(int(round(0.2 * L**3 / c.volume)), D, L, seed=5)
    B = c.c0**2 * c.rho_f / 7.0
    A, k = 1e-3 * B, 2 * np.pi / L
    wave = lambda x: A * np.sin(k * x[:, 0])    # noqa: E731
    if scheme == "paper":    # the Tait EOS's density of the wave
        text = box(c, L, spheres, 0, gravity=False, workdir=tmp_path, true_density=lambda x: (1.0 + wave(x) / B) ** (1 / 7))
    else:
        text = box(c, L, spheres, 0, gravity=False, workdir=tmp_path, scheme="edac", pressure=wave)
    out = run_box(text, tmp_path)
    fluid, solid = out["type"] == 1, out["type"] == 2
    xf = np.stack([out[a][fluid] for a in "xyz"], axis=1)
    vol = out["mass"][fluid] / (out["eps"][fluid] * c.rho_f * (1.0 + A * np.sin(k * xf[:, 0]) / B) ** (1 / 7))
    if scheme == "edac":
        vol = np.full_like(vol, c.dp**3)    # the summation density of the lattice, near enough for weights
    # the SPH gradient of the wave is the kernel-smoothed one: the pair kernel's transform at k h
    grad = -A * k * np.cos(k * xf[:, 0]) * kernel_transform(k * c.h)[0]
    expect = []
    for p in np.stack([out[a][solid] for a in "xyz"], axis=1):
        d = xf - p
        d -= L * np.round(d / L)
        w = vol * kernel(np.linalg.norm(d, axis=1), c.hc)
        expect.append(c.volume * np.sum(w * grad) / np.sum(w))
    expect, got = np.array(expect), out["fcx"][solid]
    slope = float(np.dot(expect, got) / np.dot(expect, expect))
    # EDAC's volumes come from its summation density, which smooths eps over h
    tolerance = 0.02 if scheme == "paper" else 0.03
    assert abs(slope - 1) < tolerance, f"force / V_p <-dp/dx> slope {slope:.4f} (1/<eps> {1 / np.mean(out['eps'][fluid]):.4f})"
    assert np.max(np.abs(got - slope * expect)) < 0.1 * np.max(np.abs(expect))


# --------------------------------------------------------------------------- (5) porosity


def test_porosity_of_a_uniform_packing(tmp_path):
    """Random spheres at 20 %: the mean fluid porosity is 1 - C_s within 1 %, and the Python
    porosity() equals the plugin's d_sph_eps at step 0 to 1e-12."""
    c, _ = scene(1.0)
    L = 6 * D
    n = int(round(0.2 * L**3 / c.volume))
    spheres = random_spheres(n, D, L, seed=5)
    out = run_box(box(c, L, spheres, 0, workdir=tmp_path), tmp_path)
    fluid = out["type"] == 1
    pts = np.stack([out["x"], out["y"], out["z"]], axis=1)[fluid]
    expect = porosity(pts, spheres, [D] * n, c.hc, box=(L, L, L), eps_min=c.eps_min)
    assert np.max(np.abs(out["eps"][fluid] - expect)) < 1e-12
    cs = n * c.volume / L**3
    assert abs(np.mean(out["eps"][fluid]) / (1 - cs) - 1) < 0.01, f"mean eps {np.mean(out['eps'][fluid]):.5f} vs {1 - cs:.5f}"
    assert np.std(out["eps"][fluid]) > 0.01    # a real field, not a constant


@functools.lru_cache(maxsize=1)
def cylinder_packing(cs=0.3, seed=4):
    """A homogeneous random packing (periodic box of 11 d) cut to the cylinder r < 4 d along x
    through the box's centre: the spheres may cross r = 4 d, so the solid is uniform up to it."""
    c, _ = scene(1.0)
    R, L = 4 * D, 11 * D
    every = random_spheres(int(round(cs * L**3 / c.volume)), D, L, seed=seed)
    return R, L, every[np.hypot(every[:, 1] - L / 2, every[:, 2] - L / 2) < R]


@pytest.mark.parametrize("wall, tolerance", [("renormalise", 2e-5), ("mirror", 1e-12)])
def test_porosity_of_a_uniform_packing_up_to_the_wall(wall, tolerance, tmp_path):
    """A uniform 30 % solid in a cylinder: with `wall_correction renormalise` or `mirror` about it
    the mean porosity in each radial band (out to the outermost, 0.9 R to R) is 1 - C_s within
    2 %, where the cut kernel without it reads 11 % and 20 % too much fluid in the outer two
    (lammps README, "SPH-DEM coupling: verification"). The plugin's eps equals porosity()'s: for
    renormalise within 2e-5 (its kernel table is an independent quadrature), for mirror to
    round-off. The box side leaves 2 hc between the cylinder and its periodic images."""
    c, _ = scene(1.0)
    R, L, spheres = cylinder_packing()
    text = box(c, L, spheres, 0, workdir=tmp_path)
    keywords = f"wall_correction {wall} wall_cylinder x {L / 2!r} {L / 2!r} {R!r}"
    out = run_box(text.replace("self_correction suspension", f"self_correction suspension {keywords}"), tmp_path)
    centre = np.array([0.0, L / 2, L / 2])
    pts = np.stack([out["x"], out["y"], out["z"]], axis=1) - centre
    inside = (out["type"] == 1) & (np.hypot(pts[:, 1], pts[:, 2]) < R)
    pts, eps, spheres = pts[inside], out["eps"][inside], spheres - centre
    n = len(spheres)
    cs = n * c.volume / (np.pi * R**2 * L)
    expect = porosity(pts, spheres, [D] * n, c.hc, box=(L, 1e30, 1e30), eps_min=c.eps_min, cylinder_R=R, wall=wall)
    assert np.max(np.abs(eps - expect)) < tolerance
    cut = porosity(pts, spheres, [D] * n, c.hc, box=(L, 1e30, 1e30), eps_min=c.eps_min)
    r = np.hypot(pts[:, 1], pts[:, 2]) / R
    for lo, hi in ((0.0, 0.5), (0.5, 0.8), (0.8, 0.9), (0.9, 1.0)):
        band = (r >= lo) & (r < hi)
        assert abs(np.mean(eps[band]) / (1 - cs) - 1) < 0.02, (lo, hi, np.mean(eps[band]), 1 - cs)
    outer = r >= 0.9
    assert np.mean(cut[outer]) / (1 - cs) - 1 > 0.1    # the uncorrected kernel fails this test
    if wall == "renormalise":
        words = next(line for line in out["log"].splitlines()
                     if line.startswith("sph/dem/couple: wall_correction")).split()
        at_wall = float(words[words.index("wall") + 1])
        assert at_wall == pytest.approx(kernel_inside_cylinder([R], R, c.hc)[0], abs=1e-6) and 0.4 < at_wall < 0.5


# --------------------------------------------------------------------------- (6) bad input


def bad_input(tmp_path, change):
    c, _ = scene(1.0)
    L = 8 * D
    text = box(c, L, [[L / 2] * 3], 10, workdir=tmp_path)
    pattern, new = change
    changed = re.sub(pattern, new, text, count=1)
    assert changed != text
    with pytest.raises(RuntimeError) as err:
        run_box(changed, tmp_path)
    return str(err.value)


BAD = {
    "missing group": ((r"solid solid hc", "solid grains hc"), "sph/dem/couple solid: no group grains"),
    "hold beyond 1 %": ((r"sph/wendland/integrate", "sph/wendland/integrate hold_volume 0.5"),
                        "sph/wendland/integrate hold_volume 0.5 must be between 0 and 0.01"),
    "hold no value": ((r"sph/wendland/integrate\n", "sph/wendland/integrate hold_volume\n"),
                      "Illegal fix sph/wendland/integrate hold_volume: needs a value"),
    "hc zero": ((r" hc \S+", " hc 0"), "sph/dem/couple needs hc > 0"),
    "unknown correction": ((r"self_correction suspension", "self_correction pairs"),
                           "sph/dem/couple self_correction must be suspension, own, yes (= own) or no, got pairs"),
    # a sphere of 5 mm beside the box's d = 4 mm one (the new atom's ID is the atom count)
    "two diameters": ((r"\nrun ", "\ncreate_atoms 2 single 0.001 0.001 0.001 units box\nvariable nid equal count(all)\n"
                       "set atom ${nid} diameter 0.005 density 1500\ngroup solid type 2\nrun "),
                      "self_correction suspension needs spheres of one diameter"),
    "after a force fix": ((r"fix couple all sph/dem/couple",
                           "fix early all setforce NULL NULL NULL\nfix couple all sph/dem/couple"),
                          "sph/dem/couple must be defined before fix early"),
    "pair without porosity": ((r" porosity yes", ""), "sph/dem/couple needs pair sph/wendland with porosity yes"),
    "edac without the porosity rate": ((r" porosity yes", " porosity yes scheme edac wall mdbc"),
                                       "scheme edac porosity yes needs per-atom double d_sph_deps"),
    "deltaplus with porosity": ((r" porosity yes", " porosity yes scheme deltaplus shift_velocity 0.1"),
                                "porosity yes is coupled to scheme wcsph or edac"),
    "unknown wall correction": ((r"self_correction suspension", "self_correction suspension wall_correction image"),
                                "sph/dem/couple wall_correction must be none, renormalise or mirror, got image"),
    "renormalise without a cylinder": ((r"self_correction suspension",
                                        "self_correction suspension wall_correction renormalise"),
                                       "wall_correction renormalise needs wall_cylinder x|y|z C1 C2 R"),
    "mirror without a cylinder": ((r"self_correction suspension", "self_correction suspension wall_correction mirror"),
                                  "wall_correction mirror needs wall_cylinder x|y|z C1 C2 R"),
    "cylinder axis": ((r"self_correction suspension", "self_correction suspension wall_cylinder r 0 0 0.01"),
                      "sph/dem/couple wall_cylinder axis must be x, y or z, got r"),
    "cylinder radius": ((r"self_correction suspension", "self_correction suspension wall_cylinder x 0 0 -1"),
                        "sph/dem/couple wall_cylinder needs a radius > 0, got -1"),
    "cylinder inside the support": ((r"self_correction suspension",
                                     "self_correction suspension wall_correction renormalise wall_cylinder x 0 0 0.01"),
                                    "needs a wall_cylinder radius above the support 2 hc"),
    "cylinder short": ((r"self_correction suspension", "self_correction suspension wall_cylinder x 0 0"),
                       "Illegal fix sph/dem/couple wall_cylinder: needs x|y|z C1 C2 R"),
}


@pytest.mark.parametrize("name", sorted(BAD))
def test_bad_input_is_a_lammps_error_naming_the_keyword(name, tmp_path):
    change, message = BAD[name]
    assert message in bad_input(tmp_path, change)


# --------------------------------------------------------------------------- MPI


@pytest.mark.parametrize("scheme", ["paper", pytest.param("edac", marks=pytest.mark.slow)])
def test_two_mpi_ranks_reproduce_serial(scheme, tmp_path):
    """Four settling spheres in a box of 8 d split across 2 ranks, with the suspension correction:
    positions and velocities of fluid and spheres agree with the serial run to 1e-8 relative after
    200 steps, so the ghost exchange of porosity, fluid fields and reaction is complete."""
    c, u_t = scene(1.0, self_correction="suspension")
    L = 8 * D
    spheres = [[0.3 * L, 0.5 * L, 0.5 * L], [0.52 * L, 0.45 * L, 0.5 * L], [0.5 * L, 0.2 * L, 0.8 * L],
               [0.9 * L, 0.9 * L, 0.1 * L]]    # across the split, at it, and across the periodic seam
    hold = 1e-3 if scheme == "paper" else None    # the fluid volume's sum over the ranks too
    text = box(c, L, spheres, 200, every=50, workdir=tmp_path / "np1", scheme=scheme, hold_volume=hold)
    serial = run_box(text, tmp_path / "np1")
    parallel = run_box(box(c, L, spheres, 200, every=50, workdir=tmp_path / "np2", scheme=scheme, hold_volume=hold),
                       tmp_path / "np2", nprocs=2)
    assert "2 MPI processor grid" in parallel["log"]
    for key in ("x", "y", "z", "vx", "vy", "vz", "eps", "rho"):
        scale = np.abs(serial[key]).max()
        diff = np.abs(serial[key] - parallel[key]).max()
        assert diff <= 1e-8 * scale, f"{key}: serial vs 2 ranks differ by {diff:.2e} (scale {scale:.2e})"
    assert np.abs(serial["vz"][serial["type"] == 2]).min() > 0.1 * u_t    # the spheres did move
