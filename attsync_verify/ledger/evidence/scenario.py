"""Evidence built for ONE user's system: what ``attsync-verify report --scenario FILE.toml`` and
:func:`attsync_verify.verify` compute about it.

Not part of the built-in registry (:data:`~attsync_verify.ledger.evidence.MODULES`): the kinds
here need a scenario, which :func:`scenario_registry` binds. Its result is an ordinary registry
(name -> :class:`~attsync_verify.ledger.evidence.base.EvidenceKind`) that the planner takes like the
built-in one (``report.assemble.build_report(..., registry=...)``); only ``scenario_input`` closes
over the scenario, every other kind receives it as evidence. Nothing is cached in a module.

Kinds
-----
- ``scenario_input``: the :class:`ScenarioInput` (the resolved scenario, its ``[verify]`` table);
- ``scenario_conditions``: Theorem 1/2 preconditions and gain margins (:class:`Conditions`);
- ``scenario_stability``: :func:`~attsync_verify.analysis.stability_chart.stability_summary` of the
  system over the ``[verify]`` delays (the numbers of ``attsync-verify stability --config FILE``);
- ``scenario_runs``: the scenario's initial condition and K random starts, simulated with dense
  samples at the scenario's dt (batches of :data:`CHUNK` runs), with V, W, Theorem 2's assumption
  and the synchronization verdict of every run (:class:`ScenarioRuns`);
- ``scenario_certificate``: the a-priori certificates (issue 13) of the initial condition (the numbers of
  ``attsync-verify certify --config FILE``) and of every run (:class:`ScenarioCertificate`);
- ``scenario_equilibria``: on a ring, every twisted state about ``e_z`` with its spectrum (the numbers of
  ``attsync-verify stability --config FILE --equilibrium twisted:Q``) and a ball-arithmetic certificate;
  on any graph, the equilibria the unsynchronized runs settled at, polished and classified
  (:class:`ScenarioEquilibria`).

The work does not depend on the budget level (the ``[verify]`` table sets it), so quick and
default verdicts agree by construction; the budget's seed draws the random starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...analysis.certificates import certify
from ...analysis.equilibria import ring_order
from ...analysis.functional import functional_series
from ...analysis.stability_chart import DEFAULT_DELAYS, stability_summary
from ...analysis.theorem2 import DEFAULT_CRITERIA, assumption_report, pair_margins, sync_report
from ...core import so3
from ...core.metrics import edge_angles
from ...core.system import meets_theorem1, theorem1_margin
from ...errors import ConfigError
from ...sim.presets import Scenario
from ...sim.scenario import VerifySpec
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind, FrozenDict, freeze
from .certificates import CertGroup, CertificateRuns, evaluate_run
from .functional import FunctionalRuns, Group
from .scenario_equilibria import equilibrium_classes, reached_equilibria, twisted_rows

__all__ = ["ScenarioInput", "Conditions", "ScenarioStability", "ScenarioRuns", "ScenarioCertificate",
           "ScenarioEquilibria", "CHUNK", "MEMORY_LIMIT", "conditions", "draw_starts",
           "runs_space", "work_estimate", "validate_for_report", "scenario_registry", "KINDS"]

#: Runs per batched simulate call (bounds the functional's transient memory).
CHUNK = 8
#: Refuse scenario reports whose runs would hold more than this many bytes.
MEMORY_LIMIT = 4 * 1024 ** 3
#: Points kept per time series for the report's figures.
FIGURE_POINTS = 400


@dataclass(frozen=True, eq=False)
class ScenarioInput:
    """The system being verified: the resolved :class:`Scenario`, its ``[verify]`` table, and the
    file it came from (``path``/``text``, None for a scenario built in Python)."""

    scenario: Scenario
    spec: VerifySpec
    path: str | None = None
    text: str | None = None

    @property
    def delays(self) -> tuple:
        """The stability chart's delays: the ``[verify]`` ones, else the ``stability`` command's."""
        return tuple(self.spec.delays) if self.spec.delays is not None else tuple(DEFAULT_DELAYS)

    @classmethod
    def build(cls, scenario: Scenario, spec: VerifySpec | None = None, *, path: str | None = None,
              text: str | None = None) -> "ScenarioInput":
        """An input holding read-only copies of the scenario's arrays (evidence is frozen)."""
        sc = Scenario(name=scenario.name, system=scenario.system, R0=_readonly(scenario.R0),
                      w0=_readonly(scenario.w0), history=scenario.history, dt=scenario.dt, t_end=scenario.t_end,
                      sample_dt=scenario.sample_dt)
        return cls(scenario=sc, spec=spec if spec is not None else VerifySpec(), path=path, text=text)


