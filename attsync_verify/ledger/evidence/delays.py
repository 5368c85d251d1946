"""Evidence for the per-link delay findings (issue 22): the sympy assembly of dW/dt with per-link delays.

One kind, ``symbolic_dW_per_link`` (:class:`~attsync_verify.ledger.evidence.symbolic.StepRecord`), from
:func:`attsync_verify.analysis.symbolic.functional.dW_per_link_step` with the derived split of the rule; the
same at every budget level.
"""

from __future__ import annotations

from collections.abc import Callable

from ..budget import Budget
from .base import EvidenceKind
from .symbolic import COST, StepRecord

__all__ = ["DW_PER_LINK", "KINDS"]

#: the evidence kind of the per-link assembly
DW_PER_LINK = "symbolic_dW_per_link"


def _compute_dW_per_link(budget: Budget, progress: Callable[[float], None]) -> StepRecord:
    del budget, progress  # one exact step, the same at every level
    from ...analysis.symbolic.functional import dW_per_link_step  # sympy: imported only when it runs

    return StepRecord.from_record(dW_per_link_step("young"))


KINDS = (EvidenceKind(DW_PER_LINK, _compute_dW_per_link, title="sympy assembly of dW/dt with per-link delays",
                      cost=5 * COST),)
