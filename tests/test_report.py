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
    assert smoke["networks"] and smoke["sweep"] and smoke["ft4"] and not smoke["wall_friction"]
    # no networks.runs, no sweep grid: those items are not in the DAG and read "not run"
    cfg = load_config("config/smoke.yaml", overrides={"networks": {"runs": []}, "sweep": {"mu": [], "mu_r": []}})
    plan = report_plan(cfg)
    assert not plan["networks"] and not plan["sweep"]
    assert not any(k.startswith(("fig8", "sweep")) for k in report_inputs(cfg, "results/smoke"))
