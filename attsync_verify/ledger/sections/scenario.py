"""Report section of a scenario report (``attsync-verify report --scenario FILE.toml``): what the
paper's theorems and the toolkit's analyses say about ONE user's system.

Plain data only (the section schema); the prose is ``report/templates/sections/scenario.html``
over ``values``. Each part is computed by its own function from the scenario's evidence
(:mod:`attsync_verify.ledger.evidence.scenario`): preconditions and margins, local stability,
the gain recommendation, V and W along the runs, the random starts (basin estimate), the a-priori
certificate of the initial condition and the largest certified cone (issue 13; the numbers of
``attsync-verify certify``), and the unsynchronized equilibria: every twisted state of a ring with
its stability (issue 14; the numbers of ``attsync-verify stability --equilibrium twisted:Q``) and
a basin estimate per equilibrium the random starts reached.

``REPORT = "scenario"``: the paper's report never lists this section
(:func:`~attsync_verify.ledger.sections.section_modules`).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..budget import Budget
from ..checks.scenario import CLAIM_IDS, run_case
from ..evidence.scenario import (Conditions, ScenarioCertificate, ScenarioEquilibria, ScenarioInput, ScenarioRuns,
                                 ScenarioStability)
from ..evidence.cyclic import wilson

SECTION_ID = "scenario"
TITLE = "The scenario: preconditions, certificates, local stability, equilibria, gain recommendation, trajectories"
ORDER = 10
REPORT = "scenario"
REQUIRES = ("scenario_input", "scenario_conditions", "scenario_stability", "scenario_runs", "scenario_certificate",
            "scenario_equilibria")
READS = CLAIM_IDS

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REPORT", "REQUIRES", "READS", "compute", "stability_values",
           "recommendation", "basin", "certificate_part", "twisted_stability_part", "equilibrium_basins",
           "MAX_SERIES", "MAX_CASES"]

#: At most this many runs are drawn in the random-starts figure and saved as cases.
MAX_SERIES = 64
MAX_CASES = 3
C_OFFSET = 0.1  # the chart's c axis is log10(C_OFFSET + c), so that c = 0 has a row


def _num(x, digits: int = 7):
    if x is None or isinstance(x, bool):
        return x
    x = float(x)
    return float(f"{x:.{digits}g}") if math.isfinite(x) else None


def _ratio(a, b):
    return None if a is None or b is None or not b > 0 else float(a) / float(b)


# ----------------------------------------------------------------------------- the parts

def stability_values(stab: ScenarioStability) -> dict:
    """The stability numbers exactly as ``attsync-verify stability --json`` prints them (the chart's
    grid goes to the figure)."""
    rec = stab.record
    keep = ("spectral_abscissa", "rightmost_roots", "zero_roots", "collocation_order", "newton_converged",
            "convergence", "c_min_degree_scaled", "crossing_frequency", "c_min_uniform", "crossing_frequency_uniform",
            "theorem1_c", "locally_stable", "chart", "markers")
    return {"delays": list(stab.delays), **{k: rec[k] for k in keep}}


def recommendation(cond: Conditions, stab: ScenarioStability, cert: ScenarioCertificate) -> dict:
    """The smallest locally stabilizing ``K_D`` in both scalings against Theorem 1's rule and the W rule,
    and what the W rule buys a priori: the largest certified cone.

    ``c_min`` holds ``H``, ``k_v``, ``k_P``, ``P`` and the delay fixed and scales only ``K_D``
    (``K_D,i = c |N_i| I`` or ``c I``); it is local (the linearization about synchronization). The
    certificates need the W rule strictly (``c > W_c``); their thresholds and the cone depend on ``k_P``,
    the graph, ``H`` and ``w_max`` only, so every such ``K_D`` certifies the same cone.
    """
    v, rec = cond.values, stab.record
    out: dict[str, Any] = {}
    for scaling, cmin, t1, w, cur in (("degree", rec["c_min_degree_scaled"], v["theorem1_c_degree"], v["W_c_degree"],
                                       v["K_D_c_degree"]),
                                      ("uniform", rec["c_min_uniform"], v["theorem1_c_uniform"], v["W_c_uniform"],
                                       v["K_D_c_uniform"])):
        out[scaling] = {"c_min": cmin, "theorem1_c": t1, "W_c": w, "current_c": cur,
                        "theorem1_over_c_min": _ratio(t1, cmin), "W_over_c_min": _ratio(w, cmin),
                        "current_over_c_min": _ratio(cur, cmin)}
    out["locally_stable_now"] = bool(rec["locally_stable"])
    out["theorem1_rule_met"] = v["theorem1_rule_met"]
    out["W_rule_met"] = v["W_rule_met"]
    c = cert.record
    out["W_rule_status"] = c["rule"]["status"]
    out["certified_cone_deg"] = c["largest_certified_cone_deg"]
    out["cone_certificate"] = c["cone"]["certificate"]
    out["cone_w_max"] = c["cone"]["w_max"]
    out["initial_condition_certified"] = bool(c["certified"])
    return out


def _state(rec: dict) -> str:
    if rec["sync"]["synchronized"]:
        return "synchronized"
    if rec["twisted_q"] is not None:
        return f"twisted equilibrium q = {rec['twisted_q']}"
    return {"equilibrium": "other unsynchronized equilibrium"}.get(rec["sync"]["state"], rec["sync"]["state"])


def basin(runs: ScenarioRuns) -> dict:
    """How many random starts synchronize (Wilson 95% interval), their states, and Theorem 2's
    assumption along them (the initial condition, run 0, is reported apart)."""
    starts = list(runs.records[1:])
    K = len(starts)
    k = sum(r["sync"]["synchronized"] for r in starts)
    lo, hi = wilson(k, K)
    states: dict = {}
    for r in starts:
        states[_state(r)] = states.get(_state(r), 0) + 1
    cells: dict = {}
    for r in starts:
        key = f"{'held' if r['assumption']['held_throughout'] else 'failed'}/" \
              f"{'sync' if r['sync']['synchronized'] else 'no-sync'}"
        cells[key] = cells.get(key, 0) + 1
    return {"starts": K, "synchronized": k, "fraction": k / K if K else None, "wilson_lo": lo if K else None,
            "wilson_hi": hi if K else None, "states": states, "cells": cells,
            "assumption_held": sum(r["assumption"]["held_throughout"] for r in starts),
            "assumption_held_at_0": sum(r["assumption"]["first_failure_time"] is None
                                        or r["assumption"]["first_failure_time"] > 0 for r in starts),
            "twisted": sum(r["twisted_q"] is not None for r in starts)}


def certificate_part(cert: ScenarioCertificate) -> dict:
    """The a-priori certificate of the initial condition (W(0), every certificate's threshold, verdict and
    margin, the reason when none certifies) and the largest certified cone: the numbers of ``attsync-verify
    certify --config FILE --json``; plus how many of the runs are certified.

    Parameters
    ----------
    cert : ScenarioCertificate

    Returns
    -------
    dict
        the ``certify --json`` fields and ``best_certificate``, ``best_threshold``, ``W0_over_best``,
        ``runs_certified``, ``runs``, ``starts_W0_min``.

    Examples
    --------
    >>> from attsync_verify.ledger.budget import Budget
    >>> from attsync_verify.ledger.evidence import gather
    >>> from attsync_verify.ledger.evidence.scenario import scenario_registry
    >>> from attsync_verify.sim.scenario import VerifySpec, scenario_from_dict
    >>> sc = scenario_from_dict({"network": {"topology": "ring:5"}, "delay": {"T": 0.5},
    ...                          "integration": {"dt": 0.05, "t_end": 5}})
    >>> ev = gather(["scenario_certificate", "scenario_equilibria", "scenario_conditions"],
    ...             Budget(samples=1, level="quick"), scenario_registry(ScenarioInput.build(sc, VerifySpec(starts=2))))
    >>> cp = certificate_part(ev["scenario_certificate"])
    >>> cp["certified"], cp["best_certificate"], cp["runs"]
    (False, 'T2-level', 3)
    """
    rec = cert.record
    rows = list(cert.runs.rows)
    starts = [r for r in rows if r["index"] > 0]
    entries = [e for e in rec["certificates"] if e["threshold"] is not None]
    best = max(entries, key=lambda e: e["threshold"]) if entries else None
    return {"W0": rec["W0"], "W0_terms": dict(rec["W0_terms"]), "rule": dict(rec["rule"]),
            "certificates": [dict(e) for e in rec["certificates"]], "certified": rec["certified"],
            "reason": rec["reason"], "largest_certified_cone_deg": rec["largest_certified_cone_deg"],
            "cone": dict(rec["cone"]), "graph": dict(rec["graph"]),
            "best_certificate": None if best is None else best["name"],
            "best_threshold": None if best is None else best["threshold"],
            "W0_over_best": None if best is None else _ratio(rec["W0"], best["threshold"]),
            "runs_certified": sum(bool(r["certified"]) for r in rows), "runs": len(rows),
            "starts_W0_min": min((r["W0"] for r in starts), default=None)}


def twisted_stability_part(eq: ScenarioEquilibria, cond: Conditions) -> dict:
    """On a cycle graph, every twisted state about ``e_z`` with its stability verdict (the numbers of
    ``attsync-verify stability --config FILE --equilibrium twisted:Q --json``) and its ball-arithmetic
    certificate; the states the runs reached are in :func:`equilibrium_basins`.

    Parameters
    ----------
    eq : ScenarioEquilibria
    cond : Conditions

    Returns
    -------
    dict
        ``applies``, ``label_order``, ``axis``, ``rows`` (per q: verdict, abscissa, roots, zero roots,
        certificate), ``axis_note``, the windings by verdict and the number certified.

    Examples
    --------
    >>> from attsync_verify.ledger.budget import Budget
    >>> from attsync_verify.ledger.evidence import gather
    >>> from attsync_verify.ledger.evidence.scenario import scenario_registry
    >>> from attsync_verify.sim.scenario import VerifySpec, scenario_from_dict
    >>> sc = scenario_from_dict({"network": {"topology": "ring:5"}, "delay": {"T": 0.5},
    ...                          "integration": {"dt": 0.05, "t_end": 5}})
    >>> ev = gather(["scenario_certificate", "scenario_equilibria", "scenario_conditions"],
    ...             Budget(samples=1, level="quick"), scenario_registry(ScenarioInput.build(sc, VerifySpec(starts=2))))
    >>> tp = twisted_stability_part(ev["scenario_equilibria"], ev["scenario_conditions"])
    >>> [(r["q"], r["verdict"], r["certificate"]["certified"]) for r in tp["rows"]]
    [(1, 'stable', True), (2, 'unstable', True)]
    """
    rows = []
    for r in eq.twisted:
        sp, c = r["spectrum"], r["certificate"]
        rows.append({"q": r["q"], "edge_angle_deg": r["edge_angle_deg"], "verdict": sp["verdict"],
                     "spectral_abscissa": sp["spectral_abscissa"], "error_estimate": sp["error_estimate"],
                     "rightmost_roots": [dict(x) for x in sp["rightmost_roots"]], "zero_roots": dict(sp["zero_roots"]),
                     "split": list(sp["split"]), "certificate": dict(c)})
    return {"applies": bool(eq.order is not None), "label_order": eq.order == tuple(range(cond.values["n"])),
            "axis": [0.0, 0.0, 1.0], "rows": rows,
            "axis_note": eq.twisted[0]["spectrum"]["axis_note"] if eq.twisted else None,
            "stable": [r["q"] for r in rows if r["verdict"] == "stable"],
            "unstable": [r["q"] for r in rows if r["verdict"] == "unstable"],
            "degenerate": [r["q"] for r in rows if r["verdict"] == "degenerate"],
            "certified": sum(bool(r["certificate"]["certified"]) for r in rows)}


def equilibrium_basins(runs: ScenarioRuns, eq: ScenarioEquilibria) -> dict:
    """A basin estimate per final state of the random starts (run 0, the initial condition, apart):
    synchronized, each distinct equilibrium reached (polished, classified up to global rotation and
    relabelling), and not settled, each with its Wilson 95% interval; with the spectra about the
    reached equilibria (a twisted state about the axis it was reached at).

    Parameters
    ----------
    runs : ScenarioRuns
    eq : ScenarioEquilibria

    Returns
    -------
    dict
        ``starts``, ``rows`` (``state``, ``key``, ``count``, ``fraction``, ``wilson_lo``, ``wilson_hi`` and,
        per equilibrium, its spectra's verdicts and abscissa range), ``initial_condition`` (its final state's
        key), ``equilibria``, ``seed``.

    Examples
    --------
    >>> from attsync_verify.ledger.budget import Budget
    >>> from attsync_verify.ledger.evidence import gather
    >>> from attsync_verify.ledger.evidence.scenario import scenario_registry
    >>> from attsync_verify.sim.scenario import VerifySpec, scenario_from_dict
    >>> sc = scenario_from_dict({"network": {"topology": "ring:5"}, "delay": {"T": 0.5},
    ...                          "integration": {"dt": 0.05, "t_end": 5}})
    >>> ev = gather(["scenario_certificate", "scenario_equilibria", "scenario_conditions"],
    ...             Budget(samples=1, level="quick"), scenario_registry(ScenarioInput.build(sc, VerifySpec(starts=2))))
    >>> bp = equilibrium_basins(ev["scenario_runs"], ev["scenario_equilibria"])
    >>> [(r["key"], r["count"]) for r in bp["rows"]]  # 5 s is too short for the starts to settle
    [('synchronized', 0), ('unsettled', 2)]
    """
    starts = [r for r in runs.records if r["index"] > 0]
    K = len(starts)
    where = {r["index"]: r["key"] for r in eq.reached}

    def row(label, key, count, extra=None):
        lo, hi = wilson(count, K)
        return {"state": label, "key": key, "count": count, "fraction": count / K if K else None,
                "wilson_lo": lo if K else None, "wilson_hi": hi if K else None, **(extra or {})}

    out = [row("synchronized", "synchronized", sum(bool(r["sync"]["synchronized"]) for r in starts))]
    for c in eq.classes:
        n = sum(1 for i in c["runs"] if i > 0)
        sp = list(c["spectra"])
        verdicts = sorted({x["verdict"] for x in sp})
        ab = [x["spectral_abscissa"] for x in sp]
        out.append(row(c["kind"], c["key"], n, {
            "q": c["q"], "edge_angles_deg": None if c["edge_angles_deg"] is None else list(c["edge_angles_deg"]),
            "spectra": len(sp), "verdicts": verdicts, "abscissa_min": min(ab) if ab else None,
            "abscissa_max": max(ab) if ab else None}))
    other = sum(1 for r in starts if not r["sync"]["synchronized"] and r["index"] not in where)
    out.append(row("not settled by t_end (or diverged)", "unsettled", other))
    ic = runs.records[0]
    ic_key = "synchronized" if ic["sync"]["synchronized"] else where.get(0, "unsettled")
    return {"starts": K, "rows": out, "initial_condition": ic_key,
            "equilibria": len(eq.classes), "seed": runs.seed}


def _run_values(runs: ScenarioRuns) -> dict:
    recs = list(runs.records)
    ic = recs[0]
    dv = [r["functional"]["max_dVdt_t_gt_0"] for r in recs if r["functional"]["max_dVdt_t_gt_0"] is not None]
    dw = [r["functional"]["max_dWdt_t_gt_0"] for r in recs if r["functional"]["max_dWdt_t_gt_0"] is not None]
    return {
        "count": len(recs), "dt": runs.dt, "t_end": runs.t_end, "seed": runs.seed,
        "distribution": runs.distribution, "cone_deg": runs.cone_deg,
        "ic_state": _state(ic), "ic_synchronized": bool(ic["sync"]["synchronized"]),
        "ic_max_edge_angle_deg": ic["sync"]["max_edge_angle_deg"], "ic_status": ic["status"],
        "ic_assumption_holds": ic["assumption"]["holds"], "ic_assumption_min_margin": ic["assumption"]["min_margin"],
        "ic_first_failure_time": ic["assumption"]["first_failure_time"],
        "ic_V0": ic["functional"]["V0"], "ic_max_V_minus_V0": ic["functional"]["max_V_minus_V0"],
        "ic_max_dVdt": ic["functional"]["max_dVdt_t_gt_0"], "ic_max_dWdt": ic["functional"]["max_dWdt_t_gt_0"],
        "max_dVdt": max(dv) if dv else None, "max_dWdt": max(dw) if dw else None,
        "runs_V_rises": sum(r["functional"]["max_V_minus_V0"] > 1e-9 * r["functional"]["scale"] for r in recs),
        "diverged": sum(r["status"] != "ok" for r in recs),
    }


# ----------------------------------------------------------------------------- figures

def _lc(c):
    return None if c is None or not math.isfinite(float(c)) else _num(math.log10(C_OFFSET + float(c)), 6)


def _lt(T):
    return _num(math.log10(float(T)), 6)


def _chart_figure(name: str, cond: Conditions, stab: ScenarioStability) -> dict:
    rec, v = stab.record, cond.values
    grid, rows = rec["chart_grid"], rec["chart"]
    x = [_lt(T) for T in grid["delays"]]
    p_min, deg = np.asarray(v["P_min_eig"]), np.asarray(v["degrees"], dtype=float)
    w_c = [max(0.0, float(np.max(T * v["k_P"] - p_min / deg))) for T in grid["delays"]]
    overlays = [
        {"label": "Theorem 1: c = T k_P", "x": x, "y": [_lc(r["theorem1_c"]) for r in rows], "style": "dashed"},
        {"label": "W rule: K_D + P >= k_P T |N_i| I", "x": x, "y": [_lc(c) for c in w_c], "style": "dashed"},
        {"label": "c_min (bisection, 1e-6)", "x": x, "y": [_lc(r["c_min_degree_scaled"]) for r in rows],
         "style": "line"},
    ]
    for verdict in ("decays", "grows", "diverged"):
        pts = [m for m in rec["markers"] if m["verdict"] == verdict]
        if pts:
            overlays.append({"label": f"nonlinear run {verdict} ({sum(m['agrees'] for m in pts)}/{len(pts)} agree)",
                             "x": [_lt(m["delay"]) for m in pts], "y": [_lc(m["c"]) for m in pts], "style": "markers"})
    if v["K_D_c_degree"] is not None:
        overlays.append({"label": f"{name}'s gains (K_D,i = {v['K_D_c_degree']:.4g} |N_i| I)", "x": [_lt(v["delay"])],
                         "y": [_lc(v["K_D_c_degree"])], "style": "markers"})
    return {"id": "scenario-stability-chart", "title": f"Stability chart of {name} (K_D,i = c |N_i| I)",
            "caption": (f"Spectral abscissa of the linearization about synchronization of {name} with its H, k_v, k_P "
                        "and P, over the delay T and K_D,i = c |N_i| I; negative = locally stable. Axes are "
                        "logarithmic: x = log10 T, y = log10(0.1 + c) (c = 0 is the bottom row). Dashed: Theorem 1's "
                        "c = T k_P and the W rule's smallest c; solid: the bisected c_min; markers: nonlinear runs "
                        "started 1e-3 from synchronization (the same numbers as attsync-verify stability --config)."),
            "kind": "heatmap", "x": x, "y": [_lc(c) for c in grid["c_values"]],
            "z": [[_num(a) for a in row] for row in grid["abscissa"]], "xlabel": "log10 (delay T [s])",
            "ylabel": "log10 (0.1 + gain scale c)", "zlabel": "spectral abscissa [1/s]", "overlays": overlays}


def _series(label: str, x, y, style: str = "line") -> dict:
    return {"label": label, "x": [_num(a, 6) for a in x], "y": [_num(a, 6) for a in y], "style": style}


def _ic_figure(name: str, runs: ScenarioRuns) -> dict:
    s = runs.records[0]["series"]
    t = s["t"]
    return {"id": "scenario-initial-condition", "title": f"{name} from its initial condition",
            "caption": ("The scenario's own initial condition: the largest edge angle, Theorem 2's assumption margin "
                        "min over pairs of lambda_min(R_l^T R_i + R_i^T R_l) (positive = the assumption holds), V of "
                        "(13) and the corrected W, and their time derivatives (symlog axes)."),
            "kind": "lines", "xlabel": "t [s]", "panels": [
                {"ylabel": "max edge angle [deg]", "yscale": "log",
                 "series": [_series("max edge angle", t, s["max_edge_angle_deg"])]},
                {"ylabel": "assumption margin", "series": [_series("min pair margin", t, s["min_pair_margin"]),
                                                           _series("0", [t[0], t[-1]], [0.0, 0.0], "dashed")]},
                {"ylabel": "V and W", "yscale": "symlog",
                 "series": [_series("V (13)", t, s["V"]), _series("W", t, s["W"], "dashed")]},
                {"ylabel": "dV/dt and dW/dt", "yscale": "symlog",
                 "series": [_series("dV/dt (16)", t, s["dVdt"]), _series("dW/dt", t, s["dWdt"], "dashed")]}]}


def _starts_figure(name: str, runs: ScenarioRuns) -> dict:
    recs = list(runs.records)[: MAX_SERIES + 1]
    series = [_series("initial condition" if r["index"] == 0 else _state(r), r["series"]["t"],
                      r["series"]["max_edge_angle_deg"]) for r in recs]
    more = len(runs.records) - len(recs)
    return {"id": "scenario-random-starts", "title": f"{name}: the largest edge angle from every start",
            "caption": ("The largest relative angle over the edges along each run, coloured by where it ends "
                        "(synchronized: below 1 deg with |w| < 1e-3 over the final 10 s)."
                        + (f" The first {MAX_SERIES} starts are drawn ({more} more are in the table)."
                           if more else "")),
            "kind": "lines", "xlabel": "t [s]",
            "panels": [{"ylabel": "max edge angle [deg]", "yscale": "log", "series": series}]}


# ----------------------------------------------------------------------------- tables

def _body_table(cond: Conditions) -> dict:
    v = cond.values
    rows = [[i + 1, v["degrees"][i], _num(v["K_D_min_eig"][i]), _num(v["P_min_eig"][i]), _num(v["theorem1_margin"][i]),
             _num(v["W_margin"][i])] for i in range(v["n"])]
    return {"title": "Per body: the gains against Theorem 1's rule and the W rule (smallest eigenvalues)",
            "columns": ["body", "|N_i|", "K_D,i", "P_i", "K_D,i - T k_P |N_i| I (Theorem 1)",
                        "K_D,i + P_i - T k_P |N_i| I (W rule)"], "rows": rows}


def _roots_table(stab: ScenarioStability, delay: float) -> dict:
    rec = stab.record
    rows = [[_num(r["re"], 12), _num(abs(r["im"]), 12), r["multiplicity"],
             f"{abs(complex(r['re'], r['im']) - complex(r['collocation_re'], r['collocation_im'])):.1e}"]
            for r in rec["rightmost_roots"]]
    return {"title": f"Rightmost characteristic roots at T = {delay:g} s (collocation N = {rec['collocation_order']}, "
                     "Newton-refined; the 3 zero roots excluded)",
            "columns": ["Re s", "Im s (+/-)", "multiplicity", "|collocation - Newton|"], "rows": rows}


def _chart_table(stab: ScenarioStability) -> dict:
    rows = [[r["delay"], _num(r["theorem1_c"]), _num(r["c_min_degree_scaled"]), _num(r["crossing_frequency"], 5),
             _num(r["ratio_degree_scaled"], 4), _num(r["theorem1_c_uniform"]), _num(r["c_min_uniform"]),
             _num(r["ratio_uniform"], 4), _num(r["abscissa_theorem1"], 5), _num(r["abscissa_kd0"], 5)]
            for r in stab.record["chart"]]
    return {"title": "Theorem 1's gain against the smallest locally stabilizing gain, per chart delay (a dash for "
                     "c_min = 0: K_D = 0 is already locally stable)",
            "columns": ["T [s]", "T k_P", "c_min (c |N_i| I)", "omega at c_min [rad/s]", "T k_P / c_min",
                        "T k_P max|N_i|", "c_min (c I)", "T k_P max|N_i| / c_min (c I)", "abscissa at Theorem 1",
                        "abscissa at K_D = 0"], "rows": rows}


def _recommendation_table(rec: dict) -> dict:
    rows = []
    for scaling, label in (("degree", "K_D,i = c |N_i| I"), ("uniform", "K_D,i = c I")):
        r = rec[scaling]
        rows.append([label, _num(r["c_min"]), _num(r["theorem1_c"]), _num(r["theorem1_over_c_min"], 4), _num(r["W_c"]),
                     _num(r["W_over_c_min"], 4), _num(r["current_c"])])
    return {"title": "Recommendation: the smallest locally stabilizing K_D against the two rules",
            "columns": ["scaling", "c_min (local stability)", "Theorem 1's c", "Theorem 1 / c_min", "W rule's c",
                        "W rule / c_min", "this scenario's c"], "rows": rows}


def _runs_table(runs: ScenarioRuns) -> dict:
    rows = []
    for r in runs.records:
        a, f = r["assumption"], r["functional"]
        rows.append([r["label"], _state(r), _num(r["sync"]["max_edge_angle_deg"], 4), a["holds"],
                     _num(a["min_margin"], 4), _num(a["first_failure_time"], 4), _num(f["V0"], 6),
                     _num(f["max_V_minus_V0"], 3), _num(f["max_dVdt_t_gt_0"], 3), _num(f["max_dWdt_t_gt_0"], 3)])
    return {"title": "Every run: final state, Theorem 2's assumption, V and W",
            "columns": ["run", "final state", "max edge angle, final 10 s [deg]", "assumption", "min margin",
                        "first failure [s]", "V(0)", "max V(t) - V(0)", "max dV/dt (t > 0)", "max dW/dt (t > 0)"],
            "rows": rows}


def _certificate_table(cp: dict) -> dict:
    rows = [[e["name"], e["formula"], e["guarantee"] + ("" if e["root"] is None else f" (body {e['root']})"),
             _num(e["threshold"]), _num(e["margin"]), "yes" if e["certified"] else "no",
             _num(e["angle_bound_deg"], 4) if e["certified"] else (e["reason"] or "-")]
            for e in cp["certificates"]]
    return {"title": f"A-priori certificates of the initial condition: W(0) = {cp['W0']:.6g} against each threshold "
                     "(certified when W(0) + error < threshold and the W rule holds strictly)",
            "columns": ["certificate", "threshold", "keeps for all t", "threshold value", "margin (threshold - W(0))",
                        "certified", "largest angle along the run [deg] / why not"], "rows": rows}


def _twisted_table(tp: dict) -> dict:
    rows = []
    for r in tp["rows"]:
        r0 = r["rightmost_roots"][0] if r["rightmost_roots"] else None
        c = r["certificate"]
        rows.append([r["q"], _num(r["edge_angle_deg"], 5), r["verdict"], _num(r["spectral_abscissa"], 6),
                     "-" if r0 is None else f"{r0['re']:.6g} +/- {abs(r0['im']):.6g}i", r["zero_roots"]["count"],
                     c["kind"] or "-", "yes" if c["certified"] else "no"])
    return {"title": "Twisted states R_i = exp(2 pi q i / n S(e_z)), w = 0: the linearization about each (the numbers "
                     "of attsync-verify stability --equilibrium twisted:Q)",
            "columns": ["q", "edge angle [deg]", "verdict", "spectral abscissa [1/s]", "rightmost root",
                        "zero roots", "ball-arithmetic certificate", "certified"], "rows": rows}


def _basins_table(bp: dict) -> dict:
    rows = []
    for r in bp["rows"]:
        sp = "-" if not r.get("spectra") else (
            f"{', '.join(r['verdicts'])} at {r['spectra']} reached axes/states, abscissa "
            f"{_num(r['abscissa_min'], 4)} .. {_num(r['abscissa_max'], 4)}")
        rows.append([r["state"], r["count"], _num(r["fraction"], 4), _num(r["wilson_lo"], 3), _num(r["wilson_hi"], 3),
                     sp])
    return {"title": f"Basin estimate per final state of the {bp['starts']} random starts (Wilson 95% intervals)",
            "columns": ["final state", "starts", "fraction", "Wilson 95% low", "Wilson 95% high",
                        "linearization about the reached equilibria"], "rows": rows}


def _cases(inp: ScenarioInput, cond: Conditions, runs: ScenarioRuns) -> list[dict]:
    out: list[dict] = []
    for r in runs.records:
        if len(out) >= MAX_CASES:
            break
        if r["sync"]["synchronized"] or not (r["index"] == 0 or r["sync"]["settled_unsynchronized"]):
            continue
        case = run_case(inp, runs, r, meets_rule=cond.values["theorem1_rule_met"], label="non-synchronizing")
        out.append({"title": f"{r['label']}: {_state(r)}", "json": case, "replay": "attsync-verify replay FILE"})
    return out


# ----------------------------------------------------------------------------- compute

def compute(budget: Budget, progress, *, verdicts, scenario_input: ScenarioInput, scenario_conditions: Conditions,
            scenario_stability: ScenarioStability, scenario_runs: ScenarioRuns,
            scenario_certificate: ScenarioCertificate, scenario_equilibria: ScenarioEquilibria) -> dict:
    inp, cond, stab, runs = scenario_input, scenario_conditions, scenario_stability, scenario_runs
    sc = inp.scenario
    rec = recommendation(cond, stab, scenario_certificate)
    cp = certificate_part(scenario_certificate)
    tp = twisted_stability_part(scenario_equilibria, cond)
    bp = equilibrium_basins(runs, scenario_equilibria)
    values = {
        "name": sc.name, "file": inp.path, "history": sc.history, "dt": sc.dt, "t_end": sc.t_end,
        "conditions": dict(cond.values), "stability": stability_values(stab), "recommendation": rec,
        "runs": _run_values(runs), "basin": basin(runs), "certificate": cp, "twisted_stability": tp,
        "equilibria": bp, "verify": inp.spec.as_dict(), "scenario": sc.describe(),
    }
    progress(0.5)
    figures = [_chart_figure(sc.name, cond, stab), _ic_figure(sc.name, runs)]
    if len(runs.records) > 1:
        figures.append(_starts_figure(sc.name, runs))
    tables = [_body_table(cond), _certificate_table(cp), _recommendation_table(rec),
              _roots_table(stab, sc.system.delay), _chart_table(stab)]
    if tp["applies"]:
        tables.append(_twisted_table(tp))
    if bp["starts"]:
        tables.append(_basins_table(bp))
    tables.append(_runs_table(runs))
    verdict_rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message}
                    for r in (verdicts.get(cid) for cid in READS) if r is not None]
    progress(1.0)
    return {"values": values, "figures": figures, "tables": tables, "verdicts": verdict_rows,
            "cases": _cases(inp, cond, runs)}
