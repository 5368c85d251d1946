"""Evidence built for ONE user's system: what ``attsync-verify report --scenario FILE.toml`` and
:func:`attsync_verify.verify` compute about it, as typed frozen records.

Not part of the built-in registry (:data:`~attsync_verify.ledger.evidence.MODULES`): the kinds
here need a scenario, which :func:`scenario_registry` binds. Its result is an ordinary registry
(name -> :class:`~attsync_verify.ledger.evidence.base.EvidenceKind`) that the planner takes like the
built-in one (``report.assemble.build_report(..., registry=...)``); only ``scenario_input`` closes
over the scenario, every other kind receives it as evidence. Nothing is cached in a module.

Kinds
-----
- ``scenario_input``: the :class:`ScenarioInput` (the resolved scenario, its ``[verify]`` table);
- ``scenario_conditions``: Theorem 1/2 preconditions and gain margins (:class:`Conditions`);
- ``scenario_stability``: the local stability of synchronization over the ``[verify]`` delays
  (:class:`ScenarioStability`: the numbers of ``attsync-verify stability --config FILE``);
- ``scenario_runs``: the scenario's initial condition and K random starts, simulated with dense
  samples at the scenario's dt (batches of :data:`CHUNK` runs), one :class:`~.scenario_runs.ScenarioRun`
  each (V, W, Theorem 2's assumption, the synchronization verdict), with their summary and basin estimate
  (:class:`~.scenario_runs.ScenarioRuns`);
- ``scenario_certificate``: the a-priori certificates (issue 13) of the initial condition (the numbers of
  ``attsync-verify certify --config FILE``) and of every run (:class:`ScenarioCertificate`);
- ``scenario_recommendation``: the smallest locally stabilizing ``K_D`` against both rules, and what the
  W rule certifies (:class:`Recommendation`);
- ``scenario_margins``: the delay margin of the user's gains (certified on both sides), the gain margins on
  ``K_D`` and the decay rate (:class:`~.scenario_margins.ScenarioMargins`);
- ``scenario_equilibria``: on a ring, every twisted state about ``e_z`` with its spectrum (the numbers of
  ``attsync-verify stability --config FILE --equilibrium twisted:Q``) and a ball-arithmetic enclosure;
  on any graph, the equilibria the unsynchronized runs settled at, polished and classified, and a basin
  estimate per final state (:class:`ScenarioEquilibria`).

The records of other layers are read through one adapter each, so that a change of their shape is a change
in one place: :func:`stability_of` (``analysis.stability_chart.stability_summary``), :func:`initial_certificate`
and :func:`run_certificates` (``analysis.certificates.certify`` and the rows of the certificate runs), and in
:mod:`.scenario_runs` :func:`~.scenario_runs.run_reports` and :func:`~.scenario_runs.search_case` (the run
reports of ``analysis.theorem2`` that the search's rows carry, and the search's replayable case).

The work does not depend on the budget level (the ``[verify]`` table sets it), so quick and
default verdicts agree by construction; the random starts are the budget's streams ``scenario_runs/start k``
(:func:`~.scenario_runs.draw_starts`: the run seed and the stream's name).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...analysis.certificates import Certification, certify
from ...analysis.convergence import settle_time
from ...analysis.equilibria import ring_order
from ...analysis.functional import functional_series
from ...analysis.functional_per_link import per_link_series_of
from ...analysis.stability_chart import DEFAULT_DELAYS, stability_summary
from ...analysis.step_limit import check_step
from ...analysis.theorem2 import DEFAULT_CRITERIA, pair_margins
from ...core.metrics import edge_angles
from ...core.system import meets_theorem1, per_link_rule, theorem1_margin
from ...errors import ConfigError
from ...sim.presets import Scenario
from ...sim.scenario import VerifySpec
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind, FrozenDict, freeze
from .certificates import CertGroup, CertificateRuns, RunRecord, evaluate_run
from .cyclic import wilson
from .functional import FunctionalRuns, Group, GroupRun
from .scenario_changes import (
    FaceLimit,
    GainRange,
    KDTarget,
    LinkTrial,
    face_limit,
    kd_for_target,
    link_recommendation,
    sensitivity,
)
from .scenario_equilibria import (
    EquilibriumClass,
    ReachedEquilibrium,
    Root,
    SettledRun,
    TwistedState,
    TwistedSummary,
    ZeroRoots,
    as_json,
    equilibrium_classes,
    from_record,
    reached_equilibria,
    twisted_rows,
    twisted_summary,
)
from .scenario_margins import ScenarioMargins, scenario_margins
from .scenario_runs import ScenarioRuns, basin, draw_starts, runs_space, runs_summary, saved_runs, scenario_run

__all__ = ["ScenarioInput", "Conditions", "ChartRow", "Marker", "MarkerGroup", "ChartFigure", "ScenarioStability",
           "CertificateEntry", "InitialCertificate", "ScenarioCertificate", "Scaling", "Recommendation", "BasinRow",
           "EquilibriumBasins", "APPROACH_DEG", "Approach", "approaches", "ScenarioChanges",
           "ScenarioEquilibria", "CHUNK", "MEMORY_LIMIT", "STABILITY_FIELDS",
           "conditions", "work_estimate", "validate_for_report", "stability_of", "initial_certificate",
           "run_certificates", "recommendation", "scenario_registry", "KINDS"]

#: Runs per batched simulate call (bounds the functional's transient memory).
CHUNK = 8
#: Refuse scenario reports whose runs would hold more than this many bytes.
MEMORY_LIMIT = 4 * 1024 ** 3


@dataclass(frozen=True, eq=False)
class ScenarioInput:
    """The system being verified: the resolved :class:`Scenario`, its ``[verify]`` table, and the
    file it came from (``path``/``text``, None for a scenario built in Python)."""

    scenario: Scenario
    spec: VerifySpec
    path: str | None = None
    text: str | None = None

    @property
    def delays(self) -> tuple:
        """The stability chart's delays: the ``[verify]`` ones, else the ``stability`` command's."""
        return tuple(self.spec.delays) if self.spec.delays is not None else tuple(DEFAULT_DELAYS)

    @classmethod
    def build(cls, scenario: Scenario, spec: VerifySpec | None = None, *, path: str | None = None,
              text: str | None = None) -> ScenarioInput:
        """An input holding read-only copies of the scenario's arrays (evidence is frozen)."""
        sc = Scenario(name=scenario.name, system=scenario.system, R0=_readonly(scenario.R0),
                      w0=_readonly(scenario.w0), history=scenario.history, dt=scenario.dt, t_end=scenario.t_end,
                      sample_dt=scenario.sample_dt, allow_long=scenario.allow_long)
        return cls(scenario=sc, spec=spec if spec is not None else VerifySpec(), path=path, text=text)


