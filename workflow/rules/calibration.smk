# Calibration of (mu, mu_r) against the shear cell (paper section 5.2, Fig. 7), beyond the paper:
# a Gaussian-process emulator, a posterior with its uncertainty budget, and a sequential design.
# Stage targets: calibrate (the sequential design; never waits for the convergence studies) and
# sweep (the full grid, Fig. 7, and its own calibration as the design's reference).

# seconds to minutes of post-processing: never a cluster job
localrules:
    calibration_iteration,
    calibration,
    sweep,
    calibrate,
    calibration_numerics_check,
    calibration_e_design,
    calibration_e_report,
    calibration_verification_design,
    calibration_verification,


checkpoint calibration_iteration:
    """One iteration of the sequential design: the space-filling start, or the emulator fitted
    to every run so far, and a stop or the next batch of runs (a file: rerunning resumes)."""
    message:
        "calibration: design iteration {wildcards.k}"
    input:
        runs=iteration_runs,
        data=calibration_data_files(CFG),
    output:
        yaml=f"{CAL}/iterations/{{k}}.yaml",
    log:
        f"{LOGS}/calibration/iteration_{{k}}.log",
    params:
        settings=calibration_settings("iteration"),
    shell:
        "exec python -m shearcal calibration-iteration --settings {params.settings:q} --iteration {wildcards.k} "
        "--out {output.yaml} {input.runs} > {log} 2>&1"


rule calibration:
    """The calibrated mu_r with its budget, Fig. 7 and the (mu, mu_r) map from the design's runs."""
    message:
        "calibration: posterior, budget and figures"
    input:
        iterations=lambda w: final_iterations(),
        runs=final_runs,
        data=calibration_data_files(CFG),
    output:
        nc=f"{CAL}/calibration.nc",
        md=f"{CAL}/calibration.md",
        fig7=report(f"{CAL}/figure7.png", category="Calibration", caption="../report/figure7.rst"),
        map=report(f"{CAL}/map.png", category="Calibration", caption="../report/calibration_map.rst"),
    log:
        f"{LOGS}/calibration/calibration.log",
    params:
        settings=calibration_settings("final"),
        iterations=lambda w, input: " ".join(f"--iteration-file {p}" for p in input.iterations),
    shell:
        "exec python -m shearcal calibration --settings {params.settings:q} {params.iterations} --out-nc {output.nc} "
        "--out-md {output.md} --out-fig7 {output.fig7} --out-map {output.map} {input.runs} > {log} 2>&1"


rule sweep:
    """The (mu, mu_r) grid: sweep.nc on (mu, mu_r), its table beside the paper's Table 7, Fig. 7."""
    message:
        "sweep: the (mu, mu_r) grid"
    input:
        runs=expand(f"{RESULTS}/hss/{{run}}/run.nc", run=sorted({hss_run_name(r) for r in sweep_runs(CFG)})),
        data=calibration_data_files(CFG),
        paper=src("data/reference/angus2020_tables.yaml"),
    output:
        nc=f"{RESULTS}/sweep/sweep.nc",
        md=f"{RESULTS}/sweep/sweep.md",
        fig7=report(f"{RESULTS}/sweep/figure7.png", category="Calibration", caption="../report/sweep_figure7.rst"),
    log:
        f"{LOGS}/sweep/sweep.log",
    params:
        settings=calibration_settings("sweep"),
    shell:
        "exec python -m shearcal sweep --settings {params.settings:q} --paper {input.paper} --out-nc {output.nc} --out-md {output.md} "
        "--out-fig7 {output.fig7} {input.runs} > {log} 2>&1"


rule calibrate:
    """Stage target: the calibrated pair of the configured material (its verification runs and
    its E report, when configured)."""
    input:
        rules.calibration.output,
        [f"{CAL}/verification.md"] if CFG["calibration"]["verification_seeds"] else [],
        [f"{CAL}/E_dependence.md"] if CFG["calibration"]["report_E"] else [],


