"""Results and configs pickle and come back equal (multiprocessing, Dask and Ray ship them)."""

import pickle

import numpy as np

import tether_opt


def test_sim_result_round_trip():
    r = tether_opt.simulate(None)
    back = pickle.loads(pickle.dumps(r))
    assert back == r
    assert back.to_dict() == r.to_dict()
    assert isinstance(back.trajectory.tension, np.ndarray)
    assert back.summary == r.summary and back.events == r.events


def test_report_and_solve_round_trip():
    s = tether_opt.solve()
    assert pickle.loads(pickle.dumps(s)) == s
    rep = tether_opt.verify(s)
    back = pickle.loads(pickle.dumps(rep))
    assert back == rep and back.ok == rep.ok and back.checks == rep.checks


def test_unpickled_result_is_a_valid_input():
    s = pickle.loads(pickle.dumps(tether_opt.solve()))
    r1 = tether_opt.simulate(s)
    r2 = pickle.loads(pickle.dumps(r1))
    assert tether_opt.verify(s).ok
    assert r2 == r1


def test_sim_result_from_cli_document_equals_the_direct_one():
    r = tether_opt.simulate(None)
    assert tether_opt.SimResult(r.to_dict()) == r
