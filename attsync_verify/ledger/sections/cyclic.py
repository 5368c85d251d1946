"""Report section: cyclic graphs. Twisted equilibria (exact), their stability (table and chart),
basins of synchronization against Theorem 2's assumption at t = 0 (table and figure), and the
catalogue of unsynchronized equilibria found by the searches.

Plain data only: numbers in ``values`` and the tables, prose in
``report/templates/sections/cyclic.html``.
"""

from __future__ import annotations

import math

from ..budget import Budget
from ..checks.cyclic import pooled_basins
from ..evidence.cyclic import Basins, Catalogue, TwistedTable

SECTION_ID = "cyclic"
TITLE = "Cyclic graphs: twisted equilibria, their stability, and how often Theorem 2's assumption matters"
ORDER = 45
REQUIRES = ("twisted_table", "twisted_classification", "basins", "equilibrium_catalogue")
READS = ("cyclic.twisted_equilibrium", "cyclic.smallest_stable_twisted", "theorem2.remark_restrictive",
         "theorem2.without_assumption", "stability.kd0_destabilizes")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute"]


def _num(x, digits: int = 6):
    if x is None:
        return None
    x = float(x)
    return float(f"{x:.{digits}g}") if math.isfinite(x) else None


def _twisted_table(table: TwistedTable) -> dict:
    rows = [[f"ring:{r['n']}", r["q"], _num(r["edge_angle_deg"], 5), r["delay"], _num(r["spectral_abscissa"]),
             r["verdict"], r["zero_roots"], r["extra_zero_roots"]] for r in table.rows]
    return {"title": "Twisted states twisted:q on ring:n (axis e_z), paper's gains, K_D,i = T k_P |N_i| I",
            "columns": ["ring", "q", "edge angle [deg]", "T [s]", "spectral abscissa [1/s]", "verdict", "zero roots",
                        "beyond symmetry"], "rows": rows}


def _twisted_chart(table: TwistedTable) -> dict:
    states = sorted({(r["n"], r["q"]) for r in table.rows})
    z = [[next((_num(r["spectral_abscissa"]) for r in table.rows if (r["n"], r["q"]) == st and r["delay"] == T),
               None) for st in states] for T in table.delays]
    return {"id": "cyclic-twisted-chart", "title": "Spectral abscissa of every twisted state",
            "caption": ("Largest real part of the non-zero characteristic roots (zero roots of the manifold of "
                        "equilibria excluded) of the linearization about twisted:q on ring:n, per delay; negative = "
                        "locally stable. Only q = 1 on n >= 5 is stable; ring:4 (90 deg edges) is degenerate."),
            "kind": "heatmap", "x": [f"n={n} q={q}" for n, q in states], "y": list(table.delays), "z": z,
            "xlabel": "twisted state (ring size n, winding q)", "ylabel": "delay T [s]",
            "zlabel": "spectral abscissa [1/s]"}


def _basin_table(basins: Basins) -> dict:
    rows = []
    for r in basins.rows:
        lo, hi = r["sync_wilson"]
        alo, ahi = r["assumption_wilson"]
        rows.append([f"ring:{r['n']}", r["delay"], r["samples"], r["synchronized"], _num(r["synchronized"] / r["samples"], 4),
                     f"[{lo:.3f}, {hi:.3f}]", r["assumption_at_t0"], _num(r["assumption_at_t0"] / r["samples"], 4),
                     f"[{alo:.3f}, {ahi:.3f}]", r["synchronized_failed_at_t0"], r["failed_at_t0"],
                     ", ".join(f"{k} {v}" for k, v in r["states"].items())])
    return {"title": "Basins: Haar-random starts (rest history, w = 0), rule gains",
            "columns": ["ring", "T [s]", "starts", "synchronized", "fraction", "Wilson 95%", "assumption at t = 0",
                        "fraction", "Wilson 95%", "synchronized with the assumption failing at t = 0",
                        "assumption failing at t = 0", "final states"], "rows": rows}


