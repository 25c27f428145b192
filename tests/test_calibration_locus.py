"""The shear test at the calibrated pair (issue 28, items 5-6): its design, mu_r from the locus
slope beside mu_r from the steady ratio on loci with a known answer, the targets a yield-locus
file gives, and the stage end to end in the smoke DAG."""

import json

import numpy as np
import pytest
import xarray as xr
import yaml

from shearcal import workflow_support as ws
from shearcal.calibration import locus as cal_locus
from shearcal.core.config import load_config
from shearcal.core.yaml_io import ConfigError
from shearcal.core.yield_locus_file import read_yield_locus_file
from shearcal.shear_test import plan
from shearcal.shear_test.locus import fit_yield_locus
from conftest import REPO


@pytest.fixture(scope="module")
def cfg():
    return load_config()  # the default profile (not changed by the tests)


def _calibration_nc(path, status="ok", mu=0.23, mu_r=0.25, sd=0.02):
    attrs = {"status": status, "status_reason": "" if status == "ok" else "mu*_exp not reached",
             "experiment_mu": mu, "mu_r_median": mu_r, "mu_r_68_low": mu_r - sd, "mu_r_68_high": mu_r + sd}
    xr.Dataset(attrs=attrs).to_netcdf(path)
    return path


def test_the_design_runs_the_calibrated_pair_at_every_stress_and_its_neighbours_at_the_pressure(tmp_path, cfg):
    settings = ws.calibration_locus_settings(cfg)
    record = cal_locus.design(settings, _calibration_nc(tmp_path / "cal.nc"), tmp_path / "design.yaml")
    spec = cfg["shear_test"]
    pressure = cal_locus.calibration_pressure(settings)
    stresses = sorted({*spec["pre_shear_stresses_Pa"], pressure})
    seeds = spec["seeds"]
    assert len(record["proposals"]) == (len(stresses) + len(spec["calibrated_pair"]["mu_r_offsets"])) * len(seeds)
    centre = [p for p in record["proposals"] if p["mu_r_offset"] == 0.0]
    assert sorted({p["sigma_pre_Pa"] for p in centre}) == stresses
    assert {p["mu_r"] for p in centre} == {0.25} and {p["mu"] for p in record["proposals"]} == {0.23}
    beside = [p for p in record["proposals"] if p["mu_r_offset"] != 0.0]
    assert {p["sigma_pre_Pa"] for p in beside} == {pressure}
    assert sorted({p["mu_r"] for p in beside}) == pytest.approx([0.25 + o for o in sorted(spec["calibrated_pair"]["mu_r_offsets"])])
    # every proposed pre-shear is a job the workflow can run: its name gives back its settings
    for p in record["proposals"]:
        pre = plan.pre_shear_of(cfg, p["pre_shear"])
        assert (pre.mu, pre.mu_r, pre.sigma_pre, pre.seed) == (p["mu"], p["mu_r"], p["sigma_pre_Pa"], p["seed"])
        assert pre.run["stress_control"] == "normal_stress"
    assert yaml.safe_load((tmp_path / "design.yaml").read_text()) == record


def test_an_offset_past_the_box_is_snapped_into_it_and_no_calibration_proposes_nothing(tmp_path, cfg):
    settings = ws.calibration_locus_settings(cfg)
    top = cfg["calibration"]["mu_r_range"][1]
    record = cal_locus.design(settings, _calibration_nc(tmp_path / "cal.nc", mu_r=top - 0.01), tmp_path / "d.yaml")
    assert max(p["mu_r"] for p in record["proposals"]) == pytest.approx(top)
    none = cal_locus.design(settings, _calibration_nc(tmp_path / "bad.nc", status="failed"), tmp_path / "n.yaml")
    assert none["proposals"] == [] and "no calibrated pair" in none["reason"]


def test_a_name_that_is_no_pre_shear_is_refused(cfg):
    with pytest.raises(KeyError, match="not a pre-shear"):
        plan.pre_shear_of(cfg, "plugin-epsd_mu0.25_mur0.1_eta0.3_E2.5e8_N1000_I3e-3__g5")  # mean pressure
    with pytest.raises(KeyError, match="not a pre-shear"):
        plan.pre_shear_of(cfg, "not a run name")


def _write_loci(tmp_path, record, truth, rng):
    """A locus.nc per proposal: steady and slope linear in mu_r (``truth``: reading -> (a, b)),
    with a small per-seed scatter."""
    paths = []
    sigma = np.array([0.8, 0.6, 0.4, 0.2])
    for p in record["proposals"]:
        steady = truth["steady"][0] + truth["steady"][1] * p["mu_r"] + rng.normal(0, 0.002)
        slope = truth["slope"][0] + truth["slope"][1] * p["mu_r"] + rng.normal(0, 0.002)
        s = sigma * p["sigma_pre_Pa"]
        lo = fit_yield_locus(s, slope * s, 0.01 * slope * s, p["sigma_pre_Pa"], steady * p["sigma_pre_Pa"], 20.0)
        ds = lo.as_dataset()
        ds.attrs.update(status="ok", status_reason="")
        path = tmp_path / "shear_test" / p["pre_shear"] / "locus.nc"
        path.parent.mkdir(parents=True)
        ds.to_netcdf(path)
        paths.append(path)
    return paths


