"""Unilateral tyre contact: the exact hybrid run against independent answers.

References: DOP853 at rtol 1e-11 with terminal contact events on equations written
here from the physics (``tests/unilateral_reference.py``); the ballistic flight of the
centre of mass; the energy balance across lift-off and landing; the bilateral model
below the lift-off speed.
"""

import dataclasses

import numpy as np
import pytest
from scipy.integrate import quad

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.hybrid.dampers import LinearDamper
from suspension_ctrl.hybrid.study import bump_response
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import TrapezoidBump, VersedSineBump
from tests import unilateral_reference as ref

MS, MU, KS, CS, KT, G = 250.0, 35.0, 16000.0, 1000.0, 160000.0, 9.81
QC = QuarterCar(MS, MU, KS, CS, KT)
LENGTH, HEIGHT = 0.45, 0.06
BUMPS = {"versed-sine": VersedSineBump(height=HEIGHT, length=LENGTH),
         "trapezoid": TrapezoidBump(LENGTH, HEIGHT)}
QC_KEYS = ("body_acceleration", "wheel_acceleration", "suspension_travel",
           "tyre_contact_force")


def _unilateral(car=QC, cs=CS, bump="versed-sine", speed=8.0, **kw):
    return bump_response(car, LinearDamper(cs), BUMPS[bump], speed, contact="unilateral",
                         **kw)


@pytest.mark.parametrize(("bump", "speed"), [("versed-sine", 8.0), ("trapezoid", 5.0)])
def test_events_and_peaks_match_dop853_with_events(bump, speed):
    res = _unilateral(bump=bump, speed=speed)
    y, kinks = ref.road(bump, LENGTH, HEIGHT, speed)
    pieces, (ups, downs), w_load = ref.simulate(MS, MU, KS, CS, KT, G, y, kinks, res.run_end)
    flights = res.flights["tyre"]
    assert flights.count == len(ups) == 1
    np.testing.assert_allclose(flights.lift_off, ups, rtol=0, atol=1e-10)
    np.testing.assert_allclose(flights.landing, downs, rtol=0, atol=1e-10)
    assert res.airborne_time == pytest.approx(downs[0] - ups[0], abs=1e-10)
    peaks, lowest = ref.peaks(pieces, MS, MU, KS, CS, KT, w_load, y)
    got = np.array([res.peaks[k] for k in QC_KEYS])
    np.testing.assert_allclose(got, peaks, rtol=1e-9)
    assert lowest == 0.0 and abs(res.minima["tyre_contact_force"]) < 1e-9 * w_load
    # the dynamic tyre force is minus the static load in flight
    assert res.minima["tyre_force"] == pytest.approx(-w_load, rel=1e-12)


def test_repeated_hops_match_dop853():
    res = _unilateral(cs=300.0, speed=6.0)
    y, kinks = ref.road("versed-sine", LENGTH, HEIGHT, 6.0)
    _, (ups, downs), _ = ref.simulate(MS, MU, KS, 300.0, KT, G, y, kinks, res.run_end)
    flights = res.flights["tyre"]
    assert flights.count == len(ups) >= 3
    np.testing.assert_allclose(flights.lift_off, ups, atol=1e-9)
    np.testing.assert_allclose(flights.landing, downs, atol=1e-9)


def test_flight_is_ballistic():
    res = _unilateral(speed=8.0)
    (up,), (down,) = res.flights["tyre"].lift_off, res.flights["tyre"].landing
    t = np.linspace(up, down, 9)[1:-1]
    q = res.evaluate(t)
    # total momentum: ms xs'' + mu xu'' = -(ms + mu) g while nothing touches the road
    com_acc = (MS * q["body_acceleration"] + MU * q["wheel_acceleration"]) / (MS + MU)
    np.testing.assert_allclose(com_acc, -G, rtol=1e-11)
    # and its height is a parabola of curvature -g
    xs = q["body_displacement"]
    xu = xs - q["suspension_travel"]
    com = (MS * xs + MU * xu) / (MS + MU)
    coef = np.polyfit(t - up, com, 2)
    assert coef[0] == pytest.approx(-G / 2, rel=1e-9)
    np.testing.assert_allclose(np.polyval(coef, t - up), com, atol=1e-13)
    np.testing.assert_allclose(q["tyre_contact_force"], 0.0, atol=1e-9 * MS * G)


