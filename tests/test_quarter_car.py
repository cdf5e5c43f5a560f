"""Tests of :mod:`suspension_ctrl.models.quarter_car` against answers it does not produce itself.

Independent answers used here:

* the equations of motion written here,
  ``ms xs'' = -ks (xs - xu) - cs (xs' - xu')``,
  ``mu xu'' = ks (xs - xu) + cs (xs' - xu') + kt (y - xu)``,
  as a state matrix (for poles, modes and transfer functions) and integrated by DOP853
  (``rtol=1e-12``, ``atol=1e-14``, steps no longer than a sixteenth of the fastest period,
  split at the bump's end), with extremes refined by ``scipy.optimize.minimize_scalar``
  on the dense output;
* python-control's ``forced_response`` (piecewise-linear input: error ~ dt^2);
* hand-derived transfer functions and limits (rigid tyre, massless wheel: the SDOF);
* the energy balance of the exact solution.
"""

from __future__ import annotations

import functools
import json
import math

import control
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from suspension_ctrl.analysis.quarter_car import (
    lift_off_speed,
    normalised_response,
    quarter_car_spectrum,
    tyre_contact,
)
from suspension_ctrl.cli import main
from suspension_ctrl.engine import modal
from suspension_ctrl.engine.closed_form import normalised_peaks
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.roads.profiles import VersedSineBump

TWO_PI = 2.0 * math.pi
G = 9.80665
ODE = dict(method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)
STATES = ["xs", "xs_dot", "xu", "xu_dot"]
OUTPUTS = [
    "xs",
    "xs_dot",
    "xs_ddot",
    "xu",
    "xu_dot",
    "xu_ddot",
    "suspension_travel",
    "tyre_deflection",
    "tyre_force",
]

#: The thesis-like car: ms 300 kg, mu 30 kg, fn1 1.2 Hz, kt/ks 10, zeta 0.3.
THESIS = dict(
    zeta=0.3, mass_ratio=0.1, stiffness_ratio=10.0, bounce_frequency=1.2, sprung_mass=300.0
)
BUMP = VersedSineBump(height=0.06, length=0.45)


def si(car: QuarterCar) -> tuple[float, ...]:
    return (
        car.sprung_mass,
        car.unsprung_mass,
        car.suspension_stiffness,
        car.suspension_damping,
        car.tyre_stiffness,
    )


def state_matrix(ms, mu, ks, cs, kt) -> np.ndarray:
    """``A`` for the states ``(xs, xs', xu, xu')``, from the equations of motion."""
    return np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-ks / ms, -cs / ms, ks / ms, cs / ms],
            [0.0, 0.0, 0.0, 1.0],
            [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu],
        ]
    )


def normalised_parameters(zeta: float, mass_ratio: float, stiffness_ratio: float):
    """``(ms, mu, ks, cs, kt)`` with ``ms = 1`` and ``wn1**2 = ks kt/((ks + kt) ms) = 1``."""
    ks = (1.0 + stiffness_ratio) / stiffness_ratio
    return 1.0, mass_ratio, ks, 2.0 * zeta * math.sqrt(ks), stiffness_ratio * ks


