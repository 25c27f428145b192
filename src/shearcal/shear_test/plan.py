"""What the shear-test stage runs, from the ``shear_test`` config section: per (mu, mu_r) pair
and pre-shear stress one pre-shear (an HSS run under normal-stress control at sigma_pre), and
from its end restart one shear point per normal stress sigma_n = fraction x sigma_pre.

Names (results/<profile>/shear_test/...): the pre-shear is named as any HSS run (its tag
carries P<sigma_pre> and szz); a point is ``<pre-shear>/point_sn<sigma_n>``.
"""

from __future__ import annotations

from dataclasses import dataclass

from shearcal.core.config import ConfigError, format_number, hss_run_name, merge_run, parse_hss_run_name
from shearcal.core.settings import hss_settings

POINT_PREFIX = "point_sn"


@dataclass(frozen=True)
class PreShear:
    mu: float
    mu_r: float
    sigma_pre: float  # Pa
    run: dict
    seed: int  # the packing's (shear_test.seeds): replicas of one test, as repeated samples

    @property
    def name(self) -> str:
        return hss_run_name(self.run)


def pre_shear(config: dict, mu: float, mu_r: float, sigma_pre: float, seed: int | None = None) -> PreShear:
    """The pre-shear at (mu, mu_r, sigma_pre) on shear_test.base (seed None: hss.defaults')."""
    extra = {"seed": int(seed)} if seed is not None else {}
    run = merge_run(config, config["shear_test"].get("base", {}),
                    {"sliding_friction": float(mu), "rolling_friction": float(mu_r),
                     "pressure_Pa": float(sigma_pre), "stress_control": "normal_stress", **extra})
    return PreShear(float(mu), float(mu_r), float(sigma_pre), run, int(run["seed"]))


def pre_shears(config: dict) -> list[PreShear]:
    spec = config.get("shear_test") or {}
    return [pre_shear(config, mu, mu_r, sigma_pre, seed) for mu, mu_r in spec.get("pairs", [])
            for sigma_pre in spec["pre_shear_stresses_Pa"] for seed in spec.get("seeds") or [None]]


def normal_stresses(config: dict, sigma_pre: float) -> list[float]:
    """The shear points' sigma_n [Pa], highest first (the FT4's order)."""
    return sorted((float(f) * sigma_pre for f in config["shear_test"]["normal_stress_fractions"]), reverse=True)


def pair_label(pair: tuple[float, float]) -> str:
    """A (mu, mu_r) pair in a file name: its figure's."""
    return f"mu{format_number(pair[0])}_mur{format_number(pair[1])}"


def point_name(sigma_n: float) -> str:
    # 6 significant digits: the point runs at the sigma_n its name spells (point_sigma_n)
    return f"{POINT_PREFIX}{sigma_n:.6g}"


def point_sigma_n(name: str) -> float:
    return float(name.removeprefix(POINT_PREFIX))


def pre_shear_of(config: dict, name: str) -> PreShear:
    """The pre-shear called ``name``: one the config lists, or one of the calibrated pair's
    (shearcal.calibration.locus: any pair on shear_test.base at a configured pre-shear stress or
    the calibration's, with a configured seed)."""
    for p in pre_shears(config):
        if p.name == name:
            return p
    try:
        parsed = parse_hss_run_name(name)
    except ConfigError:
        parsed = None
    if parsed and config.get("shear_test"):
        spec = config["shear_test"]
        stresses = set(spec["pre_shear_stresses_Pa"])
        if config.get("calibration"):
            stresses.add(merge_run(config, config["calibration"]["base"])["pressure_Pa"])
        for sigma_pre in sorted(stresses):
            for seed in spec.get("seeds") or [None]:
                p = pre_shear(config, parsed["sliding_friction"], parsed["rolling_friction"], sigma_pre, seed)
                if p.name == name:
                    return p
    raise KeyError(f"'{name}' is not a pre-shear of shear_test")


def protocol_settings(config: dict) -> dict:
    """The shear points' protocol keys (the schema's defaults filled in)."""
    spec = config["shear_test"]
    return {k: spec[k] for k in ("point_control", "point_gain", "point_strain", "point_output_strain",
                                 "peak_window_strain", "unload_tolerance")}


def pre_shear_settings(config: dict, name: str) -> dict:
    """What a pre-shear job computes from: an HSS run's settings."""
    return hss_settings(config, pre_shear_of(config, name).run)


def point_settings(config: dict, name: str, sigma_n: float) -> dict:
    """What a shear point computes from: its pre-shear's settings, sigma_n and the protocol."""
    return {**pre_shear_settings(config, name), "normal_stress_Pa": float(sigma_n),
            "protocol": protocol_settings(config)}
