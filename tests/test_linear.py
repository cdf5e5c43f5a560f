"""Tests of :mod:`suspension_ctrl.engine.modal` (the exact engine for any LTI model).

Independent answers used here:

* the SDOF written as ``x' = A x + B u`` in this file (states ``x``, ``x'``; inputs
  ``y``, ``y'``; ``x'' = -(x - y) - 2 zeta (x' - y')``), checked against the SDOF
  reference integration of :mod:`tests.reference` and the SDOF closed form of
  :mod:`suspension_ctrl.engine.closed_form` (generated from ``symbolic/``, not from ``linear``);
* a DOP853 integration of the quarter car's equations of motion written here from
  ``ms xs'' = -ks (xs - xu) - cs (xs' - xu')``,
  ``mu xu'' = ks (xs - xu) + cs (xs' - xu') + kt (y - xu)`` (``rtol=1e-12``,
  ``atol=1e-14``, steps limited to a sixteenth of the fastest period, split at the
  bump's end), with extremes refined by ``scipy.optimize.minimize_scalar`` on its dense
  output;
* hand-derived limits (undamped residual amplitude ``sqrt(z1^2 + v1^2)``).

Everything is normalised: time ``theta = wn t``, ``hb = 1``, ``y = (1 - cos(r theta))/2``
on ``0 <= theta <= 2 pi / r``.
"""

from __future__ import annotations

import functools
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from suspension_ctrl.engine import modal
from suspension_ctrl.engine.closed_form import normalised_peaks, normalised_response
from suspension_ctrl.errors import SimulationError
from suspension_ctrl.models.quarter_car import QuarterCar
from tests import reference

TWO_PI = 2.0 * math.pi
ODE = dict(method="DOP853", rtol=1e-12, atol=1e-14, dense_output=True)

# --------------------------------------------------------------------------------------
# The SDOF as a state-space model, written here.
# --------------------------------------------------------------------------------------
#: Outputs of :func:`sdof_matrices`, named as in tests.reference / suspension_ctrl.exact.
SDOF_OUTPUTS = (
    "acceleration",
    "displacement",
    "relative_displacement",
    "velocity",
    "relative_velocity",
)


def sdof_matrices(zeta: float) -> tuple[np.ndarray, ...]:
    """``x'' = -(x - y) - 2 zeta (x' - y')``: states ``(x, x')``, inputs ``(y, y')``.

    Outputs ``x''``, ``x``, ``z = x - y``, ``x'``, ``z' = x' - y'``.
    """
    a = np.array([[0.0, 1.0], [-1.0, -2.0 * zeta]])
    b = np.array([[0.0, 0.0], [1.0, 2.0 * zeta]])
    c = np.array([[-1.0, -2.0 * zeta], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 1.0]])
    d = np.array([[1.0, 2.0 * zeta], [0.0, 0.0], [-1.0, 0.0], [0.0, 0.0], [0.0, -1.0]])
    return a, b, c, d


def sdof_modal(ratio, zeta) -> modal.ModalBumpResponse:
    """Modal response of the SDOF at points ``(ratio[i], zeta[i])``."""
    ratio = np.atleast_1d(np.asarray(ratio, float))
    zeta = np.broadcast_to(np.asarray(zeta, float), ratio.shape)
    mats = [np.stack(x) for x in zip(*(sdof_matrices(z) for z in zeta), strict=True)]
    return modal.modal_response(*mats, ratio)


# --------------------------------------------------------------------------------------
# SDOF: the general engine against the SDOF references
# --------------------------------------------------------------------------------------
REF_RATIOS = (0.05, 0.3, 1.0, 2.5, 20.0, 200.0)
REF_ZETAS = (0.02, 0.5, 0.999, 1.001, 3.0)


def test_sdof_peaks_match_reference_integration():
    """Peaks of x'', x and z against tests/reference.py (DOP853) to 1e-9 relative."""
    rr, zz = np.meshgrid(REF_RATIOS, REF_ZETAS, indexing="ij")
    rr, zz = rr.ravel(), zz.ravel()
    m = sdof_modal(rr, zz)
    worst = 0.0
    for j, q in enumerate(SDOF_OUTPUTS[:3]):
        got = modal.output_extremes(m, j).peak
        for i in range(rr.size):
            want = reference.peak(q, float(rr[i]), float(zz[i]))
            err = abs(got[i] / want - 1.0)
            worst = max(worst, err)
            assert err < 1e-9, (q, rr[i], zz[i], got[i], want)
    assert worst > 0.0  # the comparison is not vacuous


