"""Steady-state detection and standard errors of correlated time series.

- Steady state: MSER-5 (White 1997; marginal standard error rule on batch means of 5), searched
  only after a minimum strain, so the start of the window is detected rather than assumed.
- Standard error: Flyvbjerg-Petersen blocking; the estimate is the largest blocked standard error
  over the levels that still hold >= 16 blocks (conservative against residual correlation).
"""

from __future__ import annotations

import numpy as np

FP_SE_METHOD = "Flyvbjerg-Petersen blocking: max SE over block levels with >= 16 blocks"
# an HSS run's stated SE (steady_standard_error)
SE_METHOD = ("strain blocking: blocks of >= 0.5 strain, >= 4 of them (a window shorter than 2 strain: 4 blocks), "
             "and at least the " + FP_SE_METHOD)
STEADY_METHOD = "MSER-5 truncation on mu_star, searched after steady_strain_min, at most half the series"


def mser_truncation(x: np.ndarray, batch: int = 5, max_fraction: float = 0.5) -> int:
    """Index where MSER-5 says the initial transient ends (0 if the series is too short)."""
    x = np.asarray(x, dtype=float)
    nb = len(x) // batch
    if nb < 4:
        return 0
    means = x[: nb * batch].reshape(nb, batch).mean(axis=1)
    best_d, best = 0, np.inf
    for d in range(int(nb * max_fraction) + 1):
        tail = means[d:]
        stat = tail.var() / len(tail) ** 2 if len(tail) > 1 else np.inf
        if stat < best:
            best, best_d = stat, d
    return best_d * batch


def blocked_standard_error(x: np.ndarray, min_blocks: int = 16) -> float:
    """Standard error of the mean of a correlated series by blocking (see module doc)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n < 2:
        return float("nan")
    best = x.std(ddof=1) / np.sqrt(n)
    blocks = x.copy()
    while len(blocks) // 2 >= min_blocks:
        m = len(blocks) // 2
        blocks = 0.5 * (blocks[: 2 * m : 2] + blocks[1 : 2 * m : 2])
        best = max(best, blocks.std(ddof=1) / np.sqrt(len(blocks)))
    return float(best)


# mu* decorrelates over ~0.15-0.3 strain in the default runs (blocked SE vs block length, N = 1000
# and 4000: it levels off at blocks of 0.16-0.31 strain). A standard error from shorter blocks is
# biased low: at 0.5 strain of window, 16 blocks of 0.03 strain gave half the true SE.
MIN_BLOCK_STRAIN = 0.2
MIN_STRAIN_BLOCKS = 8


def strain_blocked_standard_error(x: np.ndarray, strain_step: float, min_block_strain: float = MIN_BLOCK_STRAIN,
                                  min_blocks: int = MIN_STRAIN_BLOCKS) -> float:
    """Standard error of the mean from blocks of at least ``min_block_strain`` strain (and
    doubling, the largest over levels with >= ``min_blocks`` blocks); NaN when the series holds
    fewer than ``min_blocks`` such blocks, i.e. is too short to say."""
    x = np.asarray(x, dtype=float)
    size = max(1, int(np.ceil(min_block_strain / strain_step - 1e-9)))
    best = float("nan")
    while len(x) // size >= min_blocks:
        n = len(x) // size
        means = x[: n * size].reshape(n, size).mean(axis=1)
        se = float(means.std(ddof=1) / np.sqrt(n))
        best = se if not np.isfinite(best) else max(best, se)
        size *= 2
    return best


def steady_window_start(strain: np.ndarray, series: np.ndarray, steady_strain_min: float) -> int:
    """First index of the steady window: MSER-5 on the part after ``steady_strain_min``."""
    candidates = np.nonzero(np.asarray(strain) >= steady_strain_min)[0]
    if len(candidates) == 0:
        return len(strain)
    first = int(candidates[0])
    return first + mser_truncation(np.asarray(series)[first:])


def weighted_line(x, y, sem) -> tuple[np.ndarray, np.ndarray, float]:
    """Least-squares line y = c0 + c1 x weighted by 1/sem^2: coefficients, their covariance
    (from the stated SEs alone) and chi^2."""
    x, y, sem = (np.asarray(v, float) for v in (x, y, sem))
    w = 1.0 / sem**2
    A = np.column_stack([np.ones_like(x), x])
    cov = np.linalg.inv(A.T @ (A * w[:, None]))
    coef = cov @ (A.T @ (w * y))
    return coef, cov, float(np.sum(w * (y - A @ coef) ** 2))


def invert_line(x, y, sem, target: float) -> tuple[float, float, float]:
    """Where the weighted line through (x, y +- sem) reaches ``target``, its SE (propagated
    from the line's covariance) and the line's slope."""
    (c0, c1), cov, _ = weighted_line(x, y, sem)
    root = (target - c0) / c1
    grad = np.array([-1 / c1, -root / c1])
    return float(root), float(np.sqrt(grad @ cov @ grad)), float(c1)


def autocorrelation_standard_error(x: np.ndarray, window_factor: float = 5.0) -> float:
    """Standard error of the mean from the integrated autocorrelation time, sqrt(2 tau_int var / n),
    with Sokal's automatic window (the smallest W >= window_factor x tau_int(W)); NaN when no such
    window fits in a quarter of the series (too short to say)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n < 8:
        return float("nan")
    d = x - x.mean()
    f = np.fft.rfft(d, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    if acf[0] <= 0:
        return float("nan")
    acf /= acf[0]
    tau = 0.5 + np.cumsum(acf[1:])  # tau_int(W) for W = 1, 2, ...
    windows = np.nonzero(np.arange(1, n) >= window_factor * tau)[0]
    if len(windows) == 0 or windows[0] + 1 > n // 4:
        return float("nan")
    t = max(0.5, float(tau[windows[0]]))
    return float(np.sqrt(2.0 * t * x.var(ddof=1) / n))


# A run's stated SE (steady_statistics). Measured against replicas (docs/measured/
# default_replicas.md: 3 pairs x 8 packings on the calibration's base, N = 2000, 3 strain of
# window): Flyvbjerg-Petersen with >= 16 blocks (0.19-strain blocks there) read the scatter of the
# means 1.49x low (95 % 1.15-2.13; 2.1x at (0.45, 0.10)), 0.2-strain blocks 1.39x, 0.5-strain
# blocks 1.06x (0.82-1.52): mu* stays correlated well beyond 0.2 strain at high friction.
STEADY_BLOCK_STRAIN = 0.5
STEADY_MIN_BLOCKS = 4


def steady_standard_error(x: np.ndarray, strain_step: float) -> float:
    """The SE of a steady window's mean that a run states: blocks of >= STEADY_BLOCK_STRAIN
    strain (>= STEADY_MIN_BLOCKS of them; a shorter window is cut in STEADY_MIN_BLOCKS blocks,
    which may still read low), and never below the Flyvbjerg-Petersen SE."""
    x = np.asarray(x, dtype=float)
    if len(x) < 2 * STEADY_MIN_BLOCKS:
        return blocked_standard_error(x)
    block = min(STEADY_BLOCK_STRAIN, len(x) * strain_step / STEADY_MIN_BLOCKS)
    se = strain_blocked_standard_error(x, strain_step, block, STEADY_MIN_BLOCKS)
    fp = blocked_standard_error(x)
    return float(max(se, fp)) if np.isfinite(se) else fp
