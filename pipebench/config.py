"""Case matrix and presets: loading, schema validation with readable messages, ladders."""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import math
import os
import re
import tempfile
from pathlib import Path

import yaml
from jsonschema import Draft202012Validator

from .physics import PIPE_DIAMETER, developed_flow

ROOT = Path(__file__).resolve().parent.parent
CONFIG_PATH = ROOT / "workflows" / "config" / "config.yaml"
SCHEMA_PATH = ROOT / "workflows" / "schema" / "config.schema.yaml"

LAMINAR_FAMILIES = ("laminar_newtonian", "laminar_power_law", "laminar_bingham", "laminar_hb")
FIGURE_FAMILIES = {
    "fig06": "laminar_newtonian", "fig07": "laminar_power_law", "fig08": "laminar_bingham",
    "fig09": "laminar_hb", "fig10": "turbulent_newtonian", "fig11": "particle_laden_laminar",
    "fig12": "particle_laden_turbulent", "fig13": "particle_laden_turbulent",
}


class ConfigError(ValueError):
    """A configuration value outside its allowed range; the message names case, field, value."""


def load_yaml(path):
    with open(path) as fh:
        return yaml.safe_load(fh) or {}


@functools.cache
def _builtin_config():
    return load_yaml(CONFIG_PATH)


def builtin_config():
    """A fresh copy of the built-in matrix: callers change it."""
    return copy.deepcopy(_builtin_config())


@functools.cache
def load_schema():
    """The schema, read once per process; nothing may change it."""
    return load_yaml(SCHEMA_PATH)


def merge(base, extra):
    """Deep merge of extra into a copy of base, the way Snakemake merges --configfile files."""
    out = copy.deepcopy(base)
    for key, value in extra.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


_RANGE_WORDS = {
    "exclusiveMinimum": "> {}", "minimum": ">= {}", "exclusiveMaximum": "< {}",
    "maximum": "<= {}", "pattern": "matching {}", "enum": "one of {}", "const": "exactly {}",
    "type": "of type {}", "minItems": "at least {} items", "maxLength": "at most {} characters",
}


def _where(path):
    if len(path) >= 2 and path[0] == "cases":
        return f"case '{path[1]}'", ".".join(map(str, path[2:])) or "(entry)"
    return "config", ".".join(map(str, path)) or "(entry)"


def _forbidden_keys(schema, instance):
    """The keys of instance that a `not: {required | anyOf: [required]}` rule forbids."""
    rules = schema.get("anyOf", [schema])
    return sorted(k for rule in rules for k in rule.get("required", []) if k in instance)


def _describe(error):
    """One line per schema violation: case, field, value and what is allowed."""
    where, field = _where(list(error.absolute_path))
    if "propertyNames" in error.schema_path:
        rule = (f"match {error.validator_value}" if error.validator == "pattern"
                else "be " + _RANGE_WORDS.get(error.validator, "{}").format(error.validator_value))
        under = f" (under '{field}')" if len(error.absolute_path) > 1 else ""
        return f"{where}: name {error.instance!r} is not allowed: names must {rule}{under}"
    if error.validator == "type" and isinstance(error.instance, str) and \
            error.validator_value in ("number", "integer"):
        return (f"{where}: field '{field}' = {error.instance!r} is not a number: must be of type "
                f"{error.validator_value}; write it as a plain number, e.g. 1.0e-3 or 0.001")
    if error.validator in _RANGE_WORDS:
        allowed = _RANGE_WORDS[error.validator].format(error.validator_value)
        return f"{where}: field '{field}' = {error.instance!r} is out of range: must be {allowed}"
    if error.validator == "not":
        keys = _forbidden_keys(error.validator_value, error.instance)
        return f"{where}: field '{field}' has keys its family does not allow: {keys}"
    return f"{where}: field '{field}': {error.message}"


def _leaf_errors(error):
    """jsonschema nests if/then and allOf failures; report the innermost cause."""
    if error.context:
        for sub in error.context:
            yield from _leaf_errors(sub)
    else:
        yield error


def schema_errors(config):
    validator = Draft202012Validator(load_schema())
    messages = []
    for error in validator.iter_errors(config):
        messages.extend(_describe(leaf) for leaf in _leaf_errors(error))
    return sorted(set(messages))


# YAML 1.2 core-schema numbers; YAML 1.1 (PyYAML, Snakemake) reads `1e-3` and `5E+2` as strings.
_YAML12_NUMBER = re.compile(r"^[-+]?(\.[0-9]+|[0-9]+(\.[0-9]*)?)([eE][-+]?[0-9]+)?$")


