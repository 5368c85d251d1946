"""Report section: how conservative is Theorem 1? Local stability of synchronization.

Plain data only (the section schema): the stability chart per network as a heatmap with Theorem 1's
line, the bisected c_min and nonlinear-simulation markers; the ratio table; the rightmost roots of
the paper's tree at T = 1 by both methods; the collocation convergence table. The charts and markers
are the evidence ``stability_charts`` and ``stability_markers`` shared with the claims, whose verdicts
the section reads from the ledger.
"""

from __future__ import annotations

import math


from ...analysis import stability as st
from ..budget import Budget
from ..evidence.stability import CHART_NETWORKS, StabilityCharts, StabilityMarkers, paper_system

SECTION_ID = "stability"
TITLE = "How conservative is Theorem 1? Local stability of synchronization"
ORDER = 50
REQUIRES = ("stability_charts", "stability_markers")
READS = ("stability.theorem1_sufficient_local", "stability.kd0_destabilizes", "stability.conservatism")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute"]


def _num(x, digits: int = 7):
    if x is None:
        return None
    x = float(x)
    if not math.isfinite(x):
        return None
    return float(f"{x:.{digits}g}")


C_OFFSET = 0.1  # the heatmap's c axis is log10(C_OFFSET + c), so that c = 0 has a row


def _lc(c):
    return None if c is None or not math.isfinite(float(c)) else _num(math.log10(C_OFFSET + float(c)), 6)


def _lt(T):
    return _num(math.log10(float(T)), 6)


def _heatmap(topo: str, chart: dict, markers) -> dict:
    """Log axes (the generic renderer draws linear ones): x = log10 T, y = log10(0.1 + c)."""
    rows = chart["rows"]
    x = [_lt(T) for T in chart["delays"]]
    overlays = [
        {"label": "Theorem 1: c = T k_P", "x": x, "y": [_lc(r["theorem1_c"]) for r in rows], "style": "dashed"},
        {"label": "c_min (bisection, 1e-6)", "x": x, "y": [_lc(r["c_min_degree_scaled"]) for r in rows],
         "style": "line"},
    ]
    for verdict in ("decays", "grows", "diverged"):
        pts = [m for m in markers if m["verdict"] == verdict]
        if pts:
            overlays.append({"label": f"nonlinear run {verdict} ({sum(m['agrees'] for m in pts)}/{len(pts)} agree)",
                             "x": [_lt(m["delay"]) for m in pts], "y": [_lc(m["c"]) for m in pts],
                             "style": "markers"})
    return {"id": f"stability-chart-{topo.replace(':', '')}", "title": f"Stability chart, {topo}",
            "caption": (f"Spectral abscissa (largest real part of the non-zero characteristic roots) of the "
                        f"linearization about synchronization on {topo}, paper's bodies and gains (k_v = 5, "
                        f"k_P = 20, P_i = 5 I), K_D,i = c |N_i| I; negative = locally stable. Axes are "
                        f"logarithmic: x = log10 T, y = log10(0.1 + c) (so c = 0 is the bottom row, -1). "
                        f"Dashed: Theorem 1's sufficient line c = T k_P; solid: the bisected c_min; markers: "
                        f"nonlinear runs started 1e-3 from synchronization (one batched run per delay; on the "
                        f"rings only at the thorough level)."),
            "kind": "heatmap", "x": x, "y": [_lc(c) for c in chart["c_values"]],
            "z": [[_num(v) for v in row] for row in chart["abscissa"]], "xlabel": "log10 (delay T [s])",
            "ylabel": "log10 (0.1 + gain scale c)", "zlabel": "spectral abscissa [1/s]", "overlays": overlays}


