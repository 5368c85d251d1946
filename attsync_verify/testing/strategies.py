"""Hypothesis strategies (and matching numpy samplers) for the objects of Wang & Xie (2011).

Every strategy builds a valid object constructively (no ``assume`` / filter loops), so
examples shrink toward simple valid objects: rotations toward fixed simple rotations,
graphs toward small trees (a shrunk graph is still connected), signals toward constants.

Strategies (hypothesis)
-----------------------
- :func:`rotations` -- Haar rotations (Shoemake's map of three uniforms) with extra weight
  near the identity and near pi.
- :func:`rotations_in_cone` -- rotations within angle ``alpha`` of a centre.
- :func:`unit_vectors`, :func:`vectors`.
- :func:`inertias` -- SPD 3x3 with condition number at most ``max_condition``.
- :func:`trees`, :func:`cyclic_graphs` (exactly k independent cycles), :func:`named_networks`,
  :func:`networks` -- connected :class:`~attsync_verify.core.network.Network`.
- :func:`trig_signals` -- smooth signals, :class:`~attsync_verify.analysis.lemmas.TrigSignal`.
- :func:`network_configurations` -- ``(network, R, w)``; :func:`equilibria` -- equilibria of (24)
  (antipodal trees, twisted rings, synchronized networks).
- :func:`gains` / :func:`systems` -- gains meeting Theorem 1's rule (``factor >= 1``) or
  missing it by a chosen factor (``K_D,i = factor * T k_P |N_i| I``).

Numpy samplers (``draw_*``) draw the same families from a ``numpy.random.Generator``; the
budgeted checks of :mod:`attsync_verify.ledger.checks` use them (seeded by ``Budget.seed``).
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
from hypothesis import strategies as st

from ..core import so3
from ..analysis.lemmas import TrigSignal
from ..core.network import Network, named_topology
from ..core.system import PAPER_INERTIA, System, theorem1_K_D

__all__ = [
    "rotations",
    "rotations_in_cone",
    "unit_vectors",
    "vectors",
    "inertias",
    "trees",
    "cyclic_graphs",
    "named_networks",
    "networks",
    "trig_signals",
    "gains",
    "systems",
    "rotation_batches",
    "network_configurations",
    "equilibria",
    "draw_configuration",
    "draw_rotations",
    "draw_cone",
    "draw_unit_vectors",
    "draw_tree",
    "draw_network",
    "draw_trig_signal",
    "draw_inertia",
    "shoemake",
    "axis_angle",
    "NAMED_FAMILIES",
]

TWO_PI = 2.0 * math.pi
_unit = st.floats(0.0, 1.0, allow_nan=False, allow_infinity=False)


# ----------------------------------------------------------------------------- rotations
def shoemake(u1: float, u2: float, u3: float) -> np.ndarray:
    """Shoemake's map ``[0,1]^3 -> SO(3)``: Haar-distributed when ``u`` is uniform.

    The components are ordered so that ``u = (0, 0, 0)`` (the shrink target) maps to the identity."""
    a, b = math.sqrt(1.0 - u1), math.sqrt(u1)
    q = (a * math.sin(TWO_PI * u2), a * math.cos(TWO_PI * u2), b * math.sin(TWO_PI * u3), b * math.cos(TWO_PI * u3))
    w, x, y, z = q[1], q[0], q[2], q[3]
    return so3.from_quaternion(np.array([w, x, y, z]))


def axis_angle(az: float, cz: float, theta: float) -> np.ndarray:
    """The rotation by ``theta`` about the unit axis with azimuth ``2 pi az`` and
    ``cos(polar) = 2 cz - 1``. Shrinks (all zero) to the identity."""
    return so3.exp(theta * _axis(az, cz))


def _axis(az: float, cz: float) -> np.ndarray:
    c = 1.0 - 2.0 * cz  # cz = 0 -> +z
    s = math.sqrt(max(0.0, 1.0 - c * c))
    return np.array([s * math.cos(TWO_PI * az), s * math.sin(TWO_PI * az), c])


def unit_vectors() -> st.SearchStrategy[np.ndarray]:
    """Unit vectors in R^3 (uniform under uniform inputs); shrink to ``e_z``."""
    return st.builds(_axis, _unit, _unit)


def vectors(max_norm: float = 3.0) -> st.SearchStrategy[np.ndarray]:
    """Vectors in R^3 with norm at most ``max_norm``; shrink to 0."""
    return st.builds(lambda n, r: r * n, unit_vectors(), st.floats(0.0, max_norm))


_small = st.one_of(st.just(0.0), st.floats(1e-9, 1e-2), st.floats(1e-2, 0.3))


def rotations(*, near_identity: bool = True, near_pi: bool = True) -> st.SearchStrategy[np.ndarray]:
    """Rotations ``(3, 3)``: Haar (Shoemake) mixed with draws within 0.3 rad of the
    identity (down to exactly 0) and within 0.3 rad of a half turn (down to exactly pi)."""
    parts = [st.builds(axis_angle, _unit, _unit, _small)] if near_identity else []
    parts.append(st.builds(shoemake, _unit, _unit, _unit))
    if near_pi:
        parts.append(st.builds(lambda a, c, d: axis_angle(a, c, math.pi - d), _unit, _unit, _small))
    return st.one_of(*parts)


def rotations_in_cone(alpha: float, center: np.ndarray | None = None) -> st.SearchStrategy[np.ndarray]:
    """Rotations ``center @ exp(theta n)`` with ``0 <= theta <= alpha`` (angle from the
    centre at most ``alpha``). With ``alpha < pi/4`` every pair of draws is within 90
    degrees (the geodesic triangle inequality), i.e. satisfies Theorem 2's assumption."""
    if not 0.0 <= alpha <= math.pi:
        raise ValueError(f"alpha={alpha!r} must lie in [0, pi]")
    C = np.eye(3) if center is None else so3.validate_rotations(center, "center")
    return st.builds(lambda a, c, t: C @ axis_angle(a, c, t), _unit, _unit, st.floats(0.0, alpha))


