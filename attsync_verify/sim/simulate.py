"""The delayed closed loop (1), (2), (6) on SO(3)^n: a batched Lie-group integrator.

Method
------
RKMK4 (:mod:`attsync_verify.sim.rkmk4`): the classical 4-stage Runge-Kutta method applied in
exponential coordinates, ``R = R_k exp(S(u))`` with ``du/dt = dexp^{-1}_{-u}(w) ~ w + u x w / 2
+ u x (u x w) / 12``. Attitudes stay on SO(3) by construction: every update multiplies by an
exact Rodrigues exponential.

Delay
-----
The step ``dt`` must divide the delay ``T``: delayed values at the stage times
``t_k + c dt - T`` (``c`` in 0, 1/2, 1) then fall on grid points or midpoints of the
grid ``t - T``. Grid values are stored exactly; midpoints come from a cubic Hermite
interpolant (:func:`~attsync_verify.sim.rkmk4.hermite_midpoint`), whose O(dt^4) error keeps the
method of order 4. On ``[-T, 0]`` the history is evaluated exactly. A history whose end value
differs from the initial condition (e.g. rest history with ``w(0) != 0``) is handled with left
and right limits at ``t = 0``, so the discontinuity costs no order.

Batches
-------
``R0`` has shape ``(..., n, 3, 3)`` and its leading dimensions are the batch shape; ``w0``,
the systems and the histories broadcast to it. The :class:`Trajectory` has that batch shape
in front of every per-run array and is indexed like an array: ``traj[b]`` is run ``b``.

Backends
--------
The time loop exists twice: :func:`attsync_verify.sim.numpy_loop.integrate` (vectorised numpy
over batch and bodies, on :mod:`~attsync_verify.sim.rkmk4`) and ``attsync_verify.sim.kernel.integrate`` (numba, compiled
once and cached on disk; runs of a batch, or the bodies of one large run, shared among
threads with bitwise identical results). ``simulate(..., backend="auto")`` uses the compiled one
when numba is importable. They agree to rounding (tests/test_fast.py).

Memory
------
Before anything is allocated, the run's memory is estimated
(:func:`~attsync_verify.sim.resources.simulation_bytes`) and work over the limit is refused with
:class:`~attsync_verify.errors.MemoryLimitError`. Memory is O(B (n + |E|)) per sample and per
delay step: no array grows with n^2.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from types import EllipsisType
from typing import Any, cast

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..core.control import ControlParams
from ..core.network import Network
from ..core.system import RK4_STABILITY_LIMIT, System, fastest_rate
from ..core.validation import positive_number
from ..errors import ConfigError, ShapeError, StiffnessWarning
from . import numpy_loop
from .problem import LoopResult, Problem, Progress
from .resources import check_memory, format_bytes, remedy_for, simulation_bytes

__all__ = ["simulate", "Trajectory", "HistorySpec", "HISTORIES", "BACKENDS", "dt_divides", "DIVERGENCE_OMEGA",
           "numba_available", "step_counts", "Problem"]

FloatArray = NDArray[np.float64]
HistoryFn = Callable[[float], tuple[ArrayLike, ArrayLike]]
HistorySpec = str | HistoryFn
#: What indexes a trajectory's batch (as numpy indexes an array).
BatchIndex = int | slice | EllipsisType | None | Sequence[int] | NDArray[np.integer[Any]] | NDArray[np.bool_]
HISTORIES = ("rest", "constant-velocity")
#: A run is declared diverged when any |w_i| exceeds this (rad/s) or a value is not finite.
DIVERGENCE_OMEGA = 1e4
#: Time-loop implementations: "auto" (numba when importable, else numpy), "numpy", "numba".
BACKENDS = ("auto", "numpy", "numba")


def numba_available() -> bool:
    """Whether the compiled time loop (:mod:`attsync_verify.sim.kernel`, numba) can be imported.

    Returns
    -------
    bool

    Examples
    --------
    >>> isinstance(numba_available(), bool)
    True
    """
    try:
        from . import kernel as _fast  # noqa: F401  (imports numba)
    except ImportError:
        return False
    return True


def _integrator(backend: object, *, per_link: bool = False) -> tuple[str, Callable[..., LoopResult]]:
    """The time loop for ``backend``: ``numpy_loop.integrate`` or ``kernel.integrate`` (numba).

    Per-link delays run on the numpy loop only ("auto" picks it; "numba" is refused)."""
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ConfigError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "numpy" or (per_link and backend == "auto"):
        return "numpy", numpy_loop.integrate
    if per_link:
        raise ConfigError("backend='numba' takes one delay on every link; per-link delays run on backend='numpy' "
                          "(or 'auto')")
    try:
        from . import kernel as _fast
    except ImportError as exc:
        if backend == "numba":
            raise ConfigError(f"backend='numba' needs numba (pip install 'numba>=0.59'): {exc}") from None
        return "numpy", numpy_loop.integrate
    return "numba", _fast.integrate


def dt_divides(delay: float, dt: float) -> int:
    """Return ``m = delay / dt`` if it is an integer (to 1e-9 relative), else raise.

    Parameters
    ----------
    delay, dt : float

    Returns
    -------
    int

    Raises
    ------
    ConfigError
        when ``dt`` does not divide the delay.

    Examples
    --------
    >>> dt_divides(1.0, 0.01)
    100
    """
    from ..limits import step_ratio

    m = step_ratio(delay, dt, "T/dt")  # finite and representable before it is rounded
    mi = int(round(m))
    if mi < 1 or abs(m - mi) > 1e-9 * max(1.0, m):
        raise ConfigError(f"dt={dt!r} does not divide the delay T={delay!r} (T/dt = {m:.12g}); choose dt = T/m")
    return mi


def _pair_steps(system: System, dt: float) -> NDArray[np.int64] | None:
    """Steps ``T_ij / dt`` per ordered pair (None for one delay on every link); ``dt`` must divide each."""
    if system.link_delays is None:
        return None
    net = system.network
    out = np.empty(system.link_delays.size, dtype=np.int64)
    for e, T in enumerate(system.link_delays):
        try:
            out[e] = dt_divides(float(T), dt)
        except ConfigError as exc:
            raise ConfigError(f"link {int(net.src[e]) + 1} <- {int(net.dst[e]) + 1}: {exc}") from None
    out.setflags(write=False)
    return out


def step_counts(delay: float, dt: float, t_end: float, sample_dt: float | None) -> tuple[int, int, int, int]:
    """``(m, N, sample_every, S)``: steps per delay, steps, steps per sample and samples of a run.

    Parameters
    ----------
    delay, dt, t_end : float
        positive; ``dt`` divides the delay and ``t_end``.
    sample_dt : float or None
        a multiple of ``dt`` dividing ``t_end`` (None: ``dt`` rounded up to 0.1 s steps).

    Returns
    -------
    (int, int, int, int)

    Raises
    ------
    ConfigError
        for values that are not positive, or steps that do not divide.

    Examples
    --------
    >>> step_counts(1.0, 0.01, 80.0, 0.1)
    (100, 8000, 10, 801)
    """
    from ..limits import step_ratio

    dt = positive_number(dt, "dt")
    t_end = positive_number(t_end, "t_end")
    m = dt_divides(delay, dt)
    if sample_dt is None:
        sample_every = max(1, int(round(0.1 / dt)))
    else:
        sample_dt = positive_number(sample_dt, "sample_dt")
        ratio = step_ratio(sample_dt, dt, "sample_dt/dt")
        sample_every = int(round(ratio))
        if sample_every < 1 or abs(ratio - sample_every) > 1e-9 * max(1.0, ratio):
            raise ConfigError(f"sample_dt={sample_dt!r} must be a multiple of dt={dt!r}")
    N = int(round(step_ratio(t_end, dt, "t_end/dt")))
    if N < 1:
        raise ConfigError(f"t_end={t_end!r} is shorter than one step dt={dt!r}")
    if abs(N * dt - t_end) > 1e-9 * max(1.0, t_end):
        raise ConfigError(f"t_end={t_end!r} must be a multiple of dt={dt!r}")
    if N % sample_every:
        raise ConfigError(f"t_end={t_end!r} must be a multiple of sample_dt={sample_every * dt!r}")
    return m, N, sample_every, N // sample_every + 1


_PER_RUN = ("R", "w", "tau", "R_delayed", "w_delayed", "delay_integral", "diverged", "diverged_time",
            "orthogonality_error", "step_ratio", "systems", "history")


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A simulated trajectory on a sampling grid, for a batch of runs of shape ``batch_shape``.

    Every per-run array has the batch shape in front (``()`` for a single run), then time,
    then body. Index it like an array: ``traj[b]`` (or ``traj[1:3]``, ``traj[i, j]``) is the
    trajectory of those runs; iterating yields the runs along the first batch axis.

    Attributes
    ----------
    t : ndarray, shape (S,)
        sample times.
    R : ndarray, shape (batch..., S, n, 3, 3)
        attitudes.
    w, tau : ndarray, shape (batch..., S, n, 3)
        body-frame velocities and the control torques (6) applied at the sample times.
    R_delayed, w_delayed : ndarray
        values at ``t - T`` used by the controller at the sample times (per-link delays: at
        ``t - T_max``, the largest delay; each link reads its own ``t - T_ij``).
    delay_integral : ndarray, shape (batch..., S, n)
        ``int_{t-T}^{t} w_j^T w_j dr`` per body (per-link delays: over ``[t - T_max, t]``); Simpson
        on the half-step grid, including the history part before t = 0.
    diverged : ndarray of bool, shape batch
        whether the run blew up (samples after ``diverged_time`` are NaN).
    diverged_time : ndarray of float, shape batch
        time of divergence, NaN when the run did not diverge.
    orthogonality_error : ndarray of float, shape batch
        max over the run of ``max |R^T R - I|``.
    step_ratio : ndarray of float, shape batch
        ``dt * fastest_rate(system)`` (RK4 is stable well below 2.785).
    systems : ndarray of System (object), shape batch
    history : ndarray of str, shape batch
        ``"rest"``, ``"constant-velocity"`` or ``"callable"``.
    dt : float
    error_estimate : dict of ndarray (shape batch) or None
        per-run Richardson error estimates ``R``, ``w``, ``sync_error`` from a step-halving rerun.

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> sc = preset("paper-sim2")
    >>> tr = simulate([sc.system, sc.system.with_gains(K_D=0.0)], np.stack([sc.R0] * 2), sc.w0, dt=0.1, t_end=0.5)
    >>> tr.batch_shape, tr.diverged.tolist(), float(tr[1].system.gains.K_D.max())
    ((2,), [False, False], 0.0)
    >>> tr.status.tolist(), tr.delay, tr.network.name, tr[0].R.shape
    (['ok', 'ok'], 1.0, 'paper-tree', (6, 6, 3, 3))
    """

    t: FloatArray
    R: FloatArray
    w: FloatArray
    tau: FloatArray
    R_delayed: FloatArray
    w_delayed: FloatArray
    delay_integral: FloatArray
    diverged: NDArray[np.bool_]
    diverged_time: FloatArray
    orthogonality_error: FloatArray
    step_ratio: FloatArray
    systems: NDArray[np.object_]
    history: NDArray[np.str_]
    dt: float
    error_estimate: dict | None = None

    @property
    def batch_shape(self) -> tuple[int, ...]:
        """The leading dimensions of every per-run array (``()`` for a single run)."""
        return self.diverged.shape

    @property
    def status(self) -> NDArray[np.str_]:
        """``"ok"`` or ``"diverged"`` per run: an array of str with the batch shape."""
        return np.where(self.diverged, "diverged", "ok")

    @property
    def system(self) -> System:
        """The System of a single run (``batch_shape == ()``)."""
        if self.batch_shape != ():
            raise ShapeError(f"a batch of shape {self.batch_shape} has one System per run: use traj.systems or "
                             "traj[b].system")
        return cast(System, self.systems[()])  # a 0-d object array holding the run's System

    def _first_system(self) -> System:
        # an object array: numpy's types cannot say that its items are Systems (simulate() made them)
        return cast(System, self.systems.flat[0])

    @property
    def network(self) -> Network:
        """The network, shared by every run of the batch."""
        return self._first_system().network

    @property
    def delay(self) -> float:
        """The delay ``T``, shared by every run of the batch."""
        return self._first_system().delay

    @property
    def link_delays(self) -> FloatArray | None:
        """The per-link delays ``T_ij`` (network pair order) shared by the batch, None for one delay."""
        return self._first_system().link_delays

    def __getitem__(self, index: BatchIndex | tuple[BatchIndex, ...]) -> Trajectory:
        idx = index if isinstance(index, tuple) else (index,)
        if len([i for i in idx if i is not Ellipsis and i is not None]) > len(self.batch_shape):
            raise IndexError(f"too many indices for a trajectory of batch shape {self.batch_shape}")
        idx = idx + (Ellipsis,) if Ellipsis not in idx else idx
        changes = {k: getattr(self, k)[idx] for k in _PER_RUN}
        for k in ("systems", "history"):  # keep object/str arrays as arrays (0-d for a single run)
            changes[k] = np.asarray(changes[k], dtype=getattr(self, k).dtype)
        ee = None if self.error_estimate is None else {k: v[idx] for k, v in self.error_estimate.items()}
        return Trajectory(t=self.t, dt=self.dt, error_estimate=ee, **changes)

    def __len__(self) -> int:
        if not self.batch_shape:
            raise TypeError("len() of a single-run trajectory (batch shape ())")
        return self.batch_shape[0]

    def __iter__(self) -> Iterator[Trajectory]:
        for b in range(len(self)):
            yield self[b]

    def __repr__(self) -> str:
        return (f"Trajectory(batch_shape={self.batch_shape}, samples={self.t.size}, n={self.R.shape[-3]}, "
                f"dt={self.dt!r}, diverged={int(np.sum(self.diverged))})")