# r over [0.05, 200], zeta over (0, 3] (exactly 1 excluded, its neighbours included).
CF_RATIOS = np.geomspace(0.05, 200.0, 41)
CF_ZETAS = np.array(
    [
        1e-3,
        0.01,
        0.05,
        0.2,
        0.5,
        1 / math.sqrt(2),
        0.9,
        0.99,
        0.999,
        0.9999,
        1.0001,
        1.001,
        1.01,
        1.2,
        2.0,
        3.0,
    ]
)


@functools.cache
def closed_form_grid():
    rr, zz = np.meshgrid(CF_RATIOS, CF_ZETAS, indexing="ij")
    rr, zz = rr.ravel(), zz.ravel()
    rng = np.random.default_rng(20240613)
    # and random points, log-uniform in r, uniform in zeta
    rr = np.concatenate([rr, np.exp(rng.uniform(math.log(0.05), math.log(200.0), 300))])
    zz = np.concatenate([zz, rng.uniform(1e-3, 3.0, 300)])
    return rr, zz


def test_sdof_peaks_match_closed_form():
    """The issue's requirement: SDOF closed form and the general method agree to 1e-10."""
    rr, zz = closed_form_grid()
    m = sdof_modal(rr, zz)
    exact = normalised_peaks(rr, zz, SDOF_OUTPUTS)
    for j, q in enumerate(SDOF_OUTPUTS):
        ext = modal.output_extremes(m, j)
        want = exact[q]
        err = np.abs(ext.peak / want.peak - 1.0)
        i = int(np.argmax(err))
        assert err[i] < 1e-10, (q, rr[i], zz[i], ext.peak[i], want.peak[i])
        # the split into primary and residual agrees too (relative to the peak)
        for part in ("primary", "residual"):
            e = np.abs(getattr(ext, part) - np.abs(getattr(want, part))) / want.peak
            i = int(np.argmax(e))
            assert e[i] < 1e-10, (q, part, rr[i], zz[i])


def test_sdof_peak_times_take_the_peak_value():
    """At its reported time (theta) the closed-form history takes the reported extreme."""
    rr, zz = closed_form_grid()
    rr, zz = rr[::7], zz[::7]
    m = sdof_modal(rr, zz)
    signal = {
        "acceleration": "x_dd",
        "displacement": "x",
        "relative_displacement": "z",
        "velocity": "x_d",
        "relative_velocity": "z_d",
    }
    for j, q in enumerate(SDOF_OUTPUTS):
        ext = modal.output_extremes(m, j)
        for i in range(rr.size):
            t = ext.peak_time[i]
            tau = t * rr[i] / TWO_PI
            val = normalised_response(float(rr[i]), float(zz[i]), np.array([tau]))[signal[q]][0]
            assert abs(abs(val) - ext.peak[i]) <= 1e-10 * ext.peak[i], (q, rr[i], zz[i])


# --------------------------------------------------------------------------------------
# Critical damping: A is defective
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize("r", [0.2, 1.0, 4.0, 50.0])
def test_critical_damping_has_no_modal_form(r):
    with pytest.raises(SimulationError):
        sdof_modal([r], [1.0])


@pytest.mark.parametrize("r", [0.2, 1.0, 4.0, 50.0])
def test_critical_damping_expm_matches_closed_form(r):
    a, b, c, d = sdof_matrices(1.0)
    tau = np.concatenate([[-0.5], np.linspace(0.0, 1.0, 61), np.linspace(1.0, 1.0 + 3 * r, 61)])
    got = modal.expm_response(a, b, c, d, r, TWO_PI * tau / r)
    want = normalised_response(r, 1.0, tau)
    for j, name in enumerate(("x_dd", "x", "z", "x_d", "z_d")):
        scale = np.max(np.abs(want[name]))
        err = np.max(np.abs(got[j] - want[name])) / scale
        assert err < 1e-10, (name, err)
    assert np.all(got[:, 0] == 0.0)  # at rest before the bump


