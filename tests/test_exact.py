"""Tests of :mod:`suspension_ctrl.engine.closed_form` against answers it does not produce itself.

The independent answers are

* a reference integration written here (SciPy's DOP853 at ``rtol=1e-12``,
  ``atol=1e-14``, split at the bump's end) of the normalised equation of motion
  ``z'' + 2 zeta z' + z = -y''`` with ``y = (1 - cos(r theta)) / 2`` on
  ``0 <= theta <= 2 pi / r`` (``theta = wn t``, ``tau = t / tp = r theta / (2 pi)``);
* peaks refined from that reference with ``scipy.optimize.minimize_scalar``;
* limit cases whose answers are derived by hand in the comments.

Normalisation (as in the package): displacements over ``hb``, velocities over
``wn hb``, accelerations over ``wn**2 hb``, jerks over ``wn**3 hb``.
"""

from __future__ import annotations

import dataclasses
import functools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.optimize import brentq, minimize_scalar

from suspension_ctrl.engine.closed_form import normalised_peaks, normalised_response
from suspension_ctrl.engine.extremes import Extremes
from suspension_ctrl.errors import ParameterError

TWO_PI = 2.0 * math.pi
ALL_QUANTITIES = (
    "acceleration",
    "displacement",
    "relative_displacement",
    "velocity",
    "relative_velocity",
)
#: Signal holding each quantity, and the signal holding its derivative in theta.
SIGNAL = {
    "acceleration": ("x_dd", "x_ddd"),
    "displacement": ("x", "x_d"),
    "relative_displacement": ("z", "z_d"),
    "velocity": ("x_d", "x_dd"),
    "relative_velocity": ("z_d", "z_dd"),
}

RATIOS = (0.05, 0.2, 0.5, 0.9, 1.0, 1.1, 2.0, 5.0, 20.0, 200.0)
ZETAS = (0.0, 0.05, 0.3, 1.0 / math.sqrt(2.0), 1.0, 1.5, 3.0)
GRID = [(r, z) for r in RATIOS for z in ZETAS]


