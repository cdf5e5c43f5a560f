"""Exact solution of one linear mode of a hybrid plant from any state and bump phase.

Within a mode (a damper region in a phase of the bump) the plant is linear and driven
by ``cos(r theta)``, ``sin(r theta)`` and constants. The augmented state ``w = (x,
cos(r theta), sin(r theta), 1)`` (the two input components are zero after the bump)
obeys ``w' = M w``; every output row (the damper's relative velocity first, then the
plant's outputs) is ``q = Cw w``.

:class:`ModalSegment` evaluates ``q`` and its derivatives in closed form,

    q(tau) = Q0 + Re(Q1 exp(i r tau)) + Re(sum_k N_k exp(lambda_k tau)),

from the particular solution and the eigen-decomposition of the mode's ``A``;
:class:`ExpmSegment` evaluates ``w = expm(M tau) w0`` for the modes without a modal
form (a defective ``A``, or an undamped mode resonating with the bump).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import expm

from suspension_ctrl.hybrid.dampers import PiecewiseAffine
from suspension_ctrl.hybrid.plants import Plant

_EIG_CONDITION_LIMIT = 1e6
_SHIFT_CONDITION_LIMIT = 1e10


@dataclass
class Mode:
    """One linear mode: phase, damper region and its matrices.

    Attributes
    ----------
    phase : str
        ``"during"`` or ``"after"`` the bump.
    region : int
        Damper region index in the phase's law.
    label : str
        Region name.
    lo, hi : float
        Velocity bounds of the region.
    m : ndarray, shape (n+3, n+3)
        Augmented generator.
    cw : ndarray, shape (p+1, n+3)
        Output rows over the augmented state; row 0 is the relative velocity.
    modal : tuple or None
        ``(lam, vec, vinv, cv, x0, shift_inv, ck)`` for the modal form, or ``None``.
    """

    phase: str
    region: int
    label: str
    lo: float
    hi: float
    m: np.ndarray
    cw: np.ndarray
    modal: tuple | None
    damped: bool
    frequencies: np.ndarray
    row_norm: float = 1.0
    m_norm: float = 1.0


def build_mode(plant: Plant, law: PiecewiseAffine, phase: str, region: int,
               ratio: float) -> Mode:
    """Matrices of ``plant`` with region ``region`` of ``law`` in ``phase``."""
    n = plant.n
    s = float(law.slopes[region])
    b = float(law.intercepts[region])
    r = ratio
    ak = plant.a - s * np.outer(plant.e, plant.g)
    bk = plant.bu - s * np.outer(plant.e, plant.h)
    ck = plant.c + s * np.outer(plant.cf, plant.g)
    dk = plant.d + s * np.outer(plant.cf, plant.h)
    # input u = u0 + uc cos + us sin during the bump, zero after
    if phase == "during":
        u0 = np.array([0.5, 0.0, 0.0])
        uc = np.array([-0.5, 0.0, 0.5 * r * r])
        us = np.array([0.0, 0.5 * r, 0.0])
    else:
        u0 = uc = us = np.zeros(3)
    m = np.zeros((n + 3, n + 3))
    m[:n, :n] = ak
    m[:n, n] = bk @ uc
    m[:n, n + 1] = bk @ us
    m[:n, n + 2] = bk @ u0 - b * plant.e
    if phase == "during":
        m[n, n + 1] = -r
        m[n + 1, n] = r
    rows = np.vstack([np.concatenate([plant.g, [0, 0, 0]]),
                      np.hstack([ck, np.zeros((ck.shape[0], 3))])])
    rows[0, n] = plant.h @ uc
    rows[0, n + 1] = plant.h @ us
    rows[0, n + 2] = plant.h @ u0
    rows[1:, n] = dk @ uc
    rows[1:, n + 1] = dk @ us
    rows[1:, n + 2] = dk @ u0 + plant.cf * b
    lo, hi = law.bounds(region)
    lam, vec = np.linalg.eig(ak)
    damped = bool(np.all(lam.real < -1e-12 * np.maximum(np.abs(lam), 1.0)))
    freqs = np.unique(np.round(np.abs(lam.imag[lam.imag > 1e-12]), 12))
    modal = None
    cond = np.linalg.cond(vec)
    if np.isfinite(cond) and cond < _EIG_CONDITION_LIMIT:
        shift = 1j * r * np.eye(n) - ak if phase == "during" else None
        if shift is None or np.linalg.cond(shift) < _SHIFT_CONDITION_LIMIT:
            vinv = np.linalg.inv(vec)
            x0 = -np.linalg.solve(ak, m[:n, n + 2])
            shift_inv = None if shift is None else np.linalg.inv(shift)
            cfull = rows[:, :n]
            modal = (lam, vec, vinv, cfull @ vec, x0, shift_inv, cfull)
    return Mode(phase, region, law.labels[region], lo, hi, m, rows, modal, damped, freqs,
                float(np.linalg.norm(rows[0])), max(float(np.linalg.norm(m, 2)), 1.0))


class ModalSegment:
    """Closed-form solution of a mode from augmented state ``w0`` (local time ``tau``)."""

    def __init__(self, mode: Mode, w0: np.ndarray, ratio: float) -> None:
        lam, vec, vinv, cv, x0, shift_inv, ck = mode.modal
        n = lam.size
        self.n = n
        self.lam = lam
        self.vec = vec
        cw = mode.cw
        self.during = mode.phase == "during"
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
    """Matrix-exponential solution of a mode from augmented state ``w0``."""

    def __init__(self, mode: Mode, w0: np.ndarray, ratio: float) -> None:
        self.m = mode.m
        self.cw = mode.cw
        self.w0 = w0
        self.norm = float(np.linalg.norm(mode.m, 2))
        self._rows = [mode.cw]
        for _ in range(3):
            self._rows.append(self._rows[-1] @ mode.m)
        self.scale = np.linalg.norm(mode.cw, axis=1) * float(np.linalg.norm(w0))
        self.fastest = float(np.max(np.abs(np.linalg.eigvals(mode.m))))
        self.fastest = max(self.fastest, 1e-3)

    def _states(self, tau: np.ndarray) -> np.ndarray:
        tau = np.asarray(tau, float)
        out = np.empty((self.w0.size, tau.size))
        if tau.size > 2 and np.allclose(np.diff(tau), tau[1] - tau[0], rtol=1e-12, atol=0):
            step = expm(self.m * (tau[1] - tau[0]))
            w = expm(self.m * tau[0]) @ self.w0
            for i in range(tau.size):
                out[:, i] = w
                w = step @ w
            return out
        for i, t in enumerate(tau):
            out[:, i] = expm(self.m * t) @ self.w0
        return out

    def values(self, tau: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative ``order`` (0-3) of every row at local times ``tau``."""
        return self._rows[order] @ self._states(tau)

    def rows(self, idx: np.ndarray, tau: np.ndarray, order: int) -> np.ndarray:
        """Derivative ``order`` of row ``idx[i]`` at ``tau[i]``."""
        w = self._states(tau)
        return np.einsum("ij,ji->i", self._rows[order][idx], w)

    def bound(self, ta: np.ndarray, tb: np.ndarray, order: int = 2) -> np.ndarray:
        """Bound on ``|q^(order)|`` (order <= 3) of every row over each ``[ta, tb]``."""
        wa = np.linalg.norm(self._states(ta), axis=0)
        grow = np.exp(self.norm * (tb - ta))
        return np.linalg.norm(self._rows[order], axis=1)[:, None] * (wa * grow)[None, :]

    def state(self, tau: float) -> np.ndarray:
        """Augmented state at local time ``tau``."""
        return expm(self.m * tau) @ self.w0

    def undamped_range(self) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
        raise NotImplementedError


def segment(mode: Mode, w0: np.ndarray, ratio: float) -> ModalSegment | ExpmSegment:
    """The exact solution of ``mode`` from ``w0``: modal form when there is one."""
    if mode.modal is not None:
        return ModalSegment(mode, w0, ratio)
    return ExpmSegment(mode, w0, ratio)
