"""Cost and accuracy of the exact random-road r.m.s. against simulated realisations.

A quarter car (``ms`` 250 kg, ``mu`` 35 kg, ``ks`` 16 kN/m, ``cs`` 1000 N s/m, ``kt``
160 kN/m) on an ISO 8608 class C road (``Gd(n0)`` = 256e-6 m^3 at ``n0`` = 0.1
cycle/m, waviness 2). Three parts, all in one run:

1. exact (Lyapunov): ``white_road_rms`` (every output) and ``weighted_road_rms`` (Wk
   body acceleration) at 1000 speeds from 1 to 40 m/s, called with the ``QuarterCar``
   and with its ``model()`` built once; cost per speed (best of 3 sweeps). Accuracy: the
   body acceleration against the closed form ``sigma^2 = q (cs^2 kt + ks^2 (ms + mu)) /
   (2 cs ms^2)``, ``q = 2 pi^2 Gd(n0) n0^2 V``, at every speed; the travel, the tyre
   force and the weighted body acceleration against ``scipy.integrate.quad`` of their
   spectra (``(q / pi) int_0^inf |H_rate(i w)|^2 dw``, in pieces) at a few speeds.
2. what a user would otherwise do: Gaussian realisations of the road
   (``road_realisation(..., spacing=0.05, amplitudes="gaussian")``, 40 s of road each),
   simulated with python-control's ``forced_response`` on ``car.statespace()`` from rest,
   the first 5 s dropped, each realisation's mean square of the body acceleration,
   travel and tyre force over the samples; realisations added until the 95 % Student-t
   half-width of every output's r.m.s. is at most 1 % of its estimate. At 5 speeds
   from 5 to 40 m/s (1000 would take hours; the cost is extrapolated). Printed per speed
   and output: realisations, road length, cost, the estimate and its half-width, the
   exact value, two band-limited exact values (the sum over the realisation's
   frequencies ``n_k = k / L`` of ``|H(2 pi n_k V)|^2 Gd(n_k) / L``, and the same for the
   road as it is simulated, linear between its samples, through the exact first-order
   hold discretisation ``Hd(exp(2 pi i n_k dx))``), and the errors. Then the cost ratio
   simulated / Lyapunov per speed and the projected cost of 1000 speeds.
3. the exact hybrid route for dampers with no Lyapunov equation: ``realisation_rms`` with
   ``JounceRebound(1600, 0.4)`` and with ``LinearDamper(1000)`` at 20 m/s: cost per
   realisation and per road metre, the intervals, and whether the linear damper's holds
   the Lyapunov value (and the band-limited value of its road, linear between samples).

A summary block ends the run. Run ``.venv/bin/python benchmarks/bench_random_road.py``
(about 2-4 minutes; ``--quick``: 3 speeds to 2 %, fewer Lyapunov speeds and hybrid
realisations, under a minute).
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
import warnings

import control
import numpy as np
import scipy
from scipy.integrate import IntegrationWarning, quad
from scipy.linalg import expm
from scipy.stats import t as student

from suspension_ctrl.analysis.random_response import white_road_rms
from suspension_ctrl.comfort.random_road import weighted_road_rms
from suspension_ctrl.comfort.realisations import realisation_rms
from suspension_ctrl.comfort.weighting import weighting_response
from suspension_ctrl.hybrid.dampers import JounceRebound, LinearDamper
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.roads.random import class_roughness, road_realisation

TWO_PI = 2.0 * math.pi
MS, MU, KS, CS, KT = 250.0, 35.0, 16000.0, 1000.0, 160000.0
ROAD_CLASS = "C"
N0 = 0.1  # reference spatial frequency [cycle/m], written here on purpose
#: The outputs compared: model output -> (statespace output, short label, unit).
OUTPUTS = {
    "body_acceleration": ("xs_ddot", "body acc", "m/s^2"),
    "suspension_travel": ("suspension_travel", "travel", "m"),
    "tyre_force": ("tyre_force", "tyre force", "N"),
}
V_MIN, V_MAX = 1.0, 40.0
QUAD_SPEEDS = (1.0, 10.0, 25.0, 40.0)
# simulation
SPACING = 0.05  # [m]
DURATION = 40.0  # [s] of road per realisation: length = DURATION * V
WARMUP = 5.0  # [s] dropped from each run (six body periods)
CONFIDENCE = 0.95
MIN_REALISATIONS = 10
MAX_REALISATIONS = 2000
# hybrid
HYBRID_SPEED = 20.0
HYBRID_SPACING, HYBRID_WARMUP = 0.1, 30.0


# --------------------------------------------------------------------------- helpers
def closed_form_body_acc(speed: float, gd: float) -> float:
    """r.m.s. body acceleration of the quarter car on a white road velocity."""
    q = 2.0 * math.pi**2 * gd * N0**2 * speed
    return math.sqrt(q * (CS**2 * KT + KS**2 * (MS + MU)) / (2.0 * CS * MS**2))


def intensity(speed: float, gd: float) -> float:
    return 2.0 * math.pi**2 * gd * N0**2 * speed


def height_response(a, b, c, d, f_hz: np.ndarray) -> np.ndarray:
    """``H(2 pi i f)`` from the road height to every output, shape ``(f, outputs)``."""
    s = 1j * TWO_PI * np.asarray(f_hz, float)
    lam, vec = np.linalg.eig(a)
    left = c @ vec  # (outputs, states)
    right = np.linalg.solve(vec, b[:, 0])  # (states,)
    return (left[None, :, :] * (right / (s[:, None] - lam[None, :]))[:, None, :]).sum(-1) + d[:, 0]


def spectral_rms(a, b, c, d, j: int, q: float, weight: str | None = None) -> float:
    """``sqrt((q / pi) int_0^inf |H_rate(i w)|^2 dw)`` by ``quad`` in pieces (as
    ``tests/test_random_road.py``), ``H_rate = H / (i w)`` the response to the road's
    rate, times the weighting's ``|W|^2`` if given; the tail beyond 1e6 rad/s (where
    the integrand falls as ``w^-2`` or faster) as ``w h(w)``."""
    n = a.shape[0]

    def h2(w):
        s = 1j * w
        x = np.linalg.solve(s * np.eye(n) - a, b[:, 0] / s)
        val = abs(c[j] @ x + d[j, 0] / s) ** 2
        if weight is not None:
            val *= abs(weighting_response(weight, w / TWO_PI)) ** 2
        return val

    edges = np.concatenate([[0.0], np.geomspace(1e-3, 1.0, 10), np.linspace(1.0, 300.0, 60)[1:],
                            np.geomspace(300.0, 1e6, 120)[1:]])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", IntegrationWarning)
        total = sum(quad(h2, lo, hi, epsabs=0, epsrel=1e-12, limit=400)[0]
                    for lo, hi in zip(edges[:-1], edges[1:], strict=True))
    total += edges[-1] * h2(edges[-1])
    return math.sqrt(q / math.pi * total)


def foh_discrete(a, b, dt: float):
    """Exact discretisation of ``x' = A x + B u`` for ``u`` linear between samples:
    ``x[i] = Ad x[i-1] + B0 u[i-1] + B1 u[i]`` (what ``forced_response`` steps)."""
    n, m = b.shape
    big = np.zeros((n + 2 * m, n + 2 * m))
    big[:n, :n], big[:n, n:n + m], big[n:n + m, n + m:] = a * dt, b * dt, np.eye(m)
    e = expm(big)
    ad, b1 = e[:n, :n], e[:n, n + m:]
    return ad, e[:n, n:n + m] - b1, b1


def band_limited(mats, speed: float, gd: float, length: float, spacing: float,
                 rows: list[int]) -> dict[str, np.ndarray]:
    """Exact r.m.s. of the outputs ``rows`` on a realisation's band (expectation over
    the Gaussian amplitudes, frequencies ``n_k = k / L``, ``k = 1 .. ceil(N/2) - 1``):

    * ``plain``: ``sum_k |H(2 pi n_k V)|^2 Gd(n_k) dn`` (the cosine sum, point contact);
    * ``sampled``: the road linear between its samples, output read at the samples
      (``forced_response``): ``Hd(exp(2 pi i n_k dx))`` of the exact first-order-hold
      discretisation in place of ``H``;
    * ``continuous``: the road linear between its samples, mean square over continuous
      time (the hybrid route): ``sum_m sinc^4(f_m dx) |H(2 pi f_m V)|^2`` over the
      images ``f_m = n_k + m / dx`` of each component (``|m| <= 60``).
    """
    a, b, c, d = mats
    count = round(length / spacing)
    span = count * spacing
    k = np.arange(1, (count + 1) // 2)
    n = k / span
    g = gd * (n / N0) ** -2 / span  # Gd(n_k) dn
    out = {"plain": (np.abs(height_response(a, b, c, d, n * speed)[:, rows]) ** 2
                     * g[:, None]).sum(0)}
    ad, b0, b1 = foh_discrete(a, b, spacing / speed)
    z = np.exp(1j * TWO_PI * n * spacing)
    lam, vec = np.linalg.eig(ad)
    left, r0, r1 = c[rows] @ vec, np.linalg.solve(vec, b0[:, 0]), np.linalg.solve(vec, b1[:, 0])
    hd = (left[None] * ((r0[None] + z[:, None] * r1[None]) / (z[:, None] - lam[None]))[:, None]
          ).sum(-1) + d[rows, 0]
    out["sampled"] = (np.abs(hd) ** 2 * g[:, None]).sum(0)
    cont = np.zeros((n.size, len(rows)))
    for m in range(-60, 61):
        f = n + m / spacing
        h = height_response(a, b, c, d, np.abs(f) * speed)[:, rows]
        cont += (np.sinc(f * spacing) ** 4)[:, None] * np.abs(h) ** 2
    out["continuous"] = (cont * g[:, None]).sum(0)
    return {key: np.sqrt(val) for key, val in out.items()}


def rms_interval(ms: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Estimate and Student-t interval of the r.m.s. from mean squares ``(n, outputs)``."""
    count = ms.shape[0]
    mean = ms.mean(0)
    half = float(student.ppf(0.5 + 0.5 * CONFIDENCE, count - 1)) * ms.std(0, ddof=1) / math.sqrt(
        count)
    return np.sqrt(mean), np.sqrt(np.maximum(mean - half, 0.0)), np.sqrt(mean + half)


