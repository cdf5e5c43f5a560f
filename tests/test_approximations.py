"""Tests of the short- and long-bump approximations against answers they do not produce.

Code under test: ``symbolic/approximations.py`` (the SymPy series), the kernels it
emits (``suspension_ctrl/_generated/approx_kernels.py``) and the laws built on them
(``suspension_ctrl/approximations.py``).

The independent answers are

* expansions of the equation of motion derived by hand in the comments below;
* the DOP853 reference of ``tests/reference.py`` (no code from ``suspension_ctrl``) for
  exact peaks and time histories;
* brute-force maxima (dense grid plus ``minimize_scalar``) of hand-written formulas.

Normalisation (hb = 1, wn = 1, ``theta = wn t``, ``tau = t/tp = r theta / (2 pi)``,
``epsilon = 1/r``)::

    z'' + 2 zeta z' + z = -y'',  y = (1 - cos(r theta))/2 on 0 <= theta <= 2 pi/r,
    x = z + y,  x'' = -z - 2 zeta z'      (' = d/dtheta).

Short bump, by hand. In ``tau`` (``d/dtheta = (r/2pi) d/dtau``) the equation divided
by ``r**2`` reads ``z_tt/(4 pi^2) + (zeta/pi) eps z_t + eps^2 z = -cos(2 pi tau)/2``.
With ``z = z0 + eps z1 + eps^2 z2 + ...`` and zero initial state:

* ``z0_tt = -2 pi^2 cos(2 pi tau)``: ``z0 = -sin^2(pi tau)`` (the mass stays put);
* ``z1_tt = -4 pi zeta z0_t = 4 pi^2 zeta sin(2 pi tau)``:
  ``z1 = zeta (2 pi tau - sin(2 pi tau))``;
* ``z2_tt = -4 pi^2 z0 - 4 pi zeta z1_t = 4 pi^2 (1 - 4 zeta^2) sin^2(pi tau)``:
  ``z2_t = 4 pi^2 (1 - 4 zeta^2) (tau/2 - sin(2 pi tau)/(4 pi))``.

With ``z' = (r/2pi) z_t``, ``x'' = -z - (zeta/pi) r z_t`` collects, order by order,

* ``r``:    ``-(zeta/pi) z0_t = zeta sin(2 pi tau)``;
* ``1``:    ``-z0 - (zeta/pi) z1_t = sin^2 - 2 zeta^2 (1 - cos(2 pi tau))
  = (1 - 4 zeta^2) sin^2(pi tau)``;
* ``1/r``:  ``-z1 - (zeta/pi) z2_t = 2 zeta (1 - 2 zeta^2) (sin(2 pi tau) - 2 pi tau)``.

Only ``zeta`` enters, polynomially: the series is the same in every damping regime.
At ``zeta = 0`` it is ``sin^2(pi tau)`` with no ``r`` or ``1/r`` term (the undamped law,
peak 1); at ``zeta = 1/2`` the constant term vanishes. Also
``z' = -(r/2) sin(2 pi tau) + zeta (1 - cos(2 pi tau))
+ (1 - 4 zeta^2)(pi tau - sin(2 pi tau)/2)/r``, so at the bump's end (``tau = 1``)
``z = 2 pi zeta / r`` and ``z' = pi (1 - 4 zeta^2) / r``: at ``zeta = 0`` the bump
leaves the mass at rest in place moving at ``pi wn hb / r``, whose free motion peaks at
``pi / r``.

Long bump, by hand. ``x'' + 2 zeta x' + x = y + 2 zeta y'`` differentiated twice: the
acceleration ``a = x''`` obeys ``a'' + 2 zeta a' + a = y'' + 2 zeta y'''``, with
``y'' = r^2 cos(r theta)/2 = r^2/2 - r^4 theta^2/4 + O(r^6)`` and
``y''' = -r^3 sin(r theta)/2 = -r^4 theta/2 + O(r^6)`` at fixed ``theta``, and
``a(0) = 0``, ``a'(0) = -z'(0) - 2 zeta z''(0) = 2 zeta y''(0+) = zeta r^2``. So
``a = r^2 f2 + r^4 f4 + ...`` (no ``r^0``, ``r^1``, ``r^3`` terms: their right-hand
sides and initial values vanish) with

* ``f2'' + 2 zeta f2' + f2 = 1/2``, ``f2(0) = 0``, ``f2'(0) = zeta``: ``f2 = (1 - q)/2``
  with ``q`` the free response from ``(q, q') = (1, -2 zeta)``;
* ``f4'' + 2 zeta f4' + f4 = -theta^2/4 - zeta theta``, ``f4(0) = f4'(0) = 0``.

``q`` by hand (``wd = sqrt(1 - zeta^2)``, ``s = sqrt(zeta^2 - 1)``):
underdamped ``exp(-zeta theta) (cos(wd theta) - (zeta/wd) sin(wd theta))``, undamped
``cos(theta)``, critical ``exp(-theta) (1 - theta)``, overdamped
``exp(-zeta theta) (cosh(s theta) - (zeta/s) sinh(s theta))``. Its first minimum, from
``q' = 0``: ``wd theta* = atan2(2 zeta wd, 2 zeta^2 - 1)`` (underdamped),
``theta* = 2`` (critical), ``tanh(s theta*) = 2 zeta s / (2 zeta^2 - 1)`` (overdamped).
"""

