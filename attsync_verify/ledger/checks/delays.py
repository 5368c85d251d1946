"""Findings about per-link delays (issue 22): what the paper's proof gives when every link has its own
constant delay ``T_ij`` (body i receives body j's data ``T_ij`` late; symmetric or not).

* ``delays.W_per_link`` -- the corrected functional with one window per ordered pair,
  ``W = V + sum_ij (k_P/(2 alpha_ij)) int_{t-T_ij}^t (s - t + T_ij) |w_j|^2 ds`` (``V`` with
  ``(k_v/2) sum_ij int_{t-T_ij}^t |w_j|^2``), satisfies
  ``dW/dt <= -(k_v/2) sum|e_ij|^2 - sum_i w_i^T (K_D,i + P_i - c_i I) w_i`` with
  ``c_i = (k_P/2) sum_{j in N_i} (alpha_ij T_ij + T_ji / alpha_ji)``, for every Young weight
  ``alpha_ij > 0`` and every history: the algebraic assembly is reduced to exactly 0 by sympy on every
  graph (node terms and per-edge pairs with their own delays and weights), and the one analytic step,
  ``|X_ij| <= |w_i| (T_ij int_{t-T_ij}^t |w_j|^2)^(1/2)``, is the one-delay step with ``T_ij`` (its algebraic
  part, ``skew_frobenius``, is the same sympy step). So each body's rule sums the delays it receives with
  AND the ones it sends with; the split between the two is a free choice (``alpha``) at a fixed product
  ``T_ij^2``; with ``alpha = 1`` it is the average ``(k_P/2) sum_j (T_ij + T_ji)``
  (:func:`attsync_verify.core.system.per_link_rule`).

Not yet in the ledger (issue 22 lists them): the sampled W along per-link runs, ``delays.uniform_rule_tmax``,
``delays.per_link_rule`` (its savings against ``T_max``), ``delays.asymmetric`` and
``delays.average_not_enough``.
"""

from __future__ import annotations

from ..budget import Budget
from ..claims import Claim, ClaimResult, Mutant
from ..evidence.delays import DW_PER_LINK
from ..evidence.symbolic import StepRecord, dW_kind
from ..notation import SUM_IJ

_SKEW = dW_kind("skew_frobenius")


def check_W_per_link(_budget: Budget, *, symbolic_dW_per_link: StepRecord, symbolic_dW_skew_frobenius: StepRecord,
                     share: str = "young") -> ClaimResult:
    """``proved`` when the per-link assembly and the algebraic part of the analytic step reduce to exactly 0.

    ``share`` (a mutant's variant) splits ``c_i`` otherwise than the derivation does; the assembly is then
    recomputed here with that split (on one edge: the named-graph cross-check is the evidence's)."""
    step = symbolic_dW_per_link
    if share != "young":
        from ...analysis.symbolic.functional import dW_per_link_step  # sympy, only for a mutant

        step = StepRecord.from_record(dW_per_link_step(share, graphs=False))
    done = (step, symbolic_dW_skew_frobenius)
    ok = all(s.proved for s in done)
    message = "; ".join(f"{s.name}: residual {s.residual if len(s.residual) < 80 else s.residual[:77] + '...'}"
                        for s in done)
    return W_PER_LINK.result("proved" if ok else "inconclusive", details={"steps": [s.as_json() for s in done],
                                                                           "share": share}, message=message)


W_PER_LINK = Claim(
    id="delays.W_per_link", source="finding", group="functional", equation="W (per-link delays)",
    statement="with per-link delays T_ij (symmetric or not), W = V + sum_ij (k_P/(2 alpha_ij)) int_{t-T_ij}^t "
              "(s - t + T_ij)|w_j|^2 ds satisfies dW/dt <= -(k_v/2) sum|e_ij|^2 "
              "- sum_i w_i^T (K_D,i + P_i - c_i I) w_i, "
              "c_i = (k_P/2) sum_{j in N_i} (alpha_ij T_ij + T_ji/alpha_ji), for any weights alpha_ij > 0 and every "
              "history: each body's rule sums the delays it receives with and those it sends with",
    latex=(r"\dot W\le-\frac{k_v}{2}" + SUM_IJ + r"\lVert e_{ij}\rVert^2-\sum_i\omega_i^\top\left(K_{D,i}+P_i"
           r"-c_i I\right)\omega_i,\quad c_i=\frac{k_P}{2}\sum_{j\in\mathcal{N}_i}\left(\alpha_{ij}T_{ij}"
           r"+\frac{T_{ji}}{\alpha_{ji}}\right)"),
    method="sympy: the per-link assembly of dW/dt reduced to exactly 0 on every graph (per edge, own delays and "
           "weights; cross-checked on named graphs), with the skew/Frobenius step behind the Cauchy-Schwarz bound",
    check=check_W_per_link, requires=(DW_PER_LINK, _SKEW),
    mutants=(Mutant("the receiver carries the whole delay", {"share": "receiver"}, expect=("inconclusive",),
                    why="c_i = k_P sum_j T_ij (receive delays only) is not what the assembly gives: the residual "
                        "is not 0"),
             Mutant("the weight ignored", {"share": "mean"}, expect=("inconclusive",),
                    why="splitting T_ij half and half whatever alpha_ij is leaves a residual unless alpha_ij = 1"),))

CLAIMS: tuple[Claim, ...] = (W_PER_LINK,)
