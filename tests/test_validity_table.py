"""The validity table in the approximations docstring is what the validity map measures."""

import re

import pytest

from suspension_ctrl.analysis import approximations as ap


@pytest.fixture(scope="module")
def summary():
    return ap.validity_summary()


def _numbers(text):
    return [float(x) for x in re.findall(r"(?<![\w.])\d+(?:\.\d+)?", text)]


@pytest.mark.parametrize(
    ("law", "row"),
    [
        ("short/linear", "short/linear"),
        ("short/two-term", "short/two-term"),
        ("short/three-term", "short/three-term"),
        ("long/damped", "long/damped "),
    ],
)
def test_docstring_table_matches_measurement(summary, law, row):
    doc = ap.__doc__
    line = next(ln for ln in doc.splitlines() if ln.startswith(row))
    documented = _numbers(line.split(None, 1)[1])
    measured = _numbers(summary[law][0.05].split("%", 1)[1])
    # the first number of each row is the 5 % threshold
    assert documented[0] == pytest.approx(measured[0], rel=0.01), (line, summary[law][0.05])