from __future__ import annotations

import functools
import importlib
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from scipy.optimize import minimize_scalar

from suspension_ctrl import ParameterError
from suspension_ctrl._generated import approx_kernels
from suspension_ctrl.analysis import approximations as ap
from tests import reference

sp = pytest.importorskip("sympy")
mpmath = pytest.importorskip("mpmath")

TWO_PI = 2.0 * math.pi
#: Working precision of the 30-digit evaluations [significant digits].
DPS = 30
REGIMES = ("undamped", "underdamped", "critical", "overdamped")


@pytest.fixture(scope="module")
def approx(repo_root):
    return importlib.import_module("symbolic.approximations")


@pytest.fixture(scope="module")
def emit(repo_root):
    return importlib.import_module("symbolic.emit")


def _is_zero(expr):
    return sp.simplify(expr) == 0


# Hand-written formulas (see the module docstring), NumPy.


def hand_short(tau, r, zeta):
    """``(a1, a0, a_1)`` of the short-bump series, derived by hand."""
    s2 = np.sin(TWO_PI * tau)
    return (
        zeta * s2,
        (1 - 4 * zeta**2) * np.sin(np.pi * tau) ** 2,
        2 * zeta * (1 - 2 * zeta**2) * (s2 - TWO_PI * tau),
    )


def hand_short_slopes(tau, zeta):
    """``d/dtau`` of :func:`hand_short`."""
    c2 = np.cos(TWO_PI * tau)
    return (
        TWO_PI * zeta * c2,
        (1 - 4 * zeta**2) * np.pi * np.sin(TWO_PI * tau),
        2 * zeta * (1 - 2 * zeta**2) * TWO_PI * (c2 - 1),
    )


def hand_free(theta, q0, v0, zeta):
    """Free response ``q`` of ``q'' + 2 zeta q' + q = 0`` from ``(q0, v0)``, by hand."""
    if zeta < 1:
        wd = math.sqrt(1 - zeta**2)
        return math.exp(-zeta * theta) * (
            q0 * math.cos(wd * theta) + (v0 + zeta * q0) / wd * math.sin(wd * theta)
        )
    if zeta == 1:
        return math.exp(-theta) * (q0 + (v0 + q0) * theta)
    s = math.sqrt(zeta**2 - 1)
    return math.exp(-zeta * theta) * (
        q0 * math.cosh(s * theta) + (v0 + zeta * q0) / s * math.sinh(s * theta)
    )


def hand_theta_star(zeta):
    """First minimum of the free response from ``(1, -2 zeta)`` (module docstring)."""
    if zeta < 1:
        wd = math.sqrt(1 - zeta**2)
        return math.atan2(2 * zeta * wd, 2 * zeta**2 - 1) / wd
    if zeta == 1:
        return 2.0
    s = math.sqrt(zeta**2 - 1)
    return math.atanh(2 * zeta * s / (2 * zeta**2 - 1)) / s


def hand_long(zeta):
    """``(max f2, f4 at that time)`` of the long-bump series, by hand.

    ``f4 = -theta^2/4 + (1 - p)/2`` with ``p`` free from ``(1, 0)`` solves the ``f4``
    problem of the module docstring: ``f4(0) = 0``, ``f4'(0) = -p'(0)/2 = 0``, and
    ``f4'' + 2 zeta f4' + f4 = -1/2 - zeta theta - theta^2/4 + 1/2``.
    """
    th = hand_theta_star(zeta)
    f2 = 0.5 * (1 - hand_free(th, 1.0, -2 * zeta, zeta))
    f4 = -(th**2) / 4 + 0.5 * (1 - hand_free(th, 1.0, 0.0, zeta))
    return f2, f4


def brute_max(f, lo, hi, n=20001):
    """``max f`` over ``[lo, hi]``: dense grid, then a bounded search around the best."""
    x = np.linspace(lo, hi, n)
    vals = f(x)
    i = int(np.argmax(vals))
    a, b = x[max(i - 1, 0)], x[min(i + 1, n - 1)]
    res = minimize_scalar(lambda t: -float(f(t)), bounds=(a, b), method="bounded",
                          options={"xatol": 1e-14})
    return max(float(vals[i]), -res.fun)


@functools.cache
def ref_peak(name, r, zeta):
    return reference.peak(name, r, zeta)


def fitted_slope(r, err):
    """Slope of ``log|err|`` against ``log r`` (least squares)."""
    return float(np.polyfit(np.log(r), np.log(np.abs(err)), 1)[0])


# --------------------------------------------------------------------------------------
# 1. Structure of the short-bump series.