# --------------------------------------------------------------------------------------
# Independent reference: the ODE integrated here, not by suspension_ctrl.simulate.
# --------------------------------------------------------------------------------------
class Reference:
    """DOP853 solution of the normalised SDOF, with dense output on both pieces.

    States are ``z`` and ``dz/dtheta``. The bump is ``0 <= theta <= theta_end =
    2 pi / r``; after it the motion is free, integrated for ``n_periods`` natural
    periods (``2 pi`` each in theta).
    """

    def __init__(self, r: float, zeta: float, n_periods: float = 3.0) -> None:
        self.r, self.zeta = r, zeta
        self.theta_end = TWO_PI / r
        # Steps no longer than 0.5 rad keep the dense-output interpolant as accurate
        # as the steps themselves (measured: without it the free decay at r = 0.05,
        # zeta = 3 is off by 1e-6 relative in z').
        opts = dict(method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True, max_step=0.5)

        def during(th, s):
            ydd = 0.5 * r**2 * np.cos(r * th)
            return [s[1], -ydd - 2.0 * zeta * s[1] - s[0]]

        def after(th, s):
            return [s[1], -2.0 * zeta * s[1] - s[0]]

        self.on = solve_ivp(during, (0.0, self.theta_end), [0.0, 0.0], **opts)
        assert self.on.success
        th_stop = self.theta_end + TWO_PI * n_periods
        self.off = solve_ivp(after, (self.theta_end, th_stop), self.on.y[:, -1], **opts)
        assert self.off.success
        self.tau_stop = 1.0 + n_periods * r

    def signals(self, tau: np.ndarray | float) -> dict[str, np.ndarray]:
        """Normalised signals at ``tau`` in ``[0, tau_stop]``, built from the states."""
        tau = np.atleast_1d(np.asarray(tau, float))
        r, zeta = self.r, self.zeta
        theta = TWO_PI * tau / r
        z = np.empty_like(tau)
        zd = np.empty_like(tau)
        on = tau <= 1.0
        if on.any():
            z[on], zd[on] = self.on.sol(theta[on])
        if (~on).any():
            z[~on], zd[~on] = self.off.sol(theta[~on])
        w = TWO_PI * tau
        # Base input and its theta-derivatives: y = (1 - cos(r theta)) / 2.
        y = np.where(on, 0.5 * (1.0 - np.cos(w)), 0.0)
        yd = np.where(on, 0.5 * r * np.sin(w), 0.0)
        ydd = np.where(on, 0.5 * r**2 * np.cos(w), 0.0)
        zdd = -ydd - 2.0 * zeta * zd - z  # the equation of motion
        xdd = -z - 2.0 * zeta * zd  # x'' = z'' + y''
        return {
            "y": y,
            "x": z + y,
            "z": z,
            "x_d": zd + yd,
            "z_d": zd,
            "x_dd": xdd,
            "z_dd": zdd,
            "x_ddd": -zd - 2.0 * zeta * zdd,
        }

    def quantity(self, name: str, tau: np.ndarray | float) -> np.ndarray:
        return self.signals(tau)[SIGNAL[name][0]]

    def _refined_max(self, name: str, lo: float, hi: float, n: int) -> tuple[float, float]:
        """Signed value and time of ``max |q|`` on ``[lo, hi]``: dense sample + Brent."""
        tau = np.linspace(lo, hi, n)
        q = self.quantity(name, tau)
        mag = np.abs(q)
        # Refine every sampled local maximum close to the largest (two extremes can be
        # within 1e-7 of each other, e.g. the velocity at tau ~ 1/4 and ~ 3/4 for r << 1).
        padded = np.concatenate([[-1.0], mag, [-1.0]])
        local = (padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:])
        best_v, best_t = 0.0, lo
        for i in np.flatnonzero(local & (mag >= 0.99 * mag.max())):
            a, b = tau[max(i - 1, 0)], tau[min(i + 1, n - 1)]
            res = minimize_scalar(
                lambda t: -abs(self.quantity(name, t)[0]),
                bounds=(a, b),
                method="bounded",
                options={"xatol": 1e-14},
            )
            for t in (res.x, tau[i]):
                value = float(self.quantity(name, t)[0])
                if abs(value) > abs(best_v):
                    best_v, best_t = value, float(t)
        return best_v, best_t

    def primary(self, name: str) -> tuple[float, float]:
        # At least 400 samples per natural period and 2000 across the bump.
        n = max(2001, int(400 / self.r) + 1)
        return self._refined_max(name, 0.0, 1.0, n)

    def residual(self, name: str) -> tuple[float, float]:
        return self._refined_max(name, 1.0, self.tau_stop, 1201)

    def extreme(self, name: str, phase: str, sign: float) -> tuple[float, float]:
        """Value and time of the largest (``sign = 1``) or smallest (``-1``) ``q`` in a
        phase (``"primary"``: the bump; ``"residual"``: the simulated time after it), from
        the dense sample with every sampled local extremum near the best refined by Brent.
        """
        if phase == "primary":
            lo, hi, n = 0.0, 1.0, max(2001, int(400 / self.r) + 1)
        else:
            lo, hi, n = 1.0, self.tau_stop, 1201
        tau = np.linspace(lo, hi, n)
        q = sign * self.quantity(name, tau)
        padded = np.concatenate([[-np.inf], q, [-np.inf]])
        local = (padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:])
        spread = q.max() - q.min()
        best_v, best_t = -np.inf, lo
        for i in np.flatnonzero(local & (q >= q.max() - 0.01 * spread)):
            a, b = tau[max(i - 1, 0)], tau[min(i + 1, n - 1)]
            res = minimize_scalar(
                lambda t: -sign * self.quantity(name, t)[0],
                bounds=(a, b),
                method="bounded",
                options={"xatol": 1e-14},
            )
            for t in (res.x, tau[i]):
                value = sign * float(self.quantity(name, t)[0])
                if value > best_v:
                    best_v, best_t = value, float(t)
        return sign * best_v, best_t


@functools.cache
def reference(r: float, zeta: float) -> Reference:
    return Reference(r, zeta)


def time_grid(r: float) -> np.ndarray:
    """``tau`` across the bump (including both ends) and three natural periods after."""
    n_on = max(401, int(100 / r))
    return np.concatenate([np.linspace(0.0, 1.0, n_on), np.linspace(1.0, 1.0 + 3.0 * r, 601)[1:]])


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    """Largest ``|a - b|`` relative to the largest ``|b|``."""
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b)))


