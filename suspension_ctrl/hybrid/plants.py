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
    travel : tuple of ndarray, optional
        ``(gz, hz)``, shapes ``(n,)`` and ``(3,)``: the relative displacement across the
        damper ``gz x + hz u`` (for force laws of it); by default the SDOF's ``z`` or
        the quarter car's ``xs - xu``.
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
    travel: tuple[np.ndarray, np.ndarray] | None = None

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


@dataclass(frozen=True)
class TyreContact:
    """A tyre of a :class:`HybridPlant` in unilateral contact (normalised units).

    Attributes
    ----------
    name : str
        The tyre's name.
    port : int
        Its contact slot: the slot's variable is the tyre's dynamic force ``p`` (what a
        tyre glued to the road would push with, over the static load), its force the
        correction ``-p - load`` in flight and 0 in contact.
    gate : int or None
        With tyre damping, the slot whose variable is the compression: the tyre touches
        the road only where it is above ``-load / kt`` (its force is always 0).
    load : float
        The static load (in the plant's force unit).
    """

    name: str
    port: int
    gate: int | None
    load: float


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
    tyres : tuple of TyreContact
        Slots that are tyres in unilateral contact rather than dampers (see
        :func:`unilateral_plant`).
    offset : ndarray or None
        ``(p,)``: constants added to the outputs (a tyre's static load in its total
        contact force).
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
    tyres: tuple[TyreContact, ...] = ()
    offset: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Number of states."""
        return self.a.shape[0]

    @property
    def contact_ports(self) -> tuple[int, ...]:
        """The slots that belong to tyres (their contact force and, with tyre damping,
        their compression), not to dampers."""
        return tuple(i for t in self.tyres for i in (t.port, t.gate) if i is not None)

    def in_contact(self, region: tuple[int, ...]) -> tuple[bool, ...]:
        """Whether each tyre touches the road in the slots' regions ``region``."""
        return tuple(region[t.port] == 1 and (t.gate is None or region[t.gate] == 1)
                     for t in self.tyres)

    @property
    def n_ports(self) -> int:
        """Number of damper slots."""
        return self.bf.shape[1]

    def output_index(self, name: str) -> int:
        """Row of output ``name``."""
        return self.outputs.index(name)

    def key(self) -> int:
        """A hash of the matrices (for caching modes between runs)."""
        return hash((self.name, self.signals, self.delays, self.port_wheels, self.tyres,
                     None if self.offset is None else self.offset.tobytes(),
                     *(np.asarray(m).tobytes() for m in (
                         self.a, self.bu, self.bf, self.g, self.h, self.c, self.d, self.cf))))


def general_plant(plant: Plant) -> HybridPlant:
    """The one-slot :class:`Plant` as a :class:`HybridPlant` (one wheel, inputs ``y, y',
    y''``, force ``-e f``)."""
    return HybridPlant(
        plant.name, plant.a, plant.bu, -plant.e[:, None], plant.g[None, :],
        plant.h[None, :], plant.c, plant.d, plant.cf[:, None], plant.outputs,
        ((0, 0), (0, 1), (0, 2)), (0.0,), ("damper",), (0,), plant.energy)


