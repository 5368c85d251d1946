"""Counterexample search for Theorem 2 on cyclic graphs (and trees as a control group).

Search space (one *sample* = one simulated run), drawn for sample ``k`` from
``numpy.random.default_rng([seed, k])`` alone, so results never depend on the executor, the
number of workers or the order in which batches finish:

- graph: the ``k mod G``-th of the configured graphs (``ring:n``, ``wheel:n``, ``complete:n``,
  ``random:n:c``; trees ``path:n``, ``star:n``, ``paper-tree``, ``random:n:0`` are the control);
- initial attitudes: ``haar`` (independent Haar), ``cone`` (all within ``alpha`` of a random
  centre; alpha < 45 deg makes the assumption hold at t = 0), ``twisted`` (body at position
  ``p_k`` rotated by ``2 pi q p_k`` about a common axis: ring equilibria of consensus on SO(3)),
  and ``twisted-perturbed`` / ``cone-perturbed`` (each body times a random rotation of angle
  up to ``sigma``);
- initial velocities (zero, or Gaussian with a random scale) and history (``rest`` or
  ``constant-velocity``); the delay from ``delays``;
- gains: the paper's ``k_v = 5, k_P = 20, P_i = 5 I`` with ``K_D,i = f T k_P |N_i| I``,
  ``f`` in ``rule_factors`` (default {1, 1.5, 3}: meets Theorem 1's rule) or, with probability ``below_rule_fraction``,
  ``f`` in {0, 0.5} (a labelled control group below the rule).

Samples sharing (graph, delay) are cut, in index order, into fixed batches of
``batch_size``; each batch is ONE batched :func:`~attsync_verify.sim.simulate.simulate` call
(plus one batched confirmation call at ``dt/2`` over ``confirm_factor * t_end`` for the
runs that did not synchronize). Every run is classified into four cells (assumption held
throughout or not) x (synchronized or not). A *counterexample to Theorem 2* is a run whose
gains meet the rule, whose assumption held at every sample, that did not synchronize, and
whose confirmation run (longer horizon, half step) is a settled unsynchronized equilibrium
in which the assumption still held throughout. :func:`run_search` (the driver lives in
:mod:`attsync_verify.search.executors`) runs batches on an executor, streams results to
``results.jsonl`` (one flushed line per run), resumes from that file, and writes replayable
``cases/*.json``.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import networkx as nx
import numpy as np

from ..analysis.theorem2 import SyncCriteria
from ..core import so3
from ..core.network import Network, named_topology, network_from
from ..core.system import PAPER_K_P, RK4_STABILITY_LIMIT, System, fastest_rate, paper_system
from ..core.validation import positive_number
from ..errors import ConfigError, GraphError
from ..sim.simulate import dt_divides

__all__ = ["INIT_KINDS", "RULE_FACTORS", "BELOW_RULE_FACTORS", "SearchConfig", "parse_graphs", "family_of",
           "sample_spec", "sample_group", "plan_batches", "build_system", "batch_dt", "build_payload", "STEP_SAFETY",
           "search_bytes", "check_search_memory", "RESULT_BYTES", "random_tree"]

INIT_KINDS = {"haar": 0.2, "cone": 0.25, "cone-perturbed": 0.1, "twisted": 0.05, "twisted-perturbed": 0.4}
RULE_FACTORS = (1.0, 1.5, 3.0)
BELOW_RULE_FACTORS = (0.0, 0.5)


def parse_graphs(text: str) -> tuple[str, ...]:
    """Expand ``ring:5-8,wheel:6,random:8:2`` into ``ring:5, ..., ring:8, wheel:6, random:8:2``.

    A range ``a-b`` is allowed in the node-count field. Every name is validated by
    :func:`~attsync_verify.core.network.named_topology`.
    """
    from ..limits import CAPS, clip

    if not isinstance(text, str) or not text.strip():
        raise ConfigError(f"--graphs must be a comma-separated list of topologies, got {text!r}")
    out: list[str] = []
    for token in (s.strip() for s in text.split(",")):
        if not token:
            raise ConfigError(f"--graphs {clip(text)} has an empty entry")
        parts = token.split(":")
        if len(parts) >= 2 and "-" in parts[1]:
            lo, _, hi = parts[1].partition("-")
            try:
                a, b = int(lo), int(hi)
            except ValueError:
                raise GraphError(f"topology {token!r}: range {parts[1]!r} must be a-b with integers") from None
            if a > b:
                raise GraphError(f"topology {token!r}: range {parts[1]!r} is empty")
            if b - a + 1 + len(out) > CAPS["graphs"]:
                raise ConfigError(f"--graphs: {clip(token)} expands to {b - a + 1} topologies, more than the "
                                  f"supported {CAPS['graphs']} per search")
            names = [":".join([parts[0], str(m)] + parts[2:]) for m in range(a, b + 1)]
        else:
            names = [token]
        for name in names:
            named_topology(name)  # validate
            if name not in out:
                out.append(name)
    return tuple(out)


def random_tree(rng: np.random.Generator, n: int) -> Network:
    """A uniformly random labelled tree on ``n >= 3`` nodes: ``n - 2`` labels drawn uniformly from
    ``0..n-1`` make a Pruefer sequence, decoded by :func:`networkx.from_prufer_sequence`. The Pruefer
    correspondence is a bijection between sequences and labelled trees (Cayley: ``n^(n-2)`` of them),
    so every labelled tree on ``n`` nodes is equally likely. Named ``pruefer:<n>:<sequence>`` (1-based labels)."""
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 3:
        raise ConfigError(f"random_tree needs n >= 3 nodes, got {n!r}")
    seq = [int(x) for x in rng.integers(0, n, size=int(n) - 2)]
    tree = nx.from_prufer_sequence(seq)
    name = f"pruefer:{n}:{'-'.join(str(x + 1) for x in seq)}"
    net = network_from(sorted((min(a, b), max(a, b)) for a, b in tree.edges()), n=int(n), one_based=False)
    return replace(net, name=name)


def family_of(graph: str) -> str:
    """``tree`` for any tree, else the topology's kind (``ring``, ``wheel``, ``complete``, ``random``)."""
    net = named_topology(graph)
    return "tree" if net.is_tree else graph.split(":")[0]


