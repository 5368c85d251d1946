"""One batch of the search: simulate, analyse, classify; the typed results rows and the summary table.

A batch is ONE batched :func:`~attsync_verify.sim.simulate.simulate` call for all its samples
(see :mod:`attsync_verify.search.space` for the samples), then one batched confirmation call at
``dt/2`` over ``confirm_factor * t_end`` for the runs that did not synchronize.

A run's result is a :class:`RunRow` (a run that completed, ``status`` ok or diverged) or a
:class:`FailedRun` (its batch failed as a whole: ``status`` error and the message), frozen dataclasses
read by field. JSON exists only at the boundary: :meth:`RunRow.to_json` writes the line of
``results.jsonl`` and :func:`row_from_json` reads it back (``--resume``), with the same content.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from ..analysis.theorem2 import RunAnalysis, analyse_run, residual24
from ..core.system import System, meets_theorem1
from ..errors import IntegrationError
from ..sim.simulate import Trajectory, simulate
from .space import SearchConfig, build_system

__all__ = ["InitialState", "Assumption", "SyncVerdict", "Confirmation", "Classification", "RunRow", "FailedRun",
           "with_batch", "Row", "BatchResult", "FamilyCounts", "row_from_json", "completed", "classify", "run_batch",
           "summarize", "format_summary", "SUMMARY_COLUMNS", "RESULTS_FILE", "CONFIG_FILE", "CASES_DIR",
           "TIMING_FIELDS"]

RESULTS_FILE = "results.jsonl"
CONFIG_FILE = "search.json"
CASES_DIR = "cases"
#: Fields of a results line that depend on timing (everything else is a function of the config).
TIMING_FIELDS = ("timing",)


def _plain(obj: Any) -> dict[str, Any]:
    """A flat frozen dataclass as a dict in field order, tuples as lists."""
    return {f.name: (list(v) if isinstance(v := getattr(obj, f.name), tuple) else v) for f in fields(obj)}


def _opt_tuple(v: Any) -> tuple | None:
    return None if v is None else tuple(v)


@dataclass(frozen=True)
class InitialState:
    """How a sample's initial attitudes were drawn (:func:`~attsync_verify.search.space.sample_spec`, or the
    optimizer): ``kind`` and the parameters that kind has (None where it has none)."""

    kind: str
    alpha_deg: float | None = None
    q: int | None = None
    axis: tuple[float, ...] | None = None
    sigma: float | None = None
    objective: str | None = None
    generation: int | None = None
    x: tuple[float, ...] | None = None

    def to_json(self) -> dict[str, Any]:
        return {k: v for k, v in _plain(self).items() if v is not None}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> InitialState:
        return cls(**{**d, "axis": _opt_tuple(d.get("axis")), "x": _opt_tuple(d.get("x"))})

    def parameters(self) -> tuple[tuple[str, float | int], ...]:
        """The scalar parameters of the draw (``alpha_deg``, ``q``, ``sigma``), those it has, in that order."""
        return tuple((k, v) for k, v in (("alpha_deg", self.alpha_deg), ("q", self.q), ("sigma", self.sigma))
                     if v is not None)


@dataclass(frozen=True)
class Assumption:
    """Theorem 2's assumption along the run (the fields of
    :class:`~attsync_verify.analysis.theorem2.AssumptionReport` a results line keeps)."""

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

    def to_json(self) -> dict[str, Any]:
        return _plain(self)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> Assumption:
        wp = d["worst_pair"]
        return cls(**{**d, "worst_pair": None if wp is None else (int(wp[0]), int(wp[1]))})


@dataclass(frozen=True)
class SyncVerdict:
    """The run's synchronization verdict over the final window (the fields of
    :class:`~attsync_verify.analysis.theorem2.SyncReport` a results line keeps)."""

    state: str
    synchronized: bool
    settled_unsynchronized: bool
    max_edge_angle_deg: float | None
    max_omega: float | None
    residual24: float | None
    edge_angles_deg_final: tuple[float | None, ...]
    final_time: float

    def to_json(self) -> dict[str, Any]:
        return _plain(self)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> SyncVerdict:
        return cls(**{**d, "edge_angles_deg_final": tuple(d["edge_angles_deg_final"])})


@dataclass(frozen=True)
class Confirmation:
    """The confirmation run of an unsynchronized run: ``dt/2`` over ``confirm_factor * t_end``;
    ``state_at_t_end_half_step`` is its verdict at the original ``t_end``, and ``agrees_at_t_end`` whether it
    matches the run's."""

    dt: float
    t_end: float
    state: str
    synchronized: bool
    settled_unsynchronized: bool
    assumption_held_throughout: bool
    max_edge_angle_deg: float | None
    residual24: float | None
    max_omega: float | None
    edge_angles_deg_final: tuple[float | None, ...]
    state_at_t_end_half_step: str
    agrees_at_t_end: bool

    def to_json(self) -> dict[str, Any]:
        return _plain(self)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> Confirmation:
        return cls(**{**d, "edge_angles_deg_final": tuple(d["edge_angles_deg_final"])})


