"""Evidence for the convergence half of Theorem 1's proof and for its generic statement: batched runs
on trees with gains meeting the rule, far beyond the paper's own gains, inertia and delay.

``convergence_runs`` (:class:`ConvergenceRuns`): one batched ``simulate`` call per (tree, delay)
group. The sampled slice of Theorem 1's hypothesis space:

- trees: ``path:2``, ``star:4``, the paper's tree (quick); plus ``path:4`` and a random 5-node tree
  ``random:5:0:3`` (default and thorough); delays 0.5, 1, 2 s (quick), plus 4 s (default), plus
  0.25 and 8 s (thorough): the table :data:`SIZES`;
- per run: a random SPD inertia per body (eigenvalues uniform in [3, 40]), ``k_v`` log-uniform in
  [0.5, 10], ``k_P`` uniform in [2, 30], ``P_i`` random SPD (scale log-uniform in [0.5, 8]) and
  ``K_D,i = f T k_P |N_i| I + extra`` with ``f = 1`` (at the rule's boundary) for half the runs, else
  ``f`` uniform in [1, 2] plus a random PSD part; bodies are made heavier where ``dt`` times the
  loop's fastest rate would exceed 0.5 (the explicit integrator's accuracy; the same rule as the
  functional evidence);
- initial attitudes: Haar, a cone of half-angle up to 60 deg, and the hard family "antipodal
  perturbed": an antipodal tree equilibrium (every edge a half turn about a random axis, an exact
  equilibrium that is NOT synchronized) times random rotations of angle 0.05 rad; histories: rest
  with ``w(0) = 0``, rest with ``w(0) ~ N(0, 0.5^2)``, constant velocity with the same ``w(0)``;
- step ``dt = T/20``, samples every ``T/4``, horizon ``100 + 75 T`` seconds (long delays make the
  rule's damping large and convergence slow), limits measured over the final ``max(10, 2T)`` s;
- a run not settled at that horizon (a limit above its threshold, :data:`SETTLED`) is re-run over a
  longer one, by the decay time its linearization at synchronization gives
  (:func:`extend_unsettled`: ``settle_time`` of the spectral abscissa), at most 10 times the base
  horizon; the run records its :class:`Extension`. A slow run reaching the horizon is a property of the
  horizon, not of the claim.

Each run is summarised by :func:`~attsync_verify.analysis.convergence.chain_quantities` (the
bounds and limits of the argument after (20)), held as a :class:`ChainQuantities`, and stored with a
replayable description (:class:`ConvergenceRun`). The random draws come from the stream
``budget.rng("convergence_runs")``; the histories and initial families are assigned to a group's runs in
turn (run ``b`` of group ``k``: history ``b``, family ``b + k``, both cyclically), so every group meets
every family.
:func:`below_rule_runs` builds the same evidence for a deliberately wrong closed loop (the paper's
first simulation, ``K_D,i = 0``, from near synchronization): the mutant the checks must reject.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, replace
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray

from ...analysis.convergence import chain_quantities, settle_time
from ...analysis.lemmas import antipodal_tree_equilibrium
from ...analysis.stability import rightmost_roots
from ...core import so3
from ...core.network import Network, named_topology
from ...core.system import System, paper_system
from ...errors import ConfigError
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind, freeze
from .functional import random_spd, stiffness_rates
from .searches import case_system

__all__ = ["ConvergenceRuns", "ConvergenceRun", "ChainQuantities", "BoundSup", "TauBound", "UniformContinuity",
           "L2Integrals", "Tail", "TailMeasure", "CaseRun", "ConvergenceSizes", "SIZES", "INITS", "HISTORIES",
           "BOUND_QUANTITIES", "SPACE", "RUN_KIND", "convergence_runs", "below_rule_runs", "run_case", "horizon",
           "window", "KINDS", "Extension", "SETTLED", "EXTENSION_CAP", "gap_ratio", "extend_unsettled", "rule_system",
           "initial_attitudes", "run_group"]


@dataclass(frozen=True)
class ConvergenceSizes:
    """The work of one budget level: the trees, the delays [s] and the runs per (tree, delay) group."""

    graphs: tuple[str, ...]
    delays: tuple[float, ...]
    batch: int


#: Work per budget level (:meth:`Budget.pick`).
SIZES: Mapping[str, ConvergenceSizes] = {
    "quick": ConvergenceSizes(graphs=("path:2", "star:4", "paper-tree"), delays=(0.5, 1.0, 2.0), batch=4),
    "default": ConvergenceSizes(graphs=("path:2", "path:4", "star:4", "random:5:0:3", "paper-tree"),
                                delays=(0.5, 1.0, 2.0, 4.0), batch=4),
    "thorough": ConvergenceSizes(graphs=("path:2", "path:4", "star:4", "star:6", "random:5:0:3", "random:6:0:5",
                                         "paper-tree"), delays=(0.25, 0.5, 1.0, 2.0, 4.0, 8.0), batch=12),
}
INITS = ("haar", "cone", "antipodal-perturbed")
HISTORIES = ("rest0", "rest", "constant-velocity")
M_STEPS = 20           # dt = T / 20
SAMPLE_EVERY = 5       # samples every T / 4
RUN_KIND = "convergence-run"
SPACE = ("trees {graphs}; delays {delays} s; random SPD inertias (eigenvalues 3-40); k_v in [0.5, 10], k_P in "
         "[2, 30], P_i SPD (scale 0.5-8), K_D,i = f T k_P |N_i| I (+ PSD), f = 1 or in [1, 2]; initial attitudes "
         "Haar / cone / perturbed antipodal equilibria; rest (w(0) = 0 or not) and constant-velocity histories; "
         "horizon 100 + 75 T s")


# --------------------------------------------------------------------------- the quantities of one run
@dataclass(frozen=True)
class BoundSup:
    """A bound link: the measured supremum per body, the proof's bound per body, the largest ratio."""

    sup: tuple[float, ...]
    bound: tuple[float, ...]
    ratio: float


