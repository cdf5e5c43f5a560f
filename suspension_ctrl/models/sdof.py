"""Parameters of the single-degree-of-freedom (SDOF) suspension model.

Physical, modal and normalised descriptions of the same system, as frozen dataclasses:

* physical: mass ``m`` [kg], stiffness ``k`` [N/m], damping coefficient ``c`` [N s/m];
* modal: natural frequency ``wn`` [rad/s] (or ``fn`` [Hz]) and damping ratio
  ``zeta = c / (2 sqrt(k m))`` [-];
* normalised: with a bump of duration ``tp`` [s], the frequency ratio
  ``r = w / wn = tn / tp`` with ``w = 2 pi / tp`` and ``tn = 2 pi / wn``.

State-space models with named signals (python-control): the SDOF is driven by the
base displacement and velocity (a damper transmits the base's velocity, so both are
inputs and no derivative of the input is hidden in the model)::

    states  x [m], x_dot [m/s]
    inputs  y [m], y_dot [m/s]
    outputs x [m], x_dot [m/s], x_ddot [m/s^2], z = x - y [m], z_dot [m/s],
            spring_force = k (y - x) [N], damper_force = c (y' - x') [N]
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.contract import DamperPort, Model, RoadInput

if TYPE_CHECKING:
    import control


SDOF_STATES = ("x", "x_dot")
SDOF_INPUTS = ("y", "y_dot")
SDOF_OUTPUTS = ("x", "x_dot", "x_ddot", "z", "z_dot", "spring_force", "damper_force")
#: Outputs of :meth:`SDOF.model`.
MODEL_OUTPUTS = ("acceleration", "displacement", "relative_displacement", "relative_velocity")


@dataclass(frozen=True)
class SDOF:
    """Base-excited mass-spring-damper: ``m x'' = c (y' - x') + k (y - x)``.

    Build it with :meth:`from_physical` or :meth:`from_modal`.

    Parameters
    ----------
    wn : float
        Undamped natural frequency [rad/s], > 0.
    zeta : float
        Damping ratio [-], >= 0.
    mass : float
        Sprung mass [kg], > 0. Only forces depend on it; default 1 kg.
    """

    wn: float
    zeta: float
    mass: float = 1.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "wn", v.positive_scalar("wn", self.wn))
        object.__setattr__(self, "zeta", v.nonnegative_scalar("zeta", self.zeta))
        object.__setattr__(self, "mass", v.positive_scalar("mass", self.mass))

    @classmethod
    def from_physical(cls, mass: float, stiffness: float, damping: float) -> SDOF:
        """Build from mass ``m`` [kg], stiffness ``k`` [N/m] and damping ``c`` [N s/m].

        Raises
        ------
        ParameterError
            If ``m <= 0``, ``k <= 0``, ``c < 0`` or any is not finite.
        """
        m = v.positive_scalar("mass", mass)
        k = v.positive_scalar("stiffness", stiffness)
        c = v.nonnegative_scalar("damping", damping)
        return cls(wn=math.sqrt(k / m), zeta=c / (2.0 * math.sqrt(k * m)), mass=m)

    @classmethod
    def from_modal(
        cls,
        *,
        zeta: float,
        fn: float | None = None,
        wn: float | None = None,
        mass: float = 1.0,
    ) -> SDOF:
        """Build from the natural frequency (``fn`` [Hz] or ``wn`` [rad/s]) and ``zeta`` [-].

        Exactly one of ``fn`` and ``wn`` must be given.
        """
        if (fn is None) == (wn is None):
            raise ParameterError(f"give exactly one of `fn` and `wn`, got fn={fn}, wn={wn}")
        if fn is not None:
            wn = 2.0 * math.pi * v.positive_scalar("fn", fn)
        return cls(wn=v.positive_scalar("wn", wn), zeta=zeta, mass=mass)

    @property
    def fn(self) -> float:
        """Natural frequency [Hz]."""
        return self.wn / (2.0 * math.pi)

    @property
    def tn(self) -> float:
        """Natural period [s]."""
        return 2.0 * math.pi / self.wn

    @property
    def stiffness(self) -> float:
        """Spring stiffness ``k = m wn**2`` [N/m]."""
        return self.mass * self.wn**2

    @property
    def damping(self) -> float:
        """Damping coefficient ``c = 2 zeta m wn`` [N s/m]."""
        return 2.0 * self.zeta * self.mass * self.wn

    def model(self) -> Model:
        """The model contract (SI): one wheel, inputs ``y`` [m] and ``y'`` [m/s].

        States ``x``, ``x_dot``; outputs ``acceleration`` (``x''`` [m/s^2]),
        ``displacement`` (``x`` [m]), ``relative_displacement`` (``z = x - y`` [m]) and
        ``relative_velocity`` (``z'`` [m/s]); one damper port, ``suspension``, across
        ``z`` (its tension force ``f = c z'`` pulls the mass towards the base). Its
        ``energy`` is ``diag(k, m)``: ``(k x^2 + m x'^2) / 2`` once the base is at rest.
        """
        m, k, c = self.mass, self.stiffness, self.damping
        a = np.array([[0.0, 1.0], [-k / m, -c / m]])
        b = np.array([[0.0, 0.0, 0.0], [k / m, c / m, -1.0 / m]])
        cm = np.array([[-k / m, -c / m], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
        d = np.array([[k / m, c / m, -1.0 / m], [0.0, 0.0, 0.0], [-1.0, 0.0, 0.0],
                      [0.0, -1.0, 0.0]])
        port = DamperPort("suspension", wheel=0, force=2, c=cm[2:], d=d[2:], coefficient=c,
                          sprung_velocity=(np.array([0.0, 1.0]), np.zeros(3)))
        return Model(a, b, cm, d,
                     inputs=(RoadInput(0, "displacement"), RoadInput(0, "velocity")),
                     outputs=MODEL_OUTPUTS, units=("m/s^2", "m", "m", "m/s"),
                     states=SDOF_STATES, dampers=(port,), name="sdof",
                     reference_frequency=self.wn,
                     parameters={"type": "sdof", "mass": m, "stiffness": k, "damping": c},
                     energy=np.diag([k, m]))

# python-control imports matplotlib when it is imported, so it is imported inside the
# builders: ``import suspension_ctrl`` stays free of matplotlib.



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
