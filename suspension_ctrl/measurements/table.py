"""CSV tables of sampled signals: a header row naming the columns, then one row a sample.

Shared by the readers of rig records (:mod:`suspension_ctrl.measurements.rig`) and ride records
(:mod:`suspension_ctrl.measurements.ride`). A header cell is a name with an optional unit,
``force [kN]`` or ``force (kN)``; a UTF-8 byte-order mark is ignored and names match
exactly, else in any letter case. Every problem raises one
:class:`~suspension_ctrl.errors.ParameterError` naming the file and, for a cell, its
line and column. Files are only read.
"""

from __future__ import annotations

import csv
import io
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from suspension_ctrl.errors import ParameterError

_HEADER = re.compile(r"^\s*(?P<name>[^\[\(]+?)\s*(?:[\[\(]\s*(?P<unit>[^\]\)]*?)\s*[\]\)])?\s*$")


@dataclass(frozen=True)
class Table:
    """The text of a CSV file: header cells as ``(name, unit)`` and the data rows.

    Attributes
    ----------
    name : str
        The file's name, which every message starts with.
    columns : tuple of (str, str)
        Name and unit (``""`` when none) of each header cell.
    rows : tuple of list of str
        The data rows as read (trailing blank rows dropped).
    lines : tuple of int
        The file line of each data row.
    """

    name: str
    columns: tuple[tuple[str, str], ...]
    rows: tuple[list[str], ...]
    lines: tuple[int, ...]

    def header_text(self) -> str:
        """The header's names, separated by commas, for messages."""
        return ", ".join(name for name, _ in self.columns)

    def find(self, column: str) -> int | None:
        """Index of ``column`` in the header: exact name, else any letter case.

        Raises ``ParameterError`` when the name is in the header more than once.
        """
        for names, wanted in (([n for n, _ in self.columns], column),
                              ([n.lower() for n, _ in self.columns], column.lower())):
            hits = [i for i, n in enumerate(names) if n == wanted]
            if len(hits) > 1:
                raise ParameterError(f"{self.name}: column {column!r} is in the header "
                                     f"{len(hits)} times ({self.header_text()})")
            if hits:
                return hits[0]
        return None

    def missing(self, column: str, key: str) -> ParameterError:
        """The error for a column that is not in the header."""
        return ParameterError(f"{self.name}: missing column {column!r} ({key}); the header "
                              f"has {self.header_text()} (columns separated by commas)")

    def unit(self, index: int) -> str:
        """The unit of header cell ``index`` (``""`` when none)."""
        return self.columns[index][1]

    def numbers(self, columns: Mapping[str, tuple[int, str]]) -> dict[str, np.ndarray]:
        """The values of ``{key: (index, column name)}`` as float arrays.

        Raises ``ParameterError`` at the first cell (line by line) that is empty, not a
        number, NaN or infinite, naming its line and column.
        """
        data = {key: np.empty(len(self.rows)) for key in columns}
        for r, (row, line) in enumerate(zip(self.rows, self.lines, strict=True)):
            for key, (i, col) in columns.items():
                cell = row[i].strip() if i < len(row) else ""
                if not cell:
                    raise ParameterError(f"{self.name}: line {line}, column {col!r}: missing "
                                         "value (empty); fill or cut the gap")
                try:
                    val = float(cell)
                except ValueError:
                    raise ParameterError(f"{self.name}: line {line}, column {col!r}: not a "
                                         f"number: {cell!r}") from None
                if math.isnan(val):
                    raise ParameterError(f"{self.name}: line {line}, column {col!r}: missing "
                                         f"value ({cell}); fill or cut the gap")
                if not math.isfinite(val):
                    raise ParameterError(f"{self.name}: line {line}, column {col!r}: not a "
                                         f"finite number: {cell!r}")
                data[key][r] = val
        return data

    def require_rows(self, minimum: int, what: str) -> None:
        """Raise unless the table has at least ``minimum`` data rows."""
        n = len(self.rows)
        if n < minimum:
            raise ParameterError(f"{self.name}: {n} data rows; {what} needs at least {minimum}")

    def require_increasing(self, time: np.ndarray) -> None:
        """Raise unless ``time`` [s] (one value a row) strictly increases."""
        bad = np.flatnonzero(np.diff(time) <= 0)
        if bad.size:
            i = int(bad[0])
            raise ParameterError(f"{self.name}: time does not increase at line "
                                 f"{self.lines[i + 1]} ({time[i]:g} s then {time[i + 1]:g} s)")


def read_table(path: str | Path) -> Table:
    """Read the CSV file ``path`` (never written) into a :class:`Table`.

    Parameters
    ----------
    path : str or Path
        The file: UTF-8 text (a byte-order mark is ignored) with a header row.

    Returns
    -------
    Table

    Raises
    ------
    ParameterError
        A missing file, a directory, a file that cannot be read, is not text, is not
        valid CSV, or is empty.
    """
    p = Path(path)
    if not p.is_file():
        what = "is a directory" if p.is_dir() else "no such file"
        raise ParameterError(f"`path`: {what}: {str(p)!r}")
    try:
        raw = p.read_bytes()
    except OSError as exc:
        raise ParameterError(f"{p.name}: cannot be read ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        raise ParameterError(f"{p.name}: not a text (UTF-8) CSV file") from None
    if "\x00" in text:
        raise ParameterError(f"{p.name}: not a text (UTF-8) CSV file (it holds NUL bytes)")
    reader = csv.reader(io.StringIO(text, newline=""))
    rows, lines = [], []
    try:
        for row in reader:
            rows.append(row)
            lines.append(reader.line_num)
    except csv.Error as exc:
        raise ParameterError(f"{p.name}: line {reader.line_num}: not valid CSV ({exc})") from None
    while rows and not any(cell.strip() for cell in rows[-1]):
        rows.pop()
        lines.pop()
    if not rows:
        raise ParameterError(f"{p.name}: the file is empty")
    columns = []
    for cell in rows[0]:
        m = _HEADER.match(cell)
        columns.append((m.group("name").strip(), (m.group("unit") or "").strip()) if m
                       else (cell.strip(), ""))
    return Table(p.name, tuple(columns), tuple(rows[1:]), tuple(lines[1:]))


def parse_columns(text: str, names: Sequence[str]) -> dict[str, str]:
    """Parse ``--columns`` text ``name=column,...`` into ``{name: column}``.

    ``names`` are the record names a file's columns may be mapped to; an unknown or
    repeated name, a pair without ``=`` or an empty column gives one ParameterError
    naming ``--columns``.
    """
    out: dict[str, str] = {}
    for part in text.split(","):
        if "=" not in part:
            raise ParameterError(f"`--columns`: expected name=column pairs, got {text!r}")
        key, val = (s.strip() for s in part.split("=", 1))
        if key not in names:
            raise ParameterError(f"`--columns`: unknown name {key!r}; use {', '.join(names)}")
        if not val:
            raise ParameterError(f"`--columns`: empty column name for {key!r}")
        if key in out:
            raise ParameterError(f"`--columns`: {key!r} is given twice")
        out[key] = val
    return out
