"""Event-driven exact integration of a plant with a switching damper over the bump.

The loop keeps the current mode (phase of the bump and damper region); the damper
objects stay stateless. Within a mode the plant is linear and its solution is exact
(:mod:`suspension_ctrl.hybrid.segments`). Each segment is searched on a grid finer
than its fastest oscillation:

* the first exit from the damper region (the relative velocity reaching a breakpoint)
  is bracketed by a sign change, or by an interval whose curvature bound does not
  exclude a root (then subdivided), and solved by Newton's method in the bracket to
  machine precision; the bump's end is a time event;
* the extremes of every output inside the segment are the segment's end values and
  the roots of the output's derivative (bracketed and solved the same way; intervals
  whose curvature bound could hide a larger value are subdivided);
* at a switch the next region is the one whose own dynamics carry the trajectory into
  it (first non-zero derivative of the relative velocity); if neither side does, the
  trajectory is held on the breakpoint (sliding, as with dry friction) and the run
  stops with a :class:`ChatteringError`, as it does when switches accumulate.

After the bump the stored energy can only fall, which bounds every later value of
every output; the run stops once no later value can exceed the extremes found, so the
peaks are exact with no time limit to choose.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from suspension_ctrl import validation as v
from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.hybrid.dampers import (
    SLIDING,
    Damper,
    ForceLaw,
    GatedLaw,
    PiecewiseAffine,
    acting_law,
)
from suspension_ctrl.hybrid.plants import HybridPlant, Plant, general_plant
from suspension_ctrl.hybrid.segments import Mode, Phase, build_mode, segment, versed_sine_phases

if TYPE_CHECKING:
    import pandas as pd
    from matplotlib.axes import Axes

_SAMPLES_PER_PERIOD = 8
_CHUNK = 96
#: After the bump, an undamped mode with several frequencies (no switch ends it) is
#: followed for this many periods of its slowest frequency before the run gives up.
_UNDAMPED_PERIODS = 200
#: Grid samples after the bump before a run that does not settle is given up.
_FINAL_SAMPLE_BUDGET = 400_000
_SUBDIVIDE = 8
_MAX_DEPTH = 8
_NEWTON_ITER = 60
#: Supported frequency ratios ``r = w / wn`` of the hybrid layer.
RATIO_RANGE = (3e-3, 1e4)
#: Most interval refinements of the peak search in one run.
_SUBDIVISION_BUDGET = 200_000
#: Differences below this fraction of a row's terms are rounding, not a larger extreme.
_NOISE = 1e-13


#: Modes shared between runs (sweeps rebuild the same matrices otherwise); read-only.
_MODE_CACHE: dict[tuple, Mode] = {}


class ChatteringError(SimulationError):
    """Switches accumulate in finite time (or the trajectory slides on a breakpoint)."""


@dataclass(frozen=True)
class SegmentRecord:
    """One exact segment: local solution of ``mode`` from ``state`` at ``start``.

    Times are ``theta = wn t``. ``region`` is the damper's region (an int) for a plant
    with one damper, the tuple of every damper's region otherwise.
    """

    start: float
    end: float
    phase: str
    region: int | tuple[int, ...]
    label: str
    state: np.ndarray

    @property
    def regions(self) -> tuple[int, ...]:
        """Every damper's region, as a tuple."""
        return self.region if isinstance(self.region, tuple) else (self.region,)


@dataclass(frozen=True)
class TyreFlights:
    """When a tyre in unilateral contact left the road and landed again.

    Attributes
    ----------
    lift_off, landing : ndarray
        Times of each flight's start and end, in the result's time unit.
    """

    lift_off: np.ndarray
    landing: np.ndarray

    @property
    def count(self) -> int:
        """Number of flights."""
        return int(self.lift_off.size)

    @property
    def airborne_time(self) -> float:
        """Total time off the road, in the result's time unit."""
        return float(np.sum(self.landing - self.lift_off))


