"""Damper rig: simulated harmonic tests, rig records on disk, the fit-damper pipeline."""

import hashlib
import json
import math

import numpy as np
import pytest

from suspension_ctrl import hybrid
from suspension_ctrl.cli import main
from suspension_ctrl.data import example_path
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.measurements.rig import (
    Lag,
    SeriesStiffness,
    fit_records,
    harmonic_test,
    read_rig_csv,
    velocity_from_displacement,
)

EXAMPLE = example_path("rig")
THESIS_BREAKS = np.array([-0.12, 0.0, 0.17])
THESIS_SLOPES = np.array([400.0, 1900.0, 5100.0, 1500.0])


def thesis_force(v):
    """Eq. 4.4 written out region by region (N from m/s)."""
    v = np.asarray(v, float)
    return np.select(
        [v < -0.12, v < 0.0, v < 0.17],
        [1900 * -0.12 + 400 * (v + 0.12), 1900 * v, 5100 * v],
        5100 * 0.17 + 1500 * (v - 0.17),
    )


# --- simulated tests ---------------------------------------------------------------


def test_linear_damper_traces_the_ellipse():
    c, amp, f = 2500.0, 0.02, 1.5
    rec = harmonic_test(hybrid.LinearDamper(c), amp, f)
    w = 2 * math.pi * f
    lhs = (rec.displacement / amp) ** 2 + (rec.force / (c * amp * w)) ** 2
    assert np.max(np.abs(lhs - 1.0)) <= 1e-12


def test_piecewise_damper_force_is_the_curve():
    amp, f = 0.03, 4.0
    rec = harmonic_test(hybrid.PiecewiseLinearDamper.thesis_fitted(), amp, f)
    w = 2 * math.pi * f
    vel = amp * w * np.cos(w * rec.time)
    assert np.max(np.abs(rec.force - thesis_force(vel))) <= 1e-9


@pytest.mark.parametrize(("c", "k", "f"), [(2000.0, 1e5, 2.0), (5000.0, 4e5, 3.0)])
def test_series_stiffness_is_a_maxwell_element(c, k, f):
    amp = 0.02
    rec = harmonic_test(hybrid.LinearDamper(c), amp, f, hysteresis=SeriesStiffness(k))
    w = 2 * math.pi * f
    # the record starts after one settling cycle, so its phase is that of t + 1/f
    expected = (amp * w * (c / (1 + 1j * w * c / k)) * np.exp(1j * w * (rec.time + 1 / f))).real
    assert np.max(np.abs(rec.force - expected)) <= 1e-5 * np.max(np.abs(expected))


def test_lag_is_first_order():
    c, tau, amp, f = 3000.0, 0.01, 0.02, 2.0
    rec = harmonic_test(hybrid.LinearDamper(c), amp, f, hysteresis=Lag(tau))
    w = 2 * math.pi * f
    expected = (amp * w * c / (1 + 1j * w * tau) * np.exp(1j * w * (rec.time + 1 / f))).real
    assert np.max(np.abs(rec.force - expected)) <= 1e-5 * np.max(np.abs(expected))


def test_velocity_from_displacement_of_a_sine():
    amp, f = 0.03, 2.0
    t = np.arange(2001) / 1000.0
    w = 2 * math.pi * f
    vel = velocity_from_displacement(t, amp * np.sin(w * t))
    inner = slice(50, -50)
    assert np.max(np.abs(vel[inner] - amp * w * np.cos(w * t[inner]))) <= 1e-6 * amp * w


def test_noise_is_seeded():
    d = hybrid.JounceRebound(2000.0, 0.5)
    a = harmonic_test(d, 0.02, 1.0, force_noise=10.0, seed=3)
    b = harmonic_test(d, 0.02, 1.0, force_noise=10.0, seed=3)
    clean = harmonic_test(d, 0.02, 1.0)
    assert np.array_equal(a.force, b.force)
    assert 8.0 < np.std(a.force - clean.force) < 12.0


def test_bad_test_parameters():
    d = hybrid.LinearDamper(1000.0)
    for kwargs, name in (({"amplitude": -1.0, "frequency": 1.0}, "amplitude"),
                         ({"amplitude": 0.01, "frequency": 0.0}, "frequency"),
                         ({"amplitude": 0.01, "frequency": 1.0, "cycles": 0}, "cycles"),
                         ({"amplitude": 0.01, "frequency": 1.0, "force_noise": -1},
                          "force_noise")):
        with pytest.raises(ParameterError, match=f"`{name}`"):
            harmonic_test(d, **kwargs)
    with pytest.raises(ParameterError, match="`damper`"):
        harmonic_test("not a damper", 0.01, 1.0)
    with pytest.raises(ParameterError, match="`hysteresis`"):
        harmonic_test(hybrid.ForceLaw(lambda d, v, t: v), 0.01, 1.0, hysteresis=Lag(0.01))


