"""The linearization of the closed loop (1), (2), (6) about an equilibrium, as a characteristic matrix.

About synchronization (``R_i = R*``, ``w_i = 0``) and about any other equilibrium ``R_i = Rbar_i``,
``w_i = 0`` (an equilibrium needs ``sum_{j in N_i} skew_vee(Rbar_j^T Rbar_i) = 0`` for every i;
twisted ring states are one family, :mod:`attsync_verify.analysis.equilibria`). Write
``R_i = Rbar_i exp(S(x_i))``. To first order (derivation in ``docs/stability.md``):

* ``x_i' = w_i`` (the right Jacobian correction is second order), and the gyroscopic term
  ``S(H_i w_i) w_i`` is quadratic in ``w``;
* ``w_i - R_i^T R_j(t-T) w_j(t-T) = w_i - Rbar_i^T Rbar_j w_j(t-T)``;
* with ``Q_ij = Rbar_j^T Rbar_i`` and ``G(A) = (tr(A) I - A^T) / 2`` (so that
  ``skew_vee(A S(x)) = G(A) x`` and ``skew_vee(S(x) A) = G(A^T) x``),
  ``skew_vee(R_j^T(t-T) R_i) = skew_vee(Q_ij) + G(Q_ij) x_i - G(Q_ij^T) x_j(t-T)``.

Stacked body-major, the linear DDE ``M2 x'' + M1 x' + M0 x = B1 x'(t-T) + B0 x(t-T)`` has

``M2 = blockdiag(H_i)``, ``M1 = k_v D + blockdiag(K_D,i + P_i)``, ``M0_ii = k_P sum_j G(Q_ij)``,
``B1_ij = k_v Q_ij^T``, ``B0_ij = k_P G(Q_ij^T)`` (j in N_i),

and the characteristic matrix ``Delta(s) = s^2 M2 + s M1 + M0 - exp(-s T) (s B1 + B0)``. At
synchronization (``Q_ij = I``, ``G(I) = I``) this is the matrix of :func:`linearize`.

Per-link delays (issue 22): the pair (i, j) reads body j at ``t - T_ij``, so its entries of ``B1``,
``B0`` carry ``exp(-s T_ij)``: ``Delta(s) = s^2 M2 + s M1 + M0 - sum_tau exp(-s tau) (s B1_tau + B0_tau)``
over the distinct delays, ``B_tau`` holding the pairs with ``T_ij = tau``. A :class:`QuasiPolynomial`
keeps the largest delay's term in ``B1``, ``B0``, ``delay`` and the others in ``extra``.

Splits (exact similarity transforms, each compared with the unsplit problem in the tests):
:func:`characteristic_blocks` (synchronization, equal inertias: principal axes, and adjacency
eigenvalues on regular graphs) and :func:`twisted_blocks` (a twisted state on a ring with equal
bodies: the problem is block circulant, so discrete Fourier modes split it into ``3 x 3`` blocks).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg as sla
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..core.system import System, require_uniform_delay
from ..errors import ConfigError, ShapeError
from .equilibria import coupling_jacobian, ring_order, unit_axis

__all__ = ["QuasiPolynomial", "linearize", "linearize_about", "characteristic_blocks", "twisted_blocks",
           "symmetry_directions", "delay_adjacencies"]

ComplexArray = NDArray[np.complex128]


@dataclass(frozen=True, eq=False)
class QuasiPolynomial:
    """The characteristic matrix ``Delta(s) = s^2 M2 + s M1 + M0 - exp(-s delay) (s B1 + B0)
    - sum_k exp(-s tau_k) (s B1_k + B0_k)`` of the linear DDE ``M2 x'' + M1 x' + M0 x = B1 x'(t - delay)
    + B0 x(t - delay) + sum_k (B1_k x'(t - tau_k) + B0_k x(t - tau_k))``; ``extra`` holds the
    ``(tau_k, B1_k, B0_k)`` of the other delays (per-link delays), each ``0 < tau_k < delay``.

    The matrices may be complex (a Fourier block of a circulant problem). ``multiplicity`` counts
    identical copies (a block of a split problem that occurs several times); ``conjugate_pair``
    marks a complex block that stands for itself and its complex conjugate (whose roots are the
    conjugates); ``label`` names the block.

    Examples
    --------
    >>> qp = QuasiPolynomial(*(np.eye(1) * c for c in (1.0, 0.0, 1.0, 0.0, 0.0)), delay=1.0)
    >>> complex(qp(1j)[0, 0])  # s^2 + 1 at s = i
    0j
    """

    M2: NDArray
    M1: NDArray
    M0: NDArray
    B1: NDArray
    B0: NDArray
    delay: float
    multiplicity: int = 1
    label: str = "full"
    conjugate_pair: bool = False
    extra: tuple = ()
    _A0A1: tuple = field(init=False, repr=False, default=())
    _extra_A: tuple = field(init=False, repr=False, default=())

    def __post_init__(self) -> None:
        m = self.size
        for tau, _, _ in self.extra:
            if not 0 < tau < self.delay:
                raise ConfigError(f"an extra delay must lie in (0, {self.delay!r}), got {tau!r}")
        dtype = np.result_type(self.M2, self.M1, self.M0, self.B1, self.B0, np.float64,
                               *(M for _, B1, B0 in self.extra for M in (B1, B0)))
        Minv = np.linalg.inv(self.M2)
        A0 = np.zeros((2 * m, 2 * m), dtype=dtype)
        A0[:m, m:] = np.eye(m)
        A0[m:, :m] = -Minv @ self.M0
        A0[m:, m:] = -Minv @ self.M1
        A1 = np.zeros((2 * m, 2 * m), dtype=dtype)
        A1[m:, :m] = Minv @ self.B0
        A1[m:, m:] = Minv @ self.B1
        object.__setattr__(self, "_A0A1", (A0, A1))
        extra_A = []
        for tau, B1, B0 in self.extra:
            Ak = np.zeros((2 * m, 2 * m), dtype=dtype)
            Ak[m:, :m] = Minv @ B0
            Ak[m:, m:] = Minv @ B1
            extra_A.append((float(tau), Ak))
        object.__setattr__(self, "_extra_A", tuple(extra_A))

    @property
    def size(self) -> int:
        """Number of rows of ``Delta`` (3n unsplit)."""
        return int(self.M2.shape[0])

    @property
    def is_real(self) -> bool:
        """Whether every coefficient matrix is real (roots then come in conjugate pairs)."""
        return not any(np.iscomplexobj(M) and np.abs(np.imag(M)).max() > 0
                       for M in (self.M2, self.M1, self.M0, self.B1, self.B0,
                                 *(M for _, B1, B0 in self.extra for M in (B1, B0))))

    @property
    def first_order(self) -> tuple[NDArray, NDArray]:
        """``(A0, A1)`` of ``y' = A0 y + A1 y(t - delay) + sum_k A_k y(t - tau_k)``, ``y = (x, x')``
        (the ``(tau_k, A_k)`` are :attr:`extra_first_order`)."""
        return self._A0A1

    @property
    def extra_first_order(self) -> tuple[tuple[float, NDArray], ...]:
        """``(tau_k, A_k)`` of the other delays' terms of the first-order form (empty for one delay)."""
        return self._extra_A

    def __call__(self, s: complex) -> ComplexArray:
        """``Delta(s)``."""
        e = np.exp(-s * self.delay)
        out = s * s * self.M2 + s * self.M1 + self.M0 - e * (s * self.B1 + self.B0)
        for tau, B1, B0 in self.extra:
            out = out - np.exp(-s * tau) * (s * B1 + B0)
        return out

    def derivative(self, s: complex) -> ComplexArray:
        """``Delta'(s) = 2 s M2 + M1 - sum_tau exp(-s tau) (B1 - tau (s B1 + B0))``."""
        e = np.exp(-s * self.delay)
        out = 2 * s * self.M2 + self.M1 - e * (self.B1 - self.delay * (s * self.B1 + self.B0))
        for tau, B1, B0 in self.extra:
            out = out - np.exp(-s * tau) * (B1 - tau * (s * B1 + B0))
        return out

    def with_delayed_sign(self, sign: float) -> QuasiPolynomial:
        """A copy with the delayed coupling multiplied by ``sign`` (used only by mutant tests)."""
        return QuasiPolynomial(self.M2, self.M1, self.M0, sign * self.B1, sign * self.B0, self.delay,
                               self.multiplicity, self.label, self.conjugate_pair,
                               tuple((tau, sign * B1, sign * B0) for tau, B1, B0 in self.extra))


