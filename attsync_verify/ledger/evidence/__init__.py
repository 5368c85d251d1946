"""The evidence layer: the expensive shared work behind the verdicts and the report, typed and frozen,
computed once per budget and handed to the checks and sections that declare it.

:func:`registry` lists every built-in kind (an explicit list of modules, not a discovery by file
name); :func:`gather` computes a set of kinds with their requirements. See :mod:`.base`.
"""

from __future__ import annotations

from .base import EvidenceError, EvidenceKind, FrozenDict, FrozenList, closure, freeze, gather

__all__ = ["EvidenceError", "EvidenceKind", "FrozenDict", "FrozenList", "closure", "freeze", "gather", "registry",
           "MODULES"]

#: The modules whose ``KINDS`` make up the built-in registry.
MODULES = ("simulation", "searches", "theorem2", "functional", "functional_targets", "stability", "convergence",
           "conclusion", "cyclic", "certificates", "symbolic", "delays", "random_trees")


def registry() -> dict[str, EvidenceKind]:
    """Every built-in evidence kind by name."""
    import importlib

    out: dict[str, EvidenceKind] = {}
    for name in MODULES:
        mod = importlib.import_module(f"{__name__}.{name}")
        for kind in mod.KINDS:
            if kind.name in out:
                raise ValueError(f"evidence kind {kind.name!r} is defined twice")
            out[kind.name] = kind
    return out
