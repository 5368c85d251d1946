r"""Claims about the Lyapunov-Krasovskii functional V of (13) along trajectories, the proof steps
(14), (16), (18), (19), (20), and the corrected functional W (issue 4), one :class:`Claim` each.

What the proof claims and what a reader assumes are recorded separately:

* ``proof.eq14`` / ``proof.eq16`` -- identities for dV/dt: sympy per node and per edge, and a
  4th-order numerical derivative of V whose residual must shrink with the step;
* ``functional.monotone`` -- the reader's assumption dV/dt <= 0 pointwise (the proof never
  claims it: (16) carries the sign-indefinite ``k_P sum X_ij``);
* ``functional.V_le_V0`` -- V(t) <= V(0), the consequence of (20);
* ``proof.eq20`` / ``.rest`` / ``.nonrest``, ``proof.eq19`` and ``proof.eq18`` / ``.rest`` / ``.nonrest`` --
  the integrated balance and bound, separately for rest histories (``w = 0`` on [-T, 0]) and
  for non-rest histories consistent with the kinematics (constant velocity, axis profiles);
* ``proof.eq18.corrected`` -- (18) with the boundary remainder ``(Q_j(0) - Q_j(t))/2`` that
  the swap of integration order drops (holds for every history);
* ``proof.eq20.below_rule`` and ``functional.V_le_V0.below_rule`` -- gains below Theorem 1's
  rule: (20) never uses the rule, so it still holds; what fails is ``D_i >= 0``, and with it
  the bound ``V(t) <= V(0)``;
* ``functional.W_monotone``, ``functional.W_balance``, ``functional.W_monotone.sum_rule``,
  ``functional.W_rule_sharp`` and ``functional.dW_symbolic`` -- the corrected functional W
  (docs/functional.md).

Evidence: the sampled groups of :mod:`attsync_verify.ledger.evidence.functional` (12 runs per group on
path:2, random trees, rings and random cyclic graphs, delays 0.5 or 1, random SPD inertias and gains,
random attitudes, the four histories rest with w(0) = 0, rest with w(0) != 0, constant velocity, axis
profile), the seeded hard families and the exact non-rest cases of
:mod:`attsync_verify.ledger.evidence.functional_targets`. The tests themselves
(:func:`~.functional_cases.sign_test`, :func:`~.functional_cases.identity_test`) and the case files are
in :mod:`.functional_cases`; a violation is confirmed on its single case at dt, dt/2, dt/4.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ...analysis.functional import FunctionalSeries
from ...core import so3
from ...core.network import network_from
from ...core.system import PAPER_INERTIA, System
from ...sim.presets import preset
from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.functional import HISTORY_CYCLE, FunctionalRuns, Group, run_group
from ..evidence.functional_targets import ExactCases, HardFamilies
from ..evidence.symbolic import DW_STEP_NAMES, ProofRecord, StepRecord
from ..notation import E_IJ, EQ16, Q_DEF, RULE, SUM_IJ, W_DEF, W_RULE, skew_vee
from .functional_cases import (
    BALANCE20,
    CASE_KIND,
    DVDT,
    DWDT,
    EQ14_RESIDUAL,
    EQ16_RESIDUAL,
    EQ18,
    EQ18_CORRECTED,
    NONREST_KINDS,
    REST_KINDS,
    V_RISE,
    W_BALANCE,
    Outcome,
    Quantity,
    SeriesMutant,
    case_of,
    confirm,
    identity_test,
    replay_case,
    sign_test,
)

__all__ = ["CLAIMS", "check_nonpositive", "check_identity", "check_identity_proved", "check_sharpness",
           "check_paper_gains", "sharpness_group", "paper_gain_group", "REST_KINDS", "NONREST_KINDS",
           "REST_ASSUMPTION", "DW_STEPS", "kv_quarter_in_V", "kv_quarter_in_eq14", "V_in_place_of_W",
           "eq18_without_remainder", "eq18_quarter_T", "balance_without_delay_correction"]

REST_ASSUMPTION = "rest initial history (w = 0 on [-T, 0])"
_REPLAY = {CASE_KIND: replay_case}


# --------------------------------------------------------------------------- the tests, as a claim's row
def check_nonpositive(claim: Claim, budget: Budget, evidence: FunctionalRuns, quantity: Quantity | str, *,
                      kinds: tuple[str, ...] = HISTORY_CYCLE,
                      mutant: SeriesMutant | None = None, max_confirm: int = 3, note: str = "",
                      exact: ExactCases | None = None, hard: HardFamilies | None = None,
                      families: tuple[str, ...] = ()) -> ClaimResult:
    """The row of ``claim`` from :func:`~.functional_cases.sign_test` (``quantity <= 0`` along the runs)."""
    return sign_test(claim.id, budget, evidence, quantity, kinds=kinds, mutant=mutant, max_confirm=max_confirm,
                     note=note, exact=exact, hard=hard, families=families).result(claim, budget)


def check_identity(claim: Claim, budget: Budget, coarse: FunctionalRuns, fine: FunctionalRuns,
                   quantity: Quantity | str = EQ16_RESIDUAL, *, mutant: SeriesMutant | None = None) -> ClaimResult:
    """The row of ``claim`` from :func:`~.functional_cases.identity_test` (a residual vanishing with the step)."""
    return identity_test(claim.id, budget, coarse, fine, quantity, mutant=mutant).result(claim, budget)


def check_identity_proved(claim: Claim, budget: Budget, coarse: FunctionalRuns, fine: FunctionalRuns,
                          quantity: Quantity | str, proof: ProofRecord, *,
                          mutant: SeriesMutant | None = None) -> ClaimResult:
    """An identity for dV/dt: ``proved`` when the sympy per-node / per-edge proof ``proof`` reduces to 0
    (every graph, matrix gains) AND the trajectory check (4th-order difference of V, Richardson
    estimate) agrees; a trajectory violation wins over the proof (something would be wrong)."""
    res = check_identity(claim, budget, coarse, fine, quantity, mutant=mutant)
    if res.verdict != "holds-on-samples" or mutant is not None:
        return res
    if not proof.proved:
        return res
    return claim.result("proved", samples=res.samples, seed=budget.seed, worst_margin=res.worst_margin,
                        details={**res.details, "symbolic": proof.as_json()},
                        message=f"sympy: dV/dt - rhs is a sum of node terms (the kinetic-energy rate from (2) with "
                                f"the damping torque leaves the gyroscopic work w^T S(H w) w = 0; any matrix "
                                f"K_D,i + P_i) and per-edge terms (zero with free-quaternion rotations), so the "
                                f"identity holds on every graph; along {res.samples} sampled runs {res.message}")


def _split(claim: Claim, budget: Budget, runs: FunctionalRuns, quantity: Quantity, *, hard: HardFamilies,
           exact: ExactCases, mutant: SeriesMutant | None) -> ClaimResult:
    """A paper claim split by history: conditional when it holds for rest histories (sampled runs and the
    hard families rest0, rest) and is violated for non-rest ones (exact case at 0+ first); the paper does
    not say which history it assumes."""
    rest = sign_test(claim.id, budget, runs, quantity, kinds=REST_KINDS, hard=hard, families=("rest0", "rest"),
                     mutant=mutant)
    nonrest = sign_test(claim.id, budget, runs, quantity, kinds=NONREST_KINDS, exact=exact, mutant=mutant)
    details = {"rest": _part(rest), "nonrest": _part(nonrest), "space": rest.space + " | non-rest: " + nonrest.space}
    n = rest.samples + nonrest.samples
    if rest.verdict == "holds-on-samples" and nonrest.verdict == "violated":
        return claim.result("conditional", samples=n, seed=budget.seed, worst_margin=nonrest.worst_margin,
                            counterexample=nonrest.counterexample, certificate=nonrest.certificate, details=details,
                            message=f"holds only under the assumption: {REST_ASSUMPTION} ({rest.samples} rest runs, "
                                    f"max {quantity.description} = {0.0 - (rest.worst_margin or 0.0):.3g}); fails "
                                    f"otherwise: {nonrest.message}")
    if rest.verdict == "violated":
        return claim.result("violated", samples=n, seed=budget.seed, worst_margin=rest.worst_margin,
                            counterexample=rest.counterexample, certificate=rest.certificate, details=details,
                            message=f"fails even for rest histories: {rest.message}")
    verdict = "holds-on-samples" if (rest.verdict == nonrest.verdict == "holds-on-samples") else "inconclusive"
    margins = [m for m in (rest.worst_margin, nonrest.worst_margin) if m is not None]
    if verdict == "holds-on-samples":
        details.update(sampling_kind="mixed", families=_pooled_families(rest, nonrest))
    return claim.result(verdict, samples=n, seed=budget.seed, worst_margin=min(margins) if margins else None,
                        details=details, message=f"rest: {rest.message}; non-rest: {nonrest.message}")


def _pooled_families(rest: Outcome, nonrest: Outcome) -> list[dict[str, Any]]:
    """The families of the rest and the non-rest sign tests of a split claim, each named by its part."""
    out: list[dict[str, Any]] = []
    for label, o in (("rest", rest), ("non-rest", nonrest)):
        fams = o.details.get("families") or [{"family": "runs", "kind": o.details["sampling_kind"], "N": o.samples}]
        out += [{**f, "family": f"{label} {f['family']}"} for f in fams]
    return out


def _part(o: Outcome) -> dict:
    return {"verdict": o.verdict, "message": o.message, **o.details}


# --------------------------------------------------------------------------- W: the rule is sharp
def sharpness_group(fraction: float, *, eps: float = 0.05, tau: float = 0.02, k_P: float = 10.0) -> Group:
    """The two-body case that attains the bound (*) of docs/functional.md to leading order.

    Both bodies at the identity at t = 0; before, they turned about the same axis in opposite
    directions with speed ``eps`` (after a boundary layer of width ``tau`` at s = -T that makes
    ``e_ij(0) = 0``). Damping ``K_D,i + P_i = fraction * T k_P |N_i| I``.
    """
    net = network_from("path:2")
    delay = 1.0
    G = fraction * delay * k_P
    sysm = System.build(net, inertia=PAPER_INERTIA, k_v=1.0, k_P=k_P, P=0.5, K_D=max(G - 0.5, 0.0), delay=delay)
    alpha = np.array([eps, -eps])
    axes = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    desc = {"type": "axis-profile", "axes": axes.tolist(), "alpha": alpha.tolist(), "beta": (-2 * alpha).tolist(),
            "k": 1, "shape": "exp", "tau": tau}
    return Group(network=net, delay=delay, systems=(sysm,), R0=np.stack([np.eye(3)] * 2)[None],
                 w0=(alpha[:, None] * axes)[None], histories=(desc,), kinds=("axis-profile",), dt=delay / 40,
                 t_end=0.5)


def check_sharpness(budget: Budget, *, fraction: float = 0.8) -> ClaimResult:
    """dW/dt <= 0 for every history with damping ``fraction`` of Theorem 1's rule: violated by
    :func:`sharpness_group` when fraction < 1 (while the same history at the rule gives dW/dt < 0)."""
    group = sharpness_group(fraction)
    conf = confirm(group, 0, DWDT)
    at_rule = confirm(sharpness_group(1.0), 0, DWDT)
    v, r = conf.violation, at_rule.violation
    details = {"fraction_of_rule": fraction, "case": conf.as_json(), "same_history_at_the_rule": at_rule.as_json(),
               "leading_order_prediction": 2 * 0.05 ** 2 * 10.0 * (1 - fraction)}
    if conf.survives:
        return RULE_SHARP.result("violated", samples=1, seed=budget.seed, worst_margin=-v.value_dt4,
                                 tolerance=v.rounding_tol, certificate="numerical", details=details,
                                 counterexample=case_of(group, 0, DWDT, conf, RULE_SHARP.id).as_json(),
                                 message=f"with K_D,i + P_i = {fraction:g} T k_P |N_i| I a two-body history gives "
                                         f"dW/dt = {v.value_dt4:.3e} at t = {v.t:.3g} s (estimate "
                                         f"{v.error_estimate_dt2:.1e}); at the rule the same history gives max dW/dt = "
                                         f"{r.value_dt4:.3e}: the rule cannot be weakened for W")
    return RULE_SHARP.result("holds-on-samples", samples=1, seed=budget.seed, worst_margin=-v.value_dt4,
                             details=details, message=f"the constructed history gives max dW/dt = {v.value_dt4:.3e}")


# --------------------------------------------------------------------------- the paper's gains
@dataclass(frozen=True)
class PaperGainSizes:
    """Random attitudes on the paper's tree: ``B`` runs, horizon ``t_end`` seconds."""

    B: int
    t_end: float


