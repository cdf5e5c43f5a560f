"""Section 13 of the report: ride comfort over the hump and on random roads.

Two roads judge a suspension: the hump of section 3.5, which the example car crosses at
4-30 km/h, and the random road of ISO 8608, met every kilometre. Over the hump the
Wk-weighted body acceleration (ISO 2631-1) of the linear half car is exact
(:func:`~suspension_ctrl.comfort.bump.bump_comfort`: the weighting appended to the
model, the exact response integrated), set beside the example ride records' metrics. On
random roads the r.m.s. responses of the linear cars are exact (Lyapunov and Sylvester
equations), which draws the trade-off between comfort, suspension travel and road
holding over the damping ratio and the body frequency; the bi-state dampers of chapter
5 are placed on it from exact runs over seeded realisations with confidence intervals
(:func:`~suspension_ctrl.comfort.realisations.realisation_rms`). Used by
:mod:`suspension_ctrl.report`.
"""

from __future__ import annotations

import dataclasses
import math
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl.models.half_car import HalfCar
from suspension_ctrl.models.quarter_car import QuarterCar

if TYPE_CHECKING:
    from suspension_ctrl.report.document import Report

#: Speed of the random-road study [m/s] (72 km/h).
SPEED = 20.0
#: Road classes drawn.
CLASSES = ("B", "C", "D")
#: Damping ratios ``cs / (2 sqrt(ms ks))`` of the trade-off.
ZETAS = np.round(np.geomspace(0.05, 1.5, 80), 10)
#: Body frequencies [Hz] of the carpet (suspension stiffness changed, tyre and masses
#: kept).
BODY_HZ = (1.0, 1.2, 1.4, 1.7, 2.0)
#: Damping ratios drawn across the carpet.
CARPET_ZETAS = (0.1, 0.2, 0.3, 0.5, 1.0)
#: Jounce-over-rebound ratios of the bi-state dampers placed on the trade-off, and
#: their rebound damping ratio (chapter 5's zeta = 0.3).
BISTATE_ALPHAS = (0.0, 0.5, 1.0, 2.0)
BISTATE_ZETA = 0.3
#: Realisations per bi-state point, their length and sample spacing [m], warm-up [m].
REALISATIONS = 8
REAL_LENGTH = 150.0
REAL_SPACING = 0.1
REAL_WARMUP = 30.0
#: Gravity for the static tyre loads [m/s^2].
G = 9.81
#: Speeds of the hump's comfort sweep [km/h].
HUMP_KMH = np.arange(4.0, 30.5, 1.0)
#: Shortest record the Wk weighting takes [s] (two periods of its 0.4 Hz band limit).
MIN_RECORD = 5.0


def with_damping(car: QuarterCar, zeta: float, body_hz: float | None = None) -> QuarterCar:
    """``car`` with damping ratio ``zeta = cs / (2 sqrt(ms ks))`` and, if given, the
    suspension stiffness that puts its body frequency ``sqrt(ks kt / ((ks + kt) ms)) / 2
    pi`` at ``body_hz`` [Hz] (tyre and masses kept)."""
    ks = car.suspension_stiffness
    if body_hz is not None:
        w2 = (2 * math.pi * body_hz) ** 2 * car.sprung_mass
        ks = w2 * car.tyre_stiffness / (car.tyre_stiffness - w2)
    cs = 2.0 * zeta * math.sqrt(car.sprung_mass * ks)
    return dataclasses.replace(car, suspension_stiffness=ks, suspension_damping=cs)


def half_car_with_damping(zeta: float) -> HalfCar:
    """The report's half car with each axle's damper at ratio ``zeta`` of its quarter
    car (``cs = 2 zeta sqrt(ms_axle ks)``, ``ms_axle`` the quarter car's sprung mass)."""
    from suspension_ctrl.report.half_car import half_car, quarter_cars

    car = half_car()
    front, rear = quarter_cars()
    axles = []
    for axle, qc in ((car.front, front), (car.rear, rear)):
        cs = 2.0 * zeta * math.sqrt(qc.sprung_mass * axle.suspension_stiffness)
        axles.append(dataclasses.replace(axle, suspension_damping=cs))
    return dataclasses.replace(car, front=axles[0], rear=axles[1])


