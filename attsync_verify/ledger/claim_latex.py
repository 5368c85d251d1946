r"""Every claim's statement in LaTeX (math mode), for the report page to typeset (MathML).

:func:`attsync_verify.ledger.claims.all_claims` gives a claim the entry of :data:`LATEX` under its id
when the claim does not carry ``latex`` itself. Notation: :math:`e_{ij} = \omega_i - R_i^T R_j(t-T)
\omega_j(t-T)`, sums over :math:`j \in N_i` are over ordered pairs.
"""

from __future__ import annotations

__all__ = ["LATEX"]

_E = r"e_{ij}"
_SV = r"\operatorname{skew}^\vee"

LATEX: dict[str, str] = {
    "model.eq3": r"\tfrac{d}{dt}(R_j^T R_i) = R_j^T R_i\, S(\omega_i - R_i^T R_j \omega_j)",
    "model.eq4": r"\operatorname{skew}(R_j^T R_i) = \tfrac12 (R_j^T R_i - R_i^T R_j),\quad " + _SV + r"(R) = \sin\theta\, n",
    "model.trace_kinetic": r"\operatorname{tr}(\dot R^T \dot R) = 2\,\omega^T\omega \quad (\dot R = R\,S(\omega))",
    "model.trace_hat": r"\operatorname{tr}(A\,S(\omega)) = -2\, " + _SV + r"(A)^T \omega",
    "lemma1.eq5": r"\int_0^t \omega_{ij}^T " + _SV + r"(R_j^T R_i)\,dr = \varphi(R_j^T R_i)(t) - \varphi(R_j^T R_i)(0)",
    "lemma1.passivity": r"\int_0^t \omega_{ij}^T " + _SV + r"(R_j^T R_i)\,dr \ge -\varphi(R_j^T(0) R_i(0))",
    "lemma2.eq7": r"\int_0^t \operatorname{tr}(A^T B) \le \Big[\int_0^t \operatorname{tr}(A^T A)\Big]^{1/2}"
                  r"\Big[\int_0^t \operatorname{tr}(B^T B)\Big]^{1/2}",
    "lemma2.eq8": r"\operatorname{tr}\Big\{\Big[\int_0^t A\Big]^T\Big[\int_0^t A\Big]\Big\} \le t \int_0^t \operatorname{tr}(A^T A)",
    "lemma2.eq8_sharp": r"\forall c<1\ \exists A:\ \operatorname{tr}\{[\textstyle\int_0^t A]^T[\int_0^t A]\} > c\,t\int_0^t"
                        r" \operatorname{tr}(A^T A)",
    "proof.eq14": r"\dot V = -\tfrac{k_v}{2}\sum_i\sum_{j\in N_i} |" + _E + r"|^2 - \sum_i \omega_i^T (K_{D,i}+P_i)\omega_i"
                  r" - k_P \sum_i\sum_{j\in N_i}\omega_i^T " + _SV + r"(R_j^T(t-T)R_i) + \tfrac{k_P}{2}\sum_i\sum_{j\in N_i}"
                  r"(\omega_i - R_i^T R_j\omega_j)^T " + _SV + r"(R_j^T R_i)",
    "proof.eq15": r"\tfrac12\sum_i\sum_{j\in N_i}(\omega_i - R_i^T R_j \omega_j)^T " + _SV + r"(R_j^T R_i) = "
                  r"\sum_i\sum_{j\in N_i}\omega_i^T " + _SV + r"(R_j^T R_i)",
    "proof.eq16": r"\dot V = -\tfrac{k_v}{2}\sum_i\sum_{j\in N_i} |" + _E + r"|^2 - \sum_i \omega_i^T (K_{D,i}+P_i)\omega_i"
                  r" + k_P \sum_i\sum_{j\in N_i} X_{ij}",
    "proof.eq17": r"X_{ij} = -\tfrac12 \operatorname{tr}\{(R_j - R_j(t-T))^T R_i S(\omega_i)\}",
    "proof.eq18": r"\int_0^t X_{ij}\,dr \le \tfrac{T}{2}\int_0^t (\omega_i^T\omega_i + \omega_j^T\omega_j)\,dr",
    "proof.eq18.rest": r"\int_0^t X_{ij} \le \tfrac{T}{2}\int_0^t (|\omega_i|^2 + |\omega_j|^2)\quad(\omega \equiv 0 \text{ on } [-T,0])",
    "proof.eq18.nonrest": r"\int_0^t X_{ij} \le \tfrac{T}{2}\int_0^t (|\omega_i|^2 + |\omega_j|^2)\quad(\text{non-rest histories})",
    "proof.eq18.corrected": r"\int_0^t X_{ij} \le \tfrac{T}{2}\int_0^t (|\omega_i|^2 + |\omega_j|^2) + \tfrac12(Q_j(0) - Q_j(t))",
    "proof.eq19": r"V(t) - V(0) \le -\tfrac{k_v}{2}\sum_i\sum_{j\in N_i}\int_0^t |" + _E + r"|^2 - \sum_i\int_0^t \omega_i^T"
                  r"(K_{D,i} - k_P T |N_i| I)\omega_i - \sum_i \int_0^t \omega_i^T P_i \omega_i",
    "proof.eq20": r"V(t) + \tfrac{k_v}{2}\sum_i\sum_{j\in N_i}\int_0^t |" + _E + r"|^2 + \sum_i\int_0^t \omega_i^T P_i\omega_i"
                  r" + \sum_i\int_0^t \omega_i^T D_i \omega_i \le V(0)",
    "proof.eq20.rest": r"\text{(20)}\quad(\omega \equiv 0 \text{ on } [-T,0])",
    "proof.eq20.nonrest": r"\text{(20)}\quad(\text{non-rest histories consistent with (1)})",
    "proof.eq20.below_rule": r"\text{(20)}\quad(K_{D,i} < T k_P |N_i| I,\ \omega \equiv 0 \text{ on } [-T,0])",
    "functional.monotone": r"\dot V \le 0",
    "functional.monotone.rest": r"\dot V \le 0 \quad (\omega \equiv 0 \text{ on } [-T,0])",
    "functional.monotone.rest0": r"\dot V \le 0 \quad (\omega \equiv 0 \text{ on } [-T,0],\ \omega(0) = 0)",
    "functional.monotone.paper_gains": r"\dot V \le 0 \quad (k_v = 5,\ k_P = 20,\ P_i = 5I,\ K_{D,i} = T k_P |N_i| I,\ \text{tree})",
    "functional.monotone.paper_gains_two_bodies": r"\dot V \le 0 \quad (n = 2,\ k_v = 5,\ k_P = 20,\ P_i = 5I,\ "
                                                  r"K_{D,i} = T k_P I)",
    "functional.V_le_V0": r"V(t) \le V(0)",
    "functional.V_le_V0.rest": r"V(t) \le V(0) \quad (\omega \equiv 0 \text{ on } [-T,0])",
    "functional.V_le_V0.below_rule": r"V(t) \le V(0) \quad (K_{D,i} < T k_P |N_i| I)",
    "functional.W_monotone": r"\dot W \le 0,\quad W = V + \tfrac{k_P}{2}\sum_i\sum_{j\in N_i}\int_{-T}^0\int_{t+\theta}^t"
                             r" |\omega_j|^2\,ds\,d\theta",
    "functional.W_balance": r"W(t) + \text{dissipation integrals of (20)} \le W(0)",
    "functional.W_monotone.sum_rule": r"\dot W \le 0 \quad (K_{D,i} + P_i \ge k_P T |N_i| I)",
    "functional.W_rule_sharp": r"\dot W \le 0 \quad (K_{D,i} + P_i = 0.8\, k_P T |N_i| I)",
    "functional.dW_symbolic": r"\dot W = -\tfrac{k_v}{2}\sum |" + _E + r"|^2 - \sum_i \omega_i^T(K_{D,i} + P_i - k_P T|N_i| I)"
                              r"\omega_i - k_P\sum_{ij}\big[\tfrac12(a_{ij} - b_j)^2 + (a_{ij} b_j - X_{ij})\big]",
    "proof.barbalat.w_bounded": r"V \in L_\infty \Rightarrow |\omega_i(t)| \le \big(2V(0)/\lambda_{\min}(H_i)\big)^{1/2}",
    "proof.barbalat.tau_bounded": r"\sup_t |" + _E + r"| < \infty,\quad \sup_t |\tau_i| < \infty",
    "proof.barbalat.dw_bounded": r"\sup_t |\dot\omega_i| < \infty",
    "proof.barbalat.uniform_continuity": _E + r",\ \omega_i \text{ uniformly continuous}",
    "proof.barbalat.L2": _E + r" \in L_2,\quad \omega_i \in L_2",
    "proof.barbalat.w_to_0": _E + r" \to 0,\quad \omega_i \to 0",
    "proof.barbalat.dw_to_0": r"\dot\omega_i \to 0",
    "proof.eq21": r"H_i\dot\omega_i - S(H_i\omega_i)\omega_i = -k_v\sum_{j\in N_i} " + _E + r" - k_P\sum_{j\in N_i} " + _SV
                  + r"(R_j^T(t-T)R_i) - (K_{D,i}+P_i)\omega_i",
    "proof.eq22": r"\sum_{j\in N_i} " + _SV + r"(R_j^T(t-T) R_i) \to 0",
    "proof.eq23": r"R_j^T(t-T) R_j - I = R_j^T(t-T)\,\dot R_j(\xi)\,T \ \text{ for some } \xi\in[t-T,t]",
    "proof.eq23.limit": r"R_j^T(t-T) R_j(t) \to I",
    "proof.eq24": r"\sum_{j\in N_i} " + _SV + r"(R_j^T R_i) = 0 \quad (t = \infty)",
    "proof.eq24.tree": r"\text{tree},\ \sum_{j\in N_i} " + _SV + r"(R_j^T R_i) = 0\ \forall i \Rightarrow " + _SV
                       + r"(R_j^T R_i) = 0\ \forall (i,j)\in E",
    "proof.tree.all_pairs": _SV + r"(R_j^T R_i) = 0\ \forall (i,j)\in E \Rightarrow " + _SV + r"(R_j^T R_i) = 0\ \forall i,j",
    "proof.eq25": r"\sum_i\sum_l " + _SV + r"^T(R_l^T R_i)\sum_{j\in N_i} " + _SV + r"(R_j^T R_i) = \tfrac14\sum_i\sum_l"
                  r"\sum_{j\in N_i}\operatorname{tr}[R_l^T R_i - R_l^T R_i R_j^T R_i]",
    "proof.eq25.reading_b": _SV + r"^T(R_l^T R_i)\, " + _SV + r"(R_j^T R_i) = \tfrac14\operatorname{tr}[R_l^T R_i - R_l^T R_i"
                            r" R_j^T R_i]\ \ \forall i, l, j",
    "proof.eq26": r"\sum_i\sum_l\sum_{j\in N_i}\operatorname{tr}(R_l^T R_j) = \sum_i\sum_l\sum_{j\in N_i}\operatorname{tr}(R_l^T R_i)",
    "proof.eq27": r"\tfrac14\sum_i\sum_l\sum_{j\in N_i}\operatorname{tr}[S_{il} - S_{il} R_j^T R_i] = 0,\quad S_{il} = "
                  r"R_l^T R_i + R_i^T R_l",
    "proof.eq27.reading_b": r"\tfrac14\sum\operatorname{tr}[S_{il} - R_j^T R_i S_{il}] = 0",
    "proof.eq27.reading_c": r"\tfrac14\sum\operatorname{tr}[S_{il} - R_l^T R_i + R_i^T R_l R_j^T R_i] = 0",
    "proof.eq27.reading_d": r"\tfrac14\sum\operatorname{tr}[S_{il} - (R_l^T R_i + R_i^T R_l R_j^T R_i)] = 0",
    "proof.eq28": r"\sum_i\sum_l " + _SV + r"^T(R_l^T R_i)\sum_{j\in N_i} " + _SV + r"(R_j^T R_i) \ge \tfrac14\sum_i\sum_l"
                  r"\sum_{j\in N_i}\lambda_{\min}(S_{il})\operatorname{tr}(I - R_j^T R_i)",
    "proof.eq28.conclusion": r"S_{il} \succ 0\ \forall i,l,\ \text{(24)} \Rightarrow \operatorname{tr}(I - R_j^T R_i) = 0\ "
                             r"\forall (i,j)\in E",
    "theorem1": r"\text{tree},\ K_{D,i} \ge T k_P |N_i| I \Rightarrow " + _SV + r"(R_j^T R_i) \to 0\ \ \forall i,j",
    "theorem1.generic": r"\text{tree},\ K_{D,i} \ge T k_P |N_i| I \Rightarrow R_j^T R_i \to I\ \ \forall i,j\ \text{(a.e. "
                        r"initial condition)}",
    "theorem2": r"K_{D,i} \ge T k_P |N_i| I,\ R_l^T R_i + R_i^T R_l \succ 0\ \forall i,l \Rightarrow " + _SV
                + r"(R_j^T R_i) \to 0",
    "theorem2.without_assumption": r"K_{D,i} \ge T k_P |N_i| I \Rightarrow " + _SV + r"(R_j^T R_i) \to 0 \ \text{(any connected "
                                   r"graph)}",
    "definition.synchronization": _SV + r"(R_j^T R_i) \to 0 \Rightarrow R_j^T R_i \to I",
    "simulation.sim1": r"K_{D,i} = 0,\ T = 1 \Rightarrow \text{no synchronization}",
    "simulation.sim1.kd_spd": r"K_{D,i} \succ 0\ \text{(Sec. 3) for simulation 1's } K_{D,i} = 0",
    "simulation.sim2": r"K_{D,i} = T k_P |N_i| I \Rightarrow \text{synchronization}",
    "conclusion.stable": r"K_{D,i} \ge T k_P |N_i| I \Rightarrow \text{the closed loop is stable}",
    "conclusion.any_delay": r"\forall T > 0 \text{ known}:\ K_{D,i} = T k_P |N_i| I \Rightarrow R_j^T R_i \to I",
    "stability.theorem1_sufficient_local": r"K_{D,i} \ge T k_P |N_i| I \Rightarrow \max\{\operatorname{Re} s:\ \det\Delta(s) = 0,"
                                           r"\ s \ne 0\} < 0",
    "stability.kd0_destabilizes": r"K_{D,i} = 0,\ T = 1 \Rightarrow \exists s:\ \det\Delta(s) = 0,\ \operatorname{Re} s > 0",
    "stability.conservatism": r"T k_P / c_{\min}(T) \ge 1,\quad K_{D,i} = c\,|N_i|\,I",
}
