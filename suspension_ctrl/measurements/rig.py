"""Damper test rig: harmonic tests of any damper model, rig records on disk, velocity.

A hydraulic rig drives the damper with ``x(t) = X sin(2 pi f t)`` and records the force
(reference chapter 4). :func:`harmonic_test` simulates that for any damper of the
hybrid layer, with optional hysteresis (:class:`SeriesStiffness`: a spring in series,
as rubber bushes or oil compressibility give; :class:`Lag`: a first-order lag of the
force) and measurement noise. A linear damper ``c`` gives the ellipse
``(x/X)^2 + (F/(c X w))^2 = 1`` (eq. 4.2-4.3).

Records are CSV files with a header: columns ``time`` [s], ``displacement`` [mm] and
``force`` [N] by default. A header may declare units as ``displacement [m]`` or
``force (kN)``; :func:`read_rig_csv` also takes them as arguments. Input files are only
read, never written.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.measurements.table import parse_columns as _parse_columns
from suspension_ctrl.measurements.table import read_table

if TYPE_CHECKING:
    from matplotlib.axes import Axes

#: Accepted units and their factors to SI.
UNITS = {
    "time": {"s": 1.0, "ms": 1e-3},
    "displacement": {"m": 1.0, "mm": 1e-3},
    "force": {"N": 1.0, "kN": 1e3},
}
DEFAULT_UNITS = {"time": "s", "displacement": "mm", "force": "N"}


@dataclass(frozen=True)
class SeriesStiffness:
    """A spring of stiffness ``k`` [N/m] in series with the damper (hysteresis)."""

    stiffness: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "stiffness", v.positive_scalar("stiffness", self.stiffness))


@dataclass(frozen=True)
class Lag:
    """A first-order lag ``tau F' + F = f(v)`` of the damper force, ``tau`` [s]."""

    tau: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "tau", v.positive_scalar("tau", self.tau))


