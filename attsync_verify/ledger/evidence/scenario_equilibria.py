"""The unsynchronized equilibria of one scenario's system: its twisted states (on a ring) with their
spectra and ball-arithmetic certificates, and the equilibria its runs settled at, polished, classified
and linearized. Plain functions of a system and run records (plain data out); the scenario's evidence
kind ``scenario_equilibria`` (:mod:`attsync_verify.ledger.evidence.scenario`) is built from them.
"""

from __future__ import annotations

import numpy as np

from ...analysis.equilibria import canonical_form, polish_equilibrium, ring_order, twist_of, twisted_state
from ...analysis.equilibrium_stability import equilibrium_spectrum, twisted_spectrum
from ...errors import ConfigError
from .cyclic import twisted_certificate

__all__ = ["E_Z", "MAX_SPECTRA", "SPECTRA_PER_CLASS", "spectrum_summary", "twisted_rows", "reached_equilibria",
           "equilibrium_classes"]

#: Spectra about reached equilibria: the first SPECTRA_PER_CLASS runs of each class, MAX_SPECTRA in all
#: (the rest are counted and classified only).
MAX_SPECTRA = 12
SPECTRA_PER_CLASS = 4
#: The twisted states' axis (the ``stability --equilibrium twisted:Q`` default), in the frame of the inertias.
E_Z = (0.0, 0.0, 1.0)


def spectrum_summary(out: dict) -> dict:
    """The verdict, abscissa, error, rightmost root and zero-root counts of a spectrum record.

    Parameters
    ----------
    out : dict
        from :func:`~attsync_verify.analysis.equilibrium_stability.equilibrium_spectrum`.

    Returns
    -------
    dict

    Examples
    --------
    >>> from attsync_verify.ledger.evidence.stability import paper_system
    >>> spectrum_summary(twisted_spectrum(paper_system("ring:5", 1.0, K_D="theorem1"), 1, count=1))["verdict"]
    'stable'
    """
    r0 = out["rightmost_roots"][0] if out["rightmost_roots"] else None
    return {"verdict": out["verdict"], "spectral_abscissa": out["spectral_abscissa"],
            "error_estimate": out["error_estimate"], "rightmost_root": None if r0 is None else [r0["re"], r0["im"]],
            "zero_roots": out["zero_roots"]["count"], "extra_zero_roots": out["zero_roots"]["extra"]}


def _twisted_in_order(system, order: list, q: int, axis) -> np.ndarray:
    """The twisted state of a cycle graph read in its ring order (label order on ``ring:n``)."""
    R = np.empty((system.n, 3, 3))
    R[order] = twisted_state(system.n, q, axis)
    return R


def twisted_rows(system, *, qs=None, progress=None) -> list[dict]:
    """Every twisted state ``q = 1 .. ceil(n/2) - 1`` (or those in ``qs``) about ``e_z`` of a cycle graph
    (plain data; [] on any other graph).

    On ``ring:n`` in label order the spectrum is exactly what ``attsync-verify stability --equilibrium
    twisted:Q`` computes (:func:`~attsync_verify.analysis.equilibrium_stability.twisted_spectrum`, 6 roots,
    residual tolerance 1e-9); a cycle in another labelling is read in its ring order (unsplit). The
    ``certificate`` is :func:`~attsync_verify.ledger.evidence.cyclic.twisted_certificate` where the exact
    Fourier split exists (equal bodies, label order), else ``{"kind": None, "certified": False, "reason"}``.

    Parameters
    ----------
    system : System
    qs : sequence of int, optional
        the windings (default all).
    progress : callable, optional
        receives the completed fraction.

    Returns
    -------
    list of dict
        ``q``, ``axis``, ``edge_angle_deg``, ``spectrum`` (the
        :func:`~attsync_verify.analysis.equilibrium_stability.equilibrium_spectrum` record) and ``certificate``.

    Examples
    --------
    >>> from attsync_verify.ledger.evidence.stability import paper_system
    >>> [(r["q"], r["spectrum"]["verdict"], r["certificate"]["certified"])
    ...  for r in twisted_rows(paper_system("ring:5", 1.0, K_D="theorem1"))]
    [(1, 'stable', True), (2, 'unstable', True)]
    """
    order = ring_order(system.network)
    if order is None:
        return []
    n, rows = system.n, []
    qs = [q for q in range(1, n) if 2 * q < n] if qs is None else list(qs)
    for k, q in enumerate(qs):
        if order == list(range(n)):
            out = twisted_spectrum(system, q, E_Z, count=6, tol=1e-9)
            for key in ("q", "axis", "edge_angle_deg"):
                out.pop(key)
        else:
            out = equilibrium_spectrum(system, _twisted_in_order(system, order, q, E_Z),
                                       twisted={"q": q, "axis": list(E_Z)}, count=6, tol=1e-9)
        try:
            cert = twisted_certificate(system, q, out, E_Z) if out["rightmost_roots"] else \
                {"kind": None, "certified": False, "reason": "no non-zero root found"}
        except ConfigError as exc:
            cert = {"kind": None, "certified": False, "reason": str(exc)}
        rows.append({"q": q, "axis": list(E_Z), "edge_angle_deg": 360.0 * q / n, "spectrum": out,
                     "certificate": cert})
        if progress is not None:
            progress((k + 1) / len(qs))
    return rows


