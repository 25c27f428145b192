"""Command line used by the Snakemake rules: ``python -m shearcal <command> ...``.

Each command parses its arguments and calls one stage function (the table COMMANDS; a stage is
imported only by its own command, so a job starts without loading the others). The workflow passes each job's
settings as JSON (``--settings``); a person may give config files instead (``--config``:
overlays on config/config.yaml, as the Snakefile layers them).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from shearcal.core.config import ConfigError, load_config
from shearcal.core.lifetime import watch_parent
from shearcal.core.runner import LammpsInterrupted

EX_TEMPFAIL = 75  # sysexits.h: try again later (an interrupted run resumes)


def _add_lammps_job(p, out_help: str) -> None:
    """The arguments of every job that runs LAMMPS: its output, its log, how many ranks and how."""
    p.add_argument("--out", required=True, help=out_help)
    p.add_argument("--log", required=True, help="LAMMPS log file")
    p.add_argument("--ranks", type=int, default=1)
    p.add_argument("--launcher", default="local",
                   help="'local' (the mpich wheel's mpiexec) or a launcher prefix, e.g. 'srun --mpi=pmi2' (+ -n RANKS)")


def _add_settings(p: argparse.ArgumentParser) -> None:
    g = p.add_mutually_exclusive_group(required=True)
    g.add_argument("--settings", help="the job's settings as JSON (what the workflow passes)")
    g.add_argument("--config", nargs="+", metavar="FILE", help="config overlay(s) on config/config.yaml")


def _settings(args, from_config) -> dict:
    """The job's settings: the JSON given, or derived from the layered config files."""
    if args.settings is not None:
        try:
            return json.loads(args.settings)
        except json.JSONDecodeError as exc:
            raise ConfigError(f"--settings is not valid JSON: {exc}") from None
    return from_config(load_config(*args.config))


