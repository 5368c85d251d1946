"""Evidence for Theorems 1 and 2: the bounded counterexample searches (:mod:`attsync_verify.search`).

Four named searches, each ONE in-process search (one batched simulate call per graph and batch),
shared by the claims ``theorem1.generic``, ``theorem2``, ``theorem2.without_assumption`` and the report's
Theorem 2 section:

- ``search_trees``: trees with Theorem 1's gains (the control group of Theorem 1);
- ``search_cyclic``: rings, a wheel, a complete graph, a random cyclic graph (with a 15% control
  group below the rule);
- ``search_assumption``: cyclic graphs from cones (the assumption holds at t = 0 below 45 deg);
- ``search_rings``: rings from Haar and perturbed twisted states.

Each search's results are typed rows (:class:`~attsync_verify.search.RunRow`, and
:class:`~attsync_verify.search.FailedRun` for a failed batch), read by field.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import Any

from ...search import (
    SUMMARY_COLUMNS,
    FamilyCounts,
    Row,
    RunRow,
    SearchConfig,
    case_system,
    completed,
    make_case,
    run_search,
    sample_spec,
)
from ..budget import Budget
from .base import EvidenceKind

__all__ = ["SEARCHES", "SearchPlan", "BoundedSearch", "search_config", "bounded_search", "case_system", "KINDS",
           "SUMMARY_COLUMNS", "RunRow", "FamilyCounts"]


@dataclass(frozen=True)
class SearchPlan:
    """A named bounded search: its graphs, initial-state kinds (None: all), control-group fraction, and its
    per-level ``(samples, t_end)`` (read with :meth:`~attsync_verify.ledger.budget.Budget.pick`)."""

    graphs: tuple[str, ...]
    sizes: Mapping[str, tuple[int, float]]
    below_rule_fraction: float = 0.15
    inits: tuple[str, ...] | None = None


#: name -> the plan of the bounded search ``search_<name>``.
SEARCHES: dict[str, SearchPlan] = {
    "trees": SearchPlan(graphs=("paper-tree", "path:6", "star:6", "random:7:0"), below_rule_fraction=0.0,
                        sizes={"quick": (8, 100.0), "default": (48, 150.0), "thorough": (400, 200.0)}),
    "cyclic": SearchPlan(graphs=("ring:5", "ring:8", "wheel:6", "complete:5", "random:8:2"),
                         sizes={"quick": (10, 60.0), "default": (150, 150.0), "thorough": (1000, 200.0)}),
    "assumption": SearchPlan(graphs=("ring:6", "wheel:6", "complete:5", "random:8:2"), below_rule_fraction=0.0,
                             inits=("cone", "cone-perturbed"),
                             sizes={"quick": (12, 60.0), "default": (176, 150.0), "thorough": (800, 200.0)}),
    "rings": SearchPlan(graphs=("ring:5", "ring:6", "ring:7"), below_rule_fraction=0.0,
                        inits=("haar", "twisted-perturbed"),
                        sizes={"quick": (6, 40.0), "default": (24, 80.0), "thorough": (240, 200.0)}),
}


def search_config(name: str, budget: Budget) -> SearchConfig:
    """The :class:`SearchConfig` of the named bounded search under ``budget`` (its level's sizes, its seed)."""
    plan = SEARCHES[name]
    samples, t_end = budget.pick(plan.sizes)
    extra: dict[str, Any] = {} if plan.inits is None else {"inits": plan.inits}
    return SearchConfig(graphs=plan.graphs, samples=samples, seed=budget.seed, t_end=t_end, dt=0.05,
                        sample_dt=0.25, delays=(1.0,), batch_size=max(1, -(-samples // len(plan.graphs))),
                        confirm="non-sync", below_rule_fraction=plan.below_rule_fraction, **extra)


@dataclass(frozen=True)
class BoundedSearch:
    """One bounded search: its name, configuration, every result row (in index order) and the per-family
    summary."""

    name: str
    config: SearchConfig
    results: tuple[Row, ...]
    summary: Mapping[str, FamilyCounts]

    @property
    def runs(self) -> list[RunRow]:
        """The runs that completed (failed batches left out)."""
        return completed(self.results)

    def case_of(self, row: RunRow) -> dict[str, Any]:
        """The replayable ``search-case`` of one of its runs."""
        return make_case(self.config, sample_spec(self.config, row.index), row)

    def summary_json(self) -> dict[str, dict[str, Any]]:
        """The summary as plain data (one object per family, the columns by their JSON names)."""
        return {k: v.to_json() for k, v in self.summary.items()}

    def attracting_equilibria(self) -> list[RunRow]:
        """Runs with rule gains that settled at a confirmed unsynchronized equilibrium from a state that was
        not one."""
        return [r for r in self.runs if r.classification.attracting_equilibrium and r.meets_rule]

    def counterexamples(self) -> list[RunRow]:
        """Runs the search classifies as counterexamples to Theorem 2."""
        return [r for r in self.runs if r.classification.counterexample]

    def started_at_equilibrium(self) -> list[RunRow]:
        """Runs that began exactly at an equilibrium at rest."""
        return [r for r in self.runs if r.classification.started_at_equilibrium]

    def non_synchronizing(self) -> list[RunRow]:
        """Runs that had not synchronized by ``t_end``."""
        return [r for r in self.runs if r.classification.non_synchronizing]


def bounded_search(name: str, budget: Budget, progress: Callable[[float], None] | None = None) -> BoundedSearch:
    """Run the named bounded search (in-process) under ``budget`` (``progress``: the completed fraction)."""
    out = run_search(search_config(name, budget), progress=progress)
    return BoundedSearch(name=name, config=out.config, results=tuple(out.results),
                         summary=MappingProxyType(dict(out.summary)))


def _kind(name: str, title: str, cost: float) -> EvidenceKind:
    def compute(budget: Budget, progress: Callable[[float], None]) -> BoundedSearch:
        return bounded_search(name, budget, progress)

    compute.__name__ = f"compute_search_{name}"
    return EvidenceKind(f"search_{name}", compute, title=title, cost=cost)


KINDS = (
    _kind("trees", "bounded search over trees (Theorem 1's gains)", 1.0),
    _kind("cyclic", "bounded search over cyclic graphs (rule gains and a control group below the rule)", 2.0),
    _kind("assumption", "bounded search over cyclic graphs from cones (the assumption at t = 0)", 1.5),
    _kind("rings", "bounded search on rings from Haar and perturbed twisted states", 0.5),
)