def rotation_batches(n: int, *, cone: float | None = None) -> st.SearchStrategy[np.ndarray]:
    """``n`` rotations stacked, shape ``(n, 3, 3)``: independent (``cone=None``) or all in a
    cone of half-angle ``cone`` about a random centre."""
    if cone is None:
        return st.lists(rotations(), min_size=n, max_size=n).map(np.stack)
    return st.builds(lambda C, Rs: C @ np.stack(Rs), rotations(),
                     st.lists(rotations_in_cone(cone), min_size=n, max_size=n))


# ----------------------------------------------------------------------------- inertias
def _inertia(lam_min: float, ratios: tuple[float, float], Q: np.ndarray) -> np.ndarray:
    ev = lam_min * np.array([1.0, ratios[0], ratios[1]])
    return (Q * ev) @ np.swapaxes(Q, -1, -2)


def inertias(*, max_condition: float = 10.0, scale: tuple[float, float] = (1.0, 50.0)) -> st.SearchStrategy[np.ndarray]:
    """SPD inertias ``Q diag(l1, l2, l3) Q^T`` with ``l_max / l_min <= max_condition``.
    Shrinks to ``scale[0] * I``."""
    if max_condition < 1.0:
        raise ValueError(f"max_condition={max_condition!r} must be >= 1")
    r = st.floats(1.0, max_condition)
    return st.builds(_inertia, st.floats(*scale), st.tuples(r, r), rotations())


def draw_inertia(rng: np.random.Generator, *, max_condition: float = 10.0) -> np.ndarray:
    ev = rng.uniform(1.0, 50.0) * np.concatenate([[1.0], rng.uniform(1.0, max_condition, 2)])
    Q = so3.random_rotations(rng)
    return (Q * ev) @ Q.T


# ----------------------------------------------------------------------------- graphs
def _tree_edges(n: int, code: list[int]) -> list[tuple[int, int]]:
    if n == 2:
        return [(0, 1)]
    return sorted(tuple(sorted(e)) for e in nx.from_prufer_sequence(list(code)).edges())


