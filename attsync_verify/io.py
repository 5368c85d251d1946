"""Atomic file output and JSON helpers: a file is either complete or absent, never half-written."""

from __future__ import annotations

import errno
import importlib
import json
import math
import os
import pkgutil
import stat
import sys
import tempfile
import tomllib
from contextvars import ContextVar
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from .errors import ConfigError

#: Where an output named ``-`` goes: the command line sets it to the real stdout while it sends its
#: human-readable lines to stderr (``--json -``); unset means ``sys.stdout``.
STDOUT: ContextVar[Any] = ContextVar("attsync_stdout", default=None)

__all__ = ["STDOUT", "write_atomic", "output_kind", "to_jsonable", "dumps", "check_writable", "read_toml", "read_json",
           "submodules"]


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


def _umask() -> int:
    """The process's umask (read without changing it where /proc allows; else set and restored)."""
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    except (OSError, ValueError):
        pass
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def output_kind(path: str | Path) -> str:
    """What an output path names: ``"stdout"`` (``-``), ``"new"`` (nothing there yet), ``"file"`` (a
    regular file, possibly behind symlinks), ``"stream"`` (a character device such as /dev/null, or a
    FIFO: written to directly, never replaced), ``"directory"`` or ``"other"`` (a socket or a block
    device: refused).

    >>> output_kind("-"), output_kind("/dev/null")
    ('stdout', 'stream')
    """
    if str(path) == "-":
        return "stdout"
    try:
        st = os.stat(path)  # follows symlinks: a link to a file is written through, never replaced
    except FileNotFoundError:
        return "new"
    except OSError:
        return "other"
    if stat.S_ISREG(st.st_mode):
        return "file"
    if stat.S_ISCHR(st.st_mode) or stat.S_ISFIFO(st.st_mode):
        return "stream"
    if stat.S_ISDIR(st.st_mode):
        return "directory"
    return "other"


def check_writable(path: str | Path, *, suffix: str | None = None) -> Path:
    """Validate an output path before any work.

    ``-`` (stdout), a character device or a FIFO (``--json /dev/null``) are accepted when writable and
    are written to directly; a regular file or a new path needs a writable directory (the file is
    replaced atomically); a directory, socket or block device is refused.
    """
    p = Path(path)
    kind = output_kind(p)
    if kind in ("stdout", "stream"):
        if kind == "stream" and not os.access(p, os.W_OK):
            raise ConfigError(f"output {str(p)!r} is not writable")
        return p
    if suffix is not None and p.suffix.lower() != suffix:
        raise ConfigError(f"output file {str(p)!r} must end in {suffix}")
    if kind == "directory":
        raise ConfigError(f"output path {str(p)!r} is a directory")
    if kind == "other":
        raise ConfigError(f"output path {str(p)!r} is not a regular file (a socket or a block device): refused")
    target = Path(os.path.realpath(p))
    parent = target.parent
    if not parent.is_dir():
        raise ConfigError(f"output directory {str(p.parent) or '.'!r} does not exist")
    if not os.access(parent, os.W_OK):
        raise ConfigError(f"output directory {str(p.parent) or '.'!r} is not writable")
    return p


