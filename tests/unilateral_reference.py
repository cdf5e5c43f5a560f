"""An independent unilateral quarter car, written from its physics, integrated by SciPy.

Deviation coordinates from static equilibrium (gravity only enters through the tyre's
static load ``W = (ms + mu) g``)::

    ms xs'' = -ks (xs - xu) - cs (xs' - xu')
    mu xu'' =  ks (xs - xu) + cs (xs' - xu') + F - W,    F = max(0, W + kt (y - xu))

``F`` is the total contact force. DOP853 runs piece by piece between the road's kinks
and the contact events ``W + kt (y - xu) = 0`` (terminal events, restarted from the
event's state), and the peaks are read off the dense output with every sign change of
the slope refined by Brent's method.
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


def simulate(ms, mu, ks, cs, kt, g, y, kinks, t_end, rtol=1e-11, atol=1e-14,
             max_step=1e-3):
    """Pieces of the solution: a list of ``(sol, t0, t1, in_contact)``, and the events
    ``(lift-off times, landing times)``. Steps are at most ``max_step`` [s] (and an
    eighth of a piece)."""
    w_load = (ms + mu) * g

    def rhs(contact):
        def f(t, x):
            xs, vs, xu, vu = x
            fs = ks * (xs - xu) + cs * (vs - vu)
            tyre = kt * (y(t) - xu) if contact else -w_load
            return [vs, -fs / ms, vu, (fs + tyre) / mu]
        return f

    def gap(t, x):
        return w_load + kt * (y(t) - x[2])

    pieces, ups, downs = [], [], []
    x = np.zeros(4)
    t = 0.0
    contact = True
    stops = sorted(set([k for k in kinks if k > 0] + [t_end]))
    while t < t_end * (1 - 1e-15):
        stop = next(s for s in stops if s > t * (1 + 1e-15) + 1e-300)
        ev = gap
        ev.terminal = True
        ev.direction = -1.0 if contact else 1.0
        sol = solve_ivp(rhs(contact), (t, stop), x, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True, events=ev, max_step=min((stop - t) / 8, max_step))
        t1 = float(sol.t[-1])
        pieces.append((sol.sol, t, t1, contact))
        x = sol.y[:, -1].copy()
        if sol.status == 1:  # an event: switch
            t = float(sol.t_events[0][0])
            x = sol.y_events[0][0].copy()
            (ups if contact else downs).append(t)
            contact = not contact
        else:
            t = t1
    return pieces, (ups, downs), w_load


def outputs(pieces, ms, mu, ks, cs, kt, w_load, y, t):
    """Body and wheel accelerations, travel and total contact force at times ``t``."""
    out = np.zeros((4, t.size))
    for sol, t0, t1, contact in pieces:
        sel = (t >= t0) & (t <= t1)
        if not sel.any():
            continue
        xs, vs, xu, vu = sol(t[sel])
        fs = ks * (xs - xu) + cs * (vs - vu)
        yy = np.array([y(tt) for tt in t[sel]])
        force = np.maximum(w_load + kt * (yy - xu), 0.0) if contact else np.zeros(xs.size)
        out[0, sel] = -fs / ms
        out[1, sel] = (fs + force - w_load) / mu
        out[2, sel] = xs - xu
        out[3, sel] = force
    return out


def peaks(pieces, ms, mu, ks, cs, kt, w_load, y, n=4000):
    """Largest ``|q|`` of each output, from samples refined at the slope's sign changes."""
    best = np.zeros(4)
    lowest_force = np.inf
    for sol, t0, t1, contact in pieces:
        if t1 <= t0:
            continue
        tt = np.linspace(t0, t1, n)
        q = outputs([(sol, t0, t1, contact)], ms, mu, ks, cs, kt, w_load, y, tt)
        best = np.maximum(best, np.abs(q).max(axis=1))
        lowest_force = min(lowest_force, float(q[3].min()))
        piece = [(sol, t0, t1, contact)]
        h = 1e-7 * (t1 - t0)
        for j in range(4):
            def size(s, j=j, piece=piece):
                return abs(outputs(piece, ms, mu, ks, cs, kt, w_load, y, np.array([s]))[j, 0])

            def slope(s, size=size, h=h):
                return (size(s + h) - size(s - h)) / (2 * h)

            dq = np.diff(np.abs(q[j]))
            for i in np.flatnonzero((dq[:-1] > 0) & (dq[1:] <= 0)):
                try:
                    best[j] = max(best[j], size(brentq(slope, tt[i], tt[i + 2], xtol=1e-14)))
                except ValueError:  # no sign change inside: the sample is the extreme
                    pass
    return best, lowest_force


def simulate_second_order(mass, damping, stiffness, wheels, kt, loads, roads, kinks, t_end,
                          rtol=1e-11, atol=1e-14):
    """A multi-body ``M q'' + C q' + K q = f`` on tyres that never pull.

    ``K`` holds the tyre springs on the wheel coordinates ``wheels``. In contact tyre
    ``i`` adds ``kt[i] y_i(t)`` to its wheel's force; in flight its dynamic force on the
    wheel is ``-loads[i]`` instead of ``kt[i] (y_i - q_w)`` (the total force zero).
    Returns the pieces ``(sol, t0, t1, contact tuple)`` and each tyre's lift-off and
    landing times.
    """
    mass, damping, stiffness = (np.asarray(m, float) for m in (mass, damping, stiffness))
    nq = mass.shape[0]
    minv = np.linalg.inv(mass)
    nt = len(wheels)

    def rhs(contact):
        def f(t, x):
            q, qd = x[:nq], x[nq:]
            force = -damping @ qd - stiffness @ q
            for i, w in enumerate(wheels):
                if contact[i]:
                    force[w] += kt[i] * roads[i](t)
                else:  # take the tyre spring out again and put the flight force in
                    force[w] += kt[i] * q[w] - loads[i]
            return np.concatenate([qd, minv @ force])
        return f

    def make_event(i, contact):
        def ev(t, x):
            return loads[i] + kt[i] * (roads[i](t) - x[wheels[i]])
        ev.terminal = True
        ev.direction = -1.0 if contact[i] else 1.0
        return ev

    pieces = []
    events = [([], []) for _ in range(nt)]
    x = np.zeros(2 * nq)
    t = 0.0
    contact = (True,) * nt
    stops = sorted(set([k for k in kinks if k > 0] + [t_end]))
    while t < t_end * (1 - 1e-15):
        stop = next(s for s in stops if s > t * (1 + 1e-15) + 1e-300)
        evs = [make_event(i, contact) for i in range(nt)]
        sol = solve_ivp(rhs(contact), (t, stop), x, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True, events=evs, max_step=min((stop - t) / 8, 1e-3))
        pieces.append((sol.sol, t, float(sol.t[-1]), contact))
        x = sol.y[:, -1].copy()
        t = float(sol.t[-1])
        if sol.status == 1:
            i = next(k for k in range(nt) if sol.t_events[k].size)
            t = float(sol.t_events[i][0])
            x = sol.y_events[i][0].copy()
            events[i][0 if contact[i] else 1].append(t)
            contact = tuple(not c if k == i else c for k, c in enumerate(contact))
    return pieces, events
