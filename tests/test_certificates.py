"""The a-priori bounds from W(0) (issue 13): W(0), thresholds, verdicts, cone, level sets, guarantees, and the
claims with their mutants. The CLI is in tests/test_certify_cli.py."""

from __future__ import annotations

import numpy as np
import pytest

from attsync_verify.analysis import certificates as ac
from attsync_verify.analysis.functional import axis_profile_history, functional_series
from attsync_verify.analysis.history_integrals import history_integrals
from attsync_verify.analysis.symbolic.certificates import STEP_NAMES, certificate_step
from attsync_verify.core import so3
from attsync_verify.core.network import network_from
from attsync_verify.core.system import System, paper_system
from attsync_verify.errors import ConfigError, ShapeError
from attsync_verify.ledger.evidence.symbolic import CERTIFICATE_KINDS
from attsync_verify.sim.presets import preset
from attsync_verify.sim.simulate import simulate


def paper_gains(spec):
    return paper_system(network_from(spec) if isinstance(spec, str) else spec)


def cone_start(system, alpha, rng, w=None):
    n = system.n
    ax = rng.normal(size=(n, 3))
    ax /= np.linalg.norm(ax, axis=-1, keepdims=True)
    return so3.exp(alpha * ax), np.zeros((n, 3)) if w is None else w


# ----------------------------------------------------------------------------- h and the graph quantities
def test_h_is_decreasing_below_one_and_matches_both_forms():
    L = np.arange(1, 10001)
    h = ac.h_path(L)
    # the 1 - cos form cancels for large L (that is why h_path uses the sin^2 form)
    assert np.all(np.abs(h - L * (1 - np.cos(np.pi / (2 * L)))) <= L * 4e-16 + 1e-15)
    assert h[0] == pytest.approx(1.0) and np.all(np.diff(h) < 0) and np.all(h > 0)
    np.testing.assert_allclose(h[-1] * L[-1], np.pi ** 2 / 8, rtol=1e-6)   # h ~ pi^2/(8L)


def test_paper_tree_bounds_are_the_closed_forms():
    gb = ac.graph_bounds(network_from("paper-tree"))
    assert (gb.diameter, gb.radius, gb.center, gb.is_tree, gb.bipartite) == (4, 2, 0, True, True)
    assert gb.U_A == pytest.approx(ac.h_path(4), abs=1e-15) and gb.U_B == pytest.approx(ac.h_path(2), abs=1e-15)


