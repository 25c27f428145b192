"""Run length from statistics: shear in chunks until the standard error of mu* is small enough.

One rule, used live (``shearcal.hss`` stops a chunked run with it) and in replay (the saving
is measured by applying the same rule to the prefixes of a long fixed-length run):

    stop after a chunk when the steady window (MSER-5 start after steady_strain_min) spans at
    least 0.9 ``min_window`` strain and the blocked standard error of mu* over it is <= the target;
    otherwise shear one more chunk, never beyond the run's ``strain`` (the maximum).

Chunks are planned in nominal strain, gamma_dot x t (what the step count fixes); the steady
window is measured in the integrated true strain of the series, as everywhere else.

``min_window`` guards the blocked SE, which is biased low on a short window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from .hss_output import steady_statistics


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
    stats = steady_statistics(ds, steady_strain_min) if true_end > steady_strain_min else {}
    sem = float(stats.get("mu_star_sem", math.nan))
    window = true_end - float(stats.get("steady_start_strain", true_end))
    # 0.9: the detected start lies a little after steady_strain_min; that must not cost a chunk
    if window >= 0.9 * min_window and stats.get("steady_samples", 0) >= 20 and sem <= sem_target:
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