def test_expm_matches_modal_form_for_diagonalisable_model():
    """The two evaluations of one (non-defective) model agree: quarter car, r = 3."""
    a, b, c, d = QuarterCar.from_ratios(zeta=0.3).matrices(normalised=True)
    theta = np.linspace(0.0, 6.0, 97)
    m = modal.modal_response(a[None], b[None], c[None], d[None], np.array([3.0]))
    got = modal.expm_response(a, b, c, d, 3.0, theta)
    want = modal.response(m, theta)[0]
    for j in range(c.shape[0]):
        scale = np.max(np.abs(want[j]))
        assert np.max(np.abs(got[j] - want[j])) <= 1e-10 * scale, j


# --------------------------------------------------------------------------------------
# Independent quarter-car reference (normalised: ms = 1, wn1 = 1, hb = 1)
# --------------------------------------------------------------------------------------
class QuarterCarReference:
    """DOP853 solution of the quarter car's equations of motion, written here.

    With ``ms = 1`` and ``wn1**2 = ks kt / ((ks + kt) ms) = 1``: ``ks = (1 + K)/K``,
    ``kt = 1 + K``, ``mu = M``, ``cs = 2 zeta sqrt(ks)``. Outputs in the package's order:
    ``xs, xs', xs'', xu, xu', xu'', xs - xu, xu - y, y - xu``.
    """

    def __init__(
        self,
        r: float,
        zeta: float,
        mass_ratio: float = 0.1,
        stiffness_ratio: float = 10.0,
        n_after: float = 8.0,
    ) -> None:
        k = stiffness_ratio
        self.r = r
        self.ks, self.kt, self.mu = (1.0 + k) / k, 1.0 + k, mass_ratio
        self.cs = 2.0 * zeta * math.sqrt(self.ks)
        self.end = TWO_PI / r
        w_hop = math.sqrt((self.ks + self.kt) / self.mu)
        step = TWO_PI / max(w_hop, r, 1.0) / 16.0
        self.on = solve_ivp(
            lambda t, s: self.rhs(t, s, True), (0.0, self.end), [0.0] * 4, max_step=step, **ODE
        )
        self.stop = self.end + n_after * TWO_PI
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
            return 0.5 * (1.0 - np.cos(self.r * t)), 0.5 * self.r * np.sin(self.r * t)
        return 0.0 * t, 0.0 * t

    def accelerations(self, s, y):
        xs, vs, xu, vu = s
        f_susp = self.ks * (xs - xu) + self.cs * (vs - vu)
        return -f_susp, (f_susp + self.kt * (y - xu)) / self.mu

    def rhs(self, t, s, on):
        y, _ = self.road(t, on)
        a_s, a_u = self.accelerations(s, y)
        return [s[1], a_s, s[3], a_u]

    def outputs(self, theta) -> np.ndarray:
        """All nine outputs at ``theta`` (1-D), shape ``(9, len(theta))``; zero before 0."""
        theta = np.atleast_1d(np.asarray(theta, float))
        out = np.zeros((9, theta.size))
        for sol, mask, on in (
            (self.on, (theta >= 0) & (theta <= self.end), True),
            (self.off, theta > self.end, False),
        ):
            if not mask.any():
                continue
            th = theta[mask]
            s = sol.sol(th)
            y, _ = self.road(th, on)
            a_s, a_u = self.accelerations(s, y)
            xs, vs, xu, vu = s
            out[:, mask] = [xs, vs, a_s, xu, vu, a_u, xs - xu, xu - y, y - xu]
        return out

    def extremes(self, j: int, lo: float, hi: float, n: int = 4001) -> tuple[float, float]:
        """Refined ``(max, min)`` of output ``j`` on ``[lo, hi]`` (within one piece)."""
        th = np.linspace(lo, hi, n)
        q = self.outputs(th)[j]
        res = []
        for sign in (1.0, -1.0):
            v = sign * q
            best = float(v.max())
            padded = np.concatenate([[-np.inf], v, [-np.inf]])
            local = (padded[1:-1] >= padded[:-2]) & (padded[1:-1] >= padded[2:])
            for i in np.flatnonzero(local & (v >= best - 0.01 * abs(best))):
                a, b = th[max(i - 1, 0)], th[min(i + 1, n - 1)]
                out = minimize_scalar(
                    lambda t, sign=sign: -sign * self.outputs([t])[j][0],
                    bounds=(a, b),
                    method="bounded",
                    options={"xatol": 1e-13},
                )
                best = max(best, -float(out.fun))
            res.append(sign * best)
        return res[0], res[1]


