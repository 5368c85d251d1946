"""Sphinx configuration of the attsync-verify documentation site (``pip install -e ".[docs]"``, then
``sphinx-build -W -b html docs docs/_build/html``; ``.ci/run`` builds it with warnings as errors)."""

from __future__ import annotations

import re

import attsync_verify

project = "attsync-verify"
author = "attsync-verify maintainers"
copyright = "2026, attsync-verify maintainers"
release = attsync_verify.__version__
version = release

extensions = [
    "myst_parser",             # the pages are Markdown (the same files the repository shows)
    "sphinx.ext.autodoc",      # the API reference from the docstrings
    "numpydoc",                # which are numpydoc
    "sphinx.ext.mathjax",
    "sphinxarg.ext",           # the CLI reference from the argparse parser itself
]

source_suffix = {".md": "markdown", ".rst": "restructuredtext"}
root_doc = "index"
exclude_patterns = ["_build", "Thumbs.db", ".DS_Store"]
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
suppress_warnings = ["myst.xref_missing"]  # GitHub-style links to files outside docs/ (README, examples/)

autodoc_typehints = "none"                  # numpydoc's Parameters sections carry the types
autodoc_member_order = "bysource"
numpydoc_show_class_members = False
numpydoc_class_members_toctree = False
numpydoc_validation_checks: set[str] = set()

html_theme = "pydata_sphinx_theme"
html_title = f"attsync-verify {release}"
html_static_path: list[str] = []
html_theme_options = {"navigation_with_keys": False, "show_toc_level": 2}


_BARS = re.compile(r"(?<![`\\|])\|([^|`\s][^|`]*?)\|(?![`|])")


def _escape_bars(app, what, name, obj, options, lines):  # noqa: ARG001 (Sphinx's event signature)
    """The docstrings write a set's size or a norm as |N_i|, |E|, |w_i| (as the paper does), which
    reStructuredText reads as a substitution: escape the bars outside inline literals."""
    for k, line in enumerate(lines):
        parts = line.split("``")
        lines[k] = "``".join(_BARS.sub(r"\\|\1\\|", p) if i % 2 == 0 else p for i, p in enumerate(parts))


def setup(app):
    app.connect("autodoc-process-docstring", _escape_bars, priority=400)
