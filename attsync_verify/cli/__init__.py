"""The ``attsync-verify`` command line: a thin layer over the Python API.

Subcommands live in this package, one module each (listed in :data:`COMMANDS`), exposing
``NAME``, ``HELP``, ``add_arguments(parser)`` and ``run(args) -> int``.

Exit codes: 0 the run completed (whatever the verdicts), 1 a check crashed or an
internal error, 2 bad input (a one-line error, no traceback).
"""

from __future__ import annotations

import argparse
import sys
from typing import NoReturn

from .._version import __version__
from ..errors import AttsyncError

__all__ = ["main", "build_parser"]


#: The subcommands, in ``--help`` order (alphabetical): one module of this package each.
COMMANDS = ("certify", "check", "render", "replay", "report", "search", "simulate", "stability")


def _command_modules():
    import importlib

    return [importlib.import_module(f"{__name__}.{name}") for name in COMMANDS]


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> NoReturn:  # one line, exit code 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="attsync-verify", description=(
        "Verify Wang & Xie (2011), 'On Attitude Synchronization of Multiple Rigid Bodies with Time Delays', "
        "claim by claim."))
    parser.add_argument("--version", action="version", version=f"attsync-verify {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    for mod in _command_modules():
        p = sub.add_parser(mod.NAME, help=mod.HELP, description=mod.HELP)
        mod.add_arguments(p)
        p.set_defaults(_run=mod.run)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:
        return int(exc.code or 0)
    if not getattr(args, "_run", None):
        parser.print_help()
        return 2
    try:
        return _run(args)
    except AttsyncError as exc:
        print(f"attsync-verify: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("attsync-verify: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # internal error: keep the traceback for a bug report
        import traceback

        traceback.print_exc()
        print(f"attsync-verify: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1


def _run(args: argparse.Namespace) -> int:
    """Run a subcommand; with an output named ``-`` (``--json -``), that output owns stdout and the
    command's human-readable lines go to stderr."""
    import contextlib

    from ..io import STDOUT

    if "-" not in (getattr(args, "json", None), getattr(args, "plot", None)):
        return int(args._run(args))
    token = STDOUT.set(sys.stdout)
    try:
        with contextlib.redirect_stdout(sys.stderr):
            return int(args._run(args))
    finally:
        STDOUT.reset(token)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
