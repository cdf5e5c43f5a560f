"""Short- and long-bump laws for the SDOF's peak response, and where they hold.

The laws are expansions of the exact closed form, derived in
``symbolic/approximations.py`` (normalised: accelerations over ``wn**2 hb``,
displacements over ``hb``, ``r = w/wn = tn/tp``):

Short bump (``r >> 1``), during the bump, at ``tau = t/tp``::

    x''/(wn^2 hb) = zeta r sin(2 pi tau) + (1 - 4 zeta^2) sin^2(pi tau)
                    + 2 zeta (1 - 2 zeta^2)(sin(2 pi tau) - 2 pi tau) / r + O(1/r^2)

* ``"linear"`` (reference eq. 3.8): peak ``zeta r``;
* ``"two-term"`` (eq. 3.3-3.7): peak ``sqrt((zeta r)^2 + B^2) + |B|`` with
  ``B = (1 - 4 zeta^2)/2``; at ``zeta = 0`` it is the undamped law ``x'' = wn^2 hb
  sin^2(pi t/tp)``, peak ``wn^2 hb`` (eq. 5.5-5.7);
* ``"three-term"``: the maximum of the series including its ``1/r`` term.

Long bump (``r << 1``), near the bump's start, at ``theta = wn t``::

    x''/(wn^2 hb) = r^2 (1 - q2(theta))/2 + r^4 (-theta^2/4 + (1 - q4(theta))/2) + O(r^6)

with ``q2``, ``q4`` the free responses from ``(1, -2 zeta)`` and ``(1, 0)``: the
response to the jump ``w^2 hb/2`` of the versed sine's acceleration as the wheel
reaches the bump.

* ``"undamped"`` (reference eq. 3.9-3.12, derived with ``zeta = 0``): peak ``r^2``,
  i.e. ``w^2 hb``;
* ``"damped"``: peak ``(r^2/2)(1 - min q2)``; it falls from ``r^2`` at ``zeta = 0`` to
  the input's own ``r^2/2`` as ``zeta`` grows, so damping does matter for long bumps;
* ``"damped-next"``: with the ``r^4`` term at the same time; it improves on
  ``"damped"`` for ``zeta >= 0.1`` but not at ``zeta = 0``, where the undamped peak
  comes later in the bump than the series' region of validity.

Where each law holds, measured against the exact peaks over ``r`` in [0.01, 1000] and
``zeta`` in [0, 1.5] (:func:`validity_map`, :func:`validity_threshold`; the report
prints the full tables):

=================  =========================================================
law                within 5 % (1 % / 10 %)
=================  =========================================================
short/linear       zeta r >= 28.8 |1 - 4 zeta^2|/2 (116 / 15.5); zeta in
                   [0.05, 1.5] away from 1/2; never at zeta = 0
short/two-term     r >= 14 for zeta <= 1 (33.2 / 9.53); r >= 26.1 to 1.5
short/three-term   r >= 7.15 for zeta <= 1 (12.7 / 5.62); r >= 14 to 1.5
long/undamped      only for zeta <= 0.03 (r <= 0.049); 0.06 at 10 %
long/damped        r <= 0.178 at every zeta (0.0787 / 0.261)
long/damped-next   r <= 0.274 for zeta >= 0.1 (0.187 / 0.332); r <= 0.147
                   at every zeta
=================  =========================================================

The thesis's condition for eq. 3.8, ``zeta r >> |1 - 4 zeta^2|/2``, is thus "about 30
times" for 5 %. ``tests/test_approximations.py`` recomputes this table.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl._generated import approx_kernels as _ak
from suspension_ctrl.engine import closed_form
from suspension_ctrl.errors import ParameterError

if TYPE_CHECKING:
    import xarray as xr

SHORT_LAWS = ("linear", "two-term", "three-term")
LONG_LAWS = ("undamped", "damped", "damped-next")


def _inputs(ratio: object, zeta: object) -> tuple[np.ndarray, np.ndarray]:
    r = v.positive("ratio", ratio)
    z = v.nonnegative("zeta", zeta)
    return tuple(np.asarray(a, float) for a in v.broadcast(ratio=r, zeta=z))


def short_bump_acceleration(
    ratio: float, zeta: float, tau: np.ndarray, order: int = 0
) -> np.ndarray:
    """Short-bump approximation of ``x''/(wn^2 hb)`` during the bump.

    Parameters
    ----------
    ratio : float
        ``r = w/wn`` [-], > 0.
    zeta : float
        Damping ratio [-], >= 0.
    tau : array_like
        Times ``t/tp`` in [0, 1] (the argument order of
        :func:`suspension_ctrl.engine.closed_form.normalised_response`).
    order : int
        Lowest power of ``r`` kept: ``1`` keeps ``zeta r sin(2 pi tau)`` (eq. 3.8),
        ``0`` adds the constant-order term (eq. 3.3), ``-1`` adds the ``1/r`` term.

    Returns
    -------
    ndarray
        Normalised acceleration at ``tau``.
    """
    r = v.positive_scalar("ratio", ratio)
    z = v.nonnegative_scalar("zeta", zeta)
    tau = v.as_float_array("tau", tau)
    if np.any((tau < 0) | (tau > 1)):
        raise ParameterError("`tau`: the short-bump series holds during the bump, 0 <= tau <= 1")
    if order not in (1, 0, -1):
        raise ParameterError(f"`order`: must be 1, 0 or -1, got {order!r}")
    a1, a0, am1, *_ = _ak.short_bump_acceleration(tau, z)
    out = r * a1 + (a0 if order <= 0 else 0.0)
    if order <= -1:
        out = out + am1 / r
    return out


def _three_term_peak(r: np.ndarray, zeta: np.ndarray, n: int = 256) -> np.ndarray:
    """Maximum over the bump of ``|r a1 + a0 + a_1/r|``: grid, then Newton on the slope."""
    taus = np.linspace(0.0, 1.0, n + 1)
    rr, zz = r[:, None], zeta[:, None]
    a1, a0, am1, *_ = _ak.short_bump_acceleration(taus[None, :], zz)
    f = np.abs(rr * a1 + a0 + am1 / rr)
    j = np.argmax(f, axis=1)
    t = taus[j]
    best = f[np.arange(r.size), j]
    lo, hi = taus[np.maximum(j - 1, 0)], taus[np.minimum(j + 1, n)]
    h = 1e-6
    for _ in range(8):  # Newton on the slope, by central differences of the slope
        def slope(x):
            c1, c0, cm1, d1, d0, dm1 = _ak.short_bump_acceleration(x, zeta)
            val = r * c1 + c0 + cm1 / r
            return np.sign(val) * (r * d1 + d0 + dm1 / r)

        g = slope(t)
        dg = (slope(t + h) - slope(t - h)) / (2 * h)
        with np.errstate(divide="ignore", invalid="ignore"):
            step = np.where(dg != 0, g / dg, 0.0)
        t = np.clip(t - step, lo, hi)
    a1, a0, am1, *_ = _ak.short_bump_acceleration(t, zeta)
    return np.maximum(best, np.abs(r * a1 + a0 + am1 / r))


def short_bump_peak_acceleration(
    ratio: float | np.ndarray, zeta: float | np.ndarray, law: str = "two-term"
) -> np.ndarray:
    """Short-bump law for the peak acceleration ``max |x''| / (wn^2 hb)``.

    Parameters
    ----------
    ratio : array_like
        ``r = w/wn = tn/tp`` [-], > 0.
    zeta : array_like
        Damping ratio [-], >= 0.
    law : str
        ``"linear"`` (``zeta r``, eq. 3.8), ``"two-term"`` (eq. 3.3-3.7) or
        ``"three-term"`` (with the ``1/r`` term); see the module docstring for where
        each holds.

    Returns
    -------
    ndarray
        Approximate normalised peak acceleration, shaped like the broadcast inputs.
    """
    r, z = _inputs(ratio, zeta)
    if law == "linear":
        return z * r
    if law == "two-term":
        b = 0.5 * (1.0 - 4.0 * z**2)
        return np.sqrt((z * r) ** 2 + b**2) + np.abs(b)
    if law == "three-term":
        shape = r.shape
        return _three_term_peak(r.ravel(), z.ravel()).reshape(shape)
    raise ParameterError(f"`law`: must be one of {', '.join(SHORT_LAWS)}, got {law!r}")


def _free_minimum(
    q0: np.ndarray, v0: np.ndarray, zeta: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Time and value of the first minimum of the free response from ``(q0 > 0, v0 <= 0)``.

    Where ``v0 = 0`` the start is itself stationary and the minimum is the next
    extremum; where the response decays without a minimum the value is its limit 0 and
    the time ``inf``.
    """
    q0, v0, zeta = (np.asarray(a, float) for a in np.broadcast_arrays(q0, v0, zeta))
    th = closed_form.free_first_extremum(q0, v0, zeta)
    osc = zeta < 1
    # a start that is itself stationary (v0 = 0, or so small that the first extremum
    # rounds to theta = 0, where q = q0 is the maximum): the minimum is the next one
    at_start = th < 1e-12
    wd = np.sqrt(np.where(osc, 1 - zeta**2, 1.0))
    th = np.where(at_start & osc, th + np.pi / wd, th)
    th = np.where(at_start & ~osc, np.inf, th)
    finite = np.isfinite(th)
    val = np.zeros(zeta.shape)
    if finite.any():
        val[finite] = closed_form.free_eval(th[finite], q0[finite], v0[finite], zeta[finite])[0]
    return th, val