# --------------------------------------------------------------------------------------
# Independent integration
# --------------------------------------------------------------------------------------
class Reference:
    """DOP853 solution of the equations of motion over ``y = h (1 - cos(w t))/2``.

    Any consistent units: SI (``t`` in s) or normalised (``ms = 1``, ``wn1 = 1``,
    ``h = 1``, ``w = r``). Outputs in the package's order (``OUTPUTS``), the tyre force
    as ``kt (y - xu)``.
    """

    def __init__(self, params, height: float, w: float, n_after: float = 8.0) -> None:
        self.ms, self.mu, self.ks, self.cs, self.kt = params
        self.h, self.w = height, w
        self.end = TWO_PI / w
        lam = np.linalg.eigvals(state_matrix(*params))
        slow, fast = np.abs(lam).min(), max(np.abs(lam).max(), w)
        step = TWO_PI / fast / 16.0
        self.on = solve_ivp(
            lambda t, s: self.rhs(t, s, True), (0.0, self.end), [0.0] * 4, max_step=step, **ODE
        )
        self.stop = self.end + n_after * TWO_PI / slow
        self.off = solve_ivp(
            lambda t, s: self.rhs(t, s, False),
            (self.end, self.stop),
            self.on.y[:, -1],
            max_step=step,
            **ODE,
        )
        assert self.on.success and self.off.success

    def road(self, t, on):
        if on:
            return 0.5 * self.h * (1.0 - np.cos(self.w * t)), 0.5 * self.h * self.w * np.sin(
                self.w * t
            )
        return 0.0 * t, 0.0 * t

    def accelerations(self, s, y):
        xs, vs, xu, vu = s
        f = self.ks * (xs - xu) + self.cs * (vs - vu)
        return -f / self.ms, (f + self.kt * (y - xu)) / self.mu

    def rhs(self, t, s, on):
        y, _ = self.road(t, on)
        a_s, a_u = self.accelerations(s, y)
        return [s[1], a_s, s[3], a_u]

    def outputs(self, t) -> np.ndarray:
        t = np.atleast_1d(np.asarray(t, float))
        out = np.zeros((9, t.size))
        for sol, mask, on in (
            (self.on, (t >= 0) & (t <= self.end), True),
            (self.off, t > self.end, False),
        ):
            if mask.any():
                s = sol.sol(t[mask])
                y, _ = self.road(t[mask], on)
                a_s, a_u = self.accelerations(s, y)
                xs, vs, xu, vu = s
                out[:, mask] = [xs, vs, a_s, xu, vu, a_u, xs - xu, xu - y, self.kt * (y - xu)]
        return out

    def extreme(self, j: int, sign: float, lo: float, hi: float, n: int = 4001) -> float:
        """Refined largest value of ``sign * q_j`` on ``[lo, hi]`` (returned with sign)."""
        t = np.linspace(lo, hi, n)
        v = sign * self.outputs(t)[j]
        best = float(v.max())
        padded = np.concatenate([[-np.inf], v, [-np.inf]])
        local = (padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:])
        for i in np.flatnonzero(local & (v >= best - 0.01 * abs(best))):
            a, b = t[max(i - 1, 0)], t[min(i + 1, n - 1)]
            res = minimize_scalar(
                lambda x: -sign * self.outputs([x])[j][0],
                bounds=(a, b),
                method="bounded",
                options={"xatol": 1e-14 * max(hi, 1.0)},
            )
            best = max(best, -float(res.fun))
        return sign * best

    def peak(self, j: int) -> float:
        """``max |q_j|`` over the bump and the free motion after it."""
        return max(
            abs(self.extreme(j, s, lo, hi))
            for s in (1.0, -1.0)
            for lo, hi in ((0.0, self.end), (self.end, self.stop))
        )

    def minimum(self, j: int) -> float:
        return min(self.extreme(j, -1.0, 0.0, self.end), self.extreme(j, -1.0, self.end, self.stop))


@functools.cache
def normalised_reference(
    r: float, zeta: float, mass_ratio: float = 0.1, stiffness_ratio: float = 10.0
) -> Reference:
    return Reference(normalised_parameters(zeta, mass_ratio, stiffness_ratio), 1.0, r)


# --------------------------------------------------------------------------------------
# Parameters
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("zeta", "mass_ratio", "stiffness_ratio", "fn", "ms"),
    [(0.3, 0.1, 10.0, 1.2, 300.0), (0.0, 0.02, 3.0, 0.7, 1.0), (1.7, 0.5, 150.0, 2.5, 40.0)],
)
def test_from_ratios_round_trip(zeta, mass_ratio, stiffness_ratio, fn, ms):
    car = QuarterCar.from_ratios(
        zeta=zeta,
        mass_ratio=mass_ratio,
        stiffness_ratio=stiffness_ratio,
        bounce_frequency=fn,
        sprung_mass=ms,
    )
    m_s, mu, ks, cs, kt = si(car)
    assert m_s == ms
    assert mu / m_s == pytest.approx(mass_ratio, rel=1e-14)
    assert kt / ks == pytest.approx(stiffness_ratio, rel=1e-14)
    assert cs / (2 * math.sqrt(m_s * ks)) == pytest.approx(zeta, rel=1e-14, abs=0.0)
    wn1 = math.sqrt(ks * kt / ((ks + kt) * m_s))
    assert wn1 / TWO_PI == pytest.approx(fn, rel=1e-14)
    # the estimates, eq. 3.19-3.22
    assert car.bounce_wn == pytest.approx(wn1, rel=1e-14)
    assert car.bounce_zeta == pytest.approx(zeta, rel=1e-14, abs=0.0)
    assert car.wheel_hop_wn == pytest.approx(math.sqrt((ks + kt) / mu), rel=1e-14)
    assert car.wheel_hop_zeta == pytest.approx(
        cs / (2 * math.sqrt(mu * (ks + kt))), rel=1e-14, abs=0.0
    )


