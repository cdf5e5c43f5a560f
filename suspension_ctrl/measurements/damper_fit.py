"""Fit a continuous piece-wise linear force-velocity curve to damper test data.

A damper rig measures the force ``F`` [N] against the relative velocity ``v`` [m/s].
:func:`fit_piecewise_linear` fits the model of
:class:`~suspension_ctrl.hybrid.dampers.PiecewiseLinearDamper`: continuous, zero at
``v = 0``, with a fixed breakpoint at ``v = 0`` (the jounce/rebound boundary) and
``regions_per_side - 1`` free breakpoints on each side of it.

Method. For given breakpoints the force is linear in the slopes: on the rebound side
``f(v) = sum_k c_k (clip(v, b_k, b_{k+1}) - b_k)`` (the integral of the slope from 0 to
``v``), and the mirror image on the jounce side. The slopes are therefore found by linear
least squares, and the free breakpoints by nonlinear least squares on the breakpoints
alone (variable projection, Kaufman's Jacobian) with :func:`scipy.optimize.least_squares`,
started from the best few points of a grid of quantiles of ``|v|``. Each side's slopes
and breakpoints only affect the samples on that side, so the two sides are fitted
independently; the standard errors come from the Jacobian of the full model at the
optimum, ``sigma^2 (J^T J)^-1`` with ``sigma^2 = RSS / (n - p)``.

Example
-------
>>> import numpy as np
>>> from suspension_ctrl.hybrid.dampers import PiecewiseLinearDamper
>>> v = np.linspace(-0.6, 0.8, 1401)
>>> f = PiecewiseLinearDamper.thesis_fitted().characteristic()["after"].force(v)
>>> fit = fit_piecewise_linear(v, f)
>>> [round(b, 6) for b in fit.in_rig_units()["breakpoints"]]
[-120.0, 0.0, 170.0]
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from itertools import combinations
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from suspension_ctrl.hybrid.dampers import PiecewiseLinearDamper

#: Fewest samples allowed in any velocity region of a fit.
MIN_SAMPLES_PER_REGION = 5

# Largest number of breakpoint combinations scanned for starting points, per side.
_MAX_GRID_COMBINATIONS = 300
# Number of grid points from which least_squares is started, per side.
_N_STARTS = 3
# The RSS entering the BIC is at least n (_RSS_FLOOR rms(F))^2, so that fits exact to
# rounding compare by their number of parameters alone.
_RSS_FLOOR = 1e-10


@dataclass(frozen=True)
class DamperFit:
    """A continuous piece-wise linear force-velocity curve fitted to damper data.

    Attributes
    ----------
    breakpoints : tuple of float
        Ascending breakpoints [m/s], including the fixed ``0.0``.
    coefficients : tuple of float
        Slope of each region [N s/m], from the most negative velocity to the most
        positive (``len(breakpoints) + 1`` values).
    breakpoint_stderr : tuple of float
        Standard error of each breakpoint [m/s]; ``0.0`` for the fixed zero, ``nan`` for a
        breakpoint the data cannot locate (equal slopes either side of it).
    coefficient_stderr : tuple of float
        Standard error of each coefficient [N s/m].
    rms_residual : float
        Root-mean-square residual force [N] (weighted, weights scaled to mean 1).
    r_squared : float
        Coefficient of determination ``1 - RSS / TSS`` [-] (TSS about the mean force).
    residual_std : float
        Residual standard deviation ``sqrt(RSS / (n - p))`` [N], ``p`` the number of
        fitted parameters.
    n_samples : int
        Number of samples used (those with positive weight).
    regions_per_side : int
        Number of velocity regions on each side of zero.
    criterion : dict of int to float
        BIC ``n ln(RSS/n) + p ln(n)`` of each candidate ``regions_per_side``; filled only
        by ``regions_per_side="auto"``, empty otherwise.
    """

    breakpoints: tuple[float, ...]
    coefficients: tuple[float, ...]
    breakpoint_stderr: tuple[float, ...]
    coefficient_stderr: tuple[float, ...]
    rms_residual: float
    r_squared: float
    residual_std: float
    n_samples: int
    regions_per_side: int
    criterion: dict[int, float] = field(default_factory=dict)

    @property
    def damper(self) -> PiecewiseLinearDamper:
        """The fitted curve as a :class:`~suspension_ctrl.hybrid.dampers.PiecewiseLinearDamper`
        (SI units); raises :class:`~suspension_ctrl.errors.ParameterError` if a fitted
        coefficient is negative."""
        from suspension_ctrl.hybrid.dampers import PiecewiseLinearDamper

        return PiecewiseLinearDamper(self.breakpoints, self.coefficients)

    def force(self, velocity: Any) -> Any:
        """Force of the fitted curve.

        Parameters
        ----------
        velocity : float or array_like
            Relative velocity [m/s].

        Returns
        -------
        float or ndarray
            Force [N], of the shape of ``velocity``.
        """
        vel = v.as_float_array("velocity", velocity)
        out = _curve(np.asarray(self.breakpoints), np.asarray(self.coefficients), vel)
        return float(out) if out.ndim == 0 else out

    def in_rig_units(self) -> dict[str, Any]:
        """The fit in a rig's units (mm/s, N s/mm) as plain, JSON-ready values.

        Returns
        -------
        dict
            ``breakpoints`` [mm/s], ``coefficients`` [N s/mm], their standard errors
            ``breakpoint_stderr`` [mm/s] and ``coefficient_stderr`` [N s/mm], ``units``,
            ``rms_residual`` and ``residual_std`` [N], ``r_squared`` [-],
            ``regions_per_side`` and ``n_samples``.
        """
        return {
            "breakpoints": [float(b) * 1e3 for b in self.breakpoints],
            "coefficients": [float(c) * 1e-3 for c in self.coefficients],
            "breakpoint_stderr": [float(s) * 1e3 for s in self.breakpoint_stderr],
            "coefficient_stderr": [float(s) * 1e-3 for s in self.coefficient_stderr],
            "units": {"velocity": "mm/s", "coefficient": "N s/mm"},
            "rms_residual": float(self.rms_residual),
            "residual_std": float(self.residual_std),
            "r_squared": float(self.r_squared),
            "regions_per_side": int(self.regions_per_side),
            "n_samples": int(self.n_samples),
        }

    def plot(self, velocity: Any = None, force: Any = None, ax: Axes | None = None) -> Axes:
        """Plot the fitted curve, its breakpoints and (if given) the data.

        Parameters
        ----------
        velocity : array_like, optional
            Measured relative velocity [m/s], drawn as small grey points with ``force``.
        force : array_like, optional
            Measured force [N], of the length of ``velocity``.
        ax : matplotlib Axes, optional
            Axes to draw into; a new figure by default.

        Returns
        -------
        matplotlib Axes
            The axes, velocity in mm/s and force in N.
        """
        if (velocity is None) != (force is None):
            raise ParameterError("`force`: give both `velocity` and `force`, or neither")
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
        b = np.asarray(self.breakpoints)
        if velocity is not None:
            vel, frc = _data(velocity, force)
            ax.plot(vel * 1e3, frc, ".", color="0.6", markersize=2, label="data")
            lo, hi = float(vel.min()), float(vel.max())
        else:
            span = max(float(np.max(np.abs(b))), 0.05)
            lo, hi = -1.5 * span, 1.5 * span
        grid = np.union1d(np.linspace(lo, hi, 401), b[(b > lo) & (b < hi)])
        ax.plot(grid * 1e3, self.force(grid), "-", color="C0", label="fit")
        ax.plot(b * 1e3, self.force(b), "o", color="C3", label="breakpoints")
        for x in b:
            ax.axvline(x * 1e3, color="C3", linewidth=0.6, linestyle=":")
        ax.set_xlabel("relative velocity [mm/s]")
        ax.set_ylabel("force [N]")
        ax.legend(loc="best")
        return ax


def fit_piecewise_linear(
    velocity: Any,
    force: Any,
    regions_per_side: int | str = 2,
    *,
    max_regions_per_side: int = 4,
    weights: Any = None,
) -> DamperFit:
    """Fit a continuous piece-wise linear force-velocity curve through the origin.

    The curve has a fixed breakpoint at ``v = 0`` and ``regions_per_side - 1`` free
    breakpoints on each side, so ``2 regions_per_side`` slopes (``regions_per_side = 2``
    is the four-region damper of the reference study, eq. 4.4). Slopes are found by
    linear least squares for given breakpoints, and the breakpoints by nonlinear least
    squares (variable projection), started from the best points of a grid of quantiles of
    ``|v|`` on each side. Every region keeps at least :data:`MIN_SAMPLES_PER_REGION`
    samples. The slopes are not constrained to be >= 0.

    Parameters
    ----------
    velocity : array_like, shape (n,)
        Relative velocity across the damper [m/s]: jounce ``v < 0``, rebound ``v > 0``.
    force : array_like, shape (n,)
        Measured damper force [N] at each velocity.
    regions_per_side : int or "auto"
        Number of velocity regions on each side of zero (>= 1), or ``"auto"`` to fit
        ``1 .. max_regions_per_side`` and keep the one of least BIC
        ``n ln(RSS/n) + p ln(n)`` (``p`` slopes plus free breakpoints) among those whose
        slopes are all >= 0; counts the data cannot support (too few samples per region)
        are left out. Default 2.
    max_regions_per_side : int
        Largest count tried by ``"auto"`` (>= 1); default 4.
    weights : array_like, shape (n,), optional
        Non-negative weight of each sample's squared residual [1/N^2, any scale], e.g. the
        inverse force variance; samples of zero weight are dropped. Default: all equal.

    Returns
    -------
    DamperFit
        Breakpoints [m/s], coefficients [N s/m], their standard errors and the
        goodness of fit. The standard errors treat the residuals as independent noise:
        a systematic misfit (the hysteresis loops of a rig test, say) biases the
        estimates by more than they show.

    Raises
    ------
    ParameterError
        Mismatched lengths or non-finite values, a side of zero without data, too few
        samples for the number of regions, or a bad ``regions_per_side``.
    """
    vel, frc = _data(velocity, force)
    if weights is None:
        w = np.ones_like(vel)
    else:
        w = np.atleast_1d(v.nonnegative("weights", weights))
        if w.ndim != 1 or w.size != vel.size:
            raise ParameterError(
                f"`weights`: must be 1-D with the length of `velocity` ({vel.size}), "
                f"got shape {w.shape}"
            )
        if not np.any(w > 0):
            raise ParameterError("`weights`: at least one weight must be > 0, got all zero")
    keep = w > 0
    vel, frc, w = vel[keep], frc[keep], w[keep] / np.mean(w[keep])
    max_r = v.integer("max_regions_per_side", max_regions_per_side, 1)
    auto = isinstance(regions_per_side, str) and regions_per_side == "auto"
    if not auto:
        if isinstance(regions_per_side, str):
            raise ParameterError(
                f"`regions_per_side`: must be a positive integer or 'auto', got "
                f"{regions_per_side!r}"
            )
        regions = v.integer("regions_per_side", regions_per_side, 1)
        _check_samples(vel, regions)
        return _fit(vel, frc, w, regions)

    _check_samples(vel, 1)
    fits: dict[int, DamperFit] = {}
    criterion: dict[int, float] = {}
    n = vel.size
    floor = n * (_RSS_FLOOR * math.sqrt(float(np.sum(w * frc**2)) / n)) ** 2
    for regions in range(1, max_r + 1):
        try:
            _check_samples(vel, regions)
        except ParameterError:
            break
        fit = _fit(vel, frc, w, regions)
        rss = max(n * fit.rms_residual**2, floor)
        criterion[regions] = n * math.log(rss / n) + _n_params(regions) * math.log(n)
        fits[regions] = fit
    # a damper dissipates: fits with a negative slope (over-fitted regions) are not chosen
    physical = [k for k in criterion if min(fits[k].coefficients) >= 0] or list(criterion)
    best = min(physical, key=criterion.__getitem__)
    return replace(fits[best], criterion=criterion)


# --------------------------------------------------------------------------- checks
def _data(velocity: Any, force: Any) -> tuple[np.ndarray, np.ndarray]:
    vel = np.atleast_1d(v.as_float_array("velocity", velocity))
    frc = np.atleast_1d(v.as_float_array("force", force))
    if vel.ndim != 1:
        raise ParameterError(f"`velocity`: must be a 1-D array, got shape {vel.shape}")
    if frc.ndim != 1 or frc.size != vel.size:
        raise ParameterError(
            f"`force`: must be 1-D with the length of `velocity` ({vel.size}), "
            f"got shape {frc.shape}"
        )
    return vel, frc



def _n_params(regions: int) -> int:
    """Slopes plus free breakpoints of a fit with ``regions`` regions per side."""
    return 2 * regions + 2 * (regions - 1)


def _check_samples(vel: np.ndarray, regions: int) -> None:
    need = regions * MIN_SAMPLES_PER_REGION
    for name, u in (("jounce (v < 0)", -vel[vel < 0]), ("rebound (v > 0)", vel[vel > 0])):
        if u.size == 0:
            raise ParameterError(
                f"`velocity`: no samples on the {name} side of zero; both sides are needed"
            )
        if u.size < need:
            raise ParameterError(
                f"`velocity`: {u.size} samples on the {name} side, need at least {need} for "
                f"{regions} regions per side ({MIN_SAMPLES_PER_REGION} per region)"
            )
        if regions > 1:
            us = np.sort(u)
            lo, hi = us[MIN_SAMPLES_PER_REGION - 1], us[u.size - MIN_SAMPLES_PER_REGION]
            if not lo < hi:
                raise ParameterError(
                    f"`velocity`: too few distinct velocities on the {name} side to place "
                    f"{regions - 1} breakpoint(s) there"
                )


# --------------------------------------------------------------------------- model
def _curve(breakpoints: np.ndarray, slopes: np.ndarray, vel: np.ndarray) -> np.ndarray:
    """``f(v) = integral of the slope from 0 to v`` for the regions between breakpoints."""
    lo = np.concatenate([[-np.inf], breakpoints])
    hi = np.concatenate([breakpoints, [np.inf]])
    x = np.asarray(vel, float)[..., None]
    return np.sum(slopes * (np.clip(x, lo, hi) - np.clip(0.0, lo, hi)), axis=-1)


def _basis(u: np.ndarray, beta: np.ndarray) -> np.ndarray:
    """One-sided basis (``u > 0``, breakpoints ``0 < beta_1 < ...``): column ``k`` is the
    length of ``[0, u]`` inside region ``k``."""
    lo = np.concatenate([[0.0], beta])
    hi = np.concatenate([beta, [np.inf]])
    return np.clip(u[:, None], lo, hi) - lo


def _breakpoint_columns(u: np.ndarray, beta: np.ndarray, slopes: np.ndarray) -> np.ndarray:
    """Derivative of the one-sided model with respect to each free breakpoint."""
    return (slopes[:-1] - slopes[1:]) * (u[:, None] > beta)


def _project(aw: np.ndarray, gw: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Least-squares slopes of ``aw s = gw`` (rank-safe), residual and range basis."""
    uu, sv, vt = np.linalg.svd(aw, full_matrices=False)
    ok = sv > sv[0] * 1e-12 if sv.size and sv[0] > 0 else np.zeros(sv.size, bool)
    coef = uu[:, ok].T @ gw
    slopes = vt[ok].T @ (coef / sv[ok])
    return slopes, gw - uu[:, ok] @ coef, uu[:, ok]


