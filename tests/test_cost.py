"""Table 3 (analysis.cost) from small result files.

The result.nc files are written with the result contract's own helpers for today's config (so
they are current, not stale, unless a test changes the config): data, not a mocked solver.
"""

import copy
import csv

import pytest

from analysis.cost import _single_run_model, make_table3
from pipebench.result import base_attrs, make_result, read_result, with_reference, write_atomic
from pipebench.scene import build_scene
from references import paper_tables

T3 = paper_tables()["table3"]
HOUR = 3600.0


def write_run(root, config, case, solver, level, status="ok", error=None, tau=None, flux=0.0,
              **numbers):
    """A result.nc of today's config for (case, solver, level); single-phase ok runs get a
    profile off their stored reference by `error` x U (so the RMS error is `error`)."""
    scene = build_scene(config, case, solver, level)
    attrs = base_attrs(scene)
    attrs.update(status=status, U_measured=scene.U * (1 + flux), **numbers)
    if tau is not None:
        attrs["wall_shear_stress"] = tau
    ds = make_result(attrs)
    if "particle" not in scene.family:
        ds = with_reference(ds, scene)
        if error is not None:
            ds["u_liquid"] = ds["u_reference"] + error * scene.U
    path = root / "runs" / solver / case / level / "result.nc"
    write_atomic(ds, path)
    return path


def read_csv(path):
    return list(csv.DictReader(open(path)))


def row(rows, **match):
    found = [r for r in rows if all(str(r.get(k)) == str(v) for k, v in match.items())]
    assert len(found) == 1, (match, found)
    return found[0]


SPH_DEM_PENDING = ("cs30_cmc", "sph_dem", "not_available", "not implemented yet: SPH-DEM")


def test_table3_particle_laden_rows_from_one_cfd_dem_run_and_sph_dem_without_result(
        config, tmp_path):
    runs = [write_run(tmp_path, config, "cs30_cmc", "cfd_dem", "L0", n_elements=2000,
                      n_steps=900, dt=1e-3, wall_s=300.0, cores=1, n_particles=500)]
    make_table3(runs, tmp_path / "table3.csv", config, [SPH_DEM_PENDING])
    rows = read_csv(tmp_path / "table3.csv")
    cfd = row(rows, source="measured", method="cfd_dem")
    assert cfd["flow"] == "particle_laden" and cfd["case"] == "cs30_cmc" and cfd["level"] == "L0"
    assert (cfd["elements"], cfd["dem_particles"], cfd["steps"], cfd["cores"]) == (
        "2000", "500", "900", "1")
    assert float(cfd["wall_h"]) == pytest.approx(300 / HOUR)
    assert cfd["status"] == "ok" and cfd["stale"] == ""
    assert "fluid cells" in cfd["note"] and "500 DEM particles" in cfd["note"]
    # one ok level: the element-step model at the paper's CFD cells, dt equal to the paper's
    model = row(rows, source="cost model", method="cfd_dem")
    assert int(model["elements"]) == T3["single_phase"]["cfd_dem"]["elements"] == 228456
    assert float(model["steps"]) == pytest.approx(900)
    assert float(model["wall_h"]) == pytest.approx(300 / HOUR * 228456 / 2000, rel=1e-5)
    assert model["status"] == "extrapolated" and "model: one ok level (L0), no fit" in model["note"]
    # SPH-DEM has no adapter yet: a row that says so, no number
    sph_dem = [r for r in rows if r["method"] == "sph_dem" and r["source"] != "paper"]
    assert len(sph_dem) == 1 and sph_dem[0]["status"] == "not_available"
    assert sph_dem[0]["note"].startswith("no result yet") and sph_dem[0]["wall_h"] == ""
    # the paper's rows stay: particle-laden CFD-DEM 23.6 h on 12 cores
    paper = row(rows, source="paper", method="cfd_dem", flow="particle_laden", note="cpu_h")
    assert float(paper["wall_h"]) == 23.6 and paper["elements"] == "255592"


