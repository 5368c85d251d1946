"""Claims of the paper's simulation section: ``simulation.sim1`` (Fig. 2) and ``simulation.sim2``
(Figs. 3-5), and the runs they share with the report's simulation section.

What is simulated
-----------------
* The presets ``paper-sim1`` (``K_D,i = 0``) and ``paper-sim2`` (``K_D,i = T k_P |N_i| I``) on our
  reading of Fig. 1, over the paper's 80 s, in ONE batched call, plus a rerun at twice the step
  whose difference gives a Richardson error estimate (order 4: ``err(dt) ~ |y(dt) - y(2 dt)| / 15``);
  at the ``thorough`` level the simulator's own step-halving estimate is used instead.
* Robustness to our reading: Fig. 1's edges and the initial attitudes are not given, so both gain
  settings are also run on every non-isomorphic tree on 6 nodes (``networkx.nonisomorphic_trees(6)``,
  6 trees) from several seeded random initial attitudes (Haar axes, angles uniform in [0, 120] deg,
  rest history, ``w(0) = 0``): ONE batched simulate call per tree. The tree isomorphic to our reading
  is used with our labelling, and its batch also carries the two presets.

Classification of a run (angles are the largest relative edge angle, in degrees):
``synchronized`` when it stays below :data:`SYNC_DEG` over the last :data:`TAIL_S` seconds,
``not synchronized`` when it stays above :data:`NOSYNC_DEG` there (or the run diverged),
``undecided`` otherwise. The sync error ``max |skew_vee(R_j^T R_i)|`` is also reported; it vanishes
at 0 and at 180 degrees, so the angle is what classifies.

All runs are cached (:func:`paper_runs`, :func:`tree_runs`, keyed by plain arguments), so the report's
simulation section and these claims share them within one process.
"""

from __future__ import annotations

from functools import lru_cache

import networkx as nx
import numpy as np

from ..claims import Budget, Claim, ClaimResult
from ...sim.scenario import random_initial_attitudes
from ...errors import ConfigError
from ...core.metrics import max_edge_angle, max_omega, sync_error
from ...core.network import Network, named_topology, network_from
from ...sim.presets import preset
from ...sim.simulate import simulate
from ...core.system import PAPER_INERTIA, System

__all__ = ["CLAIMS", "REPLAYERS", "LEVELS", "paper_runs", "tree_runs", "classify", "tree_case",
           "SYNC_DEG", "NOSYNC_DEG", "TAIL_S"]

SYNC_DEG = 1.0
NOSYNC_DEG = 5.0
TAIL_S = 10.0
T_END = 80.0
SAMPLE_DT = 0.1
MAX_ANGLE_DEG = 120.0
GAINS = {"sim1": "K_D,i = 0", "sim2": "K_D,i = T k_P |N_i| I"}

#: Work per budget level: step of the preset runs, step of the robustness runs, initial
#: conditions per tree, and how the preset runs' error is estimated.
LEVELS = {
    "quick": {"paper_dt": 0.05, "robust_dt": 0.1, "n_initial": 2, "estimate": "doubling"},
    "default": {"paper_dt": 0.01, "robust_dt": 0.02, "n_initial": 8, "estimate": "halving"},
    "thorough": {"paper_dt": 0.01, "robust_dt": 0.01, "n_initial": 16, "estimate": "halving"},
}


#: The default level without the compiled loop (numba missing): the numpy loop is ~10x slower, so the
#: robustness runs use a coarser step and the preset error comes from a cheaper 2 dt rerun.
LEVELS_NUMPY = {"default": {"paper_dt": 0.01, "robust_dt": 0.05, "n_initial": 6, "estimate": "doubling"}}


def _level(level: str) -> dict:
    from ...sim.simulate import numba_available

    if level not in LEVELS:
        raise ConfigError(f"budget level must be one of {', '.join(LEVELS)}, got {level!r}")
    if level in LEVELS_NUMPY and not numba_available():
        return LEVELS_NUMPY[level]
    return LEVELS[level]


def _paper_system(network: Network, which: str) -> System:
    return System.build(network, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0,
                        K_D=0.0 if which == "sim1" else "theorem1", delay=1.0)


def classify(t: np.ndarray, angle_deg: np.ndarray, status: str = "ok") -> str:
    """``synchronized`` / ``not synchronized`` / ``undecided`` for one run (see the module notes)."""
    if status != "ok" or not np.all(np.isfinite(angle_deg)):
        return "not synchronized"
    tail = angle_deg[t >= t[-1] - TAIL_S - 1e-9]
    if tail.max() < SYNC_DEG:
        return "synchronized"
    if tail.min() > NOSYNC_DEG:
        return "not synchronized"
    return "undecided"


