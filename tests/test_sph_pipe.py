"""The LAMMPS SPH pipe adapter: rendered input text, stability bounds, and real runs at D/dp 10.

The real runs are CI-sized (a 30 s budget at D/dp 10, 4 dp section, 1 024 particles): Re 20
reaches steady state there in about 17 s on an idle core (solver_adapters/lammps/README.md),
but on shared cores the smoke run may still end `over_budget`; what is asserted is what must
hold either way.
"""

import dataclasses
import json
import math
import re

import numpy as np
import pytest

from pipebench.binning import bin_profile
from pipebench.campaign import workflow_config
from analysis.errors import profile_errors
from pipebench.pipeline import run_case
from pipebench.result import REQUIRED_ATTRS
from pipebench.scene import build_scene
from references.laminar import laminar_profile
from solver_adapters.lammps import plugin, render, run
from solver_adapters.lammps.drive import (FIRST_CHUNK, FluxController, profile_flux, sampling_se, window_change,
                                          window_steady)
from solver_adapters.lammps.pipe import (CFL, MIXING_NU_BOUND, VISCOUS, jitter_fluid, lattice, particle_reynolds, pipe_numbers,
                                        stiffened_sound_speed,
                                        wall_layer_types)
from solver_adapters.lammps.sph_cases import SPHFluid, timestep


def scene(config, case, level="L0"):
    return build_scene(config, case, "sph", level)


def les(sc):
    """A turbulent scene with the paper's LES closure: the preset's closure settings dropped."""
    closure = {"sps_length", "sps_form", "sps_damping", "wall_function"}
    return dataclasses.replace(sc, settings={k: v for k, v in sc.settings.items() if k not in closure})


def rendered(config, case, tmp_path):
    render(scene(config, case), tmp_path / case)
    return (tmp_path / case / "in.lmp").read_text()


def test_input_holds_only_what_the_scene_needs(config, tmp_path):
    newt = rendered(config, "newt_re20", tmp_path)
    hb = rendered(config, "hb_n06", tmp_path)
    turb = rendered(config, "turb_re4500", tmp_path)
    assert newt.startswith(f"plugin load {plugin.plugin_path()}\n")
    for text in (newt, hb, turb):
        assert "gran" not in text and "sphere" not in text  # single phase: no granular styles
        assert "wall mdbc" in text and "comm_modify vel yes" in text
    assert "viscosity newtonian 0.001" in newt and "hbp" not in newt and "sps" not in newt
    assert "sps yes" in turb and "hbp" not in turb
    # eq. 16 with the paper's m = 10 and the explicit cap
    p = pipe_numbers(scene(config, "hb_n06"))
    assert f"viscosity hbp 0.2 0.6 3.0 10.0 {p.hbp[4]!r}" in hb and "sps" not in hb
    assert "gravity" not in newt.replace("fix drive fluid gravity", "")  # single phase: off
    # one type per wall layer (own wall-fluid cutoff), per-type neighbour stencils
    assert "wall mdbc wall_type 2 wall_type 3 wall_type 4 wall_type 5" in newt
    assert "group wall type 2:5" in newt and " multi\n" in newt


def test_deltaplus_scene_renders_its_shifting_and_rejects_bad_settings(config, tmp_path):
    """scheme deltaplus: the WCSPH keywords plus the shift at the scene's u_max with the regime
    defaults, the predicted update; a bad setting names case, field and allowed range."""
    sc = scene(config, "newt_re20")
    plus = dataclasses.replace(sc, settings={**sc.settings, "scheme": "deltaplus"})
    render(plus, tmp_path / "plus")
    text = (tmp_path / "plus" / "in.lmp").read_text()
    p = pipe_numbers(plus)
    assert (f"diffusion fourtakas delta 0.1 scheme deltaplus shift_velocity {p.u_max!r} shift_factor 1.0 "
            f"shift_cap 0.5 shift_ale gradient mean_density zero") in text
    assert "sph/wendland/integrate predict" in text and "scheme edac" not in text
    for key, value, allowed in (("shift_cap", 2.0, "(0, 1]"), ("shift_factor", 0, "(0, 10]"),
                                ("shift_ale", "eulerian", "gradient, conservative, none"),
                                ("mean_density", "held", "zero, free")):
        bad = dataclasses.replace(sc, settings={**sc.settings, "scheme": "deltaplus", key: value})
        with pytest.raises(ValueError, match=rf"case 'newt_re20': field '{key}' = .* {re.escape(allowed)}"):
            pipe_numbers(bad)


