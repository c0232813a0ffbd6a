# DEM verification (issue 6): head-on and oblique impacts in YADE, LAMMPS granular and DPMFoam
# against Hertz theory (`dem_contact`), and YADE packings of the pipe section (`packings`).
from verification.dem.run import code_tables, dem_settings, packing_paths


rule dem_contact_code:
    output:
        contact="results/dem/contact/{code}.csv",
        oblique="results/dem/oblique/{code}.csv",
    log:
        "results/logs/dem/contact_{code}.log",
    wildcard_constraints:
        code="yade|lammps|openfoam",
    threads: 1
    resources:
        mem_mb=2000,
        runtime=lambda w: int(dem_settings(config)["contact"].get("budget_s", 600) / 60) + 2,
    params:
        # a changed sweep reruns the job (Snakemake's params rerun trigger)
        sweep=lambda w: dem_settings(config)["contact"],
    run:
        from verification.dem.run import run_code

        run_code(
            wildcards.code,
            params.sweep,
            f"results/dem/contact/{wildcards.code}_runs",
            output.contact,
            output.oblique,
            params.sweep.get("budget_s", 600),
            log[0],
        )


rule dem_contact:
    input:
        contact=code_tables(config, "contact"),
        oblique=code_tables(config, "oblique"),
    output:
        csv=report(
            "results/tables/dem_contact.csv",
            caption="report/dem_contact.rst",
            category="Tables",
            labels={"table": "dem_contact"},
        ),
        oblique=report(
            "results/tables/dem_oblique.csv",
            caption="report/dem_contact.rst",
            category="Tables",
            labels={"table": "dem_oblique"},
        ),
        png=report(
            "results/figures/dem_contact.png",
            caption="report/dem_contact.rst",
            category="Figures",
            labels={"figure": "dem_contact", "kind": "contact"},
        ),
        svg="results/figures/dem_contact.svg",
    log:
        "results/logs/dem/dem_contact.log",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from workflows import jobs

        jobs.dem_contact(input.contact, input.oblique, output, log[0])


rule dem_packing:
    output:
        "results/packings/{preset}/cs{pct}_seed{seed}.nc",
    log:
        "results/logs/dem/packings/{preset}/cs{pct}_seed{seed}.log",
    wildcard_constraints:
        pct="[0-9]+",
        seed="[0-9]+",
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        packings=lambda w: dem_settings(config)["packings"],
    run:
        from workflows import jobs

        jobs.dem_packing(wildcards.pct, wildcards.seed, params.packings, output[0], log[0])


rule packings:
    input:
        packing_paths(config),
