"""``attsync-verify render report.json --out DIR [--format html|latex]``: rebuild the HTML page (or write the
ledger as LaTeX with the figures as PDF, :mod:`attsync_verify.report.latex`) from the JSON alone."""

from __future__ import annotations

import argparse
from pathlib import Path

NAME = "render"
HELP = "rebuild index.html (or a LaTeX ledger) from a report.json (recomputes nothing)"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("report", metavar="report.json", help="a report.json written by `attsync-verify report`")
    p.add_argument("--out", metavar="DIR", default=None, help="output directory (default: the JSON's directory)")
    p.add_argument("--format", choices=("html", "latex"), default="html",
                   help="html: index.html and its case files (default); latex: ledger.tex (booktabs longtable), "
                        "the figures as PDF files, figures.tex and a standalone main.tex")


def run(args: argparse.Namespace) -> int:
    from ..report.render import load_report, write_site
    from .report import check_out_dir

    report = load_report(args.report)  # validates schema_version before any work
    out = check_out_dir(args.out if args.out is not None else str(Path(args.report).parent))
    out.mkdir(parents=False, exist_ok=True)
    fig_errors: dict = {}
    import jinja2

    from ..errors import ConfigError
    from ..limits import clip, cut

    try:
        if args.format == "latex":
            from ..report.latex import write_latex

            page = write_latex(report, out, errors=fig_errors)
        else:
            page = write_site(report, out, errors=fig_errors)
    except (jinja2.UndefinedError, KeyError, TypeError) as exc:  # a tampered report the schema let through
        raise ConfigError(f"report file {clip(args.report)}: a value the page needs is missing or has the wrong "
                          f"type ({cut(str(exc), 160)}); no file was written") from None
    for key, msg in fig_errors.items():
        print(f"  figure {key} could not be drawn: {msg}")
    print(f"wrote {page}")
    return 1 if fig_errors else 0
