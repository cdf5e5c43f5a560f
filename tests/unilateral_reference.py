"""An independent unilateral quarter car, written from its physics, integrated by SciPy.

Deviation coordinates from static equilibrium (gravity only enters through the tyre's
static load ``W = (ms + mu) g``)::

    ms xs'' = -ks (xs - xu) - cs (xs' - xu')
    mu xu'' =  ks (xs - xu) + cs (xs' - xu') + F - W

``F`` is the total contact force. Without tyre damping ``F = max(0, W + kt (y - xu))``.
With a tyre damper ``ct`` the tyre touches the road only while it is compressed, ``W +
kt delta > 0`` (``delta = y - xu``), and then pushes with ``F = max(0, W + kt delta + ct
delta')``: it leaves the road when that falls to 0 (possibly still compressed), and
lands when the compression comes back through 0 (``F`` jumps from 0 to ``ct delta'``)
or, still compressed, when ``W + kt delta + ct delta'`` comes back through 0. DOP853
runs piece by piece between the road's kinks and these events (terminal events,
restarted from the event's state), and the peaks are read off the dense output with
every sign change of the slope refined by Brent's method.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq


def road(kind: str, length: float, height: float, speed: float):
    """``y(t), y'(t)`` [m, m/s] and the kink times [s] of a versed sine or trapezoid
    (flat top of a third of the length)."""
    dur = length / speed
    if kind == "versed-sine":
        w = 2 * math.pi / dur

        def y(t):
            return 0.5 * height * (1 - math.cos(w * t)) if 0 <= t <= dur else 0.0

        return y, [0.0, dur]
    ramp = length / 3 / speed
    knots = [0.0, ramp, 2 * ramp, dur]

    def y(t):
        if t <= 0 or t >= dur:
            return 0.0
        if t < ramp:
            return height * t / ramp
        if t < 2 * ramp:
            return height
        return height * (dur - t) / ramp

    return y, knots


def road_rate(kind: str, length: float, height: float, speed: float):
    """``y'(t)`` [m/s] of :func:`road` (one-sided at the kinks: the piece's own)."""
    dur = length / speed
    if kind == "versed-sine":
        w = 2 * math.pi / dur

        def yd(t):
            return 0.5 * height * w * math.sin(w * t) if 0 <= t <= dur else 0.0

        return yd
    ramp = length / 3 / speed

    def yd(t):
        if t <= 0 or t >= dur:
            return 0.0
        if t < ramp:
            return height / ramp
        if t < 2 * ramp:
            return 0.0
        return -height / ramp

    return yd


#: Contact states of a tyre: on the road, off it but still compressed (only with tyre
#: damping), off it and clear of the road.
CONTACT, PRESSED, CLEAR = "contact", "pressed", "clear"


def simulate_contact(rhs, tyres, x0, kinks, t_end, rtol=1e-11, atol=1e-14, max_step=1e-3):
    """Event-restarted DOP853 of a model on tyres that never pull.

    Parameters
    ----------
    rhs : callable
        ``rhs(touching)`` -> ``f(t, x)``, the dynamics with each tyre on the road
        (``touching[i]``) or in flight.
    tyres : list of (spring, force, damped)
        Per tyre: ``spring(t, x) = W + kt delta`` (its compression in force units),
        ``force(t, x) = W + kt delta + ct delta'`` (the total force it would push with)
        and whether it has damping (without, the two are one function).
    x0 : array_like
        The initial state.

    Returns
    -------
    tuple
        Pieces ``(sol, t0, t1, touching)`` and each tyre's ``(lift-offs, landings)``.
    """
    nt = len(tyres)
    pieces = []
    events = [([], []) for _ in range(nt)]
    x = np.array(x0, float)
    t = 0.0
    state = [CONTACT] * nt
    stops = sorted(set([k for k in kinks if k > 0] + [t_end]))

    def make(fun, direction, i, kind):
        def ev(tt, xx):
            return fun(tt, xx)
        ev.terminal = True
        ev.direction = direction
        ev.tyre, ev.kind = i, kind
        return ev

    while t < t_end * (1 - 1e-15):
        stop = next(s for s in stops if s > t * (1 + 1e-15) + 1e-300)
        evs = []
        for i, (spring, force, _) in enumerate(tyres):
            if state[i] == CONTACT:
                evs.append(make(force, -1.0, i, "lift-off"))
            elif state[i] == PRESSED:
                evs.append(make(force, 1.0, i, "push"))
                evs.append(make(spring, -1.0, i, "clear"))
            else:
                evs.append(make(spring, 1.0, i, "land"))
        touching = tuple(st == CONTACT for st in state)
        sol = solve_ivp(rhs(touching), (t, stop), x, method="DOP853", rtol=rtol,
                        atol=atol, dense_output=True, events=evs,
                        max_step=min((stop - t) / 8, max_step))
        pieces.append((sol.sol, t, float(sol.t[-1]), touching))
        x = sol.y[:, -1].copy()
        t = float(sol.t[-1])
        if sol.status == 1:
            k = next(j for j in range(len(evs)) if sol.t_events[j].size)
            t = float(sol.t_events[k][0])
            x = sol.y_events[k][0].copy()
            i, kind = evs[k].tyre, evs[k].kind
            spring, force, damped = tyres[i]
            if kind == "lift-off":
                events[i][0].append(t)
                state[i] = PRESSED if damped and spring(t, x) > 0 else CLEAR
            elif kind == "push":
                events[i][1].append(t)
                state[i] = CONTACT
            elif kind == "clear":
                state[i] = CLEAR
            elif not damped or force(t, x) > 0:  # lands: the force jumps to ct delta'
                events[i][1].append(t)
                state[i] = CONTACT
            else:  # grazing the road with no force yet
                state[i] = PRESSED
    return pieces, events


def simulate(ms, mu, ks, cs, kt, g, y, kinks, t_end, rtol=1e-11, atol=1e-14,
             max_step=1e-3, ct=0.0, yd=None):
    """Pieces of the solution: a list of ``(sol, t0, t1, in_contact)``, and the events
    ``(lift-off times, landing times)``. Steps are at most ``max_step`` [s] (and an
    eighth of a piece). With a tyre damper ``ct`` [N s/m], ``yd`` is the road's rate."""
    w_load = (ms + mu) * g
    if yd is None:
        yd = lambda t: 0.0  # noqa: E731

    def rhs(touching):
        contact = touching[0]

        def f(t, x):
            xs, vs, xu, vu = x
            fs = ks * (xs - xu) + cs * (vs - vu)
            tyre = kt * (y(t) - xu) + ct * (yd(t) - vu) if contact else -w_load
            return [vs, -fs / ms, vu, (fs + tyre) / mu]
        return f

    def spring(t, x):
        return w_load + kt * (y(t) - x[2])

    def force(t, x):
        return w_load + kt * (y(t) - x[2]) + ct * (yd(t) - x[3])

    tyres = [(spring, force if ct > 0 else spring, ct > 0)]
    pieces, events = simulate_contact(rhs, tyres, np.zeros(4), kinks, t_end, rtol, atol,
                                      max_step)
    pieces = [(sol, t0, t1, touching[0]) for sol, t0, t1, touching in pieces]
    return pieces, events[0], w_load


