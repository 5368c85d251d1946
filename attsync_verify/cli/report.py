"""``attsync-verify report``: run every claim and section, write ``index.html`` and ``report.json``.

With ``--scenario FILE.toml`` the report verifies the user's own system instead of the paper's
(:func:`attsync_verify.report.assemble.build_scenario_report`): the same page, schema and exit codes, and
the verdict box (:mod:`attsync_verify.ledger.verdict_box`) printed last. ``--require ITEM,...`` makes it a
CI gate: exit 3 when a required item of the box fails, with one line per failed item saying by how much.
Python warnings raised while the report is built are printed as one-line ``warning:`` messages (each
once), never as raw warnings with source lines.
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import warnings
from pathlib import Path
from typing import TYPE_CHECKING

from ..errors import ConfigError

if TYPE_CHECKING:
    from ..ledger.verdict_box import VerdictBox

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
    p.add_argument("--scenario", metavar="FILE.toml",
                   help="verify this system instead of the paper's: a simulate scenario file with an optional "
                        "[verify] table (see README)")
    p.add_argument("--out", metavar="DIR", default=None,
                   help=f"output directory (default {DEFAULT_OUT}; with --scenario reports/scenario-NAME)")
    p.add_argument("--seed", type=int, default=None, metavar="S", help="seed of every random draw (default 0)")
    p.add_argument("--jobs", type=int, default=None, metavar="N", help="worker processes (default 2)")
    p.add_argument("--require", type=_require_list, default=None, metavar="ITEM[,ITEM...]",
                   help="with --scenario: exit 3 unless every listed item of the verdict box holds; items: "
                        + ", ".join(_requirable()))


def _requirable() -> tuple[str, ...]:
    from ..ledger.verdict_box import REQUIRABLE

    return REQUIRABLE


def _require_list(text: str) -> tuple[str, ...]:
    """``--require a,b``: known verdict-box items, each once (argparse error otherwise: exit 2)."""
    from ..limits import closest

    items = tuple(x.strip() for x in text.split(",") if x.strip())
    if not items:
        raise argparse.ArgumentTypeError("give at least one item")
    known = _requirable()
    for x in items:
        if x not in known:
            near = closest(x, known)
            hint = f" (did you mean {near!r}?)" if near is not None else ""
            raise argparse.ArgumentTypeError(f"unknown item {x!r}{hint}; known: {', '.join(known)}")
    return tuple(dict.fromkeys(items))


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
    if args.scenario:
        flags += ["--scenario", args.scenario]
    if args.seed is not None:
        flags += ["--seed", str(args.seed)]
    if args.jobs is not None:
        flags += ["--jobs", str(args.jobs)]
    if getattr(args, "require", None):
        flags += ["--require", ",".join(args.require)]
    if args.out is not None:
        flags += ["--out", args.out]
    return flags


def _scenario_input(path: str, level: str):
    """The scenario file at budget ``level`` (``[verify] starts`` from the level unless the file sets it),
    validated for a report (one-line ConfigError before any work)."""
    from ..ledger.evidence.scenario import ScenarioInput, validate_for_report
    from ..sim.scenario import load_scenario_file

    scenario, spec = load_scenario_file(path)
    spec = spec.at_level(level)
    validate_for_report(scenario, spec)
    return ScenarioInput.build(scenario, spec, path=path, text=Path(path).read_text(encoding="utf-8"))


def run(args: argparse.Namespace) -> int:
    from ..report.assemble import build_report, build_scenario_report
    from ..report.config import resolve_config

    # validate everything before any work
    cfg = resolve_config(config_file=args.config, level=args.level, seed=args.seed, jobs=args.jobs)
    inp = None
    if args.scenario:
        if cfg.claims is not None or cfg.sections is not None:
            raise ConfigError("--scenario: [run] claims and sections select parts of the paper's report; a scenario "
                              "report has its own (remove them from --config)")
        inp = _scenario_input(args.scenario, cfg.level)
    if args.require and inp is None:
        raise ConfigError("--require gates on the verdict box of a scenario report: give --scenario FILE.toml")
    default_out = args.out is None
    out_path = args.out if args.out is not None else (
        DEFAULT_OUT if inp is None else f"reports/scenario-{re.sub(r'[^A-Za-z0-9_.-]+', '-', inp.scenario.name)}")
    out = check_out_dir(out_path, parents=default_out)  # a default directory is created wherever we run
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        if inp is None:
            report = build_report(cfg, argv=_argv(args), out_dir=out_path)
        else:
            report = build_scenario_report(cfg, inp, argv=_argv(args), out_dir=out_path)
    for text in dict.fromkeys(f"{w.category.__name__}: {w.message}" for w in caught):
        print(f"attsync-verify: warning: {text}", file=sys.stderr)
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
    code = 1 if fig_errors else int(h["exit_code"])
    box = _verdict(report)
    if box is not None:
        print(verdict_lines(box))
    if args.require:
        if box is None:
            print("--require: the scenario section did not run, so no verdict box to gate on", file=sys.stderr)
            return 1
        lines = gate(box, args.require)
        for line in lines:
            print(line)
        if lines and code == 0:
            return 3
    return code


def gate(box: VerdictBox, required: tuple[str, ...]) -> list[str]:
    """One line per required item of the verdict box that did not pass (what failed and by how much); [] when
    every one passed."""
    return [f"required item {it.key!r} failed: {it.shortfall or it.text}"
            for it in (box.item(k) for k in required) if not it.passed]


def _verdict(report: dict) -> VerdictBox | None:
    """The scenario report's verdict box (None for the paper's report or a crashed section)."""
    from ..ledger.verdict_box import VerdictBox

    for s in report["sections"]:
        if s["id"] == "scenario" and s["status"] == "ok" and "verdict" in s["content"]["values"]:
            return VerdictBox.from_dict(s["content"]["values"]["verdict"])
    return None


#: The terminal's marks for the tones of the verdict box (the page's colours, in words).
MARKS = {"guaranteed": "[ok]  ", "sampled": "[~]   ", "fails": "[FAIL]", "not-applicable": "[n/a] "}


def verdict_lines(box: VerdictBox) -> str:
    """The verdict box as terminal lines: the headline, then one line per item with its tone's mark."""
    out = [f"verdict: {box.headline}"]
    out += [f"  {MARKS[it.tone]} {it.label}: {it.text}" for it in box.items]
    out.append("  ([ok] guaranteed, [~] holds on the runs or locally, [FAIL] fails, [n/a] the guarantee does not "
               "apply)")
    return "\n".join(out)
