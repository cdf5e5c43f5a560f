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
rate vanish; otherwise its variance is infinite (the road's height itself has none
bounded, a white rate has none at all) and it is refused with the reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError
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
    """Exact r.m.s. of every output of a one-wheel linear model on a ``w = 2`` road.

    Parameters
    ----------
    model : Model or a vehicle with ``.model()``
        Linear, stable, with one wheel (an SDOF, a quarter car, a one-wheel
        python-control model); its dampers at their linear coefficients.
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
        For a non-positive speed or roughness, an unstable model, or a model with more
        than one wheel.
    """
    from scipy.linalg import solve_continuous_lyapunov

    mdl = as_model(model)
    q = velocity_intensity(roughness, speed)
    speed = v.positive_scalar("speed", speed)
    if mdl.n_wheels != 1:
        raise ParameterError(
            f"`model`: {mdl.name!r} has {mdl.n_wheels} wheels; the exact random-road r.m.s. "
            "here takes one wheel (each later wheel sees the first one's road delayed)")
    mdl.check_stable()
    a, b, c, d = mdl.road_matrices()
    disp = [i for i, ri in enumerate(mdl.inputs) if ri.signal == "displacement"]
    rate = [i for i, ri in enumerate(mdl.inputs) if ri.signal == "velocity"]
    n = a.shape[0]
    bd = b[:, disp].sum(axis=1) if disp else np.zeros(n)
    dd = d[:, disp].sum(axis=1) if disp else np.zeros(c.shape[0])
    bv = b[:, rate].sum(axis=1) if rate else np.zeros(n)
    dv = d[:, rate].sum(axis=1) if rate else np.zeros(c.shape[0])
    g0 = -np.linalg.solve(a, bd)
    drive = bv - g0
    p = solve_continuous_lyapunov(a, -q * np.outer(drive, drive))
    p = 0.5 * (p + p.T)
    gain = c @ g0 + dd
    rms, infinite = {}, {}
    for j, name in enumerate(mdl.outputs):
        scale = np.abs(c[j]) @ np.abs(g0) + abs(dd[j])
        if abs(gain[j]) > 1e-9 * max(scale, 1e-300):
            infinite[name] = (f"a static gain of {gain[j]:.6g} from the road's height: the "
                              "road's height has no bounded variance")
            continue
        if abs(dv[j]) > 1e-12 * (np.abs(c[j]).sum() + abs(dv[j])):
            infinite[name] = ("a direct feedthrough of the road's rate, which is white: "
                              "infinite variance")
            continue
        rms[name] = float(np.sqrt(max(c[j] @ p @ c[j], 0.0)))
    return RoadRMS(speed, float(roughness), rms, infinite)
