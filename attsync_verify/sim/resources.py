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

from ..errors import MemoryLimitError
from ..limits import (  # the memory limits live in the base module limits (a core network checks them too)
    MEMORY_FRACTION,
    available_memory,
    format_bytes,
    memory_limit,
    parse_memory_size,
)

__all__ = ["MEMORY_FRACTION", "MARGIN", "available_memory", "memory_limit", "parse_memory_size", "format_bytes",
           "simulation_bytes", "check_memory", "REMEDY", "REMEDY_STATE", "remedy_for"]

#: Relative margin added to every estimate (temporaries, allocator slack).
MARGIN = 0.15
REMEDY = "use a larger sample_dt, a shorter t_end or a smaller batch"
#: When the delay buffers (2 T/dt + 4 half-step slots per body) dominate instead of the samples.
REMEDY_STATE = "use a larger dt (fewer steps per delay T/dt), fewer bodies or a smaller batch"
_F = 8  # bytes per float64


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
