"""simulate: Table 1's known answers, the trajectory as numpy columns, and the CLI's document."""

import json

import numpy as np
import pytest

import tether_opt


def test_table1_law8_peak_tension_rigid():
    # Table 1, law (8) on the rigid tether (closed form, eq. (10)): peak 90.20 N.
    r = tether_opt.simulate({"simulation": {"model": "rigid"}})
    assert r.summary["peak_tension_n"] == pytest.approx(90.20, abs=0.01)
    assert r.summary["model"] == "rigid"


def test_trajectory_columns_are_numpy_and_match_the_summary():
    r = tether_opt.simulate({"simulation": {"model": "rigid"}})
    tr = r.trajectory
    n = len(tr)
    assert n > 100
    for col in tr:
        assert isinstance(col, np.ndarray)
        assert col.dtype == np.float64
        assert col.shape == (n,)
    # The sampled peak cannot exceed the run's peak (located between samples too).
    assert tr.tension.max() <= r.summary["peak_tension_n"] * (1 + 1e-12)
    # The run's located peak is a sample, marked as such.
    peak = [i for i, k in tr.marks.items() if k == "peak_tension"]
    assert len(peak) == 1
    assert tr.tension[peak[0]] == r.summary["peak_tension_n"]
    # The regular samples are at the default output step; events and extrema sit between.
    assert np.all(np.diff(tr.t) >= 0)
    step = np.diff(tr.t[tr.regular()])
    np.testing.assert_allclose(step, 0.1, rtol=1e-9)
    assert tr.t[-1] == pytest.approx(r.summary["end_time_s"], rel=1e-12)


def test_to_dict_equals_cli_output(cli):
    r = tether_opt.simulate(None)
    assert r.to_dict() == cli.json(["simulate"])


def test_solve_result_simulates_like_the_cli(cli, tmp_path):
    s = tether_opt.solve()
    p = tmp_path / "law.json"
    p.write_text(json.dumps(s))
    mine = tether_opt.simulate(s, name=str(p))
    assert mine.to_dict() == cli.json(["simulate", str(p)])
    assert mine.rigid_certificate is not None  # viscoelastic run of a rigid solve


def test_fifty_thousand_samples():
    # Output every 0.9 ms up to docking at 48.41 s: more than 50,000 samples, built
    # straight into numpy.
    r = tether_opt.simulate({"simulation": {"output_step_s": 0.0009}})
    tr = r.trajectory
    assert len(tr) >= 50_000
    assert tr.t[0] == pytest.approx(0.0, abs=1e-12)
    assert tr.t[-1] == pytest.approx(r.summary["end_time_s"], abs=0.0009)
    assert np.all(np.diff(tr.t) >= 0)
    assert np.all(np.diff(tr.t[tr.regular()]) > 0)
    # The last sample is the final state of the summary.
    last = r.summary["final_state"]
    assert tr.x1[-1] == pytest.approx(last["tug_position_m"], rel=1e-6)
