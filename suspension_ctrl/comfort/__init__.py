"""Whole-body vibration: ISO 2631-1 frequency weightings and comfort metrics.

:mod:`~suspension_ctrl.comfort.weighting`: the weightings Wk, Wd, Wf, Wc, We, Wj
(ISO 2631-1:1997) and Wb (BS 6841) as analogue responses, python-control transfer
functions, and applied to sampled records in the frequency domain.
:mod:`~suspension_ctrl.comfort.metrics`: r.m.s., running r.m.s., MTVV, VDV, crest factor,
the ratios that call for the additional methods, the multi-axis total and the comfort
scale of Annex C.
:mod:`~suspension_ctrl.comfort.bump`: the same metrics of a linear model's weighted
output over a bump, exactly (:func:`bump_comfort`): the weighting appended to the model
(:func:`weighted_model`), its exact response integrated by adaptive quadrature.
:mod:`~suspension_ctrl.comfort.random_road`: the weighted r.m.s. on an ISO 8608 road
(:func:`weighted_road_rms`), exact. :mod:`~suspension_ctrl.comfort.realisations`: the
r.m.s. of any damper on a random road from exact runs over seeded realisations, with a
confidence interval (:func:`realisation_rms`). NumPy only at import.
"""

from suspension_ctrl.comfort.bump import (
    BumpComfort,
    bump_comfort,
    bump_comfort_sweep,
    comfort_dataframe,
    weighted_model,
)
from suspension_ctrl.comfort.metrics import (
    ComfortMetrics,
    comfort_label,
    comfort_metrics,
    rms,
    running_rms,
    total_value,
    vdv,
)
from suspension_ctrl.comfort.random_road import weighted_road_rms, weighting_ss
from suspension_ctrl.comfort.realisations import (
    RealisationRMS,
    realisation_rms,
    realisations_dataframe,
)
from suspension_ctrl.comfort.weighting import (
    WEIGHTINGS,
    Weighting,
    apply_weighting,
    get_weighting,
    min_duration,
    weighting_response,
    weighting_tf,
)

__all__ = [
    "WEIGHTINGS",
    "BumpComfort",
    "ComfortMetrics",
    "RealisationRMS",
    "Weighting",
    "apply_weighting",
    "bump_comfort",
    "bump_comfort_sweep",
    "comfort_dataframe",
    "comfort_label",
    "comfort_metrics",
    "get_weighting",
    "min_duration",
    "realisation_rms",
    "realisations_dataframe",
    "rms",
    "running_rms",
    "total_value",
    "vdv",
    "weighted_model",
    "weighted_road_rms",
    "weighting_response",
    "weighting_ss",
    "weighting_tf",
]
