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
