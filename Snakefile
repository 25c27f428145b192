# shearcal: calibrate DEM friction against shear-cell experiments (Angus et al. 2020).
#   snakemake --cores 2 all                                           default profile
#   snakemake --cores 2 all --configfile config/smoke.yaml            smoke overlay (CI-sized)
#   snakemake --profile config/profiles/slurm all --configfile config/paper.yaml   cluster
# Put targets BEFORE --configfile: it takes every word after it as a config file.
# Stage targets: hss_runs, studies, trade, benchmarks, calibrate, sweep, networks, ft4, wall_friction, shear_test, report (and all);
# not in all: snapshots (docs/measured/: make snapshots), replicas (a run's SE against its replicas' scatter).
# docs/architecture.md has the map.
import os
import sys

from shearcal.hss.render import HSS_STAGES
from shearcal.ft4.render import FT4_STAGES
from shearcal.ft4.naming import FT4_RUN_SOURCES, FT4_RUN_WILDCARD, consolidations_by_name, ft4_runs_by_name, wall_friction_runs
from shearcal.calibration.runs import run_for_name as calibration_run_for_name
from shearcal.benchmark.engines import benchmark_cores
from shearcal.core.scaleout import mpi_launcher_prefix
from shearcal.core.atomic import netcdf_files
from shearcal.ft4.setup import ft4_job_size
from shearcal.hss.setup import hss_job_size
from shearcal.core.config import (RUN_NAME_WILDCARD, find_hss_run, hss_run_name, hss_runs_by_name, read_yaml, sweep_runs,
                                  recommended_settings, resolve_hss_run, study_run_names, uses_recommended)
from shearcal.core.config import network_runs
from shearcal.shear_test import plan as shear_test_plan
from shearcal.shear_test.point import STAGES as shear_test_point_stages
from shearcal.report.stage import FIGURES as REPORT_FIGURES, TABLES as REPORT_TABLES
from shearcal.workflow_support import (as_json, benchmark_settings, calibration_data_files, calibration_settings_of,
                                       config_hash, convergence_settings, network_analysis_settings, network_settings,
                                       BENCHMARK_FILES, benchmark_dir, cost_settings, report_inputs, report_settings,
                                       ft4_cell_size_settings, ft4_consolidation_of, ft4_consolidation_settings, ft4_hss_runs, ft4_settings, snapshot_selection, ft4_table_settings, hss_settings, load_workflow_config, study_settings, replicas_settings, replica_run_names, unreadable_outputs, unreadable_outputs_message, forced_files, source_path,
                                       wall_friction_settings, wall_friction_uses_calibration, calibration_locus_settings)

# The base of every profile; overlays (--configfile) and --config are layered on it in
# Snakemake's order by load_workflow_config, which reads and validates them itself.
configfile: source_path(workflow, "config/config.yaml")


report: "workflow/report/workflow.rst"


envvars:
    "PATH",


CFG = load_workflow_config(workflow)
# The interpreter running Snakemake (the project venv) runs the rules' `python` too.
os.environ["PATH"] = os.pathsep.join([os.path.dirname(sys.executable), os.environ.get("PATH", "")])
# Each profile writes its own tree, so smoke, default, paper and a user's results never mix.
PROFILE = CFG["profile"]
RESULTS = f"results/{PROFILE}"
LOGS = f"logs/{PROFILE}"
BENCH = benchmark_dir(CFG)
# How LAMMPS jobs start their ranks: 'local' (the wheel's mpiexec) or e.g. 'srun --mpi=pmi2'
# (runner.launcher; the SLURM profile sets it). A resource, not a param: it reruns nothing.
MPI_LAUNCHER = mpi_launcher_prefix(CFG)
# The runs listed under hss.runs (studies add theirs through their own tables).
HSS_RUN_LIST_ORDERED = [hss_run_name(resolve_hss_run(CFG, i)) for i in range(len(CFG["hss"]["runs"]))]
HSS_RUN_LIST = sorted(set(HSS_RUN_LIST_ORDERED))
# The runs whose contact network is dumped (networks.runs; each a run of the config)
NETWORK_RUNS = sorted({hss_run_name(r) for r in network_runs(CFG)})
# the FT4 cell runs (ft4.runs), by name
FT4_RUNS = sorted(ft4_runs_by_name(CFG))
# what rule snapshots copies (report.snapshot_files, or report.snapshot_only of them)
SNAPSHOTS = snapshot_selection(CFG)
REPORT_TABLE_NUMBERS = sorted(REPORT_TABLES)
REPORT_FIGURE_NUMBERS = sorted(REPORT_FIGURES)

# An existing output that cannot be read (truncated, corrupt) would never be remade by
# Snakemake, which only sees that it exists: say so, with the fix, before anything runs.
# Every netCDF output is checked (a header check: an open, no data read, so each parse stays cheap).
# A file named in --forcerun is being remade: the way out the message gives (Snakemake's DAG
# settings are not set yet while the Snakefile is parsed, so it is read from the command line).
# A job's own parse (SLURM, a subprocess) checks nothing: the main process did, before it ran.
if workflow.is_main_process:
    _BAD = [f for f in unreadable_outputs(netcdf_files(RESULTS)) if os.path.normpath(f) not in forced_files(sys.argv)]
    if _BAD:
        raise SystemExit(unreadable_outputs_message(_BAD))

wildcard_constraints:
    run=RUN_NAME_WILDCARD,
    ft4run=FT4_RUN_WILDCARD,
    ft4bed=r"[a-z0-9]+-(paper|instrument)_sigma[^/]+",
    study=r"[A-Za-z0-9_]+",
    k=r"[0-9]+",


include: "workflow/rules/common.smk"
include: "workflow/rules/hss.smk"
include: "workflow/rules/benchmark.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/convergence.smk"
include: "workflow/rules/calibration.smk"
include: "workflow/rules/networks.smk"
include: "workflow/rules/ft4.smk"
include: "workflow/rules/wall_friction.smk"
include: "workflow/rules/replicas.smk"
include: "workflow/rules/shear_test.smk"
include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        rules.hss_runs.input,
        # a figure of every run, studies' runs included
        expand(f"{RESULTS}/hss/{{run}}/timeseries.png", run=sorted(hss_runs_by_name(CFG))),
        recommended_run_figures,
        rules.benchmarks.input,
        rules.studies.input,
        rules.trade.input,
        rules.calibrate.input,
        [f"{RESULTS}/calibration/numerics_check.md"] if CFG["convergence"]["knobs"] else [],
        [f"{RESULTS}/calibration/coverage.md"] if CFG["calibration"]["coverage"] else [],
        rules.sweep.output,
        rules.ft4.input,
        rules.wall_friction.input,
        rules.shear_test.input,
        # the reproduction report (its inputs: every stage of this profile's plan, networks included)
        rules.reproduction_report.output,
        rules.cost_ledger.output,
        # a figure of every run the calibration's design proposed
        lambda w: [p.replace("run.nc", "timeseries.png") for p in final_runs(w) + e_report_runs(w) + verification_runs(w)],
