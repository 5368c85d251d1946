"""Report section: Theorem 2's assumption along trajectories and the counterexample search.

Plain data only (the section schema of ``attsync_verify.ledger.sections``): the assumption's margin
over time for representative runs, the four-cell table per graph family from a bounded
search, and the unsynchronized runs with a figure each (edge angles and margin over time).
"""

from __future__ import annotations

import numpy as np

from ..budget import Budget
from ..evidence.searches import BoundedSearch, case_system
from ...core.metrics import edge_angles
from ...search import SUMMARY_COLUMNS, SearchConfig, make_case, optimize_search, run_batch, sample_spec
from ...sim.simulate import simulate
from ...analysis.theorem2 import pair_margins

SECTION_ID = "theorem2"
TITLE = "Theorem 2 on cyclic graphs: where the assumption fails, and a counterexample search"
ORDER = 40
REQUIRES = ("search_cyclic", "search_trees")
READS = ("theorem1", "theorem2", "theorem2.without_assumption")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute"]

MAX_CASE_FIGURES = 4


def _series_of(case: dict) -> dict:
    """Re-simulate a case; min pair margin, max edge angle and per-edge angles over time."""
    system = case_system(case)
    tr = simulate(system, np.array(case["R0"]), np.array(case["w0"]), history=case["history"], dt=case["dt"],
                  t_end=case["t_end"], sample_dt=1.0)
    M = pair_margins(tr.R)
    n = M.shape[-1]
    iu = np.triu_indices(n, k=1)
    ang = np.degrees(edge_angles(tr.R, system.network))
    return {"t": tr.t.tolist(), "margin": M[:, iu[0], iu[1]].min(axis=-1).tolist(),
            "max_angle": ang.max(axis=-1).tolist(), "edge_angles": ang.T.tolist(),
            "edges": system.network.edge_labels()}


def _describe(r: dict) -> str:
    init = r["init"]
    extra = "".join(f", {k} {v:.3g}" if isinstance(v, float) else f", {k} {v}" for k, v in init.items()
                    if k in ("q", "alpha_deg", "sigma"))
    return f"{r['graph']} #{r['index']} ({init['kind']}{extra}; K_D = {r['K_D_factor']:g} x rule, T = {r['delay']:g} s)"


def _pick(results: list) -> list[dict]:
    """Representative runs: assumption held and synchronized; failed early then held; a settled equilibrium."""
    picks = []
    tests = (lambda r: r["classification"]["cell"] == "held/sync" and r["init"]["kind"].startswith("cone"),
             lambda r: r["assumption"]["holds"] == "eventually" and r["classification"]["synchronized"],
             lambda r: r["classification"]["attracting_equilibrium"] and r["family"] == "ring")
    for test in tests:
        for r in results:
            if r.get("status") != "error" and r["meets_rule"] and test(r):
                picks.append(r)
                break
    return picks


