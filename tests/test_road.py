"""Tests of :mod:`suspension_ctrl.engine.response` against answers it does not produce itself.

Independent answers used here:

* python-control's ``forced_response`` (a first-order hold: the input is linear
  between time points, so on a uniform grid holding every knot it is exact for a
  piece-wise linear road). The SDOF's damper acts on ``y'``, which jumps at the knots;
  the model is written here in the observable form ``w = x' - (c/m) y`` (states
  ``x, w``, input ``y`` only, ``y'`` a feed-through), derived from the equation of
  motion, so the first-order hold stays exact;
* SciPy DOP853 (``rtol=1e-12``) restarted at every knot with the road of that segment,
  dense output, extremes refined by a bounded ``minimize_scalar`` on the dense output
  (the equations of motion written here from the physics);
* SymPy's closed form of the SDOF ``m x'' = c (y' - x') + k (y - x)`` under a ramp
  ``y = s t``, superposed for a ramp up to a plateau and evaluated with mpmath at 30
  digits;
* the exact versed-sine engine (:mod:`suspension_ctrl.engine.modal`) as the limit of finely
  sampled profiles, with the error of linear interpolation falling as ``N^-2``;
* rest at the road's final height, Newton's second law and the momentum balance of the
  whole car, linearity in the height and the invariance under ``(v, L) -> (2 v, 2 L)``.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import control
import mpmath
import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad, solve_ivp
from scipy.optimize import minimize_scalar

from suspension_ctrl.engine.extremes import Extremes
from suspension_ctrl.engine.response import SegmentedResponse, road_response
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.models.contract import Model, RoadInput
from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QuarterCar
from suspension_ctrl.models.sdof import SDOF, SDOF_OUTPUTS, sdof_matrices
from suspension_ctrl.roads.profiles import SampledProfile, TrapezoidBump, VersedSineBump, parse_bump

TWO_PI = 2.0 * math.pi

SDOF_MODEL = SDOF.from_modal(fn=1.4, zeta=0.3, mass=350.0)
CAR = QuarterCar.from_ratios(
    zeta=0.33, mass_ratio=0.114, stiffness_ratio=4.84, bounce_frequency=1.4, sprung_mass=350.0
)
#: The thesis's trapezoidal hump: 0.45 m long, 0.06 m high, flat top 0.15 m (L/3).
LENGTH, HEIGHT = 0.45, 0.06
SPEEDS = (1.1, 3.7, 8.4)
#: The sampled profiles' distances are multiples of this [m], so that a uniform time
#: grid can hold every knot.
DS = 0.01


# --------------------------------------------------------------------------------------
# Profiles, with their knots worked out here
# --------------------------------------------------------------------------------------
def sampled_step_up() -> tuple[np.ndarray, np.ndarray]:
    """50 samples, uneven spacing (1-4 DS), a smooth wavy road ending 0.04 m higher."""
    gaps = np.random.default_rng(20240611).integers(1, 5, size=49)
    k = np.concatenate([[0], np.cumsum(gaps)])
    s = k * DS
    u = s / s[-1]
    y = 0.04 * (3 * u**2 - 2 * u**3) + 0.012 * np.sin(3.1 * TWO_PI * u) * np.sin(math.pi * u)
    return s, y


def sampled_step_down() -> tuple[np.ndarray, np.ndarray]:
    """40 samples: a gentle rise, then a drop to 0.03 m below the start."""
    gaps = np.random.default_rng(7).integers(1, 4, size=39)
    k = np.concatenate([[0], np.cumsum(gaps)])
    s = k * DS
    u = s / s[-1]
    y = 0.02 * np.sin(math.pi * u) ** 2 - 0.03 * u**3 + 0.004 * np.cos(7.3 * u) - 0.004
    return s, y


@dataclass(frozen=True)
class Case:
    """A model crossing a profile at a speed, and the profile's knots in distance."""

    model: object
    profile: object
    speed: float
    s_knots: np.ndarray
    y_knots: np.ndarray
    base: float  # every knot distance is a multiple of this [m]

    @property
    def t_knots(self) -> np.ndarray:
        return self.s_knots / self.speed

    @property
    def duration(self) -> float:
        return float(self.t_knots[-1])

    @property
    def is_sdof(self) -> bool:
        return isinstance(self.model, SDOF)

    @property
    def outputs(self) -> tuple[str, ...]:
        return SDOF_OUTPUTS if self.is_sdof else QC_OUTPUTS


def full(model) -> Model:
    """The vehicle as a contract model with every output of its own matrices."""
    if isinstance(model, SDOF):
        a, b, c, d = sdof_matrices(model)
        return Model(a, b, c, d, inputs=(RoadInput(0), RoadInput(0, "velocity")),
                     outputs=SDOF_OUTPUTS)
    a, b, c, d = model.matrices()
    return Model(a, b, c, d, inputs=(RoadInput(0),), outputs=QC_OUTPUTS)


