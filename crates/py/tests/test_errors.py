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
    assert e.value.path == "system.thrust_n"
    for bad, path in (
        ({"law": {"family": "odd_cosine", "coefficients": [1.0, math.inf]}}, "law.coefficients[1]"),
        ({"system": {"tug_mass_kg": -math.inf}}, "system.tug_mass_kg"),
    ):
        with pytest.raises(tether_opt.InvalidInput) as e:
            tether_opt.simulate(bad)
        assert e.value.path == path
        assert "finite" in e.value.message


def test_missing_file(tmp_path):
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.solve(tmp_path / "nope.json")
    assert "nope.json" in e.value.message


def test_missing_file_is_a_file_not_found_error(tmp_path):
    path = tmp_path / "nope.json"
    with pytest.raises(FileNotFoundError) as e:
        tether_opt.simulate(str(path))
    assert e.value.filename == str(path)
    assert isinstance(e.value, tether_opt.InvalidInput)
    assert str(path) in str(e.value)
    back = pickle.loads(pickle.dumps(e.value))
    assert isinstance(back, FileNotFoundError) and back.filename == str(path)


def test_reading_is_bounded_by_the_document_limit(tmp_path):
    import resource

    limit = tether_opt._core.MAX_DOCUMENT_BYTES
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    for call in (tether_opt.simulate, tether_opt.verify, tether_opt.solve):
        with pytest.raises(tether_opt.InvalidInput) as e:
            call("/dev/zero")
        assert e.value.path == ""
        assert str(limit) in e.value.message and "/dev/zero" in e.value.message
    # The peak resident set grew by at most a few documents' worth (kB on Linux), not by
    # what /dev/zero would give.
    grown_kb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - before
    assert grown_kb * 1024 < 8 * limit, grown_kb
    # A file of exactly the limit is read (and refused by the parser for what it holds); one
    # byte more is refused by its size.
    at = tmp_path / "at.json"
    at.write_bytes(b" " * limit)
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.simulate(at)
    assert "empty document" in e.value.message
    over = tmp_path / "over.json"
    over.write_bytes(b" " * (limit + 1))
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.simulate(over)
    assert str(limit) in e.value.message


def test_messages_are_in_plain_words():
    cases = [
        ({"system": {"tug_mass_kg": "heavy"}}, "system.tug_mass_kg", "expected a number"),
        ({"optimise": {"terms": 2.5}}, "optimise.terms", "expected a whole number ≥ 0"),
        ({"optimise": {"terms": -1}}, "optimise.terms", "expected a whole number ≥ 0"),
    ]
    for cfg, path, words in cases:
        with pytest.raises(tether_opt.InvalidInput) as e:
            tether_opt.solve(cfg)
        assert e.value.path == path
        assert words in e.value.message, e.value.message
        for rust in ("f64", "usize", "u64", "u32", "i64"):
            assert rust not in e.value.message, e.value.message


def test_errors_list_every_offending_field():
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.solve({"system": {"tug_mass_kg": -1.0}})
    assert e.value.errors == [(e.value.path, e.value.message)]
    assert e.value.errors[0].path == "system.tug_mass_kg"
    many = tether_opt.InvalidInput("a", "one", [("a", "one"), ("b.c", "two")])
    assert str(many) == "a: one\nb.c: two"
    back = pickle.loads(pickle.dumps(many))
    assert back.errors == many.errors and back.path == "a"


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
