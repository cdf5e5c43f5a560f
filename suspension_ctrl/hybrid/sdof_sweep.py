"""Exact bi-state SDOF peaks for many points at once: the spectrum's fast path.

The same event-driven exact solution as :mod:`suspension_ctrl.hybrid.integrate`, for
the normalised SDOF with a damper whose law is ``f = c v`` in each state (linear,
jounce/rebound, switched at the bump), advanced for every point of a sweep in lockstep
with array operations. In a state of damping ratio ``zeta`` the solution from ``(z0,
v0)`` at ``theta0`` is

    z = zp(theta) + e^(-zeta tau) (a C(tau) + (b + zeta a) S(tau)),   tau = theta - theta0,

with ``C = cos(w tau)``, ``S = sin(w tau) / w``, ``w = sqrt(1 - zeta^2)`` (complex above
critical damping; ``S`` by its series where ``|w tau|`` is small, so critical damping
needs no special case), ``a, b`` the free part's initial values and ``zp = Re(P
e^(i r theta))`` the steady response to the bump. Each step covers a window of 24 grid
intervals (12 per period of the faster of the bump and the free motion) or ends at the
first switch (a zero of ``z'``, solved by Newton's method in its bracket) or at the
bump's end. Extremes come from the window's values and the roots of each output's
derivative; an interval whose cubic Taylor bound could hide a larger value is
subdivided. A point the fast path cannot certify (a tangency at a switch, an
unresolved interval, resonance of an undamped state with the bump) is handed to
:func:`~suspension_ctrl.hybrid.integrate.simulate`.
"""

from __future__ import annotations

import numpy as np

from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.roots import bracketed_newton, cubic_max

OUTPUTS = ("acceleration", "displacement", "relative_displacement", "relative_velocity")
_PER_PERIOD = 12
_WINDOW = 24
_SUB = 8
_DEPTH = 4
_NOISE = 1e-13