@functools.cache
def qc_reference(
    r: float, zeta: float, mass_ratio: float = 0.1, stiffness_ratio: float = 10.0
) -> QuarterCarReference:
    return QuarterCarReference(r, zeta, mass_ratio, stiffness_ratio)


def qc_modal(r: float, zeta: float, mass_ratio: float = 0.1, stiffness_ratio: float = 10.0):
    car = QuarterCar.from_ratios(zeta=zeta, mass_ratio=mass_ratio, stiffness_ratio=stiffness_ratio)
    a, b, c, d = car.matrices(normalised=True)
    return modal.modal_response(a[None], b[None], c[None], d[None], np.array([r]))


QC_CASES = [(0.3, 0.2), (1.0, 0.05), (1.0, 0.4), (3.0, 1.0), (11.0, 0.2), (40.0, 0.3)]


@pytest.mark.parametrize(("r", "zeta"), QC_CASES)
def test_quarter_car_response_matches_integration(r, zeta):
    ref = qc_reference(r, zeta)
    theta = np.concatenate(
        [[-1.0, -1e-9], np.linspace(0.0, ref.end, 301), np.linspace(ref.end, ref.stop, 801)[1:]]
    )
    got = modal.response(qc_modal(r, zeta), theta)[0]
    want = ref.outputs(theta)
    assert got.shape == want.shape == (9, theta.size)
    for j in range(9):
        scale = np.max(np.abs(want[j]))
        err = np.max(np.abs(got[j] - want[j])) / scale
        assert err < 1e-9, (j, err)
    assert np.all(got[:, :2] == 0.0)


def test_response_is_vectorised_over_points():
    """Several points at once give the same histories as one at a time."""
    cases = [(0.5, 0.1), (2.0, 0.3), (13.0, 0.6)]
    mats = [QuarterCar.from_ratios(zeta=z).matrices(normalised=True) for _, z in cases]
    a, b, c, d = (np.stack(x) for x in zip(*mats, strict=True))
    ratio = np.array([r for r, _ in cases])
    theta = np.linspace(-0.5, 20.0, 400)
    together = modal.response(modal.modal_response(a, b, c, d, ratio), theta)
    ext = modal.output_extremes(modal.modal_response(a, b, c, d, ratio), 2)
    for i, (r, z) in enumerate(cases):
        alone = modal.response(qc_modal(r, z), theta)[0]
        np.testing.assert_allclose(together[i], alone, rtol=1e-13, atol=1e-13)
        one = modal.output_extremes(qc_modal(r, z), 2)
        assert ext.peak[i] == pytest.approx(one.peak[0], rel=1e-13)


# --------------------------------------------------------------------------------------
# output_extremes
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize(("r", "zeta"), QC_CASES)
def test_output_extremes_quarter_car(r, zeta):
    ref = qc_reference(r, zeta)
    m = qc_modal(r, zeta)
    theta = np.concatenate(
        [np.linspace(0.0, ref.end, 20001), np.linspace(ref.end, ref.stop, 40001)[1:]]
    )
    hist = modal.response(m, theta)[0]
    on = theta <= ref.end
    for j in range(9):
        ext = modal.output_extremes(m, j)
        q = hist[j]
        scale = float(ext.peak[0])
        # bounds the exact engine's own dense sample
        assert scale >= np.max(np.abs(q)) * (1 - 1e-13), j
        assert ext.primary_max[0] >= q[on].max() - 1e-13 * scale, j
        assert ext.primary_min[0] <= q[on].min() + 1e-13 * scale, j
        assert ext.residual_max[0] >= q[~on].max() - 1e-13 * scale, j
        assert ext.residual_min[0] <= q[~on].min() + 1e-13 * scale, j
        # matches the refined maxima of the independent integration
        pmax, pmin = ref.extremes(j, 0.0, ref.end)
        rmax, rmin = ref.extremes(j, ref.end, ref.stop, 8001)
        for got, want in (
            (ext.primary_max, pmax),
            (ext.primary_min, pmin),
            (ext.residual_max, rmax),
            (ext.residual_min, rmin),
        ):
            assert abs(got[0] - want) <= 1e-8 * scale, (j, got[0], want)
        want_peak = max(abs(pmax), abs(pmin), abs(rmax), abs(rmin))
        assert abs(scale - want_peak) <= 1e-8 * want_peak, j
        # times: primary within the bump, residual after it, each taking its value
        for t in (ext.primary_max_time, ext.primary_min_time):
            assert 0.0 <= t[0] <= ref.end, j
        for t in (ext.residual_max_time, ext.residual_min_time):
            assert t[0] >= ref.end, j
        times = [
            ext.primary_max_time[0],
            ext.primary_min_time[0],
            ext.residual_max_time[0],
            ext.residual_min_time[0],
        ]
        values = [ext.primary_max[0], ext.primary_min[0], ext.residual_max[0], ext.residual_min[0]]
        for t, val in zip(times, values, strict=True):
            assert abs(ref.outputs([t])[j][0] - val) <= 1e-8 * scale, (j, t)
        assert abs(abs(ref.outputs([ext.peak_time[0]])[j][0]) - scale) <= 1e-8 * scale, j
        assert ext.primary[0] == max(abs(ext.primary_max[0]), abs(ext.primary_min[0]))
        assert ext.residual[0] == max(abs(ext.residual_max[0]), abs(ext.residual_min[0]))


