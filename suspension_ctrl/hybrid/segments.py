"""Exact solution of one linear mode of a hybrid plant from any state and bump phase.

Within a mode (a region of every damper in a phase of the bump: which wheels are on it)
the plant is linear and driven by ``cos(r theta)``, ``sin(r theta)`` and constants: all
wheels see the same frequency, each with its own delay, so the generator is shared and
only the input coefficients depend on the phase (:func:`versed_sine_phases`). The
augmented state ``w = (x, cos(r theta), sin(r theta), 1)`` (the two generator
components are zero once every wheel is past the bump) obeys ``w' = M w``; every output
row (the dampers' relative velocities first, then the plant's outputs) is ``q = Cw w``.

:class:`ModalSegment` evaluates ``q`` and its derivatives in closed form,

    q(tau) = Q0 + Re(Q1 exp(i r tau)) + Re(sum_k N_k exp(lambda_k tau)),

from the particular solution and the eigen-decomposition of the mode's ``A``;
:class:`ExpmSegment` evaluates ``w = expm(M tau) w0`` for the modes without a modal
form (a defective ``A``, or an undamped mode resonating with the bump).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from suspension_ctrl.hybrid.dampers import PiecewiseAffine
from suspension_ctrl.hybrid.plants import HybridPlant

_EIG_CONDITION_LIMIT = 1e6
_SHIFT_CONDITION_LIMIT = 1e10


@dataclass(frozen=True)
class Phase:
    """A stretch of the run over which the same wheels are on the bump.

    Attributes
    ----------
    index : int
        Position in the run's sequence of phases.
    label : str
        Its name (``"during"`` and ``"after"`` for one wheel).
    start, end : float
        Its times [theta] (``end`` is ``inf`` for the last phase).
    on : tuple of bool
        Whether each wheel is on the bump.
    generator : str
        ``"sine"``: the generator ``(cos(r theta), sin(r theta), 1)`` runs (until the
        last wheel is off the versed sine); ``"ramp"``: it is ``(theta - start, 0, 1)``
        (a road linear in time between knots); ``"none"``: every wheel is past the bump
        and the road is flat (the final phase).
    u0, uc, us : ndarray
        ``(k,)``: the road inputs are ``u0 + uc g0 + us g1`` over the generator's first
        two components ``g0``, ``g1``.
    """

    index: int
    label: str
    start: float
    end: float
    on: tuple[bool, ...]
    generator: str
    u0: np.ndarray
    uc: np.ndarray
    us: np.ndarray

    @property
    def final(self) -> bool:
        """Whether every wheel is past the bump (the road flat from here on)."""
        return self.generator == "none"

    @property
    def rotating(self) -> bool:
        """Whether the generator is the versed sine's ``(cos, sin)``."""
        return self.generator == "sine"


def versed_sine_phases(plant: HybridPlant, ratio: float) -> list[Phase]:
    """The phases of ``plant`` crossing the versed sine ``y = (1 - cos(r theta)) / 2``.

    Wheel ``j`` is on the bump for ``delays[j] <= theta <= delays[j] + 2 pi / r``; its
    inputs there are the versed sine delayed by ``delays[j]``, written over the shared
    generator ``(cos(r theta), sin(r theta), 1)``, and zero elsewhere.
    """
    r = ratio
    dur = 2.0 * np.pi / r
    delays = np.asarray(plant.delays, float)
    times = np.unique(np.concatenate([[0.0], delays, delays + dur]))
    keep = [0]
    for i in range(1, times.size):  # merge boundaries closer than rounding
        if times[i] - times[keep[-1]] > 1e-12 * max(times[i], 1.0):
            keep.append(i)
    times = times[keep]
    single = delays.size == 1
    phases = []
    k = len(plant.signals)
    for i, t0 in enumerate(times):
        t1 = float(times[i + 1]) if i + 1 < times.size else np.inf
        mid = 0.5 * (t0 + t1) if np.isfinite(t1) else np.inf
        on = tuple(bool(d <= mid <= d + dur) for d in delays)
        rotating = bool(np.isfinite(t1))
        generator = "sine" if rotating else "none"
        u0, uc, us = np.zeros(k), np.zeros(k), np.zeros(k)
        for j, (wheel, order) in enumerate(plant.signals):
            if not on[wheel]:
                continue
            d = delays[wheel]
            cd, sd = (1.0, 0.0) if d == 0.0 else (np.cos(r * d), np.sin(r * d))
            if order == 0:  # (1 - cos(r (theta - d))) / 2
                u0[j], uc[j], us[j] = 0.5, -0.5 * cd, -0.5 * sd
            elif order == 1:  # r sin(r (theta - d)) / 2
                uc[j], us[j] = -0.5 * r * sd, 0.5 * r * cd
            else:  # r^2 cos(r (theta - d)) / 2
                uc[j], us[j] = 0.5 * r * r * cd, 0.5 * r * r * sd
        if single:
            label = "during" if on[0] else "after"
        elif not rotating:
            label = "after"
        elif any(on):
            wheels = [str(w) for w, x in enumerate(on) if x]
            label = ("wheel " if len(wheels) == 1 else "wheels ") + " + ".join(wheels) + \
                " on bump"
        else:
            label = f"between wheels ({i})"
        phases.append(Phase(i, label, float(t0), t1, on, generator, u0, uc, us))
    return phases


