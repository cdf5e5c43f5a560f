"""Tyre damping ``ct``: glued and in unilateral contact, against independent answers.

References: DOP853 at rtol 1e-11 on equations written from the physics, here (glued)
and in ``tests/unilateral_reference.py`` (unilateral: terminal events for lift-off,
``W + kt delta + ct delta' = 0``, and landing, the compression ``W / kt + delta``
coming back through 0); the undamped tyre as ``ct -> 0``; the glued model below the
lift-off speed; the energy balance across a flight.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from scipy.integrate import quad

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.hybrid.dampers import LinearDamper
from suspension_ctrl.hybrid.study import bump_peaks_sweep, bump_response
from suspension_ctrl.models.contract import RoadInput
from suspension_ctrl.models.half_car import HalfCar
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.roads.profiles import VersedSineBump
from tests import unilateral_reference as ref
from tests.cli_helpers import run, write

MS, MU, KS, CS, KT, CT, G = 250.0, 35.0, 16000.0, 1000.0, 160000.0, 300.0, 9.81
LENGTH, HEIGHT = 0.45, 0.06
BUMP = VersedSineBump(height=HEIGHT, length=LENGTH)
QC_FILE = {"type": "quarter-car", "sprung_mass": MS, "unsprung_mass": MU,
           "suspension_stiffness": KS, "suspension_damping": CS, "tyre_stiffness": KT,
           "tyre_damping": CT}
QC_KEYS = ("body_acceleration", "wheel_acceleration", "suspension_travel", "tyre_force",
           "body_displacement")
CONTACT_KEYS = ("body_acceleration", "wheel_acceleration", "suspension_travel",
                "tyre_contact_force")
# the half car of tests/test_unilateral_contact.py with a damper in each tyre
HC_M, HC_A, HC_B = 600.0, 1.2, 1.4
HC_I = 0.8 * HC_M * HC_A * HC_B  # dynamic index 0.8: bounce and pitch coupled
AXLES = {"front": {"distance": HC_A, "unsprung_mass": 35.0, "suspension_stiffness": 20000.0,
                   "suspension_damping": 1200.0, "tyre_stiffness": 180000.0,
                   "tyre_damping": 300.0},
         "rear": {"distance": HC_B, "unsprung_mass": 30.0, "suspension_stiffness": 18000.0,
                  "suspension_damping": 1000.0, "tyre_stiffness": 180000.0,
                  "tyre_damping": 250.0}}
HC_FILE = {"type": "half-car", "sprung_mass": HC_M, "pitch_inertia": HC_I, **AXLES}
HC_KEYS = ("body_acceleration", "pitch_acceleration", "front_body_acceleration",
           "rear_body_acceleration", "front_wheel_acceleration", "rear_wheel_acceleration",
           "front_travel", "rear_travel", "front_tyre_force", "rear_tyre_force")


def cli_peaks(capsys, path, speeds, *extra):
    code, out, err = run(capsys, "peaks", "--model", path, "--bump",
                         f"versed-sine:{LENGTH}:{HEIGHT}", "--speed", speeds, "--format",
                         "json", *extra)
    assert code == 0 and err == "", err
    return json.loads(out)


def qc(ct=CT, cs=CS):
    return QuarterCar(MS, MU, KS, cs, KT, tyre_damping=ct)


def half_car():
    return HalfCar(HC_M, HC_I, dict(AXLES["front"]), dict(AXLES["rear"]))


def _roads(speed):
    y, kinks = ref.road("versed-sine", LENGTH, HEIGHT, speed)
    yd = ref.road_rate("versed-sine", LENGTH, HEIGHT, speed)
    return y, yd, kinks


# --- the half car's equations, from the physics ---------------------------------------


def hc_matrices():
    """``M``, the suspension's ``C`` (no tyre damper) and ``K`` (tyre springs on the
    wheels) over ``q = (z, theta, xf, xr)``, theta nose up; the travels are ``z + a
    theta - xf`` and ``z - b theta - xr``."""
    f, r = AXLES["front"], AXLES["rear"]
    gf = np.array([1.0, HC_A, -1.0, 0.0])
    gr = np.array([1.0, -HC_B, 0.0, -1.0])
    mass = np.diag([HC_M, HC_I, f["unsprung_mass"], r["unsprung_mass"]])
    damp = (f["suspension_damping"] * np.outer(gf, gf)
            + r["suspension_damping"] * np.outer(gr, gr))
    stiff = (f["suspension_stiffness"] * np.outer(gf, gf)
             + r["suspension_stiffness"] * np.outer(gr, gr))
    stiff[2, 2] += f["tyre_stiffness"]
    stiff[3, 3] += r["tyre_stiffness"]
    return mass, damp, stiff, gf, gr


def hc_outputs(q, qd, qdd, tyre):
    """The half car's outputs (``HC_KEYS``) from the coordinates, rates, accelerations
    and the two tyres' dynamic forces."""
    return np.array([qdd[0], qdd[1], qdd[0] + HC_A * qdd[1], qdd[0] - HC_B * qdd[1],
                     qdd[2], qdd[3], q[0] + HC_A * q[1] - q[2], q[0] - HC_B * q[1] - q[3],
                     tyre[0], tyre[1]])