def _resolve(schema, root):
    while "$ref" in schema:
        schema = root["$defs"][schema["$ref"].rsplit("/", 1)[-1]]
    return schema


def _coerced(value, schema, root):
    """value read as the schema's number type if it is YAML 1.2 number text, else value walked."""
    schema = _resolve(schema, root)
    kind = schema.get("type")
    if isinstance(value, str) and kind in ("number", "integer") and _YAML12_NUMBER.match(value.strip()):
        number = float(value)
        if kind == "number":
            return number
        return int(number) if number.is_integer() else value
    coerce_numbers(value, schema, root)
    return value


def coerce_numbers(config, schema=None, root=None):
    """Read numbers written as YAML 1.2 text (`1e-3`) as the numbers they mean, in place, wherever
    the schema asks for a number or an integer; other strings are left for the schema to refuse."""
    root = root or load_schema()
    schema = _resolve(schema if schema is not None else root, root)
    if isinstance(config, dict):
        props, extra = schema.get("properties", {}), schema.get("additionalProperties")
        for key, value in config.items():
            sub = props.get(key, extra if isinstance(extra, dict) else None)
            if sub is not None:
                config[key] = _coerced(value, sub, root)
    elif isinstance(config, list) and isinstance(schema.get("items"), dict):
        config[:] = [_coerced(value, schema["items"], root) for value in config]
    return config

def nonfinite_errors(value, path=()):
    """NaN passes every JSON-schema bound (each comparison with it is false): refuse it here."""
    if isinstance(value, dict):
        return [m for k, v in value.items() for m in nonfinite_errors(v, path + (k,))]
    if isinstance(value, list):
        return [m for i, v in enumerate(value) for m in nonfinite_errors(v, path + (i,))]
    if isinstance(value, float) and not math.isfinite(value):
        where, field = _where(path)
        return [f"{where}: field '{field}' = {value!r} is out of range: must be a finite number"]
    return []


# Reynolds-number ranges of the families (SPEC section 2): laminar up to the onset of transition,
# turbulent from where the Colebrook reference and the RAS models hold.
LAMINAR_RE_MAX = 2100
TURBULENT_RE_MIN = 4000
# Largest plug radius r_p/R: beyond it the sheared layer is thinner than R/10, below what the
# coarsest ladder levels and the outer sections resolve.
PLUG_RADIUS_MAX = 0.9
# Densest packing the YADE radius growth is asked for (the dem packings' bound in the schema).
PACKING_C_S_MAX = 0.55
# Largest particle: a quarter of the diameter, so a cross-section holds more than a few.
PARTICLE_D_MAX = PIPE_DIAMETER / 4


def case_physics_errors(name, case):
    """A case whose numbers contradict its family: laminar at turbulent Re or the reverse, a
    plug filling the pipe, particles too big for the pipe or too dense to pack."""
    where, family = f"case '{name}'", case["family"]
    _, tau_w, reynolds = developed_flow(case)
    re_, messages = reynolds["Re"], []
    if family in LAMINAR_FAMILIES + ("particle_laden_laminar",) and re_.value > LAMINAR_RE_MAX:
        messages.append(f"{where}: Re = {re_.value:.4g} ({re_.definition}) is out of range for "
                        f"family '{family}': must be <= {LAMINAR_RE_MAX} (laminar); lower 'U' or "
                        f"raise the viscosity, or use a turbulent family")
    if family in ("turbulent_newtonian", "particle_laden_turbulent") and re_.value < TURBULENT_RE_MIN:
        messages.append(f"{where}: Re = {re_.value:.4g} ({re_.definition}) is out of range for "
                        f"family '{family}': must be >= {TURBULENT_RE_MIN} (fully turbulent); "
                        f"raise 'U' or use a laminar family")
    tau_y = case["fluid"].get("tau_y", 0.0)
    if tau_y and tau_y / tau_w >= PLUG_RADIUS_MAX:
        messages.append(f"{where}: plug radius r_p/R = tau_y/tau_w = {tau_y / tau_w:.6g} is out of "
                        f"range: must be < {PLUG_RADIUS_MAX} (fields 'fluid.tau_y', 'U': lower "
                        f"tau_y or raise U)")
    particles = case.get("particles")
    if particles and particles["d_p"] > PARTICLE_D_MAX:
        messages.append(f"{where}: field 'particles.d_p' = {particles['d_p']!r} is out of range: "
                        f"must be <= {PARTICLE_D_MAX:g} (D/4, pipe diameter D = {PIPE_DIAMETER} m)")
    if particles and "cfd_dem" in case["solvers"] and particles["C_s"] > PACKING_C_S_MAX:
        messages.append(f"{where}: field 'particles.C_s' = {particles['C_s']!r} is out of range for "
                        f"solver 'cfd_dem': must be <= {PACKING_C_S_MAX} (densest YADE packing)")
    return messages


