"""The calibration stages: each iteration of the sequential design (a checkpoint), the final
calibration (calibration.nc, calibration.md, Fig. 7, the map) and the sweep's grid (sweep.nc,
its table beside the paper's Table 7, its own calibration for comparison)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from shearcal.calibration import design, joint, plots, tightening
from shearcal.calibration.emulator import fit_emulator, leave_one_out
from shearcal.core.measurements import read_measurements
from shearcal.calibration.inversion import calibrate
from shearcal.calibration.runs import EXTRA_OBSERVABLES, OBSERVABLES, observations
from shearcal.core import atomic
from shearcal.core.config import calibration_run, hss_run_name, merge_run
from shearcal.core.statistics import invert_line
from shearcal.core.provenance import provenance_attrs
from shearcal.studies.tables import PAPER_TABLES, paper_tables


def _box(cal: dict) -> tuple[np.ndarray, np.ndarray]:
    return np.array([cal["mu_range"][0], cal["mu_range"][1]]), np.array([cal["mu_r_range"][0], cal["mu_r_range"][1]])


def _bounds(cal: dict) -> tuple[np.ndarray, np.ndarray]:
    (mu0, mu1), (r0, r1) = _box(cal)
    return np.array([mu0, r0]), np.array([mu1, r1])


def fit_and_invert(settings: dict, obs: dict, observable: str | None = None) -> tuple:
    """The emulator of ``obs`` and the calibration from it."""
    cal = settings["calibration"]
    lower, upper = _bounds(cal)
    meas = read_measurements(cal)
    em = fit_emulator(obs["x"], obs["y"], obs["se"], lower, upper, seed=cal["seed"])
    result = calibrate(em, meas, lower, upper, cal["numerics_predicted_mu_star_error"])
    return em, meas, result


def _proposal(settings: dict, point) -> dict:
    run = calibration_run(settings, point[0], point[1])
    return {"mu": float(point[0]), "mu_r": float(point[1]), "run": hss_run_name(run)}


def run_iteration(settings: dict, iteration: int, runs: list[Path], out_yaml: Path) -> dict:
    """One step of the sequential design: iteration 0 proposes the space-filling start; each
    later one fits the emulator to every run so far and either stops or proposes a batch."""
    cal = settings["calibration"]
    lower, upper = _bounds(cal)
    record: dict = {"iteration": iteration, "observable": cal["bulk_friction"]}
    if iteration == 0:
        points = design.initial_design(lower, upper, cal["initial_runs"], cal["seed"])
        record.update(stop=False, reason="space-filling start", runs_used=[], proposals=[_proposal(settings, p) for p in points])
    else:
        obs = observations(runs, cal["bulk_friction"])
        record["runs_used"] = obs["runs"]
        record["runs_left_out"] = obs["left_out"]
        if len(obs["y"]) < 3:
            raise RuntimeError(f"calibration iteration {iteration}: only {len(obs['y'])} usable runs "
                               f"({len(obs['left_out'])} not ok: {obs['left_out']}); the emulator needs at least 3")
        em, meas, result = fit_and_invert(settings, obs)
        sim = result.get("budget", {}).get("simulation", float("nan"))
        record.update(mu_r_estimate=result.get("mu_r_median", float("nan")), simulation_sd_mu_r=sim,
                      status=result["status"], status_reason=result["reason"])
        n_runs = len(runs)
        if result["status"] == "ok" and math.isfinite(sim) and sim <= cal["target_sd_mu_r"]:
            record.update(stop=True, reason=f"simulation SD of mu_r {sim:.4f} <= target {cal['target_sd_mu_r']}")
        elif n_runs >= cal["max_runs"]:
            record.update(stop=True, reason=f"run budget reached ({n_runs} >= max_runs {cal['max_runs']}); "
                                            f"simulation SD of mu_r {sim:.4f}")
        elif iteration >= cal["max_iterations"]:
            record.update(stop=True, reason=f"iteration budget reached ({iteration} >= max_iterations "
                                            f"{cal['max_iterations']}); simulation SD of mu_r {sim:.4f}")
        else:
            noise = float(np.median(obs["se"]) ** 2)
            batch = min(cal["batch"], cal["max_runs"] - n_runs)
            points = design.propose(em, meas, obs["x_tried"], lower, upper, batch, noise)
            record.update(stop=False, reason=f"simulation SD of mu_r {sim:.4f} > target {cal['target_sd_mu_r']}",
                          proposals=[_proposal(settings, p) for p in points])
    record.setdefault("proposals", [])
    atomic.write_text(out_yaml, yaml.safe_dump(_plain(record), sort_keys=False))
    return record


def _plain(x):
    """Numbers YAML can write (numpy scalars to float, NaN kept)."""
    if isinstance(x, dict):
        return {k: _plain(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_plain(v) for v in x]
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    return x


def calibration_dataset(settings: dict, obs: dict, em, meas, result: dict, loo: dict, extra_attrs: dict) -> xr.Dataset:
    cal = settings["calibration"]
    label = OBSERVABLES[cal["bulk_friction"]][2]
    ds = xr.Dataset(
        {
            "emulator_mean": (("mu", "mu_r"), result["mean"], {"units": "1", "long_name": f"emulated {label}"}),
            "emulator_sd": (("mu", "mu_r"), result["sd"], {"units": "1", "long_name": f"emulator SD of {label}"}),
            "posterior": (("mu", "mu_r"), result["posterior"],
                          {"units": "1", "long_name": "posterior density of (mu, mu_r), normalised on the grid"}),
            "marginal_mu_r": ("mu_r", result["marginal_mu_r"], {"units": "1", "long_name": "marginal posterior of mu_r"}),
            "marginal_mu": ("mu", result["marginal_mu"], {"units": "1", "long_name": "marginal posterior of mu"}),
            "valley_mu_r": ("mu", result["valley"]["mu_r"], {"units": "1", "long_name": f"mu_r where {label} = mu*_exp"}),
            "valley_mu_r_low": ("mu", result["valley"]["mu_r_low"], {"units": "1", "long_name": "valley band, lower edge"}),
            "valley_mu_r_high": ("mu", result["valley"]["mu_r_high"], {"units": "1", "long_name": "valley band, upper edge"}),
            "run_mu": ("run", obs["x"][:, 0], {"units": "1", "long_name": "sliding friction of the run"}),
            "run_mu_r": ("run", obs["x"][:, 1], {"units": "1", "long_name": "rolling friction of the run"}),
            "run_mu_star": ("run", obs["y"], {"units": "1", "long_name": f"{label} of the run (steady mean)"}),
            "run_mu_star_sem": ("run", obs["se"], {"units": "1", "long_name": "its blocked standard error"}),
            "run_loo_error": ("run", loo["error"], {"units": "1", "long_name": "leave-one-out error of the emulator"}),
            "run_loo_z": ("run", loo["z"], {"units": "1", "long_name": "LOO error / sqrt(SE^2 + sd_LOO^2)"}),
            "run_cpu_time": ("run", obs["cpu_time_s"], {"units": "s", "long_name": "CPU time of the run"}),
        },
        coords={
            "mu": ("mu", result["grid_mu"], {"units": "1", "long_name": "sliding friction mu"}),
            "mu_r": ("mu_r", result["grid_mu_r"], {"units": "1", "long_name": "rolling friction mu_r"}),
            "run": ("run", np.array(obs["runs"], dtype=object), {"long_name": "HSS run name (its physics)"}),
        },
    )
    attrs = {"title": f"shearcal calibration of {meas.material}", "observable": cal["bulk_friction"],
             "observable_definition": label, "status": result["status"], "status_reason": result["reason"],
             "emulator": "scikit-learn GaussianProcessRegressor, alpha = SE^2 per run", "emulator_kernel": em.kernel,
             "loo_rms_z": loo["rms_z"], "loo_max_abs_error": loo["max_abs_error"],
             "excess_noise_sd": em.excess_noise_sd,
             "runs_left_out": json.dumps(obs["left_out"]), "numerics": json.dumps(cal["base"], sort_keys=True),
             "numerics_source": cal["numerics_source"],
             "numerics_predicted_mu_star_error": cal["numerics_predicted_mu_star_error"],
             "prior_mu": f"normal({meas.mu:.4g}, {meas.mu_pm:.3g}), {meas.mu_source}",
             "prior_mu_r": f"flat on [{cal['mu_r_range'][0]}, {cal['mu_r_range'][1]}]",
             "cpu_time_s": float(np.nansum(obs["cpu_time_s"])), **meas.as_attrs(), **provenance_attrs(), **extra_attrs}
    if result["status"] == "ok":
        for key in ("mu_r_median", "mu_r_root", "slope_dmu_star_dmu_r", "mu_r_marginal_median"):
            attrs[key] = result[key]
        for key in ("mu_r_68", "mu_r_95", "mu_r_marginal_68", "mu_r_marginal_95"):
            attrs[f"{key}_low"], attrs[f"{key}_high"] = result[key]
        attrs["at_range_edge"] = int(result["at_range_edge"])
        for source, sd in result["budget"].items():
            attrs[f"budget_{source}_sd_mu_r"] = sd
        attrs["simulation_fraction_not_crossing"] = result["simulation_fraction_not_crossing"]
        attrs["posterior_correlation_mu_mu_r"] = result["correlation"]
    ds.attrs.update({k: (json.dumps(v) if isinstance(v, (list, dict)) else v) for k, v in attrs.items()})
    return ds


def summary_markdown(ds: xr.Dataset, title: str, other: dict | None = None) -> str:
    a = ds.attrs
    lines = [f"# {title}", ""]
    if a["status"] != "ok":
        lines += [f"**{a['status']}**: {a['status_reason']}", "",
                  "No calibrated mu_r: the experiment's mu* is not reached by the swept range (not extrapolated).", ""]
    else:
        pm = (a["mu_r_68_high"] - a["mu_r_68_low"]) / 2
        lines += [f"**mu_r = {a['mu_r_median']:.3f} +- {pm:.3f}** (68%; 95%: {a['mu_r_95_low']:.3f} to {a['mu_r_95_high']:.3f})"
                  f" at the sliding test's mu = {a['experiment_mu']:.3f}, for mu*_exp = {a['experiment_mu_star']:g} +- "
                  f"{a['experiment_mu_star_pm']:g} ({a['observable_definition']}).", "",
                  f"This is the posterior median: the mu_r a user takes home, the one its interval is about. The "
                  f"emulated mean's own crossing of mu*_exp is mu_r = {a['mu_r_root']:.3f}; the median differs from it "
                  "where the emulated curve is not straight or its SD not even over the likelihood's width (the "
                  "posterior weighs both). The verification runs (verification.md, when configured) run the pair "
                  "directly.", ""]
        if a["at_range_edge"]:
            lines += ["The interval reaches the edge of the swept mu_r range: it is cut there (widen mu_r_range).", ""]
        lines += [f"Over the sliding test's spread of mu ({a['prior_mu']}), the marginal posterior gives "
                  f"mu_r = {a['mu_r_marginal_median']:.3f} (68%: {a['mu_r_marginal_68_low']:.3f} to "
                  f"{a['mu_r_marginal_68_high']:.3f}): the valley of equivalent pairs.", "",
                  "Uncertainty budget (SD of mu_r at the sliding test's mu, by source):", "",
                  "| source | SD of mu_r |", "|---|---|"]
        for source, text in (("experiment", "experiment: mu*_exp +-"), ("simulation", "simulation: emulator (run noise, interpolation)"),
                             ("numerics", "numerics: the run settings' predicted bias (a bound, not an SD)"),
                             ("sliding_test", "sliding test: mu +- (along the valley)")):
            lines.append(f"| {text} | {a[f'budget_{source}_sd_mu_r']:.4f} |")
        budget = {source: a[f"budget_{source}_sd_mu_r"] for source in tightening.ACTIONS}
        lines += ["", tightening.tightening_line(budget), "",
                  f"The posterior's correlation of mu and mu_r: {a['posterior_correlation_mu_mu_r']:+.2f} "
                  "(near -1: a valley of equivalent pairs, which only another measurement of mu or of the packing "
                  "breaks; see the marginal above)."]
        lines.append("")
    lines += [f"Emulator: {a['emulator']}; leave-one-out RMS z = {a['loo_rms_z']:.2f}, largest |error| = "
              f"{a['loo_max_abs_error']:.4f} over {ds.sizes['run']} runs; scatter beyond the runs' SEs: "
              f"{a['excess_noise_sd']:.4f} (SD); {a['cpu_time_s'] / 3600:.3f} CPU-hours of runs.",
              f"Numerics: {a['numerics']} (from {a['numerics_source']}; predicted |mu* error| <= "
              f"{a['numerics_predicted_mu_star_error']})."]
    for key, text in (other or {}).items():
        lines += ["", f"{key}: {text}"]
    return "\n".join(lines) + "\n"


def _joint_section(settings: dict, runs: list[Path], em, meas) -> tuple[dict, list[str]]:
    """The joint posterior of mu*_exp, the sheared solid fraction and the sliding test
    (shearcal.calibration.joint) from the design's runs: attrs for calibration.nc and the
    section of calibration.md. The design's proposals followed mu*_exp alone."""
    cal = settings["calibration"]
    sf = cal["sheared_solid_fraction"]
    lower, upper = _bounds(cal)
    phi = observations(runs, "sheared_solid_fraction")
    em_phi = fit_emulator(phi["x"], phi["y"], phi["se"], lower, upper, seed=cal["seed"])
    loo = leave_one_out(em_phi, phi["x"], phi["y"], phi["se"])
    label = OBSERVABLES[cal["bulk_friction"]][2]
    observables = [joint.Observable("bulk_friction", f"mu*_exp ({label})", meas.mu_star, meas.mu_star_pm, em),
                   joint.Observable("sheared_solid_fraction", "sheared solid fraction", float(sf["value"]),
                                    float(sf["pm"]), em_phi)]
    prior = (meas.mu, meas.mu_pm)
    rows = joint.contributions(observables, prior, lower, upper)
    whole = rows[0]
    attrs = {"sheared_solid_fraction": float(sf["value"]), "sheared_solid_fraction_pm": float(sf["pm"]),
             "sheared_solid_fraction_source": sf["source"], "joint_valley_broken": int(whole["valley_broken"]),
             "joint_correlation": whole["correlation"], "joint_solid_fraction_loo_rms_z": loo["rms_z"]}
    for key in ("mu", "mu_r"):
        attrs[f"joint_{key}_median"] = whole[f"{key}_median"]
        attrs[f"joint_{key}_68_low"], attrs[f"joint_{key}_68_high"] = whole[f"{key}_68"]
        attrs[f"joint_{key}_95_low"], attrs[f"joint_{key}_95_high"] = whole[f"{key}_95"]
    lines = ["## Several measurements at once", "",
             f"Sheared solid fraction {sf['value']:g} +- {sf['pm']:g} ({sf['source']}), against the runs' "
             f"{EXTRA_OBSERVABLES['sheared_solid_fraction'][2]} (its own emulator of the same {len(phi['y'])} runs: "
             f"leave-one-out RMS z {loo['rms_z']:.2f}, largest |error| {loo['max_abs_error']:.4f}). The posterior over (mu, mu_r) of each set of measurements, "
             "marginal medians with their 68 % intervals; each row leaves one measurement out:", "",
             *joint.contributions_markdown(rows, prior), "",
             "The headline above is mu*_exp's at the sliding test's mu; this section's pair is what the measurements "
             "say together. The design chose its runs for mu*_exp alone."]
    return attrs, lines


