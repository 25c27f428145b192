"""What would tighten the calibrated mu_r most (issue 27.7), read off its uncertainty budget.

The budget's sources (shearcal.calibration.inversion.calibrate: the experiment's +-, the
emulator, the numerics' bias bound, the sliding test along the valley) are added in quadrature,
the numerics' bound taken at face value as an SD. For each source: the combined SD with that
source halved, and what halving it takes.
"""

from __future__ import annotations

import math

# what halving each source takes (the SD of a mean falls with the square root of its repeats)
ACTIONS = {
    "experiment": "4x the FT4 repeats behind mu*_exp's +- (or a measurement with half its spread)",
    "simulation": "more design runs or longer runs (calibration.max_runs, target_sd_mu_r)",
    "numerics": "numerics with half the predicted bias (the convergence stage's trade, docs/measured/*_trade.csv)",
    "sliding_test": "a sliding test with half its SD, or a second measurement that pins mu (sheared_solid_fraction)",
}


def tightening(budget: dict[str, float]) -> list[dict]:
    """One row per finite source, largest gain first: its SD, the combined SD with it halved."""
    finite = {k: float(v) for k, v in budget.items() if v is not None and math.isfinite(float(v))}
    total = math.sqrt(sum(v**2 for v in finite.values()))
    rows = [{"source": k, "sd": v, "combined": total, "combined_halved": math.sqrt(max(total**2 - 0.75 * v**2, 0.0)),
             "action": ACTIONS.get(k, "")} for k, v in finite.items()]
    return sorted(rows, key=lambda r: r["combined_halved"])


def tightening_line(budget: dict[str, float]) -> str:
    """calibration.md's line: the source whose halving tightens mu_r most, and the next one."""
    rows = tightening(budget)
    if not rows:
        return "What would tighten this most: no finite source in the budget."
    best = rows[0]
    text = (f"What would tighten this most: the {best['source'].replace('_', ' ')} (SD {best['sd']:.4f} of a combined "
            f"{best['combined']:.4f}, in quadrature with the numerics' bound as an SD). Halving it, by "
            f"{best['action']}, takes the combined SD to {best['combined_halved']:.4f}")
    if len(rows) > 1:
        nxt = rows[1]
        text += f"; halving the {nxt['source'].replace('_', ' ')} instead, to {nxt['combined_halved']:.4f}"
    return text + "."
