"""Theorem 2's all-pairs margin ``min_{i < l} lambda_min(R_l^T R_i + R_i^T R_l)`` in O(n) memory.

For rotations, ``lambda_min(R_l^T R_i + R_i^T R_l) = tr(R_l^T R_i) - 1 = <F_i, F_l> - 1`` with
``F_i`` the 9 entries of ``R_i`` (:mod:`attsync_verify.analysis.theorem2`). This module computes
the per-sample minimum over all ``n (n - 1) / 2`` pairs, and the first pair (row-major ``i < l``)
that attains it, EXACTLY as the dense ``(n, n)`` computation would (the same floating-point
values: one dot-product formula, :func:`pair_dots`), without forming anything of size n^2.

Method: a sound O(n) bound, and the exact pass only where the bound is inconclusive.

* Chordal bound. ``|F_i - F_l| <= |F_i - F_c| + |F_c - F_l|`` for a reference body ``c`` (the
  triangle inequality in R^9, valid for any matrices), and
  ``<F_i, F_l> = (|F_i|^2 + |F_l|^2 - |F_i - F_l|^2) / 2``, so with ``u_i = |F_i - F_c|``:
  ``<F_i, F_l> >= nu_min - (u_i + u_l)^2 / 2`` (``nu_min = min_i |F_i|^2``). The computed dot
  products differ from the exact ones by far less than the slack :data:`SLACK` (relative to the
  magnitudes), which every comparison below includes, so pruning never drops a pair whose
  computed value could be the minimum or tie with it.
* Per sample: the pairs ``(c, l)`` give an actual value (an upper bound of the minimum), and
  the two largest ``u`` a lower bound. Only pairs with ``u_i + u_l >= tau`` (``tau`` from the best
  value so far) can go below the best value; with the bodies sorted by ``u`` those pairs are
  prefixes. The exact pass visits them in a compiled double loop (numba, the rows shared among
  threads) that keeps every pair within the rounding bound :data:`DELTA` of the best value as a
  candidate; the candidates are then evaluated with :func:`pair_dots` itself, so the result has
  the dense computation's bits and its first-pair tie-break. Without numba, or when a sample has
  more candidates than :data:`CAPACITY` (all bodies within about 1e-7 rad of each other), the
  pairs are evaluated with :func:`pair_dots` in chunks of :data:`CHUNK`.
* Across samples (:func:`assumption_minima`): whether the margin is positive at a sample is
  decided by the bounds where they are conclusive; the global minimum is found by
  branch-and-bound over the samples (a sample whose lower bound is above the best value found
  cannot hold the minimum); the last sample is evaluated exactly.

Cost: O(n log n) per sample where the bounds decide; where they cannot (all bodies spread
over large angles, or all within about 1e-7 rad of each other, where rounding decides the
minimum), the exact pass evaluates up to all pairs, O(n^2) time but still O(n) memory.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core.metrics import BLOCK_FLOATS

__all__ = ["pair_dots", "sample_min_margin", "assumption_minima", "CHUNK", "SLACK", "DELTA", "CAPACITY"]

FloatArray = NDArray[np.float64]

#: Pairs per exact evaluation (two gathered (CHUNK, 9) float64 arrays: about 38 MB).
CHUNK = 1 << 18
#: Relative slack of every bound comparison: covers the rounding of the dot products (9
#: products and 8 sums: below 2e-15 relative) and of the bounds themselves, many times over.
SLACK = 1e-12
#: Bound on |compiled dot product - pair_dots| relative to max |F_i|^2 (9 products, 8 sums, two
#: summation orders: 2 x 9 x 2^-53 = 2e-15; five times that).
DELTA = 1e-14
#: Candidates kept per thread by the compiled pass before it falls back to chunks.
CAPACITY = 1 << 16
#: Below this many bodies the exact pass runs on one thread.
THREADED_MIN = 2048
#: Up to this many bodies every pair is evaluated (at most 2016 per sample, in blocks of samples):
#: cheaper than bounding, and the same values.
DENSE_MAX = 64


def pair_dots(Fa: ArrayLike, Fb: ArrayLike) -> FloatArray:
    """``<F_a, F_b>`` over the last axis (broadcasting): THE formula of every pair margin.

    Parameters
    ----------
    Fa, Fb : array_like, shape (..., 9)
        flattened attitudes.

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> float(pair_dots(np.eye(3).ravel(), np.eye(3).ravel()))
    3.0
    """
    return np.einsum("...k,...k->...", np.asarray(Fa, dtype=np.float64), np.asarray(Fb, dtype=np.float64))


def _slack(nu: FloatArray, u: FloatArray) -> float:
    return SLACK * (1.0 + float(np.max(nu)) + float(np.max(u)) ** 2)


def sample_min_margin(F: ArrayLike, *, best: float = np.inf, best_pair: tuple[int, int] = (-1, -1),
                      nu: FloatArray | None = None, u: FloatArray | None = None, c: int = 0
                      ) -> tuple[float, tuple[int, int]]:
    """Exact ``min_{i < l} <F_i, F_l> - 1`` of one sample and its first pair (row-major order).

    Parameters
    ----------
    F : array_like, shape (n, 9)
        the flattened attitudes of one sample (finite).
    best, best_pair : float, (int, int)
        a known value of an actual pair and that pair (optional): the search starts from it.
    nu, u : ndarray, shape (n,), optional
        ``|F_i|^2`` and ``|F_i - F_c|`` if already computed.
    c : int
        the reference body of the bound.

    Returns
    -------
    (float, (int, int))
        the minimum and the first pair ``(i, l)``, ``i < l``, zero-based, that attains it.

    Examples
    --------
    >>> from attsync_verify.core import so3
    >>> R = so3.exp(np.outer([0.0, 0.5, 2.0], [0.0, 0.0, 1.0]))  # angles 0, 0.5, 2 about z
    >>> value, pair = sample_min_margin(R.reshape(3, 9))
    >>> round(value, 12), pair  # 2 cos(2): bodies 0 and 2
    (-0.832293673094, (0, 2))
    """
    F = np.ascontiguousarray(F, dtype=np.float64)
    n = F.shape[0]
    if n < 2:
        return np.inf, (-1, -1)
    if nu is None:
        nu = pair_dots(F, F)
    if u is None:
        u = np.sqrt(pair_dots(F - F[c], F - F[c]))
    eps = _slack(nu, u)
    order = np.argsort(-u, kind="stable")  # descending u
    us = u[order]
    nu_min = float(np.min(nu))
    best_key = (best, min(best_pair), max(best_pair)) if best_pair[0] >= 0 else (np.inf, n, n)

    def tau(key) -> float:
        # a pair can go below (or tie) the best value only if (u_i + u_l)^2 >= 2 (nu_min - 1 - eps - best)
        return float(np.sqrt(max(0.0, 2.0 * (nu_min - 1.0 - eps - key[0]))))

    scan = _compiled_scan()
    if scan is not None:
        done = _scan_candidates(scan, np.ascontiguousarray(F[order].T), us, nu_min, eps, best_key,
                                max(1.0, float(np.max(nu))))
        if done is not None:
            pos_p, pos_q = done
            if pos_p.size:
                best_key = _evaluate(F, order, pos_p, pos_q, best_key)
            return float(best_key[0]), (int(best_key[1]), int(best_key[2]))
    best_key = _chunked(F, order, us, best_key, tau)
    return float(best_key[0]), (int(best_key[1]), int(best_key[2]))


def _chunked(F, order, us, best_key, tau):
    """The exact pass in numpy: candidate pairs (by sorted position) evaluated in chunks; ``tau(best_key)``
    is the bound below which no pair can reach the best value (it carries ``nu_min`` and the slack)."""
    n = us.size
    neg = -us  # ascending
    p = 1  # position in the sorted order; partners are the positions q < p (larger or equal u)
    while p < n:
        t = tau(best_key)
        if us[0] + us[p] < t:  # no partner of p or of any later position can reach the best value
            break
        # positions p..p_end-1 in this chunk, with partners q < min(p, count of u_q >= t - u_p)
        w = slice(p, min(n, p + 4096))
        cnt = np.minimum(np.searchsorted(neg, -(t - us[w]), side="right"), np.arange(w.start, w.stop))
        tot = np.cumsum(cnt)
        p_end = p + max(1, int(np.searchsorted(tot, CHUNK, side="right")))
        cnt = cnt[:p_end - p]
        if cnt.sum() == 0:
            p = p_end
            continue
        if cnt[0] > CHUNK:  # one position with more partners than a chunk: its q-range in pieces
            pos_p = np.full(CHUNK, p)
            for q0 in range(0, int(cnt[0]), CHUNK):
                q = np.arange(q0, min(int(cnt[0]), q0 + CHUNK))
                best_key = _evaluate(F, order, pos_p[:q.size], q, best_key)
            p += 1
            continue
        pos_p = np.repeat(np.arange(p, p_end), cnt)
        starts = np.repeat(np.cumsum(cnt) - cnt, cnt)
        pos_q = np.arange(pos_p.size) - starts
        best_key = _evaluate(F, order, pos_p, pos_q, best_key)
        p = p_end
    return best_key


def _evaluate(F, order, pos_p, pos_q, best_key):
    """Exact values of the pairs at sorted positions ``(pos_p, pos_q)``; the new (value, i, l) best."""
    a, b = order[pos_p], order[pos_q]
    v = pair_dots(F[a], F[b]) - 1.0
    k = int(np.argmin(v))
    vmin = float(v[k])
    if vmin > best_key[0]:
        return best_key
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    tie = np.flatnonzero(v == vmin)
    j = tie[np.lexsort((hi[tie], lo[tie]))[0]]
    cand = (vmin, int(lo[j]), int(hi[j]))
    return cand if (cand[0] < best_key[0] or cand[1:] < best_key[1:]) else best_key


def _compiled_scan():
    """The compiled candidate scan, or None without numba."""
    try:
        from .margins_kernel import scan_pairs
    except ImportError:
        return None
    return scan_pairs


def _scan_candidates(scan, Ft, us, nu_min, eps, best_key, scale):
    """Sorted positions of every pair whose exact value may be the minimum (or tie with it), from
    the compiled pass on ``n_threads`` threads (rows strided among them); None on overflow."""
    from ..sim.kernel import on_threads  # numba is there: ``scan`` is compiled

    n = us.size
    delta = DELTA * scale
    n_threads = 1 if n < THREADED_MIN else _threads()
    bufs = [(np.empty(CAPACITY, dtype=np.int64), np.empty(CAPACITY, dtype=np.int64), np.empty(CAPACITY))
            for _ in range(n_threads)]
    # (best, count, overflow) per thread: None until that thread's scan has returned
    res: list[Any] = [None] * n_threads
    b0 = float(best_key[0])

    def work(t: int) -> None:
        res[t] = scan(Ft, us, nu_min, eps, delta, b0, t, n_threads, bufs[t][0], bufs[t][1], bufs[t][2])

    on_threads(work, n_threads)
    if any(r[2] for r in res):  # overflow
        return None
    final = min([b0] + [r[0] for r in res])  # >= the exact minimum (each is a compiled value + delta)
    ps, qs = [], []
    for (P, Q, V), (_, k, _) in zip(bufs, res, strict=True):
        keep = V[:k] <= final + delta
        ps.append(P[:k][keep])
        qs.append(Q[:k][keep])
    return np.concatenate(ps), np.concatenate(qs)


def _threads() -> int:
    try:
        from ..sim.kernel import default_threads
    except ImportError:  # pragma: no cover
        return 1
    return default_threads()


def _all_pairs(F: FloatArray, out: dict) -> dict:
    """:func:`assumption_minima` for small n: every pair of every sample, blocks of samples."""
    S, n = F.shape[:2]
    iu, il = np.triu_indices(n, k=1)
    step = max(1, BLOCK_FLOATS // (20 * iu.size))
    per_t = np.empty(S)
    first = np.empty(S, dtype=np.int64)
    for a in range(0, S, step):
        Mp = pair_dots(F[a:a + step, iu], F[a:a + step, il]) - 1.0
        first[a:a + step] = np.argmin(Mp, axis=1)
        per_t[a:a + step] = Mp[np.arange(Mp.shape[0]), first[a:a + step]]
    ks = int(np.argmin(per_t))
    out.update(fails=per_t <= 0.0, min_margin=float(per_t[ks]), worst_sample=ks,
               worst_pair=(int(iu[first[ks]]), int(il[first[ks]])), margin_final=float(per_t[-1]), exact_samples=S)
    return out


def assumption_minima(R: ArrayLike) -> dict:
    """What :func:`attsync_verify.analysis.theorem2.assumption_report` needs of the all-pairs margin,
    exactly, in O(S n) memory (the size of ``R``).

    Parameters
    ----------
    R : array_like, shape (S, n, 3, 3)
        attitudes at S samples (a diverged run is NaN from some sample on).

    Returns
    -------
    dict
        ``samples``: the number of leading samples that are finite; ``fails``: (samples,) bool,
        whether the minimum over pairs is ``<= 0`` there; ``min_margin``, ``worst_sample`` (the
        first sample attaining it), ``worst_pair`` (zero-based, the first pair there);
        ``margin_final`` (the minimum at the last finite sample); ``exact_samples``: how many
        samples needed the exact pass.

    Examples
    --------
    >>> from attsync_verify.core import so3
    >>> z = np.array([0.0, 0.0, 1.0])
    >>> R = np.stack([so3.exp(np.outer([0.0, 1.0, 2.0], z)), so3.exp(np.outer([0.0, 0.1, 0.2], z))])
    >>> out = assumption_minima(R)
    >>> out["fails"].tolist(), out["worst_sample"], out["worst_pair"]
    ([True, False], 0, (0, 2))
    """
    R = np.asarray(R, dtype=np.float64)
    S, n = R.shape[0], R.shape[-3]
    F = R.reshape(S, n, 9)
    step = max(1, BLOCK_FLOATS // (20 * max(1, n)))  # samples per block of temporaries
    finite = np.concatenate([np.isfinite(F[a:a + step]).all(axis=(1, 2)) for a in range(0, S, step)]) if S else \
        np.zeros(0, dtype=bool)
    bad = np.flatnonzero(~finite)
    S_ok = int(bad[0]) if bad.size else S
    out = {"samples": S_ok, "fails": np.zeros(S_ok, dtype=bool), "min_margin": None, "worst_sample": None,
           "worst_pair": None, "margin_final": None, "exact_samples": 0}
    if S_ok == 0 or n < 2:
        return out
    F = F[:S_ok]
    if n <= DENSE_MAX:
        return _all_pairs(F, out)
    nu = np.empty((S_ok, n))
    u = np.empty((S_ok, n))
    upper = np.empty(S_ok)
    l_ref = np.empty(S_ok, dtype=np.int64)
    top2 = np.empty(S_ok)
    for a in range(0, S_ok, step):
        Fb = F[a:a + step]
        nu[a:a + step] = pair_dots(Fb, Fb)
        D = Fb - Fb[:, :1]                                  # reference c = 0
        u[a:a + step] = np.sqrt(pair_dots(D, D))
        ref = pair_dots(Fb[:, :1], Fb[:, 1:]) - 1.0          # actual pairs (0, l)
        l_ref[a:a + step] = np.argmin(ref, axis=1)          # first l attaining it
        upper[a:a + step] = ref[np.arange(ref.shape[0]), l_ref[a:a + step]]
        top2[a:a + step] = -np.sort(-u[a:a + step], axis=1)[:, :2].sum(axis=1)
    eps = SLACK * (1.0 + nu.max(axis=1) + u.max(axis=1) ** 2)
    lower = nu.min(axis=1) - 0.5 * top2 ** 2 - 1.0 - eps     # <= every pair's computed value - 1
    exact: dict[int, tuple[float, tuple[int, int]]] = {}

    def solve(s: int) -> tuple[float, tuple[int, int]]:
        if s not in exact:
            exact[s] = sample_min_margin(F[s], best=float(upper[s]), best_pair=(0, int(l_ref[s]) + 1),
                                         nu=nu[s], u=u[s])
        return exact[s]

    fails = upper <= 0.0
    for s in np.flatnonzero(~fails & (lower <= 0.0)):      # the bounds cannot decide the sign
        fails[s] = solve(int(s))[0] <= 0.0
    best = float(upper.min())
    for s in np.argsort(lower, kind="stable"):             # branch and bound for the global minimum
        if lower[s] > best:
            break
        best = min(best, solve(int(s))[0])
    ks = min(s for s, (v, _) in exact.items() if v == best)
    out.update(fails=fails, min_margin=best, worst_sample=ks, worst_pair=exact[ks][1],
               margin_final=solve(S_ok - 1)[0], exact_samples=len(exact))
    return out