@dataclass(frozen=True, eq=False)
class ContractPlant:
    """A :class:`~suspension_ctrl.models.contract.Model` as a normalised
    :class:`HybridPlant`, with the units to go back to SI.

    Time is ``theta = frequency t``, displacements are over the bump's height ``hb``
    (every output row but the dampers' forces gives ``q / hb``), relative velocities
    over ``frequency hb``, damper forces over ``coefficient frequency hb`` and damper
    coefficients over ``coefficient`` [N s/m].

    Attributes
    ----------
    plant : HybridPlant
        The normalised plant (delays of the wheels not set: see :meth:`at_speed`).
    frequency : float
        The reference frequency [rad/s].
    coefficient : float
        The unit of damper coefficients [N s/m].
    force_outputs : tuple of str
        The outputs that are damper forces (scaled by ``coefficient frequency hb``).
    wheel_positions : tuple of float
        Distance of each wheel behind the first [m].
    balance : ndarray
        The diagonal ``T`` of the balanced states, ``x / hb = T x~``.
    input_scale : ndarray
        Each road input's unit over ``hb``: 1 for a displacement, ``frequency`` for a
        velocity (``u / hb = input_scale u~``).
    """

    plant: HybridPlant
    frequency: float
    coefficient: float
    force_outputs: tuple[str, ...]
    wheel_positions: tuple[float, ...]
    balance: np.ndarray
    input_scale: np.ndarray

    def at_speed(self, speed: float) -> HybridPlant:
        """The plant with each wheel's delay ``frequency * position / speed``."""
        import dataclasses

        delays = tuple(self.frequency * x / speed for x in self.wheel_positions)
        return dataclasses.replace(self.plant, delays=delays)

    def scales(self, height: float) -> dict[str, float]:
        """Factor from normalised to SI of every output, for a bump ``height`` [m]."""
        force = self.coefficient * self.frequency * height
        return {k: force if k in self.force_outputs else height for k in self.plant.outputs}


def contract_plant(model, energy: np.ndarray | None = None,
                   extra: tuple = ()) -> ContractPlant:
    """The normalised hybrid plant of a model contract.

    The bare matrices come from ``model.without_dampers()`` (every damper's force is an
    input), each damper port gives a force column and its relative velocity row
    ``z'``. The state is balanced (exact powers of two, :func:`scipy.linalg.matrix_balance`)
    so that displacements and velocities have like sizes.

    Parameters
    ----------
    model : Model
        The contract (:class:`suspension_ctrl.models.contract.Model`).
    energy : ndarray, optional
        ``P`` of its stored energy over its own states (SI), or ``None``.
    extra : tuple of (name, c_row, d_row, force_row)
        More output rows in SI over the states, road inputs and damper forces; a row
        whose ``c_row`` and ``d_row`` are ``None`` is the damper force ``force_row``
        selects.

    Raises
    ------
    ParameterError
        If a damper's relative velocity depends on a damper force (no well-posed law).
    """
    from scipy.linalg import matrix_balance

    from suspension_ctrl.errors import ParameterError

    a, b, c, d = model.without_dampers()
    k = model.n_road_inputs
    ports = model.dampers
    cols = [p.force for p in ports]
    wref = model.reference_frequency
    if wref is None:
        lam = np.abs(np.linalg.eigvals(model.a))
        lam = lam[lam > 1e-12 * max(float(lam.max(initial=0.0)), 1e-300)]
        wref = float(lam.min()) if lam.size else 1.0
    su = np.array([wref if r.signal == "velocity" else 1.0 for r in model.inputs])
    g = np.array([p.c[1] for p in ports]).reshape(len(ports), model.n_states)
    h = np.array([p.d[1][:k] for p in ports]).reshape(len(ports), k)
    hf = np.array([p.d[1][cols] for p in ports]).reshape(len(ports), len(ports))
    bf = b[:, cols]
    if hf.size and np.max(np.abs(hf)) > 0:
        raise ParameterError(
            "`model`: a damper's relative velocity depends directly on a damper force; "
            "its law would be an algebraic loop")
    coupling = np.abs(np.einsum("pn,np->p", g, bf)) if ports else np.zeros(0)
    top = float(coupling.max(initial=0.0))
    c0 = wref / top if top > 0 else 1.0
    _, (scale, _) = matrix_balance(a / wref, permute=False, separate=True)
    t = np.asarray(scale, float)
    tinv = 1.0 / t
    names = list(model.outputs)
    crow = [c]
    drow = [d[:, :k]]
    frow = [d[:, cols]]
    forces = []
    for name, cr, dr, fr in extra:
        names.append(name)
        fr = np.zeros(len(ports)) if fr is None else np.asarray(fr, float)
        if cr is None and dr is None:
            forces.append(name)
            crow.append(np.zeros((1, model.n_states)))
            drow.append(np.zeros((1, k)))
            frow.append(fr[None, :] / (wref * c0))  # f / (c0 wref hb) is f~ itself
            continue
        crow.append(np.asarray(cr, float)[None, :])
        drow.append(np.zeros((1, k)) if dr is None else np.asarray(dr, float)[None, :])
        frow.append(fr[None, :])
    cc = np.vstack(crow)
    dd = np.vstack(drow)
    ff = np.vstack(frow)
    p_energy = None if energy is None else t[:, None] * np.asarray(energy, float) * t[None, :]
    signals = tuple((r.wheel, 1 if r.signal == "velocity" else 0) for r in model.inputs)
    plant = HybridPlant(
        model.name, tinv[:, None] * a * t[None, :] / wref, tinv[:, None] * b[:, :k] * su / wref,
        tinv[:, None] * bf * c0, g * t[None, :] / wref, h * su[None, :] / wref,
        cc * t[None, :], dd * su[None, :], ff * wref * c0, tuple(names), signals,
        (0.0,) * model.n_wheels, tuple(p.name for p in ports),
        tuple(p.wheel for p in ports), p_energy)
    return ContractPlant(plant, float(wref), float(c0), tuple(forces),
                         tuple(model.wheel_positions), t, su)


