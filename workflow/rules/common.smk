# Input functions shared by the rules.

import copy


def src(relative):
    """A file of the workflow's own (templates, paper tables) as the rules declare it
    (workflow_support.source_path: as written here, absolute when the work is elsewhere)."""
    return source_path(workflow, relative)


def recommended_now():
    """Settings of recommended.yaml, once the convergence checkpoint has written it."""
    return recommended_settings(checkpoints.convergence.get().output.yaml)


_STATIC_RUNS = {}  # run name -> its settings, for runs the config itself names (one parse)


def hss_run_of(name):
    """The settings of run {name}: listed in the config, or of a study on the recommended
    settings (known only after the convergence checkpoint). Each job asks this from several
    params and resources; the runs the config names are looked up once per parse."""
    if name not in _STATIC_RUNS:
        try:
            _STATIC_RUNS[name] = find_hss_run(CFG, name)[1]
        except KeyError:
            _STATIC_RUNS[name] = calibration_run_for_name(CFG, name)  # a run the sequential design proposed
    if _STATIC_RUNS[name] is not None:
        return copy.deepcopy(_STATIC_RUNS[name])
    return find_hss_run(CFG, name, recommended_now())[1]


_FT4_RUNS = []  # ft4_runs_by_name(CFG, FT4_RUN_SOURCES), built once per parse


def ft4_run_of(name):
    """The settings of FT4 run {name} (Table 6's and the wall-friction study's)."""
    if not _FT4_RUNS:
        _FT4_RUNS.append(ft4_runs_by_name(CFG, FT4_RUN_SOURCES))
    return copy.deepcopy(_FT4_RUNS[0][name])


def hss_size(wildcards):
    """Tasks, runtime and memory of HSS job {run} (shearcal.hss.setup.hss_job_size)."""
    return hss_job_size(CFG, hss_run_of(wildcards.run))


def ft4_size(wildcards):
    """Tasks, runtime and memory of FT4 run {ft4run}'s shear (shearcal.ft4.setup.ft4_job_size)."""
    return ft4_job_size(CFG, ft4_run_of(wildcards.ft4run), "shear")


def ft4_bed_size(wildcards):
    """Tasks, runtime and memory of FT4 consolidation {ft4bed} (its bound of steps)."""
    return ft4_job_size(CFG, consolidations_by_name(CFG)[wildcards.ft4bed], "consolidation")


def hss_job_settings(wildcards):
    """The JSON settings of one HSS job: its params entry and its only source of physics."""
    return as_json(hss_settings(CFG, hss_run_of(wildcards.run)))


def network_job_settings(wildcards):
    """The JSON settings of one network continuation: its HSS run's and the dump's."""
    return as_json(network_settings(CFG, hss_run_of(wildcards.run)))


def recommended_run_figures(wildcards):
    """Time-series figures of the runs of studies on the recommended settings."""
    studies = [s for s in sorted(CFG["studies"]) if uses_recommended(CFG, s)]
    if not studies:
        return []
    rec = recommended_now()
    names = sorted({n for s in studies for n in study_run_names(CFG, s, rec)})
    return expand(f"{RESULTS}/hss/{{run}}/timeseries.png", run=names)


def study_recommended(wildcards):
    """recommended.yaml, for a study on the recommended settings (else nothing)."""
    return [checkpoints.convergence.get().output.yaml] if uses_recommended(CFG, wildcards.study) else []


def study_runs(wildcards):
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


# ---- calibration (workflow/rules/calibration.smk) ----
CAL = f"{RESULTS}/calibration"


def calibration_settings(job):
    """A calibration job's settings (workflow_support.calibration_settings_of: its keys only)."""
    return as_json(calibration_settings_of(CFG, job))


def proposals_of(path):
    """Run names an iteration file proposes."""
    return [p["run"] for p in (read_yaml(path).get("proposals") or [])]


def iteration_runs(wildcards):
    """run.nc of every run proposed by the iterations before {k} (each known once it is done)."""
    names = []
    for j in range(int(wildcards.k)):
        names += proposals_of(checkpoints.calibration_iteration.get(k=str(j)).output.yaml)
    return expand(f"{RESULTS}/hss/{{run}}/run.nc", run=sorted(set(names)))


def final_iterations():
    """The iteration files up to the one that stopped (the design's own budget bounds the loop)."""
    files = []
    for k in range(CFG["calibration"]["max_iterations"] + 1):
        path = checkpoints.calibration_iteration.get(k=str(k)).output.yaml
        files.append(path)
        if read_yaml(path)["stop"]:
            return files
    return files


def final_runs(wildcards):
    names = sorted({n for f in final_iterations() for n in proposals_of(f)})
    return expand(f"{RESULTS}/hss/{{run}}/run.nc", run=names)


def verification_runs(wildcards):
    """run.nc of the verification's runs (known once its design checkpoint has run)."""
    if not CFG["calibration"]["verification_seeds"]:
        return []
    names = proposals_of(checkpoints.calibration_verification_design.get().output.yaml)
    return expand(f"{RESULTS}/hss/{{run}}/run.nc", run=sorted(set(names)))


def e_report_runs(wildcards):
    """run.nc of the E report's runs (known once its design checkpoint has run)."""
    if not CFG["calibration"]["report_E"]:
        return []
    names = proposals_of(checkpoints.calibration_e_design.get().output.yaml)
    return expand(f"{RESULTS}/hss/{{run}}/run.nc", run=sorted(set(names)))


# the shear test's pre-shears (shear_test.smk): the config's, and those the calibrated pair's
# design proposed, known by name once it has run
SHEAR_PRE = {p.name: p for p in shear_test_plan.pre_shears(CFG)}
SHEAR_TABLE = list(SHEAR_PRE.values())  # the yield-locus table's: the config's pre-shears only
SHEAR_PAIRS = sorted({(p.mu, p.mu_r) for p in SHEAR_PRE.values()})
LOCUS_CAL = f"{CAL}/locus"


def shear_pre(name):
    """A pre-shear the config lists, or one the calibrated pair's design proposed (by its name)."""
    if name not in SHEAR_PRE:
        SHEAR_PRE[name] = shear_test_plan.pre_shear_of(CFG, name)
    return SHEAR_PRE[name]


def shear_points(name):
    return [shear_test_plan.point_name(s) for s in shear_test_plan.normal_stresses(CFG, shear_pre(name).sigma_pre)]


def calibration_locus_files(wildcards):
    """locus.nc of every shear test the calibrated pair's design proposed (once it has run)."""
    plan = read_yaml(checkpoints.calibration_locus_design.get().output.yaml)
    return [f"{RESULTS}/shear_test/{p['pre_shear']}/locus.nc" for p in plan["proposals"]]
