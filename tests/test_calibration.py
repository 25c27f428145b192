"""The calibration on synthetic surfaces with known answers: the emulator within its stated
uncertainty, the inversion back to the known mu_r, the sequential design cheaper than the grid,
and bad measurements refused before any run."""

import math

import numpy as np
import pytest

from shearcal.calibration import design
from shearcal.calibration.emulator import fit_emulator, leave_one_out
from shearcal.core.measurements import Measurements, read_measurements, sliding_prior
from shearcal.calibration.inversion import calibrate, crossing
from shearcal.core.config import ConfigError, layered_config, validate_config
from conftest import REPO

LOWER, UPPER = np.array([0.05, 0.0]), np.array([0.45, 0.25])
SE = 0.004


def surface(x):
    """A Fig. 7-like mu*(mu, mu_r): rising at a decreasing rate in mu, nearly linear in mu_r."""
    x = np.atleast_2d(x)
    mu, mur = x[:, 0], x[:, 1]
    return 0.30 + 0.35 * (1 - np.exp(-mu / 0.12)) * 0.25 + 0.9 * mur - 0.6 * mur**2 + 0.25 * mu * mur


def noisy(x, seed):
    return surface(x) + np.random.default_rng(seed).normal(0, SE, len(x))


def meas_for(mu_r_true=0.2, mu=0.23, pm=0.02, mu_pm=0.05):
    return Measurements("synthetic", float(surface([(mu, mu_r_true)])[0]), pm, mu, mu_pm, "test")


def grid_points(n_mu=5, n_mur=6):
    return np.array([(a, b) for a in np.linspace(LOWER[0], UPPER[0], n_mu) for b in np.linspace(LOWER[1], UPPER[1], n_mur)])


def test_emulator_recovers_a_known_surface_within_its_uncertainty():
    x = grid_points()
    em = fit_emulator(x, noisy(x, 1), np.full(len(x), SE), LOWER, UPPER)
    test = np.random.default_rng(2).uniform(LOWER, UPPER, (300, 2))
    mean, sd = em.predict(test)
    z = (mean - surface(test)) / sd
    assert np.mean(np.abs(z) < 2) > 0.9  # honest: the truth inside 2 SD almost everywhere
    assert np.max(np.abs(mean - surface(test))) < 0.02  # and useful: close to it
    loo = leave_one_out(em, x, noisy(x, 1), np.full(len(x), SE))
    assert 0.5 < loo["rms_z"] < 2.0


def test_scatter_beyond_the_stated_errors_is_reported_not_hidden():
    """Runs whose scatter is 5x their stated SE: the fit says so (its excess-noise SD), instead of
    bending the surface through the noise; honest runs show (nearly) none."""
    x = grid_points()
    y = surface(x) + np.random.default_rng(3).normal(0, 5 * SE, len(x))
    em = fit_emulator(x, y, np.full(len(x), SE), LOWER, UPPER)
    assert em.excess_noise_sd > 2.5 * SE
    test = np.random.default_rng(6).uniform(LOWER, UPPER, (200, 2))
    mean, sd = em.predict(test)
    assert np.mean(np.abs(mean - surface(test)) < 2 * sd + 1e-3) > 0.85
    honest = fit_emulator(x, noisy(x, 3), np.full(len(x), SE), LOWER, UPPER)
    assert honest.excess_noise_sd < SE