def run_final(settings: dict, iterations: list[Path], runs: list[Path], out_nc: Path, out_md: Path,
              out_fig7: Path, out_map: Path) -> xr.Dataset:
    """The calibration from every run of the sequential design."""
    cal = settings["calibration"]
    history = [yaml.safe_load(Path(p).read_text()) for p in iterations]
    obs = observations(runs, cal["bulk_friction"])
    em, meas, result = fit_and_invert(settings, obs)
    loo = leave_one_out(em, obs["x"], obs["y"], obs["se"])
    # the same runs under the other normalisation: how far the calibrated mu_r moves
    other_name = next(k for k in OBSERVABLES if k != cal["bulk_friction"])
    other_settings = {**settings, "calibration": {**cal, "bulk_friction": other_name}}
    _, _, other = fit_and_invert(other_settings, observations(runs, other_name))
    shift = (other.get("mu_r_median", float("nan")) - result.get("mu_r_median", float("nan")))
    extra = {"iterations": len(history), "stop_reason": history[-1]["reason"],
             "design_history": json.dumps([{k: h.get(k) for k in ("iteration", "simulation_sd_mu_r", "mu_r_estimate",
                                                                  "reason")} for h in history]),
             "other_observable": other_name, "other_observable_mu_r_median": other.get("mu_r_median", float("nan")),
             "other_observable_shift_mu_r": shift}
    joint_lines = []
    if cal.get("sheared_solid_fraction"):
        joint_attrs, joint_lines = _joint_section(settings, runs, em, meas)
        extra.update(joint_attrs)
    ds = calibration_dataset(settings, obs, em, meas, result, loo, extra)
    atomic.write_netcdf(ds, out_nc)
    notes = {"Design": f"{len(history)} iterations, {len(obs['y'])} runs; stopped: {history[-1]['reason']}",
             "Other normalisation": f"with {OBSERVABLES[other_name][2]} the calibrated mu_r would be "
                                    f"{other.get('mu_r_median', float('nan')):.3f} ({shift:+.3f})"}
    text = summary_markdown(ds, f"Calibration of {meas.material} ({settings['profile']} profile)", notes)
    atomic.write_text(out_md, text + ("\n" + "\n".join(joint_lines) + "\n" if joint_lines else ""))
    label = OBSERVABLES[cal["bulk_friction"]][2]
    plots.plot_figure7(obs, em, result, meas, label, out_fig7)
    plots.plot_map(obs, result, meas, label, out_map)
    return ds


