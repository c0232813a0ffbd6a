"""Is a result still what today's config would run? Its config_hash against today's.

A result stores `config_hash` and `config_settings` (the JSON it hashes: case entry, preset
settings of its solver and regime, resolution, and for some solvers the adapter's method choices,
pipebench.scene.METHOD). `stale_reason` rebuilds today's scene for the result's case, run key
(solver, or solver@scheme) and level and names the fields that differ; an empty string means
current.
"""

from __future__ import annotations

import json

from .config import ConfigError, run_key, split_run_key
from .scene import build_scene

PARTS = ("case", "settings", "resolution", "method")  # the order of config_settings' list


def _flatten(value, prefix):
    if isinstance(value, dict):
        out = {}
        for key, sub in value.items():
            out.update(_flatten(sub, f"{prefix}.{key}"))
        return out
    return {prefix: value}


def changed_fields(old, new):
    """'field: old -> new' for every dotted field that differs between two config_settings lists."""
    before, after = ({k: v for part, x in zip(PARTS, s) for k, v in _flatten(x, part).items()}
                     for s in (old, new))
    return [f"{k}: {before.get(k, '(absent)')} -> {after.get(k, '(absent)')}"
            for k in sorted(set(before) | set(after)) if before.get(k) != after.get(k)]


def stale_reason(config, attrs):
    """'' when today's config gives the result's config_hash; else what changed, in words."""
    case, level = attrs.get("case", ""), attrs.get("level", "")
    # the solver attribute, and from the run key only whether the run was a further scheme
    # (results from before run keys ran their regime's own scheme)
    key = run_key(attrs.get("solver", ""), split_run_key(attrs.get("run_key", ""))[1])
    if case not in config["cases"]:
        return f"case {case!r} is no longer in the config"
    try:
        scene = build_scene(config, case, key, level)
    except (KeyError, ConfigError) as exc:
        return f"no longer in the preset: {exc}"
    if scene.config_hash == attrs.get("config_hash"):
        return ""
    stored = attrs.get("config_settings", "")
    if not stored:
        return (f"config_hash {attrs.get('config_hash')!r} is not today's {scene.config_hash!r} "
                "(the result predates stored settings)")
    changed = changed_fields(json.loads(stored), json.loads(scene.config_settings))
    return "changed " + "; ".join(changed or ["settings (same fields, other encoding)"])
