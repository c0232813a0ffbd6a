"""The smoke report in a real browser (Debian's headless chromium): its first page is the Paper
vs PipeBench table, every figure and table the smoke workflow writes is in it, and no image is
broken. Runs after `make smoke` built results/report.html (`make test` does that, then this);
the screenshot of the first page goes to results/report-screenshot.png."""

import html
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest

from conftest import ROOT

pytestmark = pytest.mark.browser

RESULTS = Path(os.environ.get("PIPEBENCH_RESULTS", ROOT / "results"))  # where smoke wrote
REPORT = RESULTS / "report.html"
SCREENSHOT = RESULTS / "report-screenshot.png"
CHROMIUM = ["chromium", "--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync",
            "--window-size=1400,1000"]
# appended to a copy of the report, at the end of its body: puts every embedded image into the
# page (images in the document hold back the load event), and on load writes what the browser
# made of each result, and the first page's table, into the DOM, where --dump-dom reads it
CHECK = """<script>
const checked = {};
for (const [path, entry] of Object.entries(results)) {
  if (entry.mime_type.startsWith("image/")) {
    const img = document.createElement("img");
    img.src = entry.data_uri;
    img.style.display = "none";
    document.body.appendChild(img);
    checked[path] = img;
  }
}
window.addEventListener("load", () => {
  const out = {results: {}, rows: [], verdicts: []};
  for (const [path, entry] of Object.entries(results)) {
    if (checked[path]) {
      out.results[path] = {width: checked[path].naturalWidth, complete: checked[path].complete};
    } else {
      const text = atob(entry.data_uri.slice(entry.data_uri.indexOf("base64,") + 7));
      out.results[path] = {length: text.length, header: text.split("\\n")[0]};
    }
  }
  for (const tr of document.querySelectorAll("table tr")) {
    out.rows.push(Array.from(tr.children, c => c.textContent.trim()));
  }
  out.verdicts = Array.from(document.querySelectorAll("span[class^='v-']"), s => s.className);
  const pre = document.createElement("pre");
  pre.id = "pipebench-check";
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
});
</script>"""


def chromium(*args, cwd):
    profile = tempfile.mkdtemp(prefix="chromium-profile-")
    try:
        done = subprocess.run([*CHROMIUM, f"--user-data-dir={profile}", *args],
                              capture_output=True, text=True, timeout=120, cwd=cwd)
    finally:
        shutil.rmtree(profile, ignore_errors=True)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def smoke_report_files():
    """Figures (png) and tables (csv) the smoke target writes: every job of its DAG."""
    done = subprocess.run([sys.executable, "-m", "snakemake", "smoke", "--config", "preset=smoke",
                           "--dry-run", "--forceall", "--nolock", "--snakefile",
                           str(ROOT / "Snakefile"), "--directory", str(RESULTS.parent)],
                          capture_output=True, text=True, cwd=RESULTS.parent)
    assert done.returncode == 0, done.stderr[-2000:]
    outputs = set()
    for line in done.stdout.splitlines():
        if line.strip().startswith("output:"):
            outputs.update(p.strip() for p in line.split(":", 1)[1].split(","))
    return sorted(p for p in outputs if re.match(r"results/(figures/.*\.png|tables/.*\.csv)$", p))


@pytest.fixture(scope="module")
def rendered(tmp_path_factory):
    if shutil.which("chromium") is None:
        pytest.fail("chromium is missing: scripts/install-system-packages.sh installs it")
    if not REPORT.exists():
        if os.environ.get("PIPEBENCH_REQUIRE_REPORT"):
            pytest.fail(f"{REPORT} is missing: the smoke target builds it")
        pytest.skip(f"{REPORT} not built (make smoke)")
    chromium(f"--screenshot={SCREENSHOT}", REPORT.as_uri(), cwd=tmp_path_factory.mktemp("shot"))
    checked = tmp_path_factory.mktemp("dom") / "report-check.html"
    head, body_end, tail = REPORT.read_text().rpartition("</body>")  # the page's own, the last
    checked.write_text(head + CHECK + body_end + tail)
    dom = chromium("--virtual-time-budget=20000", "--dump-dom", checked.as_uri(), cwd=checked.parent)
    found = re.search(r'<pre id="pipebench-check">(.*?)</pre>', dom, re.S)
    assert found, "the check script left no result in the DOM"
    return json.loads(html.unescape(found.group(1)))


def test_screenshot_of_the_first_page(rendered):
    assert SCREENSHOT.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert SCREENSHOT.stat().st_size > 20_000


def test_every_figure_and_table_is_in_the_report_and_no_image_is_broken(rendered):
    expected = smoke_report_files()
    assert "results/tables/paper_vs_pipebench_smoke.csv" in expected and len(expected) >= 10
    missing = [p for p in expected if p not in rendered["results"]]
    assert missing == []
    for path in expected:
        got = rendered["results"][path]
        if path.endswith(".png"):
            assert got["width"] > 100, (path, got)
        else:
            assert got["length"] > len(got["header"]) and "," in got["header"], (path, got)


def test_first_page_is_the_paper_comparison_table(rendered):
    header = rendered["rows"][0]
    assert header[:3] == ["figure", "method", "paper"] and header[-1] == "verdict"
    methods = {(r[0], r[1]) for r in rendered["rows"][1:]}
    # an SPH method names its scheme: the smoke runs edac and the paper's WCSPH for Fig 6
    assert {("fig06", "CFD"), ("fig06", "SPH (edac)"), ("fig06", "SPH (paper)"),
            ("fig11", "CFD-DEM"), ("fig12", "SPH-DEM (paper)")} <= methods
    assert len(rendered["verdicts"]) == len(rendered["rows"]) - 1  # every verdict coloured
