# Stability map (SPEC section 6): one job per point of the preset's `stability:` block, run by
# the same run_case and result contract as the figure runs, for any solver, under
# results/runs/{preset}/stability/ so that the figure runs' paths never collide with them.


# a rule of its own, not rule `run`: its job runs the point's derived config (stability_config)
# under the stability/ path and checks that the path's solver and level are the point's
rule stability_run:
    input:
        packing=ancient(stability_packing),
    output:
        "results/runs/{preset}/stability/{solver}/{point}/{level}/result.nc",
    log:
        "results/logs/runs/{preset}/stability/{solver}/{point}/{level}.log",
    wildcard_constraints:
        solver="openfoam|sph|cfd_dem|sph_dem",
        point="[a-z0-9_]+",
        level="L[0-9]+",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=lambda w: max(1, int(stability_point_settings(w)["budget_s"] / 60) + 2),
    params:
        # a changed point, base case or preset setting reruns the job (Snakemake's params rerun
        # trigger), but not the budget, ranks or finer ladder levels (pipebench.scene.answer_parts)
        case=lambda w: answer_case(stability_config(config, w.point, w.preset)[0]["cases"][w.point]),
        settings=lambda w: answer_settings(stability_point_settings(w)),
    run:
        from workflows import jobs

        jobs.stability_run(config, wildcards, dict(input.items()), output[0], log[0])


rule stability_map:
    input:
        lambda w: list(stability_runs().values()),
    output:
        csv=report(
            "results/tables/stability.csv",
            caption="report/stability.rst",
            category="Tables",
            labels={"table": "stability"},
        ),
        png=report(
            "results/figures/stability.png",
            caption="report/stability.rst",
            category="Figures",
            labels={"figure": "stability", "kind": "stability map"},
        ),
        svg="results/figures/stability.svg",
        caption="results/report/captions/stability.rst",  # per-point lines the caption includes
    log:
        "results/logs/tables/stability.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.stability_map(config, stability_runs(), stability_pending(), output, log[0])


rule stability:
    input:
        "results/tables/stability.csv",
        "results/figures/stability.png",
