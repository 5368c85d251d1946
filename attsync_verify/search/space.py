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

import inspect
import time
from dataclasses import asdict, dataclass, field

import numpy as np

from ..core import so3
from ..errors import ConfigError, GraphError, IntegrationError
from ..core.network import Network, named_topology
from ..sim.simulate import dt_divides, simulate
from ..core.system import PAPER_INERTIA, System, fastest_rate, meets_theorem1
from ..analysis.theorem2 import SyncCriteria, analyse_arrays, residual24

__all__ = ["INIT_KINDS", "SearchConfig", "parse_graphs", "family_of", "sample_spec", "plan_batches",
           "run_batch", "build_payload", "classify", "build_system", "make_case", "summarize",
           "format_summary", "run_search", "RESULTS_FILE", "CASE_KIND", "optimize_search", "OBJECTIVES"]

#: Initial-attitude kinds and their sampling weights.
INIT_KINDS = {"haar": 0.2, "cone": 0.25, "cone-perturbed": 0.1, "twisted": 0.05, "twisted-perturbed": 0.4}
RULE_FACTORS = (1.0, 1.5, 3.0)
BELOW_RULE_FACTORS = (0.0, 0.5)
PAPER_GAINS = {"k_v": 5.0, "k_P": 20.0, "P": 5.0}


def parse_graphs(text: str) -> tuple[str, ...]:
    """Expand ``ring:5-8,wheel:6,random:8:2`` into ``ring:5, ..., ring:8, wheel:6, random:8:2``.

    A range ``a-b`` is allowed in the node-count field. Every name is validated by
    :func:`~attsync_verify.core.network.named_topology`.
    """
    if not isinstance(text, str) or not text.strip():
        raise ConfigError(f"--graphs must be a comma-separated list of topologies, got {text!r}")
    out: list[str] = []
    for token in (s.strip() for s in text.split(",")):
        if not token:
            raise ConfigError(f"--graphs {text!r} has an empty entry")
        parts = token.split(":")
        if len(parts) >= 2 and "-" in parts[1]:
            lo, _, hi = parts[1].partition("-")
            try:
                a, b = int(lo), int(hi)
            except ValueError:
                raise GraphError(f"topology {token!r}: range {parts[1]!r} must be a-b with integers") from None
            if a > b:
                raise GraphError(f"topology {token!r}: range {parts[1]!r} is empty")
            names = [":".join([parts[0], str(m)] + parts[2:]) for m in range(a, b + 1)]
        else:
            names = [token]
        for name in names:
            named_topology(name)  # validate
            if name not in out:
                out.append(name)
    return tuple(out)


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
            v = getattr(self, name)
            if not isinstance(v, (int, float)) or not np.isfinite(v) or v <= 0:
                raise ConfigError(f"{name} must be a positive finite number, got {v!r}")
        if not self.delays:
            raise ConfigError("delays must not be empty")
        for d in self.delays:
            if not isinstance(d, (int, float)) or not np.isfinite(d) or d <= 0:
                raise ConfigError(f"every delay must be a positive finite number, got {d!r}")
            dt_divides(float(d), self.dt)
            dt_divides(float(d), self.dt / 2)
        ratio = self.sample_dt / self.dt
        if abs(ratio - round(ratio)) > 1e-9 * max(1.0, ratio) or round(ratio) < 1:
            raise ConfigError(f"sample_dt={self.sample_dt!r} must be a multiple of dt={self.dt!r}")
        for horizon in (self.t_end, self.t_end * self.confirm_factor):
            r = horizon / self.sample_dt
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

    def as_dict(self) -> dict:
        d = asdict(self)
        d["graphs"], d["delays"], d["inits"] = list(self.graphs), [float(x) for x in self.delays], list(self.inits)
        d["rule_factors"] = [float(x) for x in self.rule_factors]
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "SearchConfig":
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


def sample_spec(config: SearchConfig, k: int) -> dict:
    """Sample ``k`` of the search: its parameters (plain JSON) and its ``R0``, ``w0`` arrays.

    Depends on ``(config, k)`` only: the generator is ``default_rng([config.seed, k])``.
    """
    rng = np.random.default_rng([config.seed, k])
    graph = config.graphs[k % len(config.graphs)]
    net = named_topology(graph)
    n = net.n
    delay = float(config.delays[int(rng.integers(len(config.delays)))])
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