def test_short_bump_series_matches_the_hand_expansion(approx):
    tau, zeta = approx.tau, approx.zeta
    c = approx.short_bump_series("x_dd", "underdamped")
    assert sorted(c) == [-1, 0, 1]
    assert _is_zero(c[-1] - zeta * sp.sin(2 * sp.pi * tau))
    assert _is_zero(c[0] - (1 - 4 * zeta**2) * sp.sin(sp.pi * tau) ** 2)
    s2 = sp.sin(2 * sp.pi * tau)
    assert _is_zero(c[1] - 2 * zeta * (1 - 2 * zeta**2) * (s2 - 2 * sp.pi * tau))
    # The constant term vanishes identically at zeta = 1/2.
    assert _is_zero(c[0].subs(zeta, sp.Rational(1, 2)))


def test_short_bump_series_undamped_is_sin_squared(approx):
    tau = approx.tau
    c = approx.short_bump_series("x_dd", "undamped")
    assert _is_zero(c[-1]) and _is_zero(c[1])
    assert _is_zero(c[0] - sp.sin(sp.pi * tau) ** 2)


def test_short_bump_series_is_the_same_in_every_regime(approx):
    zeta = approx.zeta
    under = approx.short_bump_series("x_dd", "underdamped")
    over = approx.short_bump_series("x_dd", "overdamped")
    crit = approx.short_bump_series("x_dd", "critical")
    undamped = approx.short_bump_series("x_dd", "undamped")
    for k in (-1, 0, 1):
        assert _is_zero(under[k] - over[k]), k
        assert _is_zero(crit[k] - under[k].subs(zeta, 1)), k
        assert _is_zero(undamped[k] - under[k].subs(zeta, 0)), k


def test_short_bump_series_of_the_relative_motion(approx):
    # z and z' (over hb, wn hb), by hand in the module docstring.
    tau, zeta = approx.tau, approx.zeta
    s2, c2 = sp.sin(2 * sp.pi * tau), sp.cos(2 * sp.pi * tau)
    expected = {
        "z": {-1: 0, 0: -sp.sin(sp.pi * tau) ** 2, 1: zeta * (2 * sp.pi * tau - s2)},
        "z_d": {-1: -s2 / 2, 0: zeta * (1 - c2),
                1: (1 - 4 * zeta**2) * (sp.pi * tau - s2 / 2)},
    }
    for name, coeffs in expected.items():
        got = approx.short_bump_series(name, "underdamped")
        for k, v in coeffs.items():
            assert _is_zero(got[k] - v), (name, k, got[k])


# --------------------------------------------------------------------------------------
# 2. Long-bump series.


def hand_q(regime, theta, zeta):
    """SymPy ``q`` free from ``(1, -2 zeta)``, written from the ODE (module docstring)."""
    if regime == "undamped":
        return sp.cos(theta)
    if regime == "critical":
        return sp.exp(-theta) * (1 - theta)
    if regime == "underdamped":
        wd = sp.sqrt(1 - zeta**2)
        return sp.exp(-zeta * theta) * (sp.cos(wd * theta) - zeta / wd * sp.sin(wd * theta))
    s = sp.sqrt(zeta**2 - 1)
    return sp.exp(-zeta * theta) * (sp.cosh(s * theta) - zeta / s * sp.sinh(s * theta))


REGIME_ZETAS = {
    "undamped": (0,),
    "underdamped": ("0.05", "0.3", "0.7071", "0.93"),
    "critical": (1,),
    "overdamped": ("1.0001", "1.3", "2.5", "7"),
}
THETAS = ("0", "0.37", "1.9", "3.3", "6.1", "11.5")


@pytest.mark.parametrize("regime", REGIMES)
def test_long_bump_series(approx, regime):
    theta, zeta = approx.theta, approx.zeta
    c = approx.long_bump_series("x_dd", regime)
    for k in (0, 1, 3):
        assert _is_zero(c[k]), (regime, k, c[k])
    z_sym = {"undamped": 0, "critical": 1}.get(regime, zeta)
    f2_hand = (1 - hand_q(regime, theta, z_sym)) / 2
    f2, f4 = c[2], c[4]
    # The ODE of f2 and f4 (module docstring), residuals and initial values.
    for f, rhs, slope0 in ((f2, sp.Rational(1, 2), z_sym),
                           (f4, -(theta**2) / 4 - z_sym * theta, 0)):
        residual = sp.diff(f, theta, 2) + 2 * z_sym * sp.diff(f, theta) + f - rhs
        start = (f.subs(theta, 0), sp.diff(f, theta).subs(theta, 0) - slope0)
        with mpmath.workdps(DPS):
            for zs in REGIME_ZETAS[regime]:
                for ts in THETAS:
                    subs = {theta: sp.Float(ts, DPS), zeta: sp.Float(zs, DPS)}
                    for e in (residual, *start):
                        assert abs(sp.N(e.subs(subs), DPS)) < 1e-25, (regime, zs, ts, e)
    # f2 = (1 - q)/2, symbolically where SymPy manages, else at 30-digit points.
    if regime != "overdamped":
        assert _is_zero(f2 - f2_hand), (regime, sp.simplify(f2 - f2_hand))
    for zs in REGIME_ZETAS[regime]:
        for ts in THETAS:
            subs = {theta: sp.Float(ts, DPS), zeta: sp.Float(zs, DPS)}
            got, want = sp.N(f2.subs(subs), DPS), sp.N(f2_hand.subs(subs), DPS)
            assert abs(got - want) <= 1e-25 * max(1, abs(want)), (regime, zs, ts, got, want)


