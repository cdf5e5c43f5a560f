"""Measured ride records: accelerations of a car driven over a bump, read and processed.

Accelerometers on the body and on the axle, front and rear, sampled at about 1 kHz and
recorded with a pulse channel (a toothed wheel or an optical sensor giving a fixed
number of pulses per metre travelled). A :class:`RideRecord` holds the samples in SI
units: time [s], accelerations [m/s^2].

Files are CSV with a header row: ``time`` [s] (``time [ms]`` in the header for ms), the
acceleration channels ``front_body``, ``front_axle``, ``rear_body``, ``rear_axle``
[m/s^2] (``[m/s^2]``, ``[m/s2]`` or ``[g]`` in the header, or the ``unit`` argument of
:func:`read_ride_csv`) and an optional ``pulses`` column (any unit: only its level
changes count). One axle's pair may be absent; an axle with one channel of its pair is
an error. Files are only read, never written.

Signal processing:

* :func:`speed_from_pulses`: mean speed from the rising edges of the pulse train;
* :func:`lowpass`: zero-phase Butterworth low-pass;
* :func:`detect_passage`: the time the axle meets the bump;
* :func:`extract_peaks`: peak accelerations during and after the passage;
* :func:`fit_damped_sinusoid`, :func:`peak_spacing`, :func:`spectral_peak`: natural
  frequency and damping ratio of a free response, three ways.
"""

from __future__ import annotations

import csv
import functools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.constants import TWO_PI, G
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.measurements.table import parse_columns as _parse_columns
from suspension_ctrl.measurements.table import read_table

if TYPE_CHECKING:
    from matplotlib.axes import Axes

#: Standard gravity [m/s^2]: the factor of a channel in g.
#: Acceleration channels, in file order.
CHANNELS = ("front_body", "front_axle", "rear_body", "rear_axle")
#: Axles; each has a ``<axle>_body`` and an ``<axle>_axle`` channel.
AXLES = ("front", "rear")
#: Accepted acceleration units and their factors to m/s^2.
ACCELERATION_UNITS = {"m/s^2": 1.0, "m/s2": 1.0, "m/s²": 1.0, "g": G}
#: Accepted time units and their factors to s.
TIME_UNITS = {"s": 1.0, "ms": 1e-3}
#: Fewest data rows of a ride file.
MIN_ROWS = 100
#: Largest deviation of a time step from the median step, relative.
STEP_TOLERANCE = 0.01
_NAMES = ("time", *CHANNELS, "pulses")


def _pair(axle: str) -> tuple[str, str]:
    return f"{axle}_body", f"{axle}_axle"


def _check_axle(axle: object) -> str:
    if axle not in AXLES:
        raise ParameterError(f"`axle`: must be 'front' or 'rear', got {axle!r}")
    return str(axle)


def _uniform_step(time: np.ndarray, where: str, lines: Sequence[int] | None = None) -> float:
    """Median time step [s]; raise unless every step is within 1 % of it."""
    steps = np.diff(time)
    dt = float(np.median(steps))
    bad = np.flatnonzero(np.abs(steps - dt) > STEP_TOLERANCE * dt)
    if bad.size:
        i = int(bad[0])
        at = f"line {lines[i + 1]}" if lines is not None else f"sample {i + 1}"
        raise ParameterError(
            f"{where}: the time step is not uniform: {steps[i] * 1e3:.6g} ms at {at} "
            f"({time[i]:.6g} s to {time[i + 1]:.6g} s) against the median "
            f"{dt * 1e3:.6g} ms (more than {100 * STEP_TOLERANCE:g} % apart); resample "
            "the record or cut it at the gap")
    return dt


