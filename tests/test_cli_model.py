"""``suspension-ctrl peaks --model MODEL.json``: the contract, values and bad input.

Independent answers: the SDOF's normalised peaks from ``tests/reference.py`` (DOP853 at
rtol 1e-12, refined peaks), rescaled by hand; the quarter car's peaks from DOP853 on its
equations of motion written here, refined with ``minimize_scalar``; the half car at
dynamic index 1 against the two quarter cars' rows of the same command.
"""

from __future__ import annotations

import json
import math
import os

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from tests import reference
from tests.cli_helpers import run, write

SDOF_KEYS = ("acceleration", "displacement", "relative_displacement", "relative_velocity")
QC_KEYS = ("body_acceleration", "wheel_acceleration", "suspension_travel", "tyre_force",
           "body_displacement")
HC_KEYS = ("body_acceleration", "pitch_acceleration", "front_body_acceleration",
           "rear_body_acceleration", "front_wheel_acceleration", "rear_wheel_acceleration",
           "front_travel", "rear_travel", "front_tyre_force", "rear_tyre_force")
QC = {"type": "quarter-car", "sprung_mass": 300.0, "unsprung_mass": 35.0,
      "suspension_stiffness": 2.0e4, "suspension_damping": 1500.0, "tyre_stiffness": 2.0e5}


def peaks(capsys, path, bump, speeds):
    code, out, err = run(capsys, "peaks", "--model", path, "--bump", bump, "--speed", speeds,
                         "--format", "json")
    assert code == 0 and err == "", err
    return json.loads(out)


def test_sdof_file_rows_are_the_reference_peaks(capsys, tmp_path):
    m, k, c = 300.0, 1.7e4, 1400.0
    path = write(tmp_path, {"type": "sdof", "mass": m, "stiffness": k, "damping": c})
    length, height = 0.5, 0.05
    rows = peaks(capsys, path, f"versed-sine:{length}:{height}", "2,9")
    wn, zeta = math.sqrt(k / m), c / (2 * math.sqrt(k * m))
    assert [r["speed"] for r in rows] == [2.0, 9.0]
    for row in rows:
        assert set(row) == {"speed", "status", *(f"peak_{q}" for q in SDOF_KEYS),
                            *(f"peak_time_{q}" for q in SDOF_KEYS)}
        r = 2 * math.pi * row["speed"] / length / wn
        scale = {"acceleration": wn**2 * height, "displacement": height,
                 "relative_displacement": height, "relative_velocity": wn * height}
        for q in ("acceleration", "displacement", "relative_displacement"):
            want = reference.peak(q, r, zeta) * scale[q]
            assert row[f"peak_{q}"] == pytest.approx(want, rel=1e-8), q
            assert row[f"peak_time_{q}"] >= 0.0


def _qc_reference(bump_len: float, height: float, speed: float) -> dict[str, float]:
    """Peaks of the quarter car over the trapezoid, from DOP853 on its own equations."""
    ms, mu, ks, cs, kt = (QC[k] for k in ("sprung_mass", "unsprung_mass",
                                           "suspension_stiffness", "suspension_damping",
                                           "tyre_stiffness"))
    ramp = bump_len / 3.0
    knots = np.array([0.0, ramp, 2 * ramp, 3 * ramp]) / speed
    heights = np.array([0.0, height, height, 0.0])

    def road(t):
        return float(np.interp(t, knots, heights, left=0.0, right=0.0))

    def rhs(t, x):
        xs, vs, xu, vu = x
        fs = ks * (xs - xu) + cs * (vs - vu)
        return [vs, -fs / ms, vu, (fs + kt * (road(t) - xu)) / mu]

    def outputs(t, x):
        xs, vs, xu, vu = x
        fs = ks * (xs - xu) + cs * (vs - vu)
        return np.array([-fs / ms, (fs + kt * (road(t) - xu)) / mu, xs - xu,
                         kt * (road(t) - xu), xs])

    edges = [*knots, knots[-1] + 6.0]
    x0 = np.zeros(4)
    best = np.zeros(5)
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        sol = solve_ivp(rhs, (a, b), x0, method="DOP853", rtol=1e-12, atol=1e-14,
                        dense_output=True)
        t = np.linspace(a, b, 3001)
        q = np.array([outputs(tt, sol.sol(tt)) for tt in t]).T
        for j in range(5):
            i = int(np.argmax(np.abs(q[j])))
            lo, hi = t[max(i - 1, 0)], t[min(i + 1, t.size - 1)]
            res = minimize_scalar(lambda tt, j=j, sol=sol: -abs(outputs(tt, sol.sol(tt))[j]),
                                  bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-12})
            best[j] = max(best[j], abs(q[j][i]), -res.fun)
        x0 = sol.y[:, -1]
    return dict(zip(QC_KEYS, best, strict=True))


