"""Checks of the model identities, Lemma 1, Lemma 2 and the proof steps (15)-(28).

Every check is ``check_*(budget, *, <replaceable part>=<paper's>)``: the claims of
:data:`CLAIMS` call them with the paper's parts; ``tests/test_lemma_mutants.py`` calls the
same functions with a mutant part (:data:`MUTANTS`) and sees them return ``violated``.

Sampled predicates use :mod:`attsync_verify.analysis.lemmas` (shared with ``properties/``); cases are
stored in parameter form (rotation vectors, velocities, signal coefficients, 1-based edges)
so a failing case can be shrunk (zeroing and rounding entries while it still fails) and
replayed exactly by :data:`REPLAYERS`:

- ``algebraic-identity``: an identity / inequality of the algebra (no integration, so no step
  refinement applies); the verdict compares the residual with the rounding level
  ``64 eps * scale`` (scale = sum of |terms|) and needs 10x that.
- ``lemma1-kinematics``: (5) along RKMK4-integrated kinematics at N, 2N, 4N steps.
- ``lemma2-exact``: (7)/(8) for polynomial matrices in exact rational arithmetic.
"""

from __future__ import annotations

from dataclasses import replace
from fractions import Fraction
from typing import Callable

import numpy as np

from ...analysis import lemmas as L
from ...core import so3
from ...analysis import sampling as S
from ..claims import Budget, Claim, ClaimResult
from ...errors import AttsyncError, ConfigError
from ._lemma_meta import claim_meta
from .proof_steps import (W_REL, ROUND, case_rng, shrink_case, symbolic_proof, check_eq15, check_eq17, check_eq24,
                           check_eq25, check_eq25_termwise, check_eq26, check_eq27, check_eq28, check_eq28_conclusion,
                           check_eq3, check_eq4, check_trace_hat, check_trace_kinetic, replay_algebraic,
                           replay_exact_eq25_term, replay_exact_eq27)


# ============================================================================ Lemma 1
STORAGE = {"paper": so3.phi, "phi_without_half": lambda R: 2.0 * so3.phi(R), "half_phi": lambda R: 0.5 * so3.phi(R)}


def _lemma1_levels(Ri0, Rj0, sig_i, sig_j, t_end, N, storage, w_rel) -> dict:
    return L.lemma1_levels(Ri0, Rj0, sig_i, sig_j, t_end, N, storage=STORAGE[storage], w_rel=W_REL[w_rel])


def _lemma1_case(case: dict) -> dict:
    sig_i, sig_j = L.TrigSignal.from_dict(case["signal_i"]), L.TrigSignal.from_dict(case["signal_j"])
    lv = _lemma1_levels(so3.exp(np.asarray(case["R_i0"])), so3.exp(np.asarray(case["R_j0"])), sig_i, sig_j,
                        float(case["t_end"]), int(case["steps"]), case.get("storage", "paper"), case.get("w_rel", "paper"))
    key, tol = ("r", "tol_r") if case["property"] == "eq5" else ("p", "tol_p")
    vals = [float(x) for x in lv[key]]
    tol_v, floor = float(lv[tol]), float(lv["floor"])
    if case["property"] == "eq5":
        violated = abs(vals[2]) > 10 * tol_v and all(abs(v) > 10 * floor for v in vals) and len({np.sign(v) for v in vals}) == 1
    else:
        violated = vals[2] < -10 * tol_v and all(v < -10 * floor for v in vals)
    return {"claim": case["claim"], "values_N_2N_4N": vals, "error_estimate": tol_v, "rounding_floor": floor,
            "violated": bool(violated), "note": "RKMK4 kinematics and Simpson at N, 2N, 4N steps; estimate |x_2N - x_4N|"}


