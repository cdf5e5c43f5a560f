"""Measured ride over a bump: per-run analysis and the model that fits a set of runs.

The pipeline of reference section 3.5, without the hand work:

1. :func:`analyse_run` takes a :class:`~suspension_ctrl.measurements.ride.RideRecord`: the speed
   (from the pulse channel and its calibration, or given), a zero-phase low-pass, the
   baseline before the bump removed, the bump's arrival detected on each axle, the peak
   body and axle accelerations during and after the passage, the body mode from the
   free response (a damped-sinusoid fit, and the peak spacing beside it) and the wheel
   hop from the axle's spectrum.
2. :func:`fit_ride` fits the model (quarter car, or SDOF) to a set of runs at several
   speeds, per axle, in three passes: the damping ratio alone on the peak
   accelerations, the frequencies held at the modal estimates; then every parameter on
   the peaks; then every parameter on the time histories, each run with its own time
   offset. The model's peaks are exact (:mod:`suspension_ctrl.engine.response`); its histories are
   exact at the record's sample times and low-passed like the record.

Quarter-car parameters are those of :meth:`QuarterCar.from_frequencies`: the bounce
estimate ``fn1`` (eq. 3.19) as ``body_frequency_hz``, ``zeta = cs / (2 sqrt(ms ks))``
(eq. 3.20) as ``damping_ratio``, the wheel-hop estimate ``sqrt((ks + kt) / mu)``
(eq. 3.21) as ``wheel_hop_frequency_hz``, and ``mass_ratio = mu / ms``. The exact
modes of the fitted car (:meth:`QuarterCar.modes`) are what the modal estimates
measure; they differ from these parameters by the coupling of the two masses.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.engine.response import road_response
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.measurements import ride
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import SampledProfile, TrapezoidBump, VersedSineBump

Profile = VersedSineBump | TrapezoidBump | SampledProfile
MODELS = ("quarter-car", "sdof")
#: Time [s] before the detected arrival included in a history fit.
LEAD = 0.1
#: Body periods after the passage included in a history fit.
FREE_PERIODS = 2.5
#: The wheel hop is looked for above this frequency [Hz] (body modes lie below).
WHEEL_HOP_MIN_HZ = 4.0
#: Relative tolerance (of the bump's height) of an effective road a fit drives its model
#: with (:func:`suspension_ctrl.roads.envelope.effective_road`): 6 um on a 6 cm hump,
#: below any accelerometer's noise, and a road of some 150 pieces.
FIT_ROAD_RTOL = 1e-4
#: Wheel-hop periods after the passage before the body's free response is fitted.
HOP_PERIODS = 3.0
#: Length [s] of the free response fitted for the body mode.
FREE_TIME = 3.0
#: Length [s] of the axle's free response fitted for the wheel hop.
HOP_WINDOW = 1.0


# --- one run -------------------------------------------------------------------------


@dataclass(frozen=True)
class AxleRun:
    """One axle of one run: its peaks, modal estimates and the samples a fit uses.

    Attributes
    ----------
    peaks : dict
        :func:`suspension_ctrl.measurements.ride.extract_peaks`'s keys [s, m/s^2].
    body_mode, body_peak_spacing : ModalEstimate
        Body mode from the body's free response once the wheel hop has died away:
        damped-sinusoid fit and peak spacing (standard errors inflated for the
        low-passed noise, see :func:`noise_correlation`).
    wheel_hop_mode : ModalEstimate
        Wheel-hop mode from a two-mode damped-sinusoid fit of the axle's free response
        just after the passage (the mode above :data:`WHEEL_HOP_MIN_HZ`).
    wheel_hop_spectral_peak_hz, wheel_hop_bandwidth_hz : float
        Largest peak of the spectrum of the same free response (rectangular window) and
        its half-power bandwidth [Hz]: the reference's method, which gives the *damped*
        frequency ``fn sqrt(1 - zeta**2)``.
    time, body, axle : ndarray
        The window a history fit uses: times [s] from the record's start and the
        filtered, baseline-corrected accelerations [m/s^2].
    flights : tuple of (float, float)
        When the wheel was off the road (start, end) [s], from
        :func:`~suspension_ctrl.measurements.ride.detect_flights`.
    """

    peaks: dict[str, float]
    body_mode: Any
    body_peak_spacing: Any
    wheel_hop_mode: Any
    wheel_hop_spectral_peak_hz: float
    wheel_hop_bandwidth_hz: float
    time: np.ndarray = field(repr=False)
    body: np.ndarray = field(repr=False)
    axle: np.ndarray = field(repr=False)
    flights: tuple[tuple[float, float], ...] = ()

    @property
    def lift_off(self) -> bool:
        """Whether the wheel left the road during the run."""
        return bool(self.flights)

    @property
    def airborne_time(self) -> float:
        """Total time the wheel was off the road [s]."""
        return float(sum(b - a for a, b in self.flights))

    @property
    def arrival(self) -> float:
        """Detected time [s] the axle meets the bump, from the record's start."""
        return self.peaks["arrival_time"]

    def summary(self) -> dict[str, float]:
        """Peaks and modal estimates as a flat dict (SI, frequencies in Hz)."""
        out = dict(self.peaks)
        out.update({
            "body_frequency_hz": self.body_mode.frequency_hz,
            "body_frequency_hz_stderr": self.body_mode.frequency_hz_stderr,
            "body_damping_ratio": self.body_mode.damping_ratio,
            "body_damping_ratio_stderr": self.body_mode.damping_ratio_stderr,
            "peak_spacing_frequency_hz": self.body_peak_spacing.frequency_hz,
            "peak_spacing_damping_ratio": self.body_peak_spacing.damping_ratio,
            "wheel_hop_frequency_hz": self.wheel_hop_mode.frequency_hz,
            "wheel_hop_frequency_hz_stderr": self.wheel_hop_mode.frequency_hz_stderr,
            "wheel_hop_damping_ratio": self.wheel_hop_mode.damping_ratio,
            "wheel_hop_damping_ratio_stderr": self.wheel_hop_mode.damping_ratio_stderr,
            "wheel_hop_spectral_peak_hz": self.wheel_hop_spectral_peak_hz,
            "wheel_hop_bandwidth_hz": self.wheel_hop_bandwidth_hz,
            "airborne_time": self.airborne_time,
        })
        out = {k: float(x) for k, x in out.items()}
        out["lift_off"] = self.lift_off
        out["lift_offs"] = len(self.flights)
        return out


