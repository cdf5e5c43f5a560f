"""SymPy expressions of the SDOF closed forms, for notebooks (needs SymPy).

The expressions are those ``symbolic/sdof.py`` derives, stored with the generated
kernels so that they are available wherever the package is installed::

    from suspension_ctrl.engine import expressions
    expr = expressions.bump("underdamped")["x_dd"]     # x''/(wn^2 hb) against tau = t/tp
    expressions.free("critical")["q"]                   # free response from (z0, v0)
    expressions.after_bump("underdamped")["x"]          # x/hb for tau >= 1
    s = expressions.symbols()                           # {"tau": tau, "r": r, ...}

Symbols: ``tau`` (t/tp), ``theta`` (wn t), ``r`` (w/wn), ``zeta``, ``z0``, ``v0``.
Importing this module imports SymPy; ``import suspension_ctrl`` does not.
"""

from __future__ import annotations

from functools import cache
from typing import TYPE_CHECKING

from suspension_ctrl._generated import sdof_expressions as _src
from suspension_ctrl.errors import ParameterError

if TYPE_CHECKING:
    import sympy

BUMP_REGIMES = tuple(_src.BUMP)
FREE_REGIMES = tuple(_src.FREE)


def _sympy():
    try:
        import sympy
    except ImportError:  # pragma: no cover - depends on the environment
        raise ImportError(
            "suspension_ctrl.engine.expressions needs SymPy: "
            "pip install 'suspension_ctrl[symbolic]'"
        ) from None
    return sympy


@cache
def _parse(text: str) -> sympy.Expr:
    sp = _sympy()
    return sp.parse_expr(text, local_dict=dict(vars(sp)), evaluate=False)


def symbols() -> dict[str, sympy.Symbol]:
    """The symbols of the expressions by name, with their assumptions.

    ``tau`` and ``theta`` are non-negative, ``r`` positive, ``zeta`` non-negative,
    ``z0`` and ``v0`` real; use these (not a bare ``sympy.Symbol("r")``) in ``subs``.
    """
    found: dict[str, sympy.Symbol] = {}
    for table in (_src.BUMP, _src.FREE):
        for exprs in table.values():
            for text in exprs.values():
                for sym in _parse(text).free_symbols:
                    found[sym.name] = sym
    return found


def bump(regime: str) -> dict[str, sympy.Expr]:
    """Response during the bump from rest, against ``tau = t/tp``.

    Parameters
    ----------
    regime : str
        ``undamped``, ``undamped_resonant``, ``underdamped``, ``critical`` or
        ``overdamped``.

    Returns
    -------
    dict of str to sympy.Expr
        ``z``, ``z_d``, ``z_dd``, ``z_ddd``, ``x``, ``x_d``, ``x_dd``, ``x_ddd``,
        normalised by ``hb``, ``wn hb``, ``wn**2 hb``, ``wn**3 hb``.
    """
    if regime not in _src.BUMP:
        raise ParameterError(f"`regime`: must be one of {', '.join(BUMP_REGIMES)}, got {regime!r}")
    return {k: _parse(v) for k, v in _src.BUMP[regime].items()}


def free(regime: str) -> dict[str, sympy.Expr]:
    """Free response ``q(theta)`` from ``q(0) = z0``, ``q'(0) = v0`` and three derivatives."""
    if regime not in _src.FREE:
        raise ParameterError(f"`regime`: must be one of {', '.join(FREE_REGIMES)}, got {regime!r}")
    return {k: _parse(v) for k, v in _src.FREE[regime].items()}


def after_bump(regime: str) -> dict[str, sympy.Expr]:
    """Response after the bump (``tau >= 1``): ``x``, ``x_d``, ``x_dd``, ``x_ddd``.

    The free response from the state at the bump's end; the base is at rest, so
    ``x = z``.
    """
    sp = _sympy()
    b = bump(regime)
    free_regime = "undamped" if regime == "undamped_resonant" else regime
    f = free(free_regime)
    sym = symbols()
    tau, theta, r = sym["tau"], sym["theta"], sym["r"]
    rr = 1 if regime == "undamped_resonant" else r
    ic = {sym["z0"]: b["z"].subs(tau, 1), sym["v0"]: b["z_d"].subs(tau, 1)}
    t_after = {theta: 2 * sp.pi * (tau - 1) / rr}
    keys = ("q", "q_d", "q_dd", "q_ddd")
    return {
        name: f[key].subs(ic).subs(t_after)
        for name, key in zip(("x", "x_d", "x_dd", "x_ddd"), keys, strict=True)
    }
