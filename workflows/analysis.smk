# Figures and tables from normalized results only.


rule figure:
    input:
        runs=lambda w: figure_runs(w.fig),
        pept=lambda w: figure_pept(w.fig),
    output:
        png=report(
            "results/figures/{fig}.png",
            caption="report/figure.rst",
            category="Figures",
            labels={"figure": "{fig}", "kind": "profiles"},
        ),
        svg="results/figures/{fig}.svg",
        csv=report(
            "results/tables/{fig}.csv",
            caption="report/table.rst",
            category="Tables",
            labels={"table": "{fig}"},
        ),
        caption="results/report/captions/{fig}.rst",  # per-run lines the captions include
    wildcard_constraints:
        fig="fig0[6-9]|fig1[0-3]|custom",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        cases=lambda w: figure_cases(w.fig),
    run:
        from analysis.figures import make_figure

        pending = [p for case in params.cases for p in case_pending(case)]
        for case, solver, _, why in pending:
            print(f"{wildcards.fig}: {case} lists solver {solver!r}, {why}")
        from pipebench.result import write_text_atomic
        from reports.paper_vs import caption_rst

        rows = make_figure(
            wildcards.fig,
            config,
            params.cases,
            list(input.runs),
            pending,
            output.png,
            output.svg,
            output.csv,
            pept=list(input.pept),
        )
        write_text_atomic(caption_rst(rows, config), output.caption)


def table3_cases():
    """The cases of the paper's Table 3 rows: Re 100 single phase, C_s 30 vol% laminar."""
    from analysis.cost import TABLE3_CASES

    return list(TABLE3_CASES.values())


rule table3:
    input:
        [p for case in table3_cases() for p in case_runs(case)],
    output:
        report(
            "results/tables/table3.csv",
            caption="report/table3.rst",
            category="Tables",
            labels={"table": "table3"},
        ),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from analysis.cost import make_table3

        pending = [p for case in table3_cases() for p in case_pending(case)]
        make_table3(list(input), output[0], config, pending)


rule smoke_table:
    input:
        [p for case in config.get("smoke_cases", []) for p in case_runs(case)],
    output:
        report(
            "results/tables/smoke.csv",
            caption="report/smoke_table.rst",
            category="Tables",
            labels={"table": "smoke"},
        ),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from analysis.figures import figure_table
        from analysis.summary import write_csv_atomic

        rows, _ = figure_table("smoke", config, list(input), [])
        write_csv_atomic(rows, output[0])


def particle_method_cases(scope):
    """The cases of one particle-laden figure (scope _figNN) or of all of them (scope '')."""
    return [c for fig in ([scope[1:]] if scope else PARTICLE_FIGURES) for c in figure_cases(fig)]


rule particle_methods:
    input:
        lambda w: [
            p
            for case in particle_method_cases(w.scope)
            for p in case_runs(case)
            if split_run_key(p.split("/")[3])[0] in ("cfd_dem", "sph_dem")
        ],
    output:
        report(
            "results/tables/particle_methods{scope}.csv",
            caption="report/particle_methods.rst",
            category="Tables",
            labels={"table": "particle_methods{scope}"},
        ),
    wildcard_constraints:
        scope="|_fig1[1-3]",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from analysis.methods import COLUMNS, particle_method_rows
        from analysis.summary import write_csv_atomic

        cases = particle_method_cases(wildcards.scope)
        pending = [p for case in cases for p in case_pending(case)]
        rows = particle_method_rows(config, cases, list(input), pending)
        write_csv_atomic(rows, output[0], columns=COLUMNS)


rule fig06:
    input:
        figure_outputs("fig06"),


rule fig07:
    input:
        figure_outputs("fig07"),


rule fig08:
    input:
        figure_outputs("fig08"),


rule fig09:
    input:
        figure_outputs("fig09"),


rule fig10:
    input:
        figure_outputs("fig10"),


rule fig11:
    input:
        figure_outputs("fig11"),


rule fig12:
    input:
        figure_outputs("fig12"),


rule fig13:
    input:
        figure_outputs("fig13"),


rule custom:
    input:
        figure_outputs("custom"),
        "results/tables/convergence_custom.csv",