def test_van_driest_damping_renders_the_pipe_wall_and_rejects_bad_settings(config, tmp_path):
    """sps_damping van_driest: A+ 26 and the correlation's u_tau = sqrt(tau_w / rho) with the pipe
    wall (axis x, radius R) on a turbulent scene, nothing on a laminar one; a bad value names
    case, field and the allowed values."""
    turb, lam = les(scene(config, "turb_re4500")), scene(config, "newt_re20")
    for sc, name in ((turb, "turb"), (lam, "lam")):
        damped = dataclasses.replace(sc, settings={**sc.settings, "sps_damping": "van_driest"})
        render(damped, tmp_path / name)
    u_tau = math.sqrt(turb.wall_shear_stress / turb.rheology.rho)
    p = pipe_numbers(turb)
    assert (f"sps yes sps_damping van_driest 26.0 {u_tau!r} wall_cylinder x 0 0 {p.R!r}"
            in (tmp_path / "turb" / "in.lmp").read_text())
    assert "sps" not in (tmp_path / "lam" / "in.lmp").read_text()
    undamped = dataclasses.replace(turb, settings={**turb.settings, "sps_damping": "none"})
    assert pipe_numbers(undamped).sps_damping == ()
    bad = dataclasses.replace(turb, settings={**turb.settings, "sps_damping": "wall"})
    with pytest.raises(ValueError, match=r"case 'turb_re4500': field 'sps_damping' = 'wall' is not one of none, van_driest"):
        pipe_numbers(bad)


def test_nikuradse_length_renders_the_pipe_wall_and_bounds_the_step(config, tmp_path):
    """sps_length nikuradse on a turbulent scene: the keyword beside the damping, with the pipe
    wall, and the eddy viscosity's bound MIXING_NU_BOUND u_tau R added to the viscous bound's nu;
    nothing on a laminar scene; a bad value names case, field and the allowed values."""
    turb, lam = les(scene(config, "turb_re4500")), scene(config, "newt_re20")
    settings = {"sps_length": "nikuradse", "sps_damping": "van_driest"}
    for sc, name in ((turb, "turb"), (lam, "lam")):
        render(dataclasses.replace(sc, settings={**sc.settings, **settings}), tmp_path / name)
    p = pipe_numbers(dataclasses.replace(turb, settings={**turb.settings, **settings}))
    assert (f"sps yes sps_length nikuradse sps_damping van_driest 26.0 {p.sps_damping[1]!r} "
            f"wall_cylinder x 0 0 {p.R!r}") in (tmp_path / "turb" / "in.lmp").read_text()
    assert "sps" not in (tmp_path / "lam" / "in.lmp").read_text()
    smag = pipe_numbers(dataclasses.replace(turb, settings={**turb.settings, "sps_length": "smagorinsky"}))
    nu_t = MIXING_NU_BOUND * math.sqrt(turb.wall_shear_stress / turb.rheology.rho) * turb.geometry.R
    assert math.isclose(p.dt_bounds["viscous"], VISCOUS * p.h**2 / (turb.rheology.K / turb.rheology.rho + nu_t))
    assert p.dt_bounds["viscous"] < smag.dt_bounds["viscous"] / 10
    bad = dataclasses.replace(turb, settings={**turb.settings, "sps_length": "prandtl"})
    with pytest.raises(ValueError, match=r"case 'turb_re4500': field 'sps_length' = 'prandtl' is not one of smagorinsky, nikuradse"):
        pipe_numbers(bad)


