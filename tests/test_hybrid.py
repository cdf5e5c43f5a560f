"""The hybrid layer (switching dampers solved segment by segment) against independent
references: the linear closed forms, a resonant closed form, an energy balance and this
file's own event-restarted DOP853 integration of the equations of motion.

The reference integrator below uses nothing from ``suspension_ctrl``: each damper is
given by its breakpoints and the slope of each region, the regions' affine forces come
from integrating the slopes from zero, and the equations of motion are written here.
"""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from suspension_ctrl import hybrid
from suspension_ctrl.analysis.quarter_car import quarter_car_spectrum
from suspension_ctrl.cli import main
from suspension_ctrl.engine import closed_form
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import VersedSineBump

TWO_PI = 2.0 * math.pi
RTOL, ATOL = 1e-11, 1e-13
SDOF_NAMES = ("relative_displacement", "relative_velocity", "acceleration", "displacement",
              "velocity", "damper_force")
SPECTRUM_KEYS = {"model", "damper", "method", "ratio", "zeta", "alpha", "peak_acceleration",
                 "peak_displacement", "peak_relative_displacement"}
THESIS_LIKE = ((-0.25, 0.0, 0.35), (0.08, 0.39, 1.04, 0.31))


# --- reference: damper laws ----------------------------------------------------------


def piecewise_law(edges, slopes):
    """``(edges, slopes, intercepts)`` of the continuous law ``f(v) = int_0^v c(s) ds``."""
    edges = tuple(float(e) for e in edges)
    slopes = tuple(float(s) for s in slopes)
    bounds = (-math.inf, *edges, math.inf)

    def force(vel):
        lo, hi = sorted((0.0, vel))
        total = sum(s * max(min(hi, b) - max(lo, a), 0.0)
                    for s, a, b in zip(slopes, bounds[:-1], bounds[1:], strict=True))
        return total if vel >= 0 else -total

    intercepts = []
    for k, s in enumerate(slopes):
        a, b = bounds[k], bounds[k + 1]
        if math.isfinite(a) and math.isfinite(b):
            p = 0.5 * (a + b)
        elif math.isfinite(b):
            p = b - 1.0
        elif math.isfinite(a):
            p = a + 1.0
        else:
            p = 1.0
        intercepts.append(force(p) - s * p)
    return edges, slopes, tuple(intercepts)


def jounce_rebound_laws(rebound, alpha):
    law = piecewise_law((0.0,), (alpha * rebound, rebound))
    return {"during": law, "after": law}


def switched_laws(after, alpha):
    return {"during": piecewise_law((), (alpha * after,)), "after": piecewise_law((), (after,))}


# --- reference: event-restarted DOP853 -----------------------------------------------


def hybrid_ivp(rhs, vel, laws, t_bump, t_stop, n):
    """Integrate ``x' = rhs(t, x, on, slope, intercept)`` region by region.

    Each run holds one region's affine force and stops at a terminal event where the
    relative velocity ``vel(x)`` leaves the region (the lower breakpoint crossed
    downwards, the upper one upwards); the next run starts there in the neighbouring
    region. The bump's end closes the first phase. The motion starts with ``v = 0``
    moving into ``v < 0``. Returns the pieces ``(t0, t1, dense, on, slope, intercept)``
    and the event times.
    """
    x = np.zeros(n)
    t = 0.0
    pieces, switches = [], []
    k = int(np.searchsorted(np.asarray(laws["during"][0], float), 0.0, side="left"))
    for phase, stop in (("during", t_bump), ("after", t_stop)):
        edges, slopes, intercepts = laws[phase]
        if phase == "after":
            k = int(np.searchsorted(np.asarray(edges, float), vel(x), side="right"))
        while t < stop:
            events, steps = [], []
            if k > 0:
                def lower(tt, xx, *_, e=edges[k - 1]):
                    return vel(xx) - e
                lower.terminal, lower.direction = True, -1
                events.append(lower)
                steps.append(-1)
            if k < len(edges):
                def upper(tt, xx, *_, e=edges[k]):
                    return vel(xx) - e
                upper.terminal, upper.direction = True, 1
                events.append(upper)
                steps.append(1)
            on = phase == "during"
            sol = solve_ivp(rhs, (t, stop), x, method="DOP853", rtol=RTOL, atol=ATOL,
                            events=events or None, dense_output=True,
                            args=(on, slopes[k], intercepts[k]))
            assert sol.status >= 0, sol.message
            end = float(sol.t[-1])
            pieces.append((t, end, sol.sol, on, slopes[k], intercepts[k]))
            if sol.status == 1:
                i = next(j for j, te in enumerate(sol.t_events) if te.size)
                x = sol.y_events[i][0]
                k += steps[i]
                switches.append(end)
            else:
                x = sol.y[:, -1]
            t = end
    return pieces, np.array(switches)


def history(pieces, t, outputs):
    """Outputs ``outputs(t, states, on, slope, intercept)`` of the pieces at times ``t``."""
    t = np.asarray(t, float)
    res = None
    for a, b, dense, on, s, c in pieces:
        sel = (t >= a) & (t <= b)
        if not sel.any():
            continue
        vals = outputs(t[sel], dense(t[sel]), on, s, c)
        if res is None:
            res = {key: np.full(t.size, np.nan) for key in vals}
        for key, val in vals.items():
            res[key][sel] = val
    assert res is not None and not any(np.isnan(val).any() for val in res.values())
    return res


