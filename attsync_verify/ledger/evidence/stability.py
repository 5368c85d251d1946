"""Evidence for the stability claims and section: the stability charts of the paper's parameters on the
paper's tree and two rings, nonlinear-simulation markers at chart points, and the rightmost roots of the
paper's tree at T = 1 (both methods, and the collocation's convergence).

- ``stability_charts``: one :func:`~attsync_verify.analysis.stability_chart.stability_chart` per network of
  :data:`CHART_NETWORKS` (:data:`CHART_LEVELS`: the delays, the number of gain scales and whether the
  ``K_D,i = c I`` scan runs, per budget level);
- ``stability_markers``: nonlinear runs at up to 4 chart points per delay, on the networks of
  :data:`MARKER_NETWORKS` (none at the quick level, the paper's tree at the default level, every network at
  the thorough level);
- ``stability_roots``: the rightmost roots of the paper's tree at T = 1 s with K_D = 0 and with the rule, by
  collocation and bordered Newton, the collocation's convergence per order (:data:`ROOTS_LEVELS`) and the
  characteristic matrix typeset by sympy.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any, TypeVar, cast

import numpy as np
from numpy.typing import NDArray

from ...analysis import stability as st
from ...analysis.stability_chart import (
    DEFAULT_DELAYS,
    QUICK_DELAYS,
    Evaluator,
    chart_c_values,
    nonlinear_markers,
    pick_markers,
    stability_chart,
)
from ...core.network import named_topology
from ...core.system import System, paper_system
from ..budget import Budget
from .base import EvidenceKind, FrozenDict, freeze

__all__ = ["PAPER_TREE", "CHART_NETWORKS", "CHART_LEVELS", "MARKER_NETWORKS", "ROOTS_LEVELS", "ROOT_GAINS",
           "ChartLevel", "ChartRow", "StabilityChart", "Marker", "StabilityCharts", "StabilityMarkers", "RootsLevel",
           "GainRoots", "ConvergenceSeries", "StabilityRoots", "paper_on", "chart_delays", "record_as", "KINDS"]

R = TypeVar("R")

PAPER_TREE = "paper-tree"
#: the chart's networks: the paper's tree and two rings
CHART_NETWORKS = (PAPER_TREE, "ring:5", "ring:6")


def paper_on(topology: str, delay: float = 1.0, K_D: Any = 0.0) -> System:
    """:func:`~attsync_verify.core.system.paper_system` on a named topology (``K_D`` default 0: the chart's
    base, whose gain scale sets ``K_D``)."""
    return paper_system(named_topology(topology), K_D=K_D, delay=delay)


@dataclass(frozen=True)
class ChartLevel:
    """How large a stability chart is at one budget level."""

    delays: tuple[float, ...]
    c_count: int      # gain scales c (0 and c_count - 1 log-spaced values)
    uniform: bool     # whether the K_D,i = c I scan runs too


#: Per budget level: the chart's delays, its number of gain scales and the ``K_D,i = c I`` scan.
CHART_LEVELS = {"quick": ChartLevel(QUICK_DELAYS, 9, False), "default": ChartLevel(DEFAULT_DELAYS, 16, True),
                "thorough": ChartLevel(DEFAULT_DELAYS, 16, True)}
#: Per budget level: the networks whose charts get nonlinear markers.
MARKER_NETWORKS: Mapping[str, tuple[str, ...]] = {"quick": (), "default": (PAPER_TREE,),
                                                  "thorough": CHART_NETWORKS}


def chart_delays(budget: Budget) -> tuple[float, ...]:
    """The chart's delays at the budget's level."""
    return budget.pick(CHART_LEVELS).delays


def record_as(cls: type[R], data: Mapping[str, Any], **override: Any) -> R:
    """An instance of the dataclass ``cls`` from a plain record (of the analysis layer, or a case), field by
    field: each field is the record's entry of the same name unless ``override`` gives it (a missing entry is
    a KeyError naming it; extra entries are ignored). The one place where a record becomes typed evidence."""
    return cls(**{f.name: override[f.name] if f.name in override else data[f.name] for f in fields(cast(Any, cls))})


@dataclass(frozen=True)
class ChartRow:
    """One delay of a stability chart (:func:`~attsync_verify.analysis.stability_chart.stability_chart`)."""

    delay: float
    theorem1_c: float
    theorem1_c_uniform: float
    c_min_degree_scaled: float
    crossing_frequency: float
    c_min_uniform: float | None
    crossing_frequency_uniform: float | None
    ratio_degree_scaled: float
    ratio_uniform: float | None
    stable_set_is_interval: bool
    abscissa_theorem1: float
    abscissa_kd0: float
    zero_roots_theorem1: int
    zero_roots_simple: bool
    c_min_confirmed: bool


@dataclass(frozen=True)
class Marker:
    """A nonlinear run at a chart point (:func:`~attsync_verify.analysis.stability_chart.nonlinear_markers`)."""

    delay: float
    c: float
    abscissa: float
    verdict: str            # decays | grows | diverged
    sync_error_ratio: float
    predicted_ratio: float
    t_end: float
    dt: float
    decisive: bool
    agrees: bool


@dataclass(frozen=True)
class StabilityChart:
    """The stability chart of one network over (delay, gain scale c), ``K_D,i = c |N_i| I``: ``abscissa`` is
    ``(len(c_values), len(delays))``, the spectral abscissa at each point; one :class:`ChartRow` per delay."""

    network: str
    n: int
    edges: tuple
    k_P: float
    k_v: float
    delays: tuple[float, ...]
    c_values: tuple[float, ...]
    abscissa: NDArray[np.float64]
    rows: tuple[ChartRow, ...]
    collocation_order: str


@dataclass(frozen=True)
class StabilityCharts:
    """One chart per network of :data:`CHART_NETWORKS` (``charts[topology]``) at ``delays``."""

    delays: tuple[float, ...]
    uniform: bool
    charts: Mapping[str, StabilityChart]


@dataclass(frozen=True)
class StabilityMarkers:
    """Nonlinear verdicts at chart points: ``markers[topology]`` (empty where none ran)."""

    markers: Mapping[str, tuple[Marker, ...]]


def compute_charts(budget: Budget, progress: Callable[[float], None]) -> StabilityCharts:
    level = budget.pick(CHART_LEVELS)
    charts = {}
    for k, topo in enumerate(CHART_NETWORKS):
        system = paper_on(topo)
        cs = chart_c_values(system.gains.k_P, count=level.c_count)
        ch = stability_chart(system, level.delays, c_values=cs, uniform=level.uniform, evaluator=Evaluator(system))
        charts[topo] = record_as(StabilityChart, ch, edges=freeze(ch["edges"]), delays=tuple(ch["delays"]),
                               c_values=tuple(ch["c_values"]), abscissa=freeze(np.asarray(ch["abscissa"])),
                               rows=tuple(record_as(ChartRow, r) for r in ch["rows"]))
        progress((k + 1) / len(CHART_NETWORKS))
    return StabilityCharts(delays=tuple(level.delays), uniform=level.uniform, charts=FrozenDict(charts))


def compute_markers(budget: Budget, progress: Callable[[float], None], *,
                    stability_charts: StabilityCharts) -> StabilityMarkers:
    with_markers = budget.pick(MARKER_NETWORKS)
    # one start for every run of the kind (the same attitudes at every chart point), from the kind's stream
    seed = int(budget.rng("stability_markers").integers(2**63))
    out: dict[str, tuple[Marker, ...]] = {}
    for k, topo in enumerate(CHART_NETWORKS):
        marks: list[Marker] = []
        if topo in with_markers:
            ch = stability_charts.charts[topo]
            cs, Z = list(ch.c_values), ch.abscissa
            system = paper_on(topo)
            for j, row in enumerate(ch.rows):
                pick = pick_markers(cs, Z[:, j], row.c_min_degree_scaled, row.theorem1_c, 100.0)
                if pick:
                    marks += [record_as(Marker, m) for m in nonlinear_markers(
                        system, row.delay, [cs[i] for i in pick], [Z[i, j] for i in pick], seed=seed)]
        out[topo] = tuple(marks)
        progress((k + 1) / len(CHART_NETWORKS))
    return StabilityMarkers(markers=FrozenDict(out))


# ---------------------------------------------------------------- roots of the paper's tree at T = 1

@dataclass(frozen=True)
class RootsLevel:
    """The collocation orders of the ``stability_roots`` evidence at one budget level."""

    order: int                          # of the rightmost roots
    convergence_orders: tuple[int, ...]
    reference_order: int = 30


#: Per budget level: the collocation order of the roots and the orders of the convergence series.
ROOTS_LEVELS = {"quick": RootsLevel(16, (2, 3, 4, 6, 8)), "default": RootsLevel(24, (2, 3, 4, 5, 6, 8, 10, 12, 16)),
                "thorough": RootsLevel(24, (2, 3, 4, 5, 6, 8, 10, 12, 16))}
#: The two gains of the paper's tree at T = 1 s: K_D = 0 (simulation 1) and the rule (simulation 2).
ROOT_GAINS: tuple[tuple[str, Any], ...] = (("sim1", 0.0), ("sim2", "theorem1"))


@dataclass(frozen=True)
class GainRoots:
    """The rightmost roots of the paper's tree at T = 1 s for one gain (``name`` of :data:`ROOT_GAINS`)."""

    name: str
    roots: tuple[complex, ...]         # bordered Newton
    collocation: tuple[complex, ...]   # the collocation estimates they were refined from
    sigma_min: tuple[float, ...]       # relative smallest singular value of Delta at each root
    abscissa: float
    zero_roots: int
    nullity: int                       # of Delta(0)
    algebraically_simple: bool


