"""How often the calibration's stated intervals cover the truth: the closed loop on an analytic
surrogate of the HSS runs (known truth, simulated measurements, the real design and inversion).

The truth (a smooth Fig. 7-like surface over mu in [0.05, 0.45], mu_r in [0, 0.4])::

    mu*(mu, mu_r) = 0.12 + 0.30 mu / (mu + 0.12) + mu / (mu + 0.03) (0.70 mu_r - 0.25 mu_r^2)

rises slowly and saturating in mu (0.21 to 0.36 at mu_r = 0, as the sweep's tau/sigma_zz) and
nearly linearly in mu_r (slope 0.62 at mu = 0.22, mu_r = 0, 0.51 at mu_r = 0.25), 0.21 to 0.58
over the box (0.45 at the glass beads' sliding mu and mu_r = 0.25).

A surrogate run at (mu, mu_r) returns the truth + N(0, (scatter_factor * se)^2) and states the
standard error ``se`` (``RUN_SE`` = 0.003, what the real runs state): ``scatter_factor`` > 1 is
scatter beyond the stated SE (the replicas study, docs/measured/default_replicas.md, found the
real runs scattering more than they state, up to about twice).

One closed loop, for a hidden true pair (mu0, mu_r0): the experiment mu*_exp = truth(mu0, mu_r0)
+ N(0, pm^2) with pm the material's stated +- (the glass beads' FT4 file), the sliding test's mu_s
either mu0 exactly or mu0 + N(0, sd^2) with sd the glass beads' sliding-test SD; the calibration
is told pm and sd (as the pipeline is). Then the sequential design of
``shearcal.calibration.stage.run_iteration`` with the profile's ``calibration:`` settings: the
space-filling start, then batches until the simulation SD of mu_r <= target_sd_mu_r or the run or
iteration budget is spent; the last fit's ``calibrate()`` gives the intervals, and the loop records
whether mu_r0 lies in each (conditional at mu_s: ``mu_r_68``/``mu_r_95``; marginal over mu's
prior: ``mu_r_marginal_68``/``_95``). A calibration that states no interval (status
``unreachable``: mu_s outside the swept mu range, or mu*_exp not reached) is counted apart, not as
a cover or a miss.

With ``solid_fraction_pm`` a loop also measures a sheared solid fraction (issue 27.3): its truth

    phi(mu, mu_r) = 0.647 - 0.077 mu / (mu + 0.12) - 0.37 mu mu_r

(the default sweep's steady phi within RMS 0.003, docs/measured/default_sweep.md: it falls with mu
and, more slowly, with mu_r, so its iso-lines cross mu*'s valley at an angle), phi_exp = truth +
N(0, pm^2), the design's runs read it with SE ``RUN_SE_PHI``, and the joint posterior of
``shearcal.calibration.joint`` (mu*_exp, phi_exp and the sliding test) states intervals of mu and
mu_r, recorded as ``joint_*``. The design still follows mu*_exp alone.

Rule calibration_coverage runs it on the profile's ``calibration.coverage`` (in all);
``python -m shearcal.calibration.coverage --replications N --out coverage.md`` runs R
replications of every hidden pair (``hidden_pairs``) for both sliding-test cases and the scatter
factors 1 and 2, and writes the coverage table (Wilson 95 % intervals of each fraction).
"""

from __future__ import annotations

import argparse
import functools
import math
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
from scipy import stats

from shearcal.calibration import design, joint
from shearcal.calibration.emulator import fit_emulator
from shearcal.calibration.inversion import calibrate
from shearcal.core import atomic
from shearcal.core.config import load_config
from shearcal.core.measurements import Measurements, read_measurements

RUN_SE = 0.003  # the standard error a surrogate run states (the real runs state ~0.002-0.005)
RUN_SE_PHI = 0.0005  # and of its steady solid fraction (the sweep's runs: ~0.0003-0.001)

