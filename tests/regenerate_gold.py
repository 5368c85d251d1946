"""Rewrite the gold files from the current code: ``python3 tests/regenerate_gold.py`` (from the repository).

- ``tests/data/gold_quick_report.json``: the digest of the quick report (seed 0) that
  tests/test_gold_report.py holds the code to;
- ``tests/data/default_verdicts.json``: the default report's (seed 0) verdict, certificate, source and N of
  every claim, and its summary counts: the cache the quick = default test reads (tests/test_ledger.py; the
  thorough test recomputes it).

``--quick`` rewrites only the first.

A change that is meant to change the report runs this and says why in its commit; the diff of the gold
file shows exactly what moved.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))   # this checkout's package, not an editable install elsewhere


def quick_gold() -> None:
    sys.path.insert(0, str(HERE))
    from test_gold_report import GOLD, digest

    from attsync_verify.report.assemble import build_report
    from attsync_verify.report.config import resolve_config

    report = build_report(resolve_config(level="quick", seed=0, jobs=2), date="2000-01-01T00:00:00+00:00",
                          progress=False)
    GOLD.write_text(json.dumps(digest(report), indent=0, sort_keys=True, separators=(",", ":"), allow_nan=False) + "\n",
                    encoding="utf-8")
    print(f"wrote {GOLD}")


def default_gold() -> None:
    from attsync_verify.report.assemble import build_report
    from attsync_verify.report.config import resolve_config

    report = build_report(resolve_config(level="default", seed=0, jobs=2), date="2000-01-01T00:00:00+00:00",
                          progress=False)
    fields = ("verdict", "certificate", "source", "samples")
    out = {"level": "default", "seed": 0, "summary": report["header"]["summary"],
           "summary_by_source": report["header"]["summary_by_source"],
           "claims": {r["claim"]: {f: r[f] for f in fields} for r in report["ledger"]["claims"]}}
    path = HERE / "data" / "default_verdicts.json"
    path.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    print(f"wrote {path}")


if __name__ == "__main__":
    quick_gold()
    if "--quick" not in sys.argv[1:]:
        default_gold()
