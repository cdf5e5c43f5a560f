"""Cost and accuracy of the exact quarter-car peak spectrum against a python-control loop.

Normalised quarter car (``ms = 1``, time ``theta = wn1 t`` with the springs-in-series
bounce frequency ``wn1**2 = ks kt / ((ks + kt) ms) = 1``, bump height ``hb = 1``)
crossing a versed-sine bump ``y = (1 - cos(r theta)) / 2`` on ``[0, 2 pi / r]``, 0
after::

    xs'' = -ks (xs - xu) - cs (xs' - xu')
    mu xu'' = ks (xs - xu) + cs (xs' - xu') + kt (y - xu)

with ``mu = mass_ratio``, ``ks = (1 + kt/ks) / (kt/ks)``, ``kt = stiffness_ratio ks`` and
``cs = 2 zeta sqrt(ks)``. Peaks are ``max |q|`` over ``theta >= 0`` for the sprung
acceleration ``xs''``, the suspension travel ``xs - xu`` and the unsprung acceleration
``xu''`` (accelerations over ``wn1**2 hb``, travel over ``hb``).

Three ways of computing them:

* exact: ``suspension_ctrl.analysis.quarter_car.quarter_car_spectrum`` on the whole spectrum;
* competitor: one ``control.forced_response`` call per point on ``control.ss`` built from
  ``QuarterCar.matrices(normalised=True)`` (one model per zeta), on a uniform grid, peaks
  read as the largest ``|output|`` among the samples, step set by a convergence study
  run here (target: peak sprung acceleration relative error <= 1e-3);
* reference: SciPy DOP853 (rtol 1e-12, atol 1e-14, bounded max_step) in two pieces split
  at the bump's end, dense output, every candidate local maximum refined by a bounded
  scalar maximisation. Its equations of motion are written here from the physics above,
  independent of ``suspension_ctrl``.

Run ``.venv/bin/python benchmarks/bench_quarter_car.py`` (``--quick`` for a smaller
spectrum and subsets, ``--check-all`` to run the reference on every spectrum point).
"""

from __future__ import annotations

import argparse
import functools
import math
import platform
import sys
import time

import control
import numpy as np
import scipy
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from suspension_ctrl.analysis.quarter_car import quarter_car_spectrum
from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QuarterCar

TWO_PI = 2.0 * math.pi
MASS_RATIO, STIFFNESS_RATIO = 0.1, 10.0  # mu / ms, kt / ks (quarter_car_spectrum defaults)
#: Quantities: spectrum name -> (forced_response output, short label).
QUANTITIES = {
    "acceleration": ("xs_ddot", "sprung acc"),
    "relative_displacement": ("suspension_travel", "travel"),
    "unsprung_acceleration": ("xu_ddot", "unsprung acc"),
}
OUTPUT_ROW = {q: QC_OUTPUTS.index(out) for q, (out, _) in QUANTITIES.items()}
ZETAS = (0.2, 0.4)
R_MIN, R_MAX = 0.3, 100.0
#: After the bump, simulate until the slowest mode's envelope exp(-sigma_min t) has
#: decayed by this factor.
RESIDUAL_DECAY = 1e-3
FR_TOL = 1e-3  # competitor's target on the peak sprung acceleration
GOAL_SPEEDUP, GOAL_ERROR = 300.0, 1e-9
GOAL_US_PER_POINT = 20.0  # cost of the exact spectrum per point (best of 3 calls)
#: Convergence-study points (r, zeta) and the steps-per-shortest-period candidates.
CONV_R = (0.3, 1.0, 3.0, 6.0, 10.0, 20.0, 30.0, 100.0)
CONV_ZETA = ZETAS
N_CANDIDATES = tuple(int(round(8 * 2 ** (k / 2))) for k in range(13))  # 8 .. 512
REF_SAMPLES_PER_PERIOD = 200
#: Sampled local maxima of |q| within this fraction of the sampled maximum are refined.
REF_CANDIDATE_BAND = 1e-2
REF_MAX_STEP_PER_PERIOD = 8  # max_step = shortest period / 8


