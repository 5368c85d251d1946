"""The notebook API: verify your own system and look at the report in place.

``verify(scenario)`` runs what ``attsync-verify report --scenario FILE.toml`` runs and returns a
:class:`Report`, which renders itself in Jupyter (``_repr_html_``: the same page, in an isolated
frame) and saves the same files. The report machinery is imported inside the functions, so
``import attsync_verify`` stays light.
"""

from __future__ import annotations

import html
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from .errors import ConfigError

if TYPE_CHECKING:
    from .ledger.verdict_box import VerdictBox

__all__ = ["verify", "Report"]


class Report:
    """A report document (``report.json``) with accessors for notebooks.

    Parameters
    ----------
    document : dict
        The document built by :func:`verify` (or read from a ``report.json``; see :meth:`load`).

    Attributes
    ----------
    document : dict
        The plain-JSON document (the same schema as ``attsync-verify report``).
    """

    def __init__(self, document: dict) -> None:
        from .report.render import validate_report

        validate_report(document)  # raises ConfigError naming the field; the document stays plain JSON
        self.document = document

    @classmethod
    def load(cls, path: str | os.PathLike) -> Report:
        """A report from its ``report.json`` (validated; ConfigError for foreign or malformed files)."""
        from .report.render import load_report

        return cls(load_report(Path(path)))

    @property
    def verdicts(self) -> dict[str, str]:
        """Claim id -> verdict, in ledger order."""
        return {c["claim"]: c["verdict"] for c in self.document["ledger"]["claims"]}

    @property
    def claims(self) -> list[dict]:
        """The ledger rows (verdict, message, samples, seed, worst margin, counterexample, details)."""
        return self.document["ledger"]["claims"]

    def section(self, section_id: str = "scenario") -> dict:
        """The content of a section (``values``, ``figures``, ``tables``, ...); KeyError if it did not run."""
        for s in self.document["sections"]:
            if s["id"] == section_id:
                if s["status"] != "ok":
                    raise KeyError(f"section {section_id!r} is {s['status']}: {s.get('error')}")
                return s["content"]
        raise KeyError(f"no section {section_id!r}; the report has {[s['id'] for s in self.document['sections']]}")

    @property
    def values(self) -> dict:
        """The scenario section's numbers by name (the page's prose is written over them)."""
        return self.section("scenario")["values"]

    def figure(self, figure_id: str, section_id: str = "scenario") -> dict:
        """The data of one figure by its id (``kind``, ``panels``/``series`` or ``x``, ``y``, ``z``)."""
        figs = self.section(section_id).get("figures", [])
        for f in figs:
            if f.get("id") == figure_id:
                return f
        raise KeyError(f"no figure {figure_id!r}; known: {[f.get('id') for f in figs]}")

    @property
    def verdict(self) -> VerdictBox:
        """The verdict box of a scenario report (:class:`~attsync_verify.ledger.verdict_box.VerdictBox`: will it
        synchronize, margins with units, certified or not and why); KeyError for the paper's report."""
        from .ledger.verdict_box import VerdictBox

        return VerdictBox.from_dict(self.values["verdict"])

    @property
    def exit_code(self) -> int:
        """0 when every check and section ran to completion, 1 when one crashed (as the command's)."""
        return int(self.document["header"]["exit_code"])

    def to_json(self, *, indent: int | None = None) -> str:
        """The document as JSON text (what ``report.json`` holds)."""
        from .io import dumps

        return dumps(self.document, indent=indent)

    def save(self, directory: str | os.PathLike) -> Path:
        """Write ``index.html``, ``report.json`` and the replayable ``cases/*.json`` into
        ``directory`` (created if missing), each atomically; returns the page's path."""
        from .report.render import write_site

        out = Path(directory)
        if out.exists() and not out.is_dir():
            raise ConfigError(f"{str(out)!r} exists and is not a directory")
        out.mkdir(parents=True, exist_ok=True)
        return write_site(self.document, out, report_json=True)

    def html(self) -> str:
        """The report page (one self-contained HTML document)."""
        from .report.render import render_html

        return render_html(self.document)

    def _repr_html_(self) -> str:
        # the same page, in a frame: its stylesheet styles <body> and <table>, which must not
        # restyle the notebook around it (srcdoc keeps it self-contained: no files, no network)
        return (f'<iframe srcdoc="{html.escape(self.html(), quote=True)}" '
                'style="width: 100%; height: 900px; border: 1px solid #d9dee3;" '
                f'title="{html.escape(self.document["header"].get("title", "attsync-verify report"))}"></iframe>')

    def __repr__(self) -> str:
        h = self.document["header"]
        counts = ", ".join(f"{k} {v}" for k, v in h["summary"].items() if v)
        return f"<Report {h.get('title', '')!r}: {counts}>"


def _resolve(scenario: Any) -> tuple:
    """(Scenario, VerifySpec, path, text): :func:`attsync_verify.results.resolve`."""
    from .results import resolve

    return resolve(scenario)


def verify(scenario: Any, level: str = "default", *, seed: int = 0, verify_table: dict | None = None,
           progress: bool = False) -> Report:
    """Verify one system: what ``attsync-verify report --scenario FILE.toml`` computes.

    Parameters
    ----------
    scenario : str, os.PathLike, Scenario or dict
        A scenario TOML file (``simulate``'s format plus an optional ``[verify]`` table), a
        resolved :class:`~attsync_verify.sim.presets.Scenario` (e.g. ``preset("paper-sim2")``), or
        the same tables as a dict.
    level : str
        Budget level recorded in the report (``quick``, ``default`` (the CLI's default too) or
        ``thorough``); the work is set by the ``[verify]`` table, so every level gives the same verdicts.
    seed : int
        Seed of the random starts.
    verify_table : dict, optional
        A ``[verify]`` table replacing the scenario's (``delays``, ``starts``, ``distribution``,
        ``cone_deg``).
    progress : bool
        Draw the status line on stderr.

    Returns
    -------
    Report

    Raises
    ------
    ConfigError (and the other package errors)
        For a bad scenario, before any work.

    Examples
    --------
    A whole verification (skipped as a doctest: it simulates; tests/test_api.py runs it):

    >>> import attsync_verify as av
    >>> r = av.verify({"network": {"topology": "path:3"}, "delay": {"T": 0.5},
    ...                "integration": {"dt": 0.05, "t_end": 40},
    ...                "verify": {"delays": [0.5], "starts": 2}})  # doctest: +SKIP
    >>> for claim, verdict in r.verdicts.items():  # doctest: +SKIP
    ...     print(claim, verdict)
    scenario.local_stability proved
    scenario.theorem1 holds-on-samples
    scenario.W_nonincreasing holds-on-samples
    scenario.certificate holds-on-samples
    >>> r.values["stability"]["locally_stable"]  # doctest: +SKIP
    True
    """
    from .ledger.evidence.scenario import ScenarioInput, validate_for_report
    from .report.assemble import build_scenario_report
    from .report.config import resolve_config
    from .sim.scenario import verify_spec_from_dict

    sc, spec, path, text = _resolve(scenario)
    if verify_table is not None:
        spec = verify_spec_from_dict(verify_table)
    validate_for_report(sc, spec)
    cfg = resolve_config(level=level, seed=seed, jobs=1)
    doc = build_scenario_report(cfg, ScenarioInput.build(sc, spec, path=path, text=text), progress=progress)
    return Report(doc)
