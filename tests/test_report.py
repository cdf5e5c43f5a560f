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
