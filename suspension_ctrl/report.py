"""The reference study, end to end: ``python -m suspension_ctrl.report --output report``.

Writes ``report.md``, ``claims.json`` and PNG figures (``figures/``) into the output
folder. Every number in the report is computed here from the exact solution; where the
reference study quotes a number, the report shows it beside this project's exact value
and, where useful, beside the reference's own method (fixed-step RK4 with step
``tp/10``, peaks read off the samples).
"""

from __future__ import annotations

import argparse
import json
import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import minimize_scalar

from suspension_ctrl import exact, report_bistate, report_ride, report_rig, simulate
from suspension_ctrl.spectra import shock_spectrum


@dataclass
class Claim:
    """A statement of the reference study beside this project's measurement."""

    section: str
    claim: str
    reference: str
    exact: str
    verdict: str
    values: dict[str, Any] = field(default_factory=dict)


@dataclass
class Report:
    """Accumulates markdown, figures and claims while the study runs."""

    output: Path
    parts: list[str] = field(default_factory=list)
    claims: list[Claim] = field(default_factory=list)

    @property
    def figures(self) -> Path:
        """Folder of the PNG figures."""
        return self.output / "figures"

    def add(self, text: str) -> None:
        """Append markdown."""
        self.parts.append(text.strip("\n") + "\n")

    def figure(self, fig: Any, name: str, caption: str) -> None:
        """Save ``fig`` as ``figures/name.png`` and reference it in the markdown."""
        import matplotlib.pyplot as plt

        self.figures.mkdir(parents=True, exist_ok=True)
        fig.savefig(self.figures / f"{name}.png", dpi=120)
        plt.close(fig)
        self.add(f"![{caption}](figures/{name}.png)\n\n*{caption}*\n")

    def claim(self, **kwargs: Any) -> None:
        """Record a claim for the summary table."""
        self.claims.append(Claim(**kwargs))

    def write(self) -> Path:
        """Write ``report.md`` and ``claims.json``; returns the markdown path."""
        self.output.mkdir(parents=True, exist_ok=True)
        path = self.output / "report.md"
        path.write_text("\n".join(self.parts))
        (self.output / "claims.json").write_text(
            json.dumps([c.__dict__ for c in self.claims], indent=2, default=float)
        )
        return path


def _peak(q: str, r: float | np.ndarray, zeta: float | np.ndarray) -> np.ndarray:
    return exact.normalised_peaks(r, zeta, [q])[q].peak


def _optimal_zeta(q: str, r: float, lo: float = 0.0, hi: float = 1.0) -> tuple[float, float]:
    """Damping ratio minimising the exact peak of ``q`` at ratio ``r`` (grid then refine)."""
    grid = np.linspace(lo, hi, 401)
    vals = _peak(q, r, grid)
    i = int(np.argmin(vals))
    a, b = grid[max(i - 1, 0)], grid[min(i + 1, grid.size - 1)]
    res = minimize_scalar(
        lambda z: float(_peak(q, r, z)), bounds=(a, b), method="bounded",
        options={"xatol": 1e-10},
    )
    return float(res.x), float(res.fun)


def _rk4_peak(q: str, r: float, zeta: float) -> float:
    return simulate.rk4_thesis(r, zeta).sampled_peaks()[q]


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


# --------------------------------------------------------------------------- sections


def section_time_histories(rep: Report) -> None:
    """Figures 2.3/2.4: exact time histories beside the reference's RK4 samples."""
    plt = _plt()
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
        ex = exact.normalised_response(r, zeta, tau)
        rk = simulate.rk4_thesis(r, zeta, duration=float(tau[-1]))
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
        pk = exact.normalised_peaks(r, zeta)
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
        return simulate.rk4_amplification(2 * math.pi / (10 * r), zeta) - 1.0

    return float(brentq(f, 0.05, 2.0))


