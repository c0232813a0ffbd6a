# The Snakemake report: every figure and table with its caption (workflows/report/*.rst).


rule report:
    input:
        expand("results/figures/{fig}.png", fig=FIGURES),
        "results/tables/table3.csv",
        "results/tables/convergence_openfoam.csv",
        "results/tables/mesh_agreement_openfoam.csv",
        "results/tables/dem_contact.csv",
        "results/tables/paper_vs_pipebench_all.csv",
        "results/tables/stability.csv",
        cost_outputs("all"),
    output:
        "results/report.html",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from reports.build import build_report

        build_report(workflow, config, ["all"], output[0])


rule paper_comparison:
    input:
        lambda w: [f"results/tables/{fig}.csv"
                   for fig in (SMOKE_FIGURES if w.scope == "smoke" else FIGURES)],
    output:
        csv=report("results/tables/paper_vs_pipebench_{scope}.csv",
                   caption="report/paper_vs_pipebench.rst", category="Paper vs PipeBench",
                   labels={"table": "paper_vs_pipebench_{scope}"}),
        rst="results/report/paper_vs_pipebench_{scope}.rst",  # the first page includes it
    wildcard_constraints:
        scope="smoke|all",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from pathlib import Path

        from analysis.summary import write_csv_atomic
        from pipebench.result import write_text_atomic
        from reports.paper_vs import COLUMNS, comparison_rows, comparison_rst

        rows = comparison_rows({Path(p).stem: p for p in input})
        write_csv_atomic(rows, output.csv, columns=COLUMNS)
        write_text_atomic(comparison_rst(rows), output.rst)
