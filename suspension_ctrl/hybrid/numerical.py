"""Time-stepping solutions of a plant with any damper: cross-checks and the fallback.

* :func:`simulate_force_law`: any force law ``f(d, v, t)`` (:class:`ForceLaw`, or any
  damper description) with ``solve_ivp`` (DOP853, tight tolerances), restarted at the
  bump's end and, through events, wherever the relative velocity crosses a breakpoint.
* :func:`rk4_thesis`: classical RK4 with a fixed step ``tp / steps_per_bump`` and peaks
  read off the samples, the reference study's own method, to show where its numbers
  come from.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.integrate import solve_ivp

from suspension_ctrl import validation as v
from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.hybrid.dampers import Damper, ForceLaw
from suspension_ctrl.hybrid.plants import Plant


def _input(r: float, theta: float, on: bool) -> np.ndarray:
    if not on:
        return np.zeros(3)
    c, s = math.cos(r * theta), math.sin(r * theta)
    return np.array([0.5 * (1.0 - c), 0.5 * r * s, 0.5 * r * r * c])


def _force_function(damper: Damper):
    """``f(d, v, theta, on)`` for any damper description (plant units)."""
    if isinstance(damper, ForceLaw):
        func = damper.func

        def f(d, vel, th, on):
            return float(func(d, vel, th))

        return f, tuple(damper.breakpoints)
    if not hasattr(damper, "characteristic"):
        raise ParameterError(f"`damper`: not a damper description, got {damper!r}")
    laws = damper.characteristic()
    edges = sorted({float(e) for law in laws.values() for e in law.edges})

    def f(d, vel, th, on):
        return float(laws["during" if on else "after"].force(vel))

    return f, tuple(edges)


@dataclass(frozen=True)
class SampledHybridResponse:
    """Outputs of a numerical solution on a time grid (normalised, time ``t/tp``).

    Attributes
    ----------
    time : ndarray
        ``t / tp``.
    values : dict of str to ndarray
        Every plant output at ``time``.
    peaks : dict of str to float
        Largest ``|q|`` of each output over the samples.
    nfev : int
        Right-hand-side evaluations.
    """

    time: np.ndarray
    values: dict[str, np.ndarray]
    peaks: dict[str, float]
    nfev: int


def _outputs(plant: Plant, force, states: np.ndarray, theta: np.ndarray, r: float,
             end: float) -> dict[str, np.ndarray]:
    n = plant.n
    out = np.zeros((len(plant.outputs), theta.size))
    for i, th in enumerate(theta):
        on = th <= end
        u = _input(r, th, on)
        x = states[:n, i]
        vel = plant.g @ x + plant.h @ u
        f = force(_travel(plant, x, u), vel, th, on)
        out[:, i] = plant.c @ x + plant.d @ u + plant.cf * f
    return {k: out[j] for j, k in enumerate(plant.outputs)}


def _rhs(plant: Plant, force, r: float):
    """State derivative ``rhs(theta, x, on)`` of ``plant`` with the damper ``force``."""

    def rhs(th, x, on):
        u = _input(r, th, on)
        vel = plant.g @ x + plant.h @ u
        f = force(_travel(plant, x, u), vel, th, on)
        return plant.a @ x + plant.bu @ u - plant.e * f

    return rhs


def _travel(plant: Plant, x: np.ndarray, u: np.ndarray) -> float:
    """Relative displacement across the damper (the integral of ``v``)."""
    if plant.travel is not None:
        return float(plant.travel[0] @ x + plant.travel[1] @ u)
    if plant.name == "sdof":
        return float(x[0])
    return float(x[0] - x[2])


def simulate_force_law(
    plant: Plant, damper: Damper, ratio: float, *, duration: float | None = None,
    rtol: float = 1e-11, atol: float = 1e-13, samples_per_period: int = 200,
) -> SampledHybridResponse:
    """Integrate ``plant`` with any damper numerically (``solve_ivp``, DOP853).

    Parameters
    ----------
    plant : Plant
        A normalised plant.
    damper : damper description or ForceLaw
        Forces in the plant's units (see :mod:`suspension_ctrl.hybrid.dampers`).
    ratio : float
        ``r = w / wn`` [-], > 0.
    duration : float, optional
        Length of the run in ``t / tp``; default the bump and ten natural periods.
    rtol, atol : float
        ``solve_ivp`` tolerances.
    samples_per_period : int
        Dense-output samples per natural period (and per bump) for the peaks.

    Returns
    -------
    SampledHybridResponse
        Peaks are the largest sampled values, refined by a bounded maximisation of the
        dense output between the neighbouring samples.
    """
    r = v.positive_scalar("ratio", ratio)
    force, edges = _force_function(damper)
    end = TWO_PI / r
    if duration is None:
        duration = 1.0 + 10.0 * r
    th_stop = v.positive_scalar("duration", duration) * end
    n = plant.n

    rhs = _rhs(plant, force, r)

    events = []
    for e in edges:
        def ev(th, x, on, e=e):
            u = _input(r, th, on)
            return plant.g @ x + plant.h @ u - e
        ev.terminal = True
        events.append(ev)
    x = np.zeros(n)
    th = 0.0
    pieces = []
    nfev = 0
    for on, stop in ((True, min(end, th_stop)), (False, th_stop)):
        guard = 0
        while th < stop * (1 - 1e-14) - 1e-300:
            sol = solve_ivp(rhs, (th, stop), x, method="DOP853", rtol=rtol, atol=atol,
                            events=events or None, dense_output=True, args=(on,))
            nfev += sol.nfev
            if sol.status < 0:
                raise SimulationError(f"solve_ivp failed: {sol.message}")
            t_end = sol.t[-1]
            if t_end <= th + 1e-12 * max(th, 1.0):
                # an event at the restart point: step past it with the dense solution
                t_end = min(th + 1e-9 * max(th, 1.0), stop)
                sol = solve_ivp(rhs, (th, t_end), x, method="DOP853", rtol=rtol, atol=atol,
                                dense_output=True, args=(on,))
                nfev += sol.nfev
            pieces.append((th, t_end, sol.sol, on))
            x = sol.sol(t_end)
            th = t_end
            guard += 1
            if guard > 100000:
                raise SimulationError("more than 100000 restarts: the damper chatters")
        if th_stop <= end:
            break
    span = max(r, 1.0)
    th_all, st_all = [], []
    for a, b, solf, _on in pieces:
        k = max(int(math.ceil((b - a) * span * samples_per_period / TWO_PI)), 2)
        tt = np.linspace(a, b, k + 1)
        th_all.append(tt)
        st_all.append(solf(tt))
    theta = np.concatenate(th_all)
    states = np.concatenate(st_all, axis=1)
    owner = np.concatenate([np.full(t.size, i) for i, t in enumerate(th_all)])
    values = _outputs(plant, force, states, theta, r, end)
    peaks = {}
    for j, (k, val) in enumerate(values.items()):
        i = int(np.argmax(np.abs(val)))
        peaks[k] = _refine_peak(plant, force, pieces, owner, theta, i, j, r, end,
                                float(abs(val[i])))
    return SampledHybridResponse(theta * r / TWO_PI, values, peaks, nfev)


def _refine_peak(plant, force, pieces, owner, theta, i, j, r, end, sampled) -> float:
    """Largest ``|q_j|`` near sample ``i``, maximised on the dense output of its piece."""
    from scipy.optimize import minimize_scalar

    a, b, solf, on = pieces[owner[i]]
    lo = max(theta[max(i - 1, 0)], a)
    hi = min(theta[min(i + 1, theta.size - 1)], b)
    if not hi > lo:
        return sampled

    def neg(t):
        x = solf(t)[:, None]
        return -abs(_outputs(plant, force, x, np.array([t]), r, end)[plant.outputs[j]][0])

    res = minimize_scalar(neg, bounds=(lo, hi), method="bounded",
                          options={"xatol": 1e-14 * max(abs(hi), 1.0)})
    return max(sampled, -float(res.fun))


def rk4_thesis(
    plant: Plant, damper: Damper, ratio: float, *, steps_per_bump: int = 10,
    duration: float | None = None,
) -> SampledHybridResponse:
    """Fixed-step classical RK4 with step ``tp / steps_per_bump``; peaks off the samples.

    The damper force is evaluated from the law at every stage (the switch falls
    wherever the stage lands); the base input is taken on ``[0, tp)`` so the bump's
    ends fall on step boundaries. This is the reference study's method; it is here to
    reproduce its numbers, not to be trusted.

    Parameters
    ----------
    plant, damper, ratio
        As :func:`simulate_force_law`.
    steps_per_bump : int
        Steps across the bump (10 in the reference study).
    duration : float, optional
        Length in ``t / tp``; default the bump and three natural periods.
    """
    r = v.positive_scalar("ratio", ratio)
    if int(steps_per_bump) != steps_per_bump or steps_per_bump < 1:
        raise ParameterError(f"`steps_per_bump`: must be a positive integer, got {steps_per_bump}")
    force, _ = _force_function(damper)
    n_per = int(steps_per_bump)
    if duration is None:
        duration = 1.0 + 3.0 * r
    n_steps = int(math.ceil(v.positive_scalar("duration", duration) * n_per))
    if n_steps > 2_000_000:
        raise ParameterError(f"`duration`: {n_steps:,} RK4 steps is too many")
    end = TWO_PI / r
    h = end / n_per

    rhs = _rhs(plant, force, r)

    x = np.zeros(plant.n)
    states = np.zeros((plant.n, n_steps + 1))
    for i in range(n_steps):
        th = i * h
        on = i < n_per
        k1 = rhs(th, x, on)
        k2 = rhs(th + h / 2, x + h / 2 * k1, on)
        k3 = rhs(th + h / 2, x + h / 2 * k2, on)
        k4 = rhs(th + h, x + h * k3, on)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        states[:, i + 1] = x
    theta = np.arange(n_steps + 1) * h
    # samples at the bump's end belong to the bump (its input from inside)
    values = _outputs(plant, force, states, theta, r, end * (1 + 1e-12))
    peaks = {k: float(np.max(np.abs(val))) for k, val in values.items()}
    return SampledHybridResponse(theta * r / TWO_PI, values, peaks, 4 * n_steps)
