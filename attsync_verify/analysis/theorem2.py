"""Theorem 2's positive-definiteness assumption along trajectories, and synchronization verdicts.

Theorem 2 of Wang & Xie (2011) assumes that the error attitude matrix
``R_l^T R_i + R_i^T R_l`` is positive definite for all pairs ``(i, l)`` (all pairs, not only
edges). For ``Q = R_l^T R_i`` with angle ``theta_il`` and axis ``n``,
``Q + Q^T = 2 cos(theta) I + 2 (1 - cos(theta)) n n^T`` has eigenvalues ``2`` (along ``n``)
and ``2 cos(theta)`` (twice), so

``lambda_min(R_l^T R_i + R_i^T R_l) = 2 cos(theta_il) = tr(R_l^T R_i) - 1``,

which is what :func:`pair_margins` computes (one Gram matrix of the flattened attitudes,
no eigen-solver); :func:`pair_margins_eig` is the slow eigvalsh reference the tests compare
against. The assumption holds at an instant iff every relative angle is below 90 degrees.

Synchronization (the definition used everywhere in the toolkit)
----------------------------------------------------------------
A run is *synchronized* when, at every sample of the final window ``[t_end - W, t_end]``,
the largest relative ANGLE over the edges is below ``eps_angle`` and ``max_i |w_i|`` is
below ``eps_omega``. Angles, not ``sync_error = max |skew_vee(R_j^T R_i)| = sin(theta)``:
``skew_vee`` also vanishes at ``theta = pi``, so a small sync error does not mean
synchronized. (The graph is connected, so small edge angles imply every pair is close.)

A run is a *settled unsynchronized equilibrium* when, over the final window, the velocities
are below ``eps_omega``, the residual of the limit relation (24),
``max_i |sum_{j in N_i} skew_vee(R_j^T R_i)|``, is below ``eps_residual``, and the largest
edge angle stays above ``eps_angle``. Every other unsynchronized run is *unsettled* (still
moving at ``t_end``) or *diverged*.

The margins are evaluated at the trajectory's samples, so a failure shorter than the
sampling interval can be missed; the search samples every 0.25 s or finer.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..core import so3  # noqa: F401  (the doctests' namespace: so3.exp builds their rotations)
from ..core.metrics import blockwise, edge_angles
from ..core.network import Network
from ..core.validation import positive_number
from ..errors import ShapeError
from ..sim.simulate import Trajectory
from .lemmas import eq24_residual
from .margins import assumption_minima, pair_dots

__all__ = [
    "SyncCriteria",
    "DEFAULT_CRITERIA",
    "AssumptionReport",
    "SyncReport",
    "RunAnalysis",
    "assess_assumption",
    "assess_sync",
    "analyse_run",
    "pair_margins",
    "pair_margins_eig",
    "residual24",
    "assumption_report",
    "sync_report",
    "analyse",
    "analyse_arrays",
    "simulate_json_object",
]

FloatArray = NDArray[np.float64]


@dataclass(frozen=True)
class SyncCriteria:
    """Thresholds of the synchronization and equilibrium verdicts (see the module docstring).

    Attributes
    ----------
    eps_angle_deg : largest edge angle [deg] still called synchronized (default 1 deg).
    eps_omega : largest ``|w_i|`` [rad/s] called at rest (default 1e-3).
    eps_residual : largest residual of (24) called an equilibrium (default 1e-3).
    window : length [s] of the final window (default 10 s; the whole run if shorter).
    """

    eps_angle_deg: float = 1.0
    eps_omega: float = 1e-3
    eps_residual: float = 1e-3
    window: float = 10.0

    def __post_init__(self) -> None:
        for name in ("eps_angle_deg", "eps_omega", "eps_residual", "window"):
            positive_number(getattr(self, name), f"SyncCriteria.{name}")

    def describe(self) -> str:
        return (f"synchronized: max edge angle < {self.eps_angle_deg:g} deg and max |w_i| < {self.eps_omega:g} "
                f"rad/s at every sample of the final {self.window:g} s; settled unsynchronized equilibrium: "
                f"max |w_i| < {self.eps_omega:g}, residual of (24) < {self.eps_residual:g} and max edge angle "
                f">= {self.eps_angle_deg:g} deg over that window")

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


DEFAULT_CRITERIA = SyncCriteria()


def _check_R(R: ArrayLike) -> FloatArray:
    R = np.asarray(R, dtype=np.float64)
    if R.ndim < 3 or R.shape[-2:] != (3, 3):
        raise ShapeError(f"Expected `R` to have shape (..., n, 3, 3), got {R.shape}")
    return R


def pair_margins(R: ArrayLike) -> FloatArray:
    """``lambda_min(R_l^T R_i + R_i^T R_l) = tr(R_l^T R_i) - 1`` for every pair, as a dense matrix.

    Implements the quantity of Theorem 2's assumption in closed form (module docstring), with
    the one dot-product formula :func:`~attsync_verify.analysis.margins.pair_dots`. The result has
    n^2 entries per sample: for small n, figures and tests; :func:`assumption_report` needs only
    the minimum and gets it in O(n) memory.

    Parameters
    ----------
    R : array_like, shape (..., n, 3, 3)
        attitudes.

    Returns
    -------
    ndarray, shape (..., n, n)
        symmetric; the diagonal is 2 (a body with itself).

    Examples
    --------
    >>> R = so3.exp(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, np.pi / 3]]))
    >>> np.round(pair_margins(R), 12).tolist()  # 2 cos(60 deg) = 1
    [[2.0, 1.0], [1.0, 2.0]]
    """
    R = _check_R(R)
    F = R.reshape(R.shape[:-2] + (9,))
    return np.asarray(pair_dots(F[..., :, None, :], F[..., None, :, :]) - 1.0, dtype=np.float64)


def pair_margins_eig(R: ArrayLike) -> FloatArray:
    """Slow reference for :func:`pair_margins`: ``eigvalsh`` of ``R_l^T R_i + R_i^T R_l``."""
    R = _check_R(R)
    Q = np.swapaxes(R[..., None, :, :, :], -1, -2) @ R[..., :, None, :, :]  # [..., i, l] = R_l^T R_i
    return np.asarray(np.linalg.eigvalsh(Q + np.swapaxes(Q, -1, -2))[..., 0], dtype=np.float64)


def residual24(R: ArrayLike, network: Network) -> FloatArray:
    """Residual of the limit relation (24): ``max_i |sum_{j in N_i} skew_vee(R_j^T R_i)|``.

    Zero at every equilibrium of the closed loop with ``w = 0``. Blocks of samples keep the
    temporaries (a 3x3 matrix per ordered pair) at :data:`attsync_verify.core.metrics.BLOCK_FLOATS`.

    Parameters
    ----------
    R : array_like, shape (..., n, 3, 3)
    network : Network

    Returns
    -------
    ndarray, shape (...)

    Examples
    --------
    >>> from attsync_verify.core.network import named_topology
    >>> R = so3.exp(np.array([[0.0, 0.0, 0.0], [0.0, 0.0, np.pi]]))  # antipodal pair: an equilibrium
    >>> float(residual24(R, named_topology("path:2"))) < 1e-15
    True
    """
    R = _check_R(R)

    pairs = (network.src, network.dst)
    return blockwise(R, lambda b: eq24_residual(b, pairs, network.n), 2 * network.src.size * 9 + network.n * 3)


def _valid_prefix(x: FloatArray) -> int:
    """Number of leading samples before the first non-finite one (a diverged run is NaN after)."""
    bad = ~np.isfinite(x)
    return int(np.argmax(bad)) if bad.any() else x.size


@dataclass(frozen=True)
class AssumptionReport:
    """Theorem 2's assumption along one trajectory (:func:`assess_assumption`).

    Attributes
    ----------
    min_margin : min over samples and pairs ``i != l`` of ``lambda_min(R_l^T R_i + R_i^T R_l)`` (None: no
        finite sample).
    worst_pair : 1-based ``(i, l)`` of that minimum.  worst_time : its time.  worst_angle_deg : that pair's
        relative angle.
    held_throughout : margin > 0 at every sample.
    first_failure_time, last_failure_time : None if it never fails.
    failure_duration : total length of the sampling intervals that start with margin <= 0.
    margin_final : the margin at the last finite sample.
    holds : ``"always"``, ``"eventually"`` (fails, then holds from ``last_failure_time`` to the end),
        ``"fails-at-end"`` (holds at some samples, fails at the last) or ``"never"`` (fails at every sample).
    samples : finite samples.
    """

    min_margin: float | None
    worst_pair: tuple[int, int] | None
    worst_time: float | None
    worst_angle_deg: float | None
    held_throughout: bool
    first_failure_time: float | None
    last_failure_time: float | None
    failure_duration: float | None
    margin_final: float | None
    holds: str
    samples: int

    def as_dict(self) -> dict[str, Any]:
        """The plain form (the keys and order of :func:`assumption_report`; ``worst_pair`` a list)."""
        d = asdict(self)
        d["worst_pair"] = None if self.worst_pair is None else list(self.worst_pair)
        return d


@dataclass(frozen=True)
class SyncReport:
    """Synchronization and equilibrium verdicts of one trajectory (:func:`assess_sync`; module docstring).

    ``state`` is ``synchronized`` | ``equilibrium`` | ``unsettled`` | ``diverged``; the maxima are over the
    final window (None for a diverged run); ``edge_angles_deg_final`` has one angle per edge, in
    ``network.edges`` order; ``edges`` are 1-based.
    """

    edges: tuple[tuple[int, int], ...]
    definition: str
    synchronized: bool
    settled: bool
    settled_unsynchronized: bool
    state: str
    max_edge_angle_deg: float | None
    max_omega: float | None
    residual24: float | None
    edge_angles_deg_final: tuple[float, ...]
    final_time: float

    def as_dict(self) -> dict[str, Any]:
        """The plain form (the keys and order of :func:`sync_report`; lists for tuples)."""
        d = asdict(self)
        d["edges"] = [list(e) for e in self.edges]
        d["edge_angles_deg_final"] = list(self.edge_angles_deg_final)
        return d


@dataclass(frozen=True)
class RunAnalysis:
    """The assumption and the synchronization verdict of one run (:func:`analyse_run`)."""

    assumption: AssumptionReport
    sync: SyncReport

    def as_dict(self) -> dict[str, Any]:
        return {"assumption": self.assumption.as_dict(), "sync": self.sync.as_dict()}


def assess_assumption(t: ArrayLike, R: ArrayLike) -> AssumptionReport:
    """The assumption's margin along one trajectory, over all pairs, in O(n) memory per sample.

    The values are exactly those of :func:`pair_margins` (the same formula, bit for bit), but
    the (n, n) matrix is never formed: :func:`attsync_verify.analysis.margins.assumption_minima`
    bounds each sample in O(n) and evaluates pairs only where the bound is inconclusive.

    Parameters
    ----------
    t : array_like, shape (S,)
        sample times.
    R : array_like, shape (S, n, 3, 3)
        attitudes.

    Returns
    -------
    AssumptionReport

    Examples
    --------
    >>> z = np.array([0.0, 0.0, 1.0])
    >>> R = np.stack([so3.exp(np.outer([0.0, 1.0, 2.0], z)), so3.exp(np.outer([0.0, 0.1, 0.2], z))])
    >>> rep = assess_assumption([0.0, 1.0], R)
    >>> rep.holds, rep.worst_pair, round(rep.worst_angle_deg, 6)
    ('eventually', (1, 3), 114.591559)
    """
    t = np.asarray(t, dtype=np.float64)
    R = _check_R(R)
    mins = assumption_minima(R)
    S = mins["samples"]
    if S == 0:
        return AssumptionReport(min_margin=None, worst_pair=None, worst_time=None, worst_angle_deg=None,
                                held_throughout=False, first_failure_time=None, last_failure_time=None,
                                failure_duration=None, margin_final=None, holds="never", samples=0)
    fail = mins["fails"]
    dts = np.diff(t[:S])
    if not fail.any():
        holds = "always"
    elif fail.all():
        holds = "never"
    elif fail[-1]:
        holds = "fails-at-end"
    else:
        holds = "eventually"
    m = float(mins["min_margin"])
    i, l = mins["worst_pair"]  # noqa: E741  (l is the paper's second body index)
    return AssumptionReport(
        min_margin=m,
        worst_pair=(int(i) + 1, int(l) + 1),
        worst_time=float(t[mins["worst_sample"]]),
        worst_angle_deg=float(np.degrees(np.arccos(np.clip(m / 2.0, -1.0, 1.0)))),
        held_throughout=bool(not fail.any()),
        first_failure_time=float(t[int(np.argmax(fail))]) if fail.any() else None,
        last_failure_time=float(t[S - 1 - int(np.argmax(fail[::-1]))]) if fail.any() else None,
        failure_duration=float(np.sum(dts * fail[:-1])) if fail.any() else 0.0,
        margin_final=float(mins["margin_final"]),
        holds=holds,
        samples=S,
    )


def assumption_report(t: ArrayLike, R: ArrayLike) -> dict[str, Any]:
    """:func:`assess_assumption` as plain data: ``min_margin``, ``worst_pair`` (1-based ``[i, l]``),
    ``worst_time``, ``worst_angle_deg``, ``held_throughout``, ``first_failure_time``, ``last_failure_time``,
    ``failure_duration``, ``margin_final``, ``holds`` and ``samples`` (see :class:`AssumptionReport`).

    Examples
    --------
    >>> z = np.array([0.0, 0.0, 1.0])
    >>> R = np.stack([so3.exp(np.outer([0.0, 1.0, 2.0], z)), so3.exp(np.outer([0.0, 0.1, 0.2], z))])
    >>> rep = assumption_report([0.0, 1.0], R)
    >>> rep["holds"], rep["worst_pair"], round(rep["worst_angle_deg"], 6)
    ('eventually', [1, 3], 114.591559)
    """
    return assess_assumption(t, R).as_dict()


def assess_sync(t: ArrayLike, R: ArrayLike, w: ArrayLike, network: Network, *,
                criteria: SyncCriteria = DEFAULT_CRITERIA, status: str = "ok") -> SyncReport:
    """Synchronization and equilibrium verdicts of one trajectory (module docstring).

    Parameters
    ----------
    t : (S,) times.  R : (S, n, 3, 3).  w : (S, n, 3).  network : the run's graph.
    criteria : thresholds.  status : the simulator's status (``"diverged"`` is never synchronized).

    Returns
    -------
    SyncReport
    """
    t = np.asarray(t, dtype=np.float64)
    R = _check_R(R)
    w = np.asarray(w, dtype=np.float64)
    om = np.linalg.norm(w, axis=-1).max(axis=-1)
    S = min(_valid_prefix(om), _valid_prefix(R.reshape(R.shape[0], -1).sum(axis=-1)))
    edges = tuple((int(a), int(b)) for a, b in network.edge_labels())
    definition = criteria.describe()
    if status != "ok" or S < t.size or S == 0:
        last = max(S - 1, 0)
        ang = np.degrees(edge_angles(R[last], network)) if S else np.full(network.n_edges, np.nan)
        return SyncReport(edges=edges, definition=definition, synchronized=False, settled=False,
                          settled_unsynchronized=False, state="diverged", max_edge_angle_deg=None, max_omega=None,
                          residual24=None, edge_angles_deg_final=tuple(float(a) for a in ang),
                          final_time=float(t[last]))
    sel = t >= t[-1] - criteria.window - 1e-9
    ang = np.degrees(edge_angles(R[sel], network))  # (W, E)
    res = residual24(R[sel], network)
    a_max = float(ang.max())
    o_max = float(om[sel].max())
    r_max = float(res.max())
    sync = a_max < criteria.eps_angle_deg and o_max < criteria.eps_omega
    settled = o_max < criteria.eps_omega and r_max < criteria.eps_residual
    unsync_eq = settled and not sync and a_max >= criteria.eps_angle_deg
    state = "synchronized" if sync else "equilibrium" if unsync_eq else "unsettled"
    return SyncReport(edges=edges, definition=definition, synchronized=bool(sync), settled=bool(settled),
                      settled_unsynchronized=bool(unsync_eq), state=state, max_edge_angle_deg=a_max, max_omega=o_max,
                      residual24=r_max, edge_angles_deg_final=tuple(float(a) for a in ang[-1]),
                      final_time=float(t[-1]))


def sync_report(t: ArrayLike, R: ArrayLike, w: ArrayLike, network: Network, *,
                criteria: SyncCriteria = DEFAULT_CRITERIA, status: str = "ok") -> dict[str, Any]:
    """:func:`assess_sync` as plain data: ``edges``, ``definition``, ``synchronized``, ``settled``,
    ``settled_unsynchronized``, ``state``, ``max_edge_angle_deg``, ``max_omega``, ``residual24``,
    ``edge_angles_deg_final`` and ``final_time`` (see :class:`SyncReport`)."""
    return assess_sync(t, R, w, network, criteria=criteria, status=status).as_dict()


def analyse_run(t: ArrayLike, R: ArrayLike, w: ArrayLike, network: Network, *, status: str = "ok",
                criteria: SyncCriteria = DEFAULT_CRITERIA) -> RunAnalysis:
    """Assumption margin and synchronization verdict of one run (typed)."""
    return RunAnalysis(assumption=assess_assumption(t, R),
                       sync=assess_sync(t, R, w, network, criteria=criteria, status=status))


def analyse_arrays(t: ArrayLike, R: ArrayLike, w: ArrayLike, network: Network, *, status: str = "ok",
                   criteria: SyncCriteria = DEFAULT_CRITERIA) -> dict[str, Any]:
    """:func:`analyse_run` as plain data: ``{"assumption": ..., "sync": ...}``."""
    return analyse_run(t, R, w, network, status=status, criteria=criteria).as_dict()


def analyse(traj: Trajectory, *, criteria: SyncCriteria = DEFAULT_CRITERIA) -> dict[str, Any] | list:
    """:func:`analyse_arrays` of a :class:`~attsync_verify.sim.simulate.Trajectory` (a list per batch axis)."""
    if traj.batch_shape:
        return [analyse(run, criteria=criteria) for run in traj]
    return analyse_arrays(traj.t, traj.R, traj.w, traj.network, status=str(traj.status), criteria=criteria)


def simulate_json_object(traj: Trajectory, *, criteria: SyncCriteria = DEFAULT_CRITERIA) -> dict[str, Any]:
    """The ``theorem2`` object of ``simulate --json`` for a single-run trajectory."""
    a = analyse_run(traj.t, traj.R, traj.w, traj.network, status=str(traj.status), criteria=criteria)
    asm, syn = a.assumption, a.sync
    return {
        "assumption_min_margin": asm.min_margin,
        "worst_pair": None if asm.worst_pair is None else list(asm.worst_pair),
        "worst_time": asm.worst_time,
        "assumption_held_throughout": asm.held_throughout,
        "assumption_holds": asm.holds,
        "first_failure_time": asm.first_failure_time,
        "failure_duration": asm.failure_duration,
        "synchronized": syn.synchronized,
        "settled_unsynchronized": syn.settled_unsynchronized,
        "state": syn.state,
        "residual24_final_window": syn.residual24,
        "edges": [list(e) for e in syn.edges],
        "edge_angles_deg_final": list(syn.edge_angles_deg_final),
        "definition": syn.definition,
    }