def _readonly(a: Any) -> NDArray[np.float64]:
    b = np.array(a, dtype=float, copy=True)
    b.flags.writeable = False
    return b


def _raw(x: float | None) -> float | None:
    """``x`` as a float (None for None and non-finite x): the stability figure's values, raw (its axes are
    logarithmic, not its data)."""
    return None if x is None or not math.isfinite(float(x)) else float(x)


# ----------------------------------------------------------------------------- preconditions

@dataclass(frozen=True)
class Conditions:
    """Theorem 1/2 preconditions and margins of one system.

    The graph (``n``, ``n_edges``, ``is_tree``, ``cycle_rank``, ``is_cycle_graph``, ``degrees``, ``edges``,
    ``network``), the delay and gains; per body the smallest eigenvalue of ``K_D,i - T k_P |N_i| I``
    (``theorem1_margin``: Theorem 1's rule) and of ``K_D,i + P_i - k_P T |N_i| I`` (``W_margin``: the W rule),
    their minima, worst bodies and verdicts; ``K_D_min_eig``, ``K_D_spd``, ``P_min_eig``; the smallest ``c``
    meeting each rule in both scalings (``theorem1_c_degree``, ``theorem1_c_uniform``, ``W_c_degree``,
    ``W_c_uniform``); the current ``K_D``'s scale where it has one of the two shapes (``K_D_c_degree`` /
    ``K_D_c_uniform``, else None); Theorem 2's assumption at t = 0 (``initial_assumption_margin``,
    ``initial_assumption_holds``, ``initial_max_pair_angle_deg``) and the largest initial edge angle.

    With per-link delays (``link_delays``: ``(i, j, T_ij)``, 1-based, body i receiving body j's data ``T_ij``
    late), ``delay`` is the largest one: ``theorem1_*`` are Theorem 1's rule at ``T_max`` (sufficient:
    ``delays.uniform_rule_tmax``), and the W rule is the per-link one, ``K_D,i + P_i >= c_i I`` with
    ``rule_required`` = ``c_i`` (:func:`~attsync_verify.core.system.per_link_rule`, ``delays.per_link_rule``).
    """

    n: int
    n_edges: int
    is_tree: bool
    cycle_rank: int
    is_cycle_graph: bool
    degrees: tuple[int, ...]
    edges: tuple[tuple[int, ...], ...]
    network: str
    delay: float
    k_v: float
    k_P: float
    theorem1_margin: tuple[float, ...]
    theorem1_margin_min: float
    theorem1_worst_body: int
    theorem1_rule_met: bool
    K_D_min_eig: tuple[float, ...]
    K_D_spd: bool
    P_min_eig: tuple[float, ...]
    W_margin: tuple[float, ...]
    W_margin_min: float
    W_worst_body: int
    W_rule_met: bool
    theorem1_c_degree: float
    theorem1_c_uniform: float
    W_c_degree: float
    W_c_uniform: float
    K_D_c_degree: float | None
    K_D_c_uniform: float | None
    initial_assumption_margin: float
    initial_assumption_holds: bool
    initial_max_pair_angle_deg: float
    initial_max_edge_angle_deg: float
    theorem: str
    rule_required: tuple[float, ...] | None = None
    link_delays: tuple[tuple[int, int, float], ...] | None = None

    def W_c_at(self, delay: float) -> float:
        """The W rule's smallest ``c`` (``K_D,i = c |N_i| I``) at another delay (with per-link delays: the
        largest delay, every delay scaled by one factor, as the chart does)."""
        if self.rule_required is not None:
            f = delay / self.delay
            return max(0.0, max((f * r - p) / d for r, p, d in
                                zip(self.rule_required, self.P_min_eig, self.degrees, strict=True)))
        return max(0.0, max(delay * self.k_P - p / d for p, d in zip(self.P_min_eig, self.degrees, strict=True)))

    def as_dict(self) -> dict:
        out = as_json(self)
        if self.link_delays is None:  # one delay: the record as before per-link delays existed
            del out["rule_required"], out["link_delays"]
        return out


def _scale_of(K_D: np.ndarray, weights: np.ndarray) -> float | None:
    """``c`` if ``K_D,i = c w_i I`` for every body (to rounding), else None."""
    c = float(K_D[0, 0, 0] / weights[0])
    target = (c * weights)[:, None, None] * np.eye(3)
    return c if np.abs(K_D - target).max() <= 1e-12 * max(1.0, np.abs(K_D).max()) else None


