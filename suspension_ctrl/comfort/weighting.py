"""Frequency weightings of ISO 2631-1:1997 (Wk, Wd, Wf, Wc, We, Wj) and BS 6841 (Wb).

Each weighting is the product of the standard's stages (ISO 2631-1:1997 Annex A,
ISO 8041-1 clause 5), with ``s = j 2 pi f`` and ``w_i = 2 pi f_i``:

* band-limiting high-pass ``Hh = 1 / (1 + sqrt(2) w1/s + (w1/s)^2)`` and low-pass
  ``Hl = 1 / (1 + sqrt(2) s/w2 + (s/w2)^2)`` (second order, ``Q1 = Q2 = 1/sqrt(2)``);
* acceleration-velocity transition
  ``Ht = (1 + s/w3) / (1 + s/(Q4 w4) + (s/w4)^2)``;
* upward step
  ``Hs = (1 + s/(Q5 w5) + (s/w5)^2) / (1 + s/(Q6 w6) + (s/w6)^2) * (w5/w6)^2``;
* the gain ``K`` (1.024 for Wb, 1 for the others).

``W = K Hh Hl Ht Hs``. The factor ``(w5/w6)^2`` normalises the step so that it rises from
``(f5/f6)^2`` at low frequency to 1 at high frequency; without it (a common
transcription) the step tends to ``(f6/f5)^2``, twice too large for Wk. With it
``|Wk|`` at 1, 8 and 16 Hz is 0.4825, 1.0364, 0.7687, ``|Wd(10 Hz)|`` is 0.2017 and
``|Wb(1 Hz)|`` 0.3853, the values of the ISO 8041-1 tables.

A stage whose frequencies are infinite in the standard's table (written ``None`` in
:data:`WEIGHTINGS`) is 1: ``f3 = inf`` drops the transition's zero (Wf), ``f3 = f4 = inf``
the whole transition (Wj), ``f5 = f6 = inf`` the step (Wd, Wc, We).

Parameters (ISO 2631-1:1997 Table A.2; ISO 8041-1 Table 3; Wb: BS 6841:1987 and
ISO 2631-4:2001, ``K = 1.024``):

======  =====  ====  ====  =====  ====  ======  ====  ====  ====  =====
name    f1     f2    f3    f4     Q4    f5      Q5    f6    Q6    K
======  =====  ====  ====  =====  ====  ======  ====  ====  ====  =====
Wk      0.4    100   12.5  12.5   0.63  2.37    0.91  3.35  0.91  1
Wd      0.4    100   2.0   2.0    0.63  --      --    --    --    1
Wf      0.08   0.63  --    0.25   0.86  0.0625  0.80  0.10  0.80  1
Wc      0.4    100   8.0   8.0    0.63  --      --    --    --    1
We      0.4    100   1.0   1.0    0.63  --      --    --    --    1
Wj      0.4    100   --    --     --    3.75    0.91  5.32  0.91  1
Wb      0.4    100   16    16     0.55  2.5     0.90  4.0   0.95  1.024
======  =====  ====  ====  =====  ====  ======  ====  ====  ====  =====

Frequencies in Hz. Wk: vertical (z) on seats, standing, recumbent; Wd: horizontal (x, y);
Wf: motion sickness (vertical, 0.1-0.5 Hz); Wc: seat-back (x); We: rotational (input in
rad/s^2); Wj: vertical under the head, recumbent; Wb: BS 6841 vertical (seat).

The weighting applied to a sampled record is :func:`apply_weighting` (frequency domain,
no bilinear warping). NumPy only at import; python-control is imported by
:func:`weighting_tf`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.errors import ParameterError

if TYPE_CHECKING:
    import control

#: Quality factor of the band-limiting filters, exactly ``1/sqrt(2)``.
Q_BAND = 1.0 / math.sqrt(2.0)
#: Fewest periods of the lowest band limit ``f1`` a weighted record must span.
MIN_PERIODS = 2.0


@dataclass(frozen=True)
class Weighting:
    """The stage parameters of one frequency weighting.

    Attributes
    ----------
    name : str
        ``"Wk"``, ``"Wd"``, ...
    f1, f2 : float
        Band-limiting high-pass and low-pass corner frequencies [Hz].
    f3, f4 : float or None
        Acceleration-velocity transition [Hz]; ``None`` for the standard's infinity.
    q4 : float or None
        Quality factor of the transition's pole pair.
    f5, f6 : float or None
        Upward step [Hz]; ``None`` (both) for no step.
    q5, q6 : float or None
        Quality factors of the step's zero and pole pairs.
    gain : float
        The gain ``K``.
    description : str
        What the weighting is for.
    """

    name: str
    f1: float
    f2: float
    f3: float | None
    f4: float | None
    q4: float | None
    f5: float | None
    q5: float | None
    f6: float | None
    q6: float | None
    gain: float
    description: str

    def stages(self) -> list[tuple[np.ndarray, np.ndarray]]:
        """Numerator and denominator coefficients of each stage in ``s`` [rad/s].

        Highest power first (``numpy.polyval`` order): the high-pass, the low-pass, the
        transition (if any), the step (if any); the gain is in the first numerator.
        """
        w1, w2 = TWO_PI * self.f1, TWO_PI * self.f2
        out = [(np.array([self.gain, 0.0, 0.0]), np.array([1.0, w1 / Q_BAND, w1 * w1])),
               (np.array([1.0]), np.array([1.0 / (w2 * w2), 1.0 / (Q_BAND * w2), 1.0]))]
        if self.f4 is not None:
            w4 = TWO_PI * self.f4
            num = (np.array([1.0]) if self.f3 is None
                   else np.array([1.0 / (TWO_PI * self.f3), 1.0]))
            out.append((num, np.array([1.0 / (w4 * w4), 1.0 / (self.q4 * w4), 1.0])))
        if self.f5 is not None:
            w5, w6 = TWO_PI * self.f5, TWO_PI * self.f6
            norm = (w5 / w6) ** 2
            out.append((norm * np.array([1.0 / (w5 * w5), 1.0 / (self.q5 * w5), 1.0]),
                        np.array([1.0 / (w6 * w6), 1.0 / (self.q6 * w6), 1.0])))
        return out


def _w(name, f1, f2, f3, f4, q4, f5, q5, f6, q6, gain, description) -> Weighting:
    return Weighting(name, f1, f2, f3, f4, q4, f5, q5, f6, q6, gain, description)


#: The weightings by name (ISO 2631-1:1997 Table A.2, ISO 8041-1 Table 3; Wb BS 6841).
WEIGHTINGS: dict[str, Weighting] = {w.name: w for w in (
    _w("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0,
       "vertical (z): seated, standing, recumbent"),
    _w("Wd", 0.4, 100.0, 2.0, 2.0, 0.63, None, None, None, None, 1.0,
       "horizontal (x, y): seated, standing, recumbent"),
    _w("Wf", 0.08, 0.63, None, 0.25, 0.86, 0.0625, 0.80, 0.10, 0.80, 1.0,
       "motion sickness (vertical)"),
    _w("Wc", 0.4, 100.0, 8.0, 8.0, 0.63, None, None, None, None, 1.0,
       "seat-back (x)"),
    _w("We", 0.4, 100.0, 1.0, 1.0, 0.63, None, None, None, None, 1.0,
       "rotational (input in rad/s^2)"),
    _w("Wj", 0.4, 100.0, None, None, None, 3.75, 0.91, 5.32, 0.91, 1.0,
       "vertical under the head, recumbent"),
    _w("Wb", 0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.90, 4.0, 0.95, 1.024,
       "BS 6841 vertical (z), seated"),
)}


def get_weighting(name: str) -> Weighting:
    """The :class:`Weighting` called ``name``.

    Parameters
    ----------
    name : str
        One of ``Wk, Wd, Wf, Wc, We, Wj, Wb`` (letter case ignored).

    Raises
    ------
    ParameterError
        For an unknown name, listing the known ones.
    """
    if isinstance(name, str):
        for key, w in WEIGHTINGS.items():
            if key.lower() == name.strip().lower():
                return w
    raise ParameterError(f"`weighting`: unknown weighting {name!r}; use "
                         f"{', '.join(WEIGHTINGS)}")


def weighting_response(name: str, frequency_hz: object) -> np.ndarray:
    """Complex frequency response of the analogue weighting ``name``.

    Parameters
    ----------
    name : str
        The weighting (see :data:`WEIGHTINGS`).
    frequency_hz : array_like
        Frequencies [Hz], >= 0 and finite.

    Returns
    -------
    numpy.ndarray
        ``W(j 2 pi f)`` (complex, dimensionless; the output's unit is the input's), the
        shape of ``frequency_hz``; 0 at 0 Hz (the band-limiting high-pass).
    """
    w = get_weighting(name)
    f = np.asarray(frequency_hz, dtype=float)
    if not np.all(np.isfinite(f)) or np.any(f < 0):
        bad = f[~(np.isfinite(f) & (f >= 0))].ravel()[0]
        raise ParameterError(f"`frequency_hz`: must be finite and >= 0 Hz, got {bad:g}")
    s = 1j * TWO_PI * f
    out = np.ones(f.shape, dtype=complex)
    for num, den in w.stages():
        out *= np.polyval(num, s) / np.polyval(den, s)
    return out


def weighting_tf(name: str) -> control.TransferFunction:
    """The weighting ``name`` as a python-control transfer function in ``s`` [rad/s].

    Parameters
    ----------
    name : str
        The weighting (see :data:`WEIGHTINGS`).

    Returns
    -------
    control.TransferFunction
        The product of the stages, continuous time, input and output in the same unit;
        its frequency response at ``w = 2 pi f`` is :func:`weighting_response` at ``f``.
    """
    import control

    num, den = np.array([1.0]), np.array([1.0])
    for n, d in get_weighting(name).stages():
        num, den = np.polymul(num, n), np.polymul(den, d)
    scale = den[0]
    return control.tf(num / scale, den / scale)


def min_duration(name: str) -> float:
    """Shortest record [s] :func:`apply_weighting` accepts: ``MIN_PERIODS / f1``.

    Parameters
    ----------
    name : str
        The weighting.
    """
    return MIN_PERIODS / get_weighting(name).f1


def apply_weighting(signal: object, dt: float, name: str) -> np.ndarray:
    """Weight a sampled record by the analogue weighting, in the frequency domain.

    The record's discrete Fourier transform (``numpy.fft.rfft``, no padding) is
    multiplied by :func:`weighting_response` at the transform's frequencies ``k/(N dt)``
    and transformed back. There is no bilinear warping: at every frequency of the grid
    the gain and phase are the analogue filter's exactly, up to the Nyquist frequency
    (the record is taken as band-limited there).

    Edge effects: the transform treats the record as one period of a periodic signal.
    A sine on the grid (a whole number of cycles in ``N dt``) is weighted exactly, with
    no start-up transient. The mean needs no removal (``W(0) = 0``). A jump between the
    last and the first sample (a drift, a record cut mid-motion) acts like a step each
    period: its response, mostly below ``f1``, spreads over about ``1 / f1`` from each
    end. A record that starts and ends at rest (a passage over a bump, padded by the
    recorder with quiet samples) is weighted as the analogue filter would, started at
    rest, once its response has died out before the end. Padding with zeros is not
    done: it would give a start transient to every stationary record and move its
    sines off the grid.

    Parameters
    ----------
    signal : array_like
        The record, 1-D, uniformly sampled, any unit (the output's), finite.
    dt : float
        Sampling interval [s], > 0.
    name : str
        The weighting (see :data:`WEIGHTINGS`).

    Returns
    -------
    numpy.ndarray
        The weighted record, the same length and unit.

    Raises
    ------
    ParameterError
        For NaN or infinite samples (naming the first), a ``dt`` that is not > 0, or a
        record shorter than :func:`min_duration` (``MIN_PERIODS`` periods of ``f1``: the
        frequency grid must reach below the band-limiting high-pass for the weighting's
        low-frequency roll-off to act).
    """
    x = as_record(signal, dt)
    w = get_weighting(name)
    n = x.size
    need = min_duration(name)
    if n * dt < need:
        raise ParameterError(
            f"`signal`: the record lasts {n * dt:.6g} s ({n} samples at {dt:g} s); weighting "
            f"{w.name} needs at least {need:.6g} s ({MIN_PERIODS:g} periods of its lowest band "
            f"limit f1 = {w.f1:g} Hz), i.e. {math.ceil(need / dt - 1e-9)} samples")
    freq = np.fft.rfftfreq(n, dt)
    return np.fft.irfft(np.fft.rfft(x) * weighting_response(w.name, freq), n)


def as_record(signal: object, dt: float) -> np.ndarray:
    """``signal`` as a finite 1-D float array of at least 2 samples, ``dt`` checked.

    Parameters
    ----------
    signal : array_like
        The record (any unit).
    dt : float
        Sampling interval [s], > 0.

    Raises
    ------
    ParameterError
        Naming the first NaN or infinite sample, or the bad ``dt`` or shape.
    """
    if not (isinstance(dt, (int, float, np.floating)) and math.isfinite(dt) and dt > 0):
        raise ParameterError(f"`dt`: must be a finite time step > 0 s, got {dt!r}")
    x = np.asarray(signal, dtype=float)
    if x.ndim != 1 or x.size < 2:
        raise ParameterError(f"`signal`: must be a 1-D record of at least 2 samples, got "
                             f"shape {x.shape}")
    bad = np.flatnonzero(~np.isfinite(x))
    if bad.size:
        i = int(bad[0])
        raise ParameterError(f"`signal`: sample {i} is {x[i]} (NaN or infinite; "
                             f"{bad.size} such samples); fill or cut the gap")
    return x