def trapezoid_case(model, speed: float, top: float | None = None) -> Case:
    top_len = LENGTH / 3.0 if top is None else top
    ramp = 0.5 * (LENGTH - top_len)
    if top_len == 0.0:
        s, y = [0.0, ramp, LENGTH], [0.0, HEIGHT, 0.0]
        base = ramp
    else:
        s, y = [0.0, ramp, ramp + top_len, LENGTH], [0.0, HEIGHT, HEIGHT, 0.0]
        base = top_len  # = ramp for the default top
    return Case(model, TrapezoidBump(LENGTH, HEIGHT, top=top), speed, np.array(s),
                np.array(y), base)


def sampled_case(model, speed: float, which: str) -> Case:
    s, y = sampled_step_up() if which == "up" else sampled_step_down()
    return Case(model, SampledProfile(s, y), speed, s, y, DS)


CASES = {
    **{f"sdof-trapezoid-{v}": (lambda v=v: trapezoid_case(SDOF_MODEL, v)) for v in SPEEDS},
    **{f"qc-trapezoid-{v}": (lambda v=v: trapezoid_case(CAR, v)) for v in SPEEDS},
    "sdof-triangle-3.7": lambda: trapezoid_case(SDOF_MODEL, 3.7, top=0.0),
    "qc-triangle-3.7": lambda: trapezoid_case(CAR, 3.7, top=0.0),
    "sdof-sampled-up-2.3": lambda: sampled_case(SDOF_MODEL, 2.3, "up"),
    "qc-sampled-up-2.3": lambda: sampled_case(CAR, 2.3, "up"),
    "sdof-sampled-down-5.1": lambda: sampled_case(SDOF_MODEL, 5.1, "down"),
    "qc-sampled-down-5.1": lambda: sampled_case(CAR, 5.1, "down"),
}


@functools.cache
def case(name: str) -> Case:
    return CASES[name]()


# --------------------------------------------------------------------------------------
# Physics, written here
# --------------------------------------------------------------------------------------
def sdof_physical(model: SDOF) -> tuple[float, float, float]:
    m = model.mass
    k = m * model.wn**2
    c = 2.0 * model.zeta * math.sqrt(k * m)
    return m, k, c


def car_physical(car: QuarterCar) -> tuple[float, ...]:
    return (car.sprung_mass, car.unsprung_mass, car.suspension_stiffness,
            car.suspension_damping, car.tyre_stiffness)


def rhs_and_outputs(model):
    """``f(x, y, y')`` (state rate) and ``g(x, y, y')`` (every output, package order)."""
    if isinstance(model, SDOF):
        m, k, c = sdof_physical(model)

        def f(x, y, yd):
            return np.array([x[1], (c * (yd - x[1]) + k * (y - x[0])) / m])

        def g(x, y, yd):
            xx, xd = x
            return np.array([xx, xd, (c * (yd - xd) + k * (y - xx)) / m, xx - y, xd - yd,
                             k * (y - xx), c * (yd - xd)])

        return f, g
    ms, mu, ks, cs, kt = car_physical(model)

    def accel(x, y):
        xs, vs, xu, vu = x
        fs = ks * (xs - xu) + cs * (vs - vu)
        return -fs / ms, (fs + kt * (y - xu)) / mu

    def f(x, y, yd):
        a_s, a_u = accel(x, y)
        return np.array([x[1], a_s, x[3], a_u])

    def g(x, y, yd):
        a_s, a_u = accel(x, y)
        xs, vs, xu, vu = x
        return np.array([xs, vs, a_s, xu, vu, a_u, xs - xu, xu - y, kt * (y - xu)])

    return f, g


def control_model(model) -> control.StateSpace:
    """A python-control model with the state driven by ``y`` alone (input ``(y, y')``)."""
    if isinstance(model, SDOF):
        m, k, c = sdof_physical(model)
        a, b = c / m, k / m
        # states x and w = x' - a y:  x' = w + a y,  w' = -b x - a w + (b - a^2) y
        am = [[0.0, 1.0], [-b, -a]]
        bm = [[a, 0.0], [b - a * a, 0.0]]
        cm = [[1, 0], [0, 1], [-b, -a], [1, 0], [0, 1], [-k, 0], [0, -c]]
        dm = [[0, 0], [a, 0], [b - a * a, a], [-1, 0], [a, -1], [k, 0], [-c * a, c]]
        return control.ss(am, bm, cm, dm)
    ms, mu, ks, cs, kt = car_physical(model)
    am = [[0, 1, 0, 0], [-ks / ms, -cs / ms, ks / ms, cs / ms], [0, 0, 0, 1],
          [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu]]
    bm = [[0, 0], [0, 0], [0, 0], [kt / mu, 0]]
    cm = [[1, 0, 0, 0], [0, 1, 0, 0], am[1], [0, 0, 1, 0], [0, 0, 0, 1], am[3],
          [1, 0, -1, 0], [0, 0, 1, 0], [0, 0, -kt, 0]]
    dm = [[0, 0], [0, 0], [0, 0], [0, 0], [0, 0], [kt / mu, 0], [0, 0], [-1, 0], [kt, 0]]
    return control.ss(am, bm, cm, dm)