def _check_system(system) -> None:
    if not isinstance(system, System):
        raise ConfigError(f"`system` must be a System, got {type(system).__name__}")



def linearize(system: System) -> QuasiPolynomial:
    """The linearization of (1), (2), (6) about synchronization, unsplit (size 3n).

    Implements the first-order expansion of eqs. (1), (2), (6) of Wang & Xie (2011) about
    ``R_i = R*``, ``w_i = 0`` (``docs/stability.md``). Body-major ordering: entries
    ``3i..3i+2`` belong to body ``i``.

    Parameters
    ----------
    system : System

    Returns
    -------
    QuasiPolynomial
        of size ``3n``.

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> qp = linearize(preset("paper-sim1").system)
    >>> qp.size, float(np.abs(qp(0.0).sum(axis=1)).max())  # Delta(0) = k_P L x I3 kills (1, ..., 1)
    (18, 0.0)
    """
    _check_system(system)
    net, g = system.network, system.gains
    D = np.diag(net.degrees.astype(float))
    I3 = np.eye(3)
    M2 = sla.block_diag(*system.inertia)
    M1 = g.k_v * np.kron(D, I3) + sla.block_diag(*(g.K_D + g.P))
    terms = [(tau, g.k_v * np.kron(A, I3), g.k_P * np.kron(A, I3)) for tau, A in delay_adjacencies(system)]
    (tau0, B1, B0), extra = terms[0], tuple(terms[1:])
    return QuasiPolynomial(M2=M2, M1=M1, M0=g.k_P * np.kron(D, I3), B1=B1, B0=B0, delay=tau0, extra=extra)


