"""The README says only what the gold report shows (issue 20): its findings block is generated from the
default report's data (tests/data/default_verdicts.json, written by tests/regenerate_gold.py), and no other
line of it states a count of claims or verdicts."""

from __future__ import annotations

import json
import re
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from regenerate_gold import END, START, readme_findings  # noqa: E402

README = HERE.parent / "README.md"
DATA = HERE / "data" / "default_verdicts.json"
COUNTS = re.compile(r"\b\d+ (claims|proved|violated|conditional|hold on samples|holds on samples|findings|readings)\b")


def test_the_findings_block_is_the_gold_reports():
    text = README.read_text(encoding="utf-8")
    block = START + text.split(START, 1)[1].split(END, 1)[0] + END
    data = json.loads(DATA.read_text(encoding="utf-8"))
    assert block == readme_findings(data), "run python3 tests/regenerate_gold.py"
    s = data["summary"]
    assert f"has {sum(s.values())} claims" in block and all(d["claim"] in data["claims"] for d in data["findings"])


def test_no_other_line_states_a_ledger_count():
    text = README.read_text(encoding="utf-8")
    outside = text.split(START, 1)[0] + text.split(END, 1)[1]
    assert COUNTS.findall(outside) == []
    assert COUNTS.findall("the report has 79 claims: 19 proved")   # the pattern sees a stale count


def test_the_first_screen_shows_the_path():
    """A newcomer's first screen (40 lines): both set-up commands and how to verify one's own system."""
    first = README.read_text(encoding="utf-8").splitlines()[:40]
    text = "\n".join(first)
    assert "python3 -m pip install -e . && attsync-verify report" in text
    assert 'python3 -m pip install -e ".[test]" && ruff check . && mypy && python3 -m pytest' in text
    assert "attsync-verify report --scenario" in text
    image = re.search(r"!\[[^\]]*\]\(([^)]+)\)", text)
    assert image and (README.parent / image.group(1)).is_file()