def road(c: Case, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``y`` and ``y'`` (right limit at a knot), 0 before the profile, flat after it."""
    tk, yk = c.t_knots, c.y_knots
    y = np.interp(t, tk, yk, left=0.0, right=yk[-1])
    slope = np.append(np.diff(yk) / np.diff(tk), 0.0)
    k = np.searchsorted(tk, t, side="right") - 1
    yd = np.where(k >= 0, slope[np.clip(k, 0, slope.size - 1)], 0.0)
    return y, yd


def modes(model) -> np.ndarray:
    f, _ = rhs_and_outputs(model)
    n = 2 if isinstance(model, SDOF) else 4
    jac = np.array([f(e, 0.0, 0.0) for e in np.eye(n)]).T
    return np.linalg.eigvals(jac)


def tail_length(model) -> float:
    """After the passage: long enough for every mode to fall by exp(-12)."""
    return 12.0 / float(np.min(-modes(model).real))


# --------------------------------------------------------------------------------------
# Independent solutions
# --------------------------------------------------------------------------------------
def forced(c: Case, t_after: float = 3.0, step: float = 2e-3) -> tuple[np.ndarray, np.ndarray]:
    """``forced_response`` on a uniform grid (about ``step`` [s]) holding every knot."""
    per_base = c.base / c.speed
    sub = max(1, math.ceil(per_base / step))
    dt = per_base / sub
    n = int(round(c.duration / dt)) + math.ceil(t_after / dt)
    t = np.arange(n + 1) * dt
    # the knots lie on the grid (to rounding)
    on_grid = np.abs(c.t_knots / dt - np.round(c.t_knots / dt))
    assert on_grid.max() < 1e-9
    y, yd = road(c, t)
    resp = control.forced_response(control_model(c.model), T=t, U=np.vstack([y, yd]))
    return t, np.asarray(resp.outputs)


class Reference:
    """DOP853 restarted at every knot; dense output on each segment and the tail."""

    def __init__(self, c: Case, rtol: float = 1e-12, atol: float = 1e-15,
                 t_after: float | None = None) -> None:
        self.case = c
        f, self.g = rhs_and_outputs(c.model)
        tk, yk = c.t_knots, c.y_knots
        t_after = tail_length(c.model) if t_after is None else t_after
        self.edges = np.append(tk, tk[-1] + t_after)
        self.slopes = np.append(np.diff(yk) / np.diff(tk), 0.0)
        self.y0 = yk
        lam = modes(c.model)
        self.period = TWO_PI / float(np.abs(lam).max())
        x = np.zeros(2 if c.is_sdof else 4)
        self.sols = []
        for k in range(tk.size):
            s_k, t_k, y_k = self.slopes[k], self.edges[k], yk[k]
            sol = solve_ivp(
                lambda t, x, s_k=s_k, t_k=t_k, y_k=y_k: f(x, y_k + s_k * (t - t_k), s_k),
                (self.edges[k], self.edges[k + 1]), x, method="DOP853", rtol=rtol,
                atol=atol, dense_output=True, max_step=self.period / 8)
            assert sol.success, sol.message
            self.sols.append(sol)
            x = sol.y[:, -1]

    def segment_outputs(self, k: int, t: np.ndarray) -> np.ndarray:
        """Every output at times ``t`` of segment ``k`` (its own road: one-sided limits)."""
        t = np.atleast_1d(t)
        x = self.sols[k].sol(t)
        y = self.y0[k] + self.slopes[k] * (t - self.edges[k])
        return self.g(x, y, self.slopes[k])

    def outputs(self, t: np.ndarray) -> np.ndarray:
        """Every output at ``0 <= t <= end`` (right limits at the knots)."""
        k = np.clip(np.searchsorted(self.edges, t, side="right") - 1, 0, len(self.sols) - 1)
        out = np.empty((len(self.case.outputs), t.size))
        for kk in np.unique(k):
            m = k == kk
            out[:, m] = self.segment_outputs(kk, t[m])
        return out

    def _extreme(self, j: int, sign: float, segments) -> tuple[float, float]:
        """Largest ``sign * q_j`` over whole segments (ends as one-sided limits)."""
        best_v, best_t = -np.inf, 0.0
        for k in segments:
            lo, hi = self.edges[k], self.edges[k + 1]
            n = max(64, math.ceil((hi - lo) / self.period * 200))
            t = np.linspace(lo, hi, n + 1)
            q = sign * self.segment_outputs(k, t)[j]
            cands = [(q[0], lo), (q[-1], hi)]
            pad = np.concatenate([[-np.inf], q, [-np.inf]])
            local = (pad[1:-1] >= pad[:-2]) & (pad[1:-1] >= pad[2:])
            local[[0, -1]] = True
            for i in np.flatnonzero(local & (q >= q.max() - 1e-3 * abs(q.max()))):
                a, b = t[max(i - 1, 0)], t[min(i + 1, n)]
                res = minimize_scalar(
                    lambda tt, k=k: -sign * float(self.segment_outputs(k, tt)[j][0]),
                    bounds=(a, b), method="bounded", options={"xatol": 1e-14})
                cands.append((-float(res.fun), float(res.x)))
            v, tt = max(cands)
            if v > best_v:
                best_v, best_t = v, tt
        return sign * best_v, best_t

    def extremes(self, j: int) -> tuple[float, ...]:
        """``Extremes``-ordered values and times: during (segments before the last knot,
        its left limit included) and after (the tail, from its right limit)."""
        during = range(len(self.sols) - 1)
        after = [len(self.sols) - 1]
        out = []
        for segs in (during, after):
            for sign in (1.0, -1.0):
                out += self._extreme(j, sign, segs)
        return tuple(out)


@functools.cache
def reference(name: str) -> Reference:
    return Reference(case(name))


def scaled_error(got: np.ndarray, want: np.ndarray) -> np.ndarray:
    """Per output: ``max |got - want|`` over ``max |want|``."""
    return np.max(np.abs(got - want), axis=1) / np.max(np.abs(want), axis=1)


# --------------------------------------------------------------------------------------
# 1. Time histories
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(CASES))
def test_time_histories_match_forced_response(name):
    c = case(name)
    t, want = forced(c)
    resp = road_response(full(c.model), c.profile, c.speed)
    assert resp.outputs == c.outputs
    assert resp.duration == pytest.approx(c.duration, rel=1e-15)
    err = scaled_error(resp.evaluate(t), want)
    assert err.max() <= 1e-11, dict(zip(c.outputs, err, strict=True))