def delay_adjacencies(system: System) -> list[tuple[float, NDArray[np.float64]]]:
    """``(tau, A_tau)`` per distinct delay, the largest first: ``A_tau[i, j] = 1`` for the ordered pairs
    with ``T_ij = tau`` (one delay: the adjacency matrix). ``sum_tau A_tau`` is the adjacency matrix.

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> s = System.build(named_topology("path:2"), inertia=1.0, k_v=5.0, k_P=20.0, P=5.0, K_D=0.0,
    ...                  delay=[[0, 0.5], [2.0, 0]])
    >>> [(tau, A.tolist()) for tau, A in delay_adjacencies(s)]
    [(2.0, [[0.0, 0.0], [1.0, 0.0]]), (0.5, [[0.0, 1.0], [0.0, 0.0]])]
    """
    net = system.network
    if system.link_delays is None:
        return [(float(system.delay), net.adjacency.toarray())]
    out = []
    for tau in sorted({float(t) for t in system.link_delays}, reverse=True):
        A = np.zeros((net.n, net.n))
        sel = system.link_delays == tau
        A[net.src[sel], net.dst[sel]] = 1.0
        out.append((tau, A))
    return out


def _check_equilibrium_shape(system: System, R: ArrayLike) -> NDArray[np.float64]:
    R = so3.validate_rotations(np.asarray(R, dtype=np.float64), "equilibrium R", atol=1e-9)
    if R.shape != (system.n, 3, 3):
        raise ShapeError(f"Expected the equilibrium `R` to have shape ({system.n}, 3, 3), got {R.shape}")
    return R


