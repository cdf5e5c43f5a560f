"""Ride records: reading, speed, filtering, the passage, peaks and modal estimates.

Every expected value comes from an analytic signal written here, never from the code
under test.
"""

import hashlib
import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.signal import butter, sosfilt

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.measurements import ride
from suspension_ctrl.measurements.ride import (
    CHANNELS,
    G,
    RideRecord,
    detect_passage,
    extract_peaks,
    fit_damped_sinusoid,
    lowpass,
    parse_columns,
    peak_spacing,
    read_ride_csv,
    spectral_peak,
    speed_from_pulses,
)

FS = 1000.0
TWO_PI = 2 * math.pi


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def damped_cosine(t, fn, zeta, amplitude=1.0, phase=0.0, offset=0.0, t0=0.0):
    """``offset + A exp(-sigma tau) cos(wd tau + phase)``, ``tau = t - t0``."""
    wn = TWO_PI * fn
    sigma, wd = zeta * wn, wn * math.sqrt(1 - zeta**2)
    tau = t - t0
    return offset + amplitude * np.exp(-sigma * tau) * np.cos(wd * tau + phase)


def square_pulses(t, speed, ppm, phase, low=0.0, high=5.0):
    """A 50 % duty pulse train: high during the first half of each 1/ppm metre."""
    cycles = ppm * speed * t + phase
    return np.where(cycles % 1.0 < 0.5, high, low)


def sample_record(n=400, pulses=True):
    t = np.arange(n) / FS
    chans = {
        "front_body": 1.5 * np.sin(TWO_PI * 1.3 * t),
        "front_axle": 12.0 * np.cos(TWO_PI * 11.0 * t) * np.exp(-2 * t),
        "rear_body": -0.7 * np.sin(TWO_PI * 1.7 * t + 0.4),
        "rear_axle": 9.0 * np.sin(TWO_PI * 13.0 * t),
    }
    return RideRecord(t, chans, square_pulses(t, 3.0, 55.0, 0.2) if pulses else None, "s.csv")


# --- the record ----------------------------------------------------------------------


def test_record_properties_and_accessors():
    rec = sample_record()
    assert rec.sample_rate == pytest.approx(FS, rel=1e-12)
    assert rec.axles == ("front", "rear")
    t = rec.time
    assert np.array_equal(rec.body("front"), 1.5 * np.sin(TWO_PI * 1.3 * t))
    assert np.array_equal(rec.axle("rear"), 9.0 * np.sin(TWO_PI * 13.0 * t))
    front_only = RideRecord(t, {k: rec.channels[k] for k in ("front_body", "front_axle",
                                                             "rear_body")}, None, "f.csv")
    assert front_only.axles == ("front",)  # rear has its body channel only
    with pytest.raises(ParameterError, match="no 'rear_axle' channel"):
        front_only.axle("rear")
    with pytest.raises(ParameterError, match="`axle`: must be 'front' or 'rear'"):
        rec.body("middle")
    with pytest.raises(ParameterError, match="no pulses channel"):
        front_only.speed(55.0)
    with pytest.raises(ParameterError, match="unknown channel 'roof'"):
        RideRecord(t, {"roof": t}, None)


def test_non_uniform_step_names_the_record():
    t = np.arange(300) / FS
    t[150:] += 0.0005  # one step of 1.5 ms
    rec = RideRecord(t, {"front_body": np.zeros(300), "front_axle": np.zeros(300)}, None,
                     "gap.csv")
    with pytest.raises(ParameterError, match=r"gap.csv: the time step is not uniform: 1.5 ms"):
        _ = rec.sample_rate


def test_filtered_record_low_passes_the_accelerations_only():
    rec = sample_record()
    filt = rec.filtered(40.0)
    for name in CHANNELS:
        assert np.allclose(filt.channels[name], lowpass(rec.channels[name], FS, 40.0),
                           rtol=0, atol=1e-12)
    assert np.array_equal(filt.pulses, rec.pulses)
    assert np.array_equal(filt.time, rec.time)
    # the 13 Hz rear axle passes (|H|^2 = 1 / (1 + r^8), r = tan(13 pi/fs) / tan(40 pi/fs))
    r = math.tan(13 * math.pi / FS) / math.tan(40 * math.pi / FS)
    mid = slice(150, 250)
    assert np.allclose(filt.channels["rear_axle"][mid],
                       rec.channels["rear_axle"][mid] / (1 + r**8), atol=1e-6)


