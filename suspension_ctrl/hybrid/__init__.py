"""Hybrid layer: piece-wise linear and switched dampers, solved exactly segment by segment.

Quick use (normalised SDOF, damper coefficients as damping ratios)::

    from suspension_ctrl import hybrid

    res = hybrid.simulate(hybrid.sdof_plant(), hybrid.JounceRebound(0.3, alpha=0.5), 10.0)
    res.peaks["acceleration"], res.switch_times, res.modes

Physical models (:class:`~suspension_ctrl.models.sdof.SDOF`,
:class:`~suspension_ctrl.models.quarter_car.QuarterCar`) with dampers in SI units go through
:func:`bump_response`; sweeps through :func:`bistate_spectrum` (the SDOF's are solved
for all points at once by :mod:`suspension_ctrl.hybrid.sdof_sweep`).

Modules: :mod:`~suspension_ctrl.hybrid.dampers` (stateless damper descriptions),
:mod:`~suspension_ctrl.hybrid.plants` (normalised SDOF and quarter car with a damper
slot), :mod:`~suspension_ctrl.hybrid.segments` (exact solution of one linear mode from
any state), :mod:`~suspension_ctrl.hybrid.integrate` (the event-driven loop),
:mod:`~suspension_ctrl.hybrid.study` (physical units, spectra),
:mod:`~suspension_ctrl.hybrid.numerical` (``solve_ivp`` fallback and the reference
study's RK4).
"""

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
from suspension_ctrl.hybrid.plants import Plant, quarter_car_plant, sdof_plant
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
    "HybridResponse",
    "JounceRebound",
    "LinearDamper",
    "PiecewiseAffine",
    "PiecewiseLinearDamper",
    "Plant",
    "SampledHybridResponse",
    "SegmentRecord",
    "SwitchedAtBump",
    "bistate_spectrum",
    "bump_response",
    "make_damper",
    "quarter_car_plant",
    "rk4_thesis",
    "sdof_plant",
    "simulate",
    "simulate_force_law",
]