# --- 1. glued: the linear model with the tyre damper ----------------------------------


def glued_qc_peaks(speed, t_end):
    y, yd, kinks = _roads(speed)

    def rhs(t, x):
        xs, vs, xu, vu = x
        fs = KS * (xs - xu) + CS * (vs - vu)
        tyre = KT * (y(t) - xu) + CT * (yd(t) - vu)
        return [vs, -fs / MS, vu, (fs + tyre) / MU]

    def evaluate(piece, t):
        xs, vs, xu, vu = piece[0](t)
        fs = KS * (xs - xu) + CS * (vs - vu)
        tyre = KT * (np.array([y(s) for s in t]) - xu) + CT * (
            np.array([yd(s) for s in t]) - vu)
        return np.array([-fs / MS, (fs + tyre) / MU, xs - xu, tyre, xs])

    pieces = ref.simulate_glued(rhs, 4, kinks, t_end)
    return ref.extreme_values(pieces, evaluate, 5)[0]


def glued_hc_peaks(speed, t_end):
    y, yd, kinks = _roads(speed)
    lag = (HC_A + HC_B) / speed
    roads = [y, lambda t: y(t - lag)]
    rates = [yd, lambda t: yd(t - lag)]
    mass, damp, stiff, _, _ = hc_matrices()
    minv = np.linalg.inv(mass)
    kt = [AXLES[k]["tyre_stiffness"] for k in ("front", "rear")]
    ct = [AXLES[k]["tyre_damping"] for k in ("front", "rear")]

    def tyres(t, q, qd):
        return [kt[i] * (roads[i](t) - q[2 + i]) + ct[i] * (rates[i](t) - qd[2 + i])
                for i in range(2)]

    def accel(t, q, qd):
        force = -damp @ qd - stiff @ q
        for i in range(2):  # the springs' kt q are in K already
            force[2 + i] += kt[i] * roads[i](t) + ct[i] * (rates[i](t) - qd[2 + i])
        return minv @ force

    def rhs(t, x):
        return np.concatenate([x[4:], accel(t, x[:4], x[4:])])

    def evaluate(piece, t):
        out = np.empty((len(HC_KEYS), t.size))
        states = piece[0](t)
        for k, s in enumerate(t):
            q, qd = states[:4, k], states[4:, k]
            out[:, k] = hc_outputs(q, qd, accel(s, q, qd), tyres(s, q, qd))
        return out

    pieces = ref.simulate_glued(rhs, 8, kinks + [k + lag for k in kinks], t_end)
    return ref.extreme_values(pieces, evaluate, len(HC_KEYS), n=1500)[0]


