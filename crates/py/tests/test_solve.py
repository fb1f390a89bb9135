"""solve: the same document as the CLI, statuses as answers, viscoelastic solves with progress."""

import json

import pytest

import tether_opt


def _same(a, b, path="$"):
    """Field-by-field equality that names the first difference; floats bit for bit."""
    assert type(a) is type(b), f"{path}: {type(a).__name__} != {type(b).__name__}"
    if isinstance(a, dict):
        assert list(a) == list(b), f"{path}: keys {list(a)} != {list(b)}"
        for k in a:
            _same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, list):
        assert len(a) == len(b), f"{path}: length {len(a)} != {len(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            _same(x, y, f"{path}[{i}]")
    elif isinstance(a, float):
        assert a.hex() == b.hex(), f"{path}: {a!r} != {b!r}"
    else:
        assert a == b, f"{path}: {a!r} != {b!r}"


def test_default_solve_equals_cli_json(cli):
    mine = tether_opt.solve()
    theirs = cli.json(["solve"])
    _same(mine, theirs)
    assert mine["status"] == "optimal"


def test_config_file_solve_equals_cli_json(cli, configs):
    path = configs / "table1.json"
    mine = tether_opt.solve(path, name=str(path.relative_to(configs.parent)))
    theirs = cli.json(["solve", "configs/table1.json"])
    _same(mine, theirs)


def test_every_input_form_gives_the_same_answer(configs):
    path = configs / "table1.json"
    text = path.read_text()
    by_path = tether_opt.solve(str(path), name="x")
    assert tether_opt.solve(json.loads(text), name="x") == by_path
    assert tether_opt.solve(text, name="x") == by_path
    assert tether_opt.solve(text.encode(), name="x") == by_path


def test_infeasible_is_an_answer_not_an_exception(cli):
    # A fixed thrust far below what any law of the family needs to keep T >= T_min.
    cfg = {"optimise": {"thrust_n": 1.0, "min_tension_n": 50.0}}
    r = tether_opt.solve(cfg)
    assert r["status"] == "infeasible"
    assert r["message"]
    theirs = cli.json(["solve", "-"], stdin=json.dumps(cfg).encode())
    r.pop("config")
    theirs.pop("config")
    _same(r, theirs)


def test_min_thrust_through_solve_equals_cli(cli, configs):
    path = "configs/threshold-law8-paper.json"
    calls = []
    mine = tether_opt.solve(
        configs.parent / path, name=path, progress=lambda d, n: calls.append((d, n))
    )
    _same(mine, cli.json(["solve", path]))
    assert mine["status"] == "optimal"
    # Progress arrives from the calling thread; the last call is the finished count.
    assert calls and calls[-1][0] == calls[-1][1]
    assert all(a[0] <= b[0] for a, b in zip(calls, calls[1:]))


def test_progress_must_be_callable():
    with pytest.raises(TypeError):
        tether_opt.solve(progress=3)
