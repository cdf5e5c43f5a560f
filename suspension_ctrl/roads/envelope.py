"""Tyre envelopment: the effective road that the wheel centre of a finite tyre follows.

Positions ``x`` [m] are the wheel centre's horizontal position measured from the bump's
start (negative before it); heights [m] are above the undisturbed road. The road ``y(s)``
is the bump's profile, 0 before it and, after it, its last height (0 for the bumps).

* ``point``: the road itself, ``y(x)``.
* ``disc:R``: a rigid disc of radius ``R`` rolling on the road. Its centre is at height
  ``R + h(x)`` with

      h(x) = max over s in [x - R, x + R] of  y(s) + sqrt(R^2 - (s - x)^2) - R,

  so ``h = 0`` on the flat road. The maximiser is a point where the disc is tangent to a
  smooth piece of the profile, ``y'(s) = (s - x) / sqrt(R^2 - (s - x)^2)``, i.e. the
  centre is on the piece's offset curve ``x = s - R sin(theta)``, ``tan(theta) = y'(s)``;
  or it is a corner (a knot of a piece-wise linear profile, the bump's feet). Where the
  disc bridges a hollow it touches two points at once and ``h`` has a kink.
  :func:`effective_height` takes the largest of all these candidates: on a straight
  piece the tangency is in closed form (``s = x + R sin(theta)``, clipped to the piece,
  where ``g(s) = y(s) + sqrt(R^2 - (s - x)^2)`` is concave); on the versed sine it is
  the root of ``s - R sin(theta(s)) = x``, found by bisection to machine precision on
  sub-pieces where that map is monotone (split where the radius of curvature equals
  ``R``).
* ``patch:LENGTH``: the mean of the road over the whole contact length ``2a = LENGTH``,
  centred on the wheel centre, ``(1 / 2a) * integral from x - a to x + a of y(s) ds``,
  in closed form piece by piece (piece-wise quadratic for piece-wise linear roads).

:func:`effective_road` samples the effective road into a
:class:`~suspension_ctrl.roads.profiles.SampledProfile` for the exact engines, with knots
placed adaptively so that its linear interpolant is within a stated tolerance of the
exact effective road, together with the wheel-centre position where it starts.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.roads.profiles import SampledProfile, TrapezoidBump, VersedSineBump

#: Tyre kinds: the field each one takes (``None``: no field).
TYRE_KINDS = {"point": None, "disc": "radius", "patch": "length"}

#: Default tolerance of the sampled effective road, relative to the road's height.
DEFAULT_RTOL = 1e-6

#: Largest number of knots :func:`effective_road` places.
MAX_KNOTS = 2_000_000


@dataclass(frozen=True)
class Tyre:
    """How the tyre meets the road.

    Parameters
    ----------
    kind : {"point", "disc", "patch"}
        ``point``: point contact (the road itself); ``disc``: a rigid disc rolling on the
        road; ``patch``: the road averaged over the contact length.
    size : float, optional
        ``disc``: the radius ``R`` [m]; ``patch``: the whole contact length ``2a`` [m],
        centred on the wheel centre. Each > 0 and finite; none for ``point``.
    """

    kind: str
    size: float | None = None

    def __post_init__(self) -> None:
        if self.kind not in TYRE_KINDS:
            raise ParameterError(f"`tyre`: unknown kind {self.kind!r}; use point, disc or patch")
        field = TYRE_KINDS[self.kind]
        if field is None:
            if self.size is not None:
                raise ParameterError(f"`tyre`: point contact takes no size, got {self.size!r}")
            return
        if self.size is None:
            raise ParameterError(f"`tyre`: {self.kind} needs its {field} [m]")
        object.__setattr__(self, "size", v.positive_scalar(field, self.size))

    @property
    def radius(self) -> float:
        """Radius of the disc [m] (``disc`` only)."""
        if self.kind != "disc":
            raise ParameterError(f"`tyre`: {self} has no radius")
        return float(self.size)

    @property
    def contact_length(self) -> float:
        """Whole contact length ``2a`` [m] (``patch`` only)."""
        if self.kind != "patch":
            raise ParameterError(f"`tyre`: {self} has no contact length")
        return float(self.size)

    def __str__(self) -> str:
        return self.kind if self.size is None else f"{self.kind}:{self.size:g}"


POINT = Tyre("point")


def parse_tyre(text: str) -> Tyre:
    """Parse ``point``, ``disc:RADIUS`` or ``patch:LENGTH`` (metres).

    ``LENGTH`` is the whole contact length ``2a``, the window centred on the wheel centre.

    Raises
    ------
    ParameterError
        Naming ``--tyre`` and the text for an unknown kind, a missing or extra field, or a
        value that is not a finite number > 0.
    """
    parts = [p.strip() for p in str(text).split(":")]
    kind, fields = parts[0].lower(), parts[1:]
    if kind not in TYRE_KINDS:
        raise ParameterError(f"`--tyre`: unknown kind {parts[0]!r} in {text!r}; use point, "
                             "disc:RADIUS or patch:LENGTH (metres)")
    field = TYRE_KINDS[kind]
    if field is None:
        if fields:
            raise ParameterError(f"`--tyre`: point takes no fields, got {text!r}")
        return POINT
    if len(fields) != 1:
        raise ParameterError(
            f"`--tyre`: expected {kind}:{field.upper()} (metres), got {text!r}")
    try:
        size = float(fields[0])
    except ValueError:
        raise ParameterError(
            f"`--tyre`: {field} must be a number in metres, got {fields[0]!r} in {text!r}"
        ) from None
    if not (math.isfinite(size) and size > 0):
        raise ParameterError(f"`--tyre` {text!r}: {field} must be > 0 and finite, got {size:g}")
    return Tyre(kind, size)


@dataclass(frozen=True, eq=False)
class EffectiveRoad:
    """An effective road sampled for the exact engines.

    Attributes
    ----------
    profile : SampledProfile
        The effective road [m], linear between knots; its distance 0 is the wheel centre
        at ``offset``.
    offset : float
        Wheel-centre position of the profile's first sample, from the bump's start [m]
        (<= 0: a disc or patch meets the bump before the wheel centre reaches it). A
        response time ``t`` from the wheel reaching the profile is ``t + offset / V``
        from the wheel centre reaching the bump's start at speed ``V``.
    tolerance : float
        Largest distance [m] between the profile's linear interpolant and the exact
        effective road (checked at three points inside every knot interval).
    tyre : Tyre
        The tyre.
    """

    profile: SampledProfile
    offset: float
    tolerance: float
    tyre: Tyre

    @property
    def knots(self) -> tuple[np.ndarray, np.ndarray]:
        """Wheel-centre positions from the bump's start [m] and heights [m] of the knots."""
        s, h = self.profile.knots()
        return s + self.offset, h


