"""Test support for users' own property suites: hypothesis strategies of the paper's objects
(:mod:`.strategies`). Needs hypothesis (the ``test`` extra); the runtime never imports this package.
"""

__all__ = ["strategies"]
