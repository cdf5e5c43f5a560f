"""Tests of :mod:`suspension_ctrl.models.half_car` against answers it does not produce itself.

Independent answers used here:

* the equations of motion derived with SymPy from the Lagrangian, the potential energy
  and the Rayleigh dissipation function (``symbolic/half_car.py``), for A, B, C, D;
* the quarter car's own model (:meth:`QuarterCar.model`), which the half car must equal
  above each axle when ``Iy = m a b``;
* ``numpy.linalg.eig`` of the Lagrangian state matrix, for the modes;
* the kinetic and potential energy and the dissipation written out here by hand;
* the model contract's own checks and its ``without_dampers``.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import math

import numpy as np
import pytest

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models import Axle, HalfCar, QuarterCar
from suspension_ctrl.models.contract import Model, RoadInput

OUTPUTS = (
    "body_acceleration", "pitch_acceleration", "front_body_acceleration",
    "rear_body_acceleration", "front_wheel_acceleration", "rear_wheel_acceleration",
    "front_travel", "rear_travel", "front_tyre_force", "rear_tyre_force",
)
STATES = ("z", "z_dot", "theta", "theta_dot", "xf", "xf_dot", "xr", "xr_dot")

#: The typical car of the brief.
TYPICAL = dict(m=1200.0, Iy=1800.0, a=1.1, b=1.5, muf=40.0, mur=45.0, ksf=2e4, ksr=2.2e4,
               csf=1500.0, csr=1600.0, ktf=2e5, ktr=2e5)
#: Parameter sets for the matrices: typical, asymmetric and stiff, undamped, light car.
PARAMS = [
    TYPICAL,
    dict(m=1650.0, Iy=3100.0, a=1.35, b=1.45, muf=55.0, mur=38.0, ksf=3.1e4, ksr=2.4e4,
         csf=2400.0, csr=1900.0, ktf=2.6e5, ktr=1.8e5),
    dict(m=900.0, Iy=1000.0, a=0.9, b=1.6, muf=30.0, mur=35.0, ksf=1.5e4, ksr=1.7e4,
         csf=0.0, csr=0.0, ktf=1.6e5, ktr=1.7e5),
    dict(m=3.0, Iy=0.7, a=0.25, b=0.4, muf=0.4, mur=0.5, ksf=300.0, ksr=450.0, csf=9.0,
         csr=12.0, ktf=4000.0, ktr=3500.0),
]


def make(p: dict) -> HalfCar:
    return HalfCar(p["m"], p["Iy"],
                   Axle(p["a"], p["muf"], p["ksf"], p["csf"], p["ktf"]),
                   Axle(p["b"], p["mur"], p["ksr"], p["csr"], p["ktr"]))


@pytest.fixture(scope="module")
def lagrange(repo_root):
    pytest.importorskip("sympy")
    return importlib.import_module("symbolic.half_car")


def close_rel(actual, desired, rtol):
    """``|actual - desired| <= rtol * max|desired|`` entry-wise (a relative matrix test)."""
    actual, desired = np.asarray(actual), np.asarray(desired)
    assert actual.shape == desired.shape
    scale = np.abs(desired).max()
    err = np.abs(actual - desired).max() / scale
    assert err <= rtol, f"relative error {err:.3g} > {rtol:g}"
    return err


def transfer(a, b, c, d, s):
    return c @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b) + d


# -- matrices against the Lagrangian -----------------------------------------------------

@pytest.mark.parametrize("p", PARAMS, ids=["typical", "asymmetric", "undamped", "small"])
def test_matrices_match_lagrangian_derivation(lagrange, p):
    ref = lagrange.values(**p)
    got = make(p).matrices()
    for name, x, y in zip("ABCD", got, ref, strict=True):
        assert x.shape == y.shape, name
        close_rel(x, y, 1e-12)
    # the model carries the same matrices
    m = make(p).model()
    for x, y in zip((m.a, m.b, m.c, m.d), ref, strict=True):
        close_rel(x, y, 1e-12)


def test_lagrangian_check_can_fail(lagrange):
    # a different pitch sign convention or lever arm is seen
    p = dict(TYPICAL)
    ref = lagrange.values(**p)
    p["a"], p["b"] = p["b"], p["a"]
    got = make(p).matrices()
    assert np.abs(got[0] - ref[0]).max() / np.abs(ref[0]).max() > 1e-3


# -- dynamic index 1: two quarter cars ----------------------------------------------------

S_POINTS = (0.3 + 2.0j, -0.5 + 7.0j, 1.0 + 40.0j, 4.0 + 75.0j, 0.1 + 300.0j, 2.5)
FRONT = ("front_body_acceleration", "front_wheel_acceleration", "front_travel",
         "front_tyre_force")
REAR = ("rear_body_acceleration", "rear_wheel_acceleration", "rear_travel", "rear_tyre_force")
QC = ("body_acceleration", "wheel_acceleration", "suspension_travel", "tyre_force")


def _index_one(p):
    p = dict(p)
    p["Iy"] = p["m"] * p["a"] * p["b"]
    return make(p)


@pytest.mark.parametrize("p", PARAMS[:2], ids=["typical", "asymmetric"])
def test_dynamic_index_one_is_two_quarter_cars(p):
    hc = _index_one(p)
    assert hc.dynamic_index == pytest.approx(1.0, rel=1e-14)
    m = hc.model()
    qf, qr = (q.model() for q in hc.quarter_cars())
    for s in S_POINTS:
        g = transfer(m.a, m.b, m.c, m.d, s)
        for rows, cols, other, q in ((FRONT, (0, 2), (1, 3), qf), (REAR, (1, 3), (0, 2), qr)):
            gq = transfer(q.a, q.b, q.c, q.d, s)
            ri = [m.output_index(o) for o in rows]
            qi = [q.output_index(o) for o in QC]
            # road and damper force of this axle: equal to its quarter car, row by row
            for i, j in zip(ri, qi, strict=True):
                scale = np.abs(gq[j]).max()
                assert np.abs(g[i, list(cols)] - gq[j]).max() <= 1e-10 * scale
                # the other axle's road and damper: no effect
                assert np.abs(g[i, list(other)]).max() <= 1e-10 * scale


def test_other_dynamic_index_couples_the_axles():
    p = dict(TYPICAL)
    p["Iy"] = 1.3 * p["m"] * p["a"] * p["b"]
    hc = make(p)
    m = hc.model()
    qf = hc.quarter_cars()[0].model()
    s = 0.5 + 6.0j
    g = transfer(m.a, m.b, m.c, m.d, s)
    gq = transfer(qf.a, qf.b, qf.c, qf.d, s)
    i, j = m.output_index("front_body_acceleration"), qf.output_index("body_acceleration")
    assert abs(g[i, 0] - gq[j, 0]) > 1e-2 * abs(gq[j, 0])
    assert abs(g[i, 1]) > 1e-2 * abs(gq[j, 0])  # the rear road moves the front


def test_quarter_cars_split_the_body_mass():
    hc = make(TYPICAL)
    qf, qr = hc.quarter_cars()
    assert isinstance(qf, QuarterCar)
    assert qf.sprung_mass == pytest.approx(1200 * 1.5 / 2.6, rel=1e-15)
    assert qr.sprung_mass == pytest.approx(1200 * 1.1 / 2.6, rel=1e-15)
    assert (qf.unsprung_mass, qf.suspension_stiffness, qf.suspension_damping,
            qf.tyre_stiffness) == (40.0, 2e4, 1500.0, 2e5)
    assert (qr.unsprung_mass, qr.suspension_stiffness, qr.suspension_damping,
            qr.tyre_stiffness) == (45.0, 2.2e4, 1600.0, 2e5)


# -- modes -------------------------------------------------------------------------------

def _check_modes(hc, a_ref):
    lam, vec = np.linalg.eig(a_ref)
    modes = hc.modes()
    assert tuple(modes) == ("bounce", "pitch", "front_wheel_hop", "rear_wheel_hop")
    poles = np.concatenate([np.asarray(md["poles"], complex) for md in modes.values()])
    # every eigenvalue exactly once
    assert poles.size == 8
    left = list(lam)
    for pole in poles:
        k = int(np.argmin(np.abs(np.asarray(left) - pole)))
        assert abs(left[k] - pole) <= 1e-9 * abs(pole)
        left.pop(k)
    for md in modes.values():
        ps = np.asarray(md["poles"], complex)
        if abs(ps[0].imag) > 0:
            pole = ps[ps.imag > 0][0]
            assert md["wn"] == pytest.approx(abs(pole), rel=1e-12)
            assert md["zeta"] == pytest.approx(-pole.real / abs(pole), rel=1e-10, abs=1e-14)
        else:
            l1, l2 = ps.real
            assert md["wn"] == pytest.approx(math.sqrt(l1 * l2), rel=1e-12)
            assert md["zeta"] == pytest.approx(-(l1 + l2) / (2 * math.sqrt(l1 * l2)), rel=1e-12)
            pole = ps[np.argmin(np.abs(ps))]
        assert md["fn"] == pytest.approx(md["wn"] / (2 * math.pi), rel=1e-15)
        # the shape is an eigenvector of the pole: A v = lambda v
        v = np.array([md["shape"][s] for s in STATES])
        assert np.abs(a_ref @ v - pole * v).max() <= 1e-9 * abs(pole) * np.abs(v).max()
        disp = np.abs(v[[0, 2, 4, 6]])
        assert disp.max() == pytest.approx(1.0, rel=1e-12)
        assert v[[0, 2, 4, 6]][np.argmax(disp)] == pytest.approx(1.0, rel=1e-12)
        assert md["wn_error"] == pytest.approx(md["wn_estimate"] / md["wn"] - 1, abs=1e-14)
    return modes


def test_typical_car_modes(lagrange):
    p = TYPICAL
    hc = make(p)
    modes = _check_modes(hc, lagrange.values(**p)[0])
    fb, fp = modes["bounce"]["fn"], modes["pitch"]["fn"]
    assert 0.7 < fb < 1.5 and 0.7 < fp < 1.5
    assert fb < fp
    for name in ("front_wheel_hop", "rear_wheel_hop"):
        assert 10.0 < modes[name]["fn"] < 12.0
    # identification by the eigenvectors
    shape = {k: {s: abs(x) for s, x in md["shape"].items()} for k, md in modes.items()}
    assert shape["front_wheel_hop"]["xf"] == pytest.approx(1.0, rel=1e-15)
    assert shape["rear_wheel_hop"]["xr"] == pytest.approx(1.0, rel=1e-15)
    assert shape["front_wheel_hop"]["xr"] < 0.1 and shape["rear_wheel_hop"]["xf"] < 0.1
    rho = math.sqrt(p["Iy"] / p["m"])
    ratio = {k: rho * shape[k]["theta"] / shape[k]["z"] for k in ("bounce", "pitch")}
    assert ratio["pitch"] > ratio["bounce"]
    for k in ("bounce", "pitch"):
        assert max(shape[k]["z"], shape[k]["theta"]) == pytest.approx(1.0, rel=1e-15)
        assert max(shape[k]["xf"], shape[k]["xr"]) < 0.3
    # estimates: wheel hop to 1-2 %, the body modes to some 10 %
    ks, kt, mu = p["ksf"], p["ktf"], p["muf"]
    assert modes["front_wheel_hop"]["wn_estimate"] == pytest.approx(math.sqrt((ks + kt) / mu))
    assert modes["front_wheel_hop"]["zeta_estimate"] == pytest.approx(
        p["csf"] / (2 * math.sqrt(mu * (ks + kt))))
    kf = p["ksf"] * p["ktf"] / (p["ksf"] + p["ktf"])
    kr = p["ksr"] * p["ktr"] / (p["ksr"] + p["ktr"])
    assert modes["bounce"]["wn_estimate"] == pytest.approx(math.sqrt((kf + kr) / p["m"]))
    assert modes["pitch"]["wn_estimate"] == pytest.approx(
        math.sqrt((kf * p["a"] ** 2 + kr * p["b"] ** 2) / p["Iy"]))
    assert hc.model().reference_frequency == pytest.approx(math.sqrt((kf + kr) / p["m"]))
    for name in ("front_wheel_hop", "rear_wheel_hop"):
        assert abs(modes[name]["wn_error"]) < 0.02
        assert abs(modes[name]["zeta_error"]) < 0.05
    for name in ("bounce", "pitch"):
        assert abs(modes[name]["wn_error"]) < 0.1


def test_modes_follow_the_wheels_when_the_car_is_mirrored(lagrange):
    # swapping the axles (a car driven backwards) swaps the wheel-hop modes
    p = dict(TYPICAL, muf=30.0, mur=60.0)
    q = dict(p, a=p["b"], b=p["a"], muf=p["mur"], mur=p["muf"], ksf=p["ksr"], ksr=p["ksf"],
             csf=p["csr"], csr=p["csf"], ktf=p["ktr"], ktr=p["ktf"])
    m1 = _check_modes(make(p), lagrange.values(**p)[0])
    m2 = _check_modes(make(q), lagrange.values(**q)[0])
    for x, y in (("front_wheel_hop", "rear_wheel_hop"), ("bounce", "bounce"),
                 ("pitch", "pitch")):
        assert m1[x]["wn"] == pytest.approx(m2[y]["wn"], rel=1e-10)
        assert m1[x]["zeta"] == pytest.approx(m2[y]["zeta"], rel=1e-9)
    assert m1["front_wheel_hop"]["fn"] > m1["rear_wheel_hop"]["fn"]  # lighter wheel


@pytest.mark.parametrize("p", PARAMS[1:], ids=["asymmetric", "undamped", "small"])
def test_modes_against_eig(lagrange, p):
    modes = _check_modes(make(p), lagrange.values(**p)[0])
    if p["csf"] == 0:
        assert all(md["zeta"] == 0.0 for md in modes.values())


def test_symmetric_car_with_repeated_modes(lagrange):
    # a = b, equal axles, Iy = m a b: bounce and pitch coincide, so do the wheel hops
    p = dict(TYPICAL, a=1.3, b=1.3, Iy=1200.0 * 1.3**2, mur=40.0, ksr=2e4, csr=1500.0)
    modes = _check_modes(make(p), lagrange.values(**p)[0])
    q = QuarterCar(600.0, 40.0, 2e4, 1500.0, 2e5).modes()
    for name, ref in (("bounce", "bounce"), ("pitch", "bounce"),
                      ("front_wheel_hop", "wheel_hop"), ("rear_wheel_hop", "wheel_hop")):
        assert modes[name]["wn"] == pytest.approx(q[ref]["wn"], rel=1e-9)
        assert modes[name]["zeta"] == pytest.approx(q[ref]["zeta"], rel=1e-8)


def test_overdamped_modes(lagrange):
    p = dict(TYPICAL, csf=4e4, csr=4.5e4)
    modes = _check_modes(make(p), lagrange.values(**p)[0])
    real = [k for k, md in modes.items() if not isinstance(md["shape"]["z"], complex)]
    assert real  # at least one mode is a pair of real poles
    for k in real:
        assert modes[k]["zeta"] > 1
        assert all(isinstance(x, float) for x in modes[k]["shape"].values())


# -- energy ------------------------------------------------------------------------------

def _energy_by_hand(p, x):
    z, zd, th, thd, xf, xfd, xr, xrd = x
    kinetic = (p["m"] * zd**2 + p["Iy"] * thd**2 + p["muf"] * xfd**2 + p["mur"] * xrd**2) / 2
    df, dr = z + p["a"] * th - xf, z - p["b"] * th - xr
    potential = (p["ksf"] * df**2 + p["ksr"] * dr**2 + p["ktf"] * xf**2 + p["ktr"] * xr**2) / 2
    return kinetic + potential


def _dissipation_by_hand(p):
    rf = np.array([0, 1, 0, p["a"], 0, -1, 0, 0], float)
    rr = np.array([0, 1, 0, -p["b"], 0, 0, 0, -1], float)
    return p["csf"] * np.outer(rf, rf) + p["csr"] * np.outer(rr, rr)


@pytest.mark.parametrize("p", [PARAMS[0], PARAMS[1], PARAMS[3]], ids=["typical", "asym",
                                                                      "small"])
def test_energy(lagrange, p):
    hc = make(p)
    pm = hc.energy_matrix()
    rng = np.random.default_rng(7)
    for x in rng.normal(size=(5, 8)):
        assert x @ pm @ x / 2 == pytest.approx(_energy_by_hand(p, x), rel=1e-12)
    assert np.allclose(pm, pm.T, rtol=0, atol=0)
    assert np.linalg.eigvalsh(pm).min() > 0
    # conservative without the dampers
    p0 = dict(p, csf=0.0, csr=0.0)
    a0 = lagrange.values(**p0)[0]
    scale = np.abs(pm).max() * np.abs(a0).max()
    assert np.abs(a0.T @ pm + pm @ a0).max() <= 1e-12 * scale
    a0m = make(p0).matrices()[0]
    assert np.abs(a0m.T @ pm + pm @ a0m).max() <= 1e-12 * scale
    # with the dampers: dE/dt = -sum cs (travel rate)^2
    a = hc.matrices()[0]
    lyap = a.T @ pm + pm @ a
    diss = _dissipation_by_hand(p)
    assert np.abs(lyap + 2 * diss).max() <= 1e-12 * np.abs(pm).max() * np.abs(a).max()
    assert np.linalg.eigvalsh((lyap + lyap.T) / 2).max() <= 1e-9 * np.abs(lyap).max()
    # the check can fail: the wrong lever arm breaks it
    wrong = make(dict(p, a=1.2 * p["a"])).energy_matrix()
    assert np.abs(a.T @ wrong + wrong @ a + 2 * diss).max() > 1e-6 * np.abs(lyap).max()


# -- the model contract ------------------------------------------------------------------

def test_model_contract():
    hc = make(TYPICAL)
    m = hc.model()
    assert isinstance(m, Model)
    assert m.outputs == OUTPUTS
    assert m.units == ("m/s^2", "rad/s^2", "m/s^2", "m/s^2", "m/s^2", "m/s^2", "m", "m",
                       "N", "N")
    assert m.states == STATES
    assert m.inputs == (RoadInput(0, "displacement"), RoadInput(1, "displacement"))
    assert m.wheel_positions == (0.0, 2.6)
    assert m.delays(13.0) == pytest.approx([0.0, 0.2])
    assert m.input_names() == ["y0", "y1", "f_front", "f_rear"]
    assert [(d.name, d.wheel, d.force, d.coefficient) for d in m.dampers] == [
        ("front", 0, 2, 1500.0), ("rear", 1, 3, 1600.0)]
    m.check_stable()
    # the contract's checks pass on a copy of every field
    again = Model(**{f.name: getattr(m, f.name) for f in dataclasses.fields(Model)})
    assert again.outputs == m.outputs
    # parameters: the file form, which builds the car back
    par = m.parameters
    assert par["type"] == "half-car"
    assert par["front"] == {"distance": 1.1, "unsprung_mass": 40.0,
                            "suspension_stiffness": 2e4, "suspension_damping": 1500.0,
                            "tyre_stiffness": 2e5}
    assert HalfCar.from_dict(json.loads(json.dumps(par))) == hc
    assert hc.wheelbase == pytest.approx(2.6)
    assert hc.dynamic_index == pytest.approx(1800 / (1200 * 1.1 * 1.5))


def test_without_dampers_and_closing_the_ports(lagrange):
    p = TYPICAL
    m = make(p).model()
    a0, b0, c0, d0 = m.without_dampers()
    ref0 = lagrange.values(**dict(p, csf=0.0, csr=0.0))
    for x, y in zip((a0, b0, c0, d0), ref0, strict=True):
        close_rel(x, y, 1e-12)
    a, b, c, d = a0.copy(), b0.copy(), c0.copy(), d0.copy()
    for port in m.dampers:  # close f = c z' (rows of the port)
        k, j = port.coefficient, port.force
        a += k * np.outer(b0[:, j], port.c[1])
        c += k * np.outer(d0[:, j], port.c[1])
        b += k * np.outer(b0[:, j], port.d[1])
        d += k * np.outer(d0[:, j], port.d[1])
    for x, y in zip((a, b, c, d), (m.a, m.b, m.c, m.d), strict=True):
        close_rel(x, y, 1e-12)


def test_port_rows_are_travel_and_its_rate():
    p = TYPICAL
    m = make(p).model()
    for port, name in zip(m.dampers, ("front_travel", "rear_travel"), strict=True):
        i = m.output_index(name)
        assert np.array_equal(port.c[0], m.c[i]) and np.array_equal(port.d[0], m.d[i])
        # the rate row is the time derivative of the travel output
        assert np.abs(port.c[1] - m.c[i] @ m.a).max() <= 1e-12 * np.abs(m.a).max()
        assert np.abs(port.d[1] - m.c[i] @ m.b).max() <= 1e-12
        assert np.all(port.d == 0)
    front = np.array([0, 1, 0, p["a"], 0, -1, 0, 0], float)
    rear = np.array([0, 1, 0, -p["b"], 0, 0, 0, -1], float)
    assert np.array_equal(m.dampers[0].c[1], front)
    assert np.array_equal(m.dampers[1].c[1], rear)
    # a tension pulls the body points down and the wheel up
    ff = m.d[:, 2]
    assert ff[m.output_index("front_body_acceleration")] < 0
    assert ff[m.output_index("front_wheel_acceleration")] == pytest.approx(1 / p["muf"])
    assert ff[m.output_index("rear_wheel_acceleration")] == 0


def test_static_response_to_a_raised_road():
    # both wheels on a road raised by 1 cm: everything rises 1 cm, no force, no pitch
    m = make(TYPICAL).model()
    u = np.array([0.01, 0.01, 0.0, 0.0])
    x = np.linalg.solve(m.a, -m.b @ u)
    assert x[[0, 4, 6]] == pytest.approx([0.01] * 3, rel=1e-12)
    assert abs(x[2]) < 1e-14
    q = m.c @ x + m.d @ u
    assert np.abs(q).max() < 1e-9


# -- bad input ---------------------------------------------------------------------------

GOOD_AXLE = dict(distance=1.1, unsprung_mass=40.0, suspension_stiffness=2e4,
                 suspension_damping=1500.0, tyre_stiffness=2e5)


@pytest.mark.parametrize(("where", "key", "value", "message"), [
    (None, "sprung_mass", -1200.0, "`sprung_mass`: must be > 0, got -1200"),
    (None, "pitch_inertia", 0.0, "`pitch_inertia`: must be > 0, got 0"),
    ("front", "unsprung_mass", -3.0, "`front.unsprung_mass`: must be > 0, got -3"),
    ("rear", "unsprung_mass", -3.0, "`rear.unsprung_mass`: must be > 0, got -3"),
    ("front", "distance", 0.0, "`front.distance`: must be > 0, got 0"),
    ("rear", "distance", 0.0, "`rear.distance`: must be > 0, got 0"),
    ("front", "suspension_damping", -1.0, "`front.suspension_damping`: must be >= 0, got -1"),
    ("rear", "suspension_damping", -5.0, "`rear.suspension_damping`: must be >= 0, got -5"),
    ("rear", "tyre_stiffness", float("nan"), "`rear.tyre_stiffness`: must be finite"),
    ("front", "suspension_stiffness", "stiff", "`front.suspension_stiffness`: must be a real"),
])
def test_bad_parameters(where, key, value, message):
    args = {"sprung_mass": 1200.0, "pitch_inertia": 1800.0,
            "front": Axle(**GOOD_AXLE), "rear": Axle(**dict(GOOD_AXLE, distance=1.5))}
    if where is None:
        args[key] = value
    else:
        args[where] = Axle(**dict(GOOD_AXLE, **{key: value}))
    with pytest.raises(ParameterError) as err:
        HalfCar(**args)
    assert message in str(err.value)
    if where is not None:  # the dict form names it the same way
        args[where] = dict(GOOD_AXLE, **{key: value})
        with pytest.raises(ParameterError, match=f"{where}.{key}"):
            HalfCar(**args)


def test_bad_axle_objects():
    with pytest.raises(ParameterError, match="`front`: must be an Axle"):
        HalfCar(1200.0, 1800.0, 3.0, Axle(**GOOD_AXLE))
    with pytest.raises(ParameterError, match="`rear`: missing key"):
        HalfCar(1200.0, 1800.0, Axle(**GOOD_AXLE), {"distance": 1.5})
    with pytest.raises(ParameterError, match="unknown"):
        HalfCar.from_dict({"type": "half-car", "sprung_mass": 1.0, "pitch_inertia": 1.0,
                           "front": GOOD_AXLE, "rear": GOOD_AXLE, "mass": 3})
    with pytest.raises(ParameterError, match="`type`"):
        HalfCar.from_dict({"type": "quarter-car"})
