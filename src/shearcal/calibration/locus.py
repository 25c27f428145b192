"""The shear test at the calibrated pair (issue 28, items 5 and 6): the yield locus there and at
rolling frictions either side, and mu_r calibrated on the locus slope beside mu_r calibrated on
the steady ratio, from the same runs.

The paper compares a steady HSS ratio with the FT4's mu*_exp, which is a yield-locus slope (its
eq. 3). Here each design point is a whole shear test (pre-shear, shear points, locus; one per
seed), so both readings come from the same packings at the same numerics: the pre-shear's steady
tau/sigma_zz and the locus slope. A straight line of each against mu_r at the sliding test's mu,
solved for its target, gives two mu_r; their difference is what the like-for-like comparison moves.
"""

from __future__ import annotations

import math
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
import yaml  # noqa: E402

from shearcal.calibration.design import snap  # noqa: E402
from shearcal.core import atomic  # noqa: E402
from shearcal.core.config import merge_run  # noqa: E402
from shearcal.core.measurements import read_measurements  # noqa: E402
from shearcal.core.provenance import provenance_attrs  # noqa: E402
from shearcal.core.statistics import invert_line, weighted_line  # noqa: E402
from shearcal.core.yield_locus_file import read_yield_locus_file  # noqa: E402
from shearcal.shear_test.locus import YieldLocus, fit_yield_locus  # noqa: E402
from shearcal.shear_test.locus_plot import plot_yield_loci  # noqa: E402
from shearcal.shear_test.plan import pre_shear  # noqa: E402
from shearcal.shear_test.stage import LOCUS_COLUMNS, POOLED_COLUMNS, locus_row, markdown_table, pooled_row  # noqa: E402

READINGS = (("steady", "pre-shear steady tau/sigma_zz"), ("slope", "yield-locus slope"))


def calibration_pressure(settings: dict) -> float:
    """The normal stress the calibration's runs are at [Pa]: the locus line's sigma_pre."""
    return float(merge_run(settings, settings["calibration"]["base"])["pressure_Pa"])


def design(settings: dict, calibration_nc: Path, out_yaml: Path) -> dict:
    """The shear tests around the calibrated pair: at the sliding test's mu, the calibrated mu_r
    at every shear_test.pre_shear_stresses_Pa and at the calibration's pressure, and mu_r + each
    of shear_test.calibrated_pair.mu_r_offsets (snapped into the calibration's box) at the
    calibration's pressure; each with every shear_test seed."""
    cal, spec = settings["calibration"], settings["shear_test"]
    with xr.open_dataset(calibration_nc) as ds:
        a = dict(ds.attrs)
    pressure = calibration_pressure(settings)
    record: dict = {"calibration_pressure_Pa": pressure, "proposals": []}
    if a["status"] != "ok":
        record.update(reason=f"no calibrated pair ({a['status']}: {a['status_reason']}): no shear test to run")
    else:
        lower = np.array([cal["mu_range"][0], cal["mu_r_range"][0]])
        upper = np.array([cal["mu_range"][1], cal["mu_r_range"][1]])
        mu, mu_r = (float(v) for v in snap([a["experiment_mu"], a["mu_r_median"]], lower, upper))
        record.update(calibrated={"mu": mu, "mu_r": mu_r, "mu_r_sd": float(a["mu_r_68_high"] - a["mu_r_68_low"]) / 2})
        tests = [(0.0, s) for s in sorted({*spec["pre_shear_stresses_Pa"], pressure})]
        tests += [(float(off), pressure) for off in spec["calibrated_pair"]["mu_r_offsets"]]
        for off, sigma_pre in tests:
            m, r = (float(v) for v in snap([mu, mu_r + off], lower, upper))
            for seed in spec.get("seeds") or [None]:
                p = pre_shear(settings, m, r, sigma_pre, seed)
                record["proposals"].append({"mu": m, "mu_r": r, "mu_r_offset": off, "sigma_pre_Pa": float(sigma_pre),
                                            "seed": p.seed, "pre_shear": p.name})
    atomic.write_text(out_yaml, yaml.safe_dump(record, sort_keys=False))
    return record


