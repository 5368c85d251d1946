"""The one implementation of the RKMK4 step machinery on SO(3) (numpy, batched).

RKMK4 is the classical 4-stage Runge-Kutta method applied in exponential coordinates: a
step from ``R`` writes ``R(t + c h) = R exp(S(u))`` and integrates
``du/dt = dexp^{-1}_{-u}(w) ~ w + u x w / 2 + u x (u x w) / 12`` (truncated where it does not
affect order 4) with the RK4 tableau. Attitudes stay on SO(3) by construction: every update
multiplies by an exact Rodrigues exponential.

Used by the simulator's numpy loop (:func:`attsync_verify.sim.simulate.simulate`, backend
"numpy"), the kinematics integrator of Lemma 1 (:func:`attsync_verify.analysis.lemmas.integrate_kinematics`)
and the per-body reference loop of ``benchmarks/bench_simulate.py``. The compiled loop
(:mod:`attsync_verify.sim.kernel`) writes the same formulas out on scalars for speed and is
differential-tested against this module (tests/test_fast.py, tests/test_simulate.py).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from ..core import so3
from ..core.control import cross

__all__ = ["RK4_NODES", "dexpinv", "rk4_combine", "rkmk4_step", "hermite_midpoint"]

FloatArray = NDArray[np.float64]
#: A number or an array of float64 (the slopes of :func:`rk4_combine`).
Values = TypeVar("Values", float, FloatArray)

#: Stage times of classical RK4 as fractions of the step: ``t + c h``.
RK4_NODES = (0.0, 0.5, 0.5, 1.0)


def dexpinv(u: FloatArray, w: FloatArray) -> FloatArray:
    """``dexp^{-1}_{-u}(w)`` truncated after the second commutator: ``w + u x w / 2 + u x (u x w) / 12``.

    Parameters
    ----------
    u : ndarray, shape (..., 3)
        exponential coordinates of the stage.
    w : ndarray, shape (..., 3)
        the body-frame angular velocity.

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> dexpinv(np.zeros(3), np.array([1.0, 2.0, 3.0])).tolist()
    [1.0, 2.0, 3.0]
    """
    uw = cross(u, w)
    return w + 0.5 * uw + cross(u, uw) / 12.0


def rk4_combine(h: float, k1: Values, k2: Values, k3: Values, k4: Values) -> Values:
    """The RK4 weights: ``h/6 (k1 + 2 k2 + 2 k3 + k4)``.

    Parameters
    ----------
    h : float
        the step.
    k1, k2, k3, k4 : float or ndarray
        the stage slopes.

    Returns
    -------
    float or ndarray

    Examples
    --------
    >>> rk4_combine(6.0, 1.0, 1.0, 1.0, 1.0)
    6.0
    """
    return h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4)


def rkmk4_step(R: FloatArray, h: float, velocity: Callable[[int, FloatArray | None], FloatArray]) -> FloatArray:
    """One RKMK4 step of the kinematics (1), ``dR/dt = R S(w)``, from ``R`` over ``h``.

    Parameters
    ----------
    R : ndarray, shape (..., 3, 3)
        the attitude at ``t``.
    h : float
        the step.
    velocity : callable
        ``velocity(s, u)`` returns the body-frame velocity of stage ``s`` (0..3, at time
        ``t + RK4_NODES[s] h``) whose attitude is ``R exp(S(u))``; ``u`` is None at stage 0
        (the attitude is ``R``). A prescribed ``w(t)`` ignores ``u``; the closed loop computes
        the stage attitude, its acceleration, and ``w + c h a`` (see the simulator's loop).
        Called once per stage, in order.

    Returns
    -------
    ndarray, shape (..., 3, 3)
        ``R(t + h)``, on SO(3) up to rounding.

    Examples
    --------
    >>> w = np.array([0.0, 0.0, 1.0])
    >>> R1 = rkmk4_step(np.eye(3), 0.1, lambda s, u: w)  # constant w: exact rotation about z
    >>> bool(np.allclose(R1, so3.exp(0.1 * w), atol=1e-15))
    True
    """
    half = 0.5 * h
    O1 = velocity(0, None)
    u2 = half * O1
    O2 = dexpinv(u2, velocity(1, u2))
    u3 = half * O2
    O3 = dexpinv(u3, velocity(2, u3))
    u4 = h * O3
    O4 = dexpinv(u4, velocity(3, u4))
    return R @ so3.exp(rk4_combine(h, O1, O2, O3, O4))


def hermite_midpoint(Rp: FloatArray, wp: FloatArray, ap: FloatArray, R: FloatArray, w: FloatArray, a: FloatArray,
                     h: float) -> tuple[FloatArray, FloatArray]:
    """State at the midpoint of a step from the cubic Hermite interpolant of its two ends.

    On ``w``: ``(wp + w)/2 + h (ap - a)/8``. On SO(3), in the exponential coordinates of the
    interval (``R = Rp exp(S(v))``, ``v = log(Rp^T R)``): ``v/2 + h (wp - dexpinv(v, w))/8``.
    Both have an O(h^4) error, which keeps the delayed stage values of order 4.

    Parameters
    ----------
    Rp, R : ndarray, shape (..., 3, 3)
        attitudes at the start and end of the step.
    wp, w : ndarray, shape (..., 3)
        velocities there.
    ap, a : ndarray, shape (..., 3)
        accelerations there (at a jump, the left limit at the end).
    h : float
        the step.

    Returns
    -------
    (R_mid, w_mid) : ndarray (..., 3, 3), ndarray (..., 3)

    Examples
    --------
    >>> w = np.array([0.0, 0.0, 1.0])
    >>> Rm, wm = hermite_midpoint(np.eye(3), w, 0 * w, so3.exp(0.2 * w), w, 0 * w, 0.2)
    >>> bool(np.allclose(Rm, so3.exp(0.1 * w), atol=1e-15)), wm.tolist()
    (True, [0.0, 0.0, 1.0])
    """
    v1 = so3.log(np.swapaxes(Rp, -1, -2) @ R)
    R_mid = Rp @ so3.exp(0.5 * v1 + h * (wp - dexpinv(v1, w)) / 8.0)
    w_mid = 0.5 * (wp + w) + h * (ap - a) / 8.0
    return R_mid, w_mid
