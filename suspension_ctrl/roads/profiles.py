"""Road inputs: the versed-sine bump, the trapezoidal hump and sampled profiles.

The versed sine has its own exact engine (:mod:`suspension_ctrl.engine.modal`); profiles
that are piece-wise linear in distance (:class:`TrapezoidBump`, :class:`SampledProfile`)
are solved exactly by :mod:`suspension_ctrl.engine.response`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError


def _scalar(a: np.ndarray) -> float | np.ndarray:
    return float(a) if np.ndim(a) == 0 else a


@dataclass(frozen=True, eq=False)
class RoadPieces:
    """The road under one wheel, piece by piece, at one speed.

    From ``start[k]`` [s] (time from the wheel reaching the road feature; the first is
    0) to the next start, the road height is, exactly,

        y(t) = a[k] + b[k] s + Re(c[k] exp(i omega s)),    s = t - start[k],

    and the last piece lasts for ever. Before ``t = 0`` the road is flat at 0. The
    exact engines take each wheel's pieces, delayed by its position, as the input.

    Attributes
    ----------
    start : ndarray, shape (K,)
        Start of each piece [s].
    a : ndarray, shape (K,)
        Height at the piece's start, without the sinusoid [m].
    b : ndarray, shape (K,)
        Slope [m/s].
    c : ndarray, shape (K,)
        Complex amplitude of the sinusoid [m].
    omega : float
        Its frequency [rad/s] (0 when no piece has one).
    """

    start: np.ndarray
    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    omega: float

    @property
    def end(self) -> float:
        """Start of the last piece [s]: the wheel has left the feature."""
        return float(self.start[-1])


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

    def pieces(self, speed: float) -> RoadPieces:
        """The bump under a wheel at ``speed`` [m/s]: ``h/2 - h/2 cos(w t)`` on
        ``[0, tp]``, then flat."""
        return self.pieces_at(np.array([v.positive_scalar("speed", speed)]))[0]

    def pieces_at(self, speeds: np.ndarray) -> list[RoadPieces]:
        """:meth:`pieces` at every speed of ``speeds`` [m/s] (1-D, each > 0)."""
        speeds = np.atleast_1d(v.positive("speed", speeds)).astype(float)
        h2 = 0.5 * self.height
        a, b, c = np.array([h2, 0.0]), np.zeros(2), np.array([-h2, 0.0], complex)
        return [RoadPieces(np.array([0.0, self.length / s]), a, b, c,
                           2.0 * math.pi * s / self.length) for s in speeds]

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


class _PiecewiseLinearRoad:
    """Shared behaviour of road profiles that are piece-wise linear in distance."""

    length: float

    def knots(self) -> tuple[np.ndarray, np.ndarray]:  # pragma: no cover - abstract
        raise NotImplementedError

    def duration(self, speed: float | np.ndarray) -> float | np.ndarray:
        """Time to cross the profile ``L / v`` [s] at ``speed`` [m/s] (float for a scalar)."""
        return _scalar(self.length / v.positive("speed", speed))

    def time_knots(self, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Knot times [s] (from the wheel reaching the profile) and heights [m] at ``speed``."""
        s, y = self.knots()
        return s / v.positive_scalar("speed", speed), y

    def pieces(self, speed: float) -> RoadPieces:
        """The profile under a wheel at ``speed`` [m/s]: linear between the knots, then
        flat at the last height."""
        return self.pieces_at(np.array([v.positive_scalar("speed", speed)]))[0]

    def pieces_at(self, speeds: np.ndarray) -> list[RoadPieces]:
        """:meth:`pieces` at every speed of ``speeds`` [m/s] (1-D, each > 0)."""
        speeds = np.atleast_1d(v.positive("speed", speeds)).astype(float)
        s, yk = self.knots()
        yk = np.asarray(yk, float)
        rise = np.append(np.diff(yk) / np.diff(s), 0.0)  # per metre
        zero = np.zeros(s.size, complex)
        return [RoadPieces(s / sp, yk, rise * sp, zero, 0.0) for sp in speeds]

    def displacement(self, t: np.ndarray, speed: float) -> tuple[np.ndarray, np.ndarray]:
        """Road height ``y`` [m] and its rate ``y'`` [m/s] under the wheel at times ``t`` [s].

        Before the profile ``y = 0``; after it ``y`` stays at the last knot's height. At
        a knot ``y'`` takes the value of the segment that starts there.
        """
        t = v.as_float_array("t", t)
        tk, yk = self.time_knots(speed)
        y = np.interp(t, tk, yk, left=0.0, right=float(yk[-1]))
        slope = np.diff(yk) / np.diff(tk)
        k = np.searchsorted(tk, t, side="right") - 1
        inside = (k >= 0) & (k < slope.size)
        yd = np.where(inside, slope[np.clip(k, 0, slope.size - 1)], 0.0)
        return y, yd


