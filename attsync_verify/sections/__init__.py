"""Report-section providers, one module each (discovered by :func:`section_modules`).

Each module defines ``SECTION_ID``, ``TITLE``, ``ORDER`` and
``compute(budget, progress) -> dict`` returning plain JSON data in the section schema
(paragraphs, figures, tables, verdicts, cases) that ``attsync_verify.report`` renders.
"""

from __future__ import annotations

import importlib
import pkgutil

__all__ = ["section_modules"]


def section_modules() -> list:
    """Every section module, sorted by ``ORDER``."""
    mods = []
    for info in pkgutil.iter_modules(__path__):
        if not info.name.startswith("_"):
            mods.append(importlib.import_module(f"{__name__}.{info.name}"))
    return sorted(mods, key=lambda m: (getattr(m, "ORDER", 100), m.SECTION_ID))
