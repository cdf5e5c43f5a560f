"""Cost and accuracy of the exact half-car peaks over a bump, against time stepping.

Half car (SI): body 1200 kg, pitch inertia 1800 kg m^2, front axle 1.1 m ahead of the
centre of mass and rear 1.5 m behind it; front/rear unsprung masses 40/45 kg,
suspension springs 2e4/2.2e4 N/m, dampers 1500/1600 N s/m, tyres 2e5 N/m. It crosses a
0.45 m x 0.06 m bump (the trapezoid with a flat top of 0.15 m, and the versed sine) at
200 speeds from 1 to 30 m/s; the rear wheel meets the bump ``2.6 m / V`` after the
front. The quantities are the peaks ``max |q|`` over ``t >= 0`` of all ten outputs of
``HalfCar.model()`` (body, pitch, body-corner and wheel accelerations, travels, tyre
forces). Ways of computing them:

* exact: ``suspension_ctrl.engine.response.peaks_over_speed(model, bump, speeds)``, one
  call for all 200 speeds and all outputs (best of 3);
* (a) python-control ``forced_response`` on ``model.statespace()`` (road inputs ``yf``,
  ``yr`` only), one call per speed on a uniform grid of about 1 kHz that holds every
  corner of both wheels (``dt = (0.05 m / V) / ceil((0.05 m / V) / 1 ms)``), run for
  the passage plus ``ln(1e3) / sigma_min`` (the slowest mode's envelope down by 1e3),
  the peaks read off the samples; and the same on a grid 10 times finer;
* (b) ``scipy.integrate.solve_ivp`` DOP853 at rtol 1e-8 (atol 1e-11), restarted at every
  breakpoint of either wheel, the peaks read off its dense output on the 1 kHz grid;
* reference: DOP853 at rtol 1e-12, atol 1e-15, ``max_step`` = fastest period / 8,
  restarted at every breakpoint, run until the slowest envelope is down by 1e6; dense
  output sampled at 200 points per fastest period on each segment, every sampled local
  maximum of ``|q|`` within 1e-2 of the largest refined by a bounded ``minimize_scalar``,
  segment ends included. Its equations of motion are written here from Newton's laws,
  independent of ``suspension_ctrl``. It runs on 10 of the speeds; its own accuracy is
  estimated against rtol 1e-13.

Errors are ``|peak - reference| / reference``, the largest over the outputs and the
reference speeds. (a) at 1 kHz and (b) are timed on every speed; (a) at 10 kHz on the
reference speeds.

Run ``.venv/bin/python benchmarks/bench_half_car.py`` (``--quick`` for 40 speeds).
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

from suspension_ctrl.engine.response import peaks_over_speed
from suspension_ctrl.models.half_car import HC_OUTPUTS, Axle, HalfCar
from suspension_ctrl.roads.profiles import TrapezoidBump, VersedSineBump

TWO_PI = 2.0 * math.pi
M, IY, A_F, B_R = 1200.0, 1800.0, 1.1, 1.5
MUF, MUR, KSF, KSR, CSF, CSR, KTF, KTR = 40.0, 45.0, 2e4, 2.2e4, 1500.0, 1600.0, 2e5, 2e5
WHEELBASE = A_F + B_R
CAR = HalfCar(M, IY, front=Axle(A_F, MUF, KSF, CSF, KTF), rear=Axle(B_R, MUR, KSR, CSR, KTR))
LENGTH, HEIGHT = 0.45, 0.06
ROADS = {"trapezoid": TrapezoidBump(LENGTH, HEIGHT), "versed sine": VersedSineBump(HEIGHT, LENGTH)}
V_MIN, V_MAX = 1.0, 30.0
GRID_DT = 1e-3  # competitors' sampling step [s], about
GRID_BASE = 0.05  # [m]: the corners (0.15 m apart) and the wheelbase are multiples of it
COMPETITOR_DECAY = 1e-3
REFERENCE_DECAY = 1e-6
REF_SAMPLES_PER_PERIOD = 200
REF_CANDIDATE_BAND = 1e-2
N_REFERENCE = 10


# --------------------------------------------------------------------------- physics
def rate_and_outputs(x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Newton's laws of the half car: the state rate and the ten outputs (in the order
    of ``HC_OUTPUTS``) at state ``x = (z, z', theta, theta', xf, xf', xr, xr')`` and road
    ``y = (yf, yr)``. The suspension tensions ``F = ks d + cs d'`` pull the body down and
    the wheels up; the front one acts ``a`` ahead of the centre of mass, the rear ``b``
    behind it (theta nose up)."""
    z, zd, th, thd, xf, xfd, xr, xrd = x
    yf, yr = y
    df, dr = z + A_F * th - xf, z - B_R * th - xr
    ff = KSF * df + CSF * (zd + A_F * thd - xfd)
    fr = KSR * dr + CSR * (zd - B_R * thd - xrd)
    zdd, thdd = (-ff - fr) / M, (-A_F * ff + B_R * fr) / IY
    xfdd, xrdd = (ff + KTF * (yf - xf)) / MUF, (fr + KTR * (yr - xr)) / MUR
    rate = np.array([zd, zdd, thd, thdd, xfd, xfdd, xrd, xrdd])
    out = np.array([zdd, thdd, zdd + A_F * thdd, zdd - B_R * thdd, xfdd, xrdd, df, dr,
                    KTF * (yf - xf), KTR * (yr - xr)])
    return rate, out


