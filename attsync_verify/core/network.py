"""Validated undirected connected graphs in CSR form: O(n + |E|) memory, neighbour sums by segments.

Nodes are labelled ``1..n`` at the edges of the toolkit (TOML, CLI, reports), as in the
paper, and ``0..n-1`` inside arrays.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field

import networkx as nx
import numpy as np
import scipy.sparse as sp
from numpy.typing import ArrayLike, NDArray
from scipy.sparse.csgraph import connected_components

from ..errors import GraphError, ShapeError

__all__ = ["Network", "network_from", "named_topology", "pair_operator", "sum_by_source", "TOPOLOGY_HELP",
           "PAPER_TREE_EDGES"]

#: Our reading of the paper's Fig. 1 (labels 1..6); the printed figure is not legible.
PAPER_TREE_EDGES: tuple[tuple[int, int], ...] = ((1, 2), (1, 5), (5, 6), (2, 3), (2, 4))

TOPOLOGY_HELP = (
    "paper-tree, path:n, star:n, ring:n, complete:n, wheel:n, random:n:c[:seed] "
    "(connected, c independent cycles)"
)


@dataclass(frozen=True, eq=False)
class Network:
    """An undirected, connected, simple graph on nodes ``0..n-1``, stored in O(n + |E|).

    Attributes
    ----------
    n : int
        number of nodes (bodies).
    edges : ndarray, shape (E, 2)
        undirected edges ``(i, j)``, zero-based, in the order given (named topologies: sorted).
    src, dst : ndarray, shape (2E,)
        the ordered pairs of the paper's double sums ``sum_i sum_{j in N_i}``: each edge
        appears twice, as ``(i, j)`` and ``(j, i)``; ``src`` is ``i``, ``dst`` is ``j``, sorted
        by ``src`` then ``dst``.
    indptr : ndarray, shape (n + 1,)
        CSR row pointers: the pairs of node ``i`` are ``indptr[i]:indptr[i + 1]`` (so ``dst``
        is the CSR column index array and ``dst[indptr[i]:indptr[i + 1]]`` lists ``N_i``).
    degrees : ndarray, shape (n,)
        ``|N_i|``.
    name : str
        how the graph was specified (for reports).

    Examples
    --------
    >>> net = Network(n=3, edges=np.array([[0, 1], [1, 2]]))
    >>> net.src.tolist(), net.dst.tolist(), net.indptr.tolist()
    ([0, 1, 1, 2], [1, 0, 2, 1], [0, 1, 3, 4])
    """

    n: int
    edges: NDArray[np.int64]
    name: str = ""
    src: NDArray[np.int64] = field(init=False, repr=False)
    dst: NDArray[np.int64] = field(init=False, repr=False)
    indptr: NDArray[np.int64] = field(init=False, repr=False)
    degrees: NDArray[np.int64] = field(init=False, repr=False)
    # the neighbour sums as CSR operators, built in __post_init__ (see pair_sum, neighbour_sum)
    _pair_op: sp.csr_matrix = field(init=False, repr=False)
    _adj_op: sp.csr_matrix = field(init=False, repr=False)

    def __post_init__(self) -> None:
        e = np.asarray(self.edges, dtype=np.int64)
        src = np.concatenate([e[:, 0], e[:, 1]])
        dst = np.concatenate([e[:, 1], e[:, 0]])
        order = np.lexsort((dst, src))
        src, dst = np.ascontiguousarray(src[order]), np.ascontiguousarray(dst[order])
        deg = np.bincount(src, minlength=self.n).astype(np.int64)
        indptr = np.zeros(self.n + 1, dtype=np.int64)
        np.cumsum(deg, out=indptr[1:])
        # the sums as CSR operators (scipy's row loop adds a row's terms in order, from 0): pairs
        # -> nodes (n x 2E) and neighbours -> nodes (n x n, the adjacency in CSR form)
        ones = np.ones(src.size)
        object.__setattr__(self, "_pair_op", pair_operator(src, self.n))
        object.__setattr__(self, "_adj_op", sp.csr_matrix((ones, dst, indptr), shape=(self.n, self.n)))
        for arr in (e, src, dst, indptr, deg):
            arr.setflags(write=False)
        object.__setattr__(self, "edges", e)
        object.__setattr__(self, "src", src)
        object.__setattr__(self, "dst", dst)
        object.__setattr__(self, "indptr", indptr)
        object.__setattr__(self, "degrees", deg)

    @property
    def n_edges(self) -> int:
        """Number of undirected edges ``|E|``.

        Examples
        --------
        >>> named_topology("ring:5").n_edges
        5
        """
        return int(self.edges.shape[0])

    @property
    def is_tree(self) -> bool:
        """Whether the graph is a tree (``|E| = n - 1``; it is connected by construction).

        Examples
        --------
        >>> named_topology("paper-tree").is_tree, named_topology("ring:4").is_tree
        (True, False)
        """
        return self.n_edges == self.n - 1

    @property
    def cycle_rank(self) -> int:
        """Number of independent cycles, ``|E| - n + 1``.

        Examples
        --------
        >>> named_topology("wheel:5").cycle_rank
        4
        """
        return self.n_edges - self.n + 1

    def neighbours(self, i: int) -> NDArray[np.int64]:
        """The neighbours ``N_i`` of node ``i`` (zero-based, sorted).

        Parameters
        ----------
        i : int
            a node, ``0 <= i < n``.

        Returns
        -------
        ndarray, shape (|N_i|,)

        Examples
        --------
        >>> named_topology("paper-tree").neighbours(1).tolist()
        [0, 2, 3]
        """
        return self.dst[self.indptr[i]:self.indptr[i + 1]]

    def edge_labels(self) -> list[list[int]]:
        """Edges with 1-based labels, as in the paper and the TOML files.

        Returns
        -------
        list of [i, j] pairs

        Examples
        --------
        >>> named_topology("path:3").edge_labels()
        [[1, 2], [2, 3]]
        """
        return [[int(a) + 1, int(b) + 1] for a, b in self.edges]

    def to_networkx(self) -> nx.Graph:
        """The graph as a ``networkx.Graph`` on nodes ``0..n-1``.

        Returns
        -------
        networkx.Graph

        Examples
        --------
        >>> named_topology("star:4").to_networkx().number_of_edges()
        3
        """
        g = nx.Graph()
        g.add_nodes_from(range(self.n))
        g.add_edges_from((int(a), int(b)) for a, b in self.edges)
        return g

    @property
    def adjacency(self) -> sp.csr_matrix:
        """The adjacency matrix in CSR form (``n x n``, ones; rows in ``indptr``/``dst`` order): a copy
        of the operator behind :meth:`neighbour_sum`, for graph algorithms (shortest paths, orderings).

        Examples
        --------
        >>> named_topology("path:3").adjacency.toarray().tolist()
        [[0.0, 1.0, 0.0], [1.0, 0.0, 1.0], [0.0, 1.0, 0.0]]
        """
        return self._adj_op.copy()

    def pair_sum(self, x: ArrayLike, *, axis: int = -2) -> NDArray[np.float64]:
        """``sum_{j in N_i} x_ij`` for values ``x_ij`` given per ordered pair (``src``/``dst`` order).

        The one neighbour-sum implementation of the package: a CSR operator (O(n + |E|) time and
        memory, no dense matrix). Each node's terms are added one after the other in ``dst``
        order, starting from 0, exactly as the compiled time loop adds its CSR rows.

        Parameters
        ----------
        x : array_like, shape (..., 2E, ...)
            one value per ordered pair along ``axis``.
        axis : int
            the pair axis (default -2: ``(..., 2E, k)``).

        Returns
        -------
        ndarray
            ``x`` with the pair axis replaced by the node axis (length ``n``).

        Examples
        --------
        >>> net = named_topology("path:3")
        >>> net.pair_sum(np.arange(4.0)[:, None]).ravel().tolist()
        [0.0, 3.0, 3.0]
        """
        x = np.asarray(x, dtype=np.float64)
        ax = axis % x.ndim
        if x.shape[ax] != self.src.size:
            raise ShapeError(f"Expected {self.src.size} ordered-pair values along axis {axis}, got shape {x.shape}")
        return _apply(self._pair_op, x, ax)

    def neighbour_sum(self, x: ArrayLike, *, axis: int = -2) -> NDArray[np.float64]:
        """``sum_{j in N_i} x_j`` for per-node values ``x_j``: :meth:`pair_sum` of ``x[dst]``.

        Parameters
        ----------
        x : array_like, shape (..., n, ...)
            one value per node along ``axis``.
        axis : int
            the node axis (default -2: ``(..., n, k)``; use -3 for matrices ``(..., n, 3, 3)``).

        Returns
        -------
        ndarray, same shape as ``x``

        Examples
        --------
        >>> named_topology("ring:4").neighbour_sum(np.array([[1.0], [2.0], [4.0], [8.0]])).ravel().tolist()
        [10.0, 5.0, 10.0, 5.0]
        """
        x = np.asarray(x, dtype=np.float64)
        ax = axis % x.ndim
        if x.shape[ax] != self.n:
            raise ShapeError(f"Expected {self.n} node values along axis {axis}, got shape {x.shape}")
        return _apply(self._adj_op, x, ax)  # = pair_sum(x[dst]): the same additions in the same order

    def __repr__(self) -> str:
        return f"Network(n={self.n}, edges={self.edge_labels()}, name={self.name!r})"


def pair_operator(src: ArrayLike, n: int) -> sp.csr_matrix:
    """The CSR operator ``(n, P)`` that sums values given per pair by the pair's source node: row
    ``i`` holds the pairs with ``src == i``, in their given order (scipy adds a row's terms in order,
    from 0). :class:`Network` builds its :meth:`~Network.pair_sum` from it; any other set of pairs
    (one direction of each edge, say) uses it through :func:`sum_by_source`.

    Parameters
    ----------
    src : array_like of int, shape (P,)
        the source node of every pair.
    n : int
        the number of nodes.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (n, P)

    Examples
    --------
    >>> pair_operator([1, 0, 1], 2).toarray().tolist()
    [[0.0, 1.0, 0.0], [1.0, 0.0, 1.0]]
    """
    src = np.asarray(src, dtype=np.int64)
    if src.size and (src.min() < 0 or src.max() >= n):
        raise ShapeError(f"pair sources must be node indices 0..{n - 1}")
    indptr = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
    return sp.csr_matrix((np.ones(src.size), np.argsort(src, kind="stable"), indptr), shape=(n, src.size))


def sum_by_source(x: ArrayLike, src: ArrayLike, n: int, *, axis: int = -2) -> NDArray[np.float64]:
    """``sum_{p: src_p = i} x_p`` per node ``i``, for values given per pair along ``axis``: the same
    CSR sums as :meth:`Network.pair_sum`, for an arbitrary list of pairs.

    Examples
    --------
    >>> sum_by_source(np.array([[1.0], [2.0], [4.0]]), [1, 0, 1], 2).ravel().tolist()
    [2.0, 5.0]
    """
    x = np.asarray(x, dtype=np.float64)
    ax = axis % x.ndim
    src = np.asarray(src, dtype=np.int64)
    if x.shape[ax] != src.size:
        raise ShapeError(f"Expected {src.size} pair values along axis {axis}, got shape {x.shape}")
    return _apply(pair_operator(src, n), x, ax)


def _apply(op, x: NDArray[np.float64], ax: int) -> NDArray[np.float64]:
    """``op @ x`` along axis ``ax`` (the other axes are columns)."""
    if ax == 0:
        return (op @ x.reshape(x.shape[0], -1)).reshape((op.shape[0],) + x.shape[1:])
    rest = tuple(range(ax)) + tuple(range(ax + 1, x.ndim))
    xt = x.transpose((ax,) + rest)
    y = (op @ xt.reshape(xt.shape[0], -1)).reshape((op.shape[0],) + xt.shape[1:])
    return y.transpose(tuple(range(1, ax + 1)) + (0,) + tuple(range(ax + 1, x.ndim)))


def _label(v: object, k: int, pair: object) -> int:
    """An edge label: an integer (not a bool, a float or a string), naming the entry otherwise."""
    from ..limits import CAPS, clip

    if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
        raise GraphError(f"edge {k + 1} {clip(pair)}: labels must be integers, got {clip(v)}")
    if abs(int(v)) > CAPS["bodies"]:
        raise GraphError(f"edge {k + 1} {clip(pair)}: label {clip(v)} is beyond the supported {CAPS['bodies']} bodies")
    return int(v)


def _from_edge_list(edges: Iterable, *, n: int | None, one_based: bool, name: str) -> Network:
    from ..limits import CAPS, clip

    if isinstance(edges, (str, bytes)):
        raise GraphError(f"edges must be a list of [i, j] integer pairs, got {clip(edges)}")
    rows: list[list[int]] = []
    try:
        for k, x in enumerate(edges):
            if len(rows) >= CAPS["edges"]:
                raise GraphError(f"more than the supported {CAPS['edges']} edges")
            if isinstance(x, (str, bytes, dict)) or len(x) != 2:
                raise GraphError(f"edge {k + 1} must be an [i, j] pair, got {clip(x)}")
            a, b = tuple(x)
            rows.append([_label(a, k, x), _label(b, k, x)])
    except TypeError:
        raise GraphError(f"edges must be a list of [i, j] integer pairs, got {clip(edges)}") from None
    e = np.array(rows, dtype=np.int64).reshape(-1, 2)
    if not one_based and e.size and e.min() < 0:
        raise GraphError(f"node indices are 0..n-1; got index {int(e.min())}")
    top_label = int(e.max()) + (0 if one_based else 1) if e.size else 0
    if n is None and top_label > e.shape[0] + 1 and top_label > 1000:  # refused before an n x n allocation
        top = int(e.max())
        raise GraphError(f"the graph is disconnected: label {top} needs at least {top - 1} edges to reach it, "
                         f"and there are {e.shape[0]} (labels are 1..n)")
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
        seen: set[tuple[int, int]] = set()
        for a, b in und.tolist():
            if (a, b) in seen:
                o = 1 if one_based else 0
                raise GraphError(f"duplicate edge [{a + o}, {b + o}] in the edge list (an undirected edge may "
                                 f"appear once)")
            seen.add((a, b))
    if nn < 2:
        raise GraphError("a network needs at least 2 bodies")
    adj = sp.coo_matrix((np.ones(uniq.shape[0]), (uniq[:, 0], uniq[:, 1])), shape=(nn, nn))
    k, label = connected_components(adj, directed=False)
    if k > 1:
        first: dict[int, list[int]] = {}
        for node, c in enumerate(label.tolist()):
            first.setdefault(c, []).append(node + (1 if one_based else 0))
        from ..limits import cut

        raise GraphError(cut(f"the graph is disconnected (labels are 1..n): components {list(first.values())}",
                             240))
    return Network(n=nn, edges=uniq, name=name)


def network_from(spec: str | Network | nx.Graph | Iterable[Iterable[int]], *, n: int | None = None,
                 one_based: bool = True, rng: np.random.Generator | int | None = None) -> Network:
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

    rng : numpy.random.Generator or int, optional
        for ``random:n:c`` names without a seed.

    Returns
    -------
    Network

    Raises
    ------
    GraphError
        directed, disconnected, self-looped, empty or multi-edged graphs.

    Examples
    --------
    >>> network_from([(1, 2), (2, 3), (3, 1)]).n_edges
    3
    >>> network_from([(1, 2), (3, 4)])
    Traceback (most recent call last):
    ...
    attsync_verify.errors.GraphError: the graph is disconnected (labels are 1..n): components [[1, 2], [3, 4]]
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
    from ..limits import CAPS, clip

    if len(text) > 30:
        raise GraphError(f"topology {clip(spec)}: {what} has {len(text)} digits, more than any supported size")
    try:
        v = int(text)
    except ValueError:
        raise GraphError(f"topology {clip(spec)}: {what} must be an integer, got {clip(text)}") from None
    if v < minimum:
        raise GraphError(f"topology {clip(spec)}: {what} must be >= {minimum}, got {v}")
    if what == "n" and v > CAPS["bodies"]:
        raise GraphError(f"topology {clip(spec)}: {v} bodies, more than the supported {CAPS['bodies']}")
    return v


def random_connected(n: int, cycles: int, rng: np.random.Generator | int | None) -> list[tuple[int, int]]:
    """A uniformly random labelled tree on n nodes (Pruefer code) plus ``cycles`` random extra edges.

    The result is connected and has exactly ``cycles`` independent cycles. The extra edges
    are ``rng.choice(M, cycles, replace=False)``-th entries of the lexicographic list of the
    ``M`` node pairs that are not tree edges; the entries are computed from their index, so
    the list itself is never built (O(n + cycles) memory).

    Parameters
    ----------
    n : int
        number of nodes (>= 2).
    cycles : int
        number of independent cycles (extra edges), at most ``n (n - 1) / 2 - (n - 1)``.
    rng : numpy.random.Generator or int or None
        the random source (a seed makes the graph reproducible).

    Returns
    -------
    list of (i, j) pairs, zero-based, ``i < j``, sorted

    Examples
    --------
    >>> len(random_connected(8, 2, 0))
    9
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
    if not cycles:
        return sorted(tree)
    pick = np.asarray(rng.choice(max_extra, size=cycles, replace=False), dtype=np.int64)
    # linear index of the pair (a, b), a < b, in lexicographic order: start[a] + (b - a - 1)
    start = np.concatenate([[0], np.cumsum(np.arange(n - 1, 0, -1, dtype=np.int64))])
    t = np.array(tree, dtype=np.int64)
    taken = np.sort(start[t[:, 0]] + t[:, 1] - t[:, 0] - 1)
    # the k-th index not taken is k + #{taken indices before it}
    lin = pick + np.searchsorted(taken - np.arange(taken.size), pick, side="right")
    a = np.searchsorted(start, lin, side="right") - 1
    b = lin - start[a] + a + 1
    return sorted(tree + [(int(x), int(y)) for x, y in zip(a, b, strict=True)])


