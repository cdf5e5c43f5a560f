"""Limiting performance of the semi-active SDOF over the versed-sine bump.

The normalised SDOF (``m = wn = hb = 1``; times in ``1/wn``, lengths over ``hb``,
accelerations over ``wn^2 hb``) keeps its spring; the damper is semi-active: its force
is ``2 zeta(t) z'`` with ``zeta(t)`` any measurable history in ``[zeta_min, zeta_max]``
(dissipative at every instant). With the base ``y = (1 - cos(r t))/2`` on
``0 <= t <= tp = 2 pi / r`` (``r = w/wn = tn/tp``) and ``z = x - y``,

    z'' + 2 zeta(t) z' + z = -y'',      x'' = -(z + 2 zeta(t) z'),

starting at rest (``z(0) = z'(0) = 0``). The problem

    minimise  A = max_{t >= 0} |x''(t)|   subject to   |z(t)| <= D  for all t >= 0

is the semi-active counterpart of :mod:`suspension_ctrl.analysis.limit` (whose value, over
all forces, is below this one). It is not convex: the force is bilinear in ``zeta`` and
``z'``.

Method
------
* **Lower bound** (:attr:`SemiActiveLimit.lower_bound`): a mixed-integer linear programme
  (:func:`scipy.optimize.milp`, HiGHS) on a time grid with ``n`` equal intervals on the
  bump and ``n`` after it, up to the horizon ``T = tp + 2 pi`` (one natural period after
  the bump). The unknowns are the rattle ``z_k`` and its rate ``w_k = z'_k`` at the nodes
  and, on each interval, the damper force at its two ends; the force is linear in time
  across the interval, so each interval's dynamics are integrated exactly (the matrix
  exponential of the oscillator augmented by the force's and the base's generators).
  The semi-active set is imposed on each end value ``g`` against its node's ``w``: ``g``
  between ``2 zeta_min w`` and ``2 zeta_max w``, the side chosen by one binary per node
  (the sign of ``w``; big-M constraints with ``M = 2 (zeta_max - zeta_min) W``, ``W`` a
  bound on ``|w|`` that is doubled whenever the optimum comes within 10 % of it).
  ``|z_k| <= D`` and ``A >= |z_k + g|`` hold at the nodes (both one-sided values of the
  force). With ``zeta_min = zeta_max`` there are no binaries (an LP). The grid is
  refined, ``n = 16, 32, 64, ...``, until the optimum changes by less than ``tol``
  relative. The coarsest grid (``n = 16``) is searched over all sign patterns; on the
  finer ones the sign of ``z'`` is fixed to the previous grid's away from its sign
  changes (the binaries stay free within one coarse interval of each change; all are
  freed again if that is infeasible) and ``W`` is set to twice the previous grid's
  ``max |w|``.

  **This is not a rigorous relaxation**, for three reasons: the force being linear
  within an interval is a discretisation (error ``O(h^2)``); the finer grids search only
  near the coarse grid's sign pattern; and ``W`` is found adaptively. (Imposing the
  constraints only at the nodes, and nothing after ``T``, can only lower the value.) The
  reported ``lower_bound`` is the finest grid's MILP dual bound minus the change of the
  optimum from the previous grid, an allowance for the remaining discretisation error
  (about three times it for second-order convergence): a *grid-converged estimate* of a
  lower bound, not a proof.
* **Upper bound** (:attr:`SemiActiveLimit.upper_bound`): feasible histories simulated
  *exactly*, the best one kept. Candidates: (i) on each MILP grid, a piecewise-constant
  ``zeta`` tracking the MILP's acceleration (``8`` pieces per interval; on each piece
  the constant ``zeta`` in range that makes the exact ``x''`` at its mid-point equal the
  MILP's, found by Brent's method on the exact solution from the exact state, so errors
  do not accumulate), ``zeta_max`` after the horizon; if its exact rattle exceeds ``D``
  the MILP is solved again with ``D`` tightened by 1.5 times the excess (up to four
  times); (ii) every linear damper of a grid of 41 ratios in ``[zeta_min, zeta_max]``
  (closed form, :func:`~suspension_ctrl.engine.closed_form.normalised_peaks`); (iii) the
  switched damper (``zeta_min`` on the bump, ``zeta_max`` after). A piecewise-constant
  history is simulated by :func:`simulate_history`: each piece is a linear ODE solved by
  the matrix exponential of the augmented generator (oscillator, ``cos`` and ``sin`` of
  the base); the peaks of ``|z|`` and ``|x''|`` are taken at the pieces' ends (one-sided,
  as ``x''`` jumps with ``zeta``) and at the zeros of their derivatives (sign changes on
  a few samples per piece, refined by Brent's method on the exact solution). After the
  last piece the free decay with ``zeta_max`` obeys ``q'' + 2 zeta q' + q = 0`` for
  ``q = z`` and ``q = x''``, so ``q^2 + q'^2`` never increases: the decay is followed
  until ``sqrt(q^2 + q'^2)`` is below the running peak, which certifies the peaks over
  all ``t >= 0``. A history counts only if its exact peak ``|z|`` is ``<= D (1 + 1e-9)``.
  The upper bound is rigorous (up to round-off and to a derivative zero pair missed
  between two samples of a piece, which the pieces' shortness makes implausible).
* **Infeasibility**: if the MILP is infeasible on the grids ``n = 16, 32, 64`` (all sign
  patterns searched), no admissible history is taken to keep ``|z| <= D``, and
  :class:`~suspension_ctrl.errors.ParameterError` is raised. This is decided on a grid
  too, so within ``O(h^2)`` of the feasibility boundary it can err either way (more
  damping does not always mean less rattle, so no single damper decides it).
"""