def plan_batches(config: SearchConfig, indices=None) -> list[list[int]]:
    """The fixed batches: sample indices sharing (graph, delay), in index order, cut into
    ``batch_size`` pieces. Independent of which samples are done (resume recomputes whole batches)."""
    groups: dict[tuple[str, float], list[int]] = {}
    for k in range(config.samples):
        rng = np.random.default_rng([config.seed, k])
        graph = config.graphs[k % len(config.graphs)]
        delay = float(config.delays[int(rng.integers(len(config.delays)))])
        groups.setdefault((graph, delay), []).append(k)
    batches = [g[i:i + config.batch_size] for g in groups.values() for i in range(0, len(g), config.batch_size)]
    batches.sort(key=lambda b: b[0])
    if indices is not None:
        want = set(indices)
        batches = [b for b in batches if want.intersection(b)]
    return batches


def build_system(graph: str, delay: float, factor: float) -> System:
    """The paper's gains with ``K_D,i = factor * T k_P |N_i| I`` on ``graph``."""
    net = named_topology(graph)
    g = PAPER_GAINS
    KD = factor * delay * g["k_P"] * net.degrees.astype(float)[:, None, None] * np.eye(3)
    return System.build(net, inertia=PAPER_INERTIA, k_v=g["k_v"], k_P=g["k_P"], P=g["P"], K_D=KD, delay=delay)


#: RK4's stability interval on the negative real axis is about 2.78; the step keeps ``dt * rho`` below this.
STIFFNESS_LIMIT = 2.0


stiffness = fastest_rate  # the bound lives in system.py; simulate warns with the same one


def batch_dt(config: SearchConfig, specs: list[dict]) -> float:
    """The batch's step: ``config.dt`` halved until ``dt * rho <= STIFFNESS_LIMIT`` for the stiffest
    run of the batch (large ``K_D`` on high-degree nodes is stiff; an unstable explicit step
    would be reported as a divergence of the loop). Depends on the batch's samples only."""
    rho = max(stiffness(build_system(s["graph"], s["delay"], s["K_D_factor"])) for s in specs)
    dt = config.dt
    while dt * rho > STIFFNESS_LIMIT:
        dt /= 2.0
    return dt


def build_payload(config: SearchConfig, batch: list[int]) -> dict:
    """Everything a worker needs to run one batch (plain data and arrays; picklable)."""
    specs = [sample_spec(config, k) for k in batch]
    return {"config": config.as_dict(), "specs": specs, "dt": batch_dt(config, specs)}


def classify(meets_rule: bool, analysis: dict, confirm: dict | None, started_at_equilibrium: bool = False) -> dict:
    """Four-cell classification and the counterexample decision of one run (module docstring).

    ``attracting_equilibrium``: a confirmed equilibrium reached from a state that was not one
    (an exact twisted state at rest is an equilibrium from t = 0, stable or not)."""
    held = bool(analysis["assumption"]["held_throughout"])
    sync = bool(analysis["sync"]["synchronized"])
    candidate = meets_rule and held and not sync
    confirmed_eq = bool(confirm is not None and confirm["settled_unsynchronized"])
    counter = bool(candidate and confirmed_eq and confirm["assumption_held_throughout"])
    return {"cell": f"{'held' if held else 'failed'}/{'sync' if sync else 'no-sync'}",
            "assumption_held_throughout": held, "synchronized": sync, "non_synchronizing": not sync,
            "candidate_counterexample": candidate, "confirmed_equilibrium": confirmed_eq,
            "started_at_equilibrium": bool(started_at_equilibrium),
            "attracting_equilibrium": bool(confirmed_eq and not started_at_equilibrium), "counterexample": counter}


def _simulate_specs(specs, systems, dt, t_end, sample_dt, backend="auto"):
    R0 = np.stack([s["R0"] for s in specs])
    w0 = np.stack([s["w0"] for s in specs])
    kw = {} if backend == "auto" or "backend" not in inspect.signature(simulate).parameters else {"backend": backend}
    return simulate(list(systems), R0, w0, history=[s["history"] for s in specs], dt=dt, t_end=t_end,
                    sample_dt=sample_dt, **kw)


def _check_finite(traj) -> None:
    """A run the simulator calls ``ok`` must be finite at every sample (else the batch is an error)."""
    for b, st in enumerate(traj.status):
        if st == "ok" and not (np.all(np.isfinite(traj.R[b])) and np.all(np.isfinite(traj.w[b]))):
            raise IntegrationError(f"run {b} of the batch has status ok but non-finite samples")


def _brief(analysis: dict) -> dict:
    a, s = analysis["assumption"], analysis["sync"]
    return {"assumption": {k: a[k] for k in ("min_margin", "worst_pair", "worst_time", "worst_angle_deg",
                                            "held_throughout", "first_failure_time", "last_failure_time",
                                            "failure_duration", "margin_final", "holds")},
            "sync": {k: s[k] for k in ("state", "synchronized", "settled_unsynchronized", "max_edge_angle_deg",
                                       "max_omega", "residual24", "edge_angles_deg_final", "final_time")}}