# --------------------------------------------------------------------------- model
def ref_model(zeta: float) -> tuple[np.ndarray, np.ndarray]:
    """Normalised ``A`` and the input column ``b`` (``x' = A x + b y``), from the physics."""
    ks = (1.0 + STIFFNESS_RATIO) / STIFFNESS_RATIO  # so that wn1 = 1 with ms = 1
    kt, mu = STIFFNESS_RATIO * ks, MASS_RATIO
    cs = 2.0 * zeta * math.sqrt(ks)
    a = np.array(
        [
            [0.0, 1.0, 0.0, 0.0],
            [-ks, -cs, ks, cs],
            [0.0, 0.0, 0.0, 1.0],
            [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu],
        ]
    )
    return a, np.array([0.0, 0.0, 0.0, kt / mu])


@functools.lru_cache
def time_scales(zeta: float) -> tuple[float, float]:
    """Fastest modal frequency ``max |lambda|`` and slowest decay rate ``min(-Re lambda)``."""
    lam = np.linalg.eigvals(ref_model(zeta)[0])
    return float(np.abs(lam).max()), float(-lam.real.max())


def residual_span(zeta: float) -> float:
    """Time simulated after the bump: the slowest envelope decays by ``RESIDUAL_DECAY``."""
    return math.log(1.0 / RESIDUAL_DECAY) / time_scales(zeta)[1]


# --------------------------------------------------------------------------- reference
def reference_peaks(r: float, zeta: float, rtol: float = 1e-12, atol: float = 1e-14) -> dict:
    """Peaks from DOP853 with dense output, every candidate maximum refined by Brent's
    bounded method; also ``envelope``: the bound on every output's modal envelope at the
    end of the run over its peak (must be < 1, else a later peak could be missed)."""
    a, bu = ref_model(zeta)
    w_fast, _ = time_scales(zeta)
    th_end = TWO_PI / r
    th_stop = th_end + residual_span(zeta)

    def during(th, s):
        return a @ s + bu * (0.5 * (1.0 - math.cos(r * th)))

    def after(th, s):
        return a @ s

    p_during, p_after = TWO_PI / max(r, w_fast), TWO_PI / w_fast
    opts = dict(method="DOP853", rtol=rtol, atol=atol, dense_output=True)
    sol1 = solve_ivp(during, (0.0, th_end), np.zeros(4), **opts,
                     max_step=p_during / REF_MAX_STEP_PER_PERIOD)
    sol2 = solve_ivp(after, (th_end, th_stop), sol1.y[:, -1], **opts,
                     max_step=p_after / REF_MAX_STEP_PER_PERIOD)
    if not (sol1.success and sol2.success):
        raise RuntimeError(f"reference integration failed at r={r}, zeta={zeta}")
    # output rows (c, d): q = c x + d y
    rows = {
        "acceleration": (a[1], 0.0),
        "relative_displacement": (np.array([1.0, 0.0, -1.0, 0.0]), 0.0),
        "unsprung_acceleration": (a[3], bu[3]),
    }
    segments = [(sol1, True, 0.0, th_end, p_during), (sol2, False, th_end, th_stop, p_after)]
    # dense output sampled once per segment, REF_SAMPLES_PER_PERIOD per fastest period
    samples = []
    for sol, _, lo, hi, period in segments:
        n = int(math.ceil((hi - lo) / period * REF_SAMPLES_PER_PERIOD))
        th = np.linspace(lo, hi, n + 1)
        samples.append((th, sol.sol(th)))
    out = {}
    for name, (c, d) in rows.items():
        best = 0.0
        for (sol, on_bump, _, _, _), (th, x) in zip(segments, samples, strict=True):

            def q(t, sol=sol, on_bump=on_bump, c=c, d=d):
                v = c @ sol.sol(t)
                return v + d * 0.5 * (1.0 - np.cos(r * t)) if on_bump else v

            s = c @ x
            if on_bump:
                s = s + d * 0.5 * (1.0 - np.cos(r * th))
            sgn = np.sign(s)
            s = np.abs(s)
            n = s.size - 1
            best = max(best, s[0], s[-1])
            # refine every sampled local maximum within REF_CANDIDATE_BAND of the sampled
            # maximum, the segment's ends included (a maximum just inside an end lies
            # between the end sample and its neighbour)
            ext = np.concatenate([[-np.inf], s, [-np.inf]])
            peak = (ext[1:-1] >= ext[:-2]) & (ext[1:-1] >= ext[2:])
            peak &= s >= (1.0 - REF_CANDIDATE_BAND) * s.max()
            for i in np.flatnonzero(peak):
                sign = 1.0 if sgn[i] >= 0 else -1.0
                res = minimize_scalar(
                    lambda t, q=q, sign=sign: -sign * float(q(t)),
                    bounds=(th[max(i - 1, 0)], th[min(i + 1, n)]),
                    method="bounded",
                    options={"xatol": 1e-13},
                )
                best = max(best, s[i], -res.fun)
        out[name] = best
    # modal envelope at th_stop: sum_k |(c V)_k| |(V^-1 x(th_stop))_k|
    lam, vec = np.linalg.eig(a)
    coef = np.abs(np.linalg.solve(vec, sol2.y[:, -1].astype(complex)))
    out["envelope"] = max(
        float(np.abs(c @ vec) @ coef) / out[name] for name, (c, _) in rows.items()
    )
    return out