@dataclass(frozen=True)
class HybridResponse:
    """Exact response of a plant with a switching damper over the bump.

    Attributes
    ----------
    plant : str
        ``"sdof"`` or ``"quarter-car"``.
    ratio : float
        ``r = w / wn`` [-].
    outputs : tuple of str
        Output names (see :mod:`suspension_ctrl.hybrid.plants`).
    segments : tuple of SegmentRecord
        The exact segments, in order.
    switch_times : ndarray
        Times of the damper switches (region changes, the bump's end excluded), in the
        result's time unit.
    switch_residuals : ndarray
        The event function (relative velocity minus the breakpoint crossed) at each
        switch, in velocity units of the plant.
    switch_ports : tuple of str
        The damper that switched at each switch (its port's name).
    phase_times : ndarray
        When the set of wheels on the bump changes (each wheel's bump start and end),
        in the result's time unit; the last is the end of the bump for the last wheel.
    modes : tuple of str
        Label of each segment's mode, ``"<phase>: <region>"``.
    maxima, minima : dict of str to float
        Largest and smallest value of each output over the run. The run stops once
        no later ``|q|`` can exceed the output's peak (:attr:`peaks`, exact over all
        ``t >= 0``) nor its residual peak (:attr:`residual`, unless that is below 1e-9
        of the peak); an extreme smaller than ``settle_bound`` could still be exceeded
        later.
    max_times, min_times : dict of str to float
        When they occur, in the result's time unit.
    primary, residual : dict of str to float
        Largest ``|q|`` during the bump (until the last wheel leaves it) and after.
    settle_bound : dict of str to float
        Bound on every later ``|q|`` when the run stopped (from the stored energy).
    time_unit : str
        ``"t/tp"`` for normalised results, ``"s"`` for physical ones.
    scales : dict of str to float
        Factor from the plant's normalised units to the reported ones, per output.
    flights : dict of str to TyreFlights
        For tyres in unilateral contact, each tyre's flights (empty otherwise).
    slots : tuple of str
        The plant's slots: its dampers, then any control law's gates
        (``<port>_body_gate``, ``<port>_wheel_gate``) and tyres.
    damper_slots : tuple of str
        The slots that are dampers (they exert a force and are not a tyre's).
    """

    plant: str
    ratio: float
    outputs: tuple[str, ...]
    segments: tuple[SegmentRecord, ...]
    switch_times: np.ndarray
    switch_residuals: np.ndarray
    modes: tuple[str, ...]
    maxima: dict[str, float]
    minima: dict[str, float]
    max_times: dict[str, float]
    min_times: dict[str, float]
    primary: dict[str, float]
    residual: dict[str, float]
    settle_bound: dict[str, float] = field(default_factory=dict)
    time_unit: str = "t/tp"
    scales: dict[str, float] = field(default_factory=dict)
    switch_ports: tuple[str, ...] = ()
    phase_times: np.ndarray = field(default_factory=lambda: np.zeros(0))
    flights: dict[str, TyreFlights] = field(default_factory=dict)
    slots: tuple[str, ...] = ()
    damper_slots: tuple[str, ...] = ()
    _time_scale: float = 1.0
    _modes: dict = field(default_factory=dict, repr=False)
    _end_theta: float = 0.0

    @property
    def lift_offs(self) -> int:
        """Number of flights of every tyre together (0 without unilateral contact)."""
        return sum(f.count for f in self.flights.values())

    @property
    def airborne_time(self) -> float:
        """Time off the road of every tyre together, in the result's time unit."""
        return float(sum(f.airborne_time for f in self.flights.values()))

    @property
    def peaks(self) -> dict[str, float]:
        """Largest ``|q|`` of each output over all ``t >= 0``."""
        return {k: max(self.maxima[k], -self.minima[k]) for k in self.outputs}

    @property
    def peak_times(self) -> dict[str, float]:
        """When each output's largest ``|q|`` occurs."""
        return {k: self.max_times[k] if self.maxima[k] >= -self.minima[k] else self.min_times[k]
                for k in self.outputs}

    def coefficient_switches(self, ports: Sequence[str] | None = None) -> np.ndarray:
        """Times at which a damper's coefficient changes, in the result's time unit.

        A damper's region change that leaves its coefficient as it was (a control law's
        two factors changing sign at once, or the hybrid law's two terms trading places)
        is not a switch; entering and leaving a sliding mode are.

        Parameters
        ----------
        ports : sequence of str, optional
            The slots to watch (default :attr:`damper_slots`).
        """
        names = list(self.slots)
        watch = [names.index(p) for p in (self.damper_slots if ports is None else ports)]
        times = []
        prev = None
        for rec in self.segments:
            coef = self._modes[(rec.phase, rec.regions)].coefficients
            cur = None if coef is None else coef[watch]
            if prev is not None and cur is not None and not np.array_equal(
                    prev, cur, equal_nan=True):
                times.append(rec.start)
            prev = cur
        return np.array(times) * self._time_scale

    @property
    def sliding(self) -> bool:
        """Whether the trajectory slides on a control law's switching surface somewhere
        (the peaks are then Filippov's solution's)."""
        return any(self._modes[(s.phase, s.regions)].sliding for s in self.segments)

    @property
    def sliding_time(self) -> float:
        """Time spent sliding, in the result's time unit."""
        return sum(s.end - s.start for s in self.segments
                   if self._modes[(s.phase, s.regions)].sliding) * self._time_scale

    @property
    def segment_starts(self) -> np.ndarray:
        """Start of each exact segment in the result's time unit: the solution is smooth
        between two of them (every switch, phase change and flight event is one)."""
        return np.array([s.start for s in self.segments]) * self._time_scale

    @property
    def run_end(self) -> float:
        """End of the exact solution in the result's time unit (see ``until``)."""
        return self.segments[-1].end * self._time_scale

    @property
    def bump_end(self) -> float:
        """The bump's end in the result's time unit."""
        return self._end_theta * self._time_scale

    def evaluate(self, time: np.ndarray) -> dict[str, np.ndarray]:
        """Every output at ``time`` (the result's unit), exactly, from the segments.

        Times must lie within the run (up to :attr:`run_end`).
        """
        t = v.as_float_array("time", time)
        theta = np.atleast_1d(t) / self._time_scale
        if theta.size and theta.max() > self.segments[-1].end * (1 + 1e-12):
            raise ParameterError(
                f"`time`: the run ends at {self.run_end:.6g} {self.time_unit} (its peaks were "
                f"settled there), got {float(np.max(t)):.6g}; simulate with "
                "`until=` to continue the exact solution further"
            )
        out = np.zeros((len(self.outputs), theta.size))
        starts = np.array([s.start for s in self.segments])
        which = np.clip(np.searchsorted(starts, theta, side="right") - 1, 0, None)
        which[theta < 0] = -1
        order = np.argsort(which, kind="stable")
        keys, first = np.unique(which[order], return_index=True)
        bounds = np.append(first, order.size)
        for k, lo, hi in zip(keys, bounds[:-1], bounds[1:], strict=True):
            if k < 0:
                continue
            sel = order[lo:hi]
            rec = self.segments[k]
            mode = self._modes[(rec.phase, rec.regions)]
            seg = segment(mode, rec.state, self.ratio)
            out[:, sel] = seg.values(theta[sel] - rec.start, 0)[mode.n_ports:]
        return {name: out[j] * self.scales.get(name, 1.0)
                for j, name in enumerate(self.outputs)}

    def to_pandas(self, time: np.ndarray) -> pd.DataFrame:
        """Time history at ``time`` as a table (column ``time`` plus the outputs)."""
        import pandas as pd

        data = self.evaluate(time)
        return pd.DataFrame({"time": np.asarray(time, float), **data})

    def plot(self, outputs: Sequence[str] | None = None, time: np.ndarray | None = None,
             ax: Axes | None = None, **kwargs: Any) -> Axes:
        """Plot outputs against time, switch times marked. Returns the axes.

        ``outputs`` defaults to ``acceleration`` when the result has it, else its first
        output.
        """
        import matplotlib.pyplot as plt

        if outputs is None:
            outputs = ("acceleration",) if "acceleration" in self.outputs else self.outputs[:1]

        if ax is None:
            _, ax = plt.subplots()
        if time is None:
            time = np.linspace(0.0, self.run_end, 2000)
        data = self.evaluate(time)
        for name in outputs:
            if name not in data:
                raise ParameterError(f"`outputs`: unknown output {name!r}; have {self.outputs}")
            ax.plot(time, data[name], label=name.replace("_", " "), **kwargs)
        for t in self.switch_times:
            if t <= time[-1]:
                ax.axvline(t, color="0.8", lw=0.6, zorder=0)
        ax.axvline(self.bump_end, color="0.5", ls="--", lw=0.8, zorder=0)
        ax.set_xlabel(f"time [{self.time_unit}]")
        ax.set_ylabel("normalised response" if self.time_unit == "t/tp" else "response [SI]")
        ax.legend()
        return ax


# --- the loop ----------------------------------------------------------------------


def _derivatives(mode: Mode, w: np.ndarray, port: int = 0, order: int = 5) -> np.ndarray:
    """Relative velocity of damper ``port`` and its derivatives ``0..order`` at ``w``."""
    out = np.empty(order + 1)
    row = mode.cw[port]
    x = w
    for k in range(order + 1):
        out[k] = row @ x
        x = mode.m @ x
    return out


def _leaves(mode: Mode, w: np.ndarray, sign: float, port: int = 0) -> bool | None:
    """Whether damper ``port``'s relative velocity moves in direction ``sign`` from ``w``.

    ``None`` when every derivative up to order 5 vanishes (no direction).
    """
    d = _derivatives(mode, w, port)
    scale = float(mode.row_norm[port]) * float(np.sqrt(w @ w))
    mnorm = mode.m_norm
    for k in range(1, d.size):
        if abs(d[k]) > 1e-10 * scale * mnorm**k:
            return bool(np.sign(d[k]) == sign)
    return None


#: :func:`_plant_tables` by the plant's identity (a sweep runs one plant at many speeds).
_PLANT_TABLES: dict[int, tuple[HybridPlant, tuple]] = {}