def _roots_table(budget: Budget) -> tuple[dict, list[dict]]:
    rows, notes = [], []
    order = 16 if budget.level == "quick" else 24
    for label, K_D in (("K_D = 0 (paper-sim1)", 0.0), ("Theorem 1, K_D,i = T k_P |N_i| I (paper-sim2)", "theorem1")):
        system = paper_system("paper-tree", 1.0, K_D=K_D)
        rs = st.rightmost_roots(system, order=order, count=4)
        for r, c, sm in zip(rs.roots, rs.collocation, rs.sigma_min):
            rows.append([label, f"{r.real:.12f}", f"{abs(r.imag):.12f}", f"{abs(r - c):.1e}", f"{sm:.1e}"])
        notes.append({"gains": label, "abscissa": float(rs.abscissa), "zero_roots": rs.zero_roots["count"],
                      "nullity": rs.zero_roots["nullity_of_Delta0"],
                      "algebraically_simple": bool(rs.zero_roots["algebraically_simple"])})
    return {"title": f"Rightmost roots, paper's tree, T = 1 s (collocation N = {order} vs bordered Newton)",
            "columns": ["gains", "Re s", "Im s (+/-)", "|collocation - Newton|", "sigma_min(Delta)/|Delta|"],
            "rows": rows}, notes


def _convergence_figure(budget: Budget) -> dict:
    series = []
    for label, K_D in (("K_D = 0", 0.0), ("Theorem 1 gains", "theorem1")):
        orders = (2, 3, 4, 6, 8) if budget.level == "quick" else (2, 3, 4, 5, 6, 8, 10, 12, 16)
        tab = st.convergence_table(paper_system("paper-tree", 1.0, K_D=K_D), orders=orders, reference_order=30)
        series.append({"label": label, "x": [r["order"] for r in tab["rows"]],
                       "y": [max(r["collocation_error"], 1e-16) for r in tab["rows"]], "style": "line"})
    return {"id": "stability-convergence", "title": "Collocation convergence (paper's tree, T = 1 s)",
            "caption": ("Largest distance of the 4 rightmost collocation eigenvalues from the Newton-refined roots, "
                        "against the Chebyshev order N: spectral (geometric) convergence to rounding level."),
            "kind": "lines", "xlabel": "collocation order N",
            "panels": [{"ylabel": "root error", "yscale": "log", "series": series}]}


def compute(budget: Budget, progress, *, verdicts, stability_charts: StabilityCharts,
            stability_markers: StabilityMarkers) -> dict:
    figures, ratio_rows = [], []
    for k, topo in enumerate(CHART_NETWORKS):
        chart = stability_charts.charts[topo]
        # nonlinear markers: the paper's tree at the default level, every network when thorough
        markers = stability_markers.markers[topo]
        figures.append(_heatmap(topo, chart, markers))
        for r in chart["rows"]:
            ratio_rows.append([topo, r["delay"], _num(r["theorem1_c"]), _num(r["c_min_degree_scaled"]),
                               _num(r["crossing_frequency"], 5), _num(r["ratio_degree_scaled"], 4),
                               _num(r["theorem1_c_uniform"]), _num(r["c_min_uniform"]),
                               _num(r["crossing_frequency_uniform"], 5), _num(r["ratio_uniform"], 4),
                               _num(r["abscissa_theorem1"], 5)])
        progress(0.25 * (k + 1))
    roots_table, notes = _roots_table(budget)
    figures.append(_convergence_figure(budget))
    verdict_rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message}
                    for r in (verdicts.get(cid) for cid in READS) if r is not None]
    progress(1.0)
    tree = [r for r in ratio_rows if r[0] == "paper-tree"]
    finite = [r[5] for r in ratio_rows if r[5] is not None]
    from ...analysis.symbolic.mathml import characteristic_matrix_mathml  # sympy: imported only here

    values = {  # the prose is report/templates/sections/stability.html
        "Delta_mathml": characteristic_matrix_mathml(),
        "tree": [{"delay": r[1], "theorem1_c": r[2], "c_min": r[3], "ratio": r[5]} for r in tree],
        "min_ratio": min(finite) if finite else None, "max_ratio": max(finite) if finite else None,
        "roots": notes,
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
