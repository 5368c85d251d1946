"""``attsync-verify check``: run claims of the ledger and print their verdicts."""

from __future__ import annotations

import argparse
from collections.abc import Sequence

from ..errors import ConfigError
from ..io import check_writable, dumps, write_atomic
from ..ledger.claims import Budget, Claim, ClaimResult, all_claims, run_claims, select_claims
from ..ledger.headlines import counterexample_counts
from .progress import ProgressBar

NAME = "check"
HELP = "run claims (ids or groups such as lemma1, lemma2, proof-steps, functional); all with no argument"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("claims", nargs="*", metavar="CLAIM_OR_GROUP", help="claim ids or group names")
    p.add_argument("--list", action="store_true", help="list the claims and exit")
    p.add_argument("--budget", type=int, default=None, metavar="N", help="samples per sampled check")
    p.add_argument("--level", choices=("quick", "default", "thorough"), default="default",
                   help="budget level for inner work (default: default)")
    p.add_argument("--seed", type=int, default=0, metavar="S", help="seed of every random draw (default 0)")
    p.add_argument("--json", metavar="FILE", help="write the results as JSON")


DEFAULT_SAMPLES = {"quick": 10, "default": 50, "thorough": 1000}


def summary_line(rows: Sequence[ClaimResult]) -> str:
    """``N claims: 3 proved, 2 violated (2 exact), 1 distinct counterexample, ...`` for results ``rows`` (two rows
    refuted by one saved case are one counterexample: :func:`~attsync_verify.ledger.headlines.counterexample_counts`).
    """
    from collections import Counter

    c = Counter(r.verdict for r in rows)
    parts = []
    for v in ("proved", "holds-on-samples", "conditional", "violated", "inconclusive", "not-checked", "error"):
        if c[v]:
            extra = ""
            if v == "violated":
                cc = Counter(r.certificate for r in rows if r.verdict == "violated")
                extra = " (" + ", ".join(f"{cc[k]} {k}" for k in ("exact", "numerical") if cc[k]) + ")"
                d = counterexample_counts(rows)["distinct"]
                extra += f", {d} distinct counterexample{'' if d == 1 else 's'}"
            parts.append(f"{c[v]} {v}{extra}")
    return f"{len(rows)} claims: " + ", ".join(parts)


def run(args: argparse.Namespace) -> int:
    if args.list:
        for c in all_claims():
            state = "" if c.check is not None else "  (not checked)"
            print(f"{c.id:<34} {c.group:<12} {c.equation:<9} {c.statement}{state}")
        return 0
    if args.budget is not None and args.budget < 1:
        raise ConfigError(f"--budget must be a positive integer, got {args.budget}")
    if args.seed < 0:
        raise ConfigError(f"--seed must be non-negative, got {args.seed}")
    budget = Budget(samples=args.budget or DEFAULT_SAMPLES[args.level], seed=args.seed, level=args.level)
    claims = select_claims(args.claims)
    json_path = check_writable(args.json) if args.json else None
    done = [0]
    with ProgressBar("check") as bar:
        def progress(claim: Claim) -> None:
            bar(done[0] / max(1, len(claims)), claim.id)
            done[0] += 1

        results = run_claims(claims, budget, progress)
        bar(1.0)
    crashed = False
    # the paper's own claims first, then the readings of garbled print, then the toolkit's findings
    for src, title in (("paper", "paper claims"), ("reading", "readings"), ("finding", "findings")):
        rows = [r for r in results if r.source == src]
        if not rows:
            continue
        print(f"== {title}: {summary_line(rows)}")
        for r in rows:
            margin = "" if r.worst_margin is None else f"  worst margin {r.worst_margin:.3g}"
            samples = "" if r.samples is None else f"  N={r.samples} seed={r.seed}"
            cert = f" ({r.certificate})" if r.verdict == "violated" and r.certificate else ""
            print(f"{r.claim:<34} {r.verdict + cert:<29}{samples}{margin}  {r.message}".rstrip())
            crashed |= r.verdict == "error"
    cx = counterexample_counts(results)
    if cx["shared"]:
        print(f"counterexamples: {cx['rows']} violated rows, {cx['distinct']} distinct counterexamples; one "
              "counterexample refutes several claims: " + "; ".join(", ".join(g) for g in cx["shared"]))
    if json_path is not None:
        write_atomic(json_path, dumps([r.as_dict() for r in results], indent=1))
        print(f"wrote {json_path}")
    return 1 if crashed else 0
