"""Section 11 of the report: the half car over the hump of section 3.5.

The reference study treats the car of its hump experiment as two independent quarter
cars, front and rear. Here the two quarter cars of the example records
(:data:`suspension_ctrl.data.make_ride_data.AXLES`) become the axles of one
:class:`~suspension_ctrl.models.half_car.HalfCar` (sprung masses ``m b / (a + b)`` and
``m a / (a + b)``, wheelbase 2.6 m) with a realistic pitch inertia, and its exact peaks
over the hump are set beside the quarter cars'. The differences come from the pitch
coupling of the axles (dynamic index below 1) and from the wheelbase filter: the rear
wheel repeats the front's input ``(a + b) / V`` later, so each body mode sees
``1 + r e^{-s L / V}`` (``r`` the mode's rear-to-front participation, +1 for pure bounce
and -1 for pure pitch). Used by :mod:`suspension_ctrl.report`.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl.data import make_ride_data as mk
from suspension_ctrl.engine.response import peaks_over_speed
from suspension_ctrl.engine.segmented import SegmentedSolution
from suspension_ctrl.models.half_car import HC_MODES, Axle, HalfCar
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.roads.profiles import VersedSineBump

if TYPE_CHECKING:
    from suspension_ctrl.report.document import Report

#: Pitch inertia of the example car, ``Iy = DYNAMIC_INDEX m a b``.
DYNAMIC_INDEX = 0.9
#: The sweep [km/h] (0.1 km/h apart) and the reference's speeds.
SWEEP_KMH = np.round(np.linspace(4.0, 30.0, 261), 10)
REFERENCE_KMH = mk.SPEEDS_KMH
TRAPEZOID = mk.BUMP
VERSED_SINE = VersedSineBump(height=TRAPEZOID.height, length=TRAPEZOID.length)
BODY_MODES = ("bounce", "pitch")


def quarter_cars() -> tuple[QuarterCar, QuarterCar]:
    """The example's front and rear quarter cars (``make_ride_data.AXLES``)."""
    return (QuarterCar.from_frequencies(**mk.AXLES["front"]),
            QuarterCar.from_frequencies(**mk.AXLES["rear"]))


def _axle(q: QuarterCar, distance: float) -> Axle:
    return Axle(distance, q.unsprung_mass, q.suspension_stiffness, q.suspension_damping,
                q.tyre_stiffness)


def half_car(dynamic_index: float = DYNAMIC_INDEX, *, symmetric: bool = False) -> HalfCar:
    """The half car whose two independent quarter cars are the example's.

    ``m`` is the sum of the two sprung masses and ``a``, ``b`` split the wheelbase so
    that ``m b / (a + b)`` and ``m a / (a + b)`` are the front and rear sprung masses;
    ``Iy = dynamic_index m a b``. ``symmetric``: both axles the front's, ``a = b``
    (pure bounce and pitch modes, for the wheelbase filter in its clean form).
    """
    front, rear = quarter_cars()
    if symmetric:
        rear = front
    m = front.sprung_mass + rear.sprung_mass
    b = mk.WHEELBASE * front.sprung_mass / m
    a = mk.WHEELBASE - b
    return HalfCar(m, dynamic_index * m * a * b, _axle(front, a), _axle(rear, b))


def body_modes(car: HalfCar) -> dict[str, dict[str, Any]]:
    """Bounce and pitch of ``car``: pole, damped frequency and participation ratio.

    ``r`` is the rear wheel's modal input over the front's (left eigenvector times the
    road columns of ``B``): +1 for a pure bounce mode, -1 for a pure pitch mode.
    ``index`` is the pole's position in ``numpy.linalg.eig`` of the model's ``A``.
    """
    a, b, _, _ = car.model().road_matrices()
    lam, vec = np.linalg.eig(a)
    vinv = np.linalg.inv(vec)
    modes = car.modes()
    out = {}
    for name in BODY_MODES:
        pole = complex(modes[name]["poles"][0])
        i = int(np.argmin(np.abs(lam - pole)))
        wf, wr = vinv[i] @ b[:, 0], vinv[i] @ b[:, 1]
        out[name] = {"pole": complex(lam[i]), "fd": float(lam[i].imag / (2 * math.pi)),
                     "r": complex(wr / wf), "index": i, "vec": vec[:, i], "vinv": vinv[i]}
    return out


