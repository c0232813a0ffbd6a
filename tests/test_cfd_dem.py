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
    assert available("cfd_dem") and available("sph_dem")


def test_next_jump_moves_half_way_to_the_momentum_balance():
    # steady at U: the jump holds
    assert chunks.next_jump(0.004, 0.083, 0.0, 0.083, 0.02, 0.89) == (pytest.approx(0.004),
                                                                      pytest.approx(0.004))
    # decelerating at U: friction J - L dU/dt = 0.004 + 0.02 * 0.01 = 0.0042, half way: 0.0041
    new, friction = chunks.next_jump(0.004, 0.083, -0.01, 0.083, 0.02, 1.0)
    assert friction == pytest.approx(0.0042) and new == pytest.approx(0.0041)
    # steady at 0.98 U, m = 2: a small correction, half way
    new, _ = chunks.next_jump(0.004, 0.98, 0.0, 1.0, 0.02, 2.0)
    assert new == pytest.approx(0.004 + 0.5 * (0.004 / 0.98**2 - 0.004))
    # steady at 0.9 U: 23 %, below FULL_STEP, still half way; at 0.8 U (56 %) taken whole
    new, _ = chunks.next_jump(0.004, 0.9, 0.0, 1.0, 0.02, 2.0)
    assert new == pytest.approx(0.004 + 0.5 * (0.004 / 0.81 - 0.004))
    new, _ = chunks.next_jump(0.004, 0.8, 0.0, 1.0, 0.02, 2.0)
    assert new == pytest.approx(0.004 / 0.64)
    # capped to [1/2, 2] of the last jump
    assert chunks.next_jump(0.004, 0.1, 0.0, 1.0, 0.02, 1.75)[0] == pytest.approx(0.008)
    assert chunks.next_jump(0.004, 10.0, 0.0, 1.0, 0.02, 1.75)[0] == pytest.approx(0.002)


def test_chunk_fit_gives_mean_and_slope():
    t = np.linspace(0.1, 0.6, 6)
    mean, slope = chunks.chunk_fit(t, 0.08 + 0.01 * t)
    assert mean == pytest.approx(0.08 + 0.01 * 0.35) and slope == pytest.approx(0.01)


def test_developed_needs_flux_jump_and_settled_particles():
    run = chunks.CfdDemRun(jumps=[1.0, 1.01, 1.0], U_chunk=[0.083, 0.0832, 0.0829],
                           y_mean=[0.0, 1e-5, 2e-5], t_chunk=[0.3, 0.6, 0.9])
    assert chunks.developed(run, 0.083, 0.02, 0.89, 0.02)
    run.y_mean = [0.0, -0.0005, -0.001]  # sinking 0.083 R/s, above the 0.07 R/s allowed
    assert not chunks.developed(run, 0.083, 0.02, 0.89, 0.02)
    assert chunks.developed(run, 0.083, 0.02, 0.89, 0.02, settle_rate=0.1)
    run.y_mean, run.jumps = [0.0] * 3, [1.0, 1.05, 1.0]  # jump still moving
    assert not chunks.developed(run, 0.083, 0.02, 0.89, 0.02)
    run.jumps, run.U_chunk = [1.0] * 3, [0.083, 0.0855, 0.083]  # one chunk 3 % off
    assert not chunks.developed(run, 0.083, 0.02, 0.89, 0.02)


def test_settled_allows_scatter_but_not_a_trend():
    rng = np.random.default_rng(1)
    t = 0.3 * np.arange(1, 11)
    R = 0.02
    noise = 0.02 * R * rng.standard_normal(10)
    assert chunks.settled(t, noise, R, 0.01, 3.0)  # scatter of 0.02 R, no trend
    assert not chunks.settled(t, -0.04 * R * t + 0.002 * R * rng.standard_normal(10), R, 0.01, 3.0)
    # only the last `window` seconds count: an early transient is forgotten
    y = np.where(t < 1.5, -0.05 * R * t, -0.075 * R)
    assert chunks.settled(t, y, R, 0.01, 1.2) and not chunks.settled(t, y, R, 0.01, 3.0)
    # a run shorter than the window is never judged, however flat
    assert not chunks.settled(t[:8], np.zeros(8), R, 0.01, 3.0)
    assert chunks.settled(t[:8], np.zeros(8), R, 0.01, 2.4)


