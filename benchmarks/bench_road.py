"""Cost and accuracy of the exact peak body acceleration over a trapezoidal hump.

Quarter car ``QuarterCar.from_ratios(zeta=0.33, mass_ratio=0.114, stiffness_ratio=4.84,
bounce_frequency=1.4, sprung_mass=350)`` (SI) crossing the thesis's trapezoid (0.45 m
long, 0.06 m high, flat top 0.15 m) at 40 speeds from 1 to 9 m/s::

    ms xs'' = -ks (xs - xu) - cs (xs' - xu')
    mu xu'' =  ks (xs - xu) + cs (xs' - xu') + kt (y - xu)

with ``y`` piece-wise linear in time (knots at ``s / v`` for the corners ``s`` = 0, 0.15,
0.30, 0.45 m) and flat after the hump. The quantity is the peak body acceleration
``max |xs''|`` over ``t >= 0``. Ways of computing it:

* exact: ``suspension_ctrl.engine.response.road_response(car, bump, v).extremes("xs_ddot").peak``,
  one call per speed (best of 3 loops);
* (a) python-control ``forced_response`` on ``car.statespace()`` with a uniform grid of
  about 1 kHz that holds every knot (``dt = (0.15 m / v) / ceil((0.15 m / v) / 1 ms)``),
  so its first-order hold is exact at the samples; the peak is the largest ``|xs''|``
  among them, what a user would do. The run lasts the passage plus ``ln(1e3) /
  sigma_min`` (the slowest mode's envelope down by 1e3);
* (b) ``scipy.integrate.solve_ivp`` DOP853 at rtol 1e-8 (atol 1e-11), restarted at every
  knot, peak read off its dense output on the same 1 kHz grid and run length;
* reference: DOP853 at rtol 1e-12, atol 1e-15, ``max_step`` = wheel-hop period / 8,
  restarted at every knot, run until the slowest envelope is down by 1e6; dense output
  sampled at 200 points per wheel-hop period on each segment, every sampled local
  maximum of ``|xs''|`` within 1e-2 of the largest refined by a bounded
  ``minimize_scalar``, segment ends included. Its equations of motion are written here,
  independent of ``suspension_ctrl``; it checks that the modal envelope at the run's end
  is below the peak, and its own accuracy is estimated against rtol 1e-13.

Run ``.venv/bin/python benchmarks/bench_road.py`` (``--quick`` for 10 speeds).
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

from suspension_ctrl.engine.response import road_response
from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QuarterCar
from suspension_ctrl.roads.profiles import TrapezoidBump

TWO_PI = 2.0 * math.pi
CAR = QuarterCar.from_ratios(
    zeta=0.33, mass_ratio=0.114, stiffness_ratio=4.84, bounce_frequency=1.4, sprung_mass=350.0
)
LENGTH, HEIGHT = 0.45, 0.06
BUMP = TrapezoidBump(LENGTH, HEIGHT)  # flat top LENGTH / 3
CORNERS = np.array([0.0, LENGTH / 3, 2 * LENGTH / 3, LENGTH])  # [m]
HEIGHTS = np.array([0.0, HEIGHT, HEIGHT, 0.0])  # [m]
V_MIN, V_MAX = 1.0, 9.0
GRID_DT = 1e-3  # competitors' sampling step [s], about
COMPETITOR_DECAY = 1e-3
REFERENCE_DECAY = 1e-6
REF_SAMPLES_PER_PERIOD = 200
REF_CANDIDATE_BAND = 1e-2


# --------------------------------------------------------------------------- physics
def physics() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``A``, the road column ``b`` (``x' = A x + b y``) and the ``xs''`` row, from the
    equations of motion (states ``xs, xs', xu, xu'``)."""
    ms, mu = CAR.sprung_mass, CAR.unsprung_mass
    ks, cs, kt = CAR.suspension_stiffness, CAR.suspension_damping, CAR.tyre_stiffness
    a = np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-ks / ms, -cs / ms, ks / ms, cs / ms],
        [0.0, 0.0, 0.0, 1.0],
        [ks / mu, cs / mu, -(ks + kt) / mu, -cs / mu],
    ])
    return a, np.array([0.0, 0.0, 0.0, kt / mu]), a[1].copy()