def _cs(zeta: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``e^(-zeta tau) C(tau)`` and ``e^(-zeta tau) S(tau)``, element-wise."""
    w = np.sqrt((1.0 - zeta * zeta).astype(complex))
    wt = w * tau
    ep = np.exp((-zeta + 1j * w) * tau)
    em = np.exp((-zeta - 1j * w) * tau)
    ec = (0.5 * (ep + em)).real
    small = np.abs(wt) < 0.5
    with np.errstate(divide="ignore", invalid="ignore"):
        big = ((ep - em) / (2j * w)).real
    x = wt * wt
    series = 1 - x / 6 * (1 - x / 20 * (1 - x / 42 * (1 - x / 72 * (1 - x / 110 * (
        1 - x / 156)))))
    es = np.where(small, (np.exp(-zeta * tau) * tau * series).real, big)
    return ec, es


class _Segments:
    """Closed-form solutions of the current state of each active point."""

    def __init__(self, r, zeta, during, theta0, z0, v0):
        self.r, self.zeta, self.during, self.theta0 = r, zeta, during, theta0
        den = 1.0 - r * r + 2j * zeta * r
        with np.errstate(divide="ignore", invalid="ignore"):
            self.p = np.where(during, -0.5 * r * r / den, 0.0)
        ph = np.exp(1j * r * theta0)
        zp0 = (self.p * ph).real
        vp0 = (1j * r * self.p * ph).real
        self.a = z0 - zp0
        self.b = v0 - vp0
        self.resonant = during & (np.abs(den) < 1e-7)

    def derivatives(self, i: np.ndarray, tau: np.ndarray, upto: int = 4) -> list[np.ndarray]:
        """``z, z', ..., z^(upto)`` and the bump input ``y, y', ...`` at ``tau`` of points ``i``."""
        zt, r = self.zeta[i], self.r[i]
        ec, es = _cs(zt, tau)
        a, b = self.a[i], self.b[i]
        z = ec * a + es * (b + zt * a)
        v = ec * b - es * (a + zt * b)
        th = self.theta0[i] + tau
        on = self.during[i]
        e = np.exp(1j * r * th)
        pe = self.p[i] * e
        z = z + pe.real
        v = v + (1j * r * pe).real
        cos, sin = np.where(on, e.real, 0.0), np.where(on, e.imag, 0.0)
        ys = [np.where(on, 0.5 * (1 - e.real), 0.0), 0.5 * r * sin, 0.5 * r * r * cos,
              -0.5 * r**3 * sin, -0.5 * r**4 * cos]
        zs = [z, v]
        for k in range(2, upto + 1):
            zs.append(-zs[k - 2] - 2.0 * zt * zs[k - 1] - ys[k])
        return zs, ys


class _Grids:
    """Event-search grids per point: the window's, replaced by finer ones where needed."""

    def __init__(self, base, rows=None, fine=None, s_fine=None):
        self.base = base
        self.extra = {} if not isinstance(base, _Grids) else dict(base.extra)
        if isinstance(base, _Grids):
            self.base = base.base
        if rows is not None:
            for m, row in enumerate(rows):
                self.extra[int(row)] = (fine[m], s_fine[m])

    def bracket(self, idx, k, s, sgn):
        lo, hi, glo, ghi = (np.empty(idx.size) for _ in range(4))
        for m, (p, kk) in enumerate(zip(idx, k, strict=True)):
            if int(p) in self.extra:
                grid, sp = self.extra[int(p)]
            else:
                grid, sp = self.base[p], s[p]
            lo[m], hi[m] = grid[kk], grid[kk + 1]
            glo[m], ghi[m] = sp[kk] * sgn[p], sp[kk + 1] * sgn[p]
        return lo, hi, glo, ghi


def _exits(seg, loc, tau, zs, sgn, on_edge, r):
    """First sign change of ``sgn z'`` (> 0 inside the region) on each row's grid.

    Returns the grids, ``s = sgn z'`` on them, whether and where (interval index) the
    sign changes, and whether an earlier interval could hide a crossing (where ``z''``
    changes sign and the curvature bound of ``z'`` does not keep it clear).
    """
    s = sgn[:, None] * zs[1]
    scale = np.abs(seg.a[loc]) + np.abs(seg.b[loc]) + np.abs(seg.p[loc]) * (1 + r)
    floor = (_NOISE * scale)[:, None]
    # samples still within rounding of the edge the run started on stay on it
    start = on_edge[:, None] & (np.cumsum(np.abs(s) > floor, axis=1) == 0)
    s = np.where(start, 1e-300, s)
    s[:, 0] = np.where(on_edge, np.abs(s[:, 0]) + 1e-300, s[:, 0])
    neg = s[:, 1:] <= 0
    hit = neg.any(axis=1)
    k = np.argmax(neg, axis=1)
    n_int = tau.shape[1] - 1
    ds = sgn[:, None] * zs[2]
    before = np.arange(n_int)[None, :] < np.where(hit, k, n_int)[:, None]
    low = np.minimum(s[:, :-1], s[:, 1:])
    flat = np.sign(ds[:, :-1]) * np.sign(ds[:, 1:]) <= 0
    hh = tau[:, 1:] - tau[:, :-1]
    m2 = _bounds(seg, loc)[3] + np.abs(seg.p[loc]) * r**3
    doubt = (before & flat & (low <= m2[:, None] * hh * hh / 8.0)).any(axis=1)
    return tau, s, hit, k, doubt


def _bounds(seg: _Segments, i: np.ndarray) -> list[np.ndarray]:
    """Bounds on ``|z_h^(k)|``, ``k = 0..5``, of the free part for all later times.

    Its energy ``(z_h^2 + z_h'^2)/2`` cannot grow, so ``|z_h|, |z_h'| <= R`` with ``R``
    from the segment's start, and ``z_h^(k) = -z_h^(k-2) - 2 zeta z_h^(k-1)``.
    """
    big = np.sqrt(seg.a[i] ** 2 + seg.b[i] ** 2)
    out = [big, big]
    for _ in range(2, 6):
        out.append(out[-2] + 2.0 * seg.zeta[i] * out[-1])
    return out


def _outputs(zs, ys, zt, order: int) -> np.ndarray:
    """Derivative ``order`` (0-2) of each output of :data:`OUTPUTS`: shape (4, ...).

    ``x'' = z'' + y''``, ``x = z + y``, ``z``, ``z'``; needs ``zs`` up to ``order + 2``.
    """
    k = order
    return np.stack([zs[k + 2] + ys[k + 2], zs[k] + ys[k], zs[k], zs[k + 1]])


def sweep(r: np.ndarray, zeta_table: np.ndarray, edges: bool) -> tuple[dict, np.ndarray]:
    """Exact peaks of ``P`` points.

    Parameters
    ----------
    r : ndarray, shape (P,)
        Frequency ratios.
    zeta_table : ndarray, shape (P, 2, 2)
        Damping ratio by point, phase (during, after) and region (jounce, rebound).
    edges : bool
        Whether the law switches at ``z' = 0`` (jounce/rebound).

    Returns
    -------
    dict, ndarray
        ``{"vmax", "vmin", "tmax", "tmin"}`` arrays of shape (2, 4, P) (phase, output,
        point; times in ``theta``), ``switches`` (P,: switches on the bump); and the
        mask of points to redo.
    """
    n = r.size
    vmax = np.full((2, 4, n), -np.inf)
    vmin = np.full((2, 4, n), np.inf)
    tmax = np.zeros((2, 4, n))
    tmin = np.zeros((2, 4, n))
    redo = np.zeros(n, bool)
    switches = np.zeros(n, int)
    end = TWO_PI / r
    theta = np.zeros(n)
    z = np.zeros(n)
    v = np.zeros(n)
    phase = np.zeros(n, int)
    region = np.zeros(n, int)  # 0 jounce (v < 0 first: the base pushes up), 1 rebound
    on_edge = np.full(n, edges)
    after_max = zeta_table[:, 1, :].max(axis=1)
    null = np.all(zeta_table == 0.0, axis=2)  # (point, phase)
    periodic_left = np.where(after_max == 0.0, TWO_PI, np.inf)  # undamped after the bump
    active = np.arange(n)
    stalled = np.zeros(n, int)  # consecutive rounds without progress
    rounds = 0
    while active.size:
        rounds += 1
        if rounds > 5000:
            redo[active] = True
            break
        i = active
        zt = zeta_table[i, phase[i], region[i]]
        during = phase[i] == 0
        seg = _Segments(r[i], zt, during, theta[i], z[i], v[i])
        bad = seg.resonant
        rate = np.maximum(np.where(during, r[i], 1.0), np.maximum(1.0, 2.0 * zt))
        h = TWO_PI / (_PER_PERIOD * rate)
        length = _WINDOW * h
        length = np.where(during, np.minimum(length, end[i] - theta[i]), length)
        frac = np.linspace(0.0, 1.0, _WINDOW + 1)
        tau = length[:, None] * frac[None, :]
        ii = np.broadcast_to(np.arange(i.size)[:, None], tau.shape)
        zs, ys = seg.derivatives(ii, tau, 3)
        # first switch: the state's sign of z' is lost
        t_end = length.copy()
        hit = np.zeros(i.size, bool)
        if edges:
            sgn = np.where(region[i] == 0, -1.0, 1.0)
            loc = np.arange(i.size)
            base, s, hit_l, k_l, doubt = _exits(seg, loc, tau, zs, sgn, on_edge[i], r[i])
            # a law that exerts no force at all has nothing to switch (one state)
            switching = ~null[i, phase[i]]
            hit_l &= switching
            doubt &= switching
            grid = _Grids(base)
            # a doubtful interval is searched again on finer grids
            for level in range(1, 4):
                again = np.flatnonzero(doubt & switching)
                if not again.size:
                    break
                fine = length[again, None] * np.linspace(0.0, 1.0, _WINDOW * _SUB**level
                                                         + 1)[None, :]
                zz_f, _ = seg.derivatives(np.broadcast_to(again[:, None], fine.shape), fine, 3)
                g2, s2, h2, k2, d2 = _exits(seg, again, fine, zz_f, sgn[again],
                                            on_edge[i][again], r[i][again])
                hit_l[again], k_l[again], doubt[again] = h2, k2, d2
                grid = _Grids(grid, again, g2, s2)
            bad |= doubt
            hit = hit_l
            if hit.any():
                hi_idx = np.flatnonzero(hit & ~bad)
                kk = k_l[hi_idx]
                lo_t, hi_t, glo, ghi = grid.bracket(hi_idx, kk, s, sgn)

                def slope(aa, t, hi_idx=hi_idx, seg=seg):
                    zz, _ = seg.derivatives(hi_idx[aa], t, 2)
                    return zz[1], zz[2]

                root, _, _, _ = bracketed_newton(slope, lo_t, hi_t, glo, ghi,
                                                 step_tol=2e-16, width_tol=4e-16,
                                                 max_iter=80)
                t_end[hi_idx] = root
        # extremes over [0, t_end]: the grid's samples before t_end, t_end itself, and
        # the roots of each output's derivative
        inside = tau < t_end[:, None]
        zt_b = zt[:, None]
        q0 = _outputs(zs, ys, zt_b, 0)
        q1 = _outputs(zs, ys, zt_b, 1)
        zse, yse = seg.derivatives(np.arange(i.size), t_end, 4)
        e0 = _outputs(zse, yse, zt, 0)
        e1 = _outputs(zse, yse, zt, 1)
        qv = np.concatenate([np.where(inside[None], q0, np.nan), e0[:, :, None]], axis=2)
        qd = np.concatenate([np.where(inside[None], q1, np.nan), e1[:, :, None]], axis=2)
        tt = np.concatenate([tau, t_end[:, None]], axis=1)
        # compact: the samples inside followed by t_end (NaN pad after)
        order = np.argsort(~np.concatenate([inside, np.ones((i.size, 1), bool)], axis=1),
                           axis=1, kind="stable")
        qv = np.take_along_axis(qv, order[None], axis=2)
        qd = np.take_along_axis(qd, order[None], axis=2)
        tt = np.take_along_axis(tt, order, axis=1)
        valid = np.isfinite(qv[0])
        ph = phase[i]
        _update(vmax, vmin, tmax, tmin, ph, i, qv, tt, theta[i], valid)
        bad |= _interior(seg, vmax, vmin, tmax, tmin, ph, i, qv, qd, tt, theta[i], valid, zt)
        # a point that does not advance (a switch found at its own start) is handed over
        still = t_end <= 1e-12 * np.maximum(1.0, np.abs(theta[i]))
        stalled[i] = np.where(still, stalled[i] + 1, 0)
        bad |= stalled[i] >= 3
        # advance
        z[i], v[i] = zse[0], zse[1]
        theta[i] = theta[i] + t_end
        on_edge[i] = False
        if edges:
            sw = np.flatnonzero(hit & ~bad)
            if sw.size:
                g = i[sw]
                # the trajectory crosses: z'' must not vanish there (else a tangency)
                zz2 = zse[2][sw]
                tangent = np.abs(zz2) <= 1e-9 * (np.abs(zse[0][sw]) + np.abs(zse[2][sw])
                                                 + 1e-300)
                bad[sw[tangent]] = True
                g = g[~tangent]
                region[g] = np.where(zz2[~tangent] > 0, 1, 0)
                v[g] = 0.0
                on_edge[g] = True
                switches[g] += phase[g] == 0
        to_after = np.flatnonzero((phase[i] == 0) & ~hit & (theta[i] >= end[i] * (1 - 1e-15)))
        if to_after.size:
            g = i[to_after]
            theta[g] = end[g]
            phase[g] = 1
        done = np.zeros(i.size, bool)
        aft = np.flatnonzero((phase[i] == 1) & ~np.isin(np.arange(i.size), to_after))
        if aft.size:
            g = i[aft]
            energy = 0.5 * (z[g] ** 2 + v[g] ** 2)
            root2e = np.sqrt(2.0 * energy)
            bound = root2e[None, :] * np.array([1.0, 1.0, 1.0, 1.0])[:, None]
            bound[0] *= np.sqrt(1.0 + 4.0 * after_max[g] ** 2)
            peak = np.maximum(np.maximum(vmax[:, :, g], -vmin[:, :, g]).max(axis=0), 0.0)
            resid = np.maximum(vmax[1][:, g], -vmin[1][:, g])
            settled = np.all(bound <= np.maximum(resid, 1e-9 * peak), axis=0)
            periodic_left[g] -= t_end[aft]
            settled |= periodic_left[g] <= 0
            done[aft] = settled
        done |= bad
        redo[i[bad]] = True
        active = i[~done]
    return {"vmax": vmax, "vmin": vmin, "tmax": tmax, "tmin": tmin, "switches": switches}, redo


def _update(vmax, vmin, tmax, tmin, ph, i, qv, tt, t0, valid) -> None:
    big = np.where(valid[None], qv, -np.inf)
    small = np.where(valid[None], qv, np.inf)
    jmax = np.argmax(big, axis=2)
    jmin = np.argmin(small, axis=2)
    hi = np.take_along_axis(big, jmax[..., None], axis=2)[..., 0]
    lo = np.take_along_axis(small, jmin[..., None], axis=2)[..., 0]
    thi = t0[None, :] + np.take_along_axis(tt, jmax.T, axis=1).T
    tlo = t0[None, :] + np.take_along_axis(tt, jmin.T, axis=1).T
    for p in (0, 1):
        sel = ph == p
        if not sel.any():
            continue
        cols = i[sel]
        cur = vmax[p][:, cols]
        upd = hi[:, sel] > cur
        vmax[p][:, cols] = np.where(upd, hi[:, sel], cur)
        tmax[p][:, cols] = np.where(upd, thi[:, sel], tmax[p][:, cols])
        cur = vmin[p][:, cols]
        upd = lo[:, sel] < cur
        vmin[p][:, cols] = np.where(upd, lo[:, sel], cur)
        tmin[p][:, cols] = np.where(upd, tlo[:, sel], tmin[p][:, cols])


def _interior(seg, vmax, vmin, tmax, tmin, ph, i, qv, qd, tt, t0, valid, zt,
              rows: np.ndarray | None = None, depth: int = 0) -> np.ndarray:
    """Extremes between the samples ``tt`` of each row; returns the segment points
    that could not be certified.

    Row ``m`` of ``qv``/``qd``/``tt`` belongs to segment point ``rows[m]`` (default: row
    ``m`` is point ``m``). Roots of ``q'`` are solved by Newton's method; an interval
    without one whose cubic Taylor bound could still exceed the best value is split
    into ``_SUB`` and searched again, to depth ``_DEPTH``.
    """
    if rows is None:
        rows = np.arange(qv.shape[1])
    bad = np.zeros(seg.r.size, bool)
    ok = valid[:, :-1] & valid[:, 1:]
    sgn_prod = np.sign(qd[:, :, :-1]) * np.sign(qd[:, :, 1:])
    o, m, k = np.nonzero(ok[None] & (sgn_prod < 0))
    if o.size:
        pnt = rows[m]

        def slope(aa, t):
            zz, yy = seg.derivatives(pnt[aa], t, 4)
            sel = o[aa]
            q1 = _outputs(zz, yy, zt[pnt[aa]], 1)[sel, np.arange(sel.size)]
            q2 = _outputs(zz, yy, zt[pnt[aa]], 2)[sel, np.arange(sel.size)]
            return q1, q2

        root, _, _, left = bracketed_newton(slope, tt[m, k], tt[m, k + 1],
                                            qd[o, m, k], qd[o, m, k + 1],
                                            step_tol=1e-15, width_tol=4e-16, max_iter=60)
        # an unconverged element has a bracket halved 60 times: its value (at an
        # extremum, flat to second order) is exact to rounding
        del left
        zz, yy = seg.derivatives(pnt, root, 2)
        val = _outputs(zz, yy, zt[pnt], 0)[o, np.arange(o.size)]
        for sgn, target, t_target in ((1.0, vmax, tmax), (-1.0, vmin, tmin)):
            for idx in np.argsort(sgn * val):
                p_, out, g = ph[pnt[idx]], o[idx], i[pnt[idx]]
                if sgn * val[idx] > sgn * target[p_, out, g]:
                    target[p_, out, g] = val[idx]
                    t_target[p_, out, g] = t0[pnt[idx]] + root[idx]
    # intervals without a root of q' that could still hide a larger value
    o, m, k = np.nonzero(ok[None] & (sgn_prod > 0))
    if not o.size:
        return bad
    pnt = rows[m]
    a, b = tt[m, k], tt[m, k + 1]
    w = b - a
    zz_a, yy_a = seg.derivatives(pnt, a, 4)
    zz_b, yy_b = seg.derivatives(pnt, b, 4)
    col = np.arange(o.size)
    q2a = _outputs(zz_a, yy_a, zt[pnt], 2)[o, col]
    q2b = _outputs(zz_b, yy_b, zt[pnt], 2)[o, col]
    m3 = _third(seg, pnt)[o, col]
    qa, qb = qv[o, m, k], qv[o, m, k + 1]
    da, db = qd[o, m, k], qd[o, m, k + 1]
    noise = _NOISE * (np.abs(qa) + np.abs(qb) + np.abs(seg.a[pnt]) + np.abs(seg.b[pnt])
                      + np.abs(seg.p[pnt]) + 1e-300)
    g = i[pnt]
    best_hi = np.maximum(vmax[0, o, g], vmax[1, o, g])
    best_lo = np.minimum(vmin[0, o, g], vmin[1, o, g])

    top = np.minimum(cubic_max(qa, da, q2a, m3, w), cubic_max(qb, -db, q2b, m3, w))
    bot = -np.minimum(cubic_max(-qa, -da, -q2a, m3, w), cubic_max(-qb, db, -q2b, m3, w))
    doubt = np.flatnonzero((top > best_hi + noise) | (bot < best_lo - noise))
    if not doubt.size:
        return bad
    if depth >= _DEPTH:
        bad[np.unique(pnt[doubt])] = True
        return bad
    # split each doubtful interval (all four outputs are evaluated on the sub-grid)
    pd = pnt[doubt]
    sub = a[doubt, None] + w[doubt, None] * np.linspace(0.0, 1.0, _SUB + 1)[None, :]
    rr = np.broadcast_to(pd[:, None], sub.shape)
    zz, yy = seg.derivatives(rr, sub, 3)
    q0s = _outputs(zz, yy, zt[pd][:, None], 0)
    q1s = _outputs(zz, yy, zt[pd][:, None], 1)
    bad |= _interior(seg, vmax, vmin, tmax, tmin, ph, i, q0s, q1s, sub, t0,
                     np.ones(sub.shape, bool), zt, rows=pd, depth=depth + 1)
    return bad


def _third(seg: _Segments, i: np.ndarray) -> np.ndarray:
    """Bounds on the third derivative of each output over the rest of the segment.

    The displacement ``x = z + y`` and the acceleration ``x''`` share the steady part
    ``Re((P - 1/2) e^(i r theta))`` (the bump's cosine and the steady relative motion
    nearly cancel for a short bump), so their bounds use ``|P - 1/2|``.
    """
    bz = _bounds(seg, i)
    r = seg.r[i]
    on = seg.during[i]
    pr = np.abs(seg.p[i])
    px = np.where(on, np.abs(seg.p[i] - 0.5), 0.0)
    return np.stack([bz[5] + px * r**5, bz[3] + px * r**3, bz[3] + pr * r**3,
                     bz[4] + pr * r**4])
