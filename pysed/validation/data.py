"""Experimental and digitised data sets with provenance (``validation/data/*.csv``).

Format ("pysed-data", version 1): a CSV file whose header lines start with ``#``. Lines of the form
``# key: value`` (key in lower case letters and underscores) are metadata; any other ``#`` line is a
free note (an original file's own header, say), kept. Then one CSV header row and the rows.

Required keys:
  ``pysed-data`` the format version (1); ``title``; ``source`` (the publication, and where the
  numbers were taken from); ``figure`` (figure or table of the source); ``digitised`` (how and by whom,
  or "no" for tabulated values); ``uncertainty`` (what is known of it); ``status`` (measured |
  digitised | model, second-hand ...); ``case`` (the validation case it belongs to, see
  ``validation/cases/``; several joined by ``,`` when more than one case uses it); ``panel`` (the case's panel it is drawn on); ``x`` and ``y`` (column names).
Optional keys:
  ``x_low``, ``x_high``, ``y_low``, ``y_high`` (columns of the error bars, absolute values);
  ``select`` (``column = value``: keep only those rows; several separated by ``;``); ``label``
  (the legend); ``x_scale``, ``y_scale`` (factors applied to the columns, e.g. to rescale a flux).

A data set whose ``case`` and ``panel`` name an existing case panel is drawn there by the report,
with no code change.
"""
from __future__ import annotations

import csv
import os
import re
from dataclasses import dataclass, field
from typing import Optional

import numpy as np

REQUIRED = ("pysed-data", "title", "source", "figure", "digitised", "uncertainty", "status", "case", "panel", "x", "y")
_KEY = re.compile(r"^#\s*([a-z][a-z_-]*)\s*:\s*(.*)$")


class DataFormatError(ValueError):
    pass


@dataclass
class DataSet:
    path: str
    meta: dict
    notes: list
    columns: dict = field(default_factory=dict)

    @property
    def case(self) -> str:
        return self.meta["case"]

    @property
    def cases(self) -> list[str]:
        """The cases that use this data set (``case: a, b``)."""
        return [c.strip() for c in self.meta["case"].split(",") if c.strip()]

    @property
    def panel(self) -> str:
        return self.meta["panel"]

    @property
    def label(self) -> str:
        return self.meta.get("label") or self.meta["title"]

    def column(self, key: str) -> Optional[np.ndarray]:
        name = self.meta.get(key)
        if not name:
            return None
        scale = float(self.meta.get(f"{key[0]}_scale", 1.0))
        return self.columns[name] * scale

    @property
    def x(self) -> np.ndarray:
        return self.column("x")

    @property
    def y(self) -> np.ndarray:
        return self.column("y")

    def errors(self, axis: str) -> Optional[np.ndarray]:
        """Asymmetric error bars (2 x N, distances from the value) for matplotlib, or None."""
        low, high = self.column(f"{axis}_low"), self.column(f"{axis}_high")
        if low is None or high is None:
            return None
        value = self.x if axis == "x" else self.y
        return np.vstack([value - low, high - value])


def load(path: str) -> DataSet:
    """Reads one data file; raises DataFormatError naming the file and what is wrong."""
    meta: dict = {}
    notes: list = []
    rows: list = []
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    body = []
    for line in lines:
        if line.startswith("#"):
            m = _KEY.match(line)
            if m and not body:
                meta[m.group(1)] = m.group(2).strip()
            else:
                notes.append(line[1:].strip())
        elif line.strip():
            body.append(line)
    missing = [k for k in REQUIRED if k not in meta]
    if missing:
        raise DataFormatError(f"{path}: missing header key(s) {', '.join(missing)} (format in pysed.validation.data)")
    if meta["pysed-data"] != "1":
        raise DataFormatError(f"{path}: pysed-data = {meta['pysed-data']!r} is unknown; valid: 1")
    reader = csv.reader(body)
    header = [h.strip() for h in next(reader)]
    for row in reader:
        rows.append(row)
    keep = np.ones(len(rows), dtype=bool)
    if meta.get("select"):
        for clause in meta["select"].split(";"):
            if "=" not in clause:
                raise DataFormatError(f"{path}: select = {meta['select']!r}: expected 'column = value'")
            name, value = (t.strip() for t in clause.split("=", 1))
            if name not in header:
                raise DataFormatError(f"{path}: select names column {name!r}, not in {header}")
            k = header.index(name)
            keep &= np.array([r[k].strip() == value for r in rows])
    columns = {}
    for k, name in enumerate(header):
        values = [r[k].strip() if k < len(r) else "" for r, ok in zip(rows, keep) if ok]
        try:
            columns[name] = np.array([float(v) if v else np.nan for v in values])
        except ValueError:
            columns[name] = np.array(values, dtype=object)
    for key in ("x", "y", "x_low", "x_high", "y_low", "y_high"):
        if meta.get(key) and meta[key] not in columns:
            raise DataFormatError(f"{path}: {key} = {meta[key]!r} is not a column; columns: {', '.join(header)}")
    return DataSet(path=path, meta=meta, notes=notes, columns=columns)


def discover(folder: str) -> list[DataSet]:
    """Every ``*.csv`` data set in ``folder``, sorted by file name."""
    if not os.path.isdir(folder):
        return []
    return [load(os.path.join(folder, name)) for name in sorted(os.listdir(folder)) if name.endswith(".csv")]


__all__ = ["DataFormatError", "DataSet", "REQUIRED", "discover", "load"]
