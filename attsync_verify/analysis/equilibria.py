"""Unsynchronized equilibria of the closed loop (1), (2), (6): twisted ring states, polishing a
simulated end state into an exact equilibrium, and a canonical form for a catalogue.

An equilibrium (with ``w = 0`` and the constant history it implies) is an attitude set with
``sum_{j in N_i} skew_vee(R_j^T R_i) = 0`` for every body i: the torque (6) is then zero whatever
the gains, the inertias and the delay. Left multiplication ``R_i -> G R_i`` (a symmetry of (6)) and
right multiplication ``R_i -> R_i G`` (at ``w = 0`` the inertia does not enter) map equilibria to
equilibria.

Twisted states (``ring:n``, winding ``1 <= q < n/2``, unit axis ``a`` in the frame in which the
inertias are given): ``R_i = exp(2 pi q i / n S(a))``. Every edge has relative angle
``2 pi q / n``; both neighbours of a body pull with ``sin(2 pi q / n) a`` in opposite directions,
so the torques cancel. The symbolic proof for every n, q, a, gain, inertia and delay is
:mod:`attsync_verify.analysis.symbolic.equilibria`.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..core.metrics import edge_angles
from ..core.network import Network
from ..errors import ConfigError
from .theorem2 import residual24

__all__ = ["unit_axis", "twisted_state", "ring_order", "parse_equilibrium", "equilibrium_residual",
           "coupling_jacobian", "polish_equilibrium", "twist_of", "canonical_form"]

FloatArray = NDArray[np.float64]


def unit_axis(axis: ArrayLike) -> FloatArray:
    """``axis / |axis|`` for a finite, non-zero 3-vector.

    Parameters
    ----------
    axis : (3,)

    Returns
    -------
    (3,) unit vector

    Examples
    --------
    >>> unit_axis([0, 0, 2])
    array([0., 0., 1.])
    """
    a = np.asarray(axis, dtype=np.float64)
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ConfigError(f"the twist axis must be 3 finite numbers, got {np.asarray(axis).tolist()!r}")
    norm = float(np.linalg.norm(a))
    if norm < 1e-12:
        raise ConfigError(f"the twist axis must be non-zero, got {a.tolist()!r}")
    return a / norm


def twisted_state(n: int, q: int, axis: ArrayLike = (0.0, 0.0, 1.0)) -> FloatArray:
    """The twisted ring state ``R_i = exp(2 pi q i / n S(a))``, ``i = 0 .. n-1``.

    Parameters
    ----------
    n : int, ``>= 3`` (the ring ``ring:n``).
    q : int, the winding number, ``1 <= q < n / 2``.
    axis : (3,) twist axis (normalised), default ``e_z``.

    Returns
    -------
    (n, 3, 3) attitudes

    Examples
    --------
    >>> R = twisted_state(4, 1)
    >>> np.round(R[1], 12) + 0.0
    array([[ 0., -1.,  0.],
           [ 1.,  0.,  0.],
           [ 0.,  0.,  1.]])
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
        raise ConfigError(f"a ring needs n >= 3 bodies, got {n!r}")
    if isinstance(q, bool) or not isinstance(q, (int, np.integer)) or not (1 <= q and 2 * q < n):
        raise ConfigError(f"the winding q must be an integer with 1 <= q < n/2 = {n / 2:g}, got {q!r}")
    a = unit_axis(axis)
    return so3.exp(np.outer(2.0 * np.pi * q * np.arange(n) / n, a))


def ring_order(network: Network) -> list[int] | None:
    """The nodes of a cycle graph in cyclic order from node 0 towards its smaller neighbour, or
    ``None`` if the graph is not a single cycle.

    Parameters
    ----------
    network : Network

    Returns
    -------
    list of int or None

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> ring_order(named_topology("ring:5")), ring_order(named_topology("path:4"))
    ([0, 1, 2, 3, 4], None)
    """
    if network.n < 3 or network.n_edges != network.n or np.any(network.degrees != 2):
        return None
    order = [0]
    prev, cur = 0, int(min(network.neighbours(0)))
    while cur != 0:
        order.append(cur)
        nxt = [int(v) for v in network.neighbours(cur) if v != prev]
        prev, cur = cur, nxt[0]
        if len(order) > network.n:
            return None
    return order if len(order) == network.n else None


