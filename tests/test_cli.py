"""The command line: its JSON contract, list syntax and one-line errors."""

import csv
import io
import json
import subprocess
import sys

import numpy as np
import pytest

from tests import reference
from tests.cli_helpers import run

CONTRACT_KEYS = {
    "model", "damper", "ratio", "zeta", "alpha",
    "peak_acceleration", "peak_displacement", "peak_relative_displacement",
}


def test_spectrum_json_contract_and_values(capsys):
    code, out, err = run(capsys, "spectrum", "--model", "sdof", "--ratio", "0.5,10",
                         "--zeta", "0,0.3", "--format", "json")
    assert code == 0 and err == ""
    rows = json.loads(out)
    assert len(rows) == 4
    for row in rows:
        assert CONTRACT_KEYS <= set(row)
        assert row["model"] == "sdof" and row["damper"] == "linear" and row["alpha"] is None
        for q in ("acceleration", "displacement", "relative_displacement"):
            expected = reference.peak(q, row["ratio"], row["zeta"])
            assert row[f"peak_{q}"] == pytest.approx(expected, rel=1e-8)
            assert row[f"peak_{q}"] == pytest.approx(
                max(row[f"primary_{q}"], row[f"residual_{q}"]), rel=1e-15)
            assert 0 <= row[f"primary_time_{q}"] <= 1
            if row["zeta"] == 0:
                # undamped: the residual oscillation never decays, its extremes have no time
                assert row[f"residual_time_{q}"] is None
            else:
                assert row[f"residual_time_{q}"] >= 1
    assert [(r["ratio"], r["zeta"]) for r in rows] == [(0.5, 0), (0.5, 0.3), (10, 0), (10, 0.3)]


def test_log_spaced_list(capsys):
    code, out, _ = run(capsys, "spectrum", "--ratio", "0.1:100:7", "--zeta", "0.3",
                       "--format", "json")
    assert code == 0
    ratios = [row["ratio"] for row in json.loads(out)]
    expected = [0.1 * 10 ** (3 * k / 6) for k in range(7)]
    np.testing.assert_allclose(ratios, expected, rtol=1e-14)


def test_csv_and_table_carry_the_same_rows(capsys):
    args = ["spectrum", "--ratio", "1,3", "--zeta", "0.2"]
    _, js, _ = run(capsys, *args, "--format", "json")
    _, cs, _ = run(capsys, *args, "--format", "csv")
    _, tb, _ = run(capsys, *args, "--format", "table")
    rows = json.loads(js)
    parsed = list(csv.DictReader(io.StringIO(cs)))
    assert len(parsed) == len(rows)
    for a, b in zip(rows, parsed, strict=True):
        assert float(b["peak_acceleration"]) == pytest.approx(a["peak_acceleration"], rel=1e-12)
        assert b["alpha"] == ""
    lines = tb.splitlines()
    assert len(lines) == 1 + len(rows)
    assert "peak_acceleration" in lines[0].split()
    col = lines[0].split().index("peak_acceleration")
    for line, row in zip(lines[1:], rows, strict=True):
        assert float(line.split()[col]) == pytest.approx(row["peak_acceleration"], rel=1e-5)


def test_rk4_thesis_method_reads_peaks_off_samples(capsys):
    code, out, _ = run(capsys, "spectrum", "--ratio", "10", "--zeta", "0.3",
                       "--method", "rk4-thesis", "--format", "json")
    assert code == 0
    row = json.loads(out)[0]
    exact = reference.peak("acceleration", 10.0, 0.3)
    # ten samples across the bump miss the peak: low, but within a few per cent
    assert 0.9 * exact < row["peak_acceleration"] < exact


def test_peaks_command_physical_units(capsys):
    m, k, c, h, length, v = 300.0, 17000.0, 1400.0, 0.05, 0.5, 4.0
    code, out, _ = run(capsys, "peaks", "--mass", str(m), "--stiffness", str(k),
                       "--damping", str(c), "--height", str(h), "--length", str(length),
                       "--speed", str(v), "--format", "json")
    assert code == 0
    row = json.loads(out)[0]
    wn = np.sqrt(k / m)
    zeta = c / (2 * np.sqrt(k * m))
    r = 2 * np.pi * v / length / wn
    assert row["ratio"] == pytest.approx(r, rel=1e-14)
    expected = reference.peak("acceleration", r, zeta) * wn**2 * h
    assert row["peak_acceleration"] == pytest.approx(expected, rel=1e-8)


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["spectrum", "--ratio", "10", "--zeta", "-0.2"], "`--zeta`: must be >= 0, got -0.2"),
        (["spectrum", "--ratio", "0,1", "--zeta", "0.3"], "`--ratio`: must be > 0, got 0"),
        (["spectrum", "--ratio", "nan", "--zeta", "0.3"], "`--ratio`"),
        (["spectrum", "--ratio", "1:x:3", "--zeta", "0.3"], "'1:x:3'"),
        (["spectrum", "--ratio", "1:10:2.5", "--zeta", "0.3"], "'2.5'"),
        (["spectrum", "--ratio", "0:10:3", "--zeta", "0.3"], "log-spaced"),
        (["spectrum", "--ratio", "1", "--zeta", "0.3", "--model", "bus"], "--model"),
        (["spectrum", "--ratio", "1", "--zeta", "0.3", "--alpha", "0.5"], "--alpha"),
        (["spectrum", "--zeta", "0.3"], "--ratio"),
        (["peaks", "--mass", "-1", "--stiffness", "1", "--damping", "1", "--height", "1",
          "--length", "1", "--speed", "1"], "`--mass`: must be > 0, got -1"),
        (["peaks", "--mass", "1", "--stiffness", "1", "--damping", "1", "--height", "1",
          "--length", "1", "--speed", "0"], "`--speed`"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(capsys, args, needle):
    code, out, err = run(capsys, *args)
    assert code == 2
    assert out == ""
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("suspension-ctrl: error: ")
    assert needle in lines[0]


def test_module_entry_point_exit_status():
    proc = subprocess.run(
        [sys.executable, "-m", "suspension_ctrl", "spectrum", "--ratio", "1", "--zeta", "x"],
        capture_output=True, text=True,
    )
    assert proc.returncode == 2
    assert proc.stderr.startswith("suspension-ctrl: error:")
    assert "Traceback" not in proc.stderr