@dataclass(frozen=True)
class TrapezoidBump(_PiecewiseLinearRoad):
    """Trapezoidal hump: equal ramps up and down and a flat top (reference section 3.5).

    Over distance ``s``: a ramp from 0 to ``height`` over ``(length - top) / 2``, the flat
    top of length ``top``, and the ramp back down; ``top = 0`` is a triangle.

    Parameters
    ----------
    length : float
        Overall length ``L`` [m], > 0.
    height : float
        Height ``h`` [m], > 0.
    top : float, optional
        Length of the flat top [m], ``0 <= top < length``; default ``length / 3``.
    """

    length: float
    height: float
    top: float | None = None

    def __post_init__(self) -> None:
        length = v.positive_scalar("length", self.length)
        object.__setattr__(self, "length", length)
        object.__setattr__(self, "height", v.positive_scalar("height", self.height))
        top = length / 3.0 if self.top is None else v.nonnegative_scalar("top", self.top)
        if not top < length:
            raise ParameterError(
                f"`top`: the flat top must be shorter than the bump's length {length:g} m, "
                f"got {top:g} m")
        object.__setattr__(self, "top", top)

    @property
    def ramp(self) -> float:
        """Length of each ramp ``(L - top) / 2`` [m]."""
        return 0.5 * (self.length - self.top)

    def knots(self) -> tuple[np.ndarray, np.ndarray]:
        """Distances [m] and heights [m] of the corners."""
        if self.top == 0.0:
            return (np.array([0.0, 0.5 * self.length, self.length]),
                    np.array([0.0, self.height, 0.0]))
        return (np.array([0.0, self.ramp, self.ramp + self.top, self.length]),
                np.array([0.0, self.height, self.height, 0.0]))

    def __str__(self) -> str:
        return f"trapezoid:{self.length:g}:{self.height:g}:{self.top:g}"


@dataclass(frozen=True, eq=False, init=False)
class SampledProfile(_PiecewiseLinearRoad):
    """Any road profile given by samples, linear between them.

    Heights are taken relative to the first sample (the road before the profile);
    after the last sample the road stays at the last height.

    Parameters
    ----------
    distance : array_like
        Distances along the road [m], strictly increasing, at least 2.
    height : array_like
        Road heights [m] at those distances.
    """

    distance: np.ndarray
    height_samples: np.ndarray

    def __init__(self, distance: object, height: object) -> None:
        s = v.as_float_array("distance", distance)
        y = v.as_float_array("height", height)
        if s.ndim != 1 or s.size < 2:
            raise ParameterError(
                f"`distance`: needs a 1-D array of at least 2 samples, got shape {s.shape}")
        if y.shape != s.shape:
            raise ParameterError(
                f"`height`: needs one value per distance ({s.size}), got shape {y.shape}")
        bad = np.flatnonzero(np.diff(s) <= 0)
        if bad.size:
            i = int(bad[0])
            raise ParameterError(
                f"`distance`: must increase strictly, got {s[i]:g} then {s[i + 1]:g} m "
                f"at samples {i} and {i + 1}")
        object.__setattr__(self, "distance", s - s[0])
        object.__setattr__(self, "height_samples", y - y[0])
        object.__setattr__(self, "length", float(s[-1] - s[0]))

    @property
    def height(self) -> float:
        """Largest height of the profile above (or depth below) the road before it [m]."""
        return float(np.max(np.abs(self.height_samples)))

    def knots(self) -> tuple[np.ndarray, np.ndarray]:
        """Distances [m] from the first sample and heights [m] above it."""
        return self.distance, self.height_samples

    def __repr__(self) -> str:
        return (f"SampledProfile({self.distance.size} samples over {self.length:g} m, "
                f"height {self.height:g} m)")


def parse_bump(text: str) -> VersedSineBump | TrapezoidBump:
    """Parse ``trapezoid:LENGTH:HEIGHT[:TOP]`` or ``versed-sine:LENGTH:HEIGHT`` (metres).

    Raises
    ------
    ParameterError
        Naming ``--bump`` and the text for an unknown shape, a wrong number of fields
        or a value that is not a positive number.
    """
    parts = [p.strip() for p in str(text).split(":")]
    kind, fields = parts[0].lower(), parts[1:]
    shapes = {"trapezoid": (2, 3), "versed-sine": (2, 2)}
    if kind not in shapes:
        raise ParameterError(
            f"`--bump`: unknown shape {parts[0]!r} in {text!r}; use "
            "trapezoid:LENGTH:HEIGHT[:TOP] or versed-sine:LENGTH:HEIGHT")
    lo, hi = shapes[kind]
    if not lo <= len(fields) <= hi:
        form = "LENGTH:HEIGHT[:TOP]" if kind == "trapezoid" else "LENGTH:HEIGHT"
        raise ParameterError(f"`--bump`: expected {kind}:{form} (metres), got {text!r}")
    values = []
    for name, field in zip(("length", "height", "top"), fields, strict=False):
        try:
            values.append(float(field))
        except ValueError:
            raise ParameterError(
                f"`--bump`: {name} must be a number in metres, got {field!r} in {text!r}"
            ) from None
    try:
        if kind == "trapezoid":
            return TrapezoidBump(*values)
        return VersedSineBump(height=values[1], length=values[0])
    except ParameterError as exc:
        raise ParameterError(f"`--bump` {text!r}: {exc}") from None
