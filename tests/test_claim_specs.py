"""Every claim is one spec (issue 21; docs/contributing.md), and every mutant a spec declares makes its
check give the verdict the mutant expects (DESIGN.md: a check that cannot fail is a defect)."""

from __future__ import annotations

import pytest

from attsync_verify.ledger.claims import CHECK_MODULES, PAPER_ORDER, SOURCES, Budget, Claim, Mutant, all_claims

QUICK = Budget(samples=10, seed=0, level="quick")
CLAIMS = all_claims()
MUTANTS = [(c, m) for c in CLAIMS for m in c.mutants]


def test_ids_are_unique_and_the_paper_comes_first_in_reading_order():
    ids = [c.id for c in CLAIMS]
    assert len(ids) == len(set(ids))
    assert ids[:len(PAPER_ORDER)] == list(PAPER_ORDER)
    assert all(c.source == "paper" for c in CLAIMS[:len(PAPER_ORDER)])
    assert all(c.source in SOURCES for c in CLAIMS)


def test_check_modules_are_listed_explicitly():
    import importlib

    for name in CHECK_MODULES:
        mod = importlib.import_module(f"attsync_verify.ledger.checks.{name}")
        assert all(isinstance(c, Claim) for c in getattr(mod, "CLAIMS", ()))


def test_a_mutant_names_real_verdicts():
    with pytest.raises(ValueError, match="verdicts"):
        Mutant("x", {}, expect=("wrong",))
    with pytest.raises(ValueError, match="verdicts"):
        Mutant("x", {}, expect=())


@pytest.mark.xdist_group("quick")
@pytest.mark.parametrize("claim, mutant", MUTANTS, ids=[f"{c.id}/{m.name}" for c, m in MUTANTS])
def test_every_mutant_makes_its_check_fail(claim, mutant, mutant_run):
    assert claim.check is not None
    res = mutant_run(claim, mutant)
    assert res.verdict in mutant.expect, (f"{claim.id} with mutant {mutant.name!r} ({mutant.why}) gave "
                                          f"{res.verdict}: {res.message[:200]}")