def physics() -> tuple[np.ndarray, ...]:
    """``A, B, C, D`` of the linear equations above, column by column."""
    cols_x = [rate_and_outputs(e, np.zeros(2)) for e in np.eye(8)]
    cols_y = [rate_and_outputs(np.zeros(8), e) for e in np.eye(2)]
    return (np.array([c[0] for c in cols_x]).T, np.array([c[0] for c in cols_y]).T,
            np.array([c[1] for c in cols_x]).T, np.array([c[1] for c in cols_y]).T)


A, B, C, D = physics()
LAM = np.linalg.eigvals(A)
FAST = float(np.abs(LAM).max())
SIGMA_MIN = float(np.min(-LAM.real))
PERIOD = TWO_PI / FAST


# --------------------------------------------------------------------------- roads
def corners(kind: str) -> tuple[np.ndarray, np.ndarray]:
    if kind == "trapezoid":
        return (np.array([0.0, LENGTH / 3, 2 * LENGTH / 3, LENGTH]),
                np.array([0.0, HEIGHT, HEIGHT, 0.0]))
    return np.array([0.0, LENGTH]), np.zeros(2)


def road(kind: str, v: float, t: np.ndarray, s_mid: np.ndarray | None = None) -> np.ndarray:
    """``(yf, yr)`` at times ``t`` [s]; with ``s_mid`` the pieces that hold those
    distances (one-sided limits at the corners)."""
    out = []
    for d in (0.0, WHEELBASE / v):
        s = v * (np.atleast_1d(np.asarray(t, float)) - d)
        if kind == "trapezoid":
            out.append(np.interp(s, *corners(kind), left=0.0, right=0.0))
        else:
            sm = s if s_mid is None else s_mid - v * d
            on = (sm >= 0) & (sm <= LENGTH)
            out.append(np.where(on, 0.5 * HEIGHT * (1 - np.cos(TWO_PI * s / LENGTH)), 0.0))
    return np.array(out)


def breakpoints(kind: str, v: float) -> np.ndarray:
    ks, _ = corners(kind)
    t = np.sort(np.concatenate([ks / v, (ks + WHEELBASE) / v]))
    keep = np.concatenate([[True], np.diff(t) > 1e-12])
    return t[keep]


def grid(v: float, dt_target: float = GRID_DT) -> np.ndarray:
    """Uniform times holding every corner of both wheels, to the passage's end plus
    ``ln(1 / COMPETITOR_DECAY) / sigma_min``."""
    base = GRID_BASE / v
    dt = base / math.ceil(base / dt_target - 1e-9)
    t_end = (LENGTH + WHEELBASE) / v + math.log(1 / COMPETITOR_DECAY) / SIGMA_MIN
    return np.arange(math.ceil(t_end / dt) + 1) * dt


def restarted(kind: str, v: float, t_stop: float, rtol: float, atol: float,
              max_step: float = np.inf) -> list:
    """DOP853 from rest, restarted at every breakpoint: ``(solution, t0, t1)``."""
    edges = np.append(breakpoints(kind, v), t_stop)
    x = np.zeros(8)
    out = []
    for t0, t1 in zip(edges[:-1], edges[1:], strict=True):
        mid = np.array([0.5 * (t0 + t1) * v])
        sol = solve_ivp(lambda t, x, mid=mid: A @ x + B @ road(kind, v, t, mid)[:, 0],
                        (t0, t1), x, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True, max_step=max_step)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at v={v}: {sol.message}")
        out.append((sol, t0, t1, mid))
        x = sol.y[:, -1]
    return out


