"""Layered config (default + overlays + --config), NaN/Inf and magnitude checks, validated
numerics, and one-line messages for user errors."""

import copy
import math
import subprocess
import sys

import pytest

from shearcal.core.config import (ConfigError, hss_run_name, hss_runs_by_name, layered_config, load_config,
                                  merge_layers, read_yaml, resolve_hss_run, validate_config)
from conftest import REPO


def test_overlay_merges_mappings_replaces_lists_and_studies_and_null_removes():
    base = {"a": {"x": 1, "y": 2}, "l": [1, 2], "studies": {"s": {"base": {"particles": 1000}, "vary": [[{}]]}, "t": {}}}
    over = {"a": {"y": 3}, "l": [9], "studies": {"s": {"vary": [[{"particles": 300}]]}, "t": None}}
    out = merge_layers(base, over)
    assert out["a"] == {"x": 1, "y": 3}
    assert out["l"] == [9]
    # a study of the same name is replaced whole: the default's base must not leak into it
    assert out["studies"] == {"s": {"vary": [[{"particles": 300}]]}}
    assert base["studies"]["s"]["base"] == {"particles": 1000}  # inputs untouched


def test_smoke_overlay_is_the_default_with_its_differences():
    default, smoke = load_config(), load_config(REPO / "config" / "smoke.yaml")
    assert smoke["profile"] == "smoke" and default["profile"] == "default"
    assert smoke["material"] == default["material"]  # not repeated in the overlay, inherited
    assert smoke["hss"]["defaults"]["particles"] == 300
    assert smoke["hss"]["defaults"]["rolling_model"] == default["hss"]["defaults"]["rolling_model"]
    assert "timestep_rolling" in default["studies"] and "timestep_rolling" not in smoke["studies"]
    assert "base" not in smoke["studies"]["table3_shear_rate"]  # replaced whole, not merged


def test_later_overlays_and_overrides_win_in_snakemakes_order(tmp_path):
    a = tmp_path / "a.yaml"
    b = tmp_path / "b.yaml"
    a.write_text("profile: mine\nhss:\n  defaults:\n    particles: 500\n    seed: 7\n")
    b.write_text("hss:\n  defaults:\n    particles: 600\n")
    cfg = load_config(REPO / "config" / "smoke.yaml", a, b, overrides={"runner": {"mpi_ranks": "3"}})
    assert cfg["profile"] == "mine"
    assert cfg["hss"]["defaults"]["particles"] == 600 and cfg["hss"]["defaults"]["seed"] == 7
    assert cfg["runner"]["mpi_ranks"] == 3  # a --config string read as YAML 1.2


def test_a_users_own_profile_name_is_accepted_and_a_bad_one_is_not(tmp_path):
    own = tmp_path / "own.yaml"
    own.write_text("profile: glass-beads_2026\n")
    assert load_config(own)["profile"] == "glass-beads_2026"
    own.write_text("profile: ../elsewhere\n")
    with pytest.raises(ConfigError, match="profile"):
        load_config(own)


@pytest.mark.parametrize("path, value", [
    (("material", "restitution"), math.nan), (("material", "poisson_ratio"), math.nan),
    (("material", "density_kg_m3"), math.nan), (("runner", "max_overlap_fraction"), math.nan),
    (("hss", "defaults", "sliding_friction"), math.nan), (("material", "youngs_modulus_Pa"), math.inf),
    (("hss", "defaults", "pressure_Pa"), -math.inf),
])
def test_nan_and_inf_are_rejected_with_the_key_named(path, value):
    cfg = layered_config(REPO / "config" / "smoke.yaml")
    node = cfg
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    with pytest.raises(ConfigError) as err:
        validate_config(cfg)
    assert ".".join(path) in str(err.value) and "not a finite number" in str(err.value)


def test_nan_in_a_run_override_is_named_before_run_naming():
    cfg = layered_config(REPO / "config" / "smoke.yaml")
    cfg["hss"]["runs"] = [{"sliding_friction": math.nan}]
    with pytest.raises(ConfigError, match=r"hss\.runs\[0\]\.sliding_friction"):
        validate_config(cfg)


@pytest.mark.parametrize("key, value", [("density_kg_m3", 2e5), ("diameter_m", 50.0), ("youngs_modulus_Pa", 1e14)])
def test_absurd_magnitudes_are_rejected(key, value):
    cfg = layered_config(REPO / "config" / "smoke.yaml")
    cfg["material"][key] = value
    with pytest.raises(ConfigError, match=f"material.{key}"):
        validate_config(cfg)


def _one_run(**overrides):
    cfg = layered_config(REPO / "config" / "smoke.yaml")
    cfg["hss"]["runs"] = [overrides]
    cfg["studies"], cfg["convergence"] = {}, {}
    cfg["networks"]["runs"] = []  # they continue runs this one-run config no longer has
    return cfg


def test_numerics_outside_the_validated_range_are_refused_unless_allowed():
    # 1.0 Rayleigh times is stable but reads mu* ~11% low: refused, with the way out named
    with pytest.raises(ConfigError, match="unvalidated_numerics") as err:
        validate_config(_one_run(timestep_fraction=1.0))
    assert "Rayleigh" in str(err.value)
    with pytest.raises(ConfigError, match="N = 200"):
        validate_config(_one_run(particles=200))
    allowed = validate_config(_one_run(timestep_fraction=1.0, unvalidated_numerics=True))
    run = resolve_hss_run(allowed, 0)
    # the permission is not part of the run's identity: same name, same settings
    assert hss_run_name(run) == next(iter(hss_runs_by_name(allowed)))
    assert "unvalidated_numerics" not in hss_runs_by_name(allowed)[hss_run_name(run)]


def test_the_papers_time_step_is_beyond_the_validated_range_and_says_so():
    paper = layered_config(REPO / "config" / "paper.yaml")
    paper["hss"]["defaults"].pop("unvalidated_numerics")
    with pytest.raises(ConfigError, match="0.621 Rayleigh"):
        validate_config(paper)


def test_yaml_syntax_error_names_file_and_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("profile: x\nhss:\n  defaults: {particles: 300\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml:\d+:\d+: YAML syntax error"):
        read_yaml(bad)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "shearcal", *args], capture_output=True, text=True, cwd=REPO)


def test_user_errors_are_one_line_without_traceback(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("material: {restitution: .nan}\n")
    for args in (["validate", str(bad)], ["validate", str(tmp_path / "missing.yaml")],
                 ["hss", "--config", "config/smoke.yaml", "--run", "plugin-none_mu9_mur0_eta0_E1e9_N300_I0.01",
                  "--out", str(tmp_path / "r.nc"), "--log", str(tmp_path / "l")]):
        out = _cli(*args)
        assert out.returncode == 2, out
        assert "Traceback" not in out.stderr and len(out.stderr.strip().splitlines()) <= 2, out.stderr
    assert "restitution" in _cli("validate", str(bad)).stderr


def test_validate_prints_the_resolved_config():
    out = _cli("validate", "config/smoke.yaml")
    assert out.returncode == 0
    resolved = __import__("yaml").safe_load(out.stdout)
    assert resolved == load_config(REPO / "config" / "smoke.yaml")
