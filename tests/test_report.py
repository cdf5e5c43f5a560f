"""`make report`: the study writes a complete report with every figure it references."""

import json
import re

import pytest

from suspension_ctrl import report


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("report")
    path = report.build(out)
    return out, path.read_text()


def test_every_referenced_figure_exists(built):
    out, text = built
    figures = re.findall(r"\]\((figures/[^)]+\.png)\)", text)
    assert len(figures) >= 6
    for fig in figures:
        png = (out / fig).read_bytes()
        assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000


def test_claims_table_reports_the_optimum_damping(built):
    out, text = built
    claims = json.loads((out / "claims.json").read_text())
    opt = [c for c in claims if "optimal damping ratio" in c["claim"]]
    assert len(opt) == 1
    z = opt[0]["values"]["zeta_opt"]
    # independent check: the exact peak displacement at w/wn = 10 is larger on both sides
    from tests import reference

    p = reference.peak("displacement", 10.0, z)
    assert p <= reference.peak("displacement", 10.0, z - 0.01)
    assert p <= reference.peak("displacement", 10.0, z + 0.01)
    assert "| section | claim |" in text


def test_chapter_5_claims_beside_the_reference_numbers(built):
    out, text = built
    claims = {c["section"] + ":" + c["reference"]: c
              for c in json.loads((out / "claims.json").read_text())}
    ratio = next(c for k, c in claims.items() if k.startswith("5.3:"))["values"]
    # the reference quotes "about 2.5 times" (its RK4 at tp/10, peaks off the samples)
    assert 2.3 < ratio["ratio"] < 2.8 and 2.3 < ratio["ratio_rk4"] < 2.8
    cut = next(c for k, c in claims.items() if "80 %" in k)["values"]
    assert abs(cut["reduction"] - 0.80) < 0.05
    assert "## 8. Bi-state dampers" in text and "## 9. The limit" in text
    assert "figures/limit_performance.png" in text


def test_chapter_4_section_fits_the_example_damper(built):
    out, text = built
    assert "## 7. Damper characterisation on a rig" in text
    for fig in ("fig4_6_4_7_rig_loops", "fig4_8_fitted_damper", "fitted_damper_over_the_bump"):
        assert f"figures/{fig}.png" in text
    # the fitted table lists the generating damper's values beside the fit (eq. 4.4)
    assert "| slope 3 [N s/mm] |" in text and "| 5.1 |" in text


def test_section_3_5_fits_the_example_ride(built):
    out, text = built
    assert "## 10. A car over a speed bump" in text
    for fig in ("fig3_19_ride_histories_front", "fig3_19_ride_histories_rear",
                "fig3_20_ride_peaks"):
        assert f"figures/{fig}.png" in text
    claims = [c for c in json.loads((out / "claims.json").read_text())
              if c["section"] == "3.5"]
    assert len(claims) == 3
    assert "| damping ratio zeta [-] | 0.33 |" in text


def test_rk4_at_a_tenth_of_the_passage_is_unstable_exactly_where_its_region_ends():
    """The reference's RK4 (step tp/10): bounded where |R(lambda h)| <= 1 for every mode."""
    import numpy as np

    from suspension_ctrl.engine.response import road_response
    from suspension_ctrl.models.quarter_car import QuarterCar
    from suspension_ctrl.report.ride import rk4_peaks
    from suspension_ctrl.roads.profiles import TrapezoidBump

    car = QuarterCar.from_frequencies(body_frequency=1.4, wheel_hop_frequency=11.0,
                                      zeta=0.33, mass_ratio=0.114)
    bump = TrapezoidBump(0.45, 0.06)
    lam = np.linalg.eigvals(car.matrices()[0])
    for kmh in (4.0, 8.0, 18.0):
        v = kmh / 3.6
        z = lam * bump.duration(v) / 10
        growth = np.abs(1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24).max()
        body, _ = rk4_peaks(car, bump, v)
        exact = road_response(car, bump, v).peak("body_acceleration")
        if growth > 1:
            assert body > 100 * exact
        else:
            assert abs(body / exact - 1) < 0.05


def test_section_11_half_car_over_the_hump(built):
    out, text = built
    assert "## 11. The half car over the hump" in text
    for fig in ("half_car_peaks", "half_car_wheelbase_filter"):
        assert f"figures/{fig}.png" in text
    claim = next(c for c in json.loads((out / "claims.json").read_text())
                 if c["section"] == "3.5 (half car)")["values"]
    # independent: the filter speeds from the eigenvalues of the model's A, the
    # pitch mode's damped frequency being the body-mode pole nearest to it
    import numpy as np

    from suspension_ctrl.report.half_car import half_car

    car = half_car()
    lam = np.linalg.eigvals(car.model().road_matrices()[0])
    fd = np.sort(lam.imag[lam.imag > 0]) / (2 * np.pi)
    body = fd[:2]  # the two body modes lie far below the wheel hops
    assert body[1] < 3 < fd[2]
    assert abs(claim["pitch_fd_hz"] / body[1] - 1) < 1e-12
    assert abs(claim["bounce_fd_hz"] / body[0] - 1) < 1e-12
    expect = [3.6 * car.wheelbase * body[1] / n for n in range(1, 50)]
    expect = sorted(s for s in expect if 4 <= s <= 30)
    assert np.allclose(claim["pitch_cancelled_kmh"], expect, rtol=1e-12)
    assert claim["front_difference"][1] > 0.01 and claim["agreement_at_index_1"] < 1e-9


def test_half_car_at_dynamic_index_1_is_the_two_quarter_cars():
    """Independent of the section's sweep: one road_response per car and speed."""
    import numpy as np

    from suspension_ctrl.engine.response import peaks_over_speed, road_response
    from suspension_ctrl.report.half_car import TRAPEZOID, half_car, quarter_cars

    front, rear = quarter_cars()
    speeds = np.array([4.0, 11.0, 24.0]) / 3.6
    hc = peaks_over_speed(half_car(1.0), TRAPEZOID, speeds,
                          ["front_body_acceleration", "rear_body_acceleration"])
    for i, v in enumerate(speeds):
        qf = road_response(front, TRAPEZOID, v).peak("body_acceleration")
        qr = road_response(rear, TRAPEZOID, v).peak("body_acceleration")
        assert abs(hc["front_body_acceleration"].peak[i] / qf - 1) < 1e-9
        assert abs(hc["rear_body_acceleration"].peak[i] / qr - 1) < 1e-9
