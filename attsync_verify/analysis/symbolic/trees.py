"""The tree step after (24): on a tree, ``sum_{j in N_i} skew_vee(R_j^T R_i) = 0`` for every i forces
``skew_vee(R_j^T R_i) = 0`` on every edge. Proved for EVERY tree by induction on the number of nodes (leaf
removal), each step checked; and, as a companion, the exact rank of the incidence matrix of every
non-isomorphic tree up to 10 nodes.

The argument (:func:`tree_induction`):

1. ``odd``: ``skew_vee(A^T) = -skew_vee(A)`` for a generic 3x3 A (sympy). With ``x_e = skew_vee(R_b^T R_a)``
   for each edge ``e = (a, b)``, the node sum at i is ``sum_{e = (i, .)} x_e - sum_{e = (., i)} x_e``: the
   node sums of (24) are ``(B kron I_3) x`` with B the signed n x (n - 1) incidence matrix. So the claim is
   ``B y = 0 => y = 0`` (full column rank), applied to each of the three components.
2. ``leaf``: a tree on n >= 2 nodes has a leaf. Handshake: ``sum_i deg(i) = 2 |E| = 2 (n - 1)``; a connected
   graph on n >= 2 nodes has every degree >= 1, and if every degree were >= 2 the sum would be >= 2n. The
   check: ``2 |E| - 2 n < 0`` for symbolic n (sympy). With c independent cycles (``|E| = n - 1 + c``) it fails
   for every c >= 1: the step needs the tree.
3. ``leaf_row``: order the leaf l last and its edge e last. Then ``B = [[B', c], [0, s]]`` with ``s = +-1`` (the
   leaf meets only e) and B' the incidence matrix of the tree with l removed (connected: a path between two
   other nodes never passes through a node of degree 1; n - 2 edges on n - 1 nodes: a tree). sympy multiplies
   the blocks for a symbolic size m: ``B (y', y_e) = (B' y' + c y_e, s y_e)``; so ``B y = 0`` gives ``y_e = 0``
   (``s != 0``) and then ``B' y' = 0``.
4. ``base``: n = 2: ``B = [1, -1]^T`` has rank 1 (exact). (n = 1: no edges, nothing to show.)

By induction every tree's B has full column rank, so (24) forces every ``x_e = 0``. Nothing here says
``R_j^T R_i = I``: a half turn has ``skew_vee = 0`` (``definition.skew_vee_zero_set``).
"""

from __future__ import annotations

import time
from fractions import Fraction
from typing import Any

import sympy as sp  # type: ignore[import-untyped]  # sympy ships no type information

from .ring import GENERIC_SUBST, Ctx, is_zero, vee_skew

__all__ = ["tree_induction", "incidence_rank", "tree_ranks"]


def _odd() -> bool:
    c = Ctx([], ["A"], [])
    A = c.generic("A")
    return bool(is_zero(vee_skew(A.T) + vee_skew(A)))


def _leaf(cycles: int) -> bool:
    n = sp.Symbol("n", integer=True, positive=True)
    edges = n - 1 + cycles
    return bool((2 * edges - 2 * n).is_negative)      # sum of degrees < 2 n: some degree is at most 1


def _leaf_row() -> bool:
    m = sp.Symbol("m", integer=True, positive=True)
    s = sp.Symbol("s", nonzero=True)                 # +-1: the leaf's row meets only its edge
    Bp, c = sp.MatrixSymbol("Bp", m, m - 1), sp.MatrixSymbol("c", m, 1)
    yp, ye = sp.MatrixSymbol("yp", m - 1, 1), sp.MatrixSymbol("ye", 1, 1)
    B = sp.BlockMatrix([[Bp, c], [sp.ZeroMatrix(1, m - 1), s * sp.Identity(1)]])
    prod = sp.block_collapse(B * sp.BlockMatrix([[yp], [ye]]))
    top, bottom = prod.blocks[0, 0], prod.blocks[1, 0]
    leaf_forces_zero = sp.simplify(bottom - s * ye) == sp.ZeroMatrix(1, 1) and bool(s.is_nonzero)
    rest = sp.simplify(top.subs(ye, sp.ZeroMatrix(1, 1)) - Bp * yp)
    return bool(leaf_forces_zero and rest == sp.ZeroMatrix(m, 1))


def _base() -> bool:
    return sp.Matrix([[1], [-1]]).rank() == 1


