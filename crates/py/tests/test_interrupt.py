"""Ctrl-C and exceptions from a progress callback stop a long call cleanly."""

import _thread
import signal
import threading
import time

import pytest

import tether_opt


@pytest.fixture(autouse=True)
def sigint_raises_keyboard_interrupt():
    """Python's own Ctrl-C handler, whatever the run inherited: a shell starting the tests as
    a background job ignores SIGINT, and then `interrupt_main` does nothing."""
    before = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, before)


def test_callback_raising_keyboard_interrupt_stops_pareto():
    calls = []

    def progress(done, total):
        calls.append((done, total))
        raise KeyboardInterrupt

    t0 = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):
        tether_opt.pareto(None, 1000, progress=progress)
    assert len(calls) == 1
    elapsed = time.perf_counter() - t0
    # Stops at the next point rather than computing all 1000 (several seconds here).
    full = _time_of(lambda: tether_opt.pareto(None, 1000))
    assert elapsed < full
    # The module is usable and gives the same answers afterwards.
    assert tether_opt.solve()["status"] == "optimal"
    assert tether_opt.pareto(None, 5) == tether_opt.pareto(None, 5)


def test_callback_exception_is_raised():
    class Stop(Exception):
        pass

    def progress(done, total):
        raise Stop(done)

    with pytest.raises(Stop):
        tether_opt.pareto(None, 300, progress=progress)


def test_sigint_during_pareto_raises_keyboard_interrupt():
    timer = threading.Timer(0.2, _thread.interrupt_main)
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            tether_opt.pareto(None, 1000)
    finally:
        timer.cancel()
    assert tether_opt.pareto(None, 4)["points"]


def test_sigint_during_design_raises_keyboard_interrupt(configs):
    timer = threading.Timer(0.3, _thread.interrupt_main)
    timer.start()
    t0 = time.perf_counter()
    try:
        with pytest.raises(KeyboardInterrupt):
            tether_opt.solve(configs / "design-reel-1.json")
    finally:
        timer.cancel()
    # The design takes several seconds; cancellation lands at its next check.
    assert time.perf_counter() - t0 < 5.0


def _time_of(f):
    t0 = time.perf_counter()
    f()
    return time.perf_counter() - t0
