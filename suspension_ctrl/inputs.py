"""Road inputs: the versed-sine bump, its derivatives and its timing."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from suspension_ctrl import _validate as v


def _scalar(a: np.ndarray) -> float | np.ndarray:
    return float(a) if np.ndim(a) == 0 else a


@dataclass(frozen=True)
class VersedSineBump:
    """Versed-sine bump ``y = h/2 (1 - cos(2 pi s / L))`` for ``0 <= s <= L``.

    At speed ``v`` the wheel takes ``tp = L / v`` [s] to cross it, so in time
    ``y(t) = h/2 (1 - cos(w t))`` for ``0 <= t <= tp`` with ``w = 2 pi / tp``, and
    ``y = 0`` outside.

    Parameters
    ----------
    height : float
        Bump height ``hb`` [m], > 0.
    length : float
        Bump length ``lb`` [m], > 0.
    """

    height: float
    length: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "height", v.positive_scalar("height", self.height))
        object.__setattr__(self, "length", v.positive_scalar("length", self.length))

    def duration(self, speed: float | np.ndarray) -> float | np.ndarray:
        """Time to cross the bump ``tp = L / v`` [s] at ``speed`` [m/s] (float for a scalar)."""
        return _scalar(self.length / v.positive("speed", speed))

    def frequency(self, speed: float | np.ndarray) -> float | np.ndarray:
        """Input frequency ``w = 2 pi v / L`` [rad/s] at ``speed`` [m/s] (float for a scalar)."""
        return _scalar(2.0 * math.pi * v.positive("speed", speed) / self.length)

    def speed_for_ratio(self, ratio: float | np.ndarray, wn: float) -> float | np.ndarray:
        """Speed [m/s] at which ``w / wn`` equals ``ratio`` for natural frequency ``wn`` [rad/s]."""
        r = v.positive("ratio", ratio)
        return _scalar(r * v.positive_scalar("wn", wn) * self.length / (2.0 * math.pi))

    def displacement(self, t: np.ndarray, speed: float) -> tuple[np.ndarray, ...]:
        """Base displacement and its first three time derivatives at times ``t`` [s].

        Returns
        -------
        tuple of ndarray
            ``y`` [m], ``y'`` [m/s], ``y''`` [m/s^2], ``y'''`` [m/s^3]; zero outside
            ``[0, tp]`` (``y''`` jumps at both ends).
        """
        t = v.as_float_array("t", t)
        speed = v.positive_scalar("speed", speed)
        w = self.frequency(speed)
        tp = self.length / speed
        on = (t >= 0) & (t <= tp)
        h2 = 0.5 * self.height
        wt = w * t
        y = np.where(on, h2 * (1 - np.cos(wt)), 0.0)
        yd = np.where(on, h2 * w * np.sin(wt), 0.0)
        ydd = np.where(on, h2 * w**2 * np.cos(wt), 0.0)
        yddd = np.where(on, -h2 * w**3 * np.sin(wt), 0.0)
        return y, yd, ydd, yddd
