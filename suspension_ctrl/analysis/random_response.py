"""Exact r.m.s. responses of a linear model on an ISO 8608 road of waviness 2.

On a road with ``w = 2`` the road's vertical velocity at speed ``V`` is white with the
intensity ``q = 2 pi^2 Gd(n0) n0^2 V`` [m^2/s]
(:func:`~suspension_ctrl.roads.random.velocity_intensity`). With the model
``x' = A x + B_d y + B_v y'``, ``q = C x + D_d y + D_v y'`` (road displacement ``y`` and,
for a damped tyre, its rate), the states about their static response to the road,
``x~ = x - G0 y`` with ``G0 = -A^-1 B_d``, obey ``x~' = A x~ + (B_v - G0) y'``, so their
covariance solves the Lyapunov equation

    A P + P A^T + q b b^T = 0,        b = B_v - G0,

and each output ``C x~ + (C G0 + D_d) y + D_v y'`` has the variance ``C P C^T`` when its
static gain ``C G0 + D_d`` from the road's height and its feedthrough ``D_v`` of the road's
rate vanish (gains from several wheels that sum to zero leave a difference of delayed
heights, whose terms are exact too: :func:`height_terms`); otherwise its variance is
infinite (the road's height itself has none
bounded, a white rate has none at all) and it is refused with the reason. A later wheel
on the same track sees the same road delayed by ``wheel_positions[i] / V``; the delay
enters the covariance exactly through Sylvester equations (:func:`road_covariance`),
not through a Padé approximant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.models.contract import as_model
from suspension_ctrl.roads.random import velocity_intensity


@dataclass(frozen=True)
class RoadRMS:
    """R.m.s. of a model's outputs on a random road at one speed (SI units).

    Attributes
    ----------
    speed : float
        [m/s].
    roughness : float
        ``Gd(n0)`` [m^3].
    rms : dict of str to float
        Standard deviation of each output of finite variance, in its own unit (a tyre's
        force: its dynamic part [N]).
    infinite : dict of str to str
        The outputs of infinite variance on such a road, each with the reason.
    """

    speed: float
    roughness: float
    rms: dict[str, float] = field(default_factory=dict)
    infinite: dict[str, str] = field(default_factory=dict)


def white_road_rms(model: object, speed: float, roughness: float) -> RoadRMS:
    """Exact r.m.s. of every output of a linear model on a ``w = 2`` road.

    Every wheel runs on the first one's track, ``wheel_positions[i] / speed`` later; the
    delay enters exactly (see :func:`road_covariance`).

    Parameters
    ----------
    model : Model or a vehicle with ``.model()``
        Linear and stable (an SDOF, a quarter car, a half car, a python-control model);
        its dampers at their linear coefficients.
    speed : float
        [m/s], > 0.
    roughness : float
        ``Gd(n0)`` [m^3], > 0 (:func:`~suspension_ctrl.roads.random.class_roughness`).

    Returns
    -------
    RoadRMS

    Raises
    ------
    ParameterError
        For a non-positive speed or roughness, or an unstable model.
    """
    mdl = as_model(model)
    q = velocity_intensity(roughness, speed)
    speed = v.positive_scalar("speed", speed)
    mdl.check_stable()
    a, c, drives, gains, feed = road_drive(mdl)
    delays = mdl.delays(speed)
    p = road_covariance(a, drives, delays, q)
    rms, infinite = {}, {}
    for j, name in enumerate(mdl.outputs):
        why = infinite_variance(c[j], gains[:, j], feed[:, j])
        if why:
            infinite[name] = why
            continue
        var = c[j] @ p @ c[j] + height_terms(a, c[j], drives, gains[:, j], delays, q)
        rms[name] = float(np.sqrt(max(var, 0.0)))
    return RoadRMS(speed, float(roughness), rms, infinite)


def road_drive(mdl) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], np.ndarray,
                             np.ndarray]:
    """``(A, C, drives, gains, feed)`` of a model about its static response to the road.

    ``drives[i]`` is ``b_i = B_v,i + A^-1 B_d,i``, how the road's rate under wheel ``i``
    drives ``x~ = x - sum G0_i y_i``; ``gains[i]`` the outputs' static gains ``C G0_i +
    D_d,i`` from that wheel's road height and ``feed[i]`` their feedthrough ``D_v,i`` of
    its rate (both ``(wheels, outputs)``); a gain below ``1e-10`` of its terms' sizes is
    rounding and set to zero.
    """
    a, b, c, d = mdl.road_matrices()
    n, nw = a.shape[0], mdl.n_wheels
    drives, gains, feed = [], np.zeros((nw, c.shape[0])), np.zeros((nw, c.shape[0]))
    for i in range(nw):
        disp = [k for k, ri in enumerate(mdl.inputs)
                if ri.wheel == i and ri.signal == "displacement"]
        rate = [k for k, ri in enumerate(mdl.inputs)
                if ri.wheel == i and ri.signal == "velocity"]
        bd = b[:, disp].sum(axis=1) if disp else np.zeros(n)
        g0 = -np.linalg.solve(a, bd)
        bv = b[:, rate].sum(axis=1) if rate else np.zeros(n)
        drives.append(bv - g0)
        dd = d[:, disp].sum(axis=1) if disp else np.zeros(c.shape[0])
        gain = c @ g0 + dd
        # a gain that is rounding of cancelling terms (an acceleration's) is zero
        gain[np.abs(gain) <= 1e-10 * (np.abs(c) @ np.abs(g0) + np.abs(dd))] = 0.0
        gains[i] = gain
        feed[i] = d[:, rate].sum(axis=1) if rate else 0.0
    return a, c, drives, gains, feed


def infinite_variance(c_row: np.ndarray, gains: np.ndarray, feed: np.ndarray) -> str:
    """Why an output (its state row, its static gains and feedthroughs per wheel) has no
    finite variance on a white-rate road; ``""`` when it has one.

    Static gains from several wheels on one track that sum to zero (a pitch angle's
    ``(y_f - y_r) / L``) leave a difference of the road's heights, which is finite (see
    :func:`height_terms`); a net static gain is not.
    """
    scale = float(np.abs(c_row).sum())
    net = float(np.sum(gains))
    size = float(np.abs(gains).sum())
    if abs(net) > 1e-9 * max(scale + size, 1e-300):
        where = "under wheel 0" if gains.size == 1 else "of the wheels together"
        return (f"a static gain of {net:.6g} from the road's height {where}: the road's "
                "height has no bounded variance")
    for i, f in enumerate(feed):
        if abs(f) > 1e-12 * (scale + abs(f)):
            return (f"a direct feedthrough of the road's rate under wheel {i}, which is "
                    "white: infinite variance")
    return ""


def height_terms(a: np.ndarray, c_row: np.ndarray, drives: list[np.ndarray],
                 gains: np.ndarray, delays: np.ndarray, q: float) -> float:
    """The variance an output owes to the road's heights themselves, for static gains
    ``g_i`` per wheel that sum to zero (0 when every gain is 0).

    The output is ``C x~ + S`` with ``S = sum_i g_i y(t - tau_i) = -sum_i g_i
    int_{t - tau_i}^t y'``, a window of the white road rate ``w = y'``. With ``x~ =
    sum_j int_0^inf exp(A u) b_j w(t - tau_j - u) du``, exactly::

        E[x~ S] = -q sum_ij g_i A^-1 (exp(A d_ij) - I) b_j,   d_ij = max(tau_i - tau_j, 0)
        E[S^2]  =  q sum_ik g_i g_k min(tau_i, tau_k)

    and the returned value is ``2 C E[x~ S] + E[S^2]``.
    """
    gains = np.asarray(gains, float)
    if not np.any(gains):
        return 0.0
    from scipy.linalg import expm

    delays = np.asarray(delays, float)
    eye = np.eye(a.shape[0])
    cross = np.zeros(a.shape[0])
    for i, gi in enumerate(gains):
        if gi == 0.0:
            continue
        for j, bj in enumerate(drives):
            d = float(delays[i] - delays[j])
            if d > 0.0:
                cross -= gi * np.linalg.solve(a, (expm(a * d) - eye) @ bj)
    window = float(gains @ np.minimum.outer(delays, delays) @ gains)
    return float(q * (2.0 * c_row @ cross + window))


def road_covariance(a: np.ndarray, drives: list[np.ndarray], delays: np.ndarray,
                    q: float) -> np.ndarray:
    """Stationary covariance of ``x' = A x + sum_i b_i w(t - tau_i)``, ``w`` white of
    intensity ``q``.

    ``P = q sum_ij K_ij`` with ``X_ij`` solving ``A X + X A^T + b_i b_j^T = 0`` and
    ``K_ij = X_ij exp(A^T d)`` for ``d = tau_i - tau_j >= 0``, ``exp(A |d|) X_ij``
    otherwise: the delays enter exactly, through these Sylvester equations.
    """
    from scipy.linalg import expm, solve_continuous_lyapunov

    p = np.zeros_like(a)
    for i, bi in enumerate(drives):
        for j, bj in enumerate(drives):
            x = solve_continuous_lyapunov(a, -np.outer(bi, bj))
            dt = float(delays[i] - delays[j])
            if dt > 0:
                x = x @ expm(a.T * dt)
            elif dt < 0:
                x = expm(-a * dt) @ x
            p += x
    p = q * p
    return 0.5 * (p + p.T)


def road_rms(model: object, speed: float, roughness: float, waviness: float = 2.0, *,
             rtol: float = 1e-10) -> RoadRMS:
    """R.m.s. of every output of a linear model on an ISO 8608 road of any waviness.

    ``w = 2`` is :func:`white_road_rms` (exact). Otherwise each output's variance is the
    integral of ``|H(2 pi f)|^2 Gd(f / V) / V`` over temporal frequency ``f`` [Hz],
    ``H`` its response to the road's height with every wheel's delay, by adaptive
    quadrature (``scipy.integrate.quad_vec``, relative tolerance ``rtol``) in
    ``log f``. An output whose integrand does not decay fast enough at either end (the
    road's ``n^-w`` outgrowing the response at low frequency, or a feedthrough at high
    frequency) has infinite variance and is listed with the reason. Near ``w = 2`` the
    quadrature takes a fraction of a second; far from it (``w`` above about 4, where the
    integrand spans many decades) it can take tens of seconds.

    Parameters
    ----------
    model : Model or a vehicle with ``.model()``
        Linear and stable.
    speed : float
        [m/s], > 0.
    roughness : float
        ``Gd(n0)`` [m^3], > 0.
    waviness : float
        ``w`` [-], > 0.
    rtol : float
        Relative tolerance of the quadrature.

    Returns
    -------
    RoadRMS
    """
    from scipy.integrate import quad_vec

    from suspension_ctrl.roads.random import N0

    w = v.positive_scalar("waviness", waviness)
    if w == 2.0:
        return white_road_rms(model, speed, roughness)
    mdl = as_model(model)
    gd = v.positive_scalar("roughness", roughness)
    speed = v.positive_scalar("speed", speed)
    mdl.check_stable()
    a, b, c, d = mdl.road_matrices()
    delays = mdl.delays(speed)
    n = a.shape[0]
    eye = np.eye(n)

    def response(f: float) -> np.ndarray:
        s = 1j * TWO_PI * f
        u = np.array([np.exp(-s * delays[ri.wheel]) * (1.0 if ri.signal == "displacement"
                                                       else s) for ri in mdl.inputs])
        return c @ np.linalg.solve(s * eye - a, b @ u) + d @ u

    def slope(f1: float, f2: float) -> np.ndarray:
        h1, h2 = np.abs(response(f1)), np.abs(response(f2))
        with np.errstate(divide="ignore", invalid="ignore"):
            return np.log(h2 / h1) / np.log(f2 / f1)

    low = slope(1e-7, 1e-6)  # |H| ~ f^k near 0, |H|^2 S ~ f^(2k - w)
    high = slope(1e7, 1e8)
    rms, infinite = {}, {}
    finite = []
    for j, name in enumerate(mdl.outputs):
        if not (2 * low[j] - w > -1 + 1e-3):
            k = round(float(low[j]), 3)
            infinite[name] = (f"its response to the road's height falls as f^{k:g} at low "
                              f"frequency, too slowly for a road PSD falling as n^-{w:g}")
        elif not (2 * high[j] - w < -1 - 1e-3):
            k = round(float(high[j]), 3)
            infinite[name] = (f"its response to the road's height goes as f^{k:g} at high "
                              f"frequency, too fast for a road PSD falling as n^-{w:g}")
        else:
            finite.append(j)
    if finite:
        rows = np.array(finite)

        def integrand(logf: float) -> np.ndarray:
            f = math.exp(logf)
            psd = gd * (f / (N0 * speed)) ** (-w) / speed
            return np.abs(response(f)[rows]) ** 2 * psd * f

        lo_f, hi_f = 1e-8, 1e8
        var, _ = quad_vec(integrand, math.log(lo_f), math.log(hi_f), epsrel=rtol,
                          epsabs=0.0, limit=20000)
        # the ends beyond, where the integrand is a power of f: f^p0 below, f^p1 above
        p0, p1 = 2 * low[rows] - w, 2 * high[rows] - w
        var = var + integrand(math.log(lo_f)) / (p0 + 1) + integrand(math.log(hi_f)) / (
            -p1 - 1)
        for k, j in enumerate(finite):
            rms[mdl.outputs[j]] = float(math.sqrt(max(var[k], 0.0)))
    return RoadRMS(speed, gd, rms, infinite)
