"""The SDOF peak spectrum of :mod:`suspension_ctrl.engine.closed_form`: its accuracy
against a high-precision solution computed here, and its element-wise determinism.

The independent answer is the normalised equation of motion ``z'' + 2 zeta z' + z =
-y''``, ``y = (1 - cos(r theta)) / 2`` on ``0 <= theta <= 2 pi / r``, solved with mpmath
at 25 significant digits: the augmented state ``(z, z', c, s)`` (``c``, ``s`` generate
the input: ``c = (r**2/2) cos(r theta)``, ``s = (r**2/2) sin(r theta)``) is propagated
by the matrix exponential on a grid of 24 samples per period of the faster oscillation,
and every sign change of ``q'`` is solved by ``mpmath.findroot`` on the state's Taylor
series about the sample. After the bump the free motion is followed for 2.5 natural
periods in the same way. Nothing here calls the code under test to make an answer.
"""

from __future__ import annotations

import dataclasses
import functools
import math
import subprocess
import sys

import numpy as np
import pytest

from suspension_ctrl.engine import closed_form
from suspension_ctrl.engine.closed_form import normalised_peaks
from suspension_ctrl.engine.extremes import Extremes

mp = pytest.importorskip("mpmath")

NAMES = ("acceleration", "displacement", "relative_displacement", "velocity", "relative_velocity")
FIELDS = tuple(f.name for f in dataclasses.fields(Extremes))
#: Natural periods after the bump followed by the reference.
AFTER_PERIODS = 2.5


# --------------------------------------------------------------------------------------
# Reference: matrix exponential and Taylor series at 25 digits
# --------------------------------------------------------------------------------------
def _linear_forms(r, zeta, on):
    """``(value, constant, derivative)`` of each quantity as linear forms in the state."""
    k = 1 if on else 0
    z_dd = [-1, -2 * zeta, -k, 0]
    acc = [-1, -2 * zeta, 0, 0]
    acc_d = [-2 * zeta * b for b in z_dd]
    acc_d[1] -= 1
    return {
        "acceleration": (acc, 0, acc_d),
        "displacement": ([1, 0, -k / (r * r), 0], k * mp.mpf(1) / 2, [0, 1, 0, k / r]),
        "relative_displacement": ([1, 0, 0, 0], 0, [0, 1, 0, 0]),
        "velocity": ([0, 1, 0, k / r], 0, [z_dd[0], z_dd[1], z_dd[2] + k, 0]),
        "relative_velocity": ([0, 1, 0, 0], 0, z_dd),
    }


def _dot(c, w):
    return c[0] * w[0] + c[1] * w[1] + c[2] * w[2] + c[3] * w[3]


def _series(coef, s):
    total, power = mp.mpf(0), mp.mpf(1)
    for j, cj in enumerate(coef):
        total += cj * power / mp.factorial(j)
        power *= s
    return total


