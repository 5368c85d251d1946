"""Theorem 1 as worded (exactly violated), the edge-to-all-pairs step, the definition of
synchronization, and the exact arithmetic behind them (attsync_verify.analysis.exact)."""

from __future__ import annotations

import json
from fractions import Fraction

import numpy as np
import pytest

from attsync_verify.analysis import exact as X
from attsync_verify.cli import main
from attsync_verify.core import so3
from attsync_verify.errors import ConfigError
from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.checks import theorem1 as T1

QUICK = Budget(samples=10, seed=0, level="quick")


@pytest.fixture()
def zero_set(quick_evidence):
    """The sympy zero set of skew_vee, as the planner hands it to theorem1 and definition.synchronization."""
    return {k: quick_evidence[k] for k in T1.THEOREM1.requires}


def test_exact_rotations_are_rotations_and_match_floats():
    for q in ([1, 0, 0, 0], [0, 1, 0, 0], [1, 1, 0, 0], ["1/2", 3, -2, 5]):
        R = X.rotation_from_quaternion(q)
        assert X.is_rotation(R)
        qf = np.array([float(Fraction(str(x))) for x in q])
        qf /= np.linalg.norm(qf)
        angle = 2 * np.arctan2(np.linalg.norm(qf[1:]), qf[0])
        v = qf[1:] / max(np.linalg.norm(qf[1:]), 1e-300) * angle
        np.testing.assert_allclose(X.as_float(R), so3.exp(v), atol=1e-14)
    H = X.half_turn((1, 1, 0))
    assert X.is_rotation(H) and X.trace(H) == -1
    turn = ((Fraction(3, 5), Fraction(-4, 5), 0), (Fraction(4, 5), Fraction(3, 5), 0), (0, 0, 1))
    assert X.axis_turn((0, 0, 1), "3/5", "4/5") == turn


@pytest.mark.parametrize("bad", [lambda: X.frac(0.1), lambda: X.rotation_from_quaternion([0, 0, 0, 0]),
                                 lambda: X.axis_turn((1, 1, 0), 1, 0), lambda: X.axis_turn((1, 0, 0), "1/2", "1/2")],
                         ids=["float", "zero-quaternion", "non-unit-axis", "not-on-circle"])
def test_exact_bad_input(bad):
    with pytest.raises(ConfigError):
        bad()


@pytest.mark.xdist_group("quick")
def test_theorem1_violated_exactly_and_the_check_can_say_no_counterexample(zero_set):
    r = T1.check_theorem1(QUICK, **zero_set)
    assert r.verdict == "violated" and r.certificate == "exact"
    ce = r.counterexample
    assert ce["R"][2] == [["0", "1", "0"], ["-1", "0", "0"], ["0", "0", "1"]]     # R_x(pi) R_u(pi): a 90 deg turn
    rep = T1.replay_exact_equilibrium(ce)
    assert rep["all_torques_zero"] and rep["meets_rule"] and rep["pair_skew_vee_norm_squared"] == "1"
    assert rep["violated"]
    assert rep["numeric_20s"]["max_attitude_change"] == 0.0 and rep["numeric_20s"]["max_w"] == 0.0
    # the same check on the synchronized path (no half turns) finds nothing
    assert T1.check_theorem1(QUICK, **zero_set, flips=(False, False)).verdict == "holds-on-samples"


def test_torques_vanish_for_any_gains_only_on_half_turns():
    R = [X.matrix(r) for r in T1.antipodal_path3()["R"]]
    I = X.identity()  # noqa: E741  (I: the identity matrix, as in the paper)
    for kv, kp in ((1, 1), ("1/3", 70)):
        eq = X.is_exact_equilibrium([(0, 1), (1, 2)], R, k_v=kv, k_P=kp, K_D=[I] * 3, P=[I] * 3)
        assert eq["all_torques_zero"]
    tilted = [I, X.rotation_from_quaternion([1, 1, 0, 0]), R[2]]                   # a 90 deg edge: not an equilibrium
    eq = X.is_exact_equilibrium([(0, 1), (1, 2)], tilted, k_v=1, k_P=1, K_D=[I] * 3, P=[I] * 3)
    assert not eq["all_torques_zero"]


