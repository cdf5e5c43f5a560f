"""Measured ride: per-run analysis, the model fit and the fit-ride command line.

Records are synthesised by the example's script (``suspension_ctrl/data/make_ride_data.py``)
from cars with known parameters: the machinery's tests from quarter cars on tyres glued
to the road, exactly (:func:`road_response`, itself tested against python-control and
DOP853 in ``test_road.py``), the shipped example from the half car whose axles are those
quarter cars, on disc tyres that can leave the road (the exact hybrid run, tested in
``test_unilateral_contact.py``). The pipeline must give those parameters back. The exact
modes of those cars come from numpy's eigenvalues of the state matrix, written out here.
"""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pytest

from suspension_ctrl.cli import main
from suspension_ctrl.data import example_path, make_ride_data
from suspension_ctrl.engine.response import road_response
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.measurements.ride import CHANNELS, RideRecord, read_ride_csv
from suspension_ctrl.measurements.ride_fit import (
    FIT_ROAD_RTOL,
    _match_modes,
    analyse_run,
    fit_ride,
)
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.envelope import effective_road
from suspension_ctrl.roads.profiles import TrapezoidBump

EXAMPLE = example_path("ride")
FILES = sorted(EXAMPLE.glob("ride_*kmh.csv"))
NAMES = ("body_frequency_hz", "damping_ratio", "wheel_hop_frequency_hz", "mass_ratio")


MK = make_ride_data


def _truth(axle: str) -> np.ndarray:
    p = MK.AXLES[axle]
    return np.array([p["body_frequency"], p["zeta"], p["wheel_hop_frequency"],
                     p["mass_ratio"]])


def _eig_modes(car: QuarterCar) -> list[tuple[float, float]]:
    """(fn [Hz], zeta) of each complex pair of A, slowest first, from numpy directly."""
    ms, mu = car.sprung_mass, car.unsprung_mass
    ks, cs, kt = car.suspension_stiffness, car.suspension_damping, car.tyre_stiffness
    a = np.array([[0, 1, 0, 0], [-ks / ms, -cs / ms, ks / ms, cs / ms], [0, 0, 0, 1],
                  [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu]])
    lam = np.linalg.eigvals(a)
    lam = sorted(lam[lam.imag > 0], key=abs)
    return [(abs(x) / (2 * math.pi), -x.real / abs(x)) for x in lam]


def _record(kmh: float, rng, **kw) -> RideRecord:
    d = MK.record(kmh, rng, **kw)
    return RideRecord(d["time"], {k: d[k] for k in CHANNELS}, d["pulses"], f"{kmh} km/h")


@pytest.fixture(scope="module")
def clean_fit():
    """Noiseless, unfiltered records at four speeds, speeds given exactly, from the
    quarter cars on tyres glued to the road (the fitted model itself)."""
    rng = np.random.default_rng(7)
    kmh = (6, 11, 18, 30)
    runs = [analyse_run(_record(k, rng, noise={}, offsets={}, anti_alias_hz=None,
                                physics="glued"), MK.BUMP, speed=k / 3.6) for k in kmh]
    return runs, fit_ride(runs, MK.BUMP, flights="ignore")


@pytest.fixture(scope="module")
def example_json(tmp_path_factory):
    """The shipped example through the command line, the recorder's filter and the
    tyre's envelope modelled."""
    out = tmp_path_factory.mktemp("fit") / "fit.json"
    before = {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in FILES}
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(["fit-ride", *map(str, FILES), "--bump", "trapezoid:0.45:0.06",
                     "--tyre", MK.TYRE, "--pulses-per-metre", "55", "--acquisition-filter",
                     "50", "--format", "json"])
    assert code == 1  # the rear wheel left the road from 6 km/h: one run to fit it
    out.write_text(buf.getvalue())
    after = {p: hashlib.sha256(p.read_bytes()).hexdigest() for p in FILES}
    assert before == after, "fit-ride changed an input file"
    return json.loads(buf.getvalue())


# --- the model's parameters ------------------------------------------------------------


@pytest.mark.parametrize(("f1", "fh", "zeta", "mr"), [(1.4, 11.0, 0.33, 0.114),
                                                      (1.7, 15.0, 0.3, 0.12),
                                                      (1.0, 9.0, 0.0, 0.05)])
