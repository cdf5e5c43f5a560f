"""Write the example ride records ``ride_<speed>kmh.csv`` into ``suspension_ctrl/data/ride``.

A car crosses the 0.45 m x 0.06 m trapezoidal hump (flat top 0.15 m) at eight speeds
from 4 to 30 km/h. The car is a half car whose axles are quarter cars with the
reference's frequencies (section 3.5: body 1.4 and 1.7 Hz, wheel hop 11 and 15 Hz) and
damping ratios (0.33 and 0.3), its sprung masses the two axles' and its pitch inertia
``m a b`` (dynamic index 1: each axle moves as its quarter car, the rear meeting the
hump one wheelbase, 2.6 m, after the front). Its tyres are rigid discs of radius 0.3 m
that push but never pull: each wheel follows the disc's effective road
(:mod:`suspension_ctrl.roads.envelope`) and leaves it when its contact force falls to
zero (``g = 9.81``), the exact hybrid run (:func:`suspension_ctrl.hybrid.study.bump_response`)
finding every lift-off and landing. Each record has the accelerations of the body and
the axle above each wheel at 1 kHz, plus accelerometer noise and offset, through the
acquisition's anti-aliasing filter (a causal 4th-order Butterworth at 50 Hz), rounded
to 0.1 mm/s^2; and a speed-pulse channel at 55 pulses/m with a 50 % duty cycle.

``record(..., physics="glued")`` gives the older records instead: two independent
quarter cars on point-contact tyres glued to the road (the linear model itself).

Run ``python -m suspension_ctrl.data.make_ride_data [OUTDIR]``; the files are deterministic
(seeded), and a test regenerates them and compares.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy import signal

from suspension_ctrl.data import example_path
from suspension_ctrl.engine.response import road_response
from suspension_ctrl.models.half_car import Axle, HalfCar
from suspension_ctrl.models.quarter_car import QuarterCar
from suspension_ctrl.roads.profiles import TrapezoidBump

DATA = example_path("ride")
BUMP = TrapezoidBump(length=0.45, height=0.06)
#: Parameters as in :meth:`QuarterCar.from_frequencies` (Hz, -, kg).
AXLES = {
    "front": dict(body_frequency=1.4, wheel_hop_frequency=11.0, zeta=0.33, mass_ratio=0.114,
                  sprung_mass=350.0),
    "rear": dict(body_frequency=1.7, wheel_hop_frequency=15.0, zeta=0.30, mass_ratio=0.12,
                 sprung_mass=300.0),
}
SPEEDS_KMH = (4, 6, 8, 11, 14, 18, 24, 30)
WHEELBASE = 2.6  # m
SAMPLE_RATE = 1000.0  # Hz
LEAD = 0.5  # s before the front axle meets the hump
TAIL = 2.5  # s after the rear axle leaves it
PULSES_PER_METRE = 55.0
#: Accelerometer noise RMS [m/s^2] (white at 1 kHz, before the filter) and offsets.
NOISE = {"body": 0.03, "axle": 0.15}
OFFSET = {"front_body": 0.04, "front_axle": -0.06, "rear_body": -0.03, "rear_axle": 0.08}
ANTI_ALIAS_HZ = 50.0
SEED = 20261213
#: The tyres: rigid discs of this radius [m].
TYRE = "disc:0.3"
GRAVITY = 9.81  # m/s^2
#: Relative tolerance of the sampled effective road (of the bump's height).
ROAD_RTOL = 1e-4  # as ride_fit.FIT_ROAD_RTOL
PHYSICS = ("road", "glued")


def car(axles: dict | None = None) -> HalfCar:
    """The records' half car: the axles' quarter cars under one body, dynamic index 1."""
    params = AXLES if axles is None else axles
    front, rear = (QuarterCar.from_frequencies(**params[k]) for k in ("front", "rear"))
    m = front.sprung_mass + rear.sprung_mass
    b = WHEELBASE * front.sprung_mass / m
    a = WHEELBASE - b

    def axle(q: QuarterCar, distance: float) -> Axle:
        return Axle(distance, q.unsprung_mass, q.suspension_stiffness, q.suspension_damping,
                    q.tyre_stiffness)

    return HalfCar(m, m * a * b, axle(front, a), axle(rear, b))


def _road_histories(t: np.ndarray, speed: float, params: dict) -> dict[str, np.ndarray]:
    """Body and axle accelerations of the half car on disc tyres that never pull."""
    from suspension_ctrl.hybrid.study import bump_response
    from suspension_ctrl.roads.envelope import effective_road

    eff = effective_road(BUMP, TYRE, rtol=ROAD_RTOL)
    start = LEAD + eff.offset / speed  # the front wheel centre meets the effective road
    res = bump_response(car(params), {}, eff.profile, speed, contact="unilateral",
                        gravity=GRAVITY, until=float(t[-1] - start))
    local = t - start
    hist = res.evaluate(np.clip(local, 0.0, None))
    out = {}
    for axle in ("front", "rear"):
        for part, name in (("body", f"{axle}_body_acceleration"),
                           ("axle", f"{axle}_wheel_acceleration")):
            out[f"{axle}_{part}"] = np.where(local < 0.0, 0.0, hist[name])
    return out


def _glued_histories(t: np.ndarray, speed: float, params: dict) -> dict[str, np.ndarray]:
    """Body and axle accelerations of two quarter cars on tyres glued to the road."""
    arrive = {"front": LEAD, "rear": LEAD + WHEELBASE / speed}
    out = {}
    for axle, p in params.items():
        r = road_response(QuarterCar.from_frequencies(**p), BUMP, speed)
        hist = r.evaluate(t - arrive[axle])
        for part, name in (("body", "body_acceleration"), ("axle", "wheel_acceleration")):
            out[f"{axle}_{part}"] = hist[r.index(name)]
    return out


def record(speed_kmh: float, rng: np.random.Generator, *, noise: dict | None = None,
           offsets: dict | None = None, anti_alias_hz: float | None = ANTI_ALIAS_HZ,
           axles: dict | None = None, physics: str = "road") -> dict[str, np.ndarray]:
    """One run's channels at ``speed_kmh``: time [s], accelerations [m/s^2], pulses.

    ``noise`` (RMS by ``"body"``/``"axle"``), ``offsets`` (by channel), the anti-aliasing
    cut-off (``None``: no filter) and the ``axles``' parameters default to the module's.
    ``physics``: ``"road"`` (the half car on disc tyres that can leave the road) or
    ``"glued"`` (two quarter cars on point-contact tyres glued to it).
    """
    if physics not in PHYSICS:
        raise ValueError(f"`physics`: must be 'road' or 'glued', got {physics!r}")
    noise = NOISE if noise is None else noise
    offsets = OFFSET if offsets is None else offsets
    params = AXLES if axles is None else axles
    v = speed_kmh / 3.6
    n = int(round((LEAD + WHEELBASE / v + BUMP.duration(v) + TAIL) * SAMPLE_RATE)) + 1
    t = np.arange(n) / SAMPLE_RATE
    hists = (_road_histories if physics == "road" else _glued_histories)(t, v, params)
    out = {"time": t}
    for axle in params:
        for part in ("body", "axle"):
            key = f"{axle}_{part}"
            raw = (hists[key] + offsets.get(key, 0.0)
                   + noise.get(part, 0.0) * rng.standard_normal(n))
            if anti_alias_hz is not None:
                sos = signal.butter(4, anti_alias_hz, fs=SAMPLE_RATE, output="sos")
                raw = signal.sosfilt(sos, raw)
            out[key] = raw
    phase = rng.uniform()
    out["pulses"] = ((v * t * PULSES_PER_METRE + phase) % 1.0 < 0.5).astype(int)
    return out


def write(path: Path, data: dict[str, np.ndarray]) -> None:
    """Write one record as CSV with a header of names and units."""
    cols = ["front_body", "front_axle", "rear_body", "rear_axle"]
    rounded = {c: np.round(data[c], 4) + 0.0 for c in cols}  # + 0.0: no "-0.0000"
    with path.open("w", newline="") as fh:
        fh.write("time [s]," + ",".join(f"{c} [m/s^2]" for c in cols) + ",pulses\n")
        for i in range(data["time"].size):
            vals = ",".join(f"{rounded[c][i]:.4f}" for c in cols)
            fh.write(f"{data['time'][i]:.3f},{vals},{data['pulses'][i]}\n")


def main(outdir: str | Path | None = None, physics: str = "road") -> list[Path]:
    """Write every record into ``outdir`` (default: beside this script); ``physics`` as
    in :func:`record`."""
    out = Path(outdir) if outdir else DATA
    out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(SEED)
    paths = []
    for kmh in SPEEDS_KMH:
        p = out / f"ride_{kmh:02d}kmh.csv"
        write(p, record(kmh, rng, physics=physics))
        paths.append(p)
    return paths


if __name__ == "__main__":
    for p in main(sys.argv[1] if len(sys.argv) > 1 else None):
        print(p)
