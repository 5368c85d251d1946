"""The runs of a scenario report, typed: one :class:`ScenarioRun` per run (the scenario's own initial
condition and its random starts), with Theorem 2's assumption and the synchronization verdict of
:mod:`attsync_verify.analysis.theorem2`, V and W, the thinned series of the figures; their summary and basin
estimate (:class:`ScenarioRuns`, the evidence ``scenario_runs`` of :mod:`attsync_verify.ledger.evidence.scenario`).

The search adapter: a run's two reports are what a row of the search (:mod:`attsync_verify.search`) carries as
its ``assumption`` and ``sync``, and a run is saved in the search's replayable case format (``search-case``).
:func:`run_reports` is the one place the reports' keys are read and :func:`search_case` the one place that case
is written, so a change of either shape is a change here alone.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ..._version import __version__
from ...analysis.functional import FunctionalSeries
from ...analysis.theorem2 import DEFAULT_CRITERIA, SyncCriteria, assumption_report, pair_margins, sync_report
from ...core import so3
from ...core.metrics import edge_angles
from ...search import CASE_KIND
from ...sim.presets import Scenario
from ...sim.scenario import VerifySpec
from ...sim.simulate import Trajectory
from ..budget import Budget
from .base import FrozenDict
from .cyclic import wilson
from .functional import FunctionalRuns, Group
from .scenario_equilibria import as_json, from_record

__all__ = ["FIGURE_POINTS", "FIGURE_RUNS", "SAVED_CASES", "STARTS", "Assumption", "Sync", "run_reports",
           "RunFunctional", "RunSeries", "ScenarioRun", "RunsSummary", "Basin", "ScenarioRuns", "draw_starts",
           "runs_space", "search_case", "scenario_run", "runs_summary", "basin", "saved_runs"]

#: Points kept per time series for the report's figures.
FIGURE_POINTS = 400
#: Random starts drawn in the report's random-starts figure (the initial condition besides).
FIGURE_RUNS = 64
#: Runs that did not synchronize saved as replayable cases of the report (the first ones).
SAVED_CASES = 3
#: The random starts' streams: start k is drawn from ``budget.rng(f"{STARTS}/start {k}")``.
STARTS = "scenario_runs"


def _readonly(a: Any) -> NDArray[np.float64]:
    b = np.array(a, dtype=float, copy=True)
    b.flags.writeable = False
    return b


@dataclass(frozen=True)
class Assumption:
    """Theorem 2's assumption along one run (:func:`~attsync_verify.analysis.theorem2.assumption_report`):
    the least margin ``min lambda_min(R_l^T R_i + R_i^T R_l)``, where and when, whether it ``held_throughout``,
    its failures and ``holds`` (``always`` | ``eventually`` | ``fails-at-end`` | ``never``)."""

    min_margin: float | None
    worst_pair: tuple[int, int] | None
    worst_time: float | None
    worst_angle_deg: float | None
    held_throughout: bool
    first_failure_time: float | None
    last_failure_time: float | None
    failure_duration: float | None
    margin_final: float | None
    holds: str
    samples: int

    def as_dict(self) -> dict:
        return as_json(self)


@dataclass(frozen=True)
class Sync:
    """The synchronization verdict of one run (:func:`~attsync_verify.analysis.theorem2.sync_report`): over
    the final window, ``synchronized``, ``settled``, ``settled_unsynchronized``, the ``state`` (``synchronized``
    | ``equilibrium`` | ``unsettled`` | ``diverged``), the largest edge angle, ``|w|`` and residual of (24), and
    the final edge angles (one per edge, in ``edges`` order)."""

    edges: tuple[tuple[int, ...], ...]
    definition: str
    synchronized: bool
    settled: bool
    settled_unsynchronized: bool
    state: str
    max_edge_angle_deg: float | None
    max_omega: float | None
    residual24: float | None
    edge_angles_deg_final: tuple[float, ...]
    final_time: float

    def as_dict(self) -> dict:
        return as_json(self)


def run_reports(assumption: Mapping[str, Any], sync: Mapping[str, Any]) -> tuple[Assumption, Sync]:
    """The adapter of a run's ``analysis.theorem2`` reports (what a search row's ``assumption`` and ``sync``
    hold): the one place their keys are read."""
    return from_record(Assumption, assumption), from_record(Sync, sync)


@dataclass(frozen=True)
class RunFunctional:
    """V and W along one run: their values at 0 and at the end, V's largest rise, the largest dV/dt and
    dW/dt over t > 0, the fraction of samples with dV/dt > 0 and the run's scale (of the rounding level)."""

    V0: float
    W0: float
    V_final: float | None
    W_final: float | None
    max_V_minus_V0: float
    max_dVdt_t_gt_0: float | None
    fraction_dVdt_positive: float
    max_dWdt_t_gt_0: float | None
    scale: float

    @property
    def V_rises(self) -> bool:
        """V rises above V(0) by more than the rounding level at some sample."""
        return self.max_V_minus_V0 > 1e-9 * self.scale


