"""How much work a check, a section or an evidence computation may do: :class:`Budget`."""

from __future__ import annotations

import hashlib
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from ..errors import ConfigError

__all__ = ["Budget", "LEVELS"]

T = TypeVar("T")

#: The budget levels, cheapest first.
LEVELS = ("quick", "default", "thorough")


@dataclass(frozen=True)
class Budget:
    """How much work a check may do.

    Parameters
    ----------
    samples : int
        Number of random cases for a sampled check (checks scale their own inner work from it).
    seed : int
        Seeds every random draw.
    level : str
        ``quick``, ``default`` or ``thorough``.

    Examples
    --------
    >>> Budget(samples=10, seed=3, level="quick")
    Budget(samples=10, seed=3, level='quick')
    """

    samples: int = 50
    seed: int = 0
    level: str = "default"

    def __post_init__(self) -> None:
        if isinstance(self.samples, bool) or not isinstance(self.samples, int) or self.samples < 1:
            raise ConfigError(f"budget samples must be a positive integer, got {self.samples!r}")
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ConfigError(f"seed must be a non-negative integer, got {self.seed!r}")
        if self.level not in LEVELS:
            raise ConfigError(f"budget level must be quick, default or thorough, got {self.level!r}")

    def pick(self, table: Mapping[str, T]) -> T:
        """The entry of a per-level table (``{"quick": ..., "default": ..., "thorough": ...}``) for this
        budget's level: every evidence kind and check keeps its sizes in one such table.

        >>> Budget(level="quick").pick({"quick": 8, "default": 48, "thorough": 400})
        8
        """
        try:
            return table[self.level]
        except KeyError:
            raise ConfigError(f"the table {dict(table)!r} has no entry for level {self.level!r}") from None

    def rng(self, stream: str) -> np.random.Generator:
        """The random stream named ``stream`` (a claim id, or a claim id and a part: ``"lemma1.eq5/smooth"``;
        an evidence kind's name), derived from the name and the run seed alone: no hand-picked salts, and
        two claims never share a stream.

        >>> b = Budget(seed=3)
        >>> float(b.rng("lemma1.eq5").random()) == float(Budget(seed=3).rng("lemma1.eq5").random())
        True
        >>> float(b.rng("lemma1.eq5").random()) == float(b.rng("model.trace_kinetic").random())
        False
        """
        key = int.from_bytes(hashlib.sha256(stream.encode("utf-8")).digest()[:8], "little")
        return np.random.default_rng([self.seed, key])
