"""Report section: the paper's simulation section reproduced (Figs. 2-5), and its robustness to our
reading of Fig. 1 (every non-isomorphic tree on 6 nodes, seeded initial attitudes).

Plain data only (the section schema of the report), read from the fields of the evidence ``paper_runs``
and ``tree_runs`` (:mod:`attsync_verify.ledger.evidence.simulation`, shared with the claims
``simulation.sim1`` and ``simulation.sim2``) and from those claims' verdict rows; nothing is simulated
here. The prose and the figures' captions are the template ``report/templates/sections/simulation.html`` over
``values``.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..budget import Budget
from ..claims import ClaimResult
from ..evidence.simulation import (
    GAINS,
    MAX_ANGLE_DEG,
    NOSYNC_DEG,
    SAMPLE_DT,
    SYNC_DEG,
    T_END,
    TAIL_S,
    Gains,
    PaperRun,
    PaperRuns,
    TreeRecord,
    TreeRuns,
)
from ..schema import round_sig

SECTION_ID = "simulation"
TITLE = "Simulation section reproduced (Figs. 2-5)"
ORDER = 20
REQUIRES = ("paper_runs", "tree_runs")
READS = ("simulation.sim1", "simulation.sim2")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute"]

#: what a run of each setting is expected to be; the cases shown are the runs that are not
EXPECTED: Mapping[str, str] = {"sim1": "not synchronized", "sim2": "synchronized"}
#: the robustness figures and the cases show one sample a second
EVERY_SECOND = max(1, int(round(1.0 / SAMPLE_DT)))
SETTINGS: tuple[Gains, Gains] = ("sim1", "sim2")


def _series(values: ArrayLike) -> list:
    return [round_sig(v) for v in np.asarray(values, dtype=float).ravel()]


def _positive(values: ArrayLike) -> np.ndarray:
    """The values with the non-positive ones masked (a log axis)."""
    v = np.asarray(values, dtype=float)
    return np.where(v > 0, v, np.nan)


def _attitude_figure(pr: PaperRun, name: str) -> dict:
    t = _series(pr.run.t)
    sk = pr.sk
    panels: list[dict[str, Any]] = [
        {"ylabel": f"{comp} (dimensionless)", "yscale": "linear",
         "series": [{"label": f"body {i + 1}", "x": t, "y": _series(sk[:, i, c]), "style": "line"}
                    for i in range(sk.shape[1])]}
        for c, comp in enumerate(("sk_x", "sk_y", "sk_z"))]
    panels.append({"ylabel": "sync error (dimensionless)", "yscale": "log",
                   "series": [{"label": "max_ij |skew_vee(R_j^T R_i)|", "x": t,
                               "y": _series(_positive(pr.run.sync_error)), "style": "line"}]})
    return {"id": f"sim-{name}", "title": f"{name}: skew_vee(R_i) of every body and the sync error",
            "kind": "lines", "xlabel": "t [s]", "panels": panels}


def _robustness_figure(tree_runs: TreeRuns, which: Gains) -> dict:
    series = [{"label": f"tree {tr.index}" + (" (our reading)" if tr.paper_reading else ""),
               "x": _series(run.t[::EVERY_SECOND]), "y": _series(_positive(run.angle_deg[::EVERY_SECOND])),
               "style": "line"}
              for tr, _, run in tree_runs.runs(which)]
    guides = [{"label": f"{SYNC_DEG:g} deg (synchronized below)", "x": [0.0, T_END], "y": [SYNC_DEG, SYNC_DEG],
               "style": "dashed"},
              {"label": f"{NOSYNC_DEG:g} deg (not synchronized above)", "x": [0.0, T_END],
               "y": [NOSYNC_DEG, NOSYNC_DEG], "style": "dashed"}]
    return {"id": f"robust-{which}", "title": f"Every 6-node tree, {GAINS[which]}: largest edge angle",
            "kind": "lines", "xlabel": "t [s]",
            "panels": [{"ylabel": "max edge angle [deg]", "yscale": "log", "series": series + guides}]}


def _preset_rows(paper_runs: PaperRuns) -> list:
    rows = []
    for which in SETTINGS:
        pr = paper_runs.of(which)
        p = pr.run
        rows.append([f"paper-{which}", GAINS[which], paper_runs.dt, p.status, round_sig(p.final_sync_error, 4),
                     round_sig(pr.error.sync_error_final, 2), round_sig(p.final_angle_deg, 4),
                     round_sig(p.tail_min_angle_deg, 4), round_sig(p.tail_max_angle_deg, 4),
                     round_sig(p.late_max_omega, 3), p.classification])
    return rows


def _counts(tr: TreeRecord, which: Gains) -> str:
    c = tr.counts(which)
    return f"{c.synchronized} / {c.undecided} / {c.not_synchronized}"


def _tree_rows(tree_runs: TreeRuns) -> list:
    return [[tr.index, " ".join(f"{i}-{j}" for i, j in tr.edges), str(list(tr.degrees)),
             "yes" if tr.paper_reading else "no", _counts(tr, "sim1"), round_sig(tr.smallest_tail_angle_deg("sim1"), 3),
             _counts(tr, "sim2"), round_sig(tr.largest_tail_angle_deg("sim2"), 3)]
            for tr in tree_runs.trees]


def _case(tr: TreeRecord, which: Gains, k: int) -> dict:
    run = tr.runs(which)[k]
    case = {**tr.case(which, k),
            "result": {"classification": run.classification, "final_angle_deg": round_sig(run.final_angle_deg),
                       "final_sync_error": round_sig(run.final_sync_error)},
            "trajectory": {"t": _series(run.t[::EVERY_SECOND]),
                           "max_edge_angle_deg": _series(run.angle_deg[::EVERY_SECOND]),
                           "sync_error": _series(run.sync_error[::EVERY_SECOND])}}
    return {"title": (f"tree {tr.index} (edges {[list(e) for e in tr.edges]}), {GAINS[which]}, seed {tr.seeds[k]}: "
                      f"{run.classification}"), "json": case, "replay": "attsync-verify replay FILE"}


def compute(budget: Budget, progress: Callable[[float], None], *, verdicts: Mapping[str, ClaimResult],
            paper_runs: PaperRuns, tree_runs: TreeRuns) -> dict:
    """The simulation section (see the module docstring); ``verdicts`` maps claim ids to their results."""
    progress(1.0)
    values = {  # the prose and the figures' captions are report/templates/sections/simulation.html
        "dt": paper_runs.dt, "error_method": paper_runs.sim1.error.method, "sync_deg": SYNC_DEG, "tail_s": TAIL_S,
        "nosync_deg": NOSYNC_DEG, "n_trees": len(tree_runs.trees), "n_seeds": len(tree_runs.seeds),
        "max_angle_deg": MAX_ANGLE_DEG, "seeds": list(tree_runs.seeds), "budget_seed": budget.seed,
        "tree_dt": tree_runs.dt,
    }
    figures = [
        _attitude_figure(paper_runs.sim1, "paper-sim1"),
        _attitude_figure(paper_runs.sim2, "paper-sim2"),
        _robustness_figure(tree_runs, "sim1"),
        _robustness_figure(tree_runs, "sim2"),
    ]
    tables = [
        {"title": "The paper's two simulations (our reading of Fig. 1)",
         "columns": ["preset", "gains", "dt [s]", "status", "sync error at 80 s", "its error estimate",
                     "max edge angle at 80 s [deg]", "min angle 70-80 s [deg]", "max angle 70-80 s [deg]",
                     "max |w| 40-80 s [rad/s]", "classification"],
         "rows": _preset_rows(paper_runs)},
        {"title": f"Every non-isomorphic tree on 6 nodes x {len(tree_runs.seeds)} seeded initial attitudes "
                  "(counts: synchronized / undecided / not synchronized)",
         "columns": ["tree", "edges", "degrees", "our reading of Fig. 1", "K_D = 0: counts",
                     "K_D = 0: smallest angle 70-80 s [deg]", "Theorem 1 gains: counts",
                     "Theorem 1 gains: largest angle 70-80 s [deg]"],
         "rows": _tree_rows(tree_runs)},
    ]
    rows = [verdicts[cid] for cid in READS if cid in verdicts]
    verdict_rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message} for r in rows]
    cases: list[dict] = []
    for which in SETTINGS:  # up to three runs of each setting that are not what the setting is expected to give
        off = [(tr, k) for tr, k, run in tree_runs.runs(which) if run.classification != EXPECTED[which]]
        cases.extend(_case(tr, which, k) for tr, k in off[:3])
    return {"values": values, "figures": figures, "tables": tables, "verdicts": verdict_rows, "cases": cases}
