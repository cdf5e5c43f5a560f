"""Model files (files.load_model) and python-control systems (models.from_control).

Expected values are written here from the equations of motion, never produced by the
code under test:

    ms xs'' = -ks (xs - xu) - cs (xs' - xu')
    mu xu'' =  ks (xs - xu) + cs (xs' - xu') + kt (y - xu)
"""

from __future__ import annotations

import copy
import importlib.util
import json
import os
import stat

import numpy as np
import pytest

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.files import load_model
from suspension_ctrl.hybrid import (
    JounceRebound,
    LinearDamper,
    PiecewiseLinearDamper,
    SwitchedAtBump,
)
from suspension_ctrl.models import QuarterCar, from_control
from suspension_ctrl.models.contract import RoadInput, as_model

MS, MU, KS, CS, KT = 250.0, 35.0, 16000.0, 1500.0, 160000.0

QC = {"type": "quarter-car", "sprung_mass": MS, "unsprung_mass": MU,
      "suspension_stiffness": KS, "suspension_damping": CS, "tyre_stiffness": KT}
SDOF_FILE = {"type": "sdof", "mass": 2.0, "stiffness": 800.0, "damping": 24.0}
AXLE_F = {"distance": 1.2, "unsprung_mass": 40.0, "suspension_stiffness": 30000.0,
          "suspension_damping": 2500.0, "tyre_stiffness": 200000.0}
AXLE_R = {"distance": 1.5, "unsprung_mass": 35.0, "suspension_stiffness": 25000.0,
          "suspension_damping": 2000.0, "tyre_stiffness": 180000.0}
HALF = {"type": "half-car", "sprung_mass": 1200.0, "pitch_inertia": 1800.0,
        "front": AXLE_F, "rear": AXLE_R}
# a base-excited SDOF (m = 1, k = 100, c = 4) driven by the road displacement and velocity
# of wheel 0 and the displacement of wheel 1, 2.5 m behind
SS = {"type": "state-space",
      "A": [[0, 1], [-100, -4]], "B": [[0, 0, 0], [100, 4, 0.5]],
      "C": [[1, 0], [-100, -4]], "D": [[0, 0, 0], [100, 4, 0.5]],
      "inputs": [{"wheel": 0, "signal": "displacement"}, {"wheel": 0, "signal": "velocity"},
                 {"wheel": 1, "signal": "displacement"}],
      "wheel_positions": [0.0, 2.5], "outputs": ["x", "x_ddot"],
      "states": ["x", "x_dot"], "units": ["m", "m/s^2"]}


def qc_hand_matrices(ms=MS, mu=MU, ks=KS, cs=CS, kt=KT):
    """States xs, xs', xu, xu'; input y; from the equations in the module docstring."""
    a = np.array([[0.0, 1.0, 0.0, 0.0],
                  [-ks / ms, -cs / ms, ks / ms, cs / ms],
                  [0.0, 0.0, 0.0, 1.0],
                  [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu]])
    b = np.array([[0.0], [0.0], [0.0], [kt / mu]])
    return a, b


def qc_body_acceleration_tf():
    """xs''/Y = kt (cs s^3 + ks s^2) / Delta, Delta = det of the 2x2 Laplace system."""
    num = [KT * CS, KT * KS, 0.0, 0.0]
    den = [MS * MU, CS * (MS + MU), MS * (KS + KT) + MU * KS, CS * KT, KS * KT]
    return num, den


def freq(a, b, c, d, s):
    """C (sI - A)^-1 B + D at the complex frequency s."""
    a = np.asarray(a, float)
    return np.asarray(c) @ np.linalg.solve(s * np.eye(a.shape[0]) - a, np.asarray(b)) + d


S_POINTS = [0.3j, 2.0 + 5.0j, 8.0j, 25.0j, -1.0 + 60.0j, 200.0j]


def write(tmp_path, obj, name="MODEL.json"):
    path = tmp_path / name
    path.write_text(obj if isinstance(obj, str) else json.dumps(obj))
    return path