def convergence_inputs(scope):
    """One solver's runs of Figs 6-10 (scope openfoam | sph, every scheme), the OpenFOAM runs of the smoke
    subset (scope smoke), or every run of the cases a --configfile added (scope custom)."""
    if scope == "custom":
        return figure_runs("custom")
    if scope == "smoke":
        runs, solver = [
            p for case in config.get("smoke_cases", []) for p in case_runs(case)
        ], "openfoam"
    else:
        runs = [
            p for fig in ("fig06", "fig07", "fig08", "fig09", "fig10") for p in figure_runs(fig)
        ]
        solver = scope
    return [p for p in runs if split_run_key(p.split("/")[3])[0] == solver]


rule convergence:
    input:
        lambda w: convergence_inputs(w.scope),
    output:
        report(
            "results/tables/convergence_{scope}.csv",
            caption="report/convergence.rst",
            category="Tables",
            labels={"table": "convergence_{scope}"},
        ),
    wildcard_constraints:
        scope="openfoam|sph|smoke|custom",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from analysis.convergence import convergence_rows, write_convergence_table
        from analysis.figures import figure_table

        rows, datasets = figure_table("all", config, list(input), [])
        errors = [r["rms_error"] for r in rows[: len(datasets)]]
        write_convergence_table(
            convergence_rows(datasets, errors, scalar="wall_shear_stress"), output[0]
        )


rule convergence_openfoam:
    input:
        "results/tables/convergence_openfoam.csv",


rule convergence_sph:
    input:
        "results/tables/convergence_sph.csv",


rule mesh_agreement:
    input:
        agreement_runs(),
    output:
        report(
            "results/tables/mesh_agreement_openfoam.csv",
            caption="report/mesh_agreement.rst",
            category="Tables",
            labels={"table": "mesh_agreement"},
        ),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from analysis.meshes import mesh_agreement_rows
        from analysis.summary import write_csv_atomic

        levels = {pair: agreement_levels(pair[0]) for pair in MESH_PAIRS}
        rows = mesh_agreement_rows(config, levels, run_path)
        write_csv_atomic(rows, output[0], columns=list(rows[0]))


def family_runs(family):
    """Every run of the built-in figures of one family (Figs 12 and 13 share theirs)."""
    return [p for fig in FIGURES if FIGURE_FAMILIES[fig] == family for p in figure_runs(fig)]


def cost_families(scope):
    return sorted({FIGURE_FAMILIES[f] for f in (SMOKE_FIGURES if scope == "smoke" else FIGURES)})


def cost_outputs(scope):
    """Error against cost (issue 17): a figure per family of the scope and the scope's table."""
    return [f"results/figures/cost_{fam}.png" for fam in cost_families(scope)] + [
        f"results/tables/error_cost_{scope}.csv"
    ]


rule cost_figure:
    input:
        lambda w: family_runs(w.family),
    output:
        png=report(
            "results/figures/cost_{family}.png",
            caption="report/error_cost.rst",
            category="Figures",
            labels={"figure": "cost_{family}", "kind": "error vs cost"},
        ),
        caption="results/report/captions/cost_{family}.rst",
    wildcard_constraints:
        family="|".join(sorted(set(FIGURE_FAMILIES.values()))),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from analysis.error_cost import make_cost_figure
        from pipebench.result import write_text_atomic
        from reports.paper_vs import caption_rst

        _, table = make_cost_figure(wildcards.family, config, list(input), output.png)
        write_text_atomic(caption_rst(table, config), output.caption)


rule error_cost:
    input:
        lambda w: [p for fam in cost_families(w.scope) for p in family_runs(fam)],
    output:
        report(
            "results/tables/error_cost_{scope}.csv",
            caption="report/error_cost_table.rst",
            category="Tables",
            labels={"table": "error_cost_{scope}"},
        ),
    wildcard_constraints:
        scope="smoke|all",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from analysis.error_cost import COLUMNS, error_cost_rows
        from analysis.summary import write_csv_atomic

        rows = error_cost_rows(config, list(input), cost_families(wildcards.scope))
        write_csv_atomic(rows, output[0], columns=COLUMNS)
