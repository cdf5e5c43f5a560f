"""Physical models with switching dampers, and bi-state shock response spectra.

:func:`bump_response` takes an :class:`~suspension_ctrl.models.sdof.SDOF` or a
:class:`~suspension_ctrl.models.quarter_car.QuarterCar` in SI units with a damper in SI units
(N s/m, m/s, N) and returns the exact response in SI units (time in seconds). The
model's own damping is replaced by the damper.

:func:`bistate_spectrum` sweeps the normalised SDOF or quarter car over frequency
ratio, damping level and damper ratio ``alpha`` for the reference study's bi-state
dampers, normalised by the linear system's ``wn`` (``wn1`` for the quarter car).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.hybrid.dampers import (
    Damper,
    ForceLaw,
    JounceRebound,
    LinearDamper,
    PiecewiseAffine,
    SwitchedAtBump,
)
from suspension_ctrl.hybrid.integrate import RATIO_RANGE, HybridResponse, simulate
from suspension_ctrl.hybrid.plants import Plant, quarter_car_plant, sdof_plant
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import VersedSineBump

if TYPE_CHECKING:
    from suspension_ctrl.analysis.spectra import ShockSpectrum
    from suspension_ctrl.models.quarter_car import QuarterCar


#: Damper kinds of :func:`bistate_spectrum` (and the command line's ``--damper``).
DAMPER_KINDS = ("linear", "jounce-rebound", "switched")


@dataclasses.dataclass(frozen=True)
class _Scaled:
    """A damper's characteristic in another plant's units."""

    laws: dict[str, PiecewiseAffine]

    def characteristic(self) -> dict[str, PiecewiseAffine]:
        return self.laws


def _normalised_damper(damper: Damper, cc: float, vel: float, disp: float, wn: float):
    if isinstance(damper, ForceLaw):
        func = damper.func

        def f(d, rate, theta):
            return func(d * disp, rate * vel, theta / wn) / (cc * vel)

        return ForceLaw(f, tuple(b / vel for b in damper.breakpoints))
    if not hasattr(damper, "characteristic"):
        raise ParameterError(f"`damper`: not a damper description, got {damper!r}")
    return _Scaled({k: law.scaled(cc, vel) for k, law in damper.characteristic().items()})


def _model(system: SDOF | QuarterCar) -> tuple[Plant, float, float, dict[str, float]]:
    """Normalised plant, ``wn``, critical coefficient and the output scales per ``hb``."""
    from suspension_ctrl.models.quarter_car import QuarterCar

    if isinstance(system, SDOF):
        wn, m = system.wn, system.mass
        k = m * wn**2
        scales = {"relative_displacement": 1.0, "relative_velocity": wn, "acceleration": wn**2,
                  "displacement": 1.0, "velocity": wn, "damper_force": k}
        return sdof_plant(), wn, 2.0 * m * wn, scales
    if isinstance(system, QuarterCar):
        ms, ks, kt = system.sprung_mass, system.suspension_stiffness, system.tyre_stiffness
        wn = system.bounce_wn
        plant = quarter_car_plant(system.unsprung_mass / ms, kt / ks)
        scales = {"xs": 1.0, "xs_dot": wn, "xs_ddot": wn**2, "xu": 1.0, "xu_dot": wn,
                  "xu_ddot": wn**2, "suspension_travel": 1.0, "tyre_deflection": 1.0,
                  "tyre_force": kt, "damper_force": ms * wn**2}
        return plant, wn, 2.0 * math.sqrt(ks * ms), scales
    raise ParameterError(f"`system`: must be an SDOF or a QuarterCar, got {system!r}")


def bump_response(system: SDOF | QuarterCar, damper: Damper, bump: VersedSineBump,
                  speed: float, *, until: float = 0.0) -> HybridResponse:
    """Exact response in SI units of ``system`` with ``damper`` crossing ``bump``.

    Parameters
    ----------
    system : SDOF or QuarterCar
        The model; its own damping is replaced by ``damper``.
    damper : damper description
        In SI units: coefficients [N s/m], breakpoints [m/s], forces [N].
    bump : VersedSineBump
        Height [m] and length [m].
    speed : float
        Vehicle speed [m/s], > 0.
    until : float
        Continue the exact solution at least to this time [s] (for time histories).

    Returns
    -------
    HybridResponse
        Times in seconds, outputs in m, m/s, m/s^2 and N; switch residuals in m/s. For
        a :class:`ForceLaw`, a
        :class:`~suspension_ctrl.hybrid.numerical.SampledHybridResponse` in the same
        units.
    """
    if not isinstance(bump, VersedSineBump):
        raise ParameterError(f"`bump`: must be a VersedSineBump, got {bump!r}")
    speed = v.positive_scalar("speed", speed)
    plant, wn, cc, per_hb = _model(system)
    hb = bump.height
    ratio = bump.frequency(speed) / wn
    nd = _normalised_damper(damper, cc, wn * hb, hb, wn)
    until = v.nonnegative_scalar("until", until)
    tp = bump.duration(speed)
    tscale = 1.0 / wn
    scales = {k: s * hb for k, s in per_hb.items()}
    res = simulate(plant, nd, ratio, until=until / tp)
    if not isinstance(res, HybridResponse):
        return dataclasses.replace(
            res, time=res.time * tp,
            values={k: x * scales[k] for k, x in res.values.items()},
            peaks={k: x * scales[k] for k, x in res.peaks.items()},
        )
    to_s = tscale / res._time_scale
    return dataclasses.replace(
        res,
        switch_times=res.switch_times * to_s,
        switch_residuals=res.switch_residuals * wn * hb,
        maxima={k: x * scales[k] for k, x in res.maxima.items()},
        minima={k: x * scales[k] for k, x in res.minima.items()},
        max_times={k: x * to_s for k, x in res.max_times.items()},
        min_times={k: x * to_s for k, x in res.min_times.items()},
        primary={k: x * scales[k] for k, x in res.primary.items()},
        residual={k: x * scales[k] for k, x in res.residual.items()},
        settle_bound={k: x * scales[k] for k, x in res.settle_bound.items()},
        time_unit="s", scales=scales, _time_scale=tscale,
    )


def make_damper(kind: str, zeta: float, alpha: float | None) -> Damper:
    """The normalised damper ``kind`` (:data:`DAMPER_KINDS`) at level ``zeta`` and ratio ``alpha``.

    ``zeta`` is the rebound damping ratio for ``"jounce-rebound"`` and the ratio after
    the bump for ``"switched"``.
    """
    if kind == "linear":
        return LinearDamper(zeta)
    if alpha is None:
        raise ParameterError(f"`alpha`: required for the {kind} damper")
    if kind == "jounce-rebound":
        return JounceRebound(zeta, alpha)
    if kind == "switched":
        return SwitchedAtBump(zeta, alpha)
    raise ParameterError(f"`damper`: must be one of {', '.join(DAMPER_KINDS)}, got {kind!r}")


def _sdof_sweep(r, z, a, damper, data, names) -> list[tuple[int, int, int]]:
    """Fill ``data`` for every SDOF cell the vectorised path certifies; returns the rest."""
    from suspension_ctrl.hybrid import sdof_sweep

    rr, zz, aa = (x.ravel() for x in np.meshgrid(r, z, a, indexing="ij"))
    table = np.zeros((rr.size, 2, 2))
    if damper == "jounce-rebound":
        table[:, :, 0] = (aa * zz)[:, None]
        table[:, :, 1] = zz[:, None]
    elif damper == "switched":
        table[:, 0, :] = (aa * zz)[:, None]
        table[:, 1, :] = zz[:, None]
    else:
        table[:] = zz[:, None, None]
    out, redo = sdof_sweep.sweep(rr, table, damper == "jounce-rebound")
    shape = (r.size, z.size, a.size)
    hi, lo = out["vmax"], out["vmin"]
    mag = np.maximum(hi, -lo)  # (phase, output, point)
    when = np.where(hi >= -lo, out["tmax"], out["tmin"])
    phase = np.argmax(mag, axis=0)
    peak = np.take_along_axis(mag, phase[None], axis=0)[0]
    t_peak = np.take_along_axis(when, phase[None], axis=0)[0] * rr / TWO_PI
    for j, q in enumerate(sdof_sweep.OUTPUTS):
        if q not in names:
            continue
        data[f"peak_{q}"][...] = peak[j].reshape(shape)
        data[f"primary_{q}"][...] = mag[0, j].reshape(shape)
        data[f"residual_{q}"][...] = np.where(np.isfinite(mag[1, j]), mag[1, j],
                                              0.0).reshape(shape)
        data[f"peak_time_{q}"][...] = t_peak[j].reshape(shape)
    data["switches_on_bump"][...] = out["switches"].reshape(shape)
    return [tuple(int(x) for x in np.unravel_index(c, shape)) for c in np.flatnonzero(redo)]


def bistate_spectrum(
    ratio: Sequence[float] | np.ndarray | float,
    zeta: Sequence[float] | np.ndarray | float,
    alpha: Sequence[float] | np.ndarray | float = 1.0,
    damper: str = "jounce-rebound",
    model: str = "sdof",
    mass_ratio: float = 0.1,
    stiffness_ratio: float = 10.0,
    progress: bool = False,
) -> ShockSpectrum:
    """Exact normalised shock response spectrum with a bi-state damper.

    Parameters
    ----------
    ratio : array_like
        ``r = w / wn = tn / tp`` [-] (``wn`` of the linear system: ``wn1`` for the
        quarter car), in [3e-3, 1e4].
    zeta : array_like
        Damping level [-]: the rebound ratio (``"jounce-rebound"``), the ratio after
        the bump (``"switched"``) or the linear damping ratio.
    alpha : array_like
        ``alpha_p = c_j / c_r`` or ``alpha_s = c_d / c_a`` [-], >= 0; ignored (must be
        a single value) for ``"linear"``.
    damper : str
        One of :data:`DAMPER_KINDS`.
    model : str
        ``"sdof"`` or ``"quarter-car"``.
    mass_ratio : float
        Quarter car: ``mu / ms`` [-] (default 0.1).
    stiffness_ratio : float
        Quarter car: ``kt / ks`` [-] (default 10).
    progress : bool
        Show a progress bar (tqdm) over the points solved one at a time (the quarter
        car; the SDOF is swept all at once by
        :func:`suspension_ctrl.hybrid.sdof_sweep.sweep`, with
        :func:`~suspension_ctrl.hybrid.integrate.simulate` for any point it cannot
        certify).

    Returns
    -------
    ShockSpectrum
        Dimensions ``ratio``, ``zeta``, ``alpha``; for each quantity ``peak_q``,
        ``primary_q``, ``residual_q``, ``peak_time_q`` (``t/tp``), and
        ``switches_on_bump`` (damper switches while the wheel is on the bump).
        Accelerations over ``wn^2 hb``, displacements over ``hb``.
    """
    import xarray as xr

    from suspension_ctrl.analysis.spectra import ShockSpectrum

    r = v.grid("ratio", ratio, v.positive)
    v.within("ratio", r, *RATIO_RANGE)
    z = v.grid("zeta", zeta, v.nonnegative)
    a = v.grid("alpha", alpha, v.nonnegative)
    if damper not in DAMPER_KINDS:
        raise ParameterError(f"`damper`: must be one of {', '.join(DAMPER_KINDS)}, "
                             f"got {damper!r}")
    from suspension_ctrl.hybrid.integrate import MAX_DAMPING_RATIO

    top = float(np.max(z) * max(1.0, float(np.max(a)) if damper != "linear" else 1.0))
    if top > MAX_DAMPING_RATIO:
        raise ParameterError(
            f"`zeta`/`alpha`: damping ratios up to {MAX_DAMPING_RATIO:g} are supported, "
            f"got {top:g}")
    if damper == "linear" and a.size > 1:
        raise ParameterError(f"`alpha`: the linear damper takes no alpha, got {a.tolist()}")
    if model == "sdof":
        plant = sdof_plant()
        names = {q: q for q in ("acceleration", "displacement", "relative_displacement",
                                "relative_velocity")}
        attrs: dict[str, float] = {}
    elif model == "quarter-car":
        from suspension_ctrl.analysis.quarter_car import SPECTRUM_OUTPUTS

        plant = quarter_car_plant(mass_ratio, stiffness_ratio)
        names = dict(SPECTRUM_OUTPUTS)
        attrs = dict(plant.attrs)
    else:
        raise ParameterError(f"`model`: must be 'sdof' or 'quarter-car', got {model!r}")
    shape = (r.size, z.size, a.size)
    data = {f"{part}_{q}": np.zeros(shape) for q in names
            for part in ("peak", "primary", "residual", "peak_time")}
    data["switches_on_bump"] = np.zeros(shape, int)
    cells = [(i, j, k) for i in range(r.size) for j in range(z.size) for k in range(a.size)]
    if model == "sdof":
        cells = _sdof_sweep(r, z, a, damper, data, names)
    it = cells
    if progress:
        from tqdm.auto import tqdm

        it = tqdm(cells, desc=f"{damper} spectrum", unit="point")
    for i, j, k in it:
        res = simulate(plant, make_damper(damper, float(z[j]), float(a[k])), float(r[i]))
        peaks, times = res.peaks, res.peak_times
        for q, out in names.items():
            data[f"peak_{q}"][i, j, k] = peaks[out]
            data[f"primary_{q}"][i, j, k] = res.primary[out]
            data[f"residual_{q}"][i, j, k] = res.residual[out]
            data[f"peak_time_{q}"][i, j, k] = times[out]
        data["switches_on_bump"][i, j, k] = int(np.sum(res.switch_times <= 1.0))
    dims = ("ratio", "zeta", "alpha")
    ds = xr.Dataset({key: (dims, val) for key, val in data.items()},
                    coords={"ratio": r, "zeta": z, "alpha": a,
                            "period_ratio": ("ratio", 1.0 / r, {"long_name": "tp/tn"})})
    ds.attrs.update(attrs)
    ds.attrs["main"] = [q for q in names if q != "relative_velocity"]
    ds.attrs["normalisation"] = ("accelerations over wn^2 hb, displacements over hb, "
                                 "velocities over wn hb, times over tp")
    return ShockSpectrum(ds, model=model, damper=damper, method="exact")