def test_sps_form_viscosity_renders_its_keyword_on_turbulent_scenes_only(config, tmp_path):
    """Regime setting sps_form: `viscosity` adds the keyword to the pair line of a turbulent scene
    and to control.json; the default `stress` leaves the pair line as it was; a bad value names
    case, field and the allowed values."""
    import json

    turb, lam = les(scene(config, "turb_re4500")), scene(config, "newt_re20")
    for sc, name, form in ((turb, "visc", "viscosity"), (turb, "stress", "stress"), (lam, "lam", "viscosity")):
        render(dataclasses.replace(sc, settings={**sc.settings, "sps_form": form}), tmp_path / name)
    text = (tmp_path / "visc" / "in.lmp").read_text()
    assert "sps yes sps_form viscosity" in text
    assert json.loads((tmp_path / "visc" / "control.json").read_text())["sps_form"] == "viscosity"
    assert "sps_form" not in (tmp_path / "stress" / "in.lmp").read_text()
    assert (tmp_path / "stress" / "in.lmp").read_text() == text.replace(" sps_form viscosity", "")
    assert "sps" not in (tmp_path / "lam" / "in.lmp").read_text()
    bad = dataclasses.replace(turb, settings={**turb.settings, "sps_form": "tensor"})
    with pytest.raises(ValueError, match=r"case 'turb_re4500': field 'sps_form' = 'tensor' is not one of stress, viscosity"):
        pipe_numbers(bad)


def test_coefh_sets_the_smoothing_length_and_its_bounds(config, tmp_path):
    """Regime setting coefh: h = coefh sqrt(3) dp in the pair line, the acoustic and viscous
    bounds follow h and h^2, the wall layers still fill the support; the schema refuses a value
    out of [0.6, 1.5] and coefh on a solver without the SPH pair, naming the field."""
    from pipebench.config import ConfigError, builtin_config, validate_config

    base = scene(config, "newt_re20")
    narrow = dataclasses.replace(base, settings={**base.settings, "coefh": 0.8})
    p0, p1 = pipe_numbers(base), pipe_numbers(narrow)
    assert p1.h == pytest.approx(0.8 * math.sqrt(3) * p1.dp) and p0.h == pytest.approx(math.sqrt(3) * p0.dp)
    assert p1.dt_bounds["acoustic"] == pytest.approx(0.8 * p0.dt_bounds["acoustic"])
    assert p1.dt_bounds["viscous"] == pytest.approx(0.64 * p0.dt_bounds["viscous"])
    assert p1.n_wall_layers == math.ceil(2 * p1.h / p1.dp) == 3
    render(narrow, tmp_path / "narrow")
    assert " coefh 0.8 " in (tmp_path / "narrow" / "in.lmp").read_text()
    for solver, value, field in (("sph", 2.0, "coefh"), ("sph_dem", 0.8, "coefh")):
        cfg = builtin_config()
        regime = "laminar" if solver == "sph" else "particle_laden"
        cfg["presets"]["default"][solver][regime]["coefh"] = value
        with pytest.raises(ConfigError, match=field):
            validate_config(cfg)


def test_wall_layers_get_their_own_types(config, tmp_path):
    """Type 2 + k holds the walls k dp to (k + 1) dp beyond R, so its longest ghost vector (the
    plugin's wall-fluid reach for that type) is 2 (k + 1) dp, not the deepest layer's."""
    sc = scene(config, "newt_re20")
    p = pipe_numbers(sc)
    pos, types = lattice(p)
    layered = wall_layer_types(p, pos, types)
    assert ((layered == 1) == (types == 1)).all() and set(np.unique(layered)) == {1, 2, 3, 4, 5}
    depth = np.hypot(pos[:, 1], pos[:, 2]) - p.R
    for k in range(p.n_wall_layers):
        d = depth[layered == 2 + k]
        assert k * p.dp < d.min() and d.max() <= (k + 1) * p.dp
    render(sc, tmp_path)
    data = (tmp_path / "pipe.data").read_text()
    assert "5 atom types" in data and "\n5 " in data.split("Masses")[1].split("Atoms")[0]