def test_inversion_returns_the_known_mu_r_and_the_valley():
    x = grid_points()
    em = fit_emulator(x, noisy(x, 4), np.full(len(x), SE), LOWER, UPPER)
    meas = meas_for(0.2)
    result = calibrate(em, meas, LOWER, UPPER, numerics_mu_star_error=0.01)
    assert result["status"] == "ok"
    lo, hi = result["mu_r_68"]
    assert lo < 0.2 < hi and abs(result["mu_r_median"] - 0.2) < 0.015
    # every budget entry is positive and finite; the experiment's is about pm / slope
    b = result["budget"]
    assert all(math.isfinite(v) and v > 0 for v in b.values())
    slope = 0.9 - 1.2 * 0.2 + 0.25 * 0.23
    assert b["experiment"] == pytest.approx(0.02 / slope, rel=0.2)
    # the valley at mu = 0.45 is where the surface meets mu*_exp there, inside the band
    mus = result["grid_mu"]
    r45 = crossing(result["grid_mu_r"], surface(np.column_stack([np.full(101, 0.45), result["grid_mu_r"]])), meas.mu_star)
    i = int(np.argmin(np.abs(mus - 0.45)))
    v = result["valley"]
    assert v["mu_r_low"][i] <= r45 <= v["mu_r_high"][i]
    assert abs(v["mu_r"][i] - r45) < 0.01


def test_an_unreachable_experiment_is_a_result_not_an_extrapolation():
    x = grid_points()
    em = fit_emulator(x, noisy(x, 5), np.full(len(x), SE), LOWER, UPPER)
    meas = Measurements("synthetic", 0.9, 0.02, 0.23, 0.05, "test")
    result = calibrate(em, meas, LOWER, UPPER)
    assert result["status"] == "unreachable" and "not reachable in the swept range" in result["reason"]
    assert "mu_r_median" not in result


def _design_loop(meas, target_sd, max_runs=30, seed=0):
    x = design.initial_design(LOWER, UPPER, 6, seed)
    for it in range(20):
        y = noisy(x, 100 + it)
        em = fit_emulator(x, y, np.full(len(x), SE), LOWER, UPPER, seed=seed)
        result = calibrate(em, meas, LOWER, UPPER)
        sd = result["budget"]["simulation"]
        if sd <= target_sd or len(x) >= max_runs:
            return x, result, sd
        x = np.vstack([x, design.propose(em, meas, x, LOWER, UPPER, 2, SE**2)])
    return x, result, sd


def test_sequential_design_reaches_the_target_in_fewer_runs_than_the_grid():
    meas = meas_for(0.2)
    x, result, sd = _design_loop(meas, 0.002)
    assert sd <= 0.002
    assert 6 < len(x) < 30  # it had to add runs, and needed fewer than the 5 x 6 grid
    assert abs(result["mu_r_median"] - 0.2) < 0.015
    # the runs it added sit near the valley at the sliding test's mu, not all over the box
    added = x[6:]
    near = np.abs(added[:, 0] - meas.mu) <= 2 * meas.mu_pm + 0.02
    assert near.mean() >= 0.5
    # no point twice (a repeated name would be the same run, no new information)
    assert len(np.unique(x, axis=0)) == len(x)


def test_initial_design_fills_the_box_on_the_snapping_grid():
    pts = design.initial_design(LOWER, UPPER, 6, 7)
    assert len(pts) == 6
    assert np.all(pts >= LOWER) and np.all(pts <= UPPER)
    assert np.allclose(pts / design.STEP, np.round(pts / design.STEP))
    # one point per sixth of each range (Latin hypercube)
    for d in range(2):
        bins = np.floor((pts[:, d] - LOWER[d]) / (UPPER[d] - LOWER[d]) * 6 - 1e-9).clip(0, 5)
        assert len(set(bins)) >= 5  # snapping may merge two neighbours at most


def test_the_sliding_prior_pools_both_weights():
    mu, sd, why = sliding_prior([{"mu": "0.23", "mu_pm": "0.071"}, {"mu": "0.21", "mu_pm": "0.063"}], "Table 1")
    assert 0.21 < mu < 0.23 and 0.063 < sd < 0.071 and "pooled" in why
    glass = read_measurements(layered_config()["calibration"])
    assert glass.mu_star == 0.46 and glass.mu_star_pm == 0.02 and glass.mu == pytest.approx(mu)