# --------------------------------------------------------------------------------------
# Time histories
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize(("r", "zeta"), GRID)
def test_response_matches_reference_integration(r, zeta):
    """GRID includes zeta = 0 and 1, and r = 1 with zeta = 0 (resonant form) and 0.3."""
    tau = time_grid(r)
    got = normalised_response(r, zeta, tau)
    want = reference(r, zeta).signals(tau)
    # z'' and x''' jump at the bump's ends; both sides take the bump's value at tau = 1.
    for name in ("y", "x", "z", "x_d", "z_d", "x_dd", "z_dd", "x_ddd"):
        assert rel_err(got[name], want[name]) < 1e-8, name


@pytest.mark.parametrize(
    ("r", "zeta"), [(0.3, 0.0), (1.0, 0.0), (2.0, 0.3), (3.0, 1.0), (7.0, 2.5)]
)
def test_response_continuous_at_bump_end(r, zeta):
    """x, x' and x'' are continuous at tau = 1, where the bump formula hands over."""
    got = normalised_response(r, zeta, np.array([1.0, 1.0 + 1e-12]))
    scale = normalised_response(r, zeta, time_grid(r))
    for name in ("x", "x_d", "x_dd", "z", "z_d"):
        jump = abs(got[name][1] - got[name][0])
        assert jump <= 1e-9 * np.max(np.abs(scale[name])), name


def test_response_at_rest_before_bump():
    got = normalised_response(2.0, 0.3, np.array([-1.0, -1e-9]))
    for name, value in got.items():
        assert np.all(value == 0.0), name


# --------------------------------------------------------------------------------------
# Peaks
# --------------------------------------------------------------------------------------
PEAK_GRID = [
    (r, z)
    for r in (0.05, 0.3, 0.9, 1.0, 1.7, 4.0, 30.0, 200.0)
    for z in (0.0, 0.1, 0.5, 1.0, 2.0, 3.0)
]


@pytest.mark.parametrize(("r", "zeta"), PEAK_GRID)
def test_peaks_match_refined_reference(r, zeta):
    peaks = normalised_peaks(r, zeta, ALL_QUANTITIES)
    ref = reference(r, zeta)
    for name in ALL_QUANTITIES:
        p = peaks[name]
        prim, prim_t = ref.primary(name)
        resid, resid_t = ref.residual(name)
        scale = max(abs(prim), abs(resid))
        assert abs(float(p.peak) - scale) <= 1e-8 * scale, name
        # Magnitudes: undamped, the residual extremes +A and -A tie, so the sign is
        # checked through the time instead (the reference at the reported time).
        assert abs(abs(float(p.primary)) - abs(prim)) <= 1e-8 * scale, name
        assert abs(abs(float(p.residual)) - abs(resid)) <= 1e-8 * scale, name
        assert 0.0 <= p.primary_time <= 1.0, name
        assert abs(abs(ref.quantity(name, p.primary_time)[0]) - p.primary) <= 1e-8 * scale, name
        if zeta == 0.0:
            # undamped: the residual oscillation never decays, its extremes have no time
            assert math.isnan(p.residual_time), name
            continue
        assert p.residual_time >= 1.0, name
        assert abs(abs(ref.quantity(name, p.residual_time)[0]) - p.residual) <= 1e-8 * scale, name


@pytest.mark.parametrize(("r", "zeta"), PEAK_GRID)
def test_peaks_bound_dense_sample_of_exact_history(r, zeta):
    peaks = normalised_peaks(r, zeta, ALL_QUANTITIES)
    tau = np.concatenate([np.linspace(0.0, 1.0, 20001), np.linspace(1.0, 1.0 + 3.0 * r, 20001)])
    hist = normalised_response(r, zeta, tau)
    for name in ALL_QUANTITIES:
        sampled = np.max(np.abs(hist[SIGNAL[name][0]]))
        assert peaks[name].peak >= sampled * (1.0 - 1e-12), name


@pytest.mark.parametrize(("r", "zeta"), PEAK_GRID)
def test_interior_primary_peak_is_stationary(r, zeta):
    """Where the primary peak is inside the bump, the quantity's slope vanishes there."""
    peaks = normalised_peaks(r, zeta, ALL_QUANTITIES)
    ref = reference(r, zeta)
    tau = np.linspace(0.0, 1.0, 4001)
    for name in ALL_QUANTITIES:
        t = float(peaks[name].primary_time)
        if not 1e-6 < t < 1.0 - 1e-6:
            continue
        value, slope = SIGNAL[name]
        slopes = ref.signals(tau)[slope]
        assert abs(ref.signals(t)[slope][0]) <= 1e-7 * np.max(np.abs(slopes)), name
        # and the exact history takes the reported value there
        exact = normalised_response(r, zeta, np.array([t]))[value][0]
        assert abs(exact) == pytest.approx(float(peaks[name].primary), rel=1e-12, abs=1e-300)


