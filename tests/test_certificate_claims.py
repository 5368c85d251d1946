"""The claims about the a-priori bounds and their mutants (issue 13): soundness (threshold 2x too large, per bound
and for all at once: the spec's mutants), quick and default give the same verdicts, conservatism, the level sets,
the cone bound, the symbolic steps, replay of a saved counterexample, and the report section."""

from __future__ import annotations

import json

import numpy as np
import pytest

from attsync_verify.analysis.certificates import BOUND_NAMES
from attsync_verify.cli import main
from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.checks import certificates as cc
from attsync_verify.ledger.evidence import certificates as ec
from attsync_verify.ledger.schema import sampling_words

pytestmark = pytest.mark.xdist_group("quick")   # the session's quick evidence (tests/conftest.py)

QUICK = Budget(samples=10, seed=0, level="quick")
DEFAULT = Budget(samples=50, seed=0, level="default")
SOUND = cc.SOUNDNESS


@pytest.fixture(scope="module")
def quick_runs(quick_evidence):
    return quick_evidence["certificate_runs"]


@pytest.fixture(scope="module")
def default_runs():
    return ec.compute_certificate_runs(DEFAULT, lambda _f: None)


def test_quick_sample_covers_every_family_history_and_start(quick_runs):
    rows = quick_runs.rows
    assert quick_runs.N == 40
    assert {r.family for r in rows} == set(ec.FAMILIES)
    assert {r.history for r in rows} >= {"rest", "constant-velocity", "axis-profile"}
    assert {r.start for r in rows} >= {"paper", "random", "worst-assumption", "worst-ball", "antipodal", "kinetic"}
    paper = rows[0]
    assert paper is quick_runs.paper_run
    assert paper.start == "paper" and paper.W0 == pytest.approx(93.2579, abs=1e-4) and not paper.certified


def test_groups_cases_and_reruns(quick_runs):
    """The examples of the evidence module (doctests build no evidence)."""
    gs = quick_runs.groups
    assert (len(gs), [g.family for g in gs][:2], gs[0].starts[0], sum(g.B for g in gs)) == \
        (5, ["paper-tree", "random-tree"], "paper", 40)
    g = gs[0]
    assert ec.simulate_group(g, runs=[0], t_end=1.0).R.shape == (1, 21, 6, 3, 3)
    r = ec.evaluate_run(g, 0, ec.simulate_group(g, runs=[0], t_end=20.0), 0)
    assert round(r.W0, 2) == 93.26 and not r.certified and r.margin_deg("assumption") < 0
    case = ec.case_from_run(g, 0, claim="certificates.soundness", certificate="T1-tree")
    assert (case["kind"], case["network"]["edges"][0], case["history"]) == \
        ("certificate-case", [1, 2], {"type": "rest"})
    one = ec.group_from_case(case)
    assert one.B == 1 and one.network.n == 6 and np.allclose(one.R0[0], g.R0[0])
    assert [round(x.W0, 2) for x in ec.rerun_case(case, factors=(1,), horizon=0.1)] == [93.26]
    assert [x.network.name for x in ec.draw_groups(QUICK)] == [x.network.name for x in gs]   # seeded
    t = ec.compute_paper_bounds(QUICK, lambda _f: None)
    assert (t.rows[0].graph, round(t.rows[0].cone_deg, 4), t.rows[0].cone_bound) == ("paper-tree", 26.5651, "T1-tree")


@pytest.mark.thorough
def test_soundness_holds_at_quick_and_default_with_the_same_verdict(quick_runs, default_runs):
    """The default budget's composition: at least 200 certified runs, every bound exercised close to its
    threshold (the suite runs claims at the quick level; quick = default is held by tests/test_ledger.py)."""
    q = cc.check_soundness(SOUND, QUICK, quick_runs)
    d = cc.check_soundness(SOUND, DEFAULT, default_runs)
    assert q.verdict == d.verdict == "holds-on-samples", (q.message, d.message)
    assert d.samples >= 200 and d.details["runs"] >= 300
    assert "failure_rate_bound" not in d.details and d.details["sampling_kind"] == "mixed"   # no pooled 3/N
    assert sum(f["N"] for f in d.details["families"]) == d.samples
    for name in BOUND_NAMES:               # every bound is exercised, close to its threshold
        per = d.details["per_certificate"][name]
        assert per["certified"] >= 20 and per["kept"] == per["certified"] and per["largest_rho"] > 0.97, (name, per)
    assert cc.check_conservatism(QUICK, certificate_runs=quick_runs).verdict == \
        cc.check_conservatism(DEFAULT, certificate_runs=default_runs).verdict == "holds-on-samples"


def test_the_evidence_tallies_are_the_checks_numbers(quick_runs):
    res = cc.check_soundness(SOUND, QUICK, quick_runs)
    assert {t.name: t.as_json() for t in quick_runs.tallies} == res.details["per_certificate"]
    cons = cc.check_conservatism(QUICK, certificate_runs=quick_runs).details["per_family"]
    fams = {f.family: f for f in quick_runs.families}
    assert all(fams[k].uncertified == v["uncertified"] and fams[k].synchronized == v["synchronized"]
               for k, v in cons.items())
    assert quick_runs.all_families.uncertified == sum(v["uncertified"] for v in cons.values())


