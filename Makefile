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

.PHONY: setup all test test-slurm-faults smoke lint snapshots html-report clean-results slurm-deps

$(STAMP): pyproject.toml
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	@echo "setup: installing shearcal and its pinned packages into $(VENV) (LAMMPS, MPICH, Snakemake, ...: a few minutes on a fresh machine)"
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

$(PLUGIN): $(STAMP) $(wildcard src/lammps_plugins/*.cpp src/lammps_plugins/*.h) src/lammps_plugins/Makefile
	@echo "setup: building the LAMMPS plugin (granular/paper) against the lammps wheel's headers"
	$(PY) -m shearcal install-plugin

setup: $(STAMP) $(PLUGIN)

all: setup
	$(VENV)/bin/snakemake --cores $(CORES) all

# Debian's SLURM and MUNGE for the live-cluster test (tests/test_slurm_cluster.py): installed
# only when slurmctld is missing; an apt failure stops `make test` with its message.
# SHEARCAL_SKIP_SLURM=1 skips both the install and the test (explicitly, never silently).
slurm-deps:
	@if [ "$${SHEARCAL_SKIP_SLURM:-0}" = 1 ]; then \
	  echo "slurm-deps: SHEARCAL_SKIP_SLURM=1, not installing slurm-wlm/munge"; \
	elif command -v slurmctld >/dev/null && command -v munged >/dev/null; then :; \
	else \
	  echo "slurm-deps: installing Debian's slurm-wlm and munge (apt-get)"; \
	  export DEBIAN_FRONTEND=noninteractive; \
	  { apt-get update -qq && apt-get install -y -qq --no-install-recommends slurm-wlm munge; } || \
	  { echo "slurm-deps: apt-get install slurm-wlm munge FAILED: the SLURM test cannot run" \
	         "(set SHEARCAL_SKIP_SLURM=1 to skip it explicitly)" >&2; exit 1; }; \
	fi

# two workers: the smoke DAG's tests on one, the rest beside them (tests/conftest.py groups them)
TEST_WORKERS ?= 2
test: setup slurm-deps
	$(VENV)/bin/ruff check src tests
	$(VENV)/bin/pytest -n $(TEST_WORKERS) --dist loadgroup --durations=15

# the scancel-and-resubmit test on the one-host cluster alone (make test runs it too)
test-slurm-faults: setup slurm-deps
	$(VENV)/bin/pytest -m slurm_faults tests/test_slurm_cluster.py

smoke: setup
	$(VENV)/bin/snakemake --cores $(CORES) all --configfile config/smoke.yaml

# docs/measured/<profile>_*: the report.snapshot_files of results/<profile>/, stamped (rule snapshots);
# builds whatever is missing first. PROFILE_ARGS: e.g. --configfile config/smoke.yaml;
# ONLY="table6.md table8.md": just those (the stages that have run); the
# manifest keeps the other copies' lines while their files exist
comma := ,
snapshots: setup
	$(VENV)/bin/snakemake --cores $(CORES) snapshots --forcerun snapshots $(PROFILE_ARGS) \
	  $(if $(ONLY),--config 'report={snapshot_only: [$(subst $() ,$(comma) ,$(strip $(ONLY)))]}')

lint: setup
	$(VENV)/bin/snakemake --lint

clean-results:
	rm -rf results logs benchmarks

# Snakemake's HTML report of a profile's results (every figure with its caption, the runs'
# provenance): after `make all`; PROFILE_ARGS as for snapshots, HTML: where it goes
HTML ?= results/default/report/report.html
html-report: setup
	$(VENV)/bin/snakemake --report $(HTML) $(PROFILE_ARGS)