def static_load(car: QuarterCar | HalfCar, axle: str = "front") -> float:
    """Static tyre load [N] of the quarter car, or of the half car's ``axle``."""
    if isinstance(car, QuarterCar):
        return (car.sprung_mass + car.unsprung_mass) * G
    from suspension_ctrl.report.half_car import quarter_cars

    qc = dict(zip(("front", "rear"), quarter_cars(), strict=True))[axle]
    return (qc.sprung_mass + getattr(car, axle).unsprung_mass) * G


def road_measures(car: QuarterCar | HalfCar, roughness: float, speed: float = SPEED
                  ) -> dict[str, float]:
    """Exact r.m.s. on a ``w = 2`` road: ``comfort`` (Wk-weighted body acceleration
    [m/s^2]; the half car's front body point), ``body`` (unweighted), ``travel`` [m] and
    ``tyre_load`` (dynamic tyre force over the static load [-]; the front axle)."""
    from suspension_ctrl.analysis.random_response import white_road_rms
    from suspension_ctrl.comfort.bump import weighted_model

    if isinstance(car, QuarterCar):
        body, travel, tyre = "body_acceleration", "suspension_travel", "tyre_force"
    else:
        body, travel, tyre = ("front_body_acceleration", "front_travel",
                              "front_tyre_force")
    # the weighted model keeps the car's outputs: one covariance gives every measure
    res = white_road_rms(weighted_model(car, body, "Wk"), speed, roughness).rms
    return {"comfort": res[f"weighted_{body}"], "body": res[body], "travel": res[travel],
            "tyre_load": res[tyre] / static_load(car)}


def trade_off() -> dict[str, Any]:
    """Every measure over :data:`ZETAS` for each class, quarter and half car; the carpet
    over :data:`BODY_HZ`; the passive optima."""
    from scipy.optimize import minimize_scalar

    from suspension_ctrl.report.half_car import quarter_cars
    from suspension_ctrl.roads.random import class_roughness

    front = quarter_cars()[0]
    keys = ("comfort", "body", "travel", "tyre_load")
    curves: dict[tuple[str, str], dict[str, np.ndarray]] = {}
    for name in CLASSES:
        gd = class_roughness(name)
        for label, build in (("quarter car", lambda z: with_damping(front, z)),
                             ("half car", half_car_with_damping)):
            rows = [road_measures(build(float(z)), gd) for z in ZETAS]
            curves[(label, name)] = {k: np.array([r[k] for r in rows]) for k in keys}
    gd_c = class_roughness("C")
    carpet = {}
    for hz in BODY_HZ:
        rows = [road_measures(with_damping(front, float(z), hz), gd_c) for z in ZETAS]
        carpet[hz] = {k: np.array([r[k] for r in rows]) for k in keys}
    optima: dict[tuple[str, str], float] = {}
    for label, build in (("quarter car", lambda z: with_damping(front, z)),
                         ("half car", half_car_with_damping)):
        for key in ("comfort", "body", "tyre_load"):
            vals = curves[(label, "C")][key]
            i = int(np.argmin(vals))
            lo, hi = ZETAS[max(i - 1, 0)], ZETAS[min(i + 1, ZETAS.size - 1)]
            res = minimize_scalar(lambda z, b=build, k=key: road_measures(b(z), gd_c)[k],
                                  bounds=(lo, hi), method="bounded",
                                  options={"xatol": 1e-7})
            optima[(label, key)] = float(res.x)
    # the unweighted body acceleration's optimum in closed form:
    # sigma^2 ~ cs kt / ms^2 + ks^2 (ms + mu) / (cs ms^2)  ->  cs = ks sqrt((ms + mu) / kt)
    cs = front.suspension_stiffness * math.sqrt(
        (front.sprung_mass + front.unsprung_mass) / front.tyre_stiffness)
    closed = cs / (2.0 * math.sqrt(front.sprung_mass * front.suspension_stiffness))
    return {"curves": curves, "carpet": carpet, "optima": optima, "closed": closed,
            "front": front}