PAPER_GAIN_SIZES: Mapping[str, PaperGainSizes] = {"quick": PaperGainSizes(B=8, t_end=10.0),
                                                  "default": PaperGainSizes(B=16, t_end=20.0),
                                                  "thorough": PaperGainSizes(B=64, t_end=40.0)}


def paper_gain_group(budget: Budget, rng: np.random.Generator) -> Group:
    """The paper's tree and second-simulation gains (k_v = 5, k_P = 20, P_i = 5 I, K_D,i at the rule),
    random attitudes (angles up to 0.95 pi), rest history; the odd runs start with w(0) ~ N(0, 1) (kind
    ``rest``), the even ones at rest (``rest0``)."""
    sc = preset("paper-sim2")
    size = budget.pick(PAPER_GAIN_SIZES)
    B = size.B
    v = rng.normal(size=(B, 6, 3))
    v /= np.linalg.norm(v, axis=-1, keepdims=True)
    R0 = so3.exp(v * rng.uniform(0, 0.95 * np.pi, size=(B, 6, 1)))
    moving = np.arange(B) % 2 == 1
    w0 = rng.normal(size=(B, 6, 3)) * moving[:, None, None]
    kinds = tuple("rest" if m else "rest0" for m in moving)
    return Group(network=sc.system.network, delay=sc.system.delay, systems=(sc.system,) * B, R0=R0, w0=w0,
                 histories=({"type": "rest"},) * B, kinds=kinds, dt=0.02, t_end=size.t_end)


