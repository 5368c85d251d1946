"""The package's shape (DESIGN.md, issue 11): layered subpackages whose imports point one way,
no import cycles, and no private name imported from another module.

Every ``import`` and ``from ... import`` statement is read with ``ast`` (those inside functions
too: a lazy import is still a dependency), resolved to a module of the package, and checked.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

import pytest

PKG_DIR = Path(__file__).resolve().parents[1] / "attsync_verify"
PKG = "attsync_verify"

#: The pipeline, left to right: a module may import only from its own layer or layers to its left.
LAYERS = ("base", "core", "sim", "analysis", "search", "ledger", "report", "testing", "cli", "api")
BASE = {"errors", "io", "_version", "limits"}


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PKG_DIR.rglob("*.py")):
        parts = list(p.relative_to(PKG_DIR.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = p
    return out


MODULES = _modules()
#: every module's text, read once for the whole module
SOURCES = {m: p.read_text() for m, p in MODULES.items()}


@functools.cache
def trees() -> dict[str, ast.Module]:
    """Every module's syntax tree, parsed once, when a test first walks them (not at import: collection runs on
    every xdist worker, and parsing 142 modules and walking them for imports and memos took about 4 s there)."""
    return {m: ast.parse(text) for m, text in SOURCES.items()}


def layer_of(mod: str) -> str:
    parts = mod.split(".")
    if len(parts) == 1:
        return "api"  # the package's own __init__: the public API re-exports
    top = parts[1]
    if top in BASE:
        return "base"
    if top in LAYERS:
        return top
    return "api"  # top-level modules other than the base ones (e.g. the notebook API)


def _resolve(mod: str, is_pkg: bool, node: ast.ImportFrom) -> str:
    base = mod.split(".") if is_pkg else mod.split(".")[:-1]
    if node.level > 1:
        base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def imports_of(mod: str) -> list[tuple[str, str, int]]:
    """(imported module, imported name or '', line) for every import of ``mod`` into the package."""
    tree = trees()[mod]
    is_pkg = MODULES[mod].name == "__init__.py"
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for a in node.names:
                if a.name.split(".")[0] == PKG:
                    out.append((a.name, "", node.lineno))
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(mod, is_pkg, node) if node.level else (node.module or "")
            if target.split(".")[0] != PKG:
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                if sub in MODULES:
                    out.append((sub, "", node.lineno))
                else:
                    out.append((target, a.name, node.lineno))
    return out


@functools.cache
def graph() -> dict[str, list[tuple[str, str, int]]]:
    """Every module's imports into the package (:func:`imports_of`), found once."""
    return {m: imports_of(m) for m in MODULES}


def test_every_module_is_in_a_layer():
    assert len(MODULES) > 40
    top_level = sorted(m for m in MODULES if m.count(".") == 1 and m.split(".")[1] not in LAYERS)
    assert set(top_level) <= {f"{PKG}.{b}" for b in BASE} | {f"{PKG}.api"}, top_level


def test_imports_point_left_along_the_pipeline():
    bad = []
    for mod, deps in graph().items():
        lm = LAYERS.index(layer_of(mod))
        for dep, _name, line in deps:
            ld = LAYERS.index(layer_of(dep))
            if ld > lm:
                bad.append(f"{mod}:{line} imports {dep} ({layer_of(mod)} -> {layer_of(dep)})")
    assert bad == []