def _readonly(a) -> np.ndarray:
    b = np.array(a, dtype=float, copy=True)
    b.flags.writeable = False
    return b


# ----------------------------------------------------------------------------- preconditions

@dataclass(frozen=True)
class Conditions:
    """Theorem 1/2 preconditions and margins of one system (plain data in ``values``).

    ``values`` keys: ``is_tree``, ``cycle_rank``, ``degrees``; ``theorem1_margin`` (per body, the
    smallest eigenvalue of ``K_D,i - T k_P |N_i| I``) and ``theorem1_rule_met``; ``K_D_min_eig`` and
    ``K_D_spd``; ``P_min_eig``; ``W_margin`` (per body, of ``K_D,i + P_i - k_P T |N_i| I``) and
    ``W_rule_met``; the smallest ``c`` meeting each rule in both scalings (``theorem1_c_degree``,
    ``theorem1_c_uniform``, ``W_c_degree``, ``W_c_uniform``); the current ``K_D``'s scale where it has
    one of the two shapes (``K_D_c_degree`` / ``K_D_c_uniform``, else None); Theorem 2's assumption at
    t = 0 (``initial_assumption_margin``, ``initial_max_pair_angle_deg``, ``initial_assumption_holds``).
    """

    values: FrozenDict


def _scale_of(K_D: np.ndarray, weights: np.ndarray) -> float | None:
    """``c`` if ``K_D,i = c w_i I`` for every body (to rounding), else None."""
    c = float(K_D[0, 0, 0] / weights[0])
    target = (c * weights)[:, None, None] * np.eye(3)
    return c if np.abs(K_D - target).max() <= 1e-12 * max(1.0, np.abs(K_D).max()) else None


def conditions(scenario: Scenario) -> Conditions:
    """Theorem 1/2 preconditions and margins of ``scenario`` (see :class:`Conditions`).

    >>> from attsync_verify.sim.presets import preset
    >>> v = conditions(preset("paper-sim2")).values
    >>> v["is_tree"], v["theorem1_rule_met"], v["W_rule_met"], round(v["W_c_degree"], 4)
    (True, True, True, 18.3333)
    """
    system = scenario.system
    net, g, T = system.network, system.gains, system.delay
    deg = net.degrees.astype(float)
    eye = np.eye(3)
    kd_min = np.linalg.eigvalsh(g.K_D)[:, 0]
    p_min = np.linalg.eigvalsh(g.P)[:, 0]
    w_margin = np.linalg.eigvalsh(g.K_D + g.P - (T * g.k_P * deg)[:, None, None] * eye)[:, 0]
    scale = g.k_P * T * max(1.0, float(deg.max()))
    t1 = theorem1_margin(system)
    M = pair_margins(scenario.R0)
    iu = np.triu_indices(system.n, k=1)
    m0 = float(M[iu].min())
    angles0 = np.degrees(edge_angles(scenario.R0, net))
    vals = {
        "n": system.n, "n_edges": net.n_edges, "is_tree": bool(net.is_tree), "cycle_rank": int(net.cycle_rank),
        "is_cycle_graph": bool(net.n_edges == net.n and np.all(net.degrees == 2)),
        "degrees": net.degrees.tolist(), "edges": net.edge_labels(), "network": net.name,
        "delay": T, "k_v": g.k_v, "k_P": g.k_P,
        "theorem1_margin": t1.tolist(), "theorem1_margin_min": float(t1.min()),
        "theorem1_worst_body": int(np.argmin(t1)) + 1, "theorem1_rule_met": meets_theorem1(system),
        "K_D_min_eig": kd_min.tolist(), "K_D_spd": bool(np.all(kd_min > 0)),
        "P_min_eig": p_min.tolist(),
        "W_margin": w_margin.tolist(), "W_margin_min": float(w_margin.min()),
        "W_worst_body": int(np.argmin(w_margin)) + 1,
        "W_rule_met": bool(np.all(w_margin >= -1e-12 * scale)),
        "theorem1_c_degree": T * g.k_P, "theorem1_c_uniform": T * g.k_P * float(deg.max()),
        "W_c_degree": max(0.0, float(np.max(T * g.k_P - p_min / deg))),
        "W_c_uniform": max(0.0, float(np.max(T * g.k_P * deg - p_min))),
        "K_D_c_degree": _scale_of(g.K_D, deg), "K_D_c_uniform": _scale_of(g.K_D, np.ones(system.n)),
        "initial_assumption_margin": m0, "initial_assumption_holds": bool(m0 > 0),
        "initial_max_pair_angle_deg": float(np.degrees(np.arccos(np.clip(m0 / 2.0, -1.0, 1.0)))),
        "initial_max_edge_angle_deg": float(angles0.max()),
        "theorem": "Theorem 1" if net.is_tree else "Theorem 2",
    }
    return Conditions(values=freeze(vals))