def _lemma1_check(claim_id: str, prop: str, budget: Budget, storage: str, w_rel: str) -> ClaimResult:
    claim = _claim(claim_id)
    rng = case_rng(budget, 5 if prop == "eq5" else 55)
    N = {"quick": 16, "default": 32, "thorough": 64}[budget.level]
    chunk = 8
    worst, worst_tol, n_done, bad = np.inf, None, 0, None
    while n_done < budget.samples:
        b = min(chunk, budget.samples - n_done)
        t_end = float(rng.uniform(0.5, 3.0))
        Ri0 = so3.random_rotations(rng, (b,))
        Rj0 = Ri0 @ S.draw_rotations(rng, (b,), edge_weight=0.5)        # relative attitude near 0 / pi often
        sig_i = S.draw_trig_signal(rng, (b,), order=int(rng.integers(0, 4)), max_frequency=2.0)
        sig_j = S.draw_trig_signal(rng, (b,), order=int(rng.integers(0, 4)), max_frequency=2.0)
        lv = _lemma1_levels(Ri0, Rj0, sig_i, sig_j, t_end, N, storage, w_rel)
        val, tol = (lv["r"][2], lv["tol_r"]) if prop == "eq5" else (lv["p"][2], lv["tol_p"])
        m = tol - np.abs(val) if prop == "eq5" else val + tol
        k = int(np.argmin(m))
        if m[k] < worst:
            worst, worst_tol = float(m[k]), float(tol[k])
        if bad is None:
            for k in np.argsort(m):
                if m[k] >= 0:
                    break
                sl = lambda sig: {"c0": sig.c0[k].tolist(), "a": sig.a[k].tolist(), "b": sig.b[k].tolist(), "nu": sig.nu}
                case = {"claim": claim_id, "property": prop, "storage": storage, "w_rel": w_rel, "t_end": t_end, "steps": N,
                        "R_i0": so3.log(Ri0[k]).tolist(), "R_j0": so3.log(Rj0[k]).tolist(),
                        "signal_i": sl(sig_i), "signal_j": sl(sig_j)}
                if _lemma1_case(case)["violated"]:
                    bad = case
                    break
        n_done += b
    details = {"strategy": "R_i(0) Haar, R_j(0) = R_i(0) E with E Haar / near 0 / near pi; trigonometric signals of "
                           "order 0-3, |coef| <= 2, base frequency <= 2 rad/s; t in [0.5, 3] s",
               "steps": [N, 2 * N, 4 * N], "margin": "error estimate minus |residual|" if prop == "eq5" else
               "min_t [int_0^t + phi(0)] plus its error estimate"}
    if prop == "eq5":
        cw = _lemma1_constant(budget, storage, w_rel)
        details["constant_velocity"] = cw
    if bad is not None or (prop == "eq5" and cw["bad"] is not None):
        if bad is not None:
            keys = ("signal_i.a", "signal_i.b", "signal_j.a", "signal_j.b", "R_i0", "R_j0", "signal_i.c0", "signal_j.c0")
            small = shrink_case(bad, lambda c: _lemma1_case(c)["violated"], keys, budget_tries=60)
            rep = _lemma1_case(small)
            ce = {"kind": "lemma1-kinematics", **small, **{k: rep[k] for k in ("values_N_2N_4N", "error_estimate")}}
            msg = (f"value at 4N steps {rep['values_N_2N_4N'][2]:.3g} vs error estimate {rep['error_estimate']:.2g} "
                   "(persists at N, 2N, 4N)")
        else:
            ce, msg = cw["bad"], f"constant velocities: residual {cw['bad']['residual']:.3g} > 1e-12"
        return claim.result("violated", samples=budget.samples, seed=budget.seed, worst_margin=worst, tolerance=worst_tol,
                            counterexample=ce, details=details, message=msg, certificate="numerical")
    if prop == "eq5":
        details["symbolic_differential_form"] = symbolic_proof("lemma1.differential") if storage == w_rel == "paper" else None
    msg = (f"{budget.samples} smooth-signal cases within the integrator's own error estimate"
           + (f"; {cw['samples']} constant-velocity cases max |residual| {cw['max_residual']:.2g} <= 1e-12" if prop == "eq5" else "")
           + ("; the integrand is an exact derivative (sympy)" if prop == "eq5" and storage == w_rel == "paper" else ""))
    return claim.result("holds-on-samples", samples=budget.samples, seed=budget.seed, worst_margin=worst,
                        tolerance=worst_tol, details=details, message=msg)