def test_plot_labels_and_import_does_not_load_matplotlib():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rec = sample_record()
    ax = rec.plot()
    assert [ln.get_label() for ln in ax.get_lines()] == [c.replace("_", " ") for c in CHANNELS]
    assert ax.get_xlabel() == "time [s]" and "m/s^2" in ax.get_ylabel()
    ax2 = rec.plot(axle="rear")
    assert [ln.get_label() for ln in ax2.get_lines()] == ["rear body", "rear axle"]
    plt.close("all")
    code = "import sys, suspension_ctrl.measurements.ride; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


# --- files -------------------------------------------------------------------------


def test_round_trip_in_si_and_in_g(tmp_path):
    rec = sample_record()
    path = rec.to_csv(tmp_path / "r.csv")
    assert path.read_text().splitlines()[0] == (
        "time [s],front_body [m/s^2],front_axle [m/s^2],rear_body [m/s^2],rear_axle [m/s^2],"
        "pulses")
    back = read_ride_csv(path)
    assert back.source == "r.csv"
    assert np.allclose(back.time, rec.time, rtol=0, atol=1e-12)
    for name in CHANNELS:
        assert np.allclose(back.channels[name], rec.channels[name], rtol=1e-8, atol=1e-12)
    assert np.array_equal(back.pulses, rec.pulses)

    path_g = rec.to_csv(tmp_path / "g.csv", unit="g")
    lines = path_g.read_text().splitlines()
    assert lines[0].split(",")[1] == "front_body [g]"
    cell = float(lines[11].split(",")[2])  # front_axle at sample 10
    assert cell == pytest.approx(12.0 * math.cos(TWO_PI * 11.0 * 0.01) * math.exp(-0.02) / 9.80665,
                                 rel=1e-8)
    back_g = read_ride_csv(path_g)
    for name in CHANNELS:
        assert np.allclose(back_g.channels[name], rec.channels[name], rtol=1e-8, atol=1e-12)


def _body(n=150, cols=5):
    rows = []
    for i in range(n):
        vals = [f"{i}"] + [f"{(k + 1) * math.sin(0.05 * i + k)}" for k in range(cols - 1)]
        rows.append(",".join(vals))
    return "\n".join(rows) + "\n"


def test_header_units_letter_case_and_bom(tmp_path):
    body = _body(cols=3)  # time in ms, a front pair only
    path = tmp_path / "h.csv"
    path.write_bytes("\ufeffTime [ms],FRONT_BODY [g],front_axle (m/s2)\n".encode() + body.encode())
    rec = read_ride_csv(path)
    assert rec.axles == ("front",)
    assert rec.sample_rate == pytest.approx(1000.0)
    assert rec.time[20] == pytest.approx(0.020)
    assert rec.body("front")[20] == pytest.approx(9.80665 * math.sin(1.0))
    assert rec.axle("front")[20] == pytest.approx(2 * math.sin(1.0 + 1))
    assert rec.pulses is None and G == 9.80665


def test_unit_argument_and_renamed_columns(tmp_path):
    path = tmp_path / "u.csv"
    path.write_text("t,fb,fa,rear_body,rear_axle,p\n" + _body(cols=6))
    columns = parse_columns("time=t, front_body=fb,front_axle=fa,pulses=p")
    assert columns == {"time": "t", "front_body": "fb", "front_axle": "fa", "pulses": "p"}
    rec = read_ride_csv(path, columns=columns, unit="g")
    assert rec.axles == ("front", "rear")
    assert rec.body("front")[40] == pytest.approx(9.80665 * math.sin(2.0))
    assert rec.axle("rear")[40] == pytest.approx(9.80665 * 4 * math.sin(2.0 + 3))
    assert rec.pulses[40] == pytest.approx(5 * math.sin(2.0 + 4))
    assert rec.time[1] == 1.0  # seconds by default: one-second steps are fine
    # only the renamed names change: without `columns` the front pair is not found
    rear = read_ride_csv(path, columns={"time": "t"})
    assert rear.axles == ("rear",) and rear.pulses is None


def test_parse_columns_errors():
    for text, msg in (("time", "name=column"), ("speed=v", "unknown name 'speed'"),
                      ("time=", "empty column name"), ("time=a,time=b", "given twice")):
        with pytest.raises(ParameterError, match=msg):
            parse_columns(text)