def ref_peaks(pieces, outputs, names, samples=400):
    """``max |q|`` over all pieces: dense samples, the best refined by a bounded search."""
    best = dict.fromkeys(names, 0.0)
    for a, b, dense, on, s, c in pieces:
        tt = np.linspace(a, b, samples + 1)
        vals = outputs(tt, dense(tt), on, s, c)
        for q in names:
            mag = np.abs(vals[q])
            i = int(np.argmax(mag))
            lo, hi = tt[max(i - 1, 0)], tt[min(i + 1, samples)]

            def neg(t, q=q, dense=dense, on=on, s=s, c=c):
                arr = np.array([t])
                return -abs(float(outputs(arr, dense(arr), on, s, c)[q][0]))

            opt = minimize_scalar(neg, bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-14 * max(1.0, abs(hi))})
            best[q] = max(best[q], float(mag[i]), -float(opt.fun))
    return best


# --- reference: equations of motion --------------------------------------------------


def sdof_model(r):
    """Normalised SDOF ``z'' = -z - 2 f - y''``, ``f = slope z' + intercept``, states
    ``(z, z')``."""

    def rhs(t, x, on, s, c):
        f = s * x[1] + c
        ydd = 0.5 * r * r * math.cos(r * t) if on else 0.0
        return [x[1], -x[0] - 2.0 * f - ydd]

    def outputs(t, st, on, s, c):
        z, zd = st
        f = s * zd + c
        y = 0.5 * (1.0 - np.cos(r * t)) * on
        yd = 0.5 * r * np.sin(r * t) * on
        return {"relative_displacement": z, "relative_velocity": zd, "acceleration": -z - 2 * f,
                "displacement": z + y, "velocity": zd + yd, "damper_force": 2 * f}

    return rhs, (lambda x: x[1]), outputs


def qc_model(r, mr, kr):
    """Normalised quarter car, ``ms = 1``, ``wn1 = 1``, states ``(xs, xs', xu, xu')``."""
    ks = (1.0 + kr) / kr
    kt, mu = kr * ks, mr
    cc = 2.0 * math.sqrt(ks)

    def rhs(t, x, on, s, c):
        y = 0.5 * (1.0 - math.cos(r * t)) if on else 0.0
        f = cc * (s * (x[1] - x[3]) + c)
        return [x[1], -ks * (x[0] - x[2]) - f, x[3],
                (ks * (x[0] - x[2]) + f - kt * (x[2] - y)) / mu]

    def outputs(t, st, on, s, c):
        xs, xsd, xu, xud = st
        y = 0.5 * (1.0 - np.cos(r * t)) * on
        f = cc * (s * (xsd - xud) + c)
        return {"xs": xs, "xs_dot": xsd, "xs_ddot": -ks * (xs - xu) - f, "xu": xu,
                "xu_dot": xud, "xu_ddot": (ks * (xs - xu) + f - kt * (xu - y)) / mu,
                "suspension_travel": xs - xu, "tyre_deflection": xu - y,
                "tyre_force": y - xu}

    return rhs, (lambda x: x[1] - x[3]), outputs


def si_sdof_model(mass, stiffness, height, omega):
    """SI SDOF ``m z'' = -k z - F(z') - m y''``, ``F = slope z' + intercept`` [N]."""

    def rhs(t, x, on, s, c):
        force = s * x[1] + c
        ydd = 0.5 * height * omega**2 * math.cos(omega * t) if on else 0.0
        return [x[1], (-stiffness * x[0] - force) / mass - ydd]

    def outputs(t, st, on, s, c):
        z, zd = st
        force = s * zd + c
        y = 0.5 * height * (1.0 - np.cos(omega * t)) * on
        yd = 0.5 * height * omega * np.sin(omega * t) * on
        return {"relative_displacement": z, "relative_velocity": zd,
                "acceleration": (-stiffness * z - force) / mass, "displacement": z + y,
                "velocity": zd + yd, "damper_force": force}

    return rhs, (lambda x: x[1]), outputs


def sdof_reference(laws, r, tau_stop):
    """Reference SDOF run a little beyond ``tau_stop`` (so an event at it is found)."""
    rhs, vel, outputs = sdof_model(r)
    th_b = TWO_PI / r
    pieces, switches = hybrid_ivp(rhs, vel, laws, th_b, (tau_stop + 1e-6) * th_b, 2)
    return pieces, switches / th_b, outputs, th_b


def upto(times, stop):
    """The times at or before ``stop`` (with a margin for the reference's event error)."""
    return times[times <= stop + 1e-8]


def covered(res):
    """End of the last exact segment, in ``t/tp``."""
    return res.segments[-1].end * res.ratio / TWO_PI


def relative_errors(got, ref, names):
    return {q: float(np.max(np.abs(got[q] - ref[q])) / max(np.max(np.abs(ref[q])), 1.0))
            for q in names}


# --- 1. alpha = 1 is the linear damper ------------------------------------------------


@pytest.mark.parametrize("ratio", [0.3, 1.0, 3.0, 10.0, 30.0])
@pytest.mark.parametrize("zeta", [0.05, 0.3, 0.9, 2.0])
def test_alpha_one_is_the_linear_closed_form(ratio, zeta):
    expected = closed_form.normalised_peaks(ratio, zeta)
    plant = hybrid.sdof_plant()
    for damper in (hybrid.JounceRebound(zeta, 1.0), hybrid.SwitchedAtBump(zeta, 1.0)):
        peaks = hybrid.simulate(plant, damper, ratio).peaks
        for q in ("acceleration", "relative_displacement", "displacement"):
            assert peaks[q] == pytest.approx(float(expected[q].peak), rel=1e-12, abs=0), (
                damper, q)


