"""What to change (issue 23), each recommendation checked by recomputation on the changed system.

- :func:`sensitivity`: how far each of ``k_v``, ``k_P``, ``P``, ``K_D`` (each scaled by a factor, the others at
  the user's values) and the delay can move and keep synchronization locally stable: on a log grid of factors
  from ``1/SPAN`` to ``SPAN``, the first factor below and above 1 at which the spectral abscissa reaches 0,
  bisected (Brent) and then recomputed on the changed system just inside (stable) and just outside (unstable)
  the boundary (:class:`GainRange`). A grid: a stability island between two grid factors is not seen.
- :func:`link_recommendation`: on a graph where the random starts did not all synchronize, link sets are tried
  in turn, each rerun on the changed system. On a cycle graph with a stable twisted state, the first candidates
  are **dissections** (:func:`dissection`): non-crossing chords that cut the ring into faces of at most
  ``max_face`` nodes, where ``ring:(max_face + 1)`` is the shortest ring whose twisted state is locally stable at
  the user's gains and delay (:func:`face_limit`; a ring of ``4q`` nodes, whose linearization does not decide,
  counts as not stable: ``cyclic.ring4_twisted_unstable``). Such a set needs at least
  ``ceil((n - max_face) / (max_face - 2))`` chords (Euler: ``k`` chords make ``k + 1`` faces whose sizes add up
  to ``n + 2k``); :func:`dissection` finds one with that many and the least total ring distance (dynamic
  programming over sub-polygons) and :func:`dissections` lists the alternatives, shortest total ring distance
  first; those after which no old twisted state is still an equilibrium (a symmetric set, such as a square
  inside ring:12, keeps them all) come first, and at most :data:`MAX_DISSECTIONS` are rerun. Otherwise (or
  when no dissection works) links are added greedily, one at a time (a link is kept when it raises the number
  of synchronized starts), at most :data:`MAX_LINKS` trials: the link that breaks every twisted state most
  first (the largest least residual of (24) at them on the new graph), then the shortest (ring distance on a
  cycle graph, else graph distance). A set works when synchronization stays locally stable, every twisted state
  of the old ring is either no equilibrium of the new graph or a linearly unstable one, and every start of the
  report, rerun on the changed system, synchronizes; a rerun that ends unsettled (neither synchronized nor at
  an equilibrium) is run once more to twice the ``t_end`` before it counts against the set: the basin
  re-estimated on the same starts (:class:`LinkTrial`). Sampled, not a proof: no other unsynchronized
  equilibrium was found on these starts, and the face rule only orders the candidates. ``K_D`` keeps the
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

import contextlib
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from ...analysis.equilibrium_stability import equilibrium_spectrum, twisted_spectrum
from ...analysis.stability import rightmost_roots, variant
from ...analysis.theorem2 import DEFAULT_CRITERIA, sync_report
from ...core import so3
from ...core.network import Network, network_from
from ...core.system import System
from ...sim.simulate import simulate
from .cyclic import wilson
from .scenario_equilibria import as_json

__all__ = ["SPAN", "GRID", "MAX_LINKS", "MAX_DISSECTIONS", "MAX_SCREENED", "EQUILIBRIUM_RESIDUAL", "TARGET_GRID",
           "TARGET_DELAYS",
           "GainRange", "LinkTrial", "FaceLimit", "KDTarget", "sensitivity", "candidate_links", "twisted_residual",
           "face_limit", "dissection", "all_dissections", "dissections", "MAX_DISSECTION_RING",
           "MAX_ENUMERATED_RING", "MAX_ENUMERATED", "TooManyDissections", "link_recommendation", "kd_for_target"]

#: Factors scanned: geometric from 1/SPAN to SPAN, GRID points each side of 1.
SPAN = 100.0
GRID = 8
#: At most this many candidate links are tried greedily (one at a time).
MAX_LINKS = 3
#: At most this many dissections are tried (rerun) on a cycle graph, of the first MAX_SCREENED screened.
MAX_DISSECTIONS = 3
MAX_SCREENED = 2000
#: An old twisted state whose residual of (24) on the new graph is at most this is still an equilibrium there.
EQUILIBRIUM_RESIDUAL = 1e-6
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
    """One trial: the ``links`` added to the user's graph (1-based pairs), how they were chosen (``method``:
    ``"dissection"``, one of :func:`dissections`, or ``"greedy"``, one more link added to the best set so far),
    whether synchronization stays locally stable (its abscissa), the residual of (24) on the new graph at each old
    twisted state (``q`` -> residual; none is an equilibrium when all are above :data:`EQUILIBRIUM_RESIDUAL`;
    ``still_equilibria``: ``(q, verdict, abscissa)`` of those that are, judged by their linearization on the new
    graph), and the starts rerun at ``t_end``: how many synchronized, with the Wilson 95% interval (the initial
    condition apart), ``extended`` how many runs ended unsettled and were run again to ``2 t_end`` (counted by
    that second run), and ``works`` when all hold."""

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
    method: str = "greedy"
    extended: int = 0
    still_equilibria: tuple[tuple[int, str, float], ...] = ()

    def as_dict(self) -> dict:
        return as_json(self)


@dataclass(frozen=True)
class FaceLimit:
    """The rings ``ring:m``, ``m = 3, 4, ...``, checked at the user's gains and delay (the bodies of the first
    ``m`` ring positions): ``abscissas`` ``(m, q, spectral abscissa)`` of every twisted state ``1 <= q < m/2``
    about ``e_z`` up to the first locally stable one (``m != 4q``: there the linearization does not decide and
    the state counts as not stable, ``cyclic.ring4_twisted_unstable``); ``stable_ring`` that ``m`` (None: none up
    to ``n``), and ``max_face = stable_ring - 1`` the largest face a dissection may leave (None when no ring up to
    ``n`` has a stable twisted state, or the shortest one is ``ring:3``)."""

    abscissas: tuple[tuple[int, int, float], ...]
    stable_ring: int | None
    max_face: int | None

    def as_dict(self) -> dict:
        return as_json(self)


def _ring_system(system: System, order: list[int], m: int, shape: str, c: float) -> System:
    """``ring:m`` with the bodies, ``P`` and (per-body) ``K_D`` of the first ``m`` ring positions of ``system``;
    a ``c |N_i| I`` K_D keeps its scale (``2c I`` on a ring)."""
    idx = order[:m]
    net = network_from([(k + 1, (k + 1) % m + 1) for k in range(m)], n=m)
    g = system.gains
    K_D = 2.0 * c * np.broadcast_to(np.eye(3), (m, 3, 3)) if shape == "degree" else g.K_D[idx]
    return System.build(net, inertia=system.inertia[idx], k_v=g.k_v, k_P=g.k_P, P=g.P[idx], K_D=K_D,
                        delay=system.delay)


def face_limit(system: System, order: list[int], *, shape: str = "degree", c: float = 0.0) -> FaceLimit:
    """The :class:`FaceLimit` of ``system``'s ring (``order``: its nodes in ring order)."""
    rows: list[tuple[int, int, float]] = []
    for m in range(3, system.n + 1):
        ring = _ring_system(system, order, m, shape, c)
        stable = False
        for q in (q for q in range(1, m) if 2 * q < m):
            a = float(twisted_spectrum(ring, q, (0.0, 0.0, 1.0), count=6, tol=1e-9)["spectral_abscissa"])
            rows.append((m, q, a))
            stable = stable or (a < 0 and m != 4 * q)
        if stable:
            return FaceLimit(abscissas=tuple(rows), stable_ring=m, max_face=m - 1 if m > 3 else None)
    return FaceLimit(abscissas=tuple(rows), stable_ring=None, max_face=None)


