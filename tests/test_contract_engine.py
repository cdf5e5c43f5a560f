"""The exact segmented engine on the half car, against answers it does not produce itself.

Independent answers used here:

* SciPy DOP853 (``rtol=1e-12``, ``atol`` tiny) restarted at every wheel's breakpoints,
  on the half car's equations of motion written here from Newton's laws (not from the
  package's matrices), its dense output sampled and every sampled extremum refined by a
  bounded ``minimize_scalar`` (the value) and ``brentq`` on the exact slope (the time),
  segment ends included as one-sided limits;
* the half car with the dynamic index ``Iy / (m a b) = 1``, whose motions above the two
  axles are the two quarter cars (the rear one delayed by ``(a + b) / V``), solved by
  the quarter car's own engines (the modal engine for the versed sine);
* a user ``control.ss`` and ``control.tf`` of the quarter car, written here from its
  equations of motion;
* the energy balance of the exact half-car response, integrated by ``quad``;
* python-control's ``forced_response``, converging at second order in the step (exact
  on a grid that holds every corner of a piece-wise linear road).

Besides, ``peaks_over_speed`` is checked point by point against ``road_response`` (a
consistency check of the batching over speeds).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import control
import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.optimize import brentq, minimize_scalar

from suspension_ctrl.engine.response import SegmentedResponse, peaks_over_speed, road_response
from suspension_ctrl.models.half_car import HC_OUTPUTS, Axle, HalfCar
from suspension_ctrl.roads.profiles import TrapezoidBump, VersedSineBump

TWO_PI = 2.0 * math.pi
FIELDS = ("primary_max", "primary_min", "residual_max", "residual_min")


# --------------------------------------------------------------------------------------
# Cars and roads
# --------------------------------------------------------------------------------------
@dataclass(frozen=True)
class Params:
    """A half car's physical parameters (SI)."""

    m: float = 1200.0
    iy: float = 1800.0
    a: float = 1.1
    b: float = 1.5
    muf: float = 40.0
    mur: float = 45.0
    ksf: float = 2.0e4
    ksr: float = 2.2e4
    csf: float = 1500.0
    csr: float = 1600.0
    ktf: float = 2.0e5
    ktr: float = 2.0e5

    @property
    def wheelbase(self) -> float:
        return self.a + self.b

    def car(self) -> HalfCar:
        return HalfCar(self.m, self.iy,
                       front=Axle(self.a, self.muf, self.ksf, self.csf, self.ktf),
                       rear=Axle(self.b, self.mur, self.ksr, self.csr, self.ktr))


TYPICAL = Params()
#: a + b = 0.3 m, shorter than every bump here (Iy = 1.2 m a b keeps pitch like bounce)
SHORT = Params(a=0.12, b=0.18, iy=1.2 * 1200.0 * 0.12 * 0.18)
#: dynamic index 1: the half car is two quarter cars
DECOUPLED = Params(iy=1200.0 * 1.1 * 1.5)


@dataclass(frozen=True)
class Road:
    """A bump as the test sees it: ``kind`` "sine" (versed sine) or "trapezoid"."""

    kind: str
    length: float
    height: float
    top: float | None = None  # trapezoid only; default length / 3

    def profile(self):
        if self.kind == "sine":
            return VersedSineBump(height=self.height, length=self.length)
        return TrapezoidBump(self.length, self.height, top=self.top)

    def corners(self) -> tuple[np.ndarray, np.ndarray]:
        """Distances [m] where the road changes form, and the heights there [m]."""
        if self.kind == "sine":
            return np.array([0.0, self.length]), np.zeros(2)
        top = self.length / 3.0 if self.top is None else self.top
        ramp = 0.5 * (self.length - top)
        return (np.array([0.0, ramp, ramp + top, self.length]),
                np.array([0.0, self.height, self.height, 0.0]))

    def height_and_rate(self, s: float, speed: float, s_mid: float) -> tuple:
        """Height [m] and its time rate [m/s] at distance ``s`` on the piece holding
        ``s_mid`` (so that a corner gives the one-sided limit of that piece)."""
        if self.kind == "sine":
            if not 0.0 <= s_mid <= self.length:
                return 0.0 * s, 0.0 * s
            ph = TWO_PI * s / self.length
            return (0.5 * self.height * (1.0 - np.cos(ph)),
                    0.5 * self.height * TWO_PI * speed / self.length * np.sin(ph))
        ks, ys = self.corners()
        if not ks[0] <= s_mid <= ks[-1]:
            return 0.0 * s, 0.0 * s
        i = min(int(np.searchsorted(ks, s_mid, side="right")) - 1, ks.size - 2)
        slope = (ys[i + 1] - ys[i]) / (ks[i + 1] - ks[i])
        return ys[i] + slope * (s - ks[i]), slope * speed + 0.0 * s


