"""Helpers shared by the CLI subcommands (argument groups)."""

from __future__ import annotations

import argparse


def add_scenario_source(p: argparse.ArgumentParser) -> None:
    """The required ``--preset NAME | --scenario FILE.toml`` pair (``--config`` an alias) shared by scenario commands
    (resolved with :func:`attsync_verify.sim.scenario.resolve_scenario`)."""
    from ..sim.presets import PRESETS

    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--preset", choices=sorted(PRESETS), help="a built-in scenario")
    src.add_argument("--scenario", "--config", dest="config", metavar="FILE.toml",
                     help="a scenario file (see README); --config is an alias")


def add_memory_limit(p: argparse.ArgumentParser) -> None:
    """``--memory-limit SIZE``: the pre-flight limit of :mod:`attsync_verify.sim.resources`
    (bytes, 4G, 512M, 50%; default 80% of the available memory), parsed to bytes."""
    from ..sim.resources import MEMORY_FRACTION, parse_memory_size

    p.add_argument("--memory-limit", type=_memory_size(parse_memory_size), default=None, metavar="SIZE",
                   help=f"refuse work whose estimated memory is above SIZE (e.g. 4G, 512M, 50%%; default "
                        f"{MEMORY_FRACTION * 100:.0f}%% of the available memory)")


def _memory_size(parse):
    def convert(text: str) -> int:
        from ..errors import ConfigError

        try:
            return parse(text)
        except ConfigError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = "size"
    return convert

