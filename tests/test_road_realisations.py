"""Seeded ISO 8608 road realisations and the roughness estimate of a measured profile.

References, none from the code under test: the power law ``Gd(n) = Gd0 (n / n0)^-w``
written out here; its integral in closed form, ``Gd0 n0^w [n^(1-w) / (1-w)]``, with the
midpoint rule's error bound; the periodogram of the samples by ``numpy.fft.rfft``
(``2 |X_k|^2 dx / N`` one-sided); Parseval for a sine of known amplitude; the half car's
state space solved by ``scipy.signal.lsim`` with the rear input delayed by hand.
"""

import json
import math
import re

import numpy as np
import pytest
from scipy import signal

from suspension_ctrl.engine.response import road_response
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.half_car import Axle, HalfCar
from suspension_ctrl.roads import RoughnessEstimate, estimate_roughness, road_realisation
from suspension_ctrl.roads.profiles import SampledProfile

N0 = 0.1
#: ISO 8608 class means Gd(n0) [m^3] (published values)
CLASS = {"A": 16e-6, "B": 64e-6, "C": 256e-6, "D": 1024e-6, "E": 4096e-6,
         "F": 16384e-6, "G": 65536e-6, "H": 262144e-6}


def power_law(n, gd0, w):
    return gd0 * (np.asarray(n) / N0) ** (-w)


def power_law_integral(lo, hi, gd0, w):
    """``int_lo^hi Gd0 (n / n0)^-w dn`` for ``w != 1``."""
    return gd0 * N0**w * (hi ** (1 - w) - lo ** (1 - w)) / (1 - w)


def periodogram(heights, dx):
    """One-sided periodogram of one period of samples: ``2 |X_k|^2 dx / N`` [m^3]."""
    count = heights.size
    return np.fft.rfftfreq(count, dx), 2.0 * np.abs(np.fft.rfft(heights)) ** 2 * dx / count


# -- realisations --------------------------------------------------------------------------

def test_realisation_is_seeded_periodic_and_sampled_as_asked():
    first = road_realisation(CLASS["C"], 100.02, spacing=0.05, seed=7)
    again = road_realisation(CLASS["C"], 100.02, spacing=0.05, seed=7)
    other = road_realisation(CLASS["C"], 100.02, spacing=0.05, seed=8)
    from_rng = road_realisation(CLASS["C"], 100.02, spacing=0.05,
                                seed=np.random.default_rng(7))
    assert isinstance(first, SampledProfile)
    # 100.02 m is 2000.4 spacings: rounded to 2000, so 2001 samples over 100 m
    assert first.distance.size == 2001
    assert first.length == pytest.approx(100.0, rel=1e-14)
    np.testing.assert_allclose(np.diff(first.distance), 0.05, rtol=1e-9)
    h = first.height_samples
    assert h[0] == 0.0 and h[-1] == 0.0
    np.testing.assert_array_equal(h, again.height_samples)
    np.testing.assert_array_equal(h, from_rng.height_samples)
    assert np.max(np.abs(h - other.height_samples)) > 0.1 * np.max(np.abs(h))
    # unseeded realisations differ
    a, b = road_realisation(1e-4, 50.0), road_realisation(1e-4, 50.0)
    assert not np.array_equal(a.height_samples, b.height_samples)


def test_same_seed_keeps_each_component_whatever_the_band():
    # the phases are drawn for every k: the band-limited road is the full road's part
    dx, length = 0.05, 200.0
    full = road_realisation(CLASS["B"], length, spacing=dx, seed=3).height_samples[:-1]
    part = road_realisation(CLASS["B"], length, spacing=dx, seed=3,
                            band=(0.2, 1.0)).height_samples[:-1]
    n, _ = periodogram(full, dx)
    xf, xp = np.fft.rfft(full), np.fft.rfft(part)
    inside = (n >= 0.2 - 1e-12) & (n <= 1.0 + 1e-12)
    np.testing.assert_allclose(xp[inside], xf[inside], rtol=1e-9)


