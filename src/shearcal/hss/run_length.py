"""Run length from statistics: shear in chunks until the standard error of mu* is small enough.

One rule, used live (``shearcal.hss`` stops a chunked run with it) and in replay (the saving
is measured by applying the same rule to the prefixes of a long fixed-length run):

    stop after a chunk when the steady window (MSER-5 start after steady_strain_min) spans at
    least 0.9 ``min_window`` strain and the standard error of mu* over it, from blocks of at
    least 0.2 strain (>= 8 of them, so >= 1.6 strain of window; shorter blocks are biased low,
    see shearcal.statistics), is <= the target;
    otherwise shear one more chunk, never beyond the run's ``strain`` (the maximum).

Chunks are planned in nominal strain, gamma_dot x t (what the step count fixes); the steady
window is measured in the integrated true strain of the series, as everywhere else.

"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from shearcal.core import statistics as st
from shearcal.hss.output import steady_statistics


# strain per chunk when a run sets adaptive_sem_target but not adaptive_chunk_strain (a schema
# default would enter every run's settings, and with them its name and physics)
DEFAULT_CHUNK_STRAIN = 0.5


def chunk_strain(run: dict) -> float:
    return float(run.get("adaptive_chunk_strain", DEFAULT_CHUNK_STRAIN))


@dataclass(frozen=True)
class StopDecision:
    stop: bool
    strain: float  # nominal strain reached, gamma_dot t
    mu_star_sem: float
    window_strain: float  # length of the steady window
    reason: str


def nominal_strain(ds: xr.Dataset, shear_rate: float) -> float:
    """gamma_dot t at the last row of the series (0 for an empty one)."""
    return float(ds["time"].values[-1]) * shear_rate if ds.sizes.get("time", 0) else 0.0


def decide(ds: xr.Dataset, shear_rate: float, steady_strain_min: float, sem_target: float, min_window: float,
           max_strain: float) -> StopDecision:
    """Whether a chunked run whose series so far is ``ds`` has run long enough."""
    strain = nominal_strain(ds, shear_rate)
    true_end = float(ds["strain"].values[-1]) if ds.sizes.get("time", 0) else 0.0
    sem, window = math.nan, 0.0
    if true_end > steady_strain_min:
        g = ds["strain"].values
        start = st.steady_window_start(g, ds["mu_star"].values, steady_strain_min)
        if start < len(g) - 1:
            window = true_end - float(g[start])
            sem = st.strain_blocked_standard_error(ds["mu_star"].values[start:], float(np.median(np.diff(g[start:]))))
    # 0.9: the detected start lies a little after steady_strain_min; that must not cost a chunk
    if window >= 0.9 * min_window and sem <= sem_target:
        return StopDecision(True, strain, sem, window,
                            f"SE(mu*) = {sem:.2g} <= {sem_target:.2g} over {window:.2f} strain")
    if strain >= max_strain - 1e-9:
        return StopDecision(True, strain, sem, window,
                            f"maximum strain {max_strain:g} reached with SE(mu*) = {sem:.2g}")
    return StopDecision(False, strain, sem, window, "")


def next_chunk_strain(strain_done: float, steady_strain_min: float, chunk: float, max_strain: float) -> float:
    """Strain at the end of the next chunk, on the grid steady_strain_min + k chunk (k >= 1), so that
    the step rounding of one chunk does not shift the next."""
    k = max(0, math.floor((strain_done - steady_strain_min) / chunk + 1e-6))
    return min(steady_strain_min + chunk * (k + 1), max_strain)


def replay(ds: xr.Dataset, shear_rate: float, steady_strain_min: float, sem_target: float, chunk: float,
           min_window: float, max_strain: float | None = None) -> StopDecision:
    """Apply the rule to the prefixes of a finished run: where would a chunked run have stopped?"""
    strain = ds["time"].values * shear_rate
    end = float(strain[-1]) if max_strain is None else min(max_strain, float(strain[-1]))
    done = 0.0
    while True:
        done = next_chunk_strain(done, steady_strain_min, chunk, end)
        # a live chunk ends on the first output row at or past its target (steps are rounded up)
        reached = np.flatnonzero(strain >= done - 1e-6 * chunk)
        prefix = ds.isel(time=slice(0, (reached[0] if len(reached) else len(strain) - 1) + 1))
        d = decide(prefix, shear_rate, steady_strain_min, sem_target, min_window, end)
        if d.stop:
            return d


def saving_table(ds: xr.Dataset, shear_rate: float, steady_strain_min: float, chunk: float,
                 targets: list[float], fixed_strain: float = 11.0) -> list[dict]:
    """Replay the rule on one long run for several SE targets: where each would stop, and its
    cost against a fixed-length run of ``fixed_strain`` (the paper's 11).

    Also the target "as good as the fixed run": the SE a fixed_strain run would reach, from this
    run's blocked SE scaled by sqrt(window / fixed window) (uncorrelated blocks).
    """
    stats = steady_statistics(ds, steady_strain_min)
    start = stats["steady_start_strain"]
    steady = ds.where(ds["strain"] >= start, drop=True)
    g = steady["strain"].values
    sem = st.strain_blocked_standard_error(steady["mu_star"].values, float(np.median(np.diff(g))))
    window = float(g[-1]) - start
    equal = sem * math.sqrt(window / max(fixed_strain - start, 1e-9))
    rows = []
    for label, target in [*(("target", t) for t in targets), ("equal to a fixed run", equal)]:
        d = replay(ds, shear_rate, steady_strain_min, target, chunk, chunk)
        reached = d.stop and d.mu_star_sem <= target
        rows.append({
            "sem_target": target, "kind": label, "stop_strain": d.strain if reached else math.nan,
            "sem_at_stop": d.mu_star_sem, "fixed_strain": fixed_strain,
            "cost_fraction_of_fixed": d.strain / fixed_strain if reached else math.nan,
            "note": d.reason if reached else f"not reached within this run's {d.strain:.2f} strain",
        })
    return rows
