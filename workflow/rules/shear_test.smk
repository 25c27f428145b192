# The FT4 shear test in HSS (issue 28): per (mu, mu_r) pair and pre-shear stress, a pre-shear
# under normal-stress control (an HSS run, its end restart an output), one shear point per normal
# stress from that restart (unload, shear, peak), the yield locus of the points, one table.
# Stage target: shear_test (in all).

wildcard_constraints:
    preshear=RUN_NAME_WILDCARD,
    point=r"point_sn[0-9.e+-]+",

localrules:
    shear_test_locus,
    calibration_locus_design,
    calibration_locus,
    stress_control_table,
    shear_test_report,
    shear_test,


rule shear_test_preshear:
    """A pre-shear: an HSS run under normal-stress control at sigma_pre, and its end restart."""
    message:
        "shear test: pre-shear {wildcards.preshear}"
    input:
        templates=expand(src("lammps_inputs/hss/{stage}.in"), stage=HSS_STAGES),
    output:
        nc=f"{RESULTS}/shear_test/{{preshear}}/run.nc",
        restart=f"{RESULTS}/shear_test/{{preshear}}/end.restart",
    log:
        f"{LOGS}/shear_test/{{preshear}}.log",
    benchmark:
        f"{BENCH}/{BENCHMARK_FILES['shear_pre']}"
    params:
        settings=lambda w: as_json(shear_test_plan.pre_shear_settings(CFG, w.preshear)),
        lammps_log=lambda w: f"{LOGS}/shear_test/{w.preshear}.lammps.log",
    threads: lambda w: hss_job_size(CFG, shear_pre(w.preshear).run).tasks
    resources:
        mpi=MPI_LAUNCHER,
        tasks=lambda w: hss_job_size(CFG, shear_pre(w.preshear).run).tasks,
        cpus_per_task=1,
        mem_mb_per_cpu=lambda w: hss_job_size(CFG, shear_pre(w.preshear).run).mem_mb_per_cpu,
        runtime=lambda w: hss_job_size(CFG, shear_pre(w.preshear).run).runtime_minutes,
    shell:
        "exec python -m shearcal shear-preshear --settings {params.settings:q} --run {wildcards.preshear} "
        "--out {output.nc} --out-restart {output.restart} --log {params.lammps_log} --launcher {resources.mpi:q} "
        "--ranks {resources.tasks} >> {log} 2>&1"


rule shear_test_point:
    """A shear point: from the pre-shear's end, unload sigma_zz to sigma_n, shear, take the peak."""
    message:
        "shear test: {wildcards.point} of {wildcards.preshear}"
    input:
        templates=expand(src("lammps_inputs/{stage}.in"), stage=shear_test_point_stages),
        pre=f"{RESULTS}/shear_test/{{preshear}}/run.nc",
        restart=f"{RESULTS}/shear_test/{{preshear}}/end.restart",
    output:
        nc=f"{RESULTS}/shear_test/{{preshear}}/{{point}}/point.nc",
    log:
        f"{LOGS}/shear_test/{{preshear}}.{{point}}.log",
    benchmark:
        f"{BENCH}/{BENCHMARK_FILES['shear_point']}"
    params:
        settings=lambda w: as_json(shear_test_plan.point_settings(CFG, w.preshear,
                                                                  shear_test_plan.point_sigma_n(w.point))),
        lammps_log=lambda w: f"{LOGS}/shear_test/{w.preshear}.{w.point}.lammps.log",
    threads: lambda w: hss_job_size(CFG, shear_pre(w.preshear).run).tasks
    resources:
        mpi=MPI_LAUNCHER,
        tasks=lambda w: hss_job_size(CFG, shear_pre(w.preshear).run).tasks,
        cpus_per_task=1,
        mem_mb_per_cpu=lambda w: hss_job_size(CFG, shear_pre(w.preshear).run).mem_mb_per_cpu,
        runtime=lambda w: hss_job_size(CFG, shear_pre(w.preshear).run).runtime_minutes,
    shell:
        "exec python -m shearcal shear-point --settings {params.settings:q} --name {wildcards.preshear}.{wildcards.point} "
        "--pre-shear {input.pre} --restart {input.restart} --out {output.nc} --log {params.lammps_log} "
        "--launcher {resources.mpi:q} --ranks {resources.tasks} >> {log} 2>&1"


rule shear_test_locus:
    """One pre-shear's yield locus: the Mohr-Coulomb fit through its points' peaks, UYS, MPS, FFc."""
    message:
        "shear test: yield locus of {wildcards.preshear}"
    input:
        pre=f"{RESULTS}/shear_test/{{preshear}}/run.nc",
        points=lambda w: [f"{RESULTS}/shear_test/{w.preshear}/{p}/point.nc" for p in shear_points(w.preshear)],
    output:
        nc=f"{RESULTS}/shear_test/{{preshear}}/locus.nc",
    log:
        f"{LOGS}/shear_test/{{preshear}}.locus.log",
    shell:
        "exec python -m shearcal shear-locus --pre-shear {input.pre} --out {output.nc} {input.points} > {log} 2>&1"