# -- vehicles from files -------------------------------------------------------------
def test_quarter_car_file_has_the_hand_built_matrices(tmp_path):
    mf = load_model(write(tmp_path, QC))
    a, b = qc_hand_matrices()
    assert mf.model.states == ("xs", "xs_dot", "xu", "xu_dot")
    np.testing.assert_allclose(mf.model.a, a, rtol=1e-14, atol=0)
    np.testing.assert_allclose(mf.model.b[:, :1], b, rtol=1e-14, atol=0)
    assert mf.model.outputs == ("body_acceleration", "wheel_acceleration", "suspension_travel",
                                "tyre_force", "body_displacement")
    assert mf.vehicle == QuarterCar(MS, MU, KS, CS, KT)
    assert mf.dampers == {} and mf.linear
    assert mf.path == tmp_path / "MODEL.json"


def test_sdof_file_has_the_hand_built_matrices(tmp_path):
    mf = load_model(write(tmp_path, SDOF_FILE))
    m, k, c = 2.0, 800.0, 24.0
    np.testing.assert_allclose(mf.model.a, [[0, 1], [-k / m, -c / m]], rtol=1e-14)
    np.testing.assert_allclose(mf.model.b[:, :2], [[0, 0], [k / m, c / m]], rtol=1e-14)
    assert mf.model.outputs == ("acceleration", "displacement", "relative_displacement",
                                "relative_velocity")
    assert mf.vehicle.mass == m
    assert mf.vehicle.stiffness == pytest.approx(k, rel=1e-14)
    assert mf.vehicle.damping == pytest.approx(c, rel=1e-14)
    assert mf.linear and mf.dampers == {}


@pytest.mark.parametrize(("spec", "damper", "nominal", "linear"), [
    ({"linear": 1300.0}, LinearDamper(1300.0), 1300.0, True),
    ({"jounce-rebound": {"rebound": 1800.0, "alpha": 0.4}}, JounceRebound(1800.0, 0.4),
     1800.0, False),
    ({"switched": {"after": 1600.0, "alpha": 2.5}}, SwitchedAtBump(1600.0, 2.5), 1600.0, False),
    # zero velocity is a breakpoint: the region above it (rebound, 5100) is nominal
    ({"piecewise-linear": {"breakpoints": [-0.12, 0.0, 0.17],
                           "coefficients": [400.0, 1900.0, 5100.0, 1500.0]}},
     PiecewiseLinearDamper((-0.12, 0.0, 0.17), (400.0, 1900.0, 5100.0, 1500.0)), 5100.0, False),
    ({"piecewise-linear": {"breakpoints": [-0.1, 0.2], "coefficients": [300.0, 1200.0, 800.0]}},
     PiecewiseLinearDamper((-0.1, 0.2), (300.0, 1200.0, 800.0)), 1200.0, False),
])
def test_damper_objects_and_the_nominal_coefficient(tmp_path, spec, damper, nominal, linear):
    mf = load_model(write(tmp_path, {**QC, "suspension_damping": spec}))
    assert mf.dampers == {"suspension": damper}
    assert mf.linear is linear
    a, _ = qc_hand_matrices(cs=nominal)
    np.testing.assert_allclose(mf.model.a, a, rtol=1e-14)
    assert mf.vehicle.suspension_damping == nominal
    assert mf.model.dampers[0].coefficient == nominal


def test_sdof_file_with_a_damper_object(tmp_path):
    mf = load_model(write(tmp_path, {**SDOF_FILE,
                                     "damping": {"jounce-rebound": {"rebound": 30.0,
                                                                    "alpha": 0.5}}}))
    assert mf.dampers == {"suspension": JounceRebound(30.0, 0.5)}
    np.testing.assert_allclose(mf.model.a, [[0, 1], [-400.0, -15.0]], rtol=1e-14)


