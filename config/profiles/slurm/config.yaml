# snakemake --profile config/profiles/slurm all --configfile config/paper.yaml
# Needs snakemake-executor-plugin-slurm (installed by `make setup`). Adjust partition/account.
executor: slurm
jobs: 100
rerun-incomplete: true
keep-going: true
latency-wait: 60
default-resources:
  slurm_partition: "compute"
  runtime: 1440
  mem_mb_per_cpu: 2000
set-resources:
  hss:
    tasks: 28
    cpus_per_task: 1
