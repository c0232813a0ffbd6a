"""The SPH-DEM pipe adapter (solver `sph_dem`): the rendered scene, a neutrally buoyant sphere
carried by a laminar pipe flow, and the smoke case through run_case.

The coupling itself (porosity, drag, momentum, settling) is verified in tests/test_sph_dem.py.
"""

import copy
import csv
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

from pipebench.binning import r_signed
from pipebench.config import ConfigError, validate_config
from pipebench.pipeline import run_case
from pipebench.result import read_result
from pipebench.scene import build_scene
from solver_adapters.lammps import sph_dem
from solver_adapters.lammps.sph_dem_cases import porosity


def smoke(config):
    cfg = copy.deepcopy(config)
    cfg["preset"] = "smoke"
    return cfg


def test_render_holds_the_coupled_scene_and_only_it(config, tmp_path):
    cfg = smoke(config)
    scene = build_scene(cfg, "cs10_cmc", "sph_dem", "L0")
    spheres = np.array([[0.01, 0.0, 0.0], [0.01, 0.01, 0.0]])
    case = sph_dem.render_spheres(scene, tmp_path / "case", spheres, [0.004, 0.004])
    text = (case / "in.lmp").read_text()
    lines = text.splitlines()
    assert "atom_style hybrid sph sphere" in lines
    assert any(line.startswith("pair_style hybrid sph/wendland") and "porosity yes" in line
               and line.endswith(" granular") for line in lines)
    # the coupling reads the pair's force on the fluid: it precedes every force-adding fix
    fixes = [line.split()[1] for line in lines if line.startswith("fix ")]
    assert fixes.index("couple") < min(fixes.index(f) for f in ("drive", "solid_drive", "solid_weight"))
    assert "wall/gran/region" in text and "sps" not in text and "scheme edac" not in text
    # gravity acts on the spheres (less buoyancy), never on the fluid
    assert not any(line.startswith("fix gravity fluid") for line in lines)
    # the fluid's superficial masses follow its start porosity
    data = (case / "pipe.data").read_text().split("Atoms # hybrid")[1].split("Velocities")[0]
    rows = np.array([r.split() for r in data.strip().splitlines()], dtype=float)
    fluid = rows[rows[:, 1] == 1]
    p, c = sph_dem.numbers(scene)
    eps = porosity(fluid[:, 2:5], spheres, [0.004, 0.004], c.hc, box=(p.length, 1e30, 1e30), cylinder_R=p.R,
                   wall="mirror")
    np.testing.assert_allclose(fluid[:, 9], eps * p.rho0 * p.dp**3, rtol=1e-12)
    assert eps.min() < 0.95 and rows[rows[:, 1] == rows[:, 1].max()].shape[0] == 2
    assert p.dt_limit == "contact" and p.dt == min(p.dt_bounds.values())
    # the porosity's spheres are mirrored at the pipe wall, whose geometry the adapter writes
    fix = next(line for line in lines if line.startswith("fix couple "))
    assert fix.endswith(f" wall_correction mirror wall_cylinder x 0 0 {p.R!r}")
    # the closed section's fluid holds its mean true density, unless the preset says not
    assert f"fix integrate fluid sph/wendland/integrate hold_volume {sph_dem.HOLD_VOLUME!r}" in lines
    cfg["presets"]["smoke"]["sph_dem"]["particle_laden"]["hold_volume"] = False
    off = build_scene(validate_config(cfg), "cs10_cmc", "sph_dem", "L0")
    assert off.config_hash != scene.config_hash
    text = (sph_dem.render_spheres(off, tmp_path / "off", spheres, [0.004, 0.004]) / "in.lmp").read_text()
    assert "fix integrate fluid sph/wendland/integrate\n" in text and "hold_volume" not in text


