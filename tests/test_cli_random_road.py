"""``suspension-ctrl random-road``: the contract's rows, the closed form, bad input."""

import json
import math

import pytest

from tests.cli_helpers import run, write

MS, MU, KS, CS, KT = 300.0, 35.0, 2.0e4, 1500.0, 2.0e5
QC = {"type": "quarter-car", "sprung_mass": MS, "unsprung_mass": MU,
      "suspension_stiffness": KS, "suspension_damping": CS, "tyre_stiffness": KT}


def test_rows_keys_and_the_closed_form(tmp_path, capsys):
    path = write(tmp_path, QC)
    before = path.read_bytes()
    code, out, err = run(capsys, "random-road", "--model", path, "--class", "D", "--speed",
                         "10,25", "--format", "json")
    assert code == 0 and path.read_bytes() == before
    rows = json.loads(out)
    assert [r["speed"] for r in rows] == [10.0, 25.0]
    assert list(rows[0]) == ["speed", "class", "roughness", "waviness",
                             "rms_body_acceleration", "rms_wheel_acceleration",
                             "rms_suspension_travel", "rms_tyre_force",
                             "weighted_rms_body_acceleration"]
    for row in rows:
        assert row["class"] == "D" and row["roughness"] == pytest.approx(1024e-6)
        assert row["waviness"] == 2.0
        q = 2 * math.pi**2 * 1024e-6 * 0.1**2 * row["speed"]
        want = math.sqrt(q * (CS**2 * KT + KS**2 * (MS + MU)) / (2 * CS * MS**2))
        assert row["rms_body_acceleration"] == pytest.approx(want, rel=1e-12)
        assert 0 < row["weighted_rms_body_acceleration"] < row["rms_body_acceleration"]
    # the body's height follows the road's: no key, the reason on stderr
    assert "rms_body_displacement" not in rows[0]
    assert "rms_body_displacement left out" in err and "static gain" in err


def test_roughness_names_its_class(tmp_path, capsys):
    path = write(tmp_path, QC)
    code, out, _ = run(capsys, "random-road", "--model", path, "--roughness", "3e-4",
                       "--speed", "15", "--format", "json")
    row = json.loads(out)[0]
    assert code == 0 and row["class"] == "C" and row["roughness"] == 3e-4


@pytest.mark.parametrize(("args", "needle"), [
    (("--class", "J", "--speed", "10"), "class"),
    (("--roughness", "-1", "--speed", "10"), "--roughness"),
    (("--roughness", "abc", "--speed", "10"), "--roughness"),
    (("--class", "B", "--speed", "0"), "--speed"),
    (("--class", "B", "--speed", "10", "--waviness", "2.5"), "--waviness"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, needle):
    path = write(tmp_path, QC)
    code, out, err = run(capsys, "random-road", "--model", path, *args)
    lines = err.strip().splitlines()
    assert code == 2 and out == ""
    assert len(lines) == 1 and lines[0].startswith("suspension-ctrl: error: ")
    assert needle in lines[0]
