"""The per-link rules (issue 22, steps 4-5): c_i = (k_P/2) sum_j (alpha_ij T_ij + T_ji / alpha_ji), the sympy
assembly of the per-link dW/dt, and the a-priori certificate with per-link delays (W(0), ``rule_required``)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from attsync_verify.analysis.certificates import certify, initial_W, w_rule
from attsync_verify.analysis.symbolic.functional import dW_per_link_step
from attsync_verify.core.network import named_topology
from attsync_verify.core.system import paper_system, per_link_rule, theorem1_K_D
from attsync_verify.errors import ConfigError
from attsync_verify.sim.presets import preset
from attsync_verify.sim.scenario import scenario_from_dict

TREE = {"T": 1.0, "links": [[1, 2, 0.5], [1, 5, 1.0], [5, 6, 2.0], [2, 3, 0.25], [2, 4, 1.5]],
        "directed": [[2, 1, 1.5]]}


def _tree(**gains):
    return scenario_from_dict({"network": {"topology": "paper-tree"}, "delay": TREE, "gains": gains})


def test_per_link_rule_values_and_the_uniform_case():
    s = _tree().system
    c = per_link_rule(s)
    D = s.delay_matrix()
    by_hand = [10.0 * sum(D[i, j] + D[j, i] for j in s.network.neighbours(i)) for i in range(6)]
    assert np.allclose(c, by_hand, rtol=0, atol=1e-12)
    assert c.tolist() == [40.0, 55.0, 5.0, 30.0, 60.0, 40.0]
    # the T_max rule (Theorem 1 at T = max T_ij) is never below the per-link rule; it saves here
    assert np.all(theorem1_K_D(s.network, k_P=20.0, delay=s.delay)[:, 0, 0] >= c)
    # one delay: Theorem 1's k_P T |N_i|, bitwise
    u = paper_system(named_topology("paper-tree"), delay=1.0)
    assert per_link_rule(u).tolist() == (20.0 * 1.0 * u.network.degrees).tolist()
    # the Young weight moves load between receiver and sender at a fixed product: alpha = 2 on every pair
    a = per_link_rule(s, np.full(s.network.src.size, 2.0))
    recv = np.array([sum(D[i, j] for j in s.network.neighbours(i)) for i in range(6)])
    send = np.array([sum(D[j, i] for j in s.network.neighbours(i)) for i in range(6)])
    assert np.allclose(a, 10.0 * (2 * recv + send / 2))
    with pytest.raises(ConfigError, match="positive finite weights"):
        per_link_rule(s, np.zeros(s.network.src.size))


def test_per_link_dW_assembly_is_an_identity_and_other_splits_are_not():
    """sympy: the derived split (receiver alpha T/2, sender T/(2 alpha)) makes dW/dt - claim exactly 0 on every
    graph (per edge, own delays and weights) and on the named graphs; receiving-only, sending-only and the
    weight-blind mean are mutants with a non-zero residual. Measured: ~5 s for the proof, ~4 s per mutant."""
    assert dW_per_link_step("young")["residual"] == "0"
    for share in ("receiver", "sender", "mean"):
        assert dW_per_link_step(share, graphs=False)["residual"] != "0", share


def test_w_rule_and_W0_with_per_link_delays():
    sc = _tree()
    s = sc.system
    r = w_rule(s)
    assert list(r.required) == per_link_rule(s).tolist()
    assert np.allclose(r.margins, np.linalg.eigvalsh(s.gains.K_D + s.gains.P)[:, 0] - per_link_rule(s))
    # the paper's gains at T_max = 2 (K_D = theorem1 at T_max) meet the per-link rule with room to spare
    assert r.status == "strict" and r.least_margin > 0
    # W(0) for a constant-velocity history: each pair integrates over its own window [-T_ij, 0]
    w0 = 0.1 * np.random.default_rng(3).standard_normal((6, 3))
    Wi = initial_W(s, sc.R0, w0, "constant-velocity")
    sq = np.sum(w0 * w0, axis=1)
    T = s.pair_delays
    dst = s.network.dst
    J = float(np.sum(T * sq[dst]))                   # int_{-T_ij}^0 |w_j|^2 = T_ij |w_j|^2
    Q = float(np.sum(T * T / 2 * sq[dst]))           # int_{-T_ij}^0 (s + T_ij) |w_j|^2 = T_ij^2/2 |w_j|^2
    assert Wi.delay_term == pytest.approx(2.5 * J, rel=1e-12) and Wi.history_term == pytest.approx(10.0 * Q, rel=1e-12)
    assert Wi.enclosed
    with pytest.raises(ConfigError, match="per-link delays takes the history"):
        initial_W(s, sc.R0, w0, {"kind": "axis-profile"})


def test_uniform_certificate_is_unchanged():
    sc = preset("paper-sim2")
    d = certify(sc.system, sc.R0, sc.w0).as_dict()
    assert round(d["W0"], 2) == 93.26 and d["rule_required"] == (20.0 * sc.system.network.degrees).tolist()


def test_certify_command_reads_per_link_delays(tmp_path, capsys):
    from attsync_verify.cli import main

    f = tmp_path / "tree.toml"
    f.write_text('[network]\ntopology = "paper-tree"\n[delay]\nT = 1.0\n'
                 'links = [[1, 2, 0.5], [1, 5, 1.0], [5, 6, 2.0], [2, 3, 0.25], [2, 4, 1.5]]\n'
                 'directed = [[2, 1, 1.5]]\n[initial]\nmax_angle_deg = 10.0\n[integration]\ndt = 0.05\n')
    out = tmp_path / "c.json"
    assert main(["certify", "--config", str(f), "--json", str(out)]) == 0
    rec = json.loads(out.read_text())
    assert rec["rule_required"] == [40.0, 55.0, 5.0, 30.0, 60.0, 40.0]
    assert rec["scenario"]["link_delays"][1] == [1, 5, 1.0]
    assert "(k_P/2) sum_j (T_ij + T_ji) I: strict" in capsys.readouterr().out


@pytest.mark.xdist_group("quick")
def test_ledger_finding_W_per_link_and_its_mutants(quick_config, quick_evidence):
    from attsync_verify.ledger.checks import delays
    from attsync_verify.ledger.claims import all_claims

    claim = delays.W_PER_LINK
    assert claim in all_claims()
    budget = quick_config.budget()   # quick, seed 0: the session gathered this claim's evidence at it
    ev = quick_evidence
    res = claim.check(budget, **{k: ev[k] for k in claim.requires})
    assert res.verdict == "proved" and res.source == "finding"
    for m in claim.mutants:
        assert claim.check(budget, **{k: ev[k] for k in claim.requires}, **m.variant).verdict in m.expect, m.name


def test_per_link_series_reduces_to_the_uniform_functional():
    """With one delay the per-link W and dW/dt are the uniform functional's (independent code: the uniform
    series takes the simulator's window integral, the per-link one its own quadrature)."""
    from attsync_verify.analysis.functional import functional_series
    from attsync_verify.analysis.functional_per_link import per_link_series
    from attsync_verify.core import so3
    from attsync_verify.core.system import PAPER_INERTIA, System
    from attsync_verify.sim.simulate import simulate

    s = System.build(named_topology("paper-tree"), inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1",
                     delay=0.5)
    rng = np.random.default_rng(0)
    R0, w0 = so3.exp(rng.normal(size=(1, 6, 3))), 0.3 * rng.normal(size=(1, 6, 3))
    for hist, w in (("rest", np.zeros_like(w0)), ("constant-velocity", w0)):
        fs = per_link_series(s, R0, w, history=hist, dt=0.05, t_end=3.0)
        u = functional_series(simulate(s, R0, w, history=hist, dt=0.05, t_end=3.0, sample_dt=0.05, backend="numpy"))
        assert np.abs(fs.W - u.W).max() <= 1e-5 * np.abs(u.W).max(), hist
        assert np.abs(fs.dWdt - u.dWdt).max() <= 1e-4 * np.abs(u.dWdt).max(), hist
        assert fs.margins()["fd"][0] < 2e-2 and fs.margins()["bound_gap"][0] <= 1e-9


