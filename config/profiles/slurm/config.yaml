# snakemake --profile config/profiles/slurm all --configfile config/paper.yaml
# snakemake-executor-plugin-slurm (pinned, installed by `make setup`); README "Running on your
# own SLURM cluster". Set your partition (and account, QoS) below or on the command line, e.g.
#   --default-resources slurm_partition=compute slurm_account=myproj   --slurm-qos normal
executor: slurm
jobs: 100
rerun-incomplete: true
keep-going: true
latency-wait: 60
# HSS jobs: MPI jobs sized from each run (workflow/rules/hss.smk, config cluster:), LAMMPS
# started as `srun --mpi=pmi2 -n <tasks>`. A --config on the command line replaces this list:
# repeat 'runner={launcher: srun}' in it.
config:
  - "runner={launcher: srun}"
default-resources:
  slurm_partition: "compute"
  runtime: 60
  mem_mb_per_cpu: 2000
# A job killed by the scheduler (scancel, preemption, its runtime) resumes from its restart files
# (results/<profile>/hss/<run>/work/) when resubmitted: rerun the command, or let SLURM requeue
# it (slurm-requeue: true) where the site allows.
