"""The calibration's stated intervals against a known truth (shearcal.calibration.coverage): the
default profile's sequential design and inversion on an analytic surrogate of the HSS runs, a
simulated experiment and sliding test, and how often the stated mu_r intervals hold the hidden
mu_r. The thresholds are binomial tails at the nominal coverage, not hand-typed fractions; the
full table (more replications) is ``python -m shearcal.calibration.coverage``."""

import csv
import dataclasses
import math

import numpy as np
import pytest
from scipy import stats

from shearcal.calibration import coverage as cov
from shearcal.core.config import load_config

SEED = 0  # the module's CLI default: these loops are its first replication
ALPHA = 0.001  # a correct interval fails the coverage tests below this often
PHI_PM = 0.005  # the default profile's solid_fraction_pm


@pytest.fixture(scope="module")
def settings():
    return cov.calibration_settings()


def loops(settings, **kw):
    cal, material = settings
    return [cov.closed_loop(cal, material, mu0, mu_r0, seed=SEED, pair=i, replication=0, **kw)
            for i, (mu0, mu_r0) in enumerate(cov.hidden_pairs(cal))]


@pytest.fixture(scope="module")
def honest(settings):
    """One loop per hidden pair: the sliding test exact, runs scattering as they state, and a
    sheared solid fraction measured beside mu*_exp (the joint posterior's intervals)."""
    return loops(settings, sliding="exact", scatter_factor=1.0, solid_fraction_pm=PHI_PM)


def test_the_surrogate_resembles_the_sweep():
    mu, mu_r = np.meshgrid(np.linspace(0.05, 0.45, 9), np.linspace(0.0, 0.4, 9), indexing="ij")
    m = cov.truth(mu, mu_r)
    assert 0.2 < m.min() < 0.25 and 0.5 < m.max() < 0.6
    assert np.all(np.diff(m, axis=0) > 0) and np.all(np.diff(m, axis=1) > 0)  # rises in both
    slope = (cov.truth(0.22, 0.2 + 1e-6) - cov.truth(0.22, 0.2)) / 1e-6
    assert 0.45 < slope < 0.65
    y, se = cov.surrogate_runs([(0.22, 0.2)] * 4000, np.random.default_rng(1), scatter_factor=2.0)
    assert np.all(se == cov.RUN_SE)
    assert np.std(y) == pytest.approx(2 * cov.RUN_SE, rel=0.05)  # scatter beyond the stated SE


def test_the_loop_keeps_the_design_s_budget(settings, honest):
    cal, _ = settings
    lower, upper = (cal["mu_range"][0], cal["mu_r_range"][0]), (cal["mu_range"][1], cal["mu_r_range"][1])
    start = len(cov._initial_design(lower, upper, cal["initial_runs"], cal["seed"]))
    for rec in honest:
        assert start <= rec.runs <= cal["max_runs"]
        if rec.stop == "target":
            assert rec.simulation_sd_mu_r <= cal["target_sd_mu_r"]
        else:
            assert rec.stop == "max_runs" and rec.runs == cal["max_runs"]


def test_stated_intervals_cover_with_an_exact_sliding_test(honest):
    """Interior pairs and an exact sliding test: every loop states an interval, and the 95 %
    intervals (conditional and marginal) cover as often as a binomial at 0.95 allows."""
    assert [r.status for r in honest] == ["ok"] * len(honest)
    n = len(honest)
    for name in ("mu_r_95", "mu_r_marginal_95"):
        covered = sum(getattr(r, name) for r in honest)
        assert covered >= stats.binom.ppf(ALPHA, n, 0.95), (name, covered, n)
    # the marginal adds the sliding test's spread: never narrower than the conditional
    assert all(r.width_marginal_68 >= r.width_68 - 1e-3 for r in honest)


