"""``attsync-verify report``: run every claim and section, write ``index.html`` and ``report.json``."""

from __future__ import annotations

import argparse
import os
from pathlib import Path

from ..errors import ConfigError

NAME = "report"
HELP = "run every claim and report section and write the HTML verification report (+ report.json)"
DEFAULT_OUT = "reports/latest"


def add_arguments(p: argparse.ArgumentParser) -> None:
    lvl = p.add_mutually_exclusive_group()
    lvl.add_argument("--quick", dest="level", action="store_const", const="quick",
                     help="small budgets (under a minute)")
    lvl.add_argument("--thorough", dest="level", action="store_const", const="thorough",
                     help="large budgets (minutes)")
    p.add_argument("--config", metavar="FILE.toml", help="budgets, seed, jobs, claim/section selection (see README)")
    p.add_argument("--out", metavar="DIR", default=DEFAULT_OUT, help=f"output directory (default {DEFAULT_OUT})")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="seed of every random draw (default 0)")
    p.add_argument("--jobs", type=int, default=None, metavar="N", help="worker processes (default 2)")


def check_out_dir(path: str, *, parents: bool = False) -> Path:
    """An output directory that exists and is writable, or can be created inside an existing one
    (with ``parents``: inside the nearest existing ancestor)."""
    out = Path(path)
    if parents and not out.exists():
        anc = out.parent
        while str(anc) not in ("", ".") and not anc.exists():
            anc = anc.parent
        anc = anc if str(anc) else Path(".")
        if not anc.is_dir() or not os.access(anc, os.W_OK):
            raise ConfigError(f"--out {str(out)!r}: cannot create it under {str(anc)!r}")
        return out
    if out.exists():
        if not out.is_dir():
            raise ConfigError(f"--out {str(out)!r} exists and is not a directory")
        if not os.access(out, os.W_OK):
            raise ConfigError(f"--out directory {str(out)!r} is not writable")
        return out
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise ConfigError(f"--out {str(out)!r}: parent directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise ConfigError(f"--out {str(out)!r}: parent directory {str(parent)!r} is not writable")
    return out


def _argv(args) -> list[str]:
    flags = []
    if args.level:
        flags.append(f"--{args.level}")
    if args.config:
        flags += ["--config", args.config]
    if args.seed is not None:
        flags += ["--seed", str(args.seed)]
    if args.jobs is not None:
        flags += ["--jobs", str(args.jobs)]
    if args.out != DEFAULT_OUT:
        flags += ["--out", args.out]
    return flags


def run(args) -> int:
    from ..report.assemble import build_report
    from ..report.config import resolve_config

    # validate everything before any work
    cfg = resolve_config(config_file=args.config, level=args.level, seed=args.seed, jobs=args.jobs)
    default_out = args.out == DEFAULT_OUT
    out = check_out_dir(args.out, parents=default_out)  # the default reports/latest is created wherever we run
    report = build_report(cfg, argv=_argv(args), out_dir=args.out)
    from ..report.render import write_site

    out.mkdir(parents=default_out, exist_ok=True)
    fig_errors: dict = {}
    page = write_site(report, out, report_json=True, errors=fig_errors)
    h = report["header"]
    counts = ", ".join(f"{k} {v}" for k, v in h["summary"].items() if v)
    print(f"report ({h['level']}, {h['runtime_s']:.1f} s): {counts}; sections: "
          + ", ".join(f"{s['id']} {s['status']} ({s['runtime_s'] or 0:.1f} s)" for s in report["sections"]))
    for s in report["sections"]:
        if s["status"] == "error":
            print(f"  section {s['id']} crashed: {s['error']}")
    for c in report["ledger"]["claims"]:
        if c["verdict"] == "error":
            print(f"  claim {c['claim']} crashed: {c['message']}")
    for key, msg in fig_errors.items():
        print(f"  figure {key} could not be drawn: {msg}")
    print(f"wrote {page} and {out / 'report.json'}")
    return 1 if fig_errors else int(h["exit_code"])