# hidden true pairs (mu0, mu_r0) across the profile's box, as fractions of its mu and mu_r
# ranges: in the default box ([0.05, 0.45] x [0, 0.4]) (0.10, 0.10), (0.12, 0.28), (0.22, 0.27),
# (0.30, 0.15), (0.40, 0.10), (0.38, 0.30), inside it by more than the 95 % interval's half-width
# in mu_r (~2 pm / slope ~ 0.08); the third is near the glass beads' own answer
PAIR_FRACTIONS = ((0.125, 0.25), (0.175, 0.70), (0.425, 0.675), (0.625, 0.375), (0.875, 0.25), (0.825, 0.75))


def hidden_pairs(cal: dict) -> tuple[tuple[float, float], ...]:
    """The hidden pairs of PAIR_FRACTIONS in the box of the ``calibration:`` section ``cal``."""
    lower, upper = _bounds(cal)
    return tuple(tuple(round(float(v), 6) for v in lower + np.array(f) * (upper - lower)) for f in PAIR_FRACTIONS)

SLIDING_CASES = ("exact", "drawn")  # mu_s = mu0, or mu_s ~ N(mu0, sd)
INTERVALS = ("mu_r_68", "mu_r_95", "mu_r_marginal_68", "mu_r_marginal_95")
JOINT_INTERVALS = ("joint_mu_68", "joint_mu_95", "joint_mu_r_68", "joint_mu_r_95")
NOMINAL = {"mu_r_68": 0.68, "mu_r_95": 0.95, "mu_r_marginal_68": 0.68, "mu_r_marginal_95": 0.95,
           "joint_mu_68": 0.68, "joint_mu_95": 0.95, "joint_mu_r_68": 0.68, "joint_mu_r_95": 0.95}


def truth(mu, mu_r) -> np.ndarray:
    """The surrogate's mu*(mu, mu_r) (the module docstring's formula)."""
    mu, mu_r = np.asarray(mu, float), np.asarray(mu_r, float)
    return 0.12 + 0.30 * mu / (mu + 0.12) + mu / (mu + 0.03) * (0.70 * mu_r - 0.25 * mu_r**2)


# phi = a - b mu / (mu + c) - d mu mu_r: a least-squares fit to the default sweep's steady phi
PHI_COEFFICIENTS = (0.647, 0.077, 0.12, 0.37)


def truth_solid_fraction(mu, mu_r) -> np.ndarray:
    """The surrogate's sheared solid fraction phi(mu, mu_r) (the module docstring's formula)."""
    a, b, c, d = PHI_COEFFICIENTS
    mu, mu_r = np.asarray(mu, float), np.asarray(mu_r, float)
    return a - b * mu / (mu + c) - d * mu * mu_r


def solid_fraction_formula() -> str:
    a, b, c, d = PHI_COEFFICIENTS
    return f"phi = {a:g} - {b:g} mu/(mu+{c:g}) - {d:g} mu mu_r"


