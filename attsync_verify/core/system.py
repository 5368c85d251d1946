"""Bodies, gains and delays: the closed loop (1), (2), (6) of Wang & Xie (2011), and
Theorem 1's gain rule ``K_D,i >= T k_P |N_i| I``.

Delays are constant. The paper's one delay ``T`` on every link is the special case of per-link
delays ``T_ij`` (body i receives body j's data ``T_ij`` late, one value per ordered pair, symmetric
or not): a :class:`System` keeps ``delay`` (the largest delay, which sizes every history) and
``link_delays`` (None when every link has the one delay ``delay``, else one value per ordered pair in
the network's ``src``/``dst`` order). Per-link delays that are all equal are stored as one delay, so
a uniform system written per link is the uniform system, bitwise.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import ConfigError, NotSPDError, ShapeError
from .network import Network
from .validation import positive_number

__all__ = [
    "Gains",
    "System",
    "PAPER_INERTIA",
    "PAPER_K_V",
    "PAPER_K_P",
    "PAPER_P",
    "PAPER_DELAY",
    "paper_system",
    "per_body_matrices",
    "theorem1_K_D",
    "theorem1_margin",
    "meets_theorem1",
    "fastest_rate",
    "RK4_STABILITY_LIMIT",
    "DelayInput",
    "link_delays_from",
    "require_uniform_delay",
    "per_link_rule",
]

#: What ``System.build(delay=...)`` takes: one delay for every link, a mapping ``{(i, j): T_ij}``
#: over every ordered pair (zero-based), or an (n, n) array with ``T_ij`` on the ordered pairs and 0
#: elsewhere.
DelayInput = float | int | Mapping[tuple[int, int], float] | ArrayLike

#: RK4's stability interval on the negative real axis is [-2.785, 0]: a step with
#: ``dt * fastest_rate(system) > RK4_STABILITY_LIMIT`` is numerically unstable.
RK4_STABILITY_LIMIT = 2.785

#: The inertia of every body in the paper's simulation section (kg m^2).
PAPER_INERTIA = np.array([[30.0, 8.0, 9.0], [8.0, 21.0, 6.0], [9.0, 6.0, 25.0]])
PAPER_INERTIA.flags.writeable = False
#: The paper's gains and delay (simulation section): k_v = 5, k_P = 20, P_i = 5 I, T = 1 s. The paper's
#: two simulations differ only in K_D,i: 0 (simulation 1) and T k_P |N_i| I (simulation 2, the rule).
PAPER_K_V = 5.0
PAPER_K_P = 20.0
PAPER_P = 5.0
PAPER_DELAY = 1.0


def per_body_matrices(value: ArrayLike, n: int, name: str, *, allow_zero: bool = False) -> NDArray[np.float64]:
    """Expand a gain or inertia to shape ``(n, 3, 3)`` and check it is symmetric positive
    definite (semidefinite zero allowed when ``allow_zero``, for ``K_D``).

    Parameters
    ----------
    value : number, (3, 3), (n,) or (n, 3, 3) array_like
        a number (times I), one 3x3 matrix for every body, a list of n numbers, or a list of
        n 3x3 matrices.
    n : int
        number of bodies.
    name : str
        how error messages name the gain.
    allow_zero : bool
        accept positive semidefinite matrices (``K_D`` may be 0).

    Returns
    -------
    ndarray, shape (n, 3, 3), read-only

    Raises
    ------
    ShapeError, NotSPDError, ConfigError
        the message names the first failing body.

    Examples
    --------
    >>> per_body_matrices(5.0, 2, "P")[1].tolist()
    [[5.0, 0.0, 0.0], [0.0, 5.0, 0.0], [0.0, 0.0, 5.0]]
    """
    try:
        a = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(f"`{name}` must be a number, a 3x3 matrix or a list of them, got {value!r}") from None
    if a.ndim == 0:
        a = np.broadcast_to(a * np.eye(3), (n, 3, 3))
    elif a.shape == (3, 3):
        a = np.broadcast_to(a, (n, 3, 3))
    elif a.shape == (n,):
        a = a[:, None, None] * np.eye(3)
    elif a.shape != (n, 3, 3):
        raise ShapeError(
            f"Expected `{name}` to be a number, a 3x3 matrix, {n} numbers or shape ({n}, 3, 3), got shape {a.shape}"
        )
    a = np.array(a, dtype=np.float64)
    if not np.all(np.isfinite(a)):
        raise ShapeError(f"`{name}` contains NaN or inf")
    # vectorised over bodies; the message names the first failing body (symmetry checked first)
    scale = np.maximum(1.0, np.abs(a).max(axis=(1, 2)))
    asym = np.any(np.abs(a - np.swapaxes(a, -1, -2)) > 1e-12 * scale[:, None, None], axis=(1, 2))
    lam = np.linalg.eigvalsh(a)[:, 0]
    bad_eig = lam < -1e-12 * scale if allow_zero else lam <= 0
    bad = np.flatnonzero(asym | bad_eig)
    if bad.size:
        i = int(bad[0])
        if asym[i]:
            raise NotSPDError(f"`{name}` of body {i + 1} is not symmetric: {a[i].tolist()}")
        if allow_zero:
            raise NotSPDError(f"`{name}` of body {i + 1} is not positive semidefinite "
                              f"(smallest eigenvalue {lam[i]:.6g})")
        raise NotSPDError(f"`{name}` of body {i + 1} is not positive definite (smallest eigenvalue {lam[i]:.6g})")
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class Gains:
    """Gains of the control law (6): scalars ``k_v``, ``k_P``; per-body ``P`` (SPD) and
    ``K_D`` (SPD or zero), each of shape ``(n, 3, 3)`` once bound to a network.

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = System.build(named_topology("path:2"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0, delay=1.0)
    >>> s.gains.as_dict()["k_P"]
    20.0
    """

    k_v: float
    k_P: float
    P: NDArray[np.float64]
    K_D: NDArray[np.float64]

    def as_dict(self) -> dict:
        """Plain data (lists) for JSON.

        Returns
        -------
        dict with ``k_v``, ``k_P``, ``P``, ``K_D``
        """
        return {"k_v": self.k_v, "k_P": self.k_P, "P": self.P.tolist(), "K_D": self.K_D.tolist()}


@dataclass(frozen=True, eq=False)
class System:
    """n rigid bodies on a network with the delayed law (6).

    Parameters
    ----------
    network : Network
    inertia : array_like
        ``H_i``: a number, a 3x3 SPD matrix for every body, or shape ``(n, 3, 3)``.
    k_v, k_P : float
        positive scalar gains.
    P : array_like
        ``P_i`` (SPD), as for ``inertia``.
    K_D : array_like or "theorem1"
        ``K_D,i`` (SPD or zero); ``"theorem1"`` means ``delay * k_P * |N_i| * I``.
    delay : float
        the communication delay ``T > 0`` (named ``delay`` in code); with per-link delays, the
        largest of them (``T_max``, the length of every history).
    link_delays : ndarray, shape (2E,), or None
        None: one delay on every link. Else ``T_ij`` per ordered pair in the network's ``src``/``dst``
        order (read-only; not all equal).

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = System.build(named_topology("paper-tree"), inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0,
    ...                  K_D="theorem1", delay=1.0)
    >>> s.n, float(s.gains.K_D[1, 0, 0])  # body 2 has 3 neighbours: T k_P |N_i| = 60
    (6, 60.0)
    """

    network: Network
    inertia: NDArray[np.float64]
    gains: Gains
    delay: float
    link_delays: NDArray[np.float64] | None = None
    H_inv: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "H_inv", np.linalg.inv(self.inertia))

    @classmethod
    def build(cls, network: Network, *, inertia: ArrayLike, k_v: float, k_P: float, P: ArrayLike,
              K_D: ArrayLike | str, delay: DelayInput) -> System:
        """Validate and bind gains, inertia and delay to ``network``.

        Parameters
        ----------
        network : Network
        inertia, P : array_like
            see :func:`per_body_matrices` (SPD).
        k_v, k_P : float
            positive.
        delay : float, mapping or (n, n) array_like
            one delay ``T > 0`` on every link, or per-link delays (see :func:`link_delays_from`).
        K_D : array_like or "theorem1"
            SPD or zero; ``"theorem1"``: ``delay * k_P * |N_i| * I`` (with per-link delays, ``delay``
            is the largest, ``T_max``).

        Returns
        -------
        System

        Examples
        --------
        >>> from attsync_verify.core.network import named_topology
        >>> System.build(named_topology("path:2"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1",
        ...              delay=0.5).gains.K_D[0].diagonal().tolist()
        [10.0, 10.0, 10.0]

        Raises
        ------
        ConfigError, ShapeError, NotSPDError
            before anything is built.
        """
        if not isinstance(network, Network):
            raise ConfigError(f"`network` must be a Network, got {type(network).__name__}")
        n = network.n
        T_max, links = link_delays_from(network, delay)
        k_v = positive_number(k_v, "`k_v`")
        k_P = positive_number(k_P, "`k_P`")
        H = per_body_matrices(inertia, n, "inertia")
        P_ = per_body_matrices(P, n, "P")
        if isinstance(K_D, str):
            if K_D != "theorem1":
                raise ConfigError(f"`K_D` must be a number, matrix, list or 'theorem1', got {K_D!r}")
            KD = theorem1_K_D(network, k_P=k_P, delay=T_max)
        else:
            KD = per_body_matrices(K_D, n, "K_D", allow_zero=True)
        return cls(network=network, inertia=H, gains=Gains(k_v=k_v, k_P=k_P, P=P_, K_D=KD), delay=T_max,
                   link_delays=links)

    def with_gains(self, **changes: Any) -> System:
        """A copy with some of ``k_v``, ``k_P``, ``P``, ``K_D``, ``delay`` replaced (validated).

        Parameters
        ----------
        **changes
            keyword arguments of :meth:`build` (other names are a ConfigError).

        Returns
        -------
        System

        Examples
        --------
        >>> from attsync_verify.core.network import named_topology
        >>> s = System.build(named_topology("path:2"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0, delay=1.0)
        >>> s.with_gains(k_v=2.0).gains.k_v
        2.0
        """
        kw: dict[str, Any] = dict(inertia=self.inertia, k_v=self.gains.k_v, k_P=self.gains.k_P, P=self.gains.P,
                                  K_D=self.gains.K_D, delay=self.delay if self.link_delays is None else
                                  self.delay_matrix())
        unknown = set(changes) - set(kw)
        if unknown:
            raise ConfigError(f"unknown field(s) {sorted(unknown)}")
        kw.update(changes)
        return System.build(self.network, **kw)

    @property
    def n(self) -> int:
        """Number of bodies."""
        return self.network.n

    @property
    def uniform_delay(self) -> bool:
        """Whether every link has the one delay ``delay`` (the paper's case)."""
        return self.link_delays is None

    @property
    def pair_delays(self) -> NDArray[np.float64]:
        """``T_ij`` per ordered pair (network ``src``/``dst`` order), shape (2E,), for uniform delays too.

        Examples
        --------
        >>> from attsync_verify.core.network import named_topology
        >>> s = System.build(named_topology("path:3"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0,
        ...                  delay={(0, 1): 0.5, (1, 0): 0.5, (1, 2): 1.0, (2, 1): 2.0})
        >>> s.delay, s.pair_delays.tolist()
        (2.0, [0.5, 0.5, 1.0, 2.0])
        """
        if self.link_delays is None:
            return np.full(self.network.src.size, self.delay)
        return self.link_delays.copy()

    def delay_matrix(self) -> NDArray[np.float64]:
        """The (n, n) matrix of ``T_ij`` on the ordered pairs (0 elsewhere).

        Returns
        -------
        ndarray, shape (n, n)
        """
        D = np.zeros((self.n, self.n))
        D[self.network.src, self.network.dst] = self.pair_delays
        return D

    def describe(self) -> dict:
        """Plain-data description (1-based edge labels), for JSON output.

        Returns
        -------
        dict with ``network``, ``inertia``, ``gains``, ``delay``

        Examples
        --------
        >>> from attsync_verify.core.network import named_topology
        >>> s = System.build(named_topology("path:2"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0, delay=1.0)
        >>> s.describe()["network"]
        {'name': 'path:2', 'n': 2, 'edges': [[1, 2]]}
        """
        out = {
            "network": {"name": self.network.name, "n": self.n, "edges": self.network.edge_labels()},
            "inertia": self.inertia.tolist(),
            "gains": self.gains.as_dict(),
            "delay": self.delay,
        }
        if self.link_delays is not None:  # [i, j, T_ij], 1-based: body i receives body j's data T_ij late
            out["link_delays"] = [[int(i) + 1, int(j) + 1, float(t)] for i, j, t in
                                  zip(self.network.src, self.network.dst, self.link_delays, strict=True)]
        return out


def link_delays_from(network: Network, delay: DelayInput) -> tuple[float, NDArray[np.float64] | None]:
    """Validate a delay argument: ``(T_max, per-pair delays or None)``.

    Parameters
    ----------
    network : Network
    delay : number, mapping or (n, n) array_like
        one delay ``T > 0`` for every link; a mapping ``{(i, j): T_ij}`` (zero-based, body i receives
        body j's data ``T_ij`` late) with one entry per ordered pair of the network; or an (n, n) array
        with ``T_ij > 0`` on every ordered pair and 0 elsewhere.

    Returns
    -------
    (float, ndarray of shape (2E,) or None)
        the largest delay and the per-pair delays in ``src``/``dst`` order; None when all are equal
        (then the first value is the one delay, bitwise).

    Raises
    ------
    ConfigError, ShapeError
        a non-positive or non-finite delay, a pair that is not an edge, a missing pair.

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> link_delays_from(named_topology("path:2"), 1.5)
    (1.5, None)
    >>> link_delays_from(named_topology("path:2"), [[0, 0.5], [1.0, 0]])[1].tolist()
    [0.5, 1.0]
    """
    if isinstance(delay, Mapping):
        D = np.zeros((network.n, network.n))
        given = np.zeros((network.n, network.n), dtype=bool)
        for key, value in delay.items():
            if not (isinstance(key, tuple) and len(key) == 2 and all(isinstance(k, (int, np.integer)) for k in key)):
                raise ConfigError(f"`delay` mapping keys must be (i, j) pairs of body indices, got {key!r}")
            i, j = int(key[0]), int(key[1])
            if not (0 <= i < network.n and 0 <= j < network.n) or j not in network.neighbours(i):
                raise ConfigError(f"`delay` entry {key!r}: ({i}, {j}) is not an ordered pair of the network")
            D[i, j] = positive_number(value, f"`delay` of pair ({i}, {j})")
            given[i, j] = True
        missing = ~given[network.src, network.dst]
        if np.any(missing):
            e = int(np.flatnonzero(missing)[0])
            raise ConfigError(f"`delay` mapping has no entry for the pair ({int(network.src[e])}, "
                              f"{int(network.dst[e])}); give every ordered pair, or one number")
        return _pairs(D[network.src, network.dst])
    if isinstance(delay, bool):
        raise ConfigError(f"`delay` must be a positive number, got {delay!r}")
    if isinstance(delay, (int, float, np.integer, np.floating)):
        return positive_number(delay, "`delay`"), None
    try:
        D = np.asarray(delay, dtype=np.float64)
    except (TypeError, ValueError):
        raise ConfigError(f"`delay` must be a number, a mapping {{(i, j): T_ij}} or an (n, n) array, got "
                          f"{delay!r}") from None
    if D.ndim == 0:
        return positive_number(float(D), "`delay`"), None
    if D.shape != (network.n, network.n):
        raise ShapeError(f"Expected per-link `delay` of shape ({network.n}, {network.n}), got {D.shape}")
    if not np.all(np.isfinite(D)):
        raise ConfigError("`delay` contains NaN or inf")
    off = np.ones((network.n, network.n), dtype=bool)
    off[network.src, network.dst] = False
    if np.any(D[off] != 0):
        i, j = (int(x) for x in np.argwhere(off & (D != 0))[0])
        raise ConfigError(f"`delay`[{i}, {j}] = {D[i, j]!r}, but ({i}, {j}) is not an ordered pair of the network")
    vals = D[network.src, network.dst]
    for e in np.flatnonzero(vals <= 0)[:1]:
        raise ConfigError(f"`delay` of pair ({int(network.src[e])}, {int(network.dst[e])}) must be positive, got "
                          f"{float(vals[e])!r}")
    return _pairs(vals)


def _pairs(vals: NDArray[np.float64]) -> tuple[float, NDArray[np.float64] | None]:
    if vals.size == 0 or np.all(vals == vals[0]):
        return (float(vals[0]) if vals.size else 1.0), None
    out = np.array(vals, dtype=np.float64)
    out.setflags(write=False)
    return float(out.max()), out


def require_uniform_delay(system: System, what: str) -> None:
    """Refuse per-link delays where only the one-delay case is implemented (a ConfigError naming ``what``).

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = System.build(named_topology("path:2"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0,
    ...                  delay=[[0, 1], [2, 0]])
    >>> require_uniform_delay(s, "this analysis")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    attsync_verify.errors.ConfigError: this analysis takes one delay on every link; ... (1 to 2 s), ...
    """
    if system.link_delays is not None:
        lo, hi = float(system.link_delays.min()), float(system.link_delays.max())
        raise ConfigError(f"{what} takes one delay on every link; this system has per-link delays ({lo:g} to "
                          f"{hi:g} s), which it does not support yet")


def theorem1_K_D(network: Network, *, k_P: float, delay: float) -> NDArray[np.float64]:
    """Theorem 1's gain rule at equality: ``K_D,i = delay * k_P * |N_i| * I``.

    Parameters
    ----------
    network : Network
    k_P, delay : float

    Returns
    -------
    ndarray, shape (n, 3, 3)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> theorem1_K_D(named_topology("star:3"), k_P=20.0, delay=0.5)[:, 0, 0].tolist()
    [20.0, 10.0, 10.0]
    """
    return (delay * k_P * network.degrees.astype(float))[:, None, None] * np.eye(3)


def per_link_rule(system: System, alpha: ArrayLike | None = None) -> NDArray[np.float64]:
    """Per-link delays: each body's required damping
    ``c_i = (k_P/2) sum_{j in N_i} (alpha_ij T_ij + T_ji / alpha_ji)``.

    ``K_D,i + P_i >= c_i I`` makes the per-link W non-increasing for every history, and ``K_D,i >= c_i I``
    gives Theorem 1's (20) with the per-link V for the rest history (the derivation and its sympy
    assembly: :func:`attsync_verify.analysis.symbolic.functional.dW_per_link_step`). ``alpha_ij > 0`` is
    the Young weight of the ordered pair (i, j) (body i receives body j's data ``T_ij`` late): a free
    choice that moves load between the receiver (``alpha_ij T_ij``) and the sender (``T_ij / alpha_ij``)
    at a fixed product ``T_ij^2``. ``alpha = 1`` gives the average of the delays body i receives and sends
    with, ``(k_P/2) sum_j (T_ij + T_ji)``; one delay T gives Theorem 1's ``k_P T |N_i|`` (exactly: the
    uniform case is computed as Theorem 1 computes it).

    Parameters
    ----------
    system : System
    alpha : array_like, shape (2E,), optional
        positive weights per ordered pair in the network's ``src``/``dst`` order (default 1).

    Returns
    -------
    ndarray, shape (n,)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = System.build(named_topology("path:3"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0,
    ...                  delay=[[0, 0.5, 0], [1.5, 0, 1.0], [0, 1.0, 0]])
    >>> per_link_rule(s).tolist()  # body 2 receives with 1.5 and 1, sends with 0.5 and 1
    [20.0, 40.0, 20.0]
    """
    net, k_P = system.network, system.gains.k_P
    if alpha is None and system.link_delays is None:
        return k_P * system.delay * net.degrees.astype(float)
    T = system.pair_delays
    a = np.ones(T.size) if alpha is None else np.asarray(alpha, dtype=np.float64)
    if a.shape != T.shape or not np.all(np.isfinite(a)) or not np.all(a > 0):
        raise ConfigError(f"`alpha` must be {T.size} positive finite weights (one per ordered pair)")
    # the receiver's share on the pair's source, the sender's share on its destination
    return 0.5 * k_P * (net.pair_sum((a * T)[:, None])[:, 0] + np.bincount(net.dst, weights=T / a, minlength=net.n))


def theorem1_margin(system: System) -> NDArray[np.float64]:
    """Smallest eigenvalue of ``D_i = K_D,i - k_P T |N_i| I`` per body (eq. (20)).

    Non-negative for every body iff the gains meet Theorem 1's rule.

    Parameters
    ----------
    system : System

    Returns
    -------
    ndarray, shape (n,)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = System.build(named_topology("path:3"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0, delay=1.0)
    >>> theorem1_margin(s).tolist()
    [-20.0, -40.0, -20.0]
    """
    g = system.gains
    D = g.K_D - theorem1_K_D(system.network, k_P=g.k_P, delay=system.delay)
    return np.asarray(np.linalg.eigvalsh(D)[:, 0], dtype=np.float64)  # the stubs say floating[Any]


def meets_theorem1(system: System, *, rtol: float = 1e-12) -> bool:
    """Whether ``K_D,i >= T k_P |N_i| I`` for every body (up to rounding ``rtol``).

    Parameters
    ----------
    system : System
    rtol : float

    Returns
    -------
    bool

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = System.build(named_topology("path:3"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=1.0)
    >>> meets_theorem1(s), meets_theorem1(s.with_gains(K_D=0.0))
    (True, False)
    """
    scale = system.gains.k_P * system.delay * max(1, int(system.network.degrees.max()))
    return bool(np.all(theorem1_margin(system) >= -rtol * scale))


def fastest_rate(system: System) -> float:
    """An upper bound ``rho`` [1/s] on the fastest rate of the linearised closed loop (6):
    ``max_i (lambda_max(K_D,i + P_i) + (k_v + k_P) |N_i|) / lambda_min(H_i)``.

    ``dt * rho`` well below :data:`RK4_STABILITY_LIMIT` keeps the explicit RKMK4 step stable;
    above it the integration is unstable and results are meaningless until it diverges.

    Parameters
    ----------
    system : System

    Returns
    -------
    float

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = System.build(named_topology("path:2"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0, delay=1.0)
    >>> fastest_rate(s)  # (5 + (5 + 20) * 1) / 1
    30.0
    """
    g = system.gains
    kdp = np.linalg.eigvalsh(g.K_D + g.P)[:, -1]
    h = np.linalg.eigvalsh(system.inertia)[:, 0]
    return float(np.max((kdp + (g.k_v + g.k_P) * system.network.degrees) / h))


def paper_system(network: Network, *, K_D: ArrayLike | str = "theorem1", delay: float = PAPER_DELAY) -> System:
    """The paper's bodies and gains on ``network``: ``H_i`` = :data:`PAPER_INERTIA`, ``k_v = 5``,
    ``k_P = 20``, ``P_i = 5 I``, with ``K_D`` (default the rule ``T k_P |N_i| I``; 0 is simulation 1)
    and ``delay`` (default ``T = 1 s``).

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = paper_system(named_topology("path:3"))
    >>> s.gains.k_v, s.gains.k_P, s.delay, float(s.gains.K_D[1, 0, 0])
    (5.0, 20.0, 1.0, 40.0)
    """
    return System.build(network, inertia=PAPER_INERTIA, k_v=PAPER_K_V, k_P=PAPER_K_P, P=PAPER_P, K_D=K_D,
                        delay=delay)