def run_batch(payload: dict) -> dict:
    """Run one batch: ONE batched simulate call for all its samples, then one batched
    confirmation call (``dt/2``, ``confirm_factor * t_end``) for the runs that need it.

    Returns ``{"results": [result dict per sample, in batch order], "seconds": float}``.
    A batch that fails as a whole returns every sample with ``status = "error"`` and the message.
    """
    t0 = time.perf_counter()
    cfg = SearchConfig.from_dict(payload["config"])
    specs = payload["specs"]
    dt = float(payload["dt"])
    crit = cfg.criteria
    try:
        systems = [build_system(s["graph"], s["delay"], s["K_D_factor"]) for s in specs]
        traj = _simulate_specs(specs, systems, dt, cfg.t_end, cfg.sample_dt, cfg.backend)
        _check_finite(traj)
        analyses = [analyse_arrays(traj.t, traj.R[b], traj.w[b], systems[b].network, status=traj.status[b],
                                   criteria=crit) for b in range(len(specs))]
        rules = [meets_theorem1(s) for s in systems]
        need = [b for b, a in enumerate(analyses) if not a["sync"]["synchronized"]
                and (cfg.confirm == "non-sync" or (rules[b] and a["assumption"]["held_throughout"]))]
        confirms: dict[int, dict] = {}
        if need:
            ct = _simulate_specs([specs[b] for b in need], [systems[b] for b in need], dt / 2,
                                 cfg.t_end * cfg.confirm_factor, cfg.sample_dt, cfg.backend)
            _check_finite(ct)
            for j, b in enumerate(need):
                ca = analyse_arrays(ct.t, ct.R[j], ct.w[j], systems[b].network, status=ct.status[j], criteria=crit)
                k_end = int(round(cfg.t_end / cfg.sample_dt))
                same = analyse_arrays(ct.t[:k_end + 1], ct.R[j, :k_end + 1], ct.w[j, :k_end + 1],
                                      systems[b].network, status=ct.status[j], criteria=crit)
                confirms[b] = {"dt": dt / 2, "t_end": cfg.t_end * cfg.confirm_factor,
                               "state": ca["sync"]["state"], "synchronized": ca["sync"]["synchronized"],
                               "settled_unsynchronized": ca["sync"]["settled_unsynchronized"],
                               "assumption_held_throughout": ca["assumption"]["held_throughout"],
                               "max_edge_angle_deg": ca["sync"]["max_edge_angle_deg"],
                               "residual24": ca["sync"]["residual24"], "max_omega": ca["sync"]["max_omega"],
                               "edge_angles_deg_final": ca["sync"]["edge_angles_deg_final"],
                               "state_at_t_end_half_step": same["sync"]["state"],
                               "agrees_at_t_end": same["sync"]["state"] == analyses[b]["sync"]["state"]}
        R0 = np.stack([s["R0"] for s in specs])
        at_eq = (residual24(R0, systems[0].network) < crit.eps_residual) & \
            (np.abs(np.stack([s["w0"] for s in specs])).max(axis=(1, 2)) < crit.eps_omega)
        results = []
        for b, s in enumerate(specs):
            res = {k: v for k, v in s.items() if k not in ("R0", "w0")}
            res.update(seed=cfg.seed, dt=dt, meets_rule=bool(rules[b]), status=traj.status[b],
                       diverged_time=None if not np.isfinite(traj.diverged_time[b]) else float(traj.diverged_time[b]),
                       **_brief(analyses[b]), confirm=confirms.get(b),
                       classification=classify(rules[b], analyses[b], confirms.get(b), bool(at_eq[b])))
            results.append(res)
    except Exception as exc:  # noqa: BLE001  a failed batch is recorded, the sweep goes on
        results = [{**{k: v for k, v in s.items() if k not in ("R0", "w0")}, "seed": cfg.seed, "status": "error",
                    "message": f"{type(exc).__name__}: {exc}"} for s in specs]
    return {"results": results, "seconds": time.perf_counter() - t0}


# --------------------------------------------------------------------------------------
# The driver: batches -> executor -> results.jsonl (one flushed line per run), cases, summary
# --------------------------------------------------------------------------------------

RESULTS_FILE = "results.jsonl"
CONFIG_FILE = "search.json"
CASES_DIR = "cases"
CASE_KIND = "search-case"
#: Fields of a results line that depend on timing (everything else is a function of the config).
TIMING_FIELDS = ("timing",)


