"""The ledger's rules (DESIGN.md, issue 12): every claim states its source and a LaTeX statement; a
violated verdict carries a certificate; a sampled pass states N, the seed, the space and 3/N; and no
verdict depends on the budget (quick and default agree on every claim)."""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import pytest

from attsync_verify.cli import main
from attsync_verify.ledger.claims import (
    CERTIFICATES,
    PAPER_ORDER,
    SOURCES,
    Budget,
    Claim,
    ClaimResult,
    all_claims,
    annotate_sampled,
    replayers,
    run_claims,
)
from attsync_verify.ledger.notation import FORBIDDEN
from attsync_verify.ledger.schema import SAMPLINGS


def test_every_claim_sets_its_source_explicitly():
    claims = all_claims()
    assert [c.id for c in claims if c.source not in SOURCES] == []
    assert {c.source for c in claims} == set(SOURCES)
    assert [c.id for c in claims if c.source == "paper"] == list(PAPER_ORDER)   # the paper's claims, in reading order


def test_every_claim_has_a_latex_statement_in_the_one_notation():
    assert [c.id for c in all_claims() if not c.latex.strip()] == []
    bad = [(c.id, f) for c in all_claims() for f in FORBIDDEN if f in c.latex]
    assert bad == [], "use ledger/notation.py: ^\\top, \\succeq, \\operatorname{skew}(A)^{\\vee}"


def test_a_spec_without_its_source_or_latex_is_refused(monkeypatch):
    import attsync_verify.ledger.checks.theorem1 as T1

    real = T1.CLAIMS
    monkeypatch.setattr(T1, "CLAIMS", (replace(T1.THEOREM1, latex=""), *real[1:]))
    with pytest.raises(RuntimeError, match="LaTeX"):
        all_claims()
    monkeypatch.setattr(T1, "CLAIMS", (*real, T1.THEOREM1))
    with pytest.raises(RuntimeError, match="defined by two"):
        all_claims()


def test_violated_needs_a_certificate_and_sampled_needs_N():
    c = Claim(id="x", group="g", equation="(0)", statement="s", source="finding")
    with pytest.raises(ValueError, match="certificate"):
        c.result("violated", counterexample={"kind": "k"})
    with pytest.raises(ValueError, match="certificate"):
        c.result("violated", counterexample={"kind": "k"}, certificate="approximate")
    with pytest.raises(ValueError, match="number of samples"):
        c.result("holds-on-samples")
    assert c.result("violated", counterexample={"kind": "k"}, certificate="exact").certificate in CERTIFICATES


def test_sampled_passes_state_how_they_were_sampled_and_3_over_N_only_for_random_draws():
    c = Claim(id="x", group="g", equation="(0)", statement="s", method="m", source="finding", sampling="random")
    r = annotate_sampled(c.result("holds-on-samples", samples=60, seed=4, details={"space": "trees"}, message="ok"), c)
    assert r.details["sampling"] == {"kind": "random", "N": 60, "seed": 4, "space": "trees",
                                     "failure_rate_upper_95": 0.05, "rule": r.details["sampling"]["rule"]}
    assert "N = 60 random draws" in r.message and "seed 4" in r.message and "3/N = 0.05" in r.message
    assert annotate_sampled(r, c) == r                             # once
    v = c.result("proved", message="p")
    assert annotate_sampled(v, c) is v
    grid = annotate_sampled(replace(c, sampling="grid").result("holds-on-samples", samples=27, seed=0, message="ok"),
                            replace(c, sampling="grid"))
    assert grid.details["sampling"]["failure_rate_upper_95"] is None and "3/N" not in grid.message
    fams = [{"family": "Haar", "kind": "random", "N": 30}, {"family": "trees x delays", "kind": "grid", "N": 6}]
    mixed = annotate_sampled(c.result("holds-on-samples", samples=36, seed=0, message="ok",
                                      details={"sampling_kind": "mixed", "families": fams}), c)
    s = mixed.details["sampling"]
    assert s["kind"] == "mixed" and s["failure_rate_upper_95"] is None and "sampling_kind" not in mixed.details
    assert [f["failure_rate_upper_95"] for f in s["families"]] == [0.1, None]
    assert "Haar: 30 random draws (3/N = 0.1)" in mixed.message and "no pooled" in mixed.message
    with pytest.raises(ValueError, match="add up"):
        annotate_sampled(c.result("holds-on-samples", samples=35, seed=0, details={"sampling_kind": "mixed",
                                                                                  "families": fams}), c)
    with pytest.raises(ValueError, match="how it was sampled"):   # a sampled row must say how
        annotate_sampled(replace(c, sampling="").result("holds-on-samples", samples=3), replace(c, sampling=""))


DEFAULT = Path(__file__).parent / "data" / "default_verdicts.json"
VERDICT_FIELDS = ("verdict", "certificate", "source", "samples")


def default_verdicts() -> dict:
    """The default level's verdicts (seed 0), cached by tests/regenerate_gold.py: claim -> its verdict fields."""
    return json.loads(DEFAULT.read_text(encoding="utf-8"))["claims"]


