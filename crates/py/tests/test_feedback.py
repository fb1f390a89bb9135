"""Feedback laws from Python: the controller record of a simulation, a small gain design and a
dispersion of a feedback law, each the CLI's document."""

import json

import tether_opt

LAW = {
    "family": "tension_feedback",
    "reference": {"family": "odd_cosine", "coefficients": [1.0]},
    "gains": {"k_t": 0.002, "k_l": 0.2},
    "winch": {"max_speed_mps": 1.0, "max_accel_mps2": 0.5, "time_constant_s": 0.2},
    "sensors": {"sample_rate_hz": 10, "delay_samples": 1, "tension_noise_n": 2},
    "seed": 1,
}


def test_simulate_carries_the_control_record(cli, configs):
    path = configs / "feedback-law8-f100.json"
    name = str(path.relative_to(configs.parent))
    r = tether_opt.simulate(path, name=name)
    theirs = cli.json(["simulate", "configs/feedback-law8-f100.json"])
    assert r.control == theirs["control"]
    samples = r.control["samples"]
    # One controller sample every 0.1 s (10 Hz) from t = 0.
    assert samples[0]["time_s"] == 0.0
    assert abs(samples[1]["time_s"] - 0.1) < 1e-12
    # The winch never exceeds its limits, and the energy balance closes.
    assert r.control["max_payout_rate_mps"] <= 1.0 * (1 + 1e-12)
    assert r.control["max_winch_accel_mps2"] <= 0.5 * (1 + 1e-12)
    e = r.control["energy"]
    assert abs(e["residual_j"]) < 1e-6 * abs(e["thrust_work_j"])
    # An open-loop law has no record.
    assert tether_opt.simulate().control is None


def test_a_small_feedback_design(cli):
    config = {
        "system": {"thrust_n": 100},
        "optimise": {
            "model": "viscoelastic",
            "thrust_n": 100,
            "scenarios": [{"name": "a", "tug_position_m": 20}],
            "law": {**LAW, "gains": {"k_t": 0.001, "k_l": 0.1}},
            "feedback": {"search": {"max_generations": 2, "restarts": 0}},
        },
    }
    mine = tether_opt.solve(config, name="stdin")
    theirs = cli.json(["solve", "-"], json.dumps(config).encode())
    assert mine == theirs
    assert mine["status"] in ("optimal", "not_converged")
    assert mine["law"]["gains"] == {"k_t": mine["k_t"], "k_l": mine["k_l"]}
    # The designed law re-simulates to the peak the design reports.
    run = tether_opt.simulate({"system": {"thrust_n": 100}, "law": mine["law"],
                               "initial_state": {"tug_position_m": 20}})
    assert run.summary["peak_tension_n"] == mine["peak_tension_n"]


def test_dispersion_of_a_feedback_law(cli):
    config = {
        "system": {"thrust_n": 100},
        "law": LAW,
        "dispersion": {"samples": 6, "seed": 5,
                       "parameters": {"tug_position_m": {"uniform": [20, 26]}}},
    }
    mine = tether_opt.dispersion(config)
    theirs = cli.json(["dispersion", "-"], json.dumps(config).encode())
    assert mine == theirs
    assert mine["samples"] == 6
    shards = [tether_opt.dispersion(config, shard=(k, 2)) for k in range(2)]
    assert tether_opt.dispersion_merge(shards) == mine
