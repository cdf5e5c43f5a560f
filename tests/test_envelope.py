"""Tyre envelopment (:mod:`suspension_ctrl.roads.envelope`) against independent answers.

* the rigid disc against a brute-force geometric construction: the largest of
  ``y(s) + sqrt(R^2 - (s - x)^2) - R`` over ``s`` sampled every 1e-7 m around the best
  points of a 1e-5 m pass over the whole window ``[x - R, x + R]``;
* the disc smaller than the versed sine's least radius of curvature against the offset
  curve of the profile, in parametric form;
* the contact-patch mean against its transfer function ``sin(pi n l) / (pi n l)``;
* the sampled profile against the exact envelope on a dense grid.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from suspension_ctrl.errors import ParameterError
from suspension_ctrl.roads.envelope import (
    Tyre,
    effective_height,
    effective_road,
    parse_tyre,
)
from suspension_ctrl.roads.profiles import SampledProfile, TrapezoidBump, VersedSineBump

SINE = VersedSineBump(height=0.05, length=0.5)
TRAPEZOID = TrapezoidBump(0.45, 0.06)
# two humps with a notch 0.1 m wide between them, then a pothole 0.1 m wide and 3 cm
# deep: both narrower than a disc of radius 0.3 m, which bridges them
HOLLOW = SampledProfile([0.0, 0.1, 0.15, 0.2, 0.3, 0.35, 0.4],
                        [0.0, 0.05, 0.0, 0.05, 0.0, -0.03, 0.0])


def _road_function(road):
    """``y(s)`` [m] for all ``s``, written from the profile's definition."""
    if isinstance(road, VersedSineBump):
        h, length = road.height, road.length
        return lambda s: np.where((s >= 0) & (s <= length),
                                  0.5 * h * (1 - np.cos(2 * np.pi * s / length)), 0.0)
    s0, y0 = road.knots()
    return lambda s: np.interp(s, s0, y0, left=0.0, right=y0[-1])


def _brute_disc(road, radius, xs, fine=1e-7, coarse=1e-5):
    """The disc envelope by dense sampling of the max over the contact window."""
    y = _road_function(road)
    out = []
    for x in xs:
        def g(s, x=x):
            return y(s) + np.sqrt(np.maximum(radius**2 - (s - x) ** 2, 0.0)) - radius
        s = np.linspace(x - radius, x + radius, int(round(2 * radius / coarse)) + 1)
        gs = g(s)
        # every local maximum of the coarse pass near the best, refined finely
        peak = np.flatnonzero((gs >= np.roll(gs, 1)) & (gs >= np.roll(gs, -1))
                              & (gs >= gs.max() - 1e-3))
        best = gs.max()
        for i in peak:
            t = np.arange(s[i] - 2 * coarse, s[i] + 2 * coarse, fine)
            t = t[(t >= x - radius) & (t <= x + radius)]
            best = max(best, float(g(t).max()))
        out.append(best)
    return np.array(out)


@pytest.mark.parametrize("road, radius", [
    (SINE, 0.3), (SINE, 0.1), (TRAPEZOID, 0.3), (TRAPEZOID, 0.05), (HOLLOW, 0.3),
    (HOLLOW, 0.04)],
    ids=["sine-bridging", "sine-small", "trapezoid", "trapezoid-small", "hollow", "hollow-small"])
def test_disc_is_the_brute_force_envelope(road, radius):
    xs = np.linspace(-radius - 0.02, road.length + radius + 0.02, 57)
    # and positions where the disc is about to bridge or sits over a corner
    xs = np.concatenate([xs, [0.0, 0.125, 0.15, 0.175, 0.25, 0.325, 0.35]])
    # and densely about the feet, where a large disc bridges from the flat road
    feet = np.linspace(-0.006, 0.006, 25)
    xs = np.concatenate([xs, feet, road.length + feet])
    got = effective_height(road, Tyre("disc", radius), xs)
    want = _brute_disc(road, radius, xs)
    # sampling can only miss the maximum, by at most |g'| * 1e-7 / 2 at a corner
    print(f"{road!r} R={radius}: exact - brute in [{np.min(got - want):.3g}, "
          f"{np.max(got - want):.3g}] m")
    assert np.all(got >= want - 1e-14)
    assert np.all(got - want <= 1e-7)


def test_disc_over_the_trapezoid_by_hand():
    """Flat top: the disc rests on it; the ramp: the line offset by R along its normal,
    ``h = b x + R (sqrt(1 + b^2) - 1)``; it first touches the ramp at
    ``x = R (1 - sqrt(1 + b^2)) / b`` (before the bump's start)."""
    radius, b = 0.3, 0.06 / 0.15
    got = effective_height(TRAPEZOID, "disc:0.3", [0.225, 0.0, -0.03, -0.1])
    on_ramp = radius * (math.sqrt(1 + b * b) - 1)
    assert got[0] == pytest.approx(0.06, abs=1e-16)
    assert got[1] == pytest.approx(on_ramp, abs=1e-16)
    assert got[2] == pytest.approx(on_ramp - 0.03 * b, abs=1e-16)
    assert got[3] == 0.0
    touch = radius * (1 - math.sqrt(1 + b * b)) / b
    assert effective_height(TRAPEZOID, "disc:0.3", touch - 1e-9) == 0.0
    assert effective_height(TRAPEZOID, "disc:0.3", touch + 1e-6) > 0.0