@pytest.mark.parametrize("name", list(CASES))
def test_time_histories_match_restarted_dop853(name):
    c, ref = case(name), reference(name)
    t = np.sort(np.random.default_rng(3).uniform(0.0, ref.edges[-1], 3000))
    t = np.concatenate([t, c.t_knots])  # at the knots themselves: right limits
    resp = road_response(full(c.model), c.profile, c.speed)
    err = scaled_error(resp.evaluate(t), ref.outputs(t))
    assert err.max() <= 1e-9, dict(zip(c.outputs, err, strict=True))
    # one output at a time gives the same rows
    for j, out in enumerate(c.outputs):
        np.testing.assert_array_equal(resp.output(out, t), resp.evaluate(t)[j])


def test_zero_before_the_profile():
    c = case("qc-trapezoid-3.7")
    resp = road_response(full(c.model), c.profile, c.speed)
    q = resp.evaluate(np.array([-1.0, -1e-9]))
    np.testing.assert_array_equal(q, 0.0)


# --------------------------------------------------------------------------------------
# 2. Extremes
# --------------------------------------------------------------------------------------
EXTREME_CASES = [
    *[(f"qc-trapezoid-{v}", o) for v in SPEEDS
      for o in ("xs_ddot", "xu_ddot", "suspension_travel", "tyre_force")],
    *[("qc-triangle-3.7", o) for o in ("xs_ddot", "xu_ddot", "suspension_travel")],
    *[("qc-sampled-up-2.3", o) for o in ("xs_ddot", "tyre_force", "suspension_travel")],
    *[(f"sdof-trapezoid-{v}", o) for v in SPEEDS for o in ("x_ddot", "z", "damper_force")],
    ("sdof-triangle-3.7", "x_ddot"),
    ("sdof-sampled-up-2.3", "x_ddot"),
    ("sdof-sampled-down-5.1", "x_ddot"),
    ("qc-sampled-down-5.1", "xu_ddot"),
]


@pytest.mark.parametrize(("name", "output"), EXTREME_CASES)
def test_extremes_match_refined_dop853(name, output):
    c, ref = case(name), reference(name)
    resp = road_response(full(c.model), c.profile, c.speed)
    ext = resp.extremes(output)
    assert isinstance(ext, Extremes)
    want = ref.extremes(c.outputs.index(output))
    got = (ext.primary_max, ext.primary_max_time, ext.primary_min, ext.primary_min_time,
           ext.residual_max, ext.residual_max_time, ext.residual_min, ext.residual_min_time)
    scale = max(abs(w) for w in want[0::2])
    labels = ("primary_max", "primary_min", "residual_max", "residual_min")
    for i, label in enumerate(labels):
        gv, gt, wv, wt = got[2 * i], got[2 * i + 1], want[2 * i], want[2 * i + 1]
        assert abs(gv - wv) <= 1e-9 * scale, (label, gv, wv)
        assert abs(gt - wt) <= 1e-6, (label, gt, wt)
    assert 0.0 <= ext.primary_max_time <= c.duration
    assert 0.0 <= ext.primary_min_time <= c.duration
    assert ext.residual_max_time >= c.duration and ext.residual_min_time >= c.duration
    # the summaries
    assert ext.primary == max(abs(ext.primary_max), abs(ext.primary_min))
    assert ext.residual == max(abs(ext.residual_max), abs(ext.residual_min))
    assert ext.peak == max(ext.primary, ext.residual)
    assert resp.peak(output) == ext.peak
    assert ext.peak_time in (ext.primary_max_time, ext.primary_min_time, ext.residual_max_time,
                             ext.residual_min_time)


