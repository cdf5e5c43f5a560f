"""Semi-active on-off laws in the hybrid layer, against independent solutions.

References: the quarter car's equations with the law written out here, integrated by
``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-12) from event to event (the zeros of
the body's, the wheel's and the relative velocity), so every switch is an event of
the reference too; on the SDOF, where the on-off skyhook slides (the body held still
while the damper's required coefficient ``-k z / z'`` stays within ``[c_min, c_max]``),
Filippov's solution is written out: the body at rest, the sliding ending where
``-k z - c z'`` vanishes for ``c_min`` or ``c_max``; with ``c_min = c_max`` every law
is the linear damper.
"""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.hybrid.control import OnOffLaw, groundhook, hybrid_hook, skyhook
from suspension_ctrl.hybrid.dampers import LinearDamper
from suspension_ctrl.hybrid.study import bump_response
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import VersedSineBump

MS, MU, KS, CS, KT = 300.0, 35.0, 2.0e4, 1500.0, 2.0e5
BUMP = VersedSineBump(height=0.05, length=0.5)
C_MIN, C_MAX = 300.0, 3000.0


def road(t, speed):
    """Height [m], rate and second rate of the versed sine at time t [s]."""
    tp = BUMP.length / speed
    if t >= tp:
        return 0.0, 0.0, 0.0
    w = 2 * math.pi / tp
    h = BUMP.height / 2
    return h * (1 - math.cos(w * t)), h * w * math.sin(w * t), h * w * w * math.cos(w * t)


def coefficient(kind, body, wheel, rate, lo=C_MIN, hi=C_MAX, alpha=0.5):
    """The law written out: signs of xs', xu' and z' = xs' - xu' to c [N s/m]."""
    sky = hi if body * rate > 0 else lo
    ground = hi if -wheel * rate > 0 else lo
    return {"skyhook": sky, "groundhook": ground,
            "hybrid": alpha * sky + (1 - alpha) * ground}[kind]


def quarter_car_reference(kind, speed, t_end=3.0, lo=C_MIN, hi=C_MAX):
    """Event-to-event DOP853 of the quarter car under the on-off law; returns the switch
    times (where c changes) and the peaks of xs'', xs - xu and kt (y - xu)."""
    tp = BUMP.length / speed
    signs = [1.0, 1.0, -1.0]  # just after 0: the road lifts the wheel, then the body;
    # the damper is compressed

    def rhs(t, x, c):
        xs, vs, xu, vu = x
        y = road(t, speed)[0]
        f = KS * (xs - xu) + c * (vs - vu)
        return [vs, -f / MS, vu, (f + KT * (y - xu)) / MU]

    def make(i, sign):
        def ev(t, x, c):
            return (x[1], x[3], x[1] - x[3])[i]
        ev.terminal = True
        ev.direction = -sign  # only the crossing out of the current sign
        return ev

    t, x = 0.0, np.zeros(4)
    switches, pieces = [], []
    while t < t_end:
        events = [make(i, signs[i]) for i in range(3)]
        c = coefficient(kind, *signs, lo, hi)
        stop = tp if t < tp else t_end
        sol = solve_ivp(rhs, (t, stop), x, method="DOP853", rtol=1e-12, atol=1e-15,
                        args=(c,), events=events, dense_output=True)
        pieces.append((sol, c))
        hit = [i for i, te in enumerate(sol.t_events) if te.size]
        t, x = sol.t[-1], sol.y[:, -1]
        if sol.status == 1 and hit:
            for i in hit:
                signs[i] = -signs[i]
            if coefficient(kind, *signs, lo, hi) != c:
                switches.append(t)
            if t >= t_end:
                break
    peaks = {}
    for name in ("body_acceleration", "suspension_travel", "tyre_force"):
        best = 0.0
        for sol, c in pieces:
            t0, t1 = sol.t[0], sol.t[-1]
            if t1 <= t0:
                continue

            def q(tt, sol=sol, c=c, name=name):
                xs, vs, xu, vu = sol.sol(tt)
                if name == "body_acceleration":
                    return -(KS * (xs - xu) + c * (vs - vu)) / MS
                if name == "suspension_travel":
                    return xs - xu
                return KT * (road(tt, speed)[0] - xu)

            grid = np.linspace(t0, t1, 400)
            vals = np.abs([q(tt) for tt in grid])
            i = int(np.argmax(vals))
            lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
            res = minimize_scalar(lambda tt, q=q: -abs(q(tt)), bounds=(lo, hi),
                                  method="bounded", options={"xatol": 1e-13})
            best = max(best, vals[i], -res.fun)
        peaks[name] = best
    return np.array(switches), peaks