def check_paper_gains(claim: Claim, budget: Budget, hard: HardFamilies, *, family: str = "paper_tree",
                      sampled: bool = True) -> ClaimResult:
    """dV/dt <= 0 with the paper's gains and rest histories: the seeded hard ``family`` first, then (with
    ``sampled``) random attitudes on the paper's tree (one batched call, the stream ``budget.rng(claim.id)``)."""
    groups: tuple[Group, ...] = ()
    if sampled:
        groups = (paper_gain_group(budget, budget.rng(claim.id)),)
    ev = FunctionalRuns(rule="meets", factor=1, groups=groups, runs=tuple(run_group(g, 1) for g in groups))
    space = ("the paper's gains (k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I, H), T = 1, rest history: "
             f"{hard.family(family).description}" + ("; random attitudes on the paper's tree (angles up to 0.95 pi), "
                                                    "w(0) = 0 or N(0, 1)" if sampled else ""))
    return sign_test(claim.id, budget, ev, DVDT, kinds=REST_KINDS, hard=hard,
                     families=(family,)).result(claim, budget, space=space)


# --------------------------------------------------------------------------- W: the algebra
#: the algebraic steps of the identity for dW/dt (docs/functional.md) that ``functional.dW_symbolic`` requires, each
#: a sympy residual of :func:`attsync_verify.analysis.symbolic.functional.dW_step` (the evidence
#: ``symbolic_dW_<step>``)
DW_STEPS = DW_STEP_NAMES[:8]
#: the further steps that make dW/dt <= 0 from the identity: X_ij <= a_ij b_j (Cauchy-Schwarz for vectors and in
#: time, the Frobenius invariance and linearity behind X_ij = w_i^T skew_vee(N), the assembly of the bound)
DW_BOUND_STEPS = DW_STEP_NAMES[8:12]


def _step_record(rec: StepRecord, mutated_step: str) -> StepRecord:
    """``rec``, or (when ``mutated_step`` names it: a MUTANT) the step re-run with its statement altered
    (:data:`attsync_verify.analysis.symbolic.functional.MUTATIONS`), which fails."""
    if rec.name != mutated_step:
        return rec
    from ...analysis.symbolic.functional import dW_step  # sympy: only when the mutant runs

    return StepRecord.from_record(dW_step(rec.name, mutated=True))


def proof_chain(records: tuple[StepRecord | ProofRecord, ...], *, mutated_step: str = "") -> dict:
    """Every record of a chain of steps, with ``mutated_step`` (a MUTANT) re-run altered: ``{"proved": all steps
    reduce to 0, "steps": [{"name", "proved"}], "failed": [names]}`` (plain data for a row's details)."""
    recs = [_step_record(r, mutated_step) if isinstance(r, StepRecord) else r for r in records]
    steps = [{"name": r.name, "proved": r.proved} for r in recs]
    failed = [s["name"] for s in steps if not s["proved"]]
    return {"proved": not failed, "steps": steps, "failed": failed}


def with_proof(res: ClaimResult, chain: dict, *, what: str, mutant: SeriesMutant | None) -> ClaimResult:
    """A sampled row upgraded to ``proved`` when the chain of sympy steps ``chain`` (:func:`proof_chain`) proves the
    paper's (or the finding's) statement AND the samples agree; a sampled violation wins over the proof (something
    would be wrong), a series mutant never reads as proved (the proof speaks for the statement only)."""
    details = {**res.details, "proof_chain": chain}
    if res.verdict != "holds-on-samples" or mutant is not None or not chain["proved"]:
        note = "" if chain["proved"] else f" (not proved: the steps {', '.join(chain['failed'])} do not reduce to 0)"
        return replace(res, details=details, message=res.message + note)
    return replace(res, verdict="proved", details=details,
                   message=f"proved: {what} (sympy steps {', '.join(s['name'] for s in chain['steps'])}); along "
                           f"{res.samples} sampled runs the quantity agrees: {res.message}")


def check_dW_symbolic(_budget: Budget, *, symbolic_dW_kinetic: StepRecord, symbolic_dW_kv_square: StepRecord,
                      symbolic_dW_kv_symmetry: StepRecord, symbolic_dW_leibniz_Q: StepRecord,
                      symbolic_dW_fubini_Q: StepRecord, symbolic_dW_skew_frobenius: StepRecord,
                      symbolic_dW_young: StepRecord, symbolic_dW_dW_assembly: StepRecord,
                      steps: tuple[str, ...] = DW_STEPS, mutated_step: str = "") -> ClaimResult:
    """``proved`` when every step of ``steps`` has a sympy residual that reduces to exactly 0 (an exact
    argument: the budget sets nothing); the residuals are the evidence's, one kind per step. ``mutated_step`` (a
    MUTANT) re-runs that step with its statement altered."""
    done = tuple(_step_record(r, mutated_step) for r in (
        symbolic_dW_kinetic, symbolic_dW_kv_square, symbolic_dW_kv_symmetry, symbolic_dW_leibniz_Q,
        symbolic_dW_fubini_Q, symbolic_dW_skew_frobenius, symbolic_dW_young, symbolic_dW_dW_assembly))
    residual = {s.name: s.residual for s in done}
    missing = [s for s in steps if s not in residual]
    ok = not missing and all(residual[s] == "0" for s in steps)
    message = (f"{sum(r == '0' for r in residual.values())}/{len(done)} steps reduce to 0: "
               + "; ".join(residual))
    if missing:
        message += f"; no sympy residual for {', '.join(missing)}"
    return DW_SYMBOLIC.result("proved" if ok else "inconclusive", details={"steps": [s.as_json() for s in done]},
                              message=message)


# --------------------------------------------------------------------------- mutants (wrong variants)
def kv_quarter_in_V(fs: FunctionalSeries) -> FunctionalSeries:
    """V with k_v/4 in place of k_v/2 in its delay term."""
    return fs.replace(V=fs.kinetic + fs.potential + 0.5 * fs.delay_term)


def kv_quarter_in_eq14(fs: FunctionalSeries) -> FunctionalSeries:
    """(14) with k_v/4 in place of k_v/2."""
    return fs.replace(dV14=fs.dV14 - 0.5 * fs.dV_kv)


def V_in_place_of_W(fs: FunctionalSeries) -> FunctionalSeries:
    """W without its extra term (W = V)."""
    return fs.replace(dWdt=fs.dVdt, W=fs.V)


def eq18_without_remainder(fs: FunctionalSeries) -> FunctionalSeries:
    """The corrected (18) without its remainder (the printed (18))."""
    return fs.replace(eq18_remainder=0 * fs.eq18_remainder)


def eq18_quarter_T(fs: FunctionalSeries) -> FunctionalSeries:
    """(18) with T/4 in place of T/2: margin = int X - (1/2)(int X - margin)."""
    return fs.replace(eq18_margin=0.5 * (fs.int_X + fs.eq18_margin))