@functools.cache
def reference(r: float, zeta: float, per_period: int = 24) -> dict:
    """``{quantity: (primary max, its tau, primary min, its tau, after-bump max, its tau,
    after-bump min, its tau)}``, after the bump over the first 2.5 natural periods."""
    with mp.workdps(25):
        r_, z_ = mp.mpf(r), mp.mpf(zeta)
        half = r_ * r_ / 2
        th_end = 2 * mp.pi / r_
        a_on = mp.matrix([[0, 1, 0, 0], [-1, -2 * z_, -1, 0], [0, 0, 0, -r_], [0, 0, r_, 0]])
        a_off = mp.matrix([[0, 1, 0, 0], [-1, -2 * z_, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]])
        w_start = mp.matrix([0, 0, half, 0])
        w_end = mp.expm(a_on * th_end) * w_start
        out = {n: [] for n in NAMES}
        for on, t0, t1, w0, a in (
            (True, mp.mpf(0), th_end, w_start, a_on),
            (False, th_end, th_end + AFTER_PERIODS * 2 * mp.pi, w_end, a_off),
        ):
            forms = _linear_forms(r_, z_, on)
            fastest = max(1.0, r) if on else 1.0
            n = max(per_period, math.ceil(float(t1 - t0) * fastest / (2 * math.pi) * per_period))
            dt = (t1 - t0) / n
            step = mp.expm(a * dt)
            states = [w0]
            for _ in range(n):
                states.append(step * states[-1])
            for name in NAMES:
                cv, c0, cd = forms[name]
                vals = [_dot(cv, w) + c0 for w in states]
                ders = [_dot(cd, w) for w in states]
                cands = [(vals[0], t0), (vals[-1], t1)]
                for k in range(n):
                    if ders[k] * ders[k + 1] < 0:
                        terms = [states[k]]
                        for _ in range(40):
                            terms.append(a * terms[-1])
                        fv = [_dot(cv, t) for t in terms]
                        fd = [_dot(cd, t) for t in terms]
                        s = mp.findroot(lambda s, fd=fd: _series(fd, s), (mp.mpf(0), dt),
                                        solver="illinois", verify=False)
                        s = min(max(s, mp.mpf(0)), dt)
                        cands.append((_series(fv, s) + c0, t0 + k * dt + s))
                top = max(cands, key=lambda c: c[0])
                bot = min(cands, key=lambda c: c[0])
                to_tau = r_ / (2 * mp.pi)
                out[name] += [float(top[0]), float(top[1] * to_tau), float(bot[0]),
                              float(bot[1] * to_tau)]
        return {n: tuple(v) for n, v in out.items()}


def test_reference_against_textbook_case():
    # Guards the reference itself. Undamped at r = 1/2 the bump lasts two natural
    # periods: z = (cos(theta) - cos(theta/2)) / 6 (the steady part -cos(theta/2)/6 plus
    # the free part that starts from rest), i.e. (2u^2 - u - 1)/6 with u = cos(theta/2).
    # Its maximum 1/3 is at u = -1 (theta = 2 pi, tau = 1/2), its minimum -3/16 at
    # u = 1/4; the bump ends at u = 1 at rest (z = z' = 0), so nothing moves afterwards.
    ref = reference(0.5, 0.0)["relative_displacement"]
    assert ref[0] == pytest.approx(1.0 / 3.0, rel=1e-15, abs=0.0)
    assert ref[1] == pytest.approx(0.5, rel=1e-15, abs=0.0)
    assert ref[2] == pytest.approx(-3.0 / 16.0, rel=1e-15, abs=0.0)
    assert abs(ref[4]) < 1e-20 and abs(ref[6]) < 1e-20


# --------------------------------------------------------------------------------------
# Accuracy at the points where closed forms are hardest
# --------------------------------------------------------------------------------------
POINTS = [
    pytest.param(0.2, 0.1, id="five-periods"),
    pytest.param(0.8, 0.3, id="r=0.8"),
    pytest.param(2.0, 0.3, id="r=2"),
    pytest.param(1.0051, 0.0049, id="near-resonance-modal-side"),
    pytest.param(0.9949, 0.005, id="near-resonance-below"),
    pytest.param(1.0, 0.004, id="near-resonance-expm-side"),
    pytest.param(1.006, 0.0, id="undamped-near-resonance"),
    pytest.param(2.5, 0.0, id="undamped"),
    pytest.param(0.3, 0.0, id="undamped-long-bump"),
    pytest.param(0.7, 1.0 - 1e-9, id="zeta-just-below-1"),
    pytest.param(3.0, 1.0, id="critical"),
    pytest.param(0.4, 2.5, id="overdamped"),
    pytest.param(1e3, 0.0, id="short-bump-undamped"),
    pytest.param(1e6, 0.3, id="shortest-bump"),
]


