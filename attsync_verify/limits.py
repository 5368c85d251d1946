"""Limits checked before any allocation: sizes, counts, memory, run time and input files.

Every bad or absurd input is refused here with one line (a :class:`~attsync_verify.errors.ConfigError`
or :class:`~attsync_verify.errors.MemoryLimitError`, exit 2 at the command line) before the work
that it would make impossible starts:

- counts (bodies, edges, samples, workers, budgets) have stated caps (:data:`CAPS`);
- a ratio of two times (``T / dt``, ``t_end / dt``) must be a representable step count
  (:func:`step_ratio`), so ``dt = 5e-324`` is refused instead of overflowing;
- a topology's size (:func:`topology_size`) is known from its name before its graph is built, and
  its memory is compared with the limit (:func:`check_network_size`);
- the memory limit is the smallest of the available memory, the address-space limit
  (``RLIMIT_AS``) and the cgroup limit (``memory.max``), and the message names the one used
  (:func:`memory_headroom`);
- a run's time is estimated from its body-steps (:func:`check_run_time`); above
  :data:`LONG_RUN_S` it is refused unless the user says ``--yes``;
- an input file is read only if it is a regular file below :data:`MAX_INPUT_BYTES`
  (:func:`read_input`).

Echoed values are cut to :data:`ECHO` characters (:func:`clip`); misspelled names get a
"did you mean" (:func:`did_you_mean`).
"""

from __future__ import annotations

import difflib
import math
import os
import re
import resource
import stat
from collections.abc import Iterable
from contextvars import ContextVar
from pathlib import Path

from .errors import ConfigError, MemoryLimitError

__all__ = ["ECHO", "CAPS", "MAX_INPUT_BYTES", "MAX_STEPS", "LONG_RUN_S", "KERNEL_RATE",
           "MEMORY_LIMIT", "ALLOW_LONG", "clip", "cut", "did_you_mean", "closest", "count", "step_ratio",
           "topology_size",
           "network_bytes", "check_network_size", "memory_headroom", "default_memory_limit", "run_seconds",
           "MEMORY_FRACTION", "MAX_MEMORY_LIMIT", "available_memory", "format_bytes", "parse_memory_size",
           "memory_limit",
           "check_run_time", "read_input"]

#: Characters of a value echoed in a message.
ECHO = 80
#: Caps of counts taken from the user (inclusive upper bounds).
CAPS: dict[str, int] = {
    "bodies": 10_000_000,
    "edges": 50_000_000,
    "graphs": 1000,          # topologies of one --graphs list (ranges expanded)
    "samples": 10_000_000,   # runs of a search
    "batch": 10_000_000,     # runs per batched simulate call (the memory estimate refuses far fewer)
    "workers": 256,          # also capped by memory (check_search_memory)
    "generations": 10_000,
    "budget": 10_000_000,    # samples per sampled check
    "jobs": 256,
    "seed": 2**63 - 1,
    "starts": 1000,
}
#: Largest step count of a ratio of times (``T / dt``, ``t_end / dt``): beyond it no run can finish.
MAX_STEPS = 10**15
#: Largest input file read (scenario, config, report.json, case); raise with ``ATTSYNC_MAX_INPUT``.
MAX_INPUT_BYTES = 64 * 1024**2
#: A run estimated to take longer than this [s] is refused unless ``--yes`` is given.
LONG_RUN_S = 600.0
#: Body-steps per second of one thread of the compiled kernel, a conservative (low) figure: measured on a
#: shared 2-core machine at 9.6e5/s (paper-sim1, n = 6, 8000 steps in 0.050 s) and 5.8e5/s (ring:2000,
#: 500 steps in 1.7 s); the estimate is therefore of the order of the real time, rather above it.
KERNEL_RATE = 5.0e5
#: Bytes per edge and per body while a network is built (Python edge tuples, the sorted list, the CSR
#: operators and the int64 arrays; measured: ring:1000000 peaks at about 230 MB above the interpreter).
EDGE_BYTES = 240
BODY_BYTES = 120

