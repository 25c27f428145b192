# Named HSS studies (config: studies): shared HSS runs, one summary and comparison table each.


rule study:
    """Steady-state summary of a study's runs and its table beside the paper's."""
    input:
        runs=study_inputs,
    output:
        nc=f"{RESULTS}/studies/{{study}}/summary.nc",
        csv=f"{RESULTS}/studies/{{study}}/table.csv",
        md=f"{RESULTS}/studies/{{study}}/table.md",
        png=report(f"{RESULTS}/studies/{{study}}/figure.png", category="Studies", caption="../report/study.rst"),
    log:
        f"{LOGS}/studies/{{study}}.log",
    params:
        python=PY,
        config_file=RESOLVED_CONFIG,
    conda:
        "../envs/shearcal.yaml"
    shell:
        "{params.python} -m shearcal study --config {params.config_file} --study {wildcards.study} "
        "--out-nc {output.nc} --out-csv {output.csv} --out-md {output.md} --out-png {output.png} {input.runs} > {log} 2>&1"