def conditions(scenario: Scenario) -> Conditions:
    """Theorem 1/2 preconditions and margins of ``scenario`` (see :class:`Conditions`)."""
    system = scenario.system
    net, g, T = system.network, system.gains, system.delay
    deg = net.degrees.astype(float)
    eye = np.eye(3)
    kd_min = np.linalg.eigvalsh(g.K_D)[:, 0]
    p_min = np.linalg.eigvalsh(g.P)[:, 0]
    per_link = system.link_delays is not None
    need = per_link_rule(system) if per_link else T * g.k_P * deg
    w_margin = np.linalg.eigvalsh(g.K_D + g.P - need[:, None, None] * eye)[:, 0]
    scale = g.k_P * T * max(1.0, float(deg.max()))
    t1 = theorem1_margin(system)
    M = pair_margins(scenario.R0)
    iu = np.triu_indices(system.n, k=1)
    m0 = float(M[iu].min())
    angles0 = np.degrees(edge_angles(scenario.R0, net))
    return Conditions(
        n=system.n, n_edges=net.n_edges, is_tree=bool(net.is_tree), cycle_rank=int(net.cycle_rank),
        is_cycle_graph=bool(net.n_edges == net.n and np.all(net.degrees == 2)),
        degrees=tuple(net.degrees.tolist()), edges=tuple(tuple(e) for e in net.edge_labels()), network=net.name,
        delay=T, k_v=g.k_v, k_P=g.k_P,
        theorem1_margin=tuple(t1.tolist()), theorem1_margin_min=float(t1.min()),
        theorem1_worst_body=int(np.argmin(t1)) + 1, theorem1_rule_met=meets_theorem1(system),
        K_D_min_eig=tuple(kd_min.tolist()), K_D_spd=bool(np.all(kd_min > 0)), P_min_eig=tuple(p_min.tolist()),
        W_margin=tuple(w_margin.tolist()), W_margin_min=float(w_margin.min()),
        W_worst_body=int(np.argmin(w_margin)) + 1, W_rule_met=bool(np.all(w_margin >= -1e-12 * scale)),
        theorem1_c_degree=T * g.k_P, theorem1_c_uniform=T * g.k_P * float(deg.max()),
        W_c_degree=max(0.0, float(np.max((need - p_min) / deg))) if per_link else
        max(0.0, float(np.max(T * g.k_P - p_min / deg))),
        W_c_uniform=max(0.0, float(np.max(need - p_min))) if per_link else
        max(0.0, float(np.max(T * g.k_P * deg - p_min))),
        K_D_c_degree=_scale_of(g.K_D, deg), K_D_c_uniform=_scale_of(g.K_D, np.ones(system.n)),
        initial_assumption_margin=m0, initial_assumption_holds=bool(m0 > 0),
        initial_max_pair_angle_deg=float(np.degrees(np.arccos(np.clip(m0 / 2.0, -1.0, 1.0)))),
        initial_max_edge_angle_deg=float(angles0.max()),
        theorem="Theorem 1" if net.is_tree else "Theorem 2",
        rule_required=tuple(need.tolist()) if per_link else None,
        link_delays=tuple((int(i) + 1, int(j) + 1, float(x)) for i, j, x in
                          zip(net.src, net.dst, system.pair_delays, strict=True)) if per_link else None)


# ----------------------------------------------------------------------------- local stability

#: The fields of ``attsync-verify stability --json`` that the scenario report shows (the chart's grid goes to
#: its figure).
STABILITY_FIELDS = ("spectral_abscissa", "rightmost_roots", "zero_roots", "collocation_order", "newton_converged",
                    "convergence", "c_min_degree_scaled", "crossing_frequency", "c_min_uniform",
                    "crossing_frequency_uniform", "theorem1_c", "locally_stable", "chart", "markers")


@dataclass(frozen=True)
class ChartRow:
    """One delay of the stability chart: Theorem 1's gain and the smallest locally stabilizing one in both
    scalings, their ratios, the crossing frequency and the abscissa at Theorem 1's gain and at ``K_D = 0``."""

    delay: float
    theorem1_c: float
    theorem1_c_uniform: float
    c_min_degree_scaled: float
    crossing_frequency: float | None
    c_min_uniform: float | None
    ratio_degree_scaled: float | None
    ratio_uniform: float | None
    abscissa_theorem1: float
    abscissa_kd0: float


@dataclass(frozen=True)
class Marker:
    """A nonlinear run of the chart, started 1e-3 from synchronization at ``(delay, c)``: its ``verdict``
    (``decays`` | ``grows`` | ``diverged``) and whether it ``agrees`` with the linearization."""

    delay: float
    c: float
    verdict: str
    agrees: bool


@dataclass(frozen=True)
class MarkerGroup:
    """The chart's markers of one verdict on the figure's axes, and how many agree."""

    verdict: str
    agree: int
    total: int
    x: tuple[float | None, ...]
    y: tuple[float | None, ...]


@dataclass(frozen=True)
class ChartFigure:
    """The stability chart's figure data, raw (the figure draws log T and symlog c axes): ``x`` the grid's
    delays [s], ``y`` its gain scales c, the ``abscissa`` grid [1/s] (rows: c, columns: T), the lines of Theorem 1's
    ``c = T k_P``, the W rule's smallest ``c`` and the bisected ``c_min`` per delay, the markers by verdict,
    and the scenario's own gains (``scenario``: ``(x, y)``, None unless ``K_D,i = c |N_i| I``)."""

    x: tuple[float | None, ...]
    y: tuple[float | None, ...]
    abscissa: tuple[tuple[float | None, ...], ...]
    theorem1: tuple[float | None, ...]
    W_rule: tuple[float | None, ...]
    c_min: tuple[float | None, ...]
    markers: tuple[MarkerGroup, ...]
    scenario: tuple[float | None, float | None] | None


@dataclass(frozen=True)
class ScenarioStability:
    """The linearization about synchronization at the scenario's delay and the chart over ``delays``
    (:func:`~attsync_verify.analysis.stability_chart.stability_summary`, read by :func:`stability_of`):
    the abscissa, the rightmost roots (zero roots excluded), the zero roots, the collocation order and the
    largest root change at order N + 8, ``c_min`` in both scalings, Theorem 1's ``c``, the chart's rows and its
    figure; ``json`` holds the :data:`STABILITY_FIELDS` as ``attsync-verify stability --json`` prints them."""

    delays: tuple[float, ...]
    spectral_abscissa: float
    rightmost_roots: tuple[Root, ...]
    zero_roots: ZeroRoots
    collocation_order: int
    newton_converged: bool
    max_root_change: float | None
    c_min_degree_scaled: float
    c_min_uniform: float
    theorem1_c: float
    locally_stable: bool
    chart: tuple[ChartRow, ...]
    figure: ChartFigure
    json: FrozenDict = field(repr=False)


def stability_of(record: Mapping[str, Any], delays: tuple, cond: Conditions) -> ScenarioStability:
    """The adapter of a ``stability_summary`` record: the one place its keys are read."""
    grid = record["chart_grid"]
    chart = tuple(from_record(ChartRow, r) for r in record["chart"])
    markers = tuple(from_record(Marker, m) for m in record["markers"])
    groups = tuple(MarkerGroup(verdict=v, agree=sum(m.agrees for m in pts), total=len(pts),
                               x=tuple(_raw(m.delay) for m in pts), y=tuple(_raw(m.c) for m in pts))
                   for v in ("decays", "grows", "diverged") if (pts := [m for m in markers if m.verdict == v]))
    x = tuple(_raw(T) for T in grid["delays"])
    figure = ChartFigure(
        x=x, y=tuple(_raw(c) for c in grid["c_values"]), abscissa=freeze(grid["abscissa"]),
        theorem1=tuple(_raw(r.theorem1_c) for r in chart),
        W_rule=tuple(_raw(cond.W_c_at(T)) for T in grid["delays"]),
        c_min=tuple(_raw(r.c_min_degree_scaled) for r in chart), markers=groups,
        scenario=None if cond.K_D_c_degree is None else (_raw(cond.delay), _raw(cond.K_D_c_degree)))
    return from_record(ScenarioStability, record, delays=tuple(delays),
                       rightmost_roots=tuple(from_record(Root, r) for r in record["rightmost_roots"]),
                       zero_roots=ZeroRoots.of(record["zero_roots"]),
                       max_root_change=record["convergence"]["max_root_change"], chart=chart, figure=figure,
                       json=freeze({k: record[k] for k in STABILITY_FIELDS}))