@dataclass(frozen=True, eq=False)
class RunSeries:
    """One run thinned to at most :data:`FIGURE_POINTS` samples for the figures: ``t``, the largest edge
    angle, and (the initial condition only) the assumption's margin, V, W and their derivatives."""

    t: NDArray[np.float64]
    max_edge_angle_deg: NDArray[np.float64]
    min_pair_margin: NDArray[np.float64] | None = None
    V: NDArray[np.float64] | None = None
    W: NDArray[np.float64] | None = None
    dVdt: NDArray[np.float64] | None = None
    dWdt: NDArray[np.float64] | None = None


@dataclass(frozen=True, eq=False)
class ScenarioRun:
    """One run of the scenario (run 0: its own initial condition; run k: random start k): the start
    (``R0``, its rotation vectors, ``w0``), the simulator's status, Theorem 2's assumption and the sync
    verdict, V and W, ``twisted_q`` (a settled equilibrium of a cycle graph whose edges all turn by
    ``360 q / n`` degrees, else None), the thinned ``series``, the attitudes ``R_final`` at ``t_end`` and the edge
    angles at the start of the final window (``edge_angles_deg_before``, ``edges`` order: whether an unsettled
    run still moves toward an equilibrium)."""

    label: str
    index: int
    R0: NDArray[np.float64]
    rotation_vectors: NDArray[np.float64]
    w0: NDArray[np.float64]
    status: str
    diverged_time: float | None
    sync: Sync
    assumption: Assumption
    functional: RunFunctional
    twisted_q: int | None
    series: RunSeries = field(repr=False)
    R_final: NDArray[np.float64] = field(repr=False)
    edge_angles_deg_before: tuple[float, ...] = ()

    @property
    def final_state(self) -> str:
        """Where the run ends, in words (``synchronized``, ``twisted equilibrium q = 1``, ...)."""
        if self.sync.synchronized:
            return "synchronized"
        if self.twisted_q is not None:
            return f"twisted equilibrium q = {self.twisted_q}"
        return "other unsynchronized equilibrium" if self.sync.state == "equilibrium" else self.sync.state

    @property
    def cell(self) -> str:
        """The search's four-cell classification: ``held``/``failed`` (the assumption) and ``sync``/``no-sync``."""
        return (f"{'held' if self.assumption.held_throughout else 'failed'}/"
                f"{'sync' if self.sync.synchronized else 'no-sync'}")


@dataclass(frozen=True)
class RunsSummary:
    """What the report says about the runs: their number, the grid, the starts' distribution, the initial
    condition's outcome, V and W over every run, and how many runs the random-starts figure draws."""

    count: int
    dt: float
    t_end: float
    seed: int
    distribution: str
    cone_deg: float | None
    ic_state: str
    ic_synchronized: bool
    ic_max_edge_angle_deg: float | None
    ic_status: str
    ic_assumption_holds: str
    ic_assumption_min_margin: float | None
    ic_first_failure_time: float | None
    ic_V0: float
    ic_max_V_minus_V0: float
    ic_max_dVdt: float | None
    ic_max_dWdt: float | None
    max_dVdt: float | None
    max_dWdt: float | None
    runs_V_rises: int
    diverged: int
    starts_drawn: int
    starts_not_drawn: int

    def as_dict(self) -> dict:
        return as_json(self)


