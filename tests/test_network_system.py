import networkx as nx
import numpy as np
import pytest

from attsync_verify.core.network import PAPER_TREE_EDGES, named_topology, network_from
from attsync_verify.core.system import PAPER_INERTIA, System, meets_theorem1, theorem1_K_D, theorem1_margin
from attsync_verify.errors import ConfigError, GraphError, NotSPDError, ShapeError


def test_paper_tree_is_our_reading_of_fig1():
    net = named_topology("paper-tree")
    assert net.n == 6 and net.is_tree
    assert sorted(map(tuple, net.edge_labels())) == sorted(PAPER_TREE_EDGES)
    np.testing.assert_array_equal(net.degrees, [2, 3, 1, 1, 2, 1])


@pytest.mark.parametrize("spec, n, m, cycles", [
    ("path:4", 4, 3, 0), ("star:5", 5, 4, 0), ("ring:5", 5, 5, 1), ("complete:4", 4, 6, 3),
    ("wheel:6", 6, 10, 5), ("random:8:2", 8, 9, 2), ("random:12:0", 12, 11, 0), ("random:6:3:9", 6, 8, 3),
])
def test_named_topologies(spec, n, m, cycles):
    net = named_topology(spec)
    assert (net.n, net.n_edges, net.cycle_rank) == (n, m, cycles)
    assert nx.is_connected(net.to_networkx())
    assert net.src.size == 2 * m and np.all(net.degrees == np.bincount(net.src, minlength=n))
    # every ordered pair appears once and its reverse too
    pairs = set(zip(net.src.tolist(), net.dst.tolist(), strict=True))
    assert all((j, i) in pairs for i, j in pairs) and len(pairs) == 2 * m


def test_random_topology_is_reproducible_and_seed_dependent():
    a, b = named_topology("random:10:3:1"), named_topology("random:10:3:1")
    np.testing.assert_array_equal(a.edges, b.edges)
    assert any(not np.array_equal(named_topology(f"random:10:3:{s}").edges, a.edges) for s in range(2, 6))


def test_network_from_networkx_and_edge_list_agree():
    g = nx.cycle_graph(5)
    np.testing.assert_array_equal(network_from(g).edges, network_from([(1, 2), (2, 3), (3, 4), (4, 5), (5, 1)]).edges)


def test_neighbour_sum_matches_python_loop():
    net = named_topology("random:7:2")
    x = np.random.default_rng(0).standard_normal((net.src.size, 3))
    expected = np.zeros((net.n, 3))
    for e, (i, _j) in enumerate(zip(net.src, net.dst, strict=True)):
        expected[i] += x[e]
    np.testing.assert_allclose(net.pair_sum(x), expected)


@pytest.mark.parametrize("spec, match", [
    pytest.param([(1, 2), (3, 4)], "disconnected", id="disconnected"),
    pytest.param([(1, 1), (1, 2)], "self-loop", id="self-loop"),
    pytest.param(nx.DiGraph([(0, 1), (1, 2)]), "directed", id="directed"),
    pytest.param([(1, 2), (2, 1)], "duplicate", id="duplicate-edge"),
    pytest.param([(0, 1)], "labels are 1..n", id="zero-label"),
    pytest.param([], "no edges", id="empty"),
    pytest.param("ring:2", "must be >= 3", id="ring-too-small"),
    pytest.param("hexagon:6", "unknown topology", id="unknown-name"),
    pytest.param("random:4:9", "at most 3 independent cycles", id="too-many-cycles"),
    pytest.param("ring:x", "must be an integer", id="non-integer"),
])
def test_bad_graphs(spec, match):
    with pytest.raises(GraphError, match=match):
        network_from(spec)


def _system(**kw):
    base = dict(inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=1.0)
    base.update(kw)
    return System.build(named_topology("paper-tree"), **base)


def test_theorem1_rule_and_margin():
    s = _system()
    np.testing.assert_allclose(s.gains.K_D, theorem1_K_D(s.network, k_P=20.0, delay=1.0))
    np.testing.assert_allclose(s.gains.K_D[1], 60.0 * np.eye(3))
    np.testing.assert_allclose(theorem1_margin(s), 0.0, atol=1e-12)
    assert meets_theorem1(s)
    low = _system(K_D=0.0)
    np.testing.assert_allclose(theorem1_margin(low), -20.0 * s.network.degrees)
    assert not meets_theorem1(low)
    high = _system(K_D=100.0)
    np.testing.assert_allclose(theorem1_margin(high), 100.0 - 20.0 * s.network.degrees)
    assert meets_theorem1(high)


def test_per_body_gain_forms():
    n = 6
    lst = _system(P=[1.0, 2, 3, 4, 5, 6])
    np.testing.assert_allclose(lst.gains.P[5], 6 * np.eye(3))
    m = np.diag([1.0, 2.0, 3.0])
    assert np.allclose(_system(P=m).gains.P, np.broadcast_to(m, (n, 3, 3)))
    assert _system(K_D=np.zeros((n, 3, 3))).gains.K_D.shape == (n, 3, 3)


@pytest.mark.parametrize("kw, exc, match", [
    pytest.param(dict(inertia=-PAPER_INERTIA), NotSPDError, "inertia.*not positive definite", id="inertia-not-spd"),
    pytest.param(dict(inertia=[[1, 2, 0], [0, 1, 0], [0, 0, 1]]), NotSPDError, "not symmetric", id="inertia-asym"),
    pytest.param(dict(P=0.0), NotSPDError, "P.*not positive definite", id="P-zero"),
    pytest.param(dict(K_D=-1.0), NotSPDError, "K_D.*semidefinite", id="KD-negative"),
    pytest.param(dict(K_D="theorem2"), ConfigError, "theorem1", id="KD-bad-string"),
    pytest.param(dict(delay=0.0), ConfigError, "delay", id="delay-zero"),
    pytest.param(dict(delay=float("nan")), ConfigError, "delay", id="delay-nan"),
    pytest.param(dict(k_v=-1.0), ConfigError, "k_v", id="kv-negative"),
    pytest.param(dict(k_P=float("inf")), ConfigError, "k_P", id="kP-inf"),
    pytest.param(dict(P=np.ones((4, 3, 3))), ShapeError, "shape", id="P-wrong-count"),
    pytest.param(dict(P=[[np.nan, 0, 0], [0, 1, 0], [0, 0, 1]]), ShapeError, "NaN", id="P-nan"),
])
def test_bad_system(kw, exc, match):
    with pytest.raises(exc, match=match):
        _system(**kw)


def test_sum_by_source_is_the_networks_pair_sum_and_takes_any_pairs():
    from attsync_verify.core.network import sum_by_source

    net = named_topology("ring:9")
    x = np.random.default_rng(1).standard_normal((2, net.src.size, 3))
    np.testing.assert_array_equal(sum_by_source(x, net.src, net.n), net.pair_sum(x))
    # one direction of each edge (unsorted sources): the reference is a plain scatter-add
    src = net.edges[::-1, 1]
    y = x[:, :src.size]
    ref = np.zeros((2, net.n, 3))
    np.add.at(ref, (slice(None), src), y)
    np.testing.assert_allclose(sum_by_source(y, src, net.n), ref, rtol=0, atol=1e-15)
    with pytest.raises(ShapeError):
        sum_by_source(y, src[:-1], net.n)
    with pytest.raises(ShapeError):
        sum_by_source(y, src + net.n, net.n)
