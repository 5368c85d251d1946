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
                        f"{MEMORY_FRACTION * 100:.0f}%% of the memory available, under RLIMIT_AS and the "
                        f"cgroup limit)")
    add_yes(p)


def _memory_size(parse):
    def convert(text: str) -> int:
        from ..errors import ConfigError

        try:
            return parse(text)
        except ConfigError as exc:
            raise argparse.ArgumentTypeError(str(exc)) from None

    convert.__name__ = "size"
    return convert



def add_yes(p: argparse.ArgumentParser) -> None:
    """``--yes``: run work whose estimated time is above :data:`attsync_verify.limits.LONG_RUN_S`."""
    from ..limits import LONG_RUN_S

    p.add_argument("--yes", action="store_true",
                   help=f"run even when the estimated run time is above {LONG_RUN_S / 60:g} minutes")


#: Options by destination, validated once for every command that has them (before any work):
#: ``("positive", None)`` a positive finite number; ``("count", cap)`` an integer in 1..CAPS[cap];
#: ``("seed", None)`` an integer in 0..2**63-1; ``("angle", hi)`` a number in (0, hi);
#: ``("nonnegative", hi)`` a number in [0, hi].
OPTION_RULES: dict[str, tuple[str, str | float | None]] = {
    "dt": ("positive", None), "t_end": ("positive", None), "sample_dt": ("positive", None),
    "window": ("positive", None), "w_max": ("nonnegative", 1e6), "alpha": ("angle", 180.0),
    "samples": ("count", "samples"), "batch_size": ("count", "batch"), "workers": ("count", "workers"),
    "generations": ("count", "generations"), "budget": ("count", "budget"), "jobs": ("count", "jobs"),
    "seed": ("seed", None),
}


def validate_args(args: argparse.Namespace) -> None:
    """Validate every option of :data:`OPTION_RULES` the command has (one-line ConfigError naming the flag).

    >>> validate_args(argparse.Namespace(dt=0.01, seed=3))
    >>> validate_args(argparse.Namespace(dt=float("nan")))
    Traceback (most recent call last):
    ...
    attsync_verify.errors.ConfigError: --dt must be finite, got nan
    """
    import math

    from ..core.validation import positive_number
    from ..errors import ConfigError
    from ..limits import CAPS, clip, count

    for dest, (rule, arg) in OPTION_RULES.items():
        value = getattr(args, dest, None)
        if value is None:
            continue
        flag = "--" + dest.replace("_", "-")
        if rule == "positive":
            positive_number(value, flag)
        elif rule == "nonnegative":
            if not (isinstance(value, float) and math.isfinite(value) and 0 <= value <= float(arg or 0)):
                raise ConfigError(f"{flag} must be a number in [0, {arg:g}], got {clip(value)}")
        elif rule == "angle":
            if not (isinstance(value, float) and 0 < value < float(arg or 0)):
                raise ConfigError(f"{flag} must be in (0, {arg:g}) degrees, got {clip(value)}")
        elif rule == "count":
            count(value, flag, cap=str(arg))
        else:
            count(value, flag, lo=0, cap=CAPS["seed"])
