"""Every argument beside the config is refused as InvalidInput naming it when it is not of its
kind: no TypeError, OverflowError or RecursionError from inside, and no silent truncation."""

import math

import pytest

import tether_opt

DISPERSION = {
    "law": {"family": "odd_cosine", "coefficients": [1.0]},
    "dispersion": {
        "samples": 8,
        "seed": 1,
        "parameters": {"debris_mass_kg": {"uniform": [1500, 2000]}},
        "requirements": {"max_docking_speed_mps": 0.1},
    },
}


def _refused(call, path):
    with pytest.raises(tether_opt.InvalidInput) as e:
        call()
    assert e.value.path == path, e.value
    assert isinstance(e.value.path, str) and e.value.message
    assert [i.path for i in e.value.errors][0] == path
    return e.value


@pytest.mark.parametrize("points", ["abc", None, math.nan, 10**30, 2.9, True, "10", b"5"])
def test_pareto_points_of_the_wrong_kind(points):
    e = _refused(lambda: tether_opt.pareto(None, points), "points")
    assert "whole number" in e.message or "at most" in e.message


def test_a_float_point_count_is_not_truncated():
    # 2.9 used to run as 2 points; 2.0 is not a whole number either (a count is an int).
    _refused(lambda: tether_opt.pareto(None, 2.9), "points")
    _refused(lambda: tether_opt.pareto(None, 2.0), "points")


def test_numpy_integers_are_whole_numbers():
    np = pytest.importorskip("numpy")
    assert len(tether_opt.pareto(None, np.int64(3))["points"]) == 3


@pytest.mark.parametrize(
    "shard, path",
    [
        ((-1, 2), "shard[0]"),
        ((0,), "shard"),
        ("0/2", "shard"),
        ((0, 2**64), "shard[1]"),
        ((0, 1.5), "shard[1]"),
        ((2, 2), "shard"),
    ],
)
def test_dispersion_shard_of_the_wrong_kind(shard, path):
    _refused(lambda: tether_opt.dispersion(DISPERSION, shard=shard), path)


@pytest.mark.parametrize("samples", [-1, 1.5, "10", 2**64])
def test_dispersion_samples_of_the_wrong_kind(samples):
    _refused(lambda: tether_opt.dispersion(DISPERSION, samples=samples), "samples")


@pytest.mark.parametrize("seed", [-1, 2**64, 0.5, "3"])
def test_dispersion_seed_of_the_wrong_kind(seed):
    _refused(lambda: tether_opt.dispersion(DISPERSION, seed=seed), "seed")


def test_the_whole_seed_range_is_accepted():
    a = tether_opt.dispersion(DISPERSION, seed=2**64 - 1, samples=8)
    b = tether_opt.dispersion(DISPERSION, seed=2**64 - 1, samples=8)
    assert a == b and a["samples"] == 8


def test_dispersion_merge_of_what_is_not_shards():
    _refused(lambda: tether_opt.dispersion_merge(None), "shards")
    _refused(lambda: tether_opt.dispersion_merge("abc"), "shards")
    _refused(lambda: tether_opt.dispersion_merge([3]), "shards[0]")
    shard = tether_opt.dispersion(DISPERSION, shard=(0, 2))
    _refused(lambda: tether_opt.dispersion_merge([shard, {"x": object()}]), "shards[1].x")
    bad = {**shard, "samples": [{1, 2}]}
    _refused(lambda: tether_opt.dispersion_merge([bad]), "shards[0].samples[0]")


def test_name_must_be_a_string():
    _refused(lambda: tether_opt.simulate(None, name=5), "name")
    _refused(lambda: tether_opt.solve(None, name=b"x"), "name")


@pytest.mark.parametrize("timeout", [0, -1, math.nan, math.inf, "1", True, 10**400])
def test_timeout_of_the_wrong_kind(timeout):
    _refused(lambda: tether_opt.pareto(None, 3, timeout=timeout), "timeout")


def test_cancel_and_progress_of_the_wrong_kind_are_also_type_errors():
    for kw, path in (({"cancel": 3}, "cancel"), ({"progress": 3}, "progress")):
        e = _refused(lambda: tether_opt.solve(**kw), path)
        assert isinstance(e, TypeError)


def test_a_dict_nested_thousands_deep():
    deep = {}
    d = deep
    for _ in range(5000):
        d["a"] = {}
        d = d["a"]
    limit = tether_opt._core.MAX_DEPTH
    e = _refused(lambda: tether_opt.solve({"system": deep}), "system" + ".a" * (limit - 1))
    assert str(limit) in e.message


def test_the_depth_limit_is_the_json_readers():
    # A document as deep as the limit (the top-level object and limit - 1 arrays) reaches
    # the request layer (which refuses the unknown key `x`, so it was read); one level more
    # is refused by the walk, and the same depth in JSON text by the request layer's reader,
    # so the two agree.
    limit = tether_opt._core.MAX_DEPTH
    value = 0
    for _ in range(limit - 1):
        value = [value]
    e = _refused(lambda: tether_opt.solve({"x": value}), "x")
    assert "unknown field" in e.message
    _refused(lambda: tether_opt.solve({"x": [value]}), "x" + "[0]" * (limit - 1))
    text = '{"x": ' + "[" * limit + "0" + "]" * limit + "}"
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.solve(text)
    assert "recursion limit" in e.value.message
    ok = '{"x": ' + "[" * (limit - 1) + "0" + "]" * (limit - 1) + "}"
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.solve(ok)
    assert "unknown field" in e.value.message