QC_ALPHA_ONE = [
    (1.0, 0.3, 0.1, 10.0),
    (2.0, 0.5, 0.1, 10.0),
    (10.0, 0.3, 0.1, 10.0),
    (2.0, 0.3, 0.15, 6.0),
    (0.5, 0.1, 0.1, 10.0),
]


@pytest.mark.parametrize(("ratio", "zeta", "mass_ratio", "stiffness_ratio"), QC_ALPHA_ONE)
def test_alpha_one_quarter_car_is_the_linear_spectrum(ratio, zeta, mass_ratio,
                                                      stiffness_ratio):
    ds = quarter_car_spectrum([ratio], [zeta], mass_ratio, stiffness_ratio).dataset
    plant = hybrid.quarter_car_plant(mass_ratio, stiffness_ratio)
    for damper in (hybrid.JounceRebound(zeta, 1.0), hybrid.SwitchedAtBump(zeta, 1.0)):
        peaks = hybrid.simulate(plant, damper, ratio).peaks
        for var, out in (("peak_acceleration", "xs_ddot"),
                         ("peak_relative_displacement", "suspension_travel")):
            expected = float(ds[var].values.ravel()[0])
            assert peaks[out] == pytest.approx(expected, rel=1e-12, abs=0), (damper, out)


# --- 2. the event function at every switch -------------------------------------------


SWITCH_CASES = [
    (hybrid.JounceRebound(0.3, 0.5), (0.0,), 1.0),
    (hybrid.JounceRebound(0.3, 0.5), (0.0,), 10.0),
    (hybrid.JounceRebound(0.3, 0.0), (0.0,), 3.0),
    (hybrid.PiecewiseLinearDamper(*THESIS_LIKE), THESIS_LIKE[0], 1.0),
    (hybrid.PiecewiseLinearDamper(*THESIS_LIKE), THESIS_LIKE[0], 3.0),
    (hybrid.PiecewiseLinearDamper(*THESIS_LIKE), THESIS_LIKE[0], 10.0),
]


@pytest.mark.parametrize(("damper", "edges", "ratio"), SWITCH_CASES)
def test_switches_lie_on_breakpoints_and_cross_them(damper, edges, ratio):
    res = hybrid.simulate(hybrid.sdof_plant(), damper, ratio, until=1.0 + 3.0 * ratio)
    ts = res.switch_times
    assert ts.size >= 2 and ts.size == res.switch_residuals.size
    assert np.max(np.abs(res.switch_residuals)) <= 1e-12
    assert np.all(np.diff(ts) > 0)
    edges = np.asarray(edges)
    vel = res.evaluate(ts)["relative_velocity"]
    nearest = edges[np.argmin(np.abs(vel[:, None] - edges[None, :]), axis=1)]
    assert np.max(np.abs(vel - nearest)) <= 1e-10
    if len(edges) > 1:
        assert len(set(nearest.tolist())) > 1  # several breakpoints are crossed
    delta = 1e-6
    inside = ts + delta <= res.run_end  # the run may stop at its last switch
    assert inside.sum() >= 2
    ts, nearest = ts[inside], nearest[inside]
    before = res.evaluate(ts - delta)["relative_velocity"] - nearest
    after = res.evaluate(ts + delta)["relative_velocity"] - nearest
    assert np.all(before * after < 0)


def test_quarter_car_switches_cross_breakpoints():
    res = hybrid.simulate(hybrid.quarter_car_plant(0.1, 10.0), hybrid.JounceRebound(0.3, 0.5),
                          5.0, until=4.0)
    ts = res.switch_times
    delta = 1e-6 * np.maximum(ts, 1e-3)
    ts, delta = ts[ts + delta <= res.run_end], delta[ts + delta <= res.run_end]
    assert ts.size >= 3
    before = res.evaluate(ts - delta)["xs_dot"] - res.evaluate(ts - delta)["xu_dot"]
    after = res.evaluate(ts + delta)["xs_dot"] - res.evaluate(ts + delta)["xu_dot"]
    assert np.all(before * after < 0)
    for a, b in zip(res.segments[:-1], res.segments[1:], strict=True):
        assert a.phase != b.phase or a.region != b.region


# --- 3. exact segments against the event-restarted DOP853 ----------------------------


SDOF_IVP_CASES = [
    (kind, c, alpha, r)
    for kind, c, alpha in (("jounce-rebound", 0.3, 0.0), ("jounce-rebound", 0.3, 0.5),
                           ("switched", 0.3, 0.0))
    for r in (10.0, 1.0, 0.5)
]


def _damper_and_laws(kind, c, alpha):
    if kind == "jounce-rebound":
        return hybrid.JounceRebound(c, alpha), jounce_rebound_laws(c, alpha)
    return hybrid.SwitchedAtBump(c, alpha), switched_laws(c, alpha)


@pytest.mark.parametrize(("kind", "c", "alpha", "ratio"), SDOF_IVP_CASES)
def test_sdof_time_history_matches_event_driven_ivp(kind, c, alpha, ratio):
    damper, laws = _damper_and_laws(kind, c, alpha)
    res = hybrid.simulate(hybrid.sdof_plant(), damper, ratio)
    tau_stop = min(1.0 + 3.0 * ratio, covered(res))
    assert tau_stop > 1.0
    pieces, switches, outputs, th_b = sdof_reference(laws, ratio, tau_stop)
    tau = np.linspace(0.0, tau_stop, 201)
    ref = history(pieces, tau * th_b, outputs)
    errs = relative_errors(res.evaluate(tau), ref, SDOF_NAMES)
    assert max(errs.values()) <= 1e-8, errs
    got_sw, ref_sw = upto(res.switch_times, tau_stop), upto(switches, tau_stop)
    assert got_sw.size == ref_sw.size
    if ref_sw.size:
        assert np.max(np.abs(got_sw - ref_sw)) <= 1e-8


