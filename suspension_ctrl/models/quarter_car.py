"""The two-degree-of-freedom quarter car over a versed-sine bump.

Sprung mass ``ms`` [kg] on a suspension spring ``ks`` [N/m] and damper ``cs`` [N s/m]
above an unsprung mass ``mu`` [kg] on a tyre spring ``kt`` [N/m] (and, optionally, a
tyre damper ``ct`` [N s/m]) in point contact with the road ``y``::

    ms xs'' = -ks (xs - xu) - cs (xs' - xu')
    mu xu'' =  ks (xs - xu) + cs (xs' - xu') + kt (y - xu) + ct (y' - xu')

With ``ct > 0`` the road enters through its height and its rate ``y'``; with ``ct = 0``
(the default, the reference study's tyre) through its height alone.

Normalisation as in the reference study: the bounce frequency of the springs in series
``wn1**2 = ks kt / ((ks + kt) ms)`` (eq. 3.19), ``r = w / wn1``, accelerations over
``wn1**2 hb``, displacements over ``hb``, tyre force over ``kt hb``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.contract import DamperPort, Model, RoadInput, TyrePort

if TYPE_CHECKING:
    import control

QC_STATES = ("xs", "xs_dot", "xu", "xu_dot")
QC_OUTPUTS = (
    "xs", "xs_dot", "xs_ddot", "xu", "xu_dot", "xu_ddot",
    "suspension_travel", "tyre_deflection", "tyre_force",
)
#: Outputs of :meth:`QuarterCar.model`.
MODEL_OUTPUTS = ("body_acceleration", "wheel_acceleration", "suspension_travel", "tyre_force",
                 "body_displacement")
@dataclass(frozen=True)
class QuarterCar:
    """Quarter-car parameters in SI units; build with :meth:`from_ratios` or directly.

    Parameters
    ----------
    sprung_mass : float
        ``ms`` [kg], > 0.
    unsprung_mass : float
        ``mu`` [kg], > 0.
    suspension_stiffness : float
        ``ks`` [N/m], > 0.
    suspension_damping : float
        ``cs`` [N s/m], >= 0.
    tyre_stiffness : float
        ``kt`` [N/m], > 0.
    tyre_damping : float
        ``ct`` [N s/m], >= 0 (default 0: a tyre that is a spring only). The tyre's
        dynamic force is then ``kt (y - xu) + ct (y' - xu')``.
    """

    sprung_mass: float
    unsprung_mass: float
    suspension_stiffness: float
    suspension_damping: float
    tyre_stiffness: float
    tyre_damping: float = 0.0

    def __post_init__(self) -> None:
        for name in ("sprung_mass", "unsprung_mass", "suspension_stiffness", "tyre_stiffness"):
            object.__setattr__(self, name, v.positive_scalar(name, getattr(self, name)))
        for name in ("suspension_damping", "tyre_damping"):
            object.__setattr__(self, name, v.nonnegative_scalar(name, getattr(self, name)))

    def require_undamped_tyre(self, what: str) -> None:
        """Raise :class:`ParameterError` if the tyre has damping (``what`` assumes none).

        Parameters
        ----------
        what : str
            The function or form that models the tyre as a spring only (for the message).

        Raises
        ------
        ParameterError
            Naming ``tyre_damping`` and its value when it is > 0.
        """
        if self.tyre_damping > 0:
            raise ParameterError(
                f"`tyre_damping`: {what} models the tyre as a spring only; got "
                f"tyre_damping={self.tyre_damping:g} N s/m (give 0, or use the model "
                "contract QuarterCar.model(), which includes the tyre damper)")

    @classmethod
    def from_ratios(
        cls,
        *,
        zeta: float,
        mass_ratio: float = 0.1,
        stiffness_ratio: float = 10.0,
        bounce_frequency: float = 1.0,
        sprung_mass: float = 1.0,
    ) -> QuarterCar:
        """Build from ``mu/ms``, ``kt/ks``, ``zeta_s = cs / (2 sqrt(ms ks))`` and ``fn1``.

        Parameters
        ----------
        zeta : float
            Suspension damping ratio ``cs / (2 sqrt(ms ks))`` [-] (eq. 3.20), >= 0: the
            reference's estimate of the bounce damping; :meth:`modes` gives the exact
            one (0.26 for 0.3 at ``mu/ms = 0.1``, ``kt/ks = 10``).
        mass_ratio : float
            ``mu / ms`` [-], > 0.
        stiffness_ratio : float
            ``kt / ks`` [-], > 0.
        bounce_frequency : float
            ``fn1 = wn1 / (2 pi)`` [Hz] with ``wn1**2 = ks kt / ((ks + kt) ms)``, > 0.
        sprung_mass : float
            ``ms`` [kg], > 0.
        """
        mr = v.positive_scalar("mass_ratio", mass_ratio)
        kr = v.positive_scalar("stiffness_ratio", stiffness_ratio)
        z = v.nonnegative_scalar("zeta", zeta)
        wn1 = 2 * math.pi * v.positive_scalar("bounce_frequency", bounce_frequency)
        ms = v.positive_scalar("sprung_mass", sprung_mass)
        ks = wn1**2 * ms * (1 + kr) / kr
        return cls(ms, mr * ms, ks, 2 * z * math.sqrt(ms * ks), kr * ks)

    @classmethod
    def from_frequencies(
        cls,
        *,
        body_frequency: float,
        wheel_hop_frequency: float,
        zeta: float,
        mass_ratio: float = 0.1,
        sprung_mass: float = 1.0,
    ) -> QuarterCar:
        """Build from the bounce and wheel-hop estimates (eq. 3.19, 3.21) [Hz].

        With ``S = (ks + kt) / ms = mass_ratio * wh**2`` and ``ks kt / ms**2 = w1**2 S``,
        ``ks`` and ``kt`` are the roots of ``k**2 - S k + w1**2 S = 0`` (times ``ms``);
        the suspension takes the softer one.

        Parameters
        ----------
        body_frequency : float
            ``fn1 = sqrt(ks kt / ((ks + kt) ms)) / (2 pi)`` [Hz], > 0.
        wheel_hop_frequency : float
            ``sqrt((ks + kt) / mu) / (2 pi)`` [Hz]; needs ``mass_ratio * fh**2 >
            4 fn1**2``.
        zeta : float
            ``cs / (2 sqrt(ms ks))`` [-], >= 0.
        mass_ratio : float
            ``mu / ms`` [-], > 0.
        sprung_mass : float
            ``ms`` [kg], > 0.

        Raises
        ------
        ParameterError
            If no real stiffnesses give these frequencies.
        """
        f1 = v.positive_scalar("body_frequency", body_frequency)
        fh = v.positive_scalar("wheel_hop_frequency", wheel_hop_frequency)
        mr = v.positive_scalar("mass_ratio", mass_ratio)
        ms = v.positive_scalar("sprung_mass", sprung_mass)
        z = v.nonnegative_scalar("zeta", zeta)
        w1, wh = 2 * math.pi * f1, 2 * math.pi * fh
        total = mr * wh**2
        disc = total * (total - 4 * w1**2)
        if not disc > 0:
            raise ParameterError(
                f"`wheel_hop_frequency`: {fh:g} Hz is too low for a body frequency of "
                f"{f1:g} Hz at mass_ratio={mr:g}: needs mass_ratio * fh**2 > 4 fn1**2, "
                f"i.e. fh > {2 * f1 / math.sqrt(mr):.4g} Hz")
        ks = 0.5 * (total - math.sqrt(disc)) * ms
        kt = total * ms - ks
        return cls(ms, mr * ms, ks, 2 * z * math.sqrt(ms * ks), kt)

    @property
    def mass_ratio(self) -> float:
        """``mu / ms`` [-]."""
        return self.unsprung_mass / self.sprung_mass

    @property
    def stiffness_ratio(self) -> float:
        """``kt / ks`` [-]."""
        return self.tyre_stiffness / self.suspension_stiffness

    # reference estimates --------------------------------------------------------
    @property
    def bounce_wn(self) -> float:
        """Bounce estimate ``wn1 = sqrt(ks kt / ((ks + kt) ms))`` [rad/s] (eq. 3.19)."""
        ks, kt = self.suspension_stiffness, self.tyre_stiffness
        return math.sqrt(ks * kt / ((ks + kt) * self.sprung_mass))

    @property
    def bounce_zeta(self) -> float:
        """Bounce damping estimate ``cs / (2 sqrt(ms ks))`` [-] (eq. 3.20)."""
        return self.suspension_damping / (
            2 * math.sqrt(self.sprung_mass * self.suspension_stiffness)
        )

    @property
    def wheel_hop_wn(self) -> float:
        """Wheel-hop estimate, body fixed: ``sqrt((ks + kt) / mu)`` [rad/s] (eq. 3.21)."""
        return math.sqrt((self.suspension_stiffness + self.tyre_stiffness) / self.unsprung_mass)

    @property
    def wheel_hop_zeta(self) -> float:
        """Wheel-hop damping estimate ``(cs + ct) / (2 sqrt(mu (ks + kt)))`` [-] (eq. 3.22,
        whose tyre has ``ct = 0``): the wheel between both dampers, the body fixed."""
        return (self.suspension_damping + self.tyre_damping) / (
            2 * math.sqrt(self.unsprung_mass * (self.suspension_stiffness + self.tyre_stiffness))
        )

    # models ---------------------------------------------------------------------
    def matrices(self, normalised: bool = False) -> tuple[np.ndarray, ...]:
        """State-space ``(A, B, C, D)``: states ``QC_STATES``, input ``y``, ``QC_OUTPUTS``.

        With ``normalised`` the time unit is ``1/wn1`` and forces are over ``kt hb``
        per unit ``hb`` (so the tyre force output equals ``y - xu``); otherwise SI.
        With tyre damping (``ct > 0``, SI only) the inputs are ``y`` [m] and ``y_dot``
        [m/s] (``B`` and ``D`` have two columns) and the tyre force is ``kt (y - xu) +
        ct (y' - xu')``.

        Raises
        ------
        ParameterError
            For ``normalised`` with tyre damping (the normalised form has the road
            height as its only input).
        """
        if normalised:
            self.require_undamped_tyre("matrices(normalised=True)")
            # the same car with ms = 1 and wn1 = 1: its SI matrices are the normalised
            # ones (time in 1/wn1); the tyre force is then divided by kt
            ms, w = self.sprung_mass, self.bounce_wn
            unit = QuarterCar(
                1.0, self.unsprung_mass / ms, self.suspension_stiffness / (ms * w**2),
                self.suspension_damping / (ms * w), self.tyre_stiffness / (ms * w**2),
            )
            a, b, c, d = unit.matrices()
            c[-1] /= unit.tyre_stiffness
            d[-1] /= unit.tyre_stiffness
            return a, b, c, d
        ms, mu = self.sprung_mass, self.unsprung_mass
        ks, cs, kt = self.suspension_stiffness, self.suspension_damping, self.tyre_stiffness
        ct = self.tyre_damping
        a = np.array(
            [
                [0, 1, 0, 0],
                [-ks / ms, -cs / ms, ks / ms, cs / ms],
                [0, 0, 0, 1],
                [ks / mu, cs / mu, -(ks + kt) / mu, -(cs + ct) / mu],
            ],
            dtype=float,
        )
        b = np.array([[0.0], [0.0], [0.0], [kt / mu]])
        c = np.array(
            [
                [1, 0, 0, 0],
                [0, 1, 0, 0],
                a[1],
                [0, 0, 1, 0],
                [0, 0, 0, 1],
                a[3],
                [1, 0, -1, 0],
                [0, 0, 1, 0],
                [0, 0, -kt, 0],
            ],
            dtype=float,
        )
        d = np.array([[0], [0], [0], [0], [0], [kt / mu], [0], [-1], [kt]], dtype=float)
        if ct > 0:  # the tyre damper: the road's rate is a second input
            c[-1, 3] = -ct
            b = np.column_stack([b, [0.0, 0.0, 0.0, ct / mu]])
            rate = np.zeros(len(QC_OUTPUTS))
            rate[QC_OUTPUTS.index("xu_ddot")] = ct / mu
            rate[QC_OUTPUTS.index("tyre_force")] = ct
            d = np.column_stack([d, rate])
        return a, b, c, d

    def model(self) -> Model:
        """The model contract (SI): one wheel, road input ``y`` [m] (and ``y'`` [m/s]
        with tyre damping).

        States ``QC_STATES``; outputs ``MODEL_OUTPUTS``: ``body_acceleration`` ``xs''``
        [m/s^2], ``wheel_acceleration`` ``xu''`` [m/s^2], ``suspension_travel`` ``xs -
        xu`` [m], ``tyre_force`` ``kt (y - xu) + ct (y' - xu')`` [N] (dynamic part,
        compression positive) and ``body_displacement`` ``xs`` [m]; one damper port,
        ``suspension``, across ``xs - xu`` (its tension ``f = cs (xs' - xu')`` pulls the
        body down and the wheel up). Its ``energy`` is that of the springs and the
        masses once the road is flat, ``(ks (xs - xu)^2 + kt xu^2 + ms xs'^2 +
        mu xu'^2) / 2``. Its tyre port ``tyre`` (compression ``y - xu``, carrying ``ms +
        mu`` at rest, damping ``ct``) is for unilateral contact. The inputs are
        ``RoadInput(0, "displacement")`` and, only when ``ct > 0``, ``RoadInput(0,
        "velocity")``; then the damper's force.
        """
        a, b, c, d = self.matrices()
        ms, mu = self.sprung_mass, self.unsprung_mass
        ks, kt = self.suspension_stiffness, self.tyre_stiffness
        ct = self.tyre_damping
        bf = np.array([0.0, -1.0 / ms, 0.0, 1.0 / mu])
        rows = [QC_OUTPUTS.index(o) for o in ("xs_ddot", "xu_ddot", "suspension_travel",
                                              "tyre_force", "xs")]
        cm = c[rows]
        dm = np.column_stack([d[rows], [-1.0 / ms, 1.0 / mu, 0.0, 0.0, 0.0]])
        inputs = (RoadInput(0, "displacement"),)
        if ct > 0:
            inputs += (RoadInput(0, "velocity"),)
        m = b.shape[1] + 1
        port = DamperPort(
            "suspension", wheel=0, force=m - 1,
            c=np.array([[1.0, 0.0, -1.0, 0.0], [0.0, 1.0, 0.0, -1.0]]), d=np.zeros((2, m)),
            coefficient=self.suspension_damping,
            sprung_velocity=(np.array([0.0, 1.0, 0.0, 0.0]), np.zeros(m)))
        params = {"type": "quarter-car", "sprung_mass": ms, "unsprung_mass": mu,
                  "suspension_stiffness": self.suspension_stiffness,
                  "suspension_damping": self.suspension_damping,
                  "tyre_stiffness": self.tyre_stiffness}
        if ct > 0:
            params["tyre_damping"] = ct
        return Model(a, np.column_stack([b, bf]), cm, dm,
                     inputs=inputs, outputs=MODEL_OUTPUTS,
                     units=("m/s^2", "m/s^2", "m", "N", "m"), states=QC_STATES,
                     dampers=(port,), name="quarter-car", reference_frequency=self.bounce_wn,
                     parameters=params,
                     energy=np.array([[ks, 0.0, -ks, 0.0], [0.0, ms, 0.0, 0.0],
                                      [-ks, 0.0, ks + kt, 0.0], [0.0, 0.0, 0.0, mu]]),
                     tyres=(TyrePort("tyre", 0, [0.0, 0.0, -1.0, 0.0], kt, damping=ct,
                                     static_mass=ms + mu, force_output="tyre_force"),))

    def statespace(self) -> control.StateSpace:
        """``control.StateSpace`` (SI) with named states, input ``y`` and outputs.

        Outputs: ``xs``, ``xs_dot``, ``xs_ddot``, ``xu``, ``xu_dot``, ``xu_ddot`` [m,
        m/s, m/s^2], ``suspension_travel`` = ``xs - xu`` [m], ``tyre_deflection`` =
        ``xu - y`` [m], ``tyre_force`` = ``kt (y - xu) + ct (y' - xu')`` [N] (dynamic,
        compression positive). With tyre damping the inputs are ``y`` and ``y_dot``.
        """
        import control

        a, b, c, d = self.matrices()
        inputs = ["y", "y_dot"] if b.shape[1] == 2 else ["y"]
        return control.ss(a, b, c, d, states=list(QC_STATES), inputs=inputs,
                          outputs=list(QC_OUTPUTS), name="quarter_car")

    def modes(self) -> dict[str, dict[str, float]]:
        """Exact modes beside the reference's estimates (eq. 3.19-3.22).

        Returns
        -------
        dict
            ``bounce`` and ``wheel_hop`` (by frequency): ``wn`` [rad/s] and ``zeta``
            from a complex pair ``lambda`` (``|lambda|``, ``-Re(lambda)/|lambda|``) or,
            for an overdamped mode, from its two real poles (``sqrt(l1 l2)``,
            ``-(l1 + l2) / (2 sqrt(l1 l2))``); ``fn`` [Hz], the estimates
            ``wn_estimate``, ``zeta_estimate`` and their relative errors.
        """
        a = self.matrices()[0]
        lam = np.linalg.eigvals(a)
        tol = 1e-9 * np.abs(lam).max()
        pairs = []
        for l in lam[lam.imag > tol]:  # one of each complex-conjugate pair
            pairs.append((float(abs(l)), float(-l.real / abs(l))))
        real = np.sort(lam[np.abs(lam.imag) <= tol].real)
        for l1, l2 in zip(real[0::2], real[1::2], strict=True):  # overdamped modes
            wn = float(np.sqrt(l1 * l2))
            pairs.append((wn, float(-(l1 + l2) / (2 * wn))))
        pairs.sort()
        out = {}
        est = {"bounce": (self.bounce_wn, self.bounce_zeta),
               "wheel_hop": (self.wheel_hop_wn, self.wheel_hop_zeta)}
        for name, (wn, zeta) in zip(("bounce", "wheel_hop"), pairs, strict=True):
            if abs(zeta) < 1e-12:  # undamped: rounding noise
                zeta = 0.0
            wn_e, z_e = est[name]
            if zeta > 0:
                z_err = z_e / zeta - 1
            else:
                z_err = 0.0 if z_e == 0 else float("inf")
            out[name] = {
                "wn": wn, "fn": wn / (2 * math.pi), "zeta": zeta,
                "wn_estimate": wn_e, "zeta_estimate": z_e,
                "wn_error": wn_e / wn - 1, "zeta_error": z_err,
            }
        return out
