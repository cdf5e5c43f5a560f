"""Limiting performance of the SDOF shock isolator (Sevin & Pilkey).

A mass ``m`` sits on a base that moves with displacement ``y(t)``. Any force ``u(t)``
between base and mass (an ideal actuator: no spring or damper is assumed) gives the mass
the acceleration ``a(t) = x''(t) = u/m``. The relative displacement (rattle) is
``z = x - y``. The mass starts at rest, ``x(0) = y(0)``, ``x'(0) = 0`` (so
``z'(0) = -y'(0+)``). The problem

    minimise  A = max |a(t)|   subject to   |z(t)| <= D for all t >= 0

(``D`` the rattle space) is the *limiting performance*: no isolator of any kind, passive
or active, can keep the rattle within ``D`` with a peak acceleration below ``A``. At the
end of a horizon ``T`` (after the base has stopped accelerating) the mass must be at rest
relative to the base, ``x'(T) = y'(T)``, so that it can be held there with ``a = y'' = 0``.

Method
------
The problem is a linear programme in the acceleration history. It is solved twice on
each time grid ``0 = t_0 < ... < t_N = T`` (spacing ``h``), so that the answer is
*bracketed*, not just approximated:

* **Upper bound** (a design that really works). The acceleration is piecewise constant,
  ``a = alpha_i`` on ``(t_{i-1}, t_i)``; velocity and displacement follow by exact double
  integration, ``v_i = v_{i-1} + h alpha_i``, ``x_i = x_{i-1} + h v_{i-1} + h^2 alpha_i/2``
  (and ``x`` at the interval mid-points likewise), and ``y`` is evaluated exactly. ``|z|
  <= D`` is imposed at the nodes *and* the mid-points. Between two such points ``z`` lies
  at most ``sup(-z'')_+ (h/2)^2/8`` above (``sup(z'')_+ (h/2)^2/8`` below) the chord
  through its values, with ``z'' = alpha_i - y''`` and ``y''`` bounded on each interval by
  the base motion; the point constraints are tightened by that amount (linear in
  ``alpha_i``). The optimal history therefore keeps ``|z(t)| <= D`` at *every* instant,
  so its peak ``U`` is achievable: ``U >= A``. (The vertex of each parabola is thus
  handled by this rigorous tightening rather than by refinement alone.) Where the optimum
  rides the constraint (``alpha_i ~ y''``) the tightening is ``O(h^3)``; where ``z``
  touches ``+-D`` it is ``O(h^2)``.
* **Lower bound** (a relaxation). With ``|a| <= A`` on an interval the pairs
  ``(Delta v / h, (Delta x - h v_{i-1}) / h^2) = (alpha, alpha/2 + gamma)`` reachable by
  *any* control form the convex set ``|gamma| <= (A - alpha^2/A)/4`` (its boundary is
  bang-bang with one switch); its tangent planes at ``alpha = -A, 0, A`` replace it.
  ``|z| <= D`` is imposed at the nodes, and, half an interval after and before each
  node, on the Taylor bounds ``z_k +- z'_k s - (A + max y'') s^2/2 <= z <= z_k +-
  z'_k s + (A - min y'') s^2/2`` that every admissible history obeys (these catch a
  touch of ``+-D`` between nodes). The value ``L`` of this LP is below that of the continuous
  problem. In the automatic-horizon mode the terminal condition is also dropped, so
  ``L`` bounds the infinite-horizon problem, whatever ``T``.

Piecewise-constant (not piecewise-linear) acceleration is used because optimal
minimax-acceleration histories are bang-bang with jumps (at ``t = 0``, at switching
times, at the end of the bump), which a piecewise-constant history represents without
smearing, and because its peak is exactly ``max |alpha_i|``. The result is reported as
the midpoint ``(L + U)/2`` with ``error_estimate = (U - L)/2``, a guaranteed bound on
the discretisation error (up to the LP solver's feasibility tolerance, ``1e-10`` of the
base's length scale, e.g. ``hb``). Both bounds converge as ``O(h^2)``, irregularly from
one grid to the next (the nodes move relative to the instants where ``z`` touches
``+-D``); ``N`` is doubled (or quadrupled, when the observed gap predicts it) until
``(U - L)/2 <= max(tol * (L + U)/2, atol)``. No Richardson extrapolation is applied:
the irregular convergence would make its error unknown, while the bracket's is not.

The horizon: the answer can only decrease with a longer horizon. Starting from the base
motion's :meth:`BaseMotion.horizon_hint`, the part of the horizon after the base motion
has settled is doubled, on a coarse grid, until neither bound changes by more than a
tenth of the tolerance. Because the lower bound ignores the terminal condition, a horizon
that is still too short shows as a gap that does not close, never as a wrong answer.

The LPs use the state-space form (variables ``alpha``, ``v``, ``x`` and ``A``; banded
sparse ``scipy.sparse`` constraint matrices with ``O(N)`` non-zeros) and are solved with
:func:`scipy.optimize.linprog` (HiGHS).

Units: :func:`limiting_acceleration` works in SI (m, s, m/s^2).
:func:`normalised_limit`, :func:`limit_curve` and :func:`plot_limit_curve` use the
project's normalisation for the versed-sine bump: ``r = w/wn = tn/tp``, rattle over
``hb``, acceleration over ``wn**2 hb``.
"""

from __future__ import annotations

import functools
import math
import time as _time
import warnings
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl import sweep
from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.roads.profiles import VersedSineBump

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.axes import Axes

__all__ = [
    "BaseMotion",
    "BumpMotion",
    "LimitResult",
    "VelocityStep",
    "limit_curve",
    "limiting_acceleration",
    "normalised_limit",
    "plot_limit_curve",
]

#: Parameters ``u = alpha/A`` of the tangent planes of the reachable set (lower bound).
_TANGENTS = np.array([-1.0, 0.0, 1.0])
#: Intervals per characteristic time on the first (coarsest) grid.
_COARSE_PER_UNIT = 32
#: Most horizon doublings tried before giving up.
_MAX_HORIZON_DOUBLINGS = 10
_METHODS = ("highs", "highs-ds", "highs-ipm")
#: HiGHS feasibility tolerances (dimensionless units: lengths over the base's length scale).
_LP_OPTIONS = {"primal_feasibility_tolerance": 1e-10, "dual_feasibility_tolerance": 1e-10}


