"""Report section: Theorem 2's assumption along trajectories and the counterexample search.

Reads its evidence's fields and its claims' verdict rows only (the searches ``search_cyclic`` and
``search_trees``, the optimizer ``theorem2_optimizer`` and the re-simulated runs ``theorem2_series``): the
four-cell table per graph family, the assumption's margin over time for representative runs and the
optimizer's best run, and the unsynchronized runs with a figure each (edge angles and margin over time).
Its prose and the figures' captions are ``report/templates/sections/theorem2.html`` over ``values``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..budget import Budget
from ..claims import ClaimResult
from ..evidence.searches import SUMMARY_COLUMNS, BoundedSearch, RunRow
from ..evidence.theorem2 import RunSeries, Theorem2Optimizer, Theorem2Series
from ..schema import round_sig

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute", "describe"]

SECTION_ID = "theorem2"
TITLE = "Theorem 2 on cyclic graphs: where the assumption fails, and a counterexample search"
ORDER = 40
REQUIRES = ("search_cyclic", "search_trees", "theorem2_optimizer", "theorem2_series")
READS = ("theorem1", "theorem2", "theorem2.without_assumption", "theorem2.optimizer")

#: legend of each representative run's kind (evidence ``theorem2_series``)
KIND_LABELS = {"held-sync": "assumption held, synchronized",
               "eventually": "assumption failed early, held later, synchronized",
               "equilibrium": "assumption never held, settled unsynchronized equilibrium"}


def describe(r: RunRow) -> str:
    """One run of a search in words: graph, index, initial state and its parameters, gains, delay."""
    extra = "".join(f", {k} {v:.3g}" if isinstance(v, float) else f", {k} {v}" for k, v in r.init.parameters())
    return f"{r.graph} #{r.index} ({r.init.kind}{extra}; K_D = {r.K_D_factor:g} x rule, T = {r.delay:g} s)"


def _pair(pair: tuple[int, int] | None) -> str:
    return str(None if pair is None else list(pair))


def _angles(values: Any) -> str:
    return ", ".join(f"{a:.1f}" for a in values)


def _line(label: str, x: Any, y: Any, style: str = "line") -> dict[str, Any]:
    return {"label": label, "x": list(x), "y": list(y), "style": style}


def _margin_figure(runs: list[tuple[str, RunSeries]], t_end: float) -> dict[str, Any]:
    zero = [_line("0", [0.0, t_end], [0.0, 0.0], "dashed")] if runs else []
    return {
        "id": "theorem2-margin", "title": "The assumption's margin over time (representative runs)",
        "kind": "lines", "xlabel": "t [s]",
        "panels": [{"ylabel": "min pair margin 2 cos(theta) (dimensionless)", "yscale": "linear",
                    "series": [_line(lab, s.t.tolist(), s.margin.tolist()) for lab, s in runs] + zero},
                   {"ylabel": "max edge angle [deg]", "yscale": "log",
                    "series": [_line(lab, s.t.tolist(), [max(v, 1e-6) for v in s.max_angle.tolist()])
                               for lab, s in runs]}]}


def _case_figure(fid: str, title: str, s: RunSeries) -> dict[str, Any]:
    return {"id": fid, "title": title, "kind": "lines", "xlabel": "t [s]",
            "panels": [{"ylabel": "edge angle [deg]", "yscale": "linear",
                        "series": [_line(f"{e[0]}-{e[1]}", s.t.tolist(), y.tolist())
                                   for e, y in zip(s.edges, s.edge_angles, strict=True)]},
                       {"ylabel": "min pair margin (dimensionless)", "yscale": "linear",
                        "series": [_line("margin", s.t.tolist(), s.margin.tolist())]}]}


def compute(budget: Budget, progress: Callable[[float], None], *, verdicts: Mapping[str, ClaimResult],
            search_cyclic: BoundedSearch, search_trees: BoundedSearch, theorem2_optimizer: Theorem2Optimizer,
            theorem2_series: Theorem2Series) -> dict[str, Any]:
    cyc, trees, series = search_cyclic, search_trees, theorem2_series
    cfg = cyc.config
    progress(0.6)
    rows = [[fam, ", ".join(row.graphs)] + [row.column(c) for c in SUMMARY_COLUMNS]
            for out in (cyc, trees) for fam, row in out.summary.items()]
    table = {"title": f"Four cells per family (bounded search, seed {budget.seed}, level {budget.level})",
             "columns": ["family", "graphs", *SUMMARY_COLUMNS], "rows": rows}
    opt = theorem2_optimizer.margin
    ob = opt.best_run
    # the margin figure's runs as (legend label, series); its caption (the template) names each run
    drawn: list[tuple[str, RunSeries]] = []
    margin_runs, margin_optimizer = [], None
    for rep in series.representatives:
        label = f"{KIND_LABELS[rep.kind]}: {rep.row.graph} #{rep.row.index}"
        drawn.append((label, rep.series))
        margin_runs.append({"label": label, "run": describe(rep.row)})
    if series.optimizer_best is not None and ob is not None:
        label = f"optimizer: {opt.graph} #{ob.index}"
        drawn.append((label, series.optimizer_best))
        margin_optimizer = {"label": label, "runs": opt.nfev, "graph": opt.graph,
                            "alpha_deg": round_sig(theorem2_optimizer.alpha_deg, 6)}
    progress(0.75)
    figures = [_margin_figure(drawn, cfg.t_end)]
    nonsync = cyc.non_synchronizing() + trees.non_synchronizing()
    ns_rows = [[describe(r), r.gain_group, r.sync.state, r.classification.cell,
                r.confirm.state if r.confirm else "", _angles(r.sync.edge_angles_deg_final),
                _pair(r.assumption.worst_pair), round(float(r.assumption.min_margin or 0.0), 4),
                r.assumption.first_failure_time, r.classification.counterexample] for r in nonsync]
    columns = ["run", "gains", "state", "cell", f"state after {cfg.confirm_factor:g} x t_end at dt/2",
               "final edge angles [deg]", "worst pair", "min margin", "first failure [s]", "counterexample"]
    tables = [table, {"title": "Runs that did not synchronize by t_end", "columns": columns, "rows": ns_rows}]
    cases, case_figures = [], []
    for c in series.cases:
        r = c.row
        fid = f"theorem2-case-{r.graph.replace(':', '-')}-{r.index}"
        title = f"{c.label}: {describe(r)}"
        figures.append(_case_figure(fid, title, c.series))
        case_figures.append({"id": fid, "state": r.sync.state,
                             "edge_angles_deg": [round_sig(a, 6) for a in r.sync.edge_angles_deg_final],
                             "worst_pair": None if r.assumption.worst_pair is None else list(r.assumption.worst_pair),
                             "min_margin": round_sig(r.assumption.min_margin, 6)})
        cases.append({"title": title, "json": c.case, "replay": f"attsync-verify replay {fid}.json"})
    progress(0.85)
    verdict_rows = [{"claim": v.claim, "verdict": v.verdict, "text": v.message}
                    for v in (verdicts.get(cid) for cid in READS) if v is not None]
    eq = cyc.attracting_equilibria()
    oa = None if ob is None else ob.assumption
    values = {  # the prose and the figures' captions are report/templates/sections/theorem2.html
        "criteria": cfg.criteria.describe(), "seed": budget.seed, "level": budget.level,
        "n_cyclic_runs": len(cyc.results), "cyclic_graphs": list(cfg.graphs), "n_tree_runs": len(trees.results),
        "tree_graphs": list(trees.config.graphs), "t_end": cfg.t_end, "dt": cfg.dt,
        "confirm_factor": cfg.confirm_factor, "n_counterexamples": len(cyc.counterexamples()),
        "n_equilibria": len(eq),
        "n_equilibria_assumption_failed": sum(not r.classification.assumption_held_throughout for r in eq),
        "n_started_at_equilibrium": len(cyc.started_at_equilibrium()),
        "example": None if not eq else {
            "run": describe(eq[0]), "edge_angles_deg": list(eq[0].sync.edge_angles_deg_final),
            "worst_pair": None if eq[0].assumption.worst_pair is None else list(eq[0].assumption.worst_pair),
            "min_margin": eq[0].assumption.min_margin},
        "optimizer_runs": opt.nfev, "optimizer_generations": opt.generations + 1,
        "optimizer_min_margin": None if oa is None else oa.min_margin,
        "optimizer_worst_time": None if oa is None else oa.worst_time,
        "optimizer_worst_pair": None if oa is None or oa.worst_pair is None else list(oa.worst_pair),
        "optimizer_worst_angle_deg": None if oa is None else oa.worst_angle_deg,
        "optimizer_synchronized": bool(ob is not None and ob.classification.synchronized),
        "optimizer_assumption": None if oa is None else oa.holds,
        "small_search": cyc.config.samples < 50,
        "margin_runs": margin_runs, "margin_optimizer": margin_optimizer, "case_figures": case_figures,
    }
    progress(1.0)
    return {"values": values, "figures": figures, "tables": tables, "verdicts": verdict_rows, "cases": cases}