def test_half_car_file(tmp_path):
    pytest.importorskip("suspension_ctrl.models.half_car")
    from suspension_ctrl.models.half_car import Axle, HalfCar

    spec = copy.deepcopy(HALF)
    spec["rear"]["suspension_damping"] = {"switched": {"after": 2000.0, "alpha": 0.3}}
    mf = load_model(write(tmp_path, spec))
    assert mf.vehicle == HalfCar(1200.0, 1800.0,
                                 front=Axle(1.2, 40.0, 30000.0, 2500.0, 200000.0),
                                 rear=Axle(1.5, 35.0, 25000.0, 2000.0, 180000.0))
    assert mf.dampers == {"rear": SwitchedAtBump(2000.0, 0.3)} and not mf.linear
    # heave z, pitch t (nose up), wheels zf, zr; body at the axles z + a t and z - b t
    a_f, a_r = 1.2, -1.5
    m = np.diag([1200.0, 1800.0, 40.0, 35.0])
    k, c = np.zeros((4, 4)), np.zeros((4, 4))
    for i, (lever, ks, cs, kt) in enumerate([(a_f, 30000.0, 2500.0, 200000.0),
                                             (a_r, 25000.0, 2000.0, 180000.0)]):
        g = np.array([1.0, lever, 0.0, 0.0])
        g[2 + i] = -1.0
        k += ks * np.outer(g, g)
        c += cs * np.outer(g, g)
        k[2 + i, 2 + i] += kt
    mi = np.linalg.inv(m)
    a = np.block([[np.zeros((4, 4)), np.eye(4)], [-mi @ k, -mi @ c]])
    np.testing.assert_allclose(np.sort_complex(mf.model.poles()),
                               np.sort_complex(np.linalg.eigvals(a)), rtol=1e-9)
    assert mf.model.wheel_positions == pytest.approx((0.0, 2.7))


def test_state_space_file(tmp_path):
    mf = load_model(write(tmp_path, SS, "rig.json"))
    model = mf.model
    assert mf.vehicle is model and mf.dampers == {} and mf.linear
    np.testing.assert_array_equal(model.a, [[0, 1], [-100, -4]])
    np.testing.assert_array_equal(model.b, [[0, 0, 0], [100, 4, 0.5]])
    np.testing.assert_array_equal(model.d, [[0, 0, 0], [100, 4, 0.5]])
    assert model.inputs == (RoadInput(0, "displacement"), RoadInput(0, "velocity"),
                            RoadInput(1, "displacement"))
    assert model.wheel_positions == (0.0, 2.5)
    assert model.outputs == ("x", "x_ddot") and model.units == ("m", "m/s^2")
    assert model.states == ("x", "x_dot")
    # x/Y = 100 / (s^2 + 4 s + 100) from the displacement column
    for s in S_POINTS:
        assert freq(model.a, model.b, model.c, model.d, s)[0, 0] == pytest.approx(
            100.0 / (s**2 + 4 * s + 100), rel=1e-12)


def test_the_file_is_only_read(tmp_path):
    path = write(tmp_path, {**QC, "suspension_damping": {"linear": 900.0}})
    os.utime(path, ns=(1_000_000_000_000_000_000, 1_000_000_000_000_000_000))
    before, mtime = path.read_bytes(), path.stat().st_mtime_ns
    path.chmod(stat.S_IRUSR)
    try:
        load_model(path)
        load_model(str(path))
    finally:
        path.chmod(stat.S_IRUSR | stat.S_IWUSR)
    assert path.read_bytes() == before
    assert path.stat().st_mtime_ns == mtime


# -- bad files -----------------------------------------------------------------------
def _edit(base, *changes):
    obj = copy.deepcopy(base)
    for keys, value in changes:
        target = obj
        for key in keys[:-1]:
            target = target[key]
        if value is _DELETE:
            del target[keys[-1]]
        else:
            target[keys[-1]] = value
    return obj


_DELETE = object()