# --------------------------------------------------------------------------------------
# Equations of motion from Newton's laws (states z, z', theta, theta', xf, xf', xr, xr')
# --------------------------------------------------------------------------------------
MY_STATES = ("z", "z_dot", "theta", "theta_dot", "xf", "xf_dot", "xr", "xr_dot")


def accelerations(p: Params, x, yf, yr):
    """``z''``, ``theta''``, ``xf''``, ``xr''`` of the half car.

    The suspension tensions ``F = ks d + cs d'`` (``d`` the extension of the body point
    above the axle over the wheel) pull the body down and the wheel up; the front one
    acts ``a`` ahead of the centre of mass (nose-up moment ``-a Ff``), the rear ``b``
    behind (``+b Fr``); each tyre pushes its wheel with ``kt (y - x)``.
    """
    z, zd, th, thd, xf, xfd, xr, xrd = x
    ff = p.ksf * (z + p.a * th - xf) + p.csf * (zd + p.a * thd - xfd)
    fr = p.ksr * (z - p.b * th - xr) + p.csr * (zd - p.b * thd - xrd)
    return ((-ff - fr) / p.m, (-p.a * ff + p.b * fr) / p.iy,
            (ff + p.ktf * (yf - xf)) / p.muf, (fr + p.ktr * (yr - xr)) / p.mur)


def rate(p: Params, x, yf, yr):
    zdd, thdd, xfdd, xrdd = accelerations(p, x, yf, yr)
    return np.array([x[1], zdd, x[3], thdd, x[5], xfdd, x[7], xrdd])


def outputs(p: Params, x, yf, yr):
    """Every output, in the order of ``HC_OUTPUTS`` (written out here)."""
    zdd, thdd, xfdd, xrdd = accelerations(p, x, yf, yr)
    z, _, th, _, xf, _, xr, _ = x
    return np.array([zdd, thdd, zdd + p.a * thdd, zdd - p.b * thdd, xfdd, xrdd,
                     z + p.a * th - xf, z - p.b * th - xr, p.ktf * (yf - xf),
                     p.ktr * (yr - xr)])


def output_rates(p: Params, x, yf, yr, yfd, yrd):
    """Time derivative of every output: the outputs are linear in ``(x, y)``, so their
    rates are the same combinations of ``(x', y')``."""
    return outputs(p, rate(p, x, yf, yr), yfd, yrd)


def jacobian(p: Params) -> np.ndarray:
    return np.array([rate(p, e, 0.0, 0.0) for e in np.eye(8)]).T


