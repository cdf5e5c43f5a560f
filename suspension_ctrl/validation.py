"""Argument checks shared by the public functions; each raises ParameterError."""

from __future__ import annotations

import numpy as np

from suspension_ctrl.errors import ParameterError


def as_float_array(name: str, value: object) -> np.ndarray:
    """Convert ``value`` to a float array, refusing non-numeric and non-finite values."""
    if isinstance(value, bool) or (
        isinstance(value, np.ndarray) and value.dtype == bool
    ):
        raise ParameterError(f"`{name}`: must be a real number or array, got {value!r}")
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ParameterError(f"`{name}`: must be a real number or array, got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        bad = arr[~np.isfinite(arr)].flat[0] if arr.ndim else arr
        raise ParameterError(f"`{name}`: must be finite, got {bad}")
    return arr


def _first_bad(arr: np.ndarray, mask: np.ndarray) -> float:
    return float(arr[mask].flat[0]) if arr.ndim else float(arr)


def positive(name: str, value: object) -> np.ndarray:
    """Check ``value > 0`` element-wise."""
    arr = as_float_array(name, value)
    mask = ~(arr > 0)
    if np.any(mask):
        raise ParameterError(f"`{name}`: must be > 0, got {_first_bad(arr, mask):g}")
    return arr


def nonnegative(name: str, value: object) -> np.ndarray:
    """Check ``value >= 0`` element-wise."""
    arr = as_float_array(name, value)
    mask = ~(arr >= 0)
    if np.any(mask):
        raise ParameterError(f"`{name}`: must be >= 0, got {_first_bad(arr, mask):g}")
    return arr


def positive_scalar(name: str, value: object) -> float:
    """Check a scalar ``value > 0``."""
    arr = positive(name, value)
    if arr.ndim:
        raise ParameterError(f"`{name}`: must be a scalar, got an array of shape {arr.shape}")
    return float(arr)


def nonnegative_scalar(name: str, value: object) -> float:
    """Check a scalar ``value >= 0``."""
    arr = nonnegative(name, value)
    if arr.ndim:
        raise ParameterError(f"`{name}`: must be a scalar, got an array of shape {arr.shape}")
    return float(arr)


def integer(name: str, value: object, minimum: int) -> int:
    """Check an integer ``value >= minimum`` (bools refused)."""
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        raise ParameterError(f"`{name}`: must be an integer, got {value!r}")
    if value < minimum:
        raise ParameterError(f"`{name}`: must be >= {minimum}, got {value}")
    return int(value)


def within(name: str, arr: np.ndarray, lo: float, hi: float) -> None:
    """Check ``lo <= arr <= hi`` element-wise (the supported range of a parameter)."""
    mask = (arr < lo) | (arr > hi)
    if np.any(mask):
        raise ParameterError(
            f"`{name}`: supported range is [{lo:g}, {hi:g}], got {_first_bad(arr, mask):g}"
        )


def broadcast(**arrays: np.ndarray) -> list[np.ndarray]:
    """Broadcast named arrays together, naming them if their shapes do not match."""
    try:
        return list(np.broadcast_arrays(*arrays.values()))
    except ValueError:
        shapes = ", ".join(f"`{k}` {np.shape(v)}" for k, v in arrays.items())
        raise ParameterError(f"mismatched array shapes: {shapes}") from None


def grid(name: str, values: object, check) -> np.ndarray:
    """A 1-D, non-empty grid of ``values`` checked by ``check(name, values)``."""
    arr = np.atleast_1d(check(name, values))
    if arr.ndim != 1:
        raise ParameterError(f"`{name}`: must be a scalar or 1-D array, got shape {arr.shape}")
    if arr.size == 0:
        raise ParameterError(f"`{name}`: must not be empty")
    return arr
