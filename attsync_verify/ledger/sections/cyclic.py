"""Report section: cyclic graphs. Twisted equilibria (exact), their stability (table and chart),
basins of synchronization against Theorem 2's assumption at t = 0 (table and figure), and the
catalogue of unsynchronized equilibria found by the searches.

Reads its evidence's fields and its claims' verdict rows; computes nothing. Numbers in ``values``
and the tables; the prose and the figures' captions are ``report/templates/sections/cyclic.html``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

from ..budget import Budget
from ..evidence.cyclic import Basins, Catalogue, CountCertificate, KrawczykCertificate, RankCertificate, TwistedTable
from ..schema import LedgerRow, round_sig

SECTION_ID = "cyclic"
TITLE = "Cyclic graphs: twisted equilibria, their stability, and how often Theorem 2's assumption matters"
ORDER = 45
REQUIRES = ("twisted_table", "twisted_classification", "basins", "equilibrium_catalogue")
READS = ("cyclic.twisted_equilibrium", "cyclic.smallest_stable_twisted", "cyclic.ring4_twisted_unstable",
         "cyclic.only_q1_stable",
         "theorem2.remark_restrictive", "cyclic.sync_without_assumption",
         "theorem2.without_assumption", "stability.kd0_destabilizes")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute"]


def _twisted_table(table: TwistedTable) -> dict:
    rows = [[f"ring:{r.n}", r.q, round_sig(r.edge_angle_deg, 5), r.delay, round_sig(r.spectral_abscissa), r.verdict,
             r.zero_roots, r.extra_zero_roots] for r in table.rows]
    return {"title": "Twisted states twisted:q on ring:n (axis e_z), paper's gains, K_D,i = T k_P |N_i| I",
            "columns": ["ring", "q", "edge angle [deg]", "T [s]", "spectral abscissa [1/s]", "verdict", "zero roots",
                        "beyond symmetry"], "rows": rows}


def _twisted_chart(table: TwistedTable) -> dict:
    states = table.states

    def cell(n: int, q: int, T: float) -> float | None:
        r = table.at(n, q, T)
        return None if r is None else round_sig(r.spectral_abscissa)

    return {"id": "cyclic-twisted-chart", "title": "Spectral abscissa of every twisted state",
            "kind": "heatmap", "x": [f"n={n} q={q}" for n, q in states],
            "y": list(table.delays), "z": [[cell(n, q, T) for n, q in states] for T in table.delays],
            "xlabel": "twisted state (ring size n, winding q)", "ylabel": "delay T [s]",
            "zlabel": "spectral abscissa [1/s]"}


def _basin_table(basins: Basins) -> dict:
    rows = []
    for r in basins.rows:
        lo, hi = r.sync_wilson
        alo, ahi = r.assumption_wilson
        rows.append([f"ring:{r.n}", r.delay, r.samples, r.synchronized, round_sig(r.sync_fraction, 4),
                     f"[{lo:.3f}, {hi:.3f}]", r.assumption_at_t0, round_sig(r.assumption_fraction, 4),
                     f"[{alo:.3f}, {ahi:.3f}]", r.synchronized_failed_at_t0, r.failed_at_t0,
                     ", ".join(f"{k} {v}" for k, v in r.states.items())])
    return {"title": "Basins: Haar-random starts (rest history, w = 0), rule gains",
            "columns": ["ring", "T [s]", "starts", "synchronized", "fraction", "Wilson 95%", "assumption at t = 0",
                        "fraction", "Wilson 95%", "synchronized with the assumption failing at t = 0",
                        "assumption failing at t = 0", "final states"], "rows": rows}


def _basin_figure(basins: Basins) -> dict:
    panels_sync, panels_asm = [], []
    for T in basins.settings.delays:
        at = [r for r in basins.rows if r.delay == T]
        x = [r.n for r in at]
        panels_sync += [{"label": f"synchronized, T = {T:g} s", "x": x, "y": [r.sync_fraction for r in at],
                         "style": "line"},
                        {"label": f"Wilson 95% lower, T = {T:g} s", "x": x, "y": [r.sync_wilson[0] for r in at],
                         "style": "dashed"}]
        panels_asm.append({"label": f"assumption at t = 0, T = {T:g} s", "x": x,
                           "y": [r.assumption_fraction for r in at], "style": "markers"})
    return {"id": "cyclic-basins", "title": "How often random starts synchronize, and how often the assumption holds",
            "kind": "lines", "xlabel": "ring size n",
            "panels": [{"ylabel": "synchronized fraction", "yscale": "linear", "series": panels_sync},
                       {"ylabel": "assumption at t = 0", "yscale": "linear", "series": panels_asm}]}


def _angles(xs: tuple[float, ...], digits: int) -> str:
    return ", ".join(f"{a:.{digits}f}" for a in xs)


def _catalogue(cat: Catalogue) -> tuple[dict, list]:
    rows, cases = [], []
    for k, e in enumerate(cat.entries):
        name = f"cases/cyclic-{k + 1}.json"
        rows.append([e.graph, e.kind, _angles(e.edge_angles_deg, 1), None if e.axis is None else _angles(e.axis, 3),
                     round_sig(e.spectral_abscissa), e.verdict, e.zero_roots, e.runs, ", ".join(e.searches),
                     f"attsync-verify replay {name}"])
        cases.append({"title": f"{e.graph}: {e.kind} (edge angles {_angles(e.edge_angles_deg, 1)} deg)",
                      "json": dict(e.case or {}), "replay": f"attsync-verify replay {name}"})
    return {"title": "Unsynchronized equilibria found by the searches (up to global rotation and relabelling)",
            "columns": ["graph", "kind", "edge angles [deg] (canonical labelling)", "body-frame twist axis",
                        "spectral abscissa [1/s]", "verdict", "zero roots", "runs", "searches", "replay"],
            "rows": rows}, cases


def _rings(ns: tuple[int, ...]) -> str:
    return f"{ns[0]}..{ns[-1]}" if len(ns) > 4 else ", ".join(str(n) for n in ns)


def compute(budget: Budget, progress: Callable[[float], None], *, verdicts: Mapping[str, LedgerRow],
            twisted_table: TwistedTable, twisted_classification: TwistedTable, basins: Basins,
            equilibrium_catalogue: Catalogue) -> dict[str, Any]:
    pool, settings = basins.pooled, basins.settings
    cat_table, cases = _catalogue(equilibrium_catalogue)
    progress(0.5)
    cls = twisted_classification
    r5, r3, r4 = cls.at(5, 1, 1.0), cls.at(3, 1, 1.0), cls.at(4, 1, 1.0)
    if r3 is None or r4 is None or r5 is None:
        raise ValueError("the twisted classification lacks ring:3, 4 or 5 with q = 1 at T = 1 s")
    root3, rank4, count5 = r3.certificate, r4.certificate, r5.certificate
    if not (isinstance(root3, KrawczykCertificate) and isinstance(rank4, RankCertificate)
            and isinstance(count5, CountCertificate)):
        raise ValueError("the twisted classification lacks the certificates of ring:3, 4 and 5 at T = 1 s")
    values = {
        "level": budget.level, "seed": budget.seed,
        "table_delays": ", ".join(f"{t:g}" for t in twisted_table.delays),
        "ring5_abscissa": r5.spectral_abscissa, "ring3_root": r3.spectral_abscissa,
        "ring3_enclosure_lo": root3.re_lower, "ring4_abscissa": r4.spectral_abscissa,
        "ring4_nullity": rank4.nullity, "ring5_delta": count5.delta, "ring5_nullity": count5.nullity,
        "stable_states": ", ".join(f"ring:{n} q={q}" for n, q in twisted_table.stable_states),
        "n_states": len(twisted_table.states),
        # the range "only q = 1 on n >= 5" was seen on: the table's rings and delays (numerical), the
        # classification's (certified in ball arithmetic)
        "table_rings": _rings(twisted_table.ns),
        "only_q1_from_5": twisted_table.stable_states == tuple((n, 1) for n in twisted_table.ns if n >= 5),
        "classification_rings": _rings(cls.ns),
        "classification_delays": ", ".join(f"{t:g}" for t in cls.delays),
        "certified_stable": ", ".join(f"ring:{n} q={q}" for n, q in cls.stable_states),
        "basin_starts": pool.starts, "basin_samples": settings.samples, "basin_rings": _rings(settings.ns),
        "assumption_held": pool.assumption_at_t0, "assumption_upper": pool.assumption_wilson[1],
        "failed_at_t0": pool.failed_at_t0, "sync_given_failed": pool.sync_given_failed,
        "sync_given_failed_lo": pool.sync_given_failed_wilson[0],
        "sync_given_failed_hi": pool.sync_given_failed_wilson[1],
        "catalogue_size": len(equilibrium_catalogue.entries), "catalogue_runs": equilibrium_catalogue.runs_considered,
    }
    verdict_rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message}
                    for r in (verdicts.get(cid) for cid in READS) if r is not None]
    progress(1.0)
    return {"values": values, "figures": [_twisted_chart(twisted_table), _basin_figure(basins)],
            "tables": [_twisted_table(twisted_table), _basin_table(basins), cat_table], "verdicts": verdict_rows,
            "cases": cases}