def scheme_errors(field, solver, settings):
    """A regime's further `schemes`: only for solvers that offer them, none repeating the
    regime's own scheme, none choosing another scheme or more schemes inside it."""
    schemes = settings.get("schemes", {})
    if not schemes:
        return []
    if solver not in VARIANT_SOLVERS:
        return [f"config: field '{field}.schemes' is not allowed for solver '{solver}': only "
                f"{list(VARIANT_SOLVERS)} run further schemes (sph_dem couples the paper's WCSPH)"]
    messages = []
    own = scheme_of(settings, solver)
    for name, extra in schemes.items():
        if name == own:
            messages.append(f"config: field '{field}.schemes.{name}' repeats the regime's own "
                            f"scheme '{own}': must be another scheme than field '{field}.scheme'")
        for key in sorted({"scheme", "schemes"} & set(extra)):
            messages.append(f"config: field '{field}.schemes.{name}.{key}' is not allowed: the "
                            f"name '{name}' is the scheme these settings run")
    return messages


def semantic_errors(config):
    """Checks a schema cannot express: names that must exist, files that must be there, ladders
    that must grow, solvers that must have settings for the case's regime, case physics."""
    messages = []
    cases = config.get("cases", {})
    for name in config.get("smoke_cases", []):
        if name not in cases:
            messages.append(f"config: smoke_cases names '{name}', which is not a case")
    for name, path in config.get("pept", {}).items():
        if name not in cases:
            messages.append(f"config: pept names '{name}', which is not a case")
        elif not Path(path).is_file():
            messages.append(f"config: field 'pept.{name}' = {path!r}: file not found "
                            f"(relative to {os.getcwd()})")
    preset = config.get("preset", "default")
    if preset not in config.get("presets", {}):
        messages.append(f"config: preset '{config.get('preset')}' is not defined under presets")
        return messages
    for pname, solvers in config["presets"].items():
        for solver, regimes in solvers.items():
            for regime, settings in regimes.items():
                field = f"presets.{pname}.{solver}.{regime}"
                messages.extend(scheme_errors(field, solver, settings))
                for where, block in [(field, settings)] + [
                        (f"{field}.schemes.{name}", extra)
                        for name, extra in settings.get("schemes", {}).items()]:
                    ladder = block.get("ladder", [])
                    if any(b <= a for a, b in zip(ladder, ladder[1:])):
                        messages.append(f"config: field '{where}.ladder' = {ladder} is out of "
                                        f"range: must increase from L0 (coarsest)")
    configured = {s for solvers in config["presets"].values() for s in solvers}
    for name, case in cases.items():
        regime = regime_of(case["family"])
        offered = sorted(s for s, r in config["presets"][preset].items() if regime in r)
        for solver in case["solvers"]:
            # a solver no preset configures is pending: it shows as a not_available row
            if solver in configured and solver not in offered:
                messages.append(f"case '{name}': field 'solvers' lists '{solver}', which has no "
                                f"{regime} settings in preset '{preset}': must be one of {offered}")
        messages.extend(case_physics_errors(name, case))
    return messages


# Stability map (SPEC section 6): what each point parameter sets, and the solvers it applies to
# (None: any solver that runs the base case). Settings go over the regime settings, the rest
# into a copy of the base case.
STABILITY_SETTINGS = {"dt_factor": ("dt_factor", ("sph", "cfd_dem", "sph_dem")),
                      "hbp_m": ("papanastasiou_m", ("sph",)),
                      "E": ("contact_E", ("cfd_dem",)), "e": ("contact_e", ("cfd_dem",))}
STABILITY_CASE_FIELDS = {"tau_y": ("fluid", "tau_y"), "n": ("fluid", "n"), "K": ("fluid", "K"),
                         "C_s": ("particles", "C_s")}


def stability_points(config, preset=None):
    """{point name: point} of the preset's stability block (none when it has no block)."""
    block = config.get("stability", {}).get(preset or config.get("preset", "default"), {})
    return block.get("points", {})


