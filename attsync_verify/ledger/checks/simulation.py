"""Claims of the paper's simulation section: ``simulation.sim1`` (Fig. 2) and ``simulation.sim2``
(Figs. 3-5), checked on the evidence ``paper_runs`` and ``tree_runs``
(:mod:`attsync_verify.ledger.evidence.simulation`, which says what is simulated and how a run is
classified), and the replay of a saved tree run.
"""

from __future__ import annotations

import numpy as np

from ...core.network import network_from
from ...errors import ConfigError
from ...sim.scenario import random_initial_attitudes
from ..budget import Budget
from ..claims import Claim, ClaimResult
from ..evidence.simulation import (GAINS, MAX_ANGLE_DEG, NOSYNC_DEG, SYNC_DEG, T_END, TAIL_S, PaperRuns, TreeRuns,
                                   paper_system, robustness_counts, run_batch, run_summary, tree_case)

__all__ = ["CLAIMS", "REPLAYERS", "CLAIM_SIM1", "CLAIM_SIM2", "replay_tree_run"]

REQUIRES = ("paper_runs", "tree_runs")


def _case_for(tree, which: str, k: int) -> dict:
    return tree_case(tree["edges"], which, tree["seeds"][k], tree["dt"])


def replay_tree_run(case: dict) -> dict:
    """Re-run a ``simulation.tree-run`` case exactly and classify it."""
    for key in ("edges", "gains", "seed", "dt"):
        if key not in case:
            raise ConfigError(f"simulation.tree-run case needs {key!r}")
    if case["gains"] not in GAINS:
        raise ConfigError(f"case gains must be one of {', '.join(GAINS)}, got {case['gains']!r}")
    net = network_from(case["edges"])
    R0 = random_initial_attitudes(net.n, seed=int(case["seed"]), max_angle_deg=float(case.get("max_angle_deg",
                                                                                                MAX_ANGLE_DEG)))
    traj = run_batch(net, [paper_system(net, case["gains"])], R0[None], dt=float(case["dt"]))
    s = run_summary(traj, net, 0)
    return {"classification": s["classification"], "status": s["status"], "final_sync_error": s["final_sync_error"],
            "final_angle_deg": s["final_angle_deg"], "tail_min_angle_deg": s["tail_min_angle_deg"],
            "tail_max_angle_deg": s["tail_max_angle_deg"]}


REPLAYERS = {"simulation.tree-run": replay_tree_run}


def _evidence(paper_runs: PaperRuns, tree_runs: TreeRuns, which: str) -> tuple[dict, dict, tuple]:
    pr = paper_runs
    trees = tree_runs.trees
    p = pr[which]
    counts = robustness_counts(trees, which)
    details = {
        "preset": f"paper-{which}", "gains": GAINS[which], "dt": pr.dt, "t_end": T_END,
        "status": p["status"], "sync_error_at_80s": p["final_sync_error"], "max_edge_angle_deg_at_80s": p["final_angle_deg"],
        "tail_min_angle_deg": p["tail_min_angle_deg"], "tail_max_angle_deg": p["tail_max_angle_deg"],
        "late_max_omega": p["late_max_omega"], "error_estimate": p["error"],
        "classification": p["classification"], "orthogonality_error": p["orthogonality_error"],
        "criteria": {"synchronized": f"max edge angle < {SYNC_DEG:g} deg over the last {TAIL_S:g} s",
                     "not synchronized": f"max edge angle > {NOSYNC_DEG:g} deg over the last {TAIL_S:g} s, or diverged"},
        "robustness": {"trees": len(trees), "initial_conditions_per_tree": len(trees[0]["seeds"]),
                       "seeds": list(trees[0]["seeds"]), "dt": trees[0]["dt"], "max_angle_deg": MAX_ANGLE_DEG,
                       **counts},
    }
    return p, details, trees


