"""Command line used by the Snakemake rules: ``python -m shearcal <command> ...``."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .config import ConfigError, load_config


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="shearcal")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("validate", help="validate a config file against config/schema.yaml")
    p.add_argument("config")
    p = sub.add_parser("hss", help="run one homogeneous simple shear simulation")
    p.add_argument("--config", required=True)
    p.add_argument("--run", required=True, help="run name, e.g. mu0.25_mur0_E2.5e8_N4000_I1e-3")
    p.add_argument("--out", required=True, help="run.nc to write")
    p.add_argument("--log", required=True, help="LAMMPS log file")
    p.add_argument("--ranks", type=int, default=1)
    p = sub.add_parser("summary", help="gather run.nc files into summary.nc")
    p.add_argument("--out", required=True)
    p.add_argument("runs", nargs="+")
    p = sub.add_parser("benchmark", help="atom-steps/s of the HSS shear stage per engine and layout")
    p.add_argument("--config", required=True)
    p.add_argument("--out", required=True, help="CSV to write")
    p.add_argument("--strain", type=float, default=0.1)
    args = parser.parse_args(argv)
    try:
        if args.command == "validate":
            load_config(args.config)
            print(f"{args.config}: valid")
        elif args.command == "hss":
            from .hss import run_hss

            run_hss(load_config(args.config), args.run, Path(args.out), Path(args.log), args.ranks)
        elif args.command == "summary":
            from .summary import write_summary

            ds = write_summary([Path(r) for r in args.runs], Path(args.out))
            print(ds[["status", "mu_star_mean", "mu_star_sem"]].to_dataframe().to_string())
        elif args.command == "benchmark":
            from .benchmark import run_benchmarks

            for row in run_benchmarks(load_config(args.config), Path(args.out), strain=args.strain):
                print(row)
    except ConfigError as exc:
        print(f"shearcal: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