EXTREME_GRID = [
    (r, z) for r in (0.3, 0.9, 1.0, 2.0, 7.0) for z in (0.0, 0.2, 1.0 / math.sqrt(2.0), 1.0, 2.5)
]


@pytest.mark.parametrize(("r", "zeta"), EXTREME_GRID)
def test_max_and_min_match_refined_reference(r, zeta):
    """Signed max and min in each phase against DOP853 refined by Brent, to 1e-9 of the peak.

    After the bump, the reference sees three natural periods; undamped the oscillation
    repeats (max and min are its supremum and infimum, times ``nan``); damped it decays
    to 0, so the supremum (infimum) over all ``tau >= 1`` is at least (at most) 0: a
    response that keeps one sign after the bump has the limit 0 (at ``tau = inf``) as its
    max or min.
    """
    peaks = normalised_peaks(r, zeta, ALL_QUANTITIES)
    ref = reference(r, zeta)
    for name in ALL_QUANTITIES:
        e = peaks[name]
        scale = float(e.peak)
        for phase in ("primary", "residual"):
            for kind, sign in (("max", 1.0), ("min", -1.0)):
                want, _ = ref.extreme(name, phase, sign)
                if phase == "residual" and zeta > 0:
                    want = max(want, 0.0) if sign > 0 else min(want, 0.0)
                got = getattr(e, f"{phase}_{kind}")
                t = getattr(e, f"{phase}_{kind}_time")
                label = (name, phase, kind)
                assert abs(got - want) <= 1e-9 * scale, label
                if phase == "primary":
                    assert 0.0 <= t <= 1.0, label
                elif zeta == 0.0:
                    assert math.isnan(t), label
                    continue
                elif math.isinf(t):
                    assert got == 0.0 and zeta >= 1.0, label
                    continue
                else:
                    assert t >= 1.0, label
                # the reported time carries the reported value
                assert abs(ref.quantity(name, t)[0] - got) <= 1e-9 * scale, label
        assert e.primary_min <= e.primary_max and e.residual_min <= e.residual_max


# --------------------------------------------------------------------------------------
# Limit cases derived by hand
# --------------------------------------------------------------------------------------
# Undamped, during the bump: z'' + z = -(r^2 / 2) cos(r theta), z(0) = z'(0) = 0.
# Particular solution A cos(r theta) with A (1 - r^2) = -r^2 / 2, so for r != 1
#     z = A (cos(r theta) - cos(theta)),   A = r^2 / (2 (r^2 - 1)).
# At the bump's end theta_e = 2 pi / r, cos(r theta_e) = 1 and sin(r theta_e) = 0:
#     z_e = A (1 - cos(2 pi / r)),   z'_e = A sin(2 pi / r).
# After the bump z'' + z = 0: z = z_e cos(s) + z'_e sin(s) (s = theta - theta_e), an
# oscillation of amplitude sqrt(z_e^2 + z'_e^2) = |A| sqrt(2 - 2 cos(2 pi / r))
#     = r^2 |sin(pi / r)| / |r^2 - 1|.
# After the bump x = z (y = 0), x' = z', and x'' = -z: all five quantities oscillate with
# that same amplitude, and every extreme of the free oscillation reaches it.
def undamped_residual_amplitude(r: float) -> float:
    if r == 1.0:
        return math.pi / 2.0  # the limit r -> 1 of the formula (see the resonance test)
    return r**2 * abs(math.sin(math.pi / r)) / abs(r**2 - 1.0)


@pytest.mark.parametrize("r", [0.13, 0.3, 0.7, 1.0, 1.5, 3.0, 10.0, 200.0])
def test_undamped_residual_amplitude(r):
    peaks = normalised_peaks(r, 0.0, ALL_QUANTITIES)
    want = undamped_residual_amplitude(r)
    for name in ALL_QUANTITIES:
        assert abs(float(peaks[name].residual)) == pytest.approx(want, rel=1e-10), name


