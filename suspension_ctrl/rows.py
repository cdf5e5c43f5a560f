"""Rows of results held as columns, written as JSON, CSV or an aligned table.

A :class:`Rows` holds one column per key (an array, or one value for every row) and
writes them without building a dict per row. The JSON text is the one
``json.dumps(list_of_dicts, indent=2)`` writes; non-finite floats become ``null``.
"""

from __future__ import annotations

import csv
import io
import json
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np


class Rows:
    """Rows of results as columns.

    Parameters
    ----------
    columns : mapping of str to array_like or scalar
        One entry per key, in the rows' key order: a 1-D array (floats, ints, bools or
        objects: strings and ``None``) of length ``n``, or one value shared by every row.
    n : int
        Number of rows.
    optional : sequence of str
        Keys left out of a row (JSON) or left empty (CSV) where their value is ``None``.
    """

    def __init__(self, columns: Mapping[str, Any], n: int, optional: Sequence[str] = ()) -> None:
        self.n = int(n)
        self.columns: dict[str, Any] = {}
        for key, val in columns.items():
            if isinstance(val, np.ndarray) or isinstance(val, (list, tuple)):
                arr = np.asarray(val) if not isinstance(val, np.ndarray) else val
                if arr.shape != (self.n,):
                    raise ValueError(f"column {key!r}: shape {arr.shape}, expected ({self.n},)")
                self.columns[key] = arr
            else:
                self.columns[key] = val
        self.optional = tuple(k for k in optional if k in self.columns)

    @property
    def keys(self) -> list[str]:
        """The keys, in order."""
        return list(self.columns)

    def records(self) -> list[dict[str, Any]]:
        """One dict per row (Python floats, ints, bools, strings and ``None``)."""
        lists = {k: _values(val, self.n) for k, val in self.columns.items()}
        out = []
        for i in range(self.n):
            row = {k: vals[i] for k, vals in lists.items()}
            for k in self.optional:
                if row[k] is None:
                    del row[k]
            out.append(row)
        return out

    def to_json(self) -> str:
        """``json.dumps(self.records(), indent=2)``, built column by column."""
        if self.n == 0:
            return "[]"
        keys = self.keys
        lit = {k: _json_literals(self.columns[k], self.n) for k in keys}
        names = {k: json.dumps(k) for k in keys}
        omit = np.zeros((self.n, len(self.optional)), bool)
        for j, k in enumerate(self.optional):
            omit[:, j] = np.asarray(lit[k], dtype=object) == "null"
        patterns, inverse = np.unique(omit, axis=0, return_inverse=True)
        templates = []
        for pat in patterns:
            gone = {k for k, g in zip(self.optional, pat, strict=True) if g}
            kept = [k for k in keys if k not in gone]
            body = ",\n".join(f"    {names[k]}: %s" for k in kept)
            templates.append(("  {\n" + body + "\n  }", kept))
        inverse = np.asarray(inverse).ravel()
        if len(templates) == 1:
            tmpl, kept = templates[0]
            parts = [tmpl % vals for vals in zip(*(lit[k] for k in kept), strict=True)]
        else:
            parts = []
            for i in range(self.n):
                tmpl, kept = templates[inverse[i]]
                parts.append(tmpl % tuple(lit[k][i] for k in kept))
        return "[\n" + ",\n".join(parts) + "\n]"

    def to_csv(self) -> str:
        """CSV with a header; ``None`` and non-finite values are empty cells."""
        keys = self.keys
        cells = [_csv_cells(self.columns[k], self.n) for k in keys]
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(keys)
        writer.writerows(zip(*cells, strict=True))
        return buf.getvalue().rstrip("\n")

    def to_table(self, skip_prefixes: Sequence[str] = ()) -> str:
        """Aligned columns (6 significant digits), without keys starting with a prefix."""
        main = [k for k in self.keys if not k.startswith(tuple(skip_prefixes))]
        cells = [[_cell(x) for x in _values(self.columns[k], self.n)] for k in main]
        widths = [max(len(k), *(len(c) for c in col)) if col else len(k)
                  for k, col in zip(main, cells, strict=True)]
        lines = ["  ".join(k.rjust(w) for k, w in zip(main, widths, strict=True))]
        lines += ["  ".join(col[i].rjust(w) for col, w in zip(cells, widths, strict=True))
                  for i in range(self.n)]
        return "\n".join(lines)

    def format(self, fmt: str, skip_prefixes: Sequence[str] = ()) -> str:
        """The rows as ``"json"``, ``"csv"`` or ``"table"``."""
        if fmt == "json":
            return self.to_json()
        if fmt == "csv":
            return self.to_csv()
        return self.to_table(skip_prefixes)


def _values(col: Any, n: int) -> list[Any]:
    """Python values of a column, with non-finite floats as ``None``."""
    if not isinstance(col, np.ndarray):
        return [_scalar(col)] * n
    if col.dtype.kind == "f":
        vals = col.tolist()
        bad = ~np.isfinite(col)
        if bad.any():
            for i in np.flatnonzero(bad):
                vals[i] = None
        return vals
    return [_scalar(x) for x in col.tolist()]


def _scalar(x: Any) -> Any:
    if isinstance(x, np.generic):
        x = x.item()
    if isinstance(x, float) and not np.isfinite(x):
        return None
    return x


def _json_literals(col: Any, n: int) -> list[str]:
    if not isinstance(col, np.ndarray):
        return [json.dumps(_scalar(col))] * n
    if col.dtype.kind == "f":
        out = list(map(float.__repr__, col.astype(float).tolist()))
        bad = ~np.isfinite(col)
        if bad.any():
            for i in np.flatnonzero(bad):
                out[i] = "null"
        return out
    if col.dtype.kind in "iu":
        return list(map(int.__repr__, col.tolist()))
    if col.dtype.kind == "b":
        return ["true" if x else "false" for x in col.tolist()]
    cache: dict[Any, str] = {}
    out = []
    for x in col.tolist():
        key = (type(x), x)
        try:
            text = cache[key]
        except (KeyError, TypeError):
            text = json.dumps(_scalar(x), allow_nan=False)
            try:
                cache[key] = text
            except TypeError:
                pass
        out.append(text)
    return out


def _csv_cells(col: Any, n: int) -> list[Any]:
    if isinstance(col, np.ndarray) and col.dtype.kind == "f":
        out = list(map(float.__repr__, col.astype(float).tolist()))
        bad = ~np.isfinite(col)
        if bad.any():
            for i in np.flatnonzero(bad):
                out[i] = ""
        return out
    return ["" if x is None else x for x in _values(col, n)]


def _cell(value: Any) -> str:
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)
