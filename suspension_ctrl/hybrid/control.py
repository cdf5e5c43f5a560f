"""Semi-active control laws as dampers of the hybrid layer, exact where they switch.

A semi-active damper can only dissipate: its force is ``f = c z'`` (tension, ``z'`` the
extension rate across it) with a coefficient ``c`` that a controller sets within
``[c_min, c_max]`` from what it measures. The on-off laws here set ``c`` by the signs of
products of linear functions of the state:

* skyhook: ``c = c_max`` when ``x' z' > 0``, else ``c_min``, with ``x'`` the absolute
  velocity of the damper's sprung (body) end;
* groundhook: ``c = c_max`` when ``-xu' z' > 0``, else ``c_min``, with ``xu' = x' - z'``
  the velocity of its unsprung (wheel) end (a model with a wheel only);
* hybrid: ``c = alpha c_sky + (1 - alpha) c_ground``, the two on-off coefficients mixed.

Each measured signal becomes a *gate* of the plant: a slot with no force whose variable
is the signal, split at zero; the damper's own slot keeps its breakpoint at ``z' = 0``
and takes, in each combination of the gates' signs, the coefficient the law gives
(:class:`~suspension_ctrl.hybrid.dampers.GatedLaw`). Within each combination the plant
is linear and solved exactly, and every sign change of a factor is a root of the exact
segment, as for the bi-state dampers. At ``t = 0``, where every factor is zero, the
signs just after 0 (the first non-zero derivatives) select the mode. A trajectory held
on a switching surface (the law sliding, which the on-off skyhook does where the body
would stand still) stops the run with a
:class:`~suspension_ctrl.hybrid.integrate.ChatteringError` naming the surface.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.hybrid.dampers import GatedLaw, PiecewiseAffine

#: The signals a law may measure at its damper.
SIGNALS = ("body", "wheel")
#: Labels of a gate's two regions, by signal.
GATE_LABELS = {"body": ("body down", "body up"), "wheel": ("wheel down", "wheel up")}
#: Labels of the damper's own regions.
OWN_LABELS = ("compression", "extension")


def _bounds(c_min: object, c_max: object) -> tuple[float, float]:
    lo = v.nonnegative_scalar("c_min", c_min)
    hi = v.nonnegative_scalar("c_max", c_max)
    if lo > hi:
        raise ParameterError(f"`c_min`: {lo:g} is above `c_max` {hi:g} N s/m")
    return lo, hi


@dataclass(frozen=True)
class OnOffLaw:
    """A semi-active on-off law: ``c`` in ``{c_min, c_max}`` (mixed, for the hybrid law)
    by the signs of the measured velocities and of ``z'``.

    Parameters
    ----------
    kind : {"skyhook", "groundhook", "hybrid"}
        The law (see the module).
    c_min, c_max : float
        Coefficients [N s/m, or damping ratios with a normalised plant], ``0 <= c_min <=
        c_max``.
    alpha : float
        The hybrid law's weight of skyhook, in ``[0, 1]`` (1: skyhook, 0: groundhook).
    """

    kind: str
    c_min: float
    c_max: float
    alpha: float = 0.5

    def __post_init__(self) -> None:
        if self.kind not in ("skyhook", "groundhook", "hybrid"):
            raise ParameterError(f"`law`: must be skyhook, groundhook or hybrid, got "
                                 f"{self.kind!r}")
        lo, hi = _bounds(self.c_min, self.c_max)
        object.__setattr__(self, "c_min", lo)
        object.__setattr__(self, "c_max", hi)
        a = v.nonnegative_scalar("alpha", self.alpha)
        if a > 1:
            raise ParameterError(f"`alpha`: must be in [0, 1], got {a:g}")
        object.__setattr__(self, "alpha", a)

    @property
    def signals(self) -> tuple[str, ...]:
        """The measured velocities, one gate each."""
        return {"skyhook": ("body",), "groundhook": ("wheel",),
                "hybrid": ("body", "wheel")}[self.kind]

    def coefficient(self, signs: dict[str, int], rate: int) -> float:
        """``c`` for the signs (+1 or -1) of the measured velocities and of ``z'``."""
        sky = self.c_max if signs.get("body", 0) * rate > 0 else self.c_min
        ground = self.c_max if -signs.get("wheel", 0) * rate > 0 else self.c_min
        if self.kind == "skyhook":
            return sky
        if self.kind == "groundhook":
            return ground
        return self.alpha * sky + (1.0 - self.alpha) * ground

    def gated(self, gates: tuple[int, ...]) -> dict[str, GatedLaw]:
        """The law on the damper's slot, its gates being the slots ``gates`` (in the order
        of :attr:`signals`), in each phase."""
        choices = {}
        for pattern in np.ndindex(*(2,) * len(gates)):
            signs = {sig: 1 if k == 1 else -1
                     for sig, k in zip(self.signals, pattern, strict=True)}
            slopes = np.array([self.coefficient(signs, -1), self.coefficient(signs, 1)])
            names = ", ".join(GATE_LABELS[sig][k]
                              for sig, k in zip(self.signals, pattern, strict=True))
            labels = tuple(f"{own} ({names}): c = {c:.6g}"
                           for own, c in zip(OWN_LABELS, slopes, strict=True))
            choices[tuple(pattern)] = PiecewiseAffine(np.zeros(1), slopes, np.zeros(2),
                                                      labels)
        law = GatedLaw(tuple(gates), choices)
        return {"during": law, "after": law}

    def characteristic(self) -> dict[str, PiecewiseAffine]:
        """The law without its gates: refused (it needs the plant's gate slots)."""
        raise ParameterError(f"a {self.kind} law measures the body or the wheel: use it "
                             "through bump_response on a model whose damper ports give "
                             "their sprung end's velocity")


def gate_law(signal: str) -> dict[str, PiecewiseAffine]:
    """The law of a gate slot: no force, two regions split at zero."""
    law = PiecewiseAffine(np.zeros(1), np.zeros(2), np.zeros(2), GATE_LABELS[signal])
    return {"during": law, "after": law}


def skyhook(c_min: float, c_max: float) -> OnOffLaw:
    """The on-off skyhook law: ``c_max`` when ``x' z' > 0``, else ``c_min``.

    Parameters
    ----------
    c_min, c_max : float
        The least and largest coefficient [N s/m, or damping ratios with a normalised
        plant], ``0 <= c_min <= c_max``.
    """
    return OnOffLaw("skyhook", c_min, c_max)


def groundhook(c_min: float, c_max: float) -> OnOffLaw:
    """The on-off groundhook law: ``c_max`` when ``-xu' z' > 0``, else ``c_min``.

    Parameters
    ----------
    c_min, c_max : float
        The least and largest coefficient [N s/m, or damping ratios with a normalised
        plant], ``0 <= c_min <= c_max``.
    """
    return OnOffLaw("groundhook", c_min, c_max)


def hybrid_hook(c_min: float, c_max: float, alpha: float = 0.5) -> OnOffLaw:
    """The hybrid on-off law ``alpha c_sky + (1 - alpha) c_ground``.

    Parameters
    ----------
    c_min, c_max : float
        The least and largest coefficient [N s/m, or damping ratios with a normalised
        plant], ``0 <= c_min <= c_max``.
    alpha : float
        The weight of skyhook, in ``[0, 1]``.
    """
    return OnOffLaw("hybrid", c_min, c_max, alpha)


__all__ = ["OnOffLaw", "gate_law", "groundhook", "hybrid_hook", "skyhook"]