@pytest.mark.parametrize(
    "bad",
    [
        dict(zeta=-0.1),
        dict(zeta=0.3, mass_ratio=0.0),
        dict(zeta=0.3, stiffness_ratio=-1.0),
        dict(zeta=0.3, bounce_frequency=float("nan")),
    ],
)
def test_from_ratios_rejects_bad_values(bad):
    with pytest.raises(ParameterError):
        QuarterCar.from_ratios(**bad)


# --------------------------------------------------------------------------------------
# State space, poles, transfer functions, modes
# --------------------------------------------------------------------------------------
def test_statespace_names_and_poles():
    car = QuarterCar.from_ratios(**THESIS)
    sys = car.statespace()
    assert isinstance(sys, control.StateSpace)
    assert list(sys.state_labels) == STATES
    assert list(sys.input_labels) == ["y"]
    assert list(sys.output_labels) == OUTPUTS
    want = np.sort_complex(np.linalg.eigvals(state_matrix(*si(car))))
    got = np.sort_complex(sys.poles())
    np.testing.assert_allclose(got, want, rtol=1e-12)


@pytest.mark.parametrize(
    "params",
    [
        THESIS,
        dict(zeta=0.0, mass_ratio=0.2, stiffness_ratio=4.0, bounce_frequency=0.8, sprung_mass=2.0),
    ],
)
def test_statespace_transfer_functions(params):
    car = QuarterCar.from_ratios(**params)
    ms, mu, ks, cs, kt = si(car)
    sys = car.statespace()
    for f in (0.13, 1.0, 1.2, 7.5, 11.0, 40.0):
        s = 1j * TWO_PI * f
        delta = (ms * s**2 + cs * s + ks) * (mu * s**2 + cs * s + ks + kt) - (cs * s + ks) ** 2
        xs = kt * (cs * s + ks) / delta
        xu = kt * (ms * s**2 + cs * s + ks) / delta
        want = [xs, s * xs, s**2 * xs, xu, s * xu, s**2 * xu, xs - xu, xu - 1.0, kt * (1.0 - xu)]
        got = sys(s, squeeze=False)[:, 0]
        for name, g, w in zip(OUTPUTS, got, want, strict=True):
            assert abs(g - w) <= 1e-10 * abs(w), (f, name, g, w)


def test_normalised_matrices_are_the_si_ones_rescaled():
    """Time in 1/wn1: A_n = A / wn1, and the transfer functions agree at s_n = s / wn1."""
    car = QuarterCar.from_ratios(**THESIS)
    a, b, c, d = car.matrices()
    an, bn, cn, dn = car.matrices(normalised=True)
    wn = car.bounce_wn
    kt = car.tyre_stiffness
    # output scales: displacement 1, velocity wn, acceleration wn^2, tyre force kt
    scale = np.array([1, wn, wn**2, 1, wn, wn**2, 1, 1, kt])
    for f in (0.5, 3.0, 20.0):
        s = 1j * TWO_PI * f
        h = c @ np.linalg.solve(s * np.eye(4) - a, b) + d
        sn = s / wn
        hn = cn @ np.linalg.solve(sn * np.eye(4) - an, bn) + dn
        np.testing.assert_allclose(hn[:, 0] * scale, h[:, 0], rtol=1e-11)


