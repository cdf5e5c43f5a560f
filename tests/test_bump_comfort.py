"""Exact ISO 2631-1 metrics over a bump (:mod:`suspension_ctrl.comfort.bump`).

The references are independent of the code under test: the vehicles' equations of
motion written here and integrated by DOP853 together with the weighting (one
``tf2ss`` of the product of the stages' polynomials, not the library's series
realization) and two quadrature states ``int a_w^2`` and ``int a_w^4``; Parseval's
theorem with the versed sine's Fourier transform in closed form; brute-force running
r.m.s. on a fine grid of the ODE's dense output.
"""

import subprocess
import sys

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm, matrix_balance
from scipy.signal import tf2ss

from suspension_ctrl.comfort import (
    BumpComfort,
    bump_comfort,
    bump_comfort_sweep,
    comfort_dataframe,
    get_weighting,
    weighted_model,
    weighting_response,
)
from suspension_ctrl.comfort.metrics import TAU
from suspension_ctrl.comfort.metrics import vdv as sampled_vdv
from suspension_ctrl.engine.response import road_response
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models import Axle, HalfCar, QuarterCar
from suspension_ctrl.models.contract import Model
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import TrapezoidBump, VersedSineBump

QC = dict(ms=300.0, mu=40.0, ks=2.0e4, cs=1500.0, kt=2.0e5)
SD = dict(m=300.0, k=2.0e4, c=1.5e3)
BUMP = dict(height=0.05, length=0.5)
#: The end of the reference integration [s]: the weighted energy has decayed by e^-70.
T_END = 20.0


def quarter_car() -> QuarterCar:
    return QuarterCar(QC["ms"], QC["mu"], QC["ks"], QC["cs"], QC["kt"])


def sdof() -> SDOF:
    return SDOF.from_physical(mass=SD["m"], stiffness=SD["k"], damping=SD["c"])


def half_car() -> HalfCar:
    return HalfCar(sprung_mass=1200.0, pitch_inertia=1800.0,
                   front=Axle(1.1, 45.0, 2.4e4, 2.2e3, 2.0e5),
                   rear=Axle(1.5, 40.0, 2.8e4, 2.0e3, 2.0e5))


def weighting_realization(name: str = "Wk"):
    """One ``tf2ss`` of the weighting's whole transfer function, balanced (a diagonal
    change of the states' scales: the companion form's eigenvectors are ill
    conditioned)."""
    num, den = np.array([1.0]), np.array([1.0])
    for n, d in get_weighting(name).stages():
        num, den = np.polymul(num, n), np.polymul(den, d)
    a, b, c, d = tf2ss(num, den)
    a, scale = matrix_balance(a, permute=False)
    return a, np.linalg.solve(scale, b)[:, 0], (c @ scale)[0], float(d[0, 0])


def versed_sine(t: float, speed: float) -> tuple[float, float]:
    """Road height [m] and rate [m/s] under the wheel at time ``t``."""
    h, length = BUMP["height"], BUMP["length"]
    if not 0.0 <= t <= length / speed:
        return 0.0, 0.0
    w = 2.0 * np.pi * speed / length
    return 0.5 * h * (1.0 - np.cos(w * t)), 0.5 * h * w * np.sin(w * t)


