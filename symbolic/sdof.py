"""Closed-form response of the base-excited SDOF to a versed-sine bump.

Everything here is normalised: bump height ``hb = 1`` and natural frequency
``wn = 1``, so that time is ``theta = wn t`` [rad], displacements are in units of
``hb``, velocities of ``wn hb`` and accelerations of ``wn**2 hb``. The frequency ratio
is ``r = w / wn = tn / tp`` and ``tau = t / tp``, so ``theta = 2 pi tau / r``.

Equation of motion (relative displacement ``z = x - y``)::

    z'' + 2 zeta z' + z = -y''(theta),
    y = (1 - cos(r theta)) / 2  for 0 <= theta <= 2 pi / r,  y = 0 after.

The solution is derived by Laplace transform: the transfer ``Z(s)`` is split into
partial fractions over the input's poles ``s = +-i r`` and the system's poles, and
each fraction is inverted with :func:`sympy.inverse_laplace_transform`. Each damping
regime (and the undamped resonance ``r = 1``) has its own pole structure and so its own
closed form.
"""

from __future__ import annotations

from functools import cache

import sympy as sp

s = sp.Symbol("s", positive=True)
theta = sp.Symbol("theta", nonnegative=True)
tau = sp.Symbol("tau", nonnegative=True)
r = sp.Symbol("r", positive=True)
zeta = sp.Symbol("zeta", nonnegative=True)
z0 = sp.Symbol("z0", real=True)
v0 = sp.Symbol("v0", real=True)

#: Damping regimes of the free response, by pole structure.
FREE_REGIMES = ("undamped", "underdamped", "critical", "overdamped")
#: Regimes of the response during the bump: the free regimes plus the undamped
#: resonance r = 1, where the input's poles coincide with the system's.
BUMP_REGIMES = ("undamped", "undamped_resonant", "underdamped", "critical", "overdamped")

_wd = sp.Symbol("omega_d", positive=True)


def base_input() -> dict[str, sp.Expr]:
    """Versed-sine base displacement and its derivatives during the bump.

    Returns
    -------
    dict
        ``y``, ``y_d``, ``y_dd``, ``y_ddd`` as functions of ``theta`` and ``r``
        (normalised by ``hb``, ``wn hb``, ``wn**2 hb``, ``wn**3 hb``).
    """
    y = (1 - sp.cos(r * theta)) / 2
    return {
        "y": y,
        "y_d": sp.diff(y, theta),
        "y_dd": sp.diff(y, theta, 2),
        "y_ddd": sp.diff(y, theta, 3),
    }


def _quadratic_inverse(c: sp.Expr, d: sp.Expr, regime: str) -> sp.Expr:
    """Inverse Laplace transform of ``(c s + d) / (s**2 + 2 zeta s + 1)`` in a regime."""
    if regime == "undamped":
        return _ilt((c.subs(zeta, 0) * s + d.subs(zeta, 0)) / (s**2 + 1))
    if regime == "critical":
        c1, d1 = c.subs(zeta, 1), d.subs(zeta, 1)
        return _ilt((c1 * s + d1) / (s + 1) ** 2)
    if regime == "underdamped":
        f = _ilt((c * (s + zeta) + (d - c * zeta)) / ((s + zeta) ** 2 + _wd**2))
        return f.subs(_wd, sp.sqrt(1 - zeta**2))
    if regime == "overdamped":
        # Real poles p1 = -zeta + wh, p2 = -zeta - wh: two first-order fractions.
        wh = sp.sqrt(zeta**2 - 1)
        p1, p2 = -zeta + wh, -zeta - wh
        k1 = (c * p1 + d) / (p1 - p2)
        k2 = (c * p2 + d) / (p2 - p1)
        a1, a2 = sp.Symbol("a1", positive=True), sp.Symbol("a2", positive=True)
        f = _ilt(sp.Symbol("k1") / (s + a1) + sp.Symbol("k2") / (s + a2))
        return f.subs({sp.Symbol("k1"): k1, sp.Symbol("k2"): k2, a1: -p1, a2: -p2})
    raise ValueError(f"unknown regime {regime!r}")


def _ilt(expr: sp.Expr) -> sp.Expr:
    f = sp.inverse_laplace_transform(expr, s, theta)
    return f.subs(sp.Heaviside(theta), 1)


