"""No verdict depends on the seed (DESIGN.md, issue 20): the quick verdicts of seeds 0..5 agree.

The full ledger at six seeds does not fit the suite's time (``thorough``); the fast test holds the claims
whose verdict rests on random draws (their evidence is drawn from the seed's streams): the runs on random
trees (``theorem1.generic``), the cone starts of the Theorem 2 search (``theorem2``) and the runs on trees
behind the Barbalat chain and (22)-(24) (``convergence_runs``), where a slow run used to reach its horizon
unsettled at some seeds and is now extended by its linearization's decay time.

The fast test re-draws seeds 1 and 5: the seeds at which issue 20 saw these verdicts move (``proof.eq22`` and
``proof.eq24`` inconclusive at seeds 1 and 5, ``proof.barbalat.w_to_0`` and ``.dw_to_0`` at seed 5). Seed 0 is
the gold report's own: ``tests/test_gold_report.py::test_quick_report_matches_its_gold`` holds every quick
verdict of seed 0 (these claims' among them) to the gold in the default tier. Seeds 2..4 (and every claim at
seeds 0..5) run under ``--thorough``, which CI runs too.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from attsync_verify.ledger.budget import Budget
from attsync_verify.ledger.claims import all_claims, run_claims

SEEDS = range(6)
#: the seeds the fast test re-draws: the two at which issue 20 saw verdicts move (seed 0 is the gold's, held
#: verdict by verdict by test_gold_report.py; the other seeds run under --thorough)
FAST_SEEDS = (1, 5)
#: the evidence kinds drawn from the seed's random streams that the fast test re-draws
RANDOM_EVIDENCE = frozenset({"theorem1_random_trees", "search_assumption", "convergence_runs"})
#: the quick report of seed 0 (regenerated with the code: tests/regenerate_gold.py)
GOLD = Path(__file__).parent / "data" / "gold_quick_report.json"


def _differ(claims: list, seed: int) -> dict[str, tuple[str, str]]:
    """The claims whose quick verdict at ``seed`` differs from the gold report's (seed 0): id -> (gold, seed's)."""
    gold = json.loads(GOLD.read_text())["ledger"]["claims"]
    got = {r.claim: r.verdict for r in run_claims(claims, Budget(samples=10, seed=seed, level="quick"))}
    return {c.id: (gold[c.id]["verdict"], got[c.id]) for c in claims if gold[c.id]["verdict"] != got[c.id]}


def random_draw_claims() -> list:
    """The claims whose evidence is drawn from the seed's random streams (:data:`RANDOM_EVIDENCE`)."""
    return [c for c in all_claims() if c.check is not None and RANDOM_EVIDENCE & set(c.requires)]


def test_the_random_draw_claims_are_the_ones_the_issue_names():
    ids = {c.id for c in random_draw_claims()}
    assert {"theorem1.generic", "theorem2", "proof.eq22", "proof.eq24", "proof.barbalat.w_to_0",
            "proof.barbalat.dw_to_0"} <= ids


@pytest.mark.parametrize("seed", FAST_SEEDS)
def test_the_random_draw_claims_read_at_each_seed_as_at_seed_0(seed):
    assert not _differ(random_draw_claims(), seed)


@pytest.mark.thorough
@pytest.mark.parametrize("seed", SEEDS)
def test_every_quick_verdict_reads_at_each_seed_as_at_seed_0(seed):
    assert not _differ([c for c in all_claims() if c.check is not None], seed)
