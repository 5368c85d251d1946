"""docs/tutorial.md runs: its ```python blocks are one doctest (outputs as shown), run from the
repository root like a reader would (issue 16: "It runs as a test")."""

from __future__ import annotations

import doctest
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "docs" / "tutorial.md"
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)


def python_blocks(text: str) -> list[str]:
    """The contents of the ```python fenced blocks, in order."""
    return FENCE.findall(text)


def test_tutorial_blocks_are_doctests():
    blocks = python_blocks(TUTORIAL.read_text(encoding="utf-8"))
    assert len(blocks) >= 5
    assert all(b.lstrip().startswith(">>>") for b in blocks), "every python block is a doctest session"


def test_the_tutorial_runs(monkeypatch):
    monkeypatch.chdir(ROOT)  # the tutorial's paths are relative to the repository root
    text = "\n".join(python_blocks(TUTORIAL.read_text(encoding="utf-8")))
    test = doctest.DocTestParser().get_doctest(text, {}, "tutorial.md", str(TUTORIAL), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    out: list[str] = []
    runner.run(test, out=out.append)
    assert runner.failures == 0, "".join(out)
    assert runner.tries >= 25


def test_a_wrong_output_fails(monkeypatch):
    """The harness can fail: a tutorial line whose shown output is wrong is reported."""
    test = doctest.DocTestParser().get_doctest(">>> 1 + 1\n3\n", {}, "mutant", None, 0)
    runner = doctest.DocTestRunner()
    runner.run(test, out=lambda s: None)
    assert runner.failures == 1