@dataclass(frozen=True)
class RunAnalysis:
    """One run: its speed and each axle's :class:`AxleRun`.

    Attributes
    ----------
    source : str or None
        File name.
    speed : float
        Forward speed [m/s].
    speed_source : str
        ``"pulses"`` or ``"given"``.
    axles : dict of str to AxleRun
        ``"front"`` and/or ``"rear"``.
    """

    source: str | None
    speed: float
    speed_source: str
    axles: dict[str, AxleRun]

    def to_dict(self) -> dict[str, Any]:
        """The run as JSON-ready values (SI)."""
        out: dict[str, Any] = {"file": self.source, "speed": self.speed,
                               "speed_source": self.speed_source}
        for name, axle in self.axles.items():
            out[name] = axle.summary()
        return out


def analyse_run(
    record: ride.RideRecord,
    bump: Profile,
    *,
    speed: float | None = None,
    pulses_per_metre: float | None = None,
    cutoff_hz: float = 50.0,
    body_frequency_guess_hz: float | None = None,
    mass_ratio_guess: float = 0.1,
    gravity: float = 9.81,
) -> RunAnalysis:
    """Analyse one run over ``bump``: speed, peaks, modal estimates and flights per axle.

    Parameters
    ----------
    record : RideRecord
        Accelerations [m/s^2] and, optionally, the pulse channel.
    bump : VersedSineBump, TrapezoidBump or SampledProfile
        The bump's profile [m]; its length sets the passage's duration.
    speed : float, optional
        Forward speed [m/s]; otherwise from the pulses and ``pulses_per_metre``.
    pulses_per_metre : float, optional
        Calibration of the pulse channel [1/m] (the reference's was 55).
    cutoff_hz : float
        Cut-off of the zero-phase Butterworth low-pass [Hz].
    body_frequency_guess_hz : float, optional
        Start value for the body-mode fit [Hz]; default from the spectrum.
    mass_ratio_guess : float
        ``mu / ms`` [-] for the contact force that tells whether the wheel left the road
        (:func:`~suspension_ctrl.measurements.ride.detect_flights`).
    gravity : float
        ``g`` [m/s^2] for the same.

    Returns
    -------
    RunAnalysis

    Raises
    ------
    ParameterError
        Neither a speed nor a calibrated pulse channel, both given, or a record the
        steps cannot analyse (named).
    """
    name = record.source or "record"
    if speed is not None and pulses_per_metre is not None:
        raise ParameterError("give either `speed` or `pulses_per_metre`, not both")
    try:
        v.positive_scalar("mass_ratio_guess", mass_ratio_guess)
        v.positive_scalar("gravity", gravity)
        return _analyse(record, bump, speed, pulses_per_metre, cutoff_hz,
                        body_frequency_guess_hz, mass_ratio_guess, gravity)
    except ParameterError as exc:
        text = str(exc)
        raise ParameterError(text if text.startswith(name) else f"{name}: {text}") from None


def _analyse(record: ride.RideRecord, bump: Profile, speed: float | None,
             pulses_per_metre: float | None, cutoff_hz: float,
             body_frequency_guess_hz: float | None, mass_ratio: float = 0.1,
             gravity: float = 9.81) -> RunAnalysis:
    name = record.source or "record"
    if speed is not None:
        speed = v.positive_scalar("speed", speed)
        source = "given"
    elif pulses_per_metre is not None:
        if record.pulses is None:
            raise ParameterError(f"{name}: no `pulses` column, so `pulses_per_metre` cannot "
                                 "give the speed; give the speed instead")
        speed = record.speed(pulses_per_metre)
        source = "pulses"
    else:
        raise ParameterError(f"{name}: give the speed [m/s] or the pulse calibration "
                             "`pulses_per_metre`")
    duration = float(bump.duration(speed))
    if not duration < record.time[-1] - record.time[0]:
        raise ParameterError(
            f"at {speed:.4g} m/s the {bump.length:g} m bump takes {duration:.4g} s, longer "
            f"than the record ({record.time[-1] - record.time[0]:.4g} s): check the speed "
            "and the bump's length")
    filt = record.filtered(cutoff_hz)
    t = filt.time
    axles = {}
    for axle in filt.axles:
        body, wheel = filt.body(axle), filt.axle(axle)
        try:
            # on the unfiltered channel: a zero-phase filter spreads the onset backwards
            arrival = ride.detect_passage(t, record.axle(axle))
            quiet = t < arrival - 0.02
            if np.count_nonzero(quiet) >= 10:
                body = body - body[quiet].mean()
                wheel = wheel - wheel[quiet].mean()
            peaks = ride.extract_peaks(t, body, wheel, arrival, duration)
            end = arrival + duration
            hop_mode, hop_peak, band = _wheel_hop(t, wheel, end, cutoff_hz, filt.sample_rate)
            free = end + HOP_PERIODS / hop_mode.frequency_hz  # the wheel hop has died away
            stop = min(free + FREE_TIME, t[-1])
            mode = _inflated(ride.fit_damped_sinusoid(t, body, start=free, stop=stop,
                                                      guess_hz=body_frequency_guess_hz),
                             cutoff_hz, filt.sample_rate)
            spacing = _inflated(ride.peak_spacing(t, body, start=free, stop=stop),
                                cutoff_hz, filt.sample_rate)
            f_body = mode.frequency_hz
        except ParameterError as exc:
            raise ParameterError(f"{name}, {axle} axle: {exc}") from None
        stop = min(end + FREE_PERIODS / f_body, t[-1])
        win = (t >= arrival - LEAD) & (t <= stop)
        flights = ride.detect_flights(t, body, wheel, mass_ratio, gravity=gravity)
        axles[axle] = AxleRun(peaks, mode, spacing, hop_mode, hop_peak, band,
                              t[win], body[win], wheel[win], tuple(flights))
    return RunAnalysis(record.source, float(speed), source, axles)


def _inflated(est: Any, cutoff_hz: float, sample_rate: float) -> Any:
    """``est`` with standard errors scaled for noise low-passed at ``cutoff_hz``.

    Least squares takes residuals as independent; after a low-pass at ``fc`` they are
    correlated over about ``fs / (1.8 fc)`` samples, so the standard errors grow by the
    square root of that (a Monte Carlo on filtered white noise gives 2.8-3.9 at
    ``fs / fc = 20``, against 3.3).
    """
    k = noise_correlation(cutoff_hz, sample_rate) ** 0.5
    return dataclasses.replace(est, frequency_hz_stderr=k * est.frequency_hz_stderr,
                               damping_ratio_stderr=k * est.damping_ratio_stderr)


def noise_correlation(cutoff_hz: float, sample_rate: float) -> float:
    """Samples over which noise low-passed at ``cutoff_hz`` stays correlated, >= 1."""
    return max(1.0, sample_rate / (1.8 * min(cutoff_hz, 0.5 * sample_rate)))


