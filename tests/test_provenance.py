"""Stale results: a result made with other settings than today's config names the field."""

import copy

from analysis.summary import result_row
from pipebench.provenance import stale_reason
from pipebench.result import base_attrs, make_result, write_atomic
from pipebench.scene import build_scene


def test_result_of_todays_config_is_current_and_a_changed_U_is_named(config, tmp_path):
    ds = make_result(base_attrs(build_scene(config, "newt_re20", "openfoam", "L0")))
    assert stale_reason(config, ds.attrs) == ""
    path = tmp_path / "result.nc"
    write_atomic(ds, path)
    changed = copy.deepcopy(config)
    changed["cases"]["newt_re20"]["U"] *= 2
    row, _ = result_row("fig06", changed, path)
    U = config["cases"]["newt_re20"]["U"]
    assert row["stale"] == f"changed case.U: {U} -> {2 * U}"
    assert result_row("fig06", config, path)[0]["stale"] == ""


def test_changed_preset_setting_removed_case_and_old_result(config):
    attrs = base_attrs(build_scene(config, "newt_re20", "openfoam", "L1"))
    changed = copy.deepcopy(config)
    settings = changed["presets"][changed["preset"]]["openfoam"]["laminar"]
    settings["max_iterations"] += 1
    assert stale_reason(changed, attrs).startswith("changed settings.max_iterations: ")
    settings["ladder"] = settings["ladder"][:1]
    assert "beyond the ladder" in stale_reason(changed, attrs)
    del changed["cases"]["newt_re20"]
    assert stale_reason(changed, attrs) == "case 'newt_re20' is no longer in the config"
    old = dict(attrs, config_hash="0123456789abcdef", config_settings="")
    assert "predates stored settings" in stale_reason(config, old)


def test_an_sph_result_from_before_a_method_change_names_it_and_other_solvers_keep_their_hash():
    """SPH hashes its adapter's method choices (pipebench.scene.METHOD) with the config: a result
    written before the flux became the area mean is stale by that name. OpenFOAM has no entry,
    so its hash is the three-part one the archive was written with."""
    import json

    from pipebench.campaign import workflow_config
    from pipebench.config import config_hash

    config = workflow_config("default")
    sph = build_scene(config, "newt_re20", "sph", "L0")
    parts = json.loads(sph.config_settings)
    assert parts[3] == {"flux": "area_mean"}
    old = dict(base_attrs(sph), config_settings=json.dumps(parts[:3]), config_hash=config_hash(*parts[:3]))
    assert stale_reason(config, old) == "changed method.flux: (absent) -> area_mean"
    foam = build_scene(config, "bingham_ty3", "openfoam", "L0")
    assert len(json.loads(foam.config_settings)) == 3
    assert foam.config_hash == "0afb5dfcc4615c51"  # campaign/default/openfoam/bingham_ty3/L0


def test_budget_ranks_and_a_longer_ladder_leave_a_result_current_but_a_raised_budget_reruns_a_cut_run(config):
    """RUN_ONLY settings do not change what a run computes: an ok result stays current under a
    new budget, a longer ladder or other ranks; a result its budget cut short (over_budget by the
    wall budget) is stale once the budget is raised, not when it is lowered, and not one that a
    step cap ended. The ladder's coarsest level counts (OpenFOAM grades its wall cell from it)."""
    from pipebench.scene import RUN_ONLY, answer_settings

    attrs = dict(base_attrs(build_scene(config, "newt_re20", "sph", "L1")), status="ok", reason="")
    changed = copy.deepcopy(config)
    settings = changed["presets"][changed["preset"]]["sph"]["laminar"]
    budget = settings["budget_s"]
    settings["budget_s"] = 2 * budget
    settings["ladder"] = settings["ladder"] + [2 * settings["ladder"][-1]]
    settings["ranks"] = 2
    assert build_scene(changed, "newt_re20", "sph", "L1").config_hash != attrs["config_hash"]
    assert stale_reason(changed, attrs) == ""
    over = dict(attrs, status="over_budget", reason="budget of 45 s ended before steady state")
    assert stale_reason(changed, over) == (
        f"changed settings.budget_s: {budget} -> {2 * budget} (the budget cut the run short)")
    assert stale_reason(changed, dict(over, status="timeout")).startswith("changed settings.budget_s")
    capped = dict(over, reason="max_steps 300 reached before steady state")
    assert stale_reason(changed, capped) == ""
    settings["budget_s"] = budget / 2
    assert stale_reason(changed, over) == ""
    # a run-only change beside one that counts names them all
    settings["coefh"] = 0.9
    reason = stale_reason(changed, attrs)
    assert "settings.coefh" in reason and "settings.budget_s" in reason
    # the workflow's params (its rerun trigger) leave the same keys out, and keep the coarsest level
    kept = answer_settings(settings)
    assert not set(kept) & set(RUN_ONLY) and "coefh" in kept and kept["ladder"] == settings["ladder"][:1]
    del settings["coefh"]
    settings["ladder"] = [settings["ladder"][0] + 1] + settings["ladder"][1:]
    assert "settings.ladder" in stale_reason(changed, attrs)


def test_a_cfd_dem_window_the_budget_shortened_is_stale_once_the_budget_is_raised(config):
    """CFD-DEM shortens its sampling window to fit the budget and still ends ok: such a result is
    budget-limited, one with its whole window is not."""
    from pipebench.provenance import budget_limited

    settings = {"window_s": 3.0}
    assert budget_limited({"status": "ok", "window_s_sampled": 2.42}, settings)
    assert not budget_limited({"status": "ok", "window_s_sampled": 3.0}, settings)
    assert not budget_limited({"status": "ok"}, {})
    assert budget_limited({"status": "over_budget", "reason": "budget_s (60 s) would not hold another chunk"}, settings)
    assert not budget_limited({"status": "over_budget", "reason": "no steady state after 20 chunks, max_chunks (20) reached"}, {})


def test_openfoam_ranks_make_nothing_stale(config):
    """openfoam_ranks (a case field) says how OpenFOAM runs, not what it computes."""
    attrs = dict(base_attrs(build_scene(config, "newt_re20", "openfoam", "L0")), status="ok")
    changed = copy.deepcopy(config)
    changed["cases"]["newt_re20"]["openfoam_ranks"] = 2
    assert build_scene(changed, "newt_re20", "openfoam", "L0").config_hash != attrs["config_hash"]
    assert stale_reason(changed, attrs) == ""