def _basin_figure(basins: Basins) -> dict:
    panels_sync, panels_asm = [], []
    for T in basins.settings["delays"]:
        at = [r for r in basins.rows if r["delay"] == T]
        x = [r["n"] for r in at]
        panels_sync += [{"label": f"synchronized, T = {T:g} s", "x": x, "y": [r["synchronized"] / r["samples"] for r in at],
                         "style": "line"},
                        {"label": f"Wilson 95% lower, T = {T:g} s", "x": x, "y": [r["sync_wilson"][0] for r in at],
                         "style": "dashed"}]
        panels_asm.append({"label": f"assumption at t = 0, T = {T:g} s", "x": x,
                           "y": [r["assumption_at_t0"] / r["samples"] for r in at], "style": "markers"})
    return {"id": "cyclic-basins", "title": "How often random starts synchronize, and how often the assumption holds",
            "caption": ("Fraction of Haar-random starts (rest history, zero velocity, K_D,i = T k_P |N_i| I) that "
                        "synchronize (upper panel, with the Wilson 95% lower bounds dashed) and fraction for which "
                        "Theorem 2's assumption holds at t = 0 (lower panel), against the ring size."),
            "kind": "lines", "xlabel": "ring size n",
            "panels": [{"ylabel": "synchronized fraction", "yscale": "linear", "series": panels_sync},
                       {"ylabel": "assumption at t = 0", "yscale": "linear", "series": panels_asm}]}


def _catalogue(cat: Catalogue) -> tuple[dict, list]:
    rows, cases = [], []
    for k, e in enumerate(cat.entries):
        name = f"cases/cyclic-{k + 1}.json"
        rows.append([e["graph"], e["kind"], ", ".join(f"{a:.1f}" for a in e["edge_angles_deg"]),
                     None if e["axis"] is None else ", ".join(f"{a:.3f}" for a in e["axis"]),
                     _num(e["spectral_abscissa"]), e["verdict"], e["zero_roots"], e["runs"], ", ".join(e["searches"]),
                     f"attsync-verify replay {name}"])
        cases.append({"title": f"{e['graph']}: {e['kind']} (edge angles "
                               f"{', '.join(f'{a:.1f}' for a in e['edge_angles_deg'])} deg)",
                      "json": dict(e["case"]), "replay": f"attsync-verify replay {name}"})
    return {"title": "Unsynchronized equilibria found by the searches (up to global rotation and relabelling)",
            "columns": ["graph", "kind", "edge angles [deg] (canonical labelling)", "body-frame twist axis",
                        "spectral abscissa [1/s]", "verdict", "zero roots", "runs", "searches", "replay"],
            "rows": rows}, cases


def compute(budget: Budget, progress, *, verdicts, twisted_table: TwistedTable, twisted_classification: TwistedTable,
            basins: Basins, equilibrium_catalogue: Catalogue) -> dict:
    pool = pooled_basins(basins.rows)
    cat_table, cases = _catalogue(equilibrium_catalogue)
    progress(0.5)
    cls = {(r["n"], r["q"], r["delay"]): r for r in twisted_classification.rows}
    r5 = cls[(5, 1, 1.0)]
    r3 = cls[(3, 1, 1.0)]
    r4 = cls[(4, 1, 1.0)]
    stable = sorted({(r["n"], r["q"]) for r in twisted_table.rows if r["verdict"] == "stable"})
    values = {
        "level": budget.level, "seed": budget.seed,
        "table_delays": ", ".join(f"{t:g}" for t in twisted_table.delays),
        "ring5_abscissa": r5["spectral_abscissa"], "ring3_root": r3["spectral_abscissa"],
        "ring3_enclosure_lo": r3["certificate"]["re_lower"], "ring4_abscissa": r4["spectral_abscissa"],
        "ring4_nullity": r4["certificate"]["nullity"], "ring5_delta": r5["certificate"]["delta"],
        "stable_states": ", ".join(f"ring:{n} q={q}" for n, q in stable),
        "n_states": len({(r["n"], r["q"]) for r in twisted_table.rows}),
        "basin_starts": pool["starts"], "basin_samples": basins.settings["samples"],
        "basin_rings": f"{basins.settings['ns'][0]}..{basins.settings['ns'][-1]}" if len(basins.settings["ns"]) > 4
        else ", ".join(str(n) for n in basins.settings["ns"]),
        "assumption_held": pool["assumption_at_t0"], "assumption_upper": pool["assumption_wilson"][1],
        "failed_at_t0": pool["failed_at_t0"], "sync_given_failed": pool["sync_given_failed"],
        "sync_given_failed_lo": pool["sync_given_failed_wilson"][0],
        "sync_given_failed_hi": pool["sync_given_failed_wilson"][1],
        "catalogue_size": len(equilibrium_catalogue.entries), "catalogue_runs": equilibrium_catalogue.runs_considered,
    }
    verdict_rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message}
                    for r in (verdicts.get(cid) for cid in READS) if r is not None]
    progress(1.0)
    return {"values": values, "figures": [_twisted_chart(twisted_table), _basin_figure(basins)],
            "tables": [_twisted_table(twisted_table), _basin_table(basins), cat_table], "verdicts": verdict_rows,
            "cases": cases}
