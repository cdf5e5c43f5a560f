"""Analyses of the quarter car: normalised histories, spectra and tyre contact.

Normalisation as in :mod:`suspension_ctrl.models.quarter_car`: ``r = w / wn1`` with the
springs-in-series bounce frequency ``wn1``, accelerations over ``wn1**2 hb``,
displacements over ``hb``, tyre force over ``kt hb``.
"""

from __future__ import annotations

import functools
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl import sweep
from suspension_ctrl import validation as v
from suspension_ctrl.constants import G
from suspension_ctrl.engine import modal
from suspension_ctrl.engine.extremes import Extremes
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QuarterCar
from suspension_ctrl.roads.profiles import VersedSineBump

if TYPE_CHECKING:
    import xarray as xr

    from suspension_ctrl.analysis.spectra import ShockSpectrum

#: Outputs whose peaks the spectra report, with their names there.
SPECTRUM_OUTPUTS = {
    "acceleration": "xs_ddot",
    "unsprung_acceleration": "xu_ddot",
    "relative_displacement": "suspension_travel",
    "displacement": "xs",
    "tyre_force": "tyre_force",
}



def normalised_response(car: QuarterCar, ratio: float, tau: np.ndarray) -> dict[str, np.ndarray]:
    """Exact normalised time history at ``tau = t/tp`` for ``r = w/wn1 = ratio``.

    Returns
    -------
    dict of ndarray
        Each of ``QC_OUTPUTS``: displacements over ``hb``, velocities over ``wn1 hb``,
        accelerations over ``wn1**2 hb``, ``tyre_force`` over ``kt hb``.

    Raises
    ------
    ParameterError
        For a car with tyre damping (the normalised form has none).
    """
    car.require_undamped_tyre("normalised_response")
    r = v.positive_scalar("ratio", ratio)
    tau = v.as_float_array("tau", tau)
    a, b, c, d = car.matrices(normalised=True)
    m = modal.modal_response(a[None], b[None], c[None], d[None], np.array([r]))
    h = modal.response(m, modal.TWO_PI * tau.ravel() / r)[0]
    return {name: h[i].reshape(tau.shape) for i, name in enumerate(QC_OUTPUTS)}



def tyre_contact(
    car: QuarterCar, bump: VersedSineBump, speed: float | Sequence[float]
) -> xr.Dataset:
    """Least tyre contact force over the run and whether the tyre leaves the road.

    Contact force = static load ``(ms + mu) g`` + dynamic ``kt (y - xu)`` [N]: a tyre
    without damping (with damping, use :func:`suspension_ctrl.hybrid.study.bump_response`
    and its ``tyre_force``, or ``contact="unilateral"``).

    Parameters
    ----------
    car : QuarterCar
        The car (SI).
    bump : VersedSineBump
        The bump [m].
    speed : array_like
        Speeds [m/s], > 0.

    Returns
    -------
    xarray.Dataset
        ``min_contact_force`` [N], its time [s] and ``lift_off`` (bool) against
        ``speed``.

    Raises
    ------
    ParameterError
        For a car with tyre damping.
    """
    import xarray as xr

    car.require_undamped_tyre("tyre_contact")
    speeds = np.atleast_1d(v.positive("speed", speed))
    r = bump.frequency(speeds) / car.bounce_wn
    ext = _extremes(car, r, "tyre_force")
    static = (car.sprung_mass + car.unsprung_mass) * G
    fmin = static + car.tyre_stiffness * bump.height * np.minimum(
        ext.primary_min, ext.residual_min
    )
    tmin = np.where(ext.primary_min <= ext.residual_min, ext.primary_min_time,
                    ext.residual_min_time) / car.bounce_wn
    return xr.Dataset(
        {
            "min_contact_force": ("speed", fmin, {"units": "N"}),
            "min_contact_force_time": ("speed", tmin, {"units": "s"}),
            "lift_off": ("speed", fmin < 0),
        },
        coords={"speed": ("speed", speeds, {"units": "m/s"}), "ratio": ("speed", r)},
        attrs={"static_load": static},
    )


def lift_off_speed(
    car: QuarterCar, bump: VersedSineBump, max_speed: float = 60.0, min_speed: float = 0.1
) -> float:
    """Lowest speed [m/s] in ``[min_speed, max_speed]`` at which the tyre leaves the road.

    Found by scanning 400 log-spaced speeds for the first sign change of the least
    contact force, then :func:`scipy.optimize.brentq`. ``nan`` if it never does.

    Raises
    ------
    ParameterError
        For a car with tyre damping (see :func:`tyre_contact`).
    """
    from scipy.optimize import brentq

    car.require_undamped_tyre("lift_off_speed")
    lo = v.positive_scalar("min_speed", min_speed)
    hi = v.positive_scalar("max_speed", max_speed)
    if hi <= lo:
        raise ParameterError(f"`max_speed`: must exceed min_speed={lo:g}, got {hi:g}")
    speeds = np.geomspace(lo, hi, 400)
    f = tyre_contact(car, bump, speeds)["min_contact_force"].values
    neg = np.flatnonzero(f < 0)
    if neg.size == 0:
        return float("nan")
    i = int(neg[0])
    if i == 0:
        return float(lo)

    def g(s: float) -> float:
        return float(tyre_contact(car, bump, [s])["min_contact_force"].values[0])

    return float(brentq(g, speeds[i - 1], speeds[i], xtol=1e-10, rtol=1e-12))




