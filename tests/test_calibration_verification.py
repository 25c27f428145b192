"""The calibration's verification (issue 27, item 6): the calibrated pair run on new packings,
its mu* beside mu*_exp and the emulator's prediction, and the runs the workflow can name."""

import math

import numpy as np
import pytest
import xarray as xr

from shearcal import workflow_support as ws
from shearcal.calibration import verification as ver
from shearcal.calibration.runs import run_for_name
from shearcal.core.config import load_config
from conftest import REPO


@pytest.fixture(scope="module")
def cfg():
    return load_config()


def _calibration_nc(path, status="ok", mu=0.23, mu_r=0.2512, emulated=(0.40, 0.25), sd=0.004):
    """A calibration.nc with an emulator plane mean = a + b mu_r on its grid."""
    mu_g, mur_g = np.linspace(0.05, 0.45, 41), np.linspace(0.0, 0.4, 41)
    mean = emulated[0] + emulated[1] * np.broadcast_to(mur_g, (41, 41))
    ds = xr.Dataset({"emulator_mean": (("mu", "mu_r"), mean), "emulator_sd": (("mu", "mu_r"), np.full((41, 41), sd))},
                    coords={"mu": mu_g, "mu_r": mur_g},
                    attrs={"status": status, "status_reason": "" if status == "ok" else "not reached",
                           "experiment_mu": mu, "mu_r_median": mu_r, "mu_r_root": mu_r - 0.002,
                           "mu_r_68_low": mu_r - 0.01, "mu_r_68_high": mu_r + 0.01,
                           "experiment_mu_star": 0.46, "experiment_mu_star_pm": 0.02})
    ds.to_netcdf(path)
    return path


def _run_nc(path, name, value, sem, status="ok"):
    path.parent.mkdir(parents=True, exist_ok=True)
    xr.Dataset(attrs={"status": status, "status_reason": "" if status == "ok" else "lost atoms", "run_name": name,
                      "steady_mu_star_zz_mean": value, "steady_mu_star_zz_sem": sem}).to_netcdf(path)
    return path


def test_the_design_runs_the_snapped_pair_once_per_seed_under_names_the_workflow_knows(tmp_path, cfg):
    settings = ws.calibration_settings_of(cfg, "verification_design")
    record = ver.design(settings, _calibration_nc(tmp_path / "cal.nc"), tmp_path / "d.yaml")
    seeds = cfg["calibration"]["verification_seeds"]
    assert [p["seed"] for p in record["proposals"]] == seeds
    assert (record["mu"], record["mu_r"]) == (0.23, 0.25)  # snapped to the design's grid
    assert len({p["run"] for p in record["proposals"]}) == len(seeds)  # one packing each
    for p in record["proposals"]:
        run = run_for_name(cfg, p["run"])
        assert run is not None and run["seed"] == p["seed"] and run["rolling_friction"] == 0.25
    failed = ver.design(settings, _calibration_nc(tmp_path / "bad.nc", status="unreachable"), tmp_path / "n.yaml")
    assert failed["proposals"] == [] and "nothing to verify" in failed["reason"]


def test_the_report_sets_the_runs_mean_beside_the_measurement_and_the_emulator(tmp_path, cfg):
    settings = ws.calibration_settings_of(cfg, "verification")
    cal = _calibration_nc(tmp_path / "cal.nc")
    record = ver.design(settings, cal, tmp_path / "d.yaml")
    values = [0.452, 0.458, 0.449]
    runs = [_run_nc(tmp_path / p["run"] / "run.nc", p["run"], v, 0.003) for p, v in zip(record["proposals"], values)]
    runs.append(_run_nc(tmp_path / "extra" / "run.nc", record["proposals"][0]["run"], 9.9, 0.003, status="unstable"))
    out = ver.report(settings, cal, tmp_path / "d.yaml", runs, tmp_path / "v.md", tmp_path / "v.nc")
    mean, se = np.mean(values), np.std(values, ddof=1) / math.sqrt(3)
    assert out["runs"] == 3 and out["runs_mean"] == pytest.approx(mean) and out["runs_se"] == pytest.approx(se)
    assert out["z_experiment"] == pytest.approx((mean - 0.46) / math.hypot(se, 0.02))
    # the emulator plane at mu_r = 0.25: 0.40 + 0.25 x 0.25, SD 0.004
    assert out["emulator_mean"] == pytest.approx(0.4625) and out["emulator_sd"] == pytest.approx(0.004)
    assert out["z_emulator"] == pytest.approx((mean - 0.4625) / math.hypot(se, 0.004))
    text = (tmp_path / "v.md").read_text()
    assert "Left out (not ok): seed" in text and "posterior median" in text
    assert xr.open_dataset(tmp_path / "v.nc").attrs["z_emulator"] == pytest.approx(out["z_emulator"])


def test_one_packing_takes_its_stated_se_and_no_run_ok_says_so(tmp_path, cfg):
    assert ver.summarise(np.array([0.45]), np.array([0.004])) == (0.45, 0.004, "the run's stated SE (one packing)")
    # three packings that agree by chance better than they state: the stated SEs bound the mean's SE
    mean, se, how = ver.summarise(np.array([0.4646, 0.4638, 0.4660]), np.array([0.0027, 0.0063, 0.0062]))
    assert se == pytest.approx(np.sqrt(np.mean(np.array([0.0027, 0.0063, 0.0062]) ** 2) / 3)) and "stated" in how
    settings = ws.calibration_settings_of(cfg, "verification")
    cal = _calibration_nc(tmp_path / "cal.nc")
    record = ver.design(settings, cal, tmp_path / "d.yaml")
    bad = [_run_nc(tmp_path / "r" / "run.nc", record["proposals"][0]["run"], 0.4, 0.003, status="failed")]
    assert ver.report(settings, cal, tmp_path / "d.yaml", bad, tmp_path / "v.md", tmp_path / "v.nc") == {}
    assert "No verification run ended ok" in (tmp_path / "v.md").read_text()
    assert xr.open_dataset(tmp_path / "v.nc").attrs["status"] == "failed"


def test_changing_the_verification_seeds_reruns_no_other_calibration_job():
    cfg = load_config(REPO / "config" / "config.yaml")
    other = load_config(REPO / "config" / "config.yaml", overrides={"calibration": {"verification_seeds": [1, 2]}})
    for job in ("iteration", "final", "sweep", "e_design", "e_report"):
        assert ws.calibration_settings_of(cfg, job) == ws.calibration_settings_of(other, job), job
    assert ws.calibration_settings_of(cfg, "verification") != ws.calibration_settings_of(other, "verification")


def test_the_smoke_dag_verifies_its_calibrated_pair(smoke_tree):
    nc = xr.open_dataset(smoke_tree / "results" / "smoke" / "calibration" / "verification.nc")
    assert nc.attrs["status"] == "ok" and nc.attrs["runs"] == len(load_config(REPO / "config" / "smoke.yaml")
                                                                   ["calibration"]["verification_seeds"])
    assert all(math.isfinite(nc.attrs[k]) for k in ("runs_mean", "runs_se", "z_experiment", "z_emulator"))
