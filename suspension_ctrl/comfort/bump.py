"""Exact ISO 2631-1 comfort metrics of a linear model's weighted output over a bump.

A linear model's output weighted by an ISO 2631-1 weighting is itself a linear model:
the weighting's state space (:func:`~suspension_ctrl.comfort.random_road.weighting_ss`,
its stages in series) appended, fed by the output (:func:`weighted_model`). Its response
to a bump is known exactly, segment by segment, from matrix exponentials
(:class:`~suspension_ctrl.engine.response.SegmentedResponse`), so the metrics of the
weighted record need no sampling:

* ``energy = int_0^inf a_w^2 dt`` [m^2/s^3] and ``VDV = (int_0^inf a_w^4 dt)^(1/4)``
  [m/s^1.75]: Gauss-Legendre quadrature of the exact response on panels between its
  breakpoints, halved where two panels disagree with one, and an exact remainder after
  the last panel (observability Gramians of the free decay);
* ``MTVV``: the largest running r.m.s. (linear integration over ``tau = 1 s``), at a
  grid point or at a root of its rate ``(a_w(t)^2 - a_w(t - tau)^2) / tau``;
* ``peak``: the exact extremes of the engine;
* ``a_w`` over a duration ``T``: by default the event's duration, after which less than
  ``rtol`` of the energy remains.

NumPy only at import; SciPy and the engine are imported when a metric is computed,
pandas by :func:`comfort_dataframe`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.comfort.metrics import TAU, comfort_label
from suspension_ctrl.comfort.random_road import weighting_ss
from suspension_ctrl.comfort.weighting import get_weighting
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.models.contract import DamperPort, Model, TyrePort, as_model

if TYPE_CHECKING:
    import pandas as pd

    from suspension_ctrl.engine.response import SegmentedResponse

#: Gauss-Legendre nodes per panel.
GAUSS_ORDER = 20
#: Most quadrature panels (and grid points of the MTVV search) for one passage.
MAX_PANELS = 400_000
#: Times evaluated per call of the engine (bounds the memory of one call).
_BLOCK = 100_000
#: Sub-intervals of a grid interval searched for a root pair of the MTVV's rate.
_SUBDIVIDE = 16
#: Bisection steps refining a root of the MTVV's rate (width ``h / 2^50``).
_BISECTIONS = 50


def _weighting_name(weighting: str | None) -> str | None:
    """The weighting's canonical name, or ``None`` for no weighting."""
    if weighting is None or (isinstance(weighting, str)
                             and weighting.strip().lower() == "none"):
        return None
    return get_weighting(weighting).name


def _output_row(mdl: Model, output: str) -> int:
    if not isinstance(output, str) or output not in mdl.outputs:
        raise ParameterError(f"`output`: {mdl.name!r} has no output {output!r}; its outputs "
                             f"are {', '.join(mdl.outputs)}")
    return mdl.outputs.index(output)


