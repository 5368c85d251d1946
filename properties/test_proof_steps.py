"""The model identities (3), (4), the trace identities, and the proof steps (15), (17),
(24)-(28), property-based, on constructively built connected graphs (trees, cyclic, named)."""

from __future__ import annotations

import numpy as np
from hypothesis import example, given, target
from hypothesis import strategies as st

from attsync_verify.analysis import lemmas as L
from attsync_verify.core import so3
from attsync_verify.core.network import named_topology
from attsync_verify.testing import strategies

TOL = 64 * L.EPS


@given(strategies.rotations(), strategies.rotations(), strategies.vectors(), strategies.vectors())
def test_eq3(R_i, R_j, w_i, w_j):
    assert L.eq3_residual(R_i, R_j, w_i, w_j) <= TOL * (1 + np.abs(w_i).sum() + np.abs(w_j).sum())


@given(strategies.unit_vectors(), st.floats(0, np.pi))
@example(np.array([0.0, 0.0, 1.0]), np.pi)
def test_eq4(n, theta):
    assert L.eq4_residual(n, theta) <= TOL


@given(strategies.rotations(), strategies.vectors())
def test_trace_kinetic(R, w):
    assert abs(L.trace_kinetic_residual(R, w)) <= TOL * (1 + w @ w)


@given(st.lists(st.floats(-3, 3), min_size=9, max_size=9), strategies.vectors())
def test_trace_hat_any_matrix(a, w):
    A = np.reshape(a, (3, 3))
    assert abs(L.trace_hat_residual(A, w)) <= TOL * (1 + np.abs(A).sum() * np.abs(w).sum())


@given(strategies.network_configurations())
def test_eq15_undirected_sum(cfg):
    net, R, w = cfg
    lhs, rhs = L.eq15_sides(R, w, L.ordered_pairs(net))
    assert abs(lhs - rhs) <= TOL * (1 + 2 * len(net.src) * np.abs(w).max())


@given(strategies.rotations(), strategies.rotations(), strategies.rotations(), strategies.vectors())
def test_eq17(R_i, R_j, R_d, w):
    lhs, rhs = L.eq17_sides(R_i, R_j, R_d, w)
    assert abs(lhs - rhs) <= TOL * (1 + 4 * np.abs(w).sum())


@given(strategies.trees(), st.data())
def test_eq24_on_trees_sums_bound_every_edge(tree, data):
    R = data.draw(strategies.rotation_batches(tree.n))
    pairs = L.ordered_pairs(tree)
    e = pairs[0] < pairs[1]
    x = np.linalg.norm(so3.skew_vee(R[pairs[1][e]].swapaxes(-1, -2) @ R[pairs[0][e]]))
    s = np.linalg.norm(L.node_sums(R, pairs, tree.n))
    smin = np.linalg.svd(L.incidence(tree), compute_uv=False)[-1]
    assert x <= s / smin + TOL * (1 + 3 * len(pairs[0]))


@given(strategies.trees(), st.data())
def test_antipodal_trees_are_equilibria_of_eq24(tree, data):
    flips = data.draw(st.lists(st.booleans(), min_size=tree.n_edges, max_size=tree.n_edges))
    axes = data.draw(st.lists(strategies.unit_vectors(), min_size=tree.n_edges, max_size=tree.n_edges))
    R = L.antipodal_tree_equilibrium(tree, data.draw(strategies.rotations()), flips, axes)
    assert L.eq24_residual(R, L.ordered_pairs(tree), tree.n) <= TOL * 10


@given(st.integers(3, 9), st.integers(0, 8), strategies.rotations())
def test_twisted_rings_are_equilibria_of_eq24(n, q, R0):
    R = L.twisted_ring(n, q, R0)
    assert L.eq24_residual(R, L.ordered_pairs(named_topology(f"ring:{n}")), n) <= TOL * 10


