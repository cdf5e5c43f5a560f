"""Tests of :mod:`suspension_ctrl.models.sdof` and :mod:`suspension_ctrl.engine.stepping`.

Independent answers: the SDOF's characteristic polynomial ``m s^2 + c s + k`` and its
transmissibility ``(c s + k) / (m s^2 + c s + k)`` written out here; the RK4 stability
limit ``|h lambda| <= 2 sqrt(2)`` on the imaginary axis; and the exact response, itself
checked against an independent integration in ``tests/test_exact.py``, for the
convergence orders of the time-stepping methods.
"""

from __future__ import annotations

import math

import control
import numpy as np
import pytest

from suspension_ctrl.engine.closed_form import normalised_peaks, normalised_response
from suspension_ctrl.engine.stepping import forced_response, rk4_thesis, solve_ivp_response
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.models.sdof import SDOF, sdof_statespace, sdof_transfer_function
from suspension_ctrl.roads.profiles import VersedSineBump

# (mass [kg], stiffness [N/m], damping [N s/m]): underdamped car-like, undamped,
# critically damped (c^2 = 4 k m) and overdamped.
SYSTEMS = [
    (300.0, 300.0 * (2 * math.pi * 1.2) ** 2, 2 * 0.3 * 300.0 * 2 * math.pi * 1.2),
    (2.0, 50.0, 0.0),
    (4.0, 100.0, 40.0),
    (1.5, 6.0, 30.0),
]
FREQUENCIES = [0.0, 0.1, 1.0, 3.7, 7.5, 40.0, 1e3]  # rad/s


def rel_err(a, b) -> float:
    return float(np.max(np.abs(np.asarray(a) - np.asarray(b))) / np.max(np.abs(b)))


# --------------------------------------------------------------------------------------
# State-space model
# --------------------------------------------------------------------------------------
def test_statespace_signal_names():
    sys = sdof_statespace(SDOF(wn=3.0, zeta=0.2, mass=10.0))
    assert sys.state_labels == ["x", "x_dot"]
    assert sys.input_labels == ["y", "y_dot"]
    assert sys.output_labels == [
        "x",
        "x_dot",
        "x_ddot",
        "z",
        "z_dot",
        "spring_force",
        "damper_force",
    ]
    assert isinstance(sys, control.StateSpace)
    assert sys.dt == 0  # continuous time


@pytest.mark.parametrize(("m", "k", "c"), SYSTEMS)
def test_statespace_poles_are_roots_of_characteristic_polynomial(m, k, c):
    sys = sdof_statespace(SDOF.from_physical(m, k, c))
    got = np.sort_complex(np.asarray(sys.poles(), complex))
    want = np.sort_complex(np.roots([m, c, k]).astype(complex))
    # A double (critical) root is only determined to ~sqrt(eps) by either computation.
    tol = 1e-7 if c**2 == 4 * k * m else 1e-12
    np.testing.assert_allclose(got, want, rtol=tol, atol=tol * math.sqrt(k / m))


@pytest.mark.parametrize(("m", "k", "c"), SYSTEMS)
def test_statespace_frequency_response(m, k, c):
    sys = sdof_statespace(SDOF.from_physical(m, k, c))
    tf = sdof_transfer_function(SDOF.from_physical(m, k, c))
    for w in FREQUENCIES:
        s = 1j * w
        if c == 0 and abs(w - math.sqrt(k / m)) < 1e-9:
            continue
        # Both inputs are the same road: y_dot = s y. Per unit y:
        X = (c * s + k) / (m * s**2 + c * s + k)  # transmissibility
        want = {
            "x": X,
            "x_dot": s * X,
            "x_ddot": s**2 * X,
            "z": X - 1.0,
            "z_dot": s * (X - 1.0),
            "spring_force": k * (1.0 - X),
            "damper_force": c * s * (1.0 - X),
        }
        g = np.asarray(sys(s))  # (outputs, inputs)
        assert g.shape == (7, 2)
        for i, name in enumerate(sys.output_labels):
            got = g[i, 0] + s * g[i, 1]
            assert got == pytest.approx(want[name], rel=1e-12, abs=1e-12 * max(1.0, k)), (w, name)
        assert complex(np.squeeze(tf(s))) == pytest.approx(X, rel=1e-12, abs=1e-15)


def test_statespace_to_transfer_function_coefficients():
    m, k, c = SYSTEMS[0]
    sys = sdof_statespace(SDOF.from_physical(m, k, c))

    def coefficients(g):
        num = np.atleast_1d(np.squeeze(g.num[0][0]))
        den = np.atleast_1d(np.squeeze(g.den[0][0]))
        num = np.concatenate([np.zeros(3 - num.size), num])  # as a quadratic
        return num / den[0], den / den[0]

    # y -> x with y_dot held at zero: k / (m s^2 + c s + k)
    num, den = coefficients(control.ss2tf(sys[0, 0]))
    np.testing.assert_allclose(den, [1.0, c / m, k / m], rtol=1e-12)
    np.testing.assert_allclose(num, [0.0, 0.0, k / m], rtol=1e-12, atol=1e-12 * k / m)
    # y_dot -> x: c / (m s^2 + c s + k)
    num, den = coefficients(control.ss2tf(sys[0, 1]))
    np.testing.assert_allclose(den, [1.0, c / m, k / m], rtol=1e-12)
    np.testing.assert_allclose(num, [0.0, 0.0, c / m], rtol=1e-12, atol=1e-12 * k / m)


