"""Road inputs: the versed-sine bump, the trapezoidal hump and sampled profiles, and the
effective road a finite tyre follows over them (:mod:`suspension_ctrl.roads.envelope`)."""

from suspension_ctrl.roads.envelope import (
    EffectiveRoad,
    Tyre,
    effective_height,
    effective_road,
    parse_tyre,
)
from suspension_ctrl.roads.profiles import (
    SampledProfile,
    TrapezoidBump,
    VersedSineBump,
    parse_bump,
)

__all__ = ["EffectiveRoad", "SampledProfile", "TrapezoidBump", "Tyre", "VersedSineBump",
           "effective_height", "effective_road", "parse_bump", "parse_tyre"]
