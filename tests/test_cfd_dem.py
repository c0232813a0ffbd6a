"""CFD-DEM (DPMFoam) adapter: rendered physics per regime, and one real tiny pipe run."""

import math

import numpy as np
import pytest

from pipebench.pipeline import run_case
from pipebench.result import REQUIRED_ATTRS, read_result
from pipebench.scene import build_scene
from solver_adapters import available
from solver_adapters.dpmfoam import case_files, chunks
from solver_adapters.yade import packing as pk

TINY = {"chunk_s": 0.06, "max_chunks": 2, "window_s": 0.03, "sample_every": 5}


def _packing(scene, tmp_path):
    p, g = scene.particles, scene.geometry
    return pk.make_packing(p.C_s, g.R, g.length, p.d_p, 1, tmp_path / "pk.nc", rho_s=p.rho_s)


def _body(path):
    return path.read_text().split("}", 1)[1]  # after the FoamFile header


def test_cfd_dem_is_registered():
    assert available("cfd_dem") and not available("sph_dem")


def test_next_jump_scales_by_the_damped_power_law_within_its_cap():
    assert chunks.next_jump(0.004, 0.1, 0.095, 2.0) == pytest.approx(0.0038)  # gain 1/2
    assert chunks.next_jump(0.004, 0.4, 0.083, 1.0) == pytest.approx(0.004 * 2 / 3)
    assert chunks.next_jump(0.004, 0.05, 0.083, 1.75) == pytest.approx(0.006)


def test_predicted_limit_of_a_geometric_series():
    series = [1 - 0.5 ** k for k in range(1, 7)]
    assert chunks.predicted_limit(series) == pytest.approx(1.0)
    assert chunks.predicted_limit([1.0, 2.0, 1.0, 2.0, 1.0]) == 1.0  # oscillating: last value


@pytest.mark.solver
def test_laminar_case_has_no_turbulence_or_dispersion(config, tmp_path):
    scene = build_scene(config, "cs10_cmc", "cfd_dem", "L0")
    case = tmp_path / "case"
    layout = case_files.render(scene, case, _packing(scene, tmp_path))
    cloud = _body(case / "constant" / "kinematicCloudProperties")
    assert "stochasticDispersionRAS" not in cloud and "dispersionModel none;" in cloud
    for force in ("sphereDrag", "pressureGradient", "virtualMass", "SaffmanMeiLiftForce", "gravity"):
        assert force in cloud
    turb = _body(case / "constant" / "turbulenceProperties.liquid")
    assert "simulationType laminar;" in turb and "RAS" not in turb
    assert "transportModel powerLaw;" in _body(case / "constant" / "transportProperties")
    assert layout["n_t"] == 4 and 0.5 < layout["core_over_dp"] < 2


@pytest.mark.solver
def test_turbulent_case_has_sst_and_dispersion(config, tmp_path):
    scene = build_scene(config, "cs30_re7800", "cfd_dem", "L0")
    case = tmp_path / "case"
    case_files.render(scene, case, _packing(scene, tmp_path))
    assert "stochasticDispersionRAS" in _body(case / "constant" / "kinematicCloudProperties")
    turb = _body(case / "constant" / "turbulenceProperties.liquid")
    assert "RASModel kOmegaSST;" in turb
    assert "transportModel Newtonian;" in _body(case / "constant" / "transportProperties")
    # the initial fields of the SST scene: k and omega with their wall functions, nut log law
    C = np.zeros((4, 3))
    case_files.write_fields(case, scene, C, case_files.initial_jump(scene))
    assert "omegaWallFunction" in _body(case / "0" / "omega.liquid")
    assert "kqRWallFunction" in _body(case / "0" / "k.liquid")
    assert "nutkWallFunction" in _body(case / "0" / "nut.liquid")


@pytest.mark.solver
def test_tiny_laminar_pipe_run_conserves_particles(config, tmp_path):
    settings = config["presets"]["smoke"]["cfd_dem"]["particle_laden"]
    config["presets"]["smoke"]["cfd_dem"]["particle_laden"] = dict(settings, **TINY)
    out = tmp_path / "r" / "result.nc"
    run_case(config, "cfd_dem", "cs10_cmc", "L0", out)
    ds = read_result(out)
    a = ds.attrs
    assert set(REQUIRED_ATTRS) <= set(a)
    assert a["solver_version"].startswith("OpenFOAM")
    # the tiny window is too short for a steady state: only those two checks may fail
    assert a["check_count"] == "ok" and a["check_C_s"] == "ok", a["reason"]
    assert a["check_overlap"] == "ok" and a["check_alpha"] == "ok", a["reason"]
    assert a["n_particles"] == 75 and a["n_samples"] >= 6
    assert a["C_s_measured"] == pytest.approx(0.10, rel=0.01)
    # warm start at U and the liquid-alone jump: the C_s 0.1 section starts within 5 %
    assert abs(a["flux_error"]) < 0.05 and len(a["jump_history"].split(",")) in (2, 3)
    if a["status"] != "ok":  # then only steadiness may be missing: over_budget, not failed
        assert a["status"] == "over_budget" and "steady" in a["reason"], a["reason"]
    else:
        assert abs(a["flux_error"]) <= 0.02
    assert a["n_steps"] in (60 + 30, 2 * 60 + 30)  # steady after one chunk, or two
    c = ds["c_over_cs"].values
    assert np.mean(c) == pytest.approx(1.0, abs=0.02)  # equal-area sections
    assert c[0] == 0 and c[-1] == 0  # no centre within d_p/2 of the wall: outermost rings empty
    u = ds["u_liquid"].values
    assert np.all(np.isfinite(u)) and u[19] > 3 * u[0] > 0
    assert math.isfinite(a["max_overlap_pair_over_dp"])
