"""The result of a run: per CSV its columns as numpy arrays (pandas DataFrames when pandas is
installed), the summary as a dict, the files' paths when the run wrote them."""

from __future__ import annotations

import json
from typing import Dict, List, Mapping

import numpy as np

from . import _whirl


def _pandas():
    try:
        import pandas

        return pandas
    except ImportError:  # pandas is optional
        return None


class Table(Mapping):
    """One CSV of a run: an ordered mapping column name -> numpy array (float64 for numeric
    columns, exactly the numbers in the CLI's file; an object array of str for a text column
    such as ``whirl_1``). ``.df`` is the pandas DataFrame (pandas required)."""

    def __init__(self, name: str, columns: Dict[str, np.ndarray]):
        self.name = name
        self._columns = columns

    @classmethod
    def from_csv(cls, name: str, data: bytes) -> "Table":
        cols = {}
        for col, kind, values in _whirl._parse_csv(data):
            if kind == "f":
                cols[col] = np.frombuffer(values, dtype="<f8").astype(np.float64)
            else:
                cols[col] = np.array(values, dtype=object)
        return cls(name, cols)

    def __getitem__(self, key: str) -> np.ndarray:
        return self._columns[key]

    def __iter__(self):
        return iter(self._columns)

    def __len__(self) -> int:
        return len(self._columns)

    @property
    def columns(self) -> List[str]:
        return list(self._columns)

    @property
    def nrows(self) -> int:
        return len(next(iter(self._columns.values()))) if self._columns else 0

    @property
    def df(self):
        pd = _pandas()
        if pd is None:
            raise ImportError("Table.df needs pandas: pip install pandas")
        return pd.DataFrame(self._columns, columns=list(self._columns))

    def __repr__(self) -> str:
        return f"Table({self.name!r}, {self.nrows} rows, columns={self.columns})"


class Result:
    """What ``whirl.run`` returns.

    - ``r.tables[stem]`` / ``r[stem]``: each CSV of the run by its file stem (``"campbell"`` for
      ``campbell.csv``, ``"orbit_fft"`` for ``orbit_fft.csv``), a pandas DataFrame when pandas is
      installed, else a :class:`Table` (a mapping column -> numpy array).
    - ``r.arrays[stem]``: always the :class:`Table` (numpy arrays, no pandas needed).
    - ``r.summary``: ``summary.json`` as a dict; ``r.analyses[name]`` its entry of one analysis.
    - ``r.files``: the paths written (``out`` given), ``r.figures`` the plots among them.
    - ``r.lines``, ``r.warnings``, ``r.incomplete``: what the CLI prints.
    """

    def __init__(self, raw: dict):
        self.arrays: Dict[str, Table] = {}
        self.summary: dict = {}
        self._raw_files = {}
        for name, data in raw["files"]:
            self._raw_files[name] = data
            if name.endswith(".csv"):
                stem = name[: -len(".csv")]
                self.arrays[stem] = Table(stem, {}) if not data else Table.from_csv(stem, data)
            elif name == "summary.json":
                self.summary = json.loads(data)
        self.lines: List[str] = list(raw["lines"])
        self.warnings: List[str] = list(raw["warnings"])
        self.incomplete: List[str] = list(raw["incomplete"])
        self.files: List[str] = list(raw["written"])
        self.figures: List[str] = [f for f in self.files if f.endswith((".png", ".svg"))]
        self._tables = None

    @property
    def analyses(self) -> Dict[str, dict]:
        """Per analysis name its ``summary.json`` entry (figures, notes, warnings, wall time)."""
        return self.summary.get("analyses", {})

    @property
    def tables(self) -> Dict[str, object]:
        """Per CSV stem a pandas DataFrame (pandas installed) or a :class:`Table`."""
        if self._tables is None:
            pd = _pandas()
            self._tables = {
                k: (t.df if pd is not None else t) for k, t in self.arrays.items()
            }
        return self._tables

    def file_bytes(self, name: str) -> bytes:
        """The bytes of one output file of the run (``"campbell.csv"``, ``"summary.json"``,
        ``"campbell.png"`` when plots were on), in memory whether or not it was written."""
        return self._raw_files[name]

    def __getitem__(self, stem: str):
        return self.tables[stem]

    def __contains__(self, stem: str) -> bool:
        return stem in self.arrays

    def keys(self):
        return self.arrays.keys()

    def __repr__(self) -> str:
        return f"Result(tables={list(self.arrays)}, files={len(self.files)})"
