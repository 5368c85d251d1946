"""Evidence for the paper's simulation section: the presets ``paper-sim1`` / ``paper-sim2`` over 80 s
(:class:`PaperRuns`) and both gain settings on every 6-node tree (:class:`TreeRuns`), shared by the
claims ``simulation.sim1`` / ``simulation.sim2`` and the report's simulation section.

What is simulated
-----------------
* The presets ``paper-sim1`` (``K_D,i = 0``) and ``paper-sim2`` (``K_D,i = T k_P |N_i| I``) on our
  reading of Fig. 1, over the paper's 80 s, in ONE batched call, plus a rerun at twice the step
  whose difference gives a Richardson error estimate (order 4: ``err(dt) ~ |y(dt) - y(2 dt)| / 15``);
  where the level's table says ``halving`` the simulator's own step-halving estimate is used instead.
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

The sizes per budget level are the table :data:`SIZES` (:data:`SIZES_NUMPY` without the compiled loop);
the seeds of the robustness runs come from the stream ``budget.rng("tree_runs")``. Each kind is computed
once per budget by the planner and handed to the claims and the section that declare it (no module cache).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Literal

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from ...core import so3
from ...core.metrics import max_edge_angle, max_omega, sync_error
from ...core.network import Network, named_topology, network_from
from ...core.system import System, paper_system
from ...sim.presets import preset
from ...sim.scenario import random_initial_attitudes
from ...sim.simulate import Trajectory, numba_available, simulate
from ..budget import Budget
from .base import EvidenceKind, freeze

__all__ = ["PaperRuns", "PaperRun", "ErrorEstimate", "RunSummary", "ClassCounts", "TreeRecord", "TreeRuns",
           "SimulationSizes", "KINDS", "SYNC_DEG", "NOSYNC_DEG", "TAIL_S", "T_END", "SAMPLE_DT", "MAX_ANGLE_DEG",
           "GAINS", "GAIN_K_D", "SIZES", "SIZES_NUMPY", "Gains", "sizes", "classify", "gain_system", "run_batch",
           "run_summary", "tree_case", "initial_conditions", "compute_paper_runs", "compute_tree_runs"]

SYNC_DEG = 1.0
NOSYNC_DEG = 5.0
TAIL_S = 10.0
T_END = 80.0
SAMPLE_DT = 0.1
MAX_ANGLE_DEG = 120.0

#: The paper's two gain settings: ``sim1`` (Fig. 2) and ``sim2`` (Figs. 3-5).
Gains = Literal["sim1", "sim2"]
#: Each setting in words (the cases and the report say it this way).
GAINS: Mapping[str, str] = {"sim1": "K_D,i = 0", "sim2": "K_D,i = T k_P |N_i| I"}
#: Each setting's ``K_D`` as :func:`~attsync_verify.core.system.paper_system` takes it.
GAIN_K_D: Mapping[str, float | str] = {"sim1": 0.0, "sim2": "theorem1"}


@dataclass(frozen=True)
class SimulationSizes:
    """The work of one budget level: the step of the preset runs, the step of the robustness runs, the
    initial conditions per tree, and how the preset runs' error is estimated (``halving``: the
    simulator's step-halving estimate; ``doubling``: a rerun at 2 dt)."""

    paper_dt: float
    robust_dt: float
    n_initial: int
    estimate: Literal["halving", "doubling"]


#: Work per budget level (:meth:`Budget.pick`).
SIZES: Mapping[str, SimulationSizes] = {
    "quick": SimulationSizes(paper_dt=0.05, robust_dt=0.1, n_initial=2, estimate="doubling"),
    "default": SimulationSizes(paper_dt=0.01, robust_dt=0.02, n_initial=8, estimate="halving"),
    "thorough": SimulationSizes(paper_dt=0.01, robust_dt=0.01, n_initial=16, estimate="halving"),
}
#: The same without the compiled loop (numba missing): the numpy loop is ~10x slower, so at the default
#: level the robustness runs use a coarser step and the preset error comes from a cheaper 2 dt rerun.
SIZES_NUMPY: Mapping[str, SimulationSizes] = {
    **SIZES, "default": SimulationSizes(paper_dt=0.01, robust_dt=0.05, n_initial=6, estimate="doubling")}