@pytest.mark.parametrize("speed", [1.1, 3.7, 8.4])
def test_sdof_acceleration_one_sided_limits_at_the_knots(speed):
    """``y'`` jumps at every corner of the trapezoid, so ``x''`` jumps by ``c ds / m``.

    ``after`` must start from the right limit at the passage's end and ``during`` end
    with the left one. At every speed here the least acceleration after the passage is
    the right limit at its end; at 3.7 and 8.4 m/s (a passage short beside the natural
    period, the damper force dominant) the least one during it is the left limit at the
    end, and the largest the left limit at the top of the first ramp.
    """
    c = trapezoid_case(SDOF_MODEL, speed)
    ref = Reference(c, t_after=2.0)
    j = c.outputs.index("x_ddot")
    t_end, t_top = c.duration, float(c.t_knots[1])

    def limit(k, t):
        return float(ref.segment_outputs(k, np.array([t]))[j][0])

    left, right = limit(len(ref.sols) - 2, t_end), limit(len(ref.sols) - 1, t_end)
    m, _, cc = sdof_physical(SDOF_MODEL)
    slope = HEIGHT / (LENGTH / 3.0 / speed)
    assert right - left == pytest.approx(cc * slope / m, rel=1e-9)
    ext = road_response(full(c.model), c.profile, c.speed).extremes("x_ddot")
    tol = 1e-11 * abs(left)
    assert ext.residual_min_time == pytest.approx(t_end, abs=1e-12)
    assert ext.residual_min == pytest.approx(right, rel=0, abs=tol)
    assert ext.primary_min <= left + tol
    if speed > 3.0:
        assert ext.primary_min_time == pytest.approx(t_end, abs=1e-12)
        assert ext.primary_min == pytest.approx(left, rel=0, abs=tol)
        assert ext.primary_max_time == pytest.approx(t_top, abs=1e-12)
        assert ext.primary_max == pytest.approx(limit(0, t_top), rel=0, abs=tol)
        assert ext.primary_max > limit(1, t_top) + 0.5 * cc * slope / m  # not the right one


# --------------------------------------------------------------------------------------
# 3. SDOF ramp to a plateau: SymPy closed form
# --------------------------------------------------------------------------------------
@functools.cache
def ramp_closed_form():
    """``x(t)`` of ``x'' + 2 zeta wn x' + wn^2 x = 2 zeta wn s + wn^2 s t`` from rest, with
    ``zeta = 3/10`` (the symbols ``wn``, ``s`` free), by ``sympy.dsolve``."""
    t, wn, s = sp.symbols("t omega_n s", positive=True)
    zeta = sp.Rational(3, 10)
    x = sp.Function("x")
    ode = sp.Eq(x(t).diff(t, 2) + 2 * zeta * wn * x(t).diff(t) + wn**2 * x(t),
                2 * zeta * wn * s + wn**2 * s * t)
    sol = sp.dsolve(ode, x(t), ics={x(0): 0, x(t).diff(t).subs(t, 0): 0}).rhs
    sol = sp.simplify(sol)
    fns = [sp.lambdify((t, wn, s), sp.diff(sol, t, k), modules="mpmath") for k in range(3)]
    return fns


def test_sdof_ramp_to_plateau_matches_sympy_closed_form():
    mpmath.mp.dps = 30
    try:
        m = mpmath.mpf(350)
        wn = 2 * mpmath.pi * mpmath.mpf("1.4")
        zeta = mpmath.mpf(3) / 10
        k, c = m * wn**2, 2 * zeta * m * wn
        speed = 2.5
        t1 = mpmath.mpf("0.2") / mpmath.mpf("2.5")
        s = mpmath.mpf("0.05") / t1
        fns = ramp_closed_form()

        def exact(t):
            t = mpmath.mpf(t)
            x = [f(t, wn, s) for f in fns]
            y, yd = s * t, s
            if t > t1:  # minus the same ramp from t1: a plateau at 0.05 m
                x = [a - f(t - t1, wn, s) for a, f in zip(x, fns, strict=True)]
                y, yd = s * t1, mpmath.mpf(0)
            return [x[0], x[1], x[2], x[0] - y, x[1] - yd, k * (y - x[0]), c * (yd - x[1])]

        model = SDOF.from_modal(fn=1.4, zeta=0.3, mass=350.0)
        resp = road_response(full(model), SampledProfile([0.0, 0.2], [0.0, 0.05]), speed)
        t = np.concatenate([np.linspace(0.0, 3.0, 241), [0.08 - 1e-9, 0.08 + 1e-9, 7.0]])
        want = np.array([[float(v) for v in exact(tt)] for tt in t]).T
        err = scaled_error(resp.evaluate(t), want)
        assert err.max() <= 1e-12, dict(zip(SDOF_OUTPUTS, err, strict=True))
        # the mass has settled on the plateau by 7 s
        assert want[0, -1] == pytest.approx(0.05, rel=1e-6)
    finally:
        mpmath.mp.dps = 15


# --------------------------------------------------------------------------------------
# 4. Convergence to the versed sine
# --------------------------------------------------------------------------------------
def sampled_versed_sine(n: int, height: float, length: float) -> SampledProfile:
    s = np.linspace(0.0, length, n)
    return SampledProfile(s, 0.5 * height * (1.0 - np.cos(TWO_PI * s / length)))