# ----------------------------------------------------------------------------- random starts

def draw_starts(n: int, spec: VerifySpec, seed: int) -> np.ndarray:
    """The ``spec.starts`` random initial attitudes, shape ``(K, n, 3, 3)``.

    Start ``k`` is drawn from ``numpy.random.default_rng([seed, k])`` alone, so adding starts
    never changes the earlier ones. ``haar``: independent Haar-uniform attitudes; ``cone``: a
    Haar-uniform centre times ``exp(theta u)`` per body, ``u`` uniform on the sphere and
    ``theta`` uniform in ``[0, cone_deg]``.

    >>> from attsync_verify.sim.scenario import VerifySpec
    >>> draw_starts(4, VerifySpec(starts=3), seed=0).shape
    (3, 4, 3, 3)
    """
    out = np.empty((spec.starts, n, 3, 3))
    for k in range(spec.starts):
        rng = np.random.default_rng([seed, k])
        if spec.distribution == "haar":
            out[k] = so3.random_rotations(rng, (n,))
        else:
            center = so3.random_rotations(rng)
            u = rng.standard_normal((n, 3))
            u /= np.linalg.norm(u, axis=-1, keepdims=True)
            theta = rng.uniform(0.0, math.radians(spec.cone_deg), size=(n, 1))
            out[k] = center @ so3.exp(u * theta)
    return out


def runs_space(inp: ScenarioInput, runs: "ScenarioRuns") -> str:
    """The sampled space of the scenario's runs, in words (what a sampled verdict states).

    Parameters
    ----------
    inp : ScenarioInput
    runs : ScenarioRuns

    Returns
    -------
    str

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> from attsync_verify.sim.scenario import VerifySpec
    >>> inp = ScenarioInput.build(preset("paper-sim2"), VerifySpec(starts=2))
    >>> runs_space(inp, ScenarioRuns((), None, 7, "haar", None, 0.01, 1.0, freeze({})))[:45]
    "the scenario's initial condition and 2 random"
    """
    sc, spec = inp.scenario, inp.spec
    dist = "Haar-uniform attitudes" if runs.distribution == "haar" else \
        f"attitudes within {runs.cone_deg:g} deg of a Haar-uniform centre"
    return (f"the scenario's initial condition and {spec.starts} random starts ({dist}, at rest, "
            f"{sc.history} history, seed {runs.seed}: start k from default_rng([seed, k])); dt = {sc.dt:g} s, "
            f"t_end = {sc.t_end:g} s, every sample of dt")


def _samples(scenario: Scenario) -> int:
    return int(round(scenario.t_end / scenario.dt)) + 1


def work_estimate(scenario: Scenario, spec: VerifySpec) -> int:
    """Bytes the runs of ``scenario_runs`` hold (trajectories and functional series of every run,
    plus one batch's transient arrays), estimated before any allocation."""
    n, E = scenario.system.n, scenario.system.network.n_edges
    S = _samples(scenario)
    kept = (spec.starts + 1) * S * (30 * n + 10 * E + 24) * 8
    transient = min(CHUNK, spec.starts + 1) * S * (2 * E * 70 + 60 * n) * 8
    return int(kept + transient)


def validate_for_report(scenario: Scenario, spec: VerifySpec) -> None:
    """What a scenario report needs beyond a valid scenario; raises ConfigError (one line)
    before any work: W needs at least two samples per delay, and the runs must fit in memory."""
    m = int(round(scenario.system.delay / scenario.dt))
    if m < 2:
        raise ConfigError(f"[integration] dt = {scenario.dt:g} must be at most T/2 = {scenario.system.delay / 2:g} "
                          "for the functional W (its integrals need two samples per delay)")
    need = work_estimate(scenario, spec)
    if need > MEMORY_LIMIT:
        raise ConfigError(f"the scenario report's runs need about {need / 1024 ** 3:.1f} GB ({spec.starts + 1} runs x "
                          f"{_samples(scenario)} samples of {scenario.system.n} bodies) > "
                          f"{MEMORY_LIMIT / 1024 ** 3:.0f} GB; lower [verify] starts or [integration] t_end, "
                          "or raise dt")


