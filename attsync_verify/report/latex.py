r"""The ledger as LaTeX, for a paper about the paper (``attsync-verify render report.json --format latex``).

:func:`write_latex` writes, into one directory:

* ``ledger.tex``: a booktabs ``longtable`` per source (the paper's claims, the readings, the toolkit's
  findings): each claim's id and equation, its statement in the ledger's own LaTeX
  (:mod:`attsync_verify.ledger.notation`), its verdict, certificate and evidence (the check's message,
  which holds the sampling statement of a sampled row);
* ``figures/<key>.pdf``: every section figure, drawn by the page's own figure code
  (:func:`~attsync_verify.report.figures.figure_pdf`), and ``figures.tex``, which includes them;
* ``main.tex``: a standalone document (``pdflatex main.tex`` compiles it: article class with booktabs,
  longtable, array, amsmath, amssymb, graphicx and geometry (landscape), all in every TeX distribution).

Everything that comes from report.json is escaped (:func:`escape`): a claim id, a message or a title
can hold any character and cannot inject TeX. A statement's LaTeX is used as mathematics only when
:func:`safe_math` accepts it (balanced braces, no ``$ % & # ^^`` escapes, no line breaks, and only
control words of :data:`MATH_WORDS`, which do nothing but typeset); otherwise the plain statement is
written, escaped, so a tampered report.json gives a correct document, never a command run by TeX.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

from ..ledger.schema import LedgerRow, ReportDocument

__all__ = ["MATH_WORDS", "escape", "safe_math", "ledger_tex", "figures_tex", "main_tex", "write_latex",
           "balanced"]

_GREEK = ("alpha beta gamma delta epsilon varepsilon zeta eta theta vartheta iota kappa lambda mu nu xi pi "
          "varpi rho varrho sigma varsigma tau upsilon phi varphi chi psi omega Gamma Delta Theta Lambda Xi Pi "
          "Sigma Upsilon Phi Psi Omega").split()
_OPS = ("le leq ge geq ne neq lt gt approx sim simeq equiv succ succeq prec preceq subset subseteq supset "
        "supseteq in notin ni not mid parallel cdot cdots ldots dots times div pm mp circ ast star otimes "
        "oplus wedge vee cap cup setminus forall exists nabla partial infty to mapsto rightarrow Rightarrow "
        "leftarrow Leftarrow leftrightarrow Leftrightarrow iff implies top bot perp angle lVert rVert lvert "
        "rvert Vert vert langle rangle lfloor rfloor lceil rceil").split()
_FUNCS = ("sin cos tan exp log ln det tr max min sup inf lim liminf limsup arg deg dim ker Pr sum prod int "
          "iint oint").split()
_LAYOUT = ("frac tfrac dfrac sqrt left right big Big bigg Bigg bigl bigr Bigl Bigr mathbb mathcal mathbf "
           "mathrm mathit mathsf boldsymbol operatorname text textrm dot ddot hat bar tilde vec overline "
           "underline quad qquad").split()
#: the control words a statement's LaTeX may use: typesetting only (no definitions, files, catcodes)
MATH_WORDS = frozenset(_GREEK + _OPS + _FUNCS + _LAYOUT)
#: control symbols allowed in a statement (spacing and escaped braces / hash)
_MATH_SYMBOLS = frozenset(" ,;:!{}#|")

_ESCAPES = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "$": r"\$", "#": r"\#", "_": r"\_",
            "{": r"\{", "}": r"\}", "~": r"\textasciitilde{}", "^": r"\textasciicircum{}", "<": r"$<$", ">": r"$>$",
            "|": r"$|$", '"': "''"}  # in math or as quotes: every one is available in the default OT1 encoding
# characters outside ASCII that messages use, as pdflatex-safe TeX (any other one is written as [U+XXXX])
_UNICODE = {"≤": r"$\le$", "≥": r"$\ge$", "×": r"$\times$", "±": r"$\pm$", "°": r"$^\circ$", "−": "-",
            "–": "--", "—": "---", "…": r"\dots{}", "→": r"$\to$", "≈": r"$\approx$", "∞": r"$\infty$",
            "θ": r"$\theta$", "ω": r"$\omega$", "π": r"$\pi$", "λ": r"$\lambda$", "Δ": r"$\Delta$",
            "τ": r"$\tau$", "α": r"$\alpha$", "β": r"$\beta$", "δ": r"$\delta$", "ε": r"$\varepsilon$",
            "‖": r"$\Vert$", "‘": "`", "’": "'", "“": "``", "”": "''", "\u00a0": "~"}


def escape(text: Any) -> str:
    """``text`` (anything; ``str()`` of it) as TeX that typesets exactly those characters in text mode.

    >>> escape("a_b & 50% {x} \\\\input")
    'a\\\\_b \\\\& 50\\\\% \\\\{x\\\\} \\\\textbackslash{}input'
    """
    out = []
    for ch in str(text):
        if ch in _ESCAPES:
            out.append(_ESCAPES[ch])
        elif ch == "\n" or ch == "\t" or ch == "\r":
            out.append(" ")
        elif ord(ch) < 32 or ord(ch) == 127:
            continue
        elif ord(ch) > 127:
            out.append(_UNICODE.get(ch, f"[U+{ord(ch):04X}]"))
        else:
            out.append(ch)
    return "".join(out)


def balanced(tex: str) -> bool:
    """Whether ``tex``'s unescaped braces balance and its ``\\begin{..}`` / ``\\end{..}`` nest properly."""
    depth = 0
    stack: list[str] = []
    i = 0
    while i < len(tex):
        ch = tex[i]
        if ch == "\\":
            m = re.match(r"\\(begin|end)\{([^{}]*)\}", tex[i:])
            if m:
                if m.group(1) == "begin":
                    stack.append(m.group(2))
                elif not stack or stack.pop() != m.group(2):
                    return False
                i += len(m.group(0))
                continue
            i += 2  # a control symbol or the first letter of a control word: \{ \} do not count
            continue
        if ch == "%":  # a comment runs to the end of the line
            nl = tex.find("\n", i)
            i = len(tex) if nl < 0 else nl
            continue
        if ch == "{":
            depth += 1
        elif ch == "}":
            depth -= 1
            if depth < 0:
                return False
        i += 1
    return depth == 0 and not stack


