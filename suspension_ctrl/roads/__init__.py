"""Road inputs: the versed-sine bump, the trapezoidal hump and sampled profiles."""

from suspension_ctrl.roads.profiles import (
    SampledProfile,
    TrapezoidBump,
    VersedSineBump,
    parse_bump,
)

__all__ = ["SampledProfile", "TrapezoidBump", "VersedSineBump", "parse_bump"]
