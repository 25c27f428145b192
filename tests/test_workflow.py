"""The smoke profile end to end through Snakemake; reruns do nothing; seeds reproduce."""

import json
import re
import subprocess

import numpy as np
import pandas as pd
import pytest
import xarray as xr
import yaml

from shearcal.core.config import calibration_run, hss_run_name, hss_runs_by_name, load_config, resolve_hss_run
from shearcal.ft4.naming import ft4_runs_by_name, table_replica_names
from shearcal.hss.run import run_hss, settings_for
from conftest import REPO, SNAKEMAKE, copy_workflow, dry_run, planned_jobs  # noqa: F401 (their home was here)

pytestmark = pytest.mark.lammps
# the smoke runs' numbers at a known commit (tests/make_smoke_reference.py)
SMOKE_REFERENCE = yaml.safe_load((REPO / "tests/data/smoke_reference.yaml").read_text())


def test_smoke_runs_are_ok_with_finite_mu_star(smoke_tree):
    summary = xr.open_dataset(smoke_tree / "results/smoke/hss/summary.nc")
    assert (summary["status"].values == "ok").all(), summary["status_reason"].values
    mu = summary["mu_star_mean"].values
    sem = summary["mu_star_sem"].values
    assert np.isfinite(mu).all() and np.isfinite(sem).all() and (sem > 0).all()
    # each run where the stored smoke reference has it (tests/make_smoke_reference.py), within
    # 4 combined SE: the same physics gives the same mu* up to its scatter
    reference = SMOKE_REFERENCE["hss"]
    for run, m, se in zip(summary["run"].values, mu, sem):
        ref = reference[str(run)]
        assert abs(m - ref["mu_star"]) <= 4 * np.hypot(se, ref["mu_star_sem"]), (run, m, ref)
    # and rolling resistance raises mu* (paper Fig. 7)
    by_mur = dict(zip(summary["rolling_friction"].values, mu))
    assert by_mur[0.2] > by_mur[0.0] + 0.05


def test_run_files_carry_units_and_provenance(smoke_tree):
    cfg = load_config(smoke_tree / "config/smoke.yaml")
    run_nc = smoke_tree / "results/smoke/hss" / hss_run_name(resolve_hss_run(cfg, 0)) / "run.nc"
    ds = xr.open_dataset(run_nc)
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert "units" in var.attrs and "long_name" in var.attrs, name
    for key in ("config", "lammps_version", "git_commit", "lammps_input", "wall_time_s", "status"):
        assert key in ds.attrs
    assert "22 Jul 2025" in ds.attrs["lammps_version"]
    assert float(ds["strain"].max()) >= 1.4


def test_second_invocation_does_nothing(smoke_tree):
    out = subprocess.run(
        [*SNAKEMAKE, "--cores", "2", "all", "--configfile", "config/smoke.yaml", "--dry-run"],
        cwd=smoke_tree, capture_output=True, text=True, timeout=120,
    )
    assert out.returncode == 0
    assert "Nothing to be done" in out.stdout + out.stderr


def test_changing_one_run_reruns_only_that_run(smoke_tree):
    cfg_text = (smoke_tree / "config/smoke.yaml").read_text()
    changed = cfg_text.replace("- {sliding_friction: 0.25, rolling_friction: 0.2}",
                               "- {sliding_friction: 0.25, rolling_friction: 0.2, seed: 7}")
    assert changed != cfg_text
    (smoke_tree / "config/changed.yaml").write_text(changed)
    assert planned_jobs(dry_run(smoke_tree, "all", "--configfile", "config/changed.yaml"))["hss"] == 1


def test_editing_a_runner_bound_reruns_exactly_the_affected_runs(smoke_tree):
    """A bound that decides a run's status is in every run's rerun trigger; the progress cadence
    (display only) is in none."""
    # every run known before the convergence checkpoint (those on its recommended settings are
    # planned only once it has rerun, after the dry run)
    n_runs = len(hss_runs_by_name(load_config(smoke_tree / "config/smoke.yaml")))
    (smoke_tree / "config/bound.yaml").write_text("runner: {max_overlap_fraction: 0.06}\n")
    jobs = planned_jobs(dry_run(smoke_tree, "all", "--configfile", "config/smoke.yaml", "config/bound.yaml"))
    assert jobs["hss"] == n_runs
    (smoke_tree / "config/cadence.yaml").write_text("runner: {progress_every_s: 1}\n")
    text = dry_run(smoke_tree, "all", "--configfile", "config/smoke.yaml", "config/cadence.yaml")
    assert "Nothing to be done" in text, text[-2000:]