# --------------------------------------------------------------------------------------
# 3. Emitted kernels against the SymPy series at 30 digits, and the end state.

KERNEL_REL_TOL = 1e-12


def _kernel_points():
    rng = np.random.default_rng(20240613)
    taus = np.concatenate([[0.0, 0.25, 0.5, 1.0], rng.uniform(0, 1, 36)])
    zetas = np.concatenate([[0.0, 0.5, 1 / math.sqrt(2), 1.0], rng.uniform(0, 2, 36)])
    return taus, zetas


def test_short_bump_kernel_matches_series(approx):
    tau, zeta = approx.tau, approx.zeta
    c = approx.short_bump_series("x_dd", "underdamped")
    exprs = [c[-1], c[0], c[1]]
    exprs += [sp.diff(e, tau) for e in exprs]
    fns = [sp.lambdify((tau, zeta), e, modules="mpmath") for e in exprs]
    taus, zetas = _kernel_points()
    got = approx_kernels.short_bump_acceleration(taus, zetas)
    assert len(got) == 6
    with mpmath.workdps(DPS):
        want = np.array([[float(fn(mpmath.mpf(t), mpmath.mpf(z))) for t, z in zip(taus, zetas,
                                                                                  strict=True)]
                         for fn in fns])
    # Error of each output over the largest magnitude it takes on the samples.
    for i in range(6):
        scale = np.max(np.abs(want[i]))
        err = np.max(np.abs(np.asarray(got[i], float) - want[i])) / scale
        assert err < KERNEL_REL_TOL, (i, err)
    # And against the hand expansion.
    hand = hand_short(taus, 1.0, zetas) + hand_short_slopes(taus, zetas)
    for i in range(6):
        np.testing.assert_allclose(got[i], hand[i], rtol=0, atol=1e-12 * np.max(np.abs(hand[i])))


def test_short_bump_end_state(approx):
    tau, r, zeta = approx.tau, approx.r, approx.zeta
    end = approx.short_bump_end_state()
    from_series = {}
    for name in ("z", "z_d"):
        c = approx.short_bump_series(name, "underdamped")
        from_series[name] = (r * c[-1] + c[0] + c[1] / r).subs(tau, 1)
    assert _is_zero(end["z"] - from_series["z"])
    assert _is_zero(end["z_d"] - from_series["z_d"])
    assert _is_zero(end["z"] - 2 * sp.pi * zeta / r)  # by hand
    assert _is_zero(end["z_d"] - sp.pi * (1 - 4 * zeta**2) / r)
    # The emitted kernel.
    rs = np.array([0.7, 3.0, 50.0, 1000.0])
    zs = np.array([0.0, 0.5, 0.9, 1.7])
    kz, kv = approx_kernels.short_bump_end_state(rs[:, None], zs[None, :])
    with mpmath.workdps(DPS):
        for i, rv in enumerate(rs):
            for j, zv in enumerate(zs):
                subs = {r: sp.Float(rv, DPS), zeta: sp.Float(zv, DPS)}
                for k, name in ((kz, "z"), (kv, "z_d")):
                    want = float(sp.N(from_series[name].subs(subs), DPS))
                    assert abs(k[i, j] - want) <= 1e-14 * max(1.0, abs(want)), (rv, zv, name)


@pytest.mark.parametrize("zeta", [0.0, 0.3, 0.8])
def test_short_bump_end_state_against_reference(zeta):
    # The end state is the series to leading order: z(tp) - 2 pi zeta / r and
    # z'(tp) - pi (1 - 4 zeta^2) / r are O(1/r^2) (at zeta = 0, z(tp) = eps^2 z2(1) = pi^2/r^2).
    errs = []
    for r in (100.0, 1000.0):
        s1, _ = reference.solve(r, zeta, 1.0)
        z, zd = s1.sol(TWO_PI / r)
        kz, kv = approx_kernels.short_bump_end_state(r, zeta)
        assert kz == pytest.approx(TWO_PI * zeta / r, rel=1e-14, abs=1e-300)
        assert kv == pytest.approx(math.pi * (1 - 4 * zeta**2) / r, rel=1e-14)
        errs.append(np.array([abs(kz - z), abs(kv - zd)]))
    assert np.all(errs[1] < 20.0 / 1000.0**2), errs
    assert np.all(errs[1] < errs[0] / 30), errs


def test_generated_approximation_files_are_up_to_date(emit, repo_root):
    # The two sources emit.generated_files() writes for symbolic/approximations.py
    # (called directly: generated_files() also regenerates the sdof kernels, tested in
    # test_symbolic.py).
    files = {
        "approx_kernels.py": emit.approx_kernels_source(),
        "approx_expressions.py": emit.approx_expressions_source(),
    }
    folder = repo_root / "suspension_ctrl" / "_generated"
    for name in files:
        assert (folder / name).read_text(encoding="utf-8") == files[name], (
            f"{name} differs from what symbolic/ generates: run `python -m symbolic.emit`"
        )


