"""Accuracy, structure and batching of the delayed RKMK4 simulator."""

import numpy as np
import pytest

from attsync_verify.core import so3
from attsync_verify.core.metrics import max_edge_angle, max_omega, sync_error
from attsync_verify.errors import ConfigError, NotSO3Error, ShapeError, StiffnessWarning
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate

W0 = 0.3 * np.random.default_rng(11).standard_normal((6, 3))


def test_orthogonality_after_80s_paper_sim2(paper_sim2_run):
    sc, tr = paper_sim2_run
    assert tr.status == "ok"
    assert tr.orthogonality_error < 1e-12
    assert np.max(so3.orthogonality_error(tr.R)) < 1e-12


def test_paper_sim2_synchronizes(paper_sim2_run):
    sc, tr = paper_sim2_run
    se = sync_error(tr.R, sc.system.network)
    assert se[0] > 0.5
    assert se[-1] < 1e-3
    # and truly synchronizes (not to antipodal relative attitudes, where sync_error also vanishes)
    assert np.rad2deg(max_edge_angle(tr.R[-1], sc.system.network)) < 0.1


def test_paper_sim1_does_not_synchronize_sustained_oscillation(paper_sim1_run):
    """With K_D = 0 the network neither synchronizes nor blows up: over 40-80 s the relative
    attitudes keep swinging (sync error never below 0.3) and the bodies keep tumbling
    (max |w| reaches above 0.3 rad/s) -- a sustained, bounded oscillation."""
    sc, tr = paper_sim1_run
    assert tr.status == "ok"
    window = tr.t >= 40
    se = sync_error(tr.R, sc.system.network)[window]
    om = max_omega(tr.w)[window]
    assert se.min() > 0.3
    assert om.max() > 0.3
    assert np.all(np.isfinite(om)) and om.max() < 10.0


def _errors(history, w0):
    sc = preset("paper-sim2")
    dts = [0.1, 0.05, 0.025]
    ref = simulate(sc.system, sc.R0, w0, history=history, dt=0.1 / 32, t_end=10.0, sample_dt=0.1)
    errs = []
    for dt in dts:
        tr = simulate(sc.system, sc.R0, w0, history=history, dt=dt, t_end=10.0, sample_dt=0.1)
        errs.append(max(np.abs(tr.R - ref.R).max(), np.abs(tr.w - ref.w).max()))
    return np.array(dts), np.array(errs)


@pytest.mark.parametrize("history", ["rest", "constant-velocity"])
def test_convergence_order_is_four(history):
    """Errors at dt, dt/2, dt/4 against dt/32 on the paper system over 0-10 s (nonzero w(0):
    for the rest history that is the jump case w(0^-) = 0 != w(0))."""
    dts, errs = _errors(history, W0)
    order = np.polyfit(np.log(dts), np.log(errs), 1)[0]
    assert 3.7 <= order <= 4.3, (order, errs)


def test_batch_equals_single_runs():
    sc = preset("paper-sim2")
    rng = np.random.default_rng(3)
    R0 = so3.random_rotations(rng, (3, 6))
    w0 = 0.2 * rng.standard_normal((3, 6, 3))
    systems = [sc.system, sc.system.with_gains(K_D=0.0), sc.system.with_gains(k_v=2.0, P=np.diag([1.0, 2.0, 3.0]))]
    hist = ["rest", "constant-velocity", "rest"]
    batch = simulate(systems, R0, w0, history=hist, dt=0.02, t_end=6.0, sample_dt=0.2)
    assert batch.R.shape == (3, 31, 6, 3, 3) and batch.w.shape == (3, 31, 6, 3)
    for b in range(3):
        single = simulate(systems[b], R0[b], w0[b], history=hist[b], dt=0.02, t_end=6.0, sample_dt=0.2)
        assert single.R.shape == (31, 6, 3, 3)
        for name in ("R", "w", "tau", "R_delayed", "w_delayed", "delay_integral"):
            np.testing.assert_allclose(getattr(batch[b], name), getattr(single, name), rtol=0, atol=1e-13,
                                       err_msg=name)


def test_callable_history_equals_builtin_constant_velocity():
    sc = preset("paper-sim2")

    def hist(s):
        return sc.R0 @ so3.exp(s * W0), W0

    a = simulate(sc.system, sc.R0, W0, history="constant-velocity", dt=0.05, t_end=3.0, sample_dt=0.05)
    b = simulate(sc.system, sc.R0, W0, history=hist, dt=0.05, t_end=3.0, sample_dt=0.05)
    np.testing.assert_allclose(a.R, b.R, atol=1e-14)
    np.testing.assert_allclose(a.w, b.w, atol=1e-14)


