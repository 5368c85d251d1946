"""Hypothesis strategies for the objects of Wang & Xie (2011).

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

The numpy samplers (``draw_*``) of the same families live in :mod:`attsync_verify.analysis.sampling`
(no hypothesis there: the budgeted checks use them at run time, and hypothesis is a test dependency).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from hypothesis import strategies as st
from numpy.typing import NDArray

from ..analysis.lemmas import TrigSignal
from ..analysis.sampling import network_from_edge_list, prufer_tree_edges
from ..core import so3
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


# ----------------------------------------------------------------------------- graphs
@st.composite
def trees(draw: st.DrawFn, min_n: int = 2, max_n: int = 8) -> Network:
    """Labelled trees from Pruefer codes; shrink toward the star at node 0 on ``min_n`` nodes."""
    n = draw(st.integers(min_n, max_n))
    code = draw(st.lists(st.integers(0, n - 1), min_size=max(0, n - 2), max_size=max(0, n - 2)))
    return network_from_edge_list(n, prufer_tree_edges(n, code), f"tree:{n}")


@st.composite
def cyclic_graphs(draw: st.DrawFn, min_n: int = 3, max_n: int = 8, *, min_cycles: int = 1,
                  max_cycles: int = 3) -> Network:
    """A random tree plus k extra edges: connected with exactly k independent cycles
    (``min_cycles <= k <= max_cycles``, capped by what fits). Shrinks while staying connected."""
    n = draw(st.integers(max(min_n, 3), max_n))
    code = draw(st.lists(st.integers(0, n - 1), min_size=n - 2, max_size=n - 2))
    tree = prufer_tree_edges(n, code)
    present = set(tree)
    missing = [(a, b) for a in range(n) for b in range(a + 1, n) if (a, b) not in present]
    k = draw(st.integers(min(min_cycles, len(missing)), min(max_cycles, len(missing))))
    extra = draw(st.lists(st.sampled_from(missing), min_size=k, max_size=k, unique=True)) if k else []
    return network_from_edge_list(n, tree + extra, f"cyclic:{n}:{k}")


#: Named families (network.named_topology specs) used by :func:`named_networks`.
NAMED_FAMILIES = ("paper-tree", "path:{n}", "star:{n}", "ring:{n}", "complete:{n}", "wheel:{n}")


@st.composite
def named_networks(draw: st.DrawFn, min_n: int = 4, max_n: int = 7) -> Network:
    """The paper's tree and the named families path / star / ring / complete / wheel."""
    fam = draw(st.sampled_from(NAMED_FAMILIES))
    n = draw(st.integers(max(min_n, 4), max_n))
    return named_topology(fam.format(n=n))


def networks(min_n: int = 2, max_n: int = 7, *, max_cycles: int = 3) -> st.SearchStrategy[Network]:
    """Any connected network: trees (first, so shrinking prefers them), cyclic graphs, named families."""
    return st.one_of(trees(min_n, max_n), cyclic_graphs(max(3, min_n), max_n, max_cycles=max_cycles),
                     named_networks(max(4, min_n), max(4, max_n)))


@st.composite
def network_configurations(draw: st.DrawFn, *, cone: float | None = None, max_n: int = 6,
                           max_speed: float = 3.0) -> tuple[Network, NDArray[np.float64], NDArray[np.float64]]:
    """``(network, R (n, 3, 3), w (n, 3))``: a connected network from :func:`networks`, its
    attitudes (independent, or in a cone of half-angle ``cone`` about a random centre; with
    ``cone < pi/4`` Theorem 2's assumption holds) and angular velocities."""
    net = draw(networks(2, max_n))
    R = draw(rotation_batches(net.n, cone=cone))
    w = np.stack(draw(st.lists(vectors(max_speed), min_size=net.n, max_size=net.n)))
    return net, R, w


@st.composite
def equilibria(draw: st.DrawFn, *, max_n: int = 7) -> tuple[Network, NDArray[np.float64], str]:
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


# ----------------------------------------------------------------------------- signals
@st.composite
def trig_signals(draw: st.DrawFn, *, max_order: int = 3, max_amplitude: float = 2.0,
                 max_frequency: float = 3.0) -> TrigSignal:
    """A random trigonometric polynomial ``R^+ -> R^3`` (see :class:`TrigSignal`); shrinks to 0."""
    K = draw(st.integers(0, max_order))
    coef = st.floats(-max_amplitude, max_amplitude)
    c0 = np.array(draw(st.lists(coef, min_size=3, max_size=3)))
    ab = np.array(draw(st.lists(coef, min_size=6 * K, max_size=6 * K)), dtype=np.float64).reshape(2, K, 3)
    nu = draw(st.floats(0.1, max_frequency))
    return TrigSignal(c0=c0, a=ab[0] / max(1, K), b=ab[1] / max(1, K), nu=nu)


# ----------------------------------------------------------------------------- gains
@st.composite
def gains(draw: st.DrawFn, network: Network, *, factor: float | None = None,
          delay: float | None = None) -> dict[str, Any]:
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
def systems(draw: st.DrawFn, network: Network | None = None, *, factor: float | None = None,
            delay: float | None = None, paper_inertia: bool = False) -> System:
    """A :class:`System` on ``network`` (drawn from :func:`networks` if None) with gains from
    :func:`gains` and inertias from :func:`inertias` (or the paper's ``H``)."""
    net = draw(networks()) if network is None else network
    g = draw(gains(net, factor=factor, delay=delay))
    H = PAPER_INERTIA if paper_inertia else np.stack([draw(inertias()) for _ in range(net.n)])
    return System.build(net, inertia=H, **g)
