"""Evidence for the certificate claims: seeded runs started near (and beyond) every certificate's
threshold, simulated in batches (one ``simulate`` call per group of runs sharing a network and a
delay), each with W(0), every certificate's verdict, each guarantee's margin along the run and the
synchronization verdict.

Sampled space (:data:`SPACE`), per group: a graph family (the paper's tree with the paper's gains and
bodies on half its runs, random trees n 3-7, rings n 3-8, random connected graphs n 4-7 with 1-2
independent cycles, dense graphs complete:4/5 and wheel:5/6), a delay (0.5 or 1 s; 1 s for the paper's
tree), random gains meeting the W rule strictly (``K_D,i = T k_P |N_i| I`` plus a random PSD part, or
``K_D,i`` below Theorem 1's rule with ``P_i`` making up the difference), random SPD inertias; per run
one start kind:

* ``random``: a random shape (rotation vectors around a random common rotation, velocities) with one of
  the histories rest (w = 0), rest with w(0) != 0, constant velocity, axis profile, scaled (angles,
  velocities and history together) so that ``W(0) = rho * threshold`` of a target certificate: two of
  every three with ``rho`` uniform in [0.85, 1) (certified by it), the third above every threshold, ``rho``
  times the largest one with ``rho`` uniform in [1, 1.5] and [1.5, 4] in turn (certified by none: the
  conservatism sample);
* ``worst-assumption`` / ``worst-ball``: the level-set minimiser (attitudes about one axis, the extreme
  pair at exactly 90 deg at scale 1) scaled to ``rho`` times ``T2-level`` / ``ball-level``, rest history;
* ``kinetic``: the same configuration at 50-90 % of its angles with velocities pushing the extreme pair
  apart, rest or constant-velocity history, scaled to ``rho`` times ``T2-level``;
* ``antipodal`` (trees): one edge turned by ``s pi`` (``W(0) = rho 2 k_P``), possibly pushed towards 180
  deg; ``s = 1`` (rho = 1) is the antipodal equilibrium.

The structured starts use ``rho`` on both sides of their threshold (up to 2x), so a threshold too large
by 2x certifies starts that break its guarantee at every budget level. Each run's outcome: the least
margin of every guarantee over the samples (``analysis.certificates.guarantee_margins``, every
``SAMPLE_DT``), and ``analysis.theorem2.sync_report`` over the final 10 s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...analysis import certificates as ac
from ...analysis.functional import history_from_description
from ...analysis.theorem2 import sync_report
from ...core import so3
from ...core.network import Network, network_from, random_connected
from ...core.system import PAPER_INERTIA, System
from ...errors import ConfigError
from ...sim.presets import preset
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind, freeze
from .functional import stiffness_rates

__all__ = ["LEVELS", "FAMILIES", "SPACE", "SAMPLE_DT", "CertGroup", "CertificateRuns", "draw_groups", "simulate_group",
           "evaluate_run", "case_from_run", "group_from_case", "rerun_case", "compute_certificate_runs", "KINDS"]

#: runs per group and groups per family cycle, and the horizon, per budget level (N = groups x B)
LEVELS = {"quick": dict(groups=5, B=8, t_end=60.0), "default": dict(groups=18, B=20, t_end=60.0),
          "thorough": dict(groups=170, B=20, t_end=60.0)}
#: the random starts of a group aim, in turn: just below a threshold, just below a threshold, above every
#: threshold (rho in [1, 1.5] for the first such start of a group, then alternately [1.5, 4] and [1, 1.5])
RHO_CERTIFIED = (0.85, 1.0)
RHO_UNCERTIFIED = ((1.0, 1.5), (1.5, 4.0))
FAMILIES = ("paper-tree", "random-tree", "ring", "cyclic", "dense")
SAMPLE_DT = 0.05
STEPS_PER_DELAY = 20
RATE_DT = 0.5
SPACE = ("graph families " + ", ".join(FAMILIES) + "; delay 0.5 or 1 s; k_P in [2, 25], k_v log-uniform in "
         "[0.3, 10], P_i SPD (eigenvalues 0.3-6), K_D,i = T k_P |N_i| I + PSD (60%) or K_D,i = f T k_P |N_i| I, "
         "P_i = (1 - f) T k_P |N_i| I + SPD (40%), inertias SPD (eigenvalues 3-30, made heavier where dt would "
         "exceed the RK4 limit); paper-tree groups run the paper's gains and bodies on half their runs; starts "
         "random / worst-assumption / worst-ball / kinetic / antipodal scaled to rho x threshold (see the "
         "evidence module); dt = T/20, samples every 0.05 s, horizon 60 s (4x for a certified run not yet "
         "synchronized)")


def _spd(rng, lo, hi):
    Q = np.linalg.qr(rng.normal(size=(3, 3)))[0]
    return (Q * rng.uniform(lo, hi, 3)) @ Q.T


def _network(rng, family: str) -> Network:
    if family == "paper-tree":
        return network_from("paper-tree")
    if family == "random-tree":
        n = int(rng.integers(3, 8))
        return Network(n=n, edges=np.array(random_connected(n, 0, rng)), name=f"random tree n={n}")
    if family == "ring":
        return network_from(f"ring:{int(rng.integers(3, 9))}")
    if family == "cyclic":
        n, c = int(rng.integers(4, 8)), int(rng.integers(1, 3))
        return Network(n=n, edges=np.array(random_connected(n, c, rng)), name=f"random n={n} cycles={c}")
    return network_from(str(rng.choice(["complete:4", "complete:5", "wheel:5", "wheel:6"])))


def _system(rng, net: Network, delay: float, dt: float, paper: bool) -> System:
    if paper:
        return System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=delay)
    k_P = float(rng.uniform(2.0, 25.0))
    k_v = float(np.exp(rng.uniform(np.log(0.3), np.log(10.0))))
    c = delay * k_P * net.degrees.astype(float)
    if rng.uniform() < 0.6:
        P = [_spd(rng, 0.3, 6.0) for _ in range(net.n)]
        K_D = [ci * np.eye(3) + rng.uniform() * _spd(rng, 0.0, ci) for ci in c]
    else:
        f = rng.uniform(0.0, 0.9)
        K_D = [f * ci * np.eye(3) for ci in c]
        P = [(1.0 - f) * ci * np.eye(3) + _spd(rng, 0.3, 6.0) for ci in c]
    inertia = np.stack([_spd(rng, 3.0, 30.0) for _ in range(net.n)])
    sysm = System.build(net, inertia=inertia, k_v=k_v, k_P=k_P, P=P, K_D=K_D, delay=delay)
    lam_d, lam_s = stiffness_rates(sysm)
    scale = max(1.0, lam_d * dt / RATE_DT, (lam_s * dt / RATE_DT) ** 2)
    return sysm if scale == 1.0 else System.build(net, inertia=scale * inertia, k_v=k_v, k_P=k_P, P=P, K_D=K_D,
                                                  delay=delay)


def _scaled(build, target: float, s_max: float, W_of) -> tuple:
    """The start ``build(s)`` at the smallest ``s`` in [0, s_max] where ``W_of(start) = target`` (a scan, then
    Brent's method in the first bracket); the largest scale when the target is out of reach."""
    from scipy.optimize import brentq

    grid = np.linspace(0.0, s_max, 17)
    vals = np.array([W_of(build(s)) for s in grid])
    above = np.flatnonzero(vals >= target)
    if above.size == 0:
        return build(s_max)
    k = int(above[0])
    if k == 0:
        return build(0.0)
    s = brentq(lambda x: W_of(build(x)) - target, grid[k - 1], grid[k], xtol=1e-13 * s_max, rtol=1e-13)
    return build(s)


def _random_start(rng, system: System, hist_kind: str):
    n = system.n
    Rc = so3.random_rotations(rng)
    v = rng.normal(size=(n, 3))
    v -= v.mean(axis=0)
    gamma = 0.0 if hist_kind == "rest0" else float(np.exp(rng.uniform(np.log(0.05), np.log(1.0))))
    u = rng.normal(size=(n, 3))
    axes = rng.normal(size=(n, 3))
    axes /= np.linalg.norm(axes, axis=-1, keepdims=True)
    a_, b_ = rng.normal(size=n), 2.0 * rng.normal(size=n)
    k = int(rng.integers(1, 3))
    vmax = float(np.max(np.linalg.norm(v, axis=-1))) + 1e-12

    def build(s):
        R0 = Rc @ so3.exp(s * v)
        if hist_kind == "axis-profile":
            alpha, beta = s * gamma * a_, s * gamma * b_
            desc = {"type": "axis-profile", "axes": axes.tolist(), "alpha": alpha.tolist(), "beta": beta.tolist(),
                    "k": k}
            return R0, alpha[:, None] * axes, desc
        w0 = s * gamma * u
        return R0, w0, {"type": "rest" if hist_kind in ("rest0", "rest") else "constant-velocity"}

    return build, np.pi / vmax


def _axis_start(rng, p: np.ndarray, *, push: float = 0.0, frac: float = 1.0, history: str = "rest"):
    """Attitudes ``R_c exp(frac s p_v S(a))`` about one random axis, velocities ``s push (p_v - mean p) a``."""
    Rc = so3.random_rotations(rng)
    a = rng.normal(size=3)
    a /= np.linalg.norm(a)
    q = p - p.mean()

    def build(s):
        R0 = Rc @ so3.exp((frac * s * p)[:, None] * a)
        return R0, (s * push * q)[:, None] * a, {"type": history}

    return build


def _antipodal_start(rng, net: Network, *, push: float, exact: bool = False):
    """One edge turned by ``s pi`` (the side of one end rotated about one axis), pushed by ``push``. ``exact``:
    the antipodal equilibrium itself in exact arithmetic (identity on one side, ``diag(-1, -1, 1)`` on the
    other, w = 0): every torque is exactly 0, so the run stays there (W(0) = 2 k_P exactly)."""
    import networkx as nx

    e = int(rng.integers(net.n_edges))
    u, w = (int(x) for x in net.edges[e])
    g = net.to_networkx()
    g.remove_edge(u, w)
    side = np.zeros(net.n)
    side[list(nx.node_connected_component(g, w))] = 1.0
    if exact:
        R0 = np.where(side[:, None, None] > 0, np.diag([-1.0, -1.0, 1.0]), np.eye(3))
        return lambda s: (R0, np.zeros((net.n, 3)), {"type": "rest"})
    return _axis_start(rng, np.pi * side, push=push)


@dataclass(frozen=True, eq=False)
class CertGroup:
    """One batched simulate call: a network, a delay, B runs (systems, starts, histories as descriptions)."""

    family: str
    network: Network
    delay: float
    dt: float
    t_end: float
    systems: tuple
    R0: np.ndarray
    w0: np.ndarray
    histories: tuple
    starts: tuple        # start kind per run
    targets: tuple       # (certificate name, rho) per run
    paper: tuple         # whether run b uses the paper's system
    bounds: ac.GraphBounds

    @property
    def B(self) -> int:
        return len(self.systems)


def _structured(family: str) -> list[tuple[str, float]]:
    """(start kind, rho) of a group's structured runs, the ones beyond their threshold first (they break a 2x
    threshold at every level); quick runs the first four, default six, thorough all."""
    if family in ("paper-tree", "random-tree"):
        return [("worst-assumption", 1.5), ("antipodal", 1.0), ("worst-ball", 1.5), ("kinetic", 1.6),
                ("antipodal", 0.97), ("worst-assumption", 0.95), ("kinetic", 0.95), ("worst-ball", 0.95)]
    return [("worst-assumption", 1.5), ("worst-ball", 1.5), ("kinetic", 1.6), ("worst-assumption", 0.95),
            ("kinetic", 0.95), ("worst-ball", 0.95)]


def draw_groups(budget: Budget) -> list[CertGroup]:
    """The seeded groups of the sampled space (module docstring); the paper's own initial condition is run 0
    of the first (paper-tree) group.

    Parameters
    ----------
    budget : Budget
        its level fixes the groups and runs per group (:data:`LEVELS`; more groups if ``budget.samples``
        asks for more runs), its seed every draw.

    Returns
    -------
    list of CertGroup

    Examples
    --------
    >>> gs = draw_groups(Budget(samples=1, seed=0, level="quick"))
    >>> len(gs), [g.family for g in gs][:2], gs[0].starts[0], sum(g.B for g in gs)
    (5, ['paper-tree', 'random-tree'], 'paper', 40)
    """
    cfg = LEVELS[budget.level]
    B = cfg["B"]
    n_groups = max(cfg["groups"], -(-budget.samples // B))
    rng = np.random.default_rng([budget.seed, 13])
    out = []
    for gi in range(n_groups):
        family = FAMILIES[gi % len(FAMILIES)]
        net = _network(rng, family)
        delay = 1.0 if family == "paper-tree" else float(rng.choice([0.5, 1.0]))
        dt = delay / STEPS_PER_DELAY
        gb = ac.graph_bounds(net)
        structured = _structured(family)
        n_struct = min(len(structured), max(4, B // 3))
        rows = []
        for b in range(B):
            paper = family == "paper-tree" and b % 2 == 0
            system = _system(rng, net, delay, dt, paper)
            certs = {c.name: c for c in ac.certificate_thresholds(system, gb) if c.applies}
            best = max(c.threshold for c in certs.values())

            def W_of(start, system=system):        # starts are rotations by construction (exp, exact matrices)
                return ac.initial_W(system, *start, assume_valid=True).W0

            if gi == 0 and b == 0:
                sc = preset("paper-sim2")
                rows.append((system, (sc.R0, sc.w0, {"type": "rest"}), "paper", ("T1-tree", None), paper))
                continue
            if b - (gi == 0) < n_struct:
                kind, rho = structured[b - (gi == 0)]
                rho = rho * float(rng.uniform(0.98, 1.0)) if rho != 1.0 else 1.0
                if kind == "antipodal":
                    build = _antipodal_start(rng, net, push=float(rng.uniform(0.0, 0.3)), exact=rho == 1.0)
                    cert = "T1-tree"
                    start = build(1.0) if rho == 1.0 else _scaled(build, rho * certs[cert].threshold, 1.0, W_of)
                elif kind == "worst-ball":
                    cert = "ball-level"
                    build = _axis_start(rng, gb.p_B)
                    start = _scaled(build, rho * certs[cert].threshold, 2.0, W_of)
                elif kind == "kinetic":
                    cert = "T2-level"
                    build = _axis_start(rng, gb.p_A, push=1.0, frac=float(rng.uniform(0.5, 0.9)),
                                        history=str(rng.choice(["rest", "constant-velocity"])))
                    start = _scaled(build, rho * certs[cert].threshold, 4.0, W_of)
                else:
                    cert = "T2-level"
                    build = _axis_start(rng, gb.p_A)
                    start = _scaled(build, rho * certs[cert].threshold, 2.0, W_of)
                rows.append((system, start, kind, (cert, rho), paper))
                continue
            hist_kind = ("rest0", "rest", "constant-velocity", "axis-profile")[b % 4]
            build, s_max = _random_start(rng, system, hist_kind)
            r = b - n_struct - (gi == 0)                      # index among the group's random starts
            if r % 3 != 2:
                cert = str(rng.choice(sorted(certs)))
                rho = float(rng.uniform(*RHO_CERTIFIED))
                target = rho * certs[cert].threshold
            else:
                cert, rho = "none", float(rng.uniform(*RHO_UNCERTIFIED[(r // 3) % 2]))
                target = rho * best
            rows.append((system, _scaled(build, target, s_max, W_of), "random", (cert, rho), paper))
        systems, starts, kinds, targets, papers = zip(*rows)
        out.append(CertGroup(family=family, network=net, delay=delay, dt=dt, t_end=cfg["t_end"], systems=systems,
                             R0=np.stack([s[0] for s in starts]), w0=np.stack([s[1] for s in starts]),
                             histories=tuple(s[2] for s in starts), starts=kinds, targets=targets, paper=papers,
                             bounds=gb))
    return out


def simulate_group(group: CertGroup, *, factor: int = 1, runs=None, t_end: float | None = None):
    """One batched simulate call for the group's runs (``runs``: indices, default all) at ``dt / factor``.

    Parameters
    ----------
    group : CertGroup
    factor : int
        the step is ``group.dt / factor``.
    runs : sequence of int, optional
    t_end : float, optional
        the horizon (default the group's).

    Returns
    -------
    Trajectory
        batched, sampled every :data:`SAMPLE_DT`.

    Examples
    --------
    >>> g = draw_groups(Budget(samples=1, seed=0, level="quick"))[0]
    >>> simulate_group(g, runs=[0], t_end=1.0).R.shape
    (1, 21, 6, 3, 3)
    """
    idx = list(range(group.B)) if runs is None else list(runs)
    hist = [history_from_description(group.histories[b], group.R0[b], group.w0[b], group.delay) for b in idx]
    # every SAMPLE_DT when that is a multiple of the group's dt (every group drawn here); else every dt
    # (a scenario report's group keeps the scenario's own step)
    ratio = SAMPLE_DT / group.dt
    sample_dt = SAMPLE_DT if abs(ratio - round(ratio)) <= 1e-9 * max(1.0, ratio) and ratio >= 1 else group.dt
    return simulate([group.systems[b] for b in idx], group.R0[idx], group.w0[idx], history=hist,
                    dt=group.dt / factor, t_end=group.t_end if t_end is None else t_end, sample_dt=sample_dt)


def evaluate_run(group: CertGroup, b: int, traj, k: int) -> dict:
    """One run's record: W(0) and its terms, every certificate's verdict, every guarantee's least margin [deg]
    over the samples (``k``: the run's index in ``traj``) and the synchronization verdict.

    Parameters
    ----------
    group : CertGroup
    b : int
        the run's index in the group.
    traj : Trajectory
        a batched trajectory holding the run.
    k : int
        the run's index in ``traj``.

    Returns
    -------
    dict
        plain data: ``W0``, ``certificates`` (name -> threshold, certified, guarantee, root), ``certified``,
        ``margins`` (guarantee key -> least margin [deg] and its time), ``synchronized``, ``state``, ...

    Examples
    --------
    >>> g = draw_groups(Budget(samples=1, seed=0, level="quick"))[0]
    >>> r = evaluate_run(g, 0, simulate_group(g, runs=[0], t_end=20.0), 0)
    >>> round(r["W0"], 2), r["certified"], r["margins"]["assumption"]["min_deg"] < 0
    (93.26, False, True)
    """
    system = group.systems[b]
    cert = ac.certify(system, group.R0[b], group.w0[b], group.histories[b], bounds=group.bounds)
    R, w, status = traj.R[k], traj.w[k], traj.status[k]
    finite = np.all(np.isfinite(R.reshape(R.shape[0], -1)), axis=-1)
    margins = {}
    for e in cert.entries:
        key = e["guarantee"] if e["root"] is None else f"ball@{e['root']}"
        if key not in margins:
            root = None if e["root"] is None else e["root"] - 1
            m = ac.guarantee_margins(R[finite], group.network, e["guarantee"], root)
            t_min = float(traj.t[finite][int(np.argmin(m))])
            margins[key] = {"min_deg": float(np.degrees(m.min())), "t": t_min}
    if "assumption" not in margins:
        m = ac.guarantee_margins(R[finite], group.network, "assumption")
        margins["assumption"] = {"min_deg": float(np.degrees(m.min())), "t": float(traj.t[finite][int(np.argmin(m))])}
    syn = sync_report(traj.t, R, w, group.network, status=status)
    return {"family": group.family, "network": group.network.name, "n": group.network.n, "b": b,
            "start": group.starts[b], "history": group.histories[b]["type"], "target": group.targets[b][0],
            "rho": group.targets[b][1], "paper_system": bool(group.paper[b]), "k_P": system.gains.k_P,
            "W0": cert.W.W0, "W0_error": cert.W.error, "rule": cert.rule["status"],
            "certificates": {e["name"]: {"threshold": e["threshold"], "certified": e["certified"],
                                         "guarantee": e["guarantee"], "root": e["root"]} for e in cert.entries},
            "certified": cert.certified, "margins": margins, "status": status,
            "synchronized": syn["synchronized"], "state": syn["state"], "final_angle_deg": syn["max_edge_angle_deg"]}


def case_from_run(group: CertGroup, b: int, *, claim: str, certificate: str, factor: float = 1.0) -> dict:
    """A replayable case (plain data) for run ``b`` of ``group``.

    Parameters
    ----------
    group : CertGroup
    b : int
    claim, certificate : str
        the claim and the certificate the case is about.
    factor : float
        the threshold factor it was judged with (2 for the mutant).

    Returns
    -------
    dict
        ``kind: "certificate-case"`` with the network, bodies, gains, delay, start, history, dt and horizon.

    Examples
    --------
    >>> g = draw_groups(Budget(samples=1, seed=0, level="quick"))[0]
    >>> c = case_from_run(g, 0, claim="certificates.soundness", certificate="T1-tree")
    >>> c["kind"], c["network"]["edges"][0], c["history"]
    ('certificate-case', [1, 2], {'type': 'rest'})
    """
    s = group.systems[b]
    return {"kind": "certificate-case", "claim": claim, "certificate": certificate, "threshold_factor": factor,
            "family": group.family, "network": {"n": group.network.n, "edges": group.network.edge_labels(),
                                                "name": group.network.name},
            "inertia": s.inertia.tolist(), "k_v": s.gains.k_v, "k_P": s.gains.k_P, "P": s.gains.P.tolist(),
            "K_D": s.gains.K_D.tolist(), "delay": s.delay, "R0": group.R0[b].tolist(), "w0": group.w0[b].tolist(),
            "history": group.histories[b], "start": group.starts[b], "dt": group.dt, "t_end": group.t_end}


def group_from_case(case: dict) -> CertGroup:
    """The one-run group of a saved case (validated: bad fields raise ConfigError).

    Parameters
    ----------
    case : dict
        from :func:`case_from_run`.

    Returns
    -------
    CertGroup

    Examples
    --------
    >>> g = draw_groups(Budget(samples=1, seed=0, level="quick"))[0]
    >>> one = group_from_case(case_from_run(g, 0, claim="c", certificate="T1-tree"))
    >>> one.B, one.network.n, bool(np.allclose(one.R0[0], g.R0[0]))
    (1, 6, True)
    """
    try:
        net = network_from(case["network"]["edges"], n=int(case["network"]["n"]))
        system = System.build(net, inertia=case["inertia"], k_v=case["k_v"], k_P=case["k_P"], P=case["P"],
                              K_D=case["K_D"], delay=case["delay"])
        R0 = so3.validate_rotations(np.asarray(case["R0"], dtype=float)[None], "R0", atol=1e-9)
        w0 = so3.validate_vectors(np.asarray(case["w0"], dtype=float)[None], "w0")
        hist = case["history"]
        dt, t_end = float(case["dt"]), float(case["t_end"])
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"certificate case is missing or has a malformed field: {exc}") from None
    return CertGroup(family=case.get("family", ""), network=net, delay=system.delay, dt=dt, t_end=t_end,
                     systems=(system,), R0=R0, w0=w0, histories=(hist,), starts=(case.get("start", ""),),
                     targets=((case.get("certificate", ""), None),), paper=(False,), bounds=ac.graph_bounds(net))


def rerun_case(case: dict, *, factors=(1, 2, 4), horizon: float = 1.0) -> list[dict]:
    """Re-run a case at ``dt / f`` for each f (horizon ``t_end * horizon``) and evaluate it each time.

    Parameters
    ----------
    case : dict
    factors : sequence of int
    horizon : float
        the horizon's multiple.

    Returns
    -------
    list of dict
        :func:`evaluate_run` records with ``factor`` and ``t_end``.

    Examples
    --------
    >>> g = draw_groups(Budget(samples=1, seed=0, level="quick"))[0]
    >>> case = case_from_run(g, 0, claim="c", certificate="T1-tree")
    >>> [r["factor"] for r in rerun_case(case, factors=(1,), horizon=0.1)]
    [1]
    """
    g = group_from_case(case)
    out = []
    for f in factors:
        traj = simulate_group(g, factor=f, t_end=g.t_end * horizon)
        out.append({"factor": f, "t_end": g.t_end * horizon, **evaluate_run(g, 0, traj, 0)})
    return out


@dataclass(frozen=True, eq=False)
class CertificateRuns:
    """The groups and one record per run (:func:`evaluate_run`), in group order; ``paper`` locates the paper's
    own initial condition ``(group, run)``."""

    groups: tuple
    rows: tuple
    paper: tuple
    space: str

    @property
    def N(self) -> int:
        return len(self.rows)


def compute_certificate_runs(budget: Budget, progress) -> CertificateRuns:
    """The evidence ``certificate_runs``: every group of :func:`draw_groups` simulated (one batched call each)
    and every run evaluated (:func:`evaluate_run`).

    Parameters
    ----------
    budget : Budget
    progress : callable
        receives the completed fraction.

    Returns
    -------
    CertificateRuns

    Examples
    --------
    >>> runs = compute_certificate_runs(Budget(samples=1, seed=0, level="quick"), lambda f: None)  # doctest: +SKIP
    >>> runs.N, runs.rows[0]["start"]                                                                # doctest: +SKIP
    (40, 'paper')
    """
    groups = draw_groups(budget)
    rows = []
    for gi, g in enumerate(groups):
        traj = simulate_group(g)
        for b in range(g.B):
            rows.append(freeze({"group": gi, **evaluate_run(g, b, traj, b)}))
        progress((gi + 1) / len(groups))
    return CertificateRuns(groups=tuple(groups), rows=tuple(rows), paper=(0, 0), space=SPACE)


KINDS = (EvidenceKind("certificate_runs", compute_certificate_runs,
                      title="runs started near every certificate's threshold (soundness and conservatism)", cost=4.0),)
