"""Tests of the extremes search of :mod:`suspension_ctrl.engine.modal`.

Independent answers used here:

* sums of damped sinusoids written here, their maxima found by dense sampling;
* the quarter car's DOP853 integration of :mod:`tests.test_quarter_car_spectrum`
  (equations of motion written there);
* the same models solved one at a time (bit for bit).
"""

from __future__ import annotations

import ast
import math
from pathlib import Path

import numpy as np
import pytest

from suspension_ctrl.engine import modal
from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QuarterCar
from tests.test_quarter_car_spectrum import QUANTITIES, reference

ROOT = Path(__file__).resolve().parent.parent
TWO_PI = 2.0 * math.pi
#: Spectrum quantity -> quarter-car output.
OUTPUT = {"acceleration": "xs_ddot", "unsprung_acceleration": "xu_ddot",
          "relative_displacement": "suspension_travel", "displacement": "xs",
          "tyre_force": "tyre_force"}


def stacked(cases):
    """Normalised quarter-car matrices and ratios for points ``(r, zeta)``."""
    mats = [QuarterCar.from_ratios(zeta=z).matrices(normalised=True) for _, z in cases]
    a, b, c, d = (np.stack(x) for x in zip(*mats, strict=True))
    return a, b, c, d, np.array([r for r, _ in cases], float)


def test_points_do_not_depend_on_the_others():
    """Models stacked in any order (repeated ones sharing an eigen-decomposition) give
    exactly what each gives alone: modal form and extremes."""
    cases = [(0.7, 0.2), (3.0, 0.4), (0.7, 0.4), (12.0, 0.2), (3.0, 0.2), (45.0, 0.05)]
    a, b, c, d, r = stacked(cases)
    together = modal.modal_response(a, b, c, d, r)
    ext = modal.outputs_extremes(together, range(len(QC_OUTPUTS)))
    for i in range(len(cases)):
        alone = modal.modal_response(a[i:i + 1], b[i:i + 1], c[i:i + 1], d[i:i + 1], r[i:i + 1])
        for field in ("lam", "q0", "forced", "during", "after"):
            np.testing.assert_array_equal(getattr(together, field)[i],
                                          getattr(alone, field)[0], err_msg=field)
        one = modal.outputs_extremes(alone, range(len(QC_OUTPUTS)))
        for j in range(len(QC_OUTPUTS)):
            for f in modal._EXTREMES_FIELDS:
                assert getattr(ext[j], f)[i] == getattr(one[j], f)[0], (i, j, f)


def test_bracket_bound_is_above_every_value():
    """The interval bound from the ends' values and slopes and a bound on |q''| lies
    above the largest of 2001 samples of random damped sinusoids, and no higher than
    the ends' larger value plus |q''|_max h^2/8."""
    rng = np.random.default_rng(7)
    for _ in range(200):
        amp = rng.uniform(0.1, 1.0, 3)
        omega = rng.uniform(0.2, 12.0, 3)
        sigma = rng.uniform(0.0, 2.0, 3)
        phase = rng.uniform(0.0, TWO_PI, 3)
        a, h = rng.uniform(0.0, 3.0), rng.uniform(0.01, 0.5)
        lam = -sigma + 1j * omega
        coef = amp * np.exp(1j * phase)

        def q(t, k=0, lam=lam, coef=coef):
            return (coef * lam**k * np.exp(np.multiply.outer(t, lam))).sum(axis=-1).real

        m2 = float((amp * np.abs(lam) ** 2 * np.exp(-sigma * a)).sum())
        t = np.linspace(a, a + h, 2001)
        bound = modal._taylor_max(*(np.array([x]) for x in (q(a), q(a, 1), q(a + h),
                                                           q(a + h, 1), m2, h)))[0]
        top = q(t).max()
        assert bound >= top - 1e-12
        assert bound <= max(q(a), q(a + h)) + m2 * h * h / 8 + 1e-12


