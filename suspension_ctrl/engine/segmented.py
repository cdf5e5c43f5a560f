"""Exact response of any contract model to a road that every wheel sees with its delay.

The road under wheel ``w`` is known piece by piece (:class:`~suspension_ctrl.roads.
profiles.RoadPieces`): ``y = a + b s + Re(c exp(i omega s))`` from each piece's start,
delayed by ``position_w / V``. The starts of every wheel's pieces, merged and sorted,
cut the time axis into segments on each of which every input (displacement or rate,
per wheel) is ``u0 + u1 s + Re(U exp(i omega s))`` in the segment's own time ``s``. So
``x' = A x + B u`` has on each segment the particular solution

    x_p(s) = alpha + beta s + Re(X exp(i omega s)),
    beta = -A^-1 B u1,  alpha = A^-1 (beta - B u0),  (i omega I - A) X = B U,

and, exactly, ``x(s) = x_p(s) + exp(A s) (x_k - x_p(0))`` with ``exp(A s)`` in modal
form (``V exp(Lambda s) V^-1``), or from :func:`scipy.linalg.expm` when ``A`` is
defective. Each output is then

    q(s) = q0 + q1 s + Re(F exp(i omega s)) + Re(sum_k M_k exp(lambda_k s)),

whose slope and curvature are known in closed form. Extremes are every segment's ends
(one-sided limits at each corner of the input) and every root of the slope, bracketed
on a grid of 8 samples per period of the fastest of the input and the modes still
alive (a mode whose part of every output has fallen below ``1e-14`` of its scale no
longer sets the grid: a fast, well damped mode costs a few samples after each corner)
and refined by Newton's method with the exact curvature; a sample that is a discrete
extremum with no sign change beside it (two close roots in one interval) is refined by
Newton from the sample. A bracket is refined only if its extremum could beat the
sampled one (``|q''|`` is bounded). After the last piece starts the search runs in
chunks until the envelope ``sum_k |M_k| exp(Re(lambda_k) s)`` shows that no later value
can beat those found, or falls below ``1e-14`` of the output's scale; the grid there
resolves only the modes still above ``1e-14`` of the scale.

Every point of a sweep over speed has the same number of segments, so the whole sweep
is solved at once: arrays have a leading axis of points.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from scipy.linalg import expm

from suspension_ctrl.constants import TWO_PI
from suspension_ctrl.engine.extremes import Extremes
from suspension_ctrl.errors import ParameterError, SimulationError
from suspension_ctrl.models.contract import Model
from suspension_ctrl.roots import bracketed_newton

_SAMPLES_PER_PERIOD = 8
_SETTLE = 1e-14
_EIG_CONDITION_LIMIT = 1e8
_CHUNK = 64  # grid intervals per chunk of the tail
_GRID_BUDGET = 20_000_000
_WORK = 2_000_000  # complex products per block of grid evaluation


def _nice(counts: np.ndarray) -> np.ndarray:
    """Round interval counts up to 1, 2, 3, 4, 6, 8, 12, ... (few distinct groups)."""
    counts = np.maximum(np.asarray(counts, float), 1.0)
    k = np.ceil(np.log2(counts) * 2.0) / 2.0
    nice = np.where(k % 1 == 0, 2.0**k, 1.5 * 2.0 ** np.floor(k))
    return np.maximum(nice, np.ceil(counts)).astype(int)


class SegmentedSolution:
    """The exact state and outputs of a model over a road, for ``P`` speeds at once.

    Parameters
    ----------
    model : Model
        The contract (SI); every mode must decay.
    road : road profile
        Anything with ``pieces(speed)`` (:class:`~suspension_ctrl.roads.profiles.
        VersedSineBump`, :class:`~suspension_ctrl.roads.profiles.TrapezoidBump`,
        :class:`~suspension_ctrl.roads.profiles.SampledProfile`).
    speeds : array_like
        Forward speeds [m/s], each > 0.

    Raises
    ------
    SimulationError
        If a mode does not decay, or the input's frequency is a mode's.
    """

    def __init__(self, model: Model, road: object, speeds: Sequence[float]) -> None:
        a, b, c, d = model.road_matrices()
        self.model = model
        self.a, self.b, self.c, self.d = a, b, c, d
        speeds = np.atleast_1d(np.asarray(speeds, float))
        self.speeds = speeds
        n = a.shape[0]
        lam, vec = np.linalg.eig(a)
        if np.any(lam.real >= -1e-12 * np.maximum(np.abs(lam), 1e-300)):
            raise SimulationError(
                "every mode must decay: the model has an undamped or unstable mode, whose "
                "response to the road never settles")
        self.lam = lam
        cond = np.linalg.cond(vec)
        self.modal = bool(np.isfinite(cond) and cond < _EIG_CONDITION_LIMIT)
        if self.modal:
            self.vec, self.vinv = vec, np.linalg.inv(vec)
            self.cv = c @ vec
        many = getattr(road, "pieces_at", None)
        pieces = many(speeds) if callable(many) else [road.pieces(float(s)) for s in speeds]
        start = np.stack([p.start for p in pieces])  # (P, K)
        pa = np.stack([p.a for p in pieces])
        pb = np.stack([p.b for p in pieces])
        pc = np.stack([p.c for p in pieces])
        omega = np.array([p.omega for p in pieces])
        self.omega = omega
        delays = np.asarray(model.wheel_positions)[None, :] / speeds[:, None]  # (P, W)
        self.delays = delays
        npt, nk = start.shape
        brk = np.sort((delays[:, :, None] + start[:, None, :]).reshape(npt, -1), axis=1)
        self.t0 = brk  # (P, G) segment starts
        lengths = np.diff(brk, axis=1)
        self.length = np.concatenate([lengths, np.full((npt, 1), np.inf)], axis=1)
        self.duration = brk[:, -1]  # the last wheel leaves the feature
        g = brk.shape[1]
        mid = brk + np.where(np.isfinite(self.length), 0.5 * self.length, 1.0)
        m = b.shape[1]
        u0 = np.zeros((npt, g, m))
        u1 = np.zeros((npt, g, m))
        uu = np.zeros((npt, g, m), complex)
        for i, inp in enumerate(model.inputs):
            dw = delays[:, inp.wheel][:, None]
            k = np.sum(start[:, None, :] <= (mid - dw)[:, :, None], axis=2) - 1  # (P, G)
            on = k >= 0
            kk = np.clip(k, 0, nk - 1)
            s0 = brk - dw - np.take_along_axis(start, kk, axis=1)
            ak = np.take_along_axis(pa, kk, axis=1)
            bk = np.take_along_axis(pb, kk, axis=1)
            ck = np.take_along_axis(pc, kk, axis=1) * np.exp(1j * omega[:, None] * s0)
            if inp.signal == "displacement":
                u0[:, :, i] = np.where(on, ak + bk * s0, 0.0)
                u1[:, :, i] = np.where(on, bk, 0.0)
                uu[:, :, i] = np.where(on, ck, 0.0)
            else:
                u0[:, :, i] = np.where(on, bk, 0.0)
                uu[:, :, i] = np.where(on, 1j * omega[:, None] * ck, 0.0)
        self.u0, self.u1, self.uu = u0, u1, uu
        ainv = np.linalg.inv(a)
        beta = -np.einsum("ij,pgj->pgi", ainv @ b, u1)
        alpha = np.einsum("ij,pgj->pgi", ainv, beta - np.einsum("ij,pgj->pgi", b, u0))
        xx = np.zeros((npt, g, n), complex)
        live = np.any(uu != 0, axis=(1, 2))
        if np.any(live):
            shift = 1j * omega[live, None, None] * np.eye(n) - a
            if np.any(np.linalg.cond(shift) > 1e12):
                raise SimulationError(
                    "the road's frequency is (nearly) a mode of the model: an undamped "
                    "resonance has no exact particular solution here")
            rhs = np.einsum("ij,pgj->pig", b.astype(complex), uu[live])
            xx[live] = np.linalg.solve(shift, rhs).transpose(0, 2, 1)
        self.alpha, self.beta, self.xx = alpha, beta, xx
        # the state at each segment's start, from the one before
        x = np.zeros((npt, g, n))
        w = np.zeros((npt, g, n))
        for j in range(g):
            w[:, j] = x[:, j] - alpha[:, j] - xx[:, j].real
            if j + 1 < g:
                h = lengths[:, j]
                xp = alpha[:, j] + beta[:, j] * h[:, None] + (
                    xx[:, j] * np.exp(1j * omega * h)[:, None]).real
                x[:, j + 1] = xp + self._free(h, w[:, j])
        self.x0, self.w = x, w
        self.q0 = np.einsum("ij,pgj->pgi", c, alpha) + np.einsum("ij,pgj->pgi", d, u0)
        self.q1 = np.einsum("ij,pgj->pgi", c, beta) + np.einsum("ij,pgj->pgi", d, u1)
        self.ff = np.einsum("ij,pgj->pgi", c.astype(complex), xx) + np.einsum(
            "ij,pgj->pgi", d.astype(complex), uu)
        if self.modal:
            z = np.einsum("ij,pgj->pgi", self.vinv, w.astype(complex))
            amp = self.cv[None, None, :, :] * z[:, :, None, :]  # (P, G, p, n)
            # one mode of each complex-conjugate pair, its amplitude doubled: the
            # outputs are real, so Re(M e^(l s) + conj(M) e^(conj(l) s)) = Re(2 M e^(l s))
            tol = 1e-12 * np.maximum(np.abs(lam), 1.0)
            upper, real = lam.imag > tol, np.abs(lam.imag) <= tol
            keep = upper | real
            self.lam_f = lam[keep]
            self.amp = amp[..., keep] * np.where(upper[keep], 2.0, 1.0)
        self.n_points, self.n_segments = npt, g

    # -- evaluation -------------------------------------------------------------------
    def _free(self, h: np.ndarray, w: np.ndarray) -> np.ndarray:
        """``exp(A h_p) w_p`` for every point ``p``."""
        if self.modal:
            z = w.astype(complex) @ self.vinv.T
            return ((np.exp(self.lam[None, :] * h[:, None]) * z) @ self.vec.T).real
        return np.stack([expm(self.a * hp) @ wp for hp, wp in zip(h, w, strict=True)])

    def locate(self, point: int, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Segment and local time of times ``t`` [s] at point ``point``."""
        seg = np.clip(np.searchsorted(self.t0[point], t, side="right") - 1, 0,
                      self.n_segments - 1)
        return seg, t - self.t0[point, seg]

    def values(self, p: np.ndarray, g: np.ndarray, s: np.ndarray, js: np.ndarray,
               orders: Sequence[int]) -> list[np.ndarray]:
        """Outputs ``js`` and their time derivatives ``orders`` at ``(p, g, s)`` (flat).

        Returns
        -------
        list of ndarray
            One per order, shape ``(N, len(js))``.
        """
        q0, q1, ff = (x[p, g][:, js] for x in (self.q0, self.q1, self.ff))
        om, ss = self.omega[p][:, None], s[:, None]
        out = []
        if self.modal:
            e = np.exp(self.lam_f[None, :] * ss)  # (N, k)
            amp = self.amp[p, g][:, js, :]
            for k in orders:
                free = np.einsum("Nn,Njn->Nj", e * self.lam_f**k, amp).real
                out.append(free + _particular(q0, q1, ff, om, ss, k))
            return out
        cj = self.c[js]
        for k in orders:
            free = np.stack([np.linalg.matrix_power(self.a, k) @ expm(self.a * si) @ wi
                             for si, wi in zip(s, self.w[p, g], strict=True)]) if s.size else (
                np.zeros((0, self.a.shape[0])))
            out.append(free @ cj.T + _particular(q0, q1, ff, om, ss, k))
        return out

    def grid_values(self, p: np.ndarray, g: np.ndarray, s: np.ndarray,
                    js: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Value and slope of outputs ``js`` on grid rows ``s`` (R, S) of rows ``(p, g)``.

        Each row's exponentials are computed once for all the outputs. Returns arrays of
        shape ``(R, S, J)``.
        """
        if not self.modal:
            val, der = self.values(np.repeat(p, s.shape[1]), np.repeat(g, s.shape[1]),
                                   s.ravel(), js, (0, 1))
            shape = (*s.shape, js.size)
            return val.reshape(shape), der.reshape(shape)
        e = np.exp(self.lam_f[None, None, :] * s[..., None])  # (R, S, k)
        amp = self.amp[p, g][:, js, :]  # (R, J, k)
        both = np.concatenate([amp, amp * self.lam_f], axis=1)  # value and slope rows
        vd = np.matmul(e, both.transpose(0, 2, 1)).real  # (R, S, 2J)
        nj = js.size
        val, der = vd[..., :nj], vd[..., nj:]
        iw = 1j * self.omega[p][:, None, None]
        if np.any(self.ff[p, g][:, js] != 0):
            e_in = self.ff[p, g][:, None, js] * np.exp(iw * s[..., None])
            val += e_in.real
            der += (iw * e_in).real
        q1 = self.q1[p, g][:, None, js]
        val += self.q0[p, g][:, None, js] + q1 * s[..., None]
        der += q1
        return val, der

    def evaluate(self, point: int, t: np.ndarray) -> np.ndarray:
        """Every output at times ``t`` [s] at point ``point``: shape ``(p, len(t))``.

        Zero before the first wheel reaches the road feature (``t < 0``).
        """
        t = np.asarray(t, float).ravel()
        seg, s = self.locate(point, t)
        js = np.arange(self.c.shape[0])
        (q,) = self.values(np.full(t.size, point), seg, s, js, (0,))
        q[t < 0] = 0.0
        return q.T

    def states(self, point: int, t: np.ndarray) -> np.ndarray:
        """The state at times ``t`` [s] at point ``point``: shape ``(n, len(t))``."""
        t = np.asarray(t, float).ravel()
        seg, s = self.locate(point, t)
        om = self.omega[point]
        xp = self.alpha[point, seg] + self.beta[point, seg] * s[:, None] + (
            self.xx[point, seg] * np.exp(1j * om * s)[:, None]).real
        x = xp + (self._free(s, self.w[point, seg]) if s.size else 0.0)
        x[t < 0] = 0.0
        return x.T

    # -- extremes ---------------------------------------------------------------------
    def _bounds(self, p: np.ndarray, g: np.ndarray, js: np.ndarray, s: np.ndarray,
                order: int) -> np.ndarray:
        """Bound on ``|d^order (q - q0 - q1 s)|`` for ``s' >= s``: shape ``(N, J)``."""
        om = np.abs(self.omega[p])[:, None]
        forced = np.abs(self.ff[p, g][:, js]) * om**order
        if self.modal:
            decay = np.exp(self.lam_f.real[None, :] * s[:, None])  # (N, k)
            mods = np.einsum("Njn,Nn->Nj", np.abs(self.amp[p, g][:, js, :]),
                             decay * np.abs(self.lam_f) ** order)
            return forced + mods
        # defective A: ||C_j|| ||A^order expm(A s)|| ||w||, the norm computed once per s
        out = np.empty((s.size, js.size))
        ak = np.linalg.matrix_power(self.a, order)
        for i, (si, wi) in enumerate(zip(s, self.w[p, g], strict=True)):
            v = ak @ expm(self.a * si) @ wi
            out[i] = np.abs(self.c[js]) @ np.abs(v)
        return forced + out

    def extremes(self, outputs: Sequence[int]) -> list[Extremes]:
        """Exact extremes of outputs ``outputs`` (row indices) at every point.

        Returns
        -------
        list of Extremes
            One per output; arrays over the points, times [s] from the first wheel
            reaching the road feature.
        """
        js = np.asarray(list(outputs), int)
        nj = js.size
        npt, ng = self.n_points, self.n_segments
        self._best = {key: np.full((npt, nj), init) for key, init in
                      (("pmax", -np.inf), ("pmin", np.inf), ("rmax", -np.inf),
                       ("rmin", np.inf))}
        self._when = {key: np.zeros((npt, nj)) for key in self._best}
        best, when, merge = self._best, self._when, self._merge

        # segment ends: one-sided limits at every corner of the input
        fin_p, fin_g = np.nonzero(np.isfinite(self.length))
        for s_end in (np.zeros(fin_p.size), self.length[fin_p, fin_g]):
            (q,) = self.values(fin_p, fin_g, s_end, js, (0,))
            merge("p", fin_p, self.t0[fin_p, fin_g] + s_end, q)
        tail_p = np.arange(npt)
        tail_g = np.full(npt, ng - 1)
        (q,) = self.values(tail_p, tail_g, np.zeros(npt), js, (0,))
        merge("r", tail_p, self.t0[:, -1], q)
        # the passage: grid over every finite segment, each cut where its fast modes die
        keep = self.length[fin_p, fin_g] > 0
        rp, rg, rlo, rhi, rcount = self._passage_pieces(fin_p[keep], fin_g[keep], js)
        self._search("p", rp, rg, rlo, rhi, rcount, js)
        # after it: chunks until no later value can matter
        scale = np.maximum(np.maximum(np.abs(best["pmax"]), np.abs(best["pmin"])), 1e-300)
        lo = np.zeros(npt)
        open_ = np.ones(npt, bool)
        used = 0
        while np.any(open_):
            pts = np.flatnonzero(open_)
            span = _CHUNK * self._tail_step(pts, tail_g[pts], js, lo[pts], scale[pts])
            self._search("r", pts, tail_g[pts], lo[pts], lo[pts] + span,
                         np.full(pts.size, _CHUNK), js)
            used += _CHUNK * pts.size
            lo[pts] += span
            env = self._bounds(pts, tail_g[pts], js, lo[pts], 0)  # (N, J)
            q_inf = self.q0[pts, -1][:, js]
            settled = env <= _SETTLE * np.maximum(scale[pts], np.abs(q_inf))
            beaten = (q_inf + env <= best["rmax"][pts]) & (q_inf - env >= best["rmin"][pts])
            open_[pts] = ~np.all(settled | beaten, axis=1)
            if used > _GRID_BUDGET:
                raise SimulationError(
                    f"the exact search needs more than {_GRID_BUDGET:,} grid samples after "
                    "the passage: the response decays too slowly (slowest decay "
                    f"{float(np.min(-self.lam.real)):.3g} 1/s) for its fastest mode "
                    f"({float(np.abs(self.lam).max()):.3g} rad/s)")
        out = []
        for jj in range(nj):
            out.append(Extremes(best["pmax"][:, jj], when["pmax"][:, jj], best["pmin"][:, jj],
                                when["pmin"][:, jj], best["rmax"][:, jj], when["rmax"][:, jj],
                                best["rmin"][:, jj], when["rmin"][:, jj]))
        return out

    def _passage_pieces(self, p: np.ndarray, g: np.ndarray, js: np.ndarray):
        """The finite segments ``(p, g)`` cut where their fastest modes die out.

        A mode whose part of every output has fallen below ``1e-14`` of the output's
        scale on the segment (``|M| exp(Re(lambda) s)``, from its start) changes no value
        beyond rounding from then on, so past that time the grid resolves only the
        modes still alive and the input (8 samples per period of the fastest). A fast,
        well damped mode (a stiff actuator, say) then costs a few samples after each
        corner instead of setting the grid of the whole passage.

        Returns
        -------
        tuple of ndarray
            Rows' points and segments, local ``lo`` and ``hi`` [s] and interval counts.
        """
        length = self.length[p, g]
        om = np.abs(self.omega[p])
        if not self.modal or p.size == 0:
            fastest = np.maximum(np.abs(self.lam).max(), om)
            counts = np.ceil(length / (TWO_PI / (_SAMPLES_PER_PERIOD * fastest)))
            return p, g, np.zeros(p.size), length, counts.astype(int)
        amp = np.abs(self.amp[p, g][:, js, :])  # (N, J, k)
        scale = (np.abs(self.q0[p, g][:, js]) + np.abs(self.q1[p, g][:, js]) * length[:, None]
                 + np.abs(self.ff[p, g][:, js]) + amp.sum(axis=2))
        part = (amp / np.maximum(scale, 1e-300)[..., None]).max(axis=1)  # (N, k)
        sigma = -self.lam_f.real
        with np.errstate(divide="ignore"):
            death = np.where(part > _SETTLE, np.log(part / _SETTLE) / sigma, 0.0)
        speed = np.abs(self.lam_f)
        order = np.argsort(-speed)  # fastest first
        # cut times: where the fastest still-living mode dies, in the segment
        cuts = np.sort(np.clip(death, 0.0, length[:, None]), axis=1)  # (N, k)
        edges = np.concatenate([np.zeros((p.size, 1)), cuts, length[:, None]], axis=1)
        rows, los, his, counts = [], [], [], []
        for i in range(edges.shape[1] - 1):
            lo, hi = edges[:, i], edges[:, i + 1]
            alive = death > lo[:, None] + 0.5 * (hi - lo)[:, None]  # (N, k) on this piece
            fast = np.where(alive[:, order], speed[order][None, :], 0.0).max(axis=1)
            fastest = np.maximum(fast, om)  # 0: the outputs are linear in time here
            use = (hi > lo) | ((i == 0) & (length == 0))
            rows.append(np.flatnonzero(use))
            los.append(lo[use])
            his.append(hi[use])
            counts.append(np.ceil((hi - lo)[use] * _SAMPLES_PER_PERIOD * fastest[use] / TWO_PI))
        idx = np.concatenate(rows)
        return (p[idx], g[idx], np.concatenate(los), np.concatenate(his),
                np.maximum(np.concatenate(counts), 1).astype(int))

    def _tail_step(self, p: np.ndarray, g: np.ndarray, js: np.ndarray, s: np.ndarray,
                   scale: np.ndarray) -> np.ndarray:
        """Grid step after the passage from ``s`` on: 8 samples per period of the
        fastest mode whose part of any output is still above ``1e-14`` of its scale.

        A mode below that bound from ``s`` on changes no value beyond rounding (nor, by
        ``|lambda|`` times as much, any slope), so the grid need not resolve it.
        """
        if not self.modal:
            return TWO_PI / (_SAMPLES_PER_PERIOD * np.abs(self.lam).max()) * np.ones(p.size)
        part = np.abs(self.amp[p, g][:, js, :]).max(axis=1)  # (N, k)
        part = part * np.exp(self.lam_f.real[None, :] * s[:, None])
        q_inf = np.abs(self.q0[p, g][:, js]).max(axis=1)
        live = part > _SETTLE * np.maximum(scale.max(axis=1), q_inf)[:, None]
        fastest = np.where(live, np.abs(self.lam_f)[None, :], 0.0).max(axis=1)
        fastest = np.where(fastest > 0, fastest, np.abs(self.lam_f).min())
        return TWO_PI / (_SAMPLES_PER_PERIOD * fastest)

    def _search(self, phase: str, p: np.ndarray, g: np.ndarray, lo: np.ndarray,
                hi: np.ndarray, counts: np.ndarray, js: np.ndarray) -> None:
        """Grid, brackets and Newton on ``[lo, hi]`` of rows ``(p, g)``; merge candidates."""
        if p.size == 0:
            return
        nj = js.size
        merge, best = self._merge, self._best
        counts = _nice(counts)
        if int(counts.sum()) > _GRID_BUDGET:
            raise SimulationError(
                f"the exact search needs {int(counts.sum()):,} grid samples (limit "
                f"{_GRID_BUDGET:,}): the passage (up to {float(np.max(hi - lo)):.3g} s at "
                f"{float(self.speeds[p].min()):.3g} m/s) is too long for the model's fastest "
                f"mode ({float(np.abs(self.lam).max()):.3g} rad/s); a higher speed or fewer "
                "speeds at once")
        br = []
        for size in np.unique(counts):
            rows_all = np.flatnonzero(counts == size)
            per = max(1, _WORK // ((size + 1) * nj * max(self.lam.size, 1)))
            for start in range(0, rows_all.size, per):
                rows = rows_all[start:start + per]
                frac = np.linspace(0.0, 1.0, size + 1)
                s = lo[rows, None] + (hi - lo)[rows, None] * frac[None, :]  # (R, S)
                val, der = self.grid_values(p[rows], g[rows], s, js)
                # a slope that vanishes at a segment's start (from rest, say) does so only
                # up to the rounding of the terms it sums: that noise must not bracket a
                # root beside the start, whose value is a candidate anyway
                terms = self._bounds(p[rows], g[rows], js, lo[rows], 1) + np.abs(
                    self.q1[p[rows], g[rows]][:, js])
                der[:, 0] = np.where(np.abs(der[:, 0]) <= 1e-12 * terms, 0.0, der[:, 0])
                t_glob = self.t0[p[rows], g[rows]][:, None] + s  # (R, S)
                # sampled extremes first: they set the bar for the brackets
                imax = np.argmax(val, axis=1)  # (R, J)
                imin = np.argmin(val, axis=1)
                vmax = np.take_along_axis(val, imax[:, None, :], axis=1)[:, 0]
                vmin = np.take_along_axis(val, imin[:, None, :], axis=1)[:, 0]
                merge(phase, p[rows], np.take_along_axis(t_glob, imax, axis=1), vmax)
                merge(phase, p[rows], np.take_along_axis(t_glob, imin, axis=1), vmin)
                curv = self._bounds(p[rows], g[rows], js, lo[rows], 2)  # (R, J)
                step = ((hi - lo)[rows] / size)[:, None]
                slack = 0.125 * curv * step**2  # |q - chord| <= K h^2 / 8
                bar_max = best[phase + "max"][p[rows]][:, None, :]
                bar_min = best[phase + "min"][p[rows]][:, None, :]
                # only intervals whose values could reach the best so far are looked at
                could = (np.maximum(val[:, :-1], val[:, 1:]) + slack[:, None, :] >= bar_max) | (
                    np.minimum(val[:, :-1], val[:, 1:]) - slack[:, None, :] <= bar_min)
                r, k, jj = np.nonzero(could)
                d_a, d_b = der[r, k, jj], der[r, k + 1, jj]
                v_a, v_b = val[r, k, jj], val[r, k + 1, jj]
                sl_r = slack[r, jj]
                sc = d_a * d_b < 0
                want = sc & np.where(d_a > 0, np.maximum(v_a, v_b) + sl_r >= bar_max[r, 0, jj],
                                     np.minimum(v_a, v_b) - sl_r <= bar_min[r, 0, jj])
                br.append((rows[r[want]], jj[want], s[r[want], k[want]],
                           s[r[want], k[want] + 1], d_a[want], d_b[want]))
                # a sample that is a discrete extremum with no sign change beside it: a
                # pair of close roots inside one interval; Newton from the sample
                near = np.zeros(val.shape, bool)  # samples at the ends of those intervals
                near[r, k, jj] = True
                near[r, k + 1, jj] = True
                r2, i2, j2 = np.nonzero(near[:, 1:-1])
                i2 = i2 + 1
                dm, d0, dp = der[r2, i2 - 1, j2], der[r2, i2, j2], der[r2, i2 + 1, j2]
                vm, v0, vp = val[r2, i2 - 1, j2], val[r2, i2, j2], val[r2, i2 + 1, j2]
                lone = (dm * d0 >= 0) & (d0 * dp >= 0) & (d0 != 0) & (
                    ((v0 >= vm) & (v0 >= vp)) | ((v0 <= vm) & (v0 <= vp)))
                r2, i2, j2 = r2[lone], i2[lone], j2[lone]
                if r2.size:
                    sl = s[r2, i2]
                    a_lo, a_hi = s[r2, i2 - 1], s[r2, i2 + 1]
                    ip, ig = p[rows][r2], g[rows][r2]
                    for _ in range(20):
                        d1, d2 = self._item_values(ip, ig, js[j2], sl, (1, 2))
                        with np.errstate(divide="ignore", invalid="ignore"):
                            new = np.clip(sl - np.where(d2 != 0, d1 / d2, 0.0), a_lo, a_hi)
                        done = np.all(np.abs(new - sl) <= 1e-15 * np.maximum(np.abs(sl), 1.0))
                        sl = new
                        if done:
                            break
                    self._merge_items(phase, ip, ig, j2, sl, js)
        if not br:
            return
        rows, jj, blo, bhi, glo, ghi = (np.concatenate(x) for x in zip(*br, strict=True))
        if rows.size == 0:
            return
        bp, bg = p[rows], g[rows]

        def slope(a: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            d1, d2 = self._item_values(bp[a], bg[a], js[jj[a]], t, (1, 2))
            return d1, d2

        root, _, _, _ = bracketed_newton(slope, blo, bhi, glo, ghi, step_tol=1e-14,
                                         width_tol=1e-15, max_iter=60)
        self._merge_items(phase, bp, bg, jj, root, js)

    def _item_values(self, p: np.ndarray, g: np.ndarray, j: np.ndarray, s: np.ndarray,
                     orders: Sequence[int]) -> list[np.ndarray]:
        """Output ``j`` (one per item) and its derivatives at ``(p, g, s)``: (N,) each."""
        if not self.modal:
            out = []
            for k in orders:
                full = []
                for pi, gi, ji, si in zip(p, g, j, s, strict=True):
                    (v,) = self.values(np.array([pi]), np.array([gi]), np.array([si]),
                                       np.array([ji]), (k,))
                    full.append(v[0, 0])
                out.append(np.array(full))
            return out
        q0, q1, ff = (x[p, g, j] for x in (self.q0, self.q1, self.ff))
        om = self.omega[p]
        e = np.exp(self.lam_f[None, :] * s[:, None])
        amp = self.amp[p, g, j]  # (N, k)
        return [((e * self.lam_f**k) * amp).sum(axis=1).real
                + _particular(q0, q1, ff, om, s, k) for k in orders]

    def _merge_items(self, phase: str, p: np.ndarray, g: np.ndarray, jj: np.ndarray,
                     s: np.ndarray, js: np.ndarray) -> None:
        """Merge single-output candidates (item ``i`` is output ``js[jj[i]]``)."""
        (v,) = self._item_values(p, g, js[jj], s, (0,))
        vals = np.full((p.size, js.size), np.nan)
        vals[np.arange(p.size), jj] = v
        self._merge(phase, p, self.t0[p, g] + s, vals)

    def _merge(self, phase: str, p: np.ndarray, t: np.ndarray, vals: np.ndarray) -> None:
        """Keep the best candidates: points ``p`` (N,), times ``t`` (N,) or (N, J) [s],
        values (N, J), ``nan`` where a row is no candidate for an output."""
        nj = vals.shape[1]
        tt = np.broadcast_to(t[:, None] if t.ndim == 1 else t, vals.shape)
        idx = (p[:, None] * nj + np.arange(nj)[None, :]).ravel()
        v, tv = vals.ravel(), tt.ravel()
        ok = ~np.isnan(v)
        idx, v, tv = idx[ok], v[ok], tv[ok]
        for key, larger in ((phase + "max", True), (phase + "min", False)):
            cur, tim = self._best[key].reshape(-1), self._when[key].reshape(-1)
            top = np.full(cur.size, -np.inf if larger else np.inf)
            (np.maximum if larger else np.minimum).at(top, idx, v)
            hit = (v == top[idx]) & ((v > cur[idx]) if larger else (v < cur[idx]))
            cur[idx[hit]] = v[hit]
            tim[idx[hit]] = tv[hit]


def _particular(q0: np.ndarray, q1: np.ndarray, ff: np.ndarray, om: np.ndarray,
                s: np.ndarray, k: int) -> np.ndarray:
    """Derivative ``k`` of the particular part ``q0 + q1 s + Re(F exp(i omega s))``."""
    val = (ff * np.exp(1j * om * s) * (1j * om) ** k).real
    if k == 0:
        return val + q0 + q1 * s
    if k == 1:
        return val + q1
    return val


def check_model_road(model: Model, road: object) -> None:
    """Clear errors for a road without pieces or a model without road inputs."""
    if not callable(getattr(road, "pieces", None)):
        raise ParameterError(
            "`road`: must be a road profile (VersedSineBump, TrapezoidBump, SampledProfile), "
            f"got {type(road).__name__}")
    if model.n_road_inputs == 0:
        raise ParameterError("`model`: has no road input")


__all__ = ["SegmentedSolution", "check_model_road"]
