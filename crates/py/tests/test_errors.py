"""Invalid input raises InvalidInput with the JSON path of the bad value, as the CLI names it."""

import math
import pickle

import pytest

import tether_opt


@pytest.mark.parametrize(
    "config, path",
    [
        ({"system": {"tug_mass_kg": -1.0}}, "system.tug_mass_kg"),
        ({"system": {"tether": {"stiffness_n": -5.0}}}, "system.tether.stiffness_n"),
        ({"optimise": {"terms": 0}}, "optimise.terms"),
        ({"sytem": {}}, "sytem"),
    ],
)
def test_invalid_input_names_the_path(config, path):
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.solve(config)
    assert e.value.path == path
    assert e.value.message
    assert str(e.value).startswith(path + ": ")
    assert isinstance(e.value, ValueError)
    assert isinstance(e.value, tether_opt.TetherOptError)


def test_path_matches_the_cli_message(cli):
    import json

    cfg = {"system": {"tug_mass_kg": -1.0}}
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.solve(cfg)
    r = cli.run(["solve", "-"], stdin=json.dumps(cfg).encode())
    assert r.returncode == 2
    assert f"stdin: {e.value}" in r.stderr.decode()


def test_simulate_law_path():
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.simulate({"law": {"family": "odd_cosine", "coefficients": [0.6] * 10_000}})
    assert e.value.path == "law.coefficients"


def test_malformed_json_text_and_duplicate_keys():
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.solve('{"system": {"tug_mass_kg": 1, "tug_mass_kg": 2}}')
    assert "tug_mass_kg" in str(e.value)
    with pytest.raises(tether_opt.InvalidInput):
        tether_opt.solve(b"{not json")


def test_nan_is_not_json():
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.solve({"system": {"thrust_n": math.nan}})
    assert e.value.path == ""


def test_missing_file(tmp_path):
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.solve(tmp_path / "nope.json")
    assert "nope.json" in e.value.message


def test_pareto_points_out_of_range():
    for points in (1, -3, 100_000):
        with pytest.raises(tether_opt.InvalidInput) as e:
            tether_opt.pareto(None, points)
        assert e.value.path == "points"
        assert str(points) in e.value.message


def test_exceptions_pickle():
    e = tether_opt.InvalidInput("system.tug_mass_kg", "must be > 0, got -1")
    back = pickle.loads(pickle.dumps(e))
    assert (back.path, back.message, str(back)) == (e.path, e.message, str(e))
    f = pickle.loads(pickle.dumps(tether_opt.RunFailed("integration failed")))
    assert isinstance(f, RuntimeError) and f.message == "integration failed"
