"""``render --format latex`` (issue 24): the ledger as a booktabs longtable, the figures as PDF, a standalone
main.tex; balanced environments and escaped user strings always, a compile where a TeX engine is installed."""

import copy
import re
import shutil
import subprocess

import pytest

from attsync_verify.ledger.schema import ReportDocument
from attsync_verify.report import latex
from attsync_verify.report.latex import balanced, escape, ledger_tex, main_tex, safe_math, write_latex

pytestmark = pytest.mark.xdist_group("quick")

TEX = shutil.which("pdflatex") or shutil.which("lualatex")


@pytest.fixture(scope="module")
def latex_dir(quick_report, tmp_path_factory):
    out = tmp_path_factory.mktemp("latex")
    errors: dict = {}
    main = write_latex(quick_report, out, errors=errors)
    return out, main, errors


def test_every_claim_is_a_row_with_its_statement_as_mathematics(quick_report, latex_dir):
    out, main, errors = latex_dir
    assert main == out / "main.tex" and not errors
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
    out, main, _ = latex_dir
    for name in ("ledger.tex", "figures.tex", "main.tex"):
        assert balanced((out / name).read_text(encoding="utf-8")), name
    text = main.read_text(encoding="utf-8")
    assert text.startswith(r"\documentclass") and r"\input{ledger}" in text
    assert text.rstrip().endswith(r"\end{document}")
    figs = sorted((out / "figures").glob("*.pdf"))
    assert figs and all(p.read_bytes().startswith(b"%PDF") for p in figs)
    for p in figs:
        assert f"figures/{p.name}" in (out / "figures.tex").read_text(encoding="utf-8")


def test_pdf_figures_are_deterministic(quick_report, tmp_path):
    a, b = tmp_path / "a", tmp_path / "b"
    a.mkdir()
    b.mkdir()
    write_latex(quick_report, a)
    write_latex(quick_report, b)
    for p in sorted((a / "figures").glob("*.pdf"))[:3]:
        assert p.read_bytes() == (b / "figures" / p.name).read_bytes()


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
    out, main, _ = latex_dir
    proc = subprocess.run([TEX, "-interaction=nonstopmode", "-halt-on-error", main.name], cwd=out,
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout[-2000:]
    assert (out / "main.pdf").exists()


def test_render_cli_latex(quick_site, tmp_path, capsys):
    from attsync_verify.cli import main

    src, _ = quick_site
    out = tmp_path / "tex"
    out.mkdir()
    keep = out / "notes.txt"
    keep.write_text("mine", encoding="utf-8")
    assert main(["render", str(src / "report.json"), "--format", "latex", "--out", str(out)]) == 0
    assert (out / "main.tex").exists() and (out / "ledger.tex").exists()
    assert keep.read_text(encoding="utf-8") == "mine"
    assert re.search(r"wrote .*main\.tex", capsys.readouterr().out)
