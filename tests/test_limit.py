"""Limiting performance (Sevin & Pilkey) of the SDOF shock isolator.

References are independent of the LP: closed forms (velocity step), analytic bounds
(``x(t) <= A t^2/2`` for a mass starting at rest; following the base exactly), an
explicit bang-bang design checked numerically, and linear dampers integrated with
``solve_ivp``.
"""

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from suspension_ctrl.analysis.limit import (
    BumpMotion,
    LimitResult,
    VelocityStep,
    limit_curve,
    limiting_acceleration,
    normalised_limit,
    plot_limit_curve,
)
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.roads.profiles import VersedSineBump

UNIT_BUMP = BumpMotion(height=1.0, duration=1.0)


def versed_sine(t, hb, tp):
    t = np.asarray(t, dtype=float)
    return np.where((t >= 0) & (t <= tp), 0.5 * hb * (1 - np.cos(2 * np.pi * t / tp)), 0.0)


def peak_base_acceleration(hb, tp):
    return 0.5 * hb * (2 * np.pi / tp) ** 2


def start_bound(hb, tp, d):
    """``max_t 2 (y(t) - D) / t^2``: a mass at rest at t = 0 with |x''| <= A has
    ``x <= A t^2/2``, so ``y - x <= D`` needs at least this ``A``; also the time."""
    res = minimize_scalar(lambda t: -2 * (versed_sine(t, hb, tp) - d) / t**2,
                          bounds=(1e-9 * tp, 0.5 * tp), method="bounded",
                          options={"xatol": 1e-13 * tp})
    grid = np.linspace(1e-6, 0.5, 200001) * tp
    sampled = np.max(2 * (versed_sine(grid, hb, tp) - d) / grid**2)
    return max(-res.fun, sampled), res.x


def dense_history(res, base_displacement, base_velocity, k=40):
    """Re-integrate the piecewise-constant acceleration exactly; z sampled k per interval."""
    t, a = res.time, res.acceleration
    h = np.diff(t)
    vel = np.concatenate([[0.0], np.cumsum(h * a)])
    x = np.concatenate([[0.0], np.cumsum(h * vel[:-1] + 0.5 * h**2 * a)])
    s = np.linspace(0.0, 1.0, k)[None, :] * h[:, None]
    xs = x[:-1, None] + vel[:-1, None] * s + 0.5 * a[:, None] * s**2
    z = xs - base_displacement(t[:-1, None] + s)
    return x, z, vel[-1] - base_velocity(t[-1])


# ----------------------------------------------------------------------- velocity step
@pytest.mark.parametrize("v0, d", [(2.0, 0.1), (0.5, 0.02), (-3.0, 0.3)])
def test_velocity_step_matches_closed_form(v0, d):
    res = limiting_acceleration(VelocityStep(v0), d, tol=1e-4)
    exact = v0**2 / (2 * d)
    assert res.converged
    assert res.error_estimate <= 1e-4 * exact
    assert abs(res.min_peak_acceleration - exact) <= res.error_estimate * (1 + 1e-9) + 1e-12 * exact
    assert res.lower_bound <= exact * (1 + 1e-9)
    assert res.upper_bound >= exact * (1 - 1e-9)


def test_velocity_step_short_horizon():
    # stopping the relative velocity within T < 2 D/v0 needs at least v0/T, and the
    # constant acceleration v0/T does it using v0 T/2 <= D of rattle
    v0, d, horizon = 2.0, 0.1, 0.05
    res = limiting_acceleration(VelocityStep(v0), d, horizon=horizon)
    assert res.horizon == pytest.approx(horizon)
    assert res.min_peak_acceleration == pytest.approx(v0 / horizon, rel=1e-4)
    assert abs(res.min_peak_acceleration - v0 / horizon) <= res.error_estimate + 1e-9


# ----------------------------------------------------------------------- versed sine
def test_small_rattle_approaches_base_peak_from_below():
    hb, tp = 0.05, 0.1
    peak = peak_base_acceleration(hb, tp)
    values = []
    for d_over_h in (1e-2, 1e-3, 1e-4):
        d = d_over_h * hb
        res = limiting_acceleration(BumpMotion(hb, tp), d)
        floor, _ = start_bound(hb, tp, d)
        # following the base exactly (z = 0) achieves ``peak``; nothing beats ``floor``
        assert res.lower_bound <= peak
        assert res.upper_bound >= floor * (1 - 1e-9)
        assert res.min_peak_acceleration < peak
        values.append(res.min_peak_acceleration)
    assert values[0] < values[1] < values[2]
    assert values[2] > 0.985 * peak


