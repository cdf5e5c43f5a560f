"""The model contract from a python-control system or from plain matrices.

:func:`from_control` turns a continuous-time ``control.StateSpace``, a
``control.TransferFunction`` or a tuple ``(A, B, C, D)`` (SI units) into a
:class:`~suspension_ctrl.models.contract.Model`.

The road inputs (the first columns of ``B``) are named by the system's input labels
unless ``inputs`` is given::

    y,  y_dot         the road's displacement [m] / velocity [m/s] under wheel 0
    y<i>, y<i>_dot    the same under wheel i (y0, y0_dot, y1, y1_dot, ...)

python-control's default label of a system with a single input (``u[0]``), and a
tuple of matrices with a single input, are taken as the road displacement under wheel
0. Any other label is refused, naming it and the convention. The columns after the road
inputs are the forces of ``dampers``, in order.

python-control is imported inside the function (it imports matplotlib).
"""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.contract import DamperPort, Model, RoadInput

#: The input-label convention, for messages.
CONVENTION = ("'y' / 'y_dot' (road displacement [m] / velocity [m/s] under wheel 0) or "
              "'y<i>' / 'y<i>_dot' under wheel i, e.g. 'y0', 'y0_dot', 'y1'")

_LABEL = re.compile(r"y(\d*)(_dot)?")
_DEFAULT_LABEL = re.compile(r"u\[\d+\]")


def road_input_from_label(label: str) -> RoadInput:
    """The :class:`RoadInput` an input label names by the convention (module docstring).

    Raises
    ------
    ParameterError
        If ``label`` follows no convention (the message names it and the convention).
    """
    match = _LABEL.fullmatch(str(label))
    if match is None:
        raise ParameterError(
            f"`inputs`: the input label {label!r} names no road input; label the road "
            f"inputs {CONVENTION}, or pass `inputs` explicitly")
    wheel = int(match.group(1)) if match.group(1) else 0
    return RoadInput(wheel, "velocity" if match.group(2) else "displacement")


def _road_input(item: object, k: int) -> RoadInput:
    if isinstance(item, RoadInput):
        return item
    if isinstance(item, Mapping):
        extra = set(item) - {"wheel", "signal"}
        if extra:
            raise ParameterError(
                f"`inputs[{k}]`: unknown key(s) {', '.join(map(repr, sorted(extra)))}; "
                "an input is {'wheel': i, 'signal': 'displacement' | 'velocity'}")
        if "wheel" not in item:
            raise ParameterError(f"`inputs[{k}]`: missing key 'wheel' in {dict(item)!r}")
        try:
            return RoadInput(item["wheel"], item.get("signal", "displacement"))
        except ParameterError as exc:
            raise ParameterError(f"`inputs[{k}]`: {exc}") from None
    raise ParameterError(
        f"`inputs[{k}]`: must be a RoadInput or a dict {{'wheel': i, 'signal': ...}}, got "
        f"{item!r}")


def _matrices(system: object) -> tuple[tuple[np.ndarray, ...], dict[str, Any]]:
    """``(A, B, C, D)`` and the labels (``inputs``, ``outputs``, ``states``, ``name``)."""
    mod = type(system).__module__ or ""
    if isinstance(system, tuple | list) and not mod.startswith("control"):
        if len(system) != 4:
            raise ParameterError(
                f"`system`: a tuple of matrices must be (A, B, C, D), got {len(system)} item(s)")
        mats = []
        for key, value in zip("ABCD", system, strict=True):
            try:
                arr = np.array(value, dtype=float)
            except (TypeError, ValueError):
                raise ParameterError(f"`{key}`: must be a matrix of numbers") from None
            mats.append(arr)
        a, b, c, d = mats
        if b.ndim == 1 and b.size and a.ndim == 2 and b.size == a.shape[0]:
            b = b[:, None]  # a single input given as a column
        m = b.shape[1] if b.ndim == 2 else 0
        return (a, b, c, d), {"inputs": [f"u[{j}]" for j in range(m)], "outputs": None,
                              "states": None, "name": None}
    import control

    if isinstance(system, control.TransferFunction):
        if system.isdtime(strict=True):
            raise ParameterError(
                f"`system`: must be continuous-time, got a discrete-time transfer function "
                f"(dt={system.dt!r})")
        try:
            system = control.ss(system)
        except control.ControlMIMONotImplemented as exc:
            raise ParameterError(
                f"`system`: this transfer function cannot become a state-space model here "
                f"({exc}); convert each input-output pair or give a StateSpace") from None
    if not isinstance(system, control.StateSpace):
        raise ParameterError(
            "`system`: needs a control.StateSpace, a control.TransferFunction or a tuple "
            f"(A, B, C, D), got {type(system).__name__}")
    if system.isdtime(strict=True):
        raise ParameterError(
            f"`system`: must be continuous-time, got a discrete-time system (dt={system.dt!r})")
    mats = tuple(np.array(x, dtype=float) for x in (system.A, system.B, system.C, system.D))
    return mats, {"inputs": list(system.input_labels), "outputs": list(system.output_labels),
                  "states": list(system.state_labels), "name": system.name}


