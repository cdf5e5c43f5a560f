"""One executor for every sweep: serial, processes and a Dask cluster give the same rows.

Every comparison is bit for bit (``np.array_equal`` on the floats, equality of the
printed text), against the serial run and against the engine called on all points at
once. Tasks are made small (``TASK_SECONDS`` lowered) so that each sweep is cut into
several chunks.
"""

import io
import json
import sys
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from suspension_ctrl import sweep
from suspension_ctrl.analysis.spectra import sdof_spectrum_sweep, shock_spectrum
from suspension_ctrl.cli import main
from suspension_ctrl.engine import closed_form
from suspension_ctrl.engine.response import peaks_dataset, peaks_over_speed
from suspension_ctrl.engine.stepping import rk4_thesis
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.roads.profiles import TrapezoidBump

RATIO = np.geomspace(0.1, 100.0, 37)
ZETA = np.array([0.0, 0.1, 0.7, 1.0, 2.0])


@pytest.fixture
def small_tasks(monkeypatch):
    """Tasks of a few points, so that every sweep here is cut into several chunks."""
    monkeypatch.setattr(sweep, "TASK_SECONDS", 4e-5)


def _spectrum_columns(executor):
    points, res = sdof_spectrum_sweep(RATIO, ZETA, executor=executor, progress=False)
    return points, res


def test_chunks_are_small_enough_to_split_the_sweep(small_tasks):
    assert sweep.chunk_size(5e-6) == 8
    assert RATIO.size * ZETA.size > 10 * sweep.chunk_size(5e-6)


def test_serial_chunks_equal_the_engine_on_all_points_at_once(small_tasks):
    points, res = _spectrum_columns(None)
    whole = closed_form.normalised_peaks(points["ratio"], points["zeta"],
                                         ("acceleration", "displacement",
                                          "relative_displacement", "relative_velocity"))
    assert res.ok.all()
    for q, e in whole.items():
        for part in ("peak", "primary", "residual", "peak_time", "primary_time",
                     "residual_time"):
            assert np.array_equal(res.columns[f"{part}_{q}"], getattr(e, part), equal_nan=True)


def test_processes_and_threads_equal_the_serial_run(small_tasks):
    _, serial = _spectrum_columns(None)
    _, procs = _spectrum_columns(2)
    with ThreadPoolExecutor(2) as pool:
        _, threads = _spectrum_columns(pool)
    for other in (procs, threads):
        assert other.columns.keys() == serial.columns.keys()
        for k, col in serial.columns.items():
            assert np.array_equal(other.columns[k], col, equal_nan=True), k


def test_dataset_api_takes_an_executor(small_tasks):
    a = shock_spectrum(RATIO[:9], ZETA[:3]).dataset
    b = shock_spectrum(RATIO[:9], ZETA[:3], executor=2).dataset
    assert a.identical(b)


def test_peaks_over_speed_in_chunks_on_processes(small_tasks):
    car = QuarterCar(sprung_mass=300.0, unsprung_mass=40.0, suspension_stiffness=2.0e4,
                     suspension_damping=1.5e3, tyre_stiffness=2.0e5)
    bump = TrapezoidBump(height=0.06, length=0.45)
    speeds = np.linspace(1.0, 9.0, 7)
    serial = peaks_dataset(car, bump, speeds, progress=False)
    procs = peaks_dataset(car, bump, speeds, executor=2, progress=False)
    assert serial.identical(procs)
    # against the engine, one speed at a time (independent of the chunking)
    for i, s in enumerate(speeds):
        one = peaks_over_speed(car, bump, [s], ["body_acceleration"])["body_acceleration"]
        assert serial["peak_body_acceleration"].values[i] == pytest.approx(
            float(one.peak[0]), rel=1e-12)


def _fails_below_one(ratio):
    if np.any(ratio < 1.0):
        raise SimulationError(f"ratio {float(ratio.min()):g} is below 1")
    return {"double": 2.0 * ratio, "count": np.arange(ratio.size)}