@pytest.mark.parametrize(("r", "zeta"), [(0.8, 0.2), (2.6, 0.4), (11.0, 0.2), (30.0, 0.4)])
def test_coarse_grids_still_find_every_extreme(monkeypatch, r, zeta):
    """With 1.2 samples per period the grid misses roots of q' between its samples; the
    test for a slope that may change sign unseen (and the finer grid it calls for) must
    still find the exact extremes of the integration (without it, it does not)."""
    monkeypatch.setattr(modal, "_SAMPLES_PER_PERIOD", 1.2)
    a, b, c, d, ratio = stacked([(r, zeta)])
    m = modal.modal_response(a, b, c, d, ratio)
    ext = modal.outputs_extremes(m, [QC_OUTPUTS.index(OUTPUT[q]) for q in QUANTITIES])
    ref = reference(r, zeta)
    for name, e in zip(QUANTITIES, ext, strict=True):
        scale = float(e.peak[0])
        pmax, pmin = ref.extremes(name, True)
        rmax, rmin = ref.extremes(name, False)
        for got, want in ((e.primary_max, pmax), (e.primary_min, pmin),
                          (e.residual_max, rmax), (e.residual_min, rmin)):
            assert abs(float(got[0]) - want) <= 1e-9 * scale, (name, float(got[0]), want)


@pytest.mark.parametrize("path", ["suspension_ctrl/engine/modal.py",
                                  "suspension_ctrl/analysis/quarter_car.py"])
def test_no_heavy_imports_at_module_level(path):
    """scipy.linalg, scipy.optimize, scipy.integrate, xarray and pandas are imported
    inside the functions that need them, not when the module loads."""
    tree = ast.parse((ROOT / path).read_text())
    heavy = ("scipy.linalg", "scipy.optimize", "scipy.integrate", "xarray", "pandas")
    for node in tree.body:
        names = []
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module:
            names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
        assert not any(n == h or n.startswith(h + ".") for n in names for h in heavy), names



def test_grid_exponentials_and_bounds():
    """The grid's exponentials against ``numpy.exp`` (the constant's exactly 1), its
    values and slopes against the modal sum, and the window's bound on ``h^2/8 |q''|``
    against each interval's bound and the curvature sampled densely."""
    rng = np.random.default_rng(11)
    n_pts, n_out, n_comp = 7, 3, 3
    lam = (rng.uniform(-1.5, 0.3, (n_pts, n_comp))
           + 1j * rng.uniform(0.2, 9.0, (n_pts, n_comp)))
    amp = (rng.standard_normal((n_pts, n_out, n_comp))
           + 1j * rng.standard_normal((n_pts, n_out, n_comp)))
    const = rng.standard_normal((n_pts, n_out))
    ph = modal._Phase(lam, amp, const)
    pts = np.arange(n_pts)
    for size in (8, 24, 64, 100):
        lo = rng.uniform(0.0, 2.0, n_pts)
        hi = lo + rng.uniform(0.5, 6.0, n_pts)
        t = lo[:, None] + (hi - lo)[:, None] * (np.arange(size + 1) / size)
        e = ph._basis(pts, lo, hi, size)  # (P, size + 1, 2 K + 2)
        want = np.exp(np.conj(lam)[:, None, :] * t[:, :, None])
        got = e[..., 0:2 * n_comp:2] + 1j * e[..., 1:2 * n_comp:2]
        assert np.all(np.abs(got - want) <= 1e-13 * np.abs(want))
        assert np.all(e[..., 2 * n_comp] == 1.0) and np.all(e[..., 2 * n_comp + 1] == 0.0)
        vs = ph.grid(pts, lo, hi, size)  # (size + 1, P, 2 J)
        w = amp[:, None, :, :] * np.exp(lam[:, None, None, :] * t[:, :, None, None])
        scale = (np.abs(w).sum(axis=3) + np.abs(const)[:, None, :]) * (1.0 + np.abs(lam).max())
        err_v = np.abs(vs[:, :, :n_out].transpose(1, 0, 2) - (const[:, None, :]
                                                              + w.sum(axis=3).real))
        err_s = np.abs(vs[:, :, n_out:].transpose(1, 0, 2)
                       - (w * lam[:, None, None, :]).sum(axis=3).real)
        assert np.all(err_v <= 1e-13 * scale) and np.all(err_s <= 1e-13 * scale)
        b0 = ph.window_bound(pts, lo, hi, np.full(n_pts, size))  # (P, J)
        items = ph.items_of(pts)  # (P, J)
        h = (hi - lo) / size
        for i in range(size):
            a_i, b_i = t[:, i], t[:, i + 1]
            s2 = ph.interval_bound(items.ravel(), np.repeat(a_i, n_out),
                                   np.repeat(b_i, n_out)).reshape(n_pts, n_out)
            assert np.all(s2 <= b0 * (1.0 + 1e-12))
            # |q''| on the interval, sampled
            ts = a_i[:, None] + (b_i - a_i)[:, None] * np.linspace(0.0, 1.0, 33)
            q2 = (amp[:, None, :, :] * lam[:, None, None, :] ** 2
                  * np.exp(lam[:, None, None, :] * ts[:, :, None, None])).sum(axis=3).real
            assert np.all(np.abs(q2).max(axis=1) * (h * h / 8.0)[:, None] <= s2)


