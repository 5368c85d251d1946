"""The house rules of issue 21 that the code's shape must keep (DESIGN.md, STYLE.md): sections compute
nothing (no import of the simulator or the search), every public function is annotated, and the ledger
reads evidence by field (at most 600 string-key subscripts and ``.get("...")`` calls in ledger/).
Each rule has a mutant: the checker sees a deliberate violation."""

from __future__ import annotations

import ast
import re
from pathlib import Path

PKG = Path(__file__).resolve().parents[1] / "attsync_verify"
SECTIONS = PKG / "ledger" / "sections"
STRING_KEY = re.compile(r'\["[A-Za-z_0-9 .:-]*"\]|\.get\("[^"]*"')
MAX_STRING_KEYS = 600


def forbidden_imports(source: str, module: str) -> list[str]:
    """The imports of ``module`` (dotted, inside attsync_verify) that reach sim/ or search/."""
    out = []
    pkg = module.split(".")
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.ImportFrom):
            base = pkg[: len(pkg) - node.level] if node.level else []
            target = ".".join(base + ([node.module] if node.module else []))
            names = [target] + [f"{target}.{a.name}" for a in node.names]
        elif isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        else:
            continue
        out += [n for n in names if re.match(r"attsync_verify\.(sim|search)(\.|$)", n)]
    return out


def test_no_section_imports_the_simulator_or_the_search():
    bad = {}
    for p in sorted(SECTIONS.glob("*.py")):
        mod = f"attsync_verify.ledger.sections.{p.stem}"
        if found := forbidden_imports(p.read_text(encoding="utf-8"), mod):
            bad[p.name] = found
    assert bad == {}
    # mutant: a section that re-simulates is seen
    assert forbidden_imports("from ...sim.simulate import simulate\n", "attsync_verify.ledger.sections.x")
    assert forbidden_imports("import attsync_verify.search.runs\n", "attsync_verify.ledger.sections.x")


def unannotated(source: str) -> list[str]:
    """Public functions (module level and methods of public classes) with an unannotated parameter
    (``self``/``cls`` aside) or no return annotation."""
    out = []

    def check(fn: ast.FunctionDef | ast.AsyncFunctionDef, where: str) -> None:
        if fn.name.startswith("_") and fn.name not in ("__init__", "__call__"):
            return
        args = [*fn.args.posonlyargs, *fn.args.args, *fn.args.kwonlyargs]
        if args and args[0].arg in ("self", "cls"):
            args = args[1:]
        extra = [a for a in (fn.args.vararg, fn.args.kwarg) if a is not None]
        missing = [a.arg for a in [*args, *extra] if a.annotation is None]
        if missing or (fn.returns is None and fn.name != "__init__"):
            out.append(f"{where}{fn.name}({', '.join(missing)})")

    tree = ast.parse(source)
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            check(node, "")
        elif isinstance(node, ast.ClassDef) and not node.name.startswith("_"):
            for item in node.body:
                if isinstance(item, (ast.FunctionDef, ast.AsyncFunctionDef)):
                    check(item, f"{node.name}.")
    return out


def test_every_public_function_is_annotated():
    bad = {}
    for p in sorted(PKG.rglob("*.py")):
        if found := unannotated(p.read_text(encoding="utf-8")):
            bad[str(p.relative_to(PKG))] = found
    assert bad == {}, f"{sum(map(len, bad.values()))} public functions without full annotations: {bad}"
    assert unannotated("def f(x):\n    return x\n") == ["f(x)"]
    assert unannotated("def f(x: int):\n    return x\n") == ["f()"]
    assert unannotated("class A:\n    def m(self, y: int) -> int:\n        return y\n") == []


def test_the_ledger_reads_fields_not_string_keys():
    n = sum(len(STRING_KEY.findall(p.read_text(encoding="utf-8"))) for p in (PKG / "ledger").rglob("*.py"))
    assert n <= MAX_STRING_KEYS, n
    assert len(STRING_KEY.findall('r["classification"]["synchronized"] or r.get("status")')) == 3