def _network_from_edges(n: int, edges: list[tuple[int, int]], name: str) -> Network:
    return Network(n=n, edges=np.array(sorted(edges), dtype=np.int64).reshape(-1, 2), name=name)


@st.composite
def trees(draw, min_n: int = 2, max_n: int = 8) -> Network:
    """Labelled trees from Pruefer codes; shrink toward the star at node 0 on ``min_n`` nodes."""
    n = draw(st.integers(min_n, max_n))
    code = draw(st.lists(st.integers(0, n - 1), min_size=max(0, n - 2), max_size=max(0, n - 2)))
    return _network_from_edges(n, _tree_edges(n, code), f"tree:{n}")


@st.composite
def cyclic_graphs(draw, min_n: int = 3, max_n: int = 8, *, min_cycles: int = 1, max_cycles: int = 3) -> Network:
    """A random tree plus k extra edges: connected with exactly k independent cycles
    (``min_cycles <= k <= max_cycles``, capped by what fits). Shrinks while staying connected."""
    n = draw(st.integers(max(min_n, 3), max_n))
    code = draw(st.lists(st.integers(0, n - 1), min_size=n - 2, max_size=n - 2))
    tree = _tree_edges(n, code)
    present = set(tree)
    missing = [(a, b) for a in range(n) for b in range(a + 1, n) if (a, b) not in present]
    k = draw(st.integers(min(min_cycles, len(missing)), min(max_cycles, len(missing))))
    extra = draw(st.lists(st.sampled_from(missing), min_size=k, max_size=k, unique=True)) if k else []
    return _network_from_edges(n, tree + extra, f"cyclic:{n}:{k}")


#: Named families (network.named_topology specs) used by :func:`named_networks`.
NAMED_FAMILIES = ("paper-tree", "path:{n}", "star:{n}", "ring:{n}", "complete:{n}", "wheel:{n}")


@st.composite
def named_networks(draw, min_n: int = 4, max_n: int = 7) -> Network:
    """The paper's tree and the named families path / star / ring / complete / wheel."""
    fam = draw(st.sampled_from(NAMED_FAMILIES))
    n = draw(st.integers(max(min_n, 4), max_n))
    return named_topology(fam.format(n=n))


def networks(min_n: int = 2, max_n: int = 7, *, max_cycles: int = 3) -> st.SearchStrategy[Network]:
    """Any connected network: trees (first, so shrinking prefers them), cyclic graphs, named families."""
    return st.one_of(trees(min_n, max_n), cyclic_graphs(max(3, min_n), max_n, max_cycles=max_cycles),
                     named_networks(max(4, min_n), max(4, max_n)))


@st.composite
def network_configurations(draw, *, cone: float | None = None, max_n: int = 6, max_speed: float = 3.0):
    """``(network, R (n, 3, 3), w (n, 3))``: a connected network from :func:`networks`, its
    attitudes (independent, or in a cone of half-angle ``cone`` about a random centre; with
    ``cone < pi/4`` Theorem 2's assumption holds) and angular velocities."""
    net = draw(networks(2, max_n))
    R = draw(rotation_batches(net.n, cone=cone))
    w = np.stack(draw(st.lists(vectors(max_speed), min_size=net.n, max_size=net.n)))
    return net, R, w


@st.composite
def equilibria(draw, *, max_n: int = 7):
    """``(network, R, name)``: an equilibrium of (24), ``sum_{j in N_i} skew_vee(R_j^T R_i) = 0``
    for every i: an antipodal tree (edges relatively at rest or half turns), a twisted ring
    ``R_k = R0 exp(2 pi q k/n e_z)`` or a synchronized network. Only the last meets Theorem 2's
    assumption."""
    from ..analysis.lemmas import antipodal_tree_equilibrium, twisted_ring

    kind = draw(st.sampled_from(("synchronized", "antipodal-tree", "twisted-ring")))
    R0 = draw(rotations())
    if kind == "antipodal-tree":
        tree = draw(trees(2, max_n))
        flips = draw(st.lists(st.booleans(), min_size=tree.n_edges, max_size=tree.n_edges))
        axes = draw(st.lists(unit_vectors(), min_size=tree.n_edges, max_size=tree.n_edges))
        return tree, antipodal_tree_equilibrium(tree, R0, flips, axes), kind
    if kind == "twisted-ring":
        n = draw(st.integers(3, max(3, max_n)))
        return named_topology(f"ring:{n}"), twisted_ring(n, draw(st.integers(1, n - 1)), R0), kind
    net = draw(networks(2, max_n))
    return net, np.broadcast_to(R0, (net.n, 3, 3)).copy(), kind