def reached_equilibria(system, records) -> list[dict]:
    """The equilibria the runs that settled unsynchronized reached: each end state polished by Newton
    (:func:`~attsync_verify.analysis.equilibria.polish_equilibrium`), recognised as a twisted state
    (:func:`~attsync_verify.analysis.equilibria.twist_of`: winding ``q`` and body-frame axis) or put in
    canonical form up to global rotation and relabelling; ``key`` names its class (``twisted:q`` for every
    axis: one manifold of equilibria; ``other:<edge angles>``; ``unpolished``).

    Parameters
    ----------
    system : System
    records : sequence of dict
        run records with ``index``, ``label``, ``sync["settled_unsynchronized"]`` and ``R_final``
        (:class:`ScenarioRuns`).

    Returns
    -------
    list of dict
        per settled unsynchronized run: ``index``, ``label``, ``key``, ``kind``, ``q``, ``axis``, ``signature``,
        ``edge_angles_deg``, ``residual``, ``polish_distance``, ``converged`` and the polished ``R`` (None when
        Newton did not converge).

    Examples
    --------
    >>> from attsync_verify.ledger.evidence.stability import paper_system
    >>> from attsync_verify.core import so3
    >>> s = paper_system("ring:5", 1.0, K_D="theorem1")
    >>> end = twisted_state(5, 1) @ so3.exp(np.full((5, 3), 1e-4))
    >>> rec = {"index": 1, "label": "start 1", "sync": {"settled_unsynchronized": True}, "R_final": end}
    >>> [(r["key"], r["q"]) for r in reached_equilibria(s, [rec])]
    [('twisted:1', 1)]
    """
    net, out = system.network, []
    for r in records:
        if not r["sync"]["settled_unsynchronized"]:
            continue
        row = {"index": r["index"], "label": r["label"], "q": None, "axis": None, "signature": None,
               "edge_angles_deg": None}
        pol = polish_equilibrium(np.asarray(r["R_final"]), net)
        row.update(residual=pol["residual"], polish_distance=pol["distance"], converged=pol["converged"])
        if not pol["converged"]:
            out.append({**row, "key": "unpolished", "kind": "not an equilibrium after polishing", "R": None})
            continue
        can = canonical_form(pol["R"], net)
        tw = twist_of(pol["R"], net)
        row.update(signature=list(can["signature"]), edge_angles_deg=can["edge_angles_deg"], R=pol["R"])
        if tw is not None:
            row.update(key=f"twisted:{tw['q']}", kind=f"twisted state q = {tw['q']}", q=tw["q"], axis=tw["axis"])
        else:
            angles = ", ".join(f"{x:.1f}" for x in can["signature"])
            row.update(key="other:" + angles.replace(" ", ""),
                       kind=f"other equilibrium (edge angles {angles} deg, canonical order)")
        out.append(row)
    return out


def _reached_spectrum(system, row: dict, order) -> dict:
    """The spectrum about a reached equilibrium: a twisted state on ``ring:n`` about its own axis (the axis
    decides the spectrum when H is anisotropic), anything else about the polished attitudes (unsplit)."""
    if row["q"] is not None and order == list(range(system.n)):
        out = twisted_spectrum(system, row["q"], row["axis"], count=2)
    else:
        out = equilibrium_spectrum(system, row["R"], count=2, tol=1e-9)
    return {"run": row["label"], "axis": row["axis"], **spectrum_summary(out)}


def equilibrium_classes(system, reached: list, *, progress=None) -> list[dict]:
    """The distinct equilibria of :func:`reached_equilibria`, in order of first appearance.

    Parameters
    ----------
    system : System
    reached : list of dict
        from :func:`reached_equilibria`.
    progress : callable, optional
        receives the completed fraction.

    Returns
    -------
    list of dict
        ``key``, ``kind``, ``q``, ``signature``, ``edge_angles_deg``, ``runs`` (run indices), ``R`` (the first
        run's polished attitudes) and ``spectra``: :func:`spectrum_summary` about the first
        :data:`SPECTRA_PER_CLASS` runs (a twisted state about its own axis), :data:`MAX_SPECTRA` in all.

    Examples
    --------
    >>> from attsync_verify.ledger.evidence.stability import paper_system
    >>> s = paper_system("ring:5", 1.0, K_D="theorem1")
    >>> rec = {"index": 1, "label": "start 1", "sync": {"settled_unsynchronized": True}, "R_final": twisted_state(5, 1)}
    >>> [(c["key"], c["runs"], c["spectra"][0]["verdict"]) for c in equilibrium_classes(s, reached_equilibria(s, [rec]))]
    [('twisted:1', [1], 'stable')]
    """
    order = ring_order(system.network)
    classes: dict = {}
    for r in reached:
        c = classes.setdefault(r["key"], {"key": r["key"], "kind": r["kind"], "q": r["q"], "signature": r["signature"],
                                          "edge_angles_deg": r["edge_angles_deg"], "runs": [], "spectra": [],
                                          "R": r["R"]})
        c["runs"].append(r["index"])
    left = MAX_SPECTRA
    for k, c in enumerate(classes.values()):
        for r in [r for r in reached if r["key"] == c["key"] and r["R"] is not None][:min(SPECTRA_PER_CLASS, left)]:
            c["spectra"].append(_reached_spectrum(system, r, order))
        left -= len(c["spectra"])
        if progress is not None:
            progress((k + 1) / len(classes))
    return list(classes.values())