def test_from_frequencies_meets_its_definitions(f1, fh, zeta, mr):
    car = QuarterCar.from_frequencies(body_frequency=f1, wheel_hop_frequency=fh, zeta=zeta,
                                      mass_ratio=mr, sprung_mass=320.0)
    ms, mu = car.sprung_mass, car.unsprung_mass
    ks, cs, kt = car.suspension_stiffness, car.suspension_damping, car.tyre_stiffness
    assert math.sqrt(ks * kt / ((ks + kt) * ms)) / (2 * math.pi) == pytest.approx(f1, rel=1e-13)
    assert math.sqrt((ks + kt) / mu) / (2 * math.pi) == pytest.approx(fh, rel=1e-13)
    assert cs / (2 * math.sqrt(ms * ks)) == pytest.approx(zeta, rel=1e-13, abs=1e-15)
    assert mu / ms == pytest.approx(mr, rel=1e-13)
    assert ks < kt


def test_from_frequencies_refuses_an_impossible_wheel_hop():
    with pytest.raises(ParameterError, match="wheel_hop_frequency.*fh >"):
        QuarterCar.from_frequencies(body_frequency=1.4, wheel_hop_frequency=5.0, zeta=0.3,
                                    mass_ratio=0.1)


def test_match_modes_puts_the_eigenvalues_where_asked():
    f1, fh = _match_modes(1.45, 10.8, 0.33, 0.11)
    car = QuarterCar.from_frequencies(body_frequency=f1, wheel_hop_frequency=fh, zeta=0.33,
                                      mass_ratio=0.11)
    (fb, _), (fw, _) = _eig_modes(car)
    assert fb == pytest.approx(1.45, rel=1e-10)
    assert fw == pytest.approx(10.8, rel=1e-10)


# --- noiseless records: exact recovery ----------------------------------------------------


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_noiseless_history_fit_recovers_the_car(clean_fit, axle):
    _, fit = clean_fit
    got = np.array([fit.axles[axle].values[k] for k in NAMES])
    assert np.max(np.abs(got / _truth(axle) - 1)) <= 1e-5
    # each run's offset against the detected arrival is within one sample
    assert np.max(np.abs(fit.axles[axle].histories.offsets)) <= 1.5e-3


@pytest.mark.parametrize("axle", ["front", "rear"])
def test_noiseless_modal_estimates_are_the_eigenvalues(clean_fit, axle):
    _, fit = clean_fit
    (fb, zb), (fw, zw) = _eig_modes(QuarterCar.from_frequencies(**MK.AXLES[axle]))
    modal = fit.axles[axle].modal
    assert modal["body_frequency_hz"] == pytest.approx(fb, rel=2e-4)
    assert modal["body_damping_ratio"] == pytest.approx(zb, rel=1e-3)
    # the wheel hop's free response is short and shares the window with the body mode
    assert modal["wheel_hop_frequency_hz"] == pytest.approx(fw, rel=0.02)
    assert modal["wheel_hop_damping_ratio"] == pytest.approx(zw, rel=0.06)
    # the spectrum's peak is the damped frequency fn sqrt(1 - zeta^2), within a bin
    assert modal["wheel_hop_spectral_peak_hz"] == pytest.approx(fw * math.sqrt(1 - zw**2),
                                                                rel=0.06)


def test_noiseless_peaks_are_the_exact_peaks_and_not_shifted(clean_fit):
    runs, _ = clean_fit
    for run in runs:
        for axle in ("front", "rear"):
            car = QuarterCar.from_frequencies(**MK.AXLES[axle])
            r = road_response(car, MK.BUMP, run.speed)
            pk = run.axles[axle].peaks
            e_body, e_axle = r.extremes("body_acceleration"), r.extremes("wheel_acceleration")
            # the zero-phase 50 Hz low-pass changes a peak a little (up to 0.6 % on the
            # body at 30 km/h: the filter's overshoot), never shifts its time
            assert pk["peak_body_acceleration"] == pytest.approx(e_body.peak, rel=1e-2)
            assert pk["peak_axle_acceleration"] == pytest.approx(e_axle.peak, rel=0.05)
            assert abs(pk["peak_body_acceleration_time"] - e_body.peak_time) <= 1.5e-3
            # the axle's largest peak may be one of two nearly equal ones: its time is
            # that of an exact extreme within 2 % of the peak, to 3 ms (at 30 km/h the
            # trough ends at the hump's last corner: the low-pass rounds that asymmetric
            # peak and moves its crest by 2 ms; a symmetric one does not move, see
            # test_ride_signals)
            times = [(abs(getattr(e_axle, k)), getattr(e_axle, k + "_time")) for k in
                     ("primary_max", "primary_min", "residual_max", "residual_min")]
            assert min(abs(pk["peak_axle_acceleration_time"] - tt) for val, tt in times
                       if val >= 0.98 * e_axle.peak) <= 3e-3


