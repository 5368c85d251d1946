"""What to change (issue 23), each recommendation checked by recomputation on the changed system.

- :func:`sensitivity`: how far each of ``k_v``, ``k_P``, ``P``, ``K_D`` (each scaled by a factor, the others at
  the user's values) and the delay can move and keep synchronization locally stable: on a log grid of factors
  from ``1/SPAN`` to ``SPAN``, the first factor below and above 1 at which the spectral abscissa reaches 0,
  bisected (Brent) and then recomputed on the changed system just inside (stable) and just outside (unstable)
  the boundary (:class:`GainRange`). A grid: a stability island between two grid factors is not seen.
- :func:`link_recommendation`: on a graph where the random starts did not all synchronize, links are added
  one at a time (greedy: a link is kept when it raises the number of synchronized starts), at most
  :data:`MAX_LINKS` trials. Candidates are the non-edges; on a ring, the link that breaks every twisted state
  most comes first (the largest least residual of (24) at them on the new graph), then the shortest (ring
  distance on a cycle graph, else graph distance). A set works when synchronization stays locally stable,
  no twisted state of the old ring is an equilibrium of the new graph, and every start of the report, rerun
  on the changed system, synchronizes: the basin re-estimated on the same starts (:class:`LinkTrial`).
  Sampled, not a proof: no other unsynchronized equilibrium was found on these starts. ``K_D`` keeps the
  user's shape (``c |N_i| I`` follows the new degrees).
- :func:`kd_for_target`: the smallest K_D scale ``c`` (``K_D,i = c |N_i| I``, the other gains and the delay as
  given) that reaches ``[verify] target_decay`` (abscissa <= -target at the user's delay) or ``[verify]
  delay_margin`` (locally stable at every delay from the delay-margin scan's first, T/32, up to the wanted
  margin): ``c = 0`` first, then a geometric scan of :data:`TARGET_GRID` scales up to ``SPAN x max(c, T k_P, 1)``,
  the first scale that reaches it bisected to a relative 1e-4, and then recomputed on the changed system just above
  (reached) and just below (not reached); for the delay margin the recomputation above is the report's own
  :func:`~.scenario_margins.delay_margin` (``T* >= wanted``, or no crossing up to it). A scan: a scale below the
  first scanned one that reaches the target, inside an unstable gap, is not seen (:class:`KDTarget`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...analysis.stability import rightmost_roots, variant
from ...analysis.theorem2 import DEFAULT_CRITERIA, sync_report
from ...core import so3
from ...core.network import Network, network_from
from ...core.system import System
from ...sim.simulate import simulate
from .cyclic import wilson
from .scenario_equilibria import as_json

__all__ = ["SPAN", "GRID", "MAX_LINKS", "TARGET_GRID", "TARGET_DELAYS", "GainRange", "LinkTrial", "KDTarget",
           "sensitivity", "candidate_links", "twisted_residual", "link_recommendation", "kd_for_target"]

#: Factors scanned: geometric from 1/SPAN to SPAN, GRID points each side of 1.
SPAN = 100.0
GRID = 8
#: At most this many candidate links are tried (one at a time).
MAX_LINKS = 3
#: K_D scales scanned for a target (geometric, after c = 0), and delays checked per scale for a delay margin.
TARGET_GRID = 16
TARGET_DELAYS = 12
#: Relative step of the recomputation on either side of a target's scale.
TARGET_STEP = 1e-3


def _abscissa(system: System) -> float:
    return float(rightmost_roots(system, count=1).abscissa)


@dataclass(frozen=True)
class GainRange:
    """How far one gain (``name``, ``unit``, the user's ``value``) can be scaled and keep local stability: the
    factors ``low``/``high`` where stability is lost (None: stable over the whole scan, to ``1/SPAN`` or
    ``SPAN``), the values they give, and the recomputation at each boundary: the abscissa just inside (x 1.001
    toward 1) and just outside (``inside_*`` < 0 <= ``outside_*``), ``checked`` when both sides agree."""

    name: str
    unit: str
    value: float
    low: float | None
    high: float | None
    low_value: float | None
    high_value: float | None
    inside_low: float | None
    outside_low: float | None
    inside_high: float | None
    outside_high: float | None
    checked: bool

    def as_dict(self) -> dict:
        return as_json(self)


def _changed(system: System, name: str, f: float) -> System:
    g = system.gains
    if name == "K_D":
        return variant(system, K_D=f * g.K_D)
    if name == "delay":
        return variant(system, delay=f * system.delay)
    if name == "P":
        return system.with_gains(P=f * g.P)
    return system.with_gains(**{name: f * getattr(g, name)})


def _edge(system: System, name: str, factors: np.ndarray) -> tuple[float | None, float | None, float | None]:
    """The first factor along ``factors`` (moving away from 1) with abscissa >= 0, bisected; and the abscissae
    just inside and just outside it."""
    from scipy.optimize import brentq

    prev = 1.0
    for f in factors:
        if _abscissa(_changed(system, name, float(f))) >= 0:
            lo, hi = sorted((math.log(prev), math.log(float(f))))
            x = float(np.exp(brentq(lambda u: _abscissa(_changed(system, name, math.exp(u))), lo, hi, xtol=1e-9)))
            toward = 1.001 if x < 1 else 1 / 1.001
            return (x, _abscissa(_changed(system, name, x * toward)), _abscissa(_changed(system, name, x / toward)))
        prev = float(f)
    return None, None, None


def sensitivity(system: System, *, progress: Callable[[float], None] = lambda _f: None) -> tuple[GainRange, ...]:
    """One :class:`GainRange` per gain of ``system`` (``K_D`` only when it is not zero; ``P`` always SPD, so its
    factors stay positive), at a locally stable ``system`` (() otherwise)."""
    if _abscissa(system) >= 0:
        return ()
    g = system.gains
    names = [("k_v", "N m s/rad", g.k_v), ("k_P", "N m", g.k_P), ("P", "N m s/rad (per body, largest eigenvalue)",
                                                                     float(np.linalg.eigvalsh(g.P)[:, -1].max())),
             ("delay", "s", system.delay)]
    if float(np.abs(g.K_D).max()) > 0:
        kd = float(np.linalg.eigvalsh(g.K_D)[:, -1].max())
        names.insert(2, ("K_D", "N m s/rad (per body, largest eigenvalue)", kd))
    down = np.geomspace(1.0, 1.0 / SPAN, GRID + 1)[1:]
    up = np.geomspace(1.0, SPAN, GRID + 1)[1:]
    out = []
    for k, (name, unit, value) in enumerate(names):
        lo, in_lo, out_lo = _edge(system, name, down)
        hi, in_hi, out_hi = _edge(system, name, up)
        ok = all(a is None or a < 0 for a in (in_lo, in_hi)) and all(a is None or a >= 0 for a in (out_lo, out_hi))
        out.append(GainRange(name=name, unit=unit, value=value, low=lo, high=hi,
                             low_value=None if lo is None else lo * value,
                             high_value=None if hi is None else hi * value,
                             inside_low=in_lo, outside_low=out_lo, inside_high=in_hi, outside_high=out_hi, checked=ok))
        progress((k + 1) / len(names))
    return tuple(out)


def candidate_links(network: Network, order: list[int] | None) -> list[tuple[int, int]]:
    """Non-edges ``(i, j)`` (0-based, i < j), shortest first: the distance along the ring ``order`` on a cycle
    graph, else the graph distance; ties by labels."""
    n = network.n
    have = {tuple(sorted(e)) for e in (tuple(x - 1 for x in e) for e in network.edge_labels())}
    if order is not None:
        pos = {v: k for k, v in enumerate(order)}

        def dist(i: int, j: int) -> int:
            d = abs(pos[i] - pos[j])
            return min(d, n - d)
    else:
        import networkx as nx

        lengths = dict(nx.all_pairs_shortest_path_length(network.to_networkx()))

        def dist(i: int, j: int) -> int:
            return int(lengths[i][j])
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n) if (i, j) not in have]
    return sorted(pairs, key=lambda p: (dist(*p), p))


def twisted_residual(network: Network, R: np.ndarray) -> float:
    """``max_i |sum_{j in N_i} skew_vee(R_j^T R_i)|``: 0 at an equilibrium of (24)."""
    sum_R = network.neighbour_sum(R, axis=-3)
    M = np.einsum("nki,nkj->nij", sum_R, R)
    return float(np.linalg.norm(so3.skew_vee(M), axis=-1).max())


@dataclass(frozen=True)
class LinkTrial:
    """One trial: the ``links`` added to the user's graph (1-based pairs; each trial adds one more to the best
    set so far), whether synchronization stays locally stable (its abscissa), the residual of (24) on the new
    graph at each old twisted state (``q`` -> residual; none is an equilibrium when all are above 1e-6), and the
    starts rerun at ``t_end``: how many synchronized, with the Wilson 95% interval (the initial condition apart),
    and ``works`` when all hold."""

    links: tuple[tuple[int, int], ...]
    abscissa: float
    twisted_residuals: tuple[tuple[int, float], ...]
    starts: int
    synchronized: int
    initial_synchronized: bool
    wilson_lo: float | None
    wilson_hi: float | None
    t_end: float
    works: bool

    def as_dict(self) -> dict:
        return as_json(self)


def _with_links(system: System, links: list[tuple[int, int]], shape: str, c: float) -> System:
    edges = [tuple(e) for e in system.network.edge_labels()] + [(i + 1, j + 1) for i, j in links]
    net = network_from(edges, n=system.n)
    deg = net.degrees.astype(float)
    K_D = (c * deg)[:, None, None] * np.eye(3) if shape == "degree" else system.gains.K_D
    g = system.gains
    return System.build(net, inertia=system.inertia, k_v=g.k_v, k_P=g.k_P, P=g.P, K_D=K_D, delay=system.delay)


def link_recommendation(system: System, R0: np.ndarray, w0: np.ndarray, *, history: str, dt: float, t_end: float,
                        order: list[int] | None, twisted: dict[int, np.ndarray], K_D_degree_c: float | None,
                        progress: Callable[[float], None] = lambda _f: None) -> tuple[LinkTrial, ...]:
    """Add candidate links one at a time (greedy: a link that does not raise the number of synchronized starts
    is dropped again), up to :data:`MAX_LINKS` trials, stopping at the first set that works (see the module
    docstring). ``R0``, ``w0``: every run's start (run 0 the initial condition), shape ``(K + 1, n, 3, 3)``."""
    shape = "degree" if K_D_degree_c is not None else "per-body"
    c = K_D_degree_c or 0.0
    trials: list[LinkTrial] = []
    kept: list[tuple[int, int]] = []
    best = -1
    tried: set[tuple[int, int]] = set()
    for k in range(MAX_LINKS):
        cands = [p for p in candidate_links(_with_links(system, kept, shape, c).network, order) if p not in tried]
        if not cands:
            break
        if twisted:  # the link that breaks the twisted states most first: the largest least residual of (24)

            def breaks(link: tuple[int, int], kept: list[tuple[int, int]] = kept) -> float:
                net = _with_links(system, [*kept, link], shape, c).network
                return min(twisted_residual(net, R) for R in twisted.values())

            cands = sorted(cands, key=lambda p: -round(breaks(p), 9))
        link = cands[0]
        tried.add(link)
        s = _with_links(system, [*kept, link], shape, c)
        a = _abscissa(s)
        res = tuple((q, twisted_residual(s.network, R)) for q, R in sorted(twisted.items()))
        B = R0.shape[0]
        traj = simulate([s] * B, R0, w0, history=[history] * B, dt=dt, t_end=t_end, sample_dt=dt)
        sync = [bool(sync_report(traj.t, traj.R[b], traj.w[b], s.network, criteria=DEFAULT_CRITERIA,
                                 status=str(traj.status[b]))["synchronized"]) for b in range(B)]
        K = B - 1
        hits = sum(sync[1:])
        lo, hi = wilson(hits, K) if K else (None, None)
        works = a < 0 and all(r > 1e-6 for _, r in res) and all(sync)
        trials.append(LinkTrial(links=tuple((i + 1, j + 1) for i, j in [*kept, link]), abscissa=a,
                                twisted_residuals=res, starts=K, synchronized=hits, initial_synchronized=sync[0],
                                wilson_lo=lo, wilson_hi=hi, t_end=t_end, works=works))
        progress((k + 1) / MAX_LINKS)
        if works:
            break
        if hits > best:
            best, kept = hits, [*kept, link]
    return tuple(trials)


