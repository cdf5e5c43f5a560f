"""Random roads of ISO 8608: the displacement PSD of the road classes.

ISO 8608 describes a road's roughness by the one-sided displacement power spectral
density over spatial frequency ``n`` [cycle/m]::

    Gd(n) = Gd(n0) (n / n0)^-w,        n0 = 0.1 cycle/m,

with the waviness ``w`` (2 for the classes) and the roughness ``Gd(n0)`` [m^3]. The
classes A-H are named by their geometric mean ``Gd(n0)``, 16e-6 m^3 for A and four
times more for each class after it; a class's bounds are its mean halved and doubled.
For ``w = 2`` the road's slope is white: at speed ``V`` the road's vertical velocity
``y'`` has the constant one-sided PSD ``4 pi^2 Gd(n0) n0^2 V`` [m^2/s^2 per Hz], the
intensity ``q = 2 pi^2 Gd(n0) n0^2 V`` [m^2/s] of a white noise
(``E[y'(t) y'(s)] = q delta(t - s)``).
"""

from __future__ import annotations

import math

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError

#: Reference spatial frequency ``n0`` [cycle/m].
N0 = 0.1
#: The classes' letters.
CLASSES = ("A", "B", "C", "D", "E", "F", "G", "H")


def class_roughness(name: str) -> float:
    """Geometric mean ``Gd(n0)`` [m^3] of ISO 8608 class ``name`` (``"A"`` ... ``"H"``).

    Parameters
    ----------
    name : str
        The class letter (either case).

    Returns
    -------
    float
        ``16e-6 * 4**k`` m^3 for the ``k``-th class (A: 16e-6, H: 262144e-6).

    Raises
    ------
    ParameterError
        For a name that is not a class.
    """
    key = str(name).strip().upper()
    if key not in CLASSES:
        raise ParameterError(f"`class`: must be one of {', '.join(CLASSES)}, got {name!r}")
    return 16e-6 * 4.0 ** CLASSES.index(key)


def class_bounds(name: str) -> tuple[float, float]:
    """Lower and upper ``Gd(n0)`` [m^3] of class ``name`` (half and twice its mean; class
    A starts at 0)."""
    mean = class_roughness(name)
    return (0.0 if name.strip().upper() == "A" else 0.5 * mean), 2.0 * mean


def road_class(roughness: float) -> str:
    """The ISO 8608 class whose bounds hold ``Gd(n0) = roughness`` [m^3] (the lower class
    on a bound two classes share).

    Raises
    ------
    ParameterError
        If ``roughness`` is not positive, or is above class H's upper bound.
    """
    gd = v.positive_scalar("roughness", roughness)
    k = max(0, math.ceil(math.log(gd / 32e-6, 4) - 1e-12))
    if k >= len(CLASSES):
        raise ParameterError(f"`roughness`: {gd:g} m^3 is above class H ({2 * 262144e-6:g} "
                             "m^3 at most)")
    return CLASSES[k]


def displacement_psd(n: np.ndarray | float, roughness: float, waviness: float = 2.0
                     ) -> np.ndarray:
    """``Gd(n) = Gd(n0) (n / n0)^-w`` [m^3], one-sided, at spatial frequencies ``n``.

    Parameters
    ----------
    n : array_like
        Spatial frequencies [cycle/m], > 0.
    roughness : float
        ``Gd(n0)`` [m^3], > 0.
    waviness : float
        ``w`` [-], > 0 (2 for the ISO classes).
    """
    nn = np.asarray(n, float)
    if not np.all(np.isfinite(nn)) or np.any(nn <= 0):
        raise ParameterError("`n`: spatial frequencies must be finite and > 0 cycle/m")
    gd = v.positive_scalar("roughness", roughness)
    w = v.positive_scalar("waviness", waviness)
    return gd * (nn / N0) ** (-w)


def velocity_intensity(roughness: float, speed: float) -> float:
    """Intensity ``q = 2 pi^2 Gd(n0) n0^2 V`` [m^2/s] of the white road velocity of a
    ``w = 2`` road at ``speed`` [m/s] (its one-sided PSD is ``2 q``)."""
    gd = v.positive_scalar("roughness", roughness)
    speed = v.positive_scalar("speed", speed)
    return 2.0 * math.pi**2 * gd * N0**2 * speed