@pytest.mark.parametrize(
    ("model", "outputs", "speed"),
    [(CAR, ("xs", "xu", "suspension_travel", "tyre_deflection"), 4.0),
     (SDOF_MODEL, ("x", "z"), 2.0)],
    ids=["quarter-car", "sdof"],
)
def test_sampled_versed_sine_converges_as_n_squared(model, outputs, speed):
    bump = VersedSineBump(height=HEIGHT, length=LENGTH)
    exact = road_response(full(model), bump, speed)
    t = np.linspace(0.0, bump.duration(speed) + 3.0, 4001)
    want = exact.evaluate(t)
    names = exact.outputs
    rows = [names.index(o) for o in outputs]
    peak_out = "xs_ddot" if isinstance(model, QuarterCar) else None
    errs, peak_errs = [], []
    for n in (100, 200, 400):
        r = road_response(full(model), sampled_versed_sine(n, HEIGHT, LENGTH), speed)
        assert r.duration == pytest.approx(exact.duration, rel=1e-14)
        errs.append(np.max(np.abs(r.evaluate(t)[rows] - want[rows]), axis=1))
        if peak_out:
            peak_errs.append(abs(r.peak(peak_out) - exact.peak(peak_out)))
    errs = np.array(errs)
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all(np.abs(orders - 2.0) <= 0.2), (orders, errs)
    if peak_out:
        p = np.log2(np.array(peak_errs[:-1]) / np.array(peak_errs[1:]))
        assert np.all(np.abs(p - 2.0) <= 0.2), (p, peak_errs)
        assert peak_errs[-1] <= 1e-4 * exact.peak(peak_out)


# --------------------------------------------------------------------------------------
# 5. Rest at the road's final height; conservation
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("name", ["qc-sampled-up-2.3", "qc-sampled-down-5.1",
                                  "sdof-sampled-up-2.3", "sdof-sampled-down-5.1",
                                  "qc-trapezoid-3.7"])
def test_comes_to_rest_at_the_final_height(name):
    c = case(name)
    resp = road_response(full(c.model), c.profile, c.speed)
    late = c.duration + 40.0 / float(np.min(-modes(c.model).real))  # transients < e^-40
    q = dict(zip(resp.outputs, resp.evaluate(np.array([late]))[:, 0], strict=True))
    h = float(c.y_knots[-1])
    tol = 1e-12 * HEIGHT
    if c.is_sdof:
        m, k, cc = sdof_physical(c.model)
        assert q["x"] == pytest.approx(h, abs=tol)
        for o in ("x_dot", "z", "z_dot"):
            assert abs(q[o]) <= tol, (o, q[o])
        assert abs(q["x_ddot"]) <= tol * SDOF_MODEL.wn**2
        assert abs(q["spring_force"]) <= tol * k
        assert abs(q["damper_force"]) <= tol * k
    else:
        kt = c.model.tyre_stiffness
        assert q["xs"] == pytest.approx(h, abs=tol)
        assert q["xu"] == pytest.approx(h, abs=tol)
        for o in ("xs_dot", "xu_dot", "suspension_travel", "tyre_deflection"):
            assert abs(q[o]) <= tol, (o, q[o])
        for o in ("xs_ddot", "xu_ddot"):
            assert abs(q[o]) <= tol * 1e4, (o, q[o])
        assert abs(q["tyre_force"]) <= tol * kt


@pytest.mark.parametrize("name", ["qc-trapezoid-1.1", "qc-sampled-up-2.3",
                                  "qc-sampled-down-5.1"])
def test_newton_and_momentum_of_the_whole_car(name):
    """``ms xs'' + mu xu'' = kt (y - xu)`` at every time, and since the car starts and
    ends at rest the tyre force's impulse ``int_0^inf kt (y - xu) dt`` is zero."""
    c = case(name)
    resp = road_response(full(c.model), c.profile, c.speed)
    ms, mu = c.model.sprung_mass, c.model.unsprung_mass
    t = np.linspace(0.0, c.duration + 5.0, 5001)
    q = dict(zip(resp.outputs, resp.evaluate(t), strict=True))
    f = q["tyre_force"]
    np.testing.assert_allclose(ms * q["xs_ddot"] + mu * q["xu_ddot"], f,
                               rtol=0, atol=1e-12 * np.abs(f).max())
    end = c.duration + 40.0 / float(np.min(-modes(c.model).real))
    edges = np.append(c.t_knots, end)
    fmax = float(np.abs(f).max())

    def force(tt):
        return float(resp.output("tyre_force", np.array([tt]))[0])

    impulse = sum(quad(force, a, b, epsabs=1e-13 * fmax * (b - a), epsrel=1e-12, limit=500)[0]
                  for a, b in zip(edges[:-1], edges[1:], strict=True))
    scale = float(np.trapezoid(np.abs(f), t))  # int |kt (y - xu)| dt, roughly
    assert abs(impulse) <= 1e-10 * scale, (impulse, scale)


