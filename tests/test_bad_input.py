"""Bad input as a new user types it: each row is refused before anything runs, with a message that
names the case (or config), the field and the allowed range; Snakemake stops at parse time and
leaves no results/ behind. Numbers written as YAML 1.1 text (`1e-3`) are read as numbers."""

import copy
import functools
import subprocess
import sys

import pytest
import yaml

from pipebench.config import (ConfigError, builtin_config, coerce_numbers, merge, nonfinite_errors,
                              schema_errors, validate_config)

from conftest import ROOT

NAN, INF = float("nan"), float("inf")
NEWT = {"family": "laminar_newtonian", "fluid": {"rho": 1000, "mu": 1.0e-3}, "U": 0.01,
        "solvers": ["openfoam"]}
POWER = {"family": "laminar_power_law", "fluid": {"rho": 1000, "K": 0.02, "n": 0.8}, "U": 0.135,
         "solvers": ["openfoam"]}
BINGHAM = {"family": "laminar_bingham", "fluid": {"rho": 1000, "K": 0.2, "tau_y": 5}, "U": 0.152,
           "solvers": ["openfoam"]}
TURB = {"family": "turbulent_newtonian", "fluid": {"rho": 1000, "mu": 1.0e-3}, "U": 0.2,
        "solvers": ["openfoam"]}
LADEN = {"family": "particle_laden_laminar", "fluid": {"rho": 1000, "K": 0.2, "n": 0.89}, "U": 0.1,
         "particles": {"d_p": 0.004, "rho_s": 1014, "C_s": 0.1}, "solvers": ["cfd_dem"]}


def case(name, template, **changes):
    """A config overlay with one new case: template with dotted fields set (None deletes)."""
    c = copy.deepcopy(template)
    for dotted, value in changes.items():
        *parents, leaf = dotted.split("__")
        target = c
        for key in parents:
            target = target[key]
        if value is None:
            target.pop(leaf)
        else:
            target[leaf] = value
    return {"cases": {name: c}}


def preset_ladder(value, field="budget_s"):
    return {"presets": {"smoke": {"openfoam": {"laminar": {field: value}}}}}


def sph_schemes(schemes, solver="sph", regime="laminar"):
    """A config overlay that gives the smoke preset's regime of solver these further schemes."""
    return {"presets": {"smoke": {solver: {regime: {"schemes": schemes}}}}}


def point(name, preset="smoke", **fields):
    """A config overlay with one stability point (an SPH dt_factor point unless fields say)."""
    p = dict({"solver": "sph", "case": "newt_re100", "parameter": "dt_factor", "value": 2.0}, **fields)
    return {"stability": {preset: {"points": {name: p}}}}