@dataclass(frozen=True)
class RigRecord:
    """One rig test: samples of time [s], displacement [m] and force [N].

    Attributes
    ----------
    time, displacement, force : ndarray
        SI units.
    frequency : float or None
        Drive frequency [Hz] when known (simulated tests).
    source : str
        Where the record came from (a file name or ``"simulated"``).
    """

    time: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    frequency: float | None = None
    source: str = "simulated"

    @property
    def sample_interval(self) -> float:
        """Mean sampling interval [s]."""
        return float((self.time[-1] - self.time[0]) / (self.time.size - 1))

    def velocity(self) -> np.ndarray:
        """Velocity [m/s] from the displacement (see :func:`velocity_from_displacement`)."""
        return velocity_from_displacement(self.time, self.displacement)

    def to_csv(self, path: str | Path, displacement_unit: str = "mm",
               force_unit: str = "N") -> Path:
        """Write ``time [s], displacement [unit], force [unit]`` with a header."""
        du = _unit("displacement", displacement_unit)
        fu = _unit("force", force_unit)
        path = Path(path)
        with path.open("w", newline="") as fh:
            w = csv.writer(fh, lineterminator="\n")
            w.writerow(["time [s]", f"displacement [{displacement_unit}]",
                        f"force [{force_unit}]"])
            for t, x, f in zip(self.time, self.displacement / du, self.force / fu,
                               strict=True):
                w.writerow([f"{t:.6f}", f"{x:.6f}", f"{f:.4f}"])
        return path

    def plot(self, ax: Axes | None = None, kind: str = "displacement", **kwargs: Any) -> Axes:
        """Force against displacement [mm] (``kind="displacement"``) or velocity [mm/s]."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots()
        if kind == "displacement":
            ax.plot(1e3 * self.displacement, self.force, **kwargs)
            ax.set_xlabel("displacement [mm]")
        elif kind == "velocity":
            ax.plot(1e3 * self.velocity(), self.force, **kwargs)
            ax.set_xlabel("relative velocity [mm/s]")
        else:
            raise ParameterError(f"`kind`: must be 'displacement' or 'velocity', got {kind!r}")
        ax.set_ylabel("force [N]")
        ax.grid(alpha=0.3)
        return ax


class _ForceLawCurve:
    """A :class:`~suspension_ctrl.hybrid.dampers.ForceLaw` on the rig: ``f(x, v, t)``."""

    def __init__(self, law) -> None:
        self.func = law.func

    def at(self, x: np.ndarray, vel: np.ndarray, t: np.ndarray) -> np.ndarray:
        return np.array([float(self.func(a, b, c)) for a, b, c in zip(
            np.atleast_1d(x), np.atleast_1d(vel), np.atleast_1d(t), strict=True)])


def _law(damper: Any):
    from suspension_ctrl.hybrid.dampers import ForceLaw

    if isinstance(damper, ForceLaw):
        return _ForceLawCurve(damper)
    if not hasattr(damper, "characteristic"):
        raise ParameterError(
            f"`damper`: needs a damper of suspension_ctrl.hybrid, got {damper!r}")
    return damper.characteristic()["after"]


def _inverse(law) -> tuple[np.ndarray, np.ndarray]:
    """Knots ``(force, velocity)`` of the inverse of a strictly increasing law."""
    if np.any(law.slopes <= 0):
        raise ParameterError("`hysteresis`: a series stiffness needs every damper slope > 0")
    vel = np.concatenate([[-1e3], np.asarray(law.edges, float), [1e3]])  # m/s
    return law.force(vel), vel


def harmonic_test(
    damper: Any,
    amplitude: float,
    frequency: float,
    *,
    cycles: int = 2,
    samples_per_cycle: int = 500,
    hysteresis: SeriesStiffness | Lag | None = None,
    force_noise: float = 0.0,
    displacement_noise: float = 0.0,
    seed: int | None = None,
) -> RigRecord:
    """Simulate a harmonic rig test ``x = X sin(2 pi f t)`` of ``damper``.

    Parameters
    ----------
    damper : damper description
        A damper of :mod:`suspension_ctrl.hybrid.dampers` in SI units; a ``ForceLaw``
        is called as ``f(x, v, t)`` with the rig's displacement [m], velocity [m/s]
        and time [s] (without hysteresis).
    amplitude : float
        Displacement amplitude ``X`` [m], > 0.
    frequency : float
        Drive frequency ``f`` [Hz], > 0.
    cycles : int
        Recorded cycles (after one settling cycle when there is hysteresis).
    samples_per_cycle : int
        Samples per cycle.
    hysteresis : SeriesStiffness or Lag, optional
        Compliance in series with the damper, or a lag of its force.
    force_noise, displacement_noise : float
        Standard deviations of Gaussian measurement noise [N] and [m].
    seed : int, optional
        Seed of the noise.

    Returns
    -------
    RigRecord
    """
    from scipy.integrate import solve_ivp

    law = _law(damper)
    amp = v.positive_scalar("amplitude", amplitude)
    freq = v.positive_scalar("frequency", frequency)
    for name, val in (("cycles", cycles), ("samples_per_cycle", samples_per_cycle)):
        if isinstance(val, bool) or int(val) != val or val < 1:
            raise ParameterError(f"`{name}`: must be a positive integer, got {val!r}")
    fn = v.nonnegative_scalar("force_noise", force_noise)
    xn = v.nonnegative_scalar("displacement_noise", displacement_noise)
    w = TWO_PI * freq
    n = int(cycles) * int(samples_per_cycle)
    t = np.arange(n + 1) / (freq * samples_per_cycle)
    settle = 0.0 if hysteresis is None else 1.0 / freq
    vel = amp * w * np.cos(w * (t + settle))
    if isinstance(law, _ForceLawCurve):
        if hysteresis is not None:
            raise ParameterError("`hysteresis`: not available for a ForceLaw damper (its "
                                 "force need not be invertible in the velocity)")
        force = law.at(amp * np.sin(w * t), vel, t)
    elif hysteresis is None:
        force = law.force(vel)
    else:
        if isinstance(hysteresis, SeriesStiffness):
            f_knots, v_knots = _inverse(law)
            k = hysteresis.stiffness

            def rhs(tt, f):
                u = np.interp(f[0], f_knots, v_knots)
                return [k * (amp * w * math.cos(w * tt) - u)]
        elif isinstance(hysteresis, Lag):
            tau = hysteresis.tau

            def rhs(tt, f):
                return [(law.force(amp * w * math.cos(w * tt)) - f[0]) / tau]
        else:
            raise ParameterError(
                f"`hysteresis`: must be SeriesStiffness, Lag or None, got {hysteresis!r}")
        sol = solve_ivp(rhs, (0.0, settle + t[-1]), [float(law.force(amp * w))],
                        method="LSODA", t_eval=t + settle, rtol=1e-9, atol=1e-6,
                        max_step=1.0 / (freq * samples_per_cycle))
        force = sol.y[0]
    x = amp * np.sin(w * (t + settle))
    rng = np.random.default_rng(seed)
    if fn:
        force = force + rng.normal(0.0, fn, force.size)
    if xn:
        x = x + rng.normal(0.0, xn, x.size)
    return RigRecord(t, x, np.asarray(force, float), freq)


def velocity_from_displacement(time: np.ndarray, displacement: np.ndarray) -> np.ndarray:
    """Velocity [m/s] by a Savitzky-Golay derivative (cubic, zero phase).

    The window spans about 1/25 of the record's dominant period (found from the
    spectrum), at least 7 samples.

    Parameters
    ----------
    time : array_like
        Sample times [s], evenly spaced.
    displacement : array_like
        Displacement [m] at ``time``.

    Returns
    -------
    ndarray
        Velocity [m/s] at ``time``.
    """
    from scipy.signal import savgol_filter

    t = v.as_float_array("time", time)
    x = v.as_float_array("displacement", displacement)
    dt = float((t[-1] - t[0]) / (t.size - 1))
    spec = np.abs(np.fft.rfft(x - x.mean()))
    k = int(np.argmax(spec[1:])) + 1
    period_samples = t.size / k
    win = int(period_samples / 25) // 2 * 2 + 1
    win = max(win, 7)
    if win >= t.size:
        raise ParameterError(f"`displacement`: {t.size} samples are too few for a velocity")
    return savgol_filter(x, win, 3, deriv=1, delta=dt)


def _unit(kind: str, unit: str) -> float:
    table = UNITS[kind]
    if unit not in table:
        raise ParameterError(
            f"`{kind}_unit`: must be one of {', '.join(table)}, got {unit!r}")
    return table[unit]


def parse_columns(text: str) -> dict[str, str]:
    """Parse ``text`` such as ``time=t,displacement=x,force=F`` into ``{"time": "t", ...}``.

    Parameters
    ----------
    text : str
        Comma-separated ``name=column`` pairs, names ``time``, ``displacement``, ``force``.
    """
    return _parse_columns(text, tuple(UNITS))


def read_rig_csv(
    path: str | Path,
    *,
    columns: Mapping[str, str] | None = None,
    displacement_unit: str | None = None,
    force_unit: str | None = None,
) -> RigRecord:
    """Read a rig record from a CSV file with a header row.

    Parameters
    ----------
    path : str or Path
        The file (read only).
    columns : mapping, optional
        File column names for ``time``, ``displacement`` and ``force`` (default those
        names).
    displacement_unit, force_unit : str, optional
        ``mm`` or ``m``; ``N`` or ``kN``. Default: the unit in the header
        (``displacement [mm]``), else mm and N. Time is in s (or ``[ms]`` in the header).

    Returns
    -------
    RigRecord
        In SI units.

    Raises
    ------
    ParameterError
        One clear message for a missing file or column, a unit that is not accepted
        or disagrees with the header, a value that is not a number or is missing (a
        NaN gap), time that does not increase, or too few rows.
    """
    names = {k: k for k in UNITS}
    if columns:
        for key in columns:
            if key not in UNITS:
                raise ParameterError(f"`columns`: unknown name {key!r}; use time, "
                                     "displacement, force")
        names.update(columns)
    table = read_table(path)
    given = {"displacement": displacement_unit, "force": force_unit, "time": None}
    cols = {}
    units = {}
    for key, col in names.items():
        i = table.find(col)
        if i is None:
            raise table.missing(col, key)
        head_unit = table.unit(i)
        unit = given[key] or head_unit or DEFAULT_UNITS[key]
        if given[key] and head_unit and given[key] != head_unit:
            raise ParameterError(
                f"{table.name}: column {col!r} is in {head_unit!r} by its header, but "
                f"{key}_unit={given[key]!r} was given")
        if unit not in UNITS[key]:
            raise ParameterError(f"{table.name}: unit {unit!r} of column {col!r} is not "
                                 f"accepted; use {' or '.join(UNITS[key])}")
        cols[key], units[key] = (i, col), unit
    data = table.numbers(cols)
    table.require_rows(20, "a rig record")
    t = data["time"] * UNITS["time"][units["time"]]
    table.require_increasing(t)
    x = data["displacement"] * UNITS["displacement"][units["displacement"]]
    f = data["force"] * UNITS["force"][units["force"]]
    return RigRecord(t, x, f, None, table.name)


def fit_records(records: Sequence[RigRecord], regions_per_side: int | str = "auto",
                trim: float = 0.02, max_regions_per_side: int = 4):
    """Fit one piece-wise linear damper to several rig records together.

    Parameters
    ----------
    records : sequence of RigRecord
        One record per test (frequency or amplitude).
    regions_per_side : int or "auto"
        Linear regions on each side of zero velocity; ``"auto"`` chooses by BIC
        (:func:`suspension_ctrl.measurements.damper_fit.fit_piecewise_linear`).
    trim : float
        Fraction of each record dropped at both ends, where the velocity filter is
        one-sided.
    max_regions_per_side : int
        Largest count tried by ``"auto"``.

    Returns
    -------
    suspension_ctrl.measurements.damper_fit.DamperFit
    """
    from suspension_ctrl.measurements.damper_fit import fit_piecewise_linear

    if not records:
        raise ParameterError("`records`: need at least one rig record")
    vel, force = [], []
    for rec in records:
        vv = rec.velocity()
        cut = int(trim * vv.size)
        sl = slice(cut, vv.size - cut)
        vel.append(vv[sl])
        force.append(rec.force[sl])
    return fit_piecewise_linear(np.concatenate(vel), np.concatenate(force),
                                regions_per_side=regions_per_side,
                                max_regions_per_side=max_regions_per_side)
