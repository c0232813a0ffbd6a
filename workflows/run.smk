# Solver runs: one job per (run key, case, level) for every solver; the adapter renders, runs and
# reads the case (pipebench.pipeline.run_case). Threads, MPI booking and priority come per solver
# from the helpers in common.smk (run_ranks, run_mpi, run_priority).


rule run:
    output:
        "results/runs/{preset}/{solver}/{case}/{level}/result.nc",
    log:
        "results/logs/runs/{preset}/{solver}/{case}/{level}.log",
    wildcard_constraints:
        solver=RUN_SOLVERS,
        case="[a-z0-9_]+",
        level="L[0-9]+",
    priority: run_priority
    threads: run_ranks
    resources:
        mem_mb=2000,
        runtime=run_minutes,
        # MPI runs (ranks > 1): a cluster executor books `tasks` ranks of one CPU each on one
        # node and leaves the launch to the adapter's own launcher (run_mpi)
        mpi=run_mpi,
        tasks=run_ranks,
        cpus_per_task=1,
        nodes=1,
    params:
        # a changed case or preset reruns the job (Snakemake's params rerun trigger)
        case=lambda w: config["cases"][w.case],
        settings=run_settings,
    run:
        from pipebench.pipeline import run_case

        run_case(
            dict(config, preset=wildcards.preset),
            wildcards.solver,
            wildcards.case,
            wildcards.level,
            output[0],
            log[0],
        )
