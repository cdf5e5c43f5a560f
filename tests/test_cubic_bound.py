"""The cubic Taylor bound of the exact peak searches against the polynomial's own maximum."""

import numpy as np
import pytest

from suspension_ctrl.roots import cubic_max


def _exact_max(q0, d, c, m3, h):
    """Maximum of the cubic over [0, h] from the roots of its slope (numpy.roots)."""
    cand = [0.0, h]
    for r in np.roots([m3 / 2.0, c, d]) if m3 else np.roots([c, d]):
        if abs(r.imag) < 1e-12 and 0 < r.real < h:
            cand.append(r.real)
    return max(q0 + s * (d + s * (0.5 * c + s * m3 / 6.0)) for s in cand)


@pytest.mark.parametrize("seed", [1, 2])
def test_cubic_max_is_the_maximum(seed):
    rng = np.random.default_rng(seed)
    n = 400
    q0, d, c = rng.normal(size=(3, n))
    m3 = np.abs(rng.normal(size=n))
    m3[::5] = 0.0  # quadratics
    c[::11] = 0.0
    h = rng.uniform(0.01, 4.0, n)
    top = cubic_max(q0, d, c, m3, h)
    want = np.array([_exact_max(*args) for args in zip(q0, d, c, m3, h, strict=True)])
    assert np.allclose(top, want, rtol=1e-12, atol=1e-12)


def test_cubic_max_interior_maximum_and_edges():
    # q = 1 - 2 s + s^3 / 6 on [0, 1]: falling throughout, its maximum the start
    assert cubic_max(np.array([1.0]), np.array([-2.0]), np.array([0.0]), np.array([1.0]),
                     np.array([1.0]))[0] == pytest.approx(1.0)
    # q = 2 s - s^2 (c = -2): maximum 1 at s = 1 inside [0, 3]
    assert cubic_max(np.array([0.0]), np.array([2.0]), np.array([-2.0]), np.array([0.0]),
                     np.array([3.0]))[0] == pytest.approx(1.0, rel=1e-15)
    # q = 3 s - 2 s^2 + s^3 / 6: slope 3 - 4 s + s^2 / 2, roots 4 -+ sqrt(10); the
    # maximum inside [0, 2] is at 4 - sqrt(10)
    s = 4.0 - np.sqrt(10.0)
    want = 3 * s - 2 * s**2 + s**3 / 6
    assert cubic_max(np.array([0.0]), np.array([3.0]), np.array([-4.0]), np.array([1.0]),
                     np.array([2.0]))[0] == pytest.approx(want, rel=1e-14)
