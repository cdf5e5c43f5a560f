"""The hybrid layer on the model contract: any model, one damper per port, several wheels.

The two-wheel model here is a rigid bar (mass, pitch inertia) on two spring-damper-tyre
corners with two unsprung masses, wheels ``L = a + b`` apart: its matrices are written
below from Newton's equations, and the reference integration (event-restarted DOP853)
uses its own right-hand side, written separately from the same equations.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from suspension_ctrl import hybrid
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.contract import DamperPort, Model, RoadInput
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import TrapezoidBump, VersedSineBump

TWO_PI = 2.0 * math.pi

#: mass, pitch inertia, CG behind the front axle a, ahead of the rear axle b, unsprung
#: masses, suspension and tyre stiffnesses, linear damper coefficients
CAR = {"m": 1200.0, "j": 1500.0, "a": 1.1, "b": 1.4, "mu": (40.0, 45.0),
       "ks": (2.2e4, 2.6e4), "kt": (2.0e5, 2.1e5), "c": (1800.0, 2000.0)}
OUTPUTS = ("body_acceleration", "pitch_acceleration", "front_body_acceleration",
           "rear_body_acceleration", "front_wheel_acceleration", "rear_wheel_acceleration",
           "front_travel", "rear_travel", "front_tyre_force", "rear_tyre_force",
           "front_travel_rate", "rear_travel_rate")


# --- the two-wheel model: matrices from Newton's equations ---------------------------


def corner_rows(p):
    """Body displacement at the front and rear corners over (zb, th, zuf, zur)."""
    return np.array([[1.0, -p["a"], 0.0, 0.0], [1.0, p["b"], 0.0, 0.0]])


def bar_model(p=CAR, *, energy=True, tyre_damping=0.0):
    """The contract: states (zb, th, zuf, zur) and their rates; inputs y_front, y_rear,
    then the tension forces of the front and rear dampers.

    Body: ``m zb'' = -sum(F_i)``, ``j th'' = a F_f - b F_r`` with ``F_i = ks_i s_i +
    f_i`` (``s_i`` the travel, corner minus wheel; front corner ``zb - a th``, rear
    ``zb + b th``); wheels ``mu_i zu_i'' = F_i + kt_i (y_i - zu_i)``; the linear
    dampers ``f_i = c_i s_i'`` are in ``A``.
    """
    m, j = p["m"], p["j"]
    mu, ks, kt, c = (np.array(p[k]) for k in ("mu", "ks", "kt", "c"))
    cor = corner_rows(p)
    travel = cor - np.array([[0, 0, 1.0, 0], [0, 0, 0, 1.0]])  # s_i over positions
    mass = np.diag([m, j, mu[0], mu[1]])
    kmat = np.zeros((4, 4))
    cmat = np.zeros((4, 4))
    for i in range(2):
        kmat += ks[i] * np.outer(travel[i], travel[i])
        cmat += c[i] * np.outer(travel[i], travel[i])
    kmat[2, 2] += kt[0]
    kmat[3, 3] += kt[1]
    cmat[2, 2] += tyre_damping
    cmat[3, 3] += tyre_damping
    minv = np.linalg.inv(mass)
    a = np.block([[np.zeros((4, 4)), np.eye(4)], [-minv @ kmat, -minv @ cmat]])
    # road: kt_i y_i on wheel i; damper tension f_i acts as -f_i travel_i (pulls the
    # corner down, the wheel up)
    broad = np.zeros((8, 2))
    broad[6, 0] = kt[0] / mu[0]
    broad[7, 1] = kt[1] / mu[1]
    bforce = np.zeros((8, 2))
    for i in range(2):
        bforce[4:, i] = -minv @ travel[i]
    b = np.hstack([broad, bforce])
    # outputs
    acc = np.hstack([a[4:], b[4:]])  # rows of (zb'', th'', zuf'', zur'') over (x, u)
    corner_acc = cor @ acc  # front and rear body accelerations
    zero_u = np.zeros(4)
    travel_x = np.hstack([travel, np.zeros((2, 4))])
    rate_x = np.hstack([np.zeros((2, 4)), travel])
    tyre = np.zeros((2, 12))
    tyre[0, 2], tyre[0, 8] = -kt[0], kt[0]
    tyre[1, 3], tyre[1, 9] = -kt[1], kt[1]
    rows = [acc[0], acc[1], corner_acc[0], corner_acc[1], acc[2], acc[3],
            np.r_[travel_x[0], zero_u], np.r_[travel_x[1], zero_u], tyre[0], tyre[1],
            np.r_[rate_x[0], zero_u], np.r_[rate_x[1], zero_u]]
    full = np.array(rows)
    ports = tuple(
        DamperPort(name, wheel=i, force=2 + i, c=np.vstack([travel_x[i], rate_x[i]]),
                   d=np.zeros((2, 4)), coefficient=c[i])
        for i, name in enumerate(("front", "rear")))
    pe = None
    if energy:
        pe = np.zeros((8, 8))
        pe[:4, :4] = kmat
        pe[4:, 4:] = mass
    return Model(a, b, full[:, :8], full[:, 8:],
                 inputs=(RoadInput(0), RoadInput(1)), outputs=OUTPUTS,
                 wheel_positions=(0.0, p["a"] + p["b"]), dampers=ports, name="bar",
                 energy=pe)


# --- reference: Newton's equations, event-restarted DOP853 ---------------------------


def piecewise_law(edges, slopes):
    """``(edges, slopes, intercepts)`` of the continuous law ``f(v) = int_0^v c(s) ds``."""
    bounds = (-math.inf, *edges, math.inf)

    def force(vel):
        lo, hi = sorted((0.0, vel))
        total = sum(s * max(min(hi, bb) - max(lo, aa), 0.0)
                    for s, aa, bb in zip(slopes, bounds[:-1], bounds[1:], strict=True))
        return total if vel >= 0 else -total

    icpt = []
    for k, s in enumerate(slopes):
        lo, hi = bounds[k], bounds[k + 1]
        pt = (0.5 * (lo + hi) if math.isfinite(lo) and math.isfinite(hi)
              else hi - 1.0 if math.isfinite(hi) else lo + 1.0 if math.isfinite(lo) else 1.0)
        icpt.append(force(pt) - s * pt)
    return tuple(edges), tuple(slopes), tuple(icpt)


def laws_of(kind, coef, alpha):
    """``{"during": law, "after": law}`` of a damper kind, written from its definition."""
    if kind == "linear":
        law = piecewise_law((), (coef,))
        return {"during": law, "after": law}
    if kind == "jounce-rebound":
        law = piecewise_law((0.0,), (alpha * coef, coef))
        return {"during": law, "after": law}
    if kind == "switched":
        return {"during": piecewise_law((), (alpha * coef,)),
                "after": piecewise_law((), (coef,))}
    if kind == "thesis":  # eq. 4.4 in SI
        law = piecewise_law((-0.12, 0.0, 0.17), (400.0, 1900.0, 5100.0, 1500.0))
        return {"during": law, "after": law}
    raise AssertionError(kind)


def damper_of(kind, coef, alpha):
    return {"linear": lambda: hybrid.LinearDamper(coef),
            "jounce-rebound": lambda: hybrid.JounceRebound(coef, alpha),
            "switched": lambda: hybrid.SwitchedAtBump(coef, alpha),
            "thesis": hybrid.PiecewiseLinearDamper.thesis_fitted}[kind]()


def versed_sine(height, length, speed):
    """The road under a wheel from its reaching the bump, and the times it changes law."""
    w = TWO_PI * speed / length

    def y(t):
        return 0.5 * height * (1.0 - math.cos(w * t))

    return y, (0.0, length / speed)


def bar_reference(p, laws, height, length, speed, t_stop, profile=None):
    """Pieces ``(t0, t1, dense, regions, on)`` and the switches ``(t, port)``.

    ``profile`` is ``(y, knots)``: the road under a wheel from its reaching the bump,
    and the times (from then) where it changes law; default the versed sine.
    """
    m, j, a, b = p["m"], p["j"], p["a"], p["b"]
    mu, ks, kt = p["mu"], p["ks"], p["kt"]
    shape, knots = profile or versed_sine(height, length, speed)
    tp = knots[-1]
    delays = (0.0, (a + b) / speed)

    def road(t, i, on):
        if not on[i]:
            return 0.0
        return shape(t - delays[i])

    def travel(x):
        zb, th, zuf, zur = x[:4]
        return zb - a * th - zuf, zb + b * th - zur

    def rate(x):
        zb, th, zuf, zur = x[4:]
        return zb - a * th - zuf, zb + b * th - zur

    def forces(x, regions, on):
        out = []
        for i, vel in enumerate(rate(x)):
            _, slopes, icpt = laws[i]["during" if on[i] else "after"]
            out.append(slopes[regions[i]] * vel + icpt[regions[i]])
        return out

    def rhs(t, x, regions, on):
        s = travel(x)
        f = forces(x, regions, on)
        big = [ks[i] * s[i] + f[i] for i in range(2)]
        return np.r_[x[4:], -(big[0] + big[1]) / m, (a * big[0] - b * big[1]) / j,
                     (big[0] + kt[0] * (road(t, 0, on) - x[2])) / mu[0],
                     (big[1] + kt[1] * (road(t, 1, on) - x[3])) / mu[1]]

    def outputs(t, x, regions, on):
        s = travel(x)
        f = forces(x, regions, on)
        big = [ks[i] * s[i] + f[i] for i in range(2)]
        zbdd = -(big[0] + big[1]) / m
        thdd = (a * big[0] - b * big[1]) / j
        ruf = road(t, 0, on) - x[2]
        rur = road(t, 1, on) - x[3]
        v = rate(x)
        return {"body_acceleration": zbdd, "pitch_acceleration": thdd,
                "front_body_acceleration": zbdd - a * thdd,
                "rear_body_acceleration": zbdd + b * thdd,
                "front_wheel_acceleration": (big[0] + kt[0] * ruf) / mu[0],
                "rear_wheel_acceleration": (big[1] + kt[1] * rur) / mu[1],
                "front_travel": s[0], "rear_travel": s[1],
                "front_tyre_force": kt[0] * ruf, "rear_tyre_force": kt[1] * rur,
                "front_travel_rate": v[0], "rear_travel_rate": v[1],
                "front_damper_force": f[0], "rear_damper_force": f[1]}

    bounds = sorted({0.0, *(d + k for d in delays for k in knots)})
    phases = []
    for i, t0 in enumerate(bounds):
        t1 = bounds[i + 1] if i + 1 < len(bounds) else t_stop
        mid = 0.5 * (t0 + t1)
        phases.append((t0, t1, tuple(d <= mid <= d + tp for d in delays)))
    x = np.zeros(8)
    # the first motion: the front wheel is pushed up (jounce); the rear corner follows
    # the body's lift, as the short linear start shows
    probe = solve_ivp(rhs, (0.0, 0.02 * tp), x, method="DOP853", rtol=1e-12, atol=1e-18,
                      args=((0, 0), (True, False)))
    regions = [int(np.searchsorted(laws[i]["during"][0], rate(probe.y[:, -1])[i], "right"))
               for i in range(2)]
    pieces, switches = [], []
    t = 0.0
    for t0, t1, on in phases:
        assert abs(t - t0) < 1e-12
        regions = [min(regions[i], len(laws[i]["during" if on[i] else "after"][1]) - 1)
                   for i in range(2)]
        while t < t1:
            events, steps = [], []
            for i in range(2):
                edges = laws[i]["during" if on[i] else "after"][0]
                k = regions[i]
                if k > 0:
                    def lower(tt, xx, *_, e=edges[k - 1], i=i):
                        return rate(xx)[i] - e
                    lower.terminal, lower.direction = True, -1
                    events.append(lower)
                    steps.append((i, -1))
                if k < len(edges):
                    def upper(tt, xx, *_, e=edges[k], i=i):
                        return rate(xx)[i] - e
                    upper.terminal, upper.direction = True, 1
                    events.append(upper)
                    steps.append((i, 1))
            sol = solve_ivp(rhs, (t, t1), x, method="DOP853", rtol=1e-12, atol=1e-16,
                            events=events or None, dense_output=True,
                            args=(tuple(regions), on))
            assert sol.status >= 0, sol.message
            end = float(sol.t[-1])
            pieces.append((t, end, sol.sol, tuple(regions), on))
            if sol.status == 1:
                e = next(q for q, te in enumerate(sol.t_events) if te.size)
                x = sol.y_events[e][0]
                port, step = steps[e]
                regions[port] += step
                switches.append((end, port))
            else:
                x = sol.y[:, -1]
            t = end
    return pieces, switches, outputs


def reference_peaks(pieces, outputs, names, per_second=4000):
    """``max |q|`` and its time over all pieces: dense samples, then a bounded search."""
    best = {q: (0.0, 0.0) for q in names}
    for a, b, dense, regions, on in pieces:
        k = max(int(math.ceil((b - a) * per_second)), 50)
        tt = np.linspace(a, b, k + 1)
        st = dense(tt)
        vals = [outputs(tt[i], st[:, i], regions, on) for i in range(tt.size)]
        for q in names:
            mag = np.abs([v[q] for v in vals])
            i = int(np.argmax(mag))
            lo, hi = tt[max(i - 1, 0)], tt[min(i + 1, k)]

            def neg(t, q=q, dense=dense, regions=regions, on=on):
                return -abs(float(outputs(t, dense(t), regions, on)[q]))

            opt = minimize_scalar(neg, bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-14 * max(1.0, hi)})
            for val, when in ((float(mag[i]), float(tt[i])), (-float(opt.fun), float(opt.x))):
                if val > best[q][0]:
                    best[q] = (val, when)
    return best


def history(pieces, outputs, t, names):
    out = {q: np.full(t.size, np.nan) for q in names}
    for a, b, dense, regions, on in pieces:
        for i in np.flatnonzero((t >= a) & (t <= b)):
            vals = outputs(t[i], dense(t[i]), regions, on)
            for q in names:
                out[q][i] = vals[q]
    return out


# --- 1. the contract path on the SDOF and the quarter car ----------------------------


def _normalised(system, damper, bump, speed):
    """The former path: the normalised plant, its damper in units of ``c_c``, rescaled."""
    hb = bump.height
    if isinstance(system, SDOF):
        wn, cc, plant = system.wn, 2.0 * system.mass * system.wn, hybrid.sdof_plant()
        scale = {"relative_displacement": 1.0, "relative_velocity": wn, "acceleration": wn**2,
                 "displacement": 1.0, "velocity": wn, "damper_force": system.stiffness}
    else:
        wn = system.bounce_wn
        cc = 2.0 * math.sqrt(system.suspension_stiffness * system.sprung_mass)
        plant = hybrid.quarter_car_plant(system.mass_ratio, system.stiffness_ratio)
        scale = {"xs": 1.0, "xs_dot": wn, "xs_ddot": wn**2, "xu": 1.0, "xu_dot": wn,
                 "xu_ddot": wn**2, "suspension_travel": 1.0, "tyre_deflection": 1.0,
                 "tyre_force": system.tyre_stiffness,
                 "damper_force": system.sprung_mass * wn**2}

    class Scaled:
        def characteristic(self):
            return {k: law.scaled(cc, wn * hb) for k, law in damper.characteristic().items()}

    res = hybrid.simulate(plant, Scaled(), bump.frequency(speed) / wn)
    tp = bump.duration(speed)
    # the plant's names and the contract's
    names = {"relative_displacement": "relative_displacement",
             "relative_velocity": "relative_velocity", "acceleration": "acceleration",
             "displacement": "displacement", "xs_ddot": "body_acceleration",
             "xu_ddot": "wheel_acceleration", "suspension_travel": "suspension_travel",
             "tyre_force": "tyre_force", "xs": "body_displacement",
             "damper_force": "suspension_damper_force"}
    keep = [q for q in scale if q in names]
    return ({names[q]: res.peaks[q] * scale[q] * hb for q in keep},
            {names[q]: res.peak_times[q] * tp for q in keep}, res.switch_times * tp)


SINGLE = [
    (SDOF.from_physical(300.0, 2e4, 0.0), hybrid.PiecewiseLinearDamper.thesis_fitted(), 3.0),
    (SDOF.from_physical(300.0, 2e4, 900.0), hybrid.JounceRebound(3000.0, 0.3), 0.7),
    (QuarterCar(300.0, 30.0, 2.0e4, 0.0, 2.0e5), hybrid.JounceRebound(3000.0, 0.3), 10.0),
    (QuarterCar(300.0, 30.0, 2.0e4, 0.0, 2.0e5), hybrid.PiecewiseLinearDamper.thesis_fitted(),
     3.0),
    (QuarterCar(300.0, 30.0, 2.0e4, 0.0, 2.0e5), hybrid.SwitchedAtBump(2000.0, 0.2), 1.5),
]


@pytest.mark.parametrize(("system", "damper", "speed"), SINGLE)
def test_contract_path_matches_the_normalised_path(system, damper, speed):
    bump = VersedSineBump(0.06, 0.45)
    peaks, times, switches = _normalised(system, damper, bump, speed)
    for given in (system, system.model()):
        res = hybrid.bump_response(given, damper, bump, speed)
        assert res.time_unit == "s"
        for q, val in peaks.items():
            assert res.peaks[q] == pytest.approx(val, rel=1e-11), q
            assert res.peak_times[q] == pytest.approx(times[q], rel=1e-9, abs=1e-12), q
        np.testing.assert_allclose(res.switch_times, switches, rtol=1e-10, atol=1e-13)
        # the model's own outputs, in SI, and the damper's force
        assert res.outputs == (*system.model().outputs, "suspension_damper_force")


@pytest.mark.parametrize(("system", "stiffer", "names"), [
    (SDOF.from_physical(300.0, 2e4, 0.0), SDOF.from_physical(300.0, 2.5e4, 0.0),
     ("acceleration", "displacement", "relative_displacement")),
    (QuarterCar(300.0, 30.0, 2.0e4, 0.0, 2.0e5), QuarterCar(300.0, 30.0, 2.5e4, 0.0, 2.0e5),
     ("body_acceleration", "tyre_force", "suspension_travel")),
])
def test_force_law_of_travel_and_rate(system, stiffer, names):
    # a force law 2000 v + 5000 d across the damper is a linear damper beside a spring
    bump = VersedSineBump(0.06, 0.45)
    law = hybrid.ForceLaw(lambda d, v, t: 2000.0 * v + 5000.0 * d)
    sampled = hybrid.bump_response(system, law, bump, 3.0)
    assert isinstance(sampled, hybrid.SampledHybridResponse)
    assert sampled.time[-1] > 1.0  # seconds
    exact = hybrid.bump_response(stiffer, hybrid.LinearDamper(2000.0), bump, 3.0)
    for q in names:
        assert sampled.peaks[q] == pytest.approx(exact.peaks[q], rel=1e-9), q


def test_energy_matrices_of_the_vehicles():
    sd = SDOF.from_physical(300.0, 2e4, 500.0)
    np.testing.assert_array_equal(sd.model().energy, np.diag([2e4, 300.0]))
    car = QuarterCar(300.0, 30.0, 2.0e4, 800.0, 2.0e5)
    pe = car.model().energy
    # x^T P x / 2 is the springs' and the masses' energy
    x = np.array([0.3, -1.2, 0.1, 2.0])
    want = 0.5 * (2e4 * (0.3 - 0.1) ** 2 + 2e5 * 0.1**2 + 300.0 * 1.2**2 + 30.0 * 2.0**2)
    assert 0.5 * x @ pe @ x == pytest.approx(want, rel=1e-14)


@pytest.mark.parametrize(("value", "match"), [
    (np.eye(3), "shape"),
    (np.array([[1.0, 0.5], [0.0, 1.0]]), "symmetric"),
    (np.diag([1.0, -1.0]), "positive definite"),
    (np.array([[1.0, np.nan], [np.nan, 1.0]]), "finite"),
])
def test_model_energy_is_validated(value, match):
    m = SDOF.from_physical(1.0, 1.0, 0.1).model()
    with pytest.raises(ParameterError, match=match):
        Model(m.a, m.b, m.c, m.d, inputs=m.inputs, outputs=m.outputs, dampers=m.dampers,
              energy=value)


def test_an_energy_the_dampers_do_not_dissipate_is_refused():
    m = SDOF.from_physical(300.0, 2e4, 500.0).model()
    bad = Model(m.a, m.b, m.c, m.d, inputs=m.inputs, outputs=m.outputs, dampers=m.dampers,
                states=m.states, energy=np.eye(2))
    with pytest.raises(ParameterError, match="energy"):
        hybrid.bump_response(bad, hybrid.JounceRebound(3000.0, 0.3),
                             VersedSineBump(0.06, 0.45), 3.0)


# --- 2. two wheels, two dampers, against the reference -------------------------------


BAR_CASES = [
    # front, rear: (kind, coefficient, alpha); bump length; speed
    ((("jounce-rebound", 3000.0, 0.3), ("jounce-rebound", 3500.0, 0.5)), 0.45, 3.0),
    ((("switched", 2500.0, 0.2), ("switched", 3000.0, 0.1)), 0.45, 5.0),
    ((("jounce-rebound", 3000.0, 0.0), ("switched", 3000.0, 0.3)), 3.0, 4.0),
    ((("switched", 2000.0, 0.5), ("thesis", 0.0, 0.0)), 3.0, 8.0),
]


@pytest.mark.parametrize(("spec", "length", "speed"), BAR_CASES)
def test_two_wheels_match_the_reference(spec, length, speed):
    height = 0.05
    bump = VersedSineBump(height, length)
    model = bar_model()
    dampers = {name: damper_of(*s) for name, s in zip(("front", "rear"), spec, strict=True)}
    res = hybrid.bump_response(model, dampers, bump, speed)
    laws = [laws_of(*s) for s in spec]
    t_stop = max(res.run_end, (CAR["a"] + CAR["b"]) / speed + length / speed + 3.0)
    pieces, switches, outputs = bar_reference(CAR, laws, height, length, speed, t_stop)
    names = (*OUTPUTS, "front_damper_force", "rear_damper_force")
    assert res.outputs == names
    ref = reference_peaks(pieces, outputs, names)
    for q in names:
        assert res.peaks[q] == pytest.approx(ref[q][0], rel=1e-8), q
        assert res.peak_times[q] == pytest.approx(ref[q][1], abs=1e-6), q
    # the switches: same times, same dampers (up to where the exact run stopped)
    got = [(t, p) for t, p in zip(res.switch_times, res.switch_ports, strict=True)]
    # (the reference may correct its first guess of a damper at rest on its breakpoint
    # with a switch at t = 0)
    want = [(t, ("front", "rear")[p]) for t, p in switches if 1e-9 < t <= res.run_end - 1e-9]
    assert len(got) >= len(want)
    for (tg, pg), (tw, pw) in zip(got, want, strict=False):
        assert pg == pw
        assert tg == pytest.approx(tw, abs=1e-8)
    if spec[0][0] == "jounce-rebound" and spec[1][0] == "jounce-rebound":
        assert {"front", "rear"} <= set(res.switch_ports)
    # the time history, exactly, between the switches
    tt = np.linspace(0.0, min(res.run_end, t_stop), 301)
    got_h = res.evaluate(tt)
    ref_h = history(pieces, outputs, tt, names)
    for q in names:
        size = max(ref[q][0], 1e-300)
        assert np.max(np.abs(got_h[q] - ref_h[q])) <= 1e-8 * size, q


def test_switched_rear_damper_switches_at_its_own_wheel():
    length, speed = 0.45, 3.0
    tp, delay = length / speed, (CAR["a"] + CAR["b"]) / speed
    c_after, alpha = 3000.0, 0.2
    res = hybrid.bump_response(bar_model(), {"rear": hybrid.SwitchedAtBump(c_after, alpha)},
                               VersedSineBump(0.05, length), speed, until=delay + 2 * tp)
    np.testing.assert_allclose(res.phase_times, [tp, delay, delay + tp], rtol=1e-14)
    assert res.switch_times.size == 0  # no damper has a breakpoint
    # the rear force over the rear travel rate is its coefficient of the moment
    eps = 1e-6
    t = np.array([0.5 * delay, delay - eps, delay + eps, delay + 0.5 * tp, delay + tp - eps,
                  delay + tp + eps, delay + 1.5 * tp])
    h = res.evaluate(t)
    ratio = h["rear_damper_force"] / h["rear_travel_rate"]
    np.testing.assert_allclose(ratio, [c_after, c_after, alpha * c_after, alpha * c_after,
                                       alpha * c_after, c_after, c_after], rtol=1e-9)
    # the front damper, not named, keeps its linear coefficient throughout
    front = h["front_damper_force"] / h["front_travel_rate"]
    np.testing.assert_allclose(front, CAR["c"][0], rtol=1e-9)
    # and the front port's own phase: on [0, tp] the front damper would switch
    res2 = hybrid.bump_response(bar_model(), {"front": hybrid.SwitchedAtBump(c_after, alpha)},
                                VersedSineBump(0.05, length), speed)
    h2 = res2.evaluate(np.array([0.5 * tp, tp + eps, delay + 0.5 * tp]))
    np.testing.assert_allclose(h2["front_damper_force"] / h2["front_travel_rate"],
                               [alpha * c_after, c_after, c_after], rtol=1e-9)


@pytest.mark.parametrize(("length", "speed"), [(0.45, 3.0), (3.0, 6.0)])
def test_linear_dampers_give_the_linear_response(length, speed):
    height = 0.05
    model = bar_model()
    c1, c2 = 1500.0, 2500.0
    res = hybrid.bump_response(model, {"front": hybrid.LinearDamper(c1),
                                       "rear": hybrid.LinearDamper(c2)},
                               VersedSineBump(height, length), speed)
    assert res.switch_times.size == 0
    laws = [laws_of("linear", c1, 1.0), laws_of("linear", c2, 1.0)]
    t_stop = (CAR["a"] + CAR["b"]) / speed + length / speed + 4.0
    pieces, _, outputs = bar_reference(CAR, laws, height, length, speed, t_stop)
    ref = reference_peaks(pieces, outputs, OUTPUTS)
    for q in OUTPUTS:
        assert res.peaks[q] == pytest.approx(ref[q][0], rel=1e-8), q
    # the model's own linear coefficients, left in place, are the same linear model
    own = bar_model({**CAR, "c": (c1, c2)})
    res_own = hybrid.bump_response(own, {}, VersedSineBump(height, length), speed)
    for q in OUTPUTS:
        assert res_own.peaks[q] == pytest.approx(ref[q][0], rel=1e-8), q


# --- 3. stopping after the bump ------------------------------------------------------


def test_a_model_without_energy_gets_its_conserved_form():
    bump = VersedSineBump(0.05, 0.45)
    dampers = {"front": hybrid.JounceRebound(3000.0, 0.3), "rear": hybrid.JounceRebound(
        3500.0, 0.5)}
    with_p = hybrid.bump_response(bar_model(), dampers, bump, 3.0)
    without = hybrid.bump_response(bar_model(energy=False), dampers, bump, 3.0)
    for q in OUTPUTS:
        assert without.peaks[q] == pytest.approx(with_p.peaks[q], rel=1e-12), q
        assert without.settle_bound[q] <= max(without.residual[q], 1e-9 * without.peaks[q])


def test_a_model_with_no_usable_energy_is_refused():
    model = bar_model(energy=False, tyre_damping=50.0)  # the bare plant loses energy too
    with pytest.raises(ParameterError, match="energy"):
        hybrid.bump_response(model, {"front": hybrid.JounceRebound(3000.0, 0.3)},
                             VersedSineBump(0.05, 0.45), 3.0)


# --- 4. the arguments ----------------------------------------------------------------


def test_arguments_are_checked():
    bump = VersedSineBump(0.05, 0.45)
    with pytest.raises(ParameterError, match="no damper port 'middle'"):
        hybrid.bump_response(bar_model(), {"middle": hybrid.LinearDamper(1.0)}, bump, 3.0)
    with pytest.raises(ParameterError, match="2 damper ports"):
        hybrid.bump_response(bar_model(), hybrid.LinearDamper(1.0), bump, 3.0)
    with pytest.raises(ParameterError, match="ForceLaw"):
        hybrid.bump_response(bar_model(), {"front": hybrid.ForceLaw(lambda d, v, t: v)},
                             bump, 3.0)
    with pytest.raises(ParameterError, match="speed"):
        hybrid.bump_response(bar_model(), {}, bump, -1.0)


# --- 5. roads linear between knots ---------------------------------------------------


TRAPEZOID_CASES = [
    ((("jounce-rebound", 3000.0, 0.3), ("jounce-rebound", 3500.0, 0.5)), 0.9, 0.3, 3.0),
    ((("switched", 2500.0, 0.2), ("thesis", 0.0, 0.0)), 3.0, 1.0, 6.0),
    ((("linear", 1500.0, 1.0), ("linear", 2500.0, 1.0)), 0.6, 0.0, 2.0),
]


@pytest.mark.parametrize(("spec", "length", "top", "speed"), TRAPEZOID_CASES)
def test_trapezoid_two_wheels_match_the_reference(spec, length, top, speed):
    height = 0.04
    bump = TrapezoidBump(length, height, top)
    dampers = {name: damper_of(*s) for name, s in zip(("front", "rear"), spec, strict=True)}
    res = hybrid.bump_response(bar_model(), dampers, bump, speed)
    knots, heights = bump.time_knots(speed)
    assert res.phase_times[0] == pytest.approx(knots[1], rel=1e-14)

    def shape(t):
        return float(np.interp(t, knots, heights))

    laws = [laws_of(*s) for s in spec]
    t_stop = max(res.run_end, (CAR["a"] + CAR["b"]) / speed + length / speed + 3.0)
    pieces, switches, outputs = bar_reference(CAR, laws, height, length, speed, t_stop,
                                              profile=(shape, tuple(knots)))
    names = (*OUTPUTS, "front_damper_force", "rear_damper_force")
    ref = reference_peaks(pieces, outputs, names)
    for q in names:
        assert res.peaks[q] == pytest.approx(ref[q][0], rel=1e-8), q
    want = [t for t, _ in switches if 1e-9 < t <= res.run_end - 1e-9]
    got = res.switch_times[:len(want)]
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-8)
    tt = np.linspace(0.0, min(res.run_end, t_stop), 201)
    got_h = res.evaluate(tt)
    ref_h = history(pieces, outputs, tt, names)
    for q in names:
        assert np.max(np.abs(got_h[q] - ref_h[q])) <= 1e-8 * ref[q][0], q


def test_trapezoid_sdof_with_its_velocity_input():
    # the SDOF's damper sees y' directly: it jumps at every knot of the road
    m, k, height, speed = 300.0, 2e4, 0.05, 3.0
    bump = TrapezoidBump(0.9, height, 0.3)
    res = hybrid.bump_response(SDOF.from_physical(m, k, 0.0), hybrid.JounceRebound(3000.0, 0.3),
                               bump, speed)
    knots, heights = bump.time_knots(speed)
    slopes = np.diff(heights) / np.diff(knots)

    def road(t):
        i = int(np.searchsorted(knots, t, side="right")) - 1
        if not 0 <= i < slopes.size:
            return 0.0, 0.0
        return heights[i] + slopes[i] * (t - knots[i]), slopes[i]

    def force(vel, region):
        return (3000.0 if region else 900.0) * vel

    best = 0.0
    x = np.zeros(2)
    bounds = [*knots, max(res.run_end, knots[-1] + 3.0)]
    for a, b in zip(bounds[:-1], bounds[1:], strict=True):
        t = a
        while t < b:
            mid = 0.5 * (t + b)
            region = int(x[1] - road(min(t + 1e-12, mid))[1] > 0)

            def rhs(tt, xx, region=region, a=a, b=b):
                y, yd = road(min(max(tt, a), b - 1e-15))
                return [xx[1], (-k * (xx[0] - y) - force(xx[1] - yd, region)) / m]

            def edge(tt, xx, a=a, b=b):
                return xx[1] - road(min(max(tt, a), b - 1e-15))[1]

            edge.terminal = True
            sol = solve_ivp(rhs, (t, b), x, method="DOP853", rtol=1e-12, atol=1e-16,
                            events=edge, dense_output=True)
            end = float(sol.t[-1])
            tt = np.linspace(t, end, 4001)
            st = sol.sol(tt)
            for i in range(tt.size):
                y, yd = road(min(max(tt[i], a), b - 1e-15))
                best = max(best, abs((-k * (st[0, i] - y) - force(st[1, i] - yd, region)) / m))
            x = sol.y[:, -1]
            if end - t < 1e-12:
                x = sol.sol(min(t + 1e-9, b))
                end = min(t + 1e-9, b)
            t = end
    assert res.peaks["acceleration"] == pytest.approx(best, rel=1e-6)
    assert res.switch_times.size >= 1


def two_quarter_cars(front, rear, distance):
    """Two quarter cars side by side, ``distance`` apart, as one contract (no energy)."""
    models = [car.model() for car in (front, rear)]
    n = 4
    a = np.zeros((8, 8))
    b = np.zeros((8, 4))
    c_rows, d_rows, names = [], [], []
    for i, m in enumerate(models):
        a[n * i:n * i + n, n * i:n * i + n] = m.a
        b[n * i:n * i + n, i] = m.b[:, 0]
        b[n * i:n * i + n, 2 + i] = m.b[:, 1]
        for j, name in enumerate(m.outputs):
            cr = np.zeros(8)
            cr[n * i:n * i + n] = m.c[j]
            dr = np.zeros(4)
            dr[i], dr[2 + i] = m.d[j, 0], m.d[j, 1]
            c_rows.append(cr)
            d_rows.append(dr)
            names.append(f"{('front', 'rear')[i]}_{name}")
    ports = []
    for i, m in enumerate(models):
        port = m.dampers[0]
        cz = np.zeros((2, 8))
        cz[:, n * i:n * i + n] = port.c
        ports.append(DamperPort(("front", "rear")[i], wheel=i, force=2 + i, c=cz,
                                d=np.zeros((2, 4)), coefficient=port.coefficient))
    return Model(a, b, np.array(c_rows), np.array(d_rows), inputs=(RoadInput(0), RoadInput(1)),
                 outputs=tuple(names), wheel_positions=(0.0, distance), dampers=tuple(ports),
                 name="two quarter cars")


def test_uncoupled_wheels_are_two_delayed_quarter_cars():
    # each corner is its own quarter car, the rear one delayed by distance / speed; the
    # model gives no energy: each corner's energy, in any positive proportion, bounds it
    front = QuarterCar(300.0, 30.0, 2.0e4, 1000.0, 2.0e5)
    rear = QuarterCar(350.0, 40.0, 2.4e4, 1200.0, 2.2e5)
    distance, speed = 2.5, 3.0
    bump = VersedSineBump(0.05, 0.45)
    dampers = {"front": hybrid.JounceRebound(3000.0, 0.3),
               "rear": hybrid.SwitchedAtBump(2500.0, 0.2)}
    both = hybrid.bump_response(two_quarter_cars(front, rear, distance), dampers, bump, speed)
    for side, car, delay in (("front", front, 0.0), ("rear", rear, distance / speed)):
        alone = hybrid.bump_response(car, dampers[side], bump, speed)
        for q in car.model().outputs:
            assert both.peaks[f"{side}_{q}"] == pytest.approx(alone.peaks[q], rel=1e-11), q
            assert both.peak_times[f"{side}_{q}"] == pytest.approx(
                alone.peak_times[q] + delay, abs=1e-10), q
        assert both.peaks[f"{side}_damper_force"] == pytest.approx(
            alone.peaks["suspension_damper_force"], rel=1e-11)
    front_switches = both.switch_times[np.array(both.switch_ports) == "front"]
    alone = hybrid.bump_response(front, dampers["front"], bump, speed)
    n = min(front_switches.size, alone.switch_times.size)
    assert n >= 2
    np.testing.assert_allclose(front_switches[:n], alone.switch_times[:n], atol=1e-10)


def test_a_model_without_dampers_stops_by_its_lyapunov_form():
    # the SDOF with its linear damper in A and no damper port: no conserved form, but
    # the bare plant is stable; its peaks are the linear closed form's
    from suspension_ctrl.engine import closed_form

    sdof = SDOF.from_physical(300.0, 2e4, 800.0)
    m = sdof.model()
    bare = Model(m.a, m.b[:, :2], m.c, m.d[:, :2], inputs=m.inputs, outputs=m.outputs,
                 states=m.states)
    bump = VersedSineBump(0.05, 0.45)
    res = hybrid.bump_response(bare, {}, bump, 3.0)
    assert res.outputs == m.outputs
    ratio = bump.frequency(3.0) / sdof.wn
    want = closed_form.normalised_peaks(ratio, sdof.zeta)
    hb = bump.height
    for q, unit in (("acceleration", sdof.wn**2 * hb), ("displacement", hb),
                    ("relative_displacement", hb), ("relative_velocity", sdof.wn * hb)):
        assert res.peaks[q] == pytest.approx(float(want[q].peak) * unit, rel=1e-11), q


def test_chattering_is_found_on_its_own_damper():
    # dry friction on the rear damper only: the rear is held on its breakpoint once the
    # friction force exceeds what moves it; the message names the rear damper
    friction = hybrid.PiecewiseLinearDamper((0.0,), (2000.0, 2000.0), friction=400.0)
    with pytest.raises(hybrid.ChatteringError, match="'rear'"):
        hybrid.bump_response(bar_model(), {"front": hybrid.JounceRebound(3000.0, 0.3),
                                           "rear": friction},
                             VersedSineBump(0.05, 0.45), 3.0)


def test_a_dead_band_that_leaves_a_wheel_undamped_gives_up_with_a_clear_error():
    """With no damping in the front damper's middle region the front wheel hop decays
    only through the body (a damping ratio of about 1e-8): the exact search after the
    bump stops with a SimulationError instead of running on for hours."""
    from suspension_ctrl.errors import SimulationError
    from suspension_ctrl.models import Axle, HalfCar

    car = HalfCar(1200.0, 1800.0, Axle(1.1, 40.0, 2e4, 1600.0, 2e5),
                  Axle(1.5, 45.0, 2.2e4, 1600.0, 2e5))
    dead = hybrid.PiecewiseLinearDamper([-0.1, 0.1], [2000.0, 0.0, 2000.0])
    with pytest.raises(SimulationError, match="decays too slowly"):
        hybrid.bump_response(car, {"front": dead}, VersedSineBump(0.06, 0.45), 3.0)
