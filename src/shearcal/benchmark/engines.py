"""Measured speed of the HSS shear stage per engine and parallel layout (ranks x OpenMP threads).

Each case runs the profile's HSS input for a short strain and times only the shear stage from
LAMMPS's own "Loop time" line (atom-steps per second; ``units si`` prints no Performance line).
The shortened run keeps the real run's per-step work: the same output interval in strain and the
same restart cadence in steps, so that output does not weigh more than in the run it stands for.

Every case is repeated with ``repeats`` seeds (a new packing each), the cases of one repeat run
one after the other, so that a drift of the machine's speed meets every case alike. The summary
gives medians and ranges: the speed-up of the plugin over the nearest native law at the same
layout, and the 2-rank scaling of each engine paired by seed. Quote these numbers only from a
machine with nothing else running: the summary says whether it was (:func:`quietness`, from the
machine's CPU counters beside each case and the spread of the repeats).
"""

from __future__ import annotations

import copy
import shutil
from pathlib import Path

import numpy as np

from shearcal.core import atomic
from shearcal.core.config import resolve_hss_run, validate_config
from shearcal.hss.setup import hss_setup
from shearcal.hss.render import render_hss_input, restart_interval
from shearcal.core.runner import run_lammps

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


def benchmark_cores(cases=DEFAULT_CASES) -> int:
    """Cores of the widest layout (ranks x threads): what a cluster job of the benchmark asks for."""
    return max(ranks * threads for _, _, ranks, threads in cases)


# the native law nearest to each plugin law: sds is LAMMPS's only rolling model (constant
# stiffness), EPSD the paper's (overlap-dependent stiffness)
NATIVE_EQUIVALENT = {"none": "none", "epsd": "sds"}
SECTIONS = ("Pair", "Neigh", "Comm", "Output", "Modify", "Other")


def benchmark_config(config: dict, strain: float = 0.1, seed_offset: int = 0) -> dict:
    """The profile's HSS defaults as one run, shortened to ``strain``; the seed moved by ``seed_offset``."""
    cfg = copy.deepcopy(config)
    d = cfg["hss"]["defaults"]
    real_interval = float(d["output_interval_strain"])
    # validated with enough samples for the statistics check, then given the real run's output
    # interval back: the benchmark takes no statistics, it must only do the same work per step
    d.update(strain=strain, steady_strain_min=0.2 * strain, output_interval_strain=strain / 50,
             seed=int(d["seed"]) + seed_offset)
    cfg["hss"]["runs"] = [{}]
    cfg["networks"] = {}  # its runs continue runs of hss.runs, which this one-run config has not
    cfg = validate_config(cfg)
    cfg["hss"]["defaults"]["output_interval_strain"] = min(real_interval, strain / 2)
    return cfg


def run_case(config: dict, engine: str, rolling_model: str, ranks: int, threads: int, workdir: Path,
             sliding: float = 0.25, rolling: float = 0.2, restart_every: int | None = None) -> dict:
    run = dict(resolve_hss_run(config, 0), engine=engine, rolling_model=rolling_model,
               sliding_friction=sliding, rolling_friction=rolling if rolling_model != "none" else 0.0)
    workdir.mkdir(parents=True, exist_ok=True)
    text, setup = render_hss_input(config, run, workdir.resolve(), restart_every=restart_every)
    (workdir / "in.lammps").write_text(text)
    res = run_lammps(workdir / "in.lammps", workdir / "log.lammps", ranks=ranks, omp_threads=threads,
                     label=f"bench {engine}-{rolling_model} {ranks}x{threads}")
    row = {
        "engine": engine, "rolling_model": rolling_model, "mu": run["sliding_friction"], "mu_r": run["rolling_friction"],
        "mpi_ranks": ranks, "omp_threads": threads, "particles": run["particles"], "seed": run["seed"],
        "status": res.status, "shear_steps": setup.shear_steps, "shear_loop_time_s": res.last_loop_time,
        "atom_steps_per_s": res.last_loop_atom_steps / res.last_loop_time if res.last_loop_time > 0 else float("nan"),
        "pair_fraction": res.pair_fraction, "wall_time_s": res.wall_time, "cpu_time_s": res.cpu_time,
        # what the rest of the machine did meanwhile (shearcal.core.host_load): the rates' quietness
        "others_cpu_share": res.others_cpu_share, "steal_share": res.steal_share,
    }
    row.update({f"{name.lower()}_s": res.sections.get(name, float("nan")) for name in SECTIONS})
    return row


def real_restart_interval(config: dict) -> int:
    """Restart cadence (steps) of the full-length run the benchmark shortens (the HSS defaults)."""
    cfg = copy.deepcopy(config)
    cfg["hss"]["runs"] = [{}]
    cfg["networks"] = {}
    cfg = validate_config(cfg)
    return restart_interval(hss_setup(cfg, resolve_hss_run(cfg, 0)))


