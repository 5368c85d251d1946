"""Pre-flight memory estimates of a run, a batch and a search, checked before any allocation.

Work that would not fit is refused with one line that names its size and the remedy (a
larger ``sample_dt``, a shorter ``t_end``, a smaller batch), instead of a ``MemoryError``
half-way. The default limit is :data:`MEMORY_FRACTION` of the memory available now
(``MemAvailable`` of ``/proc/meminfo``; the physical memory where that is not readable); the
CLI flag ``--memory-limit`` and the ``memory_limit`` keyword of
:func:`~attsync_verify.sim.simulate.simulate` change it.

The estimates count the arrays the simulator allocates (float64 = 8 bytes; shapes below) and
add :data:`MARGIN`; they are upper bounds of the same order as the measured peaks
(``benchmarks/bench_scale.py`` prints both).
"""

from __future__ import annotations

import os
import re

from ..errors import ConfigError, MemoryLimitError

__all__ = ["MEMORY_FRACTION", "MARGIN", "available_memory", "memory_limit", "parse_memory_size", "format_bytes",
           "simulation_bytes", "check_memory", "REMEDY", "REMEDY_STATE", "remedy_for"]

#: Default limit: this fraction of the memory available when the work starts.
MEMORY_FRACTION = 0.8
#: Relative margin added to every estimate (temporaries, allocator slack).
MARGIN = 0.15
REMEDY = "use a larger sample_dt, a shorter t_end or a smaller batch"
#: When the delay buffers (2 T/dt + 4 half-step slots per body) dominate instead of the samples.
REMEDY_STATE = "use a larger dt (fewer steps per delay T/dt), fewer bodies or a smaller batch"
_F = 8  # bytes per float64
#: The largest memory limit accepted (1 EB): anything above is no limit and is refused as a typo.
MAX_MEMORY_LIMIT = 10**18


