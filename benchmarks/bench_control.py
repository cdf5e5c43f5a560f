"""Cost and accuracy of the exact on-off skyhook quarter car against solve_ivp with events.

The quarter car ``QuarterCar(300, 35, 2e4, 1500, 2e5)`` (``ms`` kg, ``mu`` kg, ``ks`` N/m,
``cs`` N s/m, ``kt`` N/m) with the on-off skyhook law ``skyhook(800, 2000)`` on its damper
(``c = 2000`` N s/m when ``xs' z' > 0``, else 800; ``z' = xs' - xu'``) crosses versed-sine
bumps 0.05 m high, 500 lengths geometric from 0.1 to 10 m, at 10 m/s. The script
checks ``res.sliding`` on every run and lists the runs held on the switching surface
``xs' = 0`` (Filippov), and the bumps where the competitor's switches differ. Peaks of
the body acceleration, the suspension travel and the tyre force, three ways:

* exact: ``suspension_ctrl.hybrid.study.bump_response(car, law, bump, 10.0)``, one call
  per bump (there is no sweep over bumps; ``control_peaks_sweep`` sweeps speeds), each
  coefficient switch a root of the exact segment, the run ending (``res.run_end``) once
  the energy bound shows that no later value can exceed the peaks;
* competitor: ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-8, atol 1e-2 rtol times
  the scales: ``hb`` for positions, ``hb w`` for velocities) on the equations written
  from the physics, in pieces of constant coefficient between terminal events on
  ``xs'``, ``xu'`` and ``z'`` (each crossing out of the current sign) and split at the
  bump's end, up to the exact run's ``run_end``; dense output, each step sampled at 8
  points, every sampled local maximum of ``|q|`` within 1e-2 of the largest refined by a
  bounded ``minimize_scalar``;
* reference: the same at rtol 1e-12 (atol 1e-2 rtol times the scales), candidates
  refined to ``xatol`` 1e-13 s, on 20 of the bumps; it is checked against the tests'
  ``quarter_car_reference`` (``tests/test_control_laws.py``, its 0.5 m bump).

The exact and competitor runs are timed in turn on blocks of 25 bumps, so that both see
the same load on a shared machine.

Goal: the exact runs at least 50 times cheaper than the competitor, at relative error
<= 1e-9 against the reference. Run ``.venv/bin/python benchmarks/bench_control.py``
(``--quick`` for 50 bumps, 6 checked; ``--profile`` to print a cProfile of the exact
runs).
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time
from pathlib import Path

import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from suspension_ctrl.hybrid.control import skyhook  # noqa: E402
from suspension_ctrl.hybrid.study import bump_response  # noqa: E402
from suspension_ctrl.models.quarter_car import QuarterCar  # noqa: E402
from suspension_ctrl.roads.profiles import VersedSineBump  # noqa: E402

MS, MU, KS, CS, KT = 300.0, 35.0, 2.0e4, 1500.0, 2.0e5
C_MIN, C_MAX = 800.0, 2000.0
HEIGHT, SPEED = 0.05, 10.0
LENGTHS = (0.1, 10.0)
KEYS = ("body_acceleration", "suspension_travel", "tyre_force")
GOAL_RATIO, GOAL_ERROR = 50.0, 1e-9
BLOCK = 25


def coefficient(body: float, rate: float) -> float:
    """The on-off skyhook written out: ``c_max`` when ``xs' z' > 0``."""
    return C_MAX if body * rate > 0 else C_MIN


def event_driven(length: float, t_end: float, rtol: float, method: str = "DOP853",
                 xatol: float = 1e-9, per_step: int = 8) -> tuple[np.ndarray, np.ndarray]:
    """solve_ivp of the quarter car under the on-off skyhook from event to event.

    Returns the peaks of ``KEYS`` and the times of the coefficient switches [s].
    """
    tp = length / SPEED
    w = 2.0 * math.pi / tp
    h = HEIGHT / 2.0
    scale = np.array([HEIGHT, HEIGHT * w, HEIGHT, HEIGHT * w])
    atol = 1e-2 * rtol * scale

    def rhs(t, x, c):
        xs, vs, xu, vu = x
        y = h * (1.0 - math.cos(w * t)) if t < tp else 0.0
        f = KS * (xs - xu) + c * (vs - vu)
        return [vs, -f / MS, vu, (f + KT * (y - xu)) / MU]

    def make(i, sign):
        def ev(t, x, c):
            return (x[1], x[3], x[1] - x[3])[i]
        ev.terminal = True
        ev.direction = -sign  # only the crossing out of the current sign
        return ev

    # just after 0 the road lifts the wheel, then the body; the damper is compressed
    signs = [1.0, 1.0, -1.0]
    t, x = 0.0, np.zeros(4)
    pieces, switches = [], []
    while t < t_end and len(pieces) < 10_000:
        c = coefficient(signs[0], signs[2])
        stop = tp if t < tp else t_end
        sol = solve_ivp(rhs, (t, min(stop, t_end)), x, method=method, rtol=rtol,
                        atol=atol, args=(c,), events=[make(i, signs[i]) for i in range(3)],
                        dense_output=True)
        if sol.t[-1] > sol.t[0]:
            pieces.append((sol, c))
        t, x = float(sol.t[-1]), sol.y[:, -1]
        if sol.status == 1:
            for i, te in enumerate(sol.t_events):
                if te.size:
                    signs[i] = -signs[i]
            if coefficient(signs[0], signs[2]) != c:
                switches.append(t)
    return peaks_of(pieces, tp, w, h, xatol, per_step), np.array(switches)


def peaks_of(pieces, tp, w, h, xatol, per_step):
    """Peaks of ``KEYS`` from the pieces' dense output: every step sampled at
    ``per_step`` points, the sampled local maxima within 1e-2 of the largest refined."""
    def road(t):
        return np.where(t < tp, h * (1.0 - np.cos(w * np.minimum(t, tp))), 0.0)

    def values(sol, c, t):
        xs, vs, xu, vu = sol.sol(t)
        return np.abs([-(KS * (xs - xu) + c * (vs - vu)) / MS, xs - xu,
                       KT * (road(t) - xu)])

    samples = []
    frac = np.linspace(0.0, 1.0, per_step + 1)[:-1]
    for sol, c in pieces:
        ts = sol.t
        grid = np.append((ts[:-1, None] + np.diff(ts)[:, None] * frac).ravel(), ts[-1])
        samples.append((sol, c, grid, values(sol, c, grid)))
    best = np.max([s[3].max(axis=1) for s in samples], axis=0)
    peaks = best.copy()
    for sol, c, grid, vals in samples:
        for k in range(len(KEYS)):
            q = vals[k]
            n = q.size
            left = np.concatenate(([-np.inf], q[:-1]))
            right = np.concatenate((q[1:], [-np.inf]))
            cand = np.flatnonzero((q >= left) & (q >= right) & (q >= (1 - 1e-2) * best[k]))
            for i in cand:
                lo, hi = grid[max(i - 1, 0)], grid[min(i + 1, n - 1)]
                if hi <= lo:
                    continue
                res = minimize_scalar(lambda tt, sol=sol, c=c, k=k: -values(
                    sol, c, np.array([tt]))[k, 0], bounds=(lo, hi), method="bounded",
                    options={"xatol": xatol})
                peaks[k] = max(peaks[k], -float(res.fun))
    return peaks


def competitor(length: float, t_end: float, method: str = "DOP853"):
    return event_driven(length, t_end, rtol=1e-8, method=method)


def reference(length: float, t_end: float, rtol: float = 1e-12):
    return event_driven(length, t_end, rtol=rtol, xatol=1e-13, per_step=16)


def exact(car, law, length: float):
    """Peaks, ``run_end`` [s], the sliding intervals [s] and the switch times [s]."""
    res = bump_response(car, law, VersedSineBump(height=HEIGHT, length=length), SPEED)
    sw = res.coefficient_switches()
    slides = []
    if res.sliding:
        ends = np.append(res.segment_starts[1:], res.run_end)
        slides = [(float(a), float(b)) for a, b, label in zip(
            res.segment_starts, ends, res.modes, strict=True) if "held at zero" in label]
    return np.array([res.peaks[k] for k in KEYS]), res.run_end, slides, sw[sw > 0]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="50 bumps, 6 checked")
    parser.add_argument("--profile", action="store_true",
                        help="cProfile of the exact runs (one more pass over the bumps)")
    args = parser.parse_args()
    t_start = time.perf_counter()
    n, n_check = (50, 6) if args.quick else (500, 20)
    lengths = np.geomspace(*LENGTHS, n)
    car = QuarterCar(MS, MU, KS, CS, KT)
    law = skyhook(C_MIN, C_MAX)
    print("On-off skyhook quarter car over versed-sine bumps: exact hybrid runs vs "
          "solve_ivp with events")
    print(f"python {platform.python_version()}, numpy {np.__version__}, scipy "
          f"{scipy.__version__}, {platform.machine()}")
    print(f"car: ms {MS:g} kg, mu {MU:g} kg, ks {KS:g} N/m, cs {CS:g} N s/m, kt {KT:g} N/m; "
          f"skyhook({C_MIN:g}, {C_MAX:g}); bumps {HEIGHT:g} m high, {n} lengths "
          f"{LENGTHS[0]:g}-{LENGTHS[1]:g} m (geometric) at {SPEED:g} m/s")
    exact(car, law, 1.0)  # warm up
    competitor(1.0, 0.5)
    t_exact = t_comp = 0.0
    ex, ends, slides, nsw, comp, comp_sw = [], [], [], [], [], []
    for block in np.array_split(lengths, max(n // BLOCK, 1)):
        t0 = time.perf_counter()
        got = [exact(car, law, float(L)) for L in block]
        t_exact += time.perf_counter() - t0
        ex += [g[0] for g in got]
        ends += [g[1] for g in got]
        slides += [g[2] for g in got]
        nsw += [g[3] for g in got]
        t0 = time.perf_counter()
        cg = [competitor(float(L), g[1]) for L, g in zip(block, got, strict=True)]
        t_comp += time.perf_counter() - t0
        comp += [c[0] for c in cg]
        comp_sw += [c[1] for c in cg]
    ex, comp, ends = np.array(ex), np.array(comp), np.array(ends)
    slid = [i for i in range(n) if slides[i]]
    print(f"sliding (res.sliding): False at {n - len(slid)} of {n} bumps, True at "
          f"{len(slid)}" + "".join(
              f"; L = {lengths[i]:.4f} m: held on xs' = 0 over " + ", ".join(
                  f"{a:.5f}-{b:.5f} s ({(b - a) * 1e3:.2f} ms)" for a, b in slides[i])
              for i in slid))
    # a run may end on a switch (nothing later can exceed its peaks): compare before it
    same, dt_sw, differ = 0, 0.0, []
    for i, (a, c, end) in enumerate(zip(nsw, comp_sw, ends, strict=True)):
        a, c = a[a < end - 1e-6], c[c < end - 1e-6]
        if a.size == c.size and np.all(np.abs(a - c) < 1e-6):
            same += 1
            dt_sw = max(dt_sw, float(np.max(np.abs(a - c), initial=0.0)))
        else:
            differ.append(i)
    counts = [s.size for s in nsw]
    print(f"coefficient switches per run (t > 0): exact {min(counts)}-{max(counts)}; "
          f"solve_ivp finds the same before run_end at {same} of {n} bumps (times within "
          f"{dt_sw:.1e} s); run_end {ends.min():.3f}-{ends.max():.3f} s")
    for i in differ:
        print(f"  L = {lengths[i]:.4f} m: exact {np.round(nsw[i], 5).tolist()}, "
              f"solve_ivp {np.round(comp_sw[i], 5).tolist()}")

    check = np.unique(np.round(np.linspace(0, n - 1, n_check)).astype(int))
    t0 = time.perf_counter()
    refs = np.array([reference(float(lengths[i]), float(ends[i]))[0] for i in check])
    t_ref = time.perf_counter() - t0
    err_exact_k = np.max(np.abs(ex[check] / refs - 1), axis=0)
    err_comp_k = np.max(np.abs(comp[check] / refs - 1), axis=0)
    err_exact, err_comp = float(err_exact_k.max()), float(err_comp_k.max())

    # the reference against the tests' own event-driven DOP853 (its bump is 0.5 m long)
    from tests.test_control_laws import BUMP, quarter_car_reference

    end05 = exact(car, law, BUMP.length)[1]
    _, want = quarter_car_reference("skyhook", SPEED, end05, C_MIN, C_MAX)
    mine = reference(BUMP.length, end05)[0]
    agree = max(abs(mine[j] / want[k] - 1) for j, k in enumerate(KEYS))
    tighter = reference(float(lengths[check[len(check) // 2]]),
                        float(ends[check[len(check) // 2]]), rtol=1e-13)[0]
    own = float(np.max(np.abs(refs[len(check) // 2] / tighter - 1)))

    # RK45 (solve_ivp's default) on a few bumps, for the choice of DOP853
    few = check[:: max(len(check) // 5, 1)]
    t0 = time.perf_counter()
    rk = np.array([competitor(float(lengths[i]), float(ends[i]), "RK45")[0] for i in few])
    t_rk = (time.perf_counter() - t0) / few.size
    err_rk = float(np.max(np.abs(rk / refs[np.searchsorted(check, few)] - 1)))
    t0 = time.perf_counter()
    for i in few:
        competitor(float(lengths[i]), float(ends[i]))
    t_dop_few = (time.perf_counter() - t0) / few.size
    t0 = time.perf_counter()
    fixed = np.array([competitor(float(lengths[i]), 3.0)[0] for i in few])
    t_fixed = (time.perf_counter() - t0) / few.size
    moved = float(np.max(np.abs(fixed / comp[few] - 1)))
    # the sliding runs against the event-driven reference (which has no sliding mode)
    slide_err = [(i, float(np.max(np.abs(ex[i] / reference(float(lengths[i]),
                                                            float(ends[i]))[0] - 1))))
                 for i in slid]

    print("peaks (first, middle, last bump):")
    for i in (0, n // 2, n - 1):
        print(f"  L = {lengths[i]:7.4f} m: " + ", ".join(
            f"{k} {ex[i, j]:.8g}" for j, k in enumerate(KEYS)))
    print(f"reference: DOP853 rtol 1e-12 on {check.size} bumps ({t_ref / check.size:.2f} "
          f"s/bump); vs the tests' quarter_car_reference (0.5 m bump) {agree:.1e}; vs "
          f"rtol 1e-13 at L = {lengths[check[len(check) // 2]]:.3g} m {own:.1e}")
    print("worst rel. error by output (" + ", ".join(KEYS) + "):")
    print("  exact      " + "  ".join(f"{e:.2e}" for e in err_exact_k))
    print("  solve_ivp  " + "  ".join(f"{e:.2e}" for e in err_comp_k))
    print(f"solve_ivp RK45 (the default) on {few.size} bumps: {t_rk * 1e3:.1f} ms/bump, "
          f"worst rel. error {err_rk:.2e} (DOP853 on the same: {t_dop_few * 1e3:.1f} "
          "ms/bump)")
    print(f"solve_ivp DOP853 to a fixed 3 s instead of run_end on the same: "
          f"{t_fixed * 1e3:.1f} ms/bump, peaks moved by {moved:.1e}")
    for i, e in slide_err:
        print(f"sliding bump L = {lengths[i]:.4f} m: exact peaks vs the event-driven "
              f"reference {e:.1e} (the reference crosses xs' = 0 instead of sliding)")
    ratio = t_comp / t_exact
    print(f"exact      {t_exact / n * 1e3:9.2f} ms/bump   worst rel. error "
          f"{err_exact:.2e} ({check.size} bumps against the reference)")
    print(f"solve_ivp  {t_comp / n * 1e3:9.2f} ms/bump   worst rel. error "
          f"{err_comp:.2e} (DOP853, rtol 1e-8)")
    print(f"cost ratio solve_ivp / exact: {ratio:.1f}x (goal >= {GOAL_RATIO:g}x): "
          f"{'MET' if ratio >= GOAL_RATIO else 'NOT MET'}")
    print(f"exact accuracy {err_exact:.1e} (goal <= {GOAL_ERROR:g}): "
          f"{'MET' if err_exact <= GOAL_ERROR else 'NOT MET'}")
    print(f"total benchmark time {time.perf_counter() - t_start:.1f} s")
    if args.profile:
        import cProfile
        import pstats

        prof = cProfile.Profile()
        prof.enable()
        for L in lengths:
            exact(car, law, float(L))
        prof.disable()
        stats = pstats.Stats(prof).strip_dirs()
        stats.sort_stats("cumulative").print_stats(22)
        stats.sort_stats("tottime").print_stats(12)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
