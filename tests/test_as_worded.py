"""One as-worded standard for every paper claim (DESIGN.md, "Verdicts mean something"; issue 20).

Every claim of ``PAPER_ORDER`` has an entry in :data:`AS_WORDED`: what its words quantify over (initial
conditions, graphs, delays; empty when they quantify over none of these, with a note saying what instead) and
which exact objects of the toolkit were tried against it (:mod:`attsync_verify.ledger.checks.exact_cases`: the
antipodal path 1-2-3 equilibrium, which holds for any delay and any gains, and the twisted ring:4 state). Each
try names how it came out, and the test re-derives that outcome exactly:

- ``refutes``: the object refutes the words, so the claim's ledger row is violated with an exact certificate and
  a replayable ``exact-equilibrium`` counterexample (the object itself, or for a claim that tries several, the
  first one, with the others in ``details["as_worded"]``);
- ``at_rest``: an exact equilibrium at rest (every torque (6) exactly 0, w = 0, the rest history): along its
  constant motion w = 0, dw/dt = 0, V is constant and every node sum of (24) is 0, so a statement about those
  holds on it (nothing refuted);
- ``edges_zero``: skew_vee(R_j^T R_i) = 0 exactly on every edge (the conclusion of (24) on a tree holds);
- ``not_a_tree``: the graph has a cycle (outside a claim about trees);
- ``assumption_fails``: some R_l^T R_i + R_i^T R_l is not positive definite, exactly (outside Theorem 2's
  hypothesis);
- ``eq25_sums``, ``eq26_sums``, ``eq27_zero``, ``eq28_holds``: the identity or inequality recomputed exactly on
  the object (lambda_min of R + R^T is min(2, tr R - 1) for a rotation R, rational here).

A paper claim that is missing, an entry whose words quantify without an object tried, or a try whose outcome the
exact arithmetic does not reproduce fails the test.
"""

from __future__ import annotations

from dataclasses import dataclass
from fractions import Fraction

import pytest

from attsync_verify.analysis import exact as X
from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.checks.exact_cases import EQ_KIND, exact_violation, recompute
from attsync_verify.ledger.checks.theorem1 import antipodal_path3
from attsync_verify.ledger.checks.theorem2 import twisted_ring4_case
from attsync_verify.ledger.claims import PAPER_ORDER, all_claims, replayers, run_claim
from attsync_verify.ledger.headlines import counterexample_counts

QUICK = Budget(samples=6, seed=0, level="quick")
PATH3, RING4 = "antipodal path:3", "twisted ring:4"
OUTCOMES = ("refutes", "at_rest", "edges_zero", "not_a_tree", "assumption_fails", "eq25_sums", "eq26_sums",
            "eq27_zero", "eq28_holds")


def _object(name: str) -> dict:
    if name == PATH3:
        return {**antipodal_path3(), "pair": [1, 3], "refutes": "skew_vee_to_zero"}
    if name == RING4:
        return {k: v for k, v in twisted_ring4_case().items() if k != "kind"}
    raise KeyError(name)


@dataclass(frozen=True)
class Tried:
    obj: str
    outcome: str


@dataclass(frozen=True)
class Entry:
    """What the words quantify over (``quantifies``; empty: none of initial conditions, graphs, delays, and
    ``note`` says what instead) and the exact objects tried against them."""

    quantifies: str
    tried: tuple[Tried, ...] = ()
    note: str = ""


def _rest(*objs: str) -> tuple[Tried, ...]:
    return tuple(Tried(o, "at_rest") for o in objs)


_TRAJ = "every initial condition (every trajectory of the closed loop)"
_IDENT = "an identity in the state at one instant (every rotation, velocity or matrix), not a statement about " \
         "initial conditions, graphs or delays; proved or sampled by its own check"
BOTH = (PATH3, RING4)

