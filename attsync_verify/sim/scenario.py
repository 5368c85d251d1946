"""Scenario files (TOML, stdlib ``tomllib``), validated; unknown keys are an error.

Precedence, applied in :func:`resolve_scenario`:
  1. built-in defaults (the paper's parameters, :data:`DEFAULTS`);
  2. the TOML file (or a preset);
  3. command-line overrides (``--dt``, ``--t-end``, ``--sample-dt``).

The optional ``[verify]`` table says what ``attsync-verify report --scenario`` does with the system
(:class:`VerifySpec`: the delays of the stability chart, the number of random starts and their
distribution); ``simulate`` and ``stability`` validate it and otherwise ignore it.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

import numpy as np

from ..core import so3
from ..core.network import Network, network_from
from ..core.system import PAPER_INERTIA, System, fastest_rate
from ..core.validation import positive_number
from ..errors import AttsyncError, ConfigError
from ..io import read_toml
from ..limits import (
    MAX_INERTIA_CONDITION,
    VALUE_RANGE,
    check_initial_values,
    check_scenario_types,
    clip,
    did_you_mean,
)
from .presets import Scenario, preset
from .simulate import HISTORIES, dt_divides

__all__ = ["load_scenario", "load_scenario_file", "scenario_from_dict", "resolve_scenario", "random_initial_attitudes",
           "DEFAULTS", "VerifySpec", "verify_spec_from_dict", "DISTRIBUTIONS", "MAX_STARTS", "LEVEL_STARTS",
           "delay_from_table"]

SCHEMA: dict[str, set[str]] = {
    "name": set(),
    "network": {"topology", "edges"},
    "bodies": {"inertia"},
    "gains": {"k_v", "k_P", "P", "K_D"},
    "delay": {"T", "links", "directed"},
    "initial": {"rotation_vectors", "seed", "max_angle_deg", "omega", "history"},
    "integration": {"dt", "t_end", "sample_dt", "allow_long"},
    "verify": {"delays", "starts", "distribution", "cone_deg", "target_decay", "delay_margin"},
}

#: How ``[verify]`` random starts are drawn: independent Haar-uniform attitudes, or attitudes
#: within ``cone_deg`` of a random common centre (axis uniform, angle uniform in [0, cone_deg]).
DISTRIBUTIONS = ("haar", "cone")
MAX_STARTS = 1000
#: ``[verify] starts`` when the table does not set it, by budget level (``report --scenario F --quick`` /
#: ``--thorough``, ``verify(level=...)``); a ``starts`` in the table wins at every level
LEVEL_STARTS = {"quick": 8, "default": 16, "thorough": 64}
MAX_CHART_DELAYS = 24
MAX_CHART_DELAY = 20.0  # s; the collocation order is validated up to T = 16 s (thorough tests)
MIN_CHART_DELAY = 1e-3  # s; below 1 ms the chart's collocation is ill-conditioned (``--delays`` has the same floor)
MAX_TARGET_DECAY = 100.0  # 1/s; a 40 ms settling time to 2 %


@dataclass(frozen=True)
class VerifySpec:
    """The ``[verify]`` table of a scenario file: what ``report --scenario`` computes.

    Parameters
    ----------
    delays : tuple of float or None
        Delays [s] of the stability chart (None: the ``stability`` command's default delays).
    starts : int
        Number K of random initial conditions (at rest, with the scenario's history), besides the
        scenario's own initial condition.
    distribution : str
        ``"haar"`` or ``"cone"`` (see :data:`DISTRIBUTIONS`).
    cone_deg : float
        Half-angle [deg] of the cone for ``distribution = "cone"``.
    target_decay : float or None
        A decay rate [1/s] the user wants of synchronization (the spectral abscissa at most ``-target_decay``):
        "what to change" gives the smallest K_D scale reaching it at the scenario's delay.
    delay_margin : float or None
        A delay [s] up to which the user wants synchronization locally stable: "what to change" gives the
        smallest K_D scale whose delay margin T* is at least this.
    starts_given : bool
        Whether ``starts`` was chosen (a table without ``starts`` gives False: :meth:`at_level` then takes
        :data:`LEVEL_STARTS`; a spec built in Python keeps its ``starts``); not compared.

    Examples
    --------
    >>> verify_spec_from_dict({"starts": 8, "distribution": "cone", "cone_deg": 40})
    VerifySpec(delays=None, starts=8, distribution='cone', cone_deg=40.0, target_decay=None, delay_margin=None)
    >>> verify_spec_from_dict({}).at_level("thorough").starts
    64
    >>> verify_spec_from_dict({"starts": 3}).at_level("thorough").starts
    3
    """

    delays: tuple[float, ...] | None = None
    starts: int = 16
    distribution: str = "haar"
    cone_deg: float = 60.0
    target_decay: float | None = None
    delay_margin: float | None = None
    starts_given: bool = field(default=True, repr=False, compare=False)

    def at_level(self, level: str) -> VerifySpec:
        """This spec at budget ``level``: ``starts`` from :data:`LEVEL_STARTS` unless the table set it
        (idempotent; an unknown level leaves it as it is)."""
        if self.starts_given or level not in LEVEL_STARTS:
            return self
        return replace(self, starts=LEVEL_STARTS[level])

    def as_dict(self) -> dict:
        return {"delays": None if self.delays is None else list(self.delays), "starts": self.starts,
                "distribution": self.distribution, "cone_deg": self.cone_deg, "target_decay": self.target_decay,
                "delay_margin": self.delay_margin}


def verify_spec_from_dict(table: dict | None) -> VerifySpec:
    """Validate a ``[verify]`` table (unknown keys are an error) into a :class:`VerifySpec`."""
    table = {} if table is None else table
    if not isinstance(table, dict):
        raise ConfigError(f"[verify] must be a table, got {table!r}")
    for k in table:
        if k not in SCHEMA["verify"]:
            raise ConfigError(f"unknown key {k!r} in [verify]; known: {', '.join(sorted(SCHEMA['verify']))}")
    kw: dict[str, Any] = {}
    if "delays" in table:
        kw["delays"] = _chart_delays(table["delays"])
    if "starts" in table:
        k = table["starts"]
        if isinstance(k, bool) or not isinstance(k, int) or not 0 <= k <= MAX_STARTS:
            raise ConfigError(f"[verify] starts must be an integer in 0..{MAX_STARTS}, got {k!r}")
        kw["starts"] = k
    kw["starts_given"] = "starts" in table
    dist = table.get("distribution", "haar")
    if dist not in DISTRIBUTIONS:
        raise ConfigError(f"[verify] distribution must be one of {', '.join(DISTRIBUTIONS)}, got {dist!r}")
    kw["distribution"] = dist
    if "cone_deg" in table:
        if dist != "cone":
            raise ConfigError(f"[verify] cone_deg applies only to distribution = \"cone\", not {dist!r}")
        c = _number("verify", "cone_deg", table["cone_deg"])
        if not 0 < c <= 180:
            raise ConfigError(f"[verify] cone_deg must be in (0, 180], got {table['cone_deg']!r}")
        kw["cone_deg"] = c
    if "target_decay" in table:
        a = _number("verify", "target_decay", table["target_decay"])
        if not 0 < a <= MAX_TARGET_DECAY:
            raise ConfigError(f"[verify] target_decay [1/s] must be in (0, {MAX_TARGET_DECAY:g}], "
                              f"got {table['target_decay']!r}")
        kw["target_decay"] = a
    if "delay_margin" in table:
        d = _number("verify", "delay_margin", table["delay_margin"])
        if not 0 < d <= MAX_CHART_DELAY:
            raise ConfigError(f"[verify] delay_margin [s] must be in (0, {MAX_CHART_DELAY:g}] (the delays the "
                              f"analysis is validated for), got {table['delay_margin']!r}")
        kw["delay_margin"] = d
    return VerifySpec(**kw)


def _chart_delays(value) -> tuple[float, ...]:
    if not isinstance(value, list) or not value:
        raise ConfigError(f"[verify] delays must be a non-empty list of numbers (seconds), got {value!r}")
    out = []
    for v in value:
        d = positive_number(v, "[verify] delays")
        if d < MIN_CHART_DELAY:
            raise ConfigError(f"[verify] delays: every delay must be at least {MIN_CHART_DELAY:g} s, got {clip(v)}")
        if d > MAX_CHART_DELAY:
            raise ConfigError(f"[verify] delays: {clip(v)} s is beyond the supported range (0, {MAX_CHART_DELAY:g}] s")
        out.append(d)
    if len(set(out)) != len(out):
        raise ConfigError(f"[verify] delays: duplicate delay in {value!r}")
    if len(out) > MAX_CHART_DELAYS:
        raise ConfigError(f"[verify] delays: at most {MAX_CHART_DELAYS} delays, got {len(out)}")
    return tuple(sorted(out))

DEFAULTS: dict[str, dict[str, Any]] = {
    "bodies": {"inertia": PAPER_INERTIA.tolist()},
    "gains": {"k_v": 5.0, "k_P": 20.0, "P": 5.0, "K_D": "theorem1"},
    "delay": {"T": 1.0},
    "initial": {"seed": 0, "max_angle_deg": 120.0, "history": "rest"},
    "integration": {"dt": 0.01, "t_end": 80.0, "sample_dt": 0.1, "allow_long": False},
}


def random_initial_attitudes(n: int, *, seed: int, max_angle_deg: float) -> np.ndarray:
    """n rotations with Haar-uniform axes and angles uniform on ``[0, max_angle_deg]``."""
    rng = np.random.default_rng(seed)
    axes = rng.standard_normal((n, 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    angles = np.deg2rad(rng.uniform(0.0, max_angle_deg, size=n))
    return so3.exp(axes * angles[:, None])


def load_scenario(path: str | Path, *, overrides: dict | None = None) -> Scenario:
    """Read and validate a scenario TOML file (see README for its sections)."""
    data = read_toml(path)
    return scenario_from_dict(data, name=Path(path).stem, overrides=overrides)


def load_scenario_file(path: str | Path) -> tuple[Scenario, VerifySpec]:
    """Read and validate a scenario TOML file and its optional ``[verify]`` table (one read)."""
    data = read_toml(path)
    return scenario_from_dict(data, name=Path(path).stem), verify_spec_from_dict(data.get("verify"))


def _number(section: str, key: str, value) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ConfigError(f"[{section}] {key} must be a number, got {value!r}")
    v = float(value)
    if not np.isfinite(v):
        raise ConfigError(f"[{section}] {key} must be finite, got {value!r}")
    return v


def _delay_value(where: str, value) -> float:
    """One constant delay [s] > 0; a string, table or list (a delay that varies) is refused by name."""
    if isinstance(value, (str, dict, list)):
        raise ConfigError(f"{where} must be a constant number of seconds, got {value!r}: time-varying delays are not "
                          "supported")
    return positive_number(value, where)


def delay_from_table(table: dict, network: Network, dt: float) -> float | np.ndarray:
    """The ``[delay]`` table as ``System.build``'s ``delay``: ``T`` alone, or an (n, n) array of ``T_ij``.

    ``T`` is the delay of every link not listed; ``links = [[i, j, T_ij], ...]`` sets both directions of
    the edge i-j; ``directed = [[i, j, T_ij], ...]`` sets one direction (body i receives body j's data
    ``T_ij`` late) and takes precedence over ``links``. Labels are 1-based. Every delay is constant,
    positive and divided by ``dt``.

    Raises
    ------
    ConfigError
        one line naming the entry: not an edge, a duplicate, a non-positive or non-constant delay,
        a delay that ``dt`` does not divide.

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> delay_from_table({"T": 1.0, "links": [[1, 2, 0.5]], "directed": [[3, 2, 2.0]]}, named_topology("path:3"),
    ...                  0.5).tolist()
    [[0.0, 0.5, 0.0], [0.5, 0.0, 1.0], [0.0, 2.0, 0.0]]
    """
    T = _delay_value("[delay] T", table["T"])
    _delay_divides(T, dt, "[delay] T")
    if "links" not in table and "directed" not in table:
        return T
    n = network.n
    D = np.zeros((n, n))
    D[network.src, network.dst] = T
    for key, directed in (("links", False), ("directed", True)):
        entries = table.get(key, [])
        if not isinstance(entries, list):
            raise ConfigError(f"[delay] {key} must be a list of [i, j, T] entries, got {entries!r}")
        seen: dict[tuple[int, int], object] = {}
        for entry in entries:
            where = f"[delay] {key} entry {entry!r}"
            if not (isinstance(entry, list) and len(entry) == 3 and all(isinstance(x, int) and not isinstance(x, bool)
                                                                         for x in entry[:2])):
                raise ConfigError(f"{where}: expected [i, j, T] with body labels i, j (1..{n}) and a delay T in s")
            i, j = entry[0] - 1, entry[1] - 1
            if not (0 <= i < n and 0 <= j < n) or j not in network.neighbours(i):
                raise ConfigError(f"{where}: {entry[0]}-{entry[1]} is not an edge of the network")
            t = _delay_value(where, entry[2])
            _delay_divides(t, dt, where)
            pair = (i, j) if directed else (min(i, j), max(i, j))
            if pair in seen:
                raise ConfigError(f"{where}: {'conflicts with' if seen[pair] != entry[2] else 'repeats'} the earlier "
                                  f"entry for {pair[0] + 1}-{pair[1] + 1}")
            seen[pair] = entry[2]
            D[i, j] = t
            if not directed:
                D[j, i] = t
    return D


def _delay_divides(delay: float, dt: float, where: str) -> None:
    try:
        dt_divides(delay, dt)
    except ConfigError as exc:
        raise ConfigError(f"{where}: {exc}") from None


def _check_keys(data: dict) -> None:
    if not isinstance(data, dict):
        raise ConfigError("a scenario must be a table")
    for key, val in data.items():
        if key not in SCHEMA:
            raise ConfigError(f"unknown section or key {clip(key)}{did_you_mean(key, SCHEMA)}; known: "
                              f"{', '.join(SCHEMA)}")
        if key == "name":
            if not isinstance(val, str):
                raise ConfigError(f"name must be a string, got {val!r}")
            continue
        if not isinstance(val, dict):
            raise ConfigError(f"[{key}] must be a table, got {val!r}")
        for k in val:
            if k not in SCHEMA[key]:
                hint = " (delays are constant: time-varying delays are not supported)" if key == "delay" else ""
                raise ConfigError(f"unknown key {clip(k)} in [{key}]{did_you_mean(k, SCHEMA[key])}; known: "
                                  f"{', '.join(sorted(SCHEMA[key]))}{hint}")


def scenario_from_dict(data: dict, *, name: str = "config", overrides: dict | None = None) -> Scenario:
    """Build a :class:`Scenario` from the TOML table ``data`` (validated)."""
    _check_keys(data)
    check_scenario_types(data)  # limits: no bool where a number goes
    verify_spec_from_dict(data.get("verify"))  # validated here too: a bad [verify] is a bad file
    if "network" not in data:
        raise ConfigError("[network] is required (topology = \"ring:5\" or edges = [[1, 2], ...])")
    sec = {k: {**DEFAULTS.get(k, {}), **data.get(k, {})} for k in SCHEMA if k not in ("name", "verify")}
    net_sec = sec["network"]
    if ("topology" in net_sec) == ("edges" in net_sec):
        raise ConfigError("[network] needs exactly one of `topology` and `edges`")
    try:
        if "topology" in net_sec:
            if not isinstance(net_sec["topology"], str):
                raise ConfigError(f"[network] topology must be a string, got {net_sec['topology']!r}")
            network = network_from(net_sec["topology"])
        else:
            network = network_from(net_sec["edges"])
    except AttsyncError as exc:
        raise type(exc)(f"[network] {exc}") from None
    n = network.n
    g = sec["gains"]
    integ = {**sec["integration"], **(overrides or {})}
    dt = positive_number(integ["dt"], "[integration] dt")
    delay = delay_from_table(sec["delay"], network, dt)
    if isinstance(g["K_D"], str) and g["K_D"] != "theorem1":
        raise ConfigError(f"[gains] K_D must be a number, matrix, list or \"theorem1\", got {clip(g['K_D'])}"
                          f"{did_you_mean(g['K_D'], ['theorem1'])}")
    try:
        with np.errstate(all="raise"):  # an overflow is a bad input, never a raw numpy warning
            system = System.build(network, inertia=sec["bodies"]["inertia"],
                                  k_v=positive_number(g["k_v"], "[gains] k_v"),
                                  k_P=positive_number(g["k_P"], "[gains] k_P"), P=g["P"], K_D=g["K_D"], delay=delay)
    except AttsyncError as exc:
        raise type(exc)(f"[gains]/[bodies] {exc}") from None
    except FloatingPointError:
        raise ConfigError("[gains]/[bodies]: the gains, inertia or delay overflow float64") from None
    check_system_values(system)  # limits: gains, inertia and stiffness in the supported range
    ini = sec["initial"]
    if "rotation_vectors" in data.get("initial", {}):
        if "seed" in data["initial"] or "max_angle_deg" in data["initial"]:
            raise ConfigError("[initial] give either rotation_vectors or seed/max_angle_deg, not both")
        rv = np.asarray(ini["rotation_vectors"], dtype=float) if _is_numeric_list(ini["rotation_vectors"]) else None
        if rv is None or rv.shape != (n, 3) or not np.all(np.isfinite(rv)):
            raise ConfigError(f"[initial] rotation_vectors must be {n} finite [x, y, z] triples (radians), "
                              f"got {ini['rotation_vectors']!r}")
        check_initial_values(rv, None)
        R0 = so3.exp(rv)
    else:
        seed = ini["seed"]
        if isinstance(seed, bool) or not isinstance(seed, int) or not 0 <= seed <= 2**63 - 1:
            raise ConfigError(f"[initial] seed must be a non-negative integer, got {seed!r}")
        max_angle = _number("initial", "max_angle_deg", ini["max_angle_deg"]) + 0.0  # -0.0 is 0
        if not 0 <= max_angle <= 180:
            raise ConfigError(f"[initial] max_angle_deg must be in [0, 180], got {max_angle!r}")
        R0 = random_initial_attitudes(n, seed=seed, max_angle_deg=max_angle)
    if "omega" in ini:
        om = np.asarray(ini["omega"], dtype=float) if _is_numeric_list(ini["omega"]) else None
        if om is None or om.shape != (n, 3) or not np.all(np.isfinite(om)):
            raise ConfigError(f"[initial] omega must be {n} finite [x, y, z] triples (rad/s), got {ini['omega']!r}")
        check_initial_values(None, om)
        w0 = om
    else:
        w0 = np.zeros((n, 3))
    history = ini["history"]
    if history not in HISTORIES:
        raise ConfigError(f"[initial] history must be one of {', '.join(HISTORIES)}, got {history!r}")
    t_end = positive_number(integ["t_end"], "[integration] t_end")
    sample_dt = positive_number(integ["sample_dt"], "[integration] sample_dt")
    allow_long = integ["allow_long"]
    if not isinstance(allow_long, bool):  # the file's --yes: only true or false, never a truthy 1 or "no"
        raise ConfigError(f"[integration] allow_long must be true or false, got {clip(allow_long)}")
    return Scenario(name=data.get("name", name), system=system, R0=R0, w0=w0, history=history, dt=dt,
                    t_end=t_end, sample_dt=sample_dt, allow_long=allow_long)


def _is_numeric_list(x) -> bool:
    try:
        a = np.asarray(x, dtype=float)
    except (TypeError, ValueError):
        return False
    return a.dtype == np.float64


def resolve_scenario(*, preset_name: str | None, config: str | None, overrides: dict | None = None) -> Scenario:
    """One scenario from exactly one of a preset name and a config file, plus overrides."""
    if config is not None and preset_name is None:
        return load_scenario(config, overrides=overrides)
    if preset_name is None or config is not None:  # neither, or both
        raise ConfigError("give exactly one of --preset and --config")
    sc = preset(preset_name)
    if overrides:
        vals = {"dt": sc.dt, "t_end": sc.t_end, "sample_dt": sc.sample_dt, **overrides}
        for k in ("dt", "t_end", "sample_dt"):
            positive_number(vals[k], f"[integration] {k}")
        dt_divides(sc.system.delay, vals["dt"])
        sc = Scenario(name=sc.name, system=sc.system, R0=sc.R0, w0=sc.w0, history=sc.history, dt=float(vals["dt"]),
                      t_end=float(vals["t_end"]), sample_dt=float(vals["sample_dt"]))
    return sc


def check_system_values(system: object, *, where: str = "[gains]/[bodies]") -> None:
    """Refuse gains, delay and inertia outside :data:`VALUE_RANGE`, an inertia whose condition number is
    above :data:`MAX_INERTIA_CONDITION`, and a stiffness rate that is not finite (one line each)."""
    import numpy as np

    lo, hi = VALUE_RANGE
    g = system.gains  # type: ignore[attr-defined]
    scalars = {"k_v": g.k_v, "k_P": g.k_P, "T": system.delay}  # type: ignore[attr-defined]
    for name, v in scalars.items():
        if not lo <= v <= hi:
            raise ConfigError(f"{where} {name} = {v:.3g} is outside the supported range [{lo:g}, {hi:g}]")
    with np.errstate(all="ignore"):
        for name, mats, zero_ok in (("P", g.P, False), ("K_D", g.K_D, True), ("inertia", system.inertia, False)):  # type: ignore[attr-defined]
            lam = np.linalg.eigvalsh(mats)
            top, bottom = float(lam[:, -1].max()), float(lam[:, 0].min())
            if top > hi or (not zero_ok and bottom < lo) or (zero_ok and 0 < top < lo):
                raise ConfigError(f"{where} {name}: eigenvalues from {bottom:.3g} to {top:.3g}, outside the supported "
                                  f"range [{lo:g}, {hi:g}]")
        lam = np.linalg.eigvalsh(system.inertia)  # type: ignore[attr-defined]
        cond = float((lam[:, -1] / lam[:, 0]).max())
        if not cond <= MAX_INERTIA_CONDITION:
            raise ConfigError(f"{where} inertia: condition number {cond:.3g}, above the supported "
                              f"{MAX_INERTIA_CONDITION:g}")
        rate = fastest_rate(system)  # type: ignore[arg-type]
    if not np.isfinite(rate):
        raise ConfigError(f"{where}: the gains make the stiffness rate {rate} (not finite)")
