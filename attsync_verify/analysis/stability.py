"""Local stability of synchronization: the linearization of (1), (2), (6) about
``R_i = R*``, ``w_i = 0``, its characteristic roots, and how conservative Theorem 1 is.

Linearization (derived in ``docs/stability.md``)
------------------------------------------------
With ``R_i = R* exp(S(x_i))`` and ``x_i``, ``w_i`` small, the closed loop is, to first order,

``H_i x_i'' = -k_v sum_{j in N_i} (x_i' - x_j'(t-T)) - k_P sum_{j in N_i} (x_i - x_j(t-T)) - (K_D,i + P_i) x_i'``

(the gyroscopic term ``S(H_i w_i) w_i`` is quadratic in ``w`` and drops out). Stacked over the
bodies (``X`` of length 3n, body-major), its characteristic matrix is

``Delta(s) = s^2 M2 + s M1 + M0 - exp(-s T) (s B1 + B0)``

with ``M2 = blockdiag(H_i)``, ``M1 = k_v D + blockdiag(K_D,i + P_i)``, ``M0 = k_P D``,
``B1 = k_v A``, ``B0 = k_P A`` (``D`` the degree and ``A`` the adjacency matrix, each times I3).
``Delta(0) = k_P L`` (the graph Laplacian times I3), so the common rotation gives exactly three
zero roots (simple: their ``Delta'(0)`` on the null space is ``sum_i (K_D,i + P_i + T k_P |N_i| I)``,
positive definite). Synchronization is locally (orbitally) stable iff every other root has a
negative real part.

Roots
-----
(a) Chebyshev collocation of the DDE's infinitesimal generator (Breda, Maset & Vermiglio, 2005),
eigenvalues by ``scipy.linalg.eigvals``; (b) bordered Newton refinement of each root on
``Delta(s) v = 0``, ``c^H v = 1``, checked by the smallest singular value of ``Delta(s)``.
When every body has the same inertia and every ``K_D,i + P_i`` is a multiple of I, the problem
splits exactly into the three principal axes of H (and, on a regular graph with uniform gains,
further into the adjacency eigenvalues); :func:`characteristic_blocks` does that split, and the
tests compare it with the unsplit problem.
"""

from __future__ import annotations

import contextlib
import functools
import threading
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla
from numpy.typing import NDArray

from ..core.system import Gains, System
from ..errors import ConfigError, NotSPDError
from ..sim.quadrature import simpson
from .linearize import QuasiPolynomial, characteristic_blocks, linearize

__all__ = [
    "QuasiPolynomial",
    "linearize",
    "characteristic_blocks",
    "cheb",
    "cheb_interpolation_row",
    "collocation_eigenvalues",
    "refine_root",
    "RootSet",
    "rightmost_roots",
    "spectral_abscissa",
    "system_with_scale",
    "variant",
    "c_min",
    "default_order",
]

ComplexArray = NDArray[np.complex128]