def _nested_objects(x, what: str, scalar) -> NDArray[np.object_]:
    """One item (a 0-d object array), or a nested sequence of items (one level per dimension)."""
    if scalar(x):
        arr = np.empty((), dtype=object)
        arr[()] = x
        return arr
    try:
        items = list(x)
    except TypeError:
        raise ConfigError(f"`{what}` must be one item or a sequence of them, got {x!r}") from None
    if items and not scalar(items[0]):
        try:
            return np.stack([_nested_objects(it, what, scalar) for it in items])
        except ValueError:
            raise ShapeError(f"`{what}` is a ragged nested sequence: its rows differ in length") from None
    row = np.empty(len(items), dtype=object)
    for i, it in enumerate(items):
        row[i] = it
    return row


def _object_array(x, batch: tuple[int, ...], what: str, *, scalar) -> NDArray[np.object_]:
    """``x`` (one item, or a nested sequence of items) broadcast to ``batch`` as an object array."""
    arr = _nested_objects(x, what, scalar)
    try:
        return np.broadcast_to(arr, batch)
    except ValueError:
        raise ShapeError(f"`{what}` has batch shape {arr.shape}, which does not broadcast to R0's batch shape "
                         f"{batch}") from None


def _systems(system, batch: tuple[int, ...]) -> NDArray[np.object_]:
    arr = _object_array(system, batch, "system", scalar=lambda s: isinstance(s, System) or isinstance(s, str))
    base = arr.base if isinstance(arr.base, np.ndarray) and arr.base.dtype == object else arr  # before broadcasting
    items = list(base.flat) if base.size else ([system] if isinstance(system, System) else list(system)[:1])
    if not items or not all(isinstance(s, System) for s in items):
        raise ConfigError("`system` must be a System or a (nested) sequence of Systems")
    s0 = items[0]
    for s in items:
        if s is s0:
            continue
        if s.network is not s0.network and not (s.network.n == s0.network.n
                                                and np.array_equal(s.network.edges, s0.network.edges)):
            raise ConfigError("all systems of a batch must share one network")
        if s.delay != s0.delay:
            raise ConfigError(f"all systems of a batch must share one delay ({s.delay} != {s0.delay})")
        a, b = s.link_delays, s0.link_delays
        if (a is None) != (b is None) or (a is not None and b is not None and not np.array_equal(a, b)):
            raise ConfigError("all systems of a batch must share one delay on every link (per-link delays differ)")
    return arr


