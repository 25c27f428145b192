"""The report's verdict follows from a cell's numbers; the plan follows from the config."""

from __future__ import annotations

import math

import pytest

from shearcal.core.config import load_config
from shearcal.report.verdict import FAILED, NO_PAPER, NOT_RUN, OUTSIDE, WITHIN, verdict
from shearcal.workflow_support import report_inputs, report_plan


def test_within_and_outside_the_papers_pm():
    c = verdict(0.345, 0.003, 0.337, 0.012)  # |diff| 0.008 <= 0.012
    assert c.verdict == WITHIN
    assert c.z == pytest.approx(0.008 / math.sqrt(0.003**2 + 0.012**2))
    c = verdict(0.352, 0.003, 0.337, 0.012)  # |diff| 0.015 > 0.012
    assert c.verdict == OUTSIDE
    assert verdict(0.352, 0.003, 0.337, 0.012, sigma=2.0).verdict == WITHIN  # verdict_sigma widens it
    assert verdict(0.322, 0.003, 0.337, 0.012).verdict == OUTSIDE  # below as well as above


def test_without_pm_two_standard_errors_decide():
    assert verdict(0.345, 0.005, 0.337, None).verdict == WITHIN  # 0.008 <= 2 x 0.005
    c = verdict(0.350, 0.005, 0.337, float("nan"))  # 0.013 > 0.010
    assert c.verdict == OUTSIDE and c.z == pytest.approx(2.6)


def test_missing_numbers_are_named_not_guessed():
    assert verdict(None, None, 0.337, 0.012).verdict == NOT_RUN
    assert verdict(float("nan"), float("nan"), 0.337, 0.012, status="unstable").verdict == FAILED
    c = verdict(0.34, 0.01, None, None)
    assert c.verdict == NO_PAPER and math.isnan(c.z)


def test_plan_follows_the_config_not_the_files():
    smoke = report_plan(load_config("config/smoke.yaml"))
    assert smoke["studies"]["table3_shear_rate"] == ["table3_shear_rate"]
    assert smoke["studies"]["table7_rolling_models"] == ["calibration_preview", "table7_rolling_models"]
    assert smoke["networks"] and smoke["sweep"] and smoke["ft4"] and smoke["wall_friction"]
    assert {"wall_table8", "wall_fig13"} <= set(report_inputs(load_config("config/smoke.yaml"), "results/smoke"))
    # no wall_friction section: the stage is out of the plan and its items read "not run"
    assert not report_plan(load_config("config/smoke.yaml", overrides={"wall_friction": None}))["wall_friction"]
    # no networks.runs, no sweep grid: those items are not in the DAG and read "not run"
    cfg = load_config("config/smoke.yaml", overrides={"networks": {"runs": []}, "sweep": {"mu": [], "mu_r": []}})
    plan = report_plan(cfg)
    assert not plan["networks"] and not plan["sweep"]
    assert not any(k.startswith(("fig8", "sweep")) for k in report_inputs(cfg, "results/smoke"))


def test_figure9_draws_the_hss_and_the_cell_pdfs_on_the_same_bins(tmp_path):
    """The report's Fig. 9: HSS PDFs (networks.nc) and the cell's (table6.nc, cell_force_pdf)
    on one axes; a table6.nc without cell PDFs leaves the HSS half only."""
    import numpy as np
    import xarray as xr

    from shearcal import networks as nw
    from shearcal.ft4.stage import _with_force_pdfs
    from shearcal.report.stage import figure9

    spec = load_config()["networks"]
    rng = np.random.default_rng(5)
    pdfs = [nw.force_pdf(rng.exponential(1.0, 5000), bins=nw.force_bin_edges(spec)) for _ in range(2)]
    hss = xr.Dataset({"force_pdf": (("run", "force_bin"), np.array([p.density for p in pdfs])),
                      "mu": ("run", [0.25, 0.25]), "mu_r": ("run", [0.0, 0.2])},
                     coords={"force_bin": pdfs[0].centres})
    hss.to_netcdf(tmp_path / "networks.nc")
    bare = xr.Dataset({"mu": ("pair", [0.45, 0.25]), "mu_r": ("pair", [0.15, 0.0])})
    bare.to_netcdf(tmp_path / "bare.nc")
    runs = [{"status": "ok", "ds": xr.Dataset({"force_pdf": ("force_bin", p.density)}, coords={"force_bin": p.centres})}
            for p in pdfs]
    cell = _with_force_pdfs(bare, [runs[0], None])  # the second pair has no ok run: NaN, not drawn
    assert np.allclose(cell["cell_force_pdf"][0], pdfs[0].density) and np.isnan(cell["cell_force_pdf"][1]).all()
    cell.to_netcdf(tmp_path / "table6.nc")
    assert figure9(tmp_path / "networks.nc", tmp_path / "table6.nc", tmp_path / "f.png") == {"hss", "cell"}
    assert (tmp_path / "f.png").stat().st_size > 10_000
    assert figure9(tmp_path / "networks.nc", tmp_path / "bare.nc", tmp_path / "g.png") == {"hss"}
    assert figure9(tmp_path / "networks.nc", None, tmp_path / "h.png") == {"hss"}
