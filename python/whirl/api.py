"""``whirl.run``, ``whirl.check``, ``whirl.Model``: the entry points of the package."""

from __future__ import annotations

import json
import os
import sys
import time
from typing import Any, Callable, Optional, Sequence, Tuple, Union

import numpy as np

from . import _whirl
from .result import Result, Table

ConfigLike = Union[str, "os.PathLike[str]", dict]
Progress = Union[None, bool, Callable[[str, int, int], Any]]

#: The CLI's default of ``--max-output-mb``.
DEFAULT_MAX_OUTPUT_MB = 2000


def _plain(obj):
    """``json.dumps``' fallback: numpy arrays and scalars, ranges and tuples as lists."""
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, (range, tuple, set, frozenset)):
        return list(obj)
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    raise TypeError(f"a config value must be a number, string, bool, list or dict, got {type(obj).__name__}: {obj!r}")


def to_toml(config: dict) -> str:
    """The TOML text of a config dict (``{"model": {...}, "analyses": [{...}]}``), written by
    the Rust ``toml`` crate (Python's ``tomllib`` only reads). ``None`` has no TOML form: leave
    the key out for a field's default."""
    from .errors import ConfigError

    try:
        text = json.dumps(config, default=_plain, allow_nan=False)
    except ValueError as e:  # NaN or inf
        raise ConfigError(f"config dict: {e} (a config value must be finite)") from None
    except TypeError as e:
        raise ConfigError(f"config dict: {e}") from None
    return _whirl._toml_from_json(text)


def _looks_like_toml(s: str) -> bool:
    return "\n" in s or "=" in s or s.lstrip().startswith("[")


def _source(config: ConfigLike) -> Tuple[str, str, Optional[str]]:
    """(kind, source, name) for the extension: a path (``os.PathLike``, or a ``str`` without a
    newline, ``=`` or leading ``[``), TOML text (any other ``str``) or a dict."""
    if isinstance(config, dict):
        return "text", to_toml(config), "<dict>"
    if isinstance(config, os.PathLike):
        return "path", os.fspath(config), None
    if isinstance(config, str):
        if _looks_like_toml(config):
            return "text", config, "<string>"
        return "path", config, None
    raise TypeError(
        f"a config is a path, TOML text or a dict, got {type(config).__name__}"
    )


class StderrProgress:
    """The default progress display: plain lines on ``sys.stderr`` (so they show in Jupyter),
    only once a run has lasted ``delay`` seconds (short runs stay quiet, as the CLI's bars do)
    and at most one line per ``every`` seconds: ``whirl: sweep 120/600 (20%)`` for a sweep,
    ``whirl: analyses[1] ("orbit", time_response) started (2 of 3)`` for an analysis."""

    def __init__(self, delay: float = 1.0, every: float = 1.0, stream=None):
        self.start = time.monotonic()
        self.delay = delay
        self.every = every
        self.last = -float("inf")
        self.stream = stream

    def __call__(self, label: str, done: int, total: int) -> None:
        now = time.monotonic()
        if now - self.start < self.delay or now - self.last < self.every:
            return
        self.last = now
        stream = self.stream if self.stream is not None else sys.stderr
        if label.startswith("analyses["):
            line = f"whirl: {label} started ({done + 1} of {total})"
        else:
            pct = 100.0 * done / total if total else 100.0
            line = f"whirl: {label} {done}/{total} ({pct:.0f}%)"
        print(line, file=stream, flush=True)


def _progress(progress: Progress):
    if progress is None or progress is True:
        return StderrProgress()
    if progress is False:
        return None
    if callable(progress):
        return progress
    raise TypeError("progress must be None, a bool or a callable (label, done, total)")


