# shearcal: calibrate DEM friction against shear-cell experiments (Angus et al. 2020).
#   snakemake --cores 2 all                                   default profile (config/config.yaml)
#   snakemake --cores 2 all --configfile config/smoke.yaml    CI-sized smoke profile
#   snakemake --profile config/profiles/slurm all --configfile config/paper.yaml   cluster
import sys

from shearcal.core.config import (RUN_NAME_WILDCARD, find_hss_run, hss_run_name, recommended_settings, resolve_hss_run,
                             study_run_names, uses_recommended)
from shearcal.workflow_support import load_workflow_config, write_resolved_config

# The interpreter running Snakemake (the project venv) runs the rules too.
PY = sys.executable

configfile: "config/config.yaml"


CONFIG_FILE, CFG, HSS_RUNS = load_workflow_config(workflow)
# Each profile writes its own tree, so smoke, default and paper results never mix.
PROFILE = CFG["profile"]
RESULTS = f"results/{PROFILE}"
LOGS = f"logs/{PROFILE}"
BENCH = f"benchmarks/{PROFILE}"
RESOLVED_CONFIG = write_resolved_config(CFG, f"{RESULTS}/config.resolved.yaml")
# The runs listed under hss.runs (studies add theirs through their own tables).
HSS_RUN_LIST_ORDERED = [hss_run_name(resolve_hss_run(CFG, i)) for i in range(len(CFG["hss"]["runs"]))]
HSS_RUN_LIST = sorted(set(HSS_RUN_LIST_ORDERED))

wildcard_constraints:
    run=RUN_NAME_WILDCARD,
    study=r"[A-Za-z0-9_]+",


include: "workflow/rules/common.smk"
include: "workflow/rules/hss.smk"
include: "workflow/rules/benchmark.smk"
include: "workflow/rules/studies.smk"
include: "workflow/rules/convergence.smk"


rule all:
    default_target: True
    input:
        f"{RESULTS}/hss/summary.nc",
        expand(f"{RESULTS}/hss/{{run}}/timeseries.png", run=sorted(HSS_RUNS)),
        recommended_run_figures,
        f"{RESULTS}/benchmark/engines.csv",
        f"{RESULTS}/benchmark/engines.md",
        expand(f"{RESULTS}/studies/{{study}}/{{file}}", study=sorted(CFG["studies"]), file=["table.md", "figure.png"]),
        [f"{RESULTS}/convergence/recommended.yaml"] if CFG["convergence"]["knobs"] else [],