def safe_math(tex: str) -> bool:
    """Whether a statement's LaTeX may be typeset as mathematics as it is: balanced braces, no
    characters that leave math mode or start a comment, an alignment or a parameter, and only
    control words of :data:`MATH_WORDS`.

    >>> safe_math(r"\\operatorname{skew}(R_j^\\top R_i)^{\\vee}=0")
    True
    >>> safe_math(r"x \\input{/etc/passwd}")
    False
    """
    if not tex or any(c in tex for c in "$%&\n\r") or "^^" in tex or "\\\\" in tex or any(ord(c) > 127 for c in tex):
        return False
    if re.search(r"(?<!\\)#", tex):
        return False
    for m in re.finditer(r"\\([A-Za-z]+|.)", tex):
        word = m.group(1)
        if word.isalpha() and word not in MATH_WORDS:
            return False
        if not word.isalpha() and word not in _MATH_SYMBOLS:
            return False
    return balanced(tex) and "\\begin" not in tex


_SOURCES = (("paper", "The paper's claims"), ("reading", "Readings of the print"),
            ("finding", "The toolkit's findings"))


def _statement(row: LedgerRow) -> str:
    if safe_math(row.latex):
        return f"${row.latex}$"
    return escape(row.statement)


def _evidence(row: LedgerRow) -> str:
    parts = []
    if row.samples is not None:
        parts.append(f"N = {row.samples}.")
    parts.append(escape(row.message))
    return " ".join(p for p in parts if p)


def _row(row: LedgerRow) -> str:
    claim = r"\texttt{" + escape(row.claim) + "}"
    if row.equation:
        claim += r"\newline " + escape(row.equation)
    return " & ".join([claim, _statement(row), escape(row.verdict), escape(row.certificate or "--"),
                       _evidence(row)]) + r" \\"