class _Road:
    """A road as straight pieces (the flat road before and after included) and, for
    the versed sine, one sinusoidal piece ``A (1 - cos(k s))`` on ``[0, L]``.

    Straight piece ``j``: on ``[lo[j], hi[j]]`` (the flat ones infinite), height
    ``y0[j] + slope[j] (s - ref[j])``.
    """

    def __init__(self, road: object) -> None:
        if isinstance(road, VersedSineBump):
            self.length = float(road.length)
            self.scale = float(road.height)
            self.end = 0.0
            self.amp = 0.5 * road.height
            self.k = 2.0 * math.pi / road.length
            self.knots = np.array([0.0, self.length])
            lo, hi = [-np.inf, self.length], [0.0, np.inf]
            ref, y0, slope = [0.0, self.length], [0.0, 0.0], [0.0, 0.0]
        elif isinstance(road, (TrapezoidBump, SampledProfile)):
            s, y = (np.asarray(a, float) for a in road.knots())
            s, y = s - s[0], y - y[0]
            self.length = float(s[-1])
            self.scale = float(np.max(np.abs(y)))
            if self.scale == 0.0:
                raise ParameterError("`road`: the profile is flat")
            self.end = float(y[-1])
            self.amp = 0.0
            self.k = 0.0
            self.knots = s
            lo = [-np.inf, *s[:-1], s[-1]]
            hi = [0.0, *s[1:], np.inf]
            ref, y0 = [0.0, *s[:-1], s[-1]], [0.0, *y[:-1], y[-1]]
            slope = [0.0, *(np.diff(y) / np.diff(s)), 0.0]
        else:
            raise ParameterError(
                "`road`: must be a VersedSineBump, TrapezoidBump or SampledProfile, got "
                f"{type(road).__name__}")
        self.lo, self.hi = np.array(lo, float), np.array(hi, float)
        self.ref, self.y0 = np.array(ref, float), np.array(y0, float)
        self.slope = np.array(slope, float)

    @property
    def sine(self) -> bool:
        return self.amp > 0.0

    # the sinusoidal piece and its derivatives, for 0 <= s <= L
    def ys(self, s: np.ndarray) -> np.ndarray:
        return self.amp * (1.0 - np.cos(self.k * s))

    def dys(self, s: np.ndarray) -> np.ndarray:
        return self.amp * self.k * np.sin(self.k * s)

    def ddys(self, s: np.ndarray) -> np.ndarray:
        return self.amp * self.k**2 * np.cos(self.k * s)

    def height(self, s: np.ndarray) -> np.ndarray:
        """The road ``y(s)`` [m] at distances ``s`` [m] from its start."""
        if self.sine:
            on = (s >= 0.0) & (s <= self.length)
            return np.where(on, self.ys(np.clip(s, 0.0, self.length)), 0.0)
        return np.interp(s, self.knots, self.y0[1:], left=0.0, right=self.end)


