"""ISO 8608 road classes and the exact random-road r.m.s. against independent answers.

References: the classes' published roughness (ISO 8608: 16e-6 m^3 for A up to 262144e-6
for H); the quarter car's closed form ``sigma^2(body acc.) = q (cs^2 kt + ks^2 (ms +
mu)) / (2 cs ms^2)`` on a white road velocity of intensity q; frequency-domain
integration of each output's spectrum with ``scipy.integrate.quad``.
"""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from suspension_ctrl.analysis.random_response import white_road_rms
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.random import (
    class_bounds,
    class_roughness,
    displacement_psd,
    road_class,
    velocity_intensity,
)

MS, MU, KS, CS, KT = 250.0, 35.0, 16000.0, 1000.0, 160000.0
PUBLISHED = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6,
             "F": 16384e-6, "G": 65536e-6, "H": 262144e-6}


def test_classes_are_the_published_roughness():
    for name, gd in PUBLISHED.items():
        assert class_roughness(name) == pytest.approx(gd, rel=1e-15)
        assert class_roughness(name.lower()) == pytest.approx(gd, rel=1e-15)
        lo, hi = class_bounds(name)
        assert hi == pytest.approx(2 * gd, rel=1e-15)
        assert lo == (0.0 if name == "A" else pytest.approx(gd / 2, rel=1e-15))
        assert road_class(gd) == name
        assert road_class(1.9 * gd) == name
    assert road_class(2.1 * PUBLISHED["C"]) == "D"
    assert road_class(1e-9) == "A"


def test_psd_law_and_intensity():
    gd = PUBLISHED["C"]
    assert displacement_psd(0.1, gd) == pytest.approx(gd, rel=1e-15)
    assert displacement_psd(1.0, gd) == pytest.approx(gd / 100, rel=1e-14)
    assert displacement_psd(1.0, gd, waviness=3.0) == pytest.approx(gd / 1000, rel=1e-14)
    # one-sided velocity PSD (2 pi n V)^2 Gd(n) / V at temporal frequency f = n V: flat,
    # and equal to twice the intensity
    speed = 20.0
    n = np.array([0.05, 0.3, 2.0])
    psd_velocity = (2 * np.pi * n * speed) ** 2 * displacement_psd(n, gd) / speed
    np.testing.assert_allclose(psd_velocity, 2 * velocity_intensity(gd, speed), rtol=1e-13)


def test_quarter_car_body_acceleration_closed_form():
    for speed, name in ((10.0, "B"), (25.0, "D")):
        gd = PUBLISHED[name]
        q = 2 * math.pi**2 * gd * 0.1**2 * speed
        want = math.sqrt(q * (CS**2 * KT + KS**2 * (MS + MU)) / (2 * CS * MS**2))
        got = white_road_rms(QuarterCar(MS, MU, KS, CS, KT), speed, gd)
        assert got.rms["body_acceleration"] == pytest.approx(want, rel=1e-12)


def _spectral_rms(model, j, q, delays=None):
    """sqrt((q / pi) int_0^inf |H_rate(i w)|^2 dw), H_rate the response to the road's rate,
    every wheel on one track: wheel i's road delayed by ``delays[i]`` (factor
    exp(-i w tau_i))."""
    a, b, c, d = model.road_matrices()
    n = a.shape[0]
    if delays is None:
        delays = np.zeros(model.n_wheels)

    def h2(w):
        s = 1j * w
        u = np.zeros(b.shape[1], complex)
        for k, ri in enumerate(model.inputs):
            shift = np.exp(-s * delays[ri.wheel])
            u[k] = shift / s if ri.signal == "displacement" else shift
        x = np.linalg.solve(s * np.eye(n) - a, b @ u)
        return abs(c[j] @ x + d[j] @ u) ** 2

    edges = np.concatenate([[0.0], np.geomspace(1e-3, 1.0, 10), np.linspace(1.0, 300.0, 60)[1:],
                            np.geomspace(300.0, 1e6, 120)[1:]])
    total = sum(quad(h2, lo, hi, epsabs=0, epsrel=1e-12, limit=400)[0]
                for lo, hi in zip(edges[:-1], edges[1:], strict=True))
    top = edges[-1]
    total += top * h2(top)
    return math.sqrt(q / math.pi * total)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