checkpoint calibration_verification_design:
    """The verification's runs: the calibrated pair on each of calibration.verification_seeds."""
    message:
        "calibration: the calibrated pair's verification runs"
    input:
        nc=f"{CAL}/calibration.nc",
    output:
        yaml=f"{CAL}/verification_design.yaml",
    log:
        f"{LOGS}/calibration/verification_design.log",
    params:
        settings=calibration_settings("verification_design"),
    shell:
        "exec python -m shearcal calibration-verification-design --settings {params.settings:q} "
        "--calibration {input.nc} --out {output.yaml} > {log} 2>&1"


rule calibration_verification:
    """The calibrated pair run directly: its mu* beside mu*_exp and the emulator's prediction."""
    message:
        "calibration: the calibrated pair beside mu*_exp"
    input:
        nc=f"{CAL}/calibration.nc",
        design=lambda w: checkpoints.calibration_verification_design.get().output.yaml,
        runs=verification_runs,
    output:
        md=f"{CAL}/verification.md",
        nc=f"{CAL}/verification.nc",
    log:
        f"{LOGS}/calibration/verification.log",
    params:
        settings=calibration_settings("verification"),
    shell:
        "exec python -m shearcal calibration-verification --settings {params.settings:q} --calibration {input.nc} "
        "--design {input.design} --out-md {output.md} --out-nc {output.nc} {input.runs} > {log} 2>&1"


rule calibration_coverage:
    """How often this design's stated mu_r intervals hold the truth: closed loops on an analytic
    surrogate of the runs (no LAMMPS; minutes of Python in the default profile)."""
    message:
        "calibration: coverage of the stated intervals (closed loops on the surrogate)"
    input:
        data=calibration_data_files(CFG),
    output:
        md=f"{CAL}/coverage.md",
        csv=f"{CAL}/coverage.csv",
    log:
        f"{LOGS}/calibration/coverage.log",
    params:
        settings=calibration_settings("coverage"),
    shell:
        "exec python -m shearcal calibration-coverage --settings {params.settings:q} --out-md {output.md} "
        "--out-csv {output.csv} > {log} 2>&1"


rule calibration_numerics_check:
    """The calibration's numerics beside the newest recommendation (a warning when they differ)."""
    message:
        "calibration: numerics against the newest recommendation"
    input:
        recommended=f"{RESULTS}/convergence/recommended.yaml",
    output:
        md=f"{CAL}/numerics_check.md",
    log:
        f"{LOGS}/calibration/numerics_check.log",
    params:
        settings=calibration_settings("numerics_check"),
    shell:
        "python -m shearcal calibration-numerics-check --settings {params.settings:q} "
        "--recommended {input.recommended} --out {output.md} 2>&1 | tee {log}"


checkpoint calibration_e_design:
    """The E report's runs: three rolling frictions around the calibrated pair per other E."""
    message:
        "calibration: runs at other Young's moduli"
    input:
        nc=f"{CAL}/calibration.nc",
        data=calibration_data_files(CFG),
    output:
        yaml=f"{CAL}/E_design.yaml",
    log:
        f"{LOGS}/calibration/E_design.log",
    params:
        settings=calibration_settings("e_design"),
    shell:
        "exec python -m shearcal calibration-e-design --settings {params.settings:q} --calibration {input.nc} "
        "--out {output.yaml} > {log} 2>&1"


rule calibration_e_report:
    """The calibrated mu_r at each of calibration.report_E: what softening the particles costs."""
    message:
        "calibration: mu_r against Young's modulus"
    input:
        nc=f"{CAL}/calibration.nc",
        design=lambda w: checkpoints.calibration_e_design.get().output.yaml,
        runs=e_report_runs,
        data=calibration_data_files(CFG),
    output:
        md=f"{CAL}/E_dependence.md",
    log:
        f"{LOGS}/calibration/E_report.log",
    params:
        settings=calibration_settings("e_report"),
    shell:
        "exec python -m shearcal calibration-e-report --settings {params.settings:q} --calibration {input.nc} "
        "--design {input.design} --out {output.md} {input.runs} > {log} 2>&1"
