"""Case matrix as data: every SPEC case validates; bad input is refused with a precise message."""

import copy
import subprocess
import sys

import pytest
import yaml

from pipebench.config import ConfigError, builtin_config, custom_case_names, levels, merge, validate_config
from pipebench.scene import build_scene

from conftest import ROOT


def test_builtin_matrix_covers_spec():
    cfg = validate_config(builtin_config())
    # the paper's cases: every one listed under its figure
    fams = [c["family"] for c in cfg["cases"].values() if "sph" in c["solvers"] or "cfd_dem" in c["solvers"]]
    assert fams.count("laminar_newtonian") == 4 and fams.count("laminar_power_law") == 5
    assert fams.count("laminar_bingham") == 4 and fams.count("laminar_hb") == 5
    assert fams.count("turbulent_newtonian") == 4 and fams.count("particle_laden_turbulent") == 2
    for preset in ("smoke", "default", "paper"):
        cfg["preset"] = preset
        assert levels(cfg, "openfoam", "laminar_newtonian")[0] == "L0"


def test_turbulence_model_and_mesh_choices():
    cfg = builtin_config()
    cfg["preset"] = "default"
    assert build_scene(cfg, "turb_re4500", "openfoam", "L0").turbulence.model == "LienLeschziner"
    assert build_scene(cfg, "turb_re12000", "openfoam", "L0").turbulence.model == "kEpsilon"
    assert build_scene(cfg, "turb_re12000_sst", "openfoam", "L0").turbulence.model == "kOmegaSST"
    # CFD-DEM keeps the paper's SST at Re 4500: its d_p-sized cells put the wall cell at y+ ~ 20
    assert build_scene(cfg, "cs30_re4500", "cfd_dem", "L0").turbulence.model == "kOmegaSST"
    assert build_scene(cfg, "newt_re100_ogrid", "openfoam", "L0").settings["mesh"] == "ogrid"
    bad = copy.deepcopy(cfg)
    bad["cases"]["newt_re100"]["turbulence_model"] = "kEpsilon"  # laminar case: refused
    with pytest.raises(ConfigError, match="newt_re100"):
        validate_config(bad)
    bad = copy.deepcopy(cfg)
    bad["cases"]["turb_re4500"]["turbulence_model"] = "kOmegaSSTLM"  # not offered
    with pytest.raises(ConfigError, match="turbulence_model"):
        validate_config(bad)


@pytest.mark.parametrize("case, field, value, expected", [
    ("hb_n08", ("fluid", "n"), 0, "case 'hb_n08': field 'fluid.n' = 0 is out of range: must be > 0"),
    ("hb_n08", ("fluid", "n"), -0.5, "field 'fluid.n' = -0.5 is out of range: must be > 0"),
    ("newt_re20", ("fluid", "mu"), -1e-3, "case 'newt_re20': field 'fluid.mu' = -0.001 is out of range: must be > 0"),
    ("newt_re20", ("fluid", "rho"), -1000, "field 'fluid.rho' = -1000 is out of range: must be > 0"),
    ("newt_re20", ("U",), 0, "case 'newt_re20': field 'U' = 0 is out of range: must be > 0"),
    ("cs30_re7800", ("particles", "C_s"), 0.64, "field 'particles.C_s' = 0.64 is out of range: must be < 0.64"),
    ("newt_re20", ("family",), "laminar_foo", "field 'family' = 'laminar_foo' is out of range: must be one of"),
    ("newt_re20", ("colour",), "red", "Additional properties are not allowed ('colour' was unexpected)"),
])
def test_bad_values_name_case_field_value_range(case, field, value, expected):
    cfg = builtin_config()
    target = cfg["cases"][case]
    for key in field[:-1]:
        target = target[key]
    target[field[-1]] = value
    with pytest.raises(ConfigError) as err:
        validate_config(cfg)
    assert expected in str(err.value)


def test_bad_case_name_and_missing_family_keys():
    cfg = builtin_config()
    cfg["cases"]["Bad-Name"] = copy.deepcopy(cfg["cases"]["newt_re20"])
    del cfg["cases"]["hb_n06"]["fluid"]["tau_y"]
    with pytest.raises(ConfigError) as err:
        validate_config(cfg)
    msg = str(err.value)
    assert "name 'Bad-Name' is not allowed: names must match ^[a-z0-9_]+$" in msg
    assert "case 'hb_n06': field 'fluid': 'tau_y' is a required property" in msg


def test_particles_only_where_the_family_has_them():
    cfg = builtin_config()
    cfg["cases"]["newt_re20"]["particles"] = {"d_p": 0.004, "rho_s": 1014, "C_s": 0.1}
    with pytest.raises(ConfigError, match="case 'newt_re20'"):
        validate_config(cfg)


def test_extra_cases_merge_and_are_custom():
    extra = {"cases": {"pl_n05": {"family": "laminar_power_law", "fluid": {"rho": 1000, "K": 0.02, "n": 0.5},
                                  "U": 0.1, "solvers": ["openfoam"]}}}
    cfg = validate_config(merge(builtin_config(), extra))
    assert custom_case_names(cfg) == ["pl_n05"]
    assert "newt_re20" in cfg["cases"]


def test_scene_states_only_needed_physics(config):
    lam = build_scene(config, "newt_re100", "openfoam", "L1")
    assert lam.turbulence is None and lam.particles is None and lam.resolution == 16
    turb = build_scene(config, "turb_re108000", "openfoam", "L0")
    assert turb.turbulence.model == "kEpsilon"
    assert build_scene(config, "turb_re4500", "openfoam", "L0").turbulence.model == "LienLeschziner"
    hb = build_scene(config, "hb_n10", "openfoam", "L0")
    assert hb.wall_shear_stress == pytest.approx(10.0, rel=2e-3) and hb.plug_radius == pytest.approx(0.3, rel=2e-3)
    with pytest.raises(KeyError, match="beyond the ladder"):
        build_scene(config, "newt_re100", "openfoam", "L9")


def test_snakemake_refuses_bad_configfile_before_running(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump({"cases": {"my_case": {
        "family": "laminar_power_law", "fluid": {"rho": 1000, "K": 0.02, "n": -1},
        "U": 0.1, "solvers": ["openfoam"]}}}))
    done = subprocess.run([sys.executable, "-m", "snakemake", "custom", "--configfile", str(bad),
                           "--cores", "1", "--directory", str(tmp_path), "--snakefile", str(ROOT / "Snakefile")],
                          capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode != 0
    out = done.stdout + done.stderr
    assert "case 'my_case': field 'fluid.n' = -1 is out of range: must be > 0" in out
    assert not (tmp_path / "results").exists()
