"""Evidence: seeded hard families for the functional claims with rest histories (``functional_hard``).

A rest history has ``X_ij(0+) = 0``, so nothing can be certified at ``t = 0+``; these families are
known to be hard and are run at every budget level, so a violation does not depend on how many
random samples were drawn (certificate ``numerical``: confirmed at dt, dt/2, dt/4):

``rest0``: two bodies, rest history, ``w(0) = 0``, the rule's boundary with weak ``k_v = 0.1`` and
``P_i = 0.01 I``, ``k_P`` in {10, 30}, relative angle 2.5 or 3 rad about a principal axis of the
paper's inertia (inside the sampled space of the functional claims). ``rest``: the 2-body case of the
paper's own gains, ``w(0) = +-a v`` with ``v`` the eigenvector of the smallest eigenvalue of H.
``paper_tree``: the paper's tree and gains, two adjacent bodies at ``+-a v``, the others at rest.
``below``: two bodies with ``K_D,i = 0`` (below the rule), ``k_P = 30``, ``k_v`` 0.1 or 5, ``P_i``
0.2 I or 5 I, relative angle 2.5 rad, rest history, ``w(0) = 0``.
"""

from __future__ import annotations

import itertools
from dataclasses import dataclass

import numpy as np

from ...core import so3
from ...core.network import network_from
from ...core.system import PAPER_INERTIA, System
from ...errors import ConfigError
from ...sim.presets import preset
from ..budget import Budget
from .base import EvidenceKind
from .functional import Group, run_group

__all__ = ["HardFamilies", "HARD_FAMILIES", "hard_family", "KINDS"]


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
    sysm = System.build(net, inertia=PAPER_INERTIA, k_v=5.0, k_P=20.0, P=5.0, K_D="theorem1", delay=1.0)
    amps = (0.25, 0.5, 0.75, 1.0)
    w0 = np.stack([np.stack([a * v, -a * v]) for a in amps])
    B = len(amps)
    return Group(network=net, delay=1.0, systems=(sysm,) * B, R0=np.broadcast_to(np.eye(3), (B, 2, 3, 3)).copy(), w0=w0,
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
    return Group(network=net, delay=1.0, systems=(sc.system,) * B, R0=np.broadcast_to(np.eye(3), (B, net.n, 3, 3)).copy(),
                 w0=np.stack(w0), histories=({"type": "rest"},) * B, kinds=("rest",) * B, dt=1.0 / 50, t_end=3.0)


def _below() -> Group:
    net = network_from("path:2")
    v = _principal_axes()[0]
    systems = tuple(System.build(net, inertia=PAPER_INERTIA, k_v=k_v, k_P=30.0, P=P, K_D=0.0, delay=1.0)
                    for k_v, P in itertools.product((0.1, 5.0), (0.2, 5.0)))
    B = len(systems)
    R0 = np.broadcast_to(np.stack([np.eye(3), so3.exp(2.5 * v)]), (B, 2, 3, 3)).copy()
    return Group(network=net, delay=1.0, systems=systems, R0=R0, w0=np.zeros((B, 2, 3)),
                 histories=({"type": "rest"},) * B, kinds=("rest0",) * B, dt=1.0 / 40, t_end=10.0)


#: name -> (builder, description)
HARD_FAMILIES = {
    "rest0": (_rest0, "2 bodies, rest history, w(0) = 0, K_D,i = T k_P |N_i| I, k_v = 0.1, P_i = 0.01 I, k_P 10 or 30, "
                      "relative angle 2.5 or 3 rad about a principal axis of the paper's H"),
    "rest": (_rest_two, "2 bodies, the paper's gains and H, rest history, w(0) = +-a v (a = 0.25-1, v the eigenvector "
                        "of the smallest eigenvalue of H)"),
    "paper_tree": (_paper_tree, "the paper's tree and second-simulation gains, rest history, two adjacent bodies at "
                                "+-a v (a = 0.5, 1), the others at rest, all attitudes equal"),
    "below": (_below, "2 bodies, K_D,i = 0 (below the rule), k_P = 30, k_v 0.1 or 5, P_i 0.2 I or 5 I, relative angle "
                      "2.5 rad about the smallest principal axis of H, rest history, w(0) = 0"),
}


def hard_family(name: str) -> tuple[Group, str]:
    if name not in HARD_FAMILIES:
        raise ConfigError(f"unknown hard family {name!r}; known: {sorted(HARD_FAMILIES)}")
    build, desc = HARD_FAMILIES[name]
    return build(), desc


@dataclass(frozen=True, eq=False)
class HardFamilies:
    """The hard families and their runs at dt: ``groups[name]``, ``runs[name] = (trajectory, series)``,
    ``descriptions[name]``. The same families at every budget level (nothing is sampled)."""

    groups: dict
    runs: dict
    descriptions: dict


def compute_hard(budget: Budget, progress) -> HardFamilies:
    groups, runs, desc = {}, {}, {}
    for k, name in enumerate(HARD_FAMILIES):
        g, d = hard_family(name)
        traj, fs = run_group(g, 1)
        for obj in (traj, fs):
            for v in vars(obj).values():
                if isinstance(v, np.ndarray):
                    v.flags.writeable = False
        groups[name], runs[name], desc[name] = g, (traj, fs), d
        progress((k + 1) / len(HARD_FAMILIES))
    return HardFamilies(groups=groups, runs=runs, descriptions=desc)


KINDS = (EvidenceKind("functional_hard", compute_hard, title="seeded hard families of the functional claims "
                      "(rest histories; the same at every level)", cost=0.3),)
