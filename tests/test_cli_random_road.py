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
    (("--class", "B", "--speed", "10", "--waviness", "0"), "--waviness"),
])
def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, args, needle):
    path = write(tmp_path, QC)
    code, out, err = run(capsys, "random-road", "--model", path, *args)
    lines = err.strip().splitlines()
    assert code == 2 and out == ""
    assert len(lines) == 1 and lines[0].startswith("suspension-ctrl: error: ")
    assert needle in lines[0]


def test_any_waviness_against_the_test_own_spectral_integral(tmp_path, capsys):
    """w = 3: the body's weighted and unweighted r.m.s. against quad of |H|^2 Gd(f/V)/V
    over f (the weighting's analogue response times the car's)."""
    import math

    import numpy as np
    from scipy.integrate import quad

    from suspension_ctrl.comfort.weighting import weighting_response
    from suspension_ctrl.models.quarter_car import QuarterCar

    path = write(tmp_path, QC)
    code, out, err = run(capsys, "random-road", "--model", path, "--roughness", "1e-4",
                         "--waviness", "3", "--speed", "15", "--format", "json")
    assert code == 0
    row = json.loads(out)[0]
    assert row["waviness"] == 3.0 and row["class"] == "B"
    assert "rms_body_displacement" not in row and "rms_body_displacement" in err
    model = QuarterCar(*(QC[k] for k in ("sprung_mass", "unsprung_mass",
                                         "suspension_stiffness", "suspension_damping",
                                         "tyre_stiffness"))).model()
    a, b, c, d = model.road_matrices()
    j = model.output_index("body_acceleration")

    def g(f, weighted):
        s = 2j * math.pi * f
        h = c[j] @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b[:, 0]) + d[j, 0]
        if weighted:
            h = h * weighting_response("Wk", f)
        return abs(h) ** 2 * 1e-4 * (f / (0.1 * 15.0)) ** -3.0 / 15.0

    edges = np.concatenate([np.geomspace(1e-6, 1.0, 13), np.geomspace(1.0, 1e5, 41)[1:]])
    for key, weighted in (("rms_body_acceleration", False),
                          ("weighted_rms_body_acceleration", True)):
        want = math.sqrt(sum(quad(g, lo, hi, args=(weighted,), epsabs=0, epsrel=1e-11,
                                  limit=200)[0] for lo, hi in zip(edges[:-1], edges[1:],
                                                                  strict=True)))
        assert row[key] == pytest.approx(want, rel=1e-7), key
