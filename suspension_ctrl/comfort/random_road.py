"""Weighted r.m.s. of a model's output on an ISO 8608 road: the weighting appended.

A linear model's output weighted by an ISO 2631-1 weighting is itself a linear model:
the weighting's state space (:func:`weighting_ss`, its stages in series) fed by the
output (:func:`~suspension_ctrl.comfort.bump.weighted_model`). On a road of waviness 2
its variance then solves the same Lyapunov and Sylvester equations as the model's own
outputs (:func:`suspension_ctrl.analysis.random_response.road_covariance`): exact, not
sampled.
"""

from __future__ import annotations

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.analysis.random_response import infinite_variance, road_drive
from suspension_ctrl.comfort.weighting import get_weighting
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.contract import as_model
from suspension_ctrl.roads.random import velocity_intensity


def weighting_ss(name: str) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """``(A, B, C, D)`` of the analogue weighting ``name`` (time in s), its stages in
    series (each stage's own companion form, better conditioned than one high-order
    polynomial).

    Parameters
    ----------
    name : str
        One of ``Wk, Wd, Wf, Wc, We, Wj, Wb``.
    """
    from scipy.signal import tf2ss

    a = np.zeros((0, 0))
    b = np.zeros((0, 1))
    c = np.zeros((1, 0))
    d = 1.0
    for num, den in get_weighting(name).stages():
        # the stages are polynomials in s = j 2 pi f already (rad/s): no rescaling
        ai, bi, ci, di = tf2ss(np.atleast_1d(num), np.atleast_1d(den))
        di = float(np.asarray(di).ravel()[0]) if np.size(di) else 0.0
        n0, ni = a.shape[0], ai.shape[0]
        an = np.zeros((n0 + ni, n0 + ni))
        an[:n0, :n0] = a
        an[n0:, :n0] = bi @ c
        an[n0:, n0:] = ai
        b = np.vstack([b, bi * d])
        c = np.hstack([di * c, ci])
        a, d = an, di * d
    return a, b, c, d


def weighted_road_rms(model: object, speed: float, roughness: float,
                      output: str = "body_acceleration", weighting: str = "Wk", *,
                      waviness: float = 2.0) -> float:
    """R.m.s. of ``output`` weighted by ``weighting`` on an ISO 8608 road [unit of the
    output, m/s^2 for an acceleration].

    The weighted output is an output of the model with the weighting appended
    (:func:`~suspension_ctrl.comfort.bump.weighted_model`): for ``w = 2`` its variance
    solves the Lyapunov and Sylvester equations exactly
    (:func:`~suspension_ctrl.analysis.random_response.white_road_rms`), for any other
    waviness it is integrated over frequency
    (:func:`~suspension_ctrl.analysis.random_response.road_rms`).

    Parameters
    ----------
    model : Model or a vehicle with ``.model()``
        Linear and stable; every wheel on the first one's track.
    speed : float
        [m/s], > 0.
    roughness : float
        ``Gd(n0)`` [m^3], > 0.
    output : str
        The model's output to weight.
    weighting : str
        ``Wk`` (vertical, seated), ``Wd``, ...
    waviness : float
        ``w`` [-], > 0 (2 for the ISO classes).

    Raises
    ------
    ParameterError
        For bad input, an unknown output, or an output of infinite variance on such a
        road (the reason is given).
    """
    from suspension_ctrl.analysis.random_response import road_rms
    from suspension_ctrl.comfort.bump import weighted_model

    mdl = as_model(model)
    speed = v.positive_scalar("speed", speed)
    velocity_intensity(roughness, speed)  # checks the roughness
    w = v.positive_scalar("waviness", waviness)
    if output not in mdl.outputs:
        raise ParameterError(f"`output`: {mdl.name!r} has no output {output!r}; its outputs "
                             f"are {', '.join(mdl.outputs)}")
    mdl.check_stable()
    if w == 2.0:
        a, c, drives, gains, feed = road_drive(mdl)
        j = mdl.output_index(output)
        why = infinite_variance(c[j], gains[:, j], feed[:, j])
        if why:
            raise ParameterError(f"`output`: {output} has no finite variance on this road: "
                                 f"{why}")
    res = road_rms(weighted_model(mdl, output, weighting), speed, roughness, w)
    name = f"weighted_{output}"
    if name in res.infinite:
        raise ParameterError(f"`output`: {output} weighted by {weighting} has no finite "
                             f"variance on this road: {res.infinite[name]}")
    return res.rms[name]


__all__ = ["weighted_road_rms", "weighting_ss"]
