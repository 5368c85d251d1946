r"""Every claim's statement in LaTeX (math mode), in ONE table: claim id -> LaTeX.

:func:`~attsync_verify.ledger.claims.all_claims` gives a claim whose module set no ``latex`` the
entry of :data:`LATEX` (so the check modules stay as they are); the report page renders it to
MathML when the page is built (:mod:`attsync_verify.report.render`, with latex2mathml).

Notation, as in PAPER.md: ``\omega_i`` is the paper's ``w_i``; ``\operatorname{skew}(A)^\vee`` is
``skew_vee(A)``; ``\mathcal{N}_i`` the neighbours of body i; ``T`` the delay; ``A \succeq B`` means
``A - B`` positive semidefinite. Words go in ``\text{...}``. A claim added later gets its row here
(or sets ``Claim.latex`` itself); a test holds every claim of the ledger to having one that
latex2mathml converts without unknown commands.

>>> latex_of("lemma2.eq8")[:15]
'\\operatorname{t'
>>> latex_of("no.such.claim")
''
"""

from __future__ import annotations

__all__ = ["LATEX", "latex_of"]

_SV = r"\operatorname{skew}"          # skew(A); skew_vee(A) is \operatorname{skew}(A)^{\vee}
_TR = r"\operatorname{tr}"
_SUMIJ = r"\sum_{i}\sum_{j\in\mathcal{N}_i}"
_SUMILJ = r"\sum_{i}\sum_{l}\sum_{j\in\mathcal{N}_i}"
_RULE = r"K_{D,i}\succeq T k_P \left|\mathcal{N}_i\right| I"
_EQ16 = (r"\dot V=-\frac{k_v}{2}" + _SUMIJ + r"\left\lVert \omega_i-R_i^\top R_j(t-T)\,\omega_j(t-T)\right\rVert^2"
         r"-\sum_i \omega_i^\top (K_{D,i}+P_i)\,\omega_i+k_P" + _SUMIJ + r" X_{ij}")
_W = (r"W=V+\frac{k_P}{2}" + _SUMIJ + r"\int_{-T}^{0}\int_{t+\theta}^{t}\lVert\omega_j(s)\rVert^2"
      r"\,\text{d}s\,\text{d}\theta")
_Q = r"Q_j(t)=\int_{t-T}^{t}(s-t+T)\lVert\omega_j(s)\rVert^2\,\text{d}s"
_S = r"S=R_l^\top R_i+R_i^\top R_l"
_E = r"e_{ij}=\omega_i-R_i^\top R_j(r-T)\,\omega_j(r-T)"
_J = r"J=R_j^\top R_i"