# --------------------------------------------------------------------------- competitor
def fr_grid(r: float, zeta: float, n_per: int) -> tuple[np.ndarray, np.ndarray, int]:
    """Uniform times ``theta`` with at least ``n_per`` steps per shortest period (fastest
    mode ``2 pi / max |lambda|`` or bump ``2 pi / r``), the bump's end a grid point, up to
    ``residual_span(zeta)`` after the bump; also the input ``y``."""
    w_fast, _ = time_scales(zeta)
    th_end = TWO_PI / r
    shortest = min(th_end, TWO_PI / w_fast)
    n_bump = int(math.ceil(n_per * th_end / shortest - 1e-9))  # steps across the bump
    dt = th_end / n_bump
    n_total = n_bump + int(math.ceil(residual_span(zeta) / dt))
    k = np.arange(n_total + 1)
    t = k * dt
    t[n_bump] = th_end  # exactly (at most an ulp away from k * dt anyway)
    on = k <= n_bump
    u = np.zeros(t.size)
    u[on] = 0.5 * (1.0 - np.cos(TWO_PI * k[on] / n_bump))
    return t, u, n_total


_SYSTEMS: dict[float, control.StateSpace] = {}


def fr_system(zeta: float) -> control.StateSpace:
    if zeta not in _SYSTEMS:
        car = QuarterCar.from_ratios(
            zeta=zeta, mass_ratio=MASS_RATIO, stiffness_ratio=STIFFNESS_RATIO
        )
        _SYSTEMS[zeta] = control.ss(*car.matrices(normalised=True))
    return _SYSTEMS[zeta]