@given(strategies.network_configurations())
def test_eq25_summed_chain(cfg):
    net, R, _ = cfg
    p = L.eq25_parts(R, L.ordered_pairs(net))
    assert abs(p["lhs"] - p["middle"]) <= TOL * p["scale"]
    assert abs(p["lhs"] - p["final"]) <= TOL * p["scale"]
    assert np.max(np.abs(p["term_lhs"] - p["term_final_corrected"])) <= TOL * 8


@given(strategies.network_configurations())
def test_eq26_undirected(cfg):
    net, R, _ = cfg
    lhs, rhs, scale = L.eq26_sides(R, L.ordered_pairs(net))
    assert abs(lhs - rhs) <= TOL * scale


@given(strategies.network_configurations())
def test_eq27_reading_a_equals_lhs_of_eq25(cfg):
    net, R, _ = cfg
    pairs = L.ordered_pairs(net)
    val, scale = L.eq27_value(R, pairs, "a")
    assert abs(val - L.eq25_parts(R, pairs)["lhs"]) <= TOL * scale


@given(st.one_of(strategies.network_configurations(), strategies.network_configurations(cone=0.7)))
def test_eq28_holds_with_or_without_theorem2_assumption(cfg):
    net, R, _ = cfg
    pairs = L.ordered_pairs(net)
    lhs, rhs, scale = L.eq28_sides(R, pairs)
    target(-float(lhs - rhs) / scale, label="(28) relative margin")
    assert lhs - rhs >= -TOL * (scale + L.eq25_parts(R, pairs)["scale"])


@given(strategies.equilibria())
def test_equilibria_satisfy_eq24_and_eq25_27_vanish(eq):
    net, R, _ = eq
    pairs = L.ordered_pairs(net)
    assert L.eq24_residual(R, pairs, net.n) <= TOL * 10
    p = L.eq25_parts(R, pairs)
    assert abs(p["lhs"]) <= TOL * p["scale"] and abs(p["final"]) <= TOL * p["scale"]
    val, scale = L.eq27_value(R, pairs, "a")
    assert abs(val) <= TOL * scale


@given(strategies.network_configurations(cone=0.7))
@example((named_topology("path:2"), np.stack([np.eye(3), so3.exp([0.0, 0.0, 1.39])]), np.zeros((2, 3))))
def test_eq28_conclusion_bounds_every_edge_by_the_node_sums(cfg):
    """(25) = 0 and (28) force tr(I - R_j^T R_i) = 0 on every edge, quantitatively: under the assumption
    (a cone of half-angle 0.7 < pi/4) every edge gap is at most 4 lhs(25) / min_i lambda_i, which is at
    most 4 n sum_i |node sum of (24)| / min_i lambda_i. Asserted on every drawn configuration, not only
    where the gap is already 0 (the coefficient 1 in place of 1/4 breaks it: tests/test_lemma_mutants.py)."""
    net, R, _ = cfg
    gap, b25, b24, lam = L.eq28_conclusion_bounds(R, L.ordered_pairs(net), net.n)
    assert lam > 0                      # the assumption holds in the cone
    target(gap / (b25 + 1e-300), label="edge gap / bound")
    assert gap <= b25 + TOL * 10 * (1 + b25)
    assert b25 <= b24 + TOL * 10 * (1 + b24)


@given(strategies.equilibria())
def test_equilibria_meeting_theorem2_assumption_are_synchronized(eq):
    """Every drawn equilibrium of (24) is synchronized (every edge gap 0) OR violates Theorem 2's
    assumption (min over ALL pairs of lambda_min(R_l^T R_i + R_i^T R_l) <= 0): the contrapositive of the
    conclusion of (28), asserted on antipodal trees, twisted rings and synchronized states alike. A
    margin over the edges only (a mutant) calls twisted rings admissible and fails it."""
    net, R, _ = eq
    pairs = L.ordered_pairs(net)
    gap = np.max(3.0 - np.trace(R[pairs[1]].swapaxes(-1, -2) @ R[pairs[0]], axis1=-2, axis2=-1))
    assert gap <= TOL * 10 or L.theorem2_margin(R) <= 1e-9