def test_the_loop_fails_coverage_when_the_likelihood_claims_too_much(settings):
    """The experiment's +- told to the calibration as a hundredth of the true one: the stated
    conditional intervals then carry the emulator's uncertainty only, and cover clearly less often
    than nominal (this test fails if the coverage check cannot see an overconfident likelihood)."""
    recs = loops(settings, sliding="exact", scatter_factor=1.0, stated_pm_factor=0.01)
    ok = [r for r in recs if r.status == "ok"]
    assert len(ok) >= len(recs) - 1
    for name, nominal, level in (("mu_r_68", 0.68, 0.05), ("mu_r_95", 0.95, ALPHA)):
        covered = sum(getattr(r, name) for r in ok)
        p = stats.binomtest(covered, len(ok), nominal, alternative="less").pvalue
        assert p < level, (name, covered, len(ok), p)


def test_the_summary_counts_loops_without_an_interval_apart():
    def rec(status, covered, sliding="exact"):
        r = cov.LoopRecord(0, 0.2, 0.2, sliding, 1.0, 0, 0.45, 0.2, status, 8, 2, "target", 0.004)
        if status == "ok":
            r.mu_r_median = r.mu_r_marginal_median = 0.2
            r.width_68 = r.width_marginal_68 = 0.08
            for name in cov.INTERVALS:
                setattr(r, name, covered)
        return r

    records = [rec("ok", True), rec("ok", False), rec("ok", True), rec("unreachable", None), rec("ok", True, "drawn")]
    records[3].no_interval_why = "mu_outside"
    exact, drawn = cov.summarise(records)
    assert (exact["sliding"], exact["loops"], exact["no_interval"]) == ("exact", 4, 1)
    assert exact["mu_r_68"]["covered"] == 2 and exact["mu_r_68"]["n"] == 3
    lo, hi = exact["mu_r_68"]["wilson_95"]
    assert lo < 2 / 3 < hi and (lo, hi) == pytest.approx(cov.wilson(2, 3))
    assert drawn["mu_r_95"]["fraction"] == 1.0
    text = cov.coverage_markdown({"calibration": cov.calibration_settings()[0], "material": cov.calibration_settings()[1],
                                  "records": records, "summary": [exact, drawn], "seed": SEED,
                                  "stated_pm_factor": 1.0}, 1)
    assert "| exact | 1 | 4 | 1 | 0.67 [" in text and "(2/3)" in text
    assert "No interval in 1 of 5 loops: 1 with the sliding test's mu outside" in text
    assert math.isnan(cov.wilson(0, 0)[0])


def test_the_hidden_pairs_follow_the_box():
    """Fractions of the profile's box: the same places in a smaller box, never outside it."""
    default = cov.hidden_pairs({"mu_range": [0.05, 0.45], "mu_r_range": [0.0, 0.4]})
    assert default[2] == (0.22, 0.27)  # near the glass beads' answer in the default box
    small = cov.hidden_pairs({"mu_range": [0.15, 0.35], "mu_r_range": [0.0, 0.2]})
    for (mu, mu_r), (dmu, dmu_r) in zip(small, default):
        assert 0.15 < mu < 0.35 and 0.0 < mu_r < 0.2
        assert (mu - 0.15) / 0.2 == pytest.approx((dmu - 0.05) / 0.4) and mu_r / 0.2 == pytest.approx(dmu_r / 0.4)


def test_a_judgement_is_the_wilson_interval_against_the_nominal():
    def cell(k, n):
        return {"covered": k, "n": n, "wilson_95": cov.wilson(k, n)}

    assert cov.judgement(cell(68, 100), 0.68) == "as stated"
    assert cov.judgement(cell(95, 100), 0.68) == "over"
    assert cov.judgement(cell(40, 100), 0.68) == "UNDER"
    assert cov.judgement(cell(0, 0), 0.68) == "n/a"


def test_the_smoke_dag_writes_the_coverage_of_its_own_design(smoke_tree):
    """Rule calibration_coverage: every configured loop in the table and the records, on the
    profile's own box, its design's budget kept; most loops state an interval."""
    cal = load_config(smoke_tree / "config/smoke.yaml")["calibration"]
    spec = cal["coverage"]
    n = spec["replications"] * len(cov.PAIR_FRACTIONS) * len(cov.SLIDING_CASES) * len(spec["scatter_factors"])
    md = (smoke_tree / "results/smoke/calibration/coverage.md").read_text()
    assert f"; {n} loops" in md and f"max_runs {cal['max_runs']}," in md
    rows = list(csv.DictReader(open(smoke_tree / "results/smoke/calibration/coverage.csv")))
    assert len(rows) == n
    for r in rows:
        assert cal["mu_range"][0] < float(r["mu0"]) < cal["mu_range"][1]
        assert cal["mu_r_range"][0] < float(r["mu_r0"]) < cal["mu_r_range"][1]
        assert int(r["runs"]) <= cal["max_runs"]
    assert sum(r["status"] == "ok" for r in rows) > n / 2
    if spec["solid_fraction_pm"] is not None:  # the joint posterior: an interval in every loop
        assert "With a sheared solid fraction measured to" in md
        assert all(r["joint_mu_r_68"] in ("True", "False") for r in rows)


