"""The report command passes targets before the list-taking options of Snakemake."""

from reports.build import report_command


def test_targets_come_before_config_options():
    argv = report_command("Snakefile", "smoke", ["extra.yaml"], ["all"], "results/report.html")
    assert argv.index("all") < argv.index("--configfile") < argv.index("--config")
    assert argv[-2:] == ["--config", "preset=smoke"]
    assert argv[argv.index("--report") + 1] == "results/report.html"
