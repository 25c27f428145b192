"""The FT4 yield locus: the Mohr-circle constructions against geometry and hand numbers, the
fit's stated SE against a closed loop, the refusals, the file reader's errors, the shipped
synthetic file and the figure.

No worked example with published numbers was found (searched: "Schulze yield locus worked
example unconfined yield strength major principal stress", "ASTM D6773 example yield locus flow
function"), so the constructions are checked against independent geometry and hand numbers only.
"""

import math

import numpy as np
import pytest
from scipy import optimize
import yaml

from shearcal.core import atomic
from shearcal.core.config import load_config
from shearcal.core.measurements import read_measurements
from shearcal.core.yaml_io import ConfigError, read_yaml
from shearcal.core.yield_locus_file import read_yield_locus_file
from shearcal.shear_test.locus import LocusError, fit_yield_locus, steady_flow_circle, unconfined_yield_strength
from shearcal.shear_test.locus_plot import plot_yield_loci
from conftest import REPO

SMOKE = "data/experimental/synthetic_smoke/yield_locus.csv"
PHI30 = math.tan(math.radians(30.0))


def distance_to_line(x0, y0, slope, cohesion):
    """Distance of (x0, y0) from tau = slope sigma + cohesion."""
    return abs(slope * x0 - y0 + cohesion) / math.hypot(slope, 1.0)


# (a) the constructions

def test_uys_by_hand_and_by_geometry():
    """phi = 30 deg, c = 1 kPa: sigma_c = 2 * 1 * 1.5 / 0.8660 = 3.464 kPa; its circle passes
    through the origin and touches the line."""
    uys = unconfined_yield_strength(PHI30, 1000.0)
    assert uys == pytest.approx(3464.1, abs=0.1)
    assert distance_to_line(uys / 2, 0.0, PHI30, 1000.0) == pytest.approx(uys / 2, rel=1e-12)


def test_mps_circle_against_a_numerical_search():
    """The circle through the pre-shear point with centre s, found by a root search on
    distance(centre, line) = distance(centre, point): the quadratic's smaller root, whose
    tangent point lies on the measured locus (sigma <= sigma_pre)."""
    slope, c, sigma_pre, tau_pre = PHI30, 1000.0, 5000.0, 3500.0
    s, r = (float(v) for v in steady_flow_circle(slope, c, sigma_pre, tau_pre))

    def mismatch(x):
        return distance_to_line(x, 0.0, slope, c) - math.hypot(sigma_pre - x, tau_pre)

    found = optimize.brentq(mismatch, 1.0, sigma_pre + tau_pre * slope)  # centres up to the point's normal
    assert s == pytest.approx(found, rel=1e-9)
    assert math.hypot(sigma_pre - s, tau_pre) == pytest.approx(r, rel=1e-12)
    assert distance_to_line(s, 0.0, slope, c) == pytest.approx(r, rel=1e-12)
    tangent_sigma = s - r * math.sin(math.atan(slope))
    assert tangent_sigma <= sigma_pre


def test_mps_by_hand_when_the_pre_shear_point_is_on_a_cohesionless_locus():
    """Jenike's case: c = 0, the pre-shear point on the locus, sigma_1 = sigma_pre / (1 - sin
    phi) = 2 sigma_pre at phi = 30 deg; sin(phi_e) = r / s = sin(phi)."""
    sigma_pre = 5000.0
    fit = fit_yield_locus([1000, 2000, 3000, 4000], [PHI30 * x for x in (1000, 2000, 3000, 4000)], [30.0] * 4,
                          sigma_pre, PHI30 * sigma_pre)
    assert fit.mps_Pa == pytest.approx(10000.0, rel=1e-6)
    assert fit.phi_e_deg == pytest.approx(30.0, abs=1e-4)


def test_fit_of_exact_points_gives_the_line_and_its_constructions():
    sigma = np.array([1000.0, 2000.0, 3000.0, 4000.0])
    fit = fit_yield_locus(sigma, PHI30 * sigma + 1000.0, [40.0] * 4, 5000.0, 3500.0, tau_pre_pm=30.0)
    assert (fit.slope, fit.cohesion_Pa, fit.phi_deg) == pytest.approx((PHI30, 1000.0, 30.0), rel=1e-9)
    assert fit.uys_Pa == pytest.approx(3464.1, abs=0.1)
    s, r = (float(v) for v in steady_flow_circle(PHI30, 1000.0, 5000.0, 3500.0))
    assert fit.mps_Pa == pytest.approx(s + r) and fit.minor_principal_stress_Pa == pytest.approx(s - r)
    assert fit.ffc == pytest.approx((s + r) / 3464.1, rel=1e-4)
    assert fit.phi_e_deg > fit.phi_deg  # a cohesive locus: the effective one is steeper
    assert fit.steady_ratio == pytest.approx(0.7) and fit.warnings == ()
    assert all(0 < getattr(fit, k) < math.inf for k in ("slope_se", "cohesion_se_Pa", "uys_se_Pa", "mps_se_Pa",
                                                         "ffc_se", "phi_e_se_deg"))