@pytest.mark.parametrize("zeta", [0.0, 0.05, 0.3, 0.6])
def test_modes_are_the_eigenvalues(zeta):
    car = QuarterCar.from_ratios(**{**THESIS, "zeta": zeta})
    lam = np.linalg.eigvals(state_matrix(*si(car)))
    upper = np.sort_complex(lam[lam.imag > 0])
    assert upper.size == 2  # both modes oscillatory here
    modes = car.modes()
    for name, l in (
        ("bounce", upper[np.argmin(np.abs(upper))]),
        ("wheel_hop", upper[np.argmax(np.abs(upper))]),
    ):
        md = modes[name]
        assert md["wn"] == pytest.approx(abs(l), rel=1e-12), name
        assert md["fn"] == pytest.approx(abs(l) / TWO_PI, rel=1e-12), name
        assert md["zeta"] == pytest.approx(-l.real / abs(l), rel=1e-10, abs=1e-14), name
        est_wn = car.bounce_wn if name == "bounce" else car.wheel_hop_wn
        assert md["wn_estimate"] == est_wn
        assert md["wn_error"] == pytest.approx(est_wn / abs(l) - 1, rel=1e-9, abs=1e-15)


def test_modes_keep_conjugate_pairs_together():
    """zeta = 1 (thesis ratios): eigenvalues -16.5, -2.87 +- 0.69i, -0.84 (times wn1).

    The oscillatory pair is one mode, with ``wn = |lambda|`` and ``zeta = -Re/|lambda|``,
    whatever the two real eigenvalues are paired into.
    """
    car = QuarterCar.from_ratios(zeta=1.0)
    lam = np.linalg.eigvals(state_matrix(*si(car)))
    pair = lam[lam.imag > 1e-9]
    assert pair.size == 1 and np.sum(np.abs(lam.imag) <= 1e-9) == 2
    l = pair[0]
    found = [
        md
        for md in car.modes().values()
        if md["wn"] == pytest.approx(abs(l), rel=1e-12)
        and md["zeta"] == pytest.approx(-l.real / abs(l), rel=1e-12)
    ]
    assert len(found) == 1, car.modes()


def test_mode_estimates_tend_to_exact():
    # Undamped, only mu/ms -> 0: both frequency estimates become exact (error ~ mu/ms).
    errs = []
    for mr in (0.3, 0.1, 0.03, 0.01, 0.003, 0.001):
        md = QuarterCar.from_ratios(zeta=0.0, mass_ratio=mr).modes()
        errs.append([abs(md[k]["wn_error"]) for k in ("bounce", "wheel_hop")])
    errs = np.array(errs)
    assert np.all(np.diff(errs, axis=0) < 0)
    assert np.all(errs[-1] < 1e-5)
    # Damped (zeta 0.2): the damping estimates neglect tyre compliance and the other
    # mass, so mu/ms -> 0 with kt/ks -> infinity: all four estimates become exact.
    errs = []
    for mr, kr in ((0.1, 10.0), (0.03, 30.0), (0.01, 100.0), (0.003, 300.0), (0.001, 1000.0)):
        md = QuarterCar.from_ratios(zeta=0.2, mass_ratio=mr, stiffness_ratio=kr).modes()
        errs.append(
            [abs(md[k][e]) for k in ("bounce", "wheel_hop") for e in ("wn_error", "zeta_error")]
        )
    errs = np.array(errs)
    assert np.all(np.diff(errs, axis=0) < 0), errs
    assert np.all(errs[-1] < 2e-3), errs
    # With mu/ms alone (kt/ks = 10) the wheel-hop damping estimate improves while the
    # hop stays oscillatory (measured: 5.4%, 2.2%, 1.1%, 0.77%); the frequency
    # estimates do not: with the damper they approach limits of about 0.6% (both).
    hop = [
        abs(QuarterCar.from_ratios(zeta=0.2, mass_ratio=mr).modes()["wheel_hop"]["zeta_error"])
        for mr in (0.3, 0.1, 0.03, 0.01)
    ]
    assert np.all(np.diff(hop) < 0), hop


