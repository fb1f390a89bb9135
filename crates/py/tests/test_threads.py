"""The GIL is released while Rust computes: threads solve at once and get the serial answers."""

import threading
from concurrent.futures import ThreadPoolExecutor

import tether_opt

CONFIGS = [
    {"system": {"debris_mass_kg": m}, "optimise": {"terms": 10}} for m in (1000, 1700, 2400, 3000)
]


def test_four_threads_give_the_serial_answers():
    serial = [tether_opt.solve(c) for c in CONFIGS]
    start = threading.Barrier(len(CONFIGS))

    def run(c):
        start.wait()
        return tether_opt.solve(c)

    with ThreadPoolExecutor(len(CONFIGS)) as pool:
        parallel = list(pool.map(run, CONFIGS))
    assert parallel == serial


def test_another_thread_runs_while_a_long_call_computes():
    # While a pareto front is computed (GIL released), this thread keeps executing Python.
    done = threading.Event()
    ticks = 0

    def long_call():
        tether_opt.pareto(None, 200)
        done.set()

    t = threading.Thread(target=long_call)
    t.start()
    while not done.is_set():
        ticks += 1
        done.wait(0.001)
    t.join()
    assert ticks > 10