rule shear_test_report:
    """Every locus in one table, and a figure per (mu, mu_r) pair with its pre-shear stresses' loci."""
    message:
        "shear test: the yield-locus table and figures"
    input:
        loci=[f"{RESULTS}/shear_test/{p.name}/locus.nc" for p in SHEAR_TABLE],
    output:
        md=f"{RESULTS}/shear_test/yield_locus.md",
        png=[report(f"{RESULTS}/shear_test/yield_locus_{shear_test_plan.pair_label(p)}.png", category="Shear test",
                    caption="../report/yield_locus.rst") for p in SHEAR_PAIRS],
    log:
        f"{LOGS}/shear_test/report.log",
    params:
        meta=as_json([[p.mu, p.mu_r, p.sigma_pre, p.seed] for p in SHEAR_TABLE]),
        figures=as_json([[mu, mu_r, f"{RESULTS}/shear_test/yield_locus_{shear_test_plan.pair_label((mu, mu_r))}.png"]
                         for mu, mu_r in SHEAR_PAIRS]),
    shell:
        "exec python -m shearcal shear-report --meta {params.meta:q} --figures {params.figures:q} "
        "--out-md {output.md} {input.loci} > {log} 2>&1"


rule stress_control_table:
    """Which stress the paper's mu* is over: the stress_control study's two controls, two readings."""
    message:
        "shear test: the two stress controls beside the paper"
    input:
        summary=f"{RESULTS}/studies/stress_control/summary.nc",
        paper=src("data/reference/angus2020_tables.yaml"),
    output:
        md=f"{RESULTS}/shear_test/stress_control.md",
    log:
        f"{LOGS}/shear_test/stress_control.log",
    params:
        z_agree=CFG["report"]["verdict_z"]["agrees"],
    shell:
        "exec python -m shearcal stress-control-table --summary {input.summary} --paper {input.paper} "
        "--z-agree {params.z_agree} --out-md {output.md} > {log} 2>&1"


checkpoint calibration_locus_design:
    """The shear tests around the calibrated pair: its pre-shear stresses, rolling frictions beside it."""
    message:
        "shear test: the tests around the calibrated pair"
    input:
        nc=f"{CAL}/calibration.nc",
    output:
        yaml=f"{LOCUS_CAL}/design.yaml",
    log:
        f"{LOGS}/calibration/locus_design.log",
    params:
        settings=as_json(calibration_locus_settings(CFG)) if (CFG.get("shear_test") or {}).get("calibrated_pair") else "",
    shell:
        "exec python -m shearcal calibration-locus-design --settings {params.settings:q} --calibration {input.nc} "
        "--out {output.yaml} > {log} 2>&1"


rule calibration_locus:
    """mu_r from the locus slope beside mu_r from the steady ratio, and the calibrated pair's loci."""
    message:
        "shear test: mu_r from the yield-locus slope"
    input:
        nc=f"{CAL}/calibration.nc",
        design=lambda w: checkpoints.calibration_locus_design.get().output.yaml,
        loci=calibration_locus_files,
        data=calibration_data_files(CFG),
    output:
        md=f"{LOCUS_CAL}/locus.md",
        nc=f"{LOCUS_CAL}/locus.nc",
        png=report(f"{LOCUS_CAL}/locus_calibration.png", category="Shear test", caption="../report/locus_calibration.rst"),
        loci_png=report(f"{LOCUS_CAL}/yield_locus_calibrated.png", category="Shear test",
                        caption="../report/yield_locus.rst"),
    log:
        f"{LOGS}/calibration/locus.log",
    params:
        settings=as_json(calibration_locus_settings(CFG)) if (CFG.get("shear_test") or {}).get("calibrated_pair") else "",
    shell:
        "exec python -m shearcal calibration-locus --settings {params.settings:q} --calibration {input.nc} "
        "--design {input.design} --out-md {output.md} --out-nc {output.nc} --out-png {output.png} "
        "--out-loci-png {output.loci_png} {input.loci} > {log} 2>&1"


rule shear_test:
    """Stage target: the shear test's loci, table and figures, the stress controls compared and
    the shear tests at the calibrated pair (each when configured)."""
    input:
        [f"{RESULTS}/shear_test/yield_locus.md"] if SHEAR_TABLE else [],
        [f"{LOCUS_CAL}/locus.md"] if (CFG.get("shear_test") or {}).get("calibrated_pair") else [],
        [f"{RESULTS}/shear_test/stress_control.md"] if "stress_control" in CFG.get("studies", {}) else [],
