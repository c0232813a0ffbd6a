# OpenFOAM runs: one job per (case, level); the adapter renders, runs and reads the case.


rule openfoam_run:
    output:
        "results/runs/{preset}/{solver}/{case}/{level}/result.nc",
    wildcard_constraints:
        preset="smoke|default|paper",
        solver="openfoam",
        case="[a-z0-9_]+",
        level="L[0-9]+",
    params:
        # a changed case or preset reruns the job (Snakemake's params rerun trigger)
        case=lambda w: config["cases"][w.case],
        settings=run_settings,
    log:
        "results/logs/runs/{preset}/{solver}/{case}/{level}.log",
    threads: openfoam_ranks
    resources:
        mem_mb=2000,
        runtime=run_minutes,
        # MPI runs (case field openfoam_ranks > 1): a cluster executor books `tasks` ranks of
        # one CPU each on one node and leaves the launch to the adapter's mpirun
        mpi=lambda w: "mpirun" if openfoam_ranks(w) > 1 else "",
        tasks=openfoam_ranks,
        cpus_per_task=1,
        nodes=1,
    run:
        from pipebench.pipeline import run_case

        run_case(dict(config, preset=wildcards.preset), wildcards.solver, wildcards.case,
                 wildcards.level, output[0], log[0])