BAD = {
    "not-json": ('{"type": "sdof",\n  "mass": 1 "stiffness": 2}', "line 2, column 13"),
    "not-object": ([QC], "JSON object"),
    "no-type": (_edit(QC, (("type",), _DELETE)), "`type`"),
    "unknown-type": (_edit(QC, (("type",), "tricycle")), "'tricycle'"),
    "missing-key": (_edit(QC, (("tyre_stiffness",), _DELETE)), "`tyre_stiffness`"),
    "missing-axle-key": (_edit(HALF, (("front", "unsprung_mass"), _DELETE)),
                         "`front.unsprung_mass`"),
    "missing-axle": (_edit(HALF, (("rear",), _DELETE)), "`rear`"),
    "axle-not-object": (_edit(HALF, (("rear",), 3)), "`rear`"),
    "typo-key": (_edit(QC, (("sprung_mas",), 250.0)), "`sprung_mas`"),
    "typo-axle-key": (_edit(HALF, (("front", "dampng"), 1.0)), "`front.dampng`"),
    "duplicate-key": ('{"type": "sdof", "mass": 1, "mass": 2, "stiffness": 3, "damping": 1}',
                      "`mass`"),
    "string": (_edit(SDOF_FILE, (("mass",), "2.0")), "`mass`"),
    "boolean": (_edit(QC, (("tyre_stiffness",), True)), "`tyre_stiffness`"),
    "null": (_edit(HALF, (("pitch_inertia",), None)), "`pitch_inertia`"),
    "nan": ('{"type": "sdof", "mass": NaN, "stiffness": 3, "damping": 1}', "`mass`"),
    "negative-mass": (_edit(QC, (("unsprung_mass",), -35.0)), "`unsprung_mass`"),
    "zero-stiffness": (_edit(SDOF_FILE, (("stiffness",), 0)), "`stiffness`"),
    "zero-inertia": (_edit(HALF, (("pitch_inertia",), 0.0)), "`pitch_inertia`"),
    "zero-distance": (_edit(HALF, (("rear", "distance"), 0.0)), "`rear.distance`"),
    "negative-axle-stiffness": (_edit(HALF, (("front", "tyre_stiffness"), -1.0)),
                                "`front.tyre_stiffness`"),
    "negative-damping": (_edit(QC, (("suspension_damping",), -10.0)), "`suspension_damping`"),
    "negative-sdof-damping": (_edit(SDOF_FILE, (("damping",), -1.0)), "`damping`"),
    "damper-form": (_edit(QC, (("suspension_damping",), {"cubic": 3.0})),
                    "`suspension_damping`"),
    "damper-list": (_edit(QC, (("suspension_damping",), [1500.0])), "`suspension_damping`"),
    "damper-two-forms": (_edit(QC, (("suspension_damping",), {"linear": 1.0, "switched": {}})),
                         "`suspension_damping`"),
    "damper-negative-alpha": (
        _edit(QC, (("suspension_damping",), {"jounce-rebound": {"rebound": 1.0, "alpha": -1}})),
        "`suspension_damping.jounce-rebound.alpha`"),
    "damper-missing-key": (_edit(QC, (("suspension_damping",), {"switched": {"after": 1.0}})),
                           "`suspension_damping.switched.alpha`"),
    "damper-extra-key": (
        _edit(QC, (("suspension_damping",), {"jounce-rebound": {"rebound": 1.0, "alpha": 1.0,
                                                                "friction": 2.0}})),
        "`suspension_damping.jounce-rebound.friction`"),
    "damper-lengths": (
        _edit(QC, (("suspension_damping",), {"piecewise-linear": {
            "breakpoints": [0.0], "coefficients": [1.0, 2.0, 3.0]}})),
        "`suspension_damping.piecewise-linear`"),
    "damper-negative-coefficient": (
        _edit(QC, (("suspension_damping",), {"piecewise-linear": {
            "breakpoints": [0.0], "coefficients": [1.0, -2.0]}})),
        "`suspension_damping.piecewise-linear.coefficients[1]`"),
    "axle-damper": (
        _edit(HALF, (("front", "suspension_damping"), {"switched": {"after": -1, "alpha": 1}})),
        "`front.suspension_damping.switched.after`"),
    "undamped": (_edit(SDOF_FILE, (("damping",), 0.0)), "`damping`: 0 N s/m leaves"),
    "axle-undamped": (_edit(HALF, (("front", "suspension_damping"), 0.0),
                            (("rear", "suspension_damping"), 0.0)), "`front.suspension_damping`"),
    "ss-output-name": (_edit(SS, (("outputs",), ["x", "a,b"])), "`outputs[1]`"),
    "ss-missing-outputs": (_edit(SS, (("outputs",), _DELETE)), "`outputs`"),
    "ss-extra-key": (_edit(SS, (("dampers",), [])), "`dampers`"),
    "ss-non-square": (_edit(SS, (("A",), [[0, 1, 0], [-100, -4, 0]])), "`A`"),
    "ss-ragged": (_edit(SS, (("A",), [[0, 1], [-100]])), "`A`"),
    "ss-entry": (_edit(SS, (("A", 0, 1), "one")), "`A[0][1]`"),
    "ss-not-matrix": (_edit(SS, (("C",), 5)), "`C`"),
    "ss-b-rows": (_edit(SS, (("B",), [[0, 0, 0]])), "`B`"),
    "ss-c-columns": (_edit(SS, (("C",), [[1], [-100]])), "`C`"),
    "ss-d-shape": (_edit(SS, (("D",), [[0, 0], [100, 4]])), "`D`"),
    "ss-inputs-count": (_edit(SS, (("inputs",), SS["inputs"][:2])), "`inputs`"),
    "ss-signal": (_edit(SS, (("inputs", 1, "signal"), "speed")), "`inputs[1].signal`"),
    "ss-wheel": (_edit(SS, (("inputs", 0, "wheel"), -1)), "`inputs[0].wheel`"),
    "ss-wheel-float": (_edit(SS, (("inputs", 0, "wheel"), 0.5)), "`inputs[0].wheel`"),
    "ss-input-key": (_edit(SS, (("inputs", 2, "whel"), 1)), "`inputs[2].whel`"),
    "ss-wheel-no-position": (_edit(SS, (("wheel_positions",), [0.0])), "`inputs[2].wheel`"),
    "ss-position-negative": (_edit(SS, (("wheel_positions",), [0.0, -2.5])),
                             "`wheel_positions[1]`"),
    "ss-position-first": (_edit(SS, (("wheel_positions",), [0.5, 2.5])),
                          "`wheel_positions[0]`"),
    "ss-outputs-count": (_edit(SS, (("outputs",), ["x"])), "`outputs`"),
    "ss-outputs-repeat": (_edit(SS, (("outputs",), ["x", "x"])), "`outputs`"),
    "ss-states-count": (_edit(SS, (("states",), ["x"])), "`states`"),
    "ss-units-count": (_edit(SS, (("units",), ["m"])), "`units`"),
    "ss-unstable": (_edit(SS, (("A",), [[0.5, 1], [0, -4]])), "eigenvalue 0.5"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_file_names_the_file_and_the_key(tmp_path, case):
    content, key = BAD[case]
    path = write(tmp_path, content, f"{case}.json")
    with pytest.raises(ParameterError) as info:
        load_model(path)
    message = str(info.value)
    assert str(path) in message
    assert key in message
    assert "\n" not in message


def test_unstable_state_space_names_the_key_and_the_eigenvalue(tmp_path):
    path = write(tmp_path, _edit(SS, (("A",), [[0.0, 1.0], [100.0, -4.0]])))
    with pytest.raises(ParameterError, match=r"`A`.*eigenvalue 8\.19"):
        load_model(path)


def test_missing_file_and_directory(tmp_path):
    with pytest.raises(ParameterError, match="no such model file") as info:
        load_model(tmp_path / "nothing.json")
    assert "nothing.json" in str(info.value)
    with pytest.raises(ParameterError, match="is a directory"):
        load_model(tmp_path)


# -- python-control ------------------------------------------------------------------
def test_transfer_function_matches_the_quarter_car():
    import control

    num, den = qc_body_acceleration_tf()
    tf = control.tf(num, den, inputs="y", outputs="body_acceleration")
    model = from_control(tf)
    assert model.inputs == (RoadInput(0, "displacement"),)
    assert model.outputs == ("body_acceleration",)
    built_in = QuarterCar(MS, MU, KS, CS, KT).model()
    a, b, c, d = built_in.road_matrices()
    for s in S_POINTS:
        got = freq(model.a, model.b, model.c, model.d, s)[0, 0]
        ref = freq(a, b, c, d, s)[0, 0]
        hand = np.polyval(num, s) / np.polyval(den, s)
        assert abs(got - ref) <= 1e-10 * abs(ref)
        assert abs(got - hand) <= 1e-10 * abs(hand)
    np.testing.assert_allclose(np.sort_complex(model.poles()),
                               np.sort_complex(np.roots(den)), rtol=1e-9)


def test_transfer_function_peaks_agree_with_the_state_space_form():
    import control

    from suspension_ctrl.engine.response import road_response
    from suspension_ctrl.models.contract import Model
    from suspension_ctrl.roads.profiles import VersedSineBump

    num, den = qc_body_acceleration_tf()
    model = as_model(control.tf(num, den, inputs="y", outputs="body_acceleration"))
    a, b = qc_hand_matrices()
    c = a[1:2]  # xs'' from the second row of the equations
    bump = VersedSineBump(0.05, 0.5)
    for speed in (1.0, 4.0, 12.0):
        got = road_response(model, bump, speed)
        ref = road_response(Model(a, b, c, np.zeros((1, 1)), inputs=(RoadInput(0),),
                                  outputs=("acc",)), bump, speed)
        assert got.peak("body_acceleration") == pytest.approx(ref.peak("acc"), rel=1e-8)


def test_matrices_tuple_with_dampers_round_trips_the_quarter_car():
    built_in = QuarterCar(MS, MU, KS, CS, KT).model()
    model = from_control(built_in.statespace(damper_forces=True), dampers=built_in.dampers)
    a, _ = qc_hand_matrices()
    np.testing.assert_allclose(model.a, a, rtol=1e-14)
    assert model.inputs == (RoadInput(0, "displacement"),)
    assert [p.name for p in model.dampers] == ["suspension"]
    plain = from_control((a, qc_hand_matrices()[1], a[1:2], [[0.0]]))
    assert plain.outputs == ("q0",) and plain.inputs == (RoadInput(0),)


def test_statespace_labels_name_the_wheels():
    import control

    sys = control.ss([[-2.0, 0.0], [0.0, -3.0]], [[1.0, 0.0], [0.0, 1.0]], np.eye(2),
                     np.zeros((2, 2)), inputs=["y0", "y1"], outputs=["front", "rear"])
    model = from_control(sys, wheel_positions=[0.0, 2.7])
    assert model.inputs == (RoadInput(0, "displacement"), RoadInput(1, "displacement"))
    assert model.wheel_positions == (0.0, 2.7)
    assert model.outputs == ("front", "rear")
    with pytest.raises(ParameterError, match="`wheel_positions`"):
        from_control(sys)


def test_velocity_labels_and_plain_y():
    import control

    sys = control.ss([[-1.0]], [[1.0, 2.0, 3.0]], [[1.0]], [[0.0, 0.0, 0.0]],
                     inputs=["y", "y0_dot", "y1_dot"])
    model = from_control(sys, wheel_positions=[0.0, 1.0], outputs=["q"], units=["m"])
    assert model.inputs == (RoadInput(0, "displacement"), RoadInput(0, "velocity"),
                            RoadInput(1, "velocity"))
    assert model.outputs == ("q",) and model.units == ("m",)


def test_default_labels_only_for_a_single_input():
    import control

    one = control.ss([[-1.0]], [[1.0]], [[1.0]], [[0.0]])
    assert from_control(one).inputs == (RoadInput(0, "displacement"),)
    two = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]])
    with pytest.raises(ParameterError, match=r"u\[0\]"):
        from_control(two)
    explicit = from_control(two, inputs=[{"wheel": 0, "signal": "velocity"}, RoadInput(1)],
                            wheel_positions=[0.0, 3.0])
    assert explicit.inputs == (RoadInput(0, "velocity"), RoadInput(1, "displacement"))
    with pytest.raises(ParameterError, match="`inputs`"):
        from_control(two, inputs=[RoadInput(0)])