@dataclass(frozen=True)
class Basin:
    """How many random starts synchronize (Wilson 95% interval), their final states and cells, and Theorem
    2's assumption along them (the initial condition, run 0, is apart)."""

    starts: int
    synchronized: int
    fraction: float | None
    wilson_lo: float | None
    wilson_hi: float | None
    states: FrozenDict
    cells: FrozenDict
    assumption_held: int
    assumption_held_at_0: int
    twisted: int

    def as_dict(self) -> dict:
        return as_json(self)


@dataclass(frozen=True, eq=False)
class ScenarioRuns:
    """The scenario's initial condition (run 0) and its random starts (runs 1..K).

    ``runs``: one :class:`ScenarioRun` each; ``functional``: the runs as
    :class:`~attsync_verify.ledger.evidence.functional.FunctionalRuns` (what the functional checks read);
    ``seed``, ``distribution``, ``cone_deg`` describe the starts, ``space`` says it in words
    (:func:`runs_space`); ``criteria`` decide synchronization; ``summary`` and ``basin`` are what the report
    shows; ``saved``: the indices of the runs saved as cases (the first :data:`SAVED_CASES` that end
    unsynchronized: the initial condition, or a run that settled).
    """

    runs: tuple[ScenarioRun, ...]
    functional: FunctionalRuns
    seed: int
    distribution: str
    cone_deg: float | None
    dt: float
    t_end: float
    criteria: SyncCriteria
    space: str
    summary: RunsSummary
    basin: Basin
    saved: tuple[int, ...]


def draw_starts(n: int, spec: VerifySpec, budget: Budget) -> np.ndarray:
    """The ``spec.starts`` random initial attitudes, shape ``(K, n, 3, 3)``.

    Start ``k`` (1-based) is drawn from the stream ``budget.rng("scenario_runs/start k")`` alone, so adding
    starts never changes the earlier ones. ``haar``: independent Haar-uniform attitudes; ``cone``: a
    Haar-uniform centre times ``exp(theta u)`` per body, ``u`` uniform on the sphere and ``theta`` uniform in
    ``[0, cone_deg]``.

    >>> from attsync_verify.sim.scenario import VerifySpec
    >>> draw_starts(4, VerifySpec(starts=3), Budget(seed=0)).shape
    (3, 4, 3, 3)
    """
    out = np.empty((spec.starts, n, 3, 3))
    for k in range(spec.starts):
        rng = budget.rng(f"{STARTS}/start {k + 1}")
        if spec.distribution == "haar":
            out[k] = so3.random_rotations(rng, (n,))
        else:
            center = so3.random_rotations(rng)
            u = rng.standard_normal((n, 3))
            u /= np.linalg.norm(u, axis=-1, keepdims=True)
            theta = rng.uniform(0.0, math.radians(spec.cone_deg), size=(n, 1))
            out[k] = center @ so3.exp(u * theta)
    return out


def runs_space(scenario: Scenario, spec: VerifySpec, seed: int) -> str:
    """The sampled space of the scenario's runs, in words (what a sampled verdict states).

    >>> from attsync_verify.sim.presets import preset
    >>> runs_space(preset("paper-sim2"), VerifySpec(starts=2), 7)[:45]
    "the scenario's initial condition and 2 random"
    """
    sc = scenario
    dist = "Haar-uniform attitudes" if spec.distribution == "haar" else \
        f"attitudes within {spec.cone_deg:g} deg of a Haar-uniform centre"
    return (f"the scenario's initial condition and {spec.starts} random starts ({dist}, at rest, "
            f"{sc.history} history, seed {seed}: start k from budget.rng('{STARTS}/start k')); dt = {sc.dt:g} s, "
            f"t_end = {sc.t_end:g} s, every sample of dt")


