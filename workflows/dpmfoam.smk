# CFD-DEM runs (DPMFoam): one job per (case, level); the adapter builds the YADE packing,
# renders, runs the flux-controlled chunks and the sampling window, and reads the profiles.


rule dpmfoam_run:
    output:
        "results/runs/{preset}/{solver}/{case}/{level}/result.nc",
    wildcard_constraints:
        preset="smoke|default|paper",
        solver="cfd_dem",
        case="[a-z0-9_]+",
        level="L[0-9]+",
    params:
        # a changed case or preset reruns the job (Snakemake's params rerun trigger)
        case=lambda w: config["cases"][w.case],
        settings=run_settings,
    log:
        "results/logs/runs/{preset}/{solver}/{case}/{level}.log",
    # the longest jobs of a target (minutes each): started first, so that the short runs fill
    # the other cores meanwhile instead of leaving one idle at the end
    priority: 50
    threads: 1
    resources:
        mem_mb=2000,
        runtime=run_minutes,
    run:
        from pipebench.pipeline import run_case

        run_case(dict(config, preset=wildcards.preset), wildcards.solver, wildcards.case,
                 wildcards.level, output[0], log[0])