def test_short_bump_acceleration_orders():
    taus = np.linspace(0, 1, 41)
    for r, zeta in ((3.0, 0.2), (40.0, 0.9), (1000.0, 0.0)):
        a1, a0, am1 = hand_short(taus, r, zeta)
        for order, want in ((1, r * a1), (0, r * a1 + a0), (-1, r * a1 + a0 + am1 / r)):
            got = ap.short_bump_acceleration(r, zeta, taus, order)
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12 * (1 + r))


@pytest.mark.parametrize("zeta", [0.1, 0.8])
def test_short_bump_acceleration_converges_to_the_time_history(zeta):
    # max over the bump of |series - exact|: O(1) for order 1 (the dropped a0),
    # O(1/r) for order 0, O(1/r^2) for order -1.
    taus = np.linspace(0, 1, 2001)
    errs = {1: [], 0: [], -1: []}
    rs = np.array([100.0, 1000.0])
    for r in rs:
        s1, _ = reference.solve(r, zeta, 1.0)
        th = TWO_PI * taus / r
        exact_acc = reference.quantity("acceleration", r, zeta, th, s1.sol(th), True)
        for order in errs:
            approx_acc = ap.short_bump_acceleration(r, zeta, taus, order)
            errs[order].append(np.max(np.abs(approx_acc - exact_acc)))
    for order, predicted in ((1, 0), (0, -1), (-1, -2)):
        assert fitted_slope(rs, errs[order]) == pytest.approx(predicted, abs=0.3), (order, errs)


# --------------------------------------------------------------------------------------
# 4. Orders of convergence against the independent DOP853 reference (tests/reference.py;
# it shares no code with suspension_ctrl, and agrees with exact.normalised_peaks to
# ~2e-13 at r = 100..1000 and ~2e-10 at r = 0.01..0.05, well below the errors measured).

SHORT_RS = np.geomspace(100, 1000, 5)
LONG_RS = np.geomspace(0.01, 0.05, 5)


@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.8])
@pytest.mark.parametrize("law, predicted", [("linear", -1), ("two-term", -2), ("three-term", -3)])
def test_short_bump_order_of_convergence(law, predicted, zeta):
    ex = np.array([ref_peak("acceleration", float(r), zeta) for r in SHORT_RS])
    err = ap.short_bump_peak_acceleration(SHORT_RS, zeta, law) / ex - 1
    slope = fitted_slope(SHORT_RS, err)
    assert slope == pytest.approx(predicted, abs=0.3), (law, zeta, err)


@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.8])
def test_short_linear_error_constant(zeta):
    # Exact peak ~ max |zeta r sin(phi) + B (1 - cos(phi))| = zeta r + |B| + O(1/r),
    # B = (1 - 4 zeta^2)/2, so r (zeta r / exact - 1) -> -|B| / zeta.
    r = 1000.0
    err = zeta * r / ref_peak("acceleration", r, zeta) - 1
    assert r * err == pytest.approx(-abs(1 - 4 * zeta**2) / (2 * zeta), rel=0.02)


@pytest.mark.parametrize("zeta", [0.3, 1.0, 1.5])
@pytest.mark.parametrize("law, predicted", [("damped", 2), ("damped-next", 4)])
def test_long_bump_order_of_convergence(law, predicted, zeta):
    ex = np.array([ref_peak("acceleration", float(r), zeta) for r in LONG_RS])
    err = ap.long_bump_peak_acceleration(LONG_RS, zeta, law) / ex - 1
    slope = fitted_slope(LONG_RS, err)
    assert slope == pytest.approx(predicted, abs=0.3), (law, zeta, err)


def test_long_damped_error_constant_at_critical_damping():
    # zeta = 1: exact ~ r^2 f2(2) + r^4 f4(2), f2(2) = (1 + e^-2)/2,
    # f4(2) = -1 + (1 - 3 e^-2)/2; so (law/exact - 1)/r^2 -> -f4/f2 = (1 + 3e^-2)/(1 + e^-2).
    r = 0.01
    err = ap.long_bump_peak_acceleration(r, 1.0, "damped") / ref_peak("acceleration", r, 1.0) - 1
    e2 = math.exp(-2)
    assert err / r**2 == pytest.approx((1 + 3 * e2) / (1 + e2), rel=1e-3)


def test_undamped_short_bump_peak_tends_to_one():
    # zeta = 0: x'' = -z exactly; z = -sin^2(pi tau) + eps^2 z2, z2 = pi^2 tau^2 - sin^2(pi tau)
    # (z2_tt = 4 pi^2 sin^2(pi tau) from rest), so the peak at tau = 1/2 is
    # 1 + (1 - pi^2/4)/r^2 + O(1/r^4) (the law is 1, error ~ 1/r^2).
    ex = np.array([ref_peak("acceleration", float(r), 0.0) for r in SHORT_RS])
    law = ap.short_bump_peak_acceleration(SHORT_RS, 0.0, "two-term")
    np.testing.assert_array_equal(law, 1.0)
    err = law / ex - 1
    slope = fitted_slope(SHORT_RS, err)
    assert slope == pytest.approx(-2, abs=0.3), err
    assert SHORT_RS[-1] ** 2 * (ex[-1] - 1) == pytest.approx(1 - math.pi**2 / 4, rel=1e-3)


