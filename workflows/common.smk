# Helpers shared by the rule files (which runs a figure needs, budgets, pending solvers). Every
# function of the workflow lives here, so that the other rule files hold rules only (snakemake
# --lint); the rules' job bodies are in workflows/jobs.py.
from pathlib import Path

from pipebench.config import (
    FIGURE_FAMILIES,
    custom_case_names,
    levels,
    regime_settings,
    run_keys,
    split_run_key,
    stability_config,
    stability_points,
)
from pipebench.pipeline import run_inputs
from pipebench.scene import answer_case, answer_settings
from pipebench.status import NOT_AVAILABLE, NOT_RUN
from solver_adapters import PENDING, available

FIGURES = sorted(FIGURE_FAMILIES)


def figure_cases(fig):
    if fig == "custom":
        return custom_case_names(config)
    return [n for n, c in config["cases"].items() if c.get("figure") == fig]


def run_path(key, case, level):
    # the preset is in the path: switching presets keeps the other preset's runs; key is the
    # solver, or solver@scheme for a further scheme of its regime (pipebench.config.run_keys)
    return f"results/runs/{config['preset']}/{key}/{case}/{level}/result.nc"


def selected(key):
    """Solvers to run: all with an adapter, or those of `--config solvers_to_run=[...]`."""
    solver, _ = split_run_key(key)
    return available(solver) and solver in config.get("solvers_to_run", [solver])


def preset_runs(key, case):
    """False where the preset's settings for the run key list `cases` without this one; a case
    from a --configfile always runs its regime's own scheme, a further scheme (solver@scheme)
    only where its `cases` name it or it has none."""
    settings = regime_settings(config, key, config["cases"][case]["family"]) or {}
    further = split_run_key(key)[1] is not None
    return case in settings.get("cases", [case]) or (
        case in custom_case_names(config) and not further
    )


def case_keys(case):
    """The run keys of every solver the case lists (the solver alone where the preset has no
    settings for it: a pending solver)."""
    c = config["cases"][case]
    return [k for s in c["solvers"] for k in (run_keys(config, s, c["family"]) or [s])]


def present(paths):
    """The paths a target needs: all of them, or with `archived_only` those already under
    results/runs (a restored archive), so that no solver job is scheduled."""
    if not config.get("archived_only"):
        return list(paths)
    return [p for p in paths if Path(p).exists()]


def case_key_runs(case, key):
    c = config["cases"][case]
    return [run_path(key, case, lv) for lv in levels(config, key, c["family"])]


def case_runs(case):
    return present(
        p
        for k in case_keys(case)
        if selected(k) and preset_runs(k, case)
        for p in case_key_runs(case, k)
    )


def archived_missing(case):
    """(case, key, not_run, why) for run keys of which `archived_only` finds no level."""
    if not config.get("archived_only"):
        return []
    return [
        (case, k, NOT_RUN, f"not in results/runs (archived_only): `snakemake {paths[0]}` runs it")
        for k in case_keys(case)
        if selected(k) and preset_runs(k, case)
        for paths in [case_key_runs(case, k)]
        if not present(paths)
    ]


def case_pending(case):
    """(case, solver, status, why) for solvers the case lists that have no adapter yet
    (not_available), that solvers_to_run leaves out or the preset's `cases` omits (not_run).
    A further scheme is an addition where a preset asks for it: no row where it does not run."""
    c = config["cases"][case]
    return [
        (case, s, NOT_RUN if available(s) else NOT_AVAILABLE, pending_reason(s, case))
        for s in c["solvers"]
        if not (selected(s) and preset_runs(s, case))
    ] + archived_missing(case)


def cases_pending(cases):
    return [p for case in cases for p in case_pending(case)]


def pending_reason(key, case=None):
    solver, _ = split_run_key(key)
    if case is not None and available(solver) and selected(solver):
        return f"not run here: the {config['preset']} preset runs {key} for {regime_settings(config, key, config['cases'][case]['family'])['cases']} only"
    if available(solver):
        return f"not run here: left out by solvers_to_run {config['solvers_to_run']}"
    return f"not implemented yet: {PENDING.get(solver, 'unknown')}"