def parse_equilibrium(spec: str) -> dict:
    """Parse ``twisted:Q`` or ``twisted:Q:AX,AY,AZ`` (axis default ``e_z``).

    Parameters
    ----------
    spec : str

    Returns
    -------
    dict with ``kind`` ("twisted"), ``q`` (int) and ``axis`` (unit, list of 3 floats)

    Examples
    --------
    >>> parse_equilibrium("twisted:1")
    {'kind': 'twisted', 'q': 1, 'axis': [0.0, 0.0, 1.0]}
    >>> parse_equilibrium("twisted:2:1,0,0")["axis"]
    [1.0, 0.0, 0.0]
    """
    parts = str(spec).split(":")
    if parts[0] != "twisted" or len(parts) not in (2, 3):
        raise ConfigError(f"--equilibrium must be twisted:Q[:AX,AY,AZ] or a case .json file, got {spec!r}")
    try:
        q = int(parts[1])
    except ValueError:
        raise ConfigError(f"--equilibrium {spec!r}: the winding Q must be an integer, got {parts[1]!r}") from None
    axis = [0.0, 0.0, 1.0]
    if len(parts) == 3:
        try:
            axis = [float(x) for x in parts[2].split(",")]
        except ValueError:
            raise ConfigError(f"--equilibrium {spec!r}: the axis must be three numbers AX,AY,AZ") from None
        if len(axis) != 3:
            raise ConfigError(f"--equilibrium {spec!r}: the axis must be three numbers AX,AY,AZ")
    return {"kind": "twisted", "q": q, "axis": unit_axis(axis).tolist()}


def equilibrium_residual(R: ArrayLike, network: Network) -> float:
    """``max_i |sum_{j in N_i} skew_vee(R_j^T R_i)|``: zero exactly at an equilibrium (with ``w = 0``).

    Parameters
    ----------
    R : (n, 3, 3)
    network : Network

    Returns
    -------
    float

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> equilibrium_residual(twisted_state(5, 2), named_topology("ring:5")) < 1e-15
    True
    """
    return float(residual24(np.asarray(R, dtype=np.float64), network))


def coupling_jacobian(A: ArrayLike) -> FloatArray:
    """``G(A) = (tr(A) I - A^T) / 2``: the linear map with ``skew_vee(A S(x)) = G(A) x``
    (and ``skew_vee(S(x) A) = G(A^T) x``).

    Parameters
    ----------
    A : (..., 3, 3)

    Returns
    -------
    (..., 3, 3)

    Examples
    --------
    >>> coupling_jacobian(np.eye(3))  # at synchronization the coupling is the identity
    array([[1., 0., 0.],
           [0., 1., 0.],
           [0., 0., 1.]])
    """
    A = np.asarray(A, dtype=np.float64)
    tr = np.trace(A, axis1=-2, axis2=-1)[..., None, None]
    return 0.5 * (tr * np.eye(3) - np.swapaxes(A, -1, -2))


def _torque_sum(R: FloatArray, network: Network) -> FloatArray:
    rel = np.swapaxes(R[network.dst], -1, -2) @ R[network.src]
    return network.pair_sum(so3.skew_vee(rel))  # (n, 3)


def polish_equilibrium(R: ArrayLike, network: Network, *, tol: float = 1e-13, max_iter: int = 40) -> dict:
    """Newton's method (minimum-norm steps) on ``sum_{j in N_i} skew_vee(R_j^T R_i) = 0`` from ``R``.

    The Jacobian at ``R_i exp(S(x_i))``, ``x = 0``, is the symmetric matrix ``Delta(0) / k_P`` of the
    linearization (singular along the symmetry directions, hence least-squares steps); updates
    stay on SO(3) (``R_i <- R_i exp(S(x_i))``).

    Parameters
    ----------
    R : (n, 3, 3) a state near an equilibrium (e.g. the end of a settled run).
    network : Network
    tol : float, residual at which to stop.
    max_iter : int

    Returns
    -------
    dict with ``R`` (n, 3, 3), ``residual``, ``initial_residual``, ``iterations``, ``converged``,
    ``distance`` (largest ``|x_i|`` moved, rad)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> R0 = twisted_state(6, 1) @ so3.exp(np.full((6, 3), 1e-3))
    >>> out = polish_equilibrium(R0, named_topology("ring:6"))
    >>> out["converged"], out["residual"] < 1e-13
    (True, True)
    """
    R = so3.validate_rotations(np.asarray(R, dtype=np.float64), "equilibrium R", atol=1e-8)
    n = network.n
    moved = np.zeros((n, 3))
    r0 = res = float(np.abs(_torque_sum(R, network)).max())
    it = 0
    for it in range(1, max_iter + 1):  # noqa: B007 (the count is read after the loop)
        F = _torque_sum(R, network).reshape(-1)
        res = float(np.abs(F).max())
        if res <= tol:
            break
        J = np.zeros((3 * n, 3 * n))
        for i, j in zip(network.src.tolist(), network.dst.tolist(), strict=True):
            Q = R[j].T @ R[i]
            J[3 * i:3 * i + 3, 3 * i:3 * i + 3] += coupling_jacobian(Q)
            J[3 * i:3 * i + 3, 3 * j:3 * j + 3] -= coupling_jacobian(Q.T)
        x = np.linalg.lstsq(J, -F, rcond=1e-10)[0].reshape(n, 3)
        R = R @ so3.exp(x)
        moved += x
    res = float(np.abs(_torque_sum(R, network)).max())
    return {"R": R, "residual": res, "initial_residual": r0, "iterations": it, "converged": res <= 10 * tol,
            "distance": float(np.linalg.norm(moved, axis=-1).max())}