def test_glued_quarter_car_matches_dop853(capsys, tmp_path):
    path = write(tmp_path, QC_FILE)
    speeds = (5.0, 12.0)
    rows = cli_peaks(capsys, path, "5,12")  # the linear engine
    for speed, row in zip(speeds, rows, strict=True):
        want = glued_qc_peaks(speed, 3.0)
        got = np.array([row[f"peak_{k}"] for k in QC_KEYS])
        np.testing.assert_allclose(got, want, rtol=1e-8)
        hybrid = bump_response(qc(), LinearDamper(CS), BUMP, speed)  # the exact hybrid run
        np.testing.assert_allclose([hybrid.peaks[k] for k in QC_KEYS], want, rtol=1e-8)
    # the tyre damper changes the answer (the test can fail)
    undamped = bump_response(qc(0.0), LinearDamper(CS), BUMP, 12.0)
    assert undamped.peaks["tyre_force"] > 1.01 * hybrid.peaks["tyre_force"]


def test_glued_half_car_matches_dop853(capsys, tmp_path):
    path = write(tmp_path, HC_FILE)
    speed = 8.0
    want = glued_hc_peaks(speed, 3.0)
    (row,) = cli_peaks(capsys, path, speed)  # the segmented engine (two wheels)
    np.testing.assert_allclose([row[f"peak_{k}"] for k in HC_KEYS], want, rtol=1e-8)
    swept = bump_peaks_sweep(half_car(), {}, BUMP, [speed], outputs=HC_KEYS)[1]
    np.testing.assert_allclose([swept.columns[f"peak_{k}"][0] for k in HC_KEYS], want,
                               rtol=1e-8)


def test_model_contract_with_and_without_tyre_damping():
    plain = QuarterCar(MS, MU, KS, CS, KT).model()
    assert plain.inputs == (RoadInput(0, "displacement"),)
    assert plain.b.shape == (4, 2) and plain.tyres[0].damping == 0.0
    assert "tyre_damping" not in plain.parameters
    damped = qc().model()
    assert damped.inputs == (RoadInput(0, "displacement"), RoadInput(0, "velocity"))
    assert damped.tyres[0].damping == CT and damped.parameters["tyre_damping"] == CT
    # x = (xs, xs', xu, xu'): the wheel's equation, and the tyre force kt delta + ct delta'
    np.testing.assert_allclose(damped.a[3], [KS / MU, CS / MU, -(KS + KT) / MU,
                                             -(CS + CT) / MU], rtol=1e-15)
    np.testing.assert_allclose(damped.b[3], [KT / MU, CT / MU, 1.0 / MU], rtol=1e-15)
    j = damped.output_index("tyre_force")
    np.testing.assert_array_equal(damped.c[j], [0.0, 0.0, -KT, -CT])
    np.testing.assert_array_equal(damped.d[j], [KT, CT, 0.0])
    # a unit force on the wheel still enters as the road-displacement column over kt
    b_f, d_f = damped.tyre_force_columns(damped.tyres[0])
    np.testing.assert_allclose(b_f, [0.0, 0.0, 0.0, 1.0 / MU], rtol=1e-15)
    assert d_f[j] == 1.0
    hc = half_car().model()
    assert hc.inputs[2:] == (RoadInput(0, "velocity"), RoadInput(1, "velocity"))
    assert [p.force for p in hc.dampers] == [4, 5]
    assert [t.damping for t in hc.tyres] == [300.0, 250.0]
    assert half_car().quarter_cars()[1].tyre_damping == 250.0


