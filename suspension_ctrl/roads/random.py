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

:func:`road_realisation` samples a seeded road of that PSD (ISO 8608's sum of cosines of
random phases); :func:`estimate_roughness` fits the PSD of a measured profile over
third-octave bands and gives its class (:class:`RoughnessEstimate`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.roads.profiles import SampledProfile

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


# -- realisations -----------------------------------------------------------------------

def _generator(seed: object) -> np.random.Generator:
    """``numpy.random.default_rng(seed)`` for ``seed`` None, an int >= 0 or a Generator."""
    if seed is None or isinstance(seed, np.random.Generator):
        return np.random.default_rng(seed)
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise ParameterError(
            f"`seed`: must be None, an integer >= 0 or a numpy Generator, got {seed!r}")
    return np.random.default_rng(int(seed))


def _band(band: object, nyquist: float) -> tuple[float, float]:
    """``(n_min, n_max)`` [cycle/m] checked: ``0 < n_min < n_max``, ``n_min < nyquist``."""
    try:
        lo, hi = band
    except (TypeError, ValueError):
        raise ParameterError(f"`band`: must be a pair (n_min, n_max) in cycle/m, got {band!r}"
                             ) from None
    lo, hi = v.positive_scalar("band", lo), v.positive_scalar("band", hi)
    if not lo < hi:
        raise ParameterError(f"`band`: n_min must be below n_max, got ({lo:g}, {hi:g}) cycle/m")
    if not lo < nyquist:
        raise ParameterError(
            f"`band`: ({lo:g}, {hi:g}) cycle/m lies above the Nyquist frequency {nyquist:g} "
            "cycle/m of the sample spacing")
    return lo, hi


def road_realisation(roughness: float, length: float, *, waviness: float = 2.0,
                     spacing: float = 0.05,
                     seed: int | np.random.Generator | None = None,
                     band: tuple[float, float] | None = None,
                     amplitudes: str = "fixed") -> SampledProfile:
    """A random road of displacement PSD ``Gd(n) = Gd(n0) (n / n0)^-w``, sampled.

    The method of ISO 8608's annex on generating profiles: a sum of cosines of
    deterministic amplitudes and random phases over the spatial frequencies ``n_k = k /
    L`` of the road's length ``L``::

        y(x) = sum_k sqrt(2 Gd(n_k) dn) cos(2 pi n_k x + phi_k),     dn = 1 / L,

    so that the variance of the heights is ``sum_k Gd(n_k) dn``, the integral of the
    one-sided PSD over the band, for every realisation (and the periodogram of the
    samples at ``n_k`` is ``Gd(n_k)`` exactly). The sum is evaluated by an inverse real
    FFT. The realisation is periodic over ``L``: its ``N + 1`` samples at ``x = 0, dx,
    ..., L`` end where they start, shifted to start (and so end) at height 0, as the
    exact engines' hybrid layer needs. Between the samples the profile is linear, which
    attenuates wavelengths of a few spacings: take ``spacing`` well below the shortest
    wavelength of interest.

    Parameters
    ----------
    roughness : float
        ``Gd(n0)`` [m^3] at ``n0 = 0.1`` cycle/m, > 0 (a class's mean is
        :func:`class_roughness`).
    length : float
        Length of the road [m], rounded to a whole number ``N >= 2`` of spacings.
    waviness : float, optional
        ``w`` [-], > 0 (2 for the ISO classes).
    spacing : float, optional
        Sample spacing ``dx`` [m], > 0 (default 0.05 m).
    seed : None, int or numpy.random.Generator, optional
        Seed of :func:`numpy.random.default_rng` for the phases (None: fresh entropy).
        The phases are drawn for every ``k`` whatever the band, so that one seed and
        length give the same component at a frequency for any band.
    band : (float, float), optional
        ``(n_min, n_max)`` [cycle/m]: only the ``n_k`` inside (edges included), with
        ``0 < n_min < n_max`` and ``n_min`` below the Nyquist frequency ``1 / (2 dx)``.
        Default: every ``n_k`` from ``1 / L`` up to the Nyquist frequency.
    amplitudes : {"fixed", "gaussian"}, optional
        ``"fixed"`` (default): the annex's deterministic amplitudes above. ``"gaussian"``:
        each amplitude times an independent Rayleigh factor of mean square 1 (with the
        uniform phase, a complex Gaussian coefficient), so the road is a stationary
        Gaussian process of PSD ``Gd(n_k)`` in expectation: the variance of a response
        then differs from one realisation to the next as it does on real roads, which
        is what a confidence interval from independent realisations needs.

    Returns
    -------
    SampledProfile
        ``N + 1`` samples at ``x = k dx`` [m], heights [m], first and last 0.

    Raises
    ------
    ParameterError
        Naming the parameter and value: a non-positive roughness, length, waviness or
        spacing, a length under two spacings, a bad seed, or a band outside ``(0,
        1 / (2 dx)]`` or holding no ``n_k``.

    Notes
    -----
    The components run over ``k = 1 .. ceil(N / 2) - 1``, strictly below the Nyquist
    frequency: at ``n = 1 / (2 dx)`` the samples ``a cos(pi j + phi) = a cos(phi)
    (-1)^j`` keep only the part ``cos(phi)`` of a component's amplitude, so its power
    would be random rather than ``Gd dn``.
    """
    gd = v.positive_scalar("roughness", roughness)
    length = v.positive_scalar("length", length)
    w = v.positive_scalar("waviness", waviness)
    dx = v.positive_scalar("spacing", spacing)
    count = round(length / dx)
    if count < 2:
        raise ParameterError(
            f"`length`: must be at least two spacings ({2 * dx:g} m), got {length:g} m")
    span = count * dx
    nyquist = 0.5 / dx
    rng = _generator(seed)
    k = np.arange(1, (count + 1) // 2)  # 1 .. ceil(N/2) - 1
    phase = rng.uniform(0.0, 2.0 * math.pi, size=k.size)
    if amplitudes not in ("fixed", "gaussian"):
        raise ParameterError(f"`amplitudes`: must be 'fixed' or 'gaussian', got {amplitudes!r}")
    factor = (rng.rayleigh(math.sqrt(0.5), size=k.size) if amplitudes == "gaussian"
              else np.ones(k.size))
    n = k / span
    keep = np.ones(k.size, bool)
    if band is not None:
        lo, hi = _band(band, nyquist)
        tol = 1e-9 * nyquist
        if hi > nyquist + tol:
            raise ParameterError(
                f"`band`: n_max {hi:g} cycle/m is above the Nyquist frequency {nyquist:g} "
                f"cycle/m of the spacing {dx:g} m")
        keep = (n >= lo - tol) & (n <= hi + tol)
        if not keep.any():
            raise ParameterError(
                f"`band`: ({lo:g}, {hi:g}) cycle/m holds none of the frequencies k / L "
                f"(steps of {1 / span:g} cycle/m on a {span:g} m road); widen the band or "
                "lengthen the road")
    amplitude = np.sqrt(2.0 * gd * (n[keep] / N0) ** (-w) / span) * factor[keep]
    spectrum = np.zeros(count // 2 + 1, complex)
    # irfft(X)[j] = (1/N) (X_0 + 2 sum_k Re(X_k exp(2 pi i k j / N)) + ...): X_k = N a / 2
    spectrum[k[keep]] = 0.5 * count * amplitude * np.exp(1j * phase[keep])
    y = np.fft.irfft(spectrum, n=count)
    heights = np.append(y, y[0]) - y[0]
    return SampledProfile(dx * np.arange(count + 1), heights)


# -- the class of a measured profile ----------------------------------------------------

#: A Welch segment spans at least this many wavelengths of the lowest band's lower edge
#: (the Hann window and the detrending bias the first few bins upward or downward).
WAVES_PER_SEGMENT = 4
#: Welch averages the default segment length aims for.
MIN_AVERAGES = 8
#: Half of a third octave, in octaves.
_HALF_THIRD = 1.0 / 6.0


@dataclass(frozen=True, eq=False)
class RoughnessEstimate:
    """Roughness of a measured profile by the ISO 8608 fit (:func:`estimate_roughness`).

    Attributes
    ----------
    roughness : float
        ``Gd(n0)`` [m^3] of the fit with the waviness fixed at 2: the ISO
        classification.
    road_class : str
        Its class letter, :func:`road_class` of :attr:`roughness`.
    waviness : float
        ``w`` [-] of the free fit.
    roughness_free : float
        ``Gd(n0)`` [m^3] of the free fit.
    band : tuple of float
        ``(n_min, n_max)`` [cycle/m]: the outer edges of the third-octave bands fitted.
    n : ndarray
        Frequency of each band [cycle/m] (see :func:`estimate_roughness`).
    psd : ndarray
        The band-averaged one-sided displacement PSD [m^3] the fits used.
    spacing : float
        Sample spacing of the analysis [m] (the median spacing of the input).
    nperseg : int
        Samples per Welch segment.
    """

    roughness: float
    road_class: str
    waviness: float
    roughness_free: float
    band: tuple[float, float]
    n: np.ndarray
    psd: np.ndarray
    spacing: float
    nperseg: int

    def to_dict(self) -> dict[str, Any]:
        """The estimate as plain floats, strings and lists (for JSON)."""
        return {"roughness": float(self.roughness), "road_class": self.road_class,
                "waviness": float(self.waviness), "roughness_free": float(self.roughness_free),
                "band": [float(b) for b in self.band], "n": self.n.tolist(),
                "psd": self.psd.tolist(), "spacing": float(self.spacing),
                "nperseg": int(self.nperseg)}


def _even_samples(profile_or_distance: object, height: object) -> tuple[float, np.ndarray]:
    """Spacing [m] and heights [m] on an even grid (uneven samples resampled linearly
    onto their median spacing)."""
    if isinstance(profile_or_distance, SampledProfile):
        if height is not None:
            raise ParameterError(
                "`height`: give a SampledProfile or distance and height arrays, not both")
        profile = profile_or_distance
    else:
        if height is None:
            raise ParameterError(
                "`height`: needed with a distance array (or pass a SampledProfile)")
        profile = SampledProfile(profile_or_distance, height)
    s, y = profile.distance, profile.height_samples
    steps = np.diff(s)
    dx = float(np.median(steps))
    if np.max(np.abs(steps - dx)) > 1e-6 * dx:
        grid = dx * np.arange(math.floor(s[-1] / dx * (1 + 1e-12)) + 1)
        y = np.interp(grid, s, y)
    return dx, y


def _segments(count: int, nperseg: int) -> int:
    """Welch segments of ``nperseg`` samples, half overlapping, in ``count`` samples."""
    return (count - nperseg) // (nperseg - nperseg // 2) + 1


def _default_nperseg(count: int, need: int) -> int:
    """The largest power of two ``>= need`` giving :data:`MIN_AVERAGES` averages; else
    the smallest power of two ``>= need`` that fits; else ``need``."""
    powers = [2**e for e in range(1, int(math.log2(count)) + 1) if need <= 2**e <= count]
    averaged = [p for p in powers if _segments(count, p) >= MIN_AVERAGES]
    if averaged:
        return averaged[-1]
    return powers[0] if powers else need


def estimate_roughness(profile_or_distance: SampledProfile | np.ndarray,
                       height: np.ndarray | None = None, *,
                       band: tuple[float, float] = (0.011, 2.83),
                       nperseg: int | None = None) -> RoughnessEstimate:
    """ISO 8608 roughness and class of a measured road profile.

    The one-sided displacement PSD is estimated by Welch's method (Hann window, half
    overlapping segments, each detrended linearly) and averaged over the third-octave
    bands of ``n`` inside ``band`` (centres ``2^(j/3)`` cycle/m, edges a sixth of an
    octave either side: the default band is ISO 8608's 0.011 to 2.83 cycle/m, 24 bands).
    Each band's mean is placed at ``n_b = (mean n_i^-2)^(-1/2)`` over its Welch
    frequencies ``n_i``, where a ``w = 2`` spectrum takes its mean, so that a class
    road is fitted without bias however few frequencies a band holds. Then ``log Gd =
    log Gd(n0) - w log(n / n0)`` is fitted by least squares over the bands, once with
    ``w = 2`` (the classification) and once with ``w`` free.

    Parameters
    ----------
    profile_or_distance : SampledProfile or array_like
        The profile, or the distances [m] of its samples (strictly increasing).
        Unevenly spaced samples are resampled linearly onto their median spacing.
    height : array_like, optional
        Heights [m] at the distances (only with a distance array).
    band : (float, float), optional
        ``(n_min, n_max)`` [cycle/m] to fit, ``0 < n_min < n_max``; ``n_max`` is
        clipped to the Nyquist frequency ``1 / (2 dx)`` of the spacing ``dx``. Only
        whole third-octave bands inside are used, at least two.
    nperseg : int, optional
        Samples per Welch segment. Default: the largest power of two that leaves at
        least eight averages, but never fewer samples than make a segment span four
        wavelengths of the lowest band's lower edge (the first Welch frequencies are
        biased by the window and the detrending).

    Returns
    -------
    RoughnessEstimate
        ``roughness`` [m^3] and ``road_class`` (``w = 2``), ``waviness`` [-] and
        ``roughness_free`` [m^3] (free fit), and the band PSD the fits used.

    Raises
    ------
    ParameterError
        For bad samples, a band outside the spacing's Nyquist frequency or holding
        fewer than two whole third-octave bands, a profile (or ``nperseg``) too short
        for the band's lowest frequency (the message gives the length needed [m]), a
        profile with no roughness in the band, or a roughness above class H (heights
        not in metres?).
    """
    from scipy import signal

    dx, y = _even_samples(profile_or_distance, height)
    count = y.size
    nyquist = 0.5 / dx
    lo, hi = _band(band, nyquist)
    hi = min(hi, nyquist)
    tol = 1e-6
    j = np.arange(math.ceil(3.0 * math.log2(lo) + 0.5 - tol),
                  math.floor(3.0 * math.log2(hi) - 0.5 + tol) + 1)
    if j.size < 2:
        raise ParameterError(
            f"`band`: ({lo:g}, {hi:g}) cycle/m (clipped to the Nyquist frequency {nyquist:g} "
            "cycle/m) holds fewer than two whole third-octave bands; widen it")
    lower = 2.0 ** (j / 3.0 - _HALF_THIRD)
    upper = 2.0 ** (j / 3.0 + _HALF_THIRD)
    need = math.ceil(WAVES_PER_SEGMENT / (lower[0] * dx) * (1 - 1e-12))
    if count < need:
        raise ParameterError(
            f"`profile_or_distance`: the profile ({(count - 1) * dx:g} m) is too short for "
            f"the band from {lower[0]:.4g} cycle/m: it must be at least "
            f"{need * dx:g} m long ({WAVES_PER_SEGMENT} wavelengths), or raise n_min "
            "(`band`)")
    if nperseg is None:
        seg = _default_nperseg(count, need)
    else:
        seg = v.integer("nperseg", nperseg, 2)
        if seg > count:
            raise ParameterError(
                f"`nperseg`: must be at most the profile's {count} samples, got {seg}")
        if seg < need:
            raise ParameterError(
                f"`nperseg`: {seg} samples span {seg * dx:g} m, too short for the band "
                f"from {lower[0]:.4g} cycle/m: at least {need} samples ({need * dx:g} m)")
    f, g = signal.welch(y, fs=1.0 / dx, window="hann", nperseg=seg, detrend="linear",
                        return_onesided=True, scaling="density")
    n_band, psd_band = [], []
    for a, b in zip(lower, upper, strict=True):
        inside = (f >= a) & (f < b)
        if inside.any():
            n_band.append(np.mean(f[inside] ** -2.0) ** -0.5)
            psd_band.append(np.mean(g[inside]))
    n_b, psd_b = np.array(n_band), np.array(psd_band)
    if n_b.size < 2 or not np.all(psd_b > 0):
        raise ParameterError(
            "`height`: the profile has no roughness in the band to fit (flat or linear)")
    x, logp = np.log(n_b / N0), np.log(psd_b)
    gd = float(np.exp(np.mean(logp + 2.0 * x)))
    slope, intercept = np.polyfit(x, logp, 1)
    try:
        letter = road_class(gd)
    except ParameterError:
        raise ParameterError(
            f"`height`: the estimated Gd(n0) = {gd:g} m^3 is above class H; are the "
            "heights in metres?") from None
    used = (float(lower[0]), float(upper[-1]))
    return RoughnessEstimate(roughness=gd, road_class=letter, waviness=float(-slope),
                             roughness_free=float(np.exp(intercept)), band=used, n=n_b,
                             psd=psd_b, spacing=dx, nperseg=int(seg))
