"""Local stability of an unsynchronized equilibrium: its rightmost characteristic roots, its zero
roots with their reasons, and a verdict (stable, unstable, or degenerate).

The linear model is :func:`~attsync_verify.analysis.linearize.linearize_about` (any equilibrium;
:func:`~attsync_verify.analysis.linearize.twisted_blocks` for a twisted ring state of equal bodies,
an exact Fourier split compared with the unsplit problem in the tests); the roots come from the
collocation + Newton of :mod:`attsync_verify.analysis.stability`.

Zero roots. Every equilibrium lies on a manifold of equilibria swept by left multiplication
``R_i -> G R_i`` (a symmetry of the closed loop) and right multiplication ``R_i -> R_i G`` (which
maps equilibria to equilibria because at ``w = 0`` the inertia does not enter, but is not a
symmetry of the dynamics when the inertias are anisotropic). Their tangent directions are in the
kernel of ``Delta(0)``: 3 at synchronization, 5 at a twisted state. A further kernel is
*degenerate*: the linearization alone does not decide stability there.

Verdict: ``stable`` when every non-zero root has ``Re s < 0`` and the zero roots are exactly the
symmetry directions, each semisimple (then a small perturbation converges to a nearby equilibrium
of the manifold); ``unstable`` when a root has ``Re s > 0``; otherwise ``degenerate``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from ..core.system import System
from ..errors import ConfigError
from . import stability as st
from .equilibria import equilibrium_residual, ring_order, twisted_state, unit_axis
from .linearize import QuasiPolynomial, linearize_about, symmetry_directions, twisted_blocks

__all__ = ["EQUILIBRIUM_ZERO_TOL", "equilibrium_blocks", "zero_root_reasons", "equilibrium_spectrum",
           "axis_note", "twisted_spectrum", "modal_rate"]

#: Collocation eigenvalues with ``|s| < EQUILIBRIUM_ZERO_TOL * scale`` are counted as zero roots
#: (looser than at synchronization: a degenerate equilibrium may carry non-semisimple zero roots,
#: which collocation splits into a cluster of radius ~ sqrt(rounding)).
EQUILIBRIUM_ZERO_TOL = 1e-6

LEFT_REASON = ("global rotation R_i -> G R_i: a symmetry of the closed loop (every term of (6) is relative), "
               "so every rotated copy is an equilibrium")
RIGHT_REASON = ("right multiplication R_i -> R_i G (for a twisted state: tilting the twist axis): it maps "
                "equilibria to equilibria (at w = 0 the inertia does not enter), so the equilibria form a manifold, "
                "but it is not a symmetry of the dynamics when H is anisotropic: nearby equilibria have other spectra")
RIGHT_ANGLE_REASON = ("edge angle 90 deg (cos(2 pi q / n) = 0): the torque about the twist axis, "
                      "k_P [sin(theta_i - theta_(i-1)) - sin(theta_(i+1) - theta_i)], has no first-order dependence "
                      "on the twist angles, so the relative rotations about the axis are neutral to first order "
                      "(on ring:4 a one-parameter family of equilibria with edge angles 90 + u, 90 - u, 90 + u, 90 - u "
                      "deg passes through the twisted state); the linearization does not decide stability")
EXTRA_REASON = ("Delta(0) has a kernel beyond the symmetry directions: the equilibrium is degenerate and the "
                "linearization does not decide its stability")


def _is_equal_bodies(system: System) -> bool:
    KP = system.gains.K_D + system.gains.P
    return all(np.array_equal(system.inertia[0], h) for h in system.inertia) and \
        all(np.array_equal(KP[0], k) for k in KP)


def equilibrium_blocks(system: System, R: ArrayLike, *, twisted: dict | None = None) -> list[QuasiPolynomial]:
    """The characteristic matrix about an equilibrium, split when an exact split exists.

    Parameters
    ----------
    system : System
    R : (n, 3, 3) the equilibrium.
    twisted : ``{"q": q, "axis": a}`` when ``R`` is the twisted state ``twisted_state(n, q, a)``
        on a ring in label order: then (with equal bodies) the Fourier blocks.

    Returns
    -------
    list of QuasiPolynomial

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import paper_system
    >>> s = paper_system(named_topology("ring:5"))
    >>> len(equilibrium_blocks(s, twisted_state(5, 1), twisted={"q": 1, "axis": [0, 0, 1]}))
    3
    """
    if twisted is not None and ring_order(system.network) == list(range(system.n)) and _is_equal_bodies(system) \
            and system.uniform_delay:  # per-link delays break the circulant structure: the unsplit matrix
        return twisted_blocks(system, int(twisted["q"]), twisted["axis"])
    return [linearize_about(system, R)]


def zero_root_reasons(system: System, R: ArrayLike, *, twisted: dict | None = None) -> dict:
    """The kernel of ``Delta(0)`` at an equilibrium, split into its reasons.

    Parameters
    ----------
    system : System
    R : (n, 3, 3)
    twisted : as in :func:`equilibrium_blocks` (names the 90-degree degeneracy)

    Returns
    -------
    dict ``nullity_of_Delta0``, ``symmetry`` (dimension of the equilibrium manifold's tangent),
    ``symmetry_in_kernel`` (the symmetry directions are in the kernel, to rounding), ``extra``
    (nullity beyond them) and ``reasons``: a list of ``{"count", "reason"}``

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import paper_system
    >>> z = zero_root_reasons(paper_system(named_topology("ring:5")), twisted_state(5, 1))
    >>> z["nullity_of_Delta0"], [r["count"] for r in z["reasons"]]
    (5, [3, 2])
    """
    R = np.asarray(R, dtype=np.float64)
    D0 = linearize_about(system, R)(0.0).real
    sv = np.linalg.svd(D0, compute_uv=False)
    nullity = int(np.sum(sv < 1e-9 * max(sv[0], 1.0)))
    U, dims = symmetry_directions(R)
    in_kernel = bool(np.abs(D0 @ U).max() <= 1e-9 * max(sv[0], 1.0))
    k = dims["total"]
    reasons = [{"count": 3, "reason": LEFT_REASON}]
    if k > 3:
        reasons.append({"count": k - 3, "reason": RIGHT_REASON})
    extra = nullity - k
    if extra > 0:
        right_angle = twisted is not None and abs(4 * int(twisted["q"]) - system.n) == 0
        reasons.append({"count": extra, "reason": RIGHT_ANGLE_REASON if right_angle else EXTRA_REASON})
    return {"nullity_of_Delta0": nullity, "symmetry": k, "symmetry_in_kernel": in_kernel, "extra": max(extra, 0),
            "reasons": reasons}


def axis_note(system: System) -> str:
    """One sentence on whether the spectrum of a twisted state depends on its axis.

    Parameters
    ----------
    system : System

    Returns
    -------
    str

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import paper_system
    >>> axis_note(paper_system(named_topology("ring:5"), K_D=0.0)).startswith("anisotropic")
    True
    """
    iso = all(np.allclose(h, h[0, 0] * np.eye(3), rtol=0, atol=1e-12 * abs(h[0, 0])) for h in system.inertia)
    if iso:
        return "isotropic inertias: the spectrum of a twisted state does not depend on its axis"
    return ("anisotropic inertias: the spectrum of a twisted state depends on its axis (given in the frame of the "
            "inertias); right multiplication R_i -> R_i G moves the axis along the manifold of equilibria")


def equilibrium_spectrum(system: System, R: ArrayLike, *, twisted: dict | None = None, order: int | None = None,
                         count: int = 6, tol: float = 1e-10, recheck: bool = True) -> dict:
    """Rightmost roots, zero roots (with reasons) and the local-stability verdict at an equilibrium.

    Parameters
    ----------
    system : System
    R : (n, 3, 3) the equilibrium (``max_i |sum_j skew_vee(R_j^T R_i)| <= tol`` is required).
    twisted : ``{"q", "axis"}`` for a twisted state in ring order (exact Fourier split).
    order : collocation order (default :func:`~attsync_verify.analysis.stability.default_order`).
    count : number of rightmost roots (``Im >= 0``, zero roots excluded).
    tol : largest residual accepted as an equilibrium.
    recheck : recompute the abscissa at order N + 8 for the error estimate (else the error estimate
        is the relative smallest singular value of Delta at the roots, plus 1e-13).

    Returns
    -------
    dict ``spectral_abscissa``, ``rightmost_roots`` (as in ``stability --json``), ``zero_roots``
    (``count``, ``nullity_of_Delta0``, ``algebraically_simple``, ``symmetry``, ``extra``,
    ``reasons``), ``verdict`` (``stable`` | ``unstable`` | ``degenerate``), ``residual``,
    ``error_estimate`` (change of the abscissa at order N + 8), ``axis_note``, ``split``

    Raises
    ------
    ConfigError
        when ``R`` is not an equilibrium.

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import paper_system
    >>> out = equilibrium_spectrum(paper_system(named_topology("ring:5")), twisted_state(5, 1),
    ...                            twisted={"q": 1, "axis": [0, 0, 1]}, count=2)
    >>> round(out["spectral_abscissa"], 6), out["verdict"], out["zero_roots"]["count"]
    (-0.166386, 'stable', 5)
    """
    R = np.asarray(R, dtype=np.float64)
    res = equilibrium_residual(R, system.network)
    if not res <= tol:
        raise ConfigError(f"the given state is not an equilibrium: max_i |sum_j skew_vee(R_j^T R_i)| = {res:.3g} "
                          f"> {tol:g}")
    blocks = equilibrium_blocks(system, R, twisted=twisted)
    rs = st.rightmost_roots(blocks, order=order, count=count, zero_tol=EQUILIBRIUM_ZERO_TOL)
    fine = st.rightmost_roots(blocks, order=rs.order + 8, count=1, zero_tol=EQUILIBRIUM_ZERO_TOL) if recheck else rs
    z = zero_root_reasons(system, R, twisted=twisted)
    zero = {"count": rs.zero_roots["count"], "nullity_of_Delta0": z["nullity_of_Delta0"],
            "algebraically_simple": rs.zero_roots["algebraically_simple"], "symmetry": z["symmetry"],
            "symmetry_in_kernel": z["symmetry_in_kernel"], "extra": z["extra"], "reasons": z["reasons"],
            "expected": z["symmetry"]}
    err = abs(rs.abscissa - fine.abscissa) + max(rs.sigma_min + (0.0,)) + 1e-13
    clean = zero["count"] == z["symmetry"] == z["nullity_of_Delta0"] and zero["algebraically_simple"] \
        and z["symmetry_in_kernel"]
    if rs.abscissa > err:
        verdict = "unstable"
    elif rs.abscissa < -err and clean:
        verdict = "stable"
    else:
        verdict = "degenerate"
    d = rs.as_dict()
    d.update(zero_roots=zero, verdict=verdict, residual=res, error_estimate=err, axis_note=axis_note(system),
             split=[b.label for b in blocks], order_check=fine.order if recheck else None,
             abscissa_order_check=fine.abscissa if recheck else None)
    return d


def twisted_spectrum(system: System, q: int, axis: ArrayLike = (0.0, 0.0, 1.0), **kw: Any) -> dict:
    """:func:`equilibrium_spectrum` at the twisted state ``twisted_state(n, q, axis)`` of ``system``'s ring.

    Parameters
    ----------
    system : System on ``ring:n`` (edges ``(i, i+1 mod n)``).
    q : int, ``1 <= q < n / 2``.
    axis : (3,) twist axis, default ``e_z``.
    **kw : passed to :func:`equilibrium_spectrum` (``order``, ``count``).

    Returns
    -------
    dict (as :func:`equilibrium_spectrum`) plus ``q``, ``axis``, ``edge_angle_deg``

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import paper_system
    >>> twisted_spectrum(paper_system(named_topology("ring:3")), 1, count=1)["verdict"]
    'unstable'
    """
    if ring_order(system.network) != list(range(system.n)):
        raise ConfigError(f"a twisted state needs a ring with edges (i, i+1 mod n), got {system.network.name!r}")
    a = unit_axis(axis)
    R = twisted_state(system.n, q, a)
    out = equilibrium_spectrum(system, R, twisted={"q": q, "axis": a.tolist()}, **kw)
    out.update(q=int(q), axis=a.tolist(), edge_angle_deg=360.0 * q / system.n)
    return out


def modal_rate(system: System, R: ArrayLike, root: complex, t: ArrayLike, Rt: ArrayLike, wt: ArrayLike,
               window: tuple[float, float]) -> float:
    """Growth rate of the modal coordinate of ``root`` along a (nonlinear) run near the equilibrium ``R``.

    ``x_i = log(R_i^T R_i(t))`` and ``w`` feed :func:`~attsync_verify.analysis.stability.modal_amplitude`
    with the linearization about ``R`` (its left eigenvector annihilates the zero modes, so the
    drift along the manifold of equilibria does not enter).

    Parameters
    ----------
    system : System
    R : (n, 3, 3) equilibrium
    root : complex, a characteristic root (not zero)
    t : (S,) uniform sample times; Rt : (S, n, 3, 3); wt : (S, n, 3)
    window : (t1, t2) for the least-squares slope

    Returns
    -------
    float, the slope of ``log |p(t)|``

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import paper_system
    >>> s = paper_system(named_topology("ring:5"))
    >>> R = twisted_state(5, 1)
    >>> from attsync_verify.core import so3
    >>> t = np.arange(0, 10.01, 0.05)
    >>> x = np.ones((t.size, 5, 3)) * [0.0, 0.0, 1e-3]  # along the manifold: no modal amplitude
    >>> lam = twisted_spectrum(s, 1, count=1)["rightmost_roots"][0]
    >>> p = st.modal_amplitude(s, complex(lam["re"], lam["im"]), t, x, 0 * x, qp=linearize_about(s, R))[1]
    >>> bool(p.std() < 1e-15)
    True
    """
    from ..core import so3

    Rt = np.asarray(Rt, dtype=np.float64)
    X = so3.log(np.swapaxes(np.asarray(R), -1, -2)[None] @ Rt)
    tt, p = st.modal_amplitude(system, root, np.asarray(t), X, np.asarray(wt), qp=linearize_about(system, R))
    return st.growth_rate(tt, p, window)
