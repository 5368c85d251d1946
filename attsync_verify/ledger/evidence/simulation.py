"""Evidence for the paper's simulation section: the presets ``paper-sim1`` / ``paper-sim2`` over 80 s
(:class:`PaperRuns`) and both gain settings on every 6-node tree (:class:`TreeRuns`), shared by the
claims ``simulation.sim1`` / ``simulation.sim2`` and the report's simulation section.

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

Each kind is computed once per budget by the planner and handed to the claims and the section
that declare it (no module cache).
"""

from __future__ import annotations

from dataclasses import dataclass

import networkx as nx
import numpy as np

from ...core import so3
from ...core.metrics import max_edge_angle, max_omega, sync_error
from ...core.network import Network, named_topology, network_from
from ...core.system import PAPER_INERTIA, System
from ...errors import ConfigError
from ...sim.presets import preset
from ...sim.scenario import random_initial_attitudes
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind, FrozenDict, freeze

__all__ = ["PaperRuns", "TreeRuns", "KINDS", "SYNC_DEG", "NOSYNC_DEG", "TAIL_S", "T_END", "SAMPLE_DT", "MAX_ANGLE_DEG",
           "GAINS", "LEVELS", "classify", "paper_system", "run_batch", "run_summary", "tree_case", "initial_conditions",
           "robustness_counts", "compute_paper_runs", "compute_tree_runs"]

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


def paper_system(network: Network, which: str) -> System:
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


def run_summary(traj, network: Network, b: int) -> dict:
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


def run_batch(network: Network, systems, R0, *, dt: float, error_estimate: bool = False, progress=None):
    B = len(systems)
    return simulate(list(systems), np.asarray(R0), np.zeros((B, network.n, 3)), history="rest", dt=dt,
                    t_end=T_END, sample_dt=SAMPLE_DT, error_estimate=error_estimate, progress=progress)


def initial_conditions(seed: int, count: int) -> tuple[int, ...]:
    """Seeds of the robustness runs' random initial attitudes, derived from the budget seed."""
    return tuple(int(s) for s in np.random.SeedSequence(seed).generate_state(count) % (2 ** 31))


def _tree_runs(level: str, seed: int, progress) -> tuple[dict, ...]:
    """Both gain settings on every non-isomorphic 6-node tree from seeded initial attitudes.

    One batched ``simulate`` call per tree. One dict per tree (plain data + arrays): ``edges``
    (1-based), ``degrees``, ``paper_reading`` (isomorphic to our reading of Fig. 1), ``seeds``,
    ``runs`` {"sim1": [summary, ...], "sim2": [...]} and, for our reading's tree, ``paper``
    {"sim1": summary, "sim2": summary} of the presets at this step.
    """
    cfg = _level(level)
    seeds = initial_conditions(seed, cfg["n_initial"])
    paper_net = named_topology("paper-tree")
    trees = list(nx.nonisomorphic_trees(6))
    out = []
    for k, g in enumerate(trees):
        is_paper = nx.is_isomorphic(g, paper_net.to_networkx())
        net = paper_net if is_paper else network_from(g)
        R0 = [random_initial_attitudes(6, seed=s, max_angle_deg=MAX_ANGLE_DEG) for s in seeds]
        systems = [paper_system(net, "sim1")] * len(seeds) + [paper_system(net, "sim2")] * len(seeds)
        R0s = R0 + R0
        if is_paper:
            systems += [preset("paper-sim1").system, preset("paper-sim2").system]
            R0s += [preset("paper-sim1").R0, preset("paper-sim2").R0]
        sub = None if progress is None else (lambda f, k=k: progress((k + f) / len(trees)))
        traj = run_batch(net, systems, np.stack(R0s), dt=cfg["robust_dt"], progress=sub)
        K = len(seeds)
        rec = {"index": k + 1, "edges": net.edge_labels(), "degrees": sorted(int(d) for d in net.degrees),
               "paper_reading": bool(is_paper), "seeds": list(seeds), "dt": cfg["robust_dt"],
               "runs": {"sim1": [run_summary(traj, net, b) for b in range(K)],
                        "sim2": [run_summary(traj, net, K + b) for b in range(K)]}}
        if is_paper:
            rec["paper"] = {"sim1": run_summary(traj, net, 2 * K), "sim2": run_summary(traj, net, 2 * K + 1)}
        out.append(rec)
    return tuple(out)


