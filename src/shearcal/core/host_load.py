"""How busy the machine was beside a timed job: other processes' CPU and the hypervisor's steal.

A timing is quotable only from a quiet machine. The machine's CPU counters (Linux /proc/stat)
less the job's own CPU time (rusage) give what everything else used while the job ran, so a
benchmark can say by itself that it was not alone, instead of relying on whoever started it.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

PROC_STAT = Path("/proc/stat")


@dataclass(frozen=True)
class CpuCounters:
    busy_s: float  # user + nice + system + irq + softirq, summed over CPUs
    steal_s: float  # time the hypervisor gave this machine's CPUs to others


def read_counters(stat_text: str | None = None) -> CpuCounters | None:
    """The aggregate ``cpu`` line of /proc/stat in seconds; None where there is none (not Linux)."""
    if stat_text is None:
        try:
            stat_text = PROC_STAT.read_text()
        except OSError:
            return None
    for line in stat_text.splitlines():
        fields = line.split()
        if fields and fields[0] == "cpu":
            ticks = [float(x) for x in fields[1:]]
            ticks += [0.0] * (8 - len(ticks))
            user, nice, system, _idle, _iowait, irq, softirq, steal = ticks[:8]
            hz = float(os.sysconf("SC_CLK_TCK"))
            return CpuCounters(busy_s=(user + nice + system + irq + softirq) / hz, steal_s=steal / hz)
    return None


def others_share(before: CpuCounters | None, after: CpuCounters | None, own_cpu_s: float, wall_s: float,
                 cpus: int | None = None) -> tuple[float, float]:
    """(other processes' CPU, steal) as fractions of the machine's CPU capacity over ``wall_s``.

    NaN when the counters are unavailable. Clipped at 0: the job's rusage and the machine's
    counters tick at different granularity, so a quiet machine can read a hair below zero.
    """
    if before is None or after is None or not wall_s > 0:
        return float("nan"), float("nan")
    capacity = wall_s * (cpus or os.cpu_count() or 1)
    others = (after.busy_s - before.busy_s - own_cpu_s) / capacity
    steal = (after.steal_s - before.steal_s) / capacity
    return max(others, 0.0), max(steal, 0.0)
