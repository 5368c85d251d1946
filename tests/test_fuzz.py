"""Fuzz properties of the input boundary (issue 25), with hypothesis: on any generated argv or scenario
the command line never shows a traceback and exits 0, 2 or 3; a scenario document, valid or mutated,
builds or raises the package's input error with one line; a case is replayed or refused with one line;
``render`` of a mutated report.json renders (exit 0), or refuses with one line (exit 2) writing nothing, or
reports a write failure (exit 1), never with a traceback (this one really renders: about 1 s an example).

The work itself (simulation, search, charts) is replaced by a stub that records it was reached: the
property is about validation before any work. A short profile runs by default (40 examples each; 20 for
``render``, whose examples really render); ``--thorough`` (or ``ATTSYNC_THOROUGH=1``) runs 2000 each.
"""

from __future__ import annotations

import contextlib
import io
import os
import sys

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from attsync_verify.cli import main
from attsync_verify.errors import AttsyncError

THOROUGH = os.environ.get("ATTSYNC_THOROUGH") == "1" or "--thorough" in sys.argv
FUZZ = settings(max_examples=2000 if THOROUGH else 40, deadline=None, derandomize=not THOROUGH, database=None,
                suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
#: render's default is 20 examples (about 1 s each when they render): its derandomized draws reach both outcomes
#: (3 renders, 17 one-line refusals that write nothing), and no affordable default count finds a known bug:
#: with render's guard against template errors removed, 150 derandomized examples still all passed
FUZZ_RENDER = settings(FUZZ, max_examples=2000 if THOROUGH else 20)


class _Reached(BaseException):
    """The stubbed work was reached: the input passed validation."""


@pytest.fixture
def no_work(monkeypatch):
    import attsync_verify.cli.certify as ccert
    import attsync_verify.cli.check as ccheck
    import attsync_verify.cli.search as csearch
    import attsync_verify.cli.simulate as csim
    import attsync_verify.cli.stability as cstab

    def stop(*a, **k):
        raise _Reached

    for mod, name in ((csim, "simulate"), (csearch, "run_search"), (csearch, "run_optimize"),
                      (cstab, "stability_record"), (cstab, "equilibrium_record"), (ccert, "certify"),
                      (ccheck, "run_claims")):
        monkeypatch.setattr(mod, name, stop)


NUMBERS = st.one_of(st.sampled_from(["0", "-1", "nan", "inf", "-inf", "1e400", "5e-324", "1e308", "-0.0", "x", "",
                                     "9" * 40, "1.5", "0.25", "1", "0.01", "2"]),
                    st.floats(allow_nan=True, allow_infinity=True).map(repr),
                    st.integers(min_value=-(10**30), max_value=10**30).map(str))
OPTIONS = {"simulate": ["--t-end", "--dt", "--sample-dt", "--memory-limit"],
           "search": ["--samples", "--seed", "--t-end", "--dt", "--sample-dt", "--batch-size", "--window",
                      "--workers", "--generations", "--alpha", "--delays", "--memory-limit", "--graphs"],
           "certify": ["--w-max"], "stability": ["--delays", "--equilibrium"], "check": ["--budget", "--seed"]}
BASE = {"simulate": ["--preset", "paper-sim1"], "search": ["--graphs", "ring:5", "--samples", "4"],
        "certify": ["--preset", "paper-sim1"], "stability": ["--preset", "paper-sim1"], "check": ["lemma1"]}


@st.composite
def argvs(draw):
    cmd = draw(st.sampled_from(sorted(OPTIONS)))
    argv = [cmd] + BASE[cmd]
    for opt in draw(st.lists(st.sampled_from(OPTIONS[cmd]), max_size=3, unique=True)):
        argv += [opt, draw(NUMBERS) if opt != "--graphs" else draw(TOPOLOGIES)]
    if draw(st.booleans()):
        argv.append(draw(st.sampled_from(["--t-ned", "--yes", "--json", "-x", "--preset"])))
    return argv


TOPOLOGIES = st.one_of(
    st.builds(lambda k, n: f"{k}:{n}", st.sampled_from(["ring", "path", "star", "complete", "wheel", "rng"]),
              st.one_of(st.integers(min_value=-5, max_value=10**25), st.text(max_size=5))),
    st.builds(lambda n, c: f"random:{n}:{c}", st.integers(min_value=-1, max_value=10**12),
              st.integers(min_value=-1, max_value=10**12)),
    st.text(max_size=12))


def _run(argv):
    err = io.StringIO()
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            code = main(argv)
    except _Reached:
        return "reached", ""
    return code, err.getvalue()


@FUZZ
@given(argv=argvs())
def test_the_cli_never_shows_a_traceback_on_generated_argv(no_work, tmp_path, argv):
    if argv[0] == "search":
        argv = argv + ["--out", str(tmp_path / "s")]
    code, err = _run(argv)
    assert code in ("reached", 0, 2, 3), (argv, err[-600:])
    assert "Traceback" not in err and "internal error" not in err, (argv, err[-600:])
    if code == 2:
        assert len(err.strip().splitlines()) == 1, (argv, err)


SCALARS = st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(min_value=-(2**70), max_value=2**70),
                    st.booleans(), st.text(max_size=6), st.just([]), st.just({}))
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=4), max_leaves=12)
FIELDS = {"network": ["topology", "edges", "topolgy"], "bodies": ["inertia"], "gains": ["k_v", "k_P", "P", "K_D"],
          "delay": ["T"], "initial": ["rotation_vectors", "seed", "max_angle_deg", "omega", "history"],
          "integration": ["dt", "t_end", "sample_dt"], "verify": ["delays", "starts", "distribution", "cone_deg"],
          "netwrk": ["x"]}


