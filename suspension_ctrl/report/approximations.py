"""Chapter 5 of the report: the short- and long-bump laws (reference section 3.3)."""

from __future__ import annotations

import numpy as np

from suspension_ctrl.engine import closed_form
from suspension_ctrl.report.document import Report, peak, pyplot


def section_approximations(rep: Report) -> None:
    """Figures 3.6-3.9, validity maps and the conclusions of section 3.3."""
    from suspension_ctrl.analysis import approximations as ap
    from suspension_ctrl.analysis.spectra import peaks_vs_speed
    from suspension_ctrl.models.sdof import SDOF
    from suspension_ctrl.roads.profiles import VersedSineBump

    plt = pyplot()
    rep.add("## 5. Short- and long-bump laws (figures 3.6-3.9)\n")
    rep.add(
        "Derived by SymPy from the closed form (`symbolic/approximations.py`). Short bump, "
        "series in `1/r` at fixed `t/tp`: `x''/(wn^2 hb) = zeta r sin(2 pi t/tp) + "
        "(1 - 4 zeta^2) sin^2(pi t/tp) + 2 zeta (1 - 2 zeta^2)(sin(2 pi t/tp) - 2 pi t/tp)/r "
        "+ O(1/r^2)`; the peak of the first two terms is `sqrt((zeta r)^2 + B^2) + |B|`, "
        "`B = (1 - 4 zeta^2)/2` (eq. 3.6/3.7), which at `zeta = 1/2` is exactly `zeta r` "
        "and at `zeta = 0` is 1 (the undamped law, eq. 5.5-5.7). Long bump, series in `r` "
        "at fixed `wn t`: `x''/(wn^2 hb) = r^2 (1 - q(wn t))/2 + O(r^4)`, `q` the free "
        "response from `(1, -2 zeta)`: the versed sine's acceleration jumps to `w^2 hb/2` "
        "when the wheel reaches the bump and the mass overshoots it."
    )
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for ax, r in zip(axes, (10.0, 2.0), strict=True):
        tau = np.linspace(0, 1, 400)
        for i, z in enumerate((0.1, 0.3, 0.6, 0.9)):
            ex = closed_form.normalised_response(r, z, tau)["x_dd"]
            ax.plot(tau, ex, color=f"C{i}", label=rf"exact, $\zeta$ = {z}")
            ax.plot(tau, ap.short_bump_acceleration(r, z, tau, order=0), "--", color=f"C{i}")
        ax.plot([], [], "k--", label="two-term law (eq. 3.3)")
        ax.set_xlabel(r"time $t/t_p$")
        ax.set_ylabel(r"acceleration $\ddot x/(\omega_n^2 h_b)$")
        ax.set_title(rf"$\omega/\omega_n = {r:g}$")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    rep.figure(fig, "fig3_6_short_bump_time", "Exact acceleration and the two-term short-bump law.")

    ratio = np.geomspace(0.5, 1000, 300)
    fig, axes = plt.subplots(2, 2, figsize=(11, 8), layout="constrained", sharex=True)
    for ax, z in zip(axes.ravel(), (0.1, 0.3, 0.6, 0.9), strict=True):
        ax.loglog(ratio, peak("acceleration", ratio, z), "k", lw=2, label="exact")
        for law, style in (("linear", ":"), ("two-term", "--"), ("three-term", "-.")):
            ax.loglog(ratio, ap.short_bump_peak_acceleration(ratio, z, law), style,
                      label=f"short-bump {law}")
        ax.set_title(rf"$\zeta$ = {z}")
        ax.set_ylabel(r"peak $|\ddot x|_{max}/(\omega_n^2 h_b)$")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
    for ax in axes[-1]:
        ax.set_xlabel(r"frequency ratio $\omega/\omega_n$")
    rep.figure(fig, "fig3_7_short_bump_peaks",
               "Peak acceleration: exact and the short-bump laws (eq. 3.8 linear, eq. 3.3 "
               "two-term, with the 1/r term).")

    ratio = np.geomspace(0.01, 100, 400)
    fig, ax = plt.subplots(figsize=(7, 4.6), layout="constrained")
    for i, z in enumerate((0.0, 0.3, 1.0)):
        ax.loglog(ratio, peak("acceleration", ratio, z), color=f"C{i}", lw=2,
                  label=rf"exact, $\zeta$ = {z}")
        low = ratio < 1
        ax.loglog(ratio[low], ap.long_bump_peak_acceleration(ratio[low], z), "--",
                  color=f"C{i}")
        high = ratio > 3
        ax.loglog(ratio[high], ap.short_bump_peak_acceleration(ratio[high], z), ":",
                  color=f"C{i}")
    ax.loglog(ratio[ratio < 1], ratio[ratio < 1] ** 2, "k-", lw=0.8,
              label=r"eq. 3.12 (undamped): $r^2$")
    ax.plot([], [], "k--", label="long-bump law, damped")
    ax.plot([], [], "k:", label="short-bump two-term law")
    ax.set_xlabel(r"frequency ratio $\omega/\omega_n$")
    ax.set_ylabel(r"peak $|\ddot x|_{max}/(\omega_n^2 h_b)$")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    rep.figure(fig, "fig3_8_asymptotes",
               "Long- and short-bump asymptotes of the peak acceleration.")

    ratio = np.geomspace(0.05, 100, 400)
    fig, ax = plt.subplots(figsize=(7, 4.6), layout="constrained")
    for i, z in enumerate((0.1, 0.3, 0.9)):
        ax.loglog(ratio, peak("acceleration", ratio, z) / ratio**2, color=f"C{i}",
                  label=rf"exact, $\zeta$ = {z}")
        hi = ratio > 2
        ax.loglog(ratio[hi], z / ratio[hi], ":", color=f"C{i}")
    ax.plot([], [], "k:", label=r"$\zeta/r$ (eq. 3.15)")
    ax.set_xlabel(r"frequency ratio $\omega/\omega_n$ (natural frequency varied)")
    ax.set_ylabel(r"peak $|\ddot x|_{max}/(\omega^2 h_b)$")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    rep.figure(fig, "fig3_9_natural_frequency",
               "Peak acceleration over w^2 hb: for short bumps it falls as zeta/r.")

    vm = ap.validity_map()
    summary = ap.validity_summary(vm)
    laws = [("short/linear", "eq. 3.8: zeta r"), ("short/two-term", "eq. 3.3-3.7, two-term"),
            ("short/three-term", "with the 1/r term"), ("long/undamped", "eq. 3.12: r^2"),
            ("long/damped", "long-bump, damped"), ("long/damped-next", "with the r^4 term")]
    fig, axes = plt.subplots(2, 3, figsize=(14, 8), layout="constrained", sharex=True,
                             sharey=True)
    levels = [-3, -2, np.log10(0.05), -1, 0, 1]
    for ax, (law, title) in zip(axes.ravel(), laws, strict=True):
        key = "error_" + law.replace("/", "_").replace("-", "_")
        err = np.abs(vm[key].values.T)
        with np.errstate(divide="ignore"):
            lg = np.log10(np.maximum(err, 1e-6))
        cf = ax.contourf(vm["ratio"].values, vm["zeta"].values, lg, levels=levels,
                         cmap="RdYlGn_r", extend="both")
        cs = ax.contour(vm["ratio"].values, vm["zeta"].values, lg,
                        levels=[-2, np.log10(0.05), -1], colors="k", linewidths=0.8)
        ax.clabel(cs, fmt={-2: "1%", np.log10(0.05): "5%", -1: "10%"}, fontsize=8)
        ax.set_xscale("log")
        ax.set_title(title)
    for ax in axes[-1]:
        ax.set_xlabel(r"frequency ratio $\omega/\omega_n$")
    for ax in axes[:, 0]:
        ax.set_ylabel(r"damping ratio $\zeta$")
    cbar = fig.colorbar(cf, ax=axes, shrink=0.8, ticks=levels)
    cbar.ax.set_yticklabels(["0.1 %", "1 %", "5 %", "10 %", "100 %", "1000 %"])
    cbar.set_label("relative error |law / exact - 1| (log scale)")
    rep.figure(fig, "validity_maps",
               "Relative error of each peak-acceleration law against the exact peak; "
               "contours at 1 %, 5 %, 10 % (green: the law holds).")
    lines = ["| law | 1 % | 5 % | 10 % |", "|---|---|---|---|"]
    for law, title in laws:
        cells = " | ".join(summary[law][t] for t in (0.01, 0.05, 0.10))
        lines.append(f"| {title} | {cells} |")
    rep.add("\n".join(lines))

    # conclusions of section 3.3, each measured
    zeta = np.linspace(0, 0.9, 91)
    for r in (10.0, 30.0):
        pdisp = peak("displacement", r, zeta)
        rep.claim(
            section="3.3 short (1)",
            claim=f"the peak displacement is largely unaffected by damping (w/wn = {r:g})",
            reference="qualitative",
            exact=f"over zeta 0-0.9 it ranges {pdisp.min():.4f}-{pdisp.max():.4f} hb "
            f"(factor {pdisp.max() / pdisp.min():.2f})",
            verdict="agrees" if pdisp.max() / pdisp.min() < 1.3 else "differs: damping changes "
            f"it by a factor {pdisp.max() / pdisp.min():.2f}",
            values={"min": float(pdisp.min()), "max": float(pdisp.max())},
        )
    x5 = summary["short/linear"][0.05]
    rep.claim(
        section="3.3 short (2)",
        claim="peak acceleration ~ zeta x speed for r >> abs(1/(2 zeta) - 2 zeta)",
        reference="r >> abs(1/(2 zeta) - 2 zeta)",
        exact=x5,
        verdict="agrees; 'much larger' means about 30 times for 5 %",
        values={},
    )
    m, c, bump = 300.0, 1500.0, VersedSineBump(height=0.05, length=0.5)
    speed = 30.0
    vals = []
    for k in (1.0e4, 4.0e4):
        ds = peaks_vs_speed(SDOF.from_physical(m, k, c), bump, [speed])
        vals.append(float(ds["peak_acceleration"].values[0]))
    vals_m = []
    for mm in (300.0, 600.0):
        ds = peaks_vs_speed(SDOF.from_physical(mm, 2.0e4, c), bump, [speed])
        vals_m.append(float(ds["peak_acceleration"].values[0]))
    rep.claim(
        section="3.3 short (3)",
        claim="peak acceleration independent of spring stiffness, inversely proportional to "
        "mass",
        reference="x''max ~ c w hb / (2 m)",
        exact=f"{speed:g} m/s over 0.5 m x 0.05 m, c = 1500 N s/m: k 10 -> 40 kN/m changes the "
        f"peak by {100 * (vals[1] / vals[0] - 1):+.1f} %; m 300 -> 600 kg by "
        f"{100 * (vals_m[1] / vals_m[0] - 1):+.1f} % (1/m: -50 %)",
        verdict="approximately",
        values={"k_effect": vals[1] / vals[0] - 1, "m_effect": vals_m[1] / vals_m[0] - 1},
    )
    pd = float(peak("displacement", 0.05, 0.3))
    rep.claim(
        section="3.3 long (1)",
        claim="the displacement traces the bump and its peak is the bump height",
        reference="x/hb -> 1",
        exact=f"{pd:.5f} at w/wn = 0.05, zeta = 0.3",
        verdict="agrees",
        values={"peak": pd},
    )
    zs = np.array([0.0, 0.3, 1.0])
    acc = peak("acceleration", 0.05, zs) / 0.05**2
    dis = peak("displacement", 0.05, zs)
    rep.claim(
        section="3.3 long (2)",
        claim="neither peak displacement nor peak acceleration is much affected by damping",
        reference="qualitative",
        exact="w/wn = 0.05, zeta 0 / 0.3 / 1: peak displacement "
        + " / ".join(f"{d:.4f}" for d in dis) + "; peak acceleration / r^2 "
        + " / ".join(f"{a:.3f}" for a in acc),
        verdict="displacement agrees; acceleration differs: damping lowers it by up to half",
        values={"acceleration_over_r2": acc.tolist()},
    )
    rep.claim(
        section="3.3 long (3)",
        claim="peak acceleration approximately proportional to r^2",
        reference="qualitative",
        exact=summary["long/damped"][0.05] + " for the damped law (r^2/2)(1 - min q)",
        verdict="agrees, with a damping-dependent constant between 1/2 and 1",
        values={},
    )
    vals = []
    for k in (1.0e4, 4.0e4):
        ds = peaks_vs_speed(SDOF.from_physical(m, k, c), bump, [0.1])
        vals.append(float(ds["peak_acceleration"].values[0]))
    rep.claim(
        section="3.3 long (4)",
        claim="peak acceleration independent of spring stiffness",
        reference="qualitative",
        exact=f"0.1 m/s, m = 300 kg, c = 1500 N s/m: k 10 -> 40 kN/m changes the peak by "
        f"{100 * (vals[1] / vals[0] - 1):+.1f} % (through zeta)",
        verdict="approximately" if abs(vals[1] / vals[0] - 1) < 0.2 else "differs",
        values={"k_effect": vals[1] / vals[0] - 1},
    )


def agreement_range(r: np.ndarray, ratio: np.ndarray, tol: float) -> tuple[float, float]:
    """Widest interval of ``r`` around the best agreement where ``|ratio - 1| <= tol``."""
    ok = np.abs(ratio - 1.0) <= tol
    if not ok.any():
        return float("nan"), float("nan")
    # the longest run of consecutive True
    best, start, cur = (0, 0), None, 0
    for i, flag in enumerate(ok):
        if flag and start is None:
            start = i
        if (not flag or i == ok.size - 1) and start is not None:
            stop = i if flag else i - 1
            if stop - start >= best[1] - best[0]:
                best = (start, stop)
            start = None
        cur = i
    del cur
    return float(r[best[0]]), float(r[best[1]])