def run_sweep(settings: dict, runs: list[Path], out_nc: Path, out_md: Path, out_fig7: Path,
              paper_path: Path = PAPER_TABLES) -> xr.Dataset:
    """The sweep's grid as one Dataset on (mu, mu_r), beside the paper's Table 7 (EPSD,
    eta_r = 0.3), with the calibration the whole grid gives (the reference the sequential design
    is measured against)."""
    cal, sweep = settings["calibration"], settings["sweep"]
    mus, murs = [float(m) for m in sweep["mu"]], [float(m) for m in sweep["mu_r"]]
    shape = (len(mus), len(murs))
    fields = {"mu_star_P": "steady_mu_star", "mu_star_zz": "steady_mu_star_zz", "phi": "steady_solid_fraction",
              "C": "steady_coordination"}
    data = {f"{k}_{s}": np.full(shape, np.nan) for k in fields for s in ("mean", "sem")}
    status = np.full(shape, "missing", dtype=object)
    cpu = 0.0
    for p in runs:
        with xr.open_dataset(p) as ds:
            a = dict(ds.attrs)
        run = json.loads(a["run_parameters"])
        i, j = mus.index(run["sliding_friction"]), murs.index(run["rolling_friction"])
        status[i, j] = a["status"]
        cpu += float(a.get("cpu_time_s", 0.0))
        if a["status"] == "ok":
            for k, attr in fields.items():
                data[f"{k}_mean"][i, j] = float(a[f"{attr}_mean"])
                data[f"{k}_sem"][i, j] = float(a[f"{attr}_sem"])
    table7 = paper_tables(paper_path)["table7_rolling_models"]
    paper = {(r["mu"], r["mu_r"]): r["values"][table7["columns"].index("EPSD_eta0.3")] for r in table7["rows"]}
    paper_grid = np.array([[paper.get((m, r), np.nan) for r in murs] for m in mus])
    long = {"mu_star_P": "bulk friction tau_xz / P (eq 28)", "mu_star_zz": "bulk friction tau_xz / sigma_zz",
            "phi": "solid fraction", "C": "contacts per particle"}
    dvars = {f"{k}_{s}": (("mu", "mu_r"), data[f"{k}_{s}"], {"units": "1", "long_name": f"{long[k]}: steady {s}"})
             for k in fields for s in ("mean", "sem")}
    dvars["status"] = (("mu", "mu_r"), status, {"long_name": "run status (ok, unstable, failed)"})
    dvars["paper_table7_epsd_eta0.3"] = (("mu", "mu_r"), paper_grid,
                                         {"units": "1", "long_name": "the paper's Table 7, EPSD eta_r = 0.3 (tau/P)"})
    ds = xr.Dataset(dvars, coords={"mu": ("mu", mus, {"units": "1", "long_name": "sliding friction mu"}),
                                   "mu_r": ("mu_r", murs, {"units": "1", "long_name": "rolling friction mu_r"})},
                    attrs={"title": "shearcal (mu, mu_r) sweep", "numerics": json.dumps(cal["base"], sort_keys=True),
                           "cpu_time_s": cpu, **provenance_attrs()})
    # the grid's own calibration, with the observable the calibration uses
    obs = observations(runs, cal["bulk_friction"])
    lines = [f"# (mu, mu_r) sweep ({settings['profile']} profile)", "",
             f"{len(runs)} runs ({int((status == 'ok').sum())} ok), {cpu / 3600:.3f} CPU-hours; numerics {ds.attrs['numerics']}.",
             "", "| mu | mu_r | status | tau/P | SE | tau/sigma_zz | SE | paper Table 7 EPSD 0.3 | tau/P - paper "
                 "| tau/sigma_zz - paper | phi | C |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for i, m in enumerate(mus):
        for j, r in enumerate(murs):
            f = lambda v: "" if not np.isfinite(v) else f"{v:.4f}"  # noqa: E731
            d_p = data["mu_star_P_mean"][i, j] - paper_grid[i, j]
            d_zz = data["mu_star_zz_mean"][i, j] - paper_grid[i, j]
            lines.append(f"| {m:g} | {r:g} | {status[i, j]} | {f(data['mu_star_P_mean'][i, j])} | {f(data['mu_star_P_sem'][i, j])} "
                         f"| {f(data['mu_star_zz_mean'][i, j])} | {f(data['mu_star_zz_sem'][i, j])} | {f(paper_grid[i, j])} "
                         f"| {f(d_p)} | {f(d_zz)} | {f(data['phi_mean'][i, j])} | {f(data['C_mean'][i, j])} |")
    shared = np.isfinite(paper_grid) & np.isfinite(data["mu_star_P_mean"])
    if shared.any():
        lines.append("")
        for key, name in (("mu_star_P", "tau/P"), ("mu_star_zz", "tau/sigma_zz")):
            dev = (data[f"{key}_mean"] - paper_grid)[shared]
            ds.attrs[f"max_abs_difference_to_paper_table7_{key}"] = float(np.max(np.abs(dev)))
            lines.append(f"{name} against the paper's Table 7 over its {int(shared.sum())} points: largest |difference| "
                         f"{np.max(np.abs(dev)):.4f}, mean {np.mean(dev):+.4f}.")
    if len(obs["y"]) >= 3:
        em, meas, result = fit_and_invert(settings, obs)
        if result["status"] == "ok":
            ds.attrs.update(grid_mu_r_median=result["mu_r_median"], grid_mu_r_68_low=result["mu_r_68"][0],
                            grid_mu_r_68_high=result["mu_r_68"][1], grid_simulation_sd_mu_r=result["budget"]["simulation"])
            lines += ["", f"The whole grid's calibration ({cal['bulk_friction']}): mu_r = {result['mu_r_median']:.3f} "
                          f"(68%: {result['mu_r_68'][0]:.3f} to {result['mu_r_68'][1]:.3f}), simulation SD "
                          f"{result['budget']['simulation']:.4f}, at mu = {meas.mu:.3f}."]
            # an answer past the grid's last column is the emulator's extrapolation (it reverts to
            # its mean there): not a reference for the sequential design, whatever its SD says
            top = max(murs)
            ds.attrs["grid_extrapolated"] = int(result["mu_r_68"][1] > top)
            if result["mu_r_68"][1] > top:
                where = "beyond" if result["mu_r_median"] > top else "within its 68 % interval of"
                lines.append(f"The answer lies {where} the grid's last rolling friction, mu_r = {top:g}: there the "
                             f"crossing is the emulator's extrapolation past its runs, not a measurement of the grid "
                             f"(the sequential design's box reaches mu_r = {cal['mu_r_range'][1]:g}). A reference for "
                             f"the design needs sweep.mu_r past {result['mu_r_68'][1]:.2f}.")
        else:
            ds.attrs.update(grid_status=result["status"], grid_status_reason=result["reason"])
        # the paper's Table 7 beside either observable: its values agree with tau/sigma_zz within 0.01
        paper_pts = [{"mu": m, "mu_r": r, "mu_star": v} for (m, r), v in paper.items()]
        plots.plot_figure7(obs, em, result, meas, OBSERVABLES[cal["bulk_friction"]][2], out_fig7, murs, paper_pts)
    else:
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6.5, 4.5))
        ax.text(0.5, 0.5, "fewer than 3 usable runs: no emulator", ha="center")
        atomic.save_figure(fig, out_fig7)
    atomic.write_netcdf(ds, out_nc)
    atomic.write_text(out_md, "\n".join(lines) + "\n")
    return ds