def test_undamped_short_bump_displacement():
    # zeta = 0: the bump leaves the mass in place (z(tp) = 0) moving at pi wn hb / r,
    # free motion pi/r sin(theta): peak pi/r.
    law = ap.short_bump_peak_displacement(SHORT_RS, 0.0)
    np.testing.assert_allclose(law * SHORT_RS / math.pi, 1.0, rtol=1e-14)
    ex = np.array([ref_peak("displacement", float(r), 0.0) for r in SHORT_RS])
    err = np.abs(law / ex - 1)
    assert np.all(np.diff(err) < 0), err
    assert err[-1] < 1e-5, err


@pytest.mark.parametrize("zeta", [0.0, 0.3, 1.0])
def test_peaks_converge(zeta):
    for method, (r_far, r_near) in (("short-bump", (100.0, 1000.0)), ("long-bump", (0.05, 0.01))):
        far, near = ap.peaks(r_far, zeta, method), ap.peaks(r_near, zeta, method)
        assert sorted(near) == ["acceleration", "displacement", "relative_displacement"]
        for name in near:
            e_far = abs(float(far[name]) / ref_peak(name, r_far, zeta) - 1)
            e_near = abs(float(near[name]) / ref_peak(name, r_near, zeta) - 1)
            assert e_near < 0.01, (method, name, e_near)
            assert e_near < e_far / 4, (method, name, e_far, e_near)


# --------------------------------------------------------------------------------------
# 5. Closed forms.


def test_two_term_law_at_half_damping(approx):
    # B = (1 - 4 zeta^2)/2 = 0 at zeta = 1/2: the peak is zeta r.
    assert _is_zero(approx.two_term_peak().subs(approx.zeta, sp.Rational(1, 2)) - approx.r / 2)
    rs = np.geomspace(0.01, 1e4, 50)
    np.testing.assert_allclose(ap.short_bump_peak_acceleration(rs, 0.5, "two-term"), rs / 2,
                               rtol=1e-15)


def test_two_term_law_is_the_series_maximum(approx):
    # The symbolic two_term_peak, the numeric law and a brute-force maximum of
    # |r a1 + a0| over the bump (hand formulas) agree.
    fn = sp.lambdify((approx.r, approx.zeta), approx.two_term_peak(), modules="math")
    for r in (0.3, 2.0, 10.0, 300.0):
        for zeta in (0.0, 0.1, 0.5, 0.8, 1.5):
            want = brute_max(lambda t, r=r, zeta=zeta: np.abs(
                r * hand_short(t, r, zeta)[0] + hand_short(t, r, zeta)[1]), 0.0, 1.0)
            got = float(ap.short_bump_peak_acceleration(r, zeta, "two-term"))
            assert got == pytest.approx(want, rel=1e-10), (r, zeta)
            assert fn(r, zeta) == pytest.approx(got, rel=1e-14), (r, zeta)


def test_three_term_law_is_the_series_maximum():
    # Including small r and large zeta, where the maximum sits at the end tau = 1.
    rs = np.array([0.5, 1.0, 3.0, 10.0, 100.0, 1e4])
    zs = np.array([0.0, 0.05, 0.3, 0.5, 1 / math.sqrt(2), 1.0, 1.5, 3.0])
    got = ap.short_bump_peak_acceleration(rs[:, None], zs[None, :], "three-term")
    assert got.shape == (rs.size, zs.size)
    for i, r in enumerate(rs):
        for j, zeta in enumerate(zs):
            want = brute_max(lambda t, r=r, zeta=zeta: np.abs(
                np.dot([r, 1, 1 / r], np.array(hand_short(t, r, zeta)))), 0.0, 1.0)
            assert got[i, j] == pytest.approx(want, rel=1e-11), (r, zeta)


def test_long_damped_limits():
    rs = np.array([0.01, 0.1, 0.5])
    # zeta = 0: f2 = (1 - cos theta)/2, max 1.
    np.testing.assert_allclose(ap.long_bump_peak_acceleration(rs, 0.0, "damped"), rs**2,
                               rtol=1e-14)
    # Falls with zeta toward 1/2: the transmissibility T = (1 + 2 zeta s)/(1 + 2 zeta s + s^2)
    # has poles ~ -1/(2 zeta) and ~ -2 zeta and a zero at -1/(2 zeta); for large zeta the
    # zero cancels the slow pole, T ~ 1/(1 + s/(2 zeta)) is first order, and its step
    # response (f2 is that of the jump 1/2 of y''/r^2) no longer overshoots: f2 max -> 1/2.
    zs = np.linspace(0, 20, 401)
    ratio = ap.long_bump_peak_acceleration(1.0, zs, "damped")
    assert np.all(np.diff(ratio) < 0)
    assert ratio[-1] == pytest.approx(0.5, rel=0.02)
    assert ratio[-1] > 0.5


@pytest.mark.parametrize("zeta", [0.0, 0.02, 0.3, 0.5, 1 / math.sqrt(2), 0.95, 1.0, 1.0 + 1e-9,
                                  1.2, 3.0, 20.0])