def _design_parser(sub, name: str, help_text: str) -> None:
    """A checkpoint after the calibration: its settings, calibration.nc in, the design's YAML out."""
    p = sub.add_parser(name, help=help_text)
    _add_settings(p)
    p.add_argument("--calibration", required=True, help="the calibration's calibration.nc")
    p.add_argument("--out", required=True, help="the design's YAML")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="shearcal")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("install-plugin", help="build the granular/paper LAMMPS plugin and install it into this env")
    p = sub.add_parser("validate", help="validate config overlay(s) on config/config.yaml and print the resolved config")
    p.add_argument("config", nargs="*", help="overlay files (none: the default profile)")
    p.add_argument("--quiet", action="store_true", help="print only the verdict")
    p = sub.add_parser("hss", help="run one homogeneous simple shear simulation")
    _add_settings(p)
    p.add_argument("--run", required=True, help="run name, e.g. plugin-epsd_mu0.25_mur0.2_eta0.3_E2.5e8_N4000_I1e-3")
    _add_lammps_job(p, "run.nc to write")
    p = sub.add_parser("shear-preshear", help="shear test: one pre-shear (HSS, normal-stress control) and its end restart")
    _add_settings(p)
    p.add_argument("--run", required=True, help="the pre-shear's HSS run name")
    _add_lammps_job(p, "run.nc to write")
    p.add_argument("--out-restart", required=True, help="the end restart to write (the shear points start from it)")
    p = sub.add_parser("shear-point", help="shear test: one shear point from its pre-shear's end restart (peak tau)")
    p.add_argument("--settings", required=True, help="the job's settings as JSON (what the workflow passes)")
    p.add_argument("--name", required=True, help="the point's label (its pre-shear and sigma_n)")
    p.add_argument("--pre-shear", required=True, help="the pre-shear's run.nc")
    p.add_argument("--restart", required=True, help="the pre-shear's end restart")
    _add_lammps_job(p, "point.nc to write")
    p = sub.add_parser("shear-locus", help="shear test: one pre-shear's yield locus from its points (locus.nc)")
    p.add_argument("--pre-shear", required=True, help="the pre-shear's run.nc")
    p.add_argument("--out", required=True, help="locus.nc to write")
    p.add_argument("points", nargs="+", help="the points' point.nc files")
    p = sub.add_parser("shear-report", help="shear test: the table of every locus and a figure per (mu, mu_r) pair")
    p.add_argument("--meta", required=True, help="JSON: each locus's [mu, mu_r, sigma_pre, seed], in the order of the loci")
    p.add_argument("--out-md", required=True)
    p.add_argument("--figures", required=True, help="JSON: [[mu, mu_r, png], ...], one figure per pair")
    p.add_argument("loci", nargs="+", help="locus.nc files")
    p = sub.add_parser("stress-control-table", help="the stress_control study's two controls and readings beside the paper")
    p.add_argument("--summary", required=True, help="the study's summary.nc")
    p.add_argument("--paper", required=True, help="the paper's tables (data/reference/angus2020_tables.yaml)")
    p.add_argument("--z-agree", type=float, required=True, help="|z| within which a reading agrees (report.verdict_z)")
    p.add_argument("--out-md", required=True)
    p = sub.add_parser("sizing", help="HSS jobs, MPI tasks, runtime and core-hours per stage on a cluster")
    p.add_argument("config", nargs="*", metavar="FILE", help="config overlay(s) on config/config.yaml")
    p = sub.add_parser("ft4-run", help="run one FT4 shear-cell simulation: run.nc")
    _add_settings(p)
    p.add_argument("--run", required=True, help="FT4 run name")
    _add_lammps_job(p, "run.nc to write")
    p.add_argument("--consolidated", default=None, help="a shared consolidation's consolidation.json to shear from")
    p = sub.add_parser("ft4-consolidate", help="fill and consolidate one FT4 cell for the runs that shear from it")
    _add_settings(p)
    p.add_argument("--name", required=True, help="consolidation name")
    _add_lammps_job(p, "consolidation.json to write (the restart beside it, in work/)")
    p = sub.add_parser("ft4-table", help="Table 6 (torque and local mu* beside HSS) and Figs. 9-12 from FT4 run.nc files")
    _add_settings(p)
    p.add_argument("--hss-runs", nargs="*", default=[], help="HSS run.nc files of the table's pairs (the HSS column)")
    p.add_argument("--paper", default=None, help="the paper's tables (data/reference/angus2020_tables.yaml)")
    for opt in ("--out-nc", "--out-md", "--out-fig9", "--out-fig10", "--out-fig11", "--out-fig12"):
        p.add_argument(opt, required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("ft4-cell-size", help="the local method's coarse-graining cell-size study on Table 6's runs")
    _add_settings(p)
    p.add_argument("--table6", required=True, help="ft4/table6.nc (which run is each pair's)")
    for opt in ("--out-nc", "--out-md", "--out-png"):
        p.add_argument(opt, required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("wall-friction-table", help="Table 8 (mu* per mu_w and loading), Fig. 13 and mu_w's effect on the calibrated mu_r")
    _add_settings(p)
    p.add_argument("--paper", required=True, help="the paper's tables (data/reference/angus2020_tables.yaml)")
    p.add_argument("--calibration", default=None, help="calibration/calibration.nc (its d mu*/d mu_r); absent: slope only")
    for opt in ("--out-nc", "--out-md", "--out-fig13"):
        p.add_argument(opt, required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("replicas", help="a run's stated SE against its replicas' scatter: replicas.nc, .md, .png")
    _add_settings(p)
    for opt in ("--out-nc", "--out-md", "--out-png"):
        p.add_argument(opt, required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("network-contacts", help="contact dumps of a finished HSS run (a continuation): contacts.nc")
    _add_settings(p)
    p.add_argument("--run", required=True, help="HSS run name")
    p.add_argument("--hss-run", required=True, help="the run's run.nc")
    p.add_argument("--out", required=True, help="contacts.nc to write")
    p.add_argument("--log", required=True, help="LAMMPS log file")
    p.add_argument("--ranks", type=int, default=1)
    p.add_argument("--launcher", default="local",
                   help="'local' (the mpich wheel's mpiexec) or a launcher prefix, e.g. 'srun --mpi=pmi2' (+ -n RANKS)")
    p = sub.add_parser("networks", help="HSS force networks: networks.nc, fabric.md, Figs. 8 and 9 from contacts.nc files")
    _add_settings(p)
    for opt in ("--out-nc", "--out-md", "--out-fig8", "--out-fig9"):
        p.add_argument(opt, required=True)
    p.add_argument("contacts", nargs="+")
    p = sub.add_parser("report", help="the reproduction report: Tables 3-8, Figs. 7-13 beside the paper's")
    _add_settings(p)
    p.add_argument("--inputs", required=True, help="JSON: input name -> path (the rule's inputs)")
    p.add_argument("--out-dir", required=True)
    p = sub.add_parser("cost", help="the cost ledger: the jobs' wall and CPU hours per stage (benchmark files)")
    _add_settings(p)
    p.add_argument("--out-md", required=True)
    p.add_argument("--out-csv", required=True)
    p = sub.add_parser("snapshots", help="copy results into docs/measured/ with a stamp and a manifest")
    _add_settings(p)
    p.add_argument("--manifest", required=True)
    p.add_argument("--sources", nargs="*", default=[])
    p.add_argument("--outputs", nargs="*", default=[])
    p = sub.add_parser("summary", help="gather run.nc files into summary.nc, summary.csv and summary.md")
    p.add_argument("--out", required=True)
    p.add_argument("--out-csv", required=True)
    p.add_argument("--out-md", required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("plot-hss", help="time-series figure of one HSS run")
    p.add_argument("run_nc")
    p.add_argument("out_png")
    p = sub.add_parser("study", help="summary.nc and comparison table (CSV, Markdown) of one study")
    _add_settings(p)
    p.add_argument("--study", help="with --config: which study")
    p.add_argument("--paper", default=None, help="the paper's tables (data/reference/angus2020_tables.yaml)")
    p.add_argument("--out-nc", required=True)
    p.add_argument("--out-csv", required=True)
    p.add_argument("--out-md", required=True)
    p.add_argument("--out-png", required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("convergence", help="speed/accuracy trade per knob and recommended.yaml")
    _add_settings(p)
    p.add_argument("--out-yaml", required=True)
    p.add_argument("--out-csv", required=True)
    p.add_argument("--out-run-length", required=True, help="run_length.csv: the adaptive rule replayed")
    p.add_argument("--out-png", required=True)
    p.add_argument("summaries", nargs="+", help="study=path/to/summary.nc")
    p = sub.add_parser("calibration-iteration", help="one iteration of the calibration's sequential design")
    _add_settings(p)
    p.add_argument("--iteration", type=int, required=True)
    p.add_argument("--out", required=True, help="the iteration's YAML (stop, proposals)")
    p.add_argument("runs", nargs="*", help="run.nc of every run proposed before this iteration")
    p = sub.add_parser("calibration", help="the calibrated (mu, mu_r): calibration.nc, .md, Fig. 7, map")
    _add_settings(p)
    p.add_argument("--iteration-file", action="append", required=True, help="each iteration's YAML, in order")
    p.add_argument("--out-nc", required=True)
    p.add_argument("--out-md", required=True)
    p.add_argument("--out-fig7", required=True)
    p.add_argument("--out-map", required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("sweep", help="the (mu, mu_r) grid: sweep.nc, sweep.md, Fig. 7")
    _add_settings(p)
    p.add_argument("--paper", default=None, help="the paper's tables (data/reference/angus2020_tables.yaml)")
    p.add_argument("--out-nc", required=True)
    p.add_argument("--out-md", required=True)
    p.add_argument("--out-fig7", required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("calibration-numerics-check", help="the calibration's numerics against recommended.yaml")
    _add_settings(p)
    p.add_argument("--recommended", required=True)
    p.add_argument("--out", required=True)
    p = sub.add_parser("calibration-e-design", help="the runs of the E report around the calibrated pair")
    _add_settings(p)
    p.add_argument("--calibration", required=True)
    p.add_argument("--out", required=True)
    p = sub.add_parser("calibration-e-report", help="the calibrated mu_r at other Young's moduli")
    _add_settings(p)
    p.add_argument("--calibration", required=True)
    p.add_argument("--design", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("runs", nargs="*")
    _design_parser(sub, "calibration-verification-design", "the calibrated pair's verification runs")
    p = sub.add_parser("calibration-verification", help="the calibrated pair run directly, beside mu*_exp")
    _add_settings(p)
    p.add_argument("--calibration", required=True, help="the calibration's calibration.nc")
    p.add_argument("--design", required=True, help="calibration-verification-design's YAML")
    p.add_argument("--out-md", required=True)
    p.add_argument("--out-nc", required=True)
    p.add_argument("runs", nargs="*", help="the verification runs' run.nc")
    p = sub.add_parser("calibration-coverage", help="how often the design's stated intervals hold a known truth (surrogate)")
    _add_settings(p)
    p.add_argument("--out-md", required=True, help="the coverage table (Markdown)")
    p.add_argument("--out-csv", required=True, help="every closed loop's record (CSV)")
    _design_parser(sub, "calibration-locus-design", "the shear tests around the calibrated pair")
    p = sub.add_parser("calibration-locus", help="mu_r from the yield-locus slope beside mu_r from the steady ratio")
    _add_settings(p)
    p.add_argument("--calibration", required=True, help="the calibration's calibration.nc")
    p.add_argument("--design", required=True, help="calibration-locus-design's YAML")
    for flag in ("--out-md", "--out-nc", "--out-png", "--out-loci-png"):
        p.add_argument(flag, required=True)
    p.add_argument("loci", nargs="*", help="the design's locus.nc files")
    p = sub.add_parser("benchmark", help="atom-steps/s of the HSS shear stage per engine and layout")
    _add_settings(p)
    p.add_argument("--out", required=True, help="CSV to write")
    p.add_argument("--out-md", required=True, help="summary table (markdown) to write")
    p.add_argument("--strain", type=float, help="default: the config's benchmark.strain")
    p.add_argument("--repeats", type=int, help="default: the config's benchmark.repeats")
    return parser


def _install_plugin(args) -> int | None:
    """`python -m shearcal install-plugin`"""
    from shearcal.core.lammps_env import install_plugin

    print(install_plugin())


def _validate(args) -> int | None:
    """`python -m shearcal validate`"""
    from shearcal import workflow_support as ws

    import yaml

    cfg = load_config(*args.config)
    try:
        ws.check_workflow_config(cfg)  # what the Snakefile checks while it parses, too
    except ConfigError as exc:  # the overlay that first made it so named
        raise ws.layers_that_broke(exc, tuple(args.config), None, lambda layers, _: load_config(*layers),
                                   ws.check_workflow_config) from None
    if not args.quiet:
        print(yaml.safe_dump(cfg, sort_keys=False), end="")
    print(f"# {' + '.join(['config/config.yaml', *args.config])}: valid (profile '{cfg['profile']}')")


def _hss(args) -> int | None:
    """`python -m shearcal hss`"""
    from shearcal.hss.run import run_hss, settings_for

    settings = _settings(args, lambda cfg: settings_for(cfg, args.run))
    run_hss(settings, args.run, Path(args.out), Path(args.log), args.ranks, args.launcher)


def _shear_preshear(args) -> int | None:
    """`python -m shearcal shear-preshear`"""
    from shearcal.shear_test.stage import run_pre_shear

    run_pre_shear(_settings(args, lambda c: {}), args.run, Path(args.out), Path(args.out_restart), Path(args.log),
                  args.ranks, args.launcher)


def _shear_point(args) -> int | None:
    """`python -m shearcal shear-point`"""
    import xarray as xr

    from shearcal.shear_test.point import run_point, skipped_point

    settings = _settings(args, lambda c: {})
    pre = xr.open_dataset(args.pre_shear).attrs
    if pre["status"] != "ok":  # recorded as the point's status: never a peak of a bed that was not there
        skipped_point(settings, args.name, Path(args.out), f"pre-shear {pre['status']}: {pre['status_reason']}")
        return None
    run_point(settings, args.name, Path(args.restart), Path(args.out), Path(args.log), args.ranks, args.launcher)


def _shear_locus(args) -> int | None:
    """`python -m shearcal shear-locus`"""
    from shearcal.shear_test.stage import write_locus

    write_locus(Path(args.pre_shear), [Path(p) for p in args.points], Path(args.out))


def _shear_report(args) -> int | None:
    """`python -m shearcal shear-report`"""
    from shearcal.shear_test.stage import write_report

    meta = [tuple(m) for m in json.loads(args.meta)]
    figures = {(float(mu), float(mu_r)): Path(png) for mu, mu_r, png in json.loads(args.figures)}
    write_report([Path(p) for p in args.loci], meta, Path(args.out_md), figures)


def _stress_control_table(args) -> int | None:
    """`python -m shearcal stress-control-table`"""
    from shearcal.shear_test.stress_control import write_comparison

    write_comparison(Path(args.summary), Path(args.paper), Path(args.out_md), args.z_agree)


def _sizing(args) -> int | None:
    """`python -m shearcal sizing`"""
    from shearcal.sizing import sizing_markdown

    # the cluster's sizes whatever the overlay's launcher (the SLURM profile sets srun)
    print(sizing_markdown(load_config(*args.config, overrides={"runner": {"launcher": "srun"}})), end="")


def _ft4_run(args) -> int | None:
    """`python -m shearcal ft4-run`"""
    from shearcal.ft4.run import run_ft4

    run_ft4(_settings(args, lambda c: {}), args.run, Path(args.out), Path(args.log), args.ranks, args.launcher,
            consolidated=Path(args.consolidated) if args.consolidated else None)


def _ft4_consolidate(args) -> int | None:
    """`python -m shearcal ft4-consolidate`"""
    from shearcal.ft4.run import consolidate_ft4

    consolidate_ft4(_settings(args, lambda c: {}), args.name, Path(args.out), Path(args.log), args.ranks,
                    args.launcher)


def _ft4_table(args) -> int | None:
    """`python -m shearcal ft4-table`"""
    from shearcal.ft4.stage import write_table6

    settings = _settings(args, lambda c: {"ft4": c["ft4"]})
    write_table6(settings, [Path(r) for r in args.runs], [Path(r) for r in args.hss_runs], Path(args.out_nc),
                 Path(args.out_md), {n: Path(getattr(args, f"out_fig{n}")) for n in (9, 10, 11, 12)},
                 paper=Path(args.paper) if args.paper else None)


def _ft4_cell_size(args) -> int | None:
    """`python -m shearcal ft4-cell-size`"""
    from shearcal import workflow_support as ws

    from shearcal.ft4.cell_size import write_cell_size_study

    settings = _settings(args, ws.ft4_cell_size_settings)
    write_cell_size_study(Path(args.table6), [Path(r) for r in args.runs], settings["cell_size_study_dp"],
                          settings["tolerance_mu_star"], Path(args.out_nc), Path(args.out_md), Path(args.out_png))


def _wall_friction_table(args) -> int | None:
    """`python -m shearcal wall-friction-table`"""
    from shearcal import workflow_support as ws

    from shearcal.wall_friction.stage import write_table8

    settings = _settings(args, ws.wall_friction_settings)
    write_table8(settings, [Path(r) for r in args.runs], Path(args.paper),
                 Path(args.calibration) if args.calibration else None, Path(args.out_nc), Path(args.out_md),
                 Path(args.out_fig13))
    print(Path(args.out_md).read_text())


def _replicas(args) -> int | None:
    """`python -m shearcal replicas`"""
    from shearcal import workflow_support as ws

    from shearcal.replicas.stage import write_replicas

    write_replicas(_settings(args, ws.replicas_settings), [Path(r) for r in args.runs], Path(args.out_nc),
                   Path(args.out_md), Path(args.out_png))
    print(Path(args.out_md).read_text())


def _network_contacts(args) -> int | None:
    """`python -m shearcal network-contacts`"""
    from shearcal import workflow_support as ws

    from shearcal.hss.contacts import run_network_contacts
    from shearcal.core.config import find_hss_run

    settings = _settings(args, lambda cfg: ws.network_settings(cfg, find_hss_run(cfg, args.run)[1]))
    ds = run_network_contacts(settings, args.run, Path(args.hss_run), Path(args.out), Path(args.log), args.ranks,
                              args.launcher)
    print(f"[{args.run}] contacts {ds.attrs['status']} {ds.attrs.get('status_reason', '')}".rstrip())


def _networks(args) -> int | None:
    """`python -m shearcal networks`"""
    from shearcal import workflow_support as ws

    from shearcal.hss.network_figures import run_networks

    settings = _settings(args, ws.network_analysis_settings)
    run_networks(settings["networks"], settings["profile"], [Path(c) for c in args.contacts], Path(args.out_nc),
                 Path(args.out_md), Path(args.out_fig8), Path(args.out_fig9))
    print(Path(args.out_md).read_text())


def _report(args) -> int | None:
    """`python -m shearcal report`"""
    from shearcal import workflow_support as ws

    from shearcal.report.stage import build_report

    print(build_report(_settings(args, ws.report_settings), json.loads(args.inputs), Path(args.out_dir)))


def _cost(args) -> int | None:
    """`python -m shearcal cost`"""
    from shearcal import workflow_support as ws

    from shearcal.report.cost import write_cost

    print(write_cost(_settings(args, ws.cost_settings), Path(args.out_md), Path(args.out_csv)))


def _snapshots(args) -> int | None:
    """`python -m shearcal snapshots`"""
    from shearcal import workflow_support as ws

    from shearcal.report.snapshots import write_snapshots

    s = _settings(args, lambda cfg: {"profile": cfg["profile"], "config_hash": ws.config_hash(cfg),
                                     "files": ws.snapshot_selection(cfg)})
    if len(args.sources) != len(s["files"]) or len(args.outputs) != len(s["files"]):
        raise ConfigError("snapshots: one source and one output per report.snapshot_files entry")
    for row in write_snapshots(s["profile"], s["config_hash"], s["files"], [Path(p) for p in args.sources],
                               [Path(p) for p in args.outputs], Path(args.manifest)):
        print(row)


def _summary(args) -> int | None:
    """`python -m shearcal summary`"""
    from shearcal.hss.summary import write_summary_stage

    ds = write_summary_stage([Path(r) for r in args.runs], Path(args.out), Path(args.out_csv), Path(args.out_md))
    print(ds[["status", "mu_star_mean", "mu_star_sem"]].to_dataframe().to_string())


def _plot_hss(args) -> int | None:
    """`python -m shearcal plot-hss`"""
    from shearcal.hss.plots import plot_hss_run

    plot_hss_run(Path(args.run_nc), Path(args.out_png))


def _study(args) -> int | None:
    """`python -m shearcal study`"""
    from shearcal import workflow_support as ws

    from shearcal.studies.stage import run_study

    if args.config and not args.study:
        raise ConfigError("study: --config needs --study NAME")
    settings = _settings(args, lambda cfg: ws.study_settings(cfg, args.study))
    print(run_study(settings, [Path(r) for r in args.runs], Path(args.out_nc), Path(args.out_csv),
                    Path(args.out_md), Path(args.out_png), **({"paper": Path(args.paper)} if args.paper else {})))


def _convergence(args) -> int | None:
    """`python -m shearcal convergence`"""
    from shearcal import workflow_support as ws

    from shearcal.convergence.trade import run_convergence

    summaries = dict(item.split("=", 1) for item in args.summaries)
    print(run_convergence(_settings(args, ws.convergence_settings), summaries, args.out_yaml, args.out_csv,
                          args.out_png, args.out_run_length))


def _calibration_e_design(args) -> int | None:
    """`python -m shearcal calibration-e-design`"""
    from shearcal import workflow_support as ws

    from shearcal.calibration.stage import e_design

    print(e_design(_settings(args, ws.calibration_settings_of), Path(args.calibration), Path(args.out)))


def _calibration_e_report(args) -> int | None:
    """`python -m shearcal calibration-e-report`"""
    from shearcal import workflow_support as ws

    from shearcal.calibration.stage import e_report

    print(e_report(_settings(args, ws.calibration_settings_of), Path(args.calibration), Path(args.design),
                   [Path(r) for r in args.runs], Path(args.out)))


def _calibration_verification_design(args) -> int | None:
    """`python -m shearcal calibration-verification-design`"""
    from shearcal import workflow_support as ws

    from shearcal.calibration.verification import design

    record = design(_settings(args, ws.calibration_settings_of), Path(args.calibration), Path(args.out))
    print(f"{len(record['proposals'])} verification run(s) {record.get('reason', '')}".rstrip())


def _calibration_verification(args) -> int | None:
    """`python -m shearcal calibration-verification`"""
    from shearcal import workflow_support as ws

    from shearcal.calibration.verification import report

    report(_settings(args, ws.calibration_settings_of), Path(args.calibration), Path(args.design),
           [Path(p) for p in args.runs], Path(args.out_md), Path(args.out_nc))
    print(Path(args.out_md).read_text())


def _calibration_coverage(args) -> int | None:
    """`python -m shearcal calibration-coverage`"""
    from shearcal import workflow_support as ws

    from shearcal.calibration.coverage import coverage_stage

    out = coverage_stage(_settings(args, ws.calibration_settings_of), Path(args.out_md), Path(args.out_csv))
    print(f"{len(out['records'])} closed loops on the surrogate: {args.out_md}")


def _calibration_locus_design(args) -> int | None:
    """`python -m shearcal calibration-locus-design`"""
    from shearcal import workflow_support as ws

    from shearcal.calibration.locus import design

    record = design(_settings(args, ws.calibration_locus_settings), Path(args.calibration), Path(args.out))
    print(f"{len(record['proposals'])} shear test(s) around the calibrated pair {record.get('reason', '')}".rstrip())


def _calibration_locus(args) -> int | None:
    """`python -m shearcal calibration-locus`"""
    from shearcal import workflow_support as ws

    from shearcal.calibration.locus import report

    report(_settings(args, ws.calibration_locus_settings), Path(args.calibration), Path(args.design),
           [Path(p) for p in args.loci], Path(args.out_md), Path(args.out_nc), Path(args.out_png), Path(args.out_loci_png))
    print(Path(args.out_md).read_text())


def _calibration_numerics_check(args) -> int | None:
    """`python -m shearcal calibration-numerics-check`"""
    from shearcal import workflow_support as ws

    from shearcal.calibration.stage import numerics_check

    differ = numerics_check(_settings(args, ws.calibration_settings_of), Path(args.recommended), Path(args.out))
    for d in differ:
        print(f"WARNING shearcal: calibration numerics differ from the newest recommendation: {d}", file=sys.stderr)


def _calibration_stage(args) -> int | None:
    """`python -m shearcal calibration-iteration | calibration | sweep`: the calibration's own jobs"""
    from shearcal import workflow_support as ws

    from shearcal.calibration import stage

    settings = _settings(args, ws.calibration_settings_of)
    if args.command == "calibration-iteration":
        print(stage.run_iteration(settings, args.iteration, [Path(r) for r in args.runs], Path(args.out)))
    elif args.command == "calibration":
        stage.run_final(settings, [Path(p) for p in args.iteration_file], [Path(r) for r in args.runs],
                        Path(args.out_nc), Path(args.out_md), Path(args.out_fig7), Path(args.out_map))
        print(Path(args.out_md).read_text())
    else:
        stage.run_sweep(settings, [Path(r) for r in args.runs], Path(args.out_nc), Path(args.out_md),
                        Path(args.out_fig7), **({"paper_path": Path(args.paper)} if args.paper else {}))
        print(Path(args.out_md).read_text())


def _benchmark(args) -> int | None:
    """`python -m shearcal benchmark`"""
    from shearcal import workflow_support as ws

    from shearcal.benchmark.engines import run_benchmarks

    for row in run_benchmarks(_settings(args, ws.benchmark_settings), Path(args.out), strain=args.strain,
                              repeats=args.repeats, out_md=Path(args.out_md)):
        print(row)


# the command table: each subcommand's function (build_parser has the same names)
COMMANDS = {
    "install-plugin": _install_plugin,
    "validate": _validate,
    "hss": _hss,
    "shear-preshear": _shear_preshear,
    "shear-point": _shear_point,
    "shear-locus": _shear_locus,
    "shear-report": _shear_report,
    "stress-control-table": _stress_control_table,
    "sizing": _sizing,
    "ft4-run": _ft4_run,
    "ft4-consolidate": _ft4_consolidate,
    "ft4-table": _ft4_table,
    "ft4-cell-size": _ft4_cell_size,
    "wall-friction-table": _wall_friction_table,
    "replicas": _replicas,
    "network-contacts": _network_contacts,
    "networks": _networks,
    "report": _report,
    "cost": _cost,
    "snapshots": _snapshots,
    "summary": _summary,
    "plot-hss": _plot_hss,
    "study": _study,
    "convergence": _convergence,
    "calibration-e-design": _calibration_e_design,
    "calibration-e-report": _calibration_e_report,
    "calibration-verification-design": _calibration_verification_design,
    "calibration-verification": _calibration_verification,
    "calibration-coverage": _calibration_coverage,
    "calibration-locus-design": _calibration_locus_design,
    "calibration-locus": _calibration_locus,
    "calibration-numerics-check": _calibration_numerics_check,
    "calibration-iteration": _calibration_stage,
    "calibration": _calibration_stage,
    "sweep": _calibration_stage,
    "benchmark": _benchmark,
}


# commands a person runs at a prompt; every other one is a workflow job, which ends with the
# workflow (its rule execs it, so its parent is Snakemake: shearcal.core.lifetime)
INTERACTIVE = frozenset({"install-plugin", "validate", "sizing"})


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    if args.command not in INTERACTIVE:
        watch_parent()
    try:
        return COMMANDS[args.command](args) or 0
    except LammpsInterrupted as exc:
        # stopped from outside: no output was written, the restarts are kept for the rerun
        print(f"shearcal {args.command}: interrupted ({exc}); run it again to resume", file=sys.stderr)
        return EX_TEMPFAIL
    except ConfigError as exc:
        # a user error (bad config, unknown run or study): one line, no traceback; anything
        # else is a bug and keeps its traceback
        print(f"shearcal {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