def test_disc_over_a_pothole_by_hand():
    """A pothole 0.1 m wide: the disc centred over it rests on both rims."""
    hole = SampledProfile([0.0, 0.05, 0.1], [0.0, -0.03, 0.0])
    radius = 0.3
    got = effective_height(hole, Tyre("disc", radius), 0.05)
    assert got == pytest.approx(math.sqrt(radius**2 - 0.05**2) - radius, abs=1e-16)


def test_disc_below_the_least_radius_of_curvature_is_the_offset_curve():
    """The versed sine ``y = h/2 (1 - cos(2 pi s / L))`` has ``y'' = 2 pi^2 h / L^2
    cos(2 pi s / L)``; where it is concave up its radius of curvature
    ``(1 + y'^2)^(3/2) / y''`` is least at the feet (``y' = 0``, ``y''`` largest):
    ``rho = L^2 / (2 pi^2 h)``. A smaller disc never bridges: its centre follows the
    offset curve ``x = s - R sin(theta)``, ``h = y(s) - R (1 - cos(theta))``,
    ``tan(theta) = y'(s)``."""
    h, length = SINE.height, SINE.length
    rho = length**2 / (2 * math.pi**2 * h)
    s = np.linspace(0.0, length, 2001)
    k = 2 * math.pi / length
    y, dy = 0.5 * h * (1 - np.cos(k * s)), 0.5 * h * k * np.sin(k * s)
    theta = np.arctan(dy)
    for radius in (0.5 * rho, 0.99 * rho):
        x = s - radius * np.sin(theta)
        assert np.all(np.diff(x) > 0)  # a graph: nowhere bridged
        want = y - radius * (1 - np.cos(theta))
        got = effective_height(SINE, Tyre("disc", radius), x)
        err = np.max(np.abs(got - want))
        print(f"R = {radius / rho:.2f} rho: offset curve within {err:.3g} m")
        assert err <= 1e-12
    # a larger disc: the offset curve turns back near the feet (the disc bridges there)
    radius = 1.2 * rho
    x = s - radius * np.sin(theta)
    assert np.any(np.diff(x) < 0)
    got = effective_height(SINE, Tyre("disc", radius), x)
    assert np.max(got - (y - radius * (1 - np.cos(theta)))) > 1e-9


def test_patch_mean_of_the_versed_sine_is_its_transfer_function():
    """Inside the bump the window averages ``cos(2 pi n s)`` (``n = 1/L``) to
    ``sin(pi n l) / (pi n l) cos(2 pi n x)``."""
    h, length = SINE.height, SINE.length
    n = 1.0 / length
    for contact in (0.05, 0.2, 0.4):
        a = 0.5 * contact
        x = np.linspace(a, length - a, 101)
        gain = math.sin(math.pi * n * contact) / (math.pi * n * contact)
        want = 0.5 * h * (1 - gain * np.cos(2 * math.pi * n * x))
        got = effective_height(SINE, Tyre("patch", contact), x)
        assert np.max(np.abs(got - want)) <= 1e-15


def test_patch_mean_of_a_long_sine_is_its_transfer_function():
    """A long sampled sine ``sin(2 pi n s)``, away from its ends: the mean over the contact
    length ``l`` is ``sin(pi n l) / (pi n l)`` times the sine, its zero at ``n l = 1`` and
    its negative lobe included. The samples' linear interpolant is within
    ``(2 pi n ds)^2 / 8`` of the sine, and so is its mean."""
    n, ds = 2.0, 2e-4
    s = np.arange(0.0, 20.0 + ds / 2, ds)
    road = SampledProfile(s, np.sin(2 * math.pi * n * s))
    bound = (2 * math.pi * n * ds) ** 2 / 8
    x = np.linspace(5.0, 15.0, 37)
    worst = 0.0
    for nl in (0.1, 0.5, 1.0, 1.3, 1.5, 2.5):
        contact = nl / n
        gain = math.sin(math.pi * nl) / (math.pi * nl)
        got = effective_height(road, Tyre("patch", contact), x)
        err = np.max(np.abs(got - gain * np.sin(2 * math.pi * n * x)))
        worst = max(worst, err)
        assert err <= bound, nl
    print(f"long sine: within {worst:.3g} of the transfer function (bound {bound:.3g})")


def test_point_contact_is_the_road():
    x = np.linspace(-0.2, 0.7, 181)
    for road in (SINE, TRAPEZOID, HOLLOW):
        want = road.displacement(x, 1.0)[0]
        assert np.array_equal(effective_height(road, "point", x), want)


