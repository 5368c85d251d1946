"""Scale (issue 15): structures in O(n + |E|), threads that never change a bit, the all-pairs
margin without an (n, n) matrix, and the deduplicated pieces (issue 11) against their originals.

Speed and memory targets are printed by benchmarks/bench_scale.py, not asserted here.
"""

import numpy as np
import pytest

from attsync_verify.analysis import margins as M
from attsync_verify.analysis import theorem2 as T2
from attsync_verify.core import so3
from attsync_verify.core.control import ControlParams
from attsync_verify.core.network import named_topology, random_connected
from attsync_verify.core.system import PAPER_INERTIA, RK4_STABILITY_LIMIT, System
from attsync_verify.search.space import STEP_SAFETY, SearchConfig, plan_batches, sample_group, sample_spec
from attsync_verify.sim.simulate import numba_available, simulate

needs_numba = pytest.mark.skipif(not numba_available(), reason="the threaded compiled loop needs numba")
FIELDS = ("R", "w", "tau", "R_delayed", "w_delayed", "delay_integral", "orthogonality_error", "diverged",
          "diverged_time")


def _system(spec, *, delay=1.0, **kw):
    gains = dict(inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=delay)
    gains.update(kw)
    return System.build(named_topology(spec), **gains)


def _assert_identical(a, b):
    for key in FIELDS:
        np.testing.assert_array_equal(getattr(a, key), getattr(b, key), err_msg=key)


# ---------------------------------------------------------------- one large run on several threads
@pytest.fixture
def small_body_blocks(monkeypatch):
    """Split runs into body blocks from 8 bodies on (512 in production), so that the threaded
    schedule is exercised on small, fast networks."""
    from attsync_verify.sim import kernel

    monkeypatch.setattr(kernel, "BODY_PARALLEL_MIN", 8)
    return kernel


@needs_numba
@pytest.mark.parametrize("delay, dt", [(0.05, 0.05), (0.1, 0.05), (0.3, 0.1), (1.0, 0.05)],
                         ids=["T/dt=1", "T/dt=2", "T/dt=3", "T/dt=20"])
@pytest.mark.usefixtures("small_body_blocks")
def test_body_blocks_on_threads_are_bitwise_the_one_thread_run(delay, dt):
    system = _system("random:40:12:3", delay=delay)
    rng = np.random.default_rng(1)
    R0 = so3.random_rotations(rng, (40,))
    w0 = 0.3 * rng.standard_normal((40, 3))
    kw = dict(history="constant-velocity", dt=dt, t_end=3.0, sample_dt=dt, backend="numba")
    one = simulate(system, R0, w0, threads=1, **kw)
    for threads in (2, 3):
        _assert_identical(one, simulate(system, R0, w0, threads=threads, **kw))
    seen = []
    _assert_identical(one, simulate(system, R0, w0, threads=2, progress=seen.append, **kw))
    assert seen[-1] == 1.0 and all(x <= y for x, y in zip(seen, seen[1:], strict=False))


@needs_numba
@pytest.mark.filterwarnings("ignore::attsync_verify.errors.StiffnessWarning")  # divergence on purpose
@pytest.mark.usefixtures("small_body_blocks")
def test_body_blocks_stop_at_the_same_divergence():
    system = _system("ring:30", k_v=3000.0)
    R0 = so3.random_rotations(np.random.default_rng(2), (30,))
    kw = dict(dt=0.1, t_end=6.0, sample_dt=0.1, backend="numba")
    one = simulate(system, R0, np.zeros((30, 3)), threads=1, **kw)
    assert bool(one.diverged)
    _assert_identical(one, simulate(system, R0, np.zeros((30, 3)), threads=2, **kw))


