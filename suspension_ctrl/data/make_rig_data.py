"""Write the example rig records: the reference study's fitted damper on a harmonic rig.

The damper of eq. 4.4 (rebound 5.1 N s/mm up to 170 mm/s, 1.5 N s/mm beyond; jounce
1.9 N s/mm down to -120 mm/s, 0.4 N s/mm beyond) in series with a 1.5 kN/mm compliance
(the hysteresis of figure 4.5), driven at 30 mm amplitude and 0.5, 1, 2 and 4 Hz, with
Gaussian noise of 15 N on the force and 0.01 mm on the displacement (fixed seeds). Run
``python -m suspension_ctrl.data.make_rig_data`` to regenerate ``rig_*.csv`` in
``suspension_ctrl/data/rig``; a test
checks the committed files are what this script writes.
"""

from __future__ import annotations

import sys
from pathlib import Path

from suspension_ctrl.data import example_path
from suspension_ctrl.hybrid import PiecewiseLinearDamper
from suspension_ctrl.measurements.rig import SeriesStiffness, harmonic_test

HERE = example_path("rig")
AMPLITUDE = 0.030  # m
FREQUENCIES = (0.5, 1.0, 2.0, 4.0)  # Hz
STIFFNESS = 1.5e6  # N/m, in series with the damper
FORCE_NOISE = 15.0  # N
DISPLACEMENT_NOISE = 1e-5  # m


def name(freq: float) -> str:
    """File name of the record at ``freq`` [Hz]."""
    return f"rig_{freq:g}hz.csv".replace(".", "p", 1).replace("pcsv", ".csv")


def write(folder: Path = HERE) -> list[Path]:
    """Write every record into ``folder``; returns the paths."""
    damper = PiecewiseLinearDamper.thesis_fitted()
    out = []
    for i, f in enumerate(FREQUENCIES):
        rec = harmonic_test(damper, AMPLITUDE, f, cycles=2, samples_per_cycle=500,
                            hysteresis=SeriesStiffness(STIFFNESS), force_noise=FORCE_NOISE,
                            displacement_noise=DISPLACEMENT_NOISE, seed=1000 + i)
        out.append(rec.to_csv(folder / name(f), displacement_unit="mm", force_unit="N"))
    return out


if __name__ == "__main__":
    folder = Path(sys.argv[1]) if len(sys.argv) > 1 else HERE
    for p in write(folder):
        print(p)
