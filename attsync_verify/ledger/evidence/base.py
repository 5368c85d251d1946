"""The evidence layer's machinery: kinds of evidence, frozen containers, and computing a set of
evidence once per budget.

*Evidence* is the expensive shared work behind the ledger's verdicts and the report's sections:
the paper's runs, the runs on every 6-node tree, the bounded searches, the sampled functional
runs, the stability charts. Each kind is an :class:`EvidenceKind` with a name (a Python
identifier), a ``compute(budget, progress, *, <its requirements>)`` function and the names of the
kinds it needs. A claim or a section declares the evidence it needs (``Claim.requires``, a
section's ``REQUIRES``); the planner (:mod:`attsync_verify.ledger.planner`) computes every needed
kind once per budget with :func:`gather` and hands each check the objects it asked for, as
keyword arguments of the same names. Nothing is cached in a module: evidence lives as long as the
mapping :func:`gather` returns.

Evidence objects are frozen dataclasses; what they hold is frozen too (:func:`freeze`: dicts
become :class:`FrozenDict`, lists tuples, arrays read-only), so a check cannot change what
another check or a section will read.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass
from typing import Any, NoReturn

import numpy as np

from ..budget import Budget

__all__ = ["EvidenceKind", "FrozenDict", "FrozenList", "freeze", "closure", "gather", "EvidenceError"]


class EvidenceError(KeyError):
    """An unknown evidence kind, or a cycle among kinds' requirements."""


class FrozenDict(dict):
    """A ``dict`` that refuses every mutation (and pickles as a plain mapping).

    >>> d = FrozenDict({"a": 1})
    >>> d["a"]
    1
    >>> d["b"] = 2
    Traceback (most recent call last):
    ...
    TypeError: evidence is frozen: cannot set 'b'
    """

    def _refuse(self, *_args: object, **_kwargs: object) -> NoReturn:  # one message for every mutator
        raise TypeError("evidence is frozen: cannot modify it")

    def __setitem__(self, key: object, value: object) -> NoReturn:
        raise TypeError(f"evidence is frozen: cannot set {key!r}")

    __delitem__ = _refuse
    clear = _refuse
    pop = _refuse
    popitem = _refuse
    setdefault = _refuse
    update = _refuse
    __ior__ = _refuse

    def __reduce__(self) -> tuple[type[FrozenDict], tuple[dict[Any, Any]]]:
        return (FrozenDict, (dict(self),))

    # frozen containers are hashable only by identity; dict declares itself unhashable (__hash__ = None),
    # which mypy reads as an incompatible override
    def __hash__(self) -> int:  # type: ignore[override]
        return id(self)


class FrozenList(tuple):
    """A frozen list: a ``tuple`` that prints (and so formats into messages) like the list it was.

    >>> FrozenList([1, 2])
    [1, 2]
    """

    def __repr__(self) -> str:
        return repr(list(self))

    __str__ = __repr__


def freeze(x: Any) -> Any:
    """A deep, frozen copy of plain data: dicts -> :class:`FrozenDict`, lists -> :class:`FrozenList`,
    tuples -> tuples, numpy arrays -> read-only copies; anything else unchanged.

    >>> f = freeze({"runs": [1, 2], "pair": (0, 1), "R": np.eye(2)})
    >>> f["runs"], f["pair"], f["R"].flags.writeable
    ([1, 2], (0, 1), False)
    """
    if isinstance(x, FrozenDict):
        return x
    if isinstance(x, dict):
        return FrozenDict({k: freeze(v) for k, v in x.items()})
    if isinstance(x, FrozenList):
        return x
    if isinstance(x, list):
        return FrozenList(freeze(v) for v in x)
    if isinstance(x, tuple) and not hasattr(x, "_fields"):
        return tuple(freeze(v) for v in x)
    if isinstance(x, np.ndarray):
        if not x.flags.writeable and x.base is None:
            return x
        y = np.array(x, copy=True)
        y.flags.writeable = False
        return y
    return x


@dataclass(frozen=True)
class EvidenceKind:
    """One kind of evidence.

    Parameters
    ----------
    name : str
        A Python identifier: the keyword under which checks and sections receive it.
    compute : callable
        ``compute(budget, progress, *, <one keyword per name in requires>)`` returning a frozen
        object. ``progress(fraction)`` may be called with fractions in [0, 1].
    requires : tuple of str
        Names of the evidence kinds ``compute`` needs.
    title : str
        One line for the report's timings and for humans.
    cost : float
        Relative cost (seconds at the default level on the development machine), used only to
        schedule the heaviest work first.
    """

    name: str
    compute: Callable[..., Any]
    requires: tuple[str, ...] = ()
    title: str = ""
    cost: float = 1.0

    def __post_init__(self) -> None:
        if not self.name.isidentifier():
            raise ValueError(f"evidence name {self.name!r} must be a Python identifier")


def closure(names: Iterable[str], registry: Mapping[str, EvidenceKind]) -> list[str]:
    """``names`` and everything they require, in an order where requirements come first.

    >>> reg = {"a": EvidenceKind("a", lambda b, p: 1), "b": EvidenceKind("b", lambda b, p, *, a: a, ("a",))}
    >>> closure(["b"], reg)
    ['a', 'b']
    """
    order: list[str] = []
    state: dict[str, int] = {}

    def visit(name: str, path: tuple[str, ...]) -> None:
        if name not in registry:
            raise EvidenceError(f"unknown evidence kind {name!r} (required by {' -> '.join(path) or 'the caller'})")
        if state.get(name) == 2:
            return
        if state.get(name) == 1:
            raise EvidenceError(f"evidence kinds require each other: {' -> '.join(path + (name,))}")
        state[name] = 1
        for dep in registry[name].requires:
            visit(dep, path + (name,))
        state[name] = 2
        order.append(name)

    for n in names:
        visit(n, ())
    return order


def _ignore_progress(_fraction: float) -> None:
    pass


def _progress_of(progress: Callable[[str, float], None], name: str) -> Callable[[float], None]:
    """``progress(name, fraction)`` as the one-argument callback an evidence kind's ``compute`` takes."""
    def report(fraction: float) -> None:
        progress(name, float(fraction))
    return report


def gather(names: Iterable[str], budget: Budget, registry: Mapping[str, EvidenceKind], *,
           have: Mapping[str, Any] | None = None, progress: Callable[[str, float], None] | None = None,
           timings: dict | None = None) -> dict[str, Any]:
    """Compute the evidence ``names`` (and their requirements) once each under ``budget``.

    Parameters
    ----------
    names : iterable of str
    budget : Budget
    registry : mapping of name -> EvidenceKind
    have : evidence already computed (not recomputed)
    progress : ``progress(name, fraction)``
    timings : if given, ``timings[name] = seconds`` is recorded for each kind computed here

    Returns
    -------
    dict
        name -> evidence object, for every name of the closure (including ``have``'s entries).
    """
    out: dict[str, Any] = dict(have or {})
    for name in closure(list(names), registry):
        if name in out:
            continue
        kind = registry[name]
        t0 = time.perf_counter()
        report = _ignore_progress if progress is None else _progress_of(progress, name)
        deps = {d: out[d] for d in kind.requires}
        out[name] = kind.compute(budget, report, **deps)
        if timings is not None:
            timings[name] = time.perf_counter() - t0
    return out
