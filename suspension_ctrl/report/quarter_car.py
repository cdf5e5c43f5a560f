"""Chapter 6 of the report: the quarter car (reference section 3.4)."""

from __future__ import annotations

import math

import numpy as np

from suspension_ctrl.report.approximations import agreement_range
from suspension_ctrl.report.document import Report, peak, pyplot


def section_quarter_car(rep: Report) -> None:
    """Section 3.4: the quarter car, its modes, figs 3.11 and 3.14, tyre contact."""
    from suspension_ctrl.analysis.quarter_car import (
        lift_off_speed,
        quarter_car_spectrum,
        tyre_contact,
    )
    from suspension_ctrl.engine import modal
    from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QuarterCar
    from suspension_ctrl.roads.profiles import VersedSineBump

    plt = pyplot()
    rep.add("## 6. The quarter car (section 3.4, figures 3.11 and 3.14)\n")
    rep.add(
        "Sprung mass on the suspension spring and damper, unsprung mass on the tyre "
        "spring, point contact. Mass ratio `mu/ms = 0.1`, stiffness ratio `kt/ks = 10`. "
        "Exact response by modal superposition (`suspension_ctrl.engine.modal`); normalised by "
        "the springs-in-series bounce frequency `wn1^2 = ks kt / ((ks + kt) ms)` "
        "(eq. 3.19), `r = w/wn1`."
    )
    car = QuarterCar.from_ratios(zeta=0.3, mass_ratio=0.1, stiffness_ratio=10.0,
                                 bounce_frequency=1.2, sprung_mass=300.0)
    modes = car.modes()
    lines = ["| mode | exact f [Hz] | estimate f [Hz] | error | exact zeta | estimate zeta "
             "| error |", "|---|---|---|---|---|---|---|"]
    for name, md in modes.items():
        lines.append(
            f"| {name} | {md['fn']:.4f} | {md['wn_estimate'] / (2 * math.pi):.4f} | "
            f"{100 * md['wn_error']:+.2f} % | {md['zeta']:.4f} | {md['zeta_estimate']:.4f} | "
            f"{100 * md['zeta_error']:+.1f} % |"
        )
    rep.add("Modes of a car with ms = 300 kg, fn1 = 1.2 Hz, zeta = 0.3 (estimates: eq. "
            "3.19-3.22, springs in series for bounce, body fixed for wheel hop):\n")
    rep.add("\n".join(lines))
    hop_ratio = modes["wheel_hop"]["wn"] / car.bounce_wn

    # fig 3.11: forces at zeta = 0.3, r = 10
    r, zeta = 10.0, 0.3
    a, b, c, d = car.matrices(normalised=True)
    m = modal.modal_response(a[None], b[None], c[None], d[None], np.array([r]))
    tau = np.linspace(0, 2.5, 1500)
    h = modal.response(m, modal.TWO_PI * tau / r)[0]
    ks_n = car.suspension_stiffness / (car.sprung_mass * car.bounce_wn**2)
    kt_n = car.tyre_stiffness / (car.sprung_mass * car.bounce_wn**2)
    mu_n = car.unsprung_mass / car.sprung_mass
    fig, ax = plt.subplots(figsize=(7.5, 4.4), layout="constrained")
    body = h[QC_OUTPUTS.index("xs_ddot")]  # force on the sprung mass over ms wn1^2 hb
    tyre = kt_n * h[QC_OUTPUTS.index("tyre_force")]
    wheel = mu_n * h[QC_OUTPUTS.index("xu_ddot")]
    ax.plot(tau, tyre, label="tyre force on the wheel")
    ax.plot(tau, wheel, label="force accelerating the unsprung mass")
    ax.plot(tau, body, "k", lw=1.5, label="suspension force on the body")
    ax.axvline(1.0, color="0.6", ls=":", lw=0.8)
    ax.set_xlabel(r"time $t/t_p$")
    ax.set_ylabel(r"force $/(m_s \omega_{n1}^2 h_b)$")
    ax.set_title(rf"quarter car, $\zeta$ = {zeta}, $\omega/\omega_{{n1}}$ = {r:g}")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    rep.figure(fig, "fig3_11_quarter_car_forces",
               "Forces in the quarter car: most of the tyre force goes into accelerating the "
               "wheel (two-stage isolation).")
    del ks_n

    # fig 3.14: QC vs SDOF peak acceleration
    ratio = np.geomspace(0.3, 100, 300)
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.4), layout="constrained", sharey=True)
    rows = []
    for ax, z in zip(axes, (0.2, 0.4), strict=True):
        qc = quarter_car_spectrum(ratio, [z])["peak_acceleration"].values[:, 0]
        sd = peak("acceleration", ratio, z)
        ax.loglog(ratio, qc, label="quarter car")
        ax.loglog(ratio, sd, "--", label="SDOF")
        ax.axvline(hop_ratio, color="0.5", ls=":", lw=1, label="wheel hop / bounce")
        ax.set_xlabel(r"frequency ratio $\omega/\omega_{n1}$")
        ax.set_title(rf"$\zeta$ = {z}")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        i = int(np.argmax(qc))
        lo5, hi5 = agreement_range(ratio, qc / sd, 0.05)
        lo10, hi10 = agreement_range(ratio, qc / sd, 0.10)
        slope = np.gradient(np.log(qc), np.log(ratio))
        lo_l, hi_l = agreement_range(ratio, slope, 0.2)
        rows.append((z, float(ratio[i]), float(qc[i]), lo5, hi5, lo10, hi10, lo_l, hi_l))
    axes[0].set_ylabel(r"peak sprung acceleration $/(\omega_{n1}^2 h_b)$")
    rep.figure(fig, "fig3_14_quarter_car_vs_sdof",
               "Peak sprung acceleration: quarter car (mu/ms = 0.1, kt/ks = 10) against the SDOF.")
    lines = ["| zeta | largest peak at r | value | QC = SDOF within 5 % | within 10 % | "
             "QC proportional to r (log slope 0.8-1.2) |", "|---|---|---|---|---|---|"]
    for z, rp, vp, a5, b5, a10, b10, al, bl in rows:
        lines.append(f"| {z} | {rp:.2f} | {vp:.3f} | {a5:.2f}-{b5:.2f} | {a10:.2f}-{b10:.2f} | "
                     f"{al:.2f}-{bl:.2f} |")
    rep.add("\n".join(lines))
    rep.add(f"\nExact wheel-hop to bounce frequency ratio: {hop_ratio:.2f}.")
    for z, rp, *_ in rows:
        rep.claim(
            section="3.4.4",
            claim=f"quarter car peak sprung acceleration is largest near r = 12 (zeta {z})",
            reference="about 12",
            exact=f"r = {rp:.2f} (wheel hop / bounce = {hop_ratio:.2f})",
            verdict="agrees" if 10 <= rp <= 14 else "differs",
            values={"ratio": rp},
        )
    z, _, _, a5, b5, a10, b10, al, bl = rows[0]
    rep.claim(
        section="3.4.4",
        claim="for 3 < r < 10 the quarter car follows the SDOF's proportional law (zeta 0.2)",
        reference="3 < r < 10",
        exact=f"QC peak grows like r (log slope 0.8-1.2) for r in {al:.2f}-{bl:.2f}; equals "
        f"the exact SDOF within 10 % for r in {a10:.2f}-{b10:.2f} (5 %: {a5:.2f}-{b5:.2f})",
        verdict="agrees" if al <= 3.5 and bl >= 9 else "partly",
        values={"linear_range": [al, bl], "sdof_range_10": [a10, b10]},
    )

    bump = VersedSineBump(height=0.06, length=0.45)
    speeds = np.geomspace(0.5, 15, 120)
    tc = tyre_contact(car, bump, speeds)
    v_off = lift_off_speed(car, bump)
    fig, ax = plt.subplots(figsize=(7, 4.2), layout="constrained")
    ax.plot(speeds * 3.6, tc["min_contact_force"].values / tc.attrs["static_load"])
    ax.axhline(0, color="k", lw=0.8)
    if np.isfinite(v_off):
        ax.axvline(v_off * 3.6, color="C3", ls="--", label=f"lift-off from {3.6 * v_off:.1f} km/h")
        ax.legend()
    ax.set_xlabel("speed [km/h]")
    ax.set_ylabel("least tyre contact force / static load")
    ax.set_title("thesis car over a 0.45 m x 0.06 m versed-sine bump")
    ax.grid(alpha=0.3)
    rep.figure(fig, "tyre_contact", "Least tyre contact force over the run against speed.")
    rep.add(f"The tyre first leaves the road at {v_off:.3f} m/s ({3.6 * v_off:.2f} km/h) for "
            "this car and bump; the reference's test speeds were 4-30 km/h.")
