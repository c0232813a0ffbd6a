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
    settings["budget_s"] += 1
    assert stale_reason(changed, attrs).startswith("changed settings.budget_s: ")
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