# settings of recommended.yaml that the calibration's numerics are checked against
CHECKED_NUMERICS = ("particles", "inertial_number", "timestep_fraction", "strain")


def numerics_check(settings: dict, recommended_yaml: Path, out_md: Path) -> list[str]:
    """Compare the calibration's numerics with the newest measured recommendation: the
    calibration never waits for the convergence studies, so ``all`` says when they differ
    (Young's modulus is the material's, never traded: not compared)."""
    cal = settings["calibration"]
    rec = yaml.safe_load(Path(recommended_yaml).read_text())
    run = merge_run(settings, cal["base"])  # the numerics do not depend on the pair
    lines, differ = [], []
    for key in CHECKED_NUMERICS:
        if key not in rec["settings"]:
            continue
        ours, theirs = run[key], rec["settings"][key]
        same = math.isclose(float(ours), float(theirs), rel_tol=1e-6)
        lines.append(f"| {key} | {ours:g} | {theirs:g} | {'same' if same else 'DIFFERENT'} |")
        if not same:
            differ.append(f"{key}: calibration {ours:g}, recommended {theirs:g}")
    head = [f"# Calibration numerics against the newest recommendation ({settings['profile']} profile)", "",
            f"calibration.base from: {cal['numerics_source'].strip()} (predicted |mu* error| <= "
            f"{cal['numerics_predicted_mu_star_error']}); recommended.yaml predicts "
            f"{rec.get('predicted_mu_star_error', float('nan')):.4f} at its settings.", "",
            "| setting | calibration | recommended | |", "|---|---|---|---|"]
    verdict = (["", "WARNING: the calibration runs on other numerics than the newest recommendation: "
                + "; ".join(differ) + ". Copy the recommendation into calibration.base (with its source and "
                "predicted error) if it should be used."] if differ else ["", "The calibration uses the recommended numerics."])
    atomic.write_text(out_md, "\n".join(head + lines + verdict) + "\n")
    return differ