def make_case(config: SearchConfig, spec: dict, result: dict) -> dict:
    """A replayable JSON case (``attsync-verify replay FILE``) for one run of the search."""
    from .. import __version__

    system = build_system(spec["graph"], spec["delay"], spec["K_D_factor"])
    cls = result["classification"]
    return {
        "kind": CASE_KIND, "schema_version": 1, "version": __version__,
        "label": "counterexample" if cls["counterexample"] else "non-synchronizing",
        "index": spec["index"], "seed": config.seed, "graph": spec["graph"], "family": spec["family"],
        "system": system.describe(), "K_D_factor": spec["K_D_factor"], "meets_rule": result["meets_rule"],
        "init": spec["init"], "history": spec["history"], "dt": result["dt"], "t_end": config.t_end,
        "sample_dt": config.sample_dt, "confirm_factor": config.confirm_factor, "criteria": config.criteria.as_dict(),
        "R0": spec["R0"], "w0": spec["w0"], "rotation_vectors": so3.log(spec["R0"]),
        "expected": {"classification": cls, "assumption": result["assumption"], "sync": result["sync"],
                     "confirm": result["confirm"]},
    }


def summarize(results: list) -> dict:
    """Counts per family (rows ``family`` for rule gains, ``family (below rule)`` for the control group).

    ``equilibria``: settled unsynchronized at t_end, reached from a state that was not an
    equilibrium; ``started_at_eq``: runs that began at an equilibrium at rest (exact twisted
    states: they stay there whether or not the equilibrium is stable)."""
    rows: dict[str, dict] = {}
    for r in sorted(results, key=lambda r: r["index"]):
        key = r["family"] if r.get("gain_group") == "rule" else f"{r['family']} (below rule)"
        row = rows.setdefault(key, {"runs": 0, "synchronized": 0, "held_throughout": 0, "held/sync": 0,
                                    "held/no-sync": 0, "failed/sync": 0, "failed/no-sync": 0, "non_synchronizing": 0,
                                    "unsettled": 0, "equilibria": 0, "started_at_eq": 0, "confirmed_equilibria": 0,
                                    "diverged": 0, "errors": 0,
                                    "counterexamples": 0, "graphs": []})
        row["runs"] += 1
        if r["graph"] not in row["graphs"]:
            row["graphs"].append(r["graph"])
        if r.get("status") == "error":
            row["errors"] += 1
            continue
        c = r["classification"]
        row["synchronized"] += c["synchronized"]
        row["held_throughout"] += c["assumption_held_throughout"]
        row[c["cell"]] += 1
        row["non_synchronizing"] += c["non_synchronizing"]
        row["equilibria"] += bool(r["sync"]["settled_unsynchronized"]) and not c.get("started_at_equilibrium", False)
        row["started_at_eq"] += bool(c.get("started_at_equilibrium", False))
        row["unsettled"] += r["sync"]["state"] == "unsettled"
        row["confirmed_equilibria"] += c["confirmed_equilibrium"]
        row["diverged"] += r["status"] == "diverged"
        row["counterexamples"] += c["counterexample"]
    return rows


SUMMARY_COLUMNS = ("runs", "synchronized", "held_throughout", "held/sync", "held/no-sync", "failed/sync",
                   "failed/no-sync", "non_synchronizing", "equilibria", "started_at_eq", "unsettled", "diverged",
                   "counterexamples")


def format_summary(summary: dict) -> str:
    """The per-family table as text (columns :data:`SUMMARY_COLUMNS`)."""
    wid = [max(len(c), 4) + 2 for c in SUMMARY_COLUMNS]
    fw = max([len("family")] + [len(f) for f in summary]) + 1
    head = f"{'family':<{fw}}" + "".join(f"{c:>{w}}" for c, w in zip(SUMMARY_COLUMNS, wid))
    lines = [head, "-" * len(head)]
    for fam, row in summary.items():
        lines.append(f"{fam:<{fw}}" + "".join(f"{row[c]:>{w}d}" for c, w in zip(SUMMARY_COLUMNS, wid)))
    return "\n".join(lines)


def run_search(config: SearchConfig, out_dir=None, **kw):
    """Run (or resume) a search; see :func:`attsync_verify.search.executors.run_search` (the driver)."""
    from .executors import run_search as _run

    return _run(config, out_dir, **kw)


# --------------------------------------------------------------------------------------
# Strategy 2: an optimizer (scipy's differential evolution) driving an objective
# --------------------------------------------------------------------------------------

OBJECTIVES = ("sync", "margin")


