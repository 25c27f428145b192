"""The reproduction report (rule ``report``): the paper's Tables 3-8 and Figs. 7-13 beside ours.

Everything is read from the pipeline's own outputs, given as ``inputs`` (name -> path; the
rule's declared inputs). Which items are run follows from the ``plan`` (the config, via
:func:`shearcal.workflow_support.report_plan`): an item whose stage is not in this profile's DAG
reads "not run", never missing. A later stage only drops its files at the agreed paths
(docs/architecture.md, "Report contract") and names them in the plan.
"""

from __future__ import annotations

import csv
import math
import shutil
from pathlib import Path

import numpy as np
import xarray as xr

from shearcal.core import atomic
from shearcal.core.config import read_yaml
from shearcal.report.verdict import DISAGREES, JUDGED, NOT_RUN, OBSERVABLES, Cell, Rule, rule_from_config, verdict

TABLES = {
    3: "Table 3: bulk friction against shear rate (N = 6000, E = 0.025 GPa, (mu, mu_r) = (0.25, 0))",
    4: "Table 4: particle number (E = 0.025 GPa, gamma_dot = 0.0252 1/s, (0.25, 0))",
    5: "Table 5: Young's modulus (N = 4000, gamma_dot = 0.0252 1/s, (0.25, 0))",
    6: "Table 6: bulk friction, HSS against the shear-cell (SC) simulations",
    7: "Table 7: HSS mu* by rolling model",
    8: "Table 8: FT4 simulations with wall friction mu_w, (mu, mu_r) = (0.45, 0.15)",
}
FIGURES = {
    7: ("Fig. 7: mu* against mu for each mu_r (HSS, EPSD), with mu*_exp and mu_exp", "sweep"),
    8: ("Fig. 8: polar PDFs of branch-vector angles, xz plane, strong and weak networks (HSS)", "networks"),
    9: ("Fig. 9: contact-force PDF |F|/<F> on logarithmic bins, HSS (and the shear cell's shear zone)", "networks"),
    10: ("Fig. 10: polar branch-vector PDFs on the theta-z, theta-rho, rho-z planes (shear cell)", "ft4"),
    11: ("Fig. 11: local friction against rho* = rho/R_e (shear cell)", "ft4"),
    12: ("Fig. 12: local contact number and <U_theta>/(Omega R_c) against rho* (shear cell)", "ft4"),
    13: ("Fig. 13: <sigma_zz>/sigma_zz(base) against rho* for mu_w = 0.10, 0.15, 0.20", "wall_friction"),
}
STAGE_OF_TABLE = {3: "studies", 4: "studies", 5: "studies", 6: "hss", 7: "studies", 8: "wall_friction"}


def _f(x, fmt: str = ".3f") -> str:
    return format(x, fmt) if isinstance(x, (int, float)) and math.isfinite(x) else ""


def _pm(x, e, fmt: str = ".3f") -> str:
    if not (isinstance(x, (int, float)) and math.isfinite(x)):
        return ""
    return f"{x:{fmt}} +- {e:{fmt}}" if isinstance(e, (int, float)) and math.isfinite(e) else f"{x:{fmt}}"


def _num(row: dict, key: str) -> float:
    try:
        return float(row.get(key, "nan") or "nan")
    except (TypeError, ValueError):
        return float("nan")


def _read_csv(path) -> list[dict]:
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


