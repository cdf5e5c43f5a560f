"""Vehicle models: the SDOF and the quarter car (physical parameters, SI); the model
contract from python-control systems (:func:`from_control`) and from model files
(:func:`load_model`)."""

from suspension_ctrl.models.files import ModelFile, load_model
from suspension_ctrl.models.from_control import from_control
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
    "ModelFile",
    "QuarterCar",
    "from_control",
    "load_model",
    "sdof_matrices",
    "sdof_statespace",
    "sdof_transfer_function",
]