def test_render_with_the_wall_correction_passes_the_pipe(config, tmp_path):
    """`wall_correction renormalise`: the adapter writes the pipe's own axis and radius into the
    fix, and the fluid's start masses follow the renormalised porosity."""
    cfg = smoke(config)
    cfg["presets"]["smoke"]["sph_dem"]["particle_laden"]["wall_correction"] = "renormalise"
    scene = build_scene(validate_config(cfg), "cs10_cmc", "sph_dem", "L0")
    spheres = np.array([[0.01, 0.0, 0.0], [0.01, 0.014, 0.0]])
    case = sph_dem.render_spheres(scene, tmp_path / "case", spheres, [0.004, 0.004])
    p, c = sph_dem.numbers(scene)
    fix = next(line for line in (case / "in.lmp").read_text().splitlines() if line.startswith("fix couple "))
    assert fix.endswith(f" wall_correction renormalise wall_cylinder x 0 0 {p.R!r}")
    data = (case / "pipe.data").read_text().split("Atoms # hybrid")[1].split("Velocities")[0]
    rows = np.array([r.split() for r in data.strip().splitlines()], dtype=float)
    fluid = rows[rows[:, 1] == 1]
    eps = porosity(fluid[:, 2:5], spheres, [0.004, 0.004], c.hc, box=(p.length, 1e30, 1e30), cylinder_R=p.R)
    np.testing.assert_allclose(fluid[:, 9], eps * p.rho0 * p.dp**3, rtol=1e-12)
    cut = porosity(fluid[:, 2:5], spheres, [0.004, 0.004], c.hc, box=(p.length, 1e30, 1e30))
    assert np.max(cut - eps) > 0.01    # the sphere near the wall weighs more with the correction


def test_edac_couples_with_its_porosity_rate_and_deltaplus_is_refused(config, tmp_path):
    cfg = smoke(config)
    cfg["presets"]["smoke"]["sph_dem"]["particle_laden"]["scheme"] = "edac"
    scene = build_scene(cfg, "cs10_cmc", "sph_dem", "L0")
    case = sph_dem.render_spheres(scene, tmp_path / "case", np.array([[0.01, 0.0, 0.0]]), [0.004])
    lines = (case / "in.lmp").read_text().splitlines()
    assert "fix deps all property/atom d_sph_deps" in lines
    assert any(line.startswith("pair_style hybrid sph/wendland") and " scheme edac " in line
               and "porosity yes" in line for line in lines)
    assert not any("hold_volume" in line for line in lines)    # EDAC's density is a summation
    cfg["presets"]["smoke"]["sph_dem"]["particle_laden"]["scheme"] = "deltaplus"
    scene = build_scene(cfg, "cs10_cmc", "sph_dem", "L0")
    with pytest.raises(ValueError, match="case 'cs10_cmc': field 'scheme' = 'deltaplus'"):
        sph_dem.numbers(scene)


def test_bad_wall_correction_is_rejected_naming_the_field(config):
    cfg = smoke(config)
    cfg["presets"]["smoke"]["sph_dem"]["particle_laden"]["wall_correction"] = "mirror; run 0"
    with pytest.raises(ConfigError, match="wall_correction"):
        validate_config(cfg)
    scene = build_scene(cfg, "cs10_cmc", "sph_dem", "L0")  # a scene built around the validation
    with pytest.raises(ValueError, match="case 'cs10_cmc': field 'wall_correction' = 'mirror; run 0'"):
        sph_dem.numbers(scene)


def test_bad_coupling_length_is_rejected_before_anything_runs(config):
    cfg = smoke(config)
    cfg["presets"]["smoke"]["sph_dem"]["particle_laden"]["coupling_hc_dp"] = 10
    with pytest.raises(ConfigError, match="coupling_hc_dp"):
        validate_config(cfg)


