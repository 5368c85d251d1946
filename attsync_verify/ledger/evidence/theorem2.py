"""Evidence for Theorem 2 beyond the bounded searches: the optimizer, and the time series of chosen runs.

- ``theorem2_optimizer``: differential evolution (:func:`~attsync_verify.search.optimize_search`) on
  ``ring:6`` over initial attitudes within 44 deg of a common one (every pairwise angle below 90 deg:
  the assumption holds at t = 0) and initial velocities up to 0.5 rad/s, rule gains, T = 1, with two
  objectives: ``sync`` (drives toward a run that keeps the assumption and does not synchronize: a
  Theorem 2 counterexample; claim ``theorem2.optimizer``) and ``margin`` (drives the assumption's margin
  down along the run; the Theorem 2 section's figure). Each objective has its own random stream
  (``budget.rng("theorem2_optimizer/<objective>")``).
- ``theorem2_series``: the margin and edge angles over time of the runs the Theorem 2 section draws,
  re-simulated once (sampled every second): representative runs of ``search_cyclic``, the margin
  optimizer's best run, and the unsynchronized runs of ``search_cyclic`` and ``search_trees`` (one per
  graph, state and gain group, counterexamples first, at most :data:`MAX_CASE_FIGURES`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...analysis.theorem2 import pair_margins
from ...core.metrics import edge_angles
from ...search import Row, RunRow, SearchCase, SearchConfig, case_label, completed, make_case, optimize_search
from ..budget import Budget
from .base import EvidenceKind, freeze
from .searches import BoundedSearch

__all__ = ["OPTIMIZER_SIZES", "OPTIMIZER_GRAPH", "OPTIMIZER_ALPHA_DEG", "OPTIMIZER_W_MAX", "OptimizerRun",
           "Theorem2Optimizer", "RunSeries", "Representative", "CaseRun", "Theorem2Series", "REPRESENTATIVE_KINDS",
           "MAX_CASE_FIGURES", "KINDS"]

#: level -> (generations after the first, population asked of scipy, t_end [s]) of each optimization
OPTIMIZER_SIZES = {"quick": (1, 18, 60.0), "default": (3, 36, 100.0), "thorough": (3, 36, 100.0)}
OPTIMIZER_GRAPH = "ring:6"
OPTIMIZER_ALPHA_DEG = 44.0
OPTIMIZER_W_MAX = 0.5
#: the kinds of representative runs, in the order they are looked for
REPRESENTATIVE_KINDS = ("held-sync", "eventually", "equilibrium")
MAX_CASE_FIGURES = 4
SERIES_SAMPLE_DT = 1.0


@dataclass(frozen=True)
class OptimizerRun:
    """One optimization: its objective, the search it ran in (``config``: graph, horizon, step, criteria,
    seed), the generations asked (each one batch after the first), the population, the objective's best
    value, the best row, every row, and every run's sample (``specs``, by index: for its case)."""

    objective: str
    config: SearchConfig
    generations: int
    population: int
    fun: float
    best: Row
    results: tuple[Row, ...]
    specs: Mapping[int, Mapping[str, Any]]

    @property
    def graph(self) -> str:
        return self.config.graphs[0]

    @property
    def runs(self) -> list[RunRow]:
        """The runs that completed."""
        return completed(self.results)

    @property
    def best_run(self) -> RunRow | None:
        """The best run, when it completed."""
        return self.best if isinstance(self.best, RunRow) else None

    @property
    def nfev(self) -> int:
        """Runs evaluated."""
        return len(self.results)

    def case_of(self, row: RunRow) -> dict[str, Any]:
        """The replayable ``search-case`` of one of its runs."""
        return make_case(self.config, dict(self.specs[row.index]), row)


@dataclass(frozen=True)
class Theorem2Optimizer:
    """The two optimizations (objectives ``sync`` and ``margin``) on the same graph and cone."""

    graph: str
    alpha_deg: float
    w_max: float
    seed: int
    sync: OptimizerRun
    margin: OptimizerRun

    @property
    def optimizations(self) -> tuple[OptimizerRun, OptimizerRun]:
        return (self.sync, self.margin)


def optimizer_config(budget: Budget) -> SearchConfig:
    """The search an optimization runs in: ``ring:6``, T = 1, its level's horizon, confirmation of candidates."""
    t_end = budget.pick(OPTIMIZER_SIZES)[2]
    return SearchConfig(graphs=(OPTIMIZER_GRAPH,), samples=1, seed=budget.seed, t_end=t_end, dt=0.05, sample_dt=0.25,
                        delays=(1.0,), confirm="candidates")


def _optimize(budget: Budget, objective: str) -> OptimizerRun:
    generations, population, _ = budget.pick(OPTIMIZER_SIZES)
    cfg = optimizer_config(budget)
    out = optimize_search(cfg, OPTIMIZER_GRAPH, objective=objective, generations=generations, population=population,
                          alpha_deg=OPTIMIZER_ALPHA_DEG, w_max=OPTIMIZER_W_MAX,
                          rng=budget.rng(f"theorem2_optimizer/{objective}"))
    specs = {k: freeze(v) for k, v in out.specs.items()}
    return OptimizerRun(objective=objective, config=cfg, generations=generations, population=population, fun=out.fun,
                        best=out.best, results=out.results, specs=MappingProxyType(specs))


def compute_optimizer(budget: Budget, progress: Callable[[float], None]) -> Theorem2Optimizer:
    runs = []
    for k, objective in enumerate(("sync", "margin")):
        runs.append(_optimize(budget, objective))
        progress((k + 1) / 2)
    return Theorem2Optimizer(graph=OPTIMIZER_GRAPH, alpha_deg=OPTIMIZER_ALPHA_DEG, w_max=OPTIMIZER_W_MAX,
                             seed=budget.seed, sync=runs[0], margin=runs[1])


