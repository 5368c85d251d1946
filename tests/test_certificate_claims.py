"""The certificate claims and their mutants (issue 13): soundness (threshold 2x too large, per certificate and
for all at once), quick and default give the same verdicts, conservatism, the level sets, the cone bound,
replay of a saved counterexample, and the report section."""

from __future__ import annotations

import json
from dataclasses import replace

import pytest

from attsync_verify.analysis.certificates import CERTIFICATE_NAMES
from attsync_verify.cli import main
from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.checks import certificates as cc
from attsync_verify.ledger.evidence import certificates as ec
from attsync_verify.ledger.evidence.base import freeze

QUICK = Budget(samples=10, seed=0, level="quick")
DEFAULT = Budget(samples=50, seed=0, level="default")
SOUND = cc.CLAIMS_BY_ID["certificates.soundness"]
CONS = cc.CLAIMS_BY_ID["certificates.conservatism"]


@pytest.fixture(scope="module")
def quick_runs():
    return ec.compute_certificate_runs(QUICK, lambda f: None)


@pytest.fixture(scope="module")
def default_runs():
    return ec.compute_certificate_runs(DEFAULT, lambda f: None)


def test_quick_sample_covers_every_family_history_and_start(quick_runs):
    rows = quick_runs.rows
    assert quick_runs.N == 40
    assert {r["family"] for r in rows} == set(ec.FAMILIES)
    assert {r["history"] for r in rows} >= {"rest", "constant-velocity", "axis-profile"}
    assert {r["start"] for r in rows} >= {"paper", "random", "worst-assumption", "worst-ball", "antipodal", "kinetic"}
    paper = rows[0]
    assert paper["start"] == "paper" and paper["W0"] == pytest.approx(93.2579, abs=1e-4) and not paper["certified"]


def test_soundness_holds_at_quick_and_default_with_the_same_verdict(quick_runs, default_runs):
    q = cc.check_soundness(SOUND, QUICK, quick_runs)
    d = cc.check_soundness(SOUND, DEFAULT, default_runs)
    assert q.verdict == d.verdict == "holds-on-samples", (q.message, d.message)
    assert d.samples >= 200 and d.details["runs"] >= 300
    assert d.details["failure_rate_bound"] == pytest.approx(3.0 / d.samples)
    for name in CERTIFICATE_NAMES:               # every certificate is exercised, close to its threshold
        per = d.details["per_certificate"][name]
        assert per["certified"] >= 20 and per["kept"] == per["certified"] and per["largest_rho"] > 0.97, (name, per)
    assert cc.check_conservatism(CONS, QUICK, quick_runs).verdict == \
        cc.check_conservatism(CONS, DEFAULT, default_runs).verdict == "holds-on-samples"


@pytest.mark.parametrize("mutated", [None] + list(CERTIFICATE_NAMES))
def test_a_threshold_2x_too_large_is_caught_at_quick(quick_runs, mutated):
    factor = 2.0 if mutated is None else {mutated: 2.0}
    res = cc.check_soundness(SOUND, QUICK, quick_runs, threshold_factor=factor)
    assert res.verdict == "violated" and res.certificate == "numerical", res.message
    ce = res.counterexample
    assert ce["kind"] == "certificate-case" and (mutated is None or ce["certificate"] == mutated)
    conf = ce["confirmation"]
    assert conf["guarantee_broken"] or conf["settles_unsynchronized"]


def test_the_2x_mutant_is_caught_at_default_too(default_runs):
    assert cc.check_soundness(SOUND, DEFAULT, default_runs, threshold_factor=2.0).verdict == "violated"