def targets(settings: dict) -> dict[str, tuple[float, float, str]]:
    """Each reading's experimental target (value, +-, source). A yield-locus file gives both: its
    pre-shear's steady ratio and its points' fitted slope at that sigma_pre. A single mu*_exp (the
    paper's glass beads) is a locus slope by the FT4's definition (eq. 3), so it is both targets:
    the steady one is the paper's comparison, the slope one the like-for-like."""
    cal = settings["calibration"]
    m = read_measurements(cal)
    out = {"steady": (m.mu_star, m.mu_star_pm, m.mu_star_source)}
    where = cal["experiment"].get("yield_locus_file")
    if where is None:
        out["slope"] = (m.mu_star, m.mu_star_pm, m.mu_star_source + " (eq. 3: a yield-locus slope)")
        return out
    locus = next(lo for lo in read_yield_locus_file(where) if math.isclose(lo.sigma_pre_Pa, m.pre_shear_stress_Pa))
    fit = fit_yield_locus(locus.normal_stress_Pa, locus.shear_stress_Pa, locus.shear_stress_pm_Pa,
                          locus.sigma_pre_Pa, locus.tau_pre_Pa, locus.tau_pre_pm_Pa)
    out["slope"] = (fit.slope, fit.slope_se, f"{where}: the Mohr-Coulomb slope of its {fit.n_points} points at "
                                             f"{locus.sigma_pre_Pa:g} Pa (c = {fit.cohesion_Pa:.3g} Pa)")
    return out


def _reading(loci: list[YieldLocus], key: str) -> tuple[float, float, str]:
    """A reading's mean over the seeds and its SE: the seeds' scatter over sqrt(n) (the fits'
    SEs understate it: their points share one packing), or one locus' own SE, said so."""
    values = np.array([lo.slope if key == "slope" else lo.steady_ratio for lo in loci])
    if len(loci) >= 2:
        return float(values.mean()), float(values.std(ddof=1) / math.sqrt(len(values))), "seeds' scatter"
    lo = loci[0]
    return float(values[0]), float(lo.slope_se if key == "slope" else lo.steady_ratio_se), "one locus' own SE (understated)"


def _loci_by_test(design_yaml: Path, locus_ncs: list[Path]) -> tuple[dict, dict, list[str]]:
    plan = yaml.safe_load(Path(design_yaml).read_text())
    by_name = {p["pre_shear"]: p for p in plan["proposals"]}
    groups: dict[tuple[float, float], list[YieldLocus]] = {}
    failed = []
    for path in locus_ncs:
        p = by_name[Path(path).parent.name]
        with xr.open_dataset(path) as ds:
            if ds.attrs["status"] != "ok":
                failed.append(f"{p['pre_shear']}: {ds.attrs['status_reason']}")
                continue
            groups.setdefault((p["mu_r"], p["sigma_pre_Pa"]), []).append(YieldLocus.from_dataset(ds))
    return plan, groups, failed


RESOLVED_Z = 2.0  # a reading resolves mu_r when its line's slope against mu_r is this many SEs from 0


def _paired_difference(loci: list[YieldLocus]) -> tuple[float, float]:
    """slope - steady at one test, paired seed by seed (its SE: their scatter; one seed: the
    two SEs in quadrature)."""
    d = np.array([lo.slope - lo.steady_ratio for lo in loci])
    if len(d) >= 2:
        return float(d.mean()), float(d.std(ddof=1) / math.sqrt(len(d)))
    return float(d[0]), float(math.hypot(loci[0].slope_se, loci[0].steady_ratio_se))