def test_long_laws_closed_forms(zeta):
    # The f2 maximum and f4 at the same time, by hand (hand_long); and the free
    # response's own overshoot for the relative displacement: (r^2/2)(1 - min p), p from
    # (1, 0): min p = -exp(-zeta pi / wd) (underdamped), no minimum for zeta >= 1 (1/2).
    if zeta == 0:
        f2, f4 = 1.0, 1 - math.pi**2 / 4
    else:
        f2, f4 = hand_long(zeta)
    r = 0.2
    assert float(ap.long_bump_peak_acceleration(r, zeta, "undamped")) == pytest.approx(r**2)
    assert float(ap.long_bump_peak_acceleration(r, zeta, "damped")) == pytest.approx(
        r**2 * f2, rel=1e-12)
    assert float(ap.long_bump_peak_acceleration(r, zeta, "damped-next")) == pytest.approx(
        r**2 * f2 + r**4 * f4, rel=1e-12)
    rel = 0.5 * (1 + math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))) if zeta < 1 else 0.5
    assert float(ap.long_bump_peak_relative_displacement(r, zeta)) == pytest.approx(
        r**2 * rel, rel=1e-12)


@pytest.mark.parametrize("zeta", [1e-300, 1e-20, 1e-17])
def test_long_laws_at_tiny_damping(zeta):
    # Continuity in zeta: at zeta -> 0+ the laws tend to their zeta = 0 values
    # (f2 max = 1, f4 = 1 - pi^2/4 at theta = pi).
    r = 0.1
    assert float(ap.long_bump_peak_acceleration(r, zeta, "damped")) == pytest.approx(r**2)
    assert float(ap.long_bump_peak_acceleration(r, zeta, "damped-next")) == pytest.approx(
        r**2 + r**4 * (1 - math.pi**2 / 4))


def test_long_laws_at_critical_damping():
    e2 = math.exp(-2)
    r = np.array([0.01, 0.3])
    np.testing.assert_allclose(ap.long_bump_peak_acceleration(r, 1.0, "damped"),
                               r**2 * (1 + e2) / 2, rtol=1e-14)
    np.testing.assert_allclose(ap.long_bump_peak_acceleration(r, 1.0, "damped-next"),
                               r**2 * (1 + e2) / 2 + r**4 * (-0.5 - 1.5 * e2), rtol=1e-14)


# --------------------------------------------------------------------------------------
# 6. validity_threshold on hand-made errors, and validity_map on a small grid.


def test_validity_threshold_synthetic():
    ratio = np.array([1.0, 2.0, 4.0, 8.0, 16.0])
    err = np.array([
        # always ok, never ok, ok from 4, dips out at 4, ok only at the end, ok only at 1
        [0.00, 0.5, 0.30, 0.01, 0.9, -0.01],
        [0.01, 0.5, 0.20, 0.02, 0.9, 0.20],
        [-0.02, 0.5, 0.04, -0.30, 0.9, 0.30],
        [0.03, 0.5, -0.01, 0.03, 0.9, 0.40],
        [-0.04, 0.5, 0.00, 0.00, 0.01, 0.50],
    ])
    above = ap.validity_threshold(err, ratio, 0.05, "above")
    np.testing.assert_array_equal(above, [1.0, np.nan, 4.0, 8.0, 16.0, np.nan])
    below = ap.validity_threshold(err, ratio, 0.05, "below")
    np.testing.assert_array_equal(below, [16.0, np.nan, np.nan, 2.0, np.nan, 1.0])
    # A long-bump law that dips out and back in, seen from the small ratios.
    err_b = np.array([[0.0], [0.01], [0.2], [0.01], [0.3]])
    np.testing.assert_array_equal(ap.validity_threshold(err_b, ratio, 0.05, "below"), [2.0])
    # |error| equal to the tolerance counts as within it.
    edge = np.array([[0.5], [-0.25], [0.25]])
    np.testing.assert_array_equal(ap.validity_threshold(edge, ratio[:3], 0.25, "above"), [2.0])
    np.testing.assert_array_equal(ap.validity_threshold(edge[::-1], ratio[:3], 0.25, "below"),
                                  [2.0])
    # A wider tolerance admits everything.
    np.testing.assert_array_equal(ap.validity_threshold(err, ratio, 1.0, "above"), 1.0)
    np.testing.assert_array_equal(ap.validity_threshold(err, ratio, 1.0, "below"), 16.0)


def _naive_threshold(err, ratio, tol, side):
    out = []
    n = len(ratio)
    idx = range(n) if side == "above" else range(n - 1, -1, -1)
    order = list(idx)
    for j in range(err.shape[1]):
        found = math.nan
        for k, i in enumerate(order):
            if all(abs(err[m, j]) <= tol for m in order[k:]):
                found = ratio[i]
                break
        out.append(found)
    return np.array(out)