def surrogate_runs(x, rng: np.random.Generator, se: float = RUN_SE,
                   scatter_factor: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Runs at ``x`` (n, 2): mu* = truth + N(0, (scatter_factor se)^2), and the SE each states."""
    x = np.atleast_2d(np.asarray(x, float))
    y = truth(x[:, 0], x[:, 1]) + scatter_factor * se * rng.standard_normal(len(x))
    return y, np.full(len(x), se)


def calibration_settings(config: dict | None = None) -> tuple[dict, Measurements]:
    """The profile's ``calibration:`` section (default profile: ``load_config()``) and the
    material's measurements it names (the experiment's +- and the sliding test's SD)."""
    cal = (config if config is not None else load_config())["calibration"]
    return cal, read_measurements(cal)


def _bounds(cal: dict) -> tuple[np.ndarray, np.ndarray]:
    return (np.array([cal["mu_range"][0], cal["mu_r_range"][0]], float),
            np.array([cal["mu_range"][1], cal["mu_r_range"][1]], float))


@functools.lru_cache(maxsize=8)
def _initial_design(lower: tuple, upper: tuple, n: int, seed: int) -> np.ndarray:
    """``design.initial_design``, kept: it is the same for every loop of a profile (its seed is the
    profile's) and its optimisation costs seconds."""
    points = design.initial_design(np.array(lower), np.array(upper), n, seed)
    points.flags.writeable = False
    return points


def sequential_calibration(cal: dict, meas: Measurements, rng: np.random.Generator, se: float = RUN_SE,
                           scatter_factor: float = 1.0) -> dict:
    """The sequential design of ``stage.run_iteration`` on surrogate runs (its stop rules, its
    batch and noise choices), then the calibration of every run: the last iteration's fit."""
    lower, upper = _bounds(cal)
    x = np.array(_initial_design(tuple(lower), tuple(upper), cal["initial_runs"], cal["seed"]))
    y, s = surrogate_runs(x, rng, se, scatter_factor)
    iteration = 0
    while True:
        iteration += 1
        em = fit_emulator(x, y, s, lower, upper, seed=cal["seed"])
        result = calibrate(em, meas, lower, upper, cal["numerics_predicted_mu_star_error"])
        sim = result.get("budget", {}).get("simulation", float("nan"))
        if result["status"] == "ok" and math.isfinite(sim) and sim <= cal["target_sd_mu_r"]:
            stop = "target"
        elif len(x) >= cal["max_runs"]:
            stop = "max_runs"
        elif iteration >= cal["max_iterations"]:
            stop = "max_iterations"
        else:
            batch = min(cal["batch"], cal["max_runs"] - len(x))
            new = design.propose(em, meas, x, lower, upper, batch, float(np.median(s) ** 2))
            if not len(new):
                stop = "no candidates"
            else:
                y_new, s_new = surrogate_runs(new, rng, se, scatter_factor)
                x, y, s = np.vstack([x, new]), np.concatenate([y, y_new]), np.concatenate([s, s_new])
                continue
        return {"result": result, "emulator": em, "x": x, "y": y, "se": s, "iterations": iteration,
                "stop": stop, "simulation_sd_mu_r": sim}


@dataclass
class LoopRecord:
    """One closed loop: the hidden pair, what was measured, what the calibration stated."""
    pair: int
    mu0: float
    mu_r0: float
    sliding: str
    scatter_factor: float
    replication: int
    mu_star_exp: float
    mu_s: float
    status: str
    runs: int
    iterations: int
    stop: str
    simulation_sd_mu_r: float
    mu_r_median: float = float("nan")
    mu_r_marginal_median: float = float("nan")
    width_68: float = float("nan")
    width_marginal_68: float = float("nan")
    excess_noise_sd: float = float("nan")
    mu_r_68: bool | None = None
    mu_r_95: bool | None = None
    mu_r_marginal_68: bool | None = None
    mu_r_marginal_95: bool | None = None
    no_interval_why: str = ""  # for a loop without an interval: NO_INTERVAL_KINDS' key
    # with a solid fraction (solid_fraction_pm): the joint posterior's intervals and widths
    joint_mu_68: bool | None = None
    joint_mu_95: bool | None = None
    joint_mu_r_68: bool | None = None
    joint_mu_r_95: bool | None = None
    joint_width_mu_68: float = float("nan")
    joint_width_mu_r_68: float = float("nan")
    joint_valley_broken: bool | None = None


# why a loop stated no interval (calibrate()'s reason, by kind): the first is refused by the
# workflow before any run (a sliding-test mu outside calibration.mu_range), the loops' box is fixed
NO_INTERVAL_KINDS = {"mu_outside": "the sliding test's mu outside the swept mu range",
                     "not_reached": "mu*_exp not reached at the sliding test's mu within the mu_r range"}


def _no_interval_kind(reason: str) -> str:
    return "mu_outside" if "lies outside the swept mu range" in reason else "not_reached"


def _draws(seed: int, pair: int, replication: int) -> tuple[float, float, np.random.SeedSequence]:
    """The replication's standard normal draws of the experiment and the sliding test, and the
    runs' noise stream: the same for every case and scatter factor (common random numbers)."""
    exp_seq, sliding_seq, runs_seq = np.random.SeedSequence([seed, pair, replication]).spawn(3)
    return (float(np.random.default_rng(exp_seq).standard_normal()),
            float(np.random.default_rng(sliding_seq).standard_normal()), runs_seq)


def _solid_fraction_stream(seed: int, pair: int, replication: int) -> np.random.Generator:
    """The solid fraction's own draws (its experiment, then its runs): a fourth child of the
    loop's seed, so that the first three (and every loop without it) stay as they were."""
    return np.random.default_rng(np.random.SeedSequence([seed, pair, replication]).spawn(4)[3])


def _joint(cal: dict, meas: Measurements, loop: dict, rec: "LoopRecord", pm: float, rng: np.random.Generator,
           scatter_factor: float) -> None:
    """The joint posterior of the loop's design with a measured solid fraction (module docstring)."""
    lower, upper = _bounds(cal)
    phi_exp = float(truth_solid_fraction(rec.mu0, rec.mu_r0)) + pm * rng.standard_normal()
    x = loop["x"]
    phi = truth_solid_fraction(x[:, 0], x[:, 1]) + scatter_factor * RUN_SE_PHI * rng.standard_normal(len(x))
    em_phi = fit_emulator(x, phi, np.full(len(x), RUN_SE_PHI), lower, upper, seed=cal["seed"])
    observables = [joint.Observable("bulk_friction", "mu*_exp", meas.mu_star, meas.mu_star_pm, loop["emulator"]),
                   joint.Observable("sheared_solid_fraction", "solid fraction", phi_exp, pm, em_phi)]
    prior = (meas.mu, meas.mu_pm)
    r = joint.joint_posterior(observables, prior, lower, upper)
    for key, true in (("mu", rec.mu0), ("mu_r", rec.mu_r0)):
        for level in ("68", "95"):
            lo, hi = r[f"{key}_{level}"]
            setattr(rec, f"joint_{key}_{level}", bool(lo <= true <= hi))
        setattr(rec, f"joint_width_{key}_68", r[f"{key}_68"][1] - r[f"{key}_68"][0])
    rec.joint_valley_broken = joint.valley_broken(r, prior)


def closed_loop(cal: dict, material: Measurements, mu0: float, mu_r0: float, sliding: str = "exact",
                scatter_factor: float = 1.0, seed: int = 0, pair: int = 0, replication: int = 0,
                stated_pm_factor: float = 1.0, se: float = RUN_SE,
                solid_fraction_pm: float | None = None) -> LoopRecord:
    """One closed loop for the hidden pair (mu0, mu_r0) (the module docstring). ``material``
    gives the experiment's +- (mu*_exp is drawn with it) and the sliding test's SD;
    ``stated_pm_factor`` scales the +- the calibration is told (1: the truth; < 1 a likelihood
    that claims too much, for tests that the loop can fail); ``solid_fraction_pm``: also a
    measured solid fraction with that +-, and the joint posterior's intervals."""
    if sliding not in SLIDING_CASES:
        raise ValueError(f"sliding = {sliding!r}: one of {SLIDING_CASES}")
    z_exp, z_sliding, runs_seq = _draws(seed, pair, replication)
    mu_star_exp = float(truth(mu0, mu_r0)) + material.mu_star_pm * z_exp
    mu_s = mu0 if sliding == "exact" else mu0 + material.mu_pm * z_sliding
    meas = Measurements("surrogate", mu_star_exp, material.mu_star_pm * stated_pm_factor, mu_s, material.mu_pm,
                        f"surrogate sliding test ({sliding})")
    loop = sequential_calibration(cal, meas, np.random.default_rng(runs_seq), se, scatter_factor)
    r = loop["result"]
    rec = LoopRecord(pair, mu0, mu_r0, sliding, scatter_factor, replication, mu_star_exp, mu_s, r["status"],
                     len(loop["x"]), loop["iterations"], loop["stop"], loop["simulation_sd_mu_r"],
                     excess_noise_sd=loop["emulator"].excess_noise_sd)
    if r["status"] != "ok":
        rec.no_interval_why = _no_interval_kind(r["reason"])
    else:
        rec.mu_r_median, rec.mu_r_marginal_median = r["mu_r_median"], r["mu_r_marginal_median"]
        rec.width_68 = r["mu_r_68"][1] - r["mu_r_68"][0]
        rec.width_marginal_68 = r["mu_r_marginal_68"][1] - r["mu_r_marginal_68"][0]
        for key in INTERVALS:
            lo, hi = r[key]
            setattr(rec, key, bool(lo <= mu_r0 <= hi))
    if solid_fraction_pm is not None:  # the joint posterior states intervals whatever the status
        _joint(cal, meas, loop, rec, solid_fraction_pm, _solid_fraction_stream(seed, pair, replication), scatter_factor)
    return rec


def wilson(k: int, n: int, confidence: float = 0.95) -> tuple[float, float]:
    """Wilson score interval of a binomial fraction k / n (scipy)."""
    if n == 0:
        return float("nan"), float("nan")
    ci = stats.binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
    return float(ci.low), float(ci.high)


def summarise(records: list[LoopRecord], by=("sliding", "scatter_factor")) -> list[dict]:
    """Coverage of each interval per group (``by``: record fields): covered / stated intervals,
    the fraction and its Wilson 95 % interval; loops without an interval counted apart."""
    groups: dict[tuple, list[LoopRecord]] = {}
    for rec in records:
        groups.setdefault(tuple(getattr(rec, b) for b in by), []).append(rec)
    rows = []
    for key in groups:  # in the order of the loops (the cases as given)
        recs = groups[key]
        ok = [r for r in recs if r.status == "ok"]
        row = {**dict(zip(by, key)), "loops": len(recs), "no_interval": len(recs) - len(ok),
               "mean_runs": float(np.mean([r.runs for r in recs])),
               "mean_width_68": float(np.mean([r.width_68 for r in ok])) if ok else float("nan"),
               "mean_width_marginal_68": float(np.mean([r.width_marginal_68 for r in ok])) if ok else float("nan"),
               "rms_error": float(np.sqrt(np.mean([(r.mu_r_median - r.mu_r0) ** 2 for r in ok]))) if ok else float("nan"),
               "rms_error_marginal": (float(np.sqrt(np.mean([(r.mu_r_marginal_median - r.mu_r0) ** 2 for r in ok])))
                                      if ok else float("nan")),
               "stopped_at_target": sum(r.stop == "target" for r in recs)}
        for name in INTERVALS:
            k = sum(bool(getattr(r, name)) for r in ok)
            row[name] = {"covered": k, "n": len(ok), "fraction": k / len(ok) if ok else float("nan"),
                         "wilson_95": wilson(k, len(ok))}
        stated = [r for r in recs if r.joint_mu_68 is not None]  # the joint posterior: every loop
        for name in JOINT_INTERVALS:
            k = sum(bool(getattr(r, name)) for r in stated)
            row[name] = {"covered": k, "n": len(stated), "fraction": k / len(stated) if stated else float("nan"),
                         "wilson_95": wilson(k, len(stated))}
        row["joint_mean_width_mu_68"] = float(np.mean([r.joint_width_mu_68 for r in stated])) if stated else float("nan")
        row["joint_mean_width_mu_r_68"] = (float(np.mean([r.joint_width_mu_r_68 for r in stated])) if stated
                                           else float("nan"))
        row["joint_valley_broken"] = sum(bool(r.joint_valley_broken) for r in stated)
        rows.append(row)
    return rows


def coverage(replications: int, pairs=None, sliding_cases=SLIDING_CASES, scatter_factors=(1.0, 2.0),
             seed: int = 0, config: dict | None = None, stated_pm_factor: float = 1.0, se: float = RUN_SE,
             progress=None, deadline: float | None = None, solid_fraction_pm: float | None = None) -> dict:
    """``replications`` closed loops of every pair (default: the box's ``hidden_pairs``), sliding-test case and scatter factor; the
    records and their coverage per (sliding case, scatter factor). ``deadline`` (time.monotonic):
    no replication is started after it (``replications_done`` says how many ran, all whole)."""
    cal, material = calibration_settings(config)
    pairs = hidden_pairs(cal) if pairs is None else pairs
    records = []
    done = 0
    for rep in range(replications):
        if deadline is not None and time.monotonic() > deadline:
            break
        for i, (mu0, mu_r0) in enumerate(pairs):
            for sliding in sliding_cases:
                for factor in scatter_factors:
                    records.append(closed_loop(cal, material, mu0, mu_r0, sliding, factor, seed, i, rep,
                                               stated_pm_factor, se, solid_fraction_pm))
                    if progress is not None:
                        progress(records[-1])
        done += 1
    return {"records": records, "summary": summarise(records), "calibration": cal, "material": material,
            "replications_done": done, "seed": seed, "stated_pm_factor": stated_pm_factor,
            "solid_fraction_pm": solid_fraction_pm}


def judgement(cell: dict, nominal: float) -> str:
    """A coverage fraction against its nominal level, by its Wilson 95 % interval: 'as stated'
    when the interval holds the nominal, else 'over' (conservative) or 'UNDER' (overconfident)."""
    if not cell["n"]:
        return "n/a"
    lo, hi = cell["wilson_95"]
    return "as stated" if lo <= nominal <= hi else ("over" if lo > nominal else "UNDER")


def _cell(c: dict) -> str:
    lo, hi = c["wilson_95"]
    return f"{c['fraction']:.2f} [{lo:.2f}, {hi:.2f}] ({c['covered']}/{c['n']})" if c["n"] else "n/a"


def coverage_markdown(out: dict, replications: int, wall_time_s: float | None = None) -> str:
    cal, material, records = out["calibration"], out["material"], out["records"]
    pairs = sorted({(r.pair, r.mu0, r.mu_r0) for r in records})
    lines = ["# Coverage of the calibration's stated mu_r intervals (analytic surrogate, closed loop)", "",
             "Truth: mu* = 0.12 + 0.30 mu/(mu+0.12) + mu/(mu+0.03) (0.70 mu_r - 0.25 mu_r^2) "
             "(shearcal.calibration.coverage.truth); a run states SE "
             f"{RUN_SE:g} and scatters by (factor x SE).",
             f"Experiment: mu*_exp = truth + N(0, {material.mu_star_pm:g}^2) (the material's +-); sliding test: "
             f"exact (mu_s = mu0) or drawn (mu_s ~ N(mu0, {material.mu_pm:.4f}^2)); the calibration is told both"
             + (f" (the +- times {out['stated_pm_factor']:g})." if out["stated_pm_factor"] != 1 else "."),
             f"Design: initial_runs {cal['initial_runs']}, batch {cal['batch']}, max_runs {cal['max_runs']}, "
             f"max_iterations {cal['max_iterations']}, target_sd_mu_r {cal['target_sd_mu_r']}, mu range "
             f"{cal['mu_range']}, mu_r range {cal['mu_r_range']}, seed {cal['seed']} (the profile's calibration:).",
             f"Hidden pairs (mu0, mu_r0): {', '.join(f'({a:g}, {b:g})' for _, a, b in pairs)}; "
             f"{replications} replication(s) each (draws seed {out['seed']}); {len(records)} loops"
             + (f" in {wall_time_s / 60:.1f} min." if wall_time_s is not None else "."), "",
             "Each cell: fraction covering mu_r0 [Wilson 95 %] (covered/stated). 'no interval': the calibration "
             "stated none (unreachable: mu_s outside the swept mu range or mu*_exp not reached), counted apart.", "",
             "| sliding test | unstated scatter | loops | no interval | cond. 68 % | cond. 95 % | marg. 68 % | "
             "marg. 95 % | mean runs | stopped at target | mean 68 % width (cond. / marg.) | RMS median - mu_r0 "
             "(cond. / marg.) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in out["summary"]:
        lines.append(f"| {row['sliding']} | {row['scatter_factor']:g} | {row['loops']} | {row['no_interval']} | "
                     + " | ".join(_cell(row[k]) for k in INTERVALS)
                     + f" | {row['mean_runs']:.1f} | {row['stopped_at_target']} | "
                       f"{row['mean_width_68']:.3f} / {row['mean_width_marginal_68']:.3f} | "
                       f"{row['rms_error']:.3f} / {row['rms_error_marginal']:.3f} |")
    missing = [r for r in records if r.status != "ok"]
    if missing:
        counts = {k: sum(r.no_interval_why == k for r in missing) for k in NO_INTERVAL_KINDS}
        lines += ["", f"No interval in {len(missing)} of {len(records)} loops: "
                  + "; ".join(f"{counts[k]} with {text}" for k, text in NO_INTERVAL_KINDS.items())
                  + ". The first kind the workflow refuses before any run (the config check: widen "
                    "calibration.mu_range); here the box stays the profile's while the sliding test is drawn."]
    lines += ["", "Each interval against its nominal level (Wilson 95 % interval of the fraction: 'as stated' holds "
              "the nominal, 'over' lies above it (conservative), 'UNDER' below it (overconfident)). The conditional "
              "interval is the headline (at the sliding test's mu); with a drawn sliding test the marginal is the one "
              "that carries its spread:", "",
              "| sliding test | unstated scatter | cond. 68 % | cond. 95 % | marg. 68 % | marg. 95 % |",
              "|---|---|---|---|---|---|"]
    for row in out["summary"]:
        lines.append(f"| {row['sliding']} | {row['scatter_factor']:g} | "
                     + " | ".join(judgement(row[k], NOMINAL[k]) for k in INTERVALS) + " |")
    if out.get("solid_fraction_pm") is not None:
        lines += ["", f"With a sheared solid fraction measured to +- {out['solid_fraction_pm']:g} (truth "
                  f"{solid_fraction_formula()}, shearcal.calibration.coverage.truth_solid_fraction; the runs "
                  f"state SE {RUN_SE_PHI:g}): the joint posterior of mu*_exp, phi_exp and the sliding test "
                  "(shearcal.calibration.joint), over every loop (it states intervals where the conditional states "
                  "none). Beside it, the marginal mu_r 68 % width of mu*_exp and the sliding test alone (above):", "",
                  "| sliding test | unstated scatter | loops | mu 68 % | mu 95 % | mu_r 68 % | mu_r 95 % | "
                  "mean 68 % width mu / mu_r (mu_r without phi) | valley broken |", "|---|---|---|---|---|---|---|---|---|"]
        for row in out["summary"]:
            lines.append(f"| {row['sliding']} | {row['scatter_factor']:g} | {row['joint_mu_68']['n']} | "
                         + " | ".join(f"{_cell(row[k])} {judgement(row[k], NOMINAL[k])}" for k in JOINT_INTERVALS)
                         + f" | {row['joint_mean_width_mu_68']:.3f} / {row['joint_mean_width_mu_r_68']:.3f} "
                           f"({row['mean_width_marginal_68']:.3f}) | {row['joint_valley_broken']} |")
    lines += ["", "Per hidden pair (conditional 68 % / 95 %, marginal 68 % / 95 %: covered/stated):", "",
              "| mu0 | mu_r0 | sliding test | unstated scatter | no interval | cond. 68 % | cond. 95 % | marg. 68 % "
              "| marg. 95 % | mean runs | median - mu_r0 (mean) |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for row in summarise(records, by=("pair", "sliding", "scatter_factor")):
        mu0, mu_r0 = next((a, b) for i, a, b in pairs if i == row["pair"])
        bias = [r.mu_r_median - r.mu_r0 for r in records if r.status == "ok" and r.pair == row["pair"]
                and r.sliding == row["sliding"] and r.scatter_factor == row["scatter_factor"]]
        lines.append(f"| {mu0:g} | {mu_r0:g} | {row['sliding']} | {row['scatter_factor']:g} | {row['no_interval']} | "
                     + " | ".join(f"{row[k]['covered']}/{row[k]['n']}" for k in INTERVALS)
                     + f" | {row['mean_runs']:.1f} | {np.mean(bias) if bias else float('nan'):+.4f} |")
    return "\n".join(lines) + "\n"


def write_coverage(out: dict, out_md: Path, out_csv: Path | None, wall_time_s: float) -> None:
    """The coverage table (Markdown) and, when asked, every loop's record (CSV)."""
    atomic.write_text(out_md, coverage_markdown(out, out["replications_done"], wall_time_s))
    if out_csv is not None:
        atomic.write_csv(out_csv, [asdict(r) for r in out["records"]])


def coverage_stage(settings: dict, out_md: Path, out_csv: Path) -> dict:
    """Rule calibration_coverage: the profile's ``calibration.coverage`` (replications, scatter
    factors, seed) on its own design and measurements (``settings``: the job's calibration
    settings, shearcal.workflow_support.calibration_settings_of)."""
    spec = settings["calibration"]["coverage"]
    if not spec:
        raise ValueError("calibration.coverage is not configured: nothing to run")
    start = time.monotonic()
    out = coverage(spec["replications"], scatter_factors=tuple(spec["scatter_factors"]), seed=spec["seed"],
                   config=settings, solid_fraction_pm=spec.get("solid_fraction_pm"))
    write_coverage(out, out_md, out_csv, time.monotonic() - start)
    return out


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m shearcal.calibration.coverage",
                                     description="coverage of the calibration's stated intervals on a surrogate")
    parser.add_argument("--replications", type=int, required=True, help="replications of every hidden pair")
    parser.add_argument("--out", type=Path, required=True, help="the Markdown table")
    parser.add_argument("--seed", type=int, default=0, help="seed of the experiment, sliding-test and run draws")
    parser.add_argument("--scatter-factors", type=float, nargs="+", default=[1.0, 2.0],
                        help="unstated scatter: runs scatter by factor x their stated SE")
    parser.add_argument("--records", type=Path, help="also write every loop's record (CSV)")
    parser.add_argument("--max-minutes", type=float, help="start no replication after this many minutes")
    args = parser.parse_args(argv)
    start = time.monotonic()
    done = [0]

    def progress(rec: LoopRecord) -> None:
        done[0] += 1
        print(f"{done[0]:5d} pair {rec.pair} rep {rec.replication} {rec.sliding:5s} x{rec.scatter_factor:g}: "
              f"{rec.status} runs {rec.runs} median {rec.mu_r_median:.3f} (true {rec.mu_r0:g}) "
              f"{time.monotonic() - start:.0f} s", flush=True)

    deadline = start + 60 * args.max_minutes if args.max_minutes else None
    out = coverage(args.replications, scatter_factors=tuple(args.scatter_factors), seed=args.seed, progress=progress,
                   deadline=deadline)
    write_coverage(out, args.out, args.records, time.monotonic() - start)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