def test_delayed_values_and_delay_integral():
    sc = preset("paper-sim2")
    tr = simulate(sc.system, sc.R0, W0, history="constant-velocity", dt=0.05, t_end=3.0, sample_dt=0.05)
    # at t = 0 the window [-T, 0] holds the history: integral T |w0|^2, delayed attitude R0 exp(-T w0)
    np.testing.assert_allclose(tr.delay_integral[0], sc.system.delay * np.sum(W0**2, axis=1), rtol=1e-13)
    np.testing.assert_allclose(tr.R_delayed[0], sc.R0 @ so3.exp(-sc.system.delay * W0), atol=1e-14)
    # for t >= T the delayed values are the stored values T earlier (grid points, exact)
    lag = 20  # T / sample_dt
    np.testing.assert_array_equal(tr.R_delayed[lag:], tr.R[:-lag])
    np.testing.assert_array_equal(tr.w_delayed[lag:], tr.w[:-lag])
    # the integral is a running window: d/dt I = |w(t)|^2 - |w(t-T)|^2 (check by central differences)
    dI = np.gradient(tr.delay_integral, tr.t, axis=0)[lag + 2:-2]
    rhs = (np.sum(tr.w**2, -1) - np.sum(tr.w_delayed**2, -1))[lag + 2:-2]
    np.testing.assert_allclose(dI, rhs, atol=5e-3)


def test_error_estimate_tracks_the_true_error():
    sc = preset("paper-sim2")
    tr = simulate(sc.system, sc.R0, W0, dt=0.1, t_end=10.0, sample_dt=0.1, error_estimate=True)
    ref = simulate(sc.system, sc.R0, W0, dt=0.1 / 16, t_end=10.0, sample_dt=0.1)
    true_w = np.abs(tr.w - ref.w).max()
    est = tr.error_estimate["w"]
    assert 0.5 < est / true_w < 2.0
    true_se = np.abs(sync_error(tr.R, sc.system.network) - sync_error(ref.R, sc.system.network)).max()
    assert 0.3 < tr.error_estimate["sync_error"] / true_se < 3.0


def test_divergence_is_a_status_not_an_exception():
    sc = preset("paper-sim2")
    stiff = sc.system.with_gains(k_v=2000.0)  # RK4 is unstable at dt = 0.1 for this gain
    R0 = np.stack([sc.R0, sc.R0])
    with pytest.warns(StiffnessWarning, match="run 0 .*beyond RK4's stability limit|beyond RK4's stability limit"):
        tr = simulate([stiff, sc.system], R0, np.zeros((2, 6, 3)), dt=0.1, t_end=20.0, sample_dt=0.1)
    assert tr.status.tolist() == ["diverged", "ok"] and tr.diverged.tolist() == [True, False]
    assert tr.step_ratio[0] > 2.785 > 1.0 > tr.step_ratio[1]
    assert 0 < tr.diverged_time[0] < 20 and np.isnan(tr.diverged_time[1])
    after = tr.t > tr.diverged_time[0]
    assert np.all(np.isnan(tr.w[0][after])) and np.all(np.isfinite(tr.w[1]))


def _bad(**kw):
    sc = preset("paper-sim2")
    args = dict(system=sc.system, R0=sc.R0, w0=np.zeros((6, 3)), dt=0.1, t_end=1.0)
    args.update(kw)
    return simulate(args.pop("system"), args.pop("R0"), args.pop("w0"), **args)


@pytest.mark.parametrize("kw, exc, match", [
    pytest.param(dict(dt=0.3), ConfigError, "does not divide the delay", id="dt-not-dividing-T"),
    pytest.param(dict(dt=0.0), ConfigError, "dt must be positive", id="dt-zero"),
    pytest.param(dict(dt=-0.1), ConfigError, "dt must be positive", id="dt-negative"),
    pytest.param(dict(dt=float("nan")), ConfigError, "dt must be finite", id="dt-nan"),
    pytest.param(dict(dt="0.1"), ConfigError, "dt must be a number", id="dt-string"),
    pytest.param(dict(t_end=0.0), ConfigError, "t_end", id="t_end-zero"),
    pytest.param(dict(t_end=1.05), ConfigError, "multiple of dt", id="t_end-not-multiple"),
    pytest.param(dict(sample_dt=0.15), ConfigError, "multiple of dt", id="sample_dt-not-multiple"),
    pytest.param(dict(R0=np.eye(3)), ShapeError, "R0", id="R0-wrong-shape"),
    pytest.param(dict(R0=np.broadcast_to(np.diag([1.0, 1, -1]), (6, 3, 3))), NotSO3Error, "det -1", id="R0-reflection"),
    pytest.param(dict(R0=np.broadcast_to(1.01 * np.eye(3), (6, 3, 3))), NotSO3Error, "not orthogonal",
                 id="R0-not-orthogonal"),
    pytest.param(dict(w0=np.full((6, 3), np.nan)), ShapeError, "non-finite", id="w0-nan"),
    pytest.param(dict(w0=np.zeros((5, 3))), ShapeError, "w0", id="w0-wrong-count"),
    pytest.param(dict(w0=np.zeros((2, 6, 3)), R0=np.stack([np.eye(3)] * 18).reshape(3, 6, 3, 3)), ShapeError,
                 "`w0` to broadcast to shape", id="batch-mismatch"),
    pytest.param(dict(w0=np.zeros((2, 6, 3))), ShapeError, r"`w0` to broadcast to shape \(6, 3\)",
                 id="w0-batch-without-R0-batch"),
    pytest.param(dict(system=[preset("paper-sim2").system] * 2), ShapeError, "does not broadcast to R0's batch",
                 id="systems-batch-without-R0-batch"),
    pytest.param(dict(history=["rest", "rest"]), ShapeError, "does not broadcast", id="history-batch-mismatch"),
    pytest.param(dict(history="frozen"), ConfigError, "unknown history", id="unknown-history"),
    pytest.param(dict(history=lambda _s: (2 * np.eye(3), np.zeros(3))), NotSO3Error, "history", id="history-not-SO3"),
    pytest.param(dict(history=lambda _s: np.eye(3)), ConfigError, "tuple", id="history-bad-return"),
    pytest.param(dict(system="paper"), ConfigError, "System", id="not-a-system"),
])
def test_bad_simulate_calls(kw, exc, match):
    with pytest.raises(exc, match=match):
        _bad(**kw)


