"""Exact counterexamples of the functional claims at ``t = 0+`` (the seeded hard families for rest
histories are evidence: :mod:`attsync_verify.ledger.evidence.functional_targets`), so that the
verdicts do not depend on how many random samples a budget draws.

Exact (certificate ``exact``)
    Two bodies with the paper's gains at the rule (``k_v = 5``, ``k_P = 20``, ``P_i = 5 I``,
    ``K_D,i = T k_P |N_i| I``, ``T = 1``, the paper's inertia), both at the identity at ``t = 0``.
    Body 1 turns back and forth about a rational axis ``n_1`` (``w_1(s) = (alpha + beta sin^2(pi s/T))
    n_1``, net turn 0, ``w_1(0) = w_1(-T) = alpha n_1``); body 2 turned by an angle with rational cosine
    and sine (pi/2, pi, atan2(4, 3)) about ``n_2`` and is at rest at ``-T`` and at 0. These axis-profile
    histories are consistent with (1). Every value entering the right derivative at ``0+`` of
    ``dV/dt``, ``V(t) - V(0)``, the balance (20) and the bound (18) is rational
    (:func:`attsync_verify.analysis.exact.derivatives_at_0plus`), so a small search over rational
    ``alpha``, axes and turns finds the largest exact value; ``f(0) = 0`` and ``f'(0+) > 0`` prove
    ``f > 0`` on some ``(0, eps)``.
"""

from __future__ import annotations

import functools
import itertools
import math
from fractions import Fraction

import numpy as np

from ...analysis import exact as X
from ...core.network import network_from
from ...core.system import PAPER_INERTIA, System
from ...errors import ConfigError
from ..evidence.functional import Group

__all__ = ["EXACT_QUANTITIES", "exact_nonrest_case", "exact_value"]

#: quantity name (functional_cases.QUANTITIES) -> what its right derivative at 0+ is
EXACT_QUANTITIES = {"dVdt": "dV/dt(0+)", "V-V0": "d/dt [V(t) - V(0)] at 0+ (= dV/dt(0+))",
                    "balance20": "d/dt of (20)'s V(t) + dissipation integrals - V(0) at 0+",
                    "eq18": "d/dt of int_0^t X_ij - (T/2) int_0^t (|w_i|^2 + |w_j|^2) at 0+, largest over pairs"}
_TURNS = {"pi/2": ("0", "1"), "pi": ("-1", "0"), "atan2(4,3)": ("3/5", "4/5")}
_AXES = {"e_x": ("1", "0", "0"), "e_y": ("0", "1", "0"), "e_z": ("0", "0", "1")}


def _exact_block(alpha: Fraction, n1: str, n2: str, turn: str) -> dict:
    return {"network": {"n": 2, "edges": [[1, 2]]}, "delay": "1", "k_v": "5", "k_P": "20", "P": "5 I",
            "K_D": "T k_P |N_i| I = 20 I", "inertia": [[str(int(x)) for x in r] for r in PAPER_INERTIA],
            "R0": "identity (both bodies)", "bodies": [
                {"axis": list(_AXES[n1]), "alpha": str(alpha), "turn": "0", "turn_cos_sin": ["1", "0"]},
                {"axis": list(_AXES[n2]), "alpha": "0", "turn": turn, "turn_cos_sin": list(_TURNS[turn])}],
            "history": "axis profile w_j(s) = (alpha_j + beta_j sin^2(pi s / T)) n_j, R_j(s) = R_j(0) exp(theta_j(s) "
                       "S(n_j)), theta_j(-T) = -turn_j: R_j(-T) = R_j(0) exp(-turn_j S(n_j)), w_j(-T) = w_j(0) = alpha_j n_j"}


def exact_value(block: dict, quantity: str) -> dict:
    """The exact right derivative at 0+ of ``quantity`` for a stored exact block (see the module docstring)."""
    if quantity not in EXACT_QUANTITIES:
        raise ConfigError(f"exact quantity must be one of {sorted(EXACT_QUANTITIES)}, got {quantity!r}")
    return _values(block)[quantity]


