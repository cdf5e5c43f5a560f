"""Flights of a wheel in ride records: detected from the accelerometers, left out of fits.

Independent answers: the exact lift-off and landing times of a quarter car on a tyre
that never pulls (checked against DOP853 with contact events in
``tests/test_unilateral_contact.py``), sampled at 1 kHz like a record.
"""

import numpy as np
import pytest

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.hybrid.study import bump_response
from suspension_ctrl.measurements import ride
from suspension_ctrl.measurements.ride_fit import analyse_run, fit_ride
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.roads.profiles import TrapezoidBump

CAR = QuarterCar.from_frequencies(body_frequency=1.4, wheel_hop_frequency=11.0, zeta=0.33,
                                  mass_ratio=0.114, sprung_mass=350.0)
BUMP = TrapezoidBump(0.45, 0.06)
RATE = 1000.0
LEAD = 0.5


def _record(kmh: float, contact: str = "unilateral") -> tuple[ride.RideRecord, object]:
    speed = kmh / 3.6
    t = np.arange(int((LEAD + 4.0) * RATE)) / RATE
    res = bump_response(CAR, {}, BUMP, speed, contact=contact, until=4.0)
    q = res.evaluate(np.clip(t - LEAD, 0.0, None))
    q = {k: np.where(t < LEAD, 0.0, x) for k, x in q.items()}
    rec = ride.RideRecord(t, {"front_body": q["body_acceleration"],
                              "front_axle": q["wheel_acceleration"]}, source=f"{kmh} km/h")
    return rec, res


def test_flights_are_found_where_the_exact_run_flies():
    rec, res = _record(14.0)
    exact = res.flights["tyre"]
    assert exact.count == 1
    found = ride.detect_flights(rec.time, rec.body("front"), rec.axle("front"),
                                CAR.unsprung_mass / CAR.sprung_mass)
    assert len(found) == 1
    (start, end), = found
    # the estimated contact force crosses a tenth of the static load within a few samples
    # of the exact lift-off and landing
    assert abs(start - (LEAD + exact.lift_off[0])) <= 3e-3
    assert abs(end - (LEAD + exact.landing[0])) <= 3e-3


def test_no_flight_below_the_lift_off_speed_and_in_a_glued_tyre_that_pulls():
    rec, res = _record(6.0)
    assert res.lift_offs == 0
    mu = CAR.unsprung_mass / CAR.sprung_mass
    assert ride.detect_flights(rec.time, rec.body("front"), rec.axle("front"), mu) == []
    # a bilateral model pulls the wheel down at 14 km/h: the force it needs is negative,
    # which a record of a real tyre cannot show, and is reported as a flight
    rec, res = _record(14.0, contact="bilateral")
    assert res.minima["tyre_force"] < -(CAR.sprung_mass + CAR.unsprung_mass) * 9.81
    assert len(ride.detect_flights(rec.time, rec.body("front"), rec.axle("front"), mu)) >= 1


def test_fit_leaves_out_the_runs_that_flew_and_says_why():
    runs = [analyse_run(_record(kmh)[0], BUMP, speed=kmh / 3.6) for kmh in (4.0, 6.0, 8.0,
                                                                              14.0)]
    flew = [r.axles["front"].lift_off for r in runs]
    assert flew == [False, False, False, True]
    fit = fit_ride(runs, BUMP)
    front = fit.axles["front"]
    assert [x["file"] for x in front.excluded] == ["14.0 km/h"]
    assert "left the road" in front.excluded[0]["reason"]
    assert list(front.speeds) == pytest.approx([4 / 3.6, 6 / 3.6, 8 / 3.6])
    assert front.values["damping_ratio"] == pytest.approx(0.33, rel=1e-3)
    assert front.to_dict()["excluded_runs"][0]["speed"] == pytest.approx(14 / 3.6)
    with pytest.raises(ParameterError, match="wheel on the road"):
        fit_ride([runs[0], runs[3]], BUMP)


def test_bad_input():
    t = np.arange(10) / RATE
    with pytest.raises(ParameterError, match="`mass_ratio`"):
        ride.detect_flights(t, np.zeros(10), np.zeros(10), 0.0)
    with pytest.raises(ParameterError, match="`threshold`"):
        ride.detect_flights(t, np.zeros(10), np.zeros(10), 0.1, threshold=1.5)