def test_editing_the_designs_stopping_rule_reruns_only_the_design(smoke_tree):
    """calibration.target_sd_mu_r decides when the sequential design stops: its iterations and
    what reads them replan; the sweep, the numerics check and the E report's runs do not."""
    (smoke_tree / "config/target.yaml").write_text("calibration: {target_sd_mu_r: 0.0042}\n")
    jobs = planned_jobs(dry_run(smoke_tree, "all", "--configfile", "config/smoke.yaml", "config/target.yaml"))
    assert jobs.get("calibration_iteration", 0) >= 1, jobs
    assert jobs.get("calibration_coverage") == 1, jobs  # its closed loops run the design's stopping rule
    for rule in ("sweep", "calibration_numerics_check", "hss"):
        assert rule not in jobs, (rule, jobs)
    # the coverage's own keys are its own: the design and its runs do not replan
    (smoke_tree / "config/coverage.yaml").write_text("calibration: {coverage: {replications: 2}}\n")
    jobs = planned_jobs(dry_run(smoke_tree, "all", "--configfile", "config/smoke.yaml", "config/coverage.yaml"))
    assert jobs.get("calibration_coverage") == 1, jobs
    for rule in ("calibration_iteration", "calibration", "sweep", "hss"):
        assert rule not in jobs, (rule, jobs)
    # and the sweep's grid is the sweep's alone
    (smoke_tree / "config/grid.yaml").write_text("sweep: {mu_r: [0.0, 0.1]}\n")
    jobs = planned_jobs(dry_run(smoke_tree, "calibrate", "--configfile", "config/smoke.yaml", "config/grid.yaml"))
    assert "calibration_iteration" not in jobs and "calibration" not in jobs, jobs


@pytest.fixture(scope="module")
def fresh_tree_lint(tmp_path_factory):
    """A fresh copy of the workflow, dry-run and linted once: (root, files before, lint output,
    the linter's return code)."""
    root = copy_workflow(tmp_path_factory.mktemp("fresh"))
    before = sorted(p.relative_to(root) for p in root.rglob("*"))
    dry_run(root, "all", "--configfile", "config/smoke.yaml")
    out = subprocess.run([*SNAKEMAKE, "--lint", "--configfile", "config/smoke.yaml"], cwd=root, capture_output=True,
                         text=True, timeout=300)
    return root, before, out.stdout + out.stderr, out.returncode


def test_parsing_the_workflow_writes_nothing(fresh_tree_lint):
    """A dry run and the linter leave the tree as it was (no resolved config, no results)."""
    root, before, _, _ = fresh_tree_lint
    after = sorted(p.relative_to(root) for p in root.rglob("*") if ".snakemake" not in p.parts)
    assert after == before


# Lints the workflow accepts, each with the reason: anything else fails CI.
ACCEPTED_LINTS = {
    # The software of every rule is the project's venv (pyproject.toml's pins, `make setup`);
    # no conda channel is reachable where it is built and tested, so a conda env would be an
    # untested promise. Rules run `python` from the interpreter running Snakemake.
    "Specify a conda environment or container for each rule.",
}


def workflow_rules() -> set[str]:
    """Every rule and checkpoint of the Snakefile and its rule files that runs something (a
    target rule, inputs only, has nothing to lint)."""
    text = "".join(p.read_text() for p in [REPO / "Snakefile", *sorted((REPO / "workflow/rules").glob("*.smk"))])
    blocks = re.split(r"^(?=(?:rule|checkpoint) \w+:)", text, flags=re.M)
    return {re.match(r"\w+ (\w+):", b).group(1) for b in blocks
            if re.match(r"(?:rule|checkpoint) ", b) and re.search(r"^\s+(?:shell|run|script):", b, re.M)}


def test_lint_is_clean_but_for_the_accepted(fresh_tree_lint):
    """The linter ran to its end on every rule (a crash, or a parse error, lints nothing and must
    fail here) and found only the accepted lints. Its return code is 1 when it lists any lint."""
    _, _, text, returncode = fresh_tree_lint
    assert "Traceback" not in text and "Error" not in text, text[-3000:]
    linted = set(re.findall(r"^Lints for (?:rule|checkpoint) (\w+) \(", text, re.M))
    assert linted == workflow_rules(), workflow_rules() ^ linted  # the accepted lint is on every rule
    assert returncode == 1, (returncode, text[-2000:])  # lints listed: the accepted one
    titles = {line.strip()[2:].rstrip(":") for line in text.splitlines() if line.startswith("    * ")}
    assert titles <= ACCEPTED_LINTS, titles - ACCEPTED_LINTS