def _plant_tables(plant: HybridPlant) -> tuple[int, np.ndarray, np.ndarray]:
    """The plant's hash (:meth:`HybridPlant.key`) and the energy norms of its output and
    velocity rows, ``sqrt(c P^-1 c^T)``."""
    hit = _PLANT_TABLES.get(id(plant))
    if hit is not None and hit[0] is plant:
        return hit[1]
    pinv = np.linalg.inv(plant.energy)
    norm_c = np.sqrt(np.abs(np.einsum("ij,jk,ik->i", plant.c, pinv, plant.c)))
    norm_g = np.sqrt(np.abs(np.einsum("ij,jk,ik->i", plant.g, pinv, plant.g)))
    tables = (plant.key(), norm_c, norm_g)
    if len(_PLANT_TABLES) > 256:
        _PLANT_TABLES.clear()
    _PLANT_TABLES[id(plant)] = (plant, tables)
    return tables


class _Run:
    def __init__(self, plant: HybridPlant, laws: Sequence[dict[str, PiecewiseAffine]],
                 ratio: float, max_switches: int, phases: list[Phase]) -> None:
        self.plant = plant
        self.nport = plant.n_ports
        self.r = ratio
        self.phases = phases
        self.end = phases[-1].start  # the last wheel leaves the bump
        # each phase's law of each damper: "during" while its own wheel is on the bump
        self.phase_laws = [
            tuple(laws[p]["during" if ph.on[plant.port_wheels[p]] else "after"]
                  for p in range(self.nport))
            for ph in phases]
        self.modes: dict[tuple[str, tuple[int, ...]], Mode] = {}
        self._by_index: dict[tuple[int, tuple[int, ...]], Mode] = {}
        self.final_samples = 0
        self.max_switches = max_switches
        self.theta = 0.0
        self.settle_bound = np.full(len(plant.outputs), np.inf)
        self.subdivisions = 0
        #: intervals left in doubt until the extremes are final (see :func:`_extremes`)
        self.deferred: list | None = []
        p = len(plant.outputs)
        self.vmax = np.full((2, p), -np.inf)
        self.vmin = np.full((2, p), np.inf)
        self.tmax = np.zeros((2, p))
        self.tmin = np.zeros((2, p))
        if plant.energy is None:
            raise ParameterError("the plant has no energy matrix: the run could not stop")
        self.plant_key, norm_c, norm_g = _plant_tables(plant)
        after = self.phase_laws[-1]
        slopes = np.array([law.max_slope for law in after])
        jumps = np.array([law.jump for law in after])
        # a tyre in contact that cannot leave the road again exerts no correction
        tyre_slots = list(plant.contact_ports)
        slopes[tyre_slots] = 0.0
        jumps[tyre_slots] = 0.0
        self.bound_k = norm_c + np.abs(plant.cf) @ (slopes * norm_g)
        self.bound_f = np.abs(plant.cf) @ jumps
        self.bound_offset = (np.zeros(p) if plant.offset is None else np.abs(plant.offset))
        self.tyre_norm = np.array([norm_g[t.port] for t in plant.tyres])
        self.tyre_load = np.array([t.load for t in plant.tyres])
        # a damped tyre stays on the road only while its compression also stays above
        # its gate's edge (-load / kt): the gates' rows and the edges' distances from 0
        gates = [t.gate for t in plant.tyres if t.gate is not None]
        self.gate_norm = np.array([norm_g[j] for j in gates])
        self.gate_room = np.array([abs(float(after[j].edges[0])) for j in gates])
        self.region: tuple[int, ...] = ()

    def velocity(self, phase_i: int, w: np.ndarray) -> np.ndarray:
        """Every damper's relative velocity at ``w`` in phase ``phase_i``."""
        ph = self.phases[phase_i]
        pl = self.plant
        n = pl.n
        return pl.g @ w[:n] + pl.h @ (ph.uc * w[n] + ph.us * w[n + 1] + ph.u0 * w[n + 2])

    def mode(self, phase_i: int, region: tuple[int, ...]) -> Mode:
        key = (phase_i, region)
        if key not in self._by_index:
            laws = self.phase_laws[phase_i]
            acting = [acting_law(law, region) for law in laws]
            ph = self.phases[phase_i]
            shared = (self.plant_key, ph.label, ph.generator, ph.u0.tobytes(), ph.uc.tobytes(),
                      ph.us.tobytes(), region if SLIDING in region else None,
                      *((float(law.slopes[k]), float(law.intercepts[k]), *law.bounds(k),
                         law.labels[k]) for law, k in zip(
                             acting, (0 if k == SLIDING else k for k in region),
                             strict=True)),
                      self.r if ph.generator == "sine" else None)
            mode = _MODE_CACHE.get(shared)
            if mode is None:
                if len(_MODE_CACHE) > 4096:
                    _MODE_CACHE.clear()
                mode = build_mode(self.plant, ph, laws, region, self.r)
                _MODE_CACHE[shared] = mode
            self._by_index[key] = mode
            self.modes[(ph.label, region)] = mode
        return self._by_index[key]

    def choose(self, phase_i: int, region: tuple[int, ...], port: int, w: np.ndarray,
               vel: float, moving: float | None) -> int:
        """Region of damper ``port`` to continue in from ``w`` (the others' regions as in
        ``region``) with its relative velocity ``vel``."""
        law = self.phase_laws[phase_i][port]
        k = law.region(vel)
        edges = law.edges
        on = np.flatnonzero(np.abs(edges - vel) <= 1e-12 * max(1.0, abs(vel)))
        if on.size == 0:
            return k
        e = int(on[0])
        above, below = e + 1, e

        def with_port(j: int) -> tuple[int, ...]:
            return tuple(j if q == port else x for q, x in enumerate(region))

        up = _leaves(self.mode(phase_i, with_port(above)), w, +1.0, port)
        down = _leaves(self.mode(phase_i, with_port(below)), w, -1.0, port)
        name = self.plant.ports[port]
        which = "" if self.nport == 1 else f" {name!r}"
        if moving is not None:
            first = (above, below) if moving > 0 else (below, above)
            ok = {above: up, below: down}
            for cand in first:
                if ok[cand] is not False:
                    break
            else:
                if self.can_slide(phase_i, region, port, w):
                    return SLIDING
                raise ChatteringError(
                    f"at theta = {self.theta:.12g} the trajectory is held on the damper"
                    f"{which}'s breakpoint v = {edges[e]:g}: neither side's dynamics leave it "
                    "(the force jumps there, as with dry friction); the exact event-driven "
                    "solution would chatter"
                )
            return cand
        if up is True:
            return above
        if down is True:
            return below
        if up is None and down is None:
            return above
        if self.can_slide(phase_i, region, port, w):
            return SLIDING
        raise ChatteringError(
            f"at theta = {self.theta:.12g} the trajectory is held on the breakpoint "
            f"v = {edges[e]:g} of the damper{which} from the start"
        )

    def held_by(self, phase_i: int, gate: int) -> int | None:
        """The damper slot whose gated law ``gate`` switches, if any."""
        for p, law in enumerate(self.phase_laws[phase_i]):
            if isinstance(law, GatedLaw) and gate in law.gates:
                return p
        return None

    def can_slide(self, phase_i: int, region: tuple[int, ...], port: int,
                  w: np.ndarray) -> bool:
        """Whether slot ``port``, a gate neither side of whose surface the trajectory
        leaves, is held on it by the damper it gates: Filippov's force lies between the
        two sides' (the sliding mode's events start on their right sides)."""
        p = self.held_by(phase_i, port)
        if p is None:
            return False
        trial = tuple(SLIDING if q == port else x for q, x in enumerate(region))
        mode = self.mode(phase_i, trial)
        vals = mode.cw[[p, port]] @ w
        lo, hi = mode.lo[[p, port]], mode.hi[[p, port]]
        tol = 1e-10 * (np.abs(mode.cw[[p, port]]) @ np.abs(w) + 1e-300)
        return bool(np.all(vals >= lo - tol) and np.all(vals <= hi + tol))

    def choose_all(self, phase_i: int, w: np.ndarray, vel: np.ndarray) -> tuple[int, ...]:
        """Every damper's region from ``w`` (at a phase's start: none is moving)."""
        laws = self.phase_laws[phase_i]
        region = tuple(law.region(float(x)) for law, x in zip(laws, vel, strict=True))
        for _ in range(self.nport + 1):  # a damper's direction may hang on the others'
            new = region
            for p in range(self.nport):
                new = tuple(self.choose(phase_i, new, p, w, float(vel[p]), None) if q == p
                            else x for q, x in enumerate(new))
            if new == region:
                break
            region = new
        return region

    def best(self) -> tuple[np.ndarray, np.ndarray]:
        return self.vmax.max(axis=0), self.vmin.min(axis=0)


