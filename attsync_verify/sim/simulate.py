"""The delayed closed loop (1), (2), (6) on SO(3)^n: a batched Lie-group integrator.

Method
------
RKMK4: the classical 4-stage Runge-Kutta method applied in exponential coordinates,
``R = R_k exp(S(u))`` with ``du/dt = dexp^{-1}_{-u}(w) ~ w + u x w / 2 + u x (u x w) / 12``
(truncated where it does not affect order 4). Attitudes stay on SO(3) by construction:
every update multiplies by an exact Rodrigues exponential.

Delay
-----
The step ``dt`` must divide the delay ``T``: delayed values at the stage times
``t_k + c dt - T`` (``c`` in 0, 1/2, 1) then fall on grid points or midpoints of the
grid ``t - T``. Grid values are stored exactly; midpoints come from a cubic Hermite
interpolant (on ``w`` with its derivative; on SO(3) in the exponential coordinates of
the interval), whose O(dt^4) error keeps the method of order 4. On ``[-T, 0]`` the
history is evaluated exactly. A history whose end value differs from the initial
condition (e.g. rest history with ``w(0) != 0``) is handled with left and right limits
at ``t = 0``, so the discontinuity costs no order.

Backends
--------
The time loop exists twice: :func:`_integrate` (vectorised numpy over batch and bodies) and
``attsync_verify.sim.kernel.integrate`` (numba, compiled once and cached on disk; runs of a batch
shared among threads). ``simulate(..., backend="auto")`` uses the compiled one when numba is
importable. They implement the same steps and agree to rounding (tests/test_fast.py).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Callable, Sequence, Union

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..core.control import ControlParams, angular_acceleration, control_torque, cross
from ..errors import ConfigError, IntegrationError, ShapeError, StiffnessWarning
from ..core.system import RK4_STABILITY_LIMIT, System, fastest_rate

__all__ = ["simulate", "Trajectory", "HistorySpec", "HISTORIES", "BACKENDS", "dt_divides", "DIVERGENCE_OMEGA",
           "numba_available"]

FloatArray = NDArray[np.float64]
HistoryFn = Callable[[float], tuple[ArrayLike, ArrayLike]]
HistorySpec = Union[str, HistoryFn]
HISTORIES = ("rest", "constant-velocity")
#: A run is declared diverged when any |w_i| exceeds this (rad/s) or a value is not finite.
DIVERGENCE_OMEGA = 1e4
#: Time-loop implementations: "auto" (numba when importable, else numpy), "numpy", "numba".
BACKENDS = ("auto", "numpy", "numba")


def numba_available() -> bool:
    """Whether the compiled time loop (:mod:`attsync_verify.sim.kernel`, numba) can be imported."""
    try:
        from . import kernel as _fast  # noqa: F401  (imports numba)
    except ImportError:
        return False
    return True


def _integrator(backend: object) -> Callable:
    """The time loop for ``backend``: :func:`_integrate` (numpy) or ``_fast.integrate`` (numba)."""
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise ConfigError(f"backend must be one of {BACKENDS}, got {backend!r}")
    if backend == "numpy":
        return _integrate
    try:
        from . import kernel as _fast
    except ImportError as exc:
        if backend == "numba":
            raise ConfigError(f"backend='numba' needs numba (pip install 'numba>=0.59'): {exc}") from None
        return _integrate
    return _fast.integrate


def dt_divides(delay: float, dt: float) -> int:
    """Return ``m = delay / dt`` if it is an integer (to 1e-9 relative), else raise."""
    m = delay / dt
    mi = int(round(m))
    if mi < 1 or abs(m - mi) > 1e-9 * max(1.0, m):
        raise ConfigError(f"dt={dt!r} does not divide the delay T={delay!r} (T/dt = {m:.12g}); choose dt = T/m")
    return mi


@dataclass(frozen=True, eq=False)
class Trajectory:
    """A simulated trajectory on a sampling grid.

    Array shapes put batch first (absent for a single run), then time, then body.

    Attributes
    ----------
    t : (S,) sample times.
    R : (..., S, n, 3, 3) attitudes;  w : (..., S, n, 3) body-frame velocities.
    tau : (..., S, n, 3) control torques (6) applied at the sample times.
    R_delayed, w_delayed : values at ``t - T`` used by the controller at the sample times.
    delay_integral : (..., S, n) ``int_{t-T}^{t} w_j^T w_j dr`` per body (Simpson on the
        half-step grid, including the history part before t = 0).
    status : ``"ok"`` or ``"diverged"`` (a str, or a list per run).
    diverged_time : time of divergence, NaN when ok (float or (B,) array).
    orthogonality_error : max over the run of ``max |R^T R - I|`` (float or (B,)).
    error_estimate : dict of per-run error estimates from a step-halving rerun, or None.
    """

    t: FloatArray
    R: FloatArray
    w: FloatArray
    tau: FloatArray
    R_delayed: FloatArray
    w_delayed: FloatArray
    delay_integral: FloatArray
    status: object
    diverged_time: object
    orthogonality_error: object
    systems: tuple
    dt: float
    history: tuple
    batched: bool
    error_estimate: dict | None = None
    step_ratio: object = None  # dt * fastest_rate(system) per run (stable well below 2.785)

    @property
    def system(self) -> System:
        return self.systems[0]

    @property
    def network(self):
        return self.systems[0].network

    def run(self, b: int) -> "Trajectory":
        """The single-run trajectory number ``b`` of a batch."""
        if not self.batched:
            raise ShapeError("run() needs a batched trajectory")
        ee = None if self.error_estimate is None else {k: v[b] for k, v in self.error_estimate.items()}
        return Trajectory(
            t=self.t, R=self.R[b], w=self.w[b], tau=self.tau[b], R_delayed=self.R_delayed[b],
            w_delayed=self.w_delayed[b], delay_integral=self.delay_integral[b], status=self.status[b],
            diverged_time=float(self.diverged_time[b]), orthogonality_error=float(self.orthogonality_error[b]),
            step_ratio=None if self.step_ratio is None else float(self.step_ratio[b]),
            systems=(self.systems[b],), dt=self.dt, history=(self.history[b],), batched=False, error_estimate=ee,
        )


def _dexpinv(u: FloatArray, w: FloatArray) -> FloatArray:
    uw = cross(u, w)
    return w + 0.5 * uw + cross(u, uw) / 12.0


def _exp(v: FloatArray) -> FloatArray:
    return so3.exp(v)


def _build_history(spec_list, R0, w0, times, delay) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """History values at ``times`` in [-T, 0] (shape (B, K, n, ...)) and left limits at 0."""
    B, n = R0.shape[:2]
    K = times.size
    HR = np.empty((B, K, n, 3, 3))
    Hw = np.empty((B, K, n, 3))
    for b, spec in enumerate(spec_list):
        if isinstance(spec, str):
            if spec == "rest":
                HR[b] = R0[b][None]
                Hw[b] = 0.0
            elif spec == "constant-velocity":
                HR[b] = R0[b][None] @ so3.exp(times[:, None, None] * w0[b][None])
                Hw[b] = w0[b][None]
            else:
                raise ConfigError(f"unknown history {spec!r}; expected one of {HISTORIES} or a callable s -> (R, w)")
        elif callable(spec):
            for k, s in enumerate(times):
                out = spec(float(s))
                if not (isinstance(out, tuple) and len(out) == 2):
                    raise ConfigError("a history function must return a tuple (R, w)")
                Rs = so3.validate_rotations(np.broadcast_to(np.asarray(out[0], dtype=float), (n, 3, 3)),
                                            f"history R({s:g})", atol=1e-9)
                ws = so3.validate_vectors(np.broadcast_to(np.asarray(out[1], dtype=float), (n, 3)), f"history w({s:g})")
                HR[b, k], Hw[b, k] = Rs, ws
        else:
            raise ConfigError(f"history must be 'rest', 'constant-velocity' or a callable, got {spec!r}")
    return HR, Hw, HR[:, -1], Hw[:, -1]


def _normalise_inputs(systems, R0, w0, history):
    if isinstance(systems, System):
        systems_list = None
        sys0 = systems
    else:
        systems_list = list(systems)
        if not systems_list or not all(isinstance(s, System) for s in systems_list):
            raise ConfigError("`system` must be a System or a non-empty sequence of Systems")
        sys0 = systems_list[0]
        for s in systems_list[1:]:
            if s.network is not sys0.network and not (
                s.network.n == sys0.network.n and np.array_equal(s.network.edges, sys0.network.edges)
            ):
                raise ConfigError("all systems of a batch must share one network")
            if s.delay != sys0.delay:
                raise ConfigError(f"all systems of a batch must share one delay ({s.delay} != {sys0.delay})")
    n = sys0.n
    R0 = so3.validate_rotations(R0, "R0")
    w0 = so3.validate_vectors(w0, "w0")
    if R0.ndim not in (3, 4) or R0.shape[-3] != n:
        raise ShapeError(f"Expected `R0` to have shape ({n}, 3, 3) or (B, {n}, 3, 3), got {R0.shape}")
    if w0.ndim not in (2, 3) or w0.shape[-2] != n:
        raise ShapeError(f"Expected `w0` to have shape ({n}, 3) or (B, {n}, 3), got {w0.shape}")
    batched = R0.ndim == 4 or w0.ndim == 3 or systems_list is not None or isinstance(history, (list, tuple))
    B = 1
    for x in (R0.shape[0] if R0.ndim == 4 else None, w0.shape[0] if w0.ndim == 3 else None,
              len(systems_list) if systems_list is not None else None,
              len(history) if isinstance(history, (list, tuple)) else None):
        if x is not None:
            if B != 1 and x != 1 and x != B:
                raise ShapeError(f"batch sizes disagree: {B} vs {x} (R0, w0, systems and history must share B)")
            B = max(B, x)
    R0b = np.broadcast_to(R0 if R0.ndim == 4 else R0[None], (B, n, 3, 3)).copy()
    w0b = np.broadcast_to(w0 if w0.ndim == 3 else w0[None], (B, n, 3)).copy()
    sys_b = tuple(systems_list) if systems_list is not None and len(systems_list) == B else tuple([sys0] * B) \
        if systems_list is None or len(systems_list) == 1 else tuple(systems_list)
    hist_b = tuple(history) if isinstance(history, (list, tuple)) else (history,) * B
    if len(hist_b) == 1 and B > 1:
        hist_b = hist_b * B
    return sys_b, R0b, w0b, hist_b, batched


def simulate(system: System | Sequence[System], R0: ArrayLike, w0: ArrayLike, *,
             history: HistorySpec | Sequence[HistorySpec] = "rest", dt: float = 0.01, t_end: float = 80.0,
             sample_dt: float | None = None, error_estimate: bool = False,
             divergence_omega: float = DIVERGENCE_OMEGA,
             progress: Callable[[float], None] | None = None, backend: str = "auto") -> Trajectory:
    """Simulate the delayed closed loop (1), (2), (6).

    Parameters
    ----------
    system : System or sequence of B Systems (same network and delay; gains may differ).
    R0 : (n, 3, 3) or (B, n, 3, 3) initial attitudes ``R_i(0)``.
    w0 : (n, 3) or (B, n, 3) initial body-frame velocities ``w_i(0)``.
    history : "rest" (``R_i(s) = R_i(0)``, ``w_i(s) = 0``), "constant-velocity"
        (``R_i(s) = R_i(0) exp(s S(w_i(0)))``, ``w_i(s) = w_i(0)``), a callable
        ``s -> (R(s), w(s))`` on ``[-T, 0]``, or a sequence of these, one per run.
    dt : integration step; must divide the delay.
    t_end : final time.
    sample_dt : sampling interval (a multiple of dt; default ``max(dt, 0.1)`` rounded to one).
    error_estimate : also run at ``dt/2`` and attach per-run Richardson error estimates.
    progress : optional callback receiving the completed fraction (0..1) about 100 times.
    backend : "auto" (the compiled numba loop when numba is importable, else numpy), "numpy"
        (the pure-numpy loop) or "numba" (ConfigError if numba is missing). Both implement the
        same algorithm and agree to rounding (about 1e-14); see :mod:`attsync_verify.sim.kernel`.

    Returns
    -------
    Trajectory

    Raises
    ------
    ConfigError, ShapeError, NotSO3Error
        for invalid steps, shapes, rotations or histories, before any integration.
    """
    integrator = _integrator(backend)
    sys_b, R0b, w0b, hist_b, batched = _normalise_inputs(system, R0, w0, history)
    try:
        dt = float(dt)
        t_end = float(t_end)
    except (TypeError, ValueError):
        raise ConfigError(f"dt and t_end must be numbers, got dt={dt!r}, t_end={t_end!r}") from None
    if not np.isfinite(dt) or dt <= 0:
        raise ConfigError(f"dt must be a positive finite number, got {dt!r}")
    if not np.isfinite(t_end) or t_end <= 0:
        raise ConfigError(f"t_end must be a positive finite number, got {t_end!r}")
    m = dt_divides(sys_b[0].delay, dt)
    if sample_dt is None:
        sample_every = max(1, int(round(0.1 / dt)))
    else:
        sample_dt = float(sample_dt)
        if not np.isfinite(sample_dt) or sample_dt <= 0:
            raise ConfigError(f"sample_dt must be a positive finite number, got {sample_dt!r}")
        ratio = sample_dt / dt
        sample_every = int(round(ratio))
        if sample_every < 1 or abs(ratio - sample_every) > 1e-9 * max(1.0, ratio):
            raise ConfigError(f"sample_dt={sample_dt!r} must be a multiple of dt={dt!r}")
    N = int(round(t_end / dt))
    if abs(N * dt - t_end) > 1e-9 * max(1.0, t_end):
        raise ConfigError(f"t_end={t_end!r} must be a multiple of dt={dt!r}")
    if N % sample_every:
        raise ConfigError(f"t_end={t_end!r} must be a multiple of sample_dt={sample_every * dt!r}")
    if not (divergence_omega > 0):
        raise ConfigError(f"divergence_omega must be positive, got {divergence_omega!r}")
    # history times: the half-step grid on [-T, 0]
    hist_times = (np.arange(-2 * m, 1) * 0.5 * dt).astype(np.float64)
    HR, Hw, R_left0, w_left0 = _build_history(hist_b, R0b, w0b, hist_times, sys_b[0].delay)
    step_ratio = np.array([dt * fastest_rate(s) for s in sys_b])
    if np.any(step_ratio > RK4_STABILITY_LIMIT):
        b = int(np.argmax(step_ratio))
        warnings.warn(f"dt={dt:g} is beyond RK4's stability limit for the gains of run {b} (dt * rate = "
                      f"{step_ratio[b]:.3g} > {RK4_STABILITY_LIMIT}): expect a spurious divergence or meaningless "
                      f"values; use dt <= {RK4_STABILITY_LIMIT / (step_ratio[b] / dt):.3g}", StiffnessWarning,
                      stacklevel=2)
    if progress is not None and error_estimate:
        outer = progress
        progress = lambda f: outer(f / 3.0)  # noqa: E731  the dt/2 rerun is twice the work
    traj = integrator(sys_b, R0b, w0b, HR, Hw, R_left0, w_left0, m, dt, N, sample_every, divergence_omega,
                      progress)
    ee = None
    if error_estimate:
        fine_progress = None if progress is None else (lambda f: outer(1.0 / 3.0 + 2.0 * f / 3.0))
        fine = integrator(sys_b, R0b, w0b, *_build_history(hist_b, R0b, w0b, np.arange(-4 * m, 1) * 0.25 * dt,
                                                           sys_b[0].delay), 2 * m, dt / 2, 2 * N,
                          2 * sample_every, divergence_omega, fine_progress)
        ee = _richardson(traj, fine, sys_b[0].network)
    out = Trajectory(systems=sys_b, dt=dt, history=tuple(h if isinstance(h, str) else "callable" for h in hist_b),
                     batched=True, error_estimate=ee, step_ratio=step_ratio, **traj)
    return out if batched else out.run(0)


def _richardson(coarse: dict, fine: dict, network) -> dict:
    """Per-run error estimates of the coarse run: ``|y_dt - y_dt/2| * 16/15`` (order 4)."""
    from ..core.metrics import sync_error  # local import: metrics depends on so3 only

    f = 16.0 / 15.0
    dR = np.abs(coarse["R"] - fine["R"]).max(axis=(1, 2, 3, 4)) * f
    dw = np.abs(coarse["w"] - fine["w"]).max(axis=(1, 2, 3)) * f
    ds = np.abs(sync_error(coarse["R"], network) - sync_error(fine["R"], network)).max(axis=1) * f
    return {"R": dR, "w": dw, "sync_error": ds}


def _integrate(systems, R0, w0, HR, Hw, R_left0, w_left0, m, dt, N, sample_every, divergence_omega,
               progress=None) -> dict:
    params = ControlParams.from_systems(systems).per_run()
    B, n = R0.shape[:2]
    L = 2 * m + 4  # ring buffer of half-step values covering [t - T, t + dt]
    bufR = np.empty((L, B, n, 3, 3))
    bufw = np.empty((L, B, n, 3))
    bufv = np.empty((L, B, n, 3))  # R w (inertial frame), what the law uses
    # history half-steps: index h in [-2m, 0] -> slot h mod L
    for k, h in enumerate(range(-2 * m, 1)):
        bufR[h % L] = HR[:, k]
        bufw[h % L] = Hw[:, k]
        bufv[h % L] = np.einsum("bnij,bnj->bni", HR[:, k], Hw[:, k])
    # initial condition (right limit at 0) overrides the history's end value in slot 0
    bufR[0], bufw[0] = R0, w0
    bufv[0] = np.einsum("bnij,bnj->bni", R0, w0)
    v_left0 = np.einsum("bnij,bnj->bni", R_left0, w_left0)
    # cumulative Simpson integral of |w_j|^2 from -T, at grid points (ring of size m + 2)
    LQ = m + 2
    Q = np.zeros((LQ, B, n))
    wsq = np.sum(Hw * Hw, axis=-1)  # (B, 2m+1, n)
    q = np.zeros((B, n))
    for k in range(m):
        Q[(k - m) % LQ] = q
        q = q + dt / 6.0 * (wsq[:, 2 * k] + 4 * wsq[:, 2 * k + 1] + wsq[:, 2 * k + 2])
    Q_left0 = q  # int_{-T}^{0} |w|^2 of the history
    n_samples = N // sample_every + 1
    out_R = np.full((B, n_samples, n, 3, 3), np.nan)
    out_w = np.full((B, n_samples, n, 3), np.nan)
    out_tau = np.full((B, n_samples, n, 3), np.nan)
    out_Rd = np.full((B, n_samples, n, 3, 3), np.nan)
    out_wd = np.full((B, n_samples, n, 3), np.nan)
    out_I = np.full((B, n_samples, n), np.nan)
    alive = np.ones(B, dtype=bool)
    diverged_time = np.full(B, np.nan)
    orth = np.zeros(B)

    def rhs(R, w, slot, left0=False):
        if left0:
            Rd, vd = R_left0, v_left0
        else:
            Rd, vd = bufR[slot], bufv[slot]
        tau = control_torque(params, R, w, Rd, vd)
        return angular_acceleration(params, w, tau), tau

    R, w = R0.copy(), w0.copy()
    prev = None  # (R_k-1, w_k-1, a_k-1) for the Hermite midpoint of interval k-1
    half = 0.5 * dt
    for k in range(N + 1):
        d0 = (2 * (k - m)) % L
        a0, tau0 = rhs(R, w, d0)
        if prev is not None:
            Rp, wp, ap = prev
            a_end = rhs(R, w, d0, left0=True)[0] if k == m else a0
            v1 = so3.log(np.swapaxes(Rp, -1, -2) @ R)
            p_mid = 0.5 * v1 + dt * (wp - _dexpinv(v1, w)) / 8.0
            R_mid = Rp @ _exp(p_mid)
            w_mid = 0.5 * (wp + w) + dt * (ap - a_end) / 8.0
            s = (2 * (k - 1) + 1) % L
            bufR[s], bufw[s] = R_mid, w_mid
            bufv[s] = np.einsum("bnij,bnj->bni", R_mid, w_mid)
            Q[k % LQ] = Q[(k - 1) % LQ] + dt / 6.0 * (np.sum(wp * wp, -1) + 4 * np.sum(w_mid * w_mid, -1) + np.sum(w * w, -1))
        else:
            Q[0] = Q_left0
        if k % sample_every == 0:
            j = k // sample_every
            out_R[alive, j], out_w[alive, j], out_tau[alive, j] = R[alive], w[alive], tau0[alive]
            out_Rd[alive, j] = bufR[d0][alive]
            out_wd[alive, j] = bufw[d0][alive]
            out_I[alive, j] = (Q[k % LQ] - Q[(k - m) % LQ])[alive]
        if k == N:
            break
        dh = (2 * (k - m) + 1) % L
        d1_left0 = (k + 1 - m) == 0
        d1 = (2 * (k + 1 - m)) % L
        # RKMK4 stages
        O1 = w
        u2 = half * O1
        R2 = R @ _exp(u2)
        w2 = w + half * a0
        O2 = _dexpinv(u2, w2)
        a2 = rhs(R2, w2, dh)[0]
        u3 = half * O2
        R3 = R @ _exp(u3)
        w3 = w + half * a2
        O3 = _dexpinv(u3, w3)
        a3 = rhs(R3, w3, dh)[0]
        u4 = dt * O3
        R4 = R @ _exp(u4)
        w4 = w + dt * a3
        O4 = _dexpinv(u4, w4)
        a4 = rhs(R4, w4, d1, left0=d1_left0)[0]
        R_new = R @ _exp(dt / 6.0 * (O1 + 2 * O2 + 2 * O3 + O4))
        w_new = w + dt / 6.0 * (a0 + 2 * a2 + 2 * a3 + a4)
        ok = np.all(np.isfinite(w_new), axis=(1, 2)) & np.all(np.isfinite(R_new), axis=(1, 2, 3))
        ok &= np.max(np.abs(w_new), axis=(1, 2), initial=0.0) < divergence_omega
        newly = alive & ~ok
        if np.any(newly):
            diverged_time[newly] = (k + 1) * dt
            alive &= ok
        R_new = np.where(alive[:, None, None, None], R_new, R)
        w_new = np.where(alive[:, None, None], w_new, w)
        orth = np.maximum(orth, so3.orthogonality_error(R_new).max(axis=-1))
        prev = (R, w, a0)
        R, w = R_new, w_new
        s = (2 * (k + 1)) % L
        bufR[s], bufw[s] = R, w
        bufv[s] = np.einsum("bnij,bnj->bni", R, w)
        if not np.any(alive):
            break
        if progress is not None and (k + 1) % max(1, N // 100) == 0:
            progress((k + 1) / N)
    if progress is not None:
        progress(1.0)
    status = ["ok" if a else "diverged" for a in alive]
    if not np.all(np.isfinite(orth)):
        raise IntegrationError("orthogonality error is not finite")
    return dict(t=np.arange(n_samples) * sample_every * dt, R=out_R, w=out_w, tau=out_tau, R_delayed=out_Rd,
                w_delayed=out_wd, delay_integral=out_I, status=status, diverged_time=diverged_time,
                orthogonality_error=orth)