def test_force_law_on_the_rig():
    # a damper with a displacement-dependent (position-sensitive) force, written out
    amp, f = 0.02, 2.0
    rec = harmonic_test(hybrid.ForceLaw(lambda d, v, t: 1000.0 * v * (1 + 10 * d * d)),
                        amp, f)
    w = 2 * math.pi * f
    x, vel = amp * np.sin(w * rec.time), amp * w * np.cos(w * rec.time)
    assert np.max(np.abs(rec.force - 1000.0 * vel * (1 + 10 * x * x))) <= 1e-9


# --- files -------------------------------------------------------------------------


def _write(path, text):
    path.write_text(text)
    return path


def _digest(path):
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_csv_round_trip_in_other_units(tmp_path):
    rec = harmonic_test(hybrid.PiecewiseLinearDamper.thesis_fitted(), 0.03, 2.0)
    path = rec.to_csv(tmp_path / "r.csv", displacement_unit="m", force_unit="kN")
    assert path.read_text().splitlines()[0] == "time [s],displacement [m],force [kN]"
    back = read_rig_csv(path)
    assert np.allclose(back.displacement, rec.displacement, atol=1e-6, rtol=0)
    assert np.allclose(back.force, rec.force, atol=1e-1, rtol=0)  # 4 decimals of kN


def test_columns_and_units_from_arguments(tmp_path):
    path = _write(tmp_path / "r.csv", "t,x,F\n" + "".join(
        f"{i * 0.01},{math.sin(i * 0.1)},{2 * math.cos(i * 0.1)}\n" for i in range(50)))
    rec = read_rig_csv(path, columns={"time": "t", "displacement": "x", "force": "F"},
                       displacement_unit="m", force_unit="kN")
    assert rec.displacement[10] == pytest.approx(math.sin(1.0))
    assert rec.force[10] == pytest.approx(2000 * math.cos(1.0))
    rec_mm = read_rig_csv(path, columns={"time": "t", "displacement": "x", "force": "F"})
    assert rec_mm.displacement[10] == pytest.approx(1e-3 * math.sin(1.0))  # mm by default


BAD_FILES = {
    "missing column": ("time,displacement\n" + "0,1\n" * 30, "missing column 'force'"),
    "not a number": ("time,displacement,force\n" + "".join(
        f"{i},1,{'abc' if i == 5 else 2}\n" for i in range(30)), "line 7.*not a number"),
    "NaN gap": ("time,displacement,force\n" + "".join(
        f"{i},1,{'' if i == 9 else 2}\n" for i in range(30)), "line 11.*missing value"),
    "nan text": ("time,displacement,force\n" + "".join(
        f"{i},1,{'nan' if i == 9 else 2}\n" for i in range(30)), "line 11.*missing value"),
    "time backwards": ("time,displacement,force\n" + "".join(
        f"{i if i != 12 else 3},1,2\n" for i in range(30)), "time does not increase"),
    "wrong unit": ("time,displacement [in],force\n" + "0,1,2\n" * 30, "unit 'in'"),
    "too few rows": ("time,displacement,force\n" + "".join(
        f"{i},1,2\n" for i in range(5)), "at least 20"),
    "empty": ("", "empty"),
}