def sizes(budget: Budget) -> SimulationSizes:
    """The sizes of ``budget``'s level (:data:`SIZES`, or :data:`SIZES_NUMPY` without numba)."""
    return budget.pick(SIZES if numba_available() else SIZES_NUMPY)


def gain_system(network: Network, which: Gains) -> System:
    """The paper's bodies and gains on ``network`` with the ``K_D`` of the setting ``which``."""
    return paper_system(network, K_D=GAIN_K_D[which])


def classify(t: NDArray[np.float64], angle_deg: NDArray[np.float64], status: str = "ok") -> str:
    """``synchronized`` / ``not synchronized`` / ``undecided`` for one run (see the module notes)."""
    if status != "ok" or not np.all(np.isfinite(angle_deg)):
        return "not synchronized"
    tail = angle_deg[t >= t[-1] - TAIL_S - 1e-9]
    if tail.max() < SYNC_DEG:
        return "synchronized"
    if tail.min() > NOSYNC_DEG:
        return "not synchronized"
    return "undecided"


@dataclass(frozen=True, eq=False)
class RunSummary:
    """One run: its samples (read-only arrays, time first) and what classifies it.

    ``t`` (S,), ``R`` (S, n, 3, 3), ``sync_error``, ``angle_deg`` (the largest edge angle) and
    ``max_omega`` (S,); ``tail_*`` over the last :data:`TAIL_S` seconds (None when not finite there);
    ``late_max_omega`` over the second half; ``classification`` by :func:`classify`.
    """

    t: NDArray[np.float64]
    R: NDArray[np.float64]
    sync_error: NDArray[np.float64]
    angle_deg: NDArray[np.float64]
    max_omega: NDArray[np.float64]
    status: str
    diverged_time: float | None
    final_sync_error: float
    final_angle_deg: float
    tail_min_angle_deg: float | None
    tail_max_angle_deg: float | None
    late_max_omega: float
    orthogonality_error: float
    classification: str


def run_summary(traj: Trajectory, network: Network, b: int) -> RunSummary:
    """The summary of run ``b`` of the batched ``traj`` on ``network``."""
    R = traj.R[b]
    se = sync_error(R, network)
    ang = np.rad2deg(max_edge_angle(R, network))
    om = max_omega(traj.w[b])
    t = traj.t
    tail = t >= t[-1] - TAIL_S - 1e-9
    status = str(traj.status[b])
    finite_tail = bool(np.any(np.isfinite(ang[tail])))
    return RunSummary(
        t=freeze(t), R=freeze(R), sync_error=freeze(se), angle_deg=freeze(ang), max_omega=freeze(om), status=status,
        diverged_time=float(traj.diverged_time[b]) if np.isfinite(traj.diverged_time[b]) else None,
        final_sync_error=float(se[-1]), final_angle_deg=float(ang[-1]),
        tail_min_angle_deg=float(np.nanmin(ang[tail])) if finite_tail else None,
        tail_max_angle_deg=float(np.nanmax(ang[tail])) if finite_tail else None,
        late_max_omega=float(np.nanmax(om[t >= t[-1] / 2])), orthogonality_error=float(traj.orthogonality_error[b]),
        classification=classify(t, ang, status))


