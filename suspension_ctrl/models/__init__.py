"""Vehicle models: the SDOF, the quarter car and the half car (physical parameters, SI)."""

from suspension_ctrl.models.half_car import HC_OUTPUTS, HC_STATES, Axle, HalfCar
from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QC_STATES, QuarterCar
from suspension_ctrl.models.sdof import (
    SDOF,
    SDOF_OUTPUTS,
    sdof_matrices,
    sdof_statespace,
    sdof_transfer_function,
)

__all__ = [
    "HC_OUTPUTS",
    "HC_STATES",
    "QC_OUTPUTS",
    "QC_STATES",
    "SDOF",
    "SDOF_OUTPUTS",
    "Axle",
    "HalfCar",
    "QuarterCar",
    "sdof_matrices",
    "sdof_statespace",
    "sdof_transfer_function",
]