def bistate_points(front: QuarterCar) -> dict[float, Any]:
    """Chapter 5's jounce/rebound dampers on the class C road at :data:`SPEED`, from
    exact runs over seeded realisations (95 % intervals)."""
    from suspension_ctrl.comfort.realisations import realisation_rms
    from suspension_ctrl.hybrid.dampers import JounceRebound
    from suspension_ctrl.roads.random import class_roughness

    car = with_damping(front, BISTATE_ZETA)
    out = {}
    for alpha in BISTATE_ALPHAS:
        out[alpha] = realisation_rms(
            car, JounceRebound(car.suspension_damping, alpha), SPEED, class_roughness("C"),
            realisations=REALISATIONS, length=REAL_LENGTH, spacing=REAL_SPACING,
            warmup=REAL_WARMUP, seed=0, outputs=("suspension_travel", "tyre_force"),
            weighted={"body_acceleration": "Wk"}, progress=False, executor=2)
    return out


def band_fraction(car: QuarterCar, output: str, roughness: float) -> float:
    """The r.m.s. of ``output`` on the realisations' band of spatial frequencies alone,
    ``1 / REAL_LENGTH`` to ``1 / (2 REAL_SPACING)`` cycle/m, over the whole road's (exact
    frequency integral of the car's response)."""
    from scipy.integrate import quad

    from suspension_ctrl.analysis.random_response import white_road_rms

    mdl = car.model()
    a, b, c, d = mdl.road_matrices()
    j = mdl.output_index(output)

    def psd(f: float) -> float:
        s = 2j * math.pi * f
        h = c[j] @ np.linalg.solve(s * np.eye(a.shape[0]) - a, b[:, 0]) + d[j, 0]
        return abs(h) ** 2 * roughness * (f / (0.1 * SPEED)) ** -2 / SPEED

    edges = np.geomspace(SPEED / REAL_LENGTH, SPEED / (2 * REAL_SPACING), 60)
    band = sum(quad(psd, lo, hi, epsrel=1e-10, limit=200)[0]
               for lo, hi in zip(edges[:-1], edges[1:], strict=True))
    return math.sqrt(band) / white_road_rms(car, SPEED, roughness).rms[output]


def equal_comfort_tyre_load(curve: dict[str, np.ndarray], comfort: float) -> float:
    """Tyre load of the linear damper that gives ``comfort`` on the damping branch above
    the comfort optimum (towards the road-holding optimum), by interpolation on the
    exact curve; ``nan`` if no linear damper there is that comfortable."""
    i0 = int(np.argmin(curve["comfort"]))
    i1 = int(np.argmin(curve["tyre_load"]))
    c, t = curve["comfort"][i0:i1 + 1], curve["tyre_load"][i0:i1 + 1]
    if not c[0] <= comfort <= c[-1]:
        return float("nan")
    return float(np.interp(comfort, c, t))


def hump_comfort() -> dict[str, Any]:
    """Exact Wk metrics of the half car's body points over the hump (sweep and the
    records' speeds), and the example records' own metrics."""
    from suspension_ctrl.comfort.bump import bump_comfort, bump_comfort_sweep
    from suspension_ctrl.comfort.metrics import comfort_metrics
    from suspension_ctrl.comfort.weighting import apply_weighting
    from suspension_ctrl.data import example_path
    from suspension_ctrl.measurements.ride import read_channel_csv
    from suspension_ctrl.report.half_car import REFERENCE_KMH, TRAPEZOID, half_car

    car = half_car()
    sweep = {}
    for point in ("front", "rear"):
        res = bump_comfort_sweep(car, TRAPEZOID, HUMP_KMH / 3.6,
                                 output=f"{point}_body_acceleration")
        sweep[point] = {k: np.array([getattr(r, k) for r in res])
                        for k in ("vdv", "mtvv", "peak")}
    records = []
    for kmh in REFERENCE_KMH:
        path = example_path("ride") / f"ride_{kmh:02d}kmh.csv"
        row: dict[str, Any] = {"kmh": kmh}
        for point in ("front", "rear"):
            _, x, dt = read_channel_csv(path, f"{point}_body")
            duration = x.size * dt
            padded = np.concatenate([x, np.zeros(max(0, math.ceil(MIN_RECORD / dt) -
                                                     x.size))])
            m = comfort_metrics(apply_weighting(padded, dt, "Wk"), dt)
            exact = bump_comfort(car, TRAPEZOID, kmh / 3.6,
                                 output=f"{point}_body_acceleration",
                                 duration=padded.size * dt)
            row[point] = {"record": m, "model": exact, "duration": duration}
        records.append(row)
    return {"sweep": sweep, "records": records}