def test_quarter_car_file_over_the_trapezoid_matches_dop853(capsys, tmp_path):
    path = write(tmp_path, QC)
    rows = peaks(capsys, path, "trapezoid:0.45:0.06", "3.0")
    want = _qc_reference(0.45, 0.06, 3.0)
    for q in QC_KEYS:
        assert rows[0][f"peak_{q}"] == pytest.approx(want[q], rel=1e-8), q


def test_half_car_file_at_dynamic_index_one_is_two_quarter_cars(capsys, tmp_path):
    m, a, b = 1200.0, 1.1, 1.5
    axle = {"unsprung_mass": 40.0, "suspension_stiffness": 2.0e4,
            "suspension_damping": 1500.0, "tyre_stiffness": 2.0e5}
    rear = {**axle, "unsprung_mass": 45.0, "suspension_stiffness": 2.2e4}
    half = {"type": "half-car", "sprung_mass": m, "pitch_inertia": m * a * b,
            "front": {"distance": a, **axle}, "rear": {"distance": b, **rear}}
    qf = {"type": "quarter-car", "sprung_mass": m * b / (a + b), **axle}
    qr = {"type": "quarter-car", "sprung_mass": m * a / (a + b), **rear}
    bump, speeds = "versed-sine:0.45:0.06", "2,7"
    rows = peaks(capsys, write(tmp_path, half), bump, speeds)
    front = peaks(capsys, write(tmp_path, qf, "f.json"), bump, speeds)
    back = peaks(capsys, write(tmp_path, qr, "r.json"), bump, speeds)
    for row, f, r in zip(rows, front, back, strict=True):
        assert set(row) == {"speed", "status", *(f"peak_{q}" for q in HC_KEYS),
                            *(f"peak_time_{q}" for q in HC_KEYS)}
        delay = (a + b) / row["speed"]
        for side, qc, lag in (("front", f, 0.0), ("rear", r, delay)):
            for hc_key, qc_key in ((f"{side}_body_acceleration", "body_acceleration"),
                                   (f"{side}_wheel_acceleration", "wheel_acceleration"),
                                   (f"{side}_travel", "suspension_travel"),
                                   (f"{side}_tyre_force", "tyre_force")):
                assert row[f"peak_{hc_key}"] == pytest.approx(qc[f"peak_{qc_key}"],
                                                              rel=1e-9), hc_key
                assert row[f"peak_time_{hc_key}"] == pytest.approx(
                    qc[f"peak_time_{qc_key}"] + lag, abs=1e-8), hc_key


def test_state_space_file_is_the_quarter_car(capsys, tmp_path):
    ms, mu, ks, cs, kt = 300.0, 35.0, 2.0e4, 1500.0, 2.0e5
    a = [[0, 1, 0, 0], [-ks / ms, -cs / ms, ks / ms, cs / ms], [0, 0, 0, 1],
         [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu]]
    ss = {"type": "state-space", "A": a, "B": [[0], [0], [0], [kt / mu]], "C": [a[1]],
          "D": [[0]], "inputs": [{"wheel": 0, "signal": "displacement"}],
          "wheel_positions": [0.0], "outputs": ["acc"]}
    rows = peaks(capsys, write(tmp_path, ss), "trapezoid:0.45:0.06", "3")
    assert set(rows[0]) == {"speed", "peak_acc", "peak_time_acc", "status"}
    want = _qc_reference(0.45, 0.06, 3.0)["body_acceleration"]
    assert rows[0]["peak_acc"] == pytest.approx(want, rel=1e-8)


def test_the_sdof_options_form_still_works(capsys):
    code, out, err = run(capsys, "peaks", "--mass", 300, "--stiffness", 1.7e4, "--damping",
                         1400, "--height", 0.05, "--length", 0.5, "--speed", "2",
                         "--format", "json")
    assert code == 0 and err == ""
    assert "peak_acceleration" in json.loads(out)[0]


BAD = [
    ("not json", "{not json", "model.json"),
    ("missing key", {k: v for k, v in QC.items() if k != "tyre_stiffness"}, "tyre_stiffness"),
    ("negative mass", {**QC, "sprung_mass": -300.0}, "sprung_mass"),
    ("non-square A", {"type": "state-space", "A": [[0, 1, 0], [-1, -1, 0]], "B": [[0], [1]],
                      "C": [[1, 0]], "D": [[0]], "inputs": [{"wheel": 0,
                                                             "signal": "displacement"}],
                      "wheel_positions": [0.0], "outputs": ["x"]}, "A"),
    ("inputs do not match B", {"type": "state-space", "A": [[0, 1], [-1, -1]],
                               "B": [[0, 0], [1, 1]], "C": [[1, 0]], "D": [[0, 0]],
                               "inputs": [{"wheel": 0, "signal": "displacement"}],
                               "wheel_positions": [0.0], "outputs": ["x"]}, "inputs"),
    ("unstable", {"type": "state-space", "A": [[0, 1], [-1, 0.1]], "B": [[0], [1]],
                  "C": [[1, 0]], "D": [[0]], "inputs": [{"wheel": 0,
                                                         "signal": "displacement"}],
                  "wheel_positions": [0.0], "outputs": ["x"]}, "eigenvalue"),
]


