"""plot: the figure of a simulate, solve, pareto or dispersion result is the CLI's ``--plot``
SVG, byte for byte."""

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


def _cli_figure(cli, tmp_path, args):
    out = tmp_path / "cli.svg"
    r = cli.run([*args, "--plot", str(out)])
    assert r.returncode == 0, r.stderr.decode()
    return out.read_bytes()


def test_simulate_figure_equals_cli(cli, configs, tmp_path):
    path = configs / "fig4d.json"
    run = tether_opt.simulate(path)
    mine = tmp_path / "py.svg"
    svg = run.plot(mine)
    theirs = _cli_figure(cli, tmp_path, ["simulate", "configs/fig4d.json"])
    assert mine.read_bytes() == theirs
    assert tether_opt.plot(run).encode("utf-8") == theirs
    assert svg.startswith("<svg")


def test_overlaid_simulate_figure_equals_cli(cli, configs, tmp_path):
    names = ["fig4a", "fig4b"]
    runs = [tether_opt.simulate(configs / f"{n}.json") for n in names]
    theirs = _cli_figure(cli, tmp_path, ["simulate", *[f"configs/{n}.json" for n in names]])
    assert tether_opt.plot(runs).encode("utf-8") == theirs


def test_simulate_figure_survives_pickle(configs):
    import pickle

    run = tether_opt.simulate(configs / "fig4d.json")
    assert pickle.loads(pickle.dumps(run)).plot() == run.plot()


def test_pareto_figure_equals_cli(cli, configs, tmp_path):
    front = tether_opt.pareto(None, 5)
    theirs = _cli_figure(cli, tmp_path, ["pareto", "--points", "5"])
    assert tether_opt.plot(front).encode("utf-8") == theirs


def test_dispersion_figure_equals_cli(cli, configs, tmp_path):
    mine = tmp_path / "py.svg"
    summary = tether_opt.dispersion(
        configs / "dispersion-demo.json", samples=300, seed=7, plot=mine
    )
    out = tmp_path / "cli.svg"
    r = cli.run(
        [
            "dispersion",
            "configs/dispersion-demo.json",
            "--samples",
            "300",
            "--seed",
            "7",
            "--plot",
            str(out),
        ]
    )
    assert r.returncode == 0, r.stderr.decode()
    assert mine.read_bytes() == out.read_bytes()
    assert summary == tether_opt.dispersion(configs / "dispersion-demo.json", samples=300, seed=7)


def test_figures_refuse_what_they_cannot_draw(configs, tmp_path):
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.plot([tether_opt.simulate(configs / "fig4d.json"), {"a": 1}])
    assert e.value.path == "result" and "item 1" in str(e.value)
    summary = tether_opt.dispersion(configs / "dispersion-demo.json", samples=20)
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.plot(summary)
    assert "plot= to tether_opt.dispersion" in str(e.value)
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.dispersion(
            configs / "dispersion-demo.json", shard=(0, 2), plot=tmp_path / "x.svg"
        )
    assert e.value.path == "plot"
    assert not (tmp_path / "x.svg").exists()