def reference(vehicle: str, speed: float, weighted: bool = True):
    """DOP853 of the vehicle, its weighting and ``int a^2``, ``int a^4`` (last two states).

    Returns a function of time giving the state (dense output), piece by piece.
    """
    aw, bw, cw, dw = weighting_realization()
    nw = aw.shape[0] if weighted else 0

    def accel(z, t):
        if vehicle == "quarter_car":
            xs, vs, xu, vu = z[:4]
            y, _ = versed_sine(t, speed)
            fs = QC["ks"] * (xs - xu) + QC["cs"] * (vs - vu)
            return -fs / QC["ms"], [vs, -fs / QC["ms"], vu, (fs + QC["kt"] * (y - xu)) / QC["mu"]]
        x, xd = z[:2]
        y, yd = versed_sine(t, speed)
        # the absolute acceleration feeds the road's rate through: c (x' - y')
        a = (-SD["k"] * (x - y) - SD["c"] * (xd - yd)) / SD["m"]
        return a, [xd, a]

    nv = 4 if vehicle == "quarter_car" else 2

    def rhs(t, z):
        a, dv = accel(z, t)
        if weighted:
            xw = z[nv:nv + nw]
            out = cw @ xw + dw * a
            dw_ = aw @ xw + bw * a
        else:
            out, dw_ = a, []
        return np.concatenate([dv, dw_, [out**2, out**4]])

    tp = BUMP["length"] / speed
    opts = dict(method="DOP853", rtol=1e-12, atol=1e-20, dense_output=True)
    z0 = np.zeros(nv + nw + 2)
    first = solve_ivp(rhs, (0.0, tp), z0, **opts)
    second = solve_ivp(rhs, (tp, T_END), first.y[:, -1], **opts)

    def state(t):
        t = np.atleast_1d(np.asarray(t, float))
        out = np.zeros((z0.size, t.size))
        on, late = (t > 0) & (t <= tp), t > tp
        if np.any(on):
            out[:, on] = first.sol(t[on])
        if np.any(late):
            out[:, late] = second.sol(t[late])
        return out

    return state


@pytest.fixture(scope="module")
def qc_reference():
    return reference("quarter_car", 4.0)


CASES = [("quarter_car", 4.0, "Wk"), ("sdof", 9.0, "Wk"), ("sdof", 3.0, None)]


@pytest.mark.parametrize(("vehicle", "speed", "weighting"), CASES)
def test_energy_and_vdv_match_an_independent_ode(vehicle, speed, weighting, qc_reference):
    state = (qc_reference if (vehicle, speed) == ("quarter_car", 4.0)
             else reference(vehicle, speed, weighted=weighting is not None))
    model = quarter_car() if vehicle == "quarter_car" else sdof()
    output = "body_acceleration" if vehicle == "quarter_car" else "acceleration"
    res = bump_comfort(model, VersedSineBump(**BUMP), speed, output=output,
                       weighting=weighting)
    end = state(T_END)[:, 0]
    assert res.energy == pytest.approx(end[-2], rel=1e-10)
    assert res.vdv == pytest.approx(end[-1] ** 0.25, rel=1e-10)
    assert res.weighting == weighting and res.output == output and res.speed == speed


def test_energy_obeys_parseval_with_the_versed_sine_transform():
    """``int a_w^2 dt = (1/pi) int_0^inf |W H Y|^2 dw``, ``Y`` the bump's transform."""
    speed = 5.0
    h, length = BUMP["height"], BUMP["length"]
    tp = length / speed
    w0 = 2.0 * np.pi / tp
    # |Y(w)|^2 of h/2 (1 - cos(w0 t)) on [0, tp], in closed form
    x, wq = np.polynomial.legendre.leggauss(20)
    width = w0 / 8.0  # nodes avoid w = 0 and w = w0 (removable singularities)
    edges = np.arange(0.0, 2.0 * np.pi * 20000.0, width)
    w = (edges[:, None] + width * 0.5 * (x[None, :] + 1.0)).ravel()
    weights = np.tile(0.5 * wq * width, edges.size)
    y2 = h**2 * w0**4 * np.sin(w * tp / 2.0) ** 2 / (w**2 * (w**2 - w0**2) ** 2)
    s = 1j * w
    z = QC["cs"] * s + QC["ks"]
    det = (QC["ms"] * s**2 + z) * (QC["mu"] * s**2 + z + QC["kt"]) - z**2
    body = s**2 * z * QC["kt"] / det  # road height to body acceleration
    wk = weighting_response("Wk", w / (2.0 * np.pi))
    expected = np.sum(weights * np.abs(wk * body) ** 2 * y2) / np.pi
    res = bump_comfort(quarter_car(), VersedSineBump(**BUMP), speed)
    assert res.energy == pytest.approx(expected, rel=1e-9)


