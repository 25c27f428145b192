# shearcal: calibrate DEM friction against shear-cell experiments (Angus et al. 2020).
#   snakemake --cores 2 all                                   default profile (config/config.yaml)
#   snakemake --cores 2 all --configfile config/smoke.yaml    CI-sized smoke profile
#   snakemake --profile config/profiles/slurm all --configfile config/paper.yaml   cluster
import sys

from shearcal.workflow_support import load_workflow_config

# The interpreter running Snakemake (the project venv) runs the rules too.
PY = sys.executable

configfile: "config/config.yaml"


CONFIG_FILE, CFG, HSS_RUNS = load_workflow_config(workflow)

wildcard_constraints:
    run=r"mu[0-9.]+(?:e-?[0-9]+)?_mur[0-9.]+(?:e-?[0-9]+)?_E[0-9.]+(?:e-?[0-9]+)?_N[0-9]+_I[0-9.]+(?:e-?[0-9]+)?",


include: "workflow/rules/hss.smk"


rule all:
    default_target: True
    input:
        "results/hss/summary.nc",
