# One-command set-up and use on Debian 12. `make smoke` and `make test` install what is missing
# (Debian packages, the .venv), then run. A set-up machine skips the installs.
VENV     := .venv
PY       := $(VENV)/bin/python
SNAKE    := $(VENV)/bin/snakemake
STAMP    := $(VENV)/.pipebench-installed
CORES    ?= 2

.PHONY: setup system lint smoke test report clean sph-plugin bench-sph bench-sph-pipe sph-cost verify-sph sph-probe archive restore stale report-archive

setup: system $(STAMP) sph-plugin

system:
	@scripts/install-system-packages.sh

$(STAMP): pyproject.toml requirements.lock
	@[ -x $(PY) ] || /usr/bin/python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -c requirements.lock -e .
	@touch $@

# LAMMPS SPH plugin (solver_adapters/lammps/plugin): rebuilt only when its sources change
sph-plugin: $(STAMP)
	@nice -n 10 $(PY) -c "from solver_adapters.lammps.plugin import build; build()" >/dev/null

bench-sph: setup
	nice -n 10 $(PY) scripts/bench_sph.py

bench-sph-pipe: setup
	nice -n 10 $(PY) scripts/bench_sph_pipe.py

.PHONY: plan
plan: $(STAMP)
	$(PY) -m pipebench.plan --preset $(or $(PRESET),paper) --cores $(CORES) --nodes $(or $(NODES),1)

sph-cost: $(STAMP)
	$(PY) scripts/sph_cost.py --preset $(or $(PRESET),default)

# the SPH scheme probe (lammps README, "SPH schemes"): about 60 CPU minutes at these sizes
sph-probe: setup
	nice -n 10 $(PY) scripts/sph_probe.py --scheme paper edac deltaplus --re-dp 2 10 25 --d-dp 10 20 --fraction 0.1 \
		--out results/tables/sph_probe.csv
	$(PY) scripts/sph_probe.py --plot results/tables/sph_probe.csv --out results/tables/sph_probe.csv

verify-sph: setup
	nice -n 10 $(PY) scripts/verify_sph.py

# campaign/{preset}/: finished runs kept in the repository (pipebench/campaign.py); restore takes
# the workflow's configfiles (CONFIGFILES="a.yaml b.yaml") to judge which archived runs are stale
archive: $(STAMP)
	$(PY) -m pipebench.campaign archive --preset $(or $(PRESET),default)

restore: $(STAMP)
	$(PY) -m pipebench.campaign restore --preset $(or $(PRESET),default) $(if $(CONFIGFILES),--configfile $(CONFIGFILES))

# results/ that today's config judges stale; DELETE=1 removes them so that the workflow reruns them
stale: $(STAMP)
	$(PY) -m pipebench.campaign stale --preset $(or $(PRESET),default) $(if $(CONFIGFILES),--configfile $(CONFIGFILES)) $(if $(DELETE),--delete)

# the preset's figures, tables and report from its archive alone (campaign/{preset}/): no solver
# runs, every run the archive lacks a not_run row naming the command that runs it
report-archive: restore
	$(SNAKE) all --config preset=$(or $(PRESET),default) archived_only=True --cores $(CORES)
	$(SNAKE) all --config preset=$(or $(PRESET),default) archived_only=True --cores $(CORES) --report results/report_$(or $(PRESET),default).html

smoke: setup
	$(SNAKE) smoke --config preset=smoke --cores $(CORES)
	$(SNAKE) smoke --config preset=smoke --cores $(CORES) --report results/report.html
	@echo "smoke: results/figures/fig06.png results/tables/fig06.csv results/report.html"

# ruff's rule set and snakefmt's line length are in pyproject.toml, the plugin's C++ style in its
# .clang-format; snakemake --lint exits non-zero on any lint; all run first, in a few seconds
lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/snakefmt --check Snakefile workflows
	$(SNAKE) --lint
	$(VENV)/bin/clang-format --dry-run --Werror solver_adapters/lammps/plugin/*.cpp solver_adapters/lammps/plugin/*.h

# the browser test opens the report the smoke target just built: seconds, no second smoke run
test: setup lint
	$(PY) -m pytest -q -n $(CORES) --dist loadfile --durations=12 -m "not browser and not slow and not smoke_outputs" tests
	$(MAKE) --no-print-directory smoke
	PIPEBENCH_REQUIRE_REPORT=1 $(PY) -m pytest -q -m "browser or smoke_outputs" tests/test_report_browser.py tests/test_stability.py tests/test_schemes.py tests/test_sph_dem_pipe.py

clean:
	rm -rf results .snakemake