class _Side:
    """One side of zero in mirrored coordinates: ``u = |v| > 0``, ``g = sign(v) F``."""

    def __init__(self, u: np.ndarray, g: np.ndarray, sw: np.ndarray, regions: int) -> None:
        self.u, self.g, self.sw, self.q = u, g, sw, regions - 1
        self.gw = sw * g
        self.us = np.sort(u)
        m = MIN_SAMPLES_PER_REGION
        self.lo, self.hi = float(self.us[m - 1]), float(self.us[u.size - m])
        self._cache: tuple[bytes, np.ndarray, np.ndarray] | None = None

    def solve(self, beta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Slopes, weighted residual and range basis for breakpoints ``beta``."""
        return _project(self.sw[:, None] * _basis(self.u, beta), self.gw)

    def valid(self, beta: np.ndarray) -> bool:
        """Every region holds at least MIN_SAMPLES_PER_REGION samples."""
        if np.any(np.diff(beta) <= 0):
            return False
        edges = np.searchsorted(self.us, beta, side="right")
        counts = np.diff(np.concatenate([[0], edges, [self.u.size]]))
        return bool(np.all(counts >= MIN_SAMPLES_PER_REGION))

    # Breakpoints from t in [0, 1]^q by stick breaking: beta_1 = lo + (hi - lo) t_1,
    # beta_k = beta_{k-1} + (hi - beta_{k-1}) t_k, so they stay ordered inside [lo, hi].
    def beta(self, t: np.ndarray) -> np.ndarray:
        out = np.empty(self.q)
        prev = self.lo
        for k in range(self.q):
            prev = prev + (self.hi - prev) * t[k]
            out[k] = prev
        return out

    def t_of(self, beta: np.ndarray) -> np.ndarray:
        out = np.empty(self.q)
        prev = self.lo
        for k in range(self.q):
            out[k] = (beta[k] - prev) / (self.hi - prev) if self.hi > prev else 0.0
            prev = beta[k]
        return np.clip(out, 0.0, 1.0)

    def dbeta_dt(self, t: np.ndarray) -> np.ndarray:
        beta = self.beta(t)
        prev = np.concatenate([[self.lo], beta[:-1]])
        d = np.zeros((self.q, self.q))
        for j in range(self.q):
            d[j, j] = self.hi - prev[j]
            for k in range(j + 1, self.q):
                d[k, j] = d[k - 1, j] * (1.0 - t[k])
        return d

    def _eval(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        key = t.tobytes()
        if self._cache is None or self._cache[0] != key:
            beta = self.beta(t)
            slopes, res, basis = self.solve(beta)
            gcols = self.sw[:, None] * _breakpoint_columns(self.u, beta, slopes)
            # Kaufman's variable-projection Jacobian of A s - g: (I - P) d(A s)/d(beta)
            jac = (gcols - basis @ (basis.T @ gcols)) @ self.dbeta_dt(t)
            self._cache = (key, -res, jac)
        return self._cache[1], self._cache[2]

    def residual(self, t: np.ndarray) -> np.ndarray:
        return self._eval(t)[0]

    def jacobian(self, t: np.ndarray) -> np.ndarray:
        return self._eval(t)[1]

    def starts(self) -> list[np.ndarray]:
        """Best valid breakpoint sets of a grid of quantiles of ``u``, by projected RSS."""
        n_grid = self.q + 2
        while n_grid < 40 and math.comb(n_grid + 1, self.q) <= _MAX_GRID_COMBINATIONS:
            n_grid += 1
        inner = self.us[(self.us >= self.lo) & (self.us <= self.hi)]
        grid = np.unique(np.quantile(inner, np.linspace(0.0, 1.0, n_grid + 2)[1:-1]))
        combos = [np.array(c) for c in combinations(grid, self.q)]
        if len(combos) > _MAX_GRID_COMBINATIONS:
            pick = np.random.default_rng(0).choice(
                len(combos), _MAX_GRID_COMBINATIONS, replace=False
            )
            combos = [combos[i] for i in np.sort(pick)]
        # equal sample counts per region, breakpoints midway between neighbouring samples
        ranks = np.round(np.arange(1, self.q + 1) * self.u.size / (self.q + 1)).astype(int)
        combos.append(0.5 * (self.us[ranks - 1] + self.us[ranks]))
        scored = []
        for beta in combos:
            if self.valid(beta):
                scored.append((float(np.sum(self.solve(beta)[1] ** 2)), beta))
        if not scored:
            scored = [(0.0, combos[-1])]
        scored.sort(key=lambda s: s[0])
        return [beta for _, beta in scored[:_N_STARTS]]

    def fit(self) -> tuple[np.ndarray, np.ndarray]:
        """Free breakpoints and slopes (from zero outwards) of least RSS."""
        if self.q == 0:
            beta = np.zeros(0)
            return beta, self.solve(beta)[0]
        from scipy.optimize import least_squares

        best_rss, best_beta = np.inf, None
        for beta0 in self.starts():
            rss0 = float(np.sum(self.solve(beta0)[1] ** 2))
            if self.valid(beta0) and rss0 < best_rss:
                best_rss, best_beta = rss0, beta0
            sol = least_squares(
                self.residual, self.t_of(beta0), jac=self.jacobian, bounds=(0.0, 1.0),
                method="trf", ftol=1e-14, xtol=1e-14, gtol=1e-14, max_nfev=200,
            )
            beta = self.beta(sol.x)
            rss = float(np.sum(self.solve(beta)[1] ** 2))
            if self.valid(beta) and rss < best_rss:
                best_rss, best_beta = rss, beta
        if best_beta is None:
            raise ParameterError(
                "`velocity`: no placement of the breakpoints leaves "
                f"{MIN_SAMPLES_PER_REGION} samples in every region"
            )
        return best_beta, self.solve(best_beta)[0]


def _fit(vel: np.ndarray, frc: np.ndarray, w: np.ndarray, regions: int) -> DamperFit:
    """Fit with ``regions`` regions per side to checked data (weights of mean 1)."""
    sw = np.sqrt(w)
    n, q = vel.size, regions - 1
    sides = {}
    for sign, mask in ((-1.0, vel < 0), (1.0, vel > 0)):
        side = _Side(sign * vel[mask], sign * frc[mask], sw[mask], regions)
        sides[sign] = (mask, side, *side.fit())
    mask_n, side_n, beta_n, slopes_n = sides[-1.0]
    mask_p, side_p, beta_p, slopes_p = sides[1.0]
    breakpoints = np.concatenate([-beta_n[::-1], [0.0], beta_p])
    coefficients = np.concatenate([slopes_n[::-1], slopes_p])

    residual = frc - _curve(breakpoints, coefficients, vel)
    rss = float(np.sum(w * residual**2))
    p = _n_params(regions)
    # Full-model Jacobian, columns: coefficients (as ordered), then free breakpoints
    # (as ordered); each side's columns are zero on the other side's samples.
    jac = np.zeros((n, p))
    n_c = 2 * regions
    for mask, side, beta, slopes, c_cols, b_cols, sign in (
        (mask_n, side_n, beta_n, slopes_n, np.arange(regions)[::-1], np.arange(q)[::-1], -1.0),
        (mask_p, side_p, beta_p, slopes_p, regions + np.arange(regions), q + np.arange(q), 1.0),
    ):
        rows = np.flatnonzero(mask)
        jac[np.ix_(rows, c_cols)] = sign * _basis(side.u, beta)
        jac[np.ix_(rows, n_c + b_cols)] = _breakpoint_columns(side.u, beta, slopes)
    sigma2 = rss / (n - p)
    stderr = _stderr(sw[:, None] * jac, sigma2)
    free = np.concatenate([np.arange(q), q + 1 + np.arange(q)])
    b_err = np.zeros(2 * q + 1)
    b_err[free] = stderr[n_c:]

    wmean = float(np.sum(w * frc) / np.sum(w))
    tss = float(np.sum(w * (frc - wmean) ** 2))
    return DamperFit(
        breakpoints=tuple(float(b) for b in breakpoints),
        coefficients=tuple(float(c) for c in coefficients),
        breakpoint_stderr=tuple(float(s) for s in b_err),
        coefficient_stderr=tuple(float(s) for s in stderr[:n_c]),
        rms_residual=math.sqrt(rss / n),
        r_squared=1.0 - rss / tss if tss > 0 else (1.0 if rss == 0 else 0.0),
        residual_std=math.sqrt(sigma2),
        n_samples=int(n),
        regions_per_side=int(regions),
    )


def _stderr(jac: np.ndarray, sigma2: float) -> np.ndarray:
    """``sqrt(diag(sigma2 (J^T J)^-1))``; ``nan`` for parameters the data cannot fix."""
    out = np.full(jac.shape[1], np.nan)
    scale = np.linalg.norm(jac, axis=0)
    live = scale > 0
    js = jac[:, live] / scale[live]
    sv = np.linalg.svd(js, compute_uv=False)
    if sv.size == 0 or sv[-1] <= sv[0] * 1e-10:
        # a column depends (numerically) on the others: give up on the dependent ones
        _, s_, vt = np.linalg.svd(js, full_matrices=False)
        bad = np.any(np.abs(vt[s_ <= s_[0] * 1e-10]) > 1e-6, axis=0)
        keep = np.flatnonzero(live)[~bad]
        if keep.size:
            out[keep] = _stderr(jac[:, keep], sigma2)
        return out
    cov = np.linalg.inv(js.T @ js) / np.outer(scale[live], scale[live])
    out[live] = np.sqrt(np.maximum(np.diag(cov), 0.0) * sigma2)
    return out
