"""Exact response of the SDOF to a versed-sine bump, and its exact peaks.

The closed forms come from ``symbolic/sdof.py`` (emitted into
``suspension_ctrl/_generated/sdof_kernels.py``). Everything in this module is
normalised unless its name says otherwise:

* time ``tau = t / tp`` (the bump occupies ``0 <= tau <= 1``);
* displacements over ``hb``, velocities over ``wn hb``, accelerations over
  ``wn**2 hb``, jerks over ``wn**3 hb``;
* ``r = w / wn = tn / tp`` the frequency ratio, ``zeta`` the damping ratio.

Extremes (the largest and smallest ``q(t)``, as
:class:`~suspension_ctrl.engine.extremes.Extremes`) are found from the closed form:
during the bump (the *primary* phase) the candidates are the bump's ends and every root
of ``q'`` (bracketed on a grid finer than either oscillation, then solved to machine
precision); after the bump (the *residual* phase) the free response is a damped sinusoid
(or a sum of two exponentials) whose stationary points are known in closed form.

Below critical damping and away from resonance (where the forced and free parts do not
cancel) the bump response is used in modal form, ``q = c0 + Re(F e^(i phi)) + Re(K
e^(lam theta))`` with per-point coefficients: the bracketing grid costs one matrix
product per point, each root one evaluation of two phasors, and every point is computed
by array operations that do not depend on the other points in the call. Elsewhere the
generated kernels (or the matrix exponential near resonance) are evaluated on the grid
and the roots refined by bracketed Newton iterations, finished by
:func:`scipy.optimize.elementwise.find_root` where needed (SciPy is imported only then).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl._generated import sdof_kernels as _k
from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.engine.extremes import Extremes
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.roots import bracketed_newton

#: Quantities whose peaks are computed, with the bump-kernel outputs of the value and
#: its derivative, and the coefficients ``(alpha, beta)`` of ``q = alpha z + beta z'``
#: after the bump (``beta`` may depend on ``zeta``, so it is a function of it).
QUANTITIES: dict[str, tuple[str, str, object]] = {
    "acceleration": ("x_dd", "x_ddd", lambda zeta: (-1.0, -2.0 * zeta)),
    "displacement": ("x", "x_d", lambda zeta: (1.0, 0.0)),
    "relative_displacement": ("z", "z_d", lambda zeta: (1.0, 0.0)),
    "velocity": ("x_d", "x_dd", lambda zeta: (0.0, 1.0)),
    "relative_velocity": ("z_d", "z_dd", lambda zeta: (0.0, 1.0)),
}
#: Default quantities of :func:`normalised_peaks`.
DEFAULT_QUANTITIES = ("acceleration", "displacement", "relative_displacement", "relative_velocity")

_BUMP_INDEX = {name: i for i, name in enumerate(_k.BUMP_OUTPUTS)}
#: Second derivative of each quantity during the bump, as the kernel output it equals;
#: for the acceleration it is ``-z'' - 2 zeta z'''`` (marked by ``True``).
_SECOND = {
    "acceleration": (_BUMP_INDEX["z_dd"], True),
    "displacement": (_BUMP_INDEX["x_dd"], False),
    "relative_displacement": (_BUMP_INDEX["z_dd"], False),
    "velocity": (_BUMP_INDEX["x_ddd"], False),
    "relative_velocity": (_BUMP_INDEX["z_ddd"], False),
}
#: Bracketing grid: samples per period of the faster of the input and the free
#: oscillation. The grid only brackets roots of ``q'``; a discrete maximum of ``|q|``
#: without a sign change of ``q'`` beside it (two roots inside one interval) is refined
#: by a bracketed minimisation, so the grid density is a matter of speed only.
_SAMPLES_PER_PERIOD = 8
#: Below this value of ``(1 - r**2)**2 + (2 zeta r)**2`` (lightly damped and close to
#: resonance) the partial-fraction coefficients grow like its inverse square root and
#: cancel, losing about ``eps / D`` in relative accuracy; there the bump response is
#: evaluated from the matrix exponential instead.
_NEAR_RESONANCE = 1e-4


def bump_regime(ratio: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """Name of the closed form used at each ``(ratio, zeta)`` during the bump.

    ``"undamped_resonant"`` at ``zeta == 0, r == 1``; ``"undamped"`` at ``zeta == 0``;
    ``"underdamped"`` for ``0 < zeta < 1``; ``"critical"`` at ``zeta == 1``;
    ``"overdamped"`` for ``zeta > 1``.
    """
    r, z = np.broadcast_arrays(np.asarray(ratio, float), np.asarray(zeta, float))
    out = np.full(r.shape, "underdamped", dtype=object)
    out[z == 0] = "undamped"
    out[(z == 0) & (r == 1)] = "undamped_resonant"
    out[z == 1] = "critical"
    out[z > 1] = "overdamped"
    return out


def _masks(zeta: np.ndarray, r: np.ndarray | None = None) -> list[tuple[np.ndarray, object]]:
    und = zeta == 0
    masks = []
    if r is not None:
        res = und & (r == 1)
        masks.append((res, _k.bump_undamped_resonant))
        masks.append((und & ~res, _k.bump_undamped))
        fns = (_k.bump_underdamped, _k.bump_critical, _k.bump_overdamped)
    else:
        masks.append((und, _k.free_undamped))
        fns = (_k.free_underdamped, _k.free_critical, _k.free_overdamped)
    masks.append(((zeta > 0) & (zeta < 1), fns[0]))
    masks.append((zeta == 1, fns[1]))
    masks.append((zeta > 1, fns[2]))
    return masks


def _near_resonance(r: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    d = (1.0 - r**2) ** 2 + (2.0 * zeta * r) ** 2
    return (d < _NEAR_RESONANCE) & ~((zeta == 0) & (r == 1))


def _bump_expm(tau: np.ndarray, r: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """Bump-kernel outputs from the matrix exponential of the augmented system.

    State ``(z, z', c, s)`` with ``c = (r**2/2) cos(r theta)``, ``s = (r**2/2) sin(r
    theta)`` (the input's generator: ``c' = -r s``, ``s' = r c``) and ``z'' = -z - 2 zeta
    z' - c``. Well conditioned at and near resonance, where the closed form cancels.
    """
    from scipy.linalg import expm

    theta = TWO_PI * tau / r
    n = tau.size
    m = np.zeros((n, 4, 4))
    m[:, 0, 1] = 1.0
    m[:, 1, 0] = -1.0
    m[:, 1, 1] = -2.0 * zeta
    m[:, 1, 2] = -1.0
    m[:, 2, 3] = -r
    m[:, 3, 2] = r
    w0 = np.zeros((n, 4))
    w0[:, 2] = 0.5 * r**2
    w = np.einsum("nij,nj->ni", expm(m * theta[:, None, None]), w0)
    z, zd, c, sn = w.T
    zdd = -z - 2.0 * zeta * zd - c
    zddd = -zd - 2.0 * zeta * zdd + r * sn
    y = 0.5 * (1.0 - np.cos(r * theta))
    yd = 0.5 * r * np.sin(r * theta)
    return np.array([z, zd, zdd, zddd, z + y, zd + yd, zdd + c, zddd - r * sn])


def _bump_eval(tau: np.ndarray, r: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """All bump-kernel outputs, shape ``(8, *broadcast shape)``."""
    tau, r, zeta = np.broadcast_arrays(tau, r, zeta)
    shape = tau.shape
    tau, r, zeta = tau.ravel(), r.ravel(), zeta.ravel()
    out = np.empty((len(_k.BUMP_OUTPUTS), tau.size))
    near = _near_resonance(r, zeta)
    for mask, fn in _masks(zeta, r):
        mask = mask & ~near
        if mask.all():
            for i, val in enumerate(fn(tau, r, zeta)):
                out[i] = val
        elif mask.any():
            for i, val in enumerate(fn(tau[mask], r[mask], zeta[mask])):
                out[i, mask] = val
    if near.any():
        out[:, near] = _bump_expm(tau[near], r[near], zeta[near])
    return out.reshape((len(_k.BUMP_OUTPUTS), *shape))


def free_eval(theta: np.ndarray, q0: np.ndarray, v0: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """Free response and three derivatives, shape ``(4, *broadcast shape)``."""
    theta, q0, v0, zeta = np.broadcast_arrays(theta, q0, v0, zeta)
    shape = theta.shape
    theta, q0, v0, zeta = theta.ravel(), q0.ravel(), v0.ravel(), zeta.ravel()
    out = np.empty((4, theta.size))
    for mask, fn in _masks(zeta):
        if mask.any():
            for i, val in enumerate(fn(theta[mask], q0[mask], v0[mask], zeta[mask])):
                out[i, mask] = val
    return out.reshape((4, *shape))


#: Supported ranges: below ``RATIO_MIN`` the bracketing grid (8 samples per natural
#: period across ``1/r`` periods) grows without bound; beyond the upper limits the
#: closed forms overflow.
RATIO_MIN, RATIO_MAX, ZETA_MAX = 1e-4, 1e6, 1e3


def _check_ratio_zeta(ratio: object, zeta: object) -> tuple[np.ndarray, np.ndarray]:
    r = v.positive("ratio", ratio)
    z = v.nonnegative("zeta", zeta)
    v.within("ratio", r, RATIO_MIN, RATIO_MAX)
    v.within("zeta", z, 0.0, ZETA_MAX)
    r, z = v.broadcast(ratio=r, zeta=z)
    return r, z


def normalised_response(ratio: float, zeta: float, tau: np.ndarray) -> dict[str, np.ndarray]:
    """Exact normalised time history at times ``tau = t / tp``.

    Parameters
    ----------
    ratio : float
        Frequency ratio ``r = w / wn = tn / tp`` [-], > 0.
    zeta : float
        Damping ratio [-], >= 0.
    tau : array_like
        Times over the bump duration, ``t / tp`` [-]; the bump is ``0 <= tau <= 1``,
        the system is at rest for ``tau < 0``.

    Returns
    -------
    dict of ndarray
        ``y`` (base, over ``hb``), ``x``, ``z`` (over ``hb``), ``x_d``, ``z_d`` (over
        ``wn hb``), ``x_dd``, ``z_dd`` (over ``wn**2 hb``), ``x_ddd`` (over
        ``wn**3 hb``). ``z_dd`` and ``x_ddd`` jump at the bump's ends.
    """
    r = v.positive_scalar("ratio", ratio)
    z = v.nonnegative_scalar("zeta", zeta)
    v.within("ratio", np.asarray(r), RATIO_MIN, RATIO_MAX)
    v.within("zeta", np.asarray(z), 0.0, ZETA_MAX)
    tau = v.as_float_array("tau", tau)
    names = ("y", "x", "z", "x_d", "z_d", "x_dd", "z_dd", "x_ddd")
    out = {n: np.zeros(tau.shape) for n in names}
    on = (tau >= 0) & (tau <= 1)
    after = tau > 1
    if on.any():
        b = _bump_eval(tau[on], r, z)
        for n in names[1:]:
            out[n][on] = b[_BUMP_INDEX[n]]
        out["y"][on] = 0.5 * (1 - np.cos(TWO_PI * tau[on]))
    if after.any():
        end = _bump_eval(np.array(1.0), r, z)
        z1, v1 = end[_BUMP_INDEX["z"]], end[_BUMP_INDEX["z_d"]]
        f = free_eval(TWO_PI * (tau[after] - 1.0) / r, z1, v1, z)
        out["x"][after] = out["z"][after] = f[0]
        out["x_d"][after] = out["z_d"][after] = f[1]
        out["x_dd"][after] = out["z_dd"][after] = f[2]
        out["x_ddd"][after] = f[3]
    return out


def _grid_size(r: np.ndarray) -> np.ndarray:
    """Grid intervals across the bump: at least 8 per period of either oscillation.

    The number of natural periods in the bump, ``1/r``, is rounded up to 1, 2, 3, 4, 6,
    8, 12, ... so that points share grids (one kernel call per grid).
    """
    periods = np.maximum(1.0, 1.0 / r)
    k = np.ceil(np.log2(periods) * 2.0) / 2.0
    nice = np.where(k % 1 == 0, 2.0**k, 1.5 * 2.0 ** np.floor(k))
    nice = np.maximum(nice, np.ceil(periods))
    return (_SAMPLES_PER_PERIOD * nice).astype(int)


def _max_min(p: np.ndarray, value: np.ndarray, tau: np.ndarray, n: int) -> tuple[np.ndarray, ...]:
    """For each point index in ``p``, the candidates of largest and smallest ``value``.

    Returns ``(max, max_tau, min, min_tau)``, each of length ``n``; among equal values the
    earliest candidate in the input order is taken.
    """
    order = np.lexsort((value, p))
    p, value, tau = p[order], value[order], tau[order]
    first = np.ones(p.shape, bool)
    first[1:] = p[1:] != p[:-1]
    last = np.ones(p.shape, bool)
    last[:-1] = first[1:]
    vmax, tmax, vmin, tmin = (np.zeros(n) for _ in range(4))
    vmin[p[first]] = value[first]
    tmin[p[first]] = tau[first]
    vmax[p[last]] = value[last]
    tmax[p[last]] = tau[last]
    return vmax, tmax, vmin, tmin


def _select(values: np.ndarray, which: np.ndarray) -> np.ndarray:
    """``values[which[i], i]`` for a ``(8, n)`` array of kernel outputs."""
    return np.take_along_axis(values, which[None, :], axis=0)[0]


def _refine_extremum(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, r: np.ndarray, zeta: np.ndarray,
    which: np.ndarray, sign: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """Maximise ``sign * q`` on ``[a, c]`` given ``sign q(b) >= sign q(a), sign q(c)``.

    Element-wise: ``which`` indexes the kernel output of ``q``; ``sign = 1`` refines a
    local maximum of ``q``, ``sign = -1`` a local minimum. Returns ``(tau, q)``.
    """
    from scipy.optimize import elementwise

    def f(x: np.ndarray, rr: np.ndarray, zz: np.ndarray, ww: np.ndarray,
          ss: np.ndarray) -> np.ndarray:
        return -ss * _select(_bump_eval(x, rr, zz), ww)

    res = elementwise.find_minimum(f, (a, b, c), args=(r, zeta, which, sign))
    return res.x, _select(_bump_eval(res.x, r, zeta), which)


def _bracketed_newton(
    lo: np.ndarray,
    hi: np.ndarray,
    glo: np.ndarray,
    ghi: np.ndarray,
    r: np.ndarray,
    zeta: np.ndarray,
    d1: np.ndarray,
    d2: np.ndarray,
    accel: np.ndarray,
    max_iter: int = 12,
) -> np.ndarray:
    """Roots in ``tau`` of ``g = q'`` inside brackets ``[lo, hi]`` where it changes sign.

    Newton's method on ``g`` with the exact ``g' = q''`` from the kernels, kept inside
    the shrinking bracket (a step leaving it is replaced by bisection), vectorised over
    all brackets; elements not converged after ``max_iter`` steps are finished by
    :func:`scipy.optimize.elementwise.find_root`. ``d1`` and ``d2`` index the kernel
    outputs of ``q'`` and ``q''``; where ``accel`` is set, ``q''`` is the acceleration's
    ``-z'' - 2 zeta z'''`` and ``d2`` indexes ``z''``.
    """
    scale = TWO_PI / r
    i_zddd = _BUMP_INDEX["z_ddd"]

    def slope(a: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        vals = _bump_eval(t, r[a], zeta[a])
        dg = _select(vals, d2[a])
        dg = np.where(accel[a], -dg - 2.0 * zeta[a] * vals[i_zddd], dg) * scale[a]
        return _select(vals, d1[a]), dg

    # tau is in [0, 1]: quadratic convergence makes a step below 1e-9 final (the error
    # is then ~1e-18), and a bracket narrower than 1e-15 is as good as converged
    t, lo, hi, a = bracketed_newton(
        slope, lo, hi, glo, ghi, step_tol=1e-9, width_tol=1e-15, max_iter=max_iter
    )
    if a.size == 0:
        return t
    from scipy.optimize import elementwise

    def f(x: np.ndarray, rr: np.ndarray, zz: np.ndarray, which: np.ndarray) -> np.ndarray:
        return _select(_bump_eval(x, rr, zz), which)

    res = elementwise.find_root(
        f, (lo[a], hi[a]), args=(r[a], zeta[a], d1[a]), tolerances={"xatol": 1e-15}
    )
    t[a] = res.x
    return t


def _primary(r: np.ndarray, zeta: np.ndarray, quantities: Sequence[str]) -> dict:
    """Largest and smallest ``q`` during the bump with their ``tau``, for 1-D ``r``, ``zeta``.

    Returns ``{q: (max, max_tau, min, min_tau)}``. Candidates are the bump's ends,
    samples where ``q'`` is exactly zero, the roots of ``q'`` inside every grid interval
    where it changes sign, and the discrete local extrema of ``q`` with no sign change of
    ``q'`` beside them (refined by a bracketed minimisation); all roots of all quantities
    are refined together in one vectorised bracketing solve.
    """
    n = r.size
    value_idx = np.array([_BUMP_INDEX[QUANTITIES[q][0]] for q in quantities])
    deriv_idx = np.array([_BUMP_INDEX[QUANTITIES[q][1]] for q in quantities])
    cand: list[tuple[np.ndarray, ...]] = []  # (quantity, point, tau, value)
    brackets: list[tuple[np.ndarray, ...]] = []  # (quantity, point, lo, hi)
    lone: list[tuple[np.ndarray, ...]] = []  # (quantity, point, a, b, c, sign)
    sizes = _grid_size(r)
    regime = np.select([zeta == 0, zeta < 1, zeta == 1], [0, 1, 2], 3) + 4 * (r == 1)
    group = sizes * 8 + regime
    for g in np.unique(group):
        idx = np.flatnonzero(group == g)
        m = int(sizes[idx[0]])
        taus = np.linspace(0.0, 1.0, m + 1)
        grid = _bump_eval(taus[None, :], r[idx, None], zeta[idx, None])
        for qi in range(len(quantities)):
            val, der = grid[value_idx[qi]], grid[deriv_idx[qi]].copy()
            # starting from rest, a derivative that vanishes at tau = 0 does so only up
            # to rounding; that noise must not bracket a root next to the start
            start_noise = np.abs(der[:, 0]) <= 1e-12 * np.abs(der).max(axis=1)
            der[start_noise, 0] = 0.0
            ones = np.full(2 * idx.size, qi)
            ends = np.tile([0.0, 1.0], idx.size)
            cand.append((ones, np.repeat(idx, 2), ends, val[:, [0, -1]].ravel()))
            pz, jz = np.nonzero(der[:, 1:-1] == 0)
            cand.append((np.full(pz.size, qi), idx[pz], taus[jz + 1], val[pz, jz + 1]))
            sign_change = der[:, :-1] * der[:, 1:] < 0
            pb, jb = np.nonzero(sign_change)
            # discrete interior maxima and minima of q with no sign change of q' beside
            # them (two roots of q' inside one interval)
            quiet = ~sign_change[:, :-1] & ~sign_change[:, 1:] & (der[:, 1:-1] != 0)
            mid = val[:, 1:-1]
            for sign, local in (
                (1.0, (mid >= val[:, :-2]) & (mid >= val[:, 2:])),
                (-1.0, (mid <= val[:, :-2]) & (mid <= val[:, 2:])),
            ):
                pl, jl = np.nonzero(local & quiet)
                lone.append((np.full(pl.size, qi), idx[pl], taus[jl], taus[jl + 1],
                             taus[jl + 2], np.full(pl.size, sign)))
            brackets.append(
                (np.full(pb.size, qi), idx[pb], taus[jb], taus[jb + 1],
                 der[pb, jb], der[pb, jb + 1])
            )
    bq, bp, lo, hi, glo, ghi = (np.concatenate(c) for c in zip(*brackets, strict=True))
    if bq.size:
        second = np.array([_SECOND[q][0] for q in quantities])
        accel = np.array([_SECOND[q][1] for q in quantities])
        root = _bracketed_newton(
            lo, hi, glo, ghi, r[bp], zeta[bp], deriv_idx[bq], second[bq], accel[bq]
        )
        values = _select(_bump_eval(root, r[bp], zeta[bp]), value_idx[bq])
        cand.append((bq, bp, root, values))
    lq, lp, la, lb, lc, ls = (np.concatenate(c) for c in zip(*lone, strict=True))
    if lq.size:
        tl, vl = _refine_extremum(la, lb, lc, r[lp], zeta[lp], value_idx[lq], ls)
        cand.append((lq, lp, tl, vl))
    cq, cp, ct, cv = (np.concatenate(c) for c in zip(*cand, strict=True))
    result = {}
    for qi, q in enumerate(quantities):
        sel = cq == qi
        result[q] = _max_min(cp[sel], cv[sel], ct[sel], n)
    return result


def free_first_extremum(q0: np.ndarray, v0: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """``theta >= 0`` of the first stationary point of the free response (``inf`` if none).

    Underdamped: ``q' = exp(-zeta theta) (v0 cos(wd theta) - Q sin(wd theta))`` with
    ``Q = wd q0 + zeta (v0 + zeta q0) / wd``; undamped the same with ``zeta = 0``;
    critical: ``q' = exp(-theta) (v0 - (v0 + q0) theta)``; overdamped: two exponentials.
    """
    th = np.full(q0.shape, np.inf)
    osc = zeta < 1
    if osc.any():
        zo = zeta[osc]
        wd = np.sqrt(1.0 - zo**2)
        big_q = wd * q0[osc] + zo * (v0[osc] + zo * q0[osc]) / wd
        phi = np.arctan2(big_q, v0[osc])
        th[osc] = np.mod(0.5 * np.pi - phi, np.pi) / wd
    crit = zeta == 1
    if crit.any():
        b = v0[crit] + q0[crit]
        with np.errstate(divide="ignore", invalid="ignore"):
            t1 = np.where(b != 0, v0[crit] / b, np.inf)
        th[crit] = np.where(t1 >= 0, t1, np.inf)
    over = zeta > 1
    if over.any():
        zo = zeta[over]
        wh = np.sqrt(zo**2 - 1.0)
        p1, p2 = -zo + wh, -zo - wh
        k1 = (v0[over] - p2 * q0[over]) / (p1 - p2)
        k2 = (p1 * q0[over] - v0[over]) / (p1 - p2)
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = -(k2 * p2) / (k1 * p1)
            t1 = np.where(ratio > 0, np.log(ratio) / (p1 - p2), np.inf)
        th[over] = np.where(t1 >= 0, t1, np.inf)
    return th


def _residual(r: np.ndarray, zeta: np.ndarray, quantities: Sequence[str]) -> dict:
    """Largest and smallest ``q`` after the bump with their ``tau``, for 1-D ``r``, ``zeta``.

    Returns ``{q: (max, max_tau, min, min_tau)}``. The free response after the bump is
    known in closed form:

    * underdamped: its stationary points are half a damped period apart, with values
      alternating in sign and decaying, so the max and min are among the value at the
      bump's end and the first two stationary points;
    * undamped: it oscillates for ever with amplitude ``A``; the values are the supremum
      ``A`` and infimum ``-A``, with times ``nan`` (as :mod:`suspension_ctrl.engine.modal`);
    * critically and over-damped: at most one stationary point, and ``q -> 0``; the max and
      min are among the end value, that point, and the limit ``0``, which is reached only
      at ``tau = inf`` (taken only when it is strictly beyond every other candidate, so it
      is a max or min only when ``q`` keeps one sign after the bump; it never has the
      largest magnitude unless ``q`` vanishes after the bump).
    """
    end = _bump_eval(np.ones_like(r), r, zeta)
    z1, v1 = end[_BUMP_INDEX["z"]], end[_BUMP_INDEX["z_d"]]
    osc = (zeta > 0) & (zeta < 1)
    und = zeta == 0
    decay = zeta >= 1
    half = np.full(r.shape, np.inf)
    half[osc] = np.pi / np.sqrt(1.0 - zeta[osc] ** 2)
    to_tau = r / TWO_PI
    result = {}
    for q in quantities:
        alpha, beta = QUANTITIES[q][2](zeta)
        q0 = alpha * z1 + beta * v1
        dq0 = alpha * v1 + beta * (-z1 - 2.0 * zeta * v1)
        th1 = free_first_extremum(q0, dq0, zeta)
        th2 = th1 + half
        # candidate angles: 0, th1 (if finite), th2 (underdamped only)
        ths = np.stack([np.zeros_like(q0), th1, th2])
        vals = np.stack([q0, np.zeros_like(q0), np.zeros_like(q0)])
        finite = np.isfinite(ths[1:]) & ~und
        if finite.any():
            k, i = np.nonzero(finite)
            vals[1 + k, i] = free_eval(ths[1 + k, i], q0[i], dq0[i], zeta[i])[0]
        # non-candidates: never chosen
        vmax_c = np.where(np.concatenate([np.ones((1, q0.size), bool), finite]), vals, -np.inf)
        vmin_c = np.where(np.concatenate([np.ones((1, q0.size), bool), finite]), vals, np.inf)
        jmax = np.argmax(vmax_c, axis=0)
        jmin = np.argmin(vmin_c, axis=0)
        cols = np.arange(q0.size)
        vmax, tmax = vmax_c[jmax, cols], ths[jmax, cols]
        vmin, tmin = vmin_c[jmin, cols], ths[jmin, cols]
        tmax = 1.0 + tmax * to_tau
        tmin = 1.0 + tmin * to_tau
        # the limit 0 at infinity (critically and over-damped)
        up = decay & (vmax < 0.0)
        vmax = np.where(up, 0.0, vmax)
        tmax = np.where(up, np.inf, tmax)
        down = decay & (vmin > 0.0)
        vmin = np.where(down, 0.0, vmin)
        tmin = np.where(down, np.inf, tmin)
        # undamped: supremum and infimum of q0 cos(theta) + dq0 sin(theta)
        if und.any():
            amp = np.hypot(q0, dq0)
            vmax = np.where(und, amp, vmax)
            vmin = np.where(und, -amp, vmin)
            tmax = np.where(und, np.nan, tmax)
            tmin = np.where(und, np.nan, tmin)
        result[q] = (vmax, tmax, vmin, tmin)
    return result


# --------------------------------------------------------------------------------------
# Modal form: the fast path for 0 <= zeta < 1 away from resonance
# --------------------------------------------------------------------------------------
#: Each quantity during the bump as ``(base, order)``: the ``order``-th theta-derivative of
#: ``z`` (base 0) or of ``x = z + y`` (base 1).
_MODAL = {
    "acceleration": (1, 2),
    "displacement": (1, 0),
    "relative_displacement": (0, 0),
    "velocity": (1, 1),
    "relative_velocity": (0, 1),
}
_EPS = float(np.finfo(float).eps)
#: Largest ``|delta| * max(r, 1)`` (``delta`` the last Newton correction in theta) for
#: which the sixth-order Taylor expansion about the evaluated point gives the stationary
#: value to within ``1e-17`` of the quantity's modal amplitude (the remainder is at most
#: ``(|F| + |K|) 0.01**7 / 7!``).
_TAYLOR_REACH = 1e-2
#: Samples of the sub-grid of an interval where ``q'`` has the same sign at both ends
#: but ``q`` moves the other way (so ``q'`` has at least two roots inside).
_SUB_SAMPLES = 16
#: Largest number of grid values (points times samples) formed at once, and of roots
#: refined at once: arrays of this size are recycled by the allocator between calls
#: instead of being mapped afresh from the system.
_BLOCK = 1 << 14
_ROOTS = 1 << 13
_TABLES: dict[int, tuple[np.ndarray, np.ndarray]] = {}


def _unit_circle(m: int) -> tuple[np.ndarray, np.ndarray]:
    """``cos(2 pi k / m)`` and ``sin(2 pi k / m)`` for ``k = 0..m``, cached per ``m``.

    Parameters
    ----------
    m : int
        Grid intervals across the bump.

    Returns
    -------
    tuple of ndarray
        Cosines and sines [-] of the bump's phase ``phi = 2 pi tau`` at ``tau = k / m``
        (exact at ``k = 0`` and ``k = m``). Read-only by convention: shared by calls.
    """
    table = _TABLES.get(m)
    if table is None:
        phase = TWO_PI * np.arange(m + 1) / m
        c, s = np.cos(phase), np.sin(phase)
        c[[0, m]], s[[0, m]] = 1.0, 0.0
        table = _TABLES[m] = (c, s)
    return table


def _uses_modal(r: np.ndarray, zeta: np.ndarray) -> np.ndarray:
    """Points whose bump response is evaluated in modal form.

    Parameters
    ----------
    r, zeta : ndarray
        Frequency ratio [-] and damping ratio [-], 1-D.

    Returns
    -------
    ndarray of bool
        ``0 <= zeta < 1`` and ``(1 - r**2)**2 + (2 zeta r)**2 >= 1e-4``: below critical
        damping and away from resonance, where the forced and free parts do not cancel.
    """
    return (zeta < 1.0) & ~(((1.0 - r**2) ** 2 + (2.0 * zeta * r) ** 2) < _NEAR_RESONANCE)


def _exp_minus_one(zeta: np.ndarray, wd: np.ndarray,
                   theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Real and imaginary parts of ``e^(lam theta) - 1``, ``lam = -zeta + i wd``.

    Accurate for small ``theta`` too: ``cos x - 1 = -2 sin(x/2)**2`` and ``e^(-zeta
    theta) - 1`` by ``expm1``.

    Parameters
    ----------
    zeta, wd : ndarray
        Damping ratio [-] and damped natural frequency over ``wn`` [-].
    theta : ndarray
        Normalised time ``wn t`` [rad].

    Returns
    -------
    tuple of ndarray
        ``Re(e^(lam theta)) - 1`` and ``Im(e^(lam theta))`` [-].
    """
    half = 0.5 * wd * theta
    sh, ch = np.sin(half), np.cos(half)
    cm1 = -2.0 * sh * sh
    em1 = np.expm1(-zeta * theta)
    return em1 * (1.0 + cm1) + cm1, (1.0 + em1) * (2.0 * sh * ch)


class _Modal:
    """Modal coefficients of each quantity during the bump.

    With ``phi = 2 pi tau`` and ``theta = T tau`` (``T = 2 pi / r``), a quantity is

        q = c0 + Re(F e^(i phi)) + Re(K e^(lam theta)),   lam = -zeta + i wd,

    ``wd = sqrt(1 - zeta**2)``: ``F`` is the steady response to the bump, ``K`` the free
    part that starts the motion from rest, ``c0`` the constant ``1/2`` of the absolute
    displacement (0 otherwise). A theta-derivative multiplies ``F`` by ``i r`` and ``K``
    by ``lam`` (``|lam| = 1``), so the ``k``-th derivative is bounded by ``|F| r**k + |K|
    e^(-zeta theta)``. Per-quantity arrays (``c0``, ``fr``, ``fi``, ``kr``, ``ki`` for
    ``c0``, ``F`` and ``K``, ``famp = |F|``, ``kamp = |K|``) are flat over ``key =
    quantity * n + point``, and so are the point's ``r``, ``zeta``, ``wd`` and
    ``period = T``; ``point_*`` are per point. Units follow the quantities (see
    :func:`normalised_peaks`), with derivatives per unit ``theta``.

    Parameters
    ----------
    r : ndarray
        Frequency ratios ``w / wn`` [-], 1-D, away from resonance.
    zeta : ndarray
        Damping ratios [-], ``0 <= zeta < 1``, like ``r``.
    quantities : sequence of str
        Names from :data:`QUANTITIES`.
    """

    def __init__(self, r: np.ndarray, zeta: np.ndarray, quantities: Sequence[str]) -> None:
        n, nq = r.size, len(quantities)
        self.n = n
        wd = np.sqrt((1.0 - zeta) * (1.0 + zeta))
        period = TWO_PI / r
        d = (1.0 - r) * (1.0 + r)
        e = 2.0 * zeta * r
        den = d * d + e * e
        h = 0.5 * r * r / den
        pr, pi = -h * d, h * e  # z_p = Re((pr + i pi) e^(i phi))
        pxr = -(d + e * e) / (2.0 * den)  # pr - 1/2, without cancellation
        # free part of z: value -pr and theta-slope r pi at theta = 0
        kzr, kzi = -pr, -(r * pi - zeta * pr) / wd
        f = np.empty((2, nq, n))
        k = np.empty((2, nq, n))
        self.c0 = np.zeros(nq * n)
        for jq, name in enumerate(quantities):
            base, order = _MODAL[name]
            fr, fi = (pxr, pi) if base else (pr, pi)
            kr, ki = kzr, kzi
            for _ in range(order):
                fr, fi = -r * fi, r * fr
                kr, ki = -zeta * kr - wd * ki, wd * kr - zeta * ki
            f[0, jq], f[1, jq], k[0, jq], k[1, jq] = fr, fi, kr, ki
            if base == 1 and order == 0:
                self.c0[jq * n:(jq + 1) * n] = 0.5
        self.fr, self.fi = f[0].reshape(-1), f[1].reshape(-1)
        self.kr, self.ki = k[0].reshape(-1), k[1].reshape(-1)
        self.famp = np.hypot(self.fr, self.fi)
        self.kamp = np.hypot(self.kr, self.ki)
        self.r, self.zeta = np.tile(r, nq), np.tile(zeta, nq)
        self.wd, self.period = np.tile(wd, nq), np.tile(period, nq)
        rk, zk, wk = self.r, self.zeta, self.wd
        # theta-slope coefficients
        dfr, dfi = -rk * self.fi, rk * self.fr
        dkr, dki = -zk * self.kr - wk * self.ki, wk * self.kr - zk * self.ki
        # grid rows: value and slope = row . (1, cos phi, sin phi, Re E, Im E)
        zero = np.zeros(nq * n)
        cols = (self.c0, self.fr, -self.fi, self.kr, -self.ki, zero, dfr, -dfi, dkr, -dki)
        rows = np.empty((n, 2, nq, 5))
        for i, a in enumerate(cols):
            rows[:, i // 5, :, i % 5] = a.reshape(nq, n).T
        self.rows = rows.reshape(n, 2 * nq, 5)
        # exact start slopes (every quantity is 0 at tau = 0)
        self.start_slope = np.zeros((nq, n))
        for jq, name in enumerate(quantities):
            if name == "acceleration":
                self.start_slope[jq] = zeta * r * r
            elif name == "relative_velocity":
                self.start_slope[jq] = -0.5 * r * r
        # values and slopes at the bump's end (phi = 2 pi): q(1) = Re(K (E - 1)) and
        # q'(1) = q'(0) + Re(K lam (E - 1)) with E = e^(lam T), free of cancellation
        er, ei = _exp_minus_one(zeta, wd, period)
        ek, sk = np.tile(er, nq), np.tile(ei, nq)
        self.end = (self.kr * ek - self.ki * sk).reshape(nq, n)
        self.end_slope = (self.start_slope.reshape(-1) + dkr * ek - dki * sk).reshape(nq, n)
        self.z1 = kzr * er - kzi * ei
        self.v1 = -zeta * self.z1 - wd * (kzr * ei + kzi * er)
        self.point_zeta, self.point_wd, self.point_r = zeta, wd, r
        self.point_period = period
        # grid values and slopes at both ends, (point, 2 quantity)
        self.start = np.concatenate([np.zeros((n, nq)), self.start_slope.T], axis=1)
        self.stop = np.concatenate([self.end.T, self.end_slope.T], axis=1)

    def derivatives(self, tau: np.ndarray, key: np.ndarray, order: int) -> list[np.ndarray]:
        """Theta-derivatives ``0..order`` of the quantity and point ``key`` at ``tau``.

        One evaluation of the closed form (two phasors). The value is taken relative to
        its exact value 0 at ``tau = 0`` (``q = Re(F (e^(i phi) - 1)) + Re(K (E - 1))``,
        ``E = e^(lam theta)``), which keeps it accurate where the forced and free parts
        nearly cancel (short bumps); the derivatives follow from ``F' = i r F``, ``K' =
        lam K``, ``F'' = -r**2 F`` and ``K'' = -K - 2 zeta K'`` (the equation of motion).

        Parameters
        ----------
        tau : ndarray
            Times over the bump's duration [-], in ``[0, 1]``.
        key : ndarray of int
            ``quantity * n + point``, like ``tau``.
        order : int
            Highest derivative.

        Returns
        -------
        list of ndarray
            ``q, dq/dtheta, ..., d^order q / dtheta^order`` in the quantity's unit per
            ``rad**k``.
        """
        take = np.take
        r, zeta, wd = take(self.r, key), take(self.zeta, key), take(self.wd, key)
        fr, fi = take(self.fr, key), take(self.fi, key)
        kr, ki = take(self.kr, key), take(self.ki, key)
        theta = take(self.period, key) * tau
        sh, ch = np.sin(np.pi * tau), np.cos(np.pi * tau)
        cm1 = -2.0 * sh * sh  # cos(phi) - 1
        sn = 2.0 * sh * ch  # sin(phi)
        er, ei = _exp_minus_one(zeta, wd, theta)  # E - 1
        out = [fr * cm1 - fi * sn + kr * er - ki * ei]
        if order == 0:
            return out
        cs, ec = 1.0 + cm1, 1.0 + er
        f0, f1 = fr * cs - fi * sn, -r * (fr * sn + fi * cs)
        g0 = kr * ec - ki * ei
        g1 = -zeta * g0 - wd * (kr * ei + ki * ec)
        out.append(f1 + g1)
        r2 = r * r
        two_zeta = 2.0 * zeta
        for _ in range(order - 1):
            f0, f1 = f1, -r2 * f0
            g0, g1 = g1, -g0 - two_zeta * g1
            out.append(f1 + g1)
        return out

    def bound(self, key: np.ndarray, order: int, theta: np.ndarray) -> np.ndarray:
        """Bound on ``|d^order q / dtheta^order|`` during the bump from ``theta`` [rad] on.

        Parameters
        ----------
        key : ndarray of int
            ``quantity * n + point``.
        order : int
            Derivative.
        theta : ndarray
            Normalised time ``wn t`` [rad] where the bound starts, like ``key``.

        Returns
        -------
        ndarray
            ``|F| r**order + |K| e^(-zeta theta)``, in the quantity's unit per
            ``rad**order``.
        """
        return self.famp[key] * self.r[key] ** order + self.kamp[key] * np.exp(
            -self.zeta[key] * theta)


def _grid_items(md: _Modal, idx: np.ndarray, m: int, nq: int) -> tuple[tuple, tuple]:
    """Brackets of roots of ``q'`` on the uniform grid of ``m`` intervals, for points ``idx``.

    Values and theta-slopes of every quantity at ``tau = k / m`` are one matrix product
    per point, of its coefficient rows with ``(1, cos phi, sin phi, Re E, Im E)``; ``E =
    e^(lam theta)`` comes from the powers of ``e^(lam h)`` (error about ``k eps`` at
    sample ``k``, which only moves the brackets), the ends are exact.

    Parameters
    ----------
    md : _Modal
        Coefficients of all points.
    idx : ndarray of int
        Points sharing the grid.
    m : int
        Grid intervals across the bump.
    nq : int
        Number of quantities.

    Returns
    -------
    tuple
        ``(brackets, doubtful)``: ``brackets`` are ``(sign, key, k, qa, qb, da, db)``
        for every interval ``k`` where ``q'`` goes from ``sign`` to ``-sign`` or to zero
        (a local max of ``sign * q`` inside), with the values and slopes at its ends;
        ``doubtful`` are ``(key, k)`` of the intervals where ``q'`` has one sign at both
        ends but ``q`` moves against it (so ``q'`` has at least two roots inside).
    """
    ng = idx.size
    c, s = _unit_circle(m)
    h = md.point_period[idx] / m
    zeta, wd = md.point_zeta[idx], md.point_wd[idx]
    step = np.exp(-zeta * h) * (np.cos(wd * h) + 1j * np.sin(wd * h))
    powers = np.empty((ng, m + 1), complex)
    powers[:, 0] = 1.0
    powers[:, 1:] = step[:, None]
    powers = np.cumprod(powers, axis=1)
    basis = np.empty((ng, 5, m + 1))
    basis[:, 0] = 1.0
    basis[:, 1] = c
    basis[:, 2] = s
    basis[:, 3] = powers.real
    basis[:, 4] = powers.imag
    grid = np.matmul(md.rows[idx], basis)  # (ng, 2 nq, m + 1): values, then slopes
    grid[..., 0] = md.start[idx]
    grid[..., m] = md.stop[idx]
    values, slopes = grid[:, :nq], grid[:, nq:]
    sign = (slopes > 0.0).view(np.int8) - (slopes < 0.0).view(np.int8)
    sa, sb = sign[..., :-1], sign[..., 1:]
    rise = values[..., 1:] - values[..., :-1]
    moves = (rise > 0.0).view(np.int8) - (rise < 0.0).view(np.int8)
    stride = 2 * nq * (m + 1)
    flat = np.flatnonzero((sa != sb) & (sa != 0))
    row, rest = np.divmod(flat, nq * m)
    jq, k = np.divmod(rest, m)
    at = row * stride + jq * (m + 1) + k
    g = grid.reshape(-1)
    off = nq * (m + 1)
    n = md.n
    take = np.take
    da = take(g, at + off)
    brackets = (np.sign(da), jq * n + take(idx, row), k, take(g, at), take(g, at + 1), da,
                take(g, at + off + 1))
    flat = np.flatnonzero((sa + sb) * moves < 0)
    row, rest = np.divmod(flat, nq * m)
    jq, k = np.divmod(rest, m)
    return brackets, (jq * n + idx[row], k)


def _hermite_root(qa: np.ndarray, qb: np.ndarray, da: np.ndarray, db: np.ndarray,
                  h: np.ndarray) -> np.ndarray:
    """Where the cubic Hermite interpolant of ``(q, q')`` on an interval is stationary.

    Parameters
    ----------
    qa, qb : ndarray
        Values at the interval's ends.
    da, db : ndarray
        Slopes at its ends, per unit of ``h``; ``da`` and ``db`` differ in sign (or
        ``db`` is zero).
    h : ndarray
        Interval widths (``theta``, [rad]).

    Returns
    -------
    ndarray
        Fraction of the interval ``x`` in ``[0, 1]``.
    """
    cc = 6.0 * (qb - qa) / h - 3.0 * (da + db)
    # p'(x) = da (1 - x) + db x + cc x (1 - x) = -cc x^2 + (db - da + cc) x + da
    a2, a1 = -cc, db - da + cc
    disc = np.sqrt(np.maximum(a1 * a1 - 4.0 * a2 * da, 0.0))
    qq = -0.5 * (a1 + np.copysign(disc, a1))
    with np.errstate(divide="ignore", invalid="ignore"):
        x2 = da / qq
        x1 = qq / a2
        x = np.where((x2 >= 0.0) & (x2 <= 1.0), x2, x1)
        x = np.where(np.isfinite(x), x, da / (da - db))
    return np.clip(np.nan_to_num(x, nan=0.5), 0.0, 1.0)


def _newton_taylor(md: _Modal, key: np.ndarray, sign: np.ndarray, t: np.ndarray,
                   lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Local maxima of ``sign * q`` in ``[lo, hi]`` (times ``tau`` [-]), from ``t``.

    Each pass evaluates the closed form once (derivatives 0 to 6) and solves its
    sixth-order Taylor expansion about the current point for the stationary point
    (Halley's step, then a Newton step on the polynomial). An element is done when the
    correction ``delta`` (theta) has ``|delta| max(r, 1) <= 0.01``, where the
    expansion's remainder is below ``1e-17`` of the modal amplitude ``|F| + |K|``, when
    the Newton step is below ``1e-4`` of that bound on ``delta`` (what remains, about
    the step squared times ``|q'''/q''|``, moves the value by far less than rounding),
    when the curvature there has the sign of a maximum of ``sign * q``, and when the
    point is in ``[lo, hi]`` (widened by ``1e-6`` of its width, for grid rounding); its
    value is the expansion's value there.
    An element that leaves ``[lo, hi]`` widened by its width, or is not done after four
    passes, is not done. Elements are processed in blocks of ``_ROOTS``.

    Parameters
    ----------
    md : _Modal
        Coefficients.
    key : ndarray of int
        ``quantity * n + point`` of each element.
    sign : ndarray
        ``1`` for a local maximum of ``q``, ``-1`` for a local minimum.
    t, lo, hi : ndarray
        Starting times and brackets, ``tau`` [-].

    Returns
    -------
    tuple of ndarray
        ``(tau, value, done)``: the stationary times [-], the values there (the
        quantity's unit) and whether each element converged.
    """
    if t.size > _ROOTS:
        parts = [_newton_taylor(md, key[s_:s_ + _ROOTS], sign[s_:s_ + _ROOTS],
                                t[s_:s_ + _ROOTS], lo[s_:s_ + _ROOTS], hi[s_:s_ + _ROOTS])
                 for s_ in range(0, t.size, _ROOTS)]
        return tuple(np.concatenate(x) for x in zip(*parts, strict=True))
    tau = t.copy()
    value = np.zeros(t.size)
    done = np.zeros(t.size, bool)
    reach = _TAYLOR_REACH / np.maximum(md.r[key], 1.0)
    width = hi - lo
    near_lo, near_hi = lo - 1e-6 * width, hi + 1e-6 * width
    far_lo, far_hi = lo - width, hi + width
    active = np.arange(t.size)
    for _ in range(4):
        ka = key[active]
        d0, d1, d2, d3, d4, d5, d6 = md.derivatives(tau[active], ka, 6)
        c3, c4, c5, c6 = d3 / 2.0, d4 / 6.0, d5 / 24.0, d6 / 120.0
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            dl = -d1 / (d2 - d1 * c3 / d2)
            g = d1 + dl * (d2 + dl * (c3 + dl * (c4 + dl * (c5 + dl * c6))))
            dg = d2 + dl * (2.0 * c3 + dl * (3.0 * c4 + dl * (4.0 * c5 + dl * 5.0 * c6)))
            last = g / dg
            dl = dl - last
            val = d0 + dl * (d1 + dl * (d2 / 2.0 + dl * (c3 / 3.0 + dl * (
                c4 / 4.0 + dl * (c5 / 5.0 + dl * c6 / 6.0)))))
        new = tau[active] + dl / md.period[ka]
        ra = reach[active]
        ok = ((np.abs(dl) <= ra) & (np.abs(last) <= 1e-4 * ra) & (sign[active] * dg <= 0.0)
              & (new >= near_lo[active]) & (new <= near_hi[active]))
        going = np.isfinite(new) & (new >= far_lo[active]) & (new <= far_hi[active])
        tau[active] = np.where(going, new, tau[active])
        value[active] = val
        done[active] = ok
        active = active[~ok & going]
        if active.size == 0:
            break
    return tau, value, done


def _modal_primary(md: _Modal, quantities: Sequence[str]) -> tuple[np.ndarray, ...]:
    """Largest and smallest ``q`` during the bump with their ``tau``, in modal form.

    Candidates are the bump's ends and the stationary points inside grid intervals where
    ``q'`` changes sign (see :func:`_grid_items`), refined by :func:`_newton_taylor`
    (by :func:`_bracketed_stationary` where it does not converge). Where a quantity has
    several such intervals of one kind (local maxima, or minima), an interval is dropped
    when a bound shows its stationary value cannot reach the best sample: with ``|q''|
    <= M`` on the interval, a stationary point ``u`` from its left end (``|q'(a)| <= M
    u``, ``|q'(b)| <= M (h - u)``) has ``q <= min(q(a) + M u**2 / 2, q(b) + M (h -
    u)**2 / 2)``. An interval where ``q'`` keeps its sign but ``q`` moves against it is
    resampled exactly on a finer grid. Each point's result depends on that point only.

    Parameters
    ----------
    md : _Modal
        Coefficients of the points.
    quantities : sequence of str
        The quantities of ``md``, in its order.

    Returns
    -------
    tuple of ndarray
        ``(max, max_tau, min, min_tau)``, each ``(quantity, point)``: values in the
        quantity's unit, times ``tau`` [-] (the earliest among equal values).
    """
    n, nq = md.n, len(quantities)
    m_all = _grid_size(md.point_r)
    brackets, doubtful = [], []
    for m in np.unique(m_all):
        m = int(m)
        idx = np.flatnonzero(m_all == m)
        size = max(1, _BLOCK // (nq * (m + 1)))
        for start in range(0, idx.size, size):
            b, d = _grid_items(md, idx[start:start + size], m, nq)
            brackets.append(b + (np.full(b[0].size, 1.0 / m),))
            doubtful.append(d + (np.full(d[0].size, 1.0 / m),))
    sign, key, k, qa, qb, da, db, w = (np.concatenate(x) for x in zip(*brackets, strict=True))
    a = k * w
    extra = []  # exact samples: (key, tau, value)
    dkey, dk, dw = (np.concatenate(x) for x in zip(*doubtful, strict=True))
    if dkey.size:
        frac = np.linspace(0.0, 1.0, _SUB_SAMPLES + 1)
        ts = (dk * dw)[:, None] + dw[:, None] * frac[None, :]
        kk = np.repeat(dkey[:, None], frac.size, axis=1)
        qs, dqs = md.derivatives(ts, kk, 1)
        extra.append((kk.ravel(), ts.ravel(), qs.ravel()))
        sa, sb = np.sign(dqs[:, :-1]), np.sign(dqs[:, 1:])
        ri, ci = np.nonzero((sa != sb) & (sa != 0.0))
        sign = np.concatenate([sign, sa[ri, ci]])
        key = np.concatenate([key, dkey[ri]])
        a = np.concatenate([a, ts[ri, ci]])
        w = np.concatenate([w, dw[ri] / _SUB_SAMPLES])
        qa = np.concatenate([qa, qs[ri, ci]])
        qb = np.concatenate([qb, qs[ri, ci + 1]])
        da = np.concatenate([da, dqs[ri, ci]])
        db = np.concatenate([db, dqs[ri, ci + 1]])
    h = w * md.period[key]
    # prune where a quantity has several intervals of one kind
    kind = 2 * key + (sign > 0.0)
    several = np.bincount(kind, minlength=2 * nq * n)[kind] > 1
    if several.any():
        s_ = np.flatnonzero(several)
        sg, ks, kq = sign[s_], kind[s_], key[s_]
        sqa, sqb = sg * qa[s_], sg * qb[s_]
        hs = h[s_]
        end = md.end.reshape(-1)
        best = np.empty(2 * nq * n)
        best[1::2] = np.maximum(end, 0.0)
        best[0::2] = np.maximum(-end, 0.0)
        np.maximum.at(best, ks, np.maximum(sqa, sqb))
        # grid rounding: about (5 k + 16) eps |K| + 16 eps (c0 + |F|) at sample k
        kerr = (5.0 / w[s_] + 16.0) * _EPS * md.kamp[kq]
        err = 16.0 * _EPS * (md.c0[kq] + md.famp[kq]) + kerr
        derr = 16.0 * _EPS * md.famp[kq] * md.r[kq] + kerr
        curv = md.bound(kq, 2, a[s_] * md.period[kq])
        with np.errstate(divide="ignore", invalid="ignore"):
            ulo = np.maximum(np.abs(da[s_]) - derr, 0.0) / curv
            uhi = np.maximum(hs - np.maximum(np.abs(db[s_]) - derr, 0.0) / curv, ulo)
            u = np.clip(0.5 * hs + (sqb - sqa) / (curv * hs), ulo, uhi)
        u = np.where(np.isfinite(u), u, 0.5 * hs)
        top = np.minimum(sqa + 0.5 * curv * u * u, sqb + 0.5 * curv * (hs - u) ** 2)
        keep = np.ones(sign.size, bool)
        keep[s_] = top + 2.0 * err >= best[ks]
        sel = np.flatnonzero(keep)
        sign, key, a, w, qa, qb, da, db, h = (
            np.take(x, sel) for x in (sign, key, a, w, qa, qb, da, db, h))
    x = _hermite_root(qa, qb, da, db, h)
    tau, value, done = _newton_taylor(md, key, sign, a + x * w, a, a + w)
    # a stationary point outside the bump is not a candidate (the ends are)
    inside = done & (tau >= 0.0) & (tau <= 1.0)
    redo = np.flatnonzero(~done)
    if redo.size:
        tau[redo], value[redo] = _bracketed_stationary(md, key[redo], sign[redo], a[redo],
                                                       a[redo] + w[redo])
        inside[redo] = True
    sel = np.flatnonzero(inside)
    cand = [(key[sel], tau[sel], value[sel], sign[sel])]
    for ek, et, ev in extra:
        for sg in (1.0, -1.0):
            cand.append((ek, et, ev, np.full(ek.size, sg)))
    ck, ct, cv, cs = (np.concatenate(x) for x in zip(*cand, strict=True))
    out = []
    for sg in (1.0, -1.0):
        s_ = np.flatnonzero(cs == sg)
        kk, sv, st = ck[s_], sg * cv[s_], ct[s_]
        e = sg * md.end.reshape(-1)
        best = np.maximum(e, 0.0)
        when = np.where(e > 0.0, 1.0, 0.0)
        top = np.full(best.shape, -np.inf)
        np.maximum.at(top, kk, sv)
        win = top > best
        hit = win[kk] & (sv == top[kk])
        first = np.full(best.shape, np.inf)
        np.minimum.at(first, kk[hit], st[hit])
        best = np.where(win, top, best)
        when = np.where(win, first, when)
        out += [(sg * best).reshape(nq, n), when.reshape(nq, n)]
    return tuple(out)


def _bracketed_stationary(md: _Modal, key: np.ndarray, sign: np.ndarray, lo: np.ndarray,
                          hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Best value of ``sign * q`` on ``[lo, hi]`` from a bracketed Newton solve of ``q' = 0``.

    The ends are evaluated exactly; where ``q'`` changes sign between them its root is
    solved by bracketed Newton iterations (:func:`~suspension_ctrl.roots.bracketed_newton`),
    and the best of the ends and the root is kept: every candidate is a value of ``q``
    on ``[lo, hi]``.

    Parameters
    ----------
    md : _Modal
        Coefficients.
    key : ndarray of int
        ``quantity * n + point`` of each element.
    sign : ndarray
        ``1`` to keep the largest value, ``-1`` the smallest.
    lo, hi : ndarray
        Brackets, ``tau`` [-].

    Returns
    -------
    tuple of ndarray
        ``(tau, value)``: times [-] and values (the quantity's unit).
    """
    qlo, glo = md.derivatives(lo, key, 1)
    qhi, ghi = md.derivatives(hi, key, 1)
    up = sign * qhi > sign * qlo
    tau = np.where(up, hi, lo)
    value = np.where(up, qhi, qlo)
    f = np.flatnonzero((glo * ghi <= 0.0) & ~((glo == 0.0) & (ghi == 0.0)))
    if f.size:
        kf = key[f]
        period = md.period[kf]

        def slope(a: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            d = md.derivatives(t, kf[a], 2)
            return d[1], d[2] * period[a]  # q'' per unit tau

        t, _, _, _ = bracketed_newton(slope, lo[f], hi[f], glo[f], ghi[f], step_tol=1e-12,
                                      width_tol=1e-15, max_iter=60)
        q = md.derivatives(t, kf, 0)[0]
        better = sign[f] * q > sign[f] * value[f]
        tau[f] = np.where(better, t, tau[f])
        value[f] = np.where(better, q, value[f])
    return tau, value


def _modal_residual(md: _Modal, quantities: Sequence[str]) -> tuple[np.ndarray, ...]:
    """Largest and smallest ``q`` after the bump with their ``tau``, for ``zeta < 1``.

    After the bump ``q = R e^(-zeta theta) cos(wd theta - phi)`` (``theta`` from the
    bump's end); its stationary points are where ``wd theta - phi = chi + pi/2 + k pi``
    (``chi = atan2(wd, zeta)``), with values ``(-1)**(k+1) R wd e^(-zeta theta)``, so
    the candidates are the end value and the first two stationary points. Undamped, the
    supremum and infimum ``+-R`` (times nan), as :func:`_residual`.

    Parameters
    ----------
    md : _Modal
        Coefficients of the points (their state at the bump's end).
    quantities : sequence of str
        The quantities of ``md``, in its order.

    Returns
    -------
    tuple of ndarray
        ``(max, max_tau, min, min_tau)``, each ``(quantity, point)``: values in the
        quantity's unit, times ``tau`` [-].
    """
    zeta, wd = md.point_zeta, md.point_wd
    z1, v1 = md.z1, md.v1
    q0 = np.empty((len(quantities), zeta.size))
    dq0 = np.empty_like(q0)
    for i, q in enumerate(quantities):
        alpha, beta = QUANTITIES[q][2](zeta)
        q0[i] = alpha * z1 + beta * v1
        dq0[i] = alpha * v1 + beta * (-z1 - 2.0 * zeta * v1)
    bb = dq0 + zeta * q0
    u = (np.arctan2(bb, q0 * wd) + np.arctan2(wd, zeta) + 0.5 * np.pi) / np.pi
    fu = np.floor(u)  # -1, 0, 1 or 2; odd: the first stationary point is a maximum
    half = np.pi / wd
    th1 = (u - fu) * half
    v_1 = np.where(np.abs(fu) == 1.0, 1.0, -1.0) * np.hypot(q0 * wd, bb) * np.exp(-zeta * th1)
    v_2 = -v_1 * np.exp(-zeta * half)
    th2 = th1 + half
    # the two stationary values have opposite signs: the positive one may be the max
    first = v_1 > 0.0
    high, t_high = np.where(first, v_1, v_2), np.where(first, th1, th2)
    low, t_low = np.where(first, v_2, v_1), np.where(first, th2, th1)
    up, down = high > q0, low < q0
    to_tau = md.point_r / TWO_PI
    out = [np.where(up, high, q0), 1.0 + np.where(up, t_high, 0.0) * to_tau,
           np.where(down, low, q0), 1.0 + np.where(down, t_low, 0.0) * to_tau]
    und = zeta == 0.0
    if und.any():
        radius = np.hypot(q0, dq0)
        out[0] = np.where(und, radius, out[0])
        out[2] = np.where(und, -radius, out[2])
        out[1] = np.where(und, np.nan, out[1])
        out[3] = np.where(und, np.nan, out[3])
    return tuple(out)


def normalised_peaks(
    ratio: float | np.ndarray,
    zeta: float | np.ndarray,
    quantities: Sequence[str] = DEFAULT_QUANTITIES,
) -> dict[str, Extremes]:
    """Exact peaks of the normalised SDOF response to a versed-sine bump.

    Parameters
    ----------
    ratio : array_like
        Frequency ratio ``r = w / wn = tn / tp`` [-], > 0.
    zeta : array_like
        Damping ratio [-], >= 0; broadcast against ``ratio``.
    quantities : sequence of str
        Any of ``"acceleration"`` (``x''/(wn**2 hb)``), ``"displacement"`` (``x/hb``),
        ``"relative_displacement"`` (``z/hb``), ``"velocity"`` (``x'/(wn hb)``),
        ``"relative_velocity"`` (``z'/(wn hb)``).

    Returns
    -------
    dict of str to Extremes
        One :class:`~suspension_ctrl.engine.extremes.Extremes` per quantity: the largest
        and smallest value during the bump (``0 <= tau <= 1``) and after it
        (``tau >= 1``), with their times in ``tau = t / tp``; arrays shaped like
        ``ratio`` and ``zeta`` broadcast together (floats for scalar inputs). After the
        bump of an undamped SDOF (``zeta = 0``) the residual values are the supremum and
        infimum of the free oscillation and their times are ``nan``; critically and
        over-damped, a residual max (min) of ``0`` at ``tau = inf`` is the limit of a
        response that stays negative (positive) after the bump.

    Raises
    ------
    ParameterError
        For ``ratio <= 0``, ``zeta < 0``, non-finite values, mismatched shapes or an
        unknown quantity.
    """
    for q in quantities:
        if q not in QUANTITIES:
            raise ParameterError(
                f"`quantities`: unknown quantity {q!r}; choose from {', '.join(QUANTITIES)}"
            )
    r, z = _check_ratio_zeta(ratio, zeta)
    if not quantities:
        return {}
    shape = r.shape
    rf, zf = r.ravel().astype(float), z.ravel().astype(float)
    nq = len(quantities)
    fields = np.empty((8, nq, rf.size))
    modal = _uses_modal(rf, zf)
    if modal.all():
        md = _Modal(rf, zf, quantities)
        fields[:4] = _modal_primary(md, quantities)
        fields[4:] = _modal_residual(md, quantities)
    else:
        if modal.any():
            md = _Modal(rf[modal], zf[modal], quantities)
            fields[:4, :, modal] = _modal_primary(md, quantities)
            fields[4:, :, modal] = _modal_residual(md, quantities)
        rest = ~modal
        prim = _primary(rf[rest], zf[rest], quantities)
        resid = _residual(rf[rest], zf[rest], quantities)
        for i, q in enumerate(quantities):
            fields[:4, i, rest] = prim[q]
            fields[4:, i, rest] = resid[q]
    return {q: Extremes(*(_shaped(f, shape) for f in fields[:, i]))
            for i, q in enumerate(quantities)}


def _shaped(a: np.ndarray, shape: tuple[int, ...]) -> float | np.ndarray:
    return float(a[0]) if shape == () else a.reshape(shape)