def test_a_loop_without_an_interval_says_why(settings):
    """A sliding test drawn far outside the box (an SD of 10): no interval, and the record says
    it was the sliding test's mu, not the experiment, that the box could not hold."""
    cal, material = settings
    wide = dataclasses.replace(material, mu_pm=10.0)
    rec = cov.closed_loop(cal, wide, 0.22, 0.27, sliding="drawn", seed=SEED, pair=2, replication=0)
    assert rec.status == "unreachable" and rec.no_interval_why == "mu_outside"
    assert rec.mu_r_68 is None and math.isnan(rec.width_68)


def test_the_surrogate_solid_fraction_resembles_the_sweep():
    """Falls with mu and with mu_r, in the sweep's range (0.55-0.63), and its iso-lines cross
    mu*'s valley: along the valley's direction phi still changes."""
    mu, mu_r = np.meshgrid(np.linspace(0.05, 0.45, 9), np.linspace(0.0, 0.25, 6), indexing="ij")
    phi = cov.truth_solid_fraction(mu, mu_r)
    assert 0.54 < phi.min() < 0.56 and 0.62 < phi.max() < 0.64
    assert np.all(np.diff(phi, axis=0) < 0) and np.all(np.diff(phi, axis=1) <= 0)
    h = 1e-6
    grad = [(f(0.22 + h, 0.27) - f(0.22, 0.27)) / h for f in (cov.truth, cov.truth_solid_fraction)]
    grad_r = [(f(0.22, 0.27 + h) - f(0.22, 0.27)) / h for f in (cov.truth, cov.truth_solid_fraction)]
    along = np.array([grad_r[0], -grad[0]]) / math.hypot(grad_r[0], grad[0])  # mu*'s iso-line
    assert abs(grad[1] * along[0] + grad_r[1] * along[1]) > 0.03  # phi changes along it


def test_the_joint_posterior_covers_and_narrows_mu(settings, honest):
    """With a solid fraction the joint intervals of mu and mu_r cover as a binomial at their
    nominal level allows, and mu is narrower than the sliding test alone says."""
    cal, material = settings
    n = len(honest)
    for name in ("joint_mu_95", "joint_mu_r_95"):
        covered = sum(getattr(r, name) for r in honest)
        assert covered >= stats.binom.ppf(ALPHA, n, 0.95), (name, covered, n)
    prior_width = 2 * material.mu_pm  # the sliding test's 68 % width
    assert np.mean([r.joint_width_mu_68 for r in honest]) < 0.8 * prior_width


def test_a_loop_without_a_solid_fraction_is_the_loop_with_it_minus_the_joint(settings, honest):
    """The solid fraction draws from its own stream: leaving it out changes no other number."""
    cal, material = settings
    mu0, mu_r0 = cov.hidden_pairs(cal)[0]
    plain = cov.closed_loop(cal, material, mu0, mu_r0, "exact", 1.0, SEED, 0, 0)
    assert plain.joint_mu_68 is None and math.isnan(plain.joint_width_mu_68)
    assert (plain.mu_r_median, plain.runs, plain.mu_star_exp) == (honest[0].mu_r_median, honest[0].runs,
                                                                   honest[0].mu_star_exp)


def test_the_stage_refuses_to_run_unconfigured(tmp_path):
    with pytest.raises(ValueError, match="calibration.coverage is not configured"):
        cov.coverage_stage({"calibration": {"coverage": None}}, tmp_path / "c.md", tmp_path / "c.csv")
    assert not (tmp_path / "c.md").exists()
