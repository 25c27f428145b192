"""The shear-test stage's jobs: a pre-shear (an HSS run under normal-stress control whose end
restart the shear points start from) and the yield loci from the points' peaks."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import xarray as xr

from shearcal.core import atomic
from shearcal.core import statistics as st
from shearcal.hss.run import run_hss
from shearcal.shear_test.locus import LocusError, YieldLocus, fit_yield_locus
from shearcal.shear_test.locus_plot import plot_yield_loci

END_RESTART = "restart.shear.end"  # hss/run.in: written at the end of the shear


def run_pre_shear(settings: dict, name: str, out_nc: Path, out_restart: Path, log_file: Path, ranks: int,
                  launcher: str) -> None:
    """The pre-shear and its end restart as the job's two outputs. A pre-shear that did not end
    ok leaves an empty restart: its points record the pre-shear's status, never a peak."""
    ds = run_hss(settings, name, Path(out_nc), Path(log_file), ranks, launcher)
    end = Path(out_nc).parent / "work" / END_RESTART
    if ds.attrs["status"] == "ok" and end.exists():
        atomic.copy_file(end, out_restart)
    else:
        atomic.write_text(out_restart, "")


def pre_shear_point(run_nc: Path) -> tuple[float, float, float]:
    """(sigma_pre, tau_pre, its SE) of a pre-shear: the steady window's mean sigma_zz and shear
    stress, the SE by the HSS runs' estimator (core.statistics.SE_METHOD)."""
    ds = xr.open_dataset(run_nc)
    if ds.attrs["status"] != "ok":
        raise LocusError(f"{run_nc}: the pre-shear is {ds.attrs['status']} ({ds.attrs['status_reason']})")
    window = ds.where(ds["strain"] >= ds.attrs["steady_start_strain"], drop=True)
    step = float(np.median(np.diff(window["strain"].values)))
    tau = window["tau_xz"].values
    return float(window["sigma_zz"].mean()), float(tau.mean()), st.steady_standard_error(tau, step)


def point_rows(point_ncs: list[Path]) -> list[dict]:
    rows = []
    for path in point_ncs:
        a = xr.open_dataset(path).attrs
        rows.append({"point": a["point_name"], "status": a["status"], "reason": a["status_reason"],
                     "sigma_n_Pa": a["normal_stress_Pa"], "peak_found": bool(a.get("peak_found", 0)),
                     "peak_strain": a.get("peak_strain", np.nan), "peak_tau_Pa": a.get("peak_tau_Pa", np.nan),
                     "peak_tau_se_Pa": a.get("peak_tau_se_Pa", np.nan),
                     "peak_sigma_zz_Pa": a.get("peak_sigma_zz_Pa", np.nan), "note": a.get("peak_note", "")})
    return rows


def locus_of(pre_shear_nc: Path, point_ncs: list[Path]) -> tuple[YieldLocus | None, list[dict], str]:
    """The locus of one pre-shear's points (those with a peak), its rows, and why there is none.
    A point's normal stress is sigma_zz at its peak (the stress state at failure; at constant
    height it has moved from sigma_n)."""
    rows = point_rows(point_ncs)
    used = [r for r in rows if r["status"] == "ok" and r["peak_found"]]
    try:
        sigma_pre, tau_pre, tau_pre_se = pre_shear_point(pre_shear_nc)
        locus = fit_yield_locus([r["peak_sigma_zz_Pa"] for r in used], [r["peak_tau_Pa"] for r in used],
                                [r["peak_tau_se_Pa"] for r in used], sigma_pre, tau_pre, tau_pre_se)
    except LocusError as exc:
        left = len(rows) - len(used)
        return None, rows, f"{exc}" + (f" ({left} of {len(rows)} points without a peak)" if left else "")
    return locus, rows, ""