def check_energy(plant: HybridPlant, tol: float = 1e-8) -> None:
    """Raise unless ``plant.energy`` can only fall with dissipative damper forces.

    With the road at rest, ``d/dt (x^T P x / 2) = x^T P A x + sum_p x^T P bf_p f_p``:
    ``P A + A^T P`` must be negative semi-definite and each ``P bf_p`` a negative
    multiple of the damper's velocity row ``g_p`` (so its term is ``-mu_p v_p f_p``).
    """
    from suspension_ctrl.errors import ParameterError

    p = plant.energy
    lyap = p @ plant.a
    lyap = lyap + lyap.T
    size = np.linalg.norm(p, 2) * max(np.linalg.norm(plant.a, 2), 1e-300)
    top = float(np.max(np.linalg.eigvalsh(0.5 * (lyap + lyap.T)), initial=-np.inf))
    if top > tol * size:
        raise ParameterError(
            "`energy`: the stored energy x^T P x / 2 can grow without the dampers "
            f"(P A + A^T P has the eigenvalue {top / size:.3g} relative to |P| |A|); it "
            "does not bound the motion after the bump")
    for j, name in enumerate(plant.ports):
        if j in plant.contact_ports or not np.any(plant.bf[:, j]):
            continue  # a tyre's slot, or a gate that exerts no force
        col = p @ plant.bf[:, j]
        row = plant.g[j]
        mu = -float(col @ row) / max(float(row @ row), 1e-300)
        resid = np.linalg.norm(col + mu * row)
        if not mu > 0 or resid > tol * max(np.linalg.norm(col), 1e-300):
            raise ParameterError(
                f"`energy`: damper {name!r} does not dissipate the stored energy (P bf is "
                "not a negative multiple of its velocity row)")


