"""Exact responses: SDOF closed forms, modal superposition, piece-wise linear roads.

Time-stepping cross-checks (python-control, ``solve_ivp``, the reference's RK4) are in
:mod:`suspension_ctrl.engine.stepping`.
"""