def _samples(scenario: Scenario) -> int:
    return int(round(scenario.t_end / scenario.dt)) + 1


def work_estimate(scenario: Scenario, spec: VerifySpec) -> int:
    """Bytes the runs of ``scenario_runs`` hold (trajectories and functional series of every run,
    plus one batch's transient arrays), estimated before any allocation."""
    n, E = scenario.system.n, scenario.system.network.n_edges
    S = _samples(scenario)
    kept = (spec.starts + 1) * S * (30 * n + 10 * E + 24) * 8
    transient = min(CHUNK, spec.starts + 1) * S * (2 * E * 70 + 60 * n) * 8
    return int(kept + transient)


def validate_for_report(scenario: Scenario, spec: VerifySpec) -> None:
    """What a scenario report needs beyond a valid scenario; raises ConfigError (one line)
    before any work: dt within RK4's stability limit (:func:`~attsync_verify.analysis.step_limit.check_step`),
    W needs at least two samples per delay, and the runs must fit in memory. With per-link
    delays every delay needs two samples, and so does their common divisor (W's integrals break there);
    the histories must be "rest" or "constant-velocity"."""
    system = scenario.system
    check_step(system, scenario.dt)
    if system.link_delays is not None:
        steps = np.rint(system.pair_delays / scenario.dt).astype(np.int64)
        small = float(system.pair_delays.min())
        if steps.min() < 2 or int(np.gcd.reduce(steps)) < 2:
            raise ConfigError(f"[integration] dt = {scenario.dt:g} must be at most half the smallest delay "
                              f"({small / 2:g}) and half of the delays' common divisor, for the per-link W")
        if not isinstance(scenario.history, str) or scenario.history not in ("rest", "constant-velocity"):
            raise ConfigError("with per-link delays the scenario report takes the history \"rest\" or "
                              "\"constant-velocity\"")
    m = int(round(system.delay / scenario.dt))
    if m < 2:
        raise ConfigError(f"[integration] dt = {scenario.dt:g} must be at most T/2 = {system.delay / 2:g} "
                          "for the functional W (its integrals need two samples per delay)")
    need = work_estimate(scenario, spec)
    if need > MEMORY_LIMIT:
        raise ConfigError(f"the scenario report's runs need about {need / 1024 ** 3:.1f} GB ({spec.starts + 1} runs x "
                          f"{_samples(scenario)} samples of {scenario.system.n} bodies) > "
                          f"{MEMORY_LIMIT / 1024 ** 3:.0f} GB; lower [verify] starts or [integration] t_end, "
                          "or raise dt")


def _freeze_arrays(*objs) -> None:
    for obj in objs:
        for v in vars(obj).values():
            if isinstance(v, np.ndarray):
                v.flags.writeable = False


def compute_input_factory(inp: ScenarioInput) -> Callable[..., ScenarioInput]:
    """The compute function of ``scenario_input``: the input is bound, not computed (every compute function
    takes the planner's budget and progress, here unused)."""
    def compute_scenario_input(_budget: Budget, _progress: Callable[[float], None]) -> ScenarioInput:
        return inp

    return compute_scenario_input


def compute_conditions(_budget: Budget, _progress: Callable[[float], None], *,
                       scenario_input: ScenarioInput) -> Conditions:
    return conditions(scenario_input.scenario)


def compute_stability(_budget: Budget, progress: Callable[[float], None], *,
                      scenario_input: ScenarioInput, scenario_conditions: Conditions) -> ScenarioStability:
    rec = stability_summary(scenario_input.scenario.system, scenario_input.delays, progress=progress)
    return stability_of(rec, scenario_input.delays, scenario_conditions)


def compute_runs(budget: Budget, progress: Callable[[float], None], *, scenario_input: ScenarioInput,
                 scenario_conditions: Conditions) -> ScenarioRuns:
    sc, spec = scenario_input.scenario, scenario_input.spec
    system, net = sc.system, sc.system.network
    n = system.n
    starts = draw_starts(n, spec, budget)
    R0 = np.concatenate([np.asarray(sc.R0)[None], starts])
    w0 = np.concatenate([np.asarray(sc.w0)[None], np.zeros((spec.starts, n, 3))])
    labels = ["initial condition"] + [f"start {k + 1}" for k in range(spec.starts)]
    is_cycle = scenario_conditions.is_cycle_graph
    groups, sims, rows = [], [], []
    total = R0.shape[0]
    for lo in range(0, total, CHUNK):
        hi = min(total, lo + CHUNK)
        B = hi - lo
        group = Group(network=net, delay=system.delay, systems=(system,) * B, R0=R0[lo:hi], w0=w0[lo:hi],
                      histories=({"type": sc.history},) * B, kinds=(sc.history,) * B, dt=sc.dt, t_end=sc.t_end)
        traj = simulate(list(group.systems), group.R0, group.w0, history=list(group.history_args()), dt=sc.dt,
                        t_end=sc.t_end, sample_dt=sc.dt)
        if system.link_delays is None:
            fs: Any = functional_series(traj, list(group.history_args()))
        else:   # the per-link V, W and their closed-loop derivatives (analysis.functional_per_link)
            fs = per_link_series_of(traj, [sc.history] * B)
        _freeze_arrays(traj, fs)
        for b in range(B):
            rows.append(scenario_run(labels[lo + b], lo + b, group, b, traj, fs, is_cycle=is_cycle,
                                     dense_series=lo + b == 0))
        groups.append(group)
        sims.append(GroupRun(traj, fs))
        progress(hi / total)
    met = scenario_conditions.W_rule_met
    fr = FunctionalRuns(rule="W rule met" if met else "W rule not met", factor=1, groups=tuple(groups),
                        runs=tuple(sims))
    runs = tuple(rows)
    return ScenarioRuns(runs=runs, functional=fr, seed=budget.seed, distribution=spec.distribution,
                        cone_deg=spec.cone_deg if spec.distribution == "cone" else None, dt=sc.dt, t_end=sc.t_end,
                        criteria=DEFAULT_CRITERIA, space=runs_space(sc, spec, budget.seed),
                        summary=runs_summary(runs, spec, sc, budget.seed), basin=basin(runs), saved=saved_runs(runs))


