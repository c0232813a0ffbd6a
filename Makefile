# One-command set-up and use on Debian 12. `make smoke` and `make test` install what is missing
# (Debian packages, the .venv), then run. A set-up machine skips the installs.
VENV     := .venv
PY       := $(VENV)/bin/python
SNAKE    := $(VENV)/bin/snakemake
STAMP    := $(VENV)/.pipebench-installed
CORES    ?= 2

.PHONY: setup system smoke test report clean

setup: system $(STAMP)

system:
	@scripts/install-system-packages.sh

$(STAMP): pyproject.toml requirements.lock
	@[ -x $(PY) ] || /usr/bin/python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -c requirements.lock -e .
	@touch $@

smoke: setup
	$(SNAKE) smoke --config preset=smoke --cores $(CORES)
	$(SNAKE) smoke --config preset=smoke --cores $(CORES) --report results/report.html
	@echo "smoke: results/figures/fig06.png results/tables/fig06.csv results/report.html"

test: setup
	$(PY) -m pytest -q tests
	$(MAKE) --no-print-directory smoke

clean:
	rm -rf results .snakemake