def long_bump_peak_acceleration(
    ratio: float | np.ndarray, zeta: float | np.ndarray, law: str = "damped"
) -> np.ndarray:
    """Long-bump law for the peak acceleration ``max |x''| / (wn^2 hb)``.

    Parameters
    ----------
    ratio : array_like
        ``r = w/wn = tn/tp`` [-], > 0.
    zeta : array_like
        Damping ratio [-], >= 0.
    law : str
        ``"undamped"`` (``r^2``, eq. 3.12), ``"damped"`` (``(r^2/2)(1 - min q2)``) or
        ``"damped-next"`` (with the ``r^4`` term); see the module docstring.

    Returns
    -------
    ndarray
        Approximate normalised peak acceleration.
    """
    r, z = _inputs(ratio, zeta)
    if law == "undamped":
        return r**2
    if law not in LONG_LAWS:
        raise ParameterError(f"`law`: must be one of {', '.join(LONG_LAWS)}, got {law!r}")
    zf = z.ravel()
    th, q2 = _free_minimum(np.ones_like(zf), -2.0 * zf, zf)
    f2 = 0.5 * (1.0 - q2)
    out = r.ravel() ** 2 * f2
    if law == "damped-next":
        q4 = closed_form.free_eval(th, np.ones_like(zf), np.zeros_like(zf), zf)[0]
        f4 = -(th**2) / 4 + 0.5 * (1.0 - q4)
        out = out + r.ravel() ** 4 * f4
    return out.reshape(r.shape)


