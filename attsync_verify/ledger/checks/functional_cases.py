"""The quantities, step-refinement confirmation and replay of the functional claims
(:mod:`attsync_verify.ledger.checks.functional`); the sampled runs themselves are evidence
(:mod:`attsync_verify.ledger.evidence.functional`).

A candidate violation is confirmed by re-running its single case at dt, dt/2 and dt/4.
"""

from __future__ import annotations

import numpy as np

from ...analysis.functional import FunctionalSeries
from ...core import so3
from ...core.network import Network, network_from
from ...core.system import System
from ...errors import ConfigError
from ..evidence.functional import Group, run_group

__all__ = ["confirm", "case_dict", "group_from_case", "replay_case", "quantity", "rounding_tol", "fd_residual", "QUANTITIES"]

# --------------------------------------------------------------------------- quantities
def fd_residual(fs: FunctionalSeries, rhs: np.ndarray | None = None) -> np.ndarray:
    """4th-order central difference of V minus (16) (or minus ``rhs``, e.g. (14)'s right side), NaN
    where the stencil leaves a segment between multiples of the delay (V has kinks there)."""
    V, h, m = fs.V, fs.t[1] - fs.t[0], fs.m
    rhs = fs.dVdt if rhs is None else rhs
    r = np.full(V.shape, np.nan)
    fd = (V[..., :-4] - 8 * V[..., 1:-3] + 8 * V[..., 3:-1] - V[..., 4:]) / (12 * h)
    r[..., 2:-2] = fd - rhs[..., 2:-2]
    pos = np.arange(V.shape[-1]) % m
    r[..., (pos < 2) | (pos > m - 2)] = np.nan
    return r


#: claimed-nonpositive quantities q(t), per run: name -> (function of a series, description)
QUANTITIES = {
    "dVdt": (lambda fs: fs.dVdt, "dV/dt of (16)"),
    "V-V0": (lambda fs: fs.V - fs.V[..., :1], "V(t) - V(0)"),
    "balance20": (lambda fs: fs.balance, "(20): V(t) + dissipation integrals - V(0)"),
    "eq18": (lambda fs: np.max(fs.eq18_margin, axis=-1), "(18): max over pairs of int X_ij - (T/2) int (|w_i|^2 + |w_j|^2)"),
    "eq18corr": (lambda fs: np.max(fs.eq18_margin - fs.eq18_remainder, axis=-1),
                 "corrected (18): max over pairs of int X_ij - (T/2) int (|w_i|^2+|w_j|^2) - (Q_j(0)-Q_j(t))/2"),
    "dWdt": (lambda fs: fs.dWdt, "dW/dt"),
    "Wbalance": (lambda fs: fs.W_balance, "W(t) + dissipation integrals - W(0)"),
    "eq16": (lambda fs: np.abs(fd_residual(fs)), "|numerical dV/dt - (16)|"),
    "eq14": (lambda fs: np.abs(fd_residual(fs, fs.dV14)), "|numerical dV/dt - (14)|"),
}


def quantity(name: str, fs: FunctionalSeries, mutant=None) -> np.ndarray:
    if mutant is not None:
        fs = mutant(fs)
    return QUANTITIES[name][0](fs)


def rounding_tol(fs: FunctionalSeries, name: str) -> np.ndarray:
    """Per-run rounding-level tolerance (the quantities are sums of O(scale) terms)."""
    h = fs.t[1] - fs.t[0]
    base = 1e-11 * fs.scale
    return base / h if name in ("eq16", "eq14") else base


