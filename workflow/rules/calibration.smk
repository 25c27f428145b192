# Calibration of (mu, mu_r) against the shear cell (paper section 5.2, Fig. 7), beyond the paper:
# a Gaussian-process emulator, a posterior with its uncertainty budget, and a sequential design.
# Stage targets: calibrate (the sequential design; never waits for the convergence studies) and
# sweep (the full grid, Fig. 7, and its own calibration as the design's reference).

checkpoint calibration_iteration:
    """One iteration of the sequential design: the space-filling start, or the emulator fitted
    to every run so far, and a stop or the next batch of runs (a file: rerunning resumes)."""
    message:
        "calibration: design iteration {wildcards.k}"
    input:
        runs=iteration_runs,
    output:
        yaml=f"{CAL}/iterations/{{k}}.yaml",
    log:
        f"{LOGS}/calibration/iteration_{{k}}.log",
    params:
        settings=calibration_settings(),
    shell:
        "python -m shearcal calibration-iteration --settings {params.settings:q} --iteration {wildcards.k} "
        "--out {output.yaml} {input.runs} > {log} 2>&1"


rule calibration:
    """The calibrated mu_r with its budget, Fig. 7 and the (mu, mu_r) map from the design's runs."""
    message:
        "calibration: posterior, budget and figures"
    input:
        iterations=lambda w: final_iterations(),
        runs=final_runs,
    output:
        nc=f"{CAL}/calibration.nc",
        md=f"{CAL}/calibration.md",
        fig7=report(f"{CAL}/figure7.png", category="Calibration", caption="../report/figure7.rst"),
        map=report(f"{CAL}/map.png", category="Calibration", caption="../report/calibration_map.rst"),
    log:
        f"{LOGS}/calibration/calibration.log",
    params:
        settings=calibration_settings(),
        iterations=lambda w, input: " ".join(f"--iteration-file {p}" for p in input.iterations),
    shell:
        "python -m shearcal calibration --settings {params.settings:q} {params.iterations} --out-nc {output.nc} "
        "--out-md {output.md} --out-fig7 {output.fig7} --out-map {output.map} {input.runs} > {log} 2>&1"


rule sweep:
    """The (mu, mu_r) grid: sweep.nc on (mu, mu_r), its table beside the paper's Table 7, Fig. 7."""
    message:
        "sweep: the (mu, mu_r) grid"
    input:
        runs=expand(f"{RESULTS}/hss/{{run}}/run.nc", run=sorted({hss_run_name(r) for r in sweep_runs(CFG)})),
    output:
        nc=f"{RESULTS}/sweep/sweep.nc",
        md=f"{RESULTS}/sweep/sweep.md",
        fig7=report(f"{RESULTS}/sweep/figure7.png", category="Calibration", caption="../report/sweep_figure7.rst"),
    log:
        f"{LOGS}/sweep/sweep.log",
    params:
        settings=calibration_settings(),
    shell:
        "python -m shearcal sweep --settings {params.settings:q} --out-nc {output.nc} --out-md {output.md} "
        "--out-fig7 {output.fig7} {input.runs} > {log} 2>&1"


rule calibrate:
    """Stage target: the calibrated pair of the configured material."""
    input:
        rules.calibration.output,
