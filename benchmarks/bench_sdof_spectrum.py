"""Cost and accuracy of the exact SDOF peak spectrum against a python-control loop.

Normalised SDOF (``wn = 1``, time ``theta = wn t``) crossing a versed-sine bump::

    z'' + 2 zeta z' + z = -y''(theta),  y = (1 - cos(r theta)) / 2 on [0, 2 pi / r]

with ``x = z + y`` and ``x'' = -z - 2 zeta z'``. Peaks are ``max |q|`` over ``t >= 0``
for the acceleration ``x''``, displacement ``x`` and relative displacement ``z``.

Three ways of computing them:

* exact: ``suspension_ctrl.engine.closed_form.normalised_peaks`` on the whole spectrum at once;
* competitor: one ``control.forced_response`` call per point on a uniform grid, peaks
  read as the largest ``|output|`` among the samples, step set by a convergence study
  run here (target: peak acceleration relative error <= 1e-3);
* reference: SciPy DOP853 (rtol 1e-12, atol 1e-14) in two pieces split at the bump's
  end, dense output, each peak refined by a bounded scalar maximisation. Written here,
  independent of ``suspension_ctrl``.

Run ``.venv/bin/python benchmarks/bench_sdof_spectrum.py`` (``--quick`` for a smaller
spectrum and subsets, ``--check-all`` to run the reference on every spectrum point).
"""

from __future__ import annotations

import argparse
import math
import platform
import sys
import time

import control
import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from suspension_ctrl.engine.closed_form import normalised_peaks
from suspension_ctrl.models.sdof import SDOF, SDOF_OUTPUTS, sdof_statespace

TWO_PI = 2.0 * math.pi
QUANTITIES = ("acceleration", "displacement", "relative_displacement")
#: forced_response output rows of each quantity (normalised model: x, x_ddot, z).
OUTPUT_ROW = {
    "acceleration": SDOF_OUTPUTS.index("x_ddot"),
    "displacement": SDOF_OUTPUTS.index("x"),
    "relative_displacement": SDOF_OUTPUTS.index("z"),
}
ZETAS = (0.1, 0.3, 0.9)
R_MIN, R_MAX = 0.1, 100.0
#: Natural periods simulated after the bump (tau up to 1 + RESIDUAL_PERIODS * r).
RESIDUAL_PERIODS = 3
FR_TOL = 1e-3  # competitor's target on the peak acceleration
GOAL_SPEEDUP, GOAL_ERROR = 1000.0, 1e-9
GOAL_US = 5.0  # exact method's cost per point [us], best of 3 on the whole spectrum
#: Convergence-study points (r, zeta) and the steps-per-shortest-period candidates.
CONV_R = (0.1, 0.3, 1.0, 3.0, 10.0, 100.0)
CONV_ZETA = (0.1, 0.9)
N_CANDIDATES = tuple(int(round(8 * 2 ** (k / 2))) for k in range(13))  # 8 .. 512
REF_SAMPLES_PER_PERIOD = 200


