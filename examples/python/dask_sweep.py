"""The mission design sweep (mission_design.py) on a dask.distributed cluster.

Each solve is a task; tether_opt releases the GIL, so threads of one worker solve in
parallel, and results pickle, so worker processes work too. The rows are exactly those of
the serial loop.

    python examples/python/dask_sweep.py            # threads of this process
    python examples/python/dask_sweep.py --processes 2
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any, Dict, List

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import mission_design  # noqa: E402


def sweep(client: Any, all_cases: List[Dict[str, Any]]) -> List[Dict[str, Any]]:
    """The rows of ``all_cases`` solved as tasks on ``client``, in order."""
    futures = client.map(mission_design.run_case, all_cases, pure=False)
    return client.gather(futures)


def local_cluster(processes: int = 0) -> Any:
    """A LocalCluster: two threads in this process (``processes=0``) or that many worker
    processes of one thread each."""
    from dask.distributed import LocalCluster

    if processes:
        # Worker processes cannot import this directory's module: ship it by value.
        import cloudpickle

        cloudpickle.register_pickle_by_value(mission_design)
        return LocalCluster(
            n_workers=processes, threads_per_worker=1, processes=True, dashboard_address=None
        )
    return LocalCluster(
        n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None
    )


def main() -> None:
    from dask.distributed import Client

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--processes", type=int, default=0, help="worker processes (0: threads)")
    args = ap.parse_args()
    all_cases = mission_design.cases()
    with local_cluster(args.processes) as cluster, Client(cluster) as client:
        rows = sweep(client, all_cases)
    assert rows == mission_design.serial(all_cases), "the cluster disagrees with the loop"
    mission_design.print_table(rows)
    print(f"{len(rows)} solves on the cluster, identical to the serial loop")


if __name__ == "__main__":
    main()
