"""Chapter 4 of the reference study in the report: characterising a damper on a rig.

The example rig records (``suspension_ctrl/data/rig/``, written by ``make_rig_data.py`` from the
reference's fitted damper with a series compliance and noise) are read back, a
piece-wise linear damper is fitted to them (:func:`suspension_ctrl.measurements.rig.fit_records`)
and driven over the bump. Used by :mod:`suspension_ctrl.report`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl import hybrid
from suspension_ctrl.data import example_path
from suspension_ctrl.measurements.rig import fit_records, read_rig_csv

if TYPE_CHECKING:
    from suspension_ctrl.report.document import Report

EXAMPLE = example_path("rig")


def section_damper(rep: Report) -> None:
    """Figures 4.6-4.8 from the example records, the fit, and the fitted damper on a car."""
    from suspension_ctrl.models.quarter_car import QuarterCar
    from suspension_ctrl.models.sdof import SDOF
    from suspension_ctrl.report.document import pyplot
    from suspension_ctrl.roads.profiles import VersedSineBump

    plt = pyplot()
    files = sorted(EXAMPLE.glob("rig_*.csv"), key=lambda p: float(
        p.stem.split("_")[1].replace("hz", "").replace("p", ".")))
    if not files:
        rep.add("## 7. Damper characterisation\n\nThe example rig records are missing "
                "(run `python -m suspension_ctrl.data.make_rig_data`).")
        return
    records = [read_rig_csv(p) for p in files]
    freqs = [p.stem.split("_")[1].replace("hz", " Hz").replace("p", ".") for p in files]
    rep.add("## 7. Damper characterisation on a rig (chapter 4, figures 4.6-4.8)\n")
    rep.add(
        "The example records in `suspension_ctrl/data/rig/` come from the reference's "
        "fitted damper "
        "(eq. 4.4) in series with a 1.5 kN/mm compliance (hysteresis, as in figure 4.5), "
        "driven at 30 mm amplitude and 0.5-4 Hz, with 15 N of force noise and 0.01 mm of "
        "displacement noise. The fit (`suspension-ctrl fit-damper suspension_ctrl/data/rig/*.csv`) "
        "takes velocities from the displacement (Savitzky-Golay derivative, zero phase) and "
        "fits a continuous piece-wise linear curve through the origin, its breakpoints "
        "estimated (variable projection), the number of regions per side chosen by BIC."
    )
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    for rec, lab in zip(records, freqs, strict=True):
        rec.plot(axes[0], "displacement", lw=0.8, label=lab)
        rec.plot(axes[1], "velocity", lw=0.8, label=lab)
    axes[0].set_title("force against displacement (fig. 4.6)")
    axes[1].set_title("force against velocity (fig. 4.7)")
    axes[0].legend(fontsize=8)
    rep.figure(fig, "fig4_6_4_7_rig_loops",
               "Figs. 4.6 and 4.7: the example rig records, force against displacement and "
               "against velocity; the loops open with frequency (the series compliance).")

    fit = fit_records(records)
    rig = fit.in_rig_units()
    true_b = [-120.0, 0.0, 170.0]
    true_c = [0.4, 1.9, 5.1, 1.5]
    vel = np.concatenate([r.velocity() for r in records])
    force = np.concatenate([r.force for r in records])
    fig, ax = plt.subplots(figsize=(7.5, 4.8), layout="constrained")
    fit.plot(vel, force, ax=ax)
    grid = np.linspace(vel.min(), vel.max(), 400)
    ax.plot(1e3 * grid, hybrid.PiecewiseLinearDamper.thesis_fitted().characteristic()[
        "after"].force(grid), "k--", lw=1.0, label="eq. 4.4 (the generating damper)")
    ax.legend(fontsize=8)
    ax.set_title("fitted piece-wise linear damper (fig. 4.8)")
    rep.figure(fig, "fig4_8_fitted_damper",
               "Fig. 4.8: the fitted force-velocity curve over the rig data, with the damper "
               "that generated them.")
    rows = ["| | fitted | standard error | generating (eq. 4.4) |", "|---|---|---|---|"]
    for k, (b, e) in enumerate(zip(rig["breakpoints"], rig["breakpoint_stderr"],
                                   strict=True)):
        ref = true_b[k] if len(rig["breakpoints"]) == 3 else "-"
        rows.append(f"| breakpoint {k + 1} [mm/s] | {b:.2f} | {e:.2f} | {ref} |")
    for k, (c, e) in enumerate(zip(rig["coefficients"], rig["coefficient_stderr"],
                                   strict=True)):
        ref = true_c[k] if len(rig["coefficients"]) == 4 else "-"
        rows.append(f"| slope {k + 1} [N s/mm] | {c:.4f} | {e:.4f} | {ref} |")
    rep.add(
        f"BIC chose {fit.regions_per_side} regions per side "
        f"({', '.join(f'{n}: {b:.1f}' for n, b in sorted(fit.criterion.items()))}); RMS "
        f"residual {rig['rms_residual']:.1f} N over {rig['n_samples']} samples (the noise "
        "and the hysteresis loops):\n"
    )
    rep.add("\n".join(rows))

    # the fitted damper over the bump, against a linear damper of equal rebound slope
    bump = VersedSineBump(0.06, 0.45)
    rebound = 1e3 * rig["coefficients"][len(rig["coefficients"]) // 2]  # first rebound slope
    sdof = SDOF.from_physical(300.0, 2.0e4, 0.0)
    car = QuarterCar(300.0, 30.0, 2.0e4, 0.0, 2.0e5)
    speeds = np.linspace(0.5, 10.0, 12)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained")
    summary = []
    for ax, system, out, title in ((axes[0], sdof, "acceleration", "SDOF, 300 kg, 20 kN/m"),
                                   (axes[1], car, "body_acceleration",
                                    "quarter car, 300 + 30 kg, 20 + 200 kN/m")):
        fitted = [hybrid.bump_response(system, fit.damper, bump, s).peaks[out]
                  for s in speeds]
        linear = [hybrid.bump_response(system, hybrid.LinearDamper(rebound), bump, s).peaks[out]
                  for s in speeds]
        ax.plot(3.6 * speeds, fitted, "o-", label="fitted piece-wise linear damper")
        ax.plot(3.6 * speeds, linear, "s--", label=f"linear, {rebound / 1e3:.2f} N s/mm")
        ax.set_xlabel("speed [km/h]")
        ax.set_ylabel("peak body acceleration [m/s$^2$]")
        ax.set_title(title)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        summary.append((title, np.array(fitted) / np.array(linear)))
    rep.figure(fig, "fitted_damper_over_the_bump",
               "The fitted damper over a 0.45 m x 0.06 m versed sine against a linear damper "
               "with its rebound coefficient, SDOF and quarter car (exact, event-driven).")
    rep.add("Peak body acceleration of the fitted damper over the linear one: " + "; ".join(
        f"{t}: {r.min():.2f}-{r.max():.2f}" for t, r in summary) + " over 1.8-36 km/h.")