# ----------------------------------------------------------------------------- the time series

@dataclass(frozen=True)
class RunSeries:
    """One run re-simulated (sampled every :data:`SERIES_SAMPLE_DT` s): the assumption's margin (min over all
    pairs of ``lambda_min(R_l^T R_i + R_i^T R_l)``), the largest edge angle [deg] and every edge's angle
    [deg] (one row per edge of ``edges``, 1-based) at the times ``t``."""

    t: NDArray[np.float64]
    margin: NDArray[np.float64]
    max_angle: NDArray[np.float64]
    edge_angles: NDArray[np.float64]
    edges: tuple[tuple[int, int], ...]


def series_of(case: dict[str, Any]) -> RunSeries:
    """Re-simulate a ``search-case`` (its step and horizon, sampled every second): its :class:`RunSeries`."""
    c = SearchCase.from_json(case)
    tr = c.trajectory(sample_dt=SERIES_SAMPLE_DT)
    M = pair_margins(tr.R)
    iu = np.triu_indices(M.shape[-1], k=1)
    ang = np.degrees(edge_angles(tr.R, c.system.network))
    return RunSeries(t=freeze(np.asarray(tr.t, dtype=float)), margin=freeze(M[:, iu[0], iu[1]].min(axis=-1)),
                     max_angle=freeze(ang.max(axis=-1)), edge_angles=freeze(np.ascontiguousarray(ang.T)),
                     edges=tuple((int(a), int(b)) for a, b in c.system.network.edge_labels()))


@dataclass(frozen=True)
class Representative:
    """A representative run of ``search_cyclic``: its kind (:data:`REPRESENTATIVE_KINDS`), row and series."""

    kind: str
    row: RunRow
    series: RunSeries


@dataclass(frozen=True)
class CaseRun:
    """An unsynchronized run drawn with its case: the search it came from, its row, its case's label, the
    case (plain JSON, replayable) and its series."""

    search: str
    row: RunRow
    label: str
    case: Mapping[str, Any]
    series: RunSeries


@dataclass(frozen=True)
class Theorem2Series:
    """The runs the Theorem 2 section draws: representatives, the margin optimizer's best run (None when it
    failed) and the unsynchronized cases."""

    representatives: tuple[Representative, ...]
    optimizer_best: RunSeries | None
    cases: tuple[CaseRun, ...]


_TESTS: dict[str, Callable[[RunRow], bool]] = {
    "held-sync": lambda r: r.classification.cell == "held/sync" and r.init.kind.startswith("cone"),
    "eventually": lambda r: r.assumption.holds == "eventually" and r.classification.synchronized,
    "equilibrium": lambda r: r.classification.attracting_equilibrium and r.family == "ring",
}


def representative_kind(r: RunRow) -> str | None:
    """What a representative run shows: the first of held and synchronized, held eventually, a confirmed
    equilibrium that it is (None: none of them)."""
    if r.classification.cell == "held/sync":
        return "held-sync"
    if r.assumption.holds == "eventually":
        return "eventually"
    return "equilibrium" if r.classification.confirmed_equilibrium else None


def _representatives(search: BoundedSearch) -> list[RunRow]:
    """The first run (rule gains) of each kind's test: held and synchronized from a cone; failed early, held
    later and synchronized; an attracting equilibrium on a ring."""
    picks = []
    for kind in REPRESENTATIVE_KINDS:
        row = next((r for r in search.runs if r.meets_rule and _TESTS[kind](r)), None)
        if row is not None:
            picks.append(row)
    return picks


def compute_series(budget: Budget,  # noqa: ARG001  (the planner passes every kind its budget; the series need none)
                   progress: Callable[[float], None], *, search_cyclic: BoundedSearch, search_trees: BoundedSearch,
                   theorem2_optimizer: Theorem2Optimizer) -> Theorem2Series:
    reps = []
    for r in _representatives(search_cyclic):
        kind = representative_kind(r)
        if kind is not None:
            reps.append(Representative(kind=kind, row=r, series=series_of(search_cyclic.case_of(r))))
    progress(0.3)
    opt = theorem2_optimizer.margin
    best = opt.best_run
    best_series = series_of(opt.case_of(best)) if best is not None and best.status == "ok" else None
    progress(0.5)
    nonsync = [(s, r) for s in (search_cyclic, search_trees) for r in s.non_synchronizing()]
    ordered = sorted(nonsync, key=lambda x: (not x[1].classification.counterexample,
                                             not x[1].classification.confirmed_equilibrium, x[1].index))
    shown: set[tuple[str, str, str]] = set()
    cases = []
    for s, r in ordered:
        key = (r.graph, r.sync.state, r.gain_group)
        if key in shown or len(shown) >= MAX_CASE_FIGURES:
            continue
        shown.add(key)
        case = s.case_of(r)
        cases.append(CaseRun(search=s.name, row=r, label=case_label(r), case=freeze(case), series=series_of(case)))
    progress(1.0)
    return Theorem2Series(representatives=tuple(reps), optimizer_best=best_series, cases=tuple(cases))


KINDS = (
    EvidenceKind("theorem2_optimizer", compute_optimizer,
                 title="differential evolution toward a Theorem 2 counterexample and toward a failing assumption",
                 cost=1.0),
    EvidenceKind("theorem2_series", compute_series, ("search_cyclic", "search_trees", "theorem2_optimizer"),
                 title="time series of the runs the Theorem 2 section draws", cost=0.5),
)
