"""Exact shock response of vehicle suspensions crossing a bump.

Quick use::

    import numpy as np
    import suspension_ctrl as sc

    spec = sc.shock_spectrum(np.geomspace(0.1, 100, 400), [0.0, 0.3, 0.9])
    spec.plot("acceleration")

    car = sc.SDOF.from_physical(mass=300.0, stiffness=2.0e4, damping=1.5e3)
    bump = sc.VersedSineBump(height=0.05, length=0.5)
    sc.peaks_vs_speed(car, bump, speed=[2.0, 5.0, 10.0])

Switching dampers (jounce/rebound, switched at the bump, piece-wise linear) are in
:mod:`suspension_ctrl.hybrid`; the least peak acceleration any damper could achieve
(limiting performance) in :mod:`suspension_ctrl.analysis.limit`.

Normalised results use ``r = w/wn = tn/tp`` and divide accelerations by
``wn**2 hb`` and displacements by ``hb``; physical results are in SI units.
The package never imports SymPy or matplotlib at import time.
"""

from suspension_ctrl.analysis.spectra import ShockSpectrum, peaks_vs_speed, shock_spectrum
from suspension_ctrl.engine.closed_form import normalised_peaks, normalised_response
from suspension_ctrl.engine.extremes import Extremes
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.models.sdof import SDOF, sdof_statespace, sdof_transfer_function
from suspension_ctrl.roads.profiles import VersedSineBump

__version__ = "0.1.0"

__all__ = [
    "SDOF",
    "Extremes",
    "ParameterError",
    "ShockSpectrum",
    "SimulationError",
    "VersedSineBump",
    "normalised_peaks",
    "normalised_response",
    "peaks_vs_speed",
    "sdof_statespace",
    "sdof_transfer_function",
    "shock_spectrum",
]
