"""Bodies, gains and delay: the closed loop (1), (2), (6) of Wang & Xie (2011), and
Theorem 1's gain rule ``K_D,i >= T k_P |N_i| I``."""

from __future__ import annotations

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
]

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
        the communication delay ``T > 0`` (named ``delay`` in code).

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
    H_inv: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "H_inv", np.linalg.inv(self.inertia))

    @classmethod
    def build(cls, network: Network, *, inertia: ArrayLike, k_v: float, k_P: float, P: ArrayLike,
              K_D: ArrayLike | str, delay: float) -> System:
        """Validate and bind gains, inertia and delay to ``network``.

        Parameters
        ----------
        network : Network
        inertia, P : array_like
            see :func:`per_body_matrices` (SPD).
        k_v, k_P, delay : float
            positive.
        K_D : array_like or "theorem1"
            SPD or zero; ``"theorem1"``: ``delay * k_P * |N_i| * I``.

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
        delay = positive_number(delay, "`delay`")
        k_v = positive_number(k_v, "`k_v`")
        k_P = positive_number(k_P, "`k_P`")
        H = per_body_matrices(inertia, n, "inertia")
        P_ = per_body_matrices(P, n, "P")
        if isinstance(K_D, str):
            if K_D != "theorem1":
                raise ConfigError(f"`K_D` must be a number, matrix, list or 'theorem1', got {K_D!r}")
            KD = theorem1_K_D(network, k_P=k_P, delay=delay)
        else:
            KD = per_body_matrices(K_D, n, "K_D", allow_zero=True)
        return cls(network=network, inertia=H, gains=Gains(k_v=k_v, k_P=k_P, P=P_, K_D=KD), delay=delay)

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
                                  K_D=self.gains.K_D, delay=self.delay)
        unknown = set(changes) - set(kw)
        if unknown:
            raise ConfigError(f"unknown field(s) {sorted(unknown)}")
        kw.update(changes)
        return System.build(self.network, **kw)

    @property
    def n(self) -> int:
        """Number of bodies."""
        return self.network.n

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
        return {
            "network": {"name": self.network.name, "n": self.n, "edges": self.network.edge_labels()},
            "inertia": self.inertia.tolist(),
            "gains": self.gains.as_dict(),
            "delay": self.delay,
        }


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
