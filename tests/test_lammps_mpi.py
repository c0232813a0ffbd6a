"""LAMMPS SPH on MPI ranks inside the workflow: regime setting `ranks`, the venv's MPICH mpiexec.

Tiny size (D/dp 8, a 4 dp section, 208 fluid particles, 200 steps): the runs stop at
`max_steps`, so that serial and 2-rank runs take the same steps in the same chunks whatever
the machine's load (the chunks are a tenth of a window here, far below what 5 s of wall time
holds), which makes them comparable to round-off rather than to a sampling error.
"""

import copy
import json
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

from pipebench.pipeline import run_case
from pipebench.result import read_result
from pipebench.runner import run_logged
from pipebench.scene import build_scene
from solver_adapters.lammps import render
from solver_adapters.lammps.drive import FIRST_CHUNK
from solver_adapters.lammps.run import driver_command

pytestmark = [pytest.mark.solver, pytest.mark.lammps]

TINY = {"ladder": [8], "max_steps": 200, "budget_s": 300}


def tiny_config(config, ranks, threads=1):
    cfg = copy.deepcopy(config)
    cfg["presets"]["smoke"]["sph"]["laminar"].update(TINY, ranks=ranks, **({"threads": threads} if threads > 1 else {}))
    return cfg


def monitored_steps(run_dir):
    rows = [json.loads(line) for line in (run_dir / "monitor.jsonl").read_text().splitlines()]
    return [r["step"] for r in rows if "window" not in r]


def test_two_ranks_give_the_serial_profile_to_round_off(config, tmp_path):
    """The binned profile of 2 ranks equals the serial one to round-off (1e-8 of its largest
    value; round-off is about 1e-16): both runs issue the same LAMMPS commands (same chunks, the
    controller fed the same gathered snapshots), so only the order of the force sums differs
    across the 1 x 1 x 2 split, which 200 steps do not amplify. A sampling error would be the
    bound for runs whose chunks follow the wall clock (longer, loaded runs). The same holds for
    1 rank x 2 OpenMP threads (regime setting threads), recorded as threads 2, cores 2."""
    results = {}
    for ranks, threads in ((1, 1), (2, 1), (1, 2)):
        out = tmp_path / f"{ranks}x{threads}" / "result.nc"
        run_case(tiny_config(config, ranks, threads), "sph", "newt_re20", "L0", out)
        results[ranks, threads] = ds = read_result(out)
        assert ds.attrs["reason"].startswith("max_steps 200 reached"), ds.attrs["reason"]
        assert ds.attrs["status"] == "over_budget" and ds.attrs["n_steps"] == 200
        assert (ds.attrs["ranks"], ds.attrs["threads"], ds.attrs["cores"]) == (ranks, threads, ranks * threads)
    assert "1 by 1 by 2 MPI processor grid" in (tmp_path / "2x1" / "log.lammps").read_text()
    assert "mpiexec -launcher fork -bind-to none -n 2" in (tmp_path / "2x1" / "log.driver").read_text()
    assert " threads 2" in (tmp_path / "1x2" / "log.lammps").read_text()
    serial = results[1, 1]["u_liquid"].values
    held = np.isfinite(serial)
    scale = np.abs(serial[held]).max()
    assert held.sum() >= 30 and scale > 0.5 * results[1, 1].attrs["U_target"]  # a flowing profile, not zeros
    for layout in ((2, 1), (1, 2)):
        # rank 0 alone writes the monitor: one record per chunk, the serial run's chunks
        assert monitored_steps(tmp_path / "{}x{}".format(*layout)) == monitored_steps(tmp_path / "1x1")
        parallel = results[layout]["u_liquid"].values
        assert np.array_equal(held, np.isfinite(parallel))
        diff = np.abs(serial[held] - parallel[held]).max()
        assert diff <= 1e-8 * scale, f"serial vs {layout} (ranks, threads) differ by {diff:.2e} (scale {scale:.2e})"


def test_two_rank_run_keeps_its_budget_and_records_its_last_window(config, tmp_path):
    """The driver's own budget stop on 2 ranks (the agreed clock): over_budget within a few
    seconds of a 6 s budget, the monitor written, the unfinished window's profile recorded."""
    cfg = tiny_config(config, 2)
    cfg["presets"]["smoke"]["sph"]["laminar"].update(budget_s=6, max_steps=10**6)
    out = tmp_path / "result.nc"
    run_case(cfg, "sph", "newt_re20", "L0", out)
    ds = read_result(out)
    assert ds.attrs["status"] == "over_budget", ds.attrs["reason"]
    assert ds.attrs["reason"].startswith("budget of 6 s ended"), ds.attrs["reason"]
    assert ds.attrs["wall_s"] < 6 + 10  # start-up and the samples' writing, not the 60 s kill
    assert ds.attrs["cores"] == 2 and ds.attrs["n_steps"] > 0
    assert monitored_steps(tmp_path)[-1] == ds.attrs["n_steps"]
    assert np.isfinite(ds["u_liquid"].values).sum() >= 30


