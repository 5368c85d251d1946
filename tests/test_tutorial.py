"""docs/tutorial.md runs, as the notebook examples/tutorial.ipynb (issue 16: "It runs as a test"; issue 24: "the
notebook executes in the suite"). The Markdown is the one source: docs/make_notebook.py builds the notebook from
it (one code cell per ``>>>`` example), a test holds the committed notebook to it, and the notebook is executed
with nbclient from the repository root, each cell's output checked against what the tutorial shows (doctest's
comparison: ELLIPSIS, NORMALIZE_WHITESPACE)."""

from __future__ import annotations

import copy
import doctest
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "docs" / "tutorial.md"
FENCE = re.compile(r"^```python\n(.*?)^```", re.S | re.M)
sys.path.insert(0, str(ROOT / "docs"))

import make_notebook  # noqa: E402

FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


def python_blocks(text: str) -> list[str]:
    """The contents of the ```python fenced blocks, in order."""
    return FENCE.findall(text)


def test_tutorial_blocks_are_doctests():
    blocks = python_blocks(TUTORIAL.read_text(encoding="utf-8"))
    assert len(blocks) >= 5
    assert all(b.lstrip().startswith(">>>") for b in blocks), "every python block is a doctest session"


def test_the_notebook_is_the_tutorials():
    assert (ROOT / "examples" / "tutorial.ipynb").read_text(encoding="utf-8") == make_notebook.dumps(), \
        "examples/tutorial.ipynb is stale: run python3 docs/make_notebook.py"


def cell_text(cell) -> str:
    """What a doctest would see from an executed cell: its printed output, then its value's repr."""
    out = []
    for o in cell.get("outputs", []):
        if o["output_type"] == "stream" and o["name"] == "stdout":
            out.append(o["text"])
        elif o["output_type"] == "execute_result":
            out.append(o["data"].get("text/plain", "") + "\n")
        elif o["output_type"] == "error":
            out.append(f"{o['ename']}: {o['evalue']}\n")
    return "".join(out)


def mismatches(outputs: list[str], wants: list[str], sources: list[str]) -> list[str]:
    checker = doctest.OutputChecker()
    return [f">>> {src}\nexpected:\n{want}got:\n{got}" for got, want, src in zip(outputs, wants, sources, strict=True)
            if not checker.check_output(want, got, FLAGS)]


@pytest.fixture(scope="module")
def executed():
    import nbclient

    nb = copy.deepcopy(make_notebook.notebook())
    import nbformat

    # doctest compares repr(); IPython's pretty printer wraps and reorders long values: print plain reprs
    nb.cells.insert(0, nbformat.v4.new_code_cell(
        "get_ipython().display_formatter.formatters['text/plain'].pprint = False"))
    nbclient.NotebookClient(nb, timeout=600, kernel_name="python3", allow_errors=True,
                            resources={"metadata": {"path": str(ROOT)}}).execute()
    return [c for c in nb.cells[1:] if c.cell_type == "code"]


def test_the_tutorial_runs(executed):
    wants = make_notebook.wanted_outputs()
    assert len(executed) == len(wants) >= 25
    outputs = [cell_text(c) for c in executed]
    bad = mismatches(outputs, wants, [c.source for c in executed])
    assert bad == [], "\n\n".join(bad)


def test_a_wrong_output_fails(executed):
    """The harness can fail: a tutorial line whose shown output is wrong is reported."""
    wants = make_notebook.wanted_outputs()
    k = next(i for i, w in enumerate(wants) if w.strip())
    wrong = list(wants)
    wrong[k] = "not what it prints\n"
    outputs = [cell_text(c) for c in executed]
    assert len(mismatches(outputs, wrong, [c.source for c in executed])) == 1