def test_what_assumes_an_undamped_tyre_refuses_one():
    from suspension_ctrl.analysis.quarter_car import normalised_response, tyre_contact
    from suspension_ctrl.report.ride import rk4_peaks
    from suspension_ctrl.roads.profiles import TrapezoidBump

    car = qc()
    for call in (lambda: car.matrices(normalised=True),
                 lambda: normalised_response(car, 1.0, np.linspace(0.0, 1.0, 5)),
                 lambda: tyre_contact(car, BUMP, [5.0]),
                 lambda: rk4_peaks(car, TrapezoidBump(LENGTH, HEIGHT), 5.0)):
        with pytest.raises(ParameterError, match="`tyre_damping`.*300"):
            call()
    # the modes come from A, which has the tyre damper
    assert car.modes()["wheel_hop"]["zeta"] > qc(0.0).modes()["wheel_hop"]["zeta"] + 0.01
    assert car.wheel_hop_zeta == pytest.approx((CS + CT) / (2 * np.sqrt(MU * (KS + KT))),
                                               rel=1e-15)


# --- 2. unilateral contact with the tyre damper ---------------------------------------


def _unilateral(speed, ct=CT, cs=CS, car=None, **kw):
    return bump_response(qc(ct, cs) if car is None else car, LinearDamper(cs), BUMP, speed,
                         contact="unilateral", **kw)


def _reference(speed, t_end, ct=CT, cs=CS):
    y, yd, kinks = _roads(speed)
    return ref.simulate(MS, MU, KS, cs, KT, G, y, kinks, t_end, ct=ct, yd=yd), y, yd


@pytest.mark.parametrize(("cs", "speed", "count"), [(CS, 8.0, 1), (CS, 15.0, 1),
                                                     (300.0, 10.0, 2)])
def test_unilateral_matches_dop853_with_events(cs, speed, count):
    res = _unilateral(speed, cs=cs)
    ((pieces, (ups, downs), w_load), y, yd) = _reference(speed, res.run_end, cs=cs)
    flights = res.flights["tyre"]
    assert flights.count == len(ups) == len(downs) == count == res.lift_offs
    np.testing.assert_allclose(flights.lift_off, ups, rtol=0, atol=1e-9)
    np.testing.assert_allclose(flights.landing, downs, rtol=0, atol=1e-9)
    assert res.airborne_time == pytest.approx(sum(np.subtract(downs, ups)), abs=1e-9)
    peaks, lowest = ref.peaks(pieces, MS, MU, KS, cs, KT, w_load, y, ct=CT, yd=yd)
    np.testing.assert_allclose([res.peaks[k] for k in CONTACT_KEYS], peaks, rtol=1e-8)
    assert lowest == 0.0 and abs(res.minima["tyre_contact_force"]) < 1e-9 * w_load
    assert res.minima["tyre_force"] == pytest.approx(-w_load, rel=1e-12)
    # the force jumps at each landing from 0 to ct delta' (delta' = y' - xu' there)
    for sol, t0, _, contact in pieces:
        if contact and t0 in downs:
            xu_dot = sol(t0)[3]
            jump = CT * (yd(t0) - xu_dot)
            assert jump > 0.05 * w_load
            t = res.flights["tyre"].landing[downs.index(t0)]
            after, before = res.evaluate(np.array([t, t - 1e-9]))["tyre_contact_force"]
            assert after == pytest.approx(jump, rel=1e-7)
            assert abs(before) < 1e-9 * w_load


def test_lift_off_while_the_tyre_is_still_compressed():
    """The damper brings the force to 0 before the compression: the wheel leaves the road
    compressed and lands only once the compression has come back through zero."""
    res = _unilateral(8.0)
    (up,), (down,) = res.flights["tyre"].lift_off, res.flights["tyre"].landing
    y, yd, _ = _roads(8.0)
    base = QuarterCar(MS, MU, KS, CS, KT).model()
    states = dataclasses.replace(
        qc().model(), c=np.eye(4), d=np.zeros((4, 3)), outputs=base.states,
        units=("",) * 4, tyres=(dataclasses.replace(qc().model().tyres[0],
                                                     force_output=None),))
    st = bump_response(states, LinearDamper(CS), BUMP, 8.0, contact="unilateral")
    w_load = (MS + MU) * G
    spring = w_load + KT * (y(up) - st.evaluate(np.array([up]))["xu"][0])
    assert spring > 0.05 * w_load  # compressed at lift-off
    t = np.linspace(up, down, 50)[1:-1]
    compression = w_load + KT * (np.array([y(s) for s in t]) - st.evaluate(t)["xu"])
    assert compression[0] > 0 and compression.min() < -0.1 * w_load  # then clear of it
    np.testing.assert_allclose(res.evaluate(t)["tyre_contact_force"], 0.0,
                               atol=1e-9 * w_load)
    x = st.evaluate(np.array([down]))
    assert w_load + KT * (y(down) - x["xu"][0]) == pytest.approx(0.0, abs=1e-6 * w_load)