# --------------------------------------------------------------------------- reference
def reference_peaks(r: float, zeta: float, rtol: float = 1e-12, atol: float = 1e-14) -> dict:
    """Peaks of |x''|, |x|, |z| from DOP853 with dense output, refined by Brent's method."""
    th_end = TWO_PI / r
    th_stop = th_end + RESIDUAL_PERIODS * TWO_PI

    def during(th, s):
        return [s[1], -0.5 * r * r * math.cos(r * th) - 2.0 * zeta * s[1] - s[0]]

    def after(th, s):
        return [s[1], -2.0 * zeta * s[1] - s[0]]

    opts = dict(method="DOP853", rtol=rtol, atol=atol, dense_output=True)
    sol1 = solve_ivp(during, (0.0, th_end), [0.0, 0.0], **opts)
    sol2 = solve_ivp(after, (th_end, th_stop), sol1.y[:, -1], **opts)
    if not (sol1.success and sol2.success):
        raise RuntimeError(f"reference integration failed at r={r}, zeta={zeta}")

    def quantity(name, sol, on_bump):
        def q(th):
            zz, zd = sol.sol(th)
            if name == "acceleration":
                return -zz - 2.0 * zeta * zd
            if name == "displacement":
                return zz + (0.5 * (1.0 - np.cos(r * th)) if on_bump else 0.0)
            return zz

        return q

    # each segment sampled at REF_SAMPLES_PER_PERIOD per period of its fastest oscillation
    segments = [
        (sol1, True, 0.0, th_end, min(TWO_PI, th_end)),
        (sol2, False, th_end, th_stop, TWO_PI),
    ]
    out = {}
    for name in QUANTITIES:
        best = 0.0
        for sol, on_bump, a, b, period in segments:
            q = quantity(name, sol, on_bump)
            n = int(math.ceil((b - a) / period * REF_SAMPLES_PER_PERIOD))
            th = np.linspace(a, b, n + 1)
            s = np.abs(q(th))
            best = max(best, s[0], s[-1])
            # refine every sampled local maximum within 1e-3 of the sampled maximum, the
            # segment's ends included (a maximum just inside an end lies between the end
            # sample and its neighbour)
            ext = np.concatenate([[-np.inf], s, [-np.inf]])
            peak = (ext[1:-1] >= ext[:-2]) & (ext[1:-1] >= ext[2:]) & (s >= (1 - 1e-3) * s.max())
            for i in np.flatnonzero(peak):
                sign = 1.0 if q(th[i]) >= 0 else -1.0
                res = minimize_scalar(
                    lambda t, q=q, sign=sign: -sign * float(q(t)),
                    bounds=(th[max(i - 1, 0)], th[min(i + 1, n)]),
                    method="bounded",
                    options={"xatol": 1e-13},
                )
                best = max(best, s[i], -res.fun)
        out[name] = best
    return out


# --------------------------------------------------------------------------- competitor
def fr_grid(r: float, n_per: int) -> tuple[np.ndarray, np.ndarray, int]:
    """Uniform times ``theta`` with at least ``n_per`` steps per shortest period (natural
    ``2 pi`` or bump ``2 pi / r``), the bump's end a grid point, up to
    ``RESIDUAL_PERIODS`` natural periods after the bump; also the inputs ``[y, y']``."""
    th_end = TWO_PI / r
    n_bump = max(n_per, int(math.ceil(n_per / r)))  # steps across the bump
    dt = th_end / n_bump
    n_total = n_bump + int(math.ceil(RESIDUAL_PERIODS * TWO_PI / dt))
    k = np.arange(n_total + 1)
    t = k * dt
    t[n_bump] = th_end  # exactly (at most an ulp away from k * dt anyway)
    on = k <= n_bump
    phase = TWO_PI * k[on] / n_bump
    u = np.zeros((2, t.size))
    u[0, on] = 0.5 * (1.0 - np.cos(phase))
    u[1, on] = 0.5 * r * np.sin(phase)
    return t, u, n_total


_SYSTEMS: dict[float, control.StateSpace] = {}


def fr_system(zeta: float) -> control.StateSpace:
    if zeta not in _SYSTEMS:
        _SYSTEMS[zeta] = sdof_statespace(SDOF(wn=1.0, zeta=zeta))
    return _SYSTEMS[zeta]


def fr_peaks(r: float, zeta: float, n_per: int) -> tuple[dict, int]:
    """Sampled peaks from one ``control.forced_response`` call; also the step count."""
    t, u, n_steps = fr_grid(r, n_per)
    resp = control.forced_response(fr_system(zeta), T=t, U=u)
    y = resp.outputs
    return {q: float(np.max(np.abs(y[OUTPUT_ROW[q]]))) for q in QUANTITIES}, n_steps