def _lemma1_constant(budget: Budget, storage: str, w_rel: str) -> dict:
    rng = case_rng(budget, 50)
    b = budget.samples
    Ri0 = so3.random_rotations(rng, (b,))
    Rj0 = Ri0 @ S.draw_rotations(rng, (b,), edge_weight=0.5)
    wi, wj = rng.uniform(-2, 2, (b, 3)), rng.uniform(-2, 2, (b, 3))
    t_end = float(rng.uniform(0.5, 3.0))
    d = L.lemma1_constant_sides(Ri0, Rj0, wi, wj, t_end, storage=STORAGE[storage], w_rel=W_REL[w_rel])
    r = np.abs(d["residual"])
    k = int(np.argmax(r))
    bad = None
    if r[k] > 1e-12:
        bad = {"kind": "lemma1-constant", "claim": "lemma1.eq5", "storage": storage, "w_rel": w_rel, "t_end": t_end,
               "R_i0": so3.log(Ri0[k]).tolist(), "R_j0": so3.log(Rj0[k]).tolist(), "w_i": wi[k].tolist(),
               "w_j": wj[k].tolist(), "residual": float(d["residual"][k])}
    return {"samples": b, "max_residual": float(r[k]), "tolerance": 1e-12, "bad": bad,
            "method": "closed form R(t) = R(0) exp(t w); composite Gauss-Legendre"}


def replay_lemma1_constant(case: dict) -> dict:
    d = L.lemma1_constant_sides(so3.exp(np.asarray(case["R_i0"])), so3.exp(np.asarray(case["R_j0"])),
                                np.asarray(case["w_i"]), np.asarray(case["w_j"]), float(case["t_end"]),
                                storage=STORAGE[case.get("storage", "paper")], w_rel=W_REL[case.get("w_rel", "paper")])
    return {"claim": "lemma1.eq5", "residual": float(d["residual"]), "violated": bool(abs(d["residual"]) > 1e-12)}


def check_lemma1_eq5(budget: Budget, *, storage: str = "paper", w_rel: str = "paper") -> ClaimResult:
    return _lemma1_check("lemma1.eq5", "eq5", budget, storage, w_rel)


def check_lemma1_passivity(budget: Budget, *, storage: str = "paper", w_rel: str = "paper") -> ClaimResult:
    return _lemma1_check("lemma1.passivity", "passivity", budget, storage, w_rel)


# ============================================================================ Lemma 2
def _poly_cases(rng: np.random.Generator, n: int) -> list[dict]:
    out = []
    for k in range(n):
        p, q, deg = int(rng.integers(1, 4)), int(rng.integers(1, 4)), int(rng.integers(0, 4))
        kind = ("general", "B=cA", "constant A", "small")[k % 4]
        if kind == "constant A":
            deg = 0
        rat = lambda: str(Fraction(int(rng.integers(-5, 6)), int(rng.integers(1, 5))) / (10 if kind == "small" else 1))
        A = [[[rat() for _ in range(q)] for _ in range(p)] for _ in range(deg + 1)]
        if kind == "B=cA":
            c = Fraction(int(rng.integers(0, 5)), 2)
            B = [[[str(c * Fraction(x)) for x in row] for row in M] for M in A]
        else:
            B = [[[rat() for _ in range(q)] for _ in range(p)] for _ in range(int(rng.integers(0, 4)) + 1)]
        t_end = str(Fraction(int(rng.integers(1, 7)), 2))
        out.append({"kind": "lemma2-exact", "A": A, "B": B, "t_end": t_end, "case": kind})
    return out


