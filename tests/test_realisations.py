"""R.m.s. on random roads from exact runs over realisations, against independent answers.

References: the quarter car's equations integrated by ``scipy.integrate.solve_ivp``
(DOP853 at rtol 1e-11, stopped at every knot of the road) on the same realisation, with
a linear and with a bi-state damper, and the mean square of the dense solution by
composite Simpson's rule on each knot interval; the exact Lyapunov r.m.s. of the linear
car, which the realisations' confidence interval must hold.
"""

import math

import numpy as np
import pytest
from scipy.integrate import simpson, solve_ivp

from suspension_ctrl.analysis.random_response import white_road_rms
from suspension_ctrl.comfort.realisations import realisation_kernel, realisation_rms
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.hybrid.dampers import JounceRebound, LinearDamper
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.roads.random import road_realisation

MS, MU, KS, CS, KT = 250.0, 35.0, 16000.0, 1000.0, 160000.0
GD_C = 256e-6  # class C, Gd(n0) [m^3]


def reference_mean_squares(road, speed, warmup, c_jounce, c_rebound):
    """Mean squares of xs'', xs - xu and kt (y - xu) over the window, from the ODE."""
    dist, height = road.knots()
    times = dist / speed
    slope = np.diff(height) / np.diff(times)

    def rhs(t, x, k):
        xs, vs, xu, vu = x
        y = height[k] + slope[k] * (t - times[k])
        rel = vs - vu
        f = (c_rebound if rel > 0 else c_jounce) * rel
        fs = KS * (xs - xu) + f
        return [vs, -fs / MS, vu, (fs + KT * (y - xu)) / MU]

    start = warmup / speed
    x = np.zeros(4)
    acc, travel, tyre, span = 0.0, 0.0, 0.0, 0.0
    for k in range(times.size - 1):
        t0, t1 = times[k], times[k + 1]
        def event(t, x, k):
            return x[1] - x[3]

        # the bi-state damper's switches (zeros of the relative velocity) split the
        # interval for the quadrature: the solution's third derivative jumps there
        sol = solve_ivp(rhs, (t0, t1), x, method="DOP853", rtol=1e-11, atol=1e-14,
                        args=(k,), dense_output=True, events=event)
        x = sol.y[:, -1]
        if t1 <= start:
            continue
        cuts = np.unique(np.concatenate([[max(t0, start), t1], sol.t_events[0]]))
        cuts = cuts[cuts >= max(t0, start)]
        for a, b in zip(cuts[:-1], cuts[1:], strict=True):
            tt = np.linspace(a, b, 33)
            xs, vs, xu, vu = sol.sol(tt)
            y = height[k] + slope[k] * (tt - times[k])
            rel = vs - vu
            f = np.where(rel > 0, c_rebound, c_jounce) * rel
            xdd = -(KS * (xs - xu) + f) / MS
            acc += simpson(xdd**2, x=tt)
            travel += simpson((xs - xu) ** 2, x=tt)
            tyre += simpson((KT * (y - xu)) ** 2, x=tt)
            span += b - a
    return acc / span, travel / span, tyre / span


@pytest.mark.parametrize("damper, cj, cr", [(LinearDamper(CS), CS, CS),
                                            (JounceRebound(1600.0, 0.4), 640.0, 1600.0)])
def test_one_realisation_against_the_ode(damper, cj, cr):
    speed, length, spacing, warmup = 15.0, 30.0, 0.25, 8.0
    road = road_realisation(GD_C, length, spacing=spacing, seed=3, amplitudes="gaussian")
    cols = realisation_kernel(np.array([3]), np.array([speed]),
                              model=QuarterCar(MS, MU, KS, CS, KT), dampers=damper,
                              roughness=GD_C, waviness=2.0, length=length, spacing=spacing,
                              warmup=warmup, contact="bilateral",
                              outputs=("body_acceleration", "suspension_travel",
                                       "tyre_force"))
    want = reference_mean_squares(road, speed, warmup, cj, cr)
    got = [cols[f"ms_{k}"][0] for k in ("body_acceleration", "suspension_travel",
                                         "tyre_force")]
    np.testing.assert_allclose(got, want, rtol=1e-7)