@dataclass(frozen=True)
class TauBound(BoundSup):
    """The torque link: ``sup |tau_i|`` against ``B_tau,i`` and ``sup |e_ij|`` against ``B_w,i + B_w,j``."""

    sup_e: float = 0.0
    bound_e: float = 0.0

    @property
    def ratio_e(self) -> float:
        """``sup |e_ij| / max (B_w,i + B_w,j)`` (0 when the bound is 0)."""
        return self.sup_e / self.bound_e if self.bound_e > 0 else 0.0


@dataclass(frozen=True)
class UniformContinuity:
    """Lipschitz quotients on the samples against ``B_dw`` (w) and the bound of ``de_ij/dt`` away from
    ``t = T`` (e), and the jump of ``e_ij`` at ``t = T`` per edge."""

    lipschitz_w: tuple[float, ...]
    bound_w: tuple[float, ...]
    ratio_w: float
    lipschitz_e_off_T: tuple[float, ...]
    bound_e: tuple[float, ...]
    ratio_e: float
    jump_e_at_T: tuple[float, ...]
    max_jump_e_at_T: float


@dataclass(frozen=True)
class L2Integrals:
    """The L2 link: Simpson integrals of ``w^T P w`` and ``(k_v/2)|e|^2`` (with their estimates) against E(0)."""

    int_wPw: float
    int_wPw_estimate: float
    int_kv_e2: float
    int_kv_e2_estimate: float
    bound: float
    ratio: float


#: the limits measured over the final window (:class:`Tail`)
TailMeasure = Literal["max_w", "max_e", "max_dw", "max_eq22", "max_eq24", "max_eq23_lag", "max_pair_angle_deg",
                      "max_pair_skew_vee", "final_pair_angle_deg"]


@dataclass(frozen=True)
class Tail:
    """The limits over the final ``window`` seconds: the largest ``|w_i|``, ``|e_ij|``, ``|dw_i/dt|``, node sums
    of (22) and (24), ``|R_j^T(t-T) R_j - I|_F`` (23), pair angle [deg] and ``|skew_vee|`` of any pair."""

    window: float
    max_w: float
    max_e: float
    max_dw: float
    max_eq22: float
    max_eq24: float
    max_eq23_lag: float
    max_pair_angle_deg: float
    max_pair_skew_vee: float
    final_pair_angle_deg: float

    def measure(self, name: TailMeasure) -> float:
        """The limit ``name`` (one of :data:`TailMeasure`)."""
        return float(getattr(self, name))