@pytest.mark.parametrize("kind, speed, bounds, until", [
    ("skyhook", 2.0, (C_MIN, C_MAX), 3.0), ("skyhook", 5.0, (800.0, 2000.0), 3.0),
    ("groundhook", 10.0, (C_MIN, C_MAX), 0.0), ("hybrid", 5.0, (C_MIN, C_MAX), 0.0),
    ("hybrid", 10.0, (C_MIN, C_MAX), 0.0)])
def test_quarter_car_law_against_event_driven_dop853(kind, speed, bounds, until):
    car = QuarterCar(MS, MU, KS, CS, KT)
    res = bump_response(car, OnOffLaw(kind, *bounds), BUMP, speed, until=until)
    assert not res.sliding
    end = res.run_end
    want_t, want = quarter_car_reference(kind, speed, end, *bounds)
    # the switches before the run's last segment (a run can stop on a switch once
    # nothing later can exceed its peaks)
    cut = res.segment_starts[-1] - 1e-6
    got_t = res.coefficient_switches()
    got_t, want_t = got_t[got_t <= cut], want_t[want_t <= cut]
    assert got_t.size >= 2
    assert got_t.size == want_t.size
    np.testing.assert_allclose(got_t, want_t, rtol=0, atol=1e-9)
    for name, value in want.items():
        assert res.peaks[name] == pytest.approx(value, rel=1e-9), name


def sdof_filippov_reference(m, k, speed, t_end=2.0):
    """The SDOF under on-off skyhook with Filippov sliding on x' = 0, written out."""
    tp = BUMP.length / speed

    def z_of(t, x):
        return x - road(t, speed)[0], -road(t, speed)[1]

    def rhs(t, s, c):
        x, v = s
        y, yd, _ = road(t, speed)
        return [v, -(k * (x - y) + c * (v - yd)) / m]

    def ev_v(t, s, c):
        return s[1]

    def ev_z(t, s, c):
        return s[1] - road(t, speed)[1]

    ev_v.terminal = ev_z.terminal = True
    t, s = 0.0, np.zeros(2)
    body, rate = 1.0, -1.0  # the base pushes: compression, the body moves up
    peak, slides, events = 0.0, [], []
    while t < t_end:
        ev_v.direction, ev_z.direction = -body, -rate
        c = C_MAX if body * rate > 0 else C_MIN
        stop = tp if t < tp else t_end
        sol = solve_ivp(rhs, (t, stop), s, method="DOP853", rtol=1e-12, atol=1e-15,
                        args=(c,), events=[ev_v, ev_z], dense_output=True)
        grid = np.linspace(sol.t[0], sol.t[-1], 400)
        acc = [abs(rhs(tt, sol.sol(tt), c)[1]) for tt in grid]
        i = int(np.argmax(acc))
        a_lo, a_hi = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
        fit = minimize_scalar(lambda tt, sol=sol, c=c: -abs(rhs(tt, sol.sol(tt), c)[1]),
                              bounds=(a_lo, a_hi), method="bounded",
                              options={"xatol": 1e-13})
        peak = max(peak, acc[i], -fit.fun)
        t, s = sol.t[-1], sol.y[:, -1].copy()
        if sol.status != 1:
            continue
        events.append(t)
        if sol.t_events[1].size:  # z' = 0
            rate = -rate
            continue
        # x' = 0: slide if neither side's acceleration leaves the surface
        z, zd = z_of(t, s[0])
        up = -(k * z + (C_MAX if zd > 0 else C_MIN) * zd) / m  # x'' just above
        down = -(k * z + (C_MAX if zd < 0 else C_MIN) * zd) / m  # just below
        if up <= 0 <= down:
            x0 = s[0]

            def held(tt, cc, x0=x0):
                zz, zzd = z_of(tt, x0)
                return k * zz + cc * zzd

            ends = []
            for cc in (C_MIN, C_MAX):
                grid = np.linspace(t, tp, 2000)[1:]
                vals = [held(tt, cc) for tt in grid]
                sgn = np.sign(held(t + 1e-9, cc))
                cross = [j for j, val in enumerate(vals) if np.sign(val) != sgn]
                if cross:
                    j = cross[0]
                    lo = t + 1e-9 if j == 0 else grid[j - 1]
                    ends.append(brentq(held, lo, grid[j], args=(cc,), xtol=1e-15))
            t_out = min(ends) if ends else tp
            slides.append((t, t_out))
            t, s = t_out, np.array([x0, 0.0])
            # leave to the side whose coefficient was reached
            zd = z_of(t, x0)[1]
            rate = 1.0 if zd > 0 else -1.0
            up = -(k * z_of(t, x0)[0] + (C_MAX if zd > 0 else C_MIN) * zd) / m
            body = 1.0 if up > 0 else -1.0
        else:
            body = -body
    return peak, slides


