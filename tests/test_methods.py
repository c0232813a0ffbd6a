"""Coupled methods against each other (analysis.methods, results/tables/particle_methods*.csv):
results written by the test through the result writer, and the repository's archived CFD-DEM and
SPH-DEM runs of the laminar C_s 30 % case. No solver runs."""

import csv
import math
import shutil

import numpy as np
import pytest

from analysis.methods import (COLUMNS, LAMINAR_LIQUID_RMS_BAR, band_rms, pair_notes,
                              particle_method_rows, profile_rms)
from pipebench.binning import N_RINGS, N_SECTIONS, r_signed, wall_layer_sections
from pipebench.campaign import workflow_config
from pipebench.result import base_attrs, make_result, read_result, write_atomic
from pipebench.scene import build_scene
from pipebench.tables import write_csv_atomic

from conftest import ROOT


@pytest.fixture(scope="module")
def cfg():
    return workflow_config("default")


def profiles(U, du=0.0, dc=0.0):
    """A laminar-looking liquid and particle profile over U, and c/C_s heavier below; du (in U)
    and dc are added to every section."""
    xi = np.abs(r_signed(1.0))
    u = U * (2 * (1 - xi**2) + du)
    c = np.where(np.arange(N_SECTIONS) < N_RINGS, 1.5, 0.5) + dc
    c[[0, 1, N_SECTIONS - 2, N_SECTIONS - 1]] = 0.0  # outer rings: no particle centre
    up = u.copy()
    up[[0, 1, N_SECTIONS - 1]] = np.nan
    return {"u_liquid": u, "u_liquid_std": 0 * u, "u_particle": up, "u_particle_std": 0 * u,
            "c_over_cs": c}


def write_run(cfg, root, key, case, level="L0", status="ok", reason="", **shape):
    scene = build_scene(cfg, case, key, level)
    attrs = dict(base_attrs(scene), status=status, reason=reason, wall_s=12.5,
                 U_measured=scene.U)
    path = root / "runs" / "default" / key / case / level / "result.nc"
    write_atomic(make_result(attrs, **profiles(scene.U, **shape)), path)
    return path


def only(rows, case):
    (row,) = [r for r in rows if r["case"] == case]
    return row


def test_identical_profiles_give_zero_and_pass(cfg, tmp_path):
    paths = [write_run(cfg, tmp_path, k, "cs10_cmc") for k in ("cfd_dem", "sph_dem")]
    row = only(particle_method_rows(cfg, ["cs10_cmc"], paths), "cs10_cmc")
    assert (row["method_a"], row["method_b"], row["status"]) == ("sph_dem", "cfd_dem", "ok")
    for name in ("u_liquid", "u_particle", "c_over_cs"):
        for half in ("", "_lower", "_upper"):
            assert row[f"rms_{name}{half}"] == 0.0
    assert row["n_sections_u_liquid"] == 40 and row["n_sections_u_particle"] == 37
    assert row["n_sections_c_over_cs"] == 36  # both 0 in the four outer rings
    assert row["c_over_cs_asymmetry_a"] == row["c_over_cs_asymmetry_b"] == pytest.approx(3.0)
    assert row["verdict"].startswith("pass") and row["liquid_rms_bar"] == LAMINAR_LIQUID_RMS_BAR
    # the wall layer: the 7 rings within d_p = 0.2 R of the wall (inner edges from sqrt(13/20) R)
    assert row["c_over_cs_wall_layer_lower_a"] == pytest.approx(5 * 1.5 / 7)
    assert row["c_over_cs_wall_layer_upper_b"] == pytest.approx(5 * 0.5 / 7)


def test_wall_layer_sections_are_the_rings_within_the_depth_of_the_wall():
    lower, upper = wall_layer_sections(1.0, 0.2)
    assert list(upper) == list(range(N_SECTIONS - 7, N_SECTIONS)) and list(lower) == list(range(6, -1, -1))
    assert all(r_signed(1.0)[i] >= 0.8 for i in upper)
    assert wall_layer_sections(1.0, 0.02)[1].size == 0  # thinner than the outer ring