def figure_runs(fig):
    return [p for case in figure_cases(fig) for p in case_runs(case)]


def figure_pept(fig):
    """User PEPT results (config `pept`) of the figure's cases, overlaid on its panels."""
    pept = config.get("pept", {})
    return [pept[case] for case in figure_cases(fig) if case in pept]


# the particle-laden figures, whose targets also compare their coupled methods (issue 16)
PARTICLE_FIGURES = [f for f in FIGURES if FIGURE_FAMILIES[f].startswith("particle_laden")]


def figure_outputs(fig):
    out = [f"results/figures/{fig}.png", f"results/figures/{fig}.svg", f"results/tables/{fig}.csv"]
    return out + ([f"results/tables/particle_methods_{fig}.csv"] if fig in PARTICLE_FIGURES else [])


# Figs 11-13 at smoke size: the CFD-DEM runs are CI's check of the DPMFoam adapter
SMOKE_FIGURES = ["fig06", "fig11", "fig12", "fig13"]


def smoke_outputs():
    figures = [out for fig in SMOKE_FIGURES for out in figure_outputs(fig)]
    return (
        figures
        + [
            "results/tables/smoke.csv",
            "results/tables/convergence_smoke.csv",
            "results/tables/paper_vs_pipebench_smoke.csv",
        ]
        + accuracy_outputs("smoke")
    )


def run_settings(wildcards):
    c = config["cases"][wildcards.case]
    return (
        regime_settings(dict(config, preset=wildcards.preset), wildcards.solver, c["family"]) or {}
    )


# Per solver of the run rule, the MPI launcher its adapter uses for ranks > 1 (CFD-DEM runs serial)
# and the scheduling priority; the DPMFoam runs are the longest jobs of a target (minutes each),
# started first so that the short runs fill the other cores meanwhile.
NUMBER = "[0-9][0-9.e+-]*"  # a float as Python writes it (the packing's file name)
RUN_SOLVERS = "openfoam|cfd_dem|sph|sph_dem|sph@[a-z]+"  # sph@scheme: a further scheme of sph
MPI_LAUNCHER = {"openfoam": "mpirun", "sph": "mpiexec", "sph_dem": "mpiexec"}
RUN_PRIORITY = {"cfd_dem": 50}


def run_ranks(wildcards):
    """MPI ranks of a run, 1 (serial) by default: OpenFOAM the case's openfoam_ranks, SPH and
    SPH-DEM the regime setting ranks, CFD-DEM always 1."""
    solver, _ = split_run_key(wildcards.solver)
    if solver == "openfoam":
        return config["cases"][wildcards.case].get("openfoam_ranks", 1)
    return run_settings(wildcards).get("ranks", 1) if solver in MPI_LAUNCHER else 1


def run_threads(wildcards):
    """OpenMP threads per rank: the regime setting threads of solver sph, else 1."""
    solver, _ = split_run_key(wildcards.solver)
    return run_settings(wildcards).get("threads", 1) if solver == "sph" else 1


def run_cores(wildcards):
    return run_ranks(wildcards) * run_threads(wildcards)


def run_mpi(wildcards):
    return MPI_LAUNCHER[split_run_key(wildcards.solver)[0]] if run_ranks(wildcards) > 1 else ""


def run_priority(wildcards):
    return RUN_PRIORITY.get(split_run_key(wildcards.solver)[0], 0)


def run_packing(wildcards):
    """The YADE packing a particle-laden run starts from (rule packing), none for the others."""
    cfg = dict(config, preset=wildcards.preset)
    return run_inputs(cfg, wildcards.solver, wildcards.case, wildcards.level).get("packing", [])


def stability_packing(w):
    cfg, solver, name, level = stability_config(config, w.point, w.preset)
    return run_inputs(cfg, solver, name, level).get("packing", [])


def run_minutes(wildcards):
    return max(1, int(run_settings(wildcards).get("budget_s", 600) / 60) + 2)


