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
    log:
        "results/logs/figures/{fig}.log",
    wildcard_constraints:
        fig="fig0[6-9]|fig1[0-3]|custom",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        cases=lambda w: figure_cases(w.fig),
    run:
        from workflows import jobs

        pending = cases_pending(params.cases)
        jobs.figure(wildcards.fig, config, params.cases, input, pending, output, log[0])


rule table3:
    input:
        table3_runs(),
    output:
        report(
            "results/tables/table3.csv",
            caption="report/table3.rst",
            category="Tables",
            labels={"table": "table3"},
        ),
    log:
        "results/logs/tables/table3.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.table3(config, input, cases_pending(table3_cases()), output[0], log[0])


rule smoke_table:
    input:
        smoke_runs(),
    output:
        report(
            "results/tables/smoke.csv",
            caption="report/smoke_table.rst",
            category="Tables",
            labels={"table": "smoke"},
        ),
    log:
        "results/logs/tables/smoke.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.smoke_table(config, input, output[0], log[0])


rule particle_methods:
    input:
        particle_method_runs,
    output:
        report(
            "results/tables/particle_methods{scope}.csv",
            caption="report/particle_methods.rst",
            category="Tables",
            labels={"table": "particle_methods{scope}"},
        ),
    log:
        "results/logs/tables/particle_methods{scope}.log",
    wildcard_constraints:
        scope="|_fig1[1-3]",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        cases = particle_method_cases(wildcards.scope)
        pending = [p for case in cases for p in case_pending(case)]
        jobs.particle_methods(config, cases, input, pending, output[0], log[0])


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
    log:
        "results/logs/tables/convergence_{scope}.log",
    wildcard_constraints:
        scope="openfoam|sph|smoke|custom",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.convergence(config, input, output[0], log[0])


rule sph_accuracy:
    input:
        lambda w: accuracy_inputs(w.scope),
    output:
        runs=report(
            "results/tables/sph_accuracy_{scope}.csv",
            caption="report/sph_accuracy.rst",
            category="Tables",
            labels={"table": "sph_accuracy_{scope}"},
        ),
        summary=report(
            "results/tables/sph_accuracy_summary_{scope}.csv",
            caption="report/sph_accuracy.rst",
            category="Tables",
            labels={"table": "sph_accuracy_summary_{scope}"},
        ),
        png=report(
            "results/figures/sph_accuracy_{scope}.png",
            caption="report/sph_accuracy.rst",
            category="SPH accuracy",
            labels={"figure": "sph_accuracy_{scope}"},
        ),
    log:
        "results/logs/tables/sph_accuracy_{scope}.log",
    wildcard_constraints:
        scope="smoke|all",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.sph_accuracy(config, input, output, log[0])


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
    log:
        "results/logs/tables/mesh_agreement_openfoam.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.mesh_agreement(config, agreement_pairs(), run_path, output[0], log[0])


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
    log:
        "results/logs/figures/cost_{family}.log",
    wildcard_constraints:
        family="|".join(sorted(set(FIGURE_FAMILIES.values()))),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.cost_figure(wildcards.family, config, input, output, log[0])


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
    log:
        "results/logs/tables/error_cost_{scope}.log",
    wildcard_constraints:
        scope="smoke|all",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.error_cost(config, input, cost_families(wildcards.scope), output[0], log[0])