def test_energy_balance_across_lift_off_and_landing():
    """E = kinetic + suspension spring + tyre potential U(delta), with U = kt delta^2/2
    on the road and U = kt ds^2 / 2 - W (delta + ds) off it (ds = W / kt the static
    compression): after the bump it falls by the damper's work alone."""
    base = QC.model()
    n = base.n_states
    states = dataclasses.replace(
        base, c=np.eye(n), d=np.zeros((n, base.b.shape[1])), outputs=base.states,
        units=("",) * n, tyres=(dataclasses.replace(base.tyres[0], force_output=None),))
    speed, cs = 6.0, 300.0
    res = bump_response(states, LinearDamper(cs), BUMPS["versed-sine"], speed,
                        contact="unilateral")
    w_load, ds = (MS + MU) * G, (MS + MU) * G / KT
    end = LENGTH / speed
    # the second flight: after the bump, on flat road
    up, down = res.flights["tyre"].lift_off[1], res.flights["tyre"].landing[1]
    assert res.flights["tyre"].landing[0] < up and end < up

    def energy(t):
        x = res.evaluate(np.atleast_1d(t))
        xs, vs, xu, vu = (x[k] for k in ("xs", "xs_dot", "xu", "xu_dot"))
        delta = -xu
        tyre = np.where(delta >= -ds, 0.5 * KT * delta**2, 0.5 * KT * ds**2 - w_load * (delta + ds))
        return 0.5 * (MS * vs**2 + MU * vu**2 + KS * (xs - xu) ** 2) + tyre

    def power(t):
        x = res.evaluate(np.atleast_1d(t))
        return float((cs * (x["xs_dot"] - x["xu_dot"]) ** 2)[0])

    t0 = 0.5 * (res.flights["tyre"].landing[0] + up)
    t1 = 0.5 * (down + res.flights["tyre"].lift_off[2])
    work = sum(quad(power, a, b, epsabs=1e-13, epsrel=1e-12, limit=200)[0]
               for a, b in ((t0, up), (up, down), (down, t1)))
    e0, e1 = energy(t0)[0], energy(t1)[0]
    assert e0 - e1 == pytest.approx(work, rel=1e-9)
    assert e0 > e1 > 0


def test_below_the_lift_off_speed_it_is_the_bilateral_model():
    speed = 2.0
    bil = bump_response(QC, LinearDamper(CS), BUMPS["trapezoid"], speed)
    uni = _unilateral(bump="trapezoid", speed=speed)
    assert uni.lift_offs == 0 and uni.airborne_time == 0.0
    for key in bil.outputs:
        assert uni.peaks[key] == pytest.approx(bil.peaks[key], rel=1e-12), key
    w_load = (MS + MU) * G
    assert uni.minima["tyre_contact_force"] == pytest.approx(
        w_load + bil.minima["tyre_force"], rel=1e-12)
    assert uni.minima["tyre_contact_force"] > 0


def test_half_car_matches_dop853_with_events():
    from suspension_ctrl.models.half_car import HalfCar

    hc = HalfCar(600.0, 600.0 * 1.2 * 1.4, {"distance": 1.2, "unsprung_mass": 35.0,
                                             "suspension_stiffness": 20000.0,
                                             "suspension_damping": 1200.0,
                                             "tyre_stiffness": 180000.0},
                 {"distance": 1.4, "unsprung_mass": 30.0, "suspension_stiffness": 18000.0,
                  "suspension_damping": 1000.0, "tyre_stiffness": 180000.0})
    model = hc.model()
    speed = 6.0
    dampers = {p.name: LinearDamper(p.coefficient) for p in model.dampers}
    res = bump_response(hc, dampers, BUMPS["trapezoid"], speed, contact="unilateral")
    mass, damp, stiff, _ = hc.second_order()
    lag = hc.wheelbase / speed
    y0, kinks = ref.road("trapezoid", LENGTH, HEIGHT, speed)
    loads = [t.static_mass * G for t in model.tyres]
    kts = [t.stiffness for t in model.tyres]
    pieces, events = ref.simulate_second_order(
        mass, damp, stiff, [2, 3], kts, loads, [y0, lambda t: y0(t - lag)],
        kinks + [k + lag for k in kinks], res.run_end)
    for tyre, (ups, downs) in zip(model.tyres, events, strict=True):
        fl = res.flights[tyre.name]
        assert fl.count == len(ups) >= 1, tyre.name
        np.testing.assert_allclose(fl.lift_off, ups, atol=1e-9)
        np.testing.assert_allclose(fl.landing, downs, atol=1e-9)
    # the front body acceleration at a few times, from the reference's states
    t = np.linspace(0.0, res.run_end, 41)[1:-1]
    got = res.evaluate(t)["front_wheel_acceleration"]
    want = np.empty(t.size)
    minv = np.linalg.inv(mass)
    for i, tt in enumerate(t):
        sol, _, _, contact = next(p for p in pieces if p[1] <= tt <= p[2])
        x = sol(tt)
        q, qd = x[:4], x[4:]
        force = -damp @ qd - stiff @ q
        for k, (w, road) in enumerate(zip([2, 3], [y0, lambda s: y0(s - lag)], strict=True)):
            force[w] += kts[k] * road(tt) if contact[k] else kts[k] * q[w] - loads[k]
        want[i] = (minv @ force)[2]
    scale = np.max(np.abs(want))
    np.testing.assert_allclose(got, want, atol=1e-8 * scale)


def test_bad_input():
    with pytest.raises(ParameterError, match="no tyre"):
        bump_response(SDOF.from_physical(100.0, 1e4, 600.0), LinearDamper(600.0),
                      BUMPS["versed-sine"],
                      5.0, contact="unilateral")
    with pytest.raises(ParameterError, match="`gravity`"):
        _unilateral(gravity=0.0)
    with pytest.raises(ParameterError, match="`contact`"):
        bump_response(QC, LinearDamper(CS), BUMPS["versed-sine"], 5.0, contact="sticky")


def test_lift_off_speed_falls_with_gravity():
    """Less gravity, a lighter static load: the wheel leaves the road at a lower speed."""
    assert _unilateral(bump="trapezoid", speed=3.25, gravity=9.81).lift_offs == 0
    light = _unilateral(bump="trapezoid", speed=3.25, gravity=2.0)
    assert light.lift_offs >= 1 and light.airborne_time > 0
