"""Linear plants with one damper slot, in normalised form, for the hybrid layer.

A plant is the linear model without its damper, plus where the damper acts:

    x' = A x + Bu u - e f,      v = g x + h u,      q = C x + D u + cf f

with the bump input ``u = (y, y', y'')`` and the damper force ``f(v)``. Everything is
normalised as in :mod:`suspension_ctrl.engine.modal`: time ``theta = wn t`` with the linear
system's reference frequency ``wn``, bump height ``hb = 1``, and during the bump ``y =
(1 - cos(r theta))/2`` for ``0 <= theta <= 2 pi / r``. Damper coefficients are in units
of the plant's critical coefficient ``c_c`` (so they are damping ratios), velocities
over ``wn hb``, damper forces over ``c_c wn hb``.

After the bump (``u = 0``) the plant stores ``E = x^T P x / 2``, which a dissipative
damper can only decrease; the integrator uses it to bound every later value of every
output and so to stop as soon as no later peak can exceed the ones found.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from suspension_ctrl import validation as v


@dataclass(frozen=True)
class Plant:
    """Normalised linear plant with a damper slot.

    Attributes
    ----------
    name : str
        ``"sdof"`` or ``"quarter-car"``.
    a, bu : ndarray
        ``(n, n)`` and ``(n, 3)``: dynamics without the damper; inputs ``(y, y', y'')``.
    e : ndarray, shape (n,)
        Where the damper force enters (with the sign of ``-f``).
    g, h : ndarray
        ``(n,)`` and ``(3,)``: the relative velocity ``v = g x + h u`` across the damper.
    outputs : tuple of str
        Output names.
    c, d : ndarray
        ``(p, n)`` and ``(p, 3)``: outputs without the damper force.
    cf : ndarray, shape (p,)
        Each output's dependence on the damper force.
    energy : ndarray, shape (n, n)
        ``P`` of the stored energy ``x^T P x / 2`` after the bump (positive definite).
    critical : float
        The critical coefficient ``c_c`` in the plant's own force units (the factor
        applied to every damper coefficient).
    attrs : dict
        Model parameters (for labels).
    """

    name: str
    a: np.ndarray
    bu: np.ndarray
    e: np.ndarray
    g: np.ndarray
    h: np.ndarray
    outputs: tuple[str, ...]
    c: np.ndarray
    d: np.ndarray
    cf: np.ndarray
    energy: np.ndarray
    critical: float
    attrs: dict

    @property
    def n(self) -> int:
        """Number of states."""
        return self.a.shape[0]

    def output_index(self, name: str) -> int:
        """Row of output ``name``."""
        return self.outputs.index(name)


#: SDOF outputs: ``z = x - y``, ``z'``, absolute ``x''``, ``x``, ``x'``, damper force
#: over ``k hb``.
SDOF_OUTPUTS = (
    "relative_displacement", "relative_velocity", "acceleration", "displacement", "velocity",
    "damper_force",
)


def sdof_plant() -> Plant:
    """The normalised SDOF (``m = 1``, ``wn = 1``, ``c_c = 2``), states ``(z, z')``.

    ``z'' = -z - 2 f - y''`` with ``f`` in units of ``c_c wn hb``; the acceleration
    output is ``x'' = -z - 2 f`` (over ``wn^2 hb``), the damper force output ``2 f``
    (over ``k hb``).
    """
    a = np.array([[0.0, 1.0], [-1.0, 0.0]])
    bu = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    e = np.array([0.0, 2.0])
    c = np.array([[1, 0], [0, 1], [-1, 0], [1, 0], [0, 1], [0, 0]], float)
    d = np.zeros((6, 3))
    d[3, 0] = 1.0  # x = z + y
    d[4, 1] = 1.0  # x' = z' + y'
    cf = np.array([0.0, 0.0, -2.0, 0.0, 0.0, 2.0])
    return Plant("sdof", a, bu, e, np.array([0.0, 1.0]), np.zeros(3), SDOF_OUTPUTS, c, d, cf,
                 np.eye(2), 2.0, {})


#: Quarter-car outputs, as :data:`suspension_ctrl.models.quarter_car.QC_OUTPUTS`, plus the
#: damper force over ``ms wn1^2 hb``.
def quarter_car_plant(mass_ratio: float = 0.1, stiffness_ratio: float = 10.0) -> Plant:
    """The normalised quarter car (``ms = 1``, ``wn1 = 1``), damper between the masses.

    Parameters
    ----------
    mass_ratio : float
        ``mu / ms`` [-], > 0.
    stiffness_ratio : float
        ``kt / ks`` [-], > 0.

    Notes
    -----
    The time unit is ``1 / wn1`` with the bounce estimate ``wn1**2 = ks kt / ((ks + kt)
    ms)`` (eq. 3.19) and the critical coefficient ``c_c = 2 sqrt(ks ms)`` of eq. 3.20,
    as in :func:`suspension_ctrl.models.quarter_car.QuarterCar.from_ratios`; outputs are
    :data:`suspension_ctrl.models.quarter_car.QC_OUTPUTS` (tyre force over ``kt hb``) and the
    damper force over ``ms wn1^2 hb``.
    """
    from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QuarterCar

    mr = v.positive_scalar("mass_ratio", mass_ratio)
    kr = v.positive_scalar("stiffness_ratio", stiffness_ratio)
    car = QuarterCar.from_ratios(zeta=0.0, mass_ratio=mr, stiffness_ratio=kr)
    a, b, c, d = car.matrices(normalised=True)
    ks = (1.0 + kr) / kr  # ks / (ms wn1^2)
    kt, mu = kr * ks, mr
    cc = 2.0 * np.sqrt(ks)
    bu = np.zeros((4, 3))
    bu[:, 0] = b[:, 0]
    du = np.zeros((c.shape[0] + 1, 3))
    du[:-1, 0] = d[:, 0]
    e = cc * np.array([0.0, 1.0, 0.0, -1.0 / mu])
    cf = np.zeros(c.shape[0] + 1)
    cf[QC_OUTPUTS.index("xs_ddot")] = -cc
    cf[QC_OUTPUTS.index("xu_ddot")] = cc / mu
    cf[-1] = cc
    cx = np.vstack([c, np.zeros((1, 4))])
    energy = np.array(
        [[ks, 0, -ks, 0], [0, 1, 0, 0], [-ks, 0, ks + kt, 0], [0, 0, 0, mu]], float
    )
    return Plant("quarter-car", a, bu, e, np.array([0.0, 1.0, 0.0, -1.0]), np.zeros(3),
                 (*QC_OUTPUTS, "damper_force"), cx, du, cf, energy, float(cc),
                 {"mass_ratio": mr, "stiffness_ratio": kr})


#: Order of the time derivative each road signal carries.
SIGNAL_ORDER = {"displacement": 0, "velocity": 1, "acceleration": 2}


@dataclass(frozen=True, eq=False)
class HybridPlant:
    """A linear plant with any number of damper slots and road inputs (normalised).

    The form every exact run uses (:class:`Plant` is the one-slot case)::

        x' = A x + Bu u + Bf f,      v = G x + H u,      q = C x + D u + Cf f

    with the road inputs ``u`` (each the displacement, velocity or acceleration of the
    versed sine under one wheel, delayed by that wheel's ``delays``) and one tension
    force ``f_p(v_p)`` per slot, ``v_p`` being that slot's relative velocity. Time is
    ``theta = wn t`` with the plant's reference frequency ``wn``; the bump's height
    is 1.

    Attributes
    ----------
    name : str
        A label.
    a, bu, bf : ndarray
        ``(n, n)``, ``(n, k)``, ``(n, P)``: dynamics without the dampers, road columns
        and force columns.
    g, h : ndarray
        ``(P, n)`` and ``(P, k)``: each slot's relative velocity.
    c, d, cf : ndarray
        ``(p, n)``, ``(p, k)``, ``(p, P)``: outputs.
    outputs : tuple of str
        Output names.
    signals : tuple of (int, int)
        For each road input, ``(wheel, order)``: the wheel it is under and the order of
        the derivative of the road height it carries (0, 1, 2).
    delays : tuple of float
        When each wheel reaches the bump [theta].
    ports : tuple of str
        Name of each damper slot.
    port_wheels : tuple of int
        The wheel whose passage switches each slot's damper switched at the bump.
    energy : ndarray or None
        ``P`` of the stored energy ``x^T P x / 2`` once every wheel is past the bump
        (non-increasing for dissipative damper forces); ``None`` when not known.
    """

    name: str
    a: np.ndarray
    bu: np.ndarray
    bf: np.ndarray
    g: np.ndarray
    h: np.ndarray
    c: np.ndarray
    d: np.ndarray
    cf: np.ndarray
    outputs: tuple[str, ...]
    signals: tuple[tuple[int, int], ...]
    delays: tuple[float, ...] = (0.0,)
    ports: tuple[str, ...] = ("damper",)
    port_wheels: tuple[int, ...] = (0,)
    energy: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Number of states."""
        return self.a.shape[0]

    @property
    def n_ports(self) -> int:
        """Number of damper slots."""
        return self.bf.shape[1]

    def output_index(self, name: str) -> int:
        """Row of output ``name``."""
        return self.outputs.index(name)

    def key(self) -> int:
        """A hash of the matrices (for caching modes between runs)."""
        return hash((self.name, self.signals, self.delays, self.port_wheels,
                     *(np.asarray(m).tobytes() for m in (
                         self.a, self.bu, self.bf, self.g, self.h, self.c, self.d, self.cf))))


def general_plant(plant: Plant) -> HybridPlant:
    """The one-slot :class:`Plant` as a :class:`HybridPlant` (one wheel, inputs ``y, y',
    y''``, force ``-e f``)."""
    return HybridPlant(
        plant.name, plant.a, plant.bu, -plant.e[:, None], plant.g[None, :],
        plant.h[None, :], plant.c, plant.d, plant.cf[:, None], plant.outputs,
        ((0, 0), (0, 1), (0, 2)), (0.0,), ("damper",), (0,), plant.energy)
