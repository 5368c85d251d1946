"""Report-section providers, one module each (discovered by :func:`section_modules`).

Each module defines ``SECTION_ID``, ``TITLE``, ``ORDER``, ``REQUIRES``, ``READS`` and
``compute(budget, progress, *, verdicts, **evidence) -> dict`` returning plain JSON data in the
section schema (:class:`attsync_verify.ledger.schema.SectionContent`: values, figures, tables,
verdicts, cases) that ``attsync_verify.report`` renders; the section's prose is the template
``report/templates/sections/<SECTION_ID>.html`` over its ``values``.
"""

from __future__ import annotations


__all__ = ["section_modules"]


def section_modules() -> list:
    """Every section module, sorted by ``ORDER``."""
    import sys

    from ...io import submodules

    return sorted(submodules(sys.modules[__name__]), key=lambda m: (getattr(m, "ORDER", 100), m.SECTION_ID))