def _cone_attitudes(x: np.ndarray, n: int, alpha: float) -> np.ndarray:
    """Decision vector ``x`` in [-1, 1]^(3n) -> attitudes ``exp(alpha * v_i)`` with ``|v_i| <= 1``."""
    v = x.reshape(n, 3)
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    return so3.exp(alpha * v / np.maximum(norm, 1.0))


def optimize_search(config: SearchConfig, graph: str, *, objective: str = "sync", generations: int = 4,
                    population: int = 32, alpha_deg: float = 44.0, w_max: float = 0.5, evaluate=None,
                    on_result=None, first_index: int = 0) -> dict:
    """Differential evolution over initial attitudes in a cone of half-angle ``alpha_deg``.

    With ``alpha_deg < 45`` every pairwise angle is below 90 degrees at t = 0, so the
    assumption holds initially; initial velocities ``w_i(0)`` in ``[-w_max, w_max]^3`` are
    decision variables too (rest history). Rule gains (``K_D,i = T k_P |N_i| I``, the first
    delay of the config). Each generation is ONE batch (one batched simulate
    call through ``evaluate``, by default :func:`run_batch` in-process).

    Objectives (minimised): ``"sync"``: ``-`` the final window's largest edge angle [deg], plus
    1000 when the assumption failed at some sample (drives toward a run that keeps the
    assumption and does not synchronize: a Theorem 2 counterexample); ``"margin"``: the
    smallest ``lambda_min(R_l^T R_i + R_i^T R_l)`` along the run (drives toward a run whose
    assumption holds at t = 0 and fails later).

    Returns ``{"best": result line, "fun", "nfev", "generations", "results": [lines]}``.
    """
    from scipy.optimize import differential_evolution

    if objective not in OBJECTIVES:
        raise ConfigError(f"objective must be one of {OBJECTIVES}, got {objective!r}")
    if not (0 < alpha_deg < 180):
        raise ConfigError(f"alpha_deg must be in (0, 180), got {alpha_deg!r}")
    if not (w_max >= 0 and np.isfinite(w_max)):
        raise ConfigError(f"w_max must be a non-negative number, got {w_max!r}")
    net = named_topology(graph)
    n, alpha, delay = net.n, float(np.radians(alpha_deg)), float(config.delays[0])
    evaluate = evaluate or run_batch
    results: list[dict] = []

    def func(X: np.ndarray) -> np.ndarray:  # X: (dims, S), scipy's vectorized layout
        specs = []
        for s in range(X.shape[1]):
            k = first_index + len(results) + s
            specs.append({"index": k, "graph": graph, "family": family_of(graph), "delay": delay,
                          "init": {"kind": "optimized-cone", "alpha_deg": float(alpha_deg), "objective": objective,
                                   "generation": len(results) // max(1, X.shape[1]), "x": X[:, s].tolist()},
                          "w_scale": float(w_max), "history": "rest", "K_D_factor": 1.0, "gain_group": "rule",
                          "R0": _cone_attitudes(X[:3 * n, s], n, alpha),
                          "w0": w_max * X[3 * n:, s].reshape(n, 3) if w_max > 0 else np.zeros((n, 3))})
        out = evaluate({"config": config.as_dict(), "specs": specs, "dt": batch_dt(config, specs)})["results"]
        vals = []
        for r in out:
            r["strategy"] = f"optimize:{objective}"
            results.append(r)
            if on_result is not None:
                on_result(r)
            if r.get("status") != "ok":
                vals.append(1e3)
            elif objective == "sync":
                vals.append(-r["sync"]["max_edge_angle_deg"] + 1e3 * (not r["assumption"]["held_throughout"]))
            else:
                vals.append(r["assumption"]["min_margin"])
        return np.asarray(vals, dtype=float)

    dims = 6 * n if w_max > 0 else 3 * n
    popsize = max(1, int(round(population / dims)))
    res = differential_evolution(func, [(-1.0, 1.0)] * dims, maxiter=generations, popsize=popsize,
                                 seed=np.random.default_rng([config.seed, 7919]), polish=False, vectorized=True,
                                 updating="deferred", init="latinhypercube", tol=0.0)
    key = (lambda r: r["sync"]["max_edge_angle_deg"] if r.get("status") == "ok" and
           r["assumption"]["held_throughout"] else -1.0) if objective == "sync" else \
        (lambda r: -r["assumption"]["min_margin"] if r.get("status") == "ok" else -9.0)
    best = max(results, key=key)
    return {"best": best, "fun": float(res.fun), "nfev": len(results), "generations": int(res.nit),
            "results": results}