class Table:
    """One report table: header, rows of strings, and the cells that carry verdicts (only those
    count; a column marked 'not judged' is shown and never enters ``cells``)."""

    def __init__(self, number: int, header: list[str], status: str = "run", note: str = ""):
        self.number, self.header, self.status, self.note = number, header, status, note
        self.rows: list[list[str]] = []
        self.cells: list[tuple[str, Cell]] = []
        # label -> the measurement that explains a 'disagrees' cell; none yet: "unexplained"
        self.causes: dict[str, str] = {}

    def add(self, row: list[str]) -> None:
        self.rows.append(row)

    def cell(self, label: str, c: Cell) -> list[str]:
        self.cells.append((label, c))
        return [_f(c.z, ".2f"), c.verdict]

    def judged_counts(self) -> dict[str, int]:
        """agrees / tension / disagrees: the cells the rule judged."""
        counts = self.verdict_counts()
        return {v: counts.get(v, 0) for v in JUDGED}

    def biggest(self) -> tuple[str, Cell] | None:
        """The judged cell farthest from the paper (largest |z|), or None."""
        judged = [(lab, c) for lab, c in self.cells if c.verdict in JUDGED and math.isfinite(c.z)]
        return max(judged, key=lambda lc: abs(lc[1].z)) if judged else None

    def cause(self, label: str, c: Cell) -> str:
        """Why a cell disagrees: a measurement the report holds, else 'unexplained' (never guessed)."""
        return self.causes.get(label, "unexplained") if c.verdict == DISAGREES else "-"

    def markdown(self) -> str:
        lines = [f"## {TABLES[self.number]}", ""]
        if self.status != "run":
            lines += [f"**not run**: {self.status}", ""]
        if self.rows:
            lines += ["| " + " | ".join(self.header) + " |", "|" + "---|" * len(self.header)]
            lines += ["| " + " | ".join(r) + " |" for r in self.rows]
        if self.note:
            lines += ["", self.note]
        counts = self.verdict_counts()
        if counts:
            rest = ", ".join(f"{v} {n}" for v, n in sorted(counts.items()) if v not in JUDGED)
            lines += ["", "Verdicts: " + ", ".join(f"{v} {n}" for v, n in self.judged_counts().items())
                      + (f" (not judged: {rest})" if rest else "")]
        return "\n".join(lines) + "\n"

    def verdict_counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for _, c in self.cells:
            out[c.verdict] = out.get(c.verdict, 0) + 1
        return out


MU_NOTE = ("mu* = {judged} judged (tau/P: eq 28, P = Tr(sigma)/3); {other} shown beside, not judged. Paper +-: its "
           "spread over the window; ours: the blocked standard error (SE). Verdicts by the report's one rule "
           "(reproduction.md, top). Our runs are at this profile's numerics (I, N, E as listed), not the paper's.")


def _mu_note(rule: Rule) -> str:
    return MU_NOTE.format(judged=OBSERVABLES[rule.observable], other=OBSERVABLES[rule.other])


def _mu_header(rule: Rule) -> list[str]:
    """The columns of :func:`_mu_cells`: the judged observable, its z and verdict, the other one."""
    return [f"mu* {OBSERVABLES[rule.observable]}", "z", "verdict", f"mu* {OBSERVABLES[rule.other]} (not judged)"]


def _side(c: Cell) -> str:
    """A value shown beside a judged one: the number and its z, no verdict."""
    shown = _pm(c.ours, c.ours_se)
    return f"{shown} (z {c.z:.2f})" if shown and math.isfinite(c.z) else shown


def _study_rows(inputs: dict, table: str, plan: dict) -> list[dict]:
    rows = []
    for study in plan["studies"].get(table, []):
        for r in _read_csv(inputs[f"study_{study}"]):
            r["study"] = study
            rows.append(r)
    return rows


def _mu_cells(t: Table, label: str, r: dict, paper: float, pm: float, rule: Rule,
              pm_source: str = "the paper's +-") -> list[str]:
    """The judged observable (``rule.observable``) with its z and verdict, the other beside it."""
    status = r.get("status", "ok")
    judged, other = (verdict(_num(r, q), _num(r, f"{q}_sem"), paper, pm, rule, status, pm_source)
                     for q in (rule.observable, rule.other))
    return [_pm(judged.ours, judged.ours_se)] + t.cell(label, judged) + [_side(other)]


def table3(paper: dict, inputs: dict, plan: dict, rule: Rule) -> Table:
    t = Table(3, ["paper gamma_dot [1/s]", "paper I (r_p)", "paper mu*", "our run", "I (eq 27, d_p)",
                  "I = gd d sqrt(rho/P)", "gamma_dot [1/s]"] + _mu_header(rule),
              note=_mu_note(rule) + " Rates the paper did not run are set beside its "
                  "quasi-static plateau (the mean of its three rows, all at I <= 9e-6).")
    entries = paper["table3_shear_rate"]
    rows = _study_rows(inputs, "table3_shear_rate", plan)
    if not plan["studies"].get("table3_shear_rate"):
        t.status = "no study with compare_with: table3_shear_rate in this profile"
    for e in entries:
        mine = [r for r in rows if abs(_num(r, "gamma_dot_1_per_s") - e["gamma_dot"]) <= 0.02 * e["gamma_dot"]]
        base = [_f(e["gamma_dot"], ".4g"), _f(e["I"], ".3g"), _pm(e["mu_star"], e["mu_star_pm"])]
        if not mine:
            t.add(base + ["not run at this rate", "", "", ""]
                  + _mu_cells(t, f"gamma_dot {e['gamma_dot']}", {"status": NOT_RUN}, e["mu_star"], e["mu_star_pm"], rule))
        for r in mine:
            t.add(base + [r["run"], _f(_num(r, "I_dp"), ".3g"), _f(_num(r, "I_literature"), ".3g"),
                          _f(_num(r, "gamma_dot_1_per_s"), ".4g")] + _mu_cells(t, r["run"], r, e["mu_star"], e["mu_star_pm"], rule))
    plateau = [r for r in rows if r.get("paper_column") == "quasi-static plateau"]
    for r in plateau:
        t.add(["plateau", "<= 9.12e-6", _pm(_num(r, "paper_mu_star"), _num(r, "paper_mu_star_pm")), r["run"],
               _f(_num(r, "I_dp"), ".3g"), _f(_num(r, "I_literature"), ".3g"), _f(_num(r, "gamma_dot_1_per_s"), ".4g")]
              + _mu_cells(t, r["run"], r, _num(r, "paper_mu_star"), _num(r, "paper_mu_star_pm"), rule))
    return t


