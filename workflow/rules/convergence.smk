# The speed/accuracy trade: error of mu* per knob against cost, and the cheapest safe settings.


# a checkpoint: studies with settings: recommended learn their runs from its recommended.yaml
checkpoint convergence:
    """Trade figure (one panel per knob), knob table and recommended.yaml from the knob studies."""
    input:
        unpack(convergence_inputs),
    output:
        yaml=f"{RESULTS}/convergence/recommended.yaml",
        csv=f"{RESULTS}/convergence/trade.csv",
        run_length=f"{RESULTS}/convergence/run_length.csv",
        png=report(f"{RESULTS}/convergence/trade.png", category="Convergence", caption="../report/trade.rst"),
    log:
        f"{LOGS}/convergence/convergence.log",
    params:
        python=PY,
        config_file=RESOLVED_CONFIG,
        summaries=lambda w, input: " ".join(f"{k}={v}" for k, v in input.items()),
    conda:
        "../envs/shearcal.yaml"
    shell:
        "{params.python} -m shearcal convergence --config {params.config_file} --out-yaml {output.yaml} "
        "--out-csv {output.csv} --out-png {output.png} {params.summaries} > {log} 2>&1"