def linearize_about(system: System, R: ArrayLike) -> QuasiPolynomial:
    """The linearization of (1), (2), (6) about the equilibrium ``R_i = R[i]``, ``w_i = 0``, unsplit.

    The matrices of the module docstring; the caller is responsible for ``R`` being an equilibrium
    (:func:`attsync_verify.analysis.equilibria.equilibrium_residual`); the zeroth-order torque
    ``-k_P sum_j skew_vee(R_j^T R_i)`` is not part of the linear model.

    Parameters
    ----------
    system : System
    R : (n, 3, 3) the equilibrium attitudes.

    Returns
    -------
    QuasiPolynomial
        of size ``3n``; equal to :func:`linearize` when every ``R[i]`` is the same.

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> system = preset("paper-sim2").system
    >>> a, b = linearize_about(system, np.broadcast_to(np.eye(3), (6, 3, 3))), linearize(system)
    >>> float(np.abs(a(0.3 + 1j) - b(0.3 + 1j)).max())
    0.0
    """
    _check_system(system)
    R = _check_equilibrium_shape(system, R)
    net, g = system.network, system.gains
    n = net.n
    M0 = np.zeros((3 * n, 3 * n))
    taus = sorted({float(t) for t in system.pair_delays}, reverse=True)  # one delay, or per link
    Bs = {tau: (np.zeros((3 * n, 3 * n)), np.zeros((3 * n, 3 * n))) for tau in taus}
    for i, j, tau in zip(net.src.tolist(), net.dst.tolist(), system.pair_delays.tolist(), strict=True):  # setup only
        Q = R[j].T @ R[i]
        B1, B0 = Bs[tau]
        M0[3 * i:3 * i + 3, 3 * i:3 * i + 3] += g.k_P * coupling_jacobian(Q)
        B0[3 * i:3 * i + 3, 3 * j:3 * j + 3] = g.k_P * coupling_jacobian(Q.T)
        B1[3 * i:3 * i + 3, 3 * j:3 * j + 3] = g.k_v * Q.T
    D = np.diag(net.degrees.astype(float))
    M1 = g.k_v * np.kron(D, np.eye(3)) + sla.block_diag(*(g.K_D + g.P))
    B1, B0 = Bs[taus[0]]
    return QuasiPolynomial(M2=sla.block_diag(*system.inertia), M1=M1, M0=M0, B1=B1, B0=B0, delay=taus[0],
                           label="about the equilibrium", extra=tuple((tau, *Bs[tau]) for tau in taus[1:]))


def symmetry_directions(R: ArrayLike) -> tuple[NDArray[np.float64], dict]:
    """An orthonormal basis of the directions along the manifold of equilibria through ``R``.

    Left multiplication ``R_i -> G R_i`` (a symmetry of the closed loop: every term of (6) is
    relative) moves along ``x_i = R_i^T g``; right multiplication ``R_i -> R_i G`` maps equilibria
    to equilibria (at ``w = 0`` the inertia does not enter) and moves along ``x_i = y``. Together
    they span ``6 - dim(stabilizer)`` directions: 3 at synchronization, 5 at a twisted state.

    Parameters
    ----------
    R : (n, 3, 3)

    Returns
    -------
    (basis, counts)
        ``basis`` of shape ``(3n, k)``; ``counts`` the dimensions ``left``, ``right``, ``total``.

    Examples
    --------
    >>> symmetry_directions(np.broadcast_to(np.eye(3), (4, 3, 3)))[1]
    {'left': 3, 'right': 3, 'total': 3}
    """
    R = np.asarray(R, dtype=np.float64)
    n = R.shape[0]
    left = np.swapaxes(R, -1, -2).reshape(3 * n, 3)  # columns g = e_1, e_2, e_3: x_i = R_i^T g
    right = np.tile(np.eye(3), (n, 1))
    U, sv, _ = np.linalg.svd(np.concatenate([left, right], axis=1), full_matrices=False)
    k = int(np.sum(sv > 1e-9 * sv[0]))
    return U[:, :k], {"left": 3, "right": 3, "total": k}


