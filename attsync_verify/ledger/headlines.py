"""The findings the report page opens with: a table of questions and the claims that answer them.

Only the choice is written here: each row names a claim and the section that shows its evidence;
the verdict, the certificate and the message come from the claim's ledger row when the page is
built, so a finding can never say more than its check measured. The question is phrased so that
any verdict answers it.

To feature a claim, add a :class:`Headline` row (the order is the page's order). Rows whose claim
is not in the ledger (not yet written, or not selected) are left out; the page shows at most
:data:`MAX_FINDINGS`, and at least :data:`MIN_FINDINGS` are expected of a full report (a test
holds the built-in table to that).

>>> [h.claim for h in HEADLINES][:2]
['theorem1', 'proof.eq23']
>>> [f["claim"] for f in findings({"simulation.sim1"}, {"simulation"})]
['simulation.sim1']

The summary counts violated rows and the distinct counterexamples behind them (:func:`counterexample_counts`):
two claims refuted by one object (``theorem1`` and ``proof.tree.all_pairs``, both by the antipodal path 1-2-3)
are two rows and one counterexample.
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

__all__ = ["Headline", "HEADLINES", "MIN_FINDINGS", "MAX_FINDINGS", "findings", "counterexample_key",
           "counterexample_counts"]

MIN_FINDINGS = 5
MAX_FINDINGS = 10


@dataclass(frozen=True)
class Headline:
    """A featured claim: ``question`` (answered by the claim's verdict) and ``section``, the id of the
    report section that shows its evidence (None: the ledger row is the evidence)."""

    claim: str
    question: str
    section: str | None = None


#: The featured findings, in page order: the paper's own claims first, then what the toolkit found.
HEADLINES: tuple[Headline, ...] = (
    Headline("theorem1", "Does Theorem 1 hold as worded (skew_vee(R_j^T R_i) -> 0 for all i, j on a tree)?"),
    Headline("proof.eq23", "Is the proof's 'finite increment theorem' step (23) correct as printed?"),
    Headline("simulation.sim1", "Does the paper's first simulation (K_D,i = 0, Fig. 2) fail to synchronize?",
             "simulation"),
    Headline("functional.monotone", "Is the functional V of (13) non-increasing along every trajectory?",
             "functional"),
    Headline("functional.W_monotone", "Does the corrected functional W decrease for every initial history?",
             "functional"),
    Headline("certificates.soundness", "Does W(0) below a certificate's threshold guarantee synchronization "
             "before any run?", "certificates"),
    Headline("theorem2.without_assumption", "Can Theorem 2's positive-definiteness assumption be dropped?",
             "theorem2"),
    Headline("cyclic.smallest_stable_twisted", "On which rings is an unsynchronized (twisted) equilibrium locally "
             "stable, where its linearization decides, for the twist axis e_z?", "cyclic"),
    Headline("stability.kd0_destabilizes", "Is synchronization locally unstable with K_D,i = 0 at T = 1 s?",
             "stability"),
    Headline("stability.conservatism", "How conservative is Theorem 1's gain rule K_D,i >= T k_P |N_i| I?",
             "stability"),
)


def findings(claims: Iterable[str], sections: Iterable[str], *, table: tuple[Headline, ...] = HEADLINES) -> list[dict]:
    """The report's ``findings`` rows: the rows of ``table`` whose claim is in ``claims`` (at most
    :data:`MAX_FINDINGS`), each ``{"claim", "question", "section"}`` with ``section`` None when
    that section is not in ``sections``."""
    have, secs = set(claims), set(sections)
    out = [{"claim": h.claim, "question": h.question, "section": h.section if h.section in secs else None}
           for h in table if h.claim in have]
    return out[:MAX_FINDINGS]


#: the fields of a saved case that name who wrote it, not what the object is
_WHO = ("claim",)


def _field(row: Any, name: str) -> Any:
    return row.get(name) if isinstance(row, Mapping) else getattr(row, name, None)


def counterexample_key(counterexample: Mapping[str, Any]) -> str:
    """What identifies a counterexample: its case without the claim that saved it (canonical JSON). Two rows
    whose cases differ only in ``claim`` rest on one object.

    >>> counterexample_key({"kind": "k", "claim": "a", "R": [1]}) == counterexample_key({"kind": "k", "claim": "b",
    ...                                                                                   "R": [1]})
    True
    """
    return json.dumps({k: v for k, v in counterexample.items() if k not in _WHO}, sort_keys=True, default=str)


def counterexample_counts(rows: Iterable[Any], sources: Iterable[str] = ("paper", "reading", "finding")) -> dict:
    """The violated rows of a ledger and the distinct counterexamples behind them, per source and in all:
    ``{"by_source": {source: {"rows", "distinct"}}, "rows", "distinct", "shared": [[claim, ...], ...]}``, with
    ``shared`` listing the groups of claims (two or more) refuted by one counterexample. ``rows`` are ledger rows
    (:class:`~attsync_verify.ledger.schema.LedgerRow`) or their JSON dicts.

    >>> rows = [{"claim": c, "source": "paper", "verdict": "violated", "counterexample": {"kind": "k", "claim": c}}
    ...         for c in ("theorem1", "proof.tree.all_pairs")]
    >>> c = counterexample_counts(rows)
    >>> c["rows"], c["distinct"], c["shared"]
    (2, 1, [['theorem1', 'proof.tree.all_pairs']])
    """
    groups: dict[str, list[tuple[str, str]]] = {}
    for r in rows:
        ce = _field(r, "counterexample")
        if _field(r, "verdict") != "violated" or not isinstance(ce, Mapping):
            continue
        groups.setdefault(counterexample_key(ce), []).append((str(_field(r, "claim")),
                                                              str(_field(r, "source") or "paper")))
    by_source = {}
    for src in sources:
        keys = [k for k, members in groups.items() if any(s == src for _, s in members)]
        by_source[src] = {"rows": sum(1 for k in keys for _, s in groups[k] if s == src), "distinct": len(keys)}
    return {"by_source": by_source, "rows": sum(len(m) for m in groups.values()), "distinct": len(groups),
            "shared": [[c for c, _ in members] for members in groups.values() if len(members) > 1]}