# --------------------------------------------------------------------------------------
# Limit: rigid tyre, massless wheel -> the SDOF
# --------------------------------------------------------------------------------------
def test_limit_is_the_sdof():
    """mu/ms -> 0 and kt/ks -> infinity: xu -> y and wn1 -> sqrt(ks/ms), the SDOF.

    Sprung acceleration, sprung displacement and suspension travel tend to the SDOF's
    absolute acceleration, displacement and relative displacement (measured: the error
    is ~ ks/kt).
    """
    r = np.array([0.5, 1.0, 3.0])
    z = np.array([0.2, 0.5])
    names = ("acceleration", "displacement", "relative_displacement")
    sdof = normalised_peaks(r[:, None], z[None, :], names)
    errors = []
    for k in range(6):
        qc = quarter_car_spectrum(r, z, mass_ratio=0.1 / 2**k, stiffness_ratio=10.0 ** (k + 1))
        errors.append([np.abs(qc[f"peak_{q}"].values / sdof[q].peak - 1.0) for q in names])
    errors = np.array(errors)  # (step, quantity, r, zeta)
    assert np.all(np.diff(errors, axis=0) < 0), errors.max(axis=(2, 3))
    assert errors[-1].max() < 1e-5
    assert errors[0].min() > 1e-3  # the sequence starts far from the limit


# --------------------------------------------------------------------------------------
# Exact against python-control (SI)
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("speed", [2.0, 8.0])
def test_exact_against_forced_response(speed):
    car = QuarterCar.from_ratios(**THESIS)
    sys = car.statespace()
    wn = car.bounce_wn
    tp = BUMP.length / speed
    r = BUMP.frequency(speed) / wn
    a, b, c, d = car.matrices(normalised=True)
    m = modal.modal_response(a[None], b[None], c[None], d[None], np.array([r]))
    h = BUMP.height
    scale = h * np.array([1, wn, wn**2, 1, wn, wn**2, 1, 1, car.tyre_stiffness])
    errors, richardson, previous = [], [], None
    for n in (20, 40, 80, 160):
        dt = tp / n
        t = np.arange(0, n * math.ceil((tp + 1.5) / tp) + 1) * dt  # the bump's end a node
        y = BUMP.displacement(t, speed)[0]
        res = control.forced_response(sys, t, y)
        exact = modal.response(m, wn * t)[0] * scale[:, None]
        size = np.max(np.abs(exact), axis=1)
        errors.append(np.max(np.abs(res.outputs - exact), axis=1) / size)
        if previous is not None:
            # Richardson: the dt^2 terms cancel, so what is left is O(dt^4)
            extrapolated = (4.0 * res.outputs[:, ::2] - previous) / 3.0
            richardson.append(np.max(np.abs(extrapolated - exact[:, ::2]), axis=1) / size)
        previous = res.outputs
    errors, richardson = np.array(errors), np.array(richardson)
    ratios = errors[:-1] / errors[1:]
    assert np.all((ratios > 3.0) & (ratios < 5.0)), ratios
    assert np.all(richardson[:-1] / richardson[1:] > 10.0), richardson
    assert richardson[-1].max() < 1e-5, richardson[-1]


# --------------------------------------------------------------------------------------
# Energy balance of the exact solution
# --------------------------------------------------------------------------------------
def gauss(lo: float, hi: float, panels: int, order: int = 12) -> tuple[np.ndarray, np.ndarray]:
    x, w = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(lo, hi, panels + 1)
    half = 0.5 * np.diff(edges)
    nodes = (edges[:-1, None] + half[:, None] * (x[None, :] + 1.0)).ravel()
    weights = (half[:, None] * w[None, :]).ravel()
    return nodes, weights