def ledger_tex(doc: ReportDocument) -> str:
    """The ledger as LaTeX: one booktabs longtable per source, in ledger order."""
    out = [f"% the ledger of {escape(doc.header.title)}: generated by attsync-verify from report.json",
           r"% needs booktabs, longtable, array, amsmath, amssymb (main.tex loads them)", ""]
    summary = doc.header.summary
    for source, title in _SOURCES:
        rows = [r for r in doc.ledger if r.source == source]
        if not rows:
            continue
        out += [r"\subsection*{" + escape(title) + f" ({len(rows)})" + "}",
                r"{\footnotesize",
                r"\begin{longtable}{@{}>{\raggedright\arraybackslash}p{0.15\linewidth}"
                r">{\raggedright\arraybackslash}p{0.36\linewidth}>{\raggedright\arraybackslash}p{0.07\linewidth}"
                r">{\raggedright\arraybackslash}p{0.08\linewidth}>{\raggedright\arraybackslash}p{0.26\linewidth}@{}}",
                r"\toprule", r"Claim & Statement & Verdict & Certificate & Evidence \\", r"\midrule", r"\endhead",
                r"\bottomrule", r"\endfoot"]
        out += [_row(r) for r in rows]
        out += [r"\end{longtable}", "}", ""]
    if summary:
        counts = ", ".join(f"{escape(k)}: {escape(v)}" for k, v in summary.items())
        out.append(r"\noindent\textit{Summary:} " + counts + r"\par")
    return "\n".join(out) + "\n"


def _figure_specs(doc: ReportDocument) -> list[tuple[str, str, Any]]:
    """(file key, caption text, spec) of every section figure, in page order."""
    specs = []
    for s in doc.sections:
        if s.content is None:
            continue
        for k, fig in enumerate(s.content.figures):
            key = re.sub(r"[^A-Za-z0-9-]+", "-", f"{s.id}-fig-{k + 1}").strip("-")
            caption = " ".join(t for t in (s.title, fig.title, fig.caption) if t)
            specs.append((key, caption, fig))
    return specs


def figures_tex(captions: list[tuple[str, str]]) -> str:
    """A figure environment per (file key, caption)."""
    out = ["% the report's figures: generated by attsync-verify (needs graphicx)", ""]
    for key, caption in captions:
        out += [r"\begin{figure}[htbp]", r"\centering",
                r"\includegraphics[width=\linewidth]{figures/" + key + ".pdf}",
                r"\caption{" + escape(caption) + "}", r"\end{figure}", ""]
    return "\n".join(out) + "\n"


def main_tex(doc: ReportDocument, *, with_figures: bool) -> str:
    """A standalone document that inputs ledger.tex (and figures.tex)."""
    h = doc.header
    lines = [r"\documentclass[10pt]{article}", r"\usepackage[landscape,margin=1.5cm]{geometry}",
             r"\usepackage{booktabs,longtable,array,amsmath,amssymb,graphicx}",
             r"\title{" + escape(h.title) + "}",
             r"\date{" + escape(h.date) + "}",
             r"\author{attsync-verify " + escape(h.toolkit_version) + "}",
             r"\begin{document}", r"\sloppy", r"\maketitle",
             r"\noindent " + escape(h.citation) + r"\par",
             r"\input{ledger}"]
    if with_figures:
        lines += [r"\clearpage", r"\input{figures}"]
    lines.append(r"\end{document}")
    return "\n".join(lines) + "\n"


def write_latex(report: dict | ReportDocument, out_dir: str | Path, *,
                errors: dict[str, str] | None = None) -> Path:
    """Write ledger.tex, figures/*.pdf, figures.tex and main.tex into ``out_dir`` (which must exist);
    each file atomically. A figure that cannot be drawn is left out, and its error is put in ``errors``.
    Returns the path of main.tex."""
    from ..io import write_atomic
    from . import figures as F

    doc = report if isinstance(report, ReportDocument) else ReportDocument.from_dict(report)
    out = Path(out_dir)
    drawn: list[tuple[str, str]] = []
    specs = _figure_specs(doc)
    if specs:
        (out / "figures").mkdir(exist_ok=True)
    for key, caption, spec in specs:
        try:
            pdf = F.figure_pdf(spec)
        except Exception as exc:  # one figure must not take the document down
            if errors is not None:
                errors[key] = f"{type(exc).__name__}: {exc}"
            continue
        write_atomic(out / "figures" / f"{key}.pdf", pdf)
        drawn.append((key, caption))
    write_atomic(out / "ledger.tex", ledger_tex(doc))
    if drawn:
        write_atomic(out / "figures.tex", figures_tex(drawn))
    return write_atomic(out / "main.tex", main_tex(doc, with_figures=bool(drawn)))