def cheb(N: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Chebyshev points ``x_k = cos(k pi / N)`` and differentiation matrix (Trefethen, 2000)."""
    if N < 1:
        raise ConfigError(f"collocation order N must be >= 1, got {N}")
    x = np.cos(np.pi * np.arange(N + 1) / N)
    c = np.ones(N + 1)
    c[0] = c[-1] = 2.0
    c *= (-1.0) ** np.arange(N + 1)
    X = x[:, None] - x[None, :]
    Dm = np.outer(c, 1.0 / c) / (X + np.eye(N + 1))
    Dm -= np.diag(Dm.sum(axis=1))
    x.setflags(write=False)
    Dm.setflags(write=False)
    return x, Dm


def generator_matrix(block: QuasiPolynomial, N: int, *,
                     nodes: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None) -> NDArray:
    """The collocation matrix of the infinitesimal generator on ``[-T, 0]`` (size ``2m (N+1)``).

    Nodes ``theta_k = T (x_k - 1) / 2`` (``theta_0 = 0``, ``theta_N = -T``); rows ``k >= 1``
    are ``phi'(theta_k)`` by Chebyshev differentiation, row 0 is the DDE
    ``phi'(0) = A0 phi(0) + A1 phi(-T)`` (Breda, Maset & Vermiglio, SIAM J. Sci. Comput. 2005).
    Several delays (per-link): ``T`` is the largest, and each other delay's term
    ``A_k phi(-tau_k)`` reads the collocation polynomial at ``-tau_k`` (barycentric interpolation
    through the nodes, :func:`cheb_interpolation_row`). ``nodes``: ``cheb(N)``, when the caller has it
    (:func:`rightmost_roots` builds it once for all its blocks).
    """
    A0, A1 = block.first_order
    extra = block.extra_first_order
    d = A0.shape[0]
    xs, Dx = cheb(N) if nodes is None else nodes
    Dt = (2.0 / block.delay) * Dx
    G = np.zeros(((N + 1) * d, (N + 1) * d), dtype=np.result_type(A0, A1, *(A for _, A in extra)))
    for i in range(d):  # kron(Dt, I_d): Dt on every d-th row and column
        G[i::d, i::d] = Dt
    G[:d, :] = 0.0
    G[:d, :d] = A0
    G[:d, N * d:] += A1
    for tau, Ak in extra:
        G[:d, :] += np.kron(cheb_interpolation_row(N, 1.0 - 2.0 * tau / block.delay, xs=xs)[None, :], Ak)
    return G


def cheb_interpolation_row(N: int, x: float, *, xs: NDArray[np.float64] | None = None) -> NDArray[np.float64]:
    """The values ``l_k(x)`` of the Lagrange basis on the Chebyshev points of :func:`cheb` (barycentric
    formula, weights ``(-1)^k``, halved at both ends), so that ``p(x) = sum_k l_k(x) p(x_k)``.

    Examples
    --------
    >>> xs, _ = cheb(4)
    >>> row = cheb_interpolation_row(4, 0.3)
    >>> round(float(row @ xs ** 3), 12), round(float(row.sum()), 12)
    (0.027, 1.0)
    """
    xs = cheb(N)[0] if xs is None else xs
    hit = np.flatnonzero(xs == x)
    if hit.size:
        out = np.zeros(N + 1)
        out[hit[0]] = 1.0
        return out
    w = (-1.0) ** np.arange(N + 1)
    w[0] *= 0.5
    w[-1] *= 0.5
    q = w / (x - xs)
    return q / q.sum()


@contextlib.contextmanager
def single_threaded_blas() -> Iterator[None]:
    """Run the enclosed block with one BLAS thread (threadpoolctl), then restore the previous count.

    The generator matrices here are a few hundred rows: threaded LAPACK only adds
    synchronisation cost, and on a loaded machine it was measured 5-15x slower.

    Examples
    --------
    >>> with single_threaded_blas():
    ...     float(np.linalg.eigvals(np.diag([1.0, 2.0])).sum())
    3.0
    """
    depth = getattr(_nesting, "depth", 0)
    _nesting.depth = depth + 1
    try:
        if depth:  # nested (collocation_eigenvalues inside rightmost_roots): the limit is already in force
            yield
        else:
            with _blas_controller().limit(limits=1, user_api="blas"):
                yield
    finally:
        _nesting.depth = depth


_nesting = threading.local()  # how deep this thread is inside single_threaded_blas (entering costs 65 us)


@functools.lru_cache(maxsize=1)
def _blas_controller():
    """threadpoolctl's handle on this process's BLAS libraries. Building it scans every loaded
    library (about 0.7 ms); ``threadpool_limits`` builds one per call, which was 30% of a stability
    chart's time, so one handle per process is kept (it holds no results, only the libraries)."""
    from threadpoolctl import ThreadpoolController  # type: ignore[import-untyped]

    return ThreadpoolController()


def collocation_eigenvalues(block: QuasiPolynomial, N: int, *,
                            nodes: tuple[NDArray[np.float64], NDArray[np.float64]] | None = None) -> ComplexArray:
    """Eigenvalues of :func:`generator_matrix` (approximate characteristic roots), by real part."""
    G = generator_matrix(block, N, nodes=nodes)
    with single_threaded_blas():  # nested in rightmost_roots' own: then it costs a counter
        ev = sla.eigvals(G, check_finite=False, overwrite_a=True)
    return ev[np.argsort(-ev.real, kind="stable")]


def refine_root(block: QuasiPolynomial, s0: complex, *, tol: float = 1e-14, max_iter: int = 30) -> dict:
    """Bordered Newton on ``Delta(s) v = 0``, ``c^H v = 1``; falls back to the trace form
    ``s <- s - m / tr(Delta^{-1} Delta')`` for a semisimple root of multiplicity ``m`` (where
    the bordered Jacobian is singular).

    Returns a dict ``s``, ``converged``, ``iterations``, ``sigma_min`` (smallest singular value
    of ``Delta(s)`` relative to ``|Delta(s)|_2``), ``nullity`` (singular values below
    ``1e-8`` relative) and ``step`` (the last Newton correction).
    """
    s = complex(s0)
    m = block.size
    Dl = block(s)
    _, sv, Vh = np.linalg.svd(Dl)
    v = Vh[-1].conj()
    c = v.copy()
    step = np.inf
    converged = False
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 (the count is read after the loop)
        Dl = block(s)
        J = np.zeros((m + 1, m + 1), dtype=complex)
        J[:m, :m] = Dl
        J[:m, m] = block.derivative(s) @ v
        J[m, :m] = c.conj()
        F = np.concatenate([Dl @ v, [c.conj() @ v - 1.0]])
        try:
            delta = np.linalg.solve(J, -F)
            if not np.all(np.isfinite(delta)) or np.abs(delta[:m]).max() > 1e6:
                raise np.linalg.LinAlgError
            v = v + delta[:m]
            ds = delta[m]
        except np.linalg.LinAlgError:  # multiple root: trace form with multiplicity
            sv = np.linalg.svd(Dl, compute_uv=False)
            mult = max(1, int(np.sum(sv < 1e-6 * sv[0])))
            try:
                ds = -mult / np.trace(np.linalg.solve(Dl, block.derivative(s)))
            except np.linalg.LinAlgError:
                ds = 0.0
        if not np.isfinite(ds) or abs(ds) > 10.0 * (1.0 + abs(s0)):
            break  # Newton left the estimate's neighbourhood: keep the last iterate, not converged
        s = s + ds
        step = abs(ds)
        if step <= tol * max(1.0, abs(s)):
            converged = True
            break
    sv = np.linalg.svd(block(s), compute_uv=False)
    rel = float(sv[-1] / sv[0]) if sv[0] > 0 else 0.0  # a 1x1 block can vanish exactly
    return {"s": s, "converged": converged, "iterations": it, "sigma_min": rel,
            "nullity": int(np.sum(sv < 1e-8 * sv[0])), "step": float(step)}


def default_order(delay: float) -> int:
    """Collocation order N used by default, ``ceil(6 + 2 T)`` clipped to [8, 48]: the rightmost
    roots of the paper's system are then accurate to ~1e-12 before refinement and to machine
    precision after it (:func:`convergence_table` shows it; results are re-checked at N + 8)."""
    return int(max(8, min(48, np.ceil(6 + 2 * delay))))


@dataclass(frozen=True)
class RootSet:
    """Rightmost characteristic roots of a system (zero roots of the consensus direction excluded).

    ``roots``: refined roots with ``Im >= 0`` by decreasing real part; ``collocation``: the
    collocation estimates they were refined from; ``sigma_min``: relative smallest singular
    value of ``Delta`` at each; ``multiplicity``: copies (block multiplicity times nullity);
    ``zero_roots``: count of collocation eigenvalues at 0 (expected 3) and the analytic check;
    ``abscissa``: the spectral abscissa (max real part of the non-zero roots).
    """

    roots: tuple
    collocation: tuple
    sigma_min: tuple
    multiplicity: tuple
    zero_roots: dict
    abscissa: float
    order: int
    converged: bool

    def as_dict(self) -> dict:
        return {
            "spectral_abscissa": self.abscissa,
            "rightmost_roots": [{"re": r.real, "im": r.imag, "collocation_re": c.real, "collocation_im": c.imag,
                                 "sigma_min": sm, "multiplicity": mu}
                                for r, c, sm, mu in zip(self.roots, self.collocation, self.sigma_min,
                                                        self.multiplicity, strict=True)],
            "zero_roots": self.zero_roots,
            "collocation_order": self.order,
            "newton_converged": self.converged,
        }


ZERO_TOL = 1e-8


def _copies(b: QuasiPolynomial) -> int:
    """How many copies of each root of ``b`` the full problem has in the closed upper half plane
    counted once per conjugate pair: a paired complex block contributes its conjugate block too."""
    return b.multiplicity * (2 if b.conjugate_pair else 1)


def _zero_root_analysis(blocks: list[QuasiPolynomial], zero_counts: int) -> dict:
    """Nullity of ``Delta(0)`` and simplicity: ``Delta'(0)`` restricted to the null space."""
    nullity = 0
    simple = True
    for b in blocks:
        D0 = b(0.0)
        U, sv, Vh = np.linalg.svd(D0.real if b.is_real else D0)
        k = int(np.sum(sv < 1e-10 * max(sv[0], 1.0)))
        nullity += k * _copies(b)
        if k:
            Nsp = Vh[-k:].conj().T
            d1 = b.derivative(0.0)
            red = Nsp.conj().T @ d1 @ Nsp
            simple &= bool(np.min(np.abs(np.linalg.eigvals(red))) > 1e-10 * np.abs(d1).max())
    return {"count": zero_counts, "nullity_of_Delta0": nullity, "algebraically_simple": simple,
            "expected": 3, "meaning": "rotation of the synchronized attitude R* (no restoring force on it)"}


def rightmost_roots(system: System | list[QuasiPolynomial], *, order: int | None = None, count: int = 6,
                    split: bool = True, zero_tol: float = ZERO_TOL) -> RootSet:
    """The rightmost characteristic roots by collocation plus Newton refinement.

    Parameters
    ----------
    system : System (about synchronization), or a list of blocks (:func:`characteristic_blocks`,
        :func:`~attsync_verify.analysis.linearize.twisted_blocks`, ``[linearize_about(...)]``).
    order : collocation order N (default :func:`default_order`).
    count : number of roots (with ``Im >= 0``, zero roots excluded) to return.
    split : use the exact block split of :func:`characteristic_blocks` (a System only).
    zero_tol : collocation eigenvalues with ``|s| < zero_tol * scale`` count as zero roots.

    Returns
    -------
    RootSet

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> rs = rightmost_roots(preset("paper-sim1").system, count=2)
    >>> round(rs.abscissa, 9), rs.zero_roots["count"]
    (0.099722029, 3)
    """
    with single_threaded_blas():
        return _rightmost_roots(system, order=order, count=count, split=split, zero_tol=zero_tol)


def _rightmost_roots(system: System | list[QuasiPolynomial], *, order: int | None, count: int, split: bool,
                     zero_tol: float) -> RootSet:
    blocks = characteristic_blocks(system, split=split) if isinstance(system, System) else list(system)
    N = default_order(blocks[0].delay) if order is None else int(order)
    nodes = cheb(N)
    cand = []
    zero_count = 0
    for b in blocks:
        ev = collocation_eigenvalues(b, N, nodes=nodes)
        scale = max(1.0, np.abs(b.first_order[0]).max() + np.abs(b.first_order[1]).max()
                    + sum(np.abs(A).max() for _, A in b.extra_first_order))
        is_zero = np.abs(ev) < zero_tol * scale
        zero_count += int(np.sum(is_zero)) * _copies(b)
        # a real block's roots come in conjugate pairs: keep Im >= 0; a paired complex block's roots
        # are mapped to Im >= 0 after refinement (the conjugates are its partner block's roots)
        ev = ev[~is_zero & (ev.imag >= -1e-12)] if b.is_real else ev[~is_zero]
        for e in ev[: count + 2]:
            cand.append((e, b))
    cand.sort(key=lambda t: -t[0].real)
    refined = []
    for e, b in cand[: 2 * count + 3]:  # collocation estimates are accurate: refine the leading few
        r = refine_root(b, e)
        s = complex(r["s"].real, abs(r["s"].imag)) if abs(r["s"].imag) > 1e-12 else complex(r["s"].real, 0.0)
        if abs(s) < zero_tol * 10:
            continue  # Newton fell into a zero root
        refined.append((s, e, r, b))
    refined.sort(key=lambda t: -t[0].real)
    out: list = []
    for s, e, r, b in refined:  # drop duplicates (two estimates converging to one root of one block)
        if any(abs(s - o[0]) < 1e-9 * max(1.0, abs(s)) and o[3] is b for o in out):
            continue
        out.append((s, e, r, b))
    out = out[:count]
    abscissa = max(o[0].real for o in out) if out else -np.inf

    def mult(s, r, b):
        pair = 2 if (b.conjugate_pair and s.imag == 0.0) else 1
        return b.multiplicity * max(1, r["nullity"]) * pair

    return RootSet(
        roots=tuple(o[0] for o in out), collocation=tuple(complex(o[1]) for o in out),
        sigma_min=tuple(o[2]["sigma_min"] for o in out),
        multiplicity=tuple(mult(o[0], o[2], o[3]) for o in out),
        zero_roots=_zero_root_analysis(blocks, zero_count), abscissa=float(abscissa), order=N,
        converged=all(o[2]["converged"] for o in out))


def spectral_abscissa(system: System, *, order: int | None = None) -> float:
    """Max real part of the non-zero characteristic roots (refined). Negative iff synchronization is
    locally exponentially stable (modulo the neutral common rotation)."""
    return rightmost_roots(system, order=order, count=2).abscissa


SCALINGS = ("degree", "uniform")


def system_with_scale(system: System, c: float, scaling: str) -> System:
    """``system`` with ``K_D,i = c |N_i| I`` (``scaling="degree"``) or ``K_D,i = c I`` (``"uniform"``)."""
    if scaling not in SCALINGS:
        raise ConfigError(f"scaling must be one of {SCALINGS}, got {scaling!r}")
    if not np.isfinite(c) or c < 0:
        raise ConfigError(f"gain scale c must be a finite number >= 0, got {c!r}")
    deg = system.network.degrees.astype(float) if scaling == "degree" else np.ones(system.n)
    return variant(system, K_D=(c * deg)[:, None, None] * np.eye(3))


def variant(system: System, *, K_D: NDArray[np.float64] | None = None, delay: float | None = None) -> System:
    """``system`` with a new ``K_D`` (n, 3, 3, symmetric positive semidefinite) and/or delay.

    With per-link delays, ``delay`` is the new largest delay: every link's delay is scaled by one
    factor, ``delay / T_max`` (the stability chart's delay axis).

    Skips :meth:`System.build`'s re-validation of the unchanged fields (measured: a third of a
    chart's time); the new values are checked here.
    """
    g = system.gains
    if K_D is None:
        K_D = g.K_D
    else:
        K_D = np.array(K_D, dtype=np.float64)
        if K_D.shape != (system.n, 3, 3) or not np.all(np.isfinite(K_D)):
            raise ConfigError(f"`K_D` must be finite with shape ({system.n}, 3, 3), got shape {K_D.shape}")
        scale = max(1.0, float(np.abs(K_D).max()))
        if np.abs(K_D - np.swapaxes(K_D, -1, -2)).max() > 1e-12 * scale or \
                np.linalg.eigvalsh(K_D)[:, 0].min() < -1e-12 * scale:
            raise NotSPDError("`K_D` must be symmetric positive semidefinite for every body")
        K_D.setflags(write=False)
    if delay is None:
        delay = system.delay
    elif not (np.isfinite(delay) and delay > 0):
        raise ConfigError(f"`delay` must be a positive finite number, got {delay!r}")
    links = system.link_delays
    if links is not None and float(delay) != system.delay:
        links = links * (float(delay) / system.delay)
        links.setflags(write=False)
    return System(network=system.network, inertia=system.inertia, gains=Gains(k_v=g.k_v, k_P=g.k_P, P=g.P, K_D=K_D),
                  delay=float(delay), link_delays=links)


def theorem1_scale(system: System, scaling: str) -> float:
    """The smallest c meeting Theorem 1's rule ``K_D,i >= T k_P |N_i| I`` in the given scaling."""
    base = system.delay * system.gains.k_P
    return base if scaling == "degree" else base * float(system.network.degrees.max())


def c_min(system: System, scaling: str = "degree", *, tol: float = 1e-6, grid: int = 8,
          c_hi: float | None = None, known: tuple | None = None, order: int | None = None,
          evaluate: Callable[[float], float] | None = None) -> dict:
    """Smallest gain scale ``c`` from which synchronization is locally stable, to ``tol``.

    A grid on ``[0, c_hi]`` (default ``2 x`` Theorem 1's value, doubled until stable; or the
    ``known = (c_values, abscissae)`` of a chart) finds the last unstable grid point; a
    bracketing root finder (Brent's safeguarded bisection, ``xtol = tol / 2``) on the spectral
    abscissa narrows the step after it to ``tol``. ``c_min = 0`` when every grid point is
    stable; ``interval`` says whether the stable grid points form one interval up to ``c_hi``.

    Returns a dict: ``c_min``, ``crossing_frequency`` (``Im`` of the rightmost root at
    ``c_min``, rad/s), ``crossing_root``, ``bracket``, ``interval``, ``grid``, ``evaluations``.
    ``evaluate(c)``, when given, returns the abscissa at scale c (e.g. from a cache).
    """
    from scipy.optimize import brentq

    count = [0]

    def alpha(c: float) -> float:
        count[0] += 1
        if evaluate is not None:
            return float(evaluate(float(c)))
        return rightmost_roots(system_with_scale(system, c, scaling), order=order, count=1).abscissa

    if known is not None:
        cs, al = np.asarray(known[0], dtype=float), list(map(float, known[1]))
        if al[-1] >= 0:
            known = None
    if known is None:
        hi = 2.0 * theorem1_scale(system, scaling) if c_hi is None else float(c_hi)
        for _ in range(6):
            cs = np.linspace(0.0, hi, grid + 1)
            al = [alpha(float(c)) for c in cs]
            if al[-1] < 0:
                break
            hi *= 2.0
        else:
            return {"c_min": float("nan"), "crossing_frequency": float("nan"), "crossing_root": None,
                    "bracket": None, "interval": False, "grid": {"c": cs.tolist(), "abscissa": al},
                    "evaluations": count[0], "message": f"not locally stable for any c up to {hi:g}"}
    stable = np.asarray(al) < 0
    bad = np.flatnonzero(~stable)
    interval = bool(bad.size == 0 or (np.all(stable[bad[-1] + 1:]) and np.all(~stable[: bad[-1] + 1])))
    out = {"grid": {"c": cs.tolist(), "abscissa": al}, "interval": interval}
    if bad.size == 0:
        if cs[0] > 0:  # a chart grid that does not start at 0: check c = 0 itself
            a0 = alpha(0.0)
            if a0 >= 0:
                return c_min(system, scaling, tol=tol, grid=grid, c_hi=float(cs[-1]), order=order,
                             evaluate=evaluate)
        return {**out, "c_min": 0.0, "crossing_frequency": float("nan"), "crossing_root": None,
                "bracket": [0.0, 0.0], "evaluations": count[0]}
    lo_c, hi_c = float(cs[bad[-1]]), float(cs[bad[-1] + 1])
    c_star = brentq(alpha, lo_c, hi_c, xtol=0.5 * tol, rtol=4 * np.finfo(float).eps)
    # the bracket [c_star - tol/2, c_star + tol/2] straddles the sign change; confirm at a finer order
    N = default_order(system.delay) if order is None else order
    a_lo = rightmost_roots(system_with_scale(system, max(0.0, c_star - tol), scaling), order=N + 8, count=1)
    a_hi = rightmost_roots(system_with_scale(system, c_star + tol, scaling), order=N + 8, count=1)
    rs = rightmost_roots(system_with_scale(system, c_star, scaling), order=N + 8, count=1)
    root = rs.roots[0]
    return {**out, "c_min": float(c_star), "crossing_frequency": abs(root.imag),
            "crossing_root": [root.real, abs(root.imag)], "bracket": [c_star - tol, c_star + tol],
            "confirmed": bool(a_lo.abscissa >= 0 > a_hi.abscissa or c_star - tol <= 0),
            "evaluations": count[0] + 3}


def convergence_table(system: System, orders: Sequence[int] = (4, 6, 8, 10, 12, 16, 24, 32), *,
                      reference_order: int = 60, count: int = 4) -> dict:
    """Collocation error of the ``count`` rightmost roots against the refined roots, per order N."""
    ref = rightmost_roots(system, order=reference_order, count=count)
    rows = []
    for N in orders:
        rs = rightmost_roots(system, order=N, count=count)
        k = min(len(rs.roots), len(ref.roots))
        rows.append({"order": int(N),
                     "collocation_error": float(max(abs(a - b) for a, b in zip(rs.collocation[:k], ref.roots[:k],
                                                                                  strict=True))),
                     "refined_error": float(max(abs(a - b) for a, b in zip(rs.roots[:k], ref.roots[:k], strict=True)))})
    return {"reference_order": reference_order, "roots": [[r.real, r.imag] for r in ref.roots], "rows": rows}


def modal_amplitude(system: System, root: complex, t: NDArray[np.float64], X: NDArray[np.float64],
                    V: NDArray[np.float64], *, qp: QuasiPolynomial | None = None
                    ) -> tuple[NDArray[np.float64], ComplexArray]:
    """The exact modal coordinate of a characteristic root along a trajectory of the linearization.

    With ``q`` the left eigenvector, ``q (A0 + A1 e^{-lambda T}) = lambda q``, the functional
    ``p(t) = q y(t) + int_{t-T}^{t} e^{lambda (t - T - r)} q A1 y(r) dr`` satisfies
    ``p' = lambda p`` exactly along every solution ``y = (x, x')`` of the linear DDE, so
    ``d/dt log|p| = Re(lambda)``; along the nonlinear loop it holds to first order. Per-link delays:
    ``q (A0 + sum_k A_k e^{-lambda tau_k}) = lambda q`` and one such integral per delay ``tau_k``.

    Parameters
    ----------
    t : (S,) uniform sample times, spacing ``h`` with ``T / h`` an integer.
    X, V : (S, n, 3) attitude coordinates and velocities.
    qp : the unsplit linearization (default :func:`linearize`, about synchronization; pass
        ``linearize_about(system, R)`` for another equilibrium).

    Returns
    -------
    (t[m:], p) with ``p`` of shape ``(S - m,)``: the amplitude from one delay after ``t[0]``.

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> s = preset("paper-sim2").system
    >>> t = np.arange(0.0, 5.0001, 0.05)
    >>> X = np.ones((t.size, 6, 3))  # a common rotation: a zero mode, invisible to a non-zero root
    >>> lam = rightmost_roots(s, count=1).roots[0]
    >>> float(np.abs(modal_amplitude(s, lam, t, X, 0 * X)[1]).max()) < 1e-12
    True
    """
    if qp is None:
        qp = linearize(system)
    A0, A1 = qp.first_order
    terms = [(float(qp.delay), A1), *qp.extra_first_order]  # per-link delays: one integral per delay
    S = len(t)
    Y = np.concatenate([np.reshape(X, (S, -1)), np.reshape(V, (S, -1))], axis=1)
    M = root * np.eye(A0.shape[0]) - A0 - sum(A * np.exp(-root * tau) for tau, A in terms)
    q = np.linalg.svd(M)[0][:, -1].conj()  # left null vector: q M = 0
    h = float(t[1] - t[0])
    m = dt_steps(qp.delay, h)
    p = Y[m:] @ q
    for tau, A in terms:
        mk = dt_steps(tau, h)
        qAy = Y @ (A.T @ q)  # q A_k y(r) at every sample
        if mk % 2 == 0:  # composite Simpson weights on the mk + 1 samples of [t - tau, t]: the rule applied to e_k
            wts = simpson(np.eye(mk + 1), h)
        else:
            wts = np.full(mk + 1, h)
            wts[0] = wts[-1] = 0.5 * h
        # r = t - tau + k h  ->  t - tau - r = -k h
        kern = wts * np.exp(-root * np.arange(mk + 1) * h)
        windows = np.lib.stride_tricks.sliding_window_view(qAy, mk + 1)  # (S - mk, mk + 1)
        p = p + windows[m - mk:] @ kern
    return t[m:], p


def dt_steps(delay: float, h: float) -> int:
    """``delay / h`` as an integer, or a ConfigError."""
    k = int(round(delay / h))
    if k < 1 or abs(k * h - delay) > 1e-9 * delay:
        raise ConfigError(f"sample spacing {h!r} does not divide the delay {delay!r}")
    return k


def growth_rate(t: NDArray[np.float64], p: ComplexArray, window: tuple[float, float]) -> float:
    """Least-squares slope of ``log|p(t)|`` over ``window = (t1, t2)``."""
    sel = (t >= window[0]) & (t <= window[1])
    if sel.sum() < 3:
        raise ConfigError(f"growth-rate window {window} holds fewer than 3 samples")
    return float(np.polyfit(t[sel], np.log(np.abs(p[sel])), 1)[0])
