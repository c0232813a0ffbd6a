"""The report command builds a real Snakemake report, with the targets before the list-taking
options (--configfile and --config take every word after them)."""

import subprocess
import sys

from reports.build import report_command

SNAKEFILE = '''
rule all:
    input: "results/tables/t.csv"

rule table:
    output: report("results/tables/t.csv", category="Tables", labels={"table": "t"})
    params: preset=config["preset"]
    shell: "printf 'preset,value\\\\n{params.preset},42\\\\n' > {output}"
'''


def test_report_command_builds_a_report_of_the_targets(tmp_path):
    (tmp_path / "Snakefile").write_text(SNAKEFILE)
    (tmp_path / "extra.yaml").write_text("note: from a configfile\n")
    made = subprocess.run([sys.executable, "-m", "snakemake", "--cores", "1", "all", "--config",
                           "preset=smoke"], cwd=tmp_path, capture_output=True, text=True)
    assert made.returncode == 0, made.stderr[-2000:]
    argv = report_command(tmp_path / "Snakefile", "smoke", ["extra.yaml"], ["all"], "report.html")
    done = subprocess.run(argv, cwd=tmp_path, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    html = (tmp_path / "report.html").read_text()
    assert "t.csv" in html and len(html) > 10000
    assert (tmp_path / "results/tables/t.csv").read_text() == "preset,value\nsmoke,42\n"
