"""Report section: the paper's simulation section reproduced (Figs. 2-5), and its robustness to our
reading of Fig. 1 (every non-isomorphic tree on 6 nodes, seeded initial attitudes).

Plain data only (the section schema of the report); the runs are the evidence ``paper_runs`` and
``tree_runs`` (:mod:`attsync_verify.ledger.evidence.simulation`), shared with the claims
``simulation.sim1`` and ``simulation.sim2``, whose verdicts the section reads from the ledger.
"""

from __future__ import annotations

import math

import numpy as np

from ..budget import Budget
from ..evidence import simulation as sim
from ..evidence.simulation import PaperRuns, TreeRuns

SECTION_ID = "simulation"
TITLE = "Simulation section reproduced (Figs. 2-5)"
ORDER = 20
REQUIRES = ("paper_runs", "tree_runs")
READS = ("simulation.sim1", "simulation.sim2")

__all__ = ["SECTION_ID", "TITLE", "ORDER", "REQUIRES", "READS", "compute"]


def _num(x, digits: int = 6):
    """A float rounded to ``digits`` significant digits (None for NaN/inf), to keep report.json small."""
    x = float(x)
    if not math.isfinite(x):
        return None
    return float(f"{x:.{digits}g}")


def _series(values) -> list:
    return [_num(v) for v in np.asarray(values, dtype=float).ravel()]


def _positive(values) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    return np.where(v > 0, v, np.nan)


def _attitude_figure(run: dict, name: str, caption: str) -> dict:
    t = _series(run["t"])
    sk = np.asarray(run["sk"])
    panels = []
    for c, comp in enumerate(("sk_x", "sk_y", "sk_z")):
        panels.append({"ylabel": f"{comp} (dimensionless)", "yscale": "linear",
                       "series": [{"label": f"body {i + 1}", "x": t, "y": _series(sk[:, i, c]), "style": "line"}
                                  for i in range(sk.shape[1])]})
    panels.append({"ylabel": "sync error (dimensionless)", "yscale": "log",
                   "series": [{"label": "max_ij |skew_vee(R_j^T R_i)|", "x": t,
                               "y": _series(_positive(run["sync_error"])), "style": "line"}]})
    return {"id": f"sim-{name}", "title": f"{name}: skew_vee(R_i) of every body and the sync error",
            "caption": caption, "kind": "lines", "xlabel": "t [s]", "panels": panels}


def _robustness_figure(trees, which: str) -> dict:
    panel_series = []
    for tr in trees:
        for k, run in enumerate(tr["runs"][which]):
            step = max(1, int(round(1.0 / sim.SAMPLE_DT)))
            t = run["t"][::step]
            ang = run["angle_deg"][::step]
            label = f"tree {tr['index']}" + (" (our reading)" if tr["paper_reading"] else "")
            panel_series.append({"label": label, "x": _series(t), "y": _series(_positive(ang)),
                                 "style": "line"})
    guides = [{"label": f"{sim.SYNC_DEG:g} deg (synchronized below)", "x": [0.0, sim.T_END],
               "y": [sim.SYNC_DEG, sim.SYNC_DEG], "style": "dashed"},
              {"label": f"{sim.NOSYNC_DEG:g} deg (not synchronized above)", "x": [0.0, sim.T_END],
               "y": [sim.NOSYNC_DEG, sim.NOSYNC_DEG], "style": "dashed"}]
    return {"id": f"robust-{which}", "title": f"Every 6-node tree, {sim.GAINS[which]}: largest edge angle",
            "caption": (f"Largest relative edge angle (degrees, log axis, sampled every 1 s) of each run: "
                        f"{len(trees)} non-isomorphic trees x {len(trees[0]['seeds'])} seeded initial "
                        f"attitudes, dt = {trees[0]['dt']:g} s. One colour per tree."),
            "kind": "lines", "xlabel": "t [s]",
            "panels": [{"ylabel": "max edge angle [deg]", "yscale": "log", "series": panel_series + guides}]}


def _preset_rows(pr: PaperRuns) -> list:
    rows = []
    for which in ("sim1", "sim2"):
        p = pr[which]
        rows.append([f"paper-{which}", sim.GAINS[which], pr.dt, p["status"], _num(p["final_sync_error"], 4),
                     _num(p["error"]["sync_error_final"], 2), _num(p["final_angle_deg"], 4),
                     _num(p["tail_min_angle_deg"], 4), _num(p["tail_max_angle_deg"], 4),
                     _num(p["late_max_omega"], 3), p["classification"]])
    return rows


