"""Report section: the Lyapunov-Krasovskii functional V (13) along trajectories, dV/dt (16)
with its sign, and the corrected functional W, for the paper's presets and for the worst
case found by the functional claims.

Plain data only (the section schema). The preset runs are the evidence ``functional_presets``
(ONE batched simulate call at dt with dense samples, plus one at dt/2 for the error estimate);
the verdicts are read from the ledger.
"""

from __future__ import annotations

import math

import numpy as np

from ..budget import Budget
from ..evidence.functional import PresetSeries, run_group
from ..checks.functional_cases import group_from_case

SECTION_ID = "functional"
TITLE = "The Lyapunov-Krasovskii functional along trajectories: V, dV/dt (16), (20) and the corrected W"
ORDER = 30
REQUIRES = ("functional_presets",)
READS = ("functional.monotone", "functional.monotone.rest0", "functional.W_monotone",
         "functional.monotone.paper_gains")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute"]

MAX_POINTS = 800


def _num(x, digits: int = 6):
    x = float(x)
    return float(f"{x:.{digits}g}") if math.isfinite(x) else None


def _thin(t, *ys):
    step = max(1, int(math.ceil(len(t) / MAX_POINTS)))
    return [_num(v) for v in np.asarray(t)[::step]], [[_num(v) for v in np.asarray(y)[::step]] for y in ys]


def _figure(fid, title, caption, fs, b=None):
    pick = (lambda a: a) if b is None else (lambda a: a[b])
    t = fs.t
    x, (kin, pot, dl, V, W) = _thin(t, *(pick(getattr(fs, k)) for k in ("kinetic", "potential", "delay_term", "V", "W")))
    _, (dv, dkv, dd, dx, dw) = _thin(t, *(pick(getattr(fs, k)) for k in ("dVdt", "dV_kv", "dV_damping", "dV_X", "dWdt")))
    line = lambda label, y, style="line": {"label": label, "x": x, "y": y, "style": style}  # noqa: E731
    return {"id": fid, "title": title, "caption": caption, "kind": "lines", "xlabel": "t [s]", "panels": [
        {"ylabel": "V and its terms (units of w^T H w)", "yscale": "symlog",
         "series": [line("V (13)", V), line("kinetic", kin), line("potential (k_P/2) sum phi", pot),
                    line("delay (k_v/2) sum int |w_j|^2", dl), line("W = V + (k_P/2) sum Q_j", W, "dashed")]},
        {"ylabel": "dV/dt (16) and its terms (per s)", "yscale": "symlog",
         "series": [line("dV/dt", dv), line("-(k_v/2) sum |e_ij|^2", dkv), line("-sum w^T (K_D+P) w", dd),
                    line("k_P sum X_ij", dx), line("dW/dt", dw, "dashed")]}]}


def _summary_row(name, fs, fs2, b):
    def mx(a):
        return float(np.nanmax(a[b]))

    pos = fs.dVdt[b] > 1e-9 * fs.scale[b]
    est = float(np.nanmax(np.abs(fs.dVdt[b] - fs2.dVdt[b][::2])) * 16 / 15)
    return [name, _num(fs.V[b][0]), _num(np.nanmax(fs.V[b] - fs.V[b][0])), _num(np.nanmax(fs.dVdt[b][1:])),
            _num(100.0 * float(np.mean(pos))), _num(est, 3), _num(mx(fs.balance)), _num(mx(fs.dWdt))]


def compute(budget: Budget, progress, *, verdicts, functional_presets: PresetSeries) -> dict:
    prog = progress
    scs, fs, fs2 = functional_presets.scenarios, functional_presets.coarse, functional_presets.fine
    mono, mono_rest, wmono, paper = (verdicts[cid] for cid in READS)
    prog(0.8)
    figures = [
        _figure("functional-paper-sim2", "paper-sim2 (Theorem 1's gains): V, dV/dt, W",
                "V of (13) with its three terms, dV/dt of (16) with its three terms, and the corrected W "
                "(dashed) along the paper's second simulation (rest history, w(0) = 0). symlog axes.", fs, 1),
        _figure("functional-paper-sim1", "paper-sim1 (K_D,i = 0, below the rule): V, dV/dt, W",
                "The same quantities for the first simulation, whose gains miss Theorem 1's rule.", fs, 0),
    ]
    cases = []
    worst = mono_rest if mono_rest.counterexample is not None else mono
    for res in (worst, mono):
        if res.counterexample is None or any(c["json"] is res.counterexample for c in cases):
            continue
        case = res.counterexample
        grp = group_from_case(case)
        _, cfs = run_group(grp, 1, 0)
        figures.append(_figure(f"functional-case-{len(cases) + 1}",
                               f"counterexample to dV/dt <= 0 ({case['history_kind']} history, "
                               f"n = {case['network']['n']})",
                               f"Smallest confirmed case of {res.claim}: dV/dt = {case['violation']['value_dt4']:.3g} "
                               f"at t = {case['violation']['t']:.3g} s (error estimate "
                               f"{case['violation']['error_estimate_dt2']:.1e}); W stays non-increasing.", cfs, 0))
        cases.append({"title": f"{res.claim}: dV/dt > 0 ({case['history_kind']} history)", "json": case,
                      "replay": "attsync-verify replay FILE"})
    prog(1.0)
    table = {"title": "V, dV/dt and W along the paper's presets (rest history, w(0) = 0)",
             "columns": ["preset", "V(0)", "max V(t) - V(0)", "max dV/dt over t > 0", "% of samples with dV/dt > 0",
                         "error estimate of dV/dt", "max (20) excess", "max dW/dt"],
             "rows": [_summary_row(s.name, fs, fs2, b) for b, s in enumerate(scs)]}
    s2 = 1
    values = {  # the prose is report/templates/sections/functional.html (verdicts come from the ledger)
        "sim2_max_dVdt": float(np.nanmax(fs.dVdt[s2][1:])), "sim2_V0": float(fs.V[s2][0]),
        "sim2_max_dWdt": float(np.nanmax(fs.dWdt[s2][1:])), "sim1_max_V_rise": float(np.nanmax(fs.V[0] - fs.V[0][0])),
        "sim1_percent_dVdt_positive": 100 * float(np.mean(fs.dVdt[0] > 0)),
        "sim1_max_balance_excess": float(np.nanmax(fs.balance[0])),
        "monotone": mono.claim, "monotone_rest0": mono_rest.claim, "W_monotone": wmono.claim,
    }
    verdicts = [{"claim": r.claim, "verdict": r.verdict, "text": r.message} for r in (mono, mono_rest, paper, wmono)]
    return {"values": values, "figures": figures, "tables": [table], "verdicts": verdicts, "cases": cases}