def outputs(pieces, ms, mu, ks, cs, kt, w_load, y, t, ct=0.0, yd=None):
    """Body and wheel accelerations, travel and total contact force at times ``t``."""
    out = np.zeros((4, t.size))
    for sol, t0, t1, contact in pieces:
        sel = (t >= t0) & (t <= t1)
        if not sel.any():
            continue
        xs, vs, xu, vu = sol(t[sel])
        fs = ks * (xs - xu) + cs * (vs - vu)
        yy = np.array([y(tt) for tt in t[sel]])
        tyre = kt * (yy - xu)
        if ct > 0:
            tyre = tyre + ct * (np.array([yd(tt) for tt in t[sel]]) - vu)
        force = np.maximum(w_load + tyre, 0.0) if contact else np.zeros(xs.size)
        out[0, sel] = -fs / ms
        out[1, sel] = (fs + force - w_load) / mu
        out[2, sel] = xs - xu
        out[3, sel] = force
    return out


def peaks(pieces, ms, mu, ks, cs, kt, w_load, y, n=4000, ct=0.0, yd=None):
    """Largest ``|q|`` of each output, from samples refined at the slope's sign changes."""
    def evaluate(piece, t):
        return outputs([piece], ms, mu, ks, cs, kt, w_load, y, t, ct, yd)

    best, lowest = extreme_values(pieces, evaluate, 4, n)
    return best, float(lowest[3])