@pytest.mark.parametrize(
    ("r", "zeta"), [(0.4, 0.2), (1.0, 0.05), (3.0, 0.6), (12.0, 0.2), (60.0, 1.2)]
)
def test_energy_balance(r, zeta):
    """Work by the road on the tyre = energy stored + energy dissipated in the damper."""
    ms, mu, ks, cs, kt = normalised_parameters(zeta, 0.1, 10.0)
    car = QuarterCar.from_ratios(zeta=zeta)
    a, b, c, d = car.matrices(normalised=True)
    m = modal.modal_response(a[None], b[None], c[None], d[None], np.array([r]))
    end = TWO_PI / r
    fast = math.sqrt((ks + kt) / mu)
    later = end + 7.0

    def histories(theta):
        q = modal.response(m, theta)[0]
        return q[1], q[4], q[6], q[8]  # xs', xu', xs - xu, y - xu (tyre force / kt)

    def stored(theta):
        vs, vu, travel, tyre = histories(np.array([theta]))
        return float(
            0.5 * ms * vs[0] ** 2
            + 0.5 * mu * vu[0] ** 2
            + 0.5 * ks * travel[0] ** 2
            + 0.5 * kt * tyre[0] ** 2
        )

    panels_on = int(end * max(fast, r) / TWO_PI) + 8
    t_on, w_on = gauss(0.0, end, panels_on)
    vs, vu, _, tyre = histories(t_on)
    work = float(np.sum(w_on * kt * tyre * 0.5 * r * np.sin(r * t_on)))
    loss_on = float(np.sum(w_on * cs * (vs - vu) ** 2))
    t_off, w_off = gauss(end, later, int(7.0 * fast / TWO_PI) + 8)
    vs, vu, _, _ = histories(t_off)
    loss_off = float(np.sum(w_off * cs * (vs - vu) ** 2))
    assert work > 0
    assert abs(stored(end) + loss_on - work) <= 1e-8 * work
    assert abs(stored(later) + loss_on + loss_off - work) <= 1e-8 * work
    if zeta > 0:
        assert stored(later) < stored(end)  # the damper takes energy out after the bump


@pytest.mark.parametrize(("r", "zeta"), [(0.7, 0.3), (12.0, 0.2)])
def test_normalised_response_matches_integration(r, zeta):
    """``QuarterCar.normalised_response`` at ``tau = t/tp``, shape kept, vs the integration."""
    ref = normalised_reference(r, zeta)
    tau = np.linspace(-0.1, ref.stop * r / TWO_PI, 600).reshape(20, 30)
    got = normalised_response(QuarterCar.from_ratios(zeta=zeta), r, tau)
    want = ref.outputs(TWO_PI * tau.ravel() / r)
    want[8] /= ref.kt  # tyre force over kt hb
    assert list(got) == OUTPUTS
    for j, name in enumerate(OUTPUTS):
        assert got[name].shape == tau.shape
        err = np.max(np.abs(got[name].ravel() - want[j])) / np.max(np.abs(want[j]))
        assert err < 1e-9, (name, err)


# --------------------------------------------------------------------------------------
# The thesis claim: the wheel hop bounds the sprung acceleration at high r
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("zeta", [0.2, 0.4])
def test_sprung_acceleration_peaks_at_wheel_hop(zeta):
    r = np.geomspace(1.0, 100.0, 201)
    qc = quarter_car_spectrum(r, [zeta], mass_ratio=0.1, stiffness_ratio=10.0)
    acc = qc["peak_acceleration"].values[:, 0]
    sdof = normalised_peaks(r, zeta, ("acceleration",))["acceleration"].peak
    i = int(np.argmax(acc))
    car = QuarterCar.from_ratios(zeta=zeta)
    lam = np.linalg.eigvals(state_matrix(*si(car)))
    hop = np.abs(lam).max() / car.bounce_wn  # exact wheel-hop frequency over wn1
    assert 10.0 < hop < 11.0
    assert 11.0 <= r[i] <= 13.0, r[i]
    assert abs(r[i] / hop - 1) < 0.2
    # beyond it: the quarter car's falls (by more than a factor 2 by r = 100; on a grid
    # of 1/4 decade), the SDOF's keeps rising
    coarse = acc[i::10]
    assert np.all(np.diff(coarse) < 0), coarse
    assert acc[-1] < 0.5 * acc[i]
    assert np.all(np.diff(sdof[i:]) > 0)
    assert sdof[-1] > 3 * acc[-1]
    # spot checks of the spectrum against the independent integration
    for k in (0, i, 200):
        ref = normalised_reference(float(r[k]), zeta)
        assert acc[k] == pytest.approx(ref.peak(2), rel=1e-8), r[k]


# --------------------------------------------------------------------------------------
# Tyre contact and lift-off (SI)
# --------------------------------------------------------------------------------------
@functools.cache
def si_reference(speed: float) -> Reference:
    car = QuarterCar.from_ratios(**THESIS)
    return Reference(si(car), BUMP.height, BUMP.frequency(speed))


