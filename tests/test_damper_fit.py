"""Fitting a piece-wise linear force-velocity curve to damper rig data.

Every expected value is a parameter of the model that generated the data (or, for the
linear one-region case, the closed-form least-squares standard error), never a number
computed by the code under test.
"""

import json
import subprocess
import sys

import numpy as np
import pytest

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.hybrid.dampers import JounceRebound, PiecewiseLinearDamper
from suspension_ctrl.measurements.damper_fit import DamperFit, fit_piecewise_linear

THESIS = PiecewiseLinearDamper.thesis_fitted()
THESIS_B = np.array([-0.12, 0.0, 0.17])
THESIS_C = np.array([400.0, 1900.0, 5100.0, 1500.0])
NOISE = 20.0  # N


def rig_velocity(fs=1000.0, duration=1.0):
    """Harmonic rig runs X w cos(w t) (X [m], f [Hz]); peaks 0.06..0.80 m/s.

    Samples below -0.6 m/s are dropped, so the data span -0.6..0.8 m/s.
    """
    runs = [(0.010, 1.0), (0.010, 3.0), (0.020, 2.5), (0.025, 4.0), (0.040, 3.2)]
    t = np.arange(0.0, duration, 1.0 / fs)
    vel = np.concatenate([x * 2 * np.pi * f * np.cos(2 * np.pi * f * t) for x, f in runs])
    return vel[vel >= -0.6]


def thesis_force(vel):
    return THESIS.characteristic()["after"].force(vel)


def bilinear_force(vel):
    return JounceRebound(rebound=2400.0, alpha=800.0 / 2400.0).characteristic()["after"].force(
        vel
    )


def noisy(force, seed):
    return force + np.random.default_rng(seed).normal(0.0, NOISE, force.shape)


@pytest.fixture(scope="module")
def vel():
    return rig_velocity()


@pytest.fixture(scope="module")
def noiseless_fit(vel):
    return fit_piecewise_linear(vel, thesis_force(vel))


# --------------------------------------------------------------------------- noiseless
def test_rig_velocity_spans_the_thesis_regions(vel):
    assert -0.61 < vel.min() < -0.55 and 0.78 < vel.max() < 0.81
    for lo, hi in [(-0.6, -0.12), (-0.12, 0.0), (0.0, 0.17), (0.17, 0.8)]:
        assert np.count_nonzero((vel > lo) & (vel < hi)) > 200


def test_noiseless_thesis_damper_is_recovered(noiseless_fit):
    fit = noiseless_fit
    assert isinstance(fit, DamperFit)
    assert fit.regions_per_side == 2
    np.testing.assert_allclose(fit.breakpoints, THESIS_B, rtol=0, atol=1e-6)
    assert fit.breakpoints[1] == 0.0 and fit.breakpoint_stderr[1] == 0.0
    np.testing.assert_allclose(fit.coefficients, THESIS_C, rtol=1e-6)
    assert fit.rms_residual < 1e-6
    assert fit.r_squared > 1 - 1e-12
    assert fit.criterion == {}


def test_noiseless_in_rig_units(noiseless_fit):
    rig = noiseless_fit.in_rig_units()
    np.testing.assert_allclose(rig["breakpoints"], [-120.0, 0.0, 170.0], rtol=0, atol=1e-6)
    np.testing.assert_allclose(rig["coefficients"], [0.4, 1.9, 5.1, 1.5], rtol=0, atol=1e-6)
    assert rig["units"] == {"velocity": "mm/s", "coefficient": "N s/mm"}
    assert rig["regions_per_side"] == 2 and rig["n_samples"] == noiseless_fit.n_samples
    for key in ("breakpoints", "coefficients", "breakpoint_stderr", "coefficient_stderr"):
        assert len(rig[key]) == (3 if "breakpoint" in key else 4)
        assert all(type(x) is float for x in rig[key])
    assert type(rig["rms_residual"]) is float and type(rig["r_squared"]) is float
    json.dumps(rig)


def test_one_region_per_side_bilinear(vel):
    fit = fit_piecewise_linear(vel, bilinear_force(vel), regions_per_side=1)
    assert fit.breakpoints == (0.0,)
    np.testing.assert_allclose(fit.coefficients, [800.0, 2400.0], rtol=1e-9)
    assert fit.rms_residual < 1e-9


def test_three_regions_per_side(vel):
    b = [-0.30, -0.10, 0.0, 0.08, 0.25]
    c = [300.0, 1200.0, 2200.0, 4500.0, 2500.0, 1000.0]
    force = PiecewiseLinearDamper(b, c).characteristic()["after"].force(vel)
    fit = fit_piecewise_linear(vel, force, regions_per_side=3)
    np.testing.assert_allclose(fit.breakpoints, b, rtol=0, atol=1e-6)
    np.testing.assert_allclose(fit.coefficients, c, rtol=1e-6)
    assert fit.rms_residual < 1e-6