def _newton_root(seg, sign: float, edge: float, a: float, b: float, row: int = 0) -> float:
    """Root of ``sign (v - edge)`` in ``[a, b]`` where it goes from > 0 to <= 0 (``v`` is
    row ``row``)."""
    idx = np.full(1, row, int)
    lo, hi = a, b
    t = 0.5 * (a + b)
    for _ in range(_NEWTON_ITER):
        val, rate = seg.value_slope(row, t)
        f = sign * (val - edge)
        if f > 0:
            lo = t
        else:
            hi = t
        if f == 0:
            return t
        df = sign * rate
        step = t - f / df if df != 0 else np.nan
        # converged when Newton's own step is at rounding (it may then touch the
        # bracket's end: no bisection from there)
        if abs(step - t) <= 2e-16 * max(abs(t), 1.0) or hi - lo <= 4e-16 * max(abs(t), 1.0):
            return _exit_side(seg, idx, sign, edge, min(max(step, lo), hi), hi)
        if not (lo < step < hi):
            step = 0.5 * (lo + hi)
        t = step
    return _exit_side(seg, idx, sign, edge, t, hi)


def _exit_side(seg, idx, sign: float, edge: float, t: float, hi: float) -> float:
    """The first float at or after ``t`` (up to ``hi``) where ``sign (v - edge) <= 0``."""
    for _ in range(4):
        if t >= hi or sign * (seg.rows(idx, np.array([t]), 0)[0] - edge) <= 0:
            return min(t, hi)
        t = float(np.nextafter(t, np.inf))
    return t


def _first_exit(seg, tau: np.ndarray, vel: np.ndarray, dvel: np.ndarray, mode: Mode,
                start_edges: Sequence[float | None] | None
                ) -> tuple[float, int, float] | None:
    """First time in ``tau`` any damper's relative velocity leaves its region.

    ``vel`` and ``dvel`` are ``(P, T)``: each damper's relative velocity and its rate.
    Returns ``(time, damper, edge)`` or ``None``.
    """
    best: tuple[float, int, float] | None = None
    for p in range(mode.n_ports):
        start_edge = None if start_edges is None else start_edges[p]
        for edge, sign in ((float(mode.lo[p]), 1.0), (float(mode.hi[p]), -1.0)):
            if not math.isfinite(edge):
                continue
            s = sign * (vel[p] - edge)
            floor = 0.0
            if start_edge is not None and edge == start_edge and tau[0] == 0.0:
                floor = _NOISE * max(float(seg.scale[p]), abs(edge))
            limit = best[0] if best else np.inf
            hit = _first_crossing(seg, tau, s, sign * dvel[p], sign, edge, limit, floor=floor,
                                  row=p)
            if hit is not None and (best is None or hit < best[0]):
                best = (hit, p, edge)
    return best


def _first_crossing(seg, tau, s, ds, sign, edge, limit, depth: int = 0,
                    floor: float = 0.0, row: int = 0) -> float | None:
    """First root of ``s = sign (v - edge)`` on grid ``tau`` (``s[0] > 0``; ``ds = s'``).

    With ``floor > 0`` the run starts on the edge: while ``|s| <= floor`` (rounding:
    the relative velocity may leave the edge as slowly as ``theta^3``) it is still on it.
    """
    if floor > 0:
        s = s.copy()
        off = np.flatnonzero(np.abs(s) > floor)
        first = off[0] if off.size else s.size
        s[:first] = np.abs(s[:first]) + 1e-300
    if s[0] <= 0:
        return float(tau[0])
    neg = np.flatnonzero(s[1:] <= 0)
    stop = neg[0] if neg.size else tau.size - 1
    # intervals before the first sign change where two roots are not excluded: s could
    # reach zero (curvature bound) and s' could vanish (its own curvature bound)
    if stop and depth < _MAX_DEPTH:
        ta, tb = tau[:stop], tau[1:stop + 1]
        h2 = (tb - ta) ** 2 / 8.0
        low = np.minimum(s[:stop], s[1:stop + 1])
        flat = (np.sign(ds[:stop]) * np.sign(ds[1:stop + 1]) <= 0)
        cand = np.flatnonzero(flat | (low <= 0))
        if cand.size:
            b2 = seg.bound(ta[cand], tb[cand], 2)[row] * h2[cand]
            cand = cand[low[cand] <= b2]
        if cand.size:
            for i in cand:
                if tau[i] >= limit:
                    break
                sub = np.linspace(tau[i], tau[i + 1], _SUBDIVIDE + 1)
                ss = sign * (seg.values(sub, 0)[row] - edge)
                dss = sign * seg.values(sub, 1)[row]
                ss[0] = s[i]
                hit = _first_crossing(seg, sub, ss, dss, sign, edge, limit, depth + 1,
                                      floor=floor if i == 0 else 0.0, row=row)
                if hit is not None:
                    return hit
    if not neg.size:
        return None
    i = stop
    if tau[i] >= limit:
        return None
    return _newton_root(seg, sign, edge, float(tau[i]), float(tau[i + 1]), row)


#: Newton steps of :func:`_turn_roots` before the bracketed method takes over.
_TURN_STEPS = 8


def _turn_roots(seg, rows: np.ndarray, lo: np.ndarray, hi: np.ndarray, glo: np.ndarray,
                ghi: np.ndarray) -> np.ndarray:
    """Where the rate of row ``rows[i]`` of ``seg`` vanishes in ``[lo[i], hi[i]]`` (it
    changes sign there: ``glo``, ``ghi``).

    Newton's method from the regula-falsi point: on these short intervals (a twelfth of
    the fastest period) it converges in a few steps; the value at the root is then
    exact to rounding, its error being quadratic in the time's. Should an iterate leave
    its bracket, or not settle, the bracketed method solves them all.
    """
    t = lo - glo * (hi - lo) / (ghi - glo)
    for _ in range(_TURN_STEPS):
        g, dg = seg.rows_pair(rows, t, 1)
        with np.errstate(divide="ignore", invalid="ignore"):
            new = t - g / dg
        if not np.all((new >= lo) & (new <= hi)):
            break
        done = np.all(np.abs(new - t) <= 1e-12 * np.maximum(np.abs(new), 1.0))
        t = new
        if done:
            return t
    from suspension_ctrl.roots import bracketed_newton

    def slope(a, tt):
        return seg.rows_pair(rows[a], tt, 1)

    return bracketed_newton(slope, lo, hi, glo, ghi, step_tol=1e-15, width_tol=4e-16,
                            max_iter=40)[0]