@pytest.mark.parametrize("road", [SINE, TRAPEZOID, HOLLOW], ids=["sine", "trapezoid", "hollow"])
@pytest.mark.parametrize("tyre", ["disc:0.3", "disc:0.05", "patch:0.2", "patch:0.01", "point"])
def test_sampled_profile_is_within_its_tolerance(road, tyre):
    eff = effective_road(road, tyre)
    assert eff.tolerance == pytest.approx(1e-6 * road.height, rel=1e-15)
    xk, hk = eff.knots
    assert eff.offset == xk[0] <= 0.0 and hk[0] == 0.0
    # dense, plus the interior of every knot interval
    x = np.concatenate([np.linspace(xk[0] - 0.05, xk[-1] + 0.05, 300001),
                        0.5 * (xk[1:] + xk[:-1]), 0.2 * xk[1:] + 0.8 * xk[:-1],
                        0.9 * xk[1:] + 0.1 * xk[:-1]])
    # the engines' road: 0 before the first sample, the last height after it
    t = x - eff.offset
    sampled = np.interp(t, eff.profile.distance, eff.profile.height_samples, left=0.0,
                        right=eff.profile.height_samples[-1])
    exact = effective_height(road, tyre, x)
    err = np.max(np.abs(sampled - exact))
    print(f"{tyre} on {road!r}: {xk.size} knots, {err / eff.tolerance:.3f} of the tolerance")
    assert err <= eff.tolerance
    # before its first sample, the effective road is flat
    assert np.all(effective_height(road, tyre, np.linspace(xk[0] - 0.3, xk[0], 50)) == 0.0)


def test_sampled_profile_starts_where_the_tyre_meets_the_bump():
    radius, b = 0.3, 0.06 / 0.15
    eff = effective_road(TRAPEZOID, "disc:0.3")
    touch = radius * (1 - math.sqrt(1 + b * b)) / b
    nonzero = eff.knots[0][eff.knots[1] != 0.0]
    assert eff.offset <= touch < nonzero[0]
    assert effective_road(TRAPEZOID, "patch:0.2").offset == -0.1
    # the smaller disc meets the smooth foot of the sine exactly at its start
    assert effective_road(SINE, "disc:0.1").offset == 0.0
    # coarser tolerance, fewer knots
    coarse = effective_road(SINE, "disc:0.3", rtol=1e-4)
    assert coarse.tolerance == pytest.approx(5e-6)
    assert coarse.profile.distance.size < effective_road(SINE, "disc:0.3").profile.distance.size


def test_parse_tyre():
    assert parse_tyre("point") == Tyre("point")
    assert parse_tyre("disc:0.3") == Tyre("disc", 0.3)
    assert parse_tyre(" Patch : 0.15 ").contact_length == 0.15
    assert parse_tyre("disc:0.3").radius == 0.3
    assert str(parse_tyre("disc:0.3")) == "disc:0.3"
    with pytest.raises(dataclasses.FrozenInstanceError):
        parse_tyre("disc:0.3").size = 1.0


@pytest.mark.parametrize("text, needle", [
    ("wheel:0.3", "unknown kind 'wheel'"),
    ("", "unknown kind ''"),
    ("disc", "expected disc:RADIUS"),
    ("disc:0.3:1", "expected disc:RADIUS"),
    ("patch", "expected patch:LENGTH"),
    ("point:1", "point takes no fields"),
    ("disc:abc", "radius must be a number in metres, got 'abc'"),
    ("patch:", "length must be a number in metres, got ''"),
    ("disc:0", "radius must be > 0"),
    ("disc:-0.3", "radius must be > 0"),
    ("patch:0", "length must be > 0"),
    ("disc:inf", "radius must be > 0 and finite"),
    ("disc:nan", "radius must be > 0 and finite"),
])
def test_parse_tyre_refuses_bad_text(text, needle):
    with pytest.raises(ParameterError) as exc:
        parse_tyre(text)
    msg = str(exc.value)
    assert "`--tyre`" in msg and needle in msg and repr(text) in msg, msg


@pytest.mark.parametrize("kind, size", [("disc", None), ("disc", 0.0), ("patch", -1.0),
                                        ("point", 0.3), ("wheel", 0.3)])
def test_tyre_refuses_bad_fields(kind, size):
    with pytest.raises(ParameterError):
        Tyre(kind, size)


def test_bad_road_and_tyre_arguments():
    with pytest.raises(ParameterError, match="road"):
        effective_height("bump", "disc:0.3", 0.0)
    with pytest.raises(ParameterError, match="tyre"):
        effective_height(SINE, 0.3, 0.0)
    with pytest.raises(ParameterError, match="position"):
        effective_height(SINE, "disc:0.3", [0.0, np.nan])
    with pytest.raises(ParameterError, match="rtol"):
        effective_road(SINE, "disc:0.3", rtol=0.0)
    with pytest.raises(ParameterError, match="flat"):
        effective_road(SampledProfile([0, 1], [0, 0]), "disc:0.3")
