"""Exact bi-state SDOF peaks for many points at once: the spectrum's fast path.

The same exact solution as :mod:`suspension_ctrl.hybrid.integrate`, for the normalised
SDOF ``z'' + 2 c z' + z = -y''`` with a damper whose ratio ``c`` is constant in each
state (linear; jounce ``z' < 0`` / rebound ``z' > 0``; one ratio on the bump and
another after it), over the versed sine ``y = (1 - cos(r theta)) / 2``, ``0 <= theta
<= T = 2 pi / r``. In a state of ratio ``zeta`` the solution from ``(z0, v0)`` at
``theta0`` is

    z = Re(P e^(i r theta)) + a ec(tau) + (b + zeta a) es(tau),   tau = theta - theta0,

with ``ec = e^(-zeta tau) cos(w tau)``, ``es = e^(-zeta tau) sin(w tau) / w``, ``w =
sqrt(1 - zeta^2)`` (``cosh``/``sinh`` above critical damping, ``1``/``tau`` at it),
``P = -r^2 / (2 (1 - r^2 + 2 i zeta r))`` the steady response to the bump and ``a, b``
the free part's initial values. Within ``1e-3`` of resonance (``|1 - r^2 + 2 i zeta r|``)
the steady part and the free part cancel, and the response is instead the free motion
from ``(z0, v0)`` plus the response from rest in a form without cancellation (exact at
resonance too, see :func:`_resonant`). The sweep has three stages, each vectorised over
every point:

1. Switches on the bump (jounce/rebound only), in lockstep rounds: each round samples
   ``z'`` over a window and ends at its first zero (Newton's method in the bracket),
   at the window's end, or at the first interval whose third- and fourth-derivative
   bounds cannot exclude a hidden zero (the next window is then finer).
2. Extremes on the bump: every segment of every point is sampled at once; an interval
   whose cubic Taylor bound (third-derivative bound from the free part's energy or
   modes) cannot exceed the largest sample is discarded, a root of the output's
   derivative is refined by Newton's method and the interval checked again on both
   sides of it, any other interval that could hide a larger value is subdivided.
3. After the bump the motion is free and the extremes have closed forms: the zeros of
   ``q'`` for an output ``q = alpha ec + beta es`` solve ``tan(w tau) / w = t0`` (or
   ``tanh``), the magnitudes of successive extremes fall by ``e^(-zeta pi / w)``, and
   each jounce/rebound half cycle from rest is a scaled copy of the one two half cycles
   earlier. So the residual peaks are final after the first free segment (and, with
   switches, the first two half cycles), exactly.

Every point is computed from its own values only (no tolerance, iteration count or
branch depends on the other points of the call), so a grid split into chunks gives the
same bits. A point the fast path cannot certify (a tangency at a switch, an interval still
unresolved after the deepest subdivision) is reported for
:func:`~suspension_ctrl.hybrid.integrate.simulate`.
"""

from __future__ import annotations

import numpy as np

from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.roots import bracketed_newton, cubic_max

#: Annotations of the private helpers.
_Arr = np.ndarray

OUTPUTS = ("acceleration", "displacement", "relative_displacement", "relative_velocity")
#: Stage 1: samples per period of the faster of the bump and the free motion, and per
#: window; refinements of a window (by ``_SUB`` each) before a point is handed over.
_SW_PER_PERIOD = 12
_SW_WINDOW = 24
_SW_LEVELS = 6
_MAX_ROUNDS = 50_000
#: Stage 2: samples per period; subdivision factor and depth.
_PER_PERIOD = 16
_SUB = 8
_DEPTH = 6
_NEWTON_ITER = 60
#: Newton's method stops after a step below this (relative to ``max(|t|, 1)``): the
#: error left is of the order of its square.
_STEP = 1e-10
#: Differences below this fraction of a value's terms are rounding.
_NOISE = 1e-13

#: States with ``|1 - r^2 + 2 i zeta r|`` below this use the resonant form.
_NEAR = 1e-3

# rows of the state constants (:class:`_States`)
_ZETA, _W, _R, _PR, _PI, _PMR, _RH2, _RH3, _AMP, _AMPM, _KAMP, _DAMP, _SPECIAL, _NEARS = range(14)


class _States:
    """Constants of the bump's states, column ``2 * point + region``.

    Parameters
    ----------
    r : ndarray, shape (P,)
        Frequency ratios [-].
    zeta : ndarray, shape (P, 2)
        Damping ratio on the bump by point and region (jounce, rebound) [-].
    """

    def __init__(self, r: np.ndarray, zeta: np.ndarray) -> None:
        rr = np.repeat(r, 2)
        zt = zeta.ravel()
        s = (1.0 - zt) * (1.0 + zt)
        w = np.sqrt(np.abs(s))
        den = 1.0 - rr * rr + 2j * zt * rr
        near = np.abs(den) < _NEAR
        with np.errstate(divide="ignore", invalid="ignore"):
            p = np.where(near, 0.0, -0.5 * rr * rr / den)
            pm = np.where(near, 0.0, -0.5 * (1.0 + 2j * zt * rr) / den)
            # the resonant form's |K| = r^2 / (2 |i r - conj(lambda)|) and 1 / w
            kamp = np.where(near, 0.5 * rr * rr / np.abs(zt + 1j * (rr + w)), 0.0)
            damp = np.where(near, 1.0 / w, 0.0)
        self.any_near = bool(near.any())
        self.special = s <= 0
        self.any_special = bool(self.special.any())
        self.c = np.stack([zt, w, rr, p.real, p.imag, pm.real, 0.5 * rr * rr, 0.5 * rr**3,
                           np.abs(p), np.where(near, 0.5, np.abs(pm)), kamp, damp,
                           self.special.astype(float), near.astype(float)])