@pytest.mark.solver
@pytest.mark.openfoam
@pytest.mark.yade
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
@pytest.mark.openfoam
@pytest.mark.yade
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
@pytest.mark.openfoam
@pytest.mark.yade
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
    assert a["n_steps"] == 2 * 60 + 30  # the developed test needs three chunks
    # the controller stays on in the window: its jump is the driving pressure reported
    assert a["jump_window_mean"] == pytest.approx(float(a["jump_history"].split(",")[-2]), rel=0.5)
    assert a["pressure_gradient"] == pytest.approx(a["jump_window_mean"] * 1000 / 0.02)
    c = ds["c_over_cs"].values
    assert np.mean(c) == pytest.approx(1.0, abs=0.02)  # equal-area sections
    assert c[0] == 0 and c[-1] == 0  # no centre within d_p/2 of the wall: outermost rings empty
    u = ds["u_liquid"].values
    assert np.all(np.isfinite(u)) and u[19] > 3 * u[0] > 0
    assert math.isfinite(a["max_overlap_pair_over_dp"])


def _lammps_spheres(data_file):
    """Centres of the granular atoms (the highest atom type) of a LAMMPS data file."""
    lines = data_file.read_text().split("Atoms # hybrid", 1)[1].split("Velocities", 1)[0].split("\n")
    rows = [line.split() for line in lines if line.strip()]
    solid = max(int(r[1]) for r in rows)
    return np.array([[float(v) for v in r[2:5]] for r in rows if int(r[1]) == solid])


def _foam_parcels(positions_file):
    text = positions_file.read_text().split("}", 1)[1]
    return np.array([[float(v) for v in line.strip("()").split()]
                     for line in text.splitlines() if line.startswith("(") and len(line) > 1])


@pytest.mark.solver
@pytest.mark.yade
@pytest.mark.lammps
def test_cfd_dem_and_sph_dem_start_from_the_same_workflow_packing(config, tmp_path):
    import dataclasses
    import subprocess
    import sys

    from conftest import ROOT
    from pipebench.pipeline import run_inputs
    from solver_adapters import adapter
    from solver_adapters.lammps.render import DATA_NAME

    target = run_inputs(config, "cfd_dem", "cs10_cmc", "L0")["packing"]
    assert run_inputs(config, "sph_dem", "cs10_cmc", "L0")["packing"] == target
    done = subprocess.run([sys.executable, "-m", "snakemake", target, "--config", "preset=smoke",
                           "--cores", "1", "--snakefile", str(ROOT / "Snakefile"),
                           "--directory", str(tmp_path)], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    packing = pk.load_packing(tmp_path / target)
    assert packing.attrs["status"] == "ok" and packing.sizes["particle"] == 75
    L = packing.attrs["L"]
    centres = np.c_[packing["x"].values % L, packing["y"].values, packing["z"].values]
    files = {"cfd_dem": "constant/kinematicCloudPositions", "sph_dem": DATA_NAME}
    started = {}
    for solver, name in files.items():
        scene = dataclasses.replace(build_scene(config, "cs10_cmc", solver, "L0"),
                                    inputs={"packing": str(tmp_path / target)})
        adapter(solver).render(scene, tmp_path / solver / "case")
        read = _foam_parcels if solver == "cfd_dem" else _lammps_spheres
        started[solver] = read(tmp_path / solver / "case" / name)
        # the run keeps the packing it started from beside its case (the scene pictures draw it)
        assert (tmp_path / solver / "packing" / "packing.nc").read_bytes() == (tmp_path / target).read_bytes()
    # the particles each solver starts from, as its own input file holds them, are the packing's
    assert np.array_equal(started["cfd_dem"], centres)
    assert np.array_equal(started["sph_dem"], centres)

    # a packing file of other numbers is refused with what differs, before anything runs
    other = tmp_path / "other.nc"
    pk.write_packing(packing.assign_attrs(seed=2), other)
    scene = dataclasses.replace(build_scene(config, "cs10_cmc", "sph_dem", "L0"), inputs={"packing": str(other)})
    with pytest.raises(ValueError, match=r"case 'cs10_cmc': packing .*other.nc is not this run's: seed 2 != 1"):
        adapter("sph_dem").render(scene, tmp_path / "other" / "case")
