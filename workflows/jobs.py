"""The bodies of the workflow's figure, table, report and verification rules: each rule's `run:`
is one call here with its files and the values the workflow's helpers (common.smk) computed, so
that the rule files hold no logic of their own (`snakemake --lint`). A job that names a log
writes into it what it prints, warns and, where it fails, its traceback."""

import shutil
import traceback
from contextlib import contextmanager, redirect_stderr, redirect_stdout
from pathlib import Path


@contextmanager
def logged(path):
    """stdout and stderr into the job's log: the redirection is the job's alone because each
    `run:` job runs in a Snakemake process of its own (`--mode subprocess`)."""
    with open(path, "w") as log, redirect_stdout(log), redirect_stderr(log):
        try:
            yield
        except BaseException:
            traceback.print_exc()
            raise


def figure(fig, config, cases, input, pending, output, log):
    """One of Figs 6-13 (or `custom`): its png, svg and table, and the per-run caption lines;
    input.runs are the result files, input.pept the user's PEPT files of the cases."""
    from analysis.figures import make_figure
    from pipebench.result import write_text_atomic
    from reports.paper_vs import caption_rst

    with logged(log):
        for case, solver, _, why in pending:
            print(f"{fig}: {case} lists solver {solver!r}, {why}")
        rows = make_figure(
            fig,
            config,
            cases,
            list(input.runs),
            pending,
            output.png,
            output.svg,
            output.csv,
            pept=list(input.pept),
        )
        write_text_atomic(caption_rst(rows, config), output.caption)


def table3(config, runs, pending, out, log):
    from analysis.cost import make_table3

    with logged(log):
        make_table3(list(runs), out, config, pending)


def smoke_table(config, runs, out, log):
    from analysis.figures import figure_table
    from analysis.summary import write_csv_atomic

    with logged(log):
        rows, _ = figure_table("smoke", config, list(runs), [])
        write_csv_atomic(rows, out)


def particle_methods(config, cases, runs, pending, out, log):
    """SPH-DEM against CFD-DEM per particle-laden case (analysis.methods)."""
    from analysis.methods import COLUMNS, particle_method_rows
    from analysis.summary import write_csv_atomic

    with logged(log):
        write_csv_atomic(particle_method_rows(config, cases, list(runs), pending), out, columns=COLUMNS)


def convergence(config, runs, out, log):
    """Observed order and GCI of the wall shear stress per ladder of the runs."""
    from analysis.convergence import convergence_rows, write_convergence_table
    from analysis.figures import figure_table

    with logged(log):
        rows, datasets = figure_table("all", config, list(runs), [])
        errors = [r["rms_error"] for r in rows[: len(datasets)]]
        write_convergence_table(convergence_rows(datasets, errors, scalar="wall_shear_stress"), out)


def sph_accuracy(config, runs, output, log):
    """The SPH accuracy map (analysis.accuracy): runs table, per-ladder summary, figure."""
    from analysis.accuracy import make_accuracy

    with logged(log):
        make_accuracy(config, list(runs), output.runs, output.summary, output.png)


def mesh_agreement(config, levels, run_path, out, log):
    """levels: the compared levels per (wedge case, O-grid case) pair; run_path(key, case, level)."""
    from analysis.meshes import mesh_agreement_rows
    from analysis.summary import write_csv_atomic

    with logged(log):
        rows = mesh_agreement_rows(config, levels, run_path)
        write_csv_atomic(rows, out, columns=list(rows[0]))


def cost_figure(family, config, runs, output, log):
    from analysis.error_cost import make_cost_figure
    from pipebench.result import write_text_atomic
    from reports.paper_vs import caption_rst

    with logged(log):
        _, table = make_cost_figure(family, config, list(runs), output.png)
        write_text_atomic(caption_rst(table, config), output.caption)


def error_cost(config, runs, families, out, log):
    from analysis.error_cost import COLUMNS, error_cost_rows
    from analysis.summary import write_csv_atomic

    with logged(log):
        rows = error_cost_rows(config, list(runs), families)
        write_csv_atomic(rows, out, columns=COLUMNS)


def report(workflow, config, out, log):
    from reports.build import build_report

    with logged(log):
        build_report(workflow, config, ["all"], out)