@dataclass(frozen=True)
class SearchConfig:
    """Everything that determines a search's results (the executor does not).

    ``confirm`` is ``"non-sync"`` (confirm every unsynchronized run) or ``"candidates"`` (only
    candidate counterexamples: rule gains, assumption held throughout, not synchronized).
    """

    graphs: tuple[str, ...]
    samples: int
    seed: int = 0
    t_end: float = 200.0
    dt: float = 0.05
    sample_dt: float = 0.25
    delays: tuple[float, ...] = (0.5, 1.0, 2.0)
    inits: tuple[str, ...] = tuple(INIT_KINDS)
    below_rule_fraction: float = 0.15
    rule_factors: tuple[float, ...] = RULE_FACTORS
    batch_size: int = 32
    confirm: str = "non-sync"
    confirm_factor: float = 1.5
    criteria: SyncCriteria = field(default_factory=SyncCriteria)
    backend: str = "auto"

    def __post_init__(self) -> None:
        if self.backend not in ("auto", "numpy", "numba"):
            raise ConfigError(f"backend must be auto, numpy or numba, got {self.backend!r}")
        if not self.graphs:
            raise ConfigError("a search needs at least one graph")
        for g in self.graphs:
            named_topology(g)
        if not isinstance(self.samples, int) or self.samples < 1:
            raise ConfigError(f"samples must be a positive integer, got {self.samples!r}")
        if not isinstance(self.seed, int) or self.seed < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {self.seed!r}")
        for name in ("t_end", "dt", "sample_dt", "confirm_factor"):
            positive_number(getattr(self, name), name)
        if not self.delays:
            raise ConfigError("delays must not be empty")
        for d in self.delays:
            positive_number(d, "every delay")
            dt_divides(float(d), self.dt)
            dt_divides(float(d), self.dt / 2)
        from ..limits import step_ratio

        ratio = step_ratio(self.sample_dt, self.dt, "sample_dt/dt")
        step_ratio(self.t_end * self.confirm_factor, self.dt / 2, "t_end/dt (with the confirmation at dt/2)")
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio) or round(ratio) < 1:
            raise ConfigError(f"sample_dt={self.sample_dt!r} must be a multiple of dt={self.dt!r}")
        for horizon in (self.t_end, self.t_end * self.confirm_factor):
            r = step_ratio(horizon, self.sample_dt, "t_end/sample_dt")
            if abs(r - round(r)) > 1e-9 * max(1.0, r):
                raise ConfigError(f"t_end={horizon!r} must be a multiple of sample_dt={self.sample_dt!r} "
                                  f"(confirm_factor={self.confirm_factor!r} applies too)")
        if self.criteria.window > self.t_end:
            raise ConfigError(f"the final window ({self.criteria.window} s) is longer than t_end={self.t_end}")
        unknown = [k for k in self.inits if k not in INIT_KINDS]
        if unknown or not self.inits:
            raise ConfigError(f"inits must be a non-empty subset of {tuple(INIT_KINDS)}, got {self.inits!r}")
        if not self.rule_factors or any(not isinstance(f, (int, float)) or not f >= 1.0 for f in self.rule_factors):
            raise ConfigError(f"rule_factors must be numbers >= 1 (K_D = f x Theorem 1's rule), "
                              f"got {self.rule_factors!r}")
        if not (0.0 <= self.below_rule_fraction <= 1.0):
            raise ConfigError(f"below_rule_fraction must be in [0, 1], got {self.below_rule_fraction!r}")
        if not isinstance(self.batch_size, int) or self.batch_size < 1:
            raise ConfigError(f"batch_size must be a positive integer, got {self.batch_size!r}")
        if self.confirm not in ("non-sync", "candidates"):
            raise ConfigError(f"confirm must be 'non-sync' or 'candidates', got {self.confirm!r}")

    def as_dict(self) -> dict[str, Any]:
        d = asdict(self)
        d["graphs"], d["delays"], d["inits"] = list(self.graphs), [float(x) for x in self.delays], list(self.inits)
        d["rule_factors"] = [float(x) for x in self.rule_factors]
        return d

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> SearchConfig:
        d = dict(d)
        d["criteria"] = SyncCriteria(**d.get("criteria", {}))
        for k in ("graphs", "delays", "inits", "rule_factors"):
            if k in d:
                d[k] = tuple(d[k])
        return cls(**d)


