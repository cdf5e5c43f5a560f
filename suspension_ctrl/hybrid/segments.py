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
    """Matrix-exponential solution of a mode from augmented state ``w0``.

    The states on a uniform grid ``tau_i = i h`` come from stepping with ``expm(M h)``;
    between grid points ``w(tau_i + d) = sum_k d^k M^k w_i / k!``, summed to rounding
    (``|M d| <= 1/4``), so any time and any derivative costs a few array operations.
    """

    _TERMS = 24

    def __init__(self, mode: Mode, w0: np.ndarray, ratio: float) -> None:
        self.m = mode.m
        self.cw = mode.cw
        self.w0 = np.asarray(w0, float)
        self.norm = float(np.linalg.norm(mode.m, 2))
        self.scale = np.linalg.norm(mode.cw, axis=1) * float(np.linalg.norm(w0))
        self.fastest = max(float(np.max(np.abs(np.linalg.eigvals(mode.m)))), 1e-3)
        self.h = min(2.0 * np.pi / self.fastest / 12.0, 0.5 / max(self.norm, 1e-12))
        self.fastest = 2.0 * np.pi / (12.0 * self.h)  # the searches' grids use h
        self._step = expm(self.m * self.h)
        self._grid = np.empty((self.w0.size, 64))
        self._grid[:, 0] = self.w0
        self._filled = 1
        k = self._TERMS + 4
        self._mpow = [np.eye(self.m.shape[0])]
        for _ in range(k):
            self._mpow.append(self._mpow[-1] @ self.m)
        # rows of Cw M^j, j = 0 .. TERMS + 3
        self._crow = np.stack([self.cw @ p for p in self._mpow])
        self._fact = np.cumprod(np.r_[1.0, np.arange(1, self._TERMS)])
        self._row_norm = np.linalg.norm(self._crow[:4], axis=2)

    def _states_at(self, idx: np.ndarray) -> np.ndarray:
        need = int(idx.max()) + 1 if idx.size else 0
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

    def _coef(self, d: np.ndarray) -> np.ndarray:
        return d[None, :] ** np.arange(self._TERMS)[:, None] / self._fact[:, None]

    def values(self, tau: np.ndarray, order: int = 0) -> np.ndarray:
        """Derivative ``order`` (0-3) of every row at local times ``tau``."""
        idx, d = self._split(tau)
        w = self._states_at(idx)  # (n+3, T)
        coef = self._coef(d)  # (K, T)
        rows = self._crow[order:order + self._TERMS]  # (K, p, n+3)
        return np.einsum("kpn,nt,kt->pt", rows, w, coef)

    def rows(self, idx: np.ndarray, tau: np.ndarray, order: int) -> np.ndarray:
        """Derivative ``order`` of row ``idx[i]`` at ``tau[i]``."""
        gi, d = self._split(tau)
        w = self._states_at(gi)
        coef = self._coef(d)
        rows = self._crow[order:order + self._TERMS][:, idx, :]  # (K, T, n+3)
        return np.einsum("ktn,nt,kt->t", rows, w, coef)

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
        terms = np.abs(np.einsum("kpn,nt->kpt", self._crow[order:order + self._TERMS], w))
        return np.einsum("kpt,kt->pt", terms, self._coef(dmax))

    def state(self, tau: float) -> np.ndarray:
        """Augmented state at local time ``tau``."""
        idx, d = self._split(np.array([tau]))
        w = self._states_at(idx)[:, 0]
        coef = self._coef(d)[:, 0]
        return np.einsum("knm,m,k->n", np.stack(self._mpow[:self._TERMS]), w, coef)

    def undamped_range(self) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover
        raise NotImplementedError


def segment(mode: Mode, w0: np.ndarray, ratio: float) -> ModalSegment | ExpmSegment:
    """The exact solution of ``mode`` from ``w0``: modal form when there is one."""
    if mode.modal is not None:
        return ModalSegment(mode, w0, ratio)
    return ExpmSegment(mode, w0, ratio)
