"""One result type for the exact extremes of an output, from every engine."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Extremes:
    """Largest and smallest value of one output during the passage and after it.

    The *primary* phase runs from the first wheel reaching the road feature to the last
    wheel leaving it (``0 <= t <= T``), the *residual* phase from then on (``t >= T``);
    both include their one-sided limits at ``T``. Fields are floats for one point or
    arrays over a sweep (the same shape for all). Values are in the output's unit (or
    normalised, as the engine that made them says); times are from the first wheel
    reaching the feature, in seconds (or normalised time). After the bump of an undamped
    model the oscillation never decays: the residual values are its supremum and infimum
    and their times are ``nan``.
    """

    primary_max: float | np.ndarray
    primary_max_time: float | np.ndarray
    primary_min: float | np.ndarray
    primary_min_time: float | np.ndarray
    residual_max: float | np.ndarray
    residual_max_time: float | np.ndarray
    residual_min: float | np.ndarray
    residual_min_time: float | np.ndarray

    @property
    def primary(self) -> float | np.ndarray:
        """``max |q|`` during the passage."""
        return _scalar(np.maximum(np.abs(self.primary_max), np.abs(self.primary_min)))

    @property
    def residual(self) -> float | np.ndarray:
        """``max |q|`` after the passage."""
        return _scalar(np.maximum(np.abs(self.residual_max), np.abs(self.residual_min)))

    @property
    def peak(self) -> float | np.ndarray:
        """``max |q|`` over all time."""
        return _scalar(np.maximum(self.primary, self.residual))

    def _at_peak(self, phases: tuple[str, ...]) -> float | np.ndarray:
        vals = np.stack([np.abs(np.asarray(getattr(self, f"{p}_{s}"), float))
                         for p in phases for s in ("max", "min")])
        times = np.stack([np.asarray(getattr(self, f"{p}_{s}_time"), float)
                          for p in phases for s in ("max", "min")])
        pick = np.argmax(vals, axis=0)
        return _scalar(np.take_along_axis(times, pick[None], axis=0)[0])

    @property
    def peak_time(self) -> float | np.ndarray:
        """Time of the overall peak of ``|q|``."""
        return self._at_peak(("primary", "residual"))

    @property
    def primary_time(self) -> float | np.ndarray:
        """Time of the largest ``|q|`` during the passage."""
        return self._at_peak(("primary",))

    @property
    def residual_time(self) -> float | np.ndarray:
        """Time of the largest ``|q|`` after the passage."""
        return self._at_peak(("residual",))

    def scaled(self, value: float = 1.0, time: float = 1.0,
               time_offset: float | np.ndarray = 0.0) -> Extremes:
        """Values times ``value``, times ``time * t + time_offset`` (a change of units).

        Parameters
        ----------
        value : float
            Factor on every value (> 0 keeps max and min in place).
        time : float
            Factor on every time.
        time_offset : float or ndarray
            Added to every time after the factor.
        """
        def tv(x):
            return _scalar(np.asarray(x, float) * time + time_offset)

        def vv(x):
            return _scalar(np.asarray(x, float) * value)

        return Extremes(vv(self.primary_max), tv(self.primary_max_time), vv(self.primary_min),
                        tv(self.primary_min_time), vv(self.residual_max),
                        tv(self.residual_max_time), vv(self.residual_min),
                        tv(self.residual_min_time))

    def __getitem__(self, index) -> Extremes:
        """The extremes of one point (or a slice) of a sweep."""
        return Extremes(*(_scalar(np.asarray(getattr(self, f))[index]) for f in _FIELDS))


_FIELDS = ("primary_max", "primary_max_time", "primary_min", "primary_min_time",
           "residual_max", "residual_max_time", "residual_min", "residual_min_time")


def _scalar(a: np.ndarray) -> float | np.ndarray:
    return float(a) if np.ndim(a) == 0 else a