def compute(budget: Budget, progress, *, verdicts, search_cyclic: BoundedSearch, search_trees: BoundedSearch) -> dict:
    level = budget.level
    cyc = search_cyclic
    trees = search_trees
    progress(0.6)
    cfg = cyc.config
    rows = []
    for out in (cyc, trees):
        for fam, row in out.summary.items():
            rows.append([fam, ", ".join(row["graphs"])] + [row[c] for c in SUMMARY_COLUMNS])
    table = {"title": f"Four cells per family (bounded search, seed {budget.seed}, level {level})",
             "columns": ["family", "graphs"] + list(SUMMARY_COLUMNS), "rows": rows}

    def case_of(out, r):
        return make_case(out.config, sample_spec(out.config, r["index"]), r)

    picks = _pick(cyc.results)
    labels = ["assumption held, synchronized", "assumption failed early, held later, synchronized",
              "assumption never held, settled unsynchronized equilibrium"]
    rep_series = []
    for r in picks:
        s = _series_of(case_of(cyc, r))
        lab = next(lab for lab, test in zip(labels, ("held/sync", "eventually", "eq")) if
                   (test == "held/sync" and r["classification"]["cell"] == "held/sync") or
                   (test == "eventually" and r["assumption"]["holds"] == "eventually") or
                   (test == "eq" and r["classification"]["confirmed_equilibrium"]))
        rep_series.append((f"{lab}: {r['graph']} #{r['index']}", _describe(r), s))
    # the optimizer: drive the margin down from a cone where the assumption holds at t = 0
    opt_cfg = SearchConfig(graphs=("ring:6",), samples=1, seed=budget.seed, t_end=min(cfg.t_end, 100.0), dt=cfg.dt,
                           sample_dt=cfg.sample_dt, delays=(1.0,), confirm="candidates", criteria=cfg.criteria)
    gens, pop = (1, 18) if level == "quick" else (3, 36)
    spec_of: dict[int, dict] = {}

    def capture(payload):  # keep the arrays of every evaluated run (for the best run's figure)
        for sp in payload["specs"]:
            spec_of[sp["index"]] = sp
        return run_batch(payload)

    opt = optimize_search(opt_cfg, "ring:6", objective="margin", generations=gens, population=pop, alpha_deg=44.0,
                          evaluate=capture)
    ob = opt["best"]
    if ob.get("status") == "ok":
        s = _series_of(make_case(opt_cfg, spec_of[ob["index"]], ob))
        rep_series.append((f"optimizer: ring:6 #{ob['index']}", f"margin objective, {opt['nfev']} runs: ring:6, "
                           f"cone of 44 deg and initial velocities", s))
    progress(0.75)
    figures = [{
        "id": "theorem2-margin", "title": "The assumption's margin over time (representative runs)",
        "caption": ("min over all pairs (i, l) of lambda_min(R_l^T R_i + R_i^T R_l) = 2 cos(theta_il); the "
                    "assumption holds while it is positive (dashed zero line). Lower panel: largest edge angle. Runs: "
                    + "; ".join(f"{lab}: {desc}" for lab, desc, _ in rep_series) + "."),
        "kind": "lines", "xlabel": "t [s]",
        "panels": [{"ylabel": "min pair margin 2 cos(theta) (dimensionless)", "yscale": "linear",
                    "series": [{"label": lab, "x": s["t"], "y": s["margin"], "style": "line"} for lab, _, s in rep_series]
                    + ([{"label": "0", "x": [0.0, cfg.t_end], "y": [0.0, 0.0], "style": "dashed"}] if rep_series else [])},
                   {"ylabel": "max edge angle [deg]", "yscale": "log",
                    "series": [{"label": lab, "x": s["t"], "y": [max(v, 1e-6) for v in s["max_angle"]], "style": "line"}
                               for lab, _, s in rep_series]}]}]
    nonsync = [(out, r) for out in (cyc, trees) for r in out.results
               if r.get("status") != "error" and r["classification"]["non_synchronizing"]]
    ns_rows = [[_describe(r), r["gain_group"], r["sync"]["state"], r["classification"]["cell"],
                r["confirm"]["state"] if r["confirm"] else "",
                ", ".join(f"{a:.1f}" for a in r["sync"]["edge_angles_deg_final"]),
                str(r["assumption"]["worst_pair"]), round(r["assumption"]["min_margin"], 4),
                r["assumption"]["first_failure_time"], r["classification"]["counterexample"]] for out, r in nonsync]
    tables = [table, {"title": "Runs that did not synchronize by t_end",
                      "columns": ["run", "gains", "state", "cell", f"state after {cfg.confirm_factor:g} x t_end at dt/2",
                                  "final edge angles [deg]", "worst pair", "min margin", "first failure [s]",
                                  "counterexample"], "rows": ns_rows}]
    # one figure per distinct (graph, state) of the settled / confirmed cases, counterexamples first
    shown, cases = set(), []
    ordered = sorted(nonsync, key=lambda x: (not x[1]["classification"]["counterexample"],
                                             not x[1]["classification"]["confirmed_equilibrium"], x[1]["index"]))
    for out, r in ordered:
        key = (r["graph"], r["sync"]["state"], r["gain_group"])
        if key in shown or len(shown) >= MAX_CASE_FIGURES:
            continue
        shown.add(key)
        case = case_of(out, r)
        s = _series_of(case)
        fid = f"theorem2-case-{r['graph'].replace(':', '-')}-{r['index']}"
        figures.append({
            "id": fid, "title": f"{case['label']}: {_describe(r)}",
            "caption": (f"state {r['sync']['state']}; final edge angles "
                        f"{', '.join(f'{a:.1f}' for a in r['sync']['edge_angles_deg_final'])} deg; assumption worst "
                        f"pair {r['assumption']['worst_pair']} with margin {r['assumption']['min_margin']:.3f}"),
            "kind": "lines", "xlabel": "t [s]",
            "panels": [{"ylabel": "edge angle [deg]", "yscale": "linear",
                        "series": [{"label": f"{e[0]}-{e[1]}", "x": s["t"], "y": y, "style": "line"}
                                   for e, y in zip(s["edges"], s["edge_angles"])]},
                       {"ylabel": "min pair margin (dimensionless)", "yscale": "linear",
                        "series": [{"label": "margin", "x": s["t"], "y": s["margin"], "style": "line"}]}]})
        cases.append({"title": f"{case['label']}: {_describe(r)}", "json": case,
                      "replay": f"attsync-verify replay {fid}.json"})
    progress(0.85)
    verdict_rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message}
                    for r in (verdicts.get(cid) for cid in READS) if r is not None]
    progress(1.0)
    n_cx = sum(r["classification"]["counterexample"] for r in cyc.results if r.get("status") != "error")
    eq = [r for r in cyc.results if r.get("status") != "error" and r["classification"]["attracting_equilibrium"]
          and r["meets_rule"]]
    at0 = sum(r["classification"]["started_at_equilibrium"] for r in cyc.results if r.get("status") != "error")
    n_failed = sum(not r["classification"]["assumption_held_throughout"] for r in eq)
    oa = ob["assumption"]
    values = {  # the prose is report/templates/sections/theorem2.html
        "criteria": cfg.criteria.describe(), "seed": budget.seed, "level": level,
        "n_cyclic_runs": len(cyc.results), "cyclic_graphs": list(cfg.graphs), "n_tree_runs": len(trees.results),
        "tree_graphs": list(trees.config.graphs), "t_end": cfg.t_end, "dt": cfg.dt,
        "confirm_factor": cfg.confirm_factor, "n_counterexamples": n_cx, "n_equilibria": len(eq),
        "n_equilibria_assumption_failed": n_failed, "n_started_at_equilibrium": at0,
        "example": None if not eq else {
            "run": _describe(eq[0]), "edge_angles_deg": list(eq[0]["sync"]["edge_angles_deg_final"]),
            "worst_pair": eq[0]["assumption"]["worst_pair"], "min_margin": eq[0]["assumption"]["min_margin"]},
        "optimizer_runs": opt["nfev"], "optimizer_generations": gens + 1, "optimizer_min_margin": oa["min_margin"],
        "optimizer_worst_time": oa["worst_time"], "optimizer_worst_pair": oa["worst_pair"],
        "optimizer_worst_angle_deg": oa["worst_angle_deg"],
        "optimizer_synchronized": bool(ob["classification"]["synchronized"]), "optimizer_assumption": oa["holds"],
        "small_search": cyc.config.samples < 50,
    }
    return {"values": values, "figures": figures, "tables": tables, "verdicts": verdict_rows, "cases": cases}
