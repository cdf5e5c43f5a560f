"""``suspension-ctrl control``: rows, the event-driven reference, sliding, bad input."""

import json

import pytest

from tests.cli_helpers import run, write
from tests.test_control_laws import C_MAX, C_MIN, CS, KS, KT, MS, MU, quarter_car_reference

QC = {"type": "quarter-car", "sprung_mass": MS, "unsprung_mass": MU,
      "suspension_stiffness": KS, "suspension_damping": CS, "tyre_stiffness": KT}
SDOF = {"type": "sdof", "mass": 300.0, "stiffness": 2.0e4, "damping": 1500.0}
BASE = ("--bump", "versed-sine:0.5:0.05", "--damping-min", C_MIN, "--damping-max", C_MAX)


def test_rows_are_the_peaks_with_the_law_and_its_switches(tmp_path, capsys):
    path = write(tmp_path, QC)
    code, out, err = run(capsys, "control", "--law", "skyhook", "--model", path,
                         "--speed", "2", *BASE, "--format", "json")
    assert code == 0 and err == ""
    row = json.loads(out)[0]
    outputs = ("body_acceleration", "wheel_acceleration", "suspension_travel", "tyre_force",
               "body_displacement")
    assert list(row) == ["speed", *(f"{p}_{o}" for o in outputs
                                    for p in ("peak", "peak_time")),
                         "law", "switches", "switches_on_bump", "sliding", "status"]
    assert row["law"] == "skyhook" and row["sliding"] is False and row["status"] == "ok"
    switches, peaks = quarter_car_reference("skyhook", 2.0, t_end=0.6)
    assert row["peak_body_acceleration"] == pytest.approx(peaks["body_acceleration"],
                                                          rel=1e-9)
    # on the bump (0.25 s at 2 m/s): the reference's changes of c
    assert row["switches_on_bump"] == int((switches <= 0.25).sum())
    assert row["switches"] >= row["switches_on_bump"] >= 1


def test_the_sdof_skyhook_slides_and_says_so(tmp_path, capsys):
    path = write(tmp_path, SDOF)
    code, out, _ = run(capsys, "control", "--law", "skyhook", "--model", path, "--speed",
                       "3", *BASE, "--format", "json")
    assert code == 0
    row = json.loads(out)[0]
    assert row["sliding"] is True and row["peak_acceleration"] > 0


@pytest.mark.parametrize(("args", "needle"), [
    (("--law", "add"), "--law"),
    (("--law", "skyhook", "--damping-min", "3000", "--damping-max", "300"),
     "--damping-min"),
    (("--law", "skyhook", "--damping-min", "-1"), "--damping-min"),
    (("--law", "skyhook", "--gain", "0.3"), "--gain"),
    (("--law", "hybrid", "--gain", "1.5"), "--gain"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, needle):
    path = write(tmp_path, QC)
    opts = dict(zip(BASE[::2], BASE[1::2], strict=True))
    opts.update(dict(zip(args[2::2], args[3::2], strict=True)))
    flat = [x for kv in opts.items() for x in kv]
    code, out, err = run(capsys, "control", *args[:2], "--model", path, "--speed", "2",
                         *flat)
    lines = err.strip().splitlines()
    assert code == 2 and out == ""
    assert len(lines) == 1 and lines[0].startswith("suspension-ctrl: error: ")
    assert needle in lines[0]


def test_a_law_the_model_cannot_take_is_refused(tmp_path, capsys):
    path = write(tmp_path, SDOF)
    code, _, err = run(capsys, "control", "--law", "groundhook", "--model", path,
                       "--speed", "2", *BASE)
    assert code == 2 and "not defined on the SDOF" in err
    nodamper = {"type": "state-space", "A": [[0, 1], [-100, -2]], "B": [[0], [100]],
                "C": [[1, 0]], "D": [[0]], "wheel_positions": [0.0], "outputs": ["x"],
                "inputs": [{"wheel": 0, "signal": "displacement"}]}
    path = write(tmp_path, nodamper, "ss.json")
    code, _, err = run(capsys, "control", "--law", "skyhook", "--model", path,
                       "--speed", "2", *BASE)
    assert code == 2 and "no damper" in err