@pytest.mark.parametrize("n", [2, 3, 7])
def test_undamped_no_residual_when_bump_lasts_whole_periods(n):
    # r = 1 / n: the bump lasts n natural periods, sin(pi / r) = 0 and the mass is left
    # at rest: no residual vibration at all.
    r = 1.0 / n
    peaks = normalised_peaks(r, 0.0, ALL_QUANTITIES)
    for name in ALL_QUANTITIES:
        assert abs(float(peaks[name].residual)) <= 1e-12 * float(peaks[name].peak), name


def test_undamped_resonance_hand_solution():
    # r = 1, zeta = 0: z'' + z = -(1/2) cos(theta). Resonant particular solution
    # z_p = B theta sin(theta): z_p'' + z_p = 2 B cos(theta), so B = -1/4, and z_p already
    # satisfies z(0) = z'(0) = 0:
    #     z = -theta sin(theta) / 4,   z' = -(sin(theta) + theta cos(theta)) / 4,
    #     y = (1 - cos(theta)) / 2,    x = y + z,   x' = (sin(theta) - theta cos(theta)) / 4,
    #     x'' = -z = theta sin(theta) / 4,   theta = 2 pi tau in [0, 2 pi].
    # End of the bump: z = 0, z' = -2 pi / 4 = -pi / 2, then z = -(pi / 2) sin(s): the
    # residual amplitude of every quantity is pi / 2, reached over and over (undamped: the
    # residual max and min are the supremum pi / 2 and infimum -pi / 2, with no time).
    peaks = normalised_peaks(1.0, 0.0, ALL_QUANTITIES)
    for name in ALL_QUANTITIES:
        assert float(peaks[name].residual) == pytest.approx(math.pi / 2, rel=1e-12)
        assert peaks[name].residual_max == pytest.approx(math.pi / 2, rel=1e-12)
        assert peaks[name].residual_min == pytest.approx(-math.pi / 2, rel=1e-12)
        assert math.isnan(peaks[name].residual_max_time), name
        assert math.isnan(peaks[name].residual_min_time), name
    # Primary |z| = |x''|: stationary where sin + theta cos = 0, i.e. tan(theta) = -theta;
    # the larger root is in (3 pi / 2, 2 pi), and |theta sin(theta)| / 4 there (~1.2036)
    # is below pi / 2, so the overall peak is the residual one.
    th = brentq(lambda t: math.sin(t) + t * math.cos(t), 1.5 * math.pi, 2.0 * math.pi, xtol=1e-15)
    z_star = -th * math.sin(th) / 4.0
    assert z_star > 0.0
    assert peaks["relative_displacement"].primary_max == pytest.approx(z_star, rel=1e-12)
    assert peaks["acceleration"].primary_min == pytest.approx(-z_star, rel=1e-12)
    for name in ("relative_displacement", "acceleration"):
        assert float(peaks[name].primary) == pytest.approx(z_star, rel=1e-12)
        assert float(peaks[name].primary_time) == pytest.approx(th / TWO_PI, rel=1e-9)
        assert float(peaks[name].peak) == pytest.approx(math.pi / 2, rel=1e-12)
    # Primary x: x' = 0 where tan(theta) = theta, root in (pi, 3 pi / 2) (~4.4934), where
    # x ~ 1.705 > pi / 2: the displacement's peak is the primary one.
    th = brentq(lambda t: math.sin(t) - t * math.cos(t), math.pi, 1.5 * math.pi, xtol=1e-15)
    x_star = 0.5 * (1.0 - math.cos(th)) - th * math.sin(th) / 4.0
    assert peaks["displacement"].primary_max == pytest.approx(x_star, rel=1e-12)
    assert float(peaks["displacement"].primary_time) == pytest.approx(th / TWO_PI, rel=1e-9)
    assert float(peaks["displacement"].peak) == pytest.approx(x_star, rel=1e-12)
    # Primary x' and z': |x'| <= (1 + theta) / 4 < pi / 2 until near the end, where both
    # reach -pi / 2 with nonzero slope: the primary extreme is the end, tau = 1.
    for name in ("velocity", "relative_velocity"):
        assert peaks[name].primary_min == pytest.approx(-math.pi / 2, rel=1e-12)
        assert peaks[name].primary_min_time == 1.0
        assert float(peaks[name].primary_time) == 1.0
    # and the time history itself, against the formulas
    tau = np.linspace(0.0, 1.0, 257)
    theta = TWO_PI * tau
    got = normalised_response(1.0, 0.0, tau)
    np.testing.assert_allclose(got["z"], -theta * np.sin(theta) / 4, rtol=0, atol=1e-14)
    np.testing.assert_allclose(
        got["x_d"], (np.sin(theta) - theta * np.cos(theta)) / 4, rtol=0, atol=1e-14
    )