def scratch_dir(out_csv: Path) -> Path:
    """The benchmark's LAMMPS work directories: a hidden folder beside its output CSV.

    Not a system temporary directory: a killed job (SIGKILL, a node lost) cannot clean up, and
    its leftovers would pile up in /tmp; here they stay with the job's outputs and the next
    attempt clears them.
    """
    out_csv = Path(out_csv)
    return out_csv.parent / f".{out_csv.name}.scratch"


def run_benchmarks(config: dict, out_csv: Path, cases=DEFAULT_CASES, strain: float | None = None,
                   repeats: int | None = None, out_md: Path | None = None) -> list[dict]:
    bench = config.get("benchmark", {})
    strain = float(bench.get("strain", 0.05) if strain is None else strain)
    repeats = int(bench.get("repeats", 1) if repeats is None else repeats)
    restart_every = real_restart_interval(config)
    rows = []
    scratch = scratch_dir(out_csv)
    shutil.rmtree(scratch, ignore_errors=True)  # a killed attempt's work directories
    scratch.mkdir(parents=True)
    try:
        for r in range(repeats):
            cfg = benchmark_config(config, strain, seed_offset=r)
            for engine, model, ranks, threads in cases:
                row = run_case(cfg, engine, model, ranks, threads,
                               scratch / f"{r}-{engine}-{model}-{ranks}x{threads}", restart_every=restart_every)
                rows.append(dict(repeat=r, **row))
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    atomic.write_csv(out_csv, rows)
    if out_md is not None:
        atomic.write_text(out_md, summary_markdown(rows, strain))
    return rows


def _per_repeat(rows, engine, model, ranks, column="atom_steps_per_s", threads=1) -> dict[int, float]:
    """One column per repeat of one case, from ok runs only (a failed case gives no number)."""
    return {int(r["repeat"]): float(r[column]) for r in rows
            if r["engine"] == engine and r["rolling_model"] == model and int(r["mpi_ranks"]) == ranks
            and int(r["omp_threads"]) == threads and r["status"] == "ok"}


def _ratio(num: dict[int, float], den: dict[int, float]) -> np.ndarray:
    """Ratios paired by repeat (same seed, same packing)."""
    return np.array([num[k] / den[k] for k in sorted(num.keys() & den.keys())])


def _fmt(values: np.ndarray, digits: int = 2) -> str:
    if values.size == 0:
        return "n/a"
    med = float(np.median(values))
    if values.size == 1:
        return f"{med:.{digits}f}"
    return f"{med:.{digits}f} ({values.min():.{digits}f} to {values.max():.{digits}f})"


def summary_rows(rows: list[dict]) -> list[dict]:
    """Per plugin law: rates, speed-up over the nearest native law, 2-rank scaling of both."""
    out = []
    for model, native_model in NATIVE_EQUIVALENT.items():
        p1, p2 = _per_repeat(rows, "plugin", model, 1), _per_repeat(rows, "plugin", model, 2)
        n1, n2 = _per_repeat(rows, "native", native_model, 1), _per_repeat(rows, "native", native_model, 2)
        if not (p1 or n1):
            continue
        out.append({
            "plugin_law": model, "native_law": native_model, "repeats": len(_ratio(p1, n1)),
            "plugin_1rank": np.array(list(p1.values())) / 1e6, "native_1rank": np.array(list(n1.values())) / 1e6,
            "speedup_1rank": _ratio(p1, n1), "speedup_2rank": _ratio(p2, n2),
            "scaling_plugin": _ratio(p2, p1), "scaling_native": _ratio(n2, n1),
            # the force loop alone (the part the engine is): 1-rank seconds over 2-rank seconds
            "pair_scaling_plugin": _ratio(_per_repeat(rows, "plugin", model, 1, "pair_s"),
                                          _per_repeat(rows, "plugin", model, 2, "pair_s")),
            "pair_scaling_native": _ratio(_per_repeat(rows, "native", native_model, 1, "pair_s"),
                                          _per_repeat(rows, "native", native_model, 2, "pair_s")),
            "scaling_difference": _ratio(p2, p1) - _ratio(n2, n1) if p1.keys() == n1.keys() == p2.keys() == n2.keys()
            else np.array([]),
        })
    return out


# A benchmark is quiet when nothing else took more than this share of the machine's CPU during
# any case, and repeats of a case (new packings) agree within this range over median. On the
# 2-core reference machine a quiet benchmark's repeats span 4.9 % at most (docs/measured/
# default_engines.csv); one beside a drifting host spanned 47 % (stop 22's closing note).
QUIET_OTHERS_SHARE = 0.05
QUIET_REPEAT_RANGE = 0.10