def test_evaluate_is_the_response_three_periods_after_the_bump():
    ratio = 10.0
    tau_stop = 1.0 + 3.0 * ratio
    res = hybrid.simulate(hybrid.sdof_plant(), hybrid.JounceRebound(0.3, 0.5), ratio,
                          until=tau_stop)
    assert res.run_end >= tau_stop
    pieces, _, outputs, th_b = sdof_reference(jounce_rebound_laws(0.3, 0.5), ratio, tau_stop)
    tau = np.linspace(0.0, tau_stop, 201)
    errs = relative_errors(res.evaluate(tau), history(pieces, tau * th_b, outputs), SDOF_NAMES)
    assert max(errs.values()) <= 1e-8, errs


QC_NAMES = ("xs", "xs_dot", "xs_ddot", "xu", "xu_dot", "xu_ddot", "suspension_travel",
            "tyre_deflection", "tyre_force")


def _quarter_car_case():
    ratio, mr, kr = 5.0, 0.1, 10.0
    res = hybrid.simulate(hybrid.quarter_car_plant(mr, kr), hybrid.JounceRebound(0.3, 0.5),
                          ratio)
    rhs, vel, outputs = qc_model(ratio, mr, kr)
    th_b = TWO_PI / ratio
    tau_stop = min(1.0 + 3.0 * ratio, covered(res))
    pieces, switches = hybrid_ivp(rhs, vel, jounce_rebound_laws(0.3, 0.5), th_b,
                                  (tau_stop + 1e-6) * th_b, 4)
    return res, pieces, switches / th_b, outputs, th_b, tau_stop


def test_quarter_car_time_history_matches_event_driven_ivp():
    res, pieces, switches, outputs, th_b, tau_stop = _quarter_car_case()
    assert tau_stop > 1.0
    tau = np.linspace(0.0, tau_stop, 201)
    errs = relative_errors(res.evaluate(tau), history(pieces, tau * th_b, outputs), QC_NAMES)
    assert max(errs.values()) <= 1e-8, errs
    # every switch of the reference is among the reported ones
    ref_sw = upto(switches, tau_stop)
    assert ref_sw.size >= 3
    gap = np.min(np.abs(res.switch_times[None, :] - ref_sw[:, None]), axis=1)
    assert np.max(gap) <= 1e-8


def test_quarter_car_switch_times_match_event_driven_ivp():
    res, _, switches, _, _, tau_stop = _quarter_car_case()
    got, ref = upto(res.switch_times, tau_stop), upto(switches, tau_stop)
    assert got.size == ref.size
    assert np.max(np.abs(got - ref)) <= 1e-8


# --- 4. energy balance across switches ------------------------------------------------