@dataclass(frozen=True)
class KDTarget:
    """The smallest K_D scale ``c`` (``K_D,i = c |N_i| I``) reaching one ``target`` (``"decay"``: the decay rate
    ``wanted`` [1/s] at the user's delay; ``"delay_margin"``: locally stable up to the delay ``wanted`` [s]), the
    user's own ``c`` (None unless their K_D has that shape) and whether it reaches it, ``status`` (``"reached"``,
    ``"reached at c = 0"``, ``"not reached"`` up to ``searched_up_to``), and the recomputation on the changed system:
    ``above`` (at ``c (1 + 1e-3)``: the decay rate, or the delay margin T* [s], None = no crossing up to
    ``margin_searched_up_to``) and ``below`` (at ``c (1 - 1e-3)``: the decay rate, or the smallest scanned delay
    [s] that is not locally stable), ``checked`` when above reaches and below does not; ``best_scanned`` the
    largest decay rate [1/s] over the scanned scales (``"decay"`` only: how close K_D alone gets)."""

    target: str
    wanted: float
    unit: str
    yours: float | None
    yours_reach: bool | None
    status: str
    c: float | None
    searched_up_to: float
    above: float | None
    below: float | None
    margin_searched_up_to: float | None
    checked: bool
    best_scanned: float | None = None

    def as_dict(self) -> dict:
        return as_json(self)


