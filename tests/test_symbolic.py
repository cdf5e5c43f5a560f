"""Checks of the SymPy derivation in ``symbolic/`` and of the kernels it emits.

The answers these tests compare against come from outside the code under test:
the equation of motion itself (tests 2 and 4), and a reference solution computed
here from scratch by other methods, at 30 significant digits (test 3): the Duhamel
(convolution) integral for the bump, the matrix exponential for the free motion.

Normalisation, as in ``symbolic/sdof.py``: hb = 1, wn = 1, theta = wn t,
``z'' + 2 zeta z' + z = -y''(theta)``, ``y = (1 - cos(r theta)) / 2`` for
``0 <= theta <= 2 pi / r``, zero initial state, ``x = z + y``; bump kernels take
``tau = t / tp = r theta / (2 pi)``; every derivative is with respect to theta.
"""

import importlib

import numpy as np
import pytest

from suspension_ctrl._generated import sdof_expressions, sdof_kernels

sp = pytest.importorskip("sympy")
mpmath = pytest.importorskip("mpmath")

BUMP_REGIMES = ("undamped", "undamped_resonant", "underdamped", "critical", "overdamped")
FREE_REGIMES = ("undamped", "underdamped", "critical", "overdamped")
BUMP_OUTPUTS = ("z", "z_d", "z_dd", "z_ddd", "x", "x_d", "x_dd", "x_ddd")
FREE_OUTPUTS = ("q", "q_d", "q_dd", "q_ddd")

#: Working precision of the reference solutions [significant digits].
DPS = 30


@pytest.fixture(scope="module")
def sdof(repo_root):
    return importlib.import_module("symbolic.sdof")


@pytest.fixture(scope="module")
def emit(repo_root):
    return importlib.import_module("symbolic.emit")


def bump_regime(r, zeta):
    """Regime of the bump kernels for (r, zeta), by the exact degenerate values."""
    if zeta == 0:
        return "undamped_resonant" if r == 1 else "undamped"
    if zeta < 1:
        return "underdamped"
    return "critical" if zeta == 1 else "overdamped"


def free_regime(zeta):
    """Regime of the free-response kernels for zeta."""
    if zeta == 0:
        return "undamped"
    if zeta < 1:
        return "underdamped"
    return "critical" if zeta == 1 else "overdamped"


# --------------------------------------------------------------------------------------
# 1. The committed generated files are what the derivation produces now.


def test_regime_and_output_names(sdof):
    assert sdof.BUMP_REGIMES == BUMP_REGIMES == sdof_kernels.BUMP_REGIMES
    assert sdof.FREE_REGIMES == FREE_REGIMES == sdof_kernels.FREE_REGIMES
    assert sdof.BUMP_OUTPUTS == BUMP_OUTPUTS == sdof_kernels.BUMP_OUTPUTS
    assert sdof.FREE_OUTPUTS == FREE_OUTPUTS == sdof_kernels.FREE_OUTPUTS


def test_generated_files_are_up_to_date(emit, repo_root):
    files = emit.generated_files()
    assert sorted(files) == [
        "approx_expressions.py", "approx_kernels.py", "sdof_expressions.py", "sdof_kernels.py"
    ]
    folder = repo_root / "suspension_ctrl" / "_generated"
    for name, text in files.items():
        path = folder / name
        assert path.exists(), f"{path} is missing: run `python -m symbolic.emit`"
        assert path.read_bytes() == text.encode("utf-8"), (
            f"{path} differs from what symbolic/ generates: run `python -m symbolic.emit`"
        )


def test_emit_check_detects_stale_files(emit, tmp_path, monkeypatch):
    files = {"sdof_kernels.py": "A = 1\n", "sdof_expressions.py": "B = 2\n"}
    monkeypatch.setattr(emit, "generated_files", lambda: files)
    assert emit.main(["--output", str(tmp_path)]) == 0
    assert {p.name: p.read_text() for p in tmp_path.iterdir()} == files
    assert emit.main(["--check", "--output", str(tmp_path)]) == 0
    (tmp_path / "sdof_kernels.py").write_text("A = 2\n")
    assert emit.main(["--check", "--output", str(tmp_path)]) == 1
    (tmp_path / "sdof_kernels.py").unlink()
    assert emit.main(["--check", "--output", str(tmp_path)]) == 1


