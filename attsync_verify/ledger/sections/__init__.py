"""Report-section providers, one module each (discovered by :func:`section_modules`).

Each module defines ``SECTION_ID``, ``TITLE``, ``ORDER`` and
``compute(budget, progress) -> dict`` returning plain JSON data in the section schema
(paragraphs, figures, tables, verdicts, cases) that ``attsync_verify.report`` renders.
"""

from __future__ import annotations


__all__ = ["section_modules"]


def section_modules() -> list:
    """Every section module, sorted by ``ORDER``."""
    import sys

    from ...io import submodules

    return sorted(submodules(sys.modules[__name__]), key=lambda m: (getattr(m, "ORDER", 100), m.SECTION_ID))