def test_mtvv_matches_a_brute_force_running_rms(qc_reference):
    res = bump_comfort(quarter_car(), VersedSineBump(**BUMP), 4.0)
    # running r.m.s. from the ODE's quadrature state: (Q(t) - Q(t - tau)) / tau
    t = np.arange(0.0, 8.0, 1e-4)
    q = qc_reference(t)[-2]
    before = np.interp(t - TAU, t, q, left=0.0)
    grid = np.clip(q - before, 0.0, None) / TAU
    i = int(np.argmax(grid))
    # finer around the grid's best (the window start needs its own evaluation)
    near = np.linspace(t[i] - 2e-4, t[i] + 2e-4, 4001)
    fine = (qc_reference(near)[-2] - qc_reference(near - TAU)[-2]) / TAU
    brute = np.sqrt(fine.max())
    assert res.mtvv == pytest.approx(brute, rel=1e-9)
    assert res.mtvv_time == pytest.approx(near[np.argmax(fine)], abs=1e-6)
    # what holds by definition: no window holds more than the energy, and the mean
    # square over [0, T + tau] of the windows ending in it is at least a_w^2 T / (T + tau)
    assert res.mtvv**2 <= res.energy / TAU * (1 + 1e-12)
    assert res.mtvv >= res.a_w * np.sqrt(res.duration / (res.duration + TAU))


def test_duration_and_a_w_follow_their_definitions(qc_reference):
    bump = VersedSineBump(**BUMP)
    total = qc_reference(T_END)[-2, 0]
    # the event's duration: less than rtol of the energy remains after it
    res = bump_comfort(quarter_car(), bump, 4.0, rtol=1e-6)
    left = (total - qc_reference(res.duration)[-2, 0]) / total
    assert left == pytest.approx(1e-6, rel=1e-5)
    assert res.a_w == pytest.approx(np.sqrt(qc_reference(res.duration)[-2, 0]
                                            / res.duration), rel=1e-6)
    # a duration asked for
    two = bump_comfort(quarter_car(), bump, 4.0, duration=2.0)
    assert two.duration == 2.0
    assert two.a_w == pytest.approx(np.sqrt(qc_reference(2.0)[-2, 0] / 2.0), rel=1e-9)
    assert two.vdv == pytest.approx(res.vdv, rel=1e-6)  # over all time either way
    assert two.vdv_ratio == pytest.approx(two.vdv / (two.a_w * 2.0**0.25), rel=1e-14)
    assert two.crest_factor == pytest.approx(two.peak / two.a_w, rel=1e-14)
    assert two.mtvv_ratio == pytest.approx(two.mtvv / two.a_w, rel=1e-14)
    long = bump_comfort(quarter_car(), bump, 4.0, duration=50.0)  # past the quadrature
    assert long.a_w == pytest.approx(np.sqrt(total / 50.0), rel=1e-9)


def test_vdv_and_peak_agree_with_the_sampled_exact_response():
    """Consistency with the sampled-record metrics of :mod:`~suspension_ctrl.comfort.metrics`."""
    bump, speed = VersedSineBump(**BUMP), 6.0
    res = bump_comfort(quarter_car(), bump, speed)
    wm = weighted_model(quarter_car())
    k = wm.n_road_inputs
    alone = Model(wm.a, wm.b[:, :k], wm.c[-1:], wm.d[-1:, :k], inputs=wm.inputs,
                  outputs=("a_w",))
    dt = 1e-5  # 100 kHz over 5 s: what is left after it is below 1e-7 of the energy
    t = np.arange(0.0, 5.0, dt)
    a_w = road_response(alone, bump, speed).output("a_w", t)
    assert res.vdv == pytest.approx(sampled_vdv(a_w, dt), rel=1e-4)
    assert res.energy == pytest.approx(np.sum(a_w**2) * dt, rel=1e-4)
    assert res.peak >= np.abs(a_w).max()
    assert res.peak == pytest.approx(np.abs(a_w).max(), rel=1e-6)


def test_unweighted_is_the_raw_output_and_none_is_accepted():
    bump = TrapezoidBump(length=0.5, height=0.05)
    a = bump_comfort(quarter_car(), bump, 5.0, weighting=None)
    b = bump_comfort(quarter_car(), bump, 5.0, weighting="none")
    assert a == b and a.weighting is None
    peak = road_response(quarter_car(), bump, 5.0).peak("body_acceleration")
    assert a.peak == pytest.approx(peak, rel=1e-12)
    assert a.comfort  # a label


