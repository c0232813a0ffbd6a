"""OpenFOAM adapter with the real solver at tiny size: render, run, read, failures recorded."""

import numpy as np
import pytest

from pipebench.binning import bin_profile
from analysis.errors import profile_errors
from pipebench.pipeline import run_case
from pipebench.result import REQUIRED_ATTRS, read_result
from pipebench.scene import build_scene
from references.profiles import reference_profile
from solver_adapters import openfoam

pytestmark = [pytest.mark.solver, pytest.mark.openfoam]


def test_laminar_case_holds_no_turbulence(config, tmp_path):
    scene = build_scene(config, "newt_re100", "openfoam", "L0")
    case = openfoam.render(scene, tmp_path / "case")
    files = {p.name for p in (case / "0").iterdir()}
    assert files == {"U", "p"}
    text = (case / "constant" / "turbulenceProperties").read_text()
    body = text.split("}", 1)[1]  # after the FoamFile header
    assert "simulationType laminar;" in body and "RAS" not in body and "LES" not in body
    assert "meanVelocityForce" in (case / "constant" / "fvOptions").read_text()


def test_newtonian_wedge_matches_parabola(config, tmp_path):
    out = tmp_path / "r" / "result.nc"
    run_case(config, "openfoam", "newt_re100", "L1", out, tmp_path / "run.log")
    ds = read_result(out)
    assert set(REQUIRED_ATTRS) <= set(ds.attrs)
    assert ds.attrs["status"] == "ok", ds.attrs["reason"]
    assert ds.attrs["solver_version"].startswith("OpenFOAM")
    assert ds.attrs["n_elements"] == 32 and ds.attrs["n_steps"] > 10
    assert ds.attrs["U_measured"] == pytest.approx(0.0025, rel=1e-6)
    scene = build_scene(config, "newt_re100", "openfoam", "L1")
    ref, _ = bin_profile(reference_profile(scene)[1], scene.geometry.R)
    err = profile_errors(ds["u_liquid"].values, ref, scene.U)
    assert err["rms_error"] < 0.005, err
    # wall shear stress from the driving gradient against 4 mu U / R * 2 = 8 mu U / D
    assert ds.attrs["wall_shear_stress"] == pytest.approx(8e-3 * 0.0025 / 0.04, rel=0.01)
    assert (out.parent / "log.simpleFoam").exists() and "status=ok" in (tmp_path / "run.log").read_text()


def test_over_budget_is_a_recorded_result(config, tmp_path):
    config["presets"]["smoke"]["openfoam"]["laminar"].update(budget_s=1.5, max_iterations=10**7)
    # a yield-stress case at the finest smoke level needs thousands of iterations: not 1.5 s
    out = tmp_path / "result.nc"
    run_case(config, "openfoam", "bingham_ty7", "L2", out)
    ds = read_result(out)
    assert ds.attrs["status"] == "over_budget" and "budget" in ds.attrs["reason"]
    assert np.isnan(ds["u_liquid"].values).all() and ds.sizes["section"] == 40


def test_broken_case_is_failed_with_reason(config, tmp_path, monkeypatch):
    real_render = openfoam.render

    def broken_render(scene, case_dir):
        case = real_render(scene, case_dir)
        (case / "system" / "fvSchemes").write_text("this is not a dictionary {{{")
        return case

    monkeypatch.setattr(openfoam, "render", broken_render)
    out = tmp_path / "result.nc"
    run_case(config, "openfoam", "newt_re20", "L0", out)
    ds = read_result(out)
    assert ds.attrs["status"] == "failed" and "FOAM FATAL" in ds.attrs["reason"]
    assert not list(tmp_path.glob(".*.part"))


def test_bad_names_never_reach_a_command(config, tmp_path):
    with pytest.raises(ValueError, match="not allowed"):
        run_case(config, "openfoam", "newt_re20; rm -rf /", "L0", tmp_path / "x.nc")