AS_WORDED: dict[str, Entry] = {
    "model.eq3": Entry("", note=_IDENT),
    "model.eq4": Entry("", note=_IDENT),
    "model.trace_kinetic": Entry("", note=_IDENT),
    "model.trace_hat": Entry("", note=_IDENT + " ('for any 3x3 A')"),
    "lemma1.eq5": Entry("", _rest(*BOTH), note="every angular-velocity signal (a kinematic identity)"),
    "lemma1.passivity": Entry("", _rest(*BOTH), note="every angular-velocity signal (a kinematic inequality)"),
    "lemma2.eq7": Entry("", note="every matrix-valued function (Cauchy-Schwarz)"),
    "lemma2.eq8": Entry("", note="every matrix-valued function (Jensen)"),
    "proof.eq14": Entry(_TRAJ, _rest(*BOTH)),
    "proof.eq15": Entry("", note=_IDENT),
    "proof.eq16": Entry(_TRAJ, _rest(*BOTH)),
    "proof.eq17": Entry("", note=_IDENT),
    "proof.eq18": Entry(_TRAJ + " and every delay", _rest(*BOTH)),
    "proof.eq19": Entry(_TRAJ, _rest(*BOTH)),
    "proof.eq20": Entry(_TRAJ, _rest(*BOTH)),
    "proof.barbalat.w_bounded": Entry(_TRAJ, _rest(*BOTH)),
    "proof.barbalat.tau_bounded": Entry(_TRAJ, _rest(*BOTH)),
    "proof.barbalat.dw_bounded": Entry(_TRAJ, _rest(*BOTH)),
    "proof.barbalat.uniform_continuity": Entry(_TRAJ, _rest(*BOTH)),
    "proof.barbalat.L2": Entry(_TRAJ, _rest(*BOTH)),
    "proof.barbalat.w_to_0": Entry(_TRAJ, _rest(*BOTH)),
    "proof.barbalat.dw_to_0": Entry(_TRAJ, _rest(*BOTH)),
    "proof.eq21": Entry("", note="the closed loop (2), (6) restated: an identity of the model"),
    "proof.eq22": Entry(_TRAJ, _rest(*BOTH)),
    "proof.eq23": Entry("every motion (a mean-value statement for matrix functions)", _rest(PATH3)),
    "proof.eq23.limit": Entry(_TRAJ, _rest(*BOTH)),
    "proof.eq24": Entry(_TRAJ, _rest(*BOTH)),
    "proof.eq24.tree": Entry("every configuration on every tree", (Tried(PATH3, "edges_zero"),
                                                                   Tried(RING4, "not_a_tree"))),
    "proof.tree.all_pairs": Entry("every configuration on every tree", (Tried(PATH3, "refutes"),
                                                                       Tried(RING4, "not_a_tree"))),
    "proof.eq25": Entry("every configuration on every undirected graph", tuple(Tried(o, "eq25_sums") for o in BOTH)),
    "proof.eq26": Entry("every configuration on every undirected graph", tuple(Tried(o, "eq26_sums") for o in BOTH)),
    "proof.eq27": Entry("every equilibrium of (24) on every undirected graph",
                        tuple(Tried(o, "eq27_zero") for o in BOTH)),
    "proof.eq28": Entry("every configuration on every connected graph", tuple(Tried(o, "eq28_holds") for o in BOTH)),
    "proof.eq28.conclusion": Entry("every equilibrium of (24) meeting Theorem 2's assumption",
                                   tuple(Tried(o, "assumption_fails") for o in BOTH)),
    "theorem1": Entry("every initial condition on every tree, any gains meeting the rule and any delay",
                      (Tried(PATH3, "refutes"), Tried(RING4, "not_a_tree"))),
    "theorem2": Entry("every initial condition meeting the assumption on every connected graph",
                      tuple(Tried(o, "assumption_fails") for o in BOTH)),
    "theorem2.remark_restrictive": Entry("", note="no quantifier: the condition 'seems somewhat restrictive'"),
    "simulation.sim1": Entry("", note="one simulation of the paper's network from a start the paper does not give"),
    "simulation.sim2": Entry("", note="one simulation of the paper's network from a start the paper does not give"),
    "conclusion.stable": Entry("every initial condition (and every undirected graph)",
                               (Tried(PATH3, "refutes"), Tried(RING4, "refutes"))),
    "conclusion.any_delay": Entry("every bounded known constant delay (and every initial condition)",
                                  (Tried(PATH3, "refutes"),)),
}

#: words that quantify (an entry for a claim whose words contain one needs ``quantifies`` or a ``note``)
QUANTIFIER_WORDS = (" any ", " all ", " every ", "for all", r"\forall")