def test_dataset_has_units_and_long_names_and_writes(tmp_path):
    sigma = np.array([1000.0, 2000.0, 3000.0])
    ds = fit_yield_locus(sigma, 0.45 * sigma + 300.0, [40.0] * 3, 5000.0, 2400.0).as_dataset()
    for name, var in ds.variables.items():
        assert var.attrs.get("units") and var.attrs.get("long_name"), name
    assert ds["phi_deg"].attrs["units"] == "degree" and ds["ffc"].attrs["units"] == "1"
    atomic.write_netcdf(ds, tmp_path / "locus.nc")
    assert (tmp_path / "locus.nc").stat().st_size > 0


# (b) the stated SE, closed loop

def _coverage(stated_pm: float, true_sd: float = 60.0, sets: int = 400) -> dict[str, float]:
    """|z| < 2 rates of slope, cohesion and UYS over ``sets`` noisy loci on tau = 0.45 sigma + 300."""
    sigma = np.array([1000.0, 2000.0, 3000.0, 4000.0])
    slope, c = 0.45, 300.0
    uys = unconfined_yield_strength(slope, c)
    hits = {"slope": 0, "cohesion": 0, "uys": 0}
    for seed in range(sets):
        tau = slope * sigma + c + np.random.default_rng(seed).normal(0.0, true_sd, sigma.size)
        fit = fit_yield_locus(sigma, tau, [stated_pm] * sigma.size, 5000.0, 2300.0)
        hits["slope"] += abs(fit.slope - slope) < 2 * fit.slope_se
        hits["cohesion"] += abs(fit.cohesion_Pa - c) < 2 * fit.cohesion_se_Pa
        hits["uys"] += math.isfinite(fit.uys_Pa) and abs(fit.uys_Pa - uys) < 2 * fit.uys_se_Pa
    return {k: v / sets for k, v in hits.items()}


def test_stated_se_covers_the_truth_at_the_nominal_rate():
    rates = _coverage(stated_pm=60.0)
    assert 0.90 <= rates["slope"] <= 0.99, rates
    assert 0.90 <= rates["cohesion"] <= 0.99, rates
    assert 0.85 <= rates["uys"] <= 0.99, rates  # c < 0 draws have no UYS: a little under nominal


def test_coverage_check_sees_an_understated_pm():
    """The check above can fail: +- stated at half the true noise covers far too rarely."""
    assert _coverage(stated_pm=30.0, sets=200)["slope"] < 0.85


# (c) refusals and warnings

def test_fewer_than_three_points_is_an_error():
    with pytest.raises(LocusError, match="2 shear point"):
        fit_yield_locus([1000, 2000], [500, 900], [30, 30], 5000.0, 2000.0)


def test_negative_cohesion_warns_and_leaves_uys_and_ffc_undefined():
    sigma = np.array([1000.0, 2000.0, 3000.0, 4000.0])
    fit = fit_yield_locus(sigma, 0.45 * sigma - 200.0, [30.0] * 4, 5000.0, 1900.0)
    assert any(w.startswith("negative cohesion c = -200") and "UYS and FFc not defined" in w for w in fit.warnings)
    assert math.isnan(fit.uys_Pa) and math.isnan(fit.ffc) and math.isnan(fit.ffc_se)
    assert fit.slope == pytest.approx(0.45) and math.isfinite(fit.mps_Pa)


def test_cohesion_within_two_se_of_zero_is_said():
    sigma = np.array([1000.0, 2000.0, 3000.0])
    fit = fit_yield_locus(sigma, 0.45 * sigma + 20.0, [60.0] * 3, 5000.0, 2000.0)
    assert any("within 2 SE of zero" in w for w in fit.warnings), fit.warnings
    assert math.isfinite(fit.uys_Pa)


def test_pre_shear_point_above_the_locus_leaves_mps_undefined_and_says_so():
    """No Mohr circle through it is tangent: MPS, ffc and phi_e NaN with a warning, never a
    number; the locus itself (slope, c, UYS) still holds (a cohesionless bed's peaks can come
    at its steady ratio: the default profile's 9 kPa pre-shears)."""
    sigma = np.array([1000.0, 2000.0, 3000.0])
    fit = fit_yield_locus(sigma, 0.45 * sigma + 300.0, [30.0] * 3, 5000.0, 2700.0)  # the locus: 2550 Pa there
    assert math.isnan(fit.mps_Pa) and math.isnan(fit.ffc) and math.isnan(fit.phi_e_deg) and math.isnan(fit.mps_se_Pa)
    assert any("above the fitted locus" in w and "MPS, FFc and phi_e are not defined" in w for w in fit.warnings)
    assert fit.slope == pytest.approx(0.45) and math.isfinite(fit.uys_Pa)