@cache
def partial_fractions() -> tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]:
    """Coefficients of the partial-fraction split of the bump's transfer.

    ``Z(s) = -(r**2/2) s / ((s**2 + r**2)(s**2 + 2 zeta s + 1))
    = (a s + b)/(s**2 + r**2) + (c s + d)/(s**2 + 2 zeta s + 1)``.

    Returns
    -------
    tuple
        ``(a, b, c, d)`` as rational functions of ``r`` and ``zeta``; their common
        denominator ``(1 - r**2)**2 + 4 zeta**2 r**2`` vanishes only at ``zeta = 0,
        r = 1``, the undamped resonance.
    """
    a, b, c, d = sp.symbols("a b c d")
    lhs = -(r**2 / 2) * s
    rhs = (a * s + b) * (s**2 + 2 * zeta * s + 1) + (c * s + d) * (s**2 + r**2)
    eqs = sp.Poly(sp.expand(rhs - lhs), s).all_coeffs()
    sol = sp.solve(eqs, [a, b, c, d], dict=True)[0]
    # Written over D = (1 - r**2)**2 + (2 zeta r)**2 unexpanded: its expanded form
    # r**4 - 2 r**2 + 1 + ... cancels in floating point next to the resonance.
    den = (1 - r**2) ** 2 + (2 * zeta * r) ** 2
    out = []
    for k in (a, b, c, d):
        num = sp.factor(sp.cancel(sol[k] * den))
        if sp.Poly(sp.denom(num), r, zeta).total_degree() != 0:
            raise AssertionError(f"partial fraction {k} is not a polynomial over D")
        out.append(num / den)
    return tuple(out)


def bump_transfer() -> sp.Expr:
    """Laplace transform ``Z(s)`` of the relative displacement during the bump."""
    ydd = sp.laplace_transform(base_input()["y_dd"], theta, s, noconds=True)
    return sp.simplify(-ydd / (s**2 + 2 * zeta * s + 1))


@cache
def bump_relative_displacement(regime: str) -> sp.Expr:
    """Relative displacement ``z(theta)`` during the bump from rest, in a regime.

    Parameters
    ----------
    regime : str
        One of :data:`BUMP_REGIMES`.

    Returns
    -------
    sympy.Expr
        ``z / hb`` as a function of ``theta = wn t``, ``r`` and ``zeta``.
    """
    if regime == "undamped_resonant":
        z_s = bump_transfer().subs({zeta: 0, r: 1})
        return sp.simplify(_ilt(sp.apart(z_s, s)))
    if regime not in FREE_REGIMES:
        raise ValueError(f"unknown regime {regime!r}")
    # Invert with placeholder coefficients, then substitute the partial fractions, so
    # that the transform's simplifications cannot expand their common denominator.
    pa, pb, pc, pd = sp.symbols("A B C D")
    z = _ilt((pa * s + pb) / (s**2 + r**2)) + _quadratic_inverse(pc, pd, regime)
    fixed = {"undamped": {zeta: 0}, "critical": {zeta: 1}}.get(regime, {})
    coeffs = {k: v.subs(fixed) for k, v in zip((pa, pb, pc, pd), partial_fractions(), strict=True)}
    z = z.subs(fixed).subs(coeffs)
    return z.replace(sp.exp, lambda arg: sp.exp(sp.cancel(arg)))


def resonance_denominator(regime: str) -> sp.Expr:
    """``D = (1 - r**2)**2 + (2 zeta r)**2`` as it appears in a regime's closed form."""
    den = (1 - r**2) ** 2 + (2 * zeta * r) ** 2
    return den.subs({"undamped": {zeta: 0}, "critical": {zeta: 1}}.get(regime, {}))


def modal_form(
    exprs: list[sp.Expr], keep: sp.Expr | None = None
) -> tuple[dict[sp.Symbol, sp.Expr], list[dict[tuple, sp.Expr]]]:
    """Split responses into shared time functions of ``theta`` and their coefficients.

    Every response here is a sum of products of ``cos``, ``sin`` and ``exp`` of
    multiples of ``theta`` (and powers of ``theta`` at the degenerate regimes) with
    coefficients in ``r`` and ``zeta`` only; the numeric kernels evaluate the
    coefficients once per parameter point and the time functions once per time.

    Returns
    -------
    atoms : dict
        Placeholder symbol ``f_i`` -> time function (``cos(r theta)``,
        ``exp(-zeta theta)``, ..., and ``theta`` itself last).
    terms : list of dict
        For each expression, monomial exponents over the placeholders -> coefficient
        (free of ``theta``).

    ``keep`` is a subexpression left as it is (not expanded) in the coefficients.
    """
    funcs: set[sp.Expr] = set()
    for e in exprs:
        funcs |= {f for f in e.atoms(sp.cos, sp.sin, sp.exp) if f.has(theta)}
    ordered = sorted(funcs, key=sp.default_sort_key)
    atoms = {sp.Symbol(f"f_{i}"): f for i, f in enumerate(ordered)}
    t_sym = sp.Symbol(f"f_{len(ordered)}")
    back = {f: k for k, f in atoms.items()}
    atoms[t_sym] = theta
    held = sp.Dummy("held")
    out = []
    for e in exprs:
        if keep is not None:
            e = e.xreplace({keep: held})
        replaced = sp.expand(e.xreplace(back).subs(theta, t_sym))
        poly = sp.Poly(replaced, *atoms)
        terms = {}
        for exps, coeff in poly.terms():
            if coeff.has(theta):
                raise AssertionError(f"coefficient depends on theta: {coeff}")
            terms[exps] = sp.factor(coeff).xreplace({held: keep}) if keep is not None else (
                sp.factor(coeff)
            )
        out.append(terms)
    return atoms, out


