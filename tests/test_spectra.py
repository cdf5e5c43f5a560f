"""Spectra as labelled results: values, force split, physical scaling, plots."""

import math

import matplotlib
import numpy as np
import pytest

from suspension_ctrl import SDOF, ParameterError, VersedSineBump, peaks_vs_speed, shock_spectrum
from tests import reference

matplotlib.use("Agg")


@pytest.fixture(scope="module")
def spec():
    return shock_spectrum([0.3, 2.0, 10.0], [0.0, 0.25, 1.0, 2.0])


def test_grid_coordinates_and_values(spec):
    ds = spec.dataset
    assert ds["peak_acceleration"].dims == ("ratio", "zeta")
    np.testing.assert_allclose(ds["period_ratio"].values, 1 / ds["ratio"].values)
    for r in (0.3, 10.0):
        for z in (0.0, 1.0, 2.0):
            for q in ("acceleration", "displacement", "relative_displacement"):
                got = float(ds[f"peak_{q}"].sel(ratio=r, zeta=z))
                assert got == pytest.approx(reference.peak(q, r, z), rel=1e-8), (q, r, z)


def test_force_split_against_reference(spec):
    ds = spec.dataset
    r, z = 10.0, 0.25
    spring = reference.peak("relative_displacement", r, z)
    damper = 2 * z * reference.peak("relative_velocity", r, z)
    assert float(ds["peak_spring_force"].sel(ratio=r, zeta=z)) == pytest.approx(spring, rel=1e-8)
    assert float(ds["peak_damper_force"].sel(ratio=r, zeta=z)) == pytest.approx(damper, rel=1e-8)
    # the transmitted force is the sum of the two, so its peak cannot exceed their sum
    total = float(ds["peak_transmitted_force"].sel(ratio=r, zeta=z))
    assert total <= spring + damper + 1e-12


def test_to_pandas_and_sel(spec):
    df = spec.to_pandas()
    assert len(df) == 12
    assert {"ratio", "zeta", "peak_acceleration", "primary_time_acceleration"} <= set(df.columns)
    sub = spec.sel(zeta=0.25)
    assert sub["peak_acceleration"].dims == ("ratio",)


def test_plot_is_labelled(spec):
    ax = spec.plot("acceleration", x="period_ratio")
    assert "t_p/t_n" in ax.get_xlabel()
    assert "acceleration" in ax.get_ylabel()
    assert len(ax.get_lines()) == 4
    ax = spec.plot("displacement", x="zeta")
    assert len(ax.get_lines()) == 3
    with pytest.raises(ParameterError, match="`x`"):
        spec.plot("acceleration", x="speed")


def test_bad_grids():
    with pytest.raises(ParameterError, match=r"`ratio`: must be > 0, got -1"):
        shock_spectrum([-1.0, 2.0], [0.3])
    with pytest.raises(ParameterError, match=r"`zeta`: must be >= 0, got -0.1"):
        shock_spectrum([1.0], [-0.1])
    with pytest.raises(ParameterError, match=r"`ratio`: must be a scalar or 1-D"):
        shock_spectrum(np.ones((2, 2)), [0.3])


def test_peaks_vs_speed_physical_units():
    car = SDOF.from_physical(mass=320.0, stiffness=18000.0, damping=1500.0)
    bump = VersedSineBump(height=0.08, length=0.6)
    speeds = np.array([1.5, 6.0])
    ds = peaks_vs_speed(car, bump, speeds)
    wn = math.sqrt(18000.0 / 320.0)
    zeta = 1500.0 / (2 * math.sqrt(18000.0 * 320.0))
    for i, v in enumerate(speeds):
        r = 2 * math.pi * v / 0.6 / wn
        assert ds["ratio"].values[i] == pytest.approx(r, rel=1e-14)
        assert ds["duration"].values[i] == pytest.approx(0.6 / v, rel=1e-14)
        acc = reference.peak("acceleration", r, zeta) * wn**2 * 0.08
        dis = reference.peak("displacement", r, zeta) * 0.08
        assert ds["peak_acceleration"].values[i] == pytest.approx(acc, rel=1e-8)
        assert ds["peak_displacement"].values[i] == pytest.approx(dis, rel=1e-8)
    assert ds["peak_acceleration"].attrs["units"] == "m/s^2"


def test_spectrum_of_4000_points_is_fast():
    """Not a benchmark: a guard that the vectorised path stays vectorised (generous bound)."""
    import time

    r = np.geomspace(0.05, 200, 1000)
    t0 = time.perf_counter()
    shock_spectrum(r, [0.0, 0.3, 0.9, 1.0])
    assert time.perf_counter() - t0 < 10.0


@pytest.mark.parametrize("zeta", [0.0, 0.3, 1.0])
def test_peaks_vs_speed_of_the_contract_equals_the_closed_forms(zeta):
    """The SDOF's contract goes through the modal engine (undamped: its supremum) or,
    at critical damping (a defective A), the segmented engine's matrix exponentials;
    both against the closed forms, an independent derivation."""
    car = SDOF.from_modal(fn=1.3, zeta=zeta, mass=300.0)
    bump = VersedSineBump(height=0.05, length=0.5)
    speeds = np.array([0.8, 3.0, 11.0])
    closed = peaks_vs_speed(car, bump, speeds)
    generic = peaks_vs_speed(car.model(), bump, speeds)
    np.testing.assert_allclose(generic["ratio"].values, closed["ratio"].values, rtol=1e-14)
    for q in ("acceleration", "displacement", "relative_displacement"):
        np.testing.assert_allclose(generic[f"peak_{q}"].values, closed[f"peak_{q}"].values,
                                   rtol=1e-9, err_msg=q)
        assert generic[f"peak_{q}"].attrs["units"] == closed[f"peak_{q}"].attrs["units"]


def test_peaks_vs_speed_of_any_model_and_road():
    from suspension_ctrl.models import QuarterCar
    from suspension_ctrl.roads import TrapezoidBump

    qc = QuarterCar.from_ratios(zeta=0.3, sprung_mass=300.0, bounce_frequency=1.2)
    ds = peaks_vs_speed(qc, TrapezoidBump(0.45, 0.06), [2.0, 8.0])
    assert set(ds.data_vars) == {f"peak{t}_{o}" for o in qc.model().outputs
                                 for t in ("", "_time")}
    w = 2 * math.pi * np.array([2.0, 8.0]) / 0.45
    np.testing.assert_allclose(ds["ratio"].values, w / qc.bounce_wn, rtol=1e-14)
    assert ds["peak_tyre_force"].attrs["units"] == "N"