# ----------------------------------------------------------------------------- certificates (issue 13)

@dataclass(frozen=True)
class CertificateEntry:
    """One a-priori certificate of the initial condition: its ``name``, threshold formula and value, the
    guarantee it keeps for all t (about body ``root`` for a ball), its verdict, margin, angle bound or why not."""

    name: str
    formula: str
    guarantee: str
    root: int | None
    threshold: float | None
    margin: float | None
    certified: bool
    angle_bound_deg: float | None
    reason: str | None


@dataclass(frozen=True)
class InitialCertificate:
    """The a-priori certificates of the scenario's initial condition with its own history (read by
    :func:`initial_certificate`): W(0), every certificate, the verdict and its reason, the W rule's status,
    the largest certified cone (rest history, ``|w_i| <= cone_w_max``) and by which certificate; ``best``: the
    certificate with the largest threshold, ``certifying``: the first that certifies; ``json``: the fields of
    ``attsync-verify certify --config FILE --json``."""

    W0: float
    certified: bool
    reason: str
    rule_status: str
    entries: tuple[CertificateEntry, ...]
    largest_certified_cone_deg: float | None
    cone_w_max: float
    cone_certificate: str | None
    best: CertificateEntry | None
    certifying: CertificateEntry | None
    json: FrozenDict = field(repr=False)


def initial_certificate(cert: Certification) -> InitialCertificate:
    """The adapter of a :func:`~attsync_verify.analysis.certificates.certify` result: the one place it is read
    (through its ``certify --json`` fields)."""
    rec = cert.as_dict()
    entries = tuple(from_record(CertificateEntry, e) for e in rec["certificates"])
    ranked = [e for e in entries if e.threshold is not None]
    cone = rec["cone"]
    return from_record(InitialCertificate, rec, entries=entries, rule_status=rec["rule"]["status"],
                       cone_w_max=cone["w_max"], cone_certificate=cone["certificate"],
                       best=max(ranked, key=lambda e: e.threshold or 0.0) if ranked else None,
                       certifying=next((e for e in entries if e.certified), None), json=freeze(rec))


def run_certificates(rows: Iterable[RunRecord]) -> tuple[int, float | None]:
    """How many runs are certified, and the smallest W(0) among the random starts (run index > 0)."""
    rows = list(rows)
    starts = [r.W0 for r in rows if r.index is not None and r.index > 0]
    return sum(r.certified for r in rows), min(starts, default=None)


@dataclass(frozen=True, eq=False)
class ScenarioCertificate:
    """The a-priori certificates of the scenario (docs/certificates.md): ``initial``, of the initial condition
    (:class:`InitialCertificate`); ``runs``, every run of ``scenario_runs`` as
    :class:`~attsync_verify.ledger.evidence.certificates.CertificateRuns` (what
    :func:`~attsync_verify.ledger.checks.certificates.check_soundness` reads); how many runs are certified, the
    smallest W(0) among the random starts, and W(0) over the largest threshold."""

    initial: InitialCertificate
    runs: CertificateRuns
    runs_certified: int
    starts_W0_min: float | None
    W0_over_best: float | None


def _ratio(a: float | None, b: float | None) -> float | None:
    return None if a is None or b is None or not b > 0 else float(a) / float(b)


def compute_certificate(_budget: Budget, progress: Callable[[float], None], *,
                        scenario_input: ScenarioInput, scenario_runs: ScenarioRuns) -> ScenarioCertificate:
    sc = scenario_input.scenario
    system = sc.system
    cert = certify(system, sc.R0, sc.w0, sc.history)
    groups, rows, lo = [], [], 0
    fr = scenario_runs.functional
    for gi, (g, (traj, _)) in enumerate(zip(fr.groups, fr.runs, strict=True)):
        B = len(g.systems)
        starts = tuple("scenario" if lo + b == 0 else scenario_runs.distribution for b in range(B))
        cg = CertGroup(family="scenario", network=system.network, delay=system.delay, dt=sc.dt, t_end=sc.t_end,
                       systems=tuple(g.systems), R0=g.R0, w0=g.w0, histories=({"type": sc.history},) * B,
                       starts=starts, targets=(("none", None),) * B, paper=(False,) * B, bounds=cert.bounds)
        groups.append(cg)
        for b in range(B):
            rows.append(replace(evaluate_run(cg, b, traj, b, group_index=gi), index=lo + b))
        lo += B
        progress(lo / len(scenario_runs.runs))
    initial = initial_certificate(cert)
    certified, w0_min = run_certificates(rows)
    best = initial.best
    return ScenarioCertificate(initial=initial,
                               runs=CertificateRuns(groups=tuple(groups), rows=tuple(rows), paper=(0, 0),
                                                    space=scenario_runs.space),
                               runs_certified=certified, starts_W0_min=w0_min,
                               W0_over_best=None if best is None else _ratio(initial.W0, best.threshold))


# ----------------------------------------------------------------------------- the gain recommendation

@dataclass(frozen=True)
class Scaling:
    """One scaling of ``K_D`` (``K_D,i = c |N_i| I`` or ``c I``): the smallest locally stabilizing ``c``,
    Theorem 1's and the W rule's, the scenario's own (None unless its ``K_D`` has the shape) and their ratios
    to ``c_min`` (None when ``c_min`` is 0)."""

    c_min: float | None
    theorem1_c: float
    W_c: float
    current_c: float | None
    theorem1_over_c_min: float | None
    W_over_c_min: float | None
    current_over_c_min: float | None

    @classmethod
    def of(cls, c_min: float | None, theorem1_c: float, W_c: float, current_c: float | None) -> Scaling:
        return cls(c_min=c_min, theorem1_c=theorem1_c, W_c=W_c, current_c=current_c,
                   theorem1_over_c_min=_ratio(theorem1_c, c_min), W_over_c_min=_ratio(W_c, c_min),
                   current_over_c_min=_ratio(current_c, c_min))


