"""The package version: the one source (pyproject.toml reads it, ``attsync_verify.__version__`` re-exports it)."""

__version__ = "0.2.0"
