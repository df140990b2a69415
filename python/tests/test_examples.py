"""Every example config runs through ``whirl.run`` and gives exactly the CLI's files: each CSV
byte for byte (so every column is the same float64, no tolerance), its columns parsed by the
package equal to Python's own parse of the CLI's file, and summary.json equal apart from the
wall times and the name of the config."""

import csv
import io
import json
import math

import numpy as np
import pytest

import whirl

from conftest import EXAMPLES, ROOT, cli

CONFIGS = sorted(p.name for p in EXAMPLES.glob("*.toml"))


def _strip_times(v):
    if isinstance(v, dict):
        return {k: _strip_times(x) for k, x in v.items() if k not in ("wall_time_s", "started_utc")}
    if isinstance(v, list):
        return [_strip_times(x) for x in v]
    return v


def _python_columns(text):
    rows = list(csv.reader(io.StringIO(text)))
    header, body = rows[0], rows[1:]
    cols = {}
    for j, name in enumerate(header):
        cells = [r[j] for r in body]
        try:
            cols[name] = np.array([float(c) if c else math.nan for c in cells])
        except ValueError:
            cols[name] = np.array(cells, dtype=object)
    return cols


def test_every_example_is_listed():
    assert len(CONFIGS) >= 30, CONFIGS


@pytest.mark.parametrize("name", CONFIGS)
def test_example_equals_the_cli(name, tmp_path):
    path = EXAMPLES / name
    code, _, err = cli("run", path, "--out", tmp_path / "cli", "--no-plots", "--allow-incomplete")
    assert code == 0, err
    r = whirl.run(path, progress=False)
    with open(tmp_path / "cli" / "summary.json") as f:
        summary = json.load(f)
    csvs = [f for f in summary["files"] if f.endswith(".csv")]
    assert csvs, "the example writes no CSV"
    assert sorted(k + ".csv" for k in r.arrays) == sorted(csvs)
    for f in csvs:
        text = (tmp_path / "cli" / f).read_text()
        assert r.file_bytes(f) == text.encode(), f"{name}: {f} differs from the CLI's"
        table = r.arrays[f[:-4]]
        expected = _python_columns(text)
        assert list(table) == list(expected)
        for col, want in expected.items():
            got = table[col]
            if want.dtype == object:
                assert list(got) == list(want), f"{f}:{col}"
            else:
                assert got.dtype == np.float64
                np.testing.assert_array_equal(got, want, err_msg=f"{f}:{col}")
    del summary["files"]
    mine = dict(r.summary)
    assert mine["config"] == str(path)
    for s in (summary, mine):
        s.pop("config")
    assert _strip_times(mine) == _strip_times(summary)
    # pandas, when installed: the same numbers.
    pd = pytest.importorskip("pandas")
    stem = csvs[0][:-4]
    df = r[stem]
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == list(r.arrays[stem])
