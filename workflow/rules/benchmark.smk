# Speed of the HSS shear stage per contact engine and parallel layout (MPI ranks x OpenMP threads).
# The rule takes every core so that nothing else runs beside it: timings are quotable.


rule benchmark_engines:
    """atom-steps/s of native pair granular vs the granular/paper plugin, 1/2 ranks, OpenMP;
    strain and repeats from the config's benchmark section."""
    input:
        template="lammps_inputs/hss.in",
    output:
        csv=f"{RESULTS}/benchmark/engines.csv",
        md=f"{RESULTS}/benchmark/engines.md",
    log:
        f"{LOGS}/benchmark/engines.log",
    benchmark:
        f"{BENCH}/benchmark/engines.tsv"
    params:
        python=PY,
        config_file=RESOLVED_CONFIG,
    threads: 256  # capped by Snakemake at --cores: the benchmark runs alone
    priority: 10
    resources:
        mem_mb=2000,
        runtime=60,
    conda:
        "../envs/shearcal.yaml"
    shell:
        "{params.python} -m shearcal benchmark --config {params.config_file} --out {output.csv} "
        "--out-md {output.md} > {log} 2>&1"
