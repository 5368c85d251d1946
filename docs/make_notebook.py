"""Build examples/tutorial.ipynb from docs/tutorial.md, the one source of the tutorial.

    python3 docs/make_notebook.py            # rewrite examples/tutorial.ipynb
    python3 docs/make_notebook.py --check    # exit 1 when the notebook is not the one the tutorial gives

jupytext reads the Markdown (prose cells and ```python code cells); each code cell, a doctest session, becomes one
notebook cell per ``>>>`` example with the prompts removed, so the notebook runs in Jupyter as the tutorial reads.
The outputs the tutorial shows are what tests/test_tutorial.py expects from each cell when it executes the
notebook (nbclient, from the repository root).
"""

from __future__ import annotations

import doctest
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TUTORIAL = ROOT / "docs" / "tutorial.md"
NOTEBOOK = ROOT / "examples" / "tutorial.ipynb"


def examples(code: str) -> list[doctest.Example]:
    """The doctest examples of one ```python block."""
    return doctest.DocTestParser().get_examples(code, name="tutorial.md")


def notebook(text: str | None = None):
    """The tutorial as an ``nbformat`` notebook (v4): prose cells, and one code cell per doctest example."""
    import jupytext
    import nbformat

    md = jupytext.reads(TUTORIAL.read_text(encoding="utf-8") if text is None else text, fmt="md")
    cells = []
    for cell in md.cells:
        if cell.cell_type == "code" and cell.source.lstrip().startswith(">>>"):
            for ex in examples(cell.source + "\n"):
                cells.append(nbformat.v4.new_code_cell(ex.source.rstrip("\n")))
        elif cell.cell_type == "code":  # a block that is not Python (toml, sh): shown as it is, not run
            cells.append(nbformat.v4.new_markdown_cell(cell.source))
        else:
            cells.append(nbformat.v4.new_markdown_cell(cell.source))
    nb = nbformat.v4.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    nb.metadata["language_info"] = {"name": "python"}
    nb.metadata["attsync_verify"] = {"source": "docs/tutorial.md", "built_by": "docs/make_notebook.py"}
    for k, c in enumerate(nb.cells):  # stable ids: the file changes only when the tutorial does
        c["id"] = f"cell-{k}"
    return nb


def wanted_outputs(text: str | None = None) -> list[str]:
    """What the tutorial shows after each example, in the order of the notebook's code cells."""
    import jupytext

    md = jupytext.reads(TUTORIAL.read_text(encoding="utf-8") if text is None else text, fmt="md")
    return [ex.want for cell in md.cells if cell.cell_type == "code" and cell.source.lstrip().startswith(">>>")
            for ex in examples(cell.source + "\n")]


def dumps() -> str:
    import nbformat

    return nbformat.writes(notebook()) + "\n"


def main(argv: list[str]) -> int:
    text = dumps()
    if "--check" in argv:
        current = NOTEBOOK.read_text(encoding="utf-8") if NOTEBOOK.exists() else ""
        if current != text:
            print(f"{NOTEBOOK} is not the notebook docs/tutorial.md gives: run python3 docs/make_notebook.py",
                  file=sys.stderr)
            return 1
        return 0
    NOTEBOOK.write_text(text, encoding="utf-8")
    print(f"wrote {NOTEBOOK}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