#: The ``--memory-limit`` of the command being run (bytes, a size text or None), for checks deep in the
#: call tree that have no limit argument (a topology named in a file); unset means the default.
MEMORY_LIMIT: ContextVar[int | float | str | None] = ContextVar("attsync_memory_limit", default=None)
#: ``--yes``: the user accepts a long run.
ALLOW_LONG: ContextVar[bool] = ContextVar("attsync_allow_long", default=False)


def clip(value: object, width: int = ECHO) -> str:
    """``repr(value)`` cut to ``width`` characters (``'...'`` marks the cut).

    >>> clip("x" * 200)[-12:]
    "xxxxxxxx...'"
    >>> clip(10**100)
    '10000000000000000000000000000000000000000000000000000000000000000000000000000...'
    """
    try:
        text = repr(value)
    except (ValueError, RecursionError):  # a huge int (int max str digits) or a deeply nested value
        text = f"<{type(value).__name__}>"
    if len(text) <= width:
        return text
    tail = "...'" if text.endswith("'") else "..."
    return text[: width - len(tail)] + tail


def cut(text: str, width: int = ECHO) -> str:
    """``text`` cut to ``width`` characters (``...`` marks the cut).

    >>> cut("ring:" + "9" * 100)[-6:]
    '999...'
    """
    return text if len(text) <= width else text[: width - 3] + "..."


def did_you_mean(word: object, choices: Iterable[str]) -> str:
    """``"; did you mean 'topology'?"`` for the closest of ``choices``, else ``""``.

    >>> did_you_mean("topolgy", ["topology", "edges"])
    "; did you mean 'topology'?"
    >>> did_you_mean("zzz", ["topology"])
    ''
    """
    near = closest(word, choices)
    return f"; did you mean {near!r}?" if near is not None else ""


def closest(word: object, choices: Iterable[str]) -> str | None:
    """The closest of ``choices`` to ``word`` (difflib, cutoff 0.6), or None: the one spelling suggester, which
    :func:`did_you_mean` and the messages that word their hint otherwise use.

    >>> closest("theorm1", ["theorem1"]), closest("zzz", ["topology"])
    ('theorem1', None)
    """
    if not isinstance(word, str):
        return None
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return close[0] if close else None


def count(value: object, name: str, *, lo: int = 1, cap: str | int) -> int:
    """``value`` as an int in ``lo..CAPS[cap]`` (or ``lo..cap``), else a one-line ConfigError naming ``name``.

    Booleans, floats and strings are refused.

    >>> count(4, "--workers", cap="workers")
    4
    >>> count(10**30, "--samples", cap="samples")
    Traceback (most recent call last):
    ...
    attsync_verify.errors.ConfigError: --samples must be an integer in 1..10000000, got 1000000000000000000000000000000
    """
    hi = CAPS[cap] if isinstance(cap, str) else int(cap)
    if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
        raise ConfigError(f"{name} must be an integer in {lo}..{hi}, got {clip(value)}")
    return int(value)


def step_ratio(num: float, den: float, what: str) -> float:
    """``num / den`` checked to be a finite step count of at most :data:`MAX_STEPS` (``num``, ``den`` > 0).

    >>> step_ratio(1.0, 0.01, "T/dt")
    100.0
    >>> step_ratio(1.0, 5e-324, "T/dt")
    Traceback (most recent call last):
    ...
    attsync_verify.errors.ConfigError: T/dt = inf steps: more than 1e+15, no run can finish; use a larger step
    """
    try:
        r = num / den
    except (OverflowError, ZeroDivisionError):
        r = math.inf
    if not math.isfinite(r) or r > MAX_STEPS:
        raise ConfigError(f"{what} = {r:.3g} steps: more than {MAX_STEPS:.0e}, no run can finish; use a larger step")
    return r