@needs_numba
def test_a_too_long_chunk_is_caught(small_body_blocks, monkeypatch):
    """Mutant: chunks of T/dt steps read midpoint slots written inside the chunk (their neighbour
    sums are only taken at the next chunk), so the threaded run must differ from the serial one."""
    system = _system("random:40:12:3", delay=0.5)
    R0 = so3.random_rotations(np.random.default_rng(3), (40,))
    kw = dict(dt=0.05, t_end=2.0, sample_dt=0.05, backend="numba")
    one = simulate(system, R0, np.zeros((40, 3)), threads=1, **kw)
    monkeypatch.setattr(small_body_blocks, "chunk_steps", lambda m: m)
    bad = simulate(system, R0, np.zeros((40, 3)), threads=2, **kw)
    assert not np.array_equal(one.R, bad.R)


@needs_numba
def test_a_run_large_enough_for_blocks_in_production_is_identical():
    from attsync_verify.sim.kernel import BODY_PARALLEL_MIN

    n = BODY_PARALLEL_MIN + 88
    system = _system(f"ring:{n}")
    R0 = so3.random_rotations(np.random.default_rng(4), (n,))
    kw = dict(dt=0.05, t_end=1.0, sample_dt=0.05, backend="numba")
    _assert_identical(simulate(system, R0, np.zeros((n, 3)), threads=1, **kw),
                      simulate(system, R0, np.zeros((n, 3)), threads=2, **kw))


# ---------------------------------------------------------------- O(n + |E|) structures
def test_network_and_control_parameters_hold_nothing_quadratic():
    n = 20000
    net = named_topology(f"ring:{n}")
    arrays = [v for v in vars(net).values() if isinstance(v, np.ndarray)]
    assert sum(a.size for a in arrays) <= 10 * (n + net.n_edges)
    params = ControlParams.from_systems([_system(f"ring:{n}")] * 3)
    assert params.KDP.shape == (1, n, 3, 3) and params.which.tolist() == [0, 0, 0]  # shared, not copied


def test_random_graphs_match_the_quadratic_reference_and_scale():
    import networkx as nx

    def reference(n, cycles, seed):  # the former O(n^2) construction
        rng = np.random.default_rng(seed)
        if n == 2:
            tree = [(0, 1)]
        else:
            tree = [tuple(sorted(e)) for e in nx.from_prufer_sequence(rng.integers(0, n, size=n - 2).tolist()).edges()]
        present = set(tree)
        missing = [(a, b) for a in range(n) for b in range(a + 1, n) if (a, b) not in present]
        pick = rng.choice(len(missing), size=cycles, replace=False) if cycles else []
        return sorted(tree + [missing[int(k)] for k in pick])

    for n, c, seed in [(2, 0, 0), (5, 6, 1), (8, 2, 0), (12, 3, 5), (30, 40, 2), (60, 1000, 7), (200, 10, 3)]:
        assert random_connected(n, c, seed) == reference(n, c, seed), (n, c, seed)
    big = named_topology("random:20000:1000:1")  # the reference would list 2e8 missing pairs
    assert big.n_edges == 20000 - 1 + 1000


def test_pair_sum_adds_each_nodes_terms_in_order():
    """The one neighbour sum adds terms one after the other in dst order, from 0 (as the kernel)."""
    rng = np.random.default_rng(0)
    for spec in ("star:40", "wheel:17", "complete:9", "random:50:40:2"):
        net = named_topology(spec)
        x = rng.standard_normal((3, net.src.size, 3))
        want = np.zeros((3, net.n, 3))
        for e in range(net.src.size):
            want[:, net.src[e]] = want[:, net.src[e]] + x[:, e]
        np.testing.assert_array_equal(net.pair_sum(x, axis=1), want)
        y = rng.standard_normal((net.n, 3, 3))
        np.testing.assert_array_equal(net.neighbour_sum(y, axis=-3), net.pair_sum(y[net.dst], axis=-3))