@dataclass(frozen=True)
class Classification:
    """Four cells (assumption held throughout or not) x (synchronized or not), and the counterexample decision
    of :func:`classify`."""

    cell: str
    assumption_held_throughout: bool
    synchronized: bool
    non_synchronizing: bool
    candidate_counterexample: bool
    confirmed_equilibrium: bool
    started_at_equilibrium: bool
    attracting_equilibrium: bool
    counterexample: bool

    def to_json(self) -> dict[str, Any]:
        return _plain(self)

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> Classification:
        return cls(**d)


@dataclass(frozen=True)
class _Sampled:
    """What every results line has: the sample's parameters and the search seed."""

    index: int
    graph: str
    family: str
    delay: float
    init: InitialState
    w_scale: float
    history: str
    K_D_factor: float
    gain_group: str
    seed: int

    def _head(self) -> dict[str, Any]:
        return {"index": self.index, "graph": self.graph, "family": self.family, "delay": self.delay,
                "init": self.init.to_json(), "w_scale": self.w_scale, "history": self.history,
                "K_D_factor": self.K_D_factor, "gain_group": self.gain_group, "seed": self.seed}

    def _tail(self, strategy: str | None, batch: int | None, batch_seconds: float | None) -> dict[str, Any]:
        out: dict[str, Any] = {}
        if strategy is not None:
            out["strategy"] = strategy
        if batch is not None:
            out["batch"] = batch
        if batch_seconds is not None:
            out["timing"] = {"batch_seconds": batch_seconds}
        return out


_HEAD = ("index", "graph", "family", "delay", "w_scale", "history", "K_D_factor", "gain_group", "seed")


def _head_of(d: dict[str, Any]) -> dict[str, Any]:
    return {**{k: d[k] for k in _HEAD}, "init": InitialState.from_json(d["init"])}


def _tail_of(d: dict[str, Any]) -> dict[str, Any]:
    timing = d.get("timing")
    return {"strategy": d.get("strategy"), "batch": d.get("batch"),
            "batch_seconds": None if timing is None else timing["batch_seconds"]}


@dataclass(frozen=True)
class RunRow(_Sampled):
    """One completed run of the search (``status`` ok or diverged): its sample, step, whether its gains meet
    Theorem 1's rule, the assumption, the sync verdict, the confirmation (None when not confirmed) and the
    classification; ``strategy`` (optimizer runs), ``batch`` and ``batch_seconds`` (lines of
    :func:`~attsync_verify.search.executors.run_search`) when set."""

    dt: float
    meets_rule: bool
    status: str
    diverged_time: float | None
    assumption: Assumption
    sync: SyncVerdict
    confirm: Confirmation | None
    classification: Classification
    strategy: str | None = None
    batch: int | None = None
    batch_seconds: float | None = None

    def to_json(self) -> dict[str, Any]:
        """The results line (the JSON of ``results.jsonl``, timing included when set)."""
        return {**self._head(), "dt": self.dt, "meets_rule": self.meets_rule, "status": self.status,
                "diverged_time": self.diverged_time, "assumption": self.assumption.to_json(),
                "sync": self.sync.to_json(), "confirm": None if self.confirm is None else self.confirm.to_json(),
                "classification": self.classification.to_json(),
                **self._tail(self.strategy, self.batch, self.batch_seconds)}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> RunRow:
        conf = d["confirm"]
        return cls(**_head_of(d), dt=d["dt"], meets_rule=d["meets_rule"], status=d["status"],
                   diverged_time=d["diverged_time"], assumption=Assumption.from_json(d["assumption"]),
                   sync=SyncVerdict.from_json(d["sync"]),
                   confirm=None if conf is None else Confirmation.from_json(conf),
                   classification=Classification.from_json(d["classification"]), **_tail_of(d))

    def synchronized_late(self, tolerance_deg: float | None = None) -> bool:
        """Synchronized by ``t_end``, or in the confirmation run (longer horizon, half step). With
        ``tolerance_deg``: the largest final-window edge angle of either run is below it instead."""
        if tolerance_deg is None:
            return self.classification.synchronized or bool(self.confirm and self.confirm.synchronized)
        return any(a is not None and a < tolerance_deg for a in
                   (self.sync.max_edge_angle_deg, None if self.confirm is None else self.confirm.max_edge_angle_deg))


