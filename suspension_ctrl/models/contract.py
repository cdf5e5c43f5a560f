"""The model contract: the one object every engine takes.

A :class:`Model` is a continuous-time linear model in SI units,

    x' = A x + B u,        q = C x + D u,

whose inputs ``u`` are, first, the road under the wheels (:class:`RoadInput`: the
road's displacement [m] or its rate [m/s] at one wheel) and then one force per declared
damper (:class:`DamperPort`). Wheel ``i`` sits ``wheel_positions[i]`` metres behind the
first wheel, so at speed ``V`` it meets any road feature ``wheel_positions[i] / V``
seconds after the first wheel does.

The matrices include every damper's linear coefficient, so that the linear engines use
the model as it is, with the damper forces held at zero. A damper port says where the
damper sits: its relative displacement ``z = C_z x + D_z u`` (extension positive) and
velocity ``z'`` as output rows of its own, and the column of ``B`` and ``D`` through
which its tension force ``f`` [N] acts (a linear damper pulls with ``f = c z'``). The
hybrid layer removes the linear coefficient and closes the loop with its own law.

Vehicles (:mod:`suspension_ctrl.models.sdof`, :mod:`~suspension_ctrl.models.quarter_car`,
:mod:`~suspension_ctrl.models.half_car`) emit the contract with ``.model()``; a
python-control model or plain matrices become one with
:func:`suspension_ctrl.models.from_control.from_control`. An engine asks for the
contract (:func:`as_model`), never for the type of the vehicle.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl.errors import ParameterError

if TYPE_CHECKING:
    import control

SIGNALS = ("displacement", "velocity")


@dataclass(frozen=True)
class RoadInput:
    """One road input of a model: the road under wheel ``wheel``.

    Parameters
    ----------
    wheel : int
        Index of the wheel in :attr:`Model.wheel_positions`, >= 0.
    signal : str
        ``"displacement"`` (the road height ``y`` [m]) or ``"velocity"`` (its rate
        ``y'`` [m/s]).
    """

    wheel: int
    signal: str = "displacement"

    def __post_init__(self) -> None:
        if self.signal not in SIGNALS:
            raise ParameterError(
                f"`signal`: must be 'displacement' or 'velocity', got {self.signal!r}")
        if isinstance(self.wheel, bool) or not isinstance(self.wheel, int | np.integer) or (
                self.wheel < 0):
            raise ParameterError(f"`wheel`: must be an integer >= 0, got {self.wheel!r}")
        object.__setattr__(self, "wheel", int(self.wheel))


@dataclass(frozen=True, eq=False)
class DamperPort:
    """Where a damper sits in a model, for the hybrid layer.

    Parameters
    ----------
    name : str
        Its name (``"suspension"``, ``"front"``, ``"rear"``).
    wheel : int
        The wheel whose passage over the bump switches a damper switched at the bump.
    force : int
        Column of ``B`` and ``D`` through which its tension force ``f`` [N] acts
        (counted over all inputs, so at least the number of road inputs).
    c, d : ndarray
        Shapes ``(2, n)`` and ``(2, m)``: rows giving the relative displacement ``z``
        [m] across the damper (extension positive) and its rate ``z'`` [m/s], as
        ``C x + D u`` over all ``m`` inputs.
    coefficient : float
        The linear coefficient ``c`` [N s/m] included in the model's matrices
        (``f = c z'``), >= 0.
    sprung_velocity : tuple of ndarray, optional
        ``(c_row, d_row)``, shapes ``(n,)`` and ``(m,)``: the absolute vertical velocity
        [m/s] of the damper's sprung (body) end as ``c_row x + d_row u``; its unsprung end
        moves at that velocity minus ``z'``. What a semi-active law measures (skyhook's
        body velocity, groundhook's wheel velocity); ``None`` when the model does not
        say.
    """

    name: str
    wheel: int
    force: int
    c: np.ndarray
    d: np.ndarray
    coefficient: float = 0.0
    sprung_velocity: tuple[np.ndarray, np.ndarray] | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "c", np.atleast_2d(np.asarray(self.c, float)))
        object.__setattr__(self, "d", np.atleast_2d(np.asarray(self.d, float)))
        if self.sprung_velocity is not None:
            cr, dr = self.sprung_velocity
            object.__setattr__(self, "sprung_velocity", (np.asarray(cr, float).ravel(),
                                                         np.asarray(dr, float).ravel()))
        coef = float(self.coefficient)
        if not np.isfinite(coef) or coef < 0:
            raise ParameterError(
                f"`coefficient` of damper {self.name!r}: must be >= 0 N s/m, got {coef!r}")
        object.__setattr__(self, "coefficient", coef)


@dataclass(frozen=True, eq=False)
class TyrePort:
    """Where a tyre meets the road, for unilateral contact in the hybrid layer.

    The linear model treats the tyre as a spring (and damper) glued to the road: its
    dynamic force ``kt delta + ct delta'`` [N] (compression positive) acts up on the
    wheel, ``delta = y + c x`` [m] being its dynamic compression under the road height
    ``y`` of its wheel. The road enters the model only through this force, so a unit
    upward force on the wheel acts through the model's road-displacement column of that
    wheel divided by ``kt``. At rest the tyre carries ``static_mass g`` [N]; a tyre that
    pushes but never pulls leaves the road when ``static_mass g + kt delta + ct delta'``
    falls to zero.

    Parameters
    ----------
    name : str
        Its name (``"tyre"``, ``"front_tyre"``...).
    wheel : int
        The wheel whose road it stands on.
    c : array_like, shape (n,)
        ``delta = y + c x``: the compression's dependence on the states [m per state
        unit] (minus the wheel's height).
    stiffness : float
        ``kt`` [N/m], > 0.
    damping : float
        ``ct`` [N s/m], >= 0 (the model's matrices must include it).
    static_mass : float
        The mass the tyre carries at rest [kg], > 0 (its static load over ``g``).
    force_output : str, optional
        The output that is the tyre's dynamic force, if the model has one.
    """

    name: str
    wheel: int
    c: np.ndarray
    stiffness: float
    damping: float = 0.0
    static_mass: float = 0.0
    force_output: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "c", np.asarray(self.c, float).ravel())
        for key, low, strict in (("stiffness", 0.0, True), ("damping", 0.0, False),
                                 ("static_mass", 0.0, True)):
            val = float(getattr(self, key))
            if not np.isfinite(val) or val < low or (strict and val == low):
                rule = "> 0" if strict else ">= 0"
                raise ParameterError(f"`{key}` of tyre {self.name!r}: must be {rule}, got "
                                     f"{getattr(self, key)!r}")
            object.__setattr__(self, key, val)


@dataclass(frozen=True, eq=False)
class Model:
    """A continuous-time linear suspension model with named signals (SI units).

    Parameters
    ----------
    a, b, c, d : array_like
        ``(n, n)``, ``(n, m)``, ``(p, n)``, ``(p, m)`` with ``m = len(inputs) +
        len(dampers)``: the road inputs first, then each damper's force.
    inputs : sequence of RoadInput
        The road inputs, in the order of the first columns of ``b``.
    outputs : sequence of str
        Names of the rows of ``c``.
    wheel_positions : sequence of float
        Distance of each wheel behind the first [m]: ``>= 0``, the first ``0``.
    units : sequence of str, optional
        Unit of each output (default ``""``).
    states : sequence of str, optional
        Names of the states (default ``x0, x1, ...``).
    dampers : sequence of DamperPort, optional
        The dampers the hybrid layer may replace.
    name : str, optional
        A label.
    reference_frequency : float, optional
        The frequency [rad/s] by which normalised results divide (the SDOF's ``wn``,
        the quarter car's ``wn1``); ``None`` when the model has none.
    parameters : dict, optional
        The physical parameters it was built from (for labels and files).
    energy : ndarray, optional
        ``(n, n)`` symmetric positive definite ``P`` of the stored energy ``x^T P x / 2``
        once the road is back to zero, which no dissipative damper force can increase
        (the hybrid layer bounds every later value with it); ``None`` when not known.
    tyres : sequence of TyrePort, optional
        The tyres, for unilateral contact (a wheel that leaves the road).

    Raises
    ------
    ParameterError
        For shapes that do not match, values that are not finite, a wheel position
        that is negative (or a first one that is not 0), an input naming a wheel that
        does not exist, names that repeat, or an ``energy`` that is not a symmetric
        positive definite ``(n, n)`` matrix.
    """

    a: np.ndarray
    b: np.ndarray
    c: np.ndarray
    d: np.ndarray
    inputs: tuple[RoadInput, ...]
    outputs: tuple[str, ...]
    wheel_positions: tuple[float, ...] = (0.0,)
    units: tuple[str, ...] = ()
    states: tuple[str, ...] = ()
    dampers: tuple[DamperPort, ...] = ()
    name: str = "model"
    reference_frequency: float | None = None
    parameters: dict[str, Any] = field(default_factory=dict)
    energy: np.ndarray | None = None
    tyres: tuple[TyrePort, ...] = ()

    def __post_init__(self) -> None:
        mats = {}
        for key in ("a", "b", "c", "d"):
            try:
                arr = np.array(getattr(self, key), dtype=float)
            except (TypeError, ValueError):
                raise ParameterError(f"`{key.upper()}`: must be a matrix of numbers") from None
            if arr.ndim == 1 and key in ("b", "c", "d") and arr.size:
                arr = arr[:, None] if key == "b" else arr[None, :]
            if arr.ndim != 2:
                raise ParameterError(
                    f"`{key.upper()}`: must be a 2-D matrix, got {arr.ndim} dimension(s)")
            if not np.all(np.isfinite(arr)):
                raise ParameterError(f"`{key.upper()}`: every entry must be finite")
            mats[key] = arr
        a, b, c, d = mats["a"], mats["b"], mats["c"], mats["d"]
        n = a.shape[0]
        if a.shape != (n, n) or n == 0:
            raise ParameterError(f"`A`: must be square and not empty, got shape {a.shape}")
        if b.shape[0] != n:
            raise ParameterError(f"`B`: needs {n} rows (one per state of A), got {b.shape[0]}")
        if c.shape[1] != n:
            raise ParameterError(
                f"`C`: needs {n} columns (one per state of A), got {c.shape[1]}")
        if d.shape != (c.shape[0], b.shape[1]):
            raise ParameterError(
                f"`D`: needs shape ({c.shape[0]}, {b.shape[1]}) (outputs of C, inputs of B), "
                f"got {d.shape}")
        inputs = tuple(self.inputs)
        for item in inputs:
            if not isinstance(item, RoadInput):
                raise ParameterError(f"`inputs`: each must be a RoadInput, got {item!r}")
        dampers = tuple(self.dampers)
        m = len(inputs) + len(dampers)
        if not inputs:
            raise ParameterError("`inputs`: the model needs at least one road input")
        if b.shape[1] != m:
            raise ParameterError(
                f"`inputs`: B has {b.shape[1]} column(s) but the model declares "
                f"{len(inputs)} road input(s) and {len(dampers)} damper force(s)")
        pos = tuple(float(x) for x in np.atleast_1d(np.asarray(self.wheel_positions, float)))
        if not pos or not all(np.isfinite(pos)):
            raise ParameterError("`wheel_positions`: needs at least one finite position [m]")
        if pos[0] != 0.0 or any(x < 0 for x in pos):
            raise ParameterError(
                f"`wheel_positions`: must be >= 0 with the first 0 (metres behind the first "
                f"wheel), got {list(pos)}")
        for item in inputs:
            if item.wheel >= len(pos):
                raise ParameterError(
                    f"`inputs`: wheel {item.wheel} has no position ({len(pos)} wheel(s))")
        outputs = tuple(str(o) for o in self.outputs)
        if len(outputs) != c.shape[0]:
            raise ParameterError(
                f"`outputs`: C has {c.shape[0]} row(s) but {len(outputs)} name(s) are given")
        _unique("outputs", outputs)
        units = tuple(self.units) or ("",) * len(outputs)
        if len(units) != len(outputs):
            raise ParameterError(f"`units`: needs one per output ({len(outputs)}), got "
                                 f"{len(units)}")
        states = tuple(self.states) or tuple(f"x{i}" for i in range(n))
        if len(states) != n:
            raise ParameterError(f"`states`: needs one name per state ({n}), got {len(states)}")
        _unique("states", states)
        for port in dampers:
            if not isinstance(port, DamperPort):
                raise ParameterError(f"`dampers`: each must be a DamperPort, got {port!r}")
            if not len(inputs) <= port.force < m:
                raise ParameterError(
                    f"damper {port.name!r}: its force column {port.force} is not one of the "
                    f"force inputs {len(inputs)}..{m - 1}")
            if port.c.shape != (2, n) or port.d.shape != (2, m):
                raise ParameterError(
                    f"damper {port.name!r}: rows must have shapes (2, {n}) and (2, {m}), got "
                    f"{port.c.shape} and {port.d.shape}")
            if not 0 <= port.wheel < len(pos):
                raise ParameterError(f"damper {port.name!r}: wheel {port.wheel} does not exist")
            if port.sprung_velocity is not None and (
                    port.sprung_velocity[0].shape != (n,)
                    or port.sprung_velocity[1].shape != (m,)
                    or not all(np.all(np.isfinite(r)) for r in port.sprung_velocity)):
                raise ParameterError(
                    f"damper {port.name!r}: its sprung end's velocity rows must be finite "
                    f"with shapes ({n},) and ({m},)")
        _unique("dampers", tuple(p.name for p in dampers))
        tyres = tuple(self.tyres)
        for tyre in tyres:
            if not isinstance(tyre, TyrePort):
                raise ParameterError(f"`tyres`: each must be a TyrePort, got {tyre!r}")
            if tyre.c.shape != (n,):
                raise ParameterError(
                    f"tyre {tyre.name!r}: its row c must have {n} entries, got {tyre.c.size}")
            if not any(r.wheel == tyre.wheel and r.signal == "displacement" for r in inputs):
                raise ParameterError(
                    f"tyre {tyre.name!r}: wheel {tyre.wheel} has no road-displacement input "
                    "(the tyre's force acts through it)")
            if tyre.force_output is not None and tyre.force_output not in outputs:
                raise ParameterError(
                    f"tyre {tyre.name!r}: no output {tyre.force_output!r}")
        _unique("tyres", tuple(t.name for t in tyres))
        ref = self.reference_frequency
        if ref is not None:
            ref = float(ref)
            if not (np.isfinite(ref) and ref > 0):
                raise ParameterError(f"`reference_frequency`: must be > 0 rad/s, got {ref!r}")
        energy = None if self.energy is None else _energy_matrix(self.energy, n)
        for key, val in (("a", a), ("b", b), ("c", c), ("d", d)):
            val.setflags(write=False)
            object.__setattr__(self, key, val)
        object.__setattr__(self, "inputs", inputs)
        object.__setattr__(self, "outputs", outputs)
        object.__setattr__(self, "units", units)
        object.__setattr__(self, "states", states)
        object.__setattr__(self, "dampers", dampers)
        object.__setattr__(self, "wheel_positions", pos)
        object.__setattr__(self, "reference_frequency", ref)
        object.__setattr__(self, "parameters", dict(self.parameters))
        object.__setattr__(self, "energy", energy)
        object.__setattr__(self, "tyres", tyres)

    # -- shape ----------------------------------------------------------------------
    @property
    def n_states(self) -> int:
        """Number of states ``n``."""
        return self.a.shape[0]

    @property
    def n_wheels(self) -> int:
        """Number of wheels."""
        return len(self.wheel_positions)

    @property
    def n_road_inputs(self) -> int:
        """Number of road inputs (the first columns of ``B``)."""
        return len(self.inputs)

    def model(self) -> Model:
        """The contract itself (every vehicle has this method)."""
        return self

    def output_index(self, name: str) -> int:
        """Row of output ``name`` in ``C``.

        Raises
        ------
        ParameterError
            For an unknown name, listing the known ones.
        """
        if name not in self.outputs:
            raise ParameterError(
                f"`output`: unknown output {name!r}; choose from {', '.join(self.outputs)}")
        return self.outputs.index(name)

    def unit(self, name: str) -> str:
        """Unit of output ``name``."""
        return self.units[self.output_index(name)]

    def delays(self, speed: float) -> np.ndarray:
        """Time [s] after the first wheel at which each wheel meets a road feature."""
        return np.asarray(self.wheel_positions) / float(speed)

    # -- matrices -------------------------------------------------------------------
    def road_matrices(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B_road, C, D_road)``: the linear model driven by the road alone."""
        k = self.n_road_inputs
        return self.a, self.b[:, :k], self.c, self.d[:, :k]

    def without_dampers(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(A, B, C, D)`` with every damper's linear coefficient taken out.

        The damper forces (the last columns of ``B`` and ``D``) then carry the whole of
        each damper's force; closing ``f = c z'`` gives the model back.
        """
        a, b, c, d = (np.array(x) for x in (self.a, self.b, self.c, self.d))
        for port in self.dampers:
            k = port.coefficient
            if k == 0.0:
                continue
            bf, df = b[:, port.force].copy(), d[:, port.force].copy()
            cv, dv = port.c[1], port.d[1]
            a -= k * np.outer(bf, cv)
            b -= k * np.outer(bf, dv)
            c -= k * np.outer(df, cv)
            d -= k * np.outer(df, dv)
        return a, b, c, d

    def tyre_force_columns(self, tyre: TyrePort) -> tuple[np.ndarray, np.ndarray]:
        """``(b, d)``: how a unit upward force [N] on ``tyre``'s wheel enters the states'
        rates and the outputs (the wheel's road-displacement columns over ``kt``).

        The road's height acts only through the tyre spring's force ``kt y``, so its
        column is ``kt`` times a unit force's; with tyre damping the road's rate acts
        through the damper's ``ct y'`` in a velocity column of its own, which leaves the
        displacement column as it is.
        """
        k = next(i for i, r in enumerate(self.inputs)
                 if r.wheel == tyre.wheel and r.signal == "displacement")
        return self.b[:, k] / tyre.stiffness, self.d[:, k] / tyre.stiffness

    def with_state_outputs(self) -> Model:
        """The same model with its states as the outputs (``C = I``, ``D = 0``)."""
        import dataclasses

        n, m = self.n_states, self.b.shape[1]
        return dataclasses.replace(self, c=np.eye(n), d=np.zeros((n, m)),
                                   outputs=self.states, units=("",) * n)

    def poles(self) -> np.ndarray:
        """Eigenvalues of ``A`` [1/s]."""
        return np.linalg.eigvals(self.a)

    def _stability_margins(self) -> tuple[np.ndarray, np.ndarray]:
        lam = self.poles()
        return lam, lam.real + 1e-12 * np.maximum(np.abs(lam), 1e-300)

    def is_stable(self) -> bool:
        """Every eigenvalue of ``A`` has ``Re < -1e-12 |lambda|`` (the engines' test)."""
        return bool(self._stability_margins()[1].max() < 0)

    def check_stable(self, source: str = "model") -> None:
        """Raise :class:`ParameterError` unless every eigenvalue of ``A`` has ``Re < 0``.

        A real part above ``-1e-12 |lambda|`` counts as zero (rounding of an undamped
        mode), as in the exact engines.

        Parameters
        ----------
        source : str
            What to name in the message (a file, say).
        """
        lam, margin = self._stability_margins()
        worst = lam[np.argmax(margin)]
        if not margin.max() < 0:
            raise ParameterError(
                f"{source}: the model is not stable: A has the eigenvalue {worst:.6g} with "
                "real part >= 0 (every eigenvalue must have a negative real part)")

    def input_names(self) -> list[str]:
        """Names of every input: ``y<i>`` or ``y<i>_dot`` per wheel, then ``f_<damper>``."""
        names = [f"y{r.wheel}" + ("_dot" if r.signal == "velocity" else "")
                 for r in self.inputs]
        return names + [f"f_{p.name}" for p in self.dampers]

    def statespace(self, damper_forces: bool = False) -> control.StateSpace:
        """The model as a ``control.StateSpace`` with named states, inputs and outputs.

        Parameters
        ----------
        damper_forces : bool
            Include the damper force inputs ``f_<damper>`` [N] after the road inputs
            (default: the road inputs only, the model as the linear engines use it).
        """
        import control

        names = self.input_names()
        a, b, c, d = (self.a, self.b, self.c, self.d) if damper_forces else (
            self.road_matrices())
        return control.ss(a, b, c, d, states=list(self.states),
                          inputs=names[:b.shape[1]], outputs=list(self.outputs),
                          name=self.name)

    def __repr__(self) -> str:
        return (f"Model({self.name!r}: {self.n_states} states, {self.n_road_inputs} road "
                f"input(s) on {self.n_wheels} wheel(s), {len(self.outputs)} outputs, "
                f"{len(self.dampers)} damper(s))")


def _energy_matrix(value: object, n: int) -> np.ndarray:
    """``value`` as a read-only symmetric positive definite ``(n, n)`` matrix."""
    try:
        p = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError("`energy`: must be a matrix of numbers") from None
    if p.shape != (n, n):
        raise ParameterError(f"`energy`: must have shape ({n}, {n}) (one row and column per "
                             f"state), got {p.shape}")
    if not np.all(np.isfinite(p)):
        raise ParameterError("`energy`: every entry must be finite")
    if np.max(np.abs(p - p.T)) > 1e-12 * np.max(np.abs(p)):
        raise ParameterError("`energy`: must be symmetric")
    p = 0.5 * (p + p.T)
    try:
        np.linalg.cholesky(p)
    except np.linalg.LinAlgError:
        raise ParameterError("`energy`: must be positive definite") from None
    p.setflags(write=False)
    return p


def _unique(what: str, names: Sequence[str]) -> None:
    seen = set()
    for nm in names:
        if nm in seen:
            raise ParameterError(f"`{what}`: the name {nm!r} is given twice")
        seen.add(nm)


def as_model(obj: object) -> Model:
    """The contract of ``obj``: a :class:`Model`, anything with ``.model()``, or a
    python-control ``StateSpace`` / ``TransferFunction`` with one road input.

    Parameters
    ----------
    obj : object
        The model.

    Returns
    -------
    Model

    Raises
    ------
    ParameterError
        If ``obj`` cannot give a contract.
    """
    if isinstance(obj, Model):
        return obj
    emit = getattr(obj, "model", None)
    if callable(emit):
        out = emit()
        if isinstance(out, Model):
            return out
    mod = type(obj).__module__ or ""
    if mod.startswith("control"):
        from suspension_ctrl.models.from_control import from_control

        return from_control(obj)
    raise ParameterError(
        f"`model`: needs a Model, a vehicle with .model() or a python-control system, got "
        f"{type(obj).__name__}")
