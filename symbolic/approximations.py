"""Short- and long-bump expansions of the SDOF closed forms (reference section 3.2.4).

Short bump (``r = w/wn >> 1``): at fixed ``tau = t/tp`` during the bump, the exact
response is expanded in ``epsilon = 1/r``. The acceleration is

    x''/(wn^2 hb) = r a1(tau) + a0(tau) + a_1(tau)/r + O(1/r^2),

``a1 = zeta sin(2 pi tau)``, ``a0 = (1 - 4 zeta^2) sin(pi tau)^2`` (the reference's two
leading terms), and ``a_1`` is the next order, which measures their error. The series
is polynomial in ``zeta``, the same in every damping regime (checked by the tests).

Long bump (``r << 1``): at fixed ``theta = wn t`` (the start of the bump, where the peak
is) the response is expanded in ``r``:

    x''/(wn^2 hb) = r^2 f2(theta) + r^4 f4(theta) + O(r^6),

where ``f2 = (1 - q(theta))/2`` and ``q`` is the free response from ``(1, -2 zeta)``:
the step response of the transmissibility to the jump ``r^2/2`` of the base
acceleration when the wheel reaches the bump.
"""

from __future__ import annotations

from functools import cache

import sympy as sp

from symbolic import sdof

eps = sp.Symbol("epsilon", positive=True)
tau, theta, r, zeta = sdof.tau, sdof.theta, sdof.r, sdof.zeta

#: Orders kept in the short-bump series of each quantity: powers of ``epsilon = 1/r``.
SHORT_ORDERS = (-1, 0, 1)


def _series_coefficients(expr: sp.Expr, var: sp.Symbol, orders: tuple[int, ...]) -> dict:
    top = max(orders) + 1
    ser = sp.expand(sp.series(expr, var, 0, top).removeO())
    return {k: sp.simplify(ser.coeff(var, k)) for k in orders}


@cache
def short_bump_series(quantity: str = "x_dd", regime: str = "underdamped") -> dict[int, sp.Expr]:
    """Coefficients of ``epsilon**k`` (``epsilon = 1/r``) of a bump output at fixed ``tau``.

    Parameters
    ----------
    quantity : str
        One of :data:`symbolic.sdof.BUMP_OUTPUTS`.
    regime : str
        Damping regime whose closed form is expanded (the result does not depend on it).

    Returns
    -------
    dict
        ``{-1: coefficient of r, 0: constant, 1: coefficient of 1/r}``, functions of
        ``tau`` and ``zeta``.
    """
    expr = sdof.bump_response(regime)[quantity].subs(r, 1 / eps)
    return _series_coefficients(expr, eps, SHORT_ORDERS)


@cache
def long_bump_series(quantity: str = "x_dd", regime: str = "underdamped") -> dict[int, sp.Expr]:
    """Coefficients of ``r**k`` (k = 2, 4) of a bump output at fixed ``theta = wn t``.

    The odd orders vanish. The coefficients grow with ``theta`` (the expansion is not
    uniform over the bump), so they describe the response near the bump's start,
    where the long-bump peak acceleration and relative displacement occur.
    """
    expr = sdof.bump_response_theta(regime)[quantity]
    return _series_coefficients(expr, r, (0, 1, 2, 3, 4))


def short_bump_end_state() -> dict[str, sp.Expr]:
    """Leading terms of ``z(tp)`` and ``z'(tp)`` (over ``hb``, ``wn hb``) for a short bump.

    ``z(tp) ~ 2 pi zeta / r`` and ``z'(tp) ~ pi (1 - 4 zeta^2) / r``: the free motion
    after a short bump, hence its residual peaks, is that of these initial conditions.
    """
    out = {}
    for name in ("z", "z_d"):
        coeffs = short_bump_series(name)
        lead = coeffs[-1].subs(tau, 1) / eps + coeffs[0].subs(tau, 1) + coeffs[1].subs(tau, 1) * eps
        out[name] = sp.simplify(lead.subs(eps, 1 / r))
    return out


def two_term_peak() -> sp.Expr:
    """Peak of ``|zeta r sin(phi) + B (1 - cos(phi))|`` over a period, ``B = (1 - 4 zeta^2)/2``.

    Written as ``B + R sin(phi - alpha)`` with ``R = sqrt((zeta r)^2 + B^2)`` its extremes
    are ``B + R`` and ``B - R``, so the peak magnitude is ``R + |B|`` (the reference's
    eq. 3.6/3.7 in one formula).
    """
    big_b = (1 - 4 * zeta**2) / 2
    return sp.sqrt((zeta * r) ** 2 + big_b**2) + sp.Abs(big_b)