def _rows(n=150, *, bad=None, t=lambda i: f"{i * 0.001:.3f}"):
    """Rows ``time, front_body, front_axle``; ``bad = (row, column index, text)``."""
    out = []
    for i in range(n):
        cells = [t(i), f"{math.sin(0.1 * i)}", f"{math.cos(0.1 * i)}"]
        if bad and bad[0] == i:
            cells[bad[1]] = bad[2]
        out.append(",".join(cells))
    return "\n".join(out) + "\n"


HEAD = "time,front_body,front_axle\n"
BAD_FILES = {
    "empty": ("", "empty"),
    "missing column": ("front_body,front_axle\n" + "1,2\n" * 150,
                       "missing column 'time'.*header has front_body, front_axle"),
    "half an axle pair": ("time,front_body,front_axle,rear_body\n" + "".join(
        f"{i * 0.001},1,2,3\n" for i in range(150)),
        "missing column 'rear_axle'.*rear axle has 'rear_body'"),
    "no axle pair": ("time,pulses\n" + "".join(f"{i * 0.001},1\n" for i in range(150)),
                     "no axle pair"),
    "not a number": (HEAD + _rows(bad=(7, 2, "abc")), "line 9, column 'front_axle': not a "
                                                      "number: 'abc'"),
    "empty cell": (HEAD + _rows(bad=(12, 1, "")), "line 14, column 'front_body': missing value"),
    "NaN": (HEAD + _rows(bad=(30, 2, "NaN")), "line 32, column 'front_axle': missing value"),
    "infinite": (HEAD + _rows(bad=(30, 2, "inf")), "line 32.*not a finite number"),
    "time not increasing": (HEAD + _rows(t=lambda i: f"{(i if i != 40 else 10) * 0.001}"),
                            "time does not increase at line 42"),
    "non-uniform step": (HEAD + _rows(t=lambda i: f"{(i if i < 60 else i + 0.5) * 0.001}"),
                         "time step is not uniform: 1.5 ms at line 62"),
    "too few rows": (HEAD + _rows(n=60), "60 data rows; a ride record needs at least 100"),
    "bad header unit": ("time,front_body [km/h],front_axle\n" + _rows(),
                        "unit 'km/h' of column 'front_body' is not accepted"),
    "bad time unit": ("time [min],front_body,front_axle\n" + _rows(),
                      "unit 'min' of column 'time' is not accepted"),
    "column twice": ("time,front_body,front_body,front_axle\n" + "".join(
        f"{i * 0.001},1,2,3\n" for i in range(150)), "'front_body' is in the header 2 times"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_malformed_files_give_one_clear_error_and_stay_untouched(tmp_path, case):
    text, message = BAD_FILES[case]
    path = tmp_path / "bad.csv"
    path.write_text(text)
    before = _digest(path)
    with pytest.raises(ParameterError, match=message) as info:
        read_ride_csv(path)
    msg = str(info.value)
    assert "\n" not in msg
    assert msg.startswith("bad.csv") or msg.startswith("`path`")
    assert _digest(path) == before


def test_unreadable_paths_and_bad_arguments(tmp_path):
    with pytest.raises(ParameterError, match="`path`: no such file"):
        read_ride_csv(tmp_path / "none.csv")
    with pytest.raises(ParameterError, match="`path`: is a directory"):
        read_ride_csv(tmp_path)
    binary = tmp_path / "bin.csv"
    binary.write_bytes(b"\xff\xfe\x00\x01" * 200)
    with pytest.raises(ParameterError, match="bin.csv: not a text"):
        read_ride_csv(binary)
    nul = tmp_path / "nul.csv"
    nul.write_bytes(b"time,front_body,front_axle\n" + b"0,\x00,1\n" * 150)
    with pytest.raises(ParameterError, match="nul.csv: not a text"):
        read_ride_csv(nul)
    good = tmp_path / "good.csv"
    good.write_text("time,front_body [m/s^2],front_axle\n" + _rows())
    before = _digest(good)
    with pytest.raises(ParameterError, match="`unit`: must be 'm/s\\^2' or 'g', got 'mps'"):
        read_ride_csv(good, unit="mps")
    with pytest.raises(ParameterError, match="'front_body' is in 'm/s\\^2' by its header, "
                                             "but unit='g' was given"):
        read_ride_csv(good, unit="g")
    assert read_ride_csv(good, unit="m/s^2").axles == ("front",)  # agreeing is fine
    with pytest.raises(ParameterError, match="missing column 'fb' \\(front_body, given in "
                                             "`columns`\\)"):
        read_ride_csv(good, columns={"front_body": "fb"})
    with pytest.raises(ParameterError, match="`columns`: unknown name 'roof'"):
        read_ride_csv(good, columns={"roof": "x"})
    with pytest.raises(ParameterError, match="read as both"):
        read_ride_csv(good, columns={"rear_body": "front_body", "rear_axle": "front_axle"})
    assert _digest(good) == before


# --- speed -------------------------------------------------------------------------


@pytest.mark.parametrize("speed", [1.1, 2.5, 4.2, 6.3, 8.4])
def test_speed_from_square_pulses(speed):
    rng = np.random.default_rng(int(speed * 10))
    t = np.arange(2000) / FS  # 2 s at 1 kHz
    p = square_pulses(t, speed, 55.0, rng.uniform()) + rng.normal(0, 0.05, t.size)
    assert speed_from_pulses(t, p, 55.0) == pytest.approx(speed, rel=2e-3)


def test_speed_errors():
    t = np.arange(2000) / FS
    few = square_pulses(t, 0.02, 55.0, 0.1)  # 1.1 pulses/s: 2 rising edges in 2 s
    with pytest.raises(ParameterError, match="2 rising edges found"):
        speed_from_pulses(t, few, 55.0)
    with pytest.raises(ParameterError, match="constant"):
        speed_from_pulses(t, np.full(t.size, 5.0), 55.0)
    with pytest.raises(ParameterError, match="`pulses_per_metre`: must be > 0"):
        speed_from_pulses(t, square_pulses(t, 3.0, 55.0, 0.1), 0.0)


def test_record_speed_uses_the_pulse_channel():
    rec = sample_record(n=2000)  # 3 m/s by construction
    assert rec.speed(55.0) == pytest.approx(3.0, rel=2e-3)


# --- low-pass ----------------------------------------------------------------------


def _parabolic_peak_time(t, y):
    k = int(np.argmax(y))
    y0, y1, y2 = y[k - 1:k + 2]
    return t[k] + 0.5 * (y0 - y2) / (y0 - 2 * y1 + y2) * (t[1] - t[0])


def test_zero_phase_keeps_the_peak_where_a_causal_filter_delays_it():
    t = np.arange(1000) / FS
    t0 = 0.5004
    x = np.exp(-0.5 * ((t - t0) / 0.010) ** 2)  # 20 ms wide (+-sigma)
    x = x + np.random.default_rng(1).normal(0, 0.002, t.size)
    fc = 50.0
    zero = _parabolic_peak_time(t, lowpass(x, FS, fc))
    causal = _parabolic_peak_time(t, sosfilt(butter(4, fc, fs=FS, output="sos"), x))
    # group delay at low frequency of the 4th-order Butterworth (bilinear, pre-warped):
    # sum of sin((2k - 1) pi / 8) over the poles, over the pre-warped cut-off
    delay = sum(math.sin((2 * k - 1) * math.pi / 8) for k in range(1, 5)) / (
        2 * FS * math.tan(math.pi * fc / FS))
    assert abs(zero - t0) < 0.5 / FS
    assert abs((causal - t0) / delay - 1) < 0.1
    assert causal - t0 > 6 / FS  # about 8 samples late


def test_passband_and_stopband_magnitudes():
    t = np.arange(4000) / FS
    fc = 50.0
    mid = slice(1000, 3000)

    def gain(f):
        # |H|^2 of the forward-backward filter: 1 / (1 + (tan(pi f/fs)/tan(pi fc/fs))^8)
        return 1 / (1 + (math.tan(math.pi * f / FS) / math.tan(math.pi * fc / FS)) ** 8)

    slow = np.sin(TWO_PI * 5 * t + 0.3)
    assert np.max(np.abs(lowpass(slow, FS, fc)[mid] - slow[mid])) < 1e-6
    fast = np.sin(TWO_PI * 200 * t + 0.3)
    y = lowpass(fast, FS, fc)
    basis = np.column_stack([np.sin(TWO_PI * 200 * t[mid]), np.cos(TWO_PI * 200 * t[mid])])
    amp = np.hypot(*np.linalg.lstsq(basis, y[mid], rcond=None)[0])
    assert amp / gain(200.0) == pytest.approx(1.0, rel=1e-4)
    assert amp < 1e-5
    # along the last axis
    both = lowpass(np.vstack([slow, fast]), FS, fc)
    assert np.array_equal(both[1], y)


def test_lowpass_errors():
    x = np.sin(np.arange(500) * 0.1)
    for kwargs, msg in (({"cutoff_hz": 500.0}, "below the Nyquist frequency 500 Hz"),
                        ({"cutoff_hz": 0.0}, "`cutoff_hz`: must be > 0"),
                        ({"cutoff_hz": 50.0, "order": 0}, "`order`: must be >= 1")):
        with pytest.raises(ParameterError, match=msg):
            lowpass(x, FS, **kwargs)
    with pytest.raises(ParameterError, match="10 samples are too few for an order-4 filter"):
        lowpass(x[:10], FS, 50.0)


# --- the passage and the peaks -------------------------------------------------------


def _burst(tau, kind):
    """Axle accelerations [m/s^2] from the bump on (tau >= 0); zero before."""
    on = tau >= 0
    tt = np.where(on, tau, 0.0)
    if kind == "abrupt":  # a jump of 0.3 x 20 sin(pi/4), the peak a cycle later
        a = 20 * (tt / 0.08 + 0.3) * np.exp(-tt / 0.08) * np.sin(TWO_PI * 12 * tt + math.pi / 4)
    else:  # grows from zero, linearly in amplitude, peak after about one cycle
        a = 20 * (tt / 0.08) * np.exp(1 - tt / 0.08) * np.sin(TWO_PI * 12 * tt)
    return np.where(on, a, 0.0)


@pytest.mark.parametrize("kind", ["abrupt", "gradual"])
def test_detect_passage_within_a_few_ms(kind):
    t = np.arange(3000) / FS
    errors = []
    for seed in range(5):
        start = 1.2 + 0.0137 * seed + 0.00045  # between samples
        noise = np.random.default_rng(seed).normal(0, 0.05, t.size)
        found = detect_passage(t, _burst(t - start, kind) + 0.3 + noise)  # 0.3 offset
        errors.append(found - start)
    errors = np.array(errors)
    assert np.all(np.abs(errors) <= 0.005)
    if kind == "abrupt":  # the start lies within one sample after the returned time
        assert np.all((errors <= 0) & (errors > -1 / FS))
    else:  # late by the time to grow to 3 noise RMS: 20 e (tau/0.08) 2 pi 12 tau = 0.15
        late = math.sqrt(0.15 / (20 * math.e / 0.08 * TWO_PI * 12))
        assert np.all(np.abs(errors - late) <= 1.5 / FS)


def test_detect_passage_finds_the_first_corner_not_the_largest():
    """A slow pass: a burst at each corner of the hump, quiet between, the last largest."""
    t = np.arange(3000) / FS
    start = 1.0004
    noise = np.random.default_rng(5).normal(0, 0.05, t.size)
    a = (_burst(t - start, "abrupt") + 0.4 * _burst(t - start - 0.135, "abrupt")
         - 1.6 * _burst(t - start - 0.27, "abrupt"))
    found = detect_passage(t, a + noise)
    assert -1 / FS < found - start <= 0


def test_detect_passage_errors():
    t = np.arange(3000) / FS
    noise = np.random.default_rng(0).normal(0, 0.05, t.size)
    with pytest.raises(ParameterError, match="no clear event"):
        detect_passage(t, noise)
    with pytest.raises(ParameterError, match="no clear event"):  # noise window disturbed
        detect_passage(t, _burst(t - 0.1, "abrupt") + noise)
    with pytest.raises(ParameterError, match="at 0.19.* s, inside the noise window"):
        detect_passage(t, _burst(t - 0.1955, "gradual") + noise)
    with pytest.raises(ParameterError, match="`threshold`: must be below 1"):
        detect_passage(t, noise, threshold=1.5)


def test_extract_peaks_of_analytic_signals():
    t = np.arange(6000) / FS
    arrival = 1.0003
    tau = t - arrival
    fn, zeta, amp = 1.4, 0.3, 3.0
    wn = TWO_PI * fn
    sigma, wd = zeta * wn, wn * math.sqrt(1 - zeta**2)
    body = np.where(tau >= 0, amp * np.exp(-sigma * tau) * np.sin(wd * tau), 0.0)
    body[500] = 50.0  # before the arrival: not counted
    axle = (20 * np.exp(-0.5 * ((tau - 0.1004) / 0.015) ** 2)
            - 7 * np.exp(-0.5 * ((tau - 0.6007) / 0.015) ** 2))
    axle[700] = -90.0
    duration = math.pi / wd  # the body's first zero crossing
    out = extract_peaks(t, body, axle, arrival, duration)
    # the body's extrema: tan(wd tau) = wd / sigma, |sin| = sqrt(1 - zeta^2)
    tau1 = math.atan2(wd, sigma) / wd
    first = amp * math.exp(-sigma * tau1) * math.sqrt(1 - zeta**2)
    second = first * math.exp(-sigma * math.pi / wd)
    assert list(out) == [
        "arrival_time", "passage_duration",
        "peak_body_acceleration", "peak_body_acceleration_during",
        "peak_body_acceleration_after", "peak_body_acceleration_time",
        "peak_axle_acceleration", "peak_axle_acceleration_during",
        "peak_axle_acceleration_after", "peak_axle_acceleration_time"]
    assert out["arrival_time"] == arrival and out["passage_duration"] == duration
    assert out["peak_body_acceleration"] == pytest.approx(first, rel=1e-7)
    assert out["peak_body_acceleration_during"] == pytest.approx(first, rel=1e-7)
    assert out["peak_body_acceleration_after"] == pytest.approx(second, rel=1e-7)
    assert out["peak_body_acceleration_time"] == pytest.approx(tau1, abs=1e-5)
    assert out["peak_axle_acceleration"] == pytest.approx(20.0, rel=2e-5)
    assert out["peak_axle_acceleration_during"] == pytest.approx(20.0, rel=2e-5)
    assert out["peak_axle_acceleration_after"] == pytest.approx(7.0, rel=2e-5)
    assert out["peak_axle_acceleration_time"] == pytest.approx(0.1004, abs=2e-5)
    with pytest.raises(ParameterError, match="`duration`: the passage ends at"):
        extract_peaks(t, body, axle, arrival, 10.0)
    with pytest.raises(ParameterError, match="`arrival`"):
        extract_peaks(t, body, axle, 7.0, 0.1)


# --- modal estimates ---------------------------------------------------------------


@pytest.mark.parametrize(("fn", "zeta", "length"), [(1.4, 0.3, 4.0), (15.0, 0.35, 0.6)])
def test_fit_recovers_a_noiseless_damped_cosine(fn, zeta, length):
    t = np.arange(int(length * FS) + 501) / FS
    start = 0.5
    x = damped_cosine(t, fn, zeta, 2.0, 0.7, 0.15, start)
    est = fit_damped_sinusoid(t, x, start=start)
    assert est.frequency_hz == pytest.approx(fn, rel=1e-8)
    assert est.damping_ratio == pytest.approx(zeta, rel=1e-8)
    assert est.damped_frequency_hz == pytest.approx(fn * math.sqrt(1 - zeta**2), rel=1e-8)
    assert est.amplitude == pytest.approx(2.0, rel=1e-8)
    assert est.phase == pytest.approx(0.7, abs=1e-8)
    assert est.offset == pytest.approx(0.15, abs=1e-8)
    assert est.n_samples == t.size - 500 and est.method == "damped sinusoid fit"
    assert est.other is None


def test_fit_with_noise_within_three_standard_errors():
    t = np.arange(3001) / FS
    x = damped_cosine(t, 1.4, 0.3, 1.0, 0.3) + np.random.default_rng(7).normal(0, 0.01, t.size)
    est = fit_damped_sinusoid(t, x, start=0.0)
    assert abs(est.frequency_hz - 1.4) < 3 * est.frequency_hz_stderr
    assert abs(est.damping_ratio - 0.3) < 3 * est.damping_ratio_stderr
    assert est.rms_residual == pytest.approx(0.01, rel=0.1)


def test_fit_standard_errors_match_the_monte_carlo_spread():
    t = np.arange(601) / FS
    clean = damped_cosine(t, 15.0, 0.35, 1.0, 0.3, 0.1)
    fs, zs, se_f, se_z = [], [], [], []
    for seed in range(50):
        x = clean + np.random.default_rng(seed).normal(0, 0.01, t.size)
        est = fit_damped_sinusoid(t, x, start=0.0)
        fs.append(est.frequency_hz)
        zs.append(est.damping_ratio)
        se_f.append(est.frequency_hz_stderr)
        se_z.append(est.damping_ratio_stderr)
    assert 0.7 < np.std(fs, ddof=1) / np.mean(se_f) < 1.4
    assert 0.7 < np.std(zs, ddof=1) / np.mean(se_z) < 1.4
    assert abs(np.mean(fs) - 15.0) < 3 * np.mean(se_f) / math.sqrt(50) + 1e-3
    assert abs(np.mean(zs) - 0.35) < 3 * np.mean(se_z) / math.sqrt(50) + 1e-4


def test_two_mode_fit_returns_the_low_mode():
    t = np.arange(4001) / FS
    x = damped_cosine(t, 1.4, 0.3, 1.0, 0.2) + damped_cosine(t, 11.0, 0.4, 0.8, -1.0)
    est = fit_damped_sinusoid(t, x, start=0.0, n_modes=2)
    assert est.frequency_hz == pytest.approx(1.4, rel=1e-6)
    assert est.damping_ratio == pytest.approx(0.3, rel=1e-6)
    assert est.other.frequency_hz == pytest.approx(11.0, rel=1e-6)
    assert est.other.damping_ratio == pytest.approx(0.4, rel=1e-6)
    guided = fit_damped_sinusoid(t, x, start=0.0, n_modes=2, guess_hz=1.3)
    assert guided.frequency_hz == pytest.approx(1.4, rel=1e-6)


def test_fit_errors():
    t = np.arange(3001) / FS
    x = damped_cosine(t, 1.4, 0.3)
    with pytest.raises(ParameterError, match="holds 11 samples; at least 20"):
        fit_damped_sinusoid(t, x, start=1.0, stop=1.01)
    with pytest.raises(ParameterError, match="no oscillation"):
        fit_damped_sinusoid(t, x, start=0.0, stop=0.5)  # 0.67 of a cycle
    with pytest.raises(ParameterError, match="no oscillation: constant"):
        fit_damped_sinusoid(t, np.ones(t.size), start=0.0)
    with pytest.raises(ParameterError, match="`n_modes`: must be 1 or 2"):
        fit_damped_sinusoid(t, x, start=0.0, n_modes=3)
    with pytest.raises(ParameterError, match="`start`"):
        fit_damped_sinusoid(t, x, start=5.0)


@pytest.mark.parametrize(("fn", "zeta"), [(1.4, 0.3), (8.0, 0.05), (15.0, 0.2)])
def test_peak_spacing_of_an_analytic_damped_cosine(fn, zeta):
    # Extrema of A exp(-sigma tau) cos(wd tau + phi) are where tan(wd tau + phi) =
    # -sigma/wd: all shifted from the cosine's by atan(zeta / sqrt(1 - zeta^2)), so they
    # are exactly pi/wd apart and their magnitudes fall by exp(-sigma pi / wd) each: the
    # estimate is exact but for the interpolation of sampled extrema.
    t = np.arange(4001) / FS
    x = damped_cosine(t, fn, zeta, 1.0, 0.4, 0.2)
    est = peak_spacing(t, x, start=0.0)
    fd = fn * math.sqrt(1 - zeta**2)
    decrement = math.pi * zeta / math.sqrt(1 - zeta**2)  # log ratio a half period
    est_decrement = math.pi * est.damping_ratio / math.sqrt(1 - est.damping_ratio**2)
    assert est.damped_frequency_hz == pytest.approx(fd, rel=1e-4)
    assert est_decrement == pytest.approx(decrement, rel=1e-4)
    assert est.frequency_hz == pytest.approx(fn, rel=1e-4)
    assert est.offset == pytest.approx(0.2, abs=1e-3)
    assert est.method == "peak spacing"


def test_peak_spacing_with_noise_and_errors():
    t = np.arange(3001) / FS
    x = damped_cosine(t, 1.4, 0.3, 1.0, 0.3) + np.random.default_rng(3).normal(0, 0.005, t.size)
    est = peak_spacing(t, x, start=0.0)
    assert abs(est.damped_frequency_hz - 1.4 * math.sqrt(1 - 0.09)) < 0.02
    assert abs(est.damping_ratio - 0.3) < 0.03
    assert est.frequency_hz_stderr > 0 and est.damping_ratio_stderr > 0
    with pytest.raises(ParameterError, match="extrema found.*needs at least 3"):
        peak_spacing(t, x, start=0.0, stop=0.6)  # one extremum


def test_peak_spacing_with_band_limited_noise():
    """Noise through a recorder's 50 Hz filter is smooth from sample to sample: the
    third differences miss it; it must not be counted as extrema (which put the estimate
    at twice the frequency). Peak spacing stays the rough method: a few extrema, each
    moved by the noise, give errors of a few per cent (the damped-sinusoid fit does better)."""
    from scipy.signal import butter, sosfilt

    t = np.arange(3001) / FS
    sos = butter(4, 50.0, fs=FS, output="sos")
    for seed in range(3):
        noise = sosfilt(sos, np.random.default_rng(seed).normal(0, 0.03, t.size))
        x = damped_cosine(t, 1.4, 0.25, 1.0, 0.3) + noise
        est = peak_spacing(t, x, start=0.0)
        assert abs(est.damped_frequency_hz / (1.4 * math.sqrt(1 - 0.25**2)) - 1) < 0.06
        assert abs(est.damping_ratio - 0.25) < 0.03


def test_spectral_peak_of_a_long_lightly_damped_sinusoid():
    t = np.arange(20000) / FS  # 20 s
    fn, zeta = 10.0, 0.002
    fd = fn * math.sqrt(1 - zeta**2)
    x = damped_cosine(t, fn, zeta, 1.0, 0.5)
    freq, width, unc = spectral_peak(t, x, start=0.0)
    assert freq == pytest.approx(fd, rel=5e-3)
    assert abs(freq - fd) < unc
    assert unc == pytest.approx(1 / (20.0 * math.sqrt(12)), rel=1e-9)


@pytest.mark.parametrize(("fn", "zeta", "length"), [(8.0, 0.01, 10.0), (10.0, 0.01, 20.0),
                                                   (5.0, 0.04, 5.0)])
def test_spectral_bandwidth_of_a_free_decay(fn, zeta, length):
    # sigma T = 5, 12.6, 6.3: the decay dies out within the window, whose spectrum is the
    # Lorentzian 1 / (sigma + i (w - wd)): half power at w - wd = +-sigma, 2 zeta fn wide
    t = np.arange(int(length * FS)) / FS
    x = damped_cosine(t, fn, zeta, 1.0, 0.5)
    freq, width, _ = spectral_peak(t, x, start=0.0, window="rectangular")
    assert width == pytest.approx(2 * zeta * fn, rel=0.1)
    assert freq == pytest.approx(fn * math.sqrt(1 - zeta**2), rel=5e-3)
    _, hann_width, _ = spectral_peak(t, x, start=0.0)
    if zeta * TWO_PI * fn * length > 6:  # the Hann window narrows a free decay's peak
        assert hann_width < 0.95 * 2 * zeta * fn


def test_spectral_peak_band_and_errors():
    t = np.arange(5000) / FS
    x = 3 * np.sin(TWO_PI * 5 * t) + 0.5 * np.sin(TWO_PI * 23 * t + 1)
    assert spectral_peak(t, x, start=0.0)[0] == pytest.approx(5.0, rel=1e-3)
    assert spectral_peak(t, x, start=0.0, fmin=15.0)[0] == pytest.approx(23.0, rel=1e-3)
    with pytest.raises(ParameterError, match="is empty"):
        spectral_peak(t, x, start=0.0, fmin=30.0, fmax=20.0)
    with pytest.raises(ParameterError, match="`window`"):
        spectral_peak(t, x, start=0.0, window="flat")
    with pytest.raises(ParameterError, match="less than one cycle.*a trend"):
        spectral_peak(t, t**2, start=0.0)
    with pytest.raises(ParameterError, match="no spectral peak inside"):
        spectral_peak(t, x, start=0.0, fmin=5.0, fmax=5.001)


def test_module_constants():
    assert ride.CHANNELS == ("front_body", "front_axle", "rear_body", "rear_axle")
    assert ride.AXLES == ("front", "rear")
