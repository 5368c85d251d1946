"""Independent reference solution of the delayed closed loop (1), (2), (6).

Nothing of the simulator's numerics is reused here: the state is written in unit
quaternions (scalar first), ``q_i' = 1/2 q_i (x) (0, w_i)``, the dynamics are Euler's
equations ``H_i w_i' = (H_i w_i) x w_i + tau_i`` and the control law (6) is written out
again in plain numpy, converting the (delayed) quaternions to rotation matrices in this
file. The delay equation is solved by the METHOD OF STEPS with scipy's DOP853: on each
segment ``[kT, (k+1)T]`` the delayed values come from the dense output of the previous
segment (and from the closed-form history on ``[-T, 0]``), so every breakpoint of the
solution (t = kT) is a segment end and the integrator never steps across a kink.

From the package only the scenario numbers (``presets``), the function under test
(``simulate.simulate``), the metric (``metrics.sync_error``) and, at the boundary,
rotation-matrix <-> quaternion conversion (``so3``) are used.

Measured runtimes (2-core shared machine, one pytest process) are in the test docstrings.
"""

from __future__ import annotations

import importlib.util
import inspect
import time

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from attsync_verify.core import so3
from attsync_verify.core.metrics import sync_error
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate

T_END = 5.0  # five delay segments: every kink t = kT of the method of steps, at half the cost of 10 s
RTOL, ATOL = 1e-11, 1e-12
SYNC_TOL = 1e-7  # on max |sync_error(sim) - sync_error(ref)| over the sample times
# every time-loop backend of simulate, if it has the (optional) `backend` argument
if "backend" in inspect.signature(simulate).parameters:
    BACKENDS = ["numpy"] + (["numba"] if importlib.util.find_spec("numba") is not None else [])
else:
    BACKENDS = [None]


# --------------------------------------------------------------------------- quaternions
def quat_mul(p: np.ndarray, q: np.ndarray) -> np.ndarray:
    """Hamilton product ``p (x) q`` of scalar-first quaternions, shape (..., 4)."""
    p0, p1, p2, p3 = p[..., 0], p[..., 1], p[..., 2], p[..., 3]
    q0, q1, q2, q3 = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    return np.stack([
        p0 * q0 - p1 * q1 - p2 * q2 - p3 * q3,
        p0 * q1 + p1 * q0 + p2 * q3 - p3 * q2,
        p0 * q2 - p1 * q3 + p2 * q0 + p3 * q1,
        p0 * q3 + p1 * q2 - p2 * q1 + p3 * q0,
    ], axis=-1)


def quat_exp(v: np.ndarray) -> np.ndarray:
    """``exp((0, v)) = (cos|v|, sin|v| v/|v|)`` for v of shape (..., 3)."""
    th = np.linalg.norm(v, axis=-1)
    return np.concatenate([np.cos(th)[..., None], (np.sinc(th / np.pi))[..., None] * v], axis=-1)


def quat_to_rot(q: np.ndarray) -> np.ndarray:
    """Rotation matrix of a (not necessarily normalised) quaternion: ``R v = q (0,v) q^*/|q|^2``."""
    a, b, c, d = q[..., 0], q[..., 1], q[..., 2], q[..., 3]
    s = 2.0 / (a * a + b * b + c * c + d * d)
    R = np.empty(q.shape[:-1] + (3, 3))
    R[..., 0, 0] = 1 - s * (c * c + d * d)
    R[..., 0, 1] = s * (b * c - a * d)
    R[..., 0, 2] = s * (b * d + a * c)
    R[..., 1, 0] = s * (b * c + a * d)
    R[..., 1, 1] = 1 - s * (b * b + d * d)
    R[..., 1, 2] = s * (c * d - a * b)
    R[..., 2, 0] = s * (b * d - a * c)
    R[..., 2, 1] = s * (c * d + a * b)
    R[..., 2, 2] = 1 - s * (b * b + c * c)
    return R