def test_sdof_fit_recovers_an_sdof():
    """Body from an SDOF (the axle channel, used only to time the passage, from a car).

    The SDOF's acceleration jumps at the hump's corners, so the records hold what an
    integrating sampler gives: each sample the mean over its millisecond (the exact
    velocity's difference), as the fit's model does.
    """
    rng = np.random.default_rng(3)
    sdof = SDOF.from_modal(fn=1.3, zeta=0.28)
    runs = []
    for kmh in (8, 14, 24):
        d = MK.record(kmh, rng, noise={}, offsets={}, anti_alias_hz=None, physics="glued")
        t = d["time"]
        for axle, arrive in (("front", MK.LEAD), ("rear", MK.LEAD + MK.WHEELBASE / (kmh / 3.6))):
            r = road_response(sdof.model().with_state_outputs(), MK.BUMP, kmh / 3.6)
            h = 0.5 / MK.SAMPLE_RATE
            d[f"{axle}_body"] = (r.output("x_dot", t - arrive + h)
                                 - r.output("x_dot", t - arrive - h)) / (2 * h)
        rec = RideRecord(t, {k: d[k] for k in CHANNELS}, d["pulses"], f"{kmh}")
        runs.append(analyse_run(rec, MK.BUMP, speed=kmh / 3.6))
    fit = fit_ride(runs, MK.BUMP, model="sdof", flights="ignore")
    for axle in ("front", "rear"):
        vals = fit.axles[axle].values
        assert vals["body_frequency_hz"] == pytest.approx(1.3, rel=1e-5)
        assert vals["damping_ratio"] == pytest.approx(0.28, rel=1e-5)


# --- the shipped example: noisy records -------------------------------------------------------


def test_example_records_are_what_the_script_writes(tmp_path):
    written = MK.main(tmp_path)
    assert [p.name for p in written] == [p.name for p in FILES]
    for path in written:
        assert path.read_bytes() == (EXAMPLE / path.name).read_bytes(), path.name


def test_example_speeds_from_the_pulses(example_json):
    for run in example_json["runs"]:
        kmh = float(Path(run["file"]).stem.split("_")[1].replace("kmh", ""))
        assert run["speed"] == pytest.approx(kmh / 3.6, rel=1e-3)
        assert run["speed_source"] == "pulses"


def test_example_flights_are_detected_and_left_out(example_json):
    """The records' wheels fly from 8 km/h (front) and 6 km/h (rear): those runs are left
    out with the reason, and the rear, with one run left, is not fitted."""
    flew = {axle: [run[axle]["lift_off"] for run in example_json["runs"]]
            for axle in ("front", "rear")}
    assert flew["front"] == [False, False] + [True] * 6
    assert flew["rear"] == [False] + [True] * 7
    left_out = example_json["fit"]["front"]["excluded_runs"]
    assert [Path(x["file"]).name for x in left_out] == [p.name for p in FILES[2:]]
    assert all("left the road" in x["reason"] for x in left_out)
    assert set(example_json["fit"]) == {"front"}
    assert "one" in example_json["unfitted"]["rear"] or "1 run" in example_json["unfitted"][
        "rear"]


@pytest.mark.parametrize("axle", ["front"])
def test_example_fit_recovers_the_car_within_its_errors(example_json, axle):
    fit = example_json["fit"][axle]
    truth = _truth(axle)
    for name, true in zip(NAMES, truth, strict=True):
        got, se = fit[name], fit[name + "_stderr"]
        assert se > 0
        assert abs(got - true) <= 4 * se, (name, got, se, true)
        assert abs(got / true - 1) <= 2e-3, (name, got, true)
    # stated tolerances of the other passes and of the modal estimates
    passes = {p["method"].split(",")[0].split(" (")[0]: p for p in fit["passes"]}
    peaks = passes["peaks"]
    # two runs on the road: four peaks, so the four-parameter peak pass is skipped
    assert len(fit["time_offsets"]) == 2 and "skipped" in peaks["method"]
    (fb, zb), _ = _eig_modes(QuarterCar.from_frequencies(**MK.AXLES[axle]))
    assert abs(fit["modal"]["body_frequency_hz"] - fb) <= 4 * fit["modal"][
        "body_frequency_hz_stderr"] + 1e-3 * fb
    assert abs(fit["modal"]["body_damping_ratio"] / zb - 1) <= 0.01


