"""Independent reference solutions for the tests (no code from suspension_ctrl).

The normalised SDOF ``z'' + 2 zeta z' + z = -y''`` with the versed sine
``y = (1 - cos(r theta))/2`` on ``0 <= theta <= 2 pi / r`` (``theta = wn t``), solved by
DOP853 at tight tolerance in two pieces split at the bump's end, and peaks of
``|q|`` refined from the densest sample by a bounded scalar search on the dense output.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar


def solve(r: float, zeta: float, tau_end: float, rtol: float = 1e-12, atol: float = 1e-14):
    """Dense solutions ``(during, after)`` in ``theta``; ``after`` may be None."""
    th_end = 2 * math.pi / r

    def during(th, s):
        return [s[1], -0.5 * r**2 * math.cos(r * th) - 2 * zeta * s[1] - s[0]]

    def after(th, s):
        return [s[1], -2 * zeta * s[1] - s[0]]

    s1 = solve_ivp(during, (0, th_end), [0, 0], method="DOP853", rtol=rtol, atol=atol,
                   dense_output=True)
    s2 = None
    if tau_end > 1:
        s2 = solve_ivp(after, (th_end, tau_end * th_end), s1.sol(th_end), method="DOP853",
                       rtol=rtol, atol=atol, dense_output=True)
    return s1, s2


def quantity(name: str, r: float, zeta: float, theta: np.ndarray, state: np.ndarray,
             on: bool) -> np.ndarray:
    """Normalised quantity from the state ``(z, z')`` at ``theta``."""
    z, zd = state
    y = 0.5 * (1 - np.cos(r * theta)) if on else 0.0
    yd = 0.5 * r * np.sin(r * theta) if on else 0.0
    return {
        "acceleration": -z - 2 * zeta * zd,
        "displacement": z + y,
        "relative_displacement": z,
        "velocity": zd + yd,
        "relative_velocity": zd,
    }[name]


def peak(name: str, r: float, zeta: float, tau_end: float | None = None, n: int = 20001):
    """``max |q|`` over ``0 <= tau <= tau_end`` (default: bump plus 5 natural periods)."""
    if tau_end is None:
        tau_end = 1 + 5 * r
    s1, s2 = solve(r, zeta, tau_end)
    th_end = 2 * math.pi / r
    best = 0.0
    for sol, lo, hi, on in ((s1, 0, th_end, True), (s2, th_end, tau_end * th_end, False)):
        if sol is None:
            continue
        th = np.linspace(lo, hi, n)
        vals = np.abs(quantity(name, r, zeta, th, sol.sol(th), on))
        i = int(np.argmax(vals))
        a, b = th[max(i - 1, 0)], th[min(i + 1, n - 1)]
        res = minimize_scalar(
            lambda t, sol=sol, on=on: -abs(float(quantity(name, r, zeta, t, sol.sol(t), on))),
            bounds=(a, b), method="bounded", options={"xatol": 1e-13 * max(1.0, b)},
        )
        best = max(best, vals[i], -res.fun)
    return best