@pytest.mark.parametrize(("r", "zeta"), POINTS)
def test_peaks_match_high_precision_reference(r, zeta):
    """Every extreme to 1e-11 of the quantity's largest magnitude in its phase; the
    times of the primary extremes to 1e-9; the overall peak to 1e-12 relative."""
    got = normalised_peaks(r, zeta, NAMES)
    ref = reference(r, zeta)
    window_end = 1.0 + AFTER_PERIODS * r
    bad = []
    for name in NAMES:
        ext, want = got[name], ref[name]
        prim_scale = max(abs(want[0]), abs(want[2]))
        res_scale = max(abs(want[4]), abs(want[6]), 1e-300)
        for i in (0, 2):  # primary max, min
            if abs(getattr(ext, FIELDS[i]) - want[i]) > 1e-11 * prim_scale:
                bad.append((name, FIELDS[i], getattr(ext, FIELDS[i]), want[i]))
            # at a flat extreme the time is fixed by q' = 0 to about sqrt(eps / |q''|)
            if abs(getattr(ext, FIELDS[i + 1]) - want[i + 1]) > 1e-9:
                bad.append((name, FIELDS[i + 1], getattr(ext, FIELDS[i + 1]), want[i + 1]))
        for i in (4, 6):  # after the bump, where the extreme is inside the window
            t = getattr(ext, FIELDS[i + 1])
            if (math.isnan(t) or t <= window_end) and (
                    abs(getattr(ext, FIELDS[i]) - want[i]) > 1e-11 * res_scale):
                bad.append((name, FIELDS[i], getattr(ext, FIELDS[i]), want[i]))
        peak = max(abs(w) for w in want[0::2])
        seen = all(math.isnan(t) or t <= window_end
                   for t in (ext.residual_max_time, ext.residual_min_time))
        if (seen or ext.primary >= ext.residual) and abs(ext.peak - peak) > 1e-12 * peak:
            bad.append((name, "peak", ext.peak, peak))
    assert not bad, bad


def test_spectrum_sample_matches_reference():
    """A sample of the benchmark's spectrum (r log-spaced in [0.1, 100], zeta 0.1, 0.3,
    0.9), computed in one call: every peak to 1e-12 relative."""
    r = np.array([0.1, 1.9, 13.0, 100.0, 0.55, 61.0])
    z = np.array([0.1, 0.1, 0.1, 0.3, 0.9, 0.9])
    got = normalised_peaks(r, z, NAMES[:3])
    for i, (ri, zi) in enumerate(zip(r, z, strict=True)):
        ref = reference(float(ri), float(zi))
        for name in NAMES[:3]:
            want = max(abs(w) for w in ref[name][0::2])
            assert got[name].peak[i] == pytest.approx(want, rel=1e-12, abs=0.0), (ri, zi, name)


# --------------------------------------------------------------------------------------
# The machinery's safety nets, forced into use, still give the reference answers
# --------------------------------------------------------------------------------------
COARSE_POINTS = [(0.15, 0.1), (0.35, 0.05), (0.9, 0.2), (3.0, 0.02), (50.0, 0.1), (340.0, 5e-5)]


def _check_primary(got, r, zeta, rel=1e-11):
    ref = reference(r, zeta)
    bad = []
    for name in NAMES:
        want = ref[name]
        scale = max(abs(want[0]), abs(want[2]))
        for i in (0, 2):
            value = float(np.asarray(getattr(got[name], FIELDS[i])).ravel()[0])
            if abs(value - want[i]) > rel * scale:
                bad.append((name, FIELDS[i], value, want[i]))
    return bad


@pytest.mark.parametrize(("r", "zeta"), COARSE_POINTS)
def test_coarse_grid_hidden_roots_are_found(monkeypatch, r, zeta):
    """With two grid intervals per period many intervals hold two roots of ``q'`` (no
    sign change at their ends); their resampling must still find every extreme."""
    monkeypatch.setattr(closed_form, "_grid_size", lambda ratio: np.maximum(
        2, np.ceil(2.0 / np.minimum(ratio, 1.0))).astype(int))
    assert not _check_primary(normalised_peaks(r, zeta, NAMES), r, zeta)