#: Dissections are searched on rings of at most this many nodes (the search is O(n^3 max_face)).
MAX_DISSECTION_RING = 64


def dissection(n: int, max_face: int) -> list[tuple[int, int]]:
    """The fewest non-crossing chords (pairs ``i < j`` of polygon positions ``0..n-1``) that cut an ``n``-gon into
    faces of at most ``max_face >= 3`` nodes, and among those the least total ring distance (ties: the smallest
    pairs), by dynamic programming over the polygon's sub-polygons (:func:`_fewest_chords`). The count is
    ``ceil((n - max_face) / (max_face - 2))``: Euler's bound, and the optimum reaches it.

    >>> dissection(12, 4)
    [(0, 3), (0, 9), (3, 6), (6, 9)]
    >>> dissection(7, 4)  # faces 0-1-2, 0-2-3-4, 0-4-5-6: ring distances 2 + 3
    [(0, 2), (0, 4)]
    >>> len(dissection(9, 3))  # a triangulation: n - 3 chords
    6
    """
    return list(_fewest_chords(n, max_face, every=False)[0])


#: Every fewest-chord dissection is listed on rings of at most this many nodes (more: the rotations of one).
MAX_ENUMERATED_RING = 16
#: ... and only while a sub-polygon has at most this many of them (triangulations grow like 4^n).
MAX_ENUMERATED = 20000