def topology_size(spec: str) -> tuple[int, int] | None:
    """``(n, E)`` of a named topology from its name alone (None when the name does not parse; the
    builder then says why).

    >>> topology_size("ring:50000000"), topology_size("complete:100000"), topology_size("random:8:2")
    ((50000000, 50000000), (100000, 4999950000), (8, 9))
    """
    parts = spec.strip().split(":")
    try:
        if parts[0] == "paper-tree":
            return 6, 5
        if len(parts) < 2 or len(parts[1]) > 30:
            return None
        n = int(parts[1])
        edges = {"path": n - 1, "star": n - 1, "ring": n, "complete": n * (n - 1) // 2, "wheel": 2 * (n - 1)}
        if parts[0] in edges:
            return n, edges[parts[0]]
        if parts[0] == "random" and len(parts) >= 3 and len(parts[2]) <= 30:
            return n, n - 1 + int(parts[2])
    except ValueError:
        return None
    return None


def network_bytes(n: int, edges: int) -> float:
    """Bytes needed to build a network of ``n`` bodies and ``edges`` edges (:data:`EDGE_BYTES`, :data:`BODY_BYTES`)."""
    return float(n) * BODY_BYTES + float(edges) * EDGE_BYTES


def check_network_size(n: int, edges: int, *, what: str) -> None:
    """Refuse a network above the caps or the memory limit before it is built.

    >>> check_network_size(6, 7, what="ring:6")
    >>> check_network_size(10**20, 10**20, what="ring:99...")
    Traceback (most recent call last):
    ...
    attsync_verify.errors.ConfigError: ring:99...: 1e+20 bodies, more than the supported 10000000
    """
    if n > CAPS["bodies"]:
        raise ConfigError(f"{cut(what)}: {float(n):.3g} bodies, more than the supported {CAPS['bodies']}")
    if edges > CAPS["edges"]:
        raise ConfigError(f"{cut(what)}: {float(edges):.3g} edges, more than the supported {CAPS['edges']}")
    need = network_bytes(n, edges)
    if need < 64e6:  # small: no need to read the limits
        return
    limit, how = default_memory_limit(MEMORY_LIMIT.get())
    if need > limit:
        raise MemoryLimitError(f"{cut(what)} needs about {format_bytes(need)} to build ({n} bodies, {edges} "
                               f"edges), more than {how}: use a smaller network")


#: Default limit: this fraction of the memory available when the work starts.
MEMORY_FRACTION = 0.8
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
        return default_memory_limit(None)
    if isinstance(limit, str):
        v = parse_memory_size(limit)
    else:
        if isinstance(limit, bool) or not isinstance(limit, (int, float)) or not 1 <= limit <= MAX_MEMORY_LIMIT:
            raise ConfigError(f"memory_limit must be a positive number of bytes, a size like '4G', or None, "
                              f"got {limit!r}")
        v = int(limit)
    return v, f"the limit {format_bytes(v)}"


def _read_int(path: str) -> int | None:
    try:
        with open(path, encoding="ascii") as fh:
            text = fh.read().strip()
    except (OSError, ValueError):
        return None
    if not text.isdigit():
        return None  # "max" (no limit)
    return int(text)


def _vm_size() -> int:
    try:
        with open("/proc/self/status", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("VmSize:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return 0


def memory_headroom() -> tuple[int, str]:
    """Bytes this process can still allocate, and which limit says so.

    The smallest of: ``MemAvailable`` (``/proc/meminfo``, else the physical memory), the address-space
    limit ``RLIMIT_AS`` minus the process's current virtual size, and the cgroup limit (v2
    ``memory.max`` minus ``memory.current``; v1 ``memory.limit_in_bytes`` minus usage).

    Returns
    -------
    (int, str)
        bytes, and ``"available"``, ``"RLIMIT_AS"`` or ``"cgroup memory.max"``.

    Examples
    --------
    >>> b, name = memory_headroom()
    >>> b > 0 and name in ("available", "RLIMIT_AS", "cgroup memory.max")
    True
    """
    options = [(available_memory(), "available")]
    soft, _hard = resource.getrlimit(resource.RLIMIT_AS)
    if soft not in (resource.RLIM_INFINITY, -1) and soft > 0:
        options.append((max(0, soft - _vm_size()), "RLIMIT_AS"))
    for mx, cur in (("/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory.current"),
                    ("/sys/fs/cgroup/memory/memory.limit_in_bytes", "/sys/fs/cgroup/memory/memory.usage_in_bytes")):
        lim = _read_int(mx)
        if lim is not None and lim < 2**60:
            options.append((max(0, lim - (_read_int(cur) or 0)), "cgroup memory.max"))
            break
    b, name = min(options)
    return max(1, int(b)), name


def default_memory_limit(limit: int | float | str | None = None) -> tuple[int, str]:
    """The limit in bytes and how it was set: the user's ``limit`` (bytes or a size text), else
    :data:`MEMORY_FRACTION` of :func:`memory_headroom`."""
    if limit is not None:
        return memory_limit(limit)
    b, name = memory_headroom()
    if name == "available":
        return int(MEMORY_FRACTION * b), f"{MEMORY_FRACTION:.0%} of the {format_bytes(b)} available"
    return int(MEMORY_FRACTION * b), f"{MEMORY_FRACTION:.0%} of the {format_bytes(b)} left under {name}"


def run_seconds(body_steps: float) -> float:
    """Estimated seconds of ``body_steps`` (bodies x steps, summed over runs) at :data:`KERNEL_RATE`."""
    return float(body_steps) / KERNEL_RATE


def check_run_time(body_steps: float, *, what: str, threads: int = 1, allow_long: bool | None = None) -> float:
    """Refuse (ConfigError, one line) work estimated above :data:`LONG_RUN_S` unless allowed.

    ``allow_long`` None reads :data:`ALLOW_LONG` (``--yes``). Returns the estimate in seconds.

    >>> check_run_time(6 * 8000, what="simulate paper-sim1") < 1
    True
    >>> check_run_time(6e12, what="simulate x")  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    attsync_verify.errors.ConfigError: simulate x would take about 1.4e+02 days (6e+12 body-steps at 5e+05/s), ...
    """
    sec = run_seconds(body_steps) / max(1, threads)
    allowed = ALLOW_LONG.get() if allow_long is None else allow_long
    if sec > LONG_RUN_S and not allowed:
        raise ConfigError(f"{what} would take about {_duration(sec)} ({body_steps:.3g} body-steps at "
                          f"{KERNEL_RATE:.0e}/s), more than {LONG_RUN_S / 60:g} min: give --yes to run it anyway, "
                          f"or use a larger dt, a shorter t_end or fewer bodies")
    return sec


def _duration(sec: float) -> str:
    for unit, scale in (("years", 3.156e7), ("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if sec >= scale:
            return f"{sec / scale:.2g} {unit}"
    return f"{sec:.2g} s"


def max_input_bytes() -> int:
    """:data:`MAX_INPUT_BYTES`, or the ``ATTSYNC_MAX_INPUT`` environment variable (bytes)."""
    env = os.environ.get("ATTSYNC_MAX_INPUT")
    if env and env.isdigit():
        return int(env)
    return MAX_INPUT_BYTES


def read_input(path: str | Path, *, what: str) -> bytes:
    """The bytes of an input file, read only if it is a regular file below :func:`max_input_bytes`.

    A device (``/dev/zero``), a FIFO (which could hang), a directory or a file too large is refused
    with one line naming the path, before anything is read.
    """
    p = Path(path)
    name = clip(str(p))
    try:
        fd = os.open(p, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOCTTY", 0))
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {name}: {exc.strerror}") from None
    try:
        st = os.fstat(fd)
        if stat.S_ISDIR(st.st_mode):
            raise ConfigError(f"cannot read {what} {name}: it is a directory")
        if not stat.S_ISREG(st.st_mode):
            raise ConfigError(f"{what} {name} is not a regular file (a device, FIFO or socket): refused")
        cap = max_input_bytes()
        if st.st_size > cap:
            raise ConfigError(f"{what} {name} is {st.st_size} bytes, more than the {cap} read "
                              f"(set ATTSYNC_MAX_INPUT=BYTES to raise it)")
        os.set_blocking(fd, True)
        chunks, total = [], 0
        while True:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            total += len(chunk)
            if total > cap:  # grew while we read
                raise ConfigError(f"{what} {name} is more than the {cap} bytes read")
            chunks.append(chunk)
        return b"".join(chunks)
    except OSError as exc:
        raise ConfigError(f"cannot read {what} {name}: {exc.strerror}") from None
    finally:
        os.close(fd)


#: Scalar range of every gain, delay and inertia eigenvalue of a scenario (a stated limit: the paper's
#: values are 1 to 20; far outside this range float64 and the RK4 step lose the dynamics).
VALUE_RANGE = (1e-9, 1e9)
#: Largest condition number of an inertia matrix.
MAX_INERTIA_CONDITION = 1e8
#: Largest norm of an initial rotation vector [rad] and of an initial angular velocity [rad/s].
MAX_ROTATION_VECTOR = 1e3
MAX_OMEGA = 1e6
_NUMERIC = {"bodies": {"inertia"}, "gains": {"k_v", "k_P", "P", "K_D"}, "delay": {"T"},
            "initial": {"rotation_vectors", "omega", "seed", "max_angle_deg"},
            "integration": {"dt", "t_end", "sample_dt"}, "network": {"edges"},
            "verify": {"delays", "starts", "cone_deg"}}
#: The fields of :data:`_NUMERIC` that take an integer (a bool is refused as "must be an integer").
_INTEGER = {("initial", "seed"), ("verify", "starts")}


def check_scenario_types(data: object) -> None:
    """Refuse booleans where a scenario takes numbers (``inertia = true`` is not the identity), naming the field.

    >>> check_scenario_types({"bodies": {"inertia": True}})
    Traceback (most recent call last):
    ...
    attsync_verify.errors.ConfigError: [bodies] inertia must be a number or a list of numbers, got True
    """
    if not isinstance(data, dict):
        return
    for sec, keys in _NUMERIC.items():
        table = data.get(sec)
        if not isinstance(table, dict):
            continue
        for key in keys & set(table):
            if _has_bool(table[key]):
                what = "an integer" if (sec, key) in _INTEGER else "a number or a list of numbers"
                raise ConfigError(f"[{sec}] {key} must be {what}, got {clip(table[key])}")


def _has_bool(x: object, depth: int = 0) -> bool:
    if isinstance(x, bool):
        return True
    if isinstance(x, list) and depth < 8:
        return any(_has_bool(v, depth + 1) for v in x)
    return False


def check_initial_values(R0_vectors: object | None, omega: object | None) -> None:
    """Refuse initial rotation vectors above :data:`MAX_ROTATION_VECTOR` rad and velocities above
    :data:`MAX_OMEGA` rad/s before they reach the exponential map."""
    import numpy as np

    for name, arr, cap in (("rotation_vectors", R0_vectors, MAX_ROTATION_VECTOR), ("omega", omega, MAX_OMEGA)):
        if arr is None:
            continue
        a = np.asarray(arr, dtype=float)
        with np.errstate(all="ignore"):
            big = float(np.max(np.linalg.norm(a, axis=-1))) if a.size else 0.0
        if not big <= cap:
            raise ConfigError(f"[initial] {name}: a norm of {big:.3g}, above the supported {cap:g}")
