"""Evidence for the stability claims and section: the stability charts of the paper's parameters
on the paper's tree and two rings, and nonlinear-simulation markers at chart points.

- ``stability_charts``: one :func:`~attsync_verify.analysis.stability_chart.stability_chart` per
  network of :data:`CHART_NETWORKS` (delays: :data:`QUICK_DELAYS` at the quick level, else
  :data:`DEFAULT_DELAYS`; 9 gain scales at the quick level, else 16; the ``K_D,i = c I`` scan
  except at the quick level);
- ``stability_markers``: nonlinear runs at up to 4 chart points per delay (the paper's tree at
  the default level, every network at the thorough level; none at the quick level).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...analysis.stability_chart import (DEFAULT_DELAYS, QUICK_DELAYS, Evaluator, chart_c_values, nonlinear_markers,
                                         pick_markers, stability_chart)
from ...core.network import network_from
from ...core.system import PAPER_INERTIA, System
from ..budget import Budget
from .base import EvidenceKind, FrozenDict, freeze

__all__ = ["CHART_NETWORKS", "StabilityCharts", "StabilityMarkers", "paper_system", "chart_delays", "KINDS"]

CHART_NETWORKS = ("paper-tree", "ring:5", "ring:6")


def paper_system(topology: str = "paper-tree", delay: float = 1.0, K_D=0.0) -> System:
    """The paper's bodies and gains (H, k_v = 5, k_P = 20, P = 5 I) on a named topology."""
    return System.build(network_from(topology), inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D=K_D,
                        delay=delay)


def chart_delays(budget: Budget) -> tuple:
    return QUICK_DELAYS if budget.level == "quick" else DEFAULT_DELAYS


@dataclass(frozen=True)
class StabilityCharts:
    """One chart per network (``charts[topology]``, a frozen chart dict) at ``delays``."""

    delays: tuple
    uniform: bool
    charts: FrozenDict


@dataclass(frozen=True)
class StabilityMarkers:
    """Nonlinear verdicts at chart points: ``markers[topology]`` is a tuple of marker dicts."""

    markers: FrozenDict


def compute_charts(budget: Budget, progress) -> StabilityCharts:
    quick = budget.level == "quick"
    delays = chart_delays(budget)
    charts = {}
    for k, topo in enumerate(CHART_NETWORKS):
        system = paper_system(topo)
        ev = Evaluator(system)
        cs = chart_c_values(system.gains.k_P, count=9 if quick else 16)
        charts[topo] = stability_chart(system, delays, c_values=cs, uniform=not quick, evaluator=ev)
        progress((k + 1) / len(CHART_NETWORKS))
    return StabilityCharts(delays=tuple(delays), uniform=not quick, charts=freeze(charts))


def compute_markers(budget: Budget, progress, *, stability_charts: StabilityCharts) -> StabilityMarkers:
    out = {}
    for topo in CHART_NETWORKS:
        with_markers = budget.level == "thorough" or (topo == "paper-tree" and budget.level == "default")
        if not with_markers:
            out[topo] = ()
            continue
        ch = stability_charts.charts[topo]
        cs, Z = list(ch["c_values"]), np.asarray(ch["abscissa"])
        marks = []
        system = paper_system(topo)
        for j, row in enumerate(ch["rows"]):
            pick = pick_markers(cs, Z[:, j], row["c_min_degree_scaled"], row["theorem1_c"], 100.0)
            if pick:
                marks += nonlinear_markers(system, row["delay"], [cs[k] for k in pick], [Z[k, j] for k in pick],
                                           seed=budget.seed)
        out[topo] = marks
    return StabilityMarkers(markers=freeze(out))


KINDS = (
    EvidenceKind("stability_charts", compute_charts, title="stability charts of the paper's parameters", cost=3.0),
    EvidenceKind("stability_markers", compute_markers, ("stability_charts",),
                 title="nonlinear runs at chart points", cost=1.0),
)
