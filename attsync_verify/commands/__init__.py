"""CLI subcommands, one module each (discovered by :mod:`attsync_verify.cli`)."""