def named_topology(spec: str, *, rng: np.random.Generator | int | None = None) -> Network:
    """Named topologies: ``paper-tree``, ``path:n``, ``star:n``, ``ring:n``, ``complete:n``,
    ``wheel:n`` (hub plus a ring of n-1), ``random:n:c`` or ``random:n:c:seed``.

    ``random:n:c`` draws from ``rng`` (a Generator or seed); with no ``rng`` and no seed in
    the name the seed is 0, so a name alone is always reproducible.

    Parameters
    ----------
    spec : str
        the name (see :data:`TOPOLOGY_HELP`).
    rng : numpy.random.Generator or int, optional

    Returns
    -------
    Network

    Raises
    ------
    GraphError
        an unknown name or invalid parameters.

    Examples
    --------
    >>> net = named_topology("wheel:5")
    >>> net.n, net.n_edges, net.degrees.tolist()
    (5, 8, [4, 3, 3, 3, 3])
    """
    from ..limits import check_network_size, clip, did_you_mean, topology_size

    parts = spec.strip().split(":")
    kind = parts[0]
    size = topology_size(spec)
    if size is not None and kind != "paper-tree" and size[0] >= 2 and size[1] >= 0:
        check_network_size(*size, what=f"topology {spec}")  # before any edge is built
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
        edges = sorted((min(a, b), max(a, b)) for a, b in edges)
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
    raise GraphError(f"unknown topology {clip(spec)}{did_you_mean(kind, _KINDS)}; known: {TOPOLOGY_HELP}")


_KINDS = ("paper-tree", "path", "star", "ring", "complete", "wheel", "random")