#: the bound links, by the name a ``convergence-run`` case gives them
BOUND_QUANTITIES = ("w_bounded", "tau_bounded", "dw_bounded", "L2")
_NESTED: Mapping[str, type] = {"w_bounded": BoundSup, "tau_bounded": TauBound, "dw_bounded": BoundSup,
                               "uniform_continuity": UniformContinuity, "L2": L2Integrals, "tail": Tail}


def _typed(cls: type, data: Mapping[str, Any]) -> Any:
    """``cls`` from the plain ``data`` of :func:`chain_quantities` (lists become tuples)."""
    return cls(**{k: tuple(v) if isinstance(v, (list, tuple)) else v for k, v in data.items()})


@dataclass(frozen=True)
class ChainQuantities:
    """What each link of the argument after (20) measures along one run, and the bound the proof's own
    argument gives for it (:func:`~attsync_verify.analysis.convergence.chain_quantities`)."""

    history: str
    w0_norm_max: float
    V0: float
    E0: float
    w_bounded: BoundSup
    tau_bounded: TauBound
    dw_bounded: BoundSup
    uniform_continuity: UniformContinuity
    L2: L2Integrals
    tail: Tail
    initial_pair_angle_deg: float

    @classmethod
    def from_dict(cls, q: Mapping[str, Any]) -> ChainQuantities:
        """From one run's dict of :func:`~attsync_verify.analysis.convergence.chain_quantities`."""
        return cls(**{k: _typed(_NESTED[k], v) if k in _NESTED else v for k, v in q.items()})

    def ratio(self, quantity: str, ratio_key: str = "ratio") -> float:
        """A bound link's ratio of measured to bound: ``quantity`` one of :data:`BOUND_QUANTITIES`,
        ``ratio_key`` ``ratio`` (or ``ratio_e`` for ``tau_bounded``: the ``e_ij`` part)."""
        if quantity not in BOUND_QUANTITIES or ratio_key not in ("ratio", "ratio_e") or (
                ratio_key == "ratio_e" and quantity != "tau_bounded"):
            raise ConfigError(f"{RUN_KIND} case: no bound link {quantity!r} with ratio {ratio_key!r} (links: "
                              f"{', '.join(BOUND_QUANTITIES)}; ratio_e only for tau_bounded)")
        return float(getattr(getattr(self, quantity), ratio_key))

    def as_json(self) -> dict[str, Any]:
        return asdict(self)


@dataclass(frozen=True, eq=False)
class ConvergenceRun:
    """One run: its replayable ``case`` (JSON, kind ``convergence-run``), the history kind drawn
    (``rest0``: rest with w(0) = 0), its initial family ``init``, ``status``, its chain quantities ``q``,
    its tree ``graph`` and ``delay``."""

    case: Mapping[str, Any]
    history_kind: str
    init: str
    status: str
    q: ChainQuantities
    graph: str
    delay: float
    extension: Extension | None = None

    @property
    def settled(self) -> bool:
        """Every limit below its threshold (:data:`SETTLED`) over the final window, and not diverged."""
        return self.status == "ok" and gap_ratio(self.q.tail) < 1.0


@dataclass(frozen=True)
class Extension:
    """How a run that had not settled at its horizon was extended (:func:`extend_unsettled`).

    ``abscissa`` [1/s]: the spectral abscissa of the linearization at synchronization
    (:func:`~attsync_verify.analysis.stability.rightmost_roots`); ``gap_ratio``: the largest limit over
    its threshold at the base horizon; ``settle_time`` [s]: the linear decay time to a quarter of the
    thresholds (:func:`~attsync_verify.analysis.convergence.settle_time`; inf without decay);
    ``base_t_end`` / ``t_end`` / ``cap`` [s]: the base horizon, the horizon run, the cap
    (:data:`EXTENSION_CAP` times the base); ``rounds``: the re-runs made; ``settled``: whether the extended
    run settled."""

    abscissa: float
    gap_ratio: float
    settle_time: float
    base_t_end: float
    t_end: float
    cap: float
    rounds: int
    settled: bool


@dataclass(frozen=True, eq=False)
class ConvergenceRuns:
    """Runs on trees with their chain quantities.

    ``rule``: "meets" (gains meeting Theorem 1's rule) or "below" (the mutant); ``runs``: one
    :class:`ConvergenceRun` per run; ``space``: the sampled slice.
    """

    rule: str
    level: str
    seed: int
    space: str
    runs: tuple[ConvergenceRun, ...]

    def meets(self) -> list[ConvergenceRun]:
        """The runs that did not diverge (status ok)."""
        return [r for r in self.runs if r.status == "ok"]


