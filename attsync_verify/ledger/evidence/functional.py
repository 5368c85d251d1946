"""Evidence for the functional claims: seeded groups of runs along which V (13), dV/dt (16), the
balance (20), (18) and the corrected functional W are evaluated.

A *group* is one (network, delay) with B runs that differ in gains, inertia, initial condition and
history; each group is ONE batched ``simulate`` call with dense samples. The kinds:

- ``functional_meets``: gains meeting Theorem 1's rule, at dt; ``functional_meets_fine``: the same
  groups at dt/2 (error estimates of (16));
- ``functional_below``: K_D,i below the rule; ``functional_sum``: K_D,i below the rule but
  K_D,i + P_i at or above it;
- ``functional_presets``: paper-sim1 and paper-sim2 with dense samples at dt and dt/2 (the report).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...analysis.functional import FunctionalSeries, functional_series, history_from_description
from ...core import so3
from ...core.network import Network, network_from, random_connected
from ...core.system import System
from ...errors import ConfigError
from ...sim.presets import preset
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind

__all__ = ["Group", "FunctionalRuns", "PresetSeries", "LEVELS", "HISTORY_CYCLE", "draw_groups", "run_group",
           "stiffness_rates", "random_spd", "KINDS"]

#: per budget level: runs per group, delays per cycle, samples per delay, horizon in delays
LEVELS = {"quick": dict(B=8, m=10, horizon=4), "default": dict(B=12, m=20, horizon=5),
          "thorough": dict(B=16, m=20, horizon=8)}
HISTORY_CYCLE = ("rest0", "rest", "constant-velocity", "axis-profile")


@dataclass(frozen=True, eq=False)
class Group:
    network: Network
    delay: float
    systems: tuple
    R0: np.ndarray          # (B, n, 3, 3)
    w0: np.ndarray          # (B, n, 3)
    histories: tuple        # plain descriptions, one per run
    kinds: tuple            # "rest0" | "rest" | "constant-velocity" | "axis-profile"
    dt: float
    t_end: float

    @property
    def B(self) -> int:
        return len(self.systems)

    def history_args(self, b=None):
        idx = range(self.B) if b is None else [b]
        out = [history_from_description(self.histories[k], self.R0[k], self.w0[k], self.delay) for k in idx]
        return out if b is None else out[0]


def random_spd(rng: np.random.Generator, lo: float, hi: float) -> np.ndarray:
    """A random symmetric 3x3 matrix with eigenvalues uniform in [lo, hi] (random orthonormal eigenvectors)."""
    Qm = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return (Qm * rng.uniform(lo, hi, 3)) @ Qm.T


_spd = random_spd


def _network(rng, k: int) -> Network:
    kind = k % 4
    if kind == 0:
        return network_from("path:2")
    if kind == 1:
        n = int(rng.integers(3, 7))
        return Network(n=n, edges=np.array(random_connected(n, 0, rng)), name=f"random tree n={n}")
    if kind == 2:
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


def _gains(rng, net: Network, delay: float, rule: str, dt: float):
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
        P = [_spd(rng, 0.2 * p, p) for _ in range(net.n)]
        extra = rng.uniform(0.0, 1.0) if (rng.uniform() < 0.7 and not edge) else 0.0
        K_D = [ci * np.eye(3) + extra * _spd(rng, 0.0, ci) for ci in c]
    elif rule == "below":
        P = [_spd(rng, 0.2, 8.0) for _ in range(net.n)]
        f = 0.0 if rng.uniform() < 0.3 else rng.uniform(0.0, 0.8)
        K_D = [f * ci * np.eye(3) for ci in c]
    elif rule == "sum":
        f = rng.uniform(0.0, 0.8)
        K_D = [f * ci * np.eye(3) for ci in c]
        P = [(1.0 - f) * ci * np.eye(3) + _spd(rng, 0.0, 0.5) for ci in c]
    else:
        raise ConfigError(f"unknown gain rule {rule!r}")
    inertia = np.stack([_spd(rng, 3.0, 40.0) for _ in range(net.n)])
    # the explicit integrator needs dt times the fastest rate well inside its stability region:
    # bodies are made heavier where the damping or coupling rate would exceed RATE_DT / dt
    sysm = System.build(net, inertia=inertia, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    lam_d, lam_s = stiffness_rates(sysm)
    limit = RATE_DT / dt
    c = max(1.0, lam_d / limit, (lam_s / limit) ** 2)
    if c > 1.0:
        sysm = System.build(net, inertia=c * inertia, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    return sysm


def _initial(rng, n, kind, delay):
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


def draw_groups(samples: int, seed: int, level: str, *, rule: str = "meets", kinds=HISTORY_CYCLE) -> list[Group]:
    """Deterministic random groups covering about ``samples`` runs (trees and cyclic graphs,
    every history kind in ``kinds``)."""
    cfg = LEVELS[level]
    B, m, horizon = cfg["B"], cfg["m"], cfg["horizon"]
    n_groups = max(1, -(-samples // B))
    rng = np.random.default_rng([seed, 4, {"meets": 0, "below": 1, "sum": 2}[rule]])
    out = []
    for g in range(n_groups):
        net = _network(rng, g)
        delay = float(rng.choice([0.5, 1.0]))
        systems, R0s, w0s, descs, ks = [], [], [], [], []
        for b in range(B):
            kind = kinds[b % len(kinds)]
            systems.append(_gains(rng, net, delay, rule, delay / m))
            R0, w0, d = _initial(rng, net.n, kind, delay)
            R0s.append(R0), w0s.append(w0), descs.append(d), ks.append(kind)
        out.append(Group(network=net, delay=delay, systems=tuple(systems), R0=np.stack(R0s), w0=np.stack(w0s),
                         histories=tuple(descs), kinds=tuple(ks), dt=delay / m, t_end=horizon * delay))
    return out


def run_group(group: Group, factor: int, b=None):
    """Simulate a group (or its run ``b``) at ``dt / factor`` with dense samples; (trajectory, series)."""
    dt = group.dt / factor
    if b is None:
        systems, R0, w0, hist = list(group.systems), group.R0, group.w0, group.history_args()
    else:
        systems, R0, w0, hist = [group.systems[b]], group.R0[b:b + 1], group.w0[b:b + 1], [group.history_args(b)]
    traj = simulate(systems, R0, w0, history=hist, dt=dt, t_end=group.t_end, sample_dt=dt)
    return traj, functional_series(traj, hist)


@dataclass(frozen=True, eq=False)
class FunctionalRuns:
    """Seeded groups and their ``(trajectory, FunctionalSeries)`` at ``dt / factor``.

    ``rule``: "meets", "below" or "sum" (see :func:`draw_groups`); ``runs[g]`` belongs to ``groups[g]``.
    """

    rule: str
    factor: int
    groups: tuple
    runs: tuple


def functional_runs(budget: Budget, *, rule: str = "meets", factor: int = 1) -> FunctionalRuns:
    groups = draw_groups(budget.samples, budget.seed, budget.level, rule=rule)
    runs = []
    for g in groups:
        traj, fs = run_group(g, factor)
        _freeze_arrays(traj, fs)
        runs.append((traj, fs))
    return FunctionalRuns(rule=rule, factor=factor, groups=tuple(groups), runs=tuple(runs))


def _freeze_arrays(*objs) -> None:
    """Make the arrays of a trajectory and its series read-only (they are shared evidence)."""
    for obj in objs:
        for v in vars(obj).values():
            if isinstance(v, np.ndarray):
                v.flags.writeable = False


#: per level: step and horizon of the preset runs of the report's functional section
PRESET_LEVELS = {"quick": dict(dt=0.05, t_end=20.0), "default": dict(dt=0.01, t_end=80.0),
                 "thorough": dict(dt=0.01, t_end=80.0)}


@dataclass(frozen=True, eq=False)
class PresetSeries:
    """paper-sim1 and paper-sim2 (one batched call each) with dense samples: ``coarse`` at dt, ``fine`` at dt/2."""

    scenarios: tuple
    coarse: FunctionalSeries
    fine: FunctionalSeries


def preset_series(budget: Budget, progress) -> PresetSeries:
    cfg = PRESET_LEVELS[budget.level]
    scs = [preset("paper-sim1"), preset("paper-sim2")]
    out = []
    for factor in (1, 2):
        dt = cfg["dt"] / factor
        traj = simulate([s.system for s in scs], np.stack([s.R0 for s in scs]), np.stack([s.w0 for s in scs]),
                        history="rest", dt=dt, t_end=cfg["t_end"], sample_dt=dt)
        fs = functional_series(traj)
        _freeze_arrays(fs)
        out.append(fs)
        progress(0.5 * factor)
    return PresetSeries(scenarios=tuple(scs), coarse=out[0], fine=out[1])


def _kind(name: str, rule: str, factor: int, title: str, cost: float) -> EvidenceKind:
    def compute(budget: Budget, progress) -> FunctionalRuns:
        return functional_runs(budget, rule=rule, factor=factor)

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