def _wheel_hop(t: np.ndarray, wheel: np.ndarray, end: float, cutoff_hz: float,
               sample_rate: float) -> tuple[Any, float, float]:
    """Wheel-hop mode, spectral peak and bandwidth from the axle's free response."""
    stop = min(end + HOP_WINDOW, t[-1])
    fmax = min(0.45 * sample_rate, cutoff_hz)
    peak, band, _ = ride.spectral_peak(t, wheel, start=end, stop=stop, fmin=WHEEL_HOP_MIN_HZ,
                                       fmax=fmax, window="rectangular")
    try:
        fit = ride.fit_damped_sinusoid(t, wheel, start=end, stop=stop, n_modes=2)
    except ParameterError:
        fit = ride.fit_damped_sinusoid(t, wheel, start=end, stop=stop, n_modes=1,
                                       guess_hz=peak)
    modes = [m for m in (fit, fit.other) if m is not None
             and WHEEL_HOP_MIN_HZ <= m.frequency_hz <= fmax]
    if not modes:
        raise ParameterError(
            f"no wheel-hop mode between {WHEEL_HOP_MIN_HZ:g} and {fmax:g} Hz in the axle's "
            f"free response after {end:g} s")
    hop = max(modes, key=lambda m: abs(m.amplitude))
    return _inflated(dataclasses.replace(hop, other=None), cutoff_hz, sample_rate), peak, band


# --- the model -----------------------------------------------------------------------


def _car(params: np.ndarray, model: str) -> QuarterCar | SDOF:
    """Model from fit parameters: (fn1, zeta, fh, mass_ratio) or (fn, zeta)."""
    if model == "sdof":
        return SDOF.from_modal(fn=params[0], zeta=params[1])
    return QuarterCar.from_frequencies(body_frequency=params[0], zeta=params[1],
                                       wheel_hop_frequency=params[2], mass_ratio=params[3])


_NAMES = {
    "quarter-car": ("body_frequency_hz", "damping_ratio", "wheel_hop_frequency_hz",
                    "mass_ratio"),
    "sdof": ("body_frequency_hz", "damping_ratio"),
}
_OUTPUTS = {"quarter-car": ("body_acceleration", "wheel_acceleration"),
            "sdof": ("acceleration",)}


def _to_internal(p: np.ndarray, model: str) -> np.ndarray:
    """Fit coordinates: the logarithms of the parameters."""
    return np.log(np.asarray(p, float))


def _to_params(q: np.ndarray, model: str) -> np.ndarray:
    return np.exp(np.asarray(q, float))


