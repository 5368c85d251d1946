"""Every ``proved`` row has a mutant that breaks it (issue 20, "proofs where proofs exist; no tautology counts";
DESIGN.md: a check that cannot fail is a defect, a residual that is zero by construction is not a proof).

For each row of the session's quick report whose verdict is ``proved``, its claim's spec declares at least one
mutant that does not expect ``proved``, and running those mutants (the session's ``mutant_run``, shared with
tests/test_claim_specs.py, which checks each mutant's verdict against its ``expect``) gives a verdict other than
``proved``. The proofs behind the rows of issue 20 are also altered at the source, step by step: each altered
statement makes its sympy record fail.
"""

from __future__ import annotations

import pytest

from attsync_verify.ledger.claims import all_claims

CLAIMS = {c.id: c for c in all_claims()}


def _breaking(claim):
    return [m for m in claim.mutants if "proved" not in m.expect]


@pytest.mark.xdist_group("quick")
def test_every_proved_row_has_a_mutant_that_breaks_it(quick_report, mutant_run):
    proved = [r["claim"] for r in quick_report["ledger"]["claims"] if r["verdict"] == "proved"]
    assert proved
    without = [cid for cid in proved if not _breaking(CLAIMS[cid])]
    assert not without, f"proved rows without a breaking mutant: {without}"
    still = []
    for cid in proved:
        claim = CLAIMS[cid]
        for m in _breaking(claim):
            res = mutant_run(claim, m)
            if res.verdict == "proved":
                still.append((cid, m.name))
    assert not still, f"mutants that leave the row proved: {still}"


#: the proofs of issue 20 and the rows that read them (each record must be proved, and fail when altered)
ISSUE20_ROWS = ("proof.eq24.tree", "proof.eq24.tree.enumerated", "proof.eq28", "proof.eq28.conclusion",
                "proof.eq18.rest", "proof.eq20.rest", "functional.W_monotone", "functional.W_monotone.sum_rule",
                "functional.dW_symbolic", "certificates.chain.kP_U_le_W", "certificates.chain.jensen",
                "certificates.chain.clipping", "certificates.chain.ball_lemma", "certificates.chain.limit_23")


def test_the_issue20_rows_declare_a_breaking_mutant():
    for cid in ISSUE20_ROWS:
        assert _breaking(CLAIMS[cid]), cid


@pytest.mark.parametrize("name", ["certificates.kP_U_le_W", "certificates.jensen", "certificates.clipping",
                                  "certificates.ball_lemma", "certificates.limit_23"])
def test_each_chain_record_is_proved_and_fails_when_altered(name):
    from attsync_verify.analysis.symbolic.chain import CHAIN_PROOFS

    assert CHAIN_PROOFS[name]()["verdict"] == "proved"
    assert CHAIN_PROOFS[name](mutated=True)["verdict"] == "inconclusive"


def test_each_mutable_dW_step_is_proved_and_fails_when_altered():
    from attsync_verify.analysis.symbolic.functional import MUTATIONS, dW_step

    for name in MUTATIONS:
        assert dW_step(name)["residual"] == "0", name
        assert dW_step(name, mutated=True)["residual"] != "0", name


def test_the_tree_and_eq28_proofs_fail_when_altered():
    from attsync_verify.analysis.symbolic.steps import eq28_term
    from attsync_verify.analysis.symbolic.trees import tree_induction, tree_ranks

    assert tree_induction()["verdict"] == "proved"
    assert tree_induction(cycles=1)["verdict"] == "inconclusive"          # the leaf step needs a tree
    assert eq28_term()["verdict"] == "proved"
    assert eq28_term(eigenvalue="max")["verdict"] == "inconclusive"
    ranks = tree_ranks(max_nodes=7)
    assert ranks["first_failure"] is None and ranks["counts"] == {2: 1, 3: 1, 4: 2, 5: 3, 6: 6, 7: 11}
    assert tree_ranks(max_nodes=4, extra_edge=True)["first_failure"]["rank"] == 2


def test_no_node_term_is_zero_by_construction():
    """The node term of (14)/(16) is derived from (2) (what is left is the gyroscopic work): with a wrong damping
    on the right side it does not vanish; kv_symmetry is a re-indexing that fails for a directed graph."""
    from attsync_verify.analysis.symbolic.functional import dW_step
    from attsync_verify.analysis.symbolic.ring import Ctx, hat, is_zero
    from attsync_verify.analysis.symbolic.steps import _node_term

    c = Ctx([], ["Gi", "Hi"], ["wi"])
    assert is_zero(_node_term(c, "i"))
    wi, G = c.vector("wi"), c.generic("Gi")
    Hg = c.generic("Hi")
    wrong = wi.dot(hat((Hg + Hg.T) / 2 * wi) * wi - G * wi) - wi.dot(G * wi) * (-2)   # rhs with 2 G_i
    assert not is_zero(wrong)
    assert dW_step("kv_symmetry", mutated=True)["residual"] != "0"