# ----------------------------------------------------------------------------- evidence objects

@dataclass(frozen=True)
class ScenarioStability:
    """:func:`~attsync_verify.analysis.stability_chart.stability_summary` of the system (frozen)."""

    delays: tuple
    record: FrozenDict


@dataclass(frozen=True, eq=False)
class ScenarioRuns:
    """The scenario's initial condition (run 0) and its random starts (runs 1..K).

    ``records``: one frozen dict per run (label, R0 rotation vectors, w0, simulator status,
    ``sync`` and ``assumption`` reports, ``functional`` summary, ``twisted_q`` for a settled
    equilibrium of a cycle graph whose edges all turn by ``360 q / n`` degrees, else None,
    thinned ``series`` for the figures and the attitudes ``R_final`` at ``t_end``); ``functional``: the runs as
    :class:`~attsync_verify.ledger.evidence.functional.FunctionalRuns` (what the functional checks
    read); ``seed``, ``distribution``, ``cone_deg`` describe the starts.
    """

    records: tuple
    functional: FunctionalRuns
    seed: int
    distribution: str
    cone_deg: float | None
    dt: float
    t_end: float
    criteria: FrozenDict


def _freeze_arrays(*objs) -> None:
    for obj in objs:
        for v in vars(obj).values():
            if isinstance(v, np.ndarray):
                v.flags.writeable = False


def _max_t_gt_0(x: np.ndarray) -> float | None:
    y = x[1:]
    y = y[np.isfinite(y)]
    return float(y.max()) if y.size else None


def _twisted_q(angles_deg, n: int, is_cycle: bool) -> int | None:
    """q when every edge of a cycle graph turns by 360 q / n degrees (to 1 degree), else None."""
    a = np.asarray(angles_deg, dtype=float)
    if not is_cycle or a.size == 0 or not np.all(np.isfinite(a)) or a.max() - a.min() > 1.0:
        return None
    q = int(round(a.mean() * n / 360.0))
    return q if q >= 1 and abs(a.mean() - 360.0 * q / n) <= 1.0 else None


def _thin_index(S: int) -> np.ndarray:
    step = max(1, int(math.ceil(S / FIGURE_POINTS)))
    return np.arange(0, S, step)


def _record(label: str, k: int, group: Group, b: int, traj, fs, is_cycle: bool, dense_series: bool) -> dict:
    t = traj.t
    R, w = traj.R[b], traj.w[b]
    status = traj.status[b]
    a = assumption_report(t, R)
    s = sync_report(t, R, w, group.network, criteria=DEFAULT_CRITERIA, status=status)
    finite = np.isfinite(fs.V[b])
    V, W = fs.V[b], fs.W[b]
    pos = fs.dVdt[b][1:] > 1e-9 * fs.scale[b]
    func = {"V0": float(V[0]), "W0": float(W[0]),
            "V_final": float(V[-1]) if finite[-1] else None, "W_final": float(W[-1]) if finite[-1] else None,
            "max_V_minus_V0": float(np.max((V - V[0])[finite])),
            "max_dVdt_t_gt_0": _max_t_gt_0(fs.dVdt[b]), "fraction_dVdt_positive": float(np.mean(pos)),
            "max_dWdt_t_gt_0": _max_t_gt_0(fs.dWdt[b]), "scale": float(fs.scale[b])}
    idx = _thin_index(t.size)
    ang = np.degrees(edge_angles(R[idx], group.network)).max(axis=-1)
    series = {"t": t[idx], "max_edge_angle_deg": ang}
    if dense_series:
        n = group.network.n
        iu = np.triu_indices(n, k=1)
        M = pair_margins(R[idx])[:, iu[0], iu[1]].min(axis=-1)
        series.update(min_pair_margin=M, V=V[idx], W=W[idx], dVdt=fs.dVdt[b][idx], dWdt=fs.dWdt[b][idx])
    q = _twisted_q(s["edge_angles_deg_final"], group.network.n, is_cycle) if s["settled_unsynchronized"] else None
    return {"label": label, "index": k, "R0": group.R0[b], "rotation_vectors": so3.log(group.R0[b]), "w0": group.w0[b],
            "status": status, "diverged_time": None if status == "ok" else float(traj.diverged_time[b]),
            "sync": s, "assumption": a, "functional": func, "twisted_q": q, "series": series, "R_final": R[-1]}


