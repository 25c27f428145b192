"""From the emulator and the measurements to the calibrated pair, with its uncertainty budget.

Posterior over (mu, mu_r) on a grid: likelihood N(mu*_exp | m(mu, mu_r), pm_exp^2 + s^2(mu, mu_r))
(m, s: the emulator's mean and SD), prior N(mu_sliding, sd_sliding) on mu, flat on mu_r within
the swept range. The calibrated mu_r is the posterior of mu_r at the sliding test's mu (its
median and 68%/95% intervals); the marginal over mu's prior is reported beside it. The budget
splits the spread of mu_r by source: the experiment's +-, the emulator (simulation noise and
interpolation), the sliding test's +- (moving along the valley) and the numerics' predicted
bias.
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

from shearcal.calibration.emulator import Emulator
from shearcal.core.measurements import Measurements

GRID = (81, 101)  # points in mu and mu_r


def grid(lower, upper, n=GRID) -> tuple[np.ndarray, np.ndarray]:
    return np.linspace(lower[0], upper[0], n[0]), np.linspace(lower[1], upper[1], n[1])


def quantiles(values: np.ndarray, density: np.ndarray, qs=(0.025, 0.16, 0.5, 0.84, 0.975)) -> dict:
    """Quantiles of a density on a grid (trapezoid CDF, linear interpolation)."""
    density = np.clip(np.asarray(density, float), 0.0, None)
    cdf = np.concatenate([[0.0], np.cumsum(0.5 * (density[1:] + density[:-1]) * np.diff(values))])
    if cdf[-1] <= 0:
        return {q: float("nan") for q in qs}
    cdf /= cdf[-1]
    return {q: float(np.interp(q, cdf, values)) for q in qs}


def crossing(values: np.ndarray, curve: np.ndarray, target: float) -> float:
    """The first value where ``curve`` reaches ``target`` (linear between grid points); NaN if never."""
    d = np.asarray(curve, float) - target
    hit = np.nonzero(np.signbit(d[:-1]) != np.signbit(d[1:]))[0]
    if d[0] == 0:
        return float(values[0])
    if not len(hit):
        return float("nan")
    i = hit[0]
    return float(values[i] + (values[i + 1] - values[i]) * d[i] / (d[i] - d[i + 1]))


def posterior(em: Emulator, meas: Measurements, mu_values, mu_r_values) -> dict:
    """Emulator mean/SD and the normalised posterior on the (mu, mu_r) grid."""
    mu_g, mur_g = np.meshgrid(mu_values, mu_r_values, indexing="ij")
    mean, sd = em.predict(np.column_stack([mu_g.ravel(), mur_g.ravel()]))
    mean, sd = mean.reshape(mu_g.shape), sd.reshape(mu_g.shape)
    var = meas.mu_star_pm**2 + sd**2
    log_like = -0.5 * (meas.mu_star - mean) ** 2 / var - 0.5 * np.log(2 * math.pi * var)
    log_prior = stats.norm.logpdf(mu_values, meas.mu, meas.mu_pm)[:, None]
    log_post = log_like + log_prior
    post = np.exp(log_post - log_post.max())
    post /= np.trapezoid(np.trapezoid(post, mu_r_values, axis=1), mu_values)
    marg_mu, marg_mur = np.trapezoid(post, mu_r_values, axis=1), np.trapezoid(post, mu_values, axis=0)
    return {"mean": mean, "sd": sd, "log_likelihood": log_like, "posterior": post,
            "marginal_mu_r": marg_mur, "marginal_mu": marg_mu,
            "correlation": correlation(post, mu_values, mu_r_values)}


def moments(values: np.ndarray, density: np.ndarray) -> tuple[float, float]:
    """Mean and SD of a normalised density on a grid (trapezoid rule)."""
    mean = float(np.trapezoid(values * density, values))
    return mean, float(math.sqrt(max(np.trapezoid((values - mean) ** 2 * density, values), 0.0)))


def correlation(post: np.ndarray, mu_values: np.ndarray, mu_r_values: np.ndarray) -> float:
    """The correlation of mu and mu_r under a normalised posterior on the (mu, mu_r) grid:
    strongly negative along a valley of equivalent pairs."""
    (e_mu, sd_mu) = moments(mu_values, np.trapezoid(post, mu_r_values, axis=1))
    (e_mur, sd_mur) = moments(mu_r_values, np.trapezoid(post, mu_values, axis=0))
    mu_g, mur_g = np.meshgrid(mu_values, mu_r_values, indexing="ij")
    cov = np.trapezoid(np.trapezoid(post * (mu_g - e_mu) * (mur_g - e_mur), mu_r_values, axis=1), mu_values)
    return float(cov / (sd_mu * sd_mur)) if sd_mu > 0 and sd_mur > 0 else float("nan")


def _curve_at(em: Emulator, mu: float, mu_r_values) -> tuple[np.ndarray, np.ndarray]:
    return em.predict(np.column_stack([np.full(len(mu_r_values), mu), mu_r_values]))


def simulation_spread(em: Emulator, meas: Measurements, mu_r_values, n_samples: int = 400, seed: int = 1) -> dict:
    """The emulator's part of mu_r's uncertainty at the sliding test's mu: the SD of where joint
    draws of the emulated curve mu*(mu_sliding, mu_r) cross mu*_exp (the experiment held at its
    value). Draws that never cross are counted, not dropped silently."""
    x = np.column_stack([np.full(len(mu_r_values), meas.mu), mu_r_values])
    draws = em.sample(x, n_samples, seed=seed)
    roots = np.array([crossing(mu_r_values, draws[:, j], meas.mu_star) for j in range(n_samples)])
    ok = np.isfinite(roots)
    return {"sd": float(np.std(roots[ok], ddof=1)) if ok.sum() > 2 else float("nan"),
            "fraction_not_crossing": float(1 - ok.mean())}


def _edge(values, curve, target, if_above: float, if_below: float) -> float:
    """A band edge: where ``curve`` crosses ``target``, or the range's end the band runs into."""
    r = crossing(values, curve, target)
    if np.isfinite(r):
        return r
    return if_above if np.all(curve > target) else if_below if np.all(curve < target) else float("nan")


