"""Analysis of trajectories and of the paper's algebra:

- the lemmas and proof steps: both sides of each (:mod:`.lemmas`), exact (rational) objects and
  counterexamples (:mod:`.exact`), the convergence chain (21)-(24) along trajectories
  (:mod:`.convergence`), seeded samplers (:mod:`.sampling`);
- the functionals V and W (:mod:`.functional`) and the a-priori certificates from W(0)
  (:mod:`.certificates`, with the graphs' level sets in :mod:`.level_sets` and the histories' delay
  integrals in :mod:`.history_integrals`);
- Theorem 2's assumption and sync verdicts (:mod:`.theorem2`), its all-pairs margin in O(n) memory
  (:mod:`.margins`, :mod:`.margins_kernel`);
- local stability about synchronization and about any equilibrium (:mod:`.stability`,
  :mod:`.linearize`, :mod:`.stability_chart`, :mod:`.equilibria`, :mod:`.equilibrium_stability`),
  certified roots in ball arithmetic (:mod:`.certified`);
- every sympy proof (:mod:`.symbolic`, the only place sympy is imported).
"""

__all__ = ["lemmas", "exact", "convergence", "sampling", "functional", "certificates", "level_sets",
           "history_integrals", "theorem2", "margins", "margins_kernel", "stability", "linearize", "stability_chart",
           "equilibria", "equilibrium_stability", "certified", "symbolic"]
