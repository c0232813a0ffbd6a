# PipeBench: regenerate the figures of Yang et al. 2024 (Figs 6-13, Table 3) from real solver runs.
#   snakemake fig06 --cores 2                       one figure, default preset
#   snakemake smoke --config preset=smoke --cores 2 the CI subset
#   snakemake custom --configfile extra.yaml        cases added by a file of `cases:` entries
import os
import sys

sys.path.insert(0, workflow.basedir)

from snakemake.exceptions import WorkflowError

from pipebench.config import ConfigError, results_dir_errors, validate_config
from pipebench.runner import die_with_workflow, kill_children_on
from snakemake.utils import validate

# a `run:` job runs in a child `snakemake --mode subprocess` under a shell: it ends with that
# shell or with the workflow above it (even SIGKILLed), so that a stopped workflow leaves no job
# (and so no solver) behind
if workflow.subprocess_exec:
    die_with_workflow()


onstart:
    # SIGTERM and SIGINT end the running local jobs at once instead of waiting for them to finish
    if workflow.local_exec:
        kill_children_on()


# absolute, so that --directory elsewhere still finds the built-in case matrix
configfile: os.path.join(workflow.basedir, "workflows", "config", "config.yaml")


# the report's first page: Paper vs PipeBench (rule paper_comparison, workflows/report.smk)
report: "workflows/report/workflow.rst"


try:
    validate_config(config)
except ConfigError as err:
    raise WorkflowError(str(err))
if results_dir_errors():
    raise WorkflowError("\n".join(results_dir_errors()))
validate(config, "workflows/schema/config.schema.yaml")


# every rule's {preset} is one the config defines (the schema names smoke, default and paper)
wildcard_constraints:
    preset="|".join(config["presets"]),


include: "workflows/common.smk"
include: "workflows/run.smk"
include: "workflows/analysis.smk"
include: "workflows/report.smk"
include: "workflows/dem.smk"
include: "workflows/stability.smk"


rule all:
    input:
        expand("results/figures/{fig}.png", fig=FIGURES),
        "results/tables/table3.csv",
        "results/tables/convergence_openfoam.csv",
        "results/tables/convergence_sph.csv",
        "results/tables/mesh_agreement_openfoam.csv",
        "results/tables/dem_contact.csv",
        "results/tables/paper_vs_pipebench_all.csv",
        "results/tables/stability.csv",
        "results/figures/stability.png",
        "results/tables/particle_methods.csv",
        accuracy_outputs("all"),
        cost_outputs("all"),
        scene_pictures("all"),


rule smoke:
    input:
        smoke_outputs(),
        "results/tables/stability.csv",
        "results/figures/stability.png",
        cost_outputs("smoke"),
        scene_pictures("smoke"),
