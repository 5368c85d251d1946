"""Claims of the paper's simulation section: ``simulation.sim1`` (Fig. 2) and ``simulation.sim2``
(Figs. 3-5), checked on the evidence ``paper_runs`` and ``tree_runs``
(:mod:`attsync_verify.ledger.evidence.simulation`, which says what is simulated and how a run is
classified), and the replay of a saved tree run.

Each check takes the gain setting it reads as a keyword (``gains``): its mutant reads the other setting's
runs, which must not pass (the rule's runs synchronize, the K_D = 0 runs do not).
"""

from __future__ import annotations

import math
from typing import Any, cast

import numpy as np

from ...core.network import network_from
from ...errors import ConfigError
from ...limits import check_run_time, clip, did_you_mean, step_ratio
from ...sim.scenario import random_initial_attitudes
from ...sim.simulate import HISTORIES
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.simulation import (
    GAINS,
    MAX_ANGLE_DEG,
    NOSYNC_DEG,
    SAMPLE_DT,
    SYNC_DEG,
    T_END,
    TAIL_S,
    Gains,
    PaperRuns,
    TreeRuns,
    gain_system,
    run_batch,
    run_summary,
)

__all__ = ["CLAIMS", "CLAIM_SIM1", "CLAIM_SIM2", "check_sim1", "check_sim2", "replay_tree_run", "TREE_RUN_KIND"]

TREE_RUN_KIND = "simulation.tree-run"
REQUIRES = ("paper_runs", "tree_runs")


def _case_number(case: dict, key: str, default: float | None = None) -> float:
    """A positive finite number of a tree-run case (one line naming the field otherwise)."""
    v = case.get(key, default)
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
        raise ConfigError(f"simulation.tree-run case: {key!r} must be a positive finite number, got {clip(v)}")
    return float(v)


def replay_tree_run(case: dict) -> dict:
    """Re-run a ``simulation.tree-run`` case exactly and classify it.

    Every field the case stores is honoured: ``edges``, ``gains``, ``seed``, ``max_angle_deg``, ``dt``,
    ``t_end``, ``sample_dt``, ``history`` and ``omega0`` (a number for every component, or an n x 3
    array); an older case without the last four gets the values every tree run uses. A run estimated
    above the long-run limit is refused as ``simulate`` refuses it (``--yes`` allows it)."""
    missing = [key for key in ("edges", "gains", "seed", "dt") if key not in case]
    if missing:
        raise ConfigError(f"simulation.tree-run case needs {missing[0]!r}")
    which = case["gains"]
    if not isinstance(which, str) or which not in GAINS:
        raise ConfigError(f"case gains must be one of {', '.join(GAINS)}, got {clip(which)}")
    dt, t_end = _case_number(case, "dt"), _case_number(case, "t_end", T_END)
    sample_dt = _case_number(case, "sample_dt", SAMPLE_DT)
    if sample_dt > t_end:
        raise ConfigError(f"simulation.tree-run case: sample_dt = {sample_dt:g} is longer than t_end = {t_end:g}")
    history = case.get("history", "rest")
    if not isinstance(history, str) or history not in HISTORIES:
        raise ConfigError(f"simulation.tree-run case: history must be one of {', '.join(HISTORIES)}, "
                          f"got {clip(history)}{did_you_mean(history, HISTORIES)}")
    net = network_from(case["edges"])
    omega0 = case.get("omega0", 0.0)
    w0 = np.broadcast_to(np.asarray(omega0, dtype=float), (net.n, 3)).copy()
    if not np.all(np.isfinite(w0)):
        raise ConfigError("simulation.tree-run case: omega0 must be finite")
    check_run_time(net.n * step_ratio(t_end, dt, "t_end/dt"), what="replaying this tree run")
    R0 = random_initial_attitudes(net.n, seed=int(case["seed"]),
                                  max_angle_deg=float(case.get("max_angle_deg", MAX_ANGLE_DEG)))
    traj = run_batch(net, [gain_system(net, cast(Gains, which))], R0[None], dt=dt, t_end=t_end, sample_dt=sample_dt,
                     history=history, w0=w0[None])
    s = run_summary(traj, net, 0)
    return {"classification": s.classification, "status": s.status, "final_sync_error": s.final_sync_error,
            "final_angle_deg": s.final_angle_deg, "tail_min_angle_deg": s.tail_min_angle_deg,
            "tail_max_angle_deg": s.tail_max_angle_deg, "t_end": t_end, "sample_dt": sample_dt, "history": history}


