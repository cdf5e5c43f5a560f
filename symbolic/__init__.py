"""Symbolic derivations for :mod:`suspension_ctrl`.

This package lives in the repository, not in the installed distribution. It derives
the closed-form responses with SymPy and writes the numeric kernels of
``suspension_ctrl/_generated`` (``python -m symbolic.emit``).
"""