def filter_speeds(car: HalfCar, lo_kmh: float = SWEEP_KMH[0],
                  hi_kmh: float = SWEEP_KMH[-1]) -> dict[str, np.ndarray]:
    """Wheelbase-filter speeds [km/h] in ``[lo_kmh, hi_kmh]`` from the exact body modes.

    ``L / V`` a whole number of damped periods ``2 pi / Im(lambda)`` of the pitch mode:
    the rear input is in phase with the front's, pitch cancelled (``pitch_cancelled``);
    a half-integer number of bounce periods: bounce cancelled (``bounce_cancelled``);
    and the speeds where each mode is excited most (``bounce_excited``: whole bounce
    periods, ``pitch_excited``: half-integer pitch periods).
    """
    modes = body_modes(car)
    wb = car.wheelbase

    def speeds(fd: float, offset: float) -> np.ndarray:
        n = np.arange(1, 200) - offset
        v = 3.6 * wb * fd / n
        return np.sort(v[(v >= lo_kmh) & (v <= hi_kmh)])

    fb, fp = modes["bounce"]["fd"], modes["pitch"]["fd"]
    return {"bounce_excited": speeds(fb, 0.0), "bounce_cancelled": speeds(fb, 0.5),
            "pitch_excited": speeds(fp, 0.5), "pitch_cancelled": speeds(fp, 0.0)}


def residual_modes(car: HalfCar, road: object,
                   speeds_ms: np.ndarray) -> dict[str, dict[str, np.ndarray]]:
    """The body modes left once the rear wheel has left ``road``, and the filter.

    For each body mode (``bounce``, ``pitch``): ``both``, the modal coordinate of the
    exact state when the rear wheel leaves (``numpy.linalg.eig`` basis of ``A``);
    ``front``, that of the front wheel alone (the same car with the rear road input
    removed) when it leaves; ``gain``, ``|both / front|``; ``filter``, the wheelbase
    filter ``|e^(lambda tau) + r|`` (``tau = (a + b) / V``) that ``gain`` must equal;
    ``amplitude``, the mode's ``z`` [m] (bounce) or ``theta`` [rad] (pitch) amplitude.
    """
    from suspension_ctrl.models.contract import Model

    model = car.model()
    a, b, c, d = model.road_matrices()
    one = Model(a, b[:, :1], c, d[:, :1], inputs=model.inputs[:1], outputs=model.outputs,
                wheel_positions=(0.0,), states=model.states, name="half-car, front wheel")
    x_both = SegmentedSolution(model, road, speeds_ms).x0[:, -1].astype(complex)
    x_front = SegmentedSolution(one, road, speeds_ms).x0[:, -1].astype(complex)
    tau = car.wheelbase / np.asarray(speeds_ms, float)
    coord = {"bounce": 0, "pitch": 2}  # z and theta in HC_STATES
    out = {}
    for name, md in body_modes(car).items():
        zb, zf = x_both @ md["vinv"], x_front @ md["vinv"]
        out[name] = {"both": zb, "front": zf, "gain": np.abs(zb / zf),
                     "filter": np.abs(np.exp(md["pole"] * tau) + md["r"]),
                     "amplitude": 2 * np.abs(zb * md["vec"][coord[name]])}
    return out