def sdof_end_state(r: float, zeta: float) -> tuple[float, float]:
    """``(z, z')`` at the bump's end from an integration of ``z'' + 2 zeta z' + z = -y''``."""

    def rhs(t, s):
        return [s[1], -0.5 * r**2 * math.cos(r * t) - 2 * zeta * s[1] - s[0]]

    sol = solve_ivp(rhs, (0.0, TWO_PI / r), [0.0, 0.0], max_step=0.05, **ODE)
    return float(sol.y[0, -1]), float(sol.y[1, -1])


@pytest.mark.parametrize("r", [0.13, 0.3, 0.7, 1.5, 3.0, 10.0, 200.0])
def test_undamped_residual_amplitude(r):
    # zeta = 0 after the bump: z'' + z = 0, z = z1 cos(s) + v1 sin(s): amplitude
    # sqrt(z1^2 + v1^2) for z, x = z, x'' = -z, and x' = z' (same amplitude).
    z1, v1 = sdof_end_state(r, 0.0)
    amplitude = math.hypot(z1, v1)
    m = sdof_modal([r], [0.0])
    for j, q in enumerate(SDOF_OUTPUTS):
        ext = modal.output_extremes(m, j)
        assert ext.residual[0] == pytest.approx(amplitude, rel=1e-9), q
        assert ext.residual_max[0] == pytest.approx(amplitude, rel=1e-9), q
        assert ext.residual_min[0] == pytest.approx(-amplitude, rel=1e-9), q
        # undamped: the times are undefined
        assert np.isnan(ext.residual_max_time[0]) and np.isnan(ext.residual_min_time[0])


@pytest.mark.parametrize("n", [2, 5])
def test_undamped_no_residual_after_whole_periods(n):
    # r = 1/n: the bump lasts n natural periods and leaves the SDOF at rest
    m = sdof_modal([1.0 / n], [0.0])
    for j in range(5):
        ext = modal.output_extremes(m, j)
        assert ext.residual[0] <= 1e-12 * ext.primary[0]


def test_undamped_resonance_is_a_simulation_error():
    """r = 1, zeta = 0: the input resonates with the undamped mode (documented error)."""
    with pytest.raises(SimulationError):
        sdof_modal([1.0], [0.0])


def test_undamped_quarter_car_residual_bounds_long_sample():
    """cs = 0: two undamped modes; the residual is the supremum of the modal sum."""
    r = 2.0
    m = qc_modal(r, 0.0)
    a, _, c, _ = QuarterCar.from_ratios(zeta=0.0).matrices(normalised=True)
    ref = QuarterCarReference(r, 0.0, n_after=30.0)
    theta = np.linspace(ref.end, ref.stop, 60001)
    want = ref.outputs(theta)
    _, vec = np.linalg.eig(a)
    coef = np.linalg.solve(vec, ref.on.y[:, -1])  # modal amplitudes at the bump's end
    for j in (0, 2, 6, 8):
        ext = modal.output_extremes(m, j)
        assert ext.residual_max[0] >= want[j].max() * (1 - 1e-9), j
        assert ext.residual_min[0] <= want[j].min() * (1 - 1e-9), j
        # the supremum is the sum of the modes' amplitudes, from the independent
        # solution's state at the bump's end (after the bump q = C x)
        sup = float(np.sum(np.abs(c[j] @ vec * coef)))
        assert ext.residual_max[0] == pytest.approx(sup, rel=1e-9), j
        assert ext.residual_min[0] == pytest.approx(-sup, rel=1e-9), j
