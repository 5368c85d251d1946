"""Atomic file output and JSON helpers: a file is either complete or absent, never half-written."""

from __future__ import annotations

import importlib
import json
import math
import os
import pkgutil
import tempfile
import tomllib
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ConfigError

__all__ = ["write_atomic", "to_jsonable", "dumps", "check_writable", "read_toml", "submodules"]


def to_jsonable(x: Any) -> Any:
    """numpy arrays/scalars -> lists/floats; non-finite floats -> None (JSON has no NaN)."""
    if isinstance(x, dict):
        return {str(k): to_jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [to_jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return to_jsonable(x.tolist())
    if isinstance(x, (np.bool_,)):
        return bool(x)
    if isinstance(x, (np.integer,)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        return v if math.isfinite(v) else None
    return x


def dumps(obj: Any, *, indent: int | None = None) -> str:
    return json.dumps(to_jsonable(obj), indent=indent, allow_nan=False)


def check_writable(path: str | Path, *, suffix: str | None = None) -> Path:
    """Validate an output path before any work: its directory exists and is writable."""
    p = Path(path)
    if suffix is not None and p.suffix.lower() != suffix:
        raise ConfigError(f"output file {str(p)!r} must end in {suffix}")
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise ConfigError(f"output directory {str(parent)!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise ConfigError(f"output directory {str(parent)!r} is not writable")
    if p.is_dir():
        raise ConfigError(f"output path {str(p)!r} is a directory")
    return p


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write to a temporary file in the same directory, fsync, then rename over ``path``."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    mode = "wb" if isinstance(data, bytes) else "w"
    fd, tmp = tempfile.mkstemp(prefix=f".{p.name}.", suffix=".tmp", dir=p.parent)
    try:
        with os.fdopen(fd, mode, **({} if isinstance(data, bytes) else {"encoding": "utf-8"})) as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, p)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return p


def read_toml(path: str | Path, *, what: str = "config file") -> dict:
    """Read a TOML file; unreadable or malformed files raise ConfigError naming the path."""
    p = Path(path)
    try:
        text = p.read_bytes()
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {str(p)!r}: {exc.strerror}") from None
    try:
        return tomllib.loads(text.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"malformed TOML in {str(p)!r}: {exc}") from None


def submodules(package) -> list:
    """Import and return the public (not ``_``-prefixed) submodules of ``package``, by name.

    The discovery seam of checks, sections and CLI commands: a new module is picked up
    without editing a central list.
    """
    mods = []
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda i: i.name):
        if not info.name.startswith("_"):
            mods.append(importlib.import_module(f"{package.__name__}.{info.name}"))
    return mods