# --------------------------------------------------------------------------- the closed loop
class Reference:
    """Closed loop (1), (2), (6) in quaternion form, solved by the method of steps."""

    def __init__(self, system, q0: np.ndarray, w0: np.ndarray, history: str):
        net = system.network
        self.n = net.n
        e = np.asarray(net.edges)
        # ordered pairs (i, j): each undirected edge twice
        self.pi = np.concatenate([e[:, 0], e[:, 1]])
        self.pj = np.concatenate([e[:, 1], e[:, 0]])
        self.H = np.asarray(system.inertia, dtype=float)
        self.Hinv = np.linalg.inv(self.H)
        g = system.gains
        self.k_v, self.k_P = float(g.k_v), float(g.k_P)
        self.KDP = np.asarray(g.K_D, dtype=float) + np.asarray(g.P, dtype=float)
        self.T = float(system.delay)
        self.q0, self.w0 = np.array(q0, float), np.array(w0, float)
        self.history = history
        self.segments = []  # OdeSolution per [kT, (k+1)T]

    def past(self, s: float):
        """(q, w) at time s <= current segment start, shape (n, 4), (n, 3)."""
        if s <= 0.0:
            if self.history == "rest":
                return self.q0, np.zeros_like(self.w0)
            if self.history == "constant-velocity":
                return quat_mul(self.q0, quat_exp(0.5 * s * self.w0)), self.w0
            raise ValueError(self.history)
        k = min(int(s // self.T), len(self.segments) - 1)
        y = self.segments[k](s)
        return y[: 4 * self.n].reshape(self.n, 4), y[4 * self.n:].reshape(self.n, 3)

    def torque(self, q, w, qd, wd):
        """Eq. (6): tau_i = -k_v sum_j (w_i - R_i^T R_j(t-T) w_j(t-T))
        - k_P sum_j skew_vee(R_j(t-T)^T R_i) - (K_D,i + P_i) w_i."""
        R = quat_to_rot(q)
        Rd = quat_to_rot(qd)
        tau = -np.einsum("nij,nj->ni", self.KDP, w)
        for i, j in zip(self.pi, self.pj, strict=True):
            vj = Rd[j] @ wd[j]
            tau[i] -= self.k_v * (w[i] - R[i].T @ vj)
            A = Rd[j].T @ R[i]
            tau[i] -= self.k_P * 0.5 * np.array([A[2, 1] - A[1, 2], A[0, 2] - A[2, 0], A[1, 0] - A[0, 1]])
        return tau

    def rhs(self, t, y):
        n = self.n
        q = y[: 4 * n].reshape(n, 4)
        w = y[4 * n:].reshape(n, 3)
        qd, wd = self.past(t - self.T)
        tau = self.torque(q, w, qd, wd)
        Hw = np.einsum("nij,nj->ni", self.H, w)
        dw = np.einsum("nij,nj->ni", self.Hinv, np.cross(Hw, w) + tau)
        dq = 0.5 * quat_mul(q, np.concatenate([np.zeros((n, 1)), w], axis=1))
        return np.concatenate([dq.ravel(), dw.ravel()])

    def solve(self, t_end: float, t_eval: np.ndarray):
        n_seg = int(np.ceil(t_end / self.T - 1e-12))
        y = np.concatenate([self.q0.ravel(), self.w0.ravel()])
        for k in range(n_seg):
            a, b = k * self.T, min((k + 1) * self.T, t_end)
            sol = solve_ivp(self.rhs, (a, b), y, method="DOP853", rtol=RTOL, atol=ATOL, dense_output=True)
            assert sol.success, sol.message
            self.segments.append(sol.sol)
            y = sol.y[:, -1]
        out = np.empty((t_eval.size, y.size))
        for m, t in enumerate(t_eval):
            k = min(int(t // self.T), n_seg - 1)
            out[m] = self.segments[k](t)
        q = out[:, : 4 * self.n].reshape(-1, self.n, 4)
        w = out[:, 4 * self.n:].reshape(-1, self.n, 3)
        return quat_to_rot(q), w, np.abs(np.linalg.norm(q, axis=-1) - 1).max()


class References:
    """The reference solution of each (history, w0), solved once per module and shared by every backend's
    comparison and the order test (the solve is the expensive part; it does not depend on the backend)."""

    def __init__(self):
        self.done = {}

    def __call__(self, history: str, w0: np.ndarray, t: np.ndarray):
        key = (history, w0.tobytes(), t.tobytes())
        if key not in self.done:
            sc = preset("paper-sim2")
            t0 = time.process_time()
            out = Reference(sc.system, so3.as_quaternion(sc.R0), w0, history).solve(T_END, t)
            self.done[key] = (*out, time.process_time() - t0)
        return self.done[key]


@pytest.fixture(scope="module")
def references():
    return References()


def _compare(references, history: str, w0: np.ndarray, backend=None):
    sc = preset("paper-sim2")
    kw = {} if backend is None else {"backend": backend}
    t0 = time.process_time()
    traj = simulate(sc.system, sc.R0, w0, history=history, dt=0.01, t_end=T_END, sample_dt=0.1, **kw)
    t_sim = time.process_time() - t0
    R_ref, w_ref, qnorm, t_ref = references(history, w0, traj.t)
    net = sc.system.network
    se_sim, se_ref = sync_error(traj.R, net), sync_error(R_ref, net)
    d_sync = np.abs(se_sim - se_ref).max()
    d_R = np.abs(traj.R - R_ref).max()
    d_w = np.abs(traj.w - w_ref).max()
    print(f"\n[{history}, backend={backend}] sim {t_sim:.2f}s CPU, reference {t_ref:.2f}s CPU; "
          f"max|d sync_error| = {d_sync:.3e}, max|d R| = {d_R:.3e}, max|d w| = {d_w:.3e}, "
          f"reference | |q|-1 | = {qnorm:.1e}; sync_error({T_END:g} s) = {se_ref[-1]:.6f}")
    return d_sync, d_R, d_w, se_ref


pytestmark = pytest.mark.xdist_group("reference")   # one worker solves each reference once

W0_SEEDED = 0.3 * np.random.default_rng(7).standard_normal((6, 3))


@pytest.mark.parametrize("history, w0", [
    ("constant-velocity", W0_SEEDED),  # smooth start; kinks at t = kT only
    ("rest", np.zeros((6, 3))),        # paper-sim2 as is
    ("rest", W0_SEEDED),               # history jumps at t = 0 (w(0-) = 0 != w0): jump in w' at t = T
], ids=["constvel-seeded-w0", "rest-w0=0", "rest-seeded-w0"])
@pytest.mark.parametrize("backend", BACKENDS)
def test_simulate_matches_reference(history, w0, backend, references):
    """simulate (RKMK4, dt = 0.01; every backend) against the quaternion method-of-steps
    reference, 0-5 s (five delay segments).

    Measured (2-core shared machine, CPU): each case ~0.7-0.9 s for the reference + ~1.4 s
    for simulate with the numpy backend (numba: ms once compiled).
    Both backends give the same differences to the digits shown.
    Measured max differences over the 51 samples (sync_error, R entries, w entries):
    constvel-seeded-w0 1.1e-10, 6.1e-10, 2.0e-9; rest-w0=0 1.0e-10, 3.3e-10, 1.2e-9;
    rest-seeded-w0 1.2e-10, 6.1e-10, 2.0e-9 (all consistent with RKMK4's O(dt^4) error; the same
    R and w maxima as over 0-10 s: the largest differences arise in the first seconds).
    """
    d_sync, d_R, d_w, se = _compare(references, history, w0, backend)
    assert np.all(np.isfinite(se)) and se.max() > 1e-2  # a non-trivial run
    assert d_sync < SYNC_TOL, d_sync
    assert d_R < 1e-6 and d_w < 1e-6, (d_R, d_w)


def test_simulate_converges_at_order_4_to_reference(references):
    """Halving dt must shrink the distance to the reference ~16x (RKMK4 is order 4; the
    reference at rtol 1e-11 agrees with rtol 1e-13 to 5e-12 in R, 2e-11 in w).
    Measured (0-5 s): ratios 16.2 (R) and 16.1 (w); ~1.5 s CPU."""
    sc = preset("paper-sim2")
    t = np.arange(round(T_END / 0.1) + 1) * 0.1
    R_ref, w_ref, _, _ = references("constant-velocity", W0_SEEDED, t)
    err = []
    for dt in (0.01, 0.005):
        tj = simulate(sc.system, sc.R0, W0_SEEDED, history="constant-velocity", dt=dt, t_end=T_END, sample_dt=0.1)
        err.append((float(np.abs(tj.R - R_ref).max()), float(np.abs(tj.w - w_ref).max())))
    rR, rw = err[0][0] / err[1][0], err[0][1] / err[1][1]
    print(f"\nmax errors (R, w): dt=0.01 {err[0][0]:.3e}, {err[0][1]:.3e}; dt=0.005 {err[1][0]:.3e}, "
          f"{err[1][1]:.3e}; ratios R {rR:.2f}, w {rw:.2f}")
    assert 12 < rR < 20 and 12 < rw < 20, (rR, rw)