def _bounds(model: str, modal: dict[str, float], sample_rate: float
            ) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of the fit coordinates, about the measured modes.

    Body frequency within a factor 2 of the measured body mode, damping ratio in
    [0.005, 2], wheel hop between half and twice the measured one (below 0.45 fs) and
    above 1.5 body frequencies, mass ratio in [0.01, 1]: a fit that leaves these has
    lost the car (wrong units, bump or speed) and would only grow slow.
    """
    fb = modal["body_frequency_hz"]
    lo = [0.5 * fb, 0.005]
    hi = [2.0 * fb, 2.0]
    if model == "quarter-car":
        fh = modal["wheel_hop_frequency_hz"]
        lo += [max(0.5 * fh, 1.5 * fb), 0.01]
        hi += [max(min(2.0 * fh, 0.45 * sample_rate), 1.5 * lo[2]), 1.0]
    return np.log(lo), np.log(hi)


def _inside(q: np.ndarray, bounds: tuple[np.ndarray, np.ndarray]) -> np.ndarray:
    lo, hi = bounds
    span = hi - lo
    return np.clip(q, lo + 1e-6 * span, hi - 1e-6 * span)


def _measured_peaks(runs: Sequence[tuple[float, AxleRun]], model: str) -> np.ndarray:
    """``max |a|`` of the body (and the axle) of each run [m/s^2], as :func:`model_peaks`."""
    keys = ("peak_body_acceleration", "peak_axle_acceleration")[:len(_OUTPUTS[model])]
    return np.array([[a.peaks[k] for k in keys] for _, a in runs])


def model_peaks(params: Sequence[float], bump: Profile, speeds: Sequence[float],
                model: str = "quarter-car") -> np.ndarray:
    """Exact peak accelerations of the model at each speed.

    Parameters
    ----------
    params : sequence of float
        Quarter car: ``(body_frequency_hz, damping_ratio, wheel_hop_frequency_hz,
        mass_ratio)``; SDOF: ``(body_frequency_hz, damping_ratio)``.
    bump : profile
        The bump [m].
    speeds : sequence of float
        Speeds [m/s].
    model : str
        ``"quarter-car"`` or ``"sdof"``.

    Returns
    -------
    ndarray, shape (len(speeds), n_outputs)
        ``max |a|`` of the body (and the axle) [m/s^2].
    """
    car = _car(np.asarray(params, float), model)
    outs = _OUTPUTS[model]
    res = np.empty((len(speeds), len(outs)))
    for i, s in enumerate(speeds):
        r = road_response(car, bump, s)
        res[i] = [r.extremes(o).peak for o in outs]
    return res


@dataclass(frozen=True)
class ParameterFit:
    """One pass of the fit: parameters, standard errors and the residual.

    Attributes
    ----------
    method : str
        ``"peaks, damping ratio only"``, ``"peaks"`` or ``"histories"``.
    values, stderr : dict of str to float
        Parameters and their standard errors (``nan`` for one held fixed).
    rms_residual : float
        Root mean square of the residuals (relative for peaks, m/s^2 for histories).
    offsets : ndarray
        History fit only: each run's time offset [s] against the detected arrival.
    """

    method: str
    values: dict[str, float]
    stderr: dict[str, float]
    rms_residual: float
    offsets: np.ndarray | None = None

    def __post_init__(self) -> None:
        for name in ("values", "stderr"):
            object.__setattr__(self, name, {k: float(x) for k, x in getattr(self, name).items()})
        object.__setattr__(self, "rms_residual", float(self.rms_residual))

    def to_dict(self) -> dict[str, Any]:
        """Values, ``<name>_stderr`` and the residual, JSON-ready."""
        out: dict[str, Any] = {"method": self.method}
        for k, val in self.values.items():
            out[k] = float(val)
            se = self.stderr.get(k, float("nan"))
            out[k + "_stderr"] = None if not math.isfinite(se) else float(se)
        out["rms_residual"] = float(self.rms_residual)
        return out


def _covariance(jac: np.ndarray, resid: np.ndarray, n_params: int, inflation: float = 1.0):
    dof = max(resid.size - n_params, 1)
    s2 = float(resid @ resid) / dof * inflation
    jtj = jac.T @ jac
    try:
        return np.linalg.inv(jtj) * s2
    except np.linalg.LinAlgError:
        return np.full(jtj.shape, np.nan)


def _stderr_params(q: np.ndarray, cov_q: np.ndarray, model: str) -> np.ndarray:
    """Standard errors of the parameters from those of the internal coordinates."""
    n = q.size
    jac = np.empty((n, n))
    for i in range(n):
        dq = np.zeros(n)
        step = 1e-6 * max(1.0, abs(q[i]))
        dq[i] = step
        jac[:, i] = (_to_params(q + dq, model) - _to_params(q - dq, model)) / (2 * step)
    cov = jac @ cov_q @ jac.T
    return np.sqrt(np.clip(np.diag(cov), 0.0, None))


def _fit_peaks(runs: list[tuple[float, AxleRun]], bump: Profile, model: str,
               start: np.ndarray, free: Sequence[int],
               bounds: tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, ParameterFit]:
    from scipy.optimize import least_squares

    speeds = [s for s, _ in runs]
    meas = _measured_peaks(runs, model)
    q0 = _inside(_to_internal(start, model), bounds)
    free = list(free)
    names = _NAMES[model]
    if meas.size <= len(free):  # no spare data: the pass would fit noise exactly
        p = _to_params(q0, model)
        return p, ParameterFit(
            f"peaks (skipped: {meas.size} peaks for {len(free)} parameters)",
            dict(zip(names, p, strict=True)), dict.fromkeys(names, float("nan")),
            float("nan"))

    def resid(qf: np.ndarray) -> np.ndarray:
        q = q0.copy()
        q[free] = qf
        try:
            pk = model_peaks(_to_params(q, model), bump, speeds, model)
        except (ParameterError, SimulationError):
            return np.full(meas.size, 1e3)
        return (pk / meas - 1.0).ravel()

    sol = least_squares(resid, q0[free], method="trf", x_scale=1.0, diff_step=1e-7,
                        bounds=(bounds[0][free], bounds[1][free]),
                        xtol=1e-12, ftol=1e-12, gtol=1e-12, max_nfev=100)
    q = q0.copy()
    q[free] = sol.x
    cov_f = _covariance(sol.jac, sol.fun, len(free))
    cov = np.zeros((q.size, q.size))
    cov[np.ix_(free, free)] = cov_f
    se = _stderr_params(q, cov, model)
    p = _to_params(q, model)
    fixed = [i for i in range(q.size) if i not in free]
    se[fixed] = np.nan
    method = "peaks, damping ratio only" if free == [1] else "peaks"
    rms = float(np.sqrt(np.mean(sol.fun**2)))
    return p, ParameterFit(method, dict(zip(names, p, strict=True)),
                           dict(zip(names, se, strict=True)), rms)


def _match_modes(f_body: float, f_hop: float, zeta: float, mass_ratio: float
                 ) -> tuple[float, float]:
    """Parameters ``(fn1, fh)`` whose quarter car has exact modes at ``f_body`` and ``f_hop``.

    The bounce and wheel-hop estimates (eq. 3.19, 3.21) are not the modes of the coupled,
    damped car; this inverts :meth:`QuarterCar.modes` by Newton's method (least squares
    on the logarithms), from the estimates equal to the modes.
    """
    from scipy.optimize import least_squares

    target = np.log([f_body, f_hop])

    def resid(x: np.ndarray) -> np.ndarray:
        try:
            car = QuarterCar.from_frequencies(body_frequency=math.exp(x[0]), zeta=zeta,
                                              wheel_hop_frequency=math.exp(x[1]),
                                              mass_ratio=mass_ratio)
        except ParameterError:
            return np.array([1e3, 1e3])
        m = car.modes()
        return np.log([m["bounce"]["fn"], m["wheel_hop"]["fn"]]) - target

    sol = least_squares(resid, target, xtol=1e-14, ftol=1e-14, gtol=1e-14)
    if np.abs(sol.fun).max() > 1e-9:
        raise SimulationError(
            f"no quarter car with mass_ratio={mass_ratio:g} and zeta={zeta:g} has modes at "
            f"{f_body:g} and {f_hop:g} Hz")
    return math.exp(sol.x[0]), math.exp(sol.x[1])


def _fit_damping_first(runs: list[tuple[float, AxleRun]], bump: Profile,
                       modal: dict[str, float], mass_ratio: float
                       ) -> tuple[np.ndarray, ParameterFit]:
    """The reference's way: frequencies from the measured modes, the damping ratio on peaks.

    For each trial ``zeta`` the bounce and wheel-hop parameters are those whose exact
    modes are the measured ones (:func:`_match_modes`); ``mass_ratio`` is held.
    """
    from scipy.optimize import minimize_scalar

    speeds = [s for s, _ in runs]
    meas = _measured_peaks(runs, "quarter-car")
    fb, fh = modal["body_frequency_hz"], modal["wheel_hop_frequency_hz"]

    def params(zeta: float) -> np.ndarray:
        f1, f_hop = _match_modes(fb, fh, zeta, mass_ratio)
        return np.array([f1, zeta, f_hop, mass_ratio])

    def resid(zeta: float) -> np.ndarray:
        try:
            return (model_peaks(params(zeta), bump, speeds) / meas - 1.0).ravel()
        except (ParameterError, SimulationError):
            return np.full(meas.size, 1e3)

    sol = minimize_scalar(lambda z: float(resid(z) @ resid(z)), bounds=(0.02, 1.5),
                          method="bounded", options={"xatol": 1e-7})
    zeta = float(sol.x)
    r0 = resid(zeta)
    h = 1e-5
    jac = (resid(zeta + h) - resid(zeta - h)) / (2 * h)
    cov = _covariance(jac[:, None], r0, 1)
    p = params(zeta)
    names = _NAMES["quarter-car"]
    se = np.full(p.size, np.nan)
    se[1] = math.sqrt(max(float(cov[0, 0]), 0.0))
    rms = float(np.sqrt(np.mean(r0**2)))
    return p, ParameterFit("peaks, damping ratio only (frequencies from the modes)",
                           dict(zip(names, p, strict=True)), dict(zip(names, se, strict=True)),
                           rms)


def model_history(system: QuarterCar | SDOF, bump: Profile, speed: float, time: np.ndarray,
                  arrival: float, *, cutoff_hz: float, sample_rate: float,
                  acquisition_filter_hz: float | None = None) -> list[np.ndarray]:
    """The model's accelerations at a record's sample times, filtered like the record.

    Parameters
    ----------
    system : QuarterCar or SDOF
        The model.
    bump : profile
        The bump [m].
    speed : float
        [m/s].
    time : ndarray
        Sample times [s], evenly spaced, starting before ``arrival``.
    arrival : float
        Time [s] the wheel meets the bump.
    cutoff_hz : float
        The zero-phase low-pass of the analysis [Hz].
    sample_rate : float
        [Hz].
    acquisition_filter_hz : float, optional
        The recorder's causal 4th-order Butterworth [Hz], applied first, from rest.

    Returns
    -------
    list of ndarray
        Body (and axle, for the quarter car) acceleration [m/s^2].
    """
    from scipy.signal import sosfilt

    model = "sdof" if isinstance(system, SDOF) else "quarter-car"
    t = np.asarray(time, float) - arrival
    if model == "sdof":
        r = road_response(system.model().with_state_outputs(), bump, speed)
        # the SDOF's acceleration jumps at the profile's corners (the damper passes y'
        # on): each sample is its exact mean over the sample interval, a velocity
        # difference, so that the samples move smoothly with the arrival time
        half = 0.5 / sample_rate
        j = r.index("x_dot")
        accel = [(r.evaluate(t + half)[j] - r.evaluate(t - half)[j]) * sample_rate]
    else:
        r = road_response(system, bump, speed)
        hist = r.evaluate(t)
        accel = [hist[r.index(o)] for o in _OUTPUTS[model]]
    out = []
    for h in accel:
        if acquisition_filter_hz is not None:
            h = sosfilt(ride.butterworth_sos(4, float(acquisition_filter_hz),
                                             float(sample_rate)), h)
        out.append(ride.lowpass(h, sample_rate, cutoff_hz))
    return out


def fit_histories(runs: list[tuple[float, AxleRun]], bump: Profile, model: str,
                   start: np.ndarray, cutoff_hz: float, sample_rate: float,
                   acquisition_filter_hz: float | None = None,
                   bounds: tuple[np.ndarray, np.ndarray] | None = None,
                   ) -> tuple[np.ndarray, ParameterFit]:
    from scipy.optimize import least_squares
    from scipy.sparse import lil_matrix

    outs = _OUTPUTS[model]
    n_par = len(_NAMES[model])
    chans = [np.concatenate([a.body for _, a in runs])]
    if model == "quarter-car":
        chans.append(np.concatenate([a.axle for _, a in runs]))
    weights = [1.0 / max(np.abs(c).max(), 1e-300) for c in chans]
    sizes = [a.time.size for _, a in runs]
    meas = np.concatenate([c * w for c, w in zip(chans, weights, strict=True)])
    q_start = _to_internal(start, model)
    if bounds is None:
        bounds = (q_start - math.log(2.0), q_start + math.log(2.0))
    q_start = _inside(q_start, bounds)
    q0 = np.concatenate([q_start, np.zeros(len(runs))])
    shift = 0.25  # s: an arrival offset beyond this is not the same event
    lo = np.concatenate([bounds[0], np.full(len(runs), -shift)])
    hi = np.concatenate([bounds[1], np.full(len(runs), shift)])

    def resid(x: np.ndarray) -> np.ndarray:
        q, offsets = x[:n_par], x[n_par:]
        try:
            car = _car(_to_params(q, model), model)
        except ParameterError:
            return np.full(meas.size, 1e3)
        sims = [[] for _ in outs]
        for (s, a), dt in zip(runs, offsets, strict=True):
            hist = model_history(car, bump, s, a.time, a.arrival + dt, cutoff_hz=cutoff_hz,
                                 sample_rate=sample_rate,
                                 acquisition_filter_hz=acquisition_filter_hz)
            for k, h in enumerate(hist):
                sims[k].append(h)
        model_vals = np.concatenate([np.concatenate(sk) * w
                                     for sk, w in zip(sims, weights, strict=True)])
        return model_vals - meas

    # sparsity: shared parameters touch every residual, an offset only its run's
    n_res = meas.size
    sparsity = lil_matrix((n_res, q0.size), dtype=int)
    sparsity[:, :n_par] = 1
    bounds = np.cumsum([0, *sizes])
    for k in range(len(outs)):
        base = k * bounds[-1]
        for i in range(len(runs)):
            sparsity[base + bounds[i]:base + bounds[i + 1], n_par + i] = 1
    x_scale = np.concatenate([np.ones(n_par), np.full(len(runs), 1e-3)])
    sol = least_squares(resid, q0, method="trf", jac_sparsity=sparsity, x_scale=x_scale,
                        bounds=(lo, hi), diff_step=1e-7, xtol=1e-8, ftol=1e-8, gtol=1e-10,
                        max_nfev=60)
    jac = sol.jac.toarray() if hasattr(sol.jac, "toarray") else sol.jac
    cov = _covariance(jac, sol.fun, q0.size, noise_correlation(cutoff_hz, sample_rate))
    q = sol.x[:n_par]
    se = _stderr_params(q, cov[:n_par, :n_par], model)
    names = _NAMES[model]
    p = _to_params(q, model)
    scale = np.concatenate([np.full(bounds[-1], 1.0 / w) for w in weights])
    rms = float(np.sqrt(np.mean((sol.fun * scale) ** 2)))
    return p, ParameterFit("histories", dict(zip(names, p, strict=True)),
                           dict(zip(names, se, strict=True)), rms, sol.x[n_par:].copy())


@dataclass(frozen=True)
class AxleFit:
    """The fits of one axle over a set of runs.

    Attributes
    ----------
    axle : str
        ``"front"`` or ``"rear"``.
    model : str
        ``"quarter-car"`` or ``"sdof"``.
    modal : dict
        Body mode and wheel hop from the runs' modal estimates: weighted means and
        their standard errors (``body_frequency_hz``, ``body_damping_ratio``, the peak
        spacing's, ``wheel_hop_frequency_hz``).
    damping_first, peaks, histories : ParameterFit
        The three passes; :attr:`histories` is the result.
    speeds : ndarray
        Run speeds [m/s].
    measured_peaks, fitted_peaks : ndarray, shape (runs, outputs)
        ``max |a|`` of the body (and the axle) [m/s^2], measured and from the final
        model.
    excluded : list of dict
        Runs left out of the fit (``file``, ``speed`` [m/s], ``reason``): those where the
        wheel left the road, which a model whose tyre never leaves it cannot describe.
    flights : list of tuple
        The flights (start, end) [s] of every run with this axle, in the runs' order, as
        detected with the fitted car's mass ratio.
    """

    axle: str
    model: str
    modal: dict[str, float]
    damping_first: ParameterFit
    peaks: ParameterFit
    histories: ParameterFit
    speeds: np.ndarray
    measured_peaks: np.ndarray
    fitted_peaks: np.ndarray
    runs: list[AxleRun] = field(repr=False, default_factory=list)
    bump: Any = None
    cutoff_hz: float = 50.0
    sample_rate: float = 1000.0
    acquisition_filter_hz: float | None = None
    excluded: list[dict[str, Any]] = field(default_factory=list)
    flights: list[tuple[tuple[float, float], ...]] = field(default_factory=list)

    @property
    def ratios(self) -> np.ndarray:
        """Frequency ratio ``r = w / wn1`` of each run, ``w = 2 pi v / L`` (fitted ``wn1``)."""
        return self.speeds / self.bump.length / self.values["body_frequency_hz"]

    def valid_ratio_range(self, tolerance: float = 0.05) -> tuple[float, float] | None:
        """Widest span of run ratios whose every peak is within ``tolerance`` of the model.

        Compares the measured body (and axle) peaks with the fitted model's exact peaks;
        ``None`` if no run qualifies.
        """
        err = np.abs(self.fitted_peaks / self.measured_peaks - 1.0).max(axis=1)
        ok = err <= tolerance
        order = np.argsort(self.ratios)
        r, ok = self.ratios[order], ok[order]
        best, start = None, None
        for i, good in enumerate([*ok, False]):
            if good and start is None:
                start = i
            elif not good and start is not None:
                if best is None or i - start > best[1] - best[0]:
                    best = (start, i)
                start = None
        if best is None:
            return None
        return float(r[best[0]]), float(r[best[1] - 1])

    def history(self, i: int) -> dict[str, np.ndarray]:
        """Run ``i``: time [s] from the fitted arrival, measured and model accelerations."""
        a = self.runs[i]
        dt = float(self.histories.offsets[i])
        model = model_history(self.system, self.bump, float(self.speeds[i]), a.time,
                              a.arrival + dt, cutoff_hz=self.cutoff_hz,
                              sample_rate=self.sample_rate,
                              acquisition_filter_hz=self.acquisition_filter_hz)
        out = {"time": a.time - a.arrival - dt, "body": a.body, "model_body": model[0]}
        if self.model == "quarter-car":
            out.update(axle=a.axle, model_axle=model[1])
        return out

    def plot_histories(self, runs: Sequence[int] | None = None, axes: Any = None) -> Any:
        """Measured against fitted accelerations of some runs (figure 3.19).

        Parameters
        ----------
        runs : sequence of int, optional
            Run indices; default the slowest, a middle and the fastest.
        axes : array of matplotlib Axes, optional
            One row per run, a column each for the body and the axle.

        Returns
        -------
        ndarray of Axes
        """
        import matplotlib.pyplot as plt

        if runs is None:
            n = len(self.runs)
            runs = sorted({0, n // 2, n - 1})
        cols = 2 if self.model == "quarter-car" else 1
        if axes is None:
            _, axes = plt.subplots(len(runs), cols, figsize=(5.2 * cols, 2.3 * len(runs)),
                                   squeeze=False, layout="constrained")
        axes = np.asarray(axes).reshape(len(runs), cols)
        for row, i in zip(axes, runs, strict=True):
            h = self.history(i)
            kmh = 3.6 * float(self.speeds[i])
            parts = [("body", "body")] + ([("axle", "axle")] if cols == 2 else [])
            for ax, (key, label) in zip(row, parts, strict=True):
                ax.plot(h["time"], h[key], color="0.55", lw=0.9, label="measured (filtered)")
                ax.plot(h["time"], h["model_" + key], "C3--", lw=1.0, label="fitted model")
                ax.axvspan(0.0, float(self.bump.duration(self.speeds[i])), color="C0",
                           alpha=0.08)
                ax.set_title(f"{self.axle} {label}, {kmh:.1f} km/h", fontsize=9)
                ax.set_ylabel("acceleration [m/s$^2$]")
                ax.grid(alpha=0.3)
            row[0].legend(fontsize=7)
        for ax in axes[-1]:
            ax.set_xlabel("time from the bump [s]")
        return axes

    def plot_peaks(self, ax: Any = None, speeds: np.ndarray | None = None) -> Any:
        """Normalised peak accelerations against frequency ratio, measured and model (fig 3.20).

        Accelerations are over ``wn1**2 h`` and ``r = w / wn1`` with the fitted ``wn1``; the
        model's exact peaks are drawn over a dense range of speeds.
        """
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
        w1 = 2 * math.pi * self.values["body_frequency_hz"]
        scale = w1**2 * self.bump.height
        if speeds is None:
            speeds = np.geomspace(0.6 * self.speeds.min(), 1.4 * self.speeds.max(), 60)
        pk = model_peaks(list(self.values.values()), self.bump, speeds, self.model)
        r = speeds / self.bump.length / self.values["body_frequency_hz"]
        labels = ["body", "axle"]
        for k in range(pk.shape[1]):
            ax.plot(r, pk[:, k] / scale, f"C{k}-", lw=1.2, label=f"model, {labels[k]}")
            ax.plot(self.ratios, self.measured_peaks[:, k] / scale, f"C{k}o", ms=5,
                    label=f"measured, {labels[k]}")
        span = self.valid_ratio_range()
        if span is not None:
            ax.axvspan(*span, color="0.5", alpha=0.1, label="model within 5 %")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel(r"frequency ratio $r = \omega / \omega_{n1}$")
        ax.set_ylabel(r"peak acceleration / $\omega_{n1}^2 h$")
        ax.set_title(f"{self.axle} axle", fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
        return ax

    @property
    def values(self) -> dict[str, float]:
        """The final (history-fit) parameters."""
        return self.histories.values

    @property
    def system(self) -> QuarterCar | SDOF:
        """The fitted model, with unit sprung mass (accelerations do not depend on it)."""
        return _car(np.array(list(self.values.values())), self.model)

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: the final parameters with standard errors, and each pass."""
        out = self.histories.to_dict()
        out.pop("method")
        out["model"] = self.model
        if self.model == "sdof":
            out["wheel_hop_frequency_hz"] = self.modal["wheel_hop_frequency_hz"]
            out["wheel_hop_frequency_hz_stderr"] = self.modal["wheel_hop_frequency_hz_stderr"]
            out["wheel_hop_source"] = "spectrum"
        else:
            car = self.system
            out["stiffness_ratio"] = car.stiffness_ratio
            modes = car.modes()
            out["model_modes"] = {
                "body_frequency_hz": modes["bounce"]["fn"],
                "body_damping_ratio": modes["bounce"]["zeta"],
                "wheel_hop_frequency_hz": modes["wheel_hop"]["fn"],
                "wheel_hop_damping_ratio": modes["wheel_hop"]["zeta"],
            }
        out["passes"] = [self.damping_first.to_dict(), self.peaks.to_dict(),
                         self.histories.to_dict()]
        out["modal"] = dict(self.modal)
        err = self.fitted_peaks / self.measured_peaks - 1.0
        out["peak_relative_error"] = {"max": float(np.abs(err).max()),
                                      "rms": float(np.sqrt(np.mean(err**2)))}
        span = self.valid_ratio_range()
        out["valid_ratio_range"] = None if span is None else list(span)
        out["time_offsets"] = [float(x) for x in self.histories.offsets]
        out["excluded_runs"] = [dict(x) for x in self.excluded]
        return out


def _weighted(values: np.ndarray, stderr: np.ndarray) -> tuple[float, float]:
    """Inverse-variance mean and the larger of its formal and scatter standard errors."""
    ok = np.isfinite(values) & np.isfinite(stderr) & (stderr > 0)
    if not np.any(ok):
        vals = values[np.isfinite(values)]
        if vals.size == 0:
            return float("nan"), float("nan")
        se = float(vals.std(ddof=1) / math.sqrt(vals.size)) if vals.size > 1 else float("nan")
        return float(vals.mean()), se
    x, s = values[ok], stderr[ok]
    w = 1.0 / s**2
    mean = float((w * x).sum() / w.sum())
    formal = float(1.0 / math.sqrt(w.sum()))
    if x.size > 1:
        scatter = float(math.sqrt((w * (x - mean) ** 2).sum() / w.sum() / (x.size - 1)))
        return mean, max(formal, scatter)
    return mean, formal


def _modal_summary(runs: list[tuple[float, AxleRun]]) -> dict[str, float]:
    def arr(f):
        return np.array([f(a) for _, a in runs], float)

    out = {}
    for key, val, se in (
        ("body_frequency_hz", lambda a: a.body_mode.frequency_hz,
         lambda a: a.body_mode.frequency_hz_stderr),
        ("body_damping_ratio", lambda a: a.body_mode.damping_ratio,
         lambda a: a.body_mode.damping_ratio_stderr),
        ("peak_spacing_frequency_hz", lambda a: a.body_peak_spacing.frequency_hz,
         lambda a: a.body_peak_spacing.frequency_hz_stderr),
        ("peak_spacing_damping_ratio", lambda a: a.body_peak_spacing.damping_ratio,
         lambda a: a.body_peak_spacing.damping_ratio_stderr),
    ):
        m, s = _weighted(arr(val), arr(se))
        out[key], out[key + "_stderr"] = m, s
    for key, val, se in (
        ("wheel_hop_frequency_hz", lambda a: a.wheel_hop_mode.frequency_hz,
         lambda a: a.wheel_hop_mode.frequency_hz_stderr),
        ("wheel_hop_damping_ratio", lambda a: a.wheel_hop_mode.damping_ratio,
         lambda a: a.wheel_hop_mode.damping_ratio_stderr),
    ):
        m, s = _weighted(arr(val), arr(se))
        out[key], out[key + "_stderr"] = m, s
    peak = arr(lambda a: a.wheel_hop_spectral_peak_hz)
    out["wheel_hop_spectral_peak_hz"] = float(peak.mean())
    out["wheel_hop_spectral_peak_hz_stderr"] = (float(peak.std(ddof=1) / math.sqrt(peak.size))
                                                if peak.size > 1 else float("nan"))
    return out


@dataclass(frozen=True)
class RideFit:
    """Fits of every axle over a set of runs; :meth:`to_dict` is the CLI's JSON.

    ``unfitted`` names each axle that could not be fitted and why (its wheel left the
    road in all its runs but one).
    """

    runs: list[RunAnalysis]
    bump: Profile
    cutoff_hz: float
    axles: dict[str, AxleFit]
    acquisition_filter_hz: float | None = None
    unfitted: dict[str, str] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """``{"runs": [...], "fit": {"front": {...}, "rear": {...}}, ...}`` in SI units."""
        runs = [r.to_dict() for r in self.runs]
        for name, fit in self.axles.items():  # flights as the fitted car tells them
            with_axle = [d for r, d in zip(self.runs, runs, strict=True) if name in r.axles]
            for d, f in zip(with_axle, fit.flights, strict=False):
                d[name].update(lift_off=bool(f), lift_offs=len(f),
                               airborne_time=float(sum(b - a for a, b in f)))
        return _json_ready({
            "runs": runs,
            "fit": {k: a.to_dict() for k, a in self.axles.items()},
            "unfitted": dict(self.unfitted),
            "bump": str(self.bump),
            "cutoff_hz": self.cutoff_hz,
            "acquisition_filter_hz": self.acquisition_filter_hz,
            "units": {"speed": "m/s", "acceleration": "m/s^2", "time": "s",
                      "frequency": "Hz"},
        })


def _json_ready(obj: Any) -> Any:
    """Floats as floats, non-finite ones as ``None``, arrays as lists, recursively."""
    if isinstance(obj, dict):
        return {k: _json_ready(x) for k, x in obj.items()}
    if isinstance(obj, list | tuple | np.ndarray):
        return [_json_ready(x) for x in obj]
    if isinstance(obj, float | np.floating):
        return float(obj) if math.isfinite(obj) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


#: Largest RMS relative difference between the fitted model's peaks and the measured
#: ones that a fit may return; beyond it the records and the model do not describe the
#: same thing (units, bump, speeds).
PEAK_MISMATCH = 0.25


def _check_fit(axle: str, model: str, params: np.ndarray, modal: dict[str, float],
               peak_error: np.ndarray, bounds: tuple[np.ndarray, np.ndarray]) -> None:
    """Refuse a fit that does not describe the records, with what to check."""
    hints = ("check the acceleration unit (--unit g), the bump's height and length "
             "(--bump) and the speeds (--speed or --pulses-per-metre)")
    rms = float(np.sqrt(np.mean(peak_error**2)))
    if not rms <= PEAK_MISMATCH:
        ratio = float(np.exp(np.mean(np.log1p(np.clip(peak_error, -0.999, None)))))
        raise ParameterError(
            f"{axle} axle: the fitted {model}'s peaks differ from the measured ones by "
            f"{100 * rms:.0f} % RMS (model/measured {ratio:.3g} on average): no {model} over "
            f"this bump fits these records; {hints}")
    q = _to_internal(params, model)
    at_edge = (np.abs(q - bounds[0]) < 1e-3) | (np.abs(q - bounds[1]) < 1e-3)
    if np.any(at_edge):
        names = [n for n, e in zip(_NAMES[model], at_edge, strict=True) if e]
        raise ParameterError(
            f"{axle} axle: the fit ran to the edge of its range in {', '.join(names)} "
            f"({', '.join(f'{float(x):.4g}' for x in params[at_edge])}), away from the "
            f"measured modes (body {modal['body_frequency_hz']:.3g} Hz); {hints}")


class _TooFewOnTheRoad(ParameterError):
    """An axle whose wheel left the road in all runs but one."""


def _excluded(axle: str, runs: list[RunAnalysis],
              flights: list[tuple[tuple[float, float], ...]]) -> list[dict[str, Any]]:
    """The runs of ``axle`` with flights, and why they are left out."""
    return [{"file": r.source, "speed": r.speed,
             "reason": (f"the {axle} wheel left the road ({len(f)} flight(s), "
                        f"{1e3 * sum(b - a for a, b in f):.0f} ms from {f[0][0]:.3f} s): a "
                        "tyre that stays on the road cannot describe it")}
            for r, f in zip(runs, flights, strict=True) if f]


def _fit_axle(axle: str, every: list[RunAnalysis],
              flights: list[tuple[tuple[float, float], ...]], bump: Profile, model: str,
              cutoff_hz: float, sample_rate: float | None, mass_ratio_guess: float,
              acquisition_filter_hz: float | None) -> AxleFit:
    """One axle's three passes on the runs whose wheel stayed on the road."""
    excluded = _excluded(axle, every, flights)
    have = [(r.speed, r.axles[axle]) for r, f in zip(every, flights, strict=True) if not f]
    if len(have) < 2:
        where = "; ".join(f"{x['file']}: {x['reason']}" for x in excluded)
        raise _TooFewOnTheRoad(
            f"the {axle} axle has {len(have)} run(s) with the wheel on the road; a fit "
            f"needs two or more. Left out: {where}")
    speeds = np.array([sp for sp, _ in have])
    distinct = np.unique(np.round(np.log(speeds) / 0.01))  # 1 % apart
    if distinct.size < 2:
        where = ", ".join(str(r.source) for r, f in zip(every, flights, strict=True)
                          if not f)
        raise ParameterError(
            f"`runs`: the {axle} axle needs runs at two or more speeds (1 % apart); got "
            f"{len(have)} at {', '.join(f'{sp:.4g}' for sp in speeds)} m/s ({where})")
    fs = sample_rate or 1.0 / float(np.median(np.diff(have[0][1].time)))
    if acquisition_filter_hz is not None and not acquisition_filter_hz < 0.5 * fs:
        raise ParameterError(
            f"`acquisition_filter_hz` (--acquisition-filter): must be below the "
            f"Nyquist frequency {0.5 * fs:g} Hz of the records, got "
            f"{acquisition_filter_hz:g}")
    modal = _modal_summary(have)
    f_body, z_body = modal["body_frequency_hz"], modal["body_damping_ratio"]
    bounds = _bounds(model, modal, fs)
    if model == "sdof":
        start = np.array([f_body, z_body])
        _, first = _fit_peaks(have, bump, model, start, [1], bounds)
    else:
        _, first = _fit_damping_first(have, bump, modal, mass_ratio_guess)
    p1 = np.array(list(first.values.values()))
    p2, peaks = _fit_peaks(have, bump, model, p1, list(range(p1.size)), bounds)
    p3, hist = fit_histories(have, bump, model, p2, cutoff_hz, fs, acquisition_filter_hz,
                              bounds)
    meas = _measured_peaks(have, model)
    fitted = model_peaks(p3, bump, speeds, model)
    _check_fit(axle, model, p3, modal, fitted / meas - 1.0, bounds)
    return AxleFit(axle, model, modal, first, peaks, hist, speeds, meas, fitted,
                   [a for _, a in have], bump, cutoff_hz, fs, acquisition_filter_hz,
                   excluded)


def fit_ride(
    runs: Sequence[RunAnalysis],
    bump: Profile,
    *,
    model: str = "quarter-car",
    cutoff_hz: float = 50.0,
    sample_rate: float | None = None,
    mass_ratio_guess: float = 0.1,
    acquisition_filter_hz: float | None = None,
    flights: str = "exclude",
) -> RideFit:
    """Fit the model to a set of runs, axle by axle.

    Parameters
    ----------
    runs : sequence of RunAnalysis
        From :func:`analyse_run`, at two or more speeds.
    bump : profile
        The bump [m].
    model : str
        ``"quarter-car"`` (default) or ``"sdof"``.
    cutoff_hz : float
        The low-pass the runs were analysed with [Hz]; the model's histories get the same.
    sample_rate : float, optional
        [Hz]; default from the runs' sample times.
    mass_ratio_guess : float
        Start value of ``mu / ms`` [-].
    acquisition_filter_hz : float, optional
        Cut-off [Hz] of the recorder's own (causal, 4th-order Butterworth) anti-aliasing
        filter, if known: the history fit then passes the model through it too, so that
        its phase lag and attenuation are not mistaken for the car's. Default: none.
    flights : {"exclude", "ignore"}
        ``"exclude"`` (default): a run where an axle's wheel left the road is left out
        of that axle's fit. ``"ignore"``: every run is fitted, for records known to come
        from a tyre glued to the road (the linear model itself).

    Returns
    -------
    RideFit
        Runs where an axle's wheel left the road
        (:attr:`AxleRun.flights`) are left out of that axle's fit and listed, with the
        reason, in :attr:`AxleFit.excluded`; an axle left with fewer than two runs is
        not fitted, and :attr:`RideFit.unfitted` says why.
    """
    if model not in MODELS:
        raise ParameterError(f"`model`: must be one of {', '.join(MODELS)}, got {model!r}")
    if flights not in ("exclude", "ignore"):
        raise ParameterError(f"`flights`: must be 'exclude' or 'ignore', got {flights!r}")
    runs = list(runs)
    if len(runs) < 2:
        raise ParameterError(f"`runs`: a fit needs runs at two or more speeds, got {len(runs)}")
    cutoff_hz = v.positive_scalar("cutoff_hz", cutoff_hz)
    v.positive_scalar("mass_ratio_guess", mass_ratio_guess)
    if acquisition_filter_hz is not None:
        acquisition_filter_hz = v.positive_scalar("acquisition_filter_hz",
                                                  acquisition_filter_hz)
    fits = {}
    unfitted: dict[str, str] = {}
    for axle in ride.AXLES:
        every = [r for r in runs if axle in r.axles]
        if not every:
            continue
        # which runs the wheel flew in: from the analysis's mass-ratio guess, then again
        # with the fitted car's (the contact force depends on it)
        found = [r.axles[axle].flights for r in every]
        if flights == "ignore":  # every run in the fit
            fit = _fit_axle(axle, every, [()] * len(every), bump, model, cutoff_hz,
                            sample_rate, mass_ratio_guess, acquisition_filter_hz)
        for _ in range(3 if flights == "exclude" else 0):
            try:
                fit = _fit_axle(axle, every, found, bump, model, cutoff_hz, sample_rate,
                                mass_ratio_guess, acquisition_filter_hz)
            except _TooFewOnTheRoad as exc:
                fit = None
                unfitted[axle] = str(exc)
                break
            if model != "quarter-car":
                break
            mu = fit.values["mass_ratio"]
            again = [tuple(ride.detect_flights(r.axles[axle].time, r.axles[axle].body,
                                               r.axles[axle].axle, mu)) for r in every]
            same = [bool(f) for f in again] == [bool(f) for f in found]
            found = again
            if same:
                break
        if fit is not None:
            fits[axle] = dataclasses.replace(fit, excluded=_excluded(axle, every, found)
                                             if flights == "exclude" else [], flights=found)
    if not fits:
        raise ParameterError("`runs`: no axle can be fitted: " + "; ".join(
            f"{k}: {why}" for k, why in unfitted.items()))
    return RideFit(runs, bump, cutoff_hz, fits, acquisition_filter_hz, unfitted)