@pytest.mark.solver
@pytest.mark.lammps
def test_neutrally_buoyant_sphere_moves_with_the_local_liquid(config, tmp_path):
    """One sphere of the fluid's density at r = R/2 in a laminar Newtonian pipe flow (U dp/nu
    2 at D/dp 10): its axial velocity is the liquid's at its radius within 3 %. The drag sees the
    liquid averaged over the coupling kernel, which lags the point value on the curved profile by
    about <r^2>_W grad^2 u / 6 (measured: hc 1.0 / 1.5 / 2.0 d_p give +1.0 / -2.4 / -6.7 %;
    lammps README, "SPH-DEM"), beyond the a^2 grad^2 u / 6 (0.9 %) of Faxen's law."""
    cfg = smoke(config)
    cfg["cases"]["neutral"] = {"family": "particle_laden_laminar", "figure": "custom",
                               "fluid": {"rho": 1000, "K": 0.1, "n": 1.0},
                               "particles": {"d_p": 0.004, "rho_s": 1000, "C_s": 0.001},
                               "U": 0.05, "solvers": ["sph_dem"]}
    scene = build_scene(cfg, "neutral", "sph_dem", "L0")
    p, _ = sph_dem.numbers(scene)
    r_s = 0.5 * p.R
    case = sph_dem.render_spheres(scene, tmp_path / "case", [[p.length / 2, r_s, 0.0]], [0.004])
    run = sph_dem.run(scene, case, 40.0)
    assert run.status in ("ok", "over_budget"), run.reason
    s = np.load(case / "samples.npz")
    u_sphere = float(np.mean(s["su"]))
    r = np.hypot(s["y"], s["z"])
    near = np.abs(r - r_s) < 0.5 * p.dp
    u_liquid = float(np.mean(s["u"][near]))
    assert abs(u_sphere / u_liquid - 1) < 0.03, (u_sphere, u_liquid)
    # and it has not drifted off its radius
    assert abs(float(np.mean(np.hypot(s["sy"], s["sz"]))) / r_s - 1) < 0.05


@pytest.mark.slow  # the smoke target runs the same case (make smoke)
@pytest.mark.solver
@pytest.mark.lammps
def test_smoke_case_runs_into_the_result_contract(config, tmp_path):
    """cs10_cmc at the smoke preset for 40 s: the budget ends it (its development takes 2-3
    R^2/nu at the contact-limited step) with the last window's liquid and particle profiles and
    every check passed."""
    cfg = smoke(config)
    cfg["presets"]["smoke"]["sph_dem"]["particle_laden"]["budget_s"] = 40
    ds = run_case(cfg, "sph_dem", "cs10_cmc", "L0", tmp_path / "r" / "result.nc")
    a = ds.attrs
    assert a["status"] == "over_budget", a["reason"]
    assert a["solver"] == "sph_dem" and a["n_particles"] == 75 and a["dt_limit"] == "contact"
    for name in ("u_liquid", "u_particle", "c_over_cs"):
        assert np.isfinite(ds[name].values).sum() >= 30, name
    assert abs(a["flow_rate_error"]) < 0.02
    assert abs(a["C_s_measured"] / 0.10 - 1) < 0.01
    assert a["c_over_cs_area_mean"] == pytest.approx(1.0, abs=0.01)
    assert a["overlap_max_over_dp"] < 0.05 and a["density_variation_max"] < 0.01
    assert all(a[k] == "ok" for k in ("check_count", "check_C_s", "check_overlap", "check_porosity"))
    # the particles move with the liquid in the core (the mean over the core sections: few
    # spheres per section), lagging it by the coupling kernel's smoothing of the curved profile
    # (measured 5.5 % here; the neutrally buoyant test above)
    core = np.abs(r_signed(1.0)) < 0.5
    up, ul = ds["u_particle"].values[core], ds["u_liquid"].values[core]
    ok = np.isfinite(up) & np.isfinite(ul)
    assert abs(np.mean(up[ok]) / np.mean(ul[ok]) - 1) < 0.08, (up, ul)
    assert math.isfinite(a["eps_min"]) and 0.2 < a["eps_min"] < a["eps_max"] <= 1.0


