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
    def error(self, message: str) -> NoReturn:  # one line, exit code 2, with a "did you mean"
        from ..limits import cut

        self.exit(2, f"{self.prog}: error: {cut(message + _suggestion(self, message), 300)}\n")


def _suggestion(parser: argparse.ArgumentParser, message: str) -> str:
    """"; did you mean '--t-end'?" for an unrecognized option or an invalid choice (difflib)."""
    import re

    from ..limits import did_you_mean

    m = re.match(r"unrecognized arguments: (\S+)", message)
    if m:
        parsers, options = [parser], list[str]()
        while parsers:  # this parser's options and its subcommands' (unknown options reach the top parser)
            p = parsers.pop()
            for a in p._actions:
                options += a.option_strings
                if isinstance(a, argparse._SubParsersAction):
                    parsers += list(a.choices.values())
        return did_you_mean(m.group(1).split("=")[0], options)
    m = re.match(r"argument [^:]+: invalid choice: '([^']*)' \(choose from (.*)\)", message)
    if m:
        return did_you_mean(m.group(1), re.findall(r"'([^']*)'", m.group(2)))
    return ""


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
    from ..limits import ALLOW_LONG, MEMORY_LIMIT

    tokens = (MEMORY_LIMIT.set(getattr(args, "memory_limit", None)), ALLOW_LONG.set(bool(getattr(args, "yes", False))))
    try:
        from .common import validate_args

        validate_args(args)  # every numeric option, before any work
        return _run(args)
    except AttsyncError as exc:
        print(f"attsync-verify: error: {' '.join(str(exc).split())}", file=sys.stderr)  # one line
        return 2
    except RecursionError:  # a deeply nested input that slipped past its reader
        print("attsync-verify: error: input nested too deeply", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("attsync-verify: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # internal error: keep the traceback for a bug report
        import errno
        import traceback

        if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT, errno.EROFS, errno.EFBIG):
            # the disk or the filesystem refused an output: one line, exit 1 (outputs are written
            # atomically, so what was there before is intact)
            print(f"attsync-verify: error: cannot write {exc.filename or 'an output'}: {exc.strerror}",
                  file=sys.stderr)
            return 1

        traceback.print_exc()
        print(f"attsync-verify: internal error: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1
    finally:
        MEMORY_LIMIT.reset(tokens[0])
        ALLOW_LONG.reset(tokens[1])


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
