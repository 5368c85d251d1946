"""Certified characteristic roots in ball arithmetic (python-flint's arb/acb): a Krawczyk enclosure
that proves a root exists, and a rigorous root count by the argument principle.

Exact data. The system's floats (inertias, gains, delay) are taken as the exact binary64 values
they are; the block split of :mod:`attsync_verify.analysis.linearize` is redone in ball arithmetic
(principal moments of H as certified roots of its characteristic polynomial; Fourier factors
``exp(2 pi i k / n)`` and ``cos, sin(2 pi q / n)`` as balls), so ``det Delta(s)`` is the exact
product of the block determinants ``f_b(s)``.

Krawczyk (existence and uniqueness). For a box ``X`` with centre ``m`` and ``c ~ f'(m)``, every
``x`` in ``X`` has ``f(x) - f(m) in F'(X) (x - m)`` (``F'(X)`` a convex ball enclosure of ``f'`` on
``X``; the integral form of the mean value theorem), so ``g(x) = x - f(x) / c`` maps ``X`` into
``K(X) = m - f(m)/c + (1 - F'(X)/c)(X - m)``. ``K(X)`` inside ``X`` proves a zero of ``f`` in ``X``
(Brouwer), unique (``g`` contracts). ``f'`` is Jacobi's formula in determinant form:
``f' = sum_k det(Delta with column k replaced by column k of Delta')``.

Counting (argument principle). On each segment of a rectangle's boundary a centred form
``f(m) + F'(X)(X - m)`` encloses ``f``; when that convex ball excludes 0, the argument of ``f``
changes along the segment by less than pi, hence by exactly ``Arg(f(b) / f(a))``; otherwise the
segment is halved. The winding number is the sum divided by ``2 pi``, a ball that must contain
exactly one integer.

Bound on the roots. For a retarded DDE with ``M2`` invertible, a root with ``Re s >= -delta`` has
``|s| <= rho``, the positive root of ``rho^2 = a rho + b`` with
``a = |M2^-1| (|M1| + e^{delta T} |B1|)``, ``b = |M2^-1| (|M0| + e^{delta T} |B0|)`` (Frobenius norms,
upper bounds in ball arithmetic): beyond it ``Delta(s) = s^2 M2 (I + E(s))`` with ``|E(s)| < 1``.
So the roots in ``Re s >= -delta`` are those inside the rectangle ``[-delta, 1.01 rho] x
[-1.01 rho, 1.01 rho]``.

A claim that uses these results reports ``certificate: "exact"`` (DESIGN.md: ball arithmetic is an
exact certificate): every step is a rigorous enclosure, and nothing depends on a tolerance.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.system import System, require_uniform_delay
from ..errors import ConfigError
from .equilibria import ring_order, unit_axis

__all__ = ["BallBlock", "ball_blocks", "krawczyk", "certify_root", "root_bound", "count_zeros",
           "certify_stable", "exact_nullity_at_zero", "certify_abscissa", "certify_synchronization",
           "synchronization_blocks", "SYNC_MAX_BLOCK", "precision", "twisted_nullity", "certify_at_nullity"]


@contextlib.contextmanager
def precision(bits: int = 128) -> Iterator[None]:
    """python-flint's working precision set to ``bits`` inside the block (restored afterwards).

    Examples
    --------
    >>> with precision(200):
    ...     from flint import ctx
    ...     ctx.prec
    200
    """
    from flint import ctx

    old = ctx.prec
    ctx.prec = int(bits)
    try:
        yield
    finally:
        ctx.prec = old


def _acb(x):
    from flint import acb

    x = complex(x)
    return acb(x.real, x.imag)


@dataclass(frozen=True)
class BallBlock:
    """One factor ``f_b(s) = det Delta_b(s)`` of ``det Delta(s)``, with ball (acb) coefficient matrices.

    ``copies``: how many times the factor occurs in ``det Delta`` (the conjugate of a complex block
    counts once more: its zeros are the conjugates, as many).
    """

    M2: Any     # flint acb_mat (python-flint has no type information)
    M1: Any
    M0: Any
    B1: Any
    B0: Any
    delay: Any  # flint arb (a ball around the delay)
    copies: int
    label: str
    extra: tuple = ()  # per-link delays: (arb tau_k, B1_k, B0_k) of the other delays' terms

    @staticmethod
    def from_quasi_polynomial(qp: Any, copies: int, label: str) -> BallBlock:
        """The ball block of a float :class:`~attsync_verify.analysis.linearize.QuasiPolynomial` (its
        binary64 entries are exact balls), every delay term included."""
        from flint import arb

        return BallBlock(_mat(qp.M2), _mat(qp.M1), _mat(qp.M0), _mat(qp.B1), _mat(qp.B0), arb(float(qp.delay)),
                         copies, label, tuple((arb(float(tau)), _mat(B1), _mat(B0)) for tau, B1, B0 in qp.extra))

    @property
    def size(self) -> int:
        return self.M2.nrows()

    def matrix(self, s: Any) -> Any:
        """``Delta_b(s)`` for an acb ``s`` (ball or point)."""
        z = (-s * self.delay).exp()
        out = s * s * self.M2 + s * self.M1 + self.M0 - z * (s * self.B1 + self.B0)
        for tau, B1, B0 in self.extra:
            out = out - (-s * tau).exp() * (s * B1 + B0)
        return out

    def dmatrix(self, s: Any) -> Any:
        """``Delta_b'(s)``."""
        z = (-s * self.delay).exp()
        out = 2 * s * self.M2 + self.M1 - z * (self.B1 - self.delay * (s * self.B1 + self.B0))
        for tau, B1, B0 in self.extra:
            out = out - (-s * tau).exp() * (B1 - tau * (s * B1 + B0))
        return out

    def f(self, s: Any) -> Any:
        """``det Delta_b(s)``."""
        return self.matrix(s).det()

    def df(self, s: Any) -> Any:
        """``d/ds det Delta_b(s)`` by Jacobi's formula in determinant form (no inverse)."""
        from flint import acb, acb_mat

        D = self.matrix(s)
        Dp = self.dmatrix(s)
        m = self.size
        rows = D.tolist()
        drows = Dp.tolist()
        total = acb(0)
        for k in range(m):
            total += acb_mat([[drows[i][k] if j == k else rows[i][j] for j in range(m)] for i in range(m)]).det()
        return total


