"""Matplotlib figures from result objects; matplotlib is imported only when plotting."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl.errors import ParameterError

if TYPE_CHECKING:
    from matplotlib.axes import Axes

    from suspension_ctrl.analysis.spectra import ShockSpectrum

_AXIS_LABELS = {
    "ratio": r"frequency ratio $\omega/\omega_n = t_n/t_p$",
    "period_ratio": r"duration ratio $t_p/t_n$",
    "zeta": r"damping ratio $\zeta$",
    "alpha": r"ratio of damping coefficients $\alpha$",
}
_QUANTITY_LABELS = {
    "acceleration": r"peak acceleration $|\ddot x|_{max}/(\omega_n^2 h_b)$",
    "displacement": r"peak displacement $|x|_{max}/h_b$",
    "relative_displacement": r"peak relative displacement $|z|_{max}/h_b$",
    "velocity": r"peak velocity $|\dot x|_{max}/(\omega_n h_b)$",
    "relative_velocity": r"peak relative velocity $|\dot z|_{max}/(\omega_n h_b)$",
    "spring_force": r"peak spring force $/(k h_b)$",
    "damper_force": r"peak damper force $/(k h_b)$",
    "transmitted_force": r"peak transmitted force $/(k h_b)$",
    "unsprung_acceleration": r"peak unsprung acceleration $|\ddot x_u|_{max}/(\omega_n^2 h_b)$",
    "tyre_force": r"peak dynamic tyre force $/(k_t h_b)$",
}


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=(6.4, 4.2), layout="constrained")
    return ax


def plot_spectrum(
    spectrum: ShockSpectrum,
    quantity: str = "acceleration",
    x: str = "ratio",
    ax: Axes | None = None,
    part: str = "peak",
    logx: bool | None = None,
    **kwargs: Any,
) -> Axes:
    """Plot a spectrum quantity, one line per value of the other grid coordinate.

    Parameters
    ----------
    spectrum : ShockSpectrum
        Result of :func:`suspension_ctrl.analysis.spectra.shock_spectrum`.
    quantity : str
        ``acceleration``, ``displacement``, ``relative_displacement``,
        ``relative_velocity``, or a force: ``spring_force``, ``damper_force``,
        ``transmitted_force``.
    x : str
        Horizontal axis: ``ratio`` (``w/wn``), ``period_ratio`` (``tp/tn``), ``zeta`` or
        (bi-state spectra) ``alpha``.
    ax : matplotlib.axes.Axes, optional
        Axes to draw on; a new figure if omitted.
    part : str
        ``peak`` (over all time), ``primary`` (during the bump) or ``residual``.
    logx : bool, optional
        Logarithmic horizontal axis; default for ``ratio`` and ``period_ratio``.
    **kwargs
        Passed to ``Axes.plot``.

    Returns
    -------
    matplotlib.axes.Axes
    """
    ds = spectrum.dataset
    name = f"{part}_{quantity}"
    if name not in ds:
        raise ParameterError(f"`quantity`/`part`: no variable {name!r} in this spectrum")
    if x not in _AXIS_LABELS:
        raise ParameterError(f"`x`: must be one of {', '.join(_AXIS_LABELS)}, got {x!r}")
    along = "ratio" if x == "period_ratio" else x
    if along not in ds[name].dims:
        raise ParameterError(f"`x`: {x!r} is not a dimension of this spectrum")
    rest = [d for d in ds[name].dims if d != along]
    other = next((d for d in rest if ds.sizes[d] > 1), rest[0] if rest else None)
    extra = [d for d in rest if d != other and ds.sizes[d] > 1]
    if extra:
        raise ParameterError(
            f"`x`: select single values of {', '.join(extra)} first to plot against {x!r} "
            f"(e.g. .sel({extra[0]}={ds[extra[0]].values[0]:g}))"
        )
    data = ds[name].squeeze([d for d in rest if d != other], drop=True)
    ax = _axes(ax)
    xs = ds[x].values
    symbols = {"zeta": r"$\zeta$", "ratio": r"$\omega/\omega_n$", "alpha": r"$\alpha$"}
    for val in (ds[other].values if other else [None]):
        ys = (data.sel({other: val}) if other else data).values
        label = None if other is None else f"{symbols.get(other, other)} = {val:g}"
        order = np.argsort(xs)
        ax.plot(xs[order], ys[order], label=label, **kwargs)
    if logx is None:
        logx = x in ("ratio", "period_ratio")
    if logx:
        ax.set_xscale("log")
    label = _QUANTITY_LABELS.get(quantity, quantity)
    xlabel = _AXIS_LABELS[x]
    if spectrum.model == "quarter-car":
        # normalised by the bounce frequency of the springs in series
        xlabel = xlabel.replace(r"\omega_n", r"\omega_{n1}").replace("t_n", "t_{n1}")
        label = label.replace(r"\omega_n", r"\omega_{n1}").replace("k h_b", "k_s h_b")
    ax.set_xlabel(xlabel)
    if part != "peak":
        label = f"{part} " + label
    ax.set_ylabel(label)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return ax


def plot_time_history(
    tau: np.ndarray,
    series: dict[str, np.ndarray],
    ax: Axes | None = None,
    title: str | None = None,
    **kwargs: Any,
) -> Axes:
    """Plot normalised time histories against ``t/tp``, one line per entry of ``series``."""
    ax = _axes(ax)
    for label, values in series.items():
        ax.plot(tau, values, label=label, **kwargs)
    ax.axvline(1.0, color="0.5", lw=0.8, ls=":")
    ax.set_xlabel(r"time $t/t_p$")
    ax.set_ylabel("normalised response")
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    return ax
