# Input functions shared by the rules.


def study_inputs(wildcards):
    """run.nc of every HSS run of study {study}."""
    return expand(f"{RESULTS}/hss/{{run}}/run.nc", run=study_run_names(CFG, wildcards.study))
