"""The model identities (3), (4), the trace identities, and the proof steps (15), (17),
(24)-(28), property-based, on constructively built connected graphs (trees, cyclic, named)."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, strategies as st, target

from attsync_verify.analysis import lemmas as L
from attsync_verify.core import so3
from attsync_verify.testing import strategies as S
from attsync_verify.core.network import named_topology

TOL = 64 * L.EPS


@given(S.rotations(), S.rotations(), S.vectors(), S.vectors())
def test_eq3(R_i, R_j, w_i, w_j):
    assert L.eq3_residual(R_i, R_j, w_i, w_j) <= TOL * (1 + np.abs(w_i).sum() + np.abs(w_j).sum())


@given(S.unit_vectors(), st.floats(0, np.pi))
@example(np.array([0.0, 0.0, 1.0]), np.pi)
def test_eq4(n, theta):
    assert L.eq4_residual(n, theta) <= TOL


@given(S.rotations(), S.vectors())
def test_trace_kinetic(R, w):
    assert abs(L.trace_kinetic_residual(R, w)) <= TOL * (1 + w @ w)


@given(st.lists(st.floats(-3, 3), min_size=9, max_size=9), S.vectors())
def test_trace_hat_any_matrix(a, w):
    A = np.reshape(a, (3, 3))
    assert abs(L.trace_hat_residual(A, w)) <= TOL * (1 + np.abs(A).sum() * np.abs(w).sum())


@given(S.network_configurations())
def test_eq15_undirected_sum(cfg):
    net, R, w = cfg
    lhs, rhs = L.eq15_sides(R, w, L.ordered_pairs(net))
    assert abs(lhs - rhs) <= TOL * (1 + 2 * len(net.src) * np.abs(w).max())


@given(S.rotations(), S.rotations(), S.rotations(), S.vectors())
def test_eq17(R_i, R_j, R_d, w):
    lhs, rhs = L.eq17_sides(R_i, R_j, R_d, w)
    assert abs(lhs - rhs) <= TOL * (1 + 4 * np.abs(w).sum())


@given(S.trees(), st.data())
def test_eq24_on_trees_sums_bound_every_edge(tree, data):
    R = data.draw(S.rotation_batches(tree.n))
    pairs = L.ordered_pairs(tree)
    e = pairs[0] < pairs[1]
    x = np.linalg.norm(so3.skew_vee(R[pairs[1][e]].swapaxes(-1, -2) @ R[pairs[0][e]]))
    s = np.linalg.norm(L.node_sums(R, pairs, tree.n))
    smin = np.linalg.svd(L.incidence(tree), compute_uv=False)[-1]
    assert x <= s / smin + TOL * (1 + 3 * len(pairs[0]))


@given(S.trees(), st.data())
def test_antipodal_trees_are_equilibria_of_eq24(tree, data):
    flips = data.draw(st.lists(st.booleans(), min_size=tree.n_edges, max_size=tree.n_edges))
    axes = data.draw(st.lists(S.unit_vectors(), min_size=tree.n_edges, max_size=tree.n_edges))
    R = L.antipodal_tree_equilibrium(tree, data.draw(S.rotations()), flips, axes)
    assert L.eq24_residual(R, L.ordered_pairs(tree), tree.n) <= TOL * 10


@given(st.integers(3, 9), st.integers(0, 8), S.rotations())
def test_twisted_rings_are_equilibria_of_eq24(n, q, R0):
    R = L.twisted_ring(n, q, R0)
    assert L.eq24_residual(R, L.ordered_pairs(named_topology(f"ring:{n}")), n) <= TOL * 10


@given(S.network_configurations())
def test_eq25_summed_chain(cfg):
    net, R, _ = cfg
    p = L.eq25_parts(R, L.ordered_pairs(net))
    assert abs(p["lhs"] - p["middle"]) <= TOL * p["scale"]
    assert abs(p["lhs"] - p["final"]) <= TOL * p["scale"]
    assert np.max(np.abs(p["term_lhs"] - p["term_final_corrected"])) <= TOL * 8


@given(S.network_configurations())
def test_eq26_undirected(cfg):
    net, R, _ = cfg
    lhs, rhs, scale = L.eq26_sides(R, L.ordered_pairs(net))
    assert abs(lhs - rhs) <= TOL * scale


@given(S.network_configurations())
def test_eq27_reading_a_equals_lhs_of_eq25(cfg):
    net, R, _ = cfg
    pairs = L.ordered_pairs(net)
    val, scale = L.eq27_value(R, pairs, "a")
    assert abs(val - L.eq25_parts(R, pairs)["lhs"]) <= TOL * scale


@given(st.one_of(S.network_configurations(), S.network_configurations(cone=0.7)))
def test_eq28_holds_with_or_without_theorem2_assumption(cfg):
    net, R, _ = cfg
    pairs = L.ordered_pairs(net)
    lhs, rhs, scale = L.eq28_sides(R, pairs)
    target(-float(lhs - rhs) / scale, label="(28) relative margin")
    assert lhs - rhs >= -TOL * (scale + L.eq25_parts(R, pairs)["scale"])


@given(S.networks(), S.rotations())
def test_eq28_conclusion_synchronized_equilibrium(net, R0):
    # the only equilibria of (24) meeting Theorem 2's assumption are synchronized (here: all equal)
    R = np.broadcast_to(R0, (net.n, 3, 3))
    assert L.theorem2_margin(R) > 0 and L.eq24_residual(R, L.ordered_pairs(net), net.n) <= TOL


@given(S.equilibria())
def test_equilibria_satisfy_eq24_and_eq25_27_vanish(eq):
    net, R, _ = eq
    pairs = L.ordered_pairs(net)
    assert L.eq24_residual(R, pairs, net.n) <= TOL * 10
    p = L.eq25_parts(R, pairs)
    assert abs(p["lhs"]) <= TOL * p["scale"] and abs(p["final"]) <= TOL * p["scale"]
    val, scale = L.eq27_value(R, pairs, "a")
    assert abs(val) <= TOL * scale


@given(S.equilibria())
def test_eq28_conclusion_where_theorem2_assumption_holds(eq):
    # (25) = 0 and (28) force tr(I - R_j^T R_i) = 0 on every edge when the assumption holds
    net, R, _ = eq
    pairs = L.ordered_pairs(net)
    gap = np.max(3.0 - np.trace(R[pairs[1]].swapaxes(-1, -2) @ R[pairs[0]], axis1=-2, axis2=-1))
    if L.theorem2_margin(R) > 1e-9:
        assert gap <= TOL * 10