@pytest.mark.parametrize("speed", [1.0, 2.0, 3.0, 8.0, 20.0])
def test_tyre_contact_matches_integration(speed):
    car = QuarterCar.from_ratios(**THESIS)
    ds = tyre_contact(car, BUMP, [speed])
    static = (car.sprung_mass + car.unsprung_mass) * G
    assert ds.attrs["static_load"] == pytest.approx(static, rel=1e-15)
    ref = si_reference(speed)
    want = static + ref.minimum(8)
    got = float(ds["min_contact_force"].values[0])
    assert got == pytest.approx(want, rel=1e-7), (got, want)
    assert bool(ds["lift_off"].values[0]) == (want < 0)
    # the reported time is where the independent solution takes that least force
    t = float(ds["min_contact_force_time"].values[0])
    assert static + ref.outputs([t])[8][0] == pytest.approx(want, rel=1e-7, abs=1e-7 * static)


def test_lift_off_speed():
    car = QuarterCar.from_ratios(**THESIS)
    static = (car.sprung_mass + car.unsprung_mass) * G
    v = lift_off_speed(car, BUMP)
    assert 0.1 < v < 60.0
    ds = tyre_contact(car, BUMP, [v, 0.99 * v])
    f_at, f_below = ds["min_contact_force"].values
    assert abs(f_at) < 1e-6 * static
    assert f_below > 0 and not bool(ds["lift_off"].values[1])
    # independently: at v the least contact force vanishes, just below it stays positive,
    # above it the tyre leaves the road
    assert abs(static + Reference(si(car), BUMP.height, BUMP.frequency(v)).minimum(8)) < (
        1e-6 * static
    )
    for s in (0.5, 1.5, 2.5, 0.99 * v):
        assert static + Reference(si(car), BUMP.height, BUMP.frequency(s)).minimum(8) > 0, s
    assert static + Reference(si(car), BUMP.height, BUMP.frequency(1.01 * v)).minimum(8) < 0
    # and it is the lowest such speed: no lift-off anywhere below (dense scan)
    low = tyre_contact(car, BUMP, np.geomspace(0.1, 0.9999 * v, 3000))
    assert not low["lift_off"].values.any()


def test_no_lift_off_on_a_small_bump():
    car = QuarterCar.from_ratios(**THESIS)
    assert math.isnan(lift_off_speed(car, VersedSineBump(height=1e-4, length=0.45)))


# --------------------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------------------
def test_cli_quarter_car_spectrum(capsys):
    code = main(
        [
            "spectrum",
            "--model",
            "quarter-car",
            "--ratio",
            "1,12",
            "--zeta",
            "0.2",
            "--format",
            "json",
        ]
    )
    out = capsys.readouterr()
    assert code == 0 and out.err == ""
    rows = json.loads(out.out)
    assert [(row["ratio"], row["zeta"]) for row in rows] == [(1.0, 0.2), (12.0, 0.2)]
    outputs = {
        "peak_acceleration": 2,
        "peak_unsprung_acceleration": 5,
        "peak_relative_displacement": 6,
        "peak_displacement": 0,
    }
    for row in rows:
        assert {"model", "damper", "ratio", "zeta", "alpha", *outputs} <= set(row)
        assert row["model"] == "quarter-car" and row["damper"] == "linear"
        assert row["alpha"] is None
        ref = normalised_reference(row["ratio"], row["zeta"])
        for key, j in outputs.items():
            assert row[key] == pytest.approx(ref.peak(j), rel=1e-7), (row["ratio"], key)
        assert row["min_tyre_force"] == pytest.approx(ref.minimum(8) / ref.kt, rel=1e-7)


@pytest.mark.parametrize("value", ["0", "-0.1", "nan", "inf", "abc"])
def test_cli_bad_mass_ratio(capsys, value):
    code = main(
        [
            "spectrum",
            "--model",
            "quarter-car",
            "--ratio",
            "1",
            "--zeta",
            "0.2",
            f"--mass-ratio={value}",
            "--format",
            "json",
        ]
    )
    out = capsys.readouterr()
    assert code == 2
    assert out.out == ""
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("suspension-ctrl: error:")
    assert "mass-ratio" in lines[0]
