"""The reference's hump experiment redone with a real wheel, for the report.

The report's half car (:func:`suspension_ctrl.report.half_car.half_car`) crosses the
0.45 m x 0.06 m trapezoidal hump at the reference's speeds, 4-30 km/h, with a point
contact, a rigid disc of radius 0.3 m and a contact patch 0.2 m long, each with the tyre
glued to the road (the linear model) and with a tyre that pushes but never pulls (the
exact hybrid run with unilateral contact). Used by :mod:`suspension_ctrl.report`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from suspension_ctrl.report.document import Report

TYRES = ("point", "disc:0.3", "patch:0.2")
KEYS = ("front_body_acceleration", "rear_body_acceleration", "front_wheel_acceleration",
        "rear_wheel_acceleration")


def experiment() -> dict[str, dict[str, np.ndarray]]:
    """Peaks [m/s^2], flights and airborne times [s] per tyre model and contact, per speed."""
    from suspension_ctrl.engine.response import peaks_over_speed
    from suspension_ctrl.hybrid.study import bump_response
    from suspension_ctrl.measurements.ride_fit import FIT_ROAD_RTOL
    from suspension_ctrl.report.half_car import REFERENCE_KMH, TRAPEZOID, half_car
    from suspension_ctrl.roads.envelope import effective_road, parse_tyre

    car = half_car()
    speeds = np.asarray(REFERENCE_KMH, float) / 3.6
    out: dict[str, dict[str, np.ndarray]] = {}
    for text in TYRES:
        tyre = parse_tyre(text)
        road = TRAPEZOID if tyre.kind == "point" else effective_road(
            TRAPEZOID, tyre, rtol=FIT_ROAD_RTOL).profile
        glued = peaks_over_speed(car, road, speeds, KEYS)
        out[f"{text}, glued"] = {k: np.asarray(glued[k].peak) for k in KEYS}
        runs = [bump_response(car, {}, road, float(s), contact="unilateral") for s in speeds]
        cols = {k: np.array([r.peaks[k] for r in runs]) for k in KEYS}
        for t in ("front_tyre", "rear_tyre"):
            cols[f"{t}_flights"] = np.array([r.flights[t].count for r in runs])
            cols[f"{t}_airborne"] = np.array([r.flights[t].airborne_time for r in runs])
        out[f"{text}, unilateral"] = cols
    return out


def section_contact(rep: Report) -> None:
    """Lift-off speed, airborne time and peaks with each tyre model, glued and not."""
    from suspension_ctrl.report.document import pyplot
    from suspension_ctrl.report.half_car import REFERENCE_KMH

    plt = pyplot()
    kmh = np.asarray(REFERENCE_KMH, float)
    res = experiment()
    rep.add("## 12. The hump with a real wheel: it envelops the bump and leaves the road\n")
    rep.add(
        "With a point-contact tyre glued to the road, the half car of section 11 crosses "
        "the 0.45 m x 0.06 m hump at the reference's 4-30 km/h with its tyres pulling on "
        "the road: the least total contact force falls below zero, which a tyre cannot "
        "give. Two facts are missing. A tyre pushes but never pulls: with `contact="
        "\"unilateral\"` the exact hybrid run lets each wheel leave the road when its "
        "total contact force (static load, the axle's unsprung mass and static share of "
        "the body times g = 9.81 m/s^2, plus the dynamic part) falls to zero, fly under "
        "gravity and the suspension, and land when it meets the road again, each event a "
        "root of the exact segment. And a tyre of finite size does not follow a short "
        "hump point by point: the wheel centre follows an effective road "
        "(`suspension_ctrl.roads.envelope`), here a rigid disc of radius 0.3 m rolling on "
        "the hump (exact from the geometry) and the mean over a contact patch 0.2 m long "
        "(an assumed length for such a tyre); each is sampled into a profile, linear "
        "between samples to 1e-4 of the hump's height, which the exact engines solve.\n")
    rows = ["| tyre | front lifts off from [km/h] | rear lifts off from [km/h] | front "
            "airborne at 30 km/h [ms] | rear airborne at 30 km/h [ms] |",
            "|---|---|---|---|---|"]
    for text in TYRES:
        u = res[f"{text}, unilateral"]
        cells = []
        for t in ("front_tyre", "rear_tyre"):
            flew = u[f"{t}_flights"] > 0
            cells.append(f"{kmh[np.argmax(flew)]:g}" if flew.any() else "none up to 30")
        cells += [f"{1e3 * u['front_tyre_airborne'][-1]:.0f}",
                  f"{1e3 * u['rear_tyre_airborne'][-1]:.0f}"]
        rows.append(f"| {text} | " + " | ".join(cells) + " |")
    rep.add("Lift-off (the first of the reference's speeds at which the wheel flies) and "
            "airborne time:\n\n" + "\n".join(rows))
    rows = ["| speed [km/h] | " + " | ".join(
        f"{t} glued / unilateral" for t in TYRES) + " |", "|---" * (len(TYRES) + 1) + "|"]
    for i, v in enumerate(kmh):
        rows.append(f"| {v:g} | " + " | ".join(
            f"{res[f'{t}, glued']['front_wheel_acceleration'][i]:.1f} / "
            f"{res[f'{t}, unilateral']['front_wheel_acceleration'][i]:.1f}" for t in TYRES)
            + " |")
    rep.add("Peak front axle acceleration [m/s^2], tyre glued to the road and tyre that "
            "never pulls:\n\n" + "\n".join(rows))
    fig, axs = plt.subplots(1, 3, figsize=(13, 4.0), layout="constrained")
    for j, text in enumerate(TYRES):
        g, u = res[f"{text}, glued"], res[f"{text}, unilateral"]
        axs[0].plot(kmh, g["front_body_acceleration"], f"C{j}--", lw=1)
        axs[0].plot(kmh, u["front_body_acceleration"], f"C{j}o-", ms=3, lw=1.2,
                    label=f"{text}")
        axs[1].plot(kmh, g["front_wheel_acceleration"], f"C{j}--", lw=1)
        axs[1].plot(kmh, u["front_wheel_acceleration"], f"C{j}o-", ms=3, lw=1.2,
                    label=f"{text}")
        axs[2].plot(kmh, 1e3 * u["front_tyre_airborne"], f"C{j}o-", ms=3, lw=1.2,
                    label=f"{text}, front")
        axs[2].plot(kmh, 1e3 * u["rear_tyre_airborne"], f"C{j}s:", ms=3, lw=1.2,
                    label=f"{text}, rear")
    axs[0].set_ylabel("peak front body acceleration [m/s^2]")
    axs[1].set_ylabel("peak front axle acceleration [m/s^2]")
    axs[2].set_ylabel("time off the road [ms]")
    for ax in axs:
        ax.set_xlabel("speed [km/h]")
        ax.legend(fontsize=7)
    axs[0].set_title("body: unilateral (points), glued (dashed)", fontsize=9)
    axs[1].set_title("axle: unilateral (points), glued (dashed)", fontsize=9)
    axs[2].set_title("time off the road, per wheel", fontsize=9)
    rep.figure(fig, "contact_half_car_hump",
               "The half car over the 0.45 m x 0.06 m hump at the reference's speeds with "
               "a point contact, a rigid disc of radius 0.3 m and a 0.2 m contact patch: "
               "peaks with the tyre glued to the road (dashed) and with a tyre that never "
               "pulls (points), and the time each wheel spends off the road.")
    g, u = res["point, glued"], res["point, unilateral"]
    rep.add(
        "Above the lift-off speed the glued model's axle peaks are not physical: at 30 "
        f"km/h the point-contact axle peak is {g['front_wheel_acceleration'][-1]:.0f} "
        f"m/s^2 glued and {u['front_wheel_acceleration'][-1]:.0f} m/s^2 when the tyre "
        "can let go; the disc's envelope lowers the peaks further at low speed, where the "
        "hump is short against the tyre. A damping ratio fitted to measured peaks at "
        "these speeds with a glued point-contact model takes both errors for damping "
        "(section 10.1).")