def _packing_table(number: int, key: str, paper_key: str, fmt_key, paper: dict, inputs: dict, plan: dict,
                   rule: Rule, match) -> Table:
    table = f"table{number}_" + ("particle_number" if number == 4 else "youngs_modulus")
    t = Table(number, [paper_key, "our run"] + _mu_header(rule)
              + ["paper mu*", "phi", "paper phi", "z", "verdict", "C", "paper C", "z", "verdict"]
              + (["t_bc at 0.0252 1/s [s]", "paper t_bc [s]"] if number == 5 else []),
              note=_mu_note(rule) + " phi and C are compared only at the paper's E (they depend on E).")
    if not plan["studies"].get(table):
        t.status = f"no study with compare_with: {table} in this profile"
    rows = _study_rows(inputs, table, plan)
    for e in paper[table]:
        mine = [r for r in rows if match(r, e)]
        if not mine:
            mine = [{"run": "not run", "status": NOT_RUN}]
        for r in mine:
            status = r.get("status", "ok")
            cells = [fmt_key(e), r["run"]] + _mu_cells(t, f"{r['run']} ({fmt_key(e)})", r, e["mu_star"], e["mu_star_pm"], rule)
            cells += [_pm(e["mu_star"], e["mu_star_pm"])]
            for q, fmt in (("phi", ".4f"), ("C", ".3f")):
                p = _num(r, f"paper_{q}") if status != NOT_RUN else e[q]
                ppm = _num(r, f"paper_{q}_pm") if status != NOT_RUN else e[f"{q}_pm"]
                c = verdict(_num(r, q), _num(r, f"{q}_sem"), p, ppm, rule, status)
                cells += [_pm(c.ours, c.ours_se, fmt), _pm(p, ppm, fmt) or "(other E)"] + t.cell(f"{r['run']} {q}", c)
            if number == 5:
                cells += [_f(_num(r, "t_bc_at_paper_rate_s"), ".3g"), _f(e.get("t_bc", float("nan")), ".3g")]
            t.add(cells)
    # our runs at settings the paper did not run: shown, with no paper value to judge them by
    for r in [r for r in rows if not any(match(r, e) for e in paper[table])]:
        cells = ["(no paper row)", r["run"]] + _mu_cells(t, r["run"], r, None, None, rule) + [""]
        for q, fmt in (("phi", ".4f"), ("C", ".3f")):
            c = verdict(_num(r, q), _num(r, f"{q}_sem"), None, None, rule, r.get("status", "ok"))
            cells += [_pm(c.ours, c.ours_se, fmt), ""] + t.cell(f"{r['run']} {q}", c)
        if number == 5:
            cells += [_f(_num(r, "t_bc_at_paper_rate_s"), ".3g"), ""]
        t.add(cells)
    return t


def table4(paper, inputs, plan, rule: Rule) -> Table:
    return _packing_table(4, "N", "paper N", lambda e: str(e["N"]), paper, inputs, plan, rule,
                          lambda r, e: r.get("N") not in (None, "") and int(float(r["N"])) == e["N"])


def table5(paper, inputs, plan, rule: Rule) -> Table:
    return _packing_table(5, "E", "paper E [GPa]", lambda e: f"{e['E_GPa']:g}", paper, inputs, plan, rule,
                          lambda r, e: abs(_num(r, "E_Pa") - e["E_GPa"] * 1e9) <= 1e-6 * e["E_GPa"] * 1e9)