def weighted_model(model: object, output: str = "body_acceleration",
                   weighting: str = "Wk") -> Model:
    """The model with the weighting's state space appended, fed by one of its outputs.

    With the model ``x' = A x + B u``, ``q = C x + D u`` and the weighting's ``(A_w,
    B_w, C_w, D_w)`` (:func:`~suspension_ctrl.comfort.random_road.weighting_ss`), the
    weighting's input is the output ``q_j = C_j x + D_j u`` (its direct feedthrough of
    the road and of the damper forces included), so that

        x_w' = B_w C_j x + A_w x_w + B_w D_j u,
        weighted_<output> = D_w C_j x + C_w x_w + D_w D_j u.

    Every input keeps its column, so a damper's force drives the weighting through
    ``D_j`` as it drives the output: the hybrid layer's model without the damper
    coefficients (:meth:`~suspension_ctrl.models.contract.Model.without_dampers`) is
    the weighting appended to the bare model.

    Parameters
    ----------
    model : Model, vehicle or python-control system
        Anything :func:`~suspension_ctrl.models.contract.as_model` takes (SI).
    output : str
        The output to weight (an acceleration [m/s^2] for the ISO weightings; ``We``
        takes an angular acceleration [rad/s^2]).
    weighting : str
        ``Wk`` (vertical, seated), ``Wd``, ``Wf``, ``Wc``, ``We``, ``Wj`` or ``Wb``.

    Returns
    -------
    Model
        The original states, then the weighting's (``<weighting>_<output>_<i>``); the
        original outputs, inputs, wheel positions, dampers (their rows extended by zeros
        for the new states) and tyres, then one more output ``weighted_<output>`` in the
        output's unit. ``energy`` is ``None`` (the weighting stores none that the model
        knows of); ``parameters`` hold the original model's, the output and the
        weighting.

    Raises
    ------
    ParameterError
        For an unknown output or weighting, or a model that has an output
        ``weighted_<output>`` already.
    """
    mdl = as_model(model)
    j = _output_row(mdl, output)
    name = _weighting_name(weighting)
    if name is None:
        raise ParameterError(f"`weighting`: weighted_model needs a weighting (Wk, Wd, ...), "
                             f"got {weighting!r}")
    new = f"weighted_{output}"
    if new in mdl.outputs:
        raise ParameterError(f"`output`: {mdl.name!r} has an output {new!r} already")
    aw, bw, cw, dw = weighting_ss(name)
    bw, cw = bw[:, 0], cw[0]
    n, nw = mdl.n_states, aw.shape[0]
    cj, dj = mdl.c[j], mdl.d[j]
    a = np.block([[mdl.a, np.zeros((n, nw))], [np.outer(bw, cj), aw]])
    b = np.vstack([mdl.b, np.outer(bw, dj)])
    c = np.block([[mdl.c, np.zeros((mdl.c.shape[0], nw))],
                  [np.concatenate([dw * cj, cw])[None, :]]])
    d = np.vstack([mdl.d, dw * dj[None, :]])
    pad = np.zeros((2, nw))
    dampers = tuple(DamperPort(p.name, p.wheel, p.force, np.hstack([p.c, pad]), p.d,
                               p.coefficient, None if p.sprung_velocity is None else (
                                   np.concatenate([p.sprung_velocity[0], np.zeros(nw)]),
                                   p.sprung_velocity[1]))
                    for p in mdl.dampers)
    tyres = tuple(TyrePort(t.name, t.wheel, np.concatenate([t.c, np.zeros(nw)]),
                           t.stiffness, t.damping, t.static_mass, t.force_output)
                  for t in mdl.tyres)
    return Model(a, b, c, d, inputs=mdl.inputs, outputs=(*mdl.outputs, new),
                 wheel_positions=mdl.wheel_positions, units=(*mdl.units, mdl.units[j]),
                 states=(*mdl.states, *(f"{name}_{output}_{i}" for i in range(nw))),
                 dampers=dampers, name=f"{mdl.name}+{name}",
                 reference_frequency=mdl.reference_frequency,
                 parameters={"type": "weighted", "model": dict(mdl.parameters),
                             "output": output, "weighting": name},
                 energy=None, tyres=tyres)


@dataclass(frozen=True)
class BumpComfort:
    """ISO 2631-1 metrics of a model's (weighted) output over one bump (SI units).

    Every value is of the exact response, over all time from the first wheel reaching
    the road feature, except ``a_w`` (and the ratios that use it), which is over
    ``[0, duration]``.

    Attributes
    ----------
    vdv : float
        Vibration dose value ``(int_0^inf a_w^4 dt)^(1/4)`` [m/s^1.75].
    energy : float
        ``int_0^inf a_w^2 dt`` [m^2/s^3].
    a_w : float
        R.m.s. value over the duration, ``sqrt(int_0^T a_w^2 dt / T)`` [m/s^2].
    duration : float
        ``T`` [s]: the event's (less than ``rtol`` of the energy remains after it) or
        the one asked for.
    mtvv : float
        Maximum transient vibration value: the largest running r.m.s.
        ``sqrt(int_{t-tau}^t a_w^2 ds / tau)`` over all ``t`` [m/s^2].
    mtvv_time : float
        The ``t`` of that maximum [s].
    peak : float
        ``max |a_w|`` over all time [m/s^2].
    peak_time : float
        Its time [s].
    crest_factor : float
        ``peak / a_w``.
    mtvv_ratio : float
        ``mtvv / a_w``.
    vdv_ratio : float
        ``vdv / (a_w T^(1/4))``.
    comfort : str
        The ISO 2631-1 Annex C label of ``a_w``
        (:func:`~suspension_ctrl.comfort.metrics.comfort_label`).
    speed : float
        Forward speed [m/s].
    output : str
        The model's output that was weighted.
    weighting : str or None
        The weighting's name, ``None`` for the unweighted output.
    tau : float
        Integration time of the running r.m.s. [s].

    The units are those of an acceleration output; for another output [u] read [u]
    for m/s^2 (``energy`` [u^2 s], ``vdv`` [u s^(1/4)]).
    """

    vdv: float
    energy: float
    a_w: float
    duration: float
    mtvv: float
    mtvv_time: float
    peak: float
    peak_time: float
    crest_factor: float
    mtvv_ratio: float
    vdv_ratio: float
    comfort: str
    speed: float
    output: str
    weighting: str | None
    tau: float = TAU

    def to_dict(self) -> dict[str, Any]:
        """The attributes as a dict: floats in SI units, the label and the names."""
        return asdict(self)


