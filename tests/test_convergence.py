"""The convergence half of Theorem 1's proof and the paper's conclusion: each link's check on the
rule's runs, the same check rejecting a deliberately wrong closed loop (K_D,i = 0) or a wrong model,
and the exact cases (the jump at t = T, (23), the K_D = 0 of simulation 1)."""

from __future__ import annotations

import json

import pytest

from attsync_verify.cli import main
from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.checks import conclusion as K
from attsync_verify.ledger.checks import convergence as C
from attsync_verify.ledger.evidence import gather, registry
from attsync_verify.ledger.evidence.conclusion import long_delays
from attsync_verify.ledger.evidence.convergence import below_rule_runs

QUICK = Budget(samples=10, seed=0, level="quick")


@pytest.fixture(scope="module")
def ev():
    return gather(["convergence_runs", "functional_meets", "functional_meets_fine"], QUICK, registry())


@pytest.fixture(scope="module")
def mutant():
    return below_rule_runs(QUICK)


@pytest.mark.parametrize("cid", sorted(C.BOUND_LINKS))
def test_bound_link_holds_under_the_rule_and_is_violated_below_it(cid, ev, mutant):
    claim = C.CLAIMS_BY_ID[cid]
    ok = C.check_bound(claim, QUICK, ev["convergence_runs"])
    assert ok.verdict == "holds-on-samples" and ok.details["max_ratio"] <= 1.0
    bad = C.check_bound(claim, QUICK, mutant)
    assert bad.verdict == "violated" and bad.certificate == "numerical", bad.message
    conf = bad.counterexample["confirmation"]
    assert conf["survives"] and min(conf["ratios_dt_dt2_dt4"]) > 1.0


@pytest.mark.parametrize("cid", sorted(C.LIMIT_LINKS))
def test_limit_link_holds_under_the_rule_and_not_below_it(cid, ev, mutant):
    claim = C.CLAIMS_BY_ID[cid]
    assert C.check_limit(claim, QUICK, ev["convergence_runs"]).verdict == "holds-on-samples"
    bad = C.check_limit(claim, QUICK, mutant)
    assert bad.verdict == "inconclusive" and bad.details["runs_not_yet_converged"]   # a finite run never refutes a limit


def test_a_violated_bound_link_replays(mutant, tmp_path, capsys):
    bad = C.check_bound(C.CLAIMS_BY_ID["proof.barbalat.w_bounded"], QUICK, mutant)
    f = tmp_path / "case.json"
    f.write_text(json.dumps(bad.counterexample))
    capsys.readouterr()
    assert main(["replay", str(f), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["violated"] is True and out["ratios_dt_dt2_dt4"][2] == pytest.approx(
        bad.counterexample["confirmation"]["ratios_dt_dt2_dt4"][2], rel=1e-9)


def test_uniform_continuity_is_conditional_with_an_exact_jump(ev):
    r = C.check_uniform_continuity(QUICK, convergence_runs=ev["convergence_runs"])
    assert r.verdict == "conditional" and r.certificate == "exact"
    assert r.details["runs_with_jump_at_T"] > 0 and r.details["lipschitz_ratio_w"] <= 1.0
    rep = C.REPLAYERS["exact-jump"](r.counterexample)
    assert rep["violated"] and rep["jump_norm_squared"] == "1/4"


def test_eq21_holds_and_rejects_a_flipped_gyroscopic_term(ev):
    kw = {k: ev[k] for k in ("functional_meets", "functional_meets_fine")}
    ok = C.check_eq21(QUICK, **kw)
    assert ok.verdict == "holds-on-samples" and 3.5 < ok.details["observed_order_median"] < 4.5
    bad = C.check_eq21(QUICK, **kw, mutant="gyro")
    assert bad.verdict != "holds-on-samples" and bad.details["runs_not_matching"] > 0


def test_eq23_printed_is_violated_exactly_and_its_integral_form_is_proved():
    r = C.check_eq23(QUICK)
    assert r.verdict == "violated" and r.certificate == "exact"
    assert r.counterexample["rhs_frobenius_squared"] == "8*pi**2"
    assert r.counterexample["lhs"] == "[[0, 0, 0], [0, 0, 0], [0, 0, 0]]"
    assert C.check_eq23(QUICK, variant="integral").verdict == "proved"        # the same check can say yes


# ----------------------------------------------------------------------------- the conclusion
@pytest.fixture(scope="module")
def delays():
    return long_delays(QUICK), long_delays(QUICK, design_delay=1.0)


def test_conclusion_holds_locally_up_to_20s_and_fails_for_an_unknown_delay(delays):
    rule, unknown = delays
    for check in (K.check_stable, K.check_any_delay):
        ok = check(QUICK, long_delays=rule)
        assert ok.verdict == "holds-on-samples" and "LOCAL" in ok.message
        assert max(r["delay"] for r in rule.roots) == 20.0 and max(r["delay"] for r in rule.runs) == 20.0
        bad = check(QUICK, long_delays=unknown)     # gains designed for T = 1, actual delay 5 or 20 s
        assert bad.verdict == "violated" and bad.certificate == "numerical"
        assert bad.counterexample["delay"] in (5.0, 20.0) and bad.counterexample["abscissa"] > 0
        assert K.REPLAYERS["stability-roots"](bad.counterexample)["violated"]


def test_simulation1_gains_break_the_spd_assumption_exactly():
    r = K.check_kd_spd(QUICK)
    assert r.verdict == "violated" and r.certificate == "exact"
    assert r.counterexample["K_D"][0] == [["0", "0", "0"]] * 3
    assert K.check_kd_spd(QUICK, which="sim2").verdict == "proved"            # simulation 2's K_D,i pass
