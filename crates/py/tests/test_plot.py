"""plot: the figure of a solve result is the CLI's ``--plot`` SVG, byte for byte."""

import pytest

import tether_opt


def _cli_svg(cli, tmp_path, args):
    out = tmp_path / "cli.svg"
    r = cli.run(["solve", *args, "--plot", str(out)])
    assert r.returncode == 0, r.stderr.decode()
    return out.read_bytes()


def test_default_solve_figure_equals_cli(cli, tmp_path):
    mine = tmp_path / "py.svg"
    svg = tether_opt.plot(tether_opt.solve(), mine)
    theirs = _cli_svg(cli, tmp_path, [])
    assert mine.read_bytes() == theirs
    assert svg.encode("utf-8") == theirs
    assert svg.startswith("<svg") and "Tension T(t), rigid tether" in svg


@pytest.mark.parametrize("name", ["table1", "threshold-law8-no-compression"])
def test_config_solve_figure_equals_cli(cli, configs, tmp_path, name):
    path = configs / f"{name}.json"
    result = tether_opt.solve(path)
    mine = tmp_path / "py.svg"
    tether_opt.plot(result, mine, config=path)
    assert mine.read_bytes() == _cli_svg(cli, tmp_path, [f"configs/{name}.json"])


def test_viscoelastic_figure_draws_its_scenarios(configs):
    path = configs / "threshold-law8-no-compression.json"
    result = tether_opt.solve(path)
    svg = tether_opt.plot(result, config=path)
    assert f"min_thrust at F = {result['thrust_n']:.2f} N" in svg
    assert "scenario " in svg


def test_not_a_result_is_invalid_input():
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.plot([1, 2])
    assert e.value.path == "result"
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.plot({"status": "optimal", "config": 3})
    assert "not a solve result" in str(e.value)
