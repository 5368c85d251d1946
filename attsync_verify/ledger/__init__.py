"""The claim ledger: every claim with its source, check, evidence and verdict (:mod:`.claims`,
:mod:`.checks`), the shared evidence computed once per budget (:mod:`.evidence`), the report's
computed sections (:mod:`.sections`), the planner that runs them (:mod:`.planner`), budgets
(:mod:`.budget`) and the report document's schema (:mod:`.schema`).

Importing this package imports nothing heavy: the renderer reads :mod:`.schema` from here.
"""

__all__ = ["budget", "claims", "checks", "evidence", "sections", "planner", "schema"]
