"""``attsync-verify replay CASE.json``: re-run a saved counterexample or case exactly."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from ..errors import ConfigError
from ..io import dumps
from ..ledger.claims import replayers

NAME = "replay"
HELP = "re-run a saved counterexample / case (JSON with a 'kind') and print its classification"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", metavar="CASE.json")
    p.add_argument("--json", action="store_true", help="print the replay result as JSON")


def load_case(path: str) -> dict:
    p = Path(path)
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(f"cannot read case file {str(p)!r}: {exc.strerror}") from None
    except (json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"malformed JSON in {str(p)!r}: {exc}") from None
    if not isinstance(data, dict) or "kind" not in data:
        raise ConfigError(f"case file {str(p)!r} has no 'kind' field")
    return data


def run(args: argparse.Namespace) -> int:
    case = load_case(args.case)
    table = replayers()
    kind = case["kind"]
    if kind not in table:
        raise ConfigError(f"unknown case kind {kind!r}; known: {', '.join(sorted(table)) or '(none)'}")
    result = table[kind](case)
    if args.json:
        print(dumps(result, indent=1))
    else:
        for k, v in result.items():
            print(f"{k}: {v}")
    return 0