def test_large_rattle_matches_bang_bang_design():
    # For D = 0.8 hb the start bound is achieved by accelerating at +A until the tangency
    # t_c and decelerating at -A until rest at 2 t_c; check that this design is feasible.
    hb, tp, d = 1.0, 1.0, 0.8
    a_min, t_c = start_bound(hb, tp, d)
    t = np.linspace(0, 3 * tp, 300001)
    s = t - t_c
    braking = 0.5 * a_min * t_c**2 + a_min * t_c * s - 0.5 * a_min * s**2
    x = np.where(t < t_c, 0.5 * a_min * t**2, np.where(t < 2 * t_c, braking, a_min * t_c**2))
    assert np.max(np.abs(x - versed_sine(t, hb, tp))) <= d * (1 + 1e-9)
    res = limiting_acceleration(BumpMotion(hb, tp), d, tol=3e-5)
    assert res.lower_bound <= a_min * (1 + 1e-7)
    assert res.upper_bound >= a_min * (1 - 1e-9)
    assert abs(res.min_peak_acceleration - a_min) <= res.error_estimate + 1e-7 * a_min
    assert res.error_estimate <= 3e-5 * a_min


def test_rattle_at_least_height_needs_no_force():
    # with D >= hb the mass may stay still: |z| = |y| <= hb
    for d in (1.0, 1.7):
        res = limiting_acceleration(UNIT_BUMP, d)
        assert res.min_peak_acceleration == 0.0
        assert res.error_estimate == 0.0
        assert normalised_limit(10.0, d) == 0.0


def test_history_is_feasible_everywhere():
    hb, tp, d = 0.05, 0.1, 0.3 * 0.05
    base = BumpMotion(hb, tp)
    res = limiting_acceleration(base, d, tol=1e-3)
    x, z, end_velocity = dense_history(
        res, lambda t: versed_sine(t, hb, tp),
        lambda t: 0.0 if t > tp else 0.5 * hb * 2 * np.pi / tp * np.sin(2 * np.pi * t / tp))
    assert np.max(np.abs(z)) <= d * (1 + 1e-6)
    assert abs(end_velocity) <= 1e-8 * hb / tp
    assert np.max(np.abs(res.acceleration)) == pytest.approx(res.upper_bound, rel=1e-9)
    assert np.allclose(res.displacement, x, rtol=0, atol=1e-12)
    assert np.allclose(res.relative_displacement, x - versed_sine(res.time, hb, tp), atol=1e-12)
    assert res.horizon > tp
    assert res.time[0] == 0.0 and res.time[-1] == pytest.approx(res.horizon)
    assert res.acceleration.shape == (res.n_intervals,)


def damper_peaks(ratio, zeta):
    """Peak |z| and |x''| of the linear SDOF (m = wn = hb = 1, tp = 2 pi / r)."""
    tp, w = 2 * np.pi / ratio, ratio

    def rhs(t, s, on):
        y = 0.5 * (1 - math.cos(w * t)) if on else 0.0
        yd = 0.5 * w * math.sin(w * t) if on else 0.0
        return [s[1], -2 * zeta * (s[1] - yd) - (s[0] - y)]

    opts = {"method": "DOP853", "rtol": 1e-10, "atol": 1e-12, "dense_output": True}
    bump = solve_ivp(rhs, (0, tp), [0.0, 0.0], args=(True,), **opts)
    free = solve_ivp(rhs, (tp, tp + 40.0), bump.y[:, -1], args=(False,), **opts)
    t1, t2 = np.linspace(0, tp, 20001), np.linspace(tp, tp + 40.0, 40001)
    x1, v1 = bump.sol(t1)
    x2, v2 = free.sol(t2)
    z = np.concatenate([x1 - 0.5 * (1 - np.cos(w * t1)), x2])
    zd = np.concatenate([v1 - 0.5 * w * np.sin(w * t1), v2])
    return np.max(np.abs(z)), np.max(np.abs(-2 * zeta * zd - z))


@pytest.mark.parametrize("ratio", [10.0, 1.0])
@pytest.mark.parametrize("zeta", [0.1, 0.3, 0.7])
def test_bound_is_below_linear_dampers(ratio, zeta):
    rattle, acceleration = damper_peaks(ratio, zeta)
    res = normalised_limit(ratio, rattle, tol=1e-3, full=True)
    assert res.upper_bound <= acceleration
    assert res.min_peak_acceleration <= acceleration


def test_bound_decreases_with_rattle():
    rattles = [0.05, 0.2, 0.4, 0.6, 0.8, 0.95]
    results = [limiting_acceleration(UNIT_BUMP, d, tol=1e-3) for d in rattles]
    for smaller, larger in zip(results[:-1], results[1:], strict=True):
        assert larger.upper_bound < smaller.lower_bound