def _extremes(run: _Run, phase_i: int, seg, tau: np.ndarray, vals: np.ndarray,
              d1: np.ndarray, t0: float, gaps: np.ndarray | None = None,
              d2: np.ndarray | None = None) -> None:
    """Update the running extremes with the segment's values on ``[tau[0], tau[-1]]``.

    ``tau`` is increasing; with ``gaps`` (a mask over its intervals) the intervals
    marked are not searched (they join separate sub-grids of intervals in doubt, which
    are refined together).
    """
    npt = run.nport
    q, dq = vals[npt:], d1[npt:]
    p = q.shape[0]
    jmax, jmin = np.argmax(q, axis=1), np.argmin(q, axis=1)
    rows = np.arange(p)
    for j_arr, target, tt, better in ((jmax, run.vmax, run.tmax, np.greater),
                                      (jmin, run.vmin, run.tmin, np.less)):
        val = q[rows, j_arr]
        upd = better(val, target[phase_i])
        target[phase_i, upd] = val[upd]
        tt[phase_i, upd] = t0 + tau[j_arr[upd]]
    # interior extremes: sign changes of q' (not of rounding noise: a row that is
    # constant in this mode, such as a flying tyre's contact force, has none)
    turns = np.sign(dq[:, :-1]) * np.sign(dq[:, 1:]) < 0
    if gaps is not None:
        turns &= ~gaps
    hi_run, lo_run = run.best()
    size = np.maximum(seg.scale[npt:], np.where(np.isfinite(hi_run), np.abs(hi_run), 0.0))
    size = np.maximum(size, np.where(np.isfinite(lo_run), np.abs(lo_run), 0.0))
    slope_noise = (_NOISE * size * max(float(seg.fastest), 1.0))[:, None]
    # a slope zero to rounding at an end (a run starting from rest) is not bracketed:
    # the end's value is a sample already, and the cubic bound below checks the rest
    quiet = np.minimum(np.abs(dq[:, :-1]), np.abs(dq[:, 1:])) <= slope_noise
    turns &= ~quiet
    rr, ii = np.nonzero(turns)
    if rr.size:
        # a turn changes the phase's extremes only where the curvature bound lets it
        # pass them: q <= max(q_a, q_b) + max|q''| h^2 / 8 on the interval
        is_max = dq[rr, ii] > 0  # q' from + to -
        ta_t, tb_t = tau[ii], tau[ii + 1]
        reach = seg.bound(ta_t, tb_t, 2)[rr + npt, np.arange(rr.size)] * (
            (tb_t - ta_t) ** 2 / 8.0)
        qa_t, qb_t = q[rr, ii], q[rr, ii + 1]
        live = np.where(is_max, np.maximum(qa_t, qb_t) + reach > run.vmax[phase_i, rr],
                        np.minimum(qa_t, qb_t) - reach < run.vmin[phase_i, rr])
        rr, ii = rr[live], ii[live]
    if rr.size:
        root = _turn_roots(seg, rr + npt, tau[ii], tau[ii + 1], dq[rr, ii], dq[rr, ii + 1])
        val = seg.rows(rr + npt, root, 0)
        for sgn, target, tt in ((1.0, run.vmax, run.tmax), (-1.0, run.vmin, run.tmin)):
            order = np.argsort(sgn * val)  # ascending; last write wins = most extreme
            for k in order:
                j = rr[k]
                if sgn * val[k] > sgn * target[phase_i, j]:
                    target[phase_i, j] = val[k]
                    tt[phase_i, j] = t0 + root[k]
    # intervals without a sign change of q' that could still hide a larger value: the
    # cubic Taylor bounds from either end (third derivative at most M3) must stay below
    # the best value found
    if tau.size < 2:
        return
    ta, tb = tau[:-1], tau[1:]
    no_change = (np.sign(dq[:, :-1]) * np.sign(dq[:, 1:]) > 0) | (quiet & ~turns)
    if gaps is not None:
        no_change &= ~gaps
    if not no_change.any():
        return
    h = tb - ta
    m3 = seg.bound(ta, tb, 3)[npt:]
    d2 = (seg.values(tau, 2) if d2 is None else d2)[npt:]
    noise = (_NOISE * seg.scale[npt:])[:, None]
    hi_best, lo_best = run.best()
    # cheap screen: the linear interpolant plus a curvature bound
    m2 = np.maximum(np.abs(d2[:, :-1]), np.abs(d2[:, 1:])) + 0.5 * m3 * h[None, :]
    b2 = m2 * (h * h / 8.0)[None, :]
    up = no_change & (np.maximum(q[:, :-1], q[:, 1:]) + b2 > hi_best[:, None] + noise)
    down = no_change & (np.minimum(q[:, :-1], q[:, 1:]) - b2 < lo_best[:, None] - noise)
    if not (up.any() or down.any()):
        return
    rows_u, cols_u = np.nonzero(up)
    rows_d, cols_d = np.nonzero(down)
    # every pair (up and down), its values signed so that the bound is on sgn q
    nu = rows_u.size
    rr = np.concatenate([rows_u, rows_d])
    cc = np.concatenate([cols_u, cols_d])
    sg = np.concatenate([np.ones(nu), -np.ones(rows_d.size)])
    qa, qb = sg * q[rr, cc], sg * q[rr, cc + 1]
    cand = _Doubt(phase_i, seg, t0, ta[cc], tb[cc], rr, sg, np.maximum(qa, qb) + b2[rr, cc],
                  noise[rr, 0], qa, qb, sg * dq[rr, cc], sg * dq[rr, cc + 1],
                  sg * d2[rr, cc], sg * d2[rr, cc + 1], m3[rr, cc])
    if run.deferred is not None:
        # while the run goes on its extremes only grow: an interval in doubt now is
        # searched once they are final (most of them, near a start from rest, are then
        # below the peak by far)
        run.deferred.append(cand)
        return
    hits = _in_doubt(cand, hi_best, lo_best)
    if hits is None:
        return
    a, idx = np.unique(hits[0], return_index=True)
    b = hits[1][idx]
    keep = (b - a) >= 1e-9 * max(abs(tau[-1]), 1.0)
    if keep.any():
        _refine(run, phase_i, seg, a[keep], b[keep], t0)


@dataclass
class _Doubt:
    """Intervals ``[ta, tb]`` of a segment where the curvature bound ``reach`` on ``sgn
    q`` of output ``rows`` exceeded the extremes found when they were sampled, with
    what the cubic bound needs: the values, rates and second derivatives at both ends
    (signed) and a bound ``m3`` on the third derivative."""

    phase_i: int
    seg: object
    t0: float
    ta: np.ndarray
    tb: np.ndarray
    rows: np.ndarray
    sgn: np.ndarray
    reach: np.ndarray
    noise: np.ndarray
    qa: np.ndarray
    qb: np.ndarray
    da: np.ndarray
    db: np.ndarray
    ca: np.ndarray
    cb: np.ndarray
    m3: np.ndarray