def _extremes(car: QuarterCar, ratio: np.ndarray, output: str) -> Extremes:
    a, b, c, d = car.matrices(normalised=True)
    p = ratio.size
    m = modal.modal_response(
        np.broadcast_to(a, (p, *a.shape)), np.broadcast_to(b, (p, *b.shape)),
        np.broadcast_to(c, (p, *c.shape)), np.broadcast_to(d, (p, *d.shape)), ratio,
    )
    return modal.output_extremes(m, QC_OUTPUTS.index(output))


def normalised_matrices(
    zeta: np.ndarray, mass_ratio: float, stiffness_ratio: float
) -> tuple[np.ndarray, ...]:
    """Normalised ``(A, B, C, D)`` stacked over ``zeta`` (``ms = 1``, ``wn1 = 1``)."""
    out = [_car_matrices(float(z), float(mass_ratio), float(stiffness_ratio))
           for z in np.atleast_1d(zeta)]
    return tuple(np.stack(x) for x in zip(*out, strict=True))


@functools.lru_cache(maxsize=1024)
def _car_matrices(zeta: float, mass_ratio: float,
                  stiffness_ratio: float) -> tuple[np.ndarray, ...]:
    """Normalised ``(A, B, C, D)`` of one car (read-only: shared by the cache)."""
    mats = QuarterCar.from_ratios(zeta=zeta, mass_ratio=mass_ratio,
                                  stiffness_ratio=stiffness_ratio).matrices(normalised=True)
    for x in mats:
        x.flags.writeable = False
    return mats


#: Typical cost of one quarter-car spectrum point [s] (sets a sweep's chunk size).
QC_SECONDS_PER_POINT = 2e-5
_QC_PARTS = ("peak", "primary", "residual", "peak_time", "primary_time", "residual_time")


def quarter_car_kernel(ratio: np.ndarray, zeta: np.ndarray, mass_ratio: float,
                       stiffness_ratio: float) -> dict[str, np.ndarray]:
    """Sweep kernel: the quarter-car spectrum's columns at points ``(ratio[i], zeta[i])``.

    ``<part>_<q>`` for ``q`` in :data:`SPECTRUM_OUTPUTS` and ``part`` in ``peak``,
    ``primary``, ``residual`` (over ``wn1**2 hb``, ``hb`` or ``kt hb``) and their times
    ``peak_time``, ``primary_time``, ``residual_time`` (over ``tp``); ``min_tyre_force``.
    """
    # the spectrum's outputs only; points sorted by car, so that each car's points are
    # consecutive, and put back in their order at the end
    order = np.argsort(zeta, kind="stable")
    back = np.empty_like(order)
    back[order] = np.arange(order.size)
    zu, iz = np.unique(zeta[order], return_inverse=True)
    a, b, c, d = normalised_matrices(zu, mass_ratio, stiffness_ratio)
    rows = [QC_OUTPUTS.index(o) for o in SPECTRUM_OUTPUTS.values()]
    c, d = c[:, rows], d[:, rows]
    m = modal.modal_response(a[iz], b[iz], c[iz], d[iz], ratio[order], models=iz)
    to_tau = ratio / modal.TWO_PI
    out = {}
    # only the tyre force's least value is wanted signed; of the others, max |q|
    exts = [e[back] for e in modal.outputs_peaks(
        m, range(len(rows)), [name == "tyre_force" for name in SPECTRUM_OUTPUTS])]
    for name, ext in zip(SPECTRUM_OUTPUTS, exts, strict=True):
        # each phase's max |q| and its time (the max's where they tie), then the larger
        # (the primary's where they tie): Extremes.peak_time's choice
        size, when = {}, {}
        for which in ("primary", "residual"):
            mx = np.abs(getattr(ext, f"{which}_max"))
            mn = np.abs(getattr(ext, f"{which}_min"))
            size[which] = np.maximum(mx, mn)
            when[which] = np.where(mx >= mn, getattr(ext, f"{which}_max_time"),
                                   getattr(ext, f"{which}_min_time"))
            out[f"{which}_{name}"] = size[which]
            out[f"{which}_time_{name}"] = when[which] * to_tau
        first = size["primary"] >= size["residual"]
        out[f"peak_{name}"] = np.maximum(size["primary"], size["residual"])
        out[f"peak_time_{name}"] = np.where(first, when["primary"], when["residual"]) * to_tau
        if name == "tyre_force":
            out["min_tyre_force"] = np.minimum(ext.primary_min, ext.residual_min)
    return out


