"""Comfort metrics of ISO 2631-1:1997 for a sampled acceleration record.

On a (frequency-weighted, :func:`~suspension_ctrl.comfort.weighting.apply_weighting`, or
unweighted) acceleration ``a(t)`` [m/s^2] sampled at ``dt`` [s], ``N`` samples, duration
``T = N dt``:

* ``a_w``: the r.m.s. value, ``sqrt(mean(a^2))`` (eq. 1);
* the running r.m.s. with linear integration over ``tau = 1 s`` (eq. 2), and its maximum,
  the maximum transient vibration value MTVV (eq. 3);
* the fourth-power vibration dose value ``VDV = (sum a^4 dt)^(1/4)`` [m/s^1.75] (eq. 5);
* the crest factor ``max|a| / a_w``;
* the ratios beyond which the standard calls for the additional methods (6.3.1): crest
  factor > 9, ``MTVV / a_w > 1.5``, ``VDV / (a_w T^(1/4)) > 1.75``;
* the total value of several axes, ``sqrt(sum k_i^2 a_wi^2)`` (eq. 9);
* the comfort scale of Annex C (:func:`comfort_label`).

Sums are the rectangle rule over the samples (``integral a^2 dt ~ sum a_i^2 dt``).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from suspension_ctrl.comfort.weighting import as_record
from suspension_ctrl.errors import ParameterError

#: Integration time of the running r.m.s. [s] (ISO 2631-1 recommends 1 s).
TAU = 1.0
#: Crest factor beyond which the basic method may underestimate (ISO 2631-1 6.2.1).
CREST_LIMIT = 9.0
#: ``MTVV / a_w`` beyond which the running r.m.s. method is to be reported (6.3.3).
MTVV_RATIO_LIMIT = 1.5
#: ``VDV / (a_w T^(1/4))`` beyond which the VDV method is to be reported (6.3.3).
VDV_RATIO_LIMIT = 1.75

#: The comfort scale of ISO 2631-1 Annex C: ``(lower, upper, label)`` [m/s^2], each band
#: holding its lower edge and not its upper one. The bands overlap.
COMFORT_SCALE: tuple[tuple[float, float, str], ...] = (
    (0.0, 0.315, "not uncomfortable"),
    (0.315, 0.63, "a little uncomfortable"),
    (0.5, 1.0, "fairly uncomfortable"),
    (0.8, 1.6, "uncomfortable"),
    (1.25, 2.5, "very uncomfortable"),
    (2.0, math.inf, "extremely uncomfortable"),
)


@dataclass(frozen=True)
class ComfortMetrics:
    """The ISO 2631-1 metrics of one record (SI units).

    Attributes
    ----------
    a_w : float
        R.m.s. acceleration [m/s^2].
    vdv : float
        Fourth-power vibration dose value [m/s^1.75].
    mtvv : float
        Maximum transient vibration value: the largest running r.m.s. over ``tau``
        [m/s^2].
    peak : float
        Largest ``|a|`` [m/s^2].
    crest_factor : float
        ``peak / a_w`` (dimensionless; ``nan`` for a record of zeros).
    duration : float
        ``T = N dt`` [s].
    tau : float
        Integration time of the running r.m.s. [s].
    mtvv_ratio : float
        ``mtvv / a_w``.
    vdv_ratio : float
        ``vdv / (a_w T^(1/4))``.
    crest_exceeded, mtvv_exceeded, vdv_exceeded : bool
        Crest factor > 9, ``mtvv_ratio`` > 1.5, ``vdv_ratio`` > 1.75: the additional
        methods are called for.
    comfort : str
        The Annex C label of ``a_w`` (:func:`comfort_label`).
    """

    a_w: float
    vdv: float
    mtvv: float
    peak: float
    crest_factor: float
    duration: float
    tau: float
    mtvv_ratio: float
    vdv_ratio: float
    crest_exceeded: bool
    mtvv_exceeded: bool
    vdv_exceeded: bool
    comfort: str

    @property
    def additional_methods(self) -> bool:
        """Whether any ratio calls for the additional methods."""
        return self.crest_exceeded or self.mtvv_exceeded or self.vdv_exceeded

    def to_dict(self) -> dict[str, Any]:
        """The attributes as a dict: floats in SI units, booleans, the label."""
        return asdict(self)


def rms(signal: object) -> float:
    """R.m.s. value ``sqrt(mean(a^2))`` of a record (ISO 2631-1 eq. 1).

    Parameters
    ----------
    signal : array_like
        The record [m/s^2], 1-D, finite.

    Returns
    -------
    float
        ``a_w`` [m/s^2] (the record's unit).
    """
    x = as_record(signal, 1.0)
    return float(np.sqrt(np.mean(x * x)))


def running_rms(signal: object, dt: float, tau: float = TAU) -> np.ndarray:
    """Running r.m.s. with linear integration (ISO 2631-1 eq. 2).

    ``a_w(t0) = sqrt(1/tau sum_{t0 - tau < t_i <= t0} a_i^2 dt)`` over windows of
    ``n = round(tau / dt)`` samples (the window is ``n dt``, within ``dt/2`` of ``tau``;
    the sum is divided by ``n``), one value per complete window: the first ends at sample
    ``n - 1``, the last at the record's end.

    Parameters
    ----------
    signal : array_like
        The record [m/s^2], 1-D, finite.
    dt : float
        Sampling interval [s].
    tau : float
        Integration time [s], default 1 s; ``dt <= tau <= N dt``.

    Returns
    -------
    numpy.ndarray
        ``N - n + 1`` values [m/s^2].
    """
    x = as_record(signal, dt)
    if not (isinstance(tau, (int, float, np.floating)) and math.isfinite(tau) and tau > 0):
        raise ParameterError(f"`tau`: must be a finite integration time > 0 s, got {tau!r}")
    n = max(1, round(tau / dt))
    if n > x.size:
        raise ParameterError(f"`signal`: the record lasts {x.size * dt:.6g} s; the running "
                             f"r.m.s. over tau = {tau:g} s needs at least {n} samples")
    c = np.concatenate(([0.0], np.cumsum(x * x)))
    window = (c[n:] - c[:-n]) / n
    return np.sqrt(np.maximum(window, 0.0))


def vdv(signal: object, dt: float) -> float:
    """Fourth-power vibration dose value ``(sum a^4 dt)^(1/4)`` (ISO 2631-1 eq. 5).

    Parameters
    ----------
    signal : array_like
        The record [m/s^2], 1-D, finite.
    dt : float
        Sampling interval [s].

    Returns
    -------
    float
        VDV [m/s^1.75].
    """
    x = as_record(signal, dt)
    return float(np.sum(x**4) * dt) ** 0.25


def comfort_label(a_w: float) -> str:
    """The ISO 2631-1 Annex C comfort label of an r.m.s. acceleration.

    Bands [m/s^2]: < 0.315 not uncomfortable; 0.315-0.63 a little uncomfortable; 0.5-1
    fairly uncomfortable; 0.8-1.6 uncomfortable; 1.25-2.5 very uncomfortable; > 2
    extremely uncomfortable. Each band holds its lower edge, not its upper one. Where
    the bands overlap both labels are given, the milder first, joined by ``" / "``.

    Parameters
    ----------
    a_w : float
        The (frequency-weighted, total) r.m.s. acceleration [m/s^2], >= 0.

    Returns
    -------
    str
        E.g. ``"a little uncomfortable / fairly uncomfortable"`` at 0.55 m/s^2.
    """
    a = float(a_w)
    if not (math.isfinite(a) and a >= 0):
        raise ParameterError(f"`a_w`: must be a finite r.m.s. acceleration >= 0, got {a_w!r}")
    return " / ".join(label for lo, hi, label in COMFORT_SCALE if lo <= a < hi)


def total_value(a_wx: float, a_wy: float, a_wz: float, *, kx: float = 1.0,
                ky: float = 1.0, kz: float = 1.0) -> float:
    """Vibration total value of three axes, ``sqrt(kx^2 a_wx^2 + ky^2 a_wy^2 + kz^2 a_wz^2)``.

    ISO 2631-1 eq. 9. The factors depend on the position and the purpose: for comfort on
    a seat surface ``kx = ky = kz = 1`` (the default); for health ``kx = ky = 1.4``,
    ``kz = 1``.

    Parameters
    ----------
    a_wx, a_wy, a_wz : float
        Weighted r.m.s. accelerations of the three axes [m/s^2], >= 0.
    kx, ky, kz : float
        Multiplying factors, >= 0.

    Returns
    -------
    float
        The total value [m/s^2].
    """
    vals = {"a_wx": a_wx, "a_wy": a_wy, "a_wz": a_wz, "kx": kx, "ky": ky, "kz": kz}
    for key, val in vals.items():
        if not (isinstance(val, (int, float, np.floating)) and math.isfinite(val) and val >= 0):
            raise ParameterError(f"`{key}`: must be finite and >= 0, got {val!r}")
    return math.sqrt((kx * a_wx) ** 2 + (ky * a_wy) ** 2 + (kz * a_wz) ** 2)


def comfort_metrics(signal: object, dt: float, tau: float = TAU) -> ComfortMetrics:
    """Every ISO 2631-1 metric of one record.

    Parameters
    ----------
    signal : array_like
        The acceleration [m/s^2], weighted already (or not, to have unweighted values),
        1-D, finite, lasting at least ``tau``.
    dt : float
        Sampling interval [s].
    tau : float
        Integration time of the running r.m.s. [s], default 1 s.

    Returns
    -------
    ComfortMetrics
    """
    x = as_record(signal, dt)
    a_w = rms(x)
    running = running_rms(x, dt, tau)
    mtvv = float(np.max(running))
    dose = vdv(x, dt)
    peak = float(np.max(np.abs(x)))
    duration = x.size * dt
    if a_w > 0:
        crest, mtvv_ratio, vdv_ratio = peak / a_w, mtvv / a_w, dose / (a_w * duration**0.25)
    else:
        crest = mtvv_ratio = vdv_ratio = math.nan
    return ComfortMetrics(
        a_w=a_w, vdv=dose, mtvv=mtvv, peak=peak, crest_factor=crest, duration=duration,
        tau=float(tau), mtvv_ratio=mtvv_ratio, vdv_ratio=vdv_ratio,
        crest_exceeded=bool(crest > CREST_LIMIT),
        mtvv_exceeded=bool(mtvv_ratio > MTVV_RATIO_LIMIT),
        vdv_exceeded=bool(vdv_ratio > VDV_RATIO_LIMIT),
        comfort=comfort_label(a_w))
