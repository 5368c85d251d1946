"""Print how a quick report differs from the gold: ``python3 tests/gold_diff.py [REPORT.json] [--verdicts]``.

Without REPORT.json the quick report (seed 0) is built from the current code. ``--verdicts`` shows only
what a refactoring must not change: each claim's verdict, certificate, source and sample count, and each
section's status. Exit 1 when anything differs.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE.parent))   # this checkout's package, not an editable install elsewhere
VERDICT_FIELDS = ("verdict", "certificate", "source", "samples")


def main(argv: list[str]) -> int:
    sys.path.insert(0, str(HERE))
    from test_gold_report import GOLD, differences, digest

    args = [a for a in argv if not a.startswith("--")]
    if args:
        report = json.loads(Path(args[0]).read_text(encoding="utf-8"))
    else:
        from attsync_verify.report.assemble import build_report
        from attsync_verify.report.config import resolve_config

        report = build_report(resolve_config(level="quick", seed=0, jobs=2), date="2000-01-01T00:00:00+00:00",
                              progress=False)
    gold = json.loads(GOLD.read_text(encoding="utf-8"))
    new = json.loads(json.dumps(digest(report)))
    if "--verdicts" in argv:
        def keep(doc):
            return {"claims": {k: {f: v.get(f) for f in VERDICT_FIELDS} for k, v in doc["ledger"]["claims"].items()},
                    "sections": {s["id"]: s["status"] for s in doc["sections"]}}
        gold, new = keep(gold), keep(new)
    diff = differences(gold, new)
    for d in diff:
        print(d[:400])
    print(f"{len(diff)} difference(s) from {GOLD.name}")
    return 1 if diff else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
