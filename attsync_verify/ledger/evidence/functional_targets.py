"""Evidence: the targeted families of the functional claims, the same at every budget level (nothing
is sampled), so that a violation does not depend on how many random samples a budget draws.

``functional_hard`` (:class:`HardFamilies`): seeded hard families for rest histories. A rest history
has ``X_ij(0+) = 0``, so nothing can be certified at ``t = 0+``; these families are known to be hard
(certificate ``numerical``: a check confirms a case at dt, dt/2, dt/4):

``rest0``: two bodies, rest history, ``w(0) = 0``, the rule's boundary with weak ``k_v = 0.1`` and
``P_i = 0.01 I``, ``k_P`` in {10, 30}, relative angle 2.5 or 3 rad about a principal axis of the
paper's inertia (inside the sampled space of the functional claims). ``rest``: the 2-body case of the
paper's own gains, ``w(0) = +-a v`` with ``v`` the eigenvector of the smallest eigenvalue of H.
``paper_tree``: the paper's tree and gains, two adjacent bodies at ``+-a v``, the others at rest.
``below``: two bodies with ``K_D,i = 0`` (below the rule), ``k_P = 30``, ``k_v`` 0.1 or 5, ``P_i``
0.2 I or 5 I, relative angle 2.5 rad, rest history, ``w(0) = 0``.

``functional_exact`` (:class:`ExactCases`): exact non-rest cases at ``t = 0+`` (certificate ``exact``).
Two bodies with the paper's gains at the rule (``k_v = 5``, ``k_P = 20``, ``P_i = 5 I``,
``K_D,i = T k_P |N_i| I``, ``T = 1``, the paper's inertia), both at the identity at ``t = 0``. Body 1
turns back and forth about a rational axis ``n_1`` (``w_1(s) = (alpha + beta sin^2(pi s/T)) n_1``, net
turn 0, ``w_1(0) = w_1(-T) = alpha n_1``); body 2 turned by an angle with rational cosine and sine
(pi/2, pi, atan2(4, 3)) about ``n_2`` and is at rest at ``-T`` and at 0. These axis-profile histories
are consistent with (1). Every value entering the right derivative at ``0+`` of ``dV/dt``,
``V(t) - V(0)``, the balance (20) and the bound (18) is rational
(:func:`attsync_verify.analysis.exact.derivatives_at_0plus`), so a sweep over rational ``alpha``, axes
and turns finds the largest exact value of each; ``f(0) = 0`` and ``f'(0+) > 0`` prove ``f > 0`` on
some ``(0, eps)``. Each best case comes with its float twin (a :class:`~.functional.Group`) run at dt.
"""

from __future__ import annotations

import copy
import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import MISSING, dataclass, fields
from fractions import Fraction
from typing import Any, TypeVar

import numpy as np

from ...analysis import exact as X
from ...analysis.functional import FunctionalSeries
from ...core import so3
from ...core.network import network_from
from ...core.system import PAPER_INERTIA, PAPER_K_P, PAPER_K_V, PAPER_P, System, paper_system
from ...errors import ConfigError
from ...sim.presets import preset
from ..budget import Budget
from .base import EvidenceKind
from .functional import Group, GroupRun, frozen_run

__all__ = ["HardFamily", "HardFamilies", "FamilySpec", "HARD_FAMILIES", "hard_family", "EXACT_QUANTITIES",
           "ExactBody", "ExactBlock", "ExactValue", "ExactCase", "ExactCases", "exact_values", "from_json",
           "KINDS"]

T_ = TypeVar("T_")


def from_json(cls: type[T_], data: Any, *, what: str, convert: Mapping[str, Callable[[Any], Any]] | None = None) -> T_:
    """The dataclass ``cls`` from the same-named fields of a JSON object (a case file's block), each
    passed through ``convert[name]`` when given; a missing or malformed field is a ConfigError naming
    ``what``."""
    if not isinstance(data, Mapping):
        raise ConfigError(f"{what}: expected an object, got {type(data).__name__}")
    conv = convert or {}
    try:
        return cls(**{f.name: conv.get(f.name, _same)(data[f.name]) for f in fields(cls)  # type: ignore[arg-type]
                      if f.name in data or (f.default is MISSING and f.default_factory is MISSING)})
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"{what}: missing or malformed field {exc}") from None