# (overlay merged into the built-in config, the message it must give)
BAD = [
    # numbers that are not finite: NaN passes every JSON-schema bound, so it has its own check
    (case("bad_rho_nan", NEWT, fluid__rho=NAN), "case 'bad_rho_nan': field 'fluid.rho' = nan is out of range: must be a finite number"),
    (case("bad_u_inf", NEWT, U=INF), "case 'bad_u_inf': field 'U' = inf is out of range: must be a finite number"),
    (case("bad_mu_ninf", NEWT, fluid__mu=-INF), "case 'bad_mu_ninf': field 'fluid.mu' = -inf is out of range: must be a finite number"),
    (case("bad_tauy_nan", BINGHAM, fluid__tau_y=NAN), "case 'bad_tauy_nan': field 'fluid.tau_y' = nan is out of range: must be a finite number"),
    (case("bad_cs_nan", LADEN, particles__C_s=NAN), "case 'bad_cs_nan': field 'particles.C_s' = nan is out of range: must be a finite number"),
    (preset_ladder(INF), "config: field 'presets.smoke.openfoam.laminar.budget_s' = inf is out of range: must be a finite number"),
    # negative or zero physical values, values past the schema's bounds
    (case("bad_rho0", NEWT, fluid__rho=0), "case 'bad_rho0': field 'fluid.rho' = 0 is out of range: must be > 0"),
    (case("bad_mu_neg", NEWT, fluid__mu=-1.0e-3), "case 'bad_mu_neg': field 'fluid.mu' = -0.001 is out of range: must be > 0"),
    (case("bad_u0", NEWT, U=0), "case 'bad_u0': field 'U' = 0 is out of range: must be > 0"),
    (case("bad_u_fast", NEWT, U=25), "case 'bad_u_fast': field 'U' = 25 is out of range: must be <= 20"),
    (case("bad_n0", POWER, fluid__n=0), "case 'bad_n0': field 'fluid.n' = 0 is out of range: must be > 0"),
    (case("bad_n5", POWER, fluid__n=5), "case 'bad_n5': field 'fluid.n' = 5 is out of range: must be <= 3"),
    (case("bad_k0", POWER, fluid__K=0), "case 'bad_k0': field 'fluid.K' = 0 is out of range: must be > 0"),
    (case("bad_tauy_neg", BINGHAM, fluid__tau_y=-1), "case 'bad_tauy_neg': field 'fluid.tau_y' = -1 is out of range: must be >= 0"),
    (case("bad_dp0", LADEN, particles__d_p=0), "case 'bad_dp0': field 'particles.d_p' = 0 is out of range: must be > 0"),
    (case("bad_rhos_neg", LADEN, particles__rho_s=-1), "case 'bad_rhos_neg': field 'particles.rho_s' = -1 is out of range: must be > 0"),
    (case("bad_cs_rcp", LADEN, particles__C_s=0.64), "case 'bad_cs_rcp': field 'particles.C_s' = 0.64 is out of range: must be < 0.64"),
    (case("bad_cs_07", LADEN, particles__C_s=0.7), "case 'bad_cs_07': field 'particles.C_s' = 0.7 is out of range: must be < 0.64"),
    (preset_ladder([1, 2], "ladder"), "config: field 'presets.smoke.openfoam.laminar.ladder.0' = 1 is out of range: must be >= 2"),
    (preset_ladder([8, 16.5], "ladder"), "config: field 'presets.smoke.openfoam.laminar.ladder.1' = 16.5 is out of range: must be of type integer"),
    # numbers that are not numbers: the message says how to write one
    (case("bad_mu_comma", NEWT, fluid__mu="1,5e-3"), "case 'bad_mu_comma': field 'fluid.mu' = '1,5e-3' is not a number: must be of type number; write it as a plain number, e.g. 1.0e-3"),
    (case("bad_u_word", NEWT, U="fast"), "case 'bad_u_word': field 'U' = 'fast' is not a number: must be of type number"),
    # keys a family does not have
    (case("bad_newt_tauy", NEWT, fluid__tau_y=5), "case 'bad_newt_tauy': field 'fluid' has keys its family does not allow: ['tau_y']"),
    (case("bad_pl_mu", POWER, fluid__mu=1.0e-3), "case 'bad_pl_mu': field 'fluid' has keys its family does not allow: ['mu']"),
    (case("bad_bingham_n", BINGHAM, fluid__n=0.5), "case 'bad_bingham_n': field 'fluid.n' = 0.5 is out of range: must be exactly 1"),
    (case("bad_newt_particles", NEWT, particles=LADEN["particles"]), "case 'bad_newt_particles': field '(entry)' has keys its family does not allow: ['particles']"),
    (case("bad_laden_nopart", LADEN, particles=None), "case 'bad_laden_nopart': field '(entry)': 'particles' is a required property"),
    (case("bad_lam_turbmodel", NEWT, turbulence_model="kEpsilon"), "case 'bad_lam_turbmodel': field '(entry)' has keys its family does not allow: ['turbulence_model']"),
    (case("bad_laden_mesh", LADEN, mesh="ogrid"), "case 'bad_laden_mesh': field '(entry)' has keys its family does not allow: ['mesh']"),
    (case("bad_bingham_notau", BINGHAM, fluid__tau_y=None), "case 'bad_bingham_notau': field 'fluid': 'tau_y' is a required property"),
    (case("bad_colour", NEWT, colour="red"), "case 'bad_colour': field '(entry)': Additional properties are not allowed ('colour' was unexpected)"),
    # names outside the offered lists
    (case("bad_family", NEWT, family="laminar_foo"), "case 'bad_family': field 'family' = 'laminar_foo' is out of range: must be one of ['laminar_newtonian',"),
    (case("bad_solver", NEWT, solvers=["fluent"]), "case 'bad_solver': field 'solvers.0' = 'fluent' is out of range: must be one of ['openfoam', 'sph', 'cfd_dem', 'sph_dem']"),
    (case("bad_turbmodel", TURB, turbulence_model="kOmegaSSTLM"), "case 'bad_turbmodel': field 'turbulence_model' = 'kOmegaSSTLM' is out of range: must be one of ['LienLeschziner',"),
    (case("bad_mesh", NEWT, mesh="hex"), "case 'bad_mesh': field 'mesh' = 'hex' is out of range: must be one of ['wedge', 'ogrid']"),
    (case("bad_figure", NEWT, figure="fig99"), "case 'bad_figure': field 'figure' = 'fig99' is out of range: must be one of ['fig06',"),
    ({"preset": "huge"}, "config: field 'preset' = 'huge' is out of range: must be one of ['smoke', 'default', 'paper']"),
    ({"presets": {"huge": {}}}, "config: name 'huge' is not allowed: names must be one of ['smoke', 'default', 'paper']"),
    ({"solvers_to_run": ["fluent"]}, "config: field 'solvers_to_run.0' = 'fluent' is out of range: must be one of ['openfoam', 'sph', 'cfd_dem', 'sph_dem']"),
    ({"pept": {"newt_re20": "p.txt"}}, "config: field 'pept.newt_re20' = 'p.txt' is out of range: must be matching ^[A-Za-z0-9_./-]+[.]nc$"),
    # case names: they become paths and job names
    (case("x;rm -rf ~", NEWT), "config: name 'x;rm -rf ~' is not allowed: names must match ^[a-z0-9_]+$"),
    (case("../../etc", NEWT), "config: name '../../etc' is not allowed: names must match ^[a-z0-9_]+$"),
    (case("$(id)", NEWT), "config: name '$(id)' is not allowed: names must match ^[a-z0-9_]+$"),
    (case("My_Case", NEWT), "config: name 'My_Case' is not allowed: names must match ^[a-z0-9_]+$"),
    (case("a" * 65, NEWT), f"config: name '{'a' * 65}' is not allowed: names must be at most 64 characters"),
    # physically contradictory cases that the schema's per-field bounds let through
    (case("bad_laminar_re", NEWT, fluid__mu=1.0e-6, U=20), "case 'bad_laminar_re': Re = 8e+08 (rho U D / mu) is out of range for family 'laminar_newtonian': must be <= 2100 (laminar)"),
    (case("bad_pl_re", POWER, U=5), "case 'bad_pl_re': Re = 3.793e+04 (Metzner-Reed"),
    (case("bad_turb_re", TURB, U=0.001), "case 'bad_turb_re': Re = 40 (rho U D / mu) is out of range for family 'turbulent_newtonian': must be >= 4000 (fully turbulent)"),
    (case("bad_plug", BINGHAM, fluid__K=0.001, fluid__tau_y=10000, U=1.0e-4), "case 'bad_plug': plug radius r_p/R = tau_y/tau_w = 0.999968 is out of range: must be < 0.9"),
    (case("bad_dp_big", LADEN, particles__d_p=0.02), "case 'bad_dp_big': field 'particles.d_p' = 0.02 is out of range: must be <= 0.01 (D/4, pipe diameter D = 0.04 m)"),
    (case("bad_cs_pack", LADEN, particles__C_s=0.6), "case 'bad_cs_pack': field 'particles.C_s' = 0.6 is out of range for solver 'cfd_dem': must be <= 0.55"),
    (case("bad_laden_openfoam", LADEN, solvers=["openfoam"]), "case 'bad_laden_openfoam': field 'solvers' lists 'openfoam', which has no particle_laden settings in preset 'default': must be one of ['cfd_dem', 'sph_dem']"),
    (case("bad_newt_cfddem", NEWT, solvers=["cfd_dem"]), "case 'bad_newt_cfddem': field 'solvers' lists 'cfd_dem', which has no laminar settings in preset 'default': must be one of ['openfoam', 'sph']"),
    (preset_ladder([32, 16], "ladder"), "config: field 'presets.smoke.openfoam.laminar.ladder' = [32, 16] is out of range: must increase from L0 (coarsest)"),
    ({"smoke_cases": ["no_such_case"]}, "config: smoke_cases names 'no_such_case', which is not a case"),
    ({"pept": {"no_such_case": "p.nc"}}, "config: pept names 'no_such_case', which is not a case"),
    ({"pept": {"newt_re20": "missing/pept.nc"}}, "config: field 'pept.newt_re20' = 'missing/pept.nc': file not found"),
    # further SPH schemes of a regime (`schemes`): names, the solvers that take them, their settings
    (sph_schemes({"wcsph": {}}), "config: name 'wcsph' is not allowed: names must be one of ['paper', 'edac', 'deltaplus'] (under 'presets.smoke.sph.laminar.schemes')"),
    (sph_schemes({"edac": {}}), "config: field 'presets.smoke.sph.laminar.schemes.edac' repeats the regime's own scheme 'edac': must be another scheme than field 'presets.smoke.sph.laminar.scheme'"),
    (sph_schemes({"paper": {"scheme": "edac"}}), "config: field 'presets.smoke.sph.laminar.schemes.paper.scheme' is not allowed: the name 'paper' is the scheme these settings run"),
    (sph_schemes({"paper": {"ladder": [15, 10]}}), "config: field 'presets.smoke.sph.laminar.schemes.paper.ladder' = [15, 10] is out of range: must increase from L0 (coarsest)"),
    (sph_schemes({"paper": {"budget_s": 0}}), "config: field 'presets.smoke.sph.laminar.schemes.paper.budget_s' = 0 is out of range: must be > 0"),
    (sph_schemes({"deltaplus": {"shift_cap": 2}}), "config: field 'presets.smoke.sph.laminar.schemes.deltaplus.shift_cap' = 2 is out of range: must be <= 1"),
    (sph_schemes({"deltaplus": {"shift_ale": "eulerian"}}), "config: field 'presets.smoke.sph.laminar.schemes.deltaplus.shift_ale' = 'eulerian' is out of range: must be one of ['gradient', 'conservative', 'none']"),
    (sph_schemes({"paper": []}), "config: field 'presets.smoke.sph.laminar.schemes.paper' = [] is out of range: must be of type object"),
    (sph_schemes({"paper": {}}, solver="openfoam"), "config: field 'presets.smoke.openfoam.laminar.schemes' is not allowed for solver 'openfoam': only ['sph'] run further schemes"),
    (sph_schemes({"edac": {}}, solver="sph_dem", regime="particle_laden"), "config: field 'presets.smoke.sph_dem.particle_laden.schemes' is not allowed for solver 'sph_dem'"),
    (point("bad_pt_schemes", settings={"schemes": {"paper": {}}}), "stability point 'bad_pt_schemes' (preset smoke): field 'settings.schemes' is not allowed: a stability point runs one scheme (set `scheme`)"),
    # stability points (config `stability:`): schema, then the point against its base case
    (point("bad_param", parameter="viscosity"), "config: field 'stability.smoke.points.bad_param.parameter' = 'viscosity' is out of range: must be one of ['dt_factor',"),
    (point("bad_dt_nan", value=NAN), "config: field 'stability.smoke.points.bad_dt_nan.value' = nan is out of range: must be a finite number"),
    (point("bad_level", level="top"), "config: field 'stability.smoke.points.bad_level.level' = 'top' is out of range: must be matching ^L[0-9]+$"),
    (point("Bad-Name"), "config: name 'Bad-Name' is not allowed: names must match ^[a-z0-9_]+$"),
    (point("bad_expect", expect="fine"), "config: field 'stability.smoke.points.bad_expect.expect' = 'fine' is out of range: must be one of ['ok', 'unstable', 'over_budget', 'failed']"),
    ({"stability": {"smoke": {"settings": {"sph": {"dt_factor": 0}}, "points": {}}}}, "config: field 'stability.smoke.settings.sph.dt_factor' = 0 is out of range: must be > 0"),
    ({"stability": {"smoke": {"settings": {"sph": {"colour": 1}}, "points": {}}}}, "config: field 'stability.smoke.settings.sph': Additional properties are not allowed ('colour' was unexpected)"),
    (point("bad_dt_big", settings={"dt_factor": 500}), "config: field 'stability.smoke.points.bad_dt_big.settings.dt_factor' = 500 is out of range: must be <= 100"),
    (point("bad_base", case="no_such_case"), "stability point 'bad_base' (preset smoke): field 'case' names 'no_such_case', which is not a case"),
    (point("bad_of_dt", solver="openfoam"), "stability point 'bad_of_dt' (preset smoke): parameter 'dt_factor' does not apply to solver 'openfoam': must be one of ['sph', 'cfd_dem', 'sph_dem']"),
    (point("bad_sph_e", parameter="E", value=1.0e+9), "stability point 'bad_sph_e' (preset smoke): parameter 'E' does not apply to solver 'sph': must be one of ['cfd_dem']"),
    (point("bad_re_pl", case="pl_n06", parameter="Re", value=100), "stability point 'bad_re_pl' (preset smoke): parameter 'Re' needs a Newtonian base case (fluid.mu); case 'pl_n06' is laminar_power_law"),
    (point("bad_cs_newt", parameter="C_s", value=0.3, solver="openfoam"), "stability point 'bad_cs_newt' (preset smoke): parameter 'C_s' needs a particle-laden base case; case 'newt_re100' is laminar_newtonian"),
    (point("bad_dem_newt", solver="cfd_dem"), "stability point 'bad_dem_newt' (preset smoke): field 'solver' = 'cfd_dem' has no laminar settings in preset 'smoke': must be one of ['openfoam', 'sph']"),
    (point("bad_lv", level="L5"), "stability point 'bad_lv' (preset smoke): field 'level' = 'L5' is beyond the ladder [10]"),
    (point("bad_n_newt", parameter="n", value=0.5, solver="openfoam"), "stability point 'bad_n_newt' (preset smoke), case 'newt_re100' with n = 0.5: field 'fluid' has keys its family does not allow: ['n']"),
    (point("bad_re_high", parameter="Re", value=5000, solver="openfoam"), "stability point 'bad_re_high' (preset smoke), case 'newt_re100' with Re = 5000: Re = 5000 (rho U D / mu) is out of range for family 'laminar_newtonian': must be <= 2100"),
    (point("bad_tauy_plug", case="stab_bingham_u0436", solver="openfoam", parameter="tau_y", value=100), "stability point 'bad_tauy_plug' (preset smoke), case 'stab_bingham_u0436' with tau_y = 100: plug radius r_p/R"),
    (point("bad_cs_dense", case="cs30_re7800", solver="cfd_dem", parameter="C_s", value=0.6), "stability point 'bad_cs_dense' (preset smoke), case 'cs30_re7800' with C_s = 0.6: field 'particles.C_s' = 0.6 is out of range for solver 'cfd_dem': must be <= 0.55"),
    # MPI ranks: the LAMMPS solvers' regime setting (OpenFOAM has its case field openfoam_ranks)
    ({"presets": {"smoke": {"sph": {"laminar": {"ranks": 0}}}}}, "config: field 'presets.smoke.sph.laminar.ranks' = 0 is out of range: must be >= 1"),
    ({"presets": {"smoke": {"sph": {"turbulent": {"ranks": 512}}}}}, "config: field 'presets.smoke.sph.turbulent.ranks' = 512 is out of range: must be <= 256"),
    ({"presets": {"smoke": {"sph_dem": {"particle_laden": {"ranks": 1.5}}}}}, "config: field 'presets.smoke.sph_dem.particle_laden.ranks' = 1.5 is out of range: must be of type integer"),
    (preset_ladder(2, "ranks"), "config: field 'presets.smoke.openfoam.laminar.ranks' = 2 is out of range: must be exactly 1"),
    ({"presets": {"smoke": {"cfd_dem": {"particle_laden": {"ranks": 2}}}}}, "config: field 'presets.smoke.cfd_dem.particle_laden.ranks' = 2 is out of range: must be exactly 1"),
    # OpenMP threads per rank: solver sph only
    ({"presets": {"smoke": {"sph": {"laminar": {"threads": 0}}}}}, "config: field 'presets.smoke.sph.laminar.threads' = 0 is out of range: must be >= 1"),
    ({"presets": {"smoke": {"sph": {"laminar": {"threads": 65}}}}}, "config: field 'presets.smoke.sph.laminar.threads' = 65 is out of range: must be <= 64"),
    ({"presets": {"smoke": {"sph_dem": {"particle_laden": {"threads": 2}}}}}, "config: field 'presets.smoke.sph_dem.particle_laden.threads' = 2 is out of range: must be exactly 1"),
    ({"presets": {"smoke": {"sph": {"laminar": {"max_steps": 0}}}}}, "config: field 'presets.smoke.sph.laminar.max_steps' = 0 is out of range: must be >= 1"),
]