@dataclass(frozen=True)
class FailedRun(_Sampled):
    """A run whose batch failed as a whole (``status`` error): the sweep records it and goes on."""

    status: str
    message: str
    strategy: str | None = None
    batch: int | None = None
    batch_seconds: float | None = None

    def to_json(self) -> dict[str, Any]:
        return {**self._head(), "status": self.status, "message": self.message,
                **self._tail(self.strategy, self.batch, self.batch_seconds)}

    @classmethod
    def from_json(cls, d: dict[str, Any]) -> FailedRun:
        return cls(**_head_of(d), status=d["status"], message=d["message"], **_tail_of(d))


Row = RunRow | FailedRun


def row_from_json(d: dict[str, Any]) -> Row:
    """A results line read back (``--resume``): a :class:`FailedRun` for ``status`` error, else a
    :class:`RunRow`. Raises KeyError, TypeError or ValueError for a malformed line."""
    if not isinstance(d, dict):
        raise TypeError(f"a results line is a JSON object, got {type(d).__name__}")
    return FailedRun.from_json(d) if d.get("status") == "error" else RunRow.from_json(d)


def completed(rows: Any) -> list[RunRow]:
    """The runs that completed (every :class:`RunRow` of ``rows``, in order)."""
    return [r for r in rows if isinstance(r, RunRow)]


@dataclass(frozen=True)
class BatchResult:
    """What :func:`run_batch` returns: one row per sample, in batch order, and the batch's seconds."""

    results: tuple[Row, ...]
    seconds: float


def classify(meets_rule: bool, held: bool, synchronized: bool, confirm: Confirmation | None,
             started_at_equilibrium: bool = False) -> Classification:
    """Four-cell classification and the counterexample decision of one run (module docstring of
    :mod:`attsync_verify.search.space`): a counterexample to Theorem 2 meets the rule, kept the assumption at
    every sample, did not synchronize, and its confirmation is a settled unsynchronized equilibrium in which
    the assumption still held throughout.

    ``attracting_equilibrium``: a confirmed equilibrium reached from a state that was not one
    (an exact twisted state at rest is an equilibrium from t = 0, stable or not)."""
    candidate = meets_rule and held and not synchronized
    confirmed_eq = bool(confirm is not None and confirm.settled_unsynchronized)
    counter = bool(candidate and confirmed_eq and confirm is not None and confirm.assumption_held_throughout)
    return Classification(cell=f"{'held' if held else 'failed'}/{'sync' if synchronized else 'no-sync'}",
                          assumption_held_throughout=bool(held), synchronized=bool(synchronized),
                          non_synchronizing=not synchronized, candidate_counterexample=bool(candidate),
                          confirmed_equilibrium=confirmed_eq, started_at_equilibrium=bool(started_at_equilibrium),
                          attracting_equilibrium=bool(confirmed_eq and not started_at_equilibrium),
                          counterexample=counter)


def _simulate_specs(specs: list[dict], systems: list[System], dt: float, t_end: float, sample_dt: float,
                    backend: str = "auto") -> Trajectory:
    R0 = np.stack([s["R0"] for s in specs])
    w0 = np.stack([s["w0"] for s in specs])
    return simulate(list(systems), R0, w0, history=[s["history"] for s in specs], dt=dt, t_end=t_end,
                    sample_dt=sample_dt, backend=backend)


def _check_finite(traj: Trajectory) -> None:
    """A run the simulator calls ``ok`` must be finite at every sample (else the batch is an error)."""
    for b, bad in enumerate(traj.diverged):
        if not bad and not (np.all(np.isfinite(traj.R[b])) and np.all(np.isfinite(traj.w[b]))):
            raise IntegrationError(f"run {b} of the batch has status ok but non-finite samples")


def _assumption(a: RunAnalysis) -> Assumption:
    r = a.assumption
    return Assumption(min_margin=r.min_margin, worst_pair=r.worst_pair, worst_time=r.worst_time,
                      worst_angle_deg=r.worst_angle_deg, held_throughout=r.held_throughout,
                      first_failure_time=r.first_failure_time, last_failure_time=r.last_failure_time,
                      failure_duration=r.failure_duration, margin_final=r.margin_final, holds=r.holds)