def simulate_speed(sys_ss, speed: float, gd: float, target: float, seed0: int) -> dict:
    """Realisations simulated by ``forced_response`` at one speed until every output's
    r.m.s. half-width is at most ``target`` of its estimate."""
    labels = list(sys_ss.output_labels)
    rows = [labels.index(o) for o, _, _ in OUTPUTS.values()]
    length = DURATION * speed
    skip = round(WARMUP * speed / SPACING)  # samples in the warm-up
    squares = []
    steps = 0
    t0 = time.perf_counter()
    while True:
        road = road_realisation(gd, length, spacing=SPACING, seed=seed0 + len(squares),
                                amplitudes="gaussian")
        x, y = road.knots()
        resp = control.forced_response(sys_ss, T=x / speed, U=y)
        out = resp.outputs[rows, skip:]
        squares.append((out**2).mean(axis=1))
        steps += x.size
        if len(squares) >= MIN_REALISATIONS:
            est, low, high = rms_interval(np.array(squares))
            rel = 0.5 * (high - low) / est
            if np.all(rel <= target) or len(squares) >= MAX_REALISATIONS:
                break
    cost = time.perf_counter() - t0
    return {"speed": speed, "realisations": len(squares), "length": length,
            "road": len(squares) * length, "cost": cost, "steps": steps, "rms": est,
            "low": low, "high": high, "rel": rel}


