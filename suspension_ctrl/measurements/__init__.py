"""Measurements: the damper rig and its fit, ride records over a bump and their fit."""