from __future__ import annotations

import math
import time as _time
from dataclasses import dataclass, field

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.engine import closed_form
from suspension_ctrl.errors import ParameterError, SimulationError

__all__ = ["HistoryPeaks", "SemiActiveLimit", "semi_active_limit", "simulate_history"]

#: Sub-intervals of each MILP interval on which the upper bound's ``zeta`` is constant.
_SUB = 8
#: Relative tolerance on the rattle of a feasible history (round-off of the exact solution).
_RATTLE_RTOL = 1e-9
#: Linear dampers tried for the upper bound.
_LINEAR_GRID = 41
_FIRST_N = 16
#: Grids up to this many intervals per phase are searched over all signs of ``z'``.
_GLOBAL_N = 16
#: Free signs within this many coarse intervals of a sign change of the coarse ``z'``.
_SIGN_WINDOW = 1
_MAX_N = 256


# --------------------------------------------------------------------------- result
@dataclass(frozen=True)
class SemiActiveLimit:
    """Bracket of the semi-active limit on the normalised SDOF.

    All values are normalised: accelerations over ``wn^2 hb``, displacements over ``hb``,
    times in ``1/wn`` (``wn t``).

    Attributes
    ----------
    ratio : float
        Frequency ratio ``r = w/wn = tn/tp`` [-].
    rattle : float
        Rattle space ``D/hb`` [-].
    zeta_min, zeta_max : float
        Range of the damping ratio [-].
    min_peak_acceleration : float
        The best achieved peak ``|x''|/(wn^2 hb)``, equal to :attr:`upper_bound`.
    upper_bound : float
        Exact peak ``|x''|`` of :attr:`zeta` (a history keeping ``|z| <= D``).
    lower_bound : float
        Grid-converged lower bound (see the module documentation: an estimate, not a proof).
    gap : float
        ``(upper_bound - lower_bound) / upper_bound`` [-].
    time : ndarray
        Piece boundaries ``wn t`` of the best history, shape ``(P + 1,)``.
    zeta : ndarray
        Damping ratio on each piece, shape ``(P,)``; ``zeta_max`` after ``time[-1]``.
    peak_rattle : float
        Exact ``max |z|`` of the best history over all ``t >= 0``.
    source : str
        Which candidate gave the upper bound (``"milp"``, ``"linear"`` or ``"switched"``).
    n_intervals : int
        Intervals on the bump (and after it) of the finest MILP grid.
    horizon : float
        MILP horizon ``wn T``.
    convergence : tuple of tuple
        ``(n, milp_value, milp_dual_bound)`` of every grid solved.
    converged : bool
        Whether the MILP value changed by less than ``tol`` on the last refinement.
    solve_time : float
        Wall-clock time [s].
    """

    ratio: float
    rattle: float
    zeta_min: float
    zeta_max: float
    min_peak_acceleration: float
    upper_bound: float
    lower_bound: float
    gap: float
    time: np.ndarray = field(repr=False)
    zeta: np.ndarray = field(repr=False)
    peak_rattle: float = 0.0
    source: str = "milp"
    n_intervals: int = 0
    horizon: float = 0.0
    convergence: tuple[tuple[int, float, float], ...] = field(default=(), repr=False)
    converged: bool = True
    solve_time: float = field(default=0.0, repr=False)

    def __post_init__(self) -> None:
        for name in ("time", "zeta"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    def to_dict(self) -> dict[str, float]:
        """The command line's keys: ``ratio``, ``rattle``, ``zeta_min``, ``zeta_max``,
        ``min_peak_acceleration``, ``upper_bound``, ``lower_bound`` (normalised)."""
        return {
            "ratio": float(self.ratio),
            "rattle": float(self.rattle),
            "zeta_min": float(self.zeta_min),
            "zeta_max": float(self.zeta_max),
            "min_peak_acceleration": float(self.min_peak_acceleration),
            "upper_bound": float(self.upper_bound),
            "lower_bound": float(self.lower_bound),
        }


# --------------------------------------------------------------------------- exact simulation
def _expm(m: np.ndarray) -> np.ndarray:
    """Matrix exponential of a small matrix: scaling and squaring, Taylor to degree 18.

    (For the 4x4 and 6x6 generators here this is accurate to round-off and much cheaper
    than :func:`scipy.linalg.expm`'s general machinery.)
    """
    norm = float(np.max(np.sum(np.abs(m), axis=1)))
    k = max(0, math.ceil(math.log2(norm / 0.25))) if norm > 0.25 else 0
    a = m / 2.0**k
    eye = np.eye(m.shape[0])
    term = eye
    out = eye.copy()
    for j in range(1, 19):
        term = term @ a / j
        out = out + term
    for _ in range(k):
        out = out @ out
    return out


def _generator(zeta: float, r: float) -> np.ndarray:
    """Generator of ``(z, z', cos rt, sin rt)`` with damping ratio ``zeta``."""
    return np.array([
        [0.0, 1.0, 0.0, 0.0],
        [-1.0, -2.0 * zeta, -0.5 * r * r, 0.0],
        [0.0, 0.0, 0.0, -r],
        [0.0, 0.0, r, 0.0],
    ])


@dataclass(frozen=True)
class HistoryPeaks:
    """Exact peaks of a piecewise-constant damping history (normalised).

    Attributes
    ----------
    peak_acceleration : float
        ``max_t |x''|`` over ``wn^2 hb``, over all ``t >= 0``.
    peak_rattle : float
        ``max_t |z|`` over ``hb``, over all ``t >= 0``.
    """

    peak_acceleration: float
    peak_rattle: float


def simulate_history(ratio: float, time: np.ndarray, zeta: np.ndarray,
                     zeta_after: float, *, samples: int = 6) -> HistoryPeaks:
    """Exact peaks of the normalised SDOF with a piecewise-constant damping ratio.

    Parameters
    ----------
    ratio : float
        ``r = w/wn = tn/tp`` [-], > 0.
    time : array_like
        Increasing piece boundaries ``wn t`` from 0, shape ``(P + 1,)``; the bump's end
        ``2 pi / r`` is inserted if it is not a boundary.
    zeta : array_like
        Damping ratio on each piece [-], >= 0, shape ``(P,)``.
    zeta_after : float
        Damping ratio after ``time[-1]`` (the free decay, followed until its peaks are
        certified by the non-increasing ``q^2 + q'^2``; ``zeta_after > 0`` unless the
        bump has ended before ``time[-1]``, when the undamped amplitude is used).
    samples : int
        Samples per piece at which the derivatives' signs are checked (their zeros are
        then refined by Brent's method on the exact solution).

    Returns
    -------
    HistoryPeaks
        Peak ``|x''|`` (over ``wn^2 hb``) and peak ``|z|`` (over ``hb``).
    """
    from scipy.optimize import brentq

    expm = _expm

    r = float(ratio)
    tp = 2.0 * math.pi / r
    t = np.asarray(time, dtype=float)
    zt = np.asarray(zeta, dtype=float)
    if t[-1] < tp:
        t = np.append(t, tp)
        zt = np.append(zt, zeta_after)
    if not np.any(np.isclose(t, tp, rtol=0, atol=1e-12)):
        k = int(np.searchsorted(t, tp))
        t = np.insert(t, k, tp)
        zt = np.insert(zt, k - 1, zt[k - 1])
    state = np.array([0.0, 0.0, 1.0, 0.0])
    peak_a = 0.0
    peak_z = 0.0
    cache: dict[tuple[float, float], np.ndarray] = {}

    def step(m_key: float, dt: float, mat: np.ndarray) -> np.ndarray:
        key = (m_key, dt)
        if key not in cache:
            cache[key] = expm(mat * dt)
        return cache[key]

    def scan(mat: np.ndarray, zeta_k: float, x0: np.ndarray, dt: float) -> np.ndarray:
        """Peaks on one piece of length ``dt`` from ``x0``; returns the end state."""
        nonlocal peak_a, peak_z
        c_z = np.array([1.0, 0.0, 0.0, 0.0])
        c_a = np.array([-1.0, -2.0 * zeta_k, 0.0, 0.0])
        outs = ((c_z, c_z @ mat, "z"), (c_a, c_a @ mat, "a"))
        e = step(zeta_k, dt / samples, mat)
        xs = [x0]
        for _ in range(samples):
            xs.append(e @ xs[-1])
        xs = np.array(xs)
        for c, dc, name in outs:
            vals = xs @ c
            best = float(np.max(np.abs(vals)))
            der = xs @ dc
            for j in np.nonzero(np.sign(der[:-1]) * np.sign(der[1:]) < 0)[0]:
                s0, s1 = j * dt / samples, (j + 1) * dt / samples

                def f(s: float, s_start: float = s0, j0: int = j,
                      dc: np.ndarray = dc) -> float:
                    return float(dc @ expm(mat * (s - s_start)) @ xs[j0])

                s_star = brentq(f, s0, s1, xtol=1e-14, rtol=1e-13)
                val = float(c @ expm(mat * (s_star - s0)) @ xs[j])
                best = max(best, abs(val))
            if name == "z":
                peak_z = max(peak_z, best)
            else:
                peak_a = max(peak_a, best)
        return xs[-1]

    for k in range(t.size - 1):
        dt = t[k + 1] - t[k]
        if dt <= 0:
            continue
        mat = _generator(float(zt[k]), r)
        state = scan(mat, float(zt[k]), state, dt)
        if abs(t[k + 1] - tp) <= 1e-12:
            state = np.array([state[0], state[1], 0.0, 0.0])
    # free decay with zeta_after: certify by the energy of q = z and q = x''
    za = float(zeta_after)
    mat = _generator(za, r)
    c_z = np.array([1.0, 0.0, 0.0, 0.0])
    c_a = np.array([-1.0, -2.0 * za, 0.0, 0.0])

    def envelope(x: np.ndarray) -> tuple[float, float]:
        qz, dz = c_z @ x, c_z @ mat @ x
        qa, da = c_a @ x, c_a @ mat @ x
        return math.hypot(qz, dz), math.hypot(qa, da)

    if za == 0.0:
        ez, ea = envelope(state)
        return HistoryPeaks(max(peak_a, ea), max(peak_z, ez))
    window = math.pi
    for _ in range(200):
        state = scan(mat, za, state, window)
        ez, ea = envelope(state)
        if ez <= peak_z and ea <= peak_a:
            return HistoryPeaks(peak_a, peak_z)
        window = min(2.0 * window, 50.0)
    raise SimulationError("simulate_history: the free decay did not settle")


# --------------------------------------------------------------------------- the MILP
@dataclass
class _Grid:
    n: int
    horizon: float
    nodes: np.ndarray
    phi: list[np.ndarray]  # per phase (bump, after): 2x2 transition
    gam: list[np.ndarray]  # per phase: 2x2 (columns: g at start, g at end)
    base: np.ndarray  # (N, 2) contribution of the base on each interval


def _grid(r: float, n: int, tail: float) -> _Grid:
    expm = _expm
    tp = 2.0 * math.pi / r
    hb_, ha = tp / n, tail / n
    nodes = np.concatenate([np.linspace(0.0, tp, n + 1), tp + ha * np.arange(1, n + 1)])
    phi, gam = [], []
    base = np.zeros((2 * n, 2))
    for phase, h in enumerate((hb_, ha)):
        # (z, w, u0, u1, c, s): z'' = -z - (u0 + u1 s) - (r^2/2) c, g linear = u0 + u1 s
        m = np.zeros((6, 6))
        m[0, 1] = 1.0
        m[1, 0], m[1, 2], m[1, 3] = -1.0, -1.0, 0.0
        m[2, 3] = 1.0
        if phase == 0:
            m[1, 4] = -0.5 * r * r
        m[4, 5], m[5, 4] = -r, r
        e = expm(m * h)
        phi.append(e[:2, :2])
        # g(s) = gs + (ge - gs) s/h: u0 = gs, u1 = (ge - gs)/h
        g_s = e[:2, 2] - e[:2, 3] / h
        g_e = e[:2, 3] / h
        gam.append(np.column_stack([g_s, g_e]))
        if phase == 0:
            tk = nodes[:n]
            cs = np.vstack([np.cos(r * tk), np.sin(r * tk)])
            base[:n] = (e[:2, 4:6] @ cs).T
    return _Grid(n, tp + tail, nodes, phi, gam, base)


@dataclass
class _MilpSolution:
    value: float
    dual: float
    z: np.ndarray
    w: np.ndarray
    g_start: np.ndarray
    g_end: np.ndarray


def _solve_milp(r: float, d: float, zmin: float, zmax: float, grid: _Grid,
                w_max: float, time_limit: float,
                signs: np.ndarray | None = None) -> _MilpSolution | None:
    """The MILP on ``grid``; ``None`` if infeasible.

    ``signs`` (one per node: +1, -1, or 0 for free) fixes the sign of ``z'`` at nodes.
    """
    import scipy.sparse as sp
    from scipy.optimize import LinearConstraint, milp

    n_int = 2 * grid.n
    n_nod = n_int + 1
    iz = np.arange(n_nod)
    iw = n_nod + iz
    igs = 2 * n_nod + np.arange(n_int)
    ige = igs + n_int
    ib = ige[-1] + 1 + iz
    ia = ib[-1] + 1
    n_var = ia + 1
    rows, cols, vals, lo, hi = [], [], [], [], []
    row = 0

    def add(entries: list[tuple[int, float]], lb: float, ub: float) -> None:
        nonlocal row
        for c, val in entries:
            rows.append(row)
            cols.append(c)
            vals.append(val)
        lo.append(lb)
        hi.append(ub)
        row += 1

    # dynamics: X_{k+1} = phi X_k + gam (gs, ge) + base
    for k in range(n_int):
        p = 0 if k < grid.n else 1
        phi, gam = grid.phi[p], grid.gam[p]
        for j, (inext) in enumerate((iz, iw)):
            b = grid.base[k, j]
            add([(inext[k + 1], 1.0), (iz[k], -phi[j, 0]), (iw[k], -phi[j, 1]),
                 (igs[k], -gam[j, 0]), (ige[k], -gam[j, 1])], b, b)
    big = 2.0 * (zmax - zmin) * w_max
    # semi-active set of each end value against its node's w (b = 1: w >= 0)
    for k in range(n_nod):
        add([(iw[k], 1.0), (ib[k], -w_max)], -w_max, np.inf)  # w >= -W (1 - b)
        add([(iw[k], 1.0), (ib[k], -w_max)], -np.inf, 0.0)  # w <= W b
        ends = []
        if k < n_int:
            ends.append(igs[k])
        if k > 0:
            ends.append(ige[k - 1])
        for gi in ends:
            if big == 0.0:
                add([(gi, 1.0), (iw[k], -2.0 * zmin)], 0.0, 0.0)
            else:
                # b = 1: 2 zmin w <= g <= 2 zmax w; b = 0: 2 zmax w <= g <= 2 zmin w
                add([(gi, 1.0), (iw[k], -2.0 * zmin), (ib[k], -big)], -big, np.inf)
                add([(gi, 1.0), (iw[k], -2.0 * zmax), (ib[k], big)], -np.inf, big)
                add([(gi, 1.0), (iw[k], -2.0 * zmax), (ib[k], big)], 0.0, np.inf)
                add([(gi, 1.0), (iw[k], -2.0 * zmin), (ib[k], -big)], -np.inf, 0.0)
            # peak: |z_k + g| <= A
            add([(iz[k], 1.0), (gi, 1.0), (ia, -1.0)], -np.inf, 0.0)
            add([(iz[k], 1.0), (gi, 1.0), (ia, 1.0)], 0.0, np.inf)
    a_mat = sp.csr_array((vals, (rows, cols)), shape=(row, n_var))
    lb = np.full(n_var, -np.inf)
    ub = np.full(n_var, np.inf)
    lb[iz], ub[iz] = -d, d
    lb[iw], ub[iw] = -w_max, w_max
    lb[iz[0]] = ub[iz[0]] = 0.0
    lb[iw[0]] = ub[iw[0]] = 0.0
    lb[ib], ub[ib] = 0.0, 1.0
    if signs is not None:
        lb[ib[signs > 0]] = 1.0
        ub[ib[signs < 0]] = 0.0
    lb[ia] = 0.0
    integrality = np.zeros(n_var)
    if big > 0.0:
        integrality[ib] = 1
    c = np.zeros(n_var)
    c[ia] = 1.0
    from scipy.optimize import Bounds

    res = milp(c, constraints=LinearConstraint(a_mat, lo, hi), integrality=integrality,
               bounds=Bounds(lb, ub),
               options={"time_limit": time_limit, "mip_rel_gap": 1e-6, "disp": False})
    if res.x is None:
        if res.status == 2 or "infeasible" in str(res.message).lower():
            return None
        raise SimulationError(f"semi-active MILP (n = {grid.n}) failed: {res.message}")
    dual = getattr(res, "mip_dual_bound", None)
    dual = float(res.fun) if dual is None or not np.isfinite(dual) else float(dual)
    x = res.x
    return _MilpSolution(float(res.fun), min(dual, float(res.fun)), x[iz], x[iw], x[igs],
                         x[ige])


def _sign_pattern(sol: _MilpSolution, coarse: _Grid, fine: _Grid) -> np.ndarray:
    """Signs of ``z'`` on ``fine``'s nodes from the solution on ``coarse``; 0 (free) near
    its sign changes."""
    tc, w = coarse.nodes, sol.w
    scale = max(float(np.max(np.abs(w))), 1e-300)
    sgn = np.where(np.abs(w) <= 1e-7 * scale, 0.0, np.sign(w))
    change = np.zeros(tc.size, dtype=bool)
    flips = np.nonzero((sgn[:-1] != sgn[1:]) | (sgn[:-1] == 0))[0]
    change[flips] = True
    change[np.minimum(flips + 1, tc.size - 1)] = True
    change |= sgn == 0
    h = np.diff(tc)
    tf = fine.nodes
    out = np.sign(np.interp(tf, tc, w))
    for k in np.nonzero(change)[0]:
        width = _SIGN_WINDOW * h[min(k, h.size - 1)]
        out[np.abs(tf - tc[k]) <= width] = 0.0
    return out


def _track(r: float, sol: _MilpSolution, grid: _Grid, zmin: float, zmax: float,
           sub: int) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise-constant ``zeta`` whose exact response tracks the MILP's acceleration.

    Each interval is cut into ``sub`` pieces; on each piece the constant ``zeta`` in
    ``[zeta_min, zeta_max]`` is chosen (Brent's method on the exact solution) so that
    ``x''`` at the piece's mid-point equals the MILP's (linear between its one-sided node
    values), or is as close as the range allows. Feedback on the exact state keeps the
    history from drifting off the MILP's trajectory.
    """
    from scipy.optimize import brentq

    tp = 2.0 * math.pi / r
    nodes = grid.nodes
    a_start = -(sol.z[:-1] + sol.g_start)
    a_end = -(sol.z[1:] + sol.g_end)
    x = np.array([0.0, 0.0, 1.0, 0.0])
    times = [0.0]
    zetas = []
    for k in range(nodes.size - 1):
        h = nodes[k + 1] - nodes[k]
        dt = h / sub
        for j in range(sub):
            target = a_start[k] + (a_end[k] - a_start[k]) * (j + 0.5) / sub

            def miss(zeta: float, x0: np.ndarray = x, dt: float = dt,
                     target: float = target) -> float:
                xm = _expm(_generator(zeta, r) * (0.5 * dt)) @ x0
                return -(xm[0] + 2.0 * zeta * xm[1]) - target

            f_lo, f_hi = miss(zmin), miss(zmax)
            if zmax == zmin or f_lo * f_hi > 0:
                zeta = zmin if abs(f_lo) <= abs(f_hi) else zmax
            else:
                zeta = brentq(miss, zmin, zmax, xtol=1e-12)
            x = _expm(_generator(zeta, r) * dt) @ x
            zetas.append(zeta)
            times.append(nodes[k] + (j + 1) * dt)
        if abs(nodes[k + 1] - tp) <= 1e-12:
            x = np.array([x[0], x[1], 0.0, 0.0])
    t = np.array(times)
    t[-1] = nodes[-1]
    return t, np.array(zetas)


def _check(name: str, value: object) -> float:
    arr = v.as_float_array(name, value)
    if arr.ndim or not np.isfinite(arr):
        raise ParameterError(f"`{name}`: must be a finite scalar, got {value!r}")
    return float(arr)


def semi_active_limit(ratio: float, rattle: float, zeta_min: float, zeta_max: float, *,
                      tol: float = 2e-3, max_intervals: int = _MAX_N,
                      time_limit: float = 20.0) -> SemiActiveLimit:
    """Least peak acceleration of the semi-active SDOF over the versed-sine bump.

    Brackets ``min max_t |x''|`` over damping histories ``zeta(t)`` in
    ``[zeta_min, zeta_max]`` subject to ``|z(t)| <= D`` for all ``t >= 0`` (see the module
    documentation for the method and what is, and is not, rigorous).

    Parameters
    ----------
    ratio : float
        Frequency ratio ``r = w/wn = tn/tp`` [-], > 0.
    rattle : float
        Rattle space ``D/hb`` [-], > 0.
    zeta_min, zeta_max : float
        Range of the damping ratio [-], ``0 <= zeta_min <= zeta_max``.
    tol : float
        Relative change of the MILP optimum between two grids at which the refinement
        stops, in ``[1e-5, 0.5]``.
    max_intervals : int
        Largest number of MILP intervals on the bump (and after it), >= 16.
    time_limit : float
        Time limit [s] of each MILP (its dual bound is used if it is reached).

    Returns
    -------
    SemiActiveLimit
        Normalised (accelerations over ``wn^2 hb``, displacements over ``hb``).

    Raises
    ------
    ParameterError
        For an invalid argument, or when no history in ``[zeta_min, zeta_max]`` keeps
        ``|z| <= D`` (decided by the MILP).
    SimulationError
        If a MILP fails.
    """
    start = _time.perf_counter()
    r = _check("ratio", ratio)
    d = _check("rattle", rattle)
    zmin = _check("zeta_min", zeta_min)
    zmax = _check("zeta_max", zeta_max)
    if r <= 0:
        raise ParameterError(f"`ratio`: must be > 0, got {r:g}")
    if d <= 0:
        raise ParameterError(f"`rattle`: must be > 0, got {d:g}")
    if zmin < 0:
        raise ParameterError(f"`zeta_min`: must be >= 0, got {zmin:g}")
    if zmax < zmin:
        raise ParameterError(f"`zeta_max`: must be >= zeta_min = {zmin:g}, got {zmax:g}")
    tol = _check("tol", tol)
    v.within("tol", np.asarray(tol), 1e-5, 0.5)
    max_n = v.integer("max_intervals", max_intervals, _FIRST_N)
    time_limit = v.positive_scalar("time_limit", time_limit)
    tp = 2.0 * math.pi / r
    tail = 2.0 * math.pi

    # ---- upper-bound candidates that need no MILP: linear and switched dampers
    best: tuple[float, float, np.ndarray, np.ndarray, str] | None = None

    def offer(peak: HistoryPeaks, t: np.ndarray, z: np.ndarray, source: str) -> None:
        nonlocal best
        if peak.peak_rattle <= d * (1 + _RATTLE_RTOL) and (
                best is None or peak.peak_acceleration < best[0]):
            best = (peak.peak_acceleration, peak.peak_rattle, t, z, source)

    zetas = np.unique(np.linspace(zmin, zmax, _LINEAR_GRID if zmax > zmin else 1))
    lin = closed_form.normalised_peaks(np.full(zetas.shape, r), zetas,
                                       ["acceleration", "relative_displacement"])
    acc = np.atleast_1d(lin["acceleration"].peak)
    rat = np.atleast_1d(lin["relative_displacement"].peak)
    for zk, ak, dk in zip(zetas, acc, rat, strict=True):
        offer(HistoryPeaks(float(ak), float(dk)), np.array([0.0, tp]), np.array([zk]),
              "linear")
    if zmax > zmin:
        t_sw = np.array([0.0, tp])
        offer(simulate_history(r, t_sw, np.array([zmin]), zmax), t_sw, np.array([zmin]),
              "switched")

    # ---- MILP on refined grids
    w_max = 2.0 * (0.5 * r + d + 1.0)
    signs: np.ndarray | None = None
    history: list[tuple[int, float, float]] = []
    prev: float | None = None
    lower = math.nan
    converged = False
    n = _FIRST_N
    infeasible_grids = 0
    last_n = n
    while n <= max_n:
        grid = _grid(r, n, tail)
        while True:
            sol = _solve_milp(r, d, zmin, zmax, grid, w_max, time_limit, signs)
            if sol is None and signs is not None:
                signs = None  # the fixed signs may be what is infeasible: search them all
                continue
            if sol is None or float(np.max(np.abs(sol.w))) < 0.9 * w_max:
                break
            w_max *= 2.0
        if sol is None:
            infeasible_grids += 1
            history.append((n, math.inf, math.inf))
            if infeasible_grids >= 3 or 2 * n > max_n:
                raise ParameterError(
                    f"`rattle`: no damping history in [zeta_min, zeta_max] = [{zmin:g}, "
                    f"{zmax:g}] keeps |z| <= {d:g} hb at ratio {r:g} (the MILP is infeasible "
                    f"on {infeasible_grids} grids up to {n} intervals)")
            n *= 2
            continue
        history.append((n, sol.value, sol.dual))
        last_n = n
        # upper bound from the MILP's history, tightening the rattle if it is exceeded
        d_try, cand = d, sol
        for _ in range(4):
            t_h, z_h = _track(r, cand, grid, zmin, zmax, _SUB)
            peak = simulate_history(r, t_h, z_h, zmax)
            offer(peak, t_h, z_h, "milp")
            excess = peak.peak_rattle - d
            if excess <= d * _RATTLE_RTOL:
                break
            d_try -= 1.5 * excess
            if d_try <= 0:
                break
            cand = _solve_milp(r, d_try, zmin, zmax, grid, w_max, time_limit, signs)
            if cand is None:
                break
        if prev is not None:
            change = abs(sol.value - prev)
            lower = sol.dual - change
            if change <= tol * max(sol.value, 1e-12):
                converged = True
                break
        prev = sol.value
        n *= 2
        if n > _GLOBAL_N:
            signs = _sign_pattern(sol, grid, _grid(r, n, tail))
            w_max = min(w_max, max(2.0 * float(np.max(np.abs(sol.w))), 1e-3))
    if math.isnan(lower):
        lower = history[-1][2]
    if best is None:
        raise SimulationError(
            "semi_active_limit: the MILP is feasible but no exactly simulated history keeps "
            f"|z| <= {d:g}; try a smaller `tol` or larger `max_intervals`")
    upper, peak_z, t_best, z_best, source = best
    lower = max(0.0, min(lower, upper))
    return SemiActiveLimit(
        ratio=r, rattle=d, zeta_min=zmin, zeta_max=zmax,
        min_peak_acceleration=upper, upper_bound=upper, lower_bound=lower,
        gap=(upper - lower) / upper if upper > 0 else 0.0,
        time=t_best, zeta=z_best, peak_rattle=peak_z, source=source,
        n_intervals=last_n, horizon=tp + tail, convergence=tuple(history),
        converged=converged, solve_time=_time.perf_counter() - start)