def _robustness(tree_runs: TreeRuns, which: Gains) -> dict[str, Any]:
    """The tree runs of ``which`` as the claims' details show them (counts per tree and in total)."""
    per_tree = [{"tree": tr.index, "edges": [list(e) for e in tr.edges], "paper_reading": tr.paper_reading,
                 **tr.counts(which).as_json()} for tr in tree_runs.trees]
    return {"trees": len(tree_runs.trees), "initial_conditions_per_tree": len(tree_runs.seeds),
            "seeds": list(tree_runs.seeds), "dt": tree_runs.dt, "max_angle_deg": MAX_ANGLE_DEG,
            "per_tree": per_tree, "total": tree_runs.counts(which).as_json()}


def _details(paper_runs: PaperRuns, tree_runs: TreeRuns, which: Gains) -> dict[str, Any]:
    pr = paper_runs.of(which)
    p = pr.run
    return {
        "preset": f"paper-{which}", "gains": GAINS[which], "dt": paper_runs.dt, "t_end": T_END,
        "status": p.status, "sync_error_at_80s": p.final_sync_error, "max_edge_angle_deg_at_80s": p.final_angle_deg,
        "tail_min_angle_deg": p.tail_min_angle_deg, "tail_max_angle_deg": p.tail_max_angle_deg,
        "late_max_omega": p.late_max_omega, "error_estimate": pr.error.as_json(),
        "classification": p.classification, "orthogonality_error": p.orthogonality_error,
        "criteria": {"synchronized": f"max edge angle < {SYNC_DEG:g} deg over the last {TAIL_S:g} s",
                     "not synchronized": f"max edge angle > {NOSYNC_DEG:g} deg over the last {TAIL_S:g} s, "
                                         "or diverged"},
        "robustness": _robustness(tree_runs, which),
    }


def _sampling(tree_runs: TreeRuns, which: Gains) -> dict[str, Any]:
    """How a simulation row was sampled: the preset (one fixed point) and, per 6-node tree, its runs from the
    seeded random starts (Haar axes, angles uniform in [0, MAX_ANGLE_DEG] deg; the same seeds on every tree, so
    one random family per tree, none pooled over the trees)."""
    counts: dict[int, int] = {}
    for tr, _, _ in tree_runs.runs(which):
        counts[tr.index] = counts.get(tr.index, 0) + 1
    return {"sampling_kind": "mixed",
            "families": [{"family": f"paper-{which} preset (our reading of Fig. 1)", "kind": "grid", "N": 1}]
            + [{"family": f"tree {i}: seeded random starts", "kind": "random", "N": n} for i, n in counts.items()]}


def _or_inf(x: float | None) -> float:
    return np.inf if x is None else x


def check_sim1(budget: Budget, *, paper_runs: PaperRuns, tree_runs: TreeRuns, gains: Gains = "sim1") -> ClaimResult:
    """Not synchronized at 80 s on our reading and on every tree run (``gains``: the setting read)."""
    claim = CLAIM_SIM1
    pr = paper_runs.of(gains)
    p = pr.run
    details = _details(paper_runs, tree_runs, gains)
    runs = tree_runs.runs(gains)
    worst = float(min([(p.tail_min_angle_deg or 0.0) - NOSYNC_DEG]
                      + [_or_inf(s.tail_min_angle_deg) - NOSYNC_DEG for _, _, s in runs]))
    kw: dict[str, Any] = dict(samples=1 + len(runs), seed=budget.seed, worst_margin=worst, tolerance=NOSYNC_DEG)
    if p.classification != "not synchronized":
        return claim.result("inconclusive", details=details, message=(
            f"paper-{gains} on our reading is {p.classification} at 80 s (max edge angle {p.final_angle_deg:.3g} "
            "deg)"), **kw)
    breaking = [(tr, k, s) for tr, k, s in runs if s.classification != "not synchronized"]
    if not breaking:
        return claim.result("holds-on-samples", details={**details, **_sampling(tree_runs, gains)}, message=(
            f"not synchronized at 80 s on our reading (sync error {p.final_sync_error:.3g}, error estimate "
            f"{pr.error.sync_error_final:.1e}) and in all {len(runs)} runs on the 6 trees"), **kw)
    trees_broken = sorted({tr.index for tr, _, _ in breaking})
    desc = "; ".join(f"tree {tr.index} (degrees {list(tr.degrees)}) seed {tr.seeds[k]}: {s.classification} "
                     f"(final angle {s.final_angle_deg:.2g} deg)" for tr, k, s in breaking[:4])
    details = {**details, "breaking_cases": [tr.case(gains, k) for tr, k, _ in breaking]}
    return claim.result("conditional", details=details, message=(
        f"holds on our reading of Fig. 1 (sync error {p.final_sync_error:.3g} at 80 s, sustained oscillation "
        f"max|w| {p.late_max_omega:.2g} rad/s over 40-80 s, no divergence) but depends on the graph: "
        f"{len(breaking)} of {len(runs)} tree runs with K_D = 0 do not stay away from synchronization, on tree(s) "
        f"{trees_broken}: {desc}. Extra assumption: Fig. 1 is not one of those trees."), counterexample=None, **kw)


