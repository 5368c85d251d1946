"""The convergence half of Theorem 1's proof and the paper's conclusion: each link's check on the
rule's runs, the same check under its spec's mutant (a deliberately wrong closed loop, K_D,i = 0, or a
wrong model) and the exact cases (the jump at t = T, (23), the K_D = 0 of simulation 1).

The mutants are the ones the specs declare (``Claim.mutants``); tests/test_claim_specs.py runs every one
of them, and these tests look at what the failing results carry (certificates, confirmations, replays)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from attsync_verify.cli import main
from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.checks import conclusion as K
from attsync_verify.ledger.checks import convergence as C
from attsync_verify.ledger.evidence.conclusion import SIZES as LONG_DELAY_SIZES
from attsync_verify.ledger.evidence.convergence import SIZES, ChainQuantities, below_rule_runs, run_case

QUICK = Budget(samples=10, seed=0, level="quick")


@pytest.fixture(scope="module")
def ev(quick_evidence, quick_config):
    """The evidence at QUICK: the session's quick budget, so the session's evidence objects (gathered once,
    tests/conftest.py) are the ones ``gather(names, QUICK, registry())`` would compute again here."""
    assert quick_config.budget() == QUICK
    return {k: quick_evidence[k] for k in ("convergence_runs", "functional_meets", "functional_meets_fine")}


def _mutant(claim, **evidence):
    (m,) = claim.mutants
    return claim.check(QUICK, **evidence, **m.variant)


@pytest.mark.xdist_group("quick")
def test_the_evidence_is_typed_and_sized_by_its_table(ev):
    runs = ev["convergence_runs"]
    cfg = QUICK.pick(SIZES)
    assert len(runs.runs) == len(cfg.graphs) * len(cfg.delays) * cfg.batch
    r = runs.runs[0]
    assert isinstance(r.q, ChainQuantities) and r.q.tail.window == pytest.approx(max(10.0, 2.0 * r.delay))
    assert r.q.ratio("tau_bounded", "ratio_e") == pytest.approx(r.q.tau_bounded.sup_e / r.q.tau_bounded.bound_e)
    assert r.case["init"] == r.init and r.case["kind"] == "convergence-run"


@pytest.mark.xdist_group("quick")
def test_a_saved_run_replays_to_the_same_quantities(ev):
    r = ev["convergence_runs"].runs[0]
    again = run_case(json.loads(json.dumps(dict(r.case))))
    assert again.status == r.status and again.q.w_bounded.ratio == pytest.approx(r.q.w_bounded.ratio, rel=1e-12)


def test_a_new_random_stream_per_evidence_name():
    a = below_rule_runs(QUICK).runs[0].case["R0"]
    assert not np.allclose(a, below_rule_runs(Budget(samples=10, seed=1, level="quick")).runs[0].case["R0"])
    assert np.allclose(a, below_rule_runs(QUICK).runs[0].case["R0"])


@pytest.mark.xdist_group("quick")
@pytest.mark.parametrize("claim", C.BOUND_CLAIMS, ids=[c.id for c in C.BOUND_CLAIMS])
def test_bound_link_holds_under_the_rule_and_is_violated_below_it(claim, ev):
    ok = claim.check(QUICK, convergence_runs=ev["convergence_runs"])
    assert ok.verdict == "holds-on-samples" and ok.details["max_ratio"] <= 1.0
    bad = _mutant(claim, convergence_runs=ev["convergence_runs"])
    assert bad.verdict == "violated" and bad.certificate == "numerical", bad.message
    conf = bad.counterexample["confirmation"]
    assert conf["survives"] and min(conf["ratios_dt_dt2_dt4"]) > 1.0
    assert bad.details["evidence_rule"] == "below"


@pytest.mark.xdist_group("quick")
@pytest.mark.parametrize("claim", C.LIMIT_CLAIMS, ids=[c.id for c in C.LIMIT_CLAIMS])
def test_limit_link_holds_under_the_rule_and_not_below_it(claim, ev):
    assert claim.check(QUICK, convergence_runs=ev["convergence_runs"]).verdict == "holds-on-samples"
    bad = _mutant(claim, convergence_runs=ev["convergence_runs"])
    assert bad.verdict == "inconclusive" and bad.details["runs_not_yet_converged"]  # a finite run never refutes it


@pytest.mark.xdist_group("quick")
def test_a_violated_bound_link_replays(ev, tmp_path, capsys):
    bad = _mutant(C.W_BOUNDED, convergence_runs=ev["convergence_runs"])
    f = tmp_path / "case.json"
    f.write_text(json.dumps(bad.counterexample))
    capsys.readouterr()
    assert main(["replay", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["violated"] is True and out["ratios_dt_dt2_dt4"][2] == pytest.approx(
        bad.counterexample["confirmation"]["ratios_dt_dt2_dt4"][2], rel=1e-9)


@pytest.mark.xdist_group("quick")
def test_uniform_continuity_is_conditional_with_an_exact_jump(ev):
    r = C.check_uniform_continuity(QUICK, convergence_runs=ev["convergence_runs"])
    assert r.verdict == "conditional" and r.certificate == "exact"
    assert r.details["runs_with_jump_at_T"] > 0 and r.details["lipschitz_ratio_w"] <= 1.0
    rep = C.UNIFORM_CONTINUITY.replayers["exact-jump"](r.counterexample)
    assert rep["violated"] and rep["jump_norm_squared"] == "1/4"


@pytest.mark.xdist_group("quick")
def test_eq21_holds_and_rejects_a_flipped_gyroscopic_term(ev):
    kw = {k: ev[k] for k in ("functional_meets", "functional_meets_fine")}
    ok = C.check_eq21(QUICK, **kw)
    assert ok.verdict == "holds-on-samples" and 3.5 < ok.details["observed_order_median"] < 4.5
    bad = _mutant(C.EQ21, **kw)
    assert bad.verdict != "holds-on-samples" and bad.details["runs_not_matching"] > 0
    assert bad.details["mutant"] == "gyro" and ok.details["mutant"] is None


@pytest.mark.xdist_group("quick")
def test_eq23_printed_is_violated_exactly_and_its_integral_form_is_proved(quick_evidence):
    proofs = {k: quick_evidence[k] for k in C.EQ23.requires}    # the sympy records, as the planner hands them
    r = C.check_eq23(QUICK, **proofs)
    assert r.verdict == "violated" and r.certificate == "exact"
    assert r.counterexample["rhs_frobenius_squared"] == "8*pi**2"
    assert r.counterexample["lhs"] == "[[0, 0, 0], [0, 0, 0], [0, 0, 0]]"
    assert _mutant(C.EQ23, **proofs).verdict == "proved"        # the same check can say yes
    assert C.EQ23.replayers["exact-eq23"](r.counterexample)["violated"]


# ----------------------------------------------------------------------------- the conclusion
@pytest.fixture(scope="module")
def delays(quick_evidence, quick_config):
    """``long_delays(QUICK)``, as the session's quick evidence holds it."""
    assert quick_config.budget() == QUICK
    return quick_evidence["long_delays"]


