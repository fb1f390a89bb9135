"""verify: exact extrema of the rigid closed form, reports like the CLI's."""

import json

import pytest

import tether_opt

ODD_COSINE = {"law": {"family": "odd_cosine", "coefficients": [0.6, 0.4]}}


def test_odd_cosine_fails_at_46_32_s():
    r = tether_opt.verify(ODD_COSINE)
    assert not r.ok
    v = r.first_violation
    assert v is not None and not v["ok"]
    assert v["first_failure_s"] == pytest.approx(46.32, abs=0.01)
    assert any(not c["ok"] for c in r.checks)
    assert r.model == "rigid"


def test_report_equals_cli(cli, tmp_path):
    p = tmp_path / "odd.json"
    p.write_text(json.dumps(ODD_COSINE))
    r = tether_opt.verify(p)
    assert r.to_dict() == cli.json(["verify", str(p)])
    assert cli.run(["verify", str(p)]).returncode == 1


def test_a_solve_result_verifies():
    s = tether_opt.solve()
    r = tether_opt.verify(s)
    assert r.ok
    assert r.first_violation is None
    assert r.checks and all(c["ok"] for c in r.checks)