def from_control(
    system: object,
    *,
    inputs: Sequence[RoadInput | Mapping[str, Any]] | None = None,
    wheel_positions: Sequence[float] | None = None,
    outputs: Sequence[str] | None = None,
    units: Sequence[str] | None = None,
    states: Sequence[str] | None = None,
    dampers: Sequence[DamperPort] = (),
    name: str | None = None,
    check_stable: bool = True,
) -> Model:
    """The model contract of a continuous-time linear system (SI units).

    Parameters
    ----------
    system : control.StateSpace, control.TransferFunction or tuple
        The system, or its matrices ``(A, B, C, D)`` as array-likes. A transfer function
        becomes a state-space model with ``control.ss`` (the same transfer function; its
        states are those of the realisation python-control chooses). Discrete-time
        systems are refused; a python-control system whose time base is unspecified
        (``dt=None``) is taken as continuous.
    inputs : sequence of RoadInput or dict, optional
        The road inputs, one per column of ``B`` before the damper forces; each a
        :class:`RoadInput` or ``{"wheel": i, "signal": "displacement" | "velocity"}``.
        By default they are read from the input labels (module docstring).
    wheel_positions : sequence of float, optional
        Distance of each wheel behind the first [m] (``>= 0``, the first ``0``). Default
        ``(0.0,)``; required when the inputs name a wheel other than wheel 0.
    outputs : sequence of str, optional
        Names of the outputs (rows of ``C``); default the system's output labels
        (``q0, q1, ...`` for plain matrices).
    units : sequence of str, optional
        Unit of each output (default ``""``).
    states : sequence of str, optional
        Names of the states; default the system's state labels (``x0, x1, ...`` for
        plain matrices).
    dampers : sequence of DamperPort, optional
        Dampers whose force columns follow the road inputs in ``B`` and ``D``.
    name : str, optional
        A label; default the system's name (``"model"`` for plain matrices).
    check_stable : bool
        Refuse a model with an eigenvalue of ``A`` whose real part is not negative
        (default ``True``).

    Returns
    -------
    Model

    Raises
    ------
    ParameterError
        For a system that is not one of the above or is discrete-time, an input label
        that follows no convention, inputs that do not match the columns of ``B``, a
        missing ``wheel_positions`` for several wheels, shapes or names that do not
        match, or (with ``check_stable``) an unstable model.

    Examples
    --------
    >>> import control
    >>> sys = control.ss([[-1.0]], [[1.0, 0.5]], [[1.0]], [[0.0, 0.0]],
    ...                  inputs=["y0", "y1"], outputs=["heave"])
    >>> from_control(sys, wheel_positions=[0.0, 2.5]).inputs
    (RoadInput(wheel=0, signal='displacement'), RoadInput(wheel=1, signal='displacement'))
    """
    (a, b, c, d), labels = _matrices(system)
    dampers = tuple(dampers)
    n_cols = b.shape[1] if b.ndim == 2 else 0
    n_road = n_cols - len(dampers)
    if inputs is not None:
        if isinstance(inputs, str | bytes | Mapping | RoadInput):
            raise ParameterError(f"`inputs`: must be a list of road inputs, got {inputs!r}")
        road = tuple(_road_input(item, k) for k, item in enumerate(inputs))
        if len(road) != n_road:
            raise ParameterError(
                f"`inputs`: B has {n_cols} column(s) ({len(dampers)} damper force(s)), so "
                f"{n_road} road input(s) are needed, got {len(road)}")
    else:
        names = labels["inputs"][:max(n_road, 0)]
        if len(names) == 1 and _DEFAULT_LABEL.fullmatch(names[0]):
            road = (RoadInput(0, "displacement"),)
        else:
            for label in names:
                if _DEFAULT_LABEL.fullmatch(label):
                    raise ParameterError(
                        f"`inputs`: the input label {label!r} is python-control's default, "
                        f"which names a road input only when there is one input; label the "
                        f"{n_road} road inputs {CONVENTION}, or pass `inputs` explicitly")
            road = tuple(road_input_from_label(label) for label in names)
    if wheel_positions is None:
        wheels = sorted({r.wheel for r in road} | {p.wheel for p in dampers})
        if wheels and wheels[-1] > 0:
            raise ParameterError(
                f"`wheel_positions`: required, since the inputs name wheels "
                f"{', '.join(map(str, wheels))} (give each wheel's distance behind the "
                "first [m], the first 0)")
        wheel_positions = (0.0,)
    if outputs is None:
        outputs = labels["outputs"]
        if outputs is None:
            outputs = [f"q{j}" for j in range(c.shape[0] if c.ndim == 2 else 0)]
    if states is None:
        states = labels["states"] or ()
    if name is None:
        name = labels["name"] or "model"
    if isinstance(outputs, str):
        raise ParameterError(f"`outputs`: must be a list of names, got {outputs!r}")
    model = Model(a, b, c, d, inputs=road, outputs=tuple(outputs),
                  wheel_positions=wheel_positions, units=tuple(units or ()),
                  states=tuple(states), dampers=dampers, name=str(name))
    if check_stable:
        model.check_stable(f"`system` {model.name!r}")
    return model