@dataclass(frozen=True)
class Recommendation:
    """The smallest locally stabilizing ``K_D`` in both scalings against Theorem 1's rule and the W rule, and
    what the W rule buys a priori: the largest certified cone.

    ``c_min`` holds ``H``, ``k_v``, ``k_P``, ``P`` and the delay fixed and scales only ``K_D``; it is local (the
    linearization about synchronization). The certificates need the W rule strictly (``c > W_c``); their
    thresholds and the cone depend on ``k_P``, the graph, ``H`` and ``w_max`` only, so every such ``K_D``
    certifies the same cone.
    """

    degree: Scaling
    uniform: Scaling
    locally_stable_now: bool
    theorem1_rule_met: bool
    W_rule_met: bool
    W_rule_status: str
    certified_cone_deg: float | None
    cone_certificate: str | None
    cone_w_max: float
    initial_condition_certified: bool

    def as_dict(self) -> dict:
        return as_json(self)


def recommendation(cond: Conditions, stab: ScenarioStability, cert: ScenarioCertificate) -> Recommendation:
    """The :class:`Recommendation` of a scenario from its conditions, stability and certificates."""
    c = cert.initial
    return Recommendation(
        degree=Scaling.of(stab.c_min_degree_scaled, cond.theorem1_c_degree, cond.W_c_degree, cond.K_D_c_degree),
        uniform=Scaling.of(stab.c_min_uniform, cond.theorem1_c_uniform, cond.W_c_uniform, cond.K_D_c_uniform),
        locally_stable_now=bool(stab.locally_stable), theorem1_rule_met=cond.theorem1_rule_met,
        W_rule_met=cond.W_rule_met, W_rule_status=c.rule_status, certified_cone_deg=c.largest_certified_cone_deg,
        cone_certificate=c.cone_certificate, cone_w_max=c.cone_w_max, initial_condition_certified=bool(c.certified))


def compute_recommendation(_budget: Budget, _progress: Callable[[float], None], *,
                           scenario_conditions: Conditions, scenario_stability: ScenarioStability,
                           scenario_certificate: ScenarioCertificate) -> Recommendation:
    return recommendation(scenario_conditions, scenario_stability, scenario_certificate)


# ----------------------------------------------------------------------------- equilibria (issue 14)

@dataclass(frozen=True)
class BasinRow:
    """One final state of the random starts: its name and key, how many starts reached it, the fraction and
    its Wilson 95% interval; for an equilibrium also its winding, edge angles, and the verdicts and abscissa
    range of the spectra about the reached states (``spectra``: how many)."""

    state: str
    key: str
    count: int
    fraction: float | None
    wilson_lo: float | None
    wilson_hi: float | None
    q: int | None = None
    edge_angles_deg: tuple[float, ...] | None = None
    spectra: int | None = None
    verdicts: tuple[str, ...] = ()
    abscissa_min: float | None = None
    abscissa_max: float | None = None

    def as_dict(self) -> dict:
        out = as_json(self)
        if self.spectra is None:  # synchronized, unsettled: no equilibrium fields
            for k in ("q", "edge_angles_deg", "spectra", "verdicts", "abscissa_min", "abscissa_max"):
                out.pop(k)
        return out


@dataclass(frozen=True)
class EquilibriumBasins:
    """A basin estimate per final state of the random starts (the initial condition apart): synchronized,
    each distinct equilibrium reached, and not settled; the initial condition's final state (its key)."""

    starts: int
    rows: tuple[BasinRow, ...]
    initial_condition: str
    equilibria: int
    seed: int

    def as_dict(self) -> dict:
        return as_json(self)


def _basins(runs: ScenarioRuns, reached: tuple[ReachedEquilibrium, ...], classes: tuple[EquilibriumClass, ...],
            approaching: tuple[Approach, ...] = ()) -> EquilibriumBasins:
    starts = [r for r in runs.runs if r.index > 0]
    K = len(starts)
    where = {r.index: r.key for r in reached}

    def row(label: str, key: str, count: int, **extra: Any) -> BasinRow:
        lo, hi = wilson(count, K)
        return BasinRow(state=label, key=key, count=count, fraction=count / K if K else None,
                        wilson_lo=lo if K else None, wilson_hi=hi if K else None, **extra)

    out = [row("synchronized", "synchronized", sum(bool(r.sync.synchronized) for r in starts))]
    for c in classes:
        ab = [x.spectral_abscissa for x in c.spectra]
        out.append(row(c.kind, c.key, sum(1 for i in c.runs if i > 0), q=c.q, edge_angles_deg=c.edge_angles_deg,
                       spectra=len(c.spectra), verdicts=tuple(sorted({x.verdict for x in c.spectra})),
                       abscissa_min=min(ab) if ab else None, abscissa_max=max(ab) if ab else None))
    moving = {a.run: a.target for a in approaching}
    for target in dict.fromkeys(a.target for a in approaching if a.run > 0):
        out.append(row(f"approaching {target} (unsettled at t_end)", f"approaching {target}",
                       sum(1 for r in starts if moving.get(r.index) == target)))
    other = sum(1 for r in starts if not r.sync.synchronized and r.index not in where and r.index not in moving)
    out.append(row("not settled by t_end (or diverged)", "unsettled", other))
    ic = runs.runs[0]
    ic_state = "synchronized" if ic.sync.synchronized else where.get(0, f"approaching {moving[0]}" if 0 in moving
                                                                      else "unsettled")
    return EquilibriumBasins(starts=K, rows=tuple(out), initial_condition=ic_state,
                             equilibria=len(classes), seed=runs.seed)


#: An unsettled run "approaches E" when every edge angle is within this many degrees of E's.
APPROACH_DEG = 5.0