@pytest.mark.parametrize("waviness", [2.0, 3.0])
def test_variance_is_the_riemann_sum_of_the_psd(waviness):
    gd0, dx, length = CLASS["D"], 0.05, 200.0
    h = road_realisation(gd0, length, waviness=waviness, spacing=dx, seed=1).height_samples
    count = round(length / dx)
    k = np.arange(1, count // 2)  # every k/L below the Nyquist frequency
    expected = np.sum(power_law(k / length, gd0, waviness)) / length
    assert np.var(h[:-1]) == pytest.approx(expected, rel=1e-10)


@pytest.mark.parametrize("waviness", [2.0, 3.0])
def test_variance_is_the_integral_of_the_psd_over_the_band(waviness):
    gd0, dx, length, band = CLASS["E"], 0.05, 400.0, (0.05, 5.0)
    h = road_realisation(gd0, length, waviness=waviness, spacing=dx, seed=2,
                         band=band).height_samples
    dn = 1.0 / length
    # the components are the midpoints of cells of width dn covering the band
    lo, hi = band[0] - dn / 2, band[1] + dn / 2
    integral = power_law_integral(lo, hi, gd0, waviness)
    # midpoint rule: |error| <~ dn^2 / 24 * int |f''| = dn^2 / 24 * |f'(lo) - f'(hi)|
    slope = waviness * gd0 * N0**waviness * lo ** (-waviness - 1)
    bound = dn**2 / 24 * slope
    assert abs(np.var(h[:-1]) - integral) <= 2 * bound
    assert bound / integral < 1e-3  # the comparison is tight


@pytest.mark.parametrize("waviness", [2.0, 2.5])
def test_periodogram_of_one_realisation_is_the_psd_at_each_frequency(waviness):
    # deterministic amplitudes: the factor 2 of the one-sided PSD checked exactly
    gd0, dx, length, band = CLASS["C"], 0.04, 80.0, (0.1, 4.0)
    h = road_realisation(gd0, length, waviness=waviness, spacing=dx, seed=5,
                         band=band).height_samples[:-1]
    n, pxx = periodogram(h, dx)
    inside = (n >= band[0] - 1e-12) & (n <= band[1] + 1e-12)
    np.testing.assert_allclose(pxx[inside], power_law(n[inside], gd0, waviness), rtol=1e-9)
    outside = ~inside
    outside[0] = False  # the mean (the shift to start at 0)
    assert np.max(pxx[outside]) < 1e-20 * np.max(pxx[inside])


def test_gaussian_amplitudes_are_exponential_periodograms_of_mean_gd():
    """With Rayleigh amplitudes each periodogram ordinate over Gd is an exponential
    variable of mean 1 (chi-square with 2 degrees of freedom over 2): over 200 seeds
    its mean is 1 within a few standard errors and P(ordinate < Gd) = 1 - 1/e."""
    gd0, dx, length, band = CLASS["D"], 0.1, 40.0, (0.1, 4.0)
    ratios = []
    for seed in range(200):
        h = road_realisation(gd0, length, spacing=dx, seed=seed, band=band,
                             amplitudes="gaussian").height_samples[:-1]
        n, pxx = periodogram(h, dx)
        inside = (n >= band[0] - 1e-12) & (n <= band[1] + 1e-12)
        ratios.append(pxx[inside] / power_law(n[inside], gd0, 2.0))
    r = np.concatenate(ratios)
    assert abs(r.mean() - 1.0) < 4.0 / math.sqrt(r.size)
    p = math.exp(-1.0)
    below = float(np.mean(r < 1.0))
    assert abs(below - (1.0 - p)) < 4.0 * math.sqrt(p * (1 - p) / r.size)
    # the fixed amplitudes have no spread at all
    h = road_realisation(gd0, length, spacing=dx, seed=1, band=band).height_samples[:-1]
    n, pxx = periodogram(h, dx)
    inside = (n >= band[0] - 1e-12) & (n <= band[1] + 1e-12)
    assert np.ptp(pxx[inside] / power_law(n[inside], gd0, 2.0)) < 1e-9
    with pytest.raises(ParameterError, match="`amplitudes`"):
        road_realisation(gd0, length, amplitudes="rayleigh")


def test_default_band_reaches_just_below_nyquist():
    dx, length = 0.05, 10.0
    h = road_realisation(CLASS["A"], length, spacing=dx, seed=0).height_samples[:-1]
    n, pxx = periodogram(h, dx)
    np.testing.assert_allclose(pxx[1:-1], power_law(n[1:-1], CLASS["A"], 2.0), rtol=1e-9)
    assert n[-1] == pytest.approx(0.5 / dx) and pxx[-1] < 1e-20 * pxx[1]


# -- the estimate ------------------------------------------------------------------------

@pytest.mark.parametrize(("name", "factor", "seed"),
                         [("A", 1.0, 21), ("C", 1.5, 22), ("E", 0.7, 23), ("H", 1.0, 24)])
def test_estimate_recovers_the_class_of_a_long_road(name, factor, seed):
    gd0 = factor * CLASS[name]
    est = estimate_roughness(road_realisation(gd0, 2000.0, spacing=0.05, seed=seed))
    assert isinstance(est, RoughnessEstimate)
    assert est.roughness == pytest.approx(gd0, rel=0.10)
    assert est.road_class == name
    assert est.waviness == pytest.approx(2.0, abs=0.1)
    assert est.roughness_free == pytest.approx(gd0, rel=0.15)
    # ISO 8608's range: the 24 third-octave bands from 2^-6.5 to 2^1.5 cycle/m
    assert est.band == pytest.approx((2**-6.5, 2**1.5), rel=1e-12)
    assert est.n.size == est.psd.size == 24
    np.testing.assert_allclose(est.psd, power_law(est.n, gd0, 2.0), rtol=0.6)


@pytest.mark.parametrize("waviness", [2.0, 3.0])
@pytest.mark.parametrize("seed", [4, 5])
def test_estimate_recovers_the_waviness(waviness, seed):
    gd0 = CLASS["D"]
    est = estimate_roughness(road_realisation(gd0, 2000.0, waviness=waviness, seed=seed))
    assert est.waviness == pytest.approx(waviness, abs=0.1)
    assert est.roughness_free == pytest.approx(gd0, rel=0.15)


def test_estimate_of_a_sine_holds_its_power_in_its_band():
    # Parseval: a sine of amplitude A puts A^2 / 2 in the third-octave band around it
    dx, length, amp = 0.05, 2000.0, 0.004
    x = dx * np.arange(round(length / dx) + 1)
    est = estimate_roughness(SampledProfile(x, amp * np.sin(2 * np.pi * 1.0 * x)))
    lo, hi = 2 ** (-1 / 6), 2 ** (1 / 6)  # the band centred on 1 cycle/m
    df = 1.0 / (est.nperseg * dx)
    bins = np.count_nonzero((df * np.arange(est.nperseg // 2 + 1) >= lo)
                            & (df * np.arange(est.nperseg // 2 + 1) < hi))
    i = int(np.argmin(np.abs(np.log(est.n))))
    assert lo <= est.n[i] < hi
    assert est.psd[i] * bins * df == pytest.approx(amp**2 / 2, rel=1e-6)
    others = np.delete(est.psd, i)
    assert np.max(others) < 1e-6 * est.psd[i]


def test_arrays_even_or_uneven_are_accepted():
    gd0, dx = CLASS["D"], 0.05
    road = road_realisation(gd0, 2000.0, spacing=dx, seed=11)
    from_profile = estimate_roughness(road)
    from_arrays = estimate_roughness(road.distance, road.height_samples)
    assert from_arrays.roughness == from_profile.roughness
    assert from_arrays.waviness == from_profile.waviness
    # the same road sampled with a jitter of up to a fifth of the spacing
    jitter = np.random.default_rng(0).uniform(-0.2, 0.2, road.distance.size) * dx
    jitter[[0, -1]] = 0.0
    x = road.distance + jitter
    uneven = estimate_roughness(x, np.interp(x, road.distance, road.height_samples))
    assert uneven.spacing == pytest.approx(dx, rel=0.01)
    assert uneven.roughness == pytest.approx(gd0, rel=0.10)
    assert uneven.road_class == "D"
    assert uneven.waviness == pytest.approx(2.0, abs=0.1)


def test_band_is_clipped_to_nyquist_and_to_whole_third_octaves():
    # spacing 0.25 m: Nyquist 2 cycle/m, below ISO's 2.83; the band centred on 2 cycle/m
    # ends at 2^(3.5/3) = 2.24 > 2, so the fit stops at 2^(2.5/3) = 1.78 cycle/m
    road = road_realisation(CLASS["C"], 2000.0, spacing=0.25, seed=9)
    est = estimate_roughness(road)
    assert est.band == pytest.approx((2**-6.5, 2 ** (2.5 / 3)), rel=1e-12)
    assert est.n.size == 22  # centres 2^(j/3), j = -19 .. 2
    assert est.roughness == pytest.approx(CLASS["C"], rel=0.10)
    narrow = estimate_roughness(road, band=(0.05, 0.5))
    assert narrow.band[0] >= 0.05 and narrow.band[1] <= 0.5
    assert narrow.roughness == pytest.approx(CLASS["C"], rel=0.10)


def test_default_segments_average_at_least_eight_times():
    dx = 0.05
    est = estimate_roughness(road_realisation(CLASS["C"], 2000.0, spacing=dx, seed=1))
    count = round(2000.0 / dx) + 1
    seg = est.nperseg
    assert seg & (seg - 1) == 0  # a power of two
    assert (count - seg) // (seg // 2) + 1 >= 8
    assert (count - 2 * seg) // seg + 1 < 8  # twice as long would average fewer times
    # four wavelengths of 2^-6.5 cycle/m (362 m) fit in a segment
    assert seg * dx >= 4 / 2**-6.5


def test_to_dict_is_json():
    est = estimate_roughness(road_realisation(CLASS["B"], 1000.0, seed=2))
    data = json.loads(json.dumps(est.to_dict()))
    assert data["road_class"] == est.road_class == "B"
    assert data["roughness"] == est.roughness
    assert data["n"] == est.n.tolist() and len(data["psd"]) == est.psd.size
    assert data["band"] == list(est.band)


# -- errors ------------------------------------------------------------------------------

@pytest.mark.parametrize(("kwargs", "name"), [
    (dict(roughness=0.0, length=100.0), "roughness"),
    (dict(roughness=-1e-4, length=100.0), "roughness"),
    (dict(roughness=1e-4, length=-1.0), "length"),
    (dict(roughness=1e-4, length=0.06, spacing=0.05), "length"),
    (dict(roughness=1e-4, length=100.0, spacing=0.0), "spacing"),
    (dict(roughness=1e-4, length=100.0, waviness=0.0), "waviness"),
    (dict(roughness=1e-4, length=100.0, band=(0.01, 20.0)), "band"),
    (dict(roughness=1e-4, length=100.0, band=(0.0, 1.0)), "band"),
    (dict(roughness=1e-4, length=100.0, band=(1.0, 0.5)), "band"),
    (dict(roughness=1e-4, length=100.0, band=(3.001, 3.009)), "band"),
    (dict(roughness=1e-4, length=100.0, band=0.5), "band"),
    (dict(roughness=1e-4, length=100.0, seed="x"), "seed"),
    (dict(roughness=1e-4, length=100.0, seed=-1), "seed"),
    (dict(roughness=1e-4, length=100.0, seed=True), "seed"),
])
def test_realisation_errors_name_the_parameter(kwargs, name):
    with pytest.raises(ParameterError, match=f"`{name}`"):
        road_realisation(**kwargs)


def test_too_short_profile_says_how_long_it_must_be():
    road = road_realisation(CLASS["C"], 100.0, seed=1)
    with pytest.raises(ParameterError, match="`profile_or_distance`") as info:
        estimate_roughness(road)
    need = float(re.search(r"at least ([0-9.]+) m long", str(info.value)).group(1))
    # four wavelengths of the lowest band's lower edge 2^-6.5 cycle/m, to a sample
    assert 4 / 2**-6.5 <= need <= 4 / 2**-6.5 + 0.05
    # a band starting higher fits in 100 m
    assert estimate_roughness(road, band=(0.05, 2.83)).road_class == "C"


def test_estimate_errors_name_the_parameter():
    road = road_realisation(CLASS["C"], 2000.0, seed=1)
    cases = [
        (dict(band=(20.0, 30.0)), "band"),  # above Nyquist 10 cycle/m
        (dict(band=(1.0, 1.1)), "band"),  # no whole third octave
        (dict(band=(-1.0, 1.0)), "band"),
        (dict(nperseg=1024), "nperseg"),  # 51 m: shorter than 4 wavelengths of 0.011
        (dict(nperseg=10**6), "nperseg"),
        (dict(nperseg=8192.0), "nperseg"),
    ]
    for kwargs, name in cases:
        with pytest.raises(ParameterError, match=f"`{name}`"):
            estimate_roughness(road, **kwargs)
    with pytest.raises(ParameterError, match="`height`"):
        estimate_roughness(road.distance)
    with pytest.raises(ParameterError, match="`height`"):
        estimate_roughness(road, road.height_samples)
    with pytest.raises(ParameterError, match="`distance`"):
        estimate_roughness(road.distance[::-1], road.height_samples)
    flat = SampledProfile(road.distance, np.zeros(road.distance.size))
    with pytest.raises(ParameterError, match="`height`.*no roughness"):
        estimate_roughness(flat)
    # heights in millimetres: a million times the roughness, far above class H
    with pytest.raises(ParameterError, match="`height`.*metres"):
        estimate_roughness(road.distance, 1000.0 * road.height_samples)


def test_estimate_does_not_load_scipy_signal_at_import():
    import subprocess
    import sys

    code = ("import sys, suspension_ctrl, suspension_ctrl.roads; "
            "print('scipy.signal' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False"


# -- a half car on a realisation -----------------------------------------------------------

def test_half_car_rear_wheel_sees_the_front_track_delayed():
    car = HalfCar(1200.0, 1800.0, Axle(1.1, 40.0, 2e4, 1500.0, 2e5),
                  Axle(1.5, 45.0, 2.2e4, 1600.0, 2e5))
    road = road_realisation(CLASS["D"], 30.0, spacing=0.1, seed=3)
    speed = 10.0
    t = np.arange(0.0, 6.0, 0.01)  # holds every knot of both wheels (2.6 m = 26 spacings)
    got = road_response(car, road, speed).evaluate(t).T
    model = car.model()
    system = (model.a, model.b[:, :2], model.c, model.d[:, :2])
    x, h = road.distance, road.height_samples
    front = np.interp(speed * t, x, h, left=0.0, right=0.0)
    rear = np.interp(speed * t - car.wheelbase, x, h, left=0.0, right=0.0)
    # linear interpolation between the input samples is exact for this road
    _, delayed, _ = signal.lsim(system, np.column_stack([front, rear]), t)
    _, same, _ = signal.lsim(system, np.column_stack([front, front]), t)
    scale = np.max(np.abs(delayed), axis=0)
    assert np.max(np.abs(got - delayed) / scale) < 1e-8
    # the delay matters: both wheels on the same road at once is far off
    j = model.outputs.index("rear_travel")
    assert np.max(np.abs(got[:, j] - same[:, j])) > 0.3 * scale[j]
    assert math.isclose(car.wheelbase, 2.6)