def test_the_two_readings_give_back_the_mu_r_their_lines_were_made_with(tmp_path, cfg):
    settings = ws.calibration_locus_settings(cfg)
    record = cal_locus.design(settings, _calibration_nc(tmp_path / "cal.nc"), tmp_path / "design.yaml")
    truth = {"steady": (0.33, 0.60), "slope": (0.35, 0.60)}  # the peaks 0.02 above steady flow
    paths = _write_loci(tmp_path, record, truth, np.random.default_rng(7))
    out = {k: tmp_path / f"out.{k}" for k in ("md", "nc", "png", "loci.png")}
    result = cal_locus.report(settings, tmp_path / "cal.nc", tmp_path / "design.yaml", paths, out["md"], out["nc"],
                              out["png"], out["loci.png"])
    target = result["targets"]["steady"][0]
    assert result["targets"]["slope"][0] == target  # one mu*_exp (the glass beads'): the target of both
    for key, (a, b) in truth.items():
        assert result[key]["mu_r"] == pytest.approx((target - a) / b, abs=3 * result[key]["se"] + 1e-3)
        assert 0 < result[key]["se"] < 0.02
        assert result[key]["experiment_pm"] == pytest.approx(result["targets"][key][1] / b, rel=0.2)
    assert result["shift"] == pytest.approx(-0.02 / 0.60, abs=3 * result["shift_se"])
    assert result["shift_method"] == "direct"
    # the paired estimate (the offset slope - steady at the pair, through the steady line) agrees
    assert result["paired"]["difference"] == pytest.approx(0.02, abs=0.005)
    assert result["paired"]["shift"] == pytest.approx(-0.02 / 0.60, abs=3 * result["paired"]["se"])
    ds = xr.open_dataset(out["nc"])
    assert ds.attrs["status"] == "ok" and ds.attrs["shift_mu_r"] == pytest.approx(result["shift"])
    text = out["md"].read_text()
    assert f"moves mu_r by {result['shift']:+.3f}" in text
    # the calibrated pair's own loci, at 5 and 9 kPa, pooled over the three seeds
    assert "| 0.23 | 0.25 | 5 | 3 of 3 |" in text and "| 0.23 | 0.25 | 9 | 3 of 3 |" in text
    # and each of them with its fit, UYS, MPS and FFc (one row per seed and pre-shear stress)
    every = text.split("Every locus at the calibrated pair")[1]
    assert "UYS (kPa)" in every and "FFc" in every
    assert sum(1 for ln in every.splitlines() if ln.startswith("| 0.23 | 0.25 |")) == 2 * len(cfg["shear_test"]["seeds"])
    assert out["png"].stat().st_size > 20_000 and out["loci.png"].stat().st_size > 20_000


def test_with_one_rolling_friction_there_is_no_line_and_the_report_says_so(tmp_path, cfg):
    settings = ws.calibration_locus_settings(cfg)
    record = cal_locus.design(settings, _calibration_nc(tmp_path / "cal.nc"), tmp_path / "design.yaml")
    paths = _write_loci(tmp_path, record, {"steady": (0.33, 0.6), "slope": (0.35, 0.6)}, np.random.default_rng(1))
    centre = [p for p, q in zip(paths, record["proposals"]) if q["mu_r_offset"] == 0.0]
    out = [tmp_path / f"o.{k}" for k in ("md", "nc", "png", "l.png")]
    result = cal_locus.report(settings, tmp_path / "cal.nc", tmp_path / "design.yaml", centre, *out)
    assert "shift" not in result and "no line" in result["slope"]["reason"]
    assert "no line" in out[0].read_text()


def test_a_yield_locus_file_gives_its_pre_shear_ratio_and_its_fitted_slope_as_the_targets():
    cfg = load_config(REPO / "config" / "materials" / "synthetic_smoke.yaml")
    goal = cal_locus.targets(ws.calibration_locus_settings(cfg))
    (locus,) = read_yield_locus_file(cfg["calibration"]["experiment"]["yield_locus_file"])
    assert goal["steady"][0] == pytest.approx(locus.tau_pre_Pa / locus.sigma_pre_Pa)
    # the slope: a weighted straight line through the file's points (numpy's, independently)
    x, y, pm = (np.array(v) for v in (locus.normal_stress_Pa, locus.shear_stress_Pa, locus.shear_stress_pm_Pa))
    slope, _ = np.polyfit(x, y, 1, w=1 / pm)
    assert goal["slope"][0] == pytest.approx(slope, rel=1e-9) and goal["slope"][1] > 0
    assert goal["slope"][0] < goal["steady"][0]  # this made-up powder's peaks: cohesive, flatter