def _positions(net: Network, graph: str) -> np.ndarray:
    """Fractional positions ``p_k`` of the twisted state: around the rim for a wheel (hub 0)."""
    if graph.startswith("wheel:"):
        m = net.n - 1
        return np.concatenate([[0.0], np.arange(m) / m])
    return np.arange(net.n) / net.n


def _unit(rng: np.random.Generator, shape: tuple[int, ...]) -> np.ndarray:
    v = rng.normal(size=shape + (3,))
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _ball(rng: np.random.Generator, n: int, radius: float) -> np.ndarray:
    """``n`` rotation vectors with angle uniform in [0, radius] and uniform axes."""
    return _unit(rng, (n,)) * rng.uniform(0.0, radius, size=(n, 1))


def _sample_stream(config: SearchConfig, k: int) -> tuple[np.random.Generator, str, float]:
    """The one place where sample ``k``'s graph and delay are drawn (its batch group): the
    generator ``default_rng([config.seed, k])`` after that first draw, the graph and the delay.
    :func:`sample_spec` continues the same generator, :func:`sample_group` stops here, so the
    two can never disagree about which batch a sample belongs to."""
    rng = np.random.default_rng([config.seed, k])
    graph = config.graphs[k % len(config.graphs)]
    delay = float(config.delays[int(rng.integers(len(config.delays)))])
    return rng, graph, delay


def sample_group(config: SearchConfig, k: int) -> tuple[str, float]:
    """``(graph, delay)`` of sample ``k``: the key by which :func:`plan_batches` groups samples.

    Parameters
    ----------
    config : SearchConfig
    k : int
        the sample index.

    Returns
    -------
    (str, float)

    Examples
    --------
    >>> cfg = SearchConfig(graphs=("ring:5", "paper-tree"), samples=4)
    >>> sample_group(cfg, 1)[0]
    'paper-tree'
    >>> sample_group(cfg, 3) == (sample_spec(cfg, 3)["graph"], sample_spec(cfg, 3)["delay"])
    True
    """
    _, graph, delay = _sample_stream(config, k)
    return graph, delay


