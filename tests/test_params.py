"""Tests of :mod:`suspension_ctrl.models.sdof` (SDOF), :mod:`suspension_ctrl.roads.profiles` (bump).

Independent answers: the textbook relations ``wn = sqrt(k/m)``, ``zeta = c / (2 sqrt(k
m))``, ``wn = 2 pi fn``, ``tp = L / v``, ``w = 2 pi v / L`` written out here, the
defining formula of the versed sine in space ``y(s) = h/2 (1 - cos(2 pi s / L))``, and
finite differences for its time derivatives.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.models.sdof import SDOF
from suspension_ctrl.roads.profiles import VersedSineBump

PHYSICAL = [
    (300.0, 1.7e4, 1.36e3),
    (1.0, 1.0, 0.0),
    (2.5e3, 4.0e5, 6.0e4),  # overdamped
    (0.01, 1e-3, 2e-4),
]


# --------------------------------------------------------------------------------------
# SDOF
# --------------------------------------------------------------------------------------
@pytest.mark.parametrize(("m", "k", "c"), PHYSICAL)
def test_from_physical(m, k, c):
    s = SDOF.from_physical(m, k, c)
    assert s.mass == m
    assert s.wn == pytest.approx(math.sqrt(k / m), rel=1e-15)
    assert s.zeta == pytest.approx(c / (2.0 * math.sqrt(k * m)), rel=1e-15, abs=0.0)
    # round trip through the derived properties
    assert s.stiffness == pytest.approx(k, rel=1e-14)
    assert s.damping == pytest.approx(c, rel=1e-14, abs=0.0)
    assert s.fn == pytest.approx(math.sqrt(k / m) / (2.0 * math.pi), rel=1e-15)
    assert s.tn == pytest.approx(2.0 * math.pi * math.sqrt(m / k), rel=1e-15)


@pytest.mark.parametrize("fn", [0.3, 1.2, 12.0])
@pytest.mark.parametrize("zeta", [0.0, 0.3, 1.0, 2.5])
def test_from_modal_fn_and_wn_agree(fn, zeta):
    a = SDOF.from_modal(fn=fn, zeta=zeta, mass=250.0)
    b = SDOF.from_modal(wn=2.0 * math.pi * fn, zeta=zeta, mass=250.0)
    assert a.wn == pytest.approx(2.0 * math.pi * fn, rel=1e-15)
    assert a.wn == pytest.approx(b.wn, rel=1e-15)
    assert a.zeta == b.zeta == zeta
    assert a.fn == pytest.approx(fn, rel=1e-15)
    assert a.tn == pytest.approx(1.0 / fn, rel=1e-15)
    # physical parameters of the modal description: k = m wn^2, c = 2 zeta m wn
    wn = 2.0 * math.pi * fn
    assert a.stiffness == pytest.approx(250.0 * wn**2, rel=1e-14)
    assert a.damping == pytest.approx(2.0 * zeta * 250.0 * wn, rel=1e-14, abs=0.0)
    # and back
    c = SDOF.from_physical(a.mass, a.stiffness, a.damping)
    assert c.wn == pytest.approx(a.wn, rel=1e-14)
    assert c.zeta == pytest.approx(zeta, rel=1e-14, abs=1e-300)


def test_default_mass_and_immutable():
    s = SDOF.from_modal(wn=3.0, zeta=0.1)
    assert s.mass == 1.0
    with pytest.raises(AttributeError):
        s.wn = 4.0  # frozen dataclass


@pytest.mark.parametrize(
    ("build", "match"),
    [
        (lambda: SDOF.from_physical(0.0, 1.0, 1.0), r"`mass`: must be > 0, got 0"),
        (lambda: SDOF.from_physical(-3.0, 1.0, 1.0), r"`mass`: must be > 0, got -3"),
        (lambda: SDOF.from_physical(1.0, 0.0, 1.0), r"`stiffness`: must be > 0, got 0"),
        (lambda: SDOF.from_physical(1.0, -2.0, 1.0), r"`stiffness`: must be > 0, got -2"),
        (lambda: SDOF.from_physical(1.0, 1.0, -0.5), r"`damping`: must be >= 0, got -0\.5"),
        (lambda: SDOF.from_physical(math.nan, 1.0, 1.0), r"`mass`: must be finite, got nan"),
        (lambda: SDOF.from_physical(1.0, math.inf, 1.0), r"`stiffness`.*finite.*inf"),
        (lambda: SDOF.from_physical(1.0, 1.0, -math.inf), r"`damping`.*finite.*-inf"),
        (lambda: SDOF.from_physical([1.0, 2.0], 1.0, 1.0), r"`mass`: must be a scalar"),
        (lambda: SDOF.from_modal(fn=1.0, zeta=-0.1), r"`zeta`: must be >= 0, got -0\.1"),
        (lambda: SDOF.from_modal(wn=1.0, zeta=math.nan), r"`zeta`: must be finite, got nan"),
        (lambda: SDOF.from_modal(fn=0.0, zeta=0.1), r"`fn`: must be > 0, got 0"),
        (lambda: SDOF.from_modal(fn=math.inf, zeta=0.1), r"`fn`: must be finite, got inf"),
        (lambda: SDOF.from_modal(wn=-1.0, zeta=0.1), r"`wn`: must be > 0, got -1"),
        (lambda: SDOF.from_modal(wn=math.nan, zeta=0.1), r"`wn`: must be finite, got nan"),
        (lambda: SDOF.from_modal(wn=1.0, zeta=0.1, mass=0.0), r"`mass`: must be > 0, got 0"),
        (lambda: SDOF.from_modal(zeta=0.1), r"exactly one of `fn` and `wn`.*fn=None, wn=None"),
        (
            lambda: SDOF.from_modal(fn=1.0, wn=6.0, zeta=0.1),
            r"exactly one of `fn` and `wn`.*fn=1.0, wn=6.0",
        ),
        (lambda: SDOF(wn=2.0, zeta=-1.0), r"`zeta`: must be >= 0, got -1"),
        (lambda: SDOF(wn=0.0, zeta=0.1), r"`wn`: must be > 0, got 0"),
    ],
)
def test_sdof_invalid(build, match):
    with pytest.raises(ParameterError, match=match):
        build()


@pytest.mark.parametrize("wn", ["fast", [1.0, 2.0]])
def test_from_modal_non_numeric_wn(wn):
    with pytest.raises(ParameterError, match="`wn`"):
        SDOF.from_modal(wn=wn, zeta=0.1)


# --------------------------------------------------------------------------------------
# VersedSineBump
# --------------------------------------------------------------------------------------
BUMP = VersedSineBump(height=0.05, length=0.5)


@pytest.mark.parametrize("speed", [0.5, 2.0, 10.0, 33.3])
def test_bump_timing(speed):
    assert BUMP.duration(speed) == pytest.approx(0.5 / speed, rel=1e-15)
    assert BUMP.frequency(speed) == pytest.approx(2.0 * math.pi * speed / 0.5, rel=1e-15)
    # w tp = 2 pi: one full cosine period across the bump
    assert BUMP.frequency(speed) * BUMP.duration(speed) == pytest.approx(2.0 * math.pi)


def test_bump_timing_vectorised():
    speeds = np.array([1.0, 4.0, 20.0])
    np.testing.assert_allclose(BUMP.duration(speeds), 0.5 / speeds, rtol=1e-15)
    np.testing.assert_allclose(BUMP.frequency(speeds), 2 * math.pi * speeds / 0.5, rtol=1e-15)


@pytest.mark.parametrize("wn", [2.0, 7.54, 60.0])
@pytest.mark.parametrize("ratio", [0.05, 1.0, 3.3, 200.0])
def test_speed_for_ratio_inverts_frequency(ratio, wn):
    speed = BUMP.speed_for_ratio(ratio, wn)
    assert BUMP.frequency(speed) / wn == pytest.approx(ratio, rel=1e-14)
    # r = tn / tp as well
    assert (2.0 * math.pi / wn) / BUMP.duration(speed) == pytest.approx(ratio, rel=1e-14)
    np.testing.assert_allclose(
        BUMP.speed_for_ratio(np.array([ratio, 2 * ratio]), wn), [speed, 2 * speed], rtol=1e-15
    )


@pytest.mark.parametrize("speed", [2.0, 10.0])
def test_bump_displacement_and_derivatives(speed):
    tp = 0.5 / speed
    t = np.linspace(-0.2 * tp, 1.2 * tp, 1401)
    y, yd, ydd, yddd = BUMP.displacement(t, speed)
    # the road profile in space, at s = v t
    s = speed * t
    on = (s >= 0) & (s <= 0.5)
    want = np.where(on, 0.025 * (1.0 - np.cos(2.0 * math.pi * s / 0.5)), 0.0)
    np.testing.assert_allclose(y, want, rtol=0, atol=1e-15 * 0.05)
    assert np.all(y[~on] == 0) and np.all(yd[~on] == 0)
    assert np.all(ydd[~on] == 0) and np.all(yddd[~on] == 0)
    # Central differences (O(h^2)) inside the bump, away from its ends.
    h = tp * 1e-5
    inner = t[(t > 0.01 * tp) & (t < 0.99 * tp)]
    w = 2.0 * math.pi * speed / 0.5
    plus, minus = BUMP.displacement(inner + h, speed), BUMP.displacement(inner - h, speed)
    at = BUMP.displacement(inner, speed)
    scales = [0.025 * w**n for n in (1, 2, 3)]
    for n in range(3):
        fd = (plus[n] - minus[n]) / (2.0 * h)
        np.testing.assert_allclose(fd, at[n + 1], rtol=0, atol=1e-7 * scales[n])
    # y and y' are continuous at the ends; y'' jumps there to and from 0.025 w^2.
    ends = BUMP.displacement(np.array([0.0, tp]), speed)
    np.testing.assert_allclose(ends[0], 0.0, atol=1e-17)
    np.testing.assert_allclose(ends[1], 0.0, atol=1e-15 * scales[0])
    np.testing.assert_allclose(ends[2], 0.025 * w**2, rtol=1e-12)


@pytest.mark.parametrize(
    ("call", "match"),
    [
        (lambda: VersedSineBump(0.0, 0.5), r"`height`: must be > 0, got 0"),
        (lambda: VersedSineBump(-0.05, 0.5), r"`height`: must be > 0, got -0\.05"),
        (lambda: VersedSineBump(math.nan, 0.5), r"`height`: must be finite, got nan"),
        (lambda: VersedSineBump(0.05, 0.0), r"`length`: must be > 0, got 0"),
        (lambda: VersedSineBump(0.05, math.inf), r"`length`: must be finite, got inf"),
        (lambda: BUMP.duration(0.0), r"`speed`: must be > 0, got 0"),
        (lambda: BUMP.duration(np.array([1.0, -2.0])), r"`speed`: must be > 0, got -2"),
        (lambda: BUMP.frequency(-1.0), r"`speed`: must be > 0, got -1"),
        (lambda: BUMP.frequency(math.nan), r"`speed`: must be finite, got nan"),
        (lambda: BUMP.displacement(np.array([0.1]), 0.0), r"`speed`: must be > 0, got 0"),
        (lambda: BUMP.displacement(np.array([math.nan]), 2.0), r"`t`: must be finite, got nan"),
        (lambda: BUMP.speed_for_ratio(0.0, 2.0), r"`ratio`: must be > 0, got 0"),
        (lambda: BUMP.speed_for_ratio(1.0, -2.0), r"`wn`: must be > 0, got -2"),
    ],
)
def test_bump_invalid(call, match):
    with pytest.raises(ParameterError, match=match):
        call()