def best_of(fn, repeat: int = 3) -> tuple[float, list[float]]:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times), times


def fmt_s(seconds: float) -> str:
    if seconds < 1e-3:
        return f"{seconds * 1e6:.0f} us"
    if seconds < 1.0:
        return f"{seconds * 1e3:.2f} ms"
    return f"{seconds:.2f} s"


# --------------------------------------------------------------------------- parts
def part_exact(car: QuarterCar, gd: float, n_speeds: int) -> dict:
    model = car.model()
    speeds = np.linspace(V_MIN, V_MAX, n_speeds)
    print(f"\n[1] exact (Lyapunov): {n_speeds} speeds {V_MIN:g}-{V_MAX:g} m/s, best of 3 sweeps")
    white_road_rms(car, 10.0, gd)  # imports and caches out of the timing
    weighted_road_rms(car, 10.0, gd)
    results = {}

    def sweep_white(arg):
        results["white"] = [white_road_rms(arg, float(v), gd) for v in speeds]

    def sweep_weighted(arg):
        results["weighted"] = np.array([weighted_road_rms(arg, float(v), gd) for v in speeds])

    costs = {}
    for label, fn, arg in (("white_road_rms(QuarterCar)", sweep_white, car),
                           ("white_road_rms(QuarterCar.model())", sweep_white, model),
                           ("weighted_road_rms(QuarterCar), Wk", sweep_weighted, car),
                           ("weighted_road_rms(QuarterCar.model()), Wk", sweep_weighted, model)):
        best, times = best_of(lambda fn=fn, arg=arg: fn(arg))
        costs[label] = best / n_speeds
        print(f"  {label:<42} {best / n_speeds * 1e3:7.3f} ms/speed  (sweeps "
              f"{', '.join(f'{t:.2f}' for t in times)} s)")
    white = results["white"]
    acc = np.array([r.rms["body_acceleration"] for r in white])
    closed = np.array([closed_form_body_acc(float(v), gd) for v in speeds])
    err_closed = np.abs(acc / closed - 1)
    print(f"  body acceleration vs closed form, {n_speeds} speeds: worst rel. error "
          f"{err_closed.max():.2e} (at {speeds[np.argmax(err_closed)]:.3g} m/s)")
    # every output of the model route equals the vehicle route
    mats = model.road_matrices()
    idx = {name: model.output_index(name) for name in OUTPUTS}
    quad_err = {name: 0.0 for name in OUTPUTS}
    quad_err["weighted"] = 0.0
    t0 = time.perf_counter()
    print(f"  quad of the spectrum (epsrel 1e-12, 189 pieces) at {QUAD_SPEEDS} m/s:")
    for v in QUAD_SPEEDS:
        res = white_road_rms(model, v, gd)
        q = intensity(v, gd)
        parts = []
        for name in OUTPUTS:
            want = spectral_rms(*mats, idx[name], q)
            e = abs(res.rms[name] / want - 1)
            quad_err[name] = max(quad_err[name], e)
            parts.append(f"{OUTPUTS[name][1]} {res.rms[name]:.6g} ({e:.1e})")
        want = spectral_rms(*mats, idx["body_acceleration"], q, weight="Wk")
        got = weighted_road_rms(model, v, gd)
        e = abs(got / want - 1)
        quad_err["weighted"] = max(quad_err["weighted"], e)
        parts.append(f"Wk body acc {got:.6g} ({e:.1e})")
        print(f"    V = {v:4g}: " + "; ".join(parts))
    print(f"    (quad took {time.perf_counter() - t0:.1f} s; rel. error in parentheses)")
    print("  worst rel. error vs quad: " + ", ".join(
        f"{OUTPUTS[k][1] if k in OUTPUTS else 'Wk body acc'} {e:.1e}"
        for k, e in quad_err.items()))
    return {"costs": costs, "err_closed": float(err_closed.max()), "quad_err": quad_err,
            "speeds": speeds, "mats": mats, "idx": idx}