# the E report's runs around the calibrated mu_r at the sliding test's mu (mu_r offsets)
E_REPORT_OFFSETS = (-0.05, 0.0, 0.05)


def e_design(settings: dict, calibration_nc: Path, out_yaml: Path) -> dict:
    """The E report's runs: for each of calibration.report_E, three rolling frictions around
    the calibrated mu_r at the sliding test's mu (snapped like the design's proposals)."""
    cal = settings["calibration"]
    with xr.open_dataset(calibration_nc) as ds:
        a = dict(ds.attrs)
    record: dict = {"calibrated_E_Pa": merge_run(settings, cal["base"])["youngs_modulus_Pa"], "proposals": []}
    if a["status"] != "ok":
        record["reason"] = f"no calibrated pair ({a['status']}: {a['status_reason']}): nothing to move"
    else:
        lower, upper = _bounds(cal)
        for E in cal.get("report_E", []):
            for off in E_REPORT_OFFSETS:
                mu, mu_r = design.snap([a["experiment_mu"], a["mu_r_median"] + off], lower, upper)
                run = calibration_run(settings, mu, mu_r, E)
                record["proposals"].append({"E_Pa": float(E), "mu": float(mu), "mu_r": float(mu_r), "run": hss_run_name(run)})
    atomic.write_text(out_yaml, yaml.safe_dump(_plain(record), sort_keys=False))
    return record