def quarter_car_spectrum(
    ratio: Sequence[float] | np.ndarray,
    zeta: Sequence[float] | np.ndarray,
    mass_ratio: float = 0.1,
    stiffness_ratio: float = 10.0,
    *,
    executor: object = None,
    progress: bool | None = None,
) -> ShockSpectrum:
    """Exact normalised shock response spectrum of the quarter car.

    Parameters
    ----------
    ratio : array_like
        ``r = w / wn1`` [-], each > 0 (1-D), with ``wn1`` the springs-in-series bounce
        frequency (eq. 3.19).
    zeta : array_like
        Suspension damping ratios ``cs / (2 sqrt(ms ks))`` [-], each >= 0 (1-D).
    mass_ratio : float
        ``mu / ms`` [-].
    stiffness_ratio : float
        ``kt / ks`` [-].
    executor : None, int or executor
        Where the points are solved (:func:`suspension_ctrl.sweep.run`); every executor
        gives the same result, bit for bit.
    progress : bool or None
        Progress bar on stderr (default: when stderr is a terminal, after 2 s).

    Returns
    -------
    ShockSpectrum
        Dimensions ``ratio``, ``zeta``; for ``acceleration`` (sprung, over ``wn1**2
        hb``), ``unsprung_acceleration``, ``relative_displacement`` (suspension travel,
        over ``hb``), ``displacement`` (sprung) and ``tyre_force`` (dynamic, over ``kt
        hb``): ``peak_q``, ``primary_q``, ``residual_q`` and their times (over ``tp``);
        also ``min_tyre_force`` (most negative dynamic tyre force, over ``kt hb``).
    """
    import xarray as xr

    from suspension_ctrl.analysis.spectra import ShockSpectrum

    r = np.atleast_1d(v.positive("ratio", ratio)).astype(float)
    z = np.atleast_1d(v.nonnegative("zeta", zeta)).astype(float)
    if r.ndim != 1 or z.ndim != 1:
        raise ParameterError("`ratio`, `zeta`: must be scalars or 1-D arrays")
    if r.size == 0 or z.size == 0:
        raise ParameterError("`ratio`, `zeta`: must not be empty")
    v.within("ratio", r, 1e-3, 1e5)
    v.within("zeta", z, 0.0, 1e3)
    mr = v.positive_scalar("mass_ratio", mass_ratio)
    kr = v.positive_scalar("stiffness_ratio", stiffness_ratio)
    rr, zz = np.meshgrid(r, z, indexing="ij")
    res = sweep.run(quarter_car_kernel, {"ratio": rr.ravel(), "zeta": zz.ravel()},
                    seconds_per_point=QC_SECONDS_PER_POINT, executor=executor,
                    progress=progress, desc="quarter-car spectrum",
                    names=[*(f"{p}_{q}" for q in SPECTRUM_OUTPUTS for p in _QC_PARTS),
                           "min_tyre_force"],
                    mass_ratio=mr, stiffness_ratio=kr)
    shape = rr.shape
    units = {"acceleration": "xs''/(wn1^2 hb)", "unsprung_acceleration": "xu''/(wn1^2 hb)",
             "relative_displacement": "(xs - xu)/hb", "displacement": "xs/hb",
             "tyre_force": "kt (y - xu)/(kt hb)"}
    dims = ("ratio", "zeta")
    data = {}
    for name in SPECTRUM_OUTPUTS:
        at = {"units": units[name]}
        col = {p: res.columns[f"{p}_{name}"].reshape(shape) for p in _QC_PARTS}
        data[f"peak_{name}"] = (dims, col["peak"], {**at, "long_name": f"peak {name}"})
        data[f"primary_{name}"] = (dims, col["primary"], at)
        data[f"residual_{name}"] = (dims, col["residual"], at)
        for key in ("peak_time", "primary_time", "residual_time"):
            data[f"{key}_{name}"] = (dims, col[key], {"units": "t/tp"})
        if name == "tyre_force":
            data["min_tyre_force"] = (dims, res.columns["min_tyre_force"].reshape(shape),
                                      {"units": units[name]})
    if not res.ok.all():
        data["status"] = (dims, res.status.astype(object).reshape(shape))
        data["message"] = (dims, res.message.reshape(shape))
    ds = xr.Dataset(
        data,
        coords={
            "ratio": ("ratio", r, {"long_name": "w/wn1"}),
            "zeta": ("zeta", z, {"long_name": "suspension damping ratio"}),
            "period_ratio": ("ratio", 1.0 / r, {"long_name": "tp/tn1"}),
        },
        attrs={"model": "quarter-car", "damper": "linear", "method": "exact",
               "mass_ratio": mr, "stiffness_ratio": kr,
               "main": ["acceleration", "unsprung_acceleration", "displacement",
                        "relative_displacement"]},
    )
    return ShockSpectrum(ds, model="quarter-car")