def quietness(rows: list[dict]) -> dict:
    """The largest other-process share, steal share and repeat range (range / median of a case's
    ok rates) of a benchmark, with the reasons it is not quotable (empty when it is)."""
    ok = [r for r in rows if r["status"] == "ok"]
    share = lambda key: max((float(r[key]) for r in ok if np.isfinite(float(r.get(key, np.nan)))),  # noqa: E731
                            default=float("nan"))
    ranges = {}
    for key in sorted({(r["engine"], r["rolling_model"], int(r["mpi_ranks"]), int(r["omp_threads"])) for r in ok}):
        rates = np.array([float(r["atom_steps_per_s"]) for r in ok
                          if (r["engine"], r["rolling_model"], int(r["mpi_ranks"]), int(r["omp_threads"])) == key])
        if rates.size > 1:
            ranges[key] = float((rates.max() - rates.min()) / np.median(rates))
    worst = max(ranges, key=ranges.get) if ranges else None
    out = {"others_cpu_share": share("others_cpu_share"), "steal_share": share("steal_share"),
           "repeat_range": ranges[worst] if worst else float("nan"), "widest_case": worst, "reasons": []}
    if out["others_cpu_share"] > QUIET_OTHERS_SHARE:
        out["reasons"].append(f"other processes used up to {out['others_cpu_share']:.0%} of the machine's CPU "
                              f"during a case (> {QUIET_OTHERS_SHARE:.0%})")
    if out["steal_share"] > QUIET_OTHERS_SHARE:
        out["reasons"].append(f"the hypervisor took up to {out['steal_share']:.0%} of the CPU (steal)")
    if out["repeat_range"] > QUIET_REPEAT_RANGE:
        engine, model, ranks, threads = worst
        out["reasons"].append(f"repeats of {engine}-{model} {ranks}x{threads} span {out['repeat_range']:.0%} of "
                              f"their median (> {QUIET_REPEAT_RANGE:.0%}): the machine's speed drifted")
    return out


def _quietness_line(rows: list[dict]) -> str:
    q = quietness(rows)
    load = (f"other processes' CPU at most {q['others_cpu_share']:.1%} of the machine during a case, steal "
            f"{q['steal_share']:.1%}" if np.isfinite(q["others_cpu_share"])
            else "the machine's load not measured (no /proc/stat, or ranks started by a cluster launcher)")
    spread = (f"repeats of a case within {q['repeat_range']:.1%} of their median" if np.isfinite(q["repeat_range"])
              else "one repeat per case (no spread to judge)")
    numbers = f"{load}, {spread}"
    if q["reasons"]:
        return f"**Machine: not quiet; do not quote these rates.** {'; '.join(q['reasons'])}. ({numbers}.)"
    return f"**Machine: quiet** ({numbers})."


def summary_markdown(rows: list[dict], strain: float) -> str:
    lines = [
        f"# Engine benchmark: HSS shear stage ({strain:g} strain, N = {rows[0]['particles']})",
        "",
        "Median (min to max) over repeats; each repeat is a new packing (seed), and ratios pair runs "
        "of the same seed. Rates in 1e6 atom-steps/s of the shear loop.",
        "",
        _quietness_line(rows),
        "",
        "| plugin law | native law | repeats | plugin, 1 rank | native, 1 rank | speed-up, 1 rank | "
        "speed-up, 2 ranks | 2-rank scaling, plugin | 2-rank scaling, native | plugin - native scaling | "
        "Pair scaling, plugin | Pair scaling, native |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for s in summary_rows(rows):
        lines.append(
            f"| {s['plugin_law']} | {s['native_law']} | {s['repeats']} | {_fmt(s['plugin_1rank'])} | "
            f"{_fmt(s['native_1rank'])} | {_fmt(s['speedup_1rank'])} | {_fmt(s['speedup_2rank'])} | "
            f"{_fmt(s['scaling_plugin'], 3)} | {_fmt(s['scaling_native'], 3)} | {_fmt(s['scaling_difference'], 3)} | "
            f"{_fmt(s['pair_scaling_plugin'], 3)} | {_fmt(s['pair_scaling_native'], 3)} |")
    failed = [r for r in rows if r["status"] != "ok"]
    lines += ["", "Seconds per section of the shear loop (mean over ranks; median over repeats):", "",
              "| engine | law | ranks x threads | " + " | ".join(SECTIONS) + " | loop |",
              "|---|---|---|" + "---|" * (len(SECTIONS) + 1)]
    keys = sorted({(r["engine"], r["rolling_model"], int(r["mpi_ranks"]), int(r["omp_threads"])) for r in rows})
    for engine, model, ranks, threads in keys:
        sel = [r for r in rows if (r["engine"], r["rolling_model"], int(r["mpi_ranks"]), int(r["omp_threads"]))
               == (engine, model, ranks, threads) and r["status"] == "ok"]
        if not sel:
            continue
        cells = [f"{np.median([float(r[f'{n.lower()}_s']) for r in sel]):.3f}" for n in SECTIONS]
        loop = np.median([float(r["shear_loop_time_s"]) for r in sel])
        lines.append(f"| {engine} | {model} | {ranks} x {threads} | " + " | ".join(cells) + f" | {loop:.3f} |")
    if failed:
        lines += ["", "Failed cases (no number taken from them): "
                  + ", ".join(f"{r['engine']}-{r['rolling_model']} {r['mpi_ranks']}x{r['omp_threads']} "
                              f"repeat {r['repeat']}: {r['status']}" for r in failed)]
    return "\n".join(lines) + "\n"