def _same(x: Any) -> Any:
    return x


# --------------------------------------------------------------------------- hard families (rest histories)
def _principal_axes() -> np.ndarray:
    return np.linalg.eigh(PAPER_INERTIA)[1].T                     # rows: eigenvectors, smallest eigenvalue first


def _rest0() -> Group:
    net = network_from("path:2")
    ax = _principal_axes()
    systems, R0 = [], []
    for k_P, th, a in itertools.product((10.0, 30.0), (2.5, 3.0), (0, 2)):
        systems.append(System.build(net, inertia=PAPER_INERTIA, k_v=0.1, k_P=k_P, P=0.01, K_D="theorem1", delay=1.0))
        R0.append(np.stack([np.eye(3), so3.exp(th * ax[a])]))
    B = len(systems)
    return Group(network=net, delay=1.0, systems=tuple(systems), R0=np.stack(R0), w0=np.zeros((B, 2, 3)),
                 histories=({"type": "rest"},) * B, kinds=("rest0",) * B, dt=1.0 / 40, t_end=5.0)


def _rest_two() -> Group:
    net = network_from("path:2")
    v = _principal_axes()[0]
    sysm = paper_system(net)
    amps = (0.25, 0.5, 0.75, 1.0)
    w0 = np.stack([np.stack([a * v, -a * v]) for a in amps])
    B = len(amps)
    return Group(network=net, delay=sysm.delay, systems=(sysm,) * B,
                 R0=np.broadcast_to(np.eye(3), (B, 2, 3, 3)).copy(), w0=w0,
                 histories=({"type": "rest"},) * B, kinds=("rest",) * B, dt=1.0 / 50, t_end=3.0)


def _paper_tree() -> Group:
    sc = preset("paper-sim2")
    net = sc.system.network
    v = _principal_axes()[0]
    w0 = []
    for (i, j), a in itertools.product([tuple(e) for e in net.edges], (0.5, 1.0)):
        w = np.zeros((net.n, 3))
        w[i], w[j] = a * v, -a * v
        w0.append(w)
    B = len(w0)
    return Group(network=net, delay=sc.system.delay, systems=(sc.system,) * B,
                 R0=np.broadcast_to(np.eye(3), (B, net.n, 3, 3)).copy(), w0=np.stack(w0),
                 histories=({"type": "rest"},) * B, kinds=("rest",) * B, dt=1.0 / 50, t_end=3.0)


def _below() -> Group:
    net = network_from("path:2")
    v = _principal_axes()[0]
    systems = tuple(System.build(net, inertia=PAPER_INERTIA, k_v=k_v, k_P=30.0, P=P, K_D=0.0, delay=1.0)
                    for k_v, P in itertools.product((0.1, 5.0), (0.2, 5.0)))
    B = len(systems)
    R0 = np.broadcast_to(np.stack([np.eye(3), so3.exp(2.5 * v)]), (B, 2, 3, 3)).copy()
    return Group(network=net, delay=1.0, systems=systems, R0=R0, w0=np.zeros((B, 2, 3)),
                 histories=({"type": "rest"},) * B, kinds=("rest0",) * B, dt=1.0 / 40, t_end=10.0)


@dataclass(frozen=True)
class FamilySpec:
    """A hard family: its name, the builder of its group and its description."""

    name: str
    build: Callable[[], Group]
    description: str


HARD_FAMILIES: tuple[FamilySpec, ...] = (
    FamilySpec("rest0", _rest0, "2 bodies, rest history, w(0) = 0, K_D,i = T k_P |N_i| I, k_v = 0.1, P_i = 0.01 I, "
                                "k_P 10 or 30, relative angle 2.5 or 3 rad about a principal axis of the paper's H"),
    FamilySpec("rest", _rest_two, "2 bodies, the paper's gains and H, rest history, w(0) = +-a v (a = 0.25-1, v the "
                                  "eigenvector of the smallest eigenvalue of H)"),
    FamilySpec("paper_tree", _paper_tree, "the paper's tree and second-simulation gains, rest history, two adjacent "
                                          "bodies at +-a v (a = 0.5, 1), the others at rest, all attitudes equal"),
    FamilySpec("below", _below, "2 bodies, K_D,i = 0 (below the rule), k_P = 30, k_v 0.1 or 5, P_i 0.2 I or 5 I, "
                                "relative angle 2.5 rad about the smallest principal axis of H, rest history, "
                                "w(0) = 0"),
)