@settings(max_examples=60, deadline=None)
@given(
    hnp.arrays(np.float64, hnp.array_shapes(min_dims=2, max_dims=2, max_side=7),
               elements=st.floats(-0.2, 0.2)),
    st.sampled_from(["above", "below"]),
)
def test_validity_threshold_matches_a_naive_scan(err, side):
    ratio = np.geomspace(0.1, 10, err.shape[0])
    got = ap.validity_threshold(err, ratio, 0.05, side)
    np.testing.assert_array_equal(got, _naive_threshold(err, ratio, 0.05, side))


def test_validity_map_small_grid():
    ratio = [0.01, 0.03, 300.0, 1000.0]
    zeta = [0.3, 1.0]
    ds = ap.validity_map(ratio, zeta,
                         laws=("short/linear", "short/two-term", "long/undamped", "long/damped"))
    assert set(ds.data_vars) == {"exact", "error_short_linear", "error_short_two_term",
                                 "error_long_undamped", "error_long_damped"}
    assert ds["exact"].dims == ("ratio", "zeta")
    np.testing.assert_array_equal(ds["ratio"], ratio)
    np.testing.assert_array_equal(ds["zeta"], zeta)
    for i, r in enumerate(ratio):
        for j, z in enumerate(zeta):
            ex = ref_peak("acceleration", r, z)
            assert float(ds["exact"][i, j]) == pytest.approx(ex, rel=1e-8)
            b = (1 - 4 * z**2) / 2
            f2 = hand_long(z)[0]
            hand = {
                "error_short_linear": z * r,
                "error_short_two_term": math.hypot(z * r, b) + abs(b),
                "error_long_undamped": r**2,
                "error_long_damped": r**2 * f2,
            }
            for name, law in hand.items():
                assert float(ds[name][i, j]) == pytest.approx(law / ex - 1, rel=1e-6, abs=1e-9)
    # Where the laws hold: short ones at the large ratios, long ones at the small.
    assert np.all(np.abs(ds["error_short_two_term"][2:]) < 1e-3)
    assert np.all(np.abs(ds["error_long_damped"][:2]) < 1e-2)
    th = ap.validity_threshold(ds["error_long_damped"].values, ds["ratio"].values, 0.05, "below")
    np.testing.assert_array_equal(th, [0.03, 0.03])


# --------------------------------------------------------------------------------------
# 7. Errors name the parameter.


@pytest.mark.parametrize(
    "call, name",
    [
        (lambda: ap.short_bump_peak_acceleration(0.0, 0.3), "ratio"),
        (lambda: ap.short_bump_peak_acceleration(-1.0, 0.3), "ratio"),
        (lambda: ap.short_bump_peak_acceleration(np.nan, 0.3), "ratio"),
        (lambda: ap.short_bump_peak_acceleration([1.0, -2.0], 0.3), "ratio"),
        (lambda: ap.short_bump_peak_acceleration(10.0, -0.1), "zeta"),
        (lambda: ap.short_bump_peak_acceleration(10.0, np.inf), "zeta"),
        (lambda: ap.short_bump_peak_acceleration(10.0, 0.3, "quadratic"), "law"),
        (lambda: ap.short_bump_peak_acceleration(10.0, 0.3, "damped"), "law"),
        (lambda: ap.long_bump_peak_acceleration(0.0, 0.3), "ratio"),
        (lambda: ap.long_bump_peak_acceleration(0.1, -1.0), "zeta"),
        (lambda: ap.long_bump_peak_acceleration(0.1, 0.3, "two-term"), "law"),
        (lambda: ap.short_bump_peak_displacement(-3.0, 0.3), "ratio"),
        (lambda: ap.short_bump_peak_displacement(3.0, -0.3), "zeta"),
        (lambda: ap.long_bump_peak_relative_displacement(0.0, 0.3), "ratio"),
        (lambda: ap.long_bump_peak_relative_displacement(0.1, -0.3), "zeta"),
        (lambda: ap.short_bump_acceleration(0.0, 0.3, [0.5]), "ratio"),
        (lambda: ap.short_bump_acceleration(10.0, -0.3, [0.5]), "zeta"),
        (lambda: ap.short_bump_acceleration(10.0, 0.3, [np.nan]), "tau"),
        (lambda: ap.short_bump_acceleration(10.0, 0.3, [0.5], order=2), "order"),
        (lambda: ap.peaks(0.0, 0.3, "short-bump"), "ratio"),
        (lambda: ap.peaks(10.0, -0.3, "short-bump"), "zeta"),
        (lambda: ap.peaks(10.0, 0.3, "medium-bump"), "method"),
        (lambda: ap.validity_map([0.0, 1.0], [0.3]), "ratio"),
        (lambda: ap.validity_map([1.0], [-0.3]), "zeta"),
        (lambda: ap.validity_map([1.0], [0.3], laws=("short/quadratic",)), "laws"),
        (lambda: ap.validity_threshold(np.zeros((2, 1)), np.array([1.0, 2.0]), 0.05, "left"),
         "side"),
    ],
)
def test_bad_parameters_raise(call, name):
    with pytest.raises(ParameterError, match=f"`{name}`"):
        call()


def test_parameter_error_is_a_value_error():
    with pytest.raises(ValueError):
        ap.peaks(10.0, 0.3, "medium-bump")
