"""Speed and scale: cost per point against the targets, start-up, and parallel scaling.

Prints, in one run on this machine:

* cost per point of the SDOF spectrum (target <= 5 us), the quarter-car spectrum
  (<= 20 us) and the bi-state SDOF spectrum (<= 0.5 ms per point for each damper);
* the cost of the command line's rows (JSON) against the computation's (<= 2x);
* start-up: ``import suspension_ctrl`` (<= 0.3 s) and one-point
  ``suspension-ctrl spectrum`` (<= 0.5 s), best of several fresh processes;
* scaling of one large SDOF sweep: serial, 1 and 2 local processes, a Dask
  ``LocalCluster`` with 1 and 2 workers, each checked bit for bit against serial;
* memory per task, and the plan for a 10^8-point study from the measured costs.

The accuracy of each engine against independent references is measured by the other
benchmarks (``bench_sdof_spectrum.py``, ``bench_quarter_car.py``, ``bench_bistate.py``);
this one times the same grids.

Run ``.venv/bin/python benchmarks/bench_scale.py`` (``--quick`` for smaller sweeps).
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import time
import tracemalloc

import numpy as np

from suspension_ctrl import hybrid, sweep
from suspension_ctrl.analysis.quarter_car import quarter_car_spectrum
from suspension_ctrl.analysis.spectra import (
    MAIN_QUANTITIES,
    SDOF_SECONDS_PER_POINT,
    sdof_spectrum_kernel,
    sdof_spectrum_sweep,
    spectrum_rows,
)

TARGETS = {"sdof": 5e-6, "quarter_car": 20e-6, "bistate": 0.5e-3}


def best_of(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best


def verdict(value: float, target: float) -> str:
    return "MET" if value <= target else "NOT MET"


def fresh(code: list[str], repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run(code, check=True, capture_output=True)
        best = min(best, time.perf_counter() - t)
    return best


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="smaller sweeps")
    args = ap.parse_args()
    t_start = time.perf_counter()
    print(f"python {platform.python_version()}, numpy {np.__version__}, "
          f"{os.cpu_count()} cores, {platform.machine()}")
    lines = []

    # ---- cost per point ------------------------------------------------------------
    ratio = np.geomspace(0.1, 100.0, 1334)
    zeta = np.array([0.1, 0.3, 0.9])
    n_sdof = ratio.size * zeta.size
    sdof_spectrum_sweep(ratio[:10], zeta, MAIN_QUANTITIES, progress=False)
    t = best_of(lambda: sdof_spectrum_sweep(ratio, zeta, MAIN_QUANTITIES, progress=False), 3)
    c_sdof = t / n_sdof
    lines.append(("SDOF spectrum (1334 r x 3 zeta)", c_sdof, TARGETS["sdof"], "s/pt"))

    r_qc = np.geomspace(0.3, 100.0, 1000)
    z_qc = np.array([0.2, 0.4])
    quarter_car_spectrum(r_qc[:5], z_qc)
    t = best_of(lambda: quarter_car_spectrum(r_qc, z_qc), 3)
    c_qc = t / (r_qc.size * z_qc.size)
    lines.append(("quarter-car spectrum (1000 r x 2 zeta)", c_qc, TARGETS["quarter_car"],
                  "s/pt"))

    r_bs = np.geomspace(0.1, 100.0, 12 if args.quick else 40)
    for damper in ("jounce-rebound", "switched"):
        hybrid.bistate_spectrum(r_bs[:2], [0.2], [0.5], damper=damper)
        t = best_of(lambda d=damper: hybrid.bistate_spectrum(r_bs, [0.2, 0.5], [0.0, 0.5],
                                                             damper=d), 2)
        c = t / (r_bs.size * 4)
        lines.append((f"bi-state SDOF, {damper} ({r_bs.size} r x 2 zeta x 2 alpha)", c,
                      TARGETS["bistate"], "s/pt"))

    # ---- the command line's rows against the computation -----------------------------
    points, res = sdof_spectrum_sweep(ratio, zeta, MAIN_QUANTITIES, progress=False)
    cols = dict(res.columns)
    cols["status"] = res.status.astype(object)
    t_rows = best_of(lambda: spectrum_rows(points, cols, model="sdof", damper="linear",
                                           method="exact").to_json(), 3)
    t_comp = c_sdof * n_sdof
    row_ratio = t_rows / t_comp

    # ---- start-up ------------------------------------------------------------------
    exe = sys.executable
    cli = [exe, "-m", "suspension_ctrl", "spectrum", "--ratio", "2", "--zeta", "0.3",
           "--format", "json"]
    t_import = fresh([exe, "-c", "import suspension_ctrl"], 5)
    t_cli = fresh(cli, 5)
    t_python = fresh([exe, "-c", "pass"], 5)

    print("\n" + "=" * 86)
    print(f"{'cost':<52}{'measured':>12}{'target':>12}   goal")
    print("-" * 86)
    for name, val, target, _ in lines:
        print(f"{name:<52}{val * 1e6:>9.2f} us{target * 1e6:>9.1f} us   {verdict(val, target)}")
    print(f"{'CLI JSON rows / computation (4002 SDOF points)':<52}{row_ratio:>11.2f}x"
          f"{2.0:>11.1f}x   {verdict(row_ratio, 2.0)}")
    print(f"{'  rows ' + f'{t_rows / n_sdof * 1e6:.2f} us/row':<52}")
    print(f"{'import suspension_ctrl (fresh process)':<52}{t_import:>10.3f} s{0.3:>10.1f} s"
          f"   {verdict(t_import, 0.3)}")
    print(f"{'suspension-ctrl spectrum, one point (fresh process)':<52}{t_cli:>10.3f} s"
          f"{0.5:>10.1f} s   {verdict(t_cli, 0.5)}")
    print(f"{'  (python -c pass: ' + f'{t_python:.3f} s)':<52}")
    print("=" * 86)

    # ---- scaling ---------------------------------------------------------------------
    n_big = 100_000 if args.quick else 400_000
    chunk = sweep.chunk_size(SDOF_SECONDS_PER_POINT)
    rr = np.geomspace(0.1, 100.0, n_big // 4)
    zz = np.array([0.05, 0.3, 0.9, 2.0])
    print(f"\nscaling: SDOF sweep of {rr.size * zz.size:,} points, {chunk:,} points per task "
          f"({-(-rr.size * zz.size // chunk)} tasks)")
    _, serial = sdof_spectrum_sweep(rr, zz, MAIN_QUANTITIES, progress=False)

    def timed(executor, label):
        t = time.perf_counter()
        _, out = sdof_spectrum_sweep(rr, zz, MAIN_QUANTITIES, executor=executor, progress=False)
        dt = time.perf_counter() - t
        same = all(np.array_equal(out.columns[k], serial.columns[k], equal_nan=True)
                   for k in serial.columns)
        return label, dt, same

    runs = [timed(None, "serial")]
    runs.append(timed(1, "1 process"))
    runs.append(timed(2, "2 processes"))
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        print("  (dask.distributed not installed: no cluster runs)")
    else:
        for nw in (1, 2):
            with LocalCluster(n_workers=nw, threads_per_worker=1, processes=True,
                              dashboard_address=None) as lc, Client(lc) as client:
                client.run(lambda: __import__("suspension_ctrl.analysis.spectra"))
                runs.append(timed(client, f"Dask LocalCluster, {nw} worker{'s' * (nw > 1)}"))
    base = runs[0][1]
    for label, dt, same in runs:
        print(f"  {label:<32}{dt:>8.2f} s   {dt / (rr.size * zz.size) * 1e6:6.2f} us/pt"
              f"   speed-up {base / dt:4.2f}x   identical to serial: {same}")

    # ---- memory per task and the 10^8-point plan --------------------------------------
    task_r = np.geomspace(0.1, 100.0, chunk)
    task = {"ratio": task_r, "zeta": np.full(chunk, 0.3)}
    tracemalloc.start()
    sdof_spectrum_kernel(**task, quantities=MAIN_QUANTITIES)
    _, peak_bytes = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    n_study = 10**8
    tasks = -(-n_study // chunk)
    per_worker_h = n_study * c_sdof / 3600.0
    print(f"\nmemory per task ({chunk:,} SDOF points, r log-spaced in [0.1, 100]): "
          f"{peak_bytes / 2**20:.0f} MiB peak (numpy allocations)")
    print(f"10^8-point SDOF study: {tasks:,} tasks of {chunk:,} points; at {c_sdof * 1e6:.2f} "
          f"us/pt, {per_worker_h:.2f} h on one worker, {per_worker_h / 16 * 60:.1f} min on 16")
    print(f"\ntotal benchmark time {time.perf_counter() - t_start:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
