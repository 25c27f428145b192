"""Block averaging and steady-state detection on series with known answers."""

import numpy as np
import pytest

from shearcal.core import statistics as st


def ar1(n, phi, sigma, rng):
    x = np.empty(n)
    x[0] = rng.normal(0, sigma / np.sqrt(1 - phi**2))
    noise = rng.normal(0, sigma, n)
    for i in range(1, n):
        x[i] = phi * x[i - 1] + noise[i]
    return x


def test_blocked_error_of_correlated_series_matches_theory():
    # AR(1): SE of the mean -> sigma/(1-phi)/sqrt(n) for n >> correlation time.
    rng = np.random.default_rng(1)
    phi, sigma, n = 0.9, 1.0, 2**16
    x = ar1(n, phi, sigma, rng)
    expected = sigma / (1 - phi) / np.sqrt(n)
    se = st.blocked_standard_error(x)
    assert se == pytest.approx(expected, rel=0.25)
    naive = x.std(ddof=1) / np.sqrt(n)
    assert se > 2.5 * naive  # the naive error is far too small for correlated data


def test_blocked_error_of_white_noise_is_the_naive_one():
    rng = np.random.default_rng(2)
    x = rng.normal(size=4096)
    assert st.blocked_standard_error(x) == pytest.approx(1 / 64, rel=0.2)


def test_mser_finds_an_exponential_transient():
    rng = np.random.default_rng(3)
    t = np.arange(2000)
    x = 0.34 + 0.3 * np.exp(-t / 100) + rng.normal(0, 0.01, len(t))
    d = st.mser_truncation(x)
    assert 250 <= d <= 900  # transient 0.3 e^(-d/100) is below the noise after ~350 samples


def test_steady_window_respects_the_minimum_strain():
    strain = np.linspace(0, 5, 501)
    flat = np.full(501, 0.3)
    assert strain[st.steady_window_start(strain, flat, 1.0)] >= 1.0


def test_weighted_line_matches_numpy_and_its_covariance():
    x = np.array([0.0, 1.0, 2.0, 3.0])
    y = np.array([1.0, 3.1, 4.9, 7.2])
    sem = np.array([0.1, 0.2, 0.1, 0.3])
    coef, cov, chi2 = st.weighted_line(x, y, sem)
    ref, ref_cov = np.polyfit(x, y, 1, w=1 / sem, cov="unscaled")
    assert np.allclose(coef[::-1], ref) and np.allclose(cov[::-1, ::-1], ref_cov)
    assert chi2 == pytest.approx(np.sum(((y - coef[0] - coef[1] * x) / sem) ** 2))