def _is_scalar_identity(M: NDArray[np.float64], rtol: float = 1e-13) -> bool:
    return bool(np.abs(M - M[0, 0] * np.eye(M.shape[0])).max() <= rtol * max(1.0, abs(M[0, 0])))


def characteristic_blocks(system: System, *, split: bool = True) -> list[QuasiPolynomial]:
    """``Delta(s)`` about synchronization as a list of independent diagonal blocks (exact similarity
    transforms).

    With equal inertias ``H_i = H = Q Lambda Q^T`` and ``K_D,i + P_i = kappa_i I``,
    ``(I_n x Q)^T Delta(s) (I_n x Q)`` splits into one n x n block per principal moment
    ``lambda_a``: ``s^2 lambda_a I + s (k_v D + diag kappa) + k_P D - e^{-sT} (k_v s + k_P) A``.
    If moreover ``k_v D + diag kappa`` and ``D`` are multiples of I (a regular graph, uniform
    gains), the adjacency eigenvectors split each block into scalars (with multiplicities).

    Parameters
    ----------
    system : System
    split : bool
        ``False`` (or a system without the structure) returns ``[linearize(system)]``.

    Returns
    -------
    list of QuasiPolynomial

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> [b.size for b in characteristic_blocks(preset("paper-sim1").system)]
    [6, 6, 6]
    """
    if not split:
        return [linearize(system)]
    _check_system(system)
    H = system.inertia
    n = system.n
    KP = system.gains.K_D + system.gains.P
    same_H = all(np.array_equal(H[0], H[i]) for i in range(1, n))
    scalar_K = all(_is_scalar_identity(KP[i]) for i in range(n))
    if not (same_H and scalar_K):
        return [linearize(system)]
    net, g = system.network, system.gains
    lam = np.linalg.eigvalsh(H[0])
    Adj = net.adjacency.toarray()
    deg = net.degrees.astype(float)
    kappa = KP[:, 0, 0]
    M1 = g.k_v * np.diag(deg) + np.diag(kappa)
    M0 = g.k_P * np.diag(deg)
    blocks: list[QuasiPolynomial] = []
    if not system.uniform_delay:  # per-link delays: the principal axes split, the adjacency eigenvectors do not
        (tau0, A0), rest = delay_adjacencies(system)[0], delay_adjacencies(system)[1:]
        for a, la in enumerate(lam):
            blocks.append(QuasiPolynomial(
                M2=la * np.eye(n), M1=M1, M0=M0, B1=g.k_v * A0, B0=g.k_P * A0, delay=tau0,
                label=f"principal axis {a + 1} (moment {la:.6g})",
                extra=tuple((tau, g.k_v * A, g.k_P * A) for tau, A in rest)))
        return blocks
    if _is_scalar_identity(M1) and _is_scalar_identity(M0):
        mu = np.linalg.eigvalsh(Adj)
        groups: list[list[float]] = []
        for m in mu:  # group equal adjacency eigenvalues
            if groups and abs(m - groups[-1][0]) < 1e-9 * max(1.0, abs(m)):
                groups[-1].append(m)
            else:
                groups.append([m])
        for a, la in enumerate(lam):
            for grp in groups:
                m = float(np.mean(grp))
                blocks.append(QuasiPolynomial(
                    M2=np.array([[la]]), M1=M1[:1, :1].copy(), M0=M0[:1, :1].copy(),
                    B1=np.array([[g.k_v * m]]), B0=np.array([[g.k_P * m]]), delay=system.delay,
                    multiplicity=len(grp), label=f"axis {a + 1}, adjacency eigenvalue {m:.6g}"))
        return blocks
    for a, la in enumerate(lam):
        blocks.append(QuasiPolynomial(M2=la * np.eye(n), M1=M1, M0=M0, B1=g.k_v * Adj, B0=g.k_P * Adj,
                                      delay=system.delay, label=f"principal axis {a + 1} (moment {la:.6g})"))
    return blocks


