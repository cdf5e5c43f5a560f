"""R.m.s. responses on random roads by exact runs over seeded realisations.

A damper that is not linear (piece-wise linear, bi-state, or a tyre that leaves the
road) has no Lyapunov equation: its r.m.s. on an ISO 8608 road is estimated from
independent realisations of the road (:func:`~suspension_ctrl.roads.random.
road_realisation`, Gaussian, periodic, linear between samples). Each realisation is
solved exactly by the hybrid layer (:func:`~suspension_ctrl.hybrid.study.
bump_response`: linear between knots, every damper switch a root of the exact
segment), and each output's mean square over the stationary part of the run is
integrated on the exact solution (three-point Gauss-Legendre rule on every interval
between the wheels' knots, where the solution is smooth). The realisations'
mean squares are independent samples; the estimate is their mean, with a Student-t
confidence interval, and the r.m.s. its square root (the interval's ends too).

The stationary part starts once every wheel has travelled ``warmup`` metres of the
road (the run starts from rest) and ends when the first wheel reaches the road's end.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl import sweep
from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.contract import as_model

if TYPE_CHECKING:
    import pandas as pd

#: Five-point Gauss-Legendre nodes and weights on [0, 1].
_GL_NODES, _GL_WEIGHTS = (0.5 + 0.5 * x for x in np.polynomial.legendre.leggauss(5))
_GL_WEIGHTS = _GL_WEIGHTS - 0.5
#: Longest step of the rule, in radians of the fastest mode: its relative error is
#: then below about 1e-12 (``(w h)^10 / 2.6e12`` for ``exp(i w t)``).
_GL_PHASE = 1.0
#: Typical cost of one exact run per knot of the road [s] (sets the sweep's chunks).
SECONDS_PER_KNOT = 1.5e-3


@dataclass(frozen=True)
class RealisationRMS:
    """R.m.s. estimates of a model's outputs on a random road at one speed (SI units).

    Attributes
    ----------
    speed : float
        [m/s].
    roughness : float
        ``Gd(n0)`` [m^3].
    waviness : float
        ``w`` [-].
    realisations : int
        Independent realisations solved.
    confidence : float
        Level of the intervals (0.95 for 95 %).
    rms : dict of str to float
        The estimate of each output's r.m.s. (its own unit).
    low, high : dict of str to float
        The confidence interval's ends for the r.m.s.
    mean_squares : dict of str to ndarray
        Each realisation's mean square, for other statistics.
    failed : dict of int to str
        Realisations (by seed) whose run failed, with the message; left out.
    """

    speed: float
    roughness: float
    waviness: float
    realisations: int
    confidence: float
    rms: dict[str, float] = field(default_factory=dict)
    low: dict[str, float] = field(default_factory=dict)
    high: dict[str, float] = field(default_factory=dict)
    mean_squares: dict[str, np.ndarray] = field(default_factory=dict)
    failed: dict[int, str] = field(default_factory=dict)

    def relative_halfwidth(self, output: str) -> float:
        """Half the confidence interval over the estimate for ``output`` [-]."""
        return 0.5 * (self.high[output] - self.low[output]) / self.rms[output]

    def to_dict(self) -> dict[str, Any]:
        """Flat row: ``speed``, ``roughness``, ``waviness``, ``realisations``, and for
        each output ``rms_<output>``, ``rms_<output>_low``, ``rms_<output>_high``."""
        row: dict[str, Any] = {"speed": self.speed, "roughness": self.roughness,
                               "waviness": self.waviness,
                               "realisations": self.realisations}
        for name, value in self.rms.items():
            row[f"rms_{name}"] = value
            row[f"rms_{name}_low"] = self.low[name]
            row[f"rms_{name}_high"] = self.high[name]
        return row


def window_mean_squares(response: object, cuts: np.ndarray, start: float, end: float,
                        outputs: Sequence[str], rate: float) -> dict[str, float]:
    """Mean square of each output of an exact run over ``[start, end]`` [s].

    ``cuts`` are the times [s] where the solution may not be smooth (the wheels' knots,
    the run's segment starts): between two of them it is a sum of exponentials of rates
    up to ``rate`` [rad/s] in modulus, which the five-point Gauss-Legendre rule on steps
    of at most ``1 / rate`` integrates to about 1e-12.
    """
    inner = cuts[(cuts > start) & (cuts < end)]
    edges = np.unique(np.concatenate([[start, end], inner]))
    h = np.diff(edges)
    parts = np.maximum(np.ceil(h * rate / _GL_PHASE), 1).astype(int)
    step = np.repeat(h / parts, parts)
    left = np.repeat(edges[:-1], parts) + step * (
        np.arange(parts.sum()) - np.repeat(np.cumsum(parts) - parts, parts))
    t = (left[:, None] + step[:, None] * _GL_NODES[None, :]).ravel()
    w = (step[:, None] * _GL_WEIGHTS[None, :]).ravel()
    values = response.evaluate(t)
    span = end - start
    return {name: float(w @ values[name] ** 2) / span for name in outputs}


def weighted_mean_square(response: object, output: str, weighting: str, start: float,
                         end: float, rate: float) -> float:
    """Mean square over ``[start, end]`` [s] of ``output`` of an exact run weighted by
    ``weighting`` (ISO 2631-1, BS 6841), the weighting run from the run's start.

    The output is sampled from the exact solution at ``h = 0.05 / rate`` (``rate`` the
    fastest mode's ``|lambda|`` [rad/s]) and the weighting's state space is stepped by
    its exact discretisation for an input linear between samples (first-order hold):
    the only error is the output's departure from linear between samples, a relative
    ``(|lambda| h)^2 / 12``, below 3e-4; the mean square is the trapezoidal rule on the
    weighted samples (the same order).
    """
    from scipy.signal import cont2discrete, dlsim

    from suspension_ctrl.comfort.random_road import weighting_ss

    aw, bw, cw, dw = weighting_ss(weighting)
    steps = int(math.ceil(end * rate / 0.05))
    t = np.linspace(0.0, end, steps + 1)
    u = response.evaluate(t)[output]
    ad, bd, cd, dd, h = cont2discrete((aw, bw, cw, np.array([[dw]])), end / steps,
                                      method="foh")
    _, y, _ = dlsim((ad, bd, cd, dd, h), u)
    y = y.ravel()
    keep = t >= start
    tk, yk = t[keep], y[keep]
    return float(np.trapezoid(yk**2, tk) / (tk[-1] - tk[0]))


def _fastest_rate(mdl) -> float:
    """Largest ``|lambda|`` [rad/s] of the model with each damper at zero and at twice
    its coefficient: a bound, with margin, on the rates of the hybrid layer's modes."""
    rates = [float(np.max(np.abs(np.linalg.eigvals(mdl.a))))]
    for factor in (-1.0, 1.0):
        a = mdl.a.copy()
        for port in mdl.dampers:
            # the port's force column times its own velocity row, scaled
            a = a - factor * port.coefficient * np.outer(mdl.b[:, port.force],
                                                         port.c[1])
        rates.append(float(np.max(np.abs(np.linalg.eigvals(a)))))
    return 2.0 * max(rates)


def realisation_kernel(seed: np.ndarray, speed: np.ndarray, *, model: object,
                       dampers: object, roughness: float, waviness: float, length: float,
                       spacing: float, warmup: float, contact: str, outputs: tuple[str, ...],
                       weighted: tuple[tuple[str, str], ...] = ()
                       ) -> dict[str, np.ndarray]:
    """Sweep kernel: each point's mean squares ``ms_<output>`` (and
    ``ms_weighted_<output>`` for each ``(output, weighting)`` of ``weighted``) on the
    realisation of seed ``seed[i]`` at ``speed[i]`` [m/s] (see :func:`realisation_rms`)."""
    from suspension_ctrl.hybrid.study import bump_response
    from suspension_ctrl.roads.random import road_realisation

    mdl = as_model(model)
    positions = np.asarray(mdl.wheel_positions, float)
    cols = {f"ms_{name}": np.empty(seed.size) for name in outputs}
    cols.update({f"ms_weighted_{name}": np.empty(seed.size) for name, _ in weighted})
    rate = _fastest_rate(mdl)
    for i, (s, x) in enumerate(zip(seed, speed, strict=True)):
        road = road_realisation(roughness, length, waviness=waviness, spacing=spacing,
                                seed=int(s), amplitudes="gaussian")
        res = bump_response(mdl, dampers, road, float(x), contact=contact)
        dist, _ = road.knots()
        cuts = np.concatenate([(positions[:, None] + dist[None, :]).ravel() / x,
                               res.segment_starts])
        start = (warmup + positions.max()) / x
        found = window_mean_squares(res, cuts, start, road.length / x, outputs, rate)
        for name in outputs:
            cols[f"ms_{name}"][i] = found[name]
        for name, weighting in weighted:
            cols[f"ms_weighted_{name}"][i] = weighted_mean_square(
                res, name, weighting, start, road.length / x, rate)
    return cols


def realisation_rms(model: object, dampers: object, speed: float, roughness: float, *,
                    waviness: float = 2.0, realisations: int = 10, length: float = 200.0,
                    spacing: float = 0.1, warmup: float = 40.0, seed: int = 0,
                    outputs: Sequence[str] | None = None,
                    weighted: Mapping[str, str] | None = None, contact: str = "bilateral",
                    confidence: float = 0.95, executor: object = None,
                    progress: bool | None = None) -> RealisationRMS:
    """R.m.s. of a model's outputs with any dampers on an ISO 8608 road, estimated from
    exact runs over independent seeded realisations, with a confidence interval.

    Parameters
    ----------
    model : Model or a vehicle with ``.model()``
        The suspension (SI); every wheel on the first one's track, delayed.
    dampers : damper description or dict of port name to one
        As for :func:`~suspension_ctrl.hybrid.study.bump_response` (a
        :class:`~suspension_ctrl.hybrid.dampers.LinearDamper`,
        :class:`~suspension_ctrl.hybrid.dampers.JounceRebound`, a piece-wise linear
        damper...).
    speed : float
        [m/s], > 0.
    roughness : float
        ``Gd(n0)`` [m^3], > 0 (:func:`~suspension_ctrl.roads.random.class_roughness`).
    waviness : float
        ``w`` [-], > 0.
    realisations : int
        Independent realisations, >= 2 (seeds ``seed``, ``seed + 1``, ...).
    length : float
        Length of each realisation [m], > ``warmup`` plus the wheelbase.
    spacing : float
        Distance between the road's samples [m], > 0 (the realisation holds spatial
        frequencies up to ``1 / (2 spacing)`` cycle/m).
    warmup : float
        Road [m] every wheel travels before the mean squares start (the run starts at
        rest), >= 0; several of the slowest mode's wavelengths ``V / f``.
    seed : int
        The first realisation's seed.
    outputs : sequence of str, optional
        The outputs to estimate (default every output of the model).
    weighted : mapping of str to str, optional
        ``{output: weighting}``: also estimate ``weighted_<output>``, the output weighted
        by an ISO 2631-1 / BS 6841 weighting (``{"body_acceleration": "Wk"}``), from the
        exact output sampled finely and the weighting's exact first-order-hold
        discretisation (:func:`weighted_mean_square`, relative error below 3e-4).
    contact : {"bilateral", "unilateral"}
        Tyres glued to the road, or leaving it when their load falls to zero.
    confidence : float
        Level of the Student-t interval, in (0, 1).
    executor : None, int or executor
        Where the realisations run (:func:`suspension_ctrl.sweep.run`).
    progress : bool or None
        Progress bar on stderr (see :func:`suspension_ctrl.sweep.run`).

    Returns
    -------
    RealisationRMS

    Raises
    ------
    ParameterError
        For bad input, an unknown output, or when fewer than two realisations succeed.
    """
    mdl = as_model(model)
    speed = v.positive_scalar("speed", speed)
    roughness = v.positive_scalar("roughness", roughness)
    waviness = v.positive_scalar("waviness", waviness)
    length = v.positive_scalar("length", length)
    spacing = v.positive_scalar("spacing", spacing)
    warmup = v.nonnegative_scalar("warmup", warmup)
    if not (isinstance(realisations, (int, np.integer)) and realisations >= 2):
        raise ParameterError(f"`realisations`: must be an integer >= 2, got {realisations!r}")
    if not 0.0 < confidence < 1.0:
        raise ParameterError(f"`confidence`: must be in (0, 1), got {confidence!r}")
    reach = warmup + max(mdl.wheel_positions)
    if not length > reach + 10 * spacing:
        raise ParameterError(f"`length`: {length:g} m leaves no road to average over after "
                             f"the warm-up and the wheelbase ({reach:g} m)")
    names = tuple(mdl.outputs if outputs is None else outputs)
    for name in names:
        if name not in mdl.outputs:
            raise ParameterError(f"`outputs`: {mdl.name!r} has no output {name!r}; its "
                                 f"outputs are {', '.join(mdl.outputs)}")
    pairs = tuple((name, w) for name, w in (weighted or {}).items())
    if pairs:
        from suspension_ctrl.comfort.weighting import get_weighting

        for name, w in pairs:
            if name not in mdl.outputs:
                raise ParameterError(f"`weighted`: {mdl.name!r} has no output {name!r}")
            get_weighting(w)
    seeds = seed + np.arange(realisations)
    knots = length / spacing * (1 + len(mdl.wheel_positions))
    res = sweep.run(realisation_kernel, {"seed": seeds, "speed": np.full(realisations, speed)},
                    seconds_per_point=SECONDS_PER_KNOT * knots, executor=executor,
                    progress=progress, desc="realisations",
                    names=tuple(f"ms_{n}" for n in names) + tuple(
                        f"ms_weighted_{n}" for n, _ in pairs), model=mdl, dampers=dampers,
                    roughness=roughness, waviness=waviness, length=length,
                    spacing=spacing, warmup=warmup, contact=contact, outputs=names,
                    weighted=pairs)
    failed = {int(seeds[i]): msg for i, msg in res.messages.items()}
    ok = res.ok
    count = int(ok.sum())
    if count < 2:
        raise ParameterError(f"`realisations`: only {count} of {realisations} runs succeeded"
                             + (f"; first failure: {next(iter(failed.values()))}"
                                if failed else ""))
    from scipy.stats import t as student

    factor = float(student.ppf(0.5 + 0.5 * confidence, count - 1)) / math.sqrt(count)
    rms, low, high, squares = {}, {}, {}, {}
    for name in names + tuple(f"weighted_{n}" for n, _ in pairs):
        ms = res.columns[f"ms_{name}"][ok]
        mean, half = float(ms.mean()), factor * float(ms.std(ddof=1))
        rms[name] = math.sqrt(mean)
        low[name] = math.sqrt(max(mean - half, 0.0))
        high[name] = math.sqrt(mean + half)
        squares[name] = ms
    return RealisationRMS(speed, roughness, waviness, count, float(confidence), rms, low,
                          high, squares, failed)


def realisations_dataframe(results: Sequence[RealisationRMS] | Mapping[Any, RealisationRMS]
                           ) -> pd.DataFrame:
    """Rows of :meth:`RealisationRMS.to_dict` as a :class:`pandas.DataFrame` (one per
    result; a mapping's keys become the index)."""
    import pandas as pd

    if isinstance(results, Mapping):
        return pd.DataFrame([r.to_dict() for r in results.values()], index=list(results))
    return pd.DataFrame([r.to_dict() for r in results])


__all__ = ["RealisationRMS", "realisation_rms", "realisations_dataframe",
           "weighted_mean_square", "window_mean_squares"]
