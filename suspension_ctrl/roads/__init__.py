"""Road inputs: the versed-sine bump, the trapezoidal hump and sampled profiles, the
effective road a finite tyre follows over them (:mod:`suspension_ctrl.roads.envelope`),
and ISO 8608 random roads: seeded realisations and the class of a measured profile
(:mod:`suspension_ctrl.roads.random`)."""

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
from suspension_ctrl.roads.random import RoughnessEstimate, estimate_roughness, road_realisation

__all__ = ["EffectiveRoad", "RoughnessEstimate", "SampledProfile", "TrapezoidBump", "Tyre",
           "VersedSineBump", "effective_height", "effective_road", "estimate_roughness",
           "parse_bump", "parse_tyre", "road_realisation"]
