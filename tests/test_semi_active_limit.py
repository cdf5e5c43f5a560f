"""Semi-active limit of the SDOF (spring kept, damping ratio zeta(t) in a range).

References are independent of the module under test: the closed-form peaks of the linear
SDOF (the only history when zeta_min = zeta_max; the best linear damper otherwise), the
hybrid layer's exact switched damper (SwitchedAtBump) and the active limit's LP lower
bound (any force, which includes every semi-active one).
"""

import json

import numpy as np
import pytest

from suspension_ctrl import hybrid
from suspension_ctrl.analysis.limit import normalised_limit
from suspension_ctrl.analysis.semi_active import (
    SemiActiveLimit,
    semi_active_limit,
    simulate_history,
)
from suspension_ctrl.engine.closed_form import normalised_peaks
from suspension_ctrl.errors import ParameterError
from tests.cli_helpers import run

#: (ratio, rattle, zeta_min, zeta_max) solved once, on grids up to 32 intervals per phase.
CASES = [(1.0, 0.5, 0.1, 1.0), (3.0, 0.8, 0.1, 1.0)]


@pytest.fixture(scope="module")
def solved():
    return {c: semi_active_limit(*c, max_intervals=32) for c in CASES}


def linear_peaks(ratio, zeta):
    p = normalised_peaks(ratio, zeta, ["acceleration", "relative_displacement"])
    return p["acceleration"].peak, p["relative_displacement"].peak


# ----------------------------------------------------------------------- linear damper
@pytest.mark.parametrize("ratio, zeta", [(1.0, 0.3), (3.0, 0.5)])
def test_one_damping_ratio_is_the_linear_damper(ratio, zeta):
    acc, rattle = linear_peaks(ratio, zeta)
    # the lower bound is the MILP's minus its last change (<= tol): within ~2 tol
    res = semi_active_limit(ratio, 1.05 * rattle, zeta, zeta, tol=5e-4)
    assert res.lower_bound <= acc * (1 + 1e-9) <= res.upper_bound * (1 + 2e-9)
    assert res.upper_bound == pytest.approx(acc, rel=1e-3)
    assert res.lower_bound == pytest.approx(acc, rel=1e-3)
    assert res.min_peak_acceleration == res.upper_bound
    assert res.peak_rattle <= res.rattle


def test_one_damping_ratio_below_its_rattle_is_infeasible():
    _, rattle = linear_peaks(1.0, 0.3)
    with pytest.raises(ParameterError, match="no damping history"):
        semi_active_limit(1.0, 0.9 * rattle, 0.3, 0.3)


def test_exact_simulation_matches_the_closed_form():
    # a "history" of one damping ratio cut into pieces is the linear damper
    for ratio, zeta in [(1.0, 0.3), (0.4, 0.05), (5.0, 1.5)]:
        acc, rattle = linear_peaks(ratio, zeta)
        t = np.array([0.0, 0.7, 2.0, 9.0])
        peaks = simulate_history(ratio, t, np.full(3, zeta), zeta)
        assert peaks.peak_acceleration == pytest.approx(acc, rel=1e-9)
        assert peaks.peak_rattle == pytest.approx(rattle, rel=1e-9)


def test_exact_simulation_matches_the_switched_damper():
    ratio, during, after = 1.0, 0.1, 0.8
    ref = hybrid.simulate(hybrid.sdof_plant(), hybrid.SwitchedAtBump(after, during / after),
                          ratio).peaks
    peaks = simulate_history(ratio, np.array([0.0, 2 * np.pi / ratio]), np.array([during]),
                             after)
    assert peaks.peak_acceleration == pytest.approx(ref["acceleration"], rel=1e-8)
    assert peaks.peak_rattle == pytest.approx(ref["relative_displacement"], rel=1e-8)


# ----------------------------------------------------------------------- the bracket
@pytest.mark.parametrize("case", CASES)
def test_above_the_active_limit(solved, case):
    ratio, rattle = case[:2]
    active = normalised_limit(ratio, rattle, tol=1e-3, full=True)
    res = solved[case]
    assert res.lower_bound >= active.lower_bound
    assert res.lower_bound <= res.upper_bound


@pytest.mark.parametrize("case", CASES)
def test_no_worse_than_the_best_linear_damper(solved, case):
    ratio, rattle, zmin, zmax = case
    zetas = np.linspace(zmin, zmax, 301)
    acc, rat = linear_peaks(np.full(zetas.shape, ratio), zetas)
    feasible = rat <= rattle
    assert feasible.any()
    res = solved[case]
    assert res.upper_bound <= np.min(acc[feasible]) * (1 + 1e-9)
    # and strictly better: switching pays
    assert res.upper_bound < 0.98 * np.min(acc[feasible])


