"""Python-side timings of tether_opt (docs/performance.md, "Python package"): the default
solve through Python against `cargo bench -p tether-opt-py --bench api`, a 50,000-sample
trajectory into numpy, and four threads against four sequential solves.

    python crates/py/bench/bench.py
"""

from __future__ import annotations

import statistics
import threading
import time
import timeit
from typing import Callable, List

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


def main() -> None:
    print(f"tether_opt {tether_opt.__version__}")
    solve = lambda: tether_opt.solve()  # noqa: E731
    core = lambda: _core.solve("default", b"{}")  # noqa: E731
    solve()
    print(f"solve() default                    {median_ms(solve, 50):8.3f} ms")
    print(f"_core.solve('default', b'{{}}')     {median_ms(core, 50):8.3f} ms")

    fifty = {"simulation": {"output_step_s": 0.0009}}
    r = tether_opt.simulate(fifty)
    print(f"simulate() 50k samples ({len(r.trajectory)})   {median_ms(lambda: tether_opt.simulate(fifty), 5):8.3f} ms")
    print(f"SimResult.to_dict() 50k samples    {median_ms(r.to_dict, 1, 5):8.3f} ms")

    # Four solves heavy enough to dwarf thread start-up: 22 terms.
    heavy = {"optimise": {"terms": 22}}
    tether_opt.solve(heavy)
    seq: List[float] = []
    par: List[float] = []
    for _ in range(7):
        t0 = time.perf_counter()
        for _ in range(4):
            tether_opt.solve(heavy)
        seq.append(time.perf_counter() - t0)
        par.append(four_threads(lambda: tether_opt.solve(heavy)))
    s, p = statistics.median(seq) * 1e3, statistics.median(par) * 1e3
    print(f"4 solves (22 terms) sequential     {s:8.3f} ms")
    print(f"4 solves (22 terms) in 4 threads   {p:8.3f} ms   ({s / p:.2f}x)")


if __name__ == "__main__":
    main()
