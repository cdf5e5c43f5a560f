"""Analyses on the exact engines: spectra, approximations, the limit, tyre contact."""