def _mat(M):
    from flint import acb_mat

    M = np.asarray(M)
    return acb_mat([[_acb(x) for x in row] for row in M])


def _scalar_identity(M) -> bool:
    return bool(np.array_equal(M, M[0, 0] * np.eye(M.shape[0])))


def _moments(H) -> list:
    """Certified principal moments of a symmetric 3x3 H (roots of its rational characteristic polynomial)."""
    from flint import fmpq, fmpq_mat

    Hq = fmpq_mat([[fmpq(*float(x).as_integer_ratio()) for x in row] for row in np.asarray(H)])
    roots: Any = Hq.charpoly().complex_roots()  # (acb root, multiplicity) pairs; flint's stubs say list[acb]
    out = []
    for r, mult in roots:
        out += [r.real] * int(mult)
    return out


def ball_blocks(system: System, *, twisted: dict | None = None, R: ArrayLike | None = None) -> list[BallBlock]:
    """The factors of ``det Delta(s)`` in ball arithmetic, split exactly where the structure allows.

    Parameters
    ----------
    system : System
    twisted : ``{"q", "axis"}``: the twisted state of a ring in label order with equal bodies
        (Fourier blocks, 3 x 3); the axis must be a coordinate axis (exact in binary64 after
        normalising) or is taken as the binary64 unit vector given.
    R : (n, 3, 3) another equilibrium (unsplit, from the float matrices of ``linearize_about``:
        rigorous for the float model, not for the exact equilibrium).

    Returns
    -------
    list of BallBlock

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> [(b.size, b.copies) for b in ball_blocks(preset("paper-sim1").system)]
    [(6, 1), (6, 1), (6, 1)]
    """
    from flint import acb, acb_mat, arb

    net, g = system.network, system.gains
    n = net.n
    T = arb(float(system.delay))
    KP = g.K_D + g.P
    equal = all(np.array_equal(system.inertia[0], h) for h in system.inertia) and \
        all(np.array_equal(KP[0], k) for k in KP)
    if twisted is not None:
        require_uniform_delay(system, "the certified twisted-state Fourier blocks")
        if not equal or ring_order(net) != list(range(n)):
            raise ConfigError("certified twisted blocks need a ring in label order with equal bodies")
        q = int(twisted["q"])
        a = [arb(float(x)) for x in unit_axis(twisted["axis"])]
        c, s = (arb(2 * q) / n).cos_pi(), (arb(2 * q) / n).sin_pi()
        S = acb_mat([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
        I3 = acb_mat([[1 if i == j else 0 for j in range(3)] for i in range(3)])
        E = I3 + s * S + (1 - c) * (S * S)
        ET = E.transpose()

        def G(A):
            return (A[0, 0] + A[1, 1] + A[2, 2]) * I3 * arb(0.5) - A.transpose() * arb(0.5)

        GE, GET = G(E), G(ET)
        kv, kp = arb(float(g.k_v)), arb(float(g.k_P))
        M2, M1 = _mat(system.inertia[0]), 2 * kv * I3 + _mat(KP[0])
        M0 = kp * (GE + GET)
        out = []
        for k in range(n // 2 + 1):
            om = acb(arb(2 * k) / n).exp_pi_i()
            B1 = kv * (E * om + ET / om)
            B0 = kp * (GE * om + GET / om)
            pair = 0 < k and 2 * k < n
            out.append(BallBlock(M2, M1, M0, B1, B0, T, 2 if pair else 1, f"Fourier mode {k}"))
        return out
    if R is not None:
        from .linearize import linearize_about

        qp = linearize_about(system, R)
        return [BallBlock.from_quasi_polynomial(qp, 1, "about the equilibrium")]
    Adj = net.adjacency.toarray()
    deg = net.degrees.astype(float)
    same_H = all(np.array_equal(system.inertia[0], h) for h in system.inertia)
    if same_H and all(_scalar_identity(k) for k in KP) and not system.uniform_delay:
        from .linearize import delay_adjacencies

        (tau0, A0), rest = delay_adjacencies(system)[0], delay_adjacencies(system)[1:]
        M1 = _mat(g.k_v * np.diag(deg) + np.diag(KP[:, 0, 0]))
        M0 = _mat(g.k_P * np.diag(deg))
        Id = _mat(np.eye(n))
        extra = tuple((arb(tau), _mat(g.k_v * A), _mat(g.k_P * A)) for tau, A in rest)
        return [BallBlock(lam * Id, M1, M0, _mat(g.k_v * A0), _mat(g.k_P * A0), arb(tau0), 1, f"principal axis {a + 1}",
                          extra) for a, lam in enumerate(_moments(system.inertia[0]))]
    if same_H and all(_scalar_identity(k) for k in KP):
        M1 = _mat(g.k_v * np.diag(deg) + np.diag(KP[:, 0, 0]))
        M0, B1, B0 = _mat(g.k_P * np.diag(deg)), _mat(g.k_v * Adj), _mat(g.k_P * Adj)
        Id = _mat(np.eye(n))
        return [BallBlock(lam * Id, M1, M0, B1, B0, T, 1, f"principal axis {a + 1}")
                for a, lam in enumerate(_moments(system.inertia[0]))]
    from .linearize import linearize

    qp = linearize(system)
    return [BallBlock.from_quasi_polynomial(qp, 1, "full")]


def _box(m: complex, r: float):
    from flint import acb, arb

    return acb(arb(m.real, r), arb(m.imag, r))


def krawczyk(block: BallBlock, s0: complex, *, radius: float = 1e-9) -> dict:
    """The Krawczyk test on the box ``s0 +- radius (1 + i)`` for a zero of ``f_b = det Delta_b``.

    Parameters
    ----------
    block : BallBlock
    s0 : complex, an approximate root (e.g. Newton-refined)
    radius : float, half-width of the box

    Returns
    -------
    dict ``certified`` (``K(X)`` strictly inside ``X``: exactly one zero in ``X``), ``box``
    (``[re_lo, re_hi, im_lo, im_hi]`` of ``X``), ``enclosure`` (the same for ``K(X)``, which
    contains the zero), ``re_lower``, ``re_upper`` (bounds on its real part)

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> b = ball_blocks(preset("paper-sim1").system)
    >>> any(krawczyk(x, 0.09972202869124 + 1.75909431460193j)["certified"] for x in b)
    True
    """
    with precision(128):
        m = _acb(s0)
        X = _box(complex(s0), radius)
        c = block.df(m)
        c = _acb(complex(float(c.real.mid()), float(c.imag.mid())))
        if c == 0:
            return {"certified": False, "reason": "f'(m) = 0"}
        K = m - block.f(m) / c + (1 - block.df(X) / c) * (X - m)
        inside = bool(X.real.contains_interior(K.real) and X.imag.contains_interior(K.imag))

        def bounds(z):
            return [float(z.real.lower()), float(z.real.upper()), float(z.imag.lower()), float(z.imag.upper())]

        return {"certified": inside, "box": bounds(X), "enclosure": bounds(K), "re_lower": float(K.real.lower()),
                "re_upper": float(K.real.upper()), "block": block.label, "precision_bits": 128}


def certify_root(blocks: list[BallBlock], s0: complex, *, radii: tuple[float, ...] = (1e-10, 1e-8, 1e-6)) -> dict:
    """Prove that ``det Delta`` has a zero near ``s0``: the first block and radius whose Krawczyk
    test succeeds (see :func:`krawczyk`).

    Parameters
    ----------
    blocks : from :func:`ball_blocks`
    s0 : complex
    radii : box half-widths to try, smallest first

    Returns
    -------
    dict as :func:`krawczyk` (``certified`` False when no block and radius succeeds)

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> r = certify_root(ball_blocks(preset("paper-sim1").system), 0.0997220286912 + 1.7590943146019j)
    >>> r["certified"], r["re_lower"] > 0
    (True, True)
    """
    last: dict = {"certified": False, "reason": "no block vanishes near s0"}
    for r in radii:
        for b in blocks:
            out = krawczyk(b, s0, radius=r)
            if out["certified"]:
                return out
            last = out
    return last


def root_bound(block: BallBlock, delta: float) -> float:
    """An upper bound on ``|s|`` for the zeros of ``f_b`` with ``Re s >= -delta`` (module docstring).

    Parameters
    ----------
    block : BallBlock
    delta : float >= 0

    Returns
    -------
    float (rounded up)

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> 1.0 < root_bound(ball_blocks(preset("paper-sim2").system)[0], 0.05) < 100.0
    True
    """
    from flint import arb

    def fro(M):
        tot = arb(0)
        for row in M.tolist():
            for x in row:
                tot += x.real * x.real + x.imag * x.imag
        return tot.sqrt()

    with precision(128):
        inv = fro(block.M2.inv())
        ez = (arb(float(delta)) * block.delay.real).exp() if hasattr(block.delay, "real") else \
            (arb(float(delta)) * block.delay).exp()
        a = inv * (fro(block.M1) + ez * fro(block.B1))
        b = inv * (fro(block.M0) + ez * fro(block.B0))
        for tau, B1, B0 in block.extra:  # |exp(-s tau)| <= exp(delta tau) on Re s >= -delta
            ek = (arb(float(delta)) * tau).exp()
            a += inv * ek * fro(B1)
            b += inv * ek * fro(B0)
        rho = (a + (a * a + 4 * b).sqrt()) / 2
        return float(rho.upper())


def count_zeros(block: BallBlock, x0: float, x1: float, y0: float, y1: float, *, min_step: float = 1e-7,
                max_segments: int = 200000) -> dict:
    """The number of zeros of ``f_b`` (with multiplicity) inside the rectangle ``[x0, x1] x [y0, y1]``,
    by the argument principle in ball arithmetic (module docstring).

    Parameters
    ----------
    block : BallBlock
    x0, x1, y0, y1 : the rectangle
    min_step : shortest segment before giving up (a zero on or very near the contour)
    max_segments : work limit

    Returns
    -------
    dict ``count`` (int, or None when not certified), ``segments``, ``reason``

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> b = ball_blocks(preset("paper-sim2").system)[0]
    >>> count_zeros(b, -0.01, 0.01, -0.01, 0.01)["count"]  # the zero root of this axis block
    1
    """
    from flint import arb

    corners = [complex(x0, y0), complex(x1, y0), complex(x1, y1), complex(x0, y1)]
    with precision(128):
        total = arb(0)
        segs = 0
        for a, b in zip(corners, corners[1:] + corners[:1], strict=True):
            stack = [(a, b)]
            fa_cache: dict = {}

            def fpt(z, fa_cache=fa_cache):  # this side's cache, bound now (the function is used on this side only)
                if z not in fa_cache:
                    fa_cache[z] = block.f(_acb(z))
                return fa_cache[z]

            while stack:
                p, r = stack.pop()
                segs += 1
                if segs > max_segments:
                    return {"count": None, "segments": segs, "reason": "too many segments"}
                m = (p + r) / 2
                half = abs(r - p) / 2
                from flint import acb
                dx, dy = abs(r.real - p.real) / 2, abs(r.imag - p.imag) / 2
                X = acb(arb(m.real, dx), arb(m.imag, dy))
                F = block.f(_acb(m)) + block.df(X) * (X - _acb(m))
                if F.contains(0):
                    if half < min_step:
                        return {"count": None, "segments": segs, "reason": f"a zero on or near the contour at {m}"}
                    stack.append((m, r))
                    stack.append((p, m))
                    continue
                ratio = fpt(r) / fpt(p)
                total += ratio.arg()
        w = total / (2 * arb.pi())
        k = w.unique_fmpz()
        return {"count": None if k is None else int(k), "segments": segs,
                "winding": [float(w.lower()), float(w.upper())], "reason": "" if k is not None else "ambiguous"}


def certify_stable(blocks: list[BallBlock], *, delta: float, zero_radius: float | None = None) -> dict:
    """Prove that every non-zero root of ``det Delta`` has ``Re s < -delta``: the zeros in
    ``Re s >= -delta`` (inside the rectangle given by :func:`root_bound`) are counted, and so are
    the zeros in a small square around 0; the verdict holds when the two counts agree.

    Parameters
    ----------
    blocks : from :func:`ball_blocks`
    delta : float > 0
    zero_radius : half-width of the square around 0 (default ``delta / 2``)

    Returns
    -------
    dict ``certified``, ``zeros_in_half_plane``, ``zeros_at_origin``, ``rho`` (per block),
    ``segments``, ``blocks`` (per-block counts)

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> out = certify_stable(ball_blocks(preset("paper-sim2").system), delta=0.06)
    >>> out["certified"], out["zeros_in_half_plane"], out["zeros_at_origin"]
    (True, 3, 3)
    """
    eps = delta / 2 if zero_radius is None else zero_radius
    per, tot_hp, tot_0, segs, ok = [], 0, 0, 0, True
    for b in blocks:
        rho = 1.01 * root_bound(b, delta)
        hp = count_zeros(b, -delta, rho, -rho, rho)
        z0 = count_zeros(b, -eps, eps, -eps, eps)
        segs += hp["segments"] + z0["segments"]
        if hp["count"] is None or z0["count"] is None:
            ok = False
        else:
            tot_hp += hp["count"] * b.copies
            tot_0 += z0["count"] * b.copies
        per.append({"block": b.label, "copies": b.copies, "rho": rho, "half_plane": hp["count"], "origin": z0["count"],
                    "reason": hp.get("reason") or z0.get("reason")})
    return {"certified": bool(ok and tot_hp == tot_0), "delta": delta, "zeros_in_half_plane": tot_hp if ok else None,
            "zeros_at_origin": tot_0 if ok else None, "segments": segs, "blocks": per}


def exact_nullity_at_zero(blocks: list[BallBlock]) -> int | None:
    """The nullity of ``Delta(0)`` in exact rational arithmetic, when every entry of every block's
    ``Delta_b(0)`` is an exact binary number (e.g. a twisted state with 90-degree edges about a
    coordinate axis); ``None`` otherwise. A complex block is rank-tested through its real
    ``2m x 2m`` form (rank doubles).

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import paper_system
    >>> exact_nullity_at_zero(ball_blocks(paper_system(named_topology("ring:4")),
    ...                                   twisted={"q": 1, "axis": [0, 0, 1]}))
    8
    """
    from flint import acb, fmpq, fmpq_mat

    total = 0
    for b in blocks:
        M = b.matrix(acb(0)).tolist()
        if not all(x.is_exact() for row in M for x in row):
            return None
        m = len(M)

        def q(x):
            return fmpq(*float(x.mid()).as_integer_ratio())

        re = [[q(x.real) for x in row] for row in M]
        im = [[q(x.imag) for x in row] for row in M]
        big = fmpq_mat([[re[i][j] if j < m else -im[i][j - m] for j in range(2 * m)] for i in range(m)] +
                       [[im[i][j] if j < m else re[i][j - m] for j in range(2 * m)] for i in range(m)])
        total += (m - big.rank() // 2) * b.copies
    return total


#: the largest block ``certify_synchronization`` counts roots of (a 3n x 3n block of a large
#: network would need thousands of ball determinants of that size: minutes, not seconds).
SYNC_MAX_BLOCK = 24


def certify_abscissa(blocks: list[BallBlock], abscissa: float) -> dict:
    """:func:`certify_stable` at ``delta = |abscissa| / 2`` for a numerically stable spectrum: every
    non-zero root has ``Re s < abscissa / 2`` when ``certified``.

    Returns
    -------
    dict ``kind`` (``"argument principle"``), ``certified``, ``delta``, ``zeros_in_half_plane``,
    ``zeros_at_origin``, ``segments``.

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> c = certify_abscissa(ball_blocks(preset("paper-sim2").system), -0.12)
    >>> c["certified"], c["delta"], c["zeros_in_half_plane"]
    (True, 0.06, 3)
    """
    delta = 0.5 * abs(float(abscissa))
    c = certify_stable(blocks, delta=delta)
    return {"kind": "argument principle", "certified": c["certified"], "delta": delta,
            "zeros_in_half_plane": c["zeros_in_half_plane"], "zeros_at_origin": c["zeros_at_origin"],
            "segments": c["segments"]}


def twisted_nullity(n: int, q: int) -> tuple[int, ...]:
    """The exact nullity of ``Delta_k(0)`` per Fourier block ``k = 0 .. n // 2`` (one copy each) at the twisted
    state of winding ``q`` on ``ring:n`` (``q = 0``: synchronization), for every axis, gain, inertia and delay.

    The sympy lemma :func:`attsync_verify.analysis.symbolic.equilibria.twisted_kernel_proof` diagonalizes the
    block at ``s = 0``: eigenvalues ``4 cos(pi q/n) sin(pi k/n) sin(pi (k -+ q)/n)`` and
    ``4 cos(2 pi q/n) sin(pi k/n)^2``. For ``0 <= q < n/2`` these vanish exactly when ``k = 0`` (all three),
    ``k = +-q mod n`` (one) and, when ``n = 4 q``, ``k != 0`` (the third): integer conditions, decided here.
    The nullity is the structural one of the state: 3 (global rotation) at ``k = 0`` plus 1 per mode ``+-q``
    (tilting the twist axis), with the 90-degree kernel of ``n = 4 q`` on top.

    Parameters
    ----------
    n : int >= 3
    q : int, ``0 <= q < n / 2``

    Returns
    -------
    tuple of int, one per block of :func:`ball_blocks` (``twisted``), in its order

    Examples
    --------
    >>> twisted_nullity(5, 1), twisted_nullity(4, 1), twisted_nullity(6, 0)
    ((3, 1, 0), (3, 2, 1), (3, 0, 0, 0))
    """
    if n < 3 or not 0 <= q or not 2 * q < n:
        raise ConfigError(f"a twisted state needs n >= 3 and 0 <= q < n/2, got n = {n}, q = {q}")
    out = []
    for k in range(n // 2 + 1):
        if k == 0:
            out.append(3)
            continue
        xy = int((k - q) % n == 0) + int((k + q) % n == 0) if q else 0
        out.append(xy + int(n == 4 * q))
    return tuple(out)


def certify_at_nullity(blocks: list[BallBlock], abscissa: float, nullity: tuple[int, ...] | list[int]) -> dict:
    """:func:`certify_abscissa`, and the roots counted in the small square around 0 (half-width ``delta / 2``)
    equal to the exact nullity of ``Delta_b(0)``, block by block.

    Why that closes the argument: a kernel of ``Delta_b(0)`` of dimension ``m`` makes ``det Delta_b`` vanish
    at 0 to order at least ``m``; a count of exactly ``m`` in the square then says the zeros there are the zero
    root of order exactly ``m`` (algebraic multiplicity = geometric: semisimple) and nothing else. The caller
    supplies ``nullity`` from an exact argument (the graph Laplacian at synchronization, :func:`twisted_nullity`
    at a twisted state); this function compares integers, nothing else.

    Parameters
    ----------
    blocks : from :func:`ball_blocks`
    abscissa : float < 0, the numerical abscissa of the non-zero roots
    nullity : the exact nullity of ``Delta_b(0)`` per block (per copy)

    Returns
    -------
    dict as :func:`certify_abscissa` plus ``nullity`` (total, with copies), ``origin_per_block`` and
    ``reason`` (why not certified, or None)

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> c = certify_at_nullity(ball_blocks(preset("paper-sim2").system), -0.12, (1, 1, 1))
    >>> c["certified"], c["zeros_at_origin"], c["nullity"]
    (True, 3, 3)
    >>> certify_at_nullity(ball_blocks(preset("paper-sim2").system), -0.12, (1, 1, 2))["certified"]
    False
    """
    nullity = tuple(int(m) for m in nullity)
    if len(nullity) != len(blocks):
        raise ConfigError(f"{len(nullity)} nullities for {len(blocks)} blocks")
    delta = 0.5 * abs(float(abscissa))
    c = certify_stable(blocks, delta=delta)
    per = [b["origin"] for b in c["blocks"]]
    expected = sum(m * b.copies for m, b in zip(nullity, blocks, strict=True))
    ok = bool(c["certified"] and tuple(per) == nullity)
    if ok:
        reason = None
    elif c["zeros_in_half_plane"] is None:
        reason = "a contour segment could not be resolved"
    else:
        reason = (f"{c['zeros_in_half_plane']} roots in Re s >= -{delta:.3g}, {c['zeros_at_origin']} in the square "
                  f"around 0 (per block {per}); expected {expected} and {expected}, the exact nullity of Delta(0) "
                  f"(per block {list(nullity)})")
    return {"kind": "argument principle", "certified": ok, "delta": delta,
            "zeros_in_half_plane": c["zeros_in_half_plane"], "zeros_at_origin": c["zeros_at_origin"],
            "nullity": expected, "origin_per_block": per, "segments": c["segments"], "reason": reason}


def synchronization_blocks(system: System) -> tuple[list[BallBlock], str]:
    """The ball blocks of ``det Delta`` at synchronization and the name of the split: Fourier modes
    (3 x 3) for a ring in label order with equal bodies (the twisted state of winding 0), else
    :func:`ball_blocks` (``"principal axes"`` or ``"none"``).

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import paper_system
    >>> blocks, split = synchronization_blocks(paper_system(named_topology("ring:6")))
    >>> split, [(b.size, b.copies) for b in blocks]
    ('Fourier modes', [(3, 1), (3, 2), (3, 2), (3, 1)])
    """
    try:
        return ball_blocks(system, twisted={"q": 0, "axis": [0.0, 0.0, 1.0]}), "Fourier modes"
    except ConfigError:
        blocks = ball_blocks(system)
        return blocks, ("principal axes" if blocks[0].label.startswith("principal") else "none")


def certify_synchronization(system: System, abscissa: float, *, max_block: int = SYNC_MAX_BLOCK) -> dict:
    """A ball-arithmetic certificate that synchronization is locally exponentially stable: the
    argument principle counts the roots of ``det Delta`` in ``Re s >= abscissa / 2`` and in a small
    square around 0, and the verdict holds when every root counted is at 0 and they are the 3 of
    the common rotation (:func:`certify_stable`).

    The split: a ring in label order with equal bodies factors into Fourier blocks (the twisted
    state with winding 0 is synchronization), 3 x 3 each; otherwise :func:`ball_blocks` (per
    principal axis for equal bodies with scalar ``K_D,i + P_i``, else one ``3n x 3n`` block).

    Parameters
    ----------
    system : System
    abscissa : float < 0
        the (numerical) spectral abscissa the count is to confirm.
    max_block : int
        blocks larger than this are not counted (``certified`` false, with the reason).

    Returns
    -------
    dict ``kind`` (``"argument principle"``), ``certified``, ``delta``, ``zeros_in_half_plane``,
    ``zeros_at_origin``, ``segments``, ``split``, ``reason`` (why not certified, or ``None``).

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> c = certify_synchronization(preset("paper-sim2").system, -0.12)
    >>> c["certified"], c["zeros_in_half_plane"], c["zeros_at_origin"], c["split"]
    (True, 3, 3, 'principal axes')
    """
    out = {"kind": "argument principle", "certified": False, "delta": None, "zeros_in_half_plane": None,
           "zeros_at_origin": None, "segments": 0, "split": None, "reason": None}
    if not abscissa < 0:
        return {**out, "reason": f"the abscissa {abscissa:.6g} is not negative: nothing to certify"}
    blocks, split = synchronization_blocks(system)
    size = max(b.size for b in blocks)
    out["split"] = split
    if size > max_block:
        return {**out, "reason": f"a {size} x {size} block is beyond the counted size {max_block}"}
    # the exact kernel of Delta(0) per block: the Laplacian's (nullity 1 on a connected graph) times the 3 axes
    nullity = twisted_nullity(system.n, 0) if split == "Fourier modes" else \
        (1, 1, 1) if split == "principal axes" else (3,)
    c = certify_at_nullity(blocks, abscissa, nullity)
    return {**out, **c}
