"""Helpers shared by the CLI subcommands (argument groups)."""

from __future__ import annotations

import argparse


def add_scenario_source(p: argparse.ArgumentParser) -> None:
    """The required ``--preset NAME | --config FILE.toml`` pair shared by scenario commands
    (resolved with :func:`attsync_verify.sim.scenario.resolve_scenario`)."""
    from ..sim.presets import PRESETS

    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--preset", choices=sorted(PRESETS), help="a built-in scenario")
    src.add_argument("--config", metavar="FILE.toml", help="a scenario file (see README)")