def ramp_phases(plant: HybridPlant, knots: np.ndarray, heights: np.ndarray) -> list[Phase]:
    """The phases of ``plant`` on a road linear in time between ``knots`` [theta].

    Wheel ``j`` meets knot ``k`` at ``delays[j] + knots[k]`` with the height
    ``heights[k]`` (over the bump's height); before the first knot and after the last
    the road is flat at 0 (``heights[0]`` and ``heights[-1]`` must be 0). In each phase
    every input is ``u0 + uc (theta - start)``: the height at the phase's start and the
    slope (a velocity input is the slope).

    Raises
    ------
    ParameterError
        If the road does not start and end at height 0, or an input is an acceleration
        (impulses at the knots).
    """
    from suspension_ctrl.errors import ParameterError

    knots = np.asarray(knots, float)
    heights = np.asarray(heights, float)
    if heights[0] != 0.0 or abs(heights[-1]) > 1e-12 * max(np.max(np.abs(heights)), 1e-300):
        raise ParameterError("`bump`: the road must start and end at height 0 (the exact run "
                             f"ends on flat road), got {heights[0]:g} and {heights[-1]:g}")
    if any(order > 1 for _, order in plant.signals):
        raise ParameterError("`bump`: a road linear between knots has impulsive "
                             "accelerations; the plant's inputs must be displacements "
                             "and velocities")
    delays = np.asarray(plant.delays, float)
    slopes = np.diff(heights) / np.diff(knots)
    times = np.unique(np.concatenate([[0.0], (delays[:, None] + knots[None, :]).ravel()]))
    keep = [0]
    for i in range(1, times.size):
        if times[i] - times[keep[-1]] > 1e-12 * max(times[i], 1.0):
            keep.append(i)
    times = times[keep]
    k = len(plant.signals)
    single = delays.size == 1
    phases = []
    for i, t0 in enumerate(times):
        t1 = float(times[i + 1]) if i + 1 < times.size else np.inf
        mid = 0.5 * (t0 + t1) if np.isfinite(t1) else np.inf
        piece = [int(np.searchsorted(knots, mid - d, side="right")) - 1 for d in delays]
        on = tuple(0 <= p < knots.size - 1 for p in piece)
        u0, uc, us = np.zeros(k), np.zeros(k), np.zeros(k)
        for j, (wheel, order) in enumerate(plant.signals):
            p = piece[wheel]
            if not on[wheel]:
                continue
            if order == 0:
                u0[j] = heights[p] + slopes[p] * (t0 - delays[wheel] - knots[p])
                uc[j] = slopes[p]
            else:
                u0[j] = slopes[p]
        final = not np.isfinite(t1)
        if final:
            label = "after"
        elif single:
            label = f"during: piece {piece[0] + 1}" if on[0] else "before"
        else:
            label = "road: " + ", ".join(
                f"wheel {w} piece {p + 1}" for w, p in enumerate(piece) if on[w]) if any(
                on) else f"between pieces ({i})"
        phases.append(Phase(i, label, float(t0), t1, on, "none" if final else "ramp",
                            u0, uc, us))
    return phases