# ---------------------------------------------------------------- the all-pairs margin
def _dense(R):
    """The former dense reduction: min over i < l of pair_margins, first sample, first pair."""
    Mm = T2.pair_margins(R)
    n = Mm.shape[-1]
    iu = np.triu_indices(n, k=1)
    Mp = Mm[:, iu[0], iu[1]]
    per_t = Mp.min(axis=-1)
    ks = int(np.argmin(per_t))
    kp = int(np.argmin(Mp[ks]))
    return float(per_t[ks]), (int(iu[0][kp]), int(iu[1][kp])), ks, per_t


def _configurations(rng, n, S=6):
    c = so3.random_rotations(rng)
    axis = np.array([0.6, 0.0, 0.8])
    twisted = c @ so3.exp(np.outer(2 * np.pi * np.arange(n) / n, axis))
    shrink = np.geomspace(1.5, 1e-3, S)[:, None, None] * rng.uniform(-1, 1, (1, n, 3))
    return {"haar": so3.random_rotations(rng, (S, n)),
            "cone": c @ so3.exp(0.6 * rng.uniform(-1, 1, (S, n, 3))),
            "near-sync": c @ so3.exp(1e-9 * rng.uniform(-1, 1, (S, n, 3))),
            "twisted (exact ties)": np.broadcast_to(twisted, (S, n, 3, 3)).copy(),
            "converging": c @ so3.exp(shrink)}


@pytest.mark.parametrize("n", [2, 7, 60, 65, 300])
def test_assumption_minima_equal_the_dense_matrix_bit_for_bit(n):
    rng = np.random.default_rng(n)
    for name, R in _configurations(rng, n).items():
        value, pair, ks, per_t = _dense(R)
        got = M.assumption_minima(R)
        assert (got["min_margin"], got["worst_pair"], got["worst_sample"]) == (value, pair, ks), name
        assert got["margin_final"] == per_t[-1] and got["fails"].tolist() == (per_t <= 0).tolist(), name


def test_the_numpy_exact_pass_equals_the_compiled_one(monkeypatch):
    rng = np.random.default_rng(5)
    configs = _configurations(rng, 80)
    compiled = {k: M.assumption_minima(R) for k, R in configs.items()}
    monkeypatch.setattr(M, "_compiled_scan", lambda: None)
    for name, R in configs.items():
        chunked = M.assumption_minima(R)
        for key in ("min_margin", "worst_pair", "worst_sample", "margin_final"):
            assert chunked[key] == compiled[name][key], (name, key)


def test_candidate_overflow_falls_back_to_chunks(monkeypatch):
    monkeypatch.setattr(M, "CAPACITY", 4)  # identical bodies: every pair is a candidate
    R = np.broadcast_to(so3.random_rotations(np.random.default_rng(6)), (3, 70, 3, 3)).copy()
    got = M.assumption_minima(R)
    assert (got["min_margin"], got["worst_pair"]) == _dense(R)[:2]


def test_report_of_a_diverged_run_stops_at_the_first_nan():
    R = so3.random_rotations(np.random.default_rng(7), (8, 10))
    R[5:] = np.nan
    rep = T2.assumption_report(np.arange(8.0), R)
    value, pair, ks, _ = _dense(R[:5])
    assert rep["samples"] == 5 and rep["min_margin"] == value and rep["worst_pair"] == [pair[0] + 1, pair[1] + 1]


def test_small_networks_take_every_pair_and_large_ones_the_bounds(monkeypatch):
    R = so3.random_rotations(np.random.default_rng(10), (5, 66))
    want = M.assumption_minima(R)
    monkeypatch.setattr(M, "DENSE_MAX", 100)  # the all-pairs path on the same data
    got = M.assumption_minima(R)
    for key in ("min_margin", "worst_pair", "worst_sample", "margin_final"):
        assert got[key] == want[key], key
    assert got["fails"].tolist() == want["fails"].tolist()


def test_mutant_that_skips_the_exact_pass_is_caught(monkeypatch):
    """Mutant: the per-sample minimum taken over the reference pairs only (the O(n) upper bound)."""
    R = so3.random_rotations(np.random.default_rng(8), (4, 80))
    want = _dense(R)[:2]
    monkeypatch.setattr(M, "sample_min_margin", lambda _F, *, best, best_pair, **_kw: (best, best_pair))
    got = M.assumption_minima(R)
    assert (got["min_margin"], got["worst_pair"]) != want


