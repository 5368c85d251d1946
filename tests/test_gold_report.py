"""The quick-level report.json held to its gold (issue 11: behaviour unchanged by refactoring).

Every verdict must be identical and every number identical to 1e-12 relative (numbers inside strings too),
except rounding-level numbers (both below 1e-9 in absolute value) and fields dominated by cancellation
(error estimates and their ratios, observed orders, residuals, the collocation error), which move with the
BLAS, numpy and compiler versions (:data:`TINY`, :data:`NOISY_KEYS`); timings, dates, paths, the git
revision, the machine and package versions are exempt. Long
numeric series (figure data) are compared through their length, first and last values, sum,
sum of absolute values, minimum and maximum, so the gold file stays small.

A change that is meant to change the report regenerates the gold with ``python3 tests/regenerate_gold.py``
and says why in the commit (``python3 tests/gold_diff.py`` shows the differences first). The quick report is
the session's (tests/conftest.py), built once from the session's evidence.
"""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import pytest

GOLD = Path(__file__).parent / "data" / "gold_quick_report.json"
EXEMPT = {"runtime_s", "timings", "date", "git", "machine", "python_executable", "versions", "commands",
          "toolkit_version", "version", "traceback", "config_file", "jobs"}
LONG = 20


def _numbers(x) -> bool:
    return isinstance(x, list) and len(x) > LONG and all(v is None or (isinstance(v, (int, float)) and
                                                                      not isinstance(v, bool)) for v in x)


def digest(x):
    """The document with exempt keys dropped, long numeric series summarised and the ledger's rows keyed by
    claim id (the ledger's order is compared on its own, as ``claim_order``)."""
    if isinstance(x, dict) and isinstance(x.get("ledger"), dict) and isinstance(x["ledger"].get("claims"), list):
        rows = x["ledger"]["claims"]
        x = {**x, "ledger": {**x["ledger"], "claims": {r["claim"]: r for r in rows},
                             "claim_order": [r["claim"] for r in rows]}}
    if isinstance(x, dict):
        return {k: digest(v) for k, v in sorted(x.items()) if k not in EXEMPT}
    if _numbers(x):
        v = [float(a) for a in x if a is not None]
        return {"series_n": len(x), "nulls": len(x) - len(v), "first": x[0], "last": x[-1],
                "sum": math.fsum(v), "abs_sum": math.fsum(abs(a) for a in v),
                "min": min(v) if v else None, "max": max(v) if v else None}
    if isinstance(x, list):
        return [digest(v) for v in x]
    return x


#: Numbers at the level of rounding: below this (in absolute value, gold and new alike) they are residuals,
#: error estimates or rounding-level differences, which move with the BLAS, numpy or compiler version; the
#: verdicts that rest on them are compared exactly.
TINY = 1e-9
#: Fields dominated by cancellation (a step-halving difference, its ratio to a violation, an observed order
#: from such differences, the collocation error as it reaches rounding): compared to NOISY_RTOL relative.
NOISY_KEYS = ("error_estimate", "ratio", "observed_order", "residual", "sigma_min", "_max_rel", "plus_estimate")
NOISY_FIGURES = ("stability-convergence",)
NOISY_RTOL = 1e-3
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")


def _same_number(a: float, b: float, noisy: bool) -> bool:
    if a == b or abs(a - b) <= 1e-12 * max(abs(a), abs(b)) + 1e-300:
        return True
    if abs(a) < TINY and abs(b) < TINY:
        return True
    return noisy and abs(a - b) <= NOISY_RTOL * max(abs(a), abs(b))


def _same_text(a: str, b: str, noisy: bool) -> bool:
    """Equal words, and equal numbers inside the text by the numeric rule (a message prints a residual)."""
    if a == b:
        return True
    if _NUMBER.sub("#", a) != _NUMBER.sub("#", b):
        return False
    na, nb = _NUMBER.findall(a), _NUMBER.findall(b)
    return all(_same_number(float(x), float(y), noisy) for x, y in zip(na, nb, strict=True))


def differences(a, b, path: str = "", out: list | None = None, noisy: bool = False) -> list[str]:
    out = [] if out is None else out
    if isinstance(a, dict) and isinstance(b, dict):
        noisy = noisy or a.get("id") in NOISY_FIGURES
        for k in sorted(set(a) | set(b)):
            if k not in a or k not in b:
                out.append(f"{path}/{k}: only in the {'new report' if k in b else 'gold'}")
            else:
                differences(a[k], b[k], f"{path}/{k}", out, noisy or any(n in k for n in NOISY_KEYS))
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append(f"{path}: length {len(a)} (gold) vs {len(b)}")
        else:
            for i, (x, y) in enumerate(zip(a, b, strict=True)):
                differences(x, y, f"{path}[{i}]", out, noisy)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool) \
            and not isinstance(b, bool):
        if not _same_number(float(a), float(b), noisy):
            out.append(f"{path}: {a!r} (gold) vs {b!r}")
    elif isinstance(a, str) and isinstance(b, str):
        if not _same_text(a, b, noisy):
            out.append(f"{path}: {a[:160]!r} (gold) vs {b[:160]!r}")
    elif a != b:
        out.append(f"{path}: {str(a)[:160]!r} (gold) vs {str(b)[:160]!r}")
    return out


@pytest.mark.xdist_group("quick")
def test_quick_report_matches_its_gold(quick_report):
    new = digest(quick_report)
    gold = json.loads(GOLD.read_text(encoding="utf-8"))
    diff = differences(gold, json.loads(json.dumps(new)))
    assert diff == [], f"{len(diff)} differences from the gold quick report, first: " + "; ".join(diff[:8])


def test_the_comparison_sees_a_changed_verdict_and_a_changed_number():
    """Mutants: one verdict flipped, one number moved by 1e-9 relative, one series element changed."""
    gold = json.loads(GOLD.read_text(encoding="utf-8"))
    claims = gold["ledger"]["claims"]
    first = gold["ledger"]["claim_order"][0]
    a = json.loads(json.dumps(gold))
    a["ledger"]["claims"][first]["verdict"] = "violated" if claims[first]["verdict"] != "violated" else "proved"
    assert any("verdict" in d for d in differences(gold, a))
    b = json.loads(json.dumps(gold))
    k = next(i for i, c in claims.items() if isinstance(c.get("worst_margin"), float) and abs(c["worst_margin"]) > 1e-6)
    b["ledger"]["claims"][k]["worst_margin"] *= 1 + 1e-9
    assert any("worst_margin" in d for d in differences(gold, b))
    c = json.loads(json.dumps(gold))

    def bump(text):   # the first number of a message above rounding level, moved by 10%
        for m in _NUMBER.finditer(text):
            if abs(float(m[0])) > 1e-6:
                return text[:m.start()] + repr(float(m[0]) * 1.1) + text[m.end():]
        return None

    m = next(i for i, x in claims.items() if bump(x["message"]) is not None)
    c["ledger"]["claims"][m]["message"] = bump(claims[m]["message"])
    assert any("message" in d for d in differences(gold, c)), "a number changed inside a message is seen"
    assert differences({"e": 1e-15}, {"e": 4e-15}) == [] and differences({"e": 1e-7}, {"e": 2e-7})
    assert differences({"error_estimate": 1.0}, {"error_estimate": 1.0 + 1e-5}) == []
    assert differences({"error_estimate": 1.0}, {"error_estimate": 1.01})
    series = digest({"y": [0.5] * 30})
    moved = digest({"y": [0.5] * 29 + [0.5 + 1e-9]})
    assert differences(series, moved)