def _drop(u: np.ndarray, radius: float) -> np.ndarray:
    """``sqrt(R^2 - u^2) - R`` without cancellation (<= 0), for ``|u| <= R``."""
    u2 = u * u
    return -u2 / (np.sqrt(np.maximum(radius * radius - u2, 0.0)) + radius)


def _bisect(f, lo: np.ndarray, hi: np.ndarray, increasing: bool) -> np.ndarray:
    """Root of the monotone ``f`` in each ``[lo, hi]`` (bracketing it), to the last bit."""
    lo, hi = lo.copy(), hi.copy()
    for _ in range(2100):
        mid = 0.5 * (lo + hi)
        done = (mid <= lo) | (mid >= hi)
        if done.all():
            break
        above = f(mid) > 0.0
        right = ~above if increasing else above  # root to the right of mid
        lo = np.where(right & ~done, mid, lo)
        hi = np.where(~right & ~done, mid, hi)
    return 0.5 * (lo + hi)


def _offset_x(road: _Road, radius: float, s: np.ndarray) -> np.ndarray:
    """Centre position ``x = s - R sin(theta)`` of the disc tangent to the sine at ``s``."""
    d = road.dys(s)
    return s - radius * d / np.sqrt(1.0 + d * d)


def _sine_branches(road: _Road, radius: float) -> list[tuple[float, float]]:
    """Sub-pieces of the versed sine on which ``x(s) = s - R sin(theta)`` is monotone.

    ``dx/ds = 1 - R kappa(s)`` with the curvature ``kappa = y'' / (1 + y'^2)^(3/2)``; the
    radius of curvature ``1 / kappa`` increases from ``L^2 / (2 pi^2 h)`` at the feet to
    infinity at a quarter length, so ``x(s)`` turns back once near each foot when ``R`` is
    larger than that, where ``R kappa = 1``.
    """
    length = road.length
    rho_min = 1.0 / (road.amp * road.k**2)
    if radius <= rho_min:
        return [(0.0, length)]

    def excess(s: np.ndarray) -> np.ndarray:  # R y'' - (1 + y'^2)^(3/2), decreasing on [0, L/4]
        d = road.dys(s)
        return radius * road.ddys(s) - (1.0 + d * d) ** 1.5

    sa = float(_bisect(excess, np.array([0.0]), np.array([0.25 * length]), False)[0])
    return [(0.0, sa), (sa, length - sa), (length - sa, length)]


def _blocks(road: _Road, x: np.ndarray, reach: float, size: int = 512):
    """Blocks of positions (indices, in increasing order) with the range of straight
    pieces that meet their windows ``[x - reach, x + reach]``."""
    order = np.argsort(x, kind="stable")
    for i in range(0, x.size, size):
        idx = order[i:i + size]
        first = int(np.searchsorted(road.hi, x[idx[0]] - reach, side="left"))
        last = int(np.searchsorted(road.lo, x[idx[-1]] + reach, side="right"))
        yield idx, first, max(last, first)


def _disc(road: _Road, radius: float, x: np.ndarray) -> np.ndarray:
    """Exact disc envelope ``h(x)`` [m] at positions ``x`` (1-D)."""
    best = np.full(x.size, -np.inf)
    sin_t = road.slope / np.sqrt(1.0 + road.slope**2)
    for idx, i, j in _blocks(road, x, radius):
        xc = x[idx, None]
        lo = np.maximum(road.lo[i:j], xc - radius)
        hi = np.minimum(road.hi[i:j], xc + radius)
        ok = lo <= hi
        # g(s) = y(s) + sqrt(R^2 - (s-x)^2) is concave on a straight piece: its maximum
        # there is the tangency s = x + R sin(theta), or the piece's end nearer to it
        s = np.clip(xc + radius * sin_t[i:j], lo, hi)
        val = road.y0[i:j] + road.slope[i:j] * (s - road.ref[i:j]) + _drop(s - xc, radius)
        best[idx] = np.max(np.where(ok, val, -np.inf), axis=1, initial=-np.inf)
    if road.sine:
        for a, b in _sine_branches(road, radius):
            xa, xb = (float(_offset_x(road, radius, np.array(t))) for t in (a, b))
            inc = xb >= xa
            on = (x >= min(xa, xb)) & (x <= max(xa, xb))
            if not on.any():
                continue
            xo = x[on]
            s = _bisect(lambda t, xo=xo: _offset_x(road, radius, t) - xo,
                        np.full(xo.size, a), np.full(xo.size, b), inc)
            # tangent: g is stationary in s, so the height is insensitive to s's last bit
            val = road.ys(s) + _drop(s - xo, radius)
            best[on] = np.maximum(best[on], val)
    return best


