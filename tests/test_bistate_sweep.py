"""The vectorised bi-state SDOF spectrum against independent answers, and its chunking.

The reference below is written from the equation of motion alone (nothing from
``suspension_ctrl``): the normalised SDOF ``z'' + 2 c z' + z = -y''`` over the versed
sine ``y = (1 - cos(r theta)) / 2``, ``0 <= theta <= 2 pi / r``, integrated by DOP853 at
rtol 1e-12 in pieces of constant ``c``; a jounce/rebound piece ends at a terminal event
``z' = 0``, the bump's end is a split. Peaks are sampled from the dense output and every
sampled local maximum of ``|q|`` near the best is refined by ``brentq`` on ``q'``. After
the bump the run stops once ``sqrt(1 + 4 c_max^2) |(z, z')|``, which bounds every later
``|q|``, is below each residual found (or after three periods if nothing is damped).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from suspension_ctrl import hybrid
from suspension_ctrl.engine import closed_form
from suspension_ctrl.hybrid import sdof_sweep

TWO_PI = 2.0 * math.pi
NAMES = ("acceleration", "displacement", "relative_displacement", "relative_velocity")


def _piece_peaks(sol, a, b, r, c, on, best):
    """Update ``best`` (4,) with the sampled and refined ``max |q|`` of one piece."""
    n = max(int(math.ceil((b - a) / (min(TWO_PI, TWO_PI / r) / 400))), 8)
    th = np.linspace(a, b, n + 1)

    def outputs(t):
        t = np.asarray(t, float)
        z, zd = sol.sol(t)
        ydd = 0.5 * r * r * np.cos(r * t) * on
        zdd = -ydd - 2.0 * c * zd - z
        zddd = 0.5 * r**3 * np.sin(r * t) * on - 2.0 * c * zdd - zd
        y = 0.5 * (1.0 - np.cos(r * t)) * on
        yd = 0.5 * r * np.sin(r * t) * on
        q = np.array([-z - 2.0 * c * zd, z + y, z, zd])
        dq = np.array([-zd - 2.0 * c * zdd, zd + yd, zd, zdd])
        del zddd
        return q, dq

    q, dq = outputs(th)
    for k in range(4):
        s = np.abs(q[k])
        best[k] = max(best[k], float(s.max()))
        ext = np.concatenate([[-np.inf], s, [-np.inf]])
        peak = (ext[1:-1] >= ext[:-2]) & (ext[1:-1] >= ext[2:]) & (s >= 0.99 * best[k])
        for i in np.flatnonzero(peak):
            for j0, j1 in ((max(i - 1, 0), i), (i, min(i + 1, n))):
                if j0 < j1 and dq[k, j0] * dq[k, j1] < 0:
                    t = brentq(lambda x, k=k: float(outputs(x)[1][k]), th[j0], th[j1],
                               xtol=1e-15)
                    best[k] = max(best[k], abs(float(outputs(t)[0][k])))


def reference(kind: str, r: float, zeta: float, alpha: float) -> tuple[np.ndarray, ...]:
    """Primary and residual ``max |q|`` of :data:`NAMES` and the switches on the bump."""
    th_end = TWO_PI / r
    if kind == "jounce-rebound":
        def coef(on, sign):
            return zeta if sign > 0 else alpha * zeta
        c_max = max(zeta, alpha * zeta)
    else:
        def coef(on, sign):
            return alpha * zeta if on else zeta
        c_max = zeta
    switching = kind == "jounce-rebound" and c_max > 0
    t0, s0, on, sign = 0.0, np.zeros(2), True, -1.0
    primary, residual = np.zeros(4), np.zeros(4)
    switches = 0
    while True:
        c = coef(on, sign)
        stop = th_end if on else t0 + TWO_PI

        def rhs(th, s, c=c, on=on):
            return [s[1], -0.5 * r * r * math.cos(r * th) * on - 2.0 * c * s[1] - s[0]]

        events = None
        if switching:
            def edge(th, s):
                return s[1]
            edge.terminal = True
            edge.direction = 1.0 if sign < 0 else -1.0
            events = [edge]
        sol = solve_ivp(rhs, (t0, stop), s0, method="DOP853", rtol=1e-12, atol=1e-14,
                        dense_output=True, events=events)
        assert sol.success, sol.message
        t1 = float(sol.t[-1])
        _piece_peaks(sol, t0, t1, r, c, on, primary if on else residual)
        if sol.status == 1:
            t0, s0 = float(sol.t_events[0][0]), np.array([sol.y_events[0][0][0], 0.0])
            sign = -sign
            switches += on
        else:
            t0, s0 = t1, sol.y[:, -1].copy()
            if on:
                on = False
                continue
        if on:
            continue
        bound = math.sqrt(1.0 + 4.0 * c_max**2) * math.hypot(*s0)
        if bound < residual.min() or (c_max == 0 and t0 > th_end + 3 * TWO_PI):
            return primary, residual, switches


CASES = [
    # kind, r, zeta, alpha
    ("jounce-rebound", 0.3, 0.2, 0.0),   # long bump, many switches, undamped jounce
    ("jounce-rebound", 1.0, 0.3, 0.0),   # undamped jounce at resonance with the bump
    ("jounce-rebound", 3.0, 0.5, 0.5),
    ("jounce-rebound", 30.0, 0.2, 0.5),  # short bump
    ("jounce-rebound", 2.0, 1.3, 0.5),   # overdamped rebound
    ("jounce-rebound", 1.5, 0.5, 2.0),   # critically damped jounce
    ("jounce-rebound", 0.7, 0.4, 3.0),   # overdamped jounce
    ("switched", 0.3, 0.2, 0.5),
    ("switched", 1.0, 0.3, 0.0),         # undamped on the bump at resonance
    ("switched", 10.0, 0.0, 0.5),        # undamped throughout: periodic residual
    ("switched", 2.0, 1.3, 0.5),         # overdamped after the bump
    ("switched", 0.5, 0.5, 2.0),         # critically damped on the bump
    ("switched", 30.0, 0.5, 0.0),
]


@pytest.mark.parametrize(("kind", "r", "zeta", "alpha"), CASES)
def test_sweep_matches_the_dop853_reference(kind, r, zeta, alpha):
    ds = hybrid.bistate_spectrum([r], [zeta], [alpha], damper=kind).dataset
    primary, residual, switches = reference(kind, r, zeta, alpha)
    for k, q in enumerate(NAMES):
        got_p = float(ds[f"primary_{q}"].values.ravel()[0])
        got_r = float(ds[f"residual_{q}"].values.ravel()[0])
        got = float(ds[f"peak_{q}"].values.ravel()[0])
        assert got_p == pytest.approx(primary[k], rel=1e-9), q
        assert got_r == pytest.approx(residual[k], rel=1e-9), q
        assert got == pytest.approx(max(primary[k], residual[k]), rel=1e-9), q
    assert int(ds["switches_on_bump"].values.ravel()[0]) == switches


def test_linear_sweep_is_the_closed_form():
    """Linear, and alpha = 1 of both bi-state dampers, at, below and above critical."""
    r = np.array([0.2, 0.7, 1.0, 3.0, 30.0])
    zeta = np.array([0.0, 0.05, 0.3, 1.0, 2.0])
    exp = closed_form.normalised_peaks(r[:, None], zeta[None, :], NAMES)
    for kind in ("linear", "jounce-rebound", "switched"):
        ds = hybrid.bistate_spectrum(r, zeta, 1.0, damper=kind).dataset
        for q in NAMES:
            for part in ("peak", "primary", "residual"):
                got = ds[f"{part}_{q}"].values[:, :, 0]
                want = np.asarray(getattr(exp[q], part), float)
                np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-14,
                                           err_msg=f"{kind} {part} {q}")


GRID = (np.array([0.25, 0.6, 1.0, 2.3, 7.0, 40.0]), np.array([0.0, 0.3, 1.3]),
        np.array([0.0, 0.5, 2.0]))


def _bits(ds) -> dict[str, bytes]:
    return {k: np.ascontiguousarray(ds[k].values).tobytes() for k in ds.data_vars}


@pytest.mark.parametrize("kind", ["jounce-rebound", "switched"])
def test_chunks_give_the_same_bits(kind):
    """Each point's result depends on that point only: a grid computed in two chunks
    (split along any axis) equals the whole call bit for bit."""
    r, z, a = GRID
    whole = hybrid.bistate_spectrum(r, z, a, damper=kind).dataset
    ref = _bits(whole)
    for axis, values in (("ratio", r), ("zeta", z), ("alpha", a)):
        cut = values.size // 2
        parts = []
        for sel in (slice(None, cut), slice(cut, None)):
            args = {"ratio": r, "zeta": z, "alpha": a}
            args[axis] = values[sel]
            parts.append(hybrid.bistate_spectrum(args["ratio"], args["zeta"], args["alpha"],
                                                 damper=kind).dataset)
        joined = {k: np.concatenate([p[k].values for p in parts],
                                    axis=("ratio", "zeta", "alpha").index(axis))
                  for k in whole.data_vars}
        for k in whole.data_vars:
            assert np.ascontiguousarray(joined[k]).tobytes() == ref[k], (axis, k)


def test_each_point_alone_gives_the_same_bits():
    """The sweep on a shuffled subset of points returns those points' bits unchanged."""
    r, z, a = (x.ravel() for x in np.meshgrid(*GRID, indexing="ij"))
    table = np.zeros((r.size, 2, 2))
    table[:, :, 0] = (a * z)[:, None]
    table[:, :, 1] = z[:, None]
    out, redo = sdof_sweep.sweep(r, table, True)
    rng = np.random.default_rng(3)
    sub = rng.permutation(r.size)[:17]
    out2, redo2 = sdof_sweep.sweep(r[sub], table[sub], True)
    for key in ("peak", "time", "switches"):
        assert out2[key].tobytes() == out[key][..., sub].tobytes(), key
    assert np.array_equal(redo2, redo[sub])
    for p in sub[:3]:
        one, _ = sdof_sweep.sweep(r[p:p + 1], table[p:p + 1], True)
        assert one["peak"].tobytes() == out["peak"][..., p:p + 1].tobytes()