def _spec(name: str) -> FamilySpec:
    for spec in HARD_FAMILIES:
        if spec.name == name:
            return spec
    raise ConfigError(f"unknown hard family {name!r}; known: {sorted(s.name for s in HARD_FAMILIES)}")


def hard_family(name: str) -> tuple[Group, str]:
    """The group and the description of the hard family ``name``."""
    spec = _spec(name)
    return spec.build(), spec.description


@dataclass(frozen=True, eq=False)
class HardFamily:
    """One hard family and its run at dt."""

    name: str
    description: str
    group: Group
    run: GroupRun


@dataclass(frozen=True, eq=False)
class HardFamilies:
    """The hard families (:data:`HARD_FAMILIES`) and their runs at dt, in that order."""

    families: tuple[HardFamily, ...]

    def family(self, name: str) -> HardFamily:
        for f in self.families:
            if f.name == name:
                return f
        raise ConfigError(f"unknown hard family {name!r}; known: {sorted(f.name for f in self.families)}")

    def find(self, group: Group) -> tuple[FunctionalSeries, int] | None:
        """The series of the family run that is ``group``'s single run (a saved case), with its index."""
        for f in self.families:
            b = f.group.index_of(group)
            if b is not None:
                return f.run.series, b
        return None


def compute_hard(_budget: Budget, progress: Callable[[float], None]) -> HardFamilies:
    """The evidence ``functional_hard``: every hard family run at dt (the same at every level)."""
    out = []
    for k, spec in enumerate(HARD_FAMILIES):
        g = spec.build()
        out.append(HardFamily(name=spec.name, description=spec.description, group=g, run=frozen_run(g)))
        progress((k + 1) / len(HARD_FAMILIES))
    return HardFamilies(families=tuple(out))


# --------------------------------------------------------------------------- exact non-rest cases at t = 0+
#: quantity name (checks/functional_cases.py) -> what its right derivative at 0+ is
EXACT_QUANTITIES: Mapping[str, str] = {
    "dVdt": "dV/dt(0+)", "V-V0": "d/dt [V(t) - V(0)] at 0+ (= dV/dt(0+))",
    "balance20": "d/dt of (20)'s V(t) + dissipation integrals - V(0) at 0+",
    "eq18": "d/dt of int_0^t X_ij - (T/2) int_0^t (|w_i|^2 + |w_j|^2) at 0+, largest over pairs"}
_TURNS = {"pi/2": ("0", "1"), "pi": ("-1", "0"), "atan2(4,3)": ("3/5", "4/5")}
_AXES = {"e_x": ("1", "0", "0"), "e_y": ("0", "1", "0"), "e_z": ("0", "0", "1")}
_ALPHAS = tuple(Fraction(s * k, 6) for k in (1, 2, 3, 4, 6) for s in (1, -1))
#: the sweep: alpha x axis of body 1 x turn of body 2 (body 2 turns about e_z)
FAMILY_SIZE = len(_ALPHAS) * 2 * len(_TURNS)
ARGUMENT = "f(0) = 0 and the exact right derivative f'(0+) > 0, so f(t) > 0 on some (0, eps)"
_K_V, _K_P, _P = Fraction(PAPER_K_V), Fraction(PAPER_K_P), Fraction(PAPER_P)


@dataclass(frozen=True)
class ExactBody:
    """One body of an exact block: turning axis, speed ``alpha`` at 0 and -T, net turn (and its cos, sin)."""

    axis: list[str]
    alpha: str
    turn: str
    turn_cos_sin: list[str]