def _history_tables(hists: Sequence[HistorySpec], R0: FloatArray, w0: FloatArray,
                    times: FloatArray) -> tuple[NDArray[np.int64], FloatArray, FloatArray]:
    """Histories at ``times`` in [-T, 0] for the runs that need a table (not "rest")."""
    B, n = R0.shape[:2]
    tab = [b for b, h in enumerate(hists) if not (isinstance(h, str) and h == "rest")]
    hidx = np.full(B, -1, dtype=np.int64)
    hidx[tab] = np.arange(len(tab))
    K = times.size
    HR = np.empty((len(tab), K, n, 3, 3))
    Hw = np.empty((len(tab), K, n, 3))
    for j, b in enumerate(tab):
        spec = hists[b]
        if isinstance(spec, str):
            if spec != "constant-velocity":
                raise ConfigError(f"unknown history {spec!r}; expected one of {HISTORIES} or a callable s -> (R, w)")
            HR[j] = R0[b][None] @ so3.exp(times[:, None, None] * w0[b][None])
            Hw[j] = w0[b][None]
        elif callable(spec):
            for k, s in enumerate(times):
                out = spec(float(s))
                if not (isinstance(out, tuple) and len(out) == 2):
                    raise ConfigError("a history function must return a tuple (R, w)")
                Rs = so3.validate_rotations(np.broadcast_to(np.asarray(out[0], dtype=float), (n, 3, 3)),
                                            f"history R({s:g})", atol=1e-9)
                ws = so3.validate_vectors(np.broadcast_to(np.asarray(out[1], dtype=float), (n, 3)), f"history w({s:g})")
                HR[j, k], Hw[j, k] = Rs, ws
        else:
            raise ConfigError(f"history must be 'rest', 'constant-velocity' or a callable, got {spec!r}")
    return hidx, HR, Hw


