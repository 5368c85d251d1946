"""The unsynchronized equilibria of one scenario's system: its twisted states (on a ring) with their
spectra and ball-arithmetic enclosures, and the equilibria its runs settled at, polished, classified
and linearized. Typed records out (frozen dataclasses); the scenario's evidence kind
``scenario_equilibria`` (:mod:`attsync_verify.ledger.evidence.scenario`) is built from them.

The records of the analysis layer (a spectrum of
:func:`~attsync_verify.analysis.equilibrium_stability.equilibrium_spectrum`, a ball-arithmetic result of
:mod:`attsync_verify.analysis.certified`, a polished equilibrium) are plain dicts; each is read once, here,
by :func:`from_record` (by field name) into its record type, and written back by ``as_dict`` where a
report or a case file shows it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping
from dataclasses import MISSING, dataclass, field, fields
from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray

from ...analysis.equilibria import canonical_form, polish_equilibrium, ring_order, twist_of, twisted_state
from ...analysis.equilibrium_stability import equilibrium_spectrum, twisted_spectrum
from ...core.system import System
from ...errors import ConfigError
from ..schema_reader import plain
from .base import FrozenDict, freeze
from .cyclic import twisted_certificate

__all__ = ["E_Z", "MAX_SPECTRA", "SPECTRA_PER_CLASS", "from_record", "as_json", "Root", "ZeroReason", "ZeroRoots",
           "Enclosure", "Spectrum", "spectrum_of", "TwistedState", "TwistedSummary", "SettledRun", "SpectrumSummary",
           "ReachedEquilibrium", "EquilibriumClass", "twisted_rows", "twisted_summary", "reached_equilibria",
           "equilibrium_classes"]

R_ = TypeVar("R_")

#: Spectra about reached equilibria: the first SPECTRA_PER_CLASS runs of each class, MAX_SPECTRA in all
#: (the rest are counted and classified only).
MAX_SPECTRA = 12
SPECTRA_PER_CLASS = 4
#: The twisted states' axis (the ``stability --equilibrium twisted:Q`` default), in the frame of the inertias.
E_Z = (0.0, 0.0, 1.0)


# ----------------------------------------------------------------------------- reading records

def from_record(cls: type[R_], record: Mapping[str, Any], **given: Any) -> R_:
    """``cls`` (a record dataclass) from the entries of ``record`` named like its fields, frozen; ``given``
    supplies fields read otherwise. A missing entry takes the field's default; one without a default is a
    KeyError naming it, so a renamed key fails here, where the record is read, not where a field is used.

    >>> from_record(ZeroReason, {"count": 3, "reason": "global rotation", "other": 1})
    ZeroReason(count=3, reason='global rotation')
    """
    kw: dict[str, Any] = {}
    for f in fields(cls):  # type: ignore[arg-type]
        if f.name in given or not f.init:
            continue
        if f.name in record:
            kw[f.name] = freeze(record[f.name])
        elif f.default is MISSING and f.default_factory is MISSING:
            raise KeyError(f"{cls.__name__}: the record has no {f.name!r} (its keys: {', '.join(record)})")
    return cls(**kw, **given)


def as_json(obj: Any) -> dict:
    """The fields of a record dataclass as plain JSON data (a nested record by its own ``as_dict``)."""
    return {f.name: plain(getattr(obj, f.name)) for f in fields(obj)}


# ----------------------------------------------------------------------------- spectra

@dataclass(frozen=True)
class Root:
    """One characteristic root of a ``rightmost_roots`` list: Newton-refined ``re`` and ``im``, the collocation
    estimate, the smallest singular value of Delta there and the multiplicity."""

    re: float
    im: float
    collocation_re: float
    collocation_im: float
    sigma_min: float
    multiplicity: int

    @property
    def abs_im(self) -> float:
        """``|Im s|`` (the roots come in conjugate pairs; the tables print ``re +/- |im| i``)."""
        return abs(self.im)

    @property
    def collocation_error(self) -> float:
        """``|s_collocation - s_Newton|``."""
        return abs(complex(self.re, self.im) - complex(self.collocation_re, self.collocation_im))

    @property
    def text(self) -> str:
        """``re +/- |im|i`` (6 significant digits), as the messages and tables print a root."""
        return f"{self.re:.6g} +/- {abs(self.im):.6g}i"

    def as_dict(self) -> dict:
        return as_json(self)


def _roots(records: Iterable[Mapping]) -> tuple[Root, ...]:
    return tuple(from_record(Root, r) for r in records)


@dataclass(frozen=True)
class ZeroReason:
    """Why some zero roots are there (a symmetry or a manifold of equilibria)."""

    count: int
    reason: str


@dataclass(frozen=True)
class ZeroRoots:
    """The zero roots of a linearization: their ``count``, whether they are algebraically simple, the
    ``extra`` ones no symmetry explains and the ``reasons``; ``json`` is the record as the ``stability``
    command prints it (its fields differ between synchronization and an equilibrium)."""

    count: int
    algebraically_simple: bool
    extra: int = 0
    reasons: tuple[ZeroReason, ...] = ()
    json: FrozenDict = field(default_factory=FrozenDict, repr=False)

    @classmethod
    def of(cls, record: Mapping[str, Any]) -> ZeroRoots:
        return from_record(cls, record, reasons=tuple(from_record(ZeroReason, r) for r in record.get("reasons", ())),
                           json=freeze(dict(record)))

    @property
    def last_reason(self) -> str:
        """The last reason given (the one about the extra roots, when there are any)."""
        return self.reasons[-1].reason if self.reasons else ""

    def as_dict(self) -> dict:
        return plain(self.json)


@dataclass(frozen=True)
class Enclosure:
    """A ball-arithmetic result (:mod:`attsync_verify.analysis.certified`): its ``kind`` (``argument
    principle`` | ``krawczyk`` | ``exact rank of Delta(0)``, None when there is none), whether it is
    ``certified``, and what the messages quote; ``json`` is the whole record (its fields depend on the kind)."""

    certified: bool
    kind: str | None = None
    reason: str | None = None
    delta: float | None = None
    zeros_in_half_plane: int | None = None
    split: str | None = None
    re_lower: float | None = None
    json: FrozenDict = field(default_factory=FrozenDict, repr=False)

    @classmethod
    def of(cls, record: Mapping[str, Any]) -> Enclosure:
        return from_record(cls, record, json=freeze(dict(record)))

    @classmethod
    def missing(cls, reason: str) -> Enclosure:
        """No enclosure, and why."""
        return cls.of({"kind": None, "certified": False, "reason": reason})

    def as_dict(self) -> dict:
        return plain(self.json)


@dataclass(frozen=True)
class Spectrum:
    """The linearization about an equilibrium
    (:func:`~attsync_verify.analysis.equilibrium_stability.equilibrium_spectrum`): the verdict (``stable`` |
    ``unstable`` | ``degenerate``), the abscissa and its error estimate, the rightmost roots, the zero roots,
    the split of Delta and the collocation orders. :meth:`as_dict` is the record ``attsync-verify stability
    --equilibrium twisted:Q --json`` prints."""

    spectral_abscissa: float
    rightmost_roots: tuple[Root, ...]
    zero_roots: ZeroRoots
    collocation_order: int
    newton_converged: bool
    verdict: str
    residual: float
    error_estimate: float
    axis_note: str
    split: tuple[str, ...]
    order_check: int | None
    abscissa_order_check: float | None

    def as_dict(self) -> dict:
        return as_json(self)


def spectrum_of(record: Mapping[str, Any]) -> Spectrum:
    """A spectrum record of the analysis layer as a :class:`Spectrum` (the one place it is read)."""
    return from_record(Spectrum, record, rightmost_roots=_roots(record["rightmost_roots"]),
                       zero_roots=ZeroRoots.of(record["zero_roots"]))


# ----------------------------------------------------------------------------- twisted states

@dataclass(frozen=True)
class TwistedState:
    """The twisted state ``twisted:q`` about ``axis`` of a cycle graph (every edge at ``edge_angle_deg``), its
    spectrum and the ball-arithmetic enclosure of its verdict."""

    q: int
    axis: tuple[float, ...]
    edge_angle_deg: float
    spectrum: Spectrum
    certificate: Enclosure

    def as_dict(self) -> dict:
        return as_json(self)


@dataclass(frozen=True)
class TwistedSummary:
    """The windings by verdict and how many verdicts are certified in ball arithmetic."""

    stable: tuple[int, ...]
    unstable: tuple[int, ...]
    degenerate: tuple[int, ...]
    certified: int
    axis_note: str | None


def _twisted_in_order(system: System, order: list, q: int, axis) -> np.ndarray:
    """The twisted state of a cycle graph read in its ring order (label order on ``ring:n``)."""
    R = np.empty((system.n, 3, 3))
    R[order] = twisted_state(system.n, q, axis)
    return R


def twisted_rows(system: System, *, qs: Iterable[int] | None = None,
                 progress: Callable[[float], None] | None = None) -> list[TwistedState]:
    """Every twisted state ``q = 1 .. ceil(n/2) - 1`` (or those in ``qs``) about ``e_z`` of a cycle graph
    ([] on any other graph).

    On ``ring:n`` in label order the spectrum is exactly what ``attsync-verify stability --equilibrium
    twisted:Q`` computes (:func:`~attsync_verify.analysis.equilibrium_stability.twisted_spectrum`, 6 roots,
    residual tolerance 1e-9); a cycle in another labelling is read in its ring order (unsplit). The
    ``certificate`` is :func:`~attsync_verify.ledger.evidence.cyclic.twisted_certificate` where the exact
    Fourier split exists (equal bodies, label order), else :meth:`Enclosure.missing` with the reason.

    Parameters
    ----------
    system : System
    qs : iterable of int, optional
        the windings (default all).
    progress : callable, optional
        receives the completed fraction.

    Returns
    -------
    list of TwistedState
    """
    order = ring_order(system.network)
    if order is None:
        return []
    n, rows = system.n, []
    windings = [q for q in range(1, n) if 2 * q < n] if qs is None else list(qs)
    for k, q in enumerate(windings):
        if order == list(range(n)):
            out = twisted_spectrum(system, q, E_Z, count=6, tol=1e-9)
            for key in ("q", "axis", "edge_angle_deg"):
                out.pop(key)
        else:
            out = equilibrium_spectrum(system, _twisted_in_order(system, order, q, E_Z),
                                       twisted={"q": q, "axis": list(E_Z)}, count=6, tol=1e-9)
        spectrum = spectrum_of(out)
        try:
            cert = Enclosure.of(twisted_certificate(system, q, out, E_Z)) if spectrum.rightmost_roots else \
                Enclosure.missing("no non-zero root found")
        except ConfigError as exc:
            cert = Enclosure.missing(str(exc))
        rows.append(TwistedState(q=q, axis=E_Z, edge_angle_deg=360.0 * q / n, spectrum=spectrum, certificate=cert))
        if progress is not None:
            progress((k + 1) / len(windings))
    return rows


def twisted_summary(rows: Iterable[TwistedState]) -> TwistedSummary:
    """The windings of ``rows`` by verdict, the number certified, and the axis note of the first."""
    rows = tuple(rows)

    def by(verdict: str) -> tuple[int, ...]:
        return tuple(r.q for r in rows if r.spectrum.verdict == verdict)

    return TwistedSummary(stable=by("stable"), unstable=by("unstable"), degenerate=by("degenerate"),
                          certified=sum(r.certificate.certified for r in rows),
                          axis_note=rows[0].spectrum.axis_note if rows else None)


# ----------------------------------------------------------------------------- reached equilibria

@dataclass(frozen=True, eq=False)
class SettledRun:
    """A run that settled unsynchronized: its index, label and final attitudes ``R`` (n, 3, 3)."""

    index: int
    label: str
    R: NDArray[np.float64]


@dataclass(frozen=True)
class SpectrumSummary:
    """The verdict, abscissa, error, rightmost root and zero-root counts of the spectrum about one run's
    equilibrium (``axis``: a twisted state's own axis, else None)."""

    run: str
    axis: tuple[float, ...] | None
    verdict: str
    spectral_abscissa: float
    error_estimate: float
    rightmost_root: tuple[float, float] | None
    zero_roots: int
    extra_zero_roots: int

    @classmethod
    def of(cls, run: str, axis: tuple[float, ...] | None, sp: Spectrum) -> SpectrumSummary:
        r0 = sp.rightmost_roots[0] if sp.rightmost_roots else None
        return cls(run=run, axis=axis, verdict=sp.verdict, spectral_abscissa=sp.spectral_abscissa,
                   error_estimate=sp.error_estimate, rightmost_root=None if r0 is None else (r0.re, r0.im),
                   zero_roots=sp.zero_roots.count, extra_zero_roots=sp.zero_roots.extra)

    def as_dict(self) -> dict:
        return as_json(self)


@dataclass(frozen=True, eq=False)
class ReachedEquilibrium:
    """Where one settled run ended: polished by Newton, recognised as a twisted state (winding ``q`` and
    body-frame ``axis``) or put in canonical form (``signature``: edge angles in canonical order); ``key`` names
    its class (``twisted:q`` for every axis: one manifold of equilibria; ``other:<edge angles>``;
    ``unpolished``); ``R`` the polished attitudes (None when Newton did not converge)."""

    index: int
    label: str
    key: str
    kind: str
    q: int | None
    axis: tuple[float, ...] | None
    signature: tuple[float, ...] | None
    edge_angles_deg: tuple[float, ...] | None
    residual: float
    polish_distance: float
    converged: bool
    R: NDArray[np.float64] | None = field(default=None, repr=False)


@dataclass(frozen=True, eq=False)
class EquilibriumClass:
    """One distinct equilibrium the runs reached: its ``key``, ``kind``, winding or signature, the ``runs``
    (indices) that reached it, the first run's polished attitudes ``R``, and the ``spectra`` about the first
    :data:`SPECTRA_PER_CLASS` of them."""

    key: str
    kind: str
    q: int | None
    signature: tuple[float, ...] | None
    edge_angles_deg: tuple[float, ...] | None
    runs: tuple[int, ...]
    spectra: tuple[SpectrumSummary, ...]
    R: NDArray[np.float64] | None = field(default=None, repr=False)


def reached_equilibria(system: System, settled: Iterable[SettledRun]) -> list[ReachedEquilibrium]:
    """The equilibria the ``settled`` runs reached: each end state polished by Newton
    (:func:`~attsync_verify.analysis.equilibria.polish_equilibrium`), recognised as a twisted state
    (:func:`~attsync_verify.analysis.equilibria.twist_of`) or put in canonical form up to global rotation and
    relabelling (:func:`~attsync_verify.analysis.equilibria.canonical_form`).

    Parameters
    ----------
    system : System
    settled : iterable of SettledRun
        the runs that settled unsynchronized.

    Returns
    -------
    list of ReachedEquilibrium
    """
    net, out = system.network, []
    for r in settled:
        pol = polish_equilibrium(np.asarray(r.R), net)
        base = dict(index=r.index, label=r.label, residual=pol["residual"], polish_distance=pol["distance"],
                    converged=pol["converged"])
        if not pol["converged"]:
            out.append(ReachedEquilibrium(**base, key="unpolished", kind="not an equilibrium after polishing", q=None,
                                          axis=None, signature=None, edge_angles_deg=None))
            continue
        can = canonical_form(pol["R"], net)
        tw = twist_of(pol["R"], net)
        shape = dict(signature=tuple(can["signature"]), edge_angles_deg=tuple(can["edge_angles_deg"]), R=pol["R"])
        if tw is not None:
            q = tw["q"]
            out.append(ReachedEquilibrium(**base, **shape, key=f"twisted:{q}", kind=f"twisted state q = {q}", q=q,
                                          axis=tuple(tw["axis"])))
        else:
            angles = ", ".join(f"{x:.1f}" for x in shape["signature"])
            out.append(ReachedEquilibrium(**base, **shape, key="other:" + angles.replace(" ", ""),
                                          kind=f"other equilibrium (edge angles {angles} deg, canonical order)",
                                          q=None, axis=None))
    return out


def _reached_spectrum(system: System, row: ReachedEquilibrium, order) -> SpectrumSummary:
    """The spectrum about a reached (polished) equilibrium: a twisted state on ``ring:n`` about its own axis (the
    axis decides the spectrum when H is anisotropic), anything else about the polished attitudes (unsplit)."""
    if row.q is not None and row.axis is not None and order == list(range(system.n)):
        out = twisted_spectrum(system, row.q, row.axis, count=2)
    elif row.R is not None:
        out = equilibrium_spectrum(system, row.R, count=2, tol=1e-9)
    else:
        raise ValueError(f"run {row.label}: Newton did not converge, there is no equilibrium to linearize about")
    return SpectrumSummary.of(row.label, row.axis, spectrum_of(out))


def equilibrium_classes(system: System, reached: Iterable[ReachedEquilibrium], *,
                        progress: Callable[[float], None] | None = None) -> list[EquilibriumClass]:
    """The distinct equilibria of :func:`reached_equilibria`, in order of first appearance, with the spectra
    about the first :data:`SPECTRA_PER_CLASS` runs of each (a twisted state about its own axis),
    :data:`MAX_SPECTRA` in all.

    Parameters
    ----------
    system : System
    reached : iterable of ReachedEquilibrium
    progress : callable, optional
        receives the completed fraction.

    Returns
    -------
    list of EquilibriumClass
    """
    order = ring_order(system.network)
    reached = list(reached)
    first: dict[str, ReachedEquilibrium] = {}
    for r in reached:
        first.setdefault(r.key, r)
    out, left = [], MAX_SPECTRA
    for k, (key, r) in enumerate(first.items()):
        members = [x for x in reached if x.key == key]
        spectra = tuple(_reached_spectrum(system, x, order)
                        for x in [x for x in members if x.R is not None][:min(SPECTRA_PER_CLASS, left)])
        left -= len(spectra)
        out.append(EquilibriumClass(key=key, kind=r.kind, q=r.q, signature=r.signature,
                                    edge_angles_deg=r.edge_angles_deg, runs=tuple(x.index for x in members),
                                    spectra=spectra, R=r.R))
        if progress is not None:
            progress((k + 1) / len(first))
    return out