def paper_comparison(tables, output, log):
    """Paper vs PipeBench: the table and the rst the report's first page includes."""
    from analysis.summary import write_csv_atomic
    from pipebench.result import write_text_atomic
    from reports.paper_vs import COLUMNS, comparison_rows, comparison_rst

    with logged(log):
        rows = comparison_rows({Path(p).stem: p for p in tables})
        write_csv_atomic(rows, output.csv, columns=COLUMNS)
        write_text_atomic(comparison_rst(rows), output.rst)


def scene_picture(kind, config, run, output, log):
    """The picture of one scene kind from the case files beside `run` (its result.nc), and a
    caption that says why where the run keeps none."""
    from analysis.summary import result_row
    from pipebench.result import write_text_atomic
    from reports.paper_vs import caption_rst
    from reports.pictures import draw_apart

    with logged(log):
        row, _ = result_row("scene", config, run)
        title = f"{row['solver']} {row['case']} {row['level']} ({row['status']})"
        _, drawn, why = draw_apart(kind, Path(run).parent, output.png, title)
        note = (
            ""
            if drawn
            else f"No picture: {why or 'the run keeps no case files (restored from the archive)'}.\n\n"
        )
        write_text_atomic(note + caption_rst([row], config), output.caption)


def dem_contact(contact, oblique, output, log):
    """The DEM impact tables of every code combined, and their figure against Hertz."""
    from analysis.dem_contact import combine, contact_figure
    from verification.dem.contact import OBLIQUE_COLUMNS

    with logged(log):
        oblique_table = combine(list(oblique), output.oblique, OBLIQUE_COLUMNS)
        table = combine(list(contact), output.csv)
        contact_figure(table, output.png, output.svg, oblique_table)
        print(f"{len(table)} impacts, {len(oblique_table)} oblique impacts")


def dem_packing(pct, seed, packings, out, log):
    """A YADE packing of the pipe section at solid fraction pct % (rule dem_packing)."""
    from solver_adapters.yade.packing import PackingScene

    scene = PackingScene(
        C_s=int(pct) / 100,
        R=0.02,
        L=packings["L"],
        d_p=0.004,
        seed=int(seed),
        settle_s=packings.get("settle_s", 0.0),
    )
    make_packing(scene, out, log)


def packing(w, out, log):
    """The run packing the file name spells (rule packing)."""
    from solver_adapters.yade.packing import PackingScene

    scene = PackingScene(
        C_s=float(w.C_s),
        R=float(w.R),
        L=float(w.L),
        d_p=float(w.d_p),
        seed=int(w.seed),
        rho_s=float(w.rho_s),
    )
    make_packing(scene, out, log)


def make_packing(scene, out, log):
    """The YADE room's render, run and read of scene into out; the job's log is YADE's own."""
    from solver_adapters.yade.packing import make

    work = log.removesuffix(".log")
    make(scene, out, work_dir=work)
    shutil.copyfile(f"{work}/packing.log", log)


def run(config, w, inputs, out, log):
    """One solver run (rule run) with the workflow outputs it takes; run_case writes the log."""
    from pipebench.pipeline import run_case

    run_case(dict(config, preset=w.preset), w.solver, w.case, w.level, out, log, inputs)


def stability_run(config, w, inputs, out, log):
    """One stability point, run with its derived config after checking that the path's solver
    and level are the point's; run_case writes the log."""
    from pipebench.config import stability_config
    from pipebench.pipeline import run_case

    cfg, point_solver, name, point_level = stability_config(config, w.point, w.preset)
    if (point_solver, point_level) != (w.solver, w.level):
        raise ValueError(
            f"stability point {name!r} is solver {point_solver} level {point_level}, "
            f"not {w.solver} {w.level}"
        )
    run_case(cfg, point_solver, name, point_level, out, log, inputs)


def stability_map(config, runs, pending, output, log):
    """runs: result path per selected point; pending: (status, reason) per point left out."""
    from analysis.stability import (
        stability_caption,
        stability_figure,
        stability_rows,
        write_stability_table,
    )
    from pipebench.result import write_text_atomic

    with logged(log):
        rows = stability_rows(config, config["preset"], runs, pending)
        write_stability_table(rows, output.csv)
        stability_figure(rows, output.png, output.svg)
        write_text_atomic(stability_caption(rows), output.caption)