def test_a_saved_counterexample_replays(quick_runs, tmp_path, capsys):
    res = cc.check_soundness(SOUND, QUICK, quick_runs, threshold_factor={"T2-level": 2.0})
    path = tmp_path / "case.json"
    path.write_text(json.dumps(res.counterexample))
    assert main(["replay", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["certified_by_threshold"] and min(out["guarantee_margin_deg"]) < 0


def test_conservatism_mutant_without_synchronized_runs_is_not_a_pass(quick_runs):
    rows = tuple(freeze({**dict(r), "synchronized": False}) for r in quick_runs.rows)
    res = cc.check_conservatism(CONS, QUICK, replace(quick_runs, rows=rows))
    assert res.verdict != "holds-on-samples"


def test_level_set_claim_and_its_mutant():
    claim = cc.CLAIMS_BY_ID["certificates.level_set"]
    assert cc.check_level_set(claim, QUICK).verdict == "holds-on-samples"
    bad = cc.check_level_set(claim, QUICK, scale=1.05)
    assert bad.verdict == "violated" and bad.counterexample["kind"] == "certificate-level-set"


def test_cone_bound_claim_and_its_mutant():
    claim = cc.CLAIMS_BY_ID["certificates.cone_bound"]
    ok = cc.check_cone_bound(claim, QUICK)
    assert ok.verdict == "holds-on-samples" and all(r["attained"] for r in ok.details["rows"] if r["bipartite"])
    assert cc.check_cone_bound(claim, QUICK, mutant=True).verdict == "violated"


def test_every_certificate_claim_is_a_finding_with_latex():
    for c in cc.CLAIMS:
        assert c.source == "finding" and c.latex and c.group == "certificates"


def test_section_marks_the_paper_start_and_draws_thresholds(quick_runs):
    from attsync_verify.ledger.schema import SectionContent
    from attsync_verify.ledger.sections import certificates as sec

    verdicts = {cid: cc.CLAIMS_BY_ID[cid].result("holds-on-samples", samples=1, message="m") for cid in sec.READS}
    verdicts["certificates.soundness"] = cc.check_soundness(SOUND, QUICK, quick_runs)
    verdicts["certificates.conservatism"] = cc.check_conservatism(CONS, QUICK, quick_runs)
    content = sec.compute(QUICK, lambda f: None, verdicts=verdicts, certificate_runs=quick_runs)
    SectionContent.from_dict(content)  # raises SchemaError naming the field when invalid
    v = content["values"]
    assert v["paper_W0"] == pytest.approx(93.2579) and v["paper_certified"] is False and v["paper_T1"] == 40.0
    fig = content["figures"][0]
    assert [p["ylabel"].split(" ")[0] for p in fig["panels"]] == list(ec.FAMILIES)
    paper_panel = fig["panels"][0]["series"]
    marked = [s for s in paper_panel if s["label"] == sec.PAPER_POINT]
    assert len(marked) == 1 and marked[0]["x"] == [pytest.approx(93.2579 / 20, abs=1e-3)]
    assert any(s["label"] == sec.BEST_LINE and s["x"] == [2.0, 2.0] for s in paper_panel)   # T1-tree at 2 k_P
    labels = [[s["label"] for s in p["series"]] for p in fig["panels"]]
    assert all(sorted(set(ls)) == sorted(set(labels[0])) for ls in labels)   # same labels (colours) in every panel
    cones = {r[0]: r[-2] for r in content["tables"][0]["rows"]}
    assert cones["paper-tree"] == pytest.approx(26.5651) and cones["ring:8"] == pytest.approx(11.25)

    from attsync_verify.ledger.schema import REPORT_SCHEMA_VERSION
    from attsync_verify.report.render import render_html

    doc = {"schema_version": REPORT_SCHEMA_VERSION, "kind": "attsync-verify-report",
           "header": {"citation": "c", "toolkit_version": "0", "date": "d", "summary": {}, "budget": {}, "machine": {}},
           "ledger": {"claims": []}, "sections": [{"id": "certificates", "title": "T", "status": "ok", "content": content}],
           "reproducibility": {}}
    html = render_html(doc)
    assert "W(0) = V(0) = 93.258" in html and "not certified" in html and "26.57 deg" in html
