"""Random cases, batched evaluation, step-refinement confirmation and replay for the
functional claims (:mod:`attsync_verify.ledger.checks.functional`).

A *group* is one (network, delay) with B runs that differ in gains, inertia, initial
condition and history; each group is ONE batched ``simulate`` call (plus one at dt/2 for
claims that need an error estimate of every run). A candidate violation is confirmed by
re-running its single case at dt, dt/2 and dt/4.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np

from ...core import so3
from ...errors import ConfigError
from ...analysis.functional import FunctionalSeries, functional_series, history_from_description
from ...core.network import Network, network_from, random_connected
from ...sim.simulate import simulate
from ...core.system import System

__all__ = ["Group", "draw_groups", "evaluate", "confirm", "case_dict", "replay_case", "QUANTITIES", "LEVELS"]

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


def _spd(rng, lo, hi):
    Qm = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return (Qm * rng.uniform(lo, hi, 3)) @ Qm.T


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


@functools.lru_cache(maxsize=16)
def _evaluate_cached(samples, seed, level, rule, kinds, factor):
    groups = draw_groups(samples, seed, level, rule=rule, kinds=kinds)
    return groups, [run_group(g, factor) for g in groups]


def evaluate(samples: int, seed: int, level: str, *, rule: str = "meets", kinds=HISTORY_CYCLE, factor: int = 1):
    """Groups and their (trajectory, FunctionalSeries) at ``dt / factor`` (cached)."""
    return _evaluate_cached(samples, seed, level, rule, tuple(kinds), factor)


# --------------------------------------------------------------------------- quantities
def _fd_residual(fs: FunctionalSeries) -> np.ndarray:
    """4th-order central difference of V minus (16), NaN where the stencil leaves a segment
    between multiples of the delay (V has kinks there)."""
    V, h, m = fs.V, fs.t[1] - fs.t[0], fs.m
    r = np.full(V.shape, np.nan)
    fd = (V[..., :-4] - 8 * V[..., 1:-3] + 8 * V[..., 3:-1] - V[..., 4:]) / (12 * h)
    r[..., 2:-2] = fd - fs.dVdt[..., 2:-2]
    pos = np.arange(V.shape[-1]) % m
    r[..., (pos < 2) | (pos > m - 2)] = np.nan
    return r


#: claimed-nonpositive quantities q(t), per run: name -> (function of a series, description)
QUANTITIES = {
    "dVdt": (lambda fs: fs.dVdt, "dV/dt of (16)"),
    "V-V0": (lambda fs: fs.V - fs.V[..., :1], "V(t) - V(0)"),
    "balance20": (lambda fs: fs.balance, "(20): V(t) + dissipation integrals - V(0)"),
    "eq18": (lambda fs: np.max(fs.eq18_margin, axis=-1), "(18): max over pairs of int X_ij - (T/2) int (|w_i|^2 + |w_j|^2)"),
    "eq18corr": (lambda fs: np.max(fs.eq18_margin - fs.eq18_remainder, axis=-1),
                 "corrected (18): max over pairs of int X_ij - (T/2) int (|w_i|^2+|w_j|^2) - (Q_j(0)-Q_j(t))/2"),
    "dWdt": (lambda fs: fs.dWdt, "dW/dt"),
    "Wbalance": (lambda fs: fs.W_balance, "W(t) + dissipation integrals - W(0)"),
    "eq16": (lambda fs: np.abs(_fd_residual(fs)), "|numerical dV/dt - (16)|"),
}


def quantity(name: str, fs: FunctionalSeries, mutant=None) -> np.ndarray:
    if mutant is not None:
        fs = mutant(fs)
    return QUANTITIES[name][0](fs)


def rounding_tol(fs: FunctionalSeries, name: str) -> np.ndarray:
    """Per-run rounding-level tolerance (the quantities are sums of O(scale) terms)."""
    h = fs.t[1] - fs.t[0]
    base = 1e-11 * fs.scale
    return base / h if name == "eq16" else base


# --------------------------------------------------------------------------- confirmation
def confirm(group: Group, b: int, name: str, *, mutant=None) -> dict:
    """Re-run case ``b`` at dt, dt/2, dt/4 and measure the largest ``q`` on the common grid.

    Returns the time, the three values, Richardson error estimates (order 4) of the dt and
    dt/2 values, and ``survives``: positive at every step and above 10x both estimates.
    """
    vals, tol = [], 0.0
    for factor in (1, 2, 4):
        _, fs = run_group(group, factor, b)
        q = quantity(name, fs, mutant)[0][::factor]
        tol = max(tol, float(rounding_tol(fs, name)[0]))
        vals.append(q)
    q1, q2, q4 = vals
    ok = np.isfinite(q1) & np.isfinite(q2) & np.isfinite(q4)
    k = int(np.argmax(np.where(ok, q4, -np.inf)))
    v1, v2, v4 = float(q1[k]), float(q2[k]), float(q4[k])
    est1 = abs(v1 - v2) * 16.0 / 15.0
    est2 = abs(v2 - v4) * 16.0 / 15.0
    # DESIGN.md: positive at dt, dt/2 and dt/4, and 10x above the error estimate of the refined values
    survives = bool(min(v1, v2, v4) > 0 and v4 > 10 * max(est2, tol) and v2 > 10 * max(est2, tol))
    return {"t": float(group.dt * k), "index": k, "value_dt": v1, "value_dt2": v2, "value_dt4": v4,
            "error_estimate_dt": est1, "error_estimate_dt2": est2, "rounding_tol": tol, "survives": survives,
            "ratio": v4 / max(est2, tol, 1e-300)}


def case_dict(group: Group, b: int, name: str, conf: dict, claim: str) -> dict:
    """A replayable ``functional-case``: everything needed to re-run and re-measure."""
    s = group.systems[b]
    return {
        "kind": "functional-case",
        "claim": claim,
        "quantity": name,
        "quantity_description": QUANTITIES[name][1],
        "network": {"n": group.network.n, "edges": group.network.edge_labels(), "name": group.network.name,
                    "tree": bool(group.network.is_tree)},
        "inertia": s.inertia.tolist(),
        "gains": s.gains.as_dict(),
        "delay": group.delay,
        "R0": group.R0[b].tolist(),
        "w0": group.w0[b].tolist(),
        "history": group.histories[b],
        "history_kind": group.kinds[b],
        "dt": group.dt,
        "t_end": group.t_end,
        "violation": {k: conf[k] for k in ("t", "value_dt", "value_dt2", "value_dt4", "error_estimate_dt",
                                           "error_estimate_dt2", "rounding_tol", "ratio")},
    }


def group_from_case(case: dict) -> Group:
    try:
        net = Network(n=int(case["network"]["n"]),
                      edges=np.array(case["network"]["edges"], dtype=np.int64).reshape(-1, 2) - 1,
                      name=case["network"].get("name", "case"))
        net = network_from(net.edge_labels(), n=net.n)
        g = case["gains"]
        sysm = System.build(net, inertia=case["inertia"], k_v=g["k_v"], k_P=g["k_P"], P=g["P"], K_D=g["K_D"],
                            delay=case["delay"])
        R0 = so3.validate_rotations(np.asarray(case["R0"], dtype=float)[None], "R0")
        w0 = so3.validate_vectors(np.asarray(case["w0"], dtype=float)[None], "w0")
        return Group(network=net, delay=float(case["delay"]), systems=(sysm,), R0=R0, w0=w0,
                     histories=(case["history"],), kinds=(case.get("history_kind", "?"),), dt=float(case["dt"]),
                     t_end=float(case["t_end"]))
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"malformed functional-case: missing or bad field {exc}") from None


def replay_case(case: dict) -> dict:
    """Re-run a saved ``functional-case`` at dt, dt/2, dt/4 and re-measure its quantity."""
    name = case.get("quantity")
    if name not in QUANTITIES:
        raise ConfigError(f"functional-case quantity must be one of {sorted(QUANTITIES)}, got {name!r}")
    group = group_from_case(case)
    conf = confirm(group, 0, name)
    return {"claim": case.get("claim"), "quantity": QUANTITIES[name][1], **conf,
            "verdict": "violated" if conf["survives"] else "not reproduced"}