def test_developed_test_waits_for_the_particle_height(config, tmp_path):
    """As cfd_dem's: the rendered control carries gravity across the pipe and the preset's
    settle_rate and settle_window_s; the driver's trend of the window mean sphere height (R per
    s, the first window left out) recovers a linear settling and is NaN until two windows."""
    from solver_adapters.lammps import drive

    cfg = smoke(config)
    cfg["presets"]["smoke"]["sph_dem"]["particle_laden"].update(settle_rate=0.02, settle_window_s=0.5)
    scene = build_scene(validate_config(cfg), "cs10_cmc", "sph_dem", "L0")
    case = sph_dem.render_spheres(scene, tmp_path / "case", np.array([[0.01, 0.0, 0.0]]), [0.004])
    ctl = json.loads((case / sph_dem.CONTROL_NAME).read_text())
    g = np.asarray(scene.gravity, dtype=float)
    assert ctl["settle_rate"] == 0.02 and ctl["settle_window_s"] == 0.5
    np.testing.assert_allclose(ctl["down"], g[1:] / np.linalg.norm(g[1:]))
    span = ctl["window_steps"] * ctl["dt"]
    snap = {"sy": np.array([0.2, 0.4]) * ctl["R"] * -ctl["down"][0], "sz": np.array([0.2, 0.4]) * ctl["R"] * -ctl["down"][1]}
    assert drive.sphere_height(snap, ctl) == pytest.approx(0.3)
    windows = [{"height": 9.0}] + [{"height": 0.3 - 0.05 * span * k} for k in range(12)]
    assert drive.settle_trend(windows[:2], ctl) != drive.settle_trend(windows[:2], ctl)    # NaN: one window
    assert drive.settle_trend(windows, ctl) == pytest.approx(-0.05, rel=1e-9)
    # a stretch shorter than settle_window_s is never judged, however flat
    longer = dict(ctl, settle_window_s=3.5 * span)  # four windows
    flat = [{"height": 9.0}] + [{"height": 0.3}] * 12
    assert math.isnan(drive.settle_trend(flat[:4], longer))
    assert drive.settle_trend(flat[:5], longer) == pytest.approx(0.0, abs=1e-12)


RESULTS = Path(os.environ.get("PIPEBENCH_RESULTS", Path(__file__).resolve().parent.parent / "results"))


@pytest.mark.smoke_outputs
def test_make_smoke_ran_the_laminar_sph_dem_case_to_ok_beside_cfd_dem():
    """The smoke preset's SPH-DEM run (cs10_cmc, D/dp 10, a 1 R section) ends ok with every check
    passed, and Fig 11's SPH-DEM against CFD-DEM table compares it with CFD-DEM's (make test
    runs this after make smoke)."""
    table = RESULTS / "tables" / "particle_methods_fig11.csv"
    if not table.exists():
        if os.environ.get("PIPEBENCH_REQUIRE_REPORT"):
            pytest.fail(f"{table} is missing: make smoke did not write it")
        pytest.skip("no smoke Fig 11 table: run make smoke first")
    a = read_result(RESULTS / "runs" / "smoke" / "sph_dem" / "cs10_cmc" / "L0" / "result.nc").attrs
    assert a["status"] == "ok", a["reason"]
    checks = {k: a[k] for k in a if k.startswith("check_")}
    assert {"check_count", "check_C_s", "check_overlap", "check_porosity"} <= set(checks)
    assert set(checks.values()) == {"ok"}, checks
    assert abs(a["flow_rate_error"]) <= 0.02 and a["settled"] == 1
    with open(table) as fh:
        rows = [r for r in csv.DictReader(fh) if r["case"] == "cs10_cmc"]
    assert len(rows) == 1 and {rows[0]["method_a"], rows[0]["method_b"]} == {"sph_dem", "cfd_dem"}
    assert rows[0]["status"] == "ok" and math.isfinite(float(rows[0]["rms_u_liquid"])), rows[0]["reason"]