def test_linear_damper_interval_holds_the_lyapunov_rms():
    """Eight 150 m realisations at 0.1 m: the 99 % interval holds the exact r.m.s. of the
    body's acceleration and the travel (short wavelengths, which the tyre force feels,
    are cut by the spacing and are not compared)."""
    car = QuarterCar(MS, MU, KS, CS, KT)
    speed = 20.0
    est = realisation_rms(car, LinearDamper(CS), speed, GD_C, realisations=8, length=150.0,
                          spacing=0.1, warmup=30.0, seed=11, confidence=0.99,
                          outputs=("body_acceleration", "suspension_travel"))
    exact = white_road_rms(car, speed, GD_C)
    for name, width in (("body_acceleration", 0.15), ("suspension_travel", 0.5)):
        assert est.low[name] <= exact.rms[name] <= est.high[name], name
        # the interval says something (the travel follows long, rarer wavelengths)
        assert est.relative_halfwidth(name) < width, name
    assert est.realisations == 8 and est.mean_squares["body_acceleration"].size == 8
    # a road twice as rough in Gd gives sqrt(2) times the r.m.s. on the same seeds
    rough = realisation_rms(car, LinearDamper(CS), speed, 2 * GD_C, realisations=2,
                            length=150.0, spacing=0.1, warmup=30.0, seed=11,
                            outputs=("body_acceleration",))
    first = est.mean_squares["body_acceleration"][:2]
    np.testing.assert_allclose(rough.mean_squares["body_acceleration"], 2 * first,
                               rtol=1e-9)
    row = est.to_dict()
    assert row["rms_body_acceleration_low"] < row["rms_body_acceleration"] < row[
        "rms_body_acceleration_high"]
    assert math.isclose(row["speed"], speed)


@pytest.mark.parametrize("kwargs, name", [
    ({"speed": 0.0}, "speed"), ({"roughness": -1.0}, "roughness"),
    ({"realisations": 1}, "realisations"), ({"length": 30.0}, "length"),
    ({"confidence": 1.5}, "confidence"), ({"outputs": ("pitch",)}, "outputs"),
    ({"spacing": 0.0}, "spacing"),
])
def test_bad_input_names_the_parameter(kwargs, name):
    args = {"speed": 20.0, "roughness": GD_C}
    args.update(kwargs)
    with pytest.raises(ParameterError, match=f"`{name}`"):
        realisation_rms(QuarterCar(MS, MU, KS, CS, KT), LinearDamper(CS), args.pop("speed"),
                        args.pop("roughness"), **args)


def test_weighted_output_against_the_weighted_linear_model():
    """Wk on the body's acceleration of one realisation: the hybrid run's output weighted
    by the sampled first-order hold against the exact linear engine's solution of the
    model with the weighting appended (``weighted_model``), squared and integrated by
    Simpson's rule on a fine grid."""
    from suspension_ctrl.comfort.bump import weighted_model
    from suspension_ctrl.engine.response import road_response

    car = QuarterCar(MS, MU, KS, CS, KT)
    speed, length, spacing, warmup = 15.0, 45.0, 0.1, 15.0
    cols = realisation_kernel(np.array([4]), np.array([speed]), model=car,
                              dampers=LinearDamper(CS), roughness=GD_C, waviness=2.0,
                              length=length, spacing=spacing, warmup=warmup,
                              contact="bilateral", outputs=(),
                              weighted=(("body_acceleration", "Wk"),))
    road = road_realisation(GD_C, length, spacing=spacing, seed=4, amplitudes="gaussian")
    exact = road_response(weighted_model(car), road, speed)
    t = np.linspace(warmup / speed, length / speed, 40001)
    y = exact.evaluate(t)[exact.outputs.index("weighted_body_acceleration")]
    want = simpson(y**2, x=t) / (t[-1] - t[0])
    assert cols["ms_weighted_body_acceleration"][0] == pytest.approx(want, rel=3e-4)
    # and the weighting matters: the unweighted mean square is far from it
    plain = realisation_kernel(np.array([4]), np.array([speed]), model=car,
                               dampers=LinearDamper(CS), roughness=GD_C, waviness=2.0,
                               length=length, spacing=spacing, warmup=warmup,
                               contact="bilateral", outputs=("body_acceleration",))
    assert abs(plain["ms_body_acceleration"][0] / want - 1) > 0.1
