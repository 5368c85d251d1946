"""Check modules. Each module here exposes ``CLAIMS`` (and optionally ``REPLAYERS``);
:mod:`attsync_verify.ledger.claims` discovers them by listing this package."""