def test_label_outside_the_convention_is_named():
    import control

    sys = control.ss([[-1.0]], [[1.0, 1.0]], [[1.0]], [[0.0, 0.0]], inputs=["y0", "road"])
    with pytest.raises(ParameterError, match=r"'road'.*y<i>"):
        from_control(sys, wheel_positions=[0.0, 1.0])


def test_discrete_unstable_and_foreign_systems_are_refused():
    import control

    with pytest.raises(ParameterError, match="discrete-time"):
        from_control(control.ss([[0.5]], [[1.0]], [[1.0]], [[0.0]], dt=0.01))
    with pytest.raises(ParameterError, match="discrete-time"):
        from_control(control.tf([1.0], [1.0, -0.5], dt=0.01))
    unstable = control.ss([[0.0, 1.0], [4.0, 0.0]], [[0.0], [1.0]], [[1.0, 0.0]], [[0.0]])
    with pytest.raises(ParameterError, match="not stable"):
        from_control(unstable)
    assert from_control(unstable, check_stable=False).n_states == 2
    with pytest.raises(ParameterError, match="`system`"):
        from_control("a car")
    with pytest.raises(ParameterError, match="`system`"):
        from_control(([[-1.0]], [[1.0]], [[1.0]]))


@pytest.mark.skipif(importlib.util.find_spec("control") is None, reason="needs control")
def test_importing_the_package_does_not_import_control():
    import subprocess
    import sys

    code = ("import sys, suspension_ctrl.models, suspension_ctrl.files; "
            "print('control' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True, env={**os.environ})
    assert out.stdout.strip() == "False"