def test_normalised_scaling_against_si():
    d, wn = 0.4, 2 * np.pi * 1.2
    bump = VersedSineBump(height=0.05, length=0.5)
    values = {}
    for ratio in (2.0, 10.0):
        speed = bump.speed_for_ratio(ratio, wn)
        si = limiting_acceleration(bump, d * bump.height, speed=speed, tol=1e-3)
        norm = normalised_limit(ratio, d, tol=1e-3, full=True)
        values[ratio] = normalised_limit(ratio, d, tol=1e-3)
        scale = wn**2 * bump.height
        assert norm.min_peak_acceleration == pytest.approx(values[ratio], rel=1e-12)
        assert abs(si.min_peak_acceleration / scale - values[ratio]) <= (
            si.error_estimate / scale + norm.error_estimate + 1e-9 * values[ratio]
        )
        # the normalised history: m = wn = hb = 1, tp = 2 pi / r
        assert norm.rattle == pytest.approx(d)
        assert norm.horizon > 2 * np.pi / ratio
        assert norm.units["acceleration"] == "wn^2 hb"
    assert values[10.0] / values[2.0] == pytest.approx((10.0 / 2.0) ** 2, rel=1e-9)
    # a_min = (hb/tp^2) f(D/hb): another height and duration, same D/hb
    other = limiting_acceleration(BumpMotion(0.2, 0.03), d * 0.2, tol=1e-3)
    unit = values[2.0] * (2 * np.pi / 2.0) ** 2
    assert abs(other.min_peak_acceleration * 0.03**2 / 0.2 - unit) <= (
        other.error_estimate * 0.03**2 / 0.2 + norm.error_estimate * (2 * np.pi / 10.0) ** 2)


def test_grid_error_estimate_is_honest():
    res = limiting_acceleration(UNIT_BUMP, 0.5, tol=1e-3)
    assert res.converged and res.error_estimate <= 1e-3 * res.min_peak_acceleration
    n, horizon, lower, upper = res.convergence[-1]
    assert (n, lower, upper) == (res.n_intervals, res.lower_bound, res.upper_bound)
    fine = limiting_acceleration(UNIT_BUMP, 0.5, n_intervals=2 * res.n_intervals)
    finer = limiting_acceleration(UNIT_BUMP, 0.5, n_intervals=4 * res.n_intervals)
    assert fine.n_intervals == 2 * res.n_intervals
    assert fine.horizon == pytest.approx(res.horizon)
    # |A(N) - A(2N)| and |A(N) - A(4N)| within the estimates: the brackets overlap
    for other in (fine, finer):
        assert abs(res.min_peak_acceleration - other.min_peak_acceleration) <= (
            res.error_estimate + other.error_estimate)
        assert max(res.lower_bound, other.lower_bound) <= min(res.upper_bound, other.upper_bound)
    # the bracket closes as h^2 (irregularly from one grid to the next: nodes move
    # relative to the instants where z touches +-D), so by well over 4 in two doublings
    assert fine.error_estimate < res.error_estimate
    assert finer.error_estimate < 0.25 * res.error_estimate


def test_limit_curve_dataset():
    rattles = [0.2, 0.5, 0.8]
    ds = limit_curve(10.0, rattles, tol=1e-3)
    assert ds["min_peak_acceleration"].dims == ("rattle",)
    assert np.allclose(ds["rattle"].values, rattles)
    for d, val in zip(rattles, ds["min_peak_acceleration"].values, strict=True):
        assert val == pytest.approx(normalised_limit(10.0, d, tol=1e-3), rel=1e-12)
    assert np.all(ds["lower_bound"] <= ds["upper_bound"])
    two = limit_curve([1.0, 10.0], rattles, tol=1e-3)
    assert two["min_peak_acceleration"].dims == ("ratio", "rattle")
    assert np.allclose(two["min_peak_acceleration"].sel(ratio=1.0) * 100,
                       two["min_peak_acceleration"].sel(ratio=10.0))
    assert len(two.to_dataframe()) == 6


def test_plots():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ax = plot_limit_curve(10.0, [0.2, 0.5, 0.8], tol=1e-3)
    assert "|z|/h_b" in ax.get_xlabel()
    assert r"\omega_n^2 h_b" in ax.get_ylabel()
    assert "achievable" in [t.get_text() for t in ax.texts]
    assert "achievable" in [t.get_text() for t in ax.get_legend().get_texts()]
    axes = limiting_acceleration(BumpMotion(0.05, 0.1), 0.015, tol=1e-3).plot()
    assert "[m/s^2]" in axes[0].get_ylabel()
    assert "[m]" in axes[1].get_ylabel() and "[s]" in axes[1].get_xlabel()
    plt.close("all")