def test_single_run_model_scales_steps_with_the_papers_time_step():
    run = {"method": "sph_dem", "level": "L0", "elements": 5000, "steps": 1000, "dt": 2e-5,
           "wall_h": 1.0}
    m = _single_run_model(run, "particle_laden", 795488)
    assert m["steps"] == pytest.approx(4000)  # 0.02 s simulated at the paper's 5e-6 s
    assert m["wall_h"] == pytest.approx(795488 * 4000 / (5000 * 1000))
    assert "paper's dt 5e-06 s" in m["note"]
    single = _single_run_model(dict(run, method="sph"), "single_phase", 533019)
    assert single["steps"] == 1000 and "steps as measured" in single["note"]


def test_table3_fits_ladders_and_leaves_stale_and_failed_runs_out(config, tmp_path):
    cfg = copy.deepcopy(config)
    cfg["presets"]["smoke"]["cfd_dem"]["particle_laden"]["ladder"] = [4, 6]
    runs = [write_run(tmp_path, cfg, "cs30_cmc", "cfd_dem", "L0", n_elements=1000,
                      n_steps=1000, dt=1e-3, wall_s=100.0, cores=1),
            write_run(tmp_path, cfg, "cs30_cmc", "cfd_dem", "L1", n_elements=4000,
                      n_steps=2000, dt=1e-3, wall_s=800.0, cores=1)]
    # single phase: OpenFOAM's three levels fitted; SPH's one run stale and one failed
    for k, level in enumerate(("L0", "L1", "L2")):
        runs.append(write_run(tmp_path, cfg, "newt_re100", "openfoam", level, error=0.01,
                              n_elements=10 * 4**k, n_steps=100 * 2**k, wall_s=2.0 * 8**k))
    changed = copy.deepcopy(cfg)
    changed["cases"]["newt_re100"]["U"] *= 2
    runs.append(write_run(tmp_path, changed, "newt_re100", "sph", "L0", n_elements=300,
                          n_steps=50, dt=1e-4, wall_s=20.0))
    runs.append(write_run(tmp_path, cfg, "newt_re100", "sph", "L1", status="failed",
                          reason="diverged", n_elements=700, n_steps=10, wall_s=5.0))
    rows = make_table3(runs, tmp_path / "table3.csv", cfg)
    fit = row(rows, source="cost model", method="cfd_dem")
    # wall = 1e-4 s (elements*steps)^1 with elements*steps = elements^1.5: exact power laws
    n = 228456
    assert fit["wall_h"] == pytest.approx(1e-4 * 1000 * 1000 * (n / 1000) ** 1.5 / HOUR, rel=1e-6)
    assert fit["steps"] == pytest.approx(1000 * (n / 1000) ** 0.5, rel=1e-6)
    assert "fit over 2 levels" in fit["note"] and "^1.00" in fit["note"]
    of = row(rows, source="cost model", method="openfoam")
    assert of["elements"] == T3["single_phase"]["cfd_dem"]["elements"]
    assert of["wall_h"] == pytest.approx(2 * (n / 10) ** 1.5 / HOUR, rel=1e-6)
    sph = row(rows, source="cost model", method="sph")
    assert sph["status"] == "no_model" and "L0 ok stale" in sph["note"] and "L1 failed" in sph["note"]
    assert row(rows, source="measured", method="sph", level="L0")["stale"].startswith("changed case.U")
    assert "diverged" in row(rows, source="measured", method="sph", level="L1")["note"]


def test_sph_dem_result_gets_its_measured_row(config, tmp_path):
    """The SPH-DEM result contract is CFD-DEM's: its file is read the same way (today the smoke
    preset has no sph_dem settings, so a file claiming to be one is stale and not modelled)."""
    path = write_run(tmp_path, config, "cs30_cmc", "cfd_dem", "L0", n_elements=20000,
                     n_steps=4000, dt=1e-5, wall_s=3600.0, cores=2, n_particles=400)
    ds = make_result(dict(read_result(path).attrs, solver="sph_dem"))
    write_atomic(ds, tmp_path / "sph_dem.nc")
    rows = make_table3([tmp_path / "sph_dem.nc"], tmp_path / "table3.csv", config)
    m = row(rows, source="measured", method="sph_dem")
    assert (m["elements"], m["dem_particles"], m["steps"], m["cores"]) == (20000, 400, 4000, 2)
    assert "fluid SPH particles" in m["note"] and m["stale"]
    assert row(rows, source="cost model", method="sph_dem")["status"] == "no_model"
