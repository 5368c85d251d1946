r"""The LaTeX notation of the claims' statements, in one place (the check modules build their ``latex`` from it).

One notation throughout (a test holds every claim to it): ``^\top`` for the transpose, ``\succeq`` /
``\succ`` for matrix inequalities, ``\operatorname{skew}(A)^{\vee}`` for ``skew_vee(A)``, ``\omega_i`` for the
paper's ``w_i``, ``\mathcal{N}_i`` for the neighbours of body i, ``T`` for the delay; words go in
``\text{...}``. The page renders it to MathML (latex2mathml).

>>> skew_vee(r"R_j^\top R_i")
'\\operatorname{skew}(R_j^\\top R_i)^{\\vee}'
"""

from __future__ import annotations

__all__ = ["SV", "TR", "SUM_IJ", "SUM_ILJ", "RULE", "W_RULE", "E_IJ", "EQ16", "W_DEF", "Q_DEF", "S_IL", "J_JI",
           "skew_vee", "FORBIDDEN"]

SV = r"\operatorname{skew}"          # skew(A); skew_vee(A) is \operatorname{skew}(A)^{\vee}
TR = r"\operatorname{tr}"
SUM_IJ = r"\sum_{i}\sum_{j\in\mathcal{N}_i}"
SUM_ILJ = r"\sum_{i}\sum_{l}\sum_{j\in\mathcal{N}_i}"
#: Theorem 1's rule
RULE = r"K_{D,i}\succeq T k_P \left|\mathcal{N}_i\right| I"
#: the W rule (docs/functional.md)
W_RULE = r"K_{D,i}+P_i\succeq T k_P \left|\mathcal{N}_i\right| I"
E_IJ = r"e_{ij}=\omega_i-R_i^\top R_j(r-T)\,\omega_j(r-T)"
EQ16 = (r"\dot V=-\frac{k_v}{2}" + SUM_IJ + r"\left\lVert \omega_i-R_i^\top R_j(t-T)\,\omega_j(t-T)\right\rVert^2"
        r"-\sum_i \omega_i^\top (K_{D,i}+P_i)\,\omega_i+k_P" + SUM_IJ + r" X_{ij}")
W_DEF = (r"W=V+\frac{k_P}{2}" + SUM_IJ + r"\int_{-T}^{0}\int_{t+\theta}^{t}\lVert\omega_j(s)\rVert^2"
         r"\,\text{d}s\,\text{d}\theta")
Q_DEF = r"Q_j(t)=\int_{t-T}^{t}(s-t+T)\lVert\omega_j(s)\rVert^2\,\text{d}s"
S_IL = r"S=R_l^\top R_i+R_i^\top R_l"
J_JI = r"J=R_j^\top R_i"

#: spellings of the other notation, which no statement may use
FORBIDDEN = (r"^T", r"^{T}", r"\operatorname{skew}^\vee", r"K_{D,i} \ge", r"K_{D,i}\ge")


def skew_vee(arg: str) -> str:
    """``skew_vee(arg)`` in the notation: ``\\operatorname{skew}(arg)^{\\vee}``."""
    return SV + "(" + arg + r")^{\vee}"
