"""The exceptions of whirl.

``ConfigError`` (a ``ValueError``): the config is wrong: its message is the CLI's one line
(``FILE:LINE:COL: model.mass: must be a finite number > 0, got -1``, or
``analyses[0].speeds_rpm: ...``), the same text ``whirl run`` prints after ``error:``.
``WhirlError``: anything else that stops a run (a solver failure naming the time it reached,
an output directory that cannot be written).
"""


class WhirlError(Exception):
    """A run failed: a solver, a numerical failure, or writing the output."""


class ConfigError(WhirlError, ValueError):
    """The config is invalid; the message names the field (the CLI's one line)."""