class TooManyDissections(ValueError):
    """More than :data:`MAX_ENUMERATED` fewest-chord dissections of one sub-polygon."""


def all_dissections(n: int, max_face: int) -> list[tuple[tuple[int, int], ...]]:
    """Every set of the fewest non-crossing chords cutting an ``n``-gon into faces of at most ``max_face`` nodes
    (as :func:`dissection`), least total ring distance first (ties: the smallest pairs).

    >>> len(all_dissections(6, 4))  # the three diagonals of a hexagon
    3
    >>> all_dissections(12, 4)[0] == tuple(dissection(12, 4))
    True

    Raises
    ------
    TooManyDissections
        when a sub-polygon has more than :data:`MAX_ENUMERATED` of them.
    """
    return _fewest_chords(n, max_face, every=True)


def _fewest_chords(n: int, max_face: int, *, every: bool) -> list[tuple[tuple[int, int], ...]]:
    """The one dynamic program of :func:`dissection` and :func:`all_dissections`: over the sub-polygons
    ``a, a+1, .., b`` closed by a chord ``(a, b)``, the chord sets with the fewest chords. In a fewest-chord
    dissection every sub-polygon is itself cut with the fewest chords, so only those are kept on the way: all of
    them (``every``) or the one of least total ring distance (ties: the smallest pairs; distance adds up over the
    parts, so the best whole is made of best parts). Returns those of the whole polygon, least distance first."""
    if max_face < 3:
        raise ValueError(f"a face has at least 3 nodes, got max_face = {max_face}")
    if n <= max_face:
        return [()]
    Sets = tuple[tuple[tuple[int, int], ...], ...]
    Opts = tuple[int, Sets]
    memo: dict[tuple[str, int, int, int], Opts] = {}  # this call's sub-polygons, solved once each
    inf: Opts = (10 ** 9, ())

    def cost(ch: tuple[tuple[int, int], ...]) -> tuple[int, tuple[tuple[int, int], ...]]:
        return sum(min(j - i, n - (j - i)) for i, j in ch), ch

    def best(options: list[Opts]) -> Opts:
        k = min((o[0] for o in options), default=inf[0])
        if k >= inf[0]:
            return inf
        sets = tuple(dict.fromkeys(c for o in options if o[0] == k for c in o[1]))
        if not every:
            return k, (min(sets, key=cost),)
        if len(sets) > MAX_ENUMERATED:
            raise TooManyDissections(f"more than {MAX_ENUMERATED} dissections of one sub-polygon")
        return k, sets

    def join(x: Opts, y: Opts) -> Opts:
        if x[0] >= inf[0] or y[0] >= inf[0]:
            return inf
        if len(x[1]) * len(y[1]) > MAX_ENUMERATED:
            raise TooManyDissections(f"more than {MAX_ENUMERATED} dissections of one sub-polygon")
        return x[0] + y[0], tuple(tuple(sorted(a + b)) for a in x[1] for b in y[1])

    def step(a: int, b: int) -> Opts:
        """One side ``(a, b)`` of a face: a polygon edge, or a chord with the sub-polygon ``a..b`` behind it."""
        if b - a == 1:
            return 0, ((),)
        key = ("step", a, b, 0)
        if key not in memo:
            k, sets = face(a, b, max_face - 1)
            memo[key] = inf if k >= inf[0] else (k + 1, tuple(tuple(sorted(((a, b), *c))) for c in sets))
        return memo[key]

    def chain(a: int, b: int, sides: int) -> Opts:
        """At most ``sides`` face sides from ``a`` to ``b`` (the last may be the side ``(a, b)`` itself)."""
        key = ("chain", a, b, sides)
        if key not in memo:
            opts = [step(a, b)]
            if sides > 1:
                opts += [join(step(a, m), chain(m, b, sides - 1)) for m in range(a + 1, b)]
            memo[key] = best(opts)
        return memo[key]

    def face(a: int, b: int, sides: int) -> Opts:
        """The face on the base ``(a, b)``: 2 to ``sides`` sides from ``a`` to ``b`` through the positions
        between them, each with what lies behind it."""
        key = ("face", a, b, sides)
        if key not in memo:
            memo[key] = best([join(step(a, m), chain(m, b, sides - 1)) for m in range(a + 1, b)])
        return memo[key]

    return sorted(set(face(0, n - 1, max_face - 1)[1]), key=cost)


