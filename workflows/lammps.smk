# LAMMPS SPH and SPH-DEM runs: one job per (case, level); the adapter renders, runs (monitored)
# and reads.


rule lammps_run:
    output:
        "results/runs/{preset}/{solver}/{case}/{level}/result.nc",
    wildcard_constraints:
        preset="smoke|default|paper",
        solver="sph|sph_dem|sph@[a-z]+",  # sph@scheme: a further scheme of the regime
        case="[a-z0-9_]+",
        level="L[0-9]+",
    params:
        # a changed case or preset reruns the job (Snakemake's params rerun trigger)
        case=lambda w: config["cases"][w.case],
        settings=run_settings,
    log:
        "results/logs/runs/{preset}/{solver}/{case}/{level}.log",
    threads: lammps_ranks
    resources:
        mem_mb=2000,
        runtime=run_minutes,
        # MPI runs (regime setting ranks > 1): a cluster executor books `tasks` ranks of one CPU
        # each on one node and leaves the launch to the adapter's mpiexec
        mpi=lambda w: "mpiexec" if lammps_ranks(w) > 1 else "",
        tasks=lammps_ranks,
        cpus_per_task=1,
        nodes=1,
    run:
        from pipebench.pipeline import run_case

        run_case(dict(config, preset=wildcards.preset), wildcards.solver, wildcards.case,
                 wildcards.level, output[0], log[0])