def extreme_values(pieces, evaluate, count, n=4000):
    """Largest ``|q|`` and least ``q`` of each of ``count`` outputs over the pieces.

    ``evaluate(piece, t)`` gives the outputs ``(count, len(t))`` on one piece (its own
    one-sided values at its ends). Samples, with every local maximum of ``|q|`` refined
    by Brent's method on the slope of ``|q|`` (central differences).
    """
    best = np.zeros(count)
    lowest = np.full(count, np.inf)
    for piece in pieces:
        _, t0, t1, _ = piece
        if t1 <= t0:
            continue
        tt = np.linspace(t0, t1, n)
        q = evaluate(piece, tt)
        best = np.maximum(best, np.abs(q).max(axis=1))
        lowest = np.minimum(lowest, q.min(axis=1))
        h = 1e-7 * (t1 - t0)
        for j in range(count):
            def size(s, j=j, piece=piece):
                return abs(evaluate(piece, np.array([s]))[j, 0])

            def slope(s, size=size, h=h):
                return (size(s + h) - size(s - h)) / (2 * h)

            dq = np.diff(np.abs(q[j]))
            for i in np.flatnonzero((dq[:-1] > 0) & (dq[1:] <= 0)):
                try:
                    best[j] = max(best[j], size(brentq(slope, tt[i], tt[i + 2], xtol=1e-14)))
                except ValueError:  # no sign change inside: the sample is the extreme
                    pass
    return best, lowest


def simulate_glued(rhs, n, kinks, t_end, rtol=1e-11, atol=1e-14, max_step=1e-3):
    """DOP853 of ``x' = rhs(t, x)`` from rest, piece by piece between the road's kinks:
    pieces ``(sol, t0, t1, None)``."""
    pieces = []
    x = np.zeros(n)
    t = 0.0
    stops = sorted(set([k for k in kinks if k > 0] + [t_end]))
    for stop in stops:
        if stop <= t:
            continue
        sol = solve_ivp(rhs, (t, stop), x, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True, max_step=min((stop - t) / 8, max_step))
        pieces.append((sol.sol, t, stop, None))
        x = sol.y[:, -1].copy()
        t = stop
    return pieces


def simulate_second_order(mass, damping, stiffness, wheels, kt, loads, roads, kinks, t_end,
                          rtol=1e-11, atol=1e-14, ct=None, rates=None):
    """A multi-body ``M q'' + C q' + K q = f`` on tyres that never pull.

    ``K`` holds the tyre springs on the wheel coordinates ``wheels`` (``C`` no tyre
    damper). In contact tyre ``i`` adds ``kt[i] y_i(t)`` and, with a damper ``ct[i]``,
    ``ct[i] (y_i'(t) - q_w')`` (``rates[i]`` the road's rate) to its wheel's force; in
    flight its dynamic force on the wheel is ``-loads[i]`` instead of ``kt[i] (y_i -
    q_w)`` (the total force zero). Returns the pieces ``(sol, t0, t1, contact tuple)``
    and each tyre's lift-off and landing times.
    """
    mass, damping, stiffness = (np.asarray(m, float) for m in (mass, damping, stiffness))
    nq = mass.shape[0]
    minv = np.linalg.inv(mass)
    nt = len(wheels)
    ct = [0.0] * nt if ct is None else list(ct)
    rates = [lambda t: 0.0] * nt if rates is None else list(rates)

    def rhs(contact):
        def f(t, x):
            q, qd = x[:nq], x[nq:]
            force = -damping @ qd - stiffness @ q
            for i, w in enumerate(wheels):
                if contact[i]:
                    force[w] += kt[i] * roads[i](t)
                    if ct[i] > 0:
                        force[w] += ct[i] * (rates[i](t) - qd[w])
                else:  # take the tyre spring out again and put the flight force in
                    force[w] += kt[i] * q[w] - loads[i]
            return np.concatenate([qd, minv @ force])
        return f

    def tyre(i):
        w = wheels[i]

        def spring(t, x):
            return loads[i] + kt[i] * (roads[i](t) - x[w])

        def force(t, x):
            return spring(t, x) + ct[i] * (rates[i](t) - x[nq + w])

        return spring, force if ct[i] > 0 else spring, ct[i] > 0

    return simulate_contact(rhs, [tyre(i) for i in range(nt)], np.zeros(2 * nq), kinks,
                            t_end, rtol, atol)