@pytest.mark.xdist_group("quick")
def test_conclusion_generic_holds_locally_up_to_20s_and_fails_for_an_unknown_delay(delays):
    cfg = QUICK.pick(LONG_DELAY_SIZES)
    assert max(r.delay for r in delays.roots) == max(cfg.roots) == 20.0
    assert max(r.delay for r in delays.runs) == max(cfg.runs) == 20.0
    for claim in (K.STABLE_GENERIC, K.ANY_DELAY_GENERIC):
        ok = claim.check(QUICK, long_delays=delays)
        assert ok.verdict == "holds-on-samples" and "LOCAL" in ok.message
        assert [f["kind"] for f in ok.details["families"]] == ["grid"] + ["random"] * len(cfg.runs)
        bad = _mutant(claim, long_delays=delays)     # gains designed for T = 1, actual delay 5 or 20 s
        assert bad.verdict == "violated" and bad.certificate == "numerical"
        assert bad.counterexample["delay"] in (5.0, 20.0) and bad.counterexample["abscissa"] > 0
        assert claim.replayers["stability-roots"](bad.counterexample)["violated"]


@pytest.mark.xdist_group("quick")
def test_conclusion_as_worded_is_violated_exactly_and_falls_back_to_the_generic_decision(delays):
    for claim in (K.STABLE, K.ANY_DELAY):
        r = claim.check(QUICK, long_delays=delays)
        assert r.verdict == "violated" and r.certificate == "exact"
        assert r.counterexample["network"]["name"] == "path:3" and r.counterexample["refutes"] == "skew_vee_to_zero"
        assert all(t["refutes"] for t in r.details["as_worded"])
        assert claim.replayers["exact-equilibrium"](r.counterexample)["violated"]
        weak = _mutant(claim, long_delays=delays)    # no exact object refutes: the generic evidence decides
        assert weak.verdict == "holds-on-samples" and "LOCAL" in weak.message
    delays_tried = {t["delay"] for t in K.check_any_delay(QUICK, long_delays=delays).details["as_worded"]}
    assert delays_tried == {"1", "1/10", "20"}
    # the ring alone still refutes conclusion.stable
    ring = K.check_stable(QUICK, long_delays=delays, flips=(True, False))
    assert ring.verdict == "violated" and ring.counterexample["network"]["name"] == "ring:4"


def test_simulation1_lies_outside_theorem1s_hypotheses_exactly():
    r = K.check_kd_spd(QUICK)
    assert K.KD_SPD.source == "finding"
    assert r.verdict == "proved" and r.certificate == "exact"
    assert r.details["exact"]["bodies_not_spd"] == r.details["exact"]["bodies_rule_fails"] == [1, 2, 3, 4, 5, 6]
    bad = _mutant(K.KD_SPD)                                 # simulation 2's K_D,i pass: the finding is false there
    assert bad.verdict == "violated" and bad.certificate == "exact"
    assert K.KD_SPD.replayers["gains-spd"](bad.counterexample) == {**bad.details["exact"]}


def test_settle_time_is_the_linear_decay_time():
    import math

    from attsync_verify.analysis.convergence import settle_time
    assert settle_time(-0.5, 1.0, math.exp(-2.0)) == pytest.approx(4.0, rel=1e-12)
    assert settle_time(-2.0, 0.1, 0.1) == 0.0
    assert settle_time(-1.0, 0.01, 0.1) == 0.0         # already within tol: nothing to wait for
    assert settle_time(0.0, 1.0, 0.1) == math.inf      # no decay: no finite time
    assert settle_time(0.3, 1.0, 0.1) == math.inf