@dataclass(frozen=True)
class ExactBlock:
    """The exact description of a case (as saved in its case file, all numbers as exact strings)."""

    network: Mapping[str, Any]
    delay: str
    k_v: str
    k_P: str
    P: str
    K_D: str
    inertia: list[list[str]]
    R0: str
    bodies: tuple[ExactBody, ...]
    history: str

    def as_json(self) -> dict[str, Any]:
        """The block as a case file stores it (a deep copy: the evidence stays untouched)."""
        return copy.deepcopy({
            "network": dict(self.network), "delay": self.delay, "k_v": self.k_v, "k_P": self.k_P, "P": self.P,
            "K_D": self.K_D, "inertia": self.inertia, "R0": self.R0,
            "bodies": [{"axis": b.axis, "alpha": b.alpha, "turn": b.turn, "turn_cos_sin": b.turn_cos_sin}
                       for b in self.bodies], "history": self.history})

    @classmethod
    def from_json(cls, data: Any) -> ExactBlock:
        def bodies(items: Any) -> tuple[ExactBody, ...]:
            return tuple(from_json(ExactBody, b, what="exact functional block body") for b in items)

        return from_json(cls, data, what="exact functional block", convert={"bodies": bodies})


def _exact_block(alpha: Fraction, n1: str, n2: str, turn: str) -> ExactBlock:
    T = Fraction(1)
    return ExactBlock(
        network={"n": 2, "edges": [[1, 2]]}, delay=str(T), k_v=str(_K_V), k_P=str(_K_P), P=f"{_P} I",
        K_D=f"T k_P |N_i| I = {T * _K_P} I", inertia=[[str(Fraction(x)) for x in r] for r in PAPER_INERTIA],
        R0="identity (both bodies)",
        bodies=(ExactBody(axis=list(_AXES[n1]), alpha=str(alpha), turn="0", turn_cos_sin=["1", "0"]),
                ExactBody(axis=list(_AXES[n2]), alpha="0", turn=turn, turn_cos_sin=list(_TURNS[turn]))),
        history="axis profile w_j(s) = (alpha_j + beta_j sin^2(pi s / T)) n_j, R_j(s) = R_j(0) exp(theta_j(s) "
                "S(n_j)), theta_j(-T) = -turn_j: R_j(-T) = R_j(0) exp(-turn_j S(n_j)), w_j(-T) = w_j(0) = alpha_j n_j")


@dataclass(frozen=True)
class ExactValue:
    """The exact right derivative at 0+ of one quantity for one block (``value``), with dV/dt(0+), the
    X_ij(0+) per ordered pair and, for (18), the pair attaining the largest value."""

    quantity: str
    meaning: str
    value: Fraction
    dVdt_0plus: Fraction
    X_0plus: Mapping[str, str]
    eq18_pair: tuple[int, int] | None = None

    @property
    def positive(self) -> bool:
        return self.value > 0

    def as_json(self) -> dict[str, Any]:
        return {"quantity": self.quantity, "meaning": self.meaning, "value": str(self.value), "positive": self.positive,
                "dVdt_0plus": str(self.dVdt_0plus), "X_0plus": dict(self.X_0plus),
                "eq18_pair": list(self.eq18_pair) if self.eq18_pair is not None else None}


def exact_values(block: ExactBlock) -> dict[str, ExactValue]:
    """The exact right derivatives at 0+ of every quantity of :data:`EXACT_QUANTITIES` for ``block``
    (the paper's gains at the rule; the block's delay, inertia and bodies)."""
    try:
        T = X.frac(block.delay)
        I = X.identity()  # noqa: E741 (the identity matrix, as in the paper)
        R0 = [I, I]
        w0, Rh, wh = [], [], []
        for body in block.bodies:
            n = X.vector(body.axis)
            a = X.frac(body.alpha)
            c, s = (X.frac(x) for x in body.turn_cos_sin)
            w0.append(X.scale(a, n))
            wh.append(X.scale(a, n))
            Rh.append(X.matmul(I, X.axis_turn(n, c, -s)))        # R_j(-T) = R_j(0) exp(-turn S(n))
        H = [[[X.frac(x) for x in r] for r in block.inertia]] * 2
    except (KeyError, TypeError, ValueError) as exc:
        raise ConfigError(f"exact functional block: missing or malformed field {exc}") from None
    K_D = [X.scale(T * _K_P, I)] * 2                                 # T k_P |N_i| I on path:2
    P = [X.scale(_P, I)] * 2
    d = X.derivatives_at_0plus([(0, 1)], R0, w0, Rh, wh, H=H, k_v=_K_V, k_P=_K_P, K_D=K_D, P=P, delay=T)
    dVdt, eq18 = d["dVdt"], d["eq18"]
    if dVdt != d["dVdt16"]:
        raise ConfigError("exact functional block: dV/dt from (13) and from (16) disagree (internal error)")
    pair = max(eq18, key=eq18.get)
    X0 = {f"{i + 1}-{j + 1}": str(x) for (i, j), x in d["X"].items()}
    vals = {"dVdt": dVdt, "V-V0": dVdt, "balance20": d["balance20"], "eq18": eq18[pair]}
    return {q: ExactValue(quantity=q, meaning=EXACT_QUANTITIES[q], value=v, dVdt_0plus=dVdt, X_0plus=X0,
                          eq18_pair=(pair[0] + 1, pair[1] + 1) if q == "eq18" else None)
            for q, v in vals.items()}