def run_batch(network: Network, systems: Sequence[System], R0: NDArray[np.float64], *, dt: float,
              error_estimate: bool = False, progress: Callable[[float], None] | None = None,
              t_end: float = T_END, sample_dt: float = SAMPLE_DT, history: str = "rest",
              w0: NDArray[np.float64] | None = None) -> Trajectory:
    """Every system of ``systems`` on ``network`` from ``R0`` (B, n, 3, 3), rest history, w(0) = 0, over
    :data:`T_END` seconds sampled every :data:`SAMPLE_DT`: one batched simulate call. A replayed case
    passes its own ``t_end``, ``sample_dt``, ``history`` and ``w0`` (B, n, 3)."""
    B = len(systems)
    w = np.zeros((B, network.n, 3)) if w0 is None else np.asarray(w0, dtype=float)
    return simulate(list(systems), np.asarray(R0), w, history=history, dt=dt,
                    t_end=t_end, sample_dt=sample_dt, error_estimate=error_estimate, progress=progress)


def initial_conditions(budget: Budget, count: int) -> tuple[int, ...]:
    """Seeds of the robustness runs' random initial attitudes, from the stream ``budget.rng("tree_runs")``."""
    return tuple(int(s) for s in budget.rng("tree_runs").integers(0, 2 ** 31, size=count))


# --------------------------------------------------------------------------- the presets
@dataclass(frozen=True)
class ErrorEstimate:
    """The error estimate of a preset run: of the largest sync error over time, of the sync error at 80 s
    and of the final edge angle (None when the method gives none), with the method in words; ``R_max``
    (step halving: of the attitudes) or ``difference_to_2dt`` (step doubling: the raw difference)."""

    method: str
    sync_error_max: float
    sync_error_final: float
    angle_deg_final: float | None
    R_max: float | None = None
    difference_to_2dt: float | None = None

    def as_json(self) -> dict[str, float | str | None]:
        out: dict[str, float | str | None] = {"sync_error_max": self.sync_error_max}
        if self.R_max is not None:
            out.update(R_max=self.R_max)
        out.update(sync_error_final=self.sync_error_final, angle_deg_final=self.angle_deg_final)
        if self.difference_to_2dt is not None:
            out.update(difference_to_2dt=self.difference_to_2dt)
        out.update(method=self.method)
        return out


@dataclass(frozen=True, eq=False)
class PaperRun:
    """A preset run: its summary, ``skew_vee(R_i)`` of every body (S, n, 3) and its error estimate."""

    run: RunSummary
    sk: NDArray[np.float64]
    error: ErrorEstimate


@dataclass(frozen=True, eq=False)
class PaperRuns:
    """``paper-sim1`` and ``paper-sim2`` over 80 s with an error estimate each, at the step ``dt``;
    ``estimate`` is ``halving`` or ``doubling`` (:class:`SimulationSizes`)."""

    dt: float
    estimate: str
    sim1: PaperRun
    sim2: PaperRun

    def of(self, which: Gains) -> PaperRun:
        """The preset run of the gain setting ``which``."""
        return self.sim1 if which == "sim1" else self.sim2


def _paper_runs(budget: Budget, progress: Callable[[float], None] | None) -> PaperRuns:
    """``paper-sim1`` and ``paper-sim2`` (one batched call) with an error estimate per run."""
    cfg = sizes(budget)
    s1, s2 = preset("paper-sim1"), preset("paper-sim2")
    net = s1.system.network
    dt = cfg.paper_dt
    halving = cfg.estimate == "halving"
    systems, R0 = [s1.system, s2.system], np.stack([s1.R0, s2.R0])
    sub = None if progress is None else (lambda f: progress(f * (1.0 if halving else 0.7)))
    traj = run_batch(net, systems, R0, dt=dt, error_estimate=halving, progress=sub)
    coarse: tuple[RunSummary, ...] = ()
    if not halving:
        sub2 = None if progress is None else (lambda f: progress(0.7 + 0.3 * f))
        ct = run_batch(net, systems, R0, dt=2 * dt, progress=sub2)
        coarse = (run_summary(ct, net, 0), run_summary(ct, net, 1))
    halved = traj.error_estimate if halving else None
    runs = []
    for b in range(2):
        s = run_summary(traj, net, b)
        if halved is not None:
            se_max = float(halved["sync_error"][b])
            err = ErrorEstimate(method=f"step halving (dt/2 = {dt / 2:g} rerun, Richardson 16/15)",
                                sync_error_max=se_max, R_max=float(halved["R"][b]),
                                sync_error_final=se_max,  # the max over time bounds the value at 80 s
                                angle_deg_final=None)
        else:
            c = coarse[b]
            d_se = np.abs(s.sync_error - c.sync_error)
            err = ErrorEstimate(method=f"step doubling (rerun at 2 dt = {2 * dt:g}; order 4: |y(dt) - y(2dt)|/15)",
                                sync_error_max=float(np.nanmax(d_se) / 15.0), sync_error_final=float(d_se[-1] / 15.0),
                                angle_deg_final=float(abs(s.final_angle_deg - c.final_angle_deg) / 15.0),
                                difference_to_2dt=float(np.nanmax(d_se)))
        runs.append(PaperRun(run=s, sk=freeze(so3.skew_vee(s.R)), error=err))
    return PaperRuns(dt=dt, estimate=cfg.estimate, sim1=runs[0], sim2=runs[1])