def tree_induction(*, cycles: int = 0) -> dict:
    """The induction by leaf removal (module docstring) as a proof record: ``proved`` only when every step
    checks. ``cycles`` (a MUTANT when > 0: graphs with that many independent cycles, ``|E| = n - 1 + c``)
    breaks the leaf step, and the proof is not claimed."""
    t0 = time.perf_counter()
    steps = {"odd": _odd(), "leaf": _leaf(cycles), "leaf_row": _leaf_row(), "base": _base()}
    ok = all(steps.values())
    failed = [k for k, v in steps.items() if not v]
    graphs = "every tree" if cycles == 0 else f"every connected graph with {cycles} independent cycle(s)"
    return {"verdict": "proved" if ok else "inconclusive",
            "statement": f"on {graphs}, sum_(j in N_i) skew_vee(R_j^T R_i) = 0 for every i forces skew_vee(R_j^T R_i) "
                         "= 0 on every edge: the node sums are (B kron I_3) x, and B (n x (n - 1), signed incidence) "
                         "has full column rank, by induction on n removing a leaf",
            "substitutions": [
                "odd: skew_vee(A^T) = -skew_vee(A), " + GENERIC_SUBST + f" [{'ok' if steps['odd'] else 'FAILS'}]",
                "leaf: sum_i deg(i) = 2|E| = 2(n - 1) < 2n, so some node of a connected graph on n >= 2 nodes has "
                f"degree 1 (symbolic n; |E| = n - 1 + {cycles}) [{'ok' if steps['leaf'] else 'FAILS'}]",
                "leaf_row: B = [[B', c], [0, s]], s = +-1: B (y', y_e) = (B' y' + c y_e, s y_e), so B y = 0 gives "
                "y_e = 0 and B' y' = 0, B' the incidence matrix of the tree without the leaf (symbolic size m) "
                f"[{'ok' if steps['leaf_row'] else 'FAILS'}]",
                f"base: n = 2, B = [1, -1]^T has rank 1 (exact) [{'ok' if steps['base'] else 'FAILS'}]",
                "the tree without a leaf is a tree (a path between two other nodes avoids a degree-1 node; "
                "n - 2 edges on n - 1 nodes): elementary, not machine-checked"],
            "residual": "0" if ok else f"steps that fail: {', '.join(failed)}",
            "runtime_s": round(time.perf_counter() - t0, 3)}


def incidence_rank(n: int, edges: list[tuple[int, int]]) -> int:
    """The exact rank (Gaussian elimination in rational arithmetic) of the signed incidence matrix of a graph on
    ``n`` nodes (0-based edges)."""
    rows = [[Fraction(0)] * len(edges) for _ in range(n)]
    for k, (a, b) in enumerate(edges):
        rows[a][k], rows[b][k] = Fraction(1), Fraction(-1)
    rank = 0
    for col in range(len(edges)):
        pivot = next((r for r in range(rank, n) if rows[r][col] != 0), None)
        if pivot is None:
            continue
        rows[rank], rows[pivot] = rows[pivot], rows[rank]
        for r in range(n):
            if r != rank and rows[r][col] != 0:
                f = rows[r][col] / rows[rank][col]
                rows[r] = [x - f * y for x, y in zip(rows[r], rows[rank], strict=True)]
        rank += 1
    return rank


def tree_ranks(*, max_nodes: int = 10, extra_edge: bool = False) -> dict[str, Any]:
    """The exact rank of the incidence matrix of every non-isomorphic tree on 2..``max_nodes`` nodes
    (``networkx.nonisomorphic_trees``; the rank does not depend on the labelling: relabelling permutes rows
    and columns). ``extra_edge`` (a MUTANT) adds an edge between the two ends of a longest path, closing a
    cycle. Returns the counts per size, the number checked and the first graph whose rank is below its edge
    count (None if none)."""
    import networkx as nx

    counts: dict[int, int] = {}
    first_failure: dict[str, Any] | None = None
    checked = 0
    for n in range(2, max_nodes + 1):
        counts[n] = 0
        for tree in nx.nonisomorphic_trees(n):
            edges = sorted((min(a, b), max(a, b)) for a, b in tree.edges())
            if extra_edge and n >= 3:
                a = max(nx.shortest_path_length(tree, 0).items(), key=lambda kv: kv[1])[0]
                b = max(nx.shortest_path_length(tree, a).items(), key=lambda kv: kv[1])[0]
                edges.append((min(a, b), max(a, b)))
            rank = incidence_rank(n, edges)
            counts[n] += 1
            checked += 1
            if rank != len(edges) and first_failure is None:
                first_failure = {"n": n, "edges": [[a + 1, b + 1] for a, b in edges], "rank": rank,
                                 "columns": len(edges)}
    return {"counts": counts, "checked": checked, "first_failure": first_failure}