def simulate(system: System | Sequence[System], R0: ArrayLike, w0: ArrayLike, *,
             history: HistorySpec | Sequence[HistorySpec] = "rest", dt: float = 0.01, t_end: float = 80.0,
             sample_dt: float | None = None, error_estimate: bool = False,
             divergence_omega: float = DIVERGENCE_OMEGA, progress: Callable[[float], None] | None = None,
             backend: str = "auto", threads: int | None = None,
             memory_limit: int | float | str | None = None) -> Trajectory:
    """Simulate the delayed closed loop (1), (2), (6) of Wang & Xie (2011).

    Parameters
    ----------
    system : System, or a (nested) sequence of Systems broadcasting to the batch shape
        (one network and one delay, or the same per-link delays; gains may differ). Per-link delays
        run on the numpy loop.
    R0 : array_like, shape (..., n, 3, 3)
        initial attitudes ``R_i(0)``; the leading dimensions are the batch shape.
    w0 : array_like, shape broadcasting to (..., n, 3)
        initial body-frame velocities ``w_i(0)``.
    history : "rest", "constant-velocity", a callable, or a (nested) sequence of them broadcasting
        to the batch shape. "rest": ``R_i(s) = R_i(0)``, ``w_i(s) = 0``; "constant-velocity":
        ``R_i(s) = R_i(0) exp(s S(w_i(0)))``, ``w_i(s) = w_i(0)``; a callable ``s -> (R(s), w(s))``
        on ``[-T, 0]``.
    dt : float
        integration step; must divide the delay (every link's delay).
    t_end : float
        final time, a multiple of ``dt`` and of ``sample_dt``.
    sample_dt : float, optional
        sampling interval (a multiple of dt; default ``max(dt, 0.1)`` rounded to one).
    error_estimate : bool
        also run at ``dt/2`` and attach per-run Richardson error estimates.
    divergence_omega : float
        a run with some ``|w_i| >=`` this (rad/s) or a non-finite value stops as diverged.
    progress : callable, optional
        receives the completed fraction (0..1) about 100 times.
    backend : "auto", "numpy" or "numba"
        "auto": the compiled loop when numba is importable, else numpy; "numba" raises
        ConfigError when numba is missing. Both agree to rounding (about 1e-14).
    threads : int, optional
        threads of the compiled loop (default ``NUMBA_NUM_THREADS``); results do not depend on it.
    memory_limit : int, float, str or None
        refuse runs whose estimated memory is above this many bytes (or a size like "4G", "50%");
        default 80% of the available memory.

    Returns
    -------
    Trajectory
        with the batch shape of ``R0``.

    Raises
    ------
    ConfigError, ShapeError, NotSO3Error
        for invalid steps, shapes, rotations or histories, before any integration.
    MemoryLimitError
        when the estimated memory is over the limit, before any allocation.

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> sc = preset("paper-sim2")
    >>> tr = simulate(sc.system, sc.R0, sc.w0, dt=0.1, t_end=1.0)
    >>> tr.batch_shape, tr.R.shape, str(tr.status)
    ((), (11, 6, 3, 3), 'ok')
    >>> batch = simulate(sc.system, np.stack([sc.R0, sc.R0]), sc.w0, dt=0.1, t_end=1.0)
    >>> batch.batch_shape, bool(np.array_equal(batch[1].R, tr.R))
    ((2,), True)
    """
    R0 = np.asarray(R0, dtype=np.float64)
    if R0.ndim < 3 or R0.shape[-2:] != (3, 3):
        raise ShapeError(f"Expected `R0` to have shape (..., n, 3, 3), got {R0.shape}")
    batch = R0.shape[:-3]
    systems = _systems(system, batch)
    # an object array of Systems (numpy's types cannot say so: hence the cast)
    sys0 = cast(System, systems.flat[0]) if systems.size else (system if isinstance(system, System) else
                                                               list(system)[0])
    n, net = sys0.n, sys0.network
    if R0.shape[-3] != n:
        raise ShapeError(f"Expected `R0` to have shape (..., {n}, 3, 3) for the system's {n} bodies, got {R0.shape}")
    m, N, sample_every, S = step_counts(sys0.delay, dt, t_end, sample_dt)
    pair_m = _pair_steps(sys0, float(dt))
    kind, integrator = _integrator(backend, per_link=pair_m is not None)
    dt, t_end = float(dt), float(t_end)
    divergence_omega = positive_number(divergence_omega, "divergence_omega")
    hists = _object_array(history, batch, "history", scalar=lambda h: isinstance(h, str) or callable(h))
    B = int(np.prod(batch, dtype=np.int64))
    hbase = hists.base if isinstance(hists.base, np.ndarray) and hists.base.dtype == object else hists
    n_tab = 0 if all(isinstance(h, str) and h == "rest" for h in hbase.flat) else B  # a bound: tables only if needed
    threads_used = 1 if kind == "numpy" else (threads if threads is not None else _default_threads())
    need = simulation_bytes(n=n, runs=B, samples=S, m=m, tabulated=n_tab, backend=kind, threads=threads_used,
                            error_estimate=error_estimate)
    check_memory(need["total"], memory_limit, what=f"simulate on {net.name or 'the network'} (n = {n})",
                 size=f"{B} run{'s' if B != 1 else ''} x {S} samples x {n} bodies: {format_bytes(need['outputs'])}; "
                      f"delay buffers of {2 * m + 4} half-steps: {format_bytes(need['state'])}",
                 remedy=remedy_for(need))
    # validation (copies are made only now, after the estimate)
    R0 = so3.validate_rotations(R0, "R0")
    w0 = so3.validate_vectors(w0, "w0")
    try:
        w0 = np.broadcast_to(w0, batch + (n, 3))
    except ValueError:
        raise ShapeError(f"Expected `w0` to broadcast to shape {batch + (n, 3)} (R0's batch shape and n), got "
                         f"{w0.shape}") from None
    R0b = np.ascontiguousarray(R0.reshape((B, n, 3, 3)))
    w0b = np.ascontiguousarray(w0.reshape((B, n, 3)))
    sys_flat = list(systems.reshape(B)) if B else []
    hist_flat = list(hists.reshape(B)) if B else []
    half_grid = (np.arange(-2 * m, 1) * 0.5 * dt).astype(np.float64)
    hidx, HR, Hw = _history_tables(hist_flat, R0b, w0b, half_grid)
    step_ratio = np.array([dt * fastest_rate(s) for s in sys_flat]).reshape(batch) if B else np.zeros(batch)
    if np.any(step_ratio > RK4_STABILITY_LIMIT):
        b = int(np.argmax(step_ratio.reshape(-1)))
        r = float(step_ratio.reshape(-1)[b])
        warnings.warn(f"dt={dt:g} is beyond RK4's stability limit for the gains of run {b} (dt * rate = "
                      f"{r:.3g} > {RK4_STABILITY_LIMIT}): expect a spurious divergence or meaningless "
                      f"values; use dt <= {RK4_STABILITY_LIMIT / (r / dt):.3g}", StiffnessWarning, stacklevel=2)
    coarse_progress: Progress | None = progress
    fine_progress: Progress | None = None
    if progress is not None and error_estimate:  # the dt/2 rerun is twice the work
        report = progress
        coarse_progress = lambda f: report(f / 3.0)  # noqa: E731  (a one-line callback)
        fine_progress = lambda f: report(1.0 / 3.0 + 2.0 * f / 3.0)  # noqa: E731  (a one-line callback)
    kw = {} if kind == "numpy" else {"threads": threads}
    ee = None
    if not B:
        res = _empty(n, S)
    else:
        problem = Problem(ControlParams.from_systems(sys_flat), R0b, w0b, hidx, HR, Hw, m, dt, N, sample_every,
                          divergence_omega, pair_m)
        res = integrator(problem, coarse_progress, **kw)
        if error_estimate:
            fine_grid = (np.arange(-4 * m, 1) * 0.25 * dt).astype(np.float64)
            fhidx, fHR, fHw = _history_tables(hist_flat, R0b, w0b, fine_grid)
            fine = integrator(problem._replace(hidx=fhidx, HR=fHR, Hw=fHw, m=2 * m, dt=dt / 2, N=2 * N,
                                               sample_every=2 * sample_every,
                                               pair_m=None if pair_m is None else 2 * pair_m), fine_progress, **kw)
            ee = {k: v.reshape(batch) for k, v in _richardson(res, fine, net).items()}
    per_sample = {k: res[k].reshape(batch + res[k].shape[1:]) for k in
                  ("R", "w", "tau", "R_delayed", "w_delayed", "delay_integral")}
    per_run = {k: np.asarray(res[k]).reshape(batch) for k in ("diverged", "diverged_time", "orthogonality_error")}
    names = np.array([h if isinstance(h, str) else "callable" for h in hists.reshape(-1)], dtype=str).reshape(batch)
    t = (np.arange(S) * sample_every * dt).astype(np.float64)
    return Trajectory(t=t, dt=dt, error_estimate=ee, step_ratio=step_ratio,
                      systems=np.array(systems, dtype=object, copy=True), history=names, **per_sample, **per_run)