def test_shear_point_at_or_above_the_pre_shear_is_an_error():
    with pytest.raises(LocusError, match="above its pre-shear"):
        fit_yield_locus([1000, 2000, 5000], [700, 1200, 2500], [30] * 3, 5000.0, 2400.0)


# (d) the file's errors: file, line and column named

HEADER = "pre_shear_stress_Pa,pre_shear_shear_stress_Pa,normal_stress_Pa,shear_stress_Pa,shear_stress_pm_Pa"
GOOD = ["5000,2000,4000,1700,50", "5000,2000,3000,1330,40", "5000,2000,2000,950,30"]


def _file(tmp_path, rows, header=HEADER):
    path = tmp_path / "locus.csv"
    path.write_text("\n".join(["# a comment line", header, *rows]) + "\n")
    return path


def _bad(row: int, old: str, new: str) -> list[str]:
    rows = list(GOOD)
    fields = rows[row].split(",")
    fields[fields.index(old)] = new
    rows[row] = ",".join(fields)
    return rows


@pytest.mark.parametrize("rows, line, column, says", [
    (_bad(1, "1330", "1.3 kPa"), 4, "shear_stress_Pa", "not a number"),
    (_bad(0, "4000", "-4000"), 3, "normal_stress_Pa", "finite number >= 0"),
    (_bad(2, "950", "inf"), 5, "shear_stress_Pa", "finite number"),
    (_bad(2, "5000", "nan"), 5, "pre_shear_stress_Pa", "finite number > 0"),
    (_bad(1, "40", "0"), 4, "shear_stress_pm_Pa", "> 0"),
    (_bad(0, "50", "-5"), 3, "shear_stress_pm_Pa", "> 0"),
    (_bad(0, "4000", "5000"), 3, "normal_stress_Pa", "a shear point above its pre-shear stress"),
    (GOOD[:2], "3, 4", "pre_shear_stress_Pa", "2 shear point(s)"),
    (GOOD + ["8000,3200,6000,2500,60"], "6", "pre_shear_stress_Pa", "1 shear point(s)"),
])
def test_a_bad_row_names_file_line_and_column(tmp_path, rows, line, column, says):
    path = _file(tmp_path, rows)
    with pytest.raises(ConfigError) as err:
        read_yield_locus_file(str(path))
    message = str(err.value)
    assert str(path) in message and f"line {line}" in message.replace("line(s)", "line") and column in message
    assert says in message


def test_a_bad_tau_pre_pm_names_its_column(tmp_path):
    path = _file(tmp_path, [r + ",0" for r in GOOD], header=HEADER + ",pre_shear_shear_stress_pm_Pa")
    with pytest.raises(ConfigError, match=r"line 3, column pre_shear_shear_stress_pm_Pa: '0' must be"):
        read_yield_locus_file(str(path))


def test_a_missing_column_is_named_with_the_header(tmp_path):
    header = HEADER.replace("shear_stress_pm_Pa", "shear_stress_sd_Pa")
    path = _file(tmp_path, GOOD, header=header)
    with pytest.raises(ConfigError) as err:
        read_yield_locus_file(str(path))
    message = str(err.value)
    assert str(path) in message and "line 2" in message and "no column shear_stress_pm_Pa" in message
    assert "shear_stress_sd_Pa" in message  # the header as found


def test_a_missing_file_is_named(tmp_path):
    with pytest.raises(ConfigError, match="nowhere.csv: no such file"):
        read_yield_locus_file(str(tmp_path / "nowhere.csv"))


def test_differing_tau_pre_is_averaged_and_noted(tmp_path):
    rows = ["5000,1900,4000,1700,50", "5000,2000,3000,1330,40", "5000,2100,2000,950,30",
            "8000,3300,6000,2550,60", "8000,3300,4000,1800,50", "8000,3300,2000,1050,30"]
    high, low = read_yield_locus_file(str(_file(tmp_path, rows)))[::-1]
    assert (low.sigma_pre_Pa, high.sigma_pre_Pa) == (5000.0, 8000.0)  # sorted by sigma_pre
    assert low.tau_pre_Pa == pytest.approx(2000.0) and low.tau_pre_pm_Pa == pytest.approx(100 / math.sqrt(3))
    assert low.lines == (3, 4, 5) and "averaged" in low.notes[0]
    assert high.tau_pre_pm_Pa is None and high.notes == ()  # equal rows, no +- given: exact


# (e) the shipped synthetic file

