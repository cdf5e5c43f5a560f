"""Rows written column by column equal what the standard library writes row by row."""

import csv
import io
import json

import numpy as np
import pytest

from suspension_ctrl.rows import Rows


def _rows():
    rng = np.random.default_rng(7)
    n = 9
    x = rng.standard_normal(n) * 10.0 ** rng.integers(-300, 300, n)
    x[2], x[5] = np.nan, np.inf
    status = np.array(["ok"] * n, dtype=object)
    status[[1, 4]] = "failed"
    message = np.array([None] * n, dtype=object)
    message[[1, 4]] = ['ratio 0.1: "unstable", step > 1', "a\nb"]
    return Rows({"model": "sdof", "alpha": None, "x": x, "k": np.arange(n),
                 "flag": np.arange(n) % 2 == 0, "mixed": np.array([1, True, "t", None, 2.5,
                                                                    False, 0, 1, "1"],
                                                                   dtype=object),
                 "status": status, "message": message}, n, optional=("message",))


def test_json_is_the_standard_librarys_with_null_for_non_finite():
    rows = _rows()
    records = rows.records()
    assert rows.to_json() == json.dumps(records, indent=2, allow_nan=False)
    assert records[2]["x"] is None and records[5]["x"] is None
    assert "message" not in records[0] and records[1]["message"].startswith("ratio 0.1")
    assert records[1]["mixed"] is True and records[0]["mixed"] == 1
    assert json.loads(rows.to_json())[3]["x"] == float(rows.columns["x"][3])


def test_csv_is_the_standard_librarys():
    rows = _rows()
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=rows.keys, lineterminator="\n")
    writer.writeheader()
    for r in rows.records():
        writer.writerow({k: "" if r.get(k) is None else r[k] for k in rows.keys})
    assert rows.to_csv() == buf.getvalue().rstrip("\n")
    back = list(csv.DictReader(io.StringIO(rows.to_csv())))
    assert float(back[0]["x"]) == rows.columns["x"][0] and back[2]["x"] == ""


def test_empty_and_bad_shapes():
    assert Rows({"a": np.zeros(0)}, 0).to_json() == "[]"
    with pytest.raises(ValueError, match="column 'a'"):
        Rows({"a": np.zeros(3)}, 2)


def test_table_leaves_out_prefixed_keys():
    text = _rows().to_table(("mes",))
    assert "message" not in text and text.splitlines()[0].split()[:3] == ["model", "alpha", "x"]
