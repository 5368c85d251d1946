"""Report-section providers, one module each (discovered by :func:`section_modules`).

Each module defines ``SECTION_ID``, ``TITLE``, ``ORDER``, ``REQUIRES``, ``READS`` and
``compute(budget, progress, *, verdicts, **evidence) -> dict`` returning plain JSON data in the
section schema (:class:`attsync_verify.ledger.schema.SectionContent`: values, figures, tables,
verdicts, cases) that ``attsync_verify.report`` renders; the section's prose is the template
``report/templates/sections/<SECTION_ID>.html`` over its ``values``.
"""

from __future__ import annotations

__all__ = ["section_modules"]


def section_modules(report: str = "paper") -> list:
    """Every section module of the given report, sorted by ``ORDER``.

    A module's ``REPORT`` says which report it belongs to: ``"paper"`` (the default, the
    verification report) or ``"scenario"`` (``report --scenario``, whose evidence is built for
    one user's system and so never joins the paper's report).
    """
    import sys

    from ...io import submodules

    mods = [m for m in submodules(sys.modules[__name__]) if getattr(m, "REPORT", "paper") == report]
    return sorted(mods, key=lambda m: (getattr(m, "ORDER", 100), m.SECTION_ID))