def twisted_blocks(system: System, q: int, axis: ArrayLike = (0.0, 0.0, 1.0)) -> list[QuasiPolynomial]:
    """``Delta(s)`` about the twisted state of winding ``q`` on a ring, split by Fourier modes.

    On ``ring:n`` (edges ``(i, i+1 mod n)``) with ``R_i = exp(2 pi q i / n S(a))``, every body sees
    ``Q_{i,i+1} = E^T``, ``Q_{i,i-1} = E`` with ``E = exp(2 pi q / n S(a))``, so with equal bodies
    (one ``H``, one ``K_D + P``) the linear DDE is block circulant: ``x_i = v omega^i``,
    ``omega = exp(2 pi i k / n)``, gives one ``3 x 3`` block per mode ``k``:
    ``B1 = k_v (E omega + E^T / omega)``, ``B0 = k_P (G(E) omega + G(E^T) / omega)``,
    ``M0 = k_P (G(E^T) + G(E))``. Modes ``k`` and ``n - k`` are complex conjugates: only
    ``k = 0 .. n // 2`` are returned (``conjugate_pair`` for ``0 < k < n / 2``).

    Parameters
    ----------
    system : System on a ring (edges ``(i, i+1 mod n)``) with equal bodies.
    q : int, ``1 <= q < n / 2``.
    axis : (3,) the twist axis (normalised here), in the frame of the inertias.

    Returns
    -------
    list of QuasiPolynomial

    Raises
    ------
    ConfigError
        if the graph is not a ring in that order or the bodies differ (use :func:`linearize_about`).

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> from attsync_verify.core.system import paper_system
    >>> [b.label for b in twisted_blocks(paper_system(named_topology("ring:5")), 1)]
    ['Fourier mode 0', 'Fourier mode 1 (and 4)', 'Fourier mode 2 (and 3)']
    """
    require_uniform_delay(system, "the twisted-state Fourier blocks")
    _check_system(system)
    n = system.n
    if ring_order(system.network) != list(range(n)):
        raise ConfigError(f"twisted_blocks needs a ring with edges (i, i+1 mod n), got {system.network.name!r}")
    g = system.gains
    KP = g.K_D + g.P
    if not all(np.array_equal(system.inertia[0], h) for h in system.inertia) or \
            not all(np.array_equal(KP[0], k) for k in KP):
        raise ConfigError("twisted_blocks needs equal bodies (one inertia, one K_D + P); use linearize_about")
    a = unit_axis(axis)
    E = so3.exp(2.0 * np.pi * q / n * a)
    GE, GET = coupling_jacobian(E), coupling_jacobian(E.T)
    M1 = 2.0 * g.k_v * np.eye(3) + KP[0]
    M0 = g.k_P * (GE + GET)
    out = []
    for k in range(n // 2 + 1):
        om = np.exp(2j * np.pi * k / n)
        B1 = g.k_v * (E * om + E.T / om)
        B0 = g.k_P * (GE * om + GET / om)
        real = k == 0 or 2 * k == n
        if real:
            B1, B0 = B1.real.copy(), B0.real.copy()
        out.append(QuasiPolynomial(M2=system.inertia[0].copy(), M1=M1, M0=M0.astype(B0.dtype), B1=B1, B0=B0,
                                   delay=system.delay, conjugate_pair=not real,
                                   label=f"Fourier mode {k}" + ("" if real else f" (and {n - k})")))
    return out
