"""MathML of sympy expressions (sympy's presentation printer), for the report.

The report's renderer never imports sympy: a producer (a report section) calls these functions and
stores the MathML string in its ``values``; the page's template shows it with the renderer's
``mathml`` filter, which re-checks the markup against a MathML whitelist.

>>> import sympy as sp
>>> to_mathml(sp.Symbol("x") ** 2)
'<math xmlns="http://www.w3.org/1998/Math/MathML" display="inline"><msup><mi>x</mi><mn>2</mn></msup></math>'
"""

from __future__ import annotations

import html.entities
import re
from typing import Any

import sympy as sp  # type: ignore[import-untyped]  # sympy ships no type information
from sympy.printing.mathml import mathml  # type: ignore[import-untyped]  # sympy ships no type information

__all__ = ["to_mathml", "characteristic_matrix", "characteristic_matrix_mathml"]

_NAMED = re.compile(r"&([A-Za-z][A-Za-z0-9]*);")
_XML_ENTITIES = {"lt", "gt", "amp", "quot", "apos"}


def _numeric_entities(markup: str) -> str:
    """HTML named entities (sympy writes ``&dd;``, ``&InvisibleTimes;``) as numeric references, so
    the markup is plain XML."""
    def sub(m: re.Match[str]) -> str:
        name = m.group(1)
        if name in _XML_ENTITIES:
            return m.group(0)
        text = html.entities.html5.get(name + ";")
        return "".join(f"&#x{ord(ch):X};" for ch in text) if text else m.group(0)

    return _NAMED.sub(sub, markup)


def to_mathml(expr: Any, *, display: str = "inline") -> str:
    """A sympy expression as one ``<math>`` element (presentation MathML, XML entities only).

    Parameters
    ----------
    expr : sympy expression (or anything ``sympy.sympify`` accepts)
    display : "inline" or "block"

    Returns
    -------
    str
        ``<math xmlns="http://www.w3.org/1998/Math/MathML" display="...">...</math>``
    """
    if display not in ("inline", "block"):
        raise ValueError(f"display must be 'inline' or 'block', got {display!r}")
    body = _numeric_entities(mathml(sp.sympify(expr), printer="presentation"))
    return f'<math xmlns="http://www.w3.org/1998/Math/MathML" display="{display}">{body}</math>'


class _DelayFactor(sp.Function):
    """``exp(x)`` kept as the factor ``e^{x}`` when printed (sympy would fold ``exp(-sT)`` into a
    denominator, which reads oddly in front of a matrix)."""

    def _mathml_presentation(self, printer):  # sympy's printmethod hook
        return printer._print(sp.exp(self.args[0]))


class _Delta(sp.Function):
    """``Delta(s)``, printed with a capital Delta (sympy lower-cases function names)."""

    def _mathml_presentation(self, printer):  # as sympy prints a function, but without lower-casing
        mrow = printer.dom.createElement("mrow")
        mrow.appendChild(printer._print(sp.Symbol("Delta")))
        mrow.appendChild(printer._paren_comma_separated(*self.args))
        return mrow


def characteristic_matrix() -> Any:
    """``Delta(s) = s^2 H + s (k_v D + K_D + P) + k_P D - e^{-sT} (k_v s + k_P) A`` as a sympy expression
    in non-commuting symbols for the 3n x 3n blocks (H, K_D, P block-diagonal, D the degrees and A the
    adjacency, each Kronecker I3): the characteristic matrix of the linearization about
    synchronization (docs/stability.md; :mod:`attsync_verify.analysis.stability` evaluates it).

    >>> sorted(str(a) for a in characteristic_matrix().atoms(sp.Symbol))
    ['A', 'D', 'H', 'K_D', 'P', 'T', 'k_P', 'k_v', 's']
    """
    s, T = sp.symbols("s T")
    k_v, k_P = sp.symbols("k_v k_P", positive=True)
    H, K_D, P, D, A = sp.symbols("H K_D P D A", commutative=False)
    return s ** 2 * H + s * (k_v * D + K_D + P) + k_P * D - _DelayFactor(-s * T) * (k_v * s + k_P) * A


def characteristic_matrix_mathml(*, display: str = "inline") -> str:
    """:func:`characteristic_matrix` as MathML: ``Delta(s) = ...``."""
    return to_mathml(sp.Eq(_Delta(sp.Symbol("s")), characteristic_matrix(), evaluate=False), display=display)