def _float_group(block: ExactBlock) -> Group:
    """The float twin of an exact block: the same history (axis profile), simulated at dt = T/40 to t = 1."""
    net = network_from("path:2")
    T = float(X.frac(block.delay))
    sysm = paper_system(net, delay=T)
    axes, alpha, beta = [], [], []
    for body in block.bodies:
        n = np.array([float(X.frac(x)) for x in body.axis])
        a = float(X.frac(body.alpha))
        c, s = (float(X.frac(x)) for x in body.turn_cos_sin)
        turn = math.atan2(s, c)
        axes.append(n.tolist())
        alpha.append(a)
        beta.append(2.0 * (turn - a * T) / T)                       # theta(-T) = -alpha T - beta T/2 = -turn
    desc = {"type": "axis-profile", "axes": axes, "alpha": alpha, "beta": beta, "k": 1}
    w0 = np.array(alpha)[:, None] * np.array(axes)
    return Group(network=net, delay=T, systems=(sysm,), R0=np.stack([np.eye(3)] * 2)[None], w0=w0[None],
                 histories=(desc,), kinds=("axis-profile",), dt=T / 40, t_end=1.0)


@dataclass(frozen=True, eq=False)
class ExactCase:
    """The best member of the exact family for one quantity: its block, its exact value, the float twin
    (``group``) and that group's run at dt."""

    block: ExactBlock
    value: ExactValue
    group: Group
    run: GroupRun
    family_size: int = FAMILY_SIZE
    argument: str = ARGUMENT

    def as_json(self) -> dict[str, Any]:
        """The ``exact`` record of a case file."""
        return {"block": self.block.as_json(), **self.value.as_json(), "family_size": self.family_size,
                "argument": self.argument}


@dataclass(frozen=True, eq=False)
class ExactCases:
    """Per quantity of :data:`EXACT_QUANTITIES`, the family member with the largest exact value."""

    cases: tuple[ExactCase, ...]

    def case(self, quantity: str) -> ExactCase:
        for c in self.cases:
            if c.value.quantity == quantity:
                return c
        raise ConfigError(f"exact quantity must be one of {sorted(EXACT_QUANTITIES)}, got {quantity!r}")

    def find(self, group: Group) -> tuple[FunctionalSeries, int] | None:
        """The series of the float twin that is ``group``'s single run (a saved case), with its index."""
        for c in self.cases:
            b = c.group.index_of(group)
            if b is not None:
                return c.run.series, b
        return None


def compute_exact(_budget: Budget, progress: Callable[[float], None]) -> ExactCases:
    """The evidence ``functional_exact``: the exact sweep and the float twins of its best cases (the same
    at every level)."""
    best: dict[str, tuple[ExactBlock, ExactValue]] = {}
    for alpha, n1, turn in itertools.product(_ALPHAS, ("e_x", "e_z"), _TURNS):
        block = _exact_block(alpha, n1, "e_z", turn)
        for q, val in exact_values(block).items():
            if q not in best or val.value > best[q][1].value:
                best[q] = (block, val)
    progress(0.5)
    cases = []
    for q in EXACT_QUANTITIES:
        block, val = best[q]
        g = _float_group(block)
        cases.append(ExactCase(block=block, value=val, group=g, run=frozen_run(g)))
    progress(1.0)
    return ExactCases(cases=tuple(cases))


KINDS = (EvidenceKind("functional_hard", compute_hard, title="seeded hard families of the functional claims "
                      "(rest histories; the same at every level)", cost=0.3),
         EvidenceKind("functional_exact", compute_exact, title="exact non-rest cases of the functional claims at "
                      "t = 0+ (rational arithmetic) and their float twins at dt", cost=1.0))
