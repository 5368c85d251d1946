"""Every property of the lemma / proof-step checks has a mutant that the SAME check rejects.

Two levels: (1) the budgeted check of each claim spec (:mod:`attsync_verify.ledger.checks.lemmas`,
:mod:`attsync_verify.ledger.checks.proof_steps`), called with each of the spec's ``violated`` mutants, returns
``violated`` with a shrunk, replayable counterexample; (2) hypothesis' ``find`` on the shared predicate of
``attsync_verify.analysis.lemmas`` returns a minimal failing example.
"""

from __future__ import annotations

from fractions import Fraction

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, find, settings
from hypothesis import strategies as st

from attsync_verify.analysis import lemmas as L
from attsync_verify.analysis.symbolic import lemma2_exact_fractions
from attsync_verify.core import so3
from attsync_verify.ledger.checks import lemmas, proof_steps
from attsync_verify.ledger.checks.algebraic import W_REL
from attsync_verify.ledger.claims import replayers
from attsync_verify.testing import strategies

CLAIMS = lemmas.CLAIMS + proof_steps.CLAIMS
#: the claims whose check is a sampled property (or a sympy proof with samples): the paper's version passes,
#: and every declared mutant is caught with a shrunk, replayable counterexample
PROPERTIES = [c for c in CLAIMS if any(m.expect == ("violated",) for m in c.mutants)]
VIOLATED = [(c, m) for c in CLAIMS for m in c.mutants if m.expect == ("violated",)]
#: claims without a mutant, and why: their verdict is violated or conditional already (a counterexample is
#: attached, so the check is seen to fail)
NO_MUTANT = {"proof.eq27.reading_c": "violated, exact"}


def _simple(x) -> bool:
    """Every number 0 or with at most 2 decimals: the greedy shrinker got to it."""
    return all(abs(v * 100 - round(v * 100)) < 1e-9 for v in np.ravel(np.asarray(x, dtype=float)))


@pytest.mark.xdist_group("quick")
@pytest.mark.parametrize("claim, mutant", VIOLATED, ids=[f"{c.id}/{m.name}" for c, m in VIOLATED])
def test_check_rejects_mutant_with_replayable_shrunk_counterexample(claim, mutant, mutant_run):
    res = mutant_run(claim, mutant)   # the session's run (tests/test_claim_specs.py checks the same verdict)
    assert res.verdict == "violated", (claim.id, mutant.name, res.message)
    ce = res.counterexample
    assert ce["kind"] in replayers() and ce["kind"] in claim.replayers
    rep = replayers()[ce["kind"]](ce)
    assert rep.get("violated", rep.get("holds") is False), rep
    assert res.certificate in ("exact", "numerical")
    if ce["kind"] == "algebraic-identity" and claim.id != "proof.eq24.tree":   # equilibria do not survive shrinking
        assert _simple(ce["R"]) and _simple(ce.get("w", 0.0)), ce
    if ce["kind"] == "lemma1-kinematics":
        assert _simple(ce["R_i0"]) and _simple(ce["R_j0"]), ce
        assert _simple(ce["signal_i"]["c0"]) and _simple(ce["signal_j"]["c0"]), ce


@pytest.mark.xdist_group("quick")
def test_paper_version_passes_the_same_check(quick_report):
    rows = {r["claim"]: r for r in quick_report["ledger"]["claims"]}
    for claim in PROPERTIES:
        assert rows[claim.id]["verdict"] in ("proved", "holds-on-samples"), claim.id


def test_every_claim_with_a_property_has_a_mutant():
    assert {c.id for c in CLAIMS if not c.mutants} == set(NO_MUTANT)
    assert {"lemma1.eq5", "lemma1.passivity", "model.eq3", "model.eq4", "model.trace_kinetic", "model.trace_hat",
            "proof.eq17", "lemma2.eq7", "lemma2.eq8", "proof.eq15", "proof.eq26", "proof.eq25", "proof.eq24.tree",
            "proof.eq28"} <= {c.id for c in PROPERTIES}