def _gauss_integral(res, ratio, a, b, nodes=40):
    """``int_a^b (-2 f z' - y'' z') dtheta`` by Gauss-Legendre on sub-intervals of ``[a, b]``."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    th_b = TWO_PI / ratio
    h = min(0.5, th_b / 8.0)
    k = max(int(math.ceil((b - a) / h)), 1)
    edges = np.linspace(a, b, k + 1)
    mid, half = 0.5 * (edges[1:] + edges[:-1]), 0.5 * (edges[1:] - edges[:-1])
    th = (mid[:, None] + half[:, None] * x[None, :]).ravel()
    ww = (half[:, None] * w[None, :]).ravel()
    out = res.evaluate(th / th_b)
    zd = out["relative_velocity"]
    ydd = np.where(th <= th_b, 0.5 * ratio**2 * np.cos(ratio * th), 0.0)
    return float(np.sum(ww * (-out["damper_force"] * zd - ydd * zd)))


MANY_BREAKPOINTS = ((-0.02, -0.01, 0.0, 0.01, 0.02), (0.01, 0.02, 0.03, 0.05, 0.1, 0.2))


@pytest.mark.parametrize(("damper", "ratio", "min_switches"), [
    (hybrid.JounceRebound(0.3, 0.0), 3.0, 3),
    (hybrid.JounceRebound(0.05, 0.0), 0.1, 15),
    (hybrid.PiecewiseLinearDamper(*MANY_BREAKPOINTS), 0.2, 25),
    (hybrid.PiecewiseLinearDamper(*THESIS_LIKE), 3.0, 5),
    (hybrid.SwitchedAtBump(0.3, 0.2), 2.0, 0),
])
def test_energy_balance_across_switches(damper, ratio, min_switches):
    res = hybrid.simulate(hybrid.sdof_plant(), damper, ratio)
    th_b = TWO_PI / ratio
    breaks = sorted({0.0, th_b, *(s.start for s in res.segments), res.segments[-1].end})
    breaks = [t for t in breaks if t <= res.segments[-1].end]
    assert res.switch_times.size >= min_switches
    checks = sorted({breaks[len(breaks) // 4], breaks[len(breaks) // 2], th_b,
                     0.5 * (breaks[-2] + breaks[-1]), breaks[-1]})
    total, last = 0.0, 0.0
    energy_scale = 0.0
    worst = 0.0
    for t_check in checks:
        for a, b in zip(breaks[:-1], breaks[1:], strict=True):
            lo, hi = max(a, last), min(b, t_check)
            if hi > lo:
                total += _gauss_integral(res, ratio, lo, hi)
        last = t_check
        out = res.evaluate(np.array([t_check / th_b]))
        stored = 0.5 * (out["relative_velocity"][0] ** 2 + out["relative_displacement"][0] ** 2)
        energy_scale = max(energy_scale, stored)
        worst = max(worst, abs(stored - total))
    assert energy_scale > 0.0
    assert worst <= 1e-9 * energy_scale


# --- 5. chattering --------------------------------------------------------------------


def test_dry_friction_chatters_and_is_detected_quickly():
    damper = hybrid.PiecewiseLinearDamper((0.0,), (0.3, 0.3), friction=0.5)
    start = time.perf_counter()
    with pytest.raises(hybrid.ChatteringError) as info:
        hybrid.simulate(hybrid.sdof_plant(), damper, 10.0)
    assert time.perf_counter() - start < 5.0
    assert isinstance(info.value, SimulationError)
    assert "breakpoint" in str(info.value)


def test_large_friction_is_held_from_the_start():
    damper = hybrid.PiecewiseLinearDamper((0.0,), (0.3, 0.3), friction=30.0)
    with pytest.raises(hybrid.ChatteringError, match="theta = 0 "):
        hybrid.simulate(hybrid.sdof_plant(), damper, 10.0)


def test_small_friction_runs_and_matches_the_ivp():
    damper = hybrid.PiecewiseLinearDamper((0.0,), (0.3, 0.3), friction=0.01)
    ratio = 10.0
    res = hybrid.simulate(hybrid.sdof_plant(), damper, ratio)
    # f = 0.3 v + 0.01 sign(v)
    law = ((0.0,), (0.3, 0.3), (-0.01, 0.01))
    tau_stop = min(1.0 + 3.0 * ratio, covered(res))
    pieces, switches, outputs, th_b = sdof_reference({"during": law, "after": law}, ratio,
                                                     tau_stop)
    tau = np.linspace(0.0, tau_stop, 201)
    errs = relative_errors(res.evaluate(tau), history(pieces, tau * th_b, outputs), SDOF_NAMES)
    assert max(errs.values()) <= 1e-8, errs
    assert upto(res.switch_times, tau_stop).size == upto(switches, tau_stop).size >= 1


# --- 6. defective and resonant modes ---------------------------------------------------


@pytest.mark.parametrize("ratio", [1.0, 10.0])
def test_critically_damped_jounce_matches_ivp(ratio):
    damper = hybrid.JounceRebound(0.5, 2.0)
    assert damper.jounce == 1.0
    res = hybrid.simulate(hybrid.sdof_plant(), damper, ratio)
    assert any(m.endswith("jounce") for m in res.modes)
    tau_stop = min(1.0 + 3.0 * ratio, covered(res))
    pieces, switches, outputs, th_b = sdof_reference(jounce_rebound_laws(0.5, 2.0), ratio,
                                                     tau_stop)
    tau = np.linspace(0.0, tau_stop, 201)
    errs = relative_errors(res.evaluate(tau), history(pieces, tau * th_b, outputs), SDOF_NAMES)
    assert max(errs.values()) <= 1e-8, errs
    got_sw, ref_sw = upto(res.switch_times, tau_stop), upto(switches, tau_stop)
    assert got_sw.size == ref_sw.size >= 1
    assert np.max(np.abs(got_sw - ref_sw)) <= 1e-8


def test_resonant_undamped_bump_closed_form_then_ivp():
    th = sp.symbols("theta")
    z_expr = -th / 4 * sp.sin(th)
    assert sp.simplify(sp.diff(z_expr, th, 2) + z_expr + sp.cos(th) / 2) == 0
    assert z_expr.subs(th, 0) == 0 and sp.diff(z_expr, th).subs(th, 0) == 0
    z_f = sp.lambdify(th, z_expr, "numpy")
    zd_f = sp.lambdify(th, sp.diff(z_expr, th), "numpy")

    res = hybrid.simulate(hybrid.sdof_plant(), hybrid.SwitchedAtBump(0.3, 0.0), 1.0)
    assert res.modes[0] == "during: on bump"
    tau = np.linspace(0.0, 1.0, 101)[:-1]
    t = TWO_PI * tau
    z, zd = z_f(t), zd_f(t)
    y, yd = 0.5 * (1 - np.cos(t)), 0.5 * np.sin(t)
    expected = {"relative_displacement": z, "relative_velocity": zd, "acceleration": -z,
                "displacement": z + y, "velocity": zd + yd}
    got = res.evaluate(tau)
    for q, val in expected.items():
        assert np.max(np.abs(got[q] - val)) <= 1e-12 * math.pi, q
    # at the bump's end the damping 0.3 sets in: x'' = -z - 0.6 z' with z = 0, z' = -pi/2
    assert res.evaluate(np.array([1.0]))["acceleration"][0] == pytest.approx(
        0.6 * math.pi / 2, rel=1e-12)
    assert res.primary["relative_displacement"] == pytest.approx(
        float(np.max(np.abs(z_f(np.linspace(0, TWO_PI, 200001))))), rel=1e-9)

    # after the bump: z'' + 0.6 z' + z = 0 from (z, z') = (0, -pi/2) at theta = 2 pi
    def after(_, s):
        return [s[1], -0.6 * s[1] - s[0]]

    sol = solve_ivp(after, (TWO_PI, 4 * TWO_PI), [0.0, -math.pi / 2], method="DOP853",
                    rtol=RTOL, atol=ATOL, dense_output=True)
    tau = np.linspace(1.0, min(4.0, covered(res)), 151)
    zz, zzd = sol.sol(TWO_PI * tau)
    got = res.evaluate(tau)
    scale = math.pi / 2
    assert np.max(np.abs(got["relative_displacement"] - zz)) <= 1e-8 * scale
    assert np.max(np.abs(got["relative_velocity"] - zzd)) <= 1e-8 * scale
    assert np.max(np.abs(got["acceleration"] - (-zz - 0.6 * zzd))) <= 1e-8 * scale


# --- 7. the physical wrapper -----------------------------------------------------------


def test_bump_response_physical_thesis_damper():
    mass, stiffness, height, length, speed = 300.0, 2e4, 0.06, 0.45, 3.0
    res = hybrid.bump_response(SDOF.from_physical(mass, stiffness, 0.0),
                               hybrid.PiecewiseLinearDamper.thesis_fitted(),
                               VersedSineBump(height, length), speed)
    assert res.time_unit == "s"
    # eq. 4.4: N s/m and m/s
    law = piecewise_law((-0.12, 0.0, 0.17), (400.0, 1900.0, 5100.0, 1500.0))
    assert law[2][0] == pytest.approx(-1900.0 * 0.12 + 400.0 * 0.12)
    assert law[2][3] == pytest.approx(5100.0 * 0.17 - 1500.0 * 0.17)
    omega = TWO_PI * speed / length
    tp = length / speed
    tn = TWO_PI / math.sqrt(stiffness / mass)
    rhs, vel, outputs = si_sdof_model(mass, stiffness, height, omega)
    pieces, switches = hybrid_ivp(rhs, vel, {"during": law, "after": law}, tp, tp + 6 * tn, 2)
    ref = ref_peaks(pieces, outputs, SDOF_NAMES)
    # the SDOF's outputs (no absolute velocity) and the damper's force
    names = {q: q for q in SDOF_NAMES if q not in ("velocity", "damper_force")}
    names["damper_force"] = "suspension_damper_force"
    for q, got in names.items():
        assert res.peaks[got] == pytest.approx(ref[q], rel=1e-7), q
    assert res.peaks["suspension_damper_force"] > 100.0  # newtons
    stop = min(tp + 6 * tn, res.segments[-1].end / math.sqrt(stiffness / mass))
    got, ref_sw = res.switch_times, switches[switches <= stop]
    got = got[got <= stop + 1e-9]
    assert got.size == ref_sw.size >= 3
    np.testing.assert_allclose(got, ref_sw, rtol=0, atol=1e-9)
    assert np.max(np.abs(res.switch_residuals)) <= 1e-12


# --- 8. the ForceLaw fallback -----------------------------------------------------------


FORCE_LAW_CASES = [(10.0, 0.3, 0.5), (1.0, 0.3, 0.5), (3.0, 0.3, 0.0)]


def _force_law(c, a):
    return hybrid.ForceLaw(lambda d, v, t: (c if v > 0 else a * c) * v, (0.0,))


@pytest.mark.parametrize(("ratio", "c", "alpha"), FORCE_LAW_CASES)
def test_force_law_matches_exact_path(ratio, c, alpha):
    sampled = hybrid.simulate(hybrid.sdof_plant(), _force_law(c, alpha), ratio)
    assert isinstance(sampled, hybrid.SampledHybridResponse)
    res = hybrid.simulate(hybrid.sdof_plant(), hybrid.JounceRebound(c, alpha), ratio)
    # the samples lie on the exact trajectory ...
    keep = sampled.time <= covered(res)
    exact_at = res.evaluate(sampled.time[keep])
    for q in SDOF_NAMES:
        err = np.max(np.abs(sampled.values[q][keep] - exact_at[q]))
        assert err <= 1e-8 * max(res.peaks[q], 1.0), q
    # ... and their largest values approach the exact peaks from below
    for q in ("acceleration", "displacement", "relative_displacement"):
        assert sampled.peaks[q] <= res.peaks[q] * (1 + 1e-9)
        assert sampled.peaks[q] == pytest.approx(res.peaks[q], rel=2e-4), q


@pytest.mark.parametrize(("ratio", "c", "alpha"), FORCE_LAW_CASES[:2])
def test_force_law_peaks_within_1e5(ratio, c, alpha):
    sampled = hybrid.simulate(hybrid.sdof_plant(), _force_law(c, alpha), ratio)
    res = hybrid.simulate(hybrid.sdof_plant(), hybrid.JounceRebound(c, alpha), ratio)
    for q in SDOF_NAMES:
        assert sampled.peaks[q] == pytest.approx(res.peaks[q], rel=1e-5), q


# --- 9. bistate_spectrum ----------------------------------------------------------------


def test_bistate_spectrum_records_sdof():
    alphas = [0.0, 0.5, 1.0]
    spec = hybrid.bistate_spectrum([1.0, 10.0], 0.3, alphas)
    assert dict(spec.dataset.sizes) == {"ratio": 2, "zeta": 1, "alpha": 3}
    rows = spec.records()
    assert len(rows) == 6
    for row in rows:
        assert SPECTRUM_KEYS <= set(row)
        assert row["model"] == "sdof" and row["damper"] == "jounce-rebound"
        assert row["method"] == "exact" and row["zeta"] == 0.3
        assert isinstance(row["switches_on_bump"], int) and row["switches_on_bump"] >= 1
        for q in ("acceleration", "displacement", "relative_displacement"):
            assert row[f"peak_{q}"] == max(row[f"primary_{q}"], row[f"residual_{q}"])
    assert [(r["ratio"], r["alpha"]) for r in rows] == [(r, a) for r in (1.0, 10.0)
                                                        for a in alphas]
    for row in rows:
        if row["alpha"] == 1.0:
            expected = closed_form.normalised_peaks(row["ratio"], 0.3)
            for q in ("acceleration", "displacement", "relative_displacement"):
                assert row[f"peak_{q}"] == pytest.approx(float(expected[q].peak), rel=1e-12)
    # alpha = 0 at r = 10 against the reference integration
    row = rows[3]
    assert (row["ratio"], row["alpha"]) == (10.0, 0.0)
    pieces, _, outputs, _ = sdof_reference(jounce_rebound_laws(0.3, 0.0), 10.0, 41.0)
    ref = ref_peaks(pieces, outputs, ("acceleration", "displacement"))
    for q in ("acceleration", "displacement"):
        assert row[f"peak_{q}"] == pytest.approx(ref[q], rel=1e-7)


def test_bistate_spectrum_records_quarter_car():
    spec = hybrid.bistate_spectrum(2.0, [0.3, 0.5], [1.0, 0.5], damper="switched",
                                   model="quarter-car", mass_ratio=0.15, stiffness_ratio=6.0)
    rows = spec.records()
    assert len(rows) == 4
    ds = quarter_car_spectrum([2.0], [0.3, 0.5], 0.15, 6.0).dataset
    for row in rows:
        assert SPECTRUM_KEYS <= set(row)
        assert row["model"] == "quarter-car" and row["damper"] == "switched"
        assert row["mass_ratio"] == 0.15 and row["stiffness_ratio"] == 6.0
        assert "peak_tyre_force" in row and "peak_unsprung_acceleration" in row
        if row["alpha"] == 1.0:
            lin = ds.sel(zeta=row["zeta"])
            for q in ("acceleration", "relative_displacement", "displacement"):
                assert row[f"peak_{q}"] == pytest.approx(
                    float(lin[f"peak_{q}"].values.ravel()[0]), rel=1e-12)
    assert [(r["zeta"], r["alpha"]) for r in rows] == [(0.3, 1.0), (0.3, 0.5), (0.5, 1.0),
                                                       (0.5, 0.5)]


@pytest.mark.parametrize(("kwargs", "name"), [
    ({"alpha": -0.5}, "alpha"),
    ({"alpha": [0.5, -1.0]}, "alpha"),
    ({"alpha": float("inf")}, "alpha"),
    ({"ratio": 0.0}, "ratio"),
    ({"ratio": -1.0}, "ratio"),
    ({"ratio": 1e6}, "ratio"),
    ({"ratio": "fast"}, "ratio"),
    ({"ratio": [[1.0, 2.0]]}, "ratio"),
    ({"zeta": -0.1}, "zeta"),
    ({"zeta": "x"}, "zeta"),
    ({"damper": "magnetorheological"}, "damper"),
    ({"damper": 3}, "damper"),
    ({"model": "bus"}, "model"),
    ({"model": "quarter-car", "mass_ratio": -1.0}, "mass_ratio"),
    ({"model": "quarter-car", "stiffness_ratio": 0.0}, "stiffness_ratio"),
])
def test_bistate_spectrum_bad_input(kwargs, name):
    args = {"ratio": 1.0, "zeta": 0.3, "alpha": 0.5, **kwargs}
    with pytest.raises(ParameterError, match=f"`{name}`"):
        hybrid.bistate_spectrum(**args)


def test_bistate_spectrum_linear_with_several_alphas_is_rejected():
    with pytest.raises(ParameterError, match="`alpha`"):
        hybrid.bistate_spectrum(1.0, 0.3, [0.5, 1.0], damper="linear")


def test_evaluate_refuses_times_beyond_the_run():
    res = hybrid.simulate(hybrid.sdof_plant(), hybrid.JounceRebound(0.3, 0.5), 1.0)
    with pytest.raises(ParameterError, match="`time`.*until"):
        res.evaluate([res.run_end * 1.5])


def test_dampers_reject_bad_parameters():
    for make, name in ((lambda: hybrid.JounceRebound(-0.3, 0.5), "rebound"),
                       (lambda: hybrid.JounceRebound(0.3, -0.5), "alpha"),
                       (lambda: hybrid.SwitchedAtBump(0.3, "a"), "alpha"),
                       (lambda: hybrid.PiecewiseLinearDamper((0.1, 0.0), (1, 1, 1)),
                        "breakpoints"),
                       (lambda: hybrid.PiecewiseLinearDamper((0.0,), (1.0,)), "coefficients"),
                       (lambda: hybrid.PiecewiseLinearDamper((0.0,), (1, -1)),
                        "coefficients"),
                       (lambda: hybrid.LinearDamper(-1.0), "coefficient"),
                       (lambda: hybrid.simulate(
                           hybrid.sdof_plant(),
                           hybrid.PiecewiseLinearDamper((0.1,), (1, 1), friction=0.1), 1.0),
                        "friction"),
                       (lambda: hybrid.ForceLaw(3.0), "func")):
        with pytest.raises(ParameterError, match=f"`{name}`"):
            make()
    with pytest.raises(ParameterError, match="`ratio`"):
        hybrid.simulate(hybrid.sdof_plant(), hybrid.JounceRebound(0.3, 0.5), 0.0)
    with pytest.raises(ParameterError, match="`damper`"):
        hybrid.simulate(hybrid.sdof_plant(), "jounce-rebound", 1.0)


# --- 10. the command line -----------------------------------------------------------------


def test_cli_bistate_spectrum_json(capsys):
    code = main(["spectrum", "--damper", "jounce-rebound", "--ratio", "10", "--zeta", "0.3",
                 "--alpha", "0,0.5", "--format", "json"])
    out = capsys.readouterr()
    assert code == 0 and out.err == ""
    rows = json.loads(out.out)
    assert [row["alpha"] for row in rows] == [0.0, 0.5]
    names = ("acceleration", "displacement", "relative_displacement")
    for row in rows:
        assert SPECTRUM_KEYS <= set(row)
        assert (row["model"], row["damper"], row["method"]) == ("sdof", "jounce-rebound",
                                                                "exact")
        assert (row["ratio"], row["zeta"]) == (10.0, 0.3)
        peaks = hybrid.simulate(hybrid.sdof_plant(),
                                hybrid.JounceRebound(0.3, row["alpha"]), 10.0).peaks
        pieces, _, outputs, _ = sdof_reference(jounce_rebound_laws(0.3, row["alpha"]), 10.0,
                                               41.0)
        ref = ref_peaks(pieces, outputs, names)
        for q in names:
            assert row[f"peak_{q}"] == pytest.approx(peaks[q], rel=1e-11), q
            assert row[f"peak_{q}"] == pytest.approx(ref[q], rel=1e-7), q


@pytest.mark.parametrize("argv", [
    ["spectrum", "--damper", "switched", "--ratio", "10", "--zeta", "0.3"],
    ["spectrum", "--damper", "linear", "--ratio", "10", "--zeta", "0.3", "--alpha", "0.5"],
    ["spectrum", "--damper", "jounce-rebound", "--ratio", "10", "--zeta", "0.3",
     "--alpha", "-1"],
])
def test_cli_bistate_usage_errors(capsys, argv):
    code = main(argv)
    out = capsys.readouterr()
    assert code == 2 and out.out == ""
    lines = out.err.strip().splitlines()
    assert len(lines) == 1
    assert lines[0].startswith("suspension-ctrl: error: ") and "alpha" in lines[0]
    assert "Traceback" not in out.err


# --- 11. the reference study's RK4 ---------------------------------------------------------


def test_rk4_thesis_is_close_but_sampled():
    damper = hybrid.JounceRebound(0.3, 0.5)
    rk = hybrid.rk4_thesis(hybrid.sdof_plant(), damper, 10.0)
    pieces, _, outputs, _ = sdof_reference(jounce_rebound_laws(0.3, 0.5), 10.0, 31.0)
    ref = ref_peaks(pieces, outputs, ("acceleration",))["acceleration"]
    exact_peak = hybrid.simulate(hybrid.sdof_plant(), damper, 10.0).peaks["acceleration"]
    assert exact_peak == pytest.approx(ref, rel=1e-8)
    assert rk.peaks["acceleration"] == pytest.approx(exact_peak, rel=0.05)
    assert abs(rk.peaks["acceleration"] - exact_peak) > 1e-6 * exact_peak
    # ten steps across the bump
    step = np.diff(rk.time)
    np.testing.assert_allclose(step, 0.1, rtol=1e-12)


@pytest.mark.parametrize("damper", [hybrid.JounceRebound(0.3, 0.0), hybrid.JounceRebound(0.3, 0.5),
                                    hybrid.SwitchedAtBump(0.3, 0.0),
                                    hybrid.SwitchedAtBump(0.8, 0.25)])
def test_no_bistate_damper_beats_the_limit(damper):
    from suspension_ctrl.analysis import limit

    ratio = 10.0
    peaks = hybrid.simulate(hybrid.sdof_plant(), damper, ratio).peaks
    bound = limit.normalised_limit(ratio, min(peaks["relative_displacement"], 0.999))
    assert 0.0 < bound <= peaks["acceleration"]


# --- the vectorised SDOF sweep against the one-point path ----------------------------


@pytest.mark.parametrize("kind", ["jounce-rebound", "switched", "linear"])
def test_sdof_sweep_matches_the_event_driven_path(kind):
    """Every cell of the lockstep SDOF sweep equals ``simulate`` (which is checked
    against DOP853 above), including critical damping in one state (zeta 0.5 x alpha
    2), an undamped state resonating with the bump (r = 1, alpha = 0) and no damping
    after the bump (zeta = 0)."""
    ratio = np.array([0.3, 1.0, 2.7, 10.0, 31.0])
    zeta = np.array([0.0, 0.1, 0.5, 1.3])
    alpha = np.array([0.0, 0.5, 2.0]) if kind != "linear" else np.array([1.0])
    ds = hybrid.bistate_spectrum(ratio, zeta, alpha, damper=kind).dataset
    plant = hybrid.sdof_plant()
    for r in ratio:
        for z in zeta:
            for a in alpha:
                res = hybrid.simulate(plant, hybrid.make_damper(kind, z, a), r)
                cell = ds.sel(ratio=r, zeta=z, alpha=a)
                for q in ("acceleration", "displacement", "relative_displacement",
                          "relative_velocity"):
                    assert float(cell[f"peak_{q}"]) == pytest.approx(
                        res.peaks[q], rel=1e-11, abs=1e-14), (r, z, a, q)
                    assert float(cell[f"primary_{q}"]) == pytest.approx(
                        res.primary[q], rel=1e-11, abs=1e-14), (r, z, a, q)
                assert int(cell["switches_on_bump"]) == np.sum(res.switch_times <= 1.0)


def test_hybrid_and_limit_import_neither_sympy_nor_matplotlib():
    import subprocess
    import sys

    code = ("import sys, suspension_ctrl.hybrid, suspension_ctrl.analysis.limit; "
            "print(' '.join(m for m in ('sympy', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == ""


def test_friction_needs_a_breakpoint_at_zero():
    with pytest.raises(ParameterError, match="`friction`"):
        hybrid.PiecewiseLinearDamper((0.1,), (0.3, 0.3), friction=0.5)
