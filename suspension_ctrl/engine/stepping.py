"""Time-stepping cross-checks of the exact solutions.

* :func:`forced_response`: python-control's ``forced_response`` of
  :func:`suspension_ctrl.models.sdof_statespace` over a sampled bump (physical units);
* :func:`rk4_thesis`: the fixed-step fourth-order Runge-Kutta method with step
  ``tp / 10`` and peaks read off the samples (how the reference study computed its
  numbers), normalised;
* :func:`solve_ivp_response`: SciPy's DOP853 at tight tolerance, split at the bump's
  end, normalised.

Normalised quantities are as in :mod:`suspension_ctrl.engine.closed_form`: ``tau = t / tp``,
displacements over ``hb``, velocities over ``wn hb``, accelerations over ``wn**2 hb``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.integrate import solve_ivp

from suspension_ctrl import validation as v
from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.models.sdof import SDOF, sdof_statespace
from suspension_ctrl.roads.profiles import VersedSineBump

if TYPE_CHECKING:
    import control



def forced_response(
    system: SDOF, bump: VersedSineBump, speed: float, t: np.ndarray
) -> control.TimeResponseData:
    """Simulate the SDOF over ``bump`` at ``speed`` [m/s] with ``control.forced_response``.

    Parameters
    ----------
    system : SDOF
        The suspension.
    bump : VersedSineBump
        The road input.
    speed : float
        Vehicle speed [m/s], > 0.
    t : array_like
        Increasing, evenly spaced sample times [s]. The input is linearly interpolated
        between samples, so accuracy is ``O(dt**2)``; include the bump's end ``tp``.

    Returns
    -------
    control.TimeResponseData
        Outputs named as in :mod:`suspension_ctrl.models.sdof`, in SI units.
    """
    t = v.as_float_array("t", t)
    if t.ndim != 1 or t.size < 2 or np.any(np.diff(t) <= 0):
        raise ParameterError("`t`: must be a 1-D increasing array of at least 2 times")
    import control

    y, yd, _, _ = bump.displacement(t, speed)
    return control.forced_response(sdof_statespace(system), T=t, U=np.vstack([y, yd]))


@dataclass(frozen=True)
class SampledResponse:
    """Normalised time history from a time-stepping method.

    Attributes
    ----------
    tau : ndarray
        Sample times ``t / tp`` [-].
    y : ndarray
        Base displacement over ``hb``.
    x, z : ndarray
        Absolute and relative displacement over ``hb``.
    x_d, z_d : ndarray
        Absolute and relative velocity over ``wn hb``.
    x_dd : ndarray
        Absolute acceleration over ``wn**2 hb`` (``-z - 2 zeta z'``).
    """

    tau: np.ndarray
    y: np.ndarray
    x: np.ndarray
    z: np.ndarray
    x_d: np.ndarray
    z_d: np.ndarray
    x_dd: np.ndarray

    def sampled_peaks(self) -> dict[str, float]:
        """Largest ``|value|`` among the samples, the way the reference study read peaks."""
        return {
            "acceleration": float(np.max(np.abs(self.x_dd))),
            "displacement": float(np.max(np.abs(self.x))),
            "relative_displacement": float(np.max(np.abs(self.z))),
            "relative_velocity": float(np.max(np.abs(self.z_d))),
        }


def _assemble(tau, z, zd, r, zeta) -> SampledResponse:
    on = (tau >= 0) & (tau <= 1)
    y = np.where(on, 0.5 * (1 - np.cos(TWO_PI * tau)), 0.0)
    yd = np.where(on, 0.5 * r * np.sin(TWO_PI * tau), 0.0)
    return SampledResponse(
        tau=tau, y=y, x=z + y, z=z, x_d=zd + yd, z_d=zd, x_dd=-z - 2.0 * zeta * zd
    )


def rk4_amplification(h: float, zeta: float) -> float:
    """Largest ``|R(h lambda)|`` of classical RK4 over the SDOF's eigenvalues.

    ``R(w) = 1 + w + w**2/2 + w**3/6 + w**4/24``; above 1 the numerical solution grows
    without bound. ``h`` is the step in ``wn t`` units.
    """
    lam = np.roots([1.0, 2.0 * zeta, 1.0])
    w = h * lam
    return float(np.max(np.abs(1 + w + w**2 / 2 + w**3 / 6 + w**4 / 24)))


def rk4_thesis(
    ratio: float, zeta: float, steps_per_bump: int = 10, duration: float | None = None
) -> SampledResponse:
    """Classical fixed-step RK4 on ``z'' + 2 zeta z' + z = -y''``, step ``tp / steps_per_bump``.

    The base acceleration jumps at both ends of the bump; it is taken on ``[0, tp)``
    so both jumps fall on step boundaries (a step from ``tp`` sees the free system).
    The last stage of the last step inside the bump evaluates the forcing at ``tp``
    from inside (its limit ``r**2/2``), so the method keeps its fourth order.

    Parameters
    ----------
    ratio : float
        Frequency ratio ``r = w / wn`` [-], > 0.
    zeta : float
        Damping ratio [-], >= 0.
    steps_per_bump : int
        Steps across the bump; the reference study used 10.
    duration : float, optional
        Length of the run in units of ``tp``; default covers the bump and three
        natural periods after it.

    Returns
    -------
    SampledResponse
        Samples at ``tau = 0, 1/steps_per_bump, ...``.

    Raises
    ------
    SimulationError
        Where the step is beyond RK4's stability limit (with 10 steps per bump, for
        long bumps, ``r`` below about 0.22), since the samples would grow without bound.
    """
    r = v.positive_scalar("ratio", ratio)
    zeta = v.nonnegative_scalar("zeta", zeta)
    if int(steps_per_bump) != steps_per_bump or steps_per_bump < 1:
        raise ParameterError(f"`steps_per_bump`: must be a positive integer, got {steps_per_bump}")
    n_per = int(steps_per_bump)
    if duration is None:
        duration = 1.0 + 3.0 * r
    duration = v.positive_scalar("duration", duration)
    n = int(math.ceil(duration * n_per))
    if n > 2_000_000:
        raise ParameterError(
            f"`duration`: {n:,} RK4 steps (tp/{n_per} over {duration:g} tp) is too many; "
            "shorten the run"
        )
    h = (TWO_PI / r) / n_per  # step in theta
    growth = rk4_amplification(h, zeta)
    if growth > 1.0:
        raise SimulationError(
            f"RK4 with step tp/{n_per} is unstable at ratio={r:g}, zeta={zeta:g}: "
            f"wn*h = {h:.3g}, amplification {growth:.4g} per step > 1"
        )

    def rhs(th: float, s: np.ndarray, on: bool) -> np.ndarray:
        forcing = 0.5 * r**2 * math.cos(r * th) if on else 0.0
        return np.array([s[1], -forcing - 2.0 * zeta * s[1] - s[0]])

    # The base acceleration is taken on [0, tp): the bump's end falls on a step
    # boundary and a step starting there sees the free system, as does every stage
    # after it. Stage times are (i + c) h with c in {0, 1/2, 1}, compared in whole
    # steps so that rounding cannot move the end of the bump.
    states = np.zeros((n + 1, 2))
    s = np.zeros(2)
    for i in range(n):
        th = i * h
        k1 = rhs(th, s, i < n_per)
        k2 = rhs(th + h / 2, s + h / 2 * k1, i < n_per)
        k3 = rhs(th + h / 2, s + h / 2 * k2, i < n_per)
        k4 = rhs(th + h, s + h * k3, i < n_per)
        s = s + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        states[i + 1] = s
    tau = np.arange(n + 1) / n_per
    return _assemble(tau, states[:, 0], states[:, 1], r, zeta)


def solve_ivp_response(
    ratio: float, zeta: float, tau: np.ndarray, rtol: float = 1e-12, atol: float = 1e-14
) -> SampledResponse:
    """DOP853 solution at times ``tau = t / tp``, integrated in two pieces split at ``tp``."""
    r = v.positive_scalar("ratio", ratio)
    zeta = v.nonnegative_scalar("zeta", zeta)
    tau = v.as_float_array("tau", tau)
    if tau.ndim != 1 or np.any(np.diff(tau) < 0) or (tau.size and tau[0] < 0):
        raise ParameterError("`tau`: must be a 1-D non-decreasing array of times >= 0")
    theta = TWO_PI * tau / r
    th_end = TWO_PI / r

    def during(th, s):
        return [s[1], -0.5 * r**2 * np.cos(r * th) - 2.0 * zeta * s[1] - s[0]]

    def after(th, s):
        return [s[1], -2.0 * zeta * s[1] - s[0]]

    out = np.zeros((2, tau.size))
    first = theta <= th_end
    sol1 = solve_ivp(
        during, (0.0, th_end), [0.0, 0.0], method="DOP853", rtol=rtol, atol=atol,
        t_eval=theta[first], dense_output=True,
    )
    out[:, first] = sol1.y
    rest = ~first
    if rest.any():
        s1 = sol1.sol(th_end)
        sol2 = solve_ivp(
            after, (th_end, theta[rest][-1]), s1, method="DOP853", rtol=rtol, atol=atol,
            t_eval=theta[rest],
        )
        out[:, rest] = sol2.y
    return _assemble(tau, out[0], out[1], r, zeta)


#: Typical cost of one :func:`rk4_thesis_kernel` point [s] (sets a sweep's chunk size).
RK4_SECONDS_PER_POINT = 2e-3


def rk4_thesis_kernel(ratio: np.ndarray, zeta: np.ndarray) -> dict[str, np.ndarray]:
    """Sweep kernel: peaks read off :func:`rk4_thesis` samples at each ``(ratio, zeta)``.

    Columns ``peak_acceleration`` (over ``wn**2 hb``), ``peak_displacement`` and
    ``peak_relative_displacement`` (over ``hb``).
    """
    names = ("acceleration", "displacement", "relative_displacement")
    out = {f"peak_{q}": np.empty(np.size(ratio)) for q in names}
    for i, (r, z) in enumerate(zip(np.ravel(ratio), np.ravel(zeta), strict=True)):
        pk = rk4_thesis(float(r), float(z)).sampled_peaks()
        for q in names:
            out[f"peak_{q}"][i] = pk[q]
    return out