@pytest.mark.parametrize(("r", "zeta"), COARSE_POINTS)
def test_bracketed_fallback_gives_the_same_extremes(monkeypatch, r, zeta):
    """With the Taylor step never accepted every root goes through the bracketed
    Newton fallback."""
    monkeypatch.setattr(closed_form, "_TAYLOR_REACH", 0.0)
    assert not _check_primary(normalised_peaks(r, zeta, NAMES), r, zeta)


# --------------------------------------------------------------------------------------
# Element-wise determinism: a point's answer does not depend on its neighbours
# --------------------------------------------------------------------------------------
def _spectrum() -> tuple[np.ndarray, np.ndarray]:
    """A spectrum like the benchmark's plus every regime: undamped, near resonance (on
    both sides of the switch to the matrix exponential), critical, overdamped, the
    shortest bumps."""
    rng = np.random.default_rng(20240611)
    r = np.concatenate([
        np.tile(np.logspace(-1.0, 2.0, 100), 3),
        10.0 ** rng.uniform(-2.0, 6.0, 40),
        1.0 + rng.normal(0.0, 3e-3, 8),
        [1e-3, 1.0, 1.0, 0.5, 0.25, 2.0],
    ])
    z = np.concatenate([
        np.repeat([0.1, 0.3, 0.9], 100),
        rng.choice([0.0, 0.01, 0.5, 1.0 - 1e-9, 1.0, 1.5, 30.0], 40),
        rng.uniform(0.0, 0.01, 8),
        [0.2, 0.0, 0.003, 0.0, 0.0, 1.0],
    ])
    return r, z


def _bits(extremes: dict, name: str, field: str) -> np.ndarray:
    return np.atleast_1d(np.asarray(getattr(extremes[name], field), float)).view(np.int64)


def test_chunked_call_equals_whole_call_bit_for_bit():
    r, z = _spectrum()
    whole = normalised_peaks(r, z, NAMES)
    for sizes in ([1, 7, 64, 133], [250], [5, 2]):
        parts, start, i = [], 0, 0
        while start < r.size:
            stop = min(r.size, start + sizes[i % len(sizes)])
            parts.append(normalised_peaks(r[start:stop], z[start:stop], NAMES))
            start, i = stop, i + 1
        for name in NAMES:
            for field in FIELDS:
                joined = np.concatenate([_bits(p, name, field) for p in parts])
                assert np.array_equal(joined, _bits(whole, name, field)), (sizes, name, field)


def test_shuffled_call_equals_whole_call_bit_for_bit():
    r, z = _spectrum()
    order = np.random.default_rng(7).permutation(r.size)
    whole = normalised_peaks(r, z, NAMES)
    shuffled = normalised_peaks(r[order], z[order], NAMES)
    for name in NAMES:
        for field in FIELDS:
            assert np.array_equal(_bits(shuffled, name, field),
                                  _bits(whole, name, field)[order]), (name, field)


def test_quantity_subset_does_not_change_results():
    r, z = (a[::3] for a in _spectrum())
    every = normalised_peaks(r, z, NAMES)
    for name in NAMES:
        alone = normalised_peaks(r, z, (name,))
        for field in FIELDS:
            assert np.array_equal(_bits(alone, name, field), _bits(every, name, field)), (
                name, field)


def test_no_quantities_gives_no_extremes():
    assert normalised_peaks([0.5, 2.0], 0.3, ()) == {}


# --------------------------------------------------------------------------------------
# Import cost
# --------------------------------------------------------------------------------------
def test_no_heavy_scipy_import_for_the_modal_path():
    code = (
        "import sys, numpy as np\n"
        "from suspension_ctrl.engine.closed_form import normalised_peaks\n"
        "before = [m for m in ('scipy.linalg', 'scipy.optimize') if m in sys.modules]\n"
        "normalised_peaks(np.logspace(-1, 2, 50), 0.3)\n"
        "after = [m for m in ('scipy.linalg', 'scipy.optimize') if m in sys.modules]\n"
        "print(','.join(before) + ';' + ','.join(after))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == ";"