def invert(groups: dict, pressure: float, goal: dict, centre_mu_r: float) -> dict:
    """Per reading: the weighted line against mu_r at the calibration's pressure, solved for its
    target (mu_r, its SE from the line, the experiment's +- in mu_r), and whether the line's slope
    resolves mu_r at all (RESOLVED_Z). Two estimates of the shift mu_r(slope) - mu_r(steady):
    ``direct``, the difference of the two roots (both resolved; the two SEs in quadrature, exact
    only if the readings were uncorrelated), and ``paired``, from the locus slope's offset above
    the steady ratio at the calibrated pair (paired seed by seed) through the steady line's slope:
    (T_slope - T_steady - d) / (d steady / d mu_r), which assumes the offset d does not change
    over the shift."""
    rows = sorted((mu_r, loci) for (mu_r, s), loci in groups.items() if math.isclose(s, pressure))
    out: dict = {"points": [(mu_r, {k: _reading(loci, k) for k, _ in READINGS}, len(loci)) for mu_r, loci in rows]}
    for key, _ in READINGS:
        if len(rows) < 2:
            out[key] = {"reason": f"{len(rows)} rolling friction(s) with a locus at {pressure:g} Pa: no line"}
            continue
        x = np.array([r for r, _, _ in out["points"]])
        y = np.array([v[key][0] for _, v, _ in out["points"]])
        se = np.array([v[key][1] for _, v, _ in out["points"]])
        (_, c1), cov, _ = weighted_line(x, y, se)
        c1_se = float(np.sqrt(cov[1, 1]))
        line = {"line_slope": float(c1), "line_slope_se": c1_se}
        if not c1 / c1_se >= RESOLVED_Z:
            out[key] = {**line, "reason": f"not resolved: this reading's slope against mu_r is {c1:.3f} ± {c1_se:.3f} "
                                          f"(under {RESOLVED_Z:g} SE from 0 over mu_r {x.min():.3f} to {x.max():.3f}): "
                                          "more seeds or a wider span of mu_r"}
            continue
        root, root_se, _ = invert_line(x, y, se, goal[key][0])
        out[key] = {**line, "mu_r": root, "se": root_se, "experiment_pm": goal[key][1] / abs(c1),
                    "extrapolated": not (x.min() <= root <= x.max())}
    if "mu_r" in out["steady"] and "mu_r" in out["slope"]:
        out["direct"] = {"shift": out["slope"]["mu_r"] - out["steady"]["mu_r"],
                         "se": math.hypot(out["slope"]["se"], out["steady"]["se"])}
    centre = next((loci for (mu_r, s), loci in groups.items()
                   if math.isclose(mu_r, centre_mu_r) and math.isclose(s, pressure)), None)
    if centre and "mu_r" in out["steady"]:
        d, d_se = _paired_difference(centre)
        c1, c1_se = out["steady"]["line_slope"], out["steady"]["line_slope_se"]
        shift = (goal["slope"][0] - goal["steady"][0] - d) / c1
        out["paired"] = {"shift": shift, "se": math.hypot(d_se / c1, shift * c1_se / c1), "difference": d,
                         "difference_se": d_se}
    best = out.get("direct") or out.get("paired")
    if best:
        out["shift"], out["shift_se"] = best["shift"], best["se"]
        out["shift_method"] = "direct" if "direct" in out else "paired"
    return out


def _ratio(a: float, b: float) -> str:
    return f"{a / b:.2g}" if b > 0 else ""


def _figure(result: dict, goal: dict, pressure: float, calibrated: dict, out_png: Path) -> None:
    fig, ax = plt.subplots(figsize=(6.4, 4.4), constrained_layout=True)
    for (key, label), colour in zip(READINGS, ("tab:blue", "tab:red")):
        pts = result["points"]
        x = np.array([r for r, _, _ in pts])
        ax.errorbar(x, [v[key][0] for _, v, _ in pts], yerr=[v[key][1] for _, v, _ in pts], fmt="o", capsize=3,
                    color=colour, label=f"{label} (± 1 SE)")
        value, pm, _ = goal[key]
        ax.axhspan(value - pm, value + pm, color=colour, alpha=0.12)
        ax.axhline(value, color=colour, lw=0.8, ls=":")
        inv = result.get(key, {})
        if "mu_r" in inv:
            grid = np.linspace(min(x.min(), inv["mu_r"]), max(x.max(), inv["mu_r"]), 50)
            ax.plot(grid, value + inv["line_slope"] * (grid - inv["mu_r"]), color=colour, lw=1)
            ax.axvline(inv["mu_r"], color=colour, lw=1, ls="--")
    ax.axvline(calibrated["mu_r"], color="k", lw=0.8, ls="-.", label="calibrated mu_r (steady HSS runs)")
    ax.set_xlabel("rolling friction $\\mu_r$ [1]")
    ax.set_ylabel("bulk friction [1]")
    ax.set_title(f"shear tests at mu = {calibrated['mu']:.3g}, $\\sigma_{{pre}}$ = {pressure / 1e3:.3g} kPa "
                 "(bands: targets ± experiment)", fontsize=9)
    ax.legend(fontsize=8)
    atomic.save_figure(fig, out_png)