# --------------------------------------------------------------------------- methods
SYS = CAR.model().statespace()


def fr_peaks(kind: str, v: float, dt: float = GRID_DT) -> np.ndarray:
    """(a) forced_response on the grid; the peaks of every output from the samples."""
    t = grid(v, dt)
    resp = control.forced_response(SYS, T=t, U=road(kind, v, t))
    return np.max(np.abs(resp.outputs), axis=1)


def ivp_peaks(kind: str, v: float) -> np.ndarray:
    """(b) DOP853 rtol 1e-8 restarted at the breakpoints, peaks from its dense output."""
    t = grid(v)
    best = np.zeros(len(HC_OUTPUTS))
    for sol, t0, t1, mid in restarted(kind, v, float(t[-1]), rtol=1e-8, atol=1e-11):
        tt = t[(t >= t0) & (t <= t1)]
        if tt.size:
            q = C @ sol.sol(tt) + D @ road(kind, v, tt, np.full(tt.size, mid[0]))
            best = np.maximum(best, np.max(np.abs(q), axis=1))
    return best


def reference_peaks(kind: str, v: float, rtol: float = 1e-12,
                    atol: float = 1e-15) -> tuple[np.ndarray, float]:
    """Refined peaks of every output and the modal envelope at the run's end over them."""
    t_stop = (LENGTH + WHEELBASE) / v + math.log(1 / REFERENCE_DECAY) / SIGMA_MIN
    segs = restarted(kind, v, t_stop, rtol, atol, max_step=PERIOD / 8)
    best = np.zeros(len(HC_OUTPUTS))
    for sol, t0, t1, mid in segs:

        def q_at(tt, sol=sol, mid=mid):
            tt = np.atleast_1d(tt)
            return C @ sol.sol(tt) + D @ road(kind, v, tt, np.full(tt.size, mid[0]))

        n = max(64, math.ceil((t1 - t0) / PERIOD * REF_SAMPLES_PER_PERIOD))
        th = np.linspace(t0, t1, n + 1)
        qs = q_at(th)
        for j in range(len(HC_OUTPUTS)):
            q = qs[j]
            aq = np.abs(q)
            best[j] = max(best[j], aq[0], aq[-1])
            pad = np.concatenate([[-np.inf], aq, [-np.inf]])
            local = (aq >= pad[:-2]) & (aq >= pad[2:])
            for i in np.flatnonzero(local & (aq >= (1 - REF_CANDIDATE_BAND) * aq.max())):
                sign = 1.0 if q[i] >= 0 else -1.0
                res = minimize_scalar(lambda tt, j=j, sign=sign, q_at=q_at:
                                      -sign * float(q_at(tt)[j, 0]),
                                      bounds=(th[max(i - 1, 0)], th[min(i + 1, n)]),
                                      method="bounded", options={"xatol": 1e-13})
                best[j] = max(best[j], aq[i], -float(res.fun))
    lam, vec = np.linalg.eig(A)
    coef = np.abs(np.linalg.solve(vec, segs[-1][0].y[:, -1].astype(complex)))
    return best, float(np.max((np.abs(C @ vec) @ coef) / best))


def exact_all(kind: str, speeds: np.ndarray) -> np.ndarray:
    found = peaks_over_speed(CAR, ROADS[kind], speeds)
    return np.array([found[o].peak for o in HC_OUTPUTS]).T  # (speeds, outputs)