@pytest.mark.parametrize("experiment, words", [
    ({"mu_star": 0.46}, "must be given"),
    ({"mu_star": 0.46, "mu_star_pm": -0.02}, "> 0"),
    ({"mu_star": -0.1, "mu_star_pm": 0.02}, "> 0"),
    ({"mu_star": 2.0, "mu_star_pm": 0.02}, "no sphere packing"),
    ({"file": "data/experimental/missing/shear.yaml"}, "no such config file"),
])
def test_bad_measurements_are_refused_before_any_run(experiment, words):
    cfg = layered_config(REPO / "config" / "smoke.yaml")
    cfg["calibration"]["experiment"] = experiment
    with pytest.raises(ConfigError, match=words):
        validate_config(cfg)


def test_a_sweep_outside_the_calibration_range_is_refused():
    cfg = layered_config(REPO / "config" / "smoke.yaml")
    cfg["sweep"]["mu"] = [0.15, 0.9]
    with pytest.raises(ConfigError, match="sweep.mu"):
        validate_config(cfg)


def _fake_run(path, mu, mu_r, status, mu_star=0.4, sem=0.004):
    import json

    import xarray as xr

    attrs = {"run_name": f"r{mu}_{mu_r}", "status": status, "status_reason": "" if status == "ok" else "fix halt",
             "run_parameters": json.dumps({"sliding_friction": mu, "rolling_friction": mu_r}), "cpu_time_s": 1.0}
    if status == "ok":
        attrs.update(steady_mu_star_zz_mean=mu_star, steady_mu_star_zz_sem=sem)
    xr.Dataset(attrs=attrs).to_netcdf(path)
    return path


def test_an_unstable_run_is_left_out_and_never_proposed_again(tmp_path):
    """A run that blew up is not a point of the emulator (its reason is kept), and the design
    does not send the same pair again."""
    from shearcal.calibration.runs import observations

    x = grid_points(3, 3)
    paths = [_fake_run(tmp_path / f"{i}.nc", a, b, "ok", float(surface([(a, b)])[0])) for i, (a, b) in enumerate(x)]
    paths.append(_fake_run(tmp_path / "bad.nc", 0.23, 0.2, "unstable"))
    obs = observations(paths, "tau_over_sigma_zz")
    assert len(obs["y"]) == 9 and obs["left_out"] == [{"run": "r0.23_0.2", "status": "unstable", "reason": "fix halt"}]
    assert (0.23, 0.2) in {tuple(p) for p in obs["x_tried"]}
    em = fit_emulator(obs["x"], obs["y"], obs["se"], LOWER, UPPER)
    new = design.propose(em, meas_for(0.2), obs["x_tried"], LOWER, UPPER, 4, SE**2)
    assert (0.23, 0.2) not in {tuple(np.round(p, 6)) for p in new}


def test_the_e_report_line_inverts_to_the_known_root():
    from shearcal.core.statistics import invert_line

    x = np.array([0.15, 0.2, 0.25])
    root, se, slope = invert_line(x, 0.3 + 0.6 * x, np.full(3, 0.002), 0.43)
    assert root == pytest.approx((0.43 - 0.3) / 0.6) and slope == pytest.approx(0.6)
    # the SE follows the runs' SEs: four times their noise, four times the SE
    root4, se4, _ = invert_line(x, 0.3 + 0.6 * x, np.full(3, 0.008), 0.43)
    assert se4 == pytest.approx(4 * se) and se > 0


