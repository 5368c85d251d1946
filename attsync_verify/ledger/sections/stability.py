"""Report section: how conservative is Theorem 1? Local stability of synchronization.

Plain data only (the section schema): the stability chart per network as a heatmap with Theorem 1's
line, the bisected c_min and nonlinear-simulation markers; the ratio table; the rightmost roots of
the paper's tree at T = 1 by both methods; the collocation convergence figure. Everything comes from
the evidence ``stability_charts``, ``stability_markers`` and ``stability_roots`` (shared with the claims,
whose verdicts the section reads from the ledger); the section computes nothing. The prose and the figures'
captions are ``report/templates/sections/stability.html`` over ``values``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from typing import Any

from ..budget import Budget
from ..evidence.stability import (
    CHART_NETWORKS,
    PAPER_TREE,
    Marker,
    StabilityChart,
    StabilityCharts,
    StabilityMarkers,
    StabilityRoots,
)
from ..schema import LedgerRow, round_sig

SECTION_ID = "stability"
TITLE = "How conservative is Theorem 1? Local stability of synchronization"
ORDER = 50
REQUIRES = ("stability_charts", "stability_markers", "stability_roots")
READS = ("stability.theorem1_sufficient_local", "stability.kd0_destabilizes", "stability.conservatism")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute", "chart_heatmap"]

#: the gains of the roots evidence (``ROOT_GAINS``): (name in the roots table, name in the convergence figure)
GAIN_LABELS = {"sim1": ("K_D = 0 (paper-sim1)", "K_D = 0"),
               "sim2": ("Theorem 1, K_D,i = T k_P |N_i| I (paper-sim2)", "Theorem 1 gains")}

def _raw(v: float | None) -> float | None:
    """A figure value, raw (the chart's axes are logarithmic, not its data); None for None and non-finite."""
    return None if v is None or not math.isfinite(float(v)) else round_sig(float(v), 6)


def _chart_id(topo: str) -> str:
    """The figure id of the stability chart of network ``topo`` (its caption names the network)."""
    return f"stability-chart-{topo.replace(':', '')}"


def chart_heatmap(figure_id: str, title: str, delays: Any, c_values: Any, abscissa: Any, theorem1_c: Any,
                  c_min: Any, markers: Any) -> dict:
    """The stability chart as a heatmap figure spec (:class:`~attsync_verify.ledger.schema.HeatmapFigure`'s
    dict): true log T and symlog c axes (c = 0 keeps its row) on raw values, the abscissa
    (``len(c_values)`` rows of ``len(delays)``) on a diverging scale centred on 0 (blue: locally stable) with the
    boundary drawn, Theorem 1's line and ``c_min`` per delay, and the nonlinear ``markers``
    (``(delay, c, verdict, agrees)`` each). The report's charts and ``stability --plot`` both draw it."""
    x = [_raw(T) for T in delays]
    overlays = [
        {"label": "Theorem 1: c = T k_P", "x": x, "y": [_raw(c) for c in theorem1_c], "style": "dashed"},
        {"label": "c_min (bisection, 1e-6)", "x": x, "y": [_raw(c) for c in c_min], "style": "line"},
    ]
    marks = list(markers)
    for verdict in ("decays", "grows", "diverged"):
        pts = [m for m in marks if m[2] == verdict]
        if pts:
            overlays.append({"label": f"nonlinear run {verdict} ({sum(bool(m[3]) for m in pts)}/{len(pts)} agree)",
                             "x": [_raw(m[0]) for m in pts], "y": [_raw(m[1]) for m in pts], "style": "markers"})
    return {"id": figure_id, "title": title, "kind": "heatmap", "x": x,
            "y": [_raw(c) for c in c_values],
            "z": [[round_sig(v, 7) for v in row] for row in abscissa], "xlabel": "delay T [s]",
            "ylabel": "gain scale c (K_D,i = c |N_i| I) [N m s/rad]",
            "zlabel": "spectral abscissa [1/s] (blue: locally stable)", "overlays": overlays,
            "xscale": "log", "yscale": "symlog", "cmap": "RdBu_r", "center": 0.0}


def _heatmap(topo: str, chart: StabilityChart, markers: tuple[Marker, ...]) -> dict:
    return chart_heatmap(_chart_id(topo), f"Stability chart, {topo}", chart.delays, chart.c_values,
                         chart.abscissa.tolist(), [r.theorem1_c for r in chart.rows],
                         [r.c_min_degree_scaled for r in chart.rows],
                         [(m.delay, m.c, m.verdict, m.agrees) for m in markers])


def _ratio_rows(topo: str, chart: StabilityChart) -> list[list]:
    return [[topo, r.delay, round_sig(r.theorem1_c, 7), round_sig(r.c_min_degree_scaled, 7),
             round_sig(r.crossing_frequency, 5), round_sig(r.ratio_degree_scaled, 4),
             round_sig(r.theorem1_c_uniform, 7), round_sig(r.c_min_uniform, 7),
             round_sig(r.crossing_frequency_uniform, 5), round_sig(r.ratio_uniform, 4),
             round_sig(r.abscissa_theorem1, 5)]
            for r in chart.rows]


def _roots_table(roots: StabilityRoots) -> tuple[dict, list[dict]]:
    rows, notes = [], []
    for g in roots.gains:
        label = GAIN_LABELS[g.name][0]
        for r, c, sm in zip(g.roots, g.collocation, g.sigma_min, strict=True):
            rows.append([label, f"{r.real:.12f}", f"{abs(r.imag):.12f}", f"{abs(r - c):.1e}", f"{sm:.1e}"])
        notes.append({"gains": label, "abscissa": g.abscissa, "zero_roots": g.zero_roots, "nullity": g.nullity,
                      "algebraically_simple": g.algebraically_simple})
    return {"title": f"Rightmost roots, paper's tree, T = 1 s (collocation N = {roots.order} vs bordered Newton)",
            "columns": ["gains", "Re s", "Im s (+/-)", "|collocation - Newton|", "sigma_min(Delta)/|Delta|"],
            "rows": rows}, notes


def _convergence_figure(roots: StabilityRoots) -> dict:
    series = [{"label": GAIN_LABELS[s.name][1], "x": list(s.orders), "y": [max(e, 1e-16) for e in s.collocation_error],
               "style": "line"} for s in roots.convergence]
    return {"id": "stability-convergence", "title": "Collocation convergence (paper's tree, T = 1 s)",
            "kind": "lines", "xlabel": "collocation order N",
            "panels": [{"ylabel": "root error", "yscale": "log", "series": series}]}


def compute(budget: Budget, progress: Callable[[float], None], *, verdicts: Mapping[str, LedgerRow],
            stability_charts: StabilityCharts, stability_markers: StabilityMarkers,
            stability_roots: StabilityRoots) -> dict[str, Any]:
    del budget  # every size comes from the evidence
    figures, ratio_rows = [], []
    for k, topo in enumerate(CHART_NETWORKS):
        chart = stability_charts.charts[topo]
        # nonlinear markers: the paper's tree at the default level, every network when thorough
        figures.append(_heatmap(topo, chart, stability_markers.markers[topo]))
        ratio_rows += _ratio_rows(topo, chart)
        progress(0.25 * (k + 1))
    roots_table, notes = _roots_table(stability_roots)
    figures.append(_convergence_figure(stability_roots))
    verdict_rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message}
                    for r in (verdicts.get(cid) for cid in READS) if r is not None]
    progress(1.0)
    tree = stability_charts.charts[PAPER_TREE].rows
    finite = [r[5] for r in ratio_rows if r[5] is not None]
    values = {  # the prose and the figures' captions are report/templates/sections/stability.html
        "Delta_mathml": stability_roots.characteristic_matrix_mathml,
        "tree": [{"delay": r.delay, "theorem1_c": round_sig(r.theorem1_c, 7),
                  "c_min": round_sig(r.c_min_degree_scaled, 7), "ratio": round_sig(r.ratio_degree_scaled, 4)}
                 for r in tree],
        "min_ratio": min(finite) if finite else None, "max_ratio": max(finite) if finite else None,
        "roots": notes,
        "chart_networks": {_chart_id(topo): topo for topo in CHART_NETWORKS},  # figure id -> network
    }
    tables = [
        {"title": "Theorem 1's gain against the smallest locally stabilizing gain, per delay",
         "columns": ["network", "T [s]", "T k_P", "c_min (c |N_i| I)", "omega at c_min [rad/s]",
                     "T k_P / c_min", "T k_P max|N_i|", "c_min (c I)", "omega at c_min (c I)",
                     "T k_P max|N_i| / c_min (c I)", "abscissa at Theorem 1"],
         "rows": ratio_rows},
        roots_table,
    ]
    return {"values": values, "figures": figures, "tables": tables, "verdicts": verdict_rows}