def test_power_law_wedge_bounds_recorded_and_accurate(config, tmp_path):
    out = tmp_path / "result.nc"
    run_case(config, "openfoam", "pl_n14", "L1", out)
    ds = read_result(out)
    assert ds.attrs["status"] == "ok", ds.attrs["reason"]
    assert 0 < ds.attrs["nu_min"] < ds.attrs["nu_max"]
    text = (out.parent / "case" / "constant" / "transportProperties").read_text()
    assert "powerLaw" in text and "nuMin" in text
    scene = build_scene(config, "pl_n14", "openfoam", "L1")
    ref, _ = bin_profile(reference_profile(scene)[1], scene.geometry.R)
    assert profile_errors(ds["u_liquid"].values, ref, scene.U)["rms_error"] < 0.003


def _case_files(case):
    return {p.name for p in (case / "0").iterdir()}


@pytest.mark.parametrize("name, model, fields", [
    ("turb_re12000", "kEpsilon", {"U", "p", "k", "epsilon", "nut"}),
    ("turb_re4500", "LienLeschziner", {"U", "p", "k", "epsilon", "nut"}),
    ("turb_re4500_sst", "kOmegaSST", {"U", "p", "k", "omega", "nut"}),
])
def test_turbulent_case_holds_only_its_model(config, tmp_path, name, model, fields):
    scene = build_scene(config, name, "openfoam", "L0")
    case = openfoam.render(scene, tmp_path / "case")
    assert _case_files(case) == fields
    text = (case / "constant" / "turbulenceProperties").read_text()
    assert "simulationType RAS;" in text and f"RASModel {model};" in text


def test_turbulent_wedge_friction_factor_and_y_plus(config, tmp_path):
    out = tmp_path / "r" / "result.nc"
    run_case(config, "openfoam", "turb_re108000", "L0", out)
    ds = read_result(out)
    assert ds.attrs["status"] == "ok", ds.attrs["reason"]
    f, f_cb = ds.attrs["friction_factor"], ds.attrs["friction_factor_colebrook"]
    assert abs(f / f_cb - 1) < 0.05, (f, f_cb)  # k-epsilon, 20 uniform cells: measured -3.3 %
    # standard wall functions want the first cell in the log layer: 20 uniform cells give ~64
    assert 30 < ds.attrs["y_plus_first_cell"] < 100
    assert "wall functions" in ds.attrs["wall_treatment"]
    assert ds.attrs["U_measured"] == pytest.approx(2.7, rel=1e-6)


def test_ogrid_mesh_is_3d_and_matches_the_parabola(config, tmp_path):
    scene = build_scene(config, "newt_re100_ogrid", "openfoam", "L1")
    case = openfoam.render(scene, tmp_path / "case")
    assert _case_files(case) == {"U", "p"}
    assert "wedge" not in (case / "0" / "U").read_text()
    out = tmp_path / "r" / "result.nc"
    run_case(config, "openfoam", "newt_re100_ogrid", "L1", out)
    ds = read_result(out)
    assert ds.attrs["status"] == "ok", ds.attrs["reason"]
    assert "O-grid" in ds.attrs["mesh"] and ds.attrs["n_elements"] > 500
    ref, _ = bin_profile(reference_profile(scene)[1], scene.geometry.R)
    err = profile_errors(ds["u_liquid"].values, ref, scene.U)
    assert err["rms_error"] < 0.01, err  # measured 0.25 % at 32 cells
    # laminar friction factor 64/Re from the driving gradient
    f = 8 * ds.attrs["wall_shear_stress"] / (1000 * scene.U**2)
    assert f == pytest.approx(64 / 100, rel=0.01)


