"""MathML for the report page: LaTeX converted by latex2mathml, and any MathML string re-written
through a whitelist before it goes into the page.

The page embeds MathML inline (browsers render it natively: no scripts, no fonts fetched). Markup
that reaches the page, whether converted here or stored in report.json by a producer (sympy's
printer, :mod:`attsync_verify.analysis.symbolic.mathml`), is parsed as XML and serialised again
from MathML elements and presentation attributes only, with every text node escaped: a report.json
from elsewhere cannot inject HTML through it. What fails to parse or convert is shown as escaped
text instead.

>>> str(latex_to_mathml("x^2", "x squared"))  # (the output is one line: the doctest normalises whitespace)
'<math xmlns="http://www.w3.org/1998/Math/MathML" display="inline"
alttext="x squared"><mrow><msup><mi>x</mi><mn>2</mn></msup></mrow></math>'
>>> str(safe_mathml('<math><mi>x</mi><script>alert(1)</script></math>', "x"))
'<code class="math-fallback">x</code>'
"""

from __future__ import annotations

import html
import html.entities
import re
import xml.etree.ElementTree as ET

import markupsafe

__all__ = ["latex_to_mathml", "safe_mathml", "MATHML_NS"]

MATHML_NS = "http://www.w3.org/1998/Math/MathML"
_ELEMENTS = frozenset((
    "math", "mrow", "mi", "mn", "mo", "ms", "mtext", "mspace", "msub", "msup", "msubsup", "mfrac", "msqrt", "mroot",
    "munder", "mover", "munderover", "mtable", "mtr", "mtd", "mstyle", "mpadded", "mphantom", "menclose", "mfenced",
    "mmultiscripts", "mprescripts", "none", "merror", "semantics", "annotation"))
_ATTRIBUTES = frozenset((
    "display", "mathvariant", "stretchy", "fence", "form", "separator", "lspace", "rspace", "width", "height",
    "depth", "accent", "accentunder", "movablelimits", "largeop", "symmetric", "minsize", "maxsize", "scriptlevel",
    "displaystyle", "linethickness", "columnalign", "rowalign", "columnspacing", "rowspacing", "columnlines",
    "rowlines", "frame", "notation", "open", "close", "separators", "encoding", "mathsize", "dir", "voffset",
    "alttext"))
_NAMED = re.compile(r"&([A-Za-z][A-Za-z0-9]*);")


def _xml_entities(markup: str) -> str:
    """HTML named entities (sympy's ``&dd;``) as numeric references: XML knows only five names."""
    def sub(m):
        if m.group(1) in ("lt", "gt", "amp", "quot", "apos"):
            return m.group(0)
        text = html.entities.html5.get(m.group(1) + ";")
        return "".join(f"&#x{ord(ch):X};" for ch in text) if text else m.group(0)

    return _NAMED.sub(sub, markup)


def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _write(el: ET.Element, out: list[str]) -> None:
    name = _local(el.tag)
    if name not in _ELEMENTS:
        raise ValueError(f"element <{name}> is not MathML")
    attrs = []
    for k, v in el.attrib.items():
        key = _local(k)
        if key not in _ATTRIBUTES:
            raise ValueError(f"attribute {key!r} is not allowed")
        attrs.append(f' {key}="{html.escape(v, quote=True)}"')
    out.append(f"<{name}{''.join(attrs)}>")
    if el.text:
        out.append(html.escape(el.text, quote=False))
    for child in el:
        _write(child, out)
        if child.tail:
            out.append(html.escape(child.tail, quote=False))
    out.append(f"</{name}>")


def safe_mathml(markup: str, alt: str = "") -> markupsafe.Markup:
    """A ``<math>`` element re-serialised from its MathML elements and attributes only (``alt`` becomes
    its ``alttext``); anything else, or markup that does not parse, is shown as ``alt`` in escaped text."""
    try:
        root = ET.fromstring(_xml_entities(str(markup)))
        if _local(root.tag) != "math":
            raise ValueError("the root element is not <math>")
        out: list[str] = []
        _write(root, out)
    except (ET.ParseError, ValueError):
        return markupsafe.Markup('<code class="math-fallback">{}</code>').format(alt or str(markup))
    head = f'<math xmlns="{MATHML_NS}"'
    first = out[0][len("<math"):-1]
    if alt and "alttext=" not in first:
        first += f' alttext="{html.escape(alt, quote=True)}"'
    out[0] = head + first + ">"
    return markupsafe.Markup("".join(out))


def latex_to_mathml(latex: str, alt: str = "", *, display: str = "inline") -> markupsafe.Markup:
    """LaTeX (math mode) as a safe ``<math>`` element (latex2mathml); ``alt`` is the plain-text statement
    (the ``alttext``, and what is shown when the LaTeX cannot be converted). Empty LaTeX gives ``alt``."""
    if not latex:
        return markupsafe.Markup("{}").format(alt)
    from latex2mathml.converter import convert

    try:
        markup = convert(latex, display=display)
    except Exception:  # latex2mathml raises its own errors for malformed input; show the text instead
        return markupsafe.Markup('<code class="math-fallback">{}</code>').format(alt or latex)
    return safe_mathml(markup, alt)