def _minima(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    i = np.flatnonzero((y[1:-1] < y[:-2]) & (y[1:-1] < y[2:])) + 1
    return x[i]


def _nearest(found: np.ndarray, target: float) -> float:
    return float(found[np.argmin(np.abs(found - target))]) if found.size else math.nan


def _point_motion(car: HalfCar, mode: dict[str, Any]) -> tuple[float, float]:
    """|z + a theta|, |z - b theta| of a mode shape."""
    z, th = mode["shape"]["z"], mode["shape"]["theta"]
    return abs(z + car.front.distance * th), abs(z - car.rear.distance * th)


def section_half_car(rep: Report) -> None:
    """The half car over the hump beside the reference's two quarter cars."""
    from suspension_ctrl.report.document import pyplot

    plt = pyplot()
    qf, qr = quarter_cars()
    car, car1 = half_car(), half_car(1.0)
    a, b, m = car.front.distance, car.rear.distance, car.sprung_mass
    rep.add("## 11. The half car over the hump (section 3.5)\n")
    rep.add(
        "The reference reduced its car to two independent quarter cars, front and rear. "
        "Here the two quarter cars of section 10's example become the axles of one half "
        f"car (bounce, pitch and two wheels): body mass m = {m:.0f} kg, the centre of "
        f"mass a = {a:.3f} m behind the front axle and b = {b:.3f} m ahead of the rear "
        f"(a + b = {car.wheelbase:g} m), so that m b/(a+b) = {m * b / car.wheelbase:.0f} "
        f"kg and m a/(a+b) = {m * a / car.wheelbase:.0f} kg are the two quarter cars' "
        "sprung masses; each axle keeps its quarter car's unsprung mass, springs, damper "
        f"and tyre. The pitch inertia is taken from a dynamic index Iy/(m a b) = "
        f"{DYNAMIC_INDEX:g} (typical of passenger cars, 0.8-1.2): Iy = "
        f"{car.pitch_inertia:.0f} kg m^2. At dynamic index 1 (Iy = "
        f"{car1.pitch_inertia:.0f} kg m^2) the body points above the axles decouple and "
        "the half car is exactly the two quarter cars: that is the limit where the two "
        "pictures agree. Every number below is computed (`HalfCar.modes()`, "
        "`peaks_over_speed` over "
        f"{SWEEP_KMH.size} speeds from {SWEEP_KMH[0]:g} to {SWEEP_KMH[-1]:g} km/h at once)."
    )

    # modes ------------------------------------------------------------------------
    rows = ["| dynamic index | mode | exact fn [Hz] | exact zeta | estimate fn [Hz] | "
            "estimate zeta | fn error | zeta error | body motion front : rear |",
            "|---|---|---|---|---|---|---|---|---|"]
    for di, c in ((DYNAMIC_INDEX, car), (1.0, car1)):
        modes = c.modes()
        for name in HC_MODES:
            md = modes[name]
            pf, pr = _point_motion(c, md)
            big = max(pf, pr)
            motion = f"{pf / big:.2f} : {pr / big:.2f}" if name in BODY_MODES else ""
            rows.append(
                f"| {di:g} | {name.replace('_', ' ')} | {md['fn']:.4f} | {md['zeta']:.4f} | "
                f"{md['wn_estimate'] / (2 * math.pi):.4f} | {md['zeta_estimate']:.4f} | "
                f"{100 * md['wn_error']:+.1f} % | {100 * md['zeta_error']:+.1f} % | {motion} |")
    m1 = car1.modes()
    qfm, qrm = qf.modes(), qr.modes()
    dev1 = max(abs(m1["bounce"]["fn"] / qfm["bounce"]["fn"] - 1),
               abs(m1["pitch"]["fn"] / qrm["bounce"]["fn"] - 1),
               abs(m1["front_wheel_hop"]["fn"] / qfm["wheel_hop"]["fn"] - 1),
               abs(m1["rear_wheel_hop"]["fn"] / qrm["wheel_hop"]["fn"] - 1))
    bm = body_modes(car)
    rep.add(
        "Exact modes (eigenvalues of the model's A) beside the usual estimates (bounce "
        "sqrt((kf + kr)/m), pitch sqrt((kf a^2 + kr b^2)/Iy) with the ride rates k, "
        "wheel hop sqrt((ks + kt)/mu), each with its damper acting directly); the last "
        "column is the mode shape's body motion above the front and the rear axle:\n\n"
        + "\n".join(rows) + "\n\n"
        f"At dynamic index 1 the \"bounce\" and \"pitch\" modes are the front and rear "
        "quarter cars' body modes and the wheel hops are theirs (to "
        f"{dev1:.1e}). The example's rear is stiffer (1.7 Hz against 1.4 Hz), so even at "
        f"index {DYNAMIC_INDEX:g} the body modes stay mostly one axle each: the "
        "\"bounce\" mode moves the body mostly above the front axle and the \"pitch\" "
        "mode mostly above the rear. Their rear-to-front participation ratios (left "
        "eigenvector times the road columns of B: +1 would be pure bounce, -1 pure "
        f"pitch) are r = {abs(bm['bounce']['r']):.3f} at "
        f"{math.degrees(np.angle(bm['bounce']['r'])):.0f} deg (bounce) and "
        f"{abs(bm['pitch']['r']):.2f} at {math.degrees(np.angle(bm['pitch']['r'])):.0f} "
        "deg (pitch)."
    )

    # peaks over speed -------------------------------------------------------------
    v = SWEEP_KMH / 3.6
    body_out = ["body_acceleration", "pitch_acceleration", "front_body_acceleration",
                "rear_body_acceleration"]
    sweep: dict[str, dict[str, Any]] = {}
    for road_name, road in (("trapezoid", TRAPEZOID), ("versed sine", VERSED_SINE)):
        hc = peaks_over_speed(car, road, v, body_out)
        hc1 = peaks_over_speed(car1, road, v, ["front_body_acceleration",
                                                "rear_body_acceleration"])
        pf = peaks_over_speed(qf, road, v, ["body_acceleration"])["body_acceleration"]
        pr = peaks_over_speed(qr, road, v, ["body_acceleration"])["body_acceleration"]
        sweep[road_name] = {"hc": hc, "hc1": hc1, "qf": pf.peak, "qr": pr.peak}
    tr = sweep["trapezoid"]
    dfront = tr["hc"]["front_body_acceleration"].peak / tr["qf"] - 1
    drear = tr["hc"]["rear_body_acceleration"].peak / tr["qr"] - 1
    agree1 = max(
        float(np.abs(s["hc1"]["front_body_acceleration"].peak / s["qf"] - 1).max())
        for s in sweep.values())
    agree1 = max(agree1, *(float(np.abs(s["hc1"]["rear_body_acceleration"].peak / s["qr"]
                                          - 1).max()) for s in sweep.values()))

    ref_v = np.asarray(REFERENCE_KMH, float) / 3.6
    hc_ref = peaks_over_speed(car, TRAPEZOID, ref_v, body_out)
    qf_ref = peaks_over_speed(qf, TRAPEZOID, ref_v, ["body_acceleration"])
    qr_ref = peaks_over_speed(qr, TRAPEZOID, ref_v, ["body_acceleration"])
    rows = ["| speed [km/h] | front quarter car [m/s^2] | front half car | difference | "
            "rear quarter car | rear half car | difference | centre of mass | pitch "
            "[rad/s^2] |", "|---|---|---|---|---|---|---|---|---|"]
    for i, kmh in enumerate(REFERENCE_KMH):
        f_q = qf_ref["body_acceleration"].peak[i]
        r_q = qr_ref["body_acceleration"].peak[i]
        f_h = hc_ref["front_body_acceleration"].peak[i]
        r_h = hc_ref["rear_body_acceleration"].peak[i]
        rows.append(f"| {kmh:g} | {f_q:.3f} | {f_h:.3f} | {100 * (f_h / f_q - 1):+.1f} % | "
                    f"{r_q:.3f} | {r_h:.3f} | {100 * (r_h / r_q - 1):+.1f} % | "
                    f"{hc_ref['body_acceleration'].peak[i]:.3f} | "
                    f"{hc_ref['pitch_acceleration'].peak[i]:.3f} |")
    vs = sweep["versed sine"]
    vf = vs["hc"]["front_body_acceleration"].peak / vs["qf"] - 1
    vr = vs["hc"]["rear_body_acceleration"].peak / vs["qr"] - 1
    # the coupling: a force F at the front axle, body points' accelerations (times m/F)
    di = car.dynamic_index
    own, cross = 1 + a / (b * di), 1 / di - 1
    own_r = 1 + b / (a * di)
    rep.add(
        f"Exact peak body accelerations over the {TRAPEZOID.length:g} m x "
        f"{TRAPEZOID.height:g} m trapezoid at the reference's speeds: the two quarter "
        f"cars against the half car at dynamic index {DYNAMIC_INDEX:g} (body points "
        "above the axles), with its centre-of-mass and pitch accelerations:\n\n"
        + "\n".join(rows) + "\n\n"
        f"Over the whole sweep the half car's front peak differs from the front quarter "
        f"car's by {100 * dfront.min():+.1f} % to {100 * dfront.max():+.1f} % and the "
        f"rear by {100 * drear.min():+.1f} % to {100 * drear.max():+.1f} % (versed sine "
        f"of the same size: front {100 * vf.min():+.1f} % to {100 * vf.max():+.1f} %, "
        f"rear {100 * vr.min():+.1f} % to {100 * vr.max():+.1f} %). At dynamic index 1 "
        f"both peaks equal the quarter cars' to {agree1:.1e} (relative) on both roads, "
        "the check that the two pictures meet there.\n\n"
        "Why they differ. (1) Pitch coupling: a force F at the front axle gives the body "
        f"point above it m z_f''/F = -(1 + a/(b DI)) = {-own:.3f} and the point above "
        f"the rear m z_r''/F = 1/DI - 1 = {cross:+.3f}: {100 * cross / own:.1f} % of the "
        f"front's own (and {100 * cross / own_r:.1f} % the other way round), in the "
        "opposite direction, where the quarter cars have none. So the front wheel's "
        "passage already moves the rear of the body before the rear wheel arrives, and "
        "each axle's effective sprung mass is not its static share. (2) The wheelbase "
        f"filter: the rear wheel repeats the front's input tau = (a + b)/V later "
        f"({car.wheelbase / v[-1]:.2f}-{car.wheelbase / v[0]:.2f} s here), so a body mode "
        "with pole lambda is left with an amplitude proportional to "
        "1 + r e^(-lambda tau): for pure bounce (r = 1) the body input is 1 + e^(-s L/V), "
        "for pure pitch (r = -1) 1 - e^(-s L/V). When L/V is a whole number of periods "
        "bounce is excited and pitch cancelled; at a half-integer number the opposite. "
        "At index 1 the coupling vanishes and the delay no longer matters for the peaks "
        "above the axles: each axle's body point then only sees its own wheel."
    )

    # the wheelbase filter ---------------------------------------------------------
    fs = filter_speeds(car)
    res = residual_modes(car, TRAPEZOID, v)
    sym = half_car(symmetric=True)
    fs_sym = filter_speeds(sym)
    res_sym = residual_modes(sym, TRAPEZOID, v)
    sym_pk = peaks_over_speed(sym, TRAPEZOID, v, ["body_acceleration"])
    bms = body_modes(sym)
    identity = max(float(np.abs(r[k]["gain"] / r[k]["filter"] - 1).max())
                   for r in (res, res_sym) for k in BODY_MODES)
    tau = car.wheelbase / v
    before = {k: float(np.mean(tr["hc"][k].peak_time < tau)) for k in body_out}

    def pairs(predicted: np.ndarray, series: np.ndarray) -> str:
        found = _minima(SWEEP_KMH, series)
        return ", ".join(f"{p:.2f} ({_nearest(found, p):.1f})" for p in predicted) or "none"

    def fmt_speeds(x: np.ndarray) -> str:
        return ", ".join(f"{s:.2f}" for s in x) or "none in range"

    def span(x: np.ndarray) -> str:
        return f"{x.min():.2f}-{x.max():.2f}"

    rep.add(
        "The filter's speeds from the exact modes (damped frequencies Im(lambda)/2 pi: "
        f"bounce {bm['bounce']['fd']:.4f} Hz, pitch {bm['pitch']['fd']:.4f} Hz), "
        f"V = (a + b) f / n, in {SWEEP_KMH[0]:g}-{SWEEP_KMH[-1]:g} km/h:\n\n"
        "| | whole periods (n = 1, 2, ...) | half-integer periods (n = 1/2, 3/2, ...) |\n"
        "|---|---|---|\n"
        f"| bounce mode | excited: {fmt_speeds(fs['bounce_excited'])} km/h | cancelled: "
        f"{fmt_speeds(fs['bounce_cancelled'])} km/h |\n"
        f"| pitch mode | cancelled: {fmt_speeds(fs['pitch_cancelled'])} km/h | excited: "
        f"{fmt_speeds(fs['pitch_excited'])} km/h |\n\n"
        "The check on the exact solution: the state when the rear wheel leaves the hump, "
        "projected on each body mode, over the same projection for the front wheel alone "
        "(the car with its rear road input removed) when it leaves, is the filter "
        f"|e^(lambda tau) + r| to {identity:.0e} at every speed, for both modes and both "
        "cars below. For the example car that gain's minima lie at "
        f"{pairs(fs['bounce_cancelled'], res['bounce']['gain'])} km/h for bounce "
        f"(predicted, with the exact minimum nearest in brackets) and "
        f"{pairs(fs['pitch_cancelled'], res['pitch']['gain'])} km/h for pitch: the "
        "predicted speeds, shifted by the mode's decay over tau and by the phase of r. "
        f"But with |r| = {abs(bm['bounce']['r']):.2f} and {abs(bm['pitch']['r']):.1f} each "
        "body mode is driven mostly by one wheel and the other only modulates it (gain "
        f"{span(res['bounce']['gain'])} for bounce, {span(res['pitch']['gain'])} for "
        "pitch). And the peaks are not all after both wheels: the front body point's "
        "peak comes before the rear wheel reaches the hump at "
        f"{100 * before['front_body_acceleration']:.0f} % "
        "of the speeds (it feels the rear only through the pitch coupling), the rear "
        f"point's at {100 * before['rear_body_acceleration']:.0f} %, and the peak is "
        "within the passage or just after it, where the wheel hop adds to the body "
        "modes: the filter shapes the body's motion after the hump more than the peaks.\n\n"
        "The filter in its clean form needs true bounce and pitch modes: the same body on "
        f"two front axles (a = b = {sym.front.distance:g} m, dynamic index "
        f"{DYNAMIC_INDEX:g}) has r = {bms['bounce']['r'].real:+.3f} (bounce, "
        f"{bms['bounce']['fd']:.4f} Hz damped) and {bms['pitch']['r'].real:+.3f} (pitch, "
        f"{bms['pitch']['fd']:.4f} Hz). Its bounce gain 1 + e^(lambda tau) falls to "
        f"{res_sym['bounce']['gain'].min():.2f} near the bounce-cancelling speeds "
        f"{pairs(fs_sym['bounce_cancelled'], res_sym['bounce']['gain'])} km/h, where "
        "mostly pitch is left, and its pitch gain |e^(lambda tau) - 1| to "
        f"{res_sym['pitch']['gain'].min():.2f} near the "
        f"pitch-cancelling speeds {pairs(fs_sym['pitch_cancelled'], res_sym['pitch']['gain'])}"
        " km/h; not to zero, because with body damping ratios about "
        f"{sym.modes()['bounce']['zeta']:.2f} the front's contribution has decayed by "
        "e^(Re(lambda) tau) when the rear's arrives. In absolute terms (right panel of "
        "the figure) the body modes' accelerations after the hump are this gain times "
        "the single wheel's, which falls with speed, so the dips show as shoulders of "
        "the bounce part of the centre-of-mass acceleration near the bounce-cancelling "
        "speeds; the exact peak of the centre-of-mass acceleration after the hump, "
        "which includes the wheel hop at the moment the rear wheel leaves, shows none."
    )

    # figures ----------------------------------------------------------------------
    fig, axs = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained", sharey=True)
    for ax, axle, key, q in ((axs[0], "front", "front_body_acceleration", "qf"),
                             (axs[1], "rear", "rear_body_acceleration", "qr")):
        ax.plot(SWEEP_KMH, tr[q], "k-", lw=1.6, label=f"{axle} quarter car")
        ax.plot(SWEEP_KMH, tr["hc"][key].peak, "C0-", lw=1.4,
                label=f"half car, dynamic index {DYNAMIC_INDEX:g}")
        ax.plot(SWEEP_KMH, tr["hc1"][key].peak, "C1--", lw=1.2,
                label="half car, dynamic index 1")
        ax.plot(SWEEP_KMH, vs[q], "k:", lw=1.0, label=f"{axle} quarter car, versed sine")
        ax.plot(SWEEP_KMH, vs["hc"][key].peak, "C0:", lw=1.0,
                label=f"half car {DYNAMIC_INDEX:g}, versed sine")
        ax.plot(REFERENCE_KMH, hc_ref[key].peak, "C0o", ms=4)
        for j, s in enumerate(fs["pitch_cancelled"]):
            ax.axvline(s, color="C2", lw=0.8, ls="-.",
                       label="L/V = n pitch periods" if j == 0 else None)
        for j, s in enumerate(fs["bounce_cancelled"]):
            ax.axvline(s, color="C3", lw=0.8, ls=(0, (1, 2)),
                       label="L/V = n + 1/2 bounce periods" if j == 0 else None)
        ax.set_xlabel("speed [km/h]")
        ax.set_title(f"{axle}: body above the {axle} axle")
        ax.grid(alpha=0.3)
    axs[0].set_ylabel("peak body acceleration [m/s^2]")
    axs[0].legend(fontsize=7, loc="upper left")
    rep.figure(fig, "half_car_peaks",
               "Peak body acceleration against speed over the 0.45 m x 0.06 m trapezoid "
               "(solid; dotted: versed sine of the same size): the reference's independent "
               "quarter cars (black), the half car at dynamic index "
               f"{DYNAMIC_INDEX:g} (blue, dots at the reference's speeds) and at index 1 "
               "(orange dashed, on the quarter cars); vertical lines: the wheelbase "
               "filter's pitch-cancelling (green) and bounce-cancelling (red) speeds.")

    fig, axs = plt.subplots(1, 3, figsize=(13, 4.2), layout="constrained")
    for ax, r, f, title in ((axs[0], res, fs, f"example car (DI {DYNAMIC_INDEX:g})"),
                            (axs[1], res_sym, fs_sym, "both axles the front's, a = b")):
        for k, col in (("bounce", "C3"), ("pitch", "C2")):
            ax.plot(SWEEP_KMH, r[k]["filter"], f"{col}-", lw=1.4,
                    label=f"{k}: |exp(lambda tau) + r|")
            ax.plot(SWEEP_KMH[::6], r[k]["gain"][::6], f"{col}o", ms=3,
                    label=f"{k}: exact, both wheels / front alone")
        for s in f["bounce_cancelled"]:
            ax.axvline(s, color="C3", lw=0.8, ls=(0, (1, 2)))
        for s in f["pitch_cancelled"]:
            ax.axvline(s, color="C2", lw=0.8, ls="-.")
        ax.set_yscale("log")
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel("mode left after the hump / front wheel's alone [-]")
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=7)
    ax = axs[2]
    half = 0.5 * sym.wheelbase
    lam_b, lam_p = abs(bms["bounce"]["pole"]), abs(bms["pitch"]["pole"])
    ax.plot(SWEEP_KMH, lam_b**2 * res_sym["bounce"]["amplitude"], "C3-",
            label="bounce mode: centre of mass")
    ax.plot(SWEEP_KMH, lam_p**2 * half * res_sym["pitch"]["amplitude"], "C2-",
            label="pitch mode: x (a+b)/2")
    ax.plot(SWEEP_KMH, sym_pk["body_acceleration"].residual, "k--", lw=1.0,
            label="exact centre of mass after the hump (with wheel hop)")
    for s in fs_sym["bounce_cancelled"]:
        ax.axvline(s, color="C3", lw=0.8, ls=(0, (1, 2)))
    for s in fs_sym["pitch_cancelled"]:
        ax.axvline(s, color="C2", lw=0.8, ls="-.")
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("acceleration amplitude after the hump [m/s^2]")
    ax.set_title("a = b: body modes' accelerations after the hump", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    rep.figure(fig, "half_car_wheelbase_filter",
               "The wheelbase filter on the exact solution: each body mode's amplitude "
               "when the rear wheel leaves the trapezoid over the front wheel's alone "
               "(points) against |exp(lambda tau) + r| (lines), for the example car (left) "
               "and the same body on two front axles (middle); right: that car's bounce "
               "and pitch accelerations after the hump. Red dotted lines: L/V a "
               "half-integer number of bounce periods (bounce cancelled); green "
               "dash-dotted: a whole number of pitch periods (pitch cancelled).")

    rep.claim(
        section="3.5 (half car)",
        claim="the car over the hump treated as two independent quarter cars, front and "
        "rear", reference="two quarter cars",
        exact=f"a half car of the same axles at dynamic index {DYNAMIC_INDEX:g}: peak body "
        f"accelerations {100 * dfront.min():+.1f} % to {100 * dfront.max():+.1f} % (front), "
        f"{100 * drear.min():+.1f} % to {100 * drear.max():+.1f} % (rear) off the quarter "
        f"cars' over {SWEEP_KMH[0]:g}-{SWEEP_KMH[-1]:g} km/h; at index 1 equal to "
        f"{agree1:.0e}",
        verdict="exact at dynamic index 1; otherwise pitch coupling and the wheelbase "
        "filter",
        values={"dynamic_index": DYNAMIC_INDEX,
                "front_difference": [float(dfront.min()), float(dfront.max())],
                "rear_difference": [float(drear.min()), float(drear.max())],
                "agreement_at_index_1": agree1,
                "bounce_fd_hz": bm["bounce"]["fd"], "pitch_fd_hz": bm["pitch"]["fd"],
                **{f"{k}_kmh": [float(x) for x in s] for k, s in fs.items()}})