@pytest.mark.xdist_group("quick")
def test_quick_and_default_give_the_same_verdict_for_every_claim(quick_report):
    """No verdict depends on the budget (DESIGN.md): the session's quick verdicts against the default level's,
    cached (the default is recomputed and held to the cache by the thorough test below)."""
    quick = {r["claim"]: r for r in quick_report["ledger"]["claims"]}
    default = default_verdicts()
    assert set(quick) == set(default), "tests/regenerate_gold.py rewrites the cache after adding a claim"
    diff = {k: (quick[k]["verdict"], quick[k]["certificate"], default[k]["verdict"], default[k]["certificate"])
            for k in quick if (quick[k]["verdict"], quick[k]["certificate"]) != (default[k]["verdict"],
                                                                               default[k]["certificate"])}
    assert diff == {}
    assert not any(r["verdict"] in ("error", "not-checked") for r in default.values())


@pytest.mark.thorough
def test_the_cached_default_verdicts_are_the_default_levels():
    res = run_claims(all_claims(), Budget(samples=50, seed=0, level="default"))
    now = {r.claim: {f: getattr(r, f) for f in VERDICT_FIELDS} for r in res}
    assert now == default_verdicts()


@pytest.mark.xdist_group("quick")
def test_every_row_obeys_the_verdict_rules(quick_report):
    table = replayers()
    for r in quick_report["ledger"]["claims"]:
        cid = r["claim"]
        if r["verdict"] == "violated":
            assert r["certificate"] in CERTIFICATES, cid
            assert r["counterexample"]["kind"] in table, cid
        if r["verdict"] == "holds-on-samples":
            s = r["details"]["sampling"]
            assert s["N"] == r["samples"] >= 1 and s["seed"] == 0 and s["space"] and s["kind"] in SAMPLINGS, cid
            assert f"N = {r['samples']}" in r["message"], cid
            zero_failure = s["kind"] == "random" and s.get("estimate") != "proportion"
            assert ("3/N = " in r["message"]) == (zero_failure or any(
                f["kind"] == "random" and f["N"] >= 3 for f in s.get("families", ()))), cid


@pytest.mark.xdist_group("quick")
def test_exact_counterexamples_replay_with_the_same_numbers(quick_report, tmp_path, capsys):
    quick = {r["claim"]: r for r in quick_report["ledger"]["claims"]}
    exact = {cid: r for cid, r in quick.items()
             if r["verdict"] in ("violated", "conditional") and r["certificate"] == "exact"}
    assert {"theorem1", "proof.tree.all_pairs", "definition.synchronization", "proof.eq23", "proof.eq27.reading_c",
            "functional.monotone", "functional.V_le_V0", "proof.eq20.nonrest", "proof.eq18.nonrest",
            "conclusion.stable", "conclusion.any_delay"} <= set(exact)
    for cid, r in exact.items():
        f = tmp_path / f"{cid}.json"
        f.write_text(json.dumps(r["counterexample"]))
        capsys.readouterr()
        assert main(["replay", str(f), "--json"]) == 0, cid
        out = json.loads(capsys.readouterr().out)
        assert out.get("certificate") == "exact", (cid, out)
        assert out.get("violated", out.get("verdict") == "violated") is True, (cid, out)


@pytest.mark.xdist_group("quick")
def test_theorem1_is_violated_exactly_on_the_antipodal_path(quick_report):
    quick = {r["claim"]: r for r in quick_report["ledger"]["claims"]}
    r = quick["theorem1"]
    assert r["verdict"] == "violated" and r["certificate"] == "exact" and r["source"] == "paper"
    ex = r["details"]["exact"]
    assert ex["all_torques_zero"] and ex["meets_rule"] and ex["pair_skew_vee_norm_squared"] == "1" and ex["violated"]
    assert default_verdicts()["theorem1"]["verdict"] == "violated"
    g = quick["theorem1.generic"]
    assert g["verdict"] == "holds-on-samples" and g["source"] == "finding"
    assert "uniformly random labelled tree" in g["details"]["space"] and g["details"]["sampling"]["kind"] == "random"


def test_check_prints_paper_claims_first(capsys):
    assert main(["check", "theorem1", "definition.synchronization", "proof.eq27.reading_c", "--level", "quick"]) == 0
    out = capsys.readouterr().out.splitlines()
    heads = [line for line in out if line.startswith("== ")]
    assert [h.split(":")[0] for h in heads] == ["== paper claims", "== readings", "== findings"]
    assert "1 violated (1 exact)" in heads[0]
    row = next(line for line in out if line.startswith("theorem1 "))
    assert out.index(heads[0]) < out.index(row) < out.index(heads[1])


def test_claim_result_round_trips():
    r = ClaimResult(claim="x", group="g", equation="(0)", statement="s", method="m", verdict="violated",
                    source="paper", certificate="numerical", counterexample={"kind": "k"})
    assert ClaimResult(**r.as_dict()) == r
