"""CLI subcommands, one module each (discovered by :mod:`attsync_verify.cli`)."""

from __future__ import annotations

import argparse


def add_scenario_source(p: argparse.ArgumentParser) -> None:
    """The required ``--preset NAME | --config FILE.toml`` pair shared by scenario commands
    (resolved with :func:`attsync_verify.config.resolve_scenario`)."""
    from ..presets import PRESETS

    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--preset", choices=sorted(PRESETS), help="a built-in scenario")
    src.add_argument("--config", metavar="FILE.toml", help="a scenario file (see README)")
