"""ISO 2631-1 / BS 6841 frequency weightings and their application to sampled records.

Independent answers: each weighting written out here from the standard's stage formulae
(ISO 2631-1:1997 Annex A, ISO 8041-1) with its own copy of the parameter table, in
plain complex arithmetic; the published ISO 8041-1 table values; ``scipy.signal.lsim``
of the analogue filter built here from the same stage formulae.
"""

from __future__ import annotations

import math
import subprocess
import sys

import numpy as np
import pytest
from scipy import signal as sps

from suspension_ctrl.comfort import apply_weighting, weighting_response, weighting_tf
from suspension_ctrl.errors import ParameterError

INF = math.inf
#: ISO 2631-1:1997 Table A.2 / ISO 8041-1 Table 3 (Wb: BS 6841, K = 1.024):
#: f1, f2, f3, f4, Q4, f5, Q5, f6, Q6, K  (inf: the stage term is absent).
TABLE = {
    "Wk": (0.4, 100, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
    "Wd": (0.4, 100, 2.0, 2.0, 0.63, INF, 1, INF, 1, 1.0),
    "Wf": (0.08, 0.63, INF, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0),
    "Wc": (0.4, 100, 8.0, 8.0, 0.63, INF, 1, INF, 1, 1.0),
    "We": (0.4, 100, 1.0, 1.0, 0.63, INF, 1, INF, 1, 1.0),
    "Wj": (0.4, 100, INF, INF, 1, 3.75, 0.91, 5.32, 0.91, 1.0),
    "Wb": (0.4, 100, 16, 16, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024),
}
NAMES = list(TABLE)


def standard(name, f):
    """|W| as ISO 2631-1 writes it: Hh Hl Ht Hs K with s = j 2 pi f, term by term."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6, k = TABLE[name]
    out = []
    for fr in np.atleast_1d(f):
        s = 2j * math.pi * fr
        w = {i: 2 * math.pi * v for i, v in zip((1, 2, 3, 4, 5, 6), (f1, f2, f3, f4, f5, f6),
                                                 strict=True)}
        q1 = q2 = 1 / math.sqrt(2)
        hh = 1 / (1 + w[1] / (q1 * s) + (w[1] / s) ** 2)
        hl = 1 / (1 + s / (q2 * w[2]) + (s / w[2]) ** 2)
        ht = (1 + (0 if f3 == INF else s / w[3])) / (
            1 + (0 if f4 == INF else s / (q4 * w[4]) + (s / w[4]) ** 2))
        if f5 == INF:
            hs = 1
        else:
            hs = ((1 + s / (q5 * w[5]) + (s / w[5]) ** 2)
                  / (1 + s / (q6 * w[6]) + (s / w[6]) ** 2) * (w[5] / w[6]) ** 2)
        out.append(k * hh * hl * ht * hs)
    return np.array(out)


def standard_polynomials(name):
    """Numerator and denominator of W in s, multiplied out from the same stages."""
    f1, f2, f3, f4, q4, f5, q5, f6, q6, k = TABLE[name]
    w1, w2 = 2 * math.pi * f1, 2 * math.pi * f2
    r2 = math.sqrt(2)
    num = np.array([k, 0.0, 0.0])
    den = np.polymul([1.0, r2 * w1, w1 * w1], [1 / w2**2, r2 / w2, 1.0])
    if f4 != INF:
        w4 = 2 * math.pi * f4
        num = np.polymul(num, [1.0] if f3 == INF else [1 / (2 * math.pi * f3), 1.0])
        den = np.polymul(den, [1 / w4**2, 1 / (q4 * w4), 1.0])
    if f5 != INF:
        w5, w6 = 2 * math.pi * f5, 2 * math.pi * f6
        num = np.polymul(num, [1 / w6**2, 1 / (q5 * w5) * w5**2 / w6**2, w5**2 / w6**2])
        den = np.polymul(den, [1 / w6**2, 1 / (q6 * w6), 1.0])
    return num, den


#: One-third-octave band centres 0.02 Hz ... 400 Hz (exact base-10 series).
THIRD_OCTAVES = 10.0 ** (np.arange(-17, 27) / 10)


@pytest.mark.parametrize("name", NAMES)
def test_magnitude_at_the_third_octave_centres_follows_the_standard(name):
    got = np.abs(weighting_response(name, THIRD_OCTAVES))
    want = np.abs(standard(name, THIRD_OCTAVES))
    np.testing.assert_allclose(got, want, rtol=1e-12)


@pytest.mark.parametrize("name, f, value", [
    ("Wk", 1.0, 0.4825), ("Wk", 8.0, 1.0364), ("Wk", 16.0, 0.7687),
    ("Wd", 10.0, 0.2017), ("Wb", 1.0, 0.3853),
    # reference values at 100 rad/s (ISO 8041)
    ("Wb", 100 / (2 * math.pi), 0.8126), ("Wc", 100 / (2 * math.pi), 0.5145),
    ("Wd", 100 / (2 * math.pi), 0.1261), ("We", 100 / (2 * math.pi), 0.06287),
    ("Wj", 100 / (2 * math.pi), 1.019),
])
def test_published_table_values_to_four_digits(name, f, value):
    got = abs(complex(weighting_response(name, f)))
    # to the last digit published (4 significant digits, 5 for 1.0364)
    decimals = len(repr(value).split(".")[1])
    assert round(got, decimals) == value
    assert abs(got - value) <= 0.5 * 10.0**-decimals


def test_the_upward_step_is_normalised_to_one_at_high_frequency():
    # Wj has only the band limits and the step: between them |W| -> 1, and
    # (f5/f6)^2 below the step
    assert abs(complex(weighting_response("Wj", 40.0))) == pytest.approx(1.0, abs=0.01)
    assert abs(complex(weighting_response("Wj", 1.5))) == pytest.approx(
        (3.75 / 5.32) ** 2, rel=0.03)


@pytest.mark.parametrize("name", NAMES)
def test_transfer_function_matches_the_direct_response(name):
    import control

    tf = weighting_tf(name)
    assert isinstance(tf, control.TransferFunction) and tf.isctime()
    f = np.geomspace(0.005, 1000, 200)
    resp = control.frequency_response(tf, 2 * np.pi * f)
    h_tf = np.asarray(resp.magnitude).ravel() * np.exp(1j * np.asarray(resp.phase).ravel())
    np.testing.assert_allclose(h_tf, weighting_response(name, f), rtol=1e-10)
    np.testing.assert_allclose(h_tf, standard(name, f), rtol=1e-10)


def test_zero_frequency_and_bad_arguments():
    assert weighting_response("Wk", 0.0) == 0
    assert weighting_response("wk", [1.0, 2.0]).shape == (2,)
    with pytest.raises(ParameterError, match="unknown weighting 'Wz'"):
        weighting_response("Wz", 1.0)
    with pytest.raises(ParameterError, match="frequency_hz"):
        weighting_response("Wk", [-1.0])


# --- applied to records -----------------------------------------------------------


def _sines(t, comps):
    return sum(a * np.sin(2 * np.pi * f * t + p) for a, f, p in comps)


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wb", "Wj"])
def test_sines_on_the_frequency_grid_give_the_exact_rms(name):
    dt, n = 1 / 512, 2**14  # T = 32 s: the grid is k / 32 Hz
    t = np.arange(n) * dt
    comps = [(1.0, 16 / 32, 0.3), (0.7, 32 / 32, 1.1), (0.5, 129 / 32, 2.0),
             (0.3, 256 / 32, -0.4), (0.2, 1280 / 32, 0.9)]
    y = apply_weighting(_sines(t, comps) + 0.4, dt, name)  # a mean too: W(0) = 0
    want = math.sqrt(sum((a * abs(standard(name, f)[0])) ** 2 for a, f, _ in comps) / 2)
    assert math.sqrt(np.mean(y * y)) == pytest.approx(want, rel=1e-10)


def test_sines_off_the_grid_after_a_long_record():
    dt, n = 1 / 256, 256 * 400  # 400 s
    t = np.arange(n) * dt
    comps = [(1.0, 0.731, 0.2), (0.6, 3.307, 1.3), (0.4, 11.71, -0.7)]
    y = apply_weighting(_sines(t, comps), dt, "Wk")
    want = math.sqrt(sum((a * abs(standard("Wk", f)[0])) ** 2 for a, f, _ in comps) / 2)
    got = math.sqrt(np.mean(y * y))
    assert got == pytest.approx(want, rel=1e-3)


@pytest.mark.parametrize("name", ["Wk", "Wd", "Wb"])
def test_frequency_domain_weighting_matches_the_analogue_filter(name):
    # a burst that starts and ends at rest, long zero tail: the periodic treatment is the
    # analogue filter started at rest
    dt = 1 / 2000
    t = np.arange(0, 24.0, dt)
    env = np.exp(-0.5 * ((t - 5.0) / 1.0) ** 2)
    x = env * _sines(t, [(1.0, 1.3, 0.0), (0.8, 5.2, 0.5), (0.5, 17.0, 1.0)])
    y = apply_weighting(x, dt, name)
    num, den = standard_polynomials(name)
    _, y_ref, _ = sps.lsim((num, den), x, t)
    assert np.max(np.abs(y - y_ref)) < 2e-4 * np.max(np.abs(y_ref))


def test_short_records_and_nan_are_refused():
    dt = 0.01
    with pytest.raises(ParameterError, match=r"needs at least 5 s .*f1 = 0.4 Hz.*500 samples"):
        apply_weighting(np.ones(499), dt, "Wk")
    apply_weighting(np.ones(500), dt, "Wk")
    with pytest.raises(ParameterError, match=r"needs at least 25 s"):
        apply_weighting(np.ones(2000), dt, "Wf")
    x = np.zeros(1000)
    x[17] = np.nan
    with pytest.raises(ParameterError, match="sample 17 is nan"):
        apply_weighting(x, dt, "Wk")
    with pytest.raises(ParameterError, match="`dt`"):
        apply_weighting(np.zeros(1000), 0.0, "Wk")


def test_the_package_imports_no_heavy_module():
    code = ("import sys, suspension_ctrl, suspension_ctrl.comfort; "
            "print(' '.join(m for m in ('control', 'scipy', 'sympy', 'matplotlib', 'pandas', "
            "'xarray') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == ""
