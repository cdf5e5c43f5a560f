"""Sweeps on a Dask cluster (a ``LocalCluster`` of two worker processes) equal the serial run.

Needs the ``distributed`` extra, which ``make test`` installs.
"""

import json
import time

import numpy as np
import pytest

from suspension_ctrl import sweep
from suspension_ctrl.analysis.spectra import sdof_spectrum_sweep
from suspension_ctrl.cli import main

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as lc:
        yield lc


@pytest.fixture
def small_tasks(monkeypatch):
    monkeypatch.setattr(sweep, "TASK_SECONDS", 4e-5)


def test_cluster_sweep_equals_serial_bit_for_bit(cluster, small_tasks):
    ratio, zeta = np.geomspace(0.1, 100.0, 31), [0.0, 0.3, 1.0, 1.5]
    _, serial = sdof_spectrum_sweep(ratio, zeta, progress=False)
    with distributed.Client(cluster) as client:
        _, dask = sdof_spectrum_sweep(ratio, zeta, executor=client, progress=False)
    assert serial.columns.keys() == dask.columns.keys()
    for k, col in serial.columns.items():
        assert np.array_equal(dask.columns[k], col, equal_nan=True), k


def test_cli_scheduler_prints_the_serial_rows(capsys, cluster, small_tasks):
    args = ["spectrum", "--ratio", "0.2:50:17", "--zeta", "0.1,0.9", "--format", "json"]
    assert main(args) == 0
    serial = capsys.readouterr().out
    assert main([*args, "--scheduler", cluster.scheduler_address]) == 0
    out = capsys.readouterr()
    assert out.out == serial and out.err == ""
    assert len(json.loads(serial)) == 34


def test_cli_failed_point_on_the_cluster(capsys, cluster, small_tasks):
    args = ["spectrum", "--ratio", "0.1,0.15,1,3", "--zeta", "0.3", "--method", "rk4-thesis",
            "--format", "json"]
    assert main(args) == 1
    serial = capsys.readouterr().out
    assert main([*args, "--scheduler", cluster.scheduler_address]) == 1
    assert capsys.readouterr().out == serial
    assert [r["status"] for r in json.loads(serial)] == ["failed", "failed", "ok", "ok"]


def test_scheduler_that_does_not_answer(capsys):
    # a port nothing listens on: refused at once, retried until the timeout
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    start = time.perf_counter()
    code = main(["spectrum", "--ratio", "1", "--zeta", "0.3", "--scheduler", address])
    elapsed = time.perf_counter() - start
    err = capsys.readouterr().err
    assert code == 2 and elapsed < 10.0
    assert err.startswith("suspension-ctrl: error: `--scheduler`: ") and address in err
    assert err.count("\n") == 1


def test_peaks_over_speed_of_a_model_on_the_cluster(cluster, small_tasks):
    from suspension_ctrl.engine.response import peaks_dataset
    from suspension_ctrl.models.half_car import Axle, HalfCar
    from suspension_ctrl.roads.profiles import TrapezoidBump

    car = HalfCar(sprung_mass=1200.0, pitch_inertia=1800.0,
                  front=Axle(1.1, 45.0, 2.4e4, 2.2e3, 2.0e5),
                  rear=Axle(1.5, 40.0, 2.8e4, 2.0e3, 2.0e5))
    bump, speeds = TrapezoidBump(height=0.06, length=0.45), np.linspace(1.5, 8.0, 5)
    serial = peaks_dataset(car, bump, speeds, progress=False)
    with distributed.Client(cluster) as client:
        dask = peaks_dataset(car, bump, speeds, executor=client, progress=False)
    assert serial.identical(dask)
