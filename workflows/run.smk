# Solver runs: one job per (run key, case, level) for every solver; the adapter renders, runs and
# reads the case (pipebench.pipeline.run_case). Threads, MPI booking and priority come per solver
# from the helpers in common.smk (run_ranks, run_mpi, run_priority).


rule run:
    input:
        # ancient: a remade packing of the same numbers (its name) reruns no finished run
        packing=ancient(run_packing),
    output:
        "results/runs/{preset}/{solver}/{case}/{level}/result.nc",
    log:
        "results/logs/runs/{preset}/{solver}/{case}/{level}.log",
    wildcard_constraints:
        solver=RUN_SOLVERS,
        case="[a-z0-9_]+",
        level="L[0-9]+",
    priority: run_priority
    threads: run_cores
    resources:
        mem_mb=2000,
        runtime=run_minutes,
        # MPI runs (ranks > 1): a cluster executor books `tasks` ranks of `cpus_per_task` CPUs
        # (the threads of each) on one node and leaves the launch to the adapter's own launcher
        mpi=run_mpi,
        tasks=run_ranks,
        cpus_per_task=run_threads,
        nodes=1,
    params:
        # a changed case or preset setting reruns the job (Snakemake's params rerun trigger), but
        # not the budget, ranks, finer ladder levels or case list (pipebench.scene.answer_parts)
        case=lambda w: answer_case(config["cases"][w.case]),
        settings=lambda w: answer_settings(run_settings(w)),
    run:
        from workflows import jobs

        jobs.run(config, wildcards, dict(input.items()), output[0], log[0])


# The YADE packing of a particle-laden section (solver_adapters.yade.packing), named by every
# number it depends on: the cfd_dem and sph_dem runs of a case (and its stability points) with
# the same section and seed take the same file, so both methods start from the same particles.
rule packing:
    output:
        "results/packings/{preset}/cs{C_s}_d{d_p}_rho{rho_s}_R{R}_L{L}_seed{seed}.nc",
    log:
        "results/logs/packings/{preset}/cs{C_s}_d{d_p}_rho{rho_s}_R{R}_L{L}_seed{seed}.log",
    wildcard_constraints:
        C_s=NUMBER,
        d_p=NUMBER,
        rho_s=NUMBER,
        R=NUMBER,
        L=NUMBER,
        seed="[0-9]+",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.packing(wildcards, output[0], log[0])
