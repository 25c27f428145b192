"""Measured speed of the HSS shear stage per engine and parallel layout (ranks x OpenMP threads).

Each case runs the profile's HSS input for a short strain and times only the shear stage from
LAMMPS's own "Loop time" line (atom-steps per second; ``units si`` prints no Performance line).
Quote these numbers only from a machine with nothing else running.
"""

from __future__ import annotations

import copy
import csv
import os
import tempfile
from pathlib import Path

from .config import resolve_hss_run, validate_config
from .hss_setup import hss_setup
from .render import render_hss_input
from .runner import run_lammps

# (engine, rolling model, MPI ranks, OpenMP threads)
DEFAULT_CASES = [
    ("native", "none", 1, 1),
    ("native", "none", 2, 1),
    ("native", "none", 1, 2),
    ("plugin", "none", 1, 1),
    ("plugin", "none", 2, 1),
    ("native", "sds", 1, 1),
    ("native", "sds", 2, 1),
    ("plugin", "epsd", 1, 1),
    ("plugin", "epsd", 2, 1),
]


def benchmark_config(config: dict, strain: float = 0.1) -> dict:
    cfg = copy.deepcopy(config)
    cfg["hss"]["defaults"].update(strain=strain, steady_strain_min=0.2 * strain, output_interval_strain=strain / 50)
    cfg["hss"]["runs"] = [{}]
    return validate_config(cfg)


def run_case(config: dict, engine: str, rolling_model: str, ranks: int, threads: int, workdir: Path,
             sliding: float = 0.25, rolling: float = 0.2) -> dict:
    run = dict(resolve_hss_run(config, 0), engine=engine, rolling_model=rolling_model,
               sliding_friction=sliding, rolling_friction=rolling if rolling_model != "none" else 0.0)
    workdir.mkdir(parents=True, exist_ok=True)
    text, setup = render_hss_input(config, run, workdir.resolve())
    (workdir / "in.lammps").write_text(text)
    res = run_lammps(workdir / "in.lammps", workdir / "log.lammps", ranks=ranks, omp_threads=threads,
                     label=f"bench {engine}-{rolling_model} {ranks}x{threads}")
    return {
        "engine": engine, "rolling_model": rolling_model, "mu": run["sliding_friction"], "mu_r": run["rolling_friction"],
        "mpi_ranks": ranks, "omp_threads": threads, "particles": run["particles"], "status": res.status,
        "shear_steps": setup.shear_steps, "shear_loop_time_s": res.last_loop_time,
        "atom_steps_per_s": res.last_loop_atom_steps / res.last_loop_time if res.last_loop_time > 0 else float("nan"),
        "pair_fraction": res.pair_fraction,
    }


def run_benchmarks(config: dict, out_csv: Path, cases=DEFAULT_CASES, strain: float = 0.1) -> list[dict]:
    cfg = benchmark_config(config, strain)
    rows = []
    with tempfile.TemporaryDirectory(prefix="shearcal-bench-") as tmp:
        for engine, model, ranks, threads in cases:
            rows.append(run_case(cfg, engine, model, ranks, threads, Path(tmp) / f"{engine}-{model}-{ranks}x{threads}"))
    out_csv = Path(out_csv)
    out_csv.parent.mkdir(parents=True, exist_ok=True)
    tmp_csv = out_csv.with_suffix(".csv.tmp")
    with open(tmp_csv, "w", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    os.replace(tmp_csv, out_csv)
    return rows