@dataclass
class Mode:
    """One linear mode: phase, damper regions and its matrices.

    Attributes
    ----------
    phase : str
        Label of the phase (``"during"`` or ``"after"`` the bump for one wheel).
    region : tuple of int
        Region index of each damper slot in its law of the phase.
    label : str
        Name of the regions.
    lo, hi : ndarray
        ``(P,)``: velocity bounds of each slot's region.
    m : ndarray, shape (n+3, n+3)
        Augmented generator.
    cw : ndarray, shape (P+p, n+3)
        Output rows over the augmented state: the slots' relative velocities first.
    modal : tuple or None
        ``(lam, vec, vinv, cv, x0, shift_inv, ck)`` for the modal form, or ``None``.
    rotating : bool
        Whether the input generator runs in this mode.
    rate : float
        The largest magnitude of the augmented generator's eigenvalues [1/theta].
    sliding : tuple of (int, int)
        ``(gate, slot)`` for each gate held on its surface by a damper slot's force
        (Filippov's solution); the two slots' rows are then the events that end it.
    coefficients : ndarray
        ``(P,)``: each slot's coefficient in this mode (``nan`` for a slot whose force
        holds a gate: its coefficient varies).
    """

    phase: str
    region: tuple[int, ...]
    label: str
    lo: np.ndarray
    hi: np.ndarray
    m: np.ndarray
    cw: np.ndarray
    modal: tuple | None
    damped: bool
    frequencies: np.ndarray
    row_norm: np.ndarray
    m_norm: float = 1.0
    rotating: bool = True
    rate: float = 0.0
    sliding: tuple[tuple[int, int], ...] = ()
    coefficients: np.ndarray | None = None

    @property
    def n_ports(self) -> int:
        """Number of damper slots (the first rows of :attr:`cw`)."""
        return self.lo.size


def active_regions(plant: HybridPlant, region: tuple[int, ...]) -> tuple[int, ...]:
    """The region whose piece of its law each slot acts with in ``region``: its own,
    but the flight piece (0) for a tyre's force slot whose gate is below (the tyre
    clear of the road)."""
    gated = [t.port for t in plant.tyres if t.gate is not None and region[t.gate] == 0]
    if not gated:
        return tuple(region)
    return tuple(0 if p in gated else k for p, k in enumerate(region))


