"""Vehicle models: the SDOF and the quarter car (physical parameters, SI)."""

from suspension_ctrl.models.quarter_car import QC_OUTPUTS, QC_STATES, QuarterCar
from suspension_ctrl.models.sdof import (
    SDOF,
    SDOF_OUTPUTS,
    sdof_matrices,
    sdof_statespace,
    sdof_transfer_function,
)

__all__ = [
    "QC_OUTPUTS",
    "QC_STATES",
    "SDOF",
    "SDOF_OUTPUTS",
    "QuarterCar",
    "sdof_matrices",
    "sdof_statespace",
    "sdof_transfer_function",
]