# ----------------------------------------------------------------------------- exact re-derivation
def _state(case: dict) -> tuple[list, list[tuple[int, int]], int]:
    R = [X.matrix(r) for r in case["R"]]
    edges = [(int(a) - 1, int(b) - 1) for a, b in case["network"]["edges"]]
    return R, edges, int(case["network"]["n"])


def _ordered(edges: list[tuple[int, int]]) -> list[tuple[int, int]]:
    return [(a, b) for a, b in edges] + [(b, a) for a, b in edges]


def _lambda_min(M: list) -> Fraction:
    """lambda_min(M + M^T) of a rotation M: the eigenvalues are 2, 2 cos(theta), 2 cos(theta) = tr M - 1."""
    return min(Fraction(2), X.trace(M) - 1)


def _holds(outcome: str, case: dict) -> bool:
    """Whether ``outcome`` is what the exact arithmetic gives for the object ``case`` (module docstring)."""
    R, edges, n = _state(case)
    rep = recompute(case)
    if outcome == "refutes":
        return exact_violation(rep, case["refutes"])
    if outcome == "at_rest":
        return rep.all_torques_zero and case["history"] == "rest" and all(v == ["0", "0", "0"] for v in case["w"])
    if outcome == "edges_zero":
        return all(X.norm2(X.vector(sv)) == 0 for sv in rep.edge_skew_vee.values())
    if outcome == "not_a_tree":
        return len(edges) >= n
    if outcome == "assumption_fails":
        return any(not X.spd_by_minors(X.add(M, X.transpose(M)))["positive_definite"]
                   for M in (X.matmul(X.transpose(R[l]), R[i]) for i in range(n) for l in range(n)))  # noqa: E741
    if outcome == "eq25_sums":
        terms = X.eq25_terms(R, edges).values()
        return sum(a for a, _ in terms) == sum(b for _, b in terms)
    if outcome == "eq26_sums":
        lhs = sum(X.trace(X.matmul(X.transpose(R[l]), R[j])) for i, j in _ordered(edges) for l in range(n))  # noqa: E741
        rhs = sum(X.trace(X.matmul(X.transpose(R[l]), R[i])) for i, j in _ordered(edges) for l in range(n))  # noqa: E741
        return lhs == rhs
    if outcome == "eq27_zero":
        return X.eq27_sum(R, edges, "a") == 0
    if outcome == "eq28_holds":
        sums = [X.zero_vector() for _ in range(n)]
        for i, j in _ordered(edges):
            sums[i] = X.add(sums[i], X.skew_vee(X.matmul(X.transpose(R[j]), R[i])))
        lhs = sum(X.dot(X.skew_vee(X.matmul(X.transpose(R[l]), R[i])), sums[i]) for i in range(n)  # noqa: E741
                  for l in range(n))  # noqa: E741
        rhs = Fraction(1, 4) * sum(_lambda_min(X.matmul(X.transpose(R[l]), R[i]))
                                   * (3 - X.trace(X.matmul(X.transpose(R[j]), R[i])))
                                   for i, j in _ordered(edges) for l in range(n))  # noqa: E741
        return lhs >= rhs
    raise KeyError(outcome)


# ----------------------------------------------------------------------------- the table against the ledger
def test_every_paper_claim_has_an_entry():
    assert set(AS_WORDED) == set(PAPER_ORDER)
    assert {t.outcome for e in AS_WORDED.values() for t in e.tried} <= set(OUTCOMES)


def test_a_claim_whose_words_quantify_was_tried_against_an_exact_object():
    claims = {c.id: c for c in all_claims()}
    for cid, e in AS_WORDED.items():
        assert claims[cid].source == "paper", cid
        assert e.quantifies or e.note, f"{cid}: say what the words quantify over, or what instead"
        if e.quantifies:
            assert e.tried, f"{cid} quantifies over {e.quantifies} but no exact object was tried"
        words = f" {claims[cid].statement} {claims[cid].latex} "
        if any(w in words for w in QUANTIFIER_WORDS) and not e.quantifies:
            assert e.note, f"{cid}: its words quantify; the entry must say over what"


@pytest.mark.parametrize("cid", sorted(AS_WORDED))
def test_each_try_is_what_exact_arithmetic_gives(cid):
    for t in AS_WORDED[cid].tried:
        assert _holds(t.outcome, _object(t.obj)), (cid, t)


def test_no_object_is_listed_twice_for_a_claim():
    for cid, e in AS_WORDED.items():
        assert len({t.obj for t in e.tried}) == len(e.tried), cid