def run(
    config: ConfigLike,
    out: Optional[Union[str, "os.PathLike[str]"]] = None,
    *,
    plots: Optional[bool] = None,
    progress: Progress = None,
    max_output_mb: int = DEFAULT_MAX_OUTPUT_MB,
    peak_to_peak: bool = False,
) -> Result:
    """Runs every ``[[analyses]]`` entry of ``config`` and returns a :class:`Result`.

    ``config``: a path (relative files inside it resolve as ``whirl run`` resolves them), TOML
    text, or a dict (both resolve relative files from the working directory). ``out``: also
    write the files as ``whirl run --out`` does (all or nothing, ``summary.json`` last; the
    paths in ``r.files``, the plots in ``r.figures``); without it nothing touches the disk.
    ``plots``: render SVG/PNG plots (default: when ``out`` is given). ``progress``: ``None``
    (plain lines on stderr for a run longer than a second), ``False``, or a callable
    ``(label, done, total)`` called on this thread. ``max_output_mb`` and ``peak_to_peak`` are
    the CLI's options.

    The run releases the GIL (other Python threads run meanwhile); Ctrl-C stops it
    (``KeyboardInterrupt``). Raises :class:`whirl.ConfigError` with the CLI's one-line message for
    a bad config, :class:`whirl.WhirlError` for a failed run.
    """
    kind, src, name = _source(config)
    if plots is None:
        plots = out is not None
    raw = _whirl._run(
        kind,
        src,
        name,
        None if out is None else os.fspath(out),
        bool(plots),
        _progress(progress),
        int(max_output_mb),
        bool(peak_to_peak),
    )
    return Result(raw)


def check(config: ConfigLike, *, max_output_mb: int = DEFAULT_MAX_OUTPUT_MB) -> str:
    """Parses and validates ``config`` without running it (``whirl check``); returns its one-line
    description or raises :class:`whirl.ConfigError`."""
    kind, src, name = _source(config)
    return _whirl._check(kind, src, name, int(max_output_mb))


def load_config(path: Union[str, "os.PathLike[str]"]) -> dict:
    """A config file as a dict (to change fields and pass it to :func:`run`); any Python 3.9+
    (``tomllib`` is 3.11+)."""
    return json.loads(_whirl._json_from_toml(os.fspath(path)))


class Model:
    """A model (``[model]`` and ``[[excitations]]`` of a path, TOML text or dict; any
    ``[[analyses]]`` in it are ignored) for analyses by direct calls, without files::

        m = whirl.Model("examples/paper_fig7.toml")
        c = m.campbell(np.linspace(0, 3000, 31))         # columns as numpy arrays
        u = m.unbalance_response({"start": 0, "stop": 3000, "step": 10})
        t = m.time_response(t_end=1.0, output_step=1e-3)

    Each call runs one analysis of that ``type`` with the given fields (config units, as in
    docs/config-reference.md) and returns its main table (a :class:`Table`: column -> numpy
    array); :meth:`analysis` returns the whole :class:`Result` (every CSV, the summary).
    """

    def __init__(self, config: ConfigLike):
        kind, src, name = _source(config)
        self.toml: str = _whirl._model_toml(kind, src, name)
        self.source = name or src

    def analysis(self, type: str, name: Optional[str] = None, *, progress: Progress = None, **fields) -> Result:
        """Runs one analysis ``{"type": type, "name": name or type, **fields}`` on this model."""
        table = {"name": name or type, "type": type}
        table.update(fields)
        text = self.toml + "\n" + to_toml({"analyses": [table]})
        return run(text, progress=progress)

    def _main(self, type: str, fields: dict) -> Table:
        name = fields.pop("name", None) or type
        r = self.analysis(type, name, **fields)
        return r.arrays[name]

    def campbell(self, speeds_rpm: Union[Sequence[float], dict], **fields) -> Table:
        """The Campbell diagram at ``speeds_rpm`` (a list or ``{start, stop, step}``): the
        ``campbell`` table (``speed_rpm``, per mode its frequency, damping and whirl)."""
        return self._main("campbell", dict(fields, speeds_rpm=speeds_rpm))

    def unbalance_response(self, speeds_rpm: Union[Sequence[float], dict], **fields) -> Table:
        """The unbalance response at ``speeds_rpm``: amplitude and phase per point."""
        return self._main("unbalance_response", dict(fields, speeds_rpm=speeds_rpm))

    def time_response(self, t_end: float, **fields) -> Table:
        """A time integration to ``t_end`` (s): the sampled response (``t_s`` and the DOFs)."""
        return self._main("time_response", dict(fields, t_end=t_end))

    def __repr__(self) -> str:
        return f"Model({self.source!r})"
