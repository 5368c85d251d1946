"""Exact equilibrium cases (kind ``exact-equilibrium``): a rational configuration with w = 0 and the
rest history, its torques (6), the rule and a named pair recomputed in exact arithmetic, and a
float simulation as a cross-check. Shared by the checks of ``theorem1``, ``proof.tree.all_pairs``,
``definition.synchronization`` (:mod:`.theorem1`), ``theorem2.without_assumption`` (:mod:`.theorem2`) and
``conclusion.stable``, ``conclusion.any_delay`` (:mod:`.conclusion`: the antipodal path 1-2-3 equilibrium, the
latter at T = 1, 0.1 and 20 s); ``attsync-verify replay`` re-runs a saved case through
:func:`replay_exact_equilibrium`.

A case says what it refutes (``refutes``, one of :data:`REFUTES`), and :func:`exact_violation` is the one
place that decides whether the recomputed numbers refute it: the check and the replay both call it.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from fractions import Fraction
from typing import Any

import numpy as np

from ...analysis import exact as X
from ...core.metrics import max_edge_angle
from ...core.network import network_from
from ...core.system import PAPER_INERTIA, PAPER_K_P, PAPER_K_V, PAPER_P, System
from ...errors import ConfigError
from ...sim.simulate import simulate

__all__ = ["EQ_KIND", "REFUTES", "ExactEquilibrium", "exact_violation", "recompute", "paper_gains_exact",
           "replay_exact_equilibrium", "guarded_replay", "REPLAYERS"]

EQ_KIND = "exact-equilibrium"
#: What an exact equilibrium case refutes: ``skew_vee_to_zero`` (a constant state, every torque exactly 0
#: at gains meeting the rule, keeps a pair with ``skew_vee(R_j^T R_i) != 0``: it never tends to 0) or
#: ``skew_vee_zero_means_aligned`` (a constant state with ``skew_vee = 0`` on a pair that is apart,
#: ``tr(I - R_j^T R_i) > 0``: skew_vee -> 0 holds while the attitudes never agree).
REFUTES = ("skew_vee_to_zero", "skew_vee_zero_means_aligned")


@dataclass(frozen=True)
class ExactEquilibrium:
    """The exact recomputation of an ``exact-equilibrium`` case (all numbers exact: Fractions)."""

    all_torques_zero: bool
    meets_rule: bool
    edge_skew_vee: Mapping[str, list]
    pair: tuple[int, int] | None = None
    pair_skew_vee: list | None = None
    pair_skew_vee_norm_squared: Fraction = Fraction(0)
    pair_trace_gap: Fraction = Fraction(0)


def exact_violation(rep: ExactEquilibrium, refutes: str) -> bool:
    """Whether the recomputed case refutes its statement (:data:`REFUTES`): the state must be an exact
    equilibrium at gains meeting the rule, and its named pair must keep ``skew_vee != 0``
    (``skew_vee_to_zero``) or have ``skew_vee = 0`` while apart (``skew_vee_zero_means_aligned``)."""
    if refutes not in REFUTES:
        raise ConfigError(f"{EQ_KIND} case: refutes must be one of {', '.join(REFUTES)}, got {refutes!r}")
    if not (rep.all_torques_zero and rep.meets_rule and rep.pair is not None):
        return False
    if refutes == "skew_vee_to_zero":
        return rep.pair_skew_vee_norm_squared > 0
    return rep.pair_skew_vee_norm_squared == 0 and rep.pair_trace_gap > 0


def paper_gains_exact(n_deg: list[int], delay: Fraction = Fraction(1)) -> dict:
    """The paper's second-simulation gains, exactly: k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I."""
    I = X.identity()  # noqa: E741  (I: the paper's identity matrix)
    k_v, k_P, P = (Fraction(x) for x in (PAPER_K_V, PAPER_K_P, PAPER_P))
    return {"k_v": str(k_v), "k_P": str(k_P), "P": [X.as_strings(X.scale(P, I)) for _ in n_deg],
            "K_D": [X.as_strings(X.scale(delay * k_P * d, I)) for d in n_deg], "delay": str(delay),
            "inertia": [[[str(Fraction(x)) for x in row] for row in PAPER_INERTIA] for _ in n_deg],
            "meaning": "the paper's second simulation: k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I (the rule, "
                       "with equality), H_i the paper's inertia, T = 1"}


def _parse(case: dict) -> dict:
    try:
        n = int(case["network"]["n"])
        edges = [(int(a) - 1, int(b) - 1) for a, b in case["network"]["edges"]]
        R = [X.matrix(r) for r in case["R"]]
        w = [X.vector(v) for v in case["w"]]
        g = case["gains"]
        K_D = [X.matrix(M) for M in g["K_D"]]
        P = [X.matrix(M) for M in g["P"]]
        k_v, k_P, delay = X.frac(g["k_v"]), X.frac(g["k_P"]), X.frac(g["delay"])
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{EQ_KIND} case: missing or malformed field {exc}") from None
    if len(R) != n or len(w) != n or len(K_D) != n or len(P) != n:
        raise ConfigError(f"{EQ_KIND} case: need {n} attitudes, velocities and gain matrices")
    if case.get("history") != "rest" or any(v != X.zero_vector() for v in w):
        raise ConfigError(f"{EQ_KIND} case: an equilibrium needs w = 0 and the rest history")
    return {"n": n, "edges": edges, "R": R, "K_D": K_D, "P": P, "k_v": k_v, "k_P": k_P, "delay": delay}


