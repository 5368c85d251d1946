"""Evidence for the per-link delay findings (issue 22).

* ``symbolic_dW_per_link`` (:class:`~attsync_verify.ledger.evidence.symbolic.StepRecord`): the sympy assembly
  of dW/dt with per-link delays and the derived split of the rule
  (:func:`attsync_verify.analysis.symbolic.functional.dW_per_link_step`); the same at every level.
* ``symbolic_dW_per_link_one_direction``: the same assembly with a one-direction rule (receiver only,
  sender only), whose residual says whether that rule follows from W.
* ``per_link_local``: rightmost characteristic roots of per-link systems at each candidate rule
  (:data:`RULES`): two named systems (the paper tree with the issue's delays, an asymmetric ring:5),
  systems with one slow link (a search aimed at the mean-delay rule), and random per-pair draws.
* ``per_link_runs``: W, dW/dt and the per-link bound along runs of the named and random systems, rest and
  constant-velocity histories, at the per-link rule (``K_D,i + P_i >= c_i I``) and at Theorem 1's rule at
  ``T_max`` (:func:`attsync_verify.analysis.functional_per_link.per_link_series`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ...analysis import stability as st
from ...core import so3
from ...core.network import named_topology
from ...core.system import PAPER_INERTIA, System, per_link_rule
from ..budget import Budget
from .base import EvidenceKind, freeze
from .symbolic import COST, StepRecord

__all__ = ["DW_PER_LINK", "DW_ONE_DIRECTION", "PER_LINK_LOCAL", "PER_LINK_RUNS", "KINDS", "RULES", "PerLinkCase",
           "LocalRow", "PerLinkLocal", "RunSet", "PerLinkRuns", "rule_K_D", "case_system", "DT"]

#: the evidence kind of the per-link assembly
DW_PER_LINK = "symbolic_dW_per_link"
DW_ONE_DIRECTION = "symbolic_dW_per_link_one_direction"
PER_LINK_LOCAL = "per_link_local"
PER_LINK_RUNS = "per_link_runs"

#: the candidate rules, each a damping level per body (K_D,i = r_i I): Theorem 1's at T_max, the per-link
#: c_i, Theorem 1's at the mean delay, the delays a body receives with only, those it sends with only, none
RULES = ("tmax", "per_link", "mean", "receiver", "sender", "zero")

#: the integration step of the runs (every drawn delay is a multiple of 0.25 s)
DT = 0.05
_GAINS = {"k_v": 5.0, "k_P": 20.0, "P": 5.0}          # the paper's second simulation
_TOPOLOGIES = ("paper-tree", "ring:5", "star:5", "path:4", "ring:6", "complete:4")


@dataclass(frozen=True)
class PerLinkCase:
    """One per-link system: the paper's gains and inertia on ``topology``, ``pair_delays`` in the network's
    ``src``/``dst`` order (``T_ij``: body i receives body j's data ``T_ij`` late); ``family`` is
    ``named``, ``slow link`` or ``random``."""

    label: str
    family: str
    topology: str
    pair_delays: tuple[float, ...]

    def as_json(self) -> dict:
        return {"label": self.label, "family": self.family, "topology": self.topology,
                "pair_delays": list(self.pair_delays)}


def case_system(case: PerLinkCase | Mapping, K_D: NDArray[np.float64] | float = 0.0) -> System:
    """The :class:`System` of a case (a :class:`PerLinkCase` or its JSON), with ``K_D,i = K_D[i] I``."""
    topo = case.topology if isinstance(case, PerLinkCase) else str(case["topology"])
    T = np.asarray(case.pair_delays if isinstance(case, PerLinkCase) else case["pair_delays"], dtype=float)
    net = named_topology(topo)
    Tm = np.zeros((net.n, net.n))
    Tm[net.src, net.dst] = T
    kd = np.broadcast_to(np.asarray(K_D, dtype=float), (net.n,))
    return System.build(net, inertia=PAPER_INERTIA, K_D=kd[:, None, None] * np.eye(3), delay=Tm, **_GAINS)


def rule_K_D(system: System, rule: str) -> NDArray[np.float64]:
    """The damping level per body of a candidate rule (:data:`RULES`)."""
    net, k_P = system.network, system.gains.k_P
    T, deg = system.pair_delays, net.degrees.astype(float)
    if rule == "tmax":
        return k_P * float(T.max()) * deg
    if rule == "per_link":
        return per_link_rule(system)
    if rule == "mean":
        return k_P * float(T.mean()) * deg
    if rule == "receiver":
        return k_P * np.bincount(net.src, weights=T, minlength=net.n).astype(np.float64)
    if rule == "sender":
        return k_P * np.bincount(net.dst, weights=T, minlength=net.n).astype(np.float64)
    if rule == "zero":
        return np.zeros(net.n)
    raise ValueError(f"unknown rule {rule!r}")


def _named() -> list[PerLinkCase]:
    out = []
    tree = {(1, 2): 0.5, (2, 1): 1.5, (1, 5): 1.0, (5, 1): 1.0, (5, 6): 2.0, (6, 5): 2.0, (2, 3): 0.25, (3, 2): 0.25,
            (2, 4): 1.5, (4, 2): 1.5}           # examples/paper_tree_per_link.toml
    ring = {(1, 2): 0.5, (2, 1): 2.0, (2, 3): 0.5, (3, 2): 1.5, (4, 5): 0.25}   # the asymmetric ring:5 of the tests
    for label, topo, table in (("paper tree, the example's delays", "paper-tree", tree),
                               ("ring:5, asymmetric", "ring:5", ring)):
        net = named_topology(topo)
        T = [table.get((int(i) + 1, int(j) + 1), 1.0) for i, j in zip(net.src, net.dst, strict=True)]
        out.append(PerLinkCase(label, "named", topo, tuple(T)))
    return out


def _slow_link() -> list[PerLinkCase]:
    """One slow link (4 s both ways), every other one fast (0.25 s): the mean delay is far below the slow
    link's, so Theorem 1's rule at the mean is far below c_i on its two ends."""
    out = []
    for topo in ("star:6", "ring:5", "path:4"):
        net = named_topology(topo)
        slow = {(0, 1), (1, 0)}
        T = [4.0 if (int(i), int(j)) in slow else 0.25 for i, j in zip(net.src, net.dst, strict=True)]
        out.append(PerLinkCase(f"{topo}, one slow link", "slow link", topo, tuple(T)))
    return out


def _random(budget: Budget) -> list[PerLinkCase]:
    rng = budget.rng(PER_LINK_LOCAL)
    out = []
    for k in range(budget.pick({"quick": 2, "default": 6, "thorough": 18})):
        topo = _TOPOLOGIES[k % len(_TOPOLOGIES)]
        net = named_topology(topo)
        T = 0.25 * rng.integers(1, 9, size=net.src.size)        # 0.25 .. 2 s per ordered pair
        out.append(PerLinkCase(f"{topo}, random delays {k + 1}", "random", topo, tuple(map(float, T))))
    return out


def per_link_cases(budget: Budget, *, slow: bool = True) -> list[PerLinkCase]:
    """The named systems, the slow-link ones (``slow``) and the budget's random draws (seeded)."""
    return _named() + (_slow_link() if slow else []) + _random(budget)


@dataclass(frozen=True)
class LocalRow:
    """A case's rules (damping per body) and the spectral abscissa at each; ``error`` is the change at the
    collocation order N + 8 (computed where the abscissa is above -1e-2), else ``nan``."""

    case: PerLinkCase
    rules: Mapping[str, tuple[float, ...]]
    abscissa: Mapping[str, float]
    error: Mapping[str, float]


@dataclass(frozen=True)
class PerLinkLocal:
    rows: tuple[LocalRow, ...]


def _compute_local(budget: Budget, progress: Callable[[float], None]) -> PerLinkLocal:
    cases = per_link_cases(budget)
    rows = []
    for k, case in enumerate(cases):
        s0 = case_system(case)
        rules, ab, err = {}, {}, {}
        for r in RULES:
            kd = rule_K_D(s0, r)
            s = st.variant(s0, K_D=kd[:, None, None] * np.eye(3))
            a = st.rightmost_roots(s, count=2)
            rules[r], ab[r] = tuple(map(float, kd)), float(a.abscissa)
            err[r] = float("nan")
            if a.abscissa > -1e-2:
                b = st.rightmost_roots(s, order=a.order + 8, count=2)
                err[r] = float(abs(a.abscissa - b.abscissa) + max(a.sigma_min + (0.0,)) + 1e-13)
        rows.append(LocalRow(case, freeze(rules), freeze(ab), freeze(err)))
        progress((k + 1) / len(cases))
    return PerLinkLocal(tuple(rows))


@dataclass(frozen=True)
class RunSet:
    """Runs of one case at one rule (``per_link``: K_D,i = max(c_i - lambda_min(P_i), 0), so
    K_D,i + P_i >= c_i I; ``tmax``: Theorem 1's rule at T_max) and one history: per run (axis 0) the
    series of dW/dt, of ``base = -(k_v/2) sum|e_p|^2 - sum w_i^T (K_D,i + P_i) w_i`` and of ``wsq`` = |w_i|^2
    (so the bound with any c is ``base + wsq @ c``), W's largest step-to-step increase, the formula's
    mismatch with central differences of W, and the scale; ``R0``, ``w0`` replay a run."""

    case: PerLinkCase
    rule: str
    history: str
    K_D: tuple[float, ...]
    c: tuple[float, ...]
    t_end: float
    dWdt: NDArray[np.float64]
    base: NDArray[np.float64]
    wsq: NDArray[np.float64]
    increase: NDArray[np.float64]
    fd: NDArray[np.float64]
    scale: NDArray[np.float64]
    R0: NDArray[np.float64]
    w0: NDArray[np.float64]


@dataclass(frozen=True)
class PerLinkRuns:
    sets: tuple[RunSet, ...]


_RUN_SIZES = {"quick": (2, 5.0), "default": (3, 10.0), "thorough": (6, 20.0)}
RUN_RULES = ("per_link", "tmax")


def run_K_D(system: System, rule: str) -> NDArray[np.float64]:
    """The damping of the runs: ``per_link`` at the sum rule K_D,i + P_i >= c_i I, else :func:`rule_K_D`."""
    if rule == "per_link":
        return np.maximum(per_link_rule(system) - np.linalg.eigvalsh(system.gains.P)[:, 0], 0.0)
    return rule_K_D(system, rule)


def run_set(case: PerLinkCase, rule: str, history: str, R0: NDArray[np.float64], w0: NDArray[np.float64],
            t_end: float) -> RunSet:
    """Simulate and evaluate one :class:`RunSet` (the evidence and the replay of a case)."""
    from ...analysis.functional_per_link import per_link_series

    s0 = case_system(case)
    kd = run_K_D(s0, rule)
    s = st.variant(s0, K_D=kd[:, None, None] * np.eye(3))
    fs = per_link_series(s, R0, w0, history=history, dt=DT, t_end=t_end)
    c = per_link_rule(s)
    base = fs.bound - np.einsum("bsn,n->bs", fs.wsq, c)
    m = fs.margins()
    return RunSet(case, rule, history, tuple(map(float, kd)), tuple(map(float, c)), t_end, freeze(fs.dWdt),
                  freeze(base), freeze(fs.wsq), freeze(m["increase"] * fs.scale), freeze(fs.fd_mismatch),
                  freeze(fs.scale), freeze(np.asarray(R0)), freeze(np.asarray(w0)))


def _compute_runs(budget: Budget, progress: Callable[[float], None]) -> PerLinkRuns:
    B, t_end = budget.pick(_RUN_SIZES)
    rng = budget.rng(PER_LINK_RUNS)
    cases = per_link_cases(budget, slow=False)
    sets = []
    total = len(cases) * len(RUN_RULES) * 2
    for case in cases:
        n = named_topology(case.topology).n
        ax = rng.standard_normal((B, n, 3))
        ax /= np.linalg.norm(ax, axis=-1, keepdims=True)
        R0 = so3.exp(ax * rng.uniform(0.0, 0.9 * np.pi, (B, n, 1)))
        w_cv = 0.3 * rng.standard_normal((B, n, 3))
        for rule in RUN_RULES:
            for history, w0 in (("rest", np.zeros((B, n, 3))), ("constant-velocity", w_cv)):
                sets.append(run_set(case, rule, history, R0, w0, t_end))
                progress(len(sets) / total)
    return PerLinkRuns(tuple(sets))


def _compute_dW_per_link(budget: Budget, progress: Callable[[float], None]) -> StepRecord:
    del budget, progress  # one exact step, the same at every level
    from ...analysis.symbolic.functional import dW_per_link_step  # sympy: imported only when it runs

    return StepRecord.from_record(dW_per_link_step("young"))


def _compute_one_direction(budget: Budget, progress: Callable[[float], None]) -> tuple[StepRecord, ...]:
    del budget, progress  # exact steps, the same at every level
    from ...analysis.symbolic.functional import dW_per_link_step

    return tuple(StepRecord.from_record(dW_per_link_step(share, graphs=False)) for share in ("receiver", "sender"))


KINDS = (EvidenceKind(DW_PER_LINK, _compute_dW_per_link, title="sympy assembly of dW/dt with per-link delays",
                      cost=5 * COST),
         EvidenceKind(DW_ONE_DIRECTION, _compute_one_direction,
                      title="sympy assembly of dW/dt with per-link delays, one-direction rules", cost=20 * COST),
         EvidenceKind(PER_LINK_LOCAL, _compute_local, title="rightmost roots of per-link systems at each rule",
                      cost=6.0),
         EvidenceKind(PER_LINK_RUNS, _compute_runs, title="W along runs with per-link delays", cost=15.0))