@pytest.mark.parametrize("top, extrapolated", [(0.2, True), (0.4, False)])
def test_a_grid_that_stops_below_the_answer_says_its_crossing_is_an_extrapolation(tmp_path, top, extrapolated):
    """The sweep's own calibration when the answer (mu_r ~ 0.25 here) lies past the grid's last
    mu_r column: the GP's crossing there is not data, and sweep.md says so (not when the grid
    holds the answer)."""
    import json

    import xarray as xr

    from shearcal.calibration.stage import run_sweep
    from shearcal.core.config import load_config
    from shearcal.workflow_support import calibration_settings_of

    mus, murs = [0.15, 0.25, 0.35], [float(v) for v in np.linspace(0.0, top, 5)]
    cfg = load_config(REPO / "config/config.yaml")
    cfg["sweep"] = {"mu": mus, "mu_r": murs}
    cfg["calibration"]["experiment"] = {"mu_star": float(surface([(0.25, 0.25)])[0]), "mu_star_pm": 0.01}
    cfg["calibration"]["sliding"] = {"mu": 0.25, "mu_pm": 0.03}
    settings = calibration_settings_of(cfg, "sweep")
    paths = []
    for i, (a, b) in enumerate((a, b) for a in mus for b in murs):
        m = float(surface([(a, b)])[0])
        attrs = {"run_name": f"r{i}", "status": "ok", "status_reason": "", "cpu_time_s": 1.0,
                 "run_parameters": json.dumps({"sliding_friction": a, "rolling_friction": b})}
        for attr in ("steady_mu_star", "steady_mu_star_zz", "steady_solid_fraction", "steady_coordination"):
            attrs.update({f"{attr}_mean": m, f"{attr}_sem": SE})
        paths.append(tmp_path / f"r{i}.nc")
        xr.Dataset(attrs=attrs).to_netcdf(paths[-1])
    ds = run_sweep(settings, paths, tmp_path / "sweep.nc", tmp_path / "sweep.md", tmp_path / "figure7.png")
    text = (tmp_path / "sweep.md").read_text()
    assert ds.attrs["grid_extrapolated"] == int(extrapolated)
    assert ("the emulator's extrapolation past its runs" in text) == extrapolated
    if not extrapolated:  # the grid holds the answer: its calibration finds it
        assert ds.attrs["grid_mu_r_median"] == pytest.approx(0.25, abs=0.03)


@pytest.mark.parametrize("value, words", [
    ({"value": 0.8, "pm": 0.005, "source": "x"}, "0.8"),             # denser than any sphere packing
    ({"value": 0.59, "pm": 0.0, "source": "x"}, "pm"),              # no uncertainty
    ({"value": 0.59, "pm": 0.005}, "source"),                       # where it comes from: required
])
def test_a_bad_solid_fraction_is_refused_before_any_run(value, words):
    cfg = layered_config(REPO / "config/config.yaml")
    cfg["calibration"]["sheared_solid_fraction"] = value
    with pytest.raises(ConfigError, match="sheared_solid_fraction") as err:
        validate_config(cfg)
    assert words in str(err.value)


def test_the_largest_source_is_what_would_tighten_mu_r_most():
    """Halving a source of the budget (in quadrature): the largest gains most, and the line
    names it with the combined SD it would leave."""
    from shearcal.calibration.tightening import tightening, tightening_line

    budget = {"experiment": 0.06, "simulation": 0.007, "numerics": 0.04, "sliding_test": 0.05}
    rows = tightening(budget)
    assert [r["source"] for r in rows] == ["experiment", "sliding_test", "numerics", "simulation"]
    total = math.sqrt(sum(v**2 for v in budget.values()))
    assert rows[0]["combined"] == pytest.approx(total)
    assert rows[0]["combined_halved"] == pytest.approx(math.sqrt(total**2 - 0.06**2 + 0.03**2))
    line = tightening_line({**budget, "numerics": float("nan")})  # a NaN source is left out, not summed
    assert line.startswith("What would tighten this most: the experiment") and "FT4 repeats" in line
    assert f"{math.sqrt(0.06**2 + 0.007**2 + 0.05**2):.4f}" in line


def test_the_posterior_along_a_valley_is_negatively_correlated():
    x = grid_points()
    em = fit_emulator(x, noisy(x, 1), np.full(len(x), SE), LOWER, UPPER)
    result = calibrate(em, meas_for(0.15, mu_pm=0.08), LOWER, UPPER)
    assert result["status"] == "ok" and result["correlation"] < -0.5  # more mu, less mu_r for the same mu*
    narrow = calibrate(em, meas_for(0.15, mu_pm=0.005), LOWER, UPPER)  # a sliding test that pins mu
    assert abs(narrow["correlation"]) < abs(result["correlation"])