# ----------------------------------------------------------------------------- hypothesis level
# no `explain` phase: it re-runs the shrunk example hundreds of times and dominates the cost
FIND = settings(max_examples=200, derandomize=True, database=None, deadline=None, phases=(Phase.generate, Phase.shrink),
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def test_find_phi_without_half():
    ex = find(st.tuples(strategies.rotations(), strategies.rotations(), strategies.vectors(), strategies.vectors()),
              lambda a: abs(L.lemma1_constant_sides(a[0], a[1], a[2], a[3], 1.0,
                                                    storage=lambda R: 2 * so3.phi(R))["residual"]) > 1e-6,
              settings=FIND)
    assert np.count_nonzero(ex[2]) + np.count_nonzero(ex[3]) <= 2      # shrunk: one velocity on one axis


def test_find_flipped_sign_in_w_ij():
    flipped = W_REL["flipped_w_ij"]
    ex = find(st.tuples(strategies.rotations(), strategies.rotations(), strategies.vectors(), strategies.vectors()),
              lambda a: L.eq3_residual(*a, w_rel=flipped) > 1e-6, settings=FIND)
    assert np.count_nonzero(ex[2]) == 0                                  # only w_j matters


def test_find_t_over_2_in_eq8():
    ex = find(st.lists(st.integers(-3, 3), min_size=1, max_size=3),
              lambda c: not lemma2_exact_fractions([[c]], [[c]], 1, factor8=Fraction(1, 2))["eq8_holds"], settings=FIND)
    assert len(ex) == 1 and abs(ex[0]) == 1


def test_find_directed_graph_in_eq15():
    ex = find(strategies.network_configurations(max_n=4),
              lambda c: abs(np.subtract(*L.eq15_sides(c[1], c[2], L.directed_pairs(c[0])))) > 1e-6, settings=FIND)
    assert ex[0].n <= 3 and ex[0].is_tree                                # shrunk to a tiny tree


def test_find_lambda_max_in_eq28():
    ex = find(strategies.network_configurations(max_n=4),
              lambda c: np.subtract(*L.eq28_sides(c[1], L.ordered_pairs(c[0]), eigenvalue="max")[:2]) < -1e-6,
              settings=FIND)
    assert ex[0].n == 2


def test_find_directed_graph_in_eq26():
    ex = find(strategies.network_configurations(max_n=4),
              lambda c: abs(np.subtract(*L.eq26_sides(c[1], L.directed_pairs(c[0]))[:2])) > 1e-6, settings=FIND)
    assert ex[0].n == 3                                                  # two edges are needed (one cancels)


def test_find_coefficient_one_in_the_conclusion_of_eq28():
    """The property test_eq28_conclusion_bounds_every_edge_by_the_node_sums with (28)'s 1/4 replaced by 1."""
    ex = find(strategies.network_configurations(cone=0.7, max_n=4),
              lambda c: (lambda g: g[0] > g[1] * (1 + 1e-9) + 1e-12)(
                  L.eq28_conclusion_bounds(c[1], L.ordered_pairs(c[0]), c[0].n, coefficient=1.0)), settings=FIND)
    assert ex[0].n >= 2


def test_find_edges_only_margin_in_the_equilibria_property():
    """The property test_equilibria_meeting_theorem2_assumption_are_synchronized with Theorem 2's margin
    taken over the edges only (a mutant): a twisted ring is then 'admissible' and not synchronized."""
    from attsync_verify.analysis.theorem2 import pair_margins

    def fails(eq):
        net, R, _ = eq
        pr = L.ordered_pairs(net)
        gap = np.max(3.0 - np.trace(R[pr[1]].swapaxes(-1, -2) @ R[pr[0]], axis1=-2, axis2=-1))
        edges_only = pair_margins(R)[net.edges[:, 0], net.edges[:, 1]].min()
        return gap > 1e-9 and edges_only > 1e-9

    ex = find(strategies.equilibria(), fails, settings=FIND)
    assert ex[2] == "twisted-ring"


def test_eq4_residual_mutant_and_independence():
    """eq4_residual compares skew / skew_vee of exp(theta n) with Rodrigues' closed form: the sine mutant is
    caught by BOTH halves (so the first half no longer compares skew with its own definition)."""
    n, th = np.array([0.0, 0.6, 0.8]), np.float64(1.1)
    assert L.eq4_residual(n, th) < 1e-14
    R = so3.exp(th * n)
    half1 = np.max(np.abs(so3.skew(R) - th * so3.hat(n)))     # with theta in place of sin(theta)
    assert half1 > 0.1 and L.eq4_residual(n, th, sine=lambda x: x) >= half1 - 1e-15
