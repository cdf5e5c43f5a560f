"""Example records shipped with the package (simulated, not measured).

``ride/ride_<speed>kmh.csv`` are ride records over the 0.45 m x 0.06 m trapezoidal hump,
written by ``python -m suspension_ctrl.data.make_ride_data``; ``rig/rig_<frequency>.csv`` are damper
rig records, written by ``python -m
suspension_ctrl.data.make_rig_data``.
"""

from __future__ import annotations

from importlib import resources
from pathlib import Path


def example_path(kind: str) -> Path:
    """Folder of the example records of ``kind`` (``"ride"`` or ``"rig"``).

    Parameters
    ----------
    kind : str
        ``"ride"`` or ``"rig"``.

    Returns
    -------
    pathlib.Path
        The folder inside the installed package.
    """
    if kind not in ("ride", "rig"):
        from suspension_ctrl.errors import ParameterError

        raise ParameterError(f"`kind`: must be 'ride' or 'rig', got {kind!r}")
    return Path(str(resources.files("suspension_ctrl.data") / kind))