#: claim id -> its statement in LaTeX (math mode, no surrounding ``$``)
LATEX: dict[str, str] = {
    # -- the model
    "model.eq3": r"\frac{\text{d}}{\text{d}t}\left(R_j^\top R_i\right)=R_j^\top R_i\,S\!\left(\omega_i-R_i^\top R_j\,"
                 r"\omega_j\right)",
    "model.eq4": _SV + r"(R_j^\top R_i)=\tfrac{1}{2}\left(R_j^\top R_i-R_i^\top R_j\right),\quad " + _SV
                 + r"(R)^{\vee}=\sin\theta\,n",
    "model.trace_kinetic": _TR + r"\left(\dot R^\top \dot R\right)=2\,\omega^\top\omega\quad\text{for }\dot R=R\,S(\omega)",
    "model.trace_hat": _TR + r"\left(A\,S(\omega)\right)=-2\," + _SV + r"(A)^{\vee\top}\omega\quad\text{for every }"
                       r"A\in\mathbb{R}^{3\times 3}",
    # -- Lemma 1 and Lemma 2
    "lemma1.eq5": r"\int_0^t \omega_{ij}^\top\," + _SV + r"(R_j^\top R_i)^{\vee}\,\text{d}r=\phi\!\left(R_j^\top(t)R_i(t)"
                  r"\right)-\phi\!\left(R_j^\top(0)R_i(0)\right)",
    "lemma1.passivity": r"\int_0^t \omega_{ij}^\top\," + _SV + r"(R_j^\top R_i)^{\vee}\,\text{d}r\ge-\phi\!\left("
                        r"R_j^\top(0)R_i(0)\right)",
    "lemma2.eq7": r"\int_0^t " + _TR + r"(A^\top B)\,\text{d}r\le\left[\int_0^t " + _TR + r"(A^\top A)\,\text{d}r"
                  r"\right]^{1/2}\left[\int_0^t " + _TR + r"(B^\top B)\,\text{d}r\right]^{1/2}",
    "lemma2.eq8": _TR + r"\left\{\left[\int_0^t A\,\text{d}r\right]^\top\left[\int_0^t A\,\text{d}r\right]\right\}"
                  r"\le t\int_0^t " + _TR + r"(A^\top A)\,\text{d}r",
    "lemma2.eq8_sharp": r"\forall c<1\ \exists A:\ " + _TR + r"\left\{\left[\int_0^t A\right]^\top\left[\int_0^t A"
                        r"\right]\right\}>c\,t\int_0^t " + _TR + r"(A^\top A)",
    # -- the proof of Theorem 1
    "proof.eq15": r"\frac{1}{2}" + _SUMIJ + r"\left(\omega_i-R_i^\top R_j\omega_j\right)^\top" + _SV
                  + r"(R_j^\top R_i)^{\vee}=" + _SUMIJ + r"\omega_i^\top" + _SV + r"(R_j^\top R_i)^{\vee}",
    "proof.eq16": _EQ16,
    "proof.eq17": r"X_{ij}=-\frac{1}{2}" + _TR + r"\left\{\left(R_j-R_j(t-T)\right)^\top R_i\,S(\omega_i)\right\}",
    "proof.eq18": r"\int_0^t X_{ij}\,\text{d}r\le\frac{T}{2}\int_0^t\left(\omega_i^\top\omega_i+\omega_j^\top\omega_j"
                  r"\right)\text{d}r",
    "proof.eq18.rest": r"\text{(18) for every ordered pair }(i,j)\text{, rest history }\omega=0\text{ on }[-T,0]",
    "proof.eq18.nonrest": r"\text{(18) for every ordered pair }(i,j)\text{, non-rest histories}",
    "proof.eq18.corrected": r"\int_0^t X_{ij}\le\frac{T}{2}\int_0^t\left(\lVert\omega_i\rVert^2+\lVert\omega_j\rVert^2"
                            r"\right)+\frac{Q_j(0)-Q_j(t)}{2},\quad " + _Q,
    "proof.eq20": r"V(t)+\frac{k_v}{2}" + _SUMIJ + r"\int_0^t\lVert e_{ij}\rVert^2+\sum_i\int_0^t\omega_i^\top(P_i+D_i)"
                  r"\,\omega_i\le V(0),\quad D_i=K_{D,i}-k_P T\left|\mathcal{N}_i\right| I,\ " + _E,
    "proof.eq20.rest": r"\text{(20) along trajectories with a rest history }(\omega=0\text{ on }[-T,0])",
    "proof.eq20.nonrest": r"\text{(20) along trajectories with non-rest histories consistent with (1)}",
    "proof.eq20.below_rule": r"K_{D,i}\not\succeq T k_P\left|\mathcal{N}_i\right| I\ (D_i\text{ indefinite}):\ \text{(20) still "
                             r"holds for rest histories}",
    "proof.eq24": r"\lim_{t\to\infty}\sum_{j\in\mathcal{N}_i}" + _SV + r"(R_j^\top R_i)^{\vee}=0\ \ \forall i;\quad"
                  r"\text{on a tree } " + _SV + r"(R_j^\top R_i)^{\vee}=0\ \ \forall\{i,j\}",
    # -- the proof of Theorem 2
    "proof.eq25": r"\sum_i\sum_l " + _SV + r"(R_l^\top R_i)^{\vee\top}\sum_{j\in\mathcal{N}_i}" + _SV
                  + r"(R_j^\top R_i)^{\vee}=\frac{1}{4}" + _SUMILJ + _TR
                  + r"\left[R_l^\top R_i-R_l^\top R_i R_j^\top R_i\right]",
    "proof.eq25.reading_b": _SV + r"(R_l^\top R_i)^{\vee\top}" + _SV + r"(R_j^\top R_i)^{\vee}=\frac{1}{4}" + _TR
                            + r"\left[R_l^\top R_i-R_l^\top R_i R_j^\top R_i\right]\quad\forall i,l,j",
    "proof.eq26": _SUMILJ + _TR + r"(R_l^\top R_j)=" + _SUMILJ + _TR + r"(R_l^\top R_i)\quad\text{(undirected graph)}",
    "proof.eq27": r"\frac{1}{4}" + _SUMILJ + _TR + r"\left[S-S\,J\right]=0,\quad " + _S + r",\ " + _J,
    "proof.eq27.reading_b": _SUMILJ + _TR + r"\left[S-J\,S\right]=0,\quad " + _S + r",\ " + _J,
    "proof.eq27.reading_c": _SUMILJ + _TR + r"\left[S-R_l^\top R_i+R_i^\top R_l\,J\right]=0,\quad " + _S + r",\ " + _J,
    "proof.eq27.reading_d": _SUMILJ + _TR + r"\left[S-\left(R_l^\top R_i+R_i^\top R_l\,J\right)\right]=0,\quad " + _S
                            + r",\ " + _J,
    "proof.eq28": r"\sum_i\sum_l " + _SV + r"(R_l^\top R_i)^{\vee\top}\sum_{j\in\mathcal{N}_i}" + _SV
                  + r"(R_j^\top R_i)^{\vee}\ge\frac{1}{4}" + _SUMILJ + r"\lambda_{\min}\!\left(R_l^\top R_i+R_i^\top R_l"
                  r"\right)" + _TR + r"\left(I-R_j^\top R_i\right)",
    "proof.eq28.conclusion": r"(25)=0\ \wedge\ (28)\ \Rightarrow\ " + _TR + r"\left(I-R_j^\top R_i\right)=0\ \ "
                             r"\forall\{i,j\}\quad\text{(needs }R_l^\top R_i+R_i^\top R_l\succ 0)",
    # -- the theorems and the simulation section
    "theorem1": r"\text{tree},\ " + _RULE + r"\ \Rightarrow\ " + _SV + r"(R_j^\top R_i)^{\vee}\to 0\ \ \forall i,j",
    "theorem2": r"\text{connected},\ " + _RULE + r",\ R_l^\top R_i+R_i^\top R_l\succ 0\ \forall i,l\ \Rightarrow\ "
                r"\text{synchronization}",
    "theorem2.without_assumption": r"\text{connected},\ " + _RULE + r"\ \Rightarrow\ \text{synchronization}\quad"
                                   r"\text{(without }R_l^\top R_i+R_i^\top R_l\succ 0)",
    "simulation.sim1": r"K_{D,i}=0,\ T=1\,\text{s}\ \Rightarrow\ \text{no synchronization (Fig. 2)}",
    "simulation.sim2": r"K_{D,i}=T k_P\left|\mathcal{N}_i\right| I\ \Rightarrow\ \text{synchronization (Figs. 3-5)}",
    # -- the functional V of (13) and the corrected W
    "functional.monotone": r"\dot V\le 0\ \text{along every trajectory}",
    "functional.monotone.rest": r"\dot V\le 0\ \text{for rest histories }(\omega=0\text{ on }[-T,0])",
    "functional.monotone.rest0": r"\dot V\le 0\ \text{for the rest history and }\omega(0)=0",
    "functional.monotone.paper_gains": r"\dot V\le 0\ \text{on the paper's tree},\ k_v=5,\ k_P=20,\ P_i=5I,\ "
                                       r"K_{D,i}=T k_P\left|\mathcal{N}_i\right| I",
    "functional.V_le_V0": r"V(t)\le V(0)\ \ \forall t\ge 0\quad(" + _RULE + ")",
    "functional.V_le_V0.rest": r"V(t)\le V(0)\ \ \forall t\ge 0\ \text{for rest histories}\quad(" + _RULE + ")",
    "functional.V_le_V0.below_rule": r"K_{D,i}\not\succeq T k_P\left|\mathcal{N}_i\right| I:\ V(t)\le V(0)\ \text{(rest histories)}",
    "functional.W_monotone": _W + r",\quad\dot W\le 0\ \text{for every history}\quad(" + _RULE + ")",
    "functional.W_balance": r"W(t)+\frac{k_v}{2}" + _SUMIJ + r"\int_0^t\lVert e_{ij}\rVert^2+\sum_i\int_0^t\omega_i^\top"
                            r"(P_i+D_i)\,\omega_i\le W(0)\ \text{for every history}",
    "functional.W_monotone.sum_rule": r"K_{D,i}+P_i\succeq T k_P\left|\mathcal{N}_i\right| I\ \Rightarrow\ \dot W\le 0",
    "functional.W_rule_sharp": r"\dot W\le 0\ \text{for every history with }K_{D,i}+P_i=0.8\,T k_P\left|\mathcal{N}_i\right| I",
    "functional.dW_symbolic": r"\dot W=-\frac{k_v}{2}" + _SUMIJ + r"\lVert e_{ij}\rVert^2-\sum_i\omega_i^\top\left("
                              r"K_{D,i}+P_i-k_P T\left|\mathcal{N}_i\right| I\right)\omega_i-k_P\sum_{i,j}\left[\frac{(a_{ij}-b_j)^2}"
                              r"{2}+\left(a_{ij}b_j-X_{ij}\right)\right],\quad a_{ij}=\sqrt{T}\lVert\omega_i\rVert,\ b_j=\left("
                              r"\int_{t-T}^{t}\lVert\omega_j\rVert^2\right)^{1/2}",
    # -- local stability (findings)
    "stability.theorem1_sufficient_local": _RULE + r"\ \Rightarrow\ \operatorname{Re}s<0\ \text{for every non-zero "
                                           r"root of }\det\Delta(s)=0\text{ (over the chart)}",
    "stability.kd0_destabilizes": r"K_{D,i}=0,\ T=1\,\text{s}:\ \exists s:\ \det\Delta(s)=0,\ \operatorname{Re}s>0",
    "stability.conservatism": r"\frac{T k_P}{c_{\min}}\ge 1,\quad c_{\min}=\min\{c:\ K_{D,i}=c\,\left|\mathcal{N}_i\right| I"
                              r"\text{ locally stabilizes}\}",
    # -- the convergence argument, the conclusion and the exact findings of issue 12
    'proof.eq14': '\\dot V = -\\tfrac{k_v}{2}\\sum_i\\sum_{j\\in\\mathcal{N}_i} |e_{ij}|^2 - \\sum_i \\omega_i^T (K_{D,i}+P_i)\\omega_i - k_P \\sum_i\\sum_{j\\in\\mathcal{N}_i}\\omega_i^T \\operatorname{skew}^\\vee(R_j^T(t-T)R_i) + \\tfrac{k_P}{2}\\sum_i\\sum_{j\\in\\mathcal{N}_i}(\\omega_i - R_i^T R_j\\omega_j)^T \\operatorname{skew}^\\vee(R_j^T R_i)',
    'proof.eq19': 'V(t) - V(0) \\le -\\tfrac{k_v}{2}\\sum_i\\sum_{j\\in\\mathcal{N}_i}\\int_0^t |e_{ij}|^2 - \\sum_i\\int_0^t \\omega_i^T(K_{D,i} - k_P T \\left|\\mathcal{N}_i\\right| I)\\omega_i - \\sum_i \\int_0^t \\omega_i^T P_i \\omega_i',
    'functional.monotone.paper_gains_two_bodies': '\\dot V \\le 0 \\quad (n = 2,\\ k_v = 5,\\ k_P = 20,\\ P_i = 5I,\\ K_{D,i} = T k_P I)',
    'proof.barbalat.w_bounded': 'V \\in L_\\infty \\Rightarrow |\\omega_i(t)| \\le \\big(2V(0)/\\lambda_{\\min}(H_i)\\big)^{1/2}',
    'proof.barbalat.tau_bounded': '\\sup_t |e_{ij}| < \\infty,\\quad \\sup_t |\\tau_i| < \\infty',
    'proof.barbalat.dw_bounded': '\\sup_t |\\dot\\omega_i| < \\infty',
    'proof.barbalat.uniform_continuity': 'e_{ij},\\ \\omega_i \\text{ uniformly continuous}',
    'proof.barbalat.L2': 'e_{ij} \\in L_2,\\quad \\omega_i \\in L_2',
    'proof.barbalat.w_to_0': 'e_{ij} \\to 0,\\quad \\omega_i \\to 0',
    'proof.barbalat.dw_to_0': '\\dot\\omega_i \\to 0',
    'proof.eq21': 'H_i\\dot\\omega_i - S(H_i\\omega_i)\\omega_i = -k_v\\sum_{j\\in\\mathcal{N}_i} e_{ij} - k_P\\sum_{j\\in\\mathcal{N}_i} \\operatorname{skew}^\\vee(R_j^T(t-T)R_i) - (K_{D,i}+P_i)\\omega_i',
    'proof.eq22': '\\sum_{j\\in\\mathcal{N}_i} \\operatorname{skew}^\\vee(R_j^T(t-T) R_i) \\to 0',
    'proof.eq23': 'R_j^T(t-T) R_j - I = R_j^T(t-T)\\,\\dot R_j(\\xi)\\,T \\ \\text{ for some } \\xi\\in[t-T,t]',
    'proof.eq23.limit': 'R_j^T(t-T) R_j(t) \\to I',
    'proof.eq24.tree': '\\text{tree},\\ \\sum_{j\\in\\mathcal{N}_i} \\operatorname{skew}^\\vee(R_j^T R_i) = 0\\ \\forall i \\Rightarrow \\operatorname{skew}^\\vee(R_j^T R_i) = 0\\ \\forall (i,j)\\in E',
    'proof.tree.all_pairs': '\\operatorname{skew}^\\vee(R_j^T R_i) = 0\\ \\forall (i,j)\\in E \\Rightarrow \\operatorname{skew}^\\vee(R_j^T R_i) = 0\\ \\forall i,j',
    'theorem1.generic': '\\text{tree},\\ K_{D,i} \\ge T k_P \\left|\\mathcal{N}_i\\right| I \\Rightarrow R_j^T R_i \\to I\\ \\ \\forall i,j\\ \\text{(a.e. initial condition)}',
    'definition.synchronization': '\\operatorname{skew}^\\vee(R_j^T R_i) \\to 0 \\Rightarrow R_j^T R_i \\to I',
    'simulation.sim1.kd_spd': "K_{D,i} \\succ 0\\ \\text{(Sec. 3) for simulation 1's } K_{D,i} = 0",
    'conclusion.stable': 'K_{D,i} \\ge T k_P \\left|\\mathcal{N}_i\\right| I \\Rightarrow \\text{the closed loop is stable}',
    'conclusion.any_delay': '\\forall T > 0 \\text{ known}:\\ K_{D,i} = T k_P \\left|\\mathcal{N}_i\\right| I \\Rightarrow R_j^T R_i \\to I',
}


def latex_of(claim_id: str) -> str:
    """The LaTeX statement of a claim ('' when the table has none)."""
    return LATEX.get(claim_id, "")
