"""``render --format latex`` (issue 24): the ledger as a booktabs longtable, the figures as PDF, a standalone
main.tex; balanced environments and escaped user strings always, a compile where a TeX engine is installed."""

import contextlib
import copy
import io
import re
import shutil
import subprocess

import pytest

from attsync_verify.ledger.schema import ReportDocument
from attsync_verify.report import latex
from attsync_verify.report.latex import balanced, escape, ledger_tex, main_tex, safe_math

pytestmark = pytest.mark.xdist_group("quick")

TEX = shutil.which("pdflatex") or shutil.which("lualatex")


@pytest.fixture(scope="module")
def latex_dir(quick_site, tmp_path_factory):
    """The quick report's LaTeX, written ONCE by the render command (``render report.json --format latex``, the
    way a user writes it) into a directory that holds a file of the user's own: ``(out, exit code, stdout)``.
    The command exits 1 and prints a line per figure that could not be drawn, so exit 0 means every figure
    was drawn (what ``write_latex(..., errors=errors)`` reports in ``errors``)."""
    from attsync_verify.cli import main

    src, _ = quick_site
    out = tmp_path_factory.mktemp("latex") / "tex"
    out.mkdir()
    (out / "notes.txt").write_text("mine", encoding="utf-8")
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["render", str(src / "report.json"), "--format", "latex", "--out", str(out)])
    return out, code, buf.getvalue()


def test_every_claim_is_a_row_with_its_statement_as_mathematics(quick_report, latex_dir):
    out, code, printed = latex_dir
    assert code == 0 and "could not be drawn" not in printed, printed   # no figure error
    assert printed.strip().splitlines()[-1] == f"wrote {out / 'main.tex'}"
    tex = (out / "ledger.tex").read_text(encoding="utf-8")
    rows = quick_report["ledger"]["claims"]
    for r in rows:
        assert r"\texttt{" + escape(r["claim"]) + "}" in tex, r["claim"]
    # the ledger's own LaTeX is all accepted as mathematics: none falls back to the plain statement
    refused = [r["claim"] for r in rows if r.get("latex") and not safe_math(r["latex"])]
    assert refused == []
    assert tex.count(r"\begin{longtable}") == len({r["source"] for r in rows})
    assert r"\toprule" in tex and r"\bottomrule" in tex


def test_environments_balance_and_the_document_is_standalone(latex_dir):
    out, _, _ = latex_dir
    main = out / "main.tex"
    for name in ("ledger.tex", "figures.tex", "main.tex"):
        assert balanced((out / name).read_text(encoding="utf-8")), name
    text = main.read_text(encoding="utf-8")
    assert text.startswith(r"\documentclass") and r"\input{ledger}" in text
    assert text.rstrip().endswith(r"\end{document}")
    figs = sorted((out / "figures").glob("*.pdf"))
    assert figs and all(p.read_bytes().startswith(b"%PDF") for p in figs)
    for p in figs:
        assert f"figures/{p.name}" in (out / "figures.tex").read_text(encoding="utf-8")


def test_pdf_figures_are_deterministic(quick_report, latex_dir):
    """A figure drawn again from its spec is the PDF the command wrote, byte for byte: shown on the first line
    figure and the first heatmap of the page (the two drawing paths of ``figure_pdf``) rather than on every figure
    (each one costs a matplotlib drawing)."""
    from attsync_verify.report.figures import figure_pdf

    out, _, _ = latex_dir
    first = {}
    for s in quick_report["sections"]:
        for k, fig in enumerate(s["content"]["figures"] if s.get("content") else []):
            first.setdefault(fig["kind"], (f"{s['id']}-fig-{k + 1}", fig))
    assert set(first) == {"lines", "heatmap"}
    for key, fig in first.values():
        assert figure_pdf(fig) == (out / "figures" / f"{key}.pdf").read_bytes(), key


HOSTILE = "x}\\input{/etc/passwd} $$ 100% & #1 _^~ \\\\ \\end{longtable} ≤ \u2603"


def _hostile_checks(t: str) -> bool:
    return balanced(t) and r"\input{/etc" not in t and r"\end{longtable} ≤" not in t


def test_hostile_report_strings_are_escaped_and_bad_latex_falls_back(quick_report, monkeypatch):
    bad = copy.deepcopy(quick_report)
    row = bad["ledger"]["claims"][0]
    row["claim"] = HOSTILE
    row["message"] = HOSTILE
    row["latex"] = r"x \input{/etc/passwd}"
    row["statement"] = HOSTILE
    bad["header"]["title"] = HOSTILE
    doc = ReportDocument.from_dict(bad)
    tex = ledger_tex(doc)
    main = main_tex(doc, with_figures=False)
    assert _hostile_checks(tex) and _hostile_checks(main)
    assert "[U+2603]" in tex and r"$\le$" in tex
    # the mutant: an escaper that passes strings through lets the report's strings run as TeX, and the checks see it
    monkeypatch.setattr(latex, "escape", str)
    assert not _hostile_checks(ledger_tex(doc))


@pytest.mark.parametrize("tex,ok", [(r"a_{i}^{2}\le\frac{1}{2}", True), (r"\def\x{1}", False),
                                    (r"x{", False), (r"x$y", False), (r"\csname foo\endcsname", False),
                                    (r"^^5cinput", False), (r"\text{a}\,\{b\}", True), (r"x % c", False)])
def test_safe_math_accepts_only_typesetting(tex, ok):
    assert safe_math(tex) is ok


def test_balanced_sees_environments_and_braces():
    assert balanced(r"\begin{a}{x}\begin{b}\end{b}\end{a}")
    assert not balanced(r"\begin{a}\end{b}")
    assert not balanced(r"}{")
    assert balanced(r"\{ \} % }")


@pytest.mark.skipif(TEX is None, reason="no TeX engine (pdflatex or lualatex) installed")
def test_main_tex_compiles(latex_dir):
    out, _, _ = latex_dir
    proc = subprocess.run([TEX, "-interaction=nonstopmode", "-halt-on-error", "main.tex"], cwd=out,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:]
    assert (out / "main.pdf").exists()


def test_render_cli_latex(latex_dir):
    """The render command wrote the LaTeX into a directory of the user's (the module's one run of it) and left
    the user's own file alone."""
    out, code, printed = latex_dir
    assert code == 0
    assert (out / "main.tex").exists() and (out / "ledger.tex").exists()
    assert (out / "notes.txt").read_text(encoding="utf-8") == "mine"
    assert re.search(r"wrote .*main\.tex", printed)
