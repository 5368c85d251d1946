"""Validated undirected connected graphs with index arrays for vectorised neighbour sums.

Nodes are labelled ``1..n`` at the edges of the toolkit (TOML, CLI, reports), as in the
paper, and ``0..n-1`` inside arrays.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Iterable

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from ..errors import GraphError

__all__ = ["Network", "network_from", "named_topology", "TOPOLOGY_HELP", "PAPER_TREE_EDGES"]

#: Our reading of the paper's Fig. 1 (labels 1..6); the printed figure is not legible.
PAPER_TREE_EDGES: tuple[tuple[int, int], ...] = ((1, 2), (1, 5), (5, 6), (2, 3), (2, 4))

TOPOLOGY_HELP = (
    "paper-tree, path:n, star:n, ring:n, complete:n, wheel:n, random:n:c[:seed] "
    "(connected, c independent cycles)"
)


@dataclass(frozen=True, eq=False)
class Network:
    """An undirected, connected, simple graph on nodes ``0..n-1``.

    Attributes
    ----------
    n : int
        number of nodes (bodies).
    edges : ndarray, shape (E, 2)
        undirected edges ``(i, j)``, zero-based, in the order given (named topologies: sorted).
    src, dst : ndarray, shape (2E,)
        the ordered pairs of the paper's double sums ``sum_i sum_{j in N_i}``: each edge
        appears twice, as ``(i, j)`` and ``(j, i)``; ``src`` is ``i``, ``dst`` is ``j``.
    degrees : ndarray, shape (n,)
        ``|N_i|``.
    scatter : ndarray, shape (n, 2E)
        ``scatter[i, e] = 1`` where ``src[e] == i``: ``scatter @ x_e`` sums ordered-pair
        terms into per-node sums ``sum_{j in N_i} x_ij``.
    name : str
        how the graph was specified (for reports).
    """

    n: int
    edges: NDArray[np.int64]
    name: str = ""
    src: NDArray[np.int64] = field(init=False, repr=False)
    dst: NDArray[np.int64] = field(init=False, repr=False)
    degrees: NDArray[np.int64] = field(init=False, repr=False)
    scatter: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        e = np.asarray(self.edges, dtype=np.int64)
        src = np.concatenate([e[:, 0], e[:, 1]])
        dst = np.concatenate([e[:, 1], e[:, 0]])
        order = np.lexsort((dst, src))
        src, dst = src[order], dst[order]
        scatter = np.zeros((self.n, src.size))
        scatter[src, np.arange(src.size)] = 1.0
        for arr in (e, src, dst, scatter):
            arr.setflags(write=False)
        object.__setattr__(self, "edges", e)
        object.__setattr__(self, "src", src)
        object.__setattr__(self, "dst", dst)
        deg = np.bincount(src, minlength=self.n).astype(np.int64)
        deg.setflags(write=False)
        object.__setattr__(self, "degrees", deg)
        object.__setattr__(self, "scatter", scatter)

    @property
    def n_edges(self) -> int:
        return int(self.edges.shape[0])

    @property
    def is_tree(self) -> bool:
        return self.n_edges == self.n - 1

    @property
    def cycle_rank(self) -> int:
        """Number of independent cycles, ``|E| - n + 1``."""
        return self.n_edges - self.n + 1

    def neighbours(self, i: int) -> NDArray[np.int64]:
        return self.dst[self.src == i]

    def edge_labels(self) -> list[list[int]]:
        """Edges with 1-based labels, as in the paper and the TOML files."""
        return [[int(a) + 1, int(b) + 1] for a, b in self.edges]

    def to_networkx(self) -> nx.Graph:
        g = nx.Graph()
        g.add_nodes_from(range(self.n))
        g.add_edges_from((int(a), int(b)) for a, b in self.edges)
        return g

    def neighbour_sum(self, x: NDArray[np.float64]) -> NDArray[np.float64]:
        """``sum_{j in N_i} x_ij`` for per-ordered-pair values ``x`` of shape ``(..., 2E, k)``.

        Returns shape ``(..., n, k)``.
        """
        return np.matmul(self.scatter, x)

    def __repr__(self) -> str:
        return f"Network(n={self.n}, edges={self.edge_labels()}, name={self.name!r})"


def _from_edge_list(edges: Iterable, *, n: int | None, one_based: bool, name: str) -> Network:
    try:
        e = np.array([[int(a), int(b)] for a, b in (tuple(x) for x in edges)], dtype=np.int64).reshape(-1, 2)
    except (TypeError, ValueError) as exc:
        raise GraphError(f"edges must be a list of [i, j] integer pairs ({exc})") from None
    if one_based:
        if e.size and e.min() < 1:
            raise GraphError(f"node labels are 1..n; got label {int(e.min())}")
        e = e - 1
    if e.size == 0:
        if n == 1:
            raise GraphError("a network needs at least 2 bodies")
        raise GraphError("the graph has no edges")
    for a, b in e:
        if a == b:
            lab = a + 1 if one_based else a
            raise GraphError(f"self-loop at node {lab}: the graph must be simple")
    nn = int(e.max()) + 1 if n is None else n
    if e.max() >= nn:
        raise GraphError(f"edge refers to node {int(e.max()) + (1 if one_based else 0)} but n = {nn}")
    lo, hi = np.minimum(e[:, 0], e[:, 1]), np.maximum(e[:, 0], e[:, 1])
    und = np.stack([lo, hi], axis=1)
    uniq = np.unique(und, axis=0)
    if uniq.shape[0] != und.shape[0]:
        raise GraphError("duplicate edge in the edge list (an undirected edge may appear once)")
    g = nx.Graph()
    g.add_nodes_from(range(nn))
    g.add_edges_from(map(tuple, uniq.tolist()))
    if nn < 2:
        raise GraphError("a network needs at least 2 bodies")
    if not nx.is_connected(g):
        comps = [sorted(int(x) + (1 if one_based else 0) for x in c) for c in nx.connected_components(g)]
        raise GraphError(f"the graph is disconnected: components {comps}")
    return Network(n=nn, edges=uniq, name=name)


def network_from(spec, *, n: int | None = None, one_based: bool = True, rng=None) -> Network:
    """Build a validated :class:`Network`.

    Parameters
    ----------
    spec : str | networkx.Graph | Network | sequence of pairs
        a topology name (see :func:`named_topology`), an undirected networkx graph
        (nodes relabelled in sorted order), or an edge list (1-based labels by default).
    n : int, optional
        number of nodes for an edge list (default: the largest label).
    one_based : bool
        whether edge-list labels start at 1 (the paper's convention).

    Raises
    ------
    GraphError
        directed, disconnected, self-looped, empty or multi-edged graphs.
    """
    if isinstance(spec, Network):
        return spec
    if isinstance(spec, str):
        return named_topology(spec, rng=rng)
    if isinstance(spec, nx.Graph):
        if spec.is_directed():
            raise GraphError("the graph is directed; the paper's law needs an undirected graph")
        if spec.is_multigraph():
            raise GraphError("the graph is a multigraph; it must be simple")
        nodes = sorted(spec.nodes())
        if len(nodes) < 2:
            raise GraphError("a network needs at least 2 bodies")
        index = {v: k for k, v in enumerate(nodes)}
        edges = [(index[a], index[b]) for a, b in spec.edges()]
        return _from_edge_list(edges, n=len(nodes), one_based=False, name="networkx")
    return _from_edge_list(spec, n=n, one_based=one_based, name="edges")


def _parse_int(text: str, what: str, spec: str, minimum: int) -> int:
    try:
        v = int(text)
    except ValueError:
        raise GraphError(f"topology {spec!r}: {what} must be an integer, got {text!r}") from None
    if v < minimum:
        raise GraphError(f"topology {spec!r}: {what} must be >= {minimum}, got {v}")
    return v


def random_connected(n: int, cycles: int, rng: np.random.Generator | int | None) -> list[tuple[int, int]]:
    """A uniformly random labelled tree on n nodes (Pruefer code) plus ``cycles`` random extra edges.

    The result is connected and has exactly ``cycles`` independent cycles.
    """
    rng = np.random.default_rng(rng)
    max_extra = n * (n - 1) // 2 - (n - 1)
    if cycles > max_extra:
        raise GraphError(f"random:{n}:{cycles}: at most {max_extra} independent cycles fit on {n} nodes")
    if n == 2:
        tree = [(0, 1)]
    else:
        prufer = rng.integers(0, n, size=n - 2).tolist()
        tree = [tuple(sorted(e)) for e in nx.from_prufer_sequence(prufer).edges()]
    present = set(tree)
    missing = [(a, b) for a in range(n) for b in range(a + 1, n) if (a, b) not in present]
    pick = rng.choice(len(missing), size=cycles, replace=False) if cycles else []
    return sorted(tree + [missing[int(k)] for k in pick])


def named_topology(spec: str, *, rng=None) -> Network:
    """Named topologies: ``paper-tree``, ``path:n``, ``star:n``, ``ring:n``, ``complete:n``,
    ``wheel:n`` (hub plus a ring of n-1), ``random:n:c`` or ``random:n:c:seed``.

    ``random:n:c`` draws from ``rng`` (a Generator or seed); with no ``rng`` and no seed in
    the name the seed is 0, so a name alone is always reproducible.
    """
    parts = spec.strip().split(":")
    kind = parts[0]
    if kind == "paper-tree":
        if len(parts) != 1:
            raise GraphError(f"topology {spec!r}: paper-tree takes no parameters")
        return Network(n=6, edges=np.array(PAPER_TREE_EDGES) - 1, name="paper-tree")
    if kind in ("path", "star", "ring", "complete", "wheel"):
        if len(parts) != 2:
            raise GraphError(f"topology {spec!r}: expected {kind}:n")
        minimum = {"path": 2, "star": 2, "ring": 3, "complete": 2, "wheel": 4}[kind]
        n = _parse_int(parts[1], "n", spec, minimum)
        if kind == "path":
            edges = [(i, i + 1) for i in range(n - 1)]
        elif kind == "star":
            edges = [(0, i) for i in range(1, n)]
        elif kind == "ring":
            edges = [(i, (i + 1) % n) for i in range(n)]
        elif kind == "complete":
            edges = [(i, j) for i in range(n) for j in range(i + 1, n)]
        else:  # wheel: hub 0, rim 1..n-1
            m = n - 1
            edges = [(0, i) for i in range(1, n)] + [(1 + i, 1 + (i + 1) % m) for i in range(m)]
        edges = sorted(tuple(sorted(e)) for e in edges)
        return Network(n=n, edges=np.array(edges, dtype=np.int64), name=spec)
    if kind == "random":
        if len(parts) not in (3, 4):
            raise GraphError(f"topology {spec!r}: expected random:n:c or random:n:c:seed")
        n = _parse_int(parts[1], "n", spec, 2)
        c = _parse_int(parts[2], "c (number of independent cycles)", spec, 0)
        if len(parts) == 4:
            rng = _parse_int(parts[3], "seed", spec, 0)
        elif rng is None:
            rng = 0
        edges = random_connected(n, c, rng)
        return Network(n=n, edges=np.array(edges, dtype=np.int64), name=spec)
    raise GraphError(f"unknown topology {spec!r}; known: {TOPOLOGY_HELP}")
