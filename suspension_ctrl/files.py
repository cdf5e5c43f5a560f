"""Model files: a vehicle or a state-space model from MODEL.json (SI units).

:func:`load_model` reads one JSON object in one of these forms (a command-line contract
that other tools rely on; every key shown is required unless marked optional, no other
key is accepted)::

    {"type": "sdof", "mass": m, "stiffness": k, "damping": c}
    {"type": "quarter-car", "sprung_mass": ms, "unsprung_mass": mu,
     "suspension_stiffness": ks, "suspension_damping": cs, "tyre_stiffness": kt,
     "tyre_damping": ct}                                  (tyre_damping optional)
    {"type": "half-car", "sprung_mass": ms, "pitch_inertia": I,
     "front": AXLE, "rear": AXLE}
        AXLE = {"distance": a, "unsprung_mass": mu, "suspension_stiffness": ks,
                "suspension_damping": cs, "tyre_stiffness": kt,
                "tyre_damping": ct}                       (tyre_damping optional)
    {"type": "state-space", "A": [[...]], "B": [[...]], "C": [[...]], "D": [[...]],
     "inputs": [{"wheel": i, "signal": "displacement" | "velocity"}, ...],
     "wheel_positions": [0.0, ...], "outputs": [names],
     "states": [names], "units": [units]}          (states and units optional)

Masses [kg], stiffnesses [N/m], the pitch inertia [kg m^2] and axle distances (centre
of mass to axle [m]) must be > 0, damping coefficients [N s/m] >= 0 (``tyre_damping``, the
tyre's damper in parallel with its spring, is 0 when not given). Matrices are lists
of rows. ``inputs`` name the columns of ``B`` (all road inputs); ``wheel_positions`` are
metres behind the first wheel (>= 0, the first 0); ``outputs`` name the rows of ``C``.

A damper may be given instead of a damping coefficient (``damping`` of the SDOF,
``suspension_damping`` of the quarter car and of each axle)::

    {"linear": c}
    {"jounce-rebound": {"rebound": c_r, "alpha": a}}        c_j = a c_r
    {"switched": {"after": c_a, "alpha": a}}                c_d = a c_a on the bump
    {"piecewise-linear": {"breakpoints": [m/s, ...], "coefficients": [N s/m, ...]}}

in N s/m and m/s (:mod:`suspension_ctrl.hybrid.dampers`). The vehicle is then built with
the damper's *nominal* coefficient: the slope of its force-velocity curve just above
zero velocity in the phase after the bump, that is ``c`` (linear), ``c_r`` (the
rebound coefficient), ``c_a`` (the coefficient after the bump) and, for a piece-wise
linear damper, the coefficient of the region containing zero velocity (on a
breakpoint at zero, the region above it: rebound). The damper objects are returned
beside the vehicle, keyed by damper port (``"suspension"``, or ``"front"`` and
``"rear"`` for the half car).

Every model read from a file must be stable: each eigenvalue of ``A`` (of the vehicle
with its nominal coefficients) must have a negative real part. An undamped vehicle is
therefore refused.

The file is only read. Anything wrong gives one :class:`ParameterError` naming the file
and the key at fault (``front.unsprung_mass``, ``A[1][0]``, ``inputs[2].signal``).
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.contract import SIGNALS, Model, RoadInput

#: The ``type`` of each form of model file.
MODEL_TYPES = ("sdof", "quarter-car", "half-car", "state-space")
#: The forms of damper a file may give instead of a coefficient.
DAMPER_FORMS = ("linear", "jounce-rebound", "switched", "piecewise-linear")

_AXLE_KEYS = ("distance", "unsprung_mass", "suspension_stiffness", "suspension_damping",
              "tyre_stiffness")
#: Keys a quarter car or an axle may give (the tyre's damper [N s/m], default 0).
_TYRE_OPTIONAL = ("tyre_damping",)


@dataclass(frozen=True, eq=False)
class ModelFile:
    """What :func:`load_model` read.

    Attributes
    ----------
    vehicle : SDOF, QuarterCar, HalfCar or Model
        The vehicle (with its nominal damping coefficients), or the :class:`Model` of a
        state-space file.
    model : Model
        Its model contract.
    dampers : dict
        Damper port name -> hybrid damper (:mod:`suspension_ctrl.hybrid.dampers`) for
        every damper the file gives as an object; empty when each is a plain number.
    path : Path
        The file.
    linear : bool
        ``True`` when no damper is nonlinear (each is a number or ``{"linear": c}``).
    """

    vehicle: Any
    model: Model
    dampers: dict[str, Any] = field(default_factory=dict)
    path: Path = Path("MODEL.json")
    linear: bool = True


class _Reader:
    """Checks on the values of one file; every error names the file and the key."""

    def __init__(self, path: Path) -> None:
        self.path = path

    def error(self, key: str, problem: str) -> ParameterError:
        where = f"`{key}`: " if key else ""
        return ParameterError(f"{self.path}: {where}{problem}")

    # -- structure ------------------------------------------------------------------
    def keys(self, obj: object, parent: str, required: tuple[str, ...],
             optional: tuple[str, ...] = ()) -> dict[str, Any]:
        if not isinstance(obj, dict):
            raise self.error(parent, f"must be a JSON object, got {_kind(obj)}")
        for key in required:
            if key not in obj:
                raise self.error(_join(parent, key), "missing (required key)")
        allowed = required + optional
        for key in obj:
            if key not in allowed:
                raise self.error(_join(parent, key),
                                 f"unknown key; the keys here are {', '.join(allowed)}")
        return obj

    # -- values ---------------------------------------------------------------------
    def number(self, key: str, value: object) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise self.error(key, f"must be a number, got {_kind(value)}")
        try:
            x = float(value)
        except OverflowError:
            x = math.inf
        if not math.isfinite(x) or abs(x) > _LARGEST:
            shown = value if isinstance(value, float) else f"{str(value)[:12]}... "
            raise self.error(key, f"must be a finite number below {_LARGEST:g} in "
                             f"magnitude, got {shown}")
        return x

    def positive(self, key: str, value: object, unit: str) -> float:
        x = self.number(key, value)
        if not x > 0:
            raise self.error(key, f"must be > 0 {unit}, got {value!r}")
        return x

    def nonnegative(self, key: str, value: object, unit: str) -> float:
        x = self.number(key, value)
        if not x >= 0:
            raise self.error(key, f"must be >= 0 {unit}, got {value!r}")
        return x

    def numbers(self, key: str, value: object) -> list[float]:
        if not isinstance(value, list):
            raise self.error(key, f"must be a list of numbers, got {_kind(value)}")
        return [self.number(f"{key}[{i}]", x) for i, x in enumerate(value)]

    def names(self, key: str, value: object, count: int, what: str,
              identifiers: bool = True) -> list[str]:
        if not isinstance(value, list):
            raise self.error(key, f"must be a list of strings, got {_kind(value)}")
        for i, x in enumerate(value):
            if not isinstance(x, str):
                raise self.error(f"{key}[{i}]", f"must be a string, got {_kind(x)}")
        if len(value) != count:
            raise self.error(key, f"needs {count} name(s) ({what}), got {len(value)}")
        for i, x in enumerate(value):
            if identifiers and not _NAME.fullmatch(x):
                raise self.error(f"{key}[{i}]", f"must be a name of letters, digits and "
                                 f"underscores, not starting with a digit, got {x!r}")
        return list(value)

    def matrix(self, key: str, value: object) -> np.ndarray:
        if not isinstance(value, list) or not value:
            raise self.error(key, f"must be a non-empty list of rows, got {_kind(value)}")
        rows = []
        for i, row in enumerate(value):
            if not isinstance(row, list) or not row:
                raise self.error(f"{key}[{i}]",
                                 f"must be a non-empty list of numbers (a row), got {_kind(row)}")
            rows.append([self.number(f"{key}[{i}][{j}]", x) for j, x in enumerate(row)])
        if len({len(r) for r in rows}) > 1:
            lengths = [len(r) for r in rows]
            raise self.error(key, f"rows must all have the same length, got lengths {lengths}")
        return np.array(rows, dtype=float)

    # -- dampers --------------------------------------------------------------------
    def damper(self, key: str, value: object) -> tuple[float, object | None]:
        """Nominal coefficient [N s/m] and the hybrid damper (``None`` for a number)."""
        from suspension_ctrl.hybrid import dampers as hd

        if not isinstance(value, dict):
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise self.error(
                    key, f"must be a number [N s/m] or a damper object ({_forms()}), got "
                    f"{_kind(value)}")
            return self.nonnegative(key, value, "N s/m"), None
        if len(value) != 1 or next(iter(value)) not in DAMPER_FORMS:
            names = ", ".join(map(repr, value)) or "no key"
            raise self.error(key, f"a damper object has exactly one key, one of {_forms()}; "
                                  f"got {names}")
        form, spec = next(iter(value.items()))
        sub = _join(key, form)
        try:
            if form == "linear":
                c = self.nonnegative(sub, spec, "N s/m")
                return c, hd.LinearDamper(c)
            if form == "jounce-rebound":
                self.keys(spec, sub, ("rebound", "alpha"))
                c = self.nonnegative(f"{sub}.rebound", spec["rebound"], "N s/m")
                a = self.nonnegative(f"{sub}.alpha", spec["alpha"], "(c_jounce / c_rebound)")
                return c, hd.JounceRebound(c, a)
            if form == "switched":
                self.keys(spec, sub, ("after", "alpha"))
                c = self.nonnegative(f"{sub}.after", spec["after"], "N s/m")
                a = self.nonnegative(f"{sub}.alpha", spec["alpha"], "(c_during / c_after)")
                return c, hd.SwitchedAtBump(c, a)
            self.keys(spec, sub, ("breakpoints", "coefficients"))
            b = self.numbers(f"{sub}.breakpoints", spec["breakpoints"])
            cs = self.numbers(f"{sub}.coefficients", spec["coefficients"])
            for i, x in enumerate(cs):
                self.nonnegative(f"{sub}.coefficients[{i}]", x, "N s/m")
            damper = hd.PiecewiseLinearDamper(tuple(b), tuple(cs))
        except ParameterError as exc:
            if str(exc).startswith(f"{self.path}: "):
                raise
            raise self.error(sub, str(exc)) from None
        # the region holding zero velocity (on a breakpoint at zero, the one above)
        k = int(np.searchsorted(np.asarray(damper.breakpoints), 0.0, side="right"))
        return damper.coefficients[k], damper


def _join(parent: str, key: str) -> str:
    return f"{parent}.{key}" if parent else key


def _forms() -> str:
    return ", ".join(f"{{{f!r}: ...}}" for f in DAMPER_FORMS).replace("'", '"')


def _kind(value: object) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return f"the boolean {json.dumps(value)}"
    if isinstance(value, dict):
        return "an object"
    if isinstance(value, list):
        return "a list"
    if isinstance(value, str):
        return f"the string {value!r}"
    return repr(value)


def _no_duplicates(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _DuplicateKey(key)
        out[key] = value
    return out


class _DuplicateKey(Exception):
    pass


def _read(path: Path) -> object:
    if path.is_dir():
        raise ParameterError(f"{path}: is a directory, not a model file (a MODEL.json)")
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ParameterError(f"{path}: no such model file") from None
    except OSError as exc:
        raise ParameterError(f"{path}: cannot read the model file ({exc.strerror})") from None
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise ParameterError(
            f"{path}: not a JSON model file: not UTF-8 text (byte {exc.start})") from None
    try:
        # NaN and Infinity become floats, which the number checks refuse by key
        return json.loads(text, object_pairs_hook=_no_duplicates, parse_constant=float)
    except json.JSONDecodeError as exc:
        raise ParameterError(
            f"{path}: not valid JSON: {exc.msg} at line {exc.lineno}, column {exc.colno}"
        ) from None
    except _DuplicateKey as exc:
        raise ParameterError(
            f"{path}: `{exc.args[0]}`: the key is given twice in one object") from None


#: A name of an output or a state (it becomes a JSON key and a CSV column).
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")

#: Largest magnitude a number in a model file may have (products of a few parameters
#: must stay finite).
_LARGEST = 1e100

#: The key of each damper port's coefficient in a vehicle file.
_DAMPING_KEYS = {("sdof", "suspension"): "damping",
                 ("quarter-car", "suspension"): "suspension_damping",
                 ("half-car", "front"): "front.suspension_damping",
                 ("half-car", "rear"): "rear.suspension_damping"}


def _check_damped(r: _Reader, kind: str, model: Model) -> None:
    """A vehicle whose model is not stable because a damper's (nominal) coefficient is
    zero: name that key."""
    if model.is_stable():
        return
    for port in model.dampers:
        if port.coefficient == 0.0:
            key = _DAMPING_KEYS.get((kind, port.name), port.name)
            raise r.error(key, "0 N s/m leaves the model undamped: every eigenvalue of A "
                          "must have a negative real part (a damper form's nominal "
                          "coefficient counts here)")


def load_model(path: str | Path) -> ModelFile:
    """Read a model file (MODEL.json, SI units): forms in the module docstring.

    Parameters
    ----------
    path : str or Path
        The file. It is only read.

    Returns
    -------
    ModelFile
        The vehicle (or the state-space :class:`Model`), its model contract, the
        nonlinear dampers by port, the path and whether every damper is linear.

    Raises
    ------
    ParameterError
        For a missing file or a directory, a file that is not JSON (with the line and
        column) or not an object, an unknown or missing ``type``, a missing or unknown
        key, a value that is not a number, a mass, stiffness, inertia or distance that
        is not > 0, a negative damping, matrices whose shapes do not match, inputs,
        wheel positions or outputs that do not match the matrices, or an unstable model
        (naming the eigenvalue). The message names the file and the key at fault.

    Examples
    --------
    A file ``car.json`` holding ``{"type": "quarter-car", "sprung_mass": 250,
    "unsprung_mass": 35, "suspension_stiffness": 16000, "suspension_damping":
    {"jounce-rebound": {"rebound": 1500, "alpha": 0.5}}, "tyre_stiffness": 160000}``
    gives ``load_model("car.json").dampers == {"suspension": JounceRebound(1500.0,
    0.5)}`` and a quarter car with ``suspension_damping == 1500.0``.
    """
    path = Path(path)
    obj = _read(path)
    r = _Reader(path)
    if not isinstance(obj, dict):
        raise r.error("", f"not a model: the file must hold one JSON object, got {_kind(obj)}")
    if "type" not in obj:
        raise r.error("type", f"missing: one of {', '.join(MODEL_TYPES)}")
    kind = obj["type"]
    if kind not in MODEL_TYPES:
        raise r.error("type", f"unknown model type {kind!r}; one of {', '.join(MODEL_TYPES)}")
    build = {"sdof": _sdof, "quarter-car": _quarter_car, "half-car": _half_car,
             "state-space": _state_space}[kind]
    try:
        vehicle, model, dampers = build(r, obj)
        if kind != "state-space":
            _check_damped(r, kind, model)
        model.check_stable(f"{path}: `A`" if kind == "state-space" else str(path))
    except ParameterError as exc:
        if str(exc).startswith(f"{path}: "):
            raise
        raise r.error("", str(exc)) from None
    from suspension_ctrl.hybrid.dampers import LinearDamper

    linear = all(isinstance(d, LinearDamper) for d in dampers.values())
    return ModelFile(vehicle, model, dampers, path, linear)


def _sdof(r: _Reader, obj: dict) -> tuple[Any, Model, dict]:
    from suspension_ctrl.models.sdof import SDOF

    r.keys(obj, "", ("type", "mass", "stiffness", "damping"))
    m = r.positive("mass", obj["mass"], "kg")
    k = r.positive("stiffness", obj["stiffness"], "N/m")
    c, damper = r.damper("damping", obj["damping"])
    vehicle = SDOF.from_physical(m, k, c)
    return vehicle, vehicle.model(), {} if damper is None else {"suspension": damper}


def _quarter_car(r: _Reader, obj: dict) -> tuple[Any, Model, dict]:
    from suspension_ctrl.models.quarter_car import QuarterCar

    r.keys(obj, "", ("type", "sprung_mass", "unsprung_mass", "suspension_stiffness",
                     "suspension_damping", "tyre_stiffness"), _TYRE_OPTIONAL)
    ms = r.positive("sprung_mass", obj["sprung_mass"], "kg")
    mu = r.positive("unsprung_mass", obj["unsprung_mass"], "kg")
    ks = r.positive("suspension_stiffness", obj["suspension_stiffness"], "N/m")
    cs, damper = r.damper("suspension_damping", obj["suspension_damping"])
    kt = r.positive("tyre_stiffness", obj["tyre_stiffness"], "N/m")
    ct = r.nonnegative("tyre_damping", obj.get("tyre_damping", 0.0), "N s/m")
    vehicle = QuarterCar(ms, mu, ks, cs, kt, ct)
    return vehicle, vehicle.model(), {} if damper is None else {"suspension": damper}


def _half_car(r: _Reader, obj: dict) -> tuple[Any, Model, dict]:
    r.keys(obj, "", ("type", "sprung_mass", "pitch_inertia", "front", "rear"))
    ms = r.positive("sprung_mass", obj["sprung_mass"], "kg")
    inertia = r.positive("pitch_inertia", obj["pitch_inertia"], "kg m^2")
    axles, dampers = {}, {}
    for side in ("front", "rear"):
        spec = r.keys(obj[side], side, _AXLE_KEYS, _TYRE_OPTIONAL)
        cs, damper = r.damper(f"{side}.suspension_damping", spec["suspension_damping"])
        axles[side] = (
            r.positive(f"{side}.distance", spec["distance"], "m (centre of mass to axle)"),
            r.positive(f"{side}.unsprung_mass", spec["unsprung_mass"], "kg"),
            r.positive(f"{side}.suspension_stiffness", spec["suspension_stiffness"], "N/m"),
            cs,
            r.positive(f"{side}.tyre_stiffness", spec["tyre_stiffness"], "N/m"),
            r.nonnegative(f"{side}.tyre_damping", spec.get("tyre_damping", 0.0), "N s/m"),
        )
        if damper is not None:
            dampers[side] = damper
    from suspension_ctrl.models.half_car import Axle, HalfCar

    vehicle = HalfCar(ms, inertia, front=Axle(*axles["front"]), rear=Axle(*axles["rear"]))
    return vehicle, vehicle.model(), dampers


def _state_space(r: _Reader, obj: dict) -> tuple[Any, Model, dict]:
    from suspension_ctrl.models.from_control import from_control

    r.keys(obj, "", ("type", "A", "B", "C", "D", "inputs", "wheel_positions", "outputs"),
           ("states", "units"))
    a, b, c, d = (r.matrix(key, obj[key]) for key in ("A", "B", "C", "D"))
    n = a.shape[0]
    if a.shape != (n, n):
        raise r.error("A", f"must be square, got {a.shape[0]} x {a.shape[1]}")
    if b.shape[0] != n:
        raise r.error("B", f"needs {n} rows (one per state of A), got {b.shape[0]}")
    if c.shape[1] != n:
        raise r.error("C", f"needs {n} columns (one per state of A), got {c.shape[1]}")
    p, m = c.shape[0], b.shape[1]
    if d.shape != (p, m):
        raise r.error("D", f"needs shape {p} x {m} (rows of C x columns of B), got "
                           f"{d.shape[0]} x {d.shape[1]}")
    spec = obj["inputs"]
    if not isinstance(spec, list):
        raise r.error("inputs", f"must be a list of road inputs, got {_kind(spec)}")
    if len(spec) != m:
        raise r.error("inputs", f"B has {m} column(s), so {m} road input(s) are needed, got "
                                f"{len(spec)}")
    inputs = []
    for k, item in enumerate(spec):
        r.keys(item, f"inputs[{k}]", ("wheel", "signal"))
        wheel = item["wheel"]
        if isinstance(wheel, bool) or not isinstance(wheel, int) or wheel < 0:
            raise r.error(f"inputs[{k}].wheel", f"must be an integer >= 0, got {_kind(wheel)}")
        if item["signal"] not in SIGNALS:
            raise r.error(f"inputs[{k}].signal", f"must be 'displacement' or 'velocity', got "
                                                 f"{_kind(item['signal'])}")
        inputs.append(RoadInput(wheel, item["signal"]))
    pos = r.numbers("wheel_positions", obj["wheel_positions"])
    if not pos:
        raise r.error("wheel_positions", "needs at least one position (the first 0)")
    for i, x in enumerate(pos):
        if x < 0:
            raise r.error(f"wheel_positions[{i}]", f"must be >= 0 m (behind the first wheel), "
                                                   f"got {x:g}")
    if pos[0] != 0:
        raise r.error("wheel_positions[0]", f"must be 0 (the first wheel), got {pos[0]:g}")
    for k, item in enumerate(inputs):
        if item.wheel >= len(pos):
            raise r.error(f"inputs[{k}].wheel", f"wheel {item.wheel} has no position "
                                                f"(wheel_positions has {len(pos)})")
    outputs = r.names("outputs", obj["outputs"], p, "one per row of C")
    if len(set(outputs)) != len(outputs):
        twice = next(o for o in outputs if outputs.count(o) > 1)
        raise r.error("outputs", f"the name {twice!r} is given twice")
    states = r.names("states", obj["states"], n, "one per state of A") if "states" in obj \
        else None
    if states is not None and len(set(states)) != len(states):
        twice = next(o for o in states if states.count(o) > 1)
        raise r.error("states", f"the name {twice!r} is given twice")
    units = r.names("units", obj["units"], p, "one per output",
                    identifiers=False) if "units" in obj else None
    model = from_control((a, b, c, d), inputs=inputs, wheel_positions=pos, outputs=outputs,
                         units=units, states=states, name=r.path.stem, check_stable=False)
    return model, model, {}
