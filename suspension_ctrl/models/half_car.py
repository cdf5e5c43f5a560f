"""The half car: bounce and pitch of the body on two axles, each with its unsprung mass.

A rigid body of mass ``m`` [kg] and pitch inertia ``Iy`` [kg m^2] about its centre of
mass rides on a front axle ``a`` [m] ahead of the centre of mass and a rear axle ``b``
[m] behind it. Each axle has a suspension spring ``ks`` [N/m] and damper ``cs``
[N s/m] above an unsprung mass ``mu`` [kg] on a tyre spring ``kt`` [N/m] (and,
optionally, a tyre damper ``ct`` [N s/m]) in point contact with the road. Small pitch
angles.

Coordinates (all measured from static equilibrium, so gravity drops out):

* ``z`` [m]: vertical displacement of the body's centre of mass, up positive;
* ``theta`` [rad]: pitch, **nose up positive**, so the body points above the axles move
  by ``z_f = z + a theta`` (front) and ``z_r = z - b theta`` (rear);
* ``xf``, ``xr`` [m]: vertical displacements of the front and rear unsprung masses, up
  positive;
* ``yf``, ``yr`` [m]: the road under the front and rear wheels.

Equations of motion, with the travels ``df = z_f - xf`` and ``dr = z_r - xr``
(extension positive) and the suspension forces ``Ff = ksf df + csf df'``, ``Fr = ksr dr
+ csr dr'`` (tension positive)::

    m z''       = -Ff - Fr
    Iy theta''  = -a Ff + b Fr
    muf xf''    =  Ff + ktf (yf - xf) + ctf (yf' - xf')
    mur xr''    =  Fr + ktr (yr - xr) + ctr (yr' - xr')

The front wheel is wheel 0 at position 0, the rear wheel 1 at ``a + b`` behind it: at
speed ``V`` the rear wheel meets a bump ``(a + b) / V`` after the front.

With the dynamic index ``Iy / (m a b) = 1`` the body's motions above the two axles
decouple and the half car is the two quarter cars of :meth:`HalfCar.quarter_cars`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.contract import DamperPort, Model, RoadInput, TyrePort
from suspension_ctrl.models.quarter_car import QuarterCar

#: States of :meth:`HalfCar.model`.
HC_STATES = ("z", "z_dot", "theta", "theta_dot", "xf", "xf_dot", "xr", "xr_dot")
#: Outputs of :meth:`HalfCar.model`, in order.
HC_OUTPUTS = (
    "body_acceleration", "pitch_acceleration",
    "front_body_acceleration", "rear_body_acceleration",
    "front_wheel_acceleration", "rear_wheel_acceleration",
    "front_travel", "rear_travel",
    "front_tyre_force", "rear_tyre_force",
)
#: Units of :data:`HC_OUTPUTS`.
HC_UNITS = ("m/s^2", "rad/s^2", "m/s^2", "m/s^2", "m/s^2", "m/s^2", "m", "m", "N", "N")
#: Names of the modes of :meth:`HalfCar.modes`.
HC_MODES = ("bounce", "pitch", "front_wheel_hop", "rear_wheel_hop")

_AXLE_FIELDS = ("distance", "unsprung_mass", "suspension_stiffness", "suspension_damping",
                "tyre_stiffness", "tyre_damping")
#: Fields of an axle that a dict may leave out (their default is 0).
_AXLE_OPTIONAL = ("tyre_damping",)
_NONNEGATIVE = ("suspension_damping", "tyre_damping")
# positions of the displacement and velocity states of the generalised coordinates
# (z, theta, xf, xr) in HC_STATES
_POS = np.array([0, 2, 4, 6])
_VEL = _POS + 1


@dataclass(frozen=True)
class Axle:
    """One axle of a :class:`HalfCar` (SI units).

    The values are checked when the :class:`HalfCar` is built, so that a message can
    name the axle (``front.unsprung_mass: must be > 0, got -3``); :meth:`checked` checks
    an axle on its own.

    Parameters
    ----------
    distance : float
        Distance from the body's centre of mass to the axle [m], > 0 (``a`` for the
        front, ``b`` for the rear).
    unsprung_mass : float
        ``mu`` [kg], > 0.
    suspension_stiffness : float
        ``ks`` [N/m], > 0.
    suspension_damping : float
        ``cs`` [N s/m], >= 0.
    tyre_stiffness : float
        ``kt`` [N/m], > 0.
    tyre_damping : float
        ``ct`` [N s/m], >= 0 (default 0: a tyre that is a spring only).
    """

    distance: float
    unsprung_mass: float
    suspension_stiffness: float
    suspension_damping: float
    tyre_stiffness: float
    tyre_damping: float = 0.0

    def checked(self, label: str = "axle") -> Axle:
        """This axle with every value checked and made a float.

        Parameters
        ----------
        label : str
            Prefix of the parameter names in the messages (``"front"``, ``"rear"``).

        Raises
        ------
        ParameterError
            Naming ``<label>.<parameter>`` and the value.
        """
        vals = {}
        for name in _AXLE_FIELDS:
            check = v.nonnegative_scalar if name in _NONNEGATIVE else v.positive_scalar
            vals[name] = check(f"{label}.{name}", getattr(self, name))
        return Axle(**vals)

    @property
    def ride_rate(self) -> float:
        """Suspension and tyre springs in series, ``ks kt / (ks + kt)`` [N/m]."""
        ks, kt = self.suspension_stiffness, self.tyre_stiffness
        return ks * kt / (ks + kt)

    @property
    def wheel_hop_wn(self) -> float:
        """Wheel-hop estimate, body fixed: ``sqrt((ks + kt) / mu)`` [rad/s]."""
        return math.sqrt((self.suspension_stiffness + self.tyre_stiffness) / self.unsprung_mass)

    @property
    def wheel_hop_zeta(self) -> float:
        """Wheel-hop damping estimate ``(cs + ct) / (2 sqrt(mu (ks + kt)))`` [-] (the
        body fixed)."""
        return (self.suspension_damping + self.tyre_damping) / (
            2 * math.sqrt(self.unsprung_mass * (self.suspension_stiffness + self.tyre_stiffness)))

    def parameters(self) -> dict[str, float]:
        """The axle as a plain dict (the form of a parameter file; ``tyre_damping`` only
        when it is > 0)."""
        return {name: float(getattr(self, name)) for name in _AXLE_FIELDS
                if name not in _AXLE_OPTIONAL or getattr(self, name) > 0}


@dataclass(frozen=True)
class HalfCar:
    """Half-car parameters in SI units (bounce and pitch, two unsprung masses).

    Parameters
    ----------
    sprung_mass : float
        Body mass ``m`` [kg], > 0.
    pitch_inertia : float
        ``Iy`` about the centre of mass [kg m^2], > 0.
    front, rear : Axle or dict
        The axles (a dict takes the keys of :class:`Axle`); ``front.distance`` is ``a``
        and ``rear.distance`` is ``b``.

    Raises
    ------
    ParameterError
        Naming the parameter (``sprung_mass``, ``front.unsprung_mass``, ...) and its value.
    """

    sprung_mass: float
    pitch_inertia: float
    front: Axle
    rear: Axle

    def __post_init__(self) -> None:
        for name in ("sprung_mass", "pitch_inertia"):
            object.__setattr__(self, name, v.positive_scalar(name, getattr(self, name)))
        for label in ("front", "rear"):
            object.__setattr__(self, label, _as_axle(label, getattr(self, label)))

    @classmethod
    def from_dict(cls, params: dict[str, Any]) -> HalfCar:
        """Build from the form of :attr:`Model.parameters` (``"type"`` optional).

        Raises
        ------
        ParameterError
            For a missing or unknown key, a wrong ``type``, or a bad value.
        """
        if not isinstance(params, dict):
            raise ParameterError(f"half car: needs a dict of parameters, got {params!r}")
        kind = params.get("type", "half-car")
        if kind != "half-car":
            raise ParameterError(f"`type`: must be 'half-car', got {kind!r}")
        keys = ("sprung_mass", "pitch_inertia", "front", "rear")
        extra = sorted(set(params) - set(keys) - {"type"})
        if extra:
            raise ParameterError(f"half car: unknown parameter(s) {', '.join(extra)}")
        missing = [k for k in keys if k not in params]
        if missing:
            raise ParameterError(f"half car: missing parameter(s) {', '.join(missing)}")
        return cls(**{k: params[k] for k in keys})

    # geometry -------------------------------------------------------------------
    @property
    def wheelbase(self) -> float:
        """``a + b`` [m]."""
        return self.front.distance + self.rear.distance

    @property
    def dynamic_index(self) -> float:
        """``Iy / (m a b)`` [-]: 1 decouples the motions above the two axles."""
        return self.pitch_inertia / (self.sprung_mass * self.front.distance * self.rear.distance)

    # reference estimates --------------------------------------------------------
    @property
    def bounce_wn(self) -> float:
        """Bounce estimate ``sqrt((kf + kr) / m)`` [rad/s], ``k`` the ride rates."""
        return math.sqrt((self.front.ride_rate + self.rear.ride_rate) / self.sprung_mass)

    @property
    def pitch_wn(self) -> float:
        """Pitch estimate ``sqrt((kf a^2 + kr b^2) / Iy)`` [rad/s], ``k`` the ride rates."""
        f, r = self.front, self.rear
        return math.sqrt((f.ride_rate * f.distance**2 + r.ride_rate * r.distance**2)
                         / self.pitch_inertia)

    @property
    def bounce_zeta(self) -> float:
        """Bounce damping estimate ``(cf + cr) / (2 sqrt(m (kf + kr)))`` [-].

        The body on the ride-rate springs ``kf``, ``kr`` with the dampers ``cf``, ``cr``
        acting directly on it (wheels and pitch coupling ignored).
        """
        f, r = self.front, self.rear
        return (f.suspension_damping + r.suspension_damping) / (
            2 * math.sqrt(self.sprung_mass * (f.ride_rate + r.ride_rate)))

    @property
    def pitch_zeta(self) -> float:
        """Pitch damping estimate ``(cf a^2 + cr b^2) / (2 sqrt(Iy (kf a^2 + kr b^2)))``.

        The same reduction as :attr:`bounce_zeta`, for the rotation about the centre
        of mass.
        """
        f, r = self.front, self.rear
        a, b = f.distance, r.distance
        return (f.suspension_damping * a**2 + r.suspension_damping * b**2) / (
            2 * math.sqrt(self.pitch_inertia * (f.ride_rate * a**2 + r.ride_rate * b**2)))

    # matrices -------------------------------------------------------------------
    def _travel_vectors(self) -> tuple[np.ndarray, np.ndarray]:
        """Front and rear travel ``z_body - x_wheel`` over ``(z, theta, xf, xr)``."""
        a, b = self.front.distance, self.rear.distance
        return np.array([1.0, a, -1.0, 0.0]), np.array([1.0, -b, 0.0, -1.0])

    def second_order(self) -> tuple[np.ndarray, ...]:
        """``(M, Cd, K, F)`` of ``M q'' + Cd q' + K q = F y + Fd y'`` over ``q = (z,
        theta, xf, xr)``.

        ``y = (yf, yr)`` [m]; SI units. ``Cd`` includes the tyre dampers; ``Fd`` (their
        road-rate columns, zero without tyre damping) is :meth:`road_rate_matrix`.
        """
        f, r = self.front, self.rear
        gf, gr = self._travel_vectors()
        ef, er = np.eye(4)[2], np.eye(4)[3]
        mass = np.diag([self.sprung_mass, self.pitch_inertia, f.unsprung_mass, r.unsprung_mass])
        damp = f.suspension_damping * np.outer(gf, gf) + r.suspension_damping * np.outer(gr, gr)
        for axle, e in ((f, ef), (r, er)):
            if axle.tyre_damping > 0:
                damp = damp + axle.tyre_damping * np.outer(e, e)
        stiff = (f.suspension_stiffness * np.outer(gf, gf)
                 + r.suspension_stiffness * np.outer(gr, gr)
                 + f.tyre_stiffness * np.outer(ef, ef) + r.tyre_stiffness * np.outer(er, er))
        road = np.column_stack([f.tyre_stiffness * ef, r.tyre_stiffness * er])
        return mass, damp, stiff, road

    def road_rate_matrix(self) -> np.ndarray:
        """``Fd``, shape ``(4, 2)``: the road rates' generalised forces ``ct e_wheel``
        [N s/m] in :meth:`second_order` (zero without tyre damping)."""
        fd = np.zeros((4, 2))
        fd[2, 0], fd[3, 1] = self.front.tyre_damping, self.rear.tyre_damping
        return fd

    def _rate_wheels(self) -> tuple[int, ...]:
        """The wheels whose tyres have damping (each adds a road-rate input)."""
        return tuple(k for k, axle in enumerate((self.front, self.rear))
                     if axle.tyre_damping > 0)

    def matrices(self) -> tuple[np.ndarray, ...]:
        """SI ``(A, B, C, D)`` of :meth:`model`, fresh arrays.

        States ``HC_STATES``, outputs ``HC_OUTPUTS``, inputs ``yf``, ``yr`` [m], then
        the rates ``yf_dot``, ``yr_dot`` [m/s] of the wheels whose tyres have damping
        (none without tyre damping), then the damper tensions ``f_front``, ``f_rear``
        [N].
        """
        mass, damp, stiff, road = self.second_order()
        rated = self._rate_wheels()
        road_rate = self.road_rate_matrix()[:, list(rated)]
        nroad = 2 + len(rated)
        gf, gr = self._travel_vectors()
        minv = np.diag(1.0 / np.diag(mass))
        # generalised forces of the damper tensions: f pulls the body point down and
        # the wheel up, i.e. -g (the travel's gradient)
        forces = np.column_stack([road, road_rate, -gf, -gr])
        a = np.zeros((8, 8))
        a[_POS, _VEL] = 1.0
        a[np.ix_(_VEL, _POS)] = -minv @ stiff
        a[np.ix_(_VEL, _VEL)] = -minv @ damp
        b = np.zeros((8, nroad + 2))
        b[_VEL] = minv @ forces
        # accelerations of (z, theta, xf, xr), then the body points above the axles
        acc_c, acc_d = a[_VEL], b[_VEL]
        af, ar = self.front.distance, self.rear.distance
        ptf, ptr = np.array([1.0, af, 0, 0]), np.array([1.0, -ar, 0, 0])
        travel = np.zeros((2, 8))
        travel[0, _POS], travel[1, _POS] = gf, gr
        kt = np.array([self.front.tyre_stiffness, self.rear.tyre_stiffness])
        tyre_c = np.zeros((2, 8))
        tyre_c[0, 4], tyre_c[1, 6] = -kt
        tyre_d = np.zeros((2, nroad + 2))
        tyre_d[0, 0], tyre_d[1, 1] = kt
        for j, k in enumerate(rated):  # the tyre damper's force ct (y' - x')
            ct = (self.front, self.rear)[k].tyre_damping
            tyre_c[k, _VEL[2 + k]] = -ct
            tyre_d[k, 2 + j] = ct
        c = np.vstack([acc_c[:2], ptf @ acc_c, ptr @ acc_c, acc_c[2:], travel, tyre_c])
        d = np.vstack([acc_d[:2], ptf @ acc_d, ptr @ acc_d, acc_d[2:],
                       np.zeros((2, nroad + 2)), tyre_d])
        return a, b, c, d

    def energy_matrix(self) -> np.ndarray:
        """``P`` with the stored energy ``x^T P x / 2`` [J] of the state ``x`` (road at 0).

        Kinetic energy ``(m z'^2 + Iy theta'^2 + muf xf'^2 + mur xr'^2) / 2`` and the
        springs' potential energy (measured from static equilibrium): the stiffness
        matrix on the displacement states and the mass matrix on the velocity states.
        """
        mass, _, stiff, _ = self.second_order()
        p = np.zeros((8, 8))
        p[np.ix_(_POS, _POS)] = stiff
        p[np.ix_(_VEL, _VEL)] = mass
        return p

    def parameters(self) -> dict[str, Any]:
        """The parameters in the form of a parameter file (``"type": "half-car"``)."""
        return {"type": "half-car", "sprung_mass": self.sprung_mass,
                "pitch_inertia": self.pitch_inertia, "front": self.front.parameters(),
                "rear": self.rear.parameters()}

    def model(self) -> Model:
        """The model contract (SI): two wheels, road inputs ``yf``, ``yr`` [m].

        States ``HC_STATES`` (``z``, ``theta`` nose up, ``xf``, ``xr`` and their rates);
        outputs ``HC_OUTPUTS``: ``body_acceleration`` ``z''`` [m/s^2],
        ``pitch_acceleration`` ``theta''`` [rad/s^2], ``front_body_acceleration`` ``z'' +
        a theta''`` and ``rear_body_acceleration`` ``z'' - b theta''`` [m/s^2],
        ``front_wheel_acceleration``, ``rear_wheel_acceleration`` [m/s^2],
        ``front_travel`` ``z + a theta - xf`` and ``rear_travel`` ``z - b theta - xr``
        [m] (extension positive), ``front_tyre_force`` ``ktf (yf - xf) + ctf (yf' -
        xf')`` and ``rear_tyre_force`` ``ktr (yr - xr) + ctr (yr' - xr')`` [N] (dynamic
        part, compression positive). Inputs ``yf`` (wheel 0 at 0 m), ``yr`` (wheel 1 at
        ``a + b``), then ``RoadInput(k, "velocity")`` for each wheel ``k`` whose tyre
        has damping (none without tyre damping), then the tension forces of the damper
        ports ``front`` and ``rear`` (columns 2 and 3 without tyre damping), each
        across its travel with the axle's ``suspension_damping`` included in ``A``.
        ``reference_frequency`` is :attr:`bounce_wn`. Tyre ports ``front_tyre`` and
        ``rear_tyre`` (compressions ``yf - xf``, ``yr - xr``; at rest each carries its
        unsprung mass and its axle's static share of the body, ``m b / (a + b)`` front,
        ``m a / (a + b)`` rear; damping ``ct``) are for unilateral contact. With tyre
        damping ``energy`` is :meth:`energy_matrix` (the tyre dampers then dissipate in
        the bare dynamics); without, ``None``.
        """
        a, b, c, d = self.matrices()
        tyres = []
        shares = (self.rear.distance / self.wheelbase, self.front.distance / self.wheelbase)
        for k, (label, axle) in enumerate((("front", self.front), ("rear", self.rear))):
            row = np.zeros(8)
            row[_POS[2 + k]] = -1.0
            tyres.append(TyrePort(f"{label}_tyre", k, row, axle.tyre_stiffness,
                                  damping=axle.tyre_damping,
                                  static_mass=axle.unsprung_mass + self.sprung_mass * shares[k],
                                  force_output=f"{label}_tyre_force"))
        rated = self._rate_wheels()
        nroad = 2 + len(rated)
        ports = []
        for k, (label, axle) in enumerate((("front", self.front), ("rear", self.rear))):
            row = c[HC_OUTPUTS.index(f"{label}_travel")]
            rate = np.zeros(8)
            rate[_VEL] = row[_POS]
            body = np.zeros(8)  # the body point above the axle: the travel's body part
            body[_VEL[:2]] = row[_POS[:2]]
            ports.append(DamperPort(label, wheel=k, force=nroad + k, c=np.vstack([row, rate]),
                                    d=np.zeros((2, nroad + 2)),
                                    coefficient=axle.suspension_damping,
                                    sprung_velocity=(body, np.zeros(nroad + 2))))
        inputs = (RoadInput(0, "displacement"), RoadInput(1, "displacement"),
                  *(RoadInput(k, "velocity") for k in rated))
        # with tyre damping the bare dynamics conserve no quadratic form for the hybrid
        # layer to find: give it the stored energy
        energy = self.energy_matrix() if rated else None
        return Model(a, b, c, d, inputs=inputs,
                     outputs=HC_OUTPUTS, wheel_positions=(0.0, self.wheelbase), units=HC_UNITS,
                     states=HC_STATES, dampers=tuple(ports), name="half-car",
                     reference_frequency=self.bounce_wn, parameters=self.parameters(),
                     energy=energy, tyres=tuple(tyres))

    def quarter_cars(self) -> tuple[QuarterCar, QuarterCar]:
        """The two independent quarter cars of the reference study (front, rear).

        Sprung masses ``m b / (a + b)`` (front) and ``m a / (a + b)`` (rear), the static
        shares of the body's weight; each axle's own unsprung mass, springs, damper and
        tyre. Exact for the half car when :attr:`dynamic_index` is 1.
        """
        f, r = self.front, self.rear
        m, wb = self.sprung_mass, self.wheelbase
        return tuple(
            QuarterCar(m * share / wb, ax.unsprung_mass, ax.suspension_stiffness,
                       ax.suspension_damping, ax.tyre_stiffness, ax.tyre_damping)
            for share, ax in ((r.distance, f), (f.distance, r)))

    # modes ------------------------------------------------------------------------
    def modes(self) -> dict[str, dict[str, Any]]:
        """Exact modes from the eigenvalues of ``A`` beside the estimates.

        Each mode is a complex pair of eigenvalues or, overdamped, two real ones (the
        real eigenvalues sorted and paired in turn, as :meth:`QuarterCar.modes` does).
        Each is classed by its eigenvector's kinetic-energy distribution ``M_ii
        |q_i|^2`` over ``(z, theta, xf, xr)`` (averaged over the two eigenvectors of
        a real pair): the two modes most in the body are bounce and pitch, the one with
        the larger ``Iy |theta|^2 / (m |z|^2)`` being ``pitch``; of the other two,
        ``front_wheel_hop`` is the one with the larger ``muf |xf|^2 / (mur |xr|^2)``.
        Heavily overdamped cars (several real pairs) have no clear bounce, pitch or
        wheel hop, and the names then only follow this rule.

        Returns
        -------
        dict
            ``bounce``, ``pitch``, ``front_wheel_hop``, ``rear_wheel_hop``, each with
            ``wn`` [rad/s] and ``zeta`` (``|lambda|``, ``-Re(lambda)/|lambda|`` of a
            complex pair; ``sqrt(l1 l2)``, ``-(l1 + l2) / (2 sqrt(l1 l2))`` of two real
            poles), ``fn`` [Hz], ``poles`` (the eigenvalues, [1/s]), ``shape`` (the
            eigenvector as a dict of state name to amplitude, complex for a complex
            pair (of the eigenvalue with ``Im > 0``), real for an overdamped mode (of
            its slower pole), scaled so that its displacement state (``z``, ``theta``,
            ``xf``, ``xr`` in m, rad, m, m) of largest magnitude is 1), the estimates
            ``wn_estimate`` and ``zeta_estimate`` (:attr:`bounce_wn`,
            :attr:`bounce_zeta`, :attr:`pitch_wn`, :attr:`pitch_zeta`,
            :attr:`Axle.wheel_hop_wn`, :attr:`Axle.wheel_hop_zeta`) and their relative
            errors ``wn_error``, ``zeta_error`` (estimate / exact - 1).
        """
        a = self.matrices()[0]
        lam, vec = np.linalg.eig(a)
        tol = 1e-9 * np.abs(lam).max()
        groups = self._classify(lam, vec, tol)
        est = {"bounce": (self.bounce_wn, self.bounce_zeta),
               "pitch": (self.pitch_wn, self.pitch_zeta),
               "front_wheel_hop": (self.front.wheel_hop_wn, self.front.wheel_hop_zeta),
               "rear_wheel_hop": (self.rear.wheel_hop_wn, self.rear.wheel_hop_zeta)}
        return {name: _mode(groups[name], est[name]) for name in HC_MODES}

    def _classify(self, lam: np.ndarray, vec: np.ndarray, tol: float) -> dict[str, list]:
        """The eigenvalues grouped into the four modes by their eigenvectors."""
        weights = np.array([self.sprung_mass, self.pitch_inertia, self.front.unsprung_mass,
                            self.rear.unsprung_mass])

        def shares(x):
            e = weights * np.abs(x[_POS]) ** 2
            return e / e.sum()

        units = []  # (eigenvalues, eigenvectors, energy shares over z, theta, xf, xr)
        for i in np.flatnonzero(lam.imag > tol):  # one of each complex pair
            units.append(([complex(lam[i]), complex(lam[i].conjugate())], [vec[:, i]],
                          shares(vec[:, i])))
        real = np.flatnonzero(np.abs(lam.imag) <= tol)
        real = real[np.argsort(lam[real].real)]
        for i, j in zip(real[0::2], real[1::2], strict=True):  # overdamped modes
            vi, vj = vec[:, i].real, vec[:, j].real
            units.append(([float(lam[i].real), float(lam[j].real)], [vi, vj],
                          (shares(vi) + shares(vj)) / 2))
        order = sorted(units, key=lambda u: u[2][0] + u[2][1], reverse=True)
        body, wheels = order[:2], order[2:]
        bounce, pitch = sorted(body, key=lambda u: _ratio(u[2][1], u[2][0]))
        rear, front = sorted(wheels, key=lambda u: _ratio(u[2][2], u[2][3]))
        return {"bounce": bounce, "pitch": pitch, "front_wheel_hop": front,
                "rear_wheel_hop": rear}


def _as_axle(label: str, value: object) -> Axle:
    if isinstance(value, dict):
        unknown = sorted(set(value) - set(_AXLE_FIELDS))
        if unknown:
            raise ParameterError(f"`{label}`: unknown key(s) {', '.join(map(str, unknown))}")
        missing = [k for k in _AXLE_FIELDS if k not in value and k not in _AXLE_OPTIONAL]
        if missing:
            raise ParameterError(f"`{label}`: missing key(s) {', '.join(missing)}")
        value = Axle(**value)
    if not isinstance(value, Axle):
        raise ParameterError(f"`{label}`: must be an Axle or a dict, got {value!r}")
    return value.checked(label)


def _ratio(num: float, den: float) -> float:
    return num / den if den > 0 else math.inf


def _mode(unit: tuple, estimate: tuple[float, float]) -> dict[str, Any]:
    poles, vectors = unit[0], unit[1]
    if isinstance(poles[0], complex):  # a complex pair
        lam = poles[0]
        wn = abs(lam)
        zeta = -lam.real / wn
        vec = vectors[0]
    else:  # two real poles (overdamped)
        l1, l2 = poles
        wn = math.sqrt(l1 * l2)
        zeta = -(l1 + l2) / (2 * wn)
        vec = vectors[int(np.argmin(np.abs(poles)))]
    if abs(zeta) < 1e-12:  # undamped: rounding noise
        zeta = 0.0
    big = _POS[np.argmax(np.abs(vec[_POS]))]
    vec = vec / vec[big]
    vec[big] = 1.0  # exactly, not to rounding
    if np.iscomplexobj(vec):
        shape = {s: complex(x) for s, x in zip(HC_STATES, vec, strict=True)}
    else:
        shape = {s: float(x) for s, x in zip(HC_STATES, vec, strict=True)}
    wn_e, z_e = estimate
    if zeta > 0:
        z_err = z_e / zeta - 1
    else:
        z_err = 0.0 if z_e == 0 else math.inf
    return {"wn": wn, "fn": wn / (2 * math.pi), "zeta": zeta, "poles": list(poles),
            "shape": shape, "wn_estimate": wn_e, "zeta_estimate": z_e,
            "wn_error": wn_e / wn - 1, "zeta_error": z_err}
