"""Build the Snakemake HTML report for some targets with the same config as the running workflow."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path


def report_command(snakefile, preset, configfiles, targets, output):
    # targets first: --configfile and --config take every word after them
    argv = [sys.executable, "-m", "snakemake", "--snakefile", str(snakefile), *targets,
            "--nolock", "--report", str(output)]
    if configfiles:
        argv += ["--configfile", *map(str, configfiles)]
    return argv + ["--config", f"preset={preset}"]


def build_report(workflow, config, targets, output):
    """Run `snakemake --report` as a subprocess (a report cannot be built from inside a job)."""
    argv = report_command(workflow.main_snakefile, config.get("preset", "default"),
                          list(workflow.overwrite_configfiles or []), targets, output)
    done = subprocess.run(argv, cwd=Path(workflow.main_snakefile).parent, capture_output=True,
                          text=True)
    if done.returncode != 0 or not Path(output).exists():
        raise RuntimeError(f"snakemake --report failed ({done.returncode}):\n{done.stderr[-3000:]}")
