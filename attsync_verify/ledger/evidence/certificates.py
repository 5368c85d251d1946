"""Evidence for the claims about the a-priori bounds from W(0) (``certificates.*``; docs/certificates.md).

``BOUND_NAMES`` below is :data:`attsync_verify.analysis.certificates.BOUND_NAMES` (the order of every tuple of
bounds).

Two kinds:

* ``certificate_runs`` (:class:`CertificateRuns`): seeded runs started near (and beyond) every a-priori
  bound's threshold, simulated in batches (one ``simulate`` call per group of runs sharing a network and a
  delay), each with W(0), every bound's verdict, each guarantee's least margin along the run and the
  synchronization verdict (:class:`RunRecord`); every certified run that fails at first is re-run over 4x
  the horizon (:class:`LateRun`); the tallies per bound and per family follow from them.
* ``paper_bounds`` (:class:`PaperBounds`): the thresholds and the largest certified cone at the paper's
  bodies and gains on a few graphs (closed forms and the level-set program, no simulation).

Sampled space of ``certificate_runs`` (:data:`SPACE`), per group: a graph family (the paper's tree with the
paper's gains and bodies on half its runs, random trees n 3-7, rings n 3-8, random connected graphs n 4-7 with
1-2 independent cycles, dense graphs complete:4/5 and wheel:5/6), a delay (0.5 or 1 s; 1 s for the paper's
tree), random gains meeting the W rule strictly (``K_D,i = T k_P |N_i| I`` plus a random PSD part, or
``K_D,i`` below Theorem 1's rule with ``P_i`` making up the difference), random SPD inertias; per run one
start kind:

* ``random``: a random shape (rotation vectors around a random common rotation, velocities) with one of the
  histories of :data:`HISTORY_CYCLE`, scaled (angles, velocities and history together) so that ``W(0) = rho *
  threshold``, aimed in the turn of :data:`RANDOM_AIMS`: two of every three just below a random bound's
  threshold (``rho`` uniform in [0.85, 1): certified by it), the third above every threshold, ``rho`` times
  the largest one with ``rho`` uniform in [1, 1.5] and [1.5, 4] in turn (certified by none: the conservatism
  sample);
* ``worst-assumption`` / ``worst-ball``: the level-set minimiser (attitudes about one axis, the extreme pair at
  exactly 90 deg at scale 1) scaled to ``rho`` times ``T2-level`` / ``ball-level``, rest history;
* ``kinetic``: the same configuration at 50-90 % of its angles with velocities pushing the extreme pair apart,
  rest or constant-velocity history, scaled to ``rho`` times ``T2-level``;
* ``antipodal`` (trees): one edge turned by ``s pi`` (``W(0) = rho 2 k_P``), possibly pushed towards 180 deg;
  ``s = 1`` (rho = 1) is the antipodal equilibrium.

The structured starts (:data:`TREE_STARTS`, :data:`GRAPH_STARTS`) use ``rho`` on both sides of their
threshold (up to 2x), so a threshold too large by 2x certifies starts that break its guarantee at every budget
level. Each run's outcome: the least margin of every guarantee over the samples
(``analysis.certificates.guarantee_margins``, every :data:`SAMPLE_DT`), and ``analysis.theorem2.sync_report``
over the final 10 s.

The examples that draw groups and simulate them are in tests/test_certificate_claims.py (doctests build no
evidence).
"""

from __future__ import annotations

from collections.abc import Callable, Collection, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from ...analysis import certificates as ac
from ...analysis.functional import history_from_description
from ...analysis.theorem2 import sync_report
from ...core import so3
from ...core.network import Network, network_from, random_connected
from ...core.system import PAPER_K_P, System, paper_system
from ...errors import ConfigError
from ...sim.presets import preset
from ...sim.simulate import Trajectory, simulate
from ..budget import Budget
from .base import EvidenceKind
from .functional import stiffness_rates

__all__ = ["SIZES", "FAMILIES", "SPACE", "SAMPLE_DT", "HISTORY_CYCLE", "RANDOM_AIMS", "TREE_STARTS", "GRAPH_STARTS",
           "PAPER_GRAPHS", "Sizes", "Aim", "CertGroup", "GuaranteeMargin", "RunRecord", "LateRun", "BoundTally",
           "FamilyTally", "CertificateRuns", "PaperBoundsRow", "PaperBounds", "draw_groups", "simulate_group",
           "evaluate_run", "rerun_late", "resolved_late", "bound_tallies", "family_tallies", "case_from_run",
           "group_from_case", "rerun_case", "compute_certificate_runs", "compute_paper_bounds", "KINDS"]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class Sizes:
    """The size of ``certificate_runs`` at one budget level: ``groups`` (at least; more when the budget asks
    for more runs) of ``runs`` each, simulated over ``t_end`` seconds."""

    groups: int
    runs: int
    t_end: float


#: the sizes per budget level (N = groups x runs)
SIZES = {"quick": Sizes(groups=5, runs=8, t_end=60.0), "default": Sizes(groups=18, runs=20, t_end=60.0),
         "thorough": Sizes(groups=170, runs=20, t_end=60.0)}