@pytest.mark.parametrize("case", CASES)
def test_no_worse_than_the_switched_damper(solved, case):
    ratio, rattle, zmin, zmax = case
    ref = hybrid.simulate(hybrid.sdof_plant(), hybrid.SwitchedAtBump(zmax, zmin / zmax),
                          ratio).peaks
    res = solved[case]
    if ref["relative_displacement"] <= rattle:
        assert res.upper_bound <= ref["acceleration"] * (1 + 1e-9)


@pytest.mark.parametrize("case", CASES)
def test_best_history_is_feasible_and_achieves_the_upper_bound(solved, case):
    ratio, rattle, zmin, zmax = case
    res = solved[case]
    assert np.all((res.zeta >= zmin) & (res.zeta <= zmax))
    peaks = simulate_history(ratio, res.time, res.zeta, zmax)
    assert peaks.peak_rattle <= rattle * (1 + 1e-9)
    assert peaks.peak_acceleration == pytest.approx(res.upper_bound, rel=1e-12)


def test_gap_is_small(solved):
    res = solved[(3.0, 0.8, 0.1, 1.0)]
    assert res.gap <= 0.05
    assert res.gap == pytest.approx((res.upper_bound - res.lower_bound) / res.upper_bound)


def test_to_dict_keys(solved):
    res = solved[CASES[0]]
    assert isinstance(res, SemiActiveLimit)
    assert list(res.to_dict()) == ["ratio", "rattle", "zeta_min", "zeta_max",
                                   "min_peak_acceleration", "upper_bound", "lower_bound"]


@pytest.mark.parametrize("kwargs, name", [
    ({"ratio": 0.0}, "ratio"), ({"ratio": np.nan}, "ratio"), ({"rattle": -1.0}, "rattle"),
    ({"zeta_min": -0.1}, "zeta_min"), ({"zeta_max": 0.05}, "zeta_max"),
    ({"zeta_max": np.inf}, "zeta_max"),
])
def test_bad_input(kwargs, name):
    args = {"ratio": 1.0, "rattle": 0.5, "zeta_min": 0.1, "zeta_max": 1.0, **kwargs}
    with pytest.raises(ParameterError, match=name):
        semi_active_limit(**args)


# ----------------------------------------------------------------------- command line
def test_cli_semi_active_row(capsys):
    ratio, zeta = 1.0, 0.3
    acc, rattle = linear_peaks(ratio, zeta)
    d = round(1.05 * rattle, 3)
    code, out, err = run(capsys, "limit", "--semi-active", "--ratio", ratio, "--rattle", d,
                         "--zeta-min", zeta, "--zeta-max", zeta, "--format", "json")
    assert code == 0, err
    row = json.loads(out)
    assert list(row) == ["ratio", "rattle", "zeta_min", "zeta_max", "min_peak_acceleration",
                         "upper_bound", "lower_bound"]
    assert (row["ratio"], row["rattle"], row["zeta_min"], row["zeta_max"]) == (
        ratio, d, zeta, zeta)
    assert row["min_peak_acceleration"] == row["upper_bound"]
    assert row["lower_bound"] <= acc * (1 + 1e-9) <= row["upper_bound"] * (1 + 2e-9)
    assert row["upper_bound"] == pytest.approx(acc, rel=1e-3)


def test_cli_without_semi_active_is_unchanged(capsys):
    code, out, _ = run(capsys, "limit", "--ratio", 10, "--rattle", 0.5, "--format", "json")
    assert code == 0
    assert list(json.loads(out)) == ["ratio", "rattle", "min_peak_acceleration"]


@pytest.mark.parametrize("extra, needle", [
    (["--zeta-min", "0.1"], "--zeta-min"),
    (["--zeta-max", "0.5"], "--zeta-max"),
    (["--semi-active", "--zeta-min", "0.5", "--zeta-max", "0.2"], "--zeta-min"),
    (["--semi-active", "--zeta-min", "-0.1", "--zeta-max", "0.2"], "--zeta-min"),
    (["--semi-active", "--zeta-min", "0.1", "--zeta-max", "-0.2"], "--zeta-max"),
    (["--semi-active", "--zeta-min", "0.1"], "--zeta-max"),
    (["--semi-active", "--zeta-min", "0.3", "--zeta-max", "0.3", "--rattle", "0.5"],
     "no damping history"),
])
def test_cli_errors(capsys, extra, needle):
    code, out, err = run(capsys, "limit", "--ratio", "1", "--rattle", "0.7", *extra)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("suspension-ctrl: error: ")
    assert needle in lines[0]
