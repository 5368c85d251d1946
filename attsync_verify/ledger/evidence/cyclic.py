"""Evidence for cyclic graphs: twisted equilibria (exact), their stability, basins of synchronization,
and a catalogue of the unsynchronized equilibria the bounded searches find.

Kinds (what each level runs):

- ``twisted_proof``: the sympy proof that twisted ring states are equilibria (every level).
- ``twisted_classification``: ``ring:3, 4, 5``, every winding, ``T in {0.5, 1, 2, 4}``, paper's gains
  under the rule, with certificates (ball-arithmetic Krawczyk root for an unstable state, an
  argument-principle count for a stable one): the same at every level (it decides a verdict).
- ``twisted_table``: every ``q`` on ``ring:3..12``; ``T in {0.5, 1}`` at the quick and default
  levels, ``{0.5, 1, 2, 4}`` at the thorough level (T = 4 needs the highest collocation order),
  where every abscissa is also re-checked at collocation order N + 8.
- ``basins``: Haar-random starts (rest history, zero velocity, rule gains), ONE batched
  simulate call per ``(n, T)``: ``ring:{3, 6, 9, 12}`` with 8 starts (quick), ``ring:3..12``
  with 12 (default) or 200 (thorough), ``T in {0.5, 1, 2}``; ``t_end`` 100 / 150 / 300 s by delay,
  ``dt = 0.1``.
- ``equilibrium_catalogue``: the settled unsynchronized runs of ``search_rings`` and
  ``search_cyclic`` (re-simulated in one batched call per graph and delay), polished to exact
  equilibria, canonicalised up to global rotation and relabelling, with their spectra.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ...analysis import certified as ce
from ...analysis.equilibria import canonical_form, polish_equilibrium, twist_of, twisted_state
from ...analysis.equilibrium_stability import equilibrium_spectrum, twisted_spectrum
from ...analysis.theorem2 import DEFAULT_CRITERIA, analyse_arrays, pair_margins
from ...core import so3
from ...sim.simulate import simulate
from ..budget import Budget
from .base import EvidenceKind, FrozenDict, freeze
from .searches import BoundedSearch, case_system
from .stability import paper_on as paper_system

__all__ = ["TWISTED_DELAYS", "BASIN_DELAYS", "TwistedProof", "TwistedTable", "Basins", "Catalogue",
           "wilson", "basin_levels", "basin_run", "twisted_row", "twisted_certificate", "final_state", "KINDS"]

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


@dataclass(frozen=True)
class TwistedProof:
    """The sympy proof record (``verdict``, ``steps``, ``statement``, ``latex``)."""

    record: FrozenDict


@dataclass(frozen=True)
class TwistedTable:
    """Rows (one per ring, winding and delay) of twisted-state spectra; ``delays`` and ``ns`` run."""

    rows: tuple
    delays: tuple
    ns: tuple


@dataclass(frozen=True)
class Basins:
    """One row per ``(n, T)``: starts, synchronized, assumption at t = 0, states; the settings."""

    rows: tuple
    settings: FrozenDict


@dataclass(frozen=True)
class Catalogue:
    """Distinct unsynchronized equilibria found by the searches (canonical forms with spectra)."""

    entries: tuple
    runs_considered: int


def twisted_row(n: int, q: int, delay: float, *, certify: bool = False, recheck: bool = True) -> dict:
    """The spectrum of ``twisted:q`` on ``ring:n`` at the paper's gains under the rule (plain data).

    ``certify``: add a ball-arithmetic certificate (a Krawczyk enclosure of the rightmost root when
    unstable, an argument-principle count when stable); ``recheck``: the error estimate from a
    second collocation order (N + 8).

    Examples
    --------
    >>> twisted_row(5, 1, 1.0)["verdict"]
    'stable'
    """
    system = paper_system(f"ring:{n}", delay, K_D="theorem1")
    out = twisted_spectrum(system, q, count=2, recheck=recheck)
    r0 = out["rightmost_roots"][0] if out["rightmost_roots"] else None
    row = {"n": n, "q": q, "delay": float(delay), "edge_angle_deg": 360.0 * q / n,
           "spectral_abscissa": out["spectral_abscissa"], "error_estimate": out["error_estimate"],
           "verdict": out["verdict"], "rightmost_root": None if r0 is None else [r0["re"], r0["im"]],
           "zero_roots": out["zero_roots"]["count"], "symmetry_zero_roots": out["zero_roots"]["symmetry"],
           "extra_zero_roots": out["zero_roots"]["extra"],
           "zero_root_reasons": [dict(r) for r in out["zero_roots"]["reasons"]]}
    if certify and r0 is not None:
        row["certificate"] = twisted_certificate(system, q, out)
    return row


def twisted_certificate(system, q: int, spectrum: dict, axis=(0.0, 0.0, 1.0)) -> dict:
    """A ball-arithmetic certificate of the verdict of ``spectrum`` (from
    :func:`~attsync_verify.analysis.equilibrium_stability.twisted_spectrum` of ``twisted:q`` about ``axis``):
    a Krawczyk enclosure of the rightmost root when unstable, an argument-principle count of the roots in
    ``Re s >= abscissa / 2`` when stable, the exact rank of ``Delta(0)`` when degenerate (plain data).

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

    Returns
    -------
    dict
        ``kind`` (``krawczyk`` | ``argument principle`` | ``exact rank of Delta(0)``), ``certified`` and the
        enclosure, the root count or the nullity.

    Examples
    --------
    >>> from attsync_verify.analysis.equilibrium_stability import twisted_spectrum
    >>> s = paper_system("ring:3", 1.0, K_D="theorem1")
    >>> c = twisted_certificate(s, 1, twisted_spectrum(s, 1, count=1))
    >>> c["kind"], c["certified"]
    ('krawczyk', True)
    """
    blocks = ce.ball_blocks(system, twisted={"q": q, "axis": list(axis)})
    if spectrum["verdict"] == "unstable":
        r0 = spectrum["rightmost_roots"][0]
        k = ce.certify_root(blocks, complex(r0["re"], r0["im"]))
        return {"kind": "krawczyk", "certified": bool(k["certified"] and k["re_lower"] > 0),
                "enclosure": k.get("enclosure"), "re_lower": k.get("re_lower")}
    if spectrum["verdict"] == "stable":
        return ce.certify_abscissa(blocks, spectrum["spectral_abscissa"])
    # degenerate: an exact kernel of Delta(0) beyond the symmetry directions
    k = ce.exact_nullity_at_zero(blocks)
    return {"kind": "exact rank of Delta(0)", "nullity": k,
            "certified": bool(k is not None and k > spectrum["zero_roots"]["symmetry"])}


def _twisted_rows(ns, delays, *, certify: bool, progress, recheck: bool = True) -> list[dict]:
    todo = [(n, q, T) for T in delays for n in ns for q in range(1, n) if 2 * q < n]
    rows = []
    for k, (n, q, T) in enumerate(todo):
        rows.append(twisted_row(n, q, T, certify=certify, recheck=recheck))
        progress((k + 1) / len(todo))
    return rows


def compute_proof(budget: Budget, progress) -> TwistedProof:
    from ...analysis.symbolic.equilibria import twisted_equilibrium_proof

    return TwistedProof(record=freeze(twisted_equilibrium_proof()))


def compute_classification(budget: Budget, progress) -> TwistedTable:
    ns = (3, 4, 5)
    return TwistedTable(rows=freeze(_twisted_rows(ns, TWISTED_DELAYS, certify=True, progress=progress)),
                        delays=TWISTED_DELAYS, ns=ns)


def compute_table(budget: Budget, progress) -> TwistedTable:
    ns = tuple(range(3, 13))
    thorough = budget.level == "thorough"
    delays = TWISTED_DELAYS if thorough else (0.5, 1.0)
    return TwistedTable(rows=freeze(_twisted_rows(ns, delays, certify=False, progress=progress, recheck=thorough)),
                        delays=delays, ns=ns)


def basin_levels(level: str) -> tuple[tuple[int, ...], int]:
    """(ring sizes, starts per (n, T)) at a budget level (module docstring).

    Examples
    --------
    >>> basin_levels("quick")
    ((3, 6, 9, 12), 8)
    """
    if level == "quick":
        return (3, 6, 9, 12), 8
    return tuple(range(3, 13)), (200 if level == "thorough" else 12)


def basin_run(n: int, delay: float, samples: int, seed: int, *, criteria=DEFAULT_CRITERIA) -> dict:
    """``samples`` Haar-random starts on ``ring:n`` (rest history, w = 0, rule gains) in ONE batched
    simulate call; the fraction that synchronizes and the fraction meeting Theorem 2's assumption at t = 0.

    The starts are drawn from ``default_rng([seed, n, round(1000 T)])``: the same for a replay.

    Examples
    --------
    >>> r = basin_run(3, 1.0, 2, 0)
    >>> r["synchronized"], r["assumption_at_t0"]
    (2, 0)
    """
    system = paper_system(f"ring:{n}", delay, K_D="theorem1")
    rng = np.random.default_rng([seed, n, int(round(1000 * delay))])
    R0 = so3.random_rotations(rng, (samples, n))
    t_end = BASIN_T_END.get(float(delay), 150.0)
    tr = simulate(system, R0, np.zeros((samples, n, 3)), history="rest", dt=BASIN_DT, t_end=t_end, sample_dt=0.5)
    iu = np.triu_indices(n, k=1)
    held0 = pair_margins(R0)[:, iu[0], iu[1]].min(axis=-1) > 0
    states, sync, sync_failed = [], 0, 0
    for b in range(samples):
        a = analyse_arrays(tr.t, tr.R[b], tr.w[b], system.network, status=tr.status[b], criteria=criteria)
        states.append(a["sync"]["state"])
        ok = bool(a["sync"]["synchronized"])
        sync += ok
        sync_failed += ok and not held0[b]
    return {"n": n, "delay": float(delay), "samples": samples, "seed": seed, "t_end": t_end, "dt": BASIN_DT,
            "synchronized": int(sync), "assumption_at_t0": int(held0.sum()),
            "failed_at_t0": int(samples - held0.sum()), "synchronized_failed_at_t0": int(sync_failed),
            "states": {s: states.count(s) for s in sorted(set(states))},
            "sync_wilson": list(wilson(sync, samples)), "assumption_wilson": list(wilson(int(held0.sum()), samples))}


def compute_basins(budget: Budget, progress) -> Basins:
    ns, samples = basin_levels(budget.level)
    rows = []
    todo = [(n, T) for T in BASIN_DELAYS for n in ns]
    for k, (n, T) in enumerate(todo):
        rows.append(basin_run(n, T, samples, budget.seed))
        progress((k + 1) / len(todo))
    return Basins(rows=freeze(rows), settings=freeze({
        "ns": list(ns), "delays": list(BASIN_DELAYS), "samples": samples, "seed": budget.seed,
        "t_end": {str(k): v for k, v in BASIN_T_END.items()}, "dt": BASIN_DT, "history": "rest",
        "initial": "Haar-random attitudes, zero velocity", "gains": "paper's, K_D,i = T k_P |N_i| I",
        "criteria": DEFAULT_CRITERIA.describe()}))


def final_state(case: dict, systems=None) -> np.ndarray:
    """The attitudes at ``t_end`` of a saved search case (re-simulated at its own dt and history).

    Examples
    --------
    >>> from attsync_verify.search import SearchConfig, make_case, sample_spec, run_batch
    >>> from attsync_verify.search.space import build_payload
    >>> cfg = SearchConfig(graphs=("ring:5",), samples=1, t_end=20.0, delays=(1.0,), inits=("haar",))
    >>> spec = sample_spec(cfg, 0)
    >>> res = run_batch(build_payload(cfg, [0]))["results"][0]
    >>> final_state(make_case(cfg, spec, res)).shape
    (5, 3, 3)
    """
    system = case_system(case) if systems is None else systems
    tr = simulate(system, np.asarray(case["R0"], dtype=float), np.asarray(case["w0"], dtype=float),
                  history=case["history"], dt=float(case["dt"]), t_end=float(case["t_end"]),
                  sample_dt=float(case["sample_dt"]))
    return tr.R[-1]


def _equilibrium_runs(searches) -> list[tuple[str, dict, dict]]:
    from ...search import make_case, sample_spec

    out = []
    for out_ in searches:
        cfg = out_.config
        for r in out_.results:
            if r.get("status") == "error" or not r["meets_rule"] or not r["sync"]["settled_unsynchronized"]:
                continue
            out.append((out_.name, r, make_case(cfg, sample_spec(cfg, r["index"]), r)))
    return out


def catalogue_entry(case: dict, R_end: np.ndarray, *, spectrum: bool = True) -> dict | None:
    """Polish, canonicalise and (``spectrum``) analyse one settled unsynchronized end state (plain
    data, or None when it does not polish to an equilibrium).

    Examples
    --------
    >>> from attsync_verify.search import SearchConfig, make_case, sample_spec, run_batch
    >>> from attsync_verify.search.space import build_payload
    >>> cfg = SearchConfig(graphs=("ring:5",), samples=1, t_end=20.0, delays=(1.0,), inits=("haar",))
    >>> case = make_case(cfg, sample_spec(cfg, 0), run_batch(build_payload(cfg, [0]))["results"][0])
    >>> e = catalogue_entry(case, twisted_state(5, 1), spectrum=False)
    >>> e["kind"], e["signature"][0]
    ('twisted q=1', 72.0)
    """
    system = case_system(case)
    pol = polish_equilibrium(R_end, system.network)
    if not pol["converged"]:
        return None
    can = canonical_form(pol["R"], system.network)
    tw = twist_of(pol["R"], system.network)
    base = {"graph": case["graph"], "kind": "other" if tw is None else f"twisted q={tw['q']}",
            "axis": None if tw is None else tw["axis"], "signature": list(can["signature"]),
            "edge_angles_deg": can["edge_angles_deg"], "max_edge_angle_deg": can["max_edge_angle_deg"],
            "relabelling": can["relabelling"], "R_canonical": can["R"].tolist(), "residual": pol["residual"],
            "polish_distance": pol["distance"], "delay": system.delay, "K_D_factor": case["K_D_factor"],
            "index": case["index"], "search_seed": case["seed"], "R_polished": pol["R"].tolist()}
    if not spectrum:
        return base
    if tw is not None and tw["order"] == list(range(system.n)):
        spec = equilibrium_spectrum(system, twisted_state(system.n, tw["q"], tw["axis"]),
                                    twisted={"q": tw["q"], "axis": tw["axis"]}, count=2)
    else:
        spec = equilibrium_spectrum(system, pol["R"], count=2, tol=1e-9)
    return {**base, "spectral_abscissa": spec["spectral_abscissa"], "verdict": spec["verdict"],
            "zero_roots": spec["zero_roots"]["count"], "extra_zero_roots": spec["zero_roots"]["extra"]}


def compute_catalogue(budget: Budget, progress, *, search_rings: BoundedSearch,
                      search_cyclic: BoundedSearch) -> Catalogue:
    runs = _equilibrium_runs((search_rings, search_cyclic))
    groups: dict = {}
    for name, r, case in runs:
        groups.setdefault((case["graph"], case["system"]["delay"], case["dt"], case["t_end"], case["history"]),
                          []).append((name, r, case))
    entries: dict = {}
    for g, (key, items) in enumerate(groups.items()):
        # one batched simulate call per graph, delay, step, horizon and history
        systems = [case_system(c) for _, _, c in items]
        tr = simulate(systems, np.stack([np.asarray(c["R0"], dtype=float) for _, _, c in items]),
                      np.stack([np.asarray(c["w0"], dtype=float) for _, _, c in items]),
                      history=[c["history"] for _, _, c in items], dt=float(key[2]), t_end=float(key[3]),
                      sample_dt=float(items[0][2]["sample_dt"]))
        for b, (name, r, case) in enumerate(items):
            e = catalogue_entry(case, tr.R[b, -1], spectrum=False)
            if e is None:
                continue
            sig = (e["graph"], tuple(round(x, 1) for x in e["signature"]))
            if sig in entries:
                entries[sig]["runs"] += 1
                entries[sig]["searches"] = sorted(set(entries[sig]["searches"]) | {name})
                continue
            # the spectrum of the first run of each distinct equilibrium (at that run's gains and axis)
            entries[sig] = {**catalogue_entry(case, np.asarray(e["R_polished"])), "runs": 1, "searches": [name],
                            "case": case}
        progress((g + 1) / max(1, len(groups)))
    ordered = sorted(entries.values(), key=lambda e: (e["graph"], e["signature"]))
    return Catalogue(entries=freeze(ordered), runs_considered=len(runs))


KINDS = (
    EvidenceKind("twisted_proof", compute_proof, title="sympy proof: twisted ring states are equilibria", cost=1.0),
    EvidenceKind("twisted_classification", compute_classification,
                 title="twisted states on ring:3-5 with certified roots", cost=0.5),
    EvidenceKind("twisted_table", compute_table, title="spectra of every twisted state on ring:3-12", cost=3.0),
    EvidenceKind("basins", compute_basins, title="basins of synchronization from Haar-random starts", cost=2.5),
    EvidenceKind("equilibrium_catalogue", compute_catalogue, ("search_rings", "search_cyclic"),
                 title="catalogue of the unsynchronized equilibria found by the searches", cost=1.0),
)
