"""A long call stops on its `cancel` handle, set from any thread, and after its `timeout`:
the way to stop a call on a thread that Ctrl-C does not reach."""

import threading
import time

import pytest

import tether_opt


def _time_of(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0


def test_cancel_from_another_thread_stops_pareto_on_a_worker_thread():
    full = _time_of(lambda: tether_opt.pareto(None, 300))
    cancel = threading.Event()
    outcome = {}

    def run():
        t0 = time.perf_counter()
        try:
            tether_opt.pareto(None, 300, cancel=cancel)
            outcome["result"] = "finished"
        except tether_opt.Cancelled as e:
            outcome["result"] = e
        outcome["elapsed"] = time.perf_counter() - t0

    worker = threading.Thread(target=run)
    worker.start()
    time.sleep(0.05 * full)
    set_at = time.perf_counter()
    cancel.set()
    worker.join(timeout=30)
    stopped_after = time.perf_counter() - set_at
    assert not worker.is_alive()
    assert isinstance(outcome["result"], tether_opt.Cancelled), outcome
    assert isinstance(outcome["result"], tether_opt.TetherOptError)
    # It stopped well before the whole front, within a poll and a point of the cancel.
    assert outcome["elapsed"] < 0.5 * full, (outcome, full)
    assert stopped_after < 1.0
    # The module is left as it was.
    assert tether_opt.pareto(None, 4) == tether_opt.pareto(None, 4)


def test_a_handle_set_before_the_call_stops_it_before_it_starts():
    cancel = threading.Event()
    cancel.set()
    for call in (
        lambda: tether_opt.solve(cancel=cancel),
        lambda: tether_opt.verify(tether_opt.solve(), cancel=cancel),
        lambda: tether_opt.pareto(None, 1000, cancel=cancel),
    ):
        t0 = time.perf_counter()
        with pytest.raises(tether_opt.Cancelled):
            call()
        assert time.perf_counter() - t0 < 1.0


def test_a_handle_never_set_changes_nothing():
    cancel = threading.Event()
    assert tether_opt.solve(cancel=cancel, timeout=600) == tether_opt.solve()
    assert tether_opt.pareto(None, 5, cancel=cancel) == tether_opt.pareto(None, 5)
    law = tether_opt.solve()
    assert tether_opt.verify(law, cancel=cancel, timeout=600) == tether_opt.verify(law)


def test_timeout_stops_a_long_pareto():
    t0 = time.perf_counter()
    with pytest.raises(tether_opt.TimedOut) as e:
        tether_opt.pareto(None, 1000, timeout=0.3)
    elapsed = time.perf_counter() - t0
    assert isinstance(e.value, TimeoutError) and isinstance(e.value, tether_opt.Cancelled)
    assert "0.3 s" in str(e.value)
    # The front takes several seconds; it stops at the next point after the timeout.
    assert 0.3 <= elapsed < 3.0


def test_timeout_stops_a_design(configs):
    with pytest.raises(tether_opt.TimedOut):
        tether_opt.solve(configs / "design-reel-1.json", timeout=0.3)


def test_timeout_stops_a_dispersion():
    cfg = {
        "law": {"family": "odd_cosine", "coefficients": [1.0]},
        "dispersion": {
            "samples": 100000,
            "parameters": {"debris_mass_kg": {"uniform": [1500, 2000]}},
            "requirements": {"max_docking_speed_mps": 0.1},
        },
    }
    t0 = time.perf_counter()
    with pytest.raises(tether_opt.TimedOut):
        tether_opt.dispersion(cfg, timeout=0.2)
    assert time.perf_counter() - t0 < 5.0


def test_any_object_with_is_set_is_a_handle():
    class After:
        """Set after n looks: the call polls it, at 20 Hz."""

        def __init__(self, n):
            self.n = n

        def is_set(self):
            self.n -= 1
            return self.n < 0

    with pytest.raises(tether_opt.Cancelled):
        tether_opt.pareto(None, 1000, cancel=After(3))


def test_an_exception_from_is_set_is_raised():
    class Broken:
        def is_set(self):
            raise LookupError("broken handle")

    with pytest.raises(LookupError):
        tether_opt.pareto(None, 100, cancel=Broken())
    assert tether_opt.pareto(None, 3)["points"]