def merged(overlay):
    return merge(builtin_config(), copy.deepcopy(overlay))


def test_table_has_forty_rows():
    assert len(BAD) >= 40


@pytest.mark.parametrize("overlay, expected", BAD, ids=[m.split(":")[0] + f"-{i}" for i, (_, m) in enumerate(BAD)])
def test_bad_input_is_refused_with_its_message(overlay, expected):
    with pytest.raises(ConfigError) as err:
        validate_config(merged(overlay))
    assert expected in str(err.value)


def test_yaml11_number_text_is_read_as_the_number():
    cfg = merged(case("my_case", NEWT, fluid__mu="1e-3", U="5E-3"))
    cfg["presets"]["smoke"]["openfoam"]["laminar"].update(ladder=["8", "1.6e1"], budget_s="1.2E+2")
    validate_config(cfg)
    assert cfg["cases"]["my_case"]["fluid"]["mu"] == 1.0e-3 and cfg["cases"]["my_case"]["U"] == 5.0e-3
    laminar = cfg["presets"]["smoke"]["openfoam"]["laminar"]
    assert laminar["ladder"] == [8, 16] and all(type(n) is int for n in laminar["ladder"])
    assert laminar["budget_s"] == 120.0
    # text where the schema wants text stays text
    cfg = coerce_numbers({"cases": {"c": {"description": "1e-3"}}})
    assert cfg["cases"]["c"]["description"] == "1e-3"


