"""Command line used by the Snakemake rules: ``python -m shearcal <command> ...``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from shearcal.core.config import ConfigError, load_config


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="shearcal")
    sub = parser.add_subparsers(dest="command", required=True)
    sub.add_parser("install-plugin", help="build the granular/paper LAMMPS plugin and install it into this env")
    p = sub.add_parser("validate", help="validate a config file against config/schema.yaml")
    p.add_argument("config")
    p = sub.add_parser("hss", help="run one homogeneous simple shear simulation")
    p.add_argument("--config", required=True)
    p.add_argument("--run", required=True, help="run name, e.g. mu0.25_mur0_E2.5e8_N4000_I1e-3")
    p.add_argument("--out", required=True, help="run.nc to write")
    p.add_argument("--log", required=True, help="LAMMPS log file")
    p.add_argument("--ranks", type=int, default=1)
    p.add_argument("--recommended", help="recommended.yaml (runs of studies with settings: recommended)")
    p = sub.add_parser("summary", help="gather run.nc files into summary.nc (and a Markdown table)")
    p.add_argument("--out", required=True)
    p.add_argument("--out-md", help="Markdown table of the runs")
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("plot-hss", help="time-series figure of one HSS run")
    p.add_argument("run_nc")
    p.add_argument("out_png")
    p = sub.add_parser("study", help="summary.nc and comparison table (CSV, Markdown) of one study")
    p.add_argument("--config", required=True)
    p.add_argument("--study", required=True)
    p.add_argument("--out-nc", required=True)
    p.add_argument("--out-csv", required=True)
    p.add_argument("--out-md", required=True)
    p.add_argument("--out-png", required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("convergence", help="speed/accuracy trade per knob and recommended.yaml")
    p.add_argument("--config", required=True)
    p.add_argument("--out-yaml", required=True)
    p.add_argument("--out-csv", required=True)
    p.add_argument("--out-png", required=True)
    p.add_argument("summaries", nargs="+", help="study=path/to/summary.nc")
    p = sub.add_parser("benchmark", help="atom-steps/s of the HSS shear stage per engine and layout")
    p.add_argument("--config", required=True)
    p.add_argument("--out", required=True, help="CSV to write")
    p.add_argument("--out-md", help="summary table (markdown) to write")
    p.add_argument("--strain", type=float, help="default: the config's benchmark.strain")
    p.add_argument("--repeats", type=int, help="default: the config's benchmark.repeats")
    args = parser.parse_args(argv)
    try:
        if args.command == "install-plugin":
            from shearcal.core.lammps_env import install_plugin

            print(install_plugin())
        elif args.command == "validate":
            load_config(args.config)
            print(f"{args.config}: valid")
        elif args.command == "hss":
            from shearcal.hss.run import run_hss

            from shearcal.core.config import recommended_settings

            run_hss(load_config(args.config), args.run, Path(args.out), Path(args.log), args.ranks,
                    recommended_settings(args.recommended))
        elif args.command == "summary":
            from shearcal.hss.summary import write_summary

            ds = write_summary([Path(r) for r in args.runs], Path(args.out))
            print(ds[["status", "mu_star_mean", "mu_star_sem"]].to_dataframe().to_string())
            if args.out_md:
                from shearcal.studies.tables import write_rows

                rows = ds.to_dataframe().reset_index().to_dict("records")
                cols = [("run", "run"), ("status", "status"), ("mu_star_mean", "mu* = tau/P"), ("mu_star_sem", "SE"),
                        ("mu_star_std", "+- (std)"), ("mu_star_zz_mean", "tau/sigma_zz"), ("mu_star_zz_sem", "SE"),
                        ("solid_fraction_mean", "phi"), ("coordination_mean", "C"),
                        ("pressure_ratio_mean", "<P>/P_obj"), ("pressure_ratio_std", "P/P_obj rms"),
                        ("normal_stress_ratio_zz_mean", "sigma_zz/P"), ("steady_start_strain", "steady from"),
                        ("wall_time_s", "wall [s]"), ("atom_steps_per_second", "atom-steps/s")]
                write_rows(rows, Path(args.out_md).with_suffix(".csv"), Path(args.out_md),
                           "HSS runs: steady-state statistics", cols,
                           footer="SE: blocked standard error; +-: the paper's convention (std over the window).")
        elif args.command == "plot-hss":
            from shearcal.hss.plots import plot_hss_run

            plot_hss_run(Path(args.run_nc), Path(args.out_png))
        elif args.command == "study":
            from shearcal.studies.tables import study_table, write_table
            from shearcal.hss.summary import write_summary

            cfg = load_config(args.config)
            ds = write_summary([Path(r) for r in args.runs], Path(args.out_nc))
            spec = cfg["studies"][args.study]
            title = f"Study {args.study} ({cfg['profile']} profile)"
            if spec["kind"] == "stability":
                from shearcal.core.config import merge_run
                from shearcal.studies.stability import largest_stable_fractions, limits_text, plot_stability, stability_rows
                from shearcal.studies.tables import write_rows

                rows = stability_rows([Path(r) for r in args.runs], merge_run(cfg, spec.get("base", {})))
                footer = (rows[0]["criterion"] + "\n\n" + limits_text(largest_stable_fractions(rows))) if rows else ""
                write_rows(rows, Path(args.out_csv), Path(args.out_md), title,
                           [("case", "case"), ("class", "class"), ("why", "why"), ("timestep_over_t_bc", "dt/t_bc"),
                            ("timestep_over_rayleigh", "dt/T_R"), ("mu_star", "mu*"), ("run", "run")],
                           footer=footer)
                plot_stability(rows, Path(args.out_png))
            else:
                from shearcal.hss.plots import plot_study

                rows = study_table(ds, spec["compare_with"], cfg["material"])
                write_table(rows, Path(args.out_csv), Path(args.out_md), title)
                plot_study(rows, Path(args.out_png), title)
            print(Path(args.out_md).read_text())
        elif args.command == "convergence":
            from shearcal.convergence.trade import run_convergence

            summaries = dict(item.split("=", 1) for item in args.summaries)
            best = run_convergence(load_config(args.config), summaries, args.out_yaml, args.out_csv, args.out_png)
            print(best)
        elif args.command == "benchmark":
            from shearcal.benchmark.engines import run_benchmarks

            out_md = Path(args.out_md) if args.out_md else None
            for row in run_benchmarks(load_config(args.config), Path(args.out), strain=args.strain,
                                      repeats=args.repeats, out_md=out_md):
                print(row)
    except ConfigError as exc:
        print(f"shearcal: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
