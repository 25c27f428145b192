# Input functions shared by the rules.


def recommended_now():
    """Settings of recommended.yaml, once the convergence checkpoint has written it."""
    return recommended_settings(checkpoints.convergence.get().output.yaml)


def hss_run_of(name):
    """The settings of run {name}: listed in the config, or of a study on the recommended settings."""
    if name in HSS_RUNS:
        return HSS_RUNS[name]
    return find_hss_run(CFG, name, recommended_settings(f"{RESULTS}/convergence/recommended.yaml"))[1]


def recommended_run_figures(wildcards):
    """Time-series figures of the runs of studies on the recommended settings."""
    studies = [s for s in sorted(CFG["studies"]) if uses_recommended(CFG, s)]
    if not studies:
        return []
    rec = recommended_now()
    names = sorted({n for s in studies for n in study_run_names(CFG, s, rec)})
    return expand(f"{RESULTS}/hss/{{run}}/timeseries.png", run=names)


def study_inputs(wildcards):
    """run.nc of every HSS run of study {study} (after the convergence stage if it uses its settings)."""
    rec = recommended_now() if uses_recommended(CFG, wildcards.study) else None
    return expand(f"{RESULTS}/hss/{{run}}/run.nc", run=study_run_names(CFG, wildcards.study, rec))


def convergence_inputs(wildcards):
    """summary.nc of each study named by a convergence knob, keyed by study."""
    knobs = CFG["convergence"]["knobs"].values()
    studies = {k["study"] for k in knobs} | {s for k in knobs for s in k.get("also", {}).values()}
    inputs = {s: f"{RESULTS}/studies/{s}/summary.nc" for s in sorted(studies)}
    # the averaging-window knob comes from the first long run of hss.runs
    inputs["window_run"] = f"{RESULTS}/hss/{HSS_RUN_LIST_ORDERED[0]}/run.nc"
    return inputs
