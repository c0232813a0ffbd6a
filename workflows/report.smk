# The Snakemake report: every figure and table with its caption (workflows/report/*.rst).
from pathlib import Path


# Pictures of the scenes (issue 17): one per scene kind, drawn off screen from the case files of
# the coarsest run of that kind, the smoke figures' runs first (so the smoke target needs no other
# run), then every figure's and the mesh-agreement runs.
def picture_kind(path):
    solver, case = Path(path).parts[3:5]
    if solver == "openfoam":
        return (
            "openfoam_ogrid" if config["cases"][case].get("mesh") == "ogrid" else "openfoam_wedge"
        )
    return {"sph": "sph_pipe", "cfd_dem": "cfd_dem", "sph_dem": "sph_dem"}.get(solver)


def picture_sources():
    smoke = [p for fig in SMOKE_FIGURES for p in figure_runs(fig)]
    rest = [p for fig in FIGURES for p in figure_runs(fig)] + agreement_runs()
    chosen = {}
    for path in smoke + rest:
        chosen.setdefault(picture_kind(path), path)
    chosen.pop(None, None)
    return chosen


def scene_pictures(scope):
    runs = (
        [p for fig in SMOKE_FIGURES for p in figure_runs(fig)]
        if scope == "smoke"
        else list(picture_sources().values())
    )
    kinds = sorted({picture_kind(p) for p in runs} - {None})
    return [f"results/figures/scene_{kind}.png" for kind in kinds]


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
        cost_outputs("all"),
        scene_pictures("all"),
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
    wildcard_constraints:
        kind="openfoam_wedge|openfoam_ogrid|sph_pipe|cfd_dem|sph_dem",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    run:
        from analysis.summary import result_row
        from pipebench.result import write_text_atomic
        from reports.paper_vs import caption_rst
        from reports.pictures import draw_apart

        row, _ = result_row("scene", config, input[0])
        title = f"{row['solver']} {row['case']} {row['level']} ({row['status']})"
        _, drawn, why = draw_apart(wildcards.kind, Path(input[0]).parent, output.png, title)
        note = (
            ""
            if drawn
            else (
                f"No picture: {why or 'the run keeps no case files (restored from the archive)'}.\n\n"
            )
        )
        write_text_atomic(note + caption_rst([row], config), output.caption)