# --------------------------------------------------------------------------------------
# 2. The closed forms satisfy the equation of motion and the initial conditions.


def _regime_values(sdof, regime):
    """(r, zeta) to use in the equation for a regime: numbers where the regime fixes them."""
    r = 1 if regime == "undamped_resonant" else sdof.r
    zeta = {"undamped": 0, "undamped_resonant": 0, "critical": 1}.get(regime, sdof.zeta)
    return r, zeta


def _is_zero(expr):
    return sp.simplify(expr) == 0


@pytest.mark.parametrize("regime", BUMP_REGIMES)
def test_bump_response_solves_the_equation(sdof, regime):
    theta, tau = sdof.theta, sdof.tau
    r, zeta = _regime_values(sdof, regime)
    out = sdof.bump_response(regime)
    assert sorted(out) == sorted(BUMP_OUTPUTS)
    allowed = (
        {tau} | ({sdof.r} if r == sdof.r else set()) | ({sdof.zeta} if zeta == sdof.zeta else set())
    )
    for name, expr in out.items():
        assert expr.free_symbols <= allowed, (name, expr.free_symbols)
    # Back from tau = t / tp to theta = wn t = 2 pi tau / r.
    f = {k: v.subs(tau, r * theta / (2 * sp.pi)) for k, v in out.items()}
    y = (1 - sp.cos(r * theta)) / 2  # written here, not taken from sdof.base_input()
    z = f["z"]
    residual = sp.diff(z, theta, 2) + 2 * zeta * sp.diff(z, theta) + z + sp.diff(y, theta, 2)
    assert _is_zero(residual), f"{regime}: z'' + 2 zeta z' + z + y'' = {sp.simplify(residual)}"
    assert _is_zero(z.subs(theta, 0)), f"{regime}: z(0) != 0"
    assert _is_zero(sp.diff(z, theta).subs(theta, 0)), f"{regime}: z'(0) != 0"
    # The other outputs are the successive derivatives in theta, and x = z + y.
    zs = [f[name] for name in BUMP_OUTPUTS[:4]]
    xs = [f[name] for name in BUMP_OUTPUTS[4:]]
    for k in range(1, 4):
        assert _is_zero(zs[k] - sp.diff(zs[k - 1], theta)), (regime, BUMP_OUTPUTS[k])
    for k in range(4):
        assert _is_zero(xs[k] - zs[k] - sp.diff(y, theta, k)), (regime, BUMP_OUTPUTS[4 + k])


@pytest.mark.parametrize("regime", FREE_REGIMES)
def test_free_response_solves_the_equation(sdof, regime):
    theta, z0, v0 = sdof.theta, sdof.z0, sdof.v0
    _, zeta = _regime_values(sdof, regime)
    out = sdof.free_response(regime)
    assert sorted(out) == sorted(FREE_OUTPUTS)
    allowed = {theta, z0, v0} | ({sdof.zeta} if zeta == sdof.zeta else set())
    for name, expr in out.items():
        assert expr.free_symbols <= allowed, (name, expr.free_symbols)
    q = out["q"]
    residual = sp.diff(q, theta, 2) + 2 * zeta * sp.diff(q, theta) + q
    assert _is_zero(residual), f"{regime}: q'' + 2 zeta q' + q = {sp.simplify(residual)}"
    assert _is_zero(q.subs(theta, 0) - z0), f"{regime}: q(0) != z0"
    assert _is_zero(sp.diff(q, theta).subs(theta, 0) - v0), f"{regime}: q'(0) != v0"
    qs = [out[name] for name in FREE_OUTPUTS]
    for k in range(1, 4):
        assert _is_zero(qs[k] - sp.diff(qs[k - 1], theta)), (regime, FREE_OUTPUTS[k])


# --------------------------------------------------------------------------------------
# 3. The emitted kernels against an independent 30-digit reference.
#
# Tolerance: the error of each output is divided by the largest magnitude the reference
# takes for that output over the sampled instants of the motion (a lower bound of its
# maximum over the whole bump, so this is at least as strict as scaling by the true
# maximum), and must be below REL_TOL.

