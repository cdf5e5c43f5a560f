"""Vectorised root refinement shared by the exact engines."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def bracketed_newton(
    slope: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
    lo: np.ndarray,
    hi: np.ndarray,
    glo: np.ndarray,
    ghi: np.ndarray,
    *,
    step_tol: float,
    width_tol: float,
    max_iter: int,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Roots of ``g`` in brackets ``[lo, hi]`` where it changes sign (``glo``, ``ghi``).

    Newton's method from the regula-falsi point, kept inside the shrinking bracket (a
    step leaving it is replaced by bisection), vectorised over all brackets.
    ``slope(a, t)`` returns ``g`` and ``g'`` at times ``t`` of brackets ``a``. An element
    is done when a Newton step inside the bracket is below ``step_tol * max(|t|, 1)``,
    when its bracket is narrower than ``width_tol * max(|t|, 1)`` or when ``g = 0``.

    Returns
    -------
    tuple of ndarray
        The roots, the final brackets ``lo`` and ``hi``, and the indices of the
        elements not converged after ``max_iter`` steps.
    """
    lo, hi, glo = lo.copy(), hi.copy(), glo.copy()
    t = lo - glo * (hi - lo) / (ghi - glo)
    active = np.arange(lo.size)
    for _ in range(max_iter):
        a = active
        g, dg = slope(a, t[a])
        same = np.sign(g) == np.sign(glo[a])
        lo[a] = np.where(same, t[a], lo[a])
        glo[a] = np.where(same, g, glo[a])
        hi[a] = np.where(same, hi[a], t[a])
        with np.errstate(divide="ignore", invalid="ignore"):
            step = t[a] - g / dg
        inside = (step >= lo[a]) & (step <= hi[a]) & np.isfinite(step)
        new = np.where(inside, step, 0.5 * (lo[a] + hi[a]))
        scale = np.maximum(np.abs(new), 1.0)
        done = (inside & (np.abs(new - t[a]) <= step_tol * scale)) | (g == 0)
        done |= hi[a] - lo[a] <= width_tol * scale
        t[a] = np.where(g == 0, t[a], new)
        active = a[~done]
        if active.size == 0:
            break
    return t, lo, hi, active


def cubic_max(q0: np.ndarray, d: np.ndarray, c: np.ndarray, m3: np.ndarray,
              h: np.ndarray) -> np.ndarray:
    """``max`` over ``0 <= s <= h`` of ``q0 + d s + c s^2/2 + m3 s^3/6`` (``m3 >= 0``).

    With ``m3 >= 0`` the only interior maximum is at the smaller root of the slope
    ``d + c s + m3 s^2 / 2`` (``-d / c`` with ``c < 0`` when ``m3 = 0``).
    """
    def f(x):
        return q0 + x * (d + x * (0.5 * c + x * m3 / 6.0))

    best = np.maximum(q0, f(h))
    disc = c * c - 2.0 * m3 * d
    cubic = m3 > 0
    x = np.divide(-c - np.sqrt(np.maximum(disc, 0.0)), m3, out=np.full(q0.shape, -1.0),
                  where=cubic)
    np.divide(-d, c, out=x, where=~cubic & (c < 0))
    inside = (disc >= 0) & (x > 0) & (x < h)
    return np.where(inside, np.maximum(best, f(np.where(inside, x, 0.0))), best)