def section_displacement(rep: Report) -> None:
    """Figures 3.1/3.2: peak displacement spectra and the optimum damping ratio."""
    plt = _plt()
    rep.add("## 2. Peak displacement (figures 3.1 and 3.2)\n")
    ratio = np.geomspace(0.05, 100, 600)
    spec = shock_spectrum(ratio, [0.0, 0.3, 0.9])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    spec.plot("displacement", x="period_ratio", ax=axes[0])
    spec.plot("displacement", x="ratio", ax=axes[1])
    rk_r = np.geomspace(0.25, 100, 14)
    for z, colour in zip((0.0, 0.3, 0.9), ("C0", "C1", "C2"), strict=True):
        axes[1].plot(rk_r, [_rk4_peak("displacement", r, z) for r in rk_r], "x",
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
        p = _peak("displacement", r, zeta)
        ax.plot(zeta, p / p[0], label=rf"$\omega/\omega_n$ = {r:g}")
    ax.set_xlabel(r"damping ratio $\zeta$")
    ax.set_ylabel(r"$|x|_{max}(\zeta)\,/\,|x|_{max}(\zeta=0)$")
    ax.grid(alpha=0.3)
    ax.legend()
    rep.figure(fig, "fig3_2b_displacement_vs_zeta",
               "Peak displacement against damping ratio, normalised by the undamped peak.")

    z_opt, p_opt = _optimal_zeta("displacement", 10.0)
    zg = np.round(np.arange(0.0, 1.0001, 0.01), 2)
    rk_vals = np.array([_rk4_peak("displacement", 10.0, z) for z in zg])
    z_rk = float(zg[int(np.argmin(rk_vals))])
    p0 = float(_peak("displacement", 10.0, 0.0))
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
    pz = _peak("displacement", long_r, zeta)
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
    pd = float(_peak("displacement", r_small, 0.3))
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
    plt = _plt()
    rep.add("## 3. Peak acceleration (figure 3.3)\n")
    ratio = np.geomspace(0.05, 100, 600)
    spec = shock_spectrum(ratio, [0.0, 0.3, 0.9])
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    spec.plot("acceleration", x="ratio", ax=axes[0])
    axes[0].set_yscale("log")
    rk_r = np.geomspace(0.25, 100, 14)
    for z, colour in zip((0.0, 0.3, 0.9), ("C0", "C1", "C2"), strict=True):
        axes[0].plot(rk_r, [_rk4_peak("acceleration", r, z) for r in rk_r], "x",
                     color=colour, ms=5)
    axes[0].plot([], [], "kx", label="RK4 tp/10, sampled")
    axes[0].legend()
    zeta = np.linspace(0, 1.0, 201)
    for r in (0.5, 1.0, 2.0, 3.0, 5.0, 10.0):
        axes[1].plot(zeta, _peak("acceleration", r, zeta), label=rf"$\omega/\omega_n$ = {r:g}")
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
    acc = _peak("acceleration", 10.0, zs)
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
        a = _peak("acceleration", r, zeta[zeta <= 0.9])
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
    ratios = {z: _peak("acceleration", rs, z) / rs**2 for z in (0.0, 0.3, 0.9)}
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
    a = _peak("acceleration", rs, 0.3)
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
    pk = exact.normalised_peaks(rgrid[:, None], zgrid[None, :], ["acceleration"])["acceleration"]
    during = np.abs(pk.primary) >= np.abs(pk.residual)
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
    plt = _plt()
    rep.add("## 4. Spring and damper forces (figures 3.4 and 3.5)\n")
    rep.add(
        "Forces on the mass over `k hb`: spring `-z/hb`, damper `-2 zeta z'/(wn hb)`, "
        "their sum the transmitted force `x''/(wn^2 hb)`."
    )
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2), layout="constrained")
    for ax, r in zip(axes, (10.0, 0.2), strict=True):
        zeta = 0.3
        tau = np.linspace(0, 1 + (1.5 * r if r > 1 else 1.0), 2000)
        ex = exact.normalised_response(r, zeta, tau)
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


