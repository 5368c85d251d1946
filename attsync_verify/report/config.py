"""The configuration of one report run: budgets, seed, worker processes and the claim / section selection.

Precedence, applied in :func:`resolve_config`:
  1. built-in defaults (:data:`LEVELS`, seed 0, 2 worker processes);
  2. the ``--config FILE.toml`` file (:data:`CONFIG_SCHEMA`; unknown keys are an error);
  3. command-line flags (``--quick`` / ``--thorough``, ``--seed``, ``--jobs``).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from ..errors import ConfigError
from ..io import read_toml
from ..ledger.budget import Budget
from ..ledger.claims import select_claims
from ..ledger.sections import section_modules

__all__ = ["LEVELS", "CONFIG_SCHEMA", "MAX_JOBS", "ReportConfig", "load_config", "resolve_config"]

#: Samples per sampled check at each level (the same numbers as ``attsync-verify check``). Sections
#: and checks scale their inner work from ``budget.level`` (see their modules).
LEVELS: dict[str, dict[str, int]] = {"quick": {"samples": 10}, "default": {"samples": 50},
                                     "thorough": {"samples": 1000}}
#: ``--config FILE.toml``: tables and their keys (anything else is an error).
CONFIG_SCHEMA: dict[str, set[str]] = {"budget": {"level", "samples", "seed"}, "run": {"jobs", "claims", "sections"}}
MAX_JOBS = 16


@dataclass(frozen=True)
class ReportConfig:
    """The resolved configuration of one report run.

    ``claims`` / ``sections`` restrict what runs (None = everything); claims left out still appear
    in the ledger as ``not-checked`` ("skipped by the report config"), sections as ``skipped``.
    """

    level: str = "default"
    samples: int | None = None
    seed: int = 0
    jobs: int = 2
    claims: tuple[str, ...] | None = None
    sections: tuple[str, ...] | None = None
    config_file: str | None = None

    def budget(self) -> Budget:
        return Budget(samples=self.samples or LEVELS[self.level]["samples"], seed=self.seed, level=self.level)

    def as_dict(self) -> dict:
        b = self.budget()
        return {"level": self.level, "samples": b.samples, "seed": self.seed, "jobs": self.jobs,
                "claims": None if self.claims is None else list(self.claims),
                "sections": None if self.sections is None else list(self.sections),
                "config_file": self.config_file}


def _int(where: str, value, *, minimum: int, maximum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum or \
            (maximum is not None and value > maximum):
        rng = f">= {minimum}" if maximum is None else f"in {minimum}..{maximum}"
        raise ConfigError(f"{where} must be an integer {rng}, got {value!r}")
    return value


def _names(where: str, value) -> tuple[str, ...]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise ConfigError(f"{where} must be a list of non-empty strings, got {value!r}")
    return tuple(value)


def load_config(path: str | Path) -> dict:
    """Read and validate a report config file; returns the parsed tables (unknown keys are an error).

    Example::

        [budget]
        level = "quick"        # quick | default | thorough
        samples = 20           # samples per sampled check (default: the level's)
        seed = 3
        [run]
        jobs = 2               # worker processes
        claims = ["lemma1"]    # only these claim ids / groups run (others: not-checked)
        sections = ["simulation"]   # only these section ids run (others: skipped)
    """
    p = Path(path)
    data = read_toml(p)
    for key, val in data.items():
        if key not in CONFIG_SCHEMA:
            raise ConfigError(_unknown_table(key, data, p))
        if not isinstance(val, dict):
            raise ConfigError(f"[{key}] in {str(p)!r} must be a table, got {val!r}")
        for k in val:
            if k not in CONFIG_SCHEMA[key]:
                raise ConfigError(f"unknown key {k!r} in [{key}] of {str(p)!r}; known: "
                                  f"{', '.join(sorted(CONFIG_SCHEMA[key]))}")
    return data


def _unknown_table(key: str, data: dict, path: Path) -> str:
    """The message for an unknown table: a scenario file named as a report config says so (use --scenario);
    otherwise the nearest known table, if one is close."""
    from ..limits import closest
    from ..sim.scenario import SCHEMA as SCENARIO_SCHEMA

    if key in SCENARIO_SCHEMA and all(k in SCENARIO_SCHEMA for k in data):
        return (f"{str(path)!r} is a scenario file (it has {', '.join(repr(k) for k in data)}), not a report config; "
                f"use --scenario {path}")
    near = closest(key, sorted(CONFIG_SCHEMA))
    hint = f" (did you mean [{near}]?)" if near is not None else ""
    return f"unknown table {key!r} in {str(path)!r}{hint}; known: {', '.join(sorted(CONFIG_SCHEMA))}"


def resolve_config(*, config_file: str | Path | None = None, level: str | None = None, seed: int | None = None,
                   jobs: int | None = None) -> ReportConfig:
    """Defaults < config file < flags (see the module docstring). Everything is validated here."""
    # 1. built-in defaults
    kw: dict[str, Any] = {"level": "default", "samples": None, "seed": 0, "jobs": 2, "claims": None,
                          "sections": None, "config_file": None}
    # 2. the config file
    if config_file is not None:
        data = load_config(config_file)
        kw["config_file"] = str(config_file)
        b, r = data.get("budget", {}), data.get("run", {})
        if "level" in b:
            if b["level"] not in LEVELS:
                raise ConfigError(f"[budget] level must be one of {', '.join(LEVELS)}, got {b['level']!r}")
            kw["level"] = b["level"]
        if "samples" in b:
            kw["samples"] = _int("[budget] samples", b["samples"], minimum=1)
        if "seed" in b:
            kw["seed"] = _int("[budget] seed", b["seed"], minimum=0)
        if "jobs" in r:
            kw["jobs"] = _int("[run] jobs", r["jobs"], minimum=1, maximum=MAX_JOBS)
        if "claims" in r:
            kw["claims"] = _names("[run] claims", r["claims"])
        if "sections" in r:
            kw["sections"] = _names("[run] sections", r["sections"])
    # 3. command-line flags
    if level is not None:
        if level not in LEVELS:
            raise ConfigError(f"level must be one of {', '.join(LEVELS)}, got {level!r}")
        kw["level"] = level
    if seed is not None:
        kw["seed"] = _int("--seed", seed, minimum=0)
    if jobs is not None:
        kw["jobs"] = _int("--jobs", jobs, minimum=1, maximum=MAX_JOBS)
    cfg = ReportConfig(**kw)
    # names must exist (validated before any work)
    if cfg.claims is not None:
        select_claims(list(cfg.claims))
    if cfg.sections is not None:
        known = {m.SECTION_ID for m in section_modules()}
        for s in cfg.sections:
            if s not in known:
                raise ConfigError(f"unknown section {s!r} in [run] sections; known: "
                                  f"{', '.join(sorted(known)) or '(none)'}")
    return cfg