# --------------------------------------------------------------------------- every 6-node tree
@dataclass(frozen=True)
class ClassCounts:
    """How many runs are synchronized / undecided / not synchronized."""

    synchronized: int = 0
    undecided: int = 0
    not_synchronized: int = 0

    @classmethod
    def of(cls, runs: Sequence[RunSummary]) -> ClassCounts:
        c = [r.classification for r in runs]
        return cls(c.count("synchronized"), c.count("undecided"), c.count("not synchronized"))

    def __add__(self, other: ClassCounts) -> ClassCounts:
        return ClassCounts(self.synchronized + other.synchronized, self.undecided + other.undecided,
                           self.not_synchronized + other.not_synchronized)

    def as_json(self) -> dict[str, int]:
        return {"synchronized": self.synchronized, "undecided": self.undecided,
                "not synchronized": self.not_synchronized}


@dataclass(frozen=True, eq=False)
class TreeRecord:
    """Both gain settings on one 6-node tree: ``edges`` (1-based), ``degrees`` (sorted), ``paper_reading``
    (isomorphic to our reading of Fig. 1, then used with our labelling), the ``seeds`` of the initial
    attitudes, the step ``dt``, one run per seed and setting (``sim1``, ``sim2``) and, on our reading's
    tree, the two presets at this step (``presets``)."""

    index: int
    edges: tuple[tuple[int, int], ...]
    degrees: tuple[int, ...]
    paper_reading: bool
    seeds: tuple[int, ...]
    dt: float
    sim1: tuple[RunSummary, ...]
    sim2: tuple[RunSummary, ...]
    presets: tuple[RunSummary, ...] = ()

    def runs(self, which: Gains) -> tuple[RunSummary, ...]:
        """The runs of the gain setting ``which`` (one per seed)."""
        return self.sim1 if which == "sim1" else self.sim2

    def counts(self, which: Gains) -> ClassCounts:
        return ClassCounts.of(self.runs(which))

    def smallest_tail_angle_deg(self, which: Gains) -> float | None:
        """The smallest edge angle over the last :data:`TAIL_S` s of any run of ``which`` (None: none finite)."""
        v = [r.tail_min_angle_deg for r in self.runs(which) if r.tail_min_angle_deg is not None]
        return min(v) if v else None

    def largest_tail_angle_deg(self, which: Gains) -> float | None:
        """The largest edge angle over the last :data:`TAIL_S` s of any run of ``which`` (None: none finite)."""
        v = [r.tail_max_angle_deg for r in self.runs(which) if r.tail_max_angle_deg is not None]
        return max(v) if v else None

    def case(self, which: Gains, k: int) -> dict:
        """The replayable case of run ``k`` of ``which`` (:func:`tree_case`)."""
        return tree_case(self.edges, which, self.seeds[k], self.dt)