def _step_overshoot(zeta: float) -> float:
    """Peak of the unit-step response of the transmissibility (2 zeta s + 1)/(s^2 + 2 zeta s + 1).

    1/s - G(s)/s = s / (s^2 + 2 zeta s + 1), so the step response is
    g = 1 - exp(-zeta theta) (cos(wd theta) - zeta/wd sin(wd theta)) for zeta < 1, and
    g' = exp(-zeta theta) (2 zeta cos(wd theta) + (1 - 2 zeta^2)/wd sin(wd theta)), which
    first vanishes at wd theta = pi - phi, phi = atan2(2 zeta, (1 - 2 zeta^2) / wd).
    Critical (zeta = 1): g = 1 - exp(-theta) (1 - theta), g' = exp(-theta) (2 - theta),
    so max g = 1 + exp(-2).
    """
    if zeta == 1.0:
        return 1.0 + math.exp(-2.0)
    wd = math.sqrt(1.0 - zeta**2)
    a = math.pi - math.atan2(2.0 * zeta, (1.0 - 2.0 * zeta**2) / wd)
    return 1.0 - math.exp(-zeta * a / wd) * (math.cos(a) - zeta / wd * math.sin(a))


@pytest.mark.parametrize("zeta", [0.3, 1.0])
@pytest.mark.parametrize("r", [0.02, 0.01])
def test_long_bump_limit(r, zeta):
    # r -> 0 (bump much longer than the natural period): the mass follows the road,
    # z = O(r^2), so peak x / hb -> max y / hb = 1.
    # Acceleration: the base acceleration y'' = (r^2 / 2) cos(r theta) steps from 0 to
    # r^2 / 2 at theta = 0 and then varies on a time scale 1/r >> 1. Over the first few
    # natural periods it is a step of r^2 / 2, and x'' is that step filtered by the
    # transmissibility T(s) = (2 zeta s + 1) / (s^2 + 2 zeta s + 1), which overshoots:
    #     max |x''| / r^2 -> max(g) / 2 (not 1/2: that is only the quasi-static value,
    # reached at mid-bump, and the end-of-bump step gives max(g) - 1 < max(g)).
    # Corrections are O(r^2) (measured).
    peaks = normalised_peaks(r, zeta, ("displacement", "acceleration"))
    assert abs(float(peaks["displacement"].peak) - 1.0) <= r**2
    assert abs(float(peaks["acceleration"].peak) / r**2 - _step_overshoot(zeta) / 2) <= 2 * r**2


@pytest.mark.parametrize("r", [1e3, 3e3])
def test_short_bump_limit_undamped(r):
    # r -> infinity, zeta = 0: the bump is over before the mass moves, so z ~ -y during
    # it: peak |z| -> max y = 1 and peak |x''| = peak |z| -> 1 (x'' = -z). Precisely,
    # z = A (cos(2 pi tau) - cos(2 pi tau / r)) with A = r^2 / (2 (r^2 - 1)); at tau = 1/2
    # |z| = A (1 + cos(pi / r)) = 1 + (1 - pi^2 / 4) / r^2 + O(1/r^4).
    # The mass leaves with x' = integral of x'' dtheta ~ integral of y = pi / r, hence a
    # peak displacement r^2 sin(pi / r) / (r^2 - 1) ~ pi / r (residual formula above).
    peaks = normalised_peaks(r, 0.0, ALL_QUANTITIES)
    z_mid = r**2 / (2 * (r**2 - 1)) * (1 + math.cos(math.pi / r))
    assert float(peaks["relative_displacement"].peak) == pytest.approx(z_mid, rel=1e-7)
    assert float(peaks["acceleration"].peak) == pytest.approx(z_mid, rel=1e-7)
    assert abs(float(peaks["acceleration"].peak) - 1.0) <= 2.0 / r**2
    assert r * float(peaks["displacement"].peak) == pytest.approx(math.pi, abs=3.0 / r**2)
    # z' ~ -y' = -(r / 2) sin(2 pi tau): peak |z'| / r -> 1/2.
    assert float(peaks["relative_velocity"].peak) / r == pytest.approx(0.5, abs=5.0 / r**2)


