"""No hand-typed numbers (issue 29.4): a number that README.md or docs/*.md quotes from a run
must equal its source in docs/measured/ (the default profile's snapshots, and timings.md for the
wall times measured from the shell).

Each quote is one entry of QUOTES: the prose's pattern and the source's, with the same named
groups; the text of both is read with whitespace runs collapsed (so a quote may wrap). The prose
marks each source it quotes with ``<!-- checked: docs/measured/<file> -->``; a marker without an
entry here, or an entry whose marker is gone, fails too, so the two stay tied.
"""

from __future__ import annotations

import re

import pytest

from conftest import REPO

NUM, TIME = r"[\d.]+", r"\d+ min \d+ s"
CAL, COST, TIMINGS = "docs/measured/default_calibration.md", "docs/measured/default_cost.md", "docs/measured/timings.md"


def _cost_row(stage: str, group: str) -> str:
    """A cost-ledger row's 'wall without pauses' column (the fifth) as ``group``."""
    return rf"\| {re.escape(stage)} \| \d+ / \d+ \| {NUM} \| {NUM} \| (?P<{group}>{NUM}) \("


# (doc, prose pattern, source, source pattern): the named groups must read the same
QUOTES = [
    # the SE check: replicas against the stated SE before the fix
    ("README.md", rf"the replicas scattered (?P<ratio>{NUM})x the earlier 16-block estimate of tau/sigma_zz",
     "docs/measured/default_replicas.md", rf"Stated SE \(tau/sigma_zz\): optimistic: the replicas scatter "
                                         rf"(?P<ratio>{NUM})x the stated SE"),
    # calibration: the design and the result (the snapshot of the complete default `all`)
    ("README.md", rf"design of (?P<it>\d+) iterations, (?P<runs>\d+) runs \(stopped at the run budget; simulation SD of "
                  rf"mu_r (?P<sd>{NUM})\)",
     CAL, rf"Design: (?P<it>\d+) iterations, (?P<runs>\d+) runs; stopped: run budget reached \(\d+ >= max_runs \d+\); "
          rf"simulation SD of mu_r (?P<sd>{NUM})"),
    ("README.md", rf"mu_r = (?P<mu_r>{NUM}) \+- (?P<pm>{NUM}) \(68%\) at mu = (?P<mu>{NUM}) \(tau/sigma_zz; "
                  rf"(?P<tau_p>{NUM}) with tau/P\)",
     CAL, rf"\*\*mu_r = (?P<mu_r>{NUM}) \+- (?P<pm>{NUM})\*\* \(68%;.*?\) at the sliding test's mu = (?P<mu>{NUM}),"
          rf".*?with tau_xz / P \(eq 28\) the calibrated mu_r would be (?P<tau_p>{NUM})"),
    # cost: the complete default `all`, its budget line and its largest stages
    ("README.md", rf"\((?P<jobs>\d+) LAMMPS jobs, run .*?\*\*(?P<wall>{NUM}) h without pauses\*\* \((?P<measured>{NUM}) h "
                  rf"as measured, (?P<paused>\d+) jobs paused\) and (?P<cpu>{NUM}) CPU-h, so \*\*(?P<verdict>over|within) "
                  rf"the (?P<budget>{NUM}) h budget",
     COST, rf"took (?P<wall>{NUM}) h of wall time without pauses \((?P<measured>{NUM}) h as measured, (?P<paused>\d+) jobs "
           rf"paused; (?P<cpu>{NUM}) CPU-h\) against its budget of (?P<budget>{NUM}) h .*?\*\*(?P<verdict>over|within)"
           rf"\*\*.*?\| \*\*total\*\* \| (?P<jobs>\d+) / \d+ \|"),
    ("README.md", rf"The largest stages: `hss.runs` (?P<hss>{NUM}) h .*?Table 7's (?P<t7_runs>\d+) runs (?P<t7>{NUM}) h, the "
                  rf"checkpointed calibration design, E report and recommended-settings check (?P<checkpointed>{NUM}) h, "
                  rf"the sweep (?P<sweep>{NUM}) h",
     COST, _cost_row("HSS runs (hss.runs)", "hss") + r".*?"
           + rf"\| study table7_rolling_models \| (?P<t7_runs>\d+) / \d+ \| {NUM} \| {NUM} \| (?P<t7>{NUM}) \(.*?"
           + _cost_row("sweep", "sweep") + r".*?"
           + rf"\| HSS runs of checkpointed stages [^|]*\| \d+ / \d+ \| {NUM} \| {NUM} \| (?P<checkpointed>{NUM}) \("),
    # smoke DAG: the profile table and the cost section (measured from the shell: timings.md)
    ("README.md", rf"the whole DAG \((?P<jobs>\d+) jobs\) in (?P<wall>{TIME}) on 2 cores, (?P<cpu>{NUM}) CPU-minutes",
     TIMINGS, rf"\| smoke DAG: jobs \| (?P<jobs>\d+) \|.*?\| smoke DAG: wall \| (?P<wall>{TIME}) \|"
              rf".*?\| smoke DAG: CPU \| (?P<cpu>{NUM}) CPU-minutes \|"),
    ("README.md", rf"The smoke DAG \(`snakemake --cores 2 all --configfile config/smoke.yaml`, (?P<jobs>\d+) jobs, .*?\): "
                  rf"(?P<wall>{TIME}) wall, (?P<cpu>{NUM}) CPU-minutes",
     TIMINGS, rf"\| smoke DAG: jobs \| (?P<jobs>\d+) \|.*?\| smoke DAG: wall \| (?P<wall>{TIME}) \|"
              rf".*?\| smoke DAG: CPU \| (?P<cpu>{NUM}) CPU-minutes \|"),
    # the standalone calibrate and sweep (timings.md)
    ("README.md", rf"at commit (?P<commit>[0-9a-f]{{7,}}) \(then (?P<it>\d+) iterations, (?P<runs>\d+) runs;.*?"
                  rf"\*\*(?P<design>{TIME})\*\* for the design and the calibration, \*\*(?P<all>{TIME})\*\* "
                  rf"\((?P<cpu>{NUM}) CPU-hours\) with the E report",
     TIMINGS, rf"calibrate`, .*?commit (?P<commit>[0-9a-f]{{7,}}), .*?\| standalone calibrate: design \| (?P<it>\d+) "
              rf"iterations, (?P<runs>\d+) runs .*?design and calibration wall \| (?P<design>{TIME}) \|"
              rf".*?with the E report, wall \| (?P<all>{TIME}) \|.*?with the E report, CPU \| (?P<cpu>{NUM}) CPU-hours"),
    ("README.md", rf"`snakemake --cores 2 sweep` \(the 5 x 6 grid on the same numerics; alone, [\d-]+, "
                  rf"`docs/measured/timings.md`\): (?P<wall>{TIME}), (?P<cpu>{NUM}) CPU-hours",
     TIMINGS, rf"\| standalone sweep: wall \| (?P<wall>{TIME}) \|.*?\| standalone sweep: CPU \| (?P<cpu>{NUM}) CPU-hours"),
]

MARKER = re.compile(r"<!-- checked: (docs/measured/[^ ]+) -->")


def _text(rel: str) -> str:
    return " ".join((REPO / rel).read_text().split())


def _docs() -> list[str]:
    """README.md and docs/*.md outside docs/measured/."""
    return ["README.md"] + sorted(str(p.relative_to(REPO)) for p in (REPO / "docs").glob("*.md"))


def _read(pattern: str, text: str, where: str) -> dict[str, str]:
    found = list(re.finditer(pattern, text, flags=re.DOTALL))
    assert found, f"{where}: no text matches {pattern!r} (reworded? update QUOTES in this test)"
    values = [m.groupdict() for m in found]
    assert all(v == values[0] for v in values), f"{where}: {pattern!r} reads differently in two places: {values}"
    return values[0]


def _same(a: str, b: str) -> bool:
    try:
        return float(a) == float(b)
    except ValueError:
        return a == b


@pytest.mark.parametrize("doc, prose, source, pattern", QUOTES, ids=[f"{d}<-{s.split('/')[-1]}:{k}"
                                                                      for k, (d, _, s, _) in enumerate(QUOTES)])
def test_a_quoted_number_is_its_sources(doc, prose, source, pattern):
    quoted = _read(prose, _text(doc), doc)
    measured = _read(pattern, _text(source), source)
    assert quoted.keys() == measured.keys()
    drift = {k: (quoted[k], measured[k]) for k in quoted if not _same(quoted[k], measured[k])}
    assert not drift, f"{doc} quotes {source} wrong (quoted, source): {drift}"


def test_the_budget_margin_is_the_ledgers():
    """'over the 8 h budget by 0.01 h': the margin is the ledger's wall less its budget."""
    m = re.search(rf"\*\*(?P<wall>{NUM}) h without pauses\*\*.*?the (?P<budget>{NUM}) h budget by (?P<by>{NUM}) h",
                  _text("README.md"))
    assert m, "README.md: the complete default `all`'s budget margin not found"
    assert float(m["by"]) == pytest.approx(abs(float(m["wall"]) - float(m["budget"])), abs=0.005)


def test_every_marker_has_its_check_and_every_check_its_marker():
    checked = {(doc, source) for doc, _, source, _ in QUOTES}
    marked = {(doc, source) for doc in _docs() for source in MARKER.findall((REPO / doc).read_text())}
    assert marked - checked == set(), f"marked as checked, but no entry in QUOTES: {sorted(marked - checked)}"
    assert checked - marked == set(), f"checked here, but the prose lost its marker: {sorted(checked - marked)}"
    for _, source in marked:
        assert (REPO / source).is_file(), source


def test_the_papers_authors_are_its_own():
    """data/experimental/README.md cites the paper by its authors (the paper's first page)."""
    text = _text("data/experimental/README.md")
    assert "Angus, Ait Ali Yahia, Maione, Khala, Hare, Ozel and Ocone (2020)" in text