def report(settings: dict, calibration_nc: Path, design_yaml: Path, locus_ncs: list[Path], out_md: Path,
           out_nc: Path, out_png: Path, out_loci_png: Path) -> dict:
    """The two calibrations of mu_r from the shear tests around the calibrated pair (Markdown,
    netCDF, the line figure) and the calibrated pair's loci at each pre-shear stress (the peak
    against steady flow, paired seed by seed; a figure of the first seed's loci)."""
    plan, groups, failed = _loci_by_test(design_yaml, locus_ncs)
    pressure = plan["calibration_pressure_Pa"]
    lines = [f"# The shear test at the calibrated pair: mu_r from the locus slope against mu_r from the steady ratio "
             f"({settings['profile']} profile)", ""]
    ds = xr.Dataset(attrs={**provenance_attrs(), "status": "failed", "status_reason": plan.get("reason", "")})
    if "calibrated" not in plan:
        lines.append(plan["reason"])
        atomic.write_text(out_md, "\n".join(lines) + "\n")
        atomic.write_netcdf(ds, out_nc)
        for png in (out_png, out_loci_png):
            fig, ax = plt.subplots(figsize=(6, 2))
            ax.axis("off")
            ax.text(0.5, 0.5, plan["reason"], ha="center", wrap=True)
            atomic.save_figure(fig, png)
        return {}
    c = plan["calibrated"]
    goal = targets(settings)
    result = invert(groups, pressure, goal, c["mu_r"])
    seeds = len(settings["shear_test"].get("seeds") or [None])
    lines += [f"Calibrated pair (steady HSS runs of the calibration, its own numerics): mu = {c['mu']:.3f}, "
              f"mu_r = {c['mu_r']:.3f} ± {c['mu_r_sd']:.3f}. Around it, whole shear tests on the shear test's "
              f"numerics ({seeds} seed(s) each: pre-shear, shear points, locus), at sigma_pre = {pressure:g} Pa; "
              + ("each reading's ± is its SE over the seeds." if seeds >= 2 else
                 "one seed: each reading's ± is that locus' own SE, understated (the shear test's table sets the "
                 "seeds' scatter beside it)."), "",
              "| mu_r | loci | pre-shear steady tau/sigma_zz | locus slope |", "|---|---|---|---|"]
    for mu_r, v, n in result["points"]:
        lines.append(f"| {mu_r:.3f} | {n} | {v['steady'][0]:.4f} ± {v['steady'][1]:.4f} | "
                     f"{v['slope'][0]:.4f} ± {v['slope'][1]:.4f} |")
    lines += ["", "| reading | target | mu_r | SE (runs) | ± (experiment) | target's source |", "|---|---|---|---|---|---|"]
    attrs = {"calibrated_mu": c["mu"], "calibrated_mu_r": c["mu_r"], "pressure_Pa": pressure}
    for key, label in READINGS:
        inv = result[key]
        value, pm, source = goal[key]
        attrs[f"{key}_target"], attrs[f"{key}_target_pm"] = value, pm
        if "mu_r" not in inv:
            lines.append(f"| {label} | {value:.4f} ± {pm:.4f} | | | | {inv['reason']} |")
            attrs[f"{key}_reason"] = inv["reason"]
            continue
        note = " (extrapolated past the runs)" if inv["extrapolated"] else ""
        lines.append(f"| {label} | {value:.4f} ± {pm:.4f} | {inv['mu_r']:.3f}{note} | {inv['se']:.3f} | "
                     f"{inv['experiment_pm']:.3f} | {atomic.markdown_cell(source)} |")
        attrs.update({f"{key}_mu_r": inv["mu_r"], f"{key}_mu_r_se": inv["se"],
                      f"{key}_mu_r_experiment_pm": inv["experiment_pm"]})
    estimates = []
    for method, text in (("direct", "the two lines' roots, the SEs in quadrature (the readings share packings: "
                                     "exact only if they are uncorrelated)"),
                         ("paired", "the locus slope's offset above the steady ratio at the calibrated pair, paired "
                                    "seed by seed, through the steady line's slope (assumes the offset does not change "
                                    "over the shift)")):
        est = result.get(method)
        if est:
            attrs.update({f"shift_{method}_mu_r": est["shift"], f"shift_{method}_mu_r_se": est["se"]})
            extra = (f"; offset slope - steady {est['difference']:+.4f} ± {est['difference_se']:.4f}"
                     if method == "paired" else "")
            estimates.append(f"- {method}: {est['shift']:+.3f} ± {est['se']:.3f} (z = {_ratio(est['shift'], est['se'])}), "
                             f"from {text}{extra}")
    if "shift" in result:
        attrs.update(shift_mu_r=result["shift"], shift_mu_r_se=result["shift_se"], shift_method=result["shift_method"])
        lines += ["", f"**Calibrating on the locus slope instead of the steady ratio moves mu_r by {result['shift']:+.3f} ± "
                      f"{result['shift_se']:.3f}** ({result['shift_method']} estimate; each estimate that exists:)", "",
                  *estimates]
    else:
        lines += ["", "No estimate of the shift: the steady reading has no resolved line here."]
    lines += ["", f"## The yield locus at the calibrated pair (mu = {c['mu']:.3f}, mu_r = {c['mu_r']:.3f})", "",
              "Each pre-shear stress over its seeds (± the seeds' scatter over sqrt(n)); slope - steady paired seed "
              "by seed (the peaks above steady flow: > 0).", "",
              "| " + " | ".join(h for _, h in POOLED_COLUMNS) + " |", "|" + "---|" * len(POOLED_COLUMNS)]
    first = []
    for (mu_r, sigma_pre), loci in sorted(groups.items()):
        if math.isclose(mu_r, c["mu_r"]):
            row = pooled_row(c["mu"], mu_r, sigma_pre, loci, seeds)
            lines.append("| " + " | ".join(atomic.markdown_cell(row.get(k, "")) for k, _ in POOLED_COLUMNS) + " |")
            first.append(loci[0])
    centre = [p for p in plan["proposals"] if p["mu_r_offset"] == 0.0]
    by_name = {Path(path).parent.name: path for path in locus_ncs}
    rows = [locus_row(by_name[p["pre_shear"]], p["mu"], p["mu_r"], p["sigma_pre_Pa"], p["seed"])[0]
            for p in centre if p["pre_shear"] in by_name]
    lines += ["", "Every locus at the calibrated pair: the Mohr-Coulomb fit and the Jenike/Schulze constructions (± one "
                  "standard error of the fit; a locus' points share its pre-shear's packing).", "",
              *markdown_table(LOCUS_COLUMNS, rows)]
    if failed:
        lines += ["", f"{len(failed)} shear test(s) gave no locus (left out): " + "; ".join(failed)]
    atomic.write_text(out_md, "\n".join(lines) + "\n")
    ds.attrs.update(status="ok", status_reason="", **attrs)
    atomic.write_netcdf(ds, out_nc)
    _figure(result, goal, pressure, c, out_png)
    if first:
        plot_yield_loci(first, out_loci_png, title=f"HSS shear test at the calibrated pair, mu = {c['mu']:.3g}, "
                                                   f"mu_r = {c['mu_r']:.3g} (first seed)")
    else:
        fig, ax = plt.subplots(figsize=(6, 2))
        ax.axis("off")
        ax.text(0.5, 0.5, "no yield locus at the calibrated pair (see the table)", ha="center")
        atomic.save_figure(fig, out_loci_png)
    return {**result, "targets": goal}

