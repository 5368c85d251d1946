"""The graph quantities behind the certificates' thresholds (docs/certificates.md, sections 2-3).

``h(L) = L (1 - cos(pi/(2L)))``; the diameter, radius and centre; and the level-set values
``u(i, l) = min { sum_edges (1 - cos(p_a - p_b)) : p in [0, pi/2]^V, p_i = 0, p_l = pi/2 }``, the infimum of the
potential ``U = sum_edges (1 - cos theta_e)`` over the attitudes with ``angle(R_l^T R_i) >= 90 deg`` (attained
about one axis). The program is convex; :func:`level_set_table` solves it for all pairs at once by a projected
Newton method and returns the Frank-Wolfe lower bound ``F(p) - gap(p)`` (rigorous for a convex problem). Trees
have the closed form ``u(i, l) = h(dist(i, l))``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.network import Network

__all__ = ["LEVEL_MAX_N", "HALF_PI", "h_path", "LevelSetTable", "level_set_table", "GraphBounds", "graph_bounds"]

FloatArray = NDArray[np.float64]
HALF_PI = 0.5 * np.pi
#: the level-set program is solved for graphs up to this size (n (n - 1)/2 programs of n variables)
LEVEL_MAX_N = 48


def h_path(L: ArrayLike) -> FloatArray:
    """``h(L) = L (1 - cos(pi/(2L))) = 2 L sin^2(pi/(4L))``: the least ``sum_e (1 - cos theta_e)`` over a
    path of L edges whose angles add up to at least 90 deg (Jensen; docs/certificates.md, section 2).

    Parameters
    ----------
    L : array_like of int >= 1

    Returns
    -------
    ndarray

    Examples
    --------
    >>> h_path([1, 2, 4]).round(6).tolist()
    [1.0, 0.585786, 0.304482]
    """
    L = np.asarray(L, dtype=float)
    return 2.0 * L * np.sin(np.pi / (4.0 * L)) ** 2


# ----------------------------------------------------------------------------- graph quantities
def _distances(network: Network) -> NDArray[np.int64]:
    from scipy.sparse.csgraph import shortest_path

    return shortest_path(network.adjacency, unweighted=True, directed=False).astype(np.int64)


def _eccentricities(network: Network, chunk: int = 256) -> NDArray[np.int64]:
    from scipy.sparse.csgraph import shortest_path

    n, A = network.n, network.adjacency
    out = np.empty(n, dtype=np.int64)
    for a in range(0, n, chunk):
        idx = np.arange(a, min(n, a + chunk))
        out[idx] = shortest_path(A, unweighted=True, directed=False, indices=idx).max(axis=1).astype(np.int64)
    return out


def _bipartite(network: Network) -> bool:
    import networkx as nx

    return bool(nx.is_bipartite(network.to_networkx()))


def _F_grad(P: FloatArray, Bi: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray]:
    """``F = sum_e (1 - cos d_e)``, its gradient and the edge weights ``cos d_e`` (``d = P Bi^T``)."""
    d = P @ Bi.T
    return np.sum(1.0 - np.cos(d), axis=-1), np.sin(d) @ Bi, np.cos(d)


def _gap(P: FloatArray, g: FloatArray, fixed: NDArray[np.bool_]) -> FloatArray:
    gp = np.maximum(g * P, -g * (HALF_PI - P))
    return np.sum(np.where(fixed, 0.0, gp), axis=-1)


@dataclass(frozen=True, eq=False)
class LevelSetTable:
    """The level-set values of every pair (:func:`level_set_table`).

    ``lower`` (n, n): the certified lower bound ``F - gap`` (the value the thresholds use; diagonal inf);
    ``attained`` (n, n): ``F`` at the computed minimiser (an attitude configuration about one axis with
    ``angle(R_l^T R_i) = 90 deg`` exactly); ``p`` (n, n, n): that minimiser's angles ``p[i, l]``;
    ``max_gap``: the largest ``attained - lower``; ``iterations``: Newton steps taken.
    """

    lower: FloatArray
    attained: FloatArray
    p: FloatArray = field(repr=False)
    max_gap: float
    iterations: int


def level_set_table(network: Network, *, max_iter: int = 200) -> LevelSetTable:
    """``u(i, l)`` for every pair: the least potential ``U = sum_edges (1 - cos theta_e)`` of attitudes with
    ``angle(R_l^T R_i) >= 90 deg`` (module docstring), by a batched projected Newton method.

    Parameters
    ----------
    network : Network
    max_iter : int

    Returns
    -------
    LevelSetTable

    Examples
    --------
    >>> from attsync_verify.core.network import network_from
    >>> tab = level_set_table(network_from("ring:5"))
    >>> round(float(tab.lower[0, 2]), 9) == round(float(h_path(2) + h_path(3)), 9)
    True
    """
    n = network.n
    iu = np.triu_indices(n, k=1)
    Bp = iu[0].size
    eu, ev = network.edges[:, 0], network.edges[:, 1]
    Bi = np.zeros((network.n_edges, n))            # signed incidence: d_e = p_u - p_v
    Bi[np.arange(network.n_edges), eu] = 1.0
    Bi[np.arange(network.n_edges), ev] = -1.0
    P = np.full((Bp, n), 0.25 * np.pi)
    rows = np.arange(Bp)
    P[rows, iu[0]] = 0.0
    P[rows, iu[1]] = HALF_PI
    fixed = np.zeros((Bp, n), dtype=bool)
    fixed[rows, iu[0]] = fixed[rows, iu[1]] = True
    diag = np.arange(n)
    iterations = 0
    F, g, w = _F_grad(P, Bi)
    for _ in range(max_iter):
        iterations += 1
        gap = _gap(P, g, fixed)
        if np.all(gap <= 1e-13 * (1.0 + F)):
            break
        eps = 1e-12
        active = fixed | ((P <= eps) & (g > 0)) | ((P >= HALF_PI - eps) & (g < 0))
        H = (Bi.T[None] * w[:, None, :]) @ Bi                  # weighted Laplacian sum_e cos(d_e) b_e b_e^T
        keep = ~active
        H = H * (keep[:, :, None] & keep[:, None, :])          # the reduced Hessian on the free variables,
        H[:, diag, diag] += np.where(active, 1.0, 1e-10)        # identity on the active ones (and a tiny shift)
        D = -np.linalg.solve(H, np.where(active, 0.0, g)[..., None])[..., 0]
        D = np.where(active, 0.0, D)
        step = np.ones(Bp)
        accepted = np.zeros(Bp, dtype=bool)
        newP = P.copy()
        for _ in range(40):
            trial = np.clip(P + step[:, None] * D, 0.0, HALF_PI)
            trial = np.where(fixed, P, trial)
            Ft, _, _ = _F_grad(trial, Bi)
            ok = (Ft <= F + 1e-4 * np.sum(g * (trial - P), axis=-1) + 1e-15) & ~accepted
            newP[ok] = trial[ok]
            accepted |= ok
            if accepted.all():
                break
            step = np.where(accepted, step, 0.5 * step)
        P = newP
        F, g, w = _F_grad(P, Bi)
    gap = _gap(P, g, fixed)
    lower = np.full((n, n), np.inf)
    attained = np.full((n, n), np.inf)
    rounding = 8.0 * np.finfo(float).eps * (network.n_edges + n) * (1.0 + F)
    lower[iu] = lower.T[iu] = F - gap - rounding
    attained[iu] = attained.T[iu] = F
    p = np.zeros((n, n, n))
    p[iu] = P
    p[iu[1], iu[0]] = HALF_PI - P            # the mirror problem (i <-> l) is solved by pi/2 - p
    return LevelSetTable(lower=lower, attained=attained, p=p, max_gap=float(np.max(gap + rounding)) if Bp else 0.0,
                         iterations=iterations)


@dataclass(frozen=True, eq=False)
class GraphBounds:
    """The graph's quantities behind the thresholds (0-based body indices).

    ``U_A``/``U_B`` are None when the level-set program was not solved (``level_reason`` says why);
    ``p_A`` is the single-axis minimiser of ``u`` at ``pair_A`` (a worst-case start for the assumption),
    ``p_B`` that of ``u(root_B, target_B)``.
    """

    n: int
    n_edges: int
    is_tree: bool
    bipartite: bool
    diameter: int
    radius: int
    center: int
    U_A: float | None = None
    pair_A: tuple[int, int] | None = None
    p_A: FloatArray | None = field(default=None, repr=False)
    U_B: float | None = None
    root_B: int | None = None
    target_B: int | None = None
    p_B: FloatArray | None = field(default=None, repr=False)
    level_gap: float | None = None
    level_reason: str = ""


def graph_bounds(network: Network, *, level: bool = True, max_level_n: int = LEVEL_MAX_N) -> GraphBounds:
    """Diameter, radius and the level-set values ``U_A``, ``U_B`` of a network.

    Parameters
    ----------
    network : Network
    level : bool
        solve the level-set program (for ``T2-level`` and ``ball-level``).
    max_level_n : int
        above this many bodies the program is skipped (``level_reason`` says so).

    Returns
    -------
    GraphBounds

    Examples
    --------
    >>> from attsync_verify.core.network import network_from
    >>> gb = graph_bounds(network_from("paper-tree"))
    >>> gb.diameter, gb.radius, gb.center + 1, round(gb.U_A, 6), round(gb.U_B, 6)
    (4, 2, 1, 0.304482, 0.585786)
    """
    n = network.n
    ecc = _eccentricities(network)
    center = int(np.argmin(ecc))

    def base(**level_fields: Any) -> GraphBounds:
        return GraphBounds(n=n, n_edges=network.n_edges, is_tree=network.is_tree, bipartite=_bipartite(network),
                           diameter=int(ecc.max()), radius=int(ecc.min()), center=center, **level_fields)

    if not level:
        return base(level_reason="not computed (level=False)")
    if n > max_level_n:
        return base(level_reason=f"not computed: n = {n} > {max_level_n} bodies ({n * (n - 1) // 2} convex programs)")
    p: FloatArray | None
    if network.is_tree:  # exact closed form: u(i, l) = h(dist(i, l)), attained by a ramp along the path
        dist = _distances(network)
        lower = np.where(np.eye(n, dtype=bool), np.inf, h_path(np.maximum(dist, 1)))
        p = None
        gap = 0.0
    else:
        tab = level_set_table(network)
        lower, p, gap = tab.lower, tab.p, tab.max_gap
    i, k = (int(x) for x in np.unravel_index(int(np.argmin(lower)), lower.shape))
    rowmin = lower.min(axis=1)
    r = int(np.argmax(rowmin))
    tgt = int(np.argmin(lower[r]))

    def config(a: int, b: int) -> FloatArray:
        if p is not None:
            return p[a, b].copy()
        dist = _distances(network)
        L = dist[a, b]
        # ramp along the a-b path: p_v = (pi/2) * clip((d(a, v) - d(b, v) + L) / (2L), 0, 1) is exact on trees
        return HALF_PI * np.clip((dist[a] - dist[b] + L) / (2.0 * L), 0.0, 1.0)

    return base(U_A=float(lower[i, k]), pair_A=(i, k), p_A=config(i, k), U_B=float(rowmin[r]), root_B=r,
                target_B=tgt, p_B=config(r, tgt), level_gap=float(gap))
