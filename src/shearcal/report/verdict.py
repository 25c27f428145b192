"""One table cell of the reproduction report: our value beside the paper's, its z-score and a
plain verdict.

* ``within`` / ``outside``: with the paper's +- (its spread over the averaging window),
  |ours - paper| <= sigma x (+-); without one (Table 7 gives none), |ours - paper| <= 2 SE_ours;
* ``not run``: we have no number (the stage or the run is not in this profile);
* ``failed``: the run exists but is not ``ok`` (its numbers are NaN by design);
* ``no paper value``: the paper has no number for this cell.

z = (ours - paper) / sqrt(SE_ours^2 + pm_paper^2) in every case where both numbers exist.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

NOT_RUN = "not run"
FAILED = "failed"
WITHIN = "within"
OUTSIDE = "outside"
NO_PAPER = "no paper value"
NO_SE_FACTOR = 2.0  # without the paper's +-: within 2 of our standard errors


def _finite(x) -> bool:
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


@dataclass(frozen=True)
class Cell:
    ours: float
    ours_se: float
    paper: float
    paper_pm: float
    z: float
    verdict: str
    rule: str  # how the verdict was reached, in words


def verdict(ours, ours_se, paper, paper_pm, sigma: float = 1.0, status: str = "ok") -> Cell:
    """The cell's z-score and verdict from its four numbers (NaN/None: missing)."""
    nan = float("nan")
    ours = float(ours) if _finite(ours) else nan
    se = float(ours_se) if _finite(ours_se) else nan
    p = float(paper) if _finite(paper) else nan
    pm = float(paper_pm) if _finite(paper_pm) else nan
    if status not in ("ok", NOT_RUN) and not math.isfinite(ours):
        return Cell(ours, se, p, pm, nan, FAILED, f"run status {status}")
    if not math.isfinite(ours):
        return Cell(ours, se, p, pm, nan, NOT_RUN, "no result in this profile")
    if not math.isfinite(p):
        return Cell(ours, se, p, pm, nan, NO_PAPER, "the paper gives no value")
    diff = ours - p
    if math.isfinite(pm) and pm > 0:
        z = diff / math.sqrt((se if math.isfinite(se) else 0.0) ** 2 + pm**2)
        ok = abs(diff) <= sigma * pm
        return Cell(ours, se, p, pm, z, WITHIN if ok else OUTSIDE, f"|ours - paper| {'<=' if ok else '>'} {sigma:g} x paper +-")
    if not (math.isfinite(se) and se > 0):
        return Cell(ours, se, p, pm, nan, OUTSIDE if diff != 0 else WITHIN, "neither +- nor SE: exact comparison")
    z = diff / se
    ok = abs(diff) <= NO_SE_FACTOR * se
    return Cell(ours, se, p, pm, z, WITHIN if ok else OUTSIDE,
                f"no paper +-: |ours - paper| {'<=' if ok else '>'} {NO_SE_FACTOR:g} SE")
