"""Physical models with switching dampers, and bi-state shock response spectra.

:func:`bump_response` takes any model contract
(:class:`~suspension_ctrl.models.contract.Model`, or a vehicle with ``.model()``: the
SDOF, the quarter car, the half car) with one damper per damper port in SI units (N s/m,
m/s, N) and returns the exact response in SI units (time in seconds from the first wheel
reaching the bump). The hybrid plant is built from the contract alone: the bare matrices
of ``without_dampers()``, each port's force column and its relative velocity row, each
wheel's road input delayed by its position (:func:`~suspension_ctrl.hybrid.plants.contract_plant`).

:func:`bistate_spectrum` sweeps the normalised SDOF or quarter car over frequency
ratio, damping level and damper ratio ``alpha`` for the reference study's bi-state
dampers, normalised by the linear system's ``wn`` (``wn1`` for the quarter car).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np

from suspension_ctrl import sweep
from suspension_ctrl import validation as v
from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.errors import ParameterError
from suspension_ctrl.hybrid.control import gate_law
from suspension_ctrl.hybrid.dampers import (
    Damper,
    ForceLaw,
    JounceRebound,
    LinearDamper,
    SwitchedAtBump,
)
from suspension_ctrl.hybrid.integrate import (
    MAX_DAMPING_RATIO,
    RATIO_RANGE,
    HybridResponse,
    build_response,
    run_exact,
    simulate,
    without_null_edges,
)
from suspension_ctrl.hybrid.numerical import SampledHybridResponse
from suspension_ctrl.hybrid.plants import (
    check_energy,
    contract_plant,
    lossless_energy,
    one_damper_plant,
    quarter_car_plant,
    sdof_plant,
    unilateral_plant,
)
from suspension_ctrl.hybrid.segments import ramp_phases
from suspension_ctrl.models.contract import Model, as_model
from suspension_ctrl.roads.profiles import VersedSineBump

if TYPE_CHECKING:
    from suspension_ctrl.analysis.spectra import ShockSpectrum
    from suspension_ctrl.roads.profiles import SampledProfile, TrapezoidBump


#: Damper kinds of :func:`bistate_spectrum` (and the command line's ``--damper``).
DAMPER_KINDS = ("linear", "jounce-rebound", "switched")
#: Tyre contact models of :func:`bump_response`.
CONTACTS = ("bilateral", "unilateral")


def _output_rows(model: Model) -> tuple[tuple[str, ...], tuple]:
    """Names of a contract run's outputs and the rows to add to the model's.

    The model's outputs, then each damper's force ``<port>_damper_force`` [N].
    """
    ports = [p.name for p in model.dampers]
    extra: list[tuple] = []
    for i, port in enumerate(ports):
        row = np.zeros(len(ports))
        row[i] = 1.0
        extra.append((f"{port}_damper_force", None, None, row))
    return (*model.outputs, *(e[0] for e in extra)), tuple(extra)


def _port_dampers(model: Model, dampers: object) -> list[Damper]:
    """One damper per port of ``model``: those named, the others linear at their own
    coefficient."""
    ports = model.dampers
    if isinstance(dampers, dict):
        names = [p.name for p in ports]
        unknown = [k for k in dampers if k not in names]
        if unknown:
            raise ParameterError(
                f"`dampers`: the model has no damper port {unknown[0]!r}; its ports are "
                f"{', '.join(map(repr, names)) or 'none'}")
        chosen = [dampers.get(p.name, LinearDamper(p.coefficient)) for p in ports]
    else:
        if len(ports) != 1:
            raise ParameterError(
                f"`dampers`: the model has {len(ports)} damper ports "
                f"({', '.join(p.name for p in ports)}); give a dict {{port name: damper}}")
        chosen = [dampers]
    for p, dmp in zip(ports, chosen, strict=True):
        if not isinstance(dmp, ForceLaw) and not hasattr(dmp, "characteristic"):
            raise ParameterError(f"`dampers`: port {p.name!r}: not a damper description, "
                                 f"got {dmp!r}")
    return chosen


def _with_gates(cp, plant, model: Model, chosen: list) -> tuple[object, dict]:
    """``plant`` with a gate slot for each signal a control law measures, and for each
    controlled port (by index) its gates ``[(slot, signal), ...]``.

    A gate's variable is the measured velocity over ``frequency hb`` (the sprung end's
    velocity from the port's :attr:`~suspension_ctrl.models.contract.DamperPort.
    sprung_velocity`, the unsprung end's that minus ``z'``); it exerts no force.
    """
    import dataclasses

    from suspension_ctrl.hybrid.control import OnOffLaw

    wanted = [(i, dmp) for i, dmp in enumerate(chosen) if isinstance(dmp, OnOffLaw)]
    if not wanted:
        return plant, {}
    wref = cp.frequency
    t = np.asarray(cp.balance, float)
    k = model.n_road_inputs
    su = cp.input_scale
    rows, hrows, names, wheels, gates = [], [], [], [], {}
    for i, law in wanted:
        port = model.dampers[i]
        if port.sprung_velocity is None:
            raise ParameterError(
                f"`dampers`: port {port.name!r} of {model.name!r} does not give its sprung "
                f"end's velocity (DamperPort.sprung_velocity); the {law.kind} law cannot "
                "measure it")
        cr, dr = port.sprung_velocity
        if np.any(dr[k:]):
            raise ParameterError(f"`dampers`: port {port.name!r}: its sprung end's velocity "
                                 "depends on a damper force (an algebraic loop)")
        if "wheel" in law.signals and not model.tyres:
            raise ParameterError(
                f"`dampers`: the {law.kind} law measures the wheel, and {model.name!r} has "
                "none (on the SDOF the base moves with the road: groundhook is not "
                "defined)")
        gates[i] = []
        for signal in law.signals:
            c_row = cr if signal == "body" else cr - port.c[1]
            d_row = dr[:k] if signal == "body" else dr[:k] - port.d[1][:k]
            gates[i].append((plant.n_ports + len(rows), signal))
            rows.append(c_row * t / wref)
            hrows.append(d_row * su / wref)
            names.append(f"{port.name}_{signal}_gate")
            wheels.append(port.wheel)
    nslot = len(rows)
    plant = dataclasses.replace(
        plant, bf=np.hstack([plant.bf, np.zeros((plant.n, nslot))]),
        g=np.vstack([plant.g, np.array(rows)]), h=np.vstack([plant.h, np.array(hrows)]),
        cf=np.hstack([plant.cf, np.zeros((plant.c.shape[0], nslot))]),
        ports=(*plant.ports, *names), port_wheels=(*plant.port_wheels, *wheels))
    return plant, gates


def _energy(model: Model, plant) -> np.ndarray:
    """The energy matrix of ``plant``: the one given (checked), or one found from the bare
    dynamics (see :func:`bump_response`)."""
    if plant.energy is not None:
        check_energy(plant)
        return plant.energy
    p = lossless_energy(plant)
    if p is None and np.all(np.linalg.eigvals(plant.a).real < 0):
        # a stable bare plant: a Lyapunov form, if every damper dissipates through it
        from scipy.linalg import solve_continuous_lyapunov

        q = solve_continuous_lyapunov(plant.a.T, -np.eye(plant.n))
        q = 0.5 * (q + q.T)
        try:
            np.linalg.cholesky(q)
            check_energy(dataclasses.replace(plant, energy=q))
            p = q / np.linalg.norm(q, 2)
        except (np.linalg.LinAlgError, ParameterError):
            p = None
    if p is None:
        raise ParameterError(
            f"`model`: {model.name!r} gives no energy matrix (Model.energy) and its bare "
            "dynamics conserve no single quadratic form through which every damper "
            "dissipates; the exact run cannot know when its peaks are final. Give the "
            "model's stored energy x^T P x / 2 as Model(energy=P)")
    return p


def _check_contact(model: Model, contact: str, gravity: float) -> float:
    """``gravity`` [m/s^2] checked, once ``contact`` is known and the model can take it."""
    if contact not in CONTACTS:
        raise ParameterError(f"`contact`: must be 'bilateral' or 'unilateral', got {contact!r}")
    gravity = v.positive_scalar("gravity", gravity)
    if contact == "unilateral" and not model.tyres:
        raise ParameterError(
            f"`contact`: the model {model.name!r} has no tyre; unilateral contact needs a "
            "wheel on a tyre (a quarter car, a half car)")
    return gravity


def bump_response(model: object, dampers: Damper | dict[str, Damper],
                  bump: VersedSineBump | TrapezoidBump | SampledProfile,
                  speed: float, *, until: float = 0.0, contact: str = "bilateral",
                  gravity: float = 9.81) -> HybridResponse | SampledHybridResponse:
    """Exact response in SI units of any model contract with switching dampers over a bump.

    Parameters
    ----------
    model : Model or a vehicle with ``.model()``
        The :class:`~suspension_ctrl.models.contract.Model` (an
        :class:`~suspension_ctrl.models.sdof.SDOF`, a
        :class:`~suspension_ctrl.models.quarter_car.QuarterCar`, a half car...). Its
        damper ports' linear coefficients are replaced by the dampers given.
    dampers : damper description, or dict of port name to damper description
        In SI units: coefficients [N s/m], breakpoints [m/s], forces [N]. One damper
        for a model with one port; otherwise ``{port name: damper}``, the ports not
        named keeping their own linear coefficient. A
        :class:`~suspension_ctrl.hybrid.dampers.SwitchedAtBump` on a port takes its
        "during" law while that port's own wheel is on the bump.
    bump : VersedSineBump, TrapezoidBump or SampledProfile
        The road feature; wheel ``i`` meets it ``wheel_positions[i] / speed`` after the
        first wheel. A road linear between knots (:class:`TrapezoidBump`, a
        :class:`SampledProfile` starting and ending at height 0) is solved as exactly:
        between knots every input is linear in time (the generator ``(1, t)``), each
        wheel's knots are phase boundaries, and ``SwitchedAtBump`` takes its "during"
        law from its wheel's first knot to its last.
    speed : float
        Vehicle speed [m/s], > 0.
    until : float
        Continue the exact solution at least to this time [s] (for time histories).
    contact : {"bilateral", "unilateral"}
        ``"bilateral"`` (default): every tyre stays glued to the road, as in the linear
        model. ``"unilateral"``: a tyre pushes but never pulls; it leaves the road when
        its total contact force (static load plus dynamic part) falls to zero, the
        wheel flies under gravity and the suspension, and lands when it meets the road
        again (see :func:`~suspension_ctrl.hybrid.plants.unilateral_plant`). Each event
        is a root of the exact segment. The model needs tyre ports
        (:attr:`~suspension_ctrl.models.contract.Model.tyres`).
    gravity : float
        ``g`` [m/s^2] for the static loads of unilateral contact, > 0.

    Returns
    -------
    HybridResponse
        Times in seconds from the first wheel reaching the bump; every output of the
        model in its own units, and each damper's tension force ``<port>_damper_force``
        [N], with exact peaks and peak times (``peaks``, ``peak_times``). Switch
        residuals in m/s, ``switch_ports`` naming the
        damper of each switch, ``phase_times`` each wheel's bump start and end. For a
        :class:`~suspension_ctrl.hybrid.dampers.ForceLaw` (a model with one wheel and
        one damper only; it has no exact solution), a
        :class:`~suspension_ctrl.hybrid.numerical.SampledHybridResponse` of
        ``solve_ivp`` in the same units (time in seconds). With unilateral contact,
        also each tyre's total contact force ``<tyre>_contact_force`` [N] (its minimum
        is 0 when the wheel flies), the tyres' forces ``<tyre>_force`` stay the dynamic
        part (minus the static load in flight), and ``flights`` holds each tyre's
        lift-off and landing times [s].

    Notes
    -----
    Once every wheel is past the bump, the stored energy ``x^T P x / 2`` can only fall,
    which bounds every later value of every output; the run stops as soon as no later
    value can exceed the extremes found. ``P`` is ``model.energy`` when the model gives
    it (checked: ``P A + A^T P <= 0`` for the bare dynamics and each damper's force
    column ``P bf = -mu g^T`` with ``mu > 0``, so that a damper with ``f v >= 0`` only
    dissipates), else the vehicle's ``energy_matrix()`` if it has one, else the one
    quadratic form the bare dynamics conserve with every damper dissipating through it
    (the springs' and masses' energy of a model without other damping, found by
    solving linear equations), else, for a stable bare plant, the Lyapunov form ``P A +
    A^T P = -I`` if every damper dissipates through it (a model without dampers). A
    model with none of these is refused
    (:class:`~suspension_ctrl.errors.ParameterError`): its run could not tell when its
    peaks are final.

    Raises
    ------
    ParameterError
        For an unknown port, a single damper for a model with several ports, a
        ``ForceLaw`` on a model with several wheels or dampers, a speed outside the
        supported frequency ratios, or a model without a usable energy matrix.
    ChatteringError
        If a damper's switches accumulate (or it is held on a breakpoint).
    """
    prepared = _Prepared(model, dampers, bump, contact, gravity)
    return prepared.response(v.positive_scalar("speed", speed),
                             v.nonnegative_scalar("until", until))


class _Prepared:
    """What :func:`bump_response` builds once for every speed: the checked contract,
    its dampers, the normalised plant without the wheels' delays and the laws for each
    bump height."""

    def __init__(self, model: object, dampers: object, bump: object, contact: str,
                 gravity: float, outputs: Sequence[str] | None = None) -> None:
        import dataclasses

        self.ramp = not isinstance(bump, VersedSineBump) and callable(
            getattr(bump, "time_knots", None))
        if not (isinstance(bump, VersedSineBump) or self.ramp):
            raise ParameterError(
                f"`bump`: must be a VersedSineBump or a road linear between knots "
                f"(TrapezoidBump, SampledProfile), got {bump!r}")
        self.bump = bump
        self.contact = contact
        mdl = self.mdl = as_model(model)
        self.gravity = _check_contact(mdl, contact, gravity)
        self.chosen = _port_dampers(mdl, dampers)
        energy = mdl.energy
        if energy is None and callable(getattr(model, "energy_matrix", None)):
            energy = np.asarray(model.energy_matrix(), float)
            if energy.shape != (mdl.n_states,) * 2:
                raise ParameterError(f"`energy_matrix()`: needs shape {(mdl.n_states,) * 2}, "
                                     f"got {energy.shape}")
        names, extra = _output_rows(mdl)
        cp = self.cp = contract_plant(mdl, energy, extra)
        plant = cp.plant
        rows = [plant.outputs.index(q) for q in names]  # the order of the names
        plant = dataclasses.replace(plant, c=plant.c[rows], d=plant.d[rows],
                                    cf=plant.cf[rows], outputs=names)
        plant, self.gates = _with_gates(cp, plant, mdl, self.chosen)
        self.force_law = any(isinstance(dmp, ForceLaw) for dmp in self.chosen)
        if self.force_law:
            if contact == "unilateral":
                raise ParameterError("`dampers`: a ForceLaw is integrated numerically and "
                                     "only with the tyre on the road (contact='bilateral')")
            if self.ramp:
                raise ParameterError("`dampers`: a ForceLaw is integrated over the versed "
                                     "sine only")
        else:
            plant = dataclasses.replace(plant, energy=_energy(mdl, plant))
        self.plant = plant
        self.outputs = None if outputs is None else tuple(outputs)
        self._by_height: dict[float, tuple] = {}

    def _for_height(self, hb: float) -> tuple:
        """The plant (delays not set), the laws and the output scales for height ``hb``."""
        import dataclasses

        hit = self._by_height.get(hb)
        if hit is not None:
            return hit
        cp, wref, c0 = self.cp, self.cp.frequency, self.cp.coefficient
        laws = []
        for i, (port, dmp) in enumerate(zip(self.mdl.dampers, self.chosen, strict=True)):
            raw = (dmp.gated(tuple(g for g, _ in self.gates[i])) if i in self.gates
                   else dmp.characteristic())
            char = {key: without_null_edges(law.scaled(c0, wref * hb))
                    for key, law in raw.items()}
            top = max(float(np.max(law.slopes)) for law in char.values())
            if np.any([np.any(law.slopes < 0) for law in char.values()]):
                raise ParameterError(f"damper {port.name!r}: coefficients must be >= 0")
            if top > 2.0 * MAX_DAMPING_RATIO:
                raise ParameterError(
                    f"damper {port.name!r}: coefficients up to "
                    f"{2.0 * MAX_DAMPING_RATIO * c0:.6g} N s/m are supported with this "
                    f"model, got {top * c0:.6g}")
            laws.append(char)
        for i in sorted(self.gates):
            laws += [gate_law(signal) for _, signal in self.gates[i]]
        scales = cp.scales(hb)
        plant = self.plant
        if self.contact == "unilateral":
            plant, tyre_laws = unilateral_plant(cp, plant, self.mdl, self.gravity, hb)
            laws += tyre_laws
            scales.update({f"{t.name}_contact_force": hb for t in plant.tyres})
        if self.outputs is not None:  # only these are searched (and the contact forces)
            keep = set(self.outputs) | {f"{t.name}_contact_force" for t in plant.tyres}
            rows = [i for i, q in enumerate(plant.outputs) if q in keep]
            plant = dataclasses.replace(
                plant, c=plant.c[rows], d=plant.d[rows], cf=plant.cf[rows],
                outputs=tuple(plant.outputs[i] for i in rows),
                offset=None if plant.offset is None else plant.offset[rows])
        self._by_height[hb] = out = (plant, laws, scales)
        return out

    def response(self, speed: float, until: float = 0.0
                 ) -> HybridResponse | SampledHybridResponse:
        """:func:`bump_response` at ``speed`` [m/s] (checked), ``until`` [s]."""
        import dataclasses

        cp, bump = self.cp, self.bump
        wref = cp.frequency
        phases = None
        delays = tuple(wref * x / speed for x in cp.wheel_positions)
        if self.ramp:
            knots, heights = (np.asarray(x, float) for x in bump.time_knots(speed))
            hb = float(np.max(np.abs(heights)))
            if not hb > 0:
                raise ParameterError(f"`bump`: the road {bump!r} has no height")
            ratio = TWO_PI / (wref * float(knots[-1] - min(knots[0], 0.0)))
        else:
            hb = bump.height
            ratio = bump.frequency(speed) / wref
        if not RATIO_RANGE[0] <= ratio <= RATIO_RANGE[1]:
            raise ParameterError(
                f"`speed`: {speed:g} m/s gives w / wn = {ratio:.4g} for the model's "
                f"reference frequency {wref:.6g} rad/s; supported {RATIO_RANGE[0]:g} to "
                f"{RATIO_RANGE[1]:g}")
        if self.force_law:
            plant = dataclasses.replace(self.plant, delays=delays)
            return _force_law_response(dataclasses.replace(cp, plant=plant), self.mdl,
                                       self.chosen[0], bump, speed)
        plant, laws, scales = self._for_height(hb)
        if delays != plant.delays:
            plant = dataclasses.replace(plant, delays=delays)
        if self.ramp:
            phases = ramp_phases(plant, knots * wref, heights / hb)
        from suspension_ctrl.blas import single_thread

        with single_thread():
            run, segs, switches, phases = run_exact(plant, laws, ratio, until=until * wref,
                                                    phases=phases)
        return build_response(plant, run, segs, switches, phases, ratio,
                              time_scale=1.0 / wref, time_unit="s", scales=scales,
                              velocity_scale=wref * hb)


def _force_law_response(cp, model: Model, damper: ForceLaw, bump: VersedSineBump,
                        speed: float) -> SampledHybridResponse:
    """A :class:`ForceLaw` on a one-wheel, one-damper contract: ``solve_ivp`` (DOP853)."""
    from suspension_ctrl.hybrid.numerical import simulate_force_law

    plant = one_damper_plant(cp, model)
    wref, c0, hb = cp.frequency, cp.coefficient, bump.height
    func = damper.func

    def force(d, rate, theta):
        return func(d * hb, rate * wref * hb, theta / wref) / (c0 * wref * hb)

    nd = ForceLaw(force, tuple(b / (wref * hb) for b in damper.breakpoints))
    res = simulate_force_law(plant, nd, bump.frequency(speed) / wref)
    scales = cp.scales(hb)
    return dataclasses.replace(
        res, time=res.time * bump.duration(speed),
        values={k: x * scales[k] for k, x in res.values.items()},
        peaks={k: x * scales[k] for k, x in res.peaks.items()})


#: Typical cost of one speed of :func:`bump_response` [s] (sets a sweep's chunk size).
BUMP_SECONDS_PER_POINT = 5e-3


#: Columns a unilateral-contact sweep adds: flights of every tyre together, their
#: total time [s] and the least total contact force of any tyre [N].
CONTACT_COLUMNS = ("lift_offs", "airborne_time", "min_contact_force")


def contact_summary(res: HybridResponse) -> dict[str, float]:
    """``lift_offs``, ``airborne_time`` [s] and ``min_contact_force`` [N] of a run with
    unilateral contact (the least total contact force of any tyre: exactly 0 for a tyre
    that flew)."""
    low = min(0.0 if res.flights[name].count else res.minima[f"{name}_contact_force"]
              for name in res.flights)
    return {"lift_offs": res.lift_offs, "airborne_time": res.airborne_time,
            "min_contact_force": float(low)}


#: Columns a control-law sweep adds to the peaks (see :func:`control_summary`).
CONTROL_COLUMNS = ("switches", "switches_on_bump", "sliding")


def control_summary(res: HybridResponse) -> dict[str, object]:
    """``switches`` (changes of any damper's coefficient over ``t > 0``),
    ``switches_on_bump`` (those while a wheel is on the bump) and ``sliding`` (whether
    the run slid on a control law's switching surface)."""
    times = res.coefficient_switches()
    times = times[times > 0]
    return {"switches": times.size, "switches_on_bump": int(np.sum(times <= res.bump_end)),
            "sliding": res.sliding}


def bump_peaks_kernel(speed: np.ndarray, model: object, dampers: object, bump: object,
                      outputs: Sequence[str], contact: str = "bilateral",
                      gravity: float = 9.81, control: bool = False) -> dict[str, np.ndarray]:
    """Sweep kernel: ``peak_<o>`` and ``peak_time_<o>`` of :func:`bump_response` per
    speed, with unilateral contact the :data:`CONTACT_COLUMNS` and with ``control`` the
    :data:`CONTROL_COLUMNS`."""
    speed = np.atleast_1d(speed)
    out = {f"{p}_{o}": np.empty(speed.size) for o in outputs for p in ("peak", "peak_time")}
    summaries = []
    if contact == "unilateral":
        out["lift_offs"] = np.empty(speed.size, int)
        out["airborne_time"] = np.empty(speed.size)
        out["min_contact_force"] = np.empty(speed.size)
        summaries.append(contact_summary)
    if control:
        out["switches"] = np.empty(speed.size, int)
        out["switches_on_bump"] = np.empty(speed.size, int)
        out["sliding"] = np.empty(speed.size, bool)
        summaries.append(control_summary)
    prepared = _Prepared(model, dampers, bump, contact, gravity, outputs)
    for i, s in enumerate(speed.tolist()):
        res = prepared.response(v.positive_scalar("speed", s))
        for o in outputs:
            out[f"peak_{o}"][i] = res.peaks[o]
            out[f"peak_time_{o}"][i] = res.peak_times[o]
        for summary in summaries:
            for key, val in summary(res).items():
                out[key][i] = val
    return out


def control_peaks_sweep(model: object, dampers: object, bump: object,
                        speed: Sequence[float] | np.ndarray, *, executor: object = None,
                        progress: bool | None = None) -> tuple[np.ndarray, sweep.SweepResult]:
    """Peaks and :func:`control_summary` over many speeds [m/s], every output of the
    model, in tasks for any executor (see :func:`bump_peaks_sweep`)."""
    from suspension_ctrl.models.contract import as_model

    m = as_model(model)
    speeds = v.grid("speed", speed, v.positive)
    cols = [f"{p}_{o}" for o in m.outputs for p in ("peak", "peak_time")]
    res = sweep.run(bump_peaks_kernel, {"speed": speeds},
                    seconds_per_point=BUMP_SECONDS_PER_POINT, executor=executor,
                    progress=progress, desc="control over speed", names=cols, model=m,
                    dampers=dampers, bump=bump, outputs=m.outputs, control=True)
    return speeds, res


def bump_peaks_sweep(model: object, dampers: Damper | dict[str, Damper], bump: object,
                     speed: Sequence[float] | np.ndarray, outputs: Sequence[str] | None = None,
                     *, contact: str = "bilateral", gravity: float = 9.81,
                     executor: object = None, progress: bool | None = None
                     ) -> tuple[np.ndarray, sweep.SweepResult]:
    """Peaks of :func:`bump_response` over many speeds, in tasks for any executor.

    Parameters
    ----------
    model : Model or a vehicle with ``.model()``
        As in :func:`bump_response`.
    dampers : damper description, or dict of port name to damper description
        As in :func:`bump_response` (SI).
    bump : VersedSineBump, TrapezoidBump or SampledProfile
        The road feature [m].
    speed : array_like
        Speeds [m/s], each > 0 (1-D).
    outputs : sequence of str, optional
        Outputs (default: the model's, and with unilateral contact each tyre's
        ``<tyre>_contact_force``). Only these are searched for their peaks, so fewer
        outputs cost less.
    contact : {"bilateral", "unilateral"}
        Tyre contact, as in :func:`bump_response`.
    gravity : float
        ``g`` [m/s^2] of unilateral contact.
    executor : None, int or executor
        As in :func:`suspension_ctrl.sweep.run`; every executor gives the same result.
    progress : bool or None
        Progress bar on stderr (default: when stderr is a terminal, after 2 s).

    Returns
    -------
    tuple
        The speeds [m/s] and the :class:`~suspension_ctrl.sweep.SweepResult`: columns
        ``peak_<o>`` (the output's unit) and ``peak_time_<o>`` [s], with unilateral
        contact also :data:`CONTACT_COLUMNS` (see :func:`contact_summary`); a speed
        whose exact solution fails (:class:`~suspension_ctrl.errors.SimulationError`)
        is reported in it and the others are solved.
    """
    from suspension_ctrl.models.contract import as_model

    m = as_model(model)
    speeds = v.grid("speed", speed, v.positive)
    gravity = _check_contact(m, contact, gravity)
    known = m.outputs
    if contact == "unilateral":
        known = (*known, *(f"{t.name}_contact_force" for t in m.tyres))
    names = tuple(known if outputs is None else outputs)
    for o in names:
        if o not in known:
            raise ParameterError(f"`output`: unknown output {o!r}; choose from "
                                 f"{', '.join(known)}")
    cols = [f"{p}_{o}" for o in names for p in ("peak", "peak_time")]
    if contact == "unilateral":
        cols += list(CONTACT_COLUMNS)
    res = sweep.run(bump_peaks_kernel, {"speed": speeds}, seconds_per_point=BUMP_SECONDS_PER_POINT,
                    executor=executor, progress=progress, desc="peaks over speed",
                    names=cols, model=m, dampers=dampers, bump=bump, outputs=names,
                    contact=contact, gravity=gravity)
    return speeds, res


def make_damper(kind: str, zeta: float, alpha: float | None) -> Damper:
    """The normalised damper ``kind`` (:data:`DAMPER_KINDS`) at level ``zeta`` and ratio ``alpha``.

    ``zeta`` is the rebound damping ratio for ``"jounce-rebound"`` and the ratio after
    the bump for ``"switched"``.
    """
    if kind == "linear":
        return LinearDamper(zeta)
    if alpha is None:
        raise ParameterError(f"`alpha`: required for the {kind} damper")
    if kind == "jounce-rebound":
        return JounceRebound(zeta, alpha)
    if kind == "switched":
        return SwitchedAtBump(zeta, alpha)
    raise ParameterError(f"`damper`: must be one of {', '.join(DAMPER_KINDS)}, got {kind!r}")


def _sdof_table(z: np.ndarray, a: np.ndarray, damper: str) -> np.ndarray:
    """Damping ratio by point, phase (during, after) and region (jounce, rebound).

    ``z`` and ``a`` are the flattened levels and ratios of the grid's points.
    """
    table = np.zeros((z.size, 2, 2))
    if damper == "jounce-rebound":
        table[:, :, 0] = (a * z)[:, None]
        table[:, :, 1] = z[:, None]
    elif damper == "switched":
        table[:, 0, :] = (a * z)[:, None]
        table[:, 1, :] = z[:, None]
    else:
        table[:] = z[:, None, None]
    return table


#: Typical cost of one bi-state spectrum point [s], by model (sets a sweep's chunk size).
BISTATE_SECONDS_PER_POINT = {"sdof": 1e-4, "quarter-car": 5e-3}
_PARTS = ("peak", "primary", "residual", "peak_time")


def _bistate_names(model: str) -> dict[str, str]:
    """The spectrum's quantities, with the plant output of each."""
    if model == "sdof":
        return {q: q for q in ("acceleration", "displacement", "relative_displacement",
                               "relative_velocity")}
    from suspension_ctrl.analysis.quarter_car import SPECTRUM_OUTPUTS

    return dict(SPECTRUM_OUTPUTS)


def bistate_kernel(ratio: np.ndarray, zeta: np.ndarray, alpha: np.ndarray, damper: str,
                   model: str, mass_ratio: float, stiffness_ratio: float
                   ) -> dict[str, np.ndarray]:
    """Sweep kernel: a bi-state spectrum's columns at points ``(ratio, zeta, alpha)[i]``.

    The SDOF's points are solved together by :func:`suspension_ctrl.hybrid.sdof_sweep.
    sweep` (any it cannot certify, and every quarter-car point, by
    :func:`~suspension_ctrl.hybrid.integrate.simulate`). Columns ``peak_<q>``,
    ``primary_<q>``, ``residual_<q>``, ``peak_time_<q>`` (``t/tp``) and
    ``switches_on_bump``.
    """
    names = _bistate_names(model)
    n = np.size(ratio)
    out = {f"{part}_{q}": np.zeros(n) for q in names for part in _PARTS}
    out["switches_on_bump"] = np.zeros(n, int)
    redo = np.arange(n)
    if model == "sdof":
        from suspension_ctrl.hybrid import sdof_sweep

        found, again = sdof_sweep.sweep(ratio, _sdof_table(zeta, alpha, damper),
                                        damper == "jounce-rebound")
        mag = found["peak"]  # (phase, output, point)
        phase = np.argmax(mag, axis=0)
        peak = np.take_along_axis(mag, phase[None], axis=0)[0]
        t_peak = np.take_along_axis(found["time"], phase[None], axis=0)[0] * ratio / TWO_PI
        for j, q in enumerate(sdof_sweep.OUTPUTS):
            if q in names:
                out[f"peak_{q}"][:] = peak[j]
                out[f"primary_{q}"][:] = mag[0, j]
                out[f"residual_{q}"][:] = mag[1, j]
                out[f"peak_time_{q}"][:] = t_peak[j]
        out["switches_on_bump"][:] = found["switches"]
        redo = np.flatnonzero(again)
        plant = sdof_plant()
    else:
        plant = quarter_car_plant(mass_ratio, stiffness_ratio)
    for i in redo:
        res = simulate(plant, make_damper(damper, float(zeta[i]), float(alpha[i])),
                       float(ratio[i]))
        for q, o in names.items():
            out[f"peak_{q}"][i] = res.peaks[o]
            out[f"primary_{q}"][i] = res.primary[o]
            out[f"residual_{q}"][i] = res.residual[o]
            out[f"peak_time_{q}"][i] = res.peak_times[o]
        out["switches_on_bump"][i] = int(np.sum(res.switch_times <= 1.0))
    return out


#: Typical cost of one :func:`bistate_rk4_kernel` point [s] (sets a sweep's chunk size).
BISTATE_RK4_SECONDS_PER_POINT = 5e-3


def bistate_rk4_kernel(ratio: np.ndarray, zeta: np.ndarray, alpha: np.ndarray,
                       damper: str) -> dict[str, np.ndarray]:
    """Sweep kernel: the reference study's RK4 (step ``tp/10``) peaks of the bi-state SDOF.

    Columns ``peak_acceleration`` (over ``wn**2 hb``), ``peak_displacement`` and
    ``peak_relative_displacement`` (over ``hb``), read off the samples.
    """
    from suspension_ctrl.hybrid.numerical import rk4_thesis

    plant = sdof_plant()
    qs = ("acceleration", "displacement", "relative_displacement")
    out = {f"peak_{q}": np.empty(np.size(ratio)) for q in qs}
    for i, (r, z, a) in enumerate(zip(np.ravel(ratio), np.ravel(zeta), np.ravel(alpha),
                                      strict=True)):
        pk = rk4_thesis(plant, make_damper(damper, float(z), float(a)), float(r)).peaks
        for q in qs:
            out[f"peak_{q}"][i] = pk[q]
    return out


def bistate_sweep(ratio: np.ndarray, zeta: np.ndarray, alpha: np.ndarray, damper: str,
                  model: str, mass_ratio: float = 0.1, stiffness_ratio: float = 10.0, *,
                  executor: object = None, progress: bool | None = None
                  ) -> tuple[dict[str, np.ndarray], sweep.SweepResult]:
    """The grid ``ratio x zeta x alpha`` (validated 1-D levels) as points, and its columns.

    The columns of :func:`bistate_kernel` without the labelled dataset of
    :func:`bistate_spectrum`; ``executor`` and ``progress`` as in
    :func:`suspension_ctrl.sweep.run`.
    """
    rr, zz, aa = (x.ravel() for x in np.meshgrid(ratio, zeta, alpha, indexing="ij"))
    points = {"ratio": rr, "zeta": zz, "alpha": aa}
    names = _bistate_names(model)
    res = sweep.run(bistate_kernel, points, seconds_per_point=BISTATE_SECONDS_PER_POINT[model],
                    executor=executor, progress=progress, desc=f"{damper} spectrum",
                    names=[f"{p}_{q}" for q in names for p in _PARTS],
                    damper=damper, model=model, mass_ratio=mass_ratio,
                    stiffness_ratio=stiffness_ratio)
    res.columns.setdefault("switches_on_bump", np.full(rr.size, -1))
    return points, res


def bistate_spectrum(
    ratio: Sequence[float] | np.ndarray | float,
    zeta: Sequence[float] | np.ndarray | float,
    alpha: Sequence[float] | np.ndarray | float = 1.0,
    damper: str = "jounce-rebound",
    model: str = "sdof",
    mass_ratio: float = 0.1,
    stiffness_ratio: float = 10.0,
    progress: bool | None = None,
    *,
    executor: object = None,
) -> ShockSpectrum:
    """Exact normalised shock response spectrum with a bi-state damper.

    Parameters
    ----------
    ratio : array_like
        ``r = w / wn = tn / tp`` [-] (``wn`` of the linear system: ``wn1`` for the
        quarter car), in [3e-3, 1e4].
    zeta : array_like
        Damping level [-]: the rebound ratio (``"jounce-rebound"``), the ratio after
        the bump (``"switched"``) or the linear damping ratio.
    alpha : array_like
        ``alpha_p = c_j / c_r`` or ``alpha_s = c_d / c_a`` [-], >= 0; ignored (must be
        a single value) for ``"linear"``.
    damper : str
        One of :data:`DAMPER_KINDS`.
    model : str
        ``"sdof"`` or ``"quarter-car"``.
    mass_ratio : float
        Quarter car: ``mu / ms`` [-] (default 0.1).
    stiffness_ratio : float
        Quarter car: ``kt / ks`` [-] (default 10).
    progress : bool or None
        Progress bar (tqdm) on stderr: ``None`` (default) when stderr is a terminal and
        the sweep takes more than 2 s, ``True`` always, ``False`` never. The SDOF's
        points are swept together by :func:`suspension_ctrl.hybrid.sdof_sweep.sweep`
        (with :func:`~suspension_ctrl.hybrid.integrate.simulate` for any point it
        cannot certify), the quarter car's one at a time.
    executor : None, int or executor
        Where the points are solved (:func:`suspension_ctrl.sweep.run`): ``None`` in
        this process, an int ``N`` on ``N`` local processes, a ``concurrent.futures``
        executor or a ``dask.distributed.Client``; every executor gives the same result.

    Returns
    -------
    ShockSpectrum
        Dimensions ``ratio``, ``zeta``, ``alpha``; for each quantity ``peak_q``,
        ``primary_q``, ``residual_q``, ``peak_time_q`` (``t/tp``), and
        ``switches_on_bump`` (damper switches while the wheel is on the bump); with
        ``status`` and ``message`` when some point's solution failed (its values
        ``nan``, ``switches_on_bump`` -1).
        Accelerations over ``wn^2 hb``, displacements over ``hb``.
    """
    import xarray as xr

    from suspension_ctrl.analysis.spectra import ShockSpectrum

    r = v.grid("ratio", ratio, v.positive)
    v.within("ratio", r, *RATIO_RANGE)
    z = v.grid("zeta", zeta, v.nonnegative)
    a = v.grid("alpha", alpha, v.nonnegative)
    if damper not in DAMPER_KINDS:
        raise ParameterError(f"`damper`: must be one of {', '.join(DAMPER_KINDS)}, "
                             f"got {damper!r}")
    from suspension_ctrl.hybrid.integrate import MAX_DAMPING_RATIO

    top = float(np.max(z) * max(1.0, float(np.max(a)) if damper != "linear" else 1.0))
    if top > MAX_DAMPING_RATIO:
        raise ParameterError(
            f"`zeta`/`alpha`: damping ratios up to {MAX_DAMPING_RATIO:g} are supported, "
            f"got {top:g}")
    if damper == "linear" and a.size > 1:
        raise ParameterError(f"`alpha`: the linear damper takes no alpha, got {a.tolist()}")
    if model not in BISTATE_SECONDS_PER_POINT:
        raise ParameterError(f"`model`: must be 'sdof' or 'quarter-car', got {model!r}")
    names = _bistate_names(model)
    attrs = {} if model == "sdof" else dict(quarter_car_plant(mass_ratio, stiffness_ratio).attrs)
    _, res = bistate_sweep(r, z, a, damper, model, mass_ratio, stiffness_ratio,
                           executor=executor, progress=progress)
    shape = (r.size, z.size, a.size)
    data = {f"{part}_{q}": res.columns[f"{part}_{q}"].reshape(shape) for q in names
            for part in _PARTS}
    data["switches_on_bump"] = res.columns["switches_on_bump"].reshape(shape)
    if not res.ok.all():
        data["status"] = res.status.astype(object).reshape(shape)
        data["message"] = res.message.reshape(shape)
    dims = ("ratio", "zeta", "alpha")
    ds = xr.Dataset({key: (dims, val) for key, val in data.items()},
                    coords={"ratio": r, "zeta": z, "alpha": a,
                            "period_ratio": ("ratio", 1.0 / r, {"long_name": "tp/tn"})})
    ds.attrs.update(attrs)
    ds.attrs["main"] = [q for q in names if q != "relative_velocity"]
    ds.attrs["normalisation"] = ("accelerations over wn^2 hb, displacements over hb, "
                                 "velocities over wn hb, times over tp")
    return ShockSpectrum(ds, model=model, damper=damper, method="exact")
