"""Python-side timings of tether_opt (docs/performance.md, "Python package"): the default
solve through Python against `cargo bench -p tether-opt-py --bench api`, a 50,000-sample
trajectory into numpy, and four threads against four sequential solves.

    python crates/py/bench/bench.py
"""

from __future__ import annotations

import json
import os
import statistics
import threading
import time
import timeit
from typing import Callable, List, Tuple

import tether_opt
from tether_opt import _core
from tether_opt._input import document


def median_ms(f: Callable[[], object], number: int, repeat: int = 15) -> float:
    """Median over ``repeat`` runs of the mean time of ``number`` calls, in ms."""
    runs = timeit.repeat(f, number=number, repeat=repeat)
    return statistics.median(runs) / number * 1e3


def cpu_min_us(f: Callable[[], object], number: int, rounds: int = 15) -> float:
    """Least over ``rounds`` of the mean CPU time (this thread) of ``number`` calls, in us."""
    best = float("inf")
    for _ in range(rounds):
        t0 = time.thread_time()
        for _ in range(number):
            f()
        best = min(best, (time.thread_time() - t0) / number)
    return best * 1e6


def four_threads(f: Callable[[], object]) -> float:
    """Wall time (s) of four threads each calling ``f`` once, started together."""
    start = threading.Barrier(5)
    threads = []

    def run() -> None:
        start.wait()
        f()

    for _ in range(4):
        t = threading.Thread(target=run)
        t.start()
        threads.append(t)
    start.wait()
    t0 = time.perf_counter()
    for t in threads:
        t.join()
    return time.perf_counter() - t0


def interleaved(
    call: Callable[[], object], op: str, document: bytes, number: int, rounds: int
) -> Tuple[float, float, float, float]:
    """Alternates ``number`` Python calls with ``number`` timings of the same request-layer
    call in Rust (``_core._time_rust``, on this thread with the GIL released), ``rounds``
    times. Returns the least over the rounds (as timeit advises: the least is the run the
    machine's other jobs disturbed least), in ms per call: Python CPU time, Rust CPU time
    (CPU time of this thread, which runs the calls), Python wall time, Rust wall time."""
    out: List[List[float]] = [[], [], [], []]
    for _ in range(rounds):
        c0, w0 = time.thread_time(), time.perf_counter()
        for _ in range(number):
            call()
        c1, w1 = time.thread_time(), time.perf_counter()
        _core._time_rust(op, document, number)
        c2, w2 = time.thread_time(), time.perf_counter()
        for i, v in enumerate((c1 - c0, c2 - c1, w1 - w0, w2 - w1)):
            out[i].append(v / number * 1e3)
    py_cpu, rust_cpu, py_wall, rust_wall = (min(v) for v in out)
    return py_cpu, rust_cpu, py_wall, rust_wall


def report(label: str, t: Tuple[float, float, float, float]) -> None:
    """One line: CPU and wall times of the Python call and of the Rust call."""
    pc, rc, pw, rw = t
    print(
        f"{label}: CPU Python {pc:.3f} ms, Rust {rc:.3f} ms, overhead {pc - rc:.3f} ms "
        f"({(pc / rc - 1) * 100:+.1f} %); wall Python {pw:.3f} ms, Rust {rw:.3f} ms"
    )


def main() -> None:
    print(f"tether_opt {tether_opt.__version__}, load average {os.getloadavg()[0]:.1f}")
    tether_opt.solve()
    report("default solve", interleaved(tether_opt.solve, "solve", b"{}", 20, 40))
    parse = min(_core._time_rust("parse", b"{}", 2000)) * 1e6
    convert = min(_core._time_rust("convert", b"{}", 2000)) * 1e6
    wrap = cpu_min_us(lambda: document({}), 2000)
    print(
        f"  of which: parse {parse:.1f} us, response to Python {convert:.1f} us, "
        f"dict to JSON in Python {wrap:.1f} us"
    )

    fifty = {"simulation": {"output_step_s": 0.0009}}
    doc = json.dumps(fifty).encode()
    n = len(tether_opt.simulate(fifty).trajectory)
    report(
        f"simulate, {n} samples into numpy",
        interleaved(lambda: tether_opt.simulate(fifty), "simulate", doc, 3, 40),
    )
    res = tether_opt.simulate(fifty)
    print(f"SimResult.to_dict(), {n} samples (a list of dicts): {median_ms(res.to_dict, 1, 5):.1f} ms")

    # Four solves heavy enough to dwarf thread start-up: 22 terms.
    heavy = {"optimise": {"terms": 22}}
    tether_opt.solve(heavy)
    seq: List[float] = []
    par: List[float] = []
    for _ in range(25):
        t0 = time.perf_counter()
        for _ in range(4):
            tether_opt.solve(heavy)
        seq.append(time.perf_counter() - t0)
        par.append(four_threads(lambda: tether_opt.solve(heavy)))
    s, p = min(seq) * 1e3, min(par) * 1e3
    print(f"4 solves (22 terms): sequential {s:.3f} ms, 4 threads {p:.3f} ms ({s / p:.2f}x)")


if __name__ == "__main__":
    main()
