# Input functions shared by the rules.


def study_inputs(wildcards):
    """run.nc of every HSS run of study {study}."""
    return expand(f"{RESULTS}/hss/{{run}}/run.nc", run=study_run_names(CFG, wildcards.study))


def convergence_inputs(wildcards):
    """summary.nc of each study named by a convergence knob, keyed by study."""
    studies = {k["study"] for k in CFG["convergence"]["knobs"].values()}
    inputs = {s: f"{RESULTS}/studies/{s}/summary.nc" for s in sorted(studies)}
    # the averaging-window knob comes from the first long run of hss.runs
    inputs["window_run"] = f"{RESULTS}/hss/{HSS_RUN_LIST_ORDERED[0]}/run.nc"
    return inputs
