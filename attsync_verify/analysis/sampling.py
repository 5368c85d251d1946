"""Numpy samplers of the paper's objects, seeded by a ``numpy.random.Generator``.

The budgeted checks of the ledger draw their cases here (seeded by ``Budget.seed``); the
hypothesis strategies of :mod:`attsync_verify.testing.strategies` draw the same families and
reuse the graph builders. No hypothesis import: hypothesis is a test dependency.

- :func:`draw_rotations` (Haar plus edge draws near the identity and near pi), :func:`draw_cone`,
  :func:`draw_unit_vectors`, :func:`draw_inertia`;
- :func:`draw_tree` (Pruefer), :func:`draw_network` (a tree plus extra edges);
- :func:`draw_trig_signal` (smooth velocity signals);
- :func:`draw_configuration` (``(network, R, name)`` for the checks of (15)-(28)).
"""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from ..core import so3
from ..core.network import Network, named_topology
from .lemmas import TrigSignal

__all__ = ["prufer_tree_edges", "network_from_edge_list", "draw_configuration", "draw_rotations", "draw_cone",
           "draw_unit_vectors", "draw_tree", "draw_network", "draw_trig_signal", "draw_inertia"]


def prufer_tree_edges(n: int, code: list[int]) -> list[tuple[int, int]]:
    """The edges (0-based, sorted) of the labelled tree on ``n`` nodes with Pruefer ``code``.

    >>> prufer_tree_edges(4, [1, 1])
    [(0, 1), (1, 2), (1, 3)]
    """
    if n == 2:
        return [(0, 1)]
    return sorted(tuple(sorted(e)) for e in nx.from_prufer_sequence(list(code)).edges())


def network_from_edge_list(n: int, edges: list[tuple[int, int]], name: str) -> Network:
    """A :class:`Network` on ``n`` nodes from 0-based edges (validated by ``Network``)."""
    return Network(n=n, edges=np.array(sorted(edges), dtype=np.int64).reshape(-1, 2), name=name)


def draw_inertia(rng: np.random.Generator, *, max_condition: float = 10.0) -> np.ndarray:
    ev = rng.uniform(1.0, 50.0) * np.concatenate([[1.0], rng.uniform(1.0, max_condition, 2)])
    Q = so3.random_rotations(rng)
    return (Q * ev) @ Q.T


def draw_configuration(rng: np.random.Generator, kind: str, *, trees_only: bool = False,
                       variant: int = 0) -> tuple[Network, NDArray[np.float64], str]:
    """``(network, R (n, 3, 3), name)`` for the checks of (15)-(28).

    ``kind``: ``"haar"`` (Haar + edge draws; Theorem 2's assumption mostly fails), ``"cone"``
    (half-angle below pi/4 about a random centre; the assumption holds) or ``"equilibrium"``
    of (24): ``variant % 3`` = 0 antipodal tree, 1 twisted ring, 2 synchronized (trees only:
    always antipodal trees). Graphs: Pruefer trees on 2-7 nodes or :func:`draw_network`.
    """
    from .lemmas import antipodal_tree_equilibrium, twisted_ring

    if kind == "equilibrium":
        sub = 0 if trees_only else variant % 3
        if sub == 0:
            net = draw_tree(rng, int(rng.integers(2, 8)))
            R = antipodal_tree_equilibrium(net, so3.random_rotations(rng), rng.uniform(size=net.n_edges) < 0.5,
                                           draw_unit_vectors(rng, (net.n_edges,)))
            return net, R, "antipodal-tree"
        if sub == 1:
            n = int(rng.integers(3, 9))
            ring = twisted_ring(n, int(rng.integers(1, n)), so3.random_rotations(rng))
            return named_topology(f"ring:{n}"), ring, "twisted-ring"
        net = draw_network(rng)
        return net, np.broadcast_to(so3.random_rotations(rng), (net.n, 3, 3)).copy(), "synchronized"
    net = draw_tree(rng, int(rng.integers(2, 8))) if trees_only else draw_network(rng)
    if kind == "haar":
        return net, draw_rotations(rng, (net.n,)), kind
    if kind == "cone":
        half_angle = float(rng.uniform(0.0, 0.99 * math.pi / 4))
        return net, draw_cone(rng, (net.n,), half_angle, center=so3.random_rotations(rng)), kind
    raise ValueError(f"unknown configuration kind {kind!r}; expected haar, cone or equilibrium")


def draw_tree(rng: np.random.Generator, n: int) -> Network:
    code = rng.integers(0, n, size=max(0, n - 2)).tolist()
    return network_from_edge_list(n, prufer_tree_edges(n, code), f"tree:{n}")


def draw_network(rng: np.random.Generator, *, min_n: int = 3, max_n: int = 8, cycles: int | None = None) -> Network:
    """A random connected network: a Pruefer tree plus ``cycles`` random extra edges
    (``None``: 0..3 at random, capped by what fits)."""
    n = int(rng.integers(min_n, max_n + 1))
    tree = prufer_tree_edges(n, rng.integers(0, n, size=max(0, n - 2)).tolist())
    present = set(tree)
    missing = [(a, b) for a in range(n) for b in range(a + 1, n) if (a, b) not in present]
    k = int(rng.integers(0, 4)) if cycles is None else int(cycles)
    k = min(k, len(missing))
    pick: NDArray[np.int64] | list[int] = rng.choice(len(missing), size=k, replace=False) if k else []
    return network_from_edge_list(n, tree + [missing[int(p)] for p in pick], f"random:{n}:{k}")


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


def draw_cone(rng: np.random.Generator, shape: tuple[int, ...], alpha: float, *,
              center: np.ndarray | None = None) -> np.ndarray:
    """Rotations ``center @ exp(theta n)``, theta uniform in [0, alpha], n uniform."""
    theta = rng.uniform(0.0, alpha, size=shape)
    E = so3.exp(theta[..., None] * draw_unit_vectors(rng, shape))
    return E if center is None else np.asarray(center) @ E


def draw_trig_signal(rng: np.random.Generator, shape: tuple[int, ...] = (), *, order: int = 3,
                     amplitude: float = 2.0, max_frequency: float = 3.0) -> TrigSignal:
    """A batch of trigonometric polynomials, batch ``shape``, common base frequency."""
    c0 = rng.uniform(-amplitude, amplitude, tuple(shape) + (3,))
    a = rng.uniform(-amplitude, amplitude, tuple(shape) + (order, 3)) / max(1, order)
    b = rng.uniform(-amplitude, amplitude, tuple(shape) + (order, 3)) / max(1, order)
    return TrigSignal(c0=c0, a=a, b=b, nu=float(rng.uniform(0.1, max_frequency)))
