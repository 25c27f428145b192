"""Several measurements at once (shearcal.calibration.joint): two synthetic observables whose
valleys cross recover a known pair; with one the posterior of mu stays the sliding test's and
a valley is reported."""

import numpy as np
import pytest

from shearcal.calibration.emulator import fit_emulator
from shearcal.calibration.joint import Observable, contributions, contributions_markdown, joint_posterior, valley_broken

LOWER, UPPER = np.array([0.05, 0.0]), np.array([0.45, 0.3])
TRUE = (0.25, 0.15)
SE = 0.002
PRIOR = (0.20, 0.07)  # a sliding test 0.05 below the true mu: the second observable must say so


def bulk_friction(x):
    """Rises with both (a Fig. 7-like surface): its iso-line is a valley running down in mu_r as mu grows."""
    mu, mur = x[:, 0], x[:, 1]
    return 0.22 + 0.45 * mu / (mu + 0.1) + 0.8 * mur - 0.6 * mur**2


def solid_fraction(x):
    """Falls with mu much faster than with mu_r (the sweep's phi column): its iso-line crosses the valley."""
    mu, mur = x[:, 0], x[:, 1]
    return 0.64 - 0.20 * mu - 0.04 * mur


@pytest.fixture(scope="module")
def observables():
    x = np.array([(a, b) for a in np.linspace(LOWER[0], UPPER[0], 5) for b in np.linspace(LOWER[1], UPPER[1], 5)])
    rng = np.random.default_rng(3)
    truth = np.array([TRUE])
    out = []
    for name, f, pm in (("bulk_friction", bulk_friction, 0.01), ("solid_fraction", solid_fraction, 0.002)):
        y = f(x) + SE * rng.standard_normal(len(x))
        em = fit_emulator(x, y, np.full(len(x), SE), LOWER, UPPER)
        out.append(Observable(name, name.replace("_", " "), float(f(truth)[0]), pm, em))
    return out


def test_two_crossing_valleys_recover_the_known_pair(observables):
    both = joint_posterior(observables, PRIOR, LOWER, UPPER)
    for key, true in (("mu", TRUE[0]), ("mu_r", TRUE[1])):
        lo, hi = both[f"{key}_95"]
        assert lo <= true <= hi, (key, both[f"{key}_95"])
    assert abs(both["mu_median"] - TRUE[0]) < abs(PRIOR[0] - TRUE[0]) / 2  # pulled off the sliding test's mu
    assert valley_broken(both, PRIOR)


def test_one_observable_leaves_the_valley_and_mu_to_the_sliding_test(observables):
    one = joint_posterior(observables[:1], PRIOR, LOWER, UPPER)
    assert not valley_broken(one, PRIOR)
    assert one["sd_mu"] == pytest.approx(PRIOR[1], rel=0.25)  # the prior's spread, barely narrowed
    assert one["mu_median"] == pytest.approx(PRIOR[0], abs=0.03)
    assert one["correlation"] < -0.5  # along the valley: more mu, less mu_r
    # and the whole set is narrower in both than the one observable
    both = joint_posterior(observables, PRIOR, LOWER, UPPER)
    assert both["sd_mu"] < 0.5 * one["sd_mu"] and both["sd_mu_r"] < one["sd_mu_r"]


def test_the_report_leaves_each_measurement_out_in_turn(observables):
    rows = contributions(observables, PRIOR, LOWER, UPPER)
    assert [r["left_out"] for r in rows] == ["", "bulk friction", "solid fraction", "the sliding test"]
    assert rows[0]["measurements"] == ["bulk friction", "solid fraction", "sliding test"]
    assert rows[0]["valley_broken"] and not rows[2]["valley_broken"]
    # without the sliding test the two observables still pin the pair (they cross)
    assert rows[3]["valley_broken"] and rows[3]["mu_95"][0] <= TRUE[0] <= rows[3]["mu_95"][1]
    text = "\n".join(contributions_markdown(rows, PRIOR))
    assert "the valley is broken" in text and "| bulk friction + sliding test | solid fraction |" in text