def long_bump_coefficient(zeta: float | np.ndarray) -> np.ndarray:
    """``lim peak x''/(w^2 hb)`` as ``r -> 0``: ``(1 - min q2)/2``, from 1 (undamped) to 1/2.

    The long-bump peak acceleration is this times ``r^2`` (over ``wn^2 hb``), i.e. this
    times ``w^2 hb``.
    """
    z = np.atleast_1d(v.nonnegative("zeta", zeta)).astype(float)
    _, q2 = _free_minimum(np.ones_like(z), -2.0 * z, z)
    out = 0.5 * (1.0 - q2)
    return out if np.ndim(zeta) else float(out[0])


def short_bump_peak_displacement(
    ratio: float | np.ndarray, zeta: float | np.ndarray
) -> np.ndarray:
    """Short-bump law for ``max |x| / hb``: the free motion from the end state.

    The bump leaves the mass at ``x = 2 pi zeta hb / r`` moving at
    ``x' = pi (1 - 4 zeta^2) wn hb / r``; the peak is that free motion's largest
    excursion, ``pi / r`` at ``zeta = 0``.
    """
    r, z = _inputs(ratio, zeta)
    q0, v0 = (np.broadcast_to(a, r.shape) for a in _ak.short_bump_end_state(r, z))
    q0, v0, zf = q0.ravel(), v0.ravel(), z.ravel()
    th = closed_form.free_first_extremum(q0, v0, zf)
    q1 = np.zeros_like(q0)
    finite = np.isfinite(th)
    q1[finite] = closed_form.free_eval(th[finite], q0[finite], v0[finite], zf[finite])[0]
    return np.maximum(np.abs(q0), np.abs(q1)).reshape(r.shape)