REL_TOL = 1e-9

#: Instants of the bump sampled, as tau = t / tp.
TAUS = (0.0, 0.07, 0.19, 0.31, 0.5, 0.63, 0.77, 0.9, 1.0)

REGULAR_POINTS = [
    (r, zeta)
    for r in (0.05, 0.3, 0.8, 1.0, 1.7, 10.0, 200.0)
    for zeta in (0.0, 0.01, 0.3, 1.0, 1.5, 3.0)
]
#: Next to the degenerate points; measured: 3.3e-13 or better.
NEAR_DEGENERATE_POINTS = [
    (0.3, 1 - 1e-6),
    (0.3, 1 + 1e-6),
    (1.0, 1 - 1e-6),
    (1.0, 1 + 1e-6),
    (5.0, 1 - 1e-6),
    (5.0, 1 + 1e-6),
    (1 - 1e-4, 0.01),
    (1 + 1e-4, 0.01),
]
#: Next to the undamped resonance (zeta = 0, r -> 1) the kernels divide by
#: D = (1 - r**2)**2 + 4 r**2 zeta**2, emitted unexpanded (expanded, it cancels and lost
#: up to 2.5e-5 at r = 1 +- 1e-6); the cancellation left is that of cos(r theta) - cos(theta)
#: itself, about eps / |1 - r|. With light damping the forced and free parts of the
#: closed form (frequencies r and sqrt(1 - zeta**2)) cancel like eps / D: the package
#: evaluates such points from the matrix exponential, checked below on its evaluator.
NEAR_RESONANCE_DAMPED = [(1 - 1e-6, 1e-6), (1 + 1e-6, 1e-6), (1.0, 1e-9), (1 + 1e-3, 1e-4)]
NEAR_RESONANCE_POINTS = [
    (1 - 1e-4, 0.0), (1 + 1e-4, 0.0),
    (1 - 1e-6, 0.0), (1 + 1e-6, 0.0),
]
NEAR_RESONANCE_TOL = 1e-9


def impulse_response(t, zeta):
    """h(t) and h'(t) of q'' + 2 zeta q' + q = delta, for every zeta >= 0 in one formula.

    h = exp(-zeta t) sin(wd t) / wd = t exp(-zeta t) sinc(wd t) with wd = sqrt(1 - zeta**2),
    imaginary for zeta > 1 (sin becomes sinh) and 0 at zeta = 1 (h = t exp(-t)).
    """
    wd = mpmath.sqrt(mpmath.mpc(1) - zeta**2)
    decay = mpmath.exp(-zeta * t)
    sinc = mpmath.sinc(wd * t)
    h = decay * t * sinc
    h_d = decay * (mpmath.cos(wd * t) - zeta * t * sinc)
    return mpmath.re(h), mpmath.re(h_d)


def reference_bump(tau, r, zeta):
    """The 8 bump outputs at tau by the Duhamel integral, at the current mpmath precision.

    z(theta) = -int_0^theta h(theta - s) y''(s) ds and z'(theta) = -int h'(theta - s) y''(s) ds
    (h(0) = 0); then z'' and z''' from the equation, y and its derivatives analytically.
    """
    r, zeta = mpmath.mpf(r), mpmath.mpf(zeta)
    theta = 2 * mpmath.pi * mpmath.mpf(tau) / r

    def y_dd(s):
        return r**2 / 2 * mpmath.cos(r * s)

    def integrand(s):  # z in the real part, z' in the imaginary part
        h, h_d = impulse_response(theta - s, zeta)
        return -mpmath.mpc(h, h_d) * y_dd(s)

    if theta == 0:
        z = z_d = mpmath.mpf(0)
    else:
        pieces = mpmath.linspace(0, theta, int(mpmath.ceil(theta / 8)) + 1)
        value, error = mpmath.quad(integrand, pieces, method="gauss-legendre", error=True)
        assert error < mpmath.mpf(10) ** (8 - DPS) * max(r**2, 1), (
            "reference quadrature did not converge"
        )
        z, z_d = mpmath.re(value), mpmath.im(value)
    y = (1 - mpmath.cos(r * theta)) / 2
    y_d = r / 2 * mpmath.sin(r * theta)
    y_ddd = -(r**3) / 2 * mpmath.sin(r * theta)
    z_dd = -y_dd(theta) - 2 * zeta * z_d - z
    z_ddd = -y_ddd - 2 * zeta * z_dd - z_d
    return (z, z_d, z_dd, z_ddd, z + y, z_d + y_d, z_dd + y_dd(theta), z_ddd + y_ddd)