def test_per_link_series_W_decreases_and_the_bound_holds_on_an_asymmetric_path():
    from attsync_verify.analysis.functional_per_link import per_link_series
    from attsync_verify.core import so3
    from attsync_verify.core.system import PAPER_INERTIA, System

    s = System.build(named_topology("path:3"), inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D=35.0,
                     delay=[[0, 0.5, 0], [1.5, 0, 1.0], [0, 1.0, 0]])
    R0 = so3.exp(np.array([[[0.0, 0.0, 0.8], [0.0, 0.0, 0.0], [0.5, 0.0, 0.0]]]))
    fs = per_link_series(s, R0, 0.2 * np.ones((1, 3, 3)), history="constant-velocity", dt=0.05, t_end=6.0)
    m = fs.margins()
    assert m["increase"][0] < 0 and m["dWdt"][0] < 0 and m["bound_gap"][0] < 0
    # c_i dropped from the bound: the bound no longer holds
    fs0 = per_link_series(s, R0, 0.2 * np.ones((1, 3, 3)), history="constant-velocity", dt=0.05, t_end=6.0,
                          rule=np.zeros(3))
    assert fs0.margins()["bound_gap"][0] > 0
    with pytest.raises(ConfigError, match="divide every delay"):
        per_link_series(s, R0, np.zeros((1, 3, 3)), dt=0.3, t_end=1.2)