def build_mode(plant: HybridPlant, phase: Phase, laws: Sequence[PiecewiseAffine],
               region: tuple[int, ...], ratio: float) -> Mode:
    """Matrices of ``plant`` in ``phase`` with slot ``p`` in region ``region[p]`` of
    ``laws[p]`` (of the choice its gates' regions select, for a
    :class:`~suspension_ctrl.hybrid.dampers.GatedLaw`).

    A tyre whose gate (:class:`~suspension_ctrl.hybrid.plants.TyreContact`) is in its
    lower region is clear of the road: its force slot then acts with its flight piece
    (region 0) whatever its own region, which still bounds the slot's variable (its
    events are those of its own region).
    """
    from suspension_ctrl.errors import ParameterError
    from suspension_ctrl.hybrid.dampers import SLIDING, GatedLaw, acting_law

    n = plant.n
    nport = plant.n_ports
    held = {}  # a gate held on its surface -> the damper slot that holds it
    for p, law in enumerate(laws):
        if isinstance(law, GatedLaw):
            on = [g for g in law.gates if region[g] == SLIDING]
            if len(on) > 1:
                raise ParameterError(f"slot {plant.ports[p]!r}: sliding on two switching "
                                     "surfaces at once is not solved")
            if on:
                held[on[0]] = (p, law)
    gated = list(laws)
    laws = [acting_law(law, region) for law in laws]
    acting = tuple(0 if k == SLIDING else k for k in active_regions(plant, region))
    s = np.array([float(law.slopes[k]) for law, k in zip(laws, acting, strict=True)])
    b = np.array([float(law.intercepts[k]) for law, k in zip(laws, acting, strict=True)])
    for p, _ in held.values():
        s[p], b[p] = 0.0, 0.0  # its force is the one that holds the gate (below)
    r = ratio
    bfs = plant.bf * s[None, :]
    cfs = plant.cf * s[None, :]
    ak = plant.a + bfs @ plant.g
    bk = plant.bu + bfs @ plant.h
    ck = plant.c + cfs @ plant.g
    dk = plant.d + cfs @ plant.h
    # inputs u = u0 + uc cos + us sin (zero in the final phase)
    u0, uc, us = phase.u0, phase.uc, phase.us
    m = np.zeros((n + 3, n + 3))
    m[:n, :n] = ak
    m[:n, n] = bk @ uc
    m[:n, n + 1] = bk @ us
    m[:n, n + 2] = bk @ u0 + plant.bf @ b
    if phase.rotating:
        m[n, n + 1] = -r
        m[n + 1, n] = r
    elif phase.generator == "ramp":
        m[n, n + 2] = 1.0  # (theta - start)' = 1
    rows = np.vstack([np.hstack([plant.g, np.zeros((nport, 3))]),
                      np.hstack([ck, np.zeros((ck.shape[0], 3))])])
    rows[:nport, n] = plant.h @ uc
    rows[:nport, n + 1] = plant.h @ us
    rows[:nport, n + 2] = plant.h @ u0
    rows[nport:, n] = dk @ uc
    rows[nport:, n + 1] = dk @ us
    rows[nport:, n + 2] = dk @ u0 + plant.cf @ b
    if plant.offset is not None:
        rows[nport:, n + 2] += plant.offset
    bounds = [law.bounds(0 if k == SLIDING else k)
              for law, k in zip(laws, region, strict=True)]
    lo = np.array([x[0] for x in bounds])
    hi = np.array([x[1] for x in bounds])
    sliding = []
    for g, (p, _) in held.items():
        # Filippov: the force f_p = K w that keeps the gate's variable s = R_g w at zero,
        # s' = R_g (m w + e_p f_p) = 0; it lies between the two sides' c z' as long as
        # f_p - c_lo z' and f_p - c_hi z' keep their signs: those are the mode's events
        e_p = np.zeros(n + 3)
        e_p[:n] = plant.bf[:, p]
        lever = float(rows[g] @ e_p)
        if lever == 0.0:
            raise ParameterError(f"slot {plant.ports[p]!r} cannot hold {plant.ports[g]!r} "
                                 "on its surface (its force does not move it)")
        gain = -(rows[g] @ m) / lever
        m = m + np.outer(e_p, gain)
        rows[nport:] += np.outer(plant.cf[:, p], gain)
        k = region[p]
        c_lo, c_hi = sorted(gated[p].sides(g, region, k))
        rate = rows[p].copy()
        rows[p] = gain - c_lo * rate
        rows[g] = gain - c_hi * rate
        if k == 1:  # extension: c_lo z' <= f <= c_hi z'
            lo[p], hi[p], lo[g], hi[g] = 0.0, np.inf, -np.inf, 0.0
        else:
            lo[p], hi[p], lo[g], hi[g] = -np.inf, 0.0, 0.0, np.inf
        sliding.append((g, p))
    ak = m[:n, :n]
    lam, vec, cond, vinv, damped, freqs = _eigen(ak)
    modal = None
    if phase.generator != "ramp" and np.isfinite(cond) and cond < _EIG_CONDITION_LIMIT:
        shift = 1j * r * np.eye(n) - ak if phase.rotating else None
        if shift is None or _shift_condition(shift, r, lam, cond) < _SHIFT_CONDITION_LIMIT:
            x0 = -np.linalg.solve(ak, m[:n, n + 2])
            shift_inv = None if shift is None else np.linalg.inv(shift)
            cfull = rows[:, :n]
            modal = (lam, vec, vinv, cfull @ vec, x0, shift_inv, cfull)
    if nport == 1:
        label = laws[0].labels[acting[0]]
    else:
        holders = {q: plant.ports[g] for g, (q, _) in held.items()}
        label = ", ".join(
            f"{name}: " + ("held at zero" if j == SLIDING else
                           f"holds {holders[p]} (Filippov)" if p in holders else
                           law.labels[k])
            for p, (name, law, k, j) in enumerate(zip(plant.ports, laws, acting, region,
                                                      strict=True)))
    # the eigenvalues of the augmented generator: those of A_k and the input generator's
    # (+-i r while the bump turns it, else 0)
    rate = max(float(np.max(np.abs(lam), initial=0.0)), r if phase.rotating else 0.0)
    return Mode(phase.label, tuple(region), label, lo, hi, m, rows, modal, damped, freqs,
                np.linalg.norm(rows[:nport], axis=1), max(float(np.linalg.norm(m, 2)), 1.0),
                phase.rotating, rate, tuple(sliding),
                np.where([p in {q for _, q in sliding} for p in range(nport)], np.nan, s))