# --------------------------------------------------------------------------------------
# control.forced_response against the exact solution, in physical units
# --------------------------------------------------------------------------------------
CAR = SDOF.from_modal(fn=1.2, zeta=0.3, mass=300.0)
BUMP = VersedSineBump(height=0.05, length=0.5)


def _forced_errors(speed: float, steps_per_bump: int) -> dict[str, float]:
    tp = BUMP.length / speed
    dt = tp / steps_per_bump  # tp falls on a sample
    n = int(math.ceil((tp + 3.0 * CAR.tn) / dt))
    t = np.arange(n + 1) * dt
    res = forced_response(CAR, BUMP, speed, t)
    out = dict(zip(res.output_labels, np.asarray(res.outputs), strict=True))
    # Exact, rescaled: r = w / wn with w = 2 pi / tp; x = hb x_n, x' = wn hb x_d_n,
    # x'' = wn^2 hb x_dd_n, t = tau tp.
    r = (2.0 * math.pi / tp) / CAR.wn
    ex = normalised_response(r, CAR.zeta, t / tp)
    hb, wn = BUMP.height, CAR.wn
    want = {
        "x": hb * ex["x"],
        "x_dot": wn * hb * ex["x_d"],
        "x_ddot": wn**2 * hb * ex["x_dd"],
        # both define z = x - y (the exact one through x = z + y)
        "z": hb * ex["z"],
        "z_dot": wn * hb * ex["z_d"],
    }
    return {name: rel_err(out[name], want[name]) for name in want}


@pytest.mark.parametrize("speed", [2.0, 10.0])
def test_forced_response_second_order_convergence(speed):
    coarse = _forced_errors(speed, 200)
    fine = _forced_errors(speed, 400)
    for name in coarse:
        assert fine[name] < 1e-4, name
        assert 3.0 < coarse[name] / fine[name] < 5.0, (name, coarse[name], fine[name])


def test_forced_response_rejects_bad_times():
    with pytest.raises(ParameterError, match="`t`"):
        forced_response(CAR, BUMP, 2.0, np.array([0.0, 0.2, 0.1]))
    with pytest.raises(ParameterError, match="`t`"):
        forced_response(CAR, BUMP, 2.0, np.array([0.0]))


# --------------------------------------------------------------------------------------
# rk4_thesis
# --------------------------------------------------------------------------------------
def _rk4_error(r: float, zeta: float, steps: int) -> float:
    s = rk4_thesis(r, zeta, steps)
    ex = normalised_response(r, zeta, s.tau)
    return max(rel_err(getattr(s, k), ex[k]) for k in ("x", "z", "x_d", "z_d", "x_dd"))


@pytest.mark.parametrize(("r", "zeta"), [(2.0, 0.3), (0.7, 0.0), (5.0, 1.5)])
def test_rk4_fourth_order(r, zeta):
    e1, e2 = _rk4_error(r, zeta, 40), _rk4_error(r, zeta, 80)
    assert 13.0 < e1 / e2 < 19.0, (e1, e2)


def test_rk4_converges_to_exact():
    assert _rk4_error(2.0, 0.3, 2000) < 1e-11


def test_rk4_thesis_step_misses_peak_acceleration():
    # With 10 samples per bump the samples straddle the true peak of x'' (r = 10).
    sampled = rk4_thesis(10.0, 0.3).sampled_peaks()["acceleration"]
    exact = float(normalised_peaks(10.0, 0.3, ("acceleration",))["acceleration"].peak)
    assert sampled < exact


def test_rk4_stability_limit():
    # Undamped, RK4 is stable on the imaginary axis for |h lambda| <= 2 sqrt(2); with
    # lambda = +-i and h = (2 pi / r) / 10 that is r >= 2 pi / (20 sqrt(2)) ~ 0.2221.
    r_limit = 2.0 * math.pi / (10.0 * 2.0 * math.sqrt(2.0))
    with pytest.raises(SimulationError, match="unstable"):
        rk4_thesis(r_limit * 0.99, 0.0)
    s = rk4_thesis(r_limit * 1.01, 0.0)
    assert np.all(np.isfinite(s.x_dd))


# --------------------------------------------------------------------------------------
# solve_ivp_response (the package's own DOP853 cross-check)
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize(("r", "zeta"), [(0.3, 0.0), (1.0, 0.0), (3.0, 0.7), (20.0, 2.0)])
def test_solve_ivp_response_matches_exact(r, zeta):
    tau = np.linspace(0.0, 1.0 + 3.0 * r, 701)
    s = solve_ivp_response(r, zeta, tau)
    ex = normalised_response(r, zeta, tau)
    for k in ("x", "z", "x_d", "z_d", "x_dd"):
        assert rel_err(getattr(s, k), ex[k]) < 1e-8, k
