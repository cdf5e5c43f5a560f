"""Shortcuts in building the exact hybrid modes, against numpy's direct answers."""

import numpy as np

from suspension_ctrl.hybrid.segments import _SHIFT_CONDITION_LIMIT, _shift_condition


def test_shift_condition_never_below_the_condition_number():
    rng = np.random.default_rng(3)
    for _ in range(500):
        a = rng.normal(size=(4, 4))
        r = 3.0 * abs(rng.normal())
        lam, vec = np.linalg.eig(a)
        shift = 1j * r * np.eye(4) - a
        got = _shift_condition(shift, r, lam, np.linalg.cond(vec))
        assert got >= np.linalg.cond(shift) * (1 - 1e-12)


def test_shift_condition_near_resonance_is_the_condition_number():
    # an undamped mode at the forcing frequency: the shift is (nearly) singular
    a = np.array([[0.0, 1.0], [-4.0, -1e-9]])
    lam, vec = np.linalg.eig(a)
    shift = 2j * np.eye(2) - a
    got = _shift_condition(shift, 2.0, lam, np.linalg.cond(vec))
    assert got == np.linalg.cond(shift) and got > 1e-3 * _SHIFT_CONDITION_LIMIT