@dataclass(frozen=True)
class Approach:
    """An unsettled run (neither synchronized nor settled at an equilibrium by ``t_end``) that is within
    :data:`APPROACH_DEG` of a known equilibrium ``target`` (``synchronized`` or ``twisted q = Q``, every edge at
    ``target_angle_deg``) and still moving toward it: its largest edge-angle distance to the target at the start
    of the final window (``distance_before_deg``) and at ``t_end`` (``distance_deg``, smaller), the target's
    spectral ``abscissa``, the run's largest ``|w|`` over the final window against the criterion ``eps_omega``,
    and the linear estimate of the time still needed: the largest
    :func:`~attsync_verify.analysis.convergence.settle_time` ``(abscissa, gap, tol)`` over the criteria the run
    must still meet (``|w|`` against ``eps_omega``; the residual of (24) against ``eps_residual`` for a twisted
    state, the largest edge angle against ``eps_angle_deg`` for synchronization), each gap the final window's
    largest; inf unless the target is stable. The ``t_end`` it suggests is ``t_end + settle + window``, rounded
    up to 10 s (None when inf)."""

    run: int
    label: str
    target: str
    q: int | None
    target_angle_deg: float
    distance_before_deg: float
    distance_deg: float
    abscissa: float | None
    max_omega: float | None
    eps_omega: float
    settle_s: float
    suggested_t_end: float | None

    def as_dict(self) -> dict:
        out = as_json(self)
        out["settle_s"] = None if not math.isfinite(self.settle_s) else self.settle_s
        return out