@pytest.mark.parametrize("case", sorted(BAD_FILES))
def test_malformed_files_give_one_clear_error_and_stay_untouched(tmp_path, case, capsys):
    text, message = BAD_FILES[case]
    path = _write(tmp_path / "bad.csv", text)
    before = _digest(path)
    with pytest.raises(ParameterError, match=message):
        read_rig_csv(path)
    assert main(["fit-damper", str(path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("suspension-ctrl: error: ")
    assert _digest(path) == before


def test_unit_argument_disagreeing_with_the_header(tmp_path):
    path = _write(tmp_path / "r.csv", "time,displacement [m],force\n" + "0,1,2\n" * 30)
    with pytest.raises(ParameterError, match="displacement_unit='mm'"):
        read_rig_csv(path, displacement_unit="mm")


def test_missing_file():
    with pytest.raises(ParameterError, match="`path`"):
        read_rig_csv("/nonexistent/rig.csv")


# --- the shipped example and the fit ----------------------------------------------


def test_example_records_are_what_the_script_writes(tmp_path):
    from suspension_ctrl.data import make_rig_data

    written = make_rig_data.write(tmp_path)
    assert len(written) == 4
    for path in written:
        committed = EXAMPLE / path.name
        a, b = read_rig_csv(path), read_rig_csv(committed)
        assert np.array_equal(a.time, b.time)
        assert np.max(np.abs(a.displacement - b.displacement)) <= 2e-9  # m
        assert np.max(np.abs(a.force - b.force)) <= 2e-4  # N


def _example_records():
    return [read_rig_csv(p) for p in sorted(EXAMPLE.glob("rig_*.csv"))]


def test_fit_recovers_the_thesis_damper_from_the_example():
    fit = fit_records(_example_records(), regions_per_side=2)
    rig = fit.in_rig_units()
    # stated tolerances: breakpoints within 10 mm/s, coefficients within 5 %
    assert np.max(np.abs(np.array(rig["breakpoints"]) - 1e3 * THESIS_BREAKS)) <= 10.0
    assert np.max(np.abs(np.array(rig["coefficients"]) / (1e-3 * THESIS_SLOPES) - 1)) <= 0.05


def test_fit_damper_cli_json(capsys):
    files = [str(p) for p in sorted(EXAMPLE.glob("rig_*.csv"))]
    assert main(["fit-damper", *files, "--format", "json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"breakpoints", "coefficients", "units", "rms_residual"} <= set(out)
    assert out["units"] == {"velocity": "mm/s", "coefficient": "N s/mm"}
    assert len(out["coefficients"]) == len(out["breakpoints"]) + 1
    assert np.max(np.abs(np.array(out["breakpoints"]) - 1e3 * THESIS_BREAKS)) <= 10.0
    assert np.max(np.abs(np.array(out["coefficients"]) / (1e-3 * THESIS_SLOPES) - 1)) <= 0.05
    # the residual is the noise and the hysteresis, not a misfit: a few tens of newtons
    assert 10.0 < out["rms_residual"] < 60.0


def test_fit_damper_cli_columns_and_units(tmp_path, capsys):
    rec = harmonic_test(hybrid.JounceRebound(2400.0, 1 / 3), 0.03, 3.0)
    src = rec.to_csv(tmp_path / "a.csv", displacement_unit="m", force_unit="kN")
    text = src.read_text().splitlines()
    text[0] = "t,x,F"
    path = _write(tmp_path / "b.csv", "\n".join(text) + "\n")
    code = main(["fit-damper", str(path), "--columns", "time=t,displacement=x,force=F",
                 "--displacement-unit", "m", "--force-unit", "kN",
                 "--regions-per-side", "1"])
    out = json.loads(capsys.readouterr().out)
    assert code == 0
    assert out["breakpoints"] == [0.0]
    assert out["coefficients"] == pytest.approx([0.8, 2.4], rel=2e-3)


def test_fitted_damper_behaves_as_one_built_by_hand():
    fit = fit_records(_example_records(), regions_per_side=2)
    by_hand = hybrid.PiecewiseLinearDamper(tuple(fit.breakpoints), tuple(fit.coefficients))
    car = hybrid_sdof()
    from suspension_ctrl.roads.profiles import VersedSineBump

    bump = VersedSineBump(0.06, 0.45)
    a = hybrid.bump_response(car, fit.damper, bump, 3.0)
    b = hybrid.bump_response(car, by_hand, bump, 3.0)
    assert a.peaks == b.peaks
    assert np.array_equal(a.switch_times, b.switch_times)


def hybrid_sdof():
    from suspension_ctrl.models.sdof import SDOF

    return SDOF.from_physical(300.0, 2.0e4, 0.0)


def test_header_variants_and_unreadable_files(tmp_path):
    body = "".join(f"{i * 0.01},{math.sin(i * 0.3)},{math.cos(i * 0.3)}\n" for i in range(40))
    bom = tmp_path / "bom.csv"
    bom.write_bytes("\ufefftime,displacement,force\n".encode() + body.encode())
    upper = _write(tmp_path / "upper.csv", "Time [s],Displacement [mm],Force [N]\n" + body)
    for path in (bom, upper):
        rec = read_rig_csv(path)
        assert rec.force[3] == pytest.approx(math.cos(0.9))
    binary = tmp_path / "binary.csv"
    binary.write_bytes(b"\xff\xfe\x00\x01" * 50)
    with pytest.raises(ParameterError, match="not a text"):
        read_rig_csv(binary)
    with pytest.raises(ParameterError, match="is a directory"):
        read_rig_csv(tmp_path)
