"""Normalized result: shape, attributes, atomic writes."""

import numpy as np
import pytest

from pipebench.result import base_attrs, make_result, read_result, write_atomic
from pipebench.scene import build_scene


def test_failed_result_has_full_shape_and_roundtrips(config, tmp_path):
    scene = build_scene(config, "hb_n08", "openfoam", "L0")
    attrs = base_attrs(scene)
    attrs["reason"] = "it broke"
    ds = make_result(attrs)
    path = tmp_path / "a" / "result.nc"
    write_atomic(ds, path)
    back = read_result(path)
    assert back.sizes["section"] == 40 and np.isnan(back["u_liquid"]).all()
    assert back["u_liquid"].attrs["units"] == "m/s"
    assert back.attrs["status"] == "failed" and back.attrs["reason"] == "it broke"
    assert back.attrs["Re_wall_definition"].startswith("rho U D")
    assert back["r_signed"].values[0] < 0 < back["r_signed"].values[-1]


@pytest.mark.parametrize("solver, case, ranks, threads", [
    ("openfoam", "newt_re100_ogrid", 2, 1), ("openfoam", "newt_re20", 1, 1), ("sph", "newt_re20", 3, 1),
    ("sph", "newt_re20", 2, 2), ("sph_dem", "cs10_cmc", 2, 1), ("cfd_dem", "cs10_cmc", 1, 1)])
def test_every_result_records_ranks_threads_and_cores(config, solver, case, ranks, threads):
    """cores = ranks x threads: OpenFOAM's ranks from the case field openfoam_ranks (the O-grid
    sets 2), the LAMMPS solvers' from the regime setting ranks, sph's threads from its regime
    setting threads (one thread per rank elsewhere)."""
    extra = {"threads": threads} if threads > 1 else {}
    cfg = dict(config, presets={"smoke": {k: {r: dict(v, ranks=ranks, **(extra if k == "sph" else {}))
                                              if k in ("sph", "sph_dem") else v
                                              for r, v in regimes.items()}
                                          for k, regimes in config["presets"]["smoke"].items()}})
    attrs = base_attrs(build_scene(cfg, case, solver, "L0"))
    assert (attrs["ranks"], attrs["threads"], attrs["cores"]) == (ranks, threads, ranks * threads)


def test_bad_status_and_missing_attrs_are_refused(config):
    attrs = base_attrs(build_scene(config, "newt_re20", "openfoam", "L0"))
    with pytest.raises(ValueError, match="status"):
        make_result(dict(attrs, status="fine"))
    del attrs["git_commit"]
    with pytest.raises(ValueError, match="git_commit"):
        make_result(attrs)


def test_failed_write_leaves_no_file(config, tmp_path):
    ds = make_result(base_attrs(build_scene(config, "newt_re20", "openfoam", "L0")))
    ds.attrs["bad"] = {"a": 1}  # netCDF cannot store a dict: the write fails midway
    with pytest.raises(Exception):
        write_atomic(ds, tmp_path / "result.nc")
    assert list(tmp_path.iterdir()) == []