def _figure_hump(rep: Report, hump: dict[str, Any]) -> None:
    from suspension_ctrl.report.document import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    kmh = np.array([r["kmh"] for r in hump["records"]], float)
    for ax, key, unit in ((axes[0], "vdv", "m/s$^{1.75}$"), (axes[1], "mtvv", "m/s$^2$")):
        for point, colour in (("front", "C0"), ("rear", "C3")):
            ax.plot(HUMP_KMH, hump["sweep"][point][key], color=colour,
                    label=f"{point} body point, half car (exact)")
            ax.plot(kmh, [getattr(r[point]["record"], key) for r in hump["records"]], "o",
                    color=colour, mfc="none", label=f"{point}, example record")
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel(f"{'VDV' if key == 'vdv' else 'MTVV (1 s)'} of Wk-weighted "
                      f"acceleration [{unit}]")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.tight_layout()
    rep.figure(fig, "comfort_hump_vdv",
               "Wk-weighted vibration dose value (left) and maximum transient vibration "
               "value (right, 1 s running r.m.s.) of the body above each axle over the "
               "0.45 m x 0.06 m hump: the linear half car, exact (lines), and the example "
               "ride records (circles).")


def _figure_trade_off(rep: Report, tr: dict[str, Any], points: dict[float, Any]) -> None:
    from matplotlib.ticker import FormatStrFormatter

    from suspension_ctrl.report.document import pyplot

    plt = pyplot()
    fig, axes = plt.subplots(1, 3, figsize=(13, 4.2))
    styles = {"quarter car": "-", "half car": "--"}
    colours = dict(zip(CLASSES, ("C2", "C0", "C3"), strict=True))
    labels = {"comfort": "Wk-weighted body acceleration r.m.s. [m/s$^2$]",
              "travel": "suspension travel r.m.s. [m]",
              "tyre_load": "dynamic tyre load r.m.s. / static load [-]"}
    for ax, key in zip(axes, ("comfort", "travel", "tyre_load"), strict=True):
        for (label, name), cols in tr["curves"].items():
            ax.plot(ZETAS, cols[key], styles[label], color=colours[name],
                    label=f"{label}, class {name}")
        ax.set_xscale("log")
        ax.set_yscale("log")
        for axis in (ax.xaxis, ax.yaxis):
            axis.set_major_formatter(FormatStrFormatter("%g"))
            axis.set_minor_formatter(FormatStrFormatter(""))
        ax.set_xlabel(r"damping ratio $\zeta = c_s / (2\sqrt{m_s k_s})$")
        ax.set_ylabel(labels[key])
        ax.grid(alpha=0.3, which="both")
    for key, ax in (("comfort", axes[0]), ("tyre_load", axes[2])):
        for label in styles:
            z = tr["optima"][(label, key)]
            ax.axvline(z, color="0.5", ls=styles[label], lw=0.8)
    axes[0].legend(fontsize=7)
    fig.tight_layout()
    rep.figure(fig, "comfort_random_road_trade_off",
               f"The example car on ISO 8608 roads of class B, C and D at "
               f"{SPEED * 3.6:.0f} km/h, exact r.m.s. against the damping ratio: the front "
               "quarter car (solid) and the half car's front axle (dashed). Grey lines: the "
               "passive optima for comfort (left) and road holding (right).")

    fig, ax = plt.subplots(figsize=(7.5, 5.5))
    keep = (ZETAS >= 0.08) & (ZETAS <= 1.0)
    for hz, cols in tr["carpet"].items():
        ax.plot(cols["tyre_load"][keep], cols["comfort"][keep], "-", color="C0", lw=1.2)
        first = int(np.flatnonzero(keep)[0])
        ax.annotate(f"{hz:g} Hz", (cols["tyre_load"][first], cols["comfort"][first]),
                    fontsize=8, color="C0", xytext=(4, 0), textcoords="offset points")
    for z in CARPET_ZETAS:
        i = int(np.argmin(np.abs(ZETAS - z)))
        xs = [tr["carpet"][hz]["tyre_load"][i] for hz in BODY_HZ]
        ys = [tr["carpet"][hz]["comfort"][i] for hz in BODY_HZ]
        ax.plot(xs, ys, ":", color="0.4", lw=1.0)
        ax.annotate(f"$\\zeta$ = {z:g}", (xs[0], ys[0]), fontsize=8, color="0.3",
                    xytext=(-30, -12), textcoords="offset points")
    for alpha, res in points.items():
        x = res.rms["tyre_force"] / static_load(tr["front"])
        y = res.rms["weighted_body_acceleration"]
        xerr = np.array([[x - res.low["tyre_force"] / static_load(tr["front"])],
                         [res.high["tyre_force"] / static_load(tr["front"]) - x]])
        yerr = np.array([[y - res.low["weighted_body_acceleration"]],
                         [res.high["weighted_body_acceleration"] - y]])
        ax.errorbar([x], [y], xerr=xerr, yerr=yerr, fmt="s", ms=5, capsize=2,
                    label=f"jounce/rebound $\\alpha_p$ = {alpha:g} "
                          f"(rebound $\\zeta$ = {BISTATE_ZETA:g})")
    ax.set_xlabel("dynamic tyre load r.m.s. / static load [-] (road holding)")
    ax.set_ylabel("Wk-weighted body acceleration r.m.s. [m/s$^2$] (comfort)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper left")
    fig.tight_layout()
    rep.figure(fig, "comfort_carpet",
               f"Carpet of the front quarter car on a class C road at {SPEED * 3.6:.0f} "
               "km/h: comfort against road holding, exact, over the body frequency (solid, "
               "labelled; the suspension stiffness changed) and the damping ratio (dotted); "
               "squares: chapter 5's jounce/rebound dampers at 1.4 Hz from exact runs over "
               f"{REALISATIONS} seeded realisations each, with 95 % intervals.")