def _undamped_acceleration(r: float, tau: np.ndarray) -> np.ndarray:
    # zeta = 0: x'' = -z = A (cos(2 pi tau / r) - cos(2 pi tau)), A = r^2 / (2 (r^2 - 1))
    # during the bump (from the undamped solution above).
    return r**2 / (2.0 * (r**2 - 1.0)) * (np.cos(TWO_PI * tau / r) - np.cos(TWO_PI * tau))


def _check_undamped_acceleration(r: float) -> None:
    tau = np.linspace(0.0, 1.0, 1001)
    got = normalised_response(r, 0.0, tau)["x_dd"]
    assert rel_err(got, _undamped_acceleration(r, tau)) < 1e-11
    peaks = normalised_peaks(r, 0.0, ("acceleration", "relative_displacement"))
    # |x''| = |z| at every instant, so their peaks coincide.
    acc, rel = float(peaks["acceleration"].peak), float(peaks["relative_displacement"].peak)
    assert acc == pytest.approx(rel, rel=1e-11)


@pytest.mark.parametrize("r", [0.5, 2.0, 20.0, 200.0])
def test_undamped_acceleration_hand_formula(r):
    _check_undamped_acceleration(r)


@pytest.mark.parametrize("r", [1e4, 1e5])
def test_undamped_acceleration_hand_formula_short_bump(r):
    _check_undamped_acceleration(r)


@pytest.mark.parametrize("zeta", [0.3, 3.0])
def test_short_bump_limit_damped(zeta):
    # r -> infinity with damping: still z ~ -y and z' ~ -y' (|y'| up to r / 2), and
    # x'' = -z - 2 zeta z' ~ y + 2 zeta y' is dominated by the damper: peak x'' / r -> zeta,
    # peak z' / r -> 1/2. The corrections are O(1/r): check the limit and that the error
    # falls like 1/r.
    errs = []
    for r in (1e3, 1e4):
        peaks = normalised_peaks(r, zeta, ("acceleration", "relative_velocity"))
        errs.append(abs(float(peaks["acceleration"].peak) / r - zeta))
        assert abs(float(peaks["relative_velocity"].peak) / r - 0.5) <= 10.0 / r
    assert errs[1] <= 0.02 * zeta
    assert 5.0 < errs[0] / errs[1] < 20.0


# --------------------------------------------------------------------------------------
# Property test
# --------------------------------------------------------------------------------------
@settings(max_examples=40, deadline=None)
@given(
    log_r=st.floats(math.log(0.05), math.log(200.0)),
    zeta=st.one_of(st.sampled_from([0.0, 1.0]), st.floats(0.0, 3.0)),
)
def test_peak_acceleration_property(log_r, zeta):
    # Hypothesis draws log_r = 0 (r = 1) with tiny zeta (e.g. 5e-245) early: before
    # commit f1106b8 that gave nan, see test_near_resonance_accuracy.
    r = math.exp(log_r)
    peak = float(normalised_peaks(r, zeta, ("acceleration",))["acceleration"].peak)
    ref = Reference(r, zeta)
    want = max(abs(ref.primary("acceleration")[0]), abs(ref.residual("acceleration")[0]))
    assert peak == pytest.approx(want, rel=1e-7)


# --------------------------------------------------------------------------------------
# Near resonance with light damping
# --------------------------------------------------------------------------------------
# The closed forms divide by D = (r^2 - 1)^2 + (2 zeta r)^2 and cancel, losing about
# eps / D; before f1106b8 that was 8e-4 relative at r = 1 +- 1e-7, zeta = 0 and nan
# where D rounds to 0 (r = 1 + 1e-9, zeta = 0; r = 1, zeta = 1e-9). Physically nothing
# happens there: the reference integration is as accurate as anywhere. The points
# straddle the package's switch to another method at D = 1e-4 (r = 1.005, zeta = 0.005).
@pytest.mark.parametrize(
    ("r", "zeta"),
    [
        (1.0 + 1e-7, 0.0),
        (1.0 - 1e-7, 0.0),
        (1.0 + 1e-9, 0.0),
        (1.0 + 1e-12, 0.0),
        (1.0, 1e-7),
        (1.0, 1e-9),
        (1.0, 5e-245),
        (1.0 + 1e-6, 1e-6),
        (1.0049, 0.0),
        (1.0051, 0.0),
        (1.0, 0.0049),
        (1.0, 0.0051),
    ],
)
def test_near_resonance_accuracy(r, zeta):
    tau = time_grid(r)[::4]
    got = normalised_response(r, zeta, tau)
    ref = reference(r, zeta)
    want = ref.signals(tau)
    for name in ("x", "z", "x_d", "z_d", "x_dd", "z_dd", "x_ddd"):
        assert rel_err(got[name], want[name]) < 1e-8, name
    peaks = normalised_peaks(r, zeta, ("displacement", "acceleration"))
    for name in ("displacement", "acceleration"):
        want_peak = max(abs(ref.primary(name)[0]), abs(ref.residual(name)[0]))
        assert float(peaks[name].peak) == pytest.approx(want_peak, rel=1e-8), name