def sample_spec(config: SearchConfig, k: int) -> dict[str, Any]:
    """Sample ``k`` of the search: its parameters (plain JSON) and its ``R0``, ``w0`` arrays.

    Depends on ``(config, k)`` only: the generator is ``default_rng([config.seed, k])``, first
    drawn by :func:`sample_group`'s stream (graph and delay), then for everything else.
    """
    rng, graph, delay = _sample_stream(config, k)
    net = named_topology(graph)
    n = net.n
    kinds = list(config.inits)
    wts = np.array([INIT_KINDS[x] for x in kinds])
    kind = kinds[int(rng.choice(len(kinds), p=wts / wts.sum()))]
    center = so3.random_rotations(rng)
    init: dict = {"kind": kind}
    if kind == "haar":
        R0 = so3.random_rotations(rng, (n,))
    elif kind.startswith("cone"):
        alpha = float(rng.uniform(np.radians(10.0), np.radians(85.0)))
        init["alpha_deg"] = float(np.degrees(alpha))
        R0 = center @ so3.exp(_ball(rng, n, alpha))
    else:
        q_max = max(1, (n - 1) // 4)
        q = int(rng.integers(1, q_max + 1))
        axis = _unit(rng, ())
        init.update(q=q, axis=axis.tolist())
        R0 = center @ so3.exp(np.outer(2.0 * np.pi * q * _positions(net, graph), axis))
    if kind.endswith("-perturbed"):
        sigma = float(rng.uniform(0.02, 0.6))
        init["sigma"] = sigma
        R0 = R0 @ so3.exp(_ball(rng, n, sigma))
    w_scale = 0.0 if rng.random() < 0.5 else float(rng.uniform(0.0, 0.5))
    w0 = w_scale * rng.normal(size=(n, 3))
    history = "rest" if rng.random() < 0.5 else "constant-velocity"
    below = bool(rng.random() < config.below_rule_fraction)
    factors = BELOW_RULE_FACTORS if below else config.rule_factors
    factor = float(factors[int(rng.integers(len(factors)))])
    return {
        "index": k, "graph": graph, "family": family_of(graph), "delay": delay, "init": init,
        "w_scale": w_scale, "history": history, "K_D_factor": factor, "gain_group": "below-rule" if below else "rule",
        "R0": R0, "w0": w0,
    }


def plan_batches(config: SearchConfig, indices: Iterable[int] | None = None) -> list[list[int]]:
    """The fixed batches: sample indices sharing (graph, delay), in index order, cut into
    ``batch_size`` pieces. Independent of which samples are done (resume recomputes whole batches)."""
    groups: dict[tuple[str, float], list[int]] = {}
    for k in range(config.samples):
        groups.setdefault(sample_group(config, k), []).append(k)
    batches = [g[i:i + config.batch_size] for g in groups.values() for i in range(0, len(g), config.batch_size)]
    batches.sort(key=lambda b: b[0])
    if indices is not None:
        want = set(indices)
        batches = [b for b in batches if want.intersection(b)]
    return batches


def build_system(graph: str, delay: float, factor: float) -> System:
    """The paper's gains with ``K_D,i = factor * T k_P |N_i| I`` on ``graph``."""
    net = named_topology(graph)
    KD = factor * delay * PAPER_K_P * net.degrees.astype(float)[:, None, None] * np.eye(3)
    return paper_system(net, K_D=KD, delay=delay)


#: The search's safety margin below RK4's stability limit (one limit, in core/system.py): a
#: batch keeps ``dt * fastest_rate <= STEP_SAFETY * RK4_STABILITY_LIMIT``, i.e. ``<= 2.0`` (the
#: factor is written so that the product is exactly 2.0, the threshold the search always used).
STEP_SAFETY = 2.0 / RK4_STABILITY_LIMIT


def batch_dt(config: SearchConfig, specs: list[dict]) -> float:
    """The batch's step: ``config.dt`` halved until ``dt * rho <= STEP_SAFETY * RK4_STABILITY_LIMIT``
    (``rho`` = :func:`~attsync_verify.core.system.fastest_rate`) for the stiffest run of the
    batch (large ``K_D`` on high-degree nodes is stiff; an unstable explicit step would be
    reported as a divergence of the loop). Depends on the batch's samples only."""
    rho = max(fastest_rate(build_system(s["graph"], s["delay"], s["K_D_factor"])) for s in specs)
    limit = STEP_SAFETY * RK4_STABILITY_LIMIT
    dt = config.dt
    while dt * rho > limit:
        dt /= 2.0
    return dt


#: Bytes a finished run's result line takes in the driver (nested dicts; measured ~4.7 kB).
RESULT_BYTES = 6000


def search_bytes(config: SearchConfig, *, workers: int = 1, window: int | None = None) -> dict[str, float]:
    """Estimated peak bytes of a search, by part, from its configuration alone (nothing is drawn).

    A batch (on each busy worker) holds its simulated batch (``batch_size`` runs of
    ``t_end / sample_dt + 1`` samples, one step halving allowed for stiff gains) and the
    confirmation batch at ``dt/2`` over ``confirm_factor * t_end``
    (:func:`~attsync_verify.sim.resources.simulation_bytes`); the driver holds the payloads in
    flight and one result line per run (:data:`RESULT_BYTES`).

    Parameters
    ----------
    config : SearchConfig
    workers : int
        processes running batches at once.
    window : int, optional
        batches in flight (default ``2 * workers``, as :func:`~attsync_verify.search.executors.run_search`).

    Returns
    -------
    dict
        ``batch`` (one batch), ``batch_outputs`` (its sampled arrays), ``batch_state``,
        ``driver``, ``workers`` (:data:`WORKER_BYTES` per busy worker), ``total``.

    Examples
    --------
    >>> cfg = SearchConfig(graphs=("ring:6",), samples=64)
    >>> search_bytes(cfg)["total"] < 2e9
    True
    """
    from ..sim.resources import MARGIN, simulation_bytes

    n = max(named_topology(g).n for g in config.graphs)
    B = min(config.batch_size, config.samples)
    n_batches = -(-config.samples // B)
    m = 2 * int(round(max(config.delays) / config.dt))  # one halving of dt for stiff gains
    S1 = int(round(config.t_end / config.sample_dt)) + 1
    S2 = int(round(config.confirm_factor * config.t_end / config.sample_dt)) + 1
    main = simulation_bytes(n=n, runs=B, samples=S1, m=m, tabulated=B)
    confirm = simulation_bytes(n=n, runs=B, samples=S2, m=2 * m, tabulated=B)
    payload = 3.0 * B * n * 12 * 8
    batch = main["total"] + confirm["total"] + payload
    busy = min(workers, n_batches)
    in_flight = min(n_batches, window if window is not None else 2 * workers)
    driver = (1.0 + MARGIN) * (config.samples * RESULT_BYTES + in_flight * payload)
    return {"batch": batch, "batch_outputs": main["outputs"] + confirm["outputs"], "batch_state": main["state"]
            + confirm["state"], "driver": driver, "workers": busy * WORKER_BYTES,
            "total": busy * (batch + WORKER_BYTES) + driver}


#: Resident bytes of one worker process before its first batch (the interpreter, numpy, scipy and the
#: compiled kernel; the issue measured about 185 MB each).
WORKER_BYTES = 185e6


def check_search_memory(config: SearchConfig, *, workers: int = 1,
                        memory_limit: int | float | str | None = None) -> float:
    """Refuse a search whose estimate (:func:`search_bytes`) is over the limit: one-line
    :class:`~attsync_verify.errors.MemoryLimitError` naming the batch size and the remedy.

    Parameters
    ----------
    config : SearchConfig
    workers : int
    memory_limit : bytes, a size like "4G" or "50%", or None (80% of the available memory)

    Returns
    -------
    float
        the estimate in bytes.

    Examples
    --------
    >>> check_search_memory(SearchConfig(graphs=("ring:6",), samples=64)) > 0
    True
    """
    from ..sim.resources import REMEDY, check_memory, format_bytes

    parts = search_bytes(config, workers=workers)
    n = max(named_topology(g).n for g in config.graphs)
    B = min(config.batch_size, config.samples)
    S = int(round(config.t_end / config.sample_dt)) + 1
    size = (f"batches of {B} runs x {S} samples x {n} bodies: {format_bytes(parts['batch'])} each on "
            f"{min(workers, -(-config.samples // B))} worker(s) of {format_bytes(WORKER_BYTES)}; "
            f"{config.samples} result lines: "
            f"{format_bytes(parts['driver'])}")
    remedy = REMEDY if parts["driver"] < parts["batch"] else "use fewer samples per search (and --resume to extend it)"
    check_memory(parts["total"], memory_limit, what="search", size=size, remedy=remedy)
    return parts["total"]


def build_payload(config: SearchConfig, batch: list[int]) -> dict[str, Any]:
    """Everything a worker needs to run one batch (plain data and arrays; picklable)."""
    specs = [sample_spec(config, k) for k in batch]
    return {"config": config.as_dict(), "specs": specs, "dt": batch_dt(config, specs)}


