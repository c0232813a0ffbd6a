# Stability map (SPEC section 6): one job per point of the preset's `stability:` block, run by
# the same run_case and result contract as the figure runs, for any solver, under
# results/runs/{preset}/stability/ so that the figure runs' paths never collide with them.
from pipebench.config import stability_config, stability_points


def stability_run_path(name):
    point = stability_points(config)[name]
    return (
        f"results/runs/{config['preset']}/stability/{point['solver']}/{name}/"
        f"{point.get('level', 'L0')}/result.nc"
    )


def stability_runs():
    return {
        n: stability_run_path(n)
        for n, p in stability_points(config).items()
        if selected(p["solver"])
    }


def stability_pending():
    return {
        n: (NOT_RUN if available(p["solver"]) else NOT_AVAILABLE, pending_reason(p["solver"]))
        for n, p in stability_points(config).items()
        if not selected(p["solver"])
    }


def stability_point_settings(w):
    """The regime settings the point runs with (preset's, block's and point's)."""
    cfg, solver, name, _ = stability_config(config, w.point, w.preset)
    return next(iter(cfg["presets"][w.preset][solver].values()))


# a rule of its own, not rule `run`: its job runs the point's derived config (stability_config)
# under the stability/ path and checks that the path's solver and level are the point's
rule stability_run:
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
        # a changed point, base case or preset reruns the job (Snakemake's params rerun trigger)
        case=lambda w: stability_config(config, w.point, w.preset)[0]["cases"][w.point],
        settings=stability_point_settings,
    run:
        from pipebench.pipeline import run_case

        cfg, solver, name, level = stability_config(config, wildcards.point, wildcards.preset)
        if (solver, level) != (wildcards.solver, wildcards.level):
            raise ValueError(
                f"stability point {name!r} is solver {solver} level {level}, "
                f"not {wildcards.solver} {wildcards.level}"
            )
        run_case(cfg, solver, name, level, output[0], log[0])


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
    threads: 1
    resources:
        mem_mb=1000,
        runtime=10,
    run:
        from analysis.stability import (
            stability_caption,
            stability_figure,
            stability_rows,
            write_stability_table,
        )
        from pipebench.result import write_text_atomic

        rows = stability_rows(config, config["preset"], stability_runs(), stability_pending())
        write_stability_table(rows, output.csv)
        stability_figure(rows, output.png, output.svg)
        write_text_atomic(stability_caption(rows), output.caption)


rule stability:
    input:
        "results/tables/stability.csv",
        "results/figures/stability.png",