def draw_configuration(rng: np.random.Generator, kind: str, *, trees_only: bool = False, variant: int = 0):
    """``(network, R (n, 3, 3), name)`` for the checks of (15)-(28).

    ``kind``: ``"haar"`` (Haar + edge draws; Theorem 2's assumption mostly fails), ``"cone"``
    (half-angle below pi/4 about a random centre; the assumption holds) or ``"equilibrium"``
    of (24): ``variant % 3`` = 0 antipodal tree, 1 twisted ring, 2 synchronized (trees only:
    always antipodal trees). Graphs: Pruefer trees on 2-7 nodes or :func:`draw_network`.
    """
    from ..analysis.lemmas import antipodal_tree_equilibrium, twisted_ring

    if kind == "equilibrium":
        sub = 0 if trees_only else variant % 3
        if sub == 0:
            net = draw_tree(rng, int(rng.integers(2, 8)))
            R = antipodal_tree_equilibrium(net, so3.random_rotations(rng), rng.uniform(size=net.n_edges) < 0.5,
                                           draw_unit_vectors(rng, (net.n_edges,)))
            return net, R, "antipodal-tree"
        if sub == 1:
            n = int(rng.integers(3, 9))
            return named_topology(f"ring:{n}"), twisted_ring(n, int(rng.integers(1, n)), so3.random_rotations(rng)), "twisted-ring"
        net = draw_network(rng)
        return net, np.broadcast_to(so3.random_rotations(rng), (net.n, 3, 3)).copy(), "synchronized"
    net = draw_tree(rng, int(rng.integers(2, 8))) if trees_only else draw_network(rng)
    if kind == "haar":
        return net, draw_rotations(rng, (net.n,)), kind
    if kind == "cone":
        return net, draw_cone(rng, (net.n,), float(rng.uniform(0.0, 0.99 * math.pi / 4)), center=so3.random_rotations(rng)), kind
    raise ValueError(f"unknown configuration kind {kind!r}; expected haar, cone or equilibrium")


def draw_tree(rng: np.random.Generator, n: int) -> Network:
    code = rng.integers(0, n, size=max(0, n - 2)).tolist()
    return _network_from_edges(n, _tree_edges(n, code), f"tree:{n}")


def draw_network(rng: np.random.Generator, *, min_n: int = 3, max_n: int = 8, cycles: int | None = None) -> Network:
    """A random connected network: a Pruefer tree plus ``cycles`` random extra edges
    (``None``: 0..3 at random, capped by what fits)."""
    n = int(rng.integers(min_n, max_n + 1))
    tree = _tree_edges(n, rng.integers(0, n, size=max(0, n - 2)).tolist())
    present = set(tree)
    missing = [(a, b) for a in range(n) for b in range(a + 1, n) if (a, b) not in present]
    k = int(rng.integers(0, 4)) if cycles is None else int(cycles)
    k = min(k, len(missing))
    pick = rng.choice(len(missing), size=k, replace=False) if k else []
    return _network_from_edges(n, tree + [missing[int(p)] for p in pick], f"random:{n}:{k}")


# ----------------------------------------------------------------------------- rotations (numpy)
def draw_unit_vectors(rng: np.random.Generator, shape: tuple[int, ...] = ()) -> np.ndarray:
    v = rng.standard_normal(tuple(shape) + (3,))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def draw_rotations(rng: np.random.Generator, shape: tuple[int, ...] = (), *, edge_weight: float = 0.3) -> np.ndarray:
    """Haar rotations; a fraction ``edge_weight`` replaced by draws within 0.3 rad (log-uniform
    distance down to 1e-9) of the identity or of a half turn, half each."""
    R = so3.random_rotations(rng, shape)
    u = rng.uniform(size=shape)
    d = 10.0 ** rng.uniform(-9, math.log10(0.3), size=shape)
    theta = np.where(u < edge_weight / 2, d, math.pi - d)
    E = so3.exp(theta[..., None] * draw_unit_vectors(rng, shape))
    return np.where((u < edge_weight)[..., None, None], E, R)