def compute_input_factory(inp: ScenarioInput):
    def compute_scenario_input(budget: Budget, progress) -> ScenarioInput:
        return inp

    return compute_scenario_input


def compute_conditions(budget: Budget, progress, *, scenario_input: ScenarioInput) -> Conditions:
    return conditions(scenario_input.scenario)


def compute_stability(budget: Budget, progress, *, scenario_input: ScenarioInput) -> ScenarioStability:
    rec = stability_summary(scenario_input.scenario.system, scenario_input.delays, progress=progress)
    return ScenarioStability(delays=scenario_input.delays, record=freeze(rec))


def compute_runs(budget: Budget, progress, *, scenario_input: ScenarioInput,
                 scenario_conditions: Conditions) -> ScenarioRuns:
    sc, spec = scenario_input.scenario, scenario_input.spec
    system, net = sc.system, sc.system.network
    n = system.n
    starts = draw_starts(n, spec, budget.seed)
    R0 = np.concatenate([np.asarray(sc.R0)[None], starts])
    w0 = np.concatenate([np.asarray(sc.w0)[None], np.zeros((spec.starts, n, 3))])
    labels = ["initial condition"] + [f"start {k + 1}" for k in range(spec.starts)]
    is_cycle = bool(net.n_edges == net.n and np.all(net.degrees == 2))
    groups, runs, records = [], [], []
    total = R0.shape[0]
    for lo in range(0, total, CHUNK):
        hi = min(total, lo + CHUNK)
        B = hi - lo
        group = Group(network=net, delay=system.delay, systems=(system,) * B, R0=R0[lo:hi], w0=w0[lo:hi],
                      histories=({"type": sc.history},) * B, kinds=(sc.history,) * B, dt=sc.dt, t_end=sc.t_end)
        traj = simulate(list(group.systems), group.R0, group.w0, history=list(group.history_args()), dt=sc.dt,
                        t_end=sc.t_end, sample_dt=sc.dt)
        fs = functional_series(traj, list(group.history_args()))
        _freeze_arrays(traj, fs)
        for b in range(B):
            records.append(_record(labels[lo + b], lo + b, group, b, traj, fs, is_cycle, dense_series=lo + b == 0))
        groups.append(group)
        runs.append((traj, fs))
        progress(hi / total)
    met = scenario_conditions.values["W_rule_met"]
    fr = FunctionalRuns(rule="W rule met" if met else "W rule not met", factor=1,
                        groups=tuple(groups), runs=tuple(runs))
    return ScenarioRuns(records=freeze(records), functional=fr, seed=budget.seed, distribution=spec.distribution,
                        cone_deg=spec.cone_deg if spec.distribution == "cone" else None, dt=sc.dt, t_end=sc.t_end,
                        criteria=freeze(DEFAULT_CRITERIA.as_dict()))


# ----------------------------------------------------------------------------- certificates (issue 13)

@dataclass(frozen=True, eq=False)
class ScenarioCertificate:
    """The a-priori certificates of the scenario (docs/certificates.md).

    ``record``: :meth:`~attsync_verify.analysis.certificates.Certification.as_dict` of the initial
    condition with its own history and ``w_max = max_i |w_i(0)|`` (the fields of ``attsync-verify
    certify --config FILE --json``: ``W0``, ``certificates``, ``certified``, ``reason``,
    ``largest_certified_cone_deg``, ``cone``, ``rule``, ``graph``); ``runs``: every run of
    ``scenario_runs`` as :class:`~attsync_verify.ledger.evidence.certificates.CertificateRuns` (W(0),
    each certificate's verdict, each guarantee's least margin along the run, the sync verdict), what
    :func:`~attsync_verify.ledger.checks.certificates.check_soundness` reads.
    """

    record: FrozenDict
    runs: CertificateRuns


