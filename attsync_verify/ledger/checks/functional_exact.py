"""The exact side of the functional claims' cases: re-deriving the exact right derivative at ``t = 0+`` of
a saved case's ``exact`` record (``attsync-verify replay``). The exact non-rest family itself, its sweep
and its float twins are evidence (``functional_exact``:
:mod:`attsync_verify.ledger.evidence.functional_targets`); the verdict it supports is decided by the sign
test (:func:`attsync_verify.ledger.checks.functional_cases.sign_test`): ``f(0) = 0`` and an exact
``f'(0+) > 0`` give ``violated``, certificate ``exact``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from ...errors import ConfigError
from ..evidence.functional_targets import EXACT_QUANTITIES, ExactBlock, ExactValue, exact_values

__all__ = ["exact_value", "replay_exact"]


def exact_value(block: Mapping[str, Any], quantity: str) -> ExactValue:
    """The exact right derivative at 0+ of ``quantity`` for a stored exact block (a case file's
    ``exact.block``)."""
    if quantity not in EXACT_QUANTITIES:
        raise ConfigError(f"exact quantity must be one of {sorted(EXACT_QUANTITIES)}, got {quantity!r}")
    return exact_values(ExactBlock.from_json(block))[quantity]


def replay_exact(record: Mapping[str, Any], quantity: str) -> dict[str, Any]:
    """What a replay adds for a case with an exact record: the recomputed exact value and its meaning, the
    certificate ``exact`` and the verdict it gives."""
    if not isinstance(record, Mapping) or "block" not in record:
        raise ConfigError("functional-case: the exact record needs its block")
    ex = exact_value(record["block"], quantity)
    return {"exact_value": str(ex.value), "exact_meaning": ex.meaning, "certificate": "exact",
            "verdict": "violated" if ex.positive else "not reproduced"}