def part_simulated(car: QuarterCar, gd: float, speeds: np.ndarray, target: float,
                   exact: dict, n_sweep: int) -> dict:
    sys_ss = car.statespace()
    model = car.model()
    rows = [exact["idx"][name] for name in OUTPUTS]
    sigma = float(-np.linalg.eigvals(exact["mats"][0]).real.max())  # slowest decay [1/s]
    print(f"\n[2] simulated: Gaussian realisations (spacing {SPACING:g} m, {DURATION:g} s of "
          f"road each, so {DURATION * speeds[0]:g}-{DURATION * speeds[-1]:g} m), control "
          f"{control.__version__} forced_response on car.statespace() from rest, first "
          f"{WARMUP:g} s dropped (the bounce transient's square down by "
          f"{math.exp(-2 * sigma * WARMUP):.0e}), mean square over the samples;")
    print(f"    realisations added (at least {MIN_REALISATIONS}) until every r.m.s. "
          f"{CONFIDENCE:.0%} half-width <= {target:.0%}; {speeds.size} speeds (not "
          f"{n_sweep}: that would take hours, see the projection)")
    print("    columns: estimate, its half-width; exact (Lyapunov); band-limited exact "
          "(cosine sum on n_k = k/L); band-limited, road linear between samples (what the "
          "simulation estimates); error of the estimate vs exact and vs the latter")
    lyap = exact["costs"]["white_road_rms(QuarterCar)"]
    lyap_model = exact["costs"]["white_road_rms(QuarterCar.model())"]
    runs = []
    for i, v in enumerate(speeds):
        run = simulate_speed(sys_ss, float(v), gd, target, seed0=100_000 * (i + 1))
        ex = white_road_rms(model, float(v), gd).rms
        bl = band_limited(exact["mats"], float(v), gd, run["length"], SPACING, rows)
        run["exact"] = np.array([ex[name] for name in OUTPUTS])
        run["band"] = bl
        runs.append(run)
        print(f"  V = {v:5.2f} m/s: {run['realisations']} realisations x {run['length']:g} m"
              f" = {run['road'] / 1e3:.1f} km ({run['steps'] / 1e6:.2f} M steps), cost "
              f"{run['cost']:.2f} s ({run['cost'] / run['steps'] * 1e6:.2f} us/step); "
              f"cost ratio simulated / Lyapunov: {run['cost'] / lyap:.0f}x")
        for j, (_, lab, unit) in enumerate(OUTPUTS.values()):
            est, half = run["rms"][j], 0.5 * (run["high"][j] - run["low"][j])
            e_ex = est / run["exact"][j] - 1
            e_bl = est / bl["sampled"][j] - 1
            print(f"    {lab:<10} {est:10.5g} +- {half:<8.2g} ({run['rel'][j]:.2%}) exact "
                  f"{run['exact'][j]:10.5g}  band {bl['plain'][j]:10.5g} "
                  f"({bl['plain'][j] / run['exact'][j] - 1:+.2%})  linear "
                  f"{bl['sampled'][j]:10.5g} ({bl['sampled'][j] / run['exact'][j] - 1:+.2%})"
                  f"  err {e_ex:+.2%} vs exact, {e_bl:+.2%} vs linear {unit}")
    # projection: the realisations needed do not depend on the speed (each spans the same
    # time), the samples of each grow with it; the cost is the measured cost per sample
    mean_count = float(np.mean([r["realisations"] for r in runs]))
    per_step = sum(r["cost"] for r in runs) / sum(r["steps"] for r in runs)
    sweep = np.linspace(V_MIN, V_MAX, n_sweep)
    projected = float(np.sum(mean_count * (np.round(DURATION * sweep / SPACING) + 1))
                      * per_step)
    per_metre = sum(r["cost"] for r in runs) / sum(r["road"] for r in runs)
    print(f"  cost ratio simulated / Lyapunov (white_road_rms(QuarterCar), {lyap * 1e3:.3f} "
          "ms/speed) per speed: " + ", ".join(f"{r['speed']:g} m/s {r['cost'] / lyap:.0f}x"
                                               for r in runs))
    print(f"  {per_step * 1e6:.2f} us per sample ({per_metre * 1e3:.3f} ms per road metre), "
          f"{mean_count:.0f} realisations per speed on average")
    print(f"  projected cost of {n_sweep} speeds {V_MIN:g}-{V_MAX:g} m/s: {mean_count:.0f} "
          f"realisations x {DURATION:g} s x V / {SPACING:g} m samples each, at "
          f"{per_step * 1e6:.2f} us: {projected:.0f} s ({projected / 3600:.2f} h), against "
          f"{lyap * n_sweep:.2f} s for Lyapunov (QuarterCar; {lyap_model * n_sweep:.2f} s "
          "with its model)")
    return {"runs": runs, "projected": projected, "lyap": lyap, "lyap_model": lyap_model,
            "per_metre": per_metre}