def _paper_runs(level: str, progress) -> dict:
    """``paper-sim1`` and ``paper-sim2`` (one batched call) with an error estimate per run: each summary
    has ``sk`` (skew_vee(R_i), shape (S, n, 3)) and ``error`` {"sync_error_max", "sync_error_final",
    "angle_deg_final", "method"}."""
    cfg = _level(level)
    s1, s2 = preset("paper-sim1"), preset("paper-sim2")
    net = s1.system.network
    dt = cfg["paper_dt"]
    halving = cfg["estimate"] == "halving"
    sub = None if progress is None else (lambda f: progress(f * (1.0 if halving else 0.7)))
    traj = run_batch(net, [s1.system, s2.system], np.stack([s1.R0, s2.R0]), dt=dt, error_estimate=halving,
                  progress=sub)
    res = {"dt": dt, "estimate": cfg["estimate"]}
    if not halving:
        sub2 = None if progress is None else (lambda f: progress(0.7 + 0.3 * f))
        ct = run_batch(net, [s1.system, s2.system], np.stack([s1.R0, s2.R0]), dt=2 * dt, progress=sub2)
        coarse_pair = (run_summary(ct, net, 0), run_summary(ct, net, 1))
    for b, key in enumerate(("sim1", "sim2")):
        s = run_summary(traj, net, b)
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


def tree_case(edges, which: str, seed: int, dt: float) -> dict:
    """A replayable case (``attsync-verify replay``): one tree, one gain setting, one seeded start."""
    return {"kind": "simulation.tree-run", "edges": [list(map(int, e)) for e in edges], "gains": which,
            "gains_meaning": GAINS[which], "seed": int(seed), "max_angle_deg": MAX_ANGLE_DEG,
            "history": "rest", "omega0": 0.0, "dt": float(dt), "t_end": T_END, "sample_dt": SAMPLE_DT}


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


@dataclass(frozen=True)
class PaperRuns:
    """``paper-sim1`` and ``paper-sim2`` over 80 s with an error estimate each.

    Attributes
    ----------
    dt : float
        The step of both runs.
    estimate : str
        ``halving`` (the simulator's step-halving estimate) or ``doubling`` (a rerun at 2 dt).
    runs : FrozenDict
        ``{"sim1": summary, "sim2": summary}`` (see :func:`run_summary`; plus ``sk`` and ``error``).
    """

    dt: float
    estimate: str
    runs: FrozenDict

    def __getitem__(self, which: str) -> FrozenDict:
        return self.runs[which]


@dataclass(frozen=True)
class TreeRuns:
    """Both gain settings on every non-isomorphic 6-node tree (``trees``: one frozen dict per tree)."""

    level: str
    seed: int
    trees: tuple

    @property
    def seeds(self) -> tuple:
        return self.trees[0]["seeds"]

    @property
    def dt(self) -> float:
        return self.trees[0]["dt"]


def compute_paper_runs(budget: Budget, progress) -> PaperRuns:
    res = _paper_runs(budget.level, progress)
    return PaperRuns(dt=res["dt"], estimate=res["estimate"], runs=freeze({k: res[k] for k in ("sim1", "sim2")}))


def compute_tree_runs(budget: Budget, progress) -> TreeRuns:
    return TreeRuns(level=budget.level, seed=budget.seed, trees=freeze(_tree_runs(budget.level, budget.seed, progress)))


KINDS = (
    EvidenceKind("paper_runs", compute_paper_runs, title="paper-sim1 and paper-sim2 over 80 s, with error estimates",
                 cost=1.0),
    EvidenceKind("tree_runs", compute_tree_runs, title="both gain settings on every 6-node tree, seeded starts",
                 cost=1.5),
)