def snakemake(tmp_path, *args):
    done = subprocess.run([sys.executable, "-m", "snakemake", "-n", "--cores", "1", "--directory",
                           str(tmp_path), "--snakefile", str(ROOT / "Snakefile"), *args],
                          capture_output=True, text=True, cwd=tmp_path)
    return done.returncode, done.stdout + done.stderr


@functools.cache
def stage(index):
    """0: refused as not finite, 1: by the schema, 2: by the checks after it (each stage stops
    the ones after it, so a configfile that mixes them reports only the first)."""
    cfg = coerce_numbers(merged(BAD[index][0]))
    return 0 if nonfinite_errors(cfg) else 1 if schema_errors(cfg) else 2


@pytest.mark.parametrize("which", [0, 1, 2])
def test_snakemake_refuses_every_row_before_running(tmp_path, which):
    """All rows of one stage in one configfile: every message appears, no results/ appears."""
    rows = [(o, m) for i, (o, m) in enumerate(BAD) if stage(i) == which and set(o) == {"cases"}]
    extra = {}
    for overlay, _ in rows:
        extra = merge(extra, overlay)
    (tmp_path / "bad.yaml").write_text(yaml.safe_dump(extra))
    rc, out = snakemake(tmp_path, "custom", "--configfile", "bad.yaml")
    assert rc != 0
    for _, message in rows:
        assert message in out
    assert not (tmp_path / "results").exists()