def _hss_pairs(inputs: dict) -> dict[tuple[float, float], dict]:
    """Our steady mu* per (mu, mu_r) for Table 6: hss.runs first (plugin, the headline numerics),
    then the sweep's grid."""
    out: dict[tuple[float, float], dict] = {}
    if "hss_summary" in inputs:
        with xr.open_dataset(inputs["hss_summary"]) as ds:
            df = ds.to_dataframe().reset_index()
        for r in df.to_dict("records"):
            key = (round(float(r["sliding_friction"]), 6), round(float(r["rolling_friction"]), 6))
            if key in out or (r["rolling_friction"] > 0 and r.get("rolling_model") not in ("epsd", "sds")):
                continue
            out[key] = {"source": f"hss {r['run']}", "status": r["status"], "mu_star": r["mu_star_mean"],
                        "mu_star_sem": r["mu_star_sem"], "mu_star_zz": r.get("mu_star_zz_mean", float("nan")),
                        "mu_star_zz_sem": r.get("mu_star_zz_sem", float("nan"))}
    if "sweep_nc" in inputs:
        with xr.open_dataset(inputs["sweep_nc"]) as ds:
            for mu in ds["mu"].values:
                for mur in ds["mu_r"].values:
                    key = (round(float(mu), 6), round(float(mur), 6))
                    if key in out:
                        continue
                    s = ds.sel(mu=mu, mu_r=mur)
                    out[key] = {"source": "sweep", "status": str(s["status"].values),
                                "mu_star": float(s["mu_star_P_mean"]), "mu_star_sem": float(s["mu_star_P_sem"]),
                                "mu_star_zz": float(s["mu_star_zz_mean"]), "mu_star_zz_sem": float(s["mu_star_zz_sem"])}
    return out


def table6(paper: dict, inputs: dict, plan: dict, rule: Rule) -> Table:
    t = Table(6, ["mu", "mu_r", "paper HSS"] + [f"ours HSS {h}" if h.startswith("mu*") else h for h in _mu_header(rule)]
              + ["source", "paper SC torque", "ours SC torque", "z", "verdict", "paper SC local",
                 "ours SC local", "z", "verdict", "ours SC local at the paper's cell (not judged)"],
              note=_mu_note(rule) + " SC: the FT4 stage's results/<profile>/ft4/table6.nc "
                   "(mu_star_torque, mu_star_local with _sem) on dimension pair: the mean over the pair's bed "
                   "fills (ft4.table_extra_seeds), SE the larger of the runs' own and the fills' scatter. 'At the "
                   "paper's cell': the cell-size study's local mu* (ft4/cell_size/cell_size.nc, the pair's first "
                   "fill, its blocked SE) at the paper's coarse-graining cell, shown beside the paper's SC local "
                   "column with no verdict: that cell resolves this cup less well than ours (the cell-size study).")
    ours = _hss_pairs(inputs)
    sc = None
    if plan.get("ft4") and "ft4_table6" in inputs:
        with xr.open_dataset(inputs["ft4_table6"]) as ds:
            sc = ds.load()
    cells = None
    paper_cell = float(paper.get("ft4_simulations", {}).get("coarse_graining_cell_chosen_dp", float("nan")))
    if sc is not None and "ft4_cell_size" in inputs:
        with xr.open_dataset(inputs["ft4_cell_size"]) as ds:
            cells = ds.load()
    for e in paper["table6_bulk_friction"]:
        key = (round(e["mu"], 6), round(e["mu_r"], 6))
        r = ours.get(key, {"status": NOT_RUN, "source": "not run"})
        row = [f"{e['mu']:.2f}", f"{e['mu_r']:.2f}", _pm(e["hss"], e["hss_pm"])]
        row += _mu_cells(t, f"({e['mu']}, {e['mu_r']}) HSS", r, e["hss"], e["hss_pm"], rule)
        row += [r["source"]]
        for kind in ("torque", "local"):
            p, ppm = e[f"sc_{kind}"], e[f"sc_{kind}_pm"]
            if sc is not None:
                sel = sc.where((abs(sc["mu"] - e["mu"]) < 1e-9) & (abs(sc["mu_r"] - e["mu_r"]) < 1e-9), drop=True)
                val = float(sel[f"mu_star_{kind}"].values[0]) if sel.sizes.get("pair", 0) else float("nan")
                se = float(sel[f"mu_star_{kind}_sem"].values[0]) if sel.sizes.get("pair", 0) else float("nan")
                state = str(sel["status"].values[0]) if sel.sizes.get("pair", 0) else NOT_RUN
                c = verdict(val, se, p, ppm, rule, "ok" if math.isfinite(val) else state)
            else:
                c = verdict(None, None, p, ppm, rule, NOT_RUN)
            row += [_pm(p, ppm), _pm(c.ours, c.ours_se) or "not run"] + t.cell(f"({e['mu']}, {e['mu_r']}) SC {kind}", c)
        row += [_paper_cell_value(cells, e, paper_cell)]
        t.add(row)
    if sc is None:
        t.note += " The FT4 stage is not run in this profile: its columns read 'not run'."
    return t