def write_locus(pre_shear_nc: Path, point_ncs: list[Path], out_nc: Path) -> None:
    locus, rows, reason = locus_of(pre_shear_nc, point_ncs)
    ds = locus.as_dataset() if locus else xr.Dataset()
    ds.attrs.update(status="ok" if locus else "failed", status_reason=reason, pre_shear=str(pre_shear_nc),
                    points=", ".join(f"{r['point']}: {r['status']}{'' if r['peak_found'] else ' (no peak)'}"
                                     for r in rows))
    atomic.write_netcdf(ds, out_nc)
    print(f"locus of {Path(pre_shear_nc).parent.name}: {ds.attrs['status']} {reason}".rstrip(), file=sys.stderr)


LOCUS_COLUMNS = [("mu", "mu"), ("mu_r", "mu_r"), ("sigma_pre_kPa", "sigma_pre (kPa)"), ("seed", "seed"),
                 ("steady", "tau_pre/sigma_pre"), ("slope", "locus slope"), ("phi", "phi (deg)"), ("c", "c (Pa)"),
                 ("uys", "UYS (kPa)"), ("mps", "MPS (kPa)"), ("ffc", "FFc"), ("phi_e", "phi_e (deg)"),
                 ("points", "points"), ("status", "status")]
POOLED_COLUMNS = [("mu", "mu"), ("mu_r", "mu_r"), ("sigma_pre_kPa", "sigma_pre (kPa)"), ("seeds", "seeds (loci)"),
                  ("steady", "tau_pre/sigma_pre"), ("slope", "locus slope"),
                  ("scatter", "slope SD between seeds / its fitted SE"), ("difference", "slope - steady (paired)"),
                  ("z", "z")]


def _pm(value: float, se: float, scale: float = 1.0, digits: int = 3) -> str:
    if not np.isfinite(value):
        return ""
    return f"{value * scale:.{digits}g} ± {se * scale:.2g}" if np.isfinite(se) else f"{value * scale:.{digits}g}"


def _mean_se(x: np.ndarray) -> tuple[float, float]:
    return float(np.mean(x)), float(np.std(x, ddof=1) / np.sqrt(len(x)))


def pooled_row(mu: float, mu_r: float, sigma_pre: float, loci: list[YieldLocus], total: int) -> dict:
    """One (pair, sigma_pre) over its seeds: each seed a repeated sample, so the SEs are the seeds'
    scatter over sqrt(n) (not the fits' SEs, whose points share one packing), and the locus slope
    minus the steady ratio is paired seed by seed: whether the peaks lie above steady flow."""
    row = {"mu": mu, "mu_r": mu_r, "sigma_pre_kPa": f"{sigma_pre / 1e3:.3g}", "seeds": f"{len(loci)} of {total}"}
    if len(loci) < 2:
        return {**row, "z": "fewer than 2 loci: no scatter"}
    slope = np.array([lo.slope for lo in loci])
    steady = np.array([lo.steady_ratio for lo in loci])
    fitted = float(np.sqrt(np.mean([lo.slope_se**2 for lo in loci])))
    diff, diff_se = _mean_se(slope - steady)
    return {**row, "steady": _pm(*_mean_se(steady)), "slope": _pm(*_mean_se(slope)),
            "scatter": f"{np.std(slope, ddof=1) / fitted:.2g}", "difference": _pm(diff, diff_se),
            "z": f"{diff / diff_se:.2g}" if diff_se > 0 else ""}