def stability_case(config, point):
    """The base case with the point's parameter set (a copy), run by the point's solver only."""
    case = copy.deepcopy(config["cases"][point["case"]])
    name, value = point["parameter"], point["value"]
    case["solvers"] = [point["solver"]]
    case.pop("figure", None)
    case.pop("openfoam_ranks", None)  # stability points run serial
    if name in STABILITY_CASE_FIELDS:
        group, key = STABILITY_CASE_FIELDS[name]
        case.setdefault(group, {})[key] = value
    elif name == "U":
        case["U"] = value
    elif name == "Re":  # Newtonian: U = Re mu / (rho D)
        case["U"] = value * case["fluid"]["mu"] / (case["fluid"]["rho"] * PIPE_DIAMETER)
    elif name == "density_ratio":
        case["particles"]["rho_s"] = value * case["fluid"]["rho"]
    return case


def stability_config(config, name, preset=None):
    """(config, solver, case name, level) that run_case runs for stability point `name`: the
    point's case under the point's name, and the preset's regime settings for its solver with
    the block's and the point's settings laid over them."""
    preset = preset or config.get("preset", "default")
    point = stability_points(config, preset)[name]
    solver, case = point["solver"], stability_case(config, point)
    regime = regime_of(case["family"])
    # a point runs its solver's own scheme; its settings may set another (`scheme`)
    settings = {k: v for k, v in config["presets"][preset].get(solver, {}).get(regime, {}).items()
                if k != "schemes"}
    settings.update(config["stability"][preset].get("settings", {}).get(solver, {}))
    settings.update(point.get("settings", {}))
    settings.pop("ranks", None)  # stability points run serial (their rule books one core)
    settings.pop("threads", None)
    if point["parameter"] in STABILITY_SETTINGS:
        settings[STABILITY_SETTINGS[point["parameter"]][0]] = point["value"]
    out = dict(config, preset=preset, cases={name: case})
    out["presets"] = dict(config["presets"], **{preset: dict(
        config["presets"][preset], **{solver: {regime: settings}})})
    return out, solver, name, point.get("level", "L0")


def stability_errors(config):
    """Points whose base case, solver, parameter or level do not fit, and derived cases that
    break the case rules (schema and physics), each named with its preset and point."""
    messages = []
    for preset, block in config.get("stability", {}).items():
        for solver, settings in block.get("settings", {}).items():
            if "schemes" in settings:
                messages.append(f"config: field 'stability.{preset}.settings.{solver}.schemes' is "
                                f"not allowed: a stability point runs one scheme (set `scheme`)")
        for name, point in block["points"].items():
            where = f"stability point '{name}' (preset {preset})"
            if "schemes" in point.get("settings", {}):
                messages.append(f"{where}: field 'settings.schemes' is not allowed: a stability "
                                f"point runs one scheme (set `scheme`)")
                continue
            base, solver, param = point["case"], point["solver"], point["parameter"]
            if preset not in config["presets"]:
                messages.append(f"{where}: preset '{preset}' is not defined under presets")
                continue
            if base not in config["cases"]:
                messages.append(f"{where}: field 'case' names '{base}', which is not a case")
                continue
            fluid, family = config["cases"][base]["fluid"], config["cases"][base]["family"]
            applies = STABILITY_SETTINGS.get(param, (None, None))[1]
            if applies and solver not in applies:
                messages.append(f"{where}: parameter '{param}' does not apply to solver "
                                f"'{solver}': must be one of {list(applies)}")
                continue
            if param == "Re" and "mu" not in fluid:
                messages.append(f"{where}: parameter 'Re' needs a Newtonian base case "
                                f"(fluid.mu); case '{base}' is {family}")
                continue
            if param in ("C_s", "density_ratio") and "particles" not in config["cases"][base]:
                messages.append(f"{where}: parameter '{param}' needs a particle-laden base "
                                f"case; case '{base}' is {family}")
                continue
            regime = regime_of(family)
            offered = sorted(s for s, r in config["presets"][preset].items() if regime in r)
            if solver not in offered:
                messages.append(f"{where}: field 'solver' = '{solver}' has no {regime} settings "
                                f"in preset '{preset}': must be one of {offered}")
                continue
            cfg, _, case_name, level = stability_config(config, name, preset)
            ladder = cfg["presets"][preset][solver][regime]["ladder"]
            if level_index(level) >= len(ladder):
                messages.append(f"{where}: field 'level' = '{level}' is beyond the ladder {ladder}")
            case = cfg["cases"][case_name]
            found = schema_errors({"presets": {}, "cases": {case_name: case}})
            found = found or case_physics_errors(case_name, case)
            prefix = f"case '{case_name}'"
            messages.extend(m.replace(prefix, f"{where}, case '{base}' with {param} = {point['value']!r}", 1)
                            for m in found)
    return messages