def test_a_failing_point_is_reported_and_the_sweep_goes_on(small_tasks):
    ratio = np.array([3.0, 0.5, 2.0, 4.0, 0.25, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0])
    res = sweep.run(_fails_below_one, {"ratio": ratio}, seconds_per_point=1e-5)
    assert res.ok.tolist() == [r >= 1.0 for r in ratio]
    assert res.status.tolist() == ["ok" if r >= 1.0 else "failed" for r in ratio]
    assert res.messages == {1: "ratio 0.5 is below 1", 4: "ratio 0.25 is below 1"}
    assert np.array_equal(res.columns["double"], np.where(ratio >= 1, 2 * ratio, np.nan),
                          equal_nan=True)
    assert res.columns["count"][1] == -1 and res.columns["count"][4] == -1


def test_every_point_failing_still_gives_the_named_columns():
    res = sweep.run(_fails_below_one, {"ratio": np.array([0.1, 0.2])}, seconds_per_point=1e-5,
                    names=["double"])
    assert not res.ok.any() and np.isnan(res.columns["double"]).all()


def test_other_errors_are_not_swallowed():
    def broken(ratio):
        raise ParameterError("`ratio`: broken")

    with pytest.raises(ParameterError, match="broken"):
        sweep.run(broken, {"ratio": np.ones(3)}, seconds_per_point=1e-3)


def test_bad_arguments():
    with pytest.raises(ParameterError, match="`workers`"):
        sweep.run(_fails_below_one, {"ratio": np.ones(2)}, seconds_per_point=1e-3, executor=0)
    with pytest.raises(ParameterError, match="`executor`"):
        sweep.run(_fails_below_one, {"ratio": np.ones(2)}, seconds_per_point=1e-3,
                  executor="four")
    with pytest.raises(ParameterError, match="`points`"):
        sweep.run(_fails_below_one, {"ratio": np.ones(2), "b": np.ones(3)},
                  seconds_per_point=1e-3)
    with pytest.raises(ParameterError, match="`seconds_per_point`"):
        sweep.chunk_size(0.0)


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_progress_bar_is_silent_when_not_a_terminal():
    pipe, tty = io.StringIO(), _Terminal()
    for stream in (pipe, tty):
        bar = sweep._progress_bar(10, "test", None, stream=stream, delay=0.0)
        if bar is not None:
            bar.update(10)
            bar.close()
    assert pipe.getvalue() == ""
    assert "10/10" in tty.getvalue()
    assert sweep._progress_bar(10, "test", False, stream=tty, delay=0.0) is None


def test_cli_rows_identical_on_processes(capsys, small_tasks):
    args = ["spectrum", "--ratio", "0.1:100:23", "--zeta", "0,0.3,1", "--format", "json"]
    assert main(args) == 0
    serial = capsys.readouterr().out
    assert main([*args, "--workers", "2"]) == 0
    assert capsys.readouterr().out == serial
    rows = json.loads(serial)
    assert len(rows) == 69 and all(r["status"] == "ok" and "message" not in r for r in rows)


def test_cli_failed_point_is_a_row_and_exit_1(capsys, small_tasks):
    # RK4 with step tp/10 is unstable below r of about 0.22: that point fails, the rest
    # are solved and printed
    code = main(["spectrum", "--ratio", "0.1,1,3", "--zeta", "0.3", "--method", "rk4-thesis",
                 "--format", "json"])
    out = capsys.readouterr()
    assert code == 1 and out.err == ""
    rows = json.loads(out.out)
    assert [r["status"] for r in rows] == ["failed", "ok", "ok"]
    assert "unstable" in rows[0]["message"] and rows[0]["peak_acceleration"] is None
    assert "message" not in rows[1]
    expected = rk4_thesis(1.0, 0.3).sampled_peaks()["acceleration"]
    assert rows[1]["peak_acceleration"] == expected