def test_a_difference_in_the_wall_layer_is_told_apart_from_the_core(cfg, tmp_path):
    """+0.1 U in the 14 wall-layer rings of both halves (d_p = 0.2 R) and +0.02 U in the 26 core
    sections: the split gives each back, the whole their RMS, and the row and panel carry it."""
    lower, upper = wall_layer_sections(1.0, 0.2)
    d = np.full(N_SECTIONS, 0.02)
    d[np.concatenate([lower, upper])] = 0.1
    out = band_rms(d, np.zeros(N_SECTIONS), 1.0, "u_liquid", 1.0, 0.2)
    assert out == {"rms_u_liquid_core": pytest.approx(0.02), "rms_u_liquid_wall_layer": pytest.approx(0.1)}
    d[0] = np.nan  # an empty section counts in neither band
    assert band_rms(d, np.zeros(N_SECTIONS), 1.0, "u_liquid", 1.0, 0.2)["rms_u_liquid_wall_layer"] == pytest.approx(0.1)
    paths = [write_run(cfg, tmp_path, "cfd_dem", "cs30_cmc"),
             write_run(cfg, tmp_path, "sph_dem", "cs30_cmc", du=0.04)]
    row = only(particle_method_rows(cfg, ["cs30_cmc"], paths), "cs30_cmc")
    assert row["rms_u_liquid_core"] == pytest.approx(0.04) and row["rms_u_liquid_wall_layer"] == pytest.approx(0.04)
    # the particle profile is NaN in three outer rings, which leaves 11 of the 14 in its wall layer
    assert row["rms_u_particle_wall_layer"] == pytest.approx(0.04)
    (note,) = pair_notes([read_result(p) for p in paths])
    assert "core 4.0, wall layer 4.0)" in note


def test_a_known_offset_gives_its_rms_and_the_bar_judges_it(cfg, tmp_path):
    paths = [write_run(cfg, tmp_path, "cfd_dem", "cs10_cmc"),
             write_run(cfg, tmp_path, "sph_dem", "cs10_cmc", du=0.03, dc=0.2),
             write_run(cfg, tmp_path, "cfd_dem", "cs30_cmc"),
             write_run(cfg, tmp_path, "sph_dem", "cs30_cmc", du=0.06)]
    rows = particle_method_rows(cfg, ["cs10_cmc", "cs30_cmc"], paths)
    row = only(rows, "cs10_cmc")
    for half in ("", "_lower", "_upper"):
        assert row[f"rms_u_liquid{half}"] == pytest.approx(0.03, rel=1e-12)
        assert row[f"rms_u_particle{half}"] == pytest.approx(0.03, rel=1e-12)
    # c/C_s + 0.2 where particles are; the outer rings, empty in both, do not count
    assert row["rms_c_over_cs"] == pytest.approx(0.2) and row["n_sections_c_over_cs"] == 36
    assert row["c_over_cs_lower_mean_a"] == pytest.approx(18 * 1.7 / 20)
    assert row["c_over_cs_asymmetry_b"] == pytest.approx(3.0)
    assert row["verdict"].startswith("pass")
    assert only(rows, "cs30_cmc")["verdict"].startswith("fail")
    # one half apart: the other half is 0 and the whole the RMS over both
    d = np.where(np.arange(N_SECTIONS) < N_RINGS, 0.04, 0.0)
    out = profile_rms(d, np.zeros(N_SECTIONS), 1.0, "u_liquid")
    assert (out["rms_u_liquid_lower"], out["rms_u_liquid_upper"]) == (pytest.approx(0.04), 0.0)
    assert out["rms_u_liquid"] == pytest.approx(0.04 / math.sqrt(2))
    # the same numbers on the figure panel
    (note,) = pair_notes([read_result(p) for p in paths[:2]])
    assert note.startswith("sph_dem L0 vs cfd_dem L0: liquid RMS 3.0 % U (lower 3.0, upper 3.0; core 3.0")


def test_turbulent_cases_get_numbers_without_the_bar(cfg, tmp_path):
    paths = [write_run(cfg, tmp_path, "cfd_dem", "cs30_re7800"),
             write_run(cfg, tmp_path, "sph_dem", "cs30_re7800", du=0.08)]
    row = only(particle_method_rows(cfg, ["cs30_re7800"], paths), "cs30_re7800")
    assert row["rms_u_liquid"] == pytest.approx(0.08)
    assert row["verdict"] == "no bar (turbulent)" and row["liquid_rms_bar"] == ""


