"""The docs site (issue 24): every public name has a reference entry, every scenario key is documented, every
page is in the site's table of contents, and no page points at a file outside the repository. (The site itself
is built with ``sphinx-build -W`` in .ci/run: warnings are errors.)"""

from __future__ import annotations

import re
from pathlib import Path

import attsync_verify
from attsync_verify.sim.scenario import SCHEMA

DOCS = Path(__file__).resolve().parents[1] / "docs"
DIRECTIVE = re.compile(r"^\.\. (?:autofunction|autoclass|autoexception|autodata|data|function|class)::\s+"
                       r"attsync_verify\.(\w+)\s*$", re.M)


def undocumented(api_text: str) -> list[str]:
    """The public names (``attsync_verify.__all__``) without a reference entry in ``api_text``."""
    have = set(DIRECTIVE.findall(api_text))
    return [n for n in attsync_verify.__all__ if n != "__version__" and n not in have]


def test_every_public_name_has_a_reference_entry():
    text = (DOCS / "api.md").read_text(encoding="utf-8")
    assert undocumented(text) == []
    # the check can fail: drop the entry of verify and it is missing
    mutant = re.sub(r"^\.\. autofunction:: attsync_verify\.verify\s*$", "", text, flags=re.M)
    assert undocumented(mutant) == ["verify"]
    for name in set(DIRECTIVE.findall(text)):
        assert hasattr(attsync_verify, name), f"docs/api.md documents attsync_verify.{name}, which does not exist"


def undocumented_keys(scenario_text: str) -> list[str]:
    rows = set(re.findall(r"^\| `?\[?([\w()]+)\]?`? \| `(\w+)` \|", scenario_text, flags=re.M))
    missing = []
    for table, keys in SCHEMA.items():
        for key in sorted(keys) if keys else [table]:
            where = "(top)" if not keys else table
            if (where, key) not in rows:
                missing.append(f"{table}.{key}" if keys else table)
    return missing


def test_every_scenario_key_is_in_the_scenario_page():
    text = (DOCS / "scenario.md").read_text(encoding="utf-8")
    assert undocumented_keys(text) == []
    mutant = "\n".join(line for line in text.splitlines() if "`cone_deg`" not in line)
    assert undocumented_keys(mutant) == ["verify.cone_deg"]


def test_every_page_is_in_the_table_of_contents():
    index = (DOCS / "index.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"^([\w-]+)$", "\n".join(re.findall(r"```\{toctree\}(.*?)```", index, re.S)), re.M))
    pages = {p.stem for p in DOCS.glob("*.md")} - {"index"}
    assert pages - listed == set(), "pages missing from docs/index.md's toctree"
    assert listed - pages == set(), "toctree entries without a page"


def test_no_page_points_outside_the_repository():
    for page in DOCS.glob("*.md"):
        assert "PAPER.md" not in page.read_text(encoding="utf-8"), page.name


PACKAGE = Path(attsync_verify.__file__).resolve().parent


def unlisted_modules(architecture_text: str) -> list[str]:
    """Modules of the package that the architecture table does not name in their folder's row."""
    rows = {m.group(1): m.group(2) for m in re.finditer(r"^\| `attsync_verify/([\w/]+)/` \| (.*)$",
                                                        architecture_text, re.M)}
    missing = []
    for folder in sorted(p for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()):
        row = rows.get(folder.name)
        if row is None:
            missing.append(f"{folder.name}/")
            continue
        for mod in sorted(folder.glob("*.py")):
            name = mod.stem
            if name.startswith("_"):
                continue
            if not re.search(rf"`{re.escape(name)}[`*/ ]", row):
                missing.append(f"{folder.name}/{name}")
        for sub in sorted(p for p in folder.iterdir() if p.is_dir() and (p / "__init__.py").exists()):
            if f"`{sub.name}/`" not in row:
                missing.append(f"{folder.name}/{sub.name}/")
    return missing


def test_the_module_table_matches_the_tree():
    text = (DOCS / "architecture.md").read_text(encoding="utf-8")
    assert unlisted_modules(text) == []
    assert unlisted_modules(text.replace("`so3`", "`SO3`")) == ["core/so3"]