@pytest.fixture(scope="module")
def html_report(smoke_tree):
    """Snakemake's HTML report of the smoke tree, built once."""
    out = subprocess.run([*SNAKEMAKE, "--report", "report.html", "--configfile", "config/smoke.yaml"],
                         cwd=smoke_tree, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, (out.stdout + out.stderr)[-3000:]
    return (smoke_tree / "report.html").read_text()


def test_report_holds_every_figure(smoke_tree, html_report):
    html = html_report
    figures = [p.relative_to(smoke_tree / "results/smoke") for p in (smoke_tree / "results/smoke").rglob("*.png")]
    assert len(figures) > 20
    for fig in figures:
        assert fig.name in html and fig.parent.name in html, fig


def test_same_seed_reproduces(tmp_path):
    cfg = load_config(REPO / "config" / "smoke.yaml")
    name = hss_run_name(resolve_hss_run(cfg, 0))
    a = run_hss(settings_for(cfg, name), name, tmp_path / "a" / "run.nc", tmp_path / "a.log", ranks=1)
    b = run_hss(settings_for(cfg, name), name, tmp_path / "b" / "run.nc", tmp_path / "b.log", ranks=1)
    assert a.attrs["status"] == b.attrs["status"] == "ok"
    np.testing.assert_array_equal(a["mu_star"].values, b["mu_star"].values)


def test_benchmark_table_has_every_case(smoke_tree):
    import csv

    rows = list(csv.DictReader(open(smoke_tree / "results/smoke/benchmark/engines.csv")))
    assert {(r["engine"], r["mpi_ranks"], r["omp_threads"]) for r in rows} >= {
        ("native", "1", "1"), ("native", "2", "1"), ("native", "1", "2"), ("plugin", "1", "1"), ("plugin", "2", "1"),
    }
    for r in rows:
        assert r["status"] == "ok"
        # the rate is the shear stage's atom-steps over its loop time, read back from the log
        steps = float(r["shear_steps"]) * float(r["particles"])
        assert float(r["atom_steps_per_s"]) == pytest.approx(steps / float(r["shear_loop_time_s"]), rel=1e-9)
        # the loop's sections were read from the log and add up to the loop time
        sections = sum(float(r[f"{n}_s"]) for n in ("pair", "neigh", "comm", "output", "modify", "other"))
        assert sections == pytest.approx(float(r["shear_loop_time_s"]), rel=0.02)
    md = (smoke_tree / "results/smoke/benchmark/engines.md").read_text()
    assert "| none | none | 1 |" in md and "| epsd | sds | 1 |" in md and "n/a" not in md


def test_every_run_has_a_figure(smoke_tree):
    runs = sorted((smoke_tree / "results/smoke/hss").glob("*/run.nc"))
    assert runs
    for run_nc in runs:
        assert_figure(run_nc.parent / "timeseries.png", (9, 6))


def assert_figure(png, figsize_in, dpi=150):
    """A readable PNG of the size the plot asked for, with something drawn on it."""
    import matplotlib.image

    pixels = matplotlib.image.imread(png)
    assert pixels.shape[:2] == (round(figsize_in[1] * dpi), round(figsize_in[0] * dpi))
    assert pixels[..., :3].std() > 0.05  # not a blank canvas


def test_study_tables_set_ours_beside_the_paper(smoke_tree):
    import csv

    rows = list(csv.DictReader(open(smoke_tree / "results/smoke/studies/table5_youngs_modulus/table.csv")))
    assert len(rows) == 3
    by_E = {float(r["E_Pa"]): r for r in rows}
    assert float(by_E[2.5e8]["paper_mu_star"]) == 0.334  # Table 5, E = 0.25 GPa
    for r in rows:
        assert r["status"] == "ok"
        z = float(r["z_mu_star"])
        expected = (float(r["mu_star"]) - float(r["paper_mu_star"])) / (
            float(r["mu_star_sem"]) ** 2 + float(r["paper_mu_star_pm"]) ** 2) ** 0.5
        assert z == pytest.approx(expected)
    t7 = list(csv.DictReader(open(smoke_tree / "results/smoke/studies/table7_rolling_models/table.csv")))
    assert {r["paper_column"] for r in t7} == {"CDT", "EPSD_eta0", "EPSD_eta0.3", "EPSD2", "all models (mu_r = 0)"}
    no_rolling = [r for r in t7 if float(r["mu_r"]) == 0]
    assert len(no_rolling) == 1 and float(no_rolling[0]["paper_mu_star"]) == 0.337  # one run, one row


def test_later_stage_runs_on_the_recommended_settings(smoke_tree):
    """A study with settings: recommended (calibration_preview) takes N, I, E and strain from
    the convergence stage's recommended.yaml."""
    import csv
    import json

    import yaml

    rec = yaml.safe_load((smoke_tree / "results/smoke/convergence/recommended.yaml").read_text())["settings"]
    rows = list(csv.DictReader(open(smoke_tree / "results/smoke/studies/calibration_preview/table.csv")))
    assert {float(r["mu_r"]) for r in rows} == {0.0, 0.1}
    for r in rows:
        ds = xr.open_dataset(smoke_tree / "results/smoke/hss" / r["run"] / "run.nc")
        run = json.loads(ds.attrs["run_parameters"])
        for key, value in rec.items():
            assert run[key] == pytest.approx(value), key
        assert ds.attrs["status"] == "ok"


def test_recommended_settings_cost_what_they_say(smoke_tree):
    import csv

    import yaml

    from shearcal.convergence.trade import paper_cost, shear_cost

    cfg = load_config(smoke_tree / "config/smoke.yaml")
    rec = yaml.safe_load((smoke_tree / "results/smoke/convergence/recommended.yaml").read_text())
    assert set(rec["settings"]) == {"inertial_number", "particles", "youngs_modulus_Pa", "strain"}
    # the cost of the recommendation and the paper's, recomputed from the settings alone
    assert rec["atom_steps"] == pytest.approx(shear_cost(cfg, rec["settings"]), rel=1e-12)
    assert rec["paper_atom_steps"] == pytest.approx(paper_cost(cfg), rel=1e-12)
    assert rec["cheaper_than_paper_factor"] == pytest.approx(rec["paper_atom_steps"] / rec["atom_steps"])
    knobs = {r["knob"] for r in csv.DictReader(open(smoke_tree / "results/smoke/convergence/trade.csv"))
             if r["case"] == "base"}
    assert_figure(smoke_tree / "results/smoke/convergence/trade.png", (3.2 * len(knobs), 2.6 * 3))


def test_calibration_runs_its_loop_and_reports_the_pair(smoke_tree):
    """Smoke: the space-filling start and at least two design iterations, then calibration.nc
    with the pair (or an 'unreachable' verdict with its reason), its budget and both figures."""
    cal = smoke_tree / "results/smoke/calibration"
    iterations = sorted(cal.glob("iterations/*.yaml"))
    assert len(iterations) >= 3  # 0 (start), 1, 2 ...
    ds = xr.open_dataset(cal / "calibration.nc")
    # the smoke runs are deterministic (one rank, fixed seeds): mu*_exp = 0.46 is reached there
    assert ds.attrs["status"] == "ok", ds.attrs["status_reason"]
    assert ds.attrs["mu_r_68_low"] <= ds.attrs["mu_r_median"] <= ds.attrs["mu_r_68_high"]
    for source in ("experiment", "simulation", "numerics", "sliding_test"):
        assert np.isfinite(ds.attrs[f"budget_{source}_sd_mu_r"]) and ds.attrs[f"budget_{source}_sd_mu_r"] > 0
    assert f"mu_r = {ds.attrs['mu_r_median']:.3f}" in (cal / "calibration.md").read_text()
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert "long_name" in var.attrs, name
        assert "units" in var.attrs or var.dtype.kind in "OSU", name  # names and statuses carry no unit
    assert ds.sizes["run"] >= 6  # the start's 4 and at least one batch
    assert_figure(cal / "figure7.png", (6.5, 4.5))
    assert_figure(cal / "map.png", (6.5, 4.5))
    # the E report: mu_r at E = 2.5e7 from its three runs (or why there is none)
    e_md = (cal / "E_dependence.md").read_text()
    assert "| 2.5e+07 |" in e_md
    sweep = xr.open_dataset(smoke_tree / "results/smoke/sweep/sweep.nc")
    assert sweep["mu_star_zz_mean"].dims == ("mu", "mu_r") and sweep.sizes["mu"] == 2 and sweep.sizes["mu_r"] == 2
    assert (sweep["status"].values == "ok").all()


def test_a_users_own_material_goes_through_the_same_dag(smoke_tree):
    # the design's initial runs only (max_runs = initial_runs) and no E report: the loop and the
    # E report are the glass beads' test above; here what matters is that the material's own
    # data and runs go through
    out = subprocess.run([*SNAKEMAKE, "--cores", "2", "calibrate", "--configfile", "config/smoke.yaml",
                          "config/materials/synthetic_smoke.yaml", "--config",
                          "calibration={max_runs: 4, report_E: []}"],
                         cwd=smoke_tree, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, (out.stdout + out.stderr)[-3000:]
    ds = xr.open_dataset(smoke_tree / "results/synthetic_smoke/calibration/calibration.nc")
    measured = yaml.safe_load((REPO / "data/experimental/synthetic_smoke/shear_test.yaml").read_text())
    assert ds.attrs["experiment_material"] == "synthetic_smoke"
    assert ds.attrs["experiment_mu_star"] == measured["bulk_friction_mu_star"]  # its own data, not the beads'
    # taken from its FT4 yield-locus file (issue 28.4): the pre-shear's steady ratio at its sigma_pre
    assert "yield_locus.csv" in ds.attrs["experiment_mu_star_source"]
    assert ds.attrs["experiment_pre_shear_stress_Pa"] == measured["normal_stress_Pa"]
    # its runs are its own (its particles): named apart from the glass beads' by their folder
    with xr.open_dataset(next((smoke_tree / "results/synthetic_smoke/hss").glob("*/run.nc"))) as run:
        assert yaml.safe_load(run.attrs["config"])["material"]["diameter_m"] == 1.0e-3
    # its second measurement (issue 27.3): the joint posterior beside the headline, each set's row
    material = yaml.safe_load((REPO / "config/materials/synthetic_smoke.yaml").read_text())["calibration"]
    assert ds.attrs["sheared_solid_fraction"] == material["sheared_solid_fraction"]["value"]
    lo, med, hi = (ds.attrs[f"joint_mu_r_{k}"] for k in ("68_low", "median", "68_high"))
    assert lo <= med <= hi
    md = (smoke_tree / "results/synthetic_smoke/calibration/calibration.md").read_text()
    assert "## Several measurements at once" in md and "| sheared solid fraction + sliding test |" in md


# ---- issue 14: the reproduction report, the HSS force networks, docs/measured snapshots ----------


def test_report_lists_every_item_run_or_not_run(smoke_tree):
    import csv

    items = {r["item"]: r for r in csv.DictReader(open(smoke_tree / "results/smoke/report/items.csv"))}
    expected = [f"Table {n}" for n in range(3, 9)] + [f"Fig. {n}" for n in range(7, 14)]
    assert sorted(items) == sorted(expected)
    for name, r in items.items():
        assert r["status"].startswith(("run", "not run")), (name, r["status"])
    # the stages of the smoke DAG are run (FT4 and wall friction included)
    for name in ("Table 3", "Table 4", "Table 5", "Table 6", "Table 7", "Table 8", "Fig. 7", "Fig. 8", "Fig. 9",
                 "Fig. 10", "Fig. 11", "Fig. 12", "Fig. 13"):
        assert items[name]["status"].startswith("run"), (name, items[name])
    # Fig. 9 draws both halves: the HSS networks' PDFs and the cell's shear zone (table6.nc)
    assert items["Fig. 9"]["status"] == "run" and "table6.nc" in items["Fig. 9"]["source"], items["Fig. 9"]
    md = (smoke_tree / "results/smoke/report/reproduction.md").read_text()
    for name in expected:
        assert name in md
    assert "config hash" in md and "commit" in md
    # Table 6: our HSS cells have numbers, the shear-cell cells say not run
    t6 = (smoke_tree / "results/smoke/report/table6.md").read_text()
    assert "not run" in t6 and any(f"| {v} |" in t6 for v in ("agrees", "tension", "disagrees"))
    # one rule, stated at the top; one observable judged per paper number, the other not judged
    assert md.index("**Verdict rule") < md.index("## Summary") < md.index("| item | status |")
    from shearcal.report.verdict import OBSERVABLES

    judged = load_config(REPO / "config" / "smoke.yaml")["report"]["observable"]
    other = next(v for k, v in OBSERVABLES.items() if k != judged)
    assert f"mu* {other} (not judged)" in t6 and f"mu* {OBSERVABLES[judged]} |" in t6
    # ours at the paper's 3.2 d_p cell (shown, no verdict): the smoke's cell-size study has no such size, and says so
    assert "ours SC local at the paper's cell" in t6 and "no 3.2 d_p cell in the cell-size study" in t6


def test_cost_ledger_has_every_job_of_the_dag_measured(smoke_tree):
    """The ledger's plan names the files the rules' benchmark: directives write (a planned job
    the DAG ran but the ledger missed would read 'not run'), and its sums are theirs."""
    jobs = pd.read_csv(smoke_tree / "results/smoke/report/cost.csv")
    assert jobs["run"].all(), jobs[~jobs["run"]]
    assert not jobs["stage"].str.startswith("not in this config").any()
    files = sorted(str(p.relative_to(smoke_tree / "benchmarks/smoke")) for p in (smoke_tree / "benchmarks/smoke").rglob("*.tsv"))
    assert sorted(jobs["job"]) == files
    md = (smoke_tree / "results/smoke/report/cost.md").read_text()
    assert "config hash" in md and "commit" in md
    total = next(ln for ln in md.splitlines() if ln.startswith("| **total**")).split("|")
    assert total[2].strip() == f"{len(files)} / {len(files)}"
    assert float(total[4]) == pytest.approx(jobs["cpu_s"].sum() / 3600, abs=0.006)


def test_ft4_stage_gives_table6_and_names_the_rigid_rotation(smoke_tree):
    """The smoke cell with a wall that holds the bed shears (a mu* by both methods); the one with
    mu_w = 0 turns with the head as a rigid body: recorded by name, never a number."""
    t6 = xr.open_dataset(smoke_tree / "results/smoke/ft4/table6.nc")
    for var in ("mu", "mu_r", "mu_star_torque", "mu_star_torque_sem", "mu_star_local", "mu_star_local_sem", "status"):
        assert var in t6
    for var in ("mu_star_torque", "mu_star_local"):
        assert t6[var].attrs["units"] == "1"
    # the HSS beside the cell: each pair's run on the calibration's base (the cell's inertial number)
    cfg = load_config(smoke_tree / "config/smoke.yaml")
    for k, (mu, mu_r) in enumerate(cfg["ft4"]["table_pairs"]):
        hss = xr.open_dataset(smoke_tree / "results/smoke/hss" / hss_run_name(calibration_run(cfg, mu, mu_r)) / "run.nc")
        assert float(t6["mu_star_hss_zz"][k]) == pytest.approx(hss.attrs["steady_mu_star_zz_mean"], rel=1e-12)
        assert json.loads(hss.attrs["run_parameters"])["inertial_number"] == cfg["ft4"]["defaults"]["inertial_number"]
    states = {}
    # Table 6's runs (ft4.runs); the wall-friction study adds the instrument's beside them, and
    # Table 6 its pair's replica on another fill (ft4.table_extra_seeds)
    replicas = table_replica_names(cfg)
    for name in set(ft4_runs_by_name(cfg)) - {n for names in replicas.values() for n in names}:
        ds = xr.open_dataset(smoke_tree / "results/smoke/ft4" / name / "run.nc")
        states[json.loads(ds.attrs["run_parameters"])["wall_friction"]] = ds.attrs
    # the row is the mean over the fills, each on a bed of its own
    (first, others), = replicas.items()
    fills = [xr.open_dataset(smoke_tree / "results/smoke/ft4" / n / "run.nc").attrs for n in (first, *others)]
    assert len(fills) == 1 + len(cfg["ft4"]["table_extra_seeds"]) >= 2 and int(t6["fills"][0]) == len(fills)
    assert len({f["consolidation"] for f in fills}) == len(fills)
    assert all(f["status"] == "ok" for f in fills)
    assert float(t6["mu_star_local"][0]) == pytest.approx(np.mean([f["mu_star_local"] for f in fills]), rel=1e-9)
    assert str(t6["runs"].values[0]).split() == [first, *others]
    # the sheared run against the stored smoke reference, within 4 x (Table 6's SE of the row) x sqrt(2)
    ref = SMOKE_REFERENCE["ft4"][states[0.3]["run_name"]]["mu_star_local"]
    assert states[0.3]["status"] == "ok"
    assert abs(states[0.3]["mu_star_local"] - ref) <= 4 * np.sqrt(2) * float(t6["mu_star_local_sem"][0])
    assert states[0.3]["torque_balance_error"] < 0.05
    assert states[0.0]["status"] == "rigid_rotation"
    assert not [k for k in states[0.0] if "mu_star" in k]
    assert states[0.0]["flow_corotation_near"] > 0.8
    # the two runs differ only in mu_w, which acts after consolidation: one shared bed
    assert states[0.0]["consolidation"] == states[0.3]["consolidation"]
    assert states[0.3]["resumed_from_consolidation"] == 1
    record = json.loads((smoke_tree / "results/smoke/ft4/consolidated" / states[0.3]["consolidation"]
                         / "consolidation.json").read_text())
    assert record["status"] == "ok"
    assert record["consolidated_sigma_base_Pa"] == states[0.3]["consolidated_sigma_base_Pa"]
    # the fast compaction ends at the jam, read from above (the base's first strike on the loose
    # fill is no jam), and hands over well before the consolidation's end
    sigma = cfg["ft4"]["defaults"]["normal_stress_Pa"]
    assert 0.3 * sigma < record["consolidation_jam_sigma_top_Pa"] < sigma
    assert 0 < record["consolidation_jam_steps"] < record["consolidation_lammps_steps"]
    md = (smoke_tree / "results/smoke/ft4/table6.md").read_text()
    assert "rigid_rotation" in md
    # the paper's Table 6 beside ours: its (0.25, 0) local value and our local - HSS gap
    paper_cell = yaml.safe_load((smoke_tree / "data/reference/angus2020_tables.yaml").read_text())["experiments"]["ft4_shear_cell"]
    assert f"the paper's cell: {1 - (paper_cell['head_radius_Rc'] / paper_cell['cup_radius_Re']) ** 2:.3f}" in md
    row = next(ln for ln in md.splitlines() if ln.startswith("| 0.25 | 0.00 | 0.337 +- 0.012"))
    assert "0.344 +- 0.023" in row
    cols = row.split("|")
    # like for like: local tau/P_local against HSS tau/P, local tau/sigma_zz against HSS tau/sigma_zz
    assert float(cols[10]) == pytest.approx(float(t6["mu_star_local"][0]) - float(t6["mu_star_hss_P"][0]), abs=1e-3)
    assert float(cols[12]) == pytest.approx(float(t6["mu_star_local_zz"][0]) - float(t6["mu_star_hss_zz"][0]), abs=1e-3)
    for n in (9, 10, 11, 12):
        assert (smoke_tree / f"results/smoke/ft4/figure{n}.png").stat().st_size > 10_000
    # the cell-size study re-reads Table 6's run: its configured size gives Table 6's number, a
    # size taller than the shear zone gives its reason
    cs = xr.open_dataset(smoke_tree / "results/smoke/ft4/cell_size/cell_size.nc")
    assert cs["cell_size_dp"].values.tolist() == cfg["ft4"]["cell_size_study_dp"]
    configured = cfg["ft4"]["defaults"]["coarse_graining_cell_dp"]
    local = cs["mu_star_local"].isel(pair=0)
    if configured in cfg["ft4"]["cell_size_study_dp"]:
        # the study coarse-grains the pair's first fill, Table 6's own run (its row: the fills' mean)
        assert float(local.sel(cell_size_dp=configured)) == pytest.approx(fills[0]["mu_star_local"], rel=1e-9)
    assert str(cs["status"].isel(pair=0).sel(cell_size_dp=3.0).values).startswith("no cell centre in the shear zone")
    assert "cell size" in (smoke_tree / "results/smoke/ft4/cell_size/table.md").read_text()


def test_contact_network_is_the_runs_and_physical(smoke_tree):
    nets = xr.open_dataset(smoke_tree / "results/smoke/networks/networks.nc")
    assert (nets["status"].values == "ok").all()
    assert sorted(nets["mu_r"].values.tolist()) == [0.0, 0.2]
    for name in nets["run"].values:
        ds = xr.open_dataset(smoke_tree / f"results/smoke/networks/{name}/contacts.nc")
        for vname, var in ds.data_vars.items():
            assert "units" in var.attrs and "long_name" in var.attrs, vname
        assert int(ds["contact_count"].sum()) == ds.sizes["contact"] > 0
        assert (ds["distance"].values < ds.attrs["diameter_m"]).all()
        # the contacts the continuation holds are the run's packing: C = 2 contacts / N
        run = xr.open_dataset(smoke_tree / f"results/smoke/hss/{name}/run.nc")
        C = 2 * ds["contact_count"].values.mean() / ds.sizes["atom"]
        assert C == pytest.approx(run.attrs["steady_coordination_mean"], rel=0.15)
    d_p = 5e-4
    # branch vectors from positions unwrapped across the tilted box = LAMMPS's image in contact
    assert (nets["branch_vector_mismatch"].values < 1e-3 * d_p).all()
    # a contact at the edge (dist within ~1e-7 m of d_p in pair/local) may read just longer than d_p from the
    # end-of-step positions; the paper drops those: they must be a tiny share
    assert (nets["dropped_contacts"].values <= 1e-3 * nets["contacts"].values).all()
    for k in range(nets.sizes["run"]):
        integral = float((nets["angle_pdf"].isel(run=k) * (2 * np.pi / nets.sizes["angle"])).sum("angle").min())
        assert integral == pytest.approx(1.0, abs=1e-9)
        # the strong network lies along the compression axis of v_x = gamma_dot z (-45 deg in xz)
        assert float(nets["fabric_major_angle"].isel(run=k).sel(network="strong")) == pytest.approx(-45, abs=20)
        a = nets["fabric_anisotropy"].isel(run=k)
        assert float(a.sel(network="strong")) > float(a.sel(network="weak"))


def test_html_report_captions_every_report_figure(html_report):
    html = html_report
    for n in range(7, 14):
        assert f"figure{n}.png" in html
    for caption in ("Paper Fig. 8, HSS", "Paper Fig. 9, HSS half", "Report copy of Fig. 7", "Paper Fig. 13"):
        assert caption in html, caption
    # the cost ledger is in it too, with its caption
    assert "cost.md" in html and "What this profile's jobs cost" in html


def test_snapshots_are_generated_and_stamped(smoke_tree):
    files = "{reproduction.md: report/reproduction.md, figure8.png: report/figure8.png, trade.csv: convergence/trade.csv}"
    out = subprocess.run([*SNAKEMAKE, "--cores", "1", "snapshots", "--configfile", "config/smoke.yaml",
                          "--config", f"report={{snapshot_files: {files}}}"],
                         cwd=smoke_tree, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, (out.stdout + out.stderr)[-3000:]
    measured = smoke_tree / "docs/measured"
    first = (measured / "smoke_reproduction.md").read_text().splitlines()[0]
    assert first.startswith("<!-- generated by rule snapshots from results/smoke/report/reproduction.md: commit ")
    assert "profile smoke, config hash " in first
    assert (measured / "smoke_figure8.png").read_bytes() == (smoke_tree / "results/smoke/report/figure8.png").read_bytes()
    manifest = (measured / "smoke_MANIFEST.md").read_text()
    for name in ("smoke_reproduction.md", "smoke_figure8.png", "smoke_trade.csv"):
        assert name in manifest
    # a partial run (the stages that have run) rewrites its files and keeps the others' lines
    (measured / "smoke_trade.csv").write_text("edited by hand\n")
    before = (measured / "smoke_figure8.png").stat().st_mtime_ns
    out = subprocess.run([*SNAKEMAKE, "--cores", "1", "snapshots", "--forcerun", "snapshots", "--configfile",
                          "config/smoke.yaml", "--config",
                          f"report={{snapshot_files: {files}, snapshot_only: [trade.csv]}}"],
                         cwd=smoke_tree, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, (out.stdout + out.stderr)[-3000:]
    assert (measured / "smoke_trade.csv").read_bytes() == (smoke_tree / "results/smoke/convergence/trade.csv").read_bytes()
    assert (measured / "smoke_figure8.png").stat().st_mtime_ns == before
    lines = {ln.split("|")[1].strip(): ln for ln in (measured / "smoke_MANIFEST.md").read_text().splitlines()
             if ln.startswith("| smoke_")}
    assert sorted(lines) == ["smoke_figure8.png", "smoke_reproduction.md", "smoke_trade.csv"]
    bad = subprocess.run([*SNAKEMAKE, "-n", "--cores", "1", "snapshots", "--configfile", "config/smoke.yaml", "--config",
                          f"report={{snapshot_files: {files}, snapshot_only: [nothing.md]}}"],
                         cwd=smoke_tree, capture_output=True, text=True, timeout=300)
    assert bad.returncode != 0 and "snapshot_only names nothing.md" in bad.stdout + bad.stderr


def test_every_job_is_execed_so_that_it_dies_with_the_workflow():
    """A job's Python must be Snakemake's own child (exec), or a killed Snakemake leaves it
    running under its rule's bash (shearcal.core.lifetime); the one exception pipes its output
    through tee for the console, and runs for a second."""
    shells = []
    for path in sorted((REPO / "workflow/rules").glob("*.smk")):
        for block in re.split(r"^(?=(?:rule|checkpoint) \w+:)", path.read_text(), flags=re.M):
            m = re.search(r"^    shell:\n((?:\s+(?:#.*|\".*\")\n)+)", block, re.M)
            if m:
                text = "".join(re.findall(r"\"(.*)\"", m.group(1)))
                shells.append((block.split(":", 1)[0], text))
    assert len(shells) == len(workflow_rules())
    not_execed = [name for name, text in shells if not text.startswith("exec python -m shearcal ")]
    assert not_execed == ["rule calibration_numerics_check"], not_execed
