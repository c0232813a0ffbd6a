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


def test_budget_ranks_and_a_longer_ladder_leave_a_result_current_but_a_raised_budget_reruns_over_budget(config):
    """RUN_ONLY settings do not change what a run computes: an ok result stays current under a
    new budget, a longer ladder or other ranks; a result that ended over_budget is stale once
    its budget is raised (it could finish now), not when it is lowered."""
    from pipebench.scene import RUN_ONLY, answer_settings

    attrs = dict(base_attrs(build_scene(config, "newt_re20", "sph", "L1")), status="ok")
    changed = copy.deepcopy(config)
    settings = changed["presets"][changed["preset"]]["sph"]["laminar"]
    budget = settings["budget_s"]
    settings["budget_s"] = 2 * budget
    settings["ladder"] = settings["ladder"] + [2 * settings["ladder"][-1]]
    settings["ranks"] = 2
    assert build_scene(changed, "newt_re20", "sph", "L1").config_hash != attrs["config_hash"]
    assert stale_reason(changed, attrs) == ""
    over = dict(attrs, status="over_budget")
    assert stale_reason(changed, over) == (
        f"changed settings.budget_s: {budget} -> {2 * budget} (the run ended over_budget)")
    settings["budget_s"] = budget / 2
    assert stale_reason(changed, over) == ""
    # a run-only change beside one that counts names them all
    settings["coefh"] = 0.9
    reason = stale_reason(changed, attrs)
    assert "settings.coefh" in reason and "settings.budget_s" in reason
    # the workflow's params (its rerun trigger) leave the same keys out
    assert not set(answer_settings(settings)) & set(RUN_ONLY) and "coefh" in answer_settings(settings)