# ---------------------------------------------------------------- one implementation each (issue 11)
def test_plan_batches_and_sample_spec_agree_on_every_sample_group():
    cfg = SearchConfig(graphs=("ring:5", "wheel:6", "paper-tree"), samples=90, delays=(0.5, 1.0, 2.0), batch_size=7)
    groups = {}
    for batch in plan_batches(cfg):
        keys = {sample_group(cfg, k) for k in batch}
        assert len(keys) == 1
        for k in batch:
            spec = sample_spec(cfg, k)
            assert (spec["graph"], spec["delay"]) == sample_group(cfg, k)
        groups.setdefault(keys.pop(), []).extend(batch)
    assert sorted(k for g in groups.values() for k in g) == list(range(90))


def test_the_search_step_margin_is_a_factor_of_the_one_stability_limit():
    assert STEP_SAFETY * RK4_STABILITY_LIMIT == 2.0 and 0 < STEP_SAFETY < 1


def test_one_step_machinery_drives_the_kinematics_and_the_simulator():
    """integrate_kinematics and the numpy loop share rkmk4_step; for w prescribed constant both
    reproduce the exact rotation R0 exp(t S(w))."""
    from attsync_verify.analysis.lemmas import integrate_kinematics
    from attsync_verify.sim.rkmk4 import rkmk4_step

    w = np.array([0.3, -0.2, 0.5])
    R0 = so3.random_rotations(np.random.default_rng(9))
    R = integrate_kinematics(R0, lambda _t: w, 2.0, 20)
    np.testing.assert_allclose(R[-1], R0 @ so3.exp(2.0 * w), atol=1e-14)
    np.testing.assert_array_equal(R[1], rkmk4_step(R0, 0.1, lambda _s, _u: w))


@pytest.mark.parametrize("value, name, match", [
    pytest.param("1", "dt", "dt must be a number", id="string"),
    pytest.param(True, "dt", "dt must be a number", id="bool"),
    pytest.param(float("nan"), "[delay] T", r"\[delay\] T must be finite", id="nan"),
    pytest.param(-2, "`k_v`", "`k_v` must be positive, got -2", id="negative"),
    pytest.param(0.0, "t_end", "t_end must be positive", id="zero"),
])
def test_one_positive_number_validator(value, name, match):
    from attsync_verify.core.validation import positive_number
    from attsync_verify.errors import ConfigError

    with pytest.raises(ConfigError, match=match):
        positive_number(value, name)
    assert positive_number(np.float32(0.25), name) == 0.25


@needs_numba
def test_the_locality_order_changes_no_bit(monkeypatch):
    """Bodies stored in reverse Cuthill-McKee order (from REORDER_MIN bodies on) give the results
    of the given order, bit for bit, in the given order."""
    from attsync_verify.sim import kernel, ordering

    system = _system("random:60:20:2", delay=0.2)
    rng = np.random.default_rng(11)
    R0 = so3.random_rotations(rng, (2, 60))
    w0 = 0.3 * rng.standard_normal((2, 60, 3))
    kw = dict(history=["rest", "constant-velocity"], dt=0.05, t_end=2.0, sample_dt=0.05, backend="numba")
    plain = simulate(system, R0, w0, **kw)
    monkeypatch.setattr(ordering, "REORDER_MIN", 8)
    order = ordering.locality_order(system.network)[0]
    assert not np.array_equal(order, np.arange(60))  # a real permutation
    _assert_identical(plain, simulate(system, R0, w0, **kw))
    monkeypatch.setattr(kernel, "BODY_PARALLEL_MIN", 8)  # reordered bodies split among threads
    one = dict(kw, history="constant-velocity")
    _assert_identical(plain[1], simulate(system, R0[1], w0[1], threads=2, **one))