def _psd_minors(M) -> bool:
    """Every principal minor >= 0 (exact): M is positive semidefinite (M symmetric)."""
    idx = [(0,), (1,), (2,), (0, 1), (0, 2), (1, 2), (0, 1, 2)]
    if X.transpose(M) != M:
        return False
    for s in idx:
        sub = [[M[i][j] for j in s] for i in s]
        if len(s) == 1:
            d = sub[0][0]
        elif len(s) == 2:
            d = sub[0][0] * sub[1][1] - sub[0][1] * sub[1][0]
        else:
            d = X.det(M)
        if d < 0:
            return False
    return True


def recompute(case: Mapping[str, Any]) -> ExactEquilibrium:
    """Recompute an ``exact-equilibrium`` case exactly: the torques of (6), the edges' ``skew_vee``, the
    rule ``K_D,i - T k_P |N_i| I >= 0``, and ``skew_vee`` / ``tr(I - R_j^T R_i)`` of the named pair."""
    c = _parse(dict(case))
    eq = X.is_exact_equilibrium(c["edges"], c["R"], k_v=c["k_v"], k_P=c["k_P"], K_D=c["K_D"], P=c["P"])
    deg = [sum(1 for e in c["edges"] if i in e) for i in range(c["n"])]
    rule = all(_psd_minors(X.sub(c["K_D"][i], X.scale(c["delay"] * c["k_P"] * deg[i], X.identity())))
               for i in range(c["n"]))
    if "pair" not in case:
        return ExactEquilibrium(eq["all_torques_zero"], rule, eq["edge_skew_vee"])
    i, j = (int(x) - 1 for x in case["pair"])
    M = X.matmul(X.transpose(c["R"][j]), c["R"][i])
    sv = X.skew_vee(M)
    return ExactEquilibrium(eq["all_torques_zero"], rule, eq["edge_skew_vee"], pair=(i + 1, j + 1),
                            pair_skew_vee=X.as_strings(sv), pair_skew_vee_norm_squared=X.norm2(sv),
                            pair_trace_gap=3 - X.trace(M))


def replay_exact_equilibrium(case: dict, *, numeric: bool = True) -> dict:
    """Re-run an ``exact-equilibrium`` case: :func:`recompute` (exact), the decision of
    :func:`exact_violation` on what the case ``refutes``, and (``numeric``) a float simulation of the same
    state for 20 s as a cross-check. Plain data (what ``attsync-verify replay`` prints)."""
    rep = recompute(case)
    out: dict = {"claim": case.get("claim"), "all_torques_zero": rep.all_torques_zero,
                 "edge_skew_vee": dict(rep.edge_skew_vee), "meets_rule": rep.meets_rule, "certificate": "exact"}
    if rep.pair is not None:
        refutes = case.get("refutes", "skew_vee_to_zero")
        out.update(pair=list(rep.pair), pair_skew_vee=rep.pair_skew_vee,
                   pair_skew_vee_norm_squared=str(rep.pair_skew_vee_norm_squared),
                   pair_trace_gap=str(rep.pair_trace_gap), refutes=refutes,
                   violated=exact_violation(rep, refutes))
    if numeric:
        c = _parse(case)
        net = network_from([[a + 1, b + 1] for a, b in c["edges"]], n=c["n"])
        sysm = System.build(net, inertia=np.array([[[float(X.frac(x)) for x in row] for row in H]
                                                    for H in case["gains"]["inertia"]]),
                            k_v=float(c["k_v"]), k_P=float(c["k_P"]), P=[X.as_float(M) for M in c["P"]],
                            K_D=[X.as_float(M) for M in c["K_D"]], delay=float(c["delay"]))
        R0 = np.stack([X.as_float(r) for r in c["R"]])
        tr = simulate(sysm, R0, np.zeros((c["n"], 3)), dt=float(c["delay"]) / 20, t_end=20.0, sample_dt=1.0)
        out["numeric_20s"] = {"max_attitude_change": float(np.max(np.abs(tr.R - R0[None]))),
                              "max_w": float(np.max(np.abs(tr.w))),
                              "final_max_edge_angle_deg": float(np.degrees(max_edge_angle(tr.R[-1:], net))[0])}
    return out


def guarded_replay(fn: Callable[[dict], dict]) -> Callable[[dict], dict]:
    """``fn`` with malformed-case errors turned into one-line ConfigErrors (exit 2)."""
    def run(case: dict) -> dict:
        try:
            return fn(case)
        except ConfigError:
            raise
        except (KeyError, TypeError, ValueError, IndexError, ZeroDivisionError) as exc:
            raise ConfigError(f"{EQ_KIND} case: bad value ({type(exc).__name__}: {exc})") from None
    return run


#: The one replayer of ``exact-equilibrium`` cases, shared by every claim that writes one.
REPLAYERS: dict[str, Callable[[dict], dict]] = {EQ_KIND: guarded_replay(replay_exact_equilibrium)}
