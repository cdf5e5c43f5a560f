"""Section 3.5 of the reference study in the report: a car's ride over a speed bump.

Records of two quarter cars with the reference's frequencies and damping ratios on tyres
glued to the road (``make_ride_data.main(physics="glued")``: the fitted model is the
cars behind them), over the trapezoidal hump, with noise and the recorder's
anti-aliasing filter, go through the pipeline of :mod:`suspension_ctrl.measurements.ride_fit`;
the fitted models are compared with the generating ones, and the reference's own way of
reading modes (peak spacing, the spectrum) and of computing peaks (RK4 at ``tp / 10``)
is shown beside the exact one. Then the shipped example records
(``suspension_ctrl/data/ride/``: the half car on disc tyres that can leave the road):
flights detected, runs left out, the envelope modelled. Used by :mod:`suspension_ctrl.report`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl.data import example_path
from suspension_ctrl.measurements.ride import read_ride_csv
from suspension_ctrl.measurements.ride_fit import analyse_run, fit_histories, fit_ride, model_peaks
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.roads.profiles import TrapezoidBump

if TYPE_CHECKING:
    from suspension_ctrl.report.document import Report

EXAMPLE = example_path("ride")
NAMES = ("body_frequency_hz", "damping_ratio", "wheel_hop_frequency_hz", "mass_ratio")
LABELS = {"body_frequency_hz": "body frequency fn1 [Hz]",
          "damping_ratio": "damping ratio zeta [-]",
          "wheel_hop_frequency_hz": "wheel-hop frequency [Hz]",
          "mass_ratio": "mass ratio mu/ms [-]"}


def _script() -> Any:
    from suspension_ctrl.data import make_ride_data

    return make_ride_data


def _pm(value: float, stderr: float) -> str:
    """``value ± stderr`` with two significant digits of the error (at least 4 decimals)."""
    if not math.isfinite(stderr):
        return f"{value:.4f} (held)"
    digits = 4 if stderr <= 0 else max(4, 1 - math.floor(math.log10(stderr)))
    return f"{value:.{digits}f} ± {stderr:.{digits}f}"


def rk4_peaks(car: QuarterCar, bump: TrapezoidBump, speed: float) -> tuple[float, float]:
    """Peak body and axle accelerations by the reference's method [m/s^2].

    Fixed-step RK4 with step ``tp / 10`` (``tp`` the passage's duration), the road
    linear between the steps' samples, run for ten body periods; peaks read off the
    samples.
    """
    a, b, c, d = car.matrices()
    tp = float(bump.duration(speed))
    h = tp / 10.0
    n = int(math.ceil(10.0 * 2 * math.pi / car.bounce_wn / h))
    t = np.arange(n + 1) * h

    def road(tt: float) -> float:
        return float(bump.displacement(np.array([tt]), speed)[0][0])

    def f(tt: float, x: np.ndarray) -> np.ndarray:
        return a @ x + b[:, 0] * road(tt)

    x = np.zeros(4)
    acc = np.zeros((n + 1, 2))
    rows = [2, 5]  # xs_ddot, xu_ddot
    for i in range(n + 1):
        y = road(t[i])
        acc[i] = c[rows] @ x + d[rows, 0] * y
        if i == n:
            break
        k1 = f(t[i], x)
        k2 = f(t[i] + h / 2, x + h / 2 * k1)
        k3 = f(t[i] + h / 2, x + h / 2 * k2)
        k4 = f(t[i] + h, x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return float(np.abs(acc[:, 0]).max()), float(np.abs(acc[:, 1]).max())


def section_ride(rep: Report) -> None:
    """Figures 3.19-3.20 from the example records, the fits and the reference's methods."""
    import shutil
    import tempfile
    from pathlib import Path

    from suspension_ctrl.report.document import pyplot

    plt = pyplot()
    mk = _script()
    rep.add("## 10. A car over a speed bump: measured ride (section 3.5, figures "
            "3.19-3.20)\n")
    glued_dir = Path(tempfile.mkdtemp(prefix="glued_ride_"))
    files = mk.main(glued_dir, physics="glued")
    bump = mk.BUMP
    rep.add(
        "The reference drove a car over a trapezoidal hump 0.45 m long and 0.06 m high at "
        "4-30 km/h, with accelerometers on the body and the axles (1 kHz, 50 Hz low-pass) "
        "and a pulse speedometer. It read the body (\"pitch\") frequencies off the peak "
        "spacing (1.4 Hz front, 1.7 Hz rear), the wheel hop off the spectrum (11 and "
        "15 Hz), and found the damping ratios (about 0.33 and 0.3) by matching the "
        "quarter car's peak accelerations. The records are not available. To test the "
        "pipeline against known answers, `make_ride_data.main(physics=\"glued\")` makes "
        f"{len(files)} runs ({', '.join(p.stem.split('_')[1] for p in files)}) from two "
        "quarter cars with those numbers on tyres glued to the road, the very model the "
        "fit uses: the exact response to the hump (`suspension_ctrl.engine.response`), with "
        f"accelerometer noise ({mk.NOISE['body']} m/s^2 body, {mk.NOISE['axle']} m/s^2 "
        "axle), offsets, the recorder's causal 4th-order 50 Hz Butterworth, rounding to "
        "0.1 mm/s^2, and 55 pulses/m.\n\n"
        "`suspension-ctrl fit-ride RECORDS.csv --bump trapezoid:0.45:0.06 "
        "--pulses-per-metre 55` takes each run's speed from the pulses, low-passes every "
        "channel at 50 Hz with zero phase, finds each axle's arrival, reads the peaks, "
        "estimates the body mode from the free response (damped-sinusoid fit, and peak "
        "spacing beside it) and the wheel hop from the axle's free response (two-mode fit, "
        "and its spectrum), then fits the quarter car in three passes: the damping ratio "
        "alone on the peaks with the frequencies from the measured modes (the reference's "
        "way), every parameter on the peaks, and every parameter on the time histories "
        "(each run with its own time offset). The model's peaks are exact; its histories "
        "are exact at the sample times and filtered like the records."
    )
    records = [read_ride_csv(p) for p in files]
    shutil.rmtree(glued_dir, ignore_errors=True)
    runs = [analyse_run(r, bump, pulses_per_metre=mk.PULSES_PER_METRE) for r in records]
    # these records come from tyres glued to the road: their "flights" are the pull a
    # glued tyre exerts, which is the fitted model's too
    fit = fit_ride(runs, bump, acquisition_filter_hz=mk.ANTI_ALIAS_HZ, flights="ignore")
    # the same passes 1-2 (they do not see the recorder's filter), pass 3 without it
    plain = {}
    for axle, f in fit.axles.items():
        have = [(s, a) for s, a in zip(f.speeds, f.runs, strict=True)]
        start = np.array([f.peaks.values[k] for k in NAMES])
        _, plain[axle] = fit_histories(have, bump, "quarter-car", start, fit.cutoff_hz,
                                        f.sample_rate)
    speed_err = max(abs(r.speed / (float(p.stem.split("_")[1][:-3]) / 3.6) - 1)
                    for r, p in zip(runs, files, strict=True))
    rep.add(f"Speeds from the pulses are within {100 * speed_err:.3f} % of the nominal ones.")

    for axle in ("front", "rear"):
        true = mk.AXLES[axle]
        truth = [true["body_frequency"], true["zeta"], true["wheel_hop_frequency"],
                 true["mass_ratio"]]
        f = fit.axles[axle]
        rows = [f"**{axle.capitalize()} axle.** Fitted parameters (quarter car) against "
                "the generating ones; standard errors from the Jacobian, inflated for the "
                "low-passed noise:\n",
                "| parameter | generating | damping first | peaks | histories | histories, "
                "recorder's filter modelled |", "|---|---|---|---|---|---|"]
        for name, tv in zip(NAMES, truth, strict=True):
            cells = []
            for p in (f.damping_first, f.peaks, plain[axle], f.histories):
                val, se = p.values[name], p.stderr.get(name, float("nan"))
                cells.append(_pm(val, se))
            rows.append(f"| {LABELS[name]} | {tv:g} | " + " | ".join(cells) + " |")
        rep.add("\n".join(rows))
        modes = QuarterCar.from_frequencies(**true).modes()
        m = f.modal
        damped = modes["wheel_hop"]["fn"] * math.sqrt(1 - modes["wheel_hop"]["zeta"] ** 2)
        rep.add(
            "| mode | exact (generating car) | damped-sinusoid fit | peak spacing | "
            "spectrum |\n|---|---|---|---|---|\n"
            f"| body frequency [Hz] | {modes['bounce']['fn']:.4f} | "
            f"{m['body_frequency_hz']:.4f} ± {m['body_frequency_hz_stderr']:.4f} | "
            f"{m['peak_spacing_frequency_hz']:.4f} ± "
            f"{m['peak_spacing_frequency_hz_stderr']:.4f} | |\n"
            f"| body damping ratio | {modes['bounce']['zeta']:.4f} | "
            f"{m['body_damping_ratio']:.4f} ± {m['body_damping_ratio_stderr']:.4f} | "
            f"{m['peak_spacing_damping_ratio']:.4f} ± "
            f"{m['peak_spacing_damping_ratio_stderr']:.4f} | |\n"
            f"| wheel-hop frequency [Hz] | {modes['wheel_hop']['fn']:.3f} (damped "
            f"{damped:.3f}) | {m['wheel_hop_frequency_hz']:.3f} ± "
            f"{m['wheel_hop_frequency_hz_stderr']:.3f} | | "
            f"{m['wheel_hop_spectral_peak_hz']:.3f} ± "
            f"{m['wheel_hop_spectral_peak_hz_stderr']:.3f} |\n"
            f"| wheel-hop damping ratio | {modes['wheel_hop']['zeta']:.4f} | "
            f"{m['wheel_hop_damping_ratio']:.4f} ± {m['wheel_hop_damping_ratio_stderr']:.4f}"
            " | | |"
        )
        axes = f.plot_histories()
        fig = axes.flat[0].figure
        fig.suptitle(f"{axle} axle: measured and fitted accelerations (fig. 3.19)",
                     fontsize=10)
        rep.figure(fig, f"fig3_19_ride_histories_{axle}",
                   f"Fig. 3.19 ({axle}): body and axle accelerations at three speeds, the "
                   "record low-passed at 50 Hz (grey) and the fitted quarter car (dashed); "
                   "the shaded span is the passage over the hump.")

    fig, axs = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    for ax, axle in zip(axs, ("front", "rear"), strict=True):
        fit.axles[axle].plot_peaks(ax)
    rep.figure(fig, "fig3_20_ride_peaks",
               "Fig. 3.20: peak body and axle accelerations over wn1^2 h against the frequency "
               "ratio r = w/wn1 (w = 2 pi v / L, wn1 the fitted bounce frequency): the runs "
               "(points) and the fitted quarter car's exact peaks (lines).")
    spans = {a: fit.axles[a].valid_ratio_range() for a in ("front", "rear")}
    errs = {a: fit.axles[a].fitted_peaks / fit.axles[a].measured_peaks - 1
            for a in ("front", "rear")}
    rep.add(
        "Where the model holds: the fitted car's exact peaks are within 5 % of every "
        "measured peak over r = " + "; ".join(
            f"{a} {s[0]:.2f}-{s[1]:.2f}" if s else f"{a}: nowhere" for a, s in spans.items())
        + " (largest differences: " + ", ".join(
            f"{a} body {100 * np.abs(e[:, 0]).max():.1f} %, axle "
            f"{100 * np.abs(e[:, 1]).max():.1f} %" for a, e in errs.items())
        + "). These records come from the model itself, so this range is the whole test "
        "range and the differences are the pipeline's: the axle's peaks lose up to 3 % to "
        "the 50 Hz low-pass, which the exact peaks do not have. With a real car the range "
        "is where the quarter car stops describing it (pitch coupling of the axles, tyre "
        "enveloping of a short hump, the damper's non-linearity)."
    )

    # the reference's methods beside the exact ones
    front = QuarterCar.from_frequencies(**mk.AXLES["front"])
    speeds = fit.axles["front"].speeds
    rk4 = np.array([rk4_peaks(front, bump, s) for s in speeds])
    true_pk = model_peaks([mk.AXLES["front"][k] for k in ("body_frequency", "zeta",
                                                          "wheel_hop_frequency",
                                                          "mass_ratio")], bump, speeds)
    rk_err = rk4 / true_pk - 1
    stable = np.all(np.abs(rk_err) < 10.0, axis=1)
    hop = front.modes()["wheel_hop"]
    lam_h = hop["wn"] * bump.duration(speeds) / 10.0  # |lambda| h of the wheel hop
    rows = ["| speed [km/h] | step [ms] | exact body [m/s^2] | RK4 tp/10 body | exact axle | "
            "RK4 tp/10 axle |", "|---|---|---|---|---|---|"]
    for s, e, r, ok, lh in zip(speeds, true_pk, rk4, stable, lam_h, strict=True):
        step = 1e3 * float(bump.duration(s)) / 10
        if ok:
            rows.append(f"| {3.6 * s:.1f} | {step:.1f} | {e[0]:.3f} | {r[0]:.3f} | "
                        f"{e[1]:.2f} | {r[1]:.2f} |")
        else:
            rows.append(f"| {3.6 * s:.1f} | {step:.1f} | {e[0]:.3f} | unstable | {e[1]:.2f} "
                        f"| unstable (wheel hop: lambda h = {lh:.2f} in magnitude) |")
    worst = np.abs(rk_err[stable]).max(axis=0) if np.any(stable) else np.full(2, np.nan)
    slow = ", ".join(f"{3.6 * s:.0f}" for s in speeds[~stable])
    rep.add(
        "The reference's own method, fixed-step RK4 with a step of a tenth of the passage "
        "and peaks read off the samples, on the generating front car:\n\n" + "\n".join(rows)
        + "\n\n" + (f"At {slow} km/h the step puts the wheel hop (zeta {hop['zeta']:.2f}) "
                    "outside RK4's stability region (which reaches |lambda h| = 2.83 on the "
                    "imaginary axis and less at this damping's angle): the solution grows "
                    "without bound. " if slow else "")
        + f"Where it is stable, RK4 at tp/10 is off the exact peak by up to "
        f"{100 * worst[0]:.1f} % (body) and {100 * worst[1]:.1f} % (axle); a damping ratio "
        "matched to such peaks inherits that error. The exact fit's peaks match the runs to "
        f"{100 * np.abs(errs['front'][:, 0]).max():.1f} % (body)."
    )

    fm, rm = fit.axles["front"].modal, fit.axles["rear"].modal
    modes_f = QuarterCar.from_frequencies(**mk.AXLES["front"]).modes()
    modes_r = QuarterCar.from_frequencies(**mk.AXLES["rear"]).modes()
    rep.claim(
        section="3.5", claim="body (pitch) frequencies from peak spacing: 1.4 Hz front, "
        "1.7 Hz rear", reference="1.4, 1.7 Hz",
        exact=f"cars with fn1 = 1.4, 1.7 Hz have exact body modes "
        f"{modes_f['bounce']['fn']:.3f}, {modes_r['bounce']['fn']:.3f} Hz; peak spacing "
        f"reads {fm['peak_spacing_frequency_hz']:.3f}, {rm['peak_spacing_frequency_hz']:.3f}"
        f" Hz, the damped-sinusoid fit {fm['body_frequency_hz']:.4f}, "
        f"{rm['body_frequency_hz']:.4f} Hz",
        verdict="confirmed to 3 %; the mode is not the bounce estimate eq. 3.19")
    rep.claim(
        section="3.5", claim="wheel hop from the spectrum: about 11 Hz front, 15 Hz rear",
        reference="11, 15 Hz",
        exact=f"the spectral peak is the damped frequency: {fm['wheel_hop_spectral_peak_hz']:.2f}"
        f", {rm['wheel_hop_spectral_peak_hz']:.2f} Hz for cars whose wheel-hop estimate "
        "(eq. 3.21) is 11, 15 Hz (exact modes "
        f"{modes_f['wheel_hop']['fn']:.2f}, {modes_r['wheel_hop']['fn']:.2f} Hz, zeta "
        f"{modes_f['wheel_hop']['zeta']:.2f}, {modes_r['wheel_hop']['zeta']:.2f})",
        verdict="the spectrum reads low by sqrt(1 - zeta^2) and the input's shape")
    fp, rp = fit.axles["front"].peaks.values, fit.axles["rear"].peaks.values
    fd, rd = fit.axles["front"].damping_first.values, fit.axles["rear"].damping_first.values
    rep.claim(
        section="3.5", claim="damping ratios by matching the quarter car's peak "
        "accelerations: about 0.33 front, 0.3 rear", reference="0.33, 0.3",
        exact=f"from records of cars with 0.33, 0.30: every parameter on the peaks "
        f"{fp['damping_ratio']:.3f}, {rp['damping_ratio']:.3f}; the damping ratio alone "
        f"with the measured modes and mu/ms guessed 0.1 {fd['damping_ratio']:.3f}, "
        f"{rd['damping_ratio']:.3f}; on the histories "
        f"{fit.axles['front'].values['damping_ratio']:.4f}, "
        f"{fit.axles['rear'].values['damping_ratio']:.4f}. The bounce mode's own damping "
        f"is {modes_f['bounce']['zeta']:.3f}, {modes_r['bounce']['zeta']:.3f}",
        verdict="method confirmed; zeta = cs/(2 sqrt(ms ks)) is not the mode's damping")
    _real_wheel(rep, mk)


def _real_wheel(rep: Report, mk: Any) -> None:
    """The shipped records: a half car whose disc tyres envelop the hump and leave the road."""
    import dataclasses

    from suspension_ctrl.errors import ParameterError, SimulationError
    from suspension_ctrl.measurements.ride_fit import FIT_ROAD_RTOL
    from suspension_ctrl.roads.envelope import effective_road

    files = sorted(EXAMPLE.glob("ride_*kmh.csv"))
    rep.add("### 10.1 Records of a real wheel: it envelops the hump and leaves the road\n")
    if len(files) < 2:
        rep.add("The example ride records are missing (run "
                "`python -m suspension_ctrl.data.make_ride_data`).")
        return
    disc = effective_road(mk.BUMP, mk.TYRE, rtol=FIT_ROAD_RTOL).profile
    runs = [analyse_run(read_ride_csv(p), disc, pulses_per_metre=mk.PULSES_PER_METRE)
            for p in files]
    fit = fit_ride(runs, disc, acquisition_filter_hz=mk.ANTI_ALIAS_HZ)
    rep.add(
        "The shipped records (`suspension_ctrl/data/ride/`) come from the physics a real "
        "car has: the half car whose axles are the two quarter cars above (dynamic index "
        "1), on tyres that are rigid discs of radius 0.3 m (the wheel centre follows the "
        "disc's effective road, `suspension_ctrl.roads.envelope`) and that push but never "
        "pull (`contact=\"unilateral\"`, g = 9.81 m/s^2; every lift-off and landing an "
        "event of the exact hybrid run), then the same noise, offsets, recorder filter and "
        "rounding. `fit-ride ... --tyre disc:0.3` drives the fitted quarter car by the "
        "same effective road, and finds where each wheel flew from its two accelerometers: "
        "the vertical momentum of the body above the axle and the wheel gives the contact "
        "force, `ms ((1 + mu/ms) g + a_body + (mu/ms) a_axle)`; below a tenth of the "
        "static load for 5 ms or more is a flight (detected with the fitted car's mass "
        "ratio). A tyre glued to the road cannot describe those runs, so they are left "
        "out of the axle's fit, with the reason:\n")
    rows = ["| run | front: flew | front airborne [ms] | rear: flew | rear airborne [ms] |",
            "|---|---|---|---|---|"]
    front, rear = fit.axles.get("front"), fit.axles.get("rear")
    for i, (p, r) in enumerate(zip(files, runs, strict=True)):
        cells = []
        for axle, f in (("front", front), ("rear", rear)):
            fl = f.flights[i] if f is not None else r.axles[axle].flights
            cells += ["yes" if fl else "no", f"{1e3 * sum(b - a for a, b in fl):.0f}"]
        rows.append(f"| {p.stem.split('_')[1]} | " + " | ".join(cells) + " |")
    rep.add("\n".join(rows))
    text = []
    if front is not None:
        truth = [mk.AXLES["front"][k] for k in ("body_frequency", "zeta",
                                                 "wheel_hop_frequency", "mass_ratio")]
        vals = ", ".join(
            f"{LABELS[k].split(' [')[0]} {_pm(front.values[k], front.histories.stderr[k])} "
            f"(generating {t:g})" for k, t in zip(NAMES, truth, strict=True))
        text.append(f"The front axle is fitted from the {len(front.speeds)} runs whose "
                    f"wheel stayed on the road: {vals}.")
    for axle, why in fit.unfitted.items():
        text.append(f"The {axle} axle is not fitted: {why.split('. Left out')[0]}.")
    ignored = {}
    for axle in ("front", "rear"):
        only = [dataclasses.replace(r, axles={axle: r.axles[axle]}) for r in runs]
        try:
            ignored[axle] = fit_ride(only, disc, acquisition_filter_hz=mk.ANTI_ALIAS_HZ,
                                     flights="ignore").axles[axle]
        except (ParameterError, SimulationError) as exc:
            ignored[axle] = str(exc).split(";")[0]
    for axle, f in ignored.items():
        if isinstance(f, str):
            text.append(f"Fitting every run as if the {axle} tyre stayed on the road fails: "
                        f"{f}.")
        else:
            err = np.abs(f.fitted_peaks / f.measured_peaks - 1).max()
            text.append(
                f"Fitting every run as if the {axle} tyre stayed on the road gives zeta "
                f"{f.values['damping_ratio']:.3f}, wheel hop "
                f"{f.values['wheel_hop_frequency_hz']:.2f} Hz and mu/ms "
                f"{f.values['mass_ratio']:.4f} (generating 0.33, 11 Hz, 0.114), an rms "
                f"residual of {f.histories.rms_residual:.2f} m/s^2 and peaks off by up to "
                f"{100 * err:.0f} %: the flights go into the parameters.")
    rep.add(" ".join(text))
