"""Damper descriptions for the hybrid layer: force against relative velocity.

Every damper here is a stateless description. The event-driven integrator
(:mod:`suspension_ctrl.hybrid.integrate`) keeps the current mode (the velocity region
and the phase of the bump) in its own loop, so one damper object can be shared by any
number of simulations and sweeps.

Sign convention: the relative velocity across the damper is ``v = z'`` (SDOF, ``z =
x - y``) or ``v = xs' - xu'`` (quarter car). Jounce (compression) is ``v < 0``,
rebound (extension) is ``v > 0``; the damper force ``f(v)`` opposes the motion, so
``f(v) v >= 0``.

Units are those of the plant the damper is used with: SI (N s/m, m/s, N) with a
physical model, and with a normalised plant (see :mod:`suspension_ctrl.hybrid.plants`)
coefficients are damping ratios (units of the critical coefficient ``c_c``), velocities
are over ``wn hb`` and forces over ``c_c wn hb``. In those units a linear damper of
damping ratio ``zeta`` is ``f = zeta v``.

Every damper except :class:`ForceLaw` is piece-wise affine in ``v`` within each phase
(during the bump, after it): :meth:`characteristic` returns the regions, which is all
the exact integrator needs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError

PHASES = ("during", "after")
#: Region of a gate slot held on its surface by the damper it gates (Filippov sliding).
SLIDING = -1


@dataclass(frozen=True)
class PiecewiseAffine:
    """Force ``f(v) = slopes[k] v + intercepts[k]`` in region ``k`` of the velocity axis.

    Region ``k`` is ``edges[k-1] < v < edges[k]`` (with ``edges[-1] = -inf`` and
    ``edges[K-1] = +inf``).

    Attributes
    ----------
    edges : ndarray, shape (K-1,)
        Ascending breakpoints [velocity].
    slopes : ndarray, shape (K,)
        Damping coefficient of each region [force / velocity], >= 0.
    intercepts : ndarray, shape (K,)
        Force at ``v = 0`` of each region's line [force].
    labels : tuple of str
        A name for each region (``"jounce"``, ``"rebound"``, ``"region 2"``...).
    """

    edges: np.ndarray
    slopes: np.ndarray
    intercepts: np.ndarray
    labels: tuple[str, ...]

    def force(self, velocity: np.ndarray) -> np.ndarray:
        """Force at ``velocity`` (on an edge, the region above it)."""
        vel = np.asarray(velocity, float)
        k = np.searchsorted(self.edges, vel, side="right")
        return self.slopes[k] * vel + self.intercepts[k]

    def region(self, velocity: float) -> int:
        """Index of the region containing ``velocity`` (on an edge, the one above)."""
        return int(np.searchsorted(self.edges, velocity, side="right"))

    def bounds(self, k: int) -> tuple[float, float]:
        """``(lo, hi)`` velocities of region ``k``."""
        lo = -np.inf if k == 0 else float(self.edges[k - 1])
        hi = np.inf if k == len(self.slopes) - 1 else float(self.edges[k])
        return lo, hi

    def scaled(self, coefficient: float, velocity: float) -> PiecewiseAffine:
        """The same law in new units: coefficients over ``coefficient``, velocities over
        ``velocity`` (so forces over ``coefficient * velocity``)."""
        return PiecewiseAffine(
            self.edges / velocity, self.slopes / coefficient,
            self.intercepts / (coefficient * velocity), self.labels,
        )

    @property
    def max_slope(self) -> float:
        """Largest coefficient of any region."""
        return float(np.max(self.slopes))

    @property
    def jump(self) -> float:
        """``max |f(0+)|, |f(0-)|``: with slopes at most :attr:`max_slope` and the force
        continuous away from zero, ``|f(v)| <= max_slope |v| + jump``."""
        above = self.region(0.0)
        below = int(np.searchsorted(self.edges, 0.0, side="left"))
        return float(max(abs(self.intercepts[above]), abs(self.intercepts[below])))


@dataclass(frozen=True, eq=False)
class GatedLaw:
    """A slot's law chosen by the regions of other slots, its gates.

    A gate is a slot of the plant with no force whose variable is a measured signal
    (a semi-active law's body velocity, say) and whose law splits it into regions; in
    each combination of the gates' regions this slot acts with ``choices[pattern]``.
    Every choice has the same edges, so the slot's own regions (and events) do not
    depend on the gates: a gate's crossing switches the coefficient, an event of the
    exact run like any other.

    Attributes
    ----------
    gates : tuple of int
        The gate slots, by index in the plant.
    choices : dict of tuple of int to PiecewiseAffine
        The law for each tuple of the gates' regions (in the order of ``gates``).
    """

    gates: tuple[int, ...]
    choices: dict[tuple[int, ...], PiecewiseAffine]

    @property
    def _first(self) -> PiecewiseAffine:
        return next(iter(self.choices.values()))

    @property
    def edges(self) -> np.ndarray:
        """The breakpoints every choice shares."""
        return self._first.edges

    def region(self, velocity: float) -> int:
        """Index of the region holding ``velocity`` (see :meth:`PiecewiseAffine.region`)."""
        return self._first.region(velocity)

    def bounds(self, k: int) -> tuple[float, float]:
        """``(lo, hi)`` of region ``k``."""
        return self._first.bounds(k)

    def select(self, region: Sequence[int]) -> PiecewiseAffine:
        """The law acting when the plant's slots are in ``region`` (a gate held on its
        surface, region :data:`SLIDING`, reads as its lower side: the mode then takes
        the force that holds it, see :func:`~suspension_ctrl.hybrid.segments.
        build_mode`)."""
        return self.choices[tuple(0 if region[g] == SLIDING else region[g]
                                  for g in self.gates)]

    def sides(self, gate: int, region: Sequence[int], k: int) -> tuple[float, float]:
        """The coefficients of own region ``k`` with ``gate`` below and above its
        surface, the other gates as in ``region``."""
        pattern = [0 if region[g] == SLIDING else region[g] for g in self.gates]
        out = []
        for side in (0, 1):
            pattern[self.gates.index(gate)] = side
            out.append(float(self.choices[tuple(pattern)].slopes[k]))
        return out[0], out[1]

    def scaled(self, coefficient: float, velocity: float) -> GatedLaw:
        """Every choice in new units (:meth:`PiecewiseAffine.scaled`)."""
        return GatedLaw(self.gates, {k: law.scaled(coefficient, velocity)
                                     for k, law in self.choices.items()})

    @property
    def slopes(self) -> np.ndarray:
        """The largest coefficient of each region over the choices (for bounds)."""
        return np.max([law.slopes for law in self.choices.values()], axis=0)

    @property
    def max_slope(self) -> float:
        """Largest coefficient of any choice."""
        return float(max(law.max_slope for law in self.choices.values()))

    @property
    def jump(self) -> float:
        """Largest :attr:`PiecewiseAffine.jump` of the choices."""
        return float(max(law.jump for law in self.choices.values()))


def acting_law(law: PiecewiseAffine | GatedLaw, region: Sequence[int]) -> PiecewiseAffine:
    """The law a slot acts with when the slots are in ``region``."""
    return law.select(region) if isinstance(law, GatedLaw) else law


def _coefficients(name: str, value: object) -> np.ndarray:
    arr = np.atleast_1d(v.nonnegative(name, value))
    if arr.ndim != 1:
        raise ParameterError(f"`{name}`: must be a 1-D list of coefficients, got shape {arr.shape}")
    return arr


def _through_origin(
    edges: np.ndarray, slopes: np.ndarray, friction: float, labels: tuple[str, ...]
) -> PiecewiseAffine:
    """Continuous piece-wise linear law with ``f(0) = 0`` (plus ``friction sign(v)``)."""
    k0 = int(np.searchsorted(edges, 0.0, side="right"))  # region holding v = 0+
    intercepts = np.zeros(len(slopes))
    # walk outwards from the region at zero, keeping the force continuous at each edge
    for k in range(k0 + 1, len(slopes)):
        e = edges[k - 1]
        intercepts[k] = (slopes[k - 1] - slopes[k]) * e + intercepts[k - 1]
    for k in range(k0 - 1, -1, -1):
        e = edges[k]
        intercepts[k] = (slopes[k + 1] - slopes[k]) * e + intercepts[k + 1]
    if friction:
        if not np.any(edges == 0.0):
            raise ParameterError(
                "`friction`: needs a breakpoint at zero velocity (the force jumps there)"
            )
        above = np.arange(len(slopes)) >= k0
        intercepts = intercepts + np.where(above, friction, -friction)
    return PiecewiseAffine(edges, slopes, intercepts, labels)


@dataclass(frozen=True)
class LinearDamper:
    """Linear damper ``f = c v``.

    Parameters
    ----------
    coefficient : float
        ``c`` [N s/m, or a damping ratio with a normalised plant], >= 0.
    """

    coefficient: float

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "coefficient", v.nonnegative_scalar("coefficient", self.coefficient)
        )

    def characteristic(self) -> dict[str, PiecewiseAffine]:
        """The law in each phase (``"during"``, ``"after"`` the bump)."""
        law = PiecewiseAffine(np.zeros(0), np.array([self.coefficient]), np.zeros(1), ("linear",))
        return {"during": law, "after": law}


@dataclass(frozen=True)
class PiecewiseLinearDamper:
    """Continuous piece-wise linear force-velocity curve through the origin.

    ``len(coefficients) = len(breakpoints) + 1`` regions, from the most negative
    velocity to the most positive; the force is continuous at every breakpoint and zero
    at ``v = 0``. With ``friction > 0`` a dry-friction force ``friction sign(v)`` is
    added (the curve then jumps by ``2 friction`` at zero, which must be a breakpoint).

    Parameters
    ----------
    breakpoints : sequence of float
        Ascending velocities between the regions [m/s, or over ``wn hb``].
    coefficients : sequence of float
        Slope of each region [N s/m, or damping ratios], >= 0.
    friction : float
        Dry-friction force [N, or over ``c_c wn hb``], >= 0; default 0.

    Examples
    --------
    The damper fitted in the reference study (eq. 4.4):

    >>> PiecewiseLinearDamper.thesis_fitted().breakpoints
    (-0.12, 0.0, 0.17)
    """

    breakpoints: tuple[float, ...]
    coefficients: tuple[float, ...]
    friction: float = 0.0

    def __post_init__(self) -> None:
        b = np.atleast_1d(v.as_float_array("breakpoints", self.breakpoints))
        c = _coefficients("coefficients", self.coefficients)
        if b.ndim != 1:
            raise ParameterError(f"`breakpoints`: must be a 1-D list, got shape {b.shape}")
        if np.any(np.diff(b) <= 0):
            raise ParameterError(f"`breakpoints`: must be strictly ascending, got {b.tolist()}")
        if c.size != b.size + 1:
            raise ParameterError(
                f"`coefficients`: need len(breakpoints) + 1 = {b.size + 1} values, got {c.size}"
            )
        object.__setattr__(self, "breakpoints", tuple(float(x) for x in b))
        object.__setattr__(self, "coefficients", tuple(float(x) for x in c))
        object.__setattr__(self, "friction", v.nonnegative_scalar("friction", self.friction))
        if self.friction and 0.0 not in self.breakpoints:
            raise ParameterError(
                f"`friction`: {self.friction:g} needs a breakpoint at zero velocity (the force "
                f"jumps there), got breakpoints {list(self.breakpoints)}"
            )

    @classmethod
    def from_mm(
        cls, breakpoints_mm_s: Sequence[float], coefficients_n_s_mm: Sequence[float]
    ) -> PiecewiseLinearDamper:
        """Build from breakpoints in mm/s and coefficients in N s/mm (a rig's units)."""
        b = v.as_float_array("breakpoints_mm_s", breakpoints_mm_s) * 1e-3
        c = v.as_float_array("coefficients_n_s_mm", coefficients_n_s_mm) * 1e3
        return cls(tuple(np.atleast_1d(b)), tuple(np.atleast_1d(c)))

    @classmethod
    def thesis_fitted(cls) -> PiecewiseLinearDamper:
        """The four-region damper of the reference study (eq. 4.4), in SI.

        Rebound 5.1 N s/mm up to 170 mm/s and 1.5 N s/mm beyond; jounce 1.9 N s/mm down
        to -120 mm/s and 0.4 N s/mm beyond.
        """
        return cls.from_mm([-120.0, 0.0, 170.0], [0.4, 1.9, 5.1, 1.5])

    def _labels(self) -> tuple[str, ...]:
        b = np.asarray(self.breakpoints)
        labels = []
        for k in range(len(self.coefficients)):
            lo = -np.inf if k == 0 else b[k - 1]
            hi = np.inf if k == len(b) else b[k]
            side = "jounce" if hi <= 0 else "rebound" if lo >= 0 else "linear"
            labels.append(f"{side} {k}")
        return tuple(labels)

    def characteristic(self) -> dict[str, PiecewiseAffine]:
        """The law in each phase (the same during and after the bump)."""
        law = _through_origin(np.asarray(self.breakpoints), np.asarray(self.coefficients),
                              self.friction, self._labels())
        return {"during": law, "after": law}


@dataclass(frozen=True)
class JounceRebound:
    """Bi-state damper: ``c_j = alpha c_r`` in jounce (``v < 0``), ``c_r`` in rebound.

    Parameters
    ----------
    rebound : float
        Rebound coefficient ``c_r`` [N s/m, or the rebound damping ratio], >= 0.
    alpha : float
        ``alpha_p = c_j / c_r`` [-], >= 0 (1 is the linear damper).
    """

    rebound: float
    alpha: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "rebound", v.nonnegative_scalar("rebound", self.rebound))
        object.__setattr__(self, "alpha", v.nonnegative_scalar("alpha", self.alpha))

    @property
    def jounce(self) -> float:
        """Jounce coefficient ``c_j = alpha c_r``."""
        return self.alpha * self.rebound

    def characteristic(self) -> dict[str, PiecewiseAffine]:
        """The law in each phase (the same during and after the bump)."""
        law = PiecewiseAffine(np.zeros(1), np.array([self.jounce, self.rebound]), np.zeros(2),
                              ("jounce", "rebound"))
        return {"during": law, "after": law}


