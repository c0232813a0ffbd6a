"""OpenFOAM on MPI ranks: PT-Scotch decomposition, mpirun, reconstruction; same answer as serial."""

import copy

import numpy as np
import pytest

from pipebench.config import ConfigError, validate_config
from pipebench.pipeline import run_case
from pipebench.result import read_result

pytestmark = pytest.mark.solver


def test_two_ranks_give_the_serial_answer(config, tmp_path):
    results = {}
    for ranks in (1, 2):
        cfg = copy.deepcopy(config)
        cfg["cases"]["newt_re100_ogrid"]["openfoam_ranks"] = ranks
        out = tmp_path / str(ranks) / "result.nc"
        run_case(cfg, "openfoam", "newt_re100_ogrid", "L0", out)
        results[ranks] = read_result(out)
        assert results[ranks].attrs["status"] == "ok", results[ranks].attrs["reason"]
        assert results[ranks].attrs["cores"] == ranks
    serial, parallel = results[1], results[2]
    log = (tmp_path / "2" / "log.simpleFoam").read_text()
    assert "nProcs : 2" in log and "-parallel" in log
    assert "Processor 1" in (tmp_path / "2" / "log.redistributePar").read_text()
    # SIMPLE stops at an extrapolated remaining change of 1e-5 U: the answers agree within it
    U = serial.attrs["U_target"]
    assert np.abs(parallel["u_liquid"].values - serial["u_liquid"].values).max() < 1e-5 * U
    assert parallel.attrs["pressure_gradient"] == pytest.approx(serial.attrs["pressure_gradient"], rel=1e-5)
    assert parallel.attrs["n_elements"] == serial.attrs["n_elements"]


def test_ranks_are_refused_for_particle_laden_cases(config):
    cfg = copy.deepcopy(config)
    cfg["cases"]["cs10_cmc"]["openfoam_ranks"] = 2  # DPMFoam runs stay serial
    with pytest.raises(ConfigError, match=r"cs10_cmc.: field .openfoam_ranks. = 2 is out of range: must be exactly 1"):
        validate_config(cfg)
    cfg = copy.deepcopy(config)
    cfg["cases"]["newt_re100"]["openfoam_ranks"] = 0
    with pytest.raises(ConfigError, match=r"openfoam_ranks' = 0 is out of range: must be >= 1"):
        validate_config(cfg)