@pytest.mark.parametrize("ct", [0.0, 300.0])
def test_every_finite_output_against_frequency_integration(ct):
    car = QuarterCar(MS, MU, KS, CS, KT, tyre_damping=ct)
    model = car.model()
    gd, speed = PUBLISHED["C"], 15.0
    res = white_road_rms(car, speed, gd)
    q = velocity_intensity(gd, speed)
    assert res.rms, "no output had a finite variance"
    for name, value in res.rms.items():
        want = _spectral_rms(model, model.output_index(name), q)
        assert value == pytest.approx(want, rel=1e-8), name
    # the body's height follows the road's: infinite variance, with the reason
    assert "body_displacement" in res.infinite and "static gain" in res.infinite[
        "body_displacement"]
    if ct > 0:  # the tyre damper passes the road's white rate straight to the wheel
        assert "wheel_acceleration" in res.infinite
        assert "feedthrough" in res.infinite["wheel_acceleration"]


def test_sdof_absolute_acceleration_is_refused_with_the_reason():
    sdof = SDOF.from_physical(300.0, 20000.0, 1500.0)
    res = white_road_rms(sdof, 10.0, PUBLISHED["B"])
    model = sdof.model()
    acc = [o for o in model.outputs if "acceleration" in o]
    assert acc and all(o in res.infinite for o in acc)
    assert all("feedthrough" in res.infinite[o] for o in acc)


def test_bad_input():
    car = QuarterCar(MS, MU, KS, CS, KT)
    with pytest.raises(ParameterError, match="speed"):
        white_road_rms(car, 0.0, 1e-4)
    with pytest.raises(ParameterError, match="roughness"):
        white_road_rms(car, 10.0, -1e-4)
    with pytest.raises(ParameterError, match="class"):
        class_roughness("J")
    with pytest.raises(ParameterError, match="above class H"):
        road_class(1.0)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_half_car_with_the_wheelbase_delay_against_frequency_integration():
    from suspension_ctrl.models.half_car import Axle, HalfCar

    car = HalfCar(1200.0, 1600.0, front=Axle(1.1, 40.0, 25000.0, 1800.0, 200000.0),
                  rear=Axle(1.5, 40.0, 22000.0, 1600.0, 200000.0))
    model = car.model()
    gd, speed = PUBLISHED["C"], 12.0
    res = white_road_rms(car, speed, gd)
    q = velocity_intensity(gd, speed)
    delays = model.delays(speed)
    assert delays[1] == pytest.approx(2.6 / speed)
    for name in ("body_acceleration", "pitch_acceleration", "front_tyre_force"):
        want = _spectral_rms(model, model.output_index(name), q, delays)
        assert res.rms[name] == pytest.approx(want, rel=1e-7), name
    assert not res.infinite  # every output of the half car has a finite variance


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_weighted_body_acceleration_against_frequency_integration():
    from suspension_ctrl.comfort.random_road import weighted_road_rms
    from suspension_ctrl.comfort.weighting import weighting_response

    car = QuarterCar(MS, MU, KS, CS, KT)
    model = car.model()
    gd, speed = PUBLISHED["C"], 20.0
    q = velocity_intensity(gd, speed)
    a, b, c, d = model.road_matrices()
    j = model.output_index("body_acceleration")

    def h2(w):
        s = 1j * w
        x = np.linalg.solve(s * np.eye(a.shape[0]) - a, b[:, 0] / s)
        wk = weighting_response("Wk", w / (2 * np.pi))
        return abs((c[j] @ x + d[j, 0] / s) * wk) ** 2

    edges = np.concatenate([[0.0], np.geomspace(1e-3, 1e6, 121)])
    total = sum(quad(h2, lo, hi, epsabs=0, epsrel=1e-12, limit=200)[0]
                for lo, hi in zip(edges[:-1], edges[1:], strict=True))
    want = math.sqrt(q / math.pi * total)
    got = weighted_road_rms(car, speed, gd)
    assert got == pytest.approx(want, rel=1e-8)
    # the weighting lowers it (Wk passes little above 16 Hz and below 1 Hz)
    assert got < white_road_rms(car, speed, gd).rms["body_acceleration"]
    with pytest.raises(ParameterError, match="no finite variance"):
        weighted_road_rms(car, speed, gd, output="body_displacement")