A, BY, C_ACC = physics()
LAM = np.linalg.eigvals(A)
FAST = float(np.abs(LAM).max())  # wheel hop [rad/s]
SIGMA_MIN = float(np.min(-LAM.real))  # bounce decay rate [1/s]
PERIOD = TWO_PI / FAST


def knots(v: float) -> tuple[np.ndarray, np.ndarray]:
    """Knot times [s] and the slope of ``y`` on each segment (0 on the tail)."""
    tk = CORNERS / v
    return tk, np.append(np.diff(HEIGHTS) / np.diff(tk), 0.0)


def grid(v: float) -> np.ndarray:
    """Uniform times, step about GRID_DT, every knot a grid point, to the passage's end
    plus ``ln(1 / COMPETITOR_DECAY) / sigma_min``."""
    seg = LENGTH / 3 / v
    n_seg = math.ceil(seg / GRID_DT - 1e-9)
    dt = seg / n_seg
    n = 3 * n_seg + math.ceil(math.log(1 / COMPETITOR_DECAY) / SIGMA_MIN / dt)
    return np.arange(n + 1) * dt


def restarted(v: float, t_stop: float, rtol: float, atol: float, max_step: float = np.inf):
    """DOP853 from rest, restarted at every knot; list of ``(solution, t0, t1, y0, s)``."""
    tk, slopes = knots(v)
    edges = np.append(tk, t_stop)
    x = np.zeros(4)
    out = []
    for k in range(tk.size):
        t0, y0, s = edges[k], HEIGHTS[k], slopes[k]
        sol = solve_ivp(lambda t, x, t0=t0, y0=y0, s=s: A @ x + BY * (y0 + s * (t - t0)),
                        (t0, edges[k + 1]), x, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True, max_step=max_step)
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at v={v}: {sol.message}")
        out.append((sol, t0, edges[k + 1], y0, s))
        x = sol.y[:, -1]
    return out


# --------------------------------------------------------------------------- methods
_SYS = None


def fr_peak(v: float) -> float:
    """(a) python-control on the 1 kHz grid, peak from the samples."""
    global _SYS
    if _SYS is None:
        _SYS = CAR.statespace()
    t = grid(v)
    y = np.interp(t, CORNERS / v, HEIGHTS, right=0.0)
    resp = control.forced_response(_SYS, T=t, U=y)
    return float(np.max(np.abs(resp.outputs[QC_OUTPUTS.index("xs_ddot")])))


def ivp_peak(v: float) -> float:
    """(b) DOP853 rtol 1e-8 restarted at the knots, peak from the dense output at 1 kHz."""
    t = grid(v)
    best = 0.0
    for sol, t0, t1, _, _ in restarted(v, float(t[-1]), rtol=1e-8, atol=1e-11):
        tt = t[(t >= t0) & (t <= t1)]
        if tt.size:
            best = max(best, float(np.max(np.abs(C_ACC @ sol.sol(tt)))))
    return best


def reference_peak(v: float, rtol: float = 1e-12, atol: float = 1e-15) -> tuple[float, float]:
    """Refined ``max |xs''|`` and the modal envelope at the run's end over it."""
    t_stop = LENGTH / v + math.log(1 / REFERENCE_DECAY) / SIGMA_MIN
    segs = restarted(v, t_stop, rtol, atol, max_step=PERIOD / 8)
    best = 0.0
    for sol, t0, t1, _, _ in segs:
        n = max(64, math.ceil((t1 - t0) / PERIOD * REF_SAMPLES_PER_PERIOD))
        th = np.linspace(t0, t1, n + 1)
        q = C_ACC @ sol.sol(th)
        sgn, aq = np.sign(q), np.abs(q)
        best = max(best, aq[0], aq[-1])
        pad = np.concatenate([[-np.inf], aq, [-np.inf]])
        local = (aq >= pad[:-2]) & (aq >= pad[2:])
        for i in np.flatnonzero(local & (aq >= (1 - REF_CANDIDATE_BAND) * aq.max())):
            sign = 1.0 if sgn[i] >= 0 else -1.0
            res = minimize_scalar(lambda tt, sol=sol, sign=sign: -sign * float(C_ACC @ sol.sol(tt)),
                                  bounds=(th[max(i - 1, 0)], th[min(i + 1, n)]),
                                  method="bounded", options={"xatol": 1e-13})
            best = max(best, aq[i], -float(res.fun))
    lam, vec = np.linalg.eig(A)
    coef = np.abs(np.linalg.solve(vec, segs[-1][0].y[:, -1].astype(complex)))
    return best, float(np.abs(C_ACC @ vec) @ coef) / best


