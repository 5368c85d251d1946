"""SO(3) math, batched over leading dimensions.

Rotations have shape ``(..., 3, 3)``, vectors ``(..., 3)``. Conventions follow
Wang & Xie (2011): ``S(w) v = w x v`` (the hat map), ``skew(A) = (A - A^T)/2``,
``skew_vee(A) = vee(skew(A))`` and ``phi(R) = tr(I - R)/2``.

Every function is a pure function of its inputs (inputs are never mutated) and the
output shape depends only on the input shapes.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import NotSO3Error, ShapeError

__all__ = [
    "hat",
    "vee",
    "skew",
    "skew_vee",
    "phi",
    "exp",
    "log",
    "angle",
    "random_rotations",
    "as_quaternion",
    "from_quaternion",
    "validate_rotations",
    "validate_vectors",
    "orthogonality_error",
]

FloatArray = NDArray[np.float64]
_EPS = np.finfo(np.float64).eps


def _as_float(x: ArrayLike, name: str, trailing: tuple[int, ...]) -> FloatArray:
    a = np.asarray(x, dtype=np.float64)
    k = len(trailing)
    if a.ndim < k or a.shape[a.ndim - k :] != trailing:
        want = "(..., " + ", ".join(str(t) for t in trailing) + ")"
        raise ShapeError(f"Expected `{name}` to have shape {want}, got {a.shape}")
    return a


def hat(w: ArrayLike) -> FloatArray:
    """The hat map ``S(w)``: ``S(w) v = w x v`` (notation of Wang & Xie (2011)).

    Parameters
    ----------
    w : array_like, shape (..., 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)
        skew-symmetric.

    Examples
    --------
    >>> hat([1.0, 2.0, 3.0]).tolist()
    [[0.0, -3.0, 2.0], [3.0, 0.0, -1.0], [-2.0, 1.0, 0.0]]
    """
    w = _as_float(w, "w", (3,))
    out = np.zeros(w.shape + (3,), dtype=np.float64)
    out[..., 0, 1] = -w[..., 2]
    out[..., 0, 2] = w[..., 1]
    out[..., 1, 0] = w[..., 2]
    out[..., 1, 2] = -w[..., 0]
    out[..., 2, 0] = -w[..., 1]
    out[..., 2, 1] = w[..., 0]
    return out


def vee(S: ArrayLike) -> FloatArray:
    """Inverse of :func:`hat`, read from the lower triangle.

    Parameters
    ----------
    S : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> vee(hat([1.0, 2.0, 3.0])).tolist()
    [1.0, 2.0, 3.0]
    """
    S = _as_float(S, "S", (3, 3))
    return np.stack([S[..., 2, 1], S[..., 0, 2], S[..., 1, 0]], axis=-1)


def skew(A: ArrayLike) -> FloatArray:
    """``skew(A) = (A - A^T)/2``; eq. (4) of Wang & Xie (2011) for ``A = R_j^T R_i``.

    Parameters
    ----------
    A : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> skew(np.diag([1.0, 2.0, 3.0])).tolist() == np.zeros((3, 3)).tolist()
    True
    """
    A = _as_float(A, "A", (3, 3))
    return 0.5 * (A - np.swapaxes(A, -1, -2))


def skew_vee(A: ArrayLike) -> FloatArray:
    """``vee(skew(A))``. For a rotation of angle theta about unit n: ``sin(theta) n``.

    Parameters
    ----------
    A : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> np.round(skew_vee(exp([0.0, 0.0, np.pi / 2])), 12).tolist()
    [0.0, 0.0, 1.0]
    """
    A = _as_float(A, "A", (3, 3))
    return 0.5 * np.stack(
        [A[..., 2, 1] - A[..., 1, 2], A[..., 0, 2] - A[..., 2, 0], A[..., 1, 0] - A[..., 0, 1]],
        axis=-1,
    )


def phi(R: ArrayLike) -> FloatArray:
    """The storage function ``phi(R) = tr(I - R)/2 = 1 - cos(theta)`` (Lemma 1).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> round(float(phi(exp([0.0, 0.0, np.pi / 3]))), 12)
    0.5
    """
    R = _as_float(R, "R", (3, 3))
    return 0.5 * (3.0 - np.trace(R, axis1=-2, axis2=-1))


def exp(v: ArrayLike) -> FloatArray:
    """Rodrigues' formula ``exp(S(v))``, accurate for every angle including 0 and pi.

    Uses ``sin(t)/t = sinc(t/pi)`` and ``(1 - cos t)/t^2 = sinc(t/2pi)^2 / 2`` so that no
    cancellation occurs near 0.

    Parameters
    ----------
    v : array_like, shape (..., 3)
        rotation vectors (axis times angle, radians).

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> np.round(exp([0.0, 0.0, np.pi / 2]), 12).tolist()
    [[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]
    """
    v = _as_float(v, "v", (3,))
    theta = np.sqrt(np.sum(v * v, axis=-1))
    a = np.sinc(theta / np.pi)
    b = 0.5 * np.sinc(theta / (2.0 * np.pi)) ** 2
    K = hat(v)
    K2 = K @ K
    return np.eye(3) + a[..., None, None] * K + b[..., None, None] * K2


def angle(R: ArrayLike) -> FloatArray:
    """Rotation angle in ``[0, pi]`` via ``atan2(|skew_vee(R)|, (tr R - 1)/2)`` (no bare arccos).

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> round(float(angle(exp([0.3, -0.4, 0.0]))), 12)
    0.5
    """
    R = _as_float(R, "R", (3, 3))
    s = np.linalg.norm(skew_vee(R), axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    return np.arctan2(s, c)


def log(R: ArrayLike) -> FloatArray:
    """Rotation vector ``v`` with ``exp(v) = R`` and ``|v| <= pi``.

    Two branches: for ``cos(theta) >= 0`` the vector is ``theta/sin(theta) skew_vee(R)``
    (a series near 0); for ``cos(theta) < 0`` the axis is read from the symmetric part
    ``R + R^T = 2 cos(theta) I + 2 (1 - cos(theta)) n n^T`` and its sign from
    ``skew_vee(R)``, which stays accurate up to and at pi.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 3)

    Examples
    --------
    >>> np.round(log(exp([0.1, 0.2, -0.3])), 12).tolist()
    [0.1, 0.2, -0.3]
    """
    R = _as_float(R, "R", (3, 3))
    sv = skew_vee(R)
    s = np.linalg.norm(sv, axis=-1)
    c = 0.5 * (np.trace(R, axis1=-2, axis2=-1) - 1.0)
    theta = np.arctan2(s, c)
    # branch 1: theta / sin(theta); series 1 + t^2/6 + 7 t^4/360 for tiny angles
    small = theta < 1e-4
    safe_s = np.where(small, 1.0, s)
    factor = np.where(small, 1.0 + theta**2 / 6.0 + 7.0 * theta**4 / 360.0, theta / safe_s)
    v_near0 = factor[..., None] * sv
    # branch 2: axis from the symmetric part
    sym = 0.5 * (R + np.swapaxes(R, -1, -2))
    M = (sym - c[..., None, None] * np.eye(3)) / np.maximum(1.0 - c, 0.5)[..., None, None]
    diag = np.diagonal(M, axis1=-2, axis2=-1)
    k = np.argmax(diag, axis=-1)
    col = np.take_along_axis(M, np.broadcast_to(k[..., None, None], M.shape[:-1] + (1,)), axis=-1)[..., 0]
    col_norm = np.linalg.norm(col, axis=-1)
    n = col / np.where(col_norm > 0, col_norm, 1.0)[..., None]
    sign = np.where(np.sum(n * sv, axis=-1) < 0, -1.0, 1.0)
    v_nearpi = (sign * theta)[..., None] * n
    return np.where((c >= 0)[..., None], v_near0, v_nearpi)


def random_rotations(rng: np.random.Generator | int | None, shape: tuple[int, ...] = ()) -> FloatArray:
    """Haar-uniform rotations of batch shape ``shape`` (normalised Gaussian quaternions).

    Parameters
    ----------
    rng : numpy.random.Generator, int or None
        the random source (a seed; ``None`` draws fresh OS entropy).
    shape : tuple of int
        the batch shape.

    Returns
    -------
    ndarray, shape (*shape, 3, 3)

    Examples
    --------
    >>> R = random_rotations(0, (4,))
    >>> R.shape, bool(orthogonality_error(R).max() < 1e-14)
    ((4, 3, 3), True)
    """
    rng = np.random.default_rng(rng)
    q = rng.standard_normal(tuple(shape) + (4,))
    q /= np.linalg.norm(q, axis=-1, keepdims=True)
    return from_quaternion(q)


def from_quaternion(q: ArrayLike) -> FloatArray:
    """Rotation matrix of a unit quaternion ``(w, x, y, z)``, scalar first (normalised first).

    Parameters
    ----------
    q : array_like, shape (..., 4)

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Examples
    --------
    >>> from_quaternion([1.0, 0.0, 0.0, 0.0]).tolist() == np.eye(3).tolist()
    True
    """
    q_arr = _as_float(q, "q", (4,))
    unit = q_arr / np.linalg.norm(q_arr, axis=-1, keepdims=True)
    w, x, y, z = unit[..., 0], unit[..., 1], unit[..., 2], unit[..., 3]
    R = np.empty(unit.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - 2 * (y * y + z * z)
    R[..., 0, 1] = 2 * (x * y - w * z)
    R[..., 0, 2] = 2 * (x * z + w * y)
    R[..., 1, 0] = 2 * (x * y + w * z)
    R[..., 1, 1] = 1 - 2 * (x * x + z * z)
    R[..., 1, 2] = 2 * (y * z - w * x)
    R[..., 2, 0] = 2 * (x * z - w * y)
    R[..., 2, 1] = 2 * (y * z + w * x)
    R[..., 2, 2] = 1 - 2 * (x * x + y * y)
    return R


def as_quaternion(R: ArrayLike) -> FloatArray:
    """Unit quaternion ``(w, x, y, z)`` with ``w >= 0`` of a rotation.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (..., 4)

    Examples
    --------
    >>> np.round(as_quaternion(exp([0.0, 0.0, np.pi / 2])), 12).tolist()
    [0.707106781187, 0.0, 0.0, 0.707106781187]
    """
    v = log(R)
    theta = np.linalg.norm(v, axis=-1)
    half = 0.5 * np.sinc(theta / (2.0 * np.pi))  # sin(theta/2)/theta
    q = np.concatenate([np.cos(theta / 2)[..., None], half[..., None] * v], axis=-1)
    return q * np.where(q[..., :1] < 0, -1.0, 1.0)


def orthogonality_error(R: ArrayLike) -> FloatArray:
    """``max |R^T R - I|`` (entrywise) per matrix.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> float(orthogonality_error(2.0 * np.eye(3)))
    3.0
    """
    R = _as_float(R, "R", (3, 3))
    E = np.swapaxes(R, -1, -2) @ R - np.eye(3)
    return np.max(np.abs(E), axis=(-2, -1))


def validate_vectors(x: ArrayLike, name: str, trailing: tuple[int, ...] = (3,)) -> FloatArray:
    """Check shape ``(..., *trailing)`` and finiteness; return a float64 copy.

    Parameters
    ----------
    x : array_like
    name : str
        how error messages name the argument.
    trailing : tuple of int
        the required trailing shape.

    Returns
    -------
    ndarray

    Raises
    ------
    ShapeError
        wrong trailing shape, or NaN/inf (the message names the first bad index).

    Examples
    --------
    >>> validate_vectors([[1.0, 2.0, 3.0]], "w0").shape
    (1, 3)
    """
    a = _as_float(x, name, trailing)
    if not np.all(np.isfinite(a)):
        bad = np.argwhere(~np.isfinite(a))[0]
        raise ShapeError(f"`{name}` contains a non-finite value at index {tuple(int(i) for i in bad)}")
    return a.copy()


def validate_rotations(R: ArrayLike, name: str = "R", *, atol: float = 1e-8) -> FloatArray:
    """Check that ``R`` holds proper rotations: shape ``(..., 3, 3)``, finite,
    ``max |R^T R - I| <= atol`` and ``det R > 0``. Returns a float64 copy.

    Parameters
    ----------
    R : array_like, shape (..., 3, 3)
    name : str
        how error messages name the argument.
    atol : float
        tolerance of the orthogonality check.

    Returns
    -------
    ndarray, shape (..., 3, 3)

    Raises
    ------
    ShapeError
        wrong shape or NaN/inf.
    NotSO3Error
        a matrix is not orthogonal or is a reflection (the message names its index).

    Examples
    --------
    >>> validate_rotations(np.diag([1.0, 1.0, -1.0]))
    Traceback (most recent call last):
    ...
    attsync_verify.errors.NotSO3Error: rotation matrix R has det -1: a reflection, not a rotation
    """
    R = validate_vectors(R, name, (3, 3))
    flat = R.reshape(-1, 3, 3)
    err = orthogonality_error(flat)
    det = np.linalg.det(flat)
    bad = np.flatnonzero((det <= 0) | (err > atol))  # vectorised; the message names the first bad matrix
    if bad.size:
        idx = int(bad[0])
        where = np.unravel_index(idx, R.shape[:-2]) if R.ndim > 2 else ()
        label = f"{name}[{', '.join(str(int(i)) for i in where)}]" if where else name
        if det[idx] <= 0:
            raise NotSO3Error(f"rotation matrix {label} has det {det[idx]:.6g}: a reflection, not a rotation")
        raise NotSO3Error(f"rotation matrix {label} is not orthogonal: max |R^T R - I| = {err[idx]:.3g} > {atol:g}")
    return R