def test_example_json_has_the_contract_keys(example_json):
    assert set(example_json) >= {"runs", "fit"}
    assert len(example_json["runs"]) == len(FILES)
    for run in example_json["runs"]:
        assert {"file", "speed", "front", "rear"} <= set(run)
        for axle in ("front", "rear"):
            assert {"peak_body_acceleration", "peak_axle_acceleration", "arrival_time",
                    "body_frequency_hz", "wheel_hop_frequency_hz"} <= set(run[axle])
    assert {"body_frequency_hz", "damping_ratio", "wheel_hop_frequency_hz",
            "excluded_runs"} <= set(example_json["fit"]["front"])
    assert set(example_json["unfitted"]) == {"rear"}


def test_example_without_the_recorder_filter_is_close(tmp_path):
    """Not modelling the recorder's causal filter biases the fit, by a stated amount."""
    road = effective_road(MK.BUMP, MK.TYRE, rtol=FIT_ROAD_RTOL).profile
    runs = [analyse_run(read_ride_csv(p), road, pulses_per_metre=55) for p in FILES[:2]]
    fit = fit_ride(runs, road)
    for axle in ("front",):
        got = np.array([fit.axles[axle].values[k] for k in NAMES])
        err = np.abs(got / _truth(axle) - 1)
        assert err[0] <= 1e-3 and err[1] <= 3e-3
        assert err[2] <= 1e-2 and err[3] <= 1e-2


def test_acceleration_in_g_gives_the_same_peaks(tmp_path):
    rec = read_ride_csv(FILES[3])
    rec.to_csv(tmp_path / "g.csv", unit="g")
    text = (tmp_path / "g.csv").read_text().splitlines()[0]
    assert "[g]" in text
    a = analyse_run(rec, MK.BUMP, pulses_per_metre=55)
    b = analyse_run(read_ride_csv(tmp_path / "g.csv"), MK.BUMP, pulses_per_metre=55)
    for axle in ("front", "rear"):
        assert b.axles[axle].peaks["peak_body_acceleration"] == pytest.approx(
            a.axles[axle].peaks["peak_body_acceleration"], rel=1e-4)


# --- the command line: errors --------------------------------------------------------------


def _err(capsys, argv):
    code = main(argv)
    out = capsys.readouterr()
    assert code == 2
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("suspension-ctrl: error: "), out.err
    return lines[0]


@pytest.mark.parametrize(("extra", "needle"), [
    (["--bump", "hump:1:2", "--speed", "3"], "--bump"),
    (["--bump", "trapezoid:0.45", "--speed", "3"], "--bump"),
    (["--bump", "trapezoid:0.45:-0.06", "--speed", "3"], "height"),
    (["--bump", "trapezoid:0.45:0.06:0.5", "--speed", "3"], "top"),
    (["--bump", "trapezoid:0.45:0.06"], "--pulses-per-metre"),
    (["--bump", "trapezoid:0.45:0.06", "--speed", "3", "--pulses-per-metre", "55"],
     "not both"),
    (["--bump", "trapezoid:0.45:0.06", "--speed", "3,4,5"], "one per record"),
    (["--bump", "trapezoid:0.45:0.06", "--speed", "-3"], "--speed"),
    (["--bump", "trapezoid:0.45:0.06", "--pulses-per-metre", "0"], "--pulses-per-metre"),
    (["--bump", "trapezoid:0.45:0.06", "--speed", "3", "--cutoff", "600"], "cutoff"),
    (["--bump", "trapezoid:0.45:0.06", "--speed", "3", "--columns", "wheel=x"], "columns"),
])
def test_cli_errors_are_one_line(capsys, extra, needle):
    line = _err(capsys, ["fit-ride", str(FILES[0]), str(FILES[1]), *extra])
    assert needle in line


def test_cli_needs_two_runs(capsys):
    line = _err(capsys, ["fit-ride", str(FILES[0]), "--bump", "trapezoid:0.45:0.06",
                         "--pulses-per-metre", "55"])
    assert "two" in line


def test_cli_missing_file_and_no_pulses(capsys, tmp_path):
    line = _err(capsys, ["fit-ride", str(tmp_path / "nope.csv"), str(FILES[0]), "--bump",
                         "trapezoid:0.45:0.06", "--speed", "3"])
    assert "nope.csv" in line
    rec = read_ride_csv(FILES[0])
    bare = RideRecord(rec.time, rec.channels, None, "bare")
    bare.to_csv(tmp_path / "bare.csv")
    line = _err(capsys, ["fit-ride", str(tmp_path / "bare.csv"), str(FILES[1]), "--bump",
                         "trapezoid:0.45:0.06", "--pulses-per-metre", "55"])
    assert "pulses" in line