def timed_loop(fn, kind: str, speeds) -> tuple[np.ndarray, float]:
    t0 = time.perf_counter()
    vals = np.array([fn(kind, float(v)) for v in speeds])
    return vals, (time.perf_counter() - t0) / len(speeds)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="40 speeds instead of 200")
    args = ap.parse_args()
    t_start = time.perf_counter()
    speeds = np.linspace(V_MIN, V_MAX, 40 if args.quick else 200)
    sub_idx = np.unique(np.round(np.linspace(0, speeds.size - 1, N_REFERENCE)).astype(int))
    sub = speeds[sub_idx]
    print("Half car over a 0.45 m x 0.06 m bump: exact peaks of every output vs"
          " forced_response and solve_ivp")
    print(f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__},"
          f" control {control.__version__}, {platform.machine()}")
    print(f"car: m {M:g} kg, Iy {IY:g} kg m^2, a {A_F:g} m, b {B_R:g} m, mu {MUF:g}/{MUR:g} kg,"
          f" ks {KSF:g}/{KSR:g} N/m, cs {CSF:g}/{CSR:g} N s/m, kt {KTF:g} N/m; fastest mode"
          f" {FAST / TWO_PI:.3f} Hz, slowest decay {SIGMA_MIN:.4f} 1/s; {speeds.size} speeds"
          f" in [{V_MIN:g}, {V_MAX:g}] m/s, {len(HC_OUTPUTS)} outputs")
    # the package's matrices agree with the ones written here (else nothing is compared)
    mats = CAR.model().road_matrices()
    assert all(np.allclose(x, y, rtol=1e-13, atol=0) for x, y in zip(mats, (A, B, C, D),
                                                                     strict=True))
    exact_all("trapezoid", speeds[:3]), fr_peaks("trapezoid", 3.0), ivp_peaks("trapezoid", 3.0)
    ratios, exact_errs = [], []
    for kind in ROADS:
        runs = []
        for _ in range(3):
            t0 = time.perf_counter()
            runs.append((exact_all(kind, speeds), time.perf_counter() - t0))
        exact = runs[0][0]
        t_exact = min(r[1] for r in runs) / speeds.size
        fr, t_fr = timed_loop(fr_peaks, kind, speeds)
        ivp, t_ivp = timed_loop(ivp_peaks, kind, speeds)
        fine, t_fine = timed_loop(lambda k, v: fr_peaks(k, v, GRID_DT / 10), kind, sub)
        t0 = time.perf_counter()
        ref_env = [reference_peaks(kind, float(v)) for v in sub]
        t_ref = (time.perf_counter() - t0) / sub.size
        ref = np.array([p for p, _ in ref_env])
        envelope = max(e for _, e in ref_env)
        check = [sub[0], sub[sub.size // 2], sub[-1]]
        self_check = max(float(np.max(np.abs(reference_peaks(kind, float(v), 1e-13, 1e-16)[0]
                                             / reference_peaks(kind, float(v))[0] - 1)))
                         for v in check)

        def rel(x, ref=ref):
            return np.abs(x - ref) / ref

        e_exact, e_fr, e_ivp = rel(exact[sub_idx]), rel(fr[sub_idx]), rel(ivp[sub_idx])
        e_fine = rel(fine)
        n_pts = [grid(float(v)).size for v in speeds]
        print(f"\n== {kind} ==")
        print(f"[reference] DOP853 rtol 1e-12 on {sub.size} speeds: {t_ref * 1e3:.0f} ms/point;"
              f" envelope at the run's end / peak <= {envelope:.1e}; rtol 1e-12 vs 1e-13 on 3"
              f" speeds: {self_check:.1e}")
        print(f"[grid] 1 kHz, corners of both wheels on the grid: {min(n_pts)}..{max(n_pts)}"
              " samples per speed")
        for label, err, cost, npts in (
                ("exact peaks_over_speed", e_exact, t_exact, speeds.size),
                ("(a) forced_response 1 kHz", e_fr, t_fr, speeds.size),
                ("(a') forced_response 10 kHz", e_fine, t_fine, sub.size),
                ("(b) solve_ivp DOP853 rtol 1e-8", e_ivp, t_ivp, speeds.size)):
            v_i, o_i = np.unravel_index(int(np.argmax(err)), err.shape)
            print(f"  {label:<31} {cost * 1e3:9.3f} ms/point ({npts:3d} timed)   worst rel."
                  f" error {err[v_i, o_i]:.2e} ({HC_OUTPUTS[o_i]}, v = {sub[v_i]:.3f} m/s)")
        print(f"  exact cheaper by {t_fr / t_exact:.1f}x than forced_response 1 kHz,"
              f" {t_fine / t_exact:.1f}x than at 10 kHz, {t_ivp / t_exact:.1f}x than solve_ivp")
        ratios.append(t_fr / t_exact)
        exact_errs.append(float(e_exact.max()))
    worst, ratio = max(exact_errs), min(ratios)
    speed_ok, acc_ok = ratio >= 300, worst <= 1e-9
    print(f"\nSUMMARY: {speeds.size} speeds x {len(HC_OUTPUTS)} outputs x 2 bumps; exact cheaper"
          f" than forced_response 1 kHz by {ratios[0]:.1f}x (trapezoid) and {ratios[1]:.1f}x"
          f" (versed sine); worst exact error {worst:.1e}")
    print(f"GOAL (>= 300x cheaper, exact error <= 1e-9): speed {'met' if speed_ok else 'NOT met'}"
          f" ({ratio:.1f}x), accuracy {'met' if acc_ok else 'NOT met'} ({worst:.1e});"
          f" total {time.perf_counter() - t_start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