def _write_stream(path: str | Path, data: str | bytes) -> None:
    """Write to stdout, a character device or a FIFO without replacing it (a FIFO with no reader is an
    error, not a hang)."""
    raw = data.encode("utf-8") if isinstance(data, str) else data
    if str(path) == "-":
        out = STDOUT.get() or sys.stdout
        out.flush()
        buf = getattr(out, "buffer", None)
        if buf is not None:
            buf.write(raw)
            buf.flush()
        else:  # a text stream without a byte layer (a test's capture)
            out.write(raw.decode("utf-8"))
            out.flush()
        return
    try:
        fd = os.open(path, os.O_WRONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        if exc.errno == errno.ENXIO:
            raise ConfigError(f"output {str(path)!r} is a FIFO with no reader") from None
        raise
    try:
        os.set_blocking(fd, True)
        view = memoryview(raw)
        while view:
            view = view[os.write(fd, view):]
    finally:
        os.close(fd)


def write_atomic(path: str | Path, data: str | bytes) -> Path:
    """Write ``data`` to ``path``; a regular file is either complete or absent, never half-written.

    A new path or a regular file is written to a temporary file in the same directory, fsynced and
    renamed over the target (through symlinks: the link is kept and its target replaced). The file gets
    the mode of the file it replaces, else ``0o666`` minus the umask (0644 by default). ``-`` means
    stdout; a character device or a FIFO (``/dev/null``, a named pipe) is written to directly and never
    replaced; a directory, socket or block device is refused (:class:`ConfigError`).
    """
    p = Path(path)
    kind = output_kind(p)
    if kind in ("stdout", "stream"):
        _write_stream(p, data)
        return p
    if kind in ("directory", "other"):
        raise ConfigError(f"output path {str(p)!r} is not a regular file: refused (nothing was written)")
    target = Path(os.path.realpath(p)) if kind == "file" else p
    if kind == "new" and p.is_symlink():   # a dangling link: write where it points
        target = Path(os.path.realpath(p))
    target.parent.mkdir(parents=True, exist_ok=True)
    mode = stat.S_IMODE(os.stat(target).st_mode) if kind == "file" else 0o666 & ~_umask()
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data.encode("utf-8") if isinstance(data, str) else data)
            fh.flush()
            os.fchmod(fh.fileno(), mode)
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        try:
            os.unlink(tmp)
        except OSError:
            pass
        raise
    return p


def read_toml(path: str | Path, *, what: str = "config file") -> dict:
    """Read a TOML file; unreadable or malformed files raise ConfigError naming the path."""
    from .limits import clip, read_input

    p = Path(path)
    text = read_input(p, what=what)  # a regular file below the size cap, else one line
    try:
        return tomllib.loads(text.decode("utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"malformed TOML in {clip(str(p))}: {exc}") from None
    except RecursionError:
        raise ConfigError(f"malformed TOML in {clip(str(p))}: nested too deeply") from None


def read_json(path: str | Path, *, what: str) -> Any:
    """Read a JSON file (a regular file below the size cap); unreadable, malformed, deeply nested
    or out-of-range files raise a one-line ConfigError naming the path."""
    from .limits import clip, read_input

    p = Path(path)
    raw = read_input(p, what=what)
    try:
        return json.loads(raw.decode("utf-8"), parse_constant=_no_constant, parse_int=_bounded_int,
                          parse_float=_finite_float)
    except UnicodeDecodeError as exc:
        raise ConfigError(f"{what} {clip(str(p))} is not UTF-8 text: {exc}") from None
    except (json.JSONDecodeError, ValueError) as exc:
        raise ConfigError(f"malformed JSON in {clip(str(p))}: {' '.join(str(exc).split())[:200]}") from None
    except RecursionError:
        raise ConfigError(f"malformed JSON in {clip(str(p))}: nested too deeply") from None


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not JSON")


def _finite_float(text: str) -> float:
    v = float(text)
    if not math.isfinite(v):
        raise ValueError(f"{text[:40]} is beyond float64")
    return v


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > 300:  # beyond float64 anyway; also int()'s digit limit
        raise ValueError(f"an integer of {len(text)} digits")
    return int(text)


def submodules(package: ModuleType) -> list[ModuleType]:
    """Import and return the public (not ``_``-prefixed) submodules of ``package``, by name.

    The discovery seam of checks, sections and CLI commands: a new module is picked up
    without editing a central list.
    """
    mods = []
    for info in sorted(pkgutil.iter_modules(package.__path__), key=lambda i: i.name):
        if not info.name.startswith("_"):
            mods.append(importlib.import_module(f"{package.__name__}.{info.name}"))
    return mods
