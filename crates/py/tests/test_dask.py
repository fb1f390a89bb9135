"""The mission sweep on a dask.distributed LocalCluster gives exactly the serial loop's rows."""

import sys

import pytest

from conftest import ROOT

pytest.importorskip("dask.distributed")
sys.path.insert(0, str(ROOT / "examples" / "python"))

import dask_sweep  # noqa: E402
import mission_design  # noqa: E402


def test_dask_sweep_equals_serial_loop():
    from dask.distributed import Client

    cases = mission_design.cases()
    serial = mission_design.serial(cases)
    with dask_sweep.local_cluster(0) as cluster, Client(cluster) as client:
        rows = dask_sweep.sweep(client, cases)
    assert rows == serial
    statuses = {r["status"] for r in rows}
    # The sweep reaches below the least thrust: infeasible rows are answers.
    assert statuses == {"optimal", "infeasible"}
    assert len(rows) == len(cases)


def test_mission_table_runs_without_plotting_libraries(tmp_path, capsys):
    rows = mission_design.serial(mission_design.cases()[:6])
    mission_design.print_table(rows)
    out = capsys.readouterr().out
    assert "debris_mass_kg" in out and "optimal" in out
    mission_design.plot(rows, str(tmp_path / "m.png"))  # draws, or says why not