# --------------------------------------------------------------------------- base motions
class BaseMotion:
    """Interface of a base motion ``y(t)`` for :func:`limiting_acceleration`.

    Subclasses (frozen dataclasses) provide, in SI units:

    * :attr:`settle_time` [s]: ``y''(t) = 0`` for ``t > settle_time`` (the base then
      moves at constant velocity, so a mass at rest relative to it needs no force);
    * :meth:`displacement`, :meth:`velocity` [m, m/s] at times ``t >= 0``
      (``velocity(0)`` is ``y'(0+)``);
    * :meth:`acceleration_bounds`: lower and upper bounds of ``y''`` on open intervals;
    * :meth:`scales`: a characteristic time [s] and length [m] for a rattle space
      (used to make the LP dimensionless and to size the first grid);
    * :meth:`reference_acceleration` [m/s^2]: the scale of the absolute tolerance;
    * :meth:`horizon_hint` [s]: the first horizon tried;
    * :attr:`max_deviation` [m]: ``sup_t |y(t) - y(0)|`` (if ``<= D`` the mass may stay
      still and the limit is exactly zero).
    """

    @property
    def settle_time(self) -> float:
        """Time [s] after which the base acceleration is zero."""
        raise NotImplementedError

    @property
    def max_deviation(self) -> float:
        """``sup_t |y(t) - y(0)|`` [m] over ``t >= 0`` (``inf`` if unbounded)."""
        raise NotImplementedError

    def displacement(self, t: np.ndarray) -> np.ndarray:
        """Base displacement ``y`` [m] at times ``t`` [s]."""
        raise NotImplementedError

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Base velocity ``y'`` [m/s] at times ``t`` [s] (``y'(0+)`` at ``t = 0``)."""
        raise NotImplementedError

    def acceleration_bounds(self, t0: np.ndarray, t1: np.ndarray) -> tuple[np.ndarray, ...]:
        """Bounds ``(min, max)`` of ``y''`` [m/s^2] on each open interval ``(t0, t1)`` [s]."""
        raise NotImplementedError

    def scales(self, rattle: float) -> tuple[float, float]:
        """Characteristic time [s] and length [m] of the problem with rattle ``rattle`` [m]."""
        raise NotImplementedError

    def reference_acceleration(self, rattle: float) -> float:
        """Acceleration scale [m/s^2] of the absolute tolerance for rattle ``rattle`` [m]."""
        raise NotImplementedError

    def horizon_hint(self, rattle: float) -> float:
        """First horizon [s] tried for rattle ``rattle`` [m] (must exceed the settle time)."""
        raise NotImplementedError


@dataclass(frozen=True)
class BumpMotion(BaseMotion):
    """Versed-sine bump in time: ``y = (hb/2)(1 - cos(2 pi t/tp))`` on ``[0, tp]``, 0 after.

    Parameters
    ----------
    height : float
        Bump height ``hb`` [m], > 0.
    duration : float
        Time ``tp`` [s] to cross the bump, > 0.
    """

    height: float
    duration: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "height", v.positive_scalar("height", self.height))
        object.__setattr__(self, "duration", v.positive_scalar("duration", self.duration))

    @classmethod
    def from_bump(cls, bump: VersedSineBump, speed: float) -> BumpMotion:
        """The motion of a wheel crossing ``bump`` at ``speed`` [m/s] (``tp = L / v``)."""
        return cls(bump.height, float(bump.duration(speed)))

    @property
    def frequency(self) -> float:
        """Input frequency ``w = 2 pi / tp`` [rad/s]."""
        return 2.0 * math.pi / self.duration

    @property
    def peak_acceleration(self) -> float:
        """Peak base acceleration ``(hb/2) w^2`` [m/s^2] (the limit as the rattle -> 0)."""
        return 0.5 * self.height * self.frequency**2

    @property
    def settle_time(self) -> float:
        """``tp`` [s]."""
        return self.duration

    @property
    def max_deviation(self) -> float:
        """``hb`` [m]."""
        return self.height

    def _on(self, t: np.ndarray) -> np.ndarray:
        return (t >= 0) & (t <= self.duration)

    def displacement(self, t: np.ndarray) -> np.ndarray:
        """Base displacement ``y`` [m] at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        return np.where(self._on(t), 0.5 * self.height * (1 - np.cos(self.frequency * t)), 0.0)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Base velocity ``y'`` [m/s] at times ``t`` [s]."""
        t = np.asarray(t, dtype=float)
        w = self.frequency
        return np.where(self._on(t), 0.5 * self.height * w * np.sin(w * t), 0.0)

    def acceleration(self, t: np.ndarray) -> np.ndarray:
        """Base acceleration ``y''`` [m/s^2] at times ``t`` [s] (0 outside ``[0, tp]``)."""
        t = np.asarray(t, dtype=float)
        return np.where(self._on(t), self.peak_acceleration * np.cos(self.frequency * t), 0.0)

    def acceleration_bounds(self, t0: np.ndarray, t1: np.ndarray) -> tuple[np.ndarray, ...]:
        """Bounds ``(min, max)`` of ``y''`` [m/s^2] on each open interval ``(t0, t1)`` [s]."""
        t0 = np.asarray(t0, dtype=float)
        t1 = np.asarray(t1, dtype=float)
        w, two_pi = self.frequency, 2.0 * math.pi
        # the part of each interval inside the bump, as phases th0 <= th1
        th0 = w * np.clip(t0, 0.0, self.duration)
        th1 = w * np.clip(t1, 0.0, self.duration)
        c0, c1 = np.cos(th0), np.cos(th1)
        has_max = np.ceil(th0 / two_pi) * two_pi <= th1
        has_min = np.ceil((th0 - math.pi) / two_pi) * two_pi + math.pi <= th1
        hi = np.where(has_max, 1.0, np.maximum(c0, c1)) * self.peak_acceleration
        lo = np.where(has_min, -1.0, np.minimum(c0, c1)) * self.peak_acceleration
        inside = th1 > th0
        outside = (t0 < 0) | (t1 > self.duration) | ~inside
        hi = np.where(inside, hi, 0.0)
        lo = np.where(inside, lo, 0.0)
        lo = np.where(outside, np.minimum(lo, 0.0), lo)
        return lo, np.where(outside, np.maximum(hi, 0.0), hi)

    def scales(self, rattle: float) -> tuple[float, float]:
        """``(tp, hb)``: time [s] and length [m]."""
        return self.duration, self.height

    def reference_acceleration(self, rattle: float) -> float:
        """The peak base acceleration [m/s^2]."""
        return self.peak_acceleration

    def horizon_hint(self, rattle: float) -> float:
        """``1.5 tp`` [s]."""
        return 1.5 * self.duration


