"""Vehicle models and the contract every engine takes.

The SDOF, the quarter car and the half car (physical parameters, SI) emit the model
contract (:class:`Model`) with ``.model()``; python-control systems and plain matrices
become one with :func:`from_control`; model files are read by
:func:`suspension_ctrl.files.load_model`.
"""

from suspension_ctrl.models.contract import DamperPort, Model, RoadInput, as_model
from suspension_ctrl.models.from_control import from_control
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
    "DamperPort",
    "HalfCar",
    "Model",
    "QuarterCar",
    "RoadInput",
    "as_model",
    "from_control",
    "sdof_matrices",
    "sdof_statespace",
    "sdof_transfer_function",
]