def section_comfort(rep: Report) -> None:
    """Comfort over the hump, exact and measured; the random-road trade-off."""
    from suspension_ctrl.analysis.random_response import white_road_rms
    from suspension_ctrl.comfort.random_road import weighted_road_rms
    from suspension_ctrl.roads.random import class_roughness

    hump = hump_comfort()
    rep.add("## 13. Ride comfort: over the hump and on random roads\n")
    rep.add(
        "The reference judges its dampers by peak accelerations and quotes the vibration "
        "dose value (eq. 1.2) for comfort; a person feels the body's acceleration through "
        "the frequency weightings of ISO 2631-1 (Wk for vertical seated vibration). For "
        "a linear model the weighted acceleration is itself an output of a linear "
        "model, the weighting's state space appended (`weighted_model`), so over the "
        "hump its VDV `(int a_w^4 dt)^(1/4)`, its maximum transient vibration value "
        "(MTVV, the largest 1 s running r.m.s.) and its peak are exact "
        "(`bump_comfort`: Gauss-Legendre panels on the exact response, the tail after "
        "the hump bounded by the observability Gramian, to 1e-10). The example ride "
        "records are weighted in the frequency domain (no bilinear warping) after "
        "padding with zeros to the weighting's shortest record, 5 s (the car is at rest "
        "before each record and has settled at its end), and give the same metrics.\n")
    rows = ["| speed [km/h] | front VDV record / model [m/s^1.75] | rear VDV record / model "
            "| front MTVV record / model [m/s^2] | front a_w record / model [m/s^2] | "
            "crest factor (record) | VDV / (a_w T^1/4) (record) | comfort (record, front) |",
            "|---|---|---|---|---|---|---|---|"]
    for r in hump["records"]:
        f, b = r["front"], r["rear"]
        fm, fx = f["record"], f["model"]
        rows.append(
            f"| {r['kmh']} | {fm.vdv:.2f} / {fx.vdv:.2f} | {b['record'].vdv:.2f} / "
            f"{b['model'].vdv:.2f} | {fm.mtvv:.2f} / {fx.mtvv:.2f} | {fm.a_w:.3f} / "
            f"{fx.a_w:.3f} | {fm.crest_factor:.1f} | {fm.vdv_ratio:.2f} | {fm.comfort} |")
    rep.add("\n".join(rows) + "\n")
    ratio = np.array([[r[p]["record"].vdv / r[p]["model"].vdv for p in ("front", "rear")]
                      for r in hump["records"]])
    crest = np.array([r["front"]["record"].crest_factor for r in hump["records"]])
    vratio = np.array([r["front"]["record"].vdv_ratio for r in hump["records"]])
    kmh = np.array([r["kmh"] for r in hump["records"]])
    best = {p: int(np.argmax(hump["sweep"][p]["vdv"])) for p in ("front", "rear")}
    rep.add(
        f"The records' VDV is {ratio.min():.2f}-{ratio.max():.2f} times the linear half "
        "car's (the records come from a wheel that envelops the hump and, above about "
        "11 km/h at the front, leaves the road: sections 10.1 and 12). The exact VDV "
        f"peaks at {HUMP_KMH[best['front']]:.0f} km/h above the front axle "
        f"({hump['sweep']['front']['vdv'][best['front']]:.2f} m/s^1.75) and at "
        f"{HUMP_KMH[best['rear']]:.0f} km/h above the rear "
        f"({hump['sweep']['rear']['vdv'][best['rear']]:.2f}) of the 4-30 km/h sweep. "
        "A hump is a shock: the records' crest factors reach "
        f"{crest.max():.1f} (above 9 from {kmh[crest > 9].min() if np.any(crest > 9) else '-'}"
        " km/h) and their VDV / (a_w T^1/4) is "
        f"{vratio.min():.2f}-{vratio.max():.2f}, above ISO 2631-1's 1.75 at "
        f"{int(np.sum(vratio > 1.75))} of {vratio.size} speeds: there the basic r.m.s. "
        "method underestimates the shock and the standard calls for the VDV, which is "
        "why the VDV leads here. The a_w of a single event depends on the duration it "
        "is averaged over (here each padded record's), the VDV does not.\n")
    _figure_hump(rep, hump)

    tr = trade_off()
    points = bistate_points(tr["front"])
    front = tr["front"]
    gd_c = class_roughness("C")
    base = white_road_rms(front, SPEED, gd_c)
    q = 2 * math.pi**2 * gd_c * 0.1**2 * SPEED
    ms, mu, ks = front.sprung_mass, front.unsprung_mass, front.suspension_stiffness
    cs, kt = front.suspension_damping, front.tyre_stiffness
    closed = math.sqrt(q * (cs**2 * kt + ks**2 * (ms + mu)) / (2 * cs * ms**2))
    rep.add(
        "On an ISO 8608 road of waviness 2 (`Gd(n) = Gd(n0) (n/n0)^-2`, n0 = 0.1 "
        "cycle/m) the road's vertical velocity at speed V is white with intensity "
        "`q = 2 pi^2 Gd(n0) n0^2 V`, so every r.m.s. response of a linear car solves a "
        "Lyapunov equation, with the rear wheel's delay L/V entering exactly through "
        "Sylvester equations (`white_road_rms`); the weighted acceleration from the "
        f"weighting appended (`weighted_road_rms`). At {SPEED * 3.6:.0f} km/h on class C "
        f"(`Gd(n0)` = {gd_c * 1e6:g}e-6 m^3) the front quarter car's body acceleration "
        f"r.m.s. is {base.rms['body_acceleration']:.6f} m/s^2 against the closed form "
        "`sqrt(q (cs^2 kt + ks^2 (ms + mu)) / (2 cs ms^2))` = "
        f"{closed:.6f} (relative difference "
        f"{abs(base.rms['body_acceleration'] / closed - 1):.1e}); Wk lowers it to "
        f"{weighted_road_rms(front, SPEED, gd_c):.4f} m/s^2. Each class is four times "
        "the previous one's `Gd(n0)`, so every r.m.s. doubles from class to class.\n")
    opt = tr["optima"]
    travel = tr["curves"][("quarter car", "C")]["travel"]
    falls = bool(np.all(np.diff(travel) < 0))
    comfort = np.array([tr["carpet"][hz]["comfort"] for hz in BODY_HZ])
    softer = bool(np.all(np.diff(comfort, axis=0) > 0))
    i3 = int(np.argmin(np.abs(ZETAS - 0.3)))
    travel_gain = tr["carpet"][BODY_HZ[0]]["travel"][i3] / tr["carpet"][BODY_HZ[-1]][
        "travel"][i3]
    rows = ["| car | comfort optimum zeta (Wk) | unweighted body acc. optimum | road-holding "
            "optimum zeta | comfort at its optimum [m/s^2] | tyre load at its optimum [-] |",
            "|---|---|---|---|---|---|"]
    for label, build in (("quarter car", lambda z: with_damping(front, z)),
                         ("half car (front)", half_car_with_damping)):
        key = "quarter car" if label == "quarter car" else "half car"
        mc = road_measures(build(opt[(key, "comfort")]), gd_c)["comfort"]
        mt = road_measures(build(opt[(key, "tyre_load")]), gd_c)["tyre_load"]
        rows.append(f"| {label} | {opt[(key, 'comfort')]:.3f} | {opt[(key, 'body')]:.3f} | "
                    f"{opt[(key, 'tyre_load')]:.3f} | {mc:.4f} | {mt:.4f} |")
    rep.add("Passive optima on class C at the study speed (the same on every class and, "
            "for the white road rate, at every speed: all r.m.s. values scale with "
            "`sqrt(Gd(n0) V)`):\n")
    rep.add("\n".join(rows) + "\n")
    rep.add(
        "The unweighted body acceleration's optimum has a closed form, `cs = ks "
        "sqrt((ms + mu)/kt)`, zeta = "
        f"{tr['closed']:.4f}, which the numerical optimum meets to "
        f"{abs(opt[('quarter car', 'body')] / tr['closed'] - 1):.1e}. Comfort as a "
        "person feels it (Wk) wants "
        f"{opt[('quarter car', 'comfort')] / tr['closed']:.2f} times that damping, road "
        f"holding {opt[('quarter car', 'tyre_load')] / opt[('quarter car', 'comfort')]:.2f}"
        " times the comfort optimum, and the travel "
        f"{'falls' if falls else 'does not fall'} monotonically with damping over the "
        "whole range: the classic conflict, which no passive damper resolves. On the "
        "carpet, a lower body frequency (a softer spring) "
        f"{'improves comfort at every' if softer else 'does not improve comfort at every'}"
        f" damping ratio drawn, and raises the travel by "
        f"{travel_gain:.2f} times from {BODY_HZ[-1]:g} to {BODY_HZ[0]:g} Hz at zeta 0.3.\n")
    _figure_trade_off(rep, tr, points)
    lin = points[1.0]
    lyap = {"weighted_body_acceleration": weighted_road_rms(
        with_damping(front, BISTATE_ZETA), SPEED, gd_c)}
    lyap.update({k: white_road_rms(with_damping(front, BISTATE_ZETA), SPEED, gd_c).rms[k]
                 for k in ("suspension_travel", "tyre_force")})
    rows = ["| damper (rebound zeta 0.3) | Wk body acc. r.m.s. [m/s^2] | travel r.m.s. [mm] "
            "| tyre load r.m.s. / static |", "|---|---|---|---|"]
    for alpha, res in points.items():
        cells = []
        for key, scale, fmt in (("weighted_body_acceleration", 1.0, ".3f"),
                                ("suspension_travel", 1e3, ".2f"),
                                ("tyre_force", 1.0 / static_load(front), ".4f")):
            cells.append(f"{res.rms[key] * scale:{fmt}} ({res.low[key] * scale:{fmt}}-"
                         f"{res.high[key] * scale:{fmt}})")
        rows.append(f"| alpha_p = {alpha:g} | " + " | ".join(cells) + " |")
    rows.append("| linear, exact (Lyapunov) | " + " | ".join([
        f"{lyap['weighted_body_acceleration']:.3f}", f"{lyap['suspension_travel'] * 1e3:.2f}",
        f"{lyap['tyre_force'] / static_load(front):.4f}"]) + " |")
    rep.add(
        "Where chapter 5's jounce/rebound dampers fall (no Lyapunov equation for them): "
        f"{REALISATIONS} independent Gaussian realisations of the class C road "
        f"({REAL_LENGTH:g} m each, sampled every {REAL_SPACING:g} m, the first "
        f"{REAL_WARMUP:g} m a warm-up), each solved exactly by the hybrid layer (every "
        "switch of the damper a root of the exact segment), the mean squares integrated "
        "on the exact solution, 95 % Student-t intervals over the realisations:\n")
    rep.add("\n".join(rows) + "\n")
    holds = {k: lin.low[k] <= lyap[k] <= lin.high[k] for k in lyap}
    frac = band_fraction(with_damping(front, BISTATE_ZETA), "tyre_force", gd_c)
    short = 1.0 - lin.rms["tyre_force"] / lyap["tyre_force"]
    names = {"weighted_body_acceleration": "weighted body acceleration",
             "suspension_travel": "travel", "tyre_force": "tyre load"}
    held_names = [names[k] for k, ok in holds.items() if ok]
    missed = [names[k] for k, ok in holds.items() if not ok]
    text = ("The linear damper (alpha_p = 1), run the same way, checks the method: its "
            f"intervals hold the exact Lyapunov values of the {' and '.join(held_names)}")
    if missed:
        text += f", but not of the {' and '.join(missed)}"
    text += (f". Its tyre load estimate is {100 * short:.1f} % below the exact value: "
             f"the realisations hold no wavelength shorter than {2 * REAL_SPACING:g} m "
             f"or longer than {REAL_LENGTH:g} m, and on that band alone the exact r.m.s. "
             f"is {100 * (1 - frac):.1f} % below the whole road's (linear interpolation "
             "between the samples softens the shortest wavelengths further); the tyre "
             "load is the output that feels short wavelengths most. Every damper runs on "
             "the same seeds, so their differences are known better than each interval "
             "suggests.")
    rep.add(text + "\n")
    curve = tr["carpet"][1.4] if 1.4 in tr["carpet"] else None
    if curve is not None:
        rows = ["| alpha_p | Wk body acc. [m/s^2] | its tyre load | tyre load of the linear "
                "damper as comfortable (exact) |", "|---|---|---|---|"]
        verdicts = []
        for alpha, res in points.items():
            c_b = res.rms["weighted_body_acceleration"]
            t_b = res.rms["tyre_force"] / static_load(front)
            t_lin = equal_comfort_tyre_load(curve, c_b)
            rows.append(f"| {alpha:g} | {c_b:.3f} | {t_b:.4f} | "
                        + ("none on that branch" if math.isnan(t_lin) else f"{t_lin:.4f}")
                        + " |")
            if alpha != 1.0 and not math.isnan(t_lin):
                lo = res.low["tyre_force"] / static_load(front)
                hi = res.high["tyre_force"] / static_load(front)
                # the realisations' own bias, measured on the linear damper, corrected
                side = ("better than" if hi / (1 - short) < t_lin else
                        "worse than" if lo / (1 - short) > t_lin else
                        "within its interval of")
                verdicts.append((alpha, t_b / (1 - short) / t_lin - 1.0, side))
        rep.add("Against the passive trade-off (the 1.4 Hz curve of the carpet): for each "
                "damper's comfort, the tyre load of the linear damper that is as "
                "comfortable, on the branch between the comfort and the road-holding "
                "optima:\n")
        rep.add("\n".join(rows) + "\n")
        if verdicts:
            parts = [f"alpha_p = {a:g}: {100 * d:+.1f} % ({side} the linear damper)"
                     for a, d, side in verdicts]
            sides = {side for _, _, side in verdicts}
            rep.add("The bi-state dampers' tyre load, corrected by the realisations' bias "
                    f"measured on the linear damper ({100 * short:.1f} % low), beside the "
                    "equally comfortable linear damper's: " + "; ".join(parts) + ". "
                    + ("None of them gets beyond the passive trade-off on a random road: "
                       "a jounce/rebound asymmetry moves the car along it or behind it."
                       if "better than" not in sides else
                       "Some get beyond the passive trade-off on a random road.") + "\n")