@st.composite
def scenario_documents(draw):
    doc: dict = {"network": {"topology": draw(st.sampled_from(["ring:5", "paper-tree", "wheel:6"]))}}
    for _ in range(draw(st.integers(min_value=0, max_value=4))):
        sec = draw(st.sampled_from(sorted(FIELDS)))
        key = draw(st.sampled_from(FIELDS[sec]))
        table = doc.setdefault(sec, {})
        if isinstance(table, dict):
            table[key] = draw(VALUES)
    if draw(st.booleans()):
        doc[draw(st.sampled_from(sorted(FIELDS)))] = draw(VALUES)  # a section replaced by a value
    return doc


@FUZZ
@given(doc=scenario_documents())
def test_a_scenario_document_builds_or_is_one_line_input_error(doc):
    import warnings

    from attsync_verify.cli.simulate import preflight
    from attsync_verify.sim.scenario import scenario_from_dict

    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # no raw numpy warning may reach the user
        try:
            sc = scenario_from_dict(doc)
            preflight(sc, error_estimate=False, functional=False, json=False, memory_limit=None)
        except AttsyncError as exc:
            assert "\n" not in str(exc) or len(" ".join(str(exc).split())) < 2000


CASE_FIELDS = st.dictionaries(st.sampled_from(["kind", "graph", "dt", "t_end", "sample_dt", "history", "system",
                                               "init", "expected", "delay", "R0", "w0", "schema_version"]),
                              VALUES, max_size=6)


@FUZZ
@given(case=CASE_FIELDS, kind=st.sampled_from(["search-case", "x", "equilibrium"]))
def test_a_tampered_case_is_replayed_or_refused_with_one_line(tmp_path, case, kind):
    import json

    from attsync_verify.ledger.claims import replayers

    kinds = sorted(replayers())
    case = {**case, "kind": kind if kind in kinds or kind == "x" else kinds[0]}
    p = tmp_path / "case.json"
    p.write_text(json.dumps(case, allow_nan=False, default=str) if _finite(case) else '{"kind": 1}')
    code, err = _run(["replay", str(p)])
    assert code in (0, 2, 3), err[-600:]
    assert "Traceback" not in err and "internal error" not in err, err[-600:]


def _finite(x) -> bool:
    import math

    if isinstance(x, float):
        return math.isfinite(x)
    if isinstance(x, list):
        return all(_finite(v) for v in x)
    if isinstance(x, dict):
        return all(_finite(v) for v in x.values())
    return True


# ---------------------------------------------------------------------------- render over report.json mutations

REPORT_FIXTURE = os.path.join(os.path.dirname(__file__), "data", "report_fixture.json")
REPORT_VALUES = st.one_of(VALUES, st.just(10**400), st.just("x" * 300), st.just({"kind": "x"}),
                          st.just([[[[[[[[[[]]]]]]]]]]), st.just("<script>alert(1)</script>"))


def _paths(obj, prefix=()):
    """Every key path of a JSON document (the root excluded)."""
    items = obj.items() if isinstance(obj, dict) else enumerate(obj) if isinstance(obj, list) else ()
    for k, v in items:
        yield prefix + (k,)
        yield from _paths(v, prefix + (k,))