def _basis(zt: _Arr, w: _Arr, special: _Arr | None, tau: _Arr) -> tuple[_Arr, _Arr]:
    """``ec(tau)`` and ``es(tau)`` of the free motion (see the module docstring).

    ``special`` marks critical and overdamped elements (None: there are none).
    """
    e = np.exp(-zt * tau)
    x = w * tau
    ec = e * np.cos(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        es = e * np.sin(x) / w
    if special is not None:
        m = np.broadcast_to(special, tau.shape)
        if m.any():
            shape = tau.shape
            zs, ws, ts = (np.broadcast_to(v, shape)[m] for v in (zt, w, tau))
            ec[m], es[m] = _basis_special(zs, ws, ts)
    return ec, es


def _basis_special(zt: _Arr, w: _Arr, tau: _Arr) -> tuple[_Arr, _Arr]:
    """``ec``, ``es`` at or above critical damping (``w = sqrt(zeta^2 - 1)``)."""
    x = w * tau
    e = np.exp(-zt * tau)
    mu2 = zt + w
    e1 = np.exp(-tau / mu2)  # the slow mode, -zeta + w = -1 / (zeta + w)
    e2 = np.exp(-mu2 * tau)
    small = x < 0.5
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        ec = np.where(small, e * np.cosh(np.minimum(x, 0.5)), 0.5 * (e1 + e2))
        es = np.where(small, e * np.sinh(np.minimum(x, 0.5)) / w, 0.5 * (e1 - e2) / w)
    es = np.where(w == 0, e * tau, es)
    return ec, es


def _free_bounds(zt: _Arr, w: _Arr, special: _Arr | None, h0: _Arr, h1: _Arr,
                 upto: int) -> list[_Arr]:
    """Bounds on ``|h^(k)|``, ``k = 0..upto``, of a free motion from now on.

    ``(h0, h1)`` are its value and slope now. The energy ``(h^2 + h'^2) / 2`` cannot
    grow, so ``|h|, |h'| <= R`` and ``h^(k) = -h^(k-2) - 2 zeta h^(k-1)``; below critical
    damping ``h = Re(c e^(lambda tau))`` with ``|lambda| = 1`` also bounds every
    derivative by ``|c| = sqrt(h0^2 + ((h1 + zeta h0) / w)^2)``; above it, each of the
    two real modes is bounded by its own amplitude and rate.
    """
    big = np.sqrt(h0 * h0 + h1 * h1)
    out = [big, big]
    for _ in range(2, upto + 1):
        out.append(out[-2] + 2.0 * zt * out[-1])
    with np.errstate(divide="ignore", invalid="ignore"):
        env = np.sqrt(h0 * h0 + ((h1 + zt * h0) / w) ** 2)
    if special is not None:
        m = np.broadcast_to(special, h0.shape)
        if m.any():
            env = np.where(m, np.inf, env)
            zs, ws, a, b = (np.broadcast_to(v, h0.shape)[m] for v in (zt, w, h0, h1))
            mu2 = zs + ws
            mu1 = 1.0 / mu2
            with np.errstate(divide="ignore", invalid="ignore"):
                c2 = np.abs((b + mu1 * a) / (2.0 * ws))
                c1 = np.abs((mu2 * a + b) / (2.0 * ws))
            for k in range(upto + 1):
                modal = np.where(ws > 0, c1 * mu1**k + c2 * mu2**k, np.inf)
                o = out[k].copy()
                o[m] = np.minimum(o[m], modal)
                out[k] = o
    env = np.where(np.isfinite(env), env, np.inf)
    return [np.minimum(o, env) for o in out]


def _motion(g: _Arr, theta0: _Arr, a: _Arr, b: _Arr, tau: _Arr, special: bool, near: bool,
            full: bool = True) -> tuple[_Arr | None, ...]:
    """The motion of a bump state ``g`` (rows of :class:`_States`) at ``tau``.

    Returns ``z, z', A = x'', X = x, X' (= z + y, z' + y'), y'', y''', h0, h1`` (the
    last two the free part and its slope; ``X, X', y'''`` None unless ``full``).
    ``special`` and ``near`` say whether any state is critically or overdamped, or
    uses the resonant form.
    """
    zt, w, r = g[_ZETA], g[_W], g[_R]
    ec, es = _basis(zt, w, g[_SPECIAL] > 0 if special else None, tau)
    h0 = a * ec + (b + zt * a) * es
    h1 = b * ec - (a + zt * b) * es
    th = theta0 + tau
    c = np.cos(r * th)
    s = np.sin(r * th)
    pr, pi, pmr = g[_PR], g[_PI], g[_PMR]
    z = h0 + (pr * c - pi * s)
    zd = h1 - r * (pr * s + pi * c)
    x = xd = yddd = None
    if full:
        x = h0 + (pmr * c - pi * s) + 0.5
        xd = h1 - r * (pmr * s + pi * c)
    if near:
        m = np.broadcast_to(g[_NEARS] > 0, tau.shape)
        if m.any():
            zf, zfd = _resonant(*(np.broadcast_to(v, tau.shape)[m]
                                  for v in (zt, w, r, theta0, tau)))
            z[m] = h0[m] + zf
            zd[m] = h1[m] + zfd
            if full:
                x[m] = z[m] + 0.5 * (1.0 - c[m])
                xd[m] = zd[m] + np.broadcast_to(0.5 * r * s, tau.shape)[m]
    ydd = g[_RH2] * c
    if full:
        yddd = -g[_RH3] * s
    acc = -z - 2.0 * zt * zd
    return z, zd, acc, x, xd, ydd, yddd, h0, h1


def _resonant(zt: _Arr, w: _Arr, r: _Arr, theta0: _Arr, tau: _Arr) -> tuple[_Arr, _Arr]:
    """Response to the bump from rest at ``theta0`` of a state near resonance, and its
    slope, at ``tau``.

    With ``lambda = -zeta + i w`` and ``mu = i r - lambda`` (small), the response is
    ``Re(K (D - E))``, ``K = -r^2 e^(i r theta0) / (2 (i r - conj(lambda)))``, ``D =
    (e^(i r tau) - e^(lambda tau)) / mu = tau e^(lambda tau) expm1(mu tau) / (mu tau)``
    and ``E = (e^(lambda tau) - e^(conj(lambda) tau)) / (2 i w)``: no cancellation, and
    at resonance (``mu = 0``) the secular ``tau e^(i tau)``.
    """
    lp = -zt + 1j * w
    lm = -zt - 1j * w
    k = -r * r * np.exp(1j * r * theta0) / (2.0 * (zt + 1j * (r + w)))
    ep = np.exp(lp * tau)
    em = np.exp(lm * tau)
    x = (zt + 1j * (r - w)) * tau
    with np.errstate(divide="ignore", invalid="ignore"):
        phi = np.where(x == 0, 1.0, np.expm1(x) / x)
    d = tau * ep * phi
    inv = 1.0 / (2j * w)
    f = k * (d - (ep - em) * inv)
    fd = k * (1j * r * d + ep - (lp * ep - lm * em) * inv)
    return f.real, fd.real


def _forced_start(g: _Arr, theta0: _Arr) -> tuple[_Arr, _Arr]:
    """Value and slope of the steady part ``Re(P e^(i r theta))`` at ``theta0`` (zero
    for a state in the resonant form, whose free part starts from the state itself)."""
    r = g[_R]
    c = np.cos(r * theta0)
    s = np.sin(r * theta0)
    pr, pi = g[_PR], g[_PI]
    return pr * c - pi * s, -r * (pr * s + pi * c)


def _forced_bounds(g: _Arr, theta_max: _Arr, k: int) -> tuple[_Arr, _Arr]:
    """Bounds on ``|d^k/dtheta^k|`` of the forced part and of it plus ``y``, up to
    ``theta_max``.

    The steady part gives ``r^k |P|`` (``r^k |P - 1/2|`` with ``y``); the resonant form
    ``|K| (r1^k theta_max + k r1^(k-1) + 1 / w)``, ``r1 = max(r, 1)`` (``D`` is the mean
    of ``tau e^(nu tau)`` over ``nu`` between ``lambda`` and ``i r``), plus ``r^k / 2``
    with ``y``.
    """
    r = g[_R]
    r1 = np.maximum(r, 1.0)
    rk = r**k
    res = g[_KAMP] * (r1**k * theta_max + k * r1 ** (k - 1) + g[_DAMP])
    return rk * g[_AMP] + res, rk * g[_AMPM] + res


# --------------------------------------------------------------------------- stage 1


def _switch_rounds(r: _Arr, big_t: _Arr, states: _States, pts: _Arr
                   ) -> tuple[list[tuple[_Arr, ...]], _Arr, tuple[_Arr, ...], _Arr]:
    """Segments of the jounce/rebound points ``pts`` on the bump, switch by switch.

    Returns the segments ``(point, state, theta0, length, a, b)``, the switch counts,
    the end state ``(z, v, region, on_edge)`` at ``T`` and the mask of failed points
    (all arrays over every point; only ``pts`` are filled).
    """
    n = r.size
    theta = np.zeros(n)
    z = np.zeros(n)
    v = np.zeros(n)
    region = np.zeros(n, int)  # 0 jounce: z''(0) = -r^2 / 2 < 0 moves into z' < 0
    on_edge = np.ones(n, bool)
    level = np.zeros(n, int)
    switches = np.zeros(n, int)
    bad = np.zeros(n, bool)
    special, near = states.any_special, states.any_near
    segs: list[tuple] = []
    frac = np.linspace(0.0, 1.0, _SW_WINDOW + 1)
    jj = np.arange(_SW_WINDOW)
    active = pts.copy()
    rounds = 0
    while active.size:
        rounds += 1
        if rounds > _MAX_ROUNDS:
            bad[active] = True
            break
        i = active
        reg = region[i]
        col = 2 * i + reg
        g = states.c[:, col]
        th0 = theta[i]
        zp0, zpd0 = _forced_start(g, th0)
        a = z[i] - zp0
        b = v[i] - zpd0
        sgn = np.where(reg == 0, -1.0, 1.0)
        rate = np.maximum(g[_R], 1.0)
        h = TWO_PI / (_SW_PER_PERIOD * rate) / float(_SUB) ** level[i]
        length = np.minimum(big_t[i] - th0, _SW_WINDOW * h)
        tau = length[:, None] * frac[None, :]
        gg = g[:, :, None]
        zz, zd, acc, _, _, ydd, _, h0, h1 = _motion(gg, th0[:, None], a[:, None], b[:, None],
                                                    tau, special, near, full=False)
        zdd = acc - ydd
        s = sgn[:, None] * zd
        ds = sgn[:, None] * zdd
        s[:, 0] = np.where(on_edge[i], 0.0, s[:, 0])
        # bounds on |z'''| and |z''''| over each interval, from its left end
        fb = _free_bounds(gg[_ZETA], gg[_W], gg[_SPECIAL] > 0 if special else None,
                          h0[:, :-1], h1[:, :-1], 4)
        f3, _ = _forced_bounds(g, th0 + length, 3)
        f4, _ = _forced_bounds(g, th0 + length, 4)
        hh = (length / _SW_WINDOW)[:, None]
        lim3 = (fb[3] + f3[:, None]) * hh * hh / 8.0
        lim4 = (fb[4] + f4[:, None]) * hh * hh / 8.0
        neg = s[:, 1:] <= 0.0
        hit = neg.any(axis=1)
        k = np.where(hit, np.argmax(neg, axis=1), _SW_WINDOW)
        dsa, dsb = ds[:, :-1], ds[:, 1:]
        mono = (dsa * dsb > 0.0) & (np.minimum(np.abs(dsa), np.abs(dsb)) > lim4)
        clear = (np.minimum(s[:, :-1], s[:, 1:]) > lim3) | mono
        kk = k[:, None]
        cert = np.where(jj < kk, clear, np.where(jj == kk, mono, True))
        # on an edge the motion must first move into the region
        cert[:, 0] &= ~(on_edge[i] & (k == 0))
        doubt = ~cert.all(axis=1)
        jd = np.argmax(~cert, axis=1)
        rows = np.arange(i.size)
        t_end = np.where(doubt, tau[rows, jd], length)
        newton = np.flatnonzero(hit & ~doubt)
        if newton.size:
            kn = k[newton]
            lo, hi = tau[newton, kn], tau[newton, kn + 1]
            glo, ghi = s[newton, kn], s[newton, kn + 1]
            gn = g[:, newton]
            t0n, an, bn, sg = th0[newton], a[newton], b[newton], sgn[newton]

            def slope(e, t, gn=gn, t0n=t0n, an=an, bn=bn, sg=sg):
                m = _motion(gn[:, e], t0n[e], an[e], bn[e], t, special, near, full=False)
                return sg[e] * m[1], sg[e] * (m[2] - m[5])

            root, _, _, _ = bracketed_newton(slope, lo, hi, glo, ghi, step_tol=_STEP,
                                             width_tol=4e-16, max_iter=_NEWTON_ITER)
            t_end[newton] = root
        ze, vd, acce, _, _, ydde, _, _, _ = _motion(g, th0, a, b, t_end, special, near,
                                                    full=False)
        moved = t_end > 0.0
        keep = np.flatnonzero(moved)
        if keep.size:
            segs.append((i[keep], col[keep], th0[keep], t_end[keep], a[keep], b[keep]))
        z[i] = ze
        v[i] = vd
        theta[i] = th0 + t_end
        level[i] = np.where(doubt, level[i] + 1, np.maximum(level[i] - 1, 0))
        bad[i] |= level[i] > _SW_LEVELS
        on_edge[i] &= ~moved
        sw = newton
        if sw.size:
            gi = i[sw]
            zdd_e = (acce - ydde)[sw]
            tangent = np.abs(zdd_e) <= 1e-9 * (np.abs(ze[sw]) + np.abs(zdd_e) + 1e-300)
            bad[gi[tangent]] = True
            ok = ~tangent
            region[gi[ok]] = 1 - region[gi[ok]]
            v[gi[ok]] = 0.0
            on_edge[gi[ok]] = True
            switches[gi[ok]] += 1
        over = theta[i] >= big_t[i] * (1.0 - 1e-15)
        theta[i[over]] = big_t[i[over]]
        active = i[~over & ~bad[i]]
    return segs, switches, (z, v, region, on_edge), bad


# --------------------------------------------------------------------------- stage 2


def _group_first_max(val: _Arr, starts: _Arr) -> tuple[_Arr, _Arr]:
    """Per group of columns (``starts``) and row: the largest value and its first column."""
    best = np.maximum.reduceat(val, starts, axis=1)
    size = val.shape[1]
    counts = np.diff(np.append(starts, size))
    grp = np.repeat(np.arange(starts.size), counts)
    idx = np.where(val == best[:, grp], np.arange(size)[None, :], size)
    first = np.minimum.reduceat(idx, starts, axis=1)
    return best, first


def _improve(best: _Arr, when: _Arr, key: _Arr, val: _Arr, t: _Arr) -> None:
    """``best[key] = val`` (and ``when[key] = t``) where larger; the first best per key."""
    if not key.size:
        return
    order = np.lexsort((t, -val, key))
    ks = key[order]
    first = np.ones(ks.size, bool)
    first[1:] = ks[1:] != ks[:-1]
    sel = order[first]
    kk = key[sel]
    up = val[sel] > best[kk]
    best[kk[up]] = val[sel][up]
    when[kk[up]] = t[sel][up]


def _outputs_at(sg: tuple[_Arr, ...], tau: _Arr, special: bool, near: bool
                ) -> tuple[_Arr, _Arr, _Arr]:
    """Each output, its slope and its curvature at ``tau`` of segments ``sg``: (3, 4, m)
    plus the free part ``h0, h1``."""
    g, th0, a, b = sg
    zz, zd, acc, x, xd, ydd, yddd, h0, h1 = _motion(g, th0, a, b, tau, special, near)
    zdd = acc - ydd
    accd = -zd - 2.0 * g[_ZETA] * zdd
    zddd = accd - yddd
    accdd = -zdd - 2.0 * g[_ZETA] * zddd
    q = np.stack([np.stack([acc, x, zz, zd]), np.stack([accd, xd, zd, zdd]),
                  np.stack([accdd, acc, zdd, zddd])])
    return q, h0, h1


def _third_bounds(g: _Arr, h0: _Arr, h1: _Arr, theta_max: _Arr, special: bool) -> _Arr:
    """Bounds on ``|q'''|`` of each output from now to ``theta_max``: shape (4, m)."""
    fb = _free_bounds(g[_ZETA], g[_W], g[_SPECIAL] > 0 if special else None, h0, h1, 5)
    f3, x3 = _forced_bounds(g, theta_max, 3)
    f4, _ = _forced_bounds(g, theta_max, 4)
    _, x5 = _forced_bounds(g, theta_max, 5)
    return np.stack([fb[5] + x5, fb[3] + x3, fb[3] + f3, fb[4] + f4])


def _bump_extremes(n: int, r: _Arr, states: _States, seg: tuple[_Arr, ...]
                   ) -> tuple[_Arr, _Arr, tuple[_Arr, _Arr], _Arr]:
    """Largest ``|q|`` of each output on the bump and its time, for every point.

    ``seg`` holds the segments ``(point, state, theta0, length, a, b)`` sorted by point
    and time. Returns the magnitudes and times (``theta``), shape (4, P), the value and
    slope at the bump's end of each point's last segment, and the mask of points that
    could not be certified.
    """
    sp, sc, s0, sl, sa, sb = seg
    special, near = states.any_special, states.any_near
    nseg = sp.size
    h = TWO_PI / (_PER_PERIOD * np.maximum(r[sp], 1.0))
    nint = np.maximum(np.ceil(sl / h), 1.0).astype(int)
    cnt = nint + 1
    start = np.concatenate([[0], np.cumsum(cnt)[:-1]])
    size = int(cnt.sum())
    of = np.repeat(np.arange(nseg), cnt)
    loc = np.arange(size) - start[of]
    tau = (loc / nint[of]) * sl[of]
    g = states.c[:, sc[of]]
    sg = (g, s0[of], sa[of], sb[of])
    q, h0, h1 = _outputs_at(sg, tau, special, near)
    mag = np.abs(q[0])
    pt = sp[of]
    pstart = np.flatnonzero(np.r_[True, pt[1:] != pt[:-1]])
    best, first = _group_first_max(mag, pstart)
    bad = ~np.isfinite(best).all(axis=0)
    best = best.ravel()  # key = output * n + point
    when = (s0[of] + tau)[first].ravel()
    # the bump's end: last sample of each point
    last = np.append(pstart[1:], size) - 1
    end_state = (q[0, 2, last], q[0, 3, last])
    # intervals
    ia = np.flatnonzero(loc < nint[of])
    ib = ia + 1
    width = tau[ib] - tau[ia]
    tmax = (s0[of] + sl[of])[ia]
    ga = g[:, ia]
    m3 = _third_bounds(ga, h0[ia], h1[ia], tmax, special)
    qa, qb = q[0][:, ia], q[0][:, ib]
    da, db = q[1][:, ia], q[1][:, ib]
    ca, cb = q[2][:, ia], q[2][:, ib]
    w1 = width[None, :]
    w2 = 0.5 * w1 * w1
    cub = m3 * w1 * w2 / 3.0
    up = np.minimum(qa + np.maximum(da, 0.0) * w1 + np.maximum(ca, 0.0) * w2,
                    qb + np.maximum(-db, 0.0) * w1 + np.maximum(cb, 0.0) * w2) + cub
    low = np.maximum(qa + np.minimum(da, 0.0) * w1 + np.minimum(ca, 0.0) * w2,
                     qb + np.minimum(-db, 0.0) * w1 + np.minimum(cb, 0.0) * w2) - cub
    scale = (np.abs(sa) + np.abs(sb) + states.c[_AMP, sc] + 1e-300)[of][ia]
    keys = np.arange(4)[:, None] * n + pt[ia][None, :]
    noise = _NOISE * (np.abs(qa) + np.abs(qb) + scale[None, :])
    o, m = np.nonzero(np.maximum(up, -low) > best[keys] + noise)
    if not o.size:
        return best.reshape(4, n), when.reshape(4, n), end_state, bad
    # the work list: (output, interval) with both ends' values
    e_seg = of[ia[m]]
    wl = dict(o=o, seg=e_seg, ta=tau[ia[m]], tb=tau[ib[m]],
              qa=qa[o, m], qb=qb[o, m], da=da[o, m], db=db[o, m], ca=ca[o, m],
              cb=cb[o, m], m3=m3[o, m])
    sst = (states.c[:, sc], s0, sa, sb)
    for depth in range(_DEPTH + 1):
        wl, dbad = _refine(wl, n, sp, sst, s0, sl, best, when, special, near,
                           depth == _DEPTH)
        bad[dbad] = True
        if wl is None:
            break
    return best.reshape(4, n), when.reshape(4, n), end_state, bad


def _refine(wl: dict[str, _Arr], n: int, sp: _Arr, sst: tuple[_Arr, ...], s0: _Arr, sl: _Arr,
            best: _Arr, when: _Arr, special: bool, near: bool, last: bool
            ) -> tuple[dict[str, _Arr] | None, _Arr]:
    """One level of the interval work list: discard, solve, split or subdivide.

    Returns the next level's work list (None if empty) and the points given up.
    """
    o, seg = wl["o"], wl["seg"]
    ta, tb = wl["ta"], wl["tb"]
    qa, qb, da, db, ca, cb, m3 = (wl[k] for k in ("qa", "qb", "da", "db", "ca", "cb", "m3"))
    w = tb - ta
    key = o * n + sp[seg]
    # the cubic bound of q and of -q from each end: |q| <= max over the pairs' minima
    cub = cubic_max(np.stack([qa, qb, -qa, -qb]), np.stack([da, -db, -da, db]),
                    np.stack([ca, cb, -ca, -cb]), m3, w)
    top = np.maximum(np.minimum(cub[0], cub[1]), np.minimum(cub[2], cub[3]))
    g_all, t0_all, a_all, b_all = sst
    scale = np.abs(a_all[seg]) + np.abs(b_all[seg]) + g_all[_AMP, seg] + 1e-300
    noise = _NOISE * (np.abs(qa) + np.abs(qb) + scale)
    keep = np.flatnonzero(top > best[key] + noise)
    if not keep.size:
        return None, np.zeros(0, int)
    if last:
        return None, np.unique(sp[seg[keep]])
    o, seg, ta, tb, key = o[keep], seg[keep], ta[keep], tb[keep], key[keep]
    qa, qb, da, db, ca, cb, m3 = (x[keep] for x in (qa, qb, da, db, ca, cb, m3))
    cross = (da > 0) != (db > 0)
    cross &= (da != 0) & (db != 0)
    parts = []
    ci = np.flatnonzero(cross)
    if ci.size:
        oc, sc_ = o[ci], seg[ci]
        gc = g_all[:, sc_]
        sgc = (gc, t0_all[sc_], a_all[sc_], b_all[sc_])
        cols = np.arange(ci.size)

        def slope(e, t, oc=oc, sgc=sgc):
            gq, t0q, aq, bq = sgc
            qq, _, _ = _outputs_at((gq[:, e], t0q[e], aq[e], bq[e]), t, special, near)
            return qq[1][oc[e], np.arange(e.size)], qq[2][oc[e], np.arange(e.size)]

        root, _, _, _ = bracketed_newton(slope, ta[ci], tb[ci], da[ci], db[ci],
                                         step_tol=_STEP, width_tol=4e-16,
                                         max_iter=_NEWTON_ITER)
        qq, _, _ = _outputs_at(sgc, root, special, near)
        vr = qq[0][oc, cols]
        _improve(best, when, key[ci], np.abs(vr), t0_all[sc_] + root)
        cr = qq[2][oc, cols]
        zero = np.zeros(ci.size)
        # both sides of the root, checked again at the next level
        parts.append(dict(o=oc, seg=sc_, ta=ta[ci], tb=root, qa=qa[ci], qb=vr, da=da[ci],
                          db=zero, ca=ca[ci], cb=cr, m3=m3[ci]))
        parts.append(dict(o=oc, seg=sc_, ta=root, tb=tb[ci], qa=vr, qb=qb[ci], da=zero,
                          db=db[ci], ca=cr, cb=cb[ci], m3=m3[ci]))
    si = np.flatnonzero(~cross)
    if si.size:
        os_, ss = o[si], seg[si]
        frac = np.linspace(0.0, 1.0, _SUB + 1)
        sub = ta[si, None] + (tb[si] - ta[si])[:, None] * frac[None, :]
        sub[:, -1] = tb[si]
        gs = g_all[:, ss]
        sgs = (gs[:, :, None], t0_all[ss][:, None], a_all[ss][:, None], b_all[ss][:, None])
        qq, h0s, h1s = _outputs_at(sgs, sub, special, near)
        rows = np.arange(si.size)
        qv = qq[:, os_, rows, :]  # (3, m, SUB + 1)
        _improve(best, when, np.repeat(key[si], _SUB + 1), np.abs(qv[0]).ravel(),
                 (t0_all[ss][:, None] + sub).ravel())
        tmax = (s0[ss] + sl[ss])[:, None]
        m3s = _third_bounds(gs[:, :, None], h0s[:, :-1], h1s[:, :-1], tmax, special)
        m3s = m3s[os_, rows, :]
        rep = np.repeat
        parts.append(dict(o=rep(os_, _SUB), seg=rep(ss, _SUB), ta=sub[:, :-1].ravel(),
                          tb=sub[:, 1:].ravel(), qa=qv[0][:, :-1].ravel(),
                          qb=qv[0][:, 1:].ravel(), da=qv[1][:, :-1].ravel(),
                          db=qv[1][:, 1:].ravel(), ca=qv[2][:, :-1].ravel(),
                          cb=qv[2][:, 1:].ravel(), m3=m3s.ravel()))
    nxt = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    return nxt, np.zeros(0, int)


# --------------------------------------------------------------------------- stage 3


def _coefficients(zt: _Arr, a: _Arr, b: _Arr) -> tuple[_Arr, _Arr]:
    """``(alpha, beta)`` of each output ``q = alpha ec + beta es`` of the free motion
    from ``(a, b)``: shape (2, 4, ...)."""
    za = zt * a
    zb = zt * b
    beta_z = b + za
    alpha = np.stack([-a - 2.0 * zb, a, a, b])
    beta = np.stack([za + (2.0 * zt * zt - 1.0) * b, beta_z, beta_z, -(a + zb)])
    return alpha, beta


def _first_zero(zt: _Arr, w: _Arr, special: _Arr | None, alpha: _Arr, beta: _Arr) -> _Arr:
    """First ``tau > 0`` where ``alpha C + beta S = 0`` (``C = e^(zeta tau) ec``, ``S =
    e^(zeta tau) es``); inf if none."""
    with np.errstate(divide="ignore", invalid="ignore"):
        t0 = -alpha / beta
        x = np.arctan(w * t0)
        x = np.where(x > 0.0, x, x + np.pi)
        x = np.where(np.isfinite(x), x, 0.5 * np.pi)
        tau = x / w
        if special is not None:
            m = np.broadcast_to(special, tau.shape)
            if m.any():
                ws = np.broadcast_to(w, tau.shape)
                u = ws * t0
                ok = (t0 > 0.0) & (u < 1.0)
                hyp = np.where(ws > 0, np.arctanh(np.where(ok, u, 0.0)) / ws, t0)
                tau = np.where(m, np.where(ok, hyp, np.inf), tau)
    return tau


def _free_extremes(zt: _Arr, w: _Arr, special: _Arr | None, a: _Arr, b: _Arr, end: _Arr
                   ) -> tuple[_Arr, _Arr]:
    """Candidates of the free motion from ``(a, b)`` over ``[0, end]``.

    Returns values and times, each shape (3, 4, m): the start, the first zero of each
    output's slope (NaN if not before ``end``) and the end (NaN if ``end`` is inf).
    """
    alpha, beta = _coefficients(zt, a, b)
    d_alpha = beta - zt * alpha
    d_beta = -((1.0 - zt) * (1.0 + zt) * alpha + zt * beta)
    t1 = _first_zero(zt, w, special, d_alpha, d_beta)
    inside = t1 < end
    t1 = np.where(inside, t1, 0.0)
    ec, es = _basis(zt, w, special, t1)
    v1 = np.where(inside, alpha * ec + beta * es, np.nan)
    fin = np.isfinite(end)
    te = np.where(fin, end, 0.0)
    ec, es = _basis(zt, w, special, te)
    ve = np.where(fin, alpha * ec + beta * es, np.nan)
    zeros = np.zeros_like(alpha)
    vals = np.stack([alpha, v1, np.broadcast_to(ve, alpha.shape)])
    times = np.stack([zeros, np.where(inside, t1, np.nan),
                      np.broadcast_to(np.where(fin, te, np.nan), alpha.shape)])
    return vals, times


def _after(zeta_after: _Arr, switching: _Arr, z0: _Arr, v0: _Arr, region: _Arr, on_edge: _Arr
           ) -> tuple[_Arr, _Arr, _Arr]:
    """Largest ``|q|`` of each output after the bump and its time after ``T``.

    ``zeta_after`` (P, 2) by region; ``switching`` marks the jounce/rebound points.
    Returns magnitudes and times, shape (4, P), and the mask of inconsistent points.
    """
    n = z0.size
    z0 = z0.astype(float)
    v0 = v0.astype(float)
    region = region.copy()
    scale = np.abs(z0) + np.abs(v0) + 1e-300
    tiny = np.abs(v0) <= 1e-12 * scale
    # a switch at the bump's end: the motion leaves the edge into the region z'' points to
    rest = switching & (on_edge | tiny)
    v0 = np.where(rest, 0.0, v0)
    region = np.where(rest, np.where(z0 > 0.0, 0, 1), region)
    sgn = np.where(region == 0, -1.0, 1.0)
    bad = switching & ~rest & (sgn * v0 < 0.0)
    cols = np.arange(n)
    zt = zeta_after[cols, region]
    s = (1.0 - zt) * (1.0 + zt)
    w = np.sqrt(np.abs(s))
    special = s <= 0
    spc = special if special.any() else None
    # free segment: to the first zero of z' for a switching point, else for ever
    with np.errstate(divide="ignore", invalid="ignore"):
        t_exit = _first_zero(zt, w, spc, v0, -(z0 + zt * v0))
    with np.errstate(divide="ignore"):
        half = np.where(special, np.inf, np.pi / w)
    end0 = np.where(switching, np.where(rest, half, t_exit), np.inf)
    vals, times = _free_extremes(zt, w, spc, z0, v0, end0)
    cand_v = [vals]
    cand_t = [times]
    if switching.any():
        # two half cycles from rest: later ones are copies scaled by e^(-zeta pi / w)
        fin = np.isfinite(end0)
        te = np.where(fin, end0, 0.0)
        ec, es = _basis(zt, w, spc, te)
        zs = z0 * ec + (v0 + zt * z0) * es
        start = np.where(fin, te, np.nan)
        reg = region
        for _ in range(2):
            reg = np.where(zs > 0.0, 0, 1)
            zh = zeta_after[cols, reg]
            sh = (1.0 - zh) * (1.0 + zh)
            wh = np.sqrt(np.abs(sh))
            sph = sh <= 0
            sph_c = sph if sph.any() else None
            with np.errstate(divide="ignore"):
                endh = np.where(sph, np.inf, np.pi / wh)
            on = switching & np.isfinite(start)
            za = np.where(on, zs, 0.0)
            vh, th = _free_extremes(zh, wh, sph_c, za, np.zeros(n), endh)
            vh = np.where(on, vh, np.nan)
            cand_v.append(vh)
            cand_t.append(th + start)
            fe = np.isfinite(endh) & on
            ec, es = _basis(zh, wh, sph_c, np.where(fe, endh, 0.0))
            zs = za * (ec + zh * es)
            start = np.where(fe, start + endh, np.nan)
    vals = np.abs(np.concatenate(cand_v))
    times = np.concatenate(cand_t)
    pick = np.argmax(np.where(np.isnan(vals), -1.0, vals), axis=0)
    mag = np.take_along_axis(vals, pick[None], axis=0)[0]
    when = np.take_along_axis(times, pick[None], axis=0)[0]
    bad |= ~np.isfinite(mag).all(axis=0)
    return mag, when, bad


# --------------------------------------------------------------------------- sweep


def sweep(r: np.ndarray, zeta_table: np.ndarray, edges: bool) -> tuple[dict, np.ndarray]:
    """Exact peaks of ``P`` points.

    Parameters
    ----------
    r : ndarray, shape (P,)
        Frequency ratios [-].
    zeta_table : ndarray, shape (P, 2, 2)
        Damping ratio [-] by point, phase (during, after) and region (jounce, rebound).
    edges : bool
        Whether the law switches at ``z' = 0`` (jounce/rebound).

    Returns
    -------
    dict, ndarray
        ``"peak"`` and ``"time"``, shape (2, 4, P): the largest ``|q|`` of each output
        of :data:`OUTPUTS` (normalised: accelerations over ``wn^2 hb``, displacements
        over ``hb``, velocities over ``wn hb``) during and after the bump and its time
        ``theta = wn t`` [-]; ``"switches"``, shape (P,), the switches on the bump; and
        the mask of points to solve one at a time.
    """
    r = np.asarray(r, float)
    n = r.size
    big_t = TWO_PI / r
    zeta_table = np.asarray(zeta_table, float)
    states = _States(r, zeta_table[:, 0, :])
    bad = np.zeros(n, bool)
    switching = edges & np.any(zeta_table[:, 0, :] != 0.0, axis=1)
    switching_after = edges & np.any(zeta_table[:, 1, :] != 0.0, axis=1)
    sw_pts = np.flatnonzero(switching & ~bad)
    one = np.flatnonzero(~switching & ~bad)
    parts = []
    switches = np.zeros(n, int)
    z_end = np.zeros(n)
    v_end = np.zeros(n)
    region = np.zeros(n, int)
    on_edge = np.zeros(n, bool)
    if one.size:
        g = states.c[:, 2 * one]
        zp0, zpd0 = _forced_start(g, np.zeros(one.size))
        parts.append((one, 2 * one, np.zeros(one.size), big_t[one], -zp0, -zpd0))
    if sw_pts.size:
        segs, switches, end, sbad = _switch_rounds(r, big_t, states, sw_pts)
        parts.extend(segs)
        bad |= sbad
        z_end, v_end, region, on_edge = end
    peak = np.zeros((2, 4, n))
    time = np.zeros((2, 4, n))
    good = ~bad
    if parts:
        seg = tuple(np.concatenate([p[k] for p in parts]) for k in range(6))
        ok = good[seg[0]]
        seg = tuple(x[ok] for x in seg)
        order = np.lexsort((seg[2], seg[0]))
        seg = tuple(x[order] for x in seg)
        pts = np.unique(seg[0])
        if pts.size:
            # points renumbered 0..m-1 for the stage's per-point arrays
            local = np.searchsorted(pts, seg[0])
            seg_l = (local, *seg[1:])
            mag, when, (ze, ve), b2 = _bump_extremes(pts.size, r[pts], states, seg_l)
            peak[0][:, pts] = mag
            time[0][:, pts] = when
            bad[pts[b2]] = True
            fill = ~switching[pts]
            z_end[pts[fill]] = ze[fill]
            v_end[pts[fill]] = ve[fill]
    mag, when, b3 = _after(zeta_table[:, 1, :], switching_after, z_end, v_end, region,
                           on_edge)
    peak[1] = mag
    time[1] = when + big_t
    bad |= b3
    return {"peak": peak, "time": time, "switches": switches}, bad