# --------------------------------------------------------------------------- noise
def test_noisy_estimates_within_standard_errors_and_tolerances(vel):
    fit = fit_piecewise_linear(vel, noisy(thesis_force(vel), seed=0))
    b, c = np.array(fit.breakpoints), np.array(fit.coefficients)
    b_se, c_se = np.array(fit.breakpoint_stderr), np.array(fit.coefficient_stderr)
    free = [0, 2]
    assert np.all(b_se[free] > 0) and np.all(c_se > 0)
    assert np.all(np.abs(b[free] - THESIS_B[free]) < 4 * b_se[free])
    assert np.all(np.abs(c - THESIS_C) < 4 * c_se)
    assert np.all(np.abs(b - THESIS_B) < 0.010)  # 10 mm/s
    assert np.all(np.abs(c / THESIS_C - 1) < 0.05)
    assert 0.9 * NOISE < fit.rms_residual < 1.1 * NOISE
    assert 0.9 * NOISE < fit.residual_std < 1.1 * NOISE
    assert fit.residual_std > fit.rms_residual
    assert 0.99 < fit.r_squared < 1.0


def test_standard_errors_match_monte_carlo_spread():
    vel = rig_velocity(fs=600.0)
    clean = thesis_force(vel)
    est, se = [], []
    for seed in range(20):
        fit = fit_piecewise_linear(vel, noisy(clean, seed=100 + seed))
        est.append([fit.breakpoints[0], fit.breakpoints[2], *fit.coefficients])
        se.append([fit.breakpoint_stderr[0], fit.breakpoint_stderr[2], *fit.coefficient_stderr])
    ratio = np.std(est, axis=0, ddof=1) / np.mean(se, axis=0)
    assert np.all((ratio > 0.5) & (ratio < 2.0)), ratio


def test_one_region_matches_closed_form_linear_least_squares(vel):
    force = noisy(bilinear_force(vel), seed=3)
    fit = fit_piecewise_linear(vel, force, regions_per_side=1)
    neg, pos = vel < 0, vel > 0
    slopes = [np.sum(vel[m] * force[m]) / np.sum(vel[m] ** 2) for m in (neg, pos)]
    rss = sum(np.sum((force[m] - c * vel[m]) ** 2)
              for m, c in zip((neg, pos), slopes, strict=True))
    sigma = np.sqrt(rss / (vel.size - 2))
    np.testing.assert_allclose(fit.coefficients, slopes, rtol=1e-12)
    np.testing.assert_allclose(fit.residual_std, sigma, rtol=1e-9)
    np.testing.assert_allclose(fit.rms_residual, np.sqrt(rss / vel.size), rtol=1e-9)
    np.testing.assert_allclose(
        fit.coefficient_stderr, [sigma / np.sqrt(np.sum(vel[m] ** 2)) for m in (neg, pos)],
        rtol=1e-9,
    )
    assert fit.breakpoint_stderr == (0.0,)


def test_zero_weights_drop_outliers(vel):
    force = thesis_force(vel)
    weights = np.ones_like(vel)
    bad = np.arange(0, vel.size, 97)
    force[bad] += 5000.0
    weights[bad] = 0.0
    fit = fit_piecewise_linear(vel, force, weights=weights)
    np.testing.assert_allclose(fit.breakpoints, THESIS_B, rtol=0, atol=1e-6)
    np.testing.assert_allclose(fit.coefficients, THESIS_C, rtol=1e-6)
    assert fit.n_samples == vel.size - bad.size


def test_weights_scale_does_not_matter(vel):
    force = noisy(thesis_force(vel), seed=5)
    plain = fit_piecewise_linear(vel, force)
    scaled = fit_piecewise_linear(vel, force, weights=np.full(vel.size, 7.0))
    np.testing.assert_allclose(scaled.coefficients, plain.coefficients, rtol=1e-9)
    np.testing.assert_allclose(scaled.breakpoints, plain.breakpoints, rtol=0, atol=1e-9)
    np.testing.assert_allclose(scaled.coefficient_stderr, plain.coefficient_stderr, rtol=1e-6)


# --------------------------------------------------------------------------- selection
def test_auto_picks_two_regions_for_the_thesis_damper(vel):
    fit = fit_piecewise_linear(vel, noisy(thesis_force(vel), seed=1), "auto")
    assert fit.regions_per_side == 2
    assert sorted(fit.criterion) == [1, 2, 3, 4]
    assert min(fit.criterion, key=fit.criterion.get) == 2
    assert np.all(np.abs(np.array(fit.breakpoints) - THESIS_B) < 0.010)


