"""Analysis of trajectories and of the paper's algebra: both sides of the lemmas and proof steps
(:mod:`.lemmas`), seeded samplers (:mod:`.sampling`), the functionals V and W (:mod:`.functional`),
Theorem 2's assumption and sync verdicts (:mod:`.theorem2`), local stability (:mod:`.stability`,
:mod:`.stability_chart`), the a-priori certificates from W(0) (:mod:`.certificates`, with the graphs' level
sets in :mod:`.level_sets` and the histories' delay integrals in :mod:`.history_integrals`) and every sympy
proof (:mod:`.symbolic`, the only place sympy is imported).
"""

__all__ = ["lemmas", "sampling", "functional", "theorem2", "stability", "stability_chart", "history_integrals", "level_sets",
           "certificates", "symbolic"]