def appended_by_hand(model: Model, output: str):
    """``(A, B, c, d)`` of the weighting's whole transfer function appended to ``output``,
    the road inputs only."""
    aw, bw, cw, dw = weighting_realization()
    j = model.outputs.index(output)
    n, nw = model.n_states, aw.shape[0]
    k = model.n_road_inputs
    a = np.zeros((n + nw, n + nw))
    a[:n, :n], a[n:, :n], a[n:, n:] = model.a, np.outer(bw, model.c[j]), aw
    b = np.vstack([model.b[:, :k], np.outer(bw, model.d[j, :k])])
    return a, b, np.concatenate([dw * model.c[j], cw]), dw * model.d[j, :k]


def stepped_response(mats, model: Model, bump: TrapezoidBump, speed: float,
                     t: np.ndarray) -> np.ndarray:
    """Output ``c x + d u`` at sorted times ``t``, stepped exactly from knot to knot and
    time to time: ``(x, u, u')`` by the exponential of ``[[A, B, 0], [0, 0, I], [0, 0,
    0]]``, each wheel's road linear in between (delayed by its position)."""
    a, b, c, d = mats
    n, k = b.shape
    dist, height = bump.knots()
    tk = dist / speed
    slope = np.append(np.diff(height) / np.diff(tk), 0.0)
    delays = np.array([model.wheel_positions[r.wheel] for r in model.inputs]) / speed

    def road(time, rate_at):
        s = rate_at - delays
        rate = np.where(s >= 0, slope[np.clip(np.searchsorted(tk, s, side="right") - 1, 0,
                                               tk.size - 1)], 0.0)
        return np.interp(time - delays, tk, height, left=0.0, right=height[-1]), rate

    big = np.zeros((n + 2 * k, n + 2 * k))
    big[:n, :n], big[:n, n:n + k], big[n:n + k, n + k:] = a, b, np.eye(k)
    cache = {}
    events = np.unique(np.concatenate([t, *(tk + dl for dl in delays)]))
    x, now, out = np.zeros(n), 0.0, {}
    for te in events:
        if te > now:
            h = round(te - now, 15)
            if h not in cache:
                cache[h] = expm(big * h)[:n]
            x = cache[h] @ np.concatenate([x, *road(now, 0.5 * (now + te))])
            now = te
        out[te] = c @ x + d @ road(te, te)[0]
    return np.array([out[ti] for ti in t])


def transfer(a, b, c, d, f):
    """``C (s I - A)^-1 B + D`` at ``s = 2 pi i f``: shape ``(len(f), p, m)``."""
    s = 2j * np.pi * np.asarray(f)
    eye = np.eye(a.shape[0])
    return np.stack([c @ np.linalg.solve(si * eye - a, b) + d for si in s])


def test_weighted_model_of_a_half_car_matches_appending_by_hand():
    car = half_car().model()
    wm = weighted_model(car)
    assert wm.outputs == (*car.outputs, "weighted_body_acceleration")
    assert wm.units[-1] == "m/s^2" and wm.inputs == car.inputs
    assert wm.wheel_positions == car.wheel_positions and wm.energy is None
    assert [p.name for p in wm.dampers] == [p.name for p in car.dampers]
    assert [t.name for t in wm.tyres] == [t.name for t in car.tyres]
    bump, speed = TrapezoidBump(length=0.45, height=0.06), 4.0
    t = np.linspace(0.0, 4.0, 801)
    ours = road_response(wm, bump, speed).output("weighted_body_acceleration", t)
    hand = stepped_response(appended_by_hand(car, "body_acceleration"), car, bump, speed, t)
    scale = np.abs(hand).max()
    assert scale > 0.1
    assert np.abs(ours - hand).max() <= 1e-10 * scale
    res = bump_comfort(half_car(), bump, speed)
    assert np.abs(hand).max() <= res.peak <= np.abs(hand).max() * (1 + 1e-3)