@dataclass(frozen=True)
class VelocityStep(BaseMotion):
    """Velocity step: ``y = v0 t`` for ``t >= 0`` (the base is struck at ``t = 0``).

    The limit is known in closed form: ``A = v0^2 / (2 D)``, a constant acceleration that
    brings the relative velocity from ``-v0`` to zero in the time ``2 D / |v0|``, using
    the whole rattle space.

    Parameters
    ----------
    v0 : float
        Step velocity [m/s], finite and non-zero.
    """

    v0: float

    def __post_init__(self) -> None:
        arr = v.as_float_array("v0", self.v0)
        if arr.ndim or arr == 0:
            raise ParameterError(f"`v0`: must be a non-zero scalar, got {self.v0!r}")
        object.__setattr__(self, "v0", float(arr))

    @property
    def settle_time(self) -> float:
        """0 [s]: the base moves at constant velocity after the step."""
        return 0.0

    @property
    def max_deviation(self) -> float:
        """``inf``: the base does not stop."""
        return math.inf

    def displacement(self, t: np.ndarray) -> np.ndarray:
        """Base displacement ``y = v0 t`` [m] (0 before the step)."""
        t = np.asarray(t, dtype=float)
        return np.where(t >= 0, self.v0 * t, 0.0)

    def velocity(self, t: np.ndarray) -> np.ndarray:
        """Base velocity [m/s] at times ``t`` [s] (``v0`` from ``t = 0`` on)."""
        t = np.asarray(t, dtype=float)
        return np.where(t >= 0, self.v0, 0.0)

    def acceleration_bounds(self, t0: np.ndarray, t1: np.ndarray) -> tuple[np.ndarray, ...]:
        """``(0, 0)``: no base acceleration after the step."""
        z = np.zeros(np.broadcast(np.asarray(t0), np.asarray(t1)).shape)
        return z, z.copy()

    def scales(self, rattle: float) -> tuple[float, float]:
        """``(2 D/|v0|, D)``: the stopping time [s] and the rattle space [m]."""
        return 2.0 * rattle / abs(self.v0), rattle

    def reference_acceleration(self, rattle: float) -> float:
        """``v0^2 / (2 D)`` [m/s^2]."""
        return self.v0**2 / (2.0 * rattle)

    def horizon_hint(self, rattle: float) -> float:
        """``2.5 D / |v0|`` [s]."""
        return 2.5 * rattle / abs(self.v0)


# --------------------------------------------------------------------------- result
@dataclass(frozen=True)
class LimitResult:
    """Limiting performance of a shock isolator for one base motion and rattle space.

    Attributes
    ----------
    min_peak_acceleration : float
        Best estimate of the minimum achievable peak acceleration ``min max |x''|``
        [m/s^2], the midpoint of ``[lower_bound, upper_bound]``.
    lower_bound, upper_bound : float
        Bracket [m/s^2]: no history keeping ``|z| <= rattle`` has a peak acceleration
        below ``lower_bound``; :attr:`acceleration` achieves ``upper_bound``.
    error_estimate : float
        ``(upper_bound - lower_bound) / 2`` [m/s^2], a bound on the discretisation error
        of :attr:`min_peak_acceleration` (up to the LP tolerance).
    rattle : float
        Rattle space ``D`` [m].
    horizon : float
        Horizon ``T`` [s]; the mass is at rest relative to the base at ``T``.
    n_intervals : int
        Number ``N`` of intervals of the final grid.
    time : ndarray
        Grid nodes ``t_0 .. t_N`` [s], shape ``(N + 1,)``.
    acceleration : ndarray
        Optimal (upper-bound) history [m/s^2], shape ``(N,)``: ``acceleration[i]`` holds on
        ``(time[i], time[i + 1])``; after ``horizon`` the acceleration is ``y'' = 0``.
    displacement : ndarray
        Mass displacement ``x`` [m] at the nodes, shape ``(N + 1,)``.
    relative_displacement : ndarray
        Rattle ``z = x - y`` [m] at the nodes; ``|z(t)| <= rattle`` holds at every instant.
    converged : bool
        Whether ``error_estimate <= max(tol * min_peak_acceleration, atol)`` was reached.
    convergence : tuple of tuple
        ``(n_intervals, horizon, lower_bound, upper_bound)`` of every grid solved, in order.
    units : dict
        Units of ``time``, ``length`` and ``acceleration`` (SI, or the normalised units of
        :func:`normalised_limit`).
    solve_time : float
        Wall-clock time [s] of the computation.
    """

    min_peak_acceleration: float
    lower_bound: float
    upper_bound: float
    error_estimate: float
    rattle: float
    horizon: float
    n_intervals: int
    time: np.ndarray = field(repr=False)
    acceleration: np.ndarray = field(repr=False)
    displacement: np.ndarray = field(repr=False)
    relative_displacement: np.ndarray = field(repr=False)
    converged: bool = True
    convergence: tuple[tuple[int, float, float, float], ...] = field(default=(), repr=False)
    units: dict[str, str] = field(
        default_factory=lambda: {"time": "s", "length": "m", "acceleration": "m/s^2"},
        repr=False,
    )
    solve_time: float = field(default=0.0, repr=False)

    def __post_init__(self) -> None:
        for name in ("time", "acceleration", "displacement", "relative_displacement"):
            arr = np.array(getattr(self, name), dtype=float)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)

    @property
    def relative_error(self) -> float:
        """``error_estimate / min_peak_acceleration`` (``0`` for an exact zero limit)."""
        if self.min_peak_acceleration == 0:
            return 0.0
        return self.error_estimate / self.min_peak_acceleration

    def _rescaled(self, time: float, length: float, units: dict[str, str]) -> LimitResult:
        acc = length / time**2
        return LimitResult(
            min_peak_acceleration=self.min_peak_acceleration * acc,
            lower_bound=self.lower_bound * acc,
            upper_bound=self.upper_bound * acc,
            error_estimate=self.error_estimate * acc,
            rattle=self.rattle * length,
            horizon=self.horizon * time,
            n_intervals=self.n_intervals,
            time=self.time * time,
            acceleration=self.acceleration * acc,
            displacement=self.displacement * length,
            relative_displacement=self.relative_displacement * length,
            converged=self.converged,
            convergence=tuple((n, hz * time, lo * acc, up * acc)
                              for n, hz, lo, up in self.convergence),
            units=units,
            solve_time=self.solve_time,
        )

    def plot(self, axes: Any = None) -> Any:
        """Plot the optimal acceleration and rattle histories (matplotlib imported here).

        Parameters
        ----------
        axes : sequence of two matplotlib.axes.Axes, optional
            Axes for the acceleration and the rattle; a new figure if omitted.

        Returns
        -------
        ndarray of matplotlib.axes.Axes
            The two axes.
        """
        if axes is None:
            import matplotlib.pyplot as plt

            _, axes = plt.subplots(2, 1, sharex=True, figsize=(6.4, 5.2), layout="constrained")
        ax_a, ax_z = axes
        u = self.units
        t = self.time
        acc = np.append(self.acceleration, self.acceleration[-1:])
        ax_a.step(t, acc, where="post", label="optimal history")
        for sign in (1, -1):
            ax_a.axhline(sign * self.upper_bound, color="0.4", lw=0.8, ls="--")
        ax_a.set_ylabel(f"acceleration $\\ddot x$ [{u['acceleration']}]")
        ax_a.set_title(
            f"limit {self.min_peak_acceleration:.6g} ± {self.error_estimate:.2g} "
            f"{u['acceleration']} for rattle {self.rattle:.4g} {u['length']}"
        )
        ax_z.plot(t, self.relative_displacement, label="rattle $z = x - y$")
        for sign in (1, -1):
            ax_z.axhline(sign * self.rattle, color="0.4", lw=0.8, ls="--")
        ax_z.set_ylabel(f"relative displacement $z$ [{u['length']}]")
        ax_z.set_xlabel(f"time $t$ [{u['time']}]")
        for ax in (ax_a, ax_z):
            ax.grid(True, alpha=0.3)
        return np.asarray(axes)


