"""tether_opt.dispersion: shards merged equal the whole run, serially and on a Dask LocalCluster."""

import json

import pytest

import tether_opt

CONFIG = {
    "law": {"family": "odd_cosine", "coefficients": [1.0]},
    "dispersion": {
        "samples": 60,
        "seed": 3,
        "parameters": {
            "tug_position_m": {"uniform": [20, 26]},
            "debris_mass_kg": {"uniform": [1500, 2000]},
        },
        "requirements": {"max_docking_speed_mps": 0.1, "max_peak_tension_n": 2000},
    },
}


def test_shards_merge_to_the_whole_run():
    whole = tether_opt.dispersion(CONFIG)
    assert whole["samples"] == 60
    shards = [tether_opt.dispersion(CONFIG, shard=(k, 3)) for k in range(3)]
    assert tether_opt.dispersion_merge(list(reversed(shards))) == whole
    # The Clopper-Pearson interval holds the estimate.
    anyf = [m for m in whole["modes"] if m["mode"] == "any"][0]
    assert anyf["ci95"]["lower"] <= anyf["probability"] <= anyf["ci95"]["upper"]


def test_invalid_shard_and_distribution_name_their_path():
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.dispersion(CONFIG, shard=(3, 3))
    assert e.value.path == "shard"
    bad = {**CONFIG, "dispersion": {**CONFIG["dispersion"],
                                    "parameters": {"thrust_n": {"normal": {"mean": 100, "std": -1}}}}}
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.dispersion(bad)
    assert e.value.path == "dispersion.parameters.thrust_n.normal.std"


def test_dask_local_cluster_shards_equal_the_serial_run():
    distributed = pytest.importorskip("dask.distributed")
    whole = tether_opt.dispersion(CONFIG)
    with distributed.LocalCluster(n_workers=2, processes=False, threads_per_worker=1) as cluster:
        with distributed.Client(cluster) as client:
            futures = [client.submit(tether_opt.dispersion, CONFIG, shard=(k, 4), pure=False)
                       for k in range(4)]
            shards = client.gather(futures)
    assert tether_opt.dispersion_merge(shards) == whole


def _rare_config(method):
    return {
        "law": {"family": "odd_cosine", "coefficients": [1.0]},
        "dispersion": {
            "seed": 5,
            "method": method,
            "importance": {"stage_samples": 200, "samples": 600},
            "rare_modes": ["peak_tension"],
            "parameters": {
                "tug_position_m": {"normal": {"mean": 22, "std": 0.5, "min": 19, "max": 26}}
            },
            "requirements": {"max_docking_speed_mps": None, "max_peak_tension_n": 1050},
        },
    }


def test_rare_event_method_equals_the_cli(cli, tmp_path):
    cfg = _rare_config("importance")
    mine = tether_opt.dispersion(cfg)
    path = tmp_path / "rare.json"
    path.write_text(json.dumps(cfg))
    r = cli.run(["dispersion", str(path)])
    assert r.returncode == 0, r.stderr.decode()
    assert mine == json.loads(r.stdout)
    stats = mine["modes"][0]["stats"]
    assert stats["mode"] == "peak_tension" and stats["cov"] > 0 and stats["runs"] >= 600
    with pytest.raises(tether_opt.InvalidInput) as e:
        tether_opt.dispersion(cfg, shard=(0, 2))
    assert e.value.path == "shard" and "does not shard" in str(e.value)


def test_method_overrides_the_section():
    assert tether_opt.dispersion(_rare_config("monte_carlo"), method="importance") == (
        tether_opt.dispersion(_rare_config("importance"))
    )
    for bad in ["mcmc", 3]:
        with pytest.raises(tether_opt.InvalidInput) as e:
            tether_opt.dispersion(_rare_config("monte_carlo"), method=bad)
        assert e.value.path == "method"


SENSITIVITY_CONFIG = {
    "law": {"family": "odd_cosine", "coefficients": [1.0]},
    "dispersion": {
        "samples": 10,
        "seed": 4,
        "parameters": {
            "tug_position_m": {"uniform": [20, 24]},
            "thrust_n": {"uniform": [99.9995, 100.0005]},
        },
        "requirements": {"max_docking_speed_mps": None, "max_peak_tension_n": 1000},
        "sensitivity": {"method": "sobol", "samples": 40},
    },
}


def test_sensitivity_indices_are_the_cli_ones(cli):
    whole = tether_opt.dispersion(SENSITIVITY_CONFIG)
    s = whole["sobol_indices"]
    assert s["runs"] == 40 * (2 + 2)
    assert s["parameters"] == ["tug_position_m", "thrust_n"]
    assert [o["output"] for o in s["outputs"]] == [
        "peak_tension_n", "collision_m", "docking_speed_mps", "failure"]
    # x1(0) explains the peak tension alone: its total index is 1 and the thrust's 0, each in
    # its bootstrap interval.
    peak = s["outputs"][0]["indices"]
    for k, exact in [(0, 1.0), (1, 0.0)]:
        i = peak["total"][k]["interval"]
        assert i["lower"] - 1e-6 <= exact <= i["upper"] + 1e-6
    assert cli.json(["dispersion", "-"], json.dumps(SENSITIVITY_CONFIG).encode()) == whole


def test_bad_sensitivity_names_its_path():
    for section, path in [
        ({"method": "sobol", "samples": 5}, "dispersion.sensitivity.samples"),
        ({"method": "sobol", "samples": 40, "n": 1}, "dispersion.sensitivity.n"),
    ]:
        bad = {**SENSITIVITY_CONFIG,
               "dispersion": {**SENSITIVITY_CONFIG["dispersion"], "sensitivity": section}}
        with pytest.raises(tether_opt.InvalidInput) as e:
            tether_opt.dispersion(bad)
        assert e.value.path == path