# --------------------------------------------------------------------------- helpers
def rel(a: float | np.ndarray, b: float | np.ndarray) -> np.ndarray:
    return np.abs(np.asarray(a) - np.asarray(b)) / np.abs(np.asarray(b))


def spread(n_r: int, n_sub: int) -> np.ndarray:
    """Indices of ``n_sub`` points evenly spread (in log r) over ``n_r`` per zeta."""
    return np.unique(np.round(np.linspace(0, n_r - 1, n_sub)).astype(int))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller spectrum and subsets")
    ap.add_argument(
        "--check-all",
        action="store_true",
        help="also run the reference on every spectrum point (about 2 minutes more)",
    )
    args = ap.parse_args()
    n_r = 200 if args.quick else 1334  # ratios per zeta
    n_ref = 20 if args.quick else 100  # reference points per zeta
    fr_every = 2  # forced_response on every other reference point
    n_repeat = 1 if args.quick else 3  # timed runs of the forced_response loop
    t_start = time.perf_counter()

    print("SDOF versed-sine bump: exact peak spectrum vs python-control forced_response loop")
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__},"
        f" control {control.__version__}, {platform.machine()}"
    )
    ratios = np.logspace(math.log10(R_MIN), math.log10(R_MAX), n_r)
    r_all = np.tile(ratios, len(ZETAS))
    z_all = np.repeat(ZETAS, n_r)
    npts = r_all.size
    print(
        f"spectrum: {n_r} ratios log-spaced in [{R_MIN:g}, {R_MAX:g}] x zeta in {ZETAS}"
        f" = {npts} points; quantities {', '.join(QUANTITIES)}"
    )

    # ---- exact -------------------------------------------------------------------
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        exact = normalised_peaks(r_all, z_all, quantities=list(QUANTITIES))
        times.append(time.perf_counter() - t0)
    t_exact = min(times)
    us_exact = t_exact / npts * 1e6
    print(
        f"\n[exact] normalised_peaks on {npts} points: best of 3 = {t_exact:.4f} s"
        f" ({', '.join(f'{x:.4f}' for x in times)}) -> {us_exact:.2f} us/point"
    )

    # ---- reference subset --------------------------------------------------------
    sub = np.arange(n_r) if args.check_all else spread(n_r, n_ref)
    ref_idx = np.concatenate([j * n_r + sub for j in range(len(ZETAS))])
    t0 = time.perf_counter()
    ref = {q: np.empty(ref_idx.size) for q in QUANTITIES}
    for k, i in enumerate(ref_idx):
        p = reference_peaks(float(r_all[i]), float(z_all[i]))
        for q in QUANTITIES:
            ref[q][k] = p[q]
    t_ref = time.perf_counter() - t0
    print(
        f"\n[reference] DOP853 rtol=1e-12 atol=1e-14 + bounded refinement on {ref_idx.size}"
        f" points ({sub.size} per zeta): {t_ref:.1f} s ({t_ref / ref_idx.size * 1e3:.1f} ms/point)"
    )
    # self-consistency of the reference: tighter tolerances on a few points
    chk = [(r, z) for r in (0.1, 1.0, 100.0) for z in (0.1, 0.9)]
    d, d_at = 0.0, None
    for r, z in chk:
        a = reference_peaks(r, z)
        b = reference_peaks(r, z, rtol=1e-13, atol=1e-15)
        for q in QUANTITIES:
            if float(rel(a[q], b[q])) > d:
                d, d_at = float(rel(a[q], b[q])), (q, r, z)
    print(
        f"  reference self-check (rtol 1e-12 vs 1e-13) on {len(chk)} points: max rel diff {d:.1e}"
        f" ({d_at[0]} at r={d_at[1]:g}, zeta={d_at[2]:g})"
    )

    err_exact = {q: rel(exact[q].peak[ref_idx], ref[q]) for q in QUANTITIES}

    # ---- convergence study for the competitor's step --------------------------------
    print(
        f"\n[convergence] forced_response step dt = min(tp, tn) / N (bump's end on the grid,"
        f" run to tau = 1 + {RESIDUAL_PERIODS} r);"
    )
    print(
        f"  N = smallest candidate with worst peak-acceleration rel. error <= {FR_TOL:g} on"
        f" r in {CONV_R} x zeta in {CONV_ZETA}"
    )
    conv_pts = [(r, z) for z in CONV_ZETA for r in CONV_R]
    conv_ref = [reference_peaks(r, z)["acceleration"] for r, z in conv_pts]
    n_chosen = None
    print(f"  {'N':>5} {'worst rel err (accel)':>22} {'at (r, zeta)':>16}")
    for n_per in N_CANDIDATES:
        errs = [
            float(rel(fr_peaks(r, z, n_per)[0]["acceleration"], pr))
            for (r, z), pr in zip(conv_pts, conv_ref, strict=True)
        ]
        j = int(np.argmax(errs))
        print(f"  {n_per:>5} {errs[j]:>22.3e} {str(conv_pts[j]):>16}")
        if errs[j] <= FR_TOL:
            n_chosen = n_per
            break
    if n_chosen is None:
        print("  no candidate met the tolerance; using the finest")
        n_chosen = N_CANDIDATES[-1]

    # ---- competitor on its subset, stepping N up if a subset point misses 1e-3 -------
    fr_sub = np.flatnonzero(
        np.isin(
            ref_idx,
            np.concatenate([j * n_r + spread(n_r, n_ref)[::fr_every] for j in range(len(ZETAS))]),
        )
    )
    fr_idx = ref_idx[fr_sub]
    fr_ref = {q: ref[q][fr_sub] for q in QUANTITIES}
    while True:
        fr = {q: np.empty(fr_idx.size) for q in QUANTITIES}
        steps = np.empty(fr_idx.size, int)
        t0 = time.perf_counter()
        for k, i in enumerate(fr_idx):
            p, steps[k] = fr_peaks(float(r_all[i]), float(z_all[i]), n_chosen)
            for q in QUANTITIES:
                fr[q][k] = p[q]
        t_fr = time.perf_counter() - t0
        err_fr = {q: rel(fr[q], fr_ref[q]) for q in QUANTITIES}
        worst = float(err_fr["acceleration"].max())
        if worst <= FR_TOL or n_chosen == N_CANDIDATES[-1]:
            break
        nxt = N_CANDIDATES[N_CANDIDATES.index(n_chosen) + 1]
        print(f"  N={n_chosen}: subset worst accel error {worst:.2e} > {FR_TOL:g}; N -> {nxt}")
        n_chosen = nxt
    fr_times = [t_fr]
    per_point = np.empty(fr_idx.size)
    for _ in range(n_repeat - 1):  # further timed runs of the same loop
        t0 = time.perf_counter()
        for k, i in enumerate(fr_idx):
            t1 = time.perf_counter()
            fr_peaks(float(r_all[i]), float(z_all[i]), n_chosen)
            per_point[k] = time.perf_counter() - t1
        fr_times.append(time.perf_counter() - t0)
    t_fr = min(fr_times)
    ms_fr = t_fr / fr_idx.size * 1e3
    print(
        f"\n[forced_response] N = {n_chosen} steps per shortest period, {fr_idx.size} points"
        f" ({fr_idx.size // len(ZETAS)} per zeta, spread over r): best of {len(fr_times)} ="
        f" {t_fr:.2f} s ({', '.join(f'{x:.2f}' for x in fr_times)}) -> {ms_fr:.2f} ms/point"
    )
    print(
        f"  {steps.min()}..{steps.max()} steps/point (mean {steps.mean():.0f});"
        " grid: dt = (2 pi / r) / max(N, ceil(N / r)), to tau = 1 + 3 r"
    )
    if n_repeat > 1:
        r_fr = r_all[fr_idx]
        parts = []
        for lo, hi in ((0.1, 1.0), (1.0, 10.0), (10.0, 100.0 + 1e-9)):
            m = (r_fr >= lo) & (r_fr < hi)
            parts.append(f"r in [{lo:g}, {hi:.0f}): {per_point[m].mean() * 1e3:.1f}")
        print("  ms/point (last run) by range: " + "; ".join(parts))
    print(f"  worst peak-acceleration rel. error on these points: {worst:.2e} (target {FR_TOL:g})")

    # ---- exact points worse than the goal ------------------------------------------
    bad = [(q, k) for q in QUANTITIES for k in np.flatnonzero(err_exact[q] > GOAL_ERROR)]
    if bad:
        print(f"\n[exact] {len(bad)} (quantity, point) pairs with rel. error > {GOAL_ERROR:g}:")
        print(
            f"  {'quantity':<22} {'r':>12} {'zeta':>5} {'exact':>20}"
            f" {'reference':>20} {'rel err':>9}"
        )
        for q, k in bad:
            i = ref_idx[k]
            print(
                f"  {q:<22} {r_all[i]:>12.6g} {z_all[i]:>5g} {exact[q].peak[i]:>20.14g}"
                f" {ref[q][k]:>20.14g} {err_exact[q][k]:>9.2e}"
            )
    else:
        print(
            f"\n[exact] all {ref_idx.size} reference points within {GOAL_ERROR:g}"
            " for every quantity"
        )

    # ---- table ---------------------------------------------------------------------
    ratio = (t_fr / fr_idx.size) / (t_exact / npts)
    we = max(float(err_exact[q].max()) for q in QUANTITIES)
    print("\n" + "=" * 86)
    print(f"{'method':<34} {'cost/point':>12} {'worst rel. error vs reference':>38}")
    print(f"{'':<34} {'':>12} {'accel':>12} {'displ':>12} {'rel displ':>12}")
    print("-" * 86)
    rows = [
        (
            f"exact normalised_peaks ({npts} pts)",
            f"{us_exact:.2f} us",
            err_exact,
            f"{ref_idx.size} pts",
        ),
        (
            f"forced_response loop N={n_chosen} ({fr_idx.size} pts)",
            f"{ms_fr * 1e3:.0f} us",
            err_fr,
            f"{fr_idx.size} pts",
        ),
    ]
    for name, cost, errs, _ in rows:
        e = [f"{float(errs[q].max()):.2e}" for q in QUANTITIES]
        print(f"{name:<34} {cost:>12} {e[0]:>12} {e[1]:>12} {e[2]:>12}")
    print("-" * 86)
    for label, errs, idx in (("exact", err_exact, ref_idx), ("forced_response", err_fr, fr_idx)):
        where = []
        for q in QUANTITIES:
            k = int(np.argmax(errs[q]))
            where.append(f"{q} (r={r_all[idx[k]]:.4g}, zeta={z_all[idx[k]]:g})")
        print(f"worst {label} at: " + ", ".join(where))
    print(f"cost ratio forced_response / exact per point: {ratio:.0f}x")
    print(f"errors measured on {ref_idx.size} (exact) and {fr_idx.size} (forced_response) points")
    print("=" * 86)
    ok_speed, ok_err = ratio >= GOAL_SPEEDUP, we <= GOAL_ERROR
    ok_us = us_exact <= GOAL_US
    print(
        f"goal: >= {GOAL_SPEEDUP:.0f}x cheaper per point: {'MET' if ok_speed else 'NOT MET'}"
        f" ({ratio:.0f}x); rel. error <= {GOAL_ERROR:g}: {'MET' if ok_err else 'NOT MET'}"
        f" (worst {we:.2e})"
    )
    print(
        f"exact {us_exact:.2f} us/pt (target <= {GOAL_US:g} us): {'MET' if ok_us else 'NOT MET'}"
    )
    print(f"GOAL {'MET' if ok_speed and ok_err and ok_us else 'NOT MET'}")
    print(f"total benchmark time {time.perf_counter() - t_start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