# --------------------------------------------------------------------------- the LPs
@dataclass(frozen=True)
class _Problem:
    """A base motion in dimensionless form: times over ``tau``, lengths over ``lam``."""

    base: BaseMotion
    rattle: float
    tau: float
    lam: float

    @property
    def d(self) -> float:
        return self.rattle / self.lam

    def y(self, s: np.ndarray) -> np.ndarray:
        return self.base.displacement(s * self.tau) / self.lam

    def yd(self, s: np.ndarray) -> np.ndarray:
        return self.base.velocity(s * self.tau) * self.tau / self.lam

    def ydd_bounds(self, s0: np.ndarray, s1: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        lo, hi = self.base.acceleration_bounds(s0 * self.tau, s1 * self.tau)
        f = self.tau**2 / self.lam
        return np.asarray(lo) * f, np.asarray(hi) * f


def _grid(settle: float, horizon: float, h: float) -> np.ndarray:
    """Nodes on ``[0, horizon]`` with spacing at most ``h``, ``settle`` being a node."""
    parts = []
    edges = [0.0, settle, horizon] if 0.0 < settle < horizon else [0.0, horizon]
    for a, b in zip(edges[:-1], edges[1:], strict=True):
        n = max(1, math.ceil((b - a) / h - 1e-9))
        parts.append(np.linspace(a, b, n + 1)[:-1])
    return np.append(np.concatenate(parts), horizon)


def _grid_n(settle: float, horizon: float, n: int) -> np.ndarray:
    """``n`` intervals on ``[0, horizon]``, ``settle`` being a node, spacing as even as possible."""
    if not 0.0 < settle < horizon:
        return np.linspace(0.0, horizon, n + 1)
    n1 = min(max(1, round(n * settle / horizon)), n - 1)
    return np.concatenate([np.linspace(0.0, settle, n1 + 1)[:-1],
                           np.linspace(settle, horizon, n - n1 + 1)])


class _Builder:
    """Triplets of a sparse matrix, collected row block by row block."""

    def __init__(self, n_cols: int) -> None:
        self.n_cols = n_cols
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []
        self.rhs: list[np.ndarray] = []
        self.n_rows = 0

    def block(self, n: int, rhs: np.ndarray | float = 0.0) -> np.ndarray:
        """Start ``n`` new rows with right-hand side ``rhs``; return their indices."""
        r = self.n_rows + np.arange(n)
        self.n_rows += n
        self.rhs.append(np.broadcast_to(np.asarray(rhs, dtype=float), (n,)).copy())
        return r

    def add(self, r: np.ndarray, c: np.ndarray | int, val: np.ndarray | float) -> None:
        r = np.asarray(r)
        self.rows.append(r)
        self.cols.append(np.broadcast_to(np.asarray(c), r.shape).copy())
        self.vals.append(np.broadcast_to(np.asarray(val, dtype=float), r.shape).copy())

    def matrix(self):
        import scipy.sparse as sp

        return sp.csr_array(
            (np.concatenate(self.vals), (np.concatenate(self.rows), np.concatenate(self.cols))),
            shape=(self.n_rows, self.n_cols),
        )

    def vector(self) -> np.ndarray:
        return np.concatenate(self.rhs)


def _solve_lp(prob: _Problem, nodes: np.ndarray, kind: str, terminal: bool,
              method: str) -> tuple[float, np.ndarray | None]:
    """Solve the upper-bound (``kind="upper"``) or lower-bound LP on ``nodes``.

    Returns the optimal peak acceleration (dimensionless; ``inf`` if the upper-bound LP
    is infeasible on this grid) and, for the upper bound, the history ``alpha``.
    """
    from scipy.optimize import linprog

    h = np.diff(nodes)
    n = h.size
    lower = kind == "lower"
    ia = np.arange(n)
    ig = n + ia
    off = 2 * n if lower else n
    iv, ix = off + ia, off + n + ia
    i_peak = off + 2 * n
    n_var = i_peak + 1
    y = prob.y(nodes)
    yd = prob.yd(nodes)
    lo_dd, hi_dd = prob.ydd_bounds(nodes[:-1], nodes[1:])
    d = prob.d

    eq = _Builder(n_var)
    # v_j - v_{j-1} - h_j alpha_j = 0, with v_0 = 0
    r = eq.block(n)
    eq.add(r, iv, 1.0)
    eq.add(r[1:], iv[:-1], -1.0)
    eq.add(r, ia, -h)
    # x_j - x_{j-1} - h_j v_{j-1} - h_j^2 (alpha_j/2 + gamma_j) = 0, with x_0 = y(0)
    rhs = np.zeros(n)
    rhs[0] = y[0]
    r = eq.block(n, rhs)
    eq.add(r, ix, 1.0)
    eq.add(r[1:], ix[:-1], -1.0)
    eq.add(r[1:], iv[:-1], -h[1:])
    eq.add(r, ia, -(h**2) / 2)
    if lower:
        eq.add(r, ig, -(h**2))

    ub = _Builder(n_var)
    # |alpha_j| <= A
    for sign in (1.0, -1.0):
        r = ub.block(n)
        ub.add(r, ia, sign)
        ub.add(r, i_peak, -1.0)
    # state at the start of interval j: x_{j-1}, v_{j-1} (x_0 = y(0), v_0 = 0 are constants)
    first = ia == 0
    x_prev = ix[np.maximum(ia - 1, 0)]
    v_prev = iv[np.maximum(ia - 1, 0)]
    x0_const = np.where(first, y[0], 0.0)
    if lower:
        # tangent planes of the reachable set: +-gamma + (u/2) alpha - (1 + u^2)/4 A <= 0
        for u in _TANGENTS:
            for sign in (1.0, -1.0):
                r = ub.block(n)
                ub.add(r, ig, sign)
                ub.add(r, ia, u / 2)
                ub.add(r, i_peak, -(1 + u * u) / 4)
        # half an interval after node j-1 and before node j, any history with |a| <= A has
        # z >= z_k +- z'_k s - (A + hi) s^2/2 and z <= z_k +- z'_k s + (A - lo) s^2/2,
        # so these bounds must stay within [-D, D] (s = h/2, "+" after, "-" before node k)
        s_half = h / 2
        q = s_half**2 / 2
        for side in (1.0, -1.0):
            # from node j-1, forwards
            rhs = d + side * (y[:-1] + s_half * yd[:-1]) + np.where(side > 0, hi_dd, -lo_dd) * q
            r = ub.block(n, rhs - side * x0_const)
            ub.add(r[~first], x_prev[~first], side)
            ub.add(r[~first], v_prev[~first], side * s_half[~first])
            ub.add(r, i_peak, -q)
            # from node j, backwards
            rhs = d + side * (y[1:] - s_half * yd[1:]) + np.where(side > 0, hi_dd, -lo_dd) * q
            r = ub.block(n, rhs)
            ub.add(r, ix, side)
            ub.add(r, iv, -side * s_half)
            ub.add(r, i_peak, -q)
    else:
        # z at the nodes and mid-points of interval j kept (hi_j - alpha_j) (h/2)^2/8 inside
        # +D and (alpha_j - lo_j) (h/2)^2/8 inside -D: z then stays in [-D, D] between them
        e = h**2 / 32
        t_mid = 0.5 * (nodes[:-1] + nodes[1:])
        y_mid = prob.y(t_mid)
        for point in ("start", "mid", "end"):
            # z at the point = sum(coef * var) + const - y_point
            if point == "end":
                terms = [(ix, 1.0)]
                const, y_pt = np.zeros(n), y[1:]
                mask = np.ones(n, dtype=bool)
            elif point == "start":
                terms = [(x_prev, 1.0)]
                const, y_pt = x0_const, y[:-1]
                mask = ~first
            else:
                # x at the mid-point: x_{j-1} + v_{j-1} h/2 + alpha_j h^2/8
                terms = [(x_prev, 1.0), (v_prev, h / 2)]
                const, y_pt = x0_const, y_mid
                mask = ~first
            mid_alpha = h**2 / 8 if point == "mid" else 0.0
            for side in (1.0, -1.0):
                # side * z + side * (bound - alpha) e <= D, bound = hi (side +1) or lo (-1)
                bound = np.where(side > 0, hi_dd, lo_dd)
                r = ub.block(n, d + side * (y_pt - const) - side * bound * e)
                for col, coef in terms:
                    ub.add(r[mask], col[mask], side * np.broadcast_to(coef, (n,))[mask])
                ub.add(r, ia, side * (mid_alpha - e))
                if point == "mid":
                    r = ub.block(n, d + side * (y_pt - const))
                    for col, coef in terms:
                        ub.add(r[mask], col[mask], side * np.broadcast_to(coef, (n,))[mask])
                    ub.add(r, ia, side * mid_alpha)

    bounds = np.empty((n_var, 2))
    bounds[:, 0], bounds[:, 1] = -np.inf, np.inf
    bounds[ix, 0] = y[1:] - d
    bounds[ix, 1] = y[1:] + d
    bounds[i_peak] = (0.0, np.inf)
    if terminal:
        bounds[iv[-1]] = yd[-1]
    c = np.zeros(n_var)
    c[i_peak] = 1.0
    res = linprog(c, A_ub=ub.matrix(), b_ub=ub.vector(), A_eq=eq.matrix(), b_eq=eq.vector(),
                  bounds=bounds, method=method, options=_LP_OPTIONS)
    if res.status == 2 and not lower:
        return math.inf, None
    if res.status != 0:
        raise SimulationError(f"linear programme ({kind} bound, N = {n}) failed: {res.message}")
    alpha = res.x[ia] if not lower else None
    return float(res.fun), alpha


@dataclass
class _Level:
    nodes: np.ndarray
    lower: float
    upper: float
    alpha: np.ndarray | None

    @property
    def mid(self) -> float:
        return 0.5 * (self.lower + self.upper)

    @property
    def half_gap(self) -> float:
        return 0.5 * (self.upper - self.lower)


def _solve_level(prob: _Problem, nodes: np.ndarray, lower_terminal: bool, method: str) -> _Level:
    up, alpha = _solve_lp(prob, nodes, "upper", True, method)
    lo, _ = _solve_lp(prob, nodes, "lower", lower_terminal, method)
    return _Level(nodes, min(lo, up), up, alpha)


# --------------------------------------------------------------------------- checks

def _check_tol(tol: object) -> float:
    t = v.positive_scalar("tol", tol)
    v.within("tol", np.asarray(t), 1e-7, 0.5)
    return t


def _check_method(method: object) -> str:
    if method not in _METHODS:
        raise ParameterError(f"`method`: must be one of {', '.join(_METHODS)}, got {method!r}")
    return str(method)


def _as_motion(base: object, speed: object) -> BaseMotion:
    if isinstance(base, VersedSineBump):
        if speed is None:
            raise ParameterError("`speed`: required with a VersedSineBump base, got None")
        return BumpMotion.from_bump(base, v.positive_scalar("speed", speed))
    if speed is not None:
        raise ParameterError(f"`speed`: only used with a VersedSineBump base, got {speed!r}")
    if not isinstance(base, BaseMotion):
        raise ParameterError(
            "`base`: must be a BaseMotion (BumpMotion, VelocityStep) or a VersedSineBump, "
            f"got {type(base).__name__}"
        )
    return base


# --------------------------------------------------------------------------- public API
def limiting_acceleration(
    base: BaseMotion | VersedSineBump,
    rattle: float,
    *,
    speed: float | None = None,
    horizon: float | None = None,
    tol: float = 1e-4,
    atol: float | None = None,
    n_intervals: int | None = None,
    max_intervals: int = 4096,
    method: str = "highs",
) -> LimitResult:
    """Minimum peak acceleration of a mass isolated from ``base`` within a rattle space.

    Solves ``min max |x''|`` subject to ``|x - y| <= rattle`` for all ``t >= 0`` with the
    mass starting at rest and ending (at ``horizon``) at rest relative to the base, over
    all force histories (see the module documentation for the bracketing method).

    Parameters
    ----------
    base : BaseMotion or VersedSineBump
        The base motion: :class:`BumpMotion`, :class:`VelocityStep`, another
        :class:`BaseMotion`, or a :class:`~suspension_ctrl.roads.profiles.VersedSineBump` crossed
        at ``speed``.
    rattle : float
        Rattle space ``D`` [m], > 0.
    speed : float, optional
        Vehicle speed [m/s], > 0; required with a ``VersedSineBump`` (``tp = L / speed``)
        and refused otherwise.
    horizon : float, optional
        Fixed horizon ``T`` [s], larger than the base's settle time. By default the
        horizon is extended until the answer stops changing, and the lower bound holds
        for an unlimited horizon; a fixed horizon solves the problem on ``[0, T]``.
    tol : float
        Relative tolerance on ``min_peak_acceleration``, in ``[1e-7, 0.5]``: the grid is
        refined until ``error_estimate <= max(tol * min_peak_acceleration, atol)``.
    atol : float, optional
        Absolute tolerance [m/s^2], >= 0; default ``0.01 * tol`` times the base's
        reference acceleration (the peak base acceleration of a bump, ``v0^2/(2 D)`` of a
        velocity step).
    n_intervals : int, optional
        Solve on one grid of this many intervals (>= 8) instead of refining; the bracket
        and ``error_estimate`` then describe that grid.
    max_intervals : int
        Largest grid (>= 8) tried when refining; if the tolerance is not met on it the
        result has ``converged=False`` and a ``RuntimeWarning`` is issued.
    method : str
        :func:`scipy.optimize.linprog` method: ``highs`` (default), ``highs-ds`` or
        ``highs-ipm`` (often faster on the larger grids).

    Returns
    -------
    LimitResult
        SI units: ``min_peak_acceleration`` [m/s^2], bracket, error estimate, the optimal
        history and the rattle at the grid nodes.

    Raises
    ------
    ParameterError
        For an invalid argument (the message names it and its value).
    SimulationError
        If a linear programme fails.

    Examples
    --------
    >>> from suspension_ctrl.analysis.limit import VelocityStep, limiting_acceleration
    >>> res = limiting_acceleration(VelocityStep(2.0), 0.1)   # exact: 2**2/(2*0.1) = 20
    >>> abs(res.min_peak_acceleration - 20.0) <= res.error_estimate
    True
    """
    start = _time.perf_counter()
    motion = _as_motion(base, speed)
    d = v.positive_scalar("rattle", rattle)
    tol = _check_tol(tol)
    method = _check_method(method)
    max_intervals = v.integer("max_intervals", max_intervals, 8)
    fixed_n = None if n_intervals is None else v.integer("n_intervals", n_intervals, 8)
    a_ref = motion.reference_acceleration(d)
    atol = 0.01 * tol * a_ref if atol is None else v.nonnegative_scalar("atol", atol)
    settle = motion.settle_time
    if horizon is not None:
        horizon = v.positive_scalar("horizon", horizon)
        if horizon <= settle:
            raise ParameterError(
                f"`horizon`: must be > the base motion's settle time {settle:g} s, got {horizon:g}"
            )

    tau, lam = motion.scales(d)
    prob = _Problem(motion, d, tau, lam)
    acc_unit = lam / tau**2
    atol_s = atol / acc_unit

    if motion.max_deviation <= d:
        # the mass may stay where it is: |z| = |y - y(0)| <= D with no force at all
        t_end = horizon if horizon is not None else motion.horizon_hint(d)
        nodes = _grid(settle / tau, t_end / tau, 1.0 / _COARSE_PER_UNIT)
        level = _Level(nodes, 0.0, 0.0, np.zeros(nodes.size - 1))
        return _result(prob, level, True, [level], start)

    def target(level: _Level) -> float:
        return max(tol * abs(level.mid), atol_s)

    def done(level: _Level) -> bool:
        return math.isfinite(level.upper) and level.half_gap <= target(level)

    fixed_horizon = horizon is not None
    s_settle = settle / tau
    t_end = (horizon if fixed_horizon else motion.horizon_hint(d)) / tau
    h = 1.0 / _COARSE_PER_UNIT
    history: list[_Level] = []

    def solve(t_end: float, h: float) -> _Level:
        level = _solve_level(prob, _grid(s_settle, t_end, h), fixed_horizon, method)
        history.append(level)
        return level

    # first grid: the coarsest spacing on which a feasible design exists
    level = solve(t_end, h)
    while not math.isfinite(level.upper):
        if 2 * (level.nodes.size - 1) > max_intervals:
            raise SimulationError(
                f"no feasible design found with up to {max_intervals} intervals "
                f"(`rattle` = {d:g} m may be too small for `max_intervals`)"
            )
        h /= 2
        level = solve(t_end, h)

    if not fixed_horizon:
        # extend the horizon after the settle time until neither bound moves
        for _ in range(_MAX_HORIZON_DOUBLINGS):
            longer = s_settle + 2.0 * (t_end - s_settle)
            trial = solve(longer, h)
            moved = max(level.upper - trial.upper, trial.lower - level.lower)
            if moved <= 0.1 * target(trial):
                break
            level, t_end = trial, longer
        else:
            raise SimulationError(
                f"the limit still changes with the horizon at T = {t_end * tau:g} s "
                f"({_MAX_HORIZON_DOUBLINGS} doublings)"
            )

    if fixed_n is not None:
        nodes = _grid_n(s_settle, t_end, fixed_n)
        level = _solve_level(prob, nodes, fixed_horizon, method)
        history.append(level)
        return _result(prob, level, done(level), history, start)

    while not done(level):
        n = level.nodes.size - 1
        if 2 * n > max_intervals:
            warnings.warn(
                f"limiting_acceleration: tolerance not met with {n} intervals (max_intervals="
                f"{max_intervals}); error estimate {level.half_gap * acc_unit:.3g} m/s^2",
                RuntimeWarning,
                stacklevel=2,
            )
            return _result(prob, level, False, history, start)
        # the gap closes as h^2: halve h, or quarter it when the gap predicts that
        factor = 4 if level.half_gap > 16 * target(level) and 4 * n <= max_intervals else 2
        h /= factor
        level = solve(t_end, h)
    return _result(prob, level, True, history, start)


def _result(prob: _Problem, level: _Level, converged: bool, history: list[_Level],
            start: float) -> LimitResult:
    """Assemble a dimensionless level into an SI :class:`LimitResult`."""
    nodes = level.nodes
    h = np.diff(nodes)
    alpha = np.asarray(level.alpha, dtype=float)
    vel = np.concatenate([[0.0], np.cumsum(h * alpha)])
    x = np.empty(nodes.size)
    x[0] = prob.y(nodes[:1])[0]
    x[1:] = x[0] + np.cumsum(h * vel[:-1] + 0.5 * h**2 * alpha)
    z = x - prob.y(nodes)
    tau, lam = prob.tau, prob.lam
    acc = lam / tau**2
    lo, up = level.lower, level.upper
    return LimitResult(
        min_peak_acceleration=0.5 * (lo + up) * acc,
        lower_bound=lo * acc,
        upper_bound=up * acc,
        error_estimate=0.5 * (up - lo) * acc,
        rattle=prob.rattle,
        horizon=float(nodes[-1]) * tau,
        n_intervals=nodes.size - 1,
        time=nodes * tau,
        acceleration=alpha * acc,
        displacement=x * lam,
        relative_displacement=z * lam,
        converged=converged,
        convergence=tuple((lv.nodes.size - 1, float(lv.nodes[-1]) * tau, lv.lower * acc,
                           lv.upper * acc) for lv in history),
        solve_time=_time.perf_counter() - start,
    )


# --------------------------------------------------------------------------- normalised
_NORMALISED_UNITS = {"time": "1/wn", "length": "hb", "acceleration": "wn^2 hb"}


@functools.lru_cache(maxsize=256)
def _unit_limit(rattle: float, tol: float) -> LimitResult:
    """The limit for a bump of height 1 m and duration 1 s (``hb = tp = 1``)."""
    return limiting_acceleration(BumpMotion(1.0, 1.0), rattle, tol=tol)


def normalised_limit(
    ratio: float, rattle: float, *, tol: float = 1e-4, full: bool = False
) -> float | LimitResult:
    """Limiting peak acceleration over the versed-sine bump, normalised.

    The limit involves no spring, hence no ``wn``: by dimensional analysis
    ``a_min = (hb/tp^2) f(D/hb)``. In the project's normalisation (``r = w/wn = tn/tp``,
    so ``wn tp = 2 pi / r``) this is ``a_min/(wn^2 hb) = (r/(2 pi))^2 f(D/hb)``. ``f`` is
    computed once per ``D/hb`` (for ``hb = 1``, ``tp = 1``; results are cached) and
    scaled by ``(r/(2 pi))^2``.

    Limits: as ``D/hb -> 0`` the value tends to the bump's own peak acceleration
    ``r^2/2`` from below (the mass must follow the base); for ``D >= hb`` it is exactly
    zero (the mass may stay still).

    Parameters
    ----------
    ratio : float
        Frequency ratio ``r = w/wn = tn/tp``, > 0.
    rattle : float
        Rattle space over bump height, ``D/hb``, > 0.
    tol : float
        Relative tolerance (see :func:`limiting_acceleration`).
    full : bool
        Return the whole :class:`LimitResult`, in the normalised units ``m = wn = hb = 1``
        (time in ``1/wn``, lengths over ``hb``, accelerations over ``wn^2 hb``), instead
        of the number.

    Returns
    -------
    float or LimitResult
        Minimum peak acceleration over ``wn^2 hb`` (``full=False``), or the result.
    """
    r = v.positive_scalar("ratio", ratio)
    d = v.positive_scalar("rattle", rattle)
    tol = _check_tol(tol)
    if not isinstance(full, bool | np.bool_):
        raise ParameterError(f"`full`: must be True or False, got {full!r}")
    unit = _unit_limit(d, tol)
    tp = 2.0 * math.pi / r
    if full:
        return unit._rescaled(tp, 1.0, dict(_NORMALISED_UNITS))
    return unit.min_peak_acceleration / tp**2


#: Typical cost of one rattle space of :func:`limit_curve` [s] (sets a sweep's chunk size).
LIMIT_SECONDS_PER_POINT = 1.0
_LIMIT_PARTS = ("min_peak_acceleration", "lower_bound", "upper_bound", "error_estimate")


def unit_limit_kernel(rattle: np.ndarray, tol: float) -> dict[str, np.ndarray]:
    """Sweep kernel: the unit limit (``r = 2 pi``) at each rattle space ``D/hb``."""
    units = [_unit_limit(float(d), tol) for d in np.atleast_1d(rattle)]
    out = {name: np.array([getattr(u, name) for u in units], float) for name in _LIMIT_PARTS}
    out["converged"] = np.array([u.converged for u in units], bool)
    return out


def limit_curve(ratio: float | np.ndarray, rattles: np.ndarray, *, tol: float = 1e-4,
                executor: object = None, progress: bool | None = None) -> xr.Dataset:
    """Normalised limiting peak acceleration against rattle space, for plotting.

    Parameters
    ----------
    ratio : float or array_like
        Frequency ratio(s) ``r = w/wn = tn/tp``, > 0 (scalar or 1-D).
    rattles : array_like
        Rattle spaces ``D/hb``, > 0 (scalar or 1-D).
    tol : float
        Relative tolerance (see :func:`limiting_acceleration`).
    executor : None, int or executor
        Where the rattle spaces are solved (:func:`suspension_ctrl.sweep.run`); every
        executor gives the same result.
    progress : bool or None
        Progress bar on stderr (default: when stderr is a terminal, after 2 s).

    Returns
    -------
    xarray.Dataset
        Dimension ``rattle`` (and ``ratio`` if ``ratio`` is 1-D); variables
        ``min_peak_acceleration``, ``lower_bound``, ``upper_bound``, ``error_estimate``
        (over ``wn^2 hb``). ``.to_dataframe()`` gives a pandas table.
    """
    import xarray as xr

    r = v.positive("ratio", ratio)
    if r.ndim > 1:
        raise ParameterError(f"`ratio`: must be a scalar or 1-D array, got shape {r.shape}")
    d = np.atleast_1d(v.positive("rattles", rattles))
    if d.ndim != 1 or d.size == 0:
        raise ParameterError(f"`rattles`: must be a non-empty scalar or 1-D array, got {rattles!r}")
    tol = _check_tol(tol)
    res = sweep.run(unit_limit_kernel, {"rattle": d}, seconds_per_point=LIMIT_SECONDS_PER_POINT,
                    executor=executor, progress=progress, desc="limit curve",
                    names=_LIMIT_PARTS, tol=tol)
    scale = (np.atleast_1d(r) / (2.0 * math.pi)) ** 2
    data = {
        name: (("ratio", "rattle"), scale[:, None] * res.columns[name][None, :],
               {"units": "x''/(wn^2 hb)"})
        for name in _LIMIT_PARTS
    }
    data["converged"] = (("rattle",), res.columns.get("converged", np.zeros(d.size, bool)))
    if not res.ok.all():
        data["status"] = (("rattle",), res.status.astype(object))
        data["message"] = (("rattle",), res.message)
    ds = xr.Dataset(
        data,
        coords={"ratio": ("ratio", np.atleast_1d(r), {"units": "w/wn = tn/tp"}),
                "rattle": ("rattle", d, {"units": "D/hb"})},
        attrs={"description": "limiting performance (Sevin & Pilkey) over a versed-sine bump",
               "tol": tol},
    )
    return ds.isel(ratio=0) if r.ndim == 0 else ds


def plot_limit_curve(
    ratio: float,
    rattles: np.ndarray,
    ax: Axes | None = None,
    *,
    tol: float = 1e-4,
    **kwargs: Any,
) -> Axes:
    """Draw the limiting curve, shading the achievable region above it.

    Every isolator, passive or active, has ``(peak |z|, peak |x''|)`` on or above the
    curve; matplotlib is imported only here.

    Parameters
    ----------
    ratio : float
        Frequency ratio ``r = w/wn = tn/tp``, > 0.
    rattles : array_like
        Rattle spaces ``D/hb`` (x axis), > 0, 1-D with at least two values.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure if omitted.
    tol : float
        Relative tolerance (see :func:`limiting_acceleration`).
    **kwargs
        Passed to ``Axes.plot`` for the curve.

    Returns
    -------
    matplotlib.axes.Axes
    """
    r = v.positive_scalar("ratio", ratio)
    d = np.sort(np.atleast_1d(v.positive("rattles", rattles)))
    if d.ndim != 1 or d.size < 2:
        raise ParameterError(f"`rattles`: must be 1-D with at least two values, got {rattles!r}")
    ds = limit_curve(r, d, tol=tol)
    acc = ds["min_peak_acceleration"].values
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    kwargs.setdefault("color", "C0")
    kwargs.setdefault("label", rf"limiting performance, $\omega/\omega_n$ = {r:g}")
    ax.plot(d, acc, **kwargs)
    top = max(float(np.max(acc)), 0.5 * r * r) * 1.15
    ax.fill_between(d, acc, top, color=kwargs["color"], alpha=0.15, lw=0, label="achievable")
    i = d.size // 2
    ax.text(d[i], 0.5 * (acc[i] + top), "achievable", ha="center", va="center")
    ax.set_xlim(d[0], d[-1])
    ax.set_ylim(0.0, top)
    ax.set_xlabel(r"peak $|z|/h_b$")
    ax.set_ylabel(r"peak $|\ddot x|/(\omega_n^2 h_b)$")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax
