"""The compiled time loop (attsync_verify.sim.kernel, numba) against the pure-numpy loop.

Both implement the same algorithm step for step; they may differ only by rounding. Every
output of the Trajectory is compared at 1e-12 absolute (NaN positions must coincide), plus
status and diverged_time exactly.
"""

import sys

import numpy as np
import pytest

from attsync_verify.core import so3
from attsync_verify.core.network import named_topology
from attsync_verify.core.system import PAPER_INERTIA, System
from attsync_verify.errors import ConfigError
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import numba_available, simulate

needs_numba = pytest.mark.skipif(not numba_available(), reason="numba is not importable: the compiled path "
                                 "cannot be built here; the pure-numpy path is what runs (tests/test_simulate.py)")

ATOL = 1e-12
FIELDS = ("R", "w", "tau", "R_delayed", "w_delayed", "delay_integral", "orthogonality_error")
W0 = 0.3 * np.random.default_rng(11).standard_normal((6, 3))


def _both(*args, **kw):
    fast = simulate(*args, backend="numba", **kw)
    slow = simulate(*args, backend="numpy", **kw)
    return fast, slow


def _assert_agree(fast, slow, atol=ATOL, rtol=0.0):
    np.testing.assert_array_equal(fast.t, slow.t)
    np.testing.assert_array_equal(fast.status, slow.status)
    np.testing.assert_array_equal(fast.diverged_time, slow.diverged_time)
    for name in FIELDS:
        a, b = np.asarray(getattr(fast, name)), np.asarray(getattr(slow, name))
        assert a.shape == b.shape, name
        np.testing.assert_array_equal(np.isnan(a), np.isnan(b), err_msg=f"{name}: NaN pattern")
        np.testing.assert_allclose(a, b, rtol=rtol, atol=atol, equal_nan=True, err_msg=name)
    if slow.error_estimate is not None:
        for key, val in slow.error_estimate.items():
            np.testing.assert_allclose(fast.error_estimate[key], val, rtol=0, atol=atol, err_msg=key)


@needs_numba
def test_paper_sim2_5s_agrees():
    sc = preset("paper-sim2")
    # five delays of the paper's run at its step: the same fields as over 10 s, at half the numpy cost
    _assert_agree(*_both(sc.system, sc.R0, sc.w0, history=sc.history, dt=0.01, t_end=5.0, sample_dt=0.1))


@needs_numba
@pytest.mark.parametrize("history, w0", [
    pytest.param("rest", np.zeros((6, 3)), id="rest"),
    pytest.param("constant-velocity", W0, id="constant-velocity"),
    pytest.param("rest", W0, id="jump-rest-history-nonzero-w0"),
])
def test_histories_agree(history, w0):
    sc = preset("paper-sim2")
    _assert_agree(*_both(sc.system, sc.R0, w0, history=history, dt=0.05, t_end=6.0, sample_dt=0.05))


@needs_numba
def test_callable_history_agrees():
    sc = preset("paper-sim2")
    axis = np.array([0.2, -0.1, 0.3])

    def hist(s):  # a history that neither rests nor ends at the initial condition (a jump at 0)
        return sc.R0 @ so3.exp(np.sin(s) * axis), np.broadcast_to(np.cos(s) * axis, (6, 3))

    _assert_agree(*_both(sc.system, sc.R0, W0, history=hist, dt=0.05, t_end=6.0, sample_dt=0.05))


@needs_numba
def test_error_estimate_agrees():
    sc = preset("paper-sim2")
    _assert_agree(*_both(sc.system, sc.R0, W0, dt=0.1, t_end=4.0, sample_dt=0.1, error_estimate=True))


@needs_numba
def test_batch_with_different_gains_and_histories_agrees():
    sc = preset("paper-sim2")
    rng = np.random.default_rng(3)
    R0 = so3.random_rotations(rng, (4, 6))
    w0 = 0.2 * rng.standard_normal((4, 6, 3))
    systems = [sc.system, sc.system.with_gains(K_D=0.0), sc.system.with_gains(k_v=2.0, P=np.diag([1.0, 2.0, 3.0])),
               sc.system.with_gains(k_P=3.0, K_D=np.diag([0.5, 1.0, 4.0]))]
    hist = ["rest", "constant-velocity", "rest", "constant-velocity"]
    fast, slow = _both(systems, R0, w0, history=hist, dt=0.02, t_end=6.0, sample_dt=0.2)
    _assert_agree(fast, slow)
    assert fast.R.shape == (4, 31, 6, 3, 3)


@needs_numba
@pytest.mark.filterwarnings("ignore::attsync_verify.errors.StiffnessWarning")  # divergence on purpose
def test_diverging_run_agrees_and_freezes():
    sc = preset("paper-sim2")
    stiff = sc.system.with_gains(k_v=2000.0)  # RK4 is unstable at dt = 0.1 for this gain
    R0 = np.stack([sc.R0, sc.R0, sc.R0])
    fast, slow = _both([stiff, sc.system, stiff.with_gains(k_v=500.0)], R0, np.zeros((3, 6, 3)), dt=0.1,
                       t_end=20.0, sample_dt=0.1)
    # before it diverges a run's torques reach ~1e5: there the agreement is relative (~1e-15)
    _assert_agree(fast, slow, rtol=1e-12)
    assert fast.status[0] == "diverged" and fast.status[1] == "ok"
    assert 0 < fast.diverged_time[0] < 20


@needs_numba
@pytest.mark.parametrize("spec", ["ring:7", "random:12:3:5", "complete:5"])
def test_other_graphs_agree(spec):
    net = named_topology(spec)
    rng = np.random.default_rng(7)
    system = System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=0.5)
    R0 = so3.random_rotations(rng, (2, net.n))
    w0 = 0.3 * rng.standard_normal((2, net.n, 3))
    _assert_agree(*_both(system, R0, w0, history=["rest", "constant-velocity"], dt=0.05, t_end=5.0,
                         sample_dt=0.1))


@needs_numba
@pytest.mark.parametrize("dt", [0.1, 0.05], ids=["m=1", "m=2"])
def test_step_equal_to_the_delay_agrees(dt):
    """m = T/dt = 1: the Hermite midpoint of interval k-1 is the delayed value of stages 2, 3 of step k."""
    sc = preset("paper-sim2")
    system = sc.system.with_gains(delay=0.1, K_D="theorem1")
    _assert_agree(*_both(system, sc.R0, W0, history="constant-velocity", dt=dt, t_end=4.0, sample_dt=0.1))


@needs_numba
def test_large_random_graph_uses_sparse_numpy_path_and_agrees():
    net = named_topology("random:40:10:1")  # n > 32: the numpy path takes its scipy.sparse branch
    system = System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=0.2)
    R0 = so3.random_rotations(np.random.default_rng(2), (net.n,))
    _assert_agree(*_both(system, R0, np.zeros((net.n, 3)), dt=0.05, t_end=2.0, sample_dt=0.1))


@needs_numba
@pytest.mark.parametrize("threads", [1, 2, 3])
def test_batch_threads_give_identical_results(threads):
    """Runs of a batch shared among threads (one run per thread at a time): bitwise the one-thread result."""
    sc = preset("paper-sim2")
    rng = np.random.default_rng(5)
    R0 = so3.random_rotations(rng, (3, 6))
    w0 = 0.2 * rng.standard_normal((3, 6, 3))
    kw = dict(history=["rest", "constant-velocity", "rest"], dt=0.05, t_end=3.0, sample_dt=0.1, backend="numba")
    one = simulate(sc.system, R0, w0, threads=1, **kw)
    many = simulate(sc.system, R0, w0, threads=threads, **kw)
    for key in FIELDS + ("diverged", "diverged_time"):
        np.testing.assert_array_equal(getattr(one, key), getattr(many, key), err_msg=key)


@needs_numba
def test_progress_is_reported_and_does_not_change_results():
    sc = preset("paper-sim2")
    seen = []
    a = simulate(sc.system, sc.R0, W0, dt=0.05, t_end=5.0, backend="numba", progress=seen.append)
    b = simulate(sc.system, sc.R0, W0, dt=0.05, t_end=5.0, backend="numba")
    assert len(seen) >= 50 and seen[-1] == 1.0 and all(x <= y for x, y in zip(seen, seen[1:], strict=False))
    np.testing.assert_array_equal(a.R, b.R)


@needs_numba
@pytest.mark.filterwarnings("ignore::attsync_verify.errors.StiffnessWarning")  # divergence on purpose
def test_progress_path_with_a_diverging_batch_agrees_with_numpy():
    """With progress reports the fast path keeps batch-sized state between chunks of steps
    (otherwise one call per run with per-thread buffers): both must match the numpy loop."""
    sc = preset("paper-sim2")
    systems = [sc.system.with_gains(k_v=2000.0), sc.system, sc.system.with_gains(k_v=500.0)]
    R0 = so3.random_rotations(np.random.default_rng(9), (3, 6))
    kw = dict(dt=0.1, t_end=20.0, sample_dt=0.1, history="constant-velocity")
    w0 = np.stack([W0] * 3)
    seen = []
    fast = simulate(systems, R0, w0, backend="numba", progress=seen.append, **kw)
    _assert_agree(fast, simulate(systems, R0, w0, backend="numpy", **kw), rtol=1e-12)
    assert fast.status[0] == "diverged" and seen[-1] == 1.0


@needs_numba
def test_so3_kernels_match_so3_near_0_and_pi():
    from attsync_verify.sim import scalar_ops as ops

    rng = np.random.default_rng(0)
    axes = rng.standard_normal((400, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.concatenate([np.geomspace(1e-12, 0.2, 100), rng.uniform(0, np.pi, 100),
                             np.pi - np.geomspace(1e-12, 1e-2, 100), np.full(100, np.pi)])
    v = axes * angles[:, None]
    A = so3.random_rotations(rng, (400,))
    out = np.empty((400, 3, 3))
    for i in range(400):
        ops.right_exp_from(A, i, v[i, 0], v[i, 1], v[i, 2], out, i)
    np.testing.assert_allclose(out, A @ so3.exp(v), rtol=0, atol=4e-16 * 4)
    Rt = A @ so3.exp(v)
    lv = np.empty(3)
    got = np.empty((400, 3))
    for i in range(400):
        ops.log_rel(A, Rt, i, lv)
        got[i] = lv
    want = so3.log(np.swapaxes(A, -1, -2) @ Rt)
    # at exactly pi, v and -v are the same rotation: compare the rotations there
    np.testing.assert_allclose(so3.exp(got), so3.exp(want), rtol=0, atol=1e-14)
    np.testing.assert_allclose(got[:300], want[:300], rtol=0, atol=1e-9)


def test_backend_is_validated_before_work():
    sc = preset("paper-sim2")
    with pytest.raises(ConfigError, match="backend must be one of"):
        simulate(sc.system, sc.R0, sc.w0, dt=0.1, t_end=1.0, backend="fortran")


def test_without_numba_auto_falls_back_and_numba_is_an_error(monkeypatch):
    monkeypatch.setitem(sys.modules, "numba", None)  # `import numba` now raises ImportError
    monkeypatch.delitem(sys.modules, "attsync_verify.sim.kernel", raising=False)
    import attsync_verify.sim

    monkeypatch.delattr(attsync_verify.sim, "kernel", raising=False)
    sc = preset("paper-sim2")
    assert not numba_available()
    with pytest.raises(ConfigError, match="needs numba"):
        simulate(sc.system, sc.R0, sc.w0, dt=0.1, t_end=1.0, backend="numba")
    auto = simulate(sc.system, sc.R0, W0, dt=0.1, t_end=2.0, backend="auto")
    ref = simulate(sc.system, sc.R0, W0, dt=0.1, t_end=2.0, backend="numpy")
    np.testing.assert_array_equal(auto.R, ref.R)


def _batch_last_attitude(_=None):
    sc = preset("paper-sim2")
    tr = simulate(sc.system, np.stack([sc.R0] * 3), np.stack([W0] * 3), dt=0.05, t_end=2.0, backend="numba")
    return tr.R[:, -1]


@needs_numba
@pytest.mark.skipif(sys.platform != "linux", reason="fork start method: Linux only")
def test_batched_fast_path_is_fork_safe():
    """A child forked after a threaded batch must still simulate (numba's OpenMP layer would
    kill it: 'fork() called from a process already using GNU OpenMP')."""
    import multiprocessing

    parent = _batch_last_attitude()
    with multiprocessing.get_context("fork").Pool(1) as pool:
        child = pool.apply_async(_batch_last_attitude).get(timeout=120)
    np.testing.assert_array_equal(child, parent)


@needs_numba
def test_concurrent_callers_from_threads():
    from concurrent.futures import ThreadPoolExecutor

    want = _batch_last_attitude()
    with ThreadPoolExecutor(3) as ex:
        got = list(ex.map(_batch_last_attitude, range(3)))
    for g in got:
        np.testing.assert_array_equal(g, want)
