"""The adaptive run-length rule (shearcal.run_length) on synthetic series with known answers,
and the stability limits per E."""

import math

import numpy as np
import pytest
import xarray as xr

from shearcal.hss import run_length
from shearcal.studies.stability import add_accuracy, largest_stable_fractions, limits_text

GD = 2.0  # 1/s


def white_noise_run(strain_end=11.0, d_strain=0.005, sigma=0.02, transient=0.8, seed=1):
    """mu* = 0.35 + white noise after an exponential transient from 0.6; strain = gamma_dot t."""
    rng = np.random.default_rng(seed)
    g = np.arange(0.0, strain_end + 1e-9, d_strain)
    mu = 0.35 + 0.25 * np.exp(-g / (transient / 4)) + rng.normal(0.0, sigma, g.size)
    return xr.Dataset({"mu_star": ("time", mu), "strain": ("time", g)}, coords={"time": ("time", g / GD)})


@pytest.fixture(autouse=True)
def only_mu_star(monkeypatch):
    # the synthetic series carries mu* only; the rule itself only looks at mu*
    import shearcal.hss.run_length as rl
    from shearcal.hss import output as hss_output

    monkeypatch.setattr(hss_output, "SUMMARY_VARIABLES", {"mu_star": "mu*"})
    monkeypatch.setattr(rl, "steady_statistics", hss_output.steady_statistics)


def test_white_noise_stops_where_the_standard_error_reaches_the_target():
    ds = white_noise_run()
    sigma, d_strain, target = 0.02, 0.005, 0.0025
    # uncorrelated samples: SE = sigma / sqrt(n), n = window / d_strain -> window ~ 0.32 strain,
    # so the rule's floor decides: 8 blocks of 0.2 strain after the steady start (~1.0), i.e.
    # the first chunk boundary with >= 1.6 strain of window
    d = run_length.replay(ds, GD, 1.0, target, 0.5, 0.5, 11.0)
    assert d.stop and d.strain == pytest.approx(3.0, abs=0.01)
    assert d.mu_star_sem <= target
    # a target 4x smaller needs 16x the samples: ~5.1 strain of window -> stops at the first
    # chunk boundary past 1.0 + 5.1 (allowing for the scatter of the blocked SE)
    tight = sigma / math.sqrt(5.0 / d_strain) * 0.999
    d2 = run_length.replay(ds, GD, 1.0, tight, 0.5, 0.5, 11.0)
    assert 5.5 <= d2.strain <= 8.0 and d2.mu_star_sem <= tight


def test_unreachable_target_stops_at_the_maximum():
    ds = white_noise_run(strain_end=3.0)
    d = run_length.replay(ds, GD, 1.0, 1e-6, 0.5, 0.5, 3.0)
    assert d.stop and d.strain == pytest.approx(3.0, abs=0.01) and "maximum strain" in d.reason


def test_short_window_cannot_claim_a_small_error():
    """Correlated mu* (AR(1), correlation strain ~0.1): 0.5 strain of window gives no SE at all
    rather than the biased-low one of 16 short blocks; the rule keeps shearing."""
    rng = np.random.default_rng(3)
    g = np.arange(0.0, 1.5 + 1e-9, 0.005)
    a = math.exp(-0.005 / 0.1)
    x = np.zeros(g.size)
    for i in range(1, g.size):
        x[i] = a * x[i - 1] + rng.normal(0.0, 0.01)
    ds = xr.Dataset({"mu_star": ("time", 0.35 + x), "strain": ("time", g)}, coords={"time": ("time", g / GD)})
    d = run_length.decide(ds, GD, 1.0, 1.0, 0.5, 11.0)  # even a huge target: too short to tell
    assert not d.stop and math.isnan(d.mu_star_sem)


def test_chunks_are_on_a_fixed_grid():
    assert run_length.next_chunk_strain(0.0, 1.0, 0.5, 11.0) == 1.5
    assert run_length.next_chunk_strain(1.51, 1.0, 0.5, 11.0) == 2.0  # rounding of one chunk does not shift the next
    assert run_length.next_chunk_strain(10.9, 1.0, 0.5, 11.0) == 11.0


def test_largest_stable_fraction_per_E():
    rows = [{"youngs_modulus_Pa": E, "timestep_rule": "rayleigh", "timestep_fraction": f, "class": c}
            for E, cases in {2.5e7: [(0.25, "ok"), (0.5, "ok"), (1.0, "unstable")],
                             2.5e9: [(0.25, "ok"), (0.5, "drifting"), (1.0, "ok")]}.items()
            for f, c in cases]
    limits = {m["youngs_modulus_Pa"]: m for m in largest_stable_fractions(rows)}
    assert limits[2.5e7]["largest_ok_fraction"] == 0.5 and limits[2.5e7]["not_ok"] == [(1.0, "unstable")]
    # an ok run above a failing one is stable, but not below every failure: both are said
    assert limits[2.5e9]["largest_ok_fraction"] == 1.0
    assert limits[2.5e9]["largest_contiguous_ok_fraction"] == 0.25 and limits[2.5e9]["not_ok"] == [(0.5, "drifting")]


def test_limits_text_says_what_the_table_says():
    """The case the old text got wrong: a drifting smallest step made it say 'none tried ok'
    although a larger step was ok."""
    rows = [{"youngs_modulus_Pa": 2.5e8, "timestep_rule": "rayleigh", "timestep_fraction": f, "class": c}
            for f, c in [(0.05, "drifting"), (0.5, "ok")]]
    text = limits_text(largest_stable_fractions(rows))
    assert "ok at 0.5" in text and "0.05 drifting" in text and "none tried ok" not in text


def test_stable_is_not_accurate():
    """A time step that runs ok but reads mu* 11% low is 'biased', not merely stable."""
    def row(f, mu):
        return {"youngs_modulus_Pa": 2.5e8, "timestep_rule": "rayleigh", "timestep_fraction": f, "class": "ok",
                "mu_star": mu, "mu_star_sem": 0.004}
    rows = add_accuracy([row(0.1, 0.348), row(0.5, 0.346), row(1.0, 0.309)], tolerance=0.01)
    by_f = {r["timestep_fraction"]: r for r in rows}
    assert by_f[0.1]["accuracy"] == "reference"
    assert by_f[0.5]["accuracy"] == "accurate" and by_f[1.0]["accuracy"] == "biased"
    assert by_f[1.0]["mu_star_bias"] == pytest.approx(-0.039)
    limits = largest_stable_fractions(rows)
    assert limits[0]["largest_ok_fraction"] == 1.0 and limits[0]["largest_accurate_fraction"] == 0.5
    assert "largest accurate (mu* within the tolerance of the smallest ok dt): 0.5" in limits_text(limits)