def test_stiffness_warning_only_beyond_the_rk4_limit():
    """The warning is issued exactly when dt * fastest_rate exceeds RK4's real-axis limit."""
    import warnings

    from attsync_verify.core.system import RK4_STABILITY_LIMIT, fastest_rate

    sc = preset("paper-sim2")
    rate = fastest_rate(sc.system)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        simulate(sc.system, sc.R0, W0, dt=0.1, t_end=1.0)  # dt * rate ~ 0.87: no warning
    stiff = sc.system.with_gains(P=5.0 + 40.0 * rate)  # raises the damping rate ~ 40-fold
    assert 0.1 * fastest_rate(stiff) > RK4_STABILITY_LIMIT
    with pytest.warns(StiffnessWarning):
        simulate(stiff, sc.R0, W0, dt=0.1, t_end=1.0)


def test_batch_shape_follows_r0_and_everything_broadcasts_to_it():
    """R0 (2, 3, n, 3, 3): w0 (n, 3), one system per column, a history per row; traj[i, j] is that run."""
    sc = preset("paper-sim2")
    rng = np.random.default_rng(4)
    R0 = so3.random_rotations(rng, (2, 3, 6))
    systems = [sc.system, sc.system.with_gains(K_D=0.0), sc.system.with_gains(k_v=2.0)]
    hist = [["rest"], ["constant-velocity"]]
    tr = simulate(systems, R0, W0, history=hist, dt=0.05, t_end=2.0, sample_dt=0.1)
    assert tr.batch_shape == (2, 3) and tr.R.shape == (2, 3, 21, 6, 3, 3) and tr.delay_integral.shape == (2, 3, 21, 6)
    assert tr.diverged.dtype == bool and tr.diverged.shape == (2, 3) and tr.status.shape == (2, 3)
    assert tr.diverged_time.shape == tr.orthogonality_error.shape == tr.step_ratio.shape == (2, 3)
    assert tr.history.tolist() == [["rest"] * 3, ["constant-velocity"] * 3]
    for i in range(2):
        for j in range(3):
            one = simulate(systems[j], R0[i, j], W0, history=hist[i][0], dt=0.05, t_end=2.0, sample_dt=0.1)
            run = tr[i, j]
            assert run.batch_shape == () and run.system is systems[j] and str(run.status) == "ok"
            np.testing.assert_allclose(run.R, one.R, rtol=0, atol=1e-13)
    row = tr[1]
    assert row.batch_shape == (3,) and len(row) == 3 and [r.batch_shape for r in row] == [(), (), ()]
    assert tr[:, 1:].batch_shape == (2, 2)
    with pytest.raises(IndexError):
        tr[0, 0, 0]
    with pytest.raises(TypeError):
        len(tr[0, 0])
    with pytest.raises(ShapeError, match="one System per run"):
        _ = tr.system


def test_single_run_fields_have_one_type():
    sc = preset("paper-sim2")
    tr = simulate(sc.system, sc.R0, W0, dt=0.1, t_end=1.0, error_estimate=True)
    assert tr.batch_shape == () and isinstance(tr.status, np.ndarray) and tr.status.shape == ()
    assert tr.diverged.shape == () and not tr.diverged and np.isnan(tr.diverged_time)
    assert all(v.shape == () for v in tr.error_estimate.values())
    batch = simulate(sc.system, sc.R0[None], W0, dt=0.1, t_end=1.0, error_estimate=True)
    assert batch.batch_shape == (1,) and all(v.shape == (1,) for v in batch.error_estimate.values())
    np.testing.assert_array_equal(batch[0].R, tr.R)


def test_an_empty_batch_is_an_empty_trajectory():
    sc = preset("paper-sim2")
    tr = simulate(sc.system, np.empty((0, 6, 3, 3)), W0, dt=0.1, t_end=1.0)
    assert tr.batch_shape == (0,) and tr.R.shape == (0, 11, 6, 3, 3) and len(tr) == 0