def test_the_synthetic_smoke_locus_reads_and_fits(monkeypatch, tmp_path):
    monkeypatch.chdir(tmp_path)  # a relative name resolves from the checkout, like every measurement file
    [locus] = read_yield_locus_file(SMOKE)
    fit = fit_yield_locus(locus.normal_stress_Pa, locus.shear_stress_Pa, locus.shear_stress_pm_Pa,
                          locus.sigma_pre_Pa, locus.tau_pre_Pa, locus.tau_pre_pm_Pa)
    assert abs(fit.slope - 0.40) < 0.05 and fit.cohesion_Pa > 0
    mu_star = read_yaml(REPO / "data" / "experimental" / "synthetic_smoke" / "shear_test.yaml")
    assert fit.steady_ratio == pytest.approx(mu_star["bulk_friction_mu_star"], abs=0.01)
    assert fit.sigma_pre_Pa == mu_star["normal_stress_Pa"]
    assert "NOT a measurement" in (REPO / SMOKE).read_text().splitlines()[0]


# (f) the figure

def test_the_figure_of_two_loci_is_written(tmp_path):
    [smoke] = read_yield_locus_file(SMOKE)
    first = fit_yield_locus(smoke.normal_stress_Pa, smoke.shear_stress_Pa, smoke.shear_stress_pm_Pa,
                            smoke.sigma_pre_Pa, smoke.tau_pre_Pa, smoke.tau_pre_pm_Pa)
    sigma = np.array([2000.0, 4000.0, 6000.0, 8000.0])
    second = fit_yield_locus(sigma, 0.45 * sigma - 100.0, [60.0] * 4, 10000.0, 4200.0)  # no UYS circle
    out = tmp_path / "figs" / "yield_locus.png"
    plot_yield_loci([first, second], out, title="two loci")
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000


# a calibration's target from a yield-locus file: the pre-shear's steady ratio

def _calibration_with(tmp_path, rows, **experiment):
    path = tmp_path / "locus.csv"
    path.write_text("\n".join(["pre_shear_stress_Pa,pre_shear_shear_stress_Pa,pre_shear_shear_stress_pm_Pa,"
                               "normal_stress_Pa,shear_stress_Pa,shear_stress_pm_Pa", *rows]) + "\n")
    overlay = tmp_path / "material.yaml"
    overlay.write_text(yaml.safe_dump({"calibration": {"experiment": {"yield_locus_file": str(path), **experiment}}}))
    return overlay


NINE = ["9000,3600,90,7000,2900,80", "9000,3600,90,5000,2100,60", "9000,3600,90,3000,1300,40"]
FIVE = ["5000,2000,50,4000,1700,50", "5000,2000,50,3000,1330,40", "5000,2000,50,2000,950,30"]


def test_a_yield_locus_file_gives_the_pre_shear_ratio_with_one_pre_shears_pm(tmp_path):
    cfg = load_config(_calibration_with(tmp_path, FIVE))
    m = read_measurements(cfg["calibration"])
    assert m.mu_star == pytest.approx(0.40) and m.pre_shear_stress_Pa == 5000.0
    assert m.mu_star_pm == pytest.approx(50.0 / 5000.0)  # one pre-shear's +-, not the mean's SE
    assert "tau_pre/sigma_pre" in m.mu_star_source


def test_several_pre_shear_stresses_need_the_one_named(tmp_path):
    with pytest.raises(ConfigError, match="pre_shear_stress_Pa"):
        load_config(_calibration_with(tmp_path, FIVE + NINE))
    cfg = load_config(_calibration_with(tmp_path, FIVE + NINE, pre_shear_stress_Pa=5000.0))
    assert read_measurements(cfg["calibration"]).mu_star == pytest.approx(0.40)


def test_a_pre_shear_stress_other_than_the_runs_pressure_is_refused(tmp_path):
    with pytest.raises(ConfigError, match="set calibration.base.pressure_Pa: 9000"):
        load_config(_calibration_with(tmp_path, NINE))


def test_a_yield_locus_file_and_a_mu_star_file_together_are_refused(tmp_path):
    with pytest.raises(ConfigError, match="keep one of them"):
        load_config(_calibration_with(tmp_path, FIVE, file="data/experimental/synthetic_smoke/shear_test.yaml"))


def test_a_cohesion_within_its_se_of_zero_leaves_ffc_unbounded_above():
    """c = +5 +- ~15 Pa: a third of the draws have no positive UYS, so ffc has no upper bound; its
    +- must say so (infinite), never a finite width of the draws that happened to be cohesive."""
    sigma = np.array([1000.0, 2000.0, 3000.0, 4000.0])
    fit = fit_yield_locus(sigma, 0.45 * sigma + 5.0, [15.0] * 4, 5000.0, 2150.0, tau_pre_pm=20.0)
    assert 0 < fit.cohesion_Pa < 2 * fit.cohesion_se_Pa
    assert math.isfinite(fit.ffc) and fit.ffc_se == math.inf
    assert any("within 2 SE of zero" in w for w in fit.warnings)