def available_memory() -> int:
    """Bytes of memory available to new work now.

    Returns
    -------
    int
        ``MemAvailable`` from ``/proc/meminfo``, else the physical memory (``os.sysconf``),
        else 8 GiB.

    Examples
    --------
    >>> available_memory() > 0
    True
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    except (ValueError, OSError, AttributeError):
        return 8 * 1024**3


def format_bytes(x: float) -> str:
    """``1.5 GB``-style text (powers of 1000, like ``free -h --si``).

    Parameters
    ----------
    x : float
        bytes.

    Returns
    -------
    str

    Examples
    --------
    >>> format_bytes(3.2e15), format_bytes(1536e6), format_bytes(512)
    ('3.2 PB', '1.5 GB', '512 B')
    """
    for unit, scale in (("EB", 1e18), ("PB", 1e15), ("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if abs(x) >= scale:
            return f"{x / scale:.3g} {unit}"
    return f"{int(x)} B"


_UNITS = {"": 1, "B": 1, "K": 1e3, "KB": 1e3, "M": 1e6, "MB": 1e6, "G": 1e9, "GB": 1e9, "T": 1e12, "TB": 1e12,
          "KIB": 1024, "MIB": 1024**2, "GIB": 1024**3, "TIB": 1024**4}


def parse_memory_size(text: str) -> int:
    """Bytes from ``"4G"``, ``"512MB"``, ``"2.5GiB"``, ``"1e9"`` or ``"50%"`` (of the available memory).

    Parameters
    ----------
    text : str

    Returns
    -------
    int

    Raises
    ------
    ConfigError
        for anything else, or a size that is not positive.

    Examples
    --------
    >>> parse_memory_size("4G"), parse_memory_size("512MB"), parse_memory_size("1GiB")
    (4000000000, 512000000, 1073741824)
    """
    t = str(text).strip().upper()
    m = re.fullmatch(r"([0-9]*\.?[0-9]+(?:E[+-]?[0-9]+)?)\s*(%|[KMGT]?I?B?)", t)
    if m is None or (m.group(2) not in _UNITS and m.group(2) != "%"):
        raise ConfigError(f"--memory-limit must be a size like 4G, 512M or 50%, got {text!r}")
    v = float(m.group(1))
    if m.group(2) == "%":
        if not 0 < v <= 100:
            raise ConfigError(f"--memory-limit must be a percentage in (0, 100], got {text!r}")
        from ..limits import memory_headroom

        out = v / 100.0 * memory_headroom()[0]
    else:
        out = v * _UNITS[m.group(2)]
    if not 1 <= out <= MAX_MEMORY_LIMIT:
        raise ConfigError(f"--memory-limit must be between 1 byte and {format_bytes(MAX_MEMORY_LIMIT)}, got {text!r}")
    return int(out)


def memory_limit(limit: int | float | str | None) -> tuple[int, str]:
    """The limit in bytes and how it was set.

    Parameters
    ----------
    limit : int, float, str or None
        bytes, a size text (:func:`parse_memory_size`), or None for the default
        (:data:`MEMORY_FRACTION` of :func:`available_memory`).

    Returns
    -------
    (int, str)

    Examples
    --------
    >>> memory_limit(2e9)
    (2000000000, 'the limit 2 GB')
    """
    if limit is None:  # the smallest of the available memory, RLIMIT_AS and the cgroup's memory.max
        from ..limits import default_memory_limit

        return default_memory_limit(None)
    if isinstance(limit, str):
        v = parse_memory_size(limit)
    else:
        if isinstance(limit, bool) or not isinstance(limit, (int, float)) or not 1 <= limit <= MAX_MEMORY_LIMIT:
            raise ConfigError(f"memory_limit must be a positive number of bytes, a size like '4G', or None, "
                              f"got {limit!r}")
        v = int(limit)
    return v, f"the limit {format_bytes(v)}"


def simulation_bytes(*, n: int, runs: int, samples: int, m: int, tabulated: int = 0, backend: str = "numba",
                     threads: int = 1, error_estimate: bool = False) -> dict[str, float]:
    """Estimated peak bytes of one :func:`~attsync_verify.sim.simulate.simulate` call, by part.

    Parameters
    ----------
    n : int
        bodies.
    runs : int
        runs of the batch (the product of the batch shape).
    samples : int
        samples per run (``t_end / sample_dt + 1``).
    m : int
        steps per delay (``T / dt``).
    tabulated : int
        runs whose history is tabulated (constant-velocity or a callable; rest needs no table).
    backend : "numba" or "numpy"
    threads : int
        threads of the compiled loop (one ring buffer each).
    error_estimate : bool
        the step-halving rerun (a second set of outputs, tables and buffers).

    Returns
    -------
    dict
        ``outputs`` (the sampled arrays, ``runs * samples * n * 28`` floats), ``history``,
        ``state`` (ring buffers and stage temporaries), ``inputs``, and ``total`` (with :data:`MARGIN`).

    Examples
    --------
    >>> parts = simulation_bytes(n=6, runs=1, samples=801, m=100)
    >>> round(parts["outputs"] / 1e6, 2)
    1.08
    """
    n, runs, samples, m = int(n), int(runs), int(samples), int(m)

    def one(mm: int) -> dict[str, float]:
        L = 2 * mm + 4
        if backend == "numpy":
            state = runs * n * (L * 15 + mm + 2 + 240) * _F  # ring of R, w, R w; Q; stage temporaries
        else:
            state = min(max(1, threads), max(1, runs)) * n * (L * 27 + mm + 2 + 60) * _F
        return {"outputs": float(runs * samples * n * 28 * _F),
                "history": float(tabulated * (2 * mm + 1) * n * 12 * _F), "state": float(state)}

    coarse = one(m)
    parts = dict(coarse)
    parts["inputs"] = float(3 * runs * n * 12 * _F)
    if error_estimate:
        fine = one(2 * m)
        parts["outputs"] += fine["outputs"] + 2 * runs * samples * n * 9 * _F  # + the Richardson differences
        parts["history"] = max(coarse["history"], fine["history"])
        parts["state"] = max(coarse["state"], fine["state"])
    parts["total"] = (1.0 + MARGIN) * sum(parts.values())
    return parts


def remedy_for(parts: dict[str, float]) -> str:
    """:data:`REMEDY` when the sampled outputs (or tables) dominate, :data:`REMEDY_STATE` when the delay buffers do.

    Parameters
    ----------
    parts : dict
        as returned by :func:`simulation_bytes`.

    Returns
    -------
    str

    Examples
    --------
    >>> remedy_for(simulation_bytes(n=6, runs=1, samples=10**6, m=100)) == REMEDY
    True
    """
    return REMEDY_STATE if parts.get("state", 0.0) > parts.get("outputs", 0.0) + parts.get("history", 0.0) else REMEDY


def check_memory(need: float, limit: int | float | str | None, *, what: str, size: str,
                 remedy: str = REMEDY) -> None:
    """Raise :class:`~attsync_verify.errors.MemoryLimitError` (one line) when ``need > limit``.

    Parameters
    ----------
    need : float
        estimated bytes.
    limit : see :func:`memory_limit`.
    what : str
        the work, e.g. ``"simulate ring:200000"``.
    size : str
        what makes it large, e.g. ``"1 run x 801 samples x 200000 bodies"``.
    remedy : str
        what to change.

    Examples
    --------
    >>> check_memory(1e6, 2e9, what="simulate", size="1 run")  # fits: nothing happens
    >>> check_memory(3.2e15, 2e9, what="simulate", size="1e13 samples")
    Traceback (most recent call last):
    ...
    attsync_verify.errors.MemoryLimitError: simulate needs about 3.2 PB (1e13 samples), more than the limit 2 GB:
    use a larger sample_dt, a shorter t_end or a smaller batch
    """
    lim, how = memory_limit(limit)
    if need > lim:
        raise MemoryLimitError(f"{what} needs about {format_bytes(need)} ({size}), more than {how}: {remedy}")