def approaches(runs: ScenarioRuns, twisted: tuple[TwistedState, ...], sync_abscissa: float, *,
               is_cycle: bool, n: int) -> tuple[Approach, ...]:
    """Every unsettled, non-diverged run that approaches synchronization or (on a cycle graph) a twisted state
    (:class:`Approach`)."""
    crit = runs.criteria
    targets: list[tuple[str, int | None, float, float | None]] = [("synchronized", None, 0.0, sync_abscissa)]
    if is_cycle:
        ab = {t.q: t.spectrum.spectral_abscissa for t in twisted}
        targets += [(f"twisted q = {q}", q, 360.0 * q / n, ab.get(q)) for q in range(1, (n + 1) // 2)]
    out = []
    for r in runs.runs:
        if r.sync.synchronized or r.sync.settled_unsynchronized or r.status != "ok" or not r.edge_angles_deg_before:
            continue
        now = np.asarray(r.sync.edge_angles_deg_final, dtype=float)
        before = np.asarray(r.edge_angles_deg_before, dtype=float)
        for name, q, angle, a in targets:
            d_now, d_before = float(np.abs(now - angle).max()), float(np.abs(before - angle).max())
            if d_now <= APPROACH_DEG and d_now < d_before:
                w = r.sync.max_omega
                # the criteria the run still misses, each a gap decaying at the target's rate: |w| and, for an
                # equilibrium, the residual of (24); for synchronization, the edge angle
                gaps = [(w, crit.eps_omega), (r.sync.residual24, crit.eps_residual) if q is not None else
                        (r.sync.max_edge_angle_deg, crit.eps_angle_deg)]
                t = max((settle_time(a, g, tol) for g, tol in gaps if g is not None and g > 0), default=0.0) \
                    if a is not None and w is not None else math.inf
                sug = None if not math.isfinite(t) else 10.0 * math.ceil((runs.t_end + t + crit.window) / 10.0)
                out.append(Approach(run=r.index, label=r.label, target=name, q=q, target_angle_deg=angle,
                                    distance_before_deg=d_before, distance_deg=d_now, abscissa=a, max_omega=w,
                                    eps_omega=crit.eps_omega, settle_s=t, suggested_t_end=sug))
                break
    return tuple(out)


@dataclass(frozen=True)
class ScenarioEquilibria:
    """The scenario's unsynchronized equilibria.

    ``order``: the nodes of a cycle graph in ring order (None on any other graph), ``label_order`` whether it is
    the label order; ``twisted``: on a cycle graph, one :class:`~.scenario_equilibria.TwistedState` per winding
    ``1 <= q < n/2`` about ``e_z`` (spectrum and enclosure), and their ``twisted_summary``; ``reached``: one
    :class:`~.scenario_equilibria.ReachedEquilibrium` per run that settled unsynchronized (without the
    attitudes); ``classes``: the distinct equilibria reached, with spectra; ``basins``: the basin estimate per
    final state; ``approaching``: the unsettled runs that approach a known equilibrium (:func:`approaches`).
    """

    order: tuple[int, ...] | None
    label_order: bool
    twisted: tuple[TwistedState, ...]
    twisted_summary: TwistedSummary
    reached: tuple[ReachedEquilibrium, ...]
    classes: tuple[EquilibriumClass, ...]
    basins: EquilibriumBasins
    approaching: tuple[Approach, ...] = ()


def compute_equilibria(_budget: Budget, progress: Callable[[float], None], *, scenario_input: ScenarioInput,
                       scenario_runs: ScenarioRuns, scenario_stability: ScenarioStability) -> ScenarioEquilibria:
    system = scenario_input.scenario.system
    order = ring_order(system.network)
    # twisted states are computed for one delay on every link (their Fourier blocks take one delay)
    rows = tuple(twisted_rows(system, progress=lambda f: progress(0.5 * f))) if system.link_delays is None else ()
    settled = [SettledRun(r.index, r.label, r.R_final) for r in scenario_runs.runs if r.sync.settled_unsynchronized]
    reached = reached_equilibria(system, settled)
    classes = tuple(equilibrium_classes(system, reached, progress=lambda f: progress(0.5 + 0.5 * f)))
    reached_rows = tuple(replace(r, R=None) for r in reached)
    moving = approaches(scenario_runs, rows, scenario_stability.spectral_abscissa, is_cycle=order is not None,
                        n=system.n)
    return ScenarioEquilibria(order=None if order is None else tuple(order),
                              label_order=order == list(range(system.n)), twisted=rows,
                              twisted_summary=twisted_summary(rows), reached=reached_rows, classes=classes,
                              basins=_basins(scenario_runs, reached_rows, classes, moving), approaching=moving)


def compute_margins(_budget: Budget, progress: Callable[[float], None], *, scenario_input: ScenarioInput,
                    scenario_stability: ScenarioStability) -> ScenarioMargins:
    return scenario_margins(scenario_input.scenario.system, scenario_stability.spectral_abscissa, progress=progress)


@dataclass(frozen=True)
class ScenarioChanges:
    """What to change (:mod:`.scenario_changes`): the ``sensitivity`` of local stability to each gain and the
    delay, and, where some start did not synchronize, the ``links`` tried in turn (the last one ``works`` when a
    link was found), rerun at ``links_t_end``; ``targets``: the smallest K_D scale for ``[verify] target_decay``
    and ``delay_margin`` (:class:`~.scenario_changes.KDTarget`, in that order, those the table sets); ``faces``:
    on a cycle graph (one delay) whose starts did not all synchronize, the shortest ring with a stable twisted
    state, which sets the dissections tried (:class:`~.scenario_changes.FaceLimit`; None otherwise)."""

    sensitivity: tuple[GainRange, ...]
    links: tuple[LinkTrial, ...]
    links_t_end: float | None
    targets: tuple[KDTarget, ...] = ()
    faces: FaceLimit | None = None

    @property
    def link(self) -> LinkTrial | None:
        """The recommended link (the first that works), or None."""
        return next((t for t in self.links if t.works), None)

    def as_dict(self) -> dict:
        return {"sensitivity": [g.as_dict() for g in self.sensitivity], "links": [t.as_dict() for t in self.links],
                "links_t_end": self.links_t_end, "link": None if self.link is None else self.link.as_dict(),
                "targets": [t.as_dict() for t in self.targets],
                "faces": None if self.faces is None else self.faces.as_dict()}


def compute_changes(_budget: Budget, progress: Callable[[float], None], *, scenario_input: ScenarioInput,
                    scenario_conditions: Conditions, scenario_runs: ScenarioRuns,
                    scenario_equilibria: ScenarioEquilibria) -> ScenarioChanges:
    from ...analysis.equilibria import twisted_state

    sc, runs, eq = scenario_input.scenario, scenario_runs, scenario_equilibria
    system = sc.system
    spec = scenario_input.spec
    sens = sensitivity(system, progress=lambda f: progress(0.2 * f))
    wanted = [(t, w) for t, w in (("decay", spec.target_decay), ("delay_margin", spec.delay_margin)) if w is not None]
    targets = []
    for k, (name, w) in enumerate(wanted):
        def part(f: float, k: int = k) -> None:
            progress(0.2 + 0.1 * (k + f) / len(wanted))

        targets.append(kd_for_target(system, name, w, yours=scenario_conditions.K_D_c_degree, progress=part))
    if all(r.sync.synchronized for r in runs.runs):
        progress(1.0)
        return ScenarioChanges(sensitivity=sens, links=(), links_t_end=None, targets=tuple(targets))
    ends = [a.suggested_t_end for a in eq.approaching if a.suggested_t_end is not None]
    t_end = max([sc.t_end, *ends])
    twisted: dict[int, np.ndarray] = {}
    if eq.order is not None:
        for t in eq.twisted:
            R = np.empty((system.n, 3, 3))
            R[list(eq.order)] = twisted_state(system.n, t.q, np.asarray(t.axis))
            twisted[t.q] = R
    R0 = np.stack([r.R0 for r in runs.runs])
    w0 = np.stack([r.w0 for r in runs.runs])
    faces = None
    if eq.order is not None and system.link_delays is None:
        c = scenario_conditions.K_D_c_degree
        faces = face_limit(system, list(eq.order), shape="degree" if c is not None else "per-body", c=c or 0.0)
    progress(0.35)
    links = link_recommendation(system, R0, w0, history=sc.history, dt=sc.dt, t_end=t_end,
                                order=None if eq.order is None else list(eq.order), twisted=twisted,
                                K_D_degree_c=scenario_conditions.K_D_c_degree, faces=faces,
                                progress=lambda f: progress(0.35 + 0.65 * f))
    return ScenarioChanges(sensitivity=sens, links=links, links_t_end=t_end, targets=tuple(targets), faces=faces)


#: The kinds that take the scenario as evidence (``scenario_input`` is bound by :func:`scenario_registry`).
KINDS = (
    EvidenceKind("scenario_conditions", compute_conditions, ("scenario_input",),
                 title="Theorem 1/2 preconditions and gain margins of the scenario", cost=0.01),
    EvidenceKind("scenario_stability", compute_stability, ("scenario_input", "scenario_conditions"),
                 title="local stability of the scenario: roots, c_min, chart over the [verify] delays", cost=2.0),
    EvidenceKind("scenario_runs", compute_runs, ("scenario_input", "scenario_conditions"),
                 title="the scenario's initial condition and random starts, with V, W and the sync verdicts", cost=3.0),
    EvidenceKind("scenario_certificate", compute_certificate, ("scenario_input", "scenario_runs"),
                 title="a-priori certificates of the scenario's runs (W(0), thresholds, cone, guarantees)", cost=0.3),
    EvidenceKind("scenario_recommendation", compute_recommendation,
                 ("scenario_conditions", "scenario_stability", "scenario_certificate"),
                 title="the smallest locally stabilizing K_D against Theorem 1's rule and the W rule", cost=0.0),
    EvidenceKind("scenario_equilibria", compute_equilibria, ("scenario_input", "scenario_runs", "scenario_stability"),
                 title="twisted states of the ring and the equilibria the runs reached, with spectra", cost=0.5),
    EvidenceKind("scenario_margins", compute_margins, ("scenario_input", "scenario_stability"),
                 title="the delay margin (certified on both sides), the gain margins on K_D and the decay rate of "
                       "the scenario's own gains", cost=1.0),
    EvidenceKind("scenario_changes", compute_changes,
                 ("scenario_input", "scenario_conditions", "scenario_runs", "scenario_equilibria"),
                 title="what to change: the gains' stability ranges, and the links after which every start "
                       "synchronizes (rerun on the changed system)", cost=3.0),
)


def scenario_registry(inp: ScenarioInput) -> dict[str, EvidenceKind]:
    """The registry of a scenario report: ``scenario_input`` bound to ``inp``, plus :data:`KINDS`.

    >>> from attsync_verify.sim.presets import preset
    >>> sorted(scenario_registry(ScenarioInput.build(preset("paper-sim2"))))  # doctest: +NORMALIZE_WHITESPACE
    ['scenario_certificate', 'scenario_changes', 'scenario_conditions', 'scenario_equilibria', 'scenario_input',
     'scenario_margins', 'scenario_recommendation', 'scenario_runs', 'scenario_stability']
    """
    bound = EvidenceKind("scenario_input", compute_input_factory(inp), title=f"the scenario {inp.scenario.name!r}",
                         cost=0.0)
    return {k.name: k for k in (bound, *KINDS)}