def e_report(settings: dict, calibration_nc: Path, design_yaml: Path, runs: list[Path], out_md: Path) -> list[dict]:
    """mu_r at each other E: a weighted straight line of mu* against mu_r through that E's three
    runs, solved for mu*_exp, with the line's SE (the experiment's +- as in the main result)."""
    cal = settings["calibration"]
    with xr.open_dataset(calibration_nc) as ds:
        a = dict(ds.attrs)
    plan = yaml.safe_load(Path(design_yaml).read_text())
    by_run = {p["run"]: p for p in plan["proposals"]}
    mean_key, sem_key, label = OBSERVABLES[cal["bulk_friction"]]
    rows: dict[float, list] = {}
    for path in runs:
        with xr.open_dataset(path) as ds:
            ra = dict(ds.attrs)
        p = by_run[ra["run_name"]]
        if ra["status"] == "ok":
            rows.setdefault(p["E_Pa"], []).append((p["mu_r"], float(ra[mean_key]), float(ra[sem_key])))
    out = []
    lines = [f"# Calibrated mu_r against Young's modulus ({settings['profile']} profile)", ""]
    if a["status"] != "ok":
        lines.append(plan.get("reason", "no calibrated pair"))
    else:
        lines += [f"At the sliding test's mu = {a['experiment_mu']:.3f}, for mu*_exp = {a['experiment_mu_star']:g} ({label}):",
                  "", "| E [Pa] | mu_r | SE (runs) | +- (experiment) | runs |", "|---|---|---|---|---|",
                  f"| {plan['calibrated_E_Pa']:.3g} (calibrated) | {a['mu_r_median']:.3f} | "
                  f"{a['budget_simulation_sd_mu_r']:.3f} | {a['budget_experiment_sd_mu_r']:.3f} | design |"]
        for E in sorted(rows):
            pts = np.array(rows[E])
            if len(pts) < 2:
                lines.append(f"| {E:.3g} | | | | {len(pts)} ok run(s): too few |")
                continue
            mu_r, se, slope = invert_line(pts[:, 0], pts[:, 1], pts[:, 2], a["experiment_mu_star"])
            pm = a["experiment_mu_star_pm"] / abs(slope)
            out.append({"E_Pa": E, "mu_r": float(mu_r), "se": se, "experiment_pm": float(pm), "runs": len(pts)})
            lines.append(f"| {E:.3g} | {mu_r:.3f} | {se:.3f} | {pm:.3f} | {len(pts)} |")
        lines += ["", "A calibrated mu_r belongs to the E it was calibrated at: EPSD's rolling stiffness follows the "
                      "normal stiffness, so softer particles need another mu_r for the same bulk friction."]
    atomic.write_text(out_md, "\n".join(lines) + "\n")
    return out
