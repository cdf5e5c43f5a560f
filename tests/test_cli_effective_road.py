"""``suspension-ctrl effective-road`` and ``peaks --tyre``: rows, values and bad input.

Independent answers: the effective road by hand (the disc on the trapezoid's flat top and
ramp, the patch mean of the trapezoid as areas); ``peaks --tyre point`` against the same
command without ``--tyre``; ``peaks --tyre disc:0.3`` against DOP853 on the quarter car's
equations of motion written here, driven by the exact envelope, and against a direct call
of the library.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from suspension_ctrl.engine.response import peaks_sweep
from suspension_ctrl.files import load_model
from suspension_ctrl.roads.envelope import effective_height, effective_road
from suspension_ctrl.roads.profiles import TrapezoidBump
from tests.cli_helpers import run, write

QC = {"type": "quarter-car", "sprung_mass": 300.0, "unsprung_mass": 35.0,
      "suspension_stiffness": 2.0e4, "suspension_damping": 1500.0, "tyre_stiffness": 2.0e5}
QC_KEYS = ("body_acceleration", "wheel_acceleration", "suspension_travel", "tyre_force",
           "body_displacement")


def test_rows_keys_and_values_by_hand(capsys):
    code, out, err = run(capsys, "effective-road", "--bump", "trapezoid:0.45:0.06", "--tyre",
                         "disc:0.3", "--position=-0.3,0,0.225", "--format", "json")
    assert code == 0 and err == ""
    rows = json.loads(out)
    assert [list(r) for r in rows] == [["position", "height"]] * 3
    assert [r["position"] for r in rows] == [-0.3, 0.0, 0.225]
    b = 0.06 / 0.15
    # flat road; the ramp offset by R along its normal; resting on the flat top
    assert rows[0]["height"] == 0.0
    assert rows[1]["height"] == pytest.approx(0.3 * (math.sqrt(1 + b * b) - 1), abs=1e-15)
    assert rows[2]["height"] == pytest.approx(0.06, abs=1e-15)


def test_patch_rows_are_the_mean_over_the_contact_length(capsys):
    code, out, _ = run(capsys, "effective-road", "--bump", "trapezoid:0.45:0.06", "--tyre",
                       "patch:0.2", "--position=-0.3,-0.05,0.1,0.25", "--format", "json")
    assert code == 0
    got = [r["height"] for r in json.loads(out)]
    # window [-0.15, 0.05]: a triangle of the ramp; [0, 0.2]: the whole ramp and 0.05 of
    # the top; [0.15, 0.35]: the top and 0.05 of the ramp down, from 0.06 to 0.04
    want = [0.0, 0.5 * 0.05 * 0.02 / 0.2, (0.5 * 0.15 * 0.06 + 0.05 * 0.06) / 0.2,
            (0.15 * 0.06 + 0.05 * 0.05) / 0.2]
    assert got == pytest.approx(want, abs=1e-16)


def test_point_tyre_rows_are_the_bump(capsys):
    code, out, _ = run(capsys, "effective-road", "--bump", "versed-sine:0.5:0.05", "--tyre",
                       "point", "--position", "0.125,0.25,0.6", "--format", "json")
    assert code == 0
    assert [r["height"] for r in json.loads(out)] == pytest.approx([0.025, 0.05, 0.0],
                                                                   abs=1e-16)


def test_csv_table_and_start_stop_n(capsys):
    code, out, _ = run(capsys, "effective-road", "--bump", "versed-sine:0.5:0.05", "--tyre",
                       "disc:0.3", "--position", "0.1:0.4:4", "--format", "csv")
    assert code == 0
    lines = out.splitlines()
    assert lines[0] == "position,height" and len(lines) == 5
    x = np.geomspace(0.1, 0.4, 4)
    assert [float(c.split(",")[0]) for c in lines[1:]] == x.tolist()
    code, out, _ = run(capsys, "effective-road", "--bump", "versed-sine:0.5:0.05", "--tyre",
                       "disc:0.3", "--position=-0.3,0.1")
    assert code == 0
    head, *body = out.splitlines()
    assert head.split() == ["position", "height"] and len(body) == 2


@pytest.mark.parametrize("args, needle", [
    (["--tyre", "disc:0"], "`--tyre` 'disc:0': radius must be > 0"),
    (["--tyre", "disc:-0.3"], "`--tyre` 'disc:-0.3': radius must be > 0"),
    (["--tyre", "patch:0"], "`--tyre` 'patch:0': length must be > 0"),
    (["--tyre", "wheel:0.3"], "`--tyre`: unknown kind 'wheel' in 'wheel:0.3'"),
    (["--tyre", "disc"], "`--tyre`: expected disc:RADIUS (metres), got 'disc'"),
    (["--tyre", "disc:0.3:2"], "`--tyre`: expected disc:RADIUS"),
    (["--tyre", "disc:x"], "radius must be a number in metres, got 'x'"),
    (["--tyre", "disc:0.3", "--bump", "cone:1:1"], "`--bump`: unknown shape 'cone'"),
    (["--tyre", "disc:0.3", "--position", "a,b"], "`--position`"),
    (["--tyre", "disc:0.3", "--position", "inf"], "`--position`: must be finite"),
])
def test_bad_input_is_one_line_exit_2(capsys, args, needle):
    base = {"--bump": "trapezoid:0.45:0.06", "--position": "0.1"}
    for k, val in zip(args[::2], args[1::2], strict=True):
        base[k] = val
    argv = ["effective-road", *[a for kv in base.items() for a in kv]]
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == ""
    assert err.count("\n") == 1 and err.startswith("suspension-ctrl: error: "), err
    assert needle in err, err


def test_tyre_is_required(capsys):
    code, _, err = run(capsys, "effective-road", "--bump", "trapezoid:0.45:0.06",
                       "--position", "0.1")
    assert code == 2 and "--tyre" in err and err.count("\n") == 1


def _peaks(capsys, *args, fmt="json"):
    code, out, err = run(capsys, "peaks", *args, "--format", fmt)
    assert code == 0 and err == "", err
    return out


@pytest.mark.parametrize("bump", ["versed-sine:0.45:0.06", "trapezoid:0.1:0.03"])
def test_peaks_point_tyre_is_todays_rows(capsys, tmp_path, bump):
    path = write(tmp_path, QC)
    hyb = write(tmp_path, {**QC, "suspension_damping": {
        "jounce-rebound": {"rebound": 1500.0, "alpha": 0.3}}}, "hyb.json")
    for model in (path, hyb):
        for fmt in ("json", "csv"):
            args = ("--model", model, "--bump", bump, "--speed", "2,7")
            assert _peaks(capsys, *args, "--tyre", "point", fmt=fmt) == _peaks(
                capsys, *args, fmt=fmt)


def _qc_over_the_envelope(bump: TrapezoidBump, tyre: str, speed: float) -> dict:
    """Peaks and their times (from the wheel centre at the bump's start) of the quarter
    car driven by the exact effective road, from DOP853 on its own equations."""
    ms, mu, ks, cs, kt = (QC[k] for k in ("sprung_mass", "unsprung_mass",
                                           "suspension_stiffness", "suspension_damping",
                                           "tyre_stiffness"))
    radius = 0.3
    b = bump.height / bump.ramp
    touch = radius * (1 - math.sqrt(1 + b * b)) / b  # the disc meets the ramp

    def road(t):
        return float(effective_height(bump, tyre, speed * t))

    def rhs(t, x):
        xs, vs, xu, vu = x
        fs = ks * (xs - xu) + cs * (vs - vu)
        return [vs, -fs / ms, vu, (fs + kt * (road(t) - xu)) / mu]

    def outputs(t, x):
        xs, vs, xu, vu = x
        fs = ks * (xs - xu) + cs * (vs - vu)
        return np.array([-fs / ms, (fs + kt * (road(t) - xu)) / mu, xs - xu,
                         kt * (road(t) - xu), xs])

    # the envelope has kinks where the disc meets and leaves the bump
    edges = [touch / speed, (bump.length - touch) / speed, 1.5]
    x0 = np.zeros(4)
    best, when = np.zeros(5), np.zeros(5)
    for a, c in zip(edges[:-1], edges[1:], strict=True):
        sol = solve_ivp(rhs, (a, c), x0, method="DOP853", rtol=1e-11, atol=1e-13,
                        dense_output=True)
        t = np.linspace(a, c, 1501)
        q = np.array([outputs(tt, sol.sol(tt)) for tt in t]).T
        for j in range(5):
            i = int(np.argmax(np.abs(q[j])))
            lo, hi = t[max(i - 1, 0)], t[min(i + 1, t.size - 1)]
            res = minimize_scalar(lambda tt, j=j, sol=sol: -abs(outputs(tt, sol.sol(tt))[j]),
                                  bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-10})
            for val, tt in ((abs(q[j][i]), t[i]), (-res.fun, res.x)):
                if val > best[j]:
                    best[j], when[j] = val, tt
        x0 = sol.y[:, -1]
    return {q: (best[j], when[j]) for j, q in enumerate(QC_KEYS)}


def test_peaks_disc_tyre_is_dop853_over_the_exact_envelope(capsys, tmp_path):
    path = write(tmp_path, QC)
    bump, speed = TrapezoidBump(0.1, 0.03, 0.1 / 3), 3.0
    row = json.loads(_peaks(capsys, "--model", path, "--bump", "trapezoid:0.1:0.03",
                            "--speed", speed, "--tyre", "disc:0.3"))[0]
    want = _qc_over_the_envelope(bump, "disc:0.3", speed)
    for q in QC_KEYS:
        peak, t = want[q]
        # the sampled road is within 1e-6 of the bump's height of the envelope
        assert row[f"peak_{q}"] == pytest.approx(peak, rel=3e-6), q
        assert row[f"peak_time_{q}"] == pytest.approx(t, abs=1e-5), q


def test_peaks_disc_tyre_is_the_library_and_softens_a_short_bump(capsys, tmp_path):
    path = write(tmp_path, QC)
    speeds = [2.0, 3.0, 4.0]
    args = ("--model", path, "--bump", "trapezoid:0.1:0.03", "--speed", "2,3,4")
    disc = json.loads(_peaks(capsys, *args, "--tyre", "disc:0.3"))
    point = json.loads(_peaks(capsys, *args))
    for d, p in zip(disc, point, strict=True):
        # the disc rounds the short bump off: the wheel is kicked less hard
        assert d["peak_wheel_acceleration"] < 0.6 * p["peak_wheel_acceleration"]
        assert d["peak_tyre_force"] < p["peak_tyre_force"]
    eff = effective_road(TrapezoidBump(0.1, 0.03), "disc:0.3")
    model = load_model(path).model
    sp, res = peaks_sweep(model, eff.profile, speeds)
    for i, row in enumerate(disc):
        for q in QC_KEYS:
            assert row[f"peak_{q}"] == res.columns[f"peak_{q}"][i], q
            assert row[f"peak_time_{q}"] == res.columns[f"peak_time_{q}"][i] + eff.offset / sp[i]


def test_peaks_patch_tyre_on_a_nonlinear_model(capsys, tmp_path):
    hyb = write(tmp_path, {**QC, "suspension_damping": {
        "jounce-rebound": {"rebound": 1500.0, "alpha": 0.3}}})
    args = ("--model", hyb, "--bump", "versed-sine:0.2:0.03", "--speed", "3")
    patch = json.loads(_peaks(capsys, *args, "--tyre", "patch:0.15"))[0]
    point = json.loads(_peaks(capsys, *args))[0]
    assert patch["status"] == "ok"
    assert patch["peak_wheel_acceleration"] < point["peak_wheel_acceleration"]


@pytest.mark.parametrize("tyre, needle", [
    ("disc:0", "`--tyre` 'disc:0': radius must be > 0"),
    ("patch:-1", "`--tyre` 'patch:-1': length must be > 0"),
    ("blob", "`--tyre`: unknown kind 'blob'"),
])
def test_peaks_bad_tyre(capsys, tmp_path, tyre, needle):
    code, out, err = run(capsys, "peaks", "--model", write(tmp_path, QC), "--bump",
                         "trapezoid:0.1:0.03", "--speed", "3", "--tyre", tyre)
    assert code == 2 and out == "" and err.count("\n") == 1 and needle in err, err


def test_peaks_sdof_form_refuses_a_finite_tyre_and_takes_point(capsys):
    sdof = ("--mass", 300, "--stiffness", 1.7e4, "--damping", 1400, "--height", 0.05,
            "--length", 0.5, "--speed", "5")
    code, out, err = run(capsys, "peaks", *sdof, "--tyre", "disc:0.3")
    assert code == 2 and out == "" and err.count("\n") == 1
    assert "`--tyre` 'disc:0.3': only with --model" in err
    assert _peaks(capsys, *sdof, "--tyre", "point") == _peaks(capsys, *sdof)
