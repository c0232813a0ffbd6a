"""Table 3 (analysis.cost) and error against cost (analysis.error_cost) from small result files.

The result.nc files are written with the result contract's own helpers for today's config (so
they are current, not stale, unless a test changes the config): data, not a mocked solver.
"""

import copy
import csv

import pytest

from analysis.cost import _single_run_model, make_table3
from analysis.error_cost import COLUMNS, error_cost_rows, make_cost_figure
from analysis.summary import write_csv_atomic
from pipebench.result import base_attrs, make_result, read_result, with_reference, write_atomic
from pipebench.scene import build_scene
from references import paper_tables

T3 = paper_tables()["table3"]
HOUR = 3600.0


def write_run(root, config, case, solver, level, status="ok", error=None, tau=None, flux=0.0,
              **numbers):
    """root/{solver}/{case}/{level}/result.nc of today's config; single-phase ok runs get a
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
    path = root / solver / case / level / "result.nc"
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
    # one ok level: the element-step model at the paper's row's count, dt equal to the paper's
    model = row(rows, source="cost model", method="cfd_dem")
    assert int(model["elements"]) == T3["particle_laden"]["cfd_dem"]["elements"] == 255592
    assert float(model["steps"]) == pytest.approx(900)
    assert float(model["wall_h"]) == pytest.approx(300 / HOUR * 255592 / 2000, rel=1e-5)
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
    n = 255592
    assert fit["wall_h"] == pytest.approx(1e-4 * 1000 * 1000 * (n / 1000) ** 1.5 / HOUR, rel=1e-6)
    assert fit["steps"] == pytest.approx(1000 * (n / 1000) ** 0.5, rel=1e-6)
    assert "fit over 2 levels" in fit["note"] and "^1.00" in fit["note"]
    n = 228456
    assert "steps = SIMPLE iterations" in row(rows, source="measured", method="openfoam",
                                              level="L0")["note"]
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


def laminar_ladder(root, config):
    """newt_re100: OpenFOAM L0-L2 converging at order 2 (RMS error and wall shear stress), SPH
    L0 stale (written for another U) and L1 over budget; cs30_cmc CFD-DEM L0 with a 1 % flux
    error."""
    tau0 = 4e-4
    paths = []
    for k, level in enumerate(("L0", "L1", "L2")):
        h = 1 / (8 * 2**k)
        paths.append(write_run(root, config, "newt_re100", "openfoam", level, error=2.56 * h**2,
                               tau=tau0 * (1 + 6.4 * h**2), n_elements=16 * 4**k, n_steps=100,
                               wall_s=1.5 * 4**k, cores=1))
    changed = copy.deepcopy(config)
    changed["cases"]["newt_re100"]["U"] *= 2
    paths.append(write_run(root, changed, "newt_re100", "sph", "L0", error=0.05, n_elements=300,
                           n_steps=1000, dt=1e-4, wall_s=20.0, cores=1))
    paths.append(write_run(root, config, "newt_re100", "sph", "L1", status="over_budget",
                           reason="budget 45 s", n_elements=900, n_steps=500, wall_s=45.0,
                           cores=2))
    paths.append(write_run(root, config, "cs30_cmc", "cfd_dem", "L0", flux=-0.01,
                           n_elements=2000, n_steps=900, dt=1e-3, wall_s=300.0, cores=1))
    return paths


def test_error_cost_figure_and_table(config, tmp_path):
    paths = laminar_ladder(tmp_path, config)
    png = tmp_path / "cost_laminar_newtonian.png"
    rows, table = make_cost_figure("laminar_newtonian", config, paths, png)
    assert png.stat().st_size > 10000 and {t["case"] for t in table} == {"newt_re100"}
    families = ["laminar_newtonian", "particle_laden_laminar"]
    write_csv_atomic(error_cost_rows(config, paths, families), tmp_path / "ec.csv", COLUMNS)
    out = read_csv(tmp_path / "ec.csv")
    of = [row(out, solver="openfoam", level=lv) for lv in ("L0", "L1", "L2")]
    assert [float(r["error"]) for r in of] == pytest.approx([0.04, 0.01, 0.0025], rel=1e-4)
    assert [float(r["core_s"]) for r in of] == pytest.approx([1.5, 6, 24])
    assert {r["error_kind"] for r in of} == {"rms"} and {r["status"] for r in of} == {"ok"}
    # GCI only at the finest level: order 2, ratio 2, Celik: 1.25 |e21 / phi1| / (2^2 - 1)
    phi = [4e-4 * (1 + 6.4 / (8 * 2**k) ** 2) for k in (1, 2)]
    gci = 1.25 * abs((phi[1] - phi[0]) / phi[1]) / 3
    assert float(of[2]["gci_fine21"]) == pytest.approx(gci, rel=1e-4)
    assert of[2]["gci_flag"] == "monotonic" and of[2]["gci_levels"] == "L0;L1;L2"
    assert of[0]["gci_fine21"] == of[1]["gci_fine21"] == ""
    stale = row(out, solver="sph", level="L0")
    assert stale["stale"].startswith("changed case.U") and stale["status"] == "ok"
    over = row(out, solver="sph", level="L1")
    assert over["status"] == "over_budget" and over["error"] == "" and over["core_s"] == "90"
    flux = row(out, source="measured", solver="cfd_dem")
    assert flux["error_kind"] == "flux" and float(flux["error"]) == pytest.approx(0.01, rel=1e-6)
    assert flux["family"] == "particle_laden_laminar"
    # the paper's CPU costs: Re 100 for the laminar Newtonian family, C_s 30 % for the other
    paper = {(r["family"], r["solver"]): float(r["core_s"]) for r in out if r["source"] == "paper"}
    assert paper == pytest.approx({
        ("laminar_newtonian", "cfd"): 0.05 * HOUR * 12, ("laminar_newtonian", "sph"): 12.6 * HOUR * 12,
        ("particle_laden_laminar", "cfd_dem"): 23.6 * HOUR * 12,
        ("particle_laden_laminar", "sph_dem"): 372 * HOUR * 12})
    assert all(r["error"] == "" and "no error" in r["reason"] for r in out if r["source"] == "paper")
    # the figure's rows are the family's: the stale and the over-budget run are in them
    assert {(r["solver"], r["level"]) for r in rows if r["source"] == "measured"} == {
        ("openfoam", "L0"), ("openfoam", "L1"), ("openfoam", "L2"), ("sph", "L0"), ("sph", "L1")}
