# The FT4 shear cell (paper sections 2.2, 4.2, 5.3; Table 6, Figs. 9-12): one LAMMPS run per
# (physics, cell, loading), then Table 6 and the figures. Stage target: ft4.
# Runs are named by shearcal.ft4.naming.ft4_run_name; FT4_RUNS are the configured ones.

# post-processing: never a cluster job
localrules:
    ft4_table,
    ft4,


rule ft4_run:
    """One FT4 cell: fill, consolidate (mu = mu_w = 0), shear; run.nc with its status."""
    message:
        "FT4 cell run {wildcards.ft4run}"
    input:
        templates=expand("lammps_inputs/ft4/{stage}.in", stage=FT4_STAGES),
    output:
        nc=f"{RESULTS}/ft4/{{ft4run}}/run.nc",
    log:
        f"{LOGS}/ft4/{{ft4run}}.log",
    benchmark:
        f"{BENCH}/ft4/{{ft4run}}.tsv"
    params:
        settings=lambda w: as_json(ft4_settings(CFG, w.ft4run)),
        lammps_log=lambda w: f"{LOGS}/ft4/{w.ft4run}.lammps.log",
    # launched like an HSS run (runner.launcher); tasks from the bed's particles (cluster:);
    # the runtime stays a fixed day until an FT4 rate is measured
    threads: lambda w: ft4_tasks(w)
    resources:
        mpi=MPI_LAUNCHER,
        tasks=lambda w: ft4_tasks(w),
        cpus_per_task=1,
        mem_mb=2000,
        runtime=60 * 24,
    shell:
        "exec python -m shearcal ft4-run --settings {params.settings:q} --run {wildcards.ft4run} "
        "--out {output.nc} --log {params.lammps_log} --launcher {resources.mpi:q} --ranks {resources.tasks} >> {log} 2>&1"


rule ft4_table:
    """Table 6 (torque and local mu*, HSS beside) and Figs. 9-12 of the cell."""
    message:
        "FT4: Table 6 and Figs. 9-12"
    input:
        runs=expand(f"{RESULTS}/ft4/{{ft4run}}/run.nc", ft4run=FT4_RUNS),
        hss=f"{RESULTS}/hss/summary.nc",
        data=calibration_data_files(CFG),
    output:
        nc=f"{RESULTS}/ft4/table6.nc",
        md=f"{RESULTS}/ft4/table6.md",
        fig9=report(f"{RESULTS}/ft4/figure9.png", category="FT4 shear cell", caption="../report/ft4_figure9.rst"),
        fig10=report(f"{RESULTS}/ft4/figure10.png", category="FT4 shear cell", caption="../report/ft4_figure10.rst"),
        fig11=report(f"{RESULTS}/ft4/figure11.png", category="FT4 shear cell", caption="../report/ft4_figure11.rst"),
        fig12=report(f"{RESULTS}/ft4/figure12.png", category="FT4 shear cell", caption="../report/ft4_figure12.rst"),
    log:
        f"{LOGS}/ft4/table6.log",
    params:
        settings=as_json(ft4_table_settings(CFG)) if CFG.get("ft4") else "",
    shell:
        "python -m shearcal ft4-table --settings {params.settings:q} --hss-summary {input.hss} "
        "--out-nc {output.nc} --out-md {output.md} --out-fig9 {output.fig9} --out-fig10 {output.fig10} "
        "--out-fig11 {output.fig11} --out-fig12 {output.fig12} {input.runs} > {log} 2>&1"


rule ft4:
    """Stage target: every FT4 run, Table 6 and Figs. 9-12 (nothing when ft4 is not configured)."""
    input:
        [f"{RESULTS}/ft4/table6.nc"] if FT4_RUNS else [],