def _tree_rows(trees) -> list:
    rows = []
    c1 = sim.robustness_counts(trees, "sim1")["per_tree"]
    c2 = sim.robustness_counts(trees, "sim2")["per_tree"]
    for tr, a, b in zip(trees, c1, c2):
        mins = [r["tail_min_angle_deg"] for r in tr["runs"]["sim1"] if r["tail_min_angle_deg"] is not None]
        maxs = [r["tail_max_angle_deg"] for r in tr["runs"]["sim2"] if r["tail_max_angle_deg"] is not None]
        rows.append([tr["index"], " ".join(f"{i}-{j}" for i, j in tr["edges"]), str(tr["degrees"]),
                     "yes" if tr["paper_reading"] else "no",
                     f"{a['synchronized']} / {a['undecided']} / {a['not synchronized']}",
                     _num(min(mins), 3) if mins else None,
                     f"{b['synchronized']} / {b['undecided']} / {b['not synchronized']}",
                     _num(max(maxs), 3) if maxs else None])
    return rows


def _case(tr: dict, which: str, k: int) -> dict:
    run = tr["runs"][which][k]
    case = sim.tree_case(tr["edges"], which, tr["seeds"][k], tr["dt"])
    step = max(1, int(round(1.0 / sim.SAMPLE_DT)))
    case["result"] = {"classification": run["classification"], "final_angle_deg": _num(run["final_angle_deg"]),
                      "final_sync_error": _num(run["final_sync_error"])}
    case["trajectory"] = {"t": _series(run["t"][::step]), "max_edge_angle_deg": _series(run["angle_deg"][::step]),
                          "sync_error": _series(run["sync_error"][::step])}
    return {"title": (f"tree {tr['index']} (edges {tr['edges']}), {sim.GAINS[which]}, seed {tr['seeds'][k]}: "
                      f"{run['classification']}"), "json": case, "replay": "attsync-verify replay FILE"}


def compute(budget: Budget, progress, *, verdicts, paper_runs: PaperRuns, tree_runs: TreeRuns) -> dict:
    """The simulation section (see the module docstring); ``verdicts`` maps claim ids to their results."""
    pr = paper_runs
    trees = tree_runs.trees
    progress(1.0)
    K = len(trees[0]["seeds"])
    values = {  # the prose is report/templates/sections/simulation.html
        "dt": pr.dt, "error_method": pr["sim1"]["error"]["method"], "sync_deg": sim.SYNC_DEG, "tail_s": sim.TAIL_S,
        "nosync_deg": sim.NOSYNC_DEG, "n_trees": len(trees), "n_seeds": K, "max_angle_deg": sim.MAX_ANGLE_DEG,
        "seeds": list(trees[0]["seeds"]), "budget_seed": budget.seed, "tree_dt": trees[0]["dt"],
    }
    figures = [
        _attitude_figure(pr["sim1"], "paper-sim1", "Compare Fig. 2 of the paper (sk_x only there): K_D,i = 0."),
        _attitude_figure(pr["sim2"], "paper-sim2", "Compare Figs. 3-5 of the paper: K_D,i = T k_P |N_i| I."),
        _robustness_figure(trees, "sim1"),
        _robustness_figure(trees, "sim2"),
    ]
    tables = [
        {"title": "The paper's two simulations (our reading of Fig. 1)",
         "columns": ["preset", "gains", "dt [s]", "status", "sync error at 80 s", "its error estimate",
                     "max edge angle at 80 s [deg]", "min angle 70-80 s [deg]", "max angle 70-80 s [deg]",
                     "max |w| 40-80 s [rad/s]", "classification"],
         "rows": _preset_rows(pr)},
        {"title": f"Every non-isomorphic tree on 6 nodes x {K} seeded initial attitudes "
                  "(counts: synchronized / undecided / not synchronized)",
         "columns": ["tree", "edges", "degrees", "our reading of Fig. 1", "K_D = 0: counts",
                     "K_D = 0: smallest angle 70-80 s [deg]", "Theorem 1 gains: counts",
                     "Theorem 1 gains: largest angle 70-80 s [deg]"],
         "rows": _tree_rows(trees)},
    ]
    verdict_rows = [{"claim": r.claim, "verdict": r.verdict, "text": r.message}
                    for r in (verdicts.get(cid) for cid in READS) if r is not None]
    cases = []
    for which in ("sim1", "sim2"):
        want = "not synchronized" if which == "sim1" else "synchronized"
        off = [(tr, k) for tr in trees for k, run in enumerate(tr["runs"][which]) if run["classification"] != want]
        cases.extend(_case(tr, which, k) for tr, k in off[:3])
    return {"values": values, "figures": figures, "tables": tables, "verdicts": verdict_rows, "cases": cases}