def _summaries(traj, network: Network, b: int) -> dict:
    R = traj.R[b]
    se = sync_error(R, network)
    ang = np.rad2deg(max_edge_angle(R, network))
    om = max_omega(traj.w[b])
    t = traj.t
    tail = t >= t[-1] - TAIL_S - 1e-9
    status = traj.status[b]
    return {"t": t, "R": R, "sync_error": se, "angle_deg": ang, "max_omega": om, "status": status,
            "diverged_time": float(traj.diverged_time[b]) if np.isfinite(traj.diverged_time[b]) else None,
            "final_sync_error": float(se[-1]), "final_angle_deg": float(ang[-1]),
            "tail_min_angle_deg": float(np.nanmin(ang[tail])) if np.any(np.isfinite(ang[tail])) else None,
            "tail_max_angle_deg": float(np.nanmax(ang[tail])) if np.any(np.isfinite(ang[tail])) else None,
            "late_max_omega": float(np.nanmax(om[t >= t[-1] / 2])),
            "orthogonality_error": float(traj.orthogonality_error[b]),
            "classification": classify(t, ang, status)}


def _batch(network: Network, systems, R0, *, dt: float, error_estimate: bool = False, progress=None):
    B = len(systems)
    return simulate(list(systems), np.asarray(R0), np.zeros((B, network.n, 3)), history="rest", dt=dt,
                    t_end=T_END, sample_dt=SAMPLE_DT, error_estimate=error_estimate, progress=progress)


@lru_cache(maxsize=8)
def initial_conditions(seed: int, count: int) -> tuple[int, ...]:
    """Seeds of the robustness runs' random initial attitudes, derived from the budget seed."""
    return tuple(int(s) for s in np.random.SeedSequence(seed).generate_state(count) % (2 ** 31))


_TREE_CACHE: dict[tuple[str, int], tuple[dict, ...]] = {}
_PAPER_CACHE: dict[str, dict] = {}


def tree_runs(level: str, seed: int, progress=None) -> tuple[dict, ...]:
    """Both gain settings on every non-isomorphic 6-node tree from seeded initial attitudes.

    One batched ``simulate`` call per tree. Returns one dict per tree (plain data + arrays):
    ``edges`` (1-based), ``degrees``, ``paper_reading`` (isomorphic to our reading of Fig. 1),
    ``seeds``, ``runs`` {"sim1": [summary, ...], "sim2": [...]} and, for our reading's tree,
    ``paper`` {"sim1": summary, "sim2": summary} of the presets at this step.
    Cached per ``(level, seed)``; ``progress(fraction)`` is only called when computing.
    """
    key = (level, int(seed))
    if key not in _TREE_CACHE:
        _TREE_CACHE[key] = _tree_runs(level, int(seed), progress)
    return _TREE_CACHE[key]


def _tree_runs(level: str, seed: int, progress) -> tuple[dict, ...]:
    cfg = _level(level)
    seeds = initial_conditions(seed, cfg["n_initial"])
    paper_net = named_topology("paper-tree")
    trees = list(nx.nonisomorphic_trees(6))
    out = []
    for k, g in enumerate(trees):
        is_paper = nx.is_isomorphic(g, paper_net.to_networkx())
        net = paper_net if is_paper else network_from(g)
        R0 = [random_initial_attitudes(6, seed=s, max_angle_deg=MAX_ANGLE_DEG) for s in seeds]
        systems = [_paper_system(net, "sim1")] * len(seeds) + [_paper_system(net, "sim2")] * len(seeds)
        R0s = R0 + R0
        if is_paper:
            systems += [preset("paper-sim1").system, preset("paper-sim2").system]
            R0s += [preset("paper-sim1").R0, preset("paper-sim2").R0]
        sub = None if progress is None else (lambda f, k=k: progress((k + f) / len(trees)))
        traj = _batch(net, systems, np.stack(R0s), dt=cfg["robust_dt"], progress=sub)
        K = len(seeds)
        rec = {"index": k + 1, "edges": net.edge_labels(), "degrees": sorted(int(d) for d in net.degrees),
               "paper_reading": bool(is_paper), "seeds": list(seeds), "dt": cfg["robust_dt"],
               "runs": {"sim1": [_summaries(traj, net, b) for b in range(K)],
                        "sim2": [_summaries(traj, net, K + b) for b in range(K)]}}
        if is_paper:
            rec["paper"] = {"sim1": _summaries(traj, net, 2 * K), "sim2": _summaries(traj, net, 2 * K + 1)}
        out.append(rec)
    return tuple(out)


def paper_runs(level: str, progress=None) -> dict:
    """``paper-sim1`` and ``paper-sim2`` (one batched call) with an error estimate per run.

    Returns {"sim1": summary, "sim2": summary, "dt", "estimate"}; each summary has ``sk``
    (skew_vee(R_i), shape (S, n, 3)) and ``error`` {"sync_error_max", "sync_error_final",
    "angle_deg_final", "method"}. Cached per level.
    """
    if level not in _PAPER_CACHE:
        _PAPER_CACHE[level] = _paper_runs(level, progress)
    return _PAPER_CACHE[level]