def valley(em: Emulator, meas: Measurements, mu_values, mu_r_values) -> dict:
    """The iso-line m(mu, mu_r) = mu*_exp and its band (where m is within one combined SD,
    sqrt(pm^2 + s^2), of mu*_exp): mu_r against mu. The line is NaN where the swept range does
    not reach mu*_exp; a band edge beyond the range is the range's end."""
    centre, low, high = [], [], []
    lo, hi = float(mu_r_values[0]), float(mu_r_values[-1])
    for mu in mu_values:
        m, s = _curve_at(em, mu, mu_r_values)
        band = np.sqrt(meas.mu_star_pm**2 + s**2)
        centre.append(crossing(mu_r_values, m, meas.mu_star))
        # mu* rises with mu_r: the band's upper mu* edge is reached at the lower mu_r
        low.append(_edge(mu_r_values, m + band, meas.mu_star, lo, float("nan")))
        high.append(_edge(mu_r_values, m - band, meas.mu_star, float("nan"), hi))
    return {"mu_r": np.array(centre), "mu_r_low": np.array(low), "mu_r_high": np.array(high)}


def target_spread(mu_r_values, curve, target: float, sd: float, n: int = 201) -> tuple[float, float]:
    """SD of where ``curve`` crosses a target drawn from N(target, sd) (normal quantiles), and
    the fraction of targets it never reaches in the range."""
    z = stats.norm.ppf((np.arange(n) + 0.5) / n)
    roots = np.array([crossing(mu_r_values, curve, target + sd * k) for k in z])
    ok = np.isfinite(roots)
    return (float(np.std(roots[ok], ddof=1)) if ok.sum() > 2 else float("nan")), float(1 - ok.mean())


def _half_shift(mu_r_values, curve, target: float, bias: float, root: float) -> float:
    """Half the crossing's shift between target -+ bias; a side beyond the range counts as the
    other side's shift (the curve is about straight over a small bias)."""
    up, down = crossing(mu_r_values, curve, target + bias), crossing(mu_r_values, curve, target - bias)
    shifts = [abs(r - root) for r in (up, down) if math.isfinite(r)]
    return float(np.mean(shifts)) if shifts and bias > 0 else (0.0 if bias == 0 else float("nan"))