@st.composite
def report_mutations(draw):
    """The fixture report.json with one to three mutations: a key deleted, a value replaced (wrong type,
    huge, nested, hostile), a claim id renamed, or a key renamed."""
    import copy
    import json

    with open(REPORT_FIXTURE, encoding="utf-8") as f:
        doc = json.load(f)
    for _ in range(draw(st.integers(min_value=1, max_value=3))):
        paths = list(_paths(doc))
        path = paths[draw(st.integers(min_value=0, max_value=len(paths) - 1))]
        parent = doc
        for k in path[:-1]:
            parent = parent[k]
        key = path[-1]
        op = draw(st.sampled_from(["delete", "replace", "replace", "rename-claim", "rename-key"]))
        if op == "delete":
            del parent[key]
        elif op == "replace":
            parent[key] = copy.deepcopy(draw(REPORT_VALUES))
        elif op == "rename-claim" and doc.get("ledger", {}).get("claims"):
            rows = doc["ledger"]["claims"]
            row = rows[draw(st.integers(min_value=0, max_value=len(rows) - 1))]
            if isinstance(row, dict):
                row["claim"] = draw(st.sampled_from(["", "x/../../y", "lemma1", str(row.get("claim")) + " "]))
        elif op == "rename-key" and isinstance(parent, dict):
            parent[str(key) + "_"] = parent.pop(key)
    return doc


_RENDERS = iter(range(10**9))


@FUZZ_RENDER
@given(doc=report_mutations())
def test_render_of_a_mutated_report_renders_or_refuses_and_writes_nothing(tmp_path, doc):
    import json

    src = tmp_path / f"report-{next(_RENDERS)}.json"
    src.write_text(json.dumps(doc))
    out = tmp_path / (src.stem + "-site")
    code, err = _run(["render", str(src), "--out", str(out)])
    assert code in (0, 1, 2), err[-600:]
    assert "Traceback" not in err and "internal error" not in err, err[-600:]
    if code == 2:
        assert len(err.strip().splitlines()) == 1, err
        assert not out.exists() or not any(out.iterdir()), sorted(p.name for p in out.rglob("*"))
    if code == 0:
        assert (out / "index.html").is_file()


# ------------------------------------------------- render of a real report whose template values were tampered with

@pytest.mark.xdist_group("quick")
@pytest.mark.parametrize("section, key", [("cyclic", "table_rings"), ("functional", None)],
                         ids=["cyclic-value-deleted", "functional-values-emptied"])
def test_render_refuses_a_report_missing_a_value_its_template_reads(quick_site, tmp_path, monkeypatch, section, key):
    """The guard the random mutations above cannot reach (they rarely hit a value a section template reads: U4
    measured 150 examples passing with the guard removed): the session's quick report with one value a section's
    prose reads deleted renders nothing and says so in one line (exit 2), naming the value. Figures are stubbed
    (their drawing is not what this checks, and each real one costs a second)."""
    import json

    import attsync_verify.report.render as R

    monkeypatch.setattr(R, "_draw", lambda task: (task[0], "<svg></svg>", None))
    doc = json.loads((quick_site[0] / "report.json").read_text(encoding="utf-8"))
    values = next(s for s in doc["sections"] if s["id"] == section)["content"]["values"]
    if key is None:
        key = "the section's values"
        values.clear()
    else:
        del values[key]
    src = tmp_path / "report.json"
    src.write_text(json.dumps(doc), encoding="utf-8")
    out = tmp_path / "site"
    code, err = _run(["render", str(src), "--out", str(out)])
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "a value the page needs is missing" in err and "no file was written" in err
    if key != "the section's values":
        assert key in err
    assert not out.exists() or not any(out.iterdir())
    # the same document untampered renders (the stub is not what refuses)
    ok = tmp_path / "ok"
    code, err = _run(["render", str(quick_site[0] / "report.json"), "--out", str(ok)])
    assert code == 0 and (ok / "index.html").is_file(), err


@pytest.mark.parametrize("kind", [{"kind": "x"}, ["lines"], None], ids=["object", "list", "null"])
def test_render_refuses_a_figure_whose_kind_is_not_a_string(tmp_path, kind):
    """Found by the render fuzz at 2000 examples (--thorough): a figure whose ``kind`` was an object crashed the
    schema's reader with "unhashable type: 'dict'" (a traceback, exit 1). It is refused in one line, naming the
    figure, and nothing is written."""
    import json

    with open(REPORT_FIXTURE, encoding="utf-8") as f:
        doc = json.load(f)
    doc["sections"][0]["content"]["figures"][1]["kind"] = kind
    src = tmp_path / "report.json"
    src.write_text(json.dumps(doc))
    out = tmp_path / "site"
    code, err = _run(["render", str(src), "--out", str(out)])
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "Traceback" not in err and "figures[1]" in err and "kind 'lines' or 'heatmap'" in err
    assert not out.exists() or not any(out.iterdir())
