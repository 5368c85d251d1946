"""Statistics that mean what they say (issue 20): every sampled row of the ledger says how it was sampled, and a
failure-rate bound 3/N is printed for independent random draws only (per random family of a mixed row, never
pooled). :func:`sampling_problems` is the one judge of a row; the mutants below (a deterministic row that says
random, a row that does not say how it was sampled, a mixed row with a pooled bound) must be caught by it."""

from __future__ import annotations

import re
from dataclasses import replace
from functools import partial
from typing import Any

import pytest

from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.checks import functional, lemmas
from attsync_verify.ledger.claims import ClaimResult, annotate_sampled, run_claim
from attsync_verify.ledger.schema import SAMPLINGS, sampling_record, sampling_words

BOUND = re.compile(r"3/N = ")


def _row(res: ClaimResult | dict[str, Any]) -> dict[str, Any]:
    if isinstance(res, dict):
        return res
    return {"claim": res.claim, "verdict": res.verdict, "samples": res.samples, "message": res.message,
            "details": dict(res.details)}


def sampling_problems(res: ClaimResult | dict[str, Any]) -> list[str]:
    """What is wrong with how a ``holds-on-samples`` row states its sampling (empty: nothing): it has a record
    of a known kind whose N is the row's; the record is the one :func:`sampling_record` makes of its kind, N,
    seed, space and families; the message ends with the record's wording (:func:`sampling_words`); a grid or
    optimized row has no bound and no 3/N; a mixed row's families add up to N, its only 3/N are those of its
    random families (N >= 3) and it has no pooled bound. Other verdicts: nothing to check."""
    r = _row(res)
    if r["verdict"] != "holds-on-samples":
        return []
    s = r["details"].get("sampling")
    if not isinstance(s, dict) or s.get("kind") not in SAMPLINGS:
        return [f"no sampling record with a kind in {SAMPLINGS}: {s!r}"]
    out = []
    if s["N"] != r["samples"]:
        out.append(f"record N = {s['N']}, row N = {r['samples']}")
    fams = [{k: f[k] for k in ("family", "kind", "N")} for f in s.get("families", ())]
    try:
        again = sampling_record(s["kind"], s["N"], s["seed"], s["space"], fams,
                                proportion=s.get("estimate") == "proportion")
    except ValueError as exc:
        return [*out, f"not a valid record: {exc}"]
    if again != s:
        out.append(f"the record is not sampling_record's: {s} != {again}")
    if not r["message"].endswith(sampling_words(again)):
        out.append("the message does not end with the record's wording")
    bounds = len(BOUND.findall(r["message"]))
    if s["kind"] in ("grid", "optimized") and ("3/N" in r["message"] or s["failure_rate_upper_95"] is not None):
        out.append(f"a {s['kind']} row with a failure-rate bound")
    if s.get("estimate") == "proportion" and (bounds or s["failure_rate_upper_95"] is not None):
        out.append("a proportion estimate with a zero-failure (3/N) bound")
    if s["kind"] == "mixed":
        random_fams = sum(1 for f in fams if f["kind"] == "random" and f["N"] >= 3)
        if s["failure_rate_upper_95"] is not None or bounds != random_fams:
            out.append(f"a mixed row with {bounds} bounds for {random_fams} random families (or a pooled one)")
    return out


# ------------------------------------------------------------------------------------------- the quick report
@pytest.mark.xdist_group("quick")
def test_every_sampled_row_of_the_quick_report_says_how_it_was_sampled(quick_report):
    rows = quick_report["ledger"]["claims"]
    rows = rows.values() if isinstance(rows, dict) else rows
    assert not [r["claim"] for r in rows if r["verdict"] == "error"]
    sampled = [r for r in rows if r["verdict"] == "holds-on-samples"]
    assert sampled
    assert {r["claim"]: sampling_problems(r) for r in sampled if sampling_problems(r)} == {}
    kinds = {r["details"]["sampling"]["kind"] for r in sampled}
    assert {"grid", "mixed"} <= kinds           # the report has both: a check that mislabels all would show here


# ------------------------------------------------------------------------------------------- the kinds are true
QUICK = Budget(samples=6, seed=0, level="quick")
AT_THE_RULE = partial(functional.check_sharpness, fraction=1.0)   # one constructed history: a grid point


def _seed_free(res: ClaimResult) -> tuple:
    return res.verdict, res.samples, res.worst_margin, res.message.split(" [N = ")[0]


def _depends_on_seed(claim: Any) -> bool:
    a, b = (run_claim(claim, replace(QUICK, seed=s)) for s in (0, 1))
    return _seed_free(a) != _seed_free(b)


def kind_problems(claim: Any) -> list[str]:
    """A row that says its points are random draws must change with the seed; a grid row must not (its points
    are fixed); and the row itself must pass :func:`sampling_problems`."""
    res = run_claim(claim, QUICK)
    if res.verdict != "holds-on-samples":
        return [f"verdict {res.verdict}: {res.message[:200]}"]
    out = sampling_problems(res)
    kind = res.details["sampling"]["kind"]
    random = kind == "random" or any(f["kind"] == "random" for f in res.details["sampling"].get("families", ()))
    if random != _depends_on_seed(claim):
        out.append(f"says {kind} but {'does not depend' if random else 'depends'} on the seed")
    return out


def test_a_grid_row_is_fixed_and_a_random_row_is_drawn():
    assert kind_problems(replace(functional.RULE_SHARP, check=AT_THE_RULE)) == []        # grid
    assert kind_problems(lemmas.PASSIVITY) == []                                          # random batches


# ------------------------------------------------------------------------------------------- mutants
def test_a_grid_row_that_claims_random_is_caught():
    liar = replace(functional.RULE_SHARP, check=AT_THE_RULE, sampling="random")
    assert any("does not depend on the seed" in p for p in kind_problems(liar))


def test_a_row_without_its_sampling_is_caught():
    silent = replace(functional.RULE_SHARP, check=AT_THE_RULE, sampling="")
    res = run_claim(silent, QUICK)
    assert res.verdict == "error" and "how it was sampled" in res.message
    raw = silent.check(QUICK)                     # the row as the check made it, without a record
    assert raw.verdict == "holds-on-samples" and sampling_problems(raw)


def test_a_pooled_bound_on_a_mixed_or_grid_row_is_caught():
    c = replace(functional.RULE_SHARP, check=AT_THE_RULE)
    fams = [{"family": "Haar", "kind": "random", "N": 30}, {"family": "presets", "kind": "grid", "N": 6}]
    mixed = annotate_sampled(c.result("holds-on-samples", samples=36, seed=0, message="ok",
                                      details={"sampling_kind": "mixed", "families": fams}), c)
    assert sampling_problems(mixed) == [] and "3/N = 0.1" in mixed.message
    pooled = replace(mixed, message=mixed.message + " 3/N = 0.083")                 # a bound over all 36
    assert sampling_problems(pooled)
    grid = annotate_sampled(c.result("holds-on-samples", samples=27, seed=0, message="ok"), c)
    assert sampling_problems(grid) == []
    assert sampling_problems(replace(grid, message="failure rate 3/N = 0.11. " + grid.message))
    relabelled = replace(grid, details={**grid.details, "sampling": {**grid.details["sampling"], "kind": "random"}})
    assert sampling_problems(relabelled)          # a record that says random must carry random's bound and words