def _default_threads() -> int:
    try:
        from .kernel import default_threads
    except ImportError:  # pragma: no cover - numba missing: the numpy loop is single-threaded
        return 1
    return default_threads()


def _empty(n: int, S: int) -> LoopResult:
    def z(*shape: int) -> FloatArray:
        return np.empty((0, S, n) + shape)

    return dict(R=z(3, 3), w=z(3), tau=z(3), R_delayed=z(3, 3), w_delayed=z(3), delay_integral=np.empty((0, S, n)),
                diverged=np.zeros(0, dtype=bool), diverged_time=np.zeros(0), orthogonality_error=np.zeros(0))


def _richardson(coarse: LoopResult, fine: LoopResult, network: Network) -> dict[str, FloatArray]:
    """Per-run error estimates of the coarse run: ``|y_dt - y_dt/2| * 16/15`` (order 4)."""
    from ..core.metrics import sync_error

    f = 16.0 / 15.0
    dR = np.abs(coarse["R"] - fine["R"]).max(axis=(1, 2, 3, 4)) * f
    dw = np.abs(coarse["w"] - fine["w"]).max(axis=(1, 2, 3)) * f
    ds = np.abs(sync_error(coarse["R"], network) - sync_error(fine["R"], network)).max(axis=1) * f
    return {"R": dR, "w": dw, "sync_error": ds}