# (wedge case, O-grid case) pairs that must agree (issue 3): same physics, other mesh. Levels
# up to 40 radial cells: the O-grid's finer levels cost minutes and add nothing to the check.
MESH_PAIRS = [("newt_re100", "newt_re100_ogrid"), ("turb_re12000_sst", "turb_re12000_ogrid")]
MESH_MAX_RESOLUTION = 40


def agreement_levels(case):
    c = config["cases"][case]
    settings = regime_settings(config, "openfoam", c["family"]) or {"ladder": []}
    return [f"L{i}" for i, n in enumerate(settings["ladder"]) if n <= MESH_MAX_RESOLUTION]


def agreement_runs():
    return present(
        run_path("openfoam", case, level)
        for pair in MESH_PAIRS
        for case in pair
        for level in agreement_levels(pair[0])
    )


def agreement_pairs():
    """The compared levels of each (wedge case, O-grid case) pair (with `archived_only`, those
    both meshes have)."""
    return {
        pair: [
            lv
            for lv in agreement_levels(pair[0])
            if len(present(run_path("openfoam", c, lv) for c in pair)) == 2
        ]
        for pair in MESH_PAIRS
    }


def table3_cases():
    """The cases of the paper's Table 3 rows: Re 100 single phase, C_s 30 vol% laminar."""
    from analysis.cost import TABLE3_CASES

    return list(TABLE3_CASES.values())


def table3_runs():
    return [p for case in table3_cases() for p in case_runs(case)]


def smoke_runs():
    return [p for case in config.get("smoke_cases", []) for p in case_runs(case)]


def convergence_inputs(scope):
    """One solver's runs of Figs 6-10 (scope openfoam | sph, every scheme), the OpenFOAM runs of the smoke
    subset (scope smoke), or every run of the cases a --configfile added (scope custom)."""
    if scope == "custom":
        return figure_runs("custom")
    if scope == "smoke":
        runs, solver = smoke_runs(), "openfoam"
    else:
        runs = [
            p for fig in ("fig06", "fig07", "fig08", "fig09", "fig10") for p in figure_runs(fig)
        ]
        solver = scope
    return [p for p in runs if split_run_key(p.split("/")[3])[0] == solver]


def accuracy_inputs(scope):
    """The SPH runs (every scheme) of the accuracy map: the smoke subset's, or Figs 6-10's."""
    runs = smoke_runs() if scope == "smoke" else convergence_inputs("sph")
    return [p for p in runs if split_run_key(Path(p).parts[3])[0] == "sph"]


def accuracy_outputs(scope):
    return [
        f"results/tables/sph_accuracy_{scope}.csv",
        f"results/tables/sph_accuracy_summary_{scope}.csv",
        f"results/figures/sph_accuracy_{scope}.png",
    ]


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
        if selected(p["solver"]) and present([stability_run_path(n)])
    }


def stability_pending():
    out = {
        n: (NOT_RUN if available(p["solver"]) else NOT_AVAILABLE, pending_reason(p["solver"]))
        for n, p in stability_points(config).items()
        if not selected(p["solver"])
    }
    for n, p in stability_points(config).items():
        if selected(p["solver"]) and not present([stability_run_path(n)]):
            why = (
                f"not in results/runs (archived_only): `snakemake {stability_run_path(n)}` runs it"
            )
            out[n] = (NOT_RUN, why)
    return out


def stability_point_settings(w):
    """The regime settings the point runs with (preset's, block's and point's)."""
    cfg, solver, name, _ = stability_config(config, w.point, w.preset)
    return next(iter(cfg["presets"][w.preset][solver].values()))


def particle_method_cases(scope):
    """The cases of one particle-laden figure (scope _figNN) or of all of them (scope '')."""
    return [c for fig in ([scope[1:]] if scope else PARTICLE_FIGURES) for c in figure_cases(fig)]


def particle_method_runs(w):
    """The coupled solvers' runs (cfd_dem, sph_dem and its run keys) of those cases."""
    coupled = ("cfd_dem", "sph_dem")
    return [
        p
        for case in particle_method_cases(w.scope)
        for p in case_runs(case)
        if split_run_key(Path(p).parts[3])[0] in coupled
    ]