# --------------------------------------------------------------------------------------
# 6. Linearity and scaling
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("model", [CAR, SDOF_MODEL], ids=["quarter-car", "sdof"])
def test_doubling_the_height_doubles_every_output(model):
    t = np.linspace(-0.1, 4.0, 3001)
    for one, two in (
        (TrapezoidBump(LENGTH, HEIGHT), TrapezoidBump(LENGTH, 2 * HEIGHT)),
        (SampledProfile(*sampled_step_up()),
         SampledProfile(sampled_step_up()[0], 2 * sampled_step_up()[1])),
    ):
        r1, r2 = road_response(full(model), one, 3.7), road_response(full(model), two, 3.7)
        q1, q2 = r1.evaluate(t), r2.evaluate(t)
        scale = np.abs(q1).max(axis=1, keepdims=True)
        assert np.all(np.abs(q2 - 2 * q1) <= 1e-13 * 2 * scale)
        for out in r1.outputs:
            e1, e2 = r1.extremes(out), r2.extremes(out)
            s = max(abs(e1.primary_max), abs(e1.primary_min))
            for f in ("primary_max", "primary_min", "residual_max", "residual_min"):
                assert abs(getattr(e2, f) - 2 * getattr(e1, f)) <= 1e-13 * 2 * s, (out, f)


@pytest.mark.parametrize("model", [CAR, SDOF_MODEL], ids=["quarter-car", "sdof"])
def test_twice_the_speed_over_twice_the_length_is_the_same_run(model):
    t = np.linspace(0.0, 3.0, 2001)
    s, y = sampled_step_down()
    for one, two in ((TrapezoidBump(LENGTH, HEIGHT), TrapezoidBump(2 * LENGTH, HEIGHT)),
                     (TrapezoidBump(LENGTH, HEIGHT, top=0.0),
                      TrapezoidBump(2 * LENGTH, HEIGHT, top=0.0)),
                     (SampledProfile(s, y), SampledProfile(2 * s, y))):
        for v in (1.1, 5.3):
            r1, r2 = road_response(full(model), one, v), road_response(full(model), two, 2 * v)
            assert r1.duration == r2.duration
            np.testing.assert_array_equal(r1.evaluate(t), r2.evaluate(t))
            for out in r1.outputs[:3]:
                assert r1.extremes(out) == r2.extremes(out)


# --------------------------------------------------------------------------------------
# 7. Defective A: the expm path
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("which", ["trapezoid", "sampled"])
def test_critically_damped_sdof_uses_expm_and_matches_dop853(which):
    model = SDOF.from_modal(fn=1.4, zeta=1.0, mass=350.0)
    c = trapezoid_case(model, 3.7) if which == "trapezoid" else sampled_case(model, 2.3, "up")
    resp = road_response(full(c.model), c.profile, c.speed)
    assert isinstance(resp, SegmentedResponse)
    assert resp._sol.modal is False  # a double eigenvalue: no trustworthy eigenvector basis
    # (the expm path costs far more per time than the modal one: few times here)
    ref = Reference(c, t_after=4.0)
    t = np.concatenate([np.linspace(0.0, ref.edges[-1], 301), c.t_knots])
    err = scaled_error(resp.evaluate(t), ref.outputs(t))
    assert err.max() <= 1e-9, dict(zip(c.outputs, err, strict=True))
    t_fr, want = forced(c, step=1.5e-2)
    err = scaled_error(resp.evaluate(t_fr), want)
    assert err.max() <= 1e-11, dict(zip(c.outputs, err, strict=True))
    j = c.outputs.index("x_ddot")
    ext = resp.extremes("x_ddot")
    want = ref.extremes(j)
    scale = max(abs(w) for w in want[0::2])
    got = (ext.primary_max, ext.primary_max_time, ext.primary_min, ext.primary_min_time,
           ext.residual_max, ext.residual_max_time, ext.residual_min, ext.residual_min_time)
    for i in range(4):
        assert abs(got[2 * i] - want[2 * i]) <= 1e-9 * scale, (i, got, want)
        assert abs(got[2 * i + 1] - want[2 * i + 1]) <= 1e-6, (i, got, want)


# --------------------------------------------------------------------------------------
# 8. Errors
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    "model",
    [SDOF.from_modal(fn=1.4, zeta=0.0, mass=350.0),
     QuarterCar.from_ratios(zeta=0.0, mass_ratio=0.114, stiffness_ratio=4.84,
                            bounce_frequency=1.4, sprung_mass=350.0)],
    ids=["sdof", "quarter-car"],
)
def test_undamped_model_is_refused(model):
    with pytest.raises(SimulationError, match="undamped"):
        road_response(full(model), TrapezoidBump(LENGTH, HEIGHT), 3.0)


@pytest.mark.parametrize("speed", [0.0, -1.0, float("nan"), float("inf")])
@pytest.mark.parametrize("profile", [TrapezoidBump(LENGTH, HEIGHT),
                                     SampledProfile([0.0, 0.2], [0.0, 0.05]),
                                     VersedSineBump(HEIGHT, LENGTH)],
                         ids=["trapezoid", "sampled", "versed-sine"])
def test_bad_speed_is_refused_by_name(speed, profile):
    with pytest.raises(ParameterError, match="`speed`"):
        road_response(full(CAR), profile, speed)


