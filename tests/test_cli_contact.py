"""``peaks --model MODEL.json --contact unilateral``: keys, values and bad input.

Independent answers: the quarter car with a tyre that never pulls, integrated by DOP853
with contact events on its own equations (``tests/unilateral_reference.py``).
"""

from __future__ import annotations

import json

import pytest

from tests import unilateral_reference as ref
from tests.cli_helpers import run

QC = {"type": "quarter-car", "sprung_mass": 250.0, "unsprung_mass": 35.0,
      "suspension_stiffness": 16000.0, "suspension_damping": 1000.0,
      "tyre_stiffness": 160000.0}
CONTACT_KEYS = {"lift_off", "lift_offs", "airborne_time", "min_contact_force"}


@pytest.fixture
def model(tmp_path):
    path = tmp_path / "qc.json"
    path.write_text(json.dumps(QC))
    return path


def test_rows_carry_the_flights_of_the_reference(capsys, model):
    code, out, err = run(capsys, "peaks", "--model", model, "--bump", "versed-sine:0.45:0.06",
                         "--speed", "2,8", "--contact", "unilateral", "--format", "json")
    assert code == 0 and err == ""
    slow, fast = json.loads(out)
    for row in (slow, fast):
        assert CONTACT_KEYS <= set(row) and row["status"] == "ok"
    assert slow["lift_off"] is False and slow["lift_offs"] == 0
    assert slow["airborne_time"] == 0.0 and slow["min_contact_force"] > 0
    assert fast["lift_off"] is True and fast["lift_offs"] == 1
    assert fast["min_contact_force"] == 0.0
    ms, mu, ks, cs, kt = (QC[k] for k in ("sprung_mass", "unsprung_mass",
                                           "suspension_stiffness", "suspension_damping",
                                           "tyre_stiffness"))
    y, kinks = ref.road("versed-sine", 0.45, 0.06, 8.0)
    pieces, (ups, downs), w_load = ref.simulate(ms, mu, ks, cs, kt, 9.81, y, kinks, 1.5)
    assert fast["airborne_time"] == pytest.approx(downs[0] - ups[0], abs=1e-10)
    peaks, _ = ref.peaks(pieces, ms, mu, ks, cs, kt, w_load, y)
    assert fast["peak_body_acceleration"] == pytest.approx(peaks[0], rel=1e-9)
    assert fast["peak_wheel_acceleration"] == pytest.approx(peaks[1], rel=1e-9)
    assert fast["peak_suspension_travel"] == pytest.approx(peaks[2], rel=1e-9)
    # the dynamic tyre force reaches minus the static load in flight
    assert fast["peak_tyre_force"] >= w_load * (1 - 1e-12)


def test_without_contact_the_rows_are_todays(capsys, model):
    args = ["peaks", "--model", model, "--bump", "trapezoid:0.45:0.06", "--speed", "3,6",
            "--format", "json"]
    code, plain, _ = run(capsys, *args)
    code2, bil, _ = run(capsys, *args, "--contact", "bilateral")
    assert code == code2 == 0 and plain == bil
    assert not CONTACT_KEYS & set(json.loads(plain)[0])
    # below the lift-off speed unilateral contact changes no peak
    code, uni, _ = run(capsys, "peaks", "--model", model, "--bump", "trapezoid:0.45:0.06",
                       "--speed", "3", "--contact", "unilateral", "--format", "json")
    row_b, row_u = json.loads(plain)[0], json.loads(uni)[0]
    for key, val in row_b.items():
        if key.startswith("peak_") and not key.startswith("peak_time"):
            assert row_u[key] == pytest.approx(val, rel=1e-12), key


def test_gravity_sets_the_static_load(capsys, model):
    base = ["peaks", "--model", model, "--bump", "trapezoid:0.45:0.06", "--speed", "3.25",
            "--contact", "unilateral", "--format", "json"]
    _, out, _ = run(capsys, *base)
    _, low, _ = run(capsys, *base, "--gravity", "2")
    earth, moon = json.loads(out)[0], json.loads(low)[0]
    assert earth["lift_off"] is False and moon["lift_off"] is True
    static = (QC["sprung_mass"] + QC["unsprung_mass"]) * 9.81
    assert 0 < earth["min_contact_force"] < static
    assert moon["min_contact_force"] == 0.0 and moon["airborne_time"] > 0


@pytest.mark.parametrize(("extra", "needle"), [
    (["--contact", "unilateral", "--gravity", "0"], "`--gravity`: must be > 0"),
    (["--contact", "unilateral", "--gravity", "-9.81"], "`--gravity`: must be > 0"),
    (["--gravity", "9.81"], "`--gravity`: only with --contact unilateral"),
])
def test_bad_gravity(capsys, model, extra, needle):
    code, out, err = run(capsys, "peaks", "--model", model, "--bump", "versed-sine:0.45:0.06",
                         "--speed", "5", *extra)
    assert code == 2 and out == ""
    assert err.startswith("suspension-ctrl: error: ") and needle in err
    assert len(err.strip().splitlines()) == 1


def test_contact_on_a_model_without_a_tyre(capsys, tmp_path):
    path = tmp_path / "sdof.json"
    path.write_text(json.dumps({"type": "sdof", "mass": 300.0, "stiffness": 2e4,
                                "damping": 1500.0}))
    code, out, err = run(capsys, "peaks", "--model", path, "--bump", "versed-sine:0.5:0.05",
                         "--speed", "5", "--contact", "unilateral")
    assert code == 2 and "has no tyre" in err and err.count("\n") == 1
    code, out, err = run(capsys, "peaks", "--mass", 300, "--stiffness", 2e4, "--damping",
                         1500, "--height", 0.05, "--length", 0.5, "--speed", 5,
                         "--contact", "unilateral")
    assert code == 2 and "no tyre" in err and err.count("\n") == 1