def test_the_outcomes_discriminate():
    """Each outcome can come out false (a check that cannot fail is a defect): on the wrong object, or on the
    synchronized state (every R_i = I on the path)."""
    path, ring = _object(PATH3), _object(RING4)
    synced = {**path, "R": [X.as_strings(X.identity())] * 3}
    assert not _holds("not_a_tree", path) and not _holds("edges_zero", ring)
    assert not _holds("refutes", synced) and not _holds("assumption_fails", synced)
    assert _holds("at_rest", synced) and _holds("eq28_holds", synced)
    turned = {**path, "R": [X.as_strings(X.identity()), X.as_strings(X.axis_turn((0, 0, 1), 0, 1)),
                            X.as_strings(X.identity())]}     # a 90 deg edge: the torques are not 0
    assert not _holds("at_rest", turned)


REFUTED = sorted(cid for cid, e in AS_WORDED.items() if any(t.outcome == "refutes" for t in e.tried))


@pytest.fixture(scope="module")
def refuted_rows():
    """The ledger rows of the claims the table says are refuted. ``long_delays`` (the generic evidence of the
    conclusion claims) is handed in as None: the as-worded decision precedes any use of it, and a fallback
    would crash on None, read ``error`` and fail this test."""
    claims = {c.id: c for c in all_claims()}
    return {cid: run_claim(claims[cid], QUICK, {"long_delays": None}) for cid in REFUTED}


def test_refuted_claims_are_violated_exactly_by_the_object(refuted_rows):
    assert REFUTED == ["conclusion.any_delay", "conclusion.stable", "proof.tree.all_pairs", "theorem1"]
    replay = replayers()[EQ_KIND]
    for cid in REFUTED:
        r = refuted_rows[cid]
        assert r.verdict == "violated" and r.certificate == "exact", (cid, r.message)
        ce = r.counterexample
        assert ce["kind"] == EQ_KIND and replay(ce)["violated"], cid
        first = next(t.obj for t in AS_WORDED[cid].tried if t.outcome == "refutes")
        assert ce["network"]["name"] == _object(first)["network"]["name"], cid
        tried = r.details.get("as_worded")
        if tried is not None:      # a claim that tries several objects records each
            named = {t["network"] for t in tried if t["refutes"]}
            assert {_object(t.obj)["network"]["name"] for t in AS_WORDED[cid].tried if t.outcome == "refutes"} \
                <= named, cid


def test_one_counterexample_refutes_four_paper_claims(refuted_rows):
    cx = counterexample_counts(refuted_rows.values())
    assert cx["rows"] == 4 and cx["distinct"] == 1
    assert sorted(cx["shared"][0]) == REFUTED


# ----------------------------------------------------------------------------- the summary counts
def test_check_cli_counts_distinct_counterexamples(capsys):
    from attsync_verify.cli import main

    assert main(["check", "theorem1", "proof.tree.all_pairs", "--level", "quick"]) == 0
    out = capsys.readouterr().out
    assert "2 claims: 2 violated (2 exact), 1 distinct counterexample" in out
    assert "counterexamples: 2 violated rows, 1 distinct counterexamples; one counterexample refutes several claims: " \
           "theorem1, proof.tree.all_pairs" in out


def test_report_page_counts_distinct_counterexamples(refuted_rows):
    from attsync_verify.ledger.schema import REPORT_SCHEMA_VERSION
    from attsync_verify.report.render import render_html

    rows = [r.as_dict() for r in refuted_rows.values()]
    cx = counterexample_counts(rows)
    doc = {"schema_version": REPORT_SCHEMA_VERSION, "kind": "attsync-verify-report",
           "header": {"citation": "c", "toolkit_version": "0", "date": "d", "summary": {"violated": 4}, "budget": {},
                      "machine": {}, "counterexamples": cx, "distinct_counterexamples": cx["distinct"]},
           "ledger": {"claims": rows}, "sections": [], "reproducibility": {}}
    html = render_html(doc)
    assert "<th>distinct counterexamples</th>" in html
    assert '<p id="counterexamples">4 violated rows rest on 1 distinct counterexamples' in html
    para = html[html.index('<p id="counterexamples">'):]
    para = para[:para.index("</p>")]
    assert all(f"<code>{c}</code>" in para for c in REFUTED)