# -- the passage's exact record -------------------------------------------------------
@lru_cache(maxsize=4)
def _gauss(order: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre nodes and weights on ``[0, 1]``."""
    x, w = np.polynomial.legendre.leggauss(order)
    return 0.5 * (x + 1.0), 0.5 * w


@dataclass(frozen=True, eq=False)
class _System:
    """The one-output system whose response is integrated, and its free-decay forms."""

    model: Model  # road inputs only, one output
    gram0: np.ndarray  # int_0^inf q^2 = w^T gram0 w for the free decay from w
    gram1: np.ndarray  # the same for q'
    sigma: float  # slowest decay rate [1/s]
    fastest: float  # largest |eigenvalue| [rad/s]
    output: str
    weighting: str | None


def _system(model: object, output: str, weighting: str | None) -> _System:
    """The weighted output as a one-output model, checked stable, with its Gramians."""
    from scipy.linalg import solve_continuous_lyapunov

    mdl = as_model(model)
    _output_row(mdl, output)
    name = _weighting_name(weighting)
    if name is None:
        full, row = mdl, mdl.output_index(output)
    else:
        full = weighted_model(mdl, output, name)
        row = len(full.outputs) - 1
    k = full.n_road_inputs
    one = Model(full.a, full.b[:, :k], full.c[[row]], full.d[[row], :k], inputs=full.inputs,
                outputs=(full.outputs[row],), wheel_positions=full.wheel_positions,
                units=(full.units[row],), states=full.states, name=full.name)
    one.check_stable("`model`")
    a, c = one.a, one.c[0]
    grams = []
    for r in (c, c @ a):
        g = solve_continuous_lyapunov(a.T, -np.outer(r, r))
        grams.append(0.5 * (g + g.T))
    lam = one.poles()
    return _System(one, grams[0], grams[1], float(np.min(-lam.real)),
                   float(np.max(np.abs(lam))), output, name)


class _Record:
    """The exact output ``q(t)`` of one passage and its integrals.

    Parameters
    ----------
    system : _System
        The one-output system.
    road : road profile
        The road.
    speed : float
        [m/s].
    """

    def __init__(self, system: _System, road: object, speed: float) -> None:
        from suspension_ctrl.engine.response import SegmentedResponse
        from suspension_ctrl.engine.segmented import check_model_road

        mdl = system.model
        check_model_road(mdl, road)
        self.system = system
        self.response: SegmentedResponse = SegmentedResponse(mdl, road, speed)
        self.breakpoints = np.unique(self.response.breakpoints)
        pieces = road.pieces(speed)
        if pieces.b[-1] != 0 or pieces.c[-1] != 0:
            raise ParameterError("`road`: must end flat (its last piece has a slope or a "
                                 "sinusoid), so that the response decays after it")
        # after the road: constant inputs, the state tends to x_inf
        y_end = float(pieces.a[-1])
        u = np.array([y_end if r.signal == "displacement" else 0.0 for r in mdl.inputs])
        self.x_inf = -np.linalg.solve(mdl.a, mdl.b @ u)
        self.q_inf = float(mdl.c[0] @ self.x_inf + mdl.d[0] @ u)
        self.omega = max(system.fastest, abs(float(pieces.omega)))

    def q(self, t: np.ndarray) -> np.ndarray:
        """The output at times ``t`` [s] (any shape), zero before ``t = 0``."""
        t = np.asarray(t, float)
        flat = t.ravel()
        out = np.zeros(flat.size)
        for i in range(0, flat.size, _BLOCK):
            part = flat[i:i + _BLOCK]
            out[i:i + _BLOCK] = self.response.evaluate(np.maximum(part, 0.0))[0]
        out[flat < 0] = 0.0
        return out.reshape(t.shape)

    def integrals(self, lo: np.ndarray, hi: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Gauss-Legendre ``int q^2`` and ``int q^4`` over each ``[lo, hi]``."""
        x, w = _gauss(GAUSS_ORDER)
        h = hi - lo
        q2 = self.q(lo[:, None] + h[:, None] * x[None, :]) ** 2
        return (q2 @ w) * h, (q2 * q2 @ w) * h

    def remainder(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """``(int_t^inf q^2, int_t^inf q'^2)`` exactly, for ``t`` after the last breakpoint."""
        wdev = self.response.states(np.atleast_1d(t)).T - self.x_inf  # (N, n)
        r0 = np.einsum("ni,ij,nj->n", wdev, self.system.gram0, wdev)
        r1 = np.einsum("ni,ij,nj->n", wdev, self.system.gram1, wdev)
        return np.maximum(r0, 0.0), np.maximum(r1, 0.0)


def _split(lo: float, hi: float, step: float) -> tuple[np.ndarray, np.ndarray]:
    """``[lo, hi]`` cut into equal panels no longer than ``step``."""
    count = max(1, math.ceil((hi - lo) / step))
    edges = np.linspace(lo, hi, count + 1)
    return edges[:-1], edges[1:]


class _Quadrature:
    """Converged panels over ``[0, end]`` and the exact remainder after ``end``."""

    def __init__(self, rec: _Record, rtol: float) -> None:
        self.rec = rec
        step = math.pi / rec.omega  # half a period of the fastest mode or input
        bps = rec.breakpoints
        los, his = [], []
        for a, b in zip(bps[:-1], bps[1:], strict=True):
            lo, hi = _split(float(a), float(b), step)
            los.append(lo)
            his.append(hi)
        lo, hi = np.concatenate(los or [np.zeros(0)]), np.concatenate(his or [np.zeros(0)])
        i2, i4 = rec.integrals(lo, hi)
        tot2, tot4 = float(i2.sum()), float(i4.sum())
        # the free decay: chunks until the remainders are below rtol / 10
        start = float(bps[-1])
        chunk = min(TAU, 1.0 / rec.system.sigma)
        los, his = [lo], [hi]
        while True:
            r0, r1 = (float(x[0]) for x in rec.remainder(start))
            bound4 = 2.0 * r0**1.5 * r1**0.5  # int_S q^4 <= sup q^2 int_S q^2
            if r0 <= 0.1 * rtol * (tot2 + r0) and bound4 <= 0.1 * rtol * tot4:
                break
            if r0 == 0.0 and bound4 == 0.0:
                break
            lo, hi = _split(start, start + chunk, step)
            a2, a4 = rec.integrals(lo, hi)
            tot2, tot4 = tot2 + float(a2.sum()), tot4 + float(a4.sum())
            los.append(lo)
            his.append(hi)
            start += chunk
            chunk *= 1.5
            if sum(x.size for x in los) > MAX_PANELS:
                raise SimulationError(
                    f"the free decay after the road needs more than {MAX_PANELS:,} panels: "
                    f"it decays too slowly (slowest rate {rec.system.sigma:.3g} 1/s) for "
                    f"its fastest mode ({rec.omega:.3g} rad/s)")
        self.end = start
        self.rem2 = r0
        self.rem4_bound = bound4
        self._refine(np.concatenate(los), np.concatenate(his), rtol)

    def _refine(self, lo: np.ndarray, hi: np.ndarray, rtol: float) -> None:
        """Halve panels until ``sum |I(panel) - I(halves)| <= rtol / 10`` of each total."""
        rec = self.rec
        mid = 0.5 * (lo + hi)
        c2, c4 = rec.integrals(lo, hi)
        l2, l4 = rec.integrals(lo, mid)
        r2, r4 = rec.integrals(mid, hi)
        while True:
            f2, f4 = l2 + r2, l4 + r4
            tot2 = max(float(f2.sum()) + self.rem2, 1e-300)
            tot4 = max(float(f4.sum()), 1e-300)
            err = np.maximum(np.abs(c2 - f2) / tot2, np.abs(c4 - f4) / tot4)
            if err.sum() <= 0.1 * rtol:
                break
            split = err > 0.1 * rtol / err.size
            split[np.argmax(err)] = True
            if lo.size + split.sum() > MAX_PANELS:
                raise SimulationError(
                    f"the quadrature of the response needs more than {MAX_PANELS:,} panels "
                    f"to reach rtol = {rtol:g}")
            keep = ~split
            # each split panel's halves become panels; their halves are new
            nlo = np.concatenate([lo[split], mid[split]])
            nhi = np.concatenate([mid[split], hi[split]])
            nc2 = np.concatenate([l2[split], r2[split]])
            nc4 = np.concatenate([l4[split], r4[split]])
            nmid = 0.5 * (nlo + nhi)
            nl2, nl4 = rec.integrals(nlo, nmid)
            nr2, nr4 = rec.integrals(nmid, nhi)
            lo, hi, mid = (np.concatenate([x[keep], y]) for x, y in
                           ((lo, nlo), (hi, nhi), (mid, nmid)))
            c2, c4, l2, l4, r2, r4 = (np.concatenate([x[keep], y]) for x, y in
                                      ((c2, nc2), (c4, nc4), (l2, nl2), (l4, nl4),
                                       (r2, nr2), (r4, nr4)))
        # the halves are the panels
        plo = np.concatenate([lo, mid])
        phi = np.concatenate([mid, hi])
        p2, p4 = np.concatenate([l2, r2]), np.concatenate([l4, r4])
        order = np.argsort(plo)
        self.lo, self.hi = plo[order], phi[order]
        self.i2, self.i4 = p2[order], p4[order]
        self.cum2 = np.concatenate([[0.0], np.cumsum(self.i2)])
        # int from each panel's start to infinity, summed from the far end
        self.after2 = np.concatenate([np.cumsum(self.i2[::-1])[::-1] + self.rem2,
                                      [self.rem2]])
        self.energy = float(self.cum2[-1] + self.rem2)
        self.fourth = float(self.i4.sum())

    def _partial(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Panel of each ``t`` (inside ``[0, end)``) and ``int_{lo}^t q^2`` in it."""
        k = np.clip(np.searchsorted(self.lo, t, side="right") - 1, 0, self.lo.size - 1)
        x, w = _gauss(GAUSS_ORDER)
        h = t - self.lo[k]
        q2 = self.rec.q(self.lo[k][:, None] + h[:, None] * x[None, :]) ** 2
        return k, (q2 @ w) * h

    def cumulative(self, t: np.ndarray) -> np.ndarray:
        """``int_0^t q^2`` at times ``t`` [s] (1-D)."""
        t = np.asarray(t, float)
        out = np.zeros(t.size)
        inside = (t > 0) & (t < self.end)
        if np.any(inside):
            k, part = self._partial(t[inside])
            out[inside] = self.cum2[k] + part
        late = t >= self.end
        if np.any(late):
            r0, _ = self.rec.remainder(t[late])
            out[late] = self.cum2[-1] + (self.rem2 - r0)
        return out

    def remaining(self, t: float) -> float:
        """``int_t^inf q^2`` [u^2 s] at one time ``t >= 0``."""
        if t >= float(self.rec.breakpoints[-1]):
            return float(self.rec.remainder(t)[0][0])
        k, part = self._partial(np.array([t]))
        return float(self.after2[k[0]] - part[0])


def _event_duration(quad: _Quadrature, rtol: float) -> float:
    """The time after which less than ``rtol`` of the energy remains [s]."""
    from scipy.optimize import brentq

    target = rtol * quad.energy
    last = float(quad.rec.breakpoints[-1])
    if quad.remaining(last) > target:
        lo, hi = last, quad.end
    else:  # inside the passage: the panel where the remainder crosses the target
        k = int(np.searchsorted(-quad.after2, -target, side="left"))  # after2 decreases
        k = min(max(k, 1), quad.lo.size)
        lo, hi = float(quad.lo[k - 1]), float(quad.hi[k - 1])
    if quad.remaining(hi) > target:
        return hi
    if quad.remaining(lo) <= target:
        return lo
    return float(brentq(lambda t: quad.remaining(t) - target, lo, hi, xtol=1e-14,
                        rtol=4 * np.finfo(float).eps))


def _mtvv(quad: _Quadrature, peak: float, tau: float) -> tuple[float, float]:
    """``(max running r.m.s., its time)`` of the record.

    The running square ``r2(t)`` is sampled on a grid ``tau / 8`` apart (every
    breakpoint and breakpoint ``+ tau`` included) up to ``tau`` after the quadrature's
    end; since ``|d r2 / dt| <= peak^2 / tau``, an interval whose values plus ``h
    peak^2 / tau`` stay below the best sample cannot hold the maximum. The others are cut
    into up to 8, level after level, until they are at most a quarter of a half period
    of the fastest mode or input long; then each is cut into 16 and every sign change
    of ``d r2 / dt`` from ``+`` to ``-`` refined by bisection.
    """
    rec = quad.rec
    end = quad.end + tau
    fine = min(0.25 * math.pi / rec.omega, tau / 8.0)
    bps = rec.breakpoints
    t = np.unique(np.concatenate([np.linspace(0.0, end, math.ceil(8.0 * end / tau) + 1),
                                  bps, bps + tau]))
    t = t[(t >= 0) & (t <= end)]
    slope = peak**2 / tau  # |d r2 / dt| <= max(a_w(t)^2, a_w(t - tau)^2) / tau

    def running(x: np.ndarray) -> np.ndarray:
        return np.maximum(quad.cumulative(x) - quad.cumulative(x - tau), 0.0) / tau

    def rate(x: np.ndarray) -> np.ndarray:  # tau times the slope of the running square
        return rec.q(x) ** 2 - rec.q(x - tau) ** 2

    r2 = running(t)
    used = t.size
    while True:
        h = np.diff(t)
        could = np.flatnonzero(np.maximum(r2[:-1], r2[1:]) + h * slope >= r2.max())
        parts = np.minimum(np.ceil(h[could] / fine), 8).astype(int)
        long = parts > 1
        if not np.any(long):
            break
        cut, parts = could[long], parts[long]
        frac = [t[i] + h[i] * np.arange(1, k) / k for i, k in zip(cut, parts, strict=True)]
        extra = np.concatenate(frac)
        used += extra.size
        if used > MAX_PANELS:
            raise SimulationError(f"the MTVV search needs more than {MAX_PANELS:,} points")
        t = np.concatenate([t, extra])
        r2 = np.concatenate([r2, running(extra)])
        order = np.argsort(t)
        t, r2 = t[order], r2[order]
    best = int(np.argmax(r2))
    frac = np.linspace(0.0, 1.0, _SUBDIVIDE + 1)
    sub = t[could, None] + h[could, None] * frac[None, :]
    g = rate(sub)
    i, k = np.nonzero((g[:, :-1] > 0) & (g[:, 1:] <= 0))  # a maximum inside
    a, b = sub[i, k], sub[i, k + 1]
    if a.size:
        for _ in range(_BISECTIONS):
            m = 0.5 * (a + b)
            up = rate(m) > 0
            a, b = np.where(up, m, a), np.where(up, b, m)
            if np.all(b - a <= 4 * np.finfo(float).eps * np.maximum(np.abs(b), 1.0)):
                break
        roots = 0.5 * (a + b)
        rr = running(roots)
        j = int(np.argmax(rr))
        if rr[j] > r2[best]:
            return math.sqrt(rr[j]), float(roots[j])
    return math.sqrt(r2[best]), float(t[best])


def _check_options(rtol: float, duration: float | None) -> tuple[float, float | None]:
    rtol = v.positive_scalar("rtol", rtol)
    if not rtol < 1e-2:
        raise ParameterError(f"`rtol`: must be below 0.01 (a relative tolerance), got {rtol:g}")
    if rtol < 1e-14:
        raise ParameterError(f"`rtol`: must be at least 1e-14 (rounding), got {rtol:g}")
    if duration is not None:
        duration = v.positive_scalar("duration", duration)
        if not math.isfinite(duration):
            raise ParameterError(f"`duration`: must be finite [s], got {duration!r}")
    return rtol, duration


def _comfort(system: _System, road: object, speed: float, duration: float | None,
             rtol: float) -> BumpComfort:
    rec = _Record(system, road, speed)
    name = system.model.outputs[0]
    ext = rec.response.extremes(name)
    peak, peak_time = float(ext.peak), float(ext.peak_time)
    if abs(rec.q_inf) > 1e-9 * max(peak, 1e-300):
        raise ParameterError(
            f"`output`: {system.output} settles at {rec.q_inf:.6g} after the road (which "
            "ends at another height): its energy and VDV over all time are infinite")
    quad = _Quadrature(rec, rtol)
    energy, fourth = quad.energy, quad.fourth
    nan = math.nan
    if energy <= 0.0:
        return BumpComfort(0.0, 0.0, 0.0, duration or 0.0, 0.0, 0.0, 0.0, 0.0, nan, nan,
                           nan, comfort_label(0.0), speed, system.output, system.weighting)
    tt = _event_duration(quad, rtol) if duration is None else duration
    within = float(quad.cumulative(np.array([tt]))[0])
    a_w = math.sqrt(within / tt)
    mtvv, mtvv_time = _mtvv(quad, peak, TAU)
    dose = fourth**0.25
    scale = 1.0 / a_w if a_w > 0 else nan  # a_w = 0: a duration before the response
    return BumpComfort(
        vdv=dose, energy=energy, a_w=a_w, duration=float(tt), mtvv=mtvv,
        mtvv_time=mtvv_time, peak=peak, peak_time=peak_time, crest_factor=peak * scale,
        mtvv_ratio=mtvv * scale, vdv_ratio=dose / tt**0.25 * scale,
        comfort=comfort_label(a_w), speed=float(speed), output=system.output,
        weighting=system.weighting)


def bump_comfort(model: object, road: object, speed: float, *,
                 output: str = "body_acceleration", weighting: str | None = "Wk",
                 duration: float | None = None, rtol: float = 1e-10) -> BumpComfort:
    """Exact ISO 2631-1 metrics of a model's weighted output over a bump.

    The response of :func:`weighted_model` crossing ``road`` is exact
    (:class:`~suspension_ctrl.engine.response.SegmentedResponse`, every wheel with its
    delay). Its integrals are computed as follows.

    * On each segment between the response's breakpoints (where some wheel's input
      changes form) Gauss-Legendre quadrature of order 20 on panels no longer than half
      a period of the fastest mode or input; panels are halved until the sum over
      panels of ``|I(panel) - I(its two halves)|`` is at most ``rtol / 10`` of the total,
      for ``a_w^2`` and ``a_w^4`` alike (the halves' values are kept).
    * After the last breakpoint the response is a free decay, ``x = x_inf + exp(A s)
      w``. Panels are added in chunks (the first ``min(1 s, 1 / sigma)``, ``sigma`` the
      slowest decay rate of ``A``, each next 1.5 times longer) until, at the chunk's end
      ``S``, the exact remainder ``int_S^inf a_w^2 = w^T G0 w`` (``G0`` the output's
      observability Gramian) is at most ``rtol / 10`` of the energy and the bound
      ``int_S^inf a_w^4 <= sup_{t>=S} a_w^2 int_S^inf a_w^2 <= 2 (w^T G0 w)^(3/2)
      (w^T G1 w)^(1/2)`` (``G1`` the Gramian of the output's rate, from ``a_w(t)^2 =
      -2 int_t^inf a_w a_w'``) is at most ``rtol / 10`` of ``int_0^S a_w^4``. The energy
      includes the exact remainder; the VDV leaves out at most the bound.
    * MTVV: the running r.m.s. ``r(t) = sqrt(int_{t-tau}^t a_w^2 ds / tau)`` (``a_w``
      zero before ``t = 0``; the running integral by the same panels, and exactly from
      the Gramian after them) up to ``tau`` after the quadrature's end. Its square is
      sampled ``tau / 8`` apart (every breakpoint and breakpoint ``+ tau`` included);
      an interval whose samples plus ``h peak^2 / tau`` stay below the best sample
      cannot hold the maximum (``|d r^2/dt| <= peak^2 / tau``), the others are cut
      into up to 8, level after level, until 8 samples per period of the fastest mode
      or input. The maximum is then a sample or a root of ``d r^2/dt = (a_w(t)^2 -
      a_w(t - tau)^2) / tau``: each interval that could hold it is cut into 16 and
      every sign change from ``+`` to ``-`` refined by bisection.
    * ``peak``: the engine's exact extremes of the weighted output.

    Parameters
    ----------
    model : Model, vehicle or python-control system
        Linear and stable (SI); anything :func:`~suspension_ctrl.models.contract.as_model`
        takes.
    road : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m]; it must end where it began (else a displacement output settles
        away from zero and its energy is infinite; a weighted output always returns to
        zero).
    speed : float
        Forward speed [m/s], > 0.
    output : str
        The model's output (``body_acceleration`` [m/s^2] for the quarter and half car,
        ``acceleration`` for the SDOF).
    weighting : str or None
        ``Wk`` (default), ``Wd``, ``Wf``, ``Wc``, ``We``, ``Wj``, ``Wb``; ``None`` or
        ``"none"`` for the unweighted output.
    duration : float, optional
        ``T`` [s] of ``a_w``; default: the event's duration, the time after which less
        than ``rtol`` of the energy remains.
    rtol : float
        Relative tolerance of the integrals, ``1e-14 <= rtol < 0.01``.

    Returns
    -------
    BumpComfort
        Values in SI units.

    Raises
    ------
    ParameterError
        For an unknown output or weighting, a speed, duration or rtol out of range, a
        model that is not stable, or an output that does not return to zero.
    SimulationError
        If the response decays too slowly for its fastest mode (too many panels).
    """
    speed = v.positive_scalar("speed", speed)
    rtol, duration = _check_options(rtol, duration)
    system = _system(model, output, weighting)
    return _comfort(system, road, speed, duration, rtol)


def bump_comfort_sweep(model: object, road: object, speeds: Sequence[float], *,
                       output: str = "body_acceleration", weighting: str | None = "Wk",
                       duration: float | None = None,
                       rtol: float = 1e-10) -> list[BumpComfort]:
    """:func:`bump_comfort` at each speed (the weighted model built once).

    Parameters
    ----------
    model : Model, vehicle or python-control system
        Linear and stable (SI).
    road : VersedSineBump, TrapezoidBump or SampledProfile
        The road [m].
    speeds : array_like
        Forward speeds [m/s], each > 0 (scalar or 1-D).
    output : str
        The model's output.
    weighting : str or None
        The weighting, ``None`` for none.
    duration : float, optional
        ``T`` [s] of ``a_w`` (default: each passage's event duration).
    rtol : float
        Relative tolerance of the integrals.

    Returns
    -------
    list of BumpComfort
        One per speed, in order (:func:`comfort_dataframe` makes a table).
    """
    grid = v.grid("speeds", speeds, v.positive)
    rtol, duration = _check_options(rtol, duration)
    system = _system(model, output, weighting)
    return [_comfort(system, road, float(s), duration, rtol) for s in grid]


def comfort_dataframe(results: Sequence[BumpComfort]) -> pd.DataFrame:
    """Results of :func:`bump_comfort_sweep` as a ``pandas.DataFrame``, one row each.

    Parameters
    ----------
    results : sequence of BumpComfort
        The results.

    Returns
    -------
    pandas.DataFrame
        A column per attribute of :class:`BumpComfort` (SI units), indexed by ``speed``
        [m/s].
    """
    import pandas as pd

    for r in results:
        if not isinstance(r, BumpComfort):
            raise ParameterError(f"`results`: each must be a BumpComfort, got {r!r}")
    rows = [r.to_dict() for r in results]
    frame = pd.DataFrame(rows, columns=list(BumpComfort.__dataclass_fields__))
    return frame.set_index("speed")


__all__ = [
    "BumpComfort",
    "bump_comfort",
    "bump_comfort_sweep",
    "comfort_dataframe",
    "weighted_model",
]
