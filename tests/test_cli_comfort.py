"""``suspension-ctrl weighting`` and ``suspension-ctrl comfort``: rows, values, bad input.

Independent answers: the weighting written out from the standard's stages
(:func:`tests.test_weighting.standard`) and the ISO 8041-1 table values; records made of
sines on the frequency grid, whose weighted r.m.s. is ``sqrt(sum (A |W(f)|)^2 / 2)``.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from tests.cli_helpers import run
from tests.test_weighting import standard

G = 9.80665
COMFORT_KEYS = ["file", "channel", "weighting", "duration", "a_w", "vdv", "mtvv",
                "crest_factor", "comfort"]
#: amplitude [m/s^2], frequency [Hz] (on the grid of a 10 s record), phase
COMPS = [(0.8, 1.0, 0.2), (0.5, 4.0, 1.0), (0.3, 12.5, -0.5)]


def record(tmp_path, name="seat.csv", *, header="time [s],seat_z [m/s^2],other",
           scale=1.0, duration=10.0, dt=1e-3, nan_at=None):
    t = np.arange(round(duration / dt)) * dt
    x = sum(a * np.sin(2 * np.pi * f * t + p) for a, f, p in COMPS)
    lines = [header]
    for i, (ti, xi) in enumerate(zip(t, x, strict=True)):
        cell = "nan" if i == nan_at else repr(float(xi / scale))
        lines.append(f"{ti:.4f},{cell},0")
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n")
    return path


def expected_aw(name):
    return math.sqrt(sum((a * abs(standard(name, f)[0])) ** 2 for a, f, _ in COMPS) / 2)


def test_weighting_rows(capsys):
    code, out, err = run(capsys, "weighting", "--name", "Wk", "--frequency", "1,8,16",
                         "--format", "json")
    assert code == 0 and err == ""
    rows = json.loads(out)
    assert [list(r) for r in rows] == [["frequency", "magnitude", "phase"]] * 3
    assert [r["frequency"] for r in rows] == [1.0, 8.0, 16.0]
    assert [round(r["magnitude"], 4) for r in rows] == [0.4825, 1.0364, 0.7687]
    want = standard("Wk", [1.0, 8.0, 16.0])
    for r, h in zip(rows, want, strict=True):
        assert r["magnitude"] == pytest.approx(abs(h), rel=1e-12)
        assert r["phase"] == pytest.approx(math.degrees(np.angle(h)), abs=1e-9)


@pytest.mark.parametrize("name", ["Wd", "Wf", "Wc", "We", "Wj", "Wb"])
def test_weighting_phase_is_in_the_half_open_interval(capsys, name):
    code, out, _ = run(capsys, "weighting", "--name", name, "--frequency", "0.01:400:60",
                       "--format", "json")
    assert code == 0
    rows = json.loads(out)
    assert len(rows) == 60
    f = np.array([r["frequency"] for r in rows])
    phase = np.array([r["phase"] for r in rows])
    assert np.all((phase > -180) & (phase <= 180))
    want = standard(name, f)
    np.testing.assert_allclose([r["magnitude"] for r in rows], np.abs(want), rtol=1e-12)
    # the same angle, modulo 360 degrees
    d = np.radians(phase) - np.angle(want)
    np.testing.assert_allclose(np.exp(1j * d), 1.0, atol=1e-9)


def test_weighting_table_and_csv(capsys):
    code, out, _ = run(capsys, "weighting", "--name", "Wd", "--frequency", "10")
    assert code == 0 and out.split()[:3] == ["frequency", "magnitude", "phase"]
    assert "0.201706" in out
    code, out, _ = run(capsys, "weighting", "--name", "Wd", "--frequency", "10",
                       "--format", "csv")
    assert code == 0 and out.splitlines()[0] == "frequency,magnitude,phase"


def test_comfort_rows_and_values(capsys, tmp_path):
    a = record(tmp_path, "a.csv")
    b = record(tmp_path, "b.csv", header="time [s],seat_z [g],other", scale=G)
    code, out, err = run(capsys, "comfort", a, b, "--channel", "seat_z", "--format", "json")
    assert code == 0 and err == ""
    rows = json.loads(out)
    assert [list(r) for r in rows] == [COMFORT_KEYS] * 2
    assert [r["file"] for r in rows] == [str(a), str(b)]
    for r in rows:
        assert r["channel"] == "seat_z" and r["weighting"] == "Wk"
        assert r["duration"] == pytest.approx(10.0, rel=1e-12)
        assert r["a_w"] == pytest.approx(expected_aw("Wk"), rel=1e-6)  # the CSV's 17 digits
        assert r["crest_factor"] > 1 and r["mtvv"] >= r["a_w"] * 0.9
    # comfort label of a_w = 0.49: below 0.5
    assert rows[0]["comfort"] == "a little uncomfortable"


def test_comfort_unweighted_units_and_columns(capsys, tmp_path):
    path = record(tmp_path, header="t,az,other", scale=G)
    code, out, err = run(capsys, "comfort", path, "--channel", "seat", "--columns",
                         "time=t,seat=az", "--unit", "g", "--weighting", "none",
                         "--format", "json")
    assert code == 0, err
    (row,) = json.loads(out)
    assert row["weighting"] == "none" and row["channel"] == "seat"
    want = math.sqrt(sum(a * a for a, _, _ in COMPS) / 2)
    assert row["a_w"] == pytest.approx(want, rel=1e-9)
    t = np.arange(10_000) * 1e-3
    x = sum(a * np.sin(2 * np.pi * f * t + p) for a, f, p in COMPS)
    assert row["vdv"] == pytest.approx((np.sum(x**4) * 1e-3) ** 0.25, rel=1e-9)
    assert row["crest_factor"] == pytest.approx(np.max(np.abs(x)) / want, rel=1e-9)
    # the largest mean square over windows of 1 s (1000 samples), window by window
    windows = np.lib.stride_tricks.sliding_window_view(x * x, 1000)
    assert row["mtvv"] == pytest.approx(math.sqrt(windows.mean(axis=1).max()), rel=1e-9)
    code, out, _ = run(capsys, "comfort", path, "--channel", "seat", "--columns",
                       "time=t,seat=az", "--unit", "g", "--format", "table")
    assert code == 0 and out.split()[0] == "file"
    code, out, _ = run(capsys, "comfort", path, "--channel", "seat", "--columns",
                       "time=t,seat=az", "--unit", "g", "--format", "csv")
    assert code == 0 and out.splitlines()[0] == ",".join(COMFORT_KEYS)


@pytest.mark.parametrize("args, message", [
    (["--weighting", "Wz"], "invalid choice: 'Wz'"),
    (["--channel", "nope"], "missing column 'nope'"),
    (["--unit", "g"], "is in 'm/s^2' by its header, but unit='g'"),
])
def test_comfort_bad_options(capsys, tmp_path, args, message):
    path = record(tmp_path)
    before = (path.read_bytes(), path.stat().st_mtime_ns)
    opts = ["--channel", "seat_z", *args] if "--channel" not in args else args
    code, out, err = run(capsys, "comfort", path, *opts, "--format", "json")
    assert code == 2 and out == ""
    assert err.startswith("suspension-ctrl: error: ") and err.count("\n") == 1
    assert message in err
    assert (path.read_bytes(), path.stat().st_mtime_ns) == before


def test_comfort_short_record_and_nan(capsys, tmp_path):
    short = record(tmp_path, "short.csv", duration=4.0)
    bad = record(tmp_path, "bad.csv", nan_at=123)
    before = {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in (short, bad)}
    code, out, err = run(capsys, "comfort", short, "--channel", "seat_z")
    assert code == 2 and out == ""
    assert err == ("suspension-ctrl: error: short.csv: the record lasts 4 s (4000 samples at "
                   "0.001 s); weighting Wk needs at least 5 s (2 periods of its lowest band "
                   "limit f1 = 0.4 Hz), i.e. 5000 samples\n")
    # unweighted, the 1 s running r.m.s. is all it needs
    code, out, _ = run(capsys, "comfort", short, "--channel", "seat_z", "--weighting", "none")
    assert code == 0
    code, out, err = run(capsys, "comfort", bad, "--channel", "seat_z")
    assert code == 2 and out == ""
    assert err.startswith("suspension-ctrl: error: bad.csv: line 125, column 'seat_z': "
                          "missing value (nan)") and err.count("\n") == 1
    assert {p: (p.read_bytes(), p.stat().st_mtime_ns) for p in (short, bad)} == before