def test_time_step_is_the_smallest_stability_bound(config):
    """dt is the minimum of the three bounds, the same as sph_cases.timestep, with c0 = 10 U_max
    where the acoustic bound limits; for Bingham tau_y = 7 Pa the viscous bound of the HBP
    plateau K + tau_y m limits, and c0 is raised until the acoustic bound is 2 % above it."""
    for case in ("newt_re20", "newt_re1000", "pl_n06", "bingham_ty7", "turb_re4500"):
        p = pipe_numbers(scene(config, case))
        assert p.c0_mach == pytest.approx(10 * p.u_max)
        assert p.c0 == pytest.approx(p.c0_mach) if p.dt_limit == "acoustic" else p.c0 > 4 * p.c0_mach
        assert p.dt == min(p.dt_bounds.values()) and p.dt_bounds[p.dt_limit] == p.dt
        fluid = SPHFluid(rho0=p.rho0, c0=p.c0, dp=p.dp, mu=p.mu or 0.0, hbp=p.hbp)
        assert p.dt == pytest.approx(timestep(fluid, 3, p.u_max, p.drive), rel=1e-12)
    assert pipe_numbers(scene(config, "newt_re20")).dt_limit == "acoustic"
    p = pipe_numbers(scene(config, "bingham_ty7"))
    assert p.dt_limit == "viscous"
    assert p.hbp[4] == pytest.approx(0.2 + 7 * 10, rel=1e-3)  # plateau K + tau_y m
    assert p.dt == pytest.approx(0.125 * p.h**2 * p.rho0 / p.hbp[4])
    assert p.dt_bounds["acoustic"] == pytest.approx(CFL * p.h / (p.c0 + p.u_max))
    assert p.dt_bounds["acoustic"] == pytest.approx(1.02 * p.dt)  # stiffened at no cost in steps


def test_sound_speed_is_raised_at_most_tenfold_where_viscosity_limits(config):
    """bingham_ty7: 4.9 and 7.4 times 10 U_max at D/dp 10 and 15 (the acoustic bound meets the
    viscous one with 2 % to spare), and the step stays the viscous one; capped at 10 times
    where the viscous bound is tighter still. A Newtonian case keeps 10 U_max."""
    for level, factor in (("L0", 4.89), ("L1", 7.38)):
        p = pipe_numbers(scene(config, "bingham_ty7", level))
        assert p.c0 / p.c0_mach == pytest.approx(factor, rel=0.01) and p.dt_limit == "viscous"
    # h 1, u_max 0.2, viscous bound 0.125 / nu: nu 1 gives 1.02 x 0.2 (0.2 + c0) = 0.125 ...
    assert stiffened_sound_speed(1.0, 0.2, 0.2, 1.0, 0.0) == pytest.approx(0.2 / (1.02 * 0.125) - 0.2)
    # ... and nu 100 a free c0 far beyond ten times 2.0: the cap
    assert stiffened_sound_speed(1.0, 2.0, 0.2, 100.0, 0.0) == pytest.approx(20.0)
    assert stiffened_sound_speed(1.0, 2.0, 0.2, 0.0, 0.0) == 2.0  # no other bound: unchanged