@dataclass(frozen=True, eq=False)
class RideRecord:
    """One run over a bump: time [s], accelerations [m/s^2], optionally the pulses.

    Attributes
    ----------
    time : ndarray
        Sample times [s], 1-D, strictly increasing.
    channels : dict of str to ndarray
        Accelerations [m/s^2] by channel name (a subset of :data:`CHANNELS`, stored in
        that order), each the shape of ``time``.
    pulses : ndarray or None
        The pulse channel (any unit), the shape of ``time``.
    source : str or None
        Where the record came from (a file name), used in messages.
    """

    time: np.ndarray
    channels: dict[str, np.ndarray]
    pulses: np.ndarray | None = None
    source: str | None = None

    def __post_init__(self) -> None:
        where = self.source or "`time`"
        t = v.as_float_array("time", self.time)
        if t.ndim != 1 or t.size < 2:
            raise ParameterError(f"{where}: time must be 1-D with at least 2 samples, got "
                                 f"shape {t.shape}")
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            i = int(bad[0])
            raise ParameterError(f"{where}: time does not increase at sample {i + 1} "
                                 f"({t[i]:g} s then {t[i + 1]:g} s)")
        if not isinstance(self.channels, Mapping):
            raise ParameterError(f"`channels`: must be a mapping of channel name to array, "
                                 f"got {type(self.channels).__name__}")
        unknown = [k for k in self.channels if k not in CHANNELS]
        if unknown:
            raise ParameterError(f"`channels`: unknown channel {unknown[0]!r}; use "
                                 f"{', '.join(CHANNELS)}")
        chans = {}
        for name in CHANNELS:
            if name in self.channels:
                arr = np.array(v.as_float_array(f"channels[{name!r}]", self.channels[name]))
                if arr.shape != t.shape:
                    raise ParameterError(f"`channels[{name!r}]`: shape {arr.shape} differs "
                                         f"from the time's {t.shape}")
                chans[name] = arr
        pulses = None
        if self.pulses is not None:
            pulses = np.array(v.as_float_array("pulses", self.pulses))
            if pulses.shape != t.shape:
                raise ParameterError(f"`pulses`: shape {pulses.shape} differs from the "
                                     f"time's {t.shape}")
        object.__setattr__(self, "time", np.array(t))
        object.__setattr__(self, "channels", chans)
        object.__setattr__(self, "pulses", pulses)

    @property
    def sample_rate(self) -> float:
        """Sample rate [Hz] from the median time step.

        Raises ``ParameterError`` (naming the record) when a step is more than 1 % from
        the median.
        """
        return 1.0 / _uniform_step(self.time, self.source or "`time`")

    @property
    def axles(self) -> tuple[str, ...]:
        """The axles whose body and axle channels are both present, in :data:`AXLES` order."""
        return tuple(a for a in AXLES if all(c in self.channels for c in _pair(a)))

    def _channel(self, name: str) -> np.ndarray:
        if name not in self.channels:
            have = ", ".join(self.channels) or "no acceleration channels"
            raise ParameterError(f"{self.source or 'record'}: no {name!r} channel; the "
                                 f"record has {have}")
        return self.channels[name]

    def body(self, axle: str) -> np.ndarray:
        """Body acceleration [m/s^2] above ``axle`` (``"front"`` or ``"rear"``)."""
        return self._channel(_pair(_check_axle(axle))[0])

    def axle(self, axle: str) -> np.ndarray:
        """Acceleration [m/s^2] of ``axle`` (``"front"`` or ``"rear"``)."""
        return self._channel(_pair(_check_axle(axle))[1])

    def speed(self, pulses_per_metre: float) -> float:
        """Mean speed [m/s] from the pulse channel (see :func:`speed_from_pulses`)."""
        if self.pulses is None:
            raise ParameterError(f"{self.source or 'record'}: no pulses channel, so no speed")
        return speed_from_pulses(self.time, self.pulses, pulses_per_metre)

    def filtered(self, cutoff_hz: float, order: int = 4) -> RideRecord:
        """A copy with every acceleration channel low-passed (see :func:`lowpass`).

        The pulses are left as they are.
        """
        fs = self.sample_rate
        return replace(self, channels={k: lowpass(x, fs, cutoff_hz, order)
                                       for k, x in self.channels.items()})

    def to_csv(self, path: str | Path, unit: str = "m/s^2") -> Path:
        """Write ``time [s], <channel> [unit], ..., pulses`` with a header row.

        Parameters
        ----------
        path : str or Path
            The file to write.
        unit : str
            Acceleration unit of the file: ``"m/s^2"`` or ``"g"`` (9.80665 m/s^2).

        Returns
        -------
        Path
        """
        factor = _acceleration_unit("unit", unit)
        path = Path(path)
        names = list(self.channels)
        cols = [self.time] + [self.channels[k] / factor for k in names]
        header = ["time [s]"] + [f"{k} [{unit}]" for k in names]
        if self.pulses is not None:
            cols.append(self.pulses)
            header.append("pulses")
        with path.open("w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(header)
            for row in zip(*cols, strict=True):
                w.writerow([f"{row[0]:.10g}", *(f"{x:.9g}" for x in row[1:])])
        return path

    def plot(self, ax: Axes | None = None, axle: str | None = None, **kwargs: Any) -> Axes:
        """Time histories [s, m/s^2] of every channel, or of ``axle``'s body and axle."""
        import matplotlib.pyplot as plt

        names = list(self.channels) if axle is None else list(_pair(_check_axle(axle)))
        for name in names:
            self._channel(name)
        if ax is None:
            _, ax = plt.subplots()
        for name in names:
            ax.plot(self.time, self.channels[name], label=name.replace("_", " "), **kwargs)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("acceleration [m/s^2]")
        if self.source:
            ax.set_title(self.source)
        ax.legend()
        ax.grid(alpha=0.3)
        return ax


def _acceleration_unit(name: str, unit: object) -> float:
    if unit not in ACCELERATION_UNITS:
        raise ParameterError(f"`{name}`: must be 'm/s^2' or 'g', got {unit!r}")
    return ACCELERATION_UNITS[str(unit)]


def _rename(names: dict[str, str], columns: Mapping[str, str] | None) -> set[str]:
    """Apply ``columns`` (``{name: column in the file}``) to ``names`` in place; returns
    the names renamed.

    Raises
    ------
    ParameterError
        For a name not in ``names`` or a column that is not a non-empty string.
    """
    renamed: set[str] = set()
    for key, col in (columns or {}).items():
        if key not in names:
            raise ParameterError(f"`columns`: unknown name {key!r}; use {', '.join(names)}")
        if not isinstance(col, str) or not col.strip():
            raise ParameterError(f"`columns`: the column for {key!r} must be a non-empty "
                                 f"name, got {col!r}")
        names[key] = col.strip()
        renamed.add(key)
    return renamed


def parse_columns(text: str) -> dict[str, str]:
    """Parse ``text`` such as ``time=t,front_body=fb,pulses=p`` into ``{"time": "t", ...}``.

    Parameters
    ----------
    text : str
        Comma-separated ``name=column`` pairs; names ``time``, ``front_body``,
        ``front_axle``, ``rear_body``, ``rear_axle``, ``pulses``.

    Returns
    -------
    dict
        File column name by record name.
    """
    return _parse_columns(text, _NAMES)


def read_ride_csv(
    path: str | Path,
    *,
    columns: Mapping[str, str] | None = None,
    unit: str | None = None,
) -> RideRecord:
    """Read a ride record from a CSV file with a header row.

    Parameters
    ----------
    path : str or Path
        The file (only read).
    columns : mapping, optional
        File column names by record name (``time``, the :data:`CHANNELS`, ``pulses``);
        names not given keep their own name. A renamed column must be in the file.
    unit : str, optional
        Acceleration unit of the file, ``"m/s^2"`` or ``"g"``. Default: the unit in each
        header (``front_body [g]``), else m/s^2. Time is in s (or ``[ms]`` in the
        header); the pulses may be in any unit.

    Returns
    -------
    RideRecord
        In SI units, with the file's name as ``source``.

    Raises
    ------
    ParameterError
        One clear message for: a missing file, a directory, an empty or binary file; a
        missing ``time`` column or renamed column; an axle with only one channel of its
        pair, or no complete pair; a unit that is not accepted or disagrees with the
        header; a cell that is empty, NaN or not a number (with its line and column);
        fewer than 100 data rows; time that does not increase or whose step is not
        uniform to 1 %.
    """
    if unit is not None:
        _acceleration_unit("unit", unit)
    names = {k: k for k in _NAMES}
    renamed = _rename(names, columns)
    table = read_table(path)
    found: dict[str, int] = {}
    for key, col in names.items():
        i = table.find(col)
        if i is None:
            if key == "time" or key in renamed:
                raise table.missing(col, f"{key}, given in `columns`" if key in renamed
                                    else key)
            continue
        found[key] = i
    owners: dict[int, str] = {}
    for key, i in found.items():
        if i in owners:
            raise ParameterError(f"{table.name}: column {table.columns[i][0]!r} is read as "
                                 f"both {owners[i]} and {key}; rename one in `columns`")
        owners[i] = key
    for axle in AXLES:
        pair = _pair(axle)
        have = [c for c in pair if c in found]
        if len(have) == 1:
            lack = pair[1 - pair.index(have[0])]
            raise ParameterError(
                f"{table.name}: missing column {names[lack]!r} ({lack}): the {axle} axle "
                f"has {names[have[0]]!r} but needs both its body and axle channels; the "
                f"header has {table.header_text()}")
    if not any(all(c in found for c in _pair(a)) for a in AXLES):
        raise ParameterError(
            f"{table.name}: no axle pair: needs columns {names['front_body']!r} and "
            f"{names['front_axle']!r}, or {names['rear_body']!r} and {names['rear_axle']!r}; "
            f"the header has {table.header_text()}")
    factors = {}
    for key, i in found.items():
        col, head = names[key], table.unit(i)
        if key == "time":
            if head and head not in TIME_UNITS:
                raise ParameterError(f"{table.name}: unit {head!r} of column {col!r} is not "
                                     f"accepted; use {' or '.join(TIME_UNITS)}")
            factors[key] = TIME_UNITS[head or "s"]
        elif key in CHANNELS:
            if head and head not in ACCELERATION_UNITS:
                raise ParameterError(f"{table.name}: unit {head!r} of column {col!r} is not "
                                     "accepted; use m/s^2 (or m/s2) or g")
            if unit is not None and head and ACCELERATION_UNITS[head] != ACCELERATION_UNITS[unit]:
                raise ParameterError(f"{table.name}: column {col!r} is in {head!r} by its "
                                     f"header, but unit={unit!r} was given")
            factors[key] = ACCELERATION_UNITS[head or unit or "m/s^2"]
        else:
            factors[key] = 1.0
    data = table.numbers({key: (i, names[key]) for key, i in found.items()})
    table.require_rows(MIN_ROWS, "a ride record")
    t = data["time"] * factors["time"]
    table.require_increasing(t)
    _uniform_step(t, table.name, table.lines)
    chans = {k: data[k] * factors[k] for k in CHANNELS if k in found}
    pulses = data["pulses"] if "pulses" in found else None
    return RideRecord(t, chans, pulses, table.name)


def read_channel_csv(
    path: str | Path,
    channel: str,
    *,
    columns: Mapping[str, str] | None = None,
    unit: str | None = None,
) -> tuple[np.ndarray, np.ndarray, float]:
    """Read one acceleration channel and its time from a CSV file with a header row.

    The file has a ``time`` column [s] (``time [ms]`` in the header for ms) and any
    other columns, of which ``channel`` is read; headers and units as in
    :func:`read_ride_csv`.

    Parameters
    ----------
    path : str or Path
        The file (only read).
    channel : str
        The column to read (any name but ``time``).
    columns : mapping, optional
        File column names by record name: ``time`` and ``channel``, e.g.
        ``{"time": "t", "seat_z": "az"}`` reads ``seat_z`` from the column ``az``.
    unit : str, optional
        The channel's unit, ``"m/s^2"`` or ``"g"``. Default: the header's, else m/s^2.

    Returns
    -------
    time : numpy.ndarray
        Sample times [s].
    values : numpy.ndarray
        The channel [m/s^2].
    dt : float
        The sampling interval [s]: ``(time[-1] - time[0]) / (N - 1)``.

    Raises
    ------
    ParameterError
        As :func:`read_ride_csv`: a missing file or column, an unaccepted or
        contradicting unit, a cell that is empty, NaN or not a number (line and column),
        fewer than 2 data rows, time that does not increase or is not uniform to 1 %.
    """
    if unit is not None:
        _acceleration_unit("unit", unit)
    if not isinstance(channel, str) or not channel.strip() or channel.strip() == "time":
        raise ParameterError(f"`channel`: must be a column name other than 'time', got "
                             f"{channel!r}")
    channel = channel.strip()
    names = {"time": "time", channel: channel}
    _rename(names, columns)
    table = read_table(path)
    found = {}
    for key, col in names.items():
        i = table.find(col)
        if i is None:
            raise table.missing(col, "time" if key == "time" else f"channel {key}")
        found[key] = i
    if found["time"] == found[channel]:
        raise ParameterError(f"{table.name}: column {names[channel]!r} is read as both time "
                             f"and the channel; rename one in `columns`")
    head_t, head = table.unit(found["time"]), table.unit(found[channel])
    if head_t and head_t not in TIME_UNITS:
        raise ParameterError(f"{table.name}: unit {head_t!r} of column {names['time']!r} is "
                             f"not accepted; use {' or '.join(TIME_UNITS)}")
    if head and head not in ACCELERATION_UNITS:
        raise ParameterError(f"{table.name}: unit {head!r} of column {names[channel]!r} is not "
                             "accepted; use m/s^2 (or m/s2) or g")
    if unit is not None and head and ACCELERATION_UNITS[head] != ACCELERATION_UNITS[unit]:
        raise ParameterError(f"{table.name}: column {names[channel]!r} is in {head!r} by its "
                             f"header, but unit={unit!r} was given")
    data = table.numbers({k: (i, names[k]) for k, i in found.items()})
    table.require_rows(2, "a record")
    t = data["time"] * TIME_UNITS[head_t or "s"]
    table.require_increasing(t)
    _uniform_step(t, table.name, table.lines)
    values = data[channel] * ACCELERATION_UNITS[head or unit or "m/s^2"]
    return t, values, float((t[-1] - t[0]) / (t.size - 1))


# --- speed ---------------------------------------------------------------------------


def speed_from_pulses(time: np.ndarray, pulses: np.ndarray, pulses_per_metre: float) -> float:
    """Mean speed [m/s] from the rising edges of a pulse train.

    The threshold is halfway between the 5th and 95th percentiles of ``pulses`` (between
    its minimum and maximum when those percentiles coincide: a train that is high, or
    low, for less than 5 % of the samples). A rising edge is a sample at or above the
    threshold after one below it; its time is interpolated linearly across the
    threshold between the two samples. The speed is
    ``(N_edges - 1) / pulses_per_metre / (t_last_edge - t_first_edge)``, the mean over
    that span.

    Every pulse is counted only while each high and each low phase lasts longer than
    one sample, so the pulse rate must stay below half the sample rate: 55 pulses/m at
    30 km/h (8.33 m/s) is 458 Hz, just enough at 1 kHz with a 50 % duty cycle. Faster
    trains alias to fewer edges and a lower speed. With a square wave sampled at ``dt``
    each edge time is within ``dt/2``, so the relative error of the speed is at most
    ``dt / (t_last_edge - t_first_edge)``.

    Parameters
    ----------
    time : array_like
        Sample times [s], increasing.
    pulses : array_like
        The pulse channel at ``time`` (any unit).
    pulses_per_metre : float
        Calibration [1/m]: pulses per metre travelled, > 0.

    Returns
    -------
    float
        Mean speed [m/s].

    Raises
    ------
    ParameterError
        A non-positive calibration, a constant channel, or fewer than 3 rising edges.
    """
    ppm = v.positive_scalar("pulses_per_metre", pulses_per_metre)
    t = v.as_float_array("time", time)
    p = v.as_float_array("pulses", pulses)
    if t.ndim != 1 or p.shape != t.shape:
        raise ParameterError(f"`pulses`: needs 1-D `time` and `pulses` of one shape, got "
                             f"{t.shape} and {p.shape}")
    lo, hi = np.percentile(p, [5.0, 95.0])
    if hi <= lo:
        lo, hi = float(p.min()), float(p.max())
        if hi <= lo:
            raise ParameterError(f"`pulses`: the channel is constant ({lo:g}); no pulse train")
    thr = 0.5 * (lo + hi)
    high = p >= thr
    idx = np.flatnonzero(~high[:-1] & high[1:]) + 1
    if idx.size < 3:
        raise ParameterError(f"`pulses`: {idx.size} rising edges found (threshold {thr:g}); "
                             "a speed needs at least 3")
    frac = (thr - p[idx - 1]) / (p[idx] - p[idx - 1])
    edges = t[idx - 1] + frac * (t[idx] - t[idx - 1])
    return float((idx.size - 1) / ppm / (edges[-1] - edges[0]))


# --- filtering -----------------------------------------------------------------------


@functools.lru_cache(maxsize=64)
def butterworth_sos(order: int, cutoff_hz: float, sample_rate: float) -> np.ndarray:
    """Second-order sections of a digital Butterworth low-pass (designed once, cached).

    The array is shared between callers: do not modify it.
    """
    from scipy.signal import butter

    return butter(order, cutoff_hz, fs=sample_rate, output="sos")


def lowpass(x: np.ndarray, sample_rate: float, cutoff_hz: float, order: int = 4) -> np.ndarray:
    """Zero-phase Butterworth low-pass along the last axis.

    The Butterworth filter of ``order`` (``scipy.signal.butter(..., output="sos")``) is
    run forwards and backwards (``scipy.signal.sosfiltfilt``): no phase shift, and the
    magnitude response is the filter's squared,
    ``|H(f)|^2 = 1 / (1 + (tan(pi f / fs) / tan(pi fc / fs))^(2 order))``.

    Padding: an odd extension (each end reflected about its end sample, which keeps the
    end value and slope) of ``min(n - 1, max(3 (2 n_sections + 1), 3 fs / fc))`` samples:
    at least three periods of the cut-off, over which the start-up transient of each
    pass decays, where the data allow.

    Parameters
    ----------
    x : array_like
        Samples, filtered along the last axis.
    sample_rate : float
        Sample rate ``fs`` [Hz], > 0.
    cutoff_hz : float
        Cut-off frequency ``fc`` [Hz] (-3 dB of one pass), 0 < fc < fs / 2.
    order : int
        Filter order, >= 1.

    Returns
    -------
    ndarray
        The filtered samples, the shape of ``x``.

    Raises
    ------
    ParameterError
        A cut-off at or above the Nyquist frequency or not positive, an order below 1,
        or fewer samples than the filter needs (more than ``3 (2 n_sections + 1)``).
    """
    from scipy.signal import sosfiltfilt

    arr = v.as_float_array("x", x)
    if arr.ndim < 1:
        raise ParameterError("`x`: must be an array of samples, got a scalar")
    fs = v.positive_scalar("sample_rate", sample_rate)
    fc = v.positive_scalar("cutoff_hz", cutoff_hz)
    order = v.integer("order", order, 1)
    if fc >= 0.5 * fs:
        raise ParameterError(f"`cutoff_hz`: must be below the Nyquist frequency "
                             f"{0.5 * fs:g} Hz, got {fc:g}")
    sos = butterworth_sos(order, fc, fs)
    n = arr.shape[-1]
    need = 3 * (2 * len(sos) + 1)
    if n <= need:
        raise ParameterError(f"`x`: {n} samples are too few for an order-{order} filter; it "
                             f"needs more than {need}")
    padlen = min(n - 1, max(need, math.ceil(3.0 * fs / fc)))
    return sosfiltfilt(sos, arr, axis=-1, padtype="odd", padlen=padlen)


# --- the passage ---------------------------------------------------------------------


def detect_passage(
    time: np.ndarray,
    axle_acceleration: np.ndarray,
    *,
    threshold: float = 0.1,
    noise_window: float = 0.2,
) -> float:
    """Time [s] at which the axle meets the bump.

    The record must start quietly. Its first ``noise_window`` seconds give the baseline
    (their mean, subtracted) and the noise RMS. The first sample whose ``|a|`` reaches
    the level ``max(threshold * peak, 5 * noise RMS)`` marks the event (the first
    corner of the bump, even when a later one gives the largest peak and the response
    between them is quiet); from it the search walks back to the last sample within
    the noise (``|a| <= max(3 * noise RMS, 1e-3 * peak)``) and returns its time.

    Accuracy: for an abrupt onset (a step of the acceleration, a tyre meeting a bump's
    edge) the start lies within one sample after the returned time; for a gradual onset
    the returned time is late by the time the signal takes to grow to 3 noise RMS
    (0.5-1.5 ms for ``20 (tau / 0.08) exp(1 - tau / 0.08) sin(2 pi 12 tau)`` m/s^2
    with noise of 0.05 m/s^2 RMS at 1 kHz).

    Parameters
    ----------
    time : array_like
        Sample times [s], increasing and evenly spaced.
    axle_acceleration : array_like
        Axle acceleration [m/s^2] at ``time`` (filtered, if need be).
    threshold : float
        Level relative to the peak, 0 < threshold < 1.
    noise_window : float
        Duration [s] of the quiet lead-in that measures the noise, > 0.

    Returns
    -------
    float
        The arrival time [s].

    Raises
    ------
    ParameterError
        No clear event (the peak not above 10 x the noise RMS), a noise window of fewer
        than 10 samples, or an event that starts inside the noise window.
    """
    t, a = _pair_arrays(time, axle_acceleration, "axle_acceleration")
    thr = v.positive_scalar("threshold", threshold)
    if thr >= 1:
        raise ParameterError(f"`threshold`: must be below 1, got {thr:g}")
    nw = v.positive_scalar("noise_window", noise_window)
    lead = t < t[0] + nw
    if np.count_nonzero(lead) < 10:
        raise ParameterError(f"`noise_window`: {nw:g} s holds {np.count_nonzero(lead)} "
                             "samples; the noise needs at least 10")
    a0 = np.abs(a - a[lead].mean())
    rms = float(np.sqrt(np.mean(a0[lead] ** 2)))
    k = int(np.argmax(a0))
    peak = float(a0[k])
    if not peak > 10.0 * rms:
        raise ParameterError(
            f"`axle_acceleration`: no clear event: the largest |acceleration| {peak:.3g} "
            f"m/s^2 is not above 10 x the noise RMS ({rms:.3g} m/s^2 over the first "
            f"{nw:g} s)")
    level = max(thr * peak, 5.0 * rms)
    over = np.flatnonzero(a0[:k + 1] >= level)
    first = int(over[0])
    noise_level = max(3.0 * rms, 1e-3 * peak)
    i = first - 1
    while i > 0 and a0[i] > noise_level:
        i -= 1
    if t[i] < t[0] + nw:
        raise ParameterError(
            f"`axle_acceleration`: the event starts at {t[i]:g} s, inside the noise window "
            f"(the first {nw:g} s); shorten `noise_window`")
    return float(t[i])


def _pair_arrays(time: object, values: object, name: str) -> tuple[np.ndarray, np.ndarray]:
    t = v.as_float_array("time", time)
    x = v.as_float_array(name, values)
    if t.ndim != 1 or x.shape != t.shape:
        raise ParameterError(f"`{name}`: needs 1-D `time` and `{name}` of one shape, got "
                             f"{t.shape} and {x.shape}")
    if t.size < 3:
        raise ParameterError(f"`time`: needs at least 3 samples, got {t.size}")
    if np.any(np.diff(t) <= 0):
        i = int(np.flatnonzero(np.diff(t) <= 0)[0])
        raise ParameterError(f"`time`: does not increase at sample {i + 1} ({t[i]:g} s "
                             f"then {t[i + 1]:g} s)")
    return t, x


def _vertex(t: np.ndarray, x: np.ndarray, k: int, lo: int, hi: int) -> tuple[float, float]:
    """Value and time of the parabola through samples ``k - 1, k, k + 1`` at its vertex.

    Only when both neighbours lie in ``[lo, hi)``; otherwise the sample itself.
    """
    if k - 1 < lo or k + 1 >= hi:
        return float(x[k]), float(t[k])
    y0, y1, y2 = x[k - 1], x[k], x[k + 1]
    den = y0 - 2.0 * y1 + y2
    if den == 0.0:
        return float(y1), float(t[k])
    d = 0.5 * (y0 - y2) / den
    if abs(d) > 1.0:
        return float(y1), float(t[k])
    value = y1 - 0.25 * (y0 - y2) * d
    dt = t[k + 1] - t[k] if d > 0 else t[k] - t[k - 1]
    return float(value), float(t[k] + d * dt)


def _abs_peak(t: np.ndarray, x: np.ndarray, mask: np.ndarray, what: str) -> tuple[float, float]:
    """Largest ``|x|`` over ``mask`` (contiguous) by parabolic interpolation, and its time."""
    idx = np.flatnonzero(mask)
    if not idx.size:
        raise ParameterError(what)
    lo, hi = int(idx[0]), int(idx[-1]) + 1
    k = lo + int(np.argmax(np.abs(x[lo:hi])))
    sign = 1.0 if x[k] >= 0 else -1.0
    value, when = _vertex(t, sign * x, k, lo, hi)
    return abs(value), when


def extract_peaks(
    time: np.ndarray,
    body: np.ndarray,
    axle: np.ndarray,
    arrival: float,
    duration: float,
) -> dict[str, float]:
    """Peak accelerations of the body and the axle from the arrival at the bump on.

    Each peak is the largest ``|a|``, refined by the parabola through the largest
    ``|sample|`` and its two neighbours (taken with the sign of that sample) at its
    vertex, when both neighbours are inside the window; its error for a smooth peak
    sampled at ``dt`` is of order ``(w dt)^4`` relative (``w`` the peak's angular
    frequency). The values are taken as given: remove any offset before.

    Parameters
    ----------
    time : array_like
        Sample times [s], increasing.
    body, axle : array_like
        Body and axle accelerations [m/s^2] at ``time``.
    arrival : float
        Time [s] the axle meets the bump (:func:`detect_passage`), within the record.
    duration : float
        Duration [s] of the passage over the bump (bump length / speed), > 0.

    Returns
    -------
    dict
        ``arrival_time``, ``passage_duration`` [s]; for ``q`` in ``body`` and ``axle``:
        ``peak_q_acceleration`` (largest ``|a|`` from the arrival on),
        ``peak_q_acceleration_during`` (arrival to arrival + duration),
        ``peak_q_acceleration_after`` (after that) [m/s^2], and
        ``peak_q_acceleration_time``: the time of the largest ``|a|`` from the arrival
        [s].

    Raises
    ------
    ParameterError
        Arrays of different shapes, an arrival outside the record, a non-positive
        duration, or a window without samples (the passage ending after the record).
    """
    t, b = _pair_arrays(time, body, "body")
    _, w = _pair_arrays(time, axle, "axle")
    t0 = v.as_float_array("arrival", arrival)
    if t0.ndim or not t[0] <= float(t0) < t[-1]:
        raise ParameterError(f"`arrival`: must be a time within the record [{t[0]:g}, "
                             f"{t[-1]:g}] s, got {arrival!r}")
    t0 = float(t0)
    dur = v.positive_scalar("duration", duration)
    end = t0 + dur
    if end >= t[-1]:
        raise ParameterError(f"`duration`: the passage ends at {end:g} s, not before the "
                             f"record's end {t[-1]:g} s; nothing is left after it")
    out = {"arrival_time": t0, "passage_duration": dur}
    windows = {"": (t >= t0, f"from the arrival {t0:g} s"),
               "_during": ((t >= t0) & (t <= end), f"during the passage [{t0:g}, {end:g}] s"),
               "_after": (t > end, f"after the passage (from {end:g} s)")}
    for name, x in (("body", b), ("axle", w)):
        for suffix, (mask, label) in windows.items():
            value, when = _abs_peak(t, x, mask, f"`duration`: no {name} samples {label}")
            out[f"peak_{name}_acceleration{suffix}"] = value
            if not suffix:
                out[f"peak_{name}_acceleration_time"] = when - t0
    order = ["arrival_time", "passage_duration"]
    for name in ("body", "axle"):
        order += [f"peak_{name}_acceleration{s}" for s in ("", "_during", "_after", "_time")]
    return {k: out[k] for k in order}


# --- flights ------------------------------------------------------------------------


#: Share of the static load below which the estimated contact force counts as zero.
FLIGHT_THRESHOLD = 0.1
#: Shortest flight [s] that :func:`detect_flights` reports (shorter dips are noise).
MIN_FLIGHT = 0.005


def detect_flights(time: object, body: object, axle: object, mass_ratio: float, *,
                   gravity: float = 9.81, threshold: float = FLIGHT_THRESHOLD,
                   min_duration: float = MIN_FLIGHT) -> list[tuple[float, float]]:
    """When the wheel under an axle was off the road, from its two accelerometers.

    The vertical momentum of the sprung mass ``ms`` above the axle and the unsprung mass
    ``mu`` gives the total contact force, ``F = ms ((1 + mu/ms) g + a_body + (mu/ms)
    a_axle)`` with the accelerations measured from rest (gravity not included, as a
    baseline-corrected accelerometer reads them). It is exact for a quarter car and
    close to it for an axle of a car whose pitch and bounce are nearly uncoupled. The
    wheel flies where ``F`` is below ``threshold`` times the static load for at least
    ``min_duration``.

    Parameters
    ----------
    time : array_like
        Sample times [s].
    body, axle : array_like
        Body and axle accelerations [m/s^2] at those times (low-passed,
        baseline-corrected).
    mass_ratio : float
        ``mu / ms`` [-], > 0.
    gravity : float
        ``g`` [m/s^2], > 0.
    threshold : float
        Fraction of the static load, in (0, 1).
    min_duration : float
        Shortest flight reported [s], >= 0.

    Returns
    -------
    list of (float, float)
        Start and end [s] of each flight.
    """
    t, a_b = _pair_arrays(time, body, "body")
    _, a_w = _pair_arrays(time, axle, "axle")
    mu = v.positive_scalar("mass_ratio", mass_ratio)
    g = v.positive_scalar("gravity", gravity)
    threshold = v.positive_scalar("threshold", threshold)
    if not threshold < 1:
        raise ParameterError(f"`threshold`: must be below 1, got {threshold:g}")
    min_duration = v.nonnegative_scalar("min_duration", min_duration)
    share = ((1 + mu) * g + a_b + mu * a_w) / ((1 + mu) * g)
    low = np.concatenate([[False], share < threshold, [False]])
    edges = np.flatnonzero(np.diff(low.astype(int)))
    out = []
    for k0, k1 in zip(edges[0::2], edges[1::2], strict=True):
        start, end = float(t[k0]), float(t[k1 - 1])
        if end - start >= min_duration:
            out.append((start, end))
    return out


# --- modal estimates -----------------------------------------------------------------


@dataclass(frozen=True)
class ModalEstimate:
    """Natural frequency and damping ratio of a free response, with standard errors.

    The response is ``offset + amplitude exp(-sigma tau) cos(wd tau + phase)``,
    ``tau = t - start``, of a mode with eigenvalue ``lambda = -sigma + i wd``.

    Attributes
    ----------
    frequency_hz : float
        Undamped natural frequency ``|lambda| / (2 pi)`` [Hz].
    damping_ratio : float
        ``-Re(lambda) / |lambda| = sigma / |lambda|``.
    damped_frequency_hz : float
        ``wd / (2 pi)`` [Hz].
    frequency_hz_stderr, damping_ratio_stderr : float
        Standard errors of ``frequency_hz`` [Hz] and ``damping_ratio``.
    amplitude : float
        ``amplitude`` of the model at ``start`` [unit of the signal].
    phase : float
        ``phase`` [rad], in (-pi, pi].
    offset : float
        ``offset`` [unit of the signal].
    rms_residual : float
        RMS of the signal minus the model over the window [unit of the signal].
    n_samples : int
        Samples in the window.
    method : str
        How the estimate was made.
    other : ModalEstimate or None
        The second mode of a two-mode fit (the higher frequency).
    """

    frequency_hz: float
    damping_ratio: float
    damped_frequency_hz: float
    frequency_hz_stderr: float
    damping_ratio_stderr: float
    amplitude: float
    phase: float
    offset: float
    rms_residual: float
    n_samples: int
    method: str
    other: ModalEstimate | None = None


def _window(time: object, signal: object, start: object, stop: object,
            minimum: int) -> tuple[np.ndarray, np.ndarray, float, float]:
    """Samples ``start <= t <= stop`` as ``(tau = t - start, x, start, stop)``."""
    t, x = _pair_arrays(time, signal, "signal")
    t_start = v.as_float_array("start", start)
    if t_start.ndim or not t[0] <= float(t_start) < t[-1]:
        raise ParameterError(f"`start`: must be a time within the record [{t[0]:g}, "
                             f"{t[-1]:g}] s, got {start!r}")
    t_start = float(t_start)
    if stop is None:
        t_stop = float(t[-1])
    else:
        t_stop = v.as_float_array("stop", stop)
        if t_stop.ndim or not float(t_stop) > t_start:
            raise ParameterError(f"`stop`: must be a time after `start` ({t_start:g} s), got "
                                 f"{stop!r}")
        t_stop = float(t_stop)
    sel = (t >= t_start) & (t <= t_stop)
    n = int(np.count_nonzero(sel))
    if n < minimum:
        raise ParameterError(f"`start`, `stop`: the window [{t_start:g}, {t_stop:g}] s holds "
                             f"{n} samples; at least {minimum} are needed")
    xs = x[sel]
    if np.ptp(xs) == 0:
        raise ParameterError(f"`signal`: no oscillation: constant ({xs[0]:g}) in the window "
                             f"[{t_start:g}, {t_stop:g}] s")
    return t[sel] - t_start, xs, t_start, t_stop


def _modal(sigma: float, wd: float, cov: np.ndarray | None) -> dict[str, float]:
    """Frequencies, damping ratio and their standard errors from ``(sigma, wd)``."""
    lam = math.hypot(sigma, wd)
    out = {"frequency_hz": lam / TWO_PI, "damping_ratio": sigma / lam,
           "damped_frequency_hz": wd / TWO_PI}
    if cov is None:
        return out
    g_f = np.array([sigma, wd]) / (TWO_PI * lam)
    g_z = np.array([wd * wd, -sigma * wd]) / lam**3
    out["frequency_hz_stderr"] = float(math.sqrt(max(g_f @ cov @ g_f, 0.0)))
    out["damping_ratio_stderr"] = float(math.sqrt(max(g_z @ cov @ g_z, 0.0)))
    return out


def _basis(tau: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """Columns ``1, e^(-s tau) cos(w tau), e^(-s tau) sin(w tau)`` for each ``(s, w)``."""
    cols = [np.ones_like(tau)]
    for s, w in theta.reshape(-1, 2):
        env = np.exp(-s * tau)
        cols += [env * np.cos(w * tau), env * np.sin(w * tau)]
    return np.column_stack(cols)


def _linear(phi: np.ndarray, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Least-squares coefficients of ``x`` on the columns of ``phi``, and a thin Q."""
    q, r = np.linalg.qr(phi)
    return np.linalg.lstsq(r, q.T @ x, rcond=None)[0], q


def _mode_derivatives(tau: np.ndarray, theta: np.ndarray, c: np.ndarray) -> np.ndarray:
    """Derivatives of the model ``phi(theta) c`` by each ``sigma_k`` and ``wd_k``."""
    cols = []
    for k, (s, w) in enumerate(theta.reshape(-1, 2)):
        a, b = c[1 + 2 * k], c[2 + 2 * k]
        env = np.exp(-s * tau)
        cs, sn = env * np.cos(w * tau), env * np.sin(w * tau)
        cols += [-tau * (a * cs + b * sn), tau * (b * cs - a * sn)]
    return np.column_stack(cols)


def _vp_fit(tau: np.ndarray, x: np.ndarray, theta0: np.ndarray) -> tuple[np.ndarray, float]:
    """Variable-projection least squares on ``theta = (sigma_k, wd_k)``; and its RSS."""
    from scipy.optimize import least_squares

    big = np.full_like(x, 1e6 * (float(np.max(np.abs(x))) + 1.0))

    def fun(theta):
        phi = _basis(tau, theta)
        if not np.all(np.abs(phi) < 1e100):  # overflowing trial step: reject it
            return big
        c, _ = _linear(phi, x)
        return x - phi @ c

    def jac(theta):
        phi = _basis(tau, theta)
        c, q = _linear(phi, x)
        d = _mode_derivatives(tau, theta, c)
        return -(d - q @ (q.T @ d))  # Kaufman's approximation

    # 0 <= wd <= 0.95 pi / dt: faster modes alias onto slower ones on the samples, and
    # at pi / dt the sine's samples vanish
    dt = float(np.median(np.diff(tau)))
    m = theta0.size // 2
    lower = np.tile([-20.0 / float(tau[-1]), 0.0], m)
    upper = np.tile([math.pi / dt, 0.95 * math.pi / dt], m)
    theta0 = np.clip(theta0, lower + 1e-9 * (upper - lower), upper - 1e-9 * (upper - lower))
    with np.errstate(over="ignore", invalid="ignore"):
        try:
            sol = least_squares(fun, theta0, jac=jac, bounds=(lower, upper), method="trf",
                                x_scale="jac", ftol=1e-15, xtol=1e-15, gtol=1e-15,
                                max_nfev=1000)
        except (ValueError, np.linalg.LinAlgError):
            return theta0, math.inf
    if not np.all(np.isfinite(sol.fun)):
        return theta0, math.inf
    return sol.x, float(sol.fun @ sol.fun)


def _determined(tau: np.ndarray, x: np.ndarray, theta: np.ndarray) -> bool:
    """Whether a fit is a proper solution: finite, every amplitude below 100 x the
    signal's range and a Jacobian of full rank (not two modes cancelling each other)."""
    if not np.all(np.isfinite(theta)):
        return False
    phi = _basis(tau, theta)
    if not np.all(np.abs(phi) < 1e100):
        return False
    c, _ = _linear(phi, x)
    amps = np.hypot(c[1::2], c[2::2])
    if not np.all(amps < 100.0 * float(np.ptp(x))):
        return False
    jac = np.column_stack([phi, _mode_derivatives(tau, theta, c)])
    scale = np.linalg.norm(jac, axis=0)
    if not np.all(scale > 0):
        return False
    sv = np.linalg.svd(jac / scale, compute_uv=False)
    return bool(sv[-1] > 1e-12 * sv[0])


def _spectrum(x: np.ndarray, dt: float, window: str) -> tuple[np.ndarray, np.ndarray]:
    """Amplitude spectrum of ``x`` (mean removed), zero-padded to >= 16 x: (f, |X|)."""
    n = x.size
    w = np.hanning(n) if window == "hann" else np.ones(n)
    nfft = 1 << math.ceil(math.log2(16 * n))
    return np.fft.rfftfreq(nfft, dt), np.abs(np.fft.rfft((x - x.mean()) * w, nfft))


def _candidates(tau: np.ndarray, x: np.ndarray, wmin: float, wmax: float,
                guesses: Sequence[float]) -> list[np.ndarray]:
    """Start values ``(sigma, wd)`` from the spectrum, zero crossings and ``guesses``."""
    dt = float(np.median(np.diff(tau)))
    f, mag = _spectrum(x, dt, "rectangular")
    band = (TWO_PI * f >= wmin) & (TWO_PI * f <= wmax)
    freqs = [TWO_PI * g for g in guesses]
    if np.any(band):
        k = np.flatnonzero(band)[int(np.argmax(mag[band]))]
        freqs.append(TWO_PI * float(f[k]))
    xc = x - np.median(x)
    crossings = np.count_nonzero(np.signbit(xc[1:]) != np.signbit(xc[:-1]))
    if crossings >= 2:
        freqs.append(math.pi * (crossings - 1) / float(tau[-1] - tau[0]))
    kept: list[float] = []
    for w in (min(max(w, wmin), wmax) for w in freqs):
        if all(abs(w / u - 1.0) > 0.1 for u in kept):  # one start per 10 % of frequency
            kept.append(w)
    out = []
    for w in kept:
        for zeta in (0.1, 0.45):
            out.append(np.array([zeta * w / math.sqrt(1 - zeta * zeta), w]))
    return out


def fit_damped_sinusoid(
    time: np.ndarray,
    signal: np.ndarray,
    *,
    start: float,
    stop: float | None = None,
    n_modes: int = 1,
    guess_hz: float | Sequence[float] | None = None,
) -> ModalEstimate:
    """Fit damped sinusoids to a free response; the natural frequency and damping ratio.

    The model is ``offset + sum_k A_k exp(-sigma_k tau) cos(wd_k tau + phi_k)`` with
    ``tau = t - start`` over the samples ``start <= t <= stop``. The amplitudes, phases
    and offset enter linearly and are projected out (variable projection with Kaufman's
    Jacobian); ``(sigma_k, wd_k)`` are found by :func:`scipy.optimize.least_squares`
    (trust region, ``0 <= wd_k <= 0.95 pi / dt``: a faster mode would alias onto a
    slower one) from several start values: the largest peak of the window's spectrum
    (rectangular window, zero-padded), the mean spacing of zero crossings and
    ``guess_hz`` (one start per 10 % of frequency), each with damping ratios 0.1 and
    0.45. The lowest residual of a determined solution wins (finite, amplitudes below
    100 x the signal's range, a Jacobian of full rank). A second mode starts from the
    spectrum of the one-mode fit's residual.

    Standard errors are those of least squares, ``s^2 (J^T J)^-1`` with the Jacobian
    ``J`` of the full model in every parameter and ``s^2 = RSS / (n - p)``, carried to
    ``fn`` and ``zeta`` to first order. They assume white noise: the noise of a record
    low-passed by :func:`lowpass` at ``fc`` (order 4, equivalent noise bandwidth about
    ``0.9 fc``) is correlated, and its standard errors are too small by about
    ``sqrt(fs / (1.8 fc))`` (3.3 for 50 Hz at 1 kHz).

    Parameters
    ----------
    time : array_like
        Sample times [s], increasing and evenly spaced.
    signal : array_like
        The response at ``time`` (any unit).
    start : float
        Start of the window [s], within the record; the free response begins there.
    stop : float, optional
        End of the window [s]; default the end of the record.
    n_modes : int
        1 or 2 modes.
    guess_hz : float or sequence of float, optional
        Start values of the damped frequencies [Hz] (one, or one per mode); default
        from the spectrum.

    Returns
    -------
    ModalEstimate
        ``method="damped sinusoid fit"``; with two modes the lower-frequency one, the
        other as its ``other``.

    Raises
    ------
    ParameterError
        A window of fewer than 20 samples, a constant signal, no oscillation (less
        than one full cycle of the fitted mode in the window), or no start value that
        converges to a determined solution (finite, amplitudes below 100 x the
        signal's range, a Jacobian of full rank).
    """
    tau, x, t_start, t_stop = _window(time, signal, start, stop, 20)
    if n_modes not in (1, 2) or isinstance(n_modes, bool):
        raise ParameterError(f"`n_modes`: must be 1 or 2, got {n_modes!r}")
    if guess_hz is None:
        guesses: list[float] = []
    else:
        g = v.positive("guess_hz", guess_hz)
        guesses = [float(gg) for gg in np.atleast_1d(g)]
        if g.ndim > 1 or len(guesses) > n_modes:
            raise ParameterError(f"`guess_hz`: one value, or one per mode ({n_modes}), got "
                                 f"{guess_hz!r}")
    n = tau.size
    dt = float(np.median(np.diff(tau)))
    span = float(tau[-1])
    wmin, wmax = TWO_PI / span, math.pi / dt
    best, rss = None, math.inf
    for theta0 in _candidates(tau, x, wmin, wmax, guesses[:1]):
        theta, r = _vp_fit(tau, x, theta0)
        if r < rss and _determined(tau, x, theta):
            best, rss = theta, r
    if best is not None and n_modes == 2:
        one = best
        c, _ = _linear(_basis(tau, one), x)
        resid = x - _basis(tau, one) @ c
        best, rss = None, math.inf
        for second in _candidates(tau, resid, wmin, wmax, guesses[1:]):
            theta, r = _vp_fit(tau, x, np.concatenate([one, second]))
            if r < rss and _determined(tau, x, theta):
                best, rss = theta, r
    if best is None or not math.isfinite(rss):
        raise ParameterError(
            f"`signal`: no fit of {n_modes} damped sinusoid{'s' if n_modes > 1 else ''} "
            f"converged to a determined solution in the window [{t_start:g}, {t_stop:g}] s "
            "(each start value diverged or gave cancelling modes); fit fewer modes or "
            "choose another window")
    theta = best.reshape(-1, 2).copy()
    theta[:, 1] = np.abs(theta[:, 1])
    theta = theta[np.argsort(theta[:, 1])].ravel()
    phi = _basis(tau, theta)
    c, _ = _linear(phi, x)
    res = x - phi @ c
    rss = float(res @ res)
    p = 1 + 4 * n_modes
    jac = np.column_stack([phi, _mode_derivatives(tau, theta, c)])
    scale = np.linalg.norm(jac, axis=0)
    _, sv, vt = np.linalg.svd(jac / scale, full_matrices=False)
    s2 = rss / max(n - p, 1)
    cov = (vt.T / sv**2) @ vt * s2 / np.outer(scale, scale)
    modes = []
    for k in range(n_modes):
        s, w = theta[2 * k], theta[2 * k + 1]
        i = 1 + 2 * n_modes + 2 * k
        est = _modal(s, w, cov[i:i + 2, i:i + 2])
        a, b = c[1 + 2 * k], c[2 + 2 * k]
        modes.append(ModalEstimate(
            est["frequency_hz"], est["damping_ratio"], est["damped_frequency_hz"],
            est["frequency_hz_stderr"], est["damping_ratio_stderr"],
            float(math.hypot(a, b)), float(math.atan2(-b, a)), float(c[0]),
            float(math.sqrt(rss / n)), n, "damped sinusoid fit"))
    cycles = modes[0].damped_frequency_hz * (t_stop - t_start)
    if cycles < 1.0:
        raise ParameterError(
            f"`signal`: no oscillation: the window [{t_start:g}, {t_stop:g}] s holds "
            f"{cycles:.2f} cycles of the fitted {modes[0].damped_frequency_hz:.4g} Hz; at "
            "least one full cycle is needed")
    if n_modes == 2:
        return replace(modes[0], other=modes[1])
    return modes[0]


#: Smallest swing, as a fraction of the window's range, that peak spacing counts: the
#: third-difference noise estimate sees white noise only, and noise low-passed by a
#: recorder is smooth from sample to sample.
SPACING_FLOOR = 0.05


def _noise_rms(x: np.ndarray) -> float:
    """Robust white-noise RMS of a smooth signal from its third differences (MAD)."""
    d3 = np.diff(x, 3)
    return float(1.4826 * np.median(np.abs(d3 - np.median(d3))) / math.sqrt(20.0))


def _line(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Least-squares line ``y = a + b x``: ``(a, b, stderr of b)`` (inf without dof)."""
    xm = x.mean()
    sxx = float(np.sum((x - xm) ** 2))
    b = float(np.sum((x - xm) * (y - y.mean())) / sxx)
    a = float(y.mean() - b * xm)
    dof = x.size - 2
    if dof < 1:
        return a, b, math.inf
    res = y - a - b * x
    return a, b, float(math.sqrt(float(res @ res) / dof / sxx))


def _extrema(x: np.ndarray, delta: float) -> list[tuple[int, int]]:
    """Alternating turning points ``(index, +1 for a maximum, -1 for a minimum)``.

    A maximum counts once the signal has fallen ``delta`` below it, a minimum once it
    has risen ``delta`` above it; points at the window's ends are not turning points.
    """
    out: list[tuple[int, int]] = []
    k_hi = k_lo = 0
    look_for_max = True
    for i in range(1, x.size):
        if x[i] > x[k_hi]:
            k_hi = i
        if x[i] < x[k_lo]:
            k_lo = i
        if look_for_max and x[i] < x[k_hi] - delta:
            out.append((k_hi, 1))
            look_for_max, k_lo = False, i
        elif not look_for_max and x[i] > x[k_lo] + delta:
            out.append((k_lo, -1))
            look_for_max, k_hi = True, i
    return [(k, s) for k, s in out if 0 < k < x.size - 1]


def _local_vertex(t: np.ndarray, x: np.ndarray, k: int, w: int) -> tuple[float, float]:
    """Vertex (value, time) of the least-squares parabola through samples ``k +- w``.

    The sample itself when the window holds fewer than 3 samples or the parabola's
    vertex is not a maximum within the window.
    """
    lo, hi = max(k - w, 0), min(k + w + 1, x.size)
    if hi - lo < 3:
        return float(x[k]), float(t[k])
    u = t[lo:hi] - t[k]
    c2, c1, c0 = np.polyfit(u, x[lo:hi], 2)
    if not c2 < 0:
        return float(x[k]), float(t[k])
    d = -c1 / (2.0 * c2)
    if not u[0] <= d <= u[-1]:
        return float(x[k]), float(t[k])
    return float(c0 + 0.5 * c1 * d), float(t[k] + d)


def peak_spacing(
    time: np.ndarray,
    signal: np.ndarray,
    *,
    start: float,
    stop: float | None = None,
) -> ModalEstimate:
    """Natural frequency and damping ratio from the spacing and decay of the extrema.

    The maxima and minima of the window alternate. An extremum counts once the signal
    has retreated from it by 6 x the noise RMS or 1 % of the window's range, whichever
    is larger; the sequence ends at the first peak-to-peak excursion below 20 x the
    noise RMS or 2 % of the range, where noise would bias the decrement. The noise RMS
    is the larger of a third-difference estimate (white noise) and the residual of a
    cubic Savitzky-Golay smoother a sixth of a half cycle wide (noise band-limited by a
    recorder, which is smooth from sample to sample), the half cycle from a first pass
    that counts only swings above :data:`SPACING_FLOOR` of the range. Each extremum is
    refined by the vertex of the least-squares parabola through its largest sample and
    ``w`` samples either side: ``w = 1`` (the three-point parabola) for a clean signal;
    with noise, the samples within about 3 noise RMS of the largest extremum's top
    (``+-sqrt(12 noise / range)`` rad), so that the noise does not bias the extremum
    upwards (the largest of many noisy samples near a flat top would). The damped
    frequency is ``1 / (2 b)`` with ``b`` the slope of the least-squares line of the
    extremum times against their count; ``sigma`` is minus the slope of the
    least-squares line of ``log`` of the peak-to-peak excursions ``|x_(k+1) - x_k|``
    against the time of ``x_k``. Excursions decay as the extrema about the equilibrium
    do (by ``exp(-sigma pi / wd)`` a half period), but need no offset: this is the
    logarithmic decrement of ``|extremum - offset|`` without estimating the offset.

    For ``x = A exp(-sigma tau) cos(wd tau + phi)`` the extrema are exactly ``pi / wd``
    apart (at ``wd tau + phi = k pi - atan(sigma / wd)``, shifted from the peaks of the
    cosine by ``atan(zeta / sqrt(1 - zeta^2))``, the same for all), and their magnitudes
    fall exactly by ``exp(-sigma pi / wd)``: the estimates are exact but for the
    parabolic interpolation of sampled extrema. The standard errors are those of the
    two line fits, taken as independent; with only three extrema (two excursions,
    no residual) that of the decay is propagated from the noise RMS,
    ``var(log h) = 2 noise^2 / h^2``. With so few degrees of freedom the standard
    errors are rough, and with noise the few usable extrema bias the damping ratio
    (by about -3 % for ``zeta = 0.3`` and noise of 1 % of the amplitude):
    :func:`fit_damped_sinusoid` is the better estimator; this one is a check on it.

    Parameters
    ----------
    time : array_like
        Sample times [s], increasing and evenly spaced.
    signal : array_like
        The free response at ``time`` (any unit).
    start : float
        Start of the window [s], within the record.
    stop : float, optional
        End of the window [s]; default the end of the record.

    Returns
    -------
    ModalEstimate
        ``method="peak spacing"``; ``amplitude``, ``phase`` and ``offset`` of the
        damped cosine through the extrema, and the RMS of the signal minus it.

    Raises
    ------
    ParameterError
        A window of fewer than 20 samples, a constant signal, or fewer than 3 extrema.
    """
    tau, x, t_start, t_stop = _window(time, signal, start, stop, 20)
    noise = _noise_rms(x)
    span = float(np.ptp(x))
    found = _extrema(x, max(6.0 * noise, SPACING_FLOOR * span))
    if len(found) >= 3:
        # band-limited noise: the residual of a cubic smoother a third of a half cycle
        # wide, from the first pass's spacing; then the extrema again, 1 % floor
        from scipy.signal import savgol_filter

        half = float(np.median(np.diff([k for k, _ in found])))
        width = max(7, 2 * int(half / 6) + 1)
        if width < x.size:
            noise = max(noise, float(np.std(x - savgol_filter(x, width, 3))))
            found = _extrema(x, max(6.0 * noise, 0.01 * span))
    w = 1
    if len(found) >= 2 and span > 0:
        # samples within about 3 noise RMS of the largest extremum: +-sqrt(12 noise/span) rad
        half_samples = float(np.median(np.diff([k for k, _ in found])))
        w = min(max(1, round(math.sqrt(12.0 * noise / span) * half_samples / math.pi)),
                max(1, int(half_samples / 4)))
    ext_t, ext_x = [], []
    for k, sign in found:
        value, when = _local_vertex(tau, sign * x, k, w)
        ext_t.append(when)
        ext_x.append(sign * value)
    ext_t, ext_x = np.array(ext_t), np.array(ext_x)
    exc = np.abs(np.diff(ext_x))
    small = np.flatnonzero(exc < max(20.0 * noise, 0.02 * span))
    if small.size:
        keep = int(small[0]) + 1
        ext_t, ext_x, exc = ext_t[:keep], ext_x[:keep], exc[:keep - 1]
    if ext_t.size < 3:
        raise ParameterError(
            f"`signal`: {ext_t.size} extrema found in the window [{t_start:g}, {t_stop:g}] "
            f"s (with excursions above 20 x the noise RMS {noise:.3g} and 2 % of the "
            "range); peak spacing needs at least 3")
    count = np.arange(ext_t.size, dtype=float)
    t0, half, half_se = _line(count, ext_t)
    wd = math.pi / half
    wd_se = math.pi * half_se / half**2
    c0, slope, slope_se = _line(ext_t[:-1], np.log(exc))
    if not math.isfinite(slope_se):
        # two excursions leave no residual: propagate the noise, var(log h) = 2 noise^2/h^2
        slope_se = math.sqrt(2.0 * noise**2 * float(np.sum(exc**-2.0))) / float(
            ext_t[1] - ext_t[0])
    sigma = -slope
    if not sigma > 0:
        raise ParameterError(
            f"`signal`: the extrema in [{t_start:g}, {t_stop:g}] s do not decay (their "
            f"envelope grows at {-sigma:.3g} 1/s): not a free response; check the window "
            "(the bump's length and the speed)")
    est = _modal(sigma, wd, np.diag([slope_se**2, wd_se**2]))
    r = math.exp(-sigma * half)
    amp0 = math.exp(c0) / (1.0 + r)  # |extremum - offset| at tau = 0
    sign0 = 1.0 if found[0][1] > 0 else -1.0
    ext_dev = sign0 * (-1.0) ** count * amp0 * np.exp(-sigma * ext_t)
    offset = float(np.mean(ext_x - ext_dev))
    shift = math.atan2(sigma, wd)
    phase = -shift - wd * t0 + (0.0 if sign0 > 0 else math.pi)
    phase = math.atan2(math.sin(phase), math.cos(phase))
    amplitude = amp0 / math.cos(shift)
    model = offset + amplitude * np.exp(-sigma * tau) * np.cos(wd * tau + phase)
    rms = float(np.sqrt(np.mean((x - model) ** 2)))
    return ModalEstimate(est["frequency_hz"], est["damping_ratio"],
                         est["damped_frequency_hz"], est["frequency_hz_stderr"],
                         est["damping_ratio_stderr"],
                         amplitude, phase, offset, rms, int(tau.size), "peak spacing")


def spectral_peak(
    time: np.ndarray,
    signal: np.ndarray,
    *,
    start: float,
    stop: float | None = None,
    fmin: float = 0.0,
    fmax: float | None = None,
    window: str = "hann",
) -> tuple[float, float, float]:
    """Frequency and half-power bandwidth of the largest peak of the amplitude spectrum.

    The window's samples, mean removed, are multiplied by a Hann (or rectangular)
    window and zero-padded to at least 16 x their number. The largest local maximum of
    the amplitude spectrum inside ``[fmin, fmax]`` (a value at the band's edge is not a
    peak) is refined by the parabola through the logarithms of it and its two
    neighbours (exact for a Gaussian peak; a small fraction of the padded bin
    otherwise). The half-power bandwidth is the distance between the frequencies, on
    either side, where ``|X|`` falls to ``1 / sqrt(2)`` of the peak (linear
    interpolation between bins); when one side does not fall so far within the band,
    twice the other side's half-width.

    A free decay (the response after the bump) starts at its largest: a Hann window
    suppresses that start, and for a decay that dies out within the window narrows the
    peak (to about 0.9 of ``2 zeta fn`` for ``sigma T = 6``, 0.6 for ``sigma T = 13``,
    ``T`` the window's duration). Use ``window="rectangular"`` for the bandwidth of a
    free decay that dies out within the window (``sigma T >= 5``): its spectrum is then
    the Lorentzian of the mode, with half-power bandwidth ``sigma / pi``, about
    ``2 zeta fn``. The Hann window suits an oscillation that lasts through the window
    (truncated, not decayed).

    Parameters
    ----------
    time : array_like
        Sample times [s], increasing and evenly spaced.
    signal : array_like
        The signal at ``time`` (any unit).
    start : float
        Start of the window [s], within the record.
    stop : float, optional
        End of the window [s]; default the end of the record.
    fmin : float
        Lowest frequency searched [Hz], >= 0.
    fmax : float, optional
        Highest frequency searched [Hz]; default the Nyquist frequency.
    window : str
        ``"hann"`` or ``"rectangular"``.

    Returns
    -------
    frequency : float
        Frequency of the peak [Hz].
    bandwidth : float
        Half-power bandwidth of the peak [Hz].
    uncertainty : float
        ``1 / (T sqrt(12))`` [Hz] with ``T = n dt`` the window's duration: the standard
        deviation of a frequency known to within one resolution bin ``1 / T`` of the
        unpadded spectrum. The interpolated peak of a clean, lightly damped signal is
        far closer than that; the bias of a heavily damped one (of order ``zeta^2 fn``)
        and the effect of noise are not included.

    Raises
    ------
    ParameterError
        A window of fewer than 20 samples, a constant signal, a band that is empty or
        holds no peak, or a peak below one cycle in the window (a trend).
    """
    tau, x, t_start, t_stop = _window(time, signal, start, stop, 20)
    if window not in ("hann", "rectangular"):
        raise ParameterError(f"`window`: must be 'hann' or 'rectangular', got {window!r}")
    dt = float(np.median(np.diff(tau)))
    nyquist = 0.5 / dt
    lo = v.nonnegative_scalar("fmin", fmin)
    hi = nyquist if fmax is None else v.positive_scalar("fmax", fmax)
    if not lo < hi:
        raise ParameterError(f"`fmin`, `fmax`: the band [{lo:g}, {hi:g}] Hz is empty "
                             f"(the Nyquist frequency is {nyquist:g} Hz)")
    f, mag = _spectrum(x, dt, window)
    band = np.flatnonzero((f >= lo) & (f <= hi))
    b0, b1 = (int(band[0]), int(band[-1]) + 1) if band.size else (0, 0)
    inner = np.arange(max(b0, 1), min(b1, mag.size - 1))
    peaks = inner[(mag[inner] > mag[inner - 1]) & (mag[inner] >= mag[inner + 1])]
    if not peaks.size:
        raise ParameterError(f"`fmin`, `fmax`: no spectral peak inside [{lo:g}, {hi:g}] Hz")
    k = int(peaks[np.argmax(mag[peaks])])
    df = float(f[1] - f[0])
    y0, y1, y2 = np.log(mag[k - 1:k + 2])
    den = y0 - 2 * y1 + y2
    freq = float(f[k]) + (0.5 * (y0 - y2) / den * df if den < 0 else 0.0)
    duration = tau.size * dt
    if freq < 1.0 / duration:
        raise ParameterError(
            f"`signal`: the largest spectral peak in [{lo:g}, {hi:g}] Hz is at {freq:.3g} Hz, "
            f"less than one cycle in the {duration:g} s window (a trend, not an "
            "oscillation); raise `fmin` or lengthen the window")
    half = mag[k] / math.sqrt(2.0)
    sides = []
    for step, stop_at in ((-1, b0), (1, b1 - 1)):
        j = k
        while j != stop_at and mag[j] > half:
            j += step
        if mag[j] > half:
            sides.append(None)
            continue
        # linear interpolation between bins j - step (above half) and j (at or below)
        m_in, m_out = mag[j - step], mag[j]
        frac = (m_in - half) / (m_in - m_out) if m_in != m_out else 0.0
        sides.append(abs(float(f[j - step]) + step * frac * df - freq))
    if sides[0] is None and sides[1] is None:
        raise ParameterError(f"`signal`: the peak at {freq:g} Hz does not fall to half power "
                             f"within [{lo:g}, {hi:g}] Hz; no bandwidth")
    width = (2 * sides[1] if sides[0] is None else 2 * sides[0] if sides[1] is None
             else sides[0] + sides[1])
    uncertainty = 1.0 / (duration * math.sqrt(12.0))
    return freq, float(width), float(uncertainty)