#: The array fields of :class:`_Doubt`, in order.
_DOUBT_ARRAYS = ("ta", "tb", "rows", "sgn", "reach", "noise", "qa", "qb", "da", "db", "ca",
                 "cb", "m3")


def _in_doubt(dbt: _Doubt, hi_best: np.ndarray, lo_best: np.ndarray,
              owner: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """The intervals of ``dbt`` whose cubic Taylor bounds from either end (the third
    derivative at most ``m3``) can pass the extremes ``hi_best``, ``lo_best``: their
    ends and ``owner`` of each (``None`` when there is none)."""
    from suspension_ctrl.roots import cubic_max

    best = np.where(dbt.sgn > 0, hi_best[dbt.rows], -lo_best[dbt.rows]) + dbt.noise
    on = np.flatnonzero(dbt.reach > best)
    if not on.size:
        return None
    h = dbt.tb[on] - dbt.ta[on]
    both = cubic_max(np.concatenate([dbt.qa[on], dbt.qb[on]]),
                     np.concatenate([dbt.da[on], -dbt.db[on]]),
                     np.concatenate([dbt.ca[on], dbt.cb[on]]),
                     np.tile(dbt.m3[on], 2), np.tile(h, 2))
    hit = on[np.minimum(both[:on.size], both[on.size:]) > best[on]]
    if not hit.size:
        return None
    return dbt.ta[hit], dbt.tb[hit], (np.zeros(hit.size, int) if owner is None
                                      else owner[hit])


def _resolve_doubts(run: _Run) -> None:
    """Search the intervals left in doubt against the run's final extremes."""
    pending, run.deferred = run.deferred or [], None
    if not pending:
        return
    hi_best, lo_best = run.best()
    # every segment's pairs screened together; their intervals then refined by segment
    owner = np.concatenate([np.full(d.rows.size, k) for k, d in enumerate(pending)])
    joined = _Doubt(0, None, 0.0, *(np.concatenate([getattr(d, f) for d in pending])
                                     for f in _DOUBT_ARRAYS))
    hits = _in_doubt(joined, hi_best, lo_best, owner)
    if hits is None:
        return
    a_all, b_all, who = hits
    by_seg: dict[int, list[int]] = {}
    for k, dbt in enumerate(pending):
        by_seg.setdefault(id(dbt.seg), []).append(k)
    for ks in by_seg.values():
        sel = np.isin(who, ks)
        a, b = a_all[sel], b_all[sel]
        keep = (b - a) >= 1e-9 * max(abs(b.max(initial=0.0)), 1.0)
        a, b = a[keep], b[keep]
        if not a.size:
            continue
        a, idx = np.unique(a, return_index=True)
        first = pending[ks[0]]
        _refine(run, first.phase_i, first.seg, a, b[idx], first.t0)


def _refine(run: _Run, phase_i: int, seg, ta: np.ndarray, tb: np.ndarray, t0: float
            ) -> None:
    """Search the intervals ``[ta, tb]`` of ``seg`` on a finer grid, together."""
    run.subdivisions += ta.size
    if run.subdivisions > _SUBDIVISION_BUDGET:
        raise SimulationError(
            f"the exact peak search near theta = {t0 + ta[0]:.6g} needed more than "
            f"{_SUBDIVISION_BUDGET} refinements; the model is outside what the search handles"
        )
    # every interval in doubt on a finer grid, searched together
    frac = np.linspace(0.0, 1.0, _SUBDIVIDE + 1)
    sub = (ta[:, None] + (tb - ta)[:, None] * frac[None, :]).ravel()
    sub.reshape(ta.size, -1)[:, -1] = tb
    joins = np.zeros(sub.size - 1, bool)
    joins[_SUBDIVIDE::_SUBDIVIDE + 1] = True
    vals, d1, d2 = seg.derivs(sub, 2)
    _extremes(run, phase_i, seg, sub, vals, d1, t0, joins, d2=d2)



def _grid(seg, a: float, b: float) -> np.ndarray:
    h = TWO_PI / max(seg.fastest, 1e-12) / _SAMPLES_PER_PERIOD
    n = max(int(math.ceil((b - a) / h)), 1)
    return np.linspace(a, b, n + 1)


def run_exact(plant: HybridPlant, laws: Sequence[dict[str, PiecewiseAffine]], ratio: float,
              *, max_switches: int = 20000, until: float = 0.0,
              phases: list[Phase] | None = None
              ) -> tuple[_Run, list[SegmentRecord], list, list[Phase]]:
    """Event-driven exact solution; returns the run state, segments, switches and phases.

    ``phases`` are the road's (:func:`~suspension_ctrl.hybrid.segments.versed_sine_phases`
    by default, :func:`~suspension_ctrl.hybrid.segments.ramp_phases` for a road linear
    between knots); the first starts at 0 with the generator at ``(1, 0, 1)`` for the
    versed sine, ``(0, 0, 1)`` for ramps.
    ``laws[p]`` is damper ``p``'s law in each phase (``"during"`` while its own wheel is
    on the bump, ``"after"`` otherwise). A switch is ``(theta, residual, damper)``.
    """
    if phases is None:
        phases = versed_sine_phases(plant, ratio)
    run = _Run(plant, laws, ratio, max_switches, phases)
    n = plant.n
    npt = plant.n_ports
    w = np.zeros(n + 3)
    pi = 0
    phase = phases[0]
    w[n:n + 2] = _generator_start(phase, ratio)  # (cos(0), sin(0)) for the versed sine
    w[n + 2] = 1.0
    theta = 0.0
    run.theta = 0.0
    vel = run.velocity(pi, w)
    region = run.choose_all(pi, w, vel)
    start_edges = [_edge_at(law, float(x)) for law, x in zip(run.phase_laws[pi], vel,
                                                             strict=True)]
    segments: list[SegmentRecord] = []
    switches: list[tuple[float, float, int]] = []
    tiny_run = np.zeros(max(npt, 1), int)

    def label(reg: tuple[int, ...]) -> int | tuple[int, ...]:
        return reg[0] if npt == 1 else reg

    while True:
        run.region = region
        mode = run.mode(pi, region)
        seg = segment(mode, w, ratio)
        segments.append(SegmentRecord(theta, theta, phase.label, label(region), mode.label,
                                      w.copy()))
        phase_i = 1 if phase.final else 0
        local = 0.0
        chunk_h = TWO_PI / max(seg.fastest, 1e-12) / _SAMPLES_PER_PERIOD * _CHUNK
        covered_undamped = 0.0
        exit_hit = None
        while True:
            end_local = local + chunk_h
            if not phase.final:
                end_local = min(end_local, phase.end - theta)
            tau = _grid(seg, local, end_local)
            vals, d1, d2 = seg.derivs(tau, 2)
            hit = _first_exit(seg, tau, vals[:npt], d1[:npt], mode,
                              start_edges if local == 0.0 else None)
            if hit is not None:
                t_hit = hit[0]
                keep = tau < t_hit
                tail = seg.derivs(np.array([t_hit]), 2)
                tau_in = np.append(tau[keep], t_hit)
                vals_in = np.hstack([vals[:, keep], tail[0]])
                d1_in = np.hstack([d1[:, keep], tail[1]])
                d2_in = np.hstack([d2[:, keep], tail[2]])
                _extremes(run, phase_i, seg, tau_in, vals_in, d1_in, theta, d2=d2_in)
                exit_hit = hit
                local = t_hit
                break
            _extremes(run, phase_i, seg, tau, vals, d1, theta, d2=d2)
            local = end_local
            if not phase.final and theta + local >= phase.end * (1 - 1e-15):
                break
            if phase.final:
                if theta + local >= until and _settled(run, seg.state(local)):
                    break
                run.final_samples += tau.size
                if run.final_samples > _FINAL_SAMPLE_BUDGET and theta + local >= until:
                    lam = np.linalg.eigvals(mode.m[:n, :n])
                    lam = lam[np.abs(lam) > 0]
                    zeta = float(np.min(-lam.real / np.abs(lam))) if lam.size else 0.0
                    raise SimulationError(
                        f"after the bump the response decays too slowly for an exact peak "
                        f"search (mode {mode.label}: least damping ratio {zeta:.2g}, a "
                        f"damper in a region with little damping); stopped after "
                        f"{_FINAL_SAMPLE_BUDGET:,} samples")
                if not mode.damped:
                    covered_undamped += end_local - tau[0]
                    if mode.frequencies.size <= 1 and theta + local >= until and (
                        covered_undamped >= TWO_PI / max(mode.frequencies.max(initial=1e-12),
                                                         1e-12)
                    ):
                        run.settle_bound = np.zeros(len(plant.outputs))
                        break  # periodic with no switch in a whole period
                    slowest = max(float(mode.frequencies.min(initial=1.0)), 1e-12)
                    if covered_undamped > _UNDAMPED_PERIODS * TWO_PI / slowest:
                        raise SimulationError(
                            "undamped motion after the bump with several frequencies (a "
                            f"damper in a region without damping: {mode.label}): the exact "
                            "peak search has no end; add damping"
                        )
        w_end = seg.state(local)
        segments[-1] = SegmentRecord(theta, theta + local, phase.label, label(region),
                                     mode.label, segments[-1].state)
        theta = theta + local
        run.theta = theta
        if exit_hit is None:
            if not phase.final:
                # a wheel reaches or leaves the bump (or a knot of the road): the inputs
                # change; the generator runs on until the last wheel is off
                pi += 1
                phase = phases[pi]
                w = w_end.copy()
                theta = phase.start
                run.theta = theta
                w[n:n + 2] = _generator_start(phase, ratio)
                vel = run.velocity(pi, w)
                region = run.choose_all(pi, w, vel)
                start_edges = [_edge_at(law, float(x))
                               for law, x in zip(run.phase_laws[pi], vel, strict=True)]
                continue
            break
        _, port, edge = exit_hit
        moving = 1.0 if edge == mode.hi[port] else -1.0
        w = w_end
        held = next(((g, p) for g, p in mode.sliding if port in (g, p)), None)
        if held is not None:
            # Filippov's force reached one side's c z': the gate leaves its surface to
            # the side whose own dynamics carry it away
            gate = held[0]
            residual = float(mode.cw[port] @ w) - edge
            vel = run.velocity(pi, w)
            vel[gate] = 0.0
            free = tuple(1 if q == gate else x for q, x in enumerate(region))
            side = run.choose(pi, free, gate, w, 0.0, None)
            new = tuple(side if q == gate else x for q, x in enumerate(region))
            switches.append((theta, residual, gate))
            region = new
            start_edges = [0.0 if q == gate else _edge_at(law, float(vel[q]))
                           for q, law in enumerate(run.phase_laws[pi])]
        else:
            vel = mode.cw[:npt] @ w
            residual = float(vel[port]) - edge
            vel[port] = edge
            new = tuple(run.choose(pi, region, port, w, edge, moving) if q == port else x
                        for q, x in enumerate(region))
            if new != region:  # (rounding can touch an edge the motion does not cross)
                switches.append((theta, residual, port))
            region = new
            start_edges = [edge if q == port else _edge_at(law, float(vel[q]))
                           for q, law in enumerate(run.phase_laws[pi])]
            if new[port] == SLIDING:  # the sliding mode's own events start off their edges
                p = run.held_by(pi, port)
                start_edges[port] = start_edges[p] = None
        # chattering, damper by damper: its switches pile up in segments of no length
        if local <= 1e-9 * max(theta, 1.0):
            tiny_run[port] += 1
        else:
            tiny_run[:] = 0
        if tiny_run[port] > 50:
            raise ChatteringError(
                f"switches accumulate near theta = {theta:.12g} (more than 50 within "
                f"{1e-9 * max(theta, 1.0):.3g}): the damper"
                f"{'' if npt == 1 else ' ' + repr(plant.ports[port])} chatters"
            )
        if len(switches) > max_switches:
            raise SimulationError(f"more than {max_switches} damper switches; stopping")
        run.region = region
        if phase.final and theta >= until and _settled(run, w):
            break
    _resolve_doubts(run)
    return run, segments, switches, phases


def _generator_start(phase: Phase, ratio: float) -> tuple[float, float]:
    """The generator's first two components at the start of ``phase``."""
    if phase.generator == "sine":  # (cos, sin) of the time since the first wheel's start
        return math.cos(ratio * phase.start), math.sin(ratio * phase.start)
    return 0.0, 0.0  # the ramp's time from the phase's start; nothing after the road


def _edge_at(law: PiecewiseAffine, vel: float) -> float | None:
    """The breakpoint equal to ``vel``, if any."""
    on = np.flatnonzero(np.abs(law.edges - vel) <= 1e-12 * max(1.0, abs(vel)))
    return float(law.edges[on[0]]) if on.size else None


def _settled(run: _Run, w: np.ndarray) -> bool:
    """Whether no later value of any output can exceed the extremes found.

    With tyres in unilateral contact, only once every tyre is on the road and the
    stored energy bounds its dynamic force above minus its static load (and, for a
    damped tyre, its compression above zero): it then never leaves the road again, and
    the plant moves as the linear one.
    """
    n = run.plant.n
    x = w[:n]
    energy = 0.5 * x @ run.plant.energy @ x  # every wheel is past the bump here
    size = math.sqrt(max(2.0 * energy, 0.0))
    if run.plant.tyres:
        if not all(run.plant.in_contact(run.region)):
            return False
        if np.any(size * run.tyre_norm >= (1.0 - 1e-9) * run.tyre_load):
            return False
        if np.any(size * run.gate_norm >= (1.0 - 1e-9) * run.gate_room):
            return False
    swing = size * run.bound_k + run.bound_f
    bound = swing + run.bound_offset
    hi, lo = run.best()
    peak = np.maximum(np.abs(hi), np.abs(lo))
    resid = np.maximum(run.vmax[1], -run.vmin[1])
    run.settle_bound = bound
    # the peak and the residual peak (unless below 1e-9 of the peak) are then final;
    # an output about a constant (a tyre's total contact force) has final extremes
    # once its later range lies inside the range found
    fixed = run.bound_offset > 0
    if np.any(fixed):
        off = run.bound_offset[fixed]
        tol = 1e-12 * peak[fixed]
        if not (np.all(off + swing[fixed] <= hi[fixed] + tol)
                and np.all(off - swing[fixed] >= lo[fixed] - tol)):
            return False
        return bool(np.all((bound <= np.maximum(resid, 1e-9 * peak))[~fixed]))
    return bool(np.all(bound <= np.maximum(resid, 1e-9 * peak)))


def without_null_edges(law: PiecewiseAffine) -> PiecewiseAffine:
    """A law that exerts no force at all as one region (its breakpoints switch nothing);
    a gated law keeps its edges."""
    if not isinstance(law, PiecewiseAffine):
        return law
    if law.edges.size and not np.any(law.slopes) and not np.any(law.intercepts):
        return PiecewiseAffine(np.zeros(0), np.zeros(1), np.zeros(1), ("undamped",))
    return law


#: Largest damping ratio (coefficient over the plant's critical one) supported.
MAX_DAMPING_RATIO = 1e3


def _check_laws(laws: dict[str, PiecewiseAffine]) -> None:
    for law in laws.values():
        if np.any(law.slopes < 0):
            raise ParameterError(f"damper coefficients must be >= 0, got {law.slopes.tolist()}")
        if np.any(law.slopes > MAX_DAMPING_RATIO):
            raise ParameterError(
                f"`damper`: damping ratios up to {MAX_DAMPING_RATIO:g} are supported, got "
                f"{float(np.max(law.slopes)):g} (coefficient over the critical one)")


def simulate(plant: Plant, damper: Damper, ratio: float, *, until: float = 0.0,
             max_switches: int = 20000) -> HybridResponse:
    """Exact response of a normalised ``plant`` with ``damper`` over the versed-sine bump.

    Parameters
    ----------
    plant : Plant
        :func:`~suspension_ctrl.hybrid.plants.sdof_plant` or
        :func:`~suspension_ctrl.hybrid.plants.quarter_car_plant`.
    damper : damper description
        See :mod:`suspension_ctrl.hybrid.dampers`; coefficients are damping ratios,
        velocities over ``wn hb`` (the plant's units). A :class:`ForceLaw` is
        integrated numerically (:func:`simulate_force_law`).
    ratio : float
        ``r = w / wn = tn / tp`` [-], in [3e-3, 1e4] (at 1e-3 the jounce/rebound
        switches near the bump's end pile up into a false ChatteringError).
    until : float
        Continue the exact solution at least to ``t/tp = until`` (for time histories;
        by default the run stops as soon as the peaks are settled).
    max_switches : int
        Stop with a :class:`~suspension_ctrl.errors.SimulationError` beyond this many.

    Returns
    -------
    HybridResponse
        Normalised: times ``t/tp``, displacements over ``hb``, velocities over ``wn hb``,
        accelerations over ``wn^2 hb``. For a :class:`ForceLaw`, a
        :class:`~suspension_ctrl.hybrid.numerical.SampledHybridResponse`.

    Raises
    ------
    ChatteringError
        If switches accumulate or the trajectory is held on a breakpoint.
    """
    r = v.positive_scalar("ratio", ratio)
    v.within("ratio", np.asarray(r), RATIO_RANGE[0], RATIO_RANGE[1])
    if isinstance(damper, ForceLaw):
        from suspension_ctrl.hybrid.numerical import simulate_force_law

        return simulate_force_law(plant, damper, r)
    if not hasattr(damper, "characteristic"):
        raise ParameterError(f"`damper`: not a damper description, got {damper!r}")
    laws = {k: without_null_edges(law) for k, law in damper.characteristic().items()}
    _check_laws(laws)
    until = v.nonnegative_scalar("until", until)
    gp = _GENERAL.get(id(plant))
    if gp is None or gp[0] is not plant:
        if len(_GENERAL) > 64:
            _GENERAL.clear()
        gp = (plant, general_plant(plant))
        _GENERAL[id(plant)] = gp
    run, segs, switches, phases = run_exact(gp[1], [laws], r, max_switches=max_switches,
                                            until=until * TWO_PI / r)
    return build_response(gp[1], run, segs, switches, phases, r, time_scale=r / TWO_PI,
                          time_unit="t/tp", scales={})


#: One-damper plants in the general form, by identity (sweeps reuse the same plant).
_GENERAL: dict[int, tuple[Plant, HybridPlant]] = {}


def build_response(plant: HybridPlant, run: _Run, segs, switches, phases, r, time_scale,
                   time_unit, scales, velocity_scale: float = 1.0) -> HybridResponse:
    """The :class:`HybridResponse` of a finished :func:`run_exact`: times times
    ``time_scale``, outputs times ``scales[name]``, switch residuals times
    ``velocity_scale``."""
    names = plant.outputs
    hi, lo = run.best()
    imax = np.argmax(run.vmax, axis=0)
    imin = np.argmin(run.vmin, axis=0)
    j = np.arange(len(names))
    tmax = run.tmax[imax, j] * time_scale
    tmin = run.tmin[imin, j] * time_scale
    prim = np.maximum(run.vmax[0], -run.vmin[0])
    resid = np.maximum(run.vmax[1], -run.vmin[1])
    resid = np.where(np.isfinite(resid), resid, 0.0)

    def d(arr, scale=True):
        return {k: float(arr[i]) * (scales.get(k, 1.0) if scale else 1.0)
                for i, k in enumerate(names)}

    tyre_slots = set(plant.contact_ports)
    switches = [sw for sw in switches if sw[2] not in tyre_slots]
    flights = {}
    if plant.tyres:
        touching = [plant.in_contact(sg.regions) for sg in segs]
        for i, tyre in enumerate(plant.tyres):
            ups, downs = [], []
            for k in range(1, len(segs)):
                if touching[k - 1][i] and not touching[k][i]:
                    ups.append(segs[k].start)
                elif touching[k][i] and not touching[k - 1][i]:
                    downs.append(segs[k].start)
            if len(downs) < len(ups):  # still in flight when the run ended
                downs.append(segs[-1].end)
            flights[tyre.name] = TyreFlights(np.array(ups) * time_scale,
                                             np.array(downs) * time_scale)

    return HybridResponse(
        plant=plant.name, ratio=r, outputs=names, segments=tuple(segs),
        switch_times=np.array([s[0] for s in switches]) * time_scale,
        switch_residuals=np.array([s[1] for s in switches]) * velocity_scale,
        switch_ports=tuple(plant.ports[s[2]] for s in switches),
        phase_times=np.array([ph.start for ph in phases[1:]]) * time_scale,
        modes=tuple(f"{s.phase}: {s.label}" for s in segs),
        maxima=d(hi), minima=d(lo), max_times=d(tmax, False), min_times=d(tmin, False),
        primary=d(prim), residual=d(resid), settle_bound=d(run.settle_bound),
        time_unit=time_unit, scales=dict(scales), flights=flights, slots=plant.ports,
        damper_slots=tuple(name for j, name in enumerate(plant.ports)
                           if j not in tyre_slots and np.any(plant.bf[:, j])),
        _time_scale=time_scale, _modes=dict(run.modes), _end_theta=run.end,
    )
