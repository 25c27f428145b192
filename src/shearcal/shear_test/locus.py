"""The FT4 shear test's yield locus: a weighted Mohr-Coulomb fit tau = tan(phi) sigma + c to the
peak shear points of one pre-shear, and the Jenike/Schulze constructions on it (Schulze,
"Powders and Bulk Solids", ch. 3; ASTM D6773): the unconfined yield strength (UYS, sigma_c), the
major principal stress of steady flow (MPS, sigma_1), the effective angle of internal friction
phi_e and the flow function ffc = sigma_1 / sigma_c.

Uncertainties: the slope and cohesion from the fit's covariance; UYS, MPS, ffc and phi_e from a
seeded Monte Carlo over that covariance and tau_pre's +- (the constructions are nonlinear, ffc
diverges as c -> 0, so a first-order propagation would understate their spread).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np
import xarray as xr
from scipy import linalg, stats

from shearcal.core.yaml_io import ConfigError

MONTE_CARLO_SEED = 20_240_611
MONTE_CARLO_DRAWS = 4000
UNCERTAINTY_METHOD = ("slope, cohesion: weighted least squares (weights 1/tau_pm^2), covariance unscaled; "
                      "UYS, MPS, ffc, phi_e: Monte Carlo over the fit covariance and tau_pre_pm "
                      f"(numpy default_rng seed {MONTE_CARLO_SEED}, {MONTE_CARLO_DRAWS} draws), "
                      "SE = half the 16-84 percentile range")


class LocusError(ConfigError):
    """The shear points give no yield locus (too few, non-physical, or the pre-shear point above
    it). A ConfigError (a ValueError): a user's data, reported in one line like any config error."""


def unconfined_yield_strength(slope: float, cohesion: float) -> float:
    """sigma_c: the diameter of the Mohr circle through the origin (minor principal stress 0)
    tangent to the locus, sigma_c = 2 c (1 + sin phi) / cos phi."""
    phi = math.atan(slope)
    return 2.0 * cohesion * (1.0 + math.sin(phi)) / math.cos(phi)


def steady_flow_circle(slope, cohesion, sigma_pre, tau_pre):
    """(centre s, radius r) of the Mohr circle through the pre-shear point, tangent to the locus.

    Tangency: r = s sin(phi) + c cos(phi) (distance centre-line); through the point:
    (sigma_pre - s)^2 + tau_pre^2 = r^2. A quadratic in s with two roots when the point lies
    below the locus, one when on it, none above. The smaller root is taken: its tangent point
    lies at sigma <= sigma_pre, on the measured locus, while the larger root's lies beyond the
    locus' end at sigma_pre, on an extrapolation where the bed (consolidated at sigma_pre) has no
    yield locus; the two merge when the pre-shear point is on the locus (the Jenike case of a
    locus ending at its tangent point). Works elementwise on arrays; no real root gives NaN.
    """
    phi = np.arctan(slope)
    sin, cos = np.sin(phi), np.cos(phi)
    half_b = sigma_pre + cohesion * sin * cos
    disc = half_b**2 - cos**2 * (sigma_pre**2 + tau_pre**2 - (cohesion * cos) ** 2)
    # a point on the locus gives disc = 0 up to rounding: the tangent circle, not "above"
    disc = np.where((disc < 0) & (disc > -1e-12 * half_b**2), 0.0, disc)
    with np.errstate(invalid="ignore"):
        s = (half_b - np.sqrt(disc)) / cos**2
    return s, s * sin + cohesion * cos


VARIABLES = {  # a YieldLocus scalar: (units, long_name)
    "slope": ("1", "slope of the yield locus tan(phi)"),
    "slope_se": ("1", "standard error of the yield locus slope"),
    "phi_deg": ("degree", "angle of internal friction phi"),
    "phi_se_deg": ("degree", "standard error of phi"),
    "cohesion_Pa": ("Pa", "cohesion c (intercept of the yield locus)"),
    "cohesion_se_Pa": ("Pa", "standard error of the cohesion"),
    "slope_cohesion_cov": ("Pa", "covariance of slope and cohesion"),
    "uys_Pa": ("Pa", "unconfined yield strength sigma_c"),
    "uys_se_Pa": ("Pa", "standard error of the unconfined yield strength"),
    "mps_Pa": ("Pa", "major principal stress of steady flow sigma_1"),
    "mps_se_Pa": ("Pa", "standard error of the major principal stress"),
    "minor_principal_stress_Pa": ("Pa", "minor principal stress of steady flow sigma_2"),
    "ffc": ("1", "flow function ffc = sigma_1 / sigma_c"),
    "ffc_se": ("1", "standard error of the flow function"),
    "phi_e_deg": ("degree", "effective angle of internal friction phi_e"),
    "phi_e_se_deg": ("degree", "standard error of phi_e"),
    "steady_ratio": ("1", "steady-state stress ratio tau_pre / sigma_pre"),
    "steady_ratio_se": ("1", "standard error of tau_pre / sigma_pre"),
    "sigma_pre_Pa": ("Pa", "pre-shear normal stress sigma_pre"),
    "tau_pre_Pa": ("Pa", "steady shear stress of the pre-shear tau_pre"),
    "tau_pre_pm_Pa": ("Pa", "uncertainty of tau_pre (NaN: taken as exact)"),
    "n_points": ("1", "number of shear points"),
    "chi2": ("1", "weighted sum of squared residuals of the fit"),
    "dof": ("1", "degrees of freedom of the fit"),
    "mc_no_mps_fraction": ("1", "fraction of Monte Carlo draws with the pre-shear point above their locus"),
}