def _paper_runs(level: str, progress) -> dict:
    from ...core import so3

    cfg = _level(level)
    s1, s2 = preset("paper-sim1"), preset("paper-sim2")
    net = s1.system.network
    dt = cfg["paper_dt"]
    halving = cfg["estimate"] == "halving"
    sub = None if progress is None else (lambda f: progress(f * (1.0 if halving else 0.7)))
    traj = _batch(net, [s1.system, s2.system], np.stack([s1.R0, s2.R0]), dt=dt, error_estimate=halving,
                  progress=sub)
    res = {"dt": dt, "estimate": cfg["estimate"]}
    if not halving:
        sub2 = None if progress is None else (lambda f: progress(0.7 + 0.3 * f))
        ct = _batch(net, [s1.system, s2.system], np.stack([s1.R0, s2.R0]), dt=2 * dt, progress=sub2)
        coarse_pair = (_summaries(ct, net, 0), _summaries(ct, net, 1))
    for b, key in enumerate(("sim1", "sim2")):
        s = _summaries(traj, net, b)
        s["sk"] = so3.skew_vee(s["R"])
        if halving:
            ee = traj.error_estimate
            s["error"] = {"sync_error_max": float(ee["sync_error"][b]), "R_max": float(ee["R"][b]),
                          "method": f"step halving (dt/2 = {dt / 2:g} rerun, Richardson 16/15)"}
            s["error"]["sync_error_final"] = s["error"]["sync_error_max"]  # the max over time bounds the value at 80 s
            s["error"]["angle_deg_final"] = None
        else:
            c = coarse_pair[b]
            d_se = np.abs(s["sync_error"] - c["sync_error"])
            s["error"] = {"sync_error_max": float(np.nanmax(d_se) / 15.0),
                          "sync_error_final": float(d_se[-1] / 15.0),
                          "angle_deg_final": float(abs(s["final_angle_deg"] - c["final_angle_deg"]) / 15.0),
                          "difference_to_2dt": float(np.nanmax(d_se)),
                          "method": f"step doubling (rerun at 2 dt = {2 * dt:g}; order 4: |y(dt) - y(2dt)|/15)"}
        res[key] = s
    return res


def _case_for(tree: dict, which: str, k: int) -> dict:
    return tree_case(tree["edges"], which, tree["seeds"][k], tree["dt"])


def tree_case(edges, which: str, seed: int, dt: float) -> dict:
    """A replayable case (``attsync-verify replay``): one tree, one gain setting, one seeded start."""
    return {"kind": "simulation.tree-run", "edges": [list(map(int, e)) for e in edges], "gains": which,
            "gains_meaning": GAINS[which], "seed": int(seed), "max_angle_deg": MAX_ANGLE_DEG,
            "history": "rest", "omega0": 0.0, "dt": float(dt), "t_end": T_END, "sample_dt": SAMPLE_DT}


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
    traj = _batch(net, [_paper_system(net, case["gains"])], R0[None], dt=float(case["dt"]))
    s = _summaries(traj, net, 0)
    return {"classification": s["classification"], "status": s["status"], "final_sync_error": s["final_sync_error"],
            "final_angle_deg": s["final_angle_deg"], "tail_min_angle_deg": s["tail_min_angle_deg"],
            "tail_max_angle_deg": s["tail_max_angle_deg"]}


REPLAYERS = {"simulation.tree-run": replay_tree_run}


def robustness_counts(trees, which: str) -> dict:
    """Counts of classifications per tree and in total for one gain setting."""
    per_tree = []
    total = {"synchronized": 0, "undecided": 0, "not synchronized": 0}
    for tr in trees:
        c = {"synchronized": 0, "undecided": 0, "not synchronized": 0}
        for s in tr["runs"][which]:
            c[s["classification"]] += 1
        for key in c:
            total[key] += c[key]
        per_tree.append({"tree": tr["index"], "edges": tr["edges"], "paper_reading": tr["paper_reading"], **c})
    return {"per_tree": per_tree, "total": total}


def _evidence(level: str, seed: int, which: str) -> tuple[dict, dict, tuple]:
    pr = paper_runs(level)
    trees = tree_runs(level, seed)
    p = pr[which]
    counts = robustness_counts(trees, which)
    details = {
        "preset": f"paper-{which}", "gains": GAINS[which], "dt": pr["dt"], "t_end": T_END,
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


def _check_sim1(budget: Budget) -> ClaimResult:
    p, details, trees = _evidence(budget.level, budget.seed, "sim1")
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


def _check_sim2(budget: Budget) -> ClaimResult:
    p, details, trees = _evidence(budget.level, budget.seed, "sim2")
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
    check=_check_sim1)
CLAIM_SIM2 = Claim(
    id="simulation.sim2", group="simulation", equation="Figs. 3-5",
    statement="with K_D,i = T k_P |N_i| I the paper's network synchronizes",
    method="simulation: paper-sim2 preset (80 s, Richardson error estimate) + every 6-node tree x seeded starts",
    check=_check_sim2)

CLAIMS = (CLAIM_SIM1, CLAIM_SIM2)