# --------------------------------------------------------------------------------------
# Vectorisation and argument checks
# --------------------------------------------------------------------------------------
def test_peaks_broadcast_equals_pointwise():
    """Shape/broadcast test: compares the code with itself (2-D call vs scalar calls)."""
    r = np.array(RATIOS)[:, None]
    z = np.array(ZETAS)[None, :]
    grid = normalised_peaks(r, z, ALL_QUANTITIES)
    fields = ("peak", "primary", "primary_time", "residual", "residual_time", "peak_time",
              *(f.name for f in dataclasses.fields(Extremes)))
    for name in ALL_QUANTITIES:
        for f in fields:
            assert getattr(grid[name], f).shape == (len(RATIOS), len(ZETAS))
    for i, ri in enumerate(RATIOS):
        for j, zj in enumerate(ZETAS):
            point = normalised_peaks(ri, zj, ALL_QUANTITIES)
            for name in ALL_QUANTITIES:
                for f in fields:
                    got, want = getattr(grid[name], f)[i, j], getattr(point[name], f)
                    assert got == want or (math.isnan(got) and math.isnan(want)), (ri, zj, f)
    # scalar in, floats out; default quantities
    point = normalised_peaks(2.0, 0.3)
    assert set(point) == {
        "acceleration",
        "displacement",
        "relative_displacement",
        "relative_velocity",
    }
    assert np.shape(point["acceleration"].peak) == ()


def test_response_shape_follows_tau():
    tau = np.linspace(-0.5, 3.0, 12).reshape(3, 4)
    got = normalised_response(2.0, 0.3, tau)
    assert all(v.shape == (3, 4) for v in got.values())


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        (dict(ratio=0.0, zeta=0.1), r"`ratio`: must be > 0, got 0"),
        (dict(ratio=-2.5, zeta=0.1), r"`ratio`: must be > 0, got -2\.5"),
        (dict(ratio=[1.0, -3.0], zeta=0.1), r"`ratio`: must be > 0, got -3"),
        (dict(ratio=1.0, zeta=-0.25), r"`zeta`: must be >= 0, got -0\.25"),
        (dict(ratio=math.nan, zeta=0.1), r"`ratio`: must be finite, got nan"),
        (dict(ratio=1.0, zeta=math.inf), r"`zeta`: must be finite, got inf"),
        (dict(ratio=[1.0, math.inf], zeta=0.1), r"`ratio`: must be finite, got inf"),
        (dict(ratio=[1.0, 2.0, 3.0], zeta=[0.1, 0.2]), r"`ratio` \(3,\), `zeta` \(2,\)"),
        (dict(ratio="fast", zeta=0.1), r"`ratio`.*'fast'"),
        (dict(ratio=1.0, zeta=0.1, quantities=("jerk",)), r"`quantities`.*'jerk'"),
    ],
)
def test_peaks_invalid_arguments(kwargs, match):
    with pytest.raises(ParameterError, match=match):
        normalised_peaks(**kwargs)


@pytest.mark.parametrize(
    ("args", "match"),
    [
        ((0.0, 0.1, [0.5]), r"`ratio`: must be > 0, got 0"),
        ((1.0, -1.0, [0.5]), r"`zeta`: must be >= 0, got -1"),
        ((math.nan, 0.1, [0.5]), r"`ratio`: must be finite, got nan"),
        ((1.0, 0.1, [0.5, math.nan]), r"`tau`: must be finite, got nan"),
        ((1.0, 0.1, [math.inf]), r"`tau`: must be finite, got inf"),
        (([1.0, 2.0], 0.1, [0.5]), r"`ratio`: must be a scalar"),
        ((1.0, [0.1, 0.2], [0.5]), r"`zeta`: must be a scalar"),
    ],
)
def test_response_invalid_arguments(args, match):
    with pytest.raises(ParameterError, match=match):
        normalised_response(*args)