def replay_lemma2(case: dict) -> dict:
    from ...analysis.symbolic import lemma2_exact_fractions

    r = lemma2_exact_fractions(case["A"], case["B"], Fraction(case["t_end"]), factor8=Fraction(case.get("factor8", "1")),
                               no_sqrt7=case.get("variant") == "no_sqrt")
    prop = case.get("property", "eq8")
    return {"property": prop, "holds": r[f"{prop}_holds"], "exact": r, "note": "exact rational arithmetic: no rounding"}


def _smooth(rng: np.random.Generator, b: int, p: int, q: int) -> L.SmoothMatrixFunction:
    return L.SmoothMatrixFunction(C=rng.uniform(-2, 2, (4, b, p, q)), nu=float(rng.uniform(0.2, 4)),
                                  p=float(rng.uniform(0, 6.3)), lam=float(rng.uniform(0, 2)), mu=float(rng.uniform(0.2, 4)))


def _lemma2_check(claim_id: str, prop: str, budget: Budget, *, factor8: Fraction = Fraction(1), variant: str = "paper") -> ClaimResult:
    from ...analysis.symbolic import lemma2_exact_fractions

    claim = _claim(claim_id)
    rng = case_rng(budget, 7 if prop == "eq7" else 8)
    n_exact = min(budget.samples, {"quick": 20, "default": 100, "thorough": 1000}[budget.level])
    cases = _poly_cases(rng, n_exact)
    worst, bad = np.inf, None
    eq_cases = []
    for c in cases:
        r = lemma2_exact_fractions(c["A"], c["B"], Fraction(c["t_end"]), factor8=factor8, no_sqrt7=variant == "no_sqrt")
        m = r[f"{prop}_margin"]
        worst = min(worst, m)
        if c["case"] == ("B=cA" if prop == "eq7" else "constant A"):
            eq_cases.append((c["case"], m))
        if not r[f"{prop}_holds"] and bad is None:
            bad = {**c, "property": prop, "factor8": str(factor8), "variant": variant, "exact": r}
    # (b) smooth, non-polynomial, by quadrature with an error estimate (8, 16, 32 nodes per panel)
    smooth_worst, smooth_bad, eq_smooth = np.inf, None, []
    n_smooth = budget.samples
    for start in range(0, n_smooth, 10):
        b = min(10, n_smooth - start)
        p, q = int(rng.integers(1, 4)), int(rng.integers(1, 4))
        A = _smooth(rng, b, p, q)
        Bf = _smooth(rng, b, p, q)
        cfac = rng.uniform(0, 2, b)
        Bfn = (lambda t, A=A, cfac=cfac: cfac[:, None, None] * A(t)) if start % 20 == 0 else Bf
        t_end = float(rng.uniform(0.5, 4))
        panels = int(np.ceil(t_end * max(A.nu, A.mu, Bf.nu, Bf.mu, 1.0))) + 1
        ms = []
        for nodes in (8, 16, 32):
            I = L.lemma2_integrals(A, Bfn, t_end, nodes, panels=panels)
            ms.append(L.eq7_margin(I["IAB"], I["IAA"], I["IBB"]) if prop == "eq7"
                      else L.eq8_margin(I["intA"], I["IAA"], t_end, factor=float(factor8)))
        scale = 1.0 + I["IAA"] + I["IBB"] + np.abs(I["IAB"])
        est = np.abs(ms[1] - ms[2]) + ROUND * scale
        smooth_worst = min(smooth_worst, float(np.min(ms[2] + est)))
        if start % 20 == 0 and prop == "eq7":
            eq_smooth.extend((np.abs(ms[2]) / scale).tolist())
        viol = (ms[2] < -10 * est) & (ms[1] < -10 * est) & (ms[0] < -10 * est)
        if viol.any() and smooth_bad is None:
            smooth_bad = {"t_end": t_end, "index": int(np.argmax(viol)), "margins_8_16_32": [float(m[np.argmax(viol)]) for m in ms]}
    # constant A in (8): equality to rounding (smooth part, C1..C3 = 0)
    if prop == "eq8":
        C = rng.uniform(-2, 2, (8, 2, 3))
        I = L.lemma2_integrals(lambda t: np.broadcast_to(C, (len(t),) + C.shape), lambda t: np.broadcast_to(C, (len(t),) + C.shape), 2.0, 4)
        eq_smooth = (np.abs(L.eq8_margin(I["intA"], I["IAA"], 2.0)) / (1 + 2.0 * I["IAA"])).tolist()
    details = {"exact_samples": n_exact, "smooth_samples": n_smooth, "exact_worst_margin": worst,
               "smooth_worst_margin_plus_estimate": smooth_worst,
               "equality_cases_exact": {k: max(abs(m) for kk, m in eq_cases if kk == k) for k in {kk for kk, _ in eq_cases}},
               "equality_cases_float_max_rel": max(eq_smooth) if eq_smooth else None,
               "strategy": "exact: random rational polynomial matrices, shapes 1-3 x 1-3, degree 0-3, t in {1/2..3}, "
                           "with B = cA / constant A / small-norm cases; smooth: C0 + C1 sin + C2 exp + C3 t cos, "
                           "Gauss-Legendre 8/16/32 nodes per panel"}
    if bad is not None:
        return claim.result("violated", samples=n_exact + n_smooth, seed=budget.seed, worst_margin=worst, tolerance=0.0,
                            counterexample=bad, details=details, certificate="exact",
                            message=f"exact rational counterexample ({bad['case']}): margin {bad['exact'][prop + '_margin']:.3g} < 0 "
                                    "(exact arithmetic, no rounding or quadrature error)")
    if smooth_bad is not None:
        return claim.result("inconclusive", samples=n_exact + n_smooth, seed=budget.seed, worst_margin=smooth_worst,
                            details={**details, "smooth_failure": smooth_bad},
                            message="a smooth case fails beyond its quadrature estimate while every exact case holds")
    return claim.result("holds-on-samples", samples=n_exact + n_smooth, seed=budget.seed, worst_margin=min(worst, smooth_worst),
                        tolerance=0.0, details=details,
                        message=f"{n_exact} exact rational cases (no quadrature error) and {n_smooth} smooth cases within "
                                "their quadrature estimates; equality cases reach equality "
                                + ("(B = cA: exactly 0)" if prop == "eq7" else "(constant A: exactly 0)"))


