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


def median_ms(f: Callable[[], object], number: int, repeat: int = 15) -> float:
    """Median over ``repeat`` runs of the mean time of ``number`` calls, in ms."""
    runs = timeit.repeat(f, number=number, repeat=repeat)
    return statistics.median(runs) / number * 1e3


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
) -> Tuple[float, float, float]:
    """Alternates ``number`` Python calls with ``number`` timings of the same request-layer
    call in Rust (``_core._time_rust``), ``rounds`` times; returns the medians of the mean
    Python time, the mean Rust time (ms) and of the per-round overhead ratio − 1."""
    py: List[float] = []
    rust: List[float] = []
    ratio: List[float] = []
    for _ in range(rounds):
        t0 = time.perf_counter()
        for _ in range(number):
            call()
        p = (time.perf_counter() - t0) / number
        r = sum(_core._time_rust(op, document, number)) / number
        py.append(p)
        rust.append(r)
        ratio.append(p / r - 1.0)
    return (
        statistics.median(py) * 1e3,
        statistics.median(rust) * 1e3,
        statistics.median(ratio),
    )


def main() -> None:
    print(f"tether_opt {tether_opt.__version__}, load average {os.getloadavg()[0]:.1f}")
    tether_opt.solve()
    p, r, o = interleaved(tether_opt.solve, "solve", b"{}", 20, 25)
    print(f"default solve: Python {p:.3f} ms, Rust {r:.3f} ms, overhead {o * 100:+.1f} %")

    fifty = {"simulation": {"output_step_s": 0.0009}}
    doc = json.dumps(fifty).encode()
    n = len(tether_opt.simulate(fifty).trajectory)
    p, r, o = interleaved(lambda: tether_opt.simulate(fifty), "simulate", doc, 3, 25)
    print(
        f"simulate, {n} samples into numpy: Python {p:.3f} ms, Rust {r:.3f} ms, "
        f"conversion {p - r:.3f} ms ({o * 100:+.1f} %)"
    )
    res = tether_opt.simulate(fifty)
    print(f"SimResult.to_dict(), {n} samples (a list of dicts): {median_ms(res.to_dict, 1, 5):.1f} ms")

    # Four solves heavy enough to dwarf thread start-up: 22 terms.
    heavy = {"optimise": {"terms": 22}}
    tether_opt.solve(heavy)
    seq: List[float] = []
    par: List[float] = []
    for _ in range(15):
        t0 = time.perf_counter()
        for _ in range(4):
            tether_opt.solve(heavy)
        seq.append(time.perf_counter() - t0)
        par.append(four_threads(lambda: tether_opt.solve(heavy)))
    s, p = statistics.median(seq) * 1e3, statistics.median(par) * 1e3
    print(f"4 solves (22 terms): sequential {s:.3f} ms, 4 threads {p:.3f} ms ({s / p:.2f}x)")


if __name__ == "__main__":
    main()