@dataclass(frozen=True)
class YieldLocus:
    """One pre-shear's yield locus and what the Jenike/Schulze constructions give (SI; angles in
    degrees; a quantity that is not defined is NaN and ``warnings`` says why)."""

    slope: float  # mu_locus = tan(phi)
    slope_se: float
    phi_deg: float  # angle of internal friction
    phi_se_deg: float
    cohesion_Pa: float
    cohesion_se_Pa: float
    slope_cohesion_cov: float  # Pa (the fit's covariance of slope and cohesion)
    uys_Pa: float  # unconfined yield strength sigma_c
    uys_se_Pa: float
    mps_Pa: float  # major principal stress of steady flow sigma_1
    mps_se_Pa: float
    minor_principal_stress_Pa: float  # sigma_2 of the steady-flow circle
    ffc: float  # flow function sigma_1 / sigma_c
    ffc_se: float
    phi_e_deg: float  # effective angle of internal friction, sin(phi_e) = r / s
    phi_e_se_deg: float
    steady_ratio: float  # tau_pre / sigma_pre
    steady_ratio_se: float
    sigma_pre_Pa: float
    tau_pre_Pa: float
    tau_pre_pm_Pa: float  # NaN: tau_pre taken as exact
    n_points: int
    chi2: float
    dof: int
    mc_no_mps_fraction: float  # Monte Carlo draws with the pre-shear point above their locus (left out)
    uncertainty_method: str
    sigma_n_Pa: tuple[float, ...]  # the shear points (for figures and the record)
    tau_Pa: tuple[float, ...]
    tau_pm_Pa: tuple[float, ...]
    warnings: tuple[str, ...] = ()


    def as_attrs(self) -> dict:
        """Flat attributes (netCDF-safe: warnings joined by '; ')."""
        out = {f"locus_{k}": v for k, v in asdict(self).items() if k in VARIABLES}
        out["locus_uncertainty_method"] = self.uncertainty_method
        out["locus_warnings"] = "; ".join(self.warnings)
        return out

    def as_dataset(self) -> xr.Dataset:
        """The locus as a Dataset: scalars, and the shear points on dimension ``point``."""
        data = {k: xr.DataArray(getattr(self, k), attrs={"units": u, "long_name": n})
                for k, (u, n) in VARIABLES.items()}
        for name, values, long_name in (("normal_stress", self.sigma_n_Pa, "normal stress of the shear point"),
                                        ("shear_stress", self.tau_Pa, "peak shear stress of the shear point"),
                                        ("shear_stress_pm", self.tau_pm_Pa, "uncertainty of the peak shear stress")):
            data[name] = xr.DataArray(np.asarray(values), dims="point", attrs={"units": "Pa", "long_name": long_name})
        return xr.Dataset(data, attrs={"uncertainty_method": self.uncertainty_method,
                                       "warnings": "; ".join(self.warnings)})

    @classmethod
    def from_dataset(cls, ds: xr.Dataset) -> "YieldLocus":
        """The inverse of :meth:`as_dataset` (a locus read back from its netCDF file)."""
        scalars = {k: (int(ds[k]) if k in ("n_points", "dof") else float(ds[k])) for k in VARIABLES}
        warnings = tuple(w for w in ds.attrs.get("warnings", "").split("; ") if w)
        return cls(**scalars, uncertainty_method=ds.attrs["uncertainty_method"],
                   sigma_n_Pa=tuple(map(float, ds["normal_stress"].values)),
                   tau_Pa=tuple(map(float, ds["shear_stress"].values)),
                   tau_pm_Pa=tuple(map(float, ds["shear_stress_pm"].values)), warnings=warnings)