def driver_processes(case_dir):
    """{pid: ppid} of the driver ranks of case_dir and of their parents (hydra's proxy)."""
    rows = subprocess.run(["ps", "-ww", "-eo", "pid=,ppid=,args="], capture_output=True, text=True).stdout
    ranks = {}
    for line in rows.splitlines():
        pid, ppid, args = line.split(None, 2)
        words = args.split()
        if words[0] == sys.executable and words[2:4] == ["solver_adapters.lammps.drive", str(case_dir)]:
            ranks[int(pid)] = int(ppid)
    return ranks


def alive(pid):
    return subprocess.run(["ps", "-p", str(pid)], capture_output=True).returncode == 0


def test_killed_mpiexec_leaves_no_rank(config, tmp_path):
    """The wrapper's kill at the budget (run_logged: SIGKILL to the launcher's process group)
    ends the 2 ranks too, although hydra starts its proxy and ranks in sessions of their own:
    ps finds the ranks and their proxy while the run lasts, and none of them 10 s after."""
    cfg = tiny_config(config, 2)
    # no step limit and a steady test it cannot pass: only the kill ends it, on any machine
    cfg["presets"]["smoke"]["sph"]["laminar"].update(ladder=[12], max_steps=10**9,
                                                      steady_tolerance=1e-9)
    scene = build_scene(cfg, "newt_re20", "sph", "L0")
    case_dir = (tmp_path / "case").resolve()
    render(scene, case_dir)
    argv, env = driver_command(case_dir, 600.0, ranks=2)  # the driver would run on for 10 minutes
    done = {}
    thread = threading.Thread(target=lambda: done.update(
        outcome=run_logged(argv, case_dir, case_dir / "log.driver", 6.0, env=env)))
    thread.start()
    seen = {}
    while thread.is_alive():
        seen.update(driver_processes(case_dir))
        time.sleep(0.2)
    thread.join()
    assert done["outcome"].timed_out
    assert len(seen) == 2, f"expected 2 ranks under mpiexec, ps saw {seen}"
    (proxy,) = set(seen.values())
    left = list(seen) + [proxy]
    deadline = time.monotonic() + 10.0
    while left and time.monotonic() < deadline:
        left = [pid for pid in left if alive(pid)]
        time.sleep(0.2)
    assert not left, f"processes left after the kill: {left}"


@pytest.mark.slow  # two YADE packings and coupled runs, about a minute; make test leaves it out
@pytest.mark.yade
def test_sph_dem_on_two_ranks_gives_the_serial_first_chunk(config, tmp_path):
    """SPH-DEM through the same driver: the smoke cs10_cmc case stopped after its first chunk
    (FIRST_CHUNK steps, the one chunk whose length never follows the clock) on 1 and 2 ranks
    gives the same liquid and sphere profiles, concentration and coupling checks to 1e-8 of
    their scale: the spheres' gathered fields and the coupling fix's global numbers are whole
    on every rank."""
    results = {}
    for ranks in (1, 2):
        cfg = copy.deepcopy(config)
        cfg["presets"]["smoke"]["sph_dem"]["particle_laden"].update(ranks=ranks, max_steps=FIRST_CHUNK, budget_s=300)
        out = tmp_path / str(ranks) / "result.nc"
        run_case(cfg, "sph_dem", "cs10_cmc", "L0", out)
        results[ranks] = ds = read_result(out)
        assert ds.attrs["n_steps"] == FIRST_CHUNK, ds.attrs["reason"]
        assert (ds.attrs["ranks"], ds.attrs["cores"]) == (ranks, ranks)
    assert "1 by 1 by 2 MPI processor grid" in (tmp_path / "2" / "log.lammps").read_text()
    for name in ("u_liquid", "u_particle", "c_over_cs"):
        serial, parallel = results[1][name].values, results[2][name].values
        held = np.isfinite(serial)
        assert held.any() and np.array_equal(held, np.isfinite(parallel))
        scale = np.abs(serial[held]).max()
        assert np.abs(serial[held] - parallel[held]).max() <= 1e-8 * scale, name
    for key in ("eps_min", "eps_max", "overlap_max_over_dp", "U_measured"):
        assert results[2].attrs[key] == pytest.approx(results[1].attrs[key], rel=1e-8, abs=1e-12), key