def test_unknown_output_and_model_and_profile():
    resp = road_response(full(CAR), TrapezoidBump(LENGTH, HEIGHT), 3.0)
    for call in (resp.extremes, resp.peak, resp.index):
        with pytest.raises(ParameterError, match="unknown output 'x_ddot'"):
            call("x_ddot")
    with pytest.raises(ParameterError, match="unknown output"):
        resp.output("speed", np.array([0.1]))
    with pytest.raises(ParameterError, match="`model`"):
        road_response("car", TrapezoidBump(LENGTH, HEIGHT), 3.0)
    with pytest.raises(ParameterError, match="`road`"):
        road_response(full(CAR), [0.0, 0.1], 3.0)


@pytest.mark.parametrize(
    "text",
    ["bogus:0.45:0.06", "trapezoid", "trapezoid:0.45", "trapezoid:0.45:0.06:0.1:0.2",
     "versed-sine:0.45:0.06:0.1", "trapezoid:abc:0.06", "trapezoid:0.45:0.06:x",
     "trapezoid:0.45:0.06:0.45", "trapezoid:0.45:0.06:0.6", "trapezoid:-0.45:0.06",
     "trapezoid:0.45:0", "versed-sine:0.45:-0.06", "trapezoid:0.45:nan", "", ":::"],
)
def test_parse_bump_refuses_bad_text(text):
    with pytest.raises(ParameterError, match="`--bump`"):
        parse_bump(text)


def test_parse_bump_good_text():
    assert parse_bump("trapezoid:0.45:0.06") == TrapezoidBump(0.45, 0.06)
    assert parse_bump(" Trapezoid : 0.45 : 0.06 : 0 ").top == 0.0
    assert parse_bump("versed-sine:0.45:0.06") == VersedSineBump(height=0.06, length=0.45)


@pytest.mark.parametrize("top", [0.45, 0.5, -0.1, float("nan")])
def test_trapezoid_refuses_a_bad_top(top):
    with pytest.raises(ParameterError, match="`top`"):
        TrapezoidBump(LENGTH, HEIGHT, top=top)


@pytest.mark.parametrize(
    ("distance", "height", "name"),
    [([0.0, 0.2, 0.1], [0.0, 0.1, 0.0], "`distance`"),
     ([0.0, 0.2, 0.2], [0.0, 0.1, 0.0], "`distance`"),
     ([0.0, 0.1, 0.2], [0.0, 0.1], "`height`"),
     ([0.0, 0.1], [0.0, 0.1, 0.2], "`height`"),
     ([0.3], [0.1], "`distance`"),
     ([[0.0, 0.1], [0.2, 0.3]], [[0.0, 0.1], [0.2, 0.3]], "`distance`"),
     ([0.0, float("nan")], [0.0, 0.1], "`distance`")],
)
def test_sampled_profile_refuses_bad_samples(distance, height, name):
    with pytest.raises(ParameterError, match=name):
        SampledProfile(distance, height)


def test_sampled_profile_is_relative_to_its_first_sample():
    p = SampledProfile([2.0, 2.1, 2.5], [0.3, 0.35, 0.28])
    s, y = p.knots()
    np.testing.assert_allclose(s, [0.0, 0.1, 0.5], rtol=0, atol=1e-15)
    np.testing.assert_allclose(y, [0.0, 0.05, -0.02], rtol=0, atol=1e-15)
    assert p.length == pytest.approx(0.5, rel=1e-15)


# --------------------------------------------------------------------------------------
# 9. pandas
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("model", [CAR, SDOF_MODEL], ids=["quarter-car", "sdof"])
def test_to_pandas(model):
    resp = road_response(full(model), TrapezoidBump(LENGTH, HEIGHT), 3.7)
    t = np.linspace(0.0, 1.0, 11)
    df = resp.to_pandas(t)
    want = QC_OUTPUTS if isinstance(model, QuarterCar) else SDOF_OUTPUTS
    assert list(df.columns) == list(want)
    assert df.index.name == "time"
    np.testing.assert_array_equal(df.index.to_numpy(), t)
    np.testing.assert_array_equal(df.to_numpy(), resp.evaluate(t).T)


@pytest.mark.parametrize("model", [SDOF.from_physical(300.0, 1.7e4, 300.0), CAR],
                         ids=["sdof", "quarter-car"])
def test_versed_sine_times_are_from_the_wheel_reaching_the_bump(model):
    """One wheel on the versed sine (the modal engine): every extreme's time gives its
    value, and the times agree with the segmented engine on the same bump."""
    from suspension_ctrl.engine.segmented import SegmentedSolution

    bump = VersedSineBump(height=0.05, length=0.5)
    resp = road_response(model, bump, 5.0)
    seg = SegmentedSolution(model.model(), bump, [5.0])
    other = dict(zip(resp.outputs, seg.extremes(range(len(resp.outputs))), strict=True))
    for out in resp.outputs:
        ext = resp.extremes(out)
        for key in ("primary_max", "primary_min", "residual_max", "residual_min"):
            value, when = getattr(ext, key), getattr(ext, key + "_time")
            scale = max(ext.peak, 1e-300)
            assert abs(resp.output(out, np.array([when]))[0] - value) <= 1e-9 * scale, key
            assert value == pytest.approx(float(getattr(other[out], key)[0]), rel=1e-9,
                                          abs=1e-12 * scale), key
        assert ext.peak_time == pytest.approx(float(other[out].peak_time[0]), abs=1e-9)
