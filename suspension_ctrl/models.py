"""python-control state-space models with named signals.

The SDOF is driven by the base displacement and velocity (a damper transmits the
base's velocity, so both are inputs and no derivative of the input is hidden in the
model)::

    states  x [m], x_dot [m/s]
    inputs  y [m], y_dot [m/s]
    outputs x [m], x_dot [m/s], x_ddot [m/s^2], z = x - y [m], z_dot [m/s],
            spring_force = k (y - x) [N], damper_force = c (y' - x') [N]
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl.params import SDOF

if TYPE_CHECKING:
    import control

# python-control imports matplotlib when it is imported, so it is imported inside the
# builders: ``import suspension_ctrl`` stays free of matplotlib.

SDOF_STATES = ("x", "x_dot")
SDOF_INPUTS = ("y", "y_dot")
SDOF_OUTPUTS = ("x", "x_dot", "x_ddot", "z", "z_dot", "spring_force", "damper_force")


def sdof_matrices(system: SDOF) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """State-space ``(A, B, C, D)`` of the base-excited SDOF, signals as in the module.

    Parameters
    ----------
    system : SDOF
        Physical or modal parameters (SI).

    Returns
    -------
    tuple of ndarray
        Shapes ``(2, 2)``, ``(2, 2)``, ``(7, 2)``, ``(7, 2)``; inputs ``y`` [m] and
        ``y_dot`` [m/s], outputs ``SDOF_OUTPUTS``.
    """
    m, k, c = system.mass, system.stiffness, system.damping
    a = np.array([[0.0, 1.0], [-k / m, -c / m]])
    b = np.array([[0.0, 0.0], [k / m, c / m]])
    cm = np.array(
        [
            [1.0, 0.0],
            [0.0, 1.0],
            [-k / m, -c / m],
            [1.0, 0.0],
            [0.0, 1.0],
            [-k, 0.0],
            [0.0, -c],
        ]
    )
    d = np.array(
        [
            [0.0, 0.0],
            [0.0, 0.0],
            [k / m, c / m],
            [-1.0, 0.0],
            [0.0, -1.0],
            [k, 0.0],
            [0.0, c],
        ]
    )
    return a, b, cm, d


def sdof_statespace(system: SDOF) -> control.StateSpace:
    """State-space model of the base-excited SDOF.

    Parameters
    ----------
    system : SDOF
        Physical or modal parameters; use ``SDOF(wn=1.0, zeta=...)`` for the
        normalised model (time in units of ``1/wn``, forces per unit ``m wn**2``).

    Returns
    -------
    control.StateSpace
        Named states, inputs and outputs as in the module docstring.
    """
    import control

    a, b, cm, d = sdof_matrices(system)
    return control.ss(
        a,
        b,
        cm,
        d,
        states=list(SDOF_STATES),
        inputs=list(SDOF_INPUTS),
        outputs=list(SDOF_OUTPUTS),
        name="sdof",
    )


def sdof_transfer_function(system: SDOF) -> control.TransferFunction:
    """Transmissibility ``X(s)/Y(s) = (c s + k) / (m s**2 + c s + k)``.

    Parameters
    ----------
    system : SDOF
        Physical or modal parameters.

    Returns
    -------
    control.TransferFunction
        From the base displacement ``y`` [m] to the mass displacement ``x`` [m].
    """
    import control

    m, k, c = system.mass, system.stiffness, system.damping
    return control.tf([c, k], [m, c, k], inputs="y", outputs="x", name="sdof_transmissibility")