def test_half_car_unilateral_both_wheels_fly_as_the_reference():
    car = half_car()
    model = car.model()
    speed = 8.0
    res = bump_response(car, {}, BUMP, speed, contact="unilateral")
    y, yd, kinks = _roads(speed)
    lag = (HC_A + HC_B) / speed
    roads = [y, lambda t: y(t - lag)]
    rates = [yd, lambda t: yd(t - lag)]
    mass, damp, stiff, _, _ = hc_matrices()
    kt = [AXLES[k]["tyre_stiffness"] for k in ("front", "rear")]
    ct = [AXLES[k]["tyre_damping"] for k in ("front", "rear")]
    share = {"front": HC_B / (HC_A + HC_B), "rear": HC_A / (HC_A + HC_B)}
    loads = [(AXLES[k]["unsprung_mass"] + HC_M * share[k]) * G for k in ("front", "rear")]
    pieces, events = ref.simulate_second_order(
        mass, damp, stiff, [2, 3], kt, loads, roads, kinks + [k + lag for k in kinks],
        res.run_end, ct=ct, rates=rates)
    for tyre, (ups, downs) in zip(model.tyres, events, strict=True):
        fl = res.flights[tyre.name]
        assert fl.count == len(ups) == len(downs) >= 1, tyre.name
        np.testing.assert_allclose(fl.lift_off, ups, rtol=0, atol=1e-9)
        np.testing.assert_allclose(fl.landing, downs, rtol=0, atol=1e-9)
    assert res.lift_offs == sum(len(e[0]) for e in events)
    minv = np.linalg.inv(mass)

    def evaluate(piece, t):
        sol, _, _, contact = piece
        out = np.empty((len(HC_KEYS) + 2, t.size))
        states = sol(t)
        for k, s in enumerate(t):
            q, qd = states[:4, k], states[4:, k]
            force = -damp @ qd - stiff @ q
            tyre, total = [], []
            for i in range(2):
                if contact[i]:
                    dyn = kt[i] * (roads[i](s) - q[2 + i]) + ct[i] * (rates[i](s) - qd[2 + i])
                    force[2 + i] += kt[i] * roads[i](s) + ct[i] * (rates[i](s) - qd[2 + i])
                else:
                    dyn = -loads[i]
                    force[2 + i] += kt[i] * q[2 + i] - loads[i]
                tyre.append(dyn)
                total.append(loads[i] + dyn)
            out[:, k] = np.concatenate([hc_outputs(q, qd, minv @ force, tyre), total])
        return out

    want, lowest = ref.extreme_values(pieces, evaluate, len(HC_KEYS) + 2, n=1500)
    keys = (*HC_KEYS, "front_tyre_contact_force", "rear_tyre_contact_force")
    np.testing.assert_allclose([res.peaks[k] for k in keys], want, rtol=1e-8)
    assert abs(lowest[-2]) < 1e-9 * loads[0] and abs(lowest[-1]) < 1e-9 * loads[1]
    assert res.minima["front_tyre_contact_force"] > -1e-9 * loads[0]