def _paper_cell_value(cells: xr.Dataset | None, e: dict, size_dp: float) -> str:
    """The local mu* at the paper's cell size for Table 6's pair ``e`` (shown, not judged); or why not."""
    if cells is None:
        return "not run"
    sizes = cells["cell_size_dp"].values
    pair = (abs(cells["mu"] - e["mu"]) < 1e-9) & (abs(cells["mu_r"] - e["mu_r"]) < 1e-9)
    if not pair.any() or not any(abs(sizes - size_dp) < 1e-9):
        return f"no {size_dp:g} d_p cell in the cell-size study" if pair.any() else "not run"
    sel = cells.where(pair, drop=True).sel(cell_size_dp=size_dp, method="nearest").isel(pair=0)
    if str(sel["status"].values) != "ok":
        return str(sel["status"].values)
    return _pm(float(sel["mu_star_local"]), float(sel["mu_star_local_sem"]))


TABLE7_LABELS = {"CDT": "CDT", "EPSD_eta0": "EPSD eta_r = 0", "EPSD_eta0.3": "EPSD eta_r = 0.3", "EPSD2": "EPSD2"}


def table7_borrowed_pm(paper: dict, mu: float, mu_r: float) -> tuple[float, str]:
    """The +- for a Table 7 cell, which has none of its own: the paper's Table 6 HSS +- of the same
    pair if Table 6 has it, else the largest of its HSS +- for runs of the same kind (mu_r = 0, or
    with rolling resistance). Read from the paper's tables, with the rows it came from."""
    rows = paper["table6_bulk_friction"]
    same = [e for e in rows if abs(e["mu"] - mu) < 1e-9 and abs(e["mu_r"] - mu_r) < 1e-9]
    kind = same or [e for e in rows if (e["mu_r"] > 0) == (mu_r > 0)] or rows
    pm = max(e["hss_pm"] for e in kind)
    src = next(e for e in kind if e["hss_pm"] == pm)
    return pm, f"Table 6's HSS +- of ({src['mu']:.2f}, {src['mu_r']:.2f})"


def table7(paper: dict, inputs: dict, plan: dict, rule: Rule) -> Table:
    t7 = paper["table7_rolling_models"]
    cols = t7["columns"]
    header = ["mu", "mu_r", "borrowed +- (Table 6 HSS)"]
    judged, other = OBSERVABLES[rule.observable], OBSERVABLES[rule.other]
    for c in cols:
        header += [f"{TABLE7_LABELS[c]}: paper", f"ours {judged}", "z", "verdict", f"ours {other} (not judged)"]
    pms = sorted({table7_borrowed_pm(paper, e["mu"], e["mu_r"])[0] for e in t7["rows"]})
    t = Table(7, header, note=_mu_note(rule) + " The paper gives no +- in Table 7: each cell's u borrows the +- "
              "its Table 6 gives in the HSS column for the same kind of run (the same pair where Table 6 has it, "
              "else the largest for runs with the same mu_r = 0 or mu_r > 0: "
              + ", ".join(f"{pm:.3f}" for pm in pms) + ", from data/reference/angus2020_tables.yaml), shown per row. "
              "Sources: studies with compare_with: table7_rolling_models; the EPSD eta_r = 0.3 column also from the "
              "sweep where a study has no run.")
    rows = _study_rows(inputs, "table7_rolling_models", plan)
    sweep = _hss_pairs({"sweep_nc": inputs["sweep_nc"]}) if "sweep_nc" in inputs else {}
    if not rows and not sweep:
        t.status = "no study with compare_with: table7_rolling_models and no sweep in this profile"
    for e in t7["rows"]:
        pm, pm_source = table7_borrowed_pm(paper, e["mu"], e["mu_r"])
        row = [f"{e['mu']:.2f}", f"{e['mu_r']:.2f}", f"{pm:.3f}"]
        for col, value in zip(cols, e["values"]):
            mine = [r for r in rows if abs(_num(r, "mu") - e["mu"]) < 1e-9 and abs(_num(r, "mu_r") - e["mu_r"]) < 1e-9
                    and r.get("paper_column") in (col, "all models (mu_r = 0)")]
            r = mine[0] if mine else None
            if r is None and col == "EPSD_eta0.3" and (round(e["mu"], 6), round(e["mu_r"], 6)) in sweep:
                r = sweep[(round(e["mu"], 6), round(e["mu_r"], 6))]
            r = r or {"status": NOT_RUN}
            cells = _mu_cells(t, f"({e['mu']}, {e['mu_r']}) {TABLE7_LABELS[col]}", r, value, pm, rule,
                              f"borrowed +- ({pm_source})")
            row += [f"{value:.3f}", cells[0] or "-", cells[1], cells[2], cells[3] or "-"]
        t.add(row)
    return t


def table8(paper: dict, inputs: dict, plan: dict, rule: Rule) -> Table:
    t = Table(8, ["mu_w", "paper mu*", "ours mu*", "z", "verdict", "ours at the paper's cell (not judged)", "note"],
              note="Ours: the wall-friction stage's results/<profile>/wall_friction/table8.nc (mu_star, mu_star_sem, "
                   "status on dimension mu_w). 'At the paper's cell': the same runs' local method re-read with the "
                   "paper's coarse-graining cell (mu_star_local_paper_cell), shown with no verdict: that cell size "
                   "resolves this cup less well than ours (the FT4 cell-size study). Verdicts by the report's one "
                   "rule (reproduction.md, top).")
    ds = None
    if plan.get("wall_friction") and "wall_table8" in inputs:
        with xr.open_dataset(inputs["wall_table8"]) as src:
            ds = src.load()
    else:
        t.status = "the wall-friction stage is not in this profile (no wall_friction section in its config)"
    for e in paper["table8_wall_friction"]:
        val = se = cell_val = cell_se = float("nan")
        status = NOT_RUN
        if ds is not None:
            sel = ds.where(abs(ds["mu_w"] - e["mu_w"]) < 1e-9, drop=True)
            if sel.sizes.get("mu_w", 0):
                val, se = float(sel["mu_star"].values[0]), float(sel["mu_star_sem"].values[0])
                status = str(sel["status"].values[0]) if "status" in sel else "ok"
                if "mu_star_local_paper_cell" in sel:
                    at = sel.sel(loading=ds.attrs.get("mu_star_loading", "paper"))
                    cell_val = float(at["mu_star_local_paper_cell"].values[0])
                    cell_se = float(at["mu_star_local_paper_cell_sem"].values[0])
        c = verdict(val, se, e.get("mu_star"), e.get("mu_star_pm"), rule, status)
        row = [f"{e['mu_w']:.2f}", _pm(e.get("mu_star") if e.get("mu_star") is not None else float("nan"),
                                       e.get("mu_star_pm", float("nan"))) or "failed in the paper",
               # a run that did not shear shows its state by name (rigid_rotation, head_slip), never a number
               _pm(c.ours, c.ours_se) or (status if status not in ("ok", NOT_RUN) else c.verdict)]
        row += t.cell(f"mu_w {e['mu_w']}", c)
        row += [_pm(cell_val, cell_se) if status == "ok" and math.isfinite(cell_val) else "-"]
        t.add(row + [e.get("note", "")])
    # our mu_w values the paper did not run: shown too, so a study that ran never reads "not run"
    if ds is not None:
        paper_mu_w = [e["mu_w"] for e in paper["table8_wall_friction"]]
        for k in range(ds.sizes.get("mu_w", 0)):
            mu_w = float(ds["mu_w"].values[k])
            if any(abs(mu_w - p) < 1e-9 for p in paper_mu_w):
                continue
            status = str(ds["status"].values[k]) if "status" in ds else "ok"
            c = verdict(float(ds["mu_star"].values[k]), float(ds["mu_star_sem"].values[k]), None, None, rule, status)
            t.add([f"{mu_w:.2f}", "no paper row",
                   _pm(c.ours, c.ours_se) or (status if status not in ("ok", NOT_RUN) else c.verdict)]
                  + t.cell(f"mu_w {mu_w}", c) + ["-", ""])
    return t


# ---- figures ----------------------------------------------------------------------------------


def _placeholder(path: Path, title: str, reason: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3.5, 1.6))
    ax.axis("off")
    ax.text(0.5, 0.62, title.split(":")[0] + ": not run", ha="center", va="center", fontsize=11, weight="bold")
    ax.text(0.5, 0.28, reason, ha="center", va="center", fontsize=7, wrap=True)
    atomic.save_figure(fig, path)


def figure9(networks_nc, table6_nc, out: Path) -> set[str]:
    """Fig. 9: the contact-force PDF of the HSS runs (networks.nc, solid) and of the cell's shear
    zone (table6.nc's first fills, dashed), both on the ``networks`` config's bins. Returns the
    halves drawn ({"hss", "cell"})."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(3.5, 2.8))
    drawn, colours = set(), {}
    sources = [("hss", networks_nc, "run", "force_bin", "force_pdf", "-", "HSS"),
               ("cell", table6_nc, "pair", "cell_force_bin", "cell_force_pdf", "--", "cell")]
    for half, path, dim, xvar, yvar, style, label in sources:
        if not path:
            continue
        with xr.open_dataset(path) as ds:
            ds = ds.load()
        if yvar not in ds:
            continue
        for k in range(ds.sizes[dim]):
            y = ds[yvar].isel({dim: k}).values
            x = (ds[xvar].isel({dim: k}) if ds[xvar].ndim == 2 else ds[xvar]).values
            ok = np.isfinite(y) & (y > 0)
            if not ok.any():
                continue
            pair = (round(float(ds["mu"][k]), 6), round(float(ds["mu_r"][k]), 6))
            colour = colours.setdefault(pair, f"C{len(colours)}")  # a pair has one colour in both halves
            ax.loglog(x[ok], y[ok], style, color=colour, marker="o", ms=2.2, lw=1,
                      label=f"{label} ({pair[0]:.2f}, {pair[1]:.2f})")
            drawn.add(half)
    ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
    ax.set_xlabel("normalised contact force |F|/<F> [1]", fontsize=8)
    ax.set_ylabel("P(|F|/<F>) [1]", fontsize=8)
    ax.tick_params(labelsize=7)
    if drawn:
        ax.legend(fontsize=6, frameon=False, title="(mu, mu_r)", title_fontsize=6)
    ax.set_title("Fig. 9: contact-force PDF, HSS (solid) and cell (dashed)", fontsize=7)
    fig.tight_layout()
    atomic.save_figure(fig, out)
    plt.close(fig)
    return drawn


def figures(inputs: dict, plan: dict, out_dir: Path) -> list[dict]:
    """Each of Figs. 7-13 as report/figureN.png: the stage's figure, or a 'not run' card."""
    items = []
    sources = {7: "sweep_fig7", 8: "fig8", 9: "fig9", 10: "ft4_fig10", 11: "ft4_fig11", 12: "ft4_fig12",
               13: "wall_fig13"}
    for n, (title, stage) in FIGURES.items():
        out = out_dir / f"figure{n}.png"
        src = inputs.get(sources[n]) if plan.get(stage) else None
        if n == 9 and src:  # drawn here: the HSS PDFs and the cell's on the same axes and bins
            halves = figure9(inputs.get("networks_nc"), inputs.get("ft4_table6") if plan.get("ft4") else None, out)
            status = "run" + ("" if halves == {"hss", "cell"} else " (HSS half; the shear-cell half: not run)")
            items.append({"item": "Fig. 9", "title": title, "status": status,
                          "source": " ".join(str(inputs[k]) for k in ("networks_nc", "ft4_table6")
                                             if k in inputs and (k != "ft4_table6" or plan.get("ft4"))),
                          "file": out.name})
            continue
        if src:
            with atomic.atomic_path(out, suffix=".png") as tmp:
                shutil.copyfile(src, tmp)
            status = "run" + (" (HSS half; the shear-cell half: not run)" if n == 9 and not plan.get("ft4") else "")
        else:
            reason = f"the {stage} stage is not in this profile" + ("" if stage in ("sweep", "networks") else " (no rule yet)")
            _placeholder(out, title, reason)
            status = f"not run: {reason}"
        items.append({"item": f"Fig. {n}", "title": title, "status": status, "source": str(src or ""),
                      "file": out.name})
    return items


# ---- the stage -------------------------------------------------------------------------------


