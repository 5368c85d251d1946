"""Evidence for cyclic graphs: twisted equilibria (exact), their stability, basins of synchronization,
and a catalogue of the unsynchronized equilibria the bounded searches find.

Kinds (what each level runs):

- ``twisted_proof``: the sympy proof that twisted ring states are equilibria (every level).
- ``twisted_classification``: ``ring:3, 4, 5``, every winding, ``T in {0.5, 1, 2, 4}``, paper's gains
  under the rule, with certificates (ball-arithmetic Krawczyk root for an unstable state, an
  argument-principle count for a stable one): the same at every level (it decides a verdict).
- ``twisted_table``: every ``q`` on ``ring:3..12`` (:data:`TABLE_LEVELS`: ``T in {0.5, 1}`` at the quick and
  default levels, ``{0.5, 1, 2, 4}`` at the thorough level (T = 4 needs the highest collocation order),
  where every abscissa is also re-checked at collocation order N + 8).
- ``basins``: Haar-random starts (rest history, zero velocity, rule gains), ONE batched
  simulate call per ``(n, T)`` (:data:`BASIN_LEVELS`: ``ring:{3, 6, 9, 12}`` with 8 starts (quick),
  ``ring:3..12`` with 12 (default) or 200 (thorough)), ``T in {0.5, 1, 2}``; ``t_end`` 100 / 150 / 300 s by
  delay, ``dt = 0.1``; the starts of ``(n, T)`` come from the stream :func:`basin_stream`.
- ``equilibrium_catalogue``: the settled unsynchronized runs of ``search_rings`` and
  ``search_cyclic`` (re-simulated in one batched call per graph and delay), polished to exact
  equilibria, canonicalised up to global rotation and relabelling, with their spectra.

The search rows and cases are read in ONE place, :func:`settled_runs` (the adapter to
:mod:`attsync_verify.search`'s rows).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import asdict, dataclass, replace
from fractions import Fraction
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ...analysis import certified as ce
from ...analysis.equilibria import canonical_form, polish_equilibrium, twist_of, twisted_state, unit_axis
from ...analysis.equilibrium_stability import equilibrium_spectrum, twisted_spectrum
from ...analysis.theorem2 import DEFAULT_CRITERIA, SyncCriteria, pair_margins, sync_report
from ...core import so3
from ...core.system import System
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind, FrozenDict, freeze
from .searches import BoundedSearch, case_system
from .stability import paper_on, record_as

__all__ = ["TWISTED_DELAYS", "BASIN_DELAYS", "TABLE_LEVELS", "BASIN_LEVELS", "TwistedProof", "KrawczykCertificate",
           "CountCertificate", "RankCertificate", "TwistedRow", "TwistedTable", "BasinRow", "BasinPool",
           "BasinSettings", "Basins", "SearchCase", "SettledRun", "CatalogueEntry", "Catalogue", "wilson",
           "pool_basins", "basin_stream", "basin_run", "twisted_row", "twisted_certificate", "kernel_lemma",
           "Ring4Run", "Ring4Nonlinear", "ring4_curve_state", "ring4_runs", "RING4_CURVE",
           "final_state",
           "settled_runs", "catalogue_entry", "KINDS"]

TWISTED_DELAYS = (0.5, 1.0, 2.0, 4.0)
BASIN_DELAYS = (0.5, 1.0, 2.0)
BASIN_T_END = {0.5: 100.0, 1.0: 150.0, 2.0: 300.0}
BASIN_DT = 0.1


def wilson(k: int, n: int, z: float = 1.959963984540054) -> tuple[float, float]:
    """Wilson score 95% interval for ``k`` successes in ``n`` trials.

    Examples
    --------
    >>> [round(x, 4) for x in wilson(8, 10)]
    [0.4902, 0.9433]
    >>> [round(x, 4) for x in wilson(8, 16)], wilson(0, 0)
    ([0.28, 0.72], (0.0, 1.0))
    """
    if n == 0:
        return (0.0, 1.0)
    p = k / n
    den = 1 + z * z / n
    c = (p + z * z / (2 * n)) / den
    h = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return (max(0.0, float(c - h)), min(1.0, float(c + h)))


# ---------------------------------------------------------------- twisted states

@dataclass(frozen=True)
class TwistedProof:
    """The sympy proof that twisted ring states are equilibria: its verdict (``proved`` when every residual
    is exactly 0, else ``inconclusive``), its statement, and the whole record as plain data (its steps and
    residuals, for a claim's details)."""

    verdict: str
    statement: str
    record: FrozenDict

    @classmethod
    def from_record(cls, record: Mapping[str, Any]) -> TwistedProof:
        return record_as(cls, record, record=freeze(dict(record)))


@dataclass(frozen=True)
class KrawczykCertificate:
    """An unstable verdict certified: a Krawczyk box (ball arithmetic) holding exactly one root, with
    ``Re s >= re_lower > 0`` when ``certified``."""

    kind: str
    certified: bool
    enclosure: tuple[float, float, float, float] | None   # (re_lo, re_hi, im_lo, im_hi)
    re_lower: float | None

    def as_json(self) -> dict:
        return {**asdict(self), "enclosure": None if self.enclosure is None else list(self.enclosure)}


@dataclass(frozen=True)
class CountCertificate:
    """A stable verdict certified: the argument principle counts the roots in ``Re s >= -delta`` (``delta`` is
    half the abscissa's size) and finds only those in the square of half-width ``delta / 2`` around 0, as many
    there, block by block, as the exact nullity of ``Delta(0)`` (``nullity``: the structural kernel of the
    state, :func:`~attsync_verify.analysis.certified.twisted_nullity`, resting on the sympy lemma whose verdict
    is ``kernel_lemma``), so the roots at 0 are exactly the symmetry zeros, semisimple
    (:func:`~attsync_verify.analysis.certified.certify_at_nullity`). ``axis``: the one twist axis certified."""

    kind: str
    certified: bool
    delta: float
    zeros_in_half_plane: int | None
    zeros_at_origin: int | None
    segments: int
    nullity: int
    origin_per_block: tuple[int | None, ...]
    kernel_lemma: str
    axis: tuple[float, ...]
    reason: str | None

    def as_json(self) -> dict:
        return {**asdict(self), "origin_per_block": list(self.origin_per_block), "axis": list(self.axis)}


@dataclass(frozen=True)
class RankCertificate:
    """A degenerate verdict certified: the exact rational nullity of ``Delta(0)`` exceeds the symmetry
    directions (``nullity`` None when ``Delta(0)`` is not exact)."""

    kind: str
    nullity: int | None
    certified: bool

    def as_json(self) -> dict:
        return asdict(self)


Certificate = KrawczykCertificate | CountCertificate | RankCertificate


@dataclass(frozen=True)
class TwistedRow:
    """The spectrum of ``twisted:q`` on ``ring:n`` (axis ``e_z``) at the paper's gains under the rule, delay
    ``delay``: the verdict (``stable`` | ``unstable`` | ``degenerate``), the abscissa and its error estimate,
    the rightmost root (re, im), the zero roots (those of the symmetry and the extra ones, with reasons) and,
    when certified, the certificate of the verdict."""

    n: int
    q: int
    delay: float
    edge_angle_deg: float
    spectral_abscissa: float
    error_estimate: float
    verdict: str
    rightmost_root: tuple[float, float] | None
    zero_roots: int
    symmetry_zero_roots: int
    extra_zero_roots: int
    zero_root_reasons: tuple[FrozenDict, ...]
    certificate: Certificate | None = None

    def as_json(self) -> dict:
        """The row as plain data (the keys of a claim's details; ``certificate`` only when there is one)."""
        out = {"n": self.n, "q": self.q, "delay": self.delay, "edge_angle_deg": self.edge_angle_deg,
               "spectral_abscissa": self.spectral_abscissa, "error_estimate": self.error_estimate,
               "verdict": self.verdict, "rightmost_root": None if self.rightmost_root is None else
               list(self.rightmost_root), "zero_roots": self.zero_roots,
               "symmetry_zero_roots": self.symmetry_zero_roots, "extra_zero_roots": self.extra_zero_roots,
               "zero_root_reasons": [dict(r) for r in self.zero_root_reasons]}
        if self.certificate is not None:
            out["certificate"] = self.certificate.as_json()
        return out


@dataclass(frozen=True)
class TwistedTable:
    """Rows (one per ring, winding and delay) of twisted-state spectra (twist axis ``e_z``); ``delays`` and ``ns``
    run; ``kernel_lemma``: the record of the sympy lemma on the kernel of ``Delta(0)`` the stable certificates
    rest on."""

    rows: tuple[TwistedRow, ...]
    delays: tuple[float, ...]
    ns: tuple[int, ...]
    kernel_lemma: FrozenDict | None = None   # the sympy lemma the stable certificates rest on (when certified)

    def at(self, n: int, q: int, delay: float) -> TwistedRow | None:
        """The row of ``twisted:q`` on ``ring:n`` at ``delay`` (None when the table has none)."""
        return next((r for r in self.rows if (r.n, r.q, r.delay) == (n, q, float(delay))), None)

    @property
    def states(self) -> tuple[tuple[int, int], ...]:
        """Every ``(n, q)`` of the table, sorted."""
        return tuple(sorted({(r.n, r.q) for r in self.rows}))

    @property
    def stable_states(self) -> tuple[tuple[int, int], ...]:
        """The ``(n, q)`` found stable at some delay of the table, sorted."""
        return tuple(sorted({(r.n, r.q) for r in self.rows if r.verdict == "stable"}))


def kernel_lemma() -> FrozenDict:
    """The sympy lemma behind :func:`~attsync_verify.analysis.certified.twisted_nullity` (its record)."""
    from ...analysis.symbolic.equilibria import twisted_kernel_proof  # sympy: imported where it is used

    return freeze(twisted_kernel_proof())


def _certificate(system: System, q: int, spectrum: Mapping[str, Any], axis: ArrayLike,
                 lemma: Mapping[str, Any] | None) -> Certificate:
    ax = np.asarray(axis, dtype=float).tolist()
    blocks = ce.ball_blocks(system, twisted={"q": q, "axis": ax})
    verdict = spectrum["verdict"]
    if verdict == "unstable":
        r0 = spectrum["rightmost_roots"][0]
        k = ce.certify_root(blocks, complex(r0["re"], r0["im"]))
        enc = k.get("enclosure")
        return KrawczykCertificate(kind="krawczyk", certified=bool(k["certified"] and k["re_lower"] > 0),
                                   enclosure=None if enc is None else tuple(enc), re_lower=k.get("re_lower"))
    if verdict == "stable":
        c = ce.certify_at_nullity(blocks, spectrum["spectral_abscissa"], ce.twisted_nullity(system.n, q))
        lemma = kernel_lemma() if lemma is None else lemma
        proved = lemma["verdict"] == "proved"
        # the lemma's kernel is exact for a rotation about a unit axis: the binary64 axis the blocks use must be
        # exactly of norm 1 (a coordinate axis is), else E is not a rotation and a zero root may move off 0
        unit = unit_axis(ax)
        exact_unit = sum(Fraction(float(x)) ** 2 for x in unit) == 1
        why = c["reason"] if not c["certified"] else None if proved and exact_unit else (
            "the lemma on the kernel of Delta(0) is not proved" if not proved else
            f"the binary64 axis {unit.tolist()} is not exactly of norm 1: the lemma's exact kernel does not apply")
        return record_as(CountCertificate, c, certified=bool(c["certified"] and proved and exact_unit),
                         kernel_lemma=lemma["verdict"], origin_per_block=tuple(c["origin_per_block"]),
                         axis=tuple(float(x) for x in ax), reason=why)
    # degenerate: an exact kernel of Delta(0) beyond the symmetry directions
    nullity = ce.exact_nullity_at_zero(blocks)
    return RankCertificate(kind="exact rank of Delta(0)", nullity=nullity,
                           certified=bool(nullity is not None and nullity > spectrum["zero_roots"]["symmetry"]))


def twisted_certificate(system: System, q: int, spectrum: Mapping[str, Any], axis: ArrayLike = (0.0, 0.0, 1.0), *,
                        lemma: Mapping[str, Any] | None = None) -> dict:
    """A ball-arithmetic certificate of the verdict of ``spectrum`` (from
    :func:`~attsync_verify.analysis.equilibrium_stability.twisted_spectrum` of ``twisted:q`` about ``axis``):
    a Krawczyk enclosure of the rightmost root when unstable, an argument-principle count of the roots in
    ``Re s >= abscissa / 2`` when stable (the roots in the small square around 0 as many as the exact nullity of
    ``Delta(0)``), the exact rank of ``Delta(0)`` when degenerate (plain data). It covers the one twist axis
    ``axis``: with anisotropic inertias other axes have other spectra.

    Needs the exact Fourier split (:func:`~attsync_verify.analysis.certified.ball_blocks`: a ring in label
    order with equal bodies); raises ConfigError otherwise.

    Parameters
    ----------
    system : System
    q : int
        the winding.
    spectrum : dict
        the spectrum record of ``twisted:q`` about ``axis``.
    axis : (3,)
        the twist axis (default ``e_z``).
    lemma : the record of :func:`kernel_lemma` (computed here when not given).

    Returns
    -------
    dict
        ``kind`` (``krawczyk`` | ``argument principle`` | ``exact rank of Delta(0)``), ``certified`` and the
        enclosure, the root count or the nullity.

    Examples
    --------
    >>> from attsync_verify.analysis.equilibrium_stability import twisted_spectrum
    >>> s = paper_on("ring:3", 1.0, K_D="theorem1")
    >>> c = twisted_certificate(s, 1, twisted_spectrum(s, 1, count=1))
    >>> c["kind"], c["certified"]
    ('krawczyk', True)
    """
    return _certificate(system, q, spectrum, axis, lemma).as_json()


def twisted_row(n: int, q: int, delay: float, *, certify: bool = False, recheck: bool = True,
                lemma: Mapping[str, Any] | None = None) -> TwistedRow:
    """The spectrum of ``twisted:q`` on ``ring:n`` at the paper's gains under the rule.

    ``certify``: add a ball-arithmetic certificate (a Krawczyk enclosure of the rightmost root when
    unstable, an argument-principle count when stable); ``recheck``: the error estimate from a
    second collocation order (N + 8).

    Examples
    --------
    >>> twisted_row(5, 1, 1.0).verdict
    'stable'
    """
    system = paper_on(f"ring:{n}", delay, K_D="theorem1")
    out = twisted_spectrum(system, q, count=2, recheck=recheck)
    roots, zero = out["rightmost_roots"], out["zero_roots"]
    r0 = roots[0] if roots else None
    return TwistedRow(
        n=n, q=q, delay=float(delay), edge_angle_deg=360.0 * q / n, spectral_abscissa=out["spectral_abscissa"],
        error_estimate=out["error_estimate"], verdict=out["verdict"],
        rightmost_root=None if r0 is None else (r0["re"], r0["im"]), zero_roots=zero["count"],
        symmetry_zero_roots=zero["symmetry"], extra_zero_roots=zero["extra"],
        zero_root_reasons=tuple(freeze(dict(r)) for r in zero["reasons"]),
        certificate=_certificate(system, q, out, (0.0, 0.0, 1.0), lemma) if certify and r0 is not None else None)


def _twisted_rows(ns: tuple[int, ...], delays: tuple[float, ...], *, certify: bool,
                  progress: Callable[[float], None], recheck: bool = True,
                  lemma: Mapping[str, Any] | None = None) -> tuple[TwistedRow, ...]:
    todo = [(n, q, T) for T in delays for n in ns for q in range(1, n) if 2 * q < n]
    rows = []
    for k, (n, q, T) in enumerate(todo):
        rows.append(twisted_row(n, q, T, certify=certify, recheck=recheck, lemma=lemma))
        progress((k + 1) / len(todo))
    return tuple(rows)


def compute_proof(budget: Budget, progress: Callable[[float], None]) -> TwistedProof:
    del budget, progress  # one exact proof, the same at every level
    from ...analysis.symbolic.equilibria import twisted_equilibrium_proof

    return TwistedProof.from_record(twisted_equilibrium_proof())


def compute_classification(budget: Budget, progress: Callable[[float], None]) -> TwistedTable:
    del budget  # the same at every level: it decides a verdict
    ns = (3, 4, 5)
    lemma = kernel_lemma()
    return TwistedTable(rows=_twisted_rows(ns, TWISTED_DELAYS, certify=True, progress=progress, lemma=lemma),
                        delays=TWISTED_DELAYS, ns=ns, kernel_lemma=lemma)


@dataclass(frozen=True)
class TableLevel:
    """The delays of the ``twisted_table`` evidence at one level, and whether each abscissa is re-checked at
    collocation order N + 8."""

    delays: tuple[float, ...]
    recheck: bool


#: Per budget level: the delays of the twisted table and the re-check at order N + 8.
TABLE_LEVELS = {"quick": TableLevel((0.5, 1.0), False), "default": TableLevel((0.5, 1.0), False),
                "thorough": TableLevel(TWISTED_DELAYS, True)}


def compute_table(budget: Budget, progress: Callable[[float], None]) -> TwistedTable:
    ns = tuple(range(3, 13))
    level = budget.pick(TABLE_LEVELS)
    return TwistedTable(rows=_twisted_rows(ns, level.delays, certify=False, progress=progress, recheck=level.recheck),
                        delays=level.delays, ns=ns)


# ---------------------------------------------------------------- ring:4's twisted state, nonlinearly

#: ring:4's twisted state (90 deg edges) is degenerate; these rest states tend to it as t -> 0 from below:
#: edge angles (90 + t, 90 + t, 90 + t, 90 - 3 t) deg-equivalent, t in rad (the curve of :func:`ring4_curve_state`)
RING4_CURVE = (-0.04, -0.02, -0.01)
RING4_T_END = 600.0
RING4_DT = 0.05
#: a run "leaves" the twisted state when some edge is this far from 90 deg
RING4_LEAVE_DEG = 10.0


def ring4_curve_state(t: float) -> NDArray[np.float64]:
    """The rest state of ``ring:4`` about ``e_z`` with edge angles ``pi/2 + (t, t, t, -3 t)`` (on the curve into the
    twisted state ``twisted:1``, which it is at ``t = 0``), ``(4, 3, 3)``.

    Its potential ``k_P sum_edges (1 - cos angle)`` is ``4 k_P + 4 k_P sin(t)^3`` exactly
    (``1 - cos(pi/2 + x) = 1 + sin x`` and ``3 sin t - sin 3t = 4 sin^3 t``): below the twisted state's for t < 0.

    Examples
    --------
    >>> from attsync_verify.core.metrics import edge_angles
    >>> from attsync_verify.core.network import named_topology
    >>> np.round(np.degrees(edge_angles(ring4_curve_state(0.0), named_topology("ring:4"))), 9) + 0.0
    array([90., 90., 90., 90.])
    """
    d = np.pi / 2 + np.array([t, t, t, -3.0 * t])
    theta = np.concatenate([[0.0], np.cumsum(d)[:3]])
    return so3.exp(np.outer(theta, [0.0, 0.0, 1.0]))


@dataclass(frozen=True)
class Ring4Run:
    """A rest-history run from :func:`ring4_curve_state` at ``t`` (delay ``delay``, rule gains): how far it starts
    from the twisted state (largest edge deviation from 90 deg), its potential drop below it (measured on the
    start, and the closed form ``4 k_P sin^3 t``), when it leaves (an edge :data:`RING4_LEAVE_DEG` from 90 deg;
    None if never by ``t_end``) and where it ends."""

    delay: float
    t: float
    start_deviation_deg: float
    potential_drop: float
    potential_drop_closed_form: float
    leaves_at: float | None
    state: str
    synchronized: bool
    t_end: float
    dt: float

    def as_json(self) -> dict:
        return asdict(self)


@dataclass(frozen=True)
class Ring4Nonlinear:
    """The runs from the curve into ring:4's twisted state, per delay and point of the curve, and the settings."""

    runs: tuple[Ring4Run, ...]
    delays: tuple[float, ...]
    curve: tuple[float, ...]
    k_P: float


def ring4_runs(delays: tuple[float, ...] = TWISTED_DELAYS, curve: tuple[float, ...] = RING4_CURVE) -> Ring4Nonlinear:
    """One batched simulate call per delay from the rest states :func:`ring4_curve_state` (``t`` in ``curve``)."""
    from ...core.metrics import edge_angles

    runs = []
    kP = 0.0
    for T in delays:
        system = paper_on("ring:4", T, K_D="theorem1")
        kP = float(system.gains.k_P)
        R0 = np.stack([ring4_curve_state(t) for t in curve])
        tr = simulate(system, R0, np.zeros((len(curve), 4, 3)), history="rest", dt=RING4_DT, t_end=RING4_T_END,
                      sample_dt=1.0)
        U_star = kP * 4.0
        for b, t in enumerate(curve):
            dev = np.abs(np.degrees(edge_angles(tr.R[b], system.network)) - 90.0).max(axis=-1)
            out = dev > RING4_LEAVE_DEG
            verdict = sync_report(tr.t, tr.R[b], tr.w[b], system.network, status=tr.status[b])
            U0 = kP * float(so3.phi(np.swapaxes(R0[b, [1, 2, 3, 0]], -1, -2) @ R0[b]).sum())
            runs.append(Ring4Run(delay=float(T), t=float(t), start_deviation_deg=float(dev[0]),
                                 potential_drop=U0 - U_star,
                                 potential_drop_closed_form=float(4.0 * kP * np.sin(t) ** 3),
                                 leaves_at=float(tr.t[np.argmax(out)]) if out.any() else None,
                                 state=str(verdict["state"]), synchronized=bool(verdict["synchronized"]),
                                 t_end=RING4_T_END, dt=RING4_DT))
    return Ring4Nonlinear(runs=tuple(runs), delays=tuple(float(T) for T in delays), curve=tuple(curve), k_P=kP)


def compute_ring4(budget: Budget, progress: Callable[[float], None]) -> Ring4Nonlinear:
    del budget, progress  # the same at every level: it decides a verdict
    return ring4_runs()


# ---------------------------------------------------------------- basins

@dataclass(frozen=True)
class BasinLevel:
    """The rings and the starts per ``(n, T)`` of the ``basins`` evidence at one level."""

    ns: tuple[int, ...]
    samples: int


#: Per budget level: the ring sizes and the Haar-random starts per ring and delay.
BASIN_LEVELS = {"quick": BasinLevel((3, 6, 9, 12), 8), "default": BasinLevel(tuple(range(3, 13)), 12),
                "thorough": BasinLevel(tuple(range(3, 13)), 200)}


@dataclass(frozen=True)
class BasinRow:
    """``samples`` Haar-random starts on ``ring:n`` at delay ``delay``: how many synchronize, how many meet
    Theorem 2's assumption at t = 0 (and how many of those failing it synchronize), the final states, and
    Wilson 95% intervals."""

    n: int
    delay: float
    samples: int
    seed: int
    t_end: float
    dt: float
    synchronized: int
    assumption_at_t0: int
    failed_at_t0: int
    synchronized_failed_at_t0: int
    states: FrozenDict                 # final state -> count
    sync_wilson: tuple[float, float]
    assumption_wilson: tuple[float, float]

    @property
    def sync_fraction(self) -> float:
        return self.synchronized / self.samples

    @property
    def assumption_fraction(self) -> float:
        return self.assumption_at_t0 / self.samples

    def as_json(self) -> dict:
        return {**asdict(self), "states": dict(self.states), "sync_wilson": list(self.sync_wilson),
                "assumption_wilson": list(self.assumption_wilson)}


@dataclass(frozen=True)
class BasinPool:
    """Counts pooled over the basin rows, with Wilson 95% intervals (the fractions are None without starts)."""

    starts: int
    assumption_at_t0: int
    failed_at_t0: int
    synchronized_failed_at_t0: int
    synchronized: int
    assumption_fraction: float | None
    assumption_wilson: tuple[float, float]
    sync_given_failed: float | None
    sync_given_failed_wilson: tuple[float, float]

    def as_json(self) -> dict:
        return {**asdict(self), "assumption_wilson": list(self.assumption_wilson),
                "sync_given_failed_wilson": list(self.sync_given_failed_wilson)}


def pool_basins(rows: tuple[BasinRow, ...]) -> BasinPool:
    """Pooled counts and Wilson intervals over the basin rows.

    Examples
    --------
    >>> row = BasinRow(n=3, delay=1.0, samples=10, seed=0, t_end=150.0, dt=0.1, synchronized=8, assumption_at_t0=0,
    ...                failed_at_t0=10, synchronized_failed_at_t0=8, states=FrozenDict(), sync_wilson=(0.0, 1.0),
    ...                assumption_wilson=(0.0, 1.0))
    >>> pool_basins((row,)).sync_given_failed
    0.8
    """
    N = sum(r.samples for r in rows)
    held = sum(r.assumption_at_t0 for r in rows)
    failed = sum(r.failed_at_t0 for r in rows)
    sf = sum(r.synchronized_failed_at_t0 for r in rows)
    return BasinPool(starts=N, assumption_at_t0=held, failed_at_t0=failed, synchronized_failed_at_t0=sf,
                     synchronized=sum(r.synchronized for r in rows), assumption_fraction=held / N if N else None,
                     assumption_wilson=wilson(held, N), sync_given_failed=sf / failed if failed else None,
                     sync_given_failed_wilson=wilson(sf, failed))


@dataclass(frozen=True)
class BasinSettings:
    """What the basin runs were: rings, delays, starts per ring and delay, the seed, horizons, step, history,
    initial conditions, gains and the synchronization criteria."""

    ns: tuple[int, ...]
    delays: tuple[float, ...]
    samples: int
    seed: int
    t_end: FrozenDict                 # str(delay) -> horizon [s]
    dt: float
    history: str
    initial: str
    gains: str
    criteria: str

    def as_json(self) -> dict:
        return {**asdict(self), "ns": list(self.ns), "delays": list(self.delays), "t_end": dict(self.t_end)}


@dataclass(frozen=True)
class Basins:
    """One row per ``(n, T)``, the rows pooled, and the settings."""

    rows: tuple[BasinRow, ...]
    pooled: BasinPool
    settings: BasinSettings


def basin_stream(n: int, delay: float) -> str:
    """The name of the random stream of the basin starts on ``ring:n`` at ``delay`` (:meth:`Budget.rng`)."""
    return f"basins/ring:{n}/T={float(delay):g}"


def basin_run(n: int, delay: float, samples: int, seed: int, *, criteria: SyncCriteria = DEFAULT_CRITERIA) -> BasinRow:
    """``samples`` Haar-random starts on ``ring:n`` (rest history, w = 0, rule gains) in ONE batched
    simulate call; how many synchronize and how many meet Theorem 2's assumption at t = 0.

    The starts are drawn from the stream :func:`basin_stream` of the run seed ``seed``: the same for a replay.
    """
    system = paper_on(f"ring:{n}", delay, K_D="theorem1")
    R0 = so3.random_rotations(Budget(seed=seed).rng(basin_stream(n, delay)), (samples, n))
    t_end = BASIN_T_END.get(float(delay), 150.0)
    tr = simulate(system, R0, np.zeros((samples, n, 3)), history="rest", dt=BASIN_DT, t_end=t_end, sample_dt=0.5)
    iu = np.triu_indices(n, k=1)
    held0 = pair_margins(R0)[:, iu[0], iu[1]].min(axis=-1) > 0
    states, sync, sync_failed = [], 0, 0
    for b in range(samples):
        verdict = sync_report(tr.t, tr.R[b], tr.w[b], system.network, status=tr.status[b], criteria=criteria)
        states.append(verdict["state"])
        ok = bool(verdict["synchronized"])
        sync += ok
        sync_failed += ok and not held0[b]
    held = int(held0.sum())
    return BasinRow(n=n, delay=float(delay), samples=samples, seed=seed, t_end=t_end, dt=BASIN_DT,
                    synchronized=int(sync), assumption_at_t0=held, failed_at_t0=int(samples - held),
                    synchronized_failed_at_t0=int(sync_failed),
                    states=FrozenDict({s: states.count(s) for s in sorted(set(states))}),
                    sync_wilson=wilson(sync, samples), assumption_wilson=wilson(held, samples))


def compute_basins(budget: Budget, progress: Callable[[float], None]) -> Basins:
    level = budget.pick(BASIN_LEVELS)
    rows = []
    todo = [(n, T) for T in BASIN_DELAYS for n in level.ns]
    for k, (n, T) in enumerate(todo):
        rows.append(basin_run(n, T, level.samples, budget.seed))
        progress((k + 1) / len(todo))
    settings = BasinSettings(
        ns=level.ns, delays=BASIN_DELAYS, samples=level.samples, seed=budget.seed,
        t_end=FrozenDict({str(k): v for k, v in BASIN_T_END.items()}), dt=BASIN_DT, history="rest",
        initial="Haar-random attitudes, zero velocity", gains="paper's, K_D,i = T k_P |N_i| I",
        criteria=DEFAULT_CRITERIA.describe())
    return Basins(rows=tuple(rows), pooled=pool_basins(tuple(rows)), settings=settings)


# ---------------------------------------------------------------- the catalogue of the searches' equilibria

@dataclass(frozen=True)
class SearchCase:
    """A saved search case (``attsync-verify replay``; :func:`attsync_verify.search.make_case`): the fields the
    catalogue reads, and the case itself as plain data (``json``)."""

    graph: str
    delay: float
    dt: float
    t_end: float
    sample_dt: float
    history: str
    R0: NDArray[np.float64]
    w0: NDArray[np.float64]
    K_D_factor: float
    index: int
    seed: int
    json: FrozenDict

    @classmethod
    def from_json(cls, case: Mapping[str, Any]) -> SearchCase:
        """The fields of a case (a KeyError names a missing one)."""
        return record_as(cls, case, delay=float(case["system"]["delay"]), R0=np.asarray(case["R0"], dtype=float),
                         w0=np.asarray(case["w0"], dtype=float), json=freeze(dict(case)))

    @property
    def simulation_key(self) -> tuple:
        """Runs with the same key share one batched simulate call: graph, delay, step, horizon, history."""
        return (self.graph, self.delay, self.dt, self.t_end, self.history)


@dataclass(frozen=True)
class SettledRun:
    """A run of a bounded search that meets the rule and settled unsynchronized, as a replayable case."""

    search: str
    case: SearchCase


def settled_runs(search: BoundedSearch) -> list[SettledRun]:
    """The runs of ``search`` that meet the rule and settled at an unsynchronized state, with their cases."""
    return [SettledRun(search.name, SearchCase.from_json(search.case_of(r))) for r in search.runs
            if r.meets_rule and r.sync.settled_unsynchronized]


def _final_states(case: SearchCase, systems: System | list[System]) -> NDArray[np.float64]:
    tr = simulate(systems, case.R0, case.w0, history=case.history, dt=case.dt, t_end=case.t_end,
                  sample_dt=case.sample_dt)
    return tr.R[..., -1, :, :, :]


def final_state(case: Mapping[str, Any], systems: System | None = None) -> NDArray[np.float64]:
    """The attitudes at ``t_end`` of a saved search case (re-simulated at its own dt and history), ``(n, 3, 3)``."""
    return _final_states(SearchCase.from_json(case), case_system(case) if systems is None else systems)


@dataclass(frozen=True)
class CatalogueEntry:
    """A distinct unsynchronized equilibrium (up to global rotation and relabelling), polished from the end
    state of a search run: its graph, kind (``twisted q=..`` with its body-frame ``axis``, or ``other``), the
    canonical edge angles and signature, the polished attitudes, the run it came from; with ``spectrum``, its
    spectral abscissa, verdict and zero roots; ``runs`` and ``searches`` count the runs that reached it, and
    ``case`` is the first one's case (plain data)."""

    graph: str
    kind: str
    axis: tuple[float, ...] | None
    signature: tuple[float, ...]
    edge_angles_deg: tuple[float, ...]
    max_edge_angle_deg: float
    relabelling: tuple[int, ...]
    R_canonical: NDArray[np.float64]
    residual: float
    polish_distance: float
    delay: float
    K_D_factor: float
    index: int
    search_seed: int
    R_polished: NDArray[np.float64]
    spectral_abscissa: float | None = None
    verdict: str | None = None
    zero_roots: int | None = None
    extra_zero_roots: int | None = None
    runs: int = 1
    searches: tuple[str, ...] = ()
    case: FrozenDict | None = None


def catalogue_entry(case: SearchCase, R_end: ArrayLike, *, spectrum: bool = True) -> CatalogueEntry | None:
    """Polish, canonicalise and (``spectrum``) analyse one settled unsynchronized end state (None when it
    does not polish to an equilibrium)."""
    system = case_system(case.json)
    pol = polish_equilibrium(R_end, system.network)
    if not pol["converged"]:
        return None
    R = pol["R"]
    can = canonical_form(R, system.network)
    tw = twist_of(R, system.network)
    entry = CatalogueEntry(
        graph=case.graph, kind="other" if tw is None else f"twisted q={tw['q']}",
        axis=None if tw is None else tuple(tw["axis"]), signature=tuple(can["signature"]),
        edge_angles_deg=tuple(can["edge_angles_deg"]), max_edge_angle_deg=can["max_edge_angle_deg"],
        relabelling=tuple(can["relabelling"]), R_canonical=freeze(np.asarray(can["R"])), residual=pol["residual"],
        polish_distance=pol["distance"], delay=system.delay, K_D_factor=case.K_D_factor, index=case.index,
        search_seed=case.seed, R_polished=freeze(np.asarray(R)))
    if not spectrum:
        return entry
    if tw is not None and tw["order"] == list(range(system.n)):
        spec = equilibrium_spectrum(system, twisted_state(system.n, tw["q"], tw["axis"]),
                                    twisted={"q": tw["q"], "axis": tw["axis"]}, count=2)
    else:
        spec = equilibrium_spectrum(system, R, count=2, tol=1e-9)
    zero = spec["zero_roots"]
    return replace(entry, spectral_abscissa=spec["spectral_abscissa"], verdict=spec["verdict"],
                   zero_roots=zero["count"], extra_zero_roots=zero["extra"])


@dataclass(frozen=True)
class Catalogue:
    """Distinct unsynchronized equilibria found by the searches (canonical forms with spectra), sorted by
    graph and signature; ``runs_considered`` settled runs were polished."""

    entries: tuple[CatalogueEntry, ...]
    runs_considered: int


def compute_catalogue(budget: Budget, progress: Callable[[float], None], *, search_rings: BoundedSearch,
                      search_cyclic: BoundedSearch) -> Catalogue:
    del budget  # the searches' sizes set the catalogue's
    runs = settled_runs(search_rings) + settled_runs(search_cyclic)
    groups: dict[tuple, list[SettledRun]] = {}
    for run in runs:
        groups.setdefault(run.case.simulation_key, []).append(run)
    entries: dict[tuple, CatalogueEntry] = {}
    for g, items in enumerate(groups.values()):
        # one batched simulate call per graph, delay, step, horizon and history
        first = items[0].case
        batch = replace(first, R0=np.stack([r.case.R0 for r in items]), w0=np.stack([r.case.w0 for r in items]))
        ends = _final_states(batch, [case_system(r.case.json) for r in items])
        for b, run in enumerate(items):
            e = catalogue_entry(run.case, ends[b], spectrum=False)
            if e is None:
                continue
            sig = (e.graph, tuple(round(x, 1) for x in e.signature))
            if sig in entries:
                seen = entries[sig]
                entries[sig] = replace(seen, runs=seen.runs + 1,
                                       searches=tuple(sorted(set(seen.searches) | {run.search})))
                continue
            # the spectrum of the first run of each distinct equilibrium (at that run's gains and axis)
            full = catalogue_entry(run.case, e.R_polished)
            if full is not None:
                entries[sig] = replace(full, runs=1, searches=(run.search,), case=run.case.json)
        progress((g + 1) / max(1, len(groups)))
    ordered = sorted(entries.values(), key=lambda e: (e.graph, e.signature))
    return Catalogue(entries=tuple(ordered), runs_considered=len(runs))


KINDS = (
    EvidenceKind("twisted_proof", compute_proof, title="sympy proof: twisted ring states are equilibria", cost=1.0),
    EvidenceKind("twisted_classification", compute_classification,
                 title="twisted states on ring:3-5 with certified roots", cost=0.5),
    EvidenceKind("ring4_nonlinear", compute_ring4, title="runs from rest states on a curve into ring:4's twisted state",
                 cost=1.0),
    EvidenceKind("twisted_table", compute_table, title="spectra of every twisted state on ring:3-12", cost=3.0),
    EvidenceKind("basins", compute_basins, title="basins of synchronization from Haar-random starts", cost=2.5),
    EvidenceKind("equilibrium_catalogue", compute_catalogue, ("search_rings", "search_cyclic"),
                 title="catalogue of the unsynchronized equilibria found by the searches", cost=1.0),
)