def _shift_condition(shift: np.ndarray, r: float, lam: np.ndarray, cond: float) -> float:
    """The condition number of ``shift = i r I - A_k``, or an upper bound of it when that
    is already small: ``A_k = V diag(lam) V^-1`` gives ``cond(shift) <= cond(V)^2 max|i r
    - lam| / min|i r - lam|``."""
    gap = np.abs(1j * r - lam)
    low = float(gap.min(initial=np.inf))
    if low > 0:
        bound = cond * cond * float(gap.max(initial=0.0)) / low
        if bound < 1e-3 * _SHIFT_CONDITION_LIMIT:
            return bound
    return float(np.linalg.cond(shift))


#: :func:`_eigen` by the bytes of ``A_k`` (a sweep meets the same few modes at every speed).
_EIGEN: dict[bytes, tuple] = {}


def _eigen(ak: np.ndarray) -> tuple:
    """``(lam, vec, cond(vec), vec^-1 or None, damped, frequencies)`` of ``ak``."""
    key = ak.tobytes()
    hit = _EIGEN.get(key)
    if hit is not None:
        return hit
    lam, vec = np.linalg.eig(ak)
    damped = bool(np.all(lam.real < -1e-12 * np.maximum(np.abs(lam), 1.0)))
    freqs = np.unique(np.round(np.abs(lam.imag[lam.imag > 1e-12]), 12))
    cond = np.linalg.cond(vec)
    vinv = np.linalg.inv(vec) if np.isfinite(cond) and cond < _EIG_CONDITION_LIMIT else None
    if len(_EIGEN) > 4096:
        _EIGEN.clear()
    _EIGEN[key] = out = (lam, vec, cond, vinv, damped, freqs)
    return out