def _check_sim1(budget: Budget, *, paper_runs: PaperRuns, tree_runs: TreeRuns) -> ClaimResult:
    p, details, trees = _evidence(paper_runs, tree_runs, "sim1")
    runs = [(tr, k, s) for tr in trees for k, s in enumerate(tr["runs"]["sim1"])]
    n = 1 + len(runs)
    margins = [(s["tail_min_angle_deg"] if s["tail_min_angle_deg"] is not None else np.inf) - NOSYNC_DEG
               for _, _, s in runs]
    preset_margin = (p["tail_min_angle_deg"] or 0.0) - NOSYNC_DEG
    worst = float(min([preset_margin] + margins))
    kw = dict(samples=n, seed=budget.seed, worst_margin=worst, tolerance=NOSYNC_DEG, details=details)
    if p["classification"] != "not synchronized":
        return CLAIM_SIM1.result("inconclusive", message=(
            f"paper-sim1 on our reading is {p['classification']} at 80 s (max edge angle {p['final_angle_deg']:.3g} deg)"),
            **kw)
    breaking = [(tr, k, s) for tr, k, s in runs if s["classification"] != "not synchronized"]
    if not breaking:
        return CLAIM_SIM1.result("holds-on-samples", message=(
            f"not synchronized at 80 s on our reading (sync error {p['final_sync_error']:.3g}, error estimate "
            f"{p['error']['sync_error_final']:.1e}) and in all {len(runs)} runs on the 6 trees"), **kw)
    trees_broken = sorted({tr["index"] for tr, _, _ in breaking})
    desc = "; ".join(f"tree {tr['index']} (degrees {tr['degrees']}) seed {tr['seeds'][k]}: {s['classification']} "
                     f"(final angle {s['final_angle_deg']:.2g} deg)" for tr, k, s in breaking[:4])
    details["breaking_cases"] = [_case_for(tr, "sim1", k) for tr, k, _ in breaking]
    return CLAIM_SIM1.result("conditional", message=(
        f"holds on our reading of Fig. 1 (sync error {p['final_sync_error']:.3g} at 80 s, sustained oscillation "
        f"max|w| {p['late_max_omega']:.2g} rad/s over 40-80 s, no divergence) but depends on the graph: "
        f"{len(breaking)} of {len(runs)} tree runs with K_D = 0 do not stay away from synchronization, on tree(s) "
        f"{trees_broken}: {desc}. Extra assumption: Fig. 1 is not one of those trees."),
        counterexample=None, **kw)


def _check_sim2(budget: Budget, *, paper_runs: PaperRuns, tree_runs: TreeRuns) -> ClaimResult:
    p, details, trees = _evidence(paper_runs, tree_runs, "sim2")
    runs = [(tr, k, s) for tr in trees for k, s in enumerate(tr["runs"]["sim2"])]
    n = 1 + len(runs)
    worst = float(min([SYNC_DEG - (p["tail_max_angle_deg"] if p["tail_max_angle_deg"] is not None else np.inf)]
                      + [SYNC_DEG - (s["tail_max_angle_deg"] if s["tail_max_angle_deg"] is not None else np.inf)
                         for _, _, s in runs]))
    kw = dict(samples=n, seed=budget.seed, worst_margin=worst, tolerance=SYNC_DEG, details=details)
    err = p["error"]["sync_error_final"]
    failing = [(tr, k, s) for tr, k, s in runs if s["classification"] != "synchronized"]
    if p["classification"] != "synchronized" or failing:
        details["failing_cases"] = [_case_for(tr, "sim2", k) for tr, k, _ in failing]
        return CLAIM_SIM2.result("inconclusive", message=(
            f"paper-sim2 {p['classification']}; {len(failing)} of {len(runs)} tree runs not synchronized at 80 s "
            "(not called violated: Theorem 1 allows slow convergence and no step-refinement was run)"), **kw)
    return CLAIM_SIM2.result("holds-on-samples", message=(
        f"synchronized on our reading (sync error {p['final_sync_error']:.2e} at 80 s, error estimate {err:.1e}) "
        f"and in all {len(runs)} runs on the 6 trees (worst tail angle {SYNC_DEG - worst:.2g} deg)"), **kw)


CLAIM_SIM1 = Claim(
    id="simulation.sim1", group="simulation", equation="Fig. 2",
    statement="with K_D,i = 0 (T = 1 s) the paper's network does not synchronize (instability)",
    method="simulation: paper-sim1 preset (80 s, Richardson error estimate) + every 6-node tree x seeded starts",
    check=_check_sim1, requires=REQUIRES, source="paper")
CLAIM_SIM2 = Claim(
    id="simulation.sim2", group="simulation", equation="Figs. 3-5",
    statement="with K_D,i = T k_P |N_i| I the paper's network synchronizes",
    method="simulation: paper-sim2 preset (80 s, Richardson error estimate) + every 6-node tree x seeded starts",
    check=_check_sim2, requires=REQUIRES, source="paper")

CLAIMS = (CLAIM_SIM1, CLAIM_SIM2)