def fr_peaks(r: float, zeta: float, n_per: int) -> tuple[dict, int]:
    """Sampled peaks from one ``control.forced_response`` call; also the step count."""
    t, u, n_steps = fr_grid(r, zeta, n_per)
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
        help="also run the reference on every spectrum point (about 6 minutes more)",
    )
    args = ap.parse_args()
    n_r = 200 if args.quick else 1000  # ratios per zeta
    n_ref = 16 if args.quick else 60  # reference points per zeta
    fr_every = 2  # forced_response on every other reference point
    n_repeat = 1 if args.quick else 3  # timed runs of the forced_response loop
    t_start = time.perf_counter()

    print("Quarter car, versed-sine bump: exact peak spectrum vs python-control forced_response")
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__},"
        f" control {control.__version__}, {platform.machine()}"
    )
    ratios = np.logspace(math.log10(R_MIN), math.log10(R_MAX), n_r)
    r_all = np.tile(ratios, len(ZETAS))
    z_all = np.repeat(ZETAS, n_r)
    npts = r_all.size
    print(
        f"car: mu/ms = {MASS_RATIO:g}, kt/ks = {STIFFNESS_RATIO:g}; spectrum: {n_r} ratios"
        f" log-spaced in [{R_MIN:g}, {R_MAX:g}] x zeta in {ZETAS} = {npts} points"
    )
    print(f"quantities: {', '.join(f'{q} ({o})' for q, (o, _) in QUANTITIES.items())}")
    for z in ZETAS:
        wf, sig = time_scales(z)
        print(
            f"  zeta={z:g}: fastest mode |lambda| = {wf:.4f}, slowest decay rate"
            f" {sig:.5f} -> residual run ln(1/{RESIDUAL_DECAY:g}) / {sig:.5f}"
            f" = {residual_span(z):.2f} (theta) after the bump"
        )

    # ---- exact -------------------------------------------------------------------
    times = []
    for _ in range(3):
        t0 = time.perf_counter()
        spec = quarter_car_spectrum(
            ratios, list(ZETAS), mass_ratio=MASS_RATIO, stiffness_ratio=STIFFNESS_RATIO
        )
        times.append(time.perf_counter() - t0)
    t_exact = min(times)
    us_exact = t_exact / npts * 1e6
    # dims (ratio, zeta) -> flat in the order of r_all, z_all (zeta-major)
    exact = {q: spec[f"peak_{q}"].values.T.ravel() for q in QUANTITIES}
    print(
        f"\n[exact] quarter_car_spectrum on {npts} points (all 5 outputs, xarray included):"
        f" best of 3 = {t_exact:.4f} s ({', '.join(f'{x:.4f}' for x in times)})"
        f" -> {us_exact:.1f} us/point"
    )

    # ---- reference subset --------------------------------------------------------
    sub = np.arange(n_r) if args.check_all else spread(n_r, n_ref)
    ref_idx = np.concatenate([j * n_r + sub for j in range(len(ZETAS))])
    t0 = time.perf_counter()
    ref = {q: np.empty(ref_idx.size) for q in QUANTITIES}
    envelope = 0.0
    for k, i in enumerate(ref_idx):
        p = reference_peaks(float(r_all[i]), float(z_all[i]))
        envelope = max(envelope, p["envelope"])
        for q in QUANTITIES:
            ref[q][k] = p[q]
    t_ref = time.perf_counter() - t0
    print(
        f"\n[reference] DOP853 rtol=1e-12 atol=1e-14, max_step = shortest period"
        f" / {REF_MAX_STEP_PER_PERIOD}, split at the bump's end, on {ref_idx.size} points"
        f" ({sub.size} per zeta): {t_ref:.1f} s ({t_ref / ref_idx.size * 1e3:.0f} ms/point)"
    )
    print(
        f"  dense output sampled at {REF_SAMPLES_PER_PERIOD} per shortest period; every sampled"
        f" local max of |q| within {REF_CANDIDATE_BAND:g} of the largest refined (bounded Brent)"
    )
    print(
        f"  largest modal envelope bound at the run's end / peak: {envelope:.1e}"
        f" ({'< 1: no later peak missed' if envelope < 1 else '>= 1: RUN TOO SHORT'})"
    )
    # self-consistency of the reference: tighter tolerances on a few points
    chk = [(r, z) for r in (0.3, 3.0, 100.0) for z in ZETAS]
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

    err_exact = {q: rel(exact[q][ref_idx], ref[q]) for q in QUANTITIES}

    # ---- convergence study for the competitor's step --------------------------------
    print(
        "\n[convergence] forced_response step dt = min(tp, 2 pi / max|lambda|) / N (bump's"
        " end on the grid, run to the bump's end + the residual run above);"
    )
    print(
        f"  N = smallest candidate with worst peak sprung-acceleration rel. error <= {FR_TOL:g}"
        f" on r in {CONV_R} x zeta in {CONV_ZETA}"
    )
    conv_pts = [(r, z) for z in CONV_ZETA for r in CONV_R]
    conv_ref = [reference_peaks(r, z)["acceleration"] for r, z in conv_pts]
    n_chosen = None
    print(f"  {'N':>5} {'worst rel err (sprung acc)':>27} {'at (r, zeta)':>14} {'steps':>14}")
    for n_per in N_CANDIDATES:
        errs, nst = [], []
        for (r, z), pr in zip(conv_pts, conv_ref, strict=True):
            p, ns = fr_peaks(r, z, n_per)
            errs.append(float(rel(p["acceleration"], pr)))
            nst.append(ns)
        j = int(np.argmax(errs))
        print(
            f"  {n_per:>5} {errs[j]:>27.3e} {str(conv_pts[j]):>14}"
            f" {f'{min(nst)}..{max(nst)}':>14}"
        )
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
        per_point = np.empty(fr_idx.size)
        t0 = time.perf_counter()
        for k, i in enumerate(fr_idx):
            t1 = time.perf_counter()
            p, steps[k] = fr_peaks(float(r_all[i]), float(z_all[i]), n_chosen)
            per_point[k] = time.perf_counter() - t1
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
        f"  {steps.min()}..{steps.max()} steps/point (mean {steps.mean():.0f}); grid: uniform"
        " dt = (2 pi / r) / ceil(N (2 pi / r) / min(2 pi / r, 2 pi / max|lambda|))"
    )
    r_fr = r_all[fr_idx]
    parts = []
    for lo, hi in ((R_MIN, 1.0), (1.0, 10.0), (10.0, R_MAX + 1e-9)):
        m = (r_fr >= lo) & (r_fr < hi)
        parts.append(f"r in [{lo:g}, {hi:.0f}): {per_point[m].mean() * 1e3:.1f}")
    print("  ms/point (last run) by range: " + "; ".join(parts))
    print(f"  worst peak sprung-acceleration rel. error on these points: {worst:.2e}"
          f" (target {FR_TOL:g})")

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
                f"  {q:<22} {r_all[i]:>12.6g} {z_all[i]:>5g} {exact[q][i]:>20.14g}"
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
    width = 92
    print("\n" + "=" * width)
    print(f"{'method':<40} {'cost/point':>12} {'worst rel. error vs reference':>38}")
    print(f"{'':<40} {'':>12} " + " ".join(f"{lab:>12}" for _, lab in QUANTITIES.values()))
    print("-" * width)
    rows = [
        (f"exact quarter_car_spectrum ({npts} pts)", f"{us_exact:.1f} us", err_exact),
        (f"forced_response loop N={n_chosen} ({fr_idx.size} pts)", f"{ms_fr * 1e3:.0f} us",
         err_fr),
    ]
    for name, cost, errs in rows:
        e = [f"{float(errs[q].max()):.2e}" for q in QUANTITIES]
        print(f"{name:<40} {cost:>12} " + " ".join(f"{x:>12}" for x in e))
    print("-" * width)
    for label, errs, idx in (("exact", err_exact, ref_idx), ("forced_response", err_fr, fr_idx)):
        where = []
        for q, (_, lab) in QUANTITIES.items():
            k = int(np.argmax(errs[q]))
            where.append(f"{lab} (r={r_all[idx[k]]:.4g}, zeta={z_all[idx[k]]:g})")
        print(f"worst {label} at: " + ", ".join(where))
    print(f"cost ratio forced_response / exact per point: {ratio:.0f}x")
    print(f"errors measured on {ref_idx.size} (exact) and {fr_idx.size} (forced_response) points")
    print("=" * width)
    ok_speed, ok_err = ratio >= GOAL_SPEEDUP, we <= GOAL_ERROR
    ok_cost = us_exact <= GOAL_US_PER_POINT
    print(
        f"exact {us_exact:.1f} us/pt (target <= {GOAL_US_PER_POINT:g} us):"
        f" {'MET' if ok_cost else 'NOT MET'}"
    )
    print(
        f"goal: >= {GOAL_SPEEDUP:.0f}x cheaper per point: {'MET' if ok_speed else 'NOT MET'}"
        f" ({ratio:.0f}x); rel. error <= {GOAL_ERROR:g}: {'MET' if ok_err else 'NOT MET'}"
        f" (worst {we:.2e})"
    )
    print(f"GOAL {'MET' if ok_speed and ok_err and ok_cost else 'NOT MET'}")
    print(f"total benchmark time {time.perf_counter() - t_start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