def test_the_sweep_certifies_resonance_and_heavy_damping():
    """No point of a grid with undamped states at and near resonance, critical and
    heavy damping is handed to the one-point path."""
    r = np.array([0.003, 0.3, 1.0 - 1e-9, 1.0, 1.0 + 2e-16, 1.0 + 1e-5, 3.0, 1e3, 1e4])
    for kind, edges in (("jounce-rebound", True), ("switched", False)):
        for z, a in ((0.0, 0.0), (0.3, 0.0), (1e-9, 1.0), (0.5, 2.0), (1.3, 0.5),
                     (50.0, 0.5)):
            table = np.zeros((r.size, 2, 2))
            if edges:
                table[:, :, 0], table[:, :, 1] = a * z, z
            else:
                table[:, 0, :], table[:, 1, :] = a * z, z
            _, redo = sdof_sweep.sweep(r, table, edges)
            assert not redo.any(), (kind, z, a, r[redo])


@pytest.mark.parametrize(("kind", "r", "zeta", "alpha"), [
    ("switched", 1.0 + 1e-9, 0.3, 0.0),
    ("switched", 1.0 - 3e-5, 1e-7, 1.0),
    ("jounce-rebound", 1.0 + 1e-8, 0.3, 0.0),
    ("jounce-rebound", 1.0 - 4e-4, 0.2, 0.0),
])
def test_near_resonance_is_exact(kind, r, zeta, alpha):
    ds = hybrid.bistate_spectrum([r], [zeta], [alpha], damper=kind).dataset
    primary, residual, _ = reference(kind, r, zeta, alpha)
    for k, q in enumerate(NAMES):
        assert float(ds[f"primary_{q}"].values.ravel()[0]) == pytest.approx(primary[k],
                                                                             rel=1e-9), q
        assert float(ds[f"residual_{q}"].values.ravel()[0]) == pytest.approx(residual[k],
                                                                              rel=1e-9), q
