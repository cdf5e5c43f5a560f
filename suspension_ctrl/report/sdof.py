"""Chapters 1-4 of the report: the SDOF over the versed sine (reference chapter 3.1-3.2)."""

from __future__ import annotations

import math

import numpy as np

from suspension_ctrl.analysis.spectra import shock_spectrum
from suspension_ctrl.engine import closed_form, stepping
from suspension_ctrl.report.document import Report, optimal_zeta, peak, pyplot, rk4_peak


def section_time_histories(rep: Report) -> None:
    """Figures 2.3/2.4: exact time histories beside the reference's RK4 samples."""
    plt = pyplot()
    rep.add("## 1. Time histories (figures 2.3 and 2.4)\n")
    rep.add(
        "The SDOF `z'' + 2 zeta wn z' + wn^2 z = -y''` with a versed-sine bump "
        "`y = hb/2 (1 - cos w t)`, `0 <= t <= tp`, from rest; `x = z + y`. Lines: the "
        "exact closed form (SymPy, Laplace transform and partial fractions). Markers: "
        "fixed-step RK4 with step `tp/10`, the reference study's method."
    )
    fig, axes = plt.subplots(3, 2, figsize=(10, 8), sharex="col", layout="constrained")
    rows = []
    for col, r in enumerate((10.0, 0.5)):
        zeta = 0.3
        tau = np.linspace(0, 1 + 1.5 * r if r > 1 else 4.0, 2000)
        ex = closed_form.normalised_response(r, zeta, tau)
        rk = stepping.rk4_thesis(r, zeta, duration=float(tau[-1]))
        for row, (key, label) in enumerate(
            (("x", r"$x/h_b$"), ("x_d", r"$\dot x/(\omega_n h_b)$"),
             ("x_dd", r"$\ddot x/(\omega_n^2 h_b)$"))
        ):
            ax = axes[row, col]
            ax.plot(tau, ex[key], label="exact")
            every = max(1, rk.tau.size // 80)
            ax.plot(rk.tau, getattr(rk, key), "o", ms=3.5, markevery=every,
                    label="RK4, step tp/10" + (f" (1 in {every} shown)" if every > 1 else ""))
            if key == "x":
                ax.plot(tau, ex["y"], "--", color="0.5", lw=0.9, label=r"bump $y/h_b$")
            ax.set_ylabel(label)
            ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
            ax.grid(alpha=0.3)
        axes[0, col].set_title(rf"$t_n/t_p = {r:g}$, $\zeta = {zeta}$")
        axes[-1, col].set_xlabel(r"time $t/t_p$")
        axes[0, col].legend(fontsize=8)
        pk = closed_form.normalised_peaks(r, zeta)
        rkp = rk.sampled_peaks()
        for q in ("acceleration", "displacement"):
            e = float(pk[q].peak)
            rows.append((r, q, e, rkp[q], (rkp[q] - e) / e))
    rep.figure(fig, "fig2_3_time_histories", "Exact response and RK4 samples, zeta = 0.3.")
    lines = ["| tn/tp | peak of | exact | RK4 tp/10 samples | RK4 error |", "|---|---|---|---|---|"]
    for r, q, e, k, err in rows:
        lines.append(f"| {r:g} | {q} | {e:.6f} | {k:.6f} | {100 * err:+.2f} % |")
    rep.add("\n".join(lines))
    rep.add(
        "\nRK4 at `tp/10` is accurate at the samples, but at `tn/tp = 10` ten samples "
        "across the bump miss the acceleration peak, so peaks read off the samples are "
        "low by the amount shown. With 10 steps per bump RK4 is also unstable for "
        f"`w/wn < {_rk4_stability_ratio(0.3):.3f}` at zeta = 0.3 (`wn h > 2.79`): the "
        "reference's long-bump curves cannot have come from that step."
    )


def _rk4_stability_ratio(zeta: float) -> float:
    from scipy.optimize import brentq

    def f(r: float) -> float:
        return stepping.rk4_amplification(2 * math.pi / (10 * r), zeta) - 1.0

    return float(brentq(f, 0.05, 2.0))


def section_displacement(rep: Report) -> None:
    """Figures 3.1/3.2: peak displacement spectra and the optimum damping ratio."""
    plt = pyplot()
    rep.add("## 2. Peak displacement (figures 3.1 and 3.2)\n")
    ratio = np.geomspace(0.05, 100, 600)
    spec = shock_spectrum(ratio, [0.0, 0.3, 0.9])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    spec.plot("displacement", x="period_ratio", ax=axes[0])
    spec.plot("displacement", x="ratio", ax=axes[1])
    rk_r = np.geomspace(0.25, 100, 14)
    for z, colour in zip((0.0, 0.3, 0.9), ("C0", "C1", "C2"), strict=True):
        axes[1].plot(rk_r, [rk4_peak("displacement", r, z) for r in rk_r], "x",
                     color=colour, ms=5)
    axes[1].plot([], [], "kx", label="RK4 tp/10, sampled")
    axes[1].legend()
    axes[0].set_title("against tp/tn")
    axes[1].set_title("against w/wn")
    rep.figure(fig, "fig3_1_displacement_spectrum",
               "Exact peak absolute displacement |x|max/hb (lines); crosses: RK4 tp/10.")

    fig, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    zeta = np.linspace(0, 1.0, 201)
    for r in (0.5, 1.0, 2.0, 5.0, 10.0):
        p = peak("displacement", r, zeta)
        ax.plot(zeta, p / p[0], label=rf"$\omega/\omega_n$ = {r:g}")
    ax.set_xlabel(r"damping ratio $\zeta$")
    ax.set_ylabel(r"$|x|_{max}(\zeta)\,/\,|x|_{max}(\zeta=0)$")
    ax.grid(alpha=0.3)
    ax.legend()
    rep.figure(fig, "fig3_2b_displacement_vs_zeta",
               "Peak displacement against damping ratio, normalised by the undamped peak.")

    z_opt, p_opt = optimal_zeta("displacement", 10.0)
    zg = np.round(np.arange(0.0, 1.0001, 0.01), 2)
    rk_vals = np.array([rk4_peak("displacement", 10.0, z) for z in zg])
    z_rk = float(zg[int(np.argmin(rk_vals))])
    p0 = float(peak("displacement", 10.0, 0.0))
    rep.add(
        f"At `w/wn = 10` the exact peak displacement is least at **zeta = {z_opt:.4f}** "
        f"({p_opt:.5f} hb, {100 * (1 - p_opt / p0):.1f} % below the undamped "
        f"{p0:.5f} hb). The reference's method (RK4 tp/10, peaks off the samples, zeta in "
        f"steps of 0.01) puts the optimum at zeta = {z_rk:.2f}."
    )
    rep.claim(
        section="3.2.1",
        claim="for w/wn = 10 the peak displacement has an optimal damping ratio",
        reference="about 0.25",
        exact=f"{z_opt:.4f} (reference's method, RK4 tp/10 sampled: {z_rk:.2f})",
        verdict="agrees" if abs(z_opt - 0.25) < 0.03 else "differs",
        values={"zeta_opt": z_opt, "zeta_opt_rk4_tp10": z_rk, "peak_at_opt": p_opt},
    )
    long_r = 0.5
    pz = peak("displacement", long_r, zeta)
    mono = bool(np.all(np.diff(pz) <= 1e-12))
    rep.claim(
        section="3.2.1",
        claim="for a long bump the effect of damping on peak displacement is beneficial "
        "but small",
        reference="qualitative",
        exact=f"w/wn = {long_r}: peak falls monotonically={mono}, by "
        f"{100 * (1 - pz[-1] / pz[0]):.1f} % from zeta 0 to 1",
        verdict="agrees" if mono else "differs",
        values={"ratio": long_r, "relative_drop": float(1 - pz[-1] / pz[0])},
    )
    r_small = 0.05
    pd = float(peak("displacement", r_small, 0.3))
    rep.claim(
        section="3.2.1",
        claim="for a long bump (tp >> tn) the peak displacement tends to the bump height",
        reference="x/hb -> 1",
        exact=f"{pd:.5f} at w/wn = {r_small}, zeta = 0.3",
        verdict="agrees" if abs(pd - 1) < 0.01 else "differs",
        values={"peak_displacement": pd},
    )


def section_acceleration(rep: Report) -> None:
    """Figure 3.3: peak acceleration spectra and the effect of damping."""
    plt = pyplot()
    rep.add("## 3. Peak acceleration (figure 3.3)\n")
    ratio = np.geomspace(0.05, 100, 600)
    spec = shock_spectrum(ratio, [0.0, 0.3, 0.9])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    spec.plot("acceleration", x="ratio", ax=axes[0])
    axes[0].set_yscale("log")
    rk_r = np.geomspace(0.25, 100, 14)
    for z, colour in zip((0.0, 0.3, 0.9), ("C0", "C1", "C2"), strict=True):
        axes[0].plot(rk_r, [rk4_peak("acceleration", r, z) for r in rk_r], "x",
                     color=colour, ms=5)
    axes[0].plot([], [], "kx", label="RK4 tp/10, sampled")
    axes[0].legend()
    zeta = np.linspace(0, 1.0, 201)
    for r in (0.5, 1.0, 2.0, 3.0, 5.0, 10.0):
        axes[1].plot(zeta, peak("acceleration", r, zeta), label=rf"$\omega/\omega_n$ = {r:g}")
    axes[1].set_xlabel(r"damping ratio $\zeta$")
    axes[1].set_ylabel(r"peak acceleration $|\ddot x|_{max}/(\omega_n^2 h_b)$")
    axes[1].set_yscale("log")
    axes[1].grid(alpha=0.3, which="both")
    axes[1].legend(fontsize=8)
    rep.figure(fig, "fig3_3_acceleration_spectrum",
               "(a) Exact peak acceleration against w/wn; crosses: RK4 tp/10. "
               "(b) against zeta at fixed w/wn.")

    # claim: peak acceleration proportional to zeta at r = 10
    zs = np.linspace(0.1, 0.9, 9)
    acc = peak("acceleration", 10.0, zs)
    k = acc / (zs * 10.0)
    rep.claim(
        section="3.2.2",
        claim="for w/wn = 10 the peak acceleration increases in proportion to zeta",
        reference="proportional",
        exact=f"peak/(zeta w/wn) over zeta 0.1-0.9 ranges {k.min():.3f}-{k.max():.3f} "
        f"(largest at zeta 0.1)",
        verdict=f"approximately for zeta >= 0.3 (ratio <= {k[zs >= 0.3 - 1e-9].max():.2f}); "
        "at small zeta a damping-independent term dominates",
        values={"zeta": zs.tolist(), "peak_over_zeta_r": k.tolist()},
    )
    rows = []
    for r in (0.5, 1.0, 2.0, 3.0):
        a = peak("acceleration", r, zeta[zeta <= 0.9])
        rows.append((r, float(a.min()), float(a.max())))
    spread = ", ".join(f"w/wn={r:g}: {lo:.3f}-{hi:.3f}" for r, lo, hi in rows)
    worst = max(hi / lo for _, lo, hi in rows)
    rep.claim(
        section="3.2.2",
        claim="for w/wn < 3 the peak acceleration is largely unaffected by zeta (0-0.9)",
        reference="qualitative",
        exact=f"range over zeta 0-0.9: {spread}",
        verdict=f"differs: damping changes the peak by a factor up to {worst:.2f}",
        values={"ranges": rows},
    )
    rs = np.array([0.02, 0.05, 0.1])
    ratios = {z: peak("acceleration", rs, z) / rs**2 for z in (0.0, 0.3, 0.9)}
    rep.claim(
        section="3.2.2",
        claim="for a long bump the peak acceleration is nearly proportional to r^2 and "
        "little affected by damping",
        reference="qualitative",
        exact="peak/r^2 at r = 0.02, 0.05, 0.1: "
        + "; ".join(f"zeta {z:g}: " + ", ".join(f"{v:.3f}" for v in vals)
                    for z, vals in ratios.items())
        + " (the input's own peak is r^2/2)",
        verdict="proportional to r^2, but the constant depends on zeta: the versed sine's "
        "acceleration jumps at the bump's ends and the mass overshoots",
        values={"ratio": rs.tolist(), **{f"zeta_{z:g}": v.tolist() for z, v in ratios.items()}},
    )
    rs = np.array([30.0, 100.0, 300.0])
    a = peak("acceleration", rs, 0.3)
    rep.claim(
        section="3.2.2",
        claim="for a short bump the peak acceleration is nearly proportional to w/wn",
        reference="qualitative",
        exact="peak/(zeta r) at zeta 0.3, r = 30, 100, 300: "
        + ", ".join(f"{v:.4f}" for v in a / (0.3 * rs)),
        verdict="agrees",
        values={"peak_over_zeta_r": (a / (0.3 * rs)).tolist()},
    )
    # where the peak acceleration occurs during the bump for every damping ratio
    zgrid = np.linspace(0.05, 1.0, 96)
    rgrid = np.geomspace(0.2, 20, 400)
    pk = closed_form.normalised_peaks(rgrid[:, None], zgrid[None, :],
                                      ["acceleration"])["acceleration"]
    during = pk.primary >= pk.residual
    all_during = np.all(during, axis=1)
    idx = np.flatnonzero(~all_during)
    r_min = float(rgrid[idx[-1] + 1]) if idx.size else float(rgrid[0])
    rep.claim(
        section="3.2.4",
        claim="for a short bump the peak acceleration occurs during the bump regardless "
        "of damping",
        reference="r >> 1",
        exact=f"true for every zeta in [0.05, 1] once w/wn >= {r_min:.3f}",
        verdict="agrees",
        values={"ratio_min": r_min},
    )


def section_forces(rep: Report) -> None:
    """Figures 3.4/3.5: spring and damper forces."""
    plt = pyplot()
    rep.add("## 4. Spring and damper forces (figures 3.4 and 3.5)\n")
    rep.add(
        "Forces on the mass over `k hb`: spring `-z/hb`, damper `-2 zeta z'/(wn hb)`, "
        "their sum the transmitted force `x''/(wn^2 hb)`."
    )
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for ax, r in zip(axes, (10.0, 0.2), strict=True):
        zeta = 0.3
        tau = np.linspace(0, 1 + (1.5 * r if r > 1 else 1.0), 2000)
        ex = closed_form.normalised_response(r, zeta, tau)
        ax.plot(tau, -ex["z"], label="spring")
        ax.plot(tau, -2 * zeta * ex["z_d"], label="damper")
        ax.plot(tau, ex["x_dd"], "k", lw=1.2, label="transmitted")
        ax.axvline(1.0, color="0.6", lw=0.8, ls=":")
        ax.set_xlabel(r"time $t/t_p$")
        ax.set_ylabel(r"force $/(k h_b)$")
        ax.set_title(rf"$\omega/\omega_n = {r:g}$, $\zeta = {zeta}$")
        ax.grid(alpha=0.3)
        ax.legend()
    rep.figure(fig, "fig3_4_forces", "Forces transmitted to the mass.")
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    zeta = np.linspace(0.0, 1.0, 201)
    for ax, r in zip(axes, (10.0, 0.2), strict=True):
        spec = shock_spectrum([r], zeta)
        for name, label in (("peak_spring_force", "spring"), ("peak_damper_force", "damper"),
                            ("peak_transmitted_force", "transmitted")):
            ax.plot(zeta, spec[name].values[0], label=label)
        ax.set_xlabel(r"damping ratio $\zeta$")
        ax.set_ylabel(r"peak force $/(k h_b)$")
        ax.set_title(rf"$\omega/\omega_n = {r:g}$ (each maximum over its own time)")
        ax.grid(alpha=0.3)
        ax.legend()
    rep.figure(fig, "fig3_5_peak_forces", "Peak spring, damper and transmitted forces.")
    for r, dom in ((10.0, "damper"), (0.2, "spring")):
        spec = shock_spectrum([r], [0.3])
        s = float(spec["peak_spring_force"].values[0, 0])
        d = float(spec["peak_damper_force"].values[0, 0])
        t = float(spec["peak_transmitted_force"].values[0, 0])
        big = d if dom == "damper" else s
        rep.claim(
            section="3.2.3",
            claim=f"at w/wn = {r:g} the transmitted force is dominated by the {dom} force",
            reference="qualitative",
            exact=f"zeta 0.3: spring {s:.3f}, damper {d:.3f}, transmitted {t:.3f} (k hb)",
            verdict="agrees" if big > max(s, d) - 1e-12 and big / t > 0.8 else "differs",
            values={"spring": s, "damper": d, "transmitted": t},
        )