def test_towards_no_tyre_damping_it_is_the_undamped_tyre():
    speed = 8.0
    bare = _unilateral(speed, car=QuarterCar(MS, MU, KS, CS, KT))
    gaps = []
    for ct in (1e-1, 1e-2, 1e-3):
        res = _unilateral(speed, ct=ct)
        assert res.lift_offs == bare.lift_offs == 1
        gaps.append(max(abs(res.peaks[k] / bare.peaks[k] - 1) for k in bare.outputs))
        dt = abs(res.flights["tyre"].landing[0] - bare.flights["tyre"].landing[0])
        assert dt < 3e-5 * ct  # [s]: the landing moves by O(ct)
    assert gaps[2] < 1e-6
    # linear in ct (the damper's force is ct delta')
    assert gaps[0] / gaps[1] == pytest.approx(10.0, rel=1e-3)
    assert gaps[1] / gaps[2] == pytest.approx(10.0, rel=1e-3)


def test_below_the_lift_off_speed_it_is_the_glued_model():
    speed = 2.0
    glued = bump_response(qc(), LinearDamper(CS), BUMP, speed)
    uni = _unilateral(speed)
    assert uni.lift_offs == 0 and uni.airborne_time == 0.0
    for key in glued.outputs:
        assert uni.peaks[key] == pytest.approx(glued.peaks[key], rel=1e-12), key
    w_load = (MS + MU) * G
    assert uni.minima["tyre_contact_force"] == pytest.approx(
        w_load + glued.minima["tyre_force"], rel=1e-12)
    # and faster the damped tyre does fly
    assert _unilateral(8.0).lift_offs == 1


def test_energy_balance_across_a_flight():
    """After the bump (flat road, ``delta = -xu``), ``E = KE + ks s^2 / 2 + W xu`` changes
    by minus the suspension damper's work plus the contact force's ``int F xu' dt``; in
    contact ``F = W + kt delta + ct delta'``, so there the tyre stores ``W delta + kt
    delta^2 / 2`` and dissipates ``ct delta'^2``; in flight ``F = 0``."""
    cs, speed = 300.0, 10.0
    base = qc(cs=cs).model()
    n = base.n_states
    states = dataclasses.replace(
        base, c=np.vstack([np.eye(n), base.c]), d=np.vstack([np.zeros((n, 3)), base.d]),
        outputs=(*base.states, *base.outputs), units=("",) * n + base.units)
    res = bump_response(states, LinearDamper(cs), BUMP, speed, contact="unilateral",
                        until=0.5)
    fl = res.flights["tyre"]
    assert fl.count == 2 and LENGTH / speed < fl.landing[0] < fl.lift_off[1]
    w_load = (MS + MU) * G
    up, down = fl.lift_off[1], fl.landing[1]
    t0 = 0.5 * (fl.landing[0] + up)
    t1 = down + 0.5 * (down - up)

    def x(t):
        return res.evaluate(np.atleast_1d(t))

    def energy(t):
        q = x(t)
        return float((0.5 * (MS * q["xs_dot"] ** 2 + MU * q["xu_dot"] ** 2
                             + KS * (q["xs"] - q["xu"]) ** 2) + w_load * q["xu"])[0])

    def damper(t):
        q = x(t)
        return float((cs * (q["xs_dot"] - q["xu_dot"]) ** 2)[0])

    def contact_power(t):
        q = x(t)
        return float((q["tyre_contact_force"] * q["xu_dot"])[0])

    def tyre_loss(t):
        return float((CT * x(t)["xu_dot"] ** 2)[0])

    def integral(f, a, b):
        return quad(f, a, b, epsabs=1e-12, epsrel=1e-12, limit=200)[0]

    spans = ((t0, up), (up, down), (down, t1))
    work = [integral(contact_power, a, b) for a, b in spans]
    lost = sum(integral(damper, a, b) for a, b in spans)
    change = energy(t1) - energy(t0)
    assert change == pytest.approx(sum(work) - lost, rel=1e-9, abs=1e-9 * w_load * HEIGHT)
    assert abs(work[1]) < 1e-9 * w_load * HEIGHT  # no force in flight
    for (a, b), w in ((spans[0], work[0]), (spans[2], work[2])):
        stored = [w_load * (-x(t)["xu"][0]) + 0.5 * KT * x(t)["xu"][0] ** 2 for t in (a, b)]
        assert w == pytest.approx(-(stored[1] - stored[0]) - integral(tyre_loss, a, b),
                                  rel=1e-9, abs=1e-9 * w_load * HEIGHT)
    assert integral(tyre_loss, *spans[0]) > 0.01 * abs(change)