@pytest.mark.parametrize("name, case, rms_max", [
    # cases nobody listed, as a user would add them by --configfile; independent references
    ("user_pl_n05", {"family": "laminar_power_law", "fluid": {"rho": 1000, "K": 0.05, "n": 0.5},
                     "U": 0.2, "solvers": ["openfoam"]}, 0.005),
    ("user_hb_plug05", {"family": "laminar_hb", "fluid": {"rho": 1000, "K": 0.1, "n": 0.8, "tau_y": 2.0},
                        "U": 0.05, "solvers": ["openfoam"]}, 0.01),
    # plug 0.65 R: 0.55 % at 32 cells (plug-edge grading, Papanastasiou); uniform cells and the
    # plateau gave 1.4 %
])
def test_user_laminar_cases_reach_the_analytical_profile(config, tmp_path, name, case, rms_max):
    config["cases"][name] = case
    out = tmp_path / "r" / "result.nc"
    run_case(config, "openfoam", name, "L2", out)
    ds = read_result(out)
    assert ds.attrs["status"] == "ok", ds.attrs["reason"]
    scene = build_scene(config, name, "openfoam", "L2")
    ref, _ = bin_profile(reference_profile(scene)[1], scene.geometry.R)
    assert profile_errors(ds["u_liquid"].values, ref, scene.U)["rms_error"] < rms_max


@pytest.mark.parametrize("name, fluid, U, model", [
    ("user_re50000", {"rho": 1000, "mu": 1e-3}, 1.25, "kEpsilon"),
    # the low end: SST gave +10 % here; Lien-Leschziner +1.0 % at 20 cells (default ladder)
    ("user_re4000", {"rho": 1143, "mu": 4.3e-3}, 0.376203, "LienLeschziner"),
])
def test_user_turbulent_case_friction_factor(config, tmp_path, name, fluid, U, model):
    config["cases"][name] = {"family": "turbulent_newtonian", "fluid": fluid, "U": U,
                             "solvers": ["openfoam"]}
    out = tmp_path / "r" / "result.nc"
    run_case(config, "openfoam", name, "L0", out)
    ds = read_result(out)
    assert ds.attrs["status"] == "ok", ds.attrs["reason"]
    assert ds.attrs["turbulence"] == model
    f, f_cb = ds.attrs["friction_factor"], ds.attrs["friction_factor_colebrook"]
    assert abs(f / f_cb - 1) < 0.05, (f, f_cb)


def test_low_re_model_walls_are_integrated(config, tmp_path):
    # LaunderSharmaKE (tried at Re 4000-4500): k = nut = 0 at the wall, no wall functions
    config["cases"]["user_ls"] = dict(config["cases"]["turb_re4500"], turbulence_model="LaunderSharmaKE")
    case = openfoam.render(build_scene(config, "user_ls", "openfoam", "L0"), tmp_path / "case")
    assert _case_files(case) == {"U", "p", "k", "epsilon", "nut"}
    assert "WallFunction" not in (case / "0" / "nut").read_text()
    assert "RASModel LaunderSharmaKE;" in (case / "constant" / "turbulenceProperties").read_text()


@pytest.mark.parametrize("name, tau_w, model", [
    ("bingham_ty7", None, "HerschelBulkley"),  # listed case, plug 0.40 R: plateau, as before
    ("user_plug08", 3.75, "strainRateFunction"),  # plug 0.80 R
])
def test_large_plugs_get_the_papanastasiou_table(config, tmp_path, name, tau_w, model):
    if tau_w:  # U of the Bingham fluid K 0.2 Pa s, tau_y 3 Pa at tau_w (r_p = tau_y / tau_w)
        from references.laminar import hb_bulk_velocity
        config["cases"][name] = {"family": "laminar_bingham", "solvers": ["openfoam"],
                                 "fluid": {"rho": 1000, "K": 0.2, "n": 1, "tau_y": 3.0},
                                 "U": float(hb_bulk_velocity(tau_w, 0.02, 0.2, 1, 3.0))}
    scene = build_scene(config, name, "openfoam", "L2")
    case = openfoam.render(scene, tmp_path / "case")
    text = (case / "constant" / "transportProperties").read_text()
    assert f"transportModel {model};" in text
    if model == "strainRateFunction":
        from solver_adapters.openfoam.render import papanastasiou_table, plateau_span
        nu = np.array(papanastasiou_table(scene))[:, 1]
        assert np.all(np.diff(nu) < 0)  # shear thinning everywhere, no plateau
        # plug viscosity tau_y m / rho: the creep the plateau span was chosen for
        g_w = (3.75 - 3.0) / 0.2
        assert nu[0] == pytest.approx(3.0 * plateau_span(scene) / g_w / 1000, rel=1e-3)