# --------------------------------------------------------------------------------------
# The reference: DOP853 restarted at every wheel's breakpoints
# --------------------------------------------------------------------------------------
class Reference:
    def __init__(self, p: Params, road: Road, speed: float, rtol: float = 1e-12,
                 atol: float = 1e-16) -> None:
        self.p, self.road, self.speed = p, road, speed
        self.delays = np.array([0.0, p.wheelbase / speed])
        ks, _ = road.corners()
        knots = np.sort(np.concatenate([d + ks / speed for d in self.delays]))
        merged = [knots[0]]
        for t in knots[1:]:  # corners of the two wheels that coincide: one breakpoint
            if t - merged[-1] > 1e-12 * max(1.0, t):
                merged.append(t)
        self.duration = merged[-1]
        lam = np.linalg.eigvals(jacobian(p))
        self.period = TWO_PI / float(np.abs(lam).max())
        self.edges = np.append(merged, merged[-1] + 10.0 / float(np.min(-lam.real)))
        x = np.zeros(8)
        self.sols = []
        for k in range(len(merged)):
            sol = solve_ivp(lambda t, x, k=k: rate(self.p, x, *self.roads(k, t)[:2]),
                            (self.edges[k], self.edges[k + 1]), x, method="DOP853",
                            rtol=rtol, atol=atol, dense_output=True, max_step=self.period / 8)
            assert sol.success, sol.message
            self.sols.append(sol)
            x = sol.y[:, -1]

    def roads(self, k: int, t):
        """``yf, yr, yf', yr'`` at ``t`` on segment ``k`` (its own pieces)."""
        mid = 0.5 * (self.edges[k] + self.edges[k + 1])
        v = self.speed
        (yf, yfd), (yr, yrd) = (self.road.height_and_rate(v * (t - d), v, v * (mid - d))
                                for d in self.delays)
        return yf, yr, yfd, yrd

    def segment_outputs(self, k: int, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))
        yf, yr, _, _ = self.roads(k, t)
        return outputs(self.p, self.sols[k].sol(t), yf, yr)

    def segment_rates(self, k: int, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))
        return output_rates(self.p, self.sols[k].sol(t), *self.roads(k, t))

    def history(self, t: np.ndarray) -> np.ndarray:
        """Every output at ``0 <= t <= end`` (right limits at the breakpoints)."""
        k = np.clip(np.searchsorted(self.edges, t, side="right") - 1, 0, len(self.sols) - 1)
        out = np.empty((len(HC_OUTPUTS), t.size))
        for kk in np.unique(k):
            out[:, k == kk] = self.segment_outputs(kk, t[k == kk])
        return out

    def states(self, t: np.ndarray) -> np.ndarray:
        k = np.clip(np.searchsorted(self.edges, t, side="right") - 1, 0, len(self.sols) - 1)
        out = np.empty((8, t.size))
        for kk in np.unique(k):
            out[:, k == kk] = self.sols[kk].sol(t[k == kk])
        return out

    @functools.cache  # noqa: B019 - one reference per case, kept for the session
    def samples(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Segment ``k`` sampled at 200 points per period of the fastest mode."""
        lo, hi = self.edges[k], self.edges[k + 1]
        t = np.linspace(lo, hi, max(64, math.ceil((hi - lo) / self.period * 200)) + 1)
        return t, self.segment_outputs(k, t)

    def _extreme(self, j: int, sign: float, segments) -> tuple[float, float]:
        """Largest ``sign * q_j`` over whole segments, their ends as one-sided limits."""
        best_v, best_t = -np.inf, 0.0
        for k in segments:
            lo, hi = self.edges[k], self.edges[k + 1]
            if hi <= lo:
                continue
            t, qs = self.samples(k)
            n = t.size - 1
            q = sign * qs[j]
            cands = [(q[0], lo), (q[-1], hi)]
            pad = np.concatenate([[-np.inf], q, [-np.inf]])
            local = (q >= pad[:-2]) & (q >= pad[2:])  # the ends too: a peak just inside
            for i in np.flatnonzero(local & (q >= q.max() - 1e-3 * abs(q.max()))):
                a, b = t[max(i - 1, 0)], t[min(i + 1, n)]
                res = minimize_scalar(
                    lambda tt, k=k: -sign * float(self.segment_outputs(k, tt)[j][0]),
                    bounds=(a, b), method="bounded", options={"xatol": 1e-14})
                value, when = -float(res.fun), float(res.x)
                ra, rb = (float(self.segment_rates(k, x)[j][0]) for x in (a, b))
                if ra * rb < 0:  # the time from the slope's root (the value is flat there)
                    when = brentq(lambda tt, k=k: float(self.segment_rates(k, tt)[j][0]),
                                  a, b, xtol=1e-15, rtol=1e-15, maxiter=200)
                    value = max(value, sign * float(self.segment_outputs(k, when)[j][0]))
                cands.append((value, when))
            v, tt = max(cands)
            if v > best_v:
                best_v, best_t = v, tt
        return sign * best_v, best_t

    def extremes(self, j: int) -> dict[str, tuple[float, float]]:
        """Primary (to the last breakpoint, its left limit included) and residual (the
        tail, from its right limit) extremes: field -> (value, time)."""
        during, after = range(len(self.sols) - 1), [len(self.sols) - 1]
        return {"primary_max": self._extreme(j, 1.0, during),
                "primary_min": self._extreme(j, -1.0, during),
                "residual_max": self._extreme(j, 1.0, after),
                "residual_min": self._extreme(j, -1.0, after)}


CASES = {
    "sine-0.6m-2": (TYPICAL, Road("sine", 0.6, 0.06), 2.0),
    "sine-0.6m-7": (TYPICAL, Road("sine", 0.6, 0.06), 7.0),
    "sine-0.6m-20": (TYPICAL, Road("sine", 0.6, 0.06), 20.0),
    "sine-4m-3": (TYPICAL, Road("sine", 4.0, 0.08), 3.0),  # longer than the wheelbase
    "sine-4m-11": (TYPICAL, Road("sine", 4.0, 0.08), 11.0),
    "trapezoid-0.45m-2": (TYPICAL, Road("trapezoid", 0.45, 0.06), 2.0),
    "trapezoid-0.45m-6": (TYPICAL, Road("trapezoid", 0.45, 0.06), 6.0),
    "trapezoid-0.45m-15": (TYPICAL, Road("trapezoid", 0.45, 0.06), 15.0),
    "trapezoid-4m-5": (TYPICAL, Road("trapezoid", 4.0, 0.08), 5.0),
    # ramps and top 2.6 m = a + b: three rear corners on front ones
    "trapezoid-7.8m-coincident-8": (TYPICAL, Road("trapezoid", 7.8, 0.08, top=2.6), 8.0),
    # a + b = 0.3 m over the 0.45 m trapezoid (corners 0.15 m apart): shorter, coincident
    "short-car-trapezoid-3": (SHORT, Road("trapezoid", 0.45, 0.06), 3.0),
    "short-car-sine-4": (SHORT, Road("sine", 0.6, 0.06), 4.0),
}


@functools.cache
def reference(name: str) -> Reference:
    return Reference(*CASES[name])


@functools.cache
def response(name: str) -> SegmentedResponse:
    p, road, speed = CASES[name]
    resp = road_response(p.car(), road.profile(), speed)
    assert isinstance(resp, SegmentedResponse)
    return resp


def scaled_error(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    """Per output: ``max |got - want|`` over ``max |want|``."""
    return np.max(np.abs(got - want), axis=1) / np.max(np.abs(want), axis=1)


# --------------------------------------------------------------------------------------
# 1. Histories and extremes against restarted DOP853
# --------------------------------------------------------------------------------------
def test_the_coincident_cases_really_coincide():
    for name in ("trapezoid-7.8m-coincident-8", "short-car-trapezoid-3"):
        p, road, speed = CASES[name]
        ks, _ = road.corners()
        front, rear = ks / speed, (ks + p.wheelbase) / speed
        shared = np.isclose(rear[:, None], front[None, :], rtol=0, atol=1e-12).sum()
        assert shared >= 2, name
        assert p.wheelbase < road.length
        # the engine's breakpoints include both wheels' corners
        brk = response(name).breakpoints
        assert np.all(np.min(np.abs(brk[:, None] - np.union1d(front, rear)), axis=0) < 1e-12)


@pytest.mark.parametrize("name", list(CASES))
def test_histories_match_restarted_dop853(name):
    ref, resp = reference(name), response(name)
    assert resp.duration == pytest.approx(ref.duration, rel=1e-14)
    t = np.sort(np.random.default_rng(11).uniform(0.0, ref.edges[-1], 3000))
    t = np.concatenate([t, ref.edges[:-1]])  # at the breakpoints: right limits
    err = scaled_error(resp.evaluate(t), ref.history(t))
    assert err.max() <= 1e-9, dict(zip(HC_OUTPUTS, err, strict=True))
    # the states, by name
    rows = [resp.model.states.index(s) for s in MY_STATES]
    xs = resp.states(t)[rows]
    want = ref.states(t)
    err = np.max(np.abs(xs - want), axis=1) / np.max(np.abs(want), axis=1)
    assert err.max() <= 1e-9, dict(zip(MY_STATES, err, strict=True))


@pytest.mark.parametrize("name", list(CASES))
def test_extremes_of_every_output_match_refined_dop853(name):
    ref, resp = reference(name), response(name)
    found = resp.all_extremes()
    worst_v, worst_t = 0.0, 0.0
    for j, out in enumerate(HC_OUTPUTS):
        want = ref.extremes(j)
        ext = found[out]
        scale = max(abs(v) for v, _ in want.values())
        for f in FIELDS:
            gv, gt = getattr(ext, f), getattr(ext, f + "_time")
            wv, wt = want[f]
            ev, et = abs(gv - wv) / scale, abs(gt - wt) / max(wt, ref.duration)
            worst_v = max(worst_v, ev)
            worst_t = max(worst_t, et if abs(wv) > 1e-6 * scale else 0.0)
            assert ev <= 1e-9, (out, f, gv, wv)
            if abs(wv) > 1e-6 * scale:  # a time is defined (not a value of 0 held at rest)
                assert et <= 1e-9, (out, f, gt, wt)
        # the overall peak and its time
        assert ext.peak == pytest.approx(max(abs(v) for v, _ in want.values()), rel=1e-9)
        assert 0.0 <= ext.primary_max_time <= ref.duration + 1e-12
        assert ext.residual_max_time >= ref.duration - 1e-12
    print(f"{name}: worst value error {worst_v:.1e}, worst time error {worst_t:.1e}")


# --------------------------------------------------------------------------------------
# 2. Dynamic index 1: the two quarter cars
# --------------------------------------------------------------------------------------
QC_PAIRS = (("front_body_acceleration", "body_acceleration"),
            ("front_wheel_acceleration", "wheel_acceleration"),
            ("front_travel", "suspension_travel"), ("front_tyre_force", "tyre_force"))


@pytest.mark.parametrize("road", [Road("sine", 0.6, 0.06), Road("trapezoid", 0.45, 0.06),
                                  Road("trapezoid", 4.0, 0.08)], ids=["sine", "trapezoid",
                                                                      "trapezoid-4m"])
def test_dynamic_index_one_gives_the_quarter_cars(road):
    car = DECOUPLED.car()
    assert car.dynamic_index == pytest.approx(1.0, rel=1e-15)
    front, rear = car.quarter_cars()
    speeds = np.array([1.5, 4.0, 9.0, 21.0])
    half = peaks_over_speed(car, road.profile(), speeds)
    qf = peaks_over_speed(front, road.profile(), speeds)
    qr = peaks_over_speed(rear, road.profile(), speeds)
    delay = DECOUPLED.wheelbase / speeds
    for hc_front, qc in QC_PAIRS:
        hc_rear = hc_front.replace("front", "rear")
        for hc, q, shift in ((hc_front, qf, 0.0), (hc_rear, qr, delay)):
            np.testing.assert_allclose(half[hc].peak, q[qc].peak, rtol=1e-10, atol=0,
                                       err_msg=hc)
            np.testing.assert_allclose(half[hc].peak_time, q[qc].peak_time + shift,
                                       rtol=0, atol=1e-9, err_msg=hc)
    # and the histories themselves, at one speed
    v = 6.0
    rh = road_response(car, road.profile(), v)
    rf, rr = road_response(front, road.profile(), v), road_response(rear, road.profile(), v)
    t = np.linspace(0.0, 4.0, 801)
    for hc_front, qc in QC_PAIRS:
        want_f = rf.output(qc, t)
        np.testing.assert_allclose(rh.output(hc_front, t), want_f, rtol=0,
                                   atol=1e-10 * np.abs(want_f).max())
        want_r = rr.output(qc, t - DECOUPLED.wheelbase / v)
        np.testing.assert_allclose(rh.output(hc_front.replace("front", "rear"), t), want_r,
                                   rtol=0, atol=1e-10 * np.abs(want_r).max())


# --------------------------------------------------------------------------------------
# 3. User python-control models of the quarter car
# --------------------------------------------------------------------------------------
QC = (692.0, 40.0, 2.0e4, 1500.0, 2.0e5)  # ms, mu, ks, cs, kt
QC_NAMES = ("body_acceleration", "wheel_acceleration", "suspension_travel", "tyre_force")


def qc_statespace() -> control.StateSpace:
    """``ms xs'' = -ks (xs - xu) - cs (xs' - xu')``, ``mu xu'' = ks (xs - xu) + cs (xs' -
    xu') + kt (y - xu)``; states ``xs, xs', xu, xu'``."""
    ms, mu, ks, cs, kt = QC
    a = [[0, 1, 0, 0], [-ks / ms, -cs / ms, ks / ms, cs / ms], [0, 0, 0, 1],
         [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu]]
    b = [[0], [0], [0], [kt / mu]]
    c = [a[1], a[3], [1, 0, -1, 0], [0, 0, -kt, 0]]
    d = [[0], [kt / mu], [0], [kt]]
    return control.ss(a, b, c, d, inputs=["y"], outputs=list(QC_NAMES))


def qc_transfer_functions() -> dict[str, control.TransferFunction]:
    """Each output over ``y``, from the Laplace transform of the equations of motion:
    ``Xs/Y = kt (cs s + ks) / Delta``, ``Xu/Y = kt (ms s^2 + cs s + ks) / Delta``."""
    ms, mu, ks, cs, kt = QC
    pm = np.polymul
    delta = np.polysub(pm([ms, cs, ks], [mu, cs, ks + kt]), pm([cs, ks], [cs, ks]))
    xs = kt * np.array([cs, ks], float)
    xu = kt * np.array([ms, cs, ks], float)
    s2 = [1.0, 0.0, 0.0]
    nums = {"body_acceleration": pm(s2, xs), "wheel_acceleration": pm(s2, xu),
            "suspension_travel": np.polysub(xs, xu),
            "tyre_force": kt * np.polysub(delta, xu)}
    return {k: control.tf(np.trim_zeros(v, "f"), delta) for k, v in nums.items()}


def qc_builtin():
    from suspension_ctrl.models.quarter_car import QuarterCar

    return QuarterCar(*QC)


@pytest.mark.parametrize("road", [Road("sine", 0.6, 0.06), Road("trapezoid", 0.45, 0.06)],
                         ids=["sine", "trapezoid"])
def test_user_ss_and_tf_give_the_builtin_quarter_car(road):
    speeds = np.array([1.2, 3.0, 7.5, 18.0, 29.0])
    prof = road.profile()
    want = peaks_over_speed(qc_builtin(), prof, speeds, outputs=QC_NAMES)
    got = peaks_over_speed(qc_statespace(), prof, speeds)
    for name in QC_NAMES:
        np.testing.assert_allclose(got[name].peak, want[name].peak, rtol=1e-10, atol=0,
                                   err_msg=name)
        np.testing.assert_allclose(got[name].peak_time, want[name].peak_time, rtol=0,
                                   atol=1e-9, err_msg=name)
    for name, tf in qc_transfer_functions().items():
        (out,) = control.ss(tf).output_labels
        got = peaks_over_speed(tf, prof, speeds)[out]
        np.testing.assert_allclose(got.peak, want[name].peak, rtol=1e-10, atol=0,
                                   err_msg=name)
        np.testing.assert_allclose(got.peak_time, want[name].peak_time, rtol=0, atol=1e-9,
                                   err_msg=name)
        one = road_response(tf, prof, 5.0)
        ref = road_response(qc_builtin(), prof, 5.0)
        assert one.peak(out) == pytest.approx(ref.peak(name), rel=1e-10), name


# --------------------------------------------------------------------------------------
# 4. Energy balance
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["trapezoid-0.45m-6", "sine-4m-3",
                                  "trapezoid-7.8m-coincident-8"])
def test_energy_balance(name):
    """``int sum kt (y - x) x' dt = Delta(kinetic + suspension springs) + int c d'^2 dt``,
    and with the tyre springs' energy stored too the work is the road's,
    ``int sum kt (y - x) y' dt``."""
    p, road, v = CASES[name]
    resp = response(name)
    rows = [resp.model.states.index(s) for s in MY_STATES]
    delays = (0.0, p.wheelbase / v)

    def road_at(t):
        out = []
        for d in delays:
            s = v * (t - d)
            y, yd = road.height_and_rate(np.array([s]), v, s)
            out += [float(y[0]), float(yd[0])]
        return out  # yf, yf', yr, yr'

    def state(t):
        return resp.states(np.array([t]))[rows, 0]

    def powers(t):
        z, zd, th, thd, xf, xfd, xr, xrd = state(t)
        yf, yfd, yr, yrd = road_at(t)
        f_f, f_r = p.ktf * (yf - xf), p.ktr * (yr - xr)
        diss = (p.csf * (zd + p.a * thd - xfd) ** 2 + p.csr * (zd - p.b * thd - xrd) ** 2)
        return f_f * xfd + f_r * xrd, f_f * yfd + f_r * yrd, diss

    def energies(t):
        z, zd, th, thd, xf, xfd, xr, xrd = state(t)
        yf, _, yr, _ = road_at(t)
        kinetic = 0.5 * (p.m * zd**2 + p.iy * thd**2 + p.muf * xfd**2 + p.mur * xrd**2)
        springs = 0.5 * (p.ksf * (z + p.a * th - xf) ** 2 + p.ksr * (z - p.b * th - xr) ** 2)
        tyres = 0.5 * (p.ktf * (xf - yf) ** 2 + p.ktr * (xr - yr) ** 2)
        return kinetic + springs, kinetic + springs + tyres

    sigma = float(np.min(-np.linalg.eigvals(jacobian(p)).real))
    t_end = resp.duration + 30.0 / sigma
    ends = [*resp.breakpoints[1:], resp.duration + 0.37, t_end]  # settled by t_end
    scale = max(energies(t)[1] for t in np.linspace(0.0, resp.duration + 2.0, 400))
    edges = np.unique(np.concatenate([resp.breakpoints, ends]))
    acc = np.zeros(3)
    done = {0.0: acc.copy()}
    for lo, hi in zip(edges[:-1], edges[1:], strict=True):
        for i in range(3):
            acc[i] += quad(lambda t, i=i: powers(t)[i], lo, hi, epsabs=1e-13 * scale,
                           epsrel=1e-13, limit=400)[0]
        done[hi] = acc.copy()
    worst = 0.0
    for t in ends:
        w_wheel, w_road, diss = done[t]
        e_mech, e_all = energies(t)
        for gap in (w_wheel - e_mech - diss, w_road - e_all - diss):
            worst = max(worst, abs(gap) / scale)
            assert abs(gap) <= 1e-9 * scale, (t, gap, scale)
    # at the end everything has settled: the work went into the dampers
    assert energies(t_end)[1] <= 1e-12 * scale
    assert done[t_end][2] > 0.1 * scale
    print(f"{name}: energy scale {scale:.4g} J, worst imbalance / scale {worst:.1e}")


# --------------------------------------------------------------------------------------
# 5. Batching, and python-control's forced_response
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("road", [Road("sine", 0.6, 0.06), Road("trapezoid", 0.45, 0.06),
                                  Road("trapezoid", 7.8, 0.08, top=2.6)],
                         ids=["sine", "trapezoid", "trapezoid-coincident"])
def test_peaks_over_speed_equals_road_response_point_by_point(road):
    car = TYPICAL.car()
    speeds = np.geomspace(1.0, 30.0, 9)
    sweep = peaks_over_speed(car, road.profile(), speeds)
    assert list(sweep) == list(HC_OUTPUTS)
    for i, v in enumerate(speeds):
        one = road_response(car, road.profile(), float(v)).all_extremes()
        for out in HC_OUTPUTS:
            e, scale = one[out], one[out].peak
            for f in FIELDS:
                assert abs(getattr(sweep[out], f)[i] - getattr(e, f)) <= 1e-12 * scale, (
                    v, out, f)
                assert abs(getattr(sweep[out], f + "_time")[i] - getattr(e, f + "_time")) <= (
                    1e-10), (v, out, f)


def road_inputs(p: Params, road: Road, v: float, t: np.ndarray) -> np.ndarray:
    ks, ys = road.corners()
    out = []
    for d in (0.0, p.wheelbase / v):
        s = v * (t - d)
        if road.kind == "sine":
            on = (s >= 0) & (s <= road.length)
            out.append(np.where(on, 0.5 * road.height * (1 - np.cos(TWO_PI * s / road.length)),
                                0.0))
        else:
            out.append(np.interp(s, ks, ys, left=0.0, right=0.0))
    return np.vstack(out)


def test_forced_response_converges_at_second_order_and_is_exact_on_corners():
    p = TYPICAL
    sys = p.car().model().statespace()
    assert sys.ninputs == 2
    # the versed sine: the first-order hold's error falls as dt^2
    road, v = Road("sine", 0.6, 0.06), 5.0
    resp = road_response(p.car(), road.profile(), v)
    errs = []
    for dt in (2e-3, 1e-3, 5e-4):
        t = np.arange(0.0, 3.0 + dt / 2, dt)
        got = control.forced_response(sys, T=t, U=road_inputs(p, road, v, t)).outputs
        errs.append(scaled_error(np.asarray(got), resp.evaluate(t)).max())
    orders = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all(np.abs(orders - 2.0) <= 0.2), (orders, errs)
    assert errs[-1] <= 5e-4
    # the trapezoid on a grid holding every corner of both wheels: exact
    road, v = Road("trapezoid", 0.45, 0.06), 5.0  # corners 0.15 m, a + b = 2.6 m apart
    dt = 0.05 / v / 10
    t = np.arange(0.0, 3.0 + dt / 2, dt)
    got = control.forced_response(sys, T=t, U=road_inputs(p, road, v, t)).outputs
    err = scaled_error(np.asarray(got), road_response(p.car(), road.profile(), v).evaluate(t))
    assert err.max() <= 1e-10, err


@pytest.mark.parametrize("rate", [50.0, 1.0e9])
def test_a_first_order_lag_of_any_speed_over_the_trapezoid(rate):
    """``x' = -a (x - y)``: between corners ``x = y_k + s_k t - s_k/a + (x_k - y_k + s_k/a)
    exp(-a t)``, written here; its peak against the engine's, including a mode a million
    times faster than the passage (the grid resolves it only where it is alive)."""
    import control

    from suspension_ctrl.engine.response import road_response
    from suspension_ctrl.models.from_control import from_control
    from suspension_ctrl.roads.profiles import TrapezoidBump

    bump, speed = TrapezoidBump(0.45, 0.06), 2.0
    lag = from_control(control.ss([[-rate]], [[rate]], [[1.0]], [[0.0]], inputs="y",
                                  outputs="x"))
    tk, yk = bump.time_knots(speed)
    slopes = np.append(np.diff(yk) / np.diff(tk), 0.0)
    x_k, best, best_t = 0.0, 0.0, 0.0
    for k in range(tk.size):
        y0, s = yk[k], slopes[k]
        c = x_k - y0 + s / rate
        length = tk[k + 1] - tk[k] if k + 1 < tk.size else 40.0 / min(rate, 1e3)

        def x(t, y0=y0, s=s, c=c):
            return y0 + s * t - s / rate + c * math.exp(-rate * t)

        # x' = s - a c e^(-a t) = 0 at t* = ln(a c / s) / a, where that lies inside
        cands = [0.0, length]
        if s != 0 and rate * c / s > 0:
            t_star = math.log(rate * c / s) / rate
            if 0 < t_star < length:
                cands.append(t_star)
        for t in cands:
            if abs(x(t)) > abs(best):
                best, best_t = x(t), tk[k] + t
        x_k = x(length) if k + 1 < tk.size else x_k
    ext = road_response(lag, bump, speed).extremes("x")
    assert ext.peak == pytest.approx(abs(best), rel=1e-12)
    assert ext.peak_time == pytest.approx(best_t, abs=1e-9)