def part_hybrid(car: QuarterCar, gd: float, realisations: int, length: float) -> dict:
    model = car.model()
    names = tuple(OUTPUTS)
    rows = [model.output_index(name) for name in names]
    exact = white_road_rms(model, HYBRID_SPEED, gd).rms
    bl = band_limited(model.road_matrices(), HYBRID_SPEED, gd, length, HYBRID_SPACING, rows)
    print(f"\n[3] exact hybrid runs on realisations: realisation_rms at {HYBRID_SPEED:g} m/s, "
          f"{realisations} realisations x {length:g} m, spacing {HYBRID_SPACING:g} m, warm-up "
          f"{HYBRID_WARMUP:g} m, seed 0, serial")
    out = {}
    for label, damper in (("JounceRebound(1600, 0.4)", JounceRebound(1600.0, 0.4)),
                          ("LinearDamper(1000)", LinearDamper(1000.0))):
        t0 = time.perf_counter()
        res = realisation_rms(car, damper, HYBRID_SPEED, gd, realisations=realisations,
                              length=length, spacing=HYBRID_SPACING, warmup=HYBRID_WARMUP,
                              seed=0, outputs=names, progress=False)
        cost = time.perf_counter() - t0
        print(f"  {label}: {cost:.1f} s, {cost / res.realisations:.2f} s/realisation, "
              f"{cost / (res.realisations * length) * 1e3:.1f} ms per road metre "
              f"({res.realisations} ok, {len(res.failed)} failed)")
        holds = {}
        for j, name in enumerate(names):
            lab, unit = OUTPUTS[name][1], OUTPUTS[name][2]
            half = 0.5 * (res.high[name] - res.low[name])
            line = (f"    {lab:<10} {res.rms[name]:10.5g} +- {half:<8.2g} "
                    f"({res.relative_halfwidth(name):.1%}), interval [{res.low[name]:.5g}, "
                    f"{res.high[name]:.5g}] {unit}")
            if isinstance(damper, LinearDamper):
                lin = float(bl["continuous"][j])
                holds[name] = (res.low[name] <= exact[name] <= res.high[name],
                               res.low[name] <= lin <= res.high[name])
                line += (f"; Lyapunov {exact[name]:.5g}: "
                         f"{'inside' if holds[name][0] else 'OUTSIDE'}; band-limited, road "
                         f"linear between samples {lin:.5g} "
                         f"({lin / exact[name] - 1:+.2%}): "
                         f"{'inside' if holds[name][1] else 'OUTSIDE'}")
            print(line)
        out[label] = {"cost": cost, "per_realisation": cost / res.realisations,
                      "per_metre": cost / (res.realisations * length), "res": res,
                      "holds": holds}
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true",
                    help="3 simulated speeds to 2 %%, 200 Lyapunov speeds, 4 hybrid runs")
    args = ap.parse_args()
    n_speeds = 200 if args.quick else 1000
    sim_speeds = np.linspace(5.0, 40.0, 3 if args.quick else 5)
    target = 0.02 if args.quick else 0.01
    hybrid_n, hybrid_len = (4, 120.0) if args.quick else (8, 200.0)
    t_start = time.perf_counter()
    gd = class_roughness(ROAD_CLASS)
    car = QuarterCar(MS, MU, KS, CS, KT)
    print("Quarter car on an ISO 8608 class C road: exact r.m.s. (Lyapunov) vs simulated "
          "realisations")
    print(f"python {platform.python_version()}, numpy {np.__version__}, scipy "
          f"{scipy.__version__}, control {control.__version__}, {platform.machine()}")
    print(f"car: ms {MS:g} kg, mu {MU:g} kg, ks {KS:g} N/m, cs {CS:g} N s/m, kt {KT:g} N/m; "
          f"road class {ROAD_CLASS}: Gd(n0) = {gd:g} m^3, n0 = {N0:g} cycle/m, w = 2")

    exact = part_exact(car, gd, n_speeds)
    sim = part_simulated(car, gd, sim_speeds, target, exact, n_speeds)
    hyb = part_hybrid(car, gd, hybrid_n, hybrid_len)

    costs = exact["costs"]
    runs = sim["runs"]
    width = 92
    print("\n" + "=" * width)
    print("summary")
    print(f"exact white_road_rms {costs['white_road_rms(QuarterCar)'] * 1e3:.3f} ms/speed "
          f"(QuarterCar), {costs['white_road_rms(QuarterCar.model())'] * 1e3:.3f} ms/speed "
          f"(model); weighted Wk {costs['weighted_road_rms(QuarterCar), Wk'] * 1e3:.3f} / "
          f"{costs['weighted_road_rms(QuarterCar.model()), Wk'] * 1e3:.3f} ms/speed")
    qe = exact["quad_err"]
    print(f"exact accuracy: body acc vs closed form {exact['err_closed']:.1e} ({n_speeds} "
          f"speeds); vs quad: travel {qe['suspension_travel']:.1e}, tyre force "
          f"{qe['tyre_force']:.1e}, Wk body acc {qe['weighted']:.1e}")
    counts = ", ".join(str(r["realisations"]) for r in runs)
    spent = ", ".join(f"{r['cost']:.1f}" for r in runs)
    at = ", ".join(f"{r['speed']:g}" for r in runs)
    print(f"simulated to {target:.0%} (95 %): {counts} realisations, {spent} s at {at} m/s")
    worst = max(abs(r["rms"][j] / r["exact"][j] - 1) for r in runs for j in range(3))
    worst_lin = max(abs(r["rms"][j] / r["band"]["sampled"][j] - 1) for r in runs
                    for j in range(3))
    band_worst = min(r["band"]["sampled"][j] / r["exact"][j] - 1 for r in runs
                     for j in range(3))
    print(f"simulated worst error vs exact {worst:.2%}; vs band-limited (linear road) "
          f"{worst_lin:.2%}; band-limited (linear road) vs exact down to {band_worst:+.2%}")
    for r in runs:
        print(f"cost ratio simulated / Lyapunov at {r['speed']:g} m/s: "
              f"{r['cost'] / sim['lyap']:.0f}x")
    total = sum(r["cost"] for r in runs)
    lyap_total = sim["lyap"] * len(runs)
    print(f"cost ratio simulated / Lyapunov over the {len(runs)} speeds: "
          f"{total / lyap_total:.0f}x ({total / (sim['lyap_model'] * len(runs)):.0f}x against "
          f"the prebuilt model)")
    print(f"projected simulated cost of {n_speeds} speeds: {sim['projected']:.0f} s "
          f"({sim['projected'] / 3600:.1f} h) against {sim['lyap'] * n_speeds:.2f} s: "
          f"cost ratio {sim['projected'] / (sim['lyap'] * n_speeds):.0f}x")
    for label, h in hyb.items():
        res = h["res"]
        hw = ", ".join(f"{OUTPUTS[n][1]} {res.relative_halfwidth(n):.1%}" for n in OUTPUTS)
        line = (f"hybrid {label}: {h['per_realisation']:.2f} s/realisation, "
                f"{h['per_metre'] * 1e3:.1f} ms/m; half-widths {hw}")
        if h["holds"]:
            inside = sum(v[0] for v in h["holds"].values())
            line += f"; Lyapunov inside the interval for {inside} of {len(h['holds'])}"
        print(line)
    print(f"cost per road metre: forced_response {sim['per_metre'] * 1e3:.3f} ms (spacing "
          f"{SPACING:g} m), hybrid {next(iter(hyb.values()))['per_metre'] * 1e3:.1f} ms "
          f"(spacing {HYBRID_SPACING:g} m)")
    print(f"total benchmark time {time.perf_counter() - t_start:.1f} s")
    print("=" * width)
    return 0


if __name__ == "__main__":
    sys.exit(main())