def calibrate(em: Emulator, meas: Measurements, lower, upper, numerics_mu_star_error: float = 0.0,
              n_samples: int = 400) -> dict:
    """The calibrated pair and everything reported about it (see the module docstring)."""
    mu_values, mu_r_values = grid(lower, upper)
    post = posterior(em, meas, mu_values, mu_r_values)
    out: dict = {"grid_mu": mu_values, "grid_mu_r": mu_r_values, **post,
                 "valley": valley(em, meas, mu_values, mu_r_values)}
    m, s = _curve_at(em, meas.mu, mu_r_values)
    reach = np.sqrt(meas.mu_star_pm**2 + s**2)
    if not (lower[0] <= meas.mu <= upper[0]):
        out.update(status="unreachable", reason=f"the sliding test's mu = {meas.mu:.3g} lies outside the swept mu "
                                                f"range [{lower[0]:g}, {upper[0]:g}]")
        return out
    if meas.mu_star > np.max(m + 2 * reach) or meas.mu_star < np.min(m - 2 * reach):
        out.update(status="unreachable",
                   reason=(f"mu*_exp = {meas.mu_star:.3g} is not reachable in the swept range: at mu = {meas.mu:.3g} "
                           f"the emulated mu* spans {np.min(m):.3f} to {np.max(m):.3f} (mu_r {lower[1]:g} to {upper[1]:g})"))
        return out
    root = crossing(mu_r_values, m, meas.mu_star)
    if not math.isfinite(root):
        # the band may reach, the emulated mean does not: an interval there would be the range's
        # cut, not a calibration
        side = "more" if meas.mu_star > m[-1] else "less"
        out.update(status="unreachable",
                   reason=(f"mu*_exp = {meas.mu_star:.3g} is not reachable in the swept range: at mu = {meas.mu:.3g} the "
                           f"emulated mu* runs from {m[0]:.3f} (mu_r {lower[1]:g}) to {m[-1]:.3f} (mu_r {upper[1]:g}); it "
                           f"needs {side} rolling resistance than the range holds (widen calibration.mu_r_range)"))
        return out
    # posterior of mu_r at the sliding test's mu (experiment and emulator variance in the likelihood)
    var = meas.mu_star_pm**2 + s**2
    conditional = np.exp(-0.5 * (meas.mu_star - m) ** 2 / var) / np.sqrt(var)
    q = quantiles(mu_r_values, conditional)
    qm = quantiles(mu_r_values, post["marginal_mu_r"])
    slope = float(np.interp(root, mu_r_values, np.gradient(m, mu_r_values))) if math.isfinite(root) else float("nan")
    sim = simulation_spread(em, meas, mu_r_values, n_samples)
    # the sliding test's part: the valley's mu_r over mu's prior
    w = stats.norm.pdf(mu_values, meas.mu, meas.mu_pm)
    v = out["valley"]["mu_r"]
    ok = np.isfinite(v)
    sliding_sd = float(np.sqrt(np.sum(w[ok] * (v[ok] - np.sum(w[ok] * v[ok]) / w[ok].sum()) ** 2) / w[ok].sum())) \
        if ok.sum() > 2 else float("nan")
    out.update(
        status="ok", reason="",
        mu_r_median=q[0.5], mu_r_68=(q[0.16], q[0.84]), mu_r_95=(q[0.025], q[0.975]),
        mu_r_marginal_median=qm[0.5], mu_r_marginal_68=(qm[0.16], qm[0.84]), mu_r_marginal_95=(qm[0.025], qm[0.975]),
        mu_r_root=root, slope_dmu_star_dmu_r=slope,
        # at the edge of the range, the interval is cut by the prior's bounds: say so
        at_range_edge=bool(q[0.025] <= mu_r_values[1] or q[0.975] >= mu_r_values[-2]),
        budget={
            # the mean curve's crossing as mu*_exp spreads by its +- (not pm / slope: the curve
            # need not be straight over that range)
            "experiment": target_spread(mu_r_values, m, meas.mu_star, meas.mu_star_pm)[0],
            "simulation": sim["sd"],
            "sliding_test": sliding_sd,
            # a bias bound, not an SD: half the crossing's shift between mu*_exp -+ the bound
            "numerics": _half_shift(mu_r_values, m, meas.mu_star, numerics_mu_star_error, root),
        },
        simulation_fraction_not_crossing=sim["fraction_not_crossing"],
    )
    return out
