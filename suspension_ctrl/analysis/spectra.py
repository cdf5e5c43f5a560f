"""Shock response spectra: exact peaks over grids of parameters, as labelled results.

A spectrum is held in an :class:`xarray.Dataset` (dimensions ``ratio`` and ``zeta``)
wrapped by :class:`ShockSpectrum`, which adds ``.plot()``, ``.to_pandas()`` and the
rows the command line prints. Values are normalised: accelerations over ``wn**2 hb``,
displacements over ``hb``, velocities over ``wn hb``, forces over ``k hb``; times
over ``tp``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.engine import closed_form
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import VersedSineBump

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr
    from matplotlib.axes import Axes

#: Normalisation of each quantity, for labels and attributes.
UNITS = {
    "acceleration": "x''/(wn^2 hb)",
    "displacement": "x/hb",
    "relative_displacement": "z/hb",
    "velocity": "x'/(wn hb)",
    "relative_velocity": "z'/(wn hb)",
    "spring_force": "F_k/(k hb)",
    "damper_force": "F_c/(k hb)",
    "transmitted_force": "F/(k hb)",
}
SPECTRUM_QUANTITIES = ("acceleration", "displacement", "relative_displacement", "relative_velocity")


@dataclass(frozen=True)
class ShockSpectrum:
    """Exact normalised shock response spectrum over a versed-sine bump.

    Built by :func:`shock_spectrum` (the SDOF) or
    :func:`suspension_ctrl.analysis.quarter_car.quarter_car_spectrum` (``model="quarter-car"``,
    normalised by the bounce frequency ``wn1``).

    Attributes
    ----------
    dataset : xarray.Dataset
        Dimensions ``ratio`` (``r = w/wn = tn/tp``) and ``zeta``. For each quantity
        ``q`` in ``acceleration``, ``displacement``, ``relative_displacement``,
        ``relative_velocity``: ``peak_q`` (max ``|q|`` over all ``t >= 0``),
        ``primary_q`` and ``residual_q`` (max ``|q|`` during and after the bump),
        ``primary_time_q``, ``residual_time_q`` and ``peak_time_q`` (``t/tp``). Also the
        force split ``peak_spring_force``, ``peak_damper_force``,
        ``peak_transmitted_force`` (over ``k hb``; each maximum taken separately).
    """

    dataset: xr.Dataset
    model: str = "sdof"
    damper: str = "linear"
    method: str = "exact"

    def __getitem__(self, key: str) -> xr.DataArray:
        return self.dataset[key]

    def sel(self, **indexers: Any) -> ShockSpectrum:
        """Select by coordinate value (``xarray.Dataset.sel``), e.g. ``zeta=0.3``."""
        return ShockSpectrum(self.dataset.sel(**indexers), self.model, self.damper, self.method)

    def to_pandas(self) -> pd.DataFrame:
        """Long-format table, one row per ``(ratio, zeta)``."""
        return self.dataset.to_dataframe().reset_index()

    def records(self) -> list[dict[str, Any]]:
        """One dict per grid point with the command line's keys (see :mod:`suspension_ctrl.cli`).

        Non-finite values (the residual times of an undamped model) become ``None``.
        """
        ds = self.dataset
        main = [q for q in ds.attrs.get("main", ["acceleration", "displacement",
                                                 "relative_displacement"])
                if f"peak_{q}" in ds]
        keys = [f"peak_{q}" for q in main]
        if "min_tyre_force" in ds:
            keys.append("min_tyre_force")
        for q in main:
            keys += [f"{part}_{q}" for part in ("primary", "residual", "peak_time",
                                                "primary_time", "residual_time")
                     if f"{part}_{q}" in ds]
        if "switches_on_bump" in ds:
            keys.append("switches_on_bump")
        dims = [d for d in ("ratio", "zeta", "alpha") if d in ds.dims]
        columns = {k: ds[k].transpose(*dims).values for k in keys}
        fixed = {k: float(val) for k, val in ds.attrs.items()
                 if k in ("mass_ratio", "stiffness_ratio")}
        coords = {d: ds[d].values for d in dims}
        rows = []
        for idx in np.ndindex(*(coords[d].size for d in dims)):
            at = {d: float(coords[d][i]) for d, i in zip(dims, idx, strict=True)}
            row: dict[str, Any] = {
                "model": self.model, "damper": self.damper, "method": self.method,
                "ratio": at["ratio"], "zeta": at["zeta"], "alpha": at.get("alpha"), **fixed,
            }
            for k in keys:
                val = columns[k][idx]
                if k == "switches_on_bump":
                    row[k] = int(val)
                    continue
                val = float(val)
                row[k] = val if math.isfinite(val) else None
            rows.append(row)
        return rows

    def plot(
        self,
        quantity: str = "acceleration",
        x: str = "ratio",
        ax: Axes | None = None,
        part: str = "peak",
        **kwargs: Any,
    ) -> Axes:
        """Plot one quantity against ``ratio``, ``period_ratio`` (``tp/tn``) or ``zeta``.

        One line per value of the other coordinate. See
        :func:`suspension_ctrl.plotting.plot_spectrum`.
        """
        from suspension_ctrl.plotting import plot_spectrum

        return plot_spectrum(self, quantity=quantity, x=x, ax=ax, part=part, **kwargs)


def shock_spectrum(
    ratio: Sequence[float] | np.ndarray | float,
    zeta: Sequence[float] | np.ndarray | float,
    quantities: Sequence[str] = SPECTRUM_QUANTITIES,
) -> ShockSpectrum:
    """Exact shock response spectrum over the grid ``ratio x zeta``.

    Parameters
    ----------
    ratio : array_like
        Frequency ratios ``r = w / wn = tn / tp`` [-], each > 0 (1-D).
    zeta : array_like
        Damping ratios [-], each >= 0 (1-D).
    quantities : sequence of str
        Quantities to compute (see :data:`suspension_ctrl.engine.closed_form.QUANTITIES`).

    Returns
    -------
    ShockSpectrum
        Labelled result; see :class:`ShockSpectrum`.

    Examples
    --------
    >>> spec = shock_spectrum(np.geomspace(0.1, 100, 200), [0.0, 0.3, 0.9])
    >>> float(spec["peak_acceleration"].sel(ratio=spec["ratio"][0], zeta=0.3)) > 0
    True
    """
    import xarray as xr

    r = v.grid("ratio", ratio, v.positive)
    z = v.grid("zeta", zeta, v.nonnegative)
    quantities = list(dict.fromkeys([*quantities, "relative_displacement", "relative_velocity"]))
    rr, zz = np.meshgrid(r, z, indexing="ij")
    peaks = closed_form.normalised_peaks(rr, zz, quantities)
    data = {}
    for q, p in peaks.items():
        attrs = {"units": UNITS[q]}
        data[f"peak_{q}"] = (("ratio", "zeta"), p.peak, {**attrs, "long_name": f"peak {q}"})
        data[f"primary_{q}"] = (("ratio", "zeta"), p.primary, attrs)
        data[f"residual_{q}"] = (("ratio", "zeta"), p.residual, attrs)
        for name, t in (("peak_time", p.peak_time), ("primary_time", p.primary_time),
                        ("residual_time", p.residual_time)):
            data[f"{name}_{q}"] = (("ratio", "zeta"), t, {"units": "t/tp"})
    data["peak_spring_force"] = data["peak_relative_displacement"][:2] + (
        {"units": UNITS["spring_force"], "long_name": "peak spring force"},
    )
    data["peak_damper_force"] = (
        ("ratio", "zeta"),
        2.0 * zz * peaks["relative_velocity"].peak,
        {"units": UNITS["damper_force"], "long_name": "peak damper force"},
    )
    if "acceleration" in peaks:
        data["peak_transmitted_force"] = (
            ("ratio", "zeta"),
            peaks["acceleration"].peak,
            {"units": UNITS["transmitted_force"], "long_name": "peak transmitted force"},
        )
    ds = xr.Dataset(
        data,
        coords={
            "ratio": ("ratio", r, {"long_name": "w/wn = tn/tp"}),
            "zeta": ("zeta", z, {"long_name": "damping ratio"}),
            "period_ratio": ("ratio", 1.0 / r, {"long_name": "tp/tn"}),
        },
        attrs={"model": "sdof", "damper": "linear", "method": "exact", "input": "versed sine"},
    )
    return ShockSpectrum(ds)


def peaks_vs_speed(
    system: object, bump: object, speed: Sequence[float] | np.ndarray | float
) -> xr.Dataset:
    """Exact peaks in physical units for a vehicle crossing ``bump`` at each ``speed``.

    Parameters
    ----------
    system : SDOF, vehicle, Model or python-control system
        The suspension (SI). An :class:`~suspension_ctrl.models.sdof.SDOF` over the
        versed sine uses its closed forms; any other model or road the exact engines of
        :mod:`suspension_ctrl.engine.response`.
    bump : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m].
    speed : array_like
        Vehicle speeds [m/s], each > 0.

    Returns
    -------
    xarray.Dataset
        Dimension ``speed`` [m/s]; ``peak_<output>`` in the output's unit with
        ``peak_time_<output>`` [s] (time since the first wheel reached the bump) for
        every output of the model (the SDOF's: ``acceleration`` [m/s^2],
        ``displacement`` [m], ``relative_displacement`` [m], ``relative_velocity``
        [m/s]); with the model's reference frequency ``wn``, the normalised coordinate
        ``ratio`` (``w / wn``), and over the versed sine ``duration`` (``tp`` [s]).
    """
    speeds = v.grid("speed", speed, v.positive)
    if isinstance(system, SDOF) and isinstance(bump, VersedSineBump):
        return _sdof_closed_form(system, bump, speeds)
    from suspension_ctrl.engine.response import peaks_dataset
    from suspension_ctrl.models.contract import as_model

    model = as_model(system)
    ds = peaks_dataset(model, bump, speeds)
    ds = ds[[k for k in ds.data_vars if str(k).startswith("peak_")]]
    coords = {}
    if model.reference_frequency is not None and hasattr(bump, "length"):
        w = 2.0 * np.pi * speeds / bump.length
        coords["ratio"] = ("speed", w / model.reference_frequency, {"long_name": "w/wn"})
    if isinstance(bump, VersedSineBump):
        coords["duration"] = ("speed", bump.duration(speeds), {"units": "s",
                                                               "long_name": "tp"})
    return ds.assign_coords(coords)


def _sdof_closed_form(system: SDOF, bump: VersedSineBump, speeds: np.ndarray) -> xr.Dataset:
    """:func:`peaks_vs_speed` of the SDOF over the versed sine, from the closed forms."""
    import xarray as xr

    tp = bump.duration(speeds)
    r = bump.frequency(speeds) / system.wn
    peaks = closed_form.normalised_peaks(r, np.full_like(r, system.zeta), SPECTRUM_QUANTITIES)
    hb, wn = bump.height, system.wn
    scale = {
        "acceleration": (wn**2 * hb, "m/s^2"),
        "displacement": (hb, "m"),
        "relative_displacement": (hb, "m"),
        "relative_velocity": (wn * hb, "m/s"),
    }
    data = {}
    for q, (k, unit) in scale.items():
        data[f"peak_{q}"] = ("speed", k * peaks[q].peak, {"units": unit})
        data[f"peak_time_{q}"] = ("speed", peaks[q].peak_time * tp, {"units": "s"})
    return xr.Dataset(
        data,
        coords={
            "speed": ("speed", speeds, {"units": "m/s"}),
            "ratio": ("speed", r, {"long_name": "w/wn"}),
            "duration": ("speed", tp, {"units": "s", "long_name": "tp"}),
        },
        attrs={"wn": wn, "zeta": system.zeta, "height": hb, "length": bump.length},
    )