def test_cli_csv_has_a_row_per_run_and_axle(capsys):
    code = main(["fit-ride", str(FILES[0]), str(FILES[1]), "--bump", "trapezoid:0.45:0.06",
                 "--tyre", MK.TYRE, "--speed", f"{4 / 3.6},{6 / 3.6}", "--format", "csv"])
    out = capsys.readouterr().out.strip().splitlines()
    assert code == 1  # the rear flew at 6 km/h
    assert out[0].startswith("file,speed,axle,peak_body_acceleration")
    assert len(out) == 1 + 4


def test_trapezoid_bump_is_the_reference_hump():
    b = TrapezoidBump(0.45, 0.06)
    s, y = b.knots()
    assert np.allclose(s, [0, 0.15, 0.30, 0.45]) and np.allclose(y, [0, 0.06, 0.06, 0])


def test_cli_table_ends_with_the_fit_per_axle(capsys):
    code = main(["fit-ride", str(FILES[0]), str(FILES[1]), "--bump", "trapezoid:0.45:0.06",
                 "--tyre", MK.TYRE, "--pulses-per-metre", "55", "--format", "table"])
    out = capsys.readouterr().out.strip().split("\n\n")
    assert code == 1 and len(out) == 2
    fit = out[1].splitlines()
    assert fit[0].split()[:3] == ["axle", "model", "body_frequency_hz"]
    assert fit[1].split()[0] == "front"
    assert fit[2].startswith("rear: not fitted: ") and "left the road" in fit[2]
    # the table's damping ratio is the fit's (two runs: within 1 % of the truth)
    assert float(fit[1].split()[4]) == pytest.approx(0.33, rel=0.01)


def _strip_units(src: Path, dst: Path, factor: float = 1.0) -> Path:
    """``src`` with a header of bare names and accelerations multiplied by ``factor``."""
    rec = read_ride_csv(src)
    lines = ["time," + ",".join(CHANNELS) + ",pulses"]
    for i in range(rec.time.size):
        vals = ",".join(f"{rec.channels[c][i] * factor:.6g}" for c in CHANNELS)
        lines.append(f"{rec.time[i]:.3f},{vals},{int(rec.pulses[i])}")
    dst.write_text("\n".join(lines) + "\n")
    return dst


def test_cli_refuses_records_in_g_read_as_m_per_s2(capsys, tmp_path):
    """A unit forgotten: the peaks are 9.8 times off, no car fits; one line, quickly."""
    files = [_strip_units(p, tmp_path / p.name, 1 / 9.80665) for p in (FILES[0], FILES[1])]
    line = _err(capsys, ["fit-ride", *map(str, files), "--bump", "trapezoid:0.45:0.06",
                         "--tyre", MK.TYRE, "--pulses-per-metre", "55"])
    assert "--unit g" in line
    code = main(["fit-ride", *map(str, files), "--bump", "trapezoid:0.45:0.06", "--tyre",
                 MK.TYRE, "--pulses-per-metre", "55", "--unit", "g", "--format", "csv"])
    assert code == 1  # fitted, but for the rear axle, whose wheel flew at 6 km/h
    capsys.readouterr()


def test_cli_refuses_one_speed_twice_and_a_filter_past_nyquist(capsys):
    line = _err(capsys, ["fit-ride", str(FILES[0]), str(FILES[0]), "--bump",
                         "trapezoid:0.45:0.06", "--pulses-per-metre", "55"])
    assert "two or more speeds" in line
    line = _err(capsys, ["fit-ride", str(FILES[0]), str(FILES[1]), "--bump",
                         "trapezoid:0.45:0.06", "--pulses-per-metre", "55",
                         "--acquisition-filter", "600"])
    assert "--acquisition-filter" in line and "500" in line


def test_two_runs_skip_the_all_parameter_peak_pass(clean_fit):
    """Two runs give four peaks: the four-parameter peak pass would fit them exactly."""
    runs, _ = clean_fit
    fit = fit_ride(runs[2:], MK.BUMP, flights="ignore")
    for axle in ("front", "rear"):
        assert fit.axles[axle].peaks.method.startswith("peaks (skipped")
        got = np.array([fit.axles[axle].values[k] for k in NAMES])
        assert np.max(np.abs(got / _truth(axle) - 1)) <= 1e-4