def test_particle_reynolds_number(config):
    """U dp / nu_w: Re / (D/dp) for a Newtonian fluid, laminar or turbulent; the apparent wall
    viscosity for a power law."""
    assert particle_reynolds(scene(config, "newt_re100")) == pytest.approx(10.0)
    assert particle_reynolds(scene(config, "newt_re500", "L1")) == pytest.approx(500 / 15)
    assert particle_reynolds(scene(config, "turb_re4500")) == pytest.approx(4500 / 10, rel=1e-3)
    sc = scene(config, "pl_n06")
    r = sc.rheology
    gamma_w = (3 * r.n + 1) / (4 * r.n) * 8 * sc.U / (2 * sc.geometry.R)  # Rabinowitsch-Mooney
    nu_w = r.K * gamma_w ** (r.n - 1) / r.rho
    assert particle_reynolds(sc) == pytest.approx(sc.U * 2 * sc.geometry.R / 10 / nu_w, rel=1e-6)


@pytest.mark.parametrize("layout", ["cubic", "rings"])
def test_lattice_fills_the_kernel_support_beyond_the_wall(config, layout):
    p = pipe_numbers(scene(config, "newt_re100", "L1"))  # D/dp 15: R = 7.5 dp
    pos, types = lattice(p, layout)
    r = np.hypot(pos[:, 1], pos[:, 2])
    assert r[types == 1].max() < p.R < r[types == 2].min()
    if layout == "rings":  # a smooth cylinder: layers at R + (j + 1/2) dp, spaced about dp
        assert np.allclose(np.unique(np.round(r[types == 2] / p.dp, 9)) - p.R / p.dp, np.arange(4) + 0.5)
        ring = np.sort(np.arctan2(pos[types == 2, 1], pos[types == 2, 2])[np.isclose(r[types == 2], p.R + 0.5 * p.dp)
                                                                          & np.isclose(pos[types == 2, 0], pos[0, 0])])
        assert np.diff(ring).mean() * (p.R + 0.5 * p.dp) == pytest.approx(p.dp, rel=0.02)
    assert p.n_wall_layers * p.dp >= 2 * p.h  # a fluid particle at the wall sees a full support
    # laminar section 4 dp: longer than the kernel support plus skin (no particle meets its own
    # periodic image); the lattice is the one of dp
    assert p.length == 4 * p.dp > 2 * p.h + 0.2 * p.dp and np.sum(types == 1) == pytest.approx(
        math.pi * p.R**2 * p.length / p.dp**3, rel=0.03)


@pytest.mark.solver
@pytest.mark.lammps
def test_smoke_pipe_run_records_a_sensible_result(config, tmp_path):
    """Re 20 at D/dp 10 through the workflow's run_case with the smoke budget (30 s)."""
    ds = run_case(config, "sph", "newt_re20", "L0", tmp_path / "result.nc")
    a = ds.attrs
    assert all(k in a for k in REQUIRED_ATTRS)
    assert a["status"] in ("ok", "over_budget"), a["reason"]
    assert a["n_elements"] == 320 and a["n_steps"] > 100  # 4 dp section
    assert a["dt_limit"] == "acoustic" and a["dt"] == pytest.approx(0.126, rel=0.01)
    assert a["c0"] == pytest.approx(10 * 2 * 0.0005)
    # weakly compressible, off the lattice (start_jitter): measured 5e-3 at D/dp 10, under 1 %
    assert 0 < a["density_variation_max"] < 0.01 and a["start_jitter"] == 0.1
    assert a["particle_reynolds"] == pytest.approx(2.0)  # Re / (D/dp)
    assert 0 < a["cross_velocity_rms"] < 0.3  # the disorder velocity, over U
    assert abs(a["flow_rate_error"]) < 0.03
    sc = scene(config, "newt_re20")
    ref, _ = bin_profile(lambda xi: laminar_profile(xi, sc.rheology, sc.U, sc.geometry.R), sc.geometry.R)
    err = profile_errors(ds["u_liquid"].values, ref, sc.U)
    # measured 5.5 % RMS at steady state (near-wall slip at D/dp 10); allow the transient
    assert err["n_sections"] >= 20 and err["rms_error"] < 0.10, err
    u = ds["u_liquid"].values
    assert np.nanmean(u[18:22]) > 1.6 * sc.U > np.nanmean(u[[0, 1, 38, 39]])
    if a["status"] == "ok":  # sampled until the standard error is a tenth of the error
        assert a["sampled_windows"] >= 1 and a["sampling_se"] > 0
        assert a["sampling_se"] <= a["sampling_se_goal"] or "standard error" in a["reason"]
    assert (tmp_path / "log.lammps").exists() and (tmp_path / "monitor.jsonl").exists()


