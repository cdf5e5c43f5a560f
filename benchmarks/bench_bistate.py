"""Cost and accuracy of the exact bi-state spectrum against solve_ivp with events.

Normalised SDOF (``wn = 1``, time ``theta = wn t``) crossing a versed-sine bump with a
bi-state damper::

    z'' + 2 c(z') z' + z = -y''(theta),  y = (1 - cos(r theta)) / 2 on [0, 2 pi / r]

and ``y = 0`` after. The absolute acceleration is ``x'' = -z - 2 c z'``. Two dampers:

* ``JounceRebound(zeta, alpha)`` (``damper="jounce-rebound"``): ``c = zeta`` in rebound
  (``z' > 0``) and ``alpha zeta`` in jounce (``z' < 0``);
* ``SwitchedAtBump(zeta, alpha)`` (``damper="switched"``): ``c = alpha zeta`` during the
  bump and ``zeta`` after it.

Peaks are ``max |x''|`` and ``max |z|`` over ``t >= 0``. Three ways of computing them:

* exact: ``suspension_ctrl.hybrid.bistate_spectrum`` on the whole grid, one call per
  damper kind (its cost per point is held to at most 0.5 ms for each kind; the number
  of points the vectorised sweep hands to the one-point ``simulate`` is printed);
* competitor: ``scipy.integrate.solve_ivp`` (RK45, rtol 1e-8, atol 1e-11), in pieces.
  Each piece has one coefficient ``c``. For the jounce-rebound damper a terminal event
  on ``z' = 0`` (``direction`` +1 in jounce, -1 in rebound) ends the piece, and the next
  piece starts at the event's time and state with the other coefficient. The bump's end
  is a split for both dampers. After the bump a terminal event stops the run once the
  bound ``sqrt(1 + 4 c_max^2) sqrt(z^2 + z'^2)`` on every later ``|x''|`` and ``|z|``
  falls below 1e-6 of the smaller peak found so far, or at the horizon of 20 natural
  periods after the bump. Peaks come from the dense output sampled at 50 points per
  natural period (per bump on the bump, if shorter). Every sampled local maximum within
  1e-2 of the largest value so far is refined by ``brentq`` on the quantity's derivative
  (``z'``, or ``-z' - 2 c z''`` with ``z''`` from the equation of motion);
* reference: the same pieces with DOP853 at rtol 1e-13 and atol 1e-15. After the bump
  it stops once the same bound falls below 1e-3 of the smaller peak found so far. The
  energy ``(z^2 + z'^2) / 2`` cannot grow after the bump, so no later value can exceed
  the peaks. The dense output is sampled at 200 points per shortest period, and every
  sampled local maximum within 1e-2 of the largest so far is refined by ``brentq`` on
  the derivative (``xtol`` 1e-15), which puts the peak at machine precision of the dense
  output. The reference is written here from the equation of motion, independent of
  ``suspension_ctrl``.

Run ``.venv/bin/python benchmarks/bench_bistate.py`` (``--quick`` for a small grid,
``--check-all`` to run the reference on every grid point and exit 1 if an exact peak is
off by more than 1e-9).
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
from scipy.optimize import brentq

from suspension_ctrl import hybrid

TWO_PI = 2.0 * math.pi
QUANTITIES = ("acceleration", "relative_displacement")
LABELS = {"acceleration": "accel", "relative_displacement": "rel displ"}
KINDS = ("jounce-rebound", "switched")
DAMPER_NAMES = {"jounce-rebound": "JounceRebound", "switched": "SwitchedAtBump"}
ZETAS = (0.2, 0.5)
ALPHAS = (0.0, 0.5)
R_MIN, R_MAX = 0.3, 30.0
GOAL_SPEEDUP, GOAL_ERROR = 50.0, 1e-9
GOAL_MS_PER_POINT = 0.5  # exact cost per point, for each damper kind
EXACT_REPEAT = 5  # timed calls of the exact spectrum (best of)

#: competitor: solve_ivp settings
IVP_METHOD, IVP_RTOL, IVP_ATOL = "RK45", 1e-8, 1e-11
IVP_SAMPLES = 50  # per natural period (per bump on the bump, if shorter)
IVP_DECAY = 1e-6  # stop once every later value is below this fraction of the peaks
IVP_HORIZON = 20  # natural periods after the bump at most
#: reference: DOP853 settings
REF_METHOD, REF_RTOL, REF_ATOL = "DOP853", 1e-13, 1e-15
REF_SAMPLES = 200
REF_DECAY = 1e-3
REF_HORIZON = 2000  # natural periods after the bump; reaching it is an error
BAND = 1e-2  # sampled local maxima within this fraction of the best so far are refined


# --------------------------------------------------------------------------- pieces
def coefficients(kind: str, zeta: float, alpha: float):
    """``c(phase, sign of z')`` and the largest ``c`` after the bump."""
    if kind == "jounce-rebound":
        return (lambda phase, sign: zeta if sign > 0 else alpha * zeta), max(zeta, alpha * zeta)
    return (lambda phase, sign: alpha * zeta if phase == "during" else zeta), zeta


def piecewise_peaks(
    kind: str,
    r: float,
    zeta: float,
    alpha: float,
    *,
    method: str,
    rtol: float,
    atol: float,
    samples: int,
    decay: float,
    horizon: float,
    xtol: float,
    strict: bool,
) -> tuple[dict, int]:
    """Peaks of ``|x''|`` and ``|z|`` from ``solve_ivp`` in pieces of constant ``c``.

    Returns the peaks and the number of ``solve_ivp`` calls.
    """
    th_end = TWO_PI / r
    th_max = th_end + horizon * TWO_PI
    coef, c_max = coefficients(kind, zeta, alpha)
    envelope = math.sqrt(1.0 + 4.0 * c_max * c_max)
    half_r2 = 0.5 * r * r
    t0, s0 = 0.0, np.zeros(2)
    phase = "during"
    sign = -1.0  # z''(0) = -y''(0) = -r^2 / 2 < 0: the motion starts in jounce
    best = [0.0, 0.0]
    calls = 0
    while True:
        c = coef(phase, sign)
        on_bump = phase == "during"

        if on_bump:

            def rhs(th, s, c=c):
                return [s[1], -half_r2 * math.cos(r * th) - 2.0 * c * s[1] - s[0]]

            def forcing(th):
                return -half_r2 * np.cos(r * th)

            t1 = th_end
        else:

            def rhs(th, s, c=c):
                return [s[1], -2.0 * c * s[1] - s[0]]

            def forcing(th):
                return np.zeros_like(th)

            t1 = th_max
        events = []
        if kind == "jounce-rebound":

            def switch(th, s):
                return s[1]

            switch.terminal = True
            switch.direction = 1.0 if sign < 0 else -1.0
            events.append(switch)
        if not on_bump:
            level = decay * min(best) / envelope
            if math.hypot(s0[0], s0[1]) <= level:
                break

            def settled(th, s, level=level):
                return math.hypot(s[0], s[1]) - level

            settled.terminal = True
            settled.direction = -1.0
            events.append(settled)
        sol = solve_ivp(
            rhs, (t0, t1), s0, method=method, rtol=rtol, atol=atol, dense_output=True,
            events=events or None,
        )
        calls += 1
        if not sol.success:
            raise RuntimeError(f"solve_ivp failed at r={r}, zeta={zeta}, alpha={alpha}: "
                               f"{sol.message}")
        t_stop = float(sol.t[-1])
        period = min(TWO_PI, th_end) if on_bump else TWO_PI
        piece_peaks(sol, t0, t_stop, c, forcing, period / samples, xtol, best)
        fired = [k for k, te in enumerate(sol.t_events or []) if te.size]
        if sol.status == 1 and kind == "jounce-rebound" and 0 in fired:
            t0, s0 = float(sol.t_events[0][0]), sol.y_events[0][0].copy()
            sign = -sign
            continue
        if sol.status == 1:  # settled
            break
        if on_bump:
            t0, s0 = th_end, sol.y[:, -1].copy()
            phase = "after"
            continue
        if strict:
            raise RuntimeError(f"reference reached its horizon at r={r}, zeta={zeta}, "
                               f"alpha={alpha}")
        break
    return dict(zip(QUANTITIES, best, strict=True)), calls


def piece_peaks(sol, a: float, b: float, c: float, forcing, step: float, xtol: float,
                best: list[float]) -> None:
    """Update ``best`` (``|x''|``, ``|z|``) with one piece's sampled and refined maxima."""
    n = max(int(math.ceil((b - a) / step)), 2)
    th = np.linspace(a, b, n + 1)
    z, zd = sol.sol(th)
    zdd = forcing(th) - 2.0 * c * zd - z
    series = ((-z - 2.0 * c * zd, -zd - 2.0 * c * zdd), (z, zd))

    def value(t, k):
        zz, zzd = sol.sol(t)
        return -zz - 2.0 * c * zzd if k == 0 else zz

    def slope(t, k):
        zz, zzd = sol.sol(t)
        if k == 1:
            return zzd
        return -zzd - 2.0 * c * (float(forcing(np.array(t))) - 2.0 * c * zzd - zz)

    for k, (q, dq) in enumerate(series):
        s = np.abs(q)
        best[k] = max(best[k], float(s.max()))
        ext = np.concatenate([[-np.inf], s, [-np.inf]])
        peak = (ext[1:-1] >= ext[:-2]) & (ext[1:-1] >= ext[2:]) & (s >= (1.0 - BAND) * best[k])
        for i in np.flatnonzero(peak):
            lo, hi = max(i - 1, 0), min(i + 1, n)
            # a root of q' in each bracket on either side of the sample with a sign change
            for j0, j1 in ((lo, i), (i, hi)):
                if j0 < j1 and dq[j0] * dq[j1] < 0:
                    t_root = brentq(slope, th[j0], th[j1], args=(k,), xtol=xtol)
                    best[k] = max(best[k], abs(float(value(t_root, k))))


def ivp_peaks(kind: str, r: float, zeta: float, alpha: float) -> tuple[dict, int]:
    return piecewise_peaks(
        kind, r, zeta, alpha, method=IVP_METHOD, rtol=IVP_RTOL, atol=IVP_ATOL,
        samples=IVP_SAMPLES, decay=IVP_DECAY, horizon=IVP_HORIZON, xtol=2e-12, strict=False,
    )


def reference_peaks(kind: str, r: float, zeta: float, alpha: float,
                    rtol: float = REF_RTOL, atol: float = REF_ATOL) -> dict:
    return piecewise_peaks(
        kind, r, zeta, alpha, method=REF_METHOD, rtol=rtol, atol=atol, samples=REF_SAMPLES,
        decay=REF_DECAY, horizon=REF_HORIZON, xtol=1e-15, strict=True,
    )[0]


# --------------------------------------------------------------------------- helpers
def handed_over(kind: str, ratios: np.ndarray) -> int:
    """Points of the grid the vectorised SDOF sweep does not certify (they go to the
    one-point ``hybrid.simulate``)."""
    from suspension_ctrl.hybrid import sdof_sweep

    r, z, a = (x.ravel() for x in np.meshgrid(ratios, ZETAS, ALPHAS, indexing="ij"))
    table = np.zeros((r.size, 2, 2))  # damping ratio by point, phase, region
    if kind == "jounce-rebound":
        table[:, :, 0], table[:, :, 1] = (a * z)[:, None], z[:, None]
    else:
        table[:, 0, :], table[:, 1, :] = (a * z)[:, None], z[:, None]
    _, redo = sdof_sweep.sweep(r, table, kind == "jounce-rebound")
    return int(redo.sum())


def rel(a: float | np.ndarray, b: float | np.ndarray) -> np.ndarray:
    return np.abs(np.asarray(a) - np.asarray(b)) / np.abs(np.asarray(b))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small grid and subset")
    ap.add_argument(
        "--check-all",
        action="store_true",
        help="run the reference (and solve_ivp) on every grid point; exit 1 if an exact"
        " peak is off by more than 1e-9",
    )
    args = ap.parse_args()
    n_r = 6 if args.quick else 40  # ratios
    ref_every = 1 if args.quick else 2  # reference and solve_ivp on every other ratio
    n_repeat = 1 if args.quick else 2  # timed runs of solve_ivp
    if args.check_all:
        ref_every = 1
    t_start = time.perf_counter()

    print("SDOF bi-state damper, versed-sine bump: exact spectrum vs solve_ivp with events")
    print(
        f"python {platform.python_version()}, numpy {np.__version__}, scipy {scipy.__version__},"
        f" {platform.machine()}"
    )
    print(f"suspension_ctrl from {Path(hybrid.__file__).resolve().parent.parent}")
    ratios = np.geomspace(R_MIN, R_MAX, n_r)
    cells = [(i, j, k) for i in range(n_r) for j in range(len(ZETAS)) for k in range(len(ALPHAS))]
    sub = [cell for cell in cells if cell[0] % ref_every == 0]
    print(
        f"grid: {n_r} ratios geomspace({R_MIN:g}, {R_MAX:g}) x zeta in {ZETAS} x alpha in"
        f" {ALPHAS} = {len(cells)} points per damper; dampers {', '.join(KINDS)}"
    )
    print(
        f"solve_ivp and reference on {len(sub)} points per damper"
        f" ({'every ratio' if ref_every == 1 else 'every other ratio'})"
    )
    print(
        f"competitor: solve_ivp {IVP_METHOD} rtol={IVP_RTOL:g} atol={IVP_ATOL:g}, terminal"
        f" events, {IVP_SAMPLES} samples per shortest period + brentq refinement, stop at"
        f" {IVP_DECAY:g} of the peaks or {IVP_HORIZON} periods after the bump"
    )
    print(
        f"reference: solve_ivp {REF_METHOD} rtol={REF_RTOL:g} atol={REF_ATOL:g}, same pieces,"
        f" {REF_SAMPLES} samples per shortest period + brentq refinement, stop at"
        f" {REF_DECAY:g} of the peaks (energy bound)"
    )

    # warm-up (imports, first calls) outside the timed runs
    hybrid.bistate_spectrum([2.0], [0.3], [0.5], damper=KINDS[0])
    ivp_peaks(KINDS[0], 2.0, 0.3, 0.5)

    results = {}
    for kind in KINDS:
        print(f"\n---- {kind} ({DAMPER_NAMES[kind]}) " + "-" * 50)
        # ---- exact -------------------------------------------------------------------
        times = []
        for _ in range(EXACT_REPEAT):
            t0 = time.perf_counter()
            spec = hybrid.bistate_spectrum(ratios, list(ZETAS), list(ALPHAS), damper=kind)
            times.append(time.perf_counter() - t0)
        t_exact = min(times)
        us_exact = t_exact / len(cells) * 1e6
        exact = {q: spec[f"peak_{q}"].values for q in QUANTITIES}
        print(
            f"[exact] bistate_spectrum on {len(cells)} points: best of {EXACT_REPEAT} ="
            f" {t_exact * 1e3:.1f} ms ({', '.join(f'{x * 1e3:.1f}' for x in times)})"
            f" -> {us_exact:.0f} us/point"
        )
        handed = handed_over(kind, ratios)
        print(f"  points handed by the vectorised sweep to the one-point simulate: "
              f"{handed} of {len(cells)}")
        # single simulate calls on the subset (the one-point event-driven path): per-point
        # cost, and its agreement with the vectorised sweep
        ex_ms = np.empty(len(sub))
        one_point_gap = 0.0
        plant = hybrid.sdof_plant()
        for m, (i, j, k) in enumerate(sub):
            damper = getattr(hybrid, DAMPER_NAMES[kind])(ZETAS[j], ALPHAS[k])
            t0 = time.perf_counter()
            res = hybrid.simulate(plant, damper, float(ratios[i]))
            ex_ms[m] = (time.perf_counter() - t0) * 1e3
            for q in QUANTITIES:
                gap = abs(res.peaks[q] - exact[q][i, j, k]) / abs(res.peaks[q])
                one_point_gap = max(one_point_gap, gap)
        print(f"  one-point path (simulate) against the sweep: worst relative gap "
              f"{one_point_gap:.1e}")

        # ---- reference ---------------------------------------------------------------
        t0 = time.perf_counter()
        ref = {q: np.empty(len(sub)) for q in QUANTITIES}
        for m, (i, j, k) in enumerate(sub):
            p = reference_peaks(kind, float(ratios[i]), ZETAS[j], ALPHAS[k])
            for q in QUANTITIES:
                ref[q][m] = p[q]
        t_ref = time.perf_counter() - t0
        print(
            f"[reference] {len(sub)} points: {t_ref:.1f} s"
            f" ({t_ref / len(sub) * 1e3:.0f} ms/point)"
        )

        # ---- competitor --------------------------------------------------------------
        ivp = {q: np.empty(len(sub)) for q in QUANTITIES}
        calls = np.empty(len(sub), int)
        ivp_ms = np.empty(len(sub))
        ivp_times = []
        for _ in range(n_repeat):
            t0 = time.perf_counter()
            for m, (i, j, k) in enumerate(sub):
                t1 = time.perf_counter()
                p, calls[m] = ivp_peaks(kind, float(ratios[i]), ZETAS[j], ALPHAS[k])
                ivp_ms[m] = (time.perf_counter() - t1) * 1e3
                for q in QUANTITIES:
                    ivp[q][m] = p[q]
            ivp_times.append(time.perf_counter() - t0)
        t_ivp = min(ivp_times)
        us_ivp = t_ivp / len(sub) * 1e6
        print(
            f"[solve_ivp] {len(sub)} points: best of {n_repeat} = {t_ivp:.2f} s"
            f" ({', '.join(f'{x:.2f}' for x in ivp_times)}) -> {us_ivp:.0f} us/point;"
            f" {calls.min()}..{calls.max()} solve_ivp calls/point (mean {calls.mean():.1f})"
        )

        switches = np.array([spec["switches_on_bump"].values[c] for c in sub])
        print(f"  by (zeta, alpha), mean over the {len(sub) // (len(ZETAS) * len(ALPHAS))}"
              " ratios of the subset (single simulate calls; last solve_ivp run):")
        print(f"  {'zeta':>6} {'alpha':>6} {'simulate ms':>12} {'on-bump sw':>11}"
              f" {'solve_ivp ms':>13} {'calls':>6} {'ivp/sim':>8}")
        for j, z in enumerate(ZETAS):
            for k, a in enumerate(ALPHAS):
                sel = np.array([c[1] == j and c[2] == k for c in sub])
                print(f"  {z:>6g} {a:>6g} {ex_ms[sel].mean():>12.1f}"
                      f" {switches[sel].mean():>11.1f}"
                      f" {ivp_ms[sel].mean():>13.1f} {calls[sel].mean():>6.1f}"
                      f" {ivp_ms[sel].mean() / ex_ms[sel].mean():>7.1f}x")
        ex_sub = {q: np.array([exact[q][c] for c in sub]) for q in QUANTITIES}
        err_exact = {q: rel(ex_sub[q], ref[q]) for q in QUANTITIES}
        err_ivp = {q: rel(ivp[q], ref[q]) for q in QUANTITIES}
        bad = [(q, m) for q in QUANTITIES for m in np.flatnonzero(err_exact[q] > GOAL_ERROR)]
        if bad:
            print(f"[exact] {len(bad)} (quantity, point) pairs with rel. error > {GOAL_ERROR:g}:")
            print(f"  {'quantity':<22} {'r':>10} {'zeta':>5} {'alpha':>5} {'exact':>20}"
                  f" {'reference':>20} {'rel err':>9}")
            for q, m in bad:
                i, j, k = sub[m]
                print(f"  {q:<22} {ratios[i]:>10.6g} {ZETAS[j]:>5g} {ALPHAS[k]:>5g}"
                      f" {ex_sub[q][m]:>20.14g} {ref[q][m]:>20.14g} {err_exact[q][m]:>9.2e}")
        else:
            print(f"[exact] all {len(sub)} reference points within {GOAL_ERROR:g}"
                  " for both quantities")
        for label, errs in (("exact", err_exact), ("solve_ivp", err_ivp)):
            where = []
            for q in QUANTITIES:
                m = int(np.argmax(errs[q]))
                i, j, k = sub[m]
                where.append(f"{LABELS[q]} {errs[q][m]:.1e} (r={ratios[i]:.4g},"
                             f" zeta={ZETAS[j]:g}, alpha={ALPHAS[k]:g})")
            print(f"  worst {label}: " + "; ".join(where))
        results[kind] = dict(us_exact=us_exact, us_ivp=us_ivp, err_exact=err_exact,
                             err_ivp=err_ivp, n_exact=len(cells), n_sub=len(sub),
                             t_exact=t_exact, t_ivp=t_ivp, handed=handed)

    # ---- reference self-check ----------------------------------------------------------
    chk = [(kind, r, z, a) for kind in KINDS for r in (0.3, 3.0, 30.0) for z, a in
           ((0.2, 0.0), (0.5, 0.5))]
    if args.quick:
        chk = chk[::3]
    d, d_at = 0.0, None
    for kind, r, z, a in chk:
        pa = reference_peaks(kind, r, z, a)
        pb = reference_peaks(kind, r, z, a, rtol=1e-12, atol=1e-14)
        for q in QUANTITIES:
            if float(rel(pb[q], pa[q])) >= d:
                d, d_at = float(rel(pb[q], pa[q])), (q, kind, r, z, a)
    print(
        f"\nreference self-check (rtol 1e-13 vs 1e-12) on {len(chk)} points: max rel diff"
        f" {d:.1e} ({d_at[0]}, {d_at[1]} at r={d_at[2]:g}, zeta={d_at[3]:g},"
        f" alpha={d_at[4]:g})"
    )

    # ---- table ---------------------------------------------------------------------------
    width = 106
    print("\n" + "=" * width)
    print(f"{'damper':<16} {'exact':>11} {'solve_ivp':>11} {'ratio':>8}"
          f" {'worst rel. error exact':>27} {'worst rel. error solve_ivp':>29}")
    print(f"{'':<16} {'us/point':>11} {'us/point':>11} {'':>8}"
          f" {'accel':>13} {'rel displ':>13} {'accel':>14} {'rel displ':>14}")
    print("-" * width)
    for kind, res in results.items():
        ratio = res["us_ivp"] / res["us_exact"]
        ee = [float(res["err_exact"][q].max()) for q in QUANTITIES]
        ei = [float(res["err_ivp"][q].max()) for q in QUANTITIES]
        print(f"{kind:<16} {res['us_exact']:>11.0f} {res['us_ivp']:>11.0f} {ratio:>7.1f}x"
              f" {ee[0]:>13.2e} {ee[1]:>13.2e} {ei[0]:>14.2e} {ei[1]:>14.2e}")
    n_ex = sum(res["n_exact"] for res in results.values())
    n_sub = sum(res["n_sub"] for res in results.values())
    us_exact = sum(res["t_exact"] for res in results.values()) / n_ex * 1e6
    us_ivp = sum(res["t_ivp"] for res in results.values()) / n_sub * 1e6
    ratio = us_ivp / us_exact
    we = max(float(res["err_exact"][q].max()) for res in results.values() for q in QUANTITIES)
    wi = max(float(res["err_ivp"][q].max()) for res in results.values() for q in QUANTITIES)
    print(f"{'both':<16} {us_exact:>11.0f} {us_ivp:>11.0f} {ratio:>7.1f}x")
    print("-" * width)
    print(f"exact on {n_ex} points, solve_ivp and errors on {n_sub} points")
    print("=" * width)
    print(
        f"bi-state spectrum: exact {us_exact:.0f} us/point, solve_ivp(rtol {IVP_RTOL:g})"
        f" {us_ivp:.0f} us/point: {ratio:.1f} x cheaper; worst error exact {we:.1e},"
        f" solve_ivp {wi:.1e}"
    )
    ok_speed, ok_err = ratio >= GOAL_SPEEDUP, we <= GOAL_ERROR
    print(
        f"goal: >= {GOAL_SPEEDUP:.0f}x cheaper per point: {'MET' if ok_speed else 'NOT MET'}"
        f" ({ratio:.1f}x); rel. error <= {GOAL_ERROR:g}: {'MET' if ok_err else 'NOT MET'}"
        f" (worst {we:.2e})"
    )
    ok_cost = True
    for kind, res in results.items():
        ms = res["us_exact"] / 1e3
        met = ms <= GOAL_MS_PER_POINT
        ok_cost &= met
        worst = max(float(res["err_exact"][q].max()) for q in QUANTITIES)
        print(f"{kind} {ms:.3f} ms/pt (target <= {GOAL_MS_PER_POINT:g} ms): "
              f"{'MET' if met else 'NOT MET'}; {res['us_ivp'] / res['us_exact']:.0f}x cheaper"
              f" than solve_ivp; worst rel. error {worst:.1e}; {res['handed']} of "
              f"{res['n_exact']} points handed to simulate")
    print(f"GOAL {'MET' if ok_speed and ok_err and ok_cost else 'NOT MET'}")
    print(f"total benchmark time {time.perf_counter() - t_start:.1f} s")
    if args.check_all and not ok_err:
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
