# Homogeneous simple shear (paper section 4.1): one LAMMPS run per physics point, then a summary.
import json


rule hss:
    """One HSS run: compress, shear at constant mean pressure, record run.nc with its status."""
    input:
        template="lammps_inputs/hss.in",
    output:
        nc=f"{RESULTS}/hss/{{run}}/run.nc",
    log:
        f"{LOGS}/hss/{{run}}.log",
    benchmark:
        f"{BENCH}/hss/{{run}}.tsv"
    # The config file is not an input: editing one run must not rerun the others; the run's
    # physics (params.physics) decides. RESOLVED_CONFIG's path is fixed per profile.
    params:
        python=PY,
        config_file=RESOLVED_CONFIG,
        # The run's full physics: changing any of it reruns this run only.
        physics=lambda w: json.dumps(
            {"run": hss_run_of(w.run), "material": CFG["material"], "contact": CFG["contact"]}, sort_keys=True
        ),
        lammps_log=lambda w: f"{LOGS}/hss/{w.run}.lammps.log",
    conda:
        "../envs/shearcal.yaml"
    threads: CFG["runner"]["mpi_ranks"]
    resources:
        mem_mb=lambda w: 500 + hss_run_of(w.run)["particles"] // 4,
        runtime=lambda w: 60 * 24,
    shell:
        "{params.python} -m shearcal hss --config {params.config_file} --run {wildcards.run} "
        "--out {output.nc} --log {params.lammps_log} --ranks {threads} > {log} 2>&1"


rule hss_figure:
    """Time series of one run: mu*, pressure hold, phi, C against strain, steady window marked."""
    input:
        nc=f"{RESULTS}/hss/{{run}}/run.nc",
    output:
        png=report(f"{RESULTS}/hss/{{run}}/timeseries.png", category="HSS runs", caption="../report/hss_run.rst"),
    log:
        f"{LOGS}/hss/{{run}}.figure.log",
    params:
        python=PY,
    conda:
        "../envs/shearcal.yaml"
    shell:
        "{params.python} -m shearcal plot-hss {input.nc} {output.png} > {log} 2>&1"


rule hss_summary:
    """Steady-state mean, standard error and +- of every configured HSS run."""
    input:
        runs=expand(f"{RESULTS}/hss/{{run}}/run.nc", run=sorted(HSS_RUN_LIST)),
    output:
        nc=f"{RESULTS}/hss/summary.nc",
        md=f"{RESULTS}/hss/summary.md",
    log:
        f"{LOGS}/hss/summary.log",
    params:
        python=PY,
    conda:
        "../envs/shearcal.yaml"
    shell:
        "{params.python} -m shearcal summary --out {output.nc} --out-md {output.md} {input.runs} > {log} 2>&1"