@pytest.mark.solver
@pytest.mark.lammps
def test_density_check_ends_the_run_as_unstable(config, tmp_path):
    """The monitor's density check on a real run: with the limit lowered below the run's own
    variation it must trip at the first chunk with status unstable and say why."""
    sc = scene(config, "newt_re20")  # its chunk is the shortest: 63 steps
    render(sc, tmp_path)
    ctl = json.loads((tmp_path / "control.json").read_text())
    ctl["density_limit"] = 1e-9
    (tmp_path / "control.json").write_text(json.dumps(ctl))
    out = run(sc, tmp_path, 60)
    assert out.status == "unstable" and "density variation" in out.reason, out.reason
    assert out.n_steps == FIRST_CHUNK


@pytest.mark.parametrize("level, number_mean", [("L0", 0.984), ("L1", 1.026), ("L2", 0.995), ("L3", 0.987)])
def test_the_flux_is_the_area_mean_not_the_lattice_particles_mean(level, number_mean):
    """The exact laminar profile sampled at the cubic lattice's fluid particles: their plain mean
    is off U by the lattice's uneven share of points per radius (the offset a controller on it
    put on the whole profile); the area mean the controller holds is U within 0.2 %, also for a
    shear-thinning profile, whatever the particles' order."""
    config = workflow_config("default")  # its ladder D/dp 10, 15, 20, 30
    p = pipe_numbers(scene(config, "newt_re100", level))
    pos, types = lattice(p)
    y, z = pos[types == 1, 1], pos[types == 1, 2]
    xi = np.hypot(y, z) / p.R
    for case in ("newt_re100", "pl_n06"):
        u = laminar_profile(xi, scene(config, case).rheology, 1.0, p.R)
        assert np.mean(u) == pytest.approx(number_mean, abs=0.002)
        assert profile_flux(y, z, u, p.R) == pytest.approx(1.0, abs=0.002)
        back = np.arange(len(u))[::-1]
        assert profile_flux(y[back], z[back], u[back], p.R) == pytest.approx(profile_flux(y, z, u, p.R), rel=1e-12)


def test_flux_controller_removes_a_plant_mismatch():
    """The PI controller on the model plant T dU/dt = g (U/a0) a - U, started at U as the pipe
    starts from the analytical profile, with the gain off by the 7 % the D/dp 10 pipe shows
    (g = 1/0.934; uncontrolled, the flux would settle 7 % high): the flux never strays by more
    than a third of that, and settles on U within 1e-4 in 6 T with the drive at a0/g."""
    U, a0, T, g = 1.0, 2.0, 10.0, 1 / 0.934
    control = FluxController({"drive": a0, "U": U, "control_time": T})
    flux, a, dt, stray = U, a0, T / 50, 0.0
    for _ in range(300):
        flux += dt / T * (g * U / a0 * a - flux)
        a = control(flux, dt)
        stray = max(stray, abs(flux - U))
    assert abs(flux - U) < 1e-4 * U and a == pytest.approx(a0 / g, rel=1e-3)
    assert stray < (g - 1) * U / 3


def windows_of(profiles, flux=1.0, drive=2.0):
    return [{"flux": flux, "drive": drive, "profile": np.asarray(p, dtype=float)} for p in profiles]