def lossless_energy(plant: HybridPlant) -> np.ndarray | None:
    """An energy matrix for a plant whose bare dynamics conserve a quadratic form.

    Solves ``P A + A^T P = 0`` with ``P bf_p = -mu_p g_p^T`` for symmetric ``P`` and the
    ``mu_p`` (a linear system). Its solutions are a linear space: one line for springs
    and masses coupled into one body (their energy, up to a factor); for uncoupled
    parts (two quarter cars side by side) each part's energy can take its own factor,
    and a combination with ``P`` positive definite and every ``mu_p > 0`` is searched
    for. Returns ``P`` (norm 1), or ``None`` when there is none (the bare dynamics
    dissipate or gain energy of their own, or a damper does not act through it).
    """
    n = plant.n
    nport = plant.n_ports
    iu = np.triu_indices(n)
    nsym = iu[0].size
    cols = []
    for i in range(nsym):
        e = np.zeros((n, n))
        e[iu[0][i], iu[1][i]] = e[iu[1][i], iu[0][i]] = 1.0
        lyap = e @ plant.a + plant.a.T @ e
        cols.append(np.concatenate([lyap[iu], *(e @ plant.bf[:, j] for j in range(nport))]))
    for j in range(nport):
        cols.append(np.concatenate([np.zeros(nsym), *(
            plant.g[q] if q == j else np.zeros(n) for q in range(nport))]))
    mat = np.array(cols).T
    _, sv, vt = np.linalg.svd(mat)
    rank = int(np.sum(sv > 1e-10 * max(float(sv[0]), 1e-300)))
    null = vt[rank:]
    if null.shape[0] == 0 or null.shape[0] > 12:
        return None

    def unpack(sol: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = np.zeros((n, n))
        p[iu] = sol[:nsym]
        return p + np.triu(p, 1).T, sol[nsym:]

    def score(sol: np.ndarray) -> float:
        p, mu = unpack(sol)
        size = max(float(np.linalg.norm(p, 2)), 1e-300)
        lam = float(np.linalg.eigvalsh(p)[0]) / size
        return min(lam, float(mu.min(initial=np.inf)) / max(float(np.abs(mu).max(
            initial=0.0)), 1e-300)) if mu.size else lam

    rng = np.random.default_rng(0)
    trials = [null[0], -null[0]]
    if null.shape[0] > 1:  # combinations: each part of the plant its own factor
        trials += [sgn * v for v in null for sgn in (1.0, -1.0)]
        trials += [c @ null for c in rng.standard_normal((400, null.shape[0]))]
    best = max(trials, key=score)
    if not score(best) > 1e-9:
        return None
    p, _ = unpack(best)
    return p / np.linalg.norm(p, 2)


def one_damper_plant(cp: ContractPlant, model) -> Plant:
    """The :class:`Plant` of a contract with one wheel and one damper (for force laws).

    Raises
    ------
    ParameterError
        If the model has several wheels or dampers.
    """
    from suspension_ctrl.errors import ParameterError

    hp = cp.plant
    if hp.n_ports != 1 or any(wheel != 0 for wheel, _ in hp.signals):
        raise ParameterError(
            "`dampers`: a ForceLaw is integrated numerically for a model with one wheel and "
            f"one damper only; {model.name!r} has {model.n_wheels} wheel(s) and "
            f"{hp.n_ports} damper(s)")
    n = hp.n
    bu = np.zeros((n, 3))
    du = np.zeros((hp.c.shape[0], 3))
    h = np.zeros(3)
    hz = np.zeros(3)
    port = model.dampers[0]
    for j, (_, order) in enumerate(hp.signals):  # (y, y') into the columns (y, y', y'')
        bu[:, order] += hp.bu[:, j]
        du[:, order] += hp.d[:, j]
        h[order] += hp.h[0, j]
        hz[order] += port.d[0][j] * (cp.frequency if order == 1 else 1.0)
    gz = port.c[0] * cp.balance
    return Plant(hp.name, hp.a, bu, -hp.bf[:, 0], hp.g[0], h, hp.outputs, hp.c, du,
                 hp.cf[:, 0], hp.energy, 1.0, {}, (gz, hz))


#: Region labels of a tyre's contact slot (below its edge, above it).
CONTACT_LABELS = ("airborne", "contact")
#: Region labels of a damped tyre's gate slot (clear of the road, compressed).
GATE_LABELS = ("clear", "compressed")


def _tyre_force_rows(model, tyre, a_bare: np.ndarray, b_all: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray]:
    """``(G, H)`` of the dynamic force ``p = kt delta + ct delta' = G x + H u`` (SI) of
    ``tyre`` over the states and the road inputs.

    ``delta = y + c x``, so ``delta' = y' + c (A x + B u + B_f f)``: with damping the
    rate of the compression must not depend on a damper's force or a tyre's correction
    (an algebraic loop), and the wheel needs a road-velocity input.
    """
    from suspension_ctrl.errors import ParameterError

    k = model.n_road_inputs
    j0 = next(i for i, r in enumerate(model.inputs)
              if r.wheel == tyre.wheel and r.signal == "displacement")
    g = tyre.stiffness * tyre.c
    h = np.zeros(k)
    h[j0] = tyre.stiffness
    if tyre.damping == 0.0:
        return g, h
    j1 = next((i for i, r in enumerate(model.inputs)
               if r.wheel == tyre.wheel and r.signal == "velocity"), None)
    if j1 is None:
        raise ParameterError(
            f"tyre {tyre.name!r}: it has damping ({tyre.damping:g} N s/m) but wheel "
            f"{tyre.wheel} has no road-velocity input (the tyre damper's force acts "
            "through it)")
    rate_x = tyre.c @ a_bare
    rate_u = tyre.c @ b_all
    # columns through which forces act: the dampers' and every tyre's correction
    loops = [*range(k, b_all.shape[1]),
             *(next(i for i, r in enumerate(model.inputs)
                    if r.wheel == t.wheel and r.signal == "displacement")
               for t in model.tyres)]
    size = float(np.linalg.norm(tyre.c)) * max(float(np.max(np.abs(b_all))), 1e-300)
    if np.max(np.abs(rate_u[loops])) > 1e-12 * size:
        raise ParameterError(
            f"tyre {tyre.name!r}: the rate of its compression depends directly on a force "
            "on the model (c B is not zero in a force's column); with tyre damping its "
            "contact law would be an algebraic loop")
    g = g + tyre.damping * rate_x
    h = h + tyre.damping * rate_u[:k]
    h[j1] += tyre.damping
    return g, h


def unilateral_plant(cp: ContractPlant, plant: HybridPlant, model, gravity: float,
                     height: float) -> tuple[HybridPlant, list[dict]]:
    """``plant`` with each of ``model``'s tyres pushing on the road but never pulling.

    The plant's bare dynamics keep every tyre glued to the road. Each tyre adds a slot
    whose variable is its dynamic force ``p = kt delta + ct delta'`` (the force over
    the static load ``W = static_mass g`` a glued tyre would exert; ``ct`` the tyre's
    damping) and whose force, acting up on the wheel, is the correction to unilateral
    contact: 0 while ``p > -W`` (contact), ``-p - W`` below (the wheel flies: the total
    contact force ``W + p`` plus the correction is 0, so gravity and the suspension
    alone act on it). The law is continuous and piece-wise linear in ``p``, so each
    mode is linear and lift-off and landing are events of the exact run. Every output
    that depends on the tyre's force sees the correction (``<tyre>_force`` outputs
    become ``-W`` in flight), and each tyre adds the output ``<tyre>_contact_force``,
    ``W + p`` plus the correction [N].

    A tyre with damping also needs its compression ``W / kt + delta``: the damper can
    bring ``W + p`` to zero while the tyre is still compressed, and the wheel lands
    again only when the compression comes back through zero (where the force jumps
    from 0 to ``ct delta'``). Such a tyre adds a second slot, its gate, whose variable
    is ``delta`` (over the bump's height), whose force is always 0 and whose law has
    two regions split at ``-W / kt``; wherever the gate is below, the mode takes the
    flight piece of the force slot (:func:`~suspension_ctrl.hybrid.segments.build_mode`),
    so the tyre is in contact only where ``delta > -W / kt`` and ``p > -W``
    (:meth:`HybridPlant.in_contact`). With ``ct = 0`` the two conditions are one and no
    gate is added.

    Parameters
    ----------
    cp : ContractPlant
        The contract's normalised plant (units and balancing).
    plant : HybridPlant
        The plant to extend (its outputs the model's, then any others).
    model : Model
        The contract (SI), with its :attr:`~suspension_ctrl.models.contract.Model.tyres`.
    gravity : float
        ``g`` [m/s^2], > 0.
    height : float
        The bump's height ``hb`` [m] (the plant's length unit).

    Returns
    -------
    tuple
        The extended plant and each tyre slot's law ``{"during": law, "after": law}``.

    Raises
    ------
    ParameterError
        If the model has no tyre, or a damped tyre's compression rate depends on a
        force (an algebraic loop) or its wheel has no road-velocity input.
    """
    from suspension_ctrl.errors import ParameterError
    from suspension_ctrl.hybrid.dampers import PiecewiseAffine

    if not model.tyres:
        raise ParameterError(
            f"`contact`: the model {model.name!r} has no tyre (Model.tyres is empty); "
            "unilateral contact needs a wheel on a tyre (a quarter car, a half car)")
    wref, c0 = cp.frequency, cp.coefficient
    t = np.asarray(cp.balance, float)
    fscale = c0 * wref * height
    n_model = len(model.outputs)
    signals = list(plant.signals)
    su = cp.input_scale
    a_bare, b_all = model.without_dampers()[:2]
    bf_cols, g_rows, h_rows, cf_cols = [], [], [], []
    out_c, out_d, out_cf, offsets, names = [], [], [], [], []
    contacts, laws, port_names, wheels = [], [], [], []
    p_out = plant.c.shape[0]
    for tyre in model.tyres:
        b_f, d_f = model.tyre_force_columns(tyre)
        j0 = signals.index((tyre.wheel, 0))
        load = tyre.static_mass * gravity / fscale
        port = plant.n_ports + len(port_names)
        gp, hp_si = _tyre_force_rows(model, tyre, a_bare, b_all)
        bf_cols.append(b_f / t * c0)
        g_rows.append(gp * t / (c0 * wref))
        h_rows.append(hp_si * su / (c0 * wref))
        col = np.zeros(p_out)
        col[:n_model] = d_f * wref * c0
        cf_cols.append(col)
        law = PiecewiseAffine(np.array([-load]), np.array([-1.0, 0.0]),
                              np.array([-load, 0.0]), CONTACT_LABELS)
        laws.append({"during": law, "after": law})
        port_names.append(tyre.name)
        wheels.append(tyre.wheel)
        gate = None
        if tyre.damping > 0:
            # the compression delta / hb = c T x~ + y / hb, no force; contact only above
            # -W / (kt hb)
            gate = plant.n_ports + len(port_names)
            bf_cols.append(np.zeros(plant.n))
            g_rows.append(tyre.c * t)
            hg = np.zeros(len(signals))
            hg[j0] = 1.0
            h_rows.append(hg)
            cf_cols.append(np.zeros(p_out))
            edge = -tyre.static_mass * gravity / (tyre.stiffness * height)
            gate_law = PiecewiseAffine(np.array([edge]), np.zeros(2), np.zeros(2),
                                       GATE_LABELS)
            laws.append({"during": gate_law, "after": gate_law})
            port_names.append(f"{tyre.name}_gate")
            wheels.append(tyre.wheel)
        contacts.append(TyreContact(tyre.name, port, gate, load))
        # the total contact force: the dynamic force p = G x + H u with the correction,
        # plus the static load
        names.append(f"{tyre.name}_contact_force")
        out_c.append(gp * t)  # q / hb of G x, with x = hb T x~
        out_d.append(hp_si * su)
        out_cf.append(port)
        offsets.append(load * fscale / height)
    nt = len(contacts)
    ns = len(port_names)
    bf = np.hstack([plant.bf, np.column_stack(bf_cols)])
    g = np.vstack([plant.g, np.array(g_rows)])
    hh = np.vstack([plant.h, np.array(h_rows)])
    cf = np.hstack([plant.cf, np.column_stack(cf_cols)])
    # the new outputs: no damper force enters a tyre's force, its own correction does
    cf_new = np.zeros((nt, plant.n_ports + ns))
    for i, k in enumerate(out_cf):
        cf_new[i, k] = wref * c0
    c = np.vstack([plant.c, np.array(out_c)])
    dd = np.vstack([plant.d, np.array(out_d)])
    cf = np.vstack([cf, cf_new])
    base = np.zeros(p_out) if plant.offset is None else plant.offset
    offset = np.concatenate([base, offsets])
    out = HybridPlant(
        plant.name, plant.a, plant.bu, bf, g, hh, c, dd, cf, (*plant.outputs, *names),
        tuple(signals), plant.delays, (*plant.ports, *port_names),
        (*plant.port_wheels, *wheels), plant.energy, (*plant.tyres, *contacts), offset)
    return out, laws