# --------------------------------------------------------------------------- confirmation
def confirm(group: Group, b: int, name: str, *, mutant=None) -> dict:
    """Re-run case ``b`` at dt, dt/2, dt/4 and measure the largest ``q`` on the common grid.

    Returns the time, the three values, Richardson error estimates (order 4) of the dt and
    dt/2 values, and ``survives``: positive at every step and above 10x both estimates.
    """
    vals, tol = [], 0.0
    for factor in (1, 2, 4):
        _, fs = run_group(group, factor, b)
        q = quantity(name, fs, mutant)[0][::factor]
        tol = max(tol, float(rounding_tol(fs, name)[0]))
        vals.append(q)
    q1, q2, q4 = vals
    ok = np.isfinite(q1) & np.isfinite(q2) & np.isfinite(q4)
    k = int(np.argmax(np.where(ok, q4, -np.inf)))
    v1, v2, v4 = float(q1[k]), float(q2[k]), float(q4[k])
    est1 = abs(v1 - v2) * 16.0 / 15.0
    est2 = abs(v2 - v4) * 16.0 / 15.0
    # DESIGN.md: positive at dt, dt/2 and dt/4, and 10x above the error estimate of the refined values
    survives = bool(min(v1, v2, v4) > 0 and v4 > 10 * max(est2, tol) and v2 > 10 * max(est2, tol))
    return {"t": float(group.dt * k), "index": k, "value_dt": v1, "value_dt2": v2, "value_dt4": v4,
            "error_estimate_dt": est1, "error_estimate_dt2": est2, "rounding_tol": tol, "survives": survives,
            "ratio": v4 / max(est2, tol, 1e-300)}


def case_dict(group: Group, b: int, name: str, conf: dict, claim: str) -> dict:
    """A replayable ``functional-case``: everything needed to re-run and re-measure."""
    s = group.systems[b]
    return {
        "kind": "functional-case",
        "claim": claim,
        "quantity": name,
        "quantity_description": QUANTITIES[name][1],
        "network": {"n": group.network.n, "edges": group.network.edge_labels(), "name": group.network.name,
                    "tree": bool(group.network.is_tree)},
        "inertia": s.inertia.tolist(),
        "gains": s.gains.as_dict(),
        "delay": group.delay,
        "R0": group.R0[b].tolist(),
        "w0": group.w0[b].tolist(),
        "history": group.histories[b],
        "history_kind": group.kinds[b],
        "dt": group.dt,
        "t_end": group.t_end,
        "violation": {k: conf[k] for k in ("t", "value_dt", "value_dt2", "value_dt4", "error_estimate_dt",
                                           "error_estimate_dt2", "rounding_tol", "ratio")},
    }


def group_from_case(case: dict) -> Group:
    try:
        net = Network(n=int(case["network"]["n"]),
                      edges=np.array(case["network"]["edges"], dtype=np.int64).reshape(-1, 2) - 1,
                      name=case["network"].get("name", "case"))
        net = network_from(net.edge_labels(), n=net.n)
        g = case["gains"]
        sysm = System.build(net, inertia=case["inertia"], k_v=g["k_v"], k_P=g["k_P"], P=g["P"], K_D=g["K_D"],
                            delay=case["delay"])
        R0 = so3.validate_rotations(np.asarray(case["R0"], dtype=float)[None], "R0")
        w0 = so3.validate_vectors(np.asarray(case["w0"], dtype=float)[None], "w0")
        return Group(network=net, delay=float(case["delay"]), systems=(sysm,), R0=R0, w0=w0,
                     histories=(case["history"],), kinds=(case.get("history_kind", "?"),), dt=float(case["dt"]),
                     t_end=float(case["t_end"]))
    except (KeyError, TypeError) as exc:
        raise ConfigError(f"malformed functional-case: missing or bad field {exc}") from None


def replay_case(case: dict) -> dict:
    """Re-run a saved ``functional-case`` at dt, dt/2, dt/4 and re-measure its quantity; a case with an
    ``exact`` block (an exact non-rest history) also recomputes its exact right derivative at 0+."""
    name = case.get("quantity")
    if name not in QUANTITIES:
        raise ConfigError(f"functional-case quantity must be one of {sorted(QUANTITIES)}, got {name!r}")
    group = group_from_case(case)
    conf = confirm(group, 0, name)
    out = {"claim": case.get("claim"), "quantity": QUANTITIES[name][1], **conf,
           "verdict": "violated" if conf["survives"] else "not reproduced", "certificate": "numerical"}
    if "exact" in case:
        from .functional_exact import exact_value

        ex = exact_value(case["exact"]["block"], name)
        out.update(exact_value=ex["value"], exact_meaning=ex["meaning"], certificate="exact",
                   verdict="violated" if ex["positive"] else "not reproduced")
    return out
