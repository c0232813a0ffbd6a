# The Snakemake report: every figure and table with its caption (workflows/report/*.rst), and the
# pictures of the scenes (issue 17).


rule report:
    input:
        expand("results/figures/{fig}.png", fig=FIGURES),
        "results/tables/table3.csv",
        "results/tables/convergence_openfoam.csv",
        "results/tables/mesh_agreement_openfoam.csv",
        "results/tables/dem_contact.csv",
        "results/tables/paper_vs_pipebench_all.csv",
        "results/tables/stability.csv",
        "results/tables/particle_methods.csv",
        accuracy_outputs("all"),
        cost_outputs("all"),
        scene_pictures("all"),
    output:
        "results/report.html",
    log:
        "results/logs/report.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.report(workflow, config, output[0], log[0])


rule paper_comparison:
    input:
        lambda w: [
            f"results/tables/{fig}.csv"
            for fig in (SMOKE_FIGURES if w.scope == "smoke" else FIGURES)
        ],
    output:
        csv=report(
            "results/tables/paper_vs_pipebench_{scope}.csv",
            caption="report/paper_vs_pipebench.rst",
            category="Paper vs PipeBench",
            labels={"table": "paper_vs_pipebench_{scope}"},
        ),
        rst="results/report/paper_vs_pipebench_{scope}.rst",  # the first page includes it
    log:
        "results/logs/tables/paper_vs_pipebench_{scope}.log",
    wildcard_constraints:
        scope="smoke|all",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.paper_comparison(input, output, log[0])


rule scene_picture:
    input:
        lambda w: picture_sources()[w.kind],
    output:
        png=report(
            "results/figures/scene_{kind}.png",
            caption="report/scene.rst",
            category="Scenes",
            labels={"figure": "scene_{kind}", "kind": "scene"},
        ),
        caption="results/report/captions/scene_{kind}.rst",
    log:
        "results/logs/figures/scene_{kind}.log",
    wildcard_constraints:
        kind="openfoam_wedge|openfoam_ogrid|sph_pipe|cfd_dem|sph_dem",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.scene_picture(wildcards.kind, config, input[0], output, log[0])