def test_sdof_skyhook_slides_as_filippov_says():
    m, k = 300.0, 2.0e4
    car = SDOF.from_physical(m, k, 1500.0)
    speed = 3.0
    res = bump_response(car, skyhook(C_MIN, C_MAX), BUMP, speed, until=2.0)
    assert res.sliding
    peak, slides = sdof_filippov_reference(m, k, speed)
    assert len(slides) >= 1
    assert res.peaks["acceleration"] == pytest.approx(peak, rel=1e-8)
    held = [s for s, label in zip(res.segments, res.modes, strict=True)
            if "held at zero" in label]
    starts = np.array([s.start for s in held]) * res._time_scale
    ends = np.array([s.end for s in held]) * res._time_scale
    np.testing.assert_allclose(starts, [a for a, _ in slides], atol=1e-9)
    np.testing.assert_allclose(ends, [b for _, b in slides], atol=1e-9)
    assert res.sliding_time == pytest.approx(sum(b - a for a, b in slides), abs=1e-9)
    # the body stands still while it slides
    mid = 0.5 * (starts[0] + ends[0])
    acc = res.evaluate(np.array([mid]))["acceleration"][0]
    assert abs(acc) < 1e-9 * res.peaks["acceleration"]


@pytest.mark.parametrize("law", [skyhook(CS, CS), groundhook(CS, CS), hybrid_hook(CS, CS, 0.3)])
def test_equal_bounds_are_the_linear_damper(law):
    car = QuarterCar(MS, MU, KS, CS, KT)
    lin = bump_response(car, LinearDamper(CS), BUMP, 5.0)
    got = bump_response(car, law, BUMP, 5.0)
    for name, value in lin.peaks.items():
        assert got.peaks[name] == pytest.approx(value, rel=1e-12, abs=1e-12 * value), name


def test_half_car_gets_a_law_on_each_axle():
    from suspension_ctrl.models.half_car import Axle, HalfCar

    car = HalfCar(1200.0, 1600.0, front=Axle(1.1, 40.0, 25000.0, 1800.0, 200000.0),
                  rear=Axle(1.5, 40.0, 22000.0, 1600.0, 200000.0))
    lin = bump_response(car, {}, BUMP, 5.0)
    same = bump_response(car, {"front": skyhook(1800.0, 1800.0),
                               "rear": skyhook(1600.0, 1600.0)}, BUMP, 5.0)
    for name, value in lin.peaks.items():
        assert same.peaks[name] == pytest.approx(value, rel=1e-11, abs=1e-11), name
    on = bump_response(car, {"front": skyhook(300.0, 3000.0),
                             "rear": skyhook(300.0, 3000.0)}, BUMP, 5.0)
    assert {"front", "rear"} <= {p.split("_")[0] for p in on.switch_ports}


def test_bad_laws_are_refused():
    with pytest.raises(ParameterError, match="`c_min`"):
        skyhook(3000.0, 300.0)
    with pytest.raises(ParameterError, match="`c_min`"):
        skyhook(-1.0, 300.0)
    with pytest.raises(ParameterError, match="`law`"):
        OnOffLaw("add", 1.0, 2.0)
    car = SDOF.from_physical(300.0, 2.0e4, 1500.0)
    with pytest.raises(ParameterError, match="groundhook"):
        bump_response(car, groundhook(C_MIN, C_MAX), BUMP, 3.0)