class ModalSegment:
    """Closed-form solution of a mode from augmented state ``w0`` (local time ``tau``)."""

    def __init__(self, mode: Mode, w0: np.ndarray, ratio: float) -> None:
        lam, vec, vinv, cv, x0, shift_inv, ck = mode.modal
        n = lam.size
        self.n = n
        self.lam = lam
        self.vec = vec
        cw = mode.cw
        self.during = mode.rotating
        self.ir = 1j * ratio
        x_start = w0[:n]
        zc = complex(w0[n], w0[n + 1])
        self.zc = zc
        if self.during:
            b1 = (mode.m[:n, n] - 1j * mode.m[:n, n + 1]) * zc
            x1 = shift_inv @ b1
            self.q1 = ck @ x1 + (cw[:, n] - 1j * cw[:, n + 1]) * zc
        else:
            x1 = np.zeros(n, complex)
            self.q1 = np.zeros(cw.shape[0], complex)
        self.x0 = x0
        self.x1 = x1
        self.coef = vinv @ (x_start - x0 - x1.real)
        self.amp = cv * self.coef[None, :]
        self.q0 = ck @ x0 + cw[:, n + 2]
        self.abs_amp = np.abs(self.amp)
        self.abs_q1 = np.abs(self.q1)
        #: size of each row's terms: rounding noise is a few ulps of it
        self.scale = np.abs(self.q0) + self.abs_q1 + self.abs_amp.sum(axis=1)
        self._amps: dict[int, np.ndarray] = {}

    def values(self, tau: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative ``order`` of every row at local times ``tau``: shape (rows, T)."""
        tau = np.asarray(tau, float)
        e = np.exp(self.lam[:, None] * tau[None, :])
        amp = self.amp * self.lam[None, :] ** order if order else self.amp
        out = (amp @ e).real
        if order == 0:
            out += self.q0[:, None]
        if self.during:
            out += (self.q1[:, None] * self.ir**order
                    * np.exp(self.ir * tau)[None, :]).real
        return out

    def derivs(self, tau: np.ndarray, top: int = 2) -> list[np.ndarray]:
        """:meth:`values` of orders ``0 .. top`` at once."""
        tau = np.asarray(tau, float)
        e = np.exp(self.lam[:, None] * tau[None, :])
        p = self.amp.shape[0]
        amps = self._amps.get(top)
        if amps is None:
            amps = self._amps[top] = np.vstack([self.amp * self.lam[None, :] ** k
                                                for k in range(top + 1)])
        out = (amps @ e).real
        res = [out[k * p:(k + 1) * p] for k in range(top + 1)]
        res[0] += self.q0[:, None]
        if self.during:
            z = self.q1[:, None] * np.exp(self.ir * tau)[None, :]
            for k in range(top + 1):
                res[k] += (z * self.ir**k).real
        return res

    def rows(self, idx: np.ndarray, tau: np.ndarray, order: int) -> np.ndarray:
        """Derivative ``order`` of row ``idx[i]`` at ``tau[i]`` (element-wise)."""
        e = np.exp(self.lam[None, :] * tau[:, None])
        amp = self.amp[idx]
        if order:
            amp = amp * self.lam[None, :] ** order
        out = np.sum(amp * e, axis=1).real
        if order == 0:
            out = out + self.q0[idx]
        if self.during:
            out = out + (self.q1[idx] * self.ir**order * np.exp(self.ir * tau)).real
        return out

    def rows_pair(self, idx: np.ndarray, tau: np.ndarray, order: int
                  ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`rows` of derivatives ``order`` and ``order + 1`` (``order >= 1``)."""
        e = np.exp(self.lam[None, :] * tau[:, None])
        ae = self.amp[idx] * e * self.lam[None, :] ** order
        first = ae.sum(axis=1).real
        second = (ae @ self.lam).real
        if self.during:
            z = self.q1[idx] * self.ir**order * np.exp(self.ir * tau)
            first = first + z.real
            second = second + (z * self.ir).real
        return first, second

    def value_slope(self, row: int, tau: float) -> tuple[float, float]:
        """Row ``row`` and its rate at the local time ``tau``."""
        e = np.exp(self.lam * tau)
        amp = self.amp[row]
        ae = amp * e
        val = complex(ae.sum()).real + float(self.q0[row])
        rate = complex(ae @ self.lam).real
        if self.during:
            z = self.q1[row] * np.exp(self.ir * tau)
            val += z.real
            rate += (z * self.ir).real
        return val, rate

    def bound(self, ta: np.ndarray, tb: np.ndarray, order: int = 2) -> np.ndarray:
        """Bound on ``|q^(order)|`` of every row over each interval ``[ta, tb]``: (rows, I)."""
        decay = np.exp(self.lam.real[:, None] * np.where(self.lam.real[:, None] > 0,
                                                         tb[None, :], ta[None, :]))
        out = (self.abs_amp * np.abs(self.lam)[None, :] ** order) @ decay
        if self.during:
            out += (self.abs_q1 * abs(self.ir) ** order)[:, None]
        return out

    def state(self, tau: float) -> np.ndarray:
        """Augmented state at local time ``tau``."""
        n = self.n
        x = self.x0 + (self.x1 * np.exp(self.ir * tau)).real
        x = x + (self.vec @ (np.exp(self.lam * tau) * self.coef)).real
        w = np.zeros(n + 3)
        w[:n] = x
        if self.during:
            ph = self.zc * np.exp(self.ir * tau)
            w[n], w[n + 1] = ph.real, ph.imag
        w[n + 2] = 1.0
        return w

    def undamped_range(self) -> tuple[np.ndarray, np.ndarray]:
        """``inf`` and ``sup`` over all later times of every row (undamped modes)."""
        spread = self.abs_amp.sum(axis=1)
        return self.q0 - spread, self.q0 + spread

    @property
    def fastest(self) -> float:
        """Fastest rate in the solution [1/theta]."""
        rate = float(np.max(np.abs(self.lam)))
        return max(rate, abs(self.ir)) if self.during else rate


class ExpmSegment:
    """Matrix-exponential solution of a mode from augmented state ``w0``.

    The states on a uniform grid ``tau_i = i h`` come from stepping with ``expm(M h)``;
    between grid points ``w(tau_i + d) = sum_k d^k M^k w_i / k!``, summed to rounding
    (``|M d| <= 1/4``), so any time and any derivative costs a few array operations.
    """

    _TERMS = 24
    #: terms of the series at a time within ``h / 2`` of a grid point (``|M d| <= 1/4``:
    #: the first term left out is below ``4^-14 / 14! < 1e-19`` of the sum's scale)
    _NEAR_TERMS = 14

    def __init__(self, mode: Mode, w0: np.ndarray, ratio: float) -> None:
        self.m = mode.m
        self.cw = mode.cw
        self.w0 = np.asarray(w0, float)
        self.scale = np.linalg.norm(mode.cw, axis=1) * float(np.linalg.norm(w0))
        (self.norm, self.fastest, self.h, self._step, self._mpow, self._crow,
         self._fact) = _expm_tables(mode, self._TERMS)
        self._grid = np.empty((self.w0.size, 64))
        self._grid[:, 0] = self.w0
        self._filled = 1

    def _states_at(self, idx: np.ndarray) -> np.ndarray:
        need = int(idx.max()) + 1 if idx.size else 0
        if need <= self._filled:
            return self._grid[:, idx]
        if need > self._grid.shape[1]:
            grown = np.empty((self._grid.shape[0], max(2 * self._grid.shape[1], need)))
            grown[:, :self._filled] = self._grid[:, :self._filled]
            self._grid = grown
        for i in range(self._filled, need):
            self._grid[:, i] = self._step @ self._grid[:, i - 1]
        self._filled = max(self._filled, need)
        return self._grid[:, idx]

    def _split(self, tau: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        tau = np.asarray(tau, float)
        idx = np.maximum(np.rint(tau / self.h).astype(int), 0)
        return idx, tau - idx * self.h

    def _coef(self, d: np.ndarray, terms: int | None = None) -> np.ndarray:
        k = terms or self._TERMS
        return d[None, :] ** _EXPONENTS[:k] / self._fact[:k, None]

    def values(self, tau: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative ``order`` (0-3) of every row at local times ``tau``."""
        idx, d = self._split(tau)
        w = self._states_at(idx)  # (n+3, T)
        k = self._NEAR_TERMS
        coef = self._coef(d, k)  # (K, T)
        rows = self._crow[order:order + k]  # (K, p, n+3)
        terms = (rows.reshape(-1, rows.shape[2]) @ w).reshape(k, rows.shape[1], -1)
        return np.einsum("kpt,kt->pt", terms, coef)

    def derivs(self, tau: np.ndarray, top: int = 2) -> list[np.ndarray]:
        """:meth:`values` of orders ``0 .. top`` at once."""
        idx, d = self._split(tau)
        w = self._states_at(idx)
        k = self._NEAR_TERMS
        coef = self._coef(d, k)
        rows = self._crow[:top + k]
        terms = (rows.reshape(-1, rows.shape[2]) @ w).reshape(top + k, rows.shape[1], -1)
        return [np.einsum("kpt,kt->pt", terms[j:j + k], coef) for j in range(top + 1)]

    def rows(self, idx: np.ndarray, tau: np.ndarray, order: int) -> np.ndarray:
        """Derivative ``order`` of row ``idx[i]`` at ``tau[i]``."""
        gi, d = self._split(tau)
        w = self._states_at(gi)
        k = self._NEAR_TERMS
        coef = self._coef(d, k)
        rows = self._crow[order:order + k][:, idx, :]  # (K, T, n+3)
        return np.einsum("kt,kt->t", np.einsum("ktn,nt->kt", rows, w), coef)

    def rows_pair(self, idx: np.ndarray, tau: np.ndarray, order: int
                  ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`rows` of derivatives ``order`` and ``order + 1``."""
        gi, d = self._split(tau)
        w = self._states_at(gi)
        k = self._NEAR_TERMS
        coef = self._coef(d, k)
        rows = self._crow[order:order + k + 1][:, idx, :]  # (K + 1, T, n+3)
        terms = np.einsum("ktn,nt->kt", rows, w)
        return (np.einsum("kt,kt->t", terms[:k], coef),
                np.einsum("kt,kt->t", terms[1:], coef))

    def value_slope(self, row: int, tau: float) -> tuple[float, float]:
        """Row ``row`` and its rate at the local time ``tau``."""
        gi, d = self._split(np.array([tau]))
        w = self._states_at(gi)[:, 0]
        k = self._NEAR_TERMS
        coef = self._coef(d, k)[:, 0]
        terms = self._crow[:k + 1, row, :] @ w  # (K + 1,): C M^j w
        return float(terms[:k] @ coef), float(terms[1:] @ coef)

    def bound(self, ta: np.ndarray, tb: np.ndarray, order: int = 2) -> np.ndarray:
        """Bound on ``|q^(order)|`` (order <= 3) of every row over each ``[ta, tb]``.

        From the Taylor series about the grid point nearest ``ta``: the sum of the
        magnitudes of its terms at the largest distance reached in the interval.
        """
        ta = np.asarray(ta, float)
        tb = np.asarray(tb, float)
        idx, d = self._split(ta)
        dmax = np.maximum(np.abs(d), np.abs(d + (tb - ta)))
        w = self._states_at(idx)
        rows = self._crow[order:order + self._TERMS]
        terms = np.abs(rows.reshape(-1, rows.shape[2]) @ w).reshape(rows.shape[0],
                                                                    rows.shape[1], -1)
        return np.einsum("kpt,kt->pt", terms, self._coef(dmax))

    def state(self, tau: float) -> np.ndarray:
        """Augmented state at local time ``tau``."""
        idx, d = self._split(np.array([tau]))
        w = self._states_at(idx)[:, 0]
        coef = self._coef(d)[:, 0]
        return np.einsum("knm,m,k->n", np.stack(self._mpow[:self._TERMS]), w, coef)

    def undamped_range(self) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
        raise NotImplementedError


#: Powers of the series terms, as a column.
_EXPONENTS = np.arange(64)[:, None]

#: :func:`_expm_tables` of modes by identity (the modes themselves are cached).
_EXPM_TABLES: dict[int, tuple[Mode, tuple]] = {}


def _expm_tables(mode: Mode, terms: int) -> tuple:
    """What an :class:`ExpmSegment` of ``mode`` needs whatever its start: ``|M|``, the
    fastest rate and the grid step ``h`` it implies, ``expm(M h)``, the powers ``M^j``
    and the rows ``Cw M^j`` (``j <= terms + 3``), and the factorials."""
    hit = _EXPM_TABLES.get(id(mode))
    if hit is not None and hit[0] is mode:
        return hit[1]
    m = mode.m
    norm = mode.m_norm if mode.m_norm > 1.0 else float(np.linalg.norm(m, 2))
    fastest = max(mode.rate, 1e-3)
    h = min(2.0 * np.pi / fastest / 12.0, 0.5 / max(norm, 1e-12))
    fastest = 2.0 * np.pi / (12.0 * h)  # the searches' grids use h
    mpow = [np.eye(m.shape[0])]
    for _ in range(terms + 4):
        mpow.append(mpow[-1] @ m)
    crow = np.stack([mode.cw @ p for p in mpow])  # rows of Cw M^j, j = 0 .. terms + 3
    fact = np.cumprod(np.r_[1.0, np.arange(1, terms)])
    tables = (norm, fastest, h, expm(m * h), mpow, crow, fact)
    if len(_EXPM_TABLES) > 1024:
        _EXPM_TABLES.clear()
    _EXPM_TABLES[id(mode)] = (mode, tables)
    return tables


def segment(mode: Mode, w0: np.ndarray, ratio: float) -> ModalSegment | ExpmSegment:
    """The exact solution of ``mode`` from ``w0``: modal form when there is one."""
    if mode.modal is not None:
        return ModalSegment(mode, w0, ratio)
    return ExpmSegment(mode, w0, ratio)