def _scaled(system: System, c: float) -> System:
    deg = system.network.degrees.astype(float)
    return variant(system, K_D=(c * deg)[:, None, None] * np.eye(3))


def _first_unstable_delay(system: System, wanted: float) -> float | None:
    """The first delay of a geometric scan from ``T/32`` to ``wanted`` at which ``system`` is not locally stable
    (None: stable at every scanned delay)."""
    for d in np.geomspace(system.delay / 32.0, wanted, TARGET_DELAYS):
        if _abscissa(variant(system, delay=float(d))) >= 0:
            return float(d)
    return None


def kd_for_target(system: System, target: str, wanted: float, *, yours: float | None,
                  progress: Callable[[float], None] = lambda _f: None) -> KDTarget:
    """The :class:`KDTarget` of ``target`` (``"decay"`` or ``"delay_margin"``) at ``wanted`` (see the module
    docstring); ``yours``: the user's K_D scale when ``K_D,i = c |N_i| I``, else None."""
    from .scenario_margins import DELAY_GRID, delay_margin

    decays: list[float] = []
    if target == "decay":
        def reach(c: float) -> bool:
            decays.append(-_abscissa(_scaled(system, c)))
            return decays[-1] >= wanted
        unit = "1/s"
    elif target == "delay_margin":
        def reach(c: float) -> bool:
            return _first_unstable_delay(_scaled(system, c), wanted) is None
        unit = "s"
    else:
        raise ValueError(f"target must be 'decay' or 'delay_margin', got {target!r}")
    ref = max(yours or 0.0, system.delay * system.gains.k_P, 1.0)
    scales = [0.0, *np.geomspace(ref / SPAN, ref * SPAN, TARGET_GRID).tolist()]
    top = scales[-1]
    base = dict(target=target, wanted=float(wanted), unit=unit, yours=yours,
                yours_reach=None if yours is None else reach(yours), searched_up_to=top)
    prev = None
    found = None
    for k, c in enumerate(scales):
        progress(0.7 * (k + 1) / len(scales))
        if reach(c):
            found = c
            break
        prev = c
    if found is None:
        return KDTarget(**base, status="not reached", c=None, above=None, below=None, margin_searched_up_to=None,
                        checked=False, best_scanned=max(decays) if decays else None)
    if prev is None:  # c = 0 reaches it: nothing smaller to bisect
        c = 0.0
        status = "reached at c = 0"
    else:
        lo, hi = prev, found  # reach(lo) is False, reach(hi) True: bisect on the predicate to a relative 1e-4
        while hi - lo > 1e-4 * hi:
            mid = 0.5 * (lo + hi)
            lo, hi = (lo, mid) if reach(mid) else (mid, hi)
        c = hi
        status = "reached"
    up, down = c * (1 + TARGET_STEP), c * (1 - TARGET_STEP)
    progress(0.8)
    if target == "decay":
        above = -_abscissa(_scaled(system, up))
        below = None if status == "reached at c = 0" else -_abscissa(_scaled(system, down))
        checked = above >= wanted and (below is None or below < wanted)
        return KDTarget(**base, status=status, c=c, above=above, below=below, margin_searched_up_to=None,
                        checked=checked, best_scanned=max(decays))
    changed = _scaled(system, up)
    span = max(1.5 * wanted / system.delay, 2.0)
    dm = delay_margin(changed, grid=DELAY_GRID, span=span)
    star = dm.delay_star
    star_ok = (star is not None and star >= wanted) or (dm.status == "no crossing" and dm.searched_up_to >= wanted)
    first = None if status == "reached at c = 0" else _first_unstable_delay(_scaled(system, down), wanted)
    progress(1.0)
    return KDTarget(**base, status=status, c=c, above=star, below=first, margin_searched_up_to=dm.searched_up_to,
                    checked=star_ok and (status == "reached at c = 0" or first is not None))