def dissections(order: list[int], max_face: int) -> list[list[tuple[int, int]]]:
    """The fewest-chord dissections of the ring ``order`` (its nodes in ring order) as sets of node pairs
    ``(i, j)``, ``i < j``: every one (:func:`all_dissections`) on a ring of at most :data:`MAX_ENUMERATED_RING`
    nodes while there are not too many, else :func:`dissection` and its rotations along the ring ([] on a ring of
    more than :data:`MAX_DISSECTION_RING` nodes); least total ring distance first."""
    n = len(order)
    if n > MAX_DISSECTION_RING:
        return []
    sets: list[tuple[tuple[int, int], ...]] = []
    if n <= MAX_ENUMERATED_RING:
        with contextlib.suppress(TooManyDissections):
            sets = all_dissections(n, max_face)
    if not sets:
        base = dissection(n, max_face)
        sets = list(dict.fromkeys(tuple(sorted((min((i + off) % n, (j + off) % n), max((i + off) % n, (j + off) % n))
                                               for i, j in base)) for off in range(n)))
    return [sorted((min(order[i], order[j]), max(order[i], order[j])) for i, j in ch) for ch in sets if ch]


def _links_network(system: System, links: list[tuple[int, int]]) -> Network:
    """``system``'s graph with the ``links`` (0-based pairs) added."""
    edges = [tuple(e) for e in system.network.edge_labels()] + [(i + 1, j + 1) for i, j in links]
    return network_from(edges, n=system.n)


def _with_links(system: System, links: list[tuple[int, int]], shape: str, c: float) -> System:
    net = _links_network(system, links)
    deg = net.degrees.astype(float)
    K_D = (c * deg)[:, None, None] * np.eye(3) if shape == "degree" else system.gains.K_D
    g = system.gains
    return System.build(net, inertia=system.inertia, k_v=g.k_v, k_P=g.k_P, P=g.P, K_D=K_D, delay=system.delay)


def _rerun(s: System, R0: np.ndarray, w0: np.ndarray, *, history: str, dt: float,
           t_end: float) -> tuple[list[bool], int]:
    """Every start rerun on ``s`` to ``t_end``; a run that ends unsettled (status ok, neither synchronized nor at
    an equilibrium) is run again to ``2 t_end`` and counted by that run. Returns (synchronized per run, number
    extended)."""
    B = R0.shape[0]

    def reports(idx: list[int], until: float) -> list[tuple[dict, str]]:
        traj = simulate([s] * len(idx), R0[idx], w0[idx], history=[history] * len(idx), dt=dt, t_end=until,
                        sample_dt=dt)
        return [(sync_report(traj.t, traj.R[k], traj.w[k], s.network, criteria=DEFAULT_CRITERIA,
                             status=str(traj.status[k])), str(traj.status[k])) for k in range(len(idx))]

    reps = reports(list(range(B)), t_end)
    sync = [bool(r["synchronized"]) for r, _ in reps]
    again = [b for b, (r, status) in enumerate(reps) if not r["synchronized"] and not r["settled_unsynchronized"]
             and status == "ok"]
    if again:
        for b, (r, _) in zip(again, reports(again, 2.0 * t_end), strict=True):
            sync[b] = bool(r["synchronized"])
    return sync, len(again)