RHO_CERTIFIED = (0.85, 1.0)
FAMILIES = ("paper-tree", "random-tree", "ring", "cyclic", "dense")
SAMPLE_DT = 0.05
STEPS_PER_DELAY = 20
RATE_DT = 0.5
#: the re-run of a certified run that fails at first is this many times the horizon
LATE_HORIZON = 4.0
#: the histories of the random starts, by the run's index in its group, in turn (``rest0``: rest, w(0) = 0)
HISTORY_CYCLE = ("rest0", "rest", "constant-velocity", "axis-profile")
SPACE = ("graph families " + ", ".join(FAMILIES) + "; delay 0.5 or 1 s; k_P in [2, 25], k_v log-uniform in "
         "[0.3, 10], P_i SPD (eigenvalues 0.3-6), K_D,i = T k_P |N_i| I + PSD (60%) or K_D,i = f T k_P |N_i| I, "
         "P_i = (1 - f) T k_P |N_i| I + SPD (40%), inertias SPD (eigenvalues 3-30, made heavier where dt would "
         "exceed the RK4 limit); paper-tree groups run the paper's gains and bodies on half their runs; starts "
         "random / worst-assumption / worst-ball / kinetic / antipodal scaled to rho x threshold (see the "
         "evidence module); dt = T/20, samples every 0.05 s, horizon 60 s (4x for a certified run not yet "
         "synchronized)")


@dataclass(frozen=True)
class Aim:
    """Where a random start's W(0) is put: ``rho`` (uniform in ``rho``) times the threshold of a random
    applicable bound (``below_a_bound``: certified by it), or times the largest threshold (certified by none)."""

    below_a_bound: bool
    rho: tuple[float, float]


#: the random starts of a group aim, in turn (by their index among the group's random starts): just below a
#: bound's threshold twice, then above every threshold with rho in [1, 1.5]; twice below, then rho in [1.5, 4]
RANDOM_AIMS = (Aim(True, RHO_CERTIFIED), Aim(True, RHO_CERTIFIED), Aim(False, (1.0, 1.5)),
               Aim(True, RHO_CERTIFIED), Aim(True, RHO_CERTIFIED), Aim(False, (1.5, 4.0)))
#: (start kind, rho) of the structured runs of a tree group, the ones beyond their threshold first (they break
#: a 2x threshold at every level); quick runs the first four, default six, thorough all
TREE_STARTS = (("worst-assumption", 1.5), ("antipodal", 1.0), ("worst-ball", 1.5), ("kinetic", 1.6),
               ("antipodal", 0.97), ("worst-assumption", 0.95), ("kinetic", 0.95), ("worst-ball", 0.95))
#: the same for a group on a graph with cycles
GRAPH_STARTS = (("worst-assumption", 1.5), ("worst-ball", 1.5), ("kinetic", 1.6), ("worst-assumption", 0.95),
                ("kinetic", 0.95), ("worst-ball", 0.95))
#: graphs of the thresholds-and-cones table, at the paper's bodies and gains (k_v 5, k_P 20, P 5 I, T 1,
#: K_D,i = T k_P |N_i| I)
PAPER_GRAPHS = ("paper-tree", "ring:5", "ring:6", "ring:7", "ring:8", "complete:4", "wheel:6")

#: a start: attitudes (n, 3, 3), velocities (n, 3) and the history's description
Start = tuple[FloatArray, FloatArray, dict]


def _spd(rng: np.random.Generator, lo: float, hi: float) -> FloatArray:
    Q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return (Q * rng.uniform(lo, hi, 3)) @ Q.T


def _network(rng: np.random.Generator, family: str) -> Network:
    if family == "paper-tree":
        return network_from("paper-tree")
    if family == "random-tree":
        n = int(rng.integers(3, 8))
        return Network(n=n, edges=np.array(random_connected(n, 0, rng)), name=f"random tree n={n}")
    if family == "ring":
        return network_from(f"ring:{int(rng.integers(3, 9))}")
    if family == "cyclic":
        n, c = int(rng.integers(4, 8)), int(rng.integers(1, 3))
        return Network(n=n, edges=np.array(random_connected(n, c, rng)), name=f"random n={n} cycles={c}")
    return network_from(str(rng.choice(["complete:4", "complete:5", "wheel:5", "wheel:6"])))