def test_steady_change_is_the_largest_trend_of_flux_profile_and_drive():
    p = np.full(40, 1.0)
    assert window_change(windows_of([p] * 3), 1.0, 2.0) == math.inf
    ramp = windows_of([p + 0.003 * k * (np.arange(40) == 7) for k in range(4)])
    assert window_change(ramp, 1.0, 2.0) == pytest.approx(0.003)
    for k, w in enumerate(ramp):
        w["drive"] = 2.0 + 0.01 * k
    assert window_change(ramp, 1.0, 2.0) == pytest.approx(0.005)


def test_steady_test_passes_noise_and_fails_a_trend_or_a_jump():
    """Without noise the test is the plain one (a trend per window below the tolerance passes,
    above fails); noise 5 times the tolerance passes; a jump like the lattice break-up (the
    last window 8 % up) fails although its size is below the scatter of a single section."""
    rng = np.random.default_rng(3)
    p, tol = np.full(40, 1.0), 2e-3
    assert window_steady(windows_of([p * (1 + 0.0015 * k) for k in range(4)]), 1.0, 2.0, tol)
    assert not window_steady(windows_of([p * (1 + 0.003 * k) for k in range(4)]), 1.0, 2.0, tol)
    noisy = [p + rng.normal(0, 5 * tol, 40) for _ in range(4)]
    assert window_steady(windows_of(noisy), 1.0, 2.0, tol)
    jump = [noisy[0], noisy[1], noisy[2], noisy[3] + 0.08]
    assert not window_steady(windows_of(jump), 1.0, 2.0, tol)
    drive_jump = windows_of(noisy)
    drive_jump[-1]["drive"] = 2.0 * 1.08
    assert not window_steady(drive_jump, 1.0, 2.0, tol)
    # a flux still 2 % short of U (controller catching up) is not steady, however flat
    assert not window_steady(windows_of([p] * 4, flux=0.98), 1.0, 2.0, tol)
    assert window_steady(windows_of([p] * 4, flux=0.995), 1.0, 2.0, tol)


def test_sampling_standard_error_falls_with_the_windows_sampled():
    rng = np.random.default_rng(4)
    windows = windows_of([np.full(40, 1.0) + rng.normal(0, 0.01, 40) for _ in range(40)])
    rms, largest = sampling_se(windows, 1, 1.0)
    assert rms == pytest.approx(0.01, rel=0.1) and largest > rms
    assert sampling_se(windows, 4, 1.0)[0] == pytest.approx(rms / 2)


def test_start_is_a_seeded_jitter_of_the_fluid_lattice(config, tmp_path):
    """The fluid starts off its lattice by a normal offset of start_jitter dp per component,
    inside R and the same for the same seed; walls keep their lattice."""
    sc = scene(config, "newt_re100")
    p = pipe_numbers(sc)
    pos, types = lattice(p)
    moved = jitter_fluid(p, pos, types, 0.1, 1)
    fluid = types == 1
    d = moved[fluid] - pos[fluid]
    d[:, 0] = (d[:, 0] + p.length / 2) % p.length - p.length / 2  # periodic x
    assert np.std(d / p.dp) == pytest.approx(0.1, rel=0.1)
    assert (np.hypot(moved[fluid, 1], moved[fluid, 2]) < p.R).all()
    assert ((moved[:, 0] >= 0) & (moved[:, 0] < p.length)).all()
    assert np.array_equal(moved[~fluid], pos[~fluid])
    assert np.array_equal(moved, jitter_fluid(p, pos, types, 0.1, 1))
    assert not np.array_equal(moved, jitter_fluid(p, pos, types, 0.1, 2))
    assert np.array_equal(jitter_fluid(p, pos, types, 0.0, 1), pos)
    render(sc, tmp_path)
    ctl = json.loads((tmp_path / "control.json").read_text())
    assert ctl["start_jitter"] == 0.1 and ctl["start_seed"] == 1