def _cycles() -> list[list[str]]:
    edges = {m: sorted({d for d, _, _ in deps if d in MODULES and d != m}) for m, deps in graph().items()}
    # a package __init__ that re-exports its submodules is not a cycle with them: edges from a
    # submodule to its own parent package would be, so they are kept
    index, low, stack, on, out = {}, {}, [], set(), []
    counter = [0]

    def strong(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges[v]:
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in edges:
        if v not in index:
            strong(v)
    return out


def test_no_import_cycles():
    assert _cycles() == []


def test_the_cycle_finder_finds_a_cycle(monkeypatch):
    """Mutant: a back edge from core.so3 to core.metrics (which imports so3) must show up as a cycle."""
    a, b = f"{PKG}.core.so3", f"{PKG}.core.metrics"
    assert any(d == a for d, _, _ in graph()[b])
    monkeypatch.setitem(graph(), a, graph()[a] + [(b, "", 0)])
    assert [a, b] in [sorted(c) for c in _cycles()] or any({a, b} <= set(c) for c in _cycles())


def _private(name: str) -> bool:
    return name.startswith("_") and not (name.startswith("__") and name.endswith("__"))


def test_no_private_name_is_imported_from_another_module():
    bad = []
    for mod, deps in graph().items():
        for dep, name, line in deps:
            if name and _private(name) and dep != mod:
                bad.append(f"{mod}:{line} imports {name} from {dep}")
            leaf = dep.rsplit(".", 1)[-1]
            if not name and _private(leaf) and dep.rsplit(".", 1)[0] != mod.rsplit(".", 1)[0] \
                    and dep.rsplit(".", 1)[0] != mod and leaf != "_version":
                bad.append(f"{mod}:{line} imports the private module {dep} from outside its package")
    assert bad == []


@pytest.mark.parametrize("layer", ["core", "sim", "analysis"])
def test_lower_layers_do_not_import_plotting_or_hypothesis(layer):
    offenders = []
    for mod, tree in trees().items():
        if layer_of(mod) != layer:
            continue
        for node in ast.walk(tree):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else []
            offenders += [f"{mod}: {n}" for n in names if n.split(".")[0] in ("matplotlib", "jinja2", "hypothesis")]
    assert offenders == []


# ----------------------------------------------------------------------------- no module-level caches
#: The module-level memos allowed (module, function): pure numeric memos that hold no check's, section's or
#: evidence kind's result. Anything else a check or a section shares is an evidence kind (DESIGN.md), computed
#: once per report by the planner; a memo would hide that work from it (and from the timings) and couple
#: checks through module state.
MEMO_ALLOWED = {
    # threadpoolctl's handle on this process's BLAS libraries: no numbers at all, only the loaded libraries
    # (rebuilding it per call was 30% of a stability chart's time); nothing read from it enters a result.
    (f"{PKG}.analysis.stability", "_blas_controller"),
}
MEMO_NAMES = {"cache", "lru_cache"}


def memo_uses(tree: ast.Module) -> list[tuple[str, int]]:
    """(function, line) of every ``functools.cache`` / ``functools.lru_cache`` in a module's ``tree``: as a
    decorator (bare or called, through ``functools``, an alias of it, or a name imported from it) on a function
    or class, and as an expression anywhere else (``memo = lru_cache()(f)``), reported as ``<expression>``."""
    modules, names = set(), set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            modules |= {a.asname or a.name for a in node.names if a.name == "functools"}
        elif isinstance(node, ast.ImportFrom) and node.module == "functools" and not node.level:
            names |= {a.asname or a.name for a in node.names if a.name in MEMO_NAMES}

    def is_memo(x: ast.AST) -> bool:
        return (isinstance(x, ast.Attribute) and x.attr in MEMO_NAMES and isinstance(x.value, ast.Name)
                and x.value.id in modules) or (isinstance(x, ast.Name) and x.id in names)

    out, seen = [], set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            for d in node.decorator_list:
                if is_memo(d.func if isinstance(d, ast.Call) else d):
                    out.append((node.name, d.lineno))
                    seen |= {id(x) for x in ast.walk(d)}
    for node in ast.walk(tree):
        if id(node) not in seen and is_memo(node):
            out.append(("<expression>", node.lineno))
    return out


def _memo_offenders(uses: dict[str, list[tuple[str, int]]]) -> tuple[list[str], set[tuple[str, str]]]:
    """Every memo of ``uses`` (module -> its :func:`memo_uses`) not in :data:`MEMO_ALLOWED`, and the allowed
    ones found."""
    bad, allowed = [], set()
    for mod, found in uses.items():
        for name, line in found:
            if (mod, name) in MEMO_ALLOWED:
                allowed.add((mod, name))
            else:
                bad.append(f"{mod}:{line} memoizes {name} in the module")
    return bad, allowed


@functools.cache
def uses() -> dict[str, list[tuple[str, int]]]:
    """The memos of every module, found once (memo_uses reads one module at a time, so a mutant of one module
    needs only that module found again)."""
    return {m: memo_uses(tree) for m, tree in trees().items()}


def test_no_module_level_cache():
    bad, allowed = _memo_offenders(uses())
    assert bad == []
    assert allowed == MEMO_ALLOWED   # a stale entry of the allow-list would let a new memo of that name in


@pytest.mark.parametrize("added", [
    "import functools\n\n@functools.cache\ndef proof(name):\n    return name\n",
    "import functools\n\n@functools.lru_cache(maxsize=1)\ndef _cached():\n    return ()\n",
    "from functools import lru_cache\n\n@lru_cache\ndef steps():\n    return []\n",
    "from functools import cache as memo\n\n@memo\ndef steps():\n    return []\n",
    "import functools as ft\n\n@ft.cache\ndef steps():\n    return []\n",
    "import functools\n\ndef _steps():\n    return []\n\nsteps = functools.lru_cache(maxsize=None)(_steps)\n",
], ids=["cache", "lru_cache-called", "imported-name", "imported-alias", "module-alias", "wrapped-call"])
def test_the_cache_finder_finds_a_module_cache(added):
    """Mutant: the symbolic package memoizing a proof again (in any spelling) must show up."""
    mod = f"{PKG}.analysis.symbolic"
    bad, _ = _memo_offenders({**uses(), mod: memo_uses(ast.parse(SOURCES[mod] + "\n\n" + added))})
    assert len(bad) == 1 and bad[0].startswith(f"{mod}:"), bad