@pytest.mark.xdist_group("quick")
def test_all_pairs_and_definition(zero_set):
    a = T1.check_all_pairs(QUICK)
    assert a.verdict == "violated" and a.certificate == "exact"
    # one half turn: the pair (1, 3) is at 180 deg
    assert T1.check_all_pairs(QUICK, flips=(False, True)).verdict == "holds-on-samples"
    assert T1.DEFINITION.requires == T1.THEOREM1.requires
    d = T1.check_definition(QUICK, **zero_set)
    assert d.verdict == "violated" and d.details["exact"]["pair_trace_gap"] == "4"
    assert d.details["symbolic_zero_set"]["verdict"] == "proved"
    assert T1.check_definition(QUICK, **zero_set, half_turn=False).verdict == "holds-on-samples"


@pytest.mark.xdist_group("quick")
def test_exact_equilibrium_replays_from_the_cli(tmp_path, capsys, zero_set):
    ce = T1.check_theorem1(QUICK, **zero_set).counterexample
    f = tmp_path / "theorem1.json"
    f.write_text(json.dumps(ce))
    capsys.readouterr()
    assert main(["replay", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["violated"] and out["certificate"] == "exact" and out["pair_skew_vee_norm_squared"] == "1"
    bad = dict(ce, R=ce["R"][:2])
    f.write_text(json.dumps(bad))
    assert main(["replay", str(f)]) == 2
    assert "exact-equilibrium" in capsys.readouterr().err


# --------------------------------------------------------------------------- theorem1.generic
def test_random_tree_is_a_uniform_labelled_tree():
    from collections import Counter

    import networkx as nx

    from attsync_verify.search.space import random_tree
    rng = np.random.default_rng(0)
    nets = [random_tree(rng, 4) for _ in range(1600)]
    assert all(t.is_tree and t.n == 4 for t in nets)
    counts = Counter(tuple(map(tuple, t.edge_labels())) for t in nets)
    assert len(counts) == 16 and min(counts.values()) > 50        # Cayley: 4^2 labelled trees, each ~100 times
    t = random_tree(np.random.default_rng(1), 9)
    seq = [int(x) - 1 for x in t.name.split(":")[2].split("-")]
    assert sorted(map(sorted, t.to_networkx().edges())) == sorted(map(sorted, nx.from_prufer_sequence(seq).edges()))
    with pytest.raises(ConfigError):
        random_tree(rng, 2)


def test_an_unsettled_run_is_extended_by_its_decay_time_and_replays():
    from attsync_verify.core.network import named_topology
    from attsync_verify.ledger.evidence import convergence as CV
    rng = np.random.default_rng(0)
    net = named_topology("path:3")
    sysm = CV.rule_system(rng, net, 1.0, 0.05)
    R0 = CV.initial_attitudes(rng, net, "haar")
    base = CV.run_group("path:3", [sysm], R0[None], np.zeros((1, 3, 3)), ["rest0"], ["haar"], 1.0, 0.05, 5.0, 0.25,
                        extend=False)[0]
    assert not base.settled and base.extension is None           # 5 s is too short
    run = CV.extend_unsettled(base, sysm)
    e = run.extension
    assert e is not None and e.abscissa < 0 and e.base_t_end == 5.0 and e.cap == 50.0
    assert e.settled and run.settled and 5.0 < e.t_end <= e.cap and run.case["t_end"] == e.t_end
    assert run.q.tail.max_pair_angle_deg < T1.SYNC_EPS_DEG
    again = CV.run_case(run.case)                                # the saved case is the extended run
    assert again.q.tail.max_pair_angle_deg == pytest.approx(run.q.tail.max_pair_angle_deg, rel=1e-9, abs=1e-12)
    flat = CV.extend_unsettled(base, sysm, abscissa=lambda s: 0.0)   # no decay: not extended
    assert flat.extension is not None and flat.extension.rounds == 0 and not flat.settled


def test_settle_thresholds_are_the_limit_checks_thresholds():
    from attsync_verify.ledger.checks.convergence import EPS
    from attsync_verify.ledger.evidence.convergence import SETTLED
    assert {k: SETTLED[k] for k in EPS} == dict(EPS)


def test_generic_holds_on_random_trees_and_not_below_the_rule():
    from attsync_verify.ledger.evidence.random_trees import random_tree_runs
    ev = random_tree_runs(QUICK, runs=4)
    assert len(ev.runs) == 4 and all(r.graph.startswith("pruefer:") for r in ev.runs)
    r = T1.check_generic(QUICK, theorem1_random_trees=ev)
    assert r.verdict == "holds-on-samples" and r.samples == 4 and r.details["sampling_kind"] == "random"
    assert "uniformly random labelled tree" in r.details["space"]
    bad = T1.check_generic(QUICK, theorem1_random_trees=ev, closed_loop="below-rule")
    assert bad.verdict == "inconclusive"
