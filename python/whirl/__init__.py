"""whirl: rotor dynamics from a TOML config, a dict or a model (the whirl Rust crates).

>>> import whirl
>>> r = whirl.run("examples/paper_fig7.toml")
>>> r["campbell"]                      # a pandas DataFrame (a dict of numpy arrays without pandas)
>>> r.summary["analyses"]["campbell"]  # the analysis' figures, as in summary.json
>>> m = whirl.Model("examples/paper_fig7.toml")
>>> m.campbell([0, 500, 1000])["speed_rpm"]

See docs/python.md.
"""

from ._whirl import __version__
from .errors import ConfigError, WhirlError
from .result import Result, Table
from .api import run, check, load_config, Model, to_toml

__all__ = [
    "__version__",
    "run",
    "check",
    "to_toml",
    "load_config",
    "Model",
    "Result",
    "Table",
    "ConfigError",
    "WhirlError",
]
