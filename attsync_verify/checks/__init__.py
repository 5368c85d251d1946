"""Check modules. Each module here exposes ``CLAIMS`` (and optionally ``REPLAYERS``);
:mod:`attsync_verify.claims` discovers them by listing this package."""
