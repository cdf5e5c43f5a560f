"""ISO 2631-1 comfort metrics: r.m.s., running r.m.s., MTVV, VDV, crest factor, labels.

Independent answers: the moments of a sine and of a Gaussian process (mean of sin^2 and
sin^4 over whole periods, 1/2 and 3/8; Gaussian kurtosis 3), sums written out here, the
Annex C band edges.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from suspension_ctrl.comfort import (
    comfort_label,
    comfort_metrics,
    rms,
    running_rms,
    total_value,
    vdv,
)
from suspension_ctrl.errors import ParameterError


def sine(a=1.3, f=2.0, dt=1 / 400, duration=20.0, phase=0.0):
    t = np.arange(round(duration / dt)) * dt
    return a * np.sin(2 * np.pi * f * t + phase)


def test_vdv_ratio_of_a_sine():
    a, dt, duration = 1.3, 1 / 400, 20.0
    x = sine(a, 2.0, dt, duration)
    m = comfort_metrics(x, dt)
    assert m.duration == pytest.approx(duration, rel=1e-15)
    assert m.a_w == pytest.approx(a / math.sqrt(2), rel=1e-12)
    assert m.vdv == pytest.approx((3 / 8 * a**4 * duration) ** 0.25, rel=1e-12)
    assert m.vdv_ratio == pytest.approx((3 / 8) ** 0.25 * math.sqrt(2), rel=1e-12)
    assert not m.vdv_exceeded


def test_vdv_ratio_of_a_long_gaussian_record():
    rng = np.random.default_rng(20240611)
    n, dt = 2_000_000, 1e-3
    x = 0.7 * rng.standard_normal(n)
    m = comfort_metrics(x, dt)
    # sample kurtosis of N Gaussian values: standard deviation sqrt(24 / N); the ratio
    # is its fourth root, (3 (1 + e))^(1/4) ~ 3^(1/4) (1 + e/4): 5 standard deviations
    tol = 5 * math.sqrt(24 / n) / 3 / 4
    assert m.vdv_ratio == pytest.approx(3**0.25, rel=tol)
    assert m.vdv == pytest.approx((np.sum(x**4) * dt) ** 0.25, rel=1e-12)


def test_running_rms_of_a_sine_tends_to_a_over_root_two():
    a, dt = 2.0, 1 / 1000
    # whole periods in the 1 s window: every window is exact
    r = running_rms(sine(a, 4.0, dt, 10.0), dt)
    assert r.size == 10_000 - 1000 + 1
    np.testing.assert_allclose(r, a / math.sqrt(2), rtol=1e-12)
    # otherwise the mean square ripples by at most A^2 / (2 w tau): shrinking with f
    devs = []
    for f in (1.37, 4.37, 13.7):
        r = running_rms(sine(a, f, dt, 10.0), dt)
        dev = np.max(np.abs(r / (a / math.sqrt(2)) - 1))
        assert dev <= 1 / (2 * math.pi * f) + 1e-3
        devs.append(dev)
    assert devs[0] > devs[1] > devs[2]
    assert devs[2] < 0.015


def test_running_rms_is_the_windowed_mean_square_and_mtvv_its_maximum():
    dt = 0.01
    x = np.zeros(1000)
    x[400:450] = 3.0  # a 0.5 s burst
    r = running_rms(x, dt)
    # the windows of 100 samples that hold the whole burst: sqrt(50 * 9 / 100)
    assert np.max(r) == pytest.approx(math.sqrt(4.5), rel=1e-12)
    assert r[0] == 0.0 and r[-1] == 0.0
    m = comfort_metrics(x, dt)
    assert m.mtvv == pytest.approx(math.sqrt(4.5), rel=1e-12)
    assert m.a_w == pytest.approx(math.sqrt(50 * 9 / 1000), rel=1e-12)
    assert m.mtvv_ratio == pytest.approx(math.sqrt(4.5) / math.sqrt(0.45), rel=1e-12)
    assert m.mtvv_exceeded  # 3.16 > 1.5
    assert m.vdv == pytest.approx((50 * 81 * dt) ** 0.25, rel=1e-12)
    assert m.vdv_exceeded  # VDV / (a_w T^1/4) = 2.82 > 1.75


def test_crest_factor_of_a_sine_and_of_a_spike():
    m = comfort_metrics(sine(1.3, 1.0, 1 / 400, 10.0), 1 / 400)  # samples on the peaks
    assert m.peak == pytest.approx(1.3, rel=1e-15)
    assert m.crest_factor == pytest.approx(math.sqrt(2), rel=1e-12)
    assert not (m.crest_exceeded or m.mtvv_exceeded or m.vdv_exceeded)
    assert not m.additional_methods
    x = 0.01 * sine(1.0, 1.0, 1 / 400, 10.0)
    x[2000] = 1.0
    m = comfort_metrics(x, 1 / 400)
    assert m.crest_factor == pytest.approx(1.0 / math.sqrt(np.mean(x * x)), rel=1e-12)
    assert m.crest_exceeded and m.additional_methods


def test_to_dict_is_si_floats_and_flags():
    d = comfort_metrics(sine(), 1 / 400).to_dict()
    assert list(d) == ["a_w", "vdv", "mtvv", "peak", "crest_factor", "duration", "tau",
                       "mtvv_ratio", "vdv_ratio", "crest_exceeded", "mtvv_exceeded",
                       "vdv_exceeded", "comfort"]
    assert all(type(d[k]) is float for k in list(d)[:9])
    assert all(type(d[k]) is bool for k in ("crest_exceeded", "mtvv_exceeded",
                                            "vdv_exceeded"))
    assert d["comfort"] == "fairly uncomfortable / uncomfortable"  # a_w = 1.3 / sqrt(2)
    assert d["tau"] == 1.0


@pytest.mark.parametrize("a_w, label", [
    (0.0, "not uncomfortable"),
    (0.3149, "not uncomfortable"),
    (0.315, "a little uncomfortable"),
    (0.4999, "a little uncomfortable"),
    (0.5, "a little uncomfortable / fairly uncomfortable"),
    (0.6299, "a little uncomfortable / fairly uncomfortable"),
    (0.63, "fairly uncomfortable"),
    (0.8, "fairly uncomfortable / uncomfortable"),
    (1.0, "uncomfortable"),
    (1.25, "uncomfortable / very uncomfortable"),
    (1.6, "very uncomfortable"),
    (1.9999, "very uncomfortable"),
    (2.0, "very uncomfortable / extremely uncomfortable"),
    (2.5, "extremely uncomfortable"),
    (40.0, "extremely uncomfortable"),
])
def test_comfort_labels_at_and_across_the_band_edges(a_w, label):
    assert comfort_label(a_w) == label


def test_total_value_with_the_k_factors():
    assert total_value(0.3, 0.4, 1.2) == pytest.approx(math.sqrt(0.09 + 0.16 + 1.44))
    assert total_value(0.3, 0.4, 1.2, kx=1.4, ky=1.4, kz=1.0) == pytest.approx(
        math.sqrt(1.96 * 0.09 + 1.96 * 0.16 + 1.44))
    assert total_value(0.0, 0.5, 0.0, ky=2.0) == pytest.approx(1.0)
    with pytest.raises(ParameterError, match="kx"):
        total_value(0.1, 0.1, 0.1, kx=-1.0)


def test_bad_records_are_refused():
    with pytest.raises(ParameterError, match="NaN or infinite"):
        comfort_metrics(np.array([0.0, np.nan, 1.0] * 200), 0.01)
    with pytest.raises(ParameterError, match="tau = 1 s needs at least 100 samples"):
        comfort_metrics(np.ones(99), 0.01)
    with pytest.raises(ParameterError, match="a_w"):
        comfort_label(-0.1)
    assert rms([3.0, -3.0]) == 3.0
    assert vdv([2.0, 2.0], 0.25) == pytest.approx(2.0 * 0.5**0.25)