@dataclass(frozen=True)
class CaseRun:
    """A re-run ``convergence-run`` case: its status and chain quantities."""

    status: str
    q: ChainQuantities


# --------------------------------------------------------------------------- settling and extension
#: the final-window limits a run is run until (rad/s, rad/s^2, dimensionless, deg): the thresholds of the limit
#: checks (``ledger.checks.convergence.EPS``) and the synchronization criterion of ``theorem1.generic``
SETTLED: Mapping[TailMeasure, float] = {"max_w": 1e-3, "max_e": 1e-3, "max_dw": 1e-3, "max_eq22": 1e-3,
                                        "max_eq24": 1e-3, "max_eq23_lag": 1e-3, "max_pair_angle_deg": 1.0}
#: an unsettled run is extended to at most this many times its base horizon
EXTENSION_CAP = 10.0
#: the extension aims at this fraction of the thresholds (the window's start must be below them too)
_AIM = 0.25
_ROUNDS = 3


def gap_ratio(tail: Tail) -> float:
    """The largest final-window limit over its threshold (:data:`SETTLED`); below 1: settled."""
    return max(tail.measure(k) / v for k, v in SETTLED.items())


def _abscissa(system: System) -> float:
    """The spectral abscissa [1/s] at synchronization (:func:`~attsync_verify.analysis.stability.rightmost_roots`,
    refined) at collocation order 8: it only sets how long to run (the run itself decides whether it settled),
    and order 8 costs a third of the default order on 12-node trees."""
    return rightmost_roots(system, order=8, count=1).abscissa


def extend_unsettled(run: ConvergenceRun, system: System, *, abscissa: Callable[[System], float] | None = None
                     ) -> ConvergenceRun:
    """``run`` itself if it settled (or diverged); else the same run re-simulated from its start over a longer
    horizon: ``t_end + settle_time(abscissa, gap, tol)`` with the abscissa of the linearization at
    synchronization (:func:`~attsync_verify.analysis.stability.rightmost_roots`, or ``abscissa``), the gap the
    largest limit over its threshold and ``tol`` a quarter of it (the final window's start must settle too),
    rounded up to the sampling interval, at most :data:`EXTENSION_CAP` times the base horizon, repeated up to
    three times. The case of the returned run has the horizon run, so it replays the extended run; its
    ``extension`` records the abscissa, the settle time and the horizons. No decay (abscissa >= 0): not
    extended."""
    if run.status != "ok" or gap_ratio(run.q.tail) < 1.0:
        return run
    a = float((abscissa or _abscissa)(system))
    base = float(run.case["t_end"])
    sample_dt = float(run.case["sample_dt"])
    cap = float(np.ceil(EXTENSION_CAP * base / sample_dt - 1e-9) * sample_dt)
    ratio0 = gap_ratio(run.q.tail)
    need0 = settle_time(a, ratio0, _AIM)
    cur, rounds = run, 0
    while rounds < _ROUNDS and cur.status == "ok" and gap_ratio(cur.q.tail) >= 1.0 and math.isfinite(need0):
        t_now = float(cur.case["t_end"])
        if t_now >= cap:
            break
        need = max(settle_time(a, gap_ratio(cur.q.tail), _AIM), window(run.delay))
        t_new = min(cap, float(np.ceil((t_now + need) / sample_dt - 1e-9) * sample_dt))
        case = {**cur.case, "t_end": t_new}
        rerun = run_case(case)
        cur = replace(run, case=freeze(case), status=rerun.status, q=rerun.q)
        rounds += 1
    ext = Extension(abscissa=a, gap_ratio=ratio0, settle_time=need0, base_t_end=base,
                    t_end=float(cur.case["t_end"]), cap=cap, rounds=rounds, settled=cur.settled)
    return replace(cur, extension=ext)


# --------------------------------------------------------------------------- the runs
def horizon(delay: float) -> float:
    """The run length for a delay: ``100 + 75 T`` seconds, rounded up to a multiple of the sampling interval."""
    sample_dt = SAMPLE_EVERY * delay / M_STEPS
    return float(np.ceil((100.0 + 75.0 * delay) / sample_dt) * sample_dt)


