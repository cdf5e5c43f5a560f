"""Parameters of the single-degree-of-freedom (SDOF) suspension model.

Physical, modal and normalised descriptions of the same system, as frozen dataclasses:

* physical: mass ``m`` [kg], stiffness ``k`` [N/m], damping coefficient ``c`` [N s/m];
* modal: natural frequency ``wn`` [rad/s] (or ``fn`` [Hz]) and damping ratio
  ``zeta = c / (2 sqrt(k m))`` [-];
* normalised: with a bump of duration ``tp`` [s], the frequency ratio
  ``r = w / wn = tn / tp`` with ``w = 2 pi / tp`` and ``tn = 2 pi / wn``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from suspension_ctrl import _validate as v
from suspension_ctrl.errors import ParameterError


@dataclass(frozen=True)
class SDOF:
    """Base-excited mass-spring-damper: ``m x'' = c (y' - x') + k (y - x)``.

    Build it with :meth:`from_physical` or :meth:`from_modal`.

    Parameters
    ----------
    wn : float
        Undamped natural frequency [rad/s], > 0.
    zeta : float
        Damping ratio [-], >= 0.
    mass : float
        Sprung mass [kg], > 0. Only forces depend on it; default 1 kg.
    """

    wn: float
    zeta: float
    mass: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "wn", v.positive_scalar("wn", self.wn))
        object.__setattr__(self, "zeta", v.nonnegative_scalar("zeta", self.zeta))
        object.__setattr__(self, "mass", v.positive_scalar("mass", self.mass))

    @classmethod
    def from_physical(cls, mass: float, stiffness: float, damping: float) -> SDOF:
        """Build from mass ``m`` [kg], stiffness ``k`` [N/m] and damping ``c`` [N s/m].

        Raises
        ------
        ParameterError
            If ``m <= 0``, ``k <= 0``, ``c < 0`` or any is not finite.
        """
        m = v.positive_scalar("mass", mass)
        k = v.positive_scalar("stiffness", stiffness)
        c = v.nonnegative_scalar("damping", damping)
        return cls(wn=math.sqrt(k / m), zeta=c / (2.0 * math.sqrt(k * m)), mass=m)

    @classmethod
    def from_modal(
        cls,
        *,
        zeta: float,
        fn: float | None = None,
        wn: float | None = None,
        mass: float = 1.0,
    ) -> SDOF:
        """Build from the natural frequency (``fn`` [Hz] or ``wn`` [rad/s]) and ``zeta`` [-].

        Exactly one of ``fn`` and ``wn`` must be given.
        """
        if (fn is None) == (wn is None):
            raise ParameterError(f"give exactly one of `fn` and `wn`, got fn={fn}, wn={wn}")
        if fn is not None:
            wn = 2.0 * math.pi * v.positive_scalar("fn", fn)
        return cls(wn=v.positive_scalar("wn", wn), zeta=zeta, mass=mass)

    @property
    def fn(self) -> float:
        """Natural frequency [Hz]."""
        return self.wn / (2.0 * math.pi)

    @property
    def tn(self) -> float:
        """Natural period [s]."""
        return 2.0 * math.pi / self.wn

    @property
    def stiffness(self) -> float:
        """Spring stiffness ``k = m wn**2`` [N/m]."""
        return self.mass * self.wn**2

    @property
    def damping(self) -> float:
        """Damping coefficient ``c = 2 zeta m wn`` [N s/m]."""
        return 2.0 * self.zeta * self.mass * self.wn