def draw_cone(rng: np.random.Generator, shape: tuple[int, ...], alpha: float, *, center: np.ndarray | None = None) -> np.ndarray:
    """Rotations ``center @ exp(theta n)``, theta uniform in [0, alpha], n uniform."""
    theta = rng.uniform(0.0, alpha, size=shape)
    E = so3.exp(theta[..., None] * draw_unit_vectors(rng, shape))
    return E if center is None else np.asarray(center) @ E


# ----------------------------------------------------------------------------- signals
@st.composite
def trig_signals(draw, *, max_order: int = 3, max_amplitude: float = 2.0, max_frequency: float = 3.0) -> TrigSignal:
    """A random trigonometric polynomial ``R^+ -> R^3`` (see :class:`TrigSignal`); shrinks to 0."""
    K = draw(st.integers(0, max_order))
    coef = st.floats(-max_amplitude, max_amplitude)
    c0 = np.array(draw(st.lists(coef, min_size=3, max_size=3)))
    ab = np.array(draw(st.lists(coef, min_size=6 * K, max_size=6 * K)), dtype=np.float64).reshape(2, K, 3)
    nu = draw(st.floats(0.1, max_frequency))
    return TrigSignal(c0=c0, a=ab[0] / max(1, K), b=ab[1] / max(1, K), nu=nu)


def draw_trig_signal(rng: np.random.Generator, shape: tuple[int, ...] = (), *, order: int = 3,
                     amplitude: float = 2.0, max_frequency: float = 3.0) -> TrigSignal:
    """A batch of trigonometric polynomials, batch ``shape``, common base frequency."""
    c0 = rng.uniform(-amplitude, amplitude, tuple(shape) + (3,))
    a = rng.uniform(-amplitude, amplitude, tuple(shape) + (order, 3)) / max(1, order)
    b = rng.uniform(-amplitude, amplitude, tuple(shape) + (order, 3)) / max(1, order)
    return TrigSignal(c0=c0, a=a, b=b, nu=float(rng.uniform(0.1, max_frequency)))


# ----------------------------------------------------------------------------- gains
@st.composite
def gains(draw, network: Network, *, factor: float | None = None, delay: float | None = None) -> dict:
    """Keyword arguments for :meth:`System.build` (without ``inertia``).

    ``K_D,i = factor * delay * k_P * |N_i| * I``: ``factor >= 1`` meets Theorem 1's rule,
    ``factor < 1`` misses it by that factor. ``factor=None`` draws it from [1, 3].
    """
    f = draw(st.floats(1.0, 3.0)) if factor is None else float(factor)
    if f < 0:
        raise ValueError(f"factor={f!r} must be non-negative")
    T = draw(st.floats(0.05, 2.0)) if delay is None else float(delay)
    k_P = draw(st.floats(0.1, 30.0))
    k_v = draw(st.floats(0.1, 10.0))
    p = draw(st.floats(0.1, 10.0))
    return {"k_v": k_v, "k_P": k_P, "P": p, "K_D": f * theorem1_K_D(network, k_P=k_P, delay=T), "delay": T}


@st.composite
def systems(draw, network: Network | None = None, *, factor: float | None = None, delay: float | None = None,
            paper_inertia: bool = False) -> System:
    """A :class:`System` on ``network`` (drawn from :func:`networks` if None) with gains from
    :func:`gains` and inertias from :func:`inertias` (or the paper's ``H``)."""
    net = draw(networks()) if network is None else network
    g = draw(gains(net, factor=factor, delay=delay))
    H = PAPER_INERTIA if paper_inertia else np.stack([draw(inertias()) for _ in range(net.n)])
    return System.build(net, inertia=H, **g)