def _patch(road: _Road, length: float, x: np.ndarray) -> np.ndarray:
    """Exact mean of the road over ``[x - a, x + a]``, ``2a = length``, at positions ``x``."""
    half = 0.5 * length
    total = np.zeros(x.size)
    for idx, i, j in _blocks(road, x, half):
        xc = x[idx, None]
        lo = np.maximum(road.lo[i:j], xc - half)
        hi = np.minimum(road.hi[i:j], xc + half)
        w = hi - lo
        # a finite straight piece: the window's share times the height at its midpoint
        use = (w > 0) & np.isfinite(road.lo[i:j]) & np.isfinite(road.hi[i:j])
        mid = road.y0[i:j] + road.slope[i:j] * (0.5 * (lo + hi) - road.ref[i:j])
        total[idx] = np.sum(np.where(use, w * mid, 0.0), axis=1)
    # the road after the profile, at its last height
    total += road.end * np.maximum(x + half - np.maximum(x - half, road.length), 0.0)
    if road.sine:
        lo = np.clip(x - half, 0.0, road.length)
        hi = np.clip(x + half, 0.0, road.length)
        k = road.k
        # integral of A (1 - cos k s) from lo to hi
        total += road.amp * ((hi - lo) - 2.0 / k * np.cos(0.5 * k * (hi + lo))
                             * np.sin(0.5 * k * (hi - lo)))
    return total / length


def _as_road(road: object) -> _Road:
    return road if isinstance(road, _Road) else _Road(road)


def _evaluate(road: _Road, tyre: Tyre, x: np.ndarray) -> np.ndarray:
    if tyre.kind == "point":
        return road.height(x)
    if tyre.kind == "disc":
        return _disc(road, tyre.radius, x)
    return _patch(road, tyre.contact_length, x)


def effective_height(road: object, tyre: Tyre | str, position: object) -> float | np.ndarray:
    """The effective road at wheel-centre positions, exactly.

    Parameters
    ----------
    road : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m]; 0 before it, its last height after it.
    tyre : Tyre or str
        The tyre, or its text for :func:`parse_tyre` (``point``, ``disc:RADIUS``,
        ``patch:LENGTH``).
    position : array_like
        Wheel-centre positions [m] from the bump's start (negative before it).

    Returns
    -------
    float or ndarray
        Height [m] of the effective road at each position: for a disc the centre's height
        above the undisturbed road minus ``R`` (0 on the flat road); for a patch the mean
        road height over the contact length. A float for a scalar position.
    """
    tyre = parse_tyre(tyre) if isinstance(tyre, str) else tyre
    if not isinstance(tyre, Tyre):
        raise ParameterError(f"`tyre`: must be a Tyre or its text, got {type(tyre).__name__}")
    x = v.as_float_array("position", position)
    out = _evaluate(_as_road(road), tyre, np.atleast_1d(x).ravel()).reshape(x.shape)
    return float(out) if out.ndim == 0 else out


def _breaks(road: _Road, tyre: Tyre) -> np.ndarray:
    """Positions where the effective road changes form (knots of the first grid)."""
    s = road.knots
    if tyre.kind == "point":
        return s
    if tyre.kind == "patch":
        a = 0.5 * tyre.contact_length
        return np.concatenate([s - a, s + a])
    r = tyre.radius
    sin_t = road.slope / np.sqrt(1.0 + road.slope**2)
    # the tangent point reaches a piece's ends, the window reaches a knot
    pts = [road.lo - r * sin_t, road.hi - r * sin_t, s - r, s + r]
    if road.sine:
        for a, b in _sine_branches(road, r):
            pts.append(_offset_x(road, r, np.array([a, b])))
    pts = np.concatenate(pts)
    return pts[np.isfinite(pts)]