def _sync(a: RunAnalysis) -> SyncVerdict:
    s = a.sync
    return SyncVerdict(state=s.state, synchronized=s.synchronized, settled_unsynchronized=s.settled_unsynchronized,
                       max_edge_angle_deg=s.max_edge_angle_deg, max_omega=s.max_omega, residual24=s.residual24,
                       edge_angles_deg_final=s.edge_angles_deg_final, final_time=s.final_time)


def _sampled(spec: dict, seed: int) -> dict[str, Any]:
    """The sample's fields of a row (a spec without its arrays)."""
    return {"index": spec["index"], "graph": spec["graph"], "family": spec["family"], "delay": spec["delay"],
            "init": InitialState.from_json(spec["init"]), "w_scale": spec["w_scale"], "history": spec["history"],
            "K_D_factor": spec["K_D_factor"], "gain_group": spec["gain_group"], "seed": seed}


def run_batch(payload: dict) -> BatchResult:
    """Run one batch: ONE batched simulate call for all its samples, then one batched
    confirmation call (``dt/2``, ``confirm_factor * t_end``) for the runs that need it.

    ``payload`` is ``{"config": SearchConfig.as_dict(), "specs": [sample specs], "dt": step}``
    (:func:`~attsync_verify.search.space.build_payload`; plain data, picklable). Returns a :class:`BatchResult`
    with one :class:`RunRow` per sample in batch order; a batch that fails as a whole gives every sample a
    :class:`FailedRun` with the message.
    """
    t0 = time.perf_counter()
    cfg = SearchConfig.from_dict(payload["config"])
    specs = payload["specs"]
    dt = float(payload["dt"])
    crit = cfg.criteria
    results: list[Row] = []
    try:
        systems = [build_system(s["graph"], s["delay"], s["K_D_factor"]) for s in specs]
        traj = _simulate_specs(specs, systems, dt, cfg.t_end, cfg.sample_dt, cfg.backend)
        _check_finite(traj)
        analyses = [analyse_run(traj.t, traj.R[b], traj.w[b], systems[b].network, status=str(traj.status[b]),
                                criteria=crit) for b in range(len(specs))]
        rules = [meets_theorem1(s) for s in systems]
        need = [b for b, a in enumerate(analyses) if not a.sync.synchronized
                and (cfg.confirm == "non-sync" or (rules[b] and a.assumption.held_throughout))]
        confirms: dict[int, Confirmation] = {}
        if need:
            ct = _simulate_specs([specs[b] for b in need], [systems[b] for b in need], dt / 2,
                                 cfg.t_end * cfg.confirm_factor, cfg.sample_dt, cfg.backend)
            _check_finite(ct)
            k_end = int(round(cfg.t_end / cfg.sample_dt))
            for j, b in enumerate(need):
                ca = analyse_run(ct.t, ct.R[j], ct.w[j], systems[b].network, status=str(ct.status[j]), criteria=crit)
                same = analyse_run(ct.t[:k_end + 1], ct.R[j, :k_end + 1], ct.w[j, :k_end + 1],
                                   systems[b].network, status=str(ct.status[j]), criteria=crit)
                confirms[b] = Confirmation(
                    dt=dt / 2, t_end=cfg.t_end * cfg.confirm_factor, state=ca.sync.state,
                    synchronized=ca.sync.synchronized, settled_unsynchronized=ca.sync.settled_unsynchronized,
                    assumption_held_throughout=ca.assumption.held_throughout,
                    max_edge_angle_deg=ca.sync.max_edge_angle_deg, residual24=ca.sync.residual24,
                    max_omega=ca.sync.max_omega, edge_angles_deg_final=ca.sync.edge_angles_deg_final,
                    state_at_t_end_half_step=same.sync.state, agrees_at_t_end=same.sync.state == analyses[b].sync.state)
        R0 = np.stack([s["R0"] for s in specs])
        at_eq = (residual24(R0, systems[0].network) < crit.eps_residual) & \
            (np.abs(np.stack([s["w0"] for s in specs])).max(axis=(1, 2)) < crit.eps_omega)
        for b, s in enumerate(specs):
            a = analyses[b]
            conf = confirms.get(b)
            dtime = float(traj.diverged_time[b])
            results.append(RunRow(
                **_sampled(s, cfg.seed), dt=dt, meets_rule=bool(rules[b]), status=str(traj.status[b]),
                diverged_time=dtime if np.isfinite(dtime) else None, assumption=_assumption(a), sync=_sync(a),
                confirm=conf, classification=classify(bool(rules[b]), a.assumption.held_throughout,
                                                      a.sync.synchronized, conf, bool(at_eq[b]))))
    except Exception as exc:  # noqa: BLE001  a failed batch is recorded, the sweep goes on
        results = [FailedRun(**_sampled(s, cfg.seed), status="error", message=f"{type(exc).__name__}: {exc}")
                   for s in specs]
    return BatchResult(results=tuple(results), seconds=time.perf_counter() - t0)