@pytest.mark.solver
@pytest.mark.lammps
def test_yield_stress_pipe_keeps_its_density_with_the_stiffened_sound_speed(config, tmp_path):
    """Bingham tau_y = 7 Pa at D/dp 10, smoke budget (30 s): the viscous bound sets dt, so c0 is
    4.9 times 10 U_max at no cost in steps. Measured over the first 4 500 steps: density
    variation at most 1.2e-3 (at 10 U_max: 5.6e-3 by step 850 and 8.6e-3 by 3 400, rising); the
    result records the mean density drift."""
    ds = run_case(config, "sph", "bingham_ty7", "L0", tmp_path / "result.nc")
    a = ds.attrs
    assert a["status"] in ("ok", "over_budget"), a["reason"]
    assert a["dt_limit"] == "viscous" and a["c0"] == pytest.approx(4.89 * a["c0_mach"], rel=0.01)
    assert a["n_steps"] > 850
    assert 0 < a["density_variation_run_max"] < 2.5e-3
    # the mean creeps up through the wall term: +4.6e-4 after 4 643 steps (+4.8e-3 at 10 U_max)
    assert -1e-4 < a["density_mean_drift"] < 1.5e-3

def test_wall_function_renders_spalding_and_its_first_layer_reach(config, tmp_path):
    """Regime setting wall_function: `spalding` renders Spalding's constants with the pipe wall,
    `spalding_layer` the same and `wall_reach dp` (the first layer only); a laminar scene gets
    neither; a non-Newtonian turbulent scene is refused naming case and field."""
    turb, lam = les(scene(config, "turb_re4500")), scene(config, "newt_re20")
    for sc, name, value in ((turb, "all", "spalding"), (turb, "layer", "spalding_layer"), (lam, "lam", "spalding_layer")):
        render(dataclasses.replace(sc, settings={**sc.settings, "wall_function": value}), tmp_path / name)
    dp = pipe_numbers(turb).dp
    every, layer = ((tmp_path / n / "in.lmp").read_text() for n in ("all", "layer"))
    assert "wall_function spalding 0.41 5.2 wall_cylinder x" in every and "wall_reach" not in every
    assert f"wall_function spalding 0.41 5.2 wall_reach {dp!r} wall_cylinder x" in layer
    lam_text = (tmp_path / "lam" / "in.lmp").read_text()
    assert "wall_function" not in lam_text and "wall_reach" not in lam_text
    hb = dataclasses.replace(turb, rheology=dataclasses.replace(turb.rheology, kind="power_law"),
                             settings={**turb.settings, "wall_function": "spalding_layer"})
    with pytest.raises(ValueError, match=r"case 'turb_re4500': field 'wall_function' = 'spalding_layer' needs a Newtonian fluid"):
        pipe_numbers(hb)


def test_sampled_wall_function_renders_its_band_in_spacings(config, tmp_path):
    """`spalding_sampled` renders `wall_sample Y1 Y2` from `wall_sample_dp` (default 1-2 spacings)
    and no wall_reach; a band with Y1 >= Y2 is refused naming case and field."""
    turb = les(scene(config, "turb_re4500"))
    dp = pipe_numbers(turb).dp
    for name, extra in (("default", {}), ("band", {"wall_sample_dp": [1.5, 3.0]})):
        settings = {**turb.settings, "wall_function": "spalding_sampled", **extra}
        render(dataclasses.replace(turb, settings=settings), tmp_path / name)
    default, band = ((tmp_path / n / "in.lmp").read_text() for n in ("default", "band"))
    assert f"wall_function spalding 0.41 5.2 wall_sample {dp!r} {2 * dp!r} wall_cylinder x" in default
    assert f"wall_sample {1.5 * dp!r} {3.0 * dp!r}" in band and "wall_reach" not in default + band
    bad = dataclasses.replace(turb, settings={**turb.settings, "wall_function": "spalding_sampled",
                                              "wall_sample_dp": [2.0, 1.0]})
    with pytest.raises(ValueError, match=r"case 'turb_re4500': field 'wall_sample_dp' = \[2.0, 1.0\]: needs Y1 < Y2"):
        pipe_numbers(bad)
