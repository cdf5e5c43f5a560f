"""The half car's equations of motion from its Lagrangian (check of the numeric model).

Generalised coordinates ``q = (z, theta, xf, xr)``: body bounce at the centre of mass
(up positive), pitch (nose up positive, so the body point above the front axle, ``a``
ahead of the centre of mass, is at ``z + a theta`` and the one above the rear axle,
``b`` behind, at ``z - b theta``), and the two unsprung masses. Road ``yf``, ``yr``
under the wheels; tension forces ``f_front``, ``f_rear`` of two extra dampers across the
suspensions (positive pulling body and wheel together), entering through their virtual
work ``-f delta(travel)``.

    T = (m z'^2 + Iy theta'^2 + muf xf'^2 + mur xr'^2) / 2
    V = (ksf df^2 + ksr dr^2 + ktf (xf - yf)^2 + ktr (xr - yr)^2) / 2
    R = (csf df'^2 + csr dr'^2) / 2,        df = z + a theta - xf,  dr = z - b theta - xr

    d/dt dT/dq' - dT/dq + dV/dq + dR/dq' = Q

The state is ``(z, z', theta, theta', xf, xf', xr, xr')`` and the outputs those of
:data:`suspension_ctrl.models.half_car.HC_OUTPUTS`, each written from its definition.
"""

from __future__ import annotations

from functools import cache

import sympy as sp

t = sp.Symbol("t", real=True)
m, iy, a, b = sp.symbols("m I_y a b", positive=True)
muf, mur, ksf, ksr, ktf, ktr = sp.symbols("mu_f mu_r k_sf k_sr k_tf k_tr", positive=True)
csf, csr = sp.symbols("c_sf c_sr", nonnegative=True)
yf, yr, ff, fr = sp.symbols("y_f y_r f_front f_rear", real=True)

#: Parameter symbols by the names of :func:`values`.
PARAMETERS = {"m": m, "Iy": iy, "a": a, "b": b, "muf": muf, "mur": mur, "ksf": ksf,
              "ksr": ksr, "csf": csf, "csr": csr, "ktf": ktf, "ktr": ktr}
INPUTS = (yf, yr, ff, fr)


@cache
def equations() -> dict:
    """The accelerations and the matrices, symbolically.

    Returns
    -------
    dict
        ``q`` (coordinates as functions of ``t``), ``acc`` (``q''`` solved), and ``A``,
        ``B``, ``C``, ``D`` (SymPy matrices over the state, the inputs ``yf, yr,
        f_front, f_rear`` and the outputs).
    """
    z, th, xf, xr = (sp.Function(n, real=True)(t) for n in ("z", "theta", "x_f", "x_r"))
    q = [z, th, xf, xr]
    qd = [sp.diff(c, t) for c in q]
    df = z + a * th - xf
    dr = z - b * th - xr
    kinetic = (m * qd[0] ** 2 + iy * qd[1] ** 2 + muf * qd[2] ** 2 + mur * qd[3] ** 2) / 2
    potential = (ksf * df**2 + ksr * dr**2 + ktf * (xf - yf) ** 2 + ktr * (xr - yr) ** 2) / 2
    rayleigh = (csf * sp.diff(df, t) ** 2 + csr * sp.diff(dr, t) ** 2) / 2
    virtual_work = -ff * df - fr * dr  # coefficients of delta q give Q
    lag = kinetic - potential
    eqs = []
    for c, cd in zip(q, qd, strict=True):
        eqs.append(sp.diff(sp.diff(lag, cd), t) - sp.diff(lag, c) + sp.diff(rayleigh, cd)
                   - sp.diff(virtual_work, c))
    qdd = [sp.diff(c, t, 2) for c in q]
    sol = sp.solve(eqs, qdd, dict=True)[0]
    # plain symbols for the state
    names = ("z", "z_dot", "theta", "theta_dot", "xf", "xf_dot", "xr", "xr_dot")
    xs = sp.symbols(names, real=True)
    plain = {}
    for i in range(4):
        plain[qd[i]] = xs[2 * i + 1]
    for i in range(4):
        plain[q[i]] = xs[2 * i]

    def flat(expr):
        return sp.expand(expr.subs(plain))

    acc = [flat(sol[c]) for c in qdd]
    rates = []
    for i in range(4):
        rates += [xs[2 * i + 1], acc[i]]
    x_f = xs[4]
    x_r = xs[6]
    outputs = [
        acc[0], acc[1],
        acc[0] + a * acc[1], acc[0] - b * acc[1],
        acc[2], acc[3],
        flat(df), flat(dr),
        ktf * (yf - x_f), ktr * (yr - x_r),
    ]
    state = sp.Matrix(xs)
    inputs = sp.Matrix(INPUTS)
    f = sp.Matrix(rates)
    g = sp.Matrix(outputs)
    return {"q": q, "acc": acc, "states": xs,
            "A": f.jacobian(state), "B": f.jacobian(inputs),
            "C": g.jacobian(state), "D": g.jacobian(inputs)}


@cache
def _numeric():
    eq = equations()
    syms = list(PARAMETERS.values())
    return {k: sp.lambdify(syms, eq[k], "numpy") for k in ("A", "B", "C", "D")}


def values(**params: float):
    """Numeric ``(A, B, C, D)`` at the parameters named as in :data:`PARAMETERS`."""
    import numpy as np

    fn = _numeric()
    args = [float(params[k]) for k in PARAMETERS]
    return tuple(np.array(fn[k](*args), dtype=float) for k in ("A", "B", "C", "D"))