def _system(rng: np.random.Generator, net: Network, delay: float, dt: float, paper: bool) -> System:
    if paper:
        return paper_system(net, delay=delay)
    k_P = float(rng.uniform(2.0, 25.0))
    k_v = float(np.exp(rng.uniform(np.log(0.3), np.log(10.0))))
    c = delay * k_P * net.degrees.astype(float)
    if rng.uniform() < 0.6:
        P = [_spd(rng, 0.3, 6.0) for _ in range(net.n)]
        K_D = [ci * np.eye(3) + rng.uniform() * _spd(rng, 0.0, ci) for ci in c]
    else:
        f = rng.uniform(0.0, 0.9)
        K_D = [f * ci * np.eye(3) for ci in c]
        P = [(1.0 - f) * ci * np.eye(3) + _spd(rng, 0.3, 6.0) for ci in c]
    inertia = np.stack([_spd(rng, 3.0, 30.0) for _ in range(net.n)])
    sysm = System.build(net, inertia=inertia, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    lam_d, lam_s = stiffness_rates(sysm)
    scale = max(1.0, lam_d * dt / RATE_DT, (lam_s * dt / RATE_DT) ** 2)
    return sysm if scale == 1.0 else System.build(net, inertia=scale * inertia, k_v=k_v, k_P=k_P, P=P, K_D=K_D,
                                                  delay=delay)


def _scaled(build: Callable[[float], Start], target: float, s_max: float, W_of: Callable[[Start], float]) -> Start:
    """The start ``build(s)`` at the smallest ``s`` in [0, s_max] where ``W_of(start) = target`` (a scan, then
    Brent's method in the first bracket); the largest scale when the target is out of reach."""
    from scipy.optimize import brentq

    grid = np.linspace(0.0, s_max, 17)
    vals = np.array([W_of(build(s)) for s in grid])
    above = np.flatnonzero(vals >= target)
    if above.size == 0:
        return build(s_max)
    k = int(above[0])
    if k == 0:
        return build(0.0)
    s = brentq(lambda x: W_of(build(x)) - target, grid[k - 1], grid[k], xtol=1e-13 * s_max, rtol=1e-13)
    return build(s)


def _random_start(rng: np.random.Generator, system: System, hist_kind: str) -> tuple[Callable[[float], Start], float]:
    n = system.n
    Rc = so3.random_rotations(rng)
    v = rng.normal(size=(n, 3))
    v -= v.mean(axis=0)
    gamma = 0.0 if hist_kind == "rest0" else float(np.exp(rng.uniform(np.log(0.05), np.log(1.0))))
    u = rng.normal(size=(n, 3))
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    a_, b_ = rng.normal(size=n), 2.0 * rng.normal(size=n)
    k = int(rng.integers(1, 3))
    vmax = float(np.max(np.linalg.norm(v, axis=-1))) + 1e-12

    def build(s: float) -> Start:
        R0 = Rc @ so3.exp(s * v)
        if hist_kind == "axis-profile":
            alpha, beta = s * gamma * a_, s * gamma * b_
            desc = {"type": "axis-profile", "axes": axes.tolist(), "alpha": alpha.tolist(), "beta": beta.tolist(),
                    "k": k}
            return R0, alpha[:, None] * axes, desc
        w0 = s * gamma * u
        return R0, w0, {"type": "rest" if hist_kind in ("rest0", "rest") else "constant-velocity"}

    return build, np.pi / vmax


def _axis_start(rng: np.random.Generator, p: FloatArray | None, *, push: float = 0.0, frac: float = 1.0,
                history: str = "rest") -> Callable[[float], Start]:
    """Attitudes ``R_c exp(frac s p_v S(a))`` about one random axis, velocities ``s push (p_v - mean p) a``."""
    if p is None:
        raise ConfigError("the level-set minimiser is needed for an axis start (solve the level-set program)")
    Rc = so3.random_rotations(rng)
    a = rng.normal(size=3)
    a /= np.linalg.norm(a)
    q = p - p.mean()

    def build(s: float) -> Start:
        R0 = Rc @ so3.exp((frac * s * p)[:, None] * a)
        return R0, (s * push * q)[:, None] * a, {"type": history}

    return build


def _antipodal_start(rng: np.random.Generator, net: Network, *, push: float,
                     exact: bool = False) -> Callable[[float], Start]:
    """One edge turned by ``s pi`` (the side of one end rotated about one axis), pushed by ``push``. ``exact``:
    the antipodal equilibrium itself in exact arithmetic (identity on one side, ``diag(-1, -1, 1)`` on the
    other, w = 0): every torque is exactly 0, so the run stays there (W(0) = 2 k_P exactly)."""
    import networkx as nx

    e = int(rng.integers(net.n_edges))
    u, w = (int(x) for x in net.edges[e])
    g = net.to_networkx()
    g.remove_edge(u, w)
    side = np.zeros(net.n)
    side[list(nx.node_connected_component(g, w))] = 1.0
    if exact:
        R0 = np.where(side[:, None, None] > 0, np.diag([-1.0, -1.0, 1.0]), np.eye(3))
        return lambda _s: (R0, np.zeros((net.n, 3)), {"type": "rest"})
    return _axis_start(rng, np.pi * side, push=push)


@dataclass(frozen=True, eq=False)
class CertGroup:
    """One batched simulate call: a network, a delay, B runs (systems, starts, histories as descriptions).

    ``targets``: per run, the bound its W(0) was aimed at (``"none"``: above every threshold) and ``rho``;
    ``paper``: whether run b uses the paper's system.
    """

    family: str
    network: Network
    delay: float
    dt: float
    t_end: float
    systems: tuple[System, ...]
    R0: FloatArray
    w0: FloatArray
    histories: tuple[dict, ...]
    starts: tuple[str, ...]
    targets: tuple[tuple[str, float | None], ...]
    paper: tuple[bool, ...]
    bounds: ac.GraphBounds

    @property
    def B(self) -> int:
        return len(self.systems)


@dataclass(frozen=True)
class _Run:
    system: System
    start: Start
    kind: str
    target: str
    rho: float | None
    paper: bool


def _structured_run(rng: np.random.Generator, net: Network, gb: ac.GraphBounds, kind: str, rho: float,
                    thresholds: Mapping[str, float], W_of: Callable[[Start], float]) -> tuple[Start, str, float]:
    """A structured start of ``kind`` at ``rho`` (drawn just below it unless 1) times its bound's threshold."""
    rho = rho * float(rng.uniform(0.98, 1.0)) if rho != 1.0 else 1.0
    if kind == "antipodal":
        build = _antipodal_start(rng, net, push=float(rng.uniform(0.0, 0.3)), exact=rho == 1.0)
        target = "T1-tree"
        start = build(1.0) if rho == 1.0 else _scaled(build, rho * thresholds[target], 1.0, W_of)
    elif kind == "worst-ball":
        target = "ball-level"
        start = _scaled(_axis_start(rng, gb.p_B), rho * thresholds[target], 2.0, W_of)
    elif kind == "kinetic":
        target = "T2-level"
        build = _axis_start(rng, gb.p_A, push=1.0, frac=float(rng.uniform(0.5, 0.9)),
                            history=str(rng.choice(["rest", "constant-velocity"])))
        start = _scaled(build, rho * thresholds[target], 4.0, W_of)
    else:
        target = "T2-level"
        start = _scaled(_axis_start(rng, gb.p_A), rho * thresholds[target], 2.0, W_of)
    return start, target, rho


def draw_groups(budget: Budget) -> list[CertGroup]:
    """The seeded groups of the sampled space (module docstring); the paper's own initial condition is run 0
    of the first (paper-tree) group.

    Parameters
    ----------
    budget : Budget
        its level fixes the groups and runs per group (:data:`SIZES`; more groups if ``budget.samples``
        asks for more runs), its seed every draw.

    Returns
    -------
    list of CertGroup
    """
    size = budget.pick(SIZES)
    B = size.runs
    n_groups = max(size.groups, -(-budget.samples // B))
    rng = budget.rng("certificate_runs")
    out = []
    for gi in range(n_groups):
        family = FAMILIES[gi % len(FAMILIES)]
        net = _network(rng, family)
        delay = 1.0 if family == "paper-tree" else float(rng.choice([0.5, 1.0]))
        dt = delay / STEPS_PER_DELAY
        gb = ac.graph_bounds(net)
        structured = TREE_STARTS if family in ("paper-tree", "random-tree") else GRAPH_STARTS
        n_struct = min(len(structured), max(4, B // 3))
        first = 1 if gi == 0 else 0                    # run 0 of group 0 is the paper's own initial condition
        runs: list[_Run] = []
        for b in range(B):
            paper = family == "paper-tree" and b % 2 == 0   # the paper's gains and bodies on the even runs
            system = _system(rng, net, delay, dt, paper)
            thresholds = {c.name: c.threshold for c in ac.bound_thresholds(system, gb)
                          if c.applies and c.threshold is not None}
            best = max(thresholds.values())

            def W_of(start: Start, system: System = system) -> float:   # starts are rotations by construction
                return ac.initial_W(system, *start, assume_valid=True).W0

            if b < first:
                sc = preset("paper-sim2")
                runs.append(_Run(system, (sc.R0, sc.w0, {"type": "rest"}), "paper", "T1-tree", None, paper))
                continue
            if b - first < n_struct:
                kind, rho = structured[b - first]
                start, target, rho = _structured_run(rng, net, gb, kind, rho, thresholds, W_of)
                runs.append(_Run(system, start, kind, target, rho, paper))
                continue
            build, s_max = _random_start(rng, system, HISTORY_CYCLE[b % len(HISTORY_CYCLE)])
            aim = RANDOM_AIMS[(b - n_struct - first) % len(RANDOM_AIMS)]
            if aim.below_a_bound:
                target = str(rng.choice(sorted(thresholds)))
                rho = float(rng.uniform(*aim.rho))
                goal = rho * thresholds[target]
            else:
                target, rho = "none", float(rng.uniform(*aim.rho))
                goal = rho * best
            runs.append(_Run(system, _scaled(build, goal, s_max, W_of), "random", target, rho, paper))
        out.append(CertGroup(family=family, network=net, delay=delay, dt=dt, t_end=size.t_end,
                             systems=tuple(r.system for r in runs), R0=np.stack([r.start[0] for r in runs]),
                             w0=np.stack([r.start[1] for r in runs]), histories=tuple(r.start[2] for r in runs),
                             starts=tuple(r.kind for r in runs), targets=tuple((r.target, r.rho) for r in runs),
                             paper=tuple(r.paper for r in runs), bounds=gb))
    return out


def simulate_group(group: CertGroup, *, factor: int = 1, runs: Collection[int] | None = None,
                   t_end: float | None = None) -> Trajectory:
    """One batched simulate call for the group's runs (``runs``: indices, default all) at ``dt / factor``.

    Parameters
    ----------
    group : CertGroup
    factor : int
        the step is ``group.dt / factor``.
    runs : sequence of int, optional
    t_end : float, optional
        the horizon (default the group's).

    Returns
    -------
    Trajectory
        batched, sampled every :data:`SAMPLE_DT`.
    """
    idx = list(range(group.B)) if runs is None else list(runs)
    hist = [history_from_description(group.histories[b], group.R0[b], group.w0[b], group.delay) for b in idx]
    # every SAMPLE_DT when that is a multiple of the group's dt (every group drawn here); else every dt
    # (a scenario report's group keeps the scenario's own step)
    ratio = SAMPLE_DT / group.dt
    sample_dt = SAMPLE_DT if abs(ratio - round(ratio)) <= 1e-9 * max(1.0, ratio) and ratio >= 1 else group.dt
    return simulate([group.systems[b] for b in idx], group.R0[idx], group.w0[idx], history=hist,
                    dt=group.dt / factor, t_end=group.t_end if t_end is None else t_end, sample_dt=sample_dt)


@dataclass(frozen=True)
class GuaranteeMargin:
    """A guarantee's least margin [deg] over a run's samples (positive: it held at every sample) and when."""

    key: str
    min_deg: float
    t: float


@dataclass(frozen=True)
class RunRecord:
    """One run: W(0), every a-priori bound's verdict (``bounds``, in :data:`BOUND_NAMES` order), every
    guarantee's least margin along the run (``margins``: the guarantees of the bounds, and always Theorem 2's
    ``assumption``), and the synchronization verdict (``analysis.theorem2.sync_report``).

    ``b``: the run's index in its group, ``group``: the group's index; ``index``: the run's index in a
    scenario's runs (None here). ``target``/``rho``: the bound its W(0) was aimed at and the factor.

    The mapping view (``record["W0"]``, ``{**record}``) is kept for the scenario modules
    (``ledger/evidence/scenario.py`` builds its rows as ``{"group": ..., "index": ..., **evaluate_run(...)}``,
    ``ledger/sections/scenario.py`` reads ``row["index"]``, ``row["certified"]`` and ``row["W0"]``) until they
    read fields.
    """

    family: str
    network: str
    n: int
    b: int
    start: str
    history: str
    target: str
    rho: float | None
    paper_system: bool
    k_P: float
    W0: float
    W0_error: float
    rule: str
    bounds: tuple[ac.BoundResult, ...]
    certified: bool
    margins: tuple[GuaranteeMargin, ...]
    status: str
    synchronized: bool
    state: str
    final_angle_deg: float | None
    group: int = 0
    index: int | None = None

    def bound(self, name: str) -> ac.BoundResult:
        """The verdict of the a-priori bound ``name``."""
        for r in self.bounds:
            if r.name == name:
                return r
        raise KeyError(name)

    def margin_deg(self, key: str) -> float:
        """The least margin [deg] of the guarantee ``key`` (``"assumption"``, ``"edges"``, ``"ball@r"``)."""
        for m in self.margins:
            if m.key == key:
                return m.min_deg
        raise KeyError(key)

    def bound_margin_deg(self, name: str) -> float:
        """The least margin [deg] of the guarantee of the bound ``name``."""
        return self.margin_deg(self.bound(name).key)

    def certified_by(self, name: str, factor: float = 1.0) -> bool:
        """Whether the bound ``name`` certifies the run with its threshold times ``factor`` (1: the bound's own
        verdict; else the W rule strictly and ``W0 + W0_error < factor x threshold``: the mutants)."""
        r = self.bound(name)
        if factor == 1.0:
            return r.certified
        return self.rule == "strict" and r.threshold is not None and self.W0 + self.W0_error < factor * r.threshold

    def failure(self, name: str) -> str | None:
        """How the run fails the bound ``name`` (whether or not it certifies it): ``"guarantee"`` (its guarantee
        broke at a sample), ``"sync"`` (kept, but not synchronized by the horizon), or None."""
        return "guarantee" if self.bound_margin_deg(name) <= 0 else None if self.synchronized else "sync"



def evaluate_run(group: CertGroup, b: int, traj: Trajectory, k: int, *, group_index: int = 0) -> RunRecord:
    """One run's record: W(0) and its terms, every bound's verdict, every guarantee's least margin [deg] over the
    samples (``k``: the run's index in ``traj``) and the synchronization verdict.

    Parameters
    ----------
    group : CertGroup
    b : int
        the run's index in the group.
    traj : Trajectory
        a batched trajectory holding the run.
    k : int
        the run's index in ``traj``.
    group_index : int
        the group's index (the record's ``group``).

    Returns
    -------
    RunRecord
    """
    system = group.systems[b]
    cert = ac.certify(system, group.R0[b], group.w0[b], group.histories[b], bounds=group.bounds)
    R, w, status = traj.R[k], traj.w[k], str(traj.status[k])
    finite = np.all(np.isfinite(R.reshape(R.shape[0], -1)), axis=-1)
    t = traj.t[finite]
    margins: dict[str, GuaranteeMargin] = {}
    wanted = [(e.key, e.guarantee, e.root) for e in cert.entries] + [("assumption", "assumption", None)]
    for key, guarantee, root in wanted:
        if key not in margins:
            m = ac.guarantee_margins(R[finite], group.network, guarantee, None if root is None else root - 1)
            margins[key] = GuaranteeMargin(key=key, min_deg=float(np.degrees(m.min())), t=float(t[int(np.argmin(m))]))
    syn = sync_report(traj.t, R, w, group.network, status=status)
    target, rho = group.targets[b]
    return RunRecord(family=group.family, network=group.network.name, n=group.network.n, b=b, start=group.starts[b],
                     history=str(group.histories[b]["type"]), target=target, rho=rho,
                     paper_system=bool(group.paper[b]), k_P=system.gains.k_P, W0=cert.W.W0, W0_error=cert.W.error,
                     rule=cert.rule.status, bounds=cert.entries, certified=cert.certified,
                     margins=tuple(margins.values()), status=status, synchronized=bool(syn["synchronized"]),
                     state=str(syn["state"]), final_angle_deg=syn["max_edge_angle_deg"], group=group_index)


def rerun_late(groups: tuple[CertGroup, ...], rows: tuple[RunRecord, ...], idxs: Collection[int]
               ) -> dict[int, RunRecord]:
    """The runs ``idxs`` (indices into ``rows``) once more over :data:`LATE_HORIZON` times the horizon at the same
    step, batched per group: a certified run that failed only by synchronizing slowly resolves here."""
    by_group: dict[int, list[int]] = {}
    for i in idxs:
        by_group.setdefault(rows[i].group, []).append(i)
    out: dict[int, RunRecord] = {}
    for gi, members in by_group.items():
        g = groups[gi]
        traj = simulate_group(g, runs=[rows[i].b for i in members], t_end=LATE_HORIZON * g.t_end)
        for k, i in enumerate(members):
            out[i] = evaluate_run(g, rows[i].b, traj, k, group_index=gi)
    return out


def resolved_late(late: RunRecord, names: Collection[str]) -> bool:
    """Whether the late re-run resolves a run's failures of the bounds ``names``: it synchronized and kept each of
    their guarantees over the longer horizon."""
    return late.synchronized and all(late.bound_margin_deg(n) > 0 for n in names)


@dataclass(frozen=True)
class LateRun:
    """A run re-run over :data:`LATE_HORIZON` times the horizon (``run``: its index in the rows); ``resolved``:
    the re-run synchronized and kept the guarantee of every bound that certified it."""

    run: int
    record: RunRecord
    resolved: bool


@dataclass(frozen=True)
class BoundTally:
    """The runs one a-priori bound certifies (at its threshold times a factor): how many, how many kept its
    guarantee at every sample and synchronized (``synchronized_after_4x`` of them only on a longer re-run), the
    least guarantee margin [deg] and the largest ``W(0)/threshold``."""

    name: str
    certified: int
    kept: int
    synchronized: int
    synchronized_after_4x: int
    worst_margin_deg: float | None
    largest_rho: float | None

    def as_json(self) -> dict:
        return {"certified": self.certified, "kept": self.kept, "synchronized": self.synchronized,
                "synchronized_after_4x": self.synchronized_after_4x, "worst_margin_deg": self.worst_margin_deg,
                "largest_rho": self.largest_rho}


def bound_tallies(rows: tuple[RunRecord, ...], *, factors: Mapping[str, float] | None = None,
                  resolved: Collection[int] = ()) -> tuple[BoundTally, ...]:
    """Per a-priori bound (:data:`BOUND_NAMES` order), the runs it certifies with its threshold times
    ``factors[name]`` (default 1); a run of ``resolved`` (indices) counts as synchronized though it was not by
    the horizon."""
    out = []
    for name in ac.BOUND_NAMES:
        f = 1.0 if factors is None else factors.get(name, 1.0)
        mine = [(i, r) for i, r in enumerate(rows) if r.certified_by(name, f)]
        margins = [r.bound_margin_deg(name) for _, r in mine]
        thresholds = [r.bound(name).threshold for _, r in mine]
        rhos = [r.W0 / thr for (_, r), thr in zip(mine, thresholds, strict=True) if thr is not None]
        out.append(BoundTally(name=name, certified=len(mine), kept=sum(m > 0 for m in margins),
                              synchronized=sum(r.synchronized or i in resolved for i, r in mine),
                              synchronized_after_4x=sum(not r.synchronized and i in resolved for i, r in mine),
                              worst_margin_deg=min(margins, default=None), largest_rho=max(rhos, default=None)))
    return tuple(out)


@dataclass(frozen=True)
class FamilyTally:
    """One graph family's runs: how many, how many certified (and synchronized by the horizon), and the random
    starts certified by no bound (W(0) in 1-4x the largest threshold): how many kept Theorem 2's assumption at
    every sample and how many synchronized."""

    family: str
    runs: int
    certified: int
    certified_synchronized: int
    uncertified: int
    kept_assumption: int
    synchronized: int

    @property
    def fraction_kept(self) -> float | None:
        return self.kept_assumption / self.uncertified if self.uncertified else None

    @property
    def fraction_synchronized(self) -> float | None:
        return self.synchronized / self.uncertified if self.uncertified else None


def family_tallies(rows: tuple[RunRecord, ...], *, synchronized: Callable[[RunRecord], bool] | None = None
                   ) -> tuple[FamilyTally, ...]:
    """:class:`FamilyTally` per family with runs (:data:`FAMILIES` order first); ``synchronized`` replaces the
    runs' own verdict (the conservatism mutant)."""
    sync = (lambda r: r.synchronized) if synchronized is None else synchronized
    names = list(FAMILIES) + sorted({r.family for r in rows} - set(FAMILIES))
    out = []
    for fam in names:
        rs = [r for r in rows if r.family == fam]
        if not rs:
            continue
        cert = [r for r in rs if r.certified]
        unc = [r for r in rs if r.start == "random" and r.target == "none" and not r.certified]
        out.append(FamilyTally(family=fam, runs=len(rs), certified=len(cert),
                               certified_synchronized=sum(sync(r) for r in cert), uncertified=len(unc),
                               kept_assumption=sum(r.margin_deg("assumption") > 0 for r in unc),
                               synchronized=sum(sync(r) for r in unc)))
    return tuple(out)


def case_from_run(group: CertGroup, b: int, *, claim: str, certificate: str, factor: float = 1.0) -> dict:
    """A replayable case (plain data) for run ``b`` of ``group``.

    Parameters
    ----------
    group : CertGroup
    b : int
    claim, certificate : str
        the claim and the a-priori bound the case is about (the case's key ``certificate``).
    factor : float
        the threshold factor it was judged with (2 for the mutant).

    Returns
    -------
    dict
        ``kind: "certificate-case"`` with the network, bodies, gains, delay, start, history, dt and horizon.
    """
    s = group.systems[b]
    return {"kind": "certificate-case", "claim": claim, "certificate": certificate, "threshold_factor": factor,
            "family": group.family, "network": {"n": group.network.n, "edges": group.network.edge_labels(),
                                                "name": group.network.name},
            "inertia": s.inertia.tolist(), "k_v": s.gains.k_v, "k_P": s.gains.k_P, "P": s.gains.P.tolist(),
            "K_D": s.gains.K_D.tolist(), "delay": s.delay, "R0": group.R0[b].tolist(), "w0": group.w0[b].tolist(),
            "history": group.histories[b], "start": group.starts[b], "dt": group.dt, "t_end": group.t_end}


def group_from_case(case: Mapping[str, Any]) -> CertGroup:
    """The one-run group of a saved case (validated: bad fields raise ConfigError).

    Parameters
    ----------
    case : dict
        from :func:`case_from_run`.

    Returns
    -------
    CertGroup
    """
    try:
        net = network_from(case["network"]["edges"], n=int(case["network"]["n"]))
        system = System.build(net, inertia=case["inertia"], k_v=case["k_v"], k_P=case["k_P"], P=case["P"],
                              K_D=case["K_D"], delay=case["delay"])
        R0 = so3.validate_rotations(np.asarray(case["R0"], dtype=float)[None], "R0", atol=1e-9)
        w0 = so3.validate_vectors(np.asarray(case["w0"], dtype=float)[None], "w0")
        hist, dt, t_end = case["history"], float(case["dt"]), float(case["t_end"])
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"certificate case is missing or has a malformed field: {exc}") from None
    return CertGroup(family=case.get("family", ""), network=net, delay=system.delay, dt=dt, t_end=t_end,
                     systems=(system,), R0=R0, w0=w0, histories=(hist,), starts=(case.get("start", ""),),
                     targets=((case.get("certificate", ""), None),), paper=(False,), bounds=ac.graph_bounds(net))


def rerun_case(case: Mapping[str, Any], *, factors: tuple[int, ...] = (1, 2, 4),
               horizon: float = 1.0) -> tuple[RunRecord, ...]:
    """Re-run a case at ``dt / f`` for each f of ``factors`` (horizon ``t_end * horizon``) and evaluate it each
    time.

    Parameters
    ----------
    case : dict
    factors : tuple of int
    horizon : float
        the horizon's multiple.

    Returns
    -------
    tuple of RunRecord
        one per factor, in order.
    """
    g = group_from_case(case)
    return tuple(evaluate_run(g, 0, simulate_group(g, factor=f, t_end=g.t_end * horizon), 0) for f in factors)


@dataclass(frozen=True, eq=False)
class CertificateRuns:
    """The groups and one :class:`RunRecord` per run, in group order; ``paper`` locates the paper's own initial
    condition ``(group, run)``; ``late``: the certified runs that failed at first, re-run over 4x the horizon.

    ``tallies`` (per a-priori bound), ``families`` (per graph family) and ``all_families`` (their sums) follow from
    the rows and the late re-runs (the numbers of the report's section). Rows given as mappings (a scenario's)
    become records.
    """

    groups: tuple[CertGroup, ...]
    rows: tuple[RunRecord, ...]
    paper: tuple[int, int]
    space: str
    late: tuple[LateRun, ...] = ()
    tallies: tuple[BoundTally, ...] = field(init=False, repr=False)
    families: tuple[FamilyTally, ...] = field(init=False, repr=False)
    all_families: FamilyTally = field(init=False, repr=False)

    def __post_init__(self) -> None:
        rows = tuple(self.rows)
        families = family_tallies(rows)
        object.__setattr__(self, "rows", rows)
        object.__setattr__(self, "tallies", bound_tallies(rows, resolved=self.late_resolved))
        object.__setattr__(self, "families", families)
        object.__setattr__(self, "all_families", FamilyTally(
            family="all", runs=len(rows), certified=sum(f.certified for f in families),
            certified_synchronized=sum(f.certified_synchronized for f in families),
            uncertified=sum(f.uncertified for f in families), kept_assumption=sum(f.kept_assumption for f in families),
            synchronized=sum(f.synchronized for f in families)))

    @property
    def N(self) -> int:
        return len(self.rows)

    @property
    def late_resolved(self) -> frozenset[int]:
        """The runs whose late re-run resolved them (synchronized, every guarantee kept)."""
        return frozenset(x.run for x in self.late if x.resolved)

    def late_record(self, run: int) -> RunRecord | None:
        """The late re-run of row ``run``, if it was made."""
        return next((x.record for x in self.late if x.run == run), None)

    @property
    def paper_run(self) -> RunRecord:
        """The paper's own initial condition."""
        g, b = self.paper
        return next(r for r in self.rows if r.group == g and r.b == b)


def compute_certificate_runs(budget: Budget, progress: Callable[[float], None]) -> CertificateRuns:
    """The evidence ``certificate_runs``: every group of :func:`draw_groups` simulated (one batched call each),
    every run evaluated (:func:`evaluate_run`), and every certified run that fails at first (a guarantee broken,
    or not synchronized by the horizon) re-run over 4x the horizon (:func:`rerun_late`).

    Parameters
    ----------
    budget : Budget
    progress : callable
        receives the completed fraction.

    Returns
    -------
    CertificateRuns
    """
    groups = tuple(draw_groups(budget))
    rows: list[RunRecord] = []
    for gi, g in enumerate(groups):
        traj = simulate_group(g)
        rows.extend(evaluate_run(g, b, traj, b, group_index=gi) for b in range(g.B))
        progress((gi + 1) / len(groups))
    records = tuple(rows)
    failing = {i: [o.name for o in r.bounds if o.certified and r.failure(o.name)] for i, r in enumerate(records)}
    failing = {i: names for i, names in failing.items() if names}
    late = rerun_late(groups, records, sorted(failing))
    return CertificateRuns(groups=groups, rows=records, paper=(0, 0), space=SPACE,
                           late=tuple(LateRun(run=i, record=late[i], resolved=resolved_late(late[i], failing[i]))
                                      for i in sorted(failing)))


@dataclass(frozen=True)
class PaperBoundsRow:
    """One graph at the paper's bodies and gains: its diameter and radius, every bound's threshold
    (:data:`BOUND_NAMES` order; None where it does not apply) and the largest certified cone at w = 0 with
    the bound that gives it."""

    graph: str
    diameter: int
    radius: int
    thresholds: tuple[float | None, ...]
    cone_deg: float | None
    cone_bound: str


@dataclass(frozen=True)
class PaperBounds:
    """The evidence ``paper_bounds``: one :class:`PaperBoundsRow` per graph of :data:`PAPER_GRAPHS`."""

    rows: tuple[PaperBoundsRow, ...]
    k_P: float
    names: tuple[str, ...] = ac.BOUND_NAMES

    def row(self, graph: str) -> PaperBoundsRow:
        return next(r for r in self.rows if r.graph == graph)


def compute_paper_bounds(budget: Budget,  # noqa: ARG001 (an evidence kind's signature; no size depends on it)
                         progress: Callable[[float], None]) -> PaperBounds:
    """The thresholds (absolute) and the largest certified cone (w = 0) per graph of :data:`PAPER_GRAPHS` at the
    paper's gains (closed forms and the level-set program: the same at every budget level).
    """
    rows = []
    for k, name in enumerate(PAPER_GRAPHS):
        net = network_from(name)
        system = paper_system(net)
        gb = ac.graph_bounds(net)
        thresholds = ac.bound_thresholds(system, gb)
        cone = ac.largest_certified_cone(system, w_max=0.0, bounds=gb, thresholds=thresholds)
        rows.append(PaperBoundsRow(graph=name, diameter=gb.diameter, radius=gb.radius,
                                   thresholds=tuple(c.threshold for c in thresholds), cone_deg=cone.alpha_deg,
                                   cone_bound=cone.bound))
        progress((k + 1) / len(PAPER_GRAPHS))
    return PaperBounds(rows=tuple(rows), k_P=PAPER_K_P)


KINDS = (EvidenceKind("certificate_runs", compute_certificate_runs,
                      title="runs started near every a-priori bound's threshold (soundness and conservatism)",
                      cost=4.0),
         EvidenceKind("paper_bounds", compute_paper_bounds,
                      title="the a-priori bounds' thresholds and the largest certified cone at the paper's gains",
                      cost=0.1))
