# shearcal: the two README commands.
#   make all    set up (venv, pinned packages, LAMMPS plugin) and run the default profile
#   make test   set up and run the test suite (what CI runs)
# Everything a fresh machine needs is installed from PyPI into .venv; nothing is done by hand.

PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.shearcal-installed
PLUGIN := $(VENV)/lib/shearcal/shearcal_granular.so
CORES  ?= 2

.PHONY: setup all test smoke lint snapshots clean-results

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e .
	touch $@

$(PLUGIN): $(STAMP) $(wildcard src/lammps_plugins/*.cpp src/lammps_plugins/*.h) src/lammps_plugins/Makefile
	$(PY) -m shearcal install-plugin

setup: $(STAMP) $(PLUGIN)

all: setup
	$(VENV)/bin/snakemake --cores $(CORES) all

test: setup
	$(VENV)/bin/pytest

smoke: setup
	$(VENV)/bin/snakemake --cores $(CORES) all --configfile config/smoke.yaml

# docs/measured/<profile>_*: the report.snapshot_files of results/<profile>/, stamped (rule snapshots);
# builds whatever is missing first. PROFILE_ARGS: e.g. --configfile config/smoke.yaml
snapshots: setup
	$(VENV)/bin/snakemake --cores $(CORES) snapshots --forcerun snapshots $(PROFILE_ARGS)

lint: setup
	$(VENV)/bin/snakemake --lint

clean-results:
	rm -rf results logs benchmarks