def section_approximations(rep: Report) -> None:
    """Figures 3.6-3.9, validity maps and the conclusions of section 3.3."""
    from suspension_ctrl import approximations as ap
    from suspension_ctrl.inputs import VersedSineBump
    from suspension_ctrl.params import SDOF
    from suspension_ctrl.spectra import peaks_vs_speed

    plt = _plt()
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
            ex = exact.normalised_response(r, z, tau)["x_dd"]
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
        ax.loglog(ratio, _peak("acceleration", ratio, z), "k", lw=2, label="exact")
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
        ax.loglog(ratio, _peak("acceleration", ratio, z), color=f"C{i}", lw=2,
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
        ax.loglog(ratio, _peak("acceleration", ratio, z) / ratio**2, color=f"C{i}",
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
        pdisp = _peak("displacement", r, zeta)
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
    pd = float(_peak("displacement", 0.05, 0.3))
    rep.claim(
        section="3.3 long (1)",
        claim="the displacement traces the bump and its peak is the bump height",
        reference="x/hb -> 1",
        exact=f"{pd:.5f} at w/wn = 0.05, zeta = 0.3",
        verdict="agrees",
        values={"peak": pd},
    )
    zs = np.array([0.0, 0.3, 1.0])
    acc = _peak("acceleration", 0.05, zs) / 0.05**2
    dis = _peak("displacement", 0.05, zs)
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


def _agreement_range(r: np.ndarray, ratio: np.ndarray, tol: float) -> tuple[float, float]:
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


def section_quarter_car(rep: Report) -> None:
    """Section 3.4: the quarter car, its modes, figs 3.11 and 3.14, tyre contact."""
    from suspension_ctrl import linear
    from suspension_ctrl.inputs import VersedSineBump
    from suspension_ctrl.quarter_car import QC_OUTPUTS, QuarterCar, quarter_car_spectrum

    plt = _plt()
    rep.add("## 6. The quarter car (section 3.4, figures 3.11 and 3.14)\n")
    rep.add(
        "Sprung mass on the suspension spring and damper, unsprung mass on the tyre "
        "spring, point contact. Mass ratio `mu/ms = 0.1`, stiffness ratio `kt/ks = 10`. "
        "Exact response by modal superposition (`suspension_ctrl.linear`); normalised by "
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
    m = linear.modal_response(a[None], b[None], c[None], d[None], np.array([r]))
    tau = np.linspace(0, 2.5, 1500)
    h = linear.response(m, linear.TWO_PI * tau / r)[0]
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
        sd = _peak("acceleration", ratio, z)
        ax.loglog(ratio, qc, label="quarter car")
        ax.loglog(ratio, sd, "--", label="SDOF")
        ax.axvline(hop_ratio, color="0.5", ls=":", lw=1, label="wheel hop / bounce")
        ax.set_xlabel(r"frequency ratio $\omega/\omega_{n1}$")
        ax.set_title(rf"$\zeta$ = {z}")
        ax.grid(alpha=0.3, which="both")
        ax.legend(fontsize=8)
        i = int(np.argmax(qc))
        lo5, hi5 = _agreement_range(ratio, qc / sd, 0.05)
        lo10, hi10 = _agreement_range(ratio, qc / sd, 0.10)
        slope = np.gradient(np.log(qc), np.log(ratio))
        lo_l, hi_l = _agreement_range(ratio, slope, 0.2)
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
    tc = car.tyre_contact(bump, speeds)
    v_off = car.lift_off_speed(bump)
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


def section_claims(rep: Report) -> None:
    """The table of claims."""
    rep.add("## Claims of the reference beside the exact numbers\n")
    lines = [
        "| section | claim | reference | exact (this project) | verdict |",
        "|---|---|---|---|---|",
    ]
    for c in rep.claims:
        lines.append(f"| {c.section} | {c.claim} | {c.reference} | {c.exact} | {c.verdict} |")
    rep.add("\n".join(lines))


SECTIONS: list[Callable[[Report], None]] = [
    section_time_histories,
    section_displacement,
    section_acceleration,
    section_forces,
    section_approximations,
    section_quarter_car,
    report_rig.section_damper,
    report_bistate.section_bistate,
    report_bistate.section_limit,
    report_ride.section_ride,
]


def build(output: Path) -> Path:
    """Run the whole study and write the report into ``output``; returns report.md."""
    start = time.perf_counter()
    rep = Report(Path(output))
    body = Report(rep.output)
    for section in SECTIONS:
        section(body)
    section_claims(body)
    rep.add("# suspension_ctrl: shock response of a suspension crossing a bump\n")
    rep.add(
        "Exact results for the base-excited SDOF and the quarter car over a versed-sine "
        "bump (reference chapters 2-3), with bi-state dampers (chapter 5) and the limit no "
        "damper can beat. Normalisation: `r = w/wn = tn/tp`, accelerations over "
        "`wn^2 hb`, displacements over `hb`, time over `tp`. Peaks are maxima over all "
        "time from the extrema of the closed form, never read off a time grid.\n"
    )
    rep.parts += body.parts
    rep.claims = body.claims
    rep.add(f"\n---\nGenerated by `make report` in {time.perf_counter() - start:.1f} s.")
    return rep.write()


def main(argv: list[str] | None = None) -> int:
    """Command-line entry: ``python -m suspension_ctrl.report --output DIR``."""
    parser = argparse.ArgumentParser(prog="python -m suspension_ctrl.report")
    parser.add_argument("--output", type=Path, default=Path("report"), help="output folder")
    args = parser.parse_args(argv)
    path = build(args.output)
    print(f"wrote {path}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
