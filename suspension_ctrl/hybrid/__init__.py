"""Hybrid layer: piece-wise linear and switched dampers, solved exactly segment by segment.

Quick use (normalised SDOF, damper coefficients as damping ratios)::

    from suspension_ctrl import hybrid

    res = hybrid.simulate(hybrid.sdof_plant(), hybrid.JounceRebound(0.3, alpha=0.5), 10.0)
    res.peaks["acceleration"], res.switch_times, res.modes

Any model contract (:class:`~suspension_ctrl.models.contract.Model`, or a vehicle with
``.model()``: SDOF, quarter car, half car) with one damper per damper port in SI units
goes through :func:`bump_response`::

    res = hybrid.bump_response(car, {"front": hybrid.JounceRebound(3000.0, 0.3),
                                     "rear": hybrid.SwitchedAtBump(2500.0, 0.2)},
                               VersedSineBump(0.05, 0.45), speed=3.0)
    res.peaks["pitch_acceleration"], res.peak_times["rear_travel"], res.switch_ports

A mode is every damper's region and the phase of the road (which wheels are on the
bump); the versed sine under each wheel, delayed by its position, shares one generator
``(cos, sin, 1)`` (roads linear between knots use ``(t, 1)``). Sweeps go through
:func:`bistate_spectrum` (the SDOF's are solved for all points at once by
:mod:`suspension_ctrl.hybrid.sdof_sweep`).

Modules: :mod:`~suspension_ctrl.hybrid.dampers` (stateless damper descriptions),
:mod:`~suspension_ctrl.hybrid.plants` (normalised SDOF and quarter car with a damper
slot; any contract as a normalised plant with a slot per damper port),
:mod:`~suspension_ctrl.hybrid.segments` (the road's phases, exact solution of one
linear mode from any state), :mod:`~suspension_ctrl.hybrid.integrate` (the event-driven loop),
:mod:`~suspension_ctrl.hybrid.study` (physical units, spectra),
:mod:`~suspension_ctrl.hybrid.control` (semi-active on-off laws, Filippov sliding),
:mod:`~suspension_ctrl.hybrid.numerical` (``solve_ivp`` fallback and the reference
study's RK4).
"""

from suspension_ctrl.hybrid.control import OnOffLaw, groundhook, hybrid_hook, skyhook
from suspension_ctrl.hybrid.dampers import (
    ForceLaw,
    JounceRebound,
    LinearDamper,
    PiecewiseAffine,
    PiecewiseLinearDamper,
    SwitchedAtBump,
)
from suspension_ctrl.hybrid.integrate import (
    ChatteringError,
    HybridResponse,
    SegmentRecord,
    simulate,
)
from suspension_ctrl.hybrid.numerical import (
    SampledHybridResponse,
    rk4_thesis,
    simulate_force_law,
)
from suspension_ctrl.hybrid.plants import (
    HybridPlant,
    Plant,
    contract_plant,
    quarter_car_plant,
    sdof_plant,
)
from suspension_ctrl.hybrid.study import (
    DAMPER_KINDS,
    bistate_spectrum,
    bump_response,
    make_damper,
)

__all__ = [
    "DAMPER_KINDS",
    "ChatteringError",
    "ForceLaw",
    "HybridPlant",
    "HybridResponse",
    "JounceRebound",
    "LinearDamper",
    "OnOffLaw",
    "PiecewiseAffine",
    "PiecewiseLinearDamper",
    "Plant",
    "SampledHybridResponse",
    "SegmentRecord",
    "SwitchedAtBump",
    "bistate_spectrum",
    "bump_response",
    "contract_plant",
    "groundhook",
    "hybrid_hook",
    "make_damper",
    "quarter_car_plant",
    "rk4_thesis",
    "sdof_plant",
    "simulate",
    "simulate_force_law",
    "skyhook",
]