@pytest.mark.parametrize("mutant", SOUND.mutants, ids=[m.name for m in SOUND.mutants])
def test_a_threshold_2x_too_large_is_caught_at_quick(mutant_run, mutant):
    factor = mutant.variant["threshold_factor"]
    res = mutant_run(SOUND, mutant)   # the session's run (tests/test_claim_specs.py checks the same verdict)
    assert res.verdict == "violated" and res.certificate == "numerical", res.message
    ce = res.counterexample
    assert ce["kind"] == "certificate-case" and (not isinstance(factor, dict) or ce["certificate"] in factor)
    conf = ce["confirmation"]
    assert conf["guarantee_broken"] or conf["settles_unsynchronized"]


def test_every_bound_has_its_own_2x_mutant():
    factors = [m.variant["threshold_factor"] for m in SOUND.mutants]
    per_bound = [f for f in factors if isinstance(f, dict)]
    assert sorted(next(iter(f)) for f in per_bound) == sorted(BOUND_NAMES)
    assert 2.0 in factors


@pytest.mark.thorough
def test_the_2x_mutant_is_caught_at_default_too(default_runs):
    assert cc.check_soundness(SOUND, DEFAULT, default_runs, threshold_factor=2.0).verdict == "violated"


def test_a_saved_counterexample_replays(mutant_run, tmp_path, capsys):
    (mutant,) = [m for m in SOUND.mutants if m.variant["threshold_factor"] == {"T2-level": 2.0}]
    res = mutant_run(SOUND, mutant)   # the session's run of check_soundness(..., threshold_factor={"T2-level": 2.0})
    path = tmp_path / "case.json"
    path.write_text(json.dumps(res.counterexample))
    assert main(["replay", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["certified_by_threshold"] and min(out["guarantee_margin_deg"]) < 0


def test_conservatism_mutant_without_synchronized_runs_is_not_a_pass(mutant_run):
    (mutant,) = cc.CONSERVATISM.mutants
    assert mutant_run(cc.CONSERVATISM, mutant).verdict != "holds-on-samples"


def _row(report, claim):
    return next(r for r in report["ledger"]["claims"] if r["claim"] == claim.id)


def test_level_set_claim_and_its_mutant(quick_report, mutant_run):
    assert _row(quick_report, cc.LEVEL_SET)["verdict"] == "holds-on-samples"
    (mutant,) = cc.LEVEL_SET.mutants
    bad = mutant_run(cc.LEVEL_SET, mutant)
    assert bad.verdict == "violated" and bad.counterexample["kind"] == "certificate-level-set"


def test_cone_bound_claim_and_its_mutant(quick_report, mutant_run):
    ok = _row(quick_report, cc.CONE_BOUND)
    assert ok["verdict"] == "holds-on-samples" and all(r["attained"] for r in ok["details"]["rows"] if r["bipartite"])
    (mutant,) = cc.CONE_BOUND.mutants
    assert mutant_run(cc.CONE_BOUND, mutant).verdict == "violated"


def test_the_symbolic_claim_is_proved_and_each_mutant_breaks_it(quick_report, mutant_run):
    assert _row(quick_report, cc.SYMBOLIC)["verdict"] == "proved"
    assert len(cc.SYMBOLIC.mutants) == 3
    for m in cc.SYMBOLIC.mutants:
        assert mutant_run(cc.SYMBOLIC, m).verdict in m.expect, m.name


def test_every_certificate_claim_is_a_finding_with_latex():
    for c in cc.CLAIMS:
        assert c.source == "finding" and c.latex and c.group == "certificates"


def test_section_marks_the_paper_start_and_draws_thresholds(quick_runs):
    from attsync_verify.ledger.schema import SectionContent
    from attsync_verify.ledger.sections import certificates as sec

    verdicts = {c.id: c.result("holds-on-samples", samples=1, message="m") for c in cc.CLAIMS}
    from attsync_verify.ledger.claims import annotate_sampled

    verdicts[SOUND.id] = annotate_sampled(cc.check_soundness(SOUND, QUICK, quick_runs), SOUND)   # as in the ledger
    verdicts[cc.CONSERVATISM.id] = cc.check_conservatism(QUICK, certificate_runs=quick_runs)
    content = sec.compute(QUICK, lambda _f: None, verdicts=verdicts, certificate_runs=quick_runs,
                          paper_bounds=ec.compute_paper_bounds(QUICK, lambda _f: None))
    SectionContent.from_dict(content)  # raises SchemaError naming the field when invalid
    v = content["values"]
    assert v["paper_W0"] == pytest.approx(93.2579) and v["paper_certified"] is False and v["paper_T1"] == 40.0
    assert v["certified_runs"] == verdicts[SOUND.id].samples and "soundness_bound" not in v
    # the ledger's wording of how the row was sampled: 3/N per random family only, none pooled
    assert v["soundness_sampling"] == sampling_words(verdicts[SOUND.id].details["sampling"])
    assert v["soundness_sampling"].startswith(f"[N = {verdicts[SOUND.id].samples} in ") and "no pooled" in \
        v["soundness_sampling"]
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
           "ledger": {"claims": []},
           "sections": [{"id": "certificates", "title": "T", "status": "ok", "content": content}],
           "reproducibility": {}}
    html = render_html(doc)
    assert "W(0) = V(0) = 93.258" in html and "not certified" in html and "26.57 deg" in html
    assert "each marker is one sampled run" in html                     # the caption, from the template


def test_the_section_imports_no_computation():
    import ast
    from pathlib import Path

    from attsync_verify.ledger.sections import certificates as sec

    tree = ast.parse(Path(sec.__file__).read_text())
    modules = [n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
    assert not [m for m in modules if any(p in m for p in ("sim", "search", "analysis", "core"))], modules
