"""The wall-friction study's gathering job: Table 8, Fig. 13 and mu_w's effect on the calibration.

The runs are FT4 runs (``shearcal.ft4.naming.wall_friction_runs``: one per loading scheme and
cup wall friction mu_w at one (mu, mu_r)), simulated by ``rule ft4_run`` like those of Table 6.

Which mu*: the paper's Table 8 gives 0.478 +- 0.051 at mu_w = 0.10, which is Table 6's *local*
method at (0.45, 0.15) (its torque method reads 0.418 +- 0.004): Table 8 is the local method
(<tau_theta_z>/<P_local> in the shear zone, averaged over rho beyond R_i). ``table8.nc``'s
contract variable ``mu_star`` (dimension ``mu_w``) is therefore the local method in the paper's
loading scheme; both methods in both schemes are carried on (``loading``, ``mu_w``).

A run whose status is not ``ok`` (``rigid_rotation``, ``head_slip``, ``unstable``, ``failed``)
keeps its row, with its status, its reason and the co-rotation numbers of the flow-state
criterion, and NaN for every mu*: a rigidly rotating bed has no shear zone to read a mu* from.

Fig. 13 (eq 41): <sigma_zz>(rho) of the shear zone (the run's ``normal_stress_zz`` profile)
over sigma_zz(base) = <base force> / (pi R_e^2) over the steady window of the run's time series.

Beyond the paper (issue 13, item 4): the slope d mu*/d mu_w of the study (weighted least squares
over the ok runs) over the calibration's d mu*/d mu_r at the calibrated point gives how far the
calibrated mu_r moves when mu_w is off by +- ``mu_w_uncertainty``.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402
import yaml  # noqa: E402

from shearcal.core import atomic  # noqa: E402
from shearcal.core.provenance import provenance_attrs  # noqa: E402
from shearcal.ft4.cell_size import OK as CELL_OK, run_cell_sizes  # noqa: E402
from shearcal.ft4.geometry import cell_geometry  # noqa: E402

METHODS = {"local": "local method (<tau_theta_z>/<P_local>, radial mean beyond R_i; the paper's Table 8)",
           "torque": "torque method (eqs 30-32, sigma from the loading scheme's servo wall)"}
# the report contract's mu_star: the paper's scheme, the paper's method
CONTRACT_METHOD = "local"
CONTRACT_LOADING = "paper"


@dataclass
class WallRun:
    """One run of the study, read from its run.nc."""

    loading: str
    mu_w: float
    name: str
    status: str
    reason: str
    attrs: dict
    rho_star: np.ndarray
    stress_ratio: np.ndarray  # <sigma_zz>(rho) / sigma_zz(base) [1]
    base_stress: float  # Pa
    blade_root_rho_star: float
    # the local method re-read at the paper's coarse-graining cell (its Table 8 was read with it)
    paper_cell: tuple[float, float] = (math.nan, math.nan)
    paper_cell_status: str = "not read"

    def value(self, key: str) -> float:
        """A mu* attribute, NaN unless the run is ok (a failed state never becomes a number)."""
        return float(self.attrs[key]) if self.status == "ok" and key in self.attrs else math.nan

    def number(self, key: str) -> float:
        return float(self.attrs.get(key, math.nan))

    @property
    def mu_star(self) -> dict[str, tuple[float, float]]:
        return {"local": (self.value("local_method_mu_star"), self.value("local_method_mu_star_sem")),
                "torque": (self.value("torque_method_mu_star_mean"), self.value("torque_method_mu_star_sem"))}

    @property
    def shear_zone_stress_ratio(self) -> float:
        """rho-weighted mean of <sigma_zz>/sigma_zz(base) over the shear zone beyond R_i [1]."""
        keep = np.isfinite(self.stress_ratio) & (self.rho_star > self.blade_root_rho_star)
        if not keep.any():
            return math.nan
        return float(np.sum(self.stress_ratio[keep] * self.rho_star[keep]) / np.sum(self.rho_star[keep]))


def base_stress(ds: xr.Dataset, cup_radius: float) -> float:
    """sigma_zz(base) [Pa]: the base force over the steady window / pi R_e^2 (eq 41's denominator)."""
    if "base_force" not in ds:
        return math.nan
    start = float(ds.attrs.get("steady_start_time_s", 0.0))
    window = ds["time"].values >= start
    if not window.any():
        return math.nan
    return float(ds["base_force"].values[window].mean() / (math.pi * cup_radius**2))


def read_run(path: Path, loading: str, mu_w: float) -> WallRun:
    with xr.open_dataset(path) as src:
        ds = src.load()
    a = dict(ds.attrs)
    run = json.loads(a["run_parameters"])
    diameter = float(yaml.safe_load(a["config"])["material"]["diameter_m"])
    g = cell_geometry(run["cell"], diameter)
    sigma = base_stress(ds, g.cup_radius)
    if "normal_stress_zz" in ds and "rho_star" in ds:
        rho_star = np.asarray(ds["rho_star"].values, dtype=float)
        ratio = np.asarray(ds["normal_stress_zz"].values, dtype=float) / sigma
    else:
        rho_star = ratio = np.array([], dtype=float)
    if abs(float(run["wall_friction"]) - mu_w) > 1e-9 or run["loading"] != loading:
        raise ValueError(f"{path}: run {a.get('run_name')} is not the study's ({loading}, mu_w = {mu_w})")
    return WallRun(loading=loading, mu_w=mu_w, name=a["run_name"], status=a["status"], reason=a.get("status_reason", ""),
                   attrs=a, rho_star=rho_star, stress_ratio=ratio, base_stress=sigma,
                   blade_root_rho_star=g.blade_root_radius / g.cup_radius)


def at_paper_cell(path: Path, run: WallRun, cell_dp: float) -> tuple[tuple[float, float], str]:
    """((mu*, SE), status) of the local method of an ok run re-read at ``cell_dp`` cells (its
    snapshots, no new simulation: shearcal.ft4.cell_size). A run that is not ok, or a cell with
    no centre in the shear zone, gives NaN and says why."""
    if run.status != "ok":
        return (math.nan, math.nan), f"run {run.status}"
    if not (Path(path).parent / "work").is_dir():
        return (math.nan, math.nan), "no snapshots to re-read (the run's work/ is gone)"
    one = run_cell_sizes(path, [cell_dp]).isel(cell_size_dp=0)
    status = str(one["status"].values)
    if status != CELL_OK:
        return (math.nan, math.nan), status
    return (float(one["mu_star_local"]), float(one["mu_star_local_sem"])), CELL_OK


def slope(x, y, se) -> tuple[float, float, int]:
    """Weighted least-squares slope dy/dx and its standard error over the finite points (weights
    1/SE^2; equal weights when an SE is missing); NaN with fewer than two points."""
    x, y, se = (np.asarray(v, dtype=float) for v in (x, y, se))
    keep = np.isfinite(x) & np.isfinite(y)
    n = int(keep.sum())
    if n < 2 or np.ptp(x[keep]) == 0:
        return math.nan, math.nan, n
    x, y, se = x[keep], y[keep], se[keep]
    weighted = bool(np.all(np.isfinite(se) & (se > 0)))
    w = 1.0 / se**2 if weighted else np.ones_like(x)
    xm, ym = np.sum(w * x) / np.sum(w), np.sum(w * y) / np.sum(w)
    sxx = float(np.sum(w * (x - xm) ** 2))
    b = float(np.sum(w * (x - xm) * (y - ym)) / sxx)
    if weighted:
        b_se = math.sqrt(1.0 / sxx)  # from the runs' SEs
    elif n > 2:
        b_se = math.sqrt(float(np.sum((y - ym - b * (x - xm)) ** 2)) / (n - 2) / sxx)  # from the scatter
    else:
        b_se = math.nan
    return b, b_se, n


def calibration_slope(path: Path | None) -> dict:
    """d mu*/d mu_r at the calibrated point from calibration.nc: its ``slope_dmu_star_dmu_r``
    attribute (the emulator mean's slope at the calibrated mu_r, at the sliding test's mu) when
    the calibration is ok; else derived from ``emulator_mean`` on the (mu, mu_r) grid at the
    sliding test's mu, at the crossing of mu*_exp (or the grid's middle mu_r if none)."""
    out = {"slope_dmu_star_dmu_r": math.nan, "mu_r": math.nan, "status": "not run", "source": "no calibration in this study"}
    if path is None:
        return out
    with xr.open_dataset(path) as src:
        ds = src.load()
    a = ds.attrs
    out.update(status=str(a.get("status", "")), observable=str(a.get("observable_definition", "")),
               mu=float(a.get("experiment_mu", math.nan)), mu_star_exp=float(a.get("experiment_mu_star", math.nan)))
    if "slope_dmu_star_dmu_r" in a and math.isfinite(float(a["slope_dmu_star_dmu_r"])):
        out.update(slope_dmu_star_dmu_r=float(a["slope_dmu_star_dmu_r"]), mu_r=float(a.get("mu_r_median", math.nan)),
                   source="calibration.nc attribute slope_dmu_star_dmu_r (emulator mean at the calibrated mu_r)")
        return out
    if "emulator_mean" in ds and math.isfinite(out["mu"]):
        curve = ds["emulator_mean"].interp(mu=out["mu"]).values
        mu_r = ds["mu_r"].values
        grad = np.gradient(curve, mu_r)
        target = out["mu_star_exp"]
        cross = [k for k in range(len(mu_r) - 1) if math.isfinite(target) and (curve[k] - target) * (curve[k + 1] - target) <= 0]
        at = (float(np.interp(target, curve[cross[0]: cross[0] + 2], mu_r[cross[0]: cross[0] + 2]))
              if cross and curve[cross[0] + 1] != curve[cross[0]] else float(mu_r[len(mu_r) // 2]))
        out.update(slope_dmu_star_dmu_r=float(np.interp(at, mu_r, grad)), mu_r=at,
                   source=("emulator_mean's d/d mu_r at the sliding test's mu, at the crossing of mu*_exp" if cross
                           else "emulator_mean's d/d mu_r at the sliding test's mu, mid-range mu_r (no crossing of mu*_exp)"))
    return out


def sensitivity(runs: list[WallRun], loadings: list[str], cal: dict, mu_w_uncertainty: float) -> list[dict]:
    """Per loading and method: d mu*/d mu_w and the calibrated mu_r's shift for mu_w off by
    +- mu_w_uncertainty. Convention: the cell's reading moves by s_w dmu_w when the true wall is
    rougher by dmu_w, so the intrinsic mu* the calibration must match moves by -s_w dmu_w and
    mu_r by -s_w dmu_w / (d mu*/d mu_r)."""
    rows = []
    s_r = cal["slope_dmu_star_dmu_r"]
    for loading in loadings:
        mine = sorted((r for r in runs if r.loading == loading), key=lambda r: r.mu_w)
        for method in METHODS:
            b, b_se, n = slope([r.mu_w for r in mine], [r.mu_star[method][0] for r in mine],
                               [r.mu_star[method][1] for r in mine])
            shift = -b * mu_w_uncertainty / s_r if math.isfinite(b) and math.isfinite(s_r) and s_r != 0 else math.nan
            rows.append({"loading": loading, "method": method, "dmu_star_dmu_w": b, "dmu_star_dmu_w_se": b_se,
                         "ok_runs": n, "mu_r_shift": shift,
                         "mu_r_shift_se": abs(b_se * mu_w_uncertainty / s_r) if math.isfinite(shift) else math.nan})
    return rows


def paper_sensitivity(paper: list[dict], cal: dict, mu_w_uncertainty: float) -> dict:
    """:func:`sensitivity`'s row from the paper's Table 8 values (local method, base servo)."""
    ok = [e for e in paper if e.get("mu_star") is not None]
    b, b_se, n = slope([e["mu_w"] for e in ok], [e["mu_star"] for e in ok], [e.get("mu_star_pm", math.nan) for e in ok])
    s_r = cal["slope_dmu_star_dmu_r"]
    shift = -b * mu_w_uncertainty / s_r if math.isfinite(b) and math.isfinite(s_r) and s_r != 0 else math.nan
    return {"loading": "the paper's Table 8 (paper)", "method": "local", "dmu_star_dmu_w": b, "dmu_star_dmu_w_se": b_se,
            "ok_runs": n, "mu_r_shift": shift,
            "mu_r_shift_se": abs(b_se * mu_w_uncertainty / s_r) if math.isfinite(shift) else math.nan}


def _grid(study: dict, runs: list[WallRun], fn) -> np.ndarray:
    """fn(run) on (loading, mu_w) in the study's order; NaN where a run is missing."""
    by = {(r.loading, r.mu_w): r for r in runs}
    return np.array([[fn(by[(ld, float(m))]) if (ld, float(m)) in by else math.nan for m in study["mu_w"]]
                     for ld in study["loadings"]], dtype=float)


def table8_dataset(study: dict, runs: list[WallRun], sens: list[dict], cal: dict) -> xr.Dataset:
    mu_w = [float(m) for m in study["mu_w"]]
    loadings = list(study["loadings"])
    by = {(r.loading, r.mu_w): r for r in runs}
    contract_loading = CONTRACT_LOADING if CONTRACT_LOADING in loadings else loadings[0]

    def grid(fn, dtype=float):
        return np.array([[fn(by[(ld, m)]) if (ld, m) in by else (math.nan if dtype is float else "not run")
                          for m in mu_w] for ld in loadings], dtype=dtype)

    two = ("loading", "mu_w")
    data = {}
    for method, text in METHODS.items():
        data[f"mu_star_{method}"] = (two, grid(lambda r, m=method: r.mu_star[m][0]), {"units": "1", "long_name": f"bulk friction mu*, {text}"})
        data[f"mu_star_{method}_sem"] = (two, grid(lambda r, m=method: r.mu_star[m][1]),
                                         {"units": "1", "long_name": f"standard error of mu_star_{method} (blocked)"})
    data.update({
        "run_status": (two, grid(lambda r: r.status, object), {"long_name": "run status (ok, rigid_rotation, head_slip, unstable, failed)"}),
        "status_reason": (two, grid(lambda r: r.reason, object), {"long_name": "why the run is not ok (its criterion)"}),
        "flow_corotation_near": (two, grid(lambda r: r.number("flow_corotation_near")),
                                 {"units": "1", "long_name": "bed co-rotation sum U_theta / sum Omega rho just below the blades"}),
        "flow_corotation_far": (two, grid(lambda r: r.number("flow_corotation_far")),
                                {"units": "1", "long_name": "bed co-rotation below the shear-band height"}),
        "rigid_fraction": (two, grid(lambda r: r.number("flow_criterion_rigid_fraction")),
                           {"units": "1", "long_name": "co-rotation (near and far) at and above which the bed rotates rigidly"}),
        "base_normal_stress": (two, grid(lambda r: r.base_stress), {"units": "Pa", "long_name": "sigma_zz(base) = <base force> / pi R_e^2, steady window"}),
        "shear_zone_stress_ratio": (two, grid(lambda r: r.shear_zone_stress_ratio),
                                    {"units": "1", "long_name": "<sigma_zz>/sigma_zz(base) in the shear zone, rho-weighted mean beyond R_i (eq 41)"}),
        "cup_wall_load_fraction": (two, grid(lambda r: r.number("cup_wall_load_fraction")),
                                   {"units": "1", "long_name": "axial force of the cup wall on the bed / base force (up positive)"}),
        "head_to_base_stress_ratio": (two, grid(lambda r: r.number("head_to_base_stress_ratio")),
                                      {"units": "1", "long_name": "head force / base force"}),
        "cpu_time": (two, grid(lambda r: r.number("cpu_time_s")), {"units": "s", "long_name": "CPU time of the run"}),
        "run": (two, grid(lambda r: r.name, object), {"long_name": "FT4 run name"}),
    })
    k = loadings.index(contract_loading)
    m = data[f"mu_star_{CONTRACT_METHOD}"][1][k]
    data["mu_star"] = ("mu_w", m, {"units": "1", "long_name": f"bulk friction mu*, {METHODS[CONTRACT_METHOD]}, {contract_loading} loading"})
    data["mu_star_sem"] = ("mu_w", data[f"mu_star_{CONTRACT_METHOD}_sem"][1][k], {"units": "1", "long_name": "standard error of mu_star (blocked)"})
    data["status"] = ("mu_w", data["run_status"][1][k], {"long_name": f"run status of the {contract_loading} loading's run"})
    sl = {(s["loading"], s["method"]): s for s in sens}
    for key, units, text in (("dmu_star_dmu_w", "1", "d mu*/d mu_w (weighted least squares over the ok runs)"),
                             ("dmu_star_dmu_w_se", "1", "standard error of dmu_star_dmu_w"),
                             ("mu_r_shift", "1", f"calibrated mu_r's shift when mu_w is larger by {study['mu_w_uncertainty']:g} "
                                                 "(-dmu*/dmu_w x dmu_w / (dmu*/dmu_r)); smaller: the opposite sign"),
                             ("mu_r_shift_se", "1", "standard error of mu_r_shift (the slope's)")):
        data[key] = (("loading", "friction_method"), np.array([[sl[(ld, me)][key] for me in METHODS] for ld in loadings], dtype=float),
                     {"units": units, "long_name": text})
    ds = xr.Dataset(data, coords={
        "mu_w": ("mu_w", np.array(mu_w), {"units": "1", "long_name": "cup (and base) wall friction during shear mu_w"}),
        "loading": ("loading", np.array(loadings, dtype=object), {"long_name": "loading scheme (paper: base servo; instrument: head loaded)"}),
        "friction_method": ("friction_method", np.array(list(METHODS), dtype=object), {"long_name": "bulk-friction method (local, torque)"}),
    })
    ds.attrs.update({
        "title": "shearcal wall-friction study: Table 8", "sliding_friction": float(study["pair"][0]),
        "rolling_friction": float(study["pair"][1]), "mu_star_method": CONTRACT_METHOD, "mu_star_loading": contract_loading,
        "mu_star_method_why": "the paper's Table 8 at mu_w = 0.10 (0.478 +- 0.051) is Table 6's local-method value at (0.45, 0.15)",
        "mu_w_uncertainty": float(study["mu_w_uncertainty"]),
        "calibration_status": cal.get("status", ""), "calibration_slope_dmu_star_dmu_r": cal["slope_dmu_star_dmu_r"],
        "calibration_mu_r": cal["mu_r"], "calibration_slope_source": cal["source"],
        "calibration_observable": cal.get("observable", ""), **provenance_attrs(),
    })
    return ds


def _f(x, nd=3) -> str:
    return "" if not (isinstance(x, float) and math.isfinite(x)) else f"{x:.{nd}f}"


def _pm(v, se, nd=3) -> str:
    return "" if not math.isfinite(v) else f"{v:.{nd}f} +- {se:.{nd}f}" if math.isfinite(se) else f"{v:.{nd}f}"


def table8_markdown(study: dict, runs: list[WallRun], paper: list[dict], sens: list[dict], cal: dict,
                    paper_cell_dp: float = math.nan) -> str:
    by = {(r.loading, r.mu_w): r for r in runs}
    ref = {round(float(e["mu_w"]), 6): e for e in paper}
    mu, mu_r = study["pair"]
    lines = [f"# Wall friction in the FT4 cell (Table 8): (mu, mu_r) = ({mu:g}, {mu_r:g})", "",
             "mu* (the paper's Table 8 column) is the **local method** (<tau_theta_z>/<P_local> in the shear zone, "
             "radial mean beyond R_i): the paper's 0.478 +- 0.051 at mu_w = 0.10 is its Table 6 local value at "
             "(0.45, 0.15) (its torque method: 0.418). The torque method (eqs 30-32, sigma from the servo wall: the "
             "base in the paper's scheme, the head in the instrument's) is carried beside it. A run that is not ok "
             "carries no mu*: its state and criterion are shown instead. The paper read its local method with "
             f"{paper_cell_dp:g} d_p cells; ours uses the cells the cell-size study converged at "
             "(ft4.defaults.coarse_graining_cell_dp), and the same snapshots re-read at the paper's cell are "
             "beside it (what the paper's cell reads in this cup).", ""]
    head = (f"| mu_w | loading | paper mu* | ours mu* (local) | ours mu* (local, the paper's {paper_cell_dp:g} d_p cells) | "
            "ours mu* (torque) | status | bed co-rotation near / far "
            "(rigid at >=) | <sigma_zz>/sigma_zz(base) shear zone | cup wall load / base | sigma_head/sigma_base | CPU [h] | run |")
    lines += [head, "|" + "---|" * (head.count("|") - 1)]
    for loading in study["loadings"]:
        for m in study["mu_w"]:
            r = by.get((loading, float(m)))
            e = ref.get(round(float(m), 6), {})
            paper_text = (_pm(float(e["mu_star"]), float(e.get("mu_star_pm", math.nan))) if e.get("mu_star") is not None
                          else (e.get("note", "failed") if e else "(not in the paper)")) if loading == "paper" else ""
            if r is None:
                lines.append(f"| {m:.2f} | {loading} | {paper_text} | | | | not run | | | | | | |")
                continue
            status = r.status if r.status == "ok" else f"**{r.status}** ({r.reason})"
            rigid = r.number("flow_criterion_rigid_fraction")
            corot = f"{_f(r.number('flow_corotation_near'))} / {_f(r.number('flow_corotation_far'))}" + (
                f" ({rigid:g})" if math.isfinite(rigid) else "")
            lines.append(
                f"| {m:.2f} | {loading} | {paper_text} | {_pm(*r.mu_star['local']) or '-'} | {_pm(*r.paper_cell) or ('-' if r.status != 'ok' else r.paper_cell_status)} | "
                f"{_pm(*r.mu_star['torque']) or '-'} | "
                f"{status} | {corot} | {_f(r.shear_zone_stress_ratio)} | {_f(r.number('cup_wall_load_fraction'))} | "
                f"{_f(r.number('head_to_base_stress_ratio'))} | {_f(r.number('cpu_time_s') / 3600.0, 3)} | {r.name} |")
    cpu = sum(r.number("cpu_time_s") for r in runs if math.isfinite(r.number("cpu_time_s")))
    # each shared consolidation once (attrs of its runs: its name and CPU time)
    beds = {r.attrs.get("consolidation"): r.number("consolidation_cpu_time_s") for r in runs
            if r.attrs.get("consolidation")}
    bed_cpu = sum(v for v in beds.values() if math.isfinite(v))
    lines += ["", f"Cost of the study's runs: {cpu / 3600.0:.3f} CPU-hours of shear over {len(runs)} runs, and "
                  f"{bed_cpu / 3600.0:.3f} CPU-hours for their {len(beds)} shared consolidation(s) (runs shared with "
                  "ft4.runs counted here too).", ""]
    du = float(study["mu_w_uncertainty"])
    lines += ["## Beyond the paper: mu_w's effect on the calibrated mu_r", "",
              f"d mu*/d mu_w from the study (weighted least squares over the ok runs of a scheme), over the calibration's "
              f"d mu*/d mu_r = {_f(cal['slope_dmu_star_dmu_r']) or 'n/a'} at mu_r = {_f(cal['mu_r']) or 'n/a'} ({cal['source']}; "
              f"calibration status: {cal.get('status', '')}). If the cup's true mu_w is larger by {du:g} than the study "
              f"assumes, the cell reads mu* lower by |d mu*/d mu_w| x {du:g}, so the intrinsic mu* the calibration must "
              f"match is higher by that and mu_r moves by -(d mu*/d mu_w) {du:g} / (d mu*/d mu_r); a smaller mu_w moves "
              "it the other way. The experiment is the instrument's head-loaded torque reading: its row is the one "
              "a user's measurement follows; the paper's local method in the paper's scheme is Table 8's.", "",
              f"| loading | method | ok runs | d mu*/d mu_w | mu_r shift for mu_w +{du:g} | for mu_w -{du:g} |", "|---|---|---|---|---|---|"]
    for s in sens:
        shift = s["mu_r_shift"]
        lines.append(f"| {s['loading']} | {s['method']} | {s['ok_runs']} | {_pm(s['dmu_star_dmu_w'], s['dmu_star_dmu_w_se'])} | "
                     f"{_pm(shift, s['mu_r_shift_se']) or ('needs two ok runs' if s['ok_runs'] < 2 else 'no calibration slope')} | "
                     f"{_pm(-shift, s['mu_r_shift_se']) if math.isfinite(shift) else ''} |")
    return "\n".join(lines) + "\n"


def figure13(study: dict, runs: list[WallRun], path: Path) -> None:
    """<sigma_zz>/sigma_zz(base) against rho* in the shear zone, per mu_w, one panel per loading."""
    loadings = list(study["loadings"])
    fig, axes = plt.subplots(1, len(loadings), figsize=(3.5 * len(loadings), 3.0), squeeze=False,
                             constrained_layout=True, sharey=True)
    for ax, loading in zip(axes[0], loadings):
        mine = sorted((r for r in runs if r.loading == loading and len(r.rho_star)), key=lambda r: r.mu_w)
        for r in mine:
            if r.status == "ok":
                ax.plot(r.rho_star, r.stress_ratio, "-o", ms=3, label=rf"$\mu^w$ = {r.mu_w:.2f}")
            else:
                ax.plot(r.rho_star, r.stress_ratio, ":x", ms=3, color="grey", label=rf"$\mu^w$ = {r.mu_w:.2f}: {r.status}")
        if mine:
            ax.axvspan(0.0, mine[0].blade_root_rho_star, color="gold", alpha=0.4, lw=0)
        ax.axhline(1.0, color="grey", lw=0.6)
        ax.set_xlim(0, 1)
        ax.set_xlabel(r"$\rho^* = \rho / R_e$ [1]")
        ax.set_title(f"{loading} loading", fontsize=9)
        if ax.lines[:-1]:
            ax.legend(fontsize=6)
        else:
            ax.text(0.5, 0.5, "no run", ha="center", va="center", transform=ax.transAxes)
    axes[0, 0].set_ylabel(r"$\langle\sigma^{zz}\rangle / \sigma^{zz}_{base}$ [1]")
    atomic.save_figure(fig, path)
    plt.close(fig)


def write_table8(settings: dict, runs: list[Path], paper_yaml: Path, calibration_nc: Path | None, out_nc: Path,
                 out_md: Path, out_fig13: Path) -> xr.Dataset:
    """Table 8 (table8.nc per the report contract, table8.md beside the paper's) and Fig. 13 from
    the study's run.nc files, in the order of ``settings['runs']``."""
    study = settings["wall_friction"]
    if len(runs) != len(settings["runs"]):
        raise ValueError(f"{len(runs)} run files for {len(settings['runs'])} runs of the study")
    by_name = {Path(p).parent.name: Path(p) for p in runs}
    rows = [read_run(by_name[r["name"]], r["loading"], float(r["mu_w"])) for r in settings["runs"]]
    paper = yaml.safe_load(Path(paper_yaml).read_text())
    paper_cell_dp = float(paper["ft4_simulations"]["coarse_graining_cell_chosen_dp"])
    for spec, row in zip(settings["runs"], rows):
        row.paper_cell, row.paper_cell_status = at_paper_cell(by_name[spec["name"]], row, paper_cell_dp)
    paper = paper.get("table8_wall_friction", [])
    cal = calibration_slope(calibration_nc if study.get("calibration_sensitivity", True) else None)
    sens = sensitivity(rows, list(study["loadings"]), cal, float(study["mu_w_uncertainty"]))
    ds = table8_dataset(study, rows, sens, cal)
    ds["mu_star_local_paper_cell"] = (("loading", "mu_w"), _grid(study, rows, lambda r: r.paper_cell[0]),
                                      {"units": "1", "long_name": f"local method mu* re-read at the paper's {paper_cell_dp:g} d_p cells"})
    ds["mu_star_local_paper_cell_sem"] = (("loading", "mu_w"), _grid(study, rows, lambda r: r.paper_cell[1]),
                                          {"units": "1", "long_name": "standard error of mu_star_local_paper_cell (blocked)"})
    by = {(r.loading, r.mu_w): r for r in rows}
    ds["mu_star_local_paper_cell_status"] = (("loading", "mu_w"), np.array(
        [[by[(ld, float(m))].paper_cell_status if (ld, float(m)) in by else "not run" for m in study["mu_w"]]
         for ld in study["loadings"]], dtype=object), {"long_name": "'ok' or why mu_star_local_paper_cell has no number"})
    ds.attrs["paper_cell_dp"] = paper_cell_dp
    # the same sensitivity from the paper's own Table 8 (its 800k cell, local method, base servo)
    ref = paper_sensitivity(paper, cal, float(study["mu_w_uncertainty"]))
    sens = sens + [ref]
    ds.attrs.update({"paper_table8_dmu_star_dmu_w": ref["dmu_star_dmu_w"], "paper_table8_dmu_star_dmu_w_se": ref["dmu_star_dmu_w_se"],
                     "paper_table8_mu_r_shift": ref["mu_r_shift"], "paper_table8_mu_r_shift_se": ref["mu_r_shift_se"]})
    atomic.write_netcdf(ds, out_nc)
    atomic.write_text(out_md, table8_markdown(study, rows, paper, sens, cal, paper_cell_dp))
    figure13(study, rows, out_fig13)
    return ds
