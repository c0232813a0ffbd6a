"""Is a result still what today's config would run? Its config_hash against today's.

A result stores `config_hash` and `config_settings` (the JSON it hashes: case entry, preset
settings of its solver and regime, resolution, and for some solvers the adapter's method choices,
pipebench.scene.METHOD). `stale_reason` rebuilds today's scene for the result's case, run key
(solver, or solver@scheme) and level and names the fields that differ; an empty string means
current. Settings that do not change the answer (pipebench.scene.RUN_ONLY: budget, ranks, the
ladder beyond its coarsest level, the case list) are not a difference, except a raised budget for
a run that its budget cut short.
"""

from __future__ import annotations

import json

from .config import ConfigError, run_key, split_run_key
from .scene import answer_parts, build_scene
from .status import LEGACY, OVER_BUDGET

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


def budget_limited(attrs, settings):
    """Whether the run's budget cut it short: over_budget by its wall budget (not by a step or
    chunk cap: the word budget in its reason), or CFD-DEM's sampling window shortened to fit it."""
    status = LEGACY.get(attrs.get("status", ""), attrs.get("status", ""))
    if status == OVER_BUDGET and "budget" in str(attrs.get("reason", "")):
        return True
    sampled, window = attrs.get("window_s_sampled"), settings.get("window_s")
    return sampled is not None and window is not None and float(sampled) < float(window) * (1 - 1e-9)


def _budget_raised(old, new, attrs):
    """['settings.budget_s: a -> b (...)'] when the budget cut the run short and today's is larger."""
    before, after = old[1].get("budget_s"), new[1].get("budget_s")
    if None not in (before, after) and after > before and budget_limited(attrs, old[1]):
        return [f"settings.budget_s: {before} -> {after} (the budget cut the run short)"]
    return []


def stale_reason(config, attrs):
    """'' when today's config gives the result's config_hash or differs from it only in settings
    that do not change the answer (pipebench.scene.answer_parts); else what changed, in words."""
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
    old, new = json.loads(stored), json.loads(scene.config_settings)
    if not changed_fields(answer_parts(old), answer_parts(new)):
        raised = _budget_raised(old, new, attrs)
        return "changed " + raised[0] if raised else ""
    return "changed " + "; ".join(changed_fields(old, new) or ["settings (same fields, other encoding)"])