@dataclass(frozen=True, eq=False)
class TreeRuns:
    """Both gain settings on every non-isomorphic 6-node tree (``trees``: one :class:`TreeRecord` each)."""

    level: str
    seed: int
    trees: tuple[TreeRecord, ...]

    @property
    def seeds(self) -> tuple[int, ...]:
        return self.trees[0].seeds

    @property
    def dt(self) -> float:
        return self.trees[0].dt

    def counts(self, which: Gains) -> ClassCounts:
        """The classifications of ``which`` over every tree."""
        total = ClassCounts()
        for tr in self.trees:
            total = total + tr.counts(which)
        return total

    def runs(self, which: Gains) -> list[tuple[TreeRecord, int, RunSummary]]:
        """(tree, k, run) for every run of ``which``, tree by tree."""
        return [(tr, k, s) for tr in self.trees for k, s in enumerate(tr.runs(which))]


def _tree_runs(budget: Budget, progress: Callable[[float], None] | None) -> TreeRuns:
    """Both gain settings on every non-isomorphic 6-node tree from seeded initial attitudes: one batched
    ``simulate`` call per tree (its batch: the seeds with K_D = 0, the seeds with the rule, and on our
    reading's tree the two presets)."""
    cfg = sizes(budget)
    seeds = initial_conditions(budget, cfg.n_initial)
    paper_net = named_topology("paper-tree")
    trees = list(nx.nonisomorphic_trees(6))
    out = []
    K = len(seeds)
    for k, g in enumerate(trees):
        is_paper = bool(nx.is_isomorphic(g, paper_net.to_networkx()))
        net = paper_net if is_paper else network_from(g)
        R0 = [random_initial_attitudes(6, seed=s, max_angle_deg=MAX_ANGLE_DEG) for s in seeds]
        systems = [gain_system(net, "sim1")] * K + [gain_system(net, "sim2")] * K
        R0s = R0 + R0
        if is_paper:
            systems += [preset("paper-sim1").system, preset("paper-sim2").system]
            R0s += [preset("paper-sim1").R0, preset("paper-sim2").R0]
        sub = None if progress is None else (lambda f, k=k: progress((k + f) / len(trees)))
        traj = run_batch(net, systems, np.stack(R0s), dt=cfg.robust_dt, progress=sub)
        out.append(TreeRecord(
            index=k + 1, edges=tuple((int(a), int(b)) for a, b in net.edge_labels()),
            degrees=tuple(sorted(int(d) for d in net.degrees)), paper_reading=is_paper, seeds=seeds,
            dt=cfg.robust_dt, sim1=tuple(run_summary(traj, net, b) for b in range(K)),
            sim2=tuple(run_summary(traj, net, K + b) for b in range(K)),
            presets=(run_summary(traj, net, 2 * K), run_summary(traj, net, 2 * K + 1)) if is_paper else ()))
    return TreeRuns(level=budget.level, seed=budget.seed, trees=tuple(out))


def tree_case(edges: Sequence[Sequence[int]], which: str, seed: int, dt: float) -> dict:
    """A replayable case (``attsync-verify replay``): one tree, one gain setting, one seeded start."""
    return {"kind": "simulation.tree-run", "edges": [list(map(int, e)) for e in edges], "gains": which,
            "gains_meaning": GAINS[which], "seed": int(seed), "max_angle_deg": MAX_ANGLE_DEG,
            "history": "rest", "omega0": 0.0, "dt": float(dt), "t_end": T_END, "sample_dt": SAMPLE_DT}


def compute_paper_runs(budget: Budget, progress: Callable[[float], None] | None) -> PaperRuns:
    return _paper_runs(budget, progress)


def compute_tree_runs(budget: Budget, progress: Callable[[float], None] | None) -> TreeRuns:
    return _tree_runs(budget, progress)


KINDS = (
    EvidenceKind("paper_runs", compute_paper_runs, title="paper-sim1 and paper-sim2 over 80 s, with error estimates",
                 cost=1.0),
    EvidenceKind("tree_runs", compute_tree_runs, title="both gain settings on every 6-node tree, seeded starts",
                 cost=1.5),
)
