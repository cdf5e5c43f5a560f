"""Exceptions raised by :mod:`suspension_ctrl`."""

from __future__ import annotations


class ParameterError(ValueError):
    """A user-supplied parameter is invalid; the message names it and its value."""


class SimulationError(RuntimeError):
    """A computation could not produce a trustworthy answer."""