def long_bump_peak_relative_displacement(
    ratio: float | np.ndarray, zeta: float | np.ndarray
) -> np.ndarray:
    """Long-bump law for ``max |z| / hb``: ``(r^2/2)(1 - min q)``, ``q`` free from ``(1, 0)``.

    The overshoot of the spring's static deflection under the jump of the base
    acceleration; ``r^2`` at ``zeta = 0``, ``r^2/2`` for ``zeta >= 1``.
    """
    r, z = _inputs(ratio, zeta)
    zf = z.ravel()
    _, qmin = _free_minimum(np.ones_like(zf), np.zeros_like(zf), zf)
    return (0.5 * r.ravel() ** 2 * (1.0 - qmin)).reshape(r.shape)


def peaks(
    ratio: float | np.ndarray, zeta: float | np.ndarray, method: str
) -> dict[str, np.ndarray]:
    """Approximate peaks by ``method`` ``"short-bump"`` or ``"long-bump"``.

    Returns the keys ``acceleration`` (two-term short law; damped long law),
    ``displacement`` and ``relative_displacement``, normalised like
    :func:`suspension_ctrl.engine.closed_form.normalised_peaks`.
    """
    r, z = _inputs(ratio, zeta)
    if method == "short-bump":
        disp = short_bump_peak_displacement(r, z)
        return {
            "acceleration": short_bump_peak_acceleration(r, z, "two-term"),
            "displacement": disp,
            "relative_displacement": np.maximum(1.0, disp),
        }
    if method == "long-bump":
        return {
            "acceleration": long_bump_peak_acceleration(r, z, "damped"),
            "displacement": np.ones(r.shape),
            "relative_displacement": long_bump_peak_relative_displacement(r, z),
        }
    raise ParameterError(f"`method`: must be short-bump or long-bump, got {method!r}")


def approximate_kernel(ratio: np.ndarray, zeta: np.ndarray, method: str) -> dict[str, np.ndarray]:
    """Sweep kernel: :func:`peaks` by ``method`` as ``peak_<q>`` columns."""
    return {f"peak_{q}": np.asarray(val, float) for q, val in peaks(ratio, zeta, method).items()}


#: All laws of the peak acceleration, by name.
LAWS = {
    **{f"short/{k}": (lambda r, z, k=k: short_bump_peak_acceleration(r, z, k)) for k in SHORT_LAWS},
    **{f"long/{k}": (lambda r, z, k=k: long_bump_peak_acceleration(r, z, k)) for k in LONG_LAWS},
}


def validity_map(
    ratio: Sequence[float] | np.ndarray | None = None,
    zeta: Sequence[float] | np.ndarray | None = None,
    laws: Sequence[str] = tuple(LAWS),
) -> xr.Dataset:
    """Relative error of each peak-acceleration law against the exact peak.

    Parameters
    ----------
    ratio : array_like, optional
        Frequency ratios; default 241 log-spaced in [0.01, 1000].
    zeta : array_like, optional
        Damping ratios; default 0 to 1.5 in steps of 0.01.
    laws : sequence of str
        Names in :data:`LAWS` (``short/linear``, ``short/two-term``,
        ``short/three-term``, ``long/undamped``, ``long/damped``, ``long/damped-next``).

    Returns
    -------
    xarray.Dataset
        ``exact`` peak and, per law, ``error_<law>`` = ``law/exact - 1`` on the grid
        (dimensions ``ratio``, ``zeta``).
    """
    import xarray as xr

    if ratio is None:
        r = np.geomspace(0.01, 1000, 241)
    else:
        r = np.atleast_1d(v.positive("ratio", ratio))
    z = np.round(np.arange(0, 1.5001, 0.01), 10) if zeta is None else np.atleast_1d(
        v.nonnegative("zeta", zeta)
    )
    rr, zz = np.meshgrid(r, z, indexing="ij")
    ex = closed_form.normalised_peaks(rr, zz, ["acceleration"])["acceleration"].peak
    data = {"exact": (("ratio", "zeta"), ex)}
    for law in laws:
        if law not in LAWS:
            raise ParameterError(f"`laws`: unknown law {law!r}; choose from {', '.join(LAWS)}")
        data[f"error_{law.replace('/', '_').replace('-', '_')}"] = (
            ("ratio", "zeta"), LAWS[law](rr, zz) / ex - 1.0
        )
    return xr.Dataset(data, coords={"ratio": r, "zeta": z})