def test_snakemake_reads_yaml11_numbers_a_user_writes(tmp_path):
    (tmp_path / "mine.yaml").write_text(
        "cases:\n  my_case:\n    family: laminar_newtonian\n    fluid: {rho: 1000, mu: 1e-3}\n"
        "    U: 5E-3\n    solvers: [openfoam]\n")
    rc, out = snakemake(tmp_path, "custom", "--configfile", "mine.yaml", "--config", "preset=smoke")
    assert rc == 0, out
    assert "results/runs/smoke/openfoam/my_case/L0/result.nc" in out
    assert not (tmp_path / "results").exists()


def test_snakemake_unknown_preset_and_missing_configfile(tmp_path):
    rc, out = snakemake(tmp_path, "fig06", "--config", "preset=huge")
    assert rc != 0 and "config: field 'preset' = 'huge' is out of range: must be one of" in out
    rc, out = snakemake(tmp_path, "custom", "--configfile", "no_such.yaml")
    assert rc != 0 and "no_such.yaml" in out
    assert not (tmp_path / "results").exists()


def test_snakemake_refuses_unwritable_results(tmp_path):
    (tmp_path / "results").write_text("a file where the results folder belongs\n")
    rc, out = snakemake(tmp_path, "fig06", "--config", "preset=smoke")
    assert rc != 0 and "results/ is not writable: results exists and is not a directory" in out
    assert (tmp_path / "results").is_file()