def quarter_car_filippov_reference(kind, speed, t_end, lo=C_MIN, hi=C_MAX):
    """The quarter car under on-off skyhook or groundhook with Filippov sliding, written
    out: between events as :func:`quarter_car_reference`; where neither side of the
    gate's surface (xs' = 0 for skyhook, xu' = 0 for groundhook) carries the trajectory
    away, the damper's force holds it there (skyhook ``f = -ks z``, the body's forces
    balanced; groundhook ``f = -ks z - kt (y - xu)``, the wheel's), until ``f / z'``
    reaches ``lo`` or ``hi``; then it leaves to the side whose coefficient that is.
    Returns the times where c changes (entering and leaving a slide included), the
    slides and the peak body acceleration."""
    tp = BUMP.length / speed
    gate = 1 if kind == "skyhook" else 3  # the gated velocity's index in (xs, vs, xu, vu)

    def c_of(signs):
        return coefficient(kind, *signs, lo, hi)

    def force(t, x, c):
        return KS * (x[0] - x[2]) + c * (x[1] - x[3])

    def rhs(t, x, c):
        xs, vs, xu, vu = x
        y = road(t, speed)[0]
        f = force(t, x, c)
        return np.array([vs, -f / MS, vu, (f + KT * (y - xu)) / MU])

    def held_force(t, x):
        y = road(t, speed)[0]
        z = x[0] - x[2]
        return -KS * z if kind == "skyhook" else -KS * z - KT * (y - x[2])

    def rhs_slide(t, x):
        xs, vs, xu, vu = x
        y = road(t, speed)[0]
        f = held_force(t, x) + KS * (xs - xu)  # f = ks z + damper's force
        return np.array([vs, -f / MS, vu, (f + KT * (y - xu)) / MU])

    def body_acc(t, x, c=None):
        if c is None:
            return rhs_slide(t, x)[1]
        return rhs(t, x, c)[1]

    signs = [1.0, 1.0, -1.0]
    t, x = 0.0, np.zeros(4)
    changes, slides, pieces = [], [], []
    sliding = False
    while t < t_end - 1e-12:
        stop = tp if t < tp else t_end
        if not sliding:
            c = c_of(signs)

            def make(i, sign):
                def ev(tt, xx, cc):
                    return (xx[1], xx[3], xx[1] - xx[3])[i]
                ev.terminal = True
                ev.direction = -sign
                return ev

            events = [make(i, signs[i]) for i in range(3)]
            sol = solve_ivp(rhs, (t, stop), x, method="DOP853", rtol=1e-12, atol=1e-15,
                            args=(c,), events=events, dense_output=True)
            pieces.append((sol, c))
            t, x = sol.t[-1], sol.y[:, -1]
            hit = [i for i, te in enumerate(sol.t_events) if te.size]
            if sol.status != 1 or not hit:
                continue
            i = hit[0]
            trial = list(signs)
            trial[i] = -trial[i]
            if i == (0 if kind == "skyhook" else 1):
                # the gate: slide if neither side's acceleration of it leaves the surface
                up, down = list(signs), list(signs)
                up[i], down[i] = 1.0, -1.0
                acc_up = rhs(t, x, c_of(up))[gate]
                acc_down = rhs(t, x, c_of(down))[gate]
                if acc_up <= 0 <= acc_down:
                    sliding = True
                    changes.append(t)
                    slides.append([t, None])
                    x = x.copy()
                    x[gate] = 0.0
                    continue
            signs = trial
            if c_of(signs) != c:
                changes.append(t)
        else:
            k = 1.0 if x[1] - x[3] > 0 else -1.0  # z' keeps its sign while sliding
            i = 0 if kind == "skyhook" else 1
            up, down = list(signs), list(signs)
            up[i], down[i] = 1.0, -1.0
            up[2] = down[2] = k
            c_up, c_down = c_of(up), c_of(down)
            c_lo, c_hi = min(c_up, c_down), max(c_up, c_down)

            def e_lo(tt, xx, c_lo=c_lo):
                return held_force(tt, xx) - c_lo * (xx[1] - xx[3])

            def e_hi(tt, xx, c_hi=c_hi):
                return held_force(tt, xx) - c_hi * (xx[1] - xx[3])

            e_lo.terminal = e_hi.terminal = True
            sol = solve_ivp(rhs_slide, (t, stop), x, method="DOP853", rtol=1e-12,
                            atol=1e-15, events=[e_lo, e_hi], dense_output=True)
            pieces.append((sol, None))
            t, x = sol.t[-1], sol.y[:, -1]
            if sol.status == 1:
                reached = c_lo if sol.t_events[0].size else c_hi
                side = up if c_up == reached else down
                signs = side
                sliding = False
                slides[-1][1] = t
                changes.append(t)
            elif t >= tp - 1e-15 and t < t_end and stop == tp:
                continue  # the bump ends while it slides: go on after it
    best = 0.0
    for sol, c in pieces:
        grid = np.linspace(sol.t[0], sol.t[-1], 400)
        vals = [abs(body_acc(tt, sol.sol(tt), c)) for tt in grid]
        j = int(np.argmax(vals))
        a, b = grid[max(j - 1, 0)], grid[min(j + 1, grid.size - 1)]
        fit = minimize_scalar(lambda tt, sol=sol, c=c: -abs(body_acc(tt, sol.sol(tt), c)),
                              bounds=(a, b), method="bounded", options={"xatol": 1e-13})
        best = max(best, vals[j], -fit.fun)
    return np.array(changes), slides, best


@pytest.mark.parametrize("kind, speed", [("groundhook", 5.0), ("skyhook", 5.0)])
def test_quarter_car_sliding_against_a_written_out_filippov_solution(kind, speed):
    car = QuarterCar(MS, MU, KS, CS, KT)
    res = bump_response(car, OnOffLaw(kind, C_MIN, C_MAX), BUMP, speed)
    assert res.sliding
    end = res.segment_starts[-1] - 1e-6
    want_t, slides, peak = quarter_car_filippov_reference(kind, speed, res.run_end)
    assert slides
    got_t = res.coefficient_switches()
    got_t, want_t = got_t[got_t <= end], want_t[want_t <= end]
    assert got_t.size == want_t.size
    np.testing.assert_allclose(got_t, want_t, rtol=0, atol=1e-8)
    assert res.peaks["body_acceleration"] == pytest.approx(peak, rel=1e-8)
