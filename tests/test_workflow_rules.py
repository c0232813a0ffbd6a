"""The workflow's one solver-run rule: a dry run of the smoke `all` target (no solver runs, a few
seconds) books every run per solver as its adapter launches it, with the packing it takes."""

import re
import subprocess
import sys

import yaml

from conftest import ROOT

# regime setting ranks for the LAMMPS solvers, so that the dry run shows both MPI launchers
RANKS = {"sph": 2, "sph_dem": 3}


def dry_run_jobs(tmp_path, *args):
    """Every job of `snakemake all -n` in an empty tmp_path: rule, output, wildcards, threads,
    priority and resources, as the dry run prints them."""
    done = subprocess.run([sys.executable, "-m", "snakemake", "all", "-n", "--cores", "4",
                           "--snakefile", str(ROOT / "Snakefile"), "--directory", str(tmp_path),
                           *args], capture_output=True, text=True, cwd=tmp_path)
    assert done.returncode == 0, done.stderr[-3000:]
    jobs, job = [], None
    for line in (done.stdout + done.stderr).splitlines():
        if m := re.match(r"^(?:local)?rule (\S+):$", line):
            job = {"rule": m.group(1), "threads": "1", "priority": "0"}
            jobs.append(job)
        elif job is not None and line.startswith("    ") and ": " in line:
            key, value = line.strip().split(": ", 1)
            job[key] = value
        else:  # a job's block ends at the first line that is not one of its fields
            job = None
    for job in jobs:
        job["wildcards"] = dict(w.split("=", 1) for w in job.get("wildcards", "").split(", ") if w)
        job["resources"] = dict(r.split("=", 1) for r in job.get("resources", "").split(", "))
    return jobs


def test_one_run_rule_books_each_solver_like_its_adapter(tmp_path, config):
    extra = tmp_path / "ranks.yaml"
    extra.write_text(yaml.safe_dump({"presets": {"smoke": {
        "sph": {regime: {"ranks": RANKS["sph"]} for regime in ("laminar", "turbulent")},
        "sph_dem": {"particle_laden": {"ranks": RANKS["sph_dem"]}}}}}))
    jobs = dry_run_jobs(tmp_path, "--config", "preset=smoke", "--configfile", str(extra))
    runs = [j for j in jobs if j.get("output", "").startswith("results/runs/")]
    assert {j["rule"] for j in runs} == {"run", "stability_run"}
    seen = set()
    for job in runs:
        w, res = job["wildcards"], job["resources"]
        where = f"{job['rule']} {job['output']}"
        if job["rule"] == "stability_run":
            assert "/stability/" in job["output"] and job["threads"] == "1", where
            continue
        solver = w["solver"].split("@")[0]
        seen.add(w["solver"])
        ranks = {"openfoam": config["cases"][w["case"]].get("openfoam_ranks", 1),
                 "cfd_dem": 1}.get(solver, RANKS.get(solver))
        launcher = {"openfoam": "mpirun", "sph": "mpiexec", "sph_dem": "mpiexec"}.get(solver)
        assert job["threads"] == res["tasks"] == str(ranks), where
        assert res["mpi"] == (launcher if ranks > 1 else ""), where
        assert (res["cpus_per_task"], res["nodes"], res["mem_mb"]) == ("1", "1", "2000"), where
        # the CFD-DEM runs, the longest of a target, start first
        assert job["priority"] == ("50" if solver == "cfd_dem" else "0"), where
        assert job["log"] == f"results/logs/runs/smoke/{w['solver']}/{w['case']}/{w['level']}.log"
    # the smoke matrix draws every solver, a further SPH scheme and both OpenFOAM bookings
    assert seen == {"openfoam", "sph", "sph@paper", "sph_dem", "cfd_dem"}
    assert {j["threads"] for j in runs if j["wildcards"].get("solver") == "openfoam"} == {"1", "2"}

    # the particle-laden runs take their YADE packing from rule packing, one job per packing:
    # cfd_dem and sph_dem of a case (and its stability points) the same file
    packings = {j["output"]: j for j in jobs if j["rule"] == "packing"}
    taken = {j["output"].split("/", 3)[3]: j.get("input") for j in runs}
    assert {k for k, v in taken.items() if v} == {k for k in taken if "_dem/" in k}
    assert set(filter(None, taken.values())) == set(packings)
    assert taken["cfd_dem/cs10_cmc/L0/result.nc"] == taken["sph_dem/cs10_cmc/L0/result.nc"] == (
        "results/packings/smoke/cs0.1_d0.004_rho1014.0_R0.02_L0.02_seed1.nc")
    assert taken["stability/sph_dem/sph_dem_dt3/L0/result.nc"] == taken["sph_dem/cs10_cmc/L0/result.nc"]
    assert len(packings) == 2 and all(j["log"].startswith("results/logs/packings/") for j in packings.values())


def test_a_job_writes_its_prints_warnings_and_traceback_into_its_log(tmp_path):
    import pytest

    from workflows.jobs import logged

    log = tmp_path / "job.log"
    with pytest.raises(ZeroDivisionError):
        with logged(log):
            print("fig06: newt_re20 lists solver 'sph'")
            print("a library's warning", file=sys.stderr)  # where warnings.showwarning writes
            1 / 0
    text = log.read_text()
    assert "fig06: newt_re20 lists solver 'sph'" in text and "a library's warning" in text
    assert "Traceback" in text and "ZeroDivisionError" in text