def balance_without_delay_correction(fs: FunctionalSeries) -> FunctionalSeries:
    """(20) with D_i = K_D,i (the k_P T |N_i| I correction dropped): int_D grows by
    k_P T sum_i |N_i| int |w_i|^2 = k_P sum_ij (int X_ij - margin_ij)."""
    corr = np.asarray(fs.k_P)[..., None] * np.sum(fs.int_X - fs.eq18_margin, axis=-1)
    return fs.replace(balance=fs.balance + corr)


_NO_CORRECTION = Mutant("D_i = K_D,i in (20)", {"mutant": balance_without_delay_correction}, expect=("violated",),
                        why="the k_P T |N_i| I correction dropped: (20) fails already for rest histories")


# --------------------------------------------------------------------------- the checks of the claims
def check_eq14(budget: Budget, *, functional_meets: FunctionalRuns, functional_meets_fine: FunctionalRuns,
               symbolic_proof_eq14_edge: ProofRecord, mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_identity_proved(EQ14, budget, functional_meets, functional_meets_fine, EQ14_RESIDUAL,
                                 symbolic_proof_eq14_edge, mutant=mutant)


def check_eq16(budget: Budget, *, functional_meets: FunctionalRuns, functional_meets_fine: FunctionalRuns,
               symbolic_proof_eq16_edge: ProofRecord, mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_identity_proved(EQ16_CLAIM, budget, functional_meets, functional_meets_fine, EQ16_RESIDUAL,
                                 symbolic_proof_eq16_edge, mutant=mutant)


def check_monotone(budget: Budget, *, functional_meets: FunctionalRuns, functional_exact: ExactCases,
                   mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(MONOTONE, budget, functional_meets, DVDT, exact=functional_exact, mutant=mutant)


def check_monotone_rest(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies,
                        mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(MONOTONE_REST, budget, functional_meets, DVDT, kinds=REST_KINDS, hard=functional_hard,
                             families=("rest", "rest0"), mutant=mutant)


def check_monotone_rest0(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies,
                         mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(MONOTONE_REST0, budget, functional_meets, DVDT, kinds=("rest0",), hard=functional_hard,
                             families=("rest0",), mutant=mutant)


def check_monotone_paper_gains(budget: Budget, *, functional_hard: HardFamilies) -> ClaimResult:
    return check_paper_gains(PAPER_GAINS, budget, functional_hard, family="paper_tree", sampled=True)


def check_monotone_paper_gains_two_bodies(budget: Budget, *, functional_hard: HardFamilies) -> ClaimResult:
    return check_paper_gains(PAPER_GAINS_TWO, budget, functional_hard, family="rest", sampled=False)


def check_V_le_V0(budget: Budget, *, functional_meets: FunctionalRuns, functional_exact: ExactCases,
                  mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(V_LE_V0, budget, functional_meets, V_RISE, exact=functional_exact, mutant=mutant)


def check_V_le_V0_rest(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies,
                       mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(V_LE_V0_REST, budget, functional_meets, V_RISE, kinds=REST_KINDS, hard=functional_hard,
                             families=("rest0", "rest"), mutant=mutant)


def check_eq19(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies,
               functional_exact: ExactCases, mutant: SeriesMutant | None = None) -> ClaimResult:
    return _split(EQ19, budget, functional_meets, BALANCE20, hard=functional_hard, exact=functional_exact,
                  mutant=mutant)


def check_eq20(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies,
               functional_exact: ExactCases, mutant: SeriesMutant | None = None) -> ClaimResult:
    return _split(EQ20, budget, functional_meets, BALANCE20, hard=functional_hard, exact=functional_exact,
                  mutant=mutant)


def check_eq20_rest(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies,
                    symbolic_proof_eq16_edge: ProofRecord, symbolic_proof_eq17: ProofRecord,
                    symbolic_model_trace_kinetic: ProofRecord, symbolic_dW_kv_symmetry: StepRecord,
                    symbolic_dW_leibniz_Q: StepRecord, symbolic_dW_skew_frobenius: StepRecord,
                    symbolic_dW_young: StepRecord, symbolic_dW_cauchy_schwarz_vec: StepRecord,
                    symbolic_dW_frobenius_invariance: StepRecord, symbolic_dW_cauchy_schwarz_time: StepRecord,
                    symbolic_dW_X_bound: StepRecord, symbolic_dW_eq18_rest: StepRecord,
                    symbolic_dW_eq20_rest: StepRecord, mutant: SeriesMutant | None = None,
                    mutated_step: str = "") -> ClaimResult:
    """(20) for rest histories: ``proved`` by (16) integrated, (18) for rest histories (:func:`check_eq18_rest`'s
    chain) and the re-indexing ``kv_symmetry`` (every graph, matrix gains; the rule is not used), with the sampled
    runs beside it. ``mutated_step`` (a MUTANT) re-runs one step altered."""
    res = check_nonpositive(EQ20_REST, budget, functional_meets, BALANCE20, kinds=REST_KINDS, hard=functional_hard,
                            families=("rest0", "rest"), mutant=mutant)
    chain = proof_chain((symbolic_proof_eq16_edge, symbolic_proof_eq17, symbolic_model_trace_kinetic,
                         symbolic_dW_kv_symmetry, symbolic_dW_leibniz_Q, symbolic_dW_skew_frobenius, symbolic_dW_young,
                         symbolic_dW_cauchy_schwarz_vec, symbolic_dW_frobenius_invariance,
                         symbolic_dW_cauchy_schwarz_time, symbolic_dW_X_bound, symbolic_dW_eq18_rest,
                         symbolic_dW_eq20_rest), mutated_step=mutated_step)
    return with_proof(res, chain, mutant=mutant,
                      what="V(t) + dissipation - V(0) = k_P (sum_ij int X_ij - T sum_i |N_i| int |w_i|^2) <= 0 by (16) "
                           "integrated, (18) for the rest history and the re-indexing of the double sum, on every "
                           "graph with matrix-valued gains")


def check_eq20_nonrest(budget: Budget, *, functional_meets: FunctionalRuns, functional_exact: ExactCases,
                       mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(EQ20_NONREST, budget, functional_meets, BALANCE20, kinds=NONREST_KINDS,
                             exact=functional_exact, mutant=mutant)


def check_eq18(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies,
               functional_exact: ExactCases, mutant: SeriesMutant | None = None) -> ClaimResult:
    return _split(EQ18_CLAIM, budget, functional_meets, EQ18, hard=functional_hard, exact=functional_exact,
                  mutant=mutant)


def check_eq18_rest(budget: Budget, *, functional_meets: FunctionalRuns, functional_hard: HardFamilies,
                    symbolic_proof_eq17: ProofRecord, symbolic_model_trace_kinetic: ProofRecord,
                    symbolic_dW_leibniz_Q: StepRecord, symbolic_dW_skew_frobenius: StepRecord,
                    symbolic_dW_young: StepRecord, symbolic_dW_cauchy_schwarz_vec: StepRecord,
                    symbolic_dW_frobenius_invariance: StepRecord, symbolic_dW_cauchy_schwarz_time: StepRecord,
                    symbolic_dW_X_bound: StepRecord, symbolic_dW_eq18_rest: StepRecord,
                    mutant: SeriesMutant | None = None, mutated_step: str = "") -> ClaimResult:
    """(18) for rest histories: ``proved`` by the pointwise bound X_ij <= a_ij b_j <= (T |w_i|^2 + J_j)/2 ((17),
    Cauchy-Schwarz for vectors and in time, the Frobenius steps, tr(dR^T dR) = 2|w|^2, Young) integrated with
    leibniz_Q, and Q_j(0) = 0 for the rest history; the sampled runs beside it. ``mutated_step`` (a MUTANT)
    re-runs one step altered."""
    res = check_nonpositive(EQ18_REST, budget, functional_meets, EQ18, kinds=REST_KINDS, hard=functional_hard,
                            families=("rest0", "rest"), mutant=mutant)
    chain = proof_chain((symbolic_proof_eq17, symbolic_model_trace_kinetic, symbolic_dW_leibniz_Q,
                         symbolic_dW_skew_frobenius, symbolic_dW_young, symbolic_dW_cauchy_schwarz_vec,
                         symbolic_dW_frobenius_invariance, symbolic_dW_cauchy_schwarz_time, symbolic_dW_X_bound,
                         symbolic_dW_eq18_rest), mutated_step=mutated_step)
    return with_proof(res, chain, mutant=mutant,
                      what="int_0^t X_ij <= (T/2) int_0^t (|w_i|^2 + |w_j|^2) - Q_j(t)/2 for the rest history "
                           "(every ordered pair, every graph)")


def check_eq18_nonrest(budget: Budget, *, functional_meets: FunctionalRuns, functional_exact: ExactCases,
                       mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(EQ18_NONREST, budget, functional_meets, EQ18, kinds=NONREST_KINDS,
                             exact=functional_exact, mutant=mutant)


def check_eq18_corrected(budget: Budget, *, functional_meets: FunctionalRuns,
                         mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(EQ18_CORRECTED_CLAIM, budget, functional_meets, EQ18_CORRECTED, mutant=mutant)


def check_eq20_below_rule(budget: Budget, *, functional_below: FunctionalRuns, functional_hard: HardFamilies,
                          mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(EQ20_BELOW, budget, functional_below, BALANCE20, kinds=REST_KINDS, hard=functional_hard,
                             families=("below",), mutant=mutant,
                             note="; (20) never uses the rule: what fails below it is D_i >= 0, see "
                                  "functional.V_le_V0.below_rule")


def check_V_le_V0_below_rule(budget: Budget, *, functional_below: FunctionalRuns, functional_hard: HardFamilies,
                             mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(V_LE_V0_BELOW, budget, functional_below, V_RISE, kinds=REST_KINDS, hard=functional_hard,
                             families=("below",), mutant=mutant)


def _W_proved(claim: Claim, budget: Budget, runs: FunctionalRuns, records: tuple[StepRecord | ProofRecord, ...],
              mutant: SeriesMutant | None, mutated_step: str) -> ClaimResult:
    """The W inequality's row: the sampled runs of ``runs`` and, beside them, the proof by ``records`` (the
    steps of ``functional.dW_symbolic`` and the bound X_ij <= a_ij b_j); both W rules share it."""
    res = check_nonpositive(claim, budget, runs, DWDT, mutant=mutant)
    return with_proof(res, proof_chain(records, mutated_step=mutated_step), mutant=mutant, what=_W_WHAT)


_W_WHAT = ("dW/dt = -(k_v/2) sum|e_ij|^2 - sum w_i^T (K_D,i + P_i - k_P T |N_i| I) w_i - k_P sum_ij [(a_ij - "
           "b_j)^2/2 + (a_ij b_j - X_ij)] (dW_assembly) with X_ij <= a_ij b_j (X_bound): every term <= 0 once "
           "K_D,i + P_i >= k_P T |N_i| I, on every graph with matrix-valued gains, for every history consistent "
           "with (1)")


def check_W_monotone(budget: Budget, *, functional_meets: FunctionalRuns, symbolic_proof_eq17: ProofRecord,
                     symbolic_model_trace_kinetic: ProofRecord, symbolic_dW_kinetic: StepRecord,
                     symbolic_dW_kv_square: StepRecord, symbolic_dW_kv_symmetry: StepRecord,
                     symbolic_dW_leibniz_Q: StepRecord, symbolic_dW_fubini_Q: StepRecord,
                     symbolic_dW_skew_frobenius: StepRecord, symbolic_dW_young: StepRecord,
                     symbolic_dW_dW_assembly: StepRecord, symbolic_dW_cauchy_schwarz_vec: StepRecord,
                     symbolic_dW_frobenius_invariance: StepRecord, symbolic_dW_cauchy_schwarz_time: StepRecord,
                     symbolic_dW_X_bound: StepRecord, mutant: SeriesMutant | None = None,
                     mutated_step: str = "") -> ClaimResult:
    """dW/dt <= 0 under Theorem 1's rule: ``proved`` by the identity (the steps of ``functional.dW_symbolic``) and the
    bound X_ij <= a_ij b_j, with the sampled runs beside it. ``mutated_step`` (a MUTANT) re-runs one step altered."""
    return _W_proved(W_MONOTONE, budget, functional_meets,
                     (symbolic_proof_eq17, symbolic_model_trace_kinetic, symbolic_dW_kinetic, symbolic_dW_kv_square,
                      symbolic_dW_kv_symmetry, symbolic_dW_leibniz_Q, symbolic_dW_fubini_Q, symbolic_dW_skew_frobenius,
                      symbolic_dW_young, symbolic_dW_dW_assembly, symbolic_dW_cauchy_schwarz_vec,
                      symbolic_dW_frobenius_invariance, symbolic_dW_cauchy_schwarz_time, symbolic_dW_X_bound),
                     mutant, mutated_step)


def check_W_balance(budget: Budget, *, functional_meets: FunctionalRuns,
                    mutant: SeriesMutant | None = None) -> ClaimResult:
    return check_nonpositive(W_BALANCE_CLAIM, budget, functional_meets, W_BALANCE, mutant=mutant)


def check_W_sum_rule(budget: Budget, *, functional_sum: FunctionalRuns, symbolic_proof_eq17: ProofRecord,
                     symbolic_model_trace_kinetic: ProofRecord, symbolic_dW_kinetic: StepRecord,
                     symbolic_dW_kv_square: StepRecord, symbolic_dW_kv_symmetry: StepRecord,
                     symbolic_dW_leibniz_Q: StepRecord, symbolic_dW_fubini_Q: StepRecord,
                     symbolic_dW_skew_frobenius: StepRecord, symbolic_dW_young: StepRecord,
                     symbolic_dW_dW_assembly: StepRecord, symbolic_dW_cauchy_schwarz_vec: StepRecord,
                     symbolic_dW_frobenius_invariance: StepRecord, symbolic_dW_cauchy_schwarz_time: StepRecord,
                     symbolic_dW_X_bound: StepRecord, mutant: SeriesMutant | None = None,
                     mutated_step: str = "") -> ClaimResult:
    """dW/dt <= 0 under the sum rule K_D,i + P_i >= T k_P |N_i| I: the same proof as :func:`check_W_monotone` (its
    assembly uses K_D,i + P_i only), with the sampled runs of the sum rule beside it."""
    return _W_proved(W_SUM_RULE, budget, functional_sum,
                     (symbolic_proof_eq17, symbolic_model_trace_kinetic, symbolic_dW_kinetic, symbolic_dW_kv_square,
                      symbolic_dW_kv_symmetry, symbolic_dW_leibniz_Q, symbolic_dW_fubini_Q, symbolic_dW_skew_frobenius,
                      symbolic_dW_young, symbolic_dW_dW_assembly, symbolic_dW_cauchy_schwarz_vec,
                      symbolic_dW_frobenius_invariance, symbolic_dW_cauchy_schwarz_time, symbolic_dW_X_bound),
                     mutant, mutated_step)


# --------------------------------------------------------------------------- the claims
_S = "simulation on seeded random samples (numpy); violations confirmed at dt, dt/2, dt/4"
_SE = _S + "; exact non-rest case at t = 0+ (rational arithmetic)"
_SH = _S + "; seeded hard families"
_DOT_V = r"\dot V\le 0"
_REST_HIST = r"\text{for rest histories }(\omega=0\text{ on }[-T,0])"
_BELOW = r"K_{D,i}\not\succeq T k_P\left|\mathcal{N}_i\right| I"
_DISSIPATION = (r"+\frac{k_v}{2}" + SUM_IJ + r"\int_0^t\lVert e_{ij}\rVert^2+\sum_i\int_0^t\omega_i^\top(P_i+D_i)"
                r"\,\omega_i")

def _dw(*steps: str) -> tuple[str, ...]:
    return tuple("symbolic_dW_" + x for x in steps)


_EQ18_PROOF = ("symbolic_proof_eq17", "symbolic_model_trace_kinetic") + _dw(
    "leibniz_Q", "skew_frobenius", "young", "cauchy_schwarz_vec", "frobenius_invariance", "cauchy_schwarz_time",
    "X_bound", "eq18_rest")
_EQ20_PROOF = ("symbolic_proof_eq16_edge",) + _EQ18_PROOF[:2] + _dw("kv_symmetry") + _EQ18_PROOF[2:] + _dw("eq20_rest")
_W_PROOF = ("symbolic_proof_eq17", "symbolic_model_trace_kinetic") + _dw(*DW_STEPS, *DW_BOUND_STEPS)
_PROOF_W = ("sympy: the identity for dW/dt (functional.dW_symbolic's steps) and X_ij <= a_ij b_j (Cauchy-Schwarz for "
            "vectors and in time, Frobenius invariance, (17), tr(dR^T dR) = 2|w|^2)")


def _step_mutant(step: str, alters: str, expect: tuple[str, ...] = ("holds-on-samples",)) -> Mutant:
    """A mutant that re-runs the sympy step ``step`` with its statement altered (``alters``: as
    :data:`attsync_verify.analysis.symbolic.functional.MUTATIONS` words it)."""
    return Mutant(f"step {step} altered", {"mutated_step": step}, expect=expect,
                  why=f"the sympy step {step} with its statement altered ({alters}) does not reduce to 0: the chain "
                      "no longer proves the claim, and the samples alone cannot make it proved")


EQ14 = Claim(
    id="proof.eq14", source="paper", group="functional", equation="(14)",
    statement="dV/dt = -(k_v/2) sum sum |w_i - R_i^T R_j(t-T) w_j(t-T)|^2 - sum w_i^T (K_D,i + P_i) w_i - k_P sum sum "
              "w_i^T skew_vee(R_j^T(t-T) R_i) + (k_P/2) sum sum (w_i - R_i^T R_j w_j)^T skew_vee(R_j^T R_i)",
    latex=(r"\dot V=-\frac{k_v}{2}" + SUM_IJ + r"\lVert e_{ij}\rVert^2-\sum_i\omega_i^\top(K_{D,i}+P_i)\,\omega_i-k_P"
           + SUM_IJ + r"\omega_i^\top" + skew_vee(r"R_j^\top(t-T)R_i") + r"+\frac{k_P}{2}" + SUM_IJ
           + r"\left(\omega_i-R_i^\top R_j\omega_j\right)^\top" + skew_vee(r"R_j^\top R_i") + r",\quad " + E_IJ),
    method="sympy per node and per edge (free-quaternion rotations, matrix gains) + 4th-order difference of V vs "
           "(14) at dt and dt/2",
    check=check_eq14, requires=("functional_meets", "functional_meets_fine", "symbolic_proof_eq14_edge"),
    replayers=_REPLAY,
    mutants=(Mutant("k_v/4 in (14)", {"mutant": kv_quarter_in_eq14}, expect=("violated",),
                    why="(14) with k_v/4 in place of k_v/2: the residual against V's derivative does not shrink"),))
EQ16_CLAIM = Claim(
    id="proof.eq16", source="paper", group="functional", equation="(16)",
    statement="dV/dt = -(k_v/2) sum sum |w_i - R_i^T R_j(t-T) w_j(t-T)|^2 - sum w_i^T (K_D,i + P_i) w_i + k_P sum sum "
              "X_ij",
    latex=EQ16,
    method="sympy per node and per edge (free-quaternion rotations, matrix gains) + 4th-order difference of V vs "
           "(16) at dt and dt/2",
    check=check_eq16, requires=("functional_meets", "functional_meets_fine", "symbolic_proof_eq16_edge"),
    replayers=_REPLAY,
    mutants=(Mutant("k_v/4 in V's delay term", {"mutant": kv_quarter_in_V}, expect=("violated",),
                    why="V with k_v/4 in place of k_v/2: its derivative is no longer (16)"),))
MONOTONE = Claim(
    id="functional.monotone", source="finding", group="functional", equation="(13)",
    statement="V of (13) is non-increasing along trajectories (dV/dt <= 0); the reader's assumption, not the proof's",
    latex=_DOT_V + r"\ \text{along every trajectory}", method=_SE,
    check=check_monotone, requires=("functional_meets", "functional_exact"), replayers=_REPLAY)
MONOTONE_REST = Claim(
    id="functional.monotone.rest", source="finding", group="functional", equation="(13)",
    statement="dV/dt <= 0 along trajectories with a rest history (w = 0 on [-T, 0]; w(0) = 0 or not)",
    latex=_DOT_V + r"\ " + _REST_HIST, method=_SH,
    check=check_monotone_rest, requires=("functional_meets", "functional_hard"), replayers=_REPLAY)
MONOTONE_REST0 = Claim(
    id="functional.monotone.rest0", source="finding", group="functional", equation="(13)",
    statement="dV/dt <= 0 along trajectories with the rest history and w(0) = 0 (the paper's simulation setting)",
    latex=_DOT_V + r"\ \text{for the rest history and }\omega(0)=0", method=_SH,
    check=check_monotone_rest0, requires=("functional_meets", "functional_hard"), replayers=_REPLAY)
PAPER_GAINS = Claim(
    id="functional.monotone.paper_gains", source="finding", group="functional", equation="(13)",
    statement="with the paper's tree and gains (k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I), dV/dt <= 0 "
              "along rest-history trajectories",
    latex=(_DOT_V + r"\ \text{on the paper's tree},\ k_v=5,\ k_P=20,\ P_i=5I,\ K_{D,i}=T k_P\left|\mathcal{N}_i"
           r"\right| I"),
    method="simulation: a seeded hard family (two adjacent bodies with opposite velocities) + random attitudes; "
           "violations confirmed at dt, dt/2, dt/4",
    check=check_monotone_paper_gains, requires=("functional_hard",), replayers=_REPLAY)
PAPER_GAINS_TWO = Claim(
    id="functional.monotone.paper_gains_two_bodies", source="finding", group="functional", equation="(13)",
    statement="with the paper's gains and inertia on two bodies (k_v = 5, k_P = 20, P_i = 5 I, K_D,i = T k_P |N_i| I), "
              "dV/dt <= 0 along rest-history trajectories",
    latex=_DOT_V + r"\quad(n=2,\ k_v=5,\ k_P=20,\ P_i=5I,\ K_{D,i}=T k_P I)",
    method="simulation: w(0) = +-a v (v: smallest principal axis of H), rest history; confirmed at dt, dt/2, dt/4",
    check=check_monotone_paper_gains_two_bodies, requires=("functional_hard",), replayers=_REPLAY)
V_LE_V0 = Claim(
    id="functional.V_le_V0", source="finding", group="functional", equation="(20)",
    statement="V(t) <= V(0) for all t >= 0 (gains meeting Theorem 1's rule)",
    latex=r"V(t)\le V(0)\ \ \forall t\ge 0\quad(" + RULE + ")", method=_SE,
    check=check_V_le_V0, requires=("functional_meets", "functional_exact"), replayers=_REPLAY)
V_LE_V0_REST = Claim(
    id="functional.V_le_V0.rest", source="finding", group="functional", equation="(20)",
    statement="V(t) <= V(0) for rest histories (gains meeting the rule)",
    latex=r"V(t)\le V(0)\ \ \forall t\ge 0\ \text{for rest histories}\quad(" + RULE + ")", method=_SH,
    check=check_V_le_V0_rest, requires=("functional_meets", "functional_hard"), replayers=_REPLAY)
_SPLIT_REQUIRES = ("functional_meets", "functional_hard", "functional_exact")
EQ19 = Claim(
    id="proof.eq19", source="paper", group="functional", equation="(19)",
    statement="V(t) - V(0) <= -(k_v/2) sum sum int_0^t |w_i - R_i^T R_j(t-T) w_j(t-T)|^2 - sum int_0^t w_i^T (K_D,i - "
              "k_P T |N_i| I) w_i - sum int_0^t w_i^T P_i w_i",
    latex=(r"V(t)-V(0)\le-\frac{k_v}{2}" + SUM_IJ + r"\int_0^t\lVert e_{ij}\rVert^2-\sum_i\int_0^t\omega_i^\top\left("
           r"K_{D,i}-k_P T\left|\mathcal{N}_i\right| I\right)\omega_i-\sum_i\int_0^t\omega_i^\top P_i\,\omega_i,\quad "
           + E_IJ),
    method=_SE + "; (19) is (20) before D_i is named: the same inequality, the same quantity",
    check=check_eq19, requires=_SPLIT_REQUIRES, replayers=_REPLAY, mutants=(_NO_CORRECTION,))
EQ20 = Claim(
    id="proof.eq20", source="paper", group="functional", equation="(20)",
    statement="V(t) + dissipation integrals <= V(0), D_i = K_D,i - k_P T |N_i| I",
    latex=(r"V(t)" + _DISSIPATION + r"\le V(0),\quad D_i=K_{D,i}-k_P T\left|\mathcal{N}_i\right| I,\ " + E_IJ),
    method=_SE, check=check_eq20, requires=_SPLIT_REQUIRES, replayers=_REPLAY, mutants=(_NO_CORRECTION,))
EQ20_REST = Claim(
    id="proof.eq20.rest", source="finding", group="functional", equation="(20)",
    statement="(20) along trajectories with a rest history (w = 0 on [-T, 0])",
    latex=r"\text{(20) along trajectories with a rest history }(\omega=0\text{ on }[-T,0])",
    method="sympy: (16) integrated, (18) for the rest history, the double sum re-indexed; " + _SH,
    check=check_eq20_rest, requires=("functional_meets", "functional_hard") + _EQ20_PROOF, replayers=_REPLAY,
    mutants=(_NO_CORRECTION, _step_mutant("eq20_rest", "D_i = K_D,i")))
EQ20_NONREST = Claim(
    id="proof.eq20.nonrest", source="finding", group="functional", equation="(20)",
    statement="(20) along trajectories with non-rest histories consistent with (1) (constant velocity, axis profiles)",
    latex=r"\text{(20) along trajectories with non-rest histories consistent with (1)}", method=_SE,
    check=check_eq20_nonrest, requires=("functional_meets", "functional_exact"), replayers=_REPLAY)
EQ18_CLAIM = Claim(
    id="proof.eq18", source="paper", group="functional", equation="(18)",
    statement="int_0^t X_ij dr <= (T/2) int_0^t (w_i^T w_i + w_j^T w_j) dr",
    latex=r"\int_0^t X_{ij}\,\text{d}r\le\frac{T}{2}\int_0^t\left(\omega_i^\top\omega_i+\omega_j^\top\omega_j\right)"
          r"\text{d}r",
    method=_SE, check=check_eq18, requires=_SPLIT_REQUIRES, replayers=_REPLAY)
EQ18_REST = Claim(
    id="proof.eq18.rest", source="finding", group="functional", equation="(18)",
    statement="(18) for every ordered pair, rest history",
    latex=r"\text{(18) for every ordered pair }(i,j)\text{, rest history }\omega=0\text{ on }[-T,0]",
    method="sympy: X_ij <= (T |w_i|^2 + J_j)/2 pointwise (as for W), integrated with leibniz_Q, Q_j(0) = 0 at rest; "
           + _SH,
    check=check_eq18_rest, requires=("functional_meets", "functional_hard") + _EQ18_PROOF, replayers=_REPLAY,
    mutants=(Mutant("T/4 in (18)", {"mutant": eq18_quarter_T}, expect=("violated",),
                    why="(T/4) in place of (T/2): the bound is too tight even for rest histories"),
             _step_mutant("eq18_rest", "a constant-velocity history"),
             _step_mutant("cauchy_schwarz_time", "T/2 in place of T")))
EQ18_NONREST = Claim(
    id="proof.eq18.nonrest", source="finding", group="functional", equation="(18)",
    statement="(18) for every ordered pair, non-rest histories",
    latex=r"\text{(18) for every ordered pair }(i,j)\text{, non-rest histories}", method=_SE,
    check=check_eq18_nonrest, requires=("functional_meets", "functional_exact"), replayers=_REPLAY)
EQ18_CORRECTED_CLAIM = Claim(
    id="proof.eq18.corrected", source="finding", group="functional", equation="(18)",
    statement="int_0^t X_ij <= (T/2) int_0^t (|w_i|^2 + |w_j|^2) + (Q_j(0) - Q_j(t))/2, "
              "Q_j(t) = int_{t-T}^t (s - t + T)|w_j(s)|^2 ds, for every history",
    latex=(r"\int_0^t X_{ij}\le\frac{T}{2}\int_0^t\left(\lVert\omega_i\rVert^2+\lVert\omega_j\rVert^2\right)"
           r"+\frac{Q_j(0)-Q_j(t)}{2},\quad " + Q_DEF),
    method=_S, check=check_eq18_corrected, requires=("functional_meets",), replayers=_REPLAY,
    mutants=(Mutant("without the remainder", {"mutant": eq18_without_remainder}, expect=("violated",),
                    why="the remainder (Q_j(0) - Q_j(t))/2 dropped: the printed (18), false for non-rest histories"),))
EQ20_BELOW = Claim(
    id="proof.eq20.below_rule", source="finding", group="functional", equation="(20)",
    statement="with K_D,i below T k_P |N_i| I (D_i indefinite), (20) still holds for rest histories",
    latex=_BELOW + r"\ (D_i\text{ indefinite}):\ \text{(20) still holds for rest histories}", method=_SH,
    check=check_eq20_below_rule, requires=("functional_below", "functional_hard"), replayers=_REPLAY)
V_LE_V0_BELOW = Claim(
    id="functional.V_le_V0.below_rule", source="finding", group="functional", equation="(20)",
    statement="with K_D,i below T k_P |N_i| I, V(t) <= V(0) still holds (rest histories)",
    latex=_BELOW + r":\ V(t)\le V(0)\ \text{(rest histories)}", method=_SH,
    check=check_V_le_V0_below_rule, requires=("functional_below", "functional_hard"), replayers=_REPLAY)
W_MONOTONE = Claim(
    id="functional.W_monotone", source="finding", group="functional", equation="W",
    statement="W = V + (k_P/2) sum_i sum_{j in N_i} int_{-T}^0 int_{t+theta}^t |w_j|^2 ds dtheta has dW/dt <= 0 along "
              "every trajectory, every history consistent with (1), under Theorem 1's rule",
    latex=W_DEF + r",\quad\dot W\le 0\ \text{for every history consistent with (1)}\quad(" + RULE + ")",
    method=_PROOF_W + "; " + _S,
    check=check_W_monotone, requires=("functional_meets",) + _W_PROOF, replayers=_REPLAY,
    mutants=(Mutant("V in place of W", {"mutant": V_in_place_of_W}, expect=("violated",),
                    why="W without its extra term is V, and dV/dt <= 0 is false"),
             _step_mutant("cauchy_schwarz_time", "T/2 in place of T"),
             _step_mutant("dW_assembly", "k_P T |N_i| / 2 in the rule")))
W_BALANCE_CLAIM = Claim(
    id="functional.W_balance", source="finding", group="functional", equation="W",
    statement="W(t) + dissipation integrals of (20) <= W(0) for every history (the corrected (20))",
    latex=r"W(t)" + _DISSIPATION + r"\le W(0)\ \text{for every history}", method=_S,
    check=check_W_balance, requires=("functional_meets",), replayers=_REPLAY)
W_SUM_RULE = Claim(
    id="functional.W_monotone.sum_rule", source="finding", group="functional", equation="W",
    statement="dW/dt <= 0 already when K_D,i + P_i >= T k_P |N_i| I (K_D,i itself below the rule)",
    latex=W_RULE + r"\ \Rightarrow\ \dot W\le 0", method=_S,
    check=check_W_sum_rule, requires=("functional_sum",) + _W_PROOF, replayers=_REPLAY,
    mutants=(_step_mutant("X_bound", "weight |w_i|^2 on B3"),))
RULE_SHARP = Claim(
    id="functional.W_rule_sharp", source="finding", group="functional", equation="W",
    statement="dW/dt <= 0 for every history also with K_D,i + P_i = 0.8 T k_P |N_i| I (below Theorem 1's rule)",
    latex=r"\dot W\le 0\ \text{for every history with }K_{D,i}+P_i=0.8\,T k_P\left|\mathcal{N}_i\right| I",
    method="constructed two-body history attaining the Cauchy-Schwarz bound; confirmed at dt, dt/2, dt/4",
    check=check_sharpness, replayers=_REPLAY, sampling="grid",
    mutants=(Mutant("at the rule", {"fraction": 1.0}, expect=("holds-on-samples",),
                    why="K_D,i + P_i = T k_P |N_i| I: the same history gives dW/dt < 0, nothing is refuted"),))
DW_SYMBOLIC = Claim(
    id="functional.dW_symbolic", source="finding", group="functional", equation="W",
    statement="dW/dt = -(k_v/2) sum|e_ij|^2 - sum w_i^T (K_D,i + P_i - k_P T |N_i| I) w_i - k_P sum_ij "
              "[(a_ij - b_j)^2/2 + (a_ij b_j - X_ij)] with a_ij = sqrt(T)|w_i|, b_j = (int_{t-T}^t |w_j|^2)^(1/2); "
              "each algebraic step",
    latex=(r"\dot W=-\frac{k_v}{2}" + SUM_IJ + r"\lVert e_{ij}\rVert^2-\sum_i\omega_i^\top\left(K_{D,i}+P_i-k_P T"
           r"\left|\mathcal{N}_i\right| I\right)\omega_i-k_P\sum_{i,j}\left[\frac{(a_{ij}-b_j)^2}{2}+\left(a_{ij}b_j"
           r"-X_{ij}\right)\right],\quad a_{ij}=\sqrt{T}\lVert\omega_i\rVert,\ b_j=\left(\int_{t-T}^{t}"
           r"\lVert\omega_j\rVert^2\right)^{1/2}"),
    method="sympy: residuals of each algebraic step reduced to exactly 0",
    check=check_dW_symbolic, requires=_dw(*DW_STEPS),
    mutants=(Mutant("an analytic step demanded as algebra", {"steps": DW_STEPS + ("cauchy_schwarz_in_time",)},
                    expect=("inconclusive",),
                    why="a required step without a sympy residual: the derivation is not proved"),
             _step_mutant("dW_assembly", "k_P T |N_i| / 2 in the rule", expect=("inconclusive",)),
             _step_mutant("kv_symmetry", "a directed graph: A_ji = A_ij dropped", expect=("inconclusive",))))

CLAIMS: tuple[Claim, ...] = (
    EQ14, EQ16_CLAIM, MONOTONE, MONOTONE_REST, MONOTONE_REST0, PAPER_GAINS, PAPER_GAINS_TWO, V_LE_V0, V_LE_V0_REST,
    EQ19, EQ20, EQ20_REST, EQ20_NONREST, EQ18_CLAIM, EQ18_REST, EQ18_NONREST, EQ18_CORRECTED_CLAIM, EQ20_BELOW,
    V_LE_V0_BELOW, W_MONOTONE, W_BALANCE_CLAIM, W_SUM_RULE, RULE_SHARP, DW_SYMBOLIC)
