"""Shock response spectra: exact peaks over grids of parameters, as labelled results.

A spectrum is held in an :class:`xarray.Dataset` (dimensions ``ratio`` and ``zeta``)
wrapped by :class:`ShockSpectrum`, which adds ``.plot()``, ``.to_pandas()`` and the
rows the command line prints. Values are normalised: accelerations over ``wn**2 hb``,
displacements over ``hb``, velocities over ``wn hb``, forces over ``k hb``; times
over ``tp``.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl import sweep
from suspension_ctrl import validation as v
from suspension_ctrl.engine import closed_form
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import VersedSineBump
from suspension_ctrl.rows import Rows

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
#: Quantities of a spectrum's rows by default.
MAIN_QUANTITIES = ("acceleration", "displacement", "relative_displacement")
#: Parts of each quantity in a spectrum's rows, after the peaks.
ROW_PARTS = ("primary", "residual", "peak_time", "primary_time", "residual_time")
#: Typical cost of one SDOF spectrum point [s] (sets the sweep's chunk size).
SDOF_SECONDS_PER_POINT = 5e-6


def spectrum_rows(
    points: dict[str, np.ndarray],
    columns: dict[str, np.ndarray],
    *,
    model: str,
    damper: str,
    method: str,
    fixed: dict[str, float] | None = None,
    main: Sequence[str] | None = None,
) -> Rows:
    """A spectrum's rows (the command line's keys) from its columns.

    Parameters
    ----------
    points : dict of str to ndarray
        ``ratio``, ``zeta`` and, for bi-state dampers, ``alpha`` of each point (1-D).
    columns : dict of str to ndarray
        ``peak_<q>``, ``primary_<q>``, ... of each point (1-D); ``status`` and
        ``message`` when points may have failed.
    model, damper, method : str
        Written in every row.
    fixed : dict of str to float
        Parameters shared by every point (the quarter car's ``mass_ratio``, ...).
    main : sequence of str
        The quantities of the rows (default :data:`MAIN_QUANTITIES`).
    """
    n = points["ratio"].size
    main = [q for q in (MAIN_QUANTITIES if main is None else main) if f"peak_{q}" in columns]
    keys = [f"peak_{q}" for q in main]
    if "min_tyre_force" in columns:
        keys.append("min_tyre_force")
    keys += [f"{part}_{q}" for q in main for part in ROW_PARTS if f"{part}_{q}" in columns]
    if "switches_on_bump" in columns:
        keys.append("switches_on_bump")
    out: dict[str, Any] = {"model": model, "damper": damper, "method": method,
                           "ratio": points["ratio"], "zeta": points["zeta"],
                           "alpha": points.get("alpha"), **(fixed or {})}
    for k in keys:
        out[k] = columns[k]
    status = columns.get("status")
    out["status"] = "ok" if status is None else np.asarray(status, dtype=object)
    message = columns.get("message")
    if message is not None:
        out["message"] = np.array([m or None for m in message], dtype=object)
    return Rows(out, n, optional=("message",))


def status_variables(res: sweep.SweepResult, shape: tuple[int, ...],
                     dims: tuple[str, ...]) -> dict[str, tuple]:
    """``status`` and ``message`` data variables when some point of a sweep failed."""
    if res.ok.all():
        return {}
    return {"status": (dims, res.status.astype(object).reshape(shape)),
            "message": (dims, res.message.reshape(shape))}


def sdof_spectrum_kernel(ratio: np.ndarray, zeta: np.ndarray,
                         quantities: Sequence[str]) -> dict[str, np.ndarray]:
    """Sweep kernel: the SDOF spectrum's columns at points ``(ratio[i], zeta[i])``."""
    out = {}
    for q, p in closed_form.normalised_peaks(ratio, zeta, quantities).items():
        out[f"peak_{q}"] = p.peak
        out[f"primary_{q}"] = p.primary
        out[f"residual_{q}"] = p.residual
        out[f"peak_time_{q}"] = p.peak_time
        out[f"primary_time_{q}"] = p.primary_time
        out[f"residual_time_{q}"] = p.residual_time
    return out


def sdof_spectrum_sweep(
    ratio: Sequence[float] | np.ndarray | float,
    zeta: Sequence[float] | np.ndarray | float,
    quantities: Sequence[str] = SPECTRUM_QUANTITIES,
    *,
    executor: object = None,
    progress: bool | None = None,
) -> tuple[dict[str, np.ndarray], sweep.SweepResult]:
    """The SDOF spectrum's points (``ratio`` x ``zeta``, ratio-major) and their columns.

    The columns of :func:`sdof_spectrum_kernel`, without the labelled dataset of
    :func:`shock_spectrum`; ``executor`` and ``progress`` as in
    :func:`suspension_ctrl.sweep.run`.
    """
    r = v.grid("ratio", ratio, v.positive)
    z = v.grid("zeta", zeta, v.nonnegative)
    v.within("ratio", r, closed_form.RATIO_MIN, closed_form.RATIO_MAX)
    v.within("zeta", z, 0.0, closed_form.ZETA_MAX)
    for q in quantities:
        if q not in closed_form.QUANTITIES:
            raise ParameterError(f"`quantities`: unknown quantity {q!r}; choose from "
                                 f"{', '.join(closed_form.QUANTITIES)}")
    rr, zz = np.meshgrid(r, z, indexing="ij")
    points = {"ratio": rr.ravel(), "zeta": zz.ravel()}
    res = sweep.run(sdof_spectrum_kernel, points, seconds_per_point=SDOF_SECONDS_PER_POINT,
                    executor=executor, progress=progress, desc="SDOF spectrum",
                    quantities=tuple(quantities))
    return points, res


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
        return self.rows().records()

    def rows(self) -> Rows:
        """The command line's rows, as columns (:class:`~suspension_ctrl.rows.Rows`)."""
        ds = self.dataset
        dims = [d for d in ("ratio", "zeta", "alpha") if d in ds.dims]
        grids = np.meshgrid(*(ds[d].values for d in dims), indexing="ij")
        points = {d: g.ravel() for d, g in zip(dims, grids, strict=True)}
        columns = {str(k): ds[k].transpose(*dims).values.ravel() for k in ds.data_vars
                   if set(ds[k].dims) == set(dims)}
        fixed = {k: float(val) for k, val in ds.attrs.items()
                 if k in ("mass_ratio", "stiffness_ratio")}
        return spectrum_rows(points, columns, model=self.model, damper=self.damper,
                             method=self.method, fixed=fixed, main=ds.attrs.get("main"))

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
    *,
    executor: object = None,
    progress: bool | None = None,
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
    executor : None, int or executor
        Where the points are solved: ``None`` in this process, an int ``N`` on ``N``
        local processes, or any ``concurrent.futures`` executor or
        ``dask.distributed.Client`` (:func:`suspension_ctrl.sweep.run`). Every executor
        gives the same result, bit for bit.
    progress : bool or None
        Progress bar on stderr: ``None`` (default) when stderr is a terminal and the
        sweep takes more than 2 s.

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

    quantities = list(dict.fromkeys([*quantities, "relative_displacement", "relative_velocity"]))
    r = v.grid("ratio", ratio, v.positive)
    z = v.grid("zeta", zeta, v.nonnegative)
    points, res = sdof_spectrum_sweep(r, z, quantities, executor=executor, progress=progress)
    shape = (r.size, z.size)
    zz = points["zeta"].reshape(shape)
    data = {}
    for q in quantities:
        attrs = {"units": UNITS[q]}
        col = {part: res.columns[f"{part}_{q}"].reshape(shape) for part in
               ("peak", "primary", "residual", "peak_time", "primary_time", "residual_time")}
        data[f"peak_{q}"] = (("ratio", "zeta"), col["peak"], {**attrs, "long_name": f"peak {q}"})
        data[f"primary_{q}"] = (("ratio", "zeta"), col["primary"], attrs)
        data[f"residual_{q}"] = (("ratio", "zeta"), col["residual"], attrs)
        for name in ("peak_time", "primary_time", "residual_time"):
            data[f"{name}_{q}"] = (("ratio", "zeta"), col[name], {"units": "t/tp"})
    peak = {q: res.columns[f"peak_{q}"].reshape(shape) for q in quantities}
    data.update(status_variables(res, shape, ("ratio", "zeta")))
    data["peak_spring_force"] = data["peak_relative_displacement"][:2] + (
        {"units": UNITS["spring_force"], "long_name": "peak spring force"},
    )
    data["peak_damper_force"] = (
        ("ratio", "zeta"),
        2.0 * zz * peak["relative_velocity"],
        {"units": UNITS["damper_force"], "long_name": "peak damper force"},
    )
    if "acceleration" in peak:
        data["peak_transmitted_force"] = (
            ("ratio", "zeta"),
            peak["acceleration"],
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
    system: object, bump: object, speed: Sequence[float] | np.ndarray | float, *,
    executor: object = None, progress: bool | None = None,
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
    executor : None, int or executor
        As in :func:`suspension_ctrl.sweep.run`; every executor gives the same result.
    progress : bool or None
        Progress bar on stderr (default: when stderr is a terminal, after 2 s).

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
        return _sdof_closed_form(system, bump, speeds, executor, progress)
    from suspension_ctrl.engine.response import peaks_dataset
    from suspension_ctrl.models.contract import as_model

    model = as_model(system)
    ds = peaks_dataset(model, bump, speeds, executor=executor, progress=progress)
    ds = ds[[k for k in ds.data_vars if str(k).startswith("peak_") or k in ("status", "message")]]
    coords = {}
    if model.reference_frequency is not None and hasattr(bump, "length"):
        w = 2.0 * np.pi * speeds / bump.length
        coords["ratio"] = ("speed", w / model.reference_frequency, {"long_name": "w/wn"})
    if isinstance(bump, VersedSineBump):
        coords["duration"] = ("speed", bump.duration(speeds), {"units": "s",
                                                               "long_name": "tp"})
    return ds.assign_coords(coords)


def sdof_speed_sweep(system: SDOF, bump: VersedSineBump, speeds: np.ndarray, *,
                     executor: object = None, progress: bool | None = None
                     ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """Frequency ratios of an SDOF crossing the versed sine and its exact physical peaks.

    Returns ``(ratio, columns)``: ``peak_<q>`` in SI units and ``peak_time_<q>`` [s]
    for ``q`` in :data:`SPECTRUM_QUANTITIES`.
    """
    tp = bump.duration(speeds)
    r = bump.frequency(speeds) / system.wn
    points = {"ratio": r, "zeta": np.full_like(r, system.zeta)}
    res = sweep.run(sdof_spectrum_kernel, points, seconds_per_point=SDOF_SECONDS_PER_POINT,
                    executor=executor, progress=progress, desc="peaks over speed",
                    quantities=SPECTRUM_QUANTITIES)
    hb, wn = bump.height, system.wn
    scale = {"acceleration": wn**2 * hb, "displacement": hb, "relative_displacement": hb,
             "relative_velocity": wn * hb}
    cols = {}
    for q, k in scale.items():
        cols[f"peak_{q}"] = k * res.columns[f"peak_{q}"]
        cols[f"peak_time_{q}"] = res.columns[f"peak_time_{q}"] * tp
    return r, cols


def _sdof_closed_form(system: SDOF, bump: VersedSineBump, speeds: np.ndarray,
                      executor: object, progress: bool | None) -> xr.Dataset:
    """:func:`peaks_vs_speed` of the SDOF over the versed sine, from the closed forms."""
    import xarray as xr

    tp = bump.duration(speeds)
    r, cols = sdof_speed_sweep(system, bump, speeds, executor=executor, progress=progress)
    hb, wn = bump.height, system.wn
    units = {"acceleration": "m/s^2", "displacement": "m", "relative_displacement": "m",
             "relative_velocity": "m/s"}
    data = {}
    for q, unit in units.items():
        data[f"peak_{q}"] = ("speed", cols[f"peak_{q}"], {"units": unit})
        data[f"peak_time_{q}"] = ("speed", cols[f"peak_time_{q}"], {"units": "s"})
    return xr.Dataset(
        data,
        coords={
            "speed": ("speed", speeds, {"units": "m/s"}),
            "ratio": ("speed", r, {"long_name": "w/wn"}),
            "duration": ("speed", tp, {"units": "s", "long_name": "tp"}),
        },
        attrs={"wn": wn, "zeta": system.zeta, "height": hb, "length": bump.length},
    )