# --------------------------------------------------------------------------------------
# The summary table
# --------------------------------------------------------------------------------------

SUMMARY_COLUMNS = ("runs", "synchronized", "held_throughout", "held/sync", "held/no-sync", "failed/sync",
                   "failed/no-sync", "non_synchronizing", "equilibria", "started_at_eq", "unsettled", "diverged",
                   "counterexamples")
#: JSON name -> field of :class:`FamilyCounts` (the four cells' names are not identifiers)
_CELLS = {"held/sync": "held_sync", "held/no-sync": "held_no_sync", "failed/sync": "failed_sync",
          "failed/no-sync": "failed_no_sync"}


@dataclass(frozen=True)
class FamilyCounts:
    """Counts of one row of the summary (a graph family, or its control group below the rule).

    ``equilibria``: settled unsynchronized at t_end, reached from a state that was not an equilibrium;
    ``started_at_eq``: runs that began at an equilibrium at rest (exact twisted states: they stay there
    whether or not the equilibrium is stable)."""

    runs: int = 0
    synchronized: int = 0
    held_throughout: int = 0
    held_sync: int = 0
    held_no_sync: int = 0
    failed_sync: int = 0
    failed_no_sync: int = 0
    non_synchronizing: int = 0
    unsettled: int = 0
    equilibria: int = 0
    started_at_eq: int = 0
    confirmed_equilibria: int = 0
    diverged: int = 0
    errors: int = 0
    counterexamples: int = 0
    graphs: tuple[str, ...] = field(default=())

    def column(self, name: str) -> int:
        """The count of a column of :data:`SUMMARY_COLUMNS` (``held/sync`` etc. by their JSON names)."""
        return int(getattr(self, _CELLS.get(name, name)))

    def to_json(self) -> dict[str, Any]:
        back = {v: k for k, v in _CELLS.items()}
        return {back.get(k, k): v for k, v in _plain(self).items()}


def summarize(results: Any) -> dict[str, FamilyCounts]:
    """Counts per family (rows ``family`` for rule gains, ``family (below rule)`` for the control group)."""
    rows: dict[str, dict[str, Any]] = {}
    for r in sorted(results, key=lambda r: r.index):
        key = r.family if r.gain_group == "rule" else f"{r.family} (below rule)"
        row = rows.setdefault(key, {f.name: 0 for f in fields(FamilyCounts) if f.name != "graphs"} | {"graphs": []})
        row["runs"] += 1
        if r.graph not in row["graphs"]:
            row["graphs"].append(r.graph)
        if not isinstance(r, RunRow):
            row["errors"] += 1
            continue
        c = r.classification
        row["synchronized"] += c.synchronized
        row["held_throughout"] += c.assumption_held_throughout
        row[_CELLS[c.cell]] += 1
        row["non_synchronizing"] += c.non_synchronizing
        row["equilibria"] += bool(r.sync.settled_unsynchronized) and not c.started_at_equilibrium
        row["started_at_eq"] += c.started_at_equilibrium
        row["unsettled"] += r.sync.state == "unsettled"
        row["confirmed_equilibria"] += c.confirmed_equilibrium
        row["diverged"] += r.status == "diverged"
        row["counterexamples"] += c.counterexample
    return {k: FamilyCounts(**{**v, "graphs": tuple(v["graphs"])}) for k, v in rows.items()}


def format_summary(summary: dict[str, FamilyCounts]) -> str:
    """The per-family table as text (columns :data:`SUMMARY_COLUMNS`)."""
    wid = [max(len(c), 4) + 2 for c in SUMMARY_COLUMNS]
    fw = max([len("family")] + [len(f) for f in summary]) + 1
    head = f"{'family':<{fw}}" + "".join(f"{c:>{w}}" for c, w in zip(SUMMARY_COLUMNS, wid, strict=True))
    lines = [head, "-" * len(head)]
    for fam, row in summary.items():
        lines.append(f"{fam:<{fw}}" + "".join(f"{row.column(c):>{w}d}" for c, w in zip(SUMMARY_COLUMNS, wid,
                                                                                         strict=True)))
    return "\n".join(lines)


def with_batch(row: Row, batch: int, seconds: float) -> Row:
    """The row as a line of ``results.jsonl``: its batch (first index) and the batch's seconds."""
    return replace(row, batch=batch, batch_seconds=seconds)
