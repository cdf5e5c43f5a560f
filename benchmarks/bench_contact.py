"""Cost and accuracy of the exact unilateral quarter car against solve_ivp with events.

A quarter car (``ms`` 250 kg, ``mu`` 35 kg, ``ks`` 16 kN/m, ``cs`` 1000 N s/m, ``kt``
160 kN/m) crosses a versed-sine bump 0.45 m long and 0.06 m high at 200 speeds from 1 to
30 m/s on a tyre that pushes but never pulls (``g = 9.81``): from about 4.6 m/s the
wheel leaves the road. Peaks of the body and wheel accelerations, the travel and the
total contact force, and each run's flights. Three ways:

* exact: ``suspension_ctrl.hybrid.study.bump_peaks_sweep(..., contact="unilateral")``
  (serial), every lift-off and landing a root of the exact segment;
* competitor: ``scipy.integrate.solve_ivp`` (DOP853, rtol 1e-8, atol 1e-11) on the
  equations written from the physics (``tests/unilateral_reference.py``), in pieces
  between the road's kinks and terminal contact events, steps of at most 1 ms (so that
  no short hop is stepped over), for 1.5 s; peaks read off the dense output at 0.1 ms
  intervals;
* reference: the same at rtol 1e-11, atol 1e-14, with every sampled extreme refined by
  Brent's method, on every tenth speed.

Goal (issue 14): the exact sweep at least 50 times cheaper than the competitor, at
relative error <= 1e-9 against the reference. Run ``.venv/bin/python
benchmarks/bench_contact.py`` (``--quick`` for 20 speeds).
"""

from __future__ import annotations

import argparse
import platform
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from suspension_ctrl.hybrid.study import bump_peaks_sweep  # noqa: E402
from suspension_ctrl.models.quarter_car import QuarterCar  # noqa: E402
from suspension_ctrl.roads.profiles import VersedSineBump  # noqa: E402
from tests import unilateral_reference as ref  # noqa: E402

MS, MU, KS, CS, KT, G = 250.0, 35.0, 16000.0, 1000.0, 160000.0, 9.81
LENGTH, HEIGHT = 0.45, 0.06
KEYS = ("body_acceleration", "wheel_acceleration", "suspension_travel",
        "tyre_contact_force")
HORIZON = 1.5  # s
GOAL_RATIO, GOAL_ERROR = 50.0, 1e-9


def competitor(speed: float, rtol: float = 1e-8, atol: float = 1e-11):
    y, kinks = ref.road("versed-sine", LENGTH, HEIGHT, speed)
    pieces, (ups, _), w_load = ref.simulate(MS, MU, KS, CS, KT, G, y, kinks, HORIZON,
                                            rtol=rtol, atol=atol)
    t = np.arange(0.0, HORIZON, 1e-4)
    q = ref.outputs(pieces, MS, MU, KS, CS, KT, w_load, y, t)
    return np.abs(q).max(axis=1), len(ups)


def reference(speed: float):
    y, kinks = ref.road("versed-sine", LENGTH, HEIGHT, speed)
    pieces, (ups, _), w_load = ref.simulate(MS, MU, KS, CS, KT, G, y, kinks, HORIZON)
    return ref.peaks(pieces, MS, MU, KS, CS, KT, w_load, y)[0], len(ups)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="20 speeds")
    args = parser.parse_args()
    speeds = np.linspace(1.0, 30.0, 20 if args.quick else 200)
    qc = QuarterCar(MS, MU, KS, CS, KT)
    bump = VersedSineBump(height=HEIGHT, length=LENGTH)
    print(f"python {platform.python_version()}, {platform.machine()}; "
          f"{speeds.size} speeds {speeds[0]:g}-{speeds[-1]:g} m/s")
    bump_peaks_sweep(qc, {}, bump, speeds[:2], contact="unilateral", progress=False)
    t0 = time.perf_counter()
    _, res = bump_peaks_sweep(qc, {}, bump, speeds, contact="unilateral", progress=False)
    t_exact = time.perf_counter() - t0
    exact = np.column_stack([res.columns[f"peak_{k}"] for k in KEYS])
    flights = res.columns["lift_offs"]
    t0 = time.perf_counter()
    comp = [competitor(float(s)) for s in speeds]
    t_comp = time.perf_counter() - t0
    comp_peaks = np.array([c[0] for c in comp])
    comp_flights = np.array([c[1] for c in comp])
    check = np.arange(0, speeds.size, 10)
    refs = [reference(float(speeds[i])) for i in check]
    ref_peaks = np.array([r[0] for r in refs])
    err_exact = np.max(np.abs(exact[check] / ref_peaks - 1))
    err_comp = np.max(np.abs(comp_peaks[check] / ref_peaks - 1))
    ratio = t_comp / t_exact
    print(f"exact      {t_exact / speeds.size * 1e3:9.2f} ms/speed   worst rel. error "
          f"{err_exact:.2e} ({check.size} speeds against the reference)")
    print(f"solve_ivp  {t_comp / speeds.size * 1e3:9.2f} ms/speed   worst rel. error "
          f"{err_comp:.2e}")
    print(f"flights: exact and competitor agree at {np.sum(flights == comp_flights)} of "
          f"{speeds.size} speeds; reference counts {[r[1] for r in refs]}, exact "
          f"{flights[check].tolist()}")
    print(f"lift-off from {speeds[np.argmax(flights > 0)]:.3g} m/s")
    print(f"cost ratio solve_ivp / exact: {ratio:.1f}x (goal >= {GOAL_RATIO:g}x): "
          f"{'MET' if ratio >= GOAL_RATIO else 'NOT MET'}")
    print(f"exact accuracy {err_exact:.1e} (goal <= {GOAL_ERROR:g}): "
          f"{'MET' if err_exact <= GOAL_ERROR else 'NOT MET'}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