@pytest.mark.parametrize("n", range(3, 11))
def test_ring_level_set_is_two_disjoint_paths(n):
    gb = ac.graph_bounds(network_from(f"ring:{n}"))
    expect = ac.h_path(n // 2) + ac.h_path(n - n // 2)
    assert gb.U_A == pytest.approx(expect, abs=1e-11) and gb.U_A <= expect
    assert gb.U_B == pytest.approx(gb.U_A, abs=1e-11)           # vertex-transitive
    assert gb.U_A > ac.h_path(gb.diameter)                       # strictly sharper than T2'


def test_batched_solver_reproduces_the_tree_closed_form():
    net = network_from("random:9:0:4")
    tab = ac.level_set_table(net)                                # the general program on a tree
    iu = np.triu_indices(net.n, 1)
    dist = np.array([[len(p) - 1 for p in row] for row in
                     [[__import__("networkx").shortest_path(net.to_networkx(), i, j) for j in range(net.n)]
                      for i in range(net.n)]])
    np.testing.assert_allclose(tab.lower[iu], ac.h_path(dist[iu]), atol=1e-11)
    assert tab.max_gap < 1e-10


def test_batched_solver_against_a_slow_scipy_reference():
    """The batched projected Newton against L-BFGS-B pair by pair (the plain reference)."""
    from scipy.optimize import minimize

    net = network_from("random:6:2:5")
    tab = ac.level_set_table(net)
    e = net.edges
    for i in range(net.n):
        for k in range(i + 1, net.n):
            free = [v for v in range(net.n) if v not in (i, k)]

            def f(x, k=k, free=free):
                p = np.zeros(net.n)
                p[k], p[free] = np.pi / 2, x
                d = p[e[:, 0]] - p[e[:, 1]]
                return np.sum(1 - np.cos(d))

            r = minimize(f, np.full(len(free), np.pi / 4), method="L-BFGS-B", bounds=[(0, np.pi / 2)] * len(free),
                         options=dict(ftol=1e-15, gtol=1e-12))
            assert tab.lower[i, k] <= r.fun + 1e-12                   # a lower bound of the true minimum
            assert tab.attained[i, k] == pytest.approx(r.fun, abs=1e-9)


def test_level_set_minimiser_is_a_violating_configuration_attaining_U_A():
    net = network_from("wheel:6")
    gb = ac.graph_bounds(net)
    R = so3.exp(gb.p_A[:, None] * np.array([0.3, -0.4, 0.866]) / np.linalg.norm([0.3, -0.4, 0.866]))
    i, k = gb.pair_A
    assert np.degrees(so3.angle(R[k].T @ R[i])) == pytest.approx(90.0, abs=1e-9)
    U = np.sum(so3.phi(np.swapaxes(R[net.edges[:, 1]], -1, -2) @ R[net.edges[:, 0]]))
    assert U == pytest.approx(gb.U_A, abs=1e-10) and ac.guarantee_margins(R, net, "assumption") <= 1e-12


def test_large_graphs_skip_the_level_program_with_a_reason():
    gb = ac.graph_bounds(network_from("ring:60"))
    assert gb.U_A is None and "n = 60" in gb.level_reason and gb.diameter == 30
    certs = {c.name: c for c in ac.bound_thresholds(paper_gains("ring:60"), gb)}
    assert not certs["T2-level"].applies and certs["T2-diameter"].applies


# ----------------------------------------------------------------------------- W(0)
def test_paper_sim2_W0_is_V0():
    sc = preset("paper-sim2")
    Wi = ac.initial_W(sc.system, sc.R0, sc.w0)
    assert Wi.W0 == pytest.approx(93.2579316410, abs=1e-8) and Wi.W0 == Wi.V0 == pytest.approx(Wi.potential)
    assert Wi.delay_term == Wi.history_term == Wi.kinetic == 0.0 and Wi.error < 1e-9


@pytest.mark.parametrize("kind", ["rest", "constant-velocity", "axis-sin2", "axis-exp"])
def test_W0_equals_the_functional_W_at_t0(kind):
    """The closed forms against analysis.functional's numerical W (dense quadrature of the history)."""
    rng = np.random.default_rng(7)
    net = network_from("ring:4")
    system = System.build(net, inertia=np.diag([3.0, 4.0, 5.0]), k_v=2.0, k_P=3.0, P=1.0, K_D="theorem1", delay=0.5)
    R0 = so3.exp(0.4 * rng.normal(size=(4, 3)))
    w0 = 0.3 * rng.normal(size=(4, 3))
    if kind.startswith("axis"):
        axes = rng.normal(size=(4, 3))
        axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
        alpha, beta = 0.3 * rng.normal(size=4), rng.normal(size=4)
        desc = {"type": "axis-profile", "axes": axes.tolist(), "alpha": alpha.tolist(), "beta": beta.tolist(), "k": 2,
                "shape": kind[5:], "tau": 0.1}
        w0 = alpha[:, None] * axes
        hist = axis_profile_history(R0, axes, alpha, beta, k=2, delay=0.5, shape=kind[5:], tau=0.1)
    else:
        desc, hist = {"type": kind}, kind
    traj = simulate(system, R0, w0, history=hist, dt=0.0025, t_end=0.01, sample_dt=0.0025, backend="numpy")
    W_num = functional_series(traj, hist).W[0]
    Wi = ac.initial_W(system, R0, w0, desc)
    assert Wi.W0 == pytest.approx(W_num, rel=1e-9 if kind != "axis-exp" else 1e-6)
    if kind != "rest":
        assert Wi.history_term > 0 and Wi.delay_term > 0


def test_callable_history_quadrature_matches_the_closed_form_and_checks_consistency():
    rng = np.random.default_rng(3)
    R0 = so3.exp(rng.normal(size=(3, 3)))
    axes = np.eye(3)
    alpha, beta = np.array([0.2, -0.1, 0.0]), np.array([1.0, 0.5, -2.0])
    desc = {"type": "axis-profile", "axes": axes.tolist(), "alpha": alpha.tolist(), "beta": beta.tolist(), "k": 1}
    exact = history_integrals(desc, R0, alpha[:, None] * axes, 1.0)
    quad = history_integrals(axis_profile_history(R0, axes, alpha, beta, delay=1.0), R0, alpha[:, None] * axes, 1.0)
    np.testing.assert_allclose(quad.J, exact.J, rtol=1e-9)
    np.testing.assert_allclose(quad.Q, exact.Q, rtol=1e-9)
    assert quad.method == "quadrature estimate" and np.all(quad.J_error < 1e-8) and quad.kinematic_defect < 1e-7
    assert not quad.enclosure and np.all(np.isinf(quad.upper[0])) and exact.enclosure
    bad = history_integrals(lambda _s: (R0, np.ones((3, 3))), R0, np.zeros((3, 3)), 1.0)   # R frozen, w != 0
    assert bad.kinematic_defect > 1.0
    system = paper_gains("path:3")
    c = ac.certify(system, R0, np.zeros((3, 3)), lambda _s: (R0, np.ones((3, 3))))
    assert not c.certified and "not consistent with the kinematics" in c.reason


def test_a_history_that_does_not_end_at_R0_is_not_consistent():
    R0 = np.stack([np.eye(3)] * 2)
    other = so3.exp([[0.0, 0.0, 0.2], [0.0, 0.0, 0.0]])
    c = ac.certify(paper_gains("path:2"), R0, np.zeros((2, 3)), lambda _s: (other, np.zeros((2, 3))))
    assert c.W.integrals.start_mismatch == pytest.approx(0.2) and not c.certified


@pytest.mark.parametrize("R0, w0, err", [
    (np.eye(3), np.zeros((6, 3)), ShapeError),
    (np.stack([np.eye(3)] * 6), np.zeros((5, 3)), ShapeError),
    (np.stack([np.diag([1.0, 1.0, -1.0])] * 6), np.zeros((6, 3)), Exception),
    (np.stack([np.eye(3)] * 6), np.full((6, 3), np.nan), ShapeError),
], ids=["R0-shape", "w0-shape", "reflection", "nan"])
def test_initial_W_rejects_bad_input(R0, w0, err):
    with pytest.raises(err):
        ac.initial_W(preset("paper-sim2").system, R0, w0)


def test_bad_history_descriptions_are_config_errors():
    sc = preset("paper-sim2")
    for h in ({"type": "nope"}, {"type": "axis-profile", "axes": [[1, 0, 0]] * 6}, "sideways", 3.0):
        with pytest.raises(ConfigError):
            ac.initial_W(sc.system, sc.R0, sc.w0, h)


# ----------------------------------------------------------------------------- verdicts
def test_paper_sim2_is_not_certified_and_small_starts_are():
    sc = preset("paper-sim2")
    c = ac.certify(sc.system, sc.R0, sc.w0)
    thr = {e.name: e.threshold for e in c.entries}
    assert not c.certified and thr["T1-tree"] == 40.0
    assert thr["T2-diameter"] == pytest.approx(20 * ac.h_path(4)) == pytest.approx(thr["T2-level"])
    assert all(e.margin == pytest.approx(e.threshold - c.W.W0, abs=1e-9) for e in c.entries)
    small = ac.certify(sc.system, so3.exp(0.1 * so3.log(sc.R0)), sc.w0)
    assert small.certified and all(e.certified for e in small.entries)


@pytest.mark.parametrize("n", [5, 6, 7, 8])
def test_small_angle_starts_on_rings_certify(n):
    system = paper_gains(f"ring:{n}")
    rng = np.random.default_rng(n)
    R0, w0 = cone_start(system, np.radians(10.0), rng)
    c = ac.certify(system, R0, w0)
    names = {e.name for e in c.entries if e.certified}
    assert c.certified and {"T2-level", "ball-level"} <= names and "T1-tree" not in names
    t1 = next(e for e in c.entries if e.name == "T1-tree")
    assert not t1.certified and "cycle" in t1.reason


def test_gains_below_the_W_rule_certify_nothing_with_the_reason():
    sc = preset("paper-sim1")                                    # K_D = 0, P = 5 I < k_P T |N_i| I
    c = ac.certify(sc.system, so3.exp(0.01 * so3.log(sc.R0)), sc.w0)
    assert not c.certified and "below the W rule" in c.reason and c.rule.status == "below"
    assert not any(e.certified for e in c.entries) and c.cone.alpha_deg is None


def test_the_rule_with_equality_keeps_W_decreasing_but_certifies_nothing():
    net = network_from("path:3")
    system = System.build(net, inertia=1.0, k_v=1.0, k_P=2.0, P=[2.0, 4.0, 2.0], K_D=0.0, delay=1.0)
    c = ac.certify(system, np.stack([np.eye(3)] * 3), np.zeros((3, 3)))
    assert c.rule.status == "equality" and not c.certified and "w in L2" in c.reason


def test_the_sum_rule_alone_certifies():
    net = network_from("path:3")
    system = System.build(net, inertia=1.0, k_v=1.0, k_P=2.0, P=[2.5, 4.5, 2.5], K_D=0.0, delay=1.0)
    assert ac.w_rule(system).status == "strict"
    assert ac.certify(system, np.stack([np.eye(3)] * 3), np.zeros((3, 3))).certified


def test_the_exact_antipodal_equilibrium_sits_at_the_threshold_and_is_not_certified():
    system = paper_gains("path:2")
    R = np.stack([np.eye(3), np.diag([-1.0, -1.0, 1.0])])
    c = ac.certify(system, R, np.zeros((2, 3)))
    assert c.W.W0 == 40.0 and not c.certified
    just_below = ac.certify(system, so3.exp([[0, 0, 0], [0, 0, np.pi * (1 - 1e-6)]]), np.zeros((2, 3)))
    assert next(e for e in just_below.entries if e.name == "T1-tree").certified


def test_angle_bounds():
    gb = ac.graph_bounds(network_from("path:5"))
    assert np.degrees(ac.angle_bound("T1-tree", 20.0, 20.0, gb)) == pytest.approx(90.0)
    b = ac.angle_bound("T2-diameter", 20.0 * ac.h_path(4), 20.0, gb)
    assert np.degrees(b) == pytest.approx(90.0)                   # exactly 90 deg at the threshold
    assert ac.angle_bound("T2-diameter", 21.0, 20.0, gb) is None   # beyond the Jensen range
    assert ac.angle_bound("T2-level", 1.0, 20.0, gb) is None


# ----------------------------------------------------------------------------- the cone
def test_paper_tree_and_even_ring_cones():
    assert ac.largest_certified_cone(paper_gains("paper-tree")).alpha_deg == pytest.approx(
        np.degrees(0.5 * np.arccos(1 - 40.0 / 100.0)))
    for n in (4, 6, 8):
        c = ac.largest_certified_cone(paper_gains(f"ring:{n}"))
        assert c.alpha_deg == pytest.approx(90.0 / n, rel=1e-9) and c.exact
    assert not ac.largest_certified_cone(paper_gains("ring:5")).exact


def test_the_cone_is_sharp_on_a_bipartite_graph():
    """Just inside the cone the worst start certifies; just outside it does not (the bound is attained)."""
    system = paper_gains("paper-tree")
    w_max = 0.2
    a = np.radians(ac.largest_certified_cone(system, w_max=w_max).alpha_deg)
    import networkx as nx

    color = nx.bipartite.color(system.network.to_networkx())
    sgn = np.array([1.0 if color[i] else -1.0 for i in range(system.n)])
    top = np.linalg.eigh(system.inertia)[1][:, :, -1]
    for scale, expect in ((1 - 1e-6, True), (1 + 1e-6, False)):
        R = so3.exp(scale * a * sgn[:, None] * np.array([0.0, 0.0, 1.0]))
        assert ac.certify(system, R, w_max * top).certified is expect


def test_cone_edge_cases():
    system = paper_gains("paper-tree")
    assert ac.largest_certified_cone(system, w_max=10.0).alpha_deg is None
    heavy = System.build(network_from("path:2"), inertia=1.0, k_v=1.0, k_P=1.0, P=1.0, K_D="theorem1", delay=1.0)
    assert ac.largest_certified_cone(heavy, w_max=0.0).alpha_deg == pytest.approx(90.0)  # T1: edge below 180
    with pytest.raises(ConfigError):
        ac.largest_certified_cone(system, w_max=-1.0)


# ----------------------------------------------------------------------------- guarantees along runs
def test_guarantee_margins_known_values_and_batching():
    net = network_from("path:3")
    R = so3.exp([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 2.0]])
    assert np.degrees(ac.guarantee_margins(R, net, "assumption")) == pytest.approx(90 - np.degrees(2.0))
    assert np.degrees(ac.guarantee_margins(R, net, "edges")) == pytest.approx(180 - np.degrees(1.0))
    assert np.degrees(ac.guarantee_margins(R, net, "ball", 1)) == pytest.approx(90 - np.degrees(1.0))
    batch = np.stack([R, so3.exp(0.1 * np.ones((3, 3))), R[::-1]])
    for g, root in (("assumption", None), ("edges", None), ("ball", 0)):
        stacked = np.array([ac.guarantee_margins(b, net, g, root) for b in batch])
        np.testing.assert_allclose(ac.guarantee_margins(batch, net, g, root), stacked)
    with pytest.raises(ConfigError):
        ac.guarantee_margins(R, net, "ball")
    with pytest.raises(ConfigError):
        ac.guarantee_margins(R, net, "sideways")


# ----------------------------------------------------------------------------- sympy
@pytest.mark.xdist_group("quick")
def test_every_symbolic_step_reduces_to_zero(quick_evidence):
    steps = [quick_evidence[k] for k in CERTIFICATE_KINDS]         # one evidence kind per step
    assert len(steps) == 11 and [s.name for s in steps] == list(STEP_NAMES)
    assert all(s.residual == "0" for s in steps), steps
    assert steps[0].as_json() == certificate_step(STEP_NAMES[0])    # the record the analysis computes


@pytest.mark.parametrize("name, mutation", [("double_count", {"factor": 1}), ("cone_edge", {"angle_factor": 1}),
                                            ("history_sin2", {"beta2": 0.5})])
def test_symbolic_mutants_fail(name, mutation):
    assert certificate_step(name, **mutation)["residual"] != "0"