@pytest.fixture(scope="module")
def per_link_evidence(quick_config, quick_evidence):
    """The findings' evidence at the quick level, seed 0: the session's (tests/conftest.py), which is what
    ``gather(names, budget, registry())`` would compute again here."""
    from attsync_verify.ledger.checks import delays

    names = sorted({k for c in delays.CLAIMS[1:] for k in c.requires})
    return quick_config.budget(), {k: quick_evidence[k] for k in names}


EXPECTED = {"delays.uniform_rule_tmax": "holds-on-samples", "delays.per_link_rule": "holds-on-samples",
            "delays.asymmetric": "holds-on-samples", "delays.average_not_enough": "holds-on-samples"}


@pytest.mark.xdist_group("quick")
def test_ledger_per_link_findings_their_mutants_and_replays(per_link_evidence):
    from attsync_verify.ledger.checks import delays
    from attsync_verify.ledger.claims import all_claims, annotate_sampled

    budget, ev = per_link_evidence
    ids = [c.id for c in all_claims()]
    for claim in delays.CLAIMS[1:]:
        assert claim.id in ids and claim.source == "finding"
        kw = {k: ev[k] for k in claim.requires}
        res = annotate_sampled(claim.check(budget, **kw), claim)
        assert res.verdict == EXPECTED[claim.id], (claim.id, res.message)
        assert res.details["sampling"]["kind"] == "mixed" and res.samples == res.details["sampling"]["N"]
        for m in claim.mutants:
            bad = claim.check(budget, **kw, **m.variant)
            assert bad.verdict in m.expect, (claim.id, m.name, bad.message)
            if bad.verdict == "violated":
                case = json.loads(json.dumps(bad.counterexample))
                out = claim.replayers[case["kind"]](case)
                assert out.get("locally_stable") is False or out["bound_gap"] > 0, (claim.id, m.name, out)


@pytest.mark.xdist_group("quick")
def test_per_link_numbers(per_link_evidence):
    """What the findings measure: the K_D the per-link rule saves against T_max (43-75 % on the quick
    systems), the mean-delay rule below c_i on every sampled system, and no local failure of any rule but
    K_D = 0."""
    from attsync_verify.ledger.checks import delays

    budget, ev = per_link_evidence
    local = ev["per_link_local"]
    r = delays.check_uniform_rule_tmax(budget, per_link_local=local, per_link_runs=ev["per_link_runs"])
    assert 0.4 < r.details["saved_fraction"]["min"] <= r.details["saved_fraction"]["max"] <= 0.75
    tree = local.rows[0]
    assert tree.rules["per_link"] == (40.0, 55.0, 5.0, 30.0, 60.0, 40.0)
    assert all(row.abscissa[k] < 0 for row in local.rows for k in ("tmax", "per_link", "mean", "receiver", "sender"))
    assert tree.abscissa["zero"] > tree.error["zero"] > 0