def test_cli_bad_parallel_options(capsys, monkeypatch):
    for args, needle in (
        (["--workers", "0"], "`--workers`: must be an integer >= 1, got '0'"),
        (["--workers", "two"], "`--workers`"),
        (["--workers", "2", "--scheduler", "tcp://127.0.0.1:8786"], "not both"),
        (["--scheduler", "not an address"], "tcp://HOST:PORT"),
    ):
        code = main(["spectrum", "--ratio", "1", "--zeta", "0.3", *args])
        err = capsys.readouterr().err
        assert code == 2 and err.startswith("suspension-ctrl: error: ") and needle in err
        assert err.count("\n") == 1
    monkeypatch.setitem(sys.modules, "distributed", None)
    code = main(["spectrum", "--ratio", "1", "--zeta", "0.3", "--scheduler",
                 "tcp://127.0.0.1:8786"])
    err = capsys.readouterr().err
    assert code == 2 and "pip install 'suspension_ctrl[distributed]'" in err
    assert err.count("\n") == 1


def test_limit_curve_on_processes_equals_serial():
    from suspension_ctrl.analysis.limit import limit_curve

    # the processes solve first, so the serial run cannot reuse their cached solutions
    par = limit_curve([1.0, 2.0], [0.35, 0.7], tol=1e-3, executor=2, progress=False)
    ser = limit_curve([1.0, 2.0], [0.35, 0.7], tol=1e-3, progress=False)
    assert par.identical(ser)
    assert np.all(par["lower_bound"] <= par["upper_bound"])


def test_bistate_spectrum_on_processes_equals_serial(small_tasks):
    from suspension_ctrl.hybrid import bistate_spectrum

    args = (np.geomspace(0.2, 20.0, 9), [0.2, 0.6], [0.0, 0.5])
    ser = bistate_spectrum(*args, damper="jounce-rebound", progress=False).dataset
    par = bistate_spectrum(*args, damper="jounce-rebound", executor=2, progress=False).dataset
    assert ser.identical(par)
    # alpha = 1 is the linear damper: the closed form, independent of the hybrid layer
    lin = bistate_spectrum(args[0], [0.3], [1.0], damper="switched", executor=2,
                           progress=False)["peak_acceleration"].values.ravel()
    ref = closed_form.normalised_peaks(args[0], 0.3, ("acceleration",))["acceleration"].peak
    assert np.allclose(lin, ref, rtol=1e-10, atol=0)


def test_quarter_car_point_without_damping_after_the_bump_fails_alone(capsys):
    # switched to zero damping after the bump: two undamped modes whose sum never
    # repeats, so that point's exact peak search has no end; the damped point is solved
    from suspension_ctrl.hybrid import bistate_spectrum

    spec = bistate_spectrum([1.0], [0.0, 0.3], [1.0], damper="switched", model="quarter-car",
                            progress=False).dataset
    assert spec["status"].values.ravel().tolist() == ["failed", "ok"]
    assert "add damping" in spec["message"].values.ravel()[0]
    assert np.isnan(spec["peak_acceleration"].values[0, 0, 0])
    assert spec["switches_on_bump"].values[0, 0, 0] == -1
    code = main(["spectrum", "--model", "quarter-car", "--damper", "switched", "--zeta",
                 "0,0.3", "--alpha", "1", "--ratio", "1", "--format", "csv"])
    out = capsys.readouterr().out.splitlines()
    assert code == 1 and out[0].endswith(",status,message")
    assert out[1].split(",")[-2:][0] == "failed" and out[2].endswith(",ok,")


def test_quarter_car_spectrum_on_processes_equals_serial(small_tasks):
    from suspension_ctrl.analysis.quarter_car import quarter_car_spectrum

    args = (np.geomspace(0.3, 100.0, 21), [0.0, 0.2, 0.4])
    ser = quarter_car_spectrum(*args, progress=False)
    par = quarter_car_spectrum(*args, executor=2, progress=False)
    assert ser.dataset.identical(par.dataset)
    assert ser.rows().to_json() == par.rows().to_json()