def search_case(scenario: Scenario, runs: ScenarioRuns, run: ScenarioRun, *, meets_rule: bool, label: str) -> dict:
    """A replayable ``search-case`` (``attsync-verify replay FILE``) for one run of the scenario: the search's
    case format (:func:`attsync_verify.search.make_case`), written here alone."""
    sc = scenario
    system = sc.system
    return {
        "kind": CASE_KIND, "schema_version": 1, "version": __version__, "label": label, "index": run.index,
        "seed": runs.seed, "graph": system.network.name, "family": "tree" if system.network.is_tree else "cyclic",
        "scenario": sc.name, "system": system.describe(), "K_D_factor": None, "meets_rule": meets_rule,
        "init": {"kind": "scenario" if run.index == 0 else runs.distribution, "run": run.label},
        "history": sc.history, "dt": sc.dt, "t_end": sc.t_end, "sample_dt": sc.dt, "confirm_factor": 1.0,
        "criteria": runs.criteria.as_dict(), "R0": run.R0, "w0": run.w0, "rotation_vectors": run.rotation_vectors,
        "expected": {"classification": {"cell": run.cell, "synchronized": run.sync.synchronized},
                     "assumption": run.assumption.as_dict(), "sync": run.sync.as_dict(), "confirm": None},
    }


def _max_t_gt_0(x: np.ndarray) -> float | None:
    y = x[1:]
    y = y[np.isfinite(y)]
    return float(y.max()) if y.size else None


def _twisted_q(angles_deg, n: int, is_cycle: bool) -> int | None:
    """q when every edge of a cycle graph turns by 360 q / n degrees (to 1 degree), else None."""
    a = np.asarray(angles_deg, dtype=float)
    if not is_cycle or a.size == 0 or not np.all(np.isfinite(a)) or a.max() - a.min() > 1.0:
        return None
    q = int(round(a.mean() * n / 360.0))
    return q if q >= 1 and abs(a.mean() - 360.0 * q / n) <= 1.0 else None


def _thin_index(S: int) -> np.ndarray:
    step = max(1, int(math.ceil(S / FIGURE_POINTS)))
    return np.arange(0, S, step)


def scenario_run(label: str, k: int, group: Group, b: int, traj: Trajectory, fs: FunctionalSeries, *, is_cycle: bool,
                 dense_series: bool) -> ScenarioRun:
    """Run ``b`` of a simulated group (run ``k`` of the scenario) as a :class:`ScenarioRun`: its reports
    (read by :func:`run_reports`), V and W, and its thinned series (dense for the initial condition)."""
    t = traj.t
    R, w = traj.R[b], traj.w[b]
    status = traj.status[b]
    asm, syn = run_reports(assumption_report(t, R),
                           sync_report(t, R, w, group.network, criteria=DEFAULT_CRITERIA, status=status))
    finite = np.isfinite(fs.V[b])
    V, W = fs.V[b], fs.W[b]
    pos = fs.dVdt[b][1:] > 1e-9 * fs.scale[b]
    func = RunFunctional(V0=float(V[0]), W0=float(W[0]), V_final=float(V[-1]) if finite[-1] else None,
                         W_final=float(W[-1]) if finite[-1] else None, max_V_minus_V0=float(np.max((V - V[0])[finite])),
                         max_dVdt_t_gt_0=_max_t_gt_0(fs.dVdt[b]), fraction_dVdt_positive=float(np.mean(pos)),
                         max_dWdt_t_gt_0=_max_t_gt_0(fs.dWdt[b]), scale=float(fs.scale[b]))
    idx = _thin_index(t.size)
    ang = np.degrees(edge_angles(R[idx], group.network)).max(axis=-1)
    series = RunSeries(t=_readonly(t[idx]), max_edge_angle_deg=_readonly(ang))
    if dense_series:
        iu = np.triu_indices(group.network.n, k=1)
        M = pair_margins(R[idx])[:, iu[0], iu[1]].min(axis=-1)
        series = replace(series, min_pair_margin=_readonly(M), V=_readonly(V[idx]), W=_readonly(W[idx]),
                         dVdt=_readonly(fs.dVdt[b][idx]), dWdt=_readonly(fs.dWdt[b][idx]))
    q = _twisted_q(syn.edge_angles_deg_final, group.network.n, is_cycle) if syn.settled_unsynchronized else None
    k0 = int(np.searchsorted(t, t[-1] - DEFAULT_CRITERIA.window))
    before = np.degrees(edge_angles(R[k0], group.network))
    return ScenarioRun(label=label, index=k, R0=_readonly(group.R0[b]),
                       rotation_vectors=_readonly(so3.log(group.R0[b])), w0=_readonly(group.w0[b]), status=status,
                       diverged_time=None if status == "ok" else float(traj.diverged_time[b]), sync=syn, assumption=asm,
                       functional=func, twisted_q=q, series=series, R_final=_readonly(R[-1]),
                       edge_angles_deg_before=tuple(float(a) for a in before))