def test_a_missing_or_not_ok_run_gives_its_status_row(cfg, tmp_path):
    cfd = write_run(cfg, tmp_path, "cfd_dem", "cs10_cmc")
    coarse = write_run(cfg, tmp_path, "sph_dem", "cs10_cmc", "L0", du=0.01)
    fine = write_run(cfg, tmp_path, "sph_dem", "cs10_cmc", "L1", status="over_budget",
                     reason="budget_s (7200 s) ended it")
    missing = tmp_path / "runs" / "default" / "sph_dem" / "cs10_cmc" / "L2" / "result.nc"
    # the finest ok level is judged, and the row says what the finer levels were
    row = only(particle_method_rows(cfg, ["cs10_cmc"], [cfd, coarse, fine, missing]), "cs10_cmc")
    assert (row["status"], row["level_a"]) == ("ok", "L0")
    assert row["rms_u_liquid"] == pytest.approx(0.01)
    assert "finer L2: no result" in row["reason"]
    assert "finer L1 over_budget: budget_s (7200 s) ended it" in row["reason"]
    # no ok level: the finest run's status and reason, no numbers
    row = only(particle_method_rows(cfg, ["cs10_cmc"], [cfd, fine]), "cs10_cmc")
    assert (row["status"], row["status_a"], row["level_a"]) == ("over_budget", "over_budget", "L1")
    assert "budget_s (7200 s) ended it" in row["reason"] and "rms_u_liquid" not in row
    assert row["verdict"] == "not judged: sph_dem over_budget"
    # no file at all, and a method the workflow does not run (case_pending)
    row = only(particle_method_rows(cfg, ["cs10_cmc"], [missing], [
        ("cs10_cmc", "cfd_dem", "not_run", "not run here: left out by solvers_to_run")]), "cs10_cmc")
    assert (row["status_a"], row["status_b"]) == ("not_run", "not_run")
    assert str(missing) in row["reason"] and "left out by solvers_to_run" in row["reason"]
    # a case with one coupled method says so; single-phase cases give no row
    rows = particle_method_rows(cfg, ["cs10_cmc", "newt_re20"], [cfd])
    assert len(rows) == 1 and rows[0]["reason"].endswith("the case has no second coupled method")
    table = tmp_path / "particle_methods.csv"
    write_csv_atomic(rows, table, COLUMNS)
    assert list(csv.DictReader(open(table)))[0]["status_b"] == "ok"


def test_both_methods_must_share_pipebenchs_binning(cfg, tmp_path):
    paths = [write_run(cfg, tmp_path, k, "cs10_cmc") for k in ("cfd_dem", "sph_dem")]
    for p in paths:  # the writer puts every result on pipebench.binning's sections
        ds = read_result(p)
        assert np.array_equal(ds["r_signed"].values, r_signed(ds.attrs["R"]))
    ds = read_result(paths[1])
    ds = ds.assign_coords(r_signed=("section", np.linspace(-1, 1, N_SECTIONS)))
    write_atomic(ds, paths[1])
    with pytest.raises(ValueError, match="cs10_cmc sph_dem L0: not on pipebench's 40-section"):
        particle_method_rows(cfg, ["cs10_cmc"], paths)


def test_the_archived_cs30_cmc_pair_gives_finite_numbers(cfg, tmp_path):
    # copied directly: restore would leave a run out once its settings changed (stale)
    paths = []
    for key in ("cfd_dem", "sph_dem"):
        dest = tmp_path / "runs" / "default" / key / "cs30_cmc" / "L0" / "result.nc"
        dest.parent.mkdir(parents=True)
        shutil.copyfile(ROOT / "campaign" / "default" / key / "cs30_cmc" / "L0" / "result.nc", dest)
        paths.append(dest)
    row = only(particle_method_rows(cfg, ["cs30_cmc"], paths), "cs30_cmc")
    numbers = {k: row[k] for k in COLUMNS if k.startswith(("rms_", "c_over_cs_"))}
    print("archived cs30_cmc, sph_dem against cfd_dem:", row["verdict"], numbers)
    assert row["status"] == "ok" and row["n_sections_u_liquid"] == N_SECTIONS
    assert all(math.isfinite(v) for v in numbers.values())
    assert row["verdict"].startswith(("pass", "fail"))
    # the pair's known split: the core within the bar, the wall layer not
    assert row["rms_u_liquid_core"] < LAMINAR_LIQUID_RMS_BAR < row["rms_u_liquid_wall_layer"]
