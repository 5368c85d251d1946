"""A-priori bounds on synchronization from the corrected functional W (docs/certificates.md).

``W = V + (k_P/2) sum_i sum_{j in N_i} int_{-T}^0 int_{t+theta}^t |w_j|^2 ds dtheta`` is non-increasing along
every trajectory, for every history consistent with (1), once ``K_D,i + P_i >= k_P T |N_i| I``
(docs/functional.md), and ``W >= k_P U(R)`` with ``U = sum_edges phi(R_j^T R_i)`` (each edge counted
twice in the ordered-pair sum, ``phi(A^T) = phi(A)``). So ``U(R(t)) <= W(0)/k_P`` for all t, and any
set of attitudes on which U exceeds ``W(0)/k_P`` is never reached. Each a-priori bound is a threshold
``W(0) < threshold``; with the rule met strictly (``K_D,i + P_i > k_P T |N_i| I``, which gives w in L2 and
the convergence chain) it guarantees synchronization, ``R_j^T R_i -> I`` for every pair (``certify``, the
CLI command, says which bounds certify a start: the guarantee rests on enclosures only):

======================  ===============================  ==============================================
name                    threshold                        what it keeps for all t >= 0
======================  ===============================  ==============================================
``T1-tree``             ``2 k_P`` (trees only)           every edge below 180 deg
``T2-diameter``         ``k_P h(d)``                     Theorem 2's assumption (every pair < 90 deg)
``T2-level``            ``k_P U_A``                      Theorem 2's assumption (exact level set of U)
``ball-radius``         ``k_P h(rad)``                   every attitude within 90 deg of the centre's
``ball-level``          ``k_P U_B``                      every attitude within 90 deg of body r's
======================  ===============================  ==============================================

with ``h(L) = L (1 - cos(pi/(2L)))``, ``d`` the diameter, ``rad`` the radius, ``U_A = min_{i<l} u(i, l)``,
``U_B = max_r min_{i != r} u(r, i)`` and ``u(i, l) = min { sum_edges (1 - cos(p_a - p_b)) : p in [0, pi/2]^V,
p_i = 0, p_l = pi/2 }``, a convex program (``1 - cos`` is convex on ``[-pi/2, pi/2]``) whose value is the
infimum of U over all attitudes with ``angle(R_l^T R_i) >= 90 deg`` (attained about one axis). It is
solved for all pairs at once by a projected Newton method; the value used is the Frank-Wolfe lower
bound ``F(p) - gap(p)``, rigorous for a convex problem. Trees: ``u(i, l) = h(dist(i, l))`` exactly.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3
from ..core.network import Network
from ..core.system import System, per_link_rule
from ..errors import ConfigError, ShapeError
from .histories import HistoryBound
from .history_integrals import HistoryIntegrals, history_integrals
from .level_sets import HALF_PI, LEVEL_MAX_N, GraphBounds, LevelSetTable, graph_bounds, h_path, level_set_table

__all__ = [
    "BOUND_NAMES",
    "GUARANTEES",
    "LEVEL_MAX_N",
    "h_path",
    "GraphBounds",
    "graph_bounds",
    "LevelSetTable",
    "level_set_table",
    "WRule",
    "w_rule",
    "InitialW",
    "initial_W",
    "APrioriBound",
    "bound_thresholds",
    "BoundResult",
    "Cone",
    "Certification",
    "certify",
    "cone_W0_bound",
    "largest_certified_cone",
    "angle_bound",
    "guarantee_key",
    "guarantee_margins",
]

FloatArray = NDArray[np.float64]
#: the a-priori bounds, in the order of every table and of ``certify --json``'s ``certificates``
BOUND_NAMES = ("T1-tree", "T2-diameter", "T2-level", "ball-radius", "ball-level")
#: what each a-priori bound keeps for all t (the soundness claim checks exactly this at every sample)
GUARANTEES = {"T1-tree": "edges", "T2-diameter": "assumption", "T2-level": "assumption", "ball-radius": "ball",
              "ball-level": "ball"}
#: a callable history counts as consistent with (1) when its kinematic defect is below this [rad]
DEFECT_TOL = 1e-6
#: relative rounding allowance in W(0): a start at a threshold (the antipodal equilibrium at exactly
#: 2 k_P) must not be certified by the last bit of a sum
ROUNDING = 1e-12
_FORMULAS = {"T1-tree": "2 k_P", "T2-diameter": "k_P d (1 - cos(pi/(2d)))", "T2-level": "k_P U_A",
             "ball-radius": "k_P rad (1 - cos(pi/(2 rad)))", "ball-level": "k_P U_B"}


def guarantee_key(guarantee: str, root: int | None) -> str:
    """The name of a guarantee along a run: ``"edges"``, ``"assumption"``, or ``"ball@r"`` for the ball about
    body ``r`` (1-based), as the runs' margins are keyed.

    >>> guarantee_key("ball", 3), guarantee_key("assumption", None)
    ('ball@3', 'assumption')
    """
    return guarantee if root is None else f"ball@{root}"


# ----------------------------------------------------------------------------- the gain rule and W(0)
@dataclass(frozen=True)
class WRule:
    """The W rule ``K_D,i + P_i >= k_P T |N_i| I`` per body (:func:`w_rule`); with per-link delays
    ``K_D,i + P_i >= c_i I``, ``c_i = (k_P/2) sum_{j in N_i} (T_ij + T_ji)`` (``required``: the c_i).

    ``margins``: per body ``lambda_min(K_D,i + P_i) - k_P T |N_i|``; ``worst_body``: 1-based; ``status``:
    ``"strict"`` (every margin > 0: W non-increasing and w in L2), ``"equality"`` (W non-increasing; w in L2
    not implied) or ``"below"`` (no a-priori bound applies).
    """

    margins: tuple[float, ...]
    worst_body: int
    status: str
    required: tuple[float, ...] = ()

    @property
    def least_margin(self) -> float:
        """The smallest margin (at ``worst_body``)."""
        return min(self.margins)

    def as_dict(self) -> dict:
        """Plain data (the ``rule`` of ``certify --json``)."""
        return {"margins": list(self.margins), "worst_body": self.worst_body, "status": self.status}


def w_rule(system: System, *, rtol: float = 1e-12) -> WRule:
    """The W rule ``K_D,i + P_i >= k_P T |N_i| I`` per body; with per-link delays ``K_D,i + P_i >= c_i I``,
    ``c_i`` from :func:`attsync_verify.core.system.per_link_rule` (Young weights 1: the per-link W's
    extra term is ``(k_P/2) sum_ij Q_ij``).

    Parameters
    ----------
    system : System
    rtol : float
        relative tolerance under which a margin counts as 0 (equality).

    Returns
    -------
    WRule

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> r = w_rule(preset("paper-sim2").system)
    >>> r.status, r.least_margin
    ('strict', 5.0)
    """
    g = system.gains
    need = per_link_rule(system)   # k_P T |N_i| for one delay; (k_P/2) sum_j (T_ij + T_ji) per link
    margins = np.linalg.eigvalsh(g.K_D + g.P)[:, 0] - need
    tol = rtol * max(1.0, float(need.max()))
    worst = int(np.argmin(margins))
    status = "strict" if margins.min() > tol else "equality" if margins.min() >= -tol else "below"
    return WRule(margins=tuple(float(m) for m in margins), worst_body=worst + 1, status=status,
                 required=tuple(float(x) for x in need))


@dataclass(frozen=True, eq=False)
class InitialW:
    """W(0) and its terms: ``W0 = kinetic + potential + delay_term + history_term``.

    ``potential = k_P sum_edges phi(R_j^T R_i)``; ``delay_term = (k_v/2) sum_j |N_j| J_j(0)``;
    ``history_term = (k_P/2) sum_j |N_j| Q_j(0)``; ``V0 = W0 - history_term`` is V (13) at t = 0.
    ``W0_upper`` is a rigorous upper bound on W(0) when ``enclosed`` (the history's integrals are
    enclosures: closed forms, samples, or a declared bound; plus a :data:`ROUNDING` allowance), and
    ``inf`` otherwise: then ``W0`` rests on a quadrature estimate and no a-priori bound can certify.
    ``error`` is ``W0_upper - W0`` for an enclosure, and the quadrature's estimate otherwise.
    """

    W0: float
    V0: float
    kinetic: float
    potential: float
    delay_term: float
    history_term: float
    error: float
    integrals: HistoryIntegrals = field(repr=False)
    W0_upper: float = float("inf")

    @property
    def enclosed(self) -> bool:
        """Whether ``W0_upper`` is a rigorous bound (not an estimate)."""
        return self.integrals.enclosure and bool(np.isfinite(self.W0_upper))

    @property
    def consistent(self) -> bool:
        """Whether the history satisfies (1) on [-T, 0] and ends at R0 (to :data:`DEFECT_TOL`; at the
        quadrature's nodes for a callable)."""
        return self.integrals.kinematic_defect <= DEFECT_TOL and self.integrals.start_mismatch <= DEFECT_TOL

    def as_dict(self) -> dict:
        """Plain data (the ``W0_terms`` of ``certify --json``).

        Returns
        -------
        dict

        Examples
        --------
        >>> from attsync_verify.sim.presets import preset
        >>> sc = preset("paper-sim2")
        >>> d = initial_W(sc.system, sc.R0, sc.w0).as_dict()
        >>> round(d["W0"], 2), d["method"], d["history_term"], d["enclosure"]
        (93.26, 'closed form', 0.0, True)
        """
        hi = self.integrals
        return {"W0": self.W0, "V0": self.V0, "kinetic": self.kinetic, "potential": self.potential,
                "delay_term": self.delay_term, "history_term": self.history_term, "error": self.error,
                "W0_upper": self.W0_upper if self.enclosed else None, "enclosure": self.enclosed,
                "method": hi.method, "kinematic_defect": hi.kinematic_defect, "start_mismatch": hi.start_mismatch}


def initial_W(system: System, R0: ArrayLike, w0: ArrayLike, history: Any = "rest", *,
              assume_valid: bool = False, history_bound: HistoryBound | None = None) -> InitialW:
    """W(0) of an initial condition and its history (the delay integrals exact where a closed form exists).

    Parameters
    ----------
    system : System
    R0 : array_like, shape (n, 3, 3)
    w0 : array_like, shape (n, 3)
    history : str, dict, SampledHistory or callable
        as for :func:`attsync_verify.analysis.history_integrals.history_integrals`.
    assume_valid : bool
        skip the checks of ``R0`` and ``w0`` (the caller validated them, e.g. a sampler scaling one start).
    history_bound : HistoryBound, optional
        a bound declared for a callable history (what makes its W(0) an enclosure).

    Returns
    -------
    InitialW

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> sc = preset("paper-sim2")
    >>> round(initial_W(sc.system, sc.R0, sc.w0).W0, 2)
    93.26
    """
    net = system.network
    if assume_valid:
        R0, w0 = np.asarray(R0, dtype=float), np.asarray(w0, dtype=float)
    else:
        R0 = so3.validate_rotations(R0, "R0")
        w0 = so3.validate_vectors(w0, "w0")
        if R0.shape != (net.n, 3, 3) or w0.shape != (net.n, 3):
            raise ShapeError(f"Expected `R0` ({net.n}, 3, 3) and `w0` ({net.n}, 3), got {R0.shape} and {w0.shape}")
    g = system.gains
    kinetic = 0.5 * float(np.einsum("ni,nij,nj->", w0, system.inertia, w0))
    e = net.edges
    potential = g.k_P * float(np.sum(so3.phi(np.swapaxes(R0[e[:, 1]], -1, -2) @ R0[e[:, 0]])))
    # each pair (i, j) integrates body j's history over its own window [-T_ij, 0]: one delay weights body j's
    # integrals by |N_j| (the pairs reading it), per-link delays sum them pair by pair, window by window
    windows = [(system.delay, net.degrees.astype(float))] if system.link_delays is None else \
        [(tau, np.bincount(net.dst[system.link_delays == tau], minlength=net.n).astype(float))
         for tau in sorted({float(t) for t in system.link_delays})]
    if system.link_delays is not None and isinstance(history, Mapping) and set(history) == {"type"} and \
            history["type"] in ("rest", "constant-velocity"):
        history = str(history["type"])   # a description that names only a built-in history is that history
    if system.link_delays is not None and not isinstance(history, str):
        raise ConfigError("W(0) with per-link delays takes the history 'rest' or 'constant-velocity' (its windows "
                          "[-T_ij, 0] differ per link); got a history description")
    parts = [(history_integrals(history, R0, w0, tau, assume_valid=assume_valid, bound=history_bound), weight)
             for tau, weight in windows]
    hi = parts[-1][0]  # the longest window (the whole history)
    enclosure = all(h.enclosure for h, _ in parts)
    delay_term = 0.5 * g.k_v * sum(float(np.sum(wt * h.J)) for h, wt in parts)
    history_term = 0.5 * g.k_P * sum(float(np.sum(wt * h.Q)) for h, wt in parts)
    W0 = kinetic + potential + delay_term + history_term
    upper = kinetic + potential
    for h, wt in parts:  # term by term, in the order of the one-delay sum (bitwise as before for one delay)
        upper += 0.5 * g.k_v * float(np.sum(wt * h.upper[0]))
        upper += 0.5 * g.k_P * float(np.sum(wt * h.upper[1]))
    if enclosure and np.isfinite(upper):
        upper += ROUNDING * max(1.0, upper)          # rounding of the sums (a generous 1e-12 relative)
        err = upper - W0
    else:   # an estimate: the quadrature's own a-posteriori change, for information only
        upper = float("inf")
        err = ROUNDING * max(1.0, W0)
        for h, wt in parts:
            err += 0.5 * g.k_v * float(np.sum(wt * h.J_error))
            err += 0.5 * g.k_P * float(np.sum(wt * h.Q_error))
    return InitialW(W0=W0, V0=W0 - history_term, kinetic=kinetic, potential=potential, delay_term=delay_term,
                    history_term=history_term, error=err, integrals=hi, W0_upper=upper)


# ----------------------------------------------------------------------------- the a-priori bounds
@dataclass(frozen=True)
class APrioriBound:
    """One a-priori bound's threshold for a system: it certifies a start when ``W(0) < threshold``.

    ``guarantee`` is ``"edges"`` (every edge below 180 deg), ``"assumption"`` (every pair below 90 deg:
    Theorem 2's assumption) or ``"ball"`` (every attitude within 90 deg of body ``root``'s, 0-based);
    ``applies`` is False with a ``reason`` when the bound is not available for this graph.
    """

    name: str
    threshold: float | None
    applies: bool
    guarantee: str
    formula: str
    root: int | None = None
    reason: str = ""


def bound_thresholds(system: System, bounds: GraphBounds | None = None) -> tuple[APrioriBound, ...]:
    """Every a-priori bound's threshold for ``system`` (see the module docstring).

    Parameters
    ----------
    system : System
    bounds : GraphBounds, optional
        precomputed :func:`graph_bounds` of the system's network.

    Returns
    -------
    tuple of APrioriBound, in :data:`BOUND_NAMES` order

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> [(c.name, round(c.threshold, 3)) for c in bound_thresholds(preset("paper-sim2").system)]
    [('T1-tree', 40.0), ('T2-diameter', 6.09), ('T2-level', 6.09), ('ball-radius', 11.716), ('ball-level', 11.716)]
    """
    gb = graph_bounds(system.network) if bounds is None else bounds
    kP = system.gains.k_P
    out = [APrioriBound("T1-tree", 2.0 * kP if gb.is_tree else None, gb.is_tree, "edges", _FORMULAS["T1-tree"],
                        reason="" if gb.is_tree else "the graph has a cycle (edges below 180 deg do not force "
                                                         "synchronization there)"),
           APrioriBound("T2-diameter", kP * float(h_path(gb.diameter)), True, "assumption",
                        _FORMULAS["T2-diameter"]),
           APrioriBound("T2-level", None if gb.U_A is None else kP * gb.U_A, gb.U_A is not None, "assumption",
                        _FORMULAS["T2-level"], reason=gb.level_reason),
           APrioriBound("ball-radius", kP * float(h_path(gb.radius)), True, "ball", _FORMULAS["ball-radius"],
                        root=gb.center),
           APrioriBound("ball-level", None if gb.U_B is None else kP * gb.U_B, gb.U_B is not None, "ball",
                        _FORMULAS["ball-level"], root=gb.root_B, reason=gb.level_reason)]
    return tuple(out)


def angle_bound(name: str, W0: float, k_P: float, bounds: GraphBounds) -> float | None:
    """The largest angle [rad] an a-priori bound's guarantee allows along the run, from ``W(0)`` alone.

    ``T1-tree``: every edge angle stays <= ``arccos(1 - W0/k_P)``. ``T2-diameter`` (when ``W0 <= k_P``, so
    every edge stays below 90 deg and Jensen applies): every pair angle stays <= ``d arccos(1 - W0/(k_P d))``.
    ``ball-radius`` likewise with ``rad``. None for the level-set bounds (no closed form).

    Parameters
    ----------
    name : str
    W0, k_P : float
    bounds : GraphBounds

    Returns
    -------
    float or None

    Examples
    --------
    >>> from attsync_verify.core.network import network_from
    >>> round(float(np.degrees(angle_bound("T1-tree", 20.0, 20.0, graph_bounds(network_from("path:3"))))), 6)
    90.0
    """
    x = W0 / k_P
    if name == "T1-tree":
        return float(np.arccos(np.clip(1.0 - x, -1.0, 1.0)))
    L = {"T2-diameter": bounds.diameter, "ball-radius": bounds.radius}.get(name)
    if L is None or x > 1.0:
        return None
    return float(L * np.arccos(1.0 - x / L))


def cone_W0_bound(system: System, alpha: float, w_max: float) -> float:
    """An upper bound on W(0) over rest-history starts with every attitude within ``alpha`` of a common
    rotation and ``|w_i| <= w_max``: ``(w_max^2/2) sum_i lambda_max(H_i) + k_P E (1 - cos(min(2 alpha, pi)))``.

    Every edge angle is at most ``2 alpha`` (triangle inequality through the common rotation); the bound is
    attained on bipartite graphs (every tree, even rings) by ``R_i = R_c exp(+-alpha S(a))`` on the two sides
    and ``w_i`` along the top eigenvector of ``H_i``; on other graphs it is an upper bound.

    Parameters
    ----------
    system : System
    alpha : float
        the cone's half-angle [rad].
    w_max : float
        the largest initial ``|w_i|`` [rad/s].

    Returns
    -------
    float

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> round(cone_W0_bound(preset("paper-sim2").system, np.pi / 4, 0.0), 6)
    100.0
    """
    lam = np.linalg.eigvalsh(system.inertia)[:, -1]
    return float(0.5 * w_max ** 2 * lam.sum() + system.gains.k_P * system.network.n_edges *
                 (1.0 - np.cos(min(2.0 * alpha, np.pi))))


@dataclass(frozen=True)
class Cone:
    """The largest certified cone (:func:`largest_certified_cone`).

    ``alpha_deg`` is None when no cone certifies (``reason`` says why; at most 90: two bodies 2 alpha apart);
    ``bound`` names the a-priori bound with the largest threshold (``threshold``); ``kinetic_bound`` is
    ``(w_max^2/2) sum_i lambda_max(H_i)``; ``exact``: the worst-case W(0) over the cone is attained (a
    bipartite graph); ``per_bound``: the cone of each bound, in :data:`BOUND_NAMES` order.
    """

    alpha_deg: float | None
    bound: str
    threshold: float
    w_max: float
    kinetic_bound: float
    exact: bool
    per_bound: tuple[tuple[str, float | None], ...]
    reason: str = ""

    def as_dict(self) -> dict:
        """Plain data (the ``cone`` of ``certify --json``: ``certificate`` names the bound)."""
        return {"w_max": self.w_max, "kinetic_bound": self.kinetic_bound, "exact": self.exact,
                "certificate": self.bound, "threshold": self.threshold, "per_certificate": dict(self.per_bound),
                "alpha_deg": self.alpha_deg, "reason": self.reason}


def largest_certified_cone(system: System, *, w_max: float = 0.0, bounds: GraphBounds | None = None,
                           thresholds: tuple[APrioriBound, ...] | None = None) -> Cone:
    """The largest ``alpha`` such that every rest-history start with all attitudes within ``alpha`` of a
    common rotation and ``|w_i| <= w_max`` certifies (from :func:`cone_W0_bound`; strict: the cone is open).

    Parameters
    ----------
    system : System
    w_max : float
    bounds : GraphBounds, optional
    thresholds : tuple of APrioriBound, optional
        precomputed :func:`bound_thresholds`.

    Returns
    -------
    Cone

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> c = largest_certified_cone(preset("paper-sim2").system)
    >>> round(c.alpha_deg, 4), c.bound, c.exact
    (26.5651, 'T1-tree', True)
    """
    if not (np.isfinite(w_max) and w_max >= 0):
        raise ConfigError(f"w_max must be a non-negative finite number, got {w_max!r}")
    gb = graph_bounds(system.network) if bounds is None else bounds
    certs = bound_thresholds(system, gb) if thresholds is None else thresholds
    kin = cone_W0_bound(system, 0.0, w_max)
    scale = system.gains.k_P * system.network.n_edges
    rule = w_rule(system)

    def cone(thr: float | None) -> float | None:
        if thr is None or thr <= kin:
            return None
        x = min((thr - kin) / scale, 2.0)      # every threshold is at most k_P max U = 2 k_P |E|
        return float(np.degrees(0.5 * np.arccos(1.0 - x)))

    per = tuple((c.name, cone(c.threshold) if c.applies else None) for c in certs)
    applicable = {c.name: c.threshold for c in certs if c.applies and c.threshold is not None}
    best = max(applicable, key=applicable.__getitem__)         # T2-diameter applies to every graph
    if rule.status != "strict":
        a, reason = None, f"the W rule is not met strictly ({rule.status}); no start certifies"
    else:
        a = dict(per)[best]
        reason = ("" if a is not None else
                  f"the kinetic bound {kin:.6g} alone reaches the largest threshold {applicable[best]:.6g}")
    return Cone(alpha_deg=a, bound=best, threshold=applicable[best], w_max=float(w_max), kinetic_bound=kin,
                exact=gb.bipartite, per_bound=per, reason=reason)


@dataclass(frozen=True)
class BoundResult:
    """One a-priori bound's verdict for one initial condition (an entry of :attr:`Certification.entries`).

    ``margin = threshold - W0_upper`` (None without a threshold); ``root`` is 1-based; ``angle_bound_deg``
    is the largest angle the guarantee allows along the run (None unless certified with a closed form).
    """

    name: str
    threshold: float | None
    certified: bool
    margin: float | None
    guarantee: str
    root: int | None
    formula: str
    reason: str
    angle_bound_deg: float | None

    @property
    def key(self) -> str:
        """The guarantee's name along a run (:func:`guarantee_key`)."""
        return guarantee_key(self.guarantee, self.root)

    def as_dict(self) -> dict:
        """Plain data (one of ``certify --json``'s ``certificates``)."""
        return {"name": self.name, "threshold": self.threshold, "certified": self.certified, "margin": self.margin,
                "guarantee": self.guarantee, "root": self.root, "formula": self.formula, "reason": self.reason,
                "angle_bound_deg": self.angle_bound_deg}


@dataclass(frozen=True, eq=False)
class Certification:
    """The verdicts of every a-priori bound for one initial condition (:func:`certify`)."""

    W: InitialW
    rule: WRule
    entries: tuple[BoundResult, ...]
    certified: bool
    reason: str
    cone: Cone
    bounds: GraphBounds = field(repr=False)

    def as_dict(self) -> dict:
        """The ``certify --json`` fields (plain data).

        Returns
        -------
        dict

        Examples
        --------
        >>> from attsync_verify.sim.presets import preset
        >>> sc = preset("paper-sim2")
        >>> d = certify(sc.system, sc.R0, sc.w0).as_dict()
        >>> d["certified"], [c["name"] for c in d["certificates"]][:2], d["graph"]["diameter"]
        (False, ['T1-tree', 'T2-diameter'], 4)
        """
        gb = self.bounds
        return {"W0": self.W.W0, "W0_terms": self.W.as_dict(), "rule": self.rule.as_dict(),
                "rule_required": list(self.rule.required),
                "certificates": [e.as_dict() for e in self.entries], "certified": self.certified,
                "reason": self.reason, "largest_certified_cone_deg": self.cone.alpha_deg, "cone": self.cone.as_dict(),
                "graph": {"n": gb.n, "edges": gb.n_edges, "tree": gb.is_tree, "bipartite": gb.bipartite,
                          "diameter": gb.diameter, "radius": gb.radius, "center": gb.center + 1,
                          "U_A": gb.U_A, "U_B": gb.U_B, "level_gap": gb.level_gap, "level_reason": gb.level_reason}}


def certify(system: System, R0: ArrayLike, w0: ArrayLike, history: Any = "rest", *, w_max: float | None = None,
            bounds: GraphBounds | None = None, history_bound: HistoryBound | None = None) -> Certification:
    """W(0), every a-priori bound's threshold, verdict and margin, and the largest certified cone.

    A bound certifies when the W rule holds strictly, the history is consistent with (1), W(0) is
    enclosed (its history integrals are closed forms, exact sums of samples, or bounded by a declared
    ``history_bound``: never a quadrature estimate), the bound applies to the graph and
    ``W0_upper < threshold``; ``margin = threshold - W0_upper`` (for an estimate, ``threshold - W(0) -
    error``, shown for information only: ``certified`` is then false and ``reason`` gives the remedy).

    Parameters
    ----------
    system : System
    R0 : array_like, shape (n, 3, 3)
    w0 : array_like, shape (n, 3)
    history : str, dict, SampledHistory or callable
    w_max : float, optional
        ``|w_i|`` bound of the cone (default ``max_i |w0_i|``).
    bounds : GraphBounds, optional
    history_bound : HistoryBound, optional
        a bound declared for a callable history (``sup |w_j|`` or a Lipschitz constant of ``w_j``).

    Returns
    -------
    Certification

    Examples
    --------
    >>> from attsync_verify.sim.presets import preset
    >>> sc = preset("paper-sim2")
    >>> c = certify(sc.system, sc.R0, sc.w0)
    >>> c.certified, round(c.W.W0, 2), [e.certified for e in c.entries]
    (False, 93.26, [False, False, False, False, False])
    >>> small = so3.exp(0.1 * so3.log(sc.R0))
    >>> certify(sc.system, small, sc.w0).certified
    True
    >>> frozen = lambda s: (small, np.zeros((6, 3)))          # a callable history: an estimate
    >>> c = certify(sc.system, small, sc.w0, frozen)
    >>> c.certified, c.reason.startswith("the history's delay integrals are a quadrature estimate")
    (False, True)
    >>> from attsync_verify.analysis.histories import HistoryBound
    >>> certify(sc.system, small, sc.w0, frozen, history_bound=HistoryBound(sup=0.0)).certified
    True
    """
    gb = graph_bounds(system.network) if bounds is None else bounds
    Wi = initial_W(system, R0, w0, history, history_bound=history_bound)
    rule = w_rule(system)
    certs = bound_thresholds(system, gb)
    upper = Wi.W0_upper if Wi.enclosed else Wi.W0 + Wi.error
    common = ""
    if rule.status == "below":
        words = "k_P T |N_i| I" if system.uniform_delay else "(k_P/2) sum_j (T_ij + T_ji) I"
        common = (f"gains below the W rule: K_D,i + P_i < {words} at body {rule.worst_body} (margin "
                  f"{rule.least_margin:.6g}); W need not decrease, no certificate applies")
    elif not Wi.consistent:
        common = (f"the history is not consistent with the kinematics (1) (defect "
                  f"{Wi.integrals.kinematic_defect:.3g} rad, R(0) mismatch {Wi.integrals.start_mismatch:.3g} rad)")
    elif not Wi.enclosed:
        common = Wi.integrals.missing or "W(0) is an estimate, not an enclosure"
    elif rule.status == "equality":
        common = (f"the W rule holds only with equality at body {rule.worst_body}: W is non-increasing (the "
                  "angle bounds hold) but w in L2, hence synchronization, is not implied")
    sound = rule.status != "below" and Wi.consistent and Wi.enclosed   # W non-increasing, W(0) <= upper
    entries = []
    for c in certs:
        thr = c.threshold
        margin = None if thr is None else float(thr - upper)
        ok = bool(not common and c.applies and margin is not None and margin > 0)
        reason = common or c.reason or ("" if ok else f"W(0) = {Wi.W0:.6g} is not below the threshold")
        bound = angle_bound(c.name, upper, system.gains.k_P, gb) if (sound and c.applies and margin is not None
                                                                     and margin > 0) else None
        entries.append(BoundResult(name=c.name, threshold=thr, certified=ok, margin=margin, guarantee=c.guarantee,
                                   root=None if c.root is None else c.root + 1, formula=c.formula, reason=reason,
                                   angle_bound_deg=None if bound is None else float(np.degrees(bound))))
    certified = any(e.certified for e in entries)
    # the reasons are the words ``certify`` prints (its output is kept as it was)
    reason = common if common else "" if certified else "W(0) is not below any certificate's threshold"
    cone = largest_certified_cone(system, w_max=float(np.max(np.linalg.norm(np.asarray(w0, dtype=float), axis=-1)))
                                  if w_max is None else w_max, bounds=gb, thresholds=certs)
    return Certification(W=Wi, rule=rule, entries=tuple(entries), certified=certified, reason=reason, cone=cone,
                         bounds=gb)


# ----------------------------------------------------------------------------- guarantees along runs
def guarantee_margins(R: ArrayLike, network: Network, guarantee: str, root: int | None = None) -> FloatArray:
    """An a-priori bound's guarantee along attitudes ``R (..., n, 3, 3)``: ``limit - largest angle`` [rad],
    positive where it holds.

    ``"edges"``: ``pi - max_edge angle``; ``"assumption"``: ``pi/2 - max_(i<l) angle(R_l^T R_i)``;
    ``"ball"``: ``pi/2 - max_i angle(R_root^T R_i)`` (``root`` 0-based).

    Parameters
    ----------
    R : array_like, shape (..., n, 3, 3)
    network : Network
    guarantee : {"edges", "assumption", "ball"}
    root : int, optional

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> from attsync_verify.core.network import network_from
    >>> R = so3.exp([[0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, 2.0]])
    >>> np.round(np.degrees(guarantee_margins(R, network_from("path:3"), "assumption")), 4)
    np.float64(-24.5916)
    """
    R = np.asarray(R, dtype=float)
    if guarantee == "edges":
        e = network.edges
        return np.pi - so3.angle(np.swapaxes(R[..., e[:, 1], :, :], -1, -2) @ R[..., e[:, 0], :, :]).max(axis=-1)
    if guarantee == "assumption":
        F = R.reshape(R.shape[:-2] + (9,))
        G = np.einsum("...ik,...lk->...il", F, F)                 # tr(R_l^T R_i) = 1 + 2 cos(theta)
        # arccos is well conditioned near 90 deg, where the sign of this margin is decided; the clip only
        # guards rounding at 0 and 180 deg
        n = R.shape[-3]
        iu = np.triu_indices(n, k=1)
        c = np.clip(0.5 * (G[..., iu[0], iu[1]] - 1.0), -1.0, 1.0).min(axis=-1)
        return HALF_PI - np.arccos(c)
    if guarantee == "ball":
        if root is None:
            raise ConfigError("the ball guarantee needs its root body")
        return HALF_PI - so3.angle(np.swapaxes(R[..., root:root + 1, :, :], -1, -2) @ R).max(axis=-1)
    raise ConfigError(f"unknown guarantee {guarantee!r}; expected 'edges', 'assumption' or 'ball'")