def check_sim2(budget: Budget, *, paper_runs: PaperRuns, tree_runs: TreeRuns, gains: Gains = "sim2") -> ClaimResult:
    """Synchronized at 80 s on our reading and on every tree run (``gains``: the setting read)."""
    claim = CLAIM_SIM2
    pr = paper_runs.of(gains)
    p = pr.run
    details = _details(paper_runs, tree_runs, gains)
    runs = tree_runs.runs(gains)
    worst = float(min([SYNC_DEG - _or_inf(p.tail_max_angle_deg)]
                      + [SYNC_DEG - _or_inf(s.tail_max_angle_deg) for _, _, s in runs]))
    kw: dict[str, Any] = dict(samples=1 + len(runs), seed=budget.seed, worst_margin=worst, tolerance=SYNC_DEG)
    failing = [(tr, k, s) for tr, k, s in runs if s.classification != "synchronized"]
    if p.classification != "synchronized" or failing:
        details = {**details, "failing_cases": [tr.case(gains, k) for tr, k, _ in failing]}
        return claim.result("inconclusive", details=details, message=(
            f"paper-{gains} {p.classification}; {len(failing)} of {len(runs)} tree runs not synchronized at 80 s "
            "(not called violated: Theorem 1 allows slow convergence and no step-refinement was run)"), **kw)
    return claim.result("holds-on-samples", details={**details, **_sampling(tree_runs, gains)}, message=(
        f"synchronized on our reading (sync error {p.final_sync_error:.2e} at 80 s, error estimate "
        f"{pr.error.sync_error_final:.1e}) and in all {len(runs)} runs on the 6 trees (worst tail angle "
        f"{SYNC_DEG - worst:.2g} deg)"), **kw)


_REPLAY = {TREE_RUN_KIND: replay_tree_run}

CLAIM_SIM1 = Claim(
    id="simulation.sim1", source="paper", group="simulation", equation="Fig. 2",
    statement="with K_D,i = 0 (T = 1 s) the paper's network does not synchronize (instability)",
    latex=r"K_{D,i}=0,\ T=1\,\text{s}\ \Rightarrow\ \text{no synchronization (Fig. 2)}",
    method="simulation: paper-sim1 preset (80 s, Richardson error estimate) + every 6-node tree x seeded starts",
    check=check_sim1, requires=REQUIRES, replayers=_REPLAY,
    mutants=(Mutant("the rule's gains in place of K_D = 0", {"gains": "sim2"}, expect=("inconclusive",),
                    why="paper-sim2 synchronizes: a check of non-synchronization must not pass on its runs"),))
CLAIM_SIM2 = Claim(
    id="simulation.sim2", source="paper", group="simulation", equation="Figs. 3-5",
    statement="with K_D,i = T k_P |N_i| I the paper's network synchronizes",
    latex=r"K_{D,i}=T k_P\left|\mathcal{N}_i\right| I\ \Rightarrow\ \text{synchronization (Figs. 3-5)}",
    method="simulation: paper-sim2 preset (80 s, Richardson error estimate) + every 6-node tree x seeded starts",
    check=check_sim2, requires=REQUIRES, replayers=_REPLAY,
    mutants=(Mutant("K_D = 0 slipped in for the rule's gains", {"gains": "sim1"}, expect=("inconclusive",),
                    why="with K_D,i = 0 paper-sim1 and most tree runs do not synchronize: the check must notice"),))

CLAIMS = (CLAIM_SIM1, CLAIM_SIM2)