@pytest.mark.parametrize("build", [sdof, quarter_car, half_car])
def test_weighted_output_is_the_weighting_times_the_output_for_every_input(build):
    """Every column (road and damper forces, with and without the damper coefficients:
    the hybrid layer's bare model) is the output's times ``W``."""
    model = build().model()
    output = "acceleration" if "acceleration" in model.outputs else "body_acceleration"
    wm = weighted_model(model, output)
    f = np.array([0.3, 1.0, 4.0, 11.0, 60.0])
    w = weighting_response("Wk", f)[:, None]
    j = model.output_index(output)
    for mats, wmats in (((model.a, model.b, model.c, model.d), (wm.a, wm.b, wm.c, wm.d)),
                        (model.without_dampers(), wm.without_dampers())):
        before = transfer(*mats, f)
        ours = transfer(*wmats, f)
        base = before[:, j, :]
        assert np.abs(ours[:, -1, :] - w * base).max() <= 1e-11 * np.abs(w * base).max()
        # the original outputs are untouched (each to rounding of its own scale)
        scale = np.abs(before).max(axis=(0, 2))[None, :, None]
        assert np.all(np.abs(ours[:, :-1, :] - before) <= 1e-12 * scale)


def test_sweep_and_table():
    bump = VersedSineBump(**BUMP)
    speeds = [3.0, 7.0]
    sweep = bump_comfort_sweep(sdof(), bump, speeds, output="acceleration", weighting="Wb")
    assert sweep == [bump_comfort(sdof(), bump, s, output="acceleration", weighting="Wb")
                     for s in speeds]
    assert all(isinstance(r, BumpComfort) for r in sweep)
    pytest.importorskip("pandas")
    table = comfort_dataframe(sweep)
    assert list(table.index) == speeds
    assert table["vdv"].tolist() == [r.vdv for r in sweep]
    assert set(table.columns) == set(sweep[0].to_dict()) - {"speed"}


@pytest.mark.parametrize(("call", "name", "value"), [
    (lambda: bump_comfort(quarter_car(), VersedSineBump(**BUMP), 5.0, output="nose"),
     "output", "nose"),
    (lambda: bump_comfort(quarter_car(), VersedSineBump(**BUMP), 5.0, weighting="Wz"),
     "weighting", "Wz"),
    (lambda: bump_comfort(quarter_car(), VersedSineBump(**BUMP), 0.0), "speed", "0"),
    (lambda: bump_comfort(quarter_car(), VersedSineBump(**BUMP), -2.0), "speed", "-2"),
    (lambda: bump_comfort(quarter_car(), VersedSineBump(**BUMP), 5.0, duration=0.0),
     "duration", "0"),
    (lambda: bump_comfort(quarter_car(), VersedSineBump(**BUMP), 5.0, rtol=0.5),
     "rtol", "0.5"),
    (lambda: bump_comfort_sweep(quarter_car(), VersedSineBump(**BUMP), [2.0, -1.0]),
     "speeds", "-1"),
    (lambda: weighted_model(quarter_car(), "nose"), "output", "nose"),
    (lambda: weighted_model(quarter_car(), weighting="Wz"), "weighting", "Wz"),
    (lambda: weighted_model(quarter_car(), weighting=None), "weighting", "None"),
    (lambda: bump_comfort(SDOF.from_physical(mass=1.0, stiffness=1.0, damping=0.0),
                          VersedSineBump(**BUMP), 1.0, output="acceleration"),
     "model", "not stable"),
])
def test_errors_name_the_parameter(call, name, value):
    with pytest.raises(ParameterError, match=f"`{name}`") as err:
        call()
    assert value in str(err.value)


def test_an_output_that_settles_away_from_zero_is_refused():
    from suspension_ctrl.roads.profiles import SampledProfile

    step = SampledProfile([0.0, 1.0, 2.0], [0.0, 0.01, 0.02])
    with pytest.raises(ParameterError, match="`output`.*infinite"):
        bump_comfort(quarter_car(), step, 5.0, output="body_displacement", weighting=None)
    # weighted, the same road is fine: W(0) = 0
    assert bump_comfort(quarter_car(), step, 5.0).energy > 0


def test_import_stays_light():
    code = ("import sys, suspension_ctrl.comfort; print(' '.join(m for m in ("
            "'pandas', 'scipy.linalg', 'scipy.optimize', 'scipy.integrate', 'scipy.signal', "
            "'control', 'sympy', 'matplotlib') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.split() == []