def runs_summary(runs: tuple[ScenarioRun, ...], spec: VerifySpec, sc: Scenario, seed: int) -> RunsSummary:
    """What the report says about ``runs`` (:class:`RunsSummary`)."""
    ic = runs[0]
    dv = [r.functional.max_dVdt_t_gt_0 for r in runs if r.functional.max_dVdt_t_gt_0 is not None]
    dw = [r.functional.max_dWdt_t_gt_0 for r in runs if r.functional.max_dWdt_t_gt_0 is not None]
    drawn = min(len(runs) - 1, FIGURE_RUNS)
    return RunsSummary(
        count=len(runs), dt=sc.dt, t_end=sc.t_end, seed=seed, distribution=spec.distribution,
        cone_deg=spec.cone_deg if spec.distribution == "cone" else None, ic_state=ic.final_state,
        ic_synchronized=bool(ic.sync.synchronized), ic_max_edge_angle_deg=ic.sync.max_edge_angle_deg,
        ic_status=ic.status, ic_assumption_holds=ic.assumption.holds,
        ic_assumption_min_margin=ic.assumption.min_margin, ic_first_failure_time=ic.assumption.first_failure_time,
        ic_V0=ic.functional.V0, ic_max_V_minus_V0=ic.functional.max_V_minus_V0,
        ic_max_dVdt=ic.functional.max_dVdt_t_gt_0, ic_max_dWdt=ic.functional.max_dWdt_t_gt_0,
        max_dVdt=max(dv) if dv else None, max_dWdt=max(dw) if dw else None,
        runs_V_rises=sum(r.functional.V_rises for r in runs), diverged=sum(r.status != "ok" for r in runs),
        starts_drawn=drawn, starts_not_drawn=len(runs) - 1 - drawn)


def _counts(keys: Iterable[str]) -> FrozenDict:
    out: dict[str, int] = {}
    for k in keys:
        out[k] = out.get(k, 0) + 1
    return FrozenDict(out)


def basin(runs: tuple[ScenarioRun, ...]) -> Basin:
    """How many random starts (runs 1..K) synchronize, and where the others end (:class:`Basin`)."""
    starts = runs[1:]
    K = len(starts)
    k = sum(r.sync.synchronized for r in starts)
    lo, hi = wilson(k, K)
    return Basin(starts=K, synchronized=k, fraction=k / K if K else None, wilson_lo=lo if K else None,
                 wilson_hi=hi if K else None, states=_counts(r.final_state for r in starts),
                 cells=_counts(r.cell for r in starts),
                 assumption_held=sum(r.assumption.held_throughout for r in starts),
                 assumption_held_at_0=sum(r.assumption.first_failure_time is None
                                          or r.assumption.first_failure_time > 0 for r in starts),
                 twisted=sum(r.twisted_q is not None for r in starts))


def saved_runs(runs: tuple[ScenarioRun, ...]) -> tuple[int, ...]:
    """The runs saved as cases: the first :data:`SAVED_CASES` that end unsynchronized (the initial condition,
    or a run that settled at an equilibrium)."""
    return tuple(r.index for r in runs if not r.sync.synchronized
                 and (r.index == 0 or r.sync.settled_unsynchronized))[:SAVED_CASES]