def _checked(name: str, values, positive: bool = False) -> np.ndarray:
    x = np.asarray(values, dtype=float).ravel()
    if not np.all(np.isfinite(x)) or np.any(x <= 0 if positive else x < 0):
        raise LocusError(f"yield locus: {name} must be finite and {'> 0' if positive else '>= 0'}: {x.tolist()}")
    return x


def _half_width(draws: np.ndarray) -> float:
    """Half the 16-84 percentile range of the draws (NaN ones left out): the SD for a normal
    spread, and still a width when ffc's draws have a heavy tail (c near zero); infinite when
    more than 16 % of the draws are (ffc: a UYS that may be zero)."""
    good = draws[~np.isnan(draws)]
    if good.size <= 1:
        return math.nan
    hi, lo = np.percentile(good, [84, 16], method="inverted_cdf")
    return math.inf if math.isinf(hi) else float(hi - lo) / 2


def fit_yield_locus(sigma_n, tau, tau_pm, sigma_pre: float, tau_pre: float,
                    tau_pre_pm: float | None = None) -> YieldLocus:
    """The Mohr-Coulomb yield locus of one pre-shear's shear points (sigma_n, peak tau +- tau_pm,
    Pa) and its Jenike/Schulze constructions; ``tau_pre_pm`` None: tau_pre taken as exact.

    LocusError: fewer than 3 points (2 fix a line with no check, and no SE), a bad value or a
    slope <= 0. A negative cohesion is not an error: the slope still holds, UYS and ffc are NaN
    and ``warnings`` says so; nor is the pre-shear point above the locus (no Mohr circle through
    it is tangent): MPS, ffc and phi_e are NaN and ``warnings`` says so. The +- are taken as the points' SDs (covariance not scaled by the
    reduced chi2: with 1-3 degrees of freedom chi2 is too noisy to rescale by; a chi2 that
    rejects the +- is a warning instead).
    """
    sigma_n, tau = _checked("normal stresses", sigma_n), _checked("shear stresses", tau)
    tau_pm = _checked("shear stress +-", tau_pm, positive=True)
    if not (sigma_n.size == tau.size == tau_pm.size):
        raise LocusError(f"yield locus: {sigma_n.size} normal stresses, {tau.size} shear stresses, {tau_pm.size} +-")
    if sigma_n.size < 3:
        raise LocusError(f"yield locus: {sigma_n.size} shear point(s); at least 3 are needed for a fit with an error")
    if np.unique(sigma_n).size < 2:
        raise LocusError(f"yield locus: all shear points at one normal stress ({sigma_n[0]} Pa): no slope")
    sigma_pre = float(_checked("sigma_pre", [sigma_pre], positive=True)[0])
    tau_pre = float(_checked("tau_pre", [tau_pre], positive=True)[0])
    if tau_pre_pm is not None:
        tau_pre_pm = float(_checked("tau_pre_pm", [tau_pre_pm], positive=True)[0])
    if np.any(sigma_n >= sigma_pre):
        raise LocusError(f"yield locus: shear point(s) at normal stress {sigma_n[sigma_n >= sigma_pre].tolist()} Pa >= "
                         f"sigma_pre {sigma_pre} Pa: a shear point above its pre-shear stress consolidates the bed further")

    # weighted linear least squares, solved directly (the model is linear: no iteration, no
    # tolerance left in the intercept); covariance (A^T W A)^-1
    design = np.column_stack([sigma_n, np.ones_like(sigma_n)]) / tau_pm[:, None]
    (slope, cohesion), *_ = linalg.lstsq(design, tau / tau_pm)
    cov = linalg.inv(design.T @ design)
    slope, cohesion = float(slope), float(cohesion)
    slope_se, cohesion_se = (float(v) for v in np.sqrt(np.diag(cov)))
    if slope <= 0:
        raise LocusError(f"yield locus: slope {slope:.3g} +- {slope_se:.2g} <= 0: the shear points do not rise with "
                         "the normal stress (no angle of internal friction)")
    chi2 = float(np.sum(((tau - slope * sigma_n - cohesion) / tau_pm) ** 2))
    dof = sigma_n.size - 2

    warnings = []
    s, r = (float(v) for v in steady_flow_circle(slope, cohesion, sigma_pre, tau_pre))
    if not math.isfinite(s):
        # the locus still holds (slope, c, UYS); only the steady-flow circle has no tangent: a
        # cohesionless bed's peaks can come at its steady ratio, the pre-shear point on the locus
        above = tau_pre - (slope * sigma_pre + cohesion)
        warnings.append(f"the pre-shear point (sigma_pre {sigma_pre:.6g} Pa, tau_pre {tau_pre:.6g} Pa) lies {above:.4g} Pa "
                        f"above the fitted locus (tau_pre +- {tau_pre_pm or 0.0:.3g} Pa): no Mohr circle through it is "
                        "tangent to the locus, so MPS, FFc and phi_e are not defined")
    mps = s + r
    if cohesion <= 0:
        warnings.append(f"negative cohesion c = {cohesion:.4g} +- {cohesion_se:.2g} Pa: UYS and FFc not defined")
    elif cohesion < 2 * cohesion_se:
        warnings.append(f"cohesion c = {cohesion:.4g} +- {cohesion_se:.2g} Pa is within 2 SE of zero: the powder "
                        "may be cohesionless (UYS consistent with 0, FFc unbounded above)")
    if dof > 0 and stats.chi2.sf(chi2, dof) < 0.01:
        warnings.append(f"chi2 = {chi2:.3g} for {dof} degree(s) of freedom: the points scatter more than their +- "
                        "(or the locus is curved); the stated SEs are too small")
    if r >= s:
        warnings.append(f"the steady-flow Mohr circle reaches tension (sigma_2 = {s - r:.4g} Pa < 0): phi_e not defined")
    uys = unconfined_yield_strength(slope, cohesion) if cohesion > 0 else math.nan

    # Monte Carlo: (slope, c) from the fit's normal law, tau_pre from its own (independent: a
    # separate measurement, the pre-shear before each point)
    rng = np.random.default_rng(MONTE_CARLO_SEED)
    m_d, c_d = rng.multivariate_normal([slope, cohesion], cov, size=MONTE_CARLO_DRAWS).T
    tp_d = tau_pre + (tau_pre_pm or 0.0) * rng.standard_normal(MONTE_CARLO_DRAWS)
    m_d = np.where(m_d > 0, m_d, np.nan)  # a draw with no friction angle has no circles
    s_d, r_d = steady_flow_circle(m_d, c_d, sigma_pre, tp_d)
    phi_d = np.arctan(m_d)
    uys_d = 2 * c_d * (1 + np.sin(phi_d)) / np.cos(phi_d)  # continues through c <= 0: its spread is still the SE
    mps_d = s_d + r_d
    lost = np.mean(~np.isfinite(mps_d))
    if lost > 0.01:
        warnings.append(f"{lost:.0%} of the Monte Carlo draws put the pre-shear point above the locus (left out): "
                        "the MPS and phi_e uncertainties are understated")
    with np.errstate(divide="ignore", invalid="ignore"):
        # a draw with UYS <= 0 has no finite ffc: unbounded above, not left out (left out, a
        # cohesion within its SE of zero would read a finite, far too narrow ffc +-)
        ffc_d = np.where(uys_d > 0, mps_d / uys_d, np.inf)
        phi_e_d = np.degrees(np.arcsin(r_d / s_d))

    return YieldLocus(
        slope=slope, slope_se=slope_se, phi_deg=math.degrees(math.atan(slope)),
        phi_se_deg=math.degrees(slope_se / (1 + slope**2)),  # d atan(m)/dm
        cohesion_Pa=cohesion, cohesion_se_Pa=cohesion_se, slope_cohesion_cov=float(cov[0, 1]),
        uys_Pa=uys, uys_se_Pa=_half_width(uys_d) if cohesion > 0 else math.nan,
        mps_Pa=mps, mps_se_Pa=_half_width(mps_d) if math.isfinite(mps) else math.nan, minor_principal_stress_Pa=s - r,
        ffc=mps / uys if cohesion > 0 else math.nan,
        ffc_se=_half_width(ffc_d) if cohesion > 0 and math.isfinite(mps) else math.nan,
        phi_e_deg=math.degrees(math.asin(r / s)) if r < s else math.nan,
        phi_e_se_deg=_half_width(phi_e_d) if r < s else math.nan,
        steady_ratio=tau_pre / sigma_pre,
        steady_ratio_se=(tau_pre_pm / sigma_pre) if tau_pre_pm is not None else math.nan,
        sigma_pre_Pa=sigma_pre, tau_pre_Pa=tau_pre,
        tau_pre_pm_Pa=tau_pre_pm if tau_pre_pm is not None else math.nan,
        n_points=int(sigma_n.size), chi2=chi2, dof=dof, mc_no_mps_fraction=float(lost), uncertainty_method=UNCERTAINTY_METHOD,
        sigma_n_Pa=tuple(sigma_n.tolist()), tau_Pa=tuple(tau.tolist()), tau_pm_Pa=tuple(tau_pm.tolist()),
        warnings=tuple(warnings),
    )