def validate_config(config):
    """Raise ConfigError listing every violation; fill schema defaults in place. Numbers written
    as YAML 1.2 text are converted first, in place (Snakemake's config is this dict)."""
    coerce_numbers(config)
    messages = (nonfinite_errors(config) or schema_errors(config)
                or semantic_errors(config) + stability_errors(config))
    if messages:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(messages))
    config.setdefault("preset", "default")
    return config


def results_dir_errors(results="results"):
    """results/ (or the folder it will be made in) must take a new file: tried with a temporary
    file that is removed again, since permission bits do not bind root."""
    results = Path(results)
    if results.exists() and not results.is_dir():
        return [f"{results}/ is not writable: {results} exists and is not a directory"]
    target = results if results.exists() else results.resolve().parent
    try:
        with tempfile.TemporaryFile(dir=target):
            pass
    except OSError as err:
        return [f"{results}/ is not writable: {err.strerror} ({target})"]
    return []


def regime_of(family):
    if family in LAMINAR_FAMILIES:
        return "laminar"
    return "turbulent" if family == "turbulent_newtonian" else "particle_laden"


# A run key names what one run's path and job stand for: the solver with its regime's own
# `scheme` ("sph"), or the solver with one of the regime's further `schemes` ("sph@paper").
VARIANT_SEP = "@"
# solvers whose regime settings choose an SPH scheme, and the scheme they run without one
SCHEME_SOLVERS = {"sph": "paper", "sph_dem": "paper"}
# solvers that may run further schemes beside their regime's (sph_dem couples the paper's only)
VARIANT_SOLVERS = ("sph",)


def split_run_key(key):
    """(solver, extra scheme or None) of a run key: 'sph' -> ('sph', None), 'sph@paper' ->
    ('sph', 'paper')."""
    solver, sep, scheme = key.partition(VARIANT_SEP)
    return solver, (scheme if sep else None)


def run_key(solver, scheme=None):
    return f"{solver}{VARIANT_SEP}{scheme}" if scheme else solver


def raw_regime_settings(config, solver, family):
    """The preset block of a solver (not a run key) as written, `schemes` included, or None."""
    preset = config["presets"][config.get("preset", "default")]
    return preset.get(solver, {}).get(regime_of(family))


def regime_settings(config, key, family):
    """The settings (ladder, budget, ...) one run key runs with under the preset, or None if
    absent: a solver's regime block without its `schemes`; for 'solver@scheme' that block with
    the scheme's own settings laid over it and `scheme` set. `schemes` is never part of a run's
    settings, so adding a scheme leaves the regime's own runs current."""
    solver, extra = split_run_key(key)
    base = raw_regime_settings(config, solver, family)
    if base is None:
        return None
    settings = {k: v for k, v in base.items() if k != "schemes"}
    if extra is None:
        return settings
    if extra not in base.get("schemes", {}):
        return None
    return dict(settings, **base["schemes"][extra], scheme=extra)


def run_keys(config, solver, family):
    """The run keys of a solver for a family under the preset: the solver itself, then one per
    further scheme of its regime ([] when the preset has no settings for it)."""
    base = raw_regime_settings(config, solver, family)
    if base is None:
        return []
    return [solver] + [run_key(solver, s) for s in base.get("schemes", {})]


def scheme_of(settings, solver):
    """The SPH scheme a run of solver with these settings uses ('' for solvers without one)."""
    return settings.get("scheme", SCHEME_SOLVERS[solver]) if solver in SCHEME_SOLVERS else ""


def levels(config, key, family):
    """Ladder level names L0 (coarsest) ... for this run key and family under the preset."""
    settings = regime_settings(config, key, family)
    return [f"L{i}" for i in range(len(settings["ladder"]))] if settings else []


def level_index(level):
    if not (level.startswith("L") and level[1:].isdigit()):
        raise ConfigError(f"level {level!r} is not allowed: levels are named L0, L1, ...")
    return int(level[1:])


def custom_case_names(config):
    """Cases that came from --configfile files: new names, or built-in names redefined."""
    builtin = _builtin_config()["cases"]  # read only: no copy per call
    return sorted(n for n, c in config["cases"].items() if builtin.get(n) != c)


def config_settings(*parts):
    """The config pieces that define a run as canonical JSON: what config_hash hashes, stored in
    every result so that a changed field can be named later (pipebench.provenance)."""
    return json.dumps(parts, sort_keys=True, default=str)


def config_hash(*parts):
    """Stable short hash of the config pieces that define a run."""
    return hashlib.sha256(config_settings(*parts).encode()).hexdigest()[:16]
