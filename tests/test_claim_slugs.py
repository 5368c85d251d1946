"""Claim ids are unique as file slugs (issue 25): a claim's counterexample is saved as
``cases/<slug>.json``, so two ids with one slug would overwrite each other's case file. The spec
level refuses them (all_claims), and render refuses a report.json whose ledger has them."""

from __future__ import annotations

import json
import types
from pathlib import Path

import pytest

from attsync_verify.errors import ConfigError
from attsync_verify.ledger import claims as L
from attsync_verify.ledger.claims import all_claims, case_slug, check_case_slugs


def test_every_claim_of_the_ledger_has_its_own_case_file():
    ids = [c.id for c in all_claims()]
    check_case_slugs(ids)
    assert len({case_slug(i).casefold() for i in ids}) == len(ids)


@pytest.mark.parametrize("a, b", [("theorem1-rule", "theorem1/rule"), ("a b", "a-b"), ("x!", "x"),
                                  ("Lemma1", "lemma1")], ids=["slash", "space", "trailing", "case"])
def test_two_ids_naming_one_case_file_are_refused(a, b):
    assert a != b
    with pytest.raises(ValueError, match="name one case file"):
        check_case_slugs([a, b])
    check_case_slugs([a, b + "2"])  # a different slug is fine


def test_all_claims_refuses_a_check_module_adding_a_same_slug_id(monkeypatch):
    real = L._check_modules()
    first = all_claims()[0]
    twin = L.Claim(**{**{f: getattr(first, f) for f in first.__dataclass_fields__}, "id": first.id + "/"})
    extra = types.SimpleNamespace(CLAIMS=(twin,))
    monkeypatch.setattr(L, "_check_modules", lambda: [*real, extra])
    with pytest.raises(RuntimeError, match="name one case file"):
        all_claims()


FIXTURE = Path(__file__).parent / "data" / "report_fixture.json"


def test_render_refuses_a_report_whose_claim_ids_share_a_case_file(tmp_path, capsys):
    from attsync_verify.cli import main

    data = json.loads(FIXTURE.read_text(encoding="utf-8"))
    rows = data["ledger"]["claims"]
    rows.append({**rows[0], "claim": rows[0]["claim"] + "/"})  # a second row, one case file with the first
    p = tmp_path / "report.json"
    p.write_text(json.dumps(data))
    out = tmp_path / "site"
    assert main(["render", str(p), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "name one case file" in err, err
    assert not out.exists()
    with pytest.raises(ConfigError):
        from attsync_verify.report.render import validate_report

        validate_report(data)


def test_render_refuses_a_section_case_file_that_is_a_claims_case_file(tmp_path, capsys):
    """Section "demo"'s first case is cases/demo-1.json: a claim "demo-1" with a counterexample would
    overwrite it (or it the claim's)."""
    from attsync_verify.cli import main

    text = FIXTURE.read_text(encoding="utf-8").replace('"demo.refined"', '"demo-1"')  # the row and its findings
    p = tmp_path / "report.json"
    p.write_text(text)
    out = tmp_path / "site"
    assert main(["render", str(p), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "both write cases/demo-1.json" in err, err
    assert not out.exists()
