"""Exact response of a linear suspension model to a road profile, in SI units.

:func:`road_response` takes an :class:`~suspension_ctrl.models.sdof.SDOF` or a
:class:`~suspension_ctrl.models.quarter_car.QuarterCar`, a profile and a speed, and returns an
object that evaluates every output at any time and finds each output's extremes
exactly, during the passage and after it.

For a profile that is piece-wise linear in distance (:class:`~suspension_ctrl.inputs.
TrapezoidBump`, :class:`~suspension_ctrl.roads.profiles.SampledProfile`) the road under the
wheel is ``y = y_k + s_k (t - t_k)`` between knots ``t_k``, so the model
``x' = A x + B u`` (input ``u = y``, or ``(y, y')`` when a damper acts on the road) has
on each segment the particular solution ``x_p = alpha_k + beta_k tau`` with

    beta_k  = -A^-1 B_y s_k
    alpha_k =  A^-1 (beta_k - B_y y_k - B_y' s_k)

and, exactly, ``x(t_k + tau) = alpha_k + beta_k tau + exp(A tau) (x_k - alpha_k)``
(``exp(A tau)`` in modal form, or from :func:`scipy.linalg.expm` when ``A`` is
defective). The state at each knot follows from the one before, so the response at any
time costs one segment's evaluation. Extremes are the segments' ends and every root of
the output's slope, bracketed on a grid of 16 samples per period of the fastest mode
and refined by Newton's method with the exact second derivative. After the last knot
the search runs until every mode's contribution has fallen below ``1e-14`` of the
output's scale.

The versed sine (:class:`~suspension_ctrl.roads.profiles.VersedSineBump`) uses the exact engine
of :mod:`suspension_ctrl.engine.modal` through the same interface.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg import expm

from suspension_ctrl import validation as v
from suspension_ctrl.engine import modal
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.roads.profiles import SampledProfile, TrapezoidBump, VersedSineBump
from suspension_ctrl.roots import bracketed_newton

if TYPE_CHECKING:
    import pandas as pd

    from suspension_ctrl.models.quarter_car import QuarterCar
    from suspension_ctrl.models.sdof import SDOF

_SAMPLES_PER_PERIOD = 16
_SETTLE = 1e-14
_EIG_CONDITION_LIMIT = 1e8
_GRID_BUDGET = 5_000_000

Profile = VersedSineBump | TrapezoidBump | SampledProfile


@dataclass(frozen=True)
class Extremes:
    """Largest and smallest value of one output during the passage and after it.

    Values are in the output's SI unit; times [s] are from the wheel reaching the
    profile. ``during`` is ``0 <= t <= T`` with ``T`` the passage's duration, ``after``
    is ``t >= T``. For the versed sine on an undamped model the oscillation after the
    bump never decays: the ``after`` values are its supremum and infimum and their times
    are ``nan`` (a piece-wise linear profile refuses undamped models instead).
    """

    during_max: float
    during_max_time: float
    during_min: float
    during_min_time: float
    after_max: float
    after_max_time: float
    after_min: float
    after_min_time: float

    @property
    def during(self) -> float:
        """``max |q|`` during the passage."""
        return max(abs(self.during_max), abs(self.during_min))

    @property
    def after(self) -> float:
        """``max |q|`` after the passage."""
        return max(abs(self.after_max), abs(self.after_min))

    @property
    def peak(self) -> float:
        """``max |q|`` over all time."""
        return max(self.during, self.after)

    @property
    def peak_time(self) -> float:
        """Time [s] of the overall peak of ``|q|``."""
        cands = [(abs(self.during_max), self.during_max_time),
                 (abs(self.during_min), self.during_min_time),
                 (abs(self.after_max), self.after_max_time),
                 (abs(self.after_min), self.after_min_time)]
        return max(cands, key=lambda c: c[0])[1]


class RoadResponse:
    """Common interface of the exact responses: outputs by name, at any time.

    Attributes
    ----------
    outputs : tuple of str
        Output names (``SDOF_OUTPUTS`` or ``QC_OUTPUTS``).
    duration : float
        Time the wheel takes to cross the profile [s].
    """

    outputs: tuple[str, ...]
    duration: float

    def evaluate(self, t: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        """Every output at times ``t`` [s]: shape ``(len(outputs), len(t))``."""
        raise NotImplementedError

    def extremes(self, output: str) -> Extremes:  # pragma: no cover - abstract
        """Exact extremes of ``output`` during and after the passage."""
        raise NotImplementedError

    def index(self, output: str) -> int:
        """Position of ``output`` in :attr:`outputs` (clear error for an unknown name)."""
        if output not in self.outputs:
            raise ParameterError(
                f"`output`: unknown output {output!r}; choose from {', '.join(self.outputs)}")
        return self.outputs.index(output)

    def output(self, output: str, t: np.ndarray) -> np.ndarray:
        """One output at times ``t`` [s]."""
        j = self.index(output)
        return self.evaluate(t)[j]

    def peak(self, output: str) -> float:
        """``max |q|`` of ``output`` over all time (SI)."""
        return self.extremes(output).peak

    def to_pandas(self, t: np.ndarray) -> pd.DataFrame:
        """Every output at times ``t`` [s] as a DataFrame indexed by ``time``."""
        import pandas as pd

        t = v.as_float_array("t", t).ravel()
        return pd.DataFrame(self.evaluate(t).T, index=pd.Index(t, name="time"),
                            columns=list(self.outputs))


class PiecewiseLinearResponse(RoadResponse):
    """Exact response of ``x' = A x + B u``, ``q = C x + D u`` to a piece-wise linear road.

    Parameters
    ----------
    a, b, c, d : array_like
        State-space matrices in SI time units; ``b`` has 1 column (input ``y``) or 2
        (``y`` and ``y'``). ``A`` must be invertible and every mode must decay.
    t_knots : array_like
        Knot times [s], strictly increasing, the first one 0 (the model is at rest
        before it).
    y_knots : array_like
        Road heights at the knots [m], the first one 0; the road stays at the last
        height after the last knot.
    outputs : sequence of str
        Names of the rows of ``c``.
    """

    def __init__(self, a, b, c, d, t_knots, y_knots, outputs: Sequence[str]) -> None:
        a, b, c, d = (np.asarray(x, float) for x in (a, b, c, d))
        n, m = b.shape
        if m not in (1, 2):
            raise ParameterError(f"`b`: the model must take 1 input (y) or 2 (y, y'), got {m}")
        tk = v.as_float_array("t_knots", t_knots)
        yk = v.as_float_array("y_knots", y_knots)
        if tk.ndim != 1 or tk.size < 2 or yk.shape != tk.shape:
            raise ParameterError("`t_knots`, `y_knots`: need two 1-D arrays of the same length "
                                 f">= 2, got shapes {tk.shape} and {yk.shape}")
        if np.any(np.diff(tk) <= 0):
            raise ParameterError("`t_knots`: must increase strictly")
        self.a, self.b, self.c, self.d = a, b, c, d
        self.outputs = tuple(outputs)
        self.t_knots, self.y_knots = tk - tk[0], yk - yk[0]
        self.duration = float(self.t_knots[-1])
        lam, vec = np.linalg.eig(a)
        if np.any(lam.real >= -1e-12 * np.maximum(np.abs(lam), 1e-300)):
            raise SimulationError("every mode must decay: the model has an undamped or "
                                  "unstable mode, whose response to the road never settles")
        self.lam = lam
        cond = np.linalg.cond(vec)
        self._modal = bool(np.isfinite(cond) and cond < _EIG_CONDITION_LIMIT)
        if self._modal:
            self._vec, self._vinv = vec, np.linalg.inv(vec)
        slopes = np.append(np.diff(self.y_knots) / np.diff(self.t_knots), 0.0)
        self.slopes = slopes
        by = b[:, 0]
        byd = b[:, 1] if m == 2 else np.zeros(n)
        ainv = np.linalg.inv(a)
        beta = -(ainv @ by)[None, :] * slopes[:, None]
        alpha = (beta - by[None, :] * self.y_knots[:, None]
                 - byd[None, :] * slopes[:, None]) @ ainv.T
        self.alpha, self.beta = alpha, beta
        h = np.diff(self.t_knots)
        x = np.zeros((tk.size, n))
        for k, hk in enumerate(h):
            x[k + 1] = alpha[k] + beta[k] * hk + self._propagate(hk, x[k] - alpha[k])
        self.x_knots = x
        self._w = x - alpha  # free part at each segment's start
        if self._modal:
            self._z = self._w.astype(complex) @ self._vinv.T

    # -- evaluation -------------------------------------------------------------------
    def _propagate(self, tau: float, w: np.ndarray) -> np.ndarray:
        if getattr(self, "_modal", False):
            return (self._vec @ (np.exp(self.lam * tau) * (self._vinv @ w))).real
        return expm(self.a * tau) @ w

    def _inputs(self, seg: np.ndarray, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``u`` and ``u'`` at local times ``tau`` of segments ``seg``: shape (N, m)."""
        s = self.slopes[seg]
        y = self.y_knots[seg] + s * tau
        if self.b.shape[1] == 2:
            return np.stack([y, s], axis=-1), np.stack([s, np.zeros_like(s)], axis=-1)
        return y[:, None], s[:, None]

    def _states(self, seg: np.ndarray, tau: np.ndarray, orders: Sequence[int]) -> list:
        """State derivatives of the given orders (0, 1, 2) at ``(seg, tau)``: (N, n) each."""
        out = []
        if self._modal:
            e = np.exp(self.lam[None, :] * tau[:, None]) * self._z[seg]
            for k in orders:
                free = ((e * self.lam**k) @ self._vec.T).real
                if k == 0:
                    free = free + self.alpha[seg] + self.beta[seg] * tau[:, None]
                elif k == 1:
                    free = free + self.beta[seg]
                out.append(free)
            return out
        # one expm per time: scipy's batched expm is no faster here, and its speed
        # swings with the BLAS threads
        e = np.stack([expm(self.a * ti) for ti in tau]) if tau.size else np.zeros(
            (0, *self.a.shape))
        x = self.alpha[seg] + self.beta[seg] * tau[:, None] + np.einsum(
            "Nij,Nj->Ni", e, self._w[seg])
        u, ud = self._inputs(seg, tau)
        xd = x @ self.a.T + u @ self.b.T
        xdd = xd @ self.a.T + ud @ self.b.T
        return [(x, xd, xdd)[k] for k in orders]

    def _outputs(self, j: int, seg: np.ndarray, tau: np.ndarray, orders: Sequence[int]):
        """Output ``j`` and its time derivatives of ``orders`` at ``(seg, tau)``."""
        states = self._states(seg, tau, orders)
        u, ud = self._inputs(seg, tau)
        res = []
        for k, xk in zip(orders, states, strict=True):
            q = xk @ self.c[j]
            if k == 0:
                q = q + u @ self.d[j]
            elif k == 1:
                q = q + ud @ self.d[j]
            res.append(q)
        return res

    def _locate(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        seg = np.clip(np.searchsorted(self.t_knots, t, side="right") - 1, 0,
                      self.t_knots.size - 1)
        return seg, t - self.t_knots[seg]

    def evaluate(self, t: np.ndarray) -> np.ndarray:
        """Every output at times ``t`` [s] (1-D): shape ``(len(outputs), len(t))``.

        Zero before the wheel reaches the profile (``t < 0``).
        """
        t = v.as_float_array("t", t).ravel()
        seg, tau = self._locate(t)
        (x,) = self._states(seg, tau, (0,))
        u, _ = self._inputs(seg, tau)
        q = x @ self.c.T + u @ self.d.T
        q[t < 0] = 0.0
        return q.T

    # -- extremes ---------------------------------------------------------------------
    def settling_time(self, output: str) -> float:
        """Time [s] after the last knot by which ``output``'s transient is below 1e-14
        of its scale."""
        j = self.index(output)
        return self._tail_length(j, self._scale(j))

    def _scale(self, j: int) -> float:
        q = self.evaluate(self.t_knots)[j]
        tau = np.linspace(0.0, 1.0, 9)
        seg = np.repeat(np.arange(self.t_knots.size - 1), tau.size)
        loc = np.tile(tau, self.t_knots.size - 1) * np.diff(self.t_knots)[seg]
        (qs,) = self._outputs(j, seg, loc, (0,))
        return float(max(np.abs(q).max(), np.abs(qs).max(), 1e-300))

    def _mode_settling(self, j: int, scale: float) -> tuple[np.ndarray, np.ndarray]:
        """Modal amplitudes of output ``j`` after the last knot and each mode's settling.

        A mode's bound on the output and its slope is ``amp_k exp(-sigma_k tau)``; it is
        below ``1e-14 scale / n`` after ``settle_k`` (0 for a mode already below).
        """
        coef = (self.c[j] @ self._vec) * self._z[self.t_knots.size - 1]
        amp = np.abs(coef) * np.maximum(1.0, np.abs(self.lam))  # the slope's terms too
        ratio = amp * amp.size / (_SETTLE * scale)
        with np.errstate(divide="ignore"):
            settle = np.where(ratio > 1.0, np.log(ratio) / -self.lam.real, 0.0)
        return coef, settle

    def _tail_length(self, j: int, scale: float) -> float:
        if self._modal:
            return float(self._mode_settling(j, scale)[1].max())
        sigma = -self.lam.real
        tol = _SETTLE * scale
        w = self._w[self.t_knots.size - 1]
        t_end = 1.0 / sigma.min()
        for _ in range(200):
            e = expm(self.a * t_end)
            if np.abs(self.c[j] @ e).sum() * np.abs(w).sum() * (1 + np.abs(self.a).max()) < tol:
                return t_end
            t_end *= 1.5
        raise SimulationError("the response does not settle")

    def _tail_search(self, j: int, scale: float) -> tuple[float, np.ndarray]:
        """Length of the tail to search on the grid, and closed-form candidates beyond.

        Once every mode but the slowest (a complex pair, say the body's) has settled
        below 1e-14 of the output's scale, the output is ``q_inf + Re(A exp(lambda
        tau))``: its next maximum and minimum are at ``arg(A lambda) + w tau = pi/2 +
        m pi``, the first two after the others settled, and every later one is smaller.
        """
        if not self._modal:
            return self._tail_length(j, scale), np.empty(0)
        coef, settle = self._mode_settling(j, scale)
        big = settle > 0.0
        full = float(settle.max())
        if not np.any(big):
            return full, np.empty(0)
        lam = self.lam
        sigma = -lam.real
        slow = big & (sigma <= sigma[big].min() * (1 + 1e-9))
        if np.count_nonzero(slow) != 2 or not np.any(lam[slow].imag > 0):
            return full, np.empty(0)  # not one oscillating pair: search the whole tail
        t_fast = float(settle[big & ~slow].max(initial=0.0))
        k = int(np.flatnonzero(slow & (lam.imag > 0))[0])
        w = float(lam[k].imag)
        phi = float(np.angle(2.0 * coef[k] * lam[k]))
        m0 = math.ceil((t_fast * w + phi - 0.5 * math.pi) / math.pi)
        taus = (0.5 * math.pi + np.array([m0, m0 + 1]) * math.pi - phi) / w
        return t_fast, taus[taus >= t_fast]

    def extremes(self, output: str) -> Extremes:
        """Exact extremes of ``output`` during the passage and after it.

        Parameters
        ----------
        output : str
            One of :attr:`outputs`.

        Returns
        -------
        Extremes
            Values in the output's unit, times [s] from the wheel reaching the profile.
        """
        j = self.index(output)
        scale = self._scale(j)
        h_grid = 2.0 * math.pi / (_SAMPLES_PER_PERIOD * float(np.abs(self.lam).max()))
        tail, extra = self._tail_search(j, scale)
        lengths = np.append(np.diff(self.t_knots), tail)
        counts = np.maximum(np.ceil(lengths / h_grid).astype(int), 1)
        total = int(counts.sum()) + counts.size
        if total > _GRID_BUDGET:
            raise SimulationError(
                f"the exact search needs {total:,} grid samples (limit {_GRID_BUDGET:,}): "
                "the response decays too slowly for its fastest mode")
        seg = np.repeat(np.arange(lengths.size), counts + 1)
        start = np.repeat(np.cumsum(counts + 1) - (counts + 1), counts + 1)
        frac = (np.arange(seg.size) - start) / counts[seg]
        tau = frac * lengths[seg]
        q, dq = self._outputs(j, seg, tau, (0, 1))
        # brackets of a root of q' inside a segment
        same = seg[:-1] == seg[1:]
        sc = same & (dq[:-1] * dq[1:] < 0)
        i = np.flatnonzero(sc)
        cand_seg = [seg]
        cand_tau = [tau]
        if i.size:
            bs = seg[i]

            def slope(a, tt):
                return tuple(self._outputs(j, bs[a], tt, (1, 2)))

            root, _, _, _ = bracketed_newton(slope, tau[i], tau[i + 1], dq[i], dq[i + 1],
                                             step_tol=1e-15, width_tol=1e-15, max_iter=60)
            cand_seg.append(bs)
            cand_tau.append(root)
        if extra.size:
            cand_seg.append(np.full(extra.size, lengths.size - 1))
            cand_tau.append(extra)
        cs, ct = np.concatenate(cand_seg), np.concatenate(cand_tau)
        (cq,) = self._outputs(j, cs, ct, (0,))
        times = self.t_knots[cs] + ct
        last = lengths.size - 1
        res = []
        for mask in (cs < last, cs == last):  # at the last knot: left and right limits
            qv, tv = cq[mask], times[mask]
            imax, imin = int(np.argmax(qv)), int(np.argmin(qv))
            res += [float(qv[imax]), float(tv[imax]), float(qv[imin]), float(tv[imin])]
        return Extremes(*res)


class VersedSineResponse(RoadResponse):
    """Exact response to the versed sine, from :mod:`suspension_ctrl.engine.modal` (SI units)."""

    def __init__(self, a, b, c, d, bump: VersedSineBump, speed: float,
                 outputs: Sequence[str]) -> None:
        self.outputs = tuple(outputs)
        self.duration = float(bump.duration(speed))
        self._height = bump.height
        self._w = float(bump.frequency(speed))
        self._mats = tuple(np.asarray(x, float) for x in (a, b, c, d))
        try:
            self._modal = modal.modal_response(*(x[None] for x in self._mats),
                                                np.array([self._w]))
        except SimulationError:
            self._modal = None

    def evaluate(self, t: np.ndarray) -> np.ndarray:
        """Every output at times ``t`` [s] (1-D): shape ``(len(outputs), len(t))``."""
        t = v.as_float_array("t", t).ravel()
        if self._modal is None:
            return self._height * modal.expm_response(*self._mats, self._w, t)
        return self._height * modal.response(self._modal, t)[0]

    def extremes(self, output: str) -> Extremes:
        """Exact extremes of ``output`` during the bump and after it (SI)."""
        j = self.index(output)
        if self._modal is None:
            raise SimulationError("the model is defective (critically damped, say): its "
                                  "versed-sine extremes need the normalised engine")
        e = modal.output_extremes(self._modal, j)
        h = self._height
        return Extremes(
            h * float(e.primary_max[0]), float(e.primary_max_time[0]),
            h * float(e.primary_min[0]), float(e.primary_min_time[0]),
            h * float(e.residual_max[0]), float(e.residual_max_time[0]) + self.duration,
            h * float(e.residual_min[0]), float(e.residual_min_time[0]) + self.duration,
        )


def model_matrices(model: SDOF | QuarterCar) -> tuple[tuple[np.ndarray, ...], tuple[str, ...]]:
    """SI state-space matrices ``(A, B, C, D)`` of a model and its output names."""
    from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QuarterCar
    from suspension_ctrl.models.sdof import SDOF, SDOF_OUTPUTS, sdof_matrices

    if isinstance(model, SDOF):
        return sdof_matrices(model), SDOF_OUTPUTS
    if isinstance(model, QuarterCar):
        return model.matrices(), QC_OUTPUTS
    raise ParameterError(f"`model`: must be an SDOF or a QuarterCar, got {type(model).__name__}")


def road_response(model: SDOF | QuarterCar, profile: Profile, speed: float) -> RoadResponse:
    """Exact response of ``model`` crossing ``profile`` at ``speed``.

    Parameters
    ----------
    model : SDOF or QuarterCar
        The suspension (SI). The SDOF's outputs are ``SDOF_OUTPUTS`` (``x_ddot`` the body
        acceleration), the quarter car's ``QC_OUTPUTS`` (``xs_ddot`` the body,
        ``xu_ddot`` the axle).
    profile : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m].
    speed : float
        Forward speed [m/s], > 0.

    Returns
    -------
    RoadResponse
        ``.evaluate(t)``, ``.output(name, t)``, ``.extremes(name)``, ``.peak(name)`` and
        ``.to_pandas(t)``, times [s] from the wheel reaching the profile.
    """
    speed = v.positive_scalar("speed", speed)
    mats, names = model_matrices(model)
    if isinstance(profile, VersedSineBump):
        return VersedSineResponse(*mats, profile, speed, names)
    if isinstance(profile, TrapezoidBump | SampledProfile):
        tk, yk = profile.time_knots(speed)
        return PiecewiseLinearResponse(*mats, tk, yk, names)
    raise ParameterError(
        "`profile`: must be a VersedSineBump, TrapezoidBump or SampledProfile, got "
        f"{type(profile).__name__}")