def summary_lines(tables: list[Table]) -> list[str]:
    """The report's first screen: per table, the rule's counts, the cell farthest from the paper
    (its z) and its cause (a measurement the report holds, else 'unexplained')."""
    lines = ["## Summary", "", "| table | agrees | tension | disagrees | farthest from the paper | z | verdict | cause |",
             "|---|---|---|---|---|---|---|---|"]
    for t in tables:
        n = t.judged_counts()
        big = t.biggest()
        where = [big[0], f"{big[1].z:.2f}", big[1].verdict, t.cause(*big)] if big else ["-", "", "", "-"]
        if t.status != "run" and not big:
            where[0] = f"not run: {t.status}"
        lines.append(f"| Table {t.number} | {n['agrees']} | {n['tension']} | {n['disagrees']} | " + " | ".join(where) + " |")
    return lines + ["", "Cells not run, failed or without a paper value count in no column (per table below).", ""]


def build_report(settings: dict, inputs: dict, out_dir: Path) -> str:
    """Write report/{reproduction.md, table3..8.md, items.csv, figure7..13.png}; return the summary."""
    out_dir = Path(out_dir)
    plan, rule = settings["plan"], rule_from_config(settings["report"])
    paper = read_yaml(inputs["paper"])
    tables = [make(paper, inputs, plan, rule) for make in (table3, table4, table5, table6, table7, table8)]
    for t in tables:
        atomic.write_text(out_dir / f"table{t.number}.md", f"# {TABLES[t.number]} ({settings['profile']} profile)\n\n"
                          + rule.statement() + "\n\n" + t.markdown().split("\n", 2)[2])
    figs = figures(inputs, plan, out_dir)
    items = []
    for t in tables:
        counts = t.verdict_counts()
        if t.status != "run":
            status = f"not run: {t.status}"
        else:
            status = "run" if any(v != NOT_RUN for v in counts) else "not run"
        items.append({"item": f"Table {t.number}", "title": TABLES[t.number], "status": status,
                      "source": "", "file": f"table{t.number}.md",
                      "verdicts": "; ".join([f"{v} {n}" for v, n in t.judged_counts().items()]
                                            + [f"{v} {n}" for v, n in sorted(counts.items()) if v not in JUDGED])})
    items += [{**f, "verdicts": ""} for f in figs]
    atomic.write_csv(out_dir / "items.csv", items, fieldnames=["item", "title", "status", "verdicts", "file", "source"])
    from shearcal.core.provenance import git_commit

    stamp = (f"Generated by rule report (shearcal.report.stage): commit {git_commit()}, profile {settings['profile']}, "
             f"config hash {settings['config_hash']}.")
    lines = [f"# Reproduction of Angus et al. (2020): {settings['profile']} profile", "",
             stamp, "",
             "Every table and figure of the paper's results (Tables 3-8, Figs. 7-13), ours beside the paper's. "
             "An item whose stage is not part of this profile reads **not run**. What each stage's runs cost "
             "on this machine (wall and CPU hours, from the jobs' benchmark files) is in `cost.md` beside this file "
             "(rule cost_ledger).", "",
             rule.statement(), ""] + summary_lines(tables) + [
             "| item | status | verdicts | file |", "|---|---|---|---|"]
    for it in items:
        lines.append(f"| {it['item']} | {it['status']} | {it['verdicts']} | {it['file']} |")
    lines.append("")
    for t in tables:
        lines.append(t.markdown())
    if "networks_md" in inputs and plan.get("networks"):
        text = Path(inputs["networks_md"]).read_text().split("\n", 2)[2]
        lines += ["## Fabric anisotropy beside mu* (HSS, the runs of Figs. 8-9)", "", text]
    # beyond the paper's items (issue 28): the measurements its comparisons rest on
    for key, stage, title in (("stress_control_md", "stress_control", "Which stress is the paper's mu* over? (measured)"),
                              ("yield_locus_md", "shear_test", "The shear test as the FT4 runs it: yield loci in HSS"),
                              ("calibration_locus_md", "calibration_locus",
                               "The paper's comparison made like for like: mu_r from the locus slope")):
        if key in inputs and plan.get(stage):
            lines += [f"## {title}", "", Path(inputs[key]).read_text().split("\n", 2)[2]]
    lines += ["## Figures", ""]
    for f in figs:
        lines += [f"### {f['title']}", "", f"{f['status']}", "", f"![{f['item']}]({f['file']})", ""]
    text = "\n".join(lines) + "\n"
    atomic.write_text(out_dir / "reproduction.md", text)
    return text