def twist_of(R: ArrayLike, network: Network, *, atol: float = 1e-6) -> dict | None:
    """Whether an equilibrium on a ring is a twisted state ``exp(2 pi q i / n S(b)) G``, and its
    winding ``q`` and body-frame axis ``a = G^T b`` (the axis that decides its spectrum).

    Twisted means: every relative rotation ``R_i^T R_{i+1}`` along the ring is the same rotation,
    of angle ``2 pi q / n``. Then its spectrum equals that of ``twisted:q:a``.

    Parameters
    ----------
    R : (n, 3, 3)
    network : Network (a ring; anything else returns None)
    atol : float

    Returns
    -------
    dict ``q``, ``axis`` (unit, body frame) or None

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> tw = twist_of(so3.exp(np.array([0.3, 0, 0])) @ twisted_state(7, 2, (0, 1, 0)), named_topology("ring:7"))
    >>> tw["q"], np.round(tw["axis"], 9) + 0.0
    (2, array([0., 1., 0.]))
    """
    order = ring_order(network)
    if order is None:
        return None
    R = np.asarray(R, dtype=np.float64)[order]
    n = len(order)
    rel = np.swapaxes(R, -1, -2) @ np.roll(R, -1, axis=0)  # R_i^T R_{i+1}
    if np.abs(rel - rel[0]).max() > atol:
        return None
    v = so3.log(rel[0])
    ang = float(np.linalg.norm(v))
    q = int(round(ang * n / (2.0 * np.pi)))
    if q < 1 or 2 * q >= n or abs(ang - 2.0 * np.pi * q / n) > atol:
        return None
    return {"q": q, "axis": (v / ang).tolist(), "order": order}


def _relabellings(network: Network) -> list[list[int]]:
    """Automorphisms of the graph as node permutations (dihedral group on rings), identity first."""
    order = ring_order(network)
    n = network.n
    if order is not None:
        perms = []
        for s in range(n):
            for d in (1, -1):
                perms.append([order[(s + d * k) % n] for k in range(n)])
        return perms
    if network.n > 12:
        return [list(range(n))]
    import networkx as nx

    g = network.to_networkx()
    gm = nx.algorithms.isomorphism.GraphMatcher(g, g)
    perms = []
    for m in gm.isomorphisms_iter():
        perms.append([m[k] for k in range(n)])
        if len(perms) >= 5040:
            break
    return perms


def canonical_form(R: ArrayLike, network: Network, *, digits: int = 3) -> dict:
    """A canonical description of an equilibrium up to global rotation and relabelling.

    Edge angles do not change under ``R_i -> G R_i``; relabellings are the graph's automorphisms
    (on a ring: its rotations and reflections). The canonical labelling is the one whose edge
    angles, read in the graph's edge order, are lexicographically smallest (rounded to ``digits``
    decimals of a degree); the canonical attitudes are ``R_{p(0)}^T R_{p(i)}`` in that labelling.

    Parameters
    ----------
    R : (n, 3, 3)
    network : Network
    digits : int

    Returns
    -------
    dict ``signature`` (tuple of rounded edge angles, deg), ``edge_angles_deg``, ``relabelling``
    (node ``i`` of the canonical form is node ``relabelling[i]``), ``R`` (canonical attitudes)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> net = named_topology("ring:5")
    >>> a = canonical_form(twisted_state(5, 1), net)["signature"]
    >>> b = canonical_form(so3.exp(np.array([0, 1.0, 0])) @ twisted_state(5, 1)[::-1], net)["signature"]
    >>> a == b, a[0]
    (True, 72.0)
    """
    R = np.asarray(R, dtype=np.float64)
    best = None
    for p in _relabellings(network):
        Rp = R[p]
        # an automorphism maps edges to edges; read the angles in the canonical edge order
        ang = np.degrees(edge_angles(Rp, network))
        key = tuple(round(float(x), digits) for x in ang)
        if best is None or key < best[0]:
            best = (key, p, ang)
    if best is None:  # _relabellings always gives at least the identity
        raise ConfigError(f"no relabelling of {network.name!r}")
    key, p, ang = best
    Rc = np.swapaxes(R[p[0]], -1, -2)[None] @ R[p]
    return {"signature": key, "edge_angles_deg": [float(x) for x in ang], "relabelling": [int(k) for k in p],
            "R": Rc, "max_edge_angle_deg": float(max(ang))}