def test_auto_picks_one_region_for_bilinear_data(vel):
    fit = fit_piecewise_linear(vel, noisy(bilinear_force(vel), seed=2), "auto",
                               max_regions_per_side=3)
    assert fit.regions_per_side == 1
    assert sorted(fit.criterion) == [1, 2, 3]
    np.testing.assert_allclose(fit.coefficients, [800.0, 2400.0], rtol=0.02)


# --------------------------------------------------------------------------- interfaces
def test_damper_property_matches_force(vel):
    fit = fit_piecewise_linear(vel, noisy(thesis_force(vel), seed=4))
    damper = fit.damper
    assert isinstance(damper, PiecewiseLinearDamper)
    assert damper.breakpoints == fit.breakpoints and damper.coefficients == fit.coefficients
    grid = np.union1d(np.linspace(-0.7, 0.9, 1601), fit.breakpoints)
    np.testing.assert_allclose(damper.characteristic()["after"].force(grid), fit.force(grid),
                               rtol=1e-12, atol=1e-9)
    assert fit.force(0.0) == 0.0 and isinstance(fit.force(0.1), float)


def test_plot_labels_and_breakpoints(vel, noiseless_fit):
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ax = noiseless_fit.plot(vel, thesis_force(vel))
    try:
        assert ax.get_xlabel() == "relative velocity [mm/s]"
        assert ax.get_ylabel() == "force [N]"
        marks = [line for line in ax.get_lines() if line.get_label() == "breakpoints"]
        np.testing.assert_allclose(marks[0].get_xdata(), [-120.0, 0.0, 170.0], atol=1e-6)
    finally:
        plt.close(ax.figure)


def test_import_does_not_load_matplotlib_or_sympy():
    code = (
        "import sys, suspension_ctrl.measurements.damper_fit; "
        "print(','.join(m for m in ('sympy', 'matplotlib') if m in sys.modules))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


# --------------------------------------------------------------------------- bad input
V = np.linspace(-0.5, 0.5, 101)
F = 1000.0 * V


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"velocity": V, "force": F[:-1]}, "`force`"),
        ({"velocity": np.r_[V[:-1], np.nan], "force": F}, "`velocity`: must be finite, got nan"),
        ({"velocity": V, "force": np.r_[F[:-1], np.inf]}, "`force`: must be finite, got inf"),
        ({"velocity": V[:56], "force": F[:56]}, "`velocity`"),  # 5 samples with v > 0
        ({"velocity": V[V > 0], "force": F[V > 0]}, "`velocity`: no samples on the jounce"),
        ({"velocity": V[V < 0], "force": F[V < 0]}, "`velocity`: no samples on the rebound"),
        ({"velocity": V, "force": F, "regions_per_side": 0}, "`regions_per_side`"),
        ({"velocity": V, "force": F, "regions_per_side": 2.0}, "`regions_per_side`"),
        ({"velocity": V, "force": F, "regions_per_side": "two"}, "`regions_per_side`"),
        ({"velocity": V, "force": F, "regions_per_side": True}, "`regions_per_side`"),
        ({"velocity": V, "force": F, "regions_per_side": "auto", "max_regions_per_side": 0},
         "`max_regions_per_side`"),
        ({"velocity": V, "force": F, "weights": -np.ones_like(V)}, "`weights`"),
        ({"velocity": V, "force": F, "weights": np.ones(3)}, "`weights`"),
        ({"velocity": V, "force": F, "weights": np.zeros_like(V)}, "`weights`"),
    ],
)
def test_bad_input_names_the_parameter(kwargs, name):
    with pytest.raises(ParameterError, match=name.replace("(", r"\(")):
        fit_piecewise_linear(**kwargs)


def test_too_few_samples_for_many_regions():
    with pytest.raises(ParameterError, match="`velocity`: 50 samples on the jounce"):
        fit_piecewise_linear(V, F, regions_per_side=11)


def test_auto_skips_counts_the_data_cannot_support():
    fit = fit_piecewise_linear(V, F, "auto", max_regions_per_side=20)
    assert sorted(fit.criterion) == list(range(1, 11))
    assert fit.regions_per_side == 1


def test_auto_does_not_choose_a_fit_with_a_negative_slope():
    # heavy hysteresis (a soft series spring) lets a three-region fit place a tiny
    # region with a negative slope next to zero; "auto" must not return it
    from suspension_ctrl.hybrid import PiecewiseLinearDamper
    from suspension_ctrl.measurements.rig import SeriesStiffness, fit_records, harmonic_test

    damper = PiecewiseLinearDamper.thesis_fitted()
    recs = [harmonic_test(damper, 0.03, f, hysteresis=SeriesStiffness(5e5))
            for f in (0.5, 1.0, 2.0, 4.0)]
    fit = fit_records(recs)
    assert min(fit.coefficients) >= 0
    assert fit.damper.coefficients == fit.coefficients