def compute_certificate(budget: Budget, progress, *, scenario_input: ScenarioInput,
                        scenario_runs: ScenarioRuns) -> ScenarioCertificate:
    sc = scenario_input.scenario
    system = sc.system
    cert = certify(system, sc.R0, sc.w0, sc.history)
    groups, rows, lo = [], [], 0
    for gi, (g, (traj, _)) in enumerate(zip(scenario_runs.functional.groups, scenario_runs.functional.runs)):
        B = len(g.systems)
        starts = tuple("scenario" if lo + b == 0 else scenario_runs.distribution for b in range(B))
        cg = CertGroup(family="scenario", network=system.network, delay=system.delay, dt=sc.dt, t_end=sc.t_end,
                       systems=tuple(g.systems), R0=g.R0, w0=g.w0, histories=({"type": sc.history},) * B,
                       starts=starts, targets=(("none", None),) * B, paper=(False,) * B, bounds=cert.bounds)
        groups.append(cg)
        for b in range(B):
            rows.append(freeze({"group": gi, "index": lo + b, **evaluate_run(cg, b, traj, b)}))
        lo += B
        progress(lo / len(scenario_runs.records))
    return ScenarioCertificate(record=freeze(cert.as_dict()),
                               runs=CertificateRuns(groups=tuple(groups), rows=tuple(rows), paper=(0, 0),
                                                    space=runs_space(scenario_input, scenario_runs)))


# ----------------------------------------------------------------------------- equilibria (issue 14)

@dataclass(frozen=True)
class ScenarioEquilibria:
    """The scenario's unsynchronized equilibria.

    ``order``: the nodes of a cycle graph in ring order (None on any other graph); ``twisted``: on a
    cycle graph, one row per winding ``1 <= q < n/2`` (:func:`~.scenario_equilibria.twisted_rows`: the
    twisted state about ``e_z``, its spectrum and certificate); ``reached``: one row per run that settled
    unsynchronized (:func:`~.scenario_equilibria.reached_equilibria`, without the attitudes); ``classes``:
    the distinct equilibria reached (:func:`~.scenario_equilibria.equilibrium_classes`: the runs, the
    polished attitudes of the first, spectra about the first
    :data:`~.scenario_equilibria.SPECTRA_PER_CLASS`, at most :data:`~.scenario_equilibria.MAX_SPECTRA` in all).
    """

    order: tuple | None
    twisted: tuple
    reached: tuple
    classes: tuple


def compute_equilibria(budget: Budget, progress, *, scenario_input: ScenarioInput,
                       scenario_runs: ScenarioRuns) -> ScenarioEquilibria:
    system = scenario_input.scenario.system
    order = ring_order(system.network)
    rows = twisted_rows(system, progress=lambda f: progress(0.5 * f))
    reached = reached_equilibria(system, scenario_runs.records)
    classes = equilibrium_classes(system, reached, progress=lambda f: progress(0.5 + 0.5 * f))
    reached = [{k: v for k, v in r.items() if k != "R"} for r in reached]
    return ScenarioEquilibria(order=None if order is None else tuple(order), twisted=freeze(rows),
                              reached=freeze(reached), classes=freeze(classes))


#: The kinds that take the scenario as evidence (``scenario_input`` is bound by :func:`scenario_registry`).
KINDS = (
    EvidenceKind("scenario_conditions", compute_conditions, ("scenario_input",),
                 title="Theorem 1/2 preconditions and gain margins of the scenario", cost=0.01),
    EvidenceKind("scenario_stability", compute_stability, ("scenario_input",),
                 title="local stability of the scenario: roots, c_min, chart over the [verify] delays", cost=2.0),
    EvidenceKind("scenario_runs", compute_runs, ("scenario_input", "scenario_conditions"),
                 title="the scenario's initial condition and random starts, with V, W and the sync verdicts", cost=3.0),
    EvidenceKind("scenario_certificate", compute_certificate, ("scenario_input", "scenario_runs"),
                 title="a-priori certificates of the scenario's runs (W(0), thresholds, cone, guarantees)", cost=0.3),
    EvidenceKind("scenario_equilibria", compute_equilibria, ("scenario_input", "scenario_runs"),
                 title="twisted states of the ring and the equilibria the runs reached, with spectra", cost=0.5),
)


def scenario_registry(inp: ScenarioInput) -> dict[str, EvidenceKind]:
    """The registry of a scenario report: ``scenario_input`` bound to ``inp``, plus :data:`KINDS`.

    >>> from attsync_verify.sim.presets import preset
    >>> sorted(scenario_registry(ScenarioInput.build(preset("paper-sim2"))))
    ['scenario_certificate', 'scenario_conditions', 'scenario_equilibria', 'scenario_input', 'scenario_runs', 'scenario_stability']
    """
    bound = EvidenceKind("scenario_input", compute_input_factory(inp), title=f"the scenario {inp.scenario.name!r}",
                         cost=0.0)
    return {k.name: k for k in (bound, *KINDS)}