# --- 3. model files and the command line ----------------------------------------------


def test_cli_unilateral_rows_match_the_reference(capsys, tmp_path):
    path = write(tmp_path, QC_FILE)
    slow, fast = cli_peaks(capsys, path, "2,8", "--contact", "unilateral")
    assert slow["lift_off"] is False and slow["lift_offs"] == 0
    assert slow["airborne_time"] == 0.0 and slow["min_contact_force"] > 0
    assert fast["lift_off"] is True and fast["lift_offs"] == 1
    assert fast["min_contact_force"] == 0.0 and fast["status"] == "ok"
    ((pieces, (ups, downs), w_load), y, yd) = _reference(8.0, 1.5)
    assert fast["airborne_time"] == pytest.approx(downs[0] - ups[0], abs=1e-9)
    peaks, _ = ref.peaks(pieces, MS, MU, KS, CS, KT, w_load, y, ct=CT, yd=yd)
    for key, want in zip(CONTACT_KEYS[:3], peaks[:3], strict=True):
        assert fast[f"peak_{key}"] == pytest.approx(want, rel=1e-8), key
    # the undamped tyre's rows differ
    plain = write(tmp_path, {k: v for k, v in QC_FILE.items() if k != "tyre_damping"},
                  "plain.json")
    (bare,) = cli_peaks(capsys, plain, "8", "--contact", "unilateral")
    assert abs(bare["airborne_time"] / fast["airborne_time"] - 1) > 1e-3


def test_half_car_file_takes_tyre_damping_per_axle(tmp_path):
    from suspension_ctrl.files import load_model

    loaded = load_model(write(tmp_path, HC_FILE))
    assert loaded.vehicle.front.tyre_damping == 300.0
    assert loaded.vehicle.rear.tyre_damping == 250.0
    assert [t.damping for t in loaded.model.tyres] == [300.0, 250.0]
    plain = load_model(write(tmp_path, {k: v for k, v in QC_FILE.items()
                                        if k != "tyre_damping"}, "plain.json"))
    assert plain.vehicle.tyre_damping == 0.0


@pytest.mark.parametrize(("obj", "needle"), [
    ({**QC_FILE, "tyre_damping": -1}, "`tyre_damping`: must be >= 0 N s/m, got -1"),
    ({**QC_FILE, "tyre_damping": "soft"}, "`tyre_damping`: must be a number"),
    ({**HC_FILE, "rear": {**AXLES["rear"], "tyre_damping": -1}},
     "`rear.tyre_damping`: must be >= 0 N s/m, got -1"),
])
def test_bad_tyre_damping(capsys, tmp_path, obj, needle):
    path = write(tmp_path, obj)
    for extra in ((), ("--contact", "unilateral")):
        code, out, err = run(capsys, "peaks", "--model", path, "--bump",
                             f"versed-sine:{LENGTH}:{HEIGHT}", "--speed", "8", *extra)
        assert code == 2 and out == ""
        assert err.startswith("suspension-ctrl: error: ") and needle in err, err
        assert len(err.strip().splitlines()) == 1
    with pytest.raises(ParameterError, match="tyre_damping"):
        QuarterCar(MS, MU, KS, CS, KT, tyre_damping=-1.0)


def test_a_damped_tyre_without_a_road_rate_input_is_refused():
    base = QuarterCar(MS, MU, KS, CS, KT).model()
    model = dataclasses.replace(base, tyres=(dataclasses.replace(base.tyres[0], damping=CT),))
    with pytest.raises(ParameterError, match="no road-velocity input"):
        bump_response(model, LinearDamper(CS), BUMP, 8.0, contact="unilateral")
