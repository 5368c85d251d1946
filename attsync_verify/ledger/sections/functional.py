"""Report section: the Lyapunov-Krasovskii functional V (13) along trajectories, dV/dt (16)
with its sign, and the corrected functional W, for the paper's presets and for the worst
case found by the functional claims.

Plain data only (the section schema); nothing is computed here. The preset runs and their numbers are the
evidence ``functional_presets`` (one batched simulate call at dt with dense samples, plus one at dt/2 for
the error estimate); the series of a counterexample the claims report is that of its run in the evidence
``functional_hard`` or ``functional_exact`` (the cases the checks confirm first); the verdicts are read
from the ledger; the prose and the figures' captions are report/templates/sections/functional.html.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping

import numpy as np

from ...analysis.functional import FunctionalSeries
from ..budget import Budget
from ..checks.functional_cases import FunctionalCase
from ..claims import ClaimResult
from ..evidence.functional import PresetSeries, PresetSummary
from ..evidence.functional_targets import ExactCases, HardFamilies
from ..schema import round_sig

SECTION_ID = "functional"
TITLE = "The Lyapunov-Krasovskii functional along trajectories: V, dV/dt (16), (20) and the corrected W"
ORDER = 30
REQUIRES = ("functional_presets", "functional_hard", "functional_exact")
READS = ("functional.monotone", "functional.monotone.rest0", "functional.W_monotone",
         "functional.monotone.paper_gains")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute"]

MAX_POINTS = 800
#: the figures' titles (their captions are the template's, over ``values``)
SIM2_TITLE = "paper-sim2 (Theorem 1's gains): V, dV/dt, W"
SIM1_TITLE = "paper-sim1 (K_D,i = 0, below the rule): V, dV/dt, W"
CASE_TITLE = "counterexample to dV/dt <= 0 ({kind} history, n = {n})"
TABLE_TITLE = "V, dV/dt and W along the paper's presets (rest history, w(0) = 0)"
TABLE_COLUMNS = ["preset", "V(0)", "max V(t) - V(0)", "max dV/dt over t > 0", "% of samples with dV/dt > 0",
                 "error estimate of dV/dt", "max (20) excess", "max dW/dt"]


def _thin(t: np.ndarray, *ys: np.ndarray) -> tuple[list, list[list]]:
    step = max(1, int(math.ceil(len(t) / MAX_POINTS)))
    return [round_sig(v) for v in np.asarray(t)[::step]], [[round_sig(v) for v in np.asarray(y)[::step]] for y in ys]


def _figure(fid: str, title: str, fs: FunctionalSeries, b: int) -> dict:
    x, (kin, pot, dl, V, W) = _thin(fs.t, fs.kinetic[b], fs.potential[b], fs.delay_term[b], fs.V[b], fs.W[b])
    _, (dv, dkv, dd, dx, dw) = _thin(fs.t, fs.dVdt[b], fs.dV_kv[b], fs.dV_damping[b], fs.dV_X[b], fs.dWdt[b])

    def line(label: str, y: list, style: str = "line") -> dict:
        return {"label": label, "x": x, "y": y, "style": style}

    return {"id": fid, "title": title, "kind": "lines", "xlabel": "t [s]", "panels": [
        {"ylabel": "V and its terms (units of w^T H w)", "yscale": "symlog",
         "series": [line("V (13)", V), line("kinetic", kin), line("potential (k_P/2) sum phi", pot),
                    line("delay (k_v/2) sum int |w_j|^2", dl), line("W = V + (k_P/2) sum Q_j", W, "dashed")]},
        {"ylabel": "dV/dt (16) and its terms (per s)", "yscale": "symlog",
         "series": [line("dV/dt", dv), line("-(k_v/2) sum |e_ij|^2", dkv), line("-sum w^T (K_D+P) w", dd),
                    line("k_P sum X_ij", dx), line("dW/dt", dw, "dashed")]}]}


def _row(s: PresetSummary) -> list:
    return [s.name, round_sig(s.V0), round_sig(s.max_V_rise), round_sig(s.max_dVdt),
            round_sig(s.percent_dVdt_above_rounding), round_sig(s.dVdt_error_estimate, 3),
            round_sig(s.max_balance_excess), round_sig(s.max_dWdt)]


def compute(_budget: Budget, progress: Callable[[float], None], *, verdicts: Mapping[str, ClaimResult],
            functional_presets: PresetSeries, functional_hard: HardFamilies, functional_exact: ExactCases) -> dict:
    fs = functional_presets.coarse
    sim1, sim2 = functional_presets.summaries
    mono, mono_rest, wmono, paper = (verdicts[cid] for cid in READS)
    progress(0.8)
    figures = [_figure("functional-paper-sim2", SIM2_TITLE, fs, 1), _figure("functional-paper-sim1", SIM1_TITLE, fs, 0)]
    cases: list[dict] = []
    case_figures: list[dict] = []  # what each counterexample figure's caption says (the template words it)
    worst = mono_rest if mono_rest.counterexample is not None else mono
    for res in [worst] + ([mono] if mono.claim != worst.claim else []):
        if res.counterexample is None:
            continue
        case = FunctionalCase.from_json(res.counterexample)
        group = case.group()
        found = functional_hard.find(group) or functional_exact.find(group)
        if found is not None and case.violation is not None:
            v, fid = case.violation, f"functional-case-{len(cases) + 1}"
            title = CASE_TITLE.format(kind=case.history_kind, n=case.network.n)
            figures.append(_figure(fid, title, found[0], found[1]))
            case_figures.append({"id": fid, "claim": res.claim, "dVdt": round_sig(v.value_dt4, 3),
                                 "t": round_sig(v.t, 3), "error_estimate": round_sig(v.error_estimate_dt2, 2)})
        cases.append({"title": f"{res.claim}: dV/dt > 0 ({case.history_kind} history)", "json": res.counterexample,
                      "replay": "attsync-verify replay FILE"})
    progress(1.0)
    table = {"title": TABLE_TITLE, "columns": TABLE_COLUMNS, "rows": [_row(s) for s in functional_presets.summaries]}
    values = {  # the prose and captions are report/templates/sections/functional.html (verdicts: the ledger)
        "sim2_max_dVdt": sim2.max_dVdt, "sim2_V0": sim2.V0, "sim2_max_dWdt": sim2.max_dWdt_after_0,
        "sim1_max_V_rise": sim1.max_V_rise, "sim1_percent_dVdt_positive": sim1.percent_dVdt_positive,
        "sim1_max_balance_excess": sim1.max_balance_excess,
        "monotone": mono.claim, "monotone_rest0": mono_rest.claim, "W_monotone": wmono.claim,
        "case_figures": case_figures,
    }
    rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message} for r in (mono, mono_rest, paper, wmono)]
    return {"values": values, "figures": figures, "tables": [table], "verdicts": rows, "cases": cases}