def window(delay: float) -> float:
    """The final window [s] over which the limits are measured: ``max(10, 2 T)``."""
    return max(10.0, 2.0 * delay)


def rule_system(rng: np.random.Generator, net: Network, delay: float, dt: float) -> System:
    """A random system on ``net`` with gains meeting Theorem 1's rule at ``delay`` (the distribution of the
    module docstring: inertias, ``k_v``, ``k_P``, ``P_i``, ``K_D,i = f T k_P |N_i| I (+ PSD)``), bodies made
    heavier where ``dt`` times the loop's fastest rate would exceed 0.5."""
    k_v = float(np.exp(rng.uniform(np.log(0.5), np.log(10.0))))
    k_P = float(rng.uniform(2.0, 30.0))
    p = float(np.exp(rng.uniform(np.log(0.5), np.log(8.0))))
    P = [random_spd(rng, 0.2 * p, p) for _ in range(net.n)]
    c = delay * k_P * net.degrees.astype(float)
    if rng.uniform() < 0.5:
        K_D = [ci * np.eye(3) for ci in c]                     # at the rule's boundary
    else:
        f = rng.uniform(1.0, 2.0)
        K_D = [f * ci * np.eye(3) + rng.uniform(0.0, 0.5) * random_spd(rng, 0.0, ci) for ci in c]
    H = np.stack([random_spd(rng, 3.0, 40.0) for _ in range(net.n)])
    sysm = System.build(net, inertia=H, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    lam_d, lam_s = stiffness_rates(sysm)
    limit = 0.5 / dt
    scale = max(1.0, lam_d / limit, (lam_s / limit) ** 2)
    if scale > 1.0:
        sysm = System.build(net, inertia=scale * H, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    return sysm


def initial_attitudes(rng: np.random.Generator, net: Network, init: str) -> NDArray[np.float64]:
    """Initial attitudes ``(n, 3, 3)`` of the family ``init`` (one of :data:`INITS`, module docstring)."""
    if init == "haar":
        return so3.random_rotations(rng, (net.n,))
    if init == "cone":
        v = rng.normal(size=(net.n, 3))
        v *= (rng.uniform(0.0, np.radians(60.0), size=(net.n, 1)) / np.linalg.norm(v, axis=-1, keepdims=True))
        return so3.random_rotations(rng, ()) @ so3.exp(v)
    axes = rng.normal(size=(net.n_edges, 3))
    R = antipodal_tree_equilibrium(net, so3.random_rotations(rng, ()), [True] * net.n_edges, axes)
    v = rng.normal(size=(net.n, 3))
    return R @ so3.exp(0.05 * v / np.linalg.norm(v, axis=-1, keepdims=True))


def _case(graph: str, sysm: System, R0: NDArray[np.float64], w0: NDArray[np.float64], history: str, init: str,
          dt: float, t_end: float, sample_dt: float) -> dict[str, Any]:
    return {"kind": RUN_KIND, "graph": graph, "system": sysm.describe(), "R0": np.asarray(R0).tolist(),
            "w0": np.asarray(w0).tolist(), "history": history, "init": init, "dt": dt, "t_end": t_end,
            "sample_dt": sample_dt}


def run_group(graph: str, systems: Sequence[System], R0: NDArray[np.float64], w0: NDArray[np.float64],
              kinds: Sequence[str], inits: Sequence[str], delay: float, dt: float, t_end: float,
              sample_dt: float, *, extend: bool = True) -> list[ConvergenceRun]:
    """One batched run of ``systems`` (one network, one delay) summarised per run; with ``extend``, every run
    that has not settled at ``t_end`` is extended (:func:`extend_unsettled`)."""
    hist = ["rest" if k.startswith("rest") else k for k in kinds]
    traj = simulate(list(systems), np.asarray(R0), np.asarray(w0), history=hist, dt=dt, t_end=t_end,
                    sample_dt=sample_dt)
    q = chain_quantities(traj, hist, window=window(delay))
    runs = [ConvergenceRun(case=freeze(_case(graph, systems[b], R0[b], w0[b], hist[b], inits[b], dt, t_end, sample_dt)),
                           history_kind=kinds[b], init=inits[b], status=str(traj.status[b]),
                           q=ChainQuantities.from_dict(q[b]), graph=graph, delay=delay)
            for b in range(len(systems))]
    return [extend_unsettled(r, systems[b]) if extend else r for b, r in enumerate(runs)]


def convergence_runs(budget: Budget, progress: Callable[[float], None] | None = None) -> ConvergenceRuns:
    """The evidence ``convergence_runs`` (see the module docstring)."""
    cfg = budget.pick(SIZES)
    rng = budget.rng("convergence_runs")
    runs: list[ConvergenceRun] = []
    groups = [(g, d) for g in cfg.graphs for d in cfg.delays]
    for k, (graph, delay) in enumerate(groups):
        net = named_topology(graph)
        dt = delay / M_STEPS
        sample_dt = SAMPLE_EVERY * dt
        t_end = horizon(delay)
        systems, R0, w0, kinds, inits = [], [], [], [], []
        for b in range(cfg.batch):
            kind = HISTORIES[b % len(HISTORIES)]
            init = INITS[(b + k) % len(INITS)]
            systems.append(rule_system(rng, net, delay, dt))
            R0.append(initial_attitudes(rng, net, init))
            w0.append(np.zeros((net.n, 3)) if kind == "rest0" else 0.5 * rng.normal(size=(net.n, 3)))
            kinds.append(kind)
            inits.append(init)
        runs += run_group(graph, systems, np.stack(R0), np.stack(w0), kinds, inits, delay, dt, t_end, sample_dt)
        if progress is not None:
            progress((k + 1) / len(groups))
    space = SPACE.format(graphs=", ".join(cfg.graphs), delays=", ".join(f"{d:g}" for d in cfg.delays))
    return ConvergenceRuns(rule="meets", level=budget.level, seed=budget.seed, space=space, runs=tuple(runs))


def below_rule_runs(budget: Budget) -> ConvergenceRuns:
    """A MUTANT of the evidence: the paper's first simulation (tree, H, k_v = 5, k_P = 20, P_i = 5 I,
    K_D,i = 0, T = 1) from near synchronization (attitudes within 0.05 rad), rest history, w(0) = 0:
    the gains miss Theorem 1's rule and synchronization is unstable. Random stream
    ``budget.rng("convergence_runs/below_rule")``."""
    rng = budget.rng("convergence_runs/below_rule")
    net = named_topology("paper-tree")
    sysm = paper_system(net, K_D=0.0)
    B = 2
    v = rng.normal(size=(B, net.n, 3))
    R0 = so3.exp(0.05 * v / np.linalg.norm(v, axis=-1, keepdims=True))
    # not extended: below the rule synchronization is unstable (abscissa > 0), no decay time to extend by
    runs = run_group("paper-tree", [sysm] * B, R0, np.zeros((B, net.n, 3)), ("rest0",) * B, ("near-sync",) * B,
                     sysm.delay, 0.05, 80.0, 0.25, extend=False)
    return ConvergenceRuns(rule="below", level=budget.level, seed=budget.seed,
                           space="paper-sim1 gains (K_D,i = 0, below the rule), T = 1, near synchronization",
                           runs=tuple(runs))


def run_case(case: Mapping[str, Any], *, dt_factor: int = 1) -> CaseRun:
    """Re-run a saved ``convergence-run`` case at ``dt / dt_factor`` (same samples) and return its status
    and chain quantities (:func:`~attsync_verify.analysis.convergence.chain_quantities`)."""
    try:
        sysm = case_system(case)
        R0 = so3.validate_rotations(np.asarray(case["R0"], dtype=float), "case R0")
        w0 = so3.validate_vectors(np.asarray(case["w0"], dtype=float), "case w0")
        hist, dt, t_end, sample_dt = case["history"], float(case["dt"]), float(case["t_end"]), float(case["sample_dt"])
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"{RUN_KIND} case: missing or malformed field {exc}") from None
    traj = simulate([sysm], R0[None], w0[None], history=[hist], dt=dt / dt_factor, t_end=t_end, sample_dt=sample_dt)
    q = chain_quantities(traj, [hist], window=window(sysm.delay))[0]
    return CaseRun(status=str(traj.status[0]), q=ChainQuantities.from_dict(q))


def compute_convergence_runs(budget: Budget, progress: Callable[[float], None] | None) -> ConvergenceRuns:
    return convergence_runs(budget, progress)


KINDS = (
    EvidenceKind("convergence_runs", compute_convergence_runs,
                 title="runs on trees with rule gains (random inertias, gains, delays): the convergence argument",
                 cost=1.0),
)