@dataclass(frozen=True)
class SwitchedAtBump:
    """Damper switched at the bump's start and end: ``c_d = alpha c_a`` on it, ``c_a`` after.

    Parameters
    ----------
    after : float
        Coefficient after the bump ``c_a`` [N s/m, or the damping ratio after it], >= 0.
    alpha : float
        ``alpha_s = c_d / c_a`` [-], >= 0 (1 is the linear damper).
    """

    after: float
    alpha: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "after", v.nonnegative_scalar("after", self.after))
        object.__setattr__(self, "alpha", v.nonnegative_scalar("alpha", self.alpha))

    @property
    def during(self) -> float:
        """Coefficient while the wheel is on the bump, ``c_d = alpha c_a``."""
        return self.alpha * self.after

    def characteristic(self) -> dict[str, PiecewiseAffine]:
        """The law during the bump (``c_d``) and after it (``c_a``)."""
        return {
            "during": PiecewiseAffine(np.zeros(0), np.array([self.during]), np.zeros(1),
                                      ("on bump",)),
            "after": PiecewiseAffine(np.zeros(0), np.array([self.after]), np.zeros(1),
                                     ("after bump",)),
        }


@dataclass(frozen=True)
class ForceLaw:
    """Any damper force ``f(d, v, t)``: integrated numerically (``solve_ivp``).

    Parameters
    ----------
    func : callable
        ``func(d, v, t) -> float``: force [N, or over ``c_c wn hb``] from the relative
        displacement ``d`` across the damper [m, or over ``hb``], its rate ``v`` [m/s,
        or over ``wn hb``] and the time ``t`` [s, or ``wn t``]. Positive force resists
        extension (``v > 0``).
    breakpoints : sequence of float
        Velocities where ``func`` is not smooth; the integration is restarted there
        (``solve_ivp`` events), which keeps its error estimate honest.
    """

    func: Callable[[float, float, float], float]
    breakpoints: tuple[float, ...] = field(default=())

    def __post_init__(self) -> None:
        if not callable(self.func):
            raise ParameterError(f"`func`: must be callable f(d, v, t), got {self.func!r}")
        b = np.atleast_1d(v.as_float_array("breakpoints", list(self.breakpoints)))
        object.__setattr__(self, "breakpoints", tuple(float(x) for x in b))


Damper = LinearDamper | PiecewiseLinearDamper | JounceRebound | SwitchedAtBump | ForceLaw