def test_import_is_light():
    code = (
        "import sys, suspension_ctrl.analysis.limit; "
        "print(','.join(m for m in ('sympy', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_result_is_frozen():
    res = limiting_acceleration(VelocityStep(1.0), 0.1)
    assert isinstance(res, LimitResult)
    with pytest.raises(AttributeError):
        res.rattle = 1.0
    with pytest.raises(ValueError):
        res.acceleration[0] = 0.0


# ----------------------------------------------------------------------- bad input
@pytest.mark.parametrize("rattle", [0.0, -1.0, float("nan"), float("inf"), "abc", True, [0.1, 0.2]])
def test_bad_rattle(rattle):
    with pytest.raises(ParameterError, match="`rattle`"):
        limiting_acceleration(UNIT_BUMP, rattle)
    with pytest.raises(ParameterError, match="`rattle`"):
        normalised_limit(10.0, rattle)


def test_bad_rattle_message_names_value():
    with pytest.raises(ParameterError, match=r"`rattle`: must be > 0, got -1"):
        limiting_acceleration(VelocityStep(1.0), -1.0)


@pytest.mark.parametrize(
    "kwargs, name",
    [
        ({"tol": 0.0}, "tol"),
        ({"tol": 2.0}, "tol"),
        ({"tol": float("nan")}, "tol"),
        ({"horizon": -1.0}, "horizon"),
        ({"horizon": 0.5}, "horizon"),      # shorter than the bump
        ({"n_intervals": 2}, "n_intervals"),
        ({"n_intervals": 100.5}, "n_intervals"),
        ({"max_intervals": "many"}, "max_intervals"),
        ({"method": "simplex"}, "method"),
        ({"atol": -1.0}, "atol"),
        ({"speed": 3.0}, "speed"),          # only with a VersedSineBump
    ],
)
def test_bad_options(kwargs, name):
    with pytest.raises(ParameterError, match=f"`{name}`"):
        limiting_acceleration(UNIT_BUMP, 0.5, **kwargs)


def test_bad_bases():
    with pytest.raises(ParameterError, match="`base`"):
        limiting_acceleration("bump", 0.1)
    with pytest.raises(ParameterError, match="`speed`"):
        limiting_acceleration(VersedSineBump(0.05, 0.5), 0.01)
    with pytest.raises(ParameterError, match="`speed`"):
        limiting_acceleration(VersedSineBump(0.05, 0.5), 0.01, speed=-2.0)
    with pytest.raises(ParameterError, match="`height`"):
        BumpMotion(-1.0, 1.0)
    with pytest.raises(ParameterError, match="`duration`"):
        BumpMotion(1.0, float("inf"))
    with pytest.raises(ParameterError, match="`v0`"):
        VelocityStep(0.0)
    with pytest.raises(ParameterError, match="`v0`"):
        VelocityStep("fast")


@pytest.mark.parametrize("ratio", [0.0, -2.0, float("nan"), "x"])
def test_bad_ratio(ratio):
    with pytest.raises(ParameterError, match="`ratio`"):
        normalised_limit(ratio, 0.5)
    with pytest.raises(ParameterError, match="`ratio`"):
        limit_curve(ratio, [0.5])


def test_bad_curve_inputs():
    with pytest.raises(ParameterError, match="`rattles`"):
        limit_curve(10.0, [])
    with pytest.raises(ParameterError, match="`rattles`"):
        limit_curve(10.0, [0.5, -0.1])
    with pytest.raises(ParameterError, match="`rattles`"):
        plot_limit_curve(10.0, [0.5])
    with pytest.raises(ParameterError, match="`full`"):
        normalised_limit(10.0, 0.5, full="yes")


def test_cli_limit_json_matches_the_bang_bang_design(capsys):
    import json

    from suspension_ctrl.cli import main

    ratio, d = 10.0, 0.8
    assert main(["limit", "--ratio", str(ratio), "--rattle", str(d), "--format", "json"]) == 0
    row = json.loads(capsys.readouterr().out)
    assert set(row) == {"ratio", "rattle", "min_peak_acceleration"}
    assert (row["ratio"], row["rattle"]) == (ratio, d)
    # the bang-bang design in units hb = tp = 1, scaled to wn^2 hb: (r / 2 pi)^2
    a_min, _ = start_bound(1.0, 1.0, d)
    expected = a_min * (ratio / (2 * math.pi)) ** 2
    assert row["min_peak_acceleration"] == pytest.approx(expected, rel=2e-4)


@pytest.mark.parametrize("argv", [["limit", "--ratio", "0", "--rattle", "0.5"],
                                  ["limit", "--ratio", "10", "--rattle", "-1"],
                                  ["limit", "--ratio", "10"]])
def test_cli_limit_errors(capsys, argv):
    from suspension_ctrl.cli import main

    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("suspension-ctrl: error: ")