def _values(block: dict) -> dict:
    try:
        T = X.frac(block["delay"])
        I = X.identity()
        R0 = [I, I]
        w0, Rh, wh = [], [], []
        for body in block["bodies"]:
            n = X.vector(body["axis"])
            a = X.frac(body["alpha"])
            c, s = (X.frac(x) for x in body["turn_cos_sin"])
            w0.append(X.scale(a, n))
            wh.append(X.scale(a, n))
            Rh.append(X.matmul(I, X.axis_turn(n, c, -s)))        # R_j(-T) = R_j(0) exp(-turn S(n))
        H = [[[X.frac(x) for x in r] for r in block["inertia"]]] * 2
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"exact functional block: missing or malformed field {exc}") from None
    K_D = [X.scale(T * 20, I)] * 2                                  # T k_P |N_i| I on path:2
    P = [X.scale(5, I)] * 2
    d = X.derivatives_at_0plus([(0, 1)], R0, w0, Rh, wh, H=H, k_v=5, k_P=20, K_D=K_D, P=P, delay=T)
    if d["dVdt"] != d["dVdt16"]:
        raise ConfigError("exact functional block: dV/dt from (13) and from (16) disagree (internal error)")
    pair = max(d["eq18"], key=d["eq18"].get)
    vals = {"dVdt": d["dVdt"], "V-V0": d["dVdt"], "balance20": d["balance20"], "eq18": d["eq18"][pair]}
    X0 = {f"{i + 1}-{j + 1}": str(x) for (i, j), x in d["X"].items()}
    return {q: {"quantity": q, "meaning": EXACT_QUANTITIES[q], "value": str(v), "positive": v > 0,
                "dVdt_0plus": str(d["dVdt"]), "X_0plus": X0, "eq18_pair": [pair[0] + 1, pair[1] + 1] if q == "eq18" else None}
            for q, v in vals.items()}


_ALPHAS = tuple(Fraction(s * k, 6) for k in (1, 2, 3, 4, 6) for s in (1, -1))


@functools.lru_cache(maxsize=None)
def _sweep() -> dict:
    """Per quantity, the family member with the largest exact value (one sweep; a pure constant: cached)."""
    best: dict = {}
    for alpha, n1, turn in itertools.product(_ALPHAS, ("e_x", "e_z"), _TURNS):
        block = _exact_block(alpha, n1, "e_z", turn)
        for q, val in _values(block).items():
            if q not in best or X.frac(val["value"]) > X.frac(best[q][1]["value"]):
                best[q] = (block, val)
    return best


def _best(quantity: str) -> tuple:
    if quantity not in EXACT_QUANTITIES:
        raise ConfigError(f"exact quantity must be one of {sorted(EXACT_QUANTITIES)}, got {quantity!r}")
    return _sweep()[quantity]


def exact_nonrest_case(quantity: str) -> tuple[Group, dict]:
    """The best exact case of the family for ``quantity``: ``(group, exact)`` with the float group to
    simulate and the exact record (its ``value`` is the exact right derivative at 0+)."""
    import copy

    block, val = copy.deepcopy(_best(quantity))
    return _group(block), {"block": block, **val, "family_size": len(_ALPHAS) * 2 * len(_TURNS),
                           "argument": "f(0) = 0 and the exact right derivative f'(0+) > 0, so f(t) > 0 on some (0, eps)"}


def _group(block: dict) -> Group:
    net = network_from("path:2")
    T = float(X.frac(block["delay"]))
    sysm = System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=T)
    axes, alpha, beta = [], [], []
    for body in block["bodies"]:
        n = np.array([float(X.frac(x)) for x in body["axis"]])
        a = float(X.frac(body["alpha"]))
        c, s = (float(X.frac(x)) for x in body["turn_cos_sin"])
        turn = math.atan2(s, c)
        axes.append(n.tolist())
        alpha.append(a)
        beta.append(2.0 * (turn - a * T) / T)                       # theta(-T) = -alpha T - beta T/2 = -turn
    desc = {"type": "axis-profile", "axes": axes, "alpha": alpha, "beta": beta, "k": 1}
    w0 = np.array(alpha)[:, None] * np.array(axes)
    return Group(network=net, delay=T, systems=(sysm,), R0=np.stack([np.eye(3)] * 2)[None], w0=w0[None],
                 histories=(desc,), kinds=("axis-profile",), dt=T / 40, t_end=1.0)