def link_recommendation(system: System, R0: np.ndarray, w0: np.ndarray, *, history: str, dt: float, t_end: float,
                        order: list[int] | None, twisted: dict[int, np.ndarray], K_D_degree_c: float | None,
                        faces: FaceLimit | None = None,
                        progress: Callable[[float], None] = lambda _f: None) -> tuple[LinkTrial, ...]:
    """Try link sets (see the module docstring): the :func:`dissections` of ``faces.max_face`` first on a cycle
    graph (``order``) with a stable twisted state, then greedy, stopping at the first set that works. ``R0``,
    ``w0``: every run's start (run 0 the initial condition), shape ``(K + 1, n, 3, 3)``."""
    shape = "degree" if K_D_degree_c is not None else "per-body"
    c = K_D_degree_c or 0.0
    trials: list[LinkTrial] = []

    def trial(links: list[tuple[int, int]], method: str) -> LinkTrial:
        s = _with_links(system, links, shape, c)
        a = _abscissa(s)
        res = tuple((q, twisted_residual(s.network, R)) for q, R in sorted(twisted.items()))
        still = []
        for q, r in res:
            if r <= EQUILIBRIUM_RESIDUAL:
                out = equilibrium_spectrum(s, twisted[q], count=6, tol=1e-6)
                still.append((q, str(out["verdict"]), float(out["spectral_abscissa"])))
        sync, extended = _rerun(s, R0, w0, history=history, dt=dt, t_end=t_end)
        K = len(sync) - 1
        hits = sum(sync[1:])
        lo, hi = wilson(hits, K) if K else (None, None)
        works = a < 0 and all(v == "unstable" for _, v, _ in still) and all(sync)
        t = LinkTrial(links=tuple((i + 1, j + 1) for i, j in links), abscissa=a, twisted_residuals=res, starts=K,
                      synchronized=hits, initial_synchronized=sync[0], wilson_lo=lo, wilson_hi=hi, t_end=t_end,
                      works=works, method=method, extended=extended, still_equilibria=tuple(still))
        trials.append(t)
        return t

    cuts = dissections(order, faces.max_face)[:MAX_SCREENED] if order is not None and faces is not None and \
        faces.max_face is not None else []
    if twisted:  # those that leave no old twisted state an equilibrium first (a symmetric set can keep one)
        def keeps(links: list[tuple[int, int]]) -> bool:
            net = _links_network(system, links)
            return any(twisted_residual(net, R) <= EQUILIBRIUM_RESIDUAL for R in twisted.values())

        kept_eq = [keeps(ch) for ch in cuts]
        cuts = [ch for ch, k in zip(cuts, kept_eq, strict=True) if not k] + \
            [ch for ch, k in zip(cuts, kept_eq, strict=True) if k]
    cuts = cuts[:MAX_DISSECTIONS]
    total = len(cuts) + MAX_LINKS
    for k, links in enumerate(cuts):
        done = trial(links, "dissection").works
        progress((k + 1) / total)
        if done:
            return tuple(trials)
    kept: list[tuple[int, int]] = []
    best = -1
    tried: set[tuple[int, int]] = set()
    for k in range(MAX_LINKS):
        cands = [p for p in candidate_links(_links_network(system, kept), order) if p not in tried]
        if not cands:
            break
        if twisted:  # the link that breaks the twisted states most first: the largest least residual of (24)

            def breaks(link: tuple[int, int], kept: list[tuple[int, int]] = kept) -> float:
                net = _links_network(system, [*kept, link])
                return min(twisted_residual(net, R) for R in twisted.values())

            cands = sorted(cands, key=lambda p: -round(breaks(p), 9))
        link = cands[0]
        tried.add(link)
        t = trial([*kept, link], "greedy")
        progress((len(cuts) + k + 1) / total)
        if t.works:
            break
        if t.synchronized > best:
            best, kept = t.synchronized, [*kept, link]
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


def _target_delays(system: System, wanted: float) -> np.ndarray:
    """The delays a delay-margin target is checked at: geometric from ``T/32`` to ``wanted``."""
    return np.geomspace(system.delay / 32.0, wanted, TARGET_DELAYS)


def _first_unstable_delay(system: System, wanted: float) -> float | None:
    """The first delay of a geometric scan from ``T/32`` to ``wanted`` at which ``system`` is not locally stable
    (None: stable at every scanned delay)."""
    for d in _target_delays(system, wanted):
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
        def reach(c: float) -> bool:  # stable at every scanned delay: the largest first (where it fails first)
            changed = _scaled(system, c)
            return all(_abscissa(variant(changed, delay=float(d))) < 0 for d in _target_delays(system, wanted)[::-1])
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
