"""Property suite for the functional claims (issue 4): V, dV/dt (16), (18), (20) and W.

Cases are small (2-5 bodies, horizon 3 T, dt = T/10) so each example costs about 0.1 s.
What is asserted is only what is proved (docs/functional.md): W's monotonicity, the
corrected (18), and (20)/(18) for rest histories. The reader's claim dV/dt <= 0 is false;
``test_dVdt_search`` steers toward the largest dV/dt with ``target()`` and asserts only the
true part of (16) (everything but ``k_P sum X_ij`` is non-positive), and
``test_monotonicity_counterexample_is_found`` asks hypothesis to find a rest-history case with
dV/dt > 0.
"""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, Phase, find, given, settings, target
from hypothesis import strategies as st

from attsync_verify.analysis.functional import axis_profile_history, functional_series
from attsync_verify.core import so3
from attsync_verify.core.system import System
from attsync_verify.sim.simulate import simulate
from attsync_verify.testing.strategies import cyclic_graphs, inertias, trees

# max_examples comes from the profile of properties/conftest.py (dev 10, ci 25, thorough 500)
SETTINGS = dict(derandomize=True, database=None, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
M = 10          # samples per delay
HORIZON = 3     # delays


@st.composite
def cases(draw, histories=("rest0", "rest", "constant-velocity", "axis-profile"), edge: bool | None = None):
    """(system, R0, w0, history) with gains meeting Theorem 1's rule."""
    net = draw(st.one_of(trees(2, 5), cyclic_graphs(3, 5, max_cycles=2)))
    n = net.n
    delay = draw(st.sampled_from([0.5, 1.0]))
    at_edge = draw(st.booleans()) if edge is None else edge
    k_v = draw(st.floats(0.1, 3.0 if at_edge else 10.0))
    k_P = draw(st.floats(5.0 if at_edge else 1.0, 40.0))
    p = draw(st.floats(0.01, 1.0 if at_edge else 8.0))
    extra = 0.0 if at_edge else draw(st.floats(0.0, 1.0))
    H = draw(inertias(scale=(3.0, 40.0)))
    c = delay * k_P * net.degrees.astype(float)
    system = System.build(net, inertia=H, k_v=k_v, k_P=k_P, P=p, K_D=[(1 + extra) * ci * np.eye(3) for ci in c],
                          delay=delay)
    vec = st.lists(st.floats(-1.5, 1.5), min_size=3 * n, max_size=3 * n).map(lambda x: np.reshape(x, (n, 3)))
    R0 = so3.exp(draw(vec))
    kind = draw(st.sampled_from(histories))
    if kind == "rest0":
        return system, R0, np.zeros((n, 3)), "rest", kind
    if kind in ("rest", "constant-velocity"):
        return system, R0, draw(vec), "rest" if kind == "rest" else "constant-velocity", kind
    axes = draw(vec) + np.array([1e-3, 0.0, 0.0])
    alpha = np.array(draw(st.lists(st.floats(-1.0, 1.0), min_size=n, max_size=n)))
    beta = np.array(draw(st.lists(st.floats(-3.0, 3.0), min_size=n, max_size=n)))
    k = draw(st.sampled_from([1, 2]))
    hist = axis_profile_history(R0, axes, alpha, beta, k=k, delay=delay)
    unit = axes / np.linalg.norm(axes, axis=-1, keepdims=True)
    return system, R0, alpha[:, None] * unit, hist, kind


def _series(case, m=M):
    """Dense run; the step also resolves the fastest rate of the loop (explicit RK4 stability)."""
    from attsync_verify.ledger.evidence.functional import RATE_DT, stiffness_rates

    system, R0, w0, hist, _ = case
    lam_d, lam_s = stiffness_rates(system)
    m = max(m, 2 * int(np.ceil(0.5 * system.delay * max(lam_d, lam_s) / RATE_DT)))
    dt = system.delay / m
    traj = simulate(system, R0, w0, history=hist, dt=dt, t_end=HORIZON * system.delay, sample_dt=dt)
    return functional_series(traj, hist)


def _tol(fs):
    """Rounding level of sums of O(scale) terms."""
    return 1e-11 * float(fs.scale)


def _excess(case, quantity):
    """Largest ``q(t) - est(t)`` over the samples, for a quantity claimed <= 0: ``q`` at the
    refined step, ``est = |q(dt) - q(dt/2)| 16/15`` its step-halving error estimate (order 4).
    A true inequality gives excess <= rounding; also returns the refined series."""
    coarse = _series(case)
    fine = _series(case, 2 * coarse.m)
    q1 = np.asarray(quantity(coarse), dtype=float)
    q2 = np.asarray(quantity(fine), dtype=float)[::2]
    est = np.abs(q1 - q2) * 16.0 / 15.0
    return float(np.max(q2 - est)), fine


@settings(**SETTINGS)
@given(cases())
def test_W_is_monotone_for_every_history(case):
    ex, fs = _excess(case, lambda f: f.dWdt)
    target(float(np.max(fs.dWdt) / fs.scale), label="max dW/dt / scale")
    assert ex <= _tol(fs)
    ex, fs = _excess(case, lambda f: f.W_balance)
    assert ex <= _tol(fs)


@settings(**SETTINGS)
@given(cases())
def test_corrected_eq18_for_every_history(case):
    ex, fs = _excess(case, lambda f: np.max(f.eq18_margin - f.eq18_remainder, axis=-1))
    target(float(np.max(fs.eq18_margin - fs.eq18_remainder) / fs.scale), label="corrected (18) excess / scale")
    assert ex <= _tol(fs)


@settings(**SETTINGS)
@given(cases(histories=("rest0", "rest")))
def test_eq18_and_eq20_for_rest_histories(case):
    ex18, fs = _excess(case, lambda f: np.max(f.eq18_margin, axis=-1))
    ex20, _ = _excess(case, lambda f: f.balance)
    exV, _ = _excess(case, lambda f: f.V - f.V[0])
    target(float(np.max(fs.balance) / fs.scale), label="(20) excess / scale")
    assert max(ex18, ex20, exV) <= _tol(fs)


@settings(**SETTINGS)
@given(cases())
def test_dVdt_search(case):
    """Steer toward the largest dV/dt; assert the true part of (16): without k_P sum X_ij it is <= 0."""
    fs = _series(case)
    target(float(np.max(fs.dVdt) / fs.scale), label="max dV/dt / scale")
    assert np.max(fs.dVdt - fs.dV_X) <= _tol(fs)    # a sum of non-positive terms, exactly
    np.testing.assert_allclose(fs.X, fs.X17, atol=1e-12 * float(fs.scale))


@settings(**SETTINGS)
@given(cases())
def test_eq16_residual_converges(case):
    """(16) is an identity: the gap to a 4th-order numerical derivative of V shrinks with the step."""
    from attsync_verify.ledger.checks.functional_cases import fd_residual

    coarse = _series(case, 2 * M)
    fine = _series(case, 2 * coarse.m)
    r1 = np.abs(fd_residual(coarse))
    r2 = np.abs(fd_residual(fine))[::2]
    ok = np.isfinite(r1) & np.isfinite(r2)
    m1, m2 = float(np.max(r1[ok])), float(np.max(r2[ok]))
    tol = 1e-10 * float(coarse.scale) / (coarse.t[1] - coarse.t[0])   # rounding, amplified by 1/h
    target(m2 / (m1 + tol), label="residual ratio dt/2 : dt")
    assert m2 <= m1 / 4 + tol


def test_monotonicity_counterexample_is_found():
    """The reader's claim dV/dt <= 0 fails already with the rest history and w(0) = 0."""
    def increasing(c):
        fs = _series(c)
        return float(np.max(fs.dVdt)) > 1e-3 * float(fs.scale)

    found = find(cases(histories=("rest0",), edge=True), increasing,
                 settings=settings(derandomize=True, database=None, deadline=None, max_examples=200,
                                   phases=[Phase.generate],
                                   suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large]))
    fs = _series(found)
    assert np.max(fs.dVdt) > 0
    ex, _ = _excess(found, lambda f: f.balance)
    assert ex <= _tol(fs)   # while (20) still holds for it