def timed(fn, speeds) -> tuple[np.ndarray, float]:
    t0 = time.perf_counter()
    vals = np.array([fn(float(v)) for v in speeds])
    return vals, (time.perf_counter() - t0) / len(speeds)


def exact_peak(v: float) -> float:
    return road_response(CAR, BUMP, v).extremes("xs_ddot").peak


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="10 speeds instead of 40")
    args = ap.parse_args()
    t_start = time.perf_counter()
    speeds = np.linspace(V_MIN, V_MAX, 10 if args.quick else 40)
    print("Quarter car over the 0.45 m x 0.06 m trapezoid: exact peak body acceleration vs"
          " forced_response and solve_ivp")
    print(f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__},"
          f" control {control.__version__}, {platform.machine()}")
    print(f"car: ms {CAR.sprung_mass:g} kg, mu {CAR.unsprung_mass:.4g} kg, ks"
          f" {CAR.suspension_stiffness:.6g} N/m, cs {CAR.suspension_damping:.5g} N s/m, kt"
          f" {CAR.tyre_stiffness:.6g} N/m; wheel hop {FAST / TWO_PI:.3f} Hz, slowest decay"
          f" {SIGMA_MIN:.4f} 1/s; {speeds.size} speeds in [{V_MIN:g}, {V_MAX:g}] m/s")

    # warm-up (imports, first calls), not timed
    exact_peak(3.0), fr_peak(3.0), ivp_peak(3.0)
    runs = [timed(exact_peak, speeds) for _ in range(3)]
    exact = runs[0][0]
    t_exact = min(r[1] for r in runs)
    fr, t_fr = timed(fr_peak, speeds)
    ivp, t_ivp = timed(ivp_peak, speeds)
    t0 = time.perf_counter()
    ref_env = [reference_peak(float(v)) for v in speeds]
    t_ref = (time.perf_counter() - t0) / speeds.size
    ref = np.array([p for p, _ in ref_env])
    envelope = max(e for _, e in ref_env)
    check = [speeds[0], speeds[speeds.size // 2], speeds[-1]]
    self_check = max(abs(reference_peak(float(v), 1e-13, 1e-16)[0] / reference_peak(float(v))[0]
                         - 1) for v in check)
    n_pts = [grid(float(v)).size for v in speeds]

    def rel(x):
        return np.abs(x - ref) / ref

    e_exact, e_fr, e_ivp = rel(exact), rel(fr), rel(ivp)
    print(f"[reference] DOP853 rtol 1e-12: {t_ref * 1e3:.0f} ms/point; envelope at the run's end"
          f" / peak <= {envelope:.1e}; rtol 1e-12 vs 1e-13 on 3 speeds: {self_check:.1e}")
    print(f"[grid] 1 kHz, knots on the grid: {min(n_pts)}..{max(n_pts)} samples per speed")
    for label, err, us in (("exact road_response", e_exact, t_exact),
                           ("(a) forced_response 1 kHz", e_fr, t_fr),
                           ("(b) solve_ivp DOP853 rtol 1e-8", e_ivp, t_ivp)):
        k = int(np.argmax(err))
        print(f"  {label:<32} {us * 1e3:9.3f} ms/point   worst rel. error {err[k]:.2e}"
              f" (v = {speeds[k]:.3f} m/s)")
    print(f"  peak |xs''| range {ref.min():.4g} .. {ref.max():.4g} m/s^2")
    print(f"SUMMARY: {speeds.size} speeds; exact {t_exact * 1e3:.3f} ms/pt"
          f" (err {e_exact.max():.1e}); forced_response {t_fr * 1e3:.2f} ms/pt"
          f" (err {e_fr.max():.1e}), exact cheaper by"
          f" {t_fr / t_exact:.1f}x; solve_ivp rtol 1e-8 {t_ivp * 1e3:.2f} ms/pt (err"
          f" {e_ivp.max():.1e}), exact cheaper by {t_ivp / t_exact:.1f}x;"
          f" total {time.perf_counter() - t_start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
