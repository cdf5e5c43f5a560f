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
precision by :func:`scipy.optimize.elementwise.find_root`); after the bump (the
*residual* phase) the free response is a damped sinusoid (or a sum of two exponentials)
whose stationary points are known in closed form.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.linalg import expm
from scipy.optimize import elementwise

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


#: Supported ranges: below ``RATIO_MIN`` the bracketing grid (12 samples per natural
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
    """Grid intervals across the bump: at least 12 per period of either oscillation.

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
    shape = r.shape
    rf, zf = r.ravel().astype(float), z.ravel().astype(float)
    prim = _primary(rf, zf, quantities)
    resid = _residual(rf, zf, quantities)
    out = {}
    for q in quantities:
        fields = (*prim[q], *resid[q])
        out[q] = Extremes(*(_shaped(f, shape) for f in fields))
    return out


def _shaped(a: np.ndarray, shape: tuple[int, ...]) -> float | np.ndarray:
    return float(a[0]) if shape == () else a.reshape(shape)