def test_an_offset_of_zero_is_refused(tmp_path):
    overlay = tmp_path / "bad.yaml"
    overlay.write_text(json.dumps({"shear_test": {"calibrated_pair": {"mu_r_offsets": [0.0]}}}))
    with pytest.raises(ConfigError, match="mu_r_offsets"):
        load_config(overlay)  # an offset of 0 is the calibrated pair itself: no second rolling friction


def test_a_shear_test_at_the_calibrated_pair_without_a_calibration_is_refused():
    with pytest.raises(ConfigError, match="shear_test.calibrated_pair.*needs a 'calibration' section"):
        load_config(overrides={"calibration": None, "sweep": None, "replicas": None})
    # the same config without the calibrated pair loads: the refusal is this key's
    load_config(overrides={"calibration": None, "sweep": None, "replicas": None,
                           "shear_test": {"calibrated_pair": None}})


def test_a_shear_test_that_failed_is_left_out_by_name_not_counted(tmp_path, cfg):
    settings = ws.calibration_locus_settings(cfg)
    record = cal_locus.design(settings, _calibration_nc(tmp_path / "cal.nc"), tmp_path / "design.yaml")
    paths = _write_loci(tmp_path, record, {"steady": (0.33, 0.6), "slope": (0.35, 0.6)}, np.random.default_rng(2))
    bad = record["proposals"][-1]  # a neighbour's last seed: its pre-shear went unstable
    failed = xr.Dataset(attrs={"status": "failed", "status_reason": "the pre-shear is unstable"})
    paths[-1].unlink()
    failed.to_netcdf(paths[-1])
    out = [tmp_path / f"o.{k}" for k in ("md", "nc", "png", "l.png")]
    result = cal_locus.report(settings, tmp_path / "cal.nc", tmp_path / "design.yaml", paths, *out)
    seeds = len(cfg["shear_test"]["seeds"])
    counts = {round(mu_r, 6): n for mu_r, _, n in result["points"]}
    assert counts[round(bad["mu_r"], 6)] == seeds - 1 and sum(counts.values()) == 3 * seeds - 1
    assert f"{bad['pre_shear']}: the pre-shear is unstable" in out[0].read_text()


def test_the_smoke_dag_calibrates_on_the_locus_slope_beside_the_steady_ratio(smoke_tree):
    root = smoke_tree / "results" / "smoke" / "calibration" / "locus"
    record = yaml.safe_load((root / "design.yaml").read_text())
    ds = xr.open_dataset(root / "locus.nc")
    assert ds.attrs["status"] == "ok"
    # each reading gives its mu_r or says why not (one 300-sphere packing per test: large SEs)
    for key in ("steady", "slope"):
        if f"{key}_mu_r" in ds.attrs:
            assert np.isfinite(ds.attrs[f"{key}_mu_r"]) and ds.attrs[f"{key}_mu_r_se"] > 0
        else:
            assert ds.attrs[f"{key}_reason"].startswith("not resolved")
    assert ("shift_mu_r" in ds.attrs) == ("steady_mu_r" in ds.attrs)
    for p in record["proposals"]:
        locus = xr.open_dataset(smoke_tree / "results" / "smoke" / "shear_test" / p["pre_shear"] / "locus.nc")
        assert locus.attrs["status"] == "ok", locus.attrs["status_reason"]
    assert "moves mu_r by" in (root / "locus.md").read_text()
    report = (smoke_tree / "results" / "smoke" / "report" / "reproduction.md").read_text()
    assert "mu_r from the locus slope" in report


def test_a_reading_flat_in_mu_r_is_not_resolved_and_the_paired_offset_gives_the_shift(tmp_path, cfg):
    """A locus slope that scatters more than it changes over the span (as the default profile's,
    three seeds): no root is made up from a flat line; the shift comes from the paired offset."""
    settings = ws.calibration_locus_settings(cfg)
    record = cal_locus.design(settings, _calibration_nc(tmp_path / "cal.nc"), tmp_path / "design.yaml")
    paths = _write_loci(tmp_path, record, {"steady": (0.33, 0.60), "slope": (0.49, 0.0)}, np.random.default_rng(3))
    out = [tmp_path / f"o.{k}" for k in ("md", "nc", "png", "l.png")]
    result = cal_locus.report(settings, tmp_path / "cal.nc", tmp_path / "design.yaml", paths, *out)
    assert "mu_r" not in result["slope"] and result["slope"]["reason"].startswith("not resolved")
    assert "direct" not in result and result["shift_method"] == "paired"
    d = 0.49 - (0.33 + 0.60 * 0.25)  # slope - steady at the calibrated pair
    assert result["paired"]["difference"] == pytest.approx(d, abs=0.005)
    assert result["shift"] == pytest.approx(-d / 0.60, abs=3 * result["shift_se"] + 0.005)
    assert "not resolved" in out[0].read_text() and "paired estimate" in out[0].read_text()
