"""Exact responses of any model contract to a road: SDOF closed forms, modal
superposition (one wheel on the versed sine), segment by segment (any model, any road,
every wheel with its delay); one result type, :class:`~suspension_ctrl.engine.extremes.
Extremes`.

Time-stepping cross-checks (python-control, ``solve_ivp``, the reference's RK4) are in
:mod:`suspension_ctrl.engine.stepping`.
"""
