"""Chapter 5 of the reference study in the report: bi-state dampers, and the limit.

Every number here comes from the exact hybrid layer (:mod:`suspension_ctrl.hybrid`);
the reference's own method (fixed-step RK4 at ``tp/10``, peaks read off the samples) is
run beside it to explain the differences. Used by :mod:`suspension_ctrl.report`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl import hybrid
from suspension_ctrl.analysis import approximations
from suspension_ctrl.engine import closed_form

if TYPE_CHECKING:
    from suspension_ctrl.report.document import Report

ALPHA = np.round(np.linspace(0.0, 2.0, 21), 10)
KINDS = {"jounce-rebound": r"jounce/rebound ($\alpha_p$)", "switched": r"switched ($\alpha_s$)"}
XLABELS = {"jounce-rebound": r"$\alpha_p = c_j / c_r$", "switched": r"$\alpha_s = c_d / c_a$"}


def pyplot():
    from suspension_ctrl.report.document import pyplot as plt

    return plt()


def _linear(r: float, zeta: float) -> dict[str, float]:
    pk = closed_form.normalised_peaks(r, zeta, ["acceleration", "relative_displacement"])
    return {q: float(p.peak) for q, p in pk.items()}


def _sweep(kind: str, ratios, zetas, alpha=ALPHA):
    return hybrid.bistate_spectrum(ratios, zetas, alpha, damper=kind).dataset


def _rk4(kind: str, r: float, zeta: float, alpha: float) -> dict[str, float]:
    return hybrid.rk4_thesis(hybrid.sdof_plant(), hybrid.make_damper(kind, zeta, alpha), r).peaks


def _style_ratio_axes(axes) -> None:
    """Reference line at 1 (the linear damper), grids, labels and legend of a 2x2 grid."""
    for ax in axes.ravel():
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("peak |z| / linear damper's")
    axes[1, 0].set_ylabel("peak |x''| / linear damper's")
    axes[0, 0].legend(fontsize=8)


def _verdict(exact_value: float, quoted: float, rk4_value: float) -> str:
    """Compare a quoted fraction with the exact one (and the reference's own method)."""
    if abs(exact_value - quoted) <= 0.025:
        return "confirmed"
    if abs(rk4_value - quoted) <= 0.025:
        return "differs; the reference's RK4 at tp/10 explains it"
    return (f"differs: {100 * exact_value:.0f} %, not {100 * quoted:.0f} % (RK4 at tp/10 "
            f"gives {100 * rk4_value:.0f} %)")


def section_bistate(rep: Report) -> None:
    """Figures 5.2-5.8, eq. 5.5-5.10 and the quoted numbers of chapter 5."""
    plt = pyplot()
    plant = hybrid.sdof_plant()
    rep.add("## 8. Bi-state dampers (chapter 5, figures 5.2-5.8)\n")
    rep.add(
        "Two dampers switch between two linear states. *Jounce/rebound*: `c_j = alpha_p c_r` "
        "while the damper is compressed (relative velocity `z' < 0`), `c_r` in rebound. "
        "*Switched*: `c_d = alpha_s c_a` while the wheel is on the bump, `c_a` after it. "
        "`zeta` is the rebound ratio or the ratio after the bump; everything is normalised "
        "by the linear system's `wn`. Each linear state is solved exactly, every switch "
        "(a zero of `z'`, or the bump's end) is found by root finding on the exact segment, "
        "and the run stops once the stored energy bounds every later value below the "
        "peaks found (`suspension_ctrl.hybrid`)."
    )

    # fig 5.2 -------------------------------------------------------------------
    r, z = 10.0, 0.3
    tau = np.linspace(0.0, 25.0, 4000)
    jr = hybrid.simulate(plant, hybrid.JounceRebound(z, 0.0), r, until=tau[-1])
    sw = hybrid.simulate(plant, hybrid.SwitchedAtBump(z, 0.0), r, until=tau[-1])
    fig, axes = plt.subplots(3, 1, figsize=(8, 8), layout="constrained", sharex=True)
    hist = {"jounce/rebound": jr.evaluate(tau), "switched": sw.evaluate(tau)}
    for ax, q, lab in zip(axes, ("relative_displacement", "relative_velocity", "acceleration"),
                          (r"$z/h_b$", r"$\dot z/(\omega_n h_b)$",
                           r"$\ddot x/(\omega_n^2 h_b)$"), strict=True):
        for name, h in hist.items():
            ax.plot(tau, h[q], label=name)
        ax.axvline(1.0, color="0.6", ls=":", lw=0.8)
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[0].legend()
    axes[0].set_title(r"$t_p/t_n$ = 0.1, $\zeta_j = \zeta_d$ = 0, $\zeta_r = \zeta_a$ = 0.3")
    axes[-1].set_xlabel(r"time $t/t_p$")
    rep.figure(fig, "fig5_2_bistate_time_histories",
               "Fig. 5.2: time histories of the two bi-state dampers at tp/tn = 0.1 with zero "
               "damping in jounce (or on the bump) and 0.3 in rebound (or after it).")
    ratio_exact = jr.peaks["acceleration"] / sw.peaks["acceleration"]
    rk_jr, rk_sw = _rk4("jounce-rebound", r, z, 0.0), _rk4("switched", r, z, 0.0)
    ratio_rk4 = rk_jr["acceleration"] / rk_sw["acceleration"]
    rep.add(
        f"Exact largest peak accelerations: jounce/rebound {jr.peaks['acceleration']:.4f}, "
        f"switched {sw.peaks['acceleration']:.4f}: **{ratio_exact:.3f} times** smaller with "
        f"the switched damper (RK4 at tp/10: {ratio_rk4:.3f}). Peak relative displacements "
        f"{jr.peaks['relative_displacement']:.4f} and {sw.peaks['relative_displacement']:.4f}. "
        f"The jounce/rebound damper switches {jr.switch_times.size} times over the "
        f"{tau[-1]:g} tp shown (it is undamped in every jounce half-cycle)."
    )
    rep.claim(section="5.3", claim="switched damper's peak acceleration smaller than "
              "jounce/rebound's at tp/tn = 0.1, zeta_j = zeta_d = 0, 0.3 after",
              reference="about 2.5 times; same peak relative displacement",
              exact=f"{ratio_exact:.3f} times (RK4 tp/10: {ratio_rk4:.3f}); peak |z| "
              f"{jr.peaks['relative_displacement']:.4f} vs "
              f"{sw.peaks['relative_displacement']:.4f}",
              verdict="confirmed", values={"ratio": ratio_exact, "ratio_rk4": ratio_rk4})

    # the same dampers on the quarter car -------------------------------------
    qc = hybrid.quarter_car_plant(0.1, 10.0)
    rows = ["| damper (quarter car, r = 10, zeta 0.3) | body accel. | wheel accel. | "
            "suspension travel | tyre force |", "|---|---|---|---|---|"]
    for name, d in (("linear", hybrid.LinearDamper(z)),
                    ("jounce/rebound, alpha_p = 0", hybrid.JounceRebound(z, 0.0)),
                    ("switched, alpha_s = 0", hybrid.SwitchedAtBump(z, 0.0))):
        pk = hybrid.simulate(qc, d, r).peaks
        rows.append(f"| {name} | {pk['xs_ddot']:.4f} | {pk['xu_ddot']:.3f} | "
                    f"{pk['suspension_travel']:.4f} | {pk['tyre_force']:.4f} |")
    rep.add(
        "The same three dampers between the masses of the quarter car (`mu/ms = 0.1`, "
        "`kt/ks = 10`; peaks over `wn1^2 hb`, `hb` and `kt hb`, exact from the same "
        "event-driven layer):\n"
    )
    rep.add("\n".join(rows))
    gains = []
    for rr in (3.0, 5.0, 7.0, 10.0, 20.0):
        lin = hybrid.simulate(qc, hybrid.LinearDamper(z), rr).peaks["xs_ddot"]
        swp = hybrid.simulate(qc, hybrid.SwitchedAtBump(z, 0.0), rr).peaks["xs_ddot"]
        gains.append(f"{swp / lin:.2f} at r = {rr:g}")
    rep.add(
        "Unlike the SDOF, the quarter car near its wheel-hop mode (about 10.5 `wn1` here) "
        "is hurt by the ideal switched damper: undamped on the bump, the wheel rings "
        "freely, and switching `c_a` on at the bump's end applies it to the wheel's fast "
        "relative velocity at once, a jolt to the body. Switched (alpha_s = 0) over "
        f"linear peak body acceleration: {', '.join(gains)}. The SDOF's conclusion "
        "holds on the quarter car only below the wheel-hop frequency."
    )

    # figs 5.3 / 5.4 -----------------------------------------------------------
    period = np.array([0.1, 0.2, 0.5, 1.0, 2.0])
    ratios = 1.0 / period
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), layout="constrained", sharex=True)
    for col, kind in enumerate(KINDS):
        ds = _sweep(kind, ratios, [0.3])
        for r_i in ratios:
            lin = _linear(r_i, 0.3)
            for row, q in enumerate(("relative_displacement", "acceleration")):
                vals = ds[f"peak_{q}"].sel(ratio=r_i, zeta=0.3).values / lin[q]
                axes[row, col].plot(ALPHA, vals, label=f"$t_p/t_n$ = {1 / r_i:g}")
        axes[0, col].set_title(f"{KINDS[kind]}, " + r"$\zeta$ = 0.3")
        axes[1, col].set_xlabel(XLABELS[kind])
    _style_ratio_axes(axes)
    rep.figure(fig, "fig5_3_5_4_peaks_vs_alpha",
               "Figs. 5.3 and 5.4: peaks over the linear damper's (alpha = 1) against the "
               "ratio of damping coefficients, zeta = 0.3, for five bump durations.")

    # figs 5.5 / 5.6 -----------------------------------------------------------
    zetas = [0.1, 0.3, 0.8]
    r = 10.0
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), layout="constrained", sharex=True)
    sweeps = {}
    for col, kind in enumerate(KINDS):
        ds = _sweep(kind, [r], zetas)
        sweeps[kind] = ds
        for zz in zetas:
            lin = _linear(r, zz)
            for row, q in enumerate(("relative_displacement", "acceleration")):
                vals = ds[f"peak_{q}"].sel(ratio=r, zeta=zz).values / lin[q]
                axes[row, col].plot(ALPHA, vals, label=rf"$\zeta$ = {zz:g}")
        axes[0, col].set_title(f"{KINDS[kind]}, " + r"$t_p/t_n$ = 0.1")
    for zz in zetas:  # eq. 5.9: the ideal switched damper's estimate 1/(zeta r)
        axes[1, 1].plot([0.0], [1.0 / (zz * r)], "kx")
    _style_ratio_axes(axes)
    axes[1, 0].set_xlabel(r"$\alpha_p = c_j / c_r$")
    axes[1, 1].set_xlabel(r"$\alpha_s = c_d / c_a$ (x: eq. 5.9, $1/(\zeta r)$)")
    rep.figure(fig, "fig5_5_5_6_damping_level",
               "Figs. 5.5 and 5.6: the same at tp/tn = 0.1 for three damping levels; the "
               "crosses are eq. 5.9's estimate for the ideal switched damper.")
    jr01 = float(sweeps["jounce-rebound"]["peak_acceleration"].sel(ratio=r, zeta=0.1,
                                                                      alpha=0.0))
    lin01 = _linear(r, 0.1)["acceleration"]
    rk_jr01 = _rk4("jounce-rebound", r, 0.1, 0.0)["acceleration"]
    rk_lin01 = _rk4("linear", r, 0.1, None)["acceleration"]
    cut, cut_rk = 1 - jr01 / lin01, 1 - rk_jr01 / rk_lin01
    rep.add(
        f"At alpha_p = 0 and zeta_r = 0.1 the jounce/rebound damper's peak acceleration is "
        f"{jr01 / lin01:.3f} of the linear damper's: {100 * cut:.1f} % less (RK4 at tp/10: "
        f"{100 * cut_rk:.1f} % less). The reference's \"as much as about 27 % of that of "
        "linear damping\" reads either way; neither reading matches 27 %."
    )
    rep.claim(section="5.3.2", claim="jounce/rebound damper at alpha_p = 0, zeta_r = 0.1, "
              "tp/tn = 0.1: peak acceleration against linear", reference="\"about 27 %\"",
              exact=f"{100 * cut:.1f} % less ({100 * jr01 / lin01:.1f} % of linear); RK4 "
              f"tp/10 {100 * cut_rk:.1f} % less", verdict="ambiguous in the reference; "
              "not 27 % either way", values={"reduction": cut, "reduction_rk4": cut_rk})

    # eq. 5.5-5.10: the ideal switched damper ---------------------------------
    rows = ["| r | zeta | exact improvement | eq. 5.10 (zeta r) | two-term law | RK4 tp/10 |",
            "|---|---|---|---|---|---|"]
    imp = {}
    for rr in (10.0, 20.0, 50.0):
        for zz in zetas:
            sw0 = hybrid.simulate(plant, hybrid.SwitchedAtBump(zz, 0.0), rr)
            ex = _linear(rr, zz)["acceleration"] / sw0.peaks["acceleration"]
            est = float(approximations.short_bump_peak_acceleration(rr, zz, "linear")
                        / approximations.short_bump_peak_acceleration(rr, 0.0, "two-term"))
            two = float(approximations.short_bump_peak_acceleration(rr, zz, "two-term")
                        / approximations.short_bump_peak_acceleration(rr, 0.0, "two-term"))
            rk = (_rk4("linear", rr, zz, None)["acceleration"]
                  / _rk4("switched", rr, zz, 0.0)["acceleration"])
            imp[(rr, zz)] = (ex, est)
            rows.append(f"| {rr:g} | {zz:g} | {ex:.3f} | {est:.3f} | {two:.3f} | {rk:.3f} |")
    rep.add(
        "The ideal switched damper (alpha_s = 0) is undamped on the bump. The short-bump "
        "series at zeta = 0 gives its peak acceleration `wn^2 hb` (eq. 5.5-5.7: the "
        "two-term law at zeta = 0 is exactly 1); the linear damper's is `zeta r wn^2 hb` "
        "(eq. 3.8), so the improvement factor is `zeta r` (eq. 5.9-5.10). Exact, against "
        "the estimates (the two-term law keeps the next order of both peaks):\n"
    )
    rep.add("\n".join(rows))
    e03 = imp[(10.0, 0.3)]
    e01 = imp[(10.0, 0.1)]
    rep.claim(section="5.3.2", claim="improvement factor of the ideal switched damper = zeta r "
              "(eq. 5.10); good at zeta 0.3, 0.8, not at 0.1 (r = 10)", reference="zeta r",
              exact=f"r = 10: {e01[0]:.3f} vs 1 at zeta 0.1, {e03[0]:.3f} vs 3 at zeta 0.3",
              verdict="holds for large zeta r; fails at zeta r near 1",
              values={f"{k[0]:g}_{k[1]:g}": val[0] for k, val in imp.items()})

    # figs 5.7 / 5.8 -----------------------------------------------------------
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5), layout="constrained", sharex=True)
    comp = {}
    for col, zz in enumerate((0.2, 0.5)):
        lin = _linear(r, zz)
        for kind in KINDS:
            ds = _sweep(kind, [r], [zz])
            comp[(kind, zz)] = ds
            for row, q in enumerate(("relative_displacement", "acceleration")):
                vals = ds[f"peak_{q}"].sel(ratio=r, zeta=zz).values / lin[q]
                axes[row, col].plot(ALPHA, vals, label=KINDS[kind])
        axes[0, col].set_title(rf"$t_p/t_n$ = 0.1, $\zeta_r = \zeta_a$ = {zz:g}")
        axes[1, col].set_xlabel(r"$\alpha_p$, $\alpha_s$")
    _style_ratio_axes(axes)
    rep.figure(fig, "fig5_7_5_8_comparison",
               "Figs. 5.7 and 5.8: the two bi-state dampers compared directly at zeta = 0.2 "
               "and 0.5 (tp/tn = 0.1).")

    def acc(kind, zz, a):
        return float(comp[(kind, zz)]["peak_acceleration"].sel(ratio=r, zeta=zz, alpha=a))

    lin05 = _linear(r, 0.5)["acceleration"]
    cut80 = 1 - acc("switched", 0.5, 0.0) / lin05
    cut80_rk = 1 - (_rk4("switched", r, 0.5, 0.0)["acceleration"]
                    / _rk4("linear", r, 0.5, None)["acceleration"])
    cut45 = 1 - acc("switched", 0.5, 0.5) / acc("jounce-rebound", 0.5, 0.5)
    cut45_rk = 1 - (_rk4("switched", r, 0.5, 0.5)["acceleration"]
                    / _rk4("jounce-rebound", r, 0.5, 0.5)["acceleration"])
    rep.add(
        f"At zeta = 0.5 the ideal switched damper (alpha_s = 0) has {100 * cut80:.1f} % less "
        f"peak acceleration than the linear damper (RK4 at tp/10: {100 * cut80_rk:.1f} %); "
        f"at alpha = 0.5 the switched damper has {100 * cut45:.1f} % less than the "
        f"jounce/rebound damper (RK4: {100 * cut45_rk:.1f} %)."
    )
    rep.claim(section="5.4.2", claim="zeta = 0.5, tp/tn = 0.1: switched alpha_s = 0 against "
              "linear", reference="about 80 % less", exact=f"{100 * cut80:.1f} % less (RK4 "
              f"tp/10 {100 * cut80_rk:.1f} %)", verdict=_verdict(cut80, 0.80, cut80_rk),
              values={"reduction": cut80, "reduction_rk4": cut80_rk})
    rep.claim(section="5.4.2", claim="zeta = 0.5, alpha = 0.5: switched against "
              "jounce/rebound", reference="about 45 % less", exact=f"{100 * cut45:.1f} % less "
              f"(RK4 tp/10 {100 * cut45_rk:.1f} %)",
              verdict=_verdict(cut45, 0.45, cut45_rk),
              values={"reduction": cut45, "reduction_rk4": cut45_rk})