def test_gap_test_is_the_chord_test_for_slopes_of_one_sign():
    rng = np.random.default_rng(3)
    da = rng.standard_normal(2000)
    db = np.abs(rng.standard_normal(2000)) * np.sign(da)
    m3 = rng.uniform(0.0, 50.0, 2000)
    h = rng.uniform(0.01, 1.0, 2000)
    noise = np.full(2000, 1e-3)
    np.testing.assert_array_equal(modal._gap_may_vanish(np.abs(da), np.abs(db), m3, h, noise),
                                  modal._chord_may_vanish(da, db, m3, h, noise))


def test_given_models_change_nothing():
    """The quarter-car models named by the caller give what comparing them gives."""
    cases = [(r, z) for r in (0.3, 1.7, 9.0) for z in (0.4, 0.1, 0.4)]
    a, b, c, d, r = stacked(cases)
    ids = np.array([{0.4: 5, 0.1: 2}[z] for _, z in cases])
    m1 = modal.modal_response(a, b, c, d, r)
    m2 = modal.modal_response(a, b, c, d, r, models=ids)
    for f in ("lam", "q0", "forced", "during", "after"):
        np.testing.assert_array_equal(getattr(m1, f), getattr(m2, f), err_msg=f)


def test_third_derivative_bounds():
    """The window's and each interval's bound on ``|q'''|`` lie above ``|q'''|`` sampled
    densely from the modal sum (growing and decaying components, slow and fast), and
    below ``|lambda|_max`` times the bound on ``|q''|`` they replace in the chord test."""
    rng = np.random.default_rng(5)
    n_pts, n_out, n_comp = 9, 4, 3
    lam = (rng.uniform(-1.5, 0.3, (n_pts, n_comp))
           + 1j * rng.uniform(0.2, 12.0, (n_pts, n_comp)))
    amp = (rng.standard_normal((n_pts, n_out, n_comp))
           * 10.0 ** rng.uniform(-3.0, 1.0, (n_pts, n_out, n_comp))
           + 1j * rng.standard_normal((n_pts, n_out, n_comp)))
    ph = modal._Phase(lam, amp, rng.standard_normal((n_pts, n_out)))
    pts = np.arange(n_pts)
    items = np.arange(n_out * n_pts)  # output-major: item j P + p
    fastest = np.abs(lam).max(axis=1)

    def q3_max(a, b):  # max |q'''| over [a_i, b_i] of every point and output, (P, J)
        ts = a[:, None] + (b - a)[:, None] * np.linspace(0.0, 1.0, 401)
        q3 = (amp[:, None, :, :] * lam[:, None, None, :] ** 3
              * np.exp(lam[:, None, None, :] * ts[:, :, None, None])).sum(axis=3).real
        return np.abs(q3).max(axis=1)

    for size in (8, 24):
        lo = rng.uniform(0.0, 2.0, n_pts)
        hi = lo + rng.uniform(0.5, 6.0, n_pts)
        b2, b3 = ph.window_bounds(pts, lo, hi, np.full(n_pts, size))
        np.testing.assert_array_equal(b2, ph.window_bound(pts, lo, hi, np.full(n_pts, size)))
        assert np.all(q3_max(lo, hi) <= b3)
        h = (hi - lo) / size
        assert np.all(b3 <= (b2 * 8.0 / (h * h)[:, None]) * fastest[:, None])
        for i in range(size):
            a_i, b_i = lo + i * h, lo + (i + 1) * h
            s2, s3 = ph.interval_bounds(items, np.tile(a_i, n_out), np.tile(b_i, n_out))
            s3 = s3.reshape(n_out, n_pts).T
            assert np.all(q3_max(a_i, b_i) <= s3)
            assert np.all(s3 <= b3 * (1.0 + 1e-12))
