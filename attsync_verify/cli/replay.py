"""``attsync-verify replay CASE.json``: re-run a saved counterexample or case exactly."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..io import dumps, read_json
from ..ledger.claims import replayers
from ..limits import clip, cut, did_you_mean

NAME = "replay"
HELP = "re-run a saved counterexample / case (JSON with a 'kind') and print its classification"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("case", metavar="CASE.json")
    p.add_argument("--json", action="store_true", help="print the replay result as JSON")


def load_case(path: str) -> dict:
    p = Path(path)
    data = read_json(p, what="case file")  # a regular file below the size cap; one line otherwise
    if not isinstance(data, dict) or "kind" not in data:
        raise ConfigError(f"case file {clip(str(p))} has no 'kind' field")
    if not isinstance(data["kind"], str):
        raise ConfigError(f"case file {clip(str(p))}: 'kind' must be a string, got {clip(data['kind'])}")
    return data


def run(args: argparse.Namespace) -> int:
    case = load_case(args.case)
    table = replayers()
    kind = case["kind"]
    if kind not in table:
        hint = did_you_mean(kind, table)  # with a suggestion the list is noise; without one it is cut, one short line
        known = "" if hint else f"; known: {cut(', '.join(sorted(table)), 240) or '(none)'}"
        raise ConfigError(f"unknown case kind {clip(kind)}{hint}{known}")
    try:
        with np.errstate(all="raise"):
            result = table[kind](case)
    except (KeyError, TypeError, ValueError, IndexError, AttributeError, FloatingPointError) as exc:
        # the case is untrusted input: a missing or retyped field is a bad case, one line, not a traceback
        what = f"missing field {exc}" if isinstance(exc, KeyError) else f"{type(exc).__name__}: {exc}"
        raise ConfigError(f"case file {clip(args.case)} is not a valid {kind!r} case ({cut(what, 160)})") from None
    if args.json:
        print(dumps(result, indent=1))
    else:
        for k, v in result.items():
            print(f"{k}: {v}")
    return 0