def reference_free(theta, z0, v0, zeta):
    """The 4 free outputs by the matrix exponential of the state equation."""
    zeta = mpmath.mpf(zeta)
    a = mpmath.matrix([[0, 1], [-1, -2 * zeta]])
    q, q_d = mpmath.expm(a * mpmath.mpf(theta)) * mpmath.matrix([z0, v0])
    q_dd = -2 * zeta * q_d - q
    q_ddd = -2 * zeta * q_dd - q_d
    return (q, q_d, q_dd, q_ddd)


def _worst_errors(got, ref, names):
    """{output: (scaled error, index)}: the worst error of each output over the samples."""
    worst = {}
    for k, name in enumerate(names):
        scale = max(abs(row[k]) for row in ref)
        values = np.broadcast_to(got[k], (len(ref),))
        errors = [
            abs(mpmath.mpf(float(v)) - row[k]) / scale for v, row in zip(values, ref, strict=True)
        ]
        i = max(range(len(ref)), key=errors.__getitem__)
        worst[name] = (float(errors[i]), i)
    return worst


def _check_bump(r, zeta, tol, kernel=None):
    regime = bump_regime(r, zeta)
    if kernel is None:
        kernel = getattr(sdof_kernels, f"bump_{regime}")
    else:
        regime = "evaluated"
    with mpmath.workdps(DPS):
        ref = [reference_bump(tau, r, zeta) for tau in TAUS]
        got = kernel(np.array(TAUS), r, zeta)
        worst = _worst_errors(got, ref, BUMP_OUTPUTS)
    bad = {k: (f"{e:.1e}", f"tau={TAUS[i]}") for k, (e, i) in worst.items() if not e <= tol}
    assert not bad, f"bump_{regime}(r={r!r}, zeta={zeta!r}): scaled errors above {tol}: {bad}"


def _ids(points):
    return [f"r={r!r}-zeta={zeta!r}" for r, zeta in points]


@pytest.mark.parametrize(
    ("r", "zeta"),
    REGULAR_POINTS + NEAR_DEGENERATE_POINTS,
    ids=_ids(REGULAR_POINTS + NEAR_DEGENERATE_POINTS),
)
def test_bump_kernel_matches_duhamel_reference(r, zeta):
    _check_bump(r, zeta, REL_TOL)


@pytest.mark.parametrize(("r", "zeta"), NEAR_RESONANCE_POINTS, ids=_ids(NEAR_RESONANCE_POINTS))
def test_bump_kernel_near_undamped_resonance(r, zeta):
    _check_bump(r, zeta, NEAR_RESONANCE_TOL)


@pytest.mark.parametrize(("r", "zeta"), NEAR_RESONANCE_DAMPED, ids=_ids(NEAR_RESONANCE_DAMPED))
def test_evaluator_near_damped_resonance(r, zeta):
    from suspension_ctrl.engine import closed_form

    def evaluate(tau, r, zeta):
        return closed_form._bump_eval(np.asarray(tau, float), r, zeta)

    _check_bump(r, zeta, NEAR_RESONANCE_TOL, kernel=evaluate)


FREE_THETAS = (0.0, 0.4, 1.3, 3.0, 7.7, 15.0, 30.0)
FREE_ZETAS = (0.0, 0.01, 0.3, 1 - 1e-6, 1.0, 1 + 1e-6, 1.5, 3.0)