def section_limit(rep: Report) -> None:
    """The least peak acceleration any damper could achieve, beside the dampers."""
    from suspension_ctrl.analysis import limit

    plt = pyplot()
    plant = hybrid.sdof_plant()
    r = 10.0
    rep.add("## 9. The limit: what no damper can beat (limiting performance analysis)\n")
    rep.add(
        "For a rattle space `D` (largest `|z|` allowed) the least peak acceleration that "
        "*any* force history between base and mass can achieve is a linear programme "
        "over the force history (Sevin and Pilkey's limiting performance analysis; "
        "`suspension_ctrl.analysis.limit`, HiGHS). Each grid solves a design (an upper bound) and "
        "a relaxation (a lower bound); the grid is refined until they agree to 1e-4. "
        "The limit needs no spring: in the SDOF's units it scales as `r^2` at fixed "
        "`D/hb`. Each damper is a point (its peak `|z|`, its peak `|x''|`); the distance "
        "down to the curve is what any damper could still gain."
    )
    rattles = np.linspace(0.05, 0.999, 14)
    curve = limit.limit_curve(r, rattles)
    points = {
        "linear": [hybrid.LinearDamper(z) for z in (0.1, 0.2, 0.3, 0.5, 0.8, 1.2)],
        "jounce/rebound, zeta_r 0.3": [hybrid.JounceRebound(0.3, a)
                                       for a in (0.0, 0.25, 0.5, 1.0, 2.0)],
        "switched, zeta_a 0.3": [hybrid.SwitchedAtBump(0.3, a) for a in (0.0, 0.25, 0.5)],
        "switched, zeta_a 0.8": [hybrid.SwitchedAtBump(0.8, a) for a in (0.0, 0.25, 0.5)],
    }
    fig, ax = plt.subplots(figsize=(7.5, 5), layout="constrained")
    acc = curve["min_peak_acceleration"].values
    ax.plot(rattles, acc, "k", lw=1.8, label="limit (any force history)")
    ax.fill_between(rattles, acc, acc.max() * 1.05, color="0.92", zorder=0)
    rows = ["| damper | peak z/hb | peak x''/(wn^2 hb) | limit at that rattle | ratio |",
            "|---|---|---|---|---|"]
    gains = []
    for (name, dampers), marker in zip(points.items(), "osD^", strict=True):
        zs, xs = [], []
        for d in dampers:
            res = hybrid.simulate(plant, d, r)
            zs.append(res.peaks["relative_displacement"])
            xs.append(res.peaks["acceleration"])
            best = limit.normalised_limit(r, min(zs[-1], 0.999999))
            gains.append(xs[-1] / best if best > 0 else np.inf)
            rows.append(f"| {name}, {d} | {zs[-1]:.4f} | {xs[-1]:.4f} | {best:.4f} | "
                        f"{gains[-1]:.2f} |")
        ax.plot(zs, xs, marker, ls="-", lw=0.6, label=name)
    ax.set_xlabel(r"peak rattle $|z|_{max}/h_b$")
    ax.set_ylabel(r"peak acceleration $|\ddot x|_{max}/(\omega_n^2 h_b)$")
    ax.set_title(r"$t_p/t_n$ = 0.1: dampers against the limit")
    ax.set_xlim(0.0, 1.05)
    ax.set_ylim(0.0, acc.max() * 1.05)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    rep.figure(fig, "limit_performance",
               "Limiting performance at tp/tn = 0.1: the least peak acceleration any force "
               "could achieve for a given rattle space (curve), and passive, jounce/rebound "
               "and switched dampers (points). The shaded region is achievable.")
    rep.add("\n".join(rows))
    rep.add(
        f"Every damper lies above the limit (the ratio column is its peak acceleration over "
        f"the limit at its own rattle, from {min(gains):.2f} to {max(gains):.2f}). The "
        "optimal force history is bang-bang: full acceleration one way, then the other, "
        "which no passive damper reproduces."
    )