def check_lemma2_eq7(budget: Budget, *, variant: str = "paper") -> ClaimResult:
    return _lemma2_check("lemma2.eq7", "eq7", budget, variant=variant)


def check_lemma2_eq8(budget: Budget, *, factor: Fraction | str = Fraction(1)) -> ClaimResult:
    return _lemma2_check("lemma2.eq8", "eq8", budget, factor8=Fraction(factor))


def check_lemma2_eq8_sharp(budget: Budget) -> ClaimResult:
    claim = _claim("lemma2.eq8_sharp")
    found = {}
    for c in ("1/2", "9/10", "99/100", "999/1000", "999999/1000000"):
        r = check_lemma2_eq8(Budget(samples=min(budget.samples, 8), seed=budget.seed, level="quick"), factor=c)
        found[c] = r.counterexample if r.verdict == "violated" else None
    sym = symbolic_proof("lemma2.eq8_constant")
    ok = sym["verdict"] == "proved" and all(v is not None for v in found.values())
    return claim.result("proved" if ok else "inconclusive", samples=len(found), seed=budget.seed,
                        details={"symbolic": sym, "counterexamples_for_c": found},
                        message="sympy: (8) is an equality for every constant A, so c*t fails for every c < 1; the check "
                                f"found an exact counterexample for c = {', '.join(found)}")