@cache
def free_displacement(regime: str) -> sp.Expr:
    """Free response ``z(theta)`` from ``z(0) = z0``, ``z'(0) = v0``, in a regime.

    ``Z(s) = (v0 + (s + 2 zeta) z0) / (s**2 + 2 zeta s + 1)``.
    """
    return _quadratic_inverse(z0, v0 + 2 * zeta * z0, regime)


def _derivatives(f: sp.Expr, n: int = 3) -> list[sp.Expr]:
    out = [f]
    for _ in range(n):
        out.append(sp.diff(out[-1], theta))
    return out


#: Order of the outputs of the bump kernels.
BUMP_OUTPUTS = ("z", "z_d", "z_dd", "z_ddd", "x", "x_d", "x_dd", "x_ddd")
#: Order of the outputs of the free-response kernels.
FREE_OUTPUTS = ("q", "q_d", "q_dd", "q_ddd")


@cache
def bump_response_theta(regime: str) -> dict[str, sp.Expr]:
    """As :func:`bump_response`, as functions of ``theta = wn t`` instead of ``tau``."""
    zs = _derivatives(bump_relative_displacement(regime))
    ys = list(base_input().values())
    if regime == "undamped_resonant":
        ys = [y.subs(r, 1) for y in ys]
    xs = [zi + yi for zi, yi in zip(zs, ys, strict=True)]
    return dict(zip(BUMP_OUTPUTS, zs + xs, strict=True))


@cache
def bump_response(regime: str) -> dict[str, sp.Expr]:
    """Relative and absolute response during the bump, as functions of ``tau = t/tp``.

    Returns
    -------
    dict
        Keys :data:`BUMP_OUTPUTS`: ``z/hb``, ``z'/(wn hb)``, ``z''/(wn**2 hb)``,
        ``z'''/(wn**3 hb)``, ``x/hb``, ``x'/(wn hb)``, ``x''/(wn**2 hb)``,
        ``x'''/(wn**3 hb)``, in terms of ``tau``, ``r`` and ``zeta`` (for the
        resonant regime ``r = 1``, ``zeta = 0``).
    """
    to_tau = {theta: 2 * sp.pi * tau / r}
    if regime == "undamped_resonant":
        to_tau = {theta: 2 * sp.pi * tau}
    return {k: v.subs(to_tau) for k, v in bump_response_theta(regime).items()}


@cache
def free_response(regime: str) -> dict[str, sp.Expr]:
    """Free response and its first three derivatives, as functions of ``theta``.

    Any linear combination of ``z`` and ``z'`` obeys the same homogeneous equation, so
    this gives every quantity after the bump: pass that quantity's value and slope at
    the start of the free motion as ``z0`` and ``v0``.
    """
    return dict(zip(FREE_OUTPUTS, _derivatives(free_displacement(regime)), strict=True))


@cache
def after_bump_response(regime: str) -> dict[str, sp.Expr]:
    """Response after the bump (``tau >= 1``) as closed forms in ``tau``, ``r``, ``zeta``.

    The free response from the state ``(z(tp), z'(tp))`` of :func:`bump_response`.
    The base is at rest after the bump, so ``x = z``.
    """
    if regime == "undamped_resonant":
        free_regime, rr = "undamped", 1
    else:
        free_regime, rr = regime, r
    bump = bump_response(regime)
    ic = {z0: bump["z"].subs(tau, 1), v0: bump["z_d"].subs(tau, 1)}
    t_after = {theta: 2 * sp.pi * (tau - 1) / rr}
    free = free_response(free_regime)
    out = {}
    for name, key in zip(("x", "x_d", "x_dd", "x_ddd"), FREE_OUTPUTS, strict=True):
        out[name] = free[key].subs(ic).subs(t_after)
    return out