def locus_row(path: Path, mu: float, mu_r: float, sigma_pre: float, seed: int) -> tuple[dict, YieldLocus | None]:
    """One locus.nc as a row of LOCUS_COLUMNS, and the locus (None: there is none; the row says why)."""
    ds = xr.open_dataset(path)
    row = {"mu": mu, "mu_r": mu_r, "sigma_pre_kPa": f"{sigma_pre / 1e3:.3g}", "seed": seed, "status": ds.attrs["status"]}
    if ds.attrs["status"] != "ok":
        row["status"] = f"no locus: {ds.attrs['status_reason']}"
        return row, None
    locus = YieldLocus.from_dataset(ds)
    row.update(steady=_pm(locus.steady_ratio, locus.steady_ratio_se), slope=_pm(locus.slope, locus.slope_se),
               phi=_pm(locus.phi_deg, locus.phi_se_deg), c=_pm(locus.cohesion_Pa, locus.cohesion_se_Pa),
               uys=_pm(locus.uys_Pa, locus.uys_se_Pa, 1e-3), mps=_pm(locus.mps_Pa, locus.mps_se_Pa, 1e-3),
               ffc=_pm(locus.ffc, locus.ffc_se), phi_e=_pm(locus.phi_e_deg, locus.phi_e_se_deg), points=locus.n_points)
    if locus.warnings:
        row["status"] = "ok; " + "; ".join(locus.warnings)
    return row, locus


def markdown_table(columns, entries) -> list[str]:
    return ["| " + " | ".join(h for _, h in columns) + " |", "|" + "---|" * len(columns)] + [
        "| " + " | ".join(atomic.markdown_cell(r.get(k, "")) for k, _ in columns) + " |" for r in entries]


def write_report(locus_ncs: list[Path], meta: list[tuple[float, float, float, int]], out_md: Path,
                 figures: dict) -> None:
    """The table of every locus (``meta``: each one's mu, mu_r, sigma_pre and seed), the loci of a
    (pair, sigma_pre) pooled over their seeds, and a figure per pair (``figures``: (mu, mu_r) ->
    PNG) of its first seed's loci."""
    rows, groups = [], {}
    for path, (mu, mu_r, sigma_pre, seed) in zip(locus_ncs, meta):
        row, locus = locus_row(path, mu, mu_r, sigma_pre, seed)
        group = groups.setdefault((mu, mu_r, sigma_pre), [])
        if locus is not None:
            group.append((seed, locus))
        rows.append(row)
    totals = {key: sum(1 for m in meta if (m[0], m[1], m[2]) == key) for key in groups}
    pooled = [pooled_row(*key, [lo for _, lo in group], totals[key]) for key, group in groups.items()]

    table = markdown_table

    lines = ["# The shear test in HSS: yield loci", "",
             "Each (pair, sigma_pre) over its seeds (each seed a new packing, pre-shear and points: a repeated "
             "sample). ± = the seeds' scatter over sqrt(n); the slope's scatter between seeds is set against "
             "the fits' own SE; slope - steady is paired seed by seed, z = its mean over its SE "
             "(the peaks above steady flow: > 0).", "", *table(POOLED_COLUMNS, pooled), "",
             "## Every locus", "",
             "One pre-shear (normal-stress control, steady state) and its shear points' peaks: the Mohr-Coulomb "
             "fit and the Jenike/Schulze constructions (± one standard error of the fit; the points share the "
             "pre-shear's packing).", "", *table(LOCUS_COLUMNS, rows)]
    atomic.write_text(out_md, "\n".join(lines) + "\n")
    for pair, png in figures.items():
        first = {}
        for (mu, mu_r, sigma_pre), group in groups.items():
            if (mu, mu_r) == tuple(pair) and group:
                first[sigma_pre] = min(group, key=lambda g: g[0])[1]
        if first:
            plot_yield_loci([first[k] for k in sorted(first)], Path(png),
                            title=f"HSS shear test, mu = {pair[0]:g}, mu_r = {pair[1]:g} (first seed)")
        else:  # an empty figure says so rather than leaving the output missing
            import matplotlib.pyplot as plt

            fig, ax = plt.subplots(figsize=(6, 3))
            ax.axis("off")
            ax.text(0.5, 0.5, f"mu = {pair[0]:g}, mu_r = {pair[1]:g}: no yield locus (see the table)", ha="center")
            atomic.save_figure(fig, png)