@pytest.mark.parametrize("zeta", FREE_ZETAS, ids=[f"zeta={z!r}" for z in FREE_ZETAS])
@pytest.mark.parametrize(
    ("z0", "v0"), [(1.0, 0.0), (0.0, 1.0), (0.7, -1.3)], ids=["z0=1", "v0=1", "z0=0.7,v0=-1.3"]
)
def test_free_kernel_matches_expm_reference(zeta, z0, v0):
    regime = free_regime(zeta)
    kernel = getattr(sdof_kernels, f"free_{regime}")
    with mpmath.workdps(DPS):
        ref = [reference_free(t, z0, v0, zeta) for t in FREE_THETAS]
        got = kernel(np.array(FREE_THETAS), z0, v0, zeta)
        worst = _worst_errors(got, ref, FREE_OUTPUTS)
    bad = {
        k: (f"{e:.1e}", f"theta={FREE_THETAS[i]}")
        for k, (e, i) in worst.items()
        if not e <= REL_TOL
    }
    assert not bad, f"free_{regime}(z0={z0}, v0={v0}, zeta={zeta!r}): errors above {REL_TOL}: {bad}"


def test_references_agree_with_textbook_cases():
    # Guards the references themselves: undamped resonance z = -(theta/4) sin(theta),
    # critical free motion from (0, 1): theta exp(-theta).
    with mpmath.workdps(DPS):
        tau = 0.4
        theta = 2 * mpmath.pi * tau
        z = reference_bump(tau, 1.0, 0.0)[0]
        assert abs(z + theta / 4 * mpmath.sin(theta)) < mpmath.mpf(10) ** (5 - DPS)
        q = reference_free(theta, 0, 1, 1)[0]
        assert abs(q - theta * mpmath.exp(-theta)) < mpmath.mpf(10) ** (5 - DPS)


# --------------------------------------------------------------------------------------
# 4. The partial fractions.


def test_partial_fractions_recombine_to_the_transfer(sdof):
    s, r, zeta = sdof.s, sdof.r, sdof.zeta
    # Z(s) = -L[y''] / (s**2 + 2 zeta s + 1), L[(r**2/2) cos(r theta)] = (r**2/2) s/(s**2 + r**2).
    expected = -(r**2 / 2) * s / ((s**2 + r**2) * (s**2 + 2 * zeta * s + 1))
    assert sp.cancel(sdof.bump_transfer() - expected) == 0
    a, b, c, d = sdof.partial_fractions()
    for coefficient in (a, b, c, d):
        assert s not in coefficient.free_symbols
    recombined = (a * s + b) / (s**2 + r**2) + (c * s + d) / (s**2 + 2 * zeta * s + 1)
    assert sp.cancel(recombined - expected) == 0
    assert sp.cancel(recombined - sdof.bump_transfer()) == 0


def test_partial_fraction_denominator_vanishes_only_at_undamped_resonance(sdof):
    r, zeta = sdof.r, sdof.zeta
    denominators = [sp.fraction(sp.cancel(k))[1] for k in sdof.partial_fractions()]
    common = sp.lcm_list(denominators)
    # A sum of two squares: zero only where both squares are.
    bases = (1 - r**2, 2 * zeta * r)
    ratio = sp.cancel(common / (bases[0] ** 2 + bases[1] ** 2))
    assert ratio.is_number and ratio != 0, f"common denominator {sp.factor(common)}"
    zeros = sp.solve(bases, [r, zeta], dict=True)  # with r > 0, zeta >= 0
    assert zeros == [{r: 1, zeta: 0}]
    assert common.subs({r: 1, zeta: 0}) == 0


# --------------------------------------------------------------------------------------
# 5. The committed srepr strings.


@pytest.mark.parametrize("regime", BUMP_REGIMES)
def test_bump_expression_strings(sdof, regime):
    strings = sdof_expressions.BUMP[regime]
    assert tuple(strings) == BUMP_OUTPUTS
    derived = sdof.bump_response(regime)
    for name, text in strings.items():
        assert sp.sympify(text) == derived[name], f"BUMP[{regime!r}][{name!r}] is stale"


@pytest.mark.parametrize("regime", FREE_REGIMES)
def test_free_expression_strings(sdof, regime):
    strings = sdof_expressions.FREE[regime]
    assert tuple(strings) == FREE_OUTPUTS
    derived = sdof.free_response(regime)
    for name, text in strings.items():
        assert sp.sympify(text) == derived[name], f"FREE[{regime!r}][{name!r}] is stale"


def test_expression_strings_cover_all_regimes():
    assert tuple(sdof_expressions.BUMP) == BUMP_REGIMES
    assert tuple(sdof_expressions.FREE) == FREE_REGIMES
