"""Evidence for the functional claims: seeded groups of runs along which V (13), dV/dt (16), the
balance (20), (18) and the corrected functional W are evaluated.

A *group* is one (network, delay) with B runs that differ in gains, inertia, initial condition and
history; each group is ONE batched ``simulate`` call with dense samples. The kinds:

- ``functional_meets``: gains meeting Theorem 1's rule, at dt; ``functional_meets_fine``: the same
  groups at dt/2 (error estimates of (16));
- ``functional_below``: K_D,i below the rule; ``functional_sum``: K_D,i below the rule but
  K_D,i + P_i at or above it;
- ``functional_presets``: paper-sim1 and paper-sim2 with dense samples at dt and dt/2, and the
  numbers the report's functional section shows (:class:`PresetSummary`).

Sizes per budget level are the tables :data:`SIZES` and :data:`PRESET_SIZES`; the random stream of
the groups of a gain rule is ``budget.rng("functional_<rule>")`` (the fine kind redraws the stream of
``functional_meets``: the same groups).
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...analysis.functional import FunctionalSeries, functional_series, history_from_description
from ...core import so3
from ...core.network import Network, network_from, random_connected
from ...core.system import System
from ...errors import ConfigError
from ...sim.presets import Scenario, preset
from ...sim.simulate import Trajectory, simulate
from ..budget import Budget
from .base import EvidenceKind

__all__ = ["Group", "GroupRun", "FunctionalRuns", "PresetSeries", "PresetSummary", "Sizes", "PresetSizes", "SIZES",
           "PRESET_SIZES", "HISTORY_CYCLE", "RULES", "RATE_DT", "draw_groups", "run_group", "stiffness_rates",
           "random_spd", "KINDS"]

FloatArray = NDArray[np.float64]
HistoryArg = Any  # what ``simulate(history=...)`` takes for one run: "rest", "constant-velocity" or s -> (R, w)


@dataclass(frozen=True)
class Sizes:
    """The sampled groups' sizes at one budget level: ``B`` runs per group, ``m`` samples per delay
    (dt = T/m), a horizon of ``horizon`` delays."""

    B: int
    m: int
    horizon: int


#: per budget level: runs per group, samples per delay, horizon in delays
SIZES: Mapping[str, Sizes] = {"quick": Sizes(B=8, m=10, horizon=4), "default": Sizes(B=12, m=20, horizon=5),
                              "thorough": Sizes(B=16, m=20, horizon=8)}
HISTORY_CYCLE = ("rest0", "rest", "constant-velocity", "axis-profile")
#: the gain rules of the sampled groups (see :func:`draw_groups`)
RULES = ("meets", "below", "sum")


@dataclass(frozen=True, eq=False)
class Group:
    """One (network, delay) with ``B`` runs: one system, initial state and history per run.

    ``histories`` are plain descriptions (as saved in a case file:
    :func:`~attsync_verify.analysis.functional.history_from_description`), ``kinds`` name them:
    ``rest0`` (rest, w(0) = 0), ``rest``, ``constant-velocity`` or ``axis-profile``.
    """

    network: Network
    delay: float
    systems: tuple[System, ...]
    R0: FloatArray          # (B, n, 3, 3)
    w0: FloatArray          # (B, n, 3)
    histories: tuple[Mapping[str, Any], ...]
    kinds: tuple[str, ...]
    dt: float
    t_end: float

    @property
    def B(self) -> int:
        return len(self.systems)

    def history_arg(self, b: int) -> HistoryArg:
        """The ``simulate`` history argument of run ``b``."""
        return history_from_description(dict(self.histories[b]), self.R0[b], self.w0[b], self.delay)

    def history_args(self) -> list[HistoryArg]:
        """The ``simulate`` history arguments of every run."""
        return [self.history_arg(b) for b in range(self.B)]

    def index_of(self, other: Group) -> int | None:
        """The run of this group that is the single run of ``other`` (same network, delay, step, horizon,
        gains, inertia, initial state and history), else None: how a saved case finds its run in the
        evidence."""
        if other.B != 1 or (self.delay, self.dt, self.t_end) != (other.delay, other.dt, other.t_end) \
                or self.network.n != other.network.n \
                or sorted(self.network.edge_labels()) != sorted(other.network.edge_labels()):
            return None
        s1 = other.systems[0]
        for b, s in enumerate(self.systems):
            if (np.array_equal(self.R0[b], other.R0[0]) and np.array_equal(self.w0[b], other.w0[0])
                    and dict(self.histories[b]) == dict(other.histories[0])
                    and np.array_equal(s.inertia, s1.inertia) and s.gains.as_dict() == s1.gains.as_dict()):
                return b
        return None


@dataclass(frozen=True, eq=False)
class GroupRun:
    """A group simulated at one step: the trajectory and the functional series along it (batched).

    It unpacks as ``(trajectory, series)``, like the pairs it replaces."""

    trajectory: Trajectory
    series: FunctionalSeries

    def __iter__(self) -> Iterator[Any]:
        yield self.trajectory
        yield self.series


def random_spd(rng: np.random.Generator, lo: float, hi: float) -> FloatArray:
    """A random symmetric 3x3 matrix with eigenvalues uniform in [lo, hi] (random orthonormal eigenvectors)."""
    Qm = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return (Qm * rng.uniform(lo, hi, 3)) @ Qm.T


#: the four network families of the sampled groups, group g drawing family g % 4
NETWORK_FAMILIES = ("path:2", "random tree", "ring", "random cyclic")


def _network(rng: np.random.Generator, family: str) -> Network:
    if family == "path:2":
        return network_from("path:2")
    if family == "random tree":
        n = int(rng.integers(3, 7))
        return Network(n=n, edges=np.array(random_connected(n, 0, rng)), name=f"random tree n={n}")
    if family == "ring":
        n = int(rng.integers(3, 6))
        return network_from(f"ring:{n}")
    n = int(rng.integers(4, 7))
    c = int(rng.integers(1, 3))
    return Network(n=n, edges=np.array(random_connected(n, c, rng)), name=f"random n={n} cycles={c}")


RATE_DT = 0.5  # dt times the fastest rate of the linearised loop is kept below this (RK4 limit ~2.8)


def stiffness_rates(system: System) -> tuple[float, float]:
    """Fastest damping rate (largest eigenvalue of ``H_i^-1 (K_D,i + P_i + 2 k_v |N_i| I)``) and
    fastest coupling frequency (``sqrt(2 k_P |N_i| / lambda_min(H_i))``) over the bodies."""
    g, deg = system.gains, system.network.degrees.astype(float)
    damp = g.K_D + g.P + 2.0 * g.k_v * deg[:, None, None] * np.eye(3)
    lam_d = float(np.max(np.linalg.eigvals(np.linalg.solve(system.inertia, damp)).real))
    lam_s = float(np.sqrt(np.max(2.0 * g.k_P * deg / np.linalg.eigvalsh(system.inertia)[:, 0])))
    return lam_d, lam_s


def _gains(rng: np.random.Generator, net: Network, delay: float, rule: str, dt: float) -> System:
    """Random gains. ``rule``: "meets" (K_D,i >= T k_P |N_i| I), "below" (K_D,i = f T k_P |N_i| I,
    f in [0, 0.8]) or "sum" (K_D,i below the rule but K_D,i + P_i >= T k_P |N_i| I)."""
    edge = rule == "meets" and rng.uniform() < 0.5   # at the rule's boundary, little extra damping
    if edge:
        k_v = float(np.exp(rng.uniform(np.log(0.1), np.log(3.0))))
        k_P = float(rng.uniform(5.0, 40.0))
    else:
        k_v = float(np.exp(rng.uniform(np.log(0.1), np.log(10.0))))
        k_P = float(rng.uniform(1.0, 40.0))
    c = delay * k_P * net.degrees.astype(float)
    if rule == "meets":
        p = float(np.exp(rng.uniform(np.log(0.01), np.log(1.0 if edge else 8.0))))
        P = [random_spd(rng, 0.2 * p, p) for _ in range(net.n)]
        extra = rng.uniform(0.0, 1.0) if (rng.uniform() < 0.7 and not edge) else 0.0
        K_D = [ci * np.eye(3) + extra * random_spd(rng, 0.0, ci) for ci in c]
    elif rule == "below":
        P = [random_spd(rng, 0.2, 8.0) for _ in range(net.n)]
        f = 0.0 if rng.uniform() < 0.3 else rng.uniform(0.0, 0.8)
        K_D = [f * ci * np.eye(3) for ci in c]
    elif rule == "sum":
        f = rng.uniform(0.0, 0.8)
        K_D = [f * ci * np.eye(3) for ci in c]
        P = [(1.0 - f) * ci * np.eye(3) + random_spd(rng, 0.0, 0.5) for ci in c]
    else:
        raise ConfigError(f"unknown gain rule {rule!r}; known: {', '.join(RULES)}")
    inertia = np.stack([random_spd(rng, 3.0, 40.0) for _ in range(net.n)])
    # the explicit integrator needs dt times the fastest rate well inside its stability region:
    # bodies are made heavier where the damping or coupling rate would exceed RATE_DT / dt
    sysm = System.build(net, inertia=inertia, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    lam_d, lam_s = stiffness_rates(sysm)
    limit = RATE_DT / dt
    heavier = max(1.0, lam_d / limit, (lam_s / limit) ** 2)
    if heavier > 1.0:
        sysm = System.build(net, inertia=heavier * inertia, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    return sysm


def _initial(rng: np.random.Generator, n: int, kind: str) -> tuple[FloatArray, FloatArray, dict[str, Any]]:
    """(R0, w0, history description) of one run of the history ``kind``."""
    R0 = so3.exp(so3.validate_vectors(rng.normal(size=(n, 3)), "v") *
                 (rng.uniform(0.0, 2.5) / np.sqrt(3.0)))
    sigma = rng.uniform(0.1, 1.5)
    if kind == "rest0":
        return R0, np.zeros((n, 3)), {"type": "rest"}
    if kind == "rest":
        return R0, sigma * rng.normal(size=(n, 3)), {"type": "rest"}
    if kind == "constant-velocity":
        return R0, sigma * rng.normal(size=(n, 3)), {"type": "constant-velocity"}
    if rng.uniform() < 0.5:  # nearly synchronized now, moving before: the history's effect dominates
        R0 = so3.exp(0.2 * rng.normal(size=(n, 3)) / np.sqrt(3.0)) @ so3.exp(rng.normal(size=3))
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    alpha = sigma * rng.normal(size=n) * (rng.uniform() < 0.5)
    beta = 3.0 * sigma * rng.normal(size=n)
    k = int(rng.integers(1, 3))
    desc = {"type": "axis-profile", "axes": axes.tolist(), "alpha": alpha.tolist(), "beta": beta.tolist(), "k": k}
    return R0, alpha[:, None] * axes, desc


def draw_groups(budget: Budget, *, rule: str = "meets", kinds: Sequence[str] = HISTORY_CYCLE) -> list[Group]:
    """Deterministic random groups covering about ``budget.samples`` runs (trees and cyclic graphs,
    every history kind in ``kinds``), from the stream ``budget.rng("functional_<rule>")``."""
    if rule not in RULES:
        raise ConfigError(f"unknown gain rule {rule!r}; known: {', '.join(RULES)}")
    size = budget.pick(SIZES)
    n_groups = max(1, -(-budget.samples // size.B))
    rng = budget.rng(f"functional_{rule}")
    out = []
    for g in range(n_groups):
        net = _network(rng, NETWORK_FAMILIES[g % len(NETWORK_FAMILIES)])
        delay = float(rng.choice([0.5, 1.0]))
        systems, R0s, w0s, descs, ks = [], [], [], [], []
        for b in range(size.B):
            kind = kinds[b % len(kinds)]
            systems.append(_gains(rng, net, delay, rule, delay / size.m))
            R0, w0, d = _initial(rng, net.n, kind)
            R0s.append(R0)
            w0s.append(w0)
            descs.append(d)
            ks.append(kind)
        out.append(Group(network=net, delay=delay, systems=tuple(systems), R0=np.stack(R0s), w0=np.stack(w0s),
                         histories=tuple(descs), kinds=tuple(ks), dt=delay / size.m, t_end=size.horizon * delay))
    return out


def run_group(group: Group, factor: int, b: int | None = None) -> GroupRun:
    """Simulate a group (or its run ``b``) at ``dt / factor`` with dense samples."""
    dt = group.dt / factor
    if b is None:
        systems, R0, w0, hist = list(group.systems), group.R0, group.w0, group.history_args()
    else:
        systems, R0, w0, hist = [group.systems[b]], group.R0[b:b + 1], group.w0[b:b + 1], [group.history_arg(b)]
    traj = simulate(systems, R0, w0, history=hist, dt=dt, t_end=group.t_end, sample_dt=dt)
    return GroupRun(trajectory=traj, series=functional_series(traj, hist))


@dataclass(frozen=True, eq=False)
class FunctionalRuns:
    """Seeded groups and their runs at ``dt / factor``: ``runs[g]`` belongs to ``groups[g]``.

    ``rule``: "meets", "below" or "sum" (see :func:`draw_groups`), or the words of another source of
    groups (a scenario's). Runs given as ``(trajectory, series)`` pairs become :class:`GroupRun` rows.
    """

    rule: str
    factor: int
    groups: tuple[Group, ...]
    runs: tuple[GroupRun, ...]

    def __post_init__(self) -> None:
        if len(self.groups) != len(self.runs):
            raise ValueError(f"{len(self.groups)} groups but {len(self.runs)} runs")
        rows = tuple(r if isinstance(r, GroupRun) else GroupRun(*r) for r in self.runs)
        object.__setattr__(self, "runs", rows)

    def pairs(self) -> Iterator[tuple[Group, GroupRun]]:
        """Each group with its run."""
        return zip(self.groups, self.runs, strict=True)


def _freeze_arrays(*objs: object) -> None:
    """Make the arrays of a trajectory and its series read-only (they are shared evidence)."""
    for obj in objs:
        for v in vars(obj).values():
            if isinstance(v, np.ndarray):
                v.flags.writeable = False


def frozen_run(group: Group, factor: int = 1) -> GroupRun:
    """:func:`run_group` of the whole group, its arrays made read-only (shared evidence)."""
    run = run_group(group, factor)
    _freeze_arrays(run.trajectory, run.series)
    return run


def functional_runs(budget: Budget, *, rule: str = "meets", factor: int = 1) -> FunctionalRuns:
    """The evidence of one gain ``rule``: :func:`draw_groups`, each group simulated at ``dt / factor``."""
    groups = draw_groups(budget, rule=rule)
    return FunctionalRuns(rule=rule, factor=factor, groups=tuple(groups),
                          runs=tuple(frozen_run(g, factor) for g in groups))


@dataclass(frozen=True)
class PresetSizes:
    """The preset runs' step and horizon at one budget level."""

    dt: float
    t_end: float


#: per level: step and horizon of the preset runs of the report's functional section
PRESET_SIZES: Mapping[str, PresetSizes] = {"quick": PresetSizes(dt=0.05, t_end=20.0),
                                           "default": PresetSizes(dt=0.01, t_end=80.0),
                                           "thorough": PresetSizes(dt=0.01, t_end=80.0)}


@dataclass(frozen=True)
class PresetSummary:
    """One preset's numbers along its run (rest history): ``V0 = V(0)``, the largest ``V(t) - V(0)``, the
    largest dV/dt over t > 0 (and over all samples: ``max_dVdt_all``), the percentage of samples with
    ``dV/dt > 1e-9 scale`` and with ``dV/dt > 0``, the step-halving error estimate of dV/dt, the largest
    excess of (20) and the largest dW/dt (over all samples, and over t > 0)."""

    name: str
    V0: float
    max_V_rise: float
    max_dVdt: float
    percent_dVdt_above_rounding: float
    percent_dVdt_positive: float
    dVdt_error_estimate: float
    max_balance_excess: float
    max_dWdt: float
    max_dWdt_after_0: float


def _summary(name: str, fs: FunctionalSeries, fine: FunctionalSeries, b: int) -> PresetSummary:
    return PresetSummary(
        name=name, V0=float(fs.V[b][0]), max_V_rise=float(np.nanmax(fs.V[b] - fs.V[b][0])),
        max_dVdt=float(np.nanmax(fs.dVdt[b][1:])),
        percent_dVdt_above_rounding=100.0 * float(np.mean(fs.dVdt[b] > 1e-9 * fs.scale[b])),
        percent_dVdt_positive=100 * float(np.mean(fs.dVdt[b] > 0)),
        dVdt_error_estimate=float(np.nanmax(np.abs(fs.dVdt[b] - fine.dVdt[b][::2])) * 16 / 15),
        max_balance_excess=float(np.nanmax(fs.balance[b])), max_dWdt=float(np.nanmax(fs.dWdt[b])),
        max_dWdt_after_0=float(np.nanmax(fs.dWdt[b][1:])))


@dataclass(frozen=True, eq=False)
class PresetSeries:
    """paper-sim1 and paper-sim2 (one batched call each) with dense samples: ``coarse`` at dt, ``fine`` at
    dt/2, and ``summaries`` (one :class:`PresetSummary` per scenario, in the order of ``scenarios``)."""

    scenarios: tuple[Scenario, ...]
    coarse: FunctionalSeries
    fine: FunctionalSeries
    summaries: tuple[PresetSummary, ...]


def preset_series(budget: Budget, progress: Callable[[float], None]) -> PresetSeries:
    size = budget.pick(PRESET_SIZES)
    scs = [preset("paper-sim1"), preset("paper-sim2")]
    out = []
    for factor in (1, 2):
        dt = size.dt / factor
        traj = simulate([s.system for s in scs], np.stack([s.R0 for s in scs]), np.stack([s.w0 for s in scs]),
                        history="rest", dt=dt, t_end=size.t_end, sample_dt=dt)
        fs = functional_series(traj)
        _freeze_arrays(fs)
        out.append(fs)
        progress(0.5 * factor)
    coarse, fine = out
    return PresetSeries(scenarios=tuple(scs), coarse=coarse, fine=fine,
                        summaries=tuple(_summary(s.name, coarse, fine, b) for b, s in enumerate(scs)))


def _kind(name: str, rule: str, factor: int, title: str, cost: float) -> EvidenceKind:
    def compute(budget: Budget, progress: Callable[[float], None]) -> FunctionalRuns:
        runs = functional_runs(budget, rule=rule, factor=factor)
        progress(1.0)
        return runs

    compute.__name__ = f"compute_{name}"
    return EvidenceKind(name, compute, title=title, cost=cost)


KINDS = (
    _kind("functional_meets", "meets", 1, "sampled functional runs, gains meeting the rule, at dt", 1.0),
    _kind("functional_meets_fine", "meets", 2, "the same groups at dt/2 (error estimates of (16))", 2.0),
    _kind("functional_below", "below", 1, "sampled functional runs, K_D below the rule", 1.0),
    _kind("functional_sum", "sum", 1, "sampled functional runs, K_D below the rule but K_D + P at it", 1.0),
    EvidenceKind("functional_presets", preset_series, title="paper-sim1/2 with dense samples at dt and dt/2",
                 cost=1.0),
)