@dataclass(frozen=True)
class ConvergenceSeries:
    """The collocation error of the 4 rightmost roots against the refined roots, per order N."""

    name: str
    orders: tuple[int, ...]
    collocation_error: tuple[float, ...]


@dataclass(frozen=True)
class StabilityRoots:
    """The rightmost roots of the paper's tree at T = 1 s by both methods (one :class:`GainRoots` per gain of
    :data:`ROOT_GAINS`, at collocation order ``order``), the collocation's convergence, and the characteristic
    matrix Delta(s) as MathML (sympy)."""

    order: int
    gains: tuple[GainRoots, ...]
    convergence: tuple[ConvergenceSeries, ...]
    characteristic_matrix_mathml: str


def compute_roots(budget: Budget, progress: Callable[[float], None]) -> StabilityRoots:
    from ...analysis.symbolic.mathml import characteristic_matrix_mathml  # sympy: imported only here

    level = budget.pick(ROOTS_LEVELS)
    gains, series = [], []
    for k, (name, K_D) in enumerate(ROOT_GAINS):
        system = paper_on(PAPER_TREE, 1.0, K_D=K_D)
        rs = st.rightmost_roots(system, order=level.order, count=4)
        z = rs.zero_roots
        gains.append(GainRoots(name=name, roots=tuple(rs.roots), collocation=tuple(rs.collocation),
                               sigma_min=tuple(rs.sigma_min), abscissa=float(rs.abscissa), zero_roots=z["count"],
                               nullity=z["nullity_of_Delta0"], algebraically_simple=bool(z["algebraically_simple"])))
        tab = st.convergence_table(system, orders=level.convergence_orders, reference_order=level.reference_order)
        rows = tab["rows"]
        series.append(ConvergenceSeries(name=name, orders=tuple(level.convergence_orders),
                                        collocation_error=tuple(r["collocation_error"] for r in rows)))
        progress((k + 1) / (len(ROOT_GAINS) + 1))
    return StabilityRoots(order=level.order, gains=tuple(gains), convergence=tuple(series),
                          characteristic_matrix_mathml=characteristic_matrix_mathml())


KINDS = (
    EvidenceKind("stability_charts", compute_charts, title="stability charts of the paper's parameters", cost=3.0),
    EvidenceKind("stability_markers", compute_markers, ("stability_charts",),
                 title="nonlinear runs at chart points", cost=1.0),
    EvidenceKind("stability_roots", compute_roots, title="rightmost roots of the paper's tree at T = 1 s, both methods",
                 cost=0.5),
)
