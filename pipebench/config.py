"""Case matrix and presets: loading, schema validation with readable messages, ladders."""

from __future__ import annotations

import copy
import hashlib
import json
from pathlib import Path

import yaml
from jsonschema import Draft202012Validator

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


def builtin_config():
    return load_yaml(CONFIG_PATH)


def load_schema():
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
    "type": "of type {}", "minItems": "at least {} items",
}


def _describe(error):
    """One line per schema violation: case, field, value and what is allowed."""
    path = [str(p) for p in error.absolute_path]
    where = "config"
    if len(path) >= 2 and path[0] == "cases":
        where, path = f"case '{path[1]}'", path[2:]
    field = ".".join(path) or "(entry)"
    if "propertyNames" in error.schema_path:
        return f"{where}: name {error.instance!r} is not allowed: names must match {error.validator_value}"
    if error.validator in _RANGE_WORDS:
        allowed = _RANGE_WORDS[error.validator].format(error.validator_value)
        return f"{where}: field '{field}' = {error.instance!r} is out of range: must be {allowed}"
    if error.validator == "not":
        return f"{where}: field '{field}' has keys its family does not allow ({error.instance})"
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


def semantic_errors(config):
    """Checks a schema cannot express: smoke cases exist, the chosen preset is defined."""
    messages = []
    cases = config.get("cases", {})
    for name in config.get("smoke_cases", []):
        if name not in cases:
            messages.append(f"config: smoke_cases names '{name}', which is not a case")
    for name in config.get("pept", {}):
        if name not in cases:
            messages.append(f"config: pept names '{name}', which is not a case")
    if config.get("preset", "default") not in config.get("presets", {}):
        messages.append(f"config: preset '{config.get('preset')}' is not defined under presets")
    return messages


def validate_config(config):
    """Raise ConfigError listing every violation; fill schema defaults in place."""
    messages = schema_errors(config) or semantic_errors(config)
    if messages:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(messages))
    config.setdefault("preset", "default")
    return config


def regime_of(family):
    if family in LAMINAR_FAMILIES:
        return "laminar"
    return "turbulent" if family == "turbulent_newtonian" else "particle_laden"


def regime_settings(config, solver, family):
    """The preset block (ladder, budget, ...) for a solver and family, or None if absent."""
    preset = config["presets"][config.get("preset", "default")]
    return preset.get(solver, {}).get(regime_of(family))


def levels(config, solver, family):
    """Ladder level names L0 (coarsest) ... for this solver and family under the preset."""
    settings = regime_settings(config, solver, family)
    return [f"L{i}" for i in range(len(settings["ladder"]))] if settings else []


def level_index(level):
    if not (level.startswith("L") and level[1:].isdigit()):
        raise ConfigError(f"level {level!r} is not allowed: levels are named L0, L1, ...")
    return int(level[1:])


def custom_case_names(config):
    """Cases that came from --configfile files: new names, or built-in names redefined."""
    builtin = builtin_config()["cases"]
    return sorted(n for n, c in config["cases"].items() if builtin.get(n) != c)


def config_settings(*parts):
    """The config pieces that define a run as canonical JSON: what config_hash hashes, stored in
    every result so that a changed field can be named later (pipebench.provenance)."""
    return json.dumps(parts, sort_keys=True, default=str)


def config_hash(*parts):
    """Stable short hash of the config pieces that define a run."""
    return hashlib.sha256(config_settings(*parts).encode()).hexdigest()[:16]
