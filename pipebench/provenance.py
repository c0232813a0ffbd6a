"""Is a result still what today's config would run? Its config_hash against today's.

A result stores `config_hash` and `config_settings` (the JSON it hashes: case entry, preset
settings of its solver and regime, resolution, and for some solvers the adapter's method choices,
pipebench.scene.METHOD). `stale_reason` rebuilds today's scene for the result's case, run key
(solver, or solver@scheme) and level and names the fields that differ; an empty string means
current. Settings that do not change the answer (pipebench.scene.RUN_ONLY: budget, ranks, ladder,
a scheme's case list) are not a difference, except a raised budget for a run that ended
over_budget.
"""

from __future__ import annotations

import json

from .config import ConfigError, run_key, split_run_key
from .scene import RUN_ONLY, build_scene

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


def _run_only(field):
    return field.split(":", 1)[0].removeprefix("settings.") in RUN_ONLY


def _budget_raised(old, new, attrs):
    """'settings.budget_s: a -> b (...)' when an over_budget result's budget is below today's."""
    before, after = (json.loads(s)[1].get("budget_s") for s in (old, new))
    if attrs.get("status") == "over_budget" and None not in (before, after) and after > before:
        return [f"settings.budget_s: {before} -> {after} (the run ended over_budget)"]
    return []


def stale_reason(config, attrs):
    """'' when today's config gives the result's config_hash or differs from it only in settings
    that do not change the answer (pipebench.scene.RUN_ONLY); else what changed, in words."""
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
    if changed and all(_run_only(f) for f in changed):
        changed = _budget_raised(stored, scene.config_settings, attrs)
        return "changed " + changed[0] if changed else ""
    return "changed " + "; ".join(changed or ["settings (same fields, other encoding)"])
