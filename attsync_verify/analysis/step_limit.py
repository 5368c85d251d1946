"""The step-size limit of RK4 on the undelayed part of law (6), computed from its eigenvalues.

Within the first delay (and, in general, for the terms of law (6) that read the current state) body ``i``
linearized about rest obeys ``dtheta_i/dt = w_i``, ``H_i dw_i/dt = -k_P |N_i| theta_i - D_i w_i`` with
``D_i = k_v |N_i| I + K_D,i + P_i`` (eq. (6) of Wang & Xie (2011): the ``k_v`` term's ``|N_i| w_i``, the
``k_P`` term's ``skew_vee`` of the body's own attitude, and the damping ``K_D,i + P_i``; the delayed terms read
stored values and the gyroscopic term vanishes at rest). An RK4 step of size ``dt`` multiplies a mode
``exp(lambda t)`` by ``R(lambda dt) = 1 + z + z^2/2 + z^3/6 + z^4/24``; :func:`rk4_dt_bound` is the largest
``dt`` with ``|R(lambda dt)| <= 1`` for every eigenvalue ``lambda`` of the 6 x 6 matrices (bisected to 1e-12
relative on ``[0, 4 / max |lambda|]``, after a scan that finds the first step leaving the region).

A step above it makes the fastest local mode grow from the first step: it is a necessary condition, so a
scenario that breaks it is refused before any run (:func:`check_step`). A step below it is not thereby
accurate, nor stable once the delayed terms act; the simulator's warning (``core.system.fastest_rate``, an
upper bound on the rate, hence a smaller, sufficient step) and the step-halving error estimate say more.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from ..core.system import System
from ..errors import ConfigError

__all__ = ["RK4_REAL_LIMIT", "local_eigenvalues", "rk4_growth", "rk4_dt_bound", "check_step"]

#: The negative real root of ``|1 + z + z^2/2 + z^3/6 + z^4/24| = 1`` (RK4's stability interval).
RK4_REAL_LIMIT = 2.785293563405282


def local_eigenvalues(system: System) -> NDArray[np.complex128]:
    """The eigenvalues [1/s] of the undelayed linear part of every body, shape ``(n, 6)``."""
    g = system.gains
    deg = system.network.degrees.astype(float)
    eye = np.eye(3)
    Hinv = np.linalg.inv(system.inertia)
    n = system.n
    A = np.zeros((n, 6, 6))
    A[:, :3, 3:] = eye
    A[:, 3:, :3] = -(g.k_P * deg)[:, None, None] * Hinv
    A[:, 3:, 3:] = -Hinv @ ((g.k_v * deg)[:, None, None] * eye + g.K_D + g.P)
    return np.asarray(np.linalg.eigvals(A), dtype=np.complex128)


def rk4_growth(z: NDArray[np.complex128]) -> NDArray[np.float64]:
    """``|R(z)|`` of the classical RK4 step."""
    return np.abs(1 + z + z ** 2 / 2 + z ** 3 / 6 + z ** 4 / 24)


def rk4_dt_bound(system: System) -> float:
    """The largest step [s] at which RK4 keeps every undelayed local mode of ``system`` from growing.

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> round(rk4_dt_bound(preset("paper-sim2").system), 4)
    0.6914
    """
    lam = local_eigenvalues(system).ravel()
    # bodies with the same inertia, gains and degree have bitwise the same eigenvalues (one LAPACK call per
    # identical matrix): the distinct ones decide the same bound (ring:200000 has 6, in 0.1 s instead of 23 s)
    lam = np.unique(lam[np.abs(lam) > 0])
    if lam.size == 0:
        return float("inf")

    def ok(dt: float) -> bool:
        return bool(np.all(rk4_growth(lam * dt) <= 1.0 + 1e-12))

    top = 4.0 / float(np.abs(lam).max())
    steps = np.linspace(0.0, top, 401)[1:]
    bad = next((float(h) for h in steps if not ok(float(h))), None)
    if bad is None:
        return top
    lo, hi = bad - top / 400, bad
    while hi - lo > 1e-12 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if ok(mid) else (lo, mid)
    return lo


def check_step(system: System, dt: float, *, field: str = "[integration] dt") -> None:
    """Refuse ``dt`` above :func:`rk4_dt_bound` (one-line ConfigError naming the bound and the cause).

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> try:
    ...     check_step(preset("paper-sim2").system, 1.0)
    ... except ConfigError as exc:
    ...     print(str(exc)[:87])
    [integration] dt = 1 is beyond RK4's stability limit for this system: need dt <= 0.6914
    """
    bound = rk4_dt_bound(system)
    if dt > bound:
        raise ConfigError(f"{field} = {dt:g} is beyond RK4's stability limit for this system: need dt <= "
                          f"{_floor4(bound)} s (the undelayed local modes of law (6) reach "
                          f"|lambda| = {float(np.abs(local_eigenvalues(system)).max()):.3g} 1/s and RK4's step "
                          "leaves its stability region above that dt); lower dt or check the units of the delay and "
                          "the gains")


def _floor4(x: float) -> str:
    """``x`` to 4 significant digits, rounded down (a bound the user can type and meet)."""
    e = int(np.floor(np.log10(x))) - 3
    return f"{np.floor(x / 10.0 ** e) * 10.0 ** e:.4g}"