# ============================================================================ ledger
def _eq27_reading(r: str):
    return lambda budget: check_eq27(budget, reading=r)


#: claim id -> check function (the metadata is in :mod:`._lemma_meta`)
CHECKS = {
    "model.eq3": check_eq3,
    "model.eq4": check_eq4,
    "model.trace_kinetic": check_trace_kinetic,
    "model.trace_hat": check_trace_hat,
    "lemma1.eq5": check_lemma1_eq5,
    "lemma1.passivity": check_lemma1_passivity,
    "lemma2.eq7": check_lemma2_eq7,
    "lemma2.eq8": check_lemma2_eq8,
    "lemma2.eq8_sharp": check_lemma2_eq8_sharp,
    "proof.eq15": check_eq15,
    "proof.eq17": check_eq17,
    "proof.eq24.tree": check_eq24,
    "proof.eq25": check_eq25,
    "proof.eq25.reading_b": check_eq25_termwise,
    "proof.eq26": check_eq26,
    "proof.eq27": _eq27_reading("a"),
    "proof.eq27.reading_b": _eq27_reading("b"),
    "proof.eq27.reading_c": _eq27_reading("c"),
    "proof.eq27.reading_d": _eq27_reading("d"),
    "proof.eq28": check_eq28,
    "proof.eq28.conclusion": check_eq28_conclusion,
}


def _build_claims() -> tuple[Claim, ...]:
    return tuple(replace(claim_meta(cid), check=fn) for cid, fn in CHECKS.items())


CLAIMS = _build_claims()
_BY_ID = {c.id: c for c in CLAIMS}


def _claim(cid: str) -> Claim:
    return _BY_ID[cid]  # the ledger's claim, with its check


def replay_lemma1(case: dict) -> dict:
    return _lemma1_case(case)


#: Mutants (deliberately wrong variants) each check accepts; see tests/test_lemma_mutants.py.
MUTANTS = {
    "lemma1.eq5": {"storage": "phi_without_half"},
    "lemma1.eq5/flip": {"w_rel": "flipped_w_ij"},
    "lemma1.passivity": {"w_rel": "flipped_w_ij"},
    "lemma1.passivity/half": {"storage": "half_phi"},
    "model.eq3": {"w_rel": "flipped_w_ij"},
    "model.eq4": {"variant": "angle_for_sine"},
    "model.trace_kinetic": {"variant": "factor1"},
    "model.trace_hat": {"variant": "sign"},
    "proof.eq17": {"variant": "sign"},
    "lemma2.eq7": {"variant": "no_sqrt"},
    "lemma2.eq8": {"factor": "1/2"},
    "proof.eq15": {"pairs": "directed"},
    "proof.eq26": {"pairs": "directed"},
    "proof.eq25": {"pairs": "directed"},
    "proof.eq24.tree": {"graphs": "any"},
    "proof.eq28": {"eigenvalue": "max"},
}

def _guarded(kind: str, fn: Callable[[dict], dict]) -> Callable[[dict], dict]:
    """A replayer that turns a malformed case into a ConfigError naming the field (exit 2)."""
    def run(case: dict) -> dict:
        try:
            return fn(case)
        except KeyError as exc:
            raise ConfigError(f"{kind} case: missing field {exc}") from None
        except (ValueError, TypeError, IndexError, ZeroDivisionError, AttsyncError) as exc:
            raise ConfigError(f"{kind} case: bad value ({type(exc).__name__}: {exc})") from None
    return run


REPLAYERS = {kind: _guarded(kind, fn) for kind, fn in {
    "algebraic-identity": replay_algebraic,
    "lemma1-kinematics": replay_lemma1,
    "lemma1-constant": replay_lemma1_constant,
    "lemma2-exact": replay_lemma2,
    "exact-eq25-term": replay_exact_eq25_term,
    "exact-eq27": replay_exact_eq27,
}.items()}