def _refine(f, x: np.ndarray, tol: float, max_knots: int) -> tuple[np.ndarray, np.ndarray]:
    """Knots on which ``f``'s linear interpolant is within ``tol`` of ``f``.

    An interval is halved until ``f`` at its quarter points and midpoint is within
    ``tol / 2`` of the chord (intervals shorter than ``1e-12`` of the span are kept).
    """
    h = f(x)
    xs, hs = [x], [h]
    a, b, ha, hb = x[:-1], x[1:], h[:-1], h[1:]
    frac = np.array([0.25, 0.5, 0.75])
    shortest = 1e-12 * (x[-1] - x[0])
    count = x.size
    while a.size:
        t = a[:, None] + (b - a)[:, None] * frac
        ht = f(t.ravel()).reshape(t.shape)
        chord = ha[:, None] + (hb - ha)[:, None] * frac
        err = np.max(np.abs(ht - chord), axis=1)
        bad = (err > 0.5 * tol) & (b - a > shortest)
        if not bad.any():
            break
        m, hm = t[bad, 1], ht[bad, 1]
        count += m.size
        if count > max_knots:
            raise SimulationError(
                f"effective road: more than {max_knots} knots for the tolerance {tol:g} m")
        xs.append(m)
        hs.append(hm)
        a, b = np.concatenate([a[bad], m]), np.concatenate([m, b[bad]])
        ha, hb = np.concatenate([ha[bad], hm]), np.concatenate([hm, hb[bad]])
    x, idx = np.unique(np.concatenate(xs), return_index=True)
    return x, np.concatenate(hs)[idx]


def effective_road(road: object, tyre: Tyre | str, *, rtol: float = DEFAULT_RTOL,
                   max_knots: int = MAX_KNOTS) -> EffectiveRoad:
    """The effective road as a :class:`SampledProfile` for the exact engines.

    Knots are placed adaptively (closer where the effective road bends more, and at
    every change of form) until the linear interpolant is within ``rtol`` times the road's
    height of the exact effective road (:func:`effective_height`) at three points inside
    every interval. Between knots the interpolant's slope differs from the exact one by
    up to about ``sqrt(2 kappa tol)`` (``kappa`` the curvature of the effective road).

    Parameters
    ----------
    road : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m].
    tyre : Tyre or str
        The tyre (``point`` samples the road itself: pass the road to the engines instead).
    rtol : float
        Tolerance relative to the road's height (its largest ``|y|``), > 0.
    max_knots : int
        Most knots to place (:class:`SimulationError` beyond).

    Returns
    -------
    EffectiveRoad
        The profile, the wheel-centre position of its first sample [m] and the
        tolerance [m]. The profile is 0 before its first sample and at the road's last
        height after its last one; leading and trailing knots where the effective road is
        exactly flat are dropped but for one.
    """
    tyre = parse_tyre(tyre) if isinstance(tyre, str) else tyre
    if not isinstance(tyre, Tyre):
        raise ParameterError(f"`tyre`: must be a Tyre or its text, got {type(tyre).__name__}")
    tol = v.positive_scalar("rtol", rtol)
    r = _as_road(road)
    tol *= r.scale
    if tyre.kind == "point" and not r.sine:
        x, h = r.knots, r.y0[1:]
    else:
        reach = {"point": 0.0, "disc": tyre.size, "patch": 0.5 * (tyre.size or 0.0)}[tyre.kind]
        start, stop = -reach, r.length + reach
        grid = np.linspace(start, stop, 65)
        br = _breaks(r, tyre)
        grid = np.unique(np.concatenate([grid, br[(br > start) & (br < stop)]]))
        x, h = _refine(lambda t: _evaluate(r, tyre, t), grid, tol, max_knots)
        # drop the exactly flat lead-in and run-out but for one knot each
        first = int(np.argmax(h != 0.0))
        last = h.size - 1 - int(np.argmax(h[::-1] != r.end))
        x, h = x[max(first - 1, 0):last + 2], h[max(first - 1, 0):last + 2]
    offset = float(x[0])
    s = x - offset
    # knots that coincide once measured from the first one (to rounding) are merged
    keep = np.concatenate([[True], np.diff(s) > 1e-12 * s[-1]])
    return EffectiveRoad(SampledProfile(s[keep], h[keep]), offset, tol, tyre)


__all__ = ["DEFAULT_RTOL", "POINT", "EffectiveRoad", "Tyre", "effective_height",
           "effective_road", "parse_tyre"]