@pytest.mark.parametrize(("what", "content", "needle"), BAD, ids=[b[0] for b in BAD])
def test_bad_model_file_is_one_line_exit_2_file_unchanged(capsys, tmp_path, what, content,
                                                          needle):
    path = write(tmp_path, content)
    before, mtime = path.read_bytes(), os.stat(path).st_mtime_ns
    code, out, err = run(capsys, "peaks", "--model", path, "--bump", "versed-sine:0.5:0.05",
                         "--speed", "3", "--format", "json")
    assert code == 2 and out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("suspension-ctrl: error: "), err
    assert needle in lines[0], lines[0]
    assert path.read_bytes() == before and os.stat(path).st_mtime_ns == mtime


@pytest.mark.parametrize(("args", "needle"), [
    (["--bump", "versed-sine:0.5:0.05"], "--model"),
    (["--model", "MODEL"], "--bump"),
    (["--model", "MODEL", "--bump", "square:1:2"], "--bump"),
    (["--model", "MODEL", "--bump", "versed-sine:0.5:0.05", "--mass", "3"], "--mass"),
])
def test_bad_peaks_options(capsys, tmp_path, args, needle):
    path = write(tmp_path, QC)
    args = [str(path) if a == "MODEL" else a for a in args]
    code, out, err = run(capsys, "peaks", *args, "--speed", "3")
    assert code == 2 and out == "" and needle in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("form", [
    {"jounce-rebound": {"rebound": 1500.0, "alpha": 1.0}},
    {"switched": {"after": 1500.0, "alpha": 1.0}},
    {"piecewise-linear": {"breakpoints": [-0.1, 0.2], "coefficients": [1500.0] * 3}},
], ids=["jounce-rebound", "switched", "piecewise-linear"])
def test_a_damper_form_that_is_linear_gives_the_linear_rows(capsys, tmp_path, form):
    """The hybrid layer (a damper form) against the linear engines (a coefficient): two
    different exact solutions of the same half car."""
    axle = {"unsprung_mass": 40.0, "suspension_stiffness": 2.0e4,
            "suspension_damping": 1500.0, "tyre_stiffness": 2.0e5}
    half = {"type": "half-car", "sprung_mass": 1200.0, "pitch_inertia": 1800.0,
            "front": {"distance": 1.1, **axle}, "rear": {"distance": 1.5, **axle}}
    hyb = json.loads(json.dumps(half))
    hyb["front"]["suspension_damping"] = form
    hyb["rear"]["suspension_damping"] = form
    for bump in ("versed-sine:0.45:0.06", "trapezoid:0.45:0.06"):
        lin = peaks(capsys, write(tmp_path, half, "lin.json"), bump, "2,6")
        got = peaks(capsys, write(tmp_path, hyb, "hyb.json"), bump, "2,6")
        for a, b in zip(lin, got, strict=True):
            assert set(a) == set(b)
            for key in a:
                if key == "status":
                    assert a[key] == b[key] == "ok"
                elif key.startswith("peak_time_"):
                    assert b[key] == pytest.approx(a[key], abs=1e-7), key
                else:
                    assert b[key] == pytest.approx(a[key], rel=1e-8), key


def test_a_bistate_damper_changes_the_rows(capsys, tmp_path):
    base = {**QC, "suspension_damping": {"jounce-rebound": {"rebound": 1500.0,
                                                             "alpha": 0.3}}}
    soft = peaks(capsys, write(tmp_path, base), "versed-sine:0.45:0.06", "3")[0]
    lin = peaks(capsys, write(tmp_path, QC, "lin.json"), "versed-sine:0.45:0.06", "3")[0]
    # less damping in jounce (the wheel pushed up into the body): a smaller body peak
    assert soft["peak_body_acceleration"] < lin["peak_body_acceleration"]


def test_the_sdof_options_form_with_no_damping_gives_null_times(capsys):
    """An undamped SDOF never stops oscillating: the time of its residual peak does not
    exist and is ``null`` (JSON) or empty (CSV), the peak is the oscillation's amplitude."""
    args = ["peaks", "--mass", 300, "--stiffness", 1.7e4, "--damping", 0, "--height", 0.05,
            "--length", 0.5, "--speed", "5"]
    code, out, err = run(capsys, *args, "--format", "json")
    assert code == 0 and err == ""
    row = json.loads(out)[0]
    wn = math.sqrt(1.7e4 / 300.0)
    r = 2 * math.pi * 5.0 / 0.5 / wn
    want = reference.peak("displacement", r, 0.0) * 0.05
    assert row["peak_displacement"] == pytest.approx(want, rel=1e-8)
    assert row.pop("status") == "ok"
    assert all(v is None or math.isfinite(v) for v in row.values())
    code, out, err = run(capsys, *args, "--format", "csv")
    assert code == 0 and "nan" not in out