def validity_threshold(
    error: np.ndarray, ratio: np.ndarray, tolerance: float, side: str
) -> np.ndarray:
    """Per column (``zeta``), the ``ratio`` from which a law stays within ``tolerance``.

    Parameters
    ----------
    error : ndarray
        Relative errors, shape ``(n_ratio, n_zeta)``.
    ratio : ndarray
        Increasing ratios, shape ``(n_ratio,)``.
    tolerance : float
        Bound on ``|error|`` (e.g. 0.05).
    side : str
        ``"above"`` (short-bump laws: within tolerance for every ``r >=`` the result)
        or ``"below"`` (long-bump laws: for every ``r <=`` the result).

    Returns
    -------
    ndarray
        One ratio per column; ``nan`` where the law is never within tolerance at the
        grid's end.
    """
    error = np.asarray(error, float)
    ratio = np.asarray(ratio, float)
    if error.ndim != 2 or ratio.ndim != 1 or error.shape[0] != ratio.size:
        raise ParameterError(
            f"`error`, `ratio`: need shapes (n, m) and (n,), got {error.shape} and {ratio.shape}"
        )
    ok = np.abs(error) <= tolerance
    if side == "below":
        ok, ratio = ok[::-1], ratio[::-1]
    elif side != "above":
        raise ParameterError(f"`side`: must be 'above' or 'below', got {side!r}")
    # the first index from which ok holds to the end of the grid
    tail = np.flip(np.logical_and.accumulate(np.flip(ok, axis=0), axis=0), axis=0)
    out = np.full(ok.shape[1], np.nan)
    has = tail.any(axis=0)
    first = np.argmax(tail, axis=0)
    out[has] = ratio[first[has]]
    return out


def validity_summary(vm: xr.Dataset | None = None) -> dict[str, dict[float, str]]:
    """Where each law holds within 1 %, 5 % and 10 %, as sentences with the numbers.

    Parameters
    ----------
    vm : xarray.Dataset, optional
        A :func:`validity_map`; computed on the default grid if omitted.

    Returns
    -------
    dict
        ``{law: {tolerance: statement}}``.
    """
    if vm is None:
        vm = validity_map()
    r, z = vm["ratio"].values, vm["zeta"].values
    out: dict[str, dict[float, str]] = {}
    for law in LAWS:
        key = "error_" + law.replace("/", "_").replace("-", "_")
        if key not in vm:
            continue
        err = vm[key].values
        out[law] = {}
        for tol in (0.01, 0.05, 0.10):
            pct = f"{100 * tol:g} %"
            if law == "short/linear":
                th = validity_threshold(err, r, tol, "above")
                sel = (z >= 0.05) & (np.abs(z - 0.5) >= 0.1)
                big_b = np.abs(1 - 4 * z[sel] ** 2) / 2
                x = np.nanmax(th[sel] * z[sel] / big_b)
                out[law][tol] = (
                    f"within {pct} where zeta r >= {x:.3g} abs(1 - 4 zeta^2)/2 "
                    "(zeta in [0.05, 1.5], 0.1 or more from 1/2); never at zeta = 0"
                )
            elif law.startswith("short/"):
                th = validity_threshold(err, r, tol, "above")
                low = z <= 1.0
                out[law][tol] = (
                    f"within {pct} for r >= {np.nanmax(th[low]):.3g} at every zeta <= 1 "
                    f"(r >= {np.nanmax(th):.3g} up to zeta = {z[-1]:g})"
                )
            elif law == "long/undamped":
                th = validity_threshold(err, r, tol, "below")
                ok = np.flatnonzero(np.isfinite(th))
                zmax = z[ok].max() if ok.size else float("nan")
                out[law][tol] = (
                    f"within {pct} only for zeta <= {zmax:.2g} (r <= {np.nanmin(th[ok]):.3g});"
                    " damping lowers the long-bump peak"
                )
            else:
                th = validity_threshold(err, r, tol, "below")
                out[law][tol] = (
                    f"within {pct} for r <= {np.nanmin(th):.3g} at every zeta "
                    f"(r <= {np.nanmin(th[z >= 0.1]):.3g} for zeta >= 0.1)"
                )
    return out
