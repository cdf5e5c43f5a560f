"""Exact response of any linear suspension model to a road, in SI units.

:func:`road_response` takes the model contract (a :class:`~suspension_ctrl.models.
contract.Model`, a vehicle with ``.model()`` such as :class:`~suspension_ctrl.models.
sdof.SDOF`, :class:`~suspension_ctrl.models.quarter_car.QuarterCar` or :class:`~
suspension_ctrl.models.half_car.HalfCar`, or a python-control system), a road and a
speed, and returns an object that evaluates every output at any time and finds each
output's extremes exactly, during the passage and after it. Every wheel sees the road
``position / V`` after the first.

Two exact engines lie behind it:

* one wheel on the versed sine: modal superposition (:mod:`suspension_ctrl.engine.
  modal`), which also covers undamped models (the supremum of the free oscillation);
* everything else (any number of wheels, any road with ``pieces``: the versed sine,
  the trapezoid, sampled profiles): the segment-by-segment solution of
  :mod:`suspension_ctrl.engine.segmented`, with every wheel's breakpoints merged.

:func:`peaks_over_speed` solves a whole sweep of speeds at once; :func:`peaks_sweep` and
:func:`peaks_dataset` cut long sweeps into tasks for any executor
(:mod:`suspension_ctrl.sweep`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl import sweep
from suspension_ctrl import validation as v
from suspension_ctrl.engine import modal
from suspension_ctrl.engine.extremes import Extremes
from suspension_ctrl.engine.segmented import SegmentedSolution, check_model_road
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.models.contract import Model, as_model
from suspension_ctrl.roads.profiles import VersedSineBump

if TYPE_CHECKING:
    import pandas as pd
    import xarray as xr


class RoadResponse:
    """Common interface of the exact responses: outputs by name, at any time.

    Attributes
    ----------
    outputs : tuple of str
        Output names (the model's).
    model : Model
        The contract it was solved for.
    duration : float
        Time the wheel takes to cross the profile [s].
    """

    outputs: tuple[str, ...]
    duration: float

    def evaluate(self, t: np.ndarray) -> np.ndarray:  # pragma: no cover - abstract
        """Every output at times ``t`` [s]: shape ``(len(outputs), len(t))``."""
        raise NotImplementedError

    def extremes(self, output: str) -> Extremes:  # pragma: no cover - abstract
        """Exact extremes of ``output`` during and after the passage."""
        raise NotImplementedError

    def index(self, output: str) -> int:
        """Position of ``output`` in :attr:`outputs` (clear error for an unknown name)."""
        if output not in self.outputs:
            raise ParameterError(
                f"`output`: unknown output {output!r}; choose from {', '.join(self.outputs)}")
        return self.outputs.index(output)

    def output(self, output: str, t: np.ndarray) -> np.ndarray:
        """One output at times ``t`` [s]."""
        j = self.index(output)
        return self.evaluate(t)[j]

    def peak(self, output: str) -> float:
        """``max |q|`` of ``output`` over all time (SI)."""
        return self.extremes(output).peak

    def to_pandas(self, t: np.ndarray) -> pd.DataFrame:
        """Every output at times ``t`` [s] as a DataFrame indexed by ``time``."""
        import pandas as pd

        t = v.as_float_array("t", t).ravel()
        return pd.DataFrame(self.evaluate(t).T, index=pd.Index(t, name="time"),
                            columns=list(self.outputs))


class SegmentedResponse(RoadResponse):
    """Exact response of a contract model to a road, every wheel with its delay.

    Built by :func:`road_response`; see :mod:`suspension_ctrl.engine.segmented`.
    """

    def __init__(self, model: Model, road: object, speed: float) -> None:
        self.model = model
        self.outputs = model.outputs
        self._sol = SegmentedSolution(model, road, [speed])
        self.duration = float(self._sol.duration[0])
        self._cache: dict[str, Extremes] = {}

    @property
    def breakpoints(self) -> np.ndarray:
        """Times [s] at which some wheel's input changes form (segment starts)."""
        return self._sol.t0[0].copy()

    def evaluate(self, t: np.ndarray) -> np.ndarray:
        """Every output at times ``t`` [s] (1-D): shape ``(len(outputs), len(t))``.

        Zero before the first wheel reaches the road feature (``t < 0``).
        """
        return self._sol.evaluate(0, v.as_float_array("t", t).ravel())

    def states(self, t: np.ndarray) -> np.ndarray:
        """The state at times ``t`` [s]: shape ``(n, len(t))``."""
        return self._sol.states(0, v.as_float_array("t", t).ravel())

    def extremes(self, output: str) -> Extremes:
        """Exact extremes of ``output`` during the passage and after it.

        Parameters
        ----------
        output : str
            One of :attr:`outputs`.

        Returns
        -------
        Extremes
            Values in the output's unit, times [s] from the first wheel reaching the
            road feature; primary until the last wheel leaves it, residual after.
        """
        j = self.index(output)
        if output not in self._cache:
            self._cache[output] = self._sol.extremes([j])[0][0]
        return self._cache[output]

    def all_extremes(self) -> dict[str, Extremes]:
        """Exact extremes of every output (one search for all of them)."""
        missing = [o for o in self.outputs if o not in self._cache]
        if missing:
            found = self._sol.extremes([self.index(o) for o in missing])
            for o, e in zip(missing, found, strict=True):
                self._cache[o] = e[0]
        return {o: self._cache[o] for o in self.outputs}


class VersedSineResponse(RoadResponse):
    """Exact response to the versed sine, from :mod:`suspension_ctrl.engine.modal` (SI units)."""

    def __init__(self, model: Model, bump: VersedSineBump, speed: float) -> None:
        self.model = model
        self.outputs = model.outputs
        a, b, c, d = model.road_matrices()
        self.duration = float(bump.duration(speed))
        self._height = bump.height
        self._w = float(bump.frequency(speed))
        self._mats = tuple(np.asarray(x, float) for x in (a, b, c, d))
        try:
            self._modal = modal.modal_response(*(x[None] for x in self._mats),
                                                np.array([self._w]))
        except SimulationError:
            self._modal = None

    def evaluate(self, t: np.ndarray) -> np.ndarray:
        """Every output at times ``t`` [s] (1-D): shape ``(len(outputs), len(t))``."""
        t = v.as_float_array("t", t).ravel()
        if self._modal is None:
            return self._height * modal.expm_response(*self._mats, self._w, t)
        return self._height * modal.response(self._modal, t)[0]

    def extremes(self, output: str) -> Extremes:
        """Exact extremes of ``output`` during the bump and after it (SI)."""
        j = self.index(output)
        if self._modal is None:
            raise SimulationError("the model is defective (critically damped, say): its "
                                  "versed-sine extremes need the normalised engine")
        # the modal engine's times are already from the wheel reaching the bump
        return modal.output_extremes(self._modal, j)[0].scaled(value=self._height)


def _single_wheel_sine(model: Model, road: object) -> bool:
    """One wheel on the versed sine: the modal engine applies (undamped models too)."""
    return isinstance(road, VersedSineBump) and model.n_wheels == 1


def road_response(model: object, road: object, speed: float) -> RoadResponse:
    """Exact response of ``model`` crossing ``road`` at ``speed``.

    Parameters
    ----------
    model : Model, vehicle or python-control system
        The suspension (SI); anything :func:`~suspension_ctrl.models.contract.as_model`
        takes. Its outputs are the model's (``SDOF.model()``: ``acceleration``,
        ``displacement``, ``relative_displacement``, ``relative_velocity``;
        ``QuarterCar.model()``: ``body_acceleration``, ``wheel_acceleration``,
        ``suspension_travel``, ``tyre_force``, ``body_displacement``).
    road : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m], seen by wheel ``i`` ``wheel_positions[i] / speed`` after the first.
    speed : float
        Forward speed [m/s], > 0.

    Returns
    -------
    RoadResponse
        ``.evaluate(t)``, ``.output(name, t)``, ``.extremes(name)``, ``.peak(name)`` and
        ``.to_pandas(t)``, times [s] from the first wheel reaching the road feature.
    """
    speed = v.positive_scalar("speed", speed)
    m = as_model(model)
    check_model_road(m, road)
    if _single_wheel_sine(m, road):
        resp = VersedSineResponse(m, road, speed)
        if resp._modal is not None:
            return resp
    return SegmentedResponse(m, road, speed)


def peaks_over_speed(model: object, road: object, speed: Sequence[float],
                     outputs: Sequence[str] | None = None) -> dict[str, Extremes]:
    """Exact extremes of every output over a sweep of speeds, solved at once.

    Parameters
    ----------
    model : Model, vehicle or python-control system
        The suspension (SI).
    road : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m].
    speed : array_like
        Forward speeds [m/s], each > 0 (1-D).
    outputs : sequence of str, optional
        Outputs to search (default: all of the model's).

    Returns
    -------
    dict of str to Extremes
        Arrays over ``speed``; values in each output's unit, times [s] from the first
        wheel reaching the road feature.
    """
    m = as_model(model)
    check_model_road(m, road)
    speeds = np.atleast_1d(v.positive("speed", speed)).astype(float)
    if speeds.ndim != 1 or speeds.size == 0:
        raise ParameterError("`speed`: must be a scalar or a non-empty 1-D array [m/s]")
    names = list(m.outputs if outputs is None else outputs)
    js = [m.output_index(o) for o in names]
    if _single_wheel_sine(m, road):
        a, b, c, d = m.road_matrices()
        w = 2.0 * np.pi * speeds / road.length
        p = speeds.size
        try:
            res = modal.modal_response(*(np.broadcast_to(x, (p, *x.shape))
                                         for x in (a, b, c, d)), w)
        except SimulationError:  # defective A: the segmented engine's expm path
            res = None
        if res is not None:
            found = modal.outputs_extremes(res, js)
            return {o: e.scaled(value=road.height)
                    for o, e in zip(names, found, strict=True)}
    sol = SegmentedSolution(m, road, speeds)
    return dict(zip(names, sol.extremes(js), strict=True))


#: Typical cost of one speed of :func:`peaks_over_speed` [s] (sets a sweep's chunk size).
PEAKS_SECONDS_PER_POINT = 2.5e-4
#: Columns of each output in :func:`peaks_kernel`'s result, by part of its extremes.
PEAK_PARTS = ("peak", "peak_time", "primary", "residual", "primary_time", "residual_time")


def extremes_columns(found: dict[str, Extremes]) -> dict[str, np.ndarray]:
    """``peak_<o>``, ``peak_time_<o>``, ``primary_<o>``, ... of each output's extremes."""
    out = {}
    for o, e in found.items():
        for part in PEAK_PARTS:
            out[f"{part}_{o}"] = np.atleast_1d(np.asarray(getattr(e, part), float))
    return out


def peaks_kernel(speed: np.ndarray, model: Model, road: object,
                 outputs: Sequence[str] | None = None) -> dict[str, np.ndarray]:
    """Sweep kernel: :func:`peaks_over_speed` at ``speed`` as columns (:data:`PEAK_PARTS`)."""
    return extremes_columns(peaks_over_speed(model, road, speed, outputs))


def peaks_sweep(model: object, road: object, speed: Sequence[float] | np.ndarray,
                outputs: Sequence[str] | None = None, *, executor: object = None,
                progress: bool | None = None) -> tuple[np.ndarray, sweep.SweepResult]:
    """:func:`peaks_over_speed` over many speeds, in tasks for any executor.

    Parameters
    ----------
    model : Model, vehicle or python-control system
        The suspension (SI).
    road : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m].
    speed : array_like
        Forward speeds [m/s], each > 0 (1-D).
    outputs : sequence of str, optional
        Outputs (default: all).
    executor : None, int or executor
        As in :func:`suspension_ctrl.sweep.run`; every executor gives the same result.
    progress : bool or None
        Progress bar on stderr (default: when stderr is a terminal, after 2 s).

    Returns
    -------
    tuple
        The speeds [m/s] and the :class:`~suspension_ctrl.sweep.SweepResult` with the
        columns of :func:`peaks_kernel` and each speed's status.
    """
    m = as_model(model)
    check_model_road(m, road)
    speeds = v.grid("speed", speed, v.positive)
    names = list(m.outputs if outputs is None else outputs)
    for o in names:
        m.output_index(o)
    res = sweep.run(peaks_kernel, {"speed": speeds}, seconds_per_point=PEAKS_SECONDS_PER_POINT,
                    executor=executor, progress=progress, desc="peaks over speed",
                    names=[f"{p}_{o}" for o in names for p in PEAK_PARTS],
                    model=m, road=road, outputs=tuple(names))
    return speeds, res


def peaks_dataset(model: object, road: object, speed: Sequence[float],
                  outputs: Sequence[str] | None = None, *, executor: object = None,
                  progress: bool | None = None) -> xr.Dataset:
    """:func:`peaks_over_speed` as a labelled ``xarray.Dataset`` over ``speed`` [m/s].

    Variables ``peak_<output>``, ``peak_time_<output>``, ``primary_<output>``,
    ``residual_<output>`` with the output's unit, times in s from the first wheel
    reaching the road feature; ``status`` and ``message`` where a speed failed
    (its values ``nan``).

    Parameters
    ----------
    model : Model, vehicle or python-control system
        The suspension (SI).
    road : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m].
    speed : array_like
        Forward speeds [m/s].
    outputs : sequence of str, optional
        Outputs (default: all).
    executor : None, int or executor
        As in :func:`suspension_ctrl.sweep.run`.
    progress : bool or None
        Progress bar on stderr (default: when stderr is a terminal, after 2 s).
    """
    import xarray as xr

    m = as_model(model)
    speeds, res = peaks_sweep(m, road, speed, outputs, executor=executor, progress=progress)
    names = list(m.outputs if outputs is None else outputs)
    data = {}
    for o in names:
        unit = m.unit(o)
        for part in ("peak", "peak_time", "primary", "residual"):
            data[f"{part}_{o}"] = ("speed", res.columns[f"{part}_{o}"],
                                   {"units": "s" if part == "peak_time" else unit})
    if not res.ok.all():
        data["status"] = ("speed", res.status.astype(object))
        data["message"] = ("speed", res.message)
    return xr.Dataset(data, coords={"speed": ("speed", speeds, {"units": "m/s"})},
                      attrs={"model": m.name, "road": str(road)})