def test_any_waviness_by_quadrature():
    from suspension_ctrl.analysis.random_response import road_rms

    car = QuarterCar(MS, MU, KS, CS, KT)
    gd, speed = PUBLISHED["C"], 20.0
    # next to w = 2 the quadrature meets the Lyapunov answer
    near = road_rms(car, speed, gd, waviness=2.0 + 1e-12)
    exact = white_road_rms(car, speed, gd)
    for name, value in exact.rms.items():
        assert near.rms[name] == pytest.approx(value, rel=1e-9), name
    # w = 3 against the test's own integral of |H|^2 Gd(f/V)/V over f, travel only
    model = car.model()
    a, b, c, d = model.road_matrices()
    j = model.output_index("suspension_travel")

    def g(f):
        s = 2j * np.pi * f
        h = c[j] @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b[:, 0]) + d[j, 0]
        return abs(h) ** 2 * gd * (f / (0.1 * speed)) ** -3.0 / speed

    edges = np.concatenate([[0.0], np.geomspace(1e-6, 1e4, 101)])
    want = math.sqrt(sum(quad(g, lo, hi, epsabs=0, epsrel=1e-12, limit=200)[0]
                         for lo, hi in zip(edges[:-1], edges[1:], strict=True)))
    got = road_rms(car, speed, gd, waviness=3.0)
    assert got.rms["suspension_travel"] == pytest.approx(want, rel=1e-8)
    # the body's height follows the road's: infinite for every w
    assert "body_displacement" in got.infinite


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_a_difference_of_delayed_heights_has_a_finite_variance():
    """The half car's pitch angle follows ``(y_f - y_r) / L`` statically: no net static
    gain, so its variance is finite; against the spectral integral with the delay."""
    from suspension_ctrl.models.contract import Model
    from suspension_ctrl.models.half_car import Axle, HalfCar

    car = HalfCar(1200.0, 1600.0, front=Axle(1.1, 40.0, 25000.0, 1800.0, 200000.0),
                  rear=Axle(1.5, 40.0, 22000.0, 1600.0, 200000.0))
    base = car.model()
    extra = np.zeros((3, base.a.shape[0]))
    for k, state in enumerate(("theta", "z", "xf")):
        extra[k, base.states.index(state)] = 1.0
    model = Model(base.a, base.b, np.vstack([base.c, extra]),
                  np.vstack([base.d, np.zeros((3, base.d.shape[1]))]), base.inputs,
                  (*base.outputs, "pitch", "bounce", "front_wheel"),
                  base.wheel_positions, states=base.states, dampers=base.dampers)
    gd = PUBLISHED["C"]
    for speed in (8.0,):
        res = white_road_rms(model, speed, gd)
        q = velocity_intensity(gd, speed)
        want = _spectral_rms(model, model.output_index("pitch"), q, model.delays(speed))
        assert res.rms["pitch"] == pytest.approx(want, rel=1e-7)
        # a net static gain (the bounce and a wheel follow the road) stays infinite
        assert "static gain" in res.infinite["bounce"]
        assert "static gain" in res.infinite["front_wheel"]


def test_half_car_delayed_covariance_against_long_simulations_of_realisations():
    """The Sylvester terms against the sample mean squares of long simulated rides: twelve
    Gaussian realisations of 600 m at 0.05 m, the front wheel on the road and the rear
    on the same samples 52 spacings (the 2.6 m wheelbase) later, stepped exactly (the
    road is linear between samples: first-order hold, ``scipy.signal.lsim``); 99 %
    intervals from the twelve. The same rides with both wheels in phase (no delay) give a
    pitch acceleration that the interval excludes."""
    from scipy.signal import lsim
    from scipy.stats import t as student

    from suspension_ctrl.models.half_car import Axle, HalfCar
    from suspension_ctrl.roads.random import road_realisation

    car = HalfCar(1200.0, 1600.0, front=Axle(1.1, 40.0, 25000.0, 1800.0, 200000.0),
                  rear=Axle(1.5, 40.0, 22000.0, 1600.0, 200000.0))
    model = car.model()
    a, b, c, d = model.road_matrices()
    gd, speed, dx = PUBLISHED["C"], 15.0, 0.05
    lag = round(2.6 / dx)
    names = ("pitch_acceleration", "front_body_acceleration", "rear_travel")
    rows = [model.output_index(n) for n in names]
    squares = {True: [], False: []}
    for seed in range(12):
        road = road_realisation(gd, 600.0, spacing=dx, seed=seed, amplitudes="gaussian")
        y = road.height_samples[:-1]
        t = dx * np.arange(y.size) / speed
        for delayed in (True, False):
            u = np.column_stack([y, np.roll(y, lag) if delayed else y])
            # two periods: the second is the stationary ride
            _, out, _ = lsim((a, b, c, d), np.vstack([u, u]),
                             np.concatenate([t, t + t[-1] + t[1]]))
            second = out[y.size:, rows]
            squares[delayed].append(np.mean(second**2, axis=0))
    exact = white_road_rms(car, speed, gd).rms
    for delayed in (True, False):
        ms = np.array(squares[delayed])
        half = student.ppf(0.995, ms.shape[0] - 1) * ms.std(axis=0, ddof=1) / math.sqrt(
            ms.shape[0])
        low, high = np.sqrt(ms.mean(axis=0) - half), np.sqrt(ms.mean(axis=0) + half)
        inside = [low[k] <= exact[n] <= high[k] for k, n in enumerate(names)]
        if delayed:
            assert all(inside), (names, low, high, [exact[n] for n in names])
        else:
            assert not inside[0]  # in phase, the pitch is far too small
